#include "core/core.h"

#include <fcntl.h>
#include <sys/stat.h>

#include "test.h"
#include "test_util.h"

static int t_error_first_wins(void)
{
    sy_error e = {0};
    CHECK(sy_fail(&e, SY_ERR_INPUT, "first %d", 1) == SY_ERR_INPUT);
    CHECK(sy_fail(&e, SY_ERR_RUNTIME, "second") == SY_ERR_RUNTIME);
    CHECK(e.status == SY_ERR_INPUT);
    CHECK(strcmp(e.msg, "first 1") == 0);
    sy_error_clear(&e);
    CHECK(e.status == SY_OK && e.msg[0] == 0);
    sy_fail(&e, SY_ERR_INPUT, "line\nbreak");
    CHECK(strchr(e.msg, '\n') == NULL);
    CHECK(sy_fail(NULL, SY_ERR_INPUT, "no sink") == SY_ERR_INPUT);
    /* A failure about one setting carries its key, which starts the
     * message; a plain failure has none, and the first still wins. */
    sy_error_clear(&e);
    CHECK(sy_fail_key(&e, SY_ERR_INPUT, "wind", "cell_m", " = %g: must be 1..10000", -1.0) == SY_ERR_INPUT);
    CHECK(strcmp(e.key, "wind.cell_m") == 0 && strcmp(e.msg, "wind.cell_m = -1: must be 1..10000") == 0);
    CHECK(sy_fail_key(&e, SY_ERR_INPUT, "terrain", "seed", " later") == SY_ERR_INPUT);
    CHECK(strcmp(e.key, "wind.cell_m") == 0);
    sy_error_clear(&e);
    CHECK(e.key[0] == 0);
    sy_fail(&e, SY_ERR_RUNTIME, "no key");
    CHECK(e.key[0] == 0);
    CHECK(sy_fail_key(NULL, SY_ERR_INPUT, "terrain", "seed", " no sink") == SY_ERR_INPUT);
    return 0;
}

static char log_seen[256];
static int log_count;
static void capture(sy_log_level level, const char *msg, void *user)
{
    (void)level;
    *(int *)user += 1;
    snprintf(log_seen, sizeof log_seen, "%s", msg);
}

static int t_log_capture(void)
{
    sy_log_set_callback(capture, &log_count);
    sy_log_set_level(SY_LOG_INFO);
    sy_log(SY_LOG_INFO, "hello %s", "tests");
    sy_log(SY_LOG_DEBUG, "dropped");
    sy_log_set_callback(NULL, NULL);
    CHECK(log_count == 1);
    CHECK(strcmp(log_seen, "hello tests") == 0);
    return 0;
}

static int t_rng(void)
{
    sy_rng a, b, c;
    sy_rng_init(&a, 42, 7);
    sy_rng_init(&b, 42, 7);
    sy_rng_init(&c, 42, 8);
    int same = 0, diff_stream = 0;
    for (int k = 0; k < 1000; k++) {
        uint32_t x = sy_rng_u32(&a), y = sy_rng_u32(&b), z = sy_rng_u32(&c);
        same += x == y;
        diff_stream += x != z;
    }
    CHECK(same == 1000);
    CHECK(diff_stream > 990);
    /* Uniformity of floats and of bounded integers. */
    int bins[10] = {0}, below[7] = {0};
    double sum = 0;
    for (int k = 0; k < 100000; k++) {
        float f = sy_rng_float(&a);
        CHECK(f >= 0.0f && f < 1.0f);
        bins[(int)(f * 10)]++;
        sum += f;
        below[sy_rng_below(&a, 7)]++;
        float r = sy_rng_range(&a, -2.0f, 3.0f);
        CHECK(r >= -2.0f && r < 3.0f);
    }
    for (int k = 0; k < 10; k++) CHECK_NEAR(bins[k], 10000, 500);
    for (int k = 0; k < 7; k++) CHECK_NEAR(below[k], 100000 / 7.0, 600);
    CHECK_NEAR(sum / 100000, 0.5, 0.005);
    double d = sy_rng_double(&a);
    CHECK(d >= 0.0 && d < 1.0);
    CHECK(sy_hash64(1) != sy_hash64(2));
    return 0;
}

static size_t hook_allocs, hook_frees;
static void *h_alloc(size_t n, void *u) { (void)u; hook_allocs++; return malloc(n); }
static void *h_realloc(void *p, size_t n, void *u) { (void)u; if (!p) hook_allocs++; return realloc(p, n); }
static void h_free(void *p, void *u) { (void)u; hook_frees++; free(p); }

static int t_alloc_hooks(void)
{
    sy_allocator a = {h_alloc, h_realloc, h_free, NULL};
    sy_set_allocator(&a);
    void *p = sy_malloc(10);
    void *q = sy_calloc(4, 8);
    char *s = sy_strdup("abc");
    CHECK(q && ((char *)q)[31] == 0);
    CHECK(s && strcmp(s, "abc") == 0);
    sy_free(p);
    sy_free(q);
    sy_free(s);
    sy_free(NULL);
    sy_set_allocator(NULL);
    CHECK(hook_allocs == 3);
    CHECK(hook_frees == 3);
    CHECK(sy_calloc(SIZE_MAX / 2, 4) == NULL);
    size_t out = 7;
    CHECK(!sy_size_mul(SIZE_MAX, 2, &out) && out == 7);
    CHECK(sy_size_mul(3, 4, &out) && out == 12);
    return 0;
}

