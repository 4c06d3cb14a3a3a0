#include "vegetation/vegetation.h"

#include <stdlib.h>
#include <string.h>

#include "test.h"
#include "test_alloc.h"
#include "test_util.h"

typedef struct {
    terrain_heightfield hf;
    terrain_rt *rt;
    veg_species *sp[3]; /* tree, shrub, grass */
    veg_rules rules[3];
} world;

static float hill(float x, float z) { return 60.0f * expf(-((x - 500) * (x - 500) + (z - 450) * (z - 450)) / 60000.0f); }
static float flat(float x, float z) { (void)x, (void)z; return 10.0f; }

static int make_world(world *w, float (*f)(float, float), float size, int res)
{
    memset(w, 0, sizeof *w);
    float *h = malloc((size_t)res * (size_t)res * sizeof(float));
    for (int j = 0; j < res; j++)
        for (int i = 0; i < res; i++) h[j * res + i] = f((float)i * size / (float)(res - 1), (float)j * size / (float)(res - 1));
    sy_error e = {0};
    int ok = terrain_from_heights(res, res, size, size, h, &w->hf, &e) == SY_OK &&
             terrain_rt_create(&w->hf, TERRAIN_RT_GRID, &w->rt, &e) == SY_OK;
    free(h);
    const char *models[3] = {"builtin:pine", "builtin:shrub", "builtin:grass"}, *names[3] = {"pine", "shrub", "grass"};
    for (int k = 0; k < 3 && ok; k++) {
        veg_species_desc d = {.name = names[k], .model = models[k], .seed = 1, .variants = 2};
        ok = veg_species_create(&d, &w->sp[k], &e) == SY_OK;
        w->rules[k] = veg_rules_defaults(NULL, w->sp[k]->kind);
    }
    if (!ok) fprintf(stderr, "%s\n", e.msg);
    return ok;
}

static void free_world(world *w)
{
    for (int k = 0; k < 3; k++) veg_species_destroy(w->sp[k]);
    terrain_rt_destroy(w->rt);
    terrain_free(&w->hf);
}

/* A ground cell's clumps; a failure is reported and counts none. */
static size_t ground_cell(const veg_place_desc *d, int s, const veg_store *stored, float cell_m, int cx, int cz,
                          veg_instance *out, size_t max)
{
    size_t n = 0;
    sy_error e = {0};
    CHECK_MSG(veg_ground_cell(d, s, stored, cell_m, cx, cz, out, max, &n, &e) == SY_OK, "%s", e.msg);
    return n;
}

static const veg_instance *gather(veg_ground_cache *c, float x, float z, float radius, size_t *n)
{
    const veg_instance *g = NULL;
    sy_error e = {0};
    CHECK_MSG(veg_ground_cache_gather(c, x, z, radius, &g, n, &e) == SY_OK, "%s", e.msg);
    return g;
}

static veg_place_desc desc_of(world *w, uint64_t seed, int threads, int species)
{
    return (veg_place_desc){&w->hf, w->rt, (const veg_species *const *)w->sp, w->rules, species, seed, 64, 64, threads};
}

/* Every pair of plants closer than need(i, j) within one store. */
static size_t close_pairs(const veg_store *s, const veg_rules *rules, const veg_species *const *sp)
{
    size_t n = veg_store_count(s), bad = 0;
    veg_instance *v = malloc((n ? n : 1) * sizeof *v);
    for (size_t k = 0; k < n; k++) veg_store_get(s, k, &v[k]);
    /* A coarse grid: a pair is checked only when in neighbouring buckets. */
    float cell = 8.0f;
    int gw = 256;
    int *head = malloc((size_t)gw * (size_t)gw * sizeof(int)), *next = malloc((n ? n : 1) * sizeof(int));
    for (int k = 0; k < gw * gw; k++) head[k] = -1;
    for (size_t k = 0; k < n; k++) {
        int c = ((int)(v[k].pos[2] / cell) % gw) * gw + (int)(v[k].pos[0] / cell) % gw;
        next[k] = head[c];
        head[c] = (int)k;
    }
    for (size_t k = 0; k < n; k++) {
        int i = (int)(v[k].pos[0] / cell), j = (int)(v[k].pos[2] / cell);
        for (int dj = -1; dj <= 1; dj++)
            for (int di = -1; di <= 1; di++) {
                int ci = i + di, cj = j + dj;
                if (ci < 0 || cj < 0) continue;
                for (int e = head[(cj % gw) * gw + ci % gw]; e >= 0; e = next[e]) {
                    if ((size_t)e <= k) continue;
                    float dx = v[e].pos[0] - v[k].pos[0], dz = v[e].pos[2] - v[k].pos[2];
                    /* The later-placed (smaller) species keeps its own spacing. */
                    int later = sp[v[e].species]->height <= sp[v[k].species]->height ? v[e].species : v[k].species;
                    float need = rules[later].min_spacing_m - 2e-3f; /* stored positions are quantised to a millimetre */
                    if (dx * dx + dz * dz < need * need) bad++;
                }
            }
    }
    free(v), free(head), free(next);
    return bad;
}

static int t_rules_surface_spacing(void)
{
    world w;
    REQUIRE(make_world(&w, hill, 1000, 257));
    /* A mask: the east half only. */
    sy_image mask;
    sy_error e = {0};
    REQUIRE(sy_image_alloc(&mask, 64, 64, 1, 8, &e) == SY_OK);
    for (int k = 0; k < 64 * 64; k++) ((unsigned char *)mask.pixels)[k] = (k % 64) >= 32 ? 255 : 0;
    w.rules[0].altitude_min_m = 5.0f;
    w.rules[0].altitude_max_m = 45.0f;
    w.rules[0].slope_max_deg = 12.0f;
    w.rules[0].cluster = 0.7f;
    w.rules[1].mask = &mask;
    w.rules[1].slope_min_deg = 2.0f;
    veg_place_desc d = desc_of(&w, 7, 0, 2);
    veg_store *s;
    veg_place_stats ps;
    REQUIRE(veg_place(&d, &s, &ps, &e) == SY_OK);
    size_t n = veg_store_count(s);
    CHECK(n > 1000 && ps.placed == n && ps.placed_per_species[0] > 100 && ps.placed_per_species[1] > 100);
    int off_surface = 0, bad_rule = 0;
    double worst = 0;
    for (size_t k = 0; k < n; k++) {
        veg_instance v;
        veg_store_get(s, k, &v);
        double dy = fabs(v.pos[1] - terrain_height_tri(&w.hf, v.pos[0], v.pos[2]));
        worst = dy > worst ? dy : worst;
        off_surface += dy > 1e-2;
        float slope = terrain_slope_deg(&w.hf, v.pos[0], v.pos[2]);
        const veg_rules *r = &w.rules[v.species];
        /* Quantised positions may sit a millimetre off: allow a hair on slope. */
        bad_rule += v.pos[1] < r->altitude_min_m - 1e-2f || v.pos[1] > r->altitude_max_m + 1e-2f;
        bad_rule += slope > r->slope_max_deg + 0.05f || slope < r->slope_min_deg - 0.05f;
        if (v.species == 1) bad_rule += v.pos[0] < 500.0f - 16.0f; /* masked out west of the middle */
        CHECK(v.scale >= r->scale_min - 2e-3f && v.scale <= r->scale_max + 2e-3f);
    }
    CHECK_MSG(off_surface == 0, "%d plants off the surface, worst %.4f m", off_surface, worst);
    CHECK_MSG(bad_rule == 0, "%d rule breaks", bad_rule);
    CHECK(close_pairs(s, w.rules, (const veg_species *const *)w.sp) == 0);
    CHECK(veg_store_bytes(s) < n * 17 + 40000); /* 16 bytes a plant and the cell tables */
    veg_store_destroy(s);
    sy_image_free(&mask);
    free_world(&w);
    return 0;
}

