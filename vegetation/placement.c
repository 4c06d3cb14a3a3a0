#include "veg_internal.h"

#include <assert.h>
#include <math.h>
#include <string.h>

#include "veg_perlin.h"

/* Placement of stored plants, in stages:
 * 1. per (species, tile): a count of plants from the density, and a pool of
 *    candidate points from the tile's own random stream (seed, species,
 *    tile), so the result never depends on threads or tile order;
 * 2. one batched downward raycast for every candidate (all cores);
 * 3. the rules per candidate (altitude, slope, surface, mask, clusters);
 * 4. Poisson-disk spacing, in a fixed order (species from tallest, tiles
 *    in rows, candidates in turn), against a grid of plants placed so far:
 *    a candidate the rules refuse uses up one of the tile's plants (that
 *    ground is not for this species), one too close is skipped and the next
 *    one tried, so density holds where the rules allow;
 * 5. the store. */

veg_rules veg_rules_defaults(const veg_rules *in, veg_kind kind)
{
    veg_rules r = in ? *in : (veg_rules){0};
    static const float density[3] = {180.0f, 500.0f, 30000.0f}; /* per hectare */
    static const float spacing[3] = {3.5f, 1.5f, 0.35f};
    static const float slope[3] = {35.0f, 40.0f, 45.0f};
    int k = kind == VEG_SHRUB ? 1 : kind == VEG_GROUND_COVER ? 2 : 0;
    if (r.density_per_ha == 0.0f) r.density_per_ha = density[k];
    if (r.min_spacing_m == 0.0f) r.min_spacing_m = spacing[k];
    if (r.slope_max_deg == 0.0f) r.slope_max_deg = slope[k];
    if (r.altitude_min_m == 0.0f && r.altitude_max_m == 0.0f) r.altitude_min_m = -1e9f, r.altitude_max_m = 1e9f;
    if (r.cluster_scale_m == 0.0f) r.cluster_scale_m = 150.0f;
    if (r.scale_min == 0.0f && r.scale_max == 0.0f) r.scale_min = 0.8f, r.scale_max = 1.2f;
    if (r.yaw_min_deg == 0.0f && r.yaw_max_deg == 0.0f) r.yaw_max_deg = 360.0f;
    return r;
}

sy_status veg_rules_check(const veg_rules *r, const char *species, sy_error *err)
{
    char section[128];
    snprintf(section, sizeof section, "species.%s", species);
#define _RULE(name, cond, fmt, ...) \
    if (!(cond)) return sy_fail_key(err, SY_ERR_INPUT, section, name, fmt, __VA_ARGS__)
    _RULE("density_per_ha", r->density_per_ha > 0.0f && r->density_per_ha <= 1e6f, " = %g: must be above 0, at most 1e6",
          (double)r->density_per_ha);
    _RULE("min_spacing_m", r->min_spacing_m > 0.0f && r->min_spacing_m <= 100.0f, " = %g: must be above 0, at most 100",
          (double)r->min_spacing_m);
    _RULE("altitude_min_m", r->altitude_min_m < r->altitude_max_m, " = %g: must be below altitude_max_m = %g",
          (double)r->altitude_min_m, (double)r->altitude_max_m);
    _RULE("slope_min_deg", r->slope_min_deg >= 0.0f && r->slope_min_deg < r->slope_max_deg && r->slope_max_deg <= 90.0f,
          " = %g, slope_max_deg = %g: need 0 <= min < max <= 90", (double)r->slope_min_deg,
          (double)r->slope_max_deg);
    _RULE("cluster", r->cluster >= 0.0f && r->cluster <= 1.0f, " = %g: must be 0..1", (double)r->cluster);
    _RULE("cluster_scale_m", r->cluster_scale_m >= 1.0f && r->cluster_scale_m <= 1e5f, " = %g: must be 1..1e5",
          (double)r->cluster_scale_m);
    _RULE("scale_min", r->scale_min > 0.0f && r->scale_min <= r->scale_max && r->scale_max <= 100.0f,
          " = %g, scale_max = %g: need 0 < min <= max <= 100", (double)r->scale_min, (double)r->scale_max);
    _RULE("yaw_min_deg", r->yaw_min_deg >= -360.0f && r->yaw_min_deg <= r->yaw_max_deg && r->yaw_max_deg <= 720.0f,
          " = %g, yaw_max_deg = %g: need min <= max within -360..720", (double)r->yaw_min_deg,
          (double)r->yaw_max_deg);
    _RULE("align_to_normal", r->align_to_normal >= 0.0f && r->align_to_normal <= 1.0f, " = %g: must be 0..1",
          (double)r->align_to_normal);
#undef _RULE
    if (r->mask && (r->mask->channels != 1 || r->mask->width < 1 || r->mask->height < 1))
        return sy_fail_key(err, SY_ERR_INPUT, section, "mask", ": must be a grey image");
    return SY_OK;
}