static int t_png_roundtrip(void)
{
    sy_error e = {0};
    int files_before = test_dir_count();
    int channels[3] = {1, 4, 1}, bits[3] = {8, 8, 16};
    for (int c = 0; c < 3; c++) {
        sy_image img, back;
        REQUIRE(sy_image_alloc(&img, 37, 23, channels[c], bits[c], &e) == SY_OK);
        size_t n = 37 * 23 * (size_t)channels[c];
        for (size_t k = 0; k < n; k++) {
            if (bits[c] == 16) ((uint16_t *)img.pixels)[k] = (uint16_t)(k * 2654435761u >> 16);
            else ((uint8_t *)img.pixels)[k] = (uint8_t)(k * 31 + 7);
        }
        const char *p = test_path("rt.png");
        CHECK(sy_image_write_png(p, &img, &e) == SY_OK);
        CHECK(sy_image_load(p, 0, &back, &e) == SY_OK);
        CHECK(back.width == 37 && back.height == 23 && back.channels == channels[c] && back.bits == bits[c]);
        if (back.pixels) CHECK(memcmp(back.pixels, img.pixels, n * (size_t)bits[c] / 8) == 0);
        sy_image_free(&img);
        sy_image_free(&back);
    }
    CHECK(test_dir_count() == files_before + 1); /* rt.png and no temporaries */
    return 0;
}

static uint32_t test_crc32(const unsigned char *p, size_t n)
{
    uint32_t c = 0xffffffffu;
    while (n--) {
        c ^= *p++;
        for (int k = 0; k < 8; k++) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
    }
    return ~c;
}

static void put_be32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v >> 24), p[1] = (unsigned char)(v >> 16), p[2] = (unsigned char)(v >> 8);
    p[3] = (unsigned char)v;
}

/* Writes one PNG chunk at p and returns the end of it. */
static unsigned char *put_chunk(unsigned char *p, const char *type, const unsigned char *data, uint32_t n)
{
    put_be32(p, n);
    memcpy(p + 4, type, 4);
    if (n) memcpy(p + 8, data, n);
    put_be32(p + 8 + n, test_crc32(p + 4, 4 + (size_t)n));
    return p + 12 + n;
}

static int t_png_truncated_every_length(void)
{
    sy_error e = {0};
    sy_image img;
    REQUIRE(sy_image_alloc(&img, 16, 9, 1, 16, &e) == SY_OK);
    for (int k = 0; k < 16 * 9; k++) ((uint16_t *)img.pixels)[k] = (uint16_t)(k * 400);
    const char *p = test_path("trunc.png");
    REQUIRE(sy_image_write_png(p, &img, &e) == SY_OK);
    sy_image_free(&img);
    void *data;
    size_t size;
    REQUIRE(sy_file_read(p, &data, &size, &e) == SY_OK);
    int accepted = 0;
    for (size_t len = 0; len < size; len++) {
        sy_error le = {0};
        sy_image t;
        if (sy_image_load_memory(data, len, "trunc.png", 0, &t, &le) == SY_OK) {
            accepted++;
            sy_image_free(&t);
        } else {
            CHECK(le.status == SY_ERR_INPUT && strstr(le.msg, "trunc.png"));
        }
    }
    /* Every cut is refused, even one that drops only the final IEND chunk. */
    CHECK(accepted == 0);
    /* Corrupt bytes anywhere: never a crash. */
    unsigned char *c = data;
    for (size_t k = 8; k < size; k += 3) {
        unsigned char keep = c[k];
        c[k] ^= 0x5a;
        sy_error le = {0};
        sy_image t;
        if (sy_image_load_memory(c, size, "bad.png", 0, &t, &le) == SY_OK) sy_image_free(&t);
        c[k] = keep;
    }
    sy_free(data);
    /* A header asking for more than stb can count (16384^2, 16-bit RGBA)
     * is refused before decoding. */
    static const unsigned char ihdr[13] = {0, 0, 0x40, 0, 0, 0, 0x40, 0, 16, 6, 0, 0, 0};
    static const unsigned char idat[8] = {0x78, 0x9c, 0x63, 0, 0, 0, 1, 0};
    unsigned char big[8 + 25 + 20 + 12], *q = big;
    memcpy(q, "\x89PNG\r\n\x1a\n", 8);
    q = put_chunk(q + 8, "IHDR", ihdr, 13);
    q = put_chunk(q, "IDAT", idat, 8);
    q = put_chunk(q, "IEND", NULL, 0);
    sy_error be = {0};
    sy_image t;
    CHECK(sy_image_load_memory(big, sizeof big, "big.png", 0, &t, &be) == SY_ERR_INPUT && strstr(be.msg, "too large"));
    return 0;
}

/* ---- image formats: the one the name says, whole, checked before decoding -- */

/* Every prefix of a file is refused with an input error naming it. */
static int refuses_every_cut(const unsigned char *data, size_t n, const char *name)
{
    int accepted = 0;
    for (size_t len = 0; len < n; len++) {
        sy_error e = {0};
        sy_image t;
        if (sy_image_load_memory(data, len, name, 0, &t, &e) == SY_OK) {
            accepted++;
            sy_image_free(&t);
        } else if (e.status != SY_ERR_INPUT || !strstr(e.msg, name) || strchr(e.msg, '\n')) {
            accepted++;
        }
    }
    return accepted == 0;
}