static int t_density_on_flat_ground(void)
{
    world w;
    REQUIRE(make_world(&w, flat, 1000, 65));
    w.rules[0].density_per_ha = 150.0f;
    w.rules[0].min_spacing_m = 3.0f;
    veg_place_desc d = desc_of(&w, 3, 0, 1);
    veg_store *s;
    sy_error e = {0};
    REQUIRE(veg_place(&d, &s, NULL, &e) == SY_OK);
    double want = 150.0 * 100.0; /* 100 ha */
    CHECK_MSG(fabs((double)veg_store_count(s) - want) <= 0.05 * want, "%zu plants, want %.0f", veg_store_count(s), want);
    veg_store_destroy(s);
    free_world(&w);
    return 0;
}

static int t_memory_follows_plants(void)
{
    /* A hundred plants over 100 km x 100 km: the spacing grid once took
     * area / spacing^2 cells (3.3 GB here) and the tile plan every tile of
     * every species; now what placement holds follows the plants (the
     * store's cell tables, 29 MB here, are most of it). */
    world w;
    REQUIRE(make_world(&w, flat, 100000, 65));
    w.rules[0].density_per_ha = 0.0001f;
    w.rules[1].density_per_ha = 0.0002f;
    veg_place_desc d = desc_of(&w, 5, 0, 2);
    veg_store *s = NULL;
    veg_place_stats ps;
    sy_error e = {0};
    test_alloc_begin((size_t)256 << 20);
    sy_status st = veg_place(&d, &s, &ps, &e);
    size_t plants = st == SY_OK ? veg_store_count(s) : 0;
    size_t close = st == SY_OK ? close_pairs(s, w.rules, (const veg_species *const *)w.sp) : 1;
    veg_store_destroy(s);
    size_t peak = test_alloc_end();
    CHECK_MSG(st == SY_OK, "%s", e.msg);
    CHECK_MSG(plants >= 200 && plants <= 400, "%zu plants, want about 300", plants);
    CHECK(close == 0);
    CHECK_MSG(peak < (size_t)48 << 20, "placing %zu plants took %zu bytes at most", plants, peak);
    free_world(&w);

    /* Some 100000 plants over 20 km x 20 km: the grid's blocks shrink to a
     * few cells a side to stay within the plants' memory, and the spacing
     * still holds across them (about a hundred candidates come too close). */
    REQUIRE(make_world(&w, flat, 20000, 65));
    w.rules[0].density_per_ha = 1.25f;
    w.rules[1].density_per_ha = 1.25f;
    d = desc_of(&w, 6, 0, 2);
    test_alloc_begin((size_t)256 << 20);
    st = veg_place(&d, &s, &ps, &e);
    plants = st == SY_OK ? veg_store_count(s) : 0;
    close = st == SY_OK ? close_pairs(s, w.rules, (const veg_species *const *)w.sp) : 1;
    veg_store_destroy(s);
    peak = test_alloc_end();
    CHECK_MSG(st == SY_OK, "%s", e.msg);
    CHECK_MSG(plants > 90000 && plants < 110000, "%zu plants", plants);
    CHECK(close == 0);
    CHECK_MSG(peak < (size_t)64 << 20, "placing %zu plants took %zu bytes at most", plants, peak);
    free_world(&w);
    return 0;
}

static int t_deterministic(void)
{
    world w;
    REQUIRE(make_world(&w, hill, 1000, 129));
    sy_error e = {0};
    veg_store *a, *b, *c;
    veg_place_desc d1 = desc_of(&w, 11, 1, 2), d2 = desc_of(&w, 11, 2, 2), d3 = desc_of(&w, 12, 2, 2);
    REQUIRE(veg_place(&d1, &a, NULL, &e) == SY_OK);
    REQUIRE(veg_place(&d2, &b, NULL, &e) == SY_OK);
    REQUIRE(veg_place(&d3, &c, NULL, &e) == SY_OK);
    const char *pa = test_path("a.svi"), *pb = test_path("b.svi"), *pc = test_path("c.svi");
    REQUIRE(veg_store_write_svi(a, 42, pa, &e) == SY_OK);
    REQUIRE(veg_store_write_svi(b, 42, pb, &e) == SY_OK);
    REQUIRE(veg_store_write_svi(c, 42, pc, &e) == SY_OK);
    void *fa, *fb, *fc;
    size_t na, nb, nc;
    REQUIRE(sy_file_read(pa, &fa, &na, &e) == SY_OK && sy_file_read(pb, &fb, &nb, &e) == SY_OK &&
            sy_file_read(pc, &fc, &nc, &e) == SY_OK);
    CHECK(na == nb && memcmp(fa, fb, na) == 0); /* 1 and 2 threads: the same bytes */
    CHECK(na != nc || memcmp(fa, fc, na) != 0); /* another seed: another forest */
    sy_free(fa), sy_free(fb), sy_free(fc);
    veg_store_destroy(a), veg_store_destroy(b), veg_store_destroy(c);
    free_world(&w);
    return 0;
}

static int t_obstacle_blocks_or_carries(void)
{
    world w;
    REQUIRE(make_world(&w, flat, 600, 65));
    /* A roof 20 m up over x, z in 200..400 that blocks plants, and a
     * terrace over 450..550 that carries them. */
    float roof[12] = {200, 30, 200, 400, 30, 200, 200, 30, 400, 400, 30, 400};
    float terrace[12] = {450, 25, 450, 550, 25, 450, 450, 25, 550, 550, 25, 550};
    uint32_t idx[6] = {0, 2, 1, 1, 2, 3}, id, id2;
    sy_error e = {0};
    REQUIRE(terrain_rt_add_mesh(w.rt, roof, 4, idx, 6, TERRAIN_OBSTACLE_BLOCKS, &id, &e) == SY_OK);
    REQUIRE(terrain_rt_add_mesh(w.rt, terrace, 4, idx, 6, TERRAIN_OBSTACLE_CARRIES, &id2, &e) == SY_OK);
    terrain_rt_commit(w.rt);
    for (int carry = 0; carry < 2; carry++) {
        w.rules[1].on_obstacles = carry ? 1 : -1;
        w.rules[0].on_obstacles = -1;
        veg_place_desc d = desc_of(&w, 5, 0, 2);
        veg_store *s;
        REQUIRE(veg_place(&d, &s, NULL, &e) == SY_OK);
        size_t under = 0, on_roof = 0, on_terrace = 0, pines_up = 0;
        for (size_t k = 0; k < veg_store_count(s); k++) {
            veg_instance v;
            veg_store_get(s, k, &v);
            int inside = v.pos[0] > 200 && v.pos[0] < 400 && v.pos[2] > 200 && v.pos[2] < 400;
            int terr = v.pos[0] > 450 && v.pos[0] < 550 && v.pos[2] > 450 && v.pos[2] < 550;
            under += (inside && v.pos[1] < 20) || (terr && v.pos[1] < 20);
            on_roof += inside && fabsf(v.pos[1] - 30) < 1e-2f;
            on_terrace += terr && fabsf(v.pos[1] - 25) < 1e-2f;
            pines_up += (inside || terr) && v.species == 0;
        }
        CHECK(under == 0);    /* nothing grows under either */
        CHECK(on_roof == 0);  /* the roof blocks */
        CHECK(pines_up == 0); /* pines refuse obstacles */
        CHECK(carry ? on_terrace > 20 : on_terrace == 0); /* the terrace carries shrubs that take it */
        veg_store_destroy(s);
    }
    /* Ground cover under the roof: none (it blocks), around it: plenty. */
    veg_place_desc d = desc_of(&w, 5, 0, 3);
    veg_instance *buf = malloc(veg_ground_bound(&d, 2, 64) * sizeof *buf);
    CHECK(ground_cell(&d, 2, NULL, 64, 4, 4, buf, veg_ground_bound(&d, 2, 64)) == 0);
    CHECK(ground_cell(&d, 2, NULL, 64, 0, 0, buf, veg_ground_bound(&d, 2, 64)) > 1000);
    free(buf);
    free_world(&w);
    return 0;
}

