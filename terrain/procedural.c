#include "terrain_internal.h"

#include <math.h>
#include <string.h>

#include <stb_perlin.h>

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
    float size_x, size_z;
    float *out;
} _landscape;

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
    for (size_t j = begin; j < end; j++)
        for (int i = 0; i < L->w; i++)
            L->out[j * (size_t)L->w + (size_t)i] = _landscape_at(L, (float)i * dx, (float)j * dz);
}

sy_status terrain_procedural(int w, int h, float size_x, float size_z, uint64_t seed,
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
    sy_parallel_for((size_t)h, 8, threads, _landscape_rows, &L);

    /* Stretch to 0..1, then bend the curve so low ground widens into valley
     * floors and the high ground rises into peaks. */
    size_t n = (size_t)w * (size_t)h;
    float lo = out01[0], hi = out01[0];
    for (size_t k = 1; k < n; k++) {
        lo = fminf(lo, out01[k]);
        hi = fmaxf(hi, out01[k]);
    }
    float inv = hi > lo ? 1.0f / (hi - lo) : 0.0f;
    for (size_t k = 0; k < n; k++) out01[k] = powf((out01[k] - lo) * inv, 1.35f);
    return SY_OK;
}
