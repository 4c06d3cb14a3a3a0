/* Model import (vegetation/import.c): the Birch OBJ and its exports to
 * other formats through assimp, units and axes, materials and textures,
 * vertex-colour weights, and files that are broken on purpose. */
#include "../vegetation/veg_internal.h"

#include <assimp/cexport.h>
#include <assimp/cimport.h>
#include <assimp/scene.h>

#include <float.h>
#include <math.h>
#include <sys/stat.h>
#include <stdlib.h>

#include "test.h"
#include "test_util.h"

#define BIRCH_DIR SYLVA_SOURCE_DIR "/data/models/quaternius-birch/"
#define BIRCH BIRCH_DIR "Birch_1.obj"
#define BIRCH_HEIGHT 9.476444 /* max y - min y of the OBJ's vertices */

typedef struct imported {
    sy_status st;
    sy_error err;
    veg_mesh mesh;
    veg_material *mats;
    int nmat;
    int weights_set;
} imported;

static imported import_flags(const veg_species_desc *d, unsigned flags)
{
    imported r = {0};
    r.weights_set = -1;
    r.st = flags ? veg_import_ex(d, flags, &r.mesh, &r.mats, &r.nmat, &r.weights_set, &r.err)
                 : veg_import(d, &r.mesh, &r.mats, &r.nmat, &r.weights_set, &r.err);
    /* On failure nothing is left behind. */
    if (r.st != SY_OK) {
        CHECK(r.mesh.vertices == NULL && r.mesh.indices == NULL && r.mesh.submeshes == NULL);
        CHECK(r.mesh.vertex_count == 0 && r.mesh.index_count == 0 && r.mesh.submesh_count == 0);
        CHECK(r.mats == NULL && r.nmat == 0 && r.weights_set == 0);
        CHECK_MSG(r.err.status == r.st && r.err.msg[0], "status %d, message '%s'", r.err.status, r.err.msg);
    }
    return r;
}

static imported import_desc(const veg_species_desc *d) { return import_flags(d, 0); }

static imported import_path(const char *path)
{
    veg_species_desc d = {.model = path};
    return import_desc(&d);
}

static void release(imported *r)
{
    for (int k = 0; k < r->nmat; k++) veg_material_free(&r->mats[k]);
    sy_free(r->mats);
    veg_mesh_free(&r->mesh);
    memset(r, 0, sizeof *r);
}

/* The child process hands back what an import in the caller's process
 * makes: the same failure, or the same mesh and materials to the byte. */
static void check_same(const imported *a, const imported *b, const char *what)
{
    CHECK_MSG(a->st == b->st && strcmp(a->err.msg, b->err.msg) == 0, "%s: %d '%s', but %d '%s'", what, a->st,
              a->err.msg, b->st, b->err.msg);
    if (a->st || b->st) return;
    const veg_mesh *x = &a->mesh, *y = &b->mesh;
    CHECK_MSG(x->vertex_count == y->vertex_count && x->index_count == y->index_count &&
                  x->submesh_count == y->submesh_count && a->nmat == b->nmat && a->weights_set == b->weights_set,
              "%s: counts differ", what);
    if (x->vertex_count != y->vertex_count || x->index_count != y->index_count || x->submesh_count != y->submesh_count ||
        a->nmat != b->nmat)
        return;
    CHECK(memcmp(x->vertices, y->vertices, x->vertex_count * sizeof *x->vertices) == 0);
    CHECK(memcmp(x->indices, y->indices, x->index_count * sizeof *x->indices) == 0);
    CHECK(memcmp(x->submeshes, y->submeshes, (size_t)x->submesh_count * sizeof *x->submeshes) == 0);
    for (int k = 0; k < a->nmat; k++) {
        const veg_material *m = &a->mats[k], *n = &b->mats[k];
        CHECK(strcmp(m->name, n->name) == 0 && memcmp(m->color, n->color, sizeof m->color) == 0);
        CHECK(m->alpha_cutout == n->alpha_cutout && m->two_sided == n->two_sided && m->foliage == n->foliage);
        const veg_texture *t = &m->texture, *u = &n->texture;
        CHECK(t->width == u->width && t->height == u->height && t->levels == u->levels);
        if (t->width != u->width || t->height != u->height || t->levels != u->levels) continue;
        size_t last = (size_t)(t->levels - 1), w = (size_t)t->width >> last, h = (size_t)t->height >> last;
        size_t bytes = t->offset[last] + 4 * (w ? w : 1) * (h ? h : 1);
        CHECK(memcmp(t->offset, u->offset, sizeof t->offset) == 0 && memcmp(t->pixels, u->pixels, bytes) == 0);
    }
}

static const veg_texture_binding birch_bindings[] = {
    {"Birch_Bark", BIRCH_DIR "Birch_Bark.png"},
    {"Birch_Leaves", BIRCH_DIR "Birch_Leaves_Green.png"},
};

static float height_of(const veg_mesh *m)
{
    float lo[3], hi[3];
    veg_mesh_bounds(m, lo, hi);
    return hi[1] - lo[1];
}

/* Invariants every successful import keeps. */
static void check_mesh(const imported *r)
{
    const veg_mesh *m = &r->mesh;
    CHECK(m->vertex_count > 0 && m->index_count > 0 && m->index_count % 3 == 0);
    CHECK(m->submesh_count == r->nmat);
    uint32_t next = 0;
    for (int s = 0; s < m->submesh_count; s++) {
        CHECK(m->submeshes[s].material == s);
        CHECK(m->submeshes[s].first_index == next && m->submeshes[s].index_count > 0);
        next += m->submeshes[s].index_count;
    }
    CHECK(next == m->index_count);
    int bad_index = 0, bad_normal = 0, bad_attr = 0;
    for (size_t k = 0; k < m->index_count; k++) bad_index += m->indices[k] >= m->vertex_count;
    for (size_t k = 0; k < m->vertex_count; k++) {
        const veg_vertex *v = &m->vertices[k];
        float len = sqrtf(v->normal[0] * v->normal[0] + v->normal[1] * v->normal[1] + v->normal[2] * v->normal[2]);
        bad_normal += !(fabsf(len - 1.0f) < 1e-4f);
        bad_attr += !isfinite(v->pos[0]) || !isfinite(v->pos[1]) || !isfinite(v->pos[2]) || v->ao != 1.0f ||
                    v->phase != 0.0f || v->flutter != 0.0f;
        if (!r->weights_set) bad_attr += v->weight != 1.0f;
    }
    CHECK_MSG(bad_index == 0, "%d indices out of range", bad_index);
    CHECK_MSG(bad_normal == 0, "%d normals not unit length", bad_normal);
    CHECK_MSG(bad_attr == 0, "%d vertices with unexpected attributes", bad_attr);
    float lo[3], hi[3];
    veg_mesh_bounds(m, lo, hi);
    CHECK_NEAR(lo[1], 0.0, 1e-6);
}

/* The horizontal centre of the vertices at the very bottom: the trunk's foot. */
static void foot_centre(const veg_mesh *m, float band, float c[2])
{
    float lo[2] = {FLT_MAX, FLT_MAX}, hi[2] = {-FLT_MAX, -FLT_MAX};
    for (size_t k = 0; k < m->vertex_count; k++) {
        const float *p = m->vertices[k].pos;
        if (p[1] > band) continue;
        lo[0] = fminf(lo[0], p[0]), hi[0] = fmaxf(hi[0], p[0]);
        lo[1] = fminf(lo[1], p[2]), hi[1] = fmaxf(hi[1], p[2]);
    }
    c[0] = 0.5f * (lo[0] + hi[0]);
    c[1] = 0.5f * (lo[1] + hi[1]);
}

/* Triangles an OBJ's faces make: a face of n corners is n - 2 of them. */
static size_t obj_triangles(const char *path, size_t *faces)
{
    void *data;
    size_t n;
    sy_error e = {0};
    *faces = 0;
    if (sy_file_read(path, &data, &n, &e) != SY_OK) return 0;
    size_t tris = 0;
    for (char *line = data; line && *line;) {
        char *end = strchr(line, '\n');
        if (line[0] == 'f' && line[1] == ' ') {
            int corners = 0;
            for (char *c = line + 1; c < (end ? end : line + strlen(line)); c++)
                if (*c != ' ' && *c != '\r' && (c[-1] == ' ')) corners++;
            (*faces)++;
            tris += (size_t)(corners - 2);
        }
        line = end ? end + 1 : NULL;
    }
    sy_free(data);
    return tris;
}

static int has_uv(const float *vt, size_t n, float u, float v)
{
    for (size_t k = 0; k < n; k++)
        if (fabsf(vt[2 * k] - u) < 1e-5f && fabsf(vt[2 * k + 1] - v) < 1e-5f) return 1;
    return 0;
}

/* ---- 1. the Birch with its textures ------------------------------------- */

