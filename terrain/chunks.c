#include "terrain/terrain.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A chunk covers quads [i0, i1) x [j0, j1). LOD 0 is its full grid (with
 * a middle vertex in the quads LOD 1 cuts the other way, so it can morph
 * into LOD 1). A
 * square chunk (chunk_quads a side) at LOD l >= 1 is a right-triangle
 * bisection of that grid (a right-triangulated irregular network): each
 * triangle is split at the middle of its long edge only where the
 * samples under it depart from it by more than the level's tolerance,
 * so a wood's gullies keep their samples and the smooth ground between
 * them takes big triangles. A chunk at the terrain's ragged east or
 * south edge keeps its full grid at every LOD.
 *
 * Neighbours meet without cracks: along a shared edge each side's
 * bisection keeps an ancestor-closed set of the edge's samples (a sample
 * on the edge is kept only with the ones its long edge ends at), so the
 * samples both keep are a polyline both can lie on; each moves the edge
 * samples only it keeps onto that polyline.
 *
 * No chunk pops when its LOD changes: as its allowed error nears the next
 * level's, its vertices move onto the next level's surface (the edge's
 * vertices onto the polylines the next levels of both sides keep), so it
 * switches to a mesh that looks the same. LOD l's triangles lie inside
 * LOD l + 1's, which makes the morphed surface exactly the next one. */

static void _span(int c, int cq, int quads, int *a, int *b)
{
    *a = c * cq;
    *b = *a + cq < quads ? *a + cq : quads;
}

static float _lerp(float a, float b, float t) { return a + (b - a) * t; }

/* The tolerance of LOD l >= 1, in metres: an eighth of the sample
 * spacing at LOD 1, doubling with each level. */
static float _tolerance(const terrain_heightfield *hf, int l)
{
    float dx = hf->size_x / (float)(hf->width - 1), dz = hf->size_z / (float)(hf->height - 1);
    return fmaxf(dx, dz) * ldexpf(1.0f, l - 4);
}

static int _square(const terrain_heightfield *hf, int cq, int cx, int cz)
{
    return (cx + 1) * cq <= hf->width - 1 && (cz + 1) * cq <= hf->height - 1;
}

/* ---- the bisection of one square chunk ----------------------------------------- */

/* Triangle `id` of the bisection hierarchy of an n x n grid (t = n - 1
 * quads a side): ids 2 and 3 are the two halves of the square, and the
 * children of id are 2 id (the half at a) and 2 id + 1 (the half at b).
 * a and b end its long edge, c is its right angle; x across, z down. */
static void _tri(int t, unsigned id, int a[2], int b[2], int c[2])
{
    int bit = -1;
    for (unsigned k = id; k > 1; k >>= 1) bit++;
    if ((id >> bit) & 1) a[0] = 0, a[1] = 0, b[0] = t, b[1] = t, c[0] = t, c[1] = 0;
    else a[0] = t, a[1] = t, b[0] = 0, b[1] = 0, c[0] = 0, c[1] = t;
    while (bit-- > 0) {
        int m[2] = {(a[0] + b[0]) / 2, (a[1] + b[1]) / 2};
        if ((id >> bit) & 1) a[0] = b[0], a[1] = b[1], b[0] = c[0], b[1] = c[1]; /* child 2 id + 1: b's half */
        else b[0] = a[0], b[1] = a[1], a[0] = c[0], a[1] = c[1];                /* child 2 id: a's half */
        c[0] = m[0], c[1] = m[1];
    }
}

/* Per sample of the chunk's n x n grid (heights h), how far the surface
 * moves when the triangles split there are left whole: the sample's own
 * distance from its long edge's midpoint, and that of every sample under
 * it. A sample is kept at tolerance tau exactly when its value exceeds
 * tau, which keeps the ones its triangle's split depends on. */
static void _errors(int n, const float *h, float *err)
{
    int t = n - 1;
    size_t cells = (size_t)n * (size_t)n;
    for (size_t k = 0; k < cells; k++) err[k] = 0.0f;
    if (t < 2) return;
    /* Every triangle whose long edge has a sample at its middle, smallest
     * first: 2 t^2 - 2 of them, the last t^2 without such children. */
    unsigned count = 2u * (unsigned)t * (unsigned)t - 2u, parents = count - (unsigned)t * (unsigned)t;
    for (unsigned i = count; i-- > 0;) {
        int a[2], b[2], c[2];
        _tri(t, i + 2, a, b, c);
        int mx = (a[0] + b[0]) / 2, mz = (a[1] + b[1]) / 2;
        size_t m = (size_t)mz * (size_t)n + (size_t)mx;
        float e = fabsf(0.5f * (h[(size_t)a[1] * (size_t)n + (size_t)a[0]] + h[(size_t)b[1] * (size_t)n + (size_t)b[0]]) - h[m]);
        if (e > err[m]) err[m] = e;
        if (i < parents) {
            size_t l = (size_t)((a[1] + c[1]) / 2) * (size_t)n + (size_t)((a[0] + c[0]) / 2);
            size_t r = (size_t)((b[1] + c[1]) / 2) * (size_t)n + (size_t)((b[0] + c[0]) / 2);
            if (err[l] > err[m]) err[m] = err[l];
            if (err[r] > err[m]) err[m] = err[r];
        }
    }
}

