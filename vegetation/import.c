/* Model import through assimp's C API: a file becomes one plant-space mesh
 * (metres, y up, trunk base at the origin) with one submesh per material,
 * and the materials with their textures. */
#include "veg_internal.h"

#include <assimp/cimport.h>
#include <assimp/config.h>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assert.h>
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

/* More than this is no plant an instanced forest can afford; refusing it
 * early beats running out of memory in the LOD and upload steps. */
#define IMPORT_MAX_TRIANGLES 4000000u
#define IMPORT_MAX_VERTICES (3u * IMPORT_MAX_TRIANGLES)
#define IMPORT_MAX_MATERIALS 4096

/* Where the lowest share of vertices is averaged to find the trunk. */
#define IMPORT_BASE_SHARE 0.05

/* veg_import_triangles: every mesh in one, no materials, the file's own
 * origin kept. Beside the public VEG_IMPORT_* flags, private to this file. */
#define _IMPORT_GEOMETRY 0x100u
/* Its meshes come back through the same reply checks as a plant's. */
_Static_assert(VEG_TRIANGLES_MAX <= IMPORT_MAX_TRIANGLES, "a mesh's reply must pass the plants' reply checks");

typedef struct _import_ctx {
    const veg_species_desc *desc;
    const char *path;                /* desc->model, for messages */
    const struct aiScene *scene;
    size_t *mat_tris;                /* triangles per assimp material */
    int *dense;                      /* assimp material -> our index, -1 when unused */
    int ndense;
    veg_material *mats;
    int channel;                     /* -1 none, else 0..3 of the vertex colour */
    unsigned flags;
    size_t max_tris;                 /* refused above this, before the mesh is built */
} _import_ctx;

/* ---- small helpers -------------------------------------------------------- */

static int _import_has_ci(const char *hay, const char *needle)
{
    size_t n = strlen(needle);
    for (const char *h = hay; *h; h++) {
        size_t k = 0;
        while (k < n && h[k] && sy_ascii_tolower(h[k]) == sy_ascii_tolower(needle[k])) k++;
        if (k == n) return 1;
    }
    return 0;
}

/* Leaves and grass are cards whatever the file says about opacity. */
static int _import_foliage_name(const char *name)
{
    static const char *const words[] = {"leaf", "leaves", "needle", "foliage", "grass"};
    for (size_t k = 0; k < sizeof words / sizeof words[0]; k++)
        if (_import_has_ci(name, words[k])) return 1;
    return 0;
}

static const char *_import_base(const char *p)
{
    const char *s = strrchr(p, '/');
    return s ? s + 1 : p;
}

/* An inner message usually starts with the file it is about; the outer one
 * already names it, so do not say it twice. */
static const char *_import_reason(const sy_error *e, const char *path)
{
    size_t n = strlen(path);
    if (n && strncmp(e->msg, path, n) == 0 && e->msg[n] == ':' && e->msg[n + 1] == ' ') return e->msg + n + 2;
    return e->msg;
}

/* A number from the scene's metadata (FBX keeps its global settings there),
 * whatever numeric type the importer stored it as. */
static int _import_meta_number(const struct aiScene *s, const char *key, double *out)
{
    const struct aiMetadata *m = s->mMetaData;
    if (!m || !m->mKeys || !m->mValues) return 0;
    for (unsigned k = 0; k < m->mNumProperties; k++) {
        if (strcmp(m->mKeys[k].data, key) != 0 || !m->mValues[k].mData) continue;
        const void *d = m->mValues[k].mData;
        switch (m->mValues[k].mType) {
        case AI_BOOL: *out = *(const char *)d ? 1.0 : 0.0; return 1;
        case AI_INT32: *out = (double)*(const int32_t *)d; return 1;
        case AI_UINT64: *out = (double)*(const uint64_t *)d; return 1;
        case AI_FLOAT: *out = (double)*(const float *)d; return 1;
        case AI_DOUBLE: *out = *(const double *)d; return 1;
        default: return 0;
        }
    }
    return 0;
}

static int _import_meta_string_has(const struct aiScene *s, const char *key, const char *word)
{
    const struct aiMetadata *m = s->mMetaData;
    if (!m || !m->mKeys || !m->mValues) return 0;
    for (unsigned k = 0; k < m->mNumProperties; k++)
        if (strcmp(m->mKeys[k].data, key) == 0 && m->mValues[k].mType == AI_AISTRING && m->mValues[k].mData)
            return _import_has_ci(((const struct aiString *)m->mValues[k].mData)->data, word);
    return 0;
}

static void _import_mat_name(const struct aiMaterial *am, unsigned index, char *buf, size_t size)
{
    struct aiString s;
    s.length = 0;
    s.data[0] = '\0';
    if (aiGetMaterialString(am, AI_MATKEY_NAME, &s) != aiReturn_SUCCESS || !s.data[0])
        snprintf(buf, size, "material%u", index);
    else
        snprintf(buf, size, "%s", s.data);
}

/* ---- axes and units --------------------------------------------------------- */

typedef struct _import_xform {
    float m[3][3]; /* rotation times scale */
    float rot[3][3];
} _import_xform;

/* Rotation taking the signed axis `up` (0 x, 1 y, 2 z) to +y, keeping handedness. */
static void _import_up_rotation(int axis, int sign, float r[3][3])
{
    static const float rot[6][3][3] = {
        {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}},   /* +y */
        {{1, 0, 0}, {0, -1, 0}, {0, 0, -1}}, /* -y */
        {{1, 0, 0}, {0, 0, 1}, {0, -1, 0}},  /* +z: (x, z, -y) */
        {{1, 0, 0}, {0, 0, -1}, {0, 1, 0}},  /* -z: (x, -z, y) */
        {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},  /* +x: (-y, x, z) */
        {{0, 1, 0}, {-1, 0, 0}, {0, 0, 1}},  /* -x: (y, -x, z) */
    };
    int k = axis == 2 ? 2 : axis == 0 ? 4 : 0;
    if (sign < 0) k++;
    memcpy(r, rot[k], sizeof rot[k]);
}

static void _import_mul3(const float a[3][3], const float b[3][3], float out[3][3])
{
    float t[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) t[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
    memcpy(out, t, sizeof t);
}

/* From what assimp hands us to plant space. The up axis describes the
 * file's own data: assimp's 3DS importer always turns the file's +z into
 * +y itself, so for .3ds that turn is undone before the chosen one is
 * applied (3DS is z up unless told otherwise, so by default nothing
 * changes). Collada's declared axis is applied by assimp, unless an
 * override asked it not to (see veg_import). */
static void _import_axes(const _import_ctx *c, _import_xform *x)
{
    const struct aiScene *s = c->scene;
    int is3ds = _import_meta_string_has(s, "SourceAsset_Format", "Discreet 3DS");
    int axis = 1, sign = 1;
    double v;
    if (c->desc->up_axis == 1) axis = 1;
    else if (c->desc->up_axis == 2) axis = 2;
    else if (_import_meta_number(s, "UpAxis", &v) && (v == 0.0 || v == 1.0 || v == 2.0)) {
        axis = (int)v;
        if (_import_meta_number(s, "UpAxisSign", &v) && v < 0.0) sign = -1;
    } else if (is3ds) axis = 2;

    float r[3][3];
    _import_up_rotation(axis, sign, r);
    if (is3ds) {
        float undo[3][3];
        _import_up_rotation(2, -1, undo); /* the inverse of assimp's +z -> +y */
        _import_mul3(r, undo, r);
    }
    /* FBX: UnitScaleFactor is centimetres per unit. Others carry no unit
     * assimp reports, and glTF is metres by definition. */
    double metres = 1.0;
    if (_import_meta_number(s, "UnitScaleFactor", &v) && isfinite(v) && v > 0.0) metres = v / 100.0;
    double scale = metres * (c->desc->scale != 0.0f ? (double)c->desc->scale : 1.0);
    memcpy(x->rot, r, sizeof r);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) x->m[i][j] = (float)((double)r[i][j] * scale);
}

static void _import_apply(const float m[3][3], const struct aiVector3D *v, float out[3])
{
    for (int i = 0; i < 3; i++) out[i] = m[i][0] * v->x + m[i][1] * v->y + m[i][2] * v->z;
}

/* ---- textures --------------------------------------------------------------- */

/* The last binding for a material wins, so a scene can override an earlier one. */
static const char *_import_binding(const veg_species_desc *d, const char *material)
{
    const char *found = NULL;
    for (int k = 0; k < d->texture_count; k++)
        if (d->textures[k].material && strcmp(d->textures[k].material, material) == 0) found = d->textures[k].path;
    return found;
}

static sy_status _import_white(sy_image *img, sy_error *err)
{
    sy_status st = sy_image_alloc(img, 4, 4, 4, 8, err);
    if (st == SY_OK) memset(img->pixels, 255, 4 * 4 * 4);
    return st;
}

/* A texture inside the file: "*N" indexes aiScene.mTextures; FBX and
 * others may instead name an embedded texture by its original file name. */
static const struct aiTexture *_import_embedded(const struct aiScene *s, const char *ref, int *bad_index)
{
    *bad_index = 0;
    if (ref[0] == '*') {
        char *end;
        long k = strtol(ref + 1, &end, 10);
        if (end == ref + 1 || *end || k < 0 || (unsigned long)k >= s->mNumTextures || !s->mTextures ||
            !s->mTextures[k]) {
            *bad_index = 1;
            return NULL;
        }
        return s->mTextures[k];
    }
    for (unsigned k = 0; s->mTextures && k < s->mNumTextures; k++) {
        const struct aiTexture *t = s->mTextures[k];
        if (!t || !t->mFilename.data[0]) continue;
        if (strcmp(t->mFilename.data, ref) == 0 || strcmp(_import_base(t->mFilename.data), _import_base(ref)) == 0)
            return t;
    }
    return NULL;
}

static sy_status _import_decode_embedded(const struct aiTexture *t, const char *label, sy_image *img, sy_error *err)
{
    if (!t->pcData || t->mWidth == 0) return sy_fail(err, SY_ERR_INPUT, "%s: empty embedded image", label);
    if (t->mHeight == 0) /* compressed: mWidth is its size in bytes */
        return sy_image_load_memory(t->pcData, t->mWidth, label, 4, img, err);
    if (t->mWidth > 65536 || t->mHeight > 65536)
        return sy_fail(err, SY_ERR_INPUT, "%s: embedded image of %ux%u is too large", label, t->mWidth, t->mHeight);
    sy_status st = sy_image_alloc(img, (int)t->mWidth, (int)t->mHeight, 4, 8, err);
    if (st) return st;
    unsigned char *px = img->pixels;
    size_t n = (size_t)t->mWidth * t->mHeight;
    for (size_t k = 0; k < n; k++) { /* aiTexel is BGRA */
        px[4 * k] = t->pcData[k].r;
        px[4 * k + 1] = t->pcData[k].g;
        px[4 * k + 2] = t->pcData[k].b;
        px[4 * k + 3] = t->pcData[k].a;
    }
    return SY_OK;
}

/* 16-bit files keep 16 bits in sy_image; textures are 8-bit. */
static void _import_to_8bit(sy_image *img)
{
    if (img->bits != 16) return;
    const uint16_t *src = img->pixels;
    unsigned char *dst = img->pixels;
    size_t n = (size_t)img->width * (size_t)img->height * (size_t)img->channels;
    for (size_t k = 0; k < n; k++) dst[k] = (unsigned char)((src[k] + 128u) / 257u);
    img->bits = 8;
}

/* Loads a path from a material: relative to the model's folder, with
 * Windows separators accepted; a path that does not exist there (an
 * absolute path from the artist's machine) is tried by its file name
 * beside the model. The message says where it looked. */
static sy_status _import_load_file(const char *model, const char *ref, sy_image *img, sy_error *err)
{
    char *rel = sy_strdup(ref);
    if (!rel) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    for (char *c = rel; *c; c++)
        if (*c == '\\') *c = '/';
    char *full = sy_path_join_dir(model, rel);
    if (full && access(full, F_OK) != 0 && strchr(rel, '/')) {
        char *beside = sy_path_join_dir(model, _import_base(rel));
        if (beside && access(beside, F_OK) == 0) {
            sy_free(full);
            full = beside;
        } else {
            sy_free(beside);
        }
    }
    sy_free(rel);
    if (!full) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    sy_error e = {0};
    sy_status st = sy_image_load(full, 4, img, &e);
    if (st) {
        if (strcmp(full, ref) == 0) sy_fail(err, st, "%s", _import_reason(&e, full));
        else sy_fail(err, st, "%s (looked for %s)", _import_reason(&e, full), full);
    }
    sy_free(full);
    return st;
}