/* ---- rules shared by stored plants and ground cover ------------------------------- */

static float _mask_at(const sy_image *m, const terrain_heightfield *hf, float x, float z)
{
    if (!m) return 1.0f;
    float u = fminf(fmaxf(x / hf->size_x, 0.0f), 1.0f) * (float)(m->width - 1);
    float v = fminf(fmaxf(z / hf->size_z, 0.0f), 1.0f) * (float)(m->height - 1);
    int i = (int)u, j = (int)v, i1 = i + 1 < m->width ? i + 1 : i, j1 = j + 1 < m->height ? j + 1 : j;
    float fu = u - (float)i, fv = v - (float)j, s[4];
    int idx[4][2] = {{i, j}, {i1, j}, {i, j1}, {i1, j1}};
    for (int k = 0; k < 4; k++) {
        size_t at = (size_t)idx[k][1] * (size_t)m->width + (size_t)idx[k][0];
        s[k] = m->bits == 16 ? (float)((const uint16_t *)m->pixels)[at] / 65535.0f
                             : (float)((const uint8_t *)m->pixels)[at] / 255.0f;
    }
    return (s[0] + (s[1] - s[0]) * fu) * (1 - fv) + (s[2] + (s[3] - s[2]) * fu) * fv;
}

/* Stands and clearings: full density where the slow noise is high, none
 * where it is low, with soft edges; `cluster` blends this in. */
static float _cluster_at(const veg_rules *r, int seed8, float x, float z)
{
    if (r->cluster <= 0.0f) return 1.0f;
    float u = x / r->cluster_scale_m, v = z / r->cluster_scale_m;
    float n = 0.6f * stb_perlin_noise3_seed(u, v, 3.7f, 0, 0, 0, seed8) +
              0.3f * stb_perlin_noise3_seed(2.1f * u, 2.1f * v, 9.1f, 0, 0, 0, seed8) +
              0.1f * stb_perlin_noise3_seed(4.3f * u, 4.3f * v, 1.3f, 0, 0, 0, seed8);
    float t = fminf(fmaxf((n + 0.12f) / 0.24f, 0.0f), 1.0f);
    return 1.0f - r->cluster + r->cluster * t * t * (3.0f - 2.0f * t);
}

/* Whether a surface point suits a plant; u is the candidate's own uniform
 * number, which thins it by mask and clusters. */
static int _rules_pass(const veg_rules *r, const terrain_heightfield *hf, const terrain_rt *rt, int seed8, float x,
                       float y, float z, const float n[3], uint32_t geom, float u)
{
    if (geom == TERRAIN_GEOM_NONE || !isfinite(y)) return 0;
    /* On an obstacle only if it carries plants and the species takes them. */
    if (geom != TERRAIN_GEOM_GROUND &&
        (r->on_obstacles < 0 || !rt || terrain_rt_geometry_flags(rt, geom) != TERRAIN_OBSTACLE_CARRIES))
        return 0;
    if (y < r->altitude_min_m || y > r->altitude_max_m) return 0;
    float slope = acosf(fminf(fmaxf(n[1], -1.0f), 1.0f)) * (180.0f / 3.14159265f);
    if (slope < r->slope_min_deg || slope > r->slope_max_deg) return 0;
    float keep = _mask_at(r->mask, hf, x, z) * _cluster_at(r, seed8, x, z);
    return u < keep;
}

/* Per-plant attributes from one hash, so they need not be drawn ahead. */
static void _attributes(const veg_rules *r, const veg_species *sp, uint64_t h, const float n[3], veg_instance *v)
{
    float u[5];
    for (int k = 0; k < 5; k++) u[k] = (float)((h = sy_hash64(h)) >> 40) / 16777216.0f;
    v->yaw_deg = r->yaw_min_deg + (r->yaw_max_deg - r->yaw_min_deg) * u[0];
    v->yaw_deg = fmodf(v->yaw_deg + 720.0f, 360.0f);
    v->scale = r->scale_min + (r->scale_max - r->scale_min) * u[1];
    v->variant = (int)(u[2] * (float)sp->variant_count) % sp->variant_count;
    v->color = u[3];
    v->phase = u[4];
    float a = r->align_to_normal;
    float up[3] = {a * n[0], 1.0f - a + a * n[1], a * n[2]};
    float len = sqrtf(up[0] * up[0] + up[1] * up[1] + up[2] * up[2]);
    v->tilt[0] = len > 0 ? up[0] / len : 0.0f;
    v->tilt[1] = len > 0 ? up[2] / len : 0.0f;
}

