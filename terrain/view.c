#include "terrain/terrain.h"

#include <math.h>

#define _PI 3.14159265358979f

typedef struct {
    float visible_m; /* length of ground along the ray that the eye sees */
    float horizon;   /* highest elevation angle of the ground along it */
} _sight;

/* Steps per extent of the terrain, and the most a ray takes: enough to
 * cross the diagonal from any point, whatever the terrain's size (a step
 * too small to move a float must not make the walk endless). */
#define _STEPS 400
#define _MAX_STEPS (_STEPS * 3 / 2)

/* Walks a horizontal ray from the eye, keeping the running horizon: a ground
 * point is seen when it rises above every point before it. */
static _sight _look(const terrain_heightfield *hf, const float eye[3], float yaw, float step)
{
    float dirx = sinf(yaw), dirz = -cosf(yaw);
    _sight s = {0.0f, -_PI / 2};
    /* The steepest rise so far, as a slope: its angle only at the end. */
    float rise = -INFINITY, d = step;
    for (int k = 0; k < _MAX_STEPS; k++, d += step) {
        float x = eye[0] + dirx * d, z = eye[2] + dirz * d;
        if (!(x >= 0 && z >= 0 && x <= hf->size_x && z <= hf->size_z)) break; /* off it, or not a number */
        float slope = (terrain_height(hf, x, z) - eye[1]) / d;
        if (slope >= rise) {
            s.visible_m += step;
            rise = slope;
        }
    }
    if (rise > -INFINITY) s.horizon = atanf(rise);
    return s;
}

void terrain_suggest_view(const terrain_heightfield *hf, terrain_view *out)
{
    const int regions = 8, yaws = 36;
    float relief = hf->h_max - hf->h_min;
    float extent = fmaxf(hf->size_x, hf->size_z);
    float lift = fmaxf(2.0f, 0.04f * relief);
    float step = extent / (float)_STEPS;
    float best = -1.0f;
    *out = (terrain_view){{hf->size_x * 0.5f, hf->h_max + lift, hf->size_z * 0.5f}, 0.0f, -10.0f};
    for (int rz = 0; rz < regions; rz++)
        for (int rx = 0; rx < regions; rx++) {
            /* The highest sample of each region away from the border. */
            float x0 = hf->size_x * (0.08f + 0.84f * (float)rx / (float)regions);
            float z0 = hf->size_z * (0.08f + 0.84f * (float)rz / (float)regions);
            float w = 0.84f * hf->size_x / (float)regions, l = 0.84f * hf->size_z / (float)regions;
            float eye[3] = {x0, -INFINITY, z0};
            for (int sz = 0; sz < 8; sz++)
                for (int sx = 0; sx < 8; sx++) {
                    float x = x0 + w * ((float)sx + 0.5f) / 8.0f, z = z0 + l * ((float)sz + 0.5f) / 8.0f;
                    float h = terrain_height(hf, x, z);
                    if (h > eye[1]) eye[0] = x, eye[1] = h, eye[2] = z;
                }
            eye[1] += lift;
            /* Prefer high ground: the score is the seen length in a 50-degree
             * cone, lifted by how high the point stands. */
            float height01 = relief > 0 ? (eye[1] - lift - hf->h_min) / relief : 0.0f;
            for (int y = 0; y < yaws; y++) {
                float yaw = 2.0f * _PI * (float)y / (float)yaws;
                float seen = 0.0f;
                for (int r = -2; r <= 2; r++) seen += _look(hf, eye, yaw + (float)r * 0.22f, step).visible_m;
                float score = seen * (0.6f + 0.4f * height01);
                if (score > best) {
                    best = score;
                    _sight c = _look(hf, eye, yaw, step);
                    out->eye[0] = eye[0], out->eye[1] = eye[1], out->eye[2] = eye[2];
                    out->yaw_deg = yaw * 180.0f / _PI;
                    /* Put the horizon a fifth of a 50-degree view above centre. */
                    float pitch = c.horizon * 180.0f / _PI - 10.0f;
                    out->pitch_deg = fmaxf(-45.0f, fminf(10.0f, pitch));
                }
            }
        }
}