/* ---- textures found by their material's name -------------------------------- */

/* Case-insensitive comparison of the first n bytes. */
static int _import_ci_eq_n(const char *a, const char *b, size_t n)
{
    for (size_t k = 0; k < n; k++)
        if (!a[k] || !b[k] || sy_ascii_tolower(a[k]) != sy_ascii_tolower(b[k])) return 0;
    return 1;
}

/* An image's file name: the length of its stem, or 0 for anything else. */
static size_t _import_image_stem(const char *name)
{
    static const char *const exts[] = {"png", "jpg", "jpeg", "tga", "bmp"};
    const char *dot = strrchr(name, '.');
    if (!dot || dot == name) return 0;
    for (size_t k = 0; k < sizeof exts / sizeof exts[0]; k++)
        if (strlen(dot + 1) == strlen(exts[k]) && _import_ci_eq_n(dot + 1, exts[k], strlen(exts[k])))
            return (size_t)(dot - name);
    return 0;
}

typedef struct _import_named {
    char *exact;  /* MATERIAL.ext, the first by name when several */
    char *prefix; /* MATERIAL_more.ext (or -, space, .): the first by name */
    int prefixes; /* how many of those */
    int nomem;
} _import_named;

static void _import_keep(char **slot, char *path)
{
    if (!*slot || strcmp(path, *slot) < 0) {
        sy_free(*slot);
        *slot = path;
    } else {
        sy_free(path);
    }
}

/* The images in folder `dir` named after `material`; with `sub`, the
 * folder's subfolder of that name (any case) instead. */
static void _import_scan(const char *dir, const char *sub, const char *material, _import_named *found)
{
    DIR *d = opendir(dir);
    if (!d) return;
    size_t n = strlen(material);
    struct dirent *e;
    while ((e = readdir(d)) && !found->nomem) {
        const char *name = e->d_name;
        struct stat sb;
        if (sub) {
            if (strlen(name) != strlen(sub) || !_import_ci_eq_n(name, sub, strlen(sub))) continue;
            char *inner = sy_path_join(dir, name);
            if (!inner) found->nomem = 1;
            else if (stat(inner, &sb) == 0 && S_ISDIR(sb.st_mode)) _import_scan(inner, NULL, material, found);
            sy_free(inner);
            continue;
        }
        size_t stem = _import_image_stem(name);
        if (stem < n || !_import_ci_eq_n(name, material, n)) continue;
        if (stem > n && !strchr("_- .", name[n])) continue;
        char *path = sy_path_join(dir, name);
        if (!path) {
            found->nomem = 1;
        } else if (stat(path, &sb) != 0 || !S_ISREG(sb.st_mode)) {
            sy_free(path);
        } else if (stem == n) {
            _import_keep(&found->exact, path);
        } else {
            found->prefixes++;
            _import_keep(&found->prefix, path);
        }
    }
    closedir(d);
}

/* For a material that names no texture: an image named after it beside
 * the model, or in a textures/ folder there (names in any case), as model
 * packs ship them. An exact name wins (beside the model first); else one
 * image whose name starts with the material's and goes on after _, -, a
 * space or a dot ("Birch_Leaves" finds Birch_Leaves_Green.png). NULL when
 * there is none, or several such, said in one line either way. */
static char *_import_find_named(const _import_ctx *c, const char *material, sy_status *st, sy_error *err)
{
    *st = SY_OK;
    _import_named found = {0};
    /* assimp's name for the material of a file that defines none. */
    int none = !material[0] || strcmp(material, AI_DEFAULT_MATERIAL_NAME) == 0;
    const char *slash = strrchr(c->path, '/');
    size_t len = !slash ? 1 : slash == c->path ? 1 : (size_t)(slash - c->path);
    char *dir = none ? NULL : sy_malloc(len + 1);
    if (dir) {
        memcpy(dir, slash ? c->path : ".", len);
        dir[len] = '\0';
    } else if (!none) {
        found.nomem = 1;
    }
    if (dir) {
        _import_scan(dir, NULL, material, &found);
        if (!found.exact) _import_scan(dir, "textures", material, &found);
    }
    sy_free(dir);
    char *pick = found.exact ? found.exact : found.prefixes == 1 ? found.prefix : NULL;
    if (pick != found.prefix) sy_free(found.prefix);
    if (pick != found.exact) sy_free(found.exact);
    if (found.nomem) {
        sy_free(pick);
        *st = sy_fail(err, SY_ERR_RUNTIME, "%s: out of memory", c->path);
        return NULL;
    }
    if (none) return NULL;
    if (pick)
        sy_log(SY_LOG_INFO, "%s: material '%s' names no texture; bound %s, named after it (texture.%s = FILE binds another)",
               c->path, material, pick, material);
    else if (found.prefixes > 1)
        sy_log(SY_LOG_INFO, "%s: material '%s' names no texture and %d images beside the model start with its name: "
               "drawn in its colour (texture.%s = FILE binds one)", c->path, material, found.prefixes, material);
    else
        sy_log(SY_LOG_INFO, "%s: material '%s' names no texture and no image beside the model is named after it: "
               "drawn in its colour (texture.%s = FILE binds one)", c->path, material, material);
    return pick;
}

/* The texture of one material and whether it is alpha-tested. */
static sy_status _import_texture(const _import_ctx *c, const struct aiMaterial *am, const char *name,
                                 veg_material *out, sy_error *err)
{
    sy_image img = {0};
    sy_error e = {0};
    sy_status st;
    const char *bound = _import_binding(c->desc, name);
    struct aiString tp;
    tp.length = 0;
    tp.data[0] = '\0';
    const char *label = NULL;
    char *found = NULL;
    if (bound) {
        label = bound;
        st = sy_image_load(bound, 4, &img, &e);
    } else if ((aiGetMaterialTexture(am, aiTextureType_DIFFUSE, 0, &tp, NULL, NULL, NULL, NULL, NULL, NULL) ==
                    aiReturn_SUCCESS && tp.data[0]) ||
               (aiGetMaterialTexture(am, aiTextureType_BASE_COLOR, 0, &tp, NULL, NULL, NULL, NULL, NULL, NULL) ==
                    aiReturn_SUCCESS && tp.data[0])) {
        label = tp.data;
        int bad_index;
        const struct aiTexture *emb = _import_embedded(c->scene, tp.data, &bad_index);
        if (bad_index) st = sy_fail(&e, SY_ERR_INPUT, "no such embedded texture in the file");
        else if (emb) st = _import_decode_embedded(emb, tp.data, &img, &e);
        else st = _import_load_file(c->path, tp.data, &img, &e);
    } else if ((found = _import_find_named(c, name, &st, err)) != NULL) {
        label = found;
        st = sy_image_load(found, 4, &img, &e);
    } else {
        if (st) return st;
        st = _import_white(&img, &e);
    }
    if (st) {
        if (label) sy_fail(err, e.status, "%s: material '%s': texture '%s': %s", c->path, name, label,
                           _import_reason(&e, label));
        else sy_fail(err, e.status, "%s: material '%s': %s", c->path, name, e.msg);
        sy_free(found);
        return st;
    }
    _import_to_8bit(&img);
    size_t n = (size_t)img.width * (size_t)img.height;
    const unsigned char *px = img.pixels;
    for (size_t k = 0; k < n && !out->alpha_cutout; k++)
        if (px[4 * k + 3] < 255) out->alpha_cutout = 1;
    st = veg_texture_from_image(&img, out->alpha_cutout, &out->texture, &e);
    sy_image_free(&img);
    if (st) st = sy_fail(err, e.status, "%s: material '%s': texture '%s': %s", c->path, name, label ? label : "(white)",
                         e.msg);
    sy_free(found);
    return st;
}

/* ---- materials --------------------------------------------------------------- */

static sy_status _import_material(const _import_ctx *c, const struct aiMaterial *am, unsigned index,
                                  veg_material *out, sy_error *err)
{
    char full[1024];
    _import_mat_name(am, index, full, sizeof full);
    /* Truncated to fit, never in the middle of a UTF-8 character. */
    size_t len = strlen(full);
    if (len >= sizeof out->name) {
        len = sizeof out->name - 1;
        while (len > 0 && ((unsigned char)full[len] & 0xC0) == 0x80) len--;
    }
    memcpy(out->name, full, len);
    out->name[len] = '\0';

    struct aiColor4D col;
    out->color[0] = out->color[1] = out->color[2] = 1.0f;
    if (aiGetMaterialColor(am, AI_MATKEY_COLOR_DIFFUSE, &col) == aiReturn_SUCCESS ||
        aiGetMaterialColor(am, AI_MATKEY_BASE_COLOR, &col) == aiReturn_SUCCESS) {
        const float rgb[3] = {(float)col.r, (float)col.g, (float)col.b};
        for (int k = 0; k < 3; k++) out->color[k] = isfinite(rgb[k]) ? fminf(fmaxf(rgb[k], 0.0f), 1.0f) : 1.0f;
    }
    ai_real opacity = 1;
    if (aiGetMaterialFloatArray(am, AI_MATKEY_OPACITY, &opacity, NULL) == aiReturn_SUCCESS && opacity < 1)
        out->alpha_cutout = 1;
    if (_import_foliage_name(full)) out->alpha_cutout = 1;

    sy_status st = _import_texture(c, am, full, out, err);
    if (st) return st;
    /* Cards are seen from both sides, and a file cannot say that its other
     * meshes are closed (a bark plane or an open stump shows its back):
     * nothing imported is culled. */
    out->two_sided = 1;
    out->foliage = out->alpha_cutout;
    return SY_OK;
}

/* A binding for a material the model lacks is almost always a typo in a
 * scene file; say which names the model does have. */
static sy_status _import_check_bindings(const _import_ctx *c, sy_error *err)
{
    const struct aiScene *s = c->scene;
    for (int k = 0; k < c->desc->texture_count; k++) {
        const char *want = c->desc->textures[k].material;
        if (!want) return sy_fail(err, SY_ERR_INPUT, "%s: texture binding %d names no material", c->path, k);
        int found = 0;
        char name[1024];
        for (unsigned m = 0; m < s->mNumMaterials && !found; m++) {
            _import_mat_name(s->mMaterials[m], m, name, sizeof name);
            found = strcmp(name, want) == 0;
        }
        if (found) continue;
        char list[320];
        size_t len = 0;
        list[0] = '\0';
        for (unsigned m = 0; m < s->mNumMaterials; m++) {
            if (c->dense[m] < 0) continue;
            _import_mat_name(s->mMaterials[m], m, name, sizeof name);
            int w = snprintf(list + len, sizeof list - len, "%s'%s'", len ? ", " : "", name);
            if (w < 0 || (size_t)w >= sizeof list - len) { /* too many to list: end with an ellipsis */
                memcpy(list + sizeof list - 4, "...", 4);
                break;
            }
            len += (size_t)w;
        }
        return sy_fail(err, SY_ERR_INPUT, "%s: texture binding for material '%s', which the model does not have (its materials: %s)",
                       c->path, want, list);
    }
    return SY_OK;
}

/* ---- geometry ------------------------------------------------------------------ */

static int _import_cmp_float(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

/* The trunk's base to the origin: the lowest vertex to y = 0 and the
 * horizontal centre of the lowest 5% of vertices (the foot of the trunk,
 * not the middle of a lopsided crown) to x = z = 0. Of those, only the ones
 * in the bottom 5% of the height count: in a low-poly tree the trunk's
 * foot is a single ring and the next-lowest vertices are already branches
 * metres up (the Birch's 5% reach 3.8 m and would move the centre off the
 * trunk). */
static sy_status _import_place_base(veg_build *b, const char *path, sy_error *err)
{
    float *ys = sy_malloc(b->nv * sizeof *ys);
    if (!ys) return sy_fail(err, SY_ERR_RUNTIME, "%s: out of memory", path);
    for (size_t k = 0; k < b->nv; k++) ys[k] = b->v[k].pos[1];
    qsort(ys, b->nv, sizeof *ys, _import_cmp_float);
    size_t take = (size_t)ceil(IMPORT_BASE_SHARE * (double)b->nv);
    if (take < 1) take = 1;
    float ymin = ys[0], cut = fminf(ys[take - 1], ymin + (float)IMPORT_BASE_SHARE * (ys[b->nv - 1] - ymin));
    sy_free(ys);
    float lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (size_t k = 0; k < b->nv; k++) {
        const float *p = b->v[k].pos;
        if (p[1] > cut) continue;
        lo[0] = fminf(lo[0], p[0]), hi[0] = fmaxf(hi[0], p[0]);
        lo[1] = fminf(lo[1], p[2]), hi[1] = fmaxf(hi[1], p[2]);
    }
    float cx = 0.5f * (lo[0] + hi[0]), cz = 0.5f * (lo[1] + hi[1]);
    for (size_t k = 0; k < b->nv; k++) {
        b->v[k].pos[0] -= cx;
        b->v[k].pos[1] -= ymin;
        b->v[k].pos[2] -= cz;
    }
    return SY_OK;
}

static int _import_finite3(const float *v) { return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]); }

