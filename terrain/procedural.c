#include "terrain_internal.h"

#include <math.h>
#include <string.h>

#include "terrain_perlin.h"

/* The built-in landscape, in metres so it keeps its scale at any size:
 * broad hills from domain-warped fBm, ridged multifractal mountains where a
 * slow "region" noise says so, and winding flat-bottomed valleys carved
 * along the zero lines of a third noise. */

typedef struct {
    float ox[8], oz[8]; /* per-octave offsets, decorrelating the octaves */
    float slice;        /* the 2-D slice of 3-D noise this layer uses */
    int seed8;
} _noise_layer;

typedef struct {
    _noise_layer region, warp_x, warp_z, hills, ridges, rivers;
    int w, h;
    size_t row0; /* first row of the slab being made */
    float size_x, size_z;
    float *out;
} _landscape;

/* Generation at the largest sizes runs for minutes: a stage that has run a
 * second says how far it is, and again every few seconds, and when it is
 * done, through the log. Shorter stages stay quiet. */
typedef struct {
    const char *stage;
    int w, h;
    double start, next;
    int said;
} _progress;

static void _progress_begin(_progress *p, const char *stage, int w, int h)
{
    *p = (_progress){.stage = stage, .w = w, .h = h, .start = sy_time_now()};
    p->next = p->start + 1.0;
}

static void _progress_at(_progress *p, double fraction)
{
    double now = sy_time_now();
    if (now < p->next || fraction >= 1.0) return; /* the end has its own line */
    sy_log(SY_LOG_INFO, "terrain %dx%d: %s %d%% (%.1f s)", p->w, p->h, p->stage, (int)(100.0 * fraction),
           now - p->start);
    p->said = 1;
    p->next = now + 5.0;
}

static void _progress_end(const _progress *p)
{
    if (p->said) sy_log(SY_LOG_INFO, "terrain %dx%d: %s done (%.1f s)", p->w, p->h, p->stage, sy_time_now() - p->start);
}

static void _layer_init(_noise_layer *l, sy_rng *rng)
{
    for (int o = 0; o < 8; o++) {
        l->ox[o] = sy_rng_range(rng, 0.0f, 256.0f);
        l->oz[o] = sy_rng_range(rng, 0.0f, 256.0f);
    }
    l->slice = sy_rng_range(rng, 0.0f, 256.0f);
    l->seed8 = (int)(sy_rng_u32(rng) & 255u);
}

static float _noise(const _noise_layer *l, int o, float x, float z)
{
    return stb_perlin_noise3_seed(x + l->ox[o], z + l->oz[o], l->slice, 0, 0, 0, l->seed8);
}

/* Each octave is turned by about 37 degrees so lattice axes do not line up. */
static void _rotate(float *x, float *z)
{
    const float c = 0.7986f, s = 0.6018f;
    float nx = c * *x - s * *z, nz = s * *x + c * *z;
    *x = 2.0f * nx;
    *z = 2.0f * nz;
}

static float _fbm(const _noise_layer *l, float x, float z, int octaves, float gain)
{
    float sum = 0.0f, amp = 1.0f, norm = 0.0f;
    for (int o = 0; o < octaves; o++) {
        sum += amp * _noise(l, o, x, z);
        norm += amp;
        amp *= gain;
        _rotate(&x, &z);
    }
    return sum / norm;
}

/* Musgrave's ridged multifractal: sharp crests, each octave weighted by the
 * one before so detail gathers on the ridges and smooth valleys stay smooth. */
static float _ridged(const _noise_layer *l, float x, float z, int octaves)
{
    float sum = 0.0f, amp = 1.0f, weight = 1.0f, norm = 0.0f;
    for (int o = 0; o < octaves; o++) {
        float n = 1.0f - fabsf(_noise(l, o, x, z));
        n *= n * weight;
        weight = fminf(1.0f, fmaxf(0.0f, n * 2.0f));
        sum += n * amp;
        norm += amp;
        amp *= 0.5f;
        _rotate(&x, &z);
    }
    return sum / norm;
}

static float _smoothstep(float a, float b, float x)
{
    float t = fminf(1.0f, fmaxf(0.0f, (x - a) / (b - a)));
    return t * t * (3.0f - 2.0f * t);
}

