#include "terrain/terrain.h"

#include <math.h>

float terrain_sample(const terrain_heightfield *hf, int i, int j)
{
    i = i < 0 ? 0 : (i >= hf->width ? hf->width - 1 : i);
    j = j < 0 ? 0 : (j >= hf->height ? hf->height - 1 : j);
    return hf->h[(size_t)j * (size_t)hf->width + (size_t)i];
}

/* Grid cell and fractions of a world point, clamped to the terrain. */
static void _cell(const terrain_heightfield *hf, float x, float z, int *i, int *j, float *fx, float *fz)
{
    float u = x / hf->size_x * (float)(hf->width - 1);
    float v = z / hf->size_z * (float)(hf->height - 1);
    u = u > 0.0f ? (u < (float)(hf->width - 1) ? u : (float)(hf->width - 1)) : 0.0f;
    v = v > 0.0f ? (v < (float)(hf->height - 1) ? v : (float)(hf->height - 1)) : 0.0f;
    int ci = (int)u, cj = (int)v;
    ci = ci > hf->width - 2 ? hf->width - 2 : ci;
    cj = cj > hf->height - 2 ? hf->height - 2 : cj;
    *i = ci;
    *j = cj;
    *fx = u - (float)ci;
    *fz = v - (float)cj;
}

float terrain_height(const terrain_heightfield *hf, float x, float z)
{
    int i, j;
    float fx, fz;
    _cell(hf, x, z, &i, &j, &fx, &fz);
    const float *r0 = hf->h + (size_t)j * (size_t)hf->width + (size_t)i;
    const float *r1 = r0 + hf->width;
    float a = r0[0] + (r0[1] - r0[0]) * fx;
    float b = r1[0] + (r1[1] - r1[0]) * fx;
    return a + (b - a) * fz;
}

float terrain_height_tri(const terrain_heightfield *hf, float x, float z)
{
    int i, j;
    float fx, fz;
    _cell(hf, x, z, &i, &j, &fx, &fz);
    const float *r0 = hf->h + (size_t)j * (size_t)hf->width + (size_t)i;
    const float *r1 = r0 + hf->width;
    float h0 = r0[0], h1 = r0[1], h2 = r1[1], h3 = r1[0];
    if (fx + fz <= 1.0f) return h0 + fx * (h1 - h0) + fz * (h3 - h0);
    return h2 + (1.0f - fx) * (h3 - h2) + (1.0f - fz) * (h1 - h2);
}

/* Derivative along one grid axis at a node: central inside, second-order
 * one-sided at the borders (exact for quadratics like the central one). */
static float _deriv(const terrain_heightfield *hf, int i, int j, int di, int dj, int n, int k, float step)
{
    if (n == 2) return (terrain_sample(hf, i + di * (1 - k), j + dj * (1 - k)) -
                        terrain_sample(hf, i - di * k, j - dj * k)) / step;
    if (k == 0)
        return (-3.0f * terrain_sample(hf, i, j) + 4.0f * terrain_sample(hf, i + di, j + dj) -
                terrain_sample(hf, i + 2 * di, j + 2 * dj)) / (2.0f * step);
    if (k == n - 1)
        return (3.0f * terrain_sample(hf, i, j) - 4.0f * terrain_sample(hf, i - di, j - dj) +
                terrain_sample(hf, i - 2 * di, j - 2 * dj)) / (2.0f * step);
    return (terrain_sample(hf, i + di, j + dj) - terrain_sample(hf, i - di, j - dj)) / (2.0f * step);
}

static void _gradient(const terrain_heightfield *hf, float x, float z, float *gx, float *gz)
{
    int i, j;
    float fx, fz;
    _cell(hf, x, z, &i, &j, &fx, &fz);
    float dx = hf->size_x / (float)(hf->width - 1), dz = hf->size_z / (float)(hf->height - 1);
    float ax[4], az[4];
    for (int c = 0; c < 4; c++) {
        int ni = i + (c & 1), nj = j + (c >> 1);
        ax[c] = _deriv(hf, ni, nj, 1, 0, hf->width, ni, dx);
        az[c] = _deriv(hf, ni, nj, 0, 1, hf->height, nj, dz);
    }
    *gx = (ax[0] + (ax[1] - ax[0]) * fx) * (1.0f - fz) + (ax[2] + (ax[3] - ax[2]) * fx) * fz;
    *gz = (az[0] + (az[1] - az[0]) * fx) * (1.0f - fz) + (az[2] + (az[3] - az[2]) * fx) * fz;
}

void terrain_normal(const terrain_heightfield *hf, float x, float z, float out_n[3])
{
    float gx, gz;
    _gradient(hf, x, z, &gx, &gz);
    float inv = 1.0f / sqrtf(gx * gx + 1.0f + gz * gz);
    out_n[0] = -gx * inv;
    out_n[1] = inv;
    out_n[2] = -gz * inv;
}

float terrain_slope_deg(const terrain_heightfield *hf, float x, float z)
{
    float gx, gz;
    _gradient(hf, x, z, &gx, &gz);
    return atanf(sqrtf(gx * gx + gz * gz)) * (180.0f / 3.14159265358979f);
}
