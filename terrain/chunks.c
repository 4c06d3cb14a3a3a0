#include "terrain/terrain.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A chunk covers quads [i0, i1) x [j0, j1). At LOD l it keeps every 2^l-th
 * column and row counted from its own corner, plus its last column and row,
 * so chunks at the terrain's ragged east and south edges still close. */

static void _span(int c, int cq, int quads, int *a, int *b)
{
    *a = c * cq;
    *b = *a + cq < quads ? *a + cq : quads;
}

/* Coarse samples bracketing fine index k on a span starting at a0 and ending
 * at a1 with step s. */
static void _bracket(int k, int a0, int a1, int s, int *lo, int *hi, float *t)
{
    int l = a0 + ((k - a0) / s) * s;
    int h = l + s < a1 ? l + s : a1;
    *lo = l;
    *hi = h;
    *t = h > l ? (float)(k - l) / (float)(h - l) : 0.0f;
}

static float _lerp(float a, float b, float t) { return a + (b - a) * t; }

/* Height of the LOD surface (triangulated on its coarse grid) at a node. */
static float _lod_height(const terrain_heightfield *hf, int i, int j, int i0, int i1, int j0, int j1, int s)
{
    int ia, ib, ja, jb;
    float fx, fz;
    _bracket(i, i0, i1, s, &ia, &ib, &fx);
    _bracket(j, j0, j1, s, &ja, &jb, &fz);
    float h0 = terrain_sample(hf, ia, ja), h1 = terrain_sample(hf, ib, ja);
    float h2 = terrain_sample(hf, ib, jb), h3 = terrain_sample(hf, ia, jb);
    if (fx + fz <= 1.0f) return h0 + fx * (h1 - h0) + fz * (h3 - h0);
    return h2 + (1.0f - fx) * (h3 - h2) + (1.0f - fz) * (h1 - h2);
}

sy_status terrain_chunks_create(const terrain_heightfield *hf, int chunk_quads,
                                terrain_chunks *out, sy_error *err)
{
    memset(out, 0, sizeof *out);
    int qx = hf->width - 1, qz = hf->height - 1, longest = qx > qz ? qx : qz;
    int cq = chunk_quads;
    if (cq <= 0) {
        /* Small chunks fit their LOD to the relief more closely (a fifth
         * fewer triangles than 32 for the same pixel error on the default
         * terrain); past 128 a side, the per-chunk work of a frame grows. */
        cq = 16;
        while ((longest + cq - 1) / cq > 128) cq *= 2;
    }
    if (cq & (cq - 1) || cq < 1 || cq > 4096)
        return sy_fail(err, SY_ERR_INPUT, "terrain chunk size %d: must be a power of two up to 4096", cq);
    out->chunk_quads = cq;
    out->chunks_x = (qx + cq - 1) / cq;
    out->chunks_z = (qz + cq - 1) / cq;
    int lods = 1;
    while ((1 << (lods - 1)) < cq) lods++;
    out->lod_count = lods;
    size_t nc = (size_t)out->chunks_x * (size_t)out->chunks_z;
    out->error_m = sy_calloc(nc * (size_t)lods, sizeof(float));
    out->bounds = sy_calloc(nc * 2, sizeof(float));
    if (!out->error_m || !out->bounds) {
        terrain_chunks_free(out);
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory for terrain chunks");
    }
    for (int cz = 0; cz < out->chunks_z; cz++)
        for (int cx = 0; cx < out->chunks_x; cx++) {
            size_t c = (size_t)cz * (size_t)out->chunks_x + (size_t)cx;
            int i0, i1, j0, j1;
            _span(cx, cq, qx, &i0, &i1);
            _span(cz, cq, qz, &j0, &j1);
            float lo = INFINITY, hi = -INFINITY;
            for (int j = j0; j <= j1; j++)
                for (int i = i0; i <= i1; i++) {
                    float h = terrain_sample(hf, i, j);
                    lo = h < lo ? h : lo;
                    hi = h > hi ? h : hi;
                }
            out->bounds[2 * c] = lo;
            out->bounds[2 * c + 1] = hi;
            float *e = out->error_m + c * (size_t)lods;
            for (int l = 1; l < lods; l++) {
                float worst = e[l - 1];
                for (int j = j0; j <= j1; j++)
                    for (int i = i0; i <= i1; i++) {
                        float d = fabsf(terrain_sample(hf, i, j) - _lod_height(hf, i, j, i0, i1, j0, j1, 1 << l));
                        worst = d > worst ? d : worst;
                    }
                e[l] = worst;
            }
        }
    return SY_OK;
}