/* A 5x5 grey PNG, and the same with an empty IDAT chunk before its data. */
static int t_png_empty_idat(void)
{
    sy_error e = {0};
    sy_image img, back;
    REQUIRE(sy_image_alloc(&img, 5, 5, 1, 8, &e) == SY_OK);
    for (int k = 0; k < 25; k++) ((uint8_t *)img.pixels)[k] = (uint8_t)(k * 10);
    void *png;
    size_t n;
    REQUIRE(sy_image_encode_png(&img, &png, &n, &e) == SY_OK);
    unsigned char *a = png, *b = malloc(n + 12);
    REQUIRE(b && n > 33 && memcmp(a + 33 + 4, "IDAT", 4) == 0);
    memcpy(b, a, 33); /* signature and IHDR */
    put_be32(b + 33, 0);
    memcpy(b + 37, "IDAT", 4);
    put_be32(b + 41, test_crc32(b + 37, 4));
    memcpy(b + 45, a + 33, n - 33);
    /* stb would add the empty chunk's length to a null buffer (undefined
     * behaviour, seen by sanitizer builds, which compile stb in). */
    CHECK(sy_image_load_memory(b, n + 12, "empty-idat.png", 0, &back, &e) == SY_OK);
    CHECK(back.width == 5 && back.height == 5 && back.channels == 1 && back.bits == 8);
    if (back.pixels) CHECK(memcmp(back.pixels, img.pixels, 25) == 0);
    sy_image_free(&back);
    CHECK(refuses_every_cut(b, n + 12, "empty-idat.png"));
    /* Only empty IDAT chunks: no image data. */
    unsigned char only[8 + 25 + 12 + 12];
    memcpy(only, b, 45);
    memcpy(only + 45, a + n - 12, 12); /* IEND */
    sy_error oe = {0};
    CHECK(sy_image_load_memory(only, sizeof only, "only-empty.png", 0, &back, &oe) == SY_ERR_INPUT &&
          strstr(oe.msg, "no image data"));
    /* The fuzzer's file with that empty IDAT: refused before stb sees it. */
    static const unsigned char fuzz[] = {0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48,
                                         0x44, 0x52, 0x00, 0x00, 0x00, 0x05, 0x00, 0x00, 0x00, 0x05, 0x08, 0x00, 0x00, 0x00,
                                         0x01, 0x00, 0x00, 0x00, 0x80, 0x00, 0x00, 0x00, 0x00, 0x49, 0x44, 0x41, 0x54, 0x78,
                                         0x9e, 0x63, 0x60, 0x02, 0x00, 0xe3, 0x00, 0x00, 0x6d, 0x42, 0x60, 0x82};
    sy_error fe = {0};
    CHECK(sy_image_load_memory(fuzz, sizeof fuzz, "null-plus-zero.png", 0, &back, &fe) == SY_ERR_INPUT &&
          strstr(fe.msg, "null-plus-zero.png: corrupt PNG"));
    /* A critical chunk that fails its CRC is refused; an ancillary one is not checked. */
    b[45 + 10] ^= 1; /* inside the real IDAT's data */
    sy_error ce = {0};
    CHECK(sy_image_load_memory(b, n + 12, "crc.png", 0, &back, &ce) == SY_ERR_INPUT && strstr(ce.msg, "CRC"));
    memcpy(b, a, n);
    memcpy(b + 37, "tEXt", 4); /* the empty chunk becomes an ancillary one with a wrong CRC */
    memcpy(b + 45, a + 33, n - 33);
    put_be32(b + 33, 0);
    memcpy(b, a, 33);
    CHECK(sy_image_load_memory(b, n + 12, "text.png", 0, &back, &e) == SY_OK);
    sy_image_free(&back);
    /* IEND with its CRC left zero, as some writers do: nothing in it can be
     * spoilt, so the picture loads. */
    memcpy(b, a, n);
    memset(b + n - 4, 0, 4);
    sy_error ie = {0};
    CHECK_MSG(sy_image_load_memory(b, n, "iend-crc.png", 0, &back, &ie) == SY_OK, "%s", ie.msg);
    if (back.pixels) CHECK(memcmp(back.pixels, img.pixels, 25) == 0);
    sy_image_free(&back);
    free(b);
    sy_free(png);
    sy_image_free(&img);
    return 0;
}

/* The fuzzer's TGA files named .png: refused from the signature, before a
 * byte of their claimed 6217x6168 and 4096x62473 pixels is decoded. */
static const unsigned char tga_64[64] = {0x00, 0x00, 0x0a, 0x00, 0xff, 0xff, 0x00, 0x00, 0xff, 0xfc, 0xa6, 0x00, 0x49,
                                         0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18,
                                         0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18,
                                         0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18,
                                         0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18, 0x18};
static const unsigned char tga_26[26] = {0xb3, 0x00, 0x0a, 0x0a, 0x00, 0xff, 0x3f, 0x00, 0x00, 0xff, 0x01, 0x00, 0x00,
                                         0x10, 0x09, 0xf4, 0x18, 0x00, 0xff, 0xfc, 0xa6, 0xfa, 0xff, 0x00, 0xff, 0x00};