/* A square chunk's samples, n x n from (i0, j0). */
static void _gather(const terrain_heightfield *hf, int i0, int j0, int n, float *h)
{
    for (int z = 0; z < n; z++)
        for (int x = 0; x < n; x++) h[(size_t)z * (size_t)n + (size_t)x] = terrain_sample(hf, i0 + x, j0 + z);
}

/* The triangles of the bisection at `lod` (a triangle is split where the
 * sample at its long edge's middle is kept at that LOD), each
 * counter-clockwise from above. With `map` (n x n, all -1) they go out as
 * indices into the vertices they use, numbered in first use (vert[k]
 * their grid index); with `h`, the worst height of a sample off them is
 * kept in `worst`. */
typedef struct _cut {
    int n, lod;
    const unsigned char *keep; /* per sample: the coarsest LOD that keeps it */
    const float *h;
    float worst;
    int *map, *vert;
    uint32_t *idx;
    size_t ni, nv, tris;
} _cut;

static uint32_t _use(_cut *e, int x, int z)
{
    size_t g = (size_t)z * (size_t)e->n + (size_t)x;
    if (e->map[g] < 0) e->vert[e->nv] = (int)g, e->map[g] = (int)e->nv++;
    return (uint32_t)e->map[g];
}

/* Twice the signed area of the triangle of grid points (px[k], pz[k]). */
static int _doubled_area(const int px[3], const int pz[3])
{
    return (pz[1] - pz[2]) * (px[0] - px[2]) + (px[2] - px[1]) * (pz[0] - pz[2]);
}

/* Whether grid point (x, z) lies in that triangle (den its doubled area),
 * with its corners' weights w over den. */
static int _inside(const int px[3], const int pz[3], int den, int x, int z, int w[3])
{
    w[0] = (pz[1] - pz[2]) * (x - px[2]) + (px[2] - px[1]) * (z - pz[2]);
    w[1] = (pz[2] - pz[0]) * (x - px[2]) + (px[0] - px[2]) * (z - pz[2]);
    w[2] = den - w[0] - w[1];
    return !((den > 0 && (w[0] < 0 || w[1] < 0 || w[2] < 0)) || (den < 0 && (w[0] > 0 || w[1] > 0 || w[2] > 0)));
}

/* The worst height off triangle (a, b, c) of the samples inside it. */
static void _worst_off(_cut *e, const int a[2], const int b[2], const int c[2])
{
    const int px[3] = {a[0], b[0], c[0]}, pz[3] = {a[1], b[1], c[1]};
    int x0 = a[0] < b[0] ? a[0] : b[0], x1 = a[0] > b[0] ? a[0] : b[0];
    int z0 = a[1] < b[1] ? a[1] : b[1], z1 = a[1] > b[1] ? a[1] : b[1];
    x0 = c[0] < x0 ? c[0] : x0, x1 = c[0] > x1 ? c[0] : x1;
    z0 = c[1] < z0 ? c[1] : z0, z1 = c[1] > z1 ? c[1] : z1;
    int n = e->n, den = _doubled_area(px, pz), w[3];
    float ha = e->h[a[1] * n + a[0]], hb = e->h[b[1] * n + b[0]], hc = e->h[c[1] * n + c[0]];
    for (int z = z0; z <= z1; z++)
        for (int x = x0; x <= x1; x++) {
            if (!_inside(px, pz, den, x, z, w)) continue;
            float y = ((float)w[0] * ha + (float)w[1] * hb + (float)w[2] * hc) / (float)den;
            float d = fabsf(y - e->h[z * n + x]);
            if (d > e->worst) e->worst = d;
        }
}

static void _split(_cut *e, const int a[2], const int b[2], const int c[2])
{
    int m[2] = {(a[0] + b[0]) / 2, (a[1] + b[1]) / 2};
    if (abs(a[0] - c[0]) + abs(a[1] - c[1]) > 1 && e->keep[m[1] * e->n + m[0]] >= e->lod) {
        _split(e, c, a, m);
        _split(e, b, c, m);
        return;
    }
    e->tris++;
    /* A triangle of unit legs holds no sample but its corners. */
    if (e->h && abs(a[0] - c[0]) + abs(a[1] - c[1]) > 1) _worst_off(e, a, b, c);
    if (!e->map) return;
    /* Counter-clockwise from above (x east, z south, y up). */
    const int *p = b, *q = c;
    if ((b[1] - a[1]) * (c[0] - a[0]) - (b[0] - a[0]) * (c[1] - a[1]) < 0) p = c, q = b;
    e->idx[e->ni++] = _use(e, a[0], a[1]);
    e->idx[e->ni++] = _use(e, p[0], p[1]);
    e->idx[e->ni++] = _use(e, q[0], q[1]);
}

static void _cut_all(_cut *e)
{
    int t = e->n - 1;
    int a[2] = {0, 0}, b[2] = {t, t}, c[2] = {t, 0}, d[2] = {0, t};
    _split(e, a, b, c);
    _split(e, b, a, d);
}

/* Marks in back (cq x cq, cq = n - 1) the quads LOD 1 of a square chunk
 * (its samples' keep levels) cuts along the diagonal from (i, j) to
 * (i+1, j+1), the other way than the terrain splits them, and returns how
 * many. map, vert and idx are scratch of n x n, n x n and the index
 * bound. */