void terrain_chunks_free(terrain_chunks *c)
{
    if (!c) return;
    sy_free(c->error_m);
    sy_free(c->bounds);
    memset(c, 0, sizeof *c);
}

size_t terrain_chunk_vertex_bound(const terrain_chunks *c)
{
    return (size_t)(c->chunk_quads + 1) * (size_t)(c->chunk_quads + 1);
}

size_t terrain_chunk_index_bound(const terrain_chunks *c)
{
    return (size_t)c->chunk_quads * (size_t)c->chunk_quads * 6u;
}

/* The sample indices of a span at step s: a0, a0+s, ..., then a1. */
static int _samples(int a0, int a1, int s, int *out)
{
    int n = 0;
    for (int k = a0; k < a1; k += s) out[n++] = k;
    out[n++] = a1;
    return n;
}

size_t terrain_chunk_mesh(const terrain_heightfield *hf, const terrain_chunks *c, int cx, int cz,
                          int lod, const int neighbour_lod[4], float *out_xyz,
                          uint32_t *out_indices, size_t *out_vertex_count)
{
    int cq = c->chunk_quads, i0, i1, j0, j1;
    _span(cx, cq, hf->width - 1, &i0, &i1);
    _span(cz, cq, hf->height - 1, &j0, &j1);
    int s = 1 << lod;
    int cols[4097], rows[4097];
    int nx = _samples(i0, i1, s, cols), nz = _samples(j0, j1, s, rows);
    float dx = hf->size_x / (float)(hf->width - 1), dz = hf->size_z / (float)(hf->height - 1);
    int nb[4];
    for (int e = 0; e < 4; e++) nb[e] = neighbour_lod && neighbour_lod[e] > lod ? 1 << neighbour_lod[e] : 0;

    size_t v = 0;
    for (int b = 0; b < nz; b++)
        for (int a = 0; a < nx; a++) {
            int i = cols[a], j = rows[b];
            float y = terrain_sample(hf, i, j);
            int lo, hi;
            float t;
            /* On an edge shared with a coarser chunk, lie on its edge. */
            if (a == 0 && nb[TERRAIN_WEST]) {
                _bracket(j, j0, j1, nb[TERRAIN_WEST], &lo, &hi, &t);
                y = _lerp(terrain_sample(hf, i, lo), terrain_sample(hf, i, hi), t);
            } else if (a == nx - 1 && nb[TERRAIN_EAST]) {
                _bracket(j, j0, j1, nb[TERRAIN_EAST], &lo, &hi, &t);
                y = _lerp(terrain_sample(hf, i, lo), terrain_sample(hf, i, hi), t);
            } else if (b == 0 && nb[TERRAIN_NORTH]) {
                _bracket(i, i0, i1, nb[TERRAIN_NORTH], &lo, &hi, &t);
                y = _lerp(terrain_sample(hf, lo, j), terrain_sample(hf, hi, j), t);
            } else if (b == nz - 1 && nb[TERRAIN_SOUTH]) {
                _bracket(i, i0, i1, nb[TERRAIN_SOUTH], &lo, &hi, &t);
                y = _lerp(terrain_sample(hf, lo, j), terrain_sample(hf, hi, j), t);
            }
            out_xyz[3 * v + 0] = (float)i * dx;
            out_xyz[3 * v + 1] = y;
            out_xyz[3 * v + 2] = (float)j * dz;
            v++;
        }
    *out_vertex_count = v;

    size_t n = 0;
    for (int b = 0; b + 1 < nz; b++)
        for (int a = 0; a + 1 < nx; a++) {
            uint32_t v0 = (uint32_t)(b * nx + a), v1 = v0 + 1, v3 = v0 + (uint32_t)nx, v2 = v3 + 1;
            /* Split along (i+1, j)-(i, j+1), counter-clockwise from above. */
            out_indices[n++] = v0, out_indices[n++] = v3, out_indices[n++] = v1;
            out_indices[n++] = v2, out_indices[n++] = v1, out_indices[n++] = v3;
        }
    return n;
}

/* What an edge's stitching follows: the neighbour's LOD where it is
 * coarser, else nothing (-1, also past the terrain's border). */