static int t_image_format_by_name(void)
{
    sy_image t;
    const unsigned char *files[2] = {tga_64, tga_26};
    size_t sizes[2] = {sizeof tga_64, sizeof tga_26};
    for (int k = 0; k < 2; k++) {
        sy_error e = {0}, ie = {0};
        CHECK(sy_image_load_memory(files[k], sizes[k], "tga.png", 1, &t, &e) == SY_ERR_INPUT &&
              strstr(e.msg, "tga.png: not a PNG file"));
        CHECK(sy_image_info_memory(files[k], sizes[k], "tga.png", &t, &ie) == SY_ERR_INPUT);
        /* Named for what they are, they are TGAs cut short: not padded out. */
        sy_error te = {0};
        CHECK_MSG(sy_image_load_memory(files[k], sizes[k], "cut.tga", 1, &t, &te) == SY_ERR_INPUT &&
                      strstr(te.msg, "cut.tga: truncated TGA"),
                  "%s", te.msg);
        /* With no extension, the signature decides, and TGA has none. */
        sy_error ne = {0};
        CHECK(sy_image_load_memory(files[k], sizes[k], "*0", 1, &t, &ne) == SY_ERR_INPUT &&
              strstr(ne.msg, "not a PNG, JPEG or BMP"));
    }
    /* A PNG is a PNG only under its own name, or under none. */
    sy_error e = {0};
    sy_image img;
    REQUIRE(sy_image_alloc(&img, 3, 2, 1, 8, &e) == SY_OK);
    void *png;
    size_t n;
    REQUIRE(sy_image_encode_png(&img, &png, &n, &e) == SY_OK);
    sy_image_free(&img);
    const char *wrong[] = {"a.jpg", "a.JPEG", "a.tga", "a.bmp"};
    for (int k = 0; k < 4; k++) {
        sy_error we = {0};
        CHECK_MSG(sy_image_load_memory(png, n, wrong[k], 0, &t, &we) == SY_ERR_INPUT && strstr(we.msg, "not a"),
                  "%s: %s", wrong[k], we.msg);
    }
    sy_error ue = {0};
    CHECK(sy_image_load_memory(png, n, "a.gif", 0, &t, &ue) == SY_ERR_INPUT && strstr(ue.msg, "unsupported image format '.gif'"));
    CHECK(sy_image_load_memory(png, n, "dir.v2/texture", 0, &t, &e) == SY_OK && t.width == 3);
    sy_image_free(&t);
    CHECK(sy_image_load_memory(png, n, "A.PNG", 0, &t, &e) == SY_OK && t.height == 2);
    sy_image_free(&t);
    sy_image info;
    CHECK(sy_image_info_memory(png, n, "a.png", &info, &e) == SY_OK && info.width == 3 && info.height == 2 &&
          info.channels == 1 && info.bits == 8 && info.pixels == NULL);
    sy_free(png);
    return 0;
}