static size_t _back_quads(int n, const unsigned char *keep, int *map, int *vert, uint32_t *idx, unsigned char *back)
{
    int cq = n - 1;
    size_t cells = (size_t)n * (size_t)n, marked = 0;
    memset(back, 0, (size_t)cq * (size_t)cq);
    for (size_t g = 0; g < cells; g++) map[g] = -1;
    _cut cut = {.n = n, .lod = 1, .keep = keep, .map = map, .vert = vert, .idx = idx};
    _cut_all(&cut);
    for (size_t t = 0; t < cut.ni; t += 3)
        for (int q = 0; q < 3; q++) {
            int a = vert[idx[t + (size_t)q]], b = vert[idx[t + (size_t)(q + 1) % 3]];
            int ax = a % n, az = a / n, bx = b % n, bz = b / n;
            if (abs(bx - ax) != abs(bz - az) || (bx - ax) * (bz - az) <= 0) continue;
            int x0 = ax < bx ? ax : bx, z0 = ax < bx ? az : bz;
            for (int d = 0; d < abs(bx - ax); d++) {
                unsigned char *m = &back[(size_t)(z0 + d) * (size_t)cq + (size_t)(x0 + d)];
                marked += !*m;
                *m = 1;
            }
        }
    return marked;
}

typedef struct _create {
    const terrain_heightfield *hf;
    terrain_chunks *c;
    float **scratch; /* per thread: a chunk's heights and errors */
    float tolerance[TERRAIN_LODS];
} _create;

/* Bounds, and per LOD the worst error and the triangle count, of the
 * chunks [begin, end). */
static void _create_chunks(size_t begin, size_t end, int thread, void *user)
{
    const _create *cr = user;
    const terrain_heightfield *hf = cr->hf;
    terrain_chunks *c = cr->c;
    int cq = c->chunk_quads, n = cq + 1, lods = c->lod_count;
    size_t cells = (size_t)n * (size_t)n;
    float *h = cr->scratch[thread], *err = h + cells;
    /* For LOD 0's count: scratch of LOD 1's cut (map, vert, indices) and
     * the quads it cuts the other way. */
    int *map = lods > 1 ? sy_malloc(cells * 2 * sizeof(int)) : NULL;
    uint32_t *idx = map ? sy_malloc((size_t)cq * (size_t)cq * 6 * sizeof(uint32_t)) : NULL;
    unsigned char *back = idx ? sy_malloc((size_t)cq * (size_t)cq) : NULL;
    for (size_t k = begin; k < end; k++) {
        int cx = (int)(k % (size_t)c->chunks_x), cz = (int)(k / (size_t)c->chunks_x);
        int i0, i1, j0, j1;
        _span(cx, cq, hf->width - 1, &i0, &i1);
        _span(cz, cq, hf->height - 1, &j0, &j1);
        /* A square chunk's samples are read once, into h, for its bounds
         * and its bisection alike. */
        int square = _square(hf, cq, cx, cz);
        if (square) _gather(hf, i0, j0, n, h);
        float lo = INFINITY, hi = -INFINITY;
        for (int j = j0; j <= j1; j++)
            for (int i = i0; i <= i1; i++) {
                float y = square ? h[(size_t)(j - j0) * (size_t)n + (size_t)(i - i0)] : terrain_sample(hf, i, j);
                lo = y < lo ? y : lo;
                hi = y > hi ? y : hi;
            }
        c->bounds[2 * k] = lo;
        c->bounds[2 * k + 1] = hi;
        float *e = c->error_m + k * (size_t)lods;
        uint32_t *tris = c->triangles + k * (size_t)lods;
        uint32_t grid = 2u * (uint32_t)(i1 - i0) * (uint32_t)(j1 - j0);
        for (int l = 0; l < lods; l++) e[l] = 0.0f, tris[l] = grid;
        if (!square) continue;
        _errors(n, h, err);
        unsigned char *keep = c->keep + k * cells;
        int last[TERRAIN_LODS] = {0}; /* how many samples each LOD keeps last */
        for (size_t g = 0; g < cells; g++) {
            int l = 0;
            while (l + 1 < lods && err[g] > cr->tolerance[l + 1]) l++;
            keep[g] = (unsigned char)l;
            last[l]++;
        }
        /* LOD 0 takes four triangles for each quad LOD 1 cuts the other
         * way than the terrain (terrain_chunk_mesh). */
        if (back) tris[0] = grid + 2u * (uint32_t)_back_quads(n, keep, map, map + cells, idx, back);
        else if (lods > 1) tris[0] = 2u * grid; /* at most, should the count be out of reach */
        for (int l = 1; l < lods; l++) {
            /* No sample LOD l - 1 was the last to keep: the same mesh. */
            if (!last[l - 1] && l > 1) {
                e[l] = e[l - 1], tris[l] = tris[l - 1];
                continue;
            }
            _cut cut = {.n = n, .lod = l, .keep = keep, .h = h};
            _cut_all(&cut);
            e[l] = fmaxf(cut.worst, e[l - 1]);
            tris[l] = (uint32_t)cut.tris;
        }
    }
    sy_free(map);
    sy_free(idx);
    sy_free(back);
}