static float _landscape_at(const _landscape *L, float x, float z)
{
    float wx = _fbm(&L->warp_x, x / 700.0f, z / 700.0f, 4, 0.5f) * 260.0f;
    float wz = _fbm(&L->warp_z, x / 700.0f, z / 700.0f, 4, 0.5f) * 260.0f;
    float qx = x + wx, qz = z + wz;
    float region = _fbm(&L->region, x / 2600.0f, z / 2600.0f, 3, 0.5f);
    float hills = _fbm(&L->hills, qx / 1100.0f, qz / 1100.0f, 8, 0.5f);
    float ridges = _ridged(&L->ridges, qx / 1300.0f, qz / 1300.0f, 7);
    float mountains = _smoothstep(-0.25f, 0.35f, region + 0.6f * hills);
    float hgt = 0.42f * (0.5f + 0.9f * hills) + 0.58f * mountains * ridges;
    float river = fabsf(_fbm(&L->rivers, qx / 1900.0f, qz / 1900.0f, 3, 0.45f));
    float valley = _smoothstep(0.0f, 0.16f, river);
    return hgt * (0.30f + 0.70f * valley);
}

static void _landscape_rows(size_t begin, size_t end, int thread, void *user)
{
    (void)thread;
    _landscape *L = user;
    float dx = L->size_x / (float)(L->w - 1), dz = L->size_z / (float)(L->h - 1);
    for (size_t j = L->row0 + begin; j < L->row0 + end; j++)
        for (int i = 0; i < L->w; i++)
            L->out[j * (size_t)L->w + (size_t)i] = _landscape_at(L, (float)i * dx, (float)j * dz);
}

/* Hydraulic erosion by droplets: each runs downhill with some inertia,
 * picks up soil where it speeds up and drops it where it slows, carving
 * gullies into slopes and laying flat floors in the valleys. Heights here
 * are in cell units so slopes are true slopes. */
enum { _RADIUS = 2, _MAX_STEPS = 48 };
/* A droplet moves one cell a step and its brush reaches _RADIUS + 1 more
 * cells (the bilinear corner), so it touches nothing farther than _REACH
 * cells from where it started. */
#define _REACH (_MAX_STEPS + _RADIUS + 2)
/* Droplets start in square tiles of _TILE cells. Tiles of one colour of a
 * 2x2 pattern lie _TILE cells apart, more than two reaches: their droplets
 * never touch a cell in common, so they run at once on any threads, each
 * tile from its own random stream, and the result is the same whatever the
 * thread count or the order tiles are taken in. */
#define _TILE 128
#define _ROUNDS 16 /* each tile's droplets in rounds, so the colours take turns */
_Static_assert(_TILE > 2 * _REACH, "tiles of one colour must not share a cell");

typedef struct {
    float *hgt;
    int w, h;
    float brush[(2 * _RADIUS + 1) * (2 * _RADIUS + 1)]; /* normalised */
    int tiles_x, tiles_z, round;
    const int *tile_of; /* this colour's tiles, by the index of the call */
    const int *droplets; /* per tile: its droplets over all rounds */
    uint64_t seed;
} _erosion;