/* ---- stored plants ---------------------------------------------------------------- */

/* A (species slot, tile) that gets plants: how many, and its candidates
 * first .. first + pool. Only these are kept, so a vast terrain with few
 * plants costs a pass over its tiles, not memory for each. */
typedef struct {
    size_t first;
    uint32_t tile, count, pool;
    int slot;
} _tile_job;

typedef struct {
    const veg_place_desc *d;
    int tiles_x, tiles_z;
    float tile;
    _tile_job *jobs; /* in (slot, tile) order */
    size_t njobs;
    /* per candidate */
    float *xz, *y, *n, *u;
    uint32_t *geom;
    unsigned char *pass;
    uint64_t *hash;
    const int *order; /* species slot -> species index */
    int stored;       /* species slots in use */
} _job;

static uint64_t _stream(uint64_t seed, int species)
{
    return sy_hash64(seed ^ (0x5eedull + (uint64_t)(unsigned)species * 0x9e3779b97f4a7c15ull));
}

static void _tile_rect(const _job *j, int t, float *x0, float *z0, float *x1, float *z1)
{
    const terrain_heightfield *hf = j->d->terrain;
    int tx = t % j->tiles_x, tz = t / j->tiles_x;
    *x0 = (float)tx * j->tile;
    *z0 = (float)tz * j->tile;
    *x1 = fminf(*x0 + j->tile, hf->size_x);
    *z1 = fminf(*z0 + j->tile, hf->size_z);
}

static void _candidates(size_t begin, size_t end, int thread, void *user)
{
    (void)thread;
    _job *j = user;
    for (size_t k = begin; k < end; k++) {
        const _tile_job *tj = &j->jobs[k];
        sy_rng r;
        sy_rng_init(&r, _stream(j->d->seed, j->order[tj->slot]), (uint64_t)tj->tile);
        (void)sy_rng_u32(&r); /* the draw that made the count */
        float x0, z0, x1, z1;
        _tile_rect(j, (int)tj->tile, &x0, &z0, &x1, &z1);
        for (size_t c = tj->first; c < tj->first + tj->pool; c++) {
            j->xz[2 * c] = x0 + (x1 - x0) * sy_rng_float(&r);
            j->xz[2 * c + 1] = z0 + (z1 - z0) * sy_rng_float(&r);
            j->u[c] = sy_rng_float(&r);
            j->hash[c] = (uint64_t)sy_rng_u32(&r) << 32 | sy_rng_u32(&r);
        }
    }
}

static void _rules(size_t begin, size_t end, int thread, void *user)
{
    (void)thread;
    _job *j = user;
    for (size_t k = begin; k < end; k++) {
        const _tile_job *tj = &j->jobs[k];
        int s = j->order[tj->slot];
        const veg_rules *r = &j->d->rules[s];
        int seed8 = (int)(_stream(j->d->seed, s) & 255u);
        for (size_t c = tj->first; c < tj->first + tj->pool; c++) {
            float *n = j->n + 3 * c;
            /* On the ground the smooth normal, not the triangle's, judges slope. */
            if (j->geom[c] == TERRAIN_GEOM_GROUND) terrain_normal(j->d->terrain, j->xz[2 * c], j->xz[2 * c + 1], n);
            j->pass[c] = (unsigned char)_rules_pass(r, j->d->terrain, j->d->rt, seed8, j->xz[2 * c], j->y[c],
                                                    j->xz[2 * c + 1], n, j->geom[c], j->u[c]);
        }
    }
}

/* The spacing grid: plants placed so far, bucketed by position in cells
 * as wide as the largest spacing. The cells are grouped in square blocks,
 * and only blocks that hold a plant exist, found through an open-addressed
 * hash: memory follows the plants, not the terrain's area. Blocks are as
 * large as that allows (16 cells a side in a forest, where neighbouring
 * cells then mostly share one; smaller where plants stand far apart). */
typedef struct {
    uint64_t key;  /* (bz << 32 | bx) + 1; 0: an empty slot */
    int32_t block; /* its first head in `heads` */
} _grid_slot;

typedef struct {
    float cell;
    int w, h;  /* cells across the terrain, for clamping */
    int shift; /* a block is 1 << shift cells a side */
    _grid_slot *slots;
    size_t nslots, used; /* nslots a power of two, at most half used */
    int32_t *heads;      /* a block's chain heads, row by row; -1: none */
    size_t heads_cap;
    int32_t *next;
    float *pos;   /* x, z */
    float *trunk; /* trunk radius, scaled */
    float max_trunk;
    size_t n, cap;
} _grid;