static int t_birch_obj(void)
{
    veg_species_desc d = {.model = BIRCH, .textures = birch_bindings, .texture_count = 2};
    imported r = import_desc(&d);
    REQUIRE(r.st == SY_OK);
    CHECK(r.weights_set == 0);
    check_mesh(&r);
    REQUIRE(r.nmat == 2);
    CHECK(strcmp(r.mats[0].name, "Birch_Bark") == 0);
    CHECK(strcmp(r.mats[1].name, "Birch_Leaves") == 0);
    CHECK_NEAR(height_of(&r.mesh), BIRCH_HEIGHT, 0.01);
    CHECK_NEAR(height_of(&r.mesh), 9.48, 0.01);

    /* The base: the ring of trunk vertices at the bottom sits around the
     * y axis (the trunk is about 0.5 m across), the crown is lopsided. */
    float foot[2];
    foot_centre(&r.mesh, 0.01f, foot);
    CHECK_MSG(hypotf(foot[0], foot[1]) < 0.1f, "trunk foot at %g, %g", (double)foot[0], (double)foot[1]);
    float lo[3], hi[3];
    veg_mesh_bounds(&r.mesh, lo, hi);
    CHECK_MSG(fabsf(0.5f * (lo[0] + hi[0])) > 0.2f, "the crown's centre is off the trunk: %g", (double)(lo[0] + hi[0]));

    const veg_material *bark = &r.mats[0], *leaf = &r.mats[1];
    CHECK(!bark->alpha_cutout && !bark->foliage && bark->two_sided); /* nothing imported is culled */
    CHECK(leaf->alpha_cutout && leaf->foliage && leaf->two_sided);
    CHECK(bark->texture.width == 768 && bark->texture.height == 768 && bark->texture.levels == 10);
    CHECK(leaf->texture.width == 512 && leaf->texture.height == 512 && leaf->texture.levels == 10);
    float c0 = veg_texture_coverage(&leaf->texture, 0);
    CHECK(c0 > 0.05f && c0 < 0.95f);
    CHECK_NEAR(veg_texture_coverage(&leaf->texture, 6), c0, 0.05); /* 8x8 */
    CHECK_NEAR(veg_texture_coverage(&leaf->texture, 4), c0, 0.05);
    CHECK_NEAR(veg_texture_coverage(&bark->texture, 6), 1.0, 1e-6);
    for (int k = 0; k < 3; k++) CHECK_NEAR(bark->color[k], 0.64, 1e-5); /* Kd */

    size_t faces, tris = obj_triangles(BIRCH, &faces);
    CHECK(faces == 1118);
    CHECK(tris == 2314); /* 1105 quads and 13 decagons */
    CHECK(veg_mesh_triangles(&r.mesh) >= 1118);
    CHECK(veg_mesh_triangles(&r.mesh) == tris);
    CHECK(r.mesh.vertex_count <= 3 * tris);

    /* Every UV is one of the file's, with v flipped: the image's top row is v = 0. */
    void *data;
    size_t n;
    sy_error e = {0};
    REQUIRE(sy_file_read(BIRCH, &data, &n, &e) == SY_OK);
    float *vt = malloc(n / 4 * sizeof *vt);
    size_t nvt = 0;
    for (char *line = data; line;) {
        float u, v;
        if (sscanf(line, "vt %f %f", &u, &v) == 2) vt[2 * nvt] = u, vt[2 * nvt + 1] = 1.0f - v, nvt++;
        line = strchr(line, '\n');
        if (line) line++;
    }
    sy_free(data);
    CHECK(nvt > 100);
    int missing = 0;
    for (size_t k = 0; k < r.mesh.vertex_count; k++)
        missing += !has_uv(vt, nvt, r.mesh.vertices[k].uv[0], r.mesh.vertices[k].uv[1]);
    CHECK_MSG(missing == 0, "%d vertices with a UV the file does not have", missing);
    free(vt);
    release(&r);
    return 0;
}

/* ---- 2. without bindings, and a binding with a typo ---------------------- */

static int t_birch_bindings(void)
{
    /* Its materials name no texture; the images named after them beside
     * it (Birch_Bark.png, Birch_Leaves_Green.png) are what bindings to them
     * give. */
    imported r = import_path(BIRCH);
    REQUIRE(r.st == SY_OK);
    check_mesh(&r);
    REQUIRE(r.nmat == 2);
    veg_species_desc bound = {.model = BIRCH, .textures = birch_bindings, .texture_count = 2};
    imported b = import_desc(&bound);
    REQUIRE(b.st == SY_OK);
    check_same(&r, &b, "birch by names and by bindings");
    for (int k = 0; k < 2; k++) CHECK(r.mats[k].texture.width > 4);
    CHECK(!r.mats[0].alpha_cutout);
    CHECK(r.mats[1].alpha_cutout && r.mats[1].foliage);
    release(&r);
    release(&b);

    const veg_texture_binding typo[] = {{"Birch_Bark", BIRCH_DIR "Birch_Bark.png"},
                                        {"Birch_Leafs", BIRCH_DIR "Birch_Leaves_Green.png"}};
    veg_species_desc d = {.model = BIRCH, .textures = typo, .texture_count = 2};
    r = import_desc(&d);
    CHECK(r.st == SY_ERR_INPUT);
    CHECK_MSG(strstr(r.err.msg, "Birch_Leafs") && strstr(r.err.msg, "Birch_Leaves") && strstr(r.err.msg, "Birch_Bark") &&
                  strstr(r.err.msg, BIRCH),
              "%s", r.err.msg);
    printf("  typo: %s\n", r.err.msg);

    /* A bound texture that is not there names its path. */
    const veg_texture_binding gone[] = {{"Birch_Leaves", BIRCH_DIR "no_such_leaves.png"}};
    d.textures = gone;
    d.texture_count = 1;
    r = import_desc(&d);
    CHECK(r.st == SY_ERR_INPUT);
    CHECK_MSG(strstr(r.err.msg, BIRCH_DIR "no_such_leaves.png") && strstr(r.err.msg, "Birch_Leaves") &&
                  strstr(r.err.msg, BIRCH),
              "%s", r.err.msg);
    printf("  missing texture: %s\n", r.err.msg);

    /* A file that is not an image. */
    const veg_texture_binding notimg[] = {{"Birch_Bark", BIRCH_DIR "License.txt"}};
    d.textures = notimg;
    r = import_desc(&d);
    CHECK(r.st == SY_ERR_INPUT);
    CHECK_MSG(strstr(r.err.msg, "License.txt") && strstr(r.err.msg, "Birch_Bark"), "%s", r.err.msg);
    return 0;
}

/* ---- 3. other formats, written by assimp's exporters --------------------- */

static int has_exporter(const char *id)
{
    int found = 0;
    for (size_t k = 0; k < aiGetExportFormatCount() && !found; k++) {
        const struct aiExportFormatDesc *f = aiGetExportFormatDescription(k);
        if (f) {
            found = strcmp(f->id, id) == 0;
            aiReleaseExportFormatDescription(f);
        }
    }
    return found;
}

/* Replaces one FBX ASCII global setting ("P: "NAME", ..., VALUE") in place. */
static int fbx_set(const char *path, const char *name, const char *value)
{
    void *data;
    size_t n;
    sy_error e = {0};
    if (sy_file_read(path, &data, &n, &e) != SY_OK) return 0;
    char key[64];
    snprintf(key, sizeof key, "P: \"%s\",", name);
    char *at = strstr(data, key), *eol = at ? strchr(at, '\n') : NULL;
    int ok = 0;
    if (at && eol) {
        char *last = eol;
        while (last > at && last[-1] != ',') last--;
        size_t head = (size_t)(last - (char *)data);
        char *out = malloc(n + 64);
        memcpy(out, data, head);
        size_t m = head + (size_t)sprintf(out + head, " %s", value);
        memcpy(out + m, eol, n - (size_t)(eol - (char *)data));
        m += n - (size_t)(eol - (char *)data);
        ok = test_write(path, out, m);
        free(out);
    }
    sy_free(data);
    return ok;
}

