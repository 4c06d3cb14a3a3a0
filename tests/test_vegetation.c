#include "vegetation/vegetation.h"

#include <dirent.h>
#include <stdlib.h>

#include "test.h"
#include "test_util.h"

static veg_species *make(const char *model, uint64_t seed, float ratio)
{
    sy_error e = {0};
    veg_species *sp = NULL;
    /* A ratio given: LOD1 at that ratio, not the cheapest that keeps the outline. */
    veg_species_desc d = {.name = "t", .model = model, .seed = seed, .lod1_ratio = ratio, .lod1_silhouette = ratio != 0.0f ? 1.0f : 0.0f};
    if (veg_species_create(&d, &sp, &e) != SY_OK) fprintf(stderr, "%s: %s\n", model, e.msg);
    return sp;
}

typedef struct {
    float y, w;
} hw;

static int by_height(const void *a, const void *b)
{
    float x = ((const hw *)a)->y, y = ((const hw *)b)->y;
    return x < y ? -1 : x > y;
}

static int t_weights_follow_height(void)
{
    for (const char *const *name = veg_builtin_names(); *name; name++) {
        veg_species *sp = make(*name, 7, 0);
        REQUIRE(sp);
        for (int v = 0; v < sp->variant_count; v++) {
            const veg_mesh *m = &sp->lod[v][0];
            hw *a = malloc(m->vertex_count * sizeof *a);
            for (size_t k = 0; k < m->vertex_count; k++) a[k] = (hw){m->vertices[k].pos[1], m->vertices[k].weight};
            qsort(a, m->vertex_count, sizeof *a, by_height);
            int rises = 0;
            for (size_t k = 1; k < m->vertex_count; k++) rises += a[k].w > a[k - 1].w + 1e-6f && a[k].y > a[k - 1].y;
            CHECK_MSG(rises == 0, "%s: weight rises with height %d times", *name, rises);
            CHECK_NEAR(a[0].w, 1.0, 1e-6);                              /* the root */
            CHECK_NEAR(a[m->vertex_count - 1].w, sp->upper_weight, 1e-6); /* the top */
            free(a);
            /* LOD1 keeps LOD0's weights: the same sway at both levels. */
            const veg_mesh *l1 = &sp->lod[v][1];
            int out = 0;
            for (size_t k = 0; k < l1->vertex_count; k++)
                out += l1->vertices[k].weight < sp->upper_weight - 1e-6f || l1->vertices[k].weight > 1.0f + 1e-6f;
            CHECK(out == 0);
        }
        veg_species_destroy(sp);
    }
    /* The distance term adds wind to long low branches; the top still ends
     * at upper_weight and the root at 1. */
    sy_error e = {0};
    veg_species *sp;
    REQUIRE(veg_species_create(&(veg_species_desc){.name = "d", .model = "builtin:broadleaf", .seed = 2,
                                                   .distance_weight = 0.6f, .upper_weight = 0.8f},
                               &sp, &e) == SY_OK);
    float wmin = 1, wmax = 0;
    for (size_t k = 0; k < sp->lod[0][0].vertex_count; k++) {
        wmin = fminf(wmin, sp->lod[0][0].vertices[k].weight);
        wmax = fmaxf(wmax, sp->lod[0][0].vertices[k].weight);
    }
    CHECK_NEAR(wmin, 0.8, 1e-6);
    CHECK_NEAR(wmax, 1.0, 1e-6);
    veg_species_destroy(sp);
    return 0;
}

static double tri_area(const veg_mesh *m, size_t t)
{
    const float *a = m->vertices[m->indices[3 * t]].pos, *b = m->vertices[m->indices[3 * t + 1]].pos,
                *c = m->vertices[m->indices[3 * t + 2]].pos;
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double x = u[1] * w[2] - u[2] * w[1], y = u[2] * w[0] - u[0] * w[2], z = u[0] * w[1] - u[1] * w[0];
    return 0.5 * sqrt(x * x + y * y + z * z);
}