static size_t _grid_hash(const _grid *g, uint64_t key)
{
    return (size_t)((key * 0x9e3779b97f4a7c15ull) >> 32) & (g->nslots - 1);
}

/* The first head of block (bx, bz), or -1 where it holds no plant. */
static int32_t _grid_block(const _grid *g, int bx, int bz)
{
    uint64_t key = ((uint64_t)(uint32_t)bz << 32 | (uint32_t)bx) + 1;
    for (size_t i = _grid_hash(g, key);; i = (i + 1) & (g->nslots - 1)) {
        if (g->slots[i].key == key) return g->slots[i].block;
        if (!g->slots[i].key) return -1;
    }
}

/* Whether no plant in cells [ca, cb] x [ra, rb] of the block whose first
 * head is b and first cell (bx0, bz0) stands closer than the spacing. */
static int _grid_block_clear(const _grid *g, int32_t b, int bx0, int bz0, int ca, int cb, int ra, int rb, float x,
                             float z, float spacing, float trunk)
{
    for (int ck = ra; ck <= rb; ck++) {
        const int32_t *row = g->heads + b + ((ck - bz0) << g->shift) - bx0;
        for (int ci = ca; ci <= cb; ci++)
            for (int32_t e = row[ci]; e >= 0; e = g->next[e]) {
                float ex = g->pos[2 * e] - x, ez = g->pos[2 * e + 1] - z;
                float need = fmaxf(spacing, g->trunk[e] + trunk);
                if (ex * ex + ez * ez < need * need) return 0;
            }
    }
    return 1;
}

static int _grid_free(const _grid *g, float x, float z, float spacing, float trunk)
{
    int i = (int)(x / g->cell), k = (int)(z / g->cell), sh = g->shift, side = 1 << sh;
    float reach = fmaxf(spacing, trunk + g->max_trunk);
    int span = (int)fminf(ceilf(reach / g->cell), (float)(g->w > g->h ? g->w : g->h));
    int i0 = i - span < 0 ? 0 : i - span, i1 = i + span >= g->w ? g->w - 1 : i + span;
    int k0 = k - span < 0 ? 0 : k - span, k1 = k + span >= g->h ? g->h - 1 : k + span;
    if (i0 >> sh == i1 >> sh && k0 >> sh == k1 >> sh) { /* most often: one block */
        int32_t b = _grid_block(g, i0 >> sh, k0 >> sh);
        return b < 0 || _grid_block_clear(g, b, i0 >> sh << sh, k0 >> sh << sh, i0, i1, k0, k1, x, z, spacing, trunk);
    }
    for (int bz = k0 >> sh; bz <= k1 >> sh; bz++) {
        int bz0 = bz << sh, ra = bz0 > k0 ? bz0 : k0, rb = bz0 + side - 1 < k1 ? bz0 + side - 1 : k1;
        for (int bx = i0 >> sh; bx <= i1 >> sh; bx++) {
            int32_t b = _grid_block(g, bx, bz);
            if (b < 0) continue;
            int bx0 = bx << sh, ca = bx0 > i0 ? bx0 : i0, cb = bx0 + side - 1 < i1 ? bx0 + side - 1 : i1;
            if (!_grid_block_clear(g, b, bx0, bz0, ca, cb, ra, rb, x, z, spacing, trunk)) return 0;
        }
    }
    return 1;
}

/* The first head of block (bx, bz), made when it is new. */
static int32_t _grid_block_make(_grid *g, int bx, int bz)
{
    uint64_t key = ((uint64_t)(uint32_t)bz << 32 | (uint32_t)bx) + 1;
    size_t i = _grid_hash(g, key);
    for (; g->slots[i].key; i = (i + 1) & (g->nslots - 1))
        if (g->slots[i].key == key) return g->slots[i].block;
    size_t cells = (size_t)1 << (2 * g->shift), first = g->used * cells;
    assert(first + cells <= g->heads_cap && (g->used + 1) * 2 <= g->nslots);
    for (size_t c = 0; c < cells; c++) g->heads[first + c] = -1;
    g->slots[i] = (_grid_slot){key, (int32_t)first};
    g->used++;
    return (int32_t)first;
}

/* Room for `plants` at once, so nothing grows while placing: the plants
 * themselves, a block for each (or for every block of the terrain, where
 * that is fewer) and a hash at most half full. The blocks are the largest
 * whose heads take at most 64 bytes a plant (or 1 MB in all). */