static int t_formats(void)
{
    const struct aiScene *s = aiImportFile(BIRCH, 0);
    REQUIRE(s);
    size_t faces, tris = obj_triangles(BIRCH, &faces);
    static const struct {
        const char *id, *file;
        int names_kept; /* the exporter writes the material names as they are */
        int up_axis;
        float scale;
    } formats[] = {
        {"glb2", "birch.glb", 1, 0, 0},
        {"gltf2", "birch.gltf", 1, 0, 0},
        /* assimp's FBX exporter writes UnitScaleFactor 1 (centimetres per
         * unit) whatever the scene's unit; the data is metres, so undo the
         * centimetre reading with scale 100. */
        {"fbxa", "birch_ascii.fbx", 1, 0, 100},
        {"fbx", "birch.fbx", 1, 0, 100},
        /* The 3DS exporter writes the y-up vertices as they are, but the
         * 3DS importer (like 3ds Max) takes a file to be z up: say y up. */
        {"3ds", "birch.3ds", 0, 1, 0},
        /* The .x exporter loses material names ("material3035"). */
        {"x", "birch.x", 0, 0, 0},
        {"collada", "birch.dae", 1, 0, 0},
    };
    int worked = 0;
    for (size_t f = 0; f < sizeof formats / sizeof formats[0]; f++) {
        if (!has_exporter(formats[f].id)) {
            printf("  %s: no exporter in this assimp\n", formats[f].id);
            continue;
        }
        const char *path = test_path(formats[f].file);
        REQUIRE(aiExportScene(s, formats[f].id, path, 0) == aiReturn_SUCCESS);
        veg_species_desc d = {.model = path, .up_axis = formats[f].up_axis, .scale = formats[f].scale};
        imported r = import_desc(&d);
        if (strcmp(formats[f].id, "fbx") == 0 && r.st != SY_OK) {
            /* assimp 5.2's binary FBX exporter writes block offsets its own
             * reader rejects; a clean input error is all we can ask. */
            CHECK(r.st == SY_ERR_INPUT && strstr(r.err.msg, path));
            printf("  fbx (binary): does not read back: %s\n", r.err.msg);
            continue;
        }
        CHECK_MSG(r.st == SY_OK, "%s: %s", formats[f].id, r.err.msg);
        if (r.st != SY_OK) continue;
        check_mesh(&r);
        /* Every one of these keeps the two materials apart (none merges them). */
        CHECK_MSG(r.nmat == 2, "%s: %d materials", formats[f].id, r.nmat);
        if (formats[f].names_kept && r.nmat == 2)
            CHECK_MSG(strcmp(r.mats[0].name, "Birch_Bark") == 0 && strcmp(r.mats[1].name, "Birch_Leaves") == 0,
                      "%s: %s, %s", formats[f].id, r.mats[0].name, r.mats[1].name);
        CHECK_MSG(fabs(height_of(&r.mesh) - BIRCH_HEIGHT) < 0.05, "%s: height %g", formats[f].id,
                  (double)height_of(&r.mesh));
        CHECK_MSG(veg_mesh_triangles(&r.mesh) == tris, "%s: %zu triangles", formats[f].id, veg_mesh_triangles(&r.mesh));
        float foot[2];
        foot_centre(&r.mesh, 0.01f, foot);
        CHECK_MSG(hypotf(foot[0], foot[1]) < 0.1f, "%s: foot at %g, %g", formats[f].id, (double)foot[0], (double)foot[1]);
        printf("  %s: %d materials (%s, %s), height %.3f m, %zu triangles\n", formats[f].id, r.nmat, r.mats[0].name,
               r.nmat > 1 ? r.mats[1].name : "-", (double)height_of(&r.mesh), veg_mesh_triangles(&r.mesh));
        worked++;
        release(&r);

        if (strcmp(formats[f].id, "3ds") == 0) {
            /* By default a .3ds is z up: the y-up tree then lies on its side
             * and is as tall as the OBJ is deep (z from -2.50 to 1.96). */
            d.up_axis = 0;
            r = import_desc(&d);
            CHECK(r.st == SY_OK);
            if (r.st == SY_OK) CHECK_NEAR(height_of(&r.mesh), 1.960938 + 2.501203, 0.01);
            release(&r);
            d.up_axis = 2; /* the same, said explicitly */
            r = import_desc(&d);
            CHECK(r.st == SY_OK);
            if (r.st == SY_OK) CHECK_NEAR(height_of(&r.mesh), 1.960938 + 2.501203, 0.01);
            release(&r);
        }
    }
    CHECK(worked >= 4);

    /* FBX units and axes from its global settings: a copy standing along +z,
     * marked UpAxis 2 and 100 cm per unit, comes in tall and in metres. */
    if (has_exporter("fbxa")) {
        struct aiScene *z = NULL;
        aiCopyScene(s, &z);
        REQUIRE(z && z->mRootNode);
        /* (x, y, z) -> (x, -z, y): +y becomes +z. On the root's children:
         * the FBX exporter drops the root node's own transform. */
        struct aiMatrix4x4 turn = {0};
        turn.a1 = 1, turn.b3 = -1, turn.c2 = 1, turn.d4 = 1;
        REQUIRE(z->mRootNode->mNumChildren > 0);
        for (unsigned k = 0; k < z->mRootNode->mNumChildren; k++) {
            struct aiMatrix4x4 m = turn;
            aiMultiplyMatrix4(&m, &z->mRootNode->mChildren[k]->mTransformation);
            z->mRootNode->mChildren[k]->mTransformation = m;
        }
        const char *path = test_path("birch_zup.fbx");
        REQUIRE(aiExportScene(z, "fbxa", path, 0) == aiReturn_SUCCESS);
        aiFreeScene(z);
        imported r = import_path(path);
        REQUIRE(r.st == SY_OK);
        CHECK_NEAR(height_of(&r.mesh), (1.960938 + 2.501203) / 100, 0.001); /* 1 cm per unit, lying down */
        release(&r);
        REQUIRE(fbx_set(path, "UpAxis", "2") && fbx_set(path, "UnitScaleFactor", "100"));
        r = import_path(path);
        REQUIRE(r.st == SY_OK);
        check_mesh(&r);
        CHECK_NEAR(height_of(&r.mesh), BIRCH_HEIGHT, 0.01);
        release(&r);
        /* UpAxisSign -1: the file's -z is up, so the tree hangs down... and
         * an explicit up_axis = 2 overrides the file. */
        REQUIRE(fbx_set(path, "UpAxisSign", "-1"));
        veg_species_desc d = {.model = path, .up_axis = 2};
        r = import_desc(&d);
        REQUIRE(r.st == SY_OK);
        CHECK_NEAR(height_of(&r.mesh), BIRCH_HEIGHT, 0.01);
        float foot[2];
        foot_centre(&r.mesh, 0.01f, foot);
        CHECK(hypotf(foot[0], foot[1]) < 0.1f);
        release(&r);
        r = import_path(path); /* upside down: the crown is at the bottom now */
        REQUIRE(r.st == SY_OK);
        CHECK_NEAR(height_of(&r.mesh), BIRCH_HEIGHT, 0.01);
        float lo[3], hi[3];
        veg_mesh_bounds(&r.mesh, lo, hi);
        CHECK(hi[0] - lo[0] > 3.0f);
        release(&r);
    }
    aiReleaseImport(s);
    return 0;
}

/* ---- 4. broken files ---------------------------------------------------- */

/* Each broken copy is imported in this process, where a sanitizer sees the
 * checks and assimp at work; every 32nd also through the child process,
 * which must answer the same. */
static int fuzz_one(const char *path, const void *data, size_t n, int *ok, int *bad)
{
    static unsigned calls;
    if (!test_write(path, data, n)) return 0;
    veg_species_desc d = {.model = path};
    imported r = import_flags(&d, VEG_IMPORT_IN_PROCESS);
    if (calls++ % 32 == 0) {
        imported c = import_desc(&d);
        char what[64];
        snprintf(what, sizeof what, "%zu bytes", n);
        check_same(&r, &c, what);
        release(&c);
    }
    if (r.st == SY_OK) {
        (*ok)++;
        check_mesh(&r);
    } else {
        (*bad)++;
        CHECK_MSG(r.st == SY_ERR_INPUT, "%zu bytes: status %d: %s", n, r.st, r.err.msg);
        CHECK_MSG(strstr(r.err.msg, path) != NULL, "%zu bytes: %s", n, r.err.msg);
    }
    release(&r);
    return 1;
}

static void fuzz_file(const char *name, const unsigned char *src, size_t n)
{
    const char *path = test_path(name);
    int ok = 0, bad = 0;
    size_t lengths = 0;
    for (size_t len = 0; len < n && len <= 512; len++, lengths++) fuzz_one(path, src, len, &ok, &bad);
    for (int k = 0; k < 300; k++, lengths++) fuzz_one(path, src, 512 + (n - 512) * (size_t)k / 300, &ok, &bad);
    unsigned char *copy = malloc(n);
    sy_rng rng;
    sy_rng_init(&rng, 11, 0);
    int corrupt = 0;
    for (int k = 0; k < 300; k++, corrupt++) {
        memcpy(copy, src, n);
        /* Early positions hit headers and chunk tables, the rest anywhere. */
        size_t at = k < 100 ? (size_t)k * 3 % (n < 600 ? n : 600) : sy_rng_below(&rng, (uint32_t)n);
        int count = 1 + (int)sy_rng_below(&rng, 4);
        for (int j = 0; j < count && at + (size_t)j < n; j++)
            copy[at + (size_t)j] = (unsigned char)(k & 1 ? copy[at + (size_t)j] ^ 0xFF : sy_rng_below(&rng, 256));
        fuzz_one(path, copy, n, &ok, &bad);
    }
    free(copy);
    printf("  %s: %zu truncations and %d corruptions: %d imported, %d rejected\n", name, lengths, corrupt, ok, bad);
}