static int _stitch(const int *lods, const terrain_chunks *c, int cx, int cz, int own)
{
    if (cx < 0 || cz < 0 || cx >= c->chunks_x || cz >= c->chunks_z) return -1;
    int n = lods[(size_t)cz * (size_t)c->chunks_x + (size_t)cx];
    return n > own ? n : -1;
}

size_t terrain_chunks_dirty(const terrain_chunks *c, const int *old_lods, const int *new_lods,
                            unsigned char *out_dirty)
{
    static const int step[4][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}}; /* west, east, north, south */
    size_t marked = 0;
    for (int cz = 0; cz < c->chunks_z; cz++)
        for (int cx = 0; cx < c->chunks_x; cx++) {
            size_t k = (size_t)cz * (size_t)c->chunks_x + (size_t)cx;
            int own = new_lods[k], dirty = !old_lods || old_lods[k] != own;
            for (int e = 0; e < 4 && !dirty; e++)
                dirty = _stitch(old_lods, c, cx + step[e][0], cz + step[e][1], own) !=
                        _stitch(new_lods, c, cx + step[e][0], cz + step[e][1], own);
            out_dirty[k] = (unsigned char)dirty;
            marked += (size_t)dirty;
        }
    return marked;
}

void terrain_chunks_select(const terrain_chunks *c, const terrain_heightfield *hf,
                           const float eye[3], float fov_y, float viewport_h, float pixel_error,
                           int *out_lods)
{
    float k = viewport_h / (2.0f * tanf(fov_y * 0.5f));
    float dx = hf->size_x / (float)(hf->width - 1), dz = hf->size_z / (float)(hf->height - 1);
    int cq = c->chunk_quads;
    for (int cz = 0; cz < c->chunks_z; cz++)
        for (int cx = 0; cx < c->chunks_x; cx++) {
            size_t ci = (size_t)cz * (size_t)c->chunks_x + (size_t)cx;
            int i0, i1, j0, j1;
            _span(cx, cq, hf->width - 1, &i0, &i1);
            _span(cz, cq, hf->height - 1, &j0, &j1);
            /* Distance from the eye to the chunk's box. */
            float bx = fmaxf(fmaxf((float)i0 * dx - eye[0], 0.0f), eye[0] - (float)i1 * dx);
            float bz = fmaxf(fmaxf((float)j0 * dz - eye[2], 0.0f), eye[2] - (float)j1 * dz);
            float by = fmaxf(fmaxf(c->bounds[2 * ci] - eye[1], 0.0f), eye[1] - c->bounds[2 * ci + 1]);
            float d = sqrtf(bx * bx + by * by + bz * bz);
            const float *e = c->error_m + ci * (size_t)c->lod_count;
            int lod = 0;
            while (lod + 1 < c->lod_count && e[lod + 1] * k <= pixel_error * d) lod++;
            out_lods[ci] = lod;
        }
}

/* ---- occlusion by nearer ground -------------------------------------------------- */

/* Seen from the eye, ground is a height profile along each bearing. A
 * point at horizontal distance r and height h appears at slope
 * (h - eye) / r; along one bearing, anything beyond a point of the ground
 * and under its slope is hidden, since the ray to it passes under that
 * point. So the horizon, per bearing, is the highest slope the ground
 * nearer than some distance reaches; chunks are taken by their nearest
 * distance, and a drawn chunk joins the horizon once the chunks being
 * tested all lie beyond its farthest point. Bearings are held in
 * buckets: a chunk is hidden when every bucket it touches is above its
 * highest slope, and raises only the buckets it covers whole. */

enum { _BEARINGS = 4096 };
#define _PI 3.14159265358979f

typedef struct {
    float r_min, r_max; /* horizontal distance from the eye to the footprint */
    float lo, hi;       /* bearings spanned, radians: 0 <= lo < 2 pi, lo <= hi < lo + pi */
    float top;          /* the highest slope of any point of the chunk's box */
    float floor;        /* a slope the chunk's ground reaches at every bearing it spans */
    size_t k;           /* which of the listed chunks */
    int done;
} _seen;

static int _by_near(const void *a, const void *b)
{
    const _seen *x = *(const _seen *const *)a, *y = *(const _seen *const *)b;
    return x->r_min < y->r_min ? -1 : x->r_min > y->r_min ? 1 : (x->k > y->k) - (x->k < y->k);
}