static int _grid_reserve(_grid *g, size_t plants)
{
    size_t blocks = 0;
    for (g->shift = 4;; g->shift--) {
        size_t bw = ((size_t)g->w >> g->shift) + 1, bh = ((size_t)g->h >> g->shift) + 1;
        blocks = bw * bh < plants ? bw * bh : plants;
        size_t bytes = (blocks << (2 * g->shift)) * sizeof *g->heads;
        if (g->shift == 0 || bytes <= 64 * plants || bytes <= ((size_t)1 << 20)) break;
    }
    size_t cells = blocks << (2 * g->shift), slots = 1024, cap = plants ? plants : 1;
    while (slots < 2 * blocks + 2) slots *= 2;
    if (cap > (size_t)INT32_MAX || cells > (size_t)INT32_MAX) return 0;
    g->slots = sy_calloc(slots, sizeof *g->slots);
    g->heads = sy_malloc((cells ? cells : 1) * sizeof *g->heads);
    g->next = sy_malloc(cap * sizeof *g->next);
    g->pos = sy_malloc(cap * 2 * sizeof *g->pos);
    g->trunk = sy_malloc(cap * sizeof *g->trunk);
    if (!g->slots || !g->heads || !g->next || !g->pos || !g->trunk) return 0;
    g->nslots = slots;
    g->heads_cap = cells;
    g->cap = cap;
    return 1;
}

static void _grid_add(_grid *g, float x, float z, float trunk)
{
    assert(g->n < g->cap);
    int i = (int)(x / g->cell), k = (int)(z / g->cell), mask = (1 << g->shift) - 1;
    i = i < 0 ? 0 : (i >= g->w ? g->w - 1 : i);
    k = k < 0 ? 0 : (k >= g->h ? g->h - 1 : k);
    int32_t b = _grid_block_make(g, i >> g->shift, k >> g->shift);
    int32_t *head = &g->heads[b + ((k & mask) << g->shift) + (i & mask)];
    g->pos[2 * g->n] = x;
    g->pos[2 * g->n + 1] = z;
    g->trunk[g->n] = trunk;
    g->max_trunk = fmaxf(g->max_trunk, trunk);
    g->next[g->n] = *head;
    *head = (int32_t)g->n;
    g->n++;
}

static void _grid_free_all(_grid *g)
{
    sy_free(g->slots);
    sy_free(g->heads);
    sy_free(g->next);
    sy_free(g->pos);
    sy_free(g->trunk);
}