static int by_position(const void *a, const void *b)
{
    const veg_instance *p = a, *q = b;
    if (p->pos[2] != q->pos[2]) return p->pos[2] < q->pos[2] ? -1 : 1;
    if (p->pos[0] != q->pos[0]) return p->pos[0] < q->pos[0] ? -1 : 1;
    return 0;
}

static int t_ground_cover(void)
{
    world w;
    REQUIRE(make_world(&w, hill, 1000, 257));
    sy_error e = {0};
    veg_place_desc d = desc_of(&w, 9, 0, 3);
    veg_store *trees;
    REQUIRE(veg_place(&d, &trees, NULL, &e) == SY_OK);
    size_t bound = veg_ground_bound(&d, 2, 64);
    veg_instance *a = malloc(bound * sizeof *a), *b = malloc(bound * sizeof *b);
    size_t total = 0, near_trunk = 0, too_close = 0, off = 0;
    for (int cz = 6; cz < 9; cz++)
        for (int cx = 6; cx < 9; cx++) {
            size_t n = ground_cell(&d, 2, trees, 64, cx, cz, a, bound);
            size_t m = ground_cell(&d, 2, trees, 64, cx, cz, b, bound);
            CHECK(n == m && memcmp(a, b, n * sizeof *a) == 0); /* made again: identical */
            total += n;
            for (size_t k = 0; k < n; k++) {
                off += fabsf(a[k].pos[1] - terrain_height_tri(&w.hf, a[k].pos[0], a[k].pos[2])) > 1e-3f;
                off += a[k].pos[0] < (float)cx * 64 || a[k].pos[0] >= (float)(cx + 1) * 64;
                for (size_t q = k + 1; q < n && q < k + 400; q++) {
                    float dx = a[q].pos[0] - a[k].pos[0], dz = a[q].pos[2] - a[k].pos[2];
                    too_close += dx * dx + dz * dz < w.rules[2].min_spacing_m * w.rules[2].min_spacing_m * 0.999f;
                }
            }
            /* No clump inside a trunk. */
            for (size_t t = 0; t < veg_store_count(trees); t++) {
                veg_instance v;
                veg_store_get(trees, t, &v);
                if (v.pos[0] < (float)cx * 64 - 2 || v.pos[0] > (float)(cx + 1) * 64 + 2 || v.pos[2] < (float)cz * 64 - 2 ||
                    v.pos[2] > (float)(cz + 1) * 64 + 2)
                    continue;
                float r = w.sp[v.species]->trunk_radius * v.scale;
                for (size_t k = 0; k < n; k++) {
                    float dx = a[k].pos[0] - v.pos[0], dz = a[k].pos[2] - v.pos[2];
                    near_trunk += dx * dx + dz * dz < r * r;
                }
            }
        }
    CHECK((double)total > 9 * 64 * 64 * 3 * 0.5); /* dense: several clumps a square metre */
    CHECK_MSG(near_trunk == 0 && too_close == 0 && off == 0, "%zu in trunks, %zu too close, %zu off", near_trunk, too_close,
              off);
    /* Cells fit together: one 128 m cell holds exactly the clumps of the
     * sixteen 32 m cells on it (edges at many offsets from the strata),
     * none lost or doubled along their edges. */
    size_t big_bound = veg_ground_bound(&d, 2, 128), small_bound = veg_ground_bound(&d, 2, 32);
    veg_instance *big = malloc(big_bound * sizeof *big), *quad = malloc(16 * small_bound * sizeof *quad);
    size_t nbig = ground_cell(&d, 2, trees, 128, 3, 3, big, big_bound), nquad = 0;
    for (int cz = 12; cz < 16; cz++)
        for (int cx = 12; cx < 16; cx++) nquad += ground_cell(&d, 2, trees, 32, cx, cz, quad + nquad, small_bound);
    qsort(big, nbig, sizeof *big, by_position);
    qsort(quad, nquad, sizeof *quad, by_position);
    size_t same = 0;
    for (size_t k = 0; k < nbig && k < nquad; k++)
        same += big[k].pos[0] == quad[k].pos[0] && big[k].pos[2] == quad[k].pos[2];
    CHECK_MSG(nbig == nquad && same == nbig && nbig > 10000, "%zu clumps in one cell, %zu in sixteen, %zu alike", nbig,
              nquad, same);
    free(big), free(quad);
    /* A tree felled: the cache makes the ground cover around it again,
     * and clumps may now grow where its trunk stood. */
    veg_ground_cache *gc;
    REQUIRE(veg_ground_cache_create(&d, trees, 32.0f, &gc, &e) == SY_OK);
    veg_instance tree;
    size_t fell = SIZE_MAX;
    for (size_t t = 0; t < veg_store_count(trees) && fell == SIZE_MAX; t++) {
        veg_store_get(trees, t, &tree);
        if (w.sp[tree.species]->trunk_radius * tree.scale > 0.3f) fell = t;
    }
    REQUIRE(fell != SIZE_MAX);
    float trunk = w.sp[tree.species]->trunk_radius * tree.scale;
    size_t ng = 0, in_trunk_before = 0, in_trunk_after = 0;
    const veg_instance *g = gather(gc, tree.pos[0], tree.pos[2], 40.0f, &ng);
    for (size_t k = 0; k < ng; k++) {
        float dx = g[k].pos[0] - tree.pos[0], dz = g[k].pos[2] - tree.pos[2];
        in_trunk_before += dx * dx + dz * dz < trunk * trunk;
    }
    REQUIRE(veg_store_remove(trees, &fell, 1, &e) == SY_OK);
    g = gather(gc, tree.pos[0], tree.pos[2], 40.0f, &ng);
    for (size_t k = 0; k < ng; k++) {
        float dx = g[k].pos[0] - tree.pos[0], dz = g[k].pos[2] - tree.pos[2];
        in_trunk_after += dx * dx + dz * dz < trunk * trunk;
    }
    CHECK_MSG(in_trunk_before == 0 && in_trunk_after > 0, "clumps in the trunk's place: %zu before felling, %zu after",
              in_trunk_before, in_trunk_after);
    veg_ground_cache_destroy(gc);
    /* Out of memory is an error that says so, never a silently bare
     * ground: a cell's clumps do not fit in 64 KB. */
    test_alloc_begin((size_t)64 << 10);
    veg_ground_cache *tight = NULL;
    REQUIRE(veg_ground_cache_create(&d, trees, 32.0f, &tight, &e) == SY_OK);
    const veg_instance *tg = NULL;
    size_t tn = 0;
    sy_error te = {0};
    CHECK_MSG(veg_ground_cache_gather(tight, tree.pos[0], tree.pos[2], 40.0f, &tg, &tn, &te) == SY_ERR_RUNTIME &&
                  te.status == SY_ERR_RUNTIME && strstr(te.msg, "out of memory"),
              "a ground cache out of memory: '%s', %zu clumps", te.msg, tn);
    veg_ground_cache_destroy(tight);
    test_alloc_end();
    /* A different seed: different clumps. */
    veg_place_desc d2 = desc_of(&w, 10, 0, 3);
    size_t n1 = ground_cell(&d, 2, NULL, 64, 1, 1, a, bound), n2 = ground_cell(&d2, 2, NULL, 64, 1, 1, b, bound);
    CHECK(n1 != n2 || memcmp(a, b, n1 * sizeof *a) != 0);
    free(a), free(b);
    veg_store_destroy(trees);
    free_world(&w);
    return 0;
}