static void _droplet(const _erosion *e, sy_rng *rng, float lo_x, float hi_x, float lo_z, float hi_z)
{
    const float inertia = 0.08f, capacity_k = 6.0f, min_capacity = 0.01f;
    const float erode_rate = 0.35f, deposit_rate = 0.25f, evaporate = 0.03f, gravity = 4.0f;
    float *hgt = e->hgt;
    const int w = e->w;
    /* Droplets stay where the whole brush fits inside the grid. */
    const float in_x0 = (float)_RADIUS, in_x1 = (float)(w - _RADIUS - 1);
    const float in_z0 = (float)_RADIUS, in_z1 = (float)(e->h - _RADIUS - 1);
    float px = sy_rng_range(rng, lo_x, hi_x), pz = sy_rng_range(rng, lo_z, hi_z);
    float dirx = 0.0f, dirz = 0.0f, speed = 1.0f, water = 1.0f, sediment = 0.0f;
    for (int step = 0; step < _MAX_STEPS; step++) {
        int ix = (int)px, iz = (int)pz;
        float u = px - (float)ix, v = pz - (float)iz;
        float *c = hgt + (size_t)iz * (size_t)w + (size_t)ix;
        float h00 = c[0], h10 = c[1], h01 = c[w], h11 = c[w + 1];
        float gx = (h10 - h00) * (1 - v) + (h11 - h01) * v;
        float gz = (h01 - h00) * (1 - u) + (h11 - h10) * u;
        float here = h00 * (1 - u) * (1 - v) + h10 * u * (1 - v) + h01 * (1 - u) * v + h11 * u * v;
        dirx = dirx * inertia - gx * (1 - inertia);
        dirz = dirz * inertia - gz * (1 - inertia);
        float len = sqrtf(dirx * dirx + dirz * dirz);
        if (len < 1e-6f) break; /* a flat pit: nowhere to run */
        dirx /= len;
        dirz /= len;
        float nx = px + dirx, nz = pz + dirz;
        if (nx < in_x0 || nz < in_z0 || nx >= in_x1 || nz >= in_z1) break;
        int jx = (int)nx, jz = (int)nz;
        float a = nx - (float)jx, b = nz - (float)jz;
        const float *f = hgt + (size_t)jz * (size_t)w + (size_t)jx;
        float there = f[0] * (1 - a) * (1 - b) + f[1] * a * (1 - b) + f[w] * (1 - a) * b + f[w + 1] * a * b;
        float dh = there - here;
        float capacity = fmaxf(-dh * speed * water * capacity_k, min_capacity);
        if (sediment > capacity || dh > 0.0f) {
            float drop = dh > 0.0f ? fminf(dh, sediment) : (sediment - capacity) * deposit_rate;
            sediment -= drop;
            c[0] += drop * (1 - u) * (1 - v);
            c[1] += drop * u * (1 - v);
            c[w] += drop * (1 - u) * v;
            c[w + 1] += drop * u * v;
        } else {
            float take = fminf((capacity - sediment) * erode_rate, -dh);
            for (int dz = -_RADIUS; dz <= _RADIUS; dz++)
                for (int dx = -_RADIUS; dx <= _RADIUS; dx++)
                    c[(ptrdiff_t)dz * w + dx] -= take * e->brush[(dz + _RADIUS) * (2 * _RADIUS + 1) + dx + _RADIUS];
            sediment += take;
        }
        speed = sqrtf(fmaxf(0.0f, speed * speed - dh * gravity));
        water *= 1.0f - evaporate;
        px = nx;
        pz = nz;
    }
}

/* Where droplets of tile (tx, tz) start: the tile within the brush's margin. */
static void _tile_span(const _erosion *e, int tx, int tz, float span[4])
{
    span[0] = fmaxf((float)(tx * _TILE), (float)_RADIUS);
    span[1] = fminf((float)((tx + 1) * _TILE), (float)(e->w - _RADIUS - 1));
    span[2] = fmaxf((float)(tz * _TILE), (float)_RADIUS);
    span[3] = fminf((float)((tz + 1) * _TILE), (float)(e->h - _RADIUS - 1));
}

static void _erode_tiles(size_t begin, size_t end, int thread, void *user)
{
    (void)thread;
    const _erosion *e = user;
    for (size_t k = begin; k < end; k++) {
        int t = e->tile_of[k], tx = t % e->tiles_x, tz = t / e->tiles_x;
        /* This round's share of the tile's droplets, the first rounds
         * taking the remainder. */
        int all = e->droplets[t], n = all / _ROUNDS + (e->round < all % _ROUNDS);
        if (n <= 0) continue;
        float span[4];
        _tile_span(e, tx, tz, span);
        sy_rng rng;
        sy_rng_init(&rng, e->seed, (uint64_t)0xe705104u + (uint64_t)t * (uint64_t)_ROUNDS + (uint64_t)e->round);
        for (int d = 0; d < n; d++) _droplet(e, &rng, span[0], span[1], span[2], span[3]);
    }
}

