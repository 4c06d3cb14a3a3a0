#include "core/core.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* stb_image and stb_image_write are compiled here, static to this file:
 * sylva exports none of their names (a program with its own stb links
 * beside it, shared or static), and sanitizer builds check the code that
 * reads users' files along with ours. Only the formats sy_image_load
 * accepts are compiled in; nothing here reads or writes through stdio.
 * JPEG is read by libjpeg-turbo instead: stb_image 2.27 shifts out of
 * range on corrupt entropy-coded data (undefined behaviour that fuzzing
 * finds in a second), fixed only in releases Debian 12 does not ship. */
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#define STBI_ONLY_TGA
#define STBI_ONLY_BMP
#define STBI_NO_STDIO
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBI_WRITE_NO_STDIO
/* stb leaves functions this file does not call, and 2.27 declares one it
 * never defines; GCC tells of them at the end of the file. */
#pragma GCC diagnostic ignored "-Wunused-function"
#include <stb_image.h>
#include <stb_image_write.h>
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wmissing-braces"
#include <stb_easy_font.h>
#pragma GCC diagnostic pop
#include <turbojpeg.h>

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

/* ---- reading: the format the name says, checked before stb sees it ------ */

typedef enum { _SY_FMT_PNG, _SY_FMT_JPEG, _SY_FMT_TGA, _SY_FMT_BMP } _sy_format;

static const char *const _sy_format_name[] = {"PNG", "JPEG", "TGA", "BMP"};