/* The file's checksum: FNV-1a, 64 bits, over everything before it. */
static uint64_t svi_checksum(const unsigned char *p, size_t n)
{
    uint64_t h = 1469598103934665603ull;
    for (size_t k = 0; k < n; k++) h = (h ^ p[k]) * 1099511628211ull;
    return h;
}

static int t_files(void)
{
    world w;
    REQUIRE(make_world(&w, hill, 1000, 129));
    sy_error e = {0};
    veg_place_desc d = desc_of(&w, 2, 0, 2);
    veg_store *s;
    REQUIRE(veg_place(&d, &s, NULL, &e) == SY_OK);
    veg_store_species table[2];
    for (int k = 0; k < 2; k++) {
        snprintf(table[k].name, sizeof table[k].name, "%s", w.sp[k]->name);
        table[k].scale_min = w.rules[k].scale_min, table[k].scale_max = w.rules[k].scale_max;
    }
    /* CSV -> svi -> CSV keeps every value to the stored precision. */
    const char *c1 = test_path("one.csv"), *sv = test_path("two.svi"), *c2 = test_path("three.csv");
    REQUIRE(veg_store_write_csv(s, c1, &e) == SY_OK);
    veg_store *from_csv, *from_svi;
    REQUIRE(veg_store_read_csv(c1, 1000, 1000, 64, table, 2, &from_csv, &e) == SY_OK);
    REQUIRE(veg_store_write_svi(from_csv, 99, sv, &e) == SY_OK);
    REQUIRE(veg_store_read_svi(sv, 99, table, 2, &from_svi, &e) == SY_OK);
    REQUIRE(veg_store_write_csv(from_svi, c2, &e) == SY_OK);
    REQUIRE(veg_store_count(from_svi) == veg_store_count(s));
    int differ = 0;
    for (size_t k = 0; k < veg_store_count(s); k++) {
        veg_instance a, b;
        veg_store_get(s, k, &a);
        veg_store_get(from_svi, k, &b);
        differ += a.species != b.species || fabsf(a.pos[0] - b.pos[0]) > 1e-3f || fabsf(a.pos[2] - b.pos[2]) > 1e-3f ||
                  fabsf(a.pos[1] - b.pos[1]) > 1e-3f || fabsf(fmodf(a.yaw_deg - b.yaw_deg + 540.0f, 360.0f) - 180.0f) > 0.1f ||
                  fabsf(a.scale - b.scale) > (a.species ? 0.4f : 0.4f) / 255.0f + 1e-5f;
    }
    CHECK_MSG(differ == 0, "%d plants changed in the round trip", differ);
    for (size_t k = 0; k < veg_store_count(s) && differ; k++) {
        veg_instance a, b;
        veg_store_get(s, k, &a);
        veg_store_get(from_svi, k, &b);
        if (fabsf(a.pos[1] - b.pos[1]) > 1e-3f || fabsf(a.scale - b.scale) > 0.002f) {
            fprintf(stderr, "first change: %zu sp %d/%d y %.5f/%.5f scale %.5f/%.5f x %.4f/%.4f\n", k, a.species, b.species,
                    (double)a.pos[1], (double)b.pos[1], (double)a.scale, (double)b.scale, (double)a.pos[0], (double)b.pos[0]);
            break;
        }
    }
    /* The same species in another order: mapped by name. */
    veg_store_species swapped[2] = {table[1], table[0]};
    veg_store *mapped;
    REQUIRE(veg_store_read_svi(sv, 99, swapped, 2, &mapped, &e) == SY_OK);
    veg_instance m0, s0;
    veg_store_get(mapped, 0, &m0);
    veg_store_get(from_svi, 0, &s0);
    CHECK(m0.species == 1 - s0.species);
    veg_store_destroy(mapped);
    /* Bad files: every one an input error naming the file. */
    void *data;
    size_t size;
    REQUIRE(sy_file_read(sv, &data, &size, &e) == SY_OK);
    int accepted = 0;
    for (size_t len = 0; len < size; len += (len < 4096 ? 1 : 997)) {
        sy_error le = {0};
        veg_store *t;
        sy_status st = veg_store_read_svi_memory(data, len, "cut.svi", 99, table, 2, &t, &le);
        if (st == SY_OK) accepted++, veg_store_destroy(t);
        else CHECK(st == SY_ERR_INPUT && strstr(le.msg, "cut.svi"));
    }
    CHECK(accepted == 0);
    unsigned char *bytes = data;
    for (size_t k = 0; k < size; k += k < 4096 ? 7 : 1999) {
        bytes[k] ^= 0x21;
        sy_error le = {0};
        veg_store *t;
        CHECK(veg_store_read_svi_memory(data, size, "bad.svi", 99, table, 2, &t, &le) == SY_ERR_INPUT);
        bytes[k] ^= 0x21;
    }
    sy_error ve = {0}, fe = {0}, ne = {0};
    veg_store *t;
    bytes[8] = 7; /* version 7 */
    CHECK(veg_store_read_svi_memory(data, size, "v.svi", 99, table, 2, &t, &ve) == SY_ERR_INPUT && strstr(ve.msg, "version"));
    bytes[8] = 1;
    CHECK(veg_store_read_svi_memory(data, size, "f.svi", 98, table, 2, &t, &fe) == SY_ERR_INPUT &&
          strstr(fe.msg, "another scene"));
    veg_store_species other[1] = {{"birch", 1, 1}};
    CHECK(veg_store_read_svi_memory(data, size, "n.svi", 99, other, 1, &t, &ne) == SY_ERR_INPUT && strstr(ne.msg, "pine"));
    /* Under a good checksum, still: sizes, heights and scales are checked
     * before anything is made from them. */
    struct {
        size_t at;
        float value;
        const char *why;
    } forged[] = {{24, NAN, "inconsistent header"},   {24, -1000.0f, "inconsistent header"},
                  {32, 1e30f, "inconsistent header"}, {32, 0.5f, "inconsistent header"},
                  {0, NAN, "height range"},           {0, 1e30f, "height range"},
                  {1, NAN, "scale range"}};
    size_t cells_at = 52; /* the header, then the species table */
    for (int k = 0; k < 2; k++) cells_at += 1 + strlen(table[k].name) + 8;
    for (size_t k = 0; k < sizeof forged / sizeof forged[0]; k++) {
        unsigned char *copy = malloc(size);
        memcpy(copy, data, size);
        size_t at = forged[k].at ? forged[k].at : cells_at + 4; /* 0: the first cell's base height */
        if (forged[k].at == 1) at = 52 + 1 + strlen(table[0].name); /* the first species' scale_min */
        memcpy(copy + at, &forged[k].value, 4);
        uint64_t sum = svi_checksum(copy, size - 8);
        for (int b = 0; b < 8; b++) copy[size - 8 + (size_t)b] = (unsigned char)(sum >> (8 * b));
        sy_error le = {0};
        CHECK_MSG(veg_store_read_svi_memory(copy, size, "forged.svi", 99, table, 2, &t, &le) == SY_ERR_INPUT &&
                      strstr(le.msg, forged[k].why),
                  "forged case %zu: %s", k, le.msg);
        free(copy);
    }
    /* A header claiming many cells over a short body. */
    {
        unsigned char *copy = malloc(size);
        memcpy(copy, data, size);
        float cell = 1.0f, side = 8000.0f;
        uint32_t cells = 8000;
        memcpy(copy + 16, &cells, 4), memcpy(copy + 20, &cells, 4);
        memcpy(copy + 24, &side, 4), memcpy(copy + 28, &side, 4), memcpy(copy + 32, &cell, 4);
        uint64_t sum = svi_checksum(copy, size - 8);
        for (int b = 0; b < 8; b++) copy[size - 8 + (size_t)b] = (unsigned char)(sum >> (8 * b));
        sy_error le = {0};
        CHECK_MSG(veg_store_read_svi_memory(copy, size, "big.svi", 99, table, 2, &t, &le) == SY_ERR_INPUT &&
                      strstr(le.msg, "do not add up"),
                  "%s", le.msg);
        free(copy);
    }
    sy_free(data);
    const char *bad_csv[] = {"species,x,y,z,yaw_deg,scale\npine,1,2\n", "species,x,y,z,yaw_deg,scale\noak,1,2,3,4,1\n",
                             "species,x,y,z,yaw_deg,scale\npine,1,2,3,4,nan\n", "x,y,z\n",
                             "species,x,y,z,yaw_deg,scale\npine,5000,2,3,4,1\n",
                             "species,x,y,z,yaw_deg,scale\npine,1,2,3,4,1,7\n", "species,x,y,z,yaw_deg,scale\npine,1,2,3,4,1,\n",
                             "species,x,y,z,yaw_deg,scale\npine,1,2,3,1e300,1\n"};
    for (size_t k = 0; k < sizeof bad_csv / sizeof bad_csv[0]; k++) {
        const char *p = test_path("bad.csv");
        REQUIRE(test_write(p, bad_csv[k], strlen(bad_csv[k])));
        sy_error ce = {0};
        CHECK_MSG(veg_store_read_csv(p, 1000, 1000, 64, table, 2, &t, &ce) == SY_ERR_INPUT && strstr(ce.msg, "bad.csv:"),
                  "case %zu: %s", k, ce.msg);
    }
    veg_store_destroy(from_csv), veg_store_destroy(from_svi), veg_store_destroy(s);
    free_world(&w);
    return 0;
}