static int t_image_tga_bmp_jpeg(void)
{
    sy_error e = {0};
    sy_image t;
    /* TGA, grey 3x2, rows from the top; then the same run-length coded. */
    unsigned char tga[18 + 6] = {0, 0, 3, 0, 0, 0, 0, 0, 0, 0, 0, 0, 3, 0, 2, 0, 8, 0x20, 10, 20, 30, 40, 50, 60};
    unsigned char rle[18 + 6] = {0, 0, 11, 0, 0, 0, 0, 0, 0, 0, 0, 0, 3, 0, 2, 0, 8, 0x20, 0x82, 7, 0x02, 1, 2, 3};
    static const unsigned char tga_px[6] = {10, 20, 30, 40, 50, 60}, rle_px[6] = {7, 7, 7, 1, 2, 3};
    CHECK(sy_image_load_memory(tga, sizeof tga, "g.tga", 0, &t, &e) == SY_OK && t.width == 3 && t.height == 2 &&
          t.channels == 1);
    if (t.pixels) CHECK(memcmp(t.pixels, tga_px, 6) == 0);
    sy_image_free(&t);
    CHECK(sy_image_load_memory(rle, sizeof rle, "r.tga", 0, &t, &e) == SY_OK);
    if (t.pixels) CHECK(memcmp(t.pixels, rle_px, 6) == 0);
    sy_image_free(&t);
    CHECK(refuses_every_cut(tga, sizeof tga, "g.tga"));
    CHECK(refuses_every_cut(rle, sizeof rle, "r.tga"));

    /* BMP, 24-bit 3x2, rows from the bottom padded to 4 bytes. */
    unsigned char bmp[14 + 40 + 24] = {'B', 'M', 78, 0, 0, 0, 0, 0, 0, 0, 54, 0, 0, 0, 40, 0, 0, 0, 3, 0, 0, 0, 2, 0, 0, 0,
                                       1, 0, 24, 0};
    for (int k = 0; k < 24; k++) bmp[54 + k] = (unsigned char)(k + 1);
    CHECK(sy_image_load_memory(bmp, sizeof bmp, "c.bmp", 0, &t, &e) == SY_OK && t.width == 3 && t.height == 2 &&
          t.channels == 3);
    /* The top row is the file's second; BGR becomes RGB. */
    if (t.pixels) CHECK(((uint8_t *)t.pixels)[0] == 15 && ((uint8_t *)t.pixels)[2] == 13 && ((uint8_t *)t.pixels)[9] == 3);
    sy_image_free(&t);
    CHECK(refuses_every_cut(bmp, sizeof bmp, "c.bmp"));
    /* A compression stb does not know, which it would read as none. */
    bmp[30 + 3] = 0x90;
    sy_error ce = {0};
    CHECK(sy_image_load_memory(bmp, sizeof bmp, "z.bmp", 0, &t, &ce) == SY_ERR_INPUT &&
          strstr(ce.msg, "z.bmp: unsupported BMP compression"));
    bmp[30 + 3] = 0;

    /* JPEG, grey 8x8 (written by stb_image_write). */
    static const unsigned char jpg[] = {
    0xff, 0xd8, 0xff, 0xe0, 0x00, 0x10, 0x4a, 0x46, 0x49, 0x46, 0x00, 0x01,
    0x01, 0x00, 0x00, 0x01, 0x00, 0x01, 0x00, 0x00, 0xff, 0xdb, 0x00, 0x84,
    0x00, 0x10, 0x0b, 0x0c, 0x0e, 0x0c, 0x0a, 0x10, 0x0e, 0x0d, 0x0e, 0x12,
    0x11, 0x10, 0x13, 0x18, 0x28, 0x1a, 0x18, 0x16, 0x16, 0x18, 0x31, 0x23,
    0x25, 0x1d, 0x28, 0x3a, 0x33, 0x3d, 0x3c, 0x39, 0x33, 0x38, 0x37, 0x40,
    0x48, 0x5c, 0x4e, 0x40, 0x44, 0x57, 0x45, 0x37, 0x38, 0x50, 0x6d, 0x51,
    0x57, 0x5f, 0x62, 0x67, 0x68, 0x67, 0x3e, 0x4d, 0x71, 0x79, 0x70, 0x64,
    0x78, 0x5c, 0x65, 0x67, 0x63, 0x01, 0x11, 0x12, 0x12, 0x18, 0x15, 0x18,
    0x2f, 0x1a, 0x1a, 0x2f, 0x63, 0x42, 0x38, 0x42, 0x63, 0x63, 0x63, 0x63,
    0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63,
    0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63,
    0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63,
    0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0x63, 0xff, 0xc0,
    0x00, 0x11, 0x08, 0x00, 0x08, 0x00, 0x08, 0x03, 0x01, 0x22, 0x00, 0x02,
    0x11, 0x01, 0x03, 0x11, 0x01, 0xff, 0xc4, 0x01, 0xa2, 0x00, 0x00, 0x01,
    0x05, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08, 0x09,
    0x0a, 0x0b, 0x10, 0x00, 0x02, 0x01, 0x03, 0x03, 0x02, 0x04, 0x03, 0x05,
    0x05, 0x04, 0x04, 0x00, 0x00, 0x01, 0x7d, 0x01, 0x02, 0x03, 0x00, 0x04,
    0x11, 0x05, 0x12, 0x21, 0x31, 0x41, 0x06, 0x13, 0x51, 0x61, 0x07, 0x22,
    0x71, 0x14, 0x32, 0x81, 0x91, 0xa1, 0x08, 0x23, 0x42, 0xb1, 0xc1, 0x15,
    0x52, 0xd1, 0xf0, 0x24, 0x33, 0x62, 0x72, 0x82, 0x09, 0x0a, 0x16, 0x17,
    0x18, 0x19, 0x1a, 0x25, 0x26, 0x27, 0x28, 0x29, 0x2a, 0x34, 0x35, 0x36,
    0x37, 0x38, 0x39, 0x3a, 0x43, 0x44, 0x45, 0x46, 0x47, 0x48, 0x49, 0x4a,
    0x53, 0x54, 0x55, 0x56, 0x57, 0x58, 0x59, 0x5a, 0x63, 0x64, 0x65, 0x66,
    0x67, 0x68, 0x69, 0x6a, 0x73, 0x74, 0x75, 0x76, 0x77, 0x78, 0x79, 0x7a,
    0x83, 0x84, 0x85, 0x86, 0x87, 0x88, 0x89, 0x8a, 0x92, 0x93, 0x94, 0x95,
    0x96, 0x97, 0x98, 0x99, 0x9a, 0xa2, 0xa3, 0xa4, 0xa5, 0xa6, 0xa7, 0xa8,
    0xa9, 0xaa, 0xb2, 0xb3, 0xb4, 0xb5, 0xb6, 0xb7, 0xb8, 0xb9, 0xba, 0xc2,
    0xc3, 0xc4, 0xc5, 0xc6, 0xc7, 0xc8, 0xc9, 0xca, 0xd2, 0xd3, 0xd4, 0xd5,
    0xd6, 0xd7, 0xd8, 0xd9, 0xda, 0xe1, 0xe2, 0xe3, 0xe4, 0xe5, 0xe6, 0xe7,
    0xe8, 0xe9, 0xea, 0xf1, 0xf2, 0xf3, 0xf4, 0xf5, 0xf6, 0xf7, 0xf8, 0xf9,
    0xfa, 0x01, 0x00, 0x03, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x01,
    0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x01, 0x02, 0x03, 0x04, 0x05,
    0x06, 0x07, 0x08, 0x09, 0x0a, 0x0b, 0x11, 0x00, 0x02, 0x01, 0x02, 0x04,
    0x04, 0x03, 0x04, 0x07, 0x05, 0x04, 0x04, 0x00, 0x01, 0x02, 0x77, 0x00,
    0x01, 0x02, 0x03, 0x11, 0x04, 0x05, 0x21, 0x31, 0x06, 0x12, 0x41, 0x51,
    0x07, 0x61, 0x71, 0x13, 0x22, 0x32, 0x81, 0x08, 0x14, 0x42, 0x91, 0xa1,
    0xb1, 0xc1, 0x09, 0x23, 0x33, 0x52, 0xf0, 0x15, 0x62, 0x72, 0xd1, 0x0a,
    0x16, 0x24, 0x34, 0xe1, 0x25, 0xf1, 0x17, 0x18, 0x19, 0x1a, 0x26, 0x27,
    0x28, 0x29, 0x2a, 0x35, 0x36, 0x37, 0x38, 0x39, 0x3a, 0x43, 0x44, 0x45,
    0x46, 0x47, 0x48, 0x49, 0x4a, 0x53, 0x54, 0x55, 0x56, 0x57, 0x58, 0x59,
    0x5a, 0x63, 0x64, 0x65, 0x66, 0x67, 0x68, 0x69, 0x6a, 0x73, 0x74, 0x75,
    0x76, 0x77, 0x78, 0x79, 0x7a, 0x82, 0x83, 0x84, 0x85, 0x86, 0x87, 0x88,
    0x89, 0x8a, 0x92, 0x93, 0x94, 0x95, 0x96, 0x97, 0x98, 0x99, 0x9a, 0xa2,
    0xa3, 0xa4, 0xa5, 0xa6, 0xa7, 0xa8, 0xa9, 0xaa, 0xb2, 0xb3, 0xb4, 0xb5,
    0xb6, 0xb7, 0xb8, 0xb9, 0xba, 0xc2, 0xc3, 0xc4, 0xc5, 0xc6, 0xc7, 0xc8,
    0xc9, 0xca, 0xd2, 0xd3, 0xd4, 0xd5, 0xd6, 0xd7, 0xd8, 0xd9, 0xda, 0xe2,
    0xe3, 0xe4, 0xe5, 0xe6, 0xe7, 0xe8, 0xe9, 0xea, 0xf2, 0xf3, 0xf4, 0xf5,
    0xf6, 0xf7, 0xf8, 0xf9, 0xfa, 0xff, 0xda, 0x00, 0x0c, 0x03, 0x01, 0x00,
    0x02, 0x11, 0x03, 0x11, 0x00, 0x3f, 0x00, 0x48, 0x3c, 0x1d, 0xff, 0x00,
    0x4c, 0xff, 0x00, 0x4a, 0x9f, 0xfe, 0x10, 0xef, 0xfa, 0x67, 0xfa, 0x57,
    0x63, 0x05, 0x4f, 0x40, 0x1f, 0xff, 0xd9};
    CHECK(sy_image_load_memory(jpg, sizeof jpg, "p.jpg", 1, &t, &e) == SY_OK && t.width == 8 && t.height == 8);
    /* A smooth ramp: the first row rises across. */
    if (t.pixels) CHECK(((uint8_t *)t.pixels)[7] > ((uint8_t *)t.pixels)[0] + 10);
    sy_image_free(&t);
    CHECK(refuses_every_cut(jpg, sizeof jpg, "p.jpg"));
    /* Two stray bytes before a marker: told by the decoder, and loaded,
     * as any viewer loads them. */
    unsigned char stray[sizeof jpg + 2];
    size_t dqt = 0;
    for (size_t k = 2; k + 1 < sizeof jpg && !dqt; k++)
        if (jpg[k] == 0xff && jpg[k + 1] == 0xdb) dqt = k;
    REQUIRE(dqt);
    memcpy(stray, jpg, dqt);
    stray[dqt] = stray[dqt + 1] = 0;
    memcpy(stray + dqt + 2, jpg + dqt, sizeof jpg - dqt);
    sy_error se = {0};
    CHECK_MSG(sy_image_load_memory(stray, sizeof stray, "stray.jpg", 1, &t, &se) == SY_OK && t.width == 8, "%s", se.msg);
    sy_image_free(&t);
    unsigned char big[sizeof jpg];
    size_t sof = 0, dht = 0;
    for (size_t k = 2; k + 1 < sizeof jpg; k++) {
        if (jpg[k] == 0xff && jpg[k + 1] == 0xc0 && !sof) sof = k;
        if (jpg[k] == 0xff && jpg[k + 1] == 0xc4 && !dht) dht = k;
    }
    REQUIRE(sof && dht);
    /* A frame of 15112x14344 over the same few bytes of data: stb would
     * decode 650 MB of grey. */
    memcpy(big, jpg, sizeof jpg);
    big[sof + 5] = 14344 >> 8, big[sof + 6] = 14344 & 255, big[sof + 7] = 15112 >> 8, big[sof + 8] = 15112 & 255;
    sy_error je = {0};
    CHECK(sy_image_load_memory(big, sizeof big, "big.jpg", 0, &t, &je) == SY_ERR_INPUT &&
          strstr(je.msg, "big.jpg: corrupt or truncated JPEG"));
    /* A scan that names a Huffman table the file never defines. */
    size_t sos = 0;
    for (size_t k = 2; k + 1 < sizeof jpg && !sos; k++)
        if (jpg[k] == 0xff && jpg[k + 1] == 0xda) sos = k;
    REQUIRE(sos);
    memcpy(big, jpg, sizeof jpg);
    big[sos + 6] = 0x33;
    sy_error ue = {0};
    CHECK(sy_image_load_memory(big, sizeof big, "undef.jpg", 0, &t, &ue) == SY_ERR_INPUT &&
          strstr(ue.msg, "undef.jpg: ") && !strchr(ue.msg, '\n'));
    /* A Huffman table of more codes than a table holds. */
    memcpy(big, jpg, sizeof jpg);
    big[dht + 5 + 15] = 250; /* codes of 16 bits */
    sy_error he = {0};
    CHECK(sy_image_load_memory(big, sizeof big, "huff.jpg", 0, &t, &he) == SY_ERR_INPUT &&
          strstr(he.msg, "huff.jpg: ") && !strchr(he.msg, '\n'));
    /* Corrupt bytes anywhere in each: never a crash. */
    unsigned char *files[3] = {tga, bmp, NULL};
    unsigned char jcopy[sizeof jpg];
    memcpy(jcopy, jpg, sizeof jpg);
    files[2] = jcopy;
    size_t sizes[3] = {sizeof tga, sizeof bmp, sizeof jcopy};
    const char *names[3] = {"x.tga", "x.bmp", "x.jpg"};
    for (int f = 0; f < 3; f++)
        for (size_t k = 0; k < sizes[f]; k++) {
            unsigned char keep = files[f][k];
            files[f][k] ^= 0xa5;
            sy_error le = {0};
            if (sy_image_load_memory(files[f], sizes[f], names[f], 0, &t, &le) == SY_OK) sy_image_free(&t);
            files[f][k] = keep;
        }
    return 0;
}