static int _by_far(const void *a, const void *b)
{
    const _seen *x = *(const _seen *const *)a, *y = *(const _seen *const *)b;
    return x->r_max < y->r_max ? -1 : x->r_max > y->r_max ? 1 : (x->k > y->k) - (x->k < y->k);
}

/* The slope (h - eye) / r over r in [r0, r1] at its largest (want_max) or
 * smallest: a height over the eye looks highest when near, one under it
 * when far. */
static float _slope(float dh, float r0, float r1, int want_max)
{
    float r = (dh >= 0.0f) == (want_max != 0) ? r0 : r1;
    return r > 0.0f ? dh / r : (dh >= 0.0f ? INFINITY : -INFINITY);
}

/* The box [x0, x1] x [y0, y1] x [z0, z1] seen from the eye. */
static void _measure_box(const float eye[3], float x0, float x1, float y0, float y1, float z0, float z1, _seen *s)
{
    float x[2] = {x0 - eye[0], x1 - eye[0]}, z[2] = {z0 - eye[2], z1 - eye[2]};
    float nx = fmaxf(fmaxf(x[0], 0.0f), -x[1]), nz = fmaxf(fmaxf(z[0], 0.0f), -z[1]);
    s->r_min = sqrtf(nx * nx + nz * nz);
    float fx = fmaxf(fabsf(x[0]), fabsf(x[1])), fz = fmaxf(fabsf(z[0]), fabsf(z[1]));
    s->r_max = sqrtf(fx * fx + fz * fz);
    s->top = _slope(y1 - eye[1], s->r_min, s->r_max, 1);
    s->floor = _slope(y0 - eye[1], s->r_min, s->r_max, 0);
    s->lo = 0.0f, s->hi = 2.0f * _PI;
    if (s->r_min <= 0.0f) return; /* the eye is over it: every bearing */
    float mid = atan2f(0.5f * (z[0] + z[1]), 0.5f * (x[0] + x[1])), lo = 0.0f, hi = 0.0f;
    for (int k = 0; k < 4; k++) {
        float d = atan2f(z[k >> 1], x[k & 1]) - mid;
        d = d > _PI ? d - 2.0f * _PI : d < -_PI ? d + 2.0f * _PI : d;
        lo = fminf(lo, d), hi = fmaxf(hi, d);
    }
    float a = fmodf(mid + lo + 4.0f * _PI, 2.0f * _PI);
    s->lo = a, s->hi = a + (hi - lo);
}

static void _measure(const terrain_chunks *c, const terrain_heightfield *hf, const float eye[3], size_t chunk,
                     _seen *s)
{
    int cq = c->chunk_quads, i0, i1, j0, j1;
    int cx = (int)(chunk % (size_t)c->chunks_x), cz = (int)(chunk / (size_t)c->chunks_x);
    _span(cx, cq, hf->width - 1, &i0, &i1);
    _span(cz, cq, hf->height - 1, &j0, &j1);
    float dx = hf->size_x / (float)(hf->width - 1), dz = hf->size_z / (float)(hf->height - 1);
    _measure_box(eye, (float)i0 * dx, (float)i1 * dx, c->bounds[2 * chunk], c->bounds[2 * chunk + 1], (float)j0 * dz,
                 (float)j1 * dz, s);
}

static const float _PER_BEARING = (float)_BEARINGS / (2.0f * _PI);

/* Raises the buckets that chunk o's span covers whole to its floor. */
static void _raise(float *horizon, const _seen *o)
{
    long b0 = (long)ceilf(o->lo * _PER_BEARING), b1 = (long)floorf(o->hi * _PER_BEARING) - 1;
    for (long b = b0; b <= b1; b++) {
        float *h = &horizon[b % _BEARINGS];
        *h = fmaxf(*h, o->floor);
    }
}

/* Whether s's highest slope is under the horizon at every bucket it
 * touches, with a margin against rounding in the slopes and bearings. */
static int _under(const float *horizon, const _seen *s)
{
    if (s->r_min <= 0.0f) return 0;
    long b0 = (long)floorf(s->lo * _PER_BEARING), b1 = (long)floorf(s->hi * _PER_BEARING);
    for (long b = b0; b <= b1; b++)
        if (!(s->top < horizon[b % _BEARINGS] - 1e-4f)) return 0;
    return 1;
}

/* Ring k of a horizon holds the chunks wholly nearer than _ring_m(k). */
enum { _RINGS = 24 };
static float _ring_m(int k) { return 48.0f * powf(1.25f, (float)k); }

