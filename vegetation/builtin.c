#include "veg_internal.h"

#include <math.h>
#include <string.h>

/* The built-in plants: a conifer (whorls of drooping branches under
 * needle cards on a tapering trunk), a broadleaf tree (a trunk forking into
 * limbs and branches that carry leaf-cluster cards in a rounded crown), a
 * shrub (stems under a dome of leaf cards) and grass (a clump of crossed
 * blade cards). Textures are painted here too. Everything is seeded: a
 * variant is (seed, variant index). */

#define _PI 3.14159265358979f

/* ---- small vector helpers -------------------------------------------------- */

typedef struct {
    float x, y, z;
} v3;

static v3 v3_make(float x, float y, float z) { return (v3){x, y, z}; }
static v3 v3_add(v3 a, v3 b) { return (v3){a.x + b.x, a.y + b.y, a.z + b.z}; }
static v3 v3_sub(v3 a, v3 b) { return (v3){a.x - b.x, a.y - b.y, a.z - b.z}; }
static v3 v3_scale(v3 a, float s) { return (v3){a.x * s, a.y * s, a.z * s}; }
static float v3_dot(v3 a, v3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static v3 v3_cross(v3 a, v3 b) { return (v3){a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
static float v3_len(v3 a) { return sqrtf(v3_dot(a, a)); }
static v3 v3_norm(v3 a)
{
    float l = v3_len(a);
    return l > 1e-9f ? v3_scale(a, 1.0f / l) : v3_make(0, 1, 0);
}
static v3 v3_lerp(v3 a, v3 b, float t) { return v3_add(a, v3_scale(v3_sub(b, a), t)); }

/* Any unit vector perpendicular to d. */
static v3 v3_perp(v3 d)
{
    v3 a = fabsf(d.y) < 0.9f ? v3_make(0, 1, 0) : v3_make(1, 0, 0);
    return v3_norm(v3_cross(d, a));
}

/* d rotated by angle about the unit axis k (Rodrigues). */
static v3 v3_rotate(v3 d, v3 k, float angle)
{
    float c = cosf(angle), s = sinf(angle);
    return v3_add(v3_add(v3_scale(d, c), v3_scale(v3_cross(k, d), s)), v3_scale(k, v3_dot(k, d) * (1.0f - c)));
}

static float _rr(sy_rng *r, float lo, float hi) { return sy_rng_range(r, lo, hi); }

/* ---- textures ----------------------------------------------------------------- */

typedef struct {
    int w, h;
    float *px; /* rgba, straight alpha */
} _canvas;

static int _canvas_new(_canvas *c, int w, int h, float r, float g, float b, float a)
{
    c->w = w;
    c->h = h;
    c->px = sy_malloc((size_t)w * (size_t)h * 4 * sizeof(float));
    if (!c->px) return 0;
    for (size_t k = 0; k < (size_t)w * (size_t)h; k++) {
        c->px[4 * k] = r, c->px[4 * k + 1] = g, c->px[4 * k + 2] = b, c->px[4 * k + 3] = a;
    }
    return 1;
}

/* Paints colour with coverage `a` over a texel (the "over" operator). */
static void _over(_canvas *c, int x, int y, const float col[3], float a)
{
    if (x < 0 || y < 0 || x >= c->w || y >= c->h || a <= 0.0f) return;
    float *p = c->px + 4 * ((size_t)y * (size_t)c->w + (size_t)x);
    float out_a = a + p[3] * (1.0f - a);
    for (int k = 0; k < 3; k++) p[k] = out_a > 0 ? (col[k] * a + p[k] * p[3] * (1.0f - a)) / out_a : col[k];
    p[3] = out_a;
}

/* A leaf: an ellipse with pointed ends from base (bx, by) along angle ang,
 * length len, half-width wid; a lighter midrib. */
static void _leaf(_canvas *c, float bx, float by, float ang, float len, float wid, const float col[3])
{
    float dx = cosf(ang), dy = sinf(ang);
    int x0 = (int)floorf(fminf(bx, bx + dx * len) - wid - 2), x1 = (int)ceilf(fmaxf(bx, bx + dx * len) + wid + 2);
    int y0 = (int)floorf(fminf(by, by + dy * len) - wid - 2), y1 = (int)ceilf(fmaxf(by, by + dy * len) + wid + 2);
    for (int y = y0; y <= y1; y++)
        for (int x = x0; x <= x1; x++) {
            float px = (float)x + 0.5f - bx, py = (float)y + 0.5f - by;
            float u = (px * dx + py * dy) / len, v = -px * dy + py * dx;
            if (u < 0.0f || u > 1.0f) continue;
            float half = wid * sinf(_PI * powf(u, 0.8f)); /* pointed at both ends, widest past the middle */
            float d = half - fabsf(v);
            float a = fminf(1.0f, fmaxf(0.0f, d + 0.5f));
            if (a <= 0.0f) continue;
            float shade = 0.85f + 0.3f * u - 0.25f * fabsf(v) / (wid + 1e-3f);
            float rib = fabsf(v) < 0.6f && u < 0.9f ? 1.25f : 1.0f;
            float cc[3] = {col[0] * shade * rib, col[1] * shade * rib, col[2] * shade * rib};
            _over(c, x, y, cc, a);
        }
}

/* A stroke of width wid from (x0, y0) to (x1, y1), narrowing to tip_wid. */
static void _stroke(_canvas *c, float x0, float y0, float x1, float y1, float wid, float tip_wid, const float col[3],
                    const float tip_col[3])
{
    float dx = x1 - x0, dy = y1 - y0, len2 = dx * dx + dy * dy;
    if (len2 < 1e-6f) return;
    float m = fmaxf(wid, tip_wid) + 2;
    int xa = (int)floorf(fminf(x0, x1) - m), xb = (int)ceilf(fmaxf(x0, x1) + m);
    int ya = (int)floorf(fminf(y0, y1) - m), yb = (int)ceilf(fmaxf(y0, y1) + m);
    for (int y = ya; y <= yb; y++)
        for (int x = xa; x <= xb; x++) {
            float px = (float)x + 0.5f - x0, py = (float)y + 0.5f - y0;
            float t = (px * dx + py * dy) / len2;
            if (t < 0.0f || t > 1.0f) continue;
            float ex = px - t * dx, ey = py - t * dy;
            float w = wid + (tip_wid - wid) * t;
            float a = fminf(1.0f, fmaxf(0.0f, w - sqrtf(ex * ex + ey * ey) + 0.5f));
            float cc[3] = {col[0] + (tip_col[0] - col[0]) * t, col[1] + (tip_col[1] - col[1]) * t,
                           col[2] + (tip_col[2] - col[2]) * t};
            _over(c, x, y, cc, a);
        }
}

/* Tileable value noise on a period-p lattice. */
static float _hash2(int x, int y, uint32_t seed)
{
    uint64_t h = sy_hash64(((uint64_t)(uint32_t)x << 32) ^ (uint64_t)(uint32_t)y ^ ((uint64_t)seed << 17));
    return (float)(h >> 40) / 16777216.0f;
}

static float _tnoise(float x, float y, int px, int py, uint32_t seed)
{
    int ix = (int)floorf(x), iy = (int)floorf(y);
    float fx = x - (float)ix, fy = y - (float)iy;
    fx = fx * fx * (3 - 2 * fx);
    fy = fy * fy * (3 - 2 * fy);
    int x0 = ((ix % px) + px) % px, y0 = ((iy % py) + py) % py, x1 = (x0 + 1) % px, y1 = (y0 + 1) % py;
    float a = _hash2(x0, y0, seed), b = _hash2(x1, y0, seed), c = _hash2(x0, y1, seed), d = _hash2(x1, y1, seed);
    return (a + (b - a) * fx) * (1 - fy) + (c + (d - c) * fx) * fy;
}

/* The span a cut-out texture keeps of a canvas side n long whose covered
 * texels run from a to b: pad more on each side, grown to whole blocks
 * about its middle and kept on the canvas. */
static void _keep_span(int a, int b, int n, int pad, int block, int *lo, int *hi)
{
    int len = (b - a + 2 * pad + block - 1) / block * block;
    if (len >= n) {
        *lo = 0, *hi = n;
        return;
    }
    int start = a - pad - (len - (b - a + 2 * pad)) / 2;
    start = start < 0 ? 0 : start + len > n ? n - len : start;
    *lo = start, *hi = start + len;
}

/* The canvas as m's texture. A cut-out texture keeps only the box around
 * what it covers, a few texels wider and a whole number of blocks of 32
 * (so mips halve exactly): `crop` (NULL for an opaque one) gets that box
 * in the canvas's texture coordinates (u0, v0, u1, v1), and the cards
 * shrink to it (_card), so the rasteriser skips the empty margins
 * instead of shading and discarding them. */
static sy_status _canvas_texture(_canvas *c, int cutout, veg_material *m, float crop[4], sy_error *err)
{
    enum { PAD = 4, BLOCK = 32 };
    int x0 = 0, y0 = 0, x1 = c->w, y1 = c->h;
    if (cutout) {
        int bx0 = c->w, by0 = c->h, bx1 = 0, by1 = 0;
        for (int y = 0; y < c->h; y++)
            for (int x = 0; x < c->w; x++)
                if (c->px[4 * ((size_t)y * (size_t)c->w + (size_t)x) + 3] * 255.0f >= 0.5f) {
                    bx0 = x < bx0 ? x : bx0, bx1 = x + 1 > bx1 ? x + 1 : bx1;
                    by0 = y < by0 ? y : by0, by1 = y + 1 > by1 ? y + 1 : by1;
                }
        if (bx1 > bx0) {
            _keep_span(bx0, bx1, c->w, PAD, BLOCK, &x0, &x1);
            _keep_span(by0, by1, c->h, PAD, BLOCK, &y0, &y1);
        }
    }
    if (crop) {
        crop[0] = (float)x0 / (float)c->w, crop[1] = (float)y0 / (float)c->h;
        crop[2] = (float)x1 / (float)c->w, crop[3] = (float)y1 / (float)c->h;
    }
    sy_image img;
    sy_status st = sy_image_alloc(&img, x1 - x0, y1 - y0, 4, 8, err);
    if (st == SY_OK) {
        unsigned char *p = img.pixels;
        for (int y = y0; y < y1; y++)
            for (int x = x0; x < x1; x++)
                for (int ch = 0; ch < 4; ch++) {
                    float v = c->px[4 * ((size_t)y * (size_t)c->w + (size_t)x) + (size_t)ch];
                    /* Colours are painted linear; store them as sRGB like photographs. */
                    if (ch != 3) v = powf(fminf(fmaxf(v, 0.0f), 1.0f), 1.0f / 2.2f);
                    *p++ = (unsigned char)lrintf(fminf(fmaxf(v, 0.0f), 1.0f) * 255.0f);
                }
        st = veg_texture_from_image(&img, cutout, &m->texture, err);
        sy_image_free(&img);
    }
    sy_free(c->px);
    c->px = NULL;
    m->alpha_cutout = cutout;
    m->two_sided = cutout; /* bark is only ever tubes wound outward, ends over 2 cm capped (_tube) */
    m->foliage = cutout;
    m->color[0] = m->color[1] = m->color[2] = 1.0f;
    return st;
}

/* Bark: vertical ridges and cracks, tileable both ways. */
static sy_status _bark(veg_material *m, const float base[3], const float dark[3], float plates, uint32_t seed,
                       sy_error *err)
{
    _canvas c;
    if (!_canvas_new(&c, 256, 256, 0, 0, 0, 1)) return sy_fail(err, SY_ERR_RUNTIME, "out of memory for a texture");
    int rows = (int)lrintf(8.0f * plates); /* whole plates up the texture, so it tiles */
    rows = rows < 1 ? 1 : rows;
    for (int y = 0; y < 256; y++)
        for (int x = 0; x < 256; x++) {
            float fx = (float)x / 256.0f, fy = (float)y / 256.0f;
            float ridge = _tnoise(fx * 24, fy * 3, 24, 3, seed) * 0.6f + _tnoise(fx * 48, fy * 6, 48, 6, seed + 1) * 0.4f;
            float plate = _tnoise(fx * 8, fy * (float)rows, 8, rows, seed + 2);
            float grain = _tnoise(fx * 128, fy * 32, 128, 32, seed + 3);
            float crack = fminf(1.0f, fmaxf(0.0f, (0.36f - ridge) * 7.0f));
            float t = 0.55f + 0.3f * plate + 0.25f * grain;
            float *p = c.px + 4 * ((size_t)y * 256 + (size_t)x);
            for (int k = 0; k < 3; k++) p[k] = (base[k] * t) * (1.0f - crack) + dark[k] * crack;
        }
    return _canvas_texture(&c, 0, m, NULL, err);
}

/* A twig with leaves, growing up the card from the bottom centre. */
static sy_status _leaf_cluster(veg_material *m, int leaves, float leaf_len, float leaf_wid, const float green[3],
                               const float yellow[3], uint32_t seed, float crop[4], sy_error *err)
{
    _canvas c;
    if (!_canvas_new(&c, 512, 512, green[0], green[1], green[2], 0))
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory for a texture");
    sy_rng r;
    sy_rng_init(&r, seed, 77);
    const float twig[3] = {0.09f, 0.06f, 0.035f};
    /* Main twig and side twigs, then leaves along them, back to front. */
    float sx[12], sy[12], ex[12], ey[12];
    int n = 0;
    sx[n] = 256, sy[n] = 505, ex[n] = 256 + _rr(&r, -30, 30), ey[n] = 40, n++;
    for (int k = 0; k < 9; k++) {
        float t = 0.15f + 0.8f * (float)k / 9.0f;
        float bx = sx[0] + (ex[0] - sx[0]) * t, by = sy[0] + (ey[0] - sy[0]) * t;
        float side = k & 1 ? 1.0f : -1.0f, len = (1.0f - 0.6f * t) * 210.0f;
        float ang = -_PI / 2 + side * _rr(&r, 0.5f, 0.9f);
        sx[n] = bx, sy[n] = by, ex[n] = bx + cosf(ang) * len, ey[n] = by + sinf(ang) * len, n++;
    }
    for (int k = 0; k < n; k++) _stroke(&c, sx[k], sy[k], ex[k], ey[k], k ? 2.5f : 4.5f, 1.0f, twig, twig);
    for (int k = 0; k < leaves; k++) {
        int t_i = (int)sy_rng_below(&r, (uint32_t)n);
        float t = _rr(&r, 0.15f, 1.0f);
        float bx = sx[t_i] + (ex[t_i] - sx[t_i]) * t, by = sy[t_i] + (ey[t_i] - sy[t_i]) * t;
        float along = atan2f(ey[t_i] - sy[t_i], ex[t_i] - sx[t_i]);
        float ang = along + (sy_rng_u32(&r) & 1 ? 1.0f : -1.0f) * _rr(&r, 0.4f, 1.2f);
        float mix = _rr(&r, 0.0f, 1.0f) * _rr(&r, 0.0f, 1.0f);
        float col[3];
        float shade = _rr(&r, 0.7f, 1.15f);
        for (int q = 0; q < 3; q++) col[q] = (green[q] + (yellow[q] - green[q]) * mix) * shade;
        float s = _rr(&r, 0.75f, 1.2f);
        _leaf(&c, bx, by, ang, leaf_len * s, leaf_wid * s, col);
    }
    return _canvas_texture(&c, 1, m, crop, err);
}

/* A conifer branch seen from above: a twig up the card with side shoots,
 * all thick with needles. */
static sy_status _needles(veg_material *m, uint32_t seed, float crop[4], sy_error *err)
{
    const float green[3] = {0.020f, 0.060f, 0.025f}, light[3] = {0.05f, 0.12f, 0.045f};
    _canvas c;
    if (!_canvas_new(&c, 512, 512, green[0], green[1], green[2], 0))
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory for a texture");
    sy_rng r;
    sy_rng_init(&r, seed, 99);
    const float twig[3] = {0.10f, 0.065f, 0.04f};
    float sx[24], sy[24], ex[24], ey[24];
    int n = 0;
    sx[n] = 256, sy[n] = 510, ex[n] = 256, ey[n] = 15, n++;
    for (int k = 0; k < 16; k++) {
        float t = 0.08f + 0.86f * (float)k / 16.0f;
        float by = 510 - 495 * t, side = k & 1 ? 1.0f : -1.0f;
        float len = (1.0f - 0.75f * t) * 235.0f * _rr(&r, 0.8f, 1.0f);
        float ang = -_PI / 2 + side * _rr(&r, 0.9f, 1.2f);
        sx[n] = 256, sy[n] = by, ex[n] = 256 + cosf(ang) * len, ey[n] = by + sinf(ang) * len, n++;
    }
    for (int k = 0; k < n; k++) _stroke(&c, sx[k], sy[k], ex[k], ey[k], k ? 2.0f : 4.0f, 1.0f, twig, twig);
    for (int k = 0; k < n; k++) {
        float len = sqrtf((ex[k] - sx[k]) * (ex[k] - sx[k]) + (ey[k] - sy[k]) * (ey[k] - sy[k]));
        int count = (int)(len / 2.2f);
        float along = atan2f(ey[k] - sy[k], ex[k] - sx[k]);
        for (int q = 0; q < count; q++) {
            float t = (float)q / (float)count;
            float bx = sx[k] + (ex[k] - sx[k]) * t, by = sy[k] + (ey[k] - sy[k]) * t;
            for (int side = -1; side <= 1; side += 2) {
                float ang = along + (float)side * _rr(&r, 0.6f, 1.1f);
                float nl = _rr(&r, 22.0f, 34.0f) * (1.0f - 0.4f * t) * (k ? 1.0f : 1.3f);
                float mix = _rr(&r, 0.0f, 1.0f);
                float col[3] = {green[0] + (light[0] - green[0]) * mix, green[1] + (light[1] - green[1]) * mix,
                                green[2] + (light[2] - green[2]) * mix};
                _stroke(&c, bx, by, bx + cosf(ang) * nl, by + sinf(ang) * nl, 1.6f, 0.6f, col, light);
            }
        }
    }
    return _canvas_texture(&c, 1, m, crop, err);
}

/* Grass blades fanning up from the bottom edge. */
static sy_status _blades(veg_material *m, uint32_t seed, float crop[4], sy_error *err)
{
    const float base[3] = {0.035f, 0.075f, 0.015f}, tip[3] = {0.20f, 0.26f, 0.07f};
    _canvas c;
    if (!_canvas_new(&c, 256, 256, base[0], base[1], base[2], 0))
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory for a texture");
    sy_rng r;
    sy_rng_init(&r, seed, 5);
    for (int k = 0; k < 26; k++) {
        float x0 = _rr(&r, 40, 216), lean = _rr(&r, -0.45f, 0.45f), h = _rr(&r, 140, 250);
        float x = x0, y = 255, w = _rr(&r, 3.0f, 5.0f);
        float bend = _rr(&r, -0.004f, 0.004f);
        float mix = _rr(&r, 0.0f, 1.0f);
        float tipc[3] = {tip[0] * (0.8f + 0.4f * mix), tip[1] * (0.85f + 0.3f * mix), tip[2]};
        for (int s = 0; s < 12; s++) {
            float t0 = (float)s / 12.0f, t1 = (float)(s + 1) / 12.0f;
            float a0 = lean + bend * h * t0, a1 = lean + bend * h * t1;
            float nx = x + sinf(a1) * h / 12.0f, ny = y - cosf(a1) * h / 12.0f;
            float c0[3], c1[3];
            for (int q = 0; q < 3; q++) c0[q] = base[q] + (tipc[q] - base[q]) * t0, c1[q] = base[q] + (tipc[q] - base[q]) * t1;
            _stroke(&c, x, y, nx, ny, w * (1.0f - 0.9f * t0), w * (1.0f - 0.9f * t1), c0, c1);
            (void)a0;
            x = nx;
            y = ny;
        }
    }
    return _canvas_texture(&c, 1, m, crop, err);
}

/* ---- geometry ------------------------------------------------------------------ */

typedef struct {
    veg_build *b;
    sy_rng *r;
    v3 crown_c;      /* centre of the crown, for foliage normals and shade */
    float crown_r;
    float crop[4];   /* the foliage texture's part of its canvas (_canvas_texture) */
} _grow;

static veg_vertex _vtx(v3 p, v3 n, float u, float v, float flutter, float phase, float ao)
{
    veg_vertex out = {{p.x, p.y, p.z}, {n.x, n.y, n.z}, {u, v}, 1.0f, flutter, phase, ao, {255, 255, 255, 255}};
    return out;
}

/* Light reaching a point: less deep inside the crown and low down. */
static float _ao(const _grow *g, v3 p)
{
    float d = v3_len(v3_sub(p, g->crown_c)) / (g->crown_r + 1e-3f);
    return fminf(1.0f, 0.35f + 0.65f * fminf(d, 1.0f));
}

/* A tube along a spine of n+1 points with radii, `sides` around. The bark
 * texture repeats around once and along at the same texel size. */
static void _tube(_grow *g, const v3 *spine, const float *radius, int n, int sides, int material, float flutter_base,
                  float flutter_tip, float phase)
{
    v3 side0 = v3_perp(v3_norm(v3_sub(spine[1], spine[0])));
    uint32_t first = 0;
    float v_acc = 0.0f;
    for (int i = 0; i <= n; i++) {
        v3 dir = i < n ? v3_sub(spine[i + 1], spine[i]) : v3_sub(spine[i], spine[i - 1]);
        dir = v3_norm(dir);
        /* Parallel transport: keep the frame from twisting along the tube. */
        side0 = v3_norm(v3_sub(side0, v3_scale(dir, v3_dot(side0, dir))));
        v3 side1 = v3_cross(dir, side0);
        if (i > 0) v_acc += v3_len(v3_sub(spine[i], spine[i - 1])) / (2.0f * _PI * fmaxf(radius[i], 0.02f));
        float t = n ? (float)i / (float)n : 0.0f;
        for (int s = 0; s <= sides; s++) {
            float a = 2.0f * _PI * (float)s / (float)sides;
            v3 nrm = v3_add(v3_scale(side0, cosf(a)), v3_scale(side1, sinf(a)));
            v3 p = v3_add(spine[i], v3_scale(nrm, radius[i]));
            veg_vertex vx = _vtx(p, nrm, (float)s / (float)sides, -v_acc, flutter_base + (flutter_tip - flutter_base) * t,
                                 phase, _ao(g, p) * 0.9f);
            uint32_t id = veg_build_vertex(g->b, &vx);
            if (i == 0 && s == 0) first = id;
        }
    }
    uint32_t ring = (uint32_t)sides + 1;
    for (int i = 0; i < n; i++)
        for (int s = 0; s < sides; s++) {
            uint32_t a = first + (uint32_t)i * ring + (uint32_t)s, b = a + 1, c = a + ring, d = c + 1;
            veg_build_tri(g->b, a, b, d, material);
            veg_build_tri(g->b, a, d, c, material);
        }
    /* An end wide enough to look into (a trunk at its fork) is closed by a
     * cap facing along the tube: bark is drawn one-sided, so an open end
     * would show what lies behind the tube. */
    if (radius[n] < 0.02f) return;
    v3 dir = v3_norm(v3_sub(spine[n], spine[n - 1]));
    v3 side1 = v3_cross(dir, side0);
    float fl = flutter_tip, ao = _ao(g, spine[n]) * 0.9f;
    veg_vertex cv = _vtx(spine[n], dir, 0.5f, -v_acc, fl, phase, ao);
    uint32_t centre = veg_build_vertex(g->b, &cv), rim = 0;
    for (int s = 0; s <= sides; s++) {
        float a = 2.0f * _PI * (float)s / (float)sides;
        v3 p = v3_add(spine[n], v3_scale(v3_add(v3_scale(side0, cosf(a)), v3_scale(side1, sinf(a))), radius[n]));
        veg_vertex vx = _vtx(p, dir, 0.5f + 0.5f * cosf(a), -v_acc + 0.5f * sinf(a), fl, phase, ao);
        uint32_t id = veg_build_vertex(g->b, &vx);
        if (s == 0) rim = id;
    }
    for (int s = 0; s < sides; s++) veg_build_tri(g->b, centre, rim + (uint32_t)s, rim + (uint32_t)s + 1, material);
}

/* A card: its bottom edge centred at `base`, rising `height` along `up`,
 * `width` across `across`. Foliage normals lean out of the crown so the
 * crown lights as one rounded mass instead of a heap of flat cards. */
static void _card(_grow *g, v3 base, v3 up, v3 across, float width, float height, int material, float flutter,
                  float phase, float normal_bend)
{
    up = v3_norm(up);
    across = v3_norm(across);
    v3 face = v3_norm(v3_cross(across, up));
    v3 corners[4] = {v3_add(base, v3_scale(across, -0.5f * width)), v3_add(base, v3_scale(across, 0.5f * width)),
                     v3_add(v3_add(base, v3_scale(across, 0.5f * width)), v3_scale(up, height)),
                     v3_add(v3_add(base, v3_scale(across, -0.5f * width)), v3_scale(up, height))};
    /* Cards hanging low are lifted to rest on the ground, not sink into it. */
    float low = fminf(fminf(corners[0].y, corners[1].y), fminf(corners[2].y, corners[3].y));
    if (low < 0.0f)
        for (int k = 0; k < 4; k++) corners[k].y -= low;
    /* The whole card's corners (canvas coordinates u across, v down from
     * the top) and what they carry; the card drawn is the part its texture
     * kept, with each corner's values taken bilinearly from those. */
    const float uv[4][2] = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
    v3 normal[4];
    float ao[4];
    for (int k = 0; k < 4; k++) {
        v3 out = v3_sub(corners[k], g->crown_c);
        out.y += 0.3f * g->crown_r;
        normal[k] = v3_norm(v3_lerp(face, v3_norm(out), normal_bend));
        ao[k] = _ao(g, corners[k]);
    }
    const float *crop = g->crop; /* cards are foliage */
    uint32_t id[4];
    for (int k = 0; k < 4; k++) {
        float u = uv[k][0] != 0.0f ? crop[2] : crop[0], v = uv[k][1] != 0.0f ? crop[3] : crop[1];
        /* Weights of the corners 0 (0, 1), 1 (1, 1), 2 (1, 0), 3 (0, 0). */
        const float wt[4] = {(1 - u) * v, u * v, u * (1 - v), (1 - u) * (1 - v)};
        v3 p = v3_make(0, 0, 0), n = v3_make(0, 0, 0);
        float a = 0.0f;
        for (int j = 0; j < 4; j++) {
            p = v3_add(p, v3_scale(corners[j], wt[j]));
            n = v3_add(n, v3_scale(normal[j], wt[j]));
            a += ao[j] * wt[j];
        }
        float fl = flutter * (0.4f + 0.6f * (1.0f - v)); /* 0.4 at the foot, 1 at the top */
        veg_vertex vx = _vtx(p, v3_norm(n), uv[k][0], uv[k][1], fl, phase, a);
        id[k] = veg_build_vertex(g->b, &vx);
    }
    veg_build_tri(g->b, id[0], id[1], id[2], material);
    veg_build_tri(g->b, id[0], id[2], id[3], material);
}

/* A spine from p along dir, bending toward `pull` (gravity or light) by
 * `bend` radians over its length, with a little wander. */
static void _spine(sy_rng *r, v3 p, v3 dir, float length, int n, v3 pull, float bend, float wander, v3 *out)
{
    out[0] = p;
    dir = v3_norm(dir);
    for (int i = 1; i <= n; i++) {
        v3 axis = v3_cross(dir, pull);
        float al = v3_len(axis);
        if (al > 1e-4f) dir = v3_rotate(dir, v3_scale(axis, 1.0f / al), bend / (float)n);
        dir = v3_norm(v3_add(dir, v3_make(_rr(r, -wander, wander), _rr(r, -wander, wander) * 0.5f, _rr(r, -wander, wander))));
        out[i] = v3_add(out[i - 1], v3_scale(dir, length / (float)n));
        /* A drooping stem lies along the ground rather than into it. */
        if (out[i].y < 0.03f) {
            out[i].y = 0.03f;
            dir.y = fmaxf(dir.y, 0.0f);
            dir = v3_norm(dir);
        }
    }
}

enum { _BARK = 0, _FOLIAGE = 1 };

/* The conifer: a straight trunk to the tip, whorls of branches that droop
 * more low down, each carrying two crossed needle cards. */
static void _pine(_grow *g, float height, float *trunk_radius, float *crown_radius)
{
    sy_rng *r = g->r;
    float r0 = height * _rr(r, 0.016f, 0.021f), base_h = height * _rr(r, 0.22f, 0.32f);
    float reach = height * _rr(r, 0.19f, 0.24f);
    g->crown_c = v3_make(0, base_h + 0.38f * (height - base_h), 0);
    g->crown_r = fmaxf(reach, 0.5f * (height - base_h));
    v3 spine[13];
    float rad[13];
    _spine(r, v3_make(0, 0, 0), v3_make(_rr(r, -0.03f, 0.03f), 1, _rr(r, -0.03f, 0.03f)), height, 12, v3_make(0, 1, 0),
           0.0f, 0.01f, spine);
    for (int i = 0; i <= 12; i++) {
        float t = (float)i / 12.0f;
        rad[i] = r0 * (1.0f - 0.92f * t) * (i == 0 ? 1.25f : 1.0f);
    }
    _tube(g, spine, rad, 12, 8, _BARK, 0.0f, 0.1f, 0.0f);
    float phi = _rr(r, 0, 2 * _PI);
    for (float h = base_h; h < height - 0.5f; h += _rr(r, 0.42f, 0.6f)) {
        float t = (h - base_h) / (height - base_h);
        int n = 5 + (int)sy_rng_below(r, 3);
        float len = reach * powf(1.0f - t, 0.85f) * _rr(r, 0.85f, 1.1f) + 0.25f;
        v3 at = v3_lerp(spine[(int)(h / height * 12)], spine[(int)(h / height * 12) + 1], fmodf(h / height * 12, 1.0f));
        phi += 2.39996f; /* the golden angle between whorls */
        for (int k = 0; k < n; k++) {
            float a = phi + 2 * _PI * (float)k / (float)n + _rr(r, -0.25f, 0.25f);
            float pitch = -0.45f + 0.65f * t + _rr(r, -0.1f, 0.1f);
            v3 out = v3_make(cosf(a) * cosf(pitch), sinf(pitch), sinf(a) * cosf(pitch));
            v3 bs[4];
            float br[4];
            _spine(r, at, out, len, 3, v3_make(0, -1, 0), 0.35f * (1.0f - t), 0.04f, bs);
            for (int i = 0; i < 4; i++) br[i] = fmaxf(0.006f, 0.055f * (0.4f + 0.6f * len / reach) * (1.0f - 0.8f * (float)i / 3.0f));
            float phase = sy_rng_float(r);
            _tube(g, bs, br, 3, 3, _BARK, 0.15f, 0.6f, phase);
            v3 dir = v3_norm(v3_sub(bs[3], bs[0]));
            v3 flat = v3_norm(v3_cross(dir, v3_make(0, 1, 0)));
            v3 tilted = v3_rotate(flat, dir, 1.1f);
            float w = fmaxf(0.45f, 0.72f * len), l = len * 1.08f + 0.1f;
            v3 start = v3_add(at, v3_scale(dir, 0.05f * len));
            _card(g, start, dir, flat, w, l, _FOLIAGE, 0.8f, phase, 0.7f);
            _card(g, start, dir, tilted, w * 0.8f, l, _FOLIAGE, 0.8f, phase, 0.7f);
        }
    }
    /* The leader: crossed upright cards make the pointed top. */
    v3 top = spine[12];
    float lead = fminf(1.4f, 0.09f * height);
    v3 below = v3_add(top, v3_make(0, -lead, 0));
    float phase = sy_rng_float(r);
    _card(g, below, v3_make(0, 1, 0), v3_make(1, 0, 0), 0.55f, lead * 1.15f, _FOLIAGE, 0.9f, phase, 0.5f);
    _card(g, below, v3_make(0, 1, 0), v3_make(0, 0, 1), 0.55f, lead * 1.15f, _FOLIAGE, 0.9f, phase, 0.5f);
    *trunk_radius = r0 * 1.25f;
    *crown_radius = reach + 0.3f;
}

/* Leaf-cluster cards along the outer part of a branch, facing outward. */
static void _leafy(_grow *g, const v3 *spine, int n, int cards, float size, float phase)
{
    sy_rng *r = g->r;
    for (int k = 0; k < cards; k++) {
        float t = 0.35f + 0.65f * ((float)k + _rr(r, 0.0f, 1.0f)) / (float)cards;
        float ft = t * (float)n;
        int i = (int)ft < n ? (int)ft : n - 1;
        v3 at = v3_lerp(spine[i], spine[i + 1], ft - (float)i);
        v3 dir = v3_norm(v3_sub(spine[i + 1], spine[i]));
        v3 out = v3_norm(v3_sub(at, g->crown_c));
        /* The card's up leans out of the crown and along the branch. */
        v3 up = v3_norm(v3_add(v3_add(v3_scale(out, 0.8f), v3_scale(dir, 0.6f)),
                               v3_make(_rr(r, -0.5f, 0.5f), _rr(r, -0.2f, 0.6f), _rr(r, -0.5f, 0.5f))));
        v3 across = v3_rotate(v3_perp(up), up, _rr(r, 0, 2 * _PI));
        float s = size * _rr(r, 0.8f, 1.2f);
        v3 base = v3_sub(at, v3_scale(up, 0.15f * s));
        _card(g, base, up, across, s, s, _FOLIAGE, 1.0f, phase, 0.75f);
    }
}

/* How far a ray from p along unit d runs inside the ellipsoid (centre c,
 * radii e) before it leaves; 0 when p is outside. Branches grow to this
 * envelope, so crowns come out full and rounded. */
static float _to_envelope(v3 p, v3 d, v3 c, v3 e)
{
    v3 q = v3_make((p.x - c.x) / e.x, (p.y - c.y) / e.y, (p.z - c.z) / e.z);
    v3 k = v3_make(d.x / e.x, d.y / e.y, d.z / e.z);
    float a = v3_dot(k, k), b = 2.0f * v3_dot(q, k), cc = v3_dot(q, q) - 1.0f;
    float disc = b * b - 4.0f * a * cc;
    if (disc < 0.0f || cc > 0.0f) return 0.0f;
    return (-b + sqrtf(disc)) / (2.0f * a);
}

/* One branch and, at `depth` > 0, its side branches, growing toward the
 * envelope; leaf cards along the outer part and at every tip. */
typedef struct {
    v3 centre, radii;
    float card;       /* leaf card size */
    int sides;        /* of this branch's tube */
    int children;     /* side branches per branch at this depth */
    float droop;      /* radians of bend toward the ground */
} _crown;

static void _branch(_grow *g, const _crown *cr, v3 start, v3 dir, float radius, int depth, float phase, float *reach)
{
    sy_rng *r = g->r;
    float len = _to_envelope(start, dir, cr->centre, cr->radii) * _rr(r, 0.8f, 0.95f);
    if (len < 0.3f) len = 0.3f;
    int n = depth >= 2 ? 4 : 3;
    v3 sp[5];
    float rad[5];
    _spine(r, start, dir, len, n, v3_make(0, -1, 0), cr->droop * (depth == 0 ? 1.5f : 1.0f), 0.07f, sp);
    for (int k = 0; k <= n; k++) rad[k] = fmaxf(0.008f, radius * (1.0f - 0.75f * (float)k / (float)n));
    if (radius > 0.012f) _tube(g, sp, rad, n, depth >= 2 ? 6 : (depth == 1 ? 4 : 3), _BARK, 0.1f * (float)(3 - depth), 0.7f, phase);
    for (int k = 0; k <= n; k++) *reach = fmaxf(*reach, sqrtf(sp[k].x * sp[k].x + sp[k].z * sp[k].z));
    if (depth == 0) {
        _leafy(g, sp, n, 4, cr->card, phase);
        return;
    }
    _leafy(g, sp, n, 3, cr->card, phase);
    int kids = cr->children + (int)sy_rng_below(r, 3);
    for (int c = 0; c < kids; c++) {
        float t = 0.25f + 0.7f * ((float)c + _rr(r, 0, 1)) / (float)kids;
        float ft = t * (float)n;
        int i = (int)ft < n ? (int)ft : n - 1;
        v3 at = v3_lerp(sp[i], sp[i + 1], ft - (float)i);
        v3 along = v3_norm(v3_sub(sp[i + 1], sp[i]));
        v3 side = v3_rotate(v3_perp(along), along, _rr(r, 0, 2 * _PI));
        v3 out = v3_norm(v3_sub(at, cr->centre));
        v3 d = v3_norm(v3_add(v3_add(v3_scale(along, 0.55f), side), v3_scale(out, 0.5f)));
        _branch(g, cr, at, d, rad[i] * 0.55f, depth - 1, fmodf(phase + _rr(r, 0.1f, 0.4f), 1.0f), reach);
    }
}

/* The broadleaf tree: a trunk forking into limbs that branch twice toward a
 * rounded crown envelope, leaf clusters at every tip. */
static void _broadleaf(_grow *g, float height, float *trunk_radius, float *crown_radius)
{
    sy_rng *r = g->r;
    float r0 = height * _rr(r, 0.022f, 0.028f), fork = height * _rr(r, 0.30f, 0.40f);
    float crown_w = height * _rr(r, 0.34f, 0.42f);
    /* The envelope reaches a little below the fork, so limbs leaving it
     * sideways still have room to grow. */
    _crown cr = {v3_make(0, fork + 0.47f * (height - fork), 0),
                 v3_make(crown_w, 0.56f * (height - fork), crown_w * _rr(r, 0.85f, 1.15f)),
                 height * 0.16f, 0, 2, 0.25f};
    g->crown_c = cr.centre;
    g->crown_r = fmaxf(crown_w, cr.radii.y);
    v3 trunk[7];
    float tr[7];
    _spine(r, v3_make(0, 0, 0), v3_make(_rr(r, -0.05f, 0.05f), 1, _rr(r, -0.05f, 0.05f)), fork, 6, v3_make(0, 1, 0),
           0.0f, 0.03f, trunk);
    for (int i = 0; i <= 6; i++) tr[i] = r0 * (1.0f - 0.3f * (float)i / 6.0f) * (i == 0 ? 1.3f : 1.0f);
    _tube(g, trunk, tr, 6, 8, _BARK, 0.0f, 0.0f, 0.0f);
    int limbs = 3 + (int)sy_rng_below(r, 2);
    float phi = _rr(r, 0, 2 * _PI), reach = 0.0f;
    for (int l = 0; l < limbs; l++) {
        float a = phi + 2 * _PI * (float)l / (float)limbs + _rr(r, -0.3f, 0.3f);
        float tilt = _rr(r, 0.3f, 0.65f);
        v3 dir = v3_make(sinf(tilt) * cosf(a), cosf(tilt), sinf(tilt) * sinf(a));
        cr.children = 4;
        _branch(g, &cr, trunk[6], dir, tr[6] * 0.7f, 2, sy_rng_float(r), &reach);
    }
    /* A leader up the middle closes the top of the crown. */
    _branch(g, &cr, trunk[6], v3_make(_rr(r, -0.1f, 0.1f), 1, _rr(r, -0.1f, 0.1f)), tr[6] * 0.5f, 1,
            sy_rng_float(r), &reach);
    *trunk_radius = r0 * 1.3f;
    *crown_radius = reach + cr.card * 0.5f;
}

/* The shrub: stems from the ground branching into a dome of leaf cards. */
static void _shrub(_grow *g, float height, float *trunk_radius, float *crown_radius)
{
    sy_rng *r = g->r;
    float width = height * _rr(r, 0.6f, 0.8f);
    _crown cr = {v3_make(0, height * 0.42f, 0), v3_make(width, height * 0.58f, width * _rr(r, 0.8f, 1.2f)),
                 height * 0.42f, 0, 2, 0.2f};
    g->crown_c = cr.centre;
    g->crown_r = fmaxf(width, height * 0.5f);
    int stems = 5 + (int)sy_rng_below(r, 3);
    float reach = 0.0f;
    for (int s = 0; s < stems; s++) {
        float a = 2 * _PI * (float)s / (float)stems + _rr(r, -0.4f, 0.4f), tilt = _rr(r, 0.25f, 0.75f);
        v3 dir = v3_make(sinf(tilt) * cosf(a), cosf(tilt), sinf(tilt) * sinf(a));
        _branch(g, &cr, v3_make(0, 0, 0), dir, 0.03f, 1, sy_rng_float(r), &reach);
    }
    /* Low cards so the dome reaches the ground. */
    for (int k = 0; k < 6; k++) {
        float a = 2 * _PI * (float)k / 6.0f + _rr(r, -0.3f, 0.3f), d = width * _rr(r, 0.45f, 0.8f);
        v3 base = v3_make(cosf(a) * d * 0.6f, 0.0f, sinf(a) * d * 0.6f);
        v3 up = v3_norm(v3_make(cosf(a) * 0.6f, 1.0f, sinf(a) * 0.6f));
        _card(g, base, up, v3_make(-sinf(a), 0, cosf(a)), height * 0.55f, height * 0.5f, _FOLIAGE, 0.8f,
              sy_rng_float(r), 0.75f);
    }
    *trunk_radius = 0.12f * height;
    *crown_radius = fmaxf(width, reach);
}

/* Grass: crossed blade cards leaning out a little. */
static void _grass(_grow *g, float height, float *trunk_radius, float *crown_radius)
{
    sy_rng *r = g->r;
    float width = height * _rr(r, 1.1f, 1.5f);
    g->crown_c = v3_make(0, -height * 0.5f, 0);
    g->crown_r = height * 1.2f;
    float a0 = _rr(r, 0, _PI);
    for (int k = 0; k < 3; k++) {
        float a = a0 + _PI * (float)k / 3.0f + _rr(r, -0.2f, 0.2f);
        v3 across = v3_make(cosf(a), 0, sinf(a));
        v3 up = v3_norm(v3_make(_rr(r, -0.15f, 0.15f), 1.0f, _rr(r, -0.15f, 0.15f)));
        _card(g, v3_make(0, 0, 0), up, across, width, height * _rr(r, 0.85f, 1.1f), _FOLIAGE, 1.0f, sy_rng_float(r),
              0.6f);
    }
    *trunk_radius = 0.0f;
    *crown_radius = width * 0.5f;
}

/* ---- species ------------------------------------------------------------------ */

typedef struct {
    const char *name;
    veg_kind kind;
    float height_lo, height_hi;
    float length, damping, upper_weight, flutter;
} _builtin;

static const _builtin _builtins[] = {
    {"builtin:pine", VEG_TREE, 13.0f, 19.0f, 400.0f, 0.985f, 0.90f, 0.35f},
    {"builtin:broadleaf", VEG_TREE, 10.0f, 15.0f, 300.0f, 0.985f, 0.90f, 0.8f},
    {"builtin:shrub", VEG_SHRUB, 1.0f, 2.0f, 60.0f, 0.96f, 0.80f, 0.7f},
    {"builtin:grass", VEG_GROUND_COVER, 0.35f, 0.6f, 15.0f, 0.92f, 0.55f, 0.5f},
};

const char *const *veg_builtin_names(void)
{
    static const char *const names[] = {"builtin:pine", "builtin:broadleaf", "builtin:shrub", "builtin:grass", NULL};
    return names;
}

static const _builtin *_find_builtin(const char *model)
{
    for (size_t k = 0; k < sizeof _builtins / sizeof _builtins[0]; k++)
        if (strcmp(_builtins[k].name, model) == 0) return &_builtins[k];
    return NULL;
}

/* Defaults that depend on the model: pendulum, weights, flutter. */
void veg_builtin_defaults(veg_species_desc *d)
{
    const _builtin *b = _find_builtin(d->model ? d->model : "");
    if (!b) return;
    if (d->length == 0.0f) d->length = b->length;
    if (d->damping == 0.0f) d->damping = b->damping;
    if (d->upper_weight == 0.0f) d->upper_weight = b->upper_weight;
    if (d->flutter == 0.0f) d->flutter = b->flutter;
}

sy_status veg_builtin_create(const veg_species_desc *desc, veg_species *s, sy_error *err)
{
    const _builtin *b = _find_builtin(desc->model);
    if (!b) {
        char known[256] = "";
        for (const char *const *n = veg_builtin_names(); *n; n++) {
            size_t len = strlen(known);
            snprintf(known + len, sizeof known - len, "%s%s", len ? ", " : "", *n);
        }
        return sy_fail(err, SY_ERR_INPUT, "species %s: unknown model '%s' (built-in: %s)", desc->name, desc->model, known);
    }
    s->kind = b->kind;
    s->materials = sy_calloc(2, sizeof *s->materials);
    if (!s->materials) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    s->material_count = 2;
    snprintf(s->materials[0].name, sizeof s->materials[0].name, "bark");
    snprintf(s->materials[1].name, sizeof s->materials[1].name, "foliage");
    uint32_t tseed = (uint32_t)sy_hash64(desc->seed);
    float crop[4]; /* what the foliage texture kept of its canvas */
    sy_status st;
    if (b->kind == VEG_TREE && strcmp(b->name, "builtin:pine") == 0) {
        const float base[3] = {0.16f, 0.085f, 0.05f}, dark[3] = {0.035f, 0.02f, 0.015f};
        st = _bark(&s->materials[0], base, dark, 1.5f, tseed, err);
        if (st == SY_OK) st = _needles(&s->materials[1], tseed, crop, err);
    } else if (b->kind == VEG_TREE) {
        const float base[3] = {0.13f, 0.115f, 0.095f}, dark[3] = {0.04f, 0.035f, 0.03f};
        const float green[3] = {0.045f, 0.11f, 0.025f}, yellow[3] = {0.16f, 0.20f, 0.04f};
        st = _bark(&s->materials[0], base, dark, 0.7f, tseed, err);
        if (st == SY_OK) st = _leaf_cluster(&s->materials[1], 46, 62.0f, 20.0f, green, yellow, tseed, crop, err);
    } else if (b->kind == VEG_SHRUB) {
        const float base[3] = {0.10f, 0.08f, 0.06f}, dark[3] = {0.03f, 0.025f, 0.02f};
        const float green[3] = {0.03f, 0.085f, 0.03f}, yellow[3] = {0.09f, 0.15f, 0.03f};
        st = _bark(&s->materials[0], base, dark, 1.0f, tseed, err);
        if (st == SY_OK) st = _leaf_cluster(&s->materials[1], 90, 40.0f, 13.0f, green, yellow, tseed, crop, err);
    } else {
        const float base[3] = {0.05f, 0.08f, 0.02f}, dark[3] = {0.03f, 0.05f, 0.01f};
        st = _bark(&s->materials[0], base, dark, 1.0f, tseed, err);
        if (st == SY_OK) st = _blades(&s->materials[1], tseed, crop, err);
    }
    if (st) return st;

    s->variant_count = desc->variants;
    float trunk = 0.0f, crown = 0.0f;
    for (int v = 0; v < desc->variants && st == SY_OK; v++) {
        sy_rng r;
        sy_rng_init(&r, desc->seed, 0xb7a9c000ull + (unsigned)v);
        veg_build bld = {0};
        _grow g = {&bld, &r, v3_make(0, 0, 0), 1.0f, {crop[0], crop[1], crop[2], crop[3]}};
        float height = _rr(&r, b->height_lo, b->height_hi), tr = 0, cr = 0;
        if (b->kind == VEG_GROUND_COVER) _grass(&g, height, &tr, &cr);
        else if (b->kind == VEG_SHRUB) _shrub(&g, height, &tr, &cr);
        else if (strcmp(b->name, "builtin:pine") == 0) _pine(&g, height, &tr, &cr);
        else _broadleaf(&g, height, &tr, &cr);
        st = veg_build_finish(&bld, 2, &s->lod[v][0], err);
        veg_build_free(&bld);
        trunk = fmaxf(trunk, tr);
        crown = fmaxf(crown, cr);
    }
    s->trunk_radius = trunk;
    s->crown_radius = crown;
    return st;
}