static int t_atomic_write(void)
{
    sy_error e = {0};
    int files_before = test_dir_count();
    const char *p = test_path("atomic.bin");
    CHECK(sy_file_write_atomic(p, "hello", 5, &e) == SY_OK);
    void *d;
    size_t n;
    CHECK(sy_file_read(p, &d, &n, &e) == SY_OK && n == 5 && memcmp(d, "hello", 5) == 0);
    sy_free(d);
    sy_atomic_file af;
    CHECK(sy_atomic_open(&af, test_path("aborted.bin"), &e) == SY_OK);
    fputs("partial", af.fp);
    sy_atomic_abort(&af);
    CHECK(!test_exists(test_path("aborted.bin")));
    sy_error bad = {0};
    CHECK(sy_file_write_atomic(test_path("no/such/dir.bin"), "x", 1, &bad) == SY_ERR_INPUT);
    CHECK(strstr(bad.msg, "no/such/dir.bin") != NULL);
    sy_error_clear(&bad);
    CHECK(sy_file_read(test_path("missing.bin"), &d, &n, &bad) == SY_ERR_INPUT);
    sy_error_clear(&bad);
    CHECK(sy_file_read(test_dir(), &d, &n, &bad) == SY_ERR_INPUT);
    sy_error_clear(&bad);
    CHECK(sy_file_write_atomic(test_dir(), "x", 1, &bad) == SY_ERR_INPUT && strstr(bad.msg, "directory"));
    CHECK(test_dir_count() == files_before + 1); /* atomic.bin and no temporaries */
    remove(p);
    return 0;
}