sy_status terrain_chunks_create(const terrain_heightfield *hf, int chunk_quads,
                                terrain_chunks *out, sy_error *err)
{
    memset(out, 0, sizeof *out);
    int qx = hf->width - 1, qz = hf->height - 1, longest = qx > qz ? qx : qz;
    int cq = chunk_quads;
    if (cq <= 0) {
        /* Small chunks fit their LOD to the relief more closely; past 128
         * a side, the per-chunk work of a frame grows. */
        cq = 16;
        while ((longest + cq - 1) / cq > 128) cq *= 2;
    }
    if (cq & (cq - 1) || cq < 1 || cq > 4096)
        return sy_fail(err, SY_ERR_INPUT, "terrain chunk size %d: must be a power of two up to 4096", cq);
    out->chunk_quads = cq;
    out->chunks_x = (qx + cq - 1) / cq;
    out->chunks_z = (qz + cq - 1) / cq;
    out->lod_count = TERRAIN_LODS;
    size_t nc = (size_t)out->chunks_x * (size_t)out->chunks_z;
    out->error_m = sy_calloc(nc * (size_t)TERRAIN_LODS, sizeof(float));
    out->triangles = sy_calloc(nc * (size_t)TERRAIN_LODS, sizeof(uint32_t));
    out->bounds = sy_calloc(nc * 2, sizeof(float));
    out->keep = sy_calloc(nc * (size_t)(cq + 1) * (size_t)(cq + 1), 1);
    int threads = sy_cpu_count();
    threads = threads < 1 ? 1 : threads;
    float **scratch = sy_calloc((size_t)threads, sizeof *scratch);
    int ok = out->error_m && out->triangles && out->bounds && out->keep && scratch;
    for (int t = 0; ok && t < threads; t++)
        ok = (scratch[t] = sy_malloc((size_t)(cq + 1) * (size_t)(cq + 1) * 2 * sizeof(float))) != NULL;
    if (ok) {
        _create cr = {hf, out, scratch, {0}};
        for (int l = 1; l < TERRAIN_LODS; l++) cr.tolerance[l] = _tolerance(hf, l);
        sy_parallel_for(nc, 16, threads, _create_chunks, &cr);
    }
    for (int t = 0; scratch && t < threads; t++) sy_free(scratch[t]);
    sy_free(scratch);
    if (!ok) {
        terrain_chunks_free(out);
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory for terrain chunks");
    }
    return SY_OK;
}

void terrain_chunks_free(terrain_chunks *c)
{
    if (!c) return;
    sy_free(c->error_m);
    sy_free(c->triangles);
    sy_free(c->keep);
    sy_free(c->bounds);
    memset(c, 0, sizeof *c);
}

size_t terrain_chunk_vertex_bound(const terrain_chunks *c)
{
    return (size_t)(c->chunk_quads + 1) * (size_t)(c->chunk_quads + 1) + (size_t)c->chunk_quads * (size_t)c->chunk_quads;
}

size_t terrain_chunk_index_bound(const terrain_chunks *c)
{
    return (size_t)c->chunk_quads * (size_t)c->chunk_quads * 12u;
}

size_t terrain_chunk_level_triangles(const terrain_chunks *c, int lod)
{
    size_t nc = (size_t)c->chunks_x * (size_t)c->chunks_z, most = 0;
    for (size_t k = 0; k < nc; k++) {
        size_t t = c->triangles[k * (size_t)c->lod_count + (size_t)lod];
        most = t > most ? t : most;
    }
    return most;
}

/* Whether the sample at position p along edge `edge` of chunk (cx, cz),
 * at `lod`, is one of its mesh's vertices. */
static int _keeps(const terrain_heightfield *hf, const terrain_chunks *c, int cx, int cz, int lod, int edge, int p)
{
    int cq = c->chunk_quads, n = cq + 1;
    if (lod == 0 || !_square(hf, cq, cx, cz) || p == 0 || p == cq) return 1;
    int x = edge == TERRAIN_WEST ? 0 : edge == TERRAIN_EAST ? cq : p;
    int z = edge == TERRAIN_NORTH ? 0 : edge == TERRAIN_SOUTH ? cq : p;
    size_t k = (size_t)cz * (size_t)c->chunks_x + (size_t)cx;
    return c->keep[k * (size_t)n * (size_t)n + (size_t)z * (size_t)n + (size_t)x] >= lod;
}

