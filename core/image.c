#include "core/core.h"

#include <stdlib.h>
#include <string.h>

#include <stb_image.h>
#include <stb_image_write.h>

/* Defined in the stb library but only declared inside its implementation. */
extern unsigned char *stbi_zlib_compress(unsigned char *data, int data_len, int *out_len,
                                         int quality);
extern unsigned char *stbi_write_png_to_mem(const unsigned char *pixels, int stride_bytes, int x,
                                            int y, int n, int *out_len);

void sy_image_free(sy_image *img)
{
    if (!img) return;
    sy_free(img->pixels);
    img->pixels = NULL;
    img->width = img->height = img->channels = img->bits = 0;
}

sy_status sy_image_alloc(sy_image *img, int width, int height, int channels, int bits,
                         sy_error *err)
{
    memset(img, 0, sizeof *img);
    size_t px, bytes;
    if (width <= 0 || height <= 0 || channels < 1 || channels > 4 || (bits != 8 && bits != 16) ||
        !sy_size_mul((size_t)width, (size_t)height, &px) ||
        !sy_size_mul(px, (size_t)(channels * bits / 8), &bytes))
        return sy_fail(err, SY_ERR_INPUT, "image of %dx%d, %d channels, %d bits: invalid size",
                       width, height, channels, bits);
    img->pixels = sy_calloc(bytes, 1);
    if (!img->pixels)
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory for a %dx%d image", width, height);
    img->width = width;
    img->height = height;
    img->channels = channels;
    img->bits = bits;
    return SY_OK;
}

sy_status sy_image_load_memory(const void *data, size_t size, const char *name,
                               int want_channels, sy_image *out, sy_error *err)
{
    memset(out, 0, sizeof *out);
    if (size == 0) return sy_fail(err, SY_ERR_INPUT, "%s: empty file", name);
    if (size > (size_t)INT32_MAX) return sy_fail(err, SY_ERR_INPUT, "%s: file too large", name);
    const stbi_uc *buf = data;
    int len = (int)size, w, h, comp;
    if (!stbi_info_from_memory(buf, len, &w, &h, &comp))
        return sy_fail(err, SY_ERR_INPUT, "%s: not a readable image (%s)", name,
                       stbi_failure_reason());
    int is16 = stbi_is_16_bit_from_memory(buf, len);
    /* stb counts decoded bytes in an int: stay well inside it. */
    int most = comp > want_channels ? comp : want_channels;
    if ((double)w * (double)h * (double)most * (is16 ? 2.0 : 1.0) > 1073741824.0)
        return sy_fail(err, SY_ERR_INPUT, "%s: a %dx%d image of %d %d-bit channels is too large (over 1 GiB decoded)",
                       name, w, h, comp, is16 ? 16 : 8);
    void *px = is16 ? (void *)stbi_load_16_from_memory(buf, len, &w, &h, &comp, want_channels)
                    : (void *)stbi_load_from_memory(buf, len, &w, &h, &comp, want_channels);
    if (!px)
        return sy_fail(err, SY_ERR_INPUT, "%s: corrupt or truncated image (%s)", name,
                       stbi_failure_reason());
    int channels = want_channels ? want_channels : comp;
    sy_status st = sy_image_alloc(out, w, h, channels, is16 ? 16 : 8, err);
    if (st == SY_OK)
        memcpy(out->pixels, px, (size_t)w * (size_t)h * (size_t)channels * (is16 ? 2u : 1u));
    stbi_image_free(px);
    return st;
}

sy_status sy_image_load(const char *path, int want_channels, sy_image *out, sy_error *err)
{
    void *data;
    size_t size;
    memset(out, 0, sizeof *out);
    sy_status st = sy_file_read(path, &data, &size, err);
    if (st) return st;
    st = sy_image_load_memory(data, size, path, want_channels, out, err);
    sy_free(data);
    return st;
}

static uint32_t _sy_crc32(uint32_t crc, const unsigned char *p, size_t n)
{
    crc = ~crc;
    while (n--) {
        crc ^= *p++;
        for (int k = 0; k < 8; k++) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
    }
    return ~crc;
}

static void _sy_put32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v >> 24);
    p[1] = (unsigned char)(v >> 16);
    p[2] = (unsigned char)(v >> 8);
    p[3] = (unsigned char)v;
}