static int t_builtins_budget_and_shape(void)
{
    struct {
        const char *name;
        size_t lo, hi;
        float min_h, max_h;
    } want[] = {{"builtin:pine", 300, 5000, 10, 22},
                {"builtin:broadleaf", 300, 5000, 8, 18},
                {"builtin:shrub", 50, 1500, 0.5f, 3},
                {"builtin:grass", 2, 24, 0.2f, 1}};
    for (size_t k = 0; k < sizeof want / sizeof want[0]; k++) {
        veg_species *sp = make(want[k].name, 11, 0);
        REQUIRE(sp);
        CHECK(sp->variant_count == 4 && sp->material_count == 2);
        CHECK(sp->height >= want[k].min_h && sp->height <= want[k].max_h);
        CHECK(sp->bounds_min[1] > -0.05f && sp->bounds_min[1] < 0.05f); /* stands on the ground at the origin */
        CHECK(sp->crown_radius > 0 && (sp->kind == VEG_GROUND_COVER || sp->trunk_radius > 0));
        CHECK(sp->materials[1].alpha_cutout && sp->materials[1].foliage && !sp->materials[0].alpha_cutout);
        for (int v = 0; v < sp->variant_count; v++)
            for (int l = 0; l < 2; l++) {
                const veg_mesh *m = &sp->lod[v][l];
                size_t tris = veg_mesh_triangles(m);
                if (l == 0) CHECK_MSG(tris >= want[k].lo && tris <= want[k].hi, "%s: %zu triangles", want[k].name, tris);
                int degenerate = 0, bad_index = 0;
                for (size_t t = 0; t < tris; t++) degenerate += tri_area(m, t) < 1e-7;
                for (size_t i = 0; i < m->index_count; i++) bad_index += m->indices[i] >= m->vertex_count;
                CHECK_MSG(degenerate == 0 && bad_index == 0, "%s LOD%d: %d degenerate", want[k].name, l, degenerate);
                size_t sub = 0;
                for (int s = 0; s < m->submesh_count; s++) sub += m->submeshes[s].index_count;
                CHECK(sub == m->index_count);
            }
        /* Variants differ: a forest is no field of clones. */
        CHECK(sp->lod[0][0].vertex_count != sp->lod[1][0].vertex_count ||
              memcmp(sp->lod[0][0].vertices, sp->lod[1][0].vertices, sp->lod[0][0].vertex_count * sizeof(veg_vertex)));
        veg_species_destroy(sp);
    }
    return 0;
}

/* Built-in bark is one-sided (LOD0 draws it with back faces culled), so
 * every LOD0 bark triangle must be wound counter-clockwise seen from the
 * side its normals face: a triangle wound the other way would vanish. */
static int t_builtin_bark_faces_out(void)
{
    const char *names[] = {"builtin:pine", "builtin:broadleaf", "builtin:shrub", "builtin:grass"};
    for (int k = 0; k < 4; k++) {
        veg_species *sp = make(names[k], 5, 0);
        REQUIRE(sp);
        CHECK(!sp->materials[0].two_sided && sp->materials[1].two_sided);
        for (int v = 0; v < sp->variant_count; v++) {
            const veg_mesh *m = &sp->lod[v][0];
            size_t bark = 0, inward = 0;
            for (int s = 0; s < m->submesh_count; s++) {
                const veg_submesh *sm = &m->submeshes[s];
                if (sp->materials[sm->material].two_sided) continue;
                for (uint32_t i = sm->first_index; i + 2 < sm->first_index + sm->index_count; i += 3) {
                    const veg_vertex *a = &m->vertices[m->indices[i]], *b = &m->vertices[m->indices[i + 1]],
                                     *c = &m->vertices[m->indices[i + 2]];
                    double e1[3], e2[3], dot = 0.0;
                    for (int d = 0; d < 3; d++) e1[d] = b->pos[d] - a->pos[d], e2[d] = c->pos[d] - a->pos[d];
                    double f[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                                   e1[0] * e2[1] - e1[1] * e2[0]};
                    for (int d = 0; d < 3; d++) dot += f[d] * ((double)a->normal[d] + b->normal[d] + c->normal[d]);
                    bark++;
                    inward += !(dot > 0.0);
                }
            }
            CHECK_MSG(inward == 0, "%s variant %d: %zu of %zu bark triangles wound against their normals", names[k], v,
                      inward, bark);
            if (sp->kind != VEG_GROUND_COVER) CHECK_MSG(bark > 100, "%s variant %d: %zu bark triangles", names[k], v, bark);
        }
        veg_species_destroy(sp);
    }
    return 0;
}