static sy_status _import_mesh(const _import_ctx *c, const _import_xform *x, const struct aiMesh *me, veg_build *b,
                              sy_error *err)
{
    uint32_t *remap = sy_malloc((size_t)me->mNumVertices * sizeof *remap);
    if (!remap) return sy_fail(err, SY_ERR_RUNTIME, "%s: out of memory", c->path);
    for (unsigned k = 0; k < me->mNumVertices; k++) remap[k] = UINT32_MAX;
    int mat = c->dense[me->mMaterialIndex];
    const struct aiVector3D *uv = me->mTextureCoords[0];
    const struct aiColor4D *col = me->mColors[0];
    if (col && c->channel < 0 && c->mats) c->mats[mat].vertex_colors = 1;
    sy_status st = SY_OK;
    for (unsigned f = 0; f < me->mNumFaces && !st && !b->nomem; f++) {
        const struct aiFace *face = &me->mFaces[f];
        if (face->mNumIndices != 3 || !face->mIndices) continue;
        uint32_t t[3];
        for (int i = 0; i < 3 && !st; i++) {
            unsigned vi = face->mIndices[i];
            if (vi >= me->mNumVertices) {
                st = sy_fail(err, SY_ERR_INPUT, "%s: corrupt mesh '%s': a triangle indexes vertex %u of %u", c->path,
                             me->mName.data, vi, me->mNumVertices);
                break;
            }
            if (remap[vi] == UINT32_MAX) {
                veg_vertex v = {.weight = 1.0f, .ao = 1.0f, .color = {255, 255, 255, 255}};
                _import_apply(x->m, &me->mVertices[vi], v.pos);
                if (!_import_finite3(v.pos)) {
                    st = sy_fail(err, SY_ERR_INPUT, "%s: mesh '%s': vertex %u is not a finite position", c->path,
                                 me->mName.data, vi);
                    break;
                }
                float n[3] = {0.0f, 1.0f, 0.0f};
                if (me->mNormals) _import_apply(x->rot, &me->mNormals[vi], n);
                float len = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
                if (!(len > 1e-20f) || !isfinite(len)) n[0] = 0.0f, n[1] = 1.0f, n[2] = 0.0f, len = 1.0f;
                for (int a = 0; a < 3; a++) v.normal[a] = n[a] / len;
                if (uv) {
                    v.uv[0] = isfinite(uv[vi].x) ? (float)uv[vi].x : 0.0f;
                    v.uv[1] = isfinite(uv[vi].y) ? (float)uv[vi].y : 0.0f;
                }
                if (c->channel >= 0) {
                    const float ch[4] = {(float)col[vi].r, (float)col[vi].g, (float)col[vi].b, (float)col[vi].a};
                    float w = ch[c->channel];
                    v.weight = isfinite(w) ? fminf(fmaxf(w, 0.0f), 1.0f) : 1.0f;
                    v.flutter = 0.0f;
                } else if (col) {
                    /* Colours that are not weights are the plant's own (many CC0 packs have no textures). */
                    const float ch[4] = {(float)col[vi].r, (float)col[vi].g, (float)col[vi].b, (float)col[vi].a};
                    for (int k = 0; k < 4; k++)
                        v.color[k] = (unsigned char)lrintf(255.0f * (isfinite(ch[k]) ? fminf(fmaxf(ch[k], 0.0f), 1.0f) : 1.0f));
                }
                remap[vi] = veg_build_vertex(b, &v);
            }
            t[i] = remap[vi];
        }
        if (!st) veg_build_tri(b, t[0], t[1], t[2], mat);
    }
    sy_free(remap);
    return st;
}

/* ---- OBJ face indices ------------------------------------------------------------- */

/* assimp 5.2's OBJ importer throws "vertex index out of range" after it has
 * allocated the mesh it was filling, and leaks that mesh. Such files are
 * caught here first, by reading the vertex and face statements the way
 * assimp's parser does (which also gives the line): a vertex counts when
 * it has 3, 4 or 6 numbers (assimp silently skips others, which shifts
 * every later index), and a face index is read with atoi and stepped over
 * by its digit count, as assimp does. */
typedef struct _import_obj_scan {
    const char *path;
    size_t line;
    long long nv;          /* vertices so far */
    long long max;         /* largest positive vertex index */
    size_t max_line;
} _import_obj_scan;

static int _import_obj_end(char c) { return c == '\n' || c == '\r' || c == '\0' || c == '\f'; }
static int _import_obj_space(char c) { return c == ' ' || c == '\t' || c == '\v' || _import_obj_end(c); }

static sy_status _import_obj_vertex(_import_obj_scan *o, const char *p, const char *end, sy_error *err)
{
    int numbers = 0;
    for (;;) { /* numbers are split by blanks and tabs only, as assimp splits them */
        while (p < end && (*p == ' ' || *p == '\t')) p++;
        if (p >= end || _import_obj_end(*p) || *p == '#') break;
        numbers += (*p >= '0' && *p <= '9') || *p == '-' || *p == '+' || (end - p >= 3 && (!strncmp(p, "nan", 3) ||
                                                                                         !strncmp(p, "inf", 3)));
        while (p < end && *p != ' ' && *p != '\t' && !_import_obj_end(*p)) p++;
    }
    if (numbers != 3 && numbers != 4 && numbers != 6)
        return sy_fail(err, SY_ERR_INPUT, "%s:%zu: a vertex needs 3 numbers (4 with w, 6 with a colour), not %d", o->path,
                       o->line, numbers);
    o->nv++;
    return SY_OK;
}

static sy_status _import_obj_face(_import_obj_scan *o, const char *p, const char *end, sy_error *err)
{
    int part = 0;
    while (p < end && !_import_obj_end(*p)) { /* assimp 5.2 reads a '#' here as a bad index */
        if (*p == '/') {
            part++;
            p++;
            continue;
        }
        if (_import_obj_space(*p)) {
            part = 0;
            p++;
            continue;
        }
        /* atoi, and a step of the value's digit count (plus its sign). */
        const char *q = p;
        int neg = 0;
        if (q < end && (*q == '-' || *q == '+')) neg = *q++ == '-';
        long long v = 0;
        while (q < end && *q >= '0' && *q <= '9' && v <= INT32_MAX) v = v * 10 + (*q++ - '0');
        if (v > INT32_MAX)
            return sy_fail(err, SY_ERR_INPUT, "%s:%zu: a face index too large to be one", o->path, o->line);
        if (v == 0) return SY_OK; /* assimp rejects the face itself */
        if (part == 0) {
            if (neg && v > o->nv)
                return sy_fail(err, SY_ERR_INPUT, "%s:%zu: a face uses vertex -%lld, but only %lld vertices come before it",
                               o->path, o->line, v, o->nv);
            if (!neg && v > o->max) o->max = v, o->max_line = o->line;
        }
        int step = 1 + neg;
        for (long long t = v; (t /= 10) != 0;) step++;
        p += step;
    }
    return SY_OK;
}

/* One statement: "v", "f", "l" and "p" matter, the rest does not. */
static sy_status _import_obj_statement(_import_obj_scan *o, const char *p, const char *end, sy_error *err)
{
    while (p < end && (*p == ' ' || *p == '\t')) p++;
    if (end - p < 2 || (p[1] != ' ' && p[1] != '\t')) return SY_OK;
    if (p[0] == 'v') return _import_obj_vertex(o, p + 2, end, err);
    if (p[0] == 'f' || p[0] == 'l' || p[0] == 'p') return _import_obj_face(o, p + 2, end, err);
    return SY_OK;
}

static sy_status _import_obj_check(const char *path, sy_error *err)
{
    FILE *f = fopen(path, "rb");
    if (!f) return SY_OK; /* assimp says why */
    _import_obj_scan o = {.path = path, .line = 1};
    size_t cap = 4096, len = 0, first_line = 1;
    char *line = sy_malloc(cap);
    sy_status st = line ? SY_OK : sy_fail(err, SY_ERR_RUNTIME, "%s: out of memory", path);
    char buf[1 << 16];
    size_t n = 0, k = 0;
    int eof = 0;
    while (!st) {
        if (k == n) {
            n = eof ? 0 : fread(buf, 1, sizeof buf, f);
            k = 0;
            eof = n == 0;
        }
        int done = eof;
        char c = done ? '\n' : buf[k++];
        if (c == '\n') {
            /* A backslash at the end joins the next line, as in assimp. */
            size_t e = len;
            if (e && line[e - 1] == '\r') e--;
            if (!done && e && line[e - 1] == '\\') {
                len = e - 1;
                o.line++;
                continue;
            }
            size_t at = o.line;
            o.line = first_line;
            st = _import_obj_statement(&o, line, line + len, err);
            o.line = at + 1;
            first_line = o.line;
            len = 0;
            if (done) break;
            continue;
        }
        if (len + 1 >= cap) {
            char *bigger = sy_realloc(line, 2 * cap);
            if (!bigger) {
                st = sy_fail(err, SY_ERR_RUNTIME, "%s: out of memory", path);
                break;
            }
            line = bigger;
            cap *= 2;
        }
        line[len++] = c;
    }
    fclose(f);
    sy_free(line);
    if (!st && o.max > o.nv)
        st = sy_fail(err, SY_ERR_INPUT, "%s:%zu: a face uses vertex %lld, but the file has %lld vertices", path,
                     o.max_line, o.max, o.nv);
    return st;
}

/* ---- the whole import ---------------------------------------------------------- */

/* Triangles of a usable mesh (points and lines are not drawn). */
static size_t _import_mesh_tris(const struct aiMesh *me)
{
    if (!me || !me->mFaces || !me->mVertices || !me->mNumVertices) return 0;
    size_t n = 0;
    for (unsigned f = 0; f < me->mNumFaces; f++) n += me->mFaces[f].mNumIndices == 3;
    return n;
}

static sy_status _import_scene(_import_ctx *c, veg_mesh *out, sy_error *err)
{
    const struct aiScene *s = c->scene;
    if (!s->mMeshes && s->mNumMeshes) return sy_fail(err, SY_ERR_INPUT, "%s: corrupt scene", c->path);
    if (s->mNumMaterials == 0 || !s->mMaterials) return sy_fail(err, SY_ERR_INPUT, "%s: no triangles", c->path);
    c->mat_tris = sy_calloc(s->mNumMaterials, sizeof *c->mat_tris);
    c->dense = sy_malloc(s->mNumMaterials * sizeof *c->dense);
    if (!c->mat_tris || !c->dense) return sy_fail(err, SY_ERR_RUNTIME, "%s: out of memory", c->path);

    size_t tris = 0, verts = 0;
    for (unsigned m = 0; m < s->mNumMeshes; m++) {
        const struct aiMesh *me = s->mMeshes[m];
        size_t n = _import_mesh_tris(me);
        if (!n) continue;
        if (me->mMaterialIndex >= s->mNumMaterials)
            return sy_fail(err, SY_ERR_INPUT, "%s: corrupt mesh '%s': material %u of %u", c->path, me->mName.data,
                           me->mMaterialIndex, s->mNumMaterials);
        c->mat_tris[me->mMaterialIndex] += n;
        tris += n;
        verts += me->mNumVertices;
    }
    if (tris == 0) return sy_fail(err, SY_ERR_INPUT, "%s: no triangles", c->path);
    int geometry = (c->flags & _IMPORT_GEOMETRY) != 0;
    const char *what = geometry ? "the mesh" : "a plant";
    if (tris > c->max_tris)
        return sy_fail(err, SY_ERR_INPUT, "%s: %zu triangles; %s may have at most %zu", c->path, tris, what,
                       c->max_tris);
    if (verts > 3 * c->max_tris)
        return sy_fail(err, SY_ERR_INPUT, "%s: %zu vertices; %s may have at most %zu", c->path, verts, what,
                       3 * c->max_tris);
    c->ndense = 0;
    /* Geometry alone: one material, so every mesh merges into one. */
    for (unsigned m = 0; m < s->mNumMaterials; m++) c->dense[m] = c->mat_tris[m] ? (geometry ? 0 : c->ndense++) : -1;
    if (geometry) c->ndense = 1;
    if (c->ndense > IMPORT_MAX_MATERIALS)
        return sy_fail(err, SY_ERR_INPUT, "%s: %d materials with triangles; a plant may have at most %d", c->path,
                       c->ndense, IMPORT_MAX_MATERIALS);

    sy_status st = _import_check_bindings(c, err);
    if (st) return st;
    if (c->channel >= 0)
        for (unsigned m = 0; m < s->mNumMeshes; m++) {
            const struct aiMesh *me = s->mMeshes[m];
            if (!_import_mesh_tris(me) || me->mColors[0]) continue;
            return sy_fail(err, SY_ERR_INPUT, "%s: weight_channel '%s' but mesh '%s' has no vertex colours", c->path,
                           c->desc->weight_channel, me->mName.data);
        }

    c->mats = sy_calloc((size_t)c->ndense, sizeof *c->mats);
    if (!c->mats) return sy_fail(err, SY_ERR_RUNTIME, "%s: out of memory", c->path);
    if (geometry) {
        /* A plain white material: the reply carries one, and nothing reads it. */
        sy_image white = {0};
        snprintf(c->mats[0].name, sizeof c->mats[0].name, "mesh");
        c->mats[0].color[0] = c->mats[0].color[1] = c->mats[0].color[2] = 1.0f;
        st = _import_white(&white, err);
        if (!st) st = veg_texture_from_image(&white, 0, &c->mats[0].texture, err);
        sy_image_free(&white);
        if (st) return st;
    }
    for (unsigned m = 0; m < s->mNumMaterials && !geometry; m++) {
        if (c->dense[m] < 0) continue;
        st = _import_material(c, s->mMaterials[m], m, &c->mats[c->dense[m]], err);
        if (st) return st;
    }

    _import_xform x;
    _import_axes(c, &x);
    veg_build b = {0};
    for (unsigned m = 0; m < s->mNumMeshes && !st; m++) {
        const struct aiMesh *me = s->mMeshes[m];
        if (!_import_mesh_tris(me)) continue;
        st = _import_mesh(c, &x, me, &b, err);
    }
    if (!st && b.nomem) st = sy_fail(err, SY_ERR_RUNTIME, "%s: out of memory building the mesh", c->path);
    if (!st && !geometry) st = _import_place_base(&b, c->path, err);
    if (!st) st = veg_build_finish(&b, c->ndense, out, err);
    veg_build_free(&b);
    return st;
}

