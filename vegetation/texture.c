#include "veg_internal.h"

#include <math.h>
#include <string.h>

void veg_texture_free(veg_texture *t)
{
    if (!t) return;
    sy_free(t->pixels);
    memset(t, 0, sizeof *t);
}

static float _coverage(const unsigned char *px, size_t n, float scale)
{
    size_t pass = 0;
    for (size_t k = 0; k < n; k++) pass += (float)px[4 * k + 3] * scale >= 127.5f;
    return n ? (float)pass / (float)n : 0.0f;
}

float veg_texture_coverage(const veg_texture *t, int level)
{
    if (level < 0 || level >= t->levels) return 0.0f;
    int w = t->width >> level, h = t->height >> level;
    w = w > 0 ? w : 1;
    h = h > 0 ? h : 1;
    return _coverage(t->pixels + t->offset[level], (size_t)w * (size_t)h, 1.0f);
}

/* Colour under fully transparent texels is invisible at full size but
 * bleeds in under bilinear filtering; fill it from opaque neighbours. */
static void _dilate(unsigned char *px, int w, int h)
{
    unsigned char *known = sy_malloc((size_t)w * (size_t)h);
    if (!known) return;
    for (size_t k = 0; k < (size_t)w * (size_t)h; k++) known[k] = px[4 * k + 3] > 0;
    for (int pass = 0; pass < 8; pass++) {
        int changed = 0;
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w; x++) {
                size_t k = (size_t)y * (size_t)w + (size_t)x;
                if (known[k]) continue;
                int sum[3] = {0, 0, 0}, n = 0;
                for (int dy = -1; dy <= 1; dy++)
                    for (int dx = -1; dx <= 1; dx++) {
                        int xx = x + dx, yy = y + dy;
                        if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
                        size_t j = (size_t)yy * (size_t)w + (size_t)xx;
                        if (known[j] != 1) continue;
                        for (int c = 0; c < 3; c++) sum[c] += px[4 * j + (size_t)c];
                        n++;
                    }
                if (n) {
                    for (int c = 0; c < 3; c++) px[4 * k + (size_t)c] = (unsigned char)(sum[c] / n);
                    known[k] = 2; /* filled this pass: a source from the next pass on */
                    changed = 1;
                }
            }
        for (size_t k = 0; k < (size_t)w * (size_t)h; k++) known[k] = known[k] ? 1 : 0;
        if (!changed) break;
    }
    sy_free(known);
}

sy_status veg_texture_from_image(const sy_image *rgba, int alpha_cutout, veg_texture *out, sy_error *err)
{
    memset(out, 0, sizeof *out);
    if (rgba->channels != 4 || rgba->bits != 8 || rgba->width < 1 || rgba->height < 1)
        return sy_fail(err, SY_ERR_INPUT, "texture: need an 8-bit RGBA image");
    int levels = 1;
    for (int w = rgba->width, h = rgba->height; (w > 1 || h > 1) && levels < 16; levels++) {
        w = w > 1 ? w / 2 : 1;
        h = h > 1 ? h / 2 : 1;
    }
    size_t total = 0;
    for (int l = 0, w = rgba->width, h = rgba->height; l < levels; l++) {
        out->offset[l] = total;
        total += 4 * (size_t)w * (size_t)h;
        w = w > 1 ? w / 2 : 1;
        h = h > 1 ? h / 2 : 1;
    }
    out->pixels = sy_malloc(total);
    if (!out->pixels) return sy_fail(err, SY_ERR_RUNTIME, "out of memory for a %dx%d texture", rgba->width, rgba->height);
    out->width = rgba->width;
    out->height = rgba->height;
    out->levels = levels;
    memcpy(out->pixels, rgba->pixels, 4 * (size_t)rgba->width * (size_t)rgba->height);
    if (alpha_cutout) _dilate(out->pixels, rgba->width, rgba->height);
    float cover0 = _coverage(out->pixels, (size_t)rgba->width * (size_t)rgba->height, 1.0f);

    int pw = rgba->width, ph = rgba->height;
    for (int l = 1; l < levels; l++) {
        int w = pw > 1 ? pw / 2 : 1, h = ph > 1 ? ph / 2 : 1;
        const unsigned char *src = out->pixels + out->offset[l - 1];
        unsigned char *dst = out->pixels + out->offset[l];
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w; x++) {
                /* Colour averaged by alpha, so clear texels do not darken edges. */
                float c[3] = {0, 0, 0}, plain[3] = {0, 0, 0}, a = 0.0f;
                int n = 0;
                for (int dy = 0; dy < 2; dy++)
                    for (int dx = 0; dx < 2; dx++) {
                        int sx = 2 * x + dx < pw ? 2 * x + dx : pw - 1, sy = 2 * y + dy < ph ? 2 * y + dy : ph - 1;
                        const unsigned char *p = src + 4 * ((size_t)sy * (size_t)pw + (size_t)sx);
                        float pa = (float)p[3];
                        for (int k = 0; k < 3; k++) c[k] += (float)p[k] * pa, plain[k] += (float)p[k];
                        a += pa;
                        n++;
                    }
                unsigned char *d = dst + 4 * ((size_t)y * (size_t)w + (size_t)x);
                for (int k = 0; k < 3; k++)
                    d[k] = (unsigned char)lrintf(a > 0.0f ? c[k] / a : plain[k] / (float)n);
                d[3] = (unsigned char)lrintf(a / (float)n);
            }
        if (alpha_cutout && cover0 > 0.0f) {
            /* Scale alpha so this level passes the test as often as level 0. */
            size_t count = (size_t)w * (size_t)h;
            float lo = 0.0f, hi = 8.0f;
            for (int it = 0; it < 20; it++) {
                float mid = 0.5f * (lo + hi);
                if (_coverage(dst, count, mid) < cover0) lo = mid;
                else hi = mid;
            }
            float s = 0.5f * (lo + hi);
            for (size_t k = 0; k < count; k++) {
                float v = (float)dst[4 * k + 3] * s;
                dst[4 * k + 3] = (unsigned char)(v > 255.0f ? 255 : lrintf(v));
            }
        }
        pw = w;
        ph = h;
    }
    return SY_OK;
}