static int t_paths(void)
{
    char ext[8];
    CHECK(strcmp(sy_path_ext("a/b.PNG", ext, sizeof ext), "png") == 0);
    CHECK(strcmp(sy_path_ext("a.b/c", ext, sizeof ext), "") == 0);
    CHECK(strcmp(sy_path_ext(".hidden", ext, sizeof ext), "") == 0);
    char *j = sy_path_join_dir("scenes/x.ini", "maps/h.png");
    CHECK(j && strcmp(j, "scenes/maps/h.png") == 0);
    sy_free(j);
    j = sy_path_join_dir("x.ini", "h.png");
    CHECK(j && strcmp(j, "h.png") == 0);
    sy_free(j);
    j = sy_path_join_dir("a/x.ini", "/abs/h.png");
    CHECK(j && strcmp(j, "/abs/h.png") == 0);
    sy_free(j);
    j = sy_path_join("models/tree", "bark.png");
    CHECK(j && strcmp(j, "models/tree/bark.png") == 0);
    sy_free(j);
    j = sy_path_join(".", "bark.png");
    CHECK(j && strcmp(j, "bark.png") == 0);
    sy_free(j);
    return 0;
}

typedef struct {
    unsigned char hits[10007];
} pf_state;

static void pf_mark(size_t b, size_t e, int thread, void *user)
{
    (void)thread;
    pf_state *s = user;
    for (size_t k = b; k < e; k++) s->hits[k]++;
}

static int t_parallel_for(void)
{
    static pf_state s;
    for (int threads = 1; threads <= 4; threads++) {
        memset(&s, 0, sizeof s);
        sy_parallel_for(10007, 100, threads, pf_mark, &s);
        int once = 1;
        for (int k = 0; k < 10007; k++) once &= s.hits[k] == 1;
        CHECK(once);
    }
    CHECK(sy_cpu_count() >= 1);
    double t0 = sy_time_now();
    CHECK(sy_time_now() >= t0);
    return 0;
}

/* Boxes blend where they are and nowhere else; text marks pixels inside
 * the box its width and line height give, and a wider text is wider. */