static int t_broken_files(void)
{
    void *obj;
    size_t nobj;
    sy_error e = {0};
    REQUIRE(sy_file_read(BIRCH, &obj, &nobj, &e) == SY_OK);
    /* The material file beside the broken copies, as beside the original. */
    void *mtl;
    size_t nmtl;
    REQUIRE(sy_file_read(BIRCH_DIR "Birch_1.mtl", &mtl, &nmtl, &e) == SY_OK);
    REQUIRE(test_write(test_path("Birch_1.mtl"), mtl, nmtl));
    sy_free(mtl);
    fuzz_file("broken.obj", obj, nobj);
    sy_free(obj);

    if (has_exporter("glb2")) {
        const struct aiScene *s = aiImportFile(BIRCH, 0);
        REQUIRE(s);
        const char *glb = test_path("whole.glb");
        REQUIRE(aiExportScene(s, "glb2", glb, 0) == aiReturn_SUCCESS);
        aiReleaseImport(s);
        void *data;
        size_t n;
        REQUIRE(sy_file_read(glb, &data, &n, &e) == SY_OK);
        fuzz_file("broken.glb", data, n);
        sy_free(data);
    }

    /* Empty, not a model, missing. */
    const char *empty = test_path("empty.obj");
    REQUIRE(test_write(empty, "", 0));
    imported r = import_path(empty);
    CHECK(r.st == SY_ERR_INPUT && strstr(r.err.msg, empty));
    printf("  empty: %s\n", r.err.msg);
    const char *hello = test_path("x.obj");
    REQUIRE(test_write(hello, "hello\n", 6));
    r = import_path(hello);
    CHECK(r.st == SY_ERR_INPUT && strstr(r.err.msg, hello));
    printf("  hello: %s\n", r.err.msg);
    const char *missing = test_path("no_such_tree.obj");
    r = import_path(missing);
    CHECK(r.st == SY_ERR_INPUT && strstr(r.err.msg, missing));
    printf("  missing: %s\n", r.err.msg);
    /* A model made of lines only has nothing to draw. */
    const char *lines = test_path("lines.obj");
    const char *txt = "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\n";
    REQUIRE(test_write(lines, txt, strlen(txt)));
    r = import_path(lines);
    CHECK(r.st == SY_ERR_INPUT && strstr(r.err.msg, lines));
    printf("  lines only: %s\n", r.err.msg);
    /* Faces naming vertices the file does not have: the line is named. */
    static const struct {
        const char *text, *where;
        sy_status st;
    } faces[] = {
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 4\n", ":5:", SY_ERR_INPUT},
        {"v 0 0 0\nv 1 0 0\nf 1 2 -3\nv 0 1 0\n", ":3:", SY_ERR_INPUT},
        {"# relative indices\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf -3/1 -2/2 -1/3\n", NULL, SY_OK},
        {"v 0 0 0\nv 1 0 0\nf 1//1 2//1 3//1 \\\n 4\nv 0 1 0\nv 0 2 0\n", NULL, SY_OK},
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 \\\n 4 # a continued line\n", ":4:", SY_ERR_INPUT},
        /* assimp would skip this vertex (a vertical tab does not split numbers), shifting the indices after it */
        {"v 0 0 0\nv 1\v0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\n", ":2:", SY_ERR_INPUT},
        {"v 0 0 0 1 0.5 0.25\nv 1 0 0 1\nv 0 1 0\nf 1 2 3\n", NULL, SY_OK}, /* 6 numbers: a colour; 4: w */
        {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 # 9\n", NULL, SY_ERR_INPUT}, /* assimp 5.2 takes no comment here */
    };
    for (size_t k = 0; k < sizeof faces / sizeof faces[0]; k++) {
        char p[512];
        snprintf(p, sizeof p, "%s", test_path("faces.obj"));
        REQUIRE(test_write(p, faces[k].text, strlen(faces[k].text)));
        r = import_path(p);
        CHECK_MSG(r.st == faces[k].st, "case %zu: %s", k, r.err.msg);
        if (faces[k].where) CHECK_MSG(strstr(r.err.msg, p) && strstr(r.err.msg, faces[k].where), "%s", r.err.msg);
        if (k == 0) printf("  bad face: %s\n", r.err.msg);
        release(&r);
    }
    /* A folder is not a model either. */
    r = import_path(test_dir());
    CHECK(r.st == SY_ERR_INPUT);
    /* Bad descriptor values are input errors. */
    veg_species_desc d = {.model = BIRCH, .up_axis = 3};
    r = import_desc(&d);
    CHECK(r.st == SY_ERR_INPUT && strstr(r.err.msg, "up_axis"));
    d = (veg_species_desc){.model = BIRCH, .scale = -1};
    r = import_desc(&d);
    CHECK(r.st == SY_ERR_INPUT && strstr(r.err.msg, "scale"));
    d = (veg_species_desc){.model = BIRCH, .weight_channel = "x"};
    r = import_desc(&d);
    CHECK(r.st == SY_ERR_INPUT && strstr(r.err.msg, "weight_channel"));
    return 0;
}

/* ---- textures named by the file -------------------------------------------- */

static void write_rgba(const char *path, int w, int h, int alpha_left)
{
    sy_image img;
    sy_error e = {0};
    if (sy_image_alloc(&img, w, h, 4, 8, &e) != SY_OK) return;
    unsigned char *p = img.pixels;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            unsigned char *t = p + 4 * (y * w + x);
            t[0] = (unsigned char)(40 * x), t[1] = (unsigned char)(30 * y), t[2] = 200;
            t[3] = x < w / 2 ? (unsigned char)alpha_left : 255;
        }
    CHECK(sy_image_write_png(path, &img, &e) == SY_OK);
    sy_image_free(&img);
}

static const char quad_obj[] = "mtllib quad.mtl\n"
                               "v 0 0 0\nv 1 0 0\nv 1 2 0\nv 0 2 0\n"
                               "v 3 0 0\nv 4 0 0\nv 4 2 0\nv 3 2 0\n"
                               "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                               "usemtl Stem\nf 1/1 2/2 3/3 4/4\n"
                               "usemtl Blade\nf 5/1 6/2 7/3 8/4\n";

static int t_material_textures(void)
{
    char obj[512]; /* test_path's buffers are reused */
    snprintf(obj, sizeof obj, "%s", test_path("quad.obj"));
    REQUIRE(test_write(obj, quad_obj, strlen(quad_obj)));
    write_rgba(test_path("stem.png"), 2, 2, 255);
    write_rgba(test_path("blade.png"), 8, 4, 255);
    /* A texture beside the model, and one named by a path from the artist's
     * machine that exists only by its file name beside the model. */
    const char *mtl = "newmtl Stem\nKd 0.5 0.25 1\nmap_Kd stem.png\n"
                      "newmtl Blade\nKd 1 1 1\nd 0.5\nmap_Kd C:\\art\\trees\\blade.png\n";
    REQUIRE(test_write(test_path("quad.mtl"), mtl, strlen(mtl)));
    imported r = import_path(obj);
    REQUIRE(r.st == SY_OK);
    check_mesh(&r);
    REQUIRE(r.nmat == 2);
    CHECK(strcmp(r.mats[0].name, "Stem") == 0 && strcmp(r.mats[1].name, "Blade") == 0);
    CHECK_NEAR(r.mats[0].color[0], 0.5, 1e-6);
    CHECK_NEAR(r.mats[0].color[1], 0.25, 1e-6);
    CHECK_NEAR(r.mats[0].color[2], 1.0, 1e-6);
    CHECK(r.mats[0].texture.width == 2 && !r.mats[0].alpha_cutout && r.mats[0].two_sided);
    CHECK(r.mats[1].texture.width == 8 && r.mats[1].texture.height == 4);
    CHECK(r.mats[1].alpha_cutout && r.mats[1].two_sided && r.mats[1].foliage); /* d 0.5 */
    CHECK(veg_mesh_triangles(&r.mesh) == 4);
    /* v flipped: the vertex at the bottom (y = 0, vt v = 0) reads the image's last row. */
    int flipped = 0;
    for (size_t k = 0; k < r.mesh.vertex_count; k++) {
        const veg_vertex *v = &r.mesh.vertices[k];
        flipped += (v->pos[1] < 0.01f && v->uv[1] == 1.0f) || (v->pos[1] > 1.99f && v->uv[1] == 0.0f);
    }
    CHECK(flipped == 8);
    release(&r);

    /* A binding overrides the file's texture; a texture with alpha makes a card. */
    write_rgba(test_path("holes.png"), 4, 4, 0);
    veg_texture_binding b[] = {{"Stem", test_path("holes.png")}};
    veg_species_desc d = {.model = obj, .textures = b, .texture_count = 1};
    r = import_desc(&d);
    REQUIRE(r.st == SY_OK);
    CHECK(r.mats[0].texture.width == 4 && r.mats[0].alpha_cutout && r.mats[0].two_sided && r.mats[0].foliage);
    release(&r);

    /* 16-bit images become 8-bit textures. */
    sy_image g;
    sy_error e = {0};
    REQUIRE(sy_image_alloc(&g, 3, 2, 1, 16, &e) == SY_OK);
    for (int k = 0; k < 6; k++) ((uint16_t *)g.pixels)[k] = (uint16_t)(k * 13000);
    const char *g16 = test_path("grey16.png");
    REQUIRE(sy_image_write_png(g16, &g, &e) == SY_OK);
    sy_image_free(&g);
    veg_texture_binding b16[] = {{"Stem", g16}};
    d.textures = b16;
    r = import_desc(&d);
    REQUIRE(r.st == SY_OK);
    REQUIRE(r.mats[0].texture.width == 3 && r.mats[0].texture.height == 2);
    for (int k = 0; k < 6; k++) {
        CHECK_NEAR(r.mats[0].texture.pixels[4 * k], k * 13000 / 257.0, 0.51);
        CHECK(r.mats[0].texture.pixels[4 * k + 3] == 255);
    }
    CHECK(!r.mats[0].alpha_cutout);
    release(&r);

    /* A texture the material names but that is not there. */
    const char *mtl2 = "newmtl Stem\nmap_Kd gone/nothing.png\nnewmtl Blade\nmap_Kd blade.png\n";
    REQUIRE(test_write(test_path("quad.mtl"), mtl2, strlen(mtl2)));
    r = import_path(obj);
    CHECK(r.st == SY_ERR_INPUT);
    CHECK_MSG(strstr(r.err.msg, obj) && strstr(r.err.msg, "'Stem'") && strstr(r.err.msg, "'gone/nothing.png'"), "%s",
              r.err.msg);
    printf("  missing map_Kd: %s\n", r.err.msg);
    return 0;
}