/* Selection: culling by the view, levels by distance, variants folded
 * onto the shapes a species has, bad calls refused. */
static int t_select(void)
{
    world w;
    REQUIRE(make_world(&w, flat, 1000, 65));
    sy_error e = {0};
    veg_store_species table[2] = {{"pine", 1, 1}, {"shrub", 1, 1}};
    veg_store *s;
    REQUIRE(veg_store_create(1000, 1000, 64, table, 2, &s, &e) == SY_OK);
    /* A row of pines east from the eye, all four stored variants. */
    for (int k = 1; k < 100; k++) {
        veg_instance v = {{(float)k * 10.0f, 10.0f, 500.0f}, 0.0f, 1.0f, {0, 0}, 0, k % 4, 0.5f, 0.5f};
        REQUIRE(veg_store_add(s, &v, 1, &e) == SY_OK);
    }
    veg_instance bad = {{5000.0f, 10.0f, 500.0f}, 0.0f, 1.0f, {0, 0}, 0, 0, 0.5f, 0.5f};
    CHECK(veg_store_add(s, &bad, 1, &e) == SY_ERR_INPUT); /* off the terrain */
    bad.pos[0] = 10.0f, bad.color = NAN;
    CHECK(veg_store_add(s, &bad, 1, &e) == SY_ERR_INPUT);
    REQUIRE(veg_store_finish(s, &e) == SY_OK);
    /* The gameplay queries over the same row: pines 10 m apart along z = 500. */
    size_t idx[16];
    CHECK(veg_store_query_box(s, 95, 490, 305, 510, idx, 16) == 21);
    CHECK(veg_store_query_box(s, 95, 490, 305, 510, NULL, 0) == 21);
    CHECK(veg_store_query_box(s, 95, 501, 305, 510, idx, 16) == 0);
    CHECK(veg_store_query_box(s, 305, 510, 95, 490, idx, 16) == 0); /* inverted: empty */
    size_t inside = 0;
    for (size_t k = 0; k < 16; k++) {
        veg_instance v;
        veg_store_get(s, idx[k], &v);
        inside += v.pos[0] >= 95 && v.pos[0] <= 305 && fabsf(v.pos[2] - 500.0f) < 0.01f;
    }
    CHECK(inside == 16);
    size_t near = veg_store_nearest(s, 333, 497, 50, -1);
    REQUIRE(near != SIZE_MAX);
    veg_instance nv;
    veg_store_get(s, near, &nv);
    CHECK_NEAR(nv.pos[0], 330, 0.01);
    CHECK(veg_store_nearest(s, 333, 497, 50, 1) == SIZE_MAX); /* no shrubs */
    CHECK(veg_store_nearest(s, 333, 600, 50, -1) == SIZE_MAX); /* none within reach */
    /* Felled at run time, planted again, and kept through a .svi file. */
    uint64_t rev = veg_store_revision(s);
    size_t twice[2] = {near, near}, bad_index = 1000;
    REQUIRE(veg_store_remove(s, twice, 2, &e) == SY_OK);
    CHECK(veg_store_count(s) == 98 && veg_store_revision(s) != rev);
    size_t after = veg_store_nearest(s, 333, 497, 50, -1);
    REQUIRE(after != SIZE_MAX);
    veg_store_get(s, after, &nv);
    CHECK(fabsf(nv.pos[0] - 330) > 5);
    CHECK(veg_store_remove(s, &bad_index, 1, &e) == SY_ERR_INPUT && veg_store_count(s) == 98);
    veg_instance planted = {{333.0f, 10.0f, 497.0f}, 0.0f, 1.0f, {0, 0}, 0, 1, 0.5f, 0.5f};
    REQUIRE(veg_store_add(s, &planted, 1, &e) == SY_OK && veg_store_finish(s, &e) == SY_OK);
    CHECK(veg_store_count(s) == 99);
    const char *kept_path = test_path("felled.svi");
    veg_store *kept;
    REQUIRE(veg_store_write_svi(s, 7, kept_path, &e) == SY_OK && veg_store_read_svi(kept_path, 7, table, 2, &kept, &e) == SY_OK);
    CHECK(veg_store_count(kept) == 99 && veg_store_query_box(kept, 325, 490, 335, 505, idx, 16) == 1);
    size_t here = veg_store_nearest(kept, 333, 497, 1, 0);
    REQUIRE(here != SIZE_MAX);
    veg_store_get(kept, here, &nv);
    CHECK_NEAR(nv.pos[0], 333, 0.01);
    veg_store_destroy(kept);
    veg_view view = {.eye = {0.0f, 12.0f, 500.0f}, .lod_scale = 1.0f};
    for (int p = 0; p < 6; p++) view.planes[p][3] = 1.0f; /* everything inside */
    view.planes[0][0] = 1.0f, view.planes[0][3] = -300.0f; /* but x >= 300 */
    veg_selection sel = {0};
    const veg_species *const *sp = (const veg_species *const *)w.sp;
    REQUIRE(veg_select(s, sp, 2, &view, NULL, NULL, 0, NULL, NULL, &sel, &e) == SY_OK);
    float reach = fmaxf(w.sp[0]->crown_radius, 0.5f * w.sp[0]->height), h = w.sp[0]->height;
    int seen[100] = {0}, wrong_variant = 0, wrong_level = 0;
    for (size_t b = 0; b < (size_t)2 * VEG_MAX_VARIANTS * VEG_LODS; b++)
        for (size_t k = sel.first[b]; k < sel.first[b] + sel.n[b]; k++) {
            const veg_draw *d = &sel.items[k];
            int lod = (int)(b % VEG_LODS), variant = (int)(b / VEG_LODS % VEG_MAX_VARIANTS);
            wrong_variant += variant >= w.sp[0]->variant_count;
            float dist = sqrtf(d->pos[0] * d->pos[0] + (0.5f * h - 2.0f) * (0.5f * h - 2.0f));
            /* Heights on screen: 772 px for a metre at a metre by default. */
            float px = 772.0f * h / dist;
            int want = px > 250.0f ? VEG_LOD0 : px > 110.0f ? VEG_LOD1 : VEG_IMPOSTOR;
            if (d->fade >= 0.0f) { /* a plant's own level; < 0: the next one fading in */
                seen[(int)lrintf(d->pos[0] / 10.0f)]++;
                wrong_level += lod != want;
            }
        }
    int culled_wrong = 0, missing = 0;
    for (int k = 1; k < 100; k++) {
        float x = (float)k * 10.0f;
        if (x + reach < 300.0f) culled_wrong += seen[k] != 0;
        else if (x >= 300.0f && x < sel.canopy_start - 10.0f) missing += seen[k] != 1; /* past it: the canopy's */
        else if (x > sel.canopy_end + 10.0f) culled_wrong += seen[k] != 0;
    }
    CHECK_MSG(culled_wrong == 0 && missing == 0 && wrong_variant == 0 && wrong_level == 0,
              "%d drawn behind the plane, %d missing, %d in a variant the species lacks, %d at the wrong level",
              culled_wrong, missing, wrong_variant, wrong_level);
    /* Nothing beyond the far limit. */
    view.max_distance = 600.0f;
    REQUIRE(veg_select(s, sp, 2, &view, NULL, NULL, 0, NULL, NULL, &sel, &e) == SY_OK);
    size_t far = 0;
    for (size_t k = 0; k < sel.count; k++) far += sel.items[k].pos[0] > 610.0f;
    CHECK(sel.count > 0 && far == 0);
    /* Bad calls: no species, a ground plant of a species that is not there. */
    CHECK(veg_select(s, sp, 0, &view, NULL, NULL, 0, NULL, NULL, &sel, &e) == SY_ERR_INPUT);
    veg_instance stray = {{400.0f, 10.0f, 500.0f}, 0.0f, 1.0f, {0, 0}, 7, 0, 0.5f, 0.5f};
    CHECK(veg_select(s, sp, 2, &view, NULL, &stray, 1, NULL, NULL, &sel, &e) == SY_ERR_INPUT);
    veg_selection_free(&sel);
    veg_store_destroy(s);
    free_world(&w);
    return 0;
}