static int t_deterministic_per_seed(void)
{
    for (const char *const *name = veg_builtin_names(); *name; name++) {
        veg_species *a = make(*name, 42, 0), *b = make(*name, 42, 0), *c = make(*name, 43, 0);
        REQUIRE(a && b && c);
        for (int v = 0; v < a->variant_count; v++) {
            CHECK(a->lod[v][0].vertex_count == b->lod[v][0].vertex_count);
            CHECK(memcmp(a->lod[v][0].vertices, b->lod[v][0].vertices, a->lod[v][0].vertex_count * sizeof(veg_vertex)) == 0);
            CHECK(memcmp(a->lod[v][1].indices, b->lod[v][1].indices, a->lod[v][1].index_count * 4) == 0);
        }
        CHECK(a->lod[0][0].vertex_count != c->lod[0][0].vertex_count ||
              memcmp(a->lod[0][0].vertices, c->lod[0][0].vertices, a->lod[0][0].vertex_count * sizeof(veg_vertex)));
        CHECK(memcmp(a->materials[1].texture.pixels, b->materials[1].texture.pixels, 4 * 64) == 0);
        veg_species_destroy(a);
        veg_species_destroy(b);
        veg_species_destroy(c);
    }
    return 0;
}

static int t_lod1_ratio(void)
{
    const float ratios[3] = {0.25f, 0.4f, 0.15f};
    const char *trees[3] = {"builtin:pine", "builtin:broadleaf", "builtin:shrub"};
    for (int t = 0; t < 3; t++)
        for (int k = 0; k < 3; k++) {
            veg_species *sp = make(trees[t], 5, ratios[k]);
            REQUIRE(sp);
            for (int v = 0; v < sp->variant_count; v++) {
                double r = (double)veg_mesh_triangles(&sp->lod[v][1]) / (double)veg_mesh_triangles(&sp->lod[v][0]);
                CHECK_MSG(fabs(r - ratios[k]) <= 0.1 * ratios[k], "%s variant %d: LOD1 ratio %.3f, target %.2f", trees[t], v,
                          r, (double)ratios[k]);
            }
            veg_species_destroy(sp);
        }
    return 0;
}

/* By default LOD1 is the cheapest reduction whose outline from the
 * impostor's views keeps LOD0's to 0.85 (overlap over union): each tree
 * reaches it with fewer triangles than LOD0, a looser bound costs fewer
 * triangles, and lod1_ratio caps the search. The measure itself: a mesh
 * agrees with itself fully, with nothing not at all. */
static int t_lod1_keeps_the_outline(void)
{
    const char *trees[3] = {"builtin:pine", "builtin:broadleaf", "builtin:shrub"};
    for (int t = 0; t < 3; t++) {
        veg_species *sp = make(trees[t], 5, 0);
        REQUIRE(sp);
        sy_error e = {0};
        veg_species *loose = NULL, *capped = NULL;
        veg_species_desc d = {.name = "t", .model = trees[t], .seed = 5, .lod1_silhouette = 0.6f};
        REQUIRE(veg_species_create(&d, &loose, &e) == SY_OK);
        d.lod1_silhouette = 0.0f, d.lod1_ratio = 0.08f;
        REQUIRE(veg_species_create(&d, &capped, &e) == SY_OK);
        printf("%s: outline %.2f (%.2f at 0.6, %.2f capped at 8%%)", trees[t], (double)sp->lod1_silhouette,
               (double)loose->lod1_silhouette, (double)capped->lod1_silhouette);
        CHECK(sp->lod1_silhouette >= 0.85f && loose->lod1_silhouette >= 0.6f);
        size_t n0 = 0, n1 = 0, nl = 0;
        for (int v = 0; v < sp->variant_count; v++) {
            size_t t0 = veg_mesh_triangles(&sp->lod[v][0]), t1 = veg_mesh_triangles(&sp->lod[v][1]);
            n0 += t0, n1 += t1, nl += veg_mesh_triangles(&loose->lod[v][1]);
            float a = veg_silhouette_agreement(&sp->lod[v][0], &sp->lod[v][1], sp->materials);
            CHECK_MSG(a >= sp->lod1_silhouette && a >= 0.85f, "%s variant %d: %.3f", trees[t], v, (double)a);
            CHECK(veg_silhouette_agreement(&sp->lod[v][0], &sp->lod[v][0], sp->materials) == 1.0f);
            double rc = (double)veg_mesh_triangles(&capped->lod[v][1]) / (double)t0;
            CHECK_MSG(rc <= 0.088, "%s variant %d: capped at 8%% but kept %.3f", trees[t], v, rc);
        }
        printf(", LOD1 %zu of %zu triangles (%zu at 0.6)\n", n1, n0, nl);
        CHECK_MSG(n1 < n0 * 3 / 4, "%s: LOD1 keeps %zu of %zu", trees[t], n1, n0);
        CHECK(nl < n1);
        CHECK(capped->lod1_silhouette < 0.85f);
        veg_mesh none = {0};
        CHECK(veg_silhouette_agreement(&sp->lod[0][0], &none, sp->materials) == 0.0f);
        veg_species_destroy(sp), veg_species_destroy(loose), veg_species_destroy(capped);
    }
    return 0;
}