/* Materials that name no texture find an image named after them beside
 * the model or in its textures/ folder, in any case; a name that goes on
 * after the material's counts when it is the only one. */
static int t_textures_by_name(void)
{
    char dir[512], obj[600], sub[600], p[700];
    snprintf(dir, sizeof dir, "%s", test_path("named"));
    REQUIRE(mkdir(dir, 0700) == 0);
    snprintf(sub, sizeof sub, "%s/textures", dir);
    REQUIRE(mkdir(sub, 0700) == 0);
    snprintf(obj, sizeof obj, "%s/quad.obj", dir);
    REQUIRE(test_write(obj, quad_obj, strlen(quad_obj)));
    const char *mtl = "newmtl Stem\nKd 0.5 0.25 1\nnewmtl Blade\nKd 1 1 1\n";
    snprintf(p, sizeof p, "%s/quad.mtl", dir);
    REQUIRE(test_write(p, mtl, strlen(mtl)));
    snprintf(p, sizeof p, "%s/STEM.PNG", sub);
    write_rgba(p, 2, 2, 255);
    snprintf(p, sizeof p, "%s/Blade_green.png", dir);
    write_rgba(p, 8, 4, 255);
    snprintf(p, sizeof p, "%s/Bladeless.png", dir); /* another word, not Blade's */
    write_rgba(p, 16, 16, 255);
    imported r = import_path(obj);
    REQUIRE(r.st == SY_OK);
    REQUIRE(r.nmat == 2);
    CHECK_MSG(r.mats[0].texture.width == 2 && r.mats[0].texture.height == 2, "Stem got %dx%d",
              r.mats[0].texture.width, r.mats[0].texture.height);
    CHECK_NEAR(r.mats[0].color[1], 0.25, 1e-6); /* the colour still multiplies it */
    CHECK_MSG(r.mats[1].texture.width == 8 && r.mats[1].texture.height == 4, "Blade got %dx%d",
              r.mats[1].texture.width, r.mats[1].texture.height);
    CHECK(r.mats[1].texture.pixels[4 * 3] == 40 * 3); /* the image's own texels */
    release(&r);

    /* The exact name wins over a longer one; alpha in it makes a card. */
    snprintf(p, sizeof p, "%s/blade.png", dir);
    write_rgba(p, 4, 4, 0);
    r = import_path(obj);
    REQUIRE(r.st == SY_OK && r.nmat == 2);
    CHECK(r.mats[1].texture.width == 4 && r.mats[1].alpha_cutout && r.mats[1].two_sided);
    release(&r);

    /* Two longer names and no exact one: neither is guessed. */
    REQUIRE(remove(p) == 0);
    snprintf(p, sizeof p, "%s/Blade-dry.png", dir);
    write_rgba(p, 8, 8, 255);
    r = import_path(obj);
    REQUIRE(r.st == SY_OK && r.nmat == 2);
    CHECK(r.mats[1].texture.width == 4 && r.mats[1].texture.height == 4 && r.mats[1].texture.pixels[0] == 255);
    CHECK(r.mats[0].texture.width == 2);
    release(&r);

    /* A binding beats a file named after the material. */
    write_rgba(test_path("holes.png"), 4, 4, 0);
    veg_texture_binding b[] = {{"Stem", test_path("holes.png")}};
    veg_species_desc d = {.model = obj, .textures = b, .texture_count = 1};
    r = import_desc(&d);
    REQUIRE(r.st == SY_OK && r.nmat == 2);
    CHECK(r.mats[0].texture.width == 4 && r.mats[0].alpha_cutout);
    release(&r);

    /* A file named after the material that is no image is an input error naming it. */
    snprintf(p, sizeof p, "%s/stem.png", dir);
    REQUIRE(test_write(p, "not an image", 12));
    r = import_path(obj);
    CHECK(r.st == SY_ERR_INPUT);
    CHECK_MSG(strstr(r.err.msg, "'Stem'") && strstr(r.err.msg, "stem.png"), "%s", r.err.msg);
    printf("  named texture that is no image: %s\n", r.err.msg);
    return 0;
}

/* The birch as a species: LOD1 is the cheapest reduction whose outline
 * keeps 0.85 of LOD0's (the default bound, as for the built-ins), and it
 * saves triangles. */
static int t_birch_lod1(void)
{
    veg_species_desc d = {.name = "birch", .model = BIRCH};
    veg_species *sp = NULL;
    sy_error e = {0};
    REQUIRE(veg_species_create(&d, &sp, &e) == SY_OK);
    size_t t0 = veg_mesh_triangles(&sp->lod[0][0]), t1 = veg_mesh_triangles(&sp->lod[0][1]);
    printf("  birch: LOD1 %zu of %zu triangles, outline %.2f\n", t1, t0, (double)sp->lod1_silhouette);
    CHECK(sp->lod1_silhouette >= 0.85f && t1 < t0 * 3 / 4);
    veg_species_destroy(sp);
    return 0;
}

/* A glTF whose texture is inside the file: assimp hands it over as "*0". */
static size_t b64(const unsigned char *in, size_t n, char *out)
{
    static const char al[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    size_t o = 0;
    for (size_t i = 0; i < n; i += 3) {
        uint32_t v = (uint32_t)in[i] << 16 | (i + 1 < n ? (uint32_t)in[i + 1] << 8 : 0) | (i + 2 < n ? in[i + 2] : 0);
        out[o++] = al[v >> 18 & 63];
        out[o++] = al[v >> 12 & 63];
        out[o++] = i + 1 < n ? al[v >> 6 & 63] : '=';
        out[o++] = i + 2 < n ? al[v & 63] : '=';
    }
    out[o] = '\0';
    return o;
}

static int t_embedded_texture(void)
{
    sy_image img;
    sy_error e = {0};
    REQUIRE(sy_image_alloc(&img, 8, 8, 4, 8, &e) == SY_OK);
    for (int k = 0; k < 64; k++) {
        unsigned char *t = (unsigned char *)img.pixels + 4 * k;
        t[0] = 10, t[1] = 200, t[2] = 30, t[3] = k % 8 < 4 ? 0 : 255;
    }
    void *png;
    size_t npng;
    REQUIRE(sy_image_encode_png(&img, &png, &npng, &e) == SY_OK);
    sy_image_free(&img);

    unsigned char buf[66];
    const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 2, 0}, uv[6] = {0.25f, 1, 0.75f, 1, 0.25f, 0};
    const uint16_t idx[3] = {0, 1, 2};
    memcpy(buf, pos, 36);
    memcpy(buf + 36, uv, 24);
    memcpy(buf + 60, idx, 6);
    char *json = malloc(4 * npng + 4096), bin64[100];
    char *png64 = malloc(4 * npng / 3 + 8);
    b64(png, npng, png64);
    b64(buf, sizeof buf, bin64);
    sy_free(png);
    int len = sprintf(
        json,
        "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],"
        "\"nodes\":[{\"mesh\":0,\"translation\":[5,1,-2]}],"
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"TEXCOORD_0\":1},\"indices\":2,\"material\":0}]}],"
        "\"materials\":[{\"name\":\"Card\",\"pbrMetallicRoughness\":{\"baseColorTexture\":{\"index\":0}}}],"
        "\"textures\":[{\"source\":0}],\"images\":[{\"uri\":\"data:image/png;base64,%s\"}],"
        "\"buffers\":[{\"byteLength\":66,\"uri\":\"data:application/octet-stream;base64,%s\"}],"
        "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":36,"
        "\"byteLength\":24},{\"buffer\":0,\"byteOffset\":60,\"byteLength\":6}],"
        "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],"
        "\"max\":[1,2,0]},{\"bufferView\":1,\"componentType\":5126,\"count\":3,\"type\":\"VEC2\"},"
        "{\"bufferView\":2,\"componentType\":5123,\"count\":3,\"type\":\"SCALAR\"}]}",
        png64, bin64);
    free(png64);
    const char *path = test_path("card.gltf");
    REQUIRE(test_write(path, json, (size_t)len));
    free(json);
    imported r = import_path(path);
    REQUIRE(r.st == SY_OK);
    check_mesh(&r);
    REQUIRE(r.nmat == 1);
    CHECK(strcmp(r.mats[0].name, "Card") == 0);
    CHECK(r.mats[0].texture.width == 8 && r.mats[0].texture.height == 8);
    CHECK(r.mats[0].alpha_cutout && r.mats[0].two_sided); /* from the texture's alpha alone */
    CHECK(r.mats[0].texture.pixels[1] == 200 && r.mats[0].texture.pixels[4 * 7 + 3] == 255);
    CHECK_NEAR(veg_texture_coverage(&r.mats[0].texture, 0), 0.5, 1e-6);
    CHECK_NEAR(height_of(&r.mesh), 2.0, 1e-5);
    /* glTF's v = 0 is already the image's top row: the UVs come through as written. */
    for (size_t k = 0; k < r.mesh.vertex_count; k++) {
        const veg_vertex *v = &r.mesh.vertices[k];
        float want = v->pos[1] > 1.0f ? 0.0f : 1.0f;
        CHECK_NEAR(v->uv[1], want, 1e-6);
    }
    release(&r);
    return 0;
}