size_t terrain_chunk_mesh(const terrain_heightfield *hf, const terrain_chunks *c, int cx, int cz,
                          int lod, const int neighbour_lod[4], float *out_xyz,
                          uint32_t *out_indices, size_t *out_vertex_count)
{
    int cq = c->chunk_quads, i0, i1, j0, j1;
    _span(cx, cq, hf->width - 1, &i0, &i1);
    _span(cz, cq, hf->height - 1, &j0, &j1);
    int qx = i1 - i0, qz = j1 - j0, nx = qx + 1;
    float dx = hf->size_x / (float)(hf->width - 1), dz = hf->size_z / (float)(hf->height - 1);
    int square = _square(hf, cq, cx, cz), n = cq + 1;
    size_t cells = (size_t)n * (size_t)n;
    /* Scratch: the vertex map and the vertices' grid indices. */
    int *map = sy_malloc(cells * 3 * sizeof(int)), *vert = map ? map + cells : NULL; /* vert: samples, then middles */
    *out_vertex_count = 0;
    if (!map) return 0;
    size_t ni = 0, nv = 0;
    if (lod == 0 || !square) {
        /* The full grid split from (i+1, j) to (i, j+1), the terrain's own
         * surface; but in a square chunk a quad that LOD 1 cuts the other
         * way is four triangles about its middle, which lies on the
         * terrain's split and moves onto LOD 1 as the corners do, so LOD 0
         * morphs into LOD 1 exactly. The middles follow the samples, their
         * quads in vert too. */
        size_t k = (size_t)cz * (size_t)c->chunks_x + (size_t)cx;
        unsigned char *back = square ? sy_malloc((size_t)cq * (size_t)cq) : NULL;
        if (back) _back_quads(n, c->keep + k * cells, map, vert, out_indices, back);
        for (int z = 0; z <= qz; z++)
            for (int x = 0; x <= qx; x++) map[z * nx + x] = z * nx + x, vert[nv++] = z * nx + x;
        for (int z = 0; z < qz; z++)
            for (int x = 0; x < qx; x++) {
                uint32_t v0 = (uint32_t)(z * nx + x), v1 = v0 + 1, v3 = v0 + (uint32_t)nx, v2 = v3 + 1;
                if (!back || !back[(size_t)z * (size_t)cq + (size_t)x]) {
                    out_indices[ni++] = v0, out_indices[ni++] = v3, out_indices[ni++] = v1;
                    out_indices[ni++] = v2, out_indices[ni++] = v1, out_indices[ni++] = v3;
                    continue;
                }
                uint32_t m = (uint32_t)nv;
                vert[nv++] = z * cq + x;
                out_indices[ni++] = v0, out_indices[ni++] = v3, out_indices[ni++] = m;
                out_indices[ni++] = v3, out_indices[ni++] = v2, out_indices[ni++] = m;
                out_indices[ni++] = v2, out_indices[ni++] = v1, out_indices[ni++] = m;
                out_indices[ni++] = v1, out_indices[ni++] = v0, out_indices[ni++] = m;
            }
        sy_free(back);
    } else {
        for (size_t g = 0; g < cells; g++) map[g] = -1;
        size_t k = (size_t)cz * (size_t)c->chunks_x + (size_t)cx;
        _cut cut = {.n = n, .lod = lod, .keep = c->keep + k * cells, .map = map, .vert = vert, .idx = out_indices};
        _cut_all(&cut);
        ni = cut.ni, nv = cut.nv;
    }
    size_t samples = lod == 0 || !square ? (size_t)nx * (size_t)(qz + 1) : nv;
    for (size_t v = 0; v < samples; v++) {
        int x = vert[v] % nx, z = vert[v] / nx;
        out_xyz[3 * v + 0] = (float)(i0 + x) * dx;
        out_xyz[3 * v + 1] = terrain_sample(hf, i0 + x, j0 + z);
        out_xyz[3 * v + 2] = (float)(j0 + z) * dz;
    }
    for (size_t v = samples; v < nv; v++) {
        int x = vert[v] % cq, z = vert[v] / cq;
        out_xyz[3 * v + 0] = ((float)(i0 + x) + 0.5f) * dx;
        out_xyz[3 * v + 1] = 0.5f * (terrain_sample(hf, i0 + x + 1, j0 + z) + terrain_sample(hf, i0 + x, j0 + z + 1));
        out_xyz[3 * v + 2] = ((float)(j0 + z) + 0.5f) * dz;
    }
    /* Along each edge, the samples only this side keeps go onto the
     * polyline of those both keep. */
    static const int step[4][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}};
    static const int across[4] = {TERRAIN_EAST, TERRAIN_WEST, TERRAIN_SOUTH, TERRAIN_NORTH};
    for (int e = 0; e < 4 && neighbour_lod; e++) {
        int ncx = cx + step[e][0], ncz = cz + step[e][1], nl = neighbour_lod[e];
        if (nl < 0 || ncx < 0 || ncz < 0 || ncx >= c->chunks_x || ncz >= c->chunks_z) continue;
        int len = e < 2 ? qz : qx, prev = 0;
        for (int p = 1; p <= len; p++) {
            int both = _keeps(hf, c, cx, cz, lod, e, p) && _keeps(hf, c, ncx, ncz, nl, across[e], p);
            if (!both) continue;
            /* Samples prev+1 .. p-1 this side keeps lie on prev..p. */
            for (int q = prev + 1; q < p; q++) {
                int x = e == TERRAIN_WEST ? 0 : e == TERRAIN_EAST ? qx : q;
                int z = e == TERRAIN_NORTH ? 0 : e == TERRAIN_SOUTH ? qz : q;
                int g = z * nx + x;
                if (map[g] < 0) continue;
                int xa = e < 2 ? x : prev, za = e < 2 ? prev : z, xb = e < 2 ? x : p, zb = e < 2 ? p : z;
                out_xyz[3 * (size_t)map[g] + 1] =
                    _lerp(terrain_sample(hf, i0 + xa, j0 + za), terrain_sample(hf, i0 + xb, j0 + zb),
                          (float)(q - prev) / (float)(p - prev));
            }
            prev = p;
        }
    }
    sy_free(map);
    *out_vertex_count = nv;
    return ni;
}