/* Levels by height on screen: the same plant twice as tall keeps its level
 * to twice the distance; twice the pixels per metre (a higher resolution or
 * a narrower field of view) moves every switch twice as far out. */
static int t_levels_by_pixels(void)
{
    veg_lod_policy p = {0};
    veg_lod_policy_defaults(&p);
    veg_view v = {.lod_scale = 1.0f, .px_per_m = 772.0f};
    int same = 0, total = 0;
    for (float d = 1.0f; d < 5000.0f; d *= 1.07f) {
        float f1, f2;
        int a = veg_lod_level(&p, &v, 10.0f, d, &f1), b = veg_lod_level(&p, &v, 20.0f, 2.0f * d, &f2);
        same += a == b && fabsf(f1 - f2) < 1e-4f;
        total++;
    }
    CHECK_MSG(same == total, "%d of %d distances keep their level at twice the height and distance", same, total);
    /* The switch distances, found by bisection, at two resolutions. */
    float sw[2][2];
    for (int r = 0; r < 2; r++) {
        v.px_per_m = r ? 1544.0f : 772.0f;
        for (int l = 0; l < 2; l++) {
            float lo = 0.1f, hi = 1e5f, fade;
            for (int it = 0; it < 80; it++) {
                float mid = 0.5f * (lo + hi);
                if (veg_lod_level(&p, &v, 15.0f, mid, &fade) <= l) lo = mid;
                else hi = mid;
            }
            sw[r][l] = lo;
        }
    }
    CHECK_MSG(fabsf(sw[1][0] / sw[0][0] - 2.0f) < 1e-3f && fabsf(sw[1][1] / sw[0][1] - 2.0f) < 1e-3f,
              "switches at %.1f, %.1f m and at twice the resolution %.1f, %.1f m", (double)sw[0][0], (double)sw[0][1],
              (double)sw[1][0], (double)sw[1][1]);
    /* The pixel sizes themselves: 250 px for LOD0, 165 for LOD1. */
    CHECK(fabsf(15.0f * 772.0f / sw[0][0] - 250.0f) < 0.5f && fabsf(15.0f * 772.0f / sw[0][1] - 165.0f) < 0.5f);
    /* lod_scale scales every switch. */
    v.px_per_m = 772.0f, v.lod_scale = 0.5f;
    float fade;
    CHECK(veg_lod_level(&p, &v, 15.0f, 0.5f * sw[0][0] * 0.99f, &fade) == VEG_LOD0 &&
          veg_lod_level(&p, &v, 15.0f, 0.5f * sw[0][0] * 1.01f, &fade) == VEG_LOD1);
    /* ...but never makes an impostor taller than its texels hold: at 0.1 a
     * plant is LOD1 until 165 px tall (not 1650), and LOD0 above 2500 px. */
    v.lod_scale = 0.1f;
    float tall[4] = {2600.0f, 2400.0f, 170.0f, 160.0f};
    int want[4] = {VEG_LOD0, VEG_LOD1, VEG_LOD1, VEG_IMPOSTOR}, got[4];
    for (int k = 0; k < 4; k++) got[k] = veg_lod_level(&p, &v, 15.0f, 15.0f * 772.0f / tall[k], &fade);
    CHECK_MSG(memcmp(got, want, sizeof got) == 0, "at lod_scale 0.1, 2600, 2400, 170 and 160 px: levels %d %d %d %d",
              got[0], got[1], got[2], got[3]);
    /* Above 1 the impostor comes later in pixels, as every switch does. */
    v.lod_scale = 2.0f;
    CHECK(veg_lod_level(&p, &v, 15.0f, 15.0f * 772.0f / 90.0f, &fade) == VEG_LOD1 &&
          veg_lod_level(&p, &v, 15.0f, 15.0f * 772.0f / 80.0f, &fade) == VEG_IMPOSTOR);
    return 0;
}

/* The same draw lists: runs of the same lengths holding the same plants. */
static int same_lists(const veg_selection *a, const veg_selection *b, size_t buckets)
{
    return a->count == b->count && memcmp(a->n, b->n, buckets * sizeof *a->n) == 0 &&
           memcmp(a->items, b->items, a->count * sizeof *a->items) == 0;
}

/* Whole cells taken at one level give the very draw lists that testing
 * every plant gives, and past the canopy band nothing is drawn. */