/* Writes one PNG chunk at p and returns the end of it. */
static unsigned char *_sy_png_chunk(unsigned char *p, const char *type, const unsigned char *data, uint32_t n)
{
    _sy_put32(p, n);
    memcpy(p + 4, type, 4);
    if (n) memcpy(p + 8, data, n);
    _sy_put32(p + 8 + n, _sy_crc32(0, p + 4, 4 + (size_t)n));
    return p + 12 + n;
}

/* stb_image_write only writes 8-bit PNGs; 16-bit grey is written here with
 * stb's deflate: one unfiltered scanline per row, big-endian samples. */
static unsigned char *_sy_png16_idat(const sy_image *img, int *out_len)
{
    size_t row = (size_t)img->width * 2u + 1u;
    size_t total = row * (size_t)img->height;
    if (total > (size_t)INT32_MAX) return NULL;
    unsigned char *raw = sy_malloc(total);
    if (!raw) return NULL;
    const uint16_t *src = img->pixels;
    for (int y = 0; y < img->height; y++) {
        unsigned char *d = raw + row * (size_t)y;
        *d++ = 0;
        for (int x = 0; x < img->width; x++) {
            uint16_t v = src[(size_t)y * (size_t)img->width + (size_t)x];
            *d++ = (unsigned char)(v >> 8);
            *d++ = (unsigned char)v;
        }
    }
    unsigned char *z = stbi_zlib_compress(raw, (int)total, out_len, 8);
    sy_free(raw);
    return z;
}

sy_status sy_image_encode_png(const sy_image *img, void **out, size_t *out_size, sy_error *err)
{
    *out = NULL;
    *out_size = 0;
    if (!img->pixels || img->width <= 0 || img->height <= 0)
        return sy_fail(err, SY_ERR_INPUT, "cannot encode an empty image");
    int ok_format = (img->bits == 8 && img->channels >= 1 && img->channels <= 4) ||
                    (img->bits == 16 && img->channels == 1);
    if (!ok_format)
        return sy_fail(err, SY_ERR_INPUT, "cannot encode a %d-bit %d-channel PNG", img->bits, img->channels);
    int len = 0;
    if (img->bits == 8) {
        unsigned char *png = stbi_write_png_to_mem(img->pixels, img->width * img->channels, img->width,
                                                   img->height, img->channels, &len);
        if (!png) return sy_fail(err, SY_ERR_RUNTIME, "PNG encoding failed");
        *out = sy_malloc((size_t)len);
        if (*out) memcpy(*out, png, (size_t)len);
        free(png);
        if (!*out) return sy_fail(err, SY_ERR_RUNTIME, "out of memory encoding a PNG");
        *out_size = (size_t)len;
        return SY_OK;
    }
    unsigned char *z = _sy_png16_idat(img, &len);
    if (!z) return sy_fail(err, SY_ERR_RUNTIME, "PNG encoding failed");
    size_t total = 8 + (12 + 13) + (12 + (size_t)len) + 12;
    unsigned char *png = sy_malloc(total), *p = png;
    if (!png) {
        free(z);
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory encoding a PNG");
    }
    static const unsigned char sig[8] = {137, 80, 78, 71, 13, 10, 26, 10};
    unsigned char ihdr[13];
    _sy_put32(ihdr, (uint32_t)img->width);
    _sy_put32(ihdr + 4, (uint32_t)img->height);
    ihdr[8] = 16; /* bit depth */
    ihdr[9] = 0;  /* greyscale */
    ihdr[10] = ihdr[11] = ihdr[12] = 0;
    memcpy(p, sig, 8);
    p += 8;
    p = _sy_png_chunk(p, "IHDR", ihdr, 13);
    p = _sy_png_chunk(p, "IDAT", z, (uint32_t)len);
    p = _sy_png_chunk(p, "IEND", NULL, 0);
    free(z);
    *out = png;
    *out_size = (size_t)(p - png);
    return SY_OK;
}

sy_status sy_image_write_png(const char *path, const sy_image *img, sy_error *err)
{
    void *png;
    size_t n;
    sy_error local = {0};
    sy_status st = sy_image_encode_png(img, &png, &n, &local);
    if (st) return sy_fail(err, st, "%s: %s", path, local.msg);
    st = sy_file_write_atomic(path, png, n, err);
    sy_free(png);
    return st;
}