static void _erode(float *hgt, int w, int h, uint64_t seed, int droplets, int threads)
{
    _progress pr;
    _progress_begin(&pr, "erosion", w, h);
    _erosion e = {.hgt = hgt, .w = w, .h = h, .seed = seed};
    float brush_sum = 0.0f;
    for (int dz = -_RADIUS; dz <= _RADIUS; dz++)
        for (int dx = -_RADIUS; dx <= _RADIUS; dx++) {
            float wgt = fmaxf(0.0f, (float)_RADIUS + 0.5f - sqrtf((float)(dx * dx + dz * dz)));
            e.brush[(dz + _RADIUS) * (2 * _RADIUS + 1) + dx + _RADIUS] = wgt;
            brush_sum += wgt;
        }
    for (int k = 0; k < (2 * _RADIUS + 1) * (2 * _RADIUS + 1); k++) e.brush[k] /= brush_sum;
    e.tiles_x = (w + _TILE - 1) / _TILE, e.tiles_z = (h + _TILE - 1) / _TILE;
    size_t tiles = (size_t)e.tiles_x * (size_t)e.tiles_z;
    int *count = sy_calloc(tiles, sizeof *count), *order = sy_malloc(tiles * sizeof *order);
    if (!count || !order) {
        /* Out of memory for two small lists: the landscape goes uneroded. */
        sy_log(SY_LOG_WARN, "terrain %dx%d: out of memory for erosion; the landscape is not eroded", w, h);
        sy_free(count);
        sy_free(order);
        return;
    }
    /* Droplets spread over the tiles by the area they start in. */
    double area = (double)(w - 2 * _RADIUS - 1) * (double)(h - 2 * _RADIUS - 1), given = 0.0;
    for (size_t t = 0; t < tiles; t++) {
        float span[4];
        _tile_span(&e, (int)(t % (size_t)e.tiles_x), (int)(t / (size_t)e.tiles_x), span);
        double a = span[1] > span[0] && span[3] > span[2] ? (double)(span[1] - span[0]) * (span[3] - span[2]) : 0.0;
        double upto = given + a;
        count[t] = (int)(llround(upto / area * droplets) - llround(given / area * droplets));
        given = upto;
    }
    e.droplets = count;
    e.tile_of = order;
    for (e.round = 0; e.round < _ROUNDS; e.round++)
        for (int colour = 0; colour < 4; colour++) {
            size_t n = 0;
            for (int tz = colour / 2; tz < e.tiles_z; tz += 2)
                for (int tx = colour % 2; tx < e.tiles_x; tx += 2) order[n++] = tz * e.tiles_x + tx;
            sy_parallel_for(n, 1, threads, _erode_tiles, &e);
            _progress_at(&pr, (e.round * 4 + colour + 1) / (4.0 * _ROUNDS));
        }
    sy_free(count);
    sy_free(order);
    _progress_end(&pr);
}

sy_status terrain_procedural(int w, int h, float size_x, float size_z, float relief_m, uint64_t seed,
                             int threads, float *out01, sy_error *err)
{
    (void)err;
    _landscape L = {.w = w, .h = h, .size_x = size_x, .size_z = size_z, .out = out01};
    sy_rng rng;
    sy_rng_init(&rng, seed, 0x7e77a1full);
    _layer_init(&L.region, &rng);
    _layer_init(&L.warp_x, &rng);
    _layer_init(&L.warp_z, &rng);
    _layer_init(&L.hills, &rng);
    _layer_init(&L.ridges, &rng);
    _layer_init(&L.rivers, &rng);
    /* In slabs of rows, so the progress can be told between them. */
    _progress pr;
    _progress_begin(&pr, "landscape", w, h);
    const size_t slab = 256;
    for (L.row0 = 0; L.row0 < (size_t)h; L.row0 += slab) {
        size_t rows = (size_t)h - L.row0 < slab ? (size_t)h - L.row0 : slab;
        sy_parallel_for(rows, 8, threads, _landscape_rows, &L);
        _progress_at(&pr, (double)(L.row0 + rows) / h);
    }
    _progress_end(&pr);

    /* Stretch to 0..1 and bend the curve so low ground widens into valley
     * floors and the high ground rises into peaks. */
    size_t n = (size_t)w * (size_t)h;
    float lo = out01[0], hi = out01[0];
    for (size_t k = 1; k < n; k++) {
        lo = fminf(lo, out01[k]);
        hi = fmaxf(hi, out01[k]);
    }
    float inv = hi > lo ? 1.0f / (hi - lo) : 0.0f;
    float cell = fminf(size_x / (float)(w - 1), size_z / (float)(h - 1));
    float to_cells = relief_m / cell;
    _progress_begin(&pr, "shaping", w, h);
    for (size_t k = 0; k < n; k++) {
        if ((k & 0xfffff) == 0) _progress_at(&pr, (double)k / (double)n);
        out01[k] = powf((out01[k] - lo) * inv, 1.35f) * to_cells;
    }
    _progress_end(&pr);

    if (w >= 16 && h >= 16) _erode(out01, w, h, seed, (int)(n / 3), threads);

    lo = out01[0];
    hi = out01[0];
    for (size_t k = 1; k < n; k++) {
        lo = fminf(lo, out01[k]);
        hi = fmaxf(hi, out01[k]);
    }
    inv = hi > lo ? 1.0f / (hi - lo) : 0.0f;
    for (size_t k = 0; k < n; k++) out01[k] = (out01[k] - lo) * inv;
    return SY_OK;
}