static int t_whole_cells(void)
{
    world w;
    REQUIRE(make_world(&w, flat, 4000, 65));
    sy_error e = {0};
    veg_store_species table[2] = {{"pine", 0.8f, 1.2f}, {"shrub", 0.8f, 1.2f}};
    veg_store *s;
    REQUIRE(veg_store_create(4000, 4000, 64, table, 2, &s, &e) == SY_OK);
    sy_rng rng;
    sy_rng_init(&rng, 7, 0);
    for (int k = 0; k < 40000; k++) {
        veg_instance v = {{sy_rng_float(&rng) * 4000.0f, 10.0f, sy_rng_float(&rng) * 4000.0f}, 0.0f,
                          0.8f + 0.4f * sy_rng_float(&rng), {0, 0}, k % 2, k % 4, 0.5f, 0.5f};
        REQUIRE(veg_store_add(s, &v, 1, &e) == SY_OK);
    }
    REQUIRE(veg_store_finish(s, &e) == SY_OK);
    /* Planes behind the eye, so cells all around it lie whole inside. */
    veg_view view = {.eye = {2000.0f, 30.0f, 2000.0f}, .lod_scale = 1.0f, .px_per_m = 772.0f};
    for (int p = 0; p < 6; p++) view.planes[p][3] = 1.0f;
    view.planes[0][0] = 1.0f, view.planes[0][3] = -1700.0f; /* x >= 1700 */
    view.planes[1][2] = 1.0f, view.planes[1][3] = -1500.0f; /* z >= 1500 */
    const veg_species *const *sp = (const veg_species *const *)w.sp;
    veg_selection a = {0}, b = {0};
    veg_lod_policy pol = {0};
    REQUIRE(veg_select(s, sp, 2, &view, &pol, NULL, 0, NULL, NULL, &a, &e) == SY_OK);
    pol.per_plant = 1;
    REQUIRE(veg_select(s, sp, 2, &view, &pol, NULL, 0, NULL, NULL, &b, &e) == SY_OK);
    size_t buckets = (size_t)2 * VEG_MAX_VARIANTS * VEG_LODS;
    int lists_equal = same_lists(&a, &b, buckets);
    CHECK_MSG(a.whole_cells > 20 && b.whole_cells == 0 && lists_equal,
              "%zu whole cells, %zu and %zu plants drawn, lists %s", a.whole_cells, a.count, b.count,
              lists_equal ? "equal" : "differ");
    /* The same where the impostor's cap (here under lod1_px) sets its switch. */
    pol.per_plant = 0, pol.impostor_max_px = 110.0f;
    REQUIRE(veg_select(s, sp, 2, &view, &pol, NULL, 0, NULL, NULL, &a, &e) == SY_OK);
    pol.per_plant = 1;
    REQUIRE(veg_select(s, sp, 2, &view, &pol, NULL, 0, NULL, NULL, &b, &e) == SY_OK);
    lists_equal = same_lists(&a, &b, buckets);
    CHECK_MSG(a.whole_cells > 20 && lists_equal, "capped: %zu whole cells, %zu and %zu plants drawn, lists %s",
              a.whole_cells, a.count, b.count, lists_equal ? "equal" : "differ");
    pol.impostor_max_px = 0.0f;
    /* The canopy band: plants fade out across it and none lie beyond. */
    REQUIRE(isfinite(a.canopy_end) && a.canopy_start < a.canopy_end);
    size_t beyond = 0, fading = 0, bad_fade = 0;
    for (size_t k = 0; k < a.count; k++) {
        const veg_draw *d = &a.items[k];
        float dx = d->pos[0] - view.eye[0], dz = d->pos[2] - view.eye[2];
        float dist = sqrtf(dx * dx + dz * dz);
        beyond += dist > a.canopy_end + 20.0f;
        if (dist > a.canopy_start + 20.0f) fading++, bad_fade += !(d->fade > 0.0f && d->fade <= 1.0f);
    }
    CHECK_MSG(beyond == 0 && fading > 0 && bad_fade == 0, "%zu beyond the canopy, %zu fading (%zu without a fade)",
              beyond, fading, bad_fade);
    /* Runs are near to far, and each plant carries its distance from the
     * eye (what the renderer sorts its small impostors out by). */
    size_t unordered = 0, wrong_dist = 0;
    for (size_t bk = 0; bk < buckets; bk++)
        for (size_t k = a.first[bk]; k < a.first[bk] + a.n[bk]; k++) {
            const float *p1 = a.items[k].pos;
            float d1 = sqrtf((p1[0] - view.eye[0]) * (p1[0] - view.eye[0]) + (p1[1] - view.eye[1]) * (p1[1] - view.eye[1]) +
                             (p1[2] - view.eye[2]) * (p1[2] - view.eye[2]));
            wrong_dist += !(fabsf(a.items[k].dist - d1) <= 1e-4f * d1 + 1e-3f);
            if (k > a.first[bk]) {
                const float *p0 = a.items[k - 1].pos;
                float d0 = hypotf(p0[0] - view.eye[0], p0[2] - view.eye[2]);
                unordered += hypotf(p1[0] - view.eye[0], p1[2] - view.eye[2]) + 1.0f < d0;
            }
        }
    CHECK_MSG(unordered == 0 && wrong_dist == 0, "%zu plants drawn before a nearer one of their run, %zu with a wrong distance",
              unordered, wrong_dist);
    /* The reference draws every plant at LOD0 with no canopy. */
    veg_lod_policy ref = {.all_lod0 = 1};
    REQUIRE(veg_select(s, sp, 2, &view, &ref, NULL, 0, NULL, NULL, &b, &e) == SY_OK);
    size_t not0 = 0;
    for (size_t bk = 0; bk < buckets; bk++)
        if (bk % VEG_LODS != VEG_LOD0) not0 += b.n[bk];
    CHECK(not0 == 0 && b.count > a.count && !isfinite(b.canopy_end));
    veg_selection_free(&a), veg_selection_free(&b);
    veg_store_destroy(s);
    free_world(&w);
    return 0;
}

/* Ground cover whose LOD1 is LOD0 itself (the built-in grass) is listed
 * once, at one level, and still dissolves toward its reach; one with a
 * reduced LOD1 (a shrub used as ground cover) crossfades between them. */