struct terrain_horizon {
    float eye[3];
    int rings; /* 0: empty */
    float slope[_RINGS][_BEARINGS];
};

sy_status terrain_horizon_create(terrain_horizon **out, sy_error *err)
{
    *out = sy_calloc(1, sizeof **out);
    return *out ? SY_OK : sy_fail(err, SY_ERR_RUNTIME, "out of memory for the ground's horizon");
}

void terrain_horizon_destroy(terrain_horizon *h) { sy_free(h); }

int terrain_horizon_hides(const terrain_horizon *h, const float lo[3], const float hi[3])
{
    if (!h || !h->rings) return 0;
    _seen s;
    _measure_box(h->eye, lo[0], hi[0], lo[1], hi[1], lo[2], hi[2], &s);
    int k = -1;
    while (k + 1 < h->rings && _ring_m(k + 1) <= s.r_min) k++;
    return k >= 0 && _under(h->slope[k], &s);
}

/* The rings, once the chunks' fates are known: those drawn, farthest
 * point first, each ring taking the horizon as it stands before the
 * first chunk that reaches past it. */
static void _fill_rings(terrain_horizon *h, const float eye[3], _seen *const *far, size_t n, const unsigned char *hidden)
{
    memcpy(h->eye, eye, sizeof h->eye);
    float *now = h->slope[0];
    for (int b = 0; b < _BEARINGS; b++) now[b] = -INFINITY;
    int k = 0;
    for (size_t a = 0; a < n && k < _RINGS; a++) {
        for (; k < _RINGS && far[a]->r_max > _ring_m(k); k++)
            if (k + 1 < _RINGS) memcpy(h->slope[k + 1], h->slope[k], sizeof h->slope[k]);
        if (k >= _RINGS) break;
        if (!hidden[far[a]->k] && far[a]->r_min > 0.0f) _raise(h->slope[k], far[a]);
    }
    h->rings = k < _RINGS ? k + 1 : _RINGS;
}

size_t terrain_chunks_hidden(const terrain_chunks *c, const terrain_heightfield *hf, const float eye[3],
                             const size_t *chunks, size_t n, unsigned char *hidden, terrain_horizon *horizon)
{
    if (n) memset(hidden, 0, n);
    if (horizon) horizon->rings = 0;
    float dx = hf->size_x / (float)(hf->width - 1), dz = hf->size_z / (float)(hf->height - 1);
    float fi = eye[0] / dx, fj = eye[2] / dz;
    if (!(fi > 0.0f && fj > 0.0f && fi < (float)(hf->width - 1) && fj < (float)(hf->height - 1)) || n < 2) return 0;
    int i = (int)fi, j = (int)fj;
    float ground = fmaxf(fmaxf(terrain_sample(hf, i, j), terrain_sample(hf, i + 1, j)),
                         fmaxf(terrain_sample(hf, i, j + 1), terrain_sample(hf, i + 1, j + 1)));
    if (!(eye[1] > ground)) return 0;
    _seen *seen = sy_malloc(n * sizeof *seen);
    _seen **near = sy_malloc(2 * n * sizeof *near), **far = near ? near + n : NULL;
    float *line = sy_malloc(_BEARINGS * sizeof *line);
    size_t count = 0;
    if (seen && near && line) {
        for (size_t k = 0; k < n; k++) {
            _measure(c, hf, eye, chunks[k], &seen[k]);
            seen[k].k = k, seen[k].done = 0;
            near[k] = far[k] = &seen[k];
        }
        qsort(near, n, sizeof *near, _by_near);
        qsort(far, n, sizeof *far, _by_far);
        for (int b = 0; b < _BEARINGS; b++) line[b] = -INFINITY;
        size_t joined = 0;
        for (size_t a = 0; a < n; a++) {
            _seen *s = near[a];
            /* Chunks wholly nearer than this one's nearest point raise the horizon. */
            for (; joined < n && far[joined]->r_max <= s->r_min && far[joined]->done; joined++)
                if (!hidden[far[joined]->k] && far[joined]->r_min > 0.0f) _raise(line, far[joined]);
            s->done = 1;
            if (joined && _under(line, s)) hidden[s->k] = 1, count++;
        }
        if (horizon) _fill_rings(horizon, eye, far, n, hidden);
    }
    sy_free(seen);
    sy_free(near);
    sy_free(line);
    return count;
}
