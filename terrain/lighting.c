#include "terrain/terrain.h"

#include <math.h>

/* Both terms march across the heightfield from each output texel. Steps grow
 * with distance: near relief casts sharp detail, far relief only needs its
 * broad shape. */

typedef struct {
    const terrain_heightfield *hf;
    int w, h;
    float *out;
    float dir[3];
    size_t row0; /* the first row of the range handed out */
} _bake;

static float _step0(const terrain_heightfield *hf)
{
    float dx = hf->size_x / (float)(hf->width - 1), dz = hf->size_z / (float)(hf->height - 1);
    return fminf(dx, dz);
}

/* Soft shadow: the smallest clearance of the sun ray above the ground,
 * relative to distance, sets how much of the sun's disc is hidden. */
static float _sun_at(const terrain_heightfield *hf, float x, float z, const float d[3], float step0)
{
    float horiz = sqrtf(d[0] * d[0] + d[2] * d[2]);
    if (d[1] <= 0.0f) return 0.0f;
    if (horiz < 1e-4f) return 1.0f;
    float dx = d[0] / horiz, dz = d[2] / horiz, rise = d[1] / horiz;
    float h0 = terrain_height(hf, x, z) + 0.1f;
    float reach = (hf->h_max - h0) / rise;
    float vis = 1.0f, t = step0;
    while (t < reach) {
        float px = x + dx * t, pz = z + dz * t;
        if (px < 0 || pz < 0 || px > hf->size_x || pz > hf->size_z) break;
        float clearance = h0 + rise * t - terrain_height(hf, px, pz);
        vis = fminf(vis, clearance / (0.035f * t) + 0.5f);
        if (vis <= 0.0f) return 0.0f;
        t += step0 * (1.0f + 0.04f * t / step0);
    }
    vis = fminf(vis, 1.0f);
    return vis * vis * (3.0f - 2.0f * vis);
}

static void _sun_rows(size_t begin, size_t end, int thread, void *user)
{
    (void)thread;
    _bake *b = user;
    float step0 = _step0(b->hf);
    for (size_t j = b->row0 + begin; j < b->row0 + end; j++)
        for (int i = 0; i < b->w; i++) {
            float x = b->hf->size_x * ((float)i + 0.5f) / (float)b->w;
            float z = b->hf->size_z * ((float)j + 0.5f) / (float)b->h;
            b->out[j * (size_t)b->w + (size_t)i] = _sun_at(b->hf, x, z, b->dir, step0);
        }
}

void terrain_sun_visibility_rows(const terrain_heightfield *hf, const float sun_dir[3], int out_w, int out_h,
                                 int row0, int rows, float *out, int threads)
{
    if (row0 < 0) rows += row0, row0 = 0;
    if (rows > out_h - row0) rows = out_h - row0;
    if (rows <= 0) return;
    _bake b = {hf, out_w, out_h, out, {sun_dir[0], sun_dir[1], sun_dir[2]}, (size_t)row0};
    sy_parallel_for((size_t)rows, 4, threads, _sun_rows, &b);
}

void terrain_sun_visibility(const terrain_heightfield *hf, const float sun_dir[3], int out_w,
                            int out_h, float *out, int threads)
{
    terrain_sun_visibility_rows(hf, sun_dir, out_w, out_h, 0, out_h, out, threads);
}

/* Sky visibility from the horizon in eight directions within a radius of a
 * few hundred metres: the mean of 1 - sin(horizon angle). */
static void _sky_rows(size_t begin, size_t end, int thread, void *user)
{
    (void)thread;
    _bake *b = user;
    const terrain_heightfield *hf = b->hf;
    float step0 = _step0(hf), radius = fmaxf(40.0f * step0, 200.0f);
    for (size_t j = begin; j < end; j++)
        for (int i = 0; i < b->w; i++) {
            float x = hf->size_x * ((float)i + 0.5f) / (float)b->w;
            float z = hf->size_z * ((float)j + 0.5f) / (float)b->h;
            float h0 = terrain_height(hf, x, z), open = 0.0f;
            for (int a = 0; a < 8; a++) {
                float ang = (float)a * 0.785398f + 0.3f, dx = cosf(ang), dz = sinf(ang);
                float best = 0.0f; /* tangent of the horizon angle */
                for (float t = step0; t < radius; t += step0 * (1.0f + 0.15f * t / step0)) {
                    float tan_h = (terrain_height(hf, x + dx * t, z + dz * t) - h0) / t;
                    best = fmaxf(best, tan_h);
                }
                open += 1.0f - best / sqrtf(1.0f + best * best);
            }
            b->out[j * (size_t)b->w + (size_t)i] = open / 8.0f;
        }
}

void terrain_sky_visibility(const terrain_heightfield *hf, int out_w, int out_h, float *out, int threads)
{
    _bake b = {hf, out_w, out_h, out, {0, 1, 0}, 0};
    sy_parallel_for((size_t)out_h, 4, threads, _sky_rows, &b);
}