static int t_ground_cover_levels(void)
{
    world w;
    REQUIRE(make_world(&w, flat, 1000, 65));
    REQUIRE(w.sp[2]->lod[0][1].index_count == w.sp[2]->lod[0][0].index_count &&
            w.sp[1]->lod[0][1].index_count < w.sp[1]->lod[0][0].index_count);
    enum { N = 320 };
    veg_instance g[N];
    for (int k = 0; k < N; k++) /* every 0.25 m out to 80 m, grass and shrubs in turn */
        g[k] = (veg_instance){{500.0f + 0.25f * (float)(k + 1), 0.0f, 500.0f}, 0.0f, 1.0f, {0, 0}, 1 + k % 2, 0, 0.5f, 0.5f};
    veg_view view = {.eye = {500.0f, 0.0f, 500.0f}, .lod_scale = 1.0f, .px_per_m = 772.0f};
    for (int p = 0; p < 6; p++) view.planes[p][3] = 1.0f;
    const veg_species *const *sp = (const veg_species *const *)w.sp;
    veg_selection sel = {0};
    sy_error e = {0};
    REQUIRE(veg_select(NULL, sp, 3, &view, NULL, g, N, NULL, NULL, &sel, &e) == SY_OK);
    /* Per species: listings at each level, twins (a negative fade), and
     * the farthest clump listed without a fade. */
    size_t at[3][VEG_LODS] = {{0}}, twins[3] = {0};
    float last_plain[3] = {0};
    for (size_t b = 0; b < (size_t)3 * VEG_MAX_VARIANTS * VEG_LODS; b++)
        for (size_t k = sel.first[b]; k < sel.first[b] + sel.n[b]; k++) {
            int s = (int)(b / ((size_t)VEG_MAX_VARIANTS * VEG_LODS)), l = (int)(b % VEG_LODS);
            const veg_draw *d = &sel.items[k];
            at[s][l]++;
            twins[s] += d->fade < 0.0f;
            if (d->fade == 0.0f) last_plain[s] = fmaxf(last_plain[s], d->pos[0] - 500.0f);
        }
    /* Within reach (70 m): LOD0 to 28 m, LOD1 beyond, fading over its last 30%. */
    veg_lod_policy pol = {0};
    veg_lod_policy_defaults(&pol);
    size_t within[3] = {0};
    for (int k = 0; k < N; k++)
        within[g[k].species] += hypotf(g[k].pos[0] - 500.0f, 0.5f * sp[g[k].species]->height) < veg_ground_reach(&pol, &view);
    CHECK(within[1] > 130 && within[2] > 130);
    CHECK_MSG(at[2][VEG_LOD1] == 0 && twins[2] == 0 && at[2][VEG_LOD0] == within[2] && last_plain[2] > 48.0f &&
                  last_plain[2] < 50.0f,
              "grass: %zu LOD0, %zu LOD1, %zu twins, unfaded to %.1f m", at[2][VEG_LOD0], at[2][VEG_LOD1], twins[2],
              (double)last_plain[2]);
    CHECK_MSG(at[1][VEG_LOD0] > 0 && at[1][VEG_LOD1] > 0 && twins[1] > 0 && at[1][VEG_LOD0] + at[1][VEG_LOD1] == within[1] + twins[1],
              "shrubs: %zu LOD0, %zu LOD1, %zu twins", at[1][VEG_LOD0], at[1][VEG_LOD1], twins[1]);
    veg_selection_free(&sel);
    free_world(&w);
    return 0;
}

/* The canopy layer keeps the crowns' area cell by cell, and their colour. */
static int t_canopy(void)
{
    world w;
    REQUIRE(make_world(&w, flat, 1024, 65));
    sy_error e = {0};
    veg_store_species table[2] = {{"pine", 0.8f, 1.2f}, {"shrub", 0.8f, 1.2f}};
    veg_store *s;
    REQUIRE(veg_store_create(1024, 1024, 64, table, 2, &s, &e) == SY_OK);
    sy_rng rng;
    sy_rng_init(&rng, 11, 0);
    /* Denser to the east, pines only in the north half. */
    for (int k = 0; k < 20000; k++) {
        float x = 1024.0f * sqrtf(sy_rng_float(&rng)), z = 1024.0f * sy_rng_float(&rng);
        veg_instance v = {{x, 10.0f, z}, 0.0f, 0.8f + 0.4f * sy_rng_float(&rng), {0, 0}, z < 512.0f ? 0 : 1, 0,
                          sy_rng_float(&rng), 0.5f};
        REQUIRE(veg_store_add(s, &v, 1, &e) == SY_OK);
    }
    REQUIRE(veg_store_finish(s, &e) == SY_OK);
    const veg_species *const *sp = (const veg_species *const *)w.sp;
    const float rgb[2][3] = {{0.1f, 0.3f, 0.1f}, {0.3f, 0.2f, 0.1f}};
    veg_canopy c;
    REQUIRE(veg_canopy_build(s, sp, 2, rgb, 1024, 1024, 8, &c, &e) == SY_OK);
    REQUIRE(c.width == 128 && c.height == 128);
    /* Per cell, the crowns' area inside it (each disk clipped to the cell,
     * by sampling) against the layer's: -ln(1 - cover) texel areas. */
    static double inside[16][16];
    memset(inside, 0, sizeof inside);
    for (size_t k = 0; k < veg_store_count(s); k++) {
        veg_instance v;
        veg_store_get(s, k, &v);
        double r = (double)(sp[v.species]->crown_radius * v.scale), cell_a = (2.0 * r / 32.0) * (2.0 * r / 32.0);
        for (int b = 0; b < 32; b++)
            for (int a = 0; a < 32; a++) {
                double dx = -r + (a + 0.5) * 2.0 * r / 32.0, dz = -r + (b + 0.5) * 2.0 * r / 32.0;
                if (dx * dx + dz * dz > r * r) continue;
                int cx = (int)floor((v.pos[0] + dx) / 64.0), cz = (int)floor((v.pos[2] + dz) / 64.0);
                cx = cx < 0 ? 0 : cx > 15 ? 15 : cx, cz = cz < 0 ? 0 : cz > 15 ? 15 : cz;
                inside[cz][cx] += cell_a;
            }
    }
    double worst = 0.0, total_crowns = 0.0, total_layer = 0.0;
    for (int cz = 0; cz < 16; cz++)
        for (int cx = 0; cx < 16; cx++) {
            double layer = 0.0;
            for (int j = cz * 8; j < cz * 8 + 8; j++)
                for (int i = cx * 8; i < cx * 8 + 8; i++)
                    layer += -log(1.0 - (double)c.cover[(size_t)j * 128 + (size_t)i]) * 64.0;
            total_crowns += inside[cz][cx], total_layer += layer;
            /* Cells with a few crowns only are all edge. */
            if (inside[cz][cx] > 2000.0) worst = fmax(worst, fabs(layer - inside[cz][cx]) / inside[cz][cx]);
        }
    CHECK_MSG(fabs(total_layer - total_crowns) < 0.01 * total_crowns, "canopy area %.0f against crowns %.0f m2",
              total_layer, total_crowns);
    CHECK_MSG(worst < 0.04, "canopy area off by %.1f%% in the worst cell", 100.0 * worst);
    /* North texels carry the pine's colour times a tint, south the shrub's. */
    int north_ok = 1, south_ok = 1;
    for (int i = 0; i < 128; i++) {
        const float *n = &c.rgb[3 * ((size_t)10 * 128 + (size_t)i)], *so = &c.rgb[3 * ((size_t)100 * 128 + (size_t)i)];
        if (c.cover[(size_t)10 * 128 + (size_t)i] > 0) north_ok &= n[1] > 2.0f * n[0] && n[1] > 0.25f && n[1] < 0.33f;
        if (c.cover[(size_t)100 * 128 + (size_t)i] > 0) south_ok &= so[0] > so[1] && so[0] > 0.25f && so[0] < 0.36f;
    }
    CHECK(north_ok && south_ok);
    CHECK(c.cover[(size_t)64 * 128 + 120] > c.cover[(size_t)64 * 128 + 8]); /* denser to the east */
    veg_canopy_free(&c);
    /* Sizes that cannot be met are refused. */
    CHECK(veg_canopy_build(s, sp, 2, rgb, 1024, 1024, 0.001f, &c, &e) == SY_ERR_INPUT);
    CHECK(veg_canopy_build(s, sp, 2, rgb, 1024, 1024, NAN, &c, &e) == SY_ERR_INPUT);
    veg_store_destroy(s);
    free_world(&w);
    return 0;
}

TEST_MAIN(TEST(t_rules_surface_spacing), TEST(t_density_on_flat_ground), TEST(t_memory_follows_plants), TEST(t_deterministic),
          TEST(t_obstacle_blocks_or_carries), TEST(t_ground_cover), TEST(t_files), TEST(t_select),
          TEST(t_levels_by_pixels), TEST(t_whole_cells), TEST(t_ground_cover_levels), TEST(t_canopy))