static int t_image_text(void)
{
    sy_image img;
    sy_error e = {0};
    REQUIRE(sy_image_alloc(&img, 64, 32, 4, 8, &e) == SY_OK);
    memset(img.pixels, 100, 64 * 32 * 4);
    const unsigned char red[3] = {255, 0, 0}, black[3] = {0, 0, 0};
    sy_image_fill(&img, 2, 3, 6, 5, red, 0.5f);
    unsigned char *p = img.pixels;
    CHECK(p[4 * (3 * 64 + 2)] == 178 && p[4 * (3 * 64 + 2) + 1] == 50 && p[4 * (3 * 64 + 2) + 3] == 100);
    CHECK(p[4 * (5 * 64 + 2)] == 100 && p[4 * (3 * 64 + 6)] == 100);
    sy_image_fill(&img, -100, -100, 1e9f, -50, red, 1.0f); /* off the image: nothing */
    memset(img.pixels, 255, 64 * 32 * 4);
    sy_image_text(&img, 4, 8, 1.0f, "Hi 42", black);
    float w = sy_text_width("Hi 42", 1.0f);
    CHECK(w > 10 && w < 40 && sy_text_width("Hi 42 and more", 1.0f) > w && sy_text_width("x", 2.0f) == 2 * sy_text_width("x", 1.0f));
    int inside = 0, outside = 0;
    for (int y = 0; y < 32; y++)
        for (int x = 0; x < 64; x++) {
            int dark = p[4 * (y * 64 + x)] == 0;
            int in = x >= 4 && x < 4 + (int)ceilf(w) && y >= 8 && y < 8 + 12;
            inside += dark && in, outside += dark && !in;
        }
    CHECK_MSG(inside > 15 && outside == 0, "%d pixels of text inside its box, %d outside", inside, outside);
    sy_image_free(&img);
    return 0;
}

/* Entry k of the limit test, and whether it is there. */
static int cache_has(const char *dir, int k)
{
    char p[700];
    snprintf(p, sizeof p, "%s/t-%016x.bin", dir, k);
    return test_exists(p);
}

/* The cache folder keeps what was used last within its limit: a read
 * counts as a use, the newest entry stays even alone over the limit, a
 * write keeps the entry it wrote, and files that are not entries stay. */
static int t_cache_limit(void)
{
    char dir[600], p[700];
    snprintf(dir, sizeof dir, "%s/cache-limit", test_dir());
    sy_error e = {0};
    REQUIRE(sy_make_dirs(dir, &e) == SY_OK);
    snprintf(p, sizeof p, "%s/notes.txt", dir);
    REQUIRE(sy_file_write_atomic(p, "keep", 4, &e) == SY_OK);
    static unsigned char payload[1000];
    const uint64_t entry = SY_CACHE_HEADER + sizeof payload + 8u;
    sy_cache_set_limit(0);
    for (int k = 0; k < 5; k++) {
        payload[0] = (unsigned char)k;
        sy_cache_write(dir, "t", (uint64_t)k, payload, sizeof payload);
        /* Entry k last used k minutes after a day long ago. */
        snprintf(p, sizeof p, "%s/t-%016x.bin", dir, k);
        struct timespec when[2] = {{1000000000 + 60 * k, 0}, {1000000000 + 60 * k, 0}};
        REQUIRE(utimensat(AT_FDCWD, p, when, 0) == 0);
    }
    CHECK(sy_cache_trim(dir, 5 * entry) == 0);
    /* Reading the oldest makes it the newest. */
    void *d = NULL;
    CHECK(sy_cache_read(dir, "t", 0, sizeof payload, &d) == 1 && ((unsigned char *)d)[0] == 0);
    sy_free(d);
    CHECK(sy_cache_trim(dir, 3 * entry + 10) == 2);
    CHECK(cache_has(dir, 0) && !cache_has(dir, 1) && !cache_has(dir, 2) && cache_has(dir, 3) && cache_has(dir, 4));
    CHECK(sy_cache_trim(dir, 1) == 2);
    CHECK(cache_has(dir, 0) && !cache_has(dir, 3) && !cache_has(dir, 4));
    /* Writes trim to the limit, keeping what they wrote. */
    sy_cache_set_limit(2 * entry + 10);
    for (int k = 5; k < 8; k++) sy_cache_write(dir, "t", (uint64_t)k, payload, sizeof payload);
    int left = 0;
    for (int k = 0; k < 8; k++) left += cache_has(dir, k);
    CHECK_MSG(left == 2 && cache_has(dir, 7), "%d entries left after the writes, the last %s", left,
              cache_has(dir, 7) ? "among them" : "gone");
    snprintf(p, sizeof p, "%s/notes.txt", dir);
    CHECK(test_exists(p));
    sy_cache_set_limit(SY_CACHE_LIMIT_DEFAULT);
    return 0;
}

TEST_MAIN(TEST(t_error_first_wins), TEST(t_image_text), TEST(t_log_capture), TEST(t_rng), TEST(t_alloc_hooks),
          TEST(t_png_roundtrip), TEST(t_png_truncated_every_length), TEST(t_png_empty_idat),
          TEST(t_image_format_by_name), TEST(t_image_tga_bmp_jpeg), TEST(t_atomic_write), TEST(t_cache_limit), TEST(t_paths),
          TEST(t_parallel_for))