sy_status veg_place(const veg_place_desc *d, veg_store **out, veg_place_stats *stats, sy_error *err)
{
    *out = NULL;
    veg_place_stats local;
    if (!stats) stats = &local;
    memset(stats, 0, sizeof *stats);
    const terrain_heightfield *hf = d->terrain;
    if (d->species_count < 1 || d->species_count > 64)
        return sy_fail(err, SY_ERR_INPUT, "placement: %d species (1..64)", d->species_count);
    for (int s = 0; s < d->species_count; s++) {
        sy_status st = veg_rules_check(&d->rules[s], d->species[s]->name, err);
        if (st) return st;
        const veg_species *sp = d->species[s];
        float tallest = sp->height * d->rules[s].scale_max;
        if (!(tallest <= 500.0f && sp->crown_radius * d->rules[s].scale_max <= 500.0f)) {
            char section[128];
            snprintf(section, sizeof section, "species.%s", sp->name);
            return sy_fail_key(err, SY_ERR_INPUT, section, "scale_max", " = %g: plants up to %.4g m tall, at most 500",
                               (double)d->rules[s].scale_max, (double)tallest);
        }
    }
    float tile = d->tile_m > 0 ? d->tile_m : 64.0f, cell = d->cell_m > 0 ? d->cell_m : 64.0f;
    if (!(tile >= 1.0f && tile <= 10000.0f) || (double)ceilf(hf->size_x / tile) * ceilf(hf->size_z / tile) > 64e6)
        return sy_fail(err, SY_ERR_INPUT, "placement: tiles of %g m over %gx%g m are not usable", (double)tile,
                       (double)hf->size_x, (double)hf->size_z);
    veg_store_species table[64];
    for (int s = 0; s < d->species_count; s++) {
        snprintf(table[s].name, sizeof table[s].name, "%s", d->species[s]->name);
        table[s].scale_min = d->rules[s].scale_min;
        table[s].scale_max = d->rules[s].scale_max;
    }
    veg_store *store;
    sy_status st = veg_store_create(hf->size_x, hf->size_z, cell, table, d->species_count, &store, err);
    if (st) return st;

    /* Stored species, tallest first: they claim the ground and smaller
     * plants keep their spacing from them. */
    int order[64], stored = 0;
    for (int s = 0; s < d->species_count; s++)
        if (d->species[s]->kind != VEG_GROUND_COVER) order[stored++] = s;
    for (int a = 1; a < stored; a++) /* insertion sort: stable, a handful of species */
        for (int b = a; b > 0 && d->species[order[b]]->height > d->species[order[b - 1]]->height; b--) {
            int t = order[b];
            order[b] = order[b - 1];
            order[b - 1] = t;
        }

    double t0 = sy_time_now();
    _job j = {.d = d, .tile = tile, .order = order, .stored = stored};
    j.tiles_x = (int)ceilf(hf->size_x / tile);
    j.tiles_z = (int)ceilf(hf->size_z / tile);
    size_t tiles = (size_t)j.tiles_x * (size_t)j.tiles_z, jobs = tiles * (size_t)stored, jobs_cap = 0;
    /* Plants per tile: the density over its area, rounded by the tile's
     * own stream; a pool of candidates large enough for spacing retries. */
    size_t total = 0, most = 0; /* candidates, and plants at most */
    for (size_t k = 0; k < jobs; k++) {
        int slot = (int)(k / tiles), s = order[slot];
        sy_rng r;
        sy_rng_init(&r, _stream(d->seed, s), (uint64_t)(k % tiles));
        float x0, z0, x1, z1;
        _tile_rect(&j, (int)(k % tiles), &x0, &z0, &x1, &z1);
        double want = d->rules[s].density_per_ha * (double)((x1 - x0) * (z1 - z0)) / 10000.0;
        double whole = floor(want);
        if ((double)total + 2.0 * want + 10.0 > 400e6) {
            st = sy_fail(err, SY_ERR_INPUT, "species.%s: %.0f plants per hectare over %.0fx%.0f m is too many to place",
                         d->species[s]->name, (double)d->rules[s].density_per_ha, (double)hf->size_x, (double)hf->size_z);
            goto done;
        }
        uint32_t count = (uint32_t)whole + ((double)sy_rng_u32(&r) / 4294967296.0 < want - whole ? 1u : 0u);
        if (!count) continue;
        if (!sy_grow((void **)&j.jobs, &jobs_cap, j.njobs + 1, sizeof *j.jobs)) {
            st = sy_fail(err, SY_ERR_RUNTIME, "out of memory planning %zu tiles", j.njobs + 1);
            goto done;
        }
        j.jobs[j.njobs++] = (_tile_job){.first = total, .tile = (uint32_t)(k % tiles), .count = count,
                                        .pool = count * 2 + 8, .slot = slot};
        total += count * 2 + 8;
        most += count;
    }
    j.xz = sy_malloc((total ? total : 1) * 2 * sizeof(float));
    j.y = sy_malloc((total ? total : 1) * sizeof(float));
    j.n = sy_malloc((total ? total : 1) * 3 * sizeof(float));
    j.u = sy_malloc((total ? total : 1) * sizeof(float));
    j.geom = sy_malloc((total ? total : 1) * sizeof(uint32_t));
    j.pass = sy_malloc(total ? total : 1);
    j.hash = sy_malloc((total ? total : 1) * sizeof(uint64_t));
    if (!j.xz || !j.y || !j.n || !j.u || !j.geom || !j.pass || !j.hash) {
        st = sy_fail(err, SY_ERR_RUNTIME, "out of memory for %zu placement candidates", total);
        goto done;
    }
    sy_parallel_for(j.njobs, 4, d->threads, _candidates, &j);
    double t1 = sy_time_now();
    terrain_raycast_down(d->rt, total, j.xz, j.y, j.n, j.geom, d->threads);
    double t2 = sy_time_now();
    sy_parallel_for(j.njobs, 4, d->threads, _rules, &j);
    double t3 = sy_time_now();
    stats->candidates = total;
    stats->rays = total;

    /* Spacing, in one fixed order. */
    float grid_cell = 1.0f;
    for (int k = 0; k < stored; k++) grid_cell = fmaxf(grid_cell, d->rules[order[k]].min_spacing_m);
    _grid g = {.cell = grid_cell, .w = (int)ceilf(hf->size_x / grid_cell) + 1, .h = (int)ceilf(hf->size_z / grid_cell) + 1};
    if (!_grid_reserve(&g, most)) {
        st = sy_fail(err, SY_ERR_RUNTIME, "out of memory for the spacing grid of %zu plants", most);
        goto done;
    }
    veg_instance batch[256];
    int nb = 0;
    for (size_t k = 0; k < j.njobs && st == SY_OK; k++) {
        const _tile_job *tj = &j.jobs[k];
        int s = order[tj->slot];
        const veg_rules *r = &d->rules[s];
        const veg_species *sp = d->species[s];
        uint32_t used = 0;
        for (size_t c = tj->first; c < tj->first + tj->pool && used < tj->count; c++) {
            if (!j.pass[c]) {
                used++; /* this ground is not for this species */
                continue;
            }
            veg_instance v;
            _attributes(r, sp, j.hash[c], j.n + 3 * c, &v);
            float x = j.xz[2 * c], z = j.xz[2 * c + 1], trunk = sp->trunk_radius * v.scale;
            if (!_grid_free(&g, x, z, r->min_spacing_m, trunk)) continue;
            _grid_add(&g, x, z, trunk);
            used++;
            v.pos[0] = x, v.pos[1] = j.y[c], v.pos[2] = z;
            v.species = s;
            batch[nb++] = v;
            stats->placed_per_species[s]++;
            if (nb == 256) {
                st = veg_store_add(store, batch, (size_t)nb, err);
                nb = 0;
            }
        }
    }
    if (st == SY_OK && nb) st = veg_store_add(store, batch, (size_t)nb, err);
    _grid_free_all(&g);
    double t4 = sy_time_now();
    if (st == SY_OK) st = veg_store_finish(store, err);
    double t5 = sy_time_now();
    stats->t_candidates = t1 - t0;
    stats->t_raycast = t2 - t1;
    stats->t_rules = t3 - t2;
    stats->t_spacing = t4 - t3;
    stats->t_store = t5 - t4;
    stats->placed = veg_store_count(store);
done:
    sy_free(j.jobs), sy_free(j.xz), sy_free(j.y), sy_free(j.n), sy_free(j.u);
    sy_free(j.geom), sy_free(j.pass), sy_free(j.hash);
    if (st) {
        veg_store_destroy(store);
        return st;
    }
    *out = store;
    return SY_OK;
}