/* ---- glTF structure -------------------------------------------------------------- */

/* assimp's glTF2 importer trusts the file: a GLB header whose chunk is
 * longer than the file has it allocate that much (4 GiB for 20 bytes), an
 * accessor without componentType crashes it, nesting deeper than its stack
 * overflows it. A glTF file (.gltf JSON or .glb) is therefore checked here
 * first against what the glTF 2.0 specification requires of its structure:
 * the GLB container against the file's size, the JSON whole, and every
 * index and byte range the importer follows. */

#define _GL_MAX_DEPTH 64
#define _GL_MAX_VALUES (1 << 20)

enum { _J_NULL, _J_FALSE, _J_TRUE, _J_NUMBER, _J_STRING, _J_ARRAY, _J_OBJECT };

typedef struct _jval {
    int type;
    int child, next, count; /* arrays and objects: first child, sibling, children */
    const char *key;        /* a member's name, decoded (NULL in arrays) */
    const char *str;        /* a string, decoded */
    size_t len, key_len;
    double num;
} _jval;

typedef struct _json {
    const char *p, *start, *end;
    _jval *v;
    size_t n, cap;
    char *text;       /* decoded strings, back to back */
    size_t text_used; /* never more than the input's length */
    const char *why;  /* the first error */
    size_t at;        /* its byte offset */
} _json;

static int _j_fail(_json *j, const char *why)
{
    if (!j->why) {
        j->why = why;
        j->at = (size_t)(j->p - j->start);
    }
    return -1;
}

static void _j_space(_json *j)
{
    while (j->p < j->end && (*j->p == ' ' || *j->p == '\t' || *j->p == '\n' || *j->p == '\r')) j->p++;
}

static int _j_new(_json *j, int type)
{
    if (j->n >= _GL_MAX_VALUES) return _j_fail(j, "more JSON values than a plant model needs");
    if (!sy_grow((void **)&j->v, &j->cap, j->n + 1, sizeof *j->v)) return _j_fail(j, "out of memory");
    j->v[j->n] = (_jval){.type = type, .child = -1, .next = -1};
    return (int)j->n++;
}

static int _j_hexdigit(char c)
{
    return c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
}

/* n hex digits at p. */
static int _j_hex(const char *p, int n, unsigned *out)
{
    unsigned v = 0;
    for (int k = 0; k < n; k++) {
        int d = _j_hexdigit(p[k]);
        if (d < 0) return 0;
        v = v * 16 + (unsigned)d;
    }
    *out = v;
    return 1;
}

/* A string at j->p (the opening quote), decoded as a JSON reader decodes it. */
static int _j_string(_json *j, const char **out, size_t *out_len)
{
    j->p++;
    char *dst = j->text + j->text_used, *d = dst;
    for (;;) {
        if (j->p >= j->end) return _j_fail(j, "a string without its closing quote");
        unsigned char c = (unsigned char)*j->p;
        if (c == '"') break;
        if (c < 0x20) return _j_fail(j, "a control character in a string");
        if (c != '\\') {
            *d++ = (char)c;
            j->p++;
            continue;
        }
        if (j->end - j->p < 2) return _j_fail(j, "a string without its closing quote");
        char e = j->p[1];
        j->p += 2;
        static const char escaped[] = "\"\\/bfnrt", meant[] = "\"\\/\b\f\n\r\t";
        const char *plain = e ? strchr(escaped, e) : NULL;
        if (plain) {
            *d++ = meant[plain - escaped];
            continue;
        }
        unsigned u, lo;
        if (e != 'u' || j->end - j->p < 4 || !_j_hex(j->p, 4, &u)) return _j_fail(j, "a bad escape in a string");
        j->p += 4;
        if (u >= 0xD800 && u < 0xDC00 && j->end - j->p >= 6 && j->p[0] == '\\' && j->p[1] == 'u' &&
            _j_hex(j->p + 2, 4, &lo) && lo >= 0xDC00 && lo < 0xE000) {
            u = 0x10000 + ((u - 0xD800) << 10) + (lo - 0xDC00);
            j->p += 6;
        }
        /* UTF-8 of at most 4 bytes from at least 6 of input: it fits. */
        if (u < 0x80) *d++ = (char)u;
        else if (u < 0x800) *d++ = (char)(0xC0 | u >> 6), *d++ = (char)(0x80 | (u & 63));
        else if (u < 0x10000)
            *d++ = (char)(0xE0 | u >> 12), *d++ = (char)(0x80 | (u >> 6 & 63)), *d++ = (char)(0x80 | (u & 63));
        else
            *d++ = (char)(0xF0 | u >> 18), *d++ = (char)(0x80 | (u >> 12 & 63)), *d++ = (char)(0x80 | (u >> 6 & 63)),
            *d++ = (char)(0x80 | (u & 63));
    }
    j->p++;
    *out = dst;
    *out_len = (size_t)(d - dst);
    *d++ = '\0';
    j->text_used += (size_t)(d - dst);
    return 0;
}

static int _j_number(_json *j, double *out)
{
    const char *s = j->p, *p = s, *e = j->end;
    if (p < e && *p == '-') p++;
    if (p < e && *p == '0') p++;
    else if (p < e && *p >= '1' && *p <= '9')
        while (p < e && *p >= '0' && *p <= '9') p++;
    else return _j_fail(j, "not a JSON value");
    if (p < e && *p == '.') {
        if (++p >= e || *p < '0' || *p > '9') return _j_fail(j, "a bad number");
        while (p < e && *p >= '0' && *p <= '9') p++;
    }
    if (p < e && (*p == 'e' || *p == 'E')) {
        if (++p < e && (*p == '+' || *p == '-')) p++;
        if (p >= e || *p < '0' || *p > '9') return _j_fail(j, "a bad number");
        while (p < e && *p >= '0' && *p <= '9') p++;
    }
    char buf[64];
    size_t n = (size_t)(p - s);
    if (n >= sizeof buf) return _j_fail(j, "a number too long to be one a model needs");
    memcpy(buf, s, n);
    buf[n] = '\0';
    *out = sy_strtod(buf, NULL);
    j->p = p;
    return 0;
}

static int _j_value(_json *j, int depth)
{
    _j_space(j);
    if (j->p >= j->end) return _j_fail(j, "the JSON ends early");
    if (depth > _GL_MAX_DEPTH) return _j_fail(j, "JSON nested too deep");
    char c = *j->p;
    if (c == '{' || c == '[') {
        int self = _j_new(j, c == '{' ? _J_OBJECT : _J_ARRAY), last = -1;
        if (self < 0) return -1;
        char close = c == '{' ? '}' : ']';
        j->p++;
        _j_space(j);
        if (j->p < j->end && *j->p == close) {
            j->p++;
            return self;
        }
        for (;;) {
            const char *key = NULL;
            size_t key_len = 0;
            if (close == '}') {
                _j_space(j);
                if (j->p >= j->end || *j->p != '"') return _j_fail(j, "an object member without a quoted name");
                if (_j_string(j, &key, &key_len)) return -1;
                _j_space(j);
                if (j->p >= j->end || *j->p != ':') return _j_fail(j, "a member name without ':'");
                j->p++;
            }
            int v = _j_value(j, depth + 1);
            if (v < 0) return -1;
            j->v[v].key = key;
            j->v[v].key_len = key_len;
            if (last < 0) j->v[self].child = v;
            else j->v[last].next = v;
            last = v;
            j->v[self].count++;
            _j_space(j);
            if (j->p < j->end && *j->p == ',') {
                j->p++;
                continue;
            }
            if (j->p < j->end && *j->p == close) {
                j->p++;
                return self;
            }
            return _j_fail(j, close == '}' ? "an object without its closing '}'" : "an array without its closing ']'");
        }
    }
    if (c == '"') {
        int v = _j_new(j, _J_STRING);
        if (v < 0) return -1;
        const char *s;
        size_t n;
        if (_j_string(j, &s, &n)) return -1;
        j->v[v].str = s;
        j->v[v].len = n;
        return v;
    }
    static const struct {
        const char *word;
        int type;
    } words[] = {{"null", _J_NULL}, {"false", _J_FALSE}, {"true", _J_TRUE}};
    for (size_t k = 0; k < 3; k++) {
        size_t n = strlen(words[k].word);
        if ((size_t)(j->end - j->p) >= n && memcmp(j->p, words[k].word, n) == 0) {
            j->p += n;
            return _j_new(j, words[k].type);
        }
    }
    double num;
    if (_j_number(j, &num)) return -1;
    int v = _j_new(j, _J_NUMBER);
    if (v >= 0) j->v[v].num = num;
    return v;
}

/* Parses the whole text; trailing blanks (and the NULs some writers pad a
 * GLB chunk with) may follow the value. */
static int _j_parse(_json *j, const char *text, size_t n)
{
    *j = (_json){.p = text, .start = text, .end = text + n};
    j->text = sy_malloc(n + 1);
    if (!j->text) return _j_fail(j, "out of memory");
    int root = _j_value(j, 0);
    if (root < 0) return -1;
    while (j->p < j->end && (*j->p == ' ' || *j->p == '\t' || *j->p == '\n' || *j->p == '\r' || *j->p == '\0')) j->p++;
    if (j->p != j->end) return _j_fail(j, "text after the JSON value");
    if (j->v[root].type != _J_OBJECT) return _j_fail(j, "the JSON is not an object");
    return root;
}

static void _j_free(_json *j)
{
    sy_free(j->v);
    sy_free(j->text);
}

/* The first member of that name, as JSON readers find it; -1 when none. */
static int _j_get(const _json *j, int obj, const char *key)
{
    if (obj < 0 || j->v[obj].type != _J_OBJECT) return -1;
    size_t n = strlen(key);
    for (int c = j->v[obj].child; c >= 0; c = j->v[c].next)
        if (j->v[c].key_len == n && memcmp(j->v[c].key, key, n) == 0) return c;
    return -1;
}

/* The checks of one glTF file: the first failure is kept, with where. */
typedef struct _gl_check {
    const _json *j;
    int root;
    char where[96];
    char why[200];
    int failed;
    int counts[16]; /* length of each top-level array, by _GL_* */
    int *items[16]; /* and its elements */
} _gl_check;