static int t_textures_keep_coverage(void)
{
    veg_species *sp = make("builtin:broadleaf", 3, 0);
    REQUIRE(sp);
    const veg_texture *t = &sp->materials[1].texture;
    /* The 512x512 canvas cropped to its leaves, in whole blocks of 32 ... */
    CHECK(t->width < 512 && t->width % 32 == 0 && t->height == 512 && t->levels == 10);
    /* ... with every covered texel kept: a clear margin on both sides. */
    int margin_clear = 1;
    for (int y = 0; y < t->height; y++)
        for (int x = 0; x < 4; x++)
            margin_clear &= t->pixels[4 * ((size_t)y * (size_t)t->width + (size_t)x) + 3] == 0 &&
                            t->pixels[4 * ((size_t)y * (size_t)t->width + (size_t)(t->width - 1 - x)) + 3] == 0;
    CHECK(margin_clear);
    float c0 = veg_texture_coverage(t, 0);
    CHECK(c0 > 0.2f && c0 < 0.9f);
    for (int l = 1; l < 7; l++) CHECK_MSG(fabsf(veg_texture_coverage(t, l) - c0) < 0.05f, "level %d", l);
    CHECK(veg_texture_coverage(&sp->materials[0].texture, 3) == 1.0f); /* bark is opaque */
    veg_species_destroy(sp);
    /* A plain box filter would lose coverage; the correction holds it. */
    sy_image img;
    sy_error e = {0};
    REQUIRE(sy_image_alloc(&img, 64, 64, 4, 8, &e) == SY_OK);
    unsigned char *p = img.pixels;
    for (int k = 0; k < 64 * 64; k++) p[4 * k + 3] = sy_hash64((uint64_t)k) % 100 < 25 ? 255 : 0; /* scattered leaves */
    veg_texture tex;
    REQUIRE(veg_texture_from_image(&img, 1, &tex, &e) == SY_OK);
    float cover = veg_texture_coverage(&tex, 0);
    CHECK(cover > 0.2f && cover < 0.3f);
    CHECK_NEAR(veg_texture_coverage(&tex, 2), cover, 0.06);
    veg_texture_free(&tex);
    REQUIRE(veg_texture_from_image(&img, 0, &tex, &e) == SY_OK);
    CHECK(veg_texture_coverage(&tex, 2) < 0.1f); /* without it the leaves melt away */
    veg_texture_free(&tex);
    sy_image_free(&img);
    return 0;
}

static int t_bad_descriptors(void)
{
    sy_error e = {0};
    veg_species *sp;
    CHECK(veg_species_create(&(veg_species_desc){.name = "x", .model = "builtin:palm"}, &sp, &e) == SY_ERR_INPUT);
    CHECK(strstr(e.msg, "builtin:palm") && strstr(e.msg, "builtin:pine"));
    sy_error e2 = {0};
    veg_texture_binding b = {"foliage", "leaf.png"};
    CHECK(veg_species_create(&(veg_species_desc){.name = "x", .model = "builtin:pine", .textures = &b, .texture_count = 1},
                             &sp, &e2) == SY_ERR_INPUT);
    sy_error e3 = {0};
    CHECK(veg_species_create(&(veg_species_desc){.name = "x", .upper_weight = 1.5f}, &sp, &e3) == SY_ERR_INPUT);
    CHECK(strstr(e3.msg, "upper_weight") != NULL);
    sy_error e4 = {0};
    CHECK(veg_species_create(&(veg_species_desc){.name = "x", .variants = 99}, &sp, &e4) == SY_ERR_INPUT);
    veg_species_destroy(NULL);
    return 0;
}