/* ---- ground cover ---------------------------------------------------------------
 * Made per cell on demand: one candidate per stratum of a jittered grid
 * whose pitch matches the density, jittered as much as the spacing allows
 * (so no two clumps come closer than min_spacing_m and no grid shows), then
 * the same rules, and trunks of stored plants kept clear. */

static float _pitch(const veg_rules *r) { return sqrtf(10000.0f / r->density_per_ha); }

size_t veg_ground_bound(const veg_place_desc *d, int s, float cell_m)
{
    veg_rules r = d->rules[s];
    int n = (int)ceilf(cell_m / _pitch(&r)) + 2; /* strata that reach into the cell, and rounding */
    return (size_t)n * (size_t)n;
}

sy_status veg_ground_cell(const veg_place_desc *d, int s, const veg_store *stored, float cell_m, int cx, int cz,
                          veg_instance *out, size_t max, size_t *out_count, sy_error *err)
{
    *out_count = 0;
    const terrain_heightfield *hf = d->terrain;
    const veg_rules *r = &d->rules[s];
    const veg_species *sp = d->species[s];
    float x0 = (float)cx * cell_m, z0 = (float)cz * cell_m;
    if (x0 >= hf->size_x || z0 >= hf->size_z || cx < 0 || cz < 0) return SY_OK;
    float x1 = fminf(x0 + cell_m, hf->size_x), z1 = fminf(z0 + cell_m, hf->size_z);
    float pitch = _pitch(r);
    /* Jitter within a stratum: as free as the spacing allows. */
    float jitter = fmaxf(0.0f, 1.0f - r->min_spacing_m / pitch);
    /* Strata are laid on a world grid so neighbouring cells fit together;
     * a stratum's jittered clump can fall on either side of a cell edge, so
     * the strata one beyond each edge are drawn too and kept only inside. */
    int i0 = (int)floorf(x0 / pitch) - 1, i1 = (int)ceilf(x1 / pitch) + 1;
    int j0 = (int)floorf(z0 / pitch) - 1, j1 = (int)ceilf(z1 / pitch) + 1;
    int seed8 = (int)(_stream(d->seed, s) & 255u);
    int obstacles = d->rt && terrain_rt_obstacles_overlap(d->rt, x0, z0, x1, z1);
    /* Trunks near this cell, bucketed in a local grid (counting sort). */
    enum { TB = 16 };
    float tb = cell_m / TB;
    int bucket_first[TB * TB + 1];
    memset(bucket_first, 0, sizeof bucket_first);
    float *trunks = NULL; /* x, z, radius, bucket-sorted */
    if (stored) {
        float c = veg_store_cell_size(stored), margin = 2.0f;
        int a0 = (int)floorf((x0 - margin) / c), a1 = (int)floorf((x1 + margin) / c);
        int b0 = (int)floorf((z0 - margin) / c), b1 = (int)floorf((z1 + margin) / c);
        size_t cap = 0;
        for (int pass = 0; pass < 2; pass++) {
            int fill[TB * TB];
            if (pass == 1) {
                for (int k = 0; k < TB * TB; k++) bucket_first[k + 1] += bucket_first[k];
                memcpy(fill, bucket_first, sizeof fill);
                trunks = sy_malloc((cap ? cap : 1) * 3 * sizeof(float));
                if (!trunks)
                    return sy_fail(err, SY_ERR_RUNTIME, "ground cover of %s, cell %d,%d: out of memory for %zu trunks",
                                   sp->name, cx, cz, cap);
            }
            for (int b = b0; b <= b1; b++)
                for (int a = a0; a <= a1; a++) {
                    if (a < 0 || b < 0 || a >= veg_store_cells_x(stored) || b >= veg_store_cells_z(stored)) continue;
                    size_t first, count;
                    veg_store_cell(stored, a, b, &first, &count);
                    for (size_t k = first; k < first + count; k++) {
                        veg_instance v;
                        veg_store_get_at(stored, (size_t)b * (size_t)veg_store_cells_x(stored) + (size_t)a, k, &v);
                        float rad = d->species[v.species]->trunk_radius * v.scale + 0.1f;
                        /* Every bucket the trunk's circle touches. */
                        int p0 = (int)floorf((v.pos[0] - rad - x0) / tb), p1 = (int)floorf((v.pos[0] + rad - x0) / tb);
                        int q0 = (int)floorf((v.pos[2] - rad - z0) / tb), q1 = (int)floorf((v.pos[2] + rad - z0) / tb);
                        for (int q = q0 < 0 ? 0 : q0; q <= q1 && q < TB; q++)
                            for (int p = p0 < 0 ? 0 : p0; p <= p1 && p < TB; p++) {
                                if (pass == 0) {
                                    bucket_first[q * TB + p + 1]++;
                                    cap++;
                                } else {
                                    float *t = trunks + 3 * (size_t)fill[q * TB + p]++;
                                    t[0] = v.pos[0], t[1] = v.pos[2], t[2] = rad;
                                }
                            }
                    }
                }
        }
    }
    size_t n = 0;
    float xz[2], y, nrm[3];
    uint32_t geom = TERRAIN_GEOM_GROUND;
    for (int jj = j0; jj < j1; jj++)
        for (int ii = i0; ii < i1 && n < max; ii++) {
            /* Each stratum's own stream: the same clump whichever cell asks. */
            uint64_t h = sy_hash64(_stream(d->seed, s) ^ ((uint64_t)(uint32_t)ii * 0x9e3779b1ull) ^
                                   ((uint64_t)(uint32_t)jj << 32));
            float ux = (float)(h & 0xffffff) / 16777216.0f, uz = (float)((h >> 24) & 0xffffff) / 16777216.0f;
            float keep = (float)(h >> 48) / 65536.0f;
            float x = ((float)ii + 0.5f * (1.0f - jitter) + jitter * ux) * pitch;
            float z = ((float)jj + 0.5f * (1.0f - jitter) + jitter * uz) * pitch;
            if (x < x0 || x >= x1 || z < z0 || z >= z1) continue;
            if (obstacles) {
                xz[0] = x, xz[1] = z;
                terrain_raycast_down(d->rt, 1, xz, &y, nrm, &geom, 1);
                if (geom == TERRAIN_GEOM_GROUND) terrain_normal(hf, x, z, nrm);
            } else {
                y = terrain_height_tri(hf, x, z);
                terrain_normal(hf, x, z, nrm);
            }
            if (!_rules_pass(r, hf, d->rt, seed8, x, y, z, nrm, geom, keep)) continue;
            int ta = (int)((x - x0) / tb), tz = (int)((z - z0) / tb);
            int slot = (tz < TB ? tz : TB - 1) * TB + (ta < TB ? ta : TB - 1), clear = 1;
            for (int k = bucket_first[slot]; k < bucket_first[slot + 1] && clear; k++) {
                const float *t = trunks + 3 * (size_t)k;
                float ex = t[0] - x, ez = t[1] - z;
                clear = ex * ex + ez * ez >= t[2] * t[2];
            }
            if (!clear) continue;
            veg_instance v;
            _attributes(r, sp, h, nrm, &v);
            v.pos[0] = x, v.pos[1] = y, v.pos[2] = z;
            v.species = s;
            out[n++] = v;
        }
    sy_free(trunks);
    *out_count = n;
    return SY_OK;
}