/* ---- 5. hostile glTF files and the child process ----------------------------- */

#define FUZZ_DIR SYLVA_SOURCE_DIR "/tests/data/fuzz/"

#if defined(__SANITIZE_ADDRESS__)
#define TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TEST_ASAN 1
#endif
#endif
#ifndef TEST_ASAN
#define TEST_ASAN 0
#endif

/* One triangle in a GLB: positions (36 bytes) and indices (6, padded to 8). */
static const char tri_json[] =
    "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
    "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1,\"material\":0}]}],"
    "\"materials\":[{\"name\":\"Bark\"}],\"buffers\":[{\"byteLength\":44}],"
    "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":6}],"
    "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,2,0]},"
    "{\"bufferView\":1,\"componentType\":5123,\"count\":3,\"type\":\"SCALAR\"}]}";

static void tri_bin(unsigned char bin[44])
{
    const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 2, 0};
    const uint16_t idx[4] = {0, 1, 2, 0};
    memcpy(bin, pos, 36);
    memcpy(bin + 36, idx, 8);
}

static void put_u32(unsigned char *p, uint32_t v)
{
    for (int k = 0; k < 4; k++) p[k] = (unsigned char)(v >> (8 * k));
}

/* A GLB of that JSON (first `from` replaced by `to`) and the triangle's
 * bytes; returns its size. */
static size_t make_glb(unsigned char *out, const char *from, const char *to)
{
    char json[4096];
    const char *at = from ? strstr(tri_json, from) : NULL;
    if (from && !at) {
        fprintf(stderr, "test: '%s' is not in the JSON\n", from);
        test_failures++;
    }
    if (at) snprintf(json, sizeof json, "%.*s%s%s", (int)(at - tri_json), tri_json, to, at + strlen(from));
    else snprintf(json, sizeof json, "%s", tri_json);
    size_t jn = strlen(json);
    while (jn % 4) json[jn++] = ' ';
    size_t n = 12 + 8 + jn + 8 + 44;
    memcpy(out, "glTF", 4);
    put_u32(out + 4, 2);
    put_u32(out + 8, (uint32_t)n);
    put_u32(out + 12, (uint32_t)jn);
    memcpy(out + 16, "JSON", 4);
    memcpy(out + 20, json, jn);
    put_u32(out + 20 + jn, 44);
    memcpy(out + 24 + jn, "BIN\0", 4);
    tri_bin(out + 28 + jn);
    return n;
}