size_t terrain_chunks_dirty(const terrain_chunks *c, const int *old_lods, const int *new_lods,
                            unsigned char *out_dirty)
{
    static const int step[4][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}}; /* west, east, north, south */
    size_t marked = 0;
    for (int cz = 0; cz < c->chunks_z; cz++)
        for (int cx = 0; cx < c->chunks_x; cx++) {
            size_t k = (size_t)cz * (size_t)c->chunks_x + (size_t)cx;
            int dirty = !old_lods || old_lods[k] != new_lods[k];
            for (int e = 0; e < 4 && !dirty; e++) {
                int nx = cx + step[e][0], nz = cz + step[e][1];
                if (nx < 0 || nz < 0 || nx >= c->chunks_x || nz >= c->chunks_z) continue;
                size_t n = (size_t)nz * (size_t)c->chunks_x + (size_t)nx;
                dirty = old_lods[n] != new_lods[n];
            }
            out_dirty[k] = (unsigned char)dirty;
            marked += (size_t)dirty;
        }
    return marked;
}

/* Chunk ci's nearest distance from the eye times the pixel error it may
 * show there (contrast lowering what shows of an error): its LOD is the
 * coarsest whose error times k stays under this. */
static float _allowed(const terrain_chunks *c, const terrain_heightfield *hf, const float eye[3], float pixel_error,
                      terrain_contrast_fn contrast, void *user, size_t ci)
{
    float dx = hf->size_x / (float)(hf->width - 1), dz = hf->size_z / (float)(hf->height - 1);
    int cq = c->chunk_quads, cx = (int)(ci % (size_t)c->chunks_x), cz = (int)(ci / (size_t)c->chunks_x);
    int i0, i1, j0, j1;
    _span(cx, cq, hf->width - 1, &i0, &i1);
    _span(cz, cq, hf->height - 1, &j0, &j1);
    /* Distance from the eye to the chunk's box. */
    float bx = fmaxf(fmaxf((float)i0 * dx - eye[0], 0.0f), eye[0] - (float)i1 * dx);
    float bz = fmaxf(fmaxf((float)j0 * dz - eye[2], 0.0f), eye[2] - (float)j1 * dz);
    float by = fmaxf(fmaxf(c->bounds[2 * ci] - eye[1], 0.0f), eye[1] - c->bounds[2 * ci + 1]);
    float d = sqrtf(bx * bx + by * by + bz * bz), allowed = pixel_error;
    if (contrast) {
        float shown = contrast(d, user);
        allowed /= shown >= 0.05f ? fminf(shown, 1.0f) : 0.05f; /* NaN too */
    }
    return allowed * d;
}

/* The LOD chunk ci goes to from `lod` as its allowed error grows: the
 * first with at least half as much error again (from a level without
 * error, any with more), and of those with that same error the coarsest,
 * since levels of one error are one mesh or never needed. The levels
 * skipped are never chosen: a morph across error steps of a few percent
 * would be a pop in all but name. `lod` itself at the coarsest. */
static int _next_lod(const terrain_chunks *c, size_t ci, int lod)
{
    const float *e = c->error_m + ci * (size_t)c->lod_count;
    if (lod < 0) return 0;
    if (lod + 1 >= c->lod_count) return lod;
    int n = lod + 1;
    while (n + 1 < c->lod_count && e[lod] > 0.0f && e[n] < 1.5f * e[lod]) n++;
    while (n + 1 < c->lod_count && e[n + 1] <= e[n]) n++;
    return n;
}

int terrain_chunk_next_lod(const terrain_chunks *c, int cx, int cz, int lod)
{
    return _next_lod(c, (size_t)cz * (size_t)c->chunks_x + (size_t)cx, lod);
}

void terrain_chunks_select(const terrain_chunks *c, const terrain_heightfield *hf,
                           const float eye[3], float fov_y, float viewport_h, float pixel_error,
                           terrain_contrast_fn contrast, void *user, int *out_lods)
{
    float k = viewport_h / (2.0f * tanf(fov_y * 0.5f));
    size_t nc = (size_t)c->chunks_x * (size_t)c->chunks_z;
    for (size_t ci = 0; ci < nc; ci++) {
        const float *e = c->error_m + ci * (size_t)c->lod_count;
        float a = _allowed(c, hf, eye, pixel_error, contrast, user, ci);
        int lod = 0;
        for (int next = _next_lod(c, ci, lod); next > lod && e[next] * k <= a; next = _next_lod(c, ci, lod)) lod = next;
        out_lods[ci] = lod;
    }
}

/* ---- morphing between levels ----------------------------------------------------- */

void terrain_chunks_morph(const terrain_chunks *c, const terrain_heightfield *hf, const float eye[3], float fov_y,
                          float viewport_h, float pixel_error, terrain_contrast_fn contrast, void *user,
                          const int *lods, float *out_morph)
{
    float k = viewport_h / (2.0f * tanf(fov_y * 0.5f));
    size_t nc = (size_t)c->chunks_x * (size_t)c->chunks_z;
    for (size_t ci = 0; ci < nc; ci++) {
        const float *e = c->error_m + ci * (size_t)c->lod_count;
        int lod = lods[ci], next = _next_lod(c, ci, lod);
        float m = 0.0f;
        if (next > lod && e[next] > 0.0f) {
            /* Where the allowed error lies between this level's and the
             * next's: by its logarithm, since each level's error about
             * doubles the last; by itself from a level without error. */
            float a = _allowed(c, hf, eye, pixel_error, contrast, user, ci), lo = e[lod] * k, hi = e[next] * k;
            float u = lo > 0.0f ? logf(a / lo) / logf(hi / lo) : a / hi;
            /* Under way from halfway, whole at the switch; the surface
             * shown stays within the allowed error throughout. */
            m = (u - 0.5f) / 0.5f;
            m = m > 0.0f ? (m < 1.0f ? m : 1.0f) : 0.0f; /* NaN: 0 */
        }
        out_morph[ci] = m;
    }
}