/* Each variant's LOD1 choice kept in the cache: a species made from the
 * cache has the LOD1 the search made, byte for byte, and its agreement;
 * an entry is read (one naming another choice changes LOD1); a damaged
 * entry is searched again and rewritten as it was. */
static int same_lod1(const veg_species *a, const veg_species *b)
{
    int same = a->variant_count == b->variant_count && a->lod1_silhouette == b->lod1_silhouette;
    for (int v = 0; same && v < a->variant_count; v++) {
        const veg_mesh *p = &a->lod[v][1], *q = &b->lod[v][1];
        same = p->vertex_count == q->vertex_count && p->index_count == q->index_count &&
               memcmp(p->vertices, q->vertices, p->vertex_count * sizeof *p->vertices) == 0 &&
               memcmp(p->indices, q->indices, p->index_count * sizeof *p->indices) == 0;
    }
    return same;
}

static int t_lod1_cached(void)
{
    char dir[600];
    snprintf(dir, sizeof dir, "%s/lod1-cache", test_dir());
    veg_species *ref = make("builtin:broadleaf", 9, 0), *a = NULL, *b = NULL;
    REQUIRE(ref);
    sy_error e = {0};
    veg_species_desc d = {.name = "t", .model = "builtin:broadleaf", .seed = 9, .cache_dir = dir};
    REQUIRE(veg_species_create(&d, &a, &e) == SY_OK && veg_species_create(&d, &b, &e) == SY_OK);
    CHECK(same_lod1(ref, a) && same_lod1(ref, b));
    veg_species_destroy(a), veg_species_destroy(b);
    DIR *dd = opendir(dir);
    REQUIRE(dd);
    char path[900] = "";
    int n = 0;
    struct dirent *de;
    while ((de = readdir(dd)))
        if (strncmp(de->d_name, "lod1-", 5) == 0) n++, snprintf(path, sizeof path, "%s/%s", dir, de->d_name);
    closedir(dd);
    CHECK(n == ref->variant_count);
    void *data;
    size_t size;
    REQUIRE(sy_file_read(path, &data, &size, &e) == SY_OK && size == SY_CACHE_HEADER + 8 + 8);
    /* Another sound choice: LOD0 itself. */
    unsigned char *other = sy_malloc(size);
    REQUIRE(other);
    memcpy(other, data, size);
    const int32_t copy = -1;
    const float one = 1.0f;
    memcpy(other + SY_CACHE_HEADER, &copy, 4);
    memcpy(other + SY_CACHE_HEADER + 4, &one, 4);
    uint64_t sum = sy_hash_bytes(SY_FNV_START, other, size - 8);
    memcpy(other + size - 8, &sum, 8);
    REQUIRE(test_write(path, other, size));
    sy_free(other);
    REQUIRE(veg_species_create(&d, &a, &e) == SY_OK);
    int copied = 0;
    for (int v = 0; v < a->variant_count; v++) copied += a->lod[v][1].index_count == a->lod[v][0].index_count;
    CHECK_MSG(copied == 1, "%d variants took LOD0 as LOD1", copied);
    veg_species_destroy(a);
    /* Damaged: searched again, and the entry is as the search wrote it. */
    ((unsigned char *)data)[size - 12] ^= 0x40;
    REQUIRE(test_write(path, data, size));
    ((unsigned char *)data)[size - 12] ^= 0x40;
    REQUIRE(veg_species_create(&d, &a, &e) == SY_OK);
    CHECK(same_lod1(ref, a));
    void *again;
    size_t m;
    REQUIRE(sy_file_read(path, &again, &m, &e) == SY_OK);
    CHECK(m == size && memcmp(again, data, size) == 0);
    sy_free(again), sy_free(data);
    veg_species_destroy(a), veg_species_destroy(ref);
    return 0;
}

TEST_MAIN(TEST(t_weights_follow_height), TEST(t_builtins_budget_and_shape), TEST(t_builtin_bark_faces_out),
          TEST(t_deterministic_per_seed), TEST(t_lod1_ratio), TEST(t_lod1_keeps_the_outline),
          TEST(t_textures_keep_coverage), TEST(t_bad_descriptors), TEST(t_lod1_cached))