static int t_hostile_gltf(void)
{
    /* The fuzzer's crashers, refused by the checks before assimp sees them. */
    static const struct {
        const char *file, *want;
    } crashers[] = {
        {FUZZ_DIR "assimp-glb-segv-strcmp.glb", "accessors[1] has no componentType"},
        {FUZZ_DIR "assimp-glb-20bytes-malloc-4GiB.glb", "the GLB header says 1008 bytes but the file has 20"},
    };
    for (size_t k = 0; k < 2; k++) {
        imported r = import_path(crashers[k].file);
        CHECK_MSG(r.st == SY_ERR_INPUT && strstr(r.err.msg, crashers[k].file) && strstr(r.err.msg, crashers[k].want),
                  "%s", r.err.msg);
        printf("  %s\n", r.err.msg);
        release(&r);
    }

    unsigned char glb[8192];
    const char *path = test_path("tri.glb");
    size_t n = make_glb(glb, NULL, NULL);
    REQUIRE(test_write(path, glb, n));
    imported r = import_path(path);
    CHECK_MSG(r.st == SY_OK, "%s", r.err.msg);
    REQUIRE(r.st == SY_OK);
    check_mesh(&r);
    CHECK(veg_mesh_triangles(&r.mesh) == 1 && r.nmat == 1 && strcmp(r.mats[0].name, "Bark") == 0);
    release(&r);

    /* Each breaks one rule of the structure; the message says which. */
    static const struct {
        const char *from, *to, *want;
    } bad[] = {
        {"\"componentType\":5123,", "", "accessors[1] has no componentType"},
        {"\"componentType\":5123", "\"componentType\":5124", "accessors[1].componentType 5124 is none of glTF's"},
        {"\"type\":\"VEC3\"", "\"type\":\"VEC7\"", "accessors[0].type must be SCALAR"},
        {"\"count\":3,\"type\":\"SCALAR\"", "\"count\":4,\"type\":\"SCALAR\"",
         "accessors[1]: 4 elements of 2 bytes from byte 0 need more than bufferViews[1]'s 6 bytes"},
        {"{\"bufferView\":1,\"componentType\":5123,\"count\":3,", "{\"componentType\":5123,\"count\":100000000,",
         "accessors[1]: 100000000 elements and no bufferView"},
        {"\"byteOffset\":36,\"byteLength\":6", "\"byteOffset\":40,\"byteLength\":6",
         "bufferViews[1]: bytes 40..46 lie outside buffers[0]'s 44"},
        {"\"byteLength\":44", "\"byteLength\":48", "buffers[0].byteLength is 48 but the binary chunk holds 44 bytes"},
        {"\"POSITION\":0", "\"POSITION\":7", "attributes.POSITION is no index of the file's 2 accessors"},
        {"\"material\":0", "\"material\":1", "material = 1, but the file has 1 materials"},
        {"\"scene\":0", "\"scene\":3", "scene = 3, but the file has 1 scenes"},
        {"\"nodes\":[{\"mesh\":0}]", "\"nodes\":[{\"mesh\":0,\"children\":[1]},{\"children\":[0]}]",
         "is its own ancestor"},
        {"\"nodes\":[{\"mesh\":0}]", "\"nodes\":[{\"mesh\":0,\"children\":[1]},{},{\"children\":[1]}]",
         "nodes[1] is a child twice over"},
        {"\"nodes\":[{\"mesh\":0}]", "\"nodes\":[{\"mesh\":0,\"children\":[0]}]", "nodes[0] is its own child"},
        {"\"SCALAR\"}", "\"SCALAR\",\"sparse\":{\"count\":2,\"indices\":{\"bufferView\":1,\"byteOffset\":4,"
         "\"componentType\":5123},\"values\":{\"bufferView\":1}}}",
         "accessors[1].sparse.indices: 2 elements of 2 bytes from byte 4 need more than bufferViews[1]'s 6 bytes"},
        {"\"version\":\"2.0\"", "\"generator\":\"x\"", "no asset.version"},
        {"\"accessors\":[", "\"accessors\":{", "its JSON has"},
        {"{\"name\":\"Bark\"}",
         "{\"name\":\"Bark\",\"extras\":[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[["
         "]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]}",
         "nested too deep"},
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        n = make_glb(glb, bad[k].from, bad[k].to);
        REQUIRE(test_write(path, glb, n));
        r = import_path(path);
        CHECK_MSG(r.st == SY_ERR_INPUT && strstr(r.err.msg, path) && strstr(r.err.msg, bad[k].want), "case %zu: %s", k,
                  r.err.msg);
        release(&r);
    }
    /* A member name is read as a JSON reader reads it, escapes and all. */
    n = make_glb(glb, "\"componentType\":5123", "\"\\u0063omponentType\":5123");
    REQUIRE(test_write(path, glb, n));
    r = import_path(path);
    CHECK_MSG(r.st == SY_OK, "%s", r.err.msg);
    release(&r);
    n = make_glb(glb, "\"componentType\":5123", "\"\\u0063omponentTyp\":5123");
    REQUIRE(test_write(path, glb, n));
    r = import_path(path);
    CHECK_MSG(r.st == SY_ERR_INPUT && strstr(r.err.msg, "accessors[1] has no componentType"), "%s", r.err.msg);
    release(&r);

    /* The container: its header and chunks against the file's size. */
    size_t good = make_glb(glb, NULL, NULL);
    static const struct {
        int at;        /* byte to set (a little-endian u32), or -1 to add 4 bytes at the end */
        uint32_t value;
        const char *want;
    } box[] = {
        {4, 3, "GLB version 3"},
        {8, 4000, "the GLB header says 4000 bytes but the file has"},
        {12, 4000, "GLB chunk 0 at byte 12 says 4000 bytes but"},
        {16, 0x4E4942, "the first GLB chunk is not JSON"},
        {-1, 0, "a header of 4 bytes, not 8"},
    };
    for (size_t k = 0; k < sizeof box / sizeof box[0]; k++) {
        n = make_glb(glb, NULL, NULL);
        if (box[k].at >= 0) put_u32(glb + box[k].at, box[k].value);
        else {
            memset(glb + n, 0, 4);
            n += 4;
            put_u32(glb + 8, (uint32_t)n);
        }
        REQUIRE(test_write(path, glb, n));
        r = import_path(path);
        CHECK_MSG(r.st == SY_ERR_INPUT && strstr(r.err.msg, path) && strstr(r.err.msg, box[k].want), "case %zu: %s", k,
                  r.err.msg);
        release(&r);
    }
    /* Cut at every length: each a clean refusal, none reaches assimp. */
    make_glb(glb, NULL, NULL);
    int refused = 0;
    for (size_t len = 0; len < good; len++) {
        REQUIRE(test_write(path, glb, len));
        r = import_flags(&(veg_species_desc){.model = path}, VEG_IMPORT_IN_PROCESS);
        refused += r.st == SY_ERR_INPUT && (len < 4 || strstr(r.err.msg, "GLB"));
        release(&r);
    }
    CHECK_MSG(refused == (int)good, "%d of %zu cut copies refused as GLB files", refused, good);
    /* A GLB under another name is checked all the same: assimp finds it by its magic. */
    const char *other = test_path("tri.model");
    n = make_glb(glb, "\"componentType\":5123,", "");
    REQUIRE(test_write(other, glb, n));
    r = import_path(other);
    CHECK_MSG(r.st == SY_ERR_INPUT && strstr(r.err.msg, "accessors[1] has no componentType"), "%s", r.err.msg);
    release(&r);

    /* .gltf text: buffers in data uris and in files beside it. */
    unsigned char bin[44];
    tri_bin(bin);
    char b64bin[80], json[4096];
    b64(bin, sizeof bin, b64bin);
    static const struct {
        const char *uri;
        int bytes; /* written to the buffer file, -1 none */
        const char *want; /* NULL: imports */
    } text[] = {
        {"data:application/octet-stream;base64,", -1, NULL},
        {"data:application/octet-stream;base64,AAAA", -1, "buffers[0].byteLength is 44 but its data uri holds 3 bytes"},
        {"tri data.bin", 44, NULL},
        /* Decoded or not, as assimp versions differ: not refused by the checks. */
        {"tri%20data.bin", 44, "?"},
        {"tri data.bin", 40, "buffers[0].byteLength is 44 but "},
        {"missing.bin", -1, "buffers[0].uri: cannot open "},
    };
    const char *gltf = test_path("tri.gltf"), *binfile = test_path("tri data.bin");
    for (size_t k = 0; k < sizeof text / sizeof text[0]; k++) {
        char uri[200];
        snprintf(uri, sizeof uri, "%s%s", text[k].uri, strcmp(text[k].uri, "data:application/octet-stream;base64,") ? "" : b64bin);
        char with_uri[300];
        snprintf(with_uri, sizeof with_uri, "\"byteLength\":44,\"uri\":\"%s\"", uri);
        const char *at = strstr(tri_json, "\"byteLength\":44");
        snprintf(json, sizeof json, "%.*s%s%s", (int)(at - tri_json), tri_json, with_uri, at + strlen("\"byteLength\":44"));
        REQUIRE(test_write(gltf, json, strlen(json)));
        remove(binfile);
        if (text[k].bytes >= 0) REQUIRE(test_write(binfile, bin, (size_t)text[k].bytes));
        r = import_path(gltf);
        if (!text[k].want) {
            CHECK_MSG(r.st == SY_OK, "case %zu: %s", k, r.err.msg);
            if (r.st == SY_OK) CHECK(veg_mesh_triangles(&r.mesh) == 1);
        } else if (text[k].want[0] == '?') {
            CHECK_MSG(r.st == SY_OK || (r.st == SY_ERR_INPUT && !strstr(r.err.msg, "buffers[0]")), "case %zu: %s", k,
                      r.err.msg);
        } else {
            CHECK_MSG(r.st == SY_ERR_INPUT && strstr(r.err.msg, gltf) && strstr(r.err.msg, text[k].want), "case %zu: %s",
                      k, r.err.msg);
        }
        release(&r);
    }
    remove(binfile);
    return 0;
}

/* The child process: what it hands back, and how it dies. */
static int t_isolation(void)
{
    /* The same import in this process and in the child, to the byte. */
    veg_species_desc d = {.model = BIRCH, .textures = birch_bindings, .texture_count = 2};
    imported a = import_flags(&d, VEG_IMPORT_IN_PROCESS), b = import_desc(&d);
    REQUIRE(a.st == SY_OK);
    check_same(&a, &b, "birch");
    CHECK(a.mats[1].texture.width > 4); /* the bound textures, not white */
    release(&a);
    release(&b);
    d = (veg_species_desc){.model = BIRCH, .textures = birch_bindings, .texture_count = 1, .weight_channel = "r"};
    a = import_flags(&d, VEG_IMPORT_IN_PROCESS), b = import_desc(&d);
    CHECK(a.st == SY_ERR_INPUT);
    check_same(&a, &b, "birch without colours");
    release(&a);
    release(&b);

    /* Past the checks, assimp meets the crashers themselves: it dies or
     * runs out of its memory in the child, and the caller gets an input
     * error naming the file instead of a crash or a 4 GiB allocation. */
    static const char *const crashers[] = {FUZZ_DIR "assimp-glb-segv-strcmp.glb",
                                           FUZZ_DIR "assimp-glb-20bytes-malloc-4GiB.glb"};
    for (int k = 0; k < 2; k++) {
        d = (veg_species_desc){.model = crashers[k]};
        double t0 = sy_time_now();
        imported r = import_flags(&d, VEG_IMPORT_NO_PRECHECK);
        double took = sy_time_now() - t0;
        /* Under AddressSanitizer an allocation past the child's limit ends
         * it with the sanitizer's report and status 1, which the parent
         * cannot tell from a finding in sylva's own code: a runtime error. */
        int asan_limit = TEST_ASAN && k == 1 && r.st == SY_ERR_RUNTIME && strstr(r.err.msg, "ended with status 1");
        CHECK_MSG((r.st == SY_ERR_INPUT || asan_limit) && strstr(r.err.msg, crashers[k]), "%s", r.err.msg);
        CHECK_MSG(strstr(r.err.msg, "crashed") || strstr(r.err.msg, "cannot import the model") || asan_limit, "%s",
                  r.err.msg);
        CHECK_MSG(took < 30.0, "%.1f s", took);
        printf("  unchecked, %.2f s: %s\n", took, r.err.msg);
        release(&r);
    }
    /* This process is intact and still imports. */
    a = import_path(BIRCH);
    CHECK(a.st == SY_OK);
    release(&a);
    return 0;
}

/* ---- 6. weights from vertex colours ------------------------------------------ */