/* The height at position p along edge `edge` of chunk (cx, cz) (its
 * samples from (i0, j0), qx x qz quads) of the polyline through the edge
 * samples this chunk keeps at `lod` and the neighbour (ncx, ncz) at
 * `nlod`: the polyline terrain_chunk_mesh puts that edge on. */
static float _edge_at(const terrain_heightfield *hf, const terrain_chunks *c, int cx, int cz, int lod, int ncx,
                      int ncz, int nlod, int edge, int p, int i0, int j0, int qx, int qz)
{
    static const int across[4] = {TERRAIN_EAST, TERRAIN_WEST, TERRAIN_SOUTH, TERRAIN_NORTH};
    int vertical = edge == TERRAIN_WEST || edge == TERRAIN_EAST, len = vertical ? qz : qx, a = p, b = p;
    while (a > 0 && !(_keeps(hf, c, cx, cz, lod, edge, a) && _keeps(hf, c, ncx, ncz, nlod, across[edge], a))) a--;
    while (b < len && !(_keeps(hf, c, cx, cz, lod, edge, b) && _keeps(hf, c, ncx, ncz, nlod, across[edge], b))) b++;
    int x = edge == TERRAIN_EAST ? qx : 0, z = edge == TERRAIN_SOUTH ? qz : 0;
    float ha = vertical ? terrain_sample(hf, i0 + x, j0 + a) : terrain_sample(hf, i0 + a, j0 + z);
    if (a == b) return ha;
    float hb = vertical ? terrain_sample(hf, i0 + x, j0 + b) : terrain_sample(hf, i0 + b, j0 + z);
    return _lerp(ha, hb, (float)(p - a) / (float)(b - a));
}

/* Rasterises the triangles of a chunk's mesh (xyz, ni indices idx; y,
 * when given, the vertices' heights instead of xyz's) onto a grid of
 * `per` points a sample spacing from sample (i0, j0), nx x nz points: the
 * surface at the samples, and with per 2 at the middles of the quads too.
 * With `touching`, only the triangles with a vertex marked in it. */
static void _raster(const terrain_heightfield *hf, const float *xyz, const uint32_t *idx, size_t ni, const float *y,
                    const unsigned char *touching, int i0, int j0, int per, int nx, int nz, float *grid)
{
    float dx = hf->size_x / (float)(hf->width - 1), dz = hf->size_z / (float)(hf->height - 1);
    for (size_t i = 0; i + 2 < ni; i += 3) {
        int gx[3], gz[3], touched = !touching;
        float gy[3];
        for (int k = 0; k < 3; k++) {
            uint32_t v = idx[i + (size_t)k];
            const float *q = xyz + 3 * (size_t)v;
            gx[k] = (int)lrintf((float)per * q[0] / dx) - per * i0, gz[k] = (int)lrintf((float)per * q[2] / dz) - per * j0;
            gy[k] = y ? y[v] : q[1];
            touched |= touching && touching[v];
        }
        if (!touched) continue;
        int x0 = gx[0], x1 = gx[0], z0 = gz[0], z1 = gz[0];
        for (int k = 1; k < 3; k++)
            x0 = gx[k] < x0 ? gx[k] : x0, x1 = gx[k] > x1 ? gx[k] : x1, z0 = gz[k] < z0 ? gz[k] : z0, z1 = gz[k] > z1 ? gz[k] : z1;
        int den = _doubled_area(gx, gz), w[3];
        if (den == 0) continue;
        for (int z = z0 < 0 ? 0 : z0; z <= z1 && z < nz; z++)
            for (int x = x0 < 0 ? 0 : x0; x <= x1 && x < nx; x++)
                if (_inside(gx, gz, den, x, z, w))
                    grid[(size_t)z * (size_t)nx + (size_t)x] =
                        ((float)w[0] * gy[0] + (float)w[1] * gy[1] + (float)w[2] * gy[2]) / (float)den;
    }
}