enum { _GL_ACCESSORS, _GL_ANIMATIONS, _GL_BUFFERS, _GL_BUFFERVIEWS, _GL_CAMERAS, _GL_IMAGES, _GL_MATERIALS, _GL_MESHES,
       _GL_NODES, _GL_SAMPLERS, _GL_SCENES, _GL_SKINS, _GL_TEXTURES, _GL_NARRAYS };
static const char *const _gl_array_names[_GL_NARRAYS] = {
    "accessors", "animations", "buffers", "bufferViews", "cameras", "images", "materials",
    "meshes", "nodes", "samplers", "scenes", "skins", "textures"};

static int _gl_fail(_gl_check *g, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int _gl_fail(_gl_check *g, const char *fmt, ...)
{
    if (!g->failed) {
        va_list ap;
        va_start(ap, fmt);
        sy_vsnprintf(g->why, sizeof g->why, fmt, ap);
        va_end(ap);
        g->failed = 1;
    }
    return 0;
}

/* An integer member: 0 when it is absent (*out = dflt) or present and
 * valid, else a failure. Values beyond 2^53 are no byte count of a file. */
static int _gl_int(_gl_check *g, int obj, const char *key, int required, double lo, double hi, double dflt,
                   double *out)
{
    int v = _j_get(g->j, obj, key);
    *out = dflt;
    if (v < 0) return required ? _gl_fail(g, "%s has no %s", g->where, key) : 1;
    const _jval *x = &g->j->v[v];
    if (x->type != _J_NUMBER || x->num != floor(x->num) || x->num < lo || x->num > hi)
        return _gl_fail(g, "%s.%s must be an integer %.0f..%.0f", g->where, key, lo, hi);
    *out = x->num;
    return 1;
}

/* An index into a top-level array. */
static int _gl_index(_gl_check *g, int obj, const char *key, int required, int target, double *out)
{
    double tmp;
    if (!out) out = &tmp;
    int v = _j_get(g->j, obj, key);
    if (v < 0) {
        *out = -1;
        return required ? _gl_fail(g, "%s has no %s", g->where, key) : 1;
    }
    if (!_gl_int(g, obj, key, 1, 0, 2147483647.0, -1, out)) return 0;
    if (*out >= g->counts[target])
        return _gl_fail(g, "%s.%s = %.0f, but the file has %d %s", g->where, key, *out, g->counts[target],
                        _gl_array_names[target]);
    return 1;
}

/* Every element of an array member is an index into `target`. */
static int _gl_index_list(_gl_check *g, int obj, const char *key, int target)
{
    int a = _j_get(g->j, obj, key);
    if (a < 0) return 1;
    if (g->j->v[a].type != _J_ARRAY) return _gl_fail(g, "%s.%s must be an array", g->where, key);
    int k = 0;
    for (int c = g->j->v[a].child; c >= 0; c = g->j->v[c].next, k++) {
        const _jval *x = &g->j->v[c];
        if (x->type != _J_NUMBER || x->num != floor(x->num) || x->num < 0 || x->num >= g->counts[target])
            return _gl_fail(g, "%s.%s[%d] is no index of the file's %d %s", g->where, key, k, g->counts[target],
                            _gl_array_names[target]);
    }
    return 1;
}

/* A texture reference ({"index": N}) of a material, where present. */
static int _gl_texref(_gl_check *g, int obj, const char *key)
{
    int t = _j_get(g->j, obj, key);
    if (t < 0) return 1;
    size_t n = strlen(g->where);
    snprintf(g->where + n, sizeof g->where - n, ".%s", key);
    if (g->j->v[t].type != _J_OBJECT) return _gl_fail(g, "%s must be an object", g->where);
    int ok = _gl_index(g, t, "index", 1, _GL_TEXTURES, NULL);
    g->where[n] = '\0';
    return ok;
}

static int _gl_component_size(double type)
{
    switch ((int)type) {
    case 5120: case 5121: return 1; /* (unsigned) byte */
    case 5122: case 5123: return 2; /* (unsigned) short */
    case 5125: case 5126: return 4; /* unsigned int, float */
    default: return 0;
    }
}

static int _gl_type_components(const _jval *t)
{
    static const struct {
        const char *name;
        int n;
    } types[] = {{"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4}, {"MAT2", 4}, {"MAT3", 9}, {"MAT4", 16}};
    if (t->type != _J_STRING) return 0;
    for (size_t k = 0; k < sizeof types / sizeof types[0]; k++)
        if (strcmp(t->str, types[k].name) == 0) return types[k].n;
    return 0;
}

typedef struct _gl_view {
    double length, stride;
} _gl_view;

/* `count` elements of `elem` bytes, `stride` apart (0: packed), from
 * `offset` of buffer view `view` lie in it. */
static int _gl_span(_gl_check *g, const _gl_view *v, double view, double stride, double offset, double count,
                    double elem)
{
    if (stride <= 0) stride = elem;
    if (offset + stride * (count - 1) + elem > v->length)
        return _gl_fail(g, "%s: %.0f elements of %.0f bytes from byte %.0f need more than bufferViews[%.0f]'s %.0f bytes",
                        g->where, count, elem, offset, view, v->length);
    return 1;
}

static int _gl_accessors(_gl_check *g, const _gl_view *views)
{
    const _json *j = g->j;
    for (int k = 0; k < g->counts[_GL_ACCESSORS]; k++) {
        int a = g->items[_GL_ACCESSORS][k];
        snprintf(g->where, sizeof g->where, "accessors[%d]", k);
        double ctype, count, view, offset;
        if (!_gl_int(g, a, "componentType", 1, 0, 1e9, 0, &ctype)) return 0;
        int csize = _gl_component_size(ctype);
        if (!csize) return _gl_fail(g, "%s.componentType %.0f is none of glTF's", g->where, ctype);
        int t = _j_get(j, a, "type"), comps = t >= 0 ? _gl_type_components(&j->v[t]) : 0;
        if (t < 0) return _gl_fail(g, "%s has no type", g->where);
        if (!comps) return _gl_fail(g, "%s.type must be SCALAR, VEC2, VEC3, VEC4, MAT2, MAT3 or MAT4", g->where);
        if (!_gl_int(g, a, "count", 1, 1, 9007199254740992.0, 0, &count) ||
            !_gl_index(g, a, "bufferView", 0, _GL_BUFFERVIEWS, &view) ||
            !_gl_int(g, a, "byteOffset", 0, 0, 9007199254740992.0, 0, &offset))
            return 0;
        double elem = (double)csize * comps;
        /* Without a buffer view the importer makes `count` zeros. */
        if (view < 0 && count > IMPORT_MAX_VERTICES)
            return _gl_fail(g, "%s: %.0f elements and no bufferView; a plant has at most %u", g->where, count,
                            IMPORT_MAX_VERTICES);
        if (view >= 0 && !_gl_span(g, &views[(int)view], view, views[(int)view].stride, offset, count, elem)) return 0;
        int sp = _j_get(j, a, "sparse");
        if (sp < 0) continue;
        snprintf(g->where, sizeof g->where, "accessors[%d].sparse", k);
        double scount;
        if (!_gl_int(g, sp, "count", 1, 1, count, 0, &scount)) return 0;
        static const char *const parts[2] = {"indices", "values"};
        for (int p = 0; p < 2; p++) {
            int o = _j_get(j, sp, parts[p]);
            snprintf(g->where, sizeof g->where, "accessors[%d].sparse.%s", k, parts[p]);
            if (o < 0 || j->v[o].type != _J_OBJECT) return _gl_fail(g, "%s must be an object", g->where);
            double sview, soff, sctype = 0;
            if (!_gl_index(g, o, "bufferView", 1, _GL_BUFFERVIEWS, &sview) ||
                !_gl_int(g, o, "byteOffset", 0, 0, 9007199254740992.0, 0, &soff) ||
                (p == 0 && !_gl_int(g, o, "componentType", 1, 0, 1e9, 0, &sctype)))
                return 0;
            if (p == 0 && sctype != 5121 && sctype != 5123 && sctype != 5125)
                return _gl_fail(g, "%s.componentType must be 5121, 5123 or 5125", g->where);
            double selem = p == 0 ? (double)_gl_component_size(sctype) : elem;
            /* Sparse data is packed: no stride of the view applies. */
            if (!_gl_span(g, &views[(int)sview], sview, 0, soff, scount, selem)) return 0;
        }
    }
    return 1;
}

/* Nodes form trees: no node has two parents, and no chain of children
 * comes back to where it started (the importer recurses along them). */
static int _gl_nodes(_gl_check *g)
{
    const _json *j = g->j;
    int n = g->counts[_GL_NODES];
    if (n == 0) return 1;
    int *parent = sy_malloc(2 * (size_t)n * sizeof *parent), *state = parent + n;
    if (!parent) return _gl_fail(g, "out of memory");
    for (int k = 0; k < n; k++) parent[k] = -1, state[k] = 0;
    int ok = 1;
    for (int k = 0; k < n && ok; k++) {
        int node = g->items[_GL_NODES][k];
        snprintf(g->where, sizeof g->where, "nodes[%d]", k);
        if (j->v[node].type != _J_OBJECT) {
            ok = _gl_fail(g, "%s must be an object", g->where);
            break;
        }
        ok = _gl_index(g, node, "mesh", 0, _GL_MESHES, NULL) && _gl_index(g, node, "camera", 0, _GL_CAMERAS, NULL) &&
             _gl_index(g, node, "skin", 0, _GL_SKINS, NULL) && _gl_index_list(g, node, "children", _GL_NODES);
        int ch = _j_get(j, node, "children");
        for (int c = ch >= 0 ? j->v[ch].child : -1; ok && c >= 0; c = j->v[c].next) {
            int child = (int)j->v[c].num;
            if (child == k) ok = _gl_fail(g, "nodes[%d] is its own child", k);
            else if (parent[child] >= 0)
                ok = _gl_fail(g, "nodes[%d] is a child twice over (of nodes[%d] and nodes[%d])", child, parent[child], k);
            else parent[child] = k;
        }
    }
    /* Up from each node to a root, or to a node already known to reach
     * one (state 2); meeting the walk itself (state 1) is a cycle. */
    for (int k = 0; k < n && ok; k++) {
        int p = k;
        while (p >= 0 && state[p] == 0) state[p] = 1, p = parent[p];
        if (p >= 0 && state[p] == 1) ok = _gl_fail(g, "nodes[%d] is its own ancestor", p);
        for (int q = k; q >= 0 && state[q] == 1; q = parent[q]) state[q] = 2;
    }
    sy_free(parent);
    return ok;
}

/* The GLB's binary chunk, for the buffer without a uri. */
typedef struct _gl_bin {
    int present;
    size_t length;
} _gl_bin;

static size_t _gl_base64_bytes(const char *data, size_t n)
{
    while (n && data[n - 1] == '=') n--;
    return n / 4 * 3 + (n % 4 >= 2 ? n % 4 - 1 : 0);
}

/* Percent escapes of a uri decoded, in place. */
static void _gl_unescape(char *s)
{
    char *d = s;
    for (const char *p = s; *p; p++) {
        unsigned v;
        if (p[0] == '%' && p[1] && p[2] && _j_hex(p + 1, 2, &v)) {
            *d++ = (char)v;
            p += 2;
            continue;
        }
        *d++ = *p;
    }
    *d = '\0';
}

static long long _gl_file_size(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode) ? (long long)st.st_size : -1;
}

static int _gl_buffers(_gl_check *g, const char *path, const _gl_bin *bin, double *lengths)
{
    const _json *j = g->j;
    for (int k = 0; k < g->counts[_GL_BUFFERS]; k++) {
        int b = g->items[_GL_BUFFERS][k];
        snprintf(g->where, sizeof g->where, "buffers[%d]", k);
        if (!_gl_int(g, b, "byteLength", 1, 1, 9007199254740992.0, 0, &lengths[k])) return 0;
        int u = _j_get(j, b, "uri");
        if (u < 0) {
            if (k != 0 || !bin->present) return _gl_fail(g, "%s has no uri and is not a GLB's binary chunk", g->where);
            if (lengths[k] > (double)bin->length)
                return _gl_fail(g, "%s.byteLength is %.0f but the binary chunk holds %zu bytes", g->where, lengths[k],
                                bin->length);
            continue;
        }
        const _jval *uri = &j->v[u];
        if (uri->type != _J_STRING) return _gl_fail(g, "%s.uri must be a string", g->where);
        if (strncmp(uri->str, "data:", 5) == 0) {
            const char *comma = strchr(uri->str, ',');
            if (!comma) return _gl_fail(g, "%s.uri is a data uri without ','", g->where);
            if (comma - uri->str >= 7 && memcmp(comma - 7, ";base64", 7) == 0) {
                size_t have = _gl_base64_bytes(comma + 1, strlen(comma + 1));
                if (lengths[k] > (double)have)
                    return _gl_fail(g, "%s.byteLength is %.0f but its data uri holds %zu bytes", g->where, lengths[k],
                                    have);
            }
            continue;
        }
        /* A file beside the model, named as is or with its %XX decoded. */
        char *file = sy_path_join_dir(path, uri->str), *plain = sy_strdup(uri->str);
        if (!file || !plain) {
            sy_free(file);
            sy_free(plain);
            return _gl_fail(g, "out of memory");
        }
        long long size = _gl_file_size(file);
        _gl_unescape(plain);
        char *decoded = size < 0 ? sy_path_join_dir(path, plain) : NULL;
        if (decoded) size = _gl_file_size(decoded);
        sy_free(decoded);
        sy_free(plain);
        int ok = 1;
        if (size < 0) ok = _gl_fail(g, "%s.uri: cannot open %s", g->where, file);
        else if ((double)size < lengths[k])
            ok = _gl_fail(g, "%s.byteLength is %.0f but %s has %lld bytes", g->where, lengths[k], file, size);
        sy_free(file);
        if (!ok) return 0;
    }
    return 1;
}

static int _gl_check_json(_gl_check *g, const char *path, const _gl_bin *bin)
{
    const _json *j = g->j;
    int root = g->root;
    snprintf(g->where, sizeof g->where, "asset");
    int asset = _j_get(j, root, "asset"), ver = _j_get(j, asset, "version");
    if (ver < 0 || j->v[ver].type != _J_STRING) return _gl_fail(g, "no asset.version");
    /* glTF 1.0 has another layout; assimp reads it with another importer. */
    if (j->v[ver].str[0] != '2') return 1;
    for (int a = 0; a < _GL_NARRAYS; a++) {
        int v = _j_get(j, root, _gl_array_names[a]);
        if (v < 0) continue;
        if (j->v[v].type != _J_ARRAY) return _gl_fail(g, "%s must be an array", _gl_array_names[a]);
        g->counts[a] = j->v[v].count;
        g->items[a] = sy_malloc((size_t)g->counts[a] * sizeof *g->items[a] + 1);
        if (!g->items[a]) return _gl_fail(g, "out of memory");
        for (int c = j->v[v].child, k = 0; c >= 0; c = j->v[c].next, k++) {
            if (j->v[c].type != _J_OBJECT) return _gl_fail(g, "%s[%d] must be an object", _gl_array_names[a], k);
            g->items[a][k] = c;
        }
    }
    double *lengths = sy_calloc((size_t)g->counts[_GL_BUFFERS] + 1, sizeof *lengths);
    _gl_view *views = sy_calloc((size_t)g->counts[_GL_BUFFERVIEWS] + 1, sizeof *views);
    if (!lengths || !views) {
        sy_free(lengths);
        sy_free(views);
        return _gl_fail(g, "out of memory");
    }
    int ok = _gl_buffers(g, path, bin, lengths);
    for (int k = 0; ok && k < g->counts[_GL_BUFFERVIEWS]; k++) {
        int v = g->items[_GL_BUFFERVIEWS][k];
        snprintf(g->where, sizeof g->where, "bufferViews[%d]", k);
        double buf = 0, off = 0, len = 0;
        ok = _gl_index(g, v, "buffer", 1, _GL_BUFFERS, &buf) &&
             _gl_int(g, v, "byteOffset", 0, 0, 9007199254740992.0, 0, &off) &&
             _gl_int(g, v, "byteLength", 1, 1, 9007199254740992.0, 0, &len) &&
             _gl_int(g, v, "byteStride", 0, 4, 252, 0, &views[k].stride);
        if (ok && off + len > lengths[(int)buf])
            ok = _gl_fail(g, "%s: bytes %.0f..%.0f lie outside buffers[%.0f]'s %.0f", g->where, off, off + len,
                          buf, lengths[(int)buf]);
        views[k].length = len;
    }
    ok = ok && _gl_accessors(g, views);
    sy_free(lengths);
    sy_free(views);
    for (int k = 0; ok && k < g->counts[_GL_MESHES]; k++) {
        int m = g->items[_GL_MESHES][k], prims = _j_get(j, m, "primitives");
        snprintf(g->where, sizeof g->where, "meshes[%d]", k);
        if (prims < 0 || j->v[prims].type != _J_ARRAY || j->v[prims].count == 0)
            return _gl_fail(g, "%s.primitives must be an array of at least one", g->where);
        int p = 0;
        for (int pr = j->v[prims].child; ok && pr >= 0; pr = j->v[pr].next, p++) {
            snprintf(g->where, sizeof g->where, "meshes[%d].primitives[%d]", k, p);
            int attrs = _j_get(j, pr, "attributes");
            if (j->v[pr].type != _J_OBJECT || attrs < 0 || j->v[attrs].type != _J_OBJECT)
                return _gl_fail(g, "%s needs an attributes object", g->where);
            double mode;
            ok = _gl_index(g, pr, "indices", 0, _GL_ACCESSORS, NULL) &&
                 _gl_index(g, pr, "material", 0, _GL_MATERIALS, NULL) &&
                 _gl_int(g, pr, "mode", 0, 0, 6, 4, &mode);
            for (int at = j->v[attrs].child; ok && at >= 0; at = j->v[at].next) {
                const _jval *x = &j->v[at];
                if (x->type != _J_NUMBER || x->num != floor(x->num) || x->num < 0 || x->num >= g->counts[_GL_ACCESSORS])
                    ok = _gl_fail(g, "%s.attributes.%s is no index of the file's %d accessors", g->where, x->key,
                                  g->counts[_GL_ACCESSORS]);
            }
            int targets = _j_get(j, pr, "targets");
            if (ok && targets >= 0 && j->v[targets].type != _J_ARRAY)
                ok = _gl_fail(g, "%s.targets must be an array", g->where);
            for (int t = targets >= 0 ? j->v[targets].child : -1; ok && t >= 0; t = j->v[t].next) {
                if (j->v[t].type != _J_OBJECT) ok = _gl_fail(g, "%s.targets must hold objects", g->where);
                for (int at = j->v[t].child; ok && at >= 0; at = j->v[at].next) {
                    const _jval *x = &j->v[at];
                    if (x->type != _J_NUMBER || x->num != floor(x->num) || x->num < 0 ||
                        x->num >= g->counts[_GL_ACCESSORS])
                        ok = _gl_fail(g, "%s.targets: %s is no index of the file's accessors", g->where, x->key);
                }
            }
        }
    }
    ok = ok && _gl_nodes(g);
    for (int k = 0; ok && k < g->counts[_GL_SCENES]; k++) {
        snprintf(g->where, sizeof g->where, "scenes[%d]", k);
        ok = _gl_index_list(g, g->items[_GL_SCENES][k], "nodes", _GL_NODES);
    }
    snprintf(g->where, sizeof g->where, "the file");
    ok = ok && _gl_index(g, root, "scene", 0, _GL_SCENES, NULL);
    for (int k = 0; ok && k < g->counts[_GL_MATERIALS]; k++) {
        int m = g->items[_GL_MATERIALS][k], pbr = _j_get(j, m, "pbrMetallicRoughness");
        snprintf(g->where, sizeof g->where, "materials[%d]", k);
        ok = _gl_texref(g, m, "normalTexture") && _gl_texref(g, m, "occlusionTexture") &&
             _gl_texref(g, m, "emissiveTexture");
        if (ok && pbr >= 0) {
            snprintf(g->where, sizeof g->where, "materials[%d].pbrMetallicRoughness", k);
            ok = _gl_texref(g, pbr, "baseColorTexture") && _gl_texref(g, pbr, "metallicRoughnessTexture");
        }
    }
    for (int k = 0; ok && k < g->counts[_GL_TEXTURES]; k++) {
        int t = g->items[_GL_TEXTURES][k];
        snprintf(g->where, sizeof g->where, "textures[%d]", k);
        ok = _gl_index(g, t, "source", 0, _GL_IMAGES, NULL) && _gl_index(g, t, "sampler", 0, _GL_SAMPLERS, NULL);
    }
    for (int k = 0; ok && k < g->counts[_GL_IMAGES]; k++) {
        snprintf(g->where, sizeof g->where, "images[%d]", k);
        ok = _gl_index(g, g->items[_GL_IMAGES][k], "bufferView", 0, _GL_BUFFERVIEWS, NULL);
    }
    for (int k = 0; ok && k < g->counts[_GL_SKINS]; k++) {
        int s = g->items[_GL_SKINS][k];
        snprintf(g->where, sizeof g->where, "skins[%d]", k);
        ok = _gl_index(g, s, "inverseBindMatrices", 0, _GL_ACCESSORS, NULL) &&
             _gl_index(g, s, "skeleton", 0, _GL_NODES, NULL) && _gl_index_list(g, s, "joints", _GL_NODES);
    }
    for (int k = 0; ok && k < g->counts[_GL_ANIMATIONS]; k++) {
        int an = g->items[_GL_ANIMATIONS][k];
        int ch = _j_get(j, an, "channels"), sm = _j_get(j, an, "samplers");
        snprintf(g->where, sizeof g->where, "animations[%d]", k);
        if (ch < 0 || sm < 0 || j->v[ch].type != _J_ARRAY || j->v[sm].type != _J_ARRAY)
            return _gl_fail(g, "%s needs channels and samplers arrays", g->where);
        int nsm = j->v[sm].count, c = 0;
        for (int s = j->v[sm].child; ok && s >= 0; s = j->v[s].next) {
            if (j->v[s].type != _J_OBJECT) return _gl_fail(g, "%s.samplers must hold objects", g->where);
            ok = _gl_index(g, s, "input", 1, _GL_ACCESSORS, NULL) && _gl_index(g, s, "output", 1, _GL_ACCESSORS, NULL);
        }
        for (int x = j->v[ch].child; ok && x >= 0; x = j->v[x].next, c++) {
            snprintf(g->where, sizeof g->where, "animations[%d].channels[%d]", k, c);
            double s;
            int target = _j_get(j, x, "target");
            if (j->v[x].type != _J_OBJECT || target < 0 || j->v[target].type != _J_OBJECT)
                return _gl_fail(g, "%s needs a target object", g->where);
            ok = _gl_int(g, x, "sampler", 1, 0, nsm - 1, 0, &s) && _gl_index(g, target, "node", 0, _GL_NODES, NULL);
        }
    }
    return ok;
}

static uint32_t _gl_u32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* The whole check of a .gltf or .glb file (or any file that starts like a GLB). */
static sy_status _import_gltf_check(const char *path, const unsigned char *data, size_t size, sy_error *err)
{
    const char *json = (const char *)data;
    size_t json_len = size;
    _gl_bin bin = {0};
    if (size >= 4 && memcmp(data, "glTF", 4) == 0) {
        if (size < 12) return sy_fail(err, SY_ERR_INPUT, "%s: a GLB file of %zu bytes; its header alone has 12", path, size);
        uint32_t version = _gl_u32(data + 4), length = _gl_u32(data + 8);
        if (version != 1 && version != 2)
            return sy_fail(err, SY_ERR_INPUT, "%s: GLB version %u; glTF binaries are version 2 (or the older 1)", path,
                           version);
        if (length != size)
            return sy_fail(err, SY_ERR_INPUT, "%s: the GLB header says %u bytes but the file has %zu", path, length, size);
        if (version == 1) { /* header: magic, version, length, content length, format 0 (JSON) */
            if (size < 20 || _gl_u32(data + 16) != 0 || _gl_u32(data + 12) > size - 20)
                return sy_fail(err, SY_ERR_INPUT, "%s: a GLB 1 header whose JSON does not fit the file", path);
            json = (const char *)data + 20;
            json_len = _gl_u32(data + 12);
        } else {
            /* Chunks: length, type, data; the JSON first, then the binary one. */
            size_t at = 12;
            for (int chunk = 0; at < size; chunk++) {
                if (size - at < 8)
                    return sy_fail(err, SY_ERR_INPUT, "%s: GLB chunk %d at byte %zu: a header of %zu bytes, not 8", path,
                                   chunk, at, size - at);
                uint32_t clen = _gl_u32(data + at), type = _gl_u32(data + at + 4);
                if (clen > size - at - 8)
                    return sy_fail(err, SY_ERR_INPUT, "%s: GLB chunk %d at byte %zu says %u bytes but %zu follow", path,
                                   chunk, at, clen, size - at - 8);
                if (chunk == 0 && type != 0x4E4F534Au) /* "JSON" */
                    return sy_fail(err, SY_ERR_INPUT, "%s: the first GLB chunk is not JSON", path);
                if (chunk == 0) json = (const char *)data + at + 8, json_len = clen;
                if (chunk == 1 && type == 0x004E4942u) bin.present = 1, bin.length = clen; /* "BIN\0" */
                at += 8 + (size_t)clen;
            }
            if (at == 12) return sy_fail(err, SY_ERR_INPUT, "%s: a GLB file without chunks", path);
        }
    } else if (json_len >= 3 && memcmp(json, "\xEF\xBB\xBF", 3) == 0) {
        json += 3, json_len -= 3;
    }
    _json j;
    int root = _j_parse(&j, json, json_len);
    sy_status st = SY_OK;
    if (root < 0) {
        st = sy_fail(err, strcmp(j.why, "out of memory") == 0 ? SY_ERR_RUNTIME : SY_ERR_INPUT,
                     "%s: not a glTF file: its JSON has %s at byte %zu", path, j.why, j.at);
    } else {
        _gl_check g = {.j = &j, .root = root};
        if (!_gl_check_json(&g, path, &bin))
            st = sy_fail(err, strcmp(g.why, "out of memory") == 0 ? SY_ERR_RUNTIME : SY_ERR_INPUT,
                         "%s: not a valid glTF file: %s", path, g.why);
        for (int a = 0; a < _GL_NARRAYS; a++) sy_free(g.items[a]);
    }
    _j_free(&j);
    return st;
}

/* A glTF file, by its name or by a GLB's magic whatever its name (assimp
 * also tries its importers on content), is checked before assimp reads it. */
static sy_status _import_gltf_file(const char *path, sy_error *err)
{
    char ext[8];
    sy_path_ext(path, ext, sizeof ext);
    int gltf = strcmp(ext, "gltf") == 0 || strcmp(ext, "glb") == 0;
    if (!gltf) {
        FILE *f = fopen(path, "rb");
        unsigned char magic[4];
        gltf = f && fread(magic, 1, 4, f) == 4 && memcmp(magic, "glTF", 4) == 0;
        if (f) fclose(f);
    }
    if (!gltf) return SY_OK;
    void *data;
    size_t size;
    sy_status st = sy_file_read(path, &data, &size, err);
    if (st) return st;
    st = _import_gltf_check(path, data, size, err);
    sy_free(data);
    return st;
}

/* The import itself, in whichever process runs it. */
static sy_status _import_direct(const veg_species_desc *desc, int channel, unsigned flags, size_t max_tris, veg_mesh *out,
                                veg_material **materials, int *material_count, sy_error *err)
{
    const char *path = desc->model;
    _import_ctx c = {.desc = desc, .path = path, .channel = channel, .flags = flags, .max_tris = max_tris};
    char ext[8];
    sy_status st = SY_OK;
    if (!(flags & VEG_IMPORT_NO_PRECHECK)) {
        if (strcmp(sy_path_ext(path, ext, sizeof ext), "obj") == 0) st = _import_obj_check(path, err);
        if (!st) st = _import_gltf_file(path, err);
        if (st) return st;
    }

    struct aiPropertyStore *props = aiCreatePropertyStore();
    if (!props) return sy_fail(err, SY_ERR_RUNTIME, "%s: out of memory", path);
    /* SortByPType splits meshes of mixed primitives; the points and lines it
     * sorts out are skipped below rather than removed by assimp, so a model
     * of lines only gets "no triangles" instead of assimp's "No meshes
     * remaining". */
    aiSetImportPropertyInteger(props, AI_CONFIG_PP_SBP_REMOVE, 0);
    /* With an explicit up axis, Collada's data stays in the file's axes so
     * the override means the same thing as for every other format. */
    if (desc->up_axis) aiSetImportPropertyInteger(props, AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, 1);
    aiSetImportPropertyInteger(props, AI_CONFIG_IMPORT_FBX_READ_ANIMATIONS, 0);
    aiSetImportPropertyInteger(props, AI_CONFIG_IMPORT_FBX_READ_CAMERAS, 0);
    aiSetImportPropertyInteger(props, AI_CONFIG_IMPORT_FBX_READ_LIGHTS, 0);
    /* Normals made for a model that has none are smoothed only across
     * edges under 60 degrees, a modelling tool's usual smoothing angle:
     * assimp's own default (175) would shade a cube as a ball and a
     * low-poly trunk's flat facets into each other. With a limit assimp
     * compares every corner at a point with every other, so an obstacle,
     * whose normals nothing reads, gets none made: a file of a million
     * faces on three vertices is then refused by its count at once. */
    aiSetImportPropertyFloat(props, AI_CONFIG_PP_GSN_MAX_SMOOTHING_ANGLE, 60.0f);
    /* v = 0 is the top row of our images (assimp's native v = 0 is the bottom). */
    const unsigned normals = (flags & _IMPORT_GEOMETRY) ? 0u : (unsigned)aiProcess_GenSmoothNormals;
    const unsigned steps = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | normals |
                           aiProcess_PreTransformVertices | aiProcess_SortByPType | aiProcess_ValidateDataStructure |
                           aiProcess_FlipUVs;
    /* The C API catches what the importers throw and returns NULL. */
    const struct aiScene *scene = aiImportFileExWithProperties(path, steps, NULL, props);
    aiReleasePropertyStore(props);
    if (!scene) {
        const char *why = aiGetErrorString();
        why = why && why[0] ? why : "unknown error";
        /* A file with nothing drawable in it fails assimp's validation. */
        if (strstr(why, "mNumMeshes is 0") || strstr(why, "No meshes remaining"))
            return sy_fail(err, SY_ERR_INPUT, "%s: no triangles (assimp: %s)", path, why);
        return sy_fail(err, SY_ERR_INPUT, "%s: cannot import the model: %s", path, why);
    }
    c.scene = scene;
    st = _import_scene(&c, out, err);
    aiReleaseImport(scene);
    sy_free(c.mat_tris);
    sy_free(c.dense);
    if (st) {
        for (int k = 0; c.mats && k < c.ndense; k++) veg_material_free(&c.mats[k]);
        sy_free(c.mats);
        veg_mesh_free(out);
        return st;
    }
    *materials = c.mats;
    *material_count = c.ndense;
    return SY_OK;
}

/* ---- the import in a child process -------------------------------------------- */

/* Checks catch the hostile files we know of, but assimp's importers are
 * large and crash on others: a model file is imported in a child process
 * that may die. It gets a memory budget (the process as forked plus
 * IMPORT_MEMORY_BASE and IMPORT_MEMORY_PER_BYTE times the file), bounded
 * CPU and wall time, and its crash signals left to kill it; it sends the
 * finished mesh and materials back through a pipe, and the parent checks
 * what it receives as it would check a file. A crash or a limit is an
 * input error naming the model; a reply that is not whole, a runtime one. */

#define IMPORT_MEMORY_BASE (3ull << 30)
#define IMPORT_MEMORY_PER_BYTE 16ull
#define IMPORT_CPU_SECONDS 300
#define IMPORT_WALL_SECONDS 600

#define _REPLY_MAGIC 0x53594d31u /* "SYM1" */

typedef struct _import_reply {
    uint32_t magic;
    int32_t status;
    uint32_t msg_len;
    int32_t submesh_count, material_count;
    uint64_t vertex_count, index_count;
} _import_reply;

static int _import_write(int fd, const void *p, size_t n)
{
    const char *c = p;
    while (n) {
        ssize_t w = write(fd, c, n);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) return 0;
        c += w;
        n -= (size_t)w;
    }
    return 1;
}

static int _import_read(int fd, void *p, size_t n)
{
    char *c = p;
    while (n) {
        ssize_t r = read(fd, c, n);
        if (r < 0 && errno == EINTR) continue;
        if (r <= 0) return 0;
        c += r;
        n -= (size_t)r;
    }
    return 1;
}

/* Bytes of a texture's whole mip chain, and its level offsets, as
 * veg_texture_from_image lays them out; 0 for sizes no texture has. */
static size_t _import_texture_bytes(int width, int height, int levels, size_t offset[16])
{
    if (width < 1 || height < 1 || width > 65536 || height > 65536 || levels < 1 || levels > 16) return 0;
    int want = 1;
    for (int w = width, h = height; (w > 1 || h > 1) && want < 16; want++) {
        w = w > 1 ? w / 2 : 1;
        h = h > 1 ? h / 2 : 1;
    }
    if (levels != want) return 0;
    size_t total = 0;
    for (int l = 0, w = width, h = height; l < levels; l++) {
        offset[l] = total;
        total += 4 * (size_t)w * (size_t)h;
        w = w > 1 ? w / 2 : 1;
        h = h > 1 ? h / 2 : 1;
    }
    return total;
}

static int _import_send(int fd, sy_status st, const sy_error *e, const veg_mesh *m, const veg_material *mats, int nmat)
{
    _import_reply r = {.magic = _REPLY_MAGIC, .status = (int32_t)st};
    if (st) {
        r.msg_len = (uint32_t)strlen(e->msg);
        return _import_write(fd, &r, sizeof r) && _import_write(fd, e->msg, r.msg_len);
    }
    r.vertex_count = m->vertex_count;
    r.index_count = m->index_count;
    r.submesh_count = m->submesh_count;
    r.material_count = nmat;
    int ok = _import_write(fd, &r, sizeof r) && _import_write(fd, m->vertices, m->vertex_count * sizeof *m->vertices) &&
             _import_write(fd, m->indices, m->index_count * sizeof *m->indices) &&
             _import_write(fd, m->submeshes, (size_t)m->submesh_count * sizeof *m->submeshes) &&
             _import_write(fd, mats, (size_t)nmat * sizeof *mats);
    for (int k = 0; ok && k < nmat; k++) {
        size_t offset[16];
        const veg_texture *t = &mats[k].texture;
        ok = _import_write(fd, t->pixels, _import_texture_bytes(t->width, t->height, t->levels, offset));
    }
    return ok;
}

/* Reads and checks the reply; on failure *mats and out are left empty. */
static sy_status _import_receive(int fd, const char *path, veg_mesh *out, veg_material **mats, int *nmat, int *complete,
                                 sy_error *err)
{
    _import_reply r;
    *complete = 0;
    if (!_import_read(fd, &r, sizeof r)) return SY_ERR_RUNTIME; /* the child died first: the caller says why */
    if (r.magic != _REPLY_MAGIC) return sy_fail(err, SY_ERR_RUNTIME, "%s: the import process sent a bad reply", path);
    if (r.status != SY_OK) {
        char msg[sizeof err->msg];
        uint32_t n = r.msg_len < sizeof msg - 1 ? r.msg_len : (uint32_t)sizeof msg - 1;
        if ((r.status != SY_ERR_RUNTIME && r.status != SY_ERR_INPUT) || !_import_read(fd, msg, n))
            return sy_fail(err, SY_ERR_RUNTIME, "%s: the import process sent a bad reply", path);
        msg[n] = '\0';
        *complete = 1;
        return sy_fail(err, (sy_status)r.status, "%s", msg);
    }
    /* What a file could say, the reply cannot say either. */
    if (r.vertex_count == 0 || r.vertex_count > IMPORT_MAX_VERTICES || r.index_count == 0 || r.index_count % 3 ||
        r.index_count > 3ull * IMPORT_MAX_TRIANGLES || r.material_count < 1 || r.material_count > IMPORT_MAX_MATERIALS ||
        r.submesh_count != r.material_count)
        return sy_fail(err, SY_ERR_RUNTIME, "%s: the import process sent a bad reply", path);
    sy_status st = SY_OK;
    out->vertex_count = (size_t)r.vertex_count;
    out->index_count = (size_t)r.index_count;
    out->submesh_count = r.submesh_count;
    out->vertices = sy_malloc(out->vertex_count * sizeof *out->vertices);
    out->indices = sy_malloc(out->index_count * sizeof *out->indices);
    out->submeshes = sy_malloc((size_t)out->submesh_count * sizeof *out->submeshes);
    veg_material *m = sy_calloc((size_t)r.material_count, sizeof *m);
    if (!out->vertices || !out->indices || !out->submeshes || !m)
        st = sy_fail(err, SY_ERR_RUNTIME, "%s: out of memory", path);
    int ok = st == SY_OK && _import_read(fd, out->vertices, out->vertex_count * sizeof *out->vertices) &&
             _import_read(fd, out->indices, out->index_count * sizeof *out->indices) &&
             _import_read(fd, out->submeshes, (size_t)out->submesh_count * sizeof *out->submeshes) &&
             _import_read(fd, m, (size_t)r.material_count * sizeof *m);
    int got = 0;
    for (int k = 0; ok && k < r.material_count; k++) {
        veg_texture *t = &m[k].texture;
        t->pixels = NULL;
        got = k + 1;
        size_t offset[16], bytes = _import_texture_bytes(t->width, t->height, t->levels, offset);
        ok = bytes && memcmp(offset, t->offset, (size_t)t->levels * sizeof offset[0]) == 0;
        if (ok && !(t->pixels = sy_malloc(bytes))) {
            st = sy_fail(err, SY_ERR_RUNTIME, "%s: out of memory", path);
            ok = 0;
        }
        ok = ok && _import_read(fd, t->pixels, bytes);
        m[k].name[sizeof m[k].name - 1] = '\0';
    }
    for (int k = got; k < r.material_count && m; k++) m[k].texture.pixels = NULL; /* never received */
    uint64_t next = 0;
    for (int s = 0; ok && s < out->submesh_count; s++) {
        const veg_submesh *sm = &out->submeshes[s];
        ok = sm->material == s && sm->first_index == next && sm->index_count > 0 && sm->index_count % 3 == 0;
        next += sm->index_count;
    }
    ok = ok && next == out->index_count;
    for (size_t k = 0; ok && k < out->index_count; k++) ok = out->indices[k] < out->vertex_count;
    if (!ok || st) {
        for (int k = 0; m && k < r.material_count; k++) veg_material_free(&m[k]);
        sy_free(m);
        veg_mesh_free(out);
        memset(out, 0, sizeof *out);
        return st ? st : sy_fail(err, SY_ERR_RUNTIME, "%s: the import process sent a bad reply", path);
    }
    *mats = m;
    *nmat = r.material_count;
    *complete = 1;
    return SY_OK;
}

/* The child's limits. Best effort: where one cannot be set, the import
 * runs without it rather than not at all. */
static void _import_limit(const char *path)
{
    struct rlimit lim;
    if (getrlimit(RLIMIT_CPU, &lim) == 0 && (lim.rlim_max == RLIM_INFINITY || lim.rlim_max > IMPORT_CPU_SECONDS)) {
        lim.rlim_cur = lim.rlim_max = IMPORT_CPU_SECONDS;
        setrlimit(RLIMIT_CPU, &lim);
    }
    alarm(IMPORT_WALL_SECONDS);
    /* The address space the child starts with (a sanitizer's shadow, a GL
     * driver's mappings) plus the budget. */
    FILE *f = fopen("/proc/self/statm", "r");
    unsigned long long pages = 0;
    int have = f && fscanf(f, "%llu", &pages) == 1;
    if (f) fclose(f);
    struct stat st;
    long page = sysconf(_SC_PAGESIZE);
    if (!have || page <= 0) return;
    unsigned long long file = stat(path, &st) == 0 && st.st_size > 0 ? (unsigned long long)st.st_size : 0;
    unsigned long long budget = IMPORT_MEMORY_BASE + IMPORT_MEMORY_PER_BYTE * file;
    unsigned long long want = pages * (unsigned long long)page + budget;
    if (getrlimit(RLIMIT_AS, &lim) == 0 && (lim.rlim_cur == RLIM_INFINITY || lim.rlim_cur > want)) {
        lim.rlim_cur = (rlim_t)want;
        setrlimit(RLIMIT_AS, &lim);
    }
}

static void _import_child(int fd, const veg_species_desc *desc, int channel, unsigned flags, size_t max_tris)
{
    /* A crash kills the child plainly; the parent's handlers (an
     * interrupted run's clean-up, a sanitizer's report of a fault in an
     * uninstrumented library) are not the child's to run. An interrupt the
     * parent ignores, the child ignores too. */
    static const int sigs[] = {SIGSEGV, SIGBUS, SIGILL, SIGFPE, SIGABRT, SIGPIPE, SIGALRM, SIGXCPU,
                               SIGINT, SIGTERM, SIGHUP};
    for (size_t k = 0; k < sizeof sigs / sizeof sigs[0]; k++) {
        struct sigaction now;
        int interrupt = sigs[k] == SIGINT || sigs[k] == SIGTERM || sigs[k] == SIGHUP;
        if (interrupt && sigaction(sigs[k], NULL, &now) == 0 && now.sa_handler == SIG_IGN) continue;
        signal(sigs[k], SIG_DFL);
    }
    _import_limit(desc->model);
    veg_mesh m = {0};
    veg_material *mats = NULL;
    int nmat = 0;
    sy_error e = {0};
    sy_status st = _import_direct(desc, channel, flags, max_tris, &m, &mats, &nmat, &e);
    _exit(_import_send(fd, st, &e, &m, mats, nmat) ? 0 : 3);
}

static const char *_import_signal_name(int sig)
{
    switch (sig) {
    case SIGSEGV: return "a segmentation fault";
    case SIGBUS: return "a bus error";
    case SIGILL: return "an illegal instruction";
    case SIGFPE: return "an arithmetic fault";
    case SIGABRT: return "an abort";
    case SIGKILL: return "killed, perhaps for want of memory";
    default: return "a signal";
    }
}

static void _import_release(veg_mesh *out, veg_material **mats, int *nmat)
{
    for (int k = 0; *mats && k < *nmat; k++) veg_material_free(&(*mats)[k]);
    sy_free(*mats);
    *mats = NULL;
    *nmat = 0;
    veg_mesh_free(out);
    memset(out, 0, sizeof *out);
}

static sy_status _import_isolated(const veg_species_desc *desc, int channel, unsigned flags, size_t max_tris,
                                  veg_mesh *out, veg_material **mats, int *nmat, sy_error *err)
{
    const char *path = desc->model;
    int fds[2];
    if (pipe(fds) != 0) return sy_fail(err, SY_ERR_RUNTIME, "%s: cannot make a pipe to import it: %s", path, strerror(errno));
    /* Whatever the child's libraries print must not carry a copy of this
     * process's unwritten output with it. */
    fflush(NULL);
    pid_t pid = fork();
    if (pid < 0) {
        int e = errno;
        close(fds[0]);
        close(fds[1]);
        return sy_fail(err, SY_ERR_RUNTIME, "%s: cannot start the import process: %s", path, strerror(e));
    }
    if (pid == 0) {
        close(fds[0]);
        _import_child(fds[1], desc, channel, flags, max_tris);
    }
    close(fds[1]);
    sy_error e = {0};
    int complete;
    sy_status st = _import_receive(fds[0], path, out, mats, nmat, &complete, &e);
    close(fds[0]);
    int killed = 0;
    if (!complete && e.status) killed = kill(pid, SIGKILL) == 0; /* a bad reply: the child is of no more use */
    int status = 0;
    pid_t w;
    while ((w = waitpid(pid, &status, 0)) < 0 && errno == EINTR) {
    }
    /* A caller that lets children go unwaited (SIGCHLD ignored) still
     * gets a reply that came whole. */
    int reaped = w < 0 && errno == ECHILD;
    if (complete && (reaped || (w == pid && WIFEXITED(status) && WEXITSTATUS(status) == 0)))
        return st ? sy_fail(err, st, "%s", e.msg) : SY_OK;
    _import_release(out, mats, nmat);
    if (w == pid && WIFSIGNALED(status) && !(killed && WTERMSIG(status) == SIGKILL)) {
        int sig = WTERMSIG(status);
        if (sig == SIGXCPU || sig == SIGALRM)
            return sy_fail(err, SY_ERR_INPUT, "%s: importing the model took more than %d s and was stopped", path,
                           sig == SIGXCPU ? IMPORT_CPU_SECONDS : IMPORT_WALL_SECONDS);
        if (sig == SIGINT || sig == SIGTERM || sig == SIGHUP)
            return sy_fail(err, SY_ERR_RUNTIME, "%s: the import was interrupted (signal %d)", path, sig);
        return sy_fail(err, SY_ERR_INPUT, "%s: the model importer crashed on this file (%s, signal %d)", path,
                       _import_signal_name(sig), sig);
    }
    if (e.status) return sy_fail(err, e.status, "%s", e.msg);
    if (w == pid && WIFEXITED(status))
        return sy_fail(err, SY_ERR_RUNTIME, "%s: the import process ended with status %d before it replied", path,
                       WEXITSTATUS(status));
    return sy_fail(err, SY_ERR_RUNTIME, "%s: the import process was lost", path);
}

sy_status veg_import(const veg_species_desc *desc, veg_mesh *out, veg_material **materials, int *material_count,
                     int *weights_set, sy_error *err)
{
    return veg_import_ex(desc, 0, out, materials, material_count, weights_set, err);
}

sy_status veg_import_ex(const veg_species_desc *desc, unsigned flags, veg_mesh *out, veg_material **materials,
                        int *material_count, int *weights_set, sy_error *err)
{
    assert(desc && out && materials && material_count);
    memset(out, 0, sizeof *out);
    *materials = NULL;
    *material_count = 0;
    if (weights_set) *weights_set = 0;
    const char *path = desc->model;
    if (!path || !path[0]) return sy_fail(err, SY_ERR_INPUT, "model: no file given");
    if (!isfinite(desc->scale) || desc->scale < 0.0f)
        return sy_fail(err, SY_ERR_INPUT, "%s: scale %g must be positive (0 for 1)", path, (double)desc->scale);
    if (desc->up_axis < 0 || desc->up_axis > 2)
        return sy_fail(err, SY_ERR_INPUT, "%s: up_axis %d must be 0 (from the file), 1 (y) or 2 (z)", path,
                       desc->up_axis);
    if (desc->texture_count < 0 || (desc->texture_count > 0 && !desc->textures))
        return sy_fail(err, SY_ERR_INPUT, "%s: bad texture binding list", path);
    int channel = -1;
    const char *wc = desc->weight_channel;
    if (wc && wc[0]) {
        static const char chans[] = "rgba";
        const char *p = wc[1] ? NULL : strchr(chans, sy_ascii_tolower((unsigned char)wc[0]));
        if (!p) return sy_fail(err, SY_ERR_INPUT, "%s: weight_channel '%s' must be r, g, b or a", path, wc);
        channel = (int)(p - chans);
    }
    sy_status st = flags & VEG_IMPORT_IN_PROCESS
                       ? _import_direct(desc, channel, flags, IMPORT_MAX_TRIANGLES, out, materials, material_count, err)
                       : _import_isolated(desc, channel, flags, IMPORT_MAX_TRIANGLES, out, materials, material_count, err);
    if (st == SY_OK && weights_set) *weights_set = channel >= 0;
    return st;
}

sy_status veg_import_triangles(const char *path, int up_axis, size_t max_triangles, veg_triangles *out, sy_error *err)
{
    assert(out);
    memset(out, 0, sizeof *out);
    if (!path || !path[0]) return sy_fail(err, SY_ERR_INPUT, "model: no file given");
    if (up_axis < 0 || up_axis > 2)
        return sy_fail(err, SY_ERR_INPUT, "%s: up_axis %d must be 0 (from the file), 1 (y) or 2 (z)", path, up_axis);
    if (max_triangles == 0 || max_triangles > VEG_TRIANGLES_MAX) max_triangles = VEG_TRIANGLES_MAX;
    /* Said plainly here, rather than in assimp's words from the child. */
    FILE *f = fopen(path, "rb");
    if (!f) return sy_fail(err, SY_ERR_INPUT, "%s: cannot open the model: %s", path, strerror(errno));
    fclose(f);
    const veg_species_desc desc = {.model = path, .up_axis = up_axis};
    veg_mesh m = {0};
    veg_material *mats = NULL;
    int nmat = 0;
    sy_status st = _import_isolated(&desc, -1, _IMPORT_GEOMETRY, max_triangles, &m, &mats, &nmat, err);
    for (int k = 0; mats && k < nmat; k++) veg_material_free(&mats[k]);
    sy_free(mats);
    if (st) return st;
    out->xyz = sy_malloc(m.vertex_count * 3 * sizeof *out->xyz);
    out->indices = sy_malloc(m.index_count * sizeof *out->indices);
    if (!out->xyz || !out->indices) {
        veg_mesh_free(&m);
        veg_triangles_free(out);
        return sy_fail(err, SY_ERR_RUNTIME, "%s: out of memory", path);
    }
    for (size_t k = 0; k < m.vertex_count; k++) memcpy(out->xyz + 3 * k, m.vertices[k].pos, 3 * sizeof *out->xyz);
    memcpy(out->indices, m.indices, m.index_count * sizeof *out->indices);
    out->vertex_count = m.vertex_count;
    out->index_count = m.index_count;
    veg_mesh_free(&m);
    return SY_OK;
}

void veg_triangles_free(veg_triangles *t)
{
    if (!t) return;
    sy_free(t->xyz);
    sy_free(t->indices);
    memset(t, 0, sizeof *t);
}