static int t_weight_channel(void)
{
    const char *obj = "v 0 0 0 0.1 0.2 0.3\n"
                      "v 1 0 0 0.4 0.5 0.6\n"
                      "v 0 1 0 0.7 0.8 0.9\n"
                      "v 1 1 0 1.0 0.25 0.0\n"
                      "f 1 2 3\nf 2 4 3\n";
    const char *path = test_path("coloured.obj");
    REQUIRE(test_write(path, obj, strlen(obj)));
    static const float want_g[4] = {0.2f, 0.5f, 0.8f, 0.25f}, want_r[4] = {0.1f, 0.4f, 0.7f, 1.0f};
    for (int pass = 0; pass < 2; pass++) {
        veg_species_desc d = {.model = path, .weight_channel = pass ? "r" : "g"};
        imported r = import_desc(&d);
        REQUIRE(r.st == SY_OK);
        CHECK(r.weights_set == 1);
        check_mesh(&r);
        CHECK(r.mesh.vertex_count == 4 && veg_mesh_triangles(&r.mesh) == 2);
        for (size_t k = 0; k < r.mesh.vertex_count; k++) {
            const veg_vertex *v = &r.mesh.vertices[k];
            /* The base moved to x = 0.5 (the lowest 5% is the bottom edge). */
            int i = (v->pos[0] > 0.0f) + 2 * (v->pos[1] > 0.5f);
            CHECK_NEAR(v->weight, pass ? want_r[i] : want_g[i], 1e-6);
            CHECK(v->flutter == 0.0f);
        }
        CHECK(!r.mats[0].vertex_colors); /* the colours are weights here */
        release(&r);
    }
    /* Without a weight channel the colours are the plant's own. */
    veg_species_desc d = {.model = path};
    imported r = import_desc(&d);
    REQUIRE(r.st == SY_OK);
    CHECK(r.weights_set == 0 && r.mesh.vertices[0].weight == 1.0f);
    CHECK(r.nmat == 1 && r.mats[0].vertex_colors);
    for (size_t k = 0; k < r.mesh.vertex_count; k++) {
        const veg_vertex *v = &r.mesh.vertices[k];
        int i = (v->pos[0] > 0.0f) + 2 * (v->pos[1] > 0.5f);
        CHECK_NEAR(v->color[1], 255.0 * want_g[i], 0.51);
        CHECK_NEAR(v->color[0], 255.0 * want_r[i], 0.51);
        CHECK(v->color[3] == 255);
    }
    release(&r);
    d = (veg_species_desc){.model = BIRCH, .weight_channel = "r"};
    r = import_desc(&d);
    CHECK(r.st == SY_ERR_INPUT && strstr(r.err.msg, BIRCH) && strstr(r.err.msg, "colour"));
    printf("  no colours: %s\n", r.err.msg);
    return 0;
}

/* A model without normals keeps its hard edges: the normals made for it
 * are smoothed only across edges under 60 degrees (as a modelling tool's
 * default smoothing angle), so a cube stays a cube of flat faces, not a
 * ball shaded through its corners, while a 16-sided column (faces 22.5
 * degrees apart) still shades round. */
static int t_hard_edges_without_normals(void)
{
    const char *cube = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                       "f 1 4 3\nf 1 3 2\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\n"
                       "f 4 8 7\nf 4 7 3\nf 1 5 8\nf 1 8 4\nf 2 3 7\nf 2 7 6\n";
    const char *path = test_path("cube_no_normals.obj");
    REQUIRE(test_write(path, cube, strlen(cube)));
    veg_species_desc d = {.model = path, .up_axis = 1};
    imported r = import_desc(&d);
    REQUIRE(r.st == SY_OK);
    check_mesh(&r);
    size_t flat = 0;
    for (size_t k = 0; k < r.mesh.vertex_count; k++) {
        const float *n = r.mesh.vertices[k].normal;
        float m = fmaxf(fabsf(n[0]), fmaxf(fabsf(n[1]), fabsf(n[2])));
        flat += m > 0.9998f; /* within a degree of an axis */
    }
    printf("  cube without normals: %zu of %zu vertices with their face's normal\n", flat, r.mesh.vertex_count);
    CHECK_MSG(flat == r.mesh.vertex_count, "%zu of %zu cube vertices are smoothed across its edges",
              r.mesh.vertex_count - flat, r.mesh.vertex_count);
    CHECK(r.mesh.vertex_count == 24);
    release(&r);
    /* The column: 16 sides, no caps, normals round about its axis. */
    char obj[4096];
    size_t len = 0;
    for (int k = 0; k < 16; k++) {
        double a = 6.283185307 * k / 16.0;
        len += (size_t)snprintf(obj + len, sizeof obj - len, "v %.6f 0 %.6f\nv %.6f 2 %.6f\n", cos(a), sin(a), cos(a), sin(a));
    }
    for (int k = 0; k < 16; k++) {
        int a0 = 2 * k + 1, a1 = a0 + 1, b0 = 2 * ((k + 1) % 16) + 1, b1 = b0 + 1;
        len += (size_t)snprintf(obj + len, sizeof obj - len, "f %d %d %d\nf %d %d %d\n", a0, b1, b0, a0, a1, b1);
    }
    path = test_path("column_no_normals.obj");
    REQUIRE(test_write(path, obj, len));
    d = (veg_species_desc){.model = path, .up_axis = 1};
    r = import_desc(&d);
    REQUIRE(r.st == SY_OK);
    size_t radial = 0;
    for (size_t k = 0; k < r.mesh.vertex_count; k++) {
        const veg_vertex *v = &r.mesh.vertices[k];
        /* Round: the normal points away from the axis through the vertex,
         * within 6 degrees (a flat face's is 11.25 degrees off it; assimp
         * weights the faces unevenly, a few degrees). */
        float px = v->pos[0], pz = v->pos[2], l = sqrtf(px * px + pz * pz);
        radial += l > 0.5f && fabsf(v->normal[1]) < 1e-3f && (v->normal[0] * px + v->normal[2] * pz) / l > 0.9945f;
    }
    printf("  16-sided column: %zu of %zu vertices shaded round\n", radial, r.mesh.vertex_count);
    CHECK_MSG(radial == r.mesh.vertex_count, "only %zu of %zu column vertices shade round", radial, r.mesh.vertex_count);
    release(&r);
    return 0;
}

/* ---- 7. up axis, scale and the base ---------------------------------------------- */

static int t_axes_and_scale(void)
{
    /* A thin post standing along +z from z = 1 to z = 4, off the origin. */
    const char *obj = "v 10 5 1\nv 10.2 5 1\nv 10.2 5 4\nv 10 5 4\nv 10 5.2 1\nv 10 5.2 4\n"
                      "f 1 2 3\nf 1 3 4\nf 1 4 6\nf 1 6 5\n";
    const char *path = test_path("post.obj");
    REQUIRE(test_write(path, obj, strlen(obj)));
    veg_species_desc d = {.model = path, .up_axis = 2};
    imported r = import_desc(&d);
    REQUIRE(r.st == SY_OK);
    check_mesh(&r);
    float lo[3], hi[3];
    veg_mesh_bounds(&r.mesh, lo, hi);
    CHECK_NEAR(hi[1] - lo[1], 3.0, 1e-5);
    CHECK_NEAR(hi[0] - lo[0], 0.2, 1e-5);
    CHECK_NEAR(hi[2] - lo[2], 0.2, 1e-5);
    CHECK_NEAR(lo[1], 0.0, 1e-6);
    CHECK_NEAR(0.5f * (lo[0] + hi[0]), 0.0, 1e-5);
    CHECK_NEAR(0.5f * (lo[2] + hi[2]), 0.0, 1e-5);
    /* A rotation, not a mirror: each triangle still faces along its normals. */
    for (size_t t = 0; t < r.mesh.index_count; t += 3) {
        const veg_vertex *a = &r.mesh.vertices[r.mesh.indices[t]], *b = &r.mesh.vertices[r.mesh.indices[t + 1]],
                         *c = &r.mesh.vertices[r.mesh.indices[t + 2]];
        float e1[3], e2[3], n[3];
        for (int k = 0; k < 3; k++) e1[k] = b->pos[k] - a->pos[k], e2[k] = c->pos[k] - a->pos[k];
        n[0] = e1[1] * e2[2] - e1[2] * e2[1], n[1] = e1[2] * e2[0] - e1[0] * e2[2], n[2] = e1[0] * e2[1] - e1[1] * e2[0];
        CHECK(n[0] * a->normal[0] + n[1] * a->normal[1] + n[2] * a->normal[2] > 0.0f);
    }
    release(&r);
    d.up_axis = 1; /* the same file read as y up: 0.2 m tall */
    r = import_desc(&d);
    REQUIRE(r.st == SY_OK);
    CHECK_NEAR(height_of(&r.mesh), 0.2, 1e-5);
    release(&r);
    d.up_axis = 0; /* an OBJ carries no axis: y */
    r = import_desc(&d);
    REQUIRE(r.st == SY_OK);
    CHECK_NEAR(height_of(&r.mesh), 0.2, 1e-5);
    release(&r);

    d = (veg_species_desc){.model = BIRCH, .scale = 0.01f};
    r = import_desc(&d);
    REQUIRE(r.st == SY_OK);
    CHECK_NEAR(height_of(&r.mesh), BIRCH_HEIGHT * 0.01, 1e-4);
    release(&r);
    d.scale = 2.5f;
    r = import_desc(&d);
    REQUIRE(r.st == SY_OK);
    CHECK_NEAR(height_of(&r.mesh), BIRCH_HEIGHT * 2.5, 0.02);
    release(&r);
    return 0;
}

TEST_MAIN(TEST(t_birch_obj), TEST(t_birch_bindings), TEST(t_hard_edges_without_normals), TEST(t_formats), TEST(t_broken_files), TEST(t_material_textures), TEST(t_textures_by_name), TEST(t_birch_lod1),
          TEST(t_embedded_texture), TEST(t_hostile_gltf), TEST(t_isolation), TEST(t_weight_channel),
          TEST(t_axes_and_scale))