void terrain_chunk_morph_targets(const terrain_heightfield *hf, const terrain_chunks *c, int cx, int cz, int lod,
                                 const int neighbour_lod[4], const float *xyz, size_t nv, float *out)
{
    static const int step[4][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}};
    int cq = c->chunk_quads, i0, i1, j0, j1;
    _span(cx, cq, hf->width - 1, &i0, &i1);
    _span(cz, cq, hf->height - 1, &j0, &j1);
    /* Rasterised at the samples, and at the middles of the quads too
     * where LOD 0 has vertices there. */
    int per = lod == 0 ? 2 : 1, qx = i1 - i0, qz = j1 - j0, nx = per * qx + 1, nz = per * qz + 1;
    float dx = hf->size_x / (float)(hf->width - 1), dz = hf->size_z / (float)(hf->height - 1);
    size_t ci = (size_t)cz * (size_t)c->chunks_x + (size_t)cx, cells = (size_t)nx * (size_t)nz;
    for (size_t v = 0; v < nv; v++) {
        float *t = out + 4 * v, y = xyz[3 * v + 1];
        t[0] = t[1] = t[2] = y, t[3] = 0.0f;
    }
    /* The neighbours' LODs now and next (-1: none). */
    int nb[4] = {-1, -1, -1, -1}, nb_next[4] = {-1, -1, -1, -1};
    for (int e = 0; e < 4 && neighbour_lod; e++) {
        int ncx = cx + step[e][0], ncz = cz + step[e][1];
        if (neighbour_lod[e] < 0 || ncx < 0 || ncz < 0 || ncx >= c->chunks_x || ncz >= c->chunks_z) continue;
        nb[e] = neighbour_lod[e];
        nb_next[e] = _next_lod(c, (size_t)ncz * (size_t)c->chunks_x + (size_t)ncx, nb[e]);
    }
    /* The next level's mesh, and its surface with the neighbours as they
     * are; then, for each neighbour that has a next level, the surface
     * with it there: its edge's vertices on the new polyline, and only
     * the triangles that touch them drawn again (NAN elsewhere). */
    int next = _next_lod(c, ci, lod);
    size_t vb = terrain_chunk_vertex_bound(c), ib = terrain_chunk_index_bound(c), nnv = 0;
    float *mesh = sy_malloc((vb * 4 + 5 * cells) * sizeof(float)), *ys = mesh ? mesh + vb * 3 : NULL;
    float *grid = mesh ? ys + vb : NULL; /* 5 grids: as they are, then one per edge */
    uint32_t *idx = sy_malloc(ib * sizeof(uint32_t));
    unsigned char *moved = sy_malloc(vb);
    size_t nni = mesh && idx && moved ? terrain_chunk_mesh(hf, c, cx, cz, next, nb, mesh, idx, &nnv) : 0;
    int changed[4] = {0, 0, 0, 0};
    if (nni) {
        for (size_t g = 0; g < cells; g++) grid[g] = NAN;
        _raster(hf, mesh, idx, nni, NULL, NULL, i0, j0, per, nx, nz, grid);
        for (int e = 0; e < 4; e++) {
            if (nb[e] < 0 || nb_next[e] == nb[e]) continue;
            int ncx = cx + step[e][0], ncz = cz + step[e][1];
            for (size_t v = 0; v < nnv; v++) {
                ys[v] = mesh[3 * v + 1], moved[v] = 0;
                int x = (int)lrintf(mesh[3 * v] / dx) - i0, z = (int)lrintf(mesh[3 * v + 2] / dz) - j0;
                int on = e == TERRAIN_WEST ? x == 0 : e == TERRAIN_EAST ? x == qx : e == TERRAIN_NORTH ? z == 0 : z == qz;
                if (!on) continue;
                ys[v] = _edge_at(hf, c, cx, cz, next, ncx, ncz, nb_next[e], e, e < 2 ? z : x, i0, j0, qx, qz);
                moved[v] = ys[v] != mesh[3 * v + 1];
                changed[e] |= moved[v];
            }
            if (!changed[e]) continue;
            float *moved_grid = grid + (size_t)(e + 1) * cells;
            for (size_t g = 0; g < cells; g++) moved_grid[g] = NAN;
            _raster(hf, mesh, idx, nni, ys, moved, i0, j0, per, nx, nz, moved_grid);
        }
    }
    for (size_t v = 0; v < nv && nni; v++) {
        float *t = out + 4 * v;
        int xp = (int)lrintf((float)per * xyz[3 * v] / dx) - per * i0, zp = (int)lrintf((float)per * xyz[3 * v + 2] / dz) - per * j0;
        if (xp < 0 || zp < 0 || xp >= nx || zp >= nz) continue;
        size_t g = (size_t)zp * (size_t)nx + (size_t)xp;
        int x = xp / per, z = zp / per, middle = per == 2 && ((xp | zp) & 1);
        if (isfinite(grid[g])) t[0] = t[2] = grid[g];
        int corner = (x == 0 || x == qx) && (z == 0 || z == qz);
        int e = middle ? -1 : x == 0 ? TERRAIN_WEST : x == qx ? TERRAIN_EAST : z == 0 ? TERRAIN_NORTH : z == qz ? TERRAIN_SOUTH : -1;
        if (corner && !middle) continue;
        if (e >= 0) {
            /* On an edge a neighbour shares: the polylines of the samples
             * both keep, as either side or both morph, the same from
             * either side. */
            if (nb[e] < 0) continue;
            int ncx = cx + step[e][0], ncz = cz + step[e][1], p = e < 2 ? z : x;
            t[0] = _edge_at(hf, c, cx, cz, next, ncx, ncz, nb[e], e, p, i0, j0, qx, qz);
            t[1] = _edge_at(hf, c, cx, cz, lod, ncx, ncz, nb_next[e], e, p, i0, j0, qx, qz);
            t[2] = _edge_at(hf, c, cx, cz, next, ncx, ncz, nb_next[e], e, p, i0, j0, qx, qz);
            t[3] = (float)(e + 1);
            continue;
        }
        /* Inside, on a triangle of the next level that reaches an edge:
         * where it goes also follows that neighbour's morph (the edge that
         * moves it most, should two). */
        float most = 0.0f;
        for (int k = 0; k < 4; k++) {
            if (!changed[k]) continue;
            float y = grid[(size_t)(k + 1) * cells + g], d = fabsf(y - grid[g]);
            if (isfinite(y) && d > most) most = d, t[2] = y, t[3] = (float)(k + 1);
        }
    }
    sy_free(mesh);
    sy_free(idx);
    sy_free(moved);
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