static uint32_t _sy_be32(const unsigned char *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

static uint32_t _sy_le32(const unsigned char *p)
{
    return (uint32_t)p[3] << 24 | (uint32_t)p[2] << 16 | (uint32_t)p[1] << 8 | p[0];
}

static unsigned _sy_le16(const unsigned char *p) { return (unsigned)p[1] << 8 | p[0]; }

static const unsigned char _sy_png_sig[8] = {137, 80, 78, 71, 13, 10, 26, 10};

/* The format a file of this name must hold: by its extension, or by its
 * signature when the name has none (an image embedded in a model). TGA
 * has no signature, so only a name ending in .tga makes a TGA. */
static sy_status _sy_format_of(const unsigned char *p, size_t n, const char *name, _sy_format *out,
                               sy_error *err)
{
    char ext[16];
    sy_path_ext(name, ext, sizeof ext);
    int png = n >= 8 && memcmp(p, _sy_png_sig, 8) == 0;
    int jpeg = n >= 3 && p[0] == 0xff && p[1] == 0xd8 && p[2] == 0xff;
    int bmp = n >= 2 && p[0] == 'B' && p[1] == 'M';
    _sy_format f;
    if (strcmp(ext, "png") == 0) f = _SY_FMT_PNG;
    else if (strcmp(ext, "jpg") == 0 || strcmp(ext, "jpeg") == 0) f = _SY_FMT_JPEG;
    else if (strcmp(ext, "tga") == 0) f = _SY_FMT_TGA;
    else if (strcmp(ext, "bmp") == 0) f = _SY_FMT_BMP;
    else if (ext[0])
        return sy_fail(err, SY_ERR_INPUT, "%s: unsupported image format '.%s' (expected .png, .jpg, .jpeg, .tga or .bmp)",
                       name, ext);
    else if (png || jpeg || bmp) f = png ? _SY_FMT_PNG : jpeg ? _SY_FMT_JPEG : _SY_FMT_BMP;
    else return sy_fail(err, SY_ERR_INPUT, "%s: not a PNG, JPEG or BMP image (no known signature)", name);
    /* A TGA's second and third bytes are its colour-map and image types,
     * which no other format's signature can match. */
    int tga = n >= 18 && p[1] <= 1 &&
              (p[2] == 1 || p[2] == 2 || p[2] == 3 || p[2] == 9 || p[2] == 10 || p[2] == 11);
    int ok = f == _SY_FMT_PNG ? png : f == _SY_FMT_JPEG ? jpeg : f == _SY_FMT_BMP ? bmp : tga;
    if (!ok)
        return sy_fail(err, SY_ERR_INPUT, "%s: not a %s file (%s)", name, _sy_format_name[f],
                       f == _SY_FMT_TGA ? "no TGA header" : "it does not start with the signature of one");
    *out = f;
    return SY_OK;
}

/* PNG CRC-32, four bits at a time. */
static uint32_t _sy_crc32(uint32_t crc, const unsigned char *p, size_t n)
{
    static const uint32_t t[16] = {0x00000000, 0x1db71064, 0x3b6e20c8, 0x26d930ac, 0x76dc4190, 0x6b6b51f4,
                                   0x4db26158, 0x5005713c, 0xedb88320, 0xf00f9344, 0xd6d6a3e8, 0xcb61b38c,
                                   0x9b64c2b0, 0x86d3d2d4, 0xa00ae278, 0xbdbdf21c};
    crc = ~crc;
    while (n--) {
        crc ^= *p++;
        crc = (crc >> 4) ^ t[crc & 15];
        crc = (crc >> 4) ^ t[crc & 15];
    }
    return ~crc;
}

/* The chunk stream from IHDR to IEND, whole, with intact critical chunks.
 * Counts the empty IDAT chunks, which stb must not see (it adds their
 * zero length to a null buffer). */
static sy_status _sy_png_check(const unsigned char *p, size_t n, const char *name, int *empty_idat,
                               sy_error *err)
{
    size_t pos = 8;
    int idat = 0;
    *empty_idat = 0;
    for (int k = 0;; k++) {
        if (n - pos < 12)
            return sy_fail(err, SY_ERR_INPUT, "%s: corrupt or truncated PNG: the chunks stop at byte %zu before IEND",
                           name, pos);
        uint32_t len = _sy_be32(p + pos);
        const unsigned char *type = p + pos + 4;
        if (len > 0x7fffffffu || n - pos - 12 < len)
            return sy_fail(err, SY_ERR_INPUT, "%s: corrupt or truncated PNG: chunk %d at byte %zu claims %u bytes, %zu remain",
                           name, k + 1, pos, (unsigned)len, n - pos - 12);
        for (int c = 0; c < 4; c++)
            if (!((type[c] | 32) >= 'a' && (type[c] | 32) <= 'z'))
                return sy_fail(err, SY_ERR_INPUT, "%s: corrupt PNG: chunk %d at byte %zu has no valid type", name,
                               k + 1, pos);
        if (k == 0 && (memcmp(type, "IHDR", 4) != 0 || len != 13))
            return sy_fail(err, SY_ERR_INPUT, "%s: corrupt PNG: it does not start with an IHDR chunk", name);
        /* IEND carries nothing a wrong CRC could have spoilt; some writers
         * leave it zero (the SRTM crop in the README's DEM example). */
        int is_iend = memcmp(type, "IEND", 4) == 0 && len == 0;
        if (!(type[0] & 32) && !is_iend && _sy_crc32(0, type, 4 + (size_t)len) != _sy_be32(type + 4 + len))
            return sy_fail(err, SY_ERR_INPUT, "%s: corrupt PNG: chunk %.4s at byte %zu fails its CRC", name,
                           (const char *)type, pos);
        if (memcmp(type, "IDAT", 4) == 0) {
            idat++;
            if (len == 0) (*empty_idat)++;
        }
        if (memcmp(type, "IEND", 4) == 0) {
            if (idat == *empty_idat)
                return sy_fail(err, SY_ERR_INPUT, "%s: corrupt PNG: no image data (IDAT) before IEND", name);
            return SY_OK;
        }
        pos += 12 + (size_t)len;
    }
}

/* A copy without the empty IDAT chunks (stb ignores the CRCs). */
static unsigned char *_sy_png_drop_empty_idat(const unsigned char *p, size_t n, size_t *out_n)
{
    unsigned char *q = sy_malloc(n);
    if (!q) return NULL;
    memcpy(q, p, 8);
    size_t pos = 8, w = 8;
    for (;;) {
        uint32_t len = _sy_be32(p + pos);
        size_t whole = 12 + (size_t)len;
        if (len || memcmp(p + pos + 4, "IDAT", 4) != 0) {
            memcpy(q + w, p + pos, whole);
            w += whole;
        }
        if (memcmp(p + pos + 4, "IEND", 4) == 0) break;
        pos += whole;
    }
    *out_n = w;
    return q;
}

/* Blocks of 8x8 samples a frame header asks for (0 when it makes no sense;
 * stb refuses those headers itself). */
static double _sy_jpeg_blocks(const unsigned char *seg, size_t len)
{
    if (len < 8) return 0.0;
    unsigned y = (unsigned)seg[3] << 8 | seg[4], x = (unsigned)seg[5] << 8 | seg[6], nf = seg[7];
    if (nf == 0 || len < 8 + 3 * (size_t)nf) return 0.0;
    unsigned hmax = 0, vmax = 0;
    for (unsigned c = 0; c < nf; c++) {
        unsigned h = seg[9 + 3 * c] >> 4, v = seg[9 + 3 * c] & 15u;
        if (!h || !v) return 0.0;
        hmax = h > hmax ? h : hmax;
        vmax = v > vmax ? v : vmax;
    }
    double blocks = 0.0;
    for (unsigned c = 0; c < nf; c++) {
        unsigned h = seg[9 + 3 * c] >> 4, v = seg[9 + 3 * c] & 15u;
        double cx = ceil(ceil((double)x * h / hmax) / 8.0), cy = ceil(ceil((double)y * v / vmax) / 8.0);
        blocks += cx * cy;
    }
    return blocks;
}

/* The whole marker stream, from the start of image to its end, scans
 * included, before anything is allocated for the pixels: a JPEG cut
 * short, or with less coded data than one bit per block of its frame (no
 * encoder spends less; a few bytes claiming 15000x15000 would otherwise be
 * decoded to grey), is refused. The decoder checks the tables itself. */
static sy_status _sy_jpeg_check(const unsigned char *p, size_t n, const char *name, sy_error *err)
{
    size_t pos = 2, coded = 0, scans = 0;
    double blocks = 0.0;
    for (;;) {
        /* Fill bytes, and stray bytes before a marker (which decoders skip). */
        while (pos + 1 < n && (p[pos] != 0xff || p[pos + 1] == 0xff || p[pos + 1] == 0)) pos++;
        if (pos + 2 > n)
            return sy_fail(err, SY_ERR_INPUT, "%s: corrupt or truncated JPEG: no end-of-image marker", name);
        unsigned m = p[pos + 1];
        if (m == 0xd9) break;
        if (m == 0x01 || (m >= 0xd0 && m <= 0xd8)) {
            pos += 2;
            continue;
        }
        if (n - pos < 4)
            return sy_fail(err, SY_ERR_INPUT, "%s: corrupt or truncated JPEG: no end-of-image marker", name);
        size_t len = (size_t)p[pos + 2] << 8 | p[pos + 3];
        if (len < 2 || len > n - pos - 2)
            return sy_fail(err, SY_ERR_INPUT, "%s: corrupt or truncated JPEG: segment at byte %zu claims %zu bytes",
                           name, pos, len);
        if (m >= 0xc0 && m <= 0xcf && m != 0xc4 && m != 0xc8 && m != 0xcc && blocks == 0.0)
            blocks = _sy_jpeg_blocks(p + pos + 2, len);
        pos += 2 + len;
        /* A progressive file has a dozen scans; thousands of tiny ones would
         * each pass over the whole image. */
        if (m == 0xda && ++scans > 500)
            return sy_fail(err, SY_ERR_INPUT, "%s: corrupt JPEG: more than 500 scans", name);
        if (m == 0xda) { /* coded data runs to the next marker that is not a restart */
            size_t start = pos;
            while (pos + 1 < n && !(p[pos] == 0xff && p[pos + 1] != 0 && !(p[pos + 1] >= 0xd0 && p[pos + 1] <= 0xd7)))
                pos++;
            coded += pos - start;
        }
    }
    if ((double)coded * 8.0 < blocks)
        return sy_fail(err, SY_ERR_INPUT, "%s: corrupt or truncated JPEG: %zu bytes of image data for %.0f blocks",
                       name, coded, blocks);
    return SY_OK;
}

/* The pixel rows stb reads, from the header's offset (stb fills missing
 * bytes with zeros). */
static sy_status _sy_bmp_check(const unsigned char *p, size_t n, const char *name, sy_error *err)
{
    if (n < 26) return sy_fail(err, SY_ERR_INPUT, "%s: truncated BMP: %zu bytes is less than its header", name, n);
    uint32_t offset = _sy_le32(p + 10), hsz = _sy_le32(p + 14);
    if (hsz != 12 && n < 34)
        return sy_fail(err, SY_ERR_INPUT, "%s: truncated BMP: %zu bytes is less than its header", name, n);
    uint64_t w, h, bpp, compression = 0;
    if (hsz == 12) {
        w = _sy_le16(p + 18), h = _sy_le16(p + 20), bpp = _sy_le16(p + 24);
    } else {
        int32_t sh = (int32_t)_sy_le32(p + 22);
        w = _sy_le32(p + 18), bpp = _sy_le16(p + 28), compression = _sy_le32(p + 30);
        h = sh < 0 ? (uint64_t)(-(int64_t)sh) : (uint64_t)sh;
    }
    if (compression != 0 && compression != 3)
        return sy_fail(err, SY_ERR_INPUT, "%s: unsupported BMP compression %llu (only uncompressed BMPs are read)",
                       name, (unsigned long long)compression);
    double need = (double)offset + ceil((double)w * (double)bpp / 32.0) * 4.0 * (double)h;
    if (need > (double)n)
        return sy_fail(err, SY_ERR_INPUT, "%s: truncated BMP: its pixels need %.0f bytes, the file has %zu", name,
                       need, n);
    return SY_OK;
}

/* Enough bytes for every pixel, walking the run-length packets if any
 * (stb reads zeros past the end). */
static sy_status _sy_tga_check(const unsigned char *p, size_t n, const char *name, sy_error *err)
{
    unsigned indexed = p[1], type = p[2], w = _sy_le16(p + 12), h = _sy_le16(p + 14);
    size_t px_bytes = ((size_t)p[16] + 7) / 8;
    size_t pos = 18 + (size_t)p[0];
    if (indexed) pos += _sy_le16(p + 3) + (size_t)_sy_le16(p + 5) * (((size_t)p[7] + 7) / 8);
    uint64_t total = (uint64_t)w * h;
    if (type < 8) {
        if (pos <= n && total * px_bytes <= n - pos) return SY_OK;
    } else {
        uint64_t done = 0;
        while (done < total && pos < n) {
            unsigned cmd = p[pos++];
            size_t run = (cmd & 127u) + 1u, bytes = cmd & 128u ? px_bytes : run * px_bytes;
            if (bytes > n - pos) break;
            pos += bytes;
            done += run;
        }
        if (done >= total) return SY_OK;
    }
    return sy_fail(err, SY_ERR_INPUT, "%s: truncated TGA: the file ends before its %ux%u pixels", name, w, h);
}

/* Whether libjpeg's warning left the pixels made up: data that ran out or
 * a corrupt code (decoded as grey or garbage past it). Stray bytes between
 * segments, odd scan parameters or a newer JFIF version are only told. */
static int _sy_jpeg_warning_fatal(tjhandle tj)
{
    if (tjGetErrorCode(tj) != TJERR_WARNING) return 1;
    const char *w = tjGetErrorStr2(tj);
    return strstr(w, "remature end") || strstr(w, "Huffman") || strstr(w, "resync") || strstr(w, "too many");
}

/* A JPEG's sides and channels (1 grey, 3 colour) from its header, and
 * with `px` its pixels decoded to `want` channels (1, 3 or 4; alpha
 * opaque) into px, w * h * want bytes. */
static sy_status _sy_jpeg_decode(const unsigned char *p, size_t n, const char *name, int want, unsigned char *px,
                                 int *w, int *h, int *comp, sy_error *err)
{
    tjhandle tj = tjInitDecompress();
    if (!tj) return sy_fail(err, SY_ERR_RUNTIME, "%s: cannot start the JPEG decoder", name);
    int sub = 0, space = 0;
    sy_status st = SY_OK;
    if (tjDecompressHeader3(tj, p, (unsigned long)n, w, h, &sub, &space) && _sy_jpeg_warning_fatal(tj))
        st = sy_fail(err, SY_ERR_INPUT, "%s: not a readable JPEG (%s)", name, tjGetErrorStr2(tj));
    else if (space == TJCS_CMYK || space == TJCS_YCCK)
        st = sy_fail(err, SY_ERR_INPUT, "%s: a CMYK JPEG; save it as RGB", name);
    else if (*w <= 0 || *h <= 0)
        st = sy_fail(err, SY_ERR_INPUT, "%s: corrupt JPEG: its frame is %dx%d", name, *w, *h);
    *comp = space == TJCS_GRAY ? 1 : 3;
    if (st == SY_OK && px) {
        int pf = want == 1 ? TJPF_GRAY : want == 4 ? TJPF_RGBA : TJPF_RGB;
        if (tjDecompress2(tj, p, (unsigned long)n, px, *w, 0, *h, pf, 0) && _sy_jpeg_warning_fatal(tj))
            st = sy_fail(err, SY_ERR_INPUT, "%s: corrupt or truncated JPEG (%s)", name, tjGetErrorStr2(tj));
    }
    tjDestroy(tj);
    return st;
}

typedef struct {
    _sy_format format;
    int width, height, comp, is16, empty_idat;
} _sy_header;

/* Everything short of decoding: the format, that the data is whole, the
 * sides from the header and a decoded size stb can hold (with
 * want_channels per pixel). */
static sy_status _sy_image_check(const unsigned char *p, size_t n, const char *name, int want_channels,
                                 _sy_header *hd, sy_error *err)
{
    memset(hd, 0, sizeof *hd);
    if (n == 0) return sy_fail(err, SY_ERR_INPUT, "%s: empty file", name);
    if (n > (size_t)INT32_MAX) return sy_fail(err, SY_ERR_INPUT, "%s: file too large", name);
    sy_status st = _sy_format_of(p, n, name, &hd->format, err);
    if (st) return st;
    /* The structure first: the header readers trust it. */
    switch (hd->format) {
    case _SY_FMT_PNG: st = _sy_png_check(p, n, name, &hd->empty_idat, err); break;
    case _SY_FMT_JPEG: st = _sy_jpeg_check(p, n, name, err); break;
    case _SY_FMT_BMP: st = _sy_bmp_check(p, n, name, err); break;
    case _SY_FMT_TGA: st = _sy_tga_check(p, n, name, err); break;
    }
    if (st) return st;
    if (hd->format == _SY_FMT_JPEG) {
        st = _sy_jpeg_decode(p, n, name, 0, NULL, &hd->width, &hd->height, &hd->comp, err);
        if (st) return st;
    } else if (!stbi_info_from_memory(p, (int)n, &hd->width, &hd->height, &hd->comp))
        return sy_fail(err, SY_ERR_INPUT, "%s: not a readable %s (%s)", name, _sy_format_name[hd->format],
                       stbi_failure_reason());
    hd->is16 = hd->format == _SY_FMT_PNG && stbi_is_16_bit_from_memory(p, (int)n);
    /* stb counts decoded bytes in an int: stay well inside it. */
    int most = hd->comp > want_channels ? hd->comp : want_channels;
    if ((double)hd->width * (double)hd->height * (double)most * (hd->is16 ? 2.0 : 1.0) > 1073741824.0)
        return sy_fail(err, SY_ERR_INPUT, "%s: a %dx%d image of %d %d-bit channels is too large (over 1 GiB decoded)",
                       name, hd->width, hd->height, hd->comp, hd->is16 ? 16 : 8);
    return SY_OK;
}

sy_status sy_image_info_memory(const void *data, size_t size, const char *name, sy_image *out,
                               sy_error *err)
{
    memset(out, 0, sizeof *out);
    _sy_header hd;
    sy_status st = _sy_image_check(data, size, name, 0, &hd, err);
    if (st) return st;
    out->width = hd.width;
    out->height = hd.height;
    out->channels = hd.comp;
    out->bits = hd.is16 ? 16 : 8;
    return SY_OK;
}

sy_status sy_image_load_memory(const void *data, size_t size, const char *name,
                               int want_channels, sy_image *out, sy_error *err)
{
    memset(out, 0, sizeof *out);
    _sy_header hd;
    sy_status st = _sy_image_check(data, size, name, want_channels, &hd, err);
    if (st) return st;
    int w = hd.width, h = hd.height, comp = hd.comp, is16 = hd.is16;
    const stbi_uc *buf = data;
    size_t len = size;
    unsigned char *compact = NULL;
    if (hd.empty_idat) {
        compact = _sy_png_drop_empty_idat(buf, size, &len);
        if (!compact) return sy_fail(err, SY_ERR_RUNTIME, "%s: out of memory", name);
        buf = compact;
    }
    if (hd.format == _SY_FMT_JPEG) {
        /* Two channels (grey and alpha) are decoded as grey and spread. */
        int want = want_channels ? want_channels : comp, tj = want == 2 ? 1 : want;
        st = sy_image_alloc(out, w, h, want, 8, err);
        if (st == SY_OK) st = _sy_jpeg_decode(buf, len, name, tj, out->pixels, &w, &h, &comp, err);
        if (st) {
            sy_image_free(out);
            return st;
        }
        unsigned char *q = out->pixels;
        if (want == 2)
            for (size_t k = (size_t)w * (size_t)h; k-- > 0;) q[2 * k] = q[k], q[2 * k + 1] = 255;
        return SY_OK;
    }
    int dw, dh;
    void *px = is16 ? (void *)stbi_load_16_from_memory(buf, (int)len, &dw, &dh, &comp, want_channels)
                    : (void *)stbi_load_from_memory(buf, (int)len, &dw, &dh, &comp, want_channels);
    sy_free(compact);
    if (!px)
        return sy_fail(err, SY_ERR_INPUT, "%s: corrupt or truncated %s (%s)", name, _sy_format_name[hd.format],
                       stbi_failure_reason());
    if (dw != w || dh != h) {
        stbi_image_free(px);
        return sy_fail(err, SY_ERR_INPUT, "%s: corrupt %s: its header says %dx%d, its data %dx%d", name,
                       _sy_format_name[hd.format], w, h, dw, dh);
    }
    int channels = want_channels ? want_channels : comp;
    st = sy_image_alloc(out, w, h, channels, is16 ? 16 : 8, err);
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

/* ---- boxes and text drawn into images ----------------------------------------- */

void sy_image_fill(sy_image *img, float x0, float y0, float x1, float y1, const unsigned char rgb[3], float alpha)
{
    if (!img || !img->pixels || img->bits != 8 || img->channels < 3) return;
    int a = (int)fminf(fmaxf(floorf(x0), 0.0f), (float)img->width), b = (int)fmaxf(fminf(ceilf(x1), (float)img->width), 0.0f);
    int c = (int)fminf(fmaxf(floorf(y0), 0.0f), (float)img->height), d = (int)fmaxf(fminf(ceilf(y1), (float)img->height), 0.0f);
    unsigned char *px = img->pixels;
    for (int y = c; y < d; y++)
        for (int x = a; x < b; x++) {
            unsigned char *p = px + (size_t)img->channels * ((size_t)y * (size_t)img->width + (size_t)x);
            for (int k = 0; k < 3; k++) p[k] = (unsigned char)lrintf((float)p[k] * (1.0f - alpha) + (float)rgb[k] * alpha);
        }
}

/* stb's easy font is made of axis-aligned quads: each is filled as a box. */
void sy_image_text(sy_image *img, float x, float y, float scale, const char *text, const unsigned char rgb[3])
{
    char copy[512];
    snprintf(copy, sizeof copy, "%s", text);
    size_t bytes = 300 * strlen(copy) + 64;
    char *buf = sy_malloc(bytes);
    if (!buf) return;
    int quads = stb_easy_font_print(0, 0, copy, NULL, buf, (int)bytes);
    for (int q = 0; q < quads; q++) {
        const float *v = (const float *)(buf + (size_t)q * 64); /* 4 vertices of x, y, z and a colour */
        sy_image_fill(img, x + v[0] * scale, y + v[1] * scale, x + v[8] * scale, y + v[9] * scale, rgb, 1.0f);
    }
    sy_free(buf);
}

float sy_text_width(const char *text, float scale)
{
    char copy[512];
    snprintf(copy, sizeof copy, "%s", text);
    return (float)stb_easy_font_width(copy) * scale;
}
