#include "terrain/terrain.h"

#include <stdlib.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#include "test.h"
#include "test_util.h"

typedef float (*surface_fn)(float x, float z);

static int make_surface(int w, int h, float sx, float sz, surface_fn f, terrain_heightfield *hf)
{
    float *v = malloc((size_t)w * (size_t)h * sizeof(float));
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++)
            v[(size_t)j * (size_t)w + (size_t)i] = f((float)i * sx / (float)(w - 1), (float)j * sz / (float)(h - 1));
    sy_error e = {0};
    int ok = terrain_from_heights(w, h, sx, sz, v, hf, &e) == SY_OK;
    free(v);
    return ok;
}

static float plane(float x, float z) { return 3.0f + 0.2f * x - 0.1f * z; }
static float slope(float x, float z) { (void)x; return 10.0f + 0.7f * z; }
static float parab(float x, float z) { return 0.01f * ((x - 9.0f) * (x - 9.0f) + (z - 11.0f) * (z - 11.0f)); }

static void check_surface(const terrain_heightfield *hf, surface_fn f, float gx_a, float gx_b, float gz_a,
                          float gz_b, int quadratic)
{
    /* gradient = (gx_a + gx_b * x, gz_a + gz_b * z) */
    sy_rng r;
    sy_rng_init(&r, 5, 0);
    for (int k = 0; k < 20000; k++) {
        float x = sy_rng_range(&r, 0.0f, hf->size_x), z = sy_rng_range(&r, 0.0f, hf->size_z);
        CHECK_NEAR(terrain_height(hf, x, z), f(x, z), 1e-4);
        if (!quadratic) CHECK_NEAR(terrain_height_tri(hf, x, z), f(x, z), 1e-4);
        float n[3], gx = gx_a + gx_b * x, gz = gz_a + gz_b * z;
        float len = sqrtf(gx * gx + 1 + gz * gz);
        terrain_normal(hf, x, z, n);
        CHECK_NEAR(n[0], -gx / len, 1e-4);
        CHECK_NEAR(n[1], 1 / len, 1e-4);
        CHECK_NEAR(n[2], -gz / len, 1e-4);
        CHECK_NEAR(terrain_slope_deg(hf, x, z), atan(sqrt(gx * gx + gz * gz)) * 180 / M_PI, 1e-3);
    }
    /* Outside, a query answers for the nearest point on the terrain. */
    CHECK_NEAR(terrain_height(hf, -50.0f, hf->size_z * 0.5f), f(0.0f, hf->size_z * 0.5f), 1e-4);
    CHECK_NEAR(terrain_height(hf, hf->size_x + 9, hf->size_z + 9), f(hf->size_x, hf->size_z), 1e-4);
    CHECK(isfinite(terrain_slope_deg(hf, -1e6f, 1e6f)));
}

static int t_sample_analytic(void)
{
    terrain_heightfield hf;
    REQUIRE(make_surface(65, 33, 128.0f, 64.0f, plane, &hf));
    check_surface(&hf, plane, 0.2f, 0.0f, -0.1f, 0.0f, 0);
    terrain_free(&hf);
    REQUIRE(make_surface(17, 41, 30.0f, 80.0f, slope, &hf));
    check_surface(&hf, slope, 0.0f, 0.0f, 0.7f, 0.0f, 0);
    terrain_free(&hf);
    /* Fine enough that bilinear interpolation of x^2 errs by < 1e-4. */
    REQUIRE(make_surface(401, 441, 20.0f, 22.0f, parab, &hf));
    check_surface(&hf, parab, -0.18f, 0.02f, -0.22f, 0.02f, 1);
    for (int j = 0; j < hf.height; j += 37)
        for (int i = 0; i < hf.width; i += 41) {
            float x = (float)i * 20.0f / 400.0f, z = (float)j * 22.0f / 440.0f;
            CHECK_NEAR(terrain_height(&hf, x, z), parab(x, z), 1e-5);
            CHECK_NEAR(terrain_height_tri(&hf, x, z), parab(x, z), 1e-5);
        }
    terrain_free(&hf);
    terrain_free(NULL);
    return 0;
}

/* ---- loaders ------------------------------------------------------------ */

static float pattern01(int i, int j, int w, int h) { return (float)((i * 7 + j * 13) % 101) / 100.0f * (float)(w + h > 0); }

static int load(const char *path, terrain_desc d, terrain_heightfield *hf, sy_error *e)
{
    d.source = path;
    return terrain_load(&d, hf, e) == SY_OK;
}

static void check_pattern(const terrain_heightfield *hf, int w, int h, float lo, float hi, float quant)
{
    CHECK(hf->width == w && hf->height == h);
    if (hf->width != w || hf->height != h) return;
    int bad = 0;
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++) {
            float want = lo + (hi - lo) * pattern01(i, j, w, h);
            bad += fabsf(terrain_sample(hf, i, j) - want) > quant * (hi - lo) + 1e-3f;
        }
    CHECK_MSG(bad == 0, "%d samples off", bad);
}

static int t_loader_png(void)
{
    sy_error e = {0};
    for (int bits = 8; bits <= 16; bits += 8) {
        sy_image img;
        REQUIRE(sy_image_alloc(&img, 23, 17, 1, bits, &e) == SY_OK);
        for (int j = 0; j < 17; j++)
            for (int i = 0; i < 23; i++) {
                float v = pattern01(i, j, 23, 17);
                if (bits == 8) ((uint8_t *)img.pixels)[j * 23 + i] = (uint8_t)lrintf(v * 255);
                else ((uint16_t *)img.pixels)[j * 23 + i] = (uint16_t)lrintf(v * 65535);
            }
        const char *p = test_path(bits == 8 ? "h8.png" : "h16.png");
        REQUIRE(sy_image_write_png(p, &img, &e) == SY_OK);
        sy_image_free(&img);
        terrain_heightfield hf;
        terrain_desc d = {.height_min_m = -20, .height_max_m = 300, .size_x_m = 440};
        REQUIRE(load(p, d, &hf, &e));
        check_pattern(&hf, 23, 17, -20, 300, bits == 8 ? 0.5f / 255 : 0.5f / 65535);
        CHECK_NEAR(hf.size_x, 440, 1e-3);
        CHECK_NEAR(hf.size_z, 440.0 * 16 / 22, 1e-3); /* the other side keeps the aspect */
        terrain_free(&hf);
    }
    return 0;
}

static size_t make_pgm(unsigned char *buf, int w, int h, int maxval)
{
    size_t n = (size_t)sprintf((char *)buf, "P5\n# a comment\n%d %d\n%d\n", w, h, maxval);
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++) {
            unsigned v = (unsigned)lrintf(pattern01(i, j, w, h) * (float)maxval);
            if (maxval > 255) buf[n++] = (unsigned char)(v >> 8);
            buf[n++] = (unsigned char)v;
        }
    return n;
}

static int t_loader_pgm(void)
{
    static unsigned char buf[65536];
    sy_error e = {0};
    int maxvals[2] = {255, 4095};
    for (int m = 0; m < 2; m++) {
        size_t n = make_pgm(buf, 19, 11, maxvals[m]);
        const char *p = test_path("h.pgm");
        REQUIRE(test_write(p, buf, n));
        terrain_heightfield hf;
        REQUIRE(load(p, (terrain_desc){.height_min_m = 100, .height_max_m = 200}, &hf, &e));
        check_pattern(&hf, 19, 11, 100, 200, 0.5f / (float)maxvals[m]);
        CHECK_NEAR(hf.size_x, 2048, 1e-3); /* the longer side defaults to 2048 m */
        terrain_free(&hf);
    }
    return 0;
}

static int t_loader_r16(void)
{
    static unsigned char buf[2 * 40 * 40];
    sy_error e = {0};
    for (int j = 0; j < 40; j++)
        for (int i = 0; i < 40; i++) {
            unsigned v = (unsigned)lrintf(pattern01(i, j, 40, 40) * 65535);
            buf[2 * (j * 40 + i)] = (unsigned char)v;
            buf[2 * (j * 40 + i) + 1] = (unsigned char)(v >> 8);
        }
    const char *p = test_path("h.r16");
    REQUIRE(test_write(p, buf, sizeof buf));
    terrain_heightfield hf;
    REQUIRE(load(p, (terrain_desc){.height_max_m = 1000}, &hf, &e));
    check_pattern(&hf, 40, 40, 0, 1000, 0.5f / 65535);
    terrain_free(&hf);
    /* The same bytes read as 80 x 20 with the size given. */
    REQUIRE(load(p, (terrain_desc){.height_max_m = 1000, .raw_width = 80, .raw_height = 20}, &hf, &e));
    CHECK(hf.width == 80 && hf.height == 20);
    terrain_free(&hf);
    return 0;
}

static int t_loader_asc(void)
{
    sy_error e = {0};
    const char *text =
        "ncols 4\nNROWS 3\nxllcorner 500000\nyllcorner 4000000\ncellsize 30\nNODATA_value -9999\n"
        "10 11 12 13\n"
        "20 -9999 22 23\r\n"
        "\n"
        "30.5 31 32 1e2\n";
    const char *p = test_path("h.asc");
    REQUIRE(test_write(p, text, strlen(text)));
    terrain_heightfield hf;
    REQUIRE(load(p, (terrain_desc){.height_min_m = 5000, .height_max_m = 6000}, &hf, &e));
    CHECK(hf.width == 4 && hf.height == 3);
    CHECK_NEAR(hf.size_x, 90, 1e-4);
    CHECK_NEAR(hf.size_z, 60, 1e-4);
    CHECK_NEAR(terrain_sample(&hf, 0, 0), 10, 1e-5); /* the first row is north, z = 0 */
    CHECK_NEAR(terrain_sample(&hf, 1, 1), 10, 1e-5); /* NODATA takes the lowest height */
    CHECK_NEAR(terrain_sample(&hf, 0, 2), 30.5, 1e-5);
    CHECK_NEAR(terrain_sample(&hf, 3, 2), 100, 1e-5);
    terrain_free(&hf);
    /* A grid in degrees gets metres from its latitude. */
    const char *geo = "ncols 3\nnrows 3\nxllcenter 10\nyllcenter 60\ncellsize 0.001\n1 2 3\n4 5 6\n7 8 9\n";
    const char *pg = test_path("geo.asc");
    REQUIRE(test_write(pg, geo, strlen(geo)));
    REQUIRE(load(pg, (terrain_desc){0}, &hf, &e));
    CHECK_NEAR(hf.size_z, 2 * 0.001 * 110574.0, 0.1);
    CHECK_NEAR(hf.size_x, 2 * 0.001 * 111320.0 * cos(60.0015 * M_PI / 180), 0.1);
    terrain_free(&hf);
    return 0;
}

/* Writes `name` and loads it, which must be refused: an input error naming
 * the file, on one line, leaving no terrain. The message is in *e. */
static void load_refused(const char *name, const void *data, size_t n, terrain_desc d, const char *why, sy_error *e)
{
    const char *p = test_path(name);
    if (!test_write(p, data, n)) {
        CHECK(0);
        return;
    }
    terrain_heightfield hf;
    d.source = p;
    sy_status st = terrain_load(&d, &hf, e);
    CHECK_MSG(st == SY_ERR_INPUT, "%s: status %d", why, (int)st);
    CHECK_MSG(strstr(e->msg, name) != NULL, "%s: message '%s' does not name the file", why, e->msg);
    CHECK(strchr(e->msg, '\n') == NULL);
    CHECK(hf.h == NULL);
    if (st == SY_OK) terrain_free(&hf);
}

/* Every bad input: an input error naming the file, on one line. */
static void expect_bad(const char *name, const void *data, size_t n, terrain_desc d, const char *why)
{
    sy_error e = {0};
    load_refused(name, data, n, d, why, &e);
    remove(test_path(name));
}

static int t_bad_inputs(void)
{
    static unsigned char pgm[8192];
    terrain_desc d = {0};
    size_t n = make_pgm(pgm, 30, 20, 255);
    for (size_t len = 0; len < n; len++) expect_bad("t.pgm", pgm, len, d, "truncated pgm");
    n = make_pgm(pgm, 20, 10, 1000);
    for (size_t len = 0; len < n; len += 7) expect_bad("t16.pgm", pgm, len, d, "truncated 16-bit pgm");
    expect_bad("zero.png", "", 0, d, "zero-size png");
    expect_bad("text.png", "hello, not a picture", 20, d, "corrupt png");

    sy_error e = {0};
    sy_image img;
    REQUIRE(sy_image_alloc(&img, 40, 30, 1, 16, &e) == SY_OK);
    REQUIRE(sy_image_write_png(test_path("full.png"), &img, &e) == SY_OK);
    sy_image_free(&img);
    void *png;
    size_t png_n;
    REQUIRE(sy_file_read(test_path("full.png"), &png, &png_n, &e) == SY_OK);
    for (size_t len = 0; len + 12 < png_n; len += 5) expect_bad("cut.png", png, len, d, "truncated png");
    sy_free(png);

    REQUIRE(sy_image_alloc(&img, 1, 1, 1, 8, &e) == SY_OK);
    REQUIRE(sy_image_write_png(test_path("one.png"), &img, &e) == SY_OK);
    sy_image_free(&img);
    REQUIRE(sy_file_read(test_path("one.png"), &png, &png_n, &e) == SY_OK);
    expect_bad("one.png", png, png_n, d, "1x1 png");
    sy_free(png);
    REQUIRE(sy_image_alloc(&img, 16385, 2, 1, 8, &e) == SY_OK);
    REQUIRE(sy_image_write_png(test_path("wide.png"), &img, &e) == SY_OK);
    sy_image_free(&img);
    REQUIRE(sy_file_read(test_path("wide.png"), &png, &png_n, &e) == SY_OK);
    expect_bad("wide.png", png, png_n, d, "16385-wide png");
    sy_free(png);
    const char *huge = "P5 20000 20000 255\n";
    expect_bad("huge.pgm", huge, strlen(huge), d, "pgm over 16384");
    expect_bad("one.pgm", "P5 1 1 255\n\x01", 12, d, "1x1 pgm");

    static unsigned char r16[2 * 50];
    expect_bad("odd.r16", r16, 99, d, "odd-size r16");
    expect_bad("prime.r16", r16, 2 * 47, d, "non-square r16 without size");
    expect_bad("mismatch.r16", r16, 2 * 50, (terrain_desc){.raw_width = 7, .raw_height = 7}, "r16 size mismatch");
    expect_bad("empty.r16", r16, 0, d, "empty r16");

    const char *no_cell = "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\n1 2\n3 4\n";
    expect_bad("nocell.asc", no_cell, strlen(no_cell), d, "asc without cellsize");
    const char *no_rows = "ncols 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n3 4\n";
    expect_bad("norows.asc", no_rows, strlen(no_rows), d, "asc without nrows");
    const char *short_row = "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n3 4\n";
    expect_bad("short.asc", short_row, strlen(short_row), d, "asc with a short row");
    const char *long_row = "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n3 4\n";
    expect_bad("long.asc", long_row, strlen(long_row), d, "asc with a long row");
    const char *text_num = "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n3 abc\n";
    expect_bad("text.asc", text_num, strlen(text_num), d, "asc with text in numbers");
    const char *nan_num = "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n3 nan\n";
    expect_bad("nan.asc", nan_num, strlen(nan_num), d, "asc with NaN");
    const char *few = "ncols 2\nnrows 3\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n3 4\n";
    expect_bad("few.asc", few, strlen(few), d, "asc with missing rows");
    const char *bad_head = "ncols two\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n3 4\n";
    expect_bad("head.asc", bad_head, strlen(bad_head), d, "asc with text in the header");
    const char *all_nd = "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\nnodata_value 0\n0 0\n0 0\n";
    expect_bad("allnd.asc", all_nd, strlen(all_nd), d, "asc all NODATA");
    expect_bad("heights.xyz", "1 2 3", 5, d, "unknown format");

    /* Sizes: NaN, negative, and an empty range. */
    terrain_heightfield hf;
    float bad_sizes[3] = {NAN, -5.0f, INFINITY};
    for (int k = 0; k < 3; k++) {
        sy_error se = {0};
        terrain_desc sd = {.size_x_m = bad_sizes[k], .resolution = 9};
        CHECK(terrain_load(&sd, &hf, &se) == SY_ERR_INPUT && strstr(se.msg, "size_x_m"));
    }
    sy_error re = {0};
    CHECK(terrain_load(&(terrain_desc){.height_min_m = 5, .height_max_m = 5, .resolution = 9}, &hf, &re) ==
          SY_ERR_INPUT);
    sy_error ne = {0};
    CHECK(terrain_load(&(terrain_desc){.source = test_path("absent.png")}, &hf, &ne) == SY_ERR_INPUT);
    CHECK(strstr(ne.msg, "absent.png") != NULL);
    float nan_h[4] = {0, 1, NAN, 2};
    sy_error he = {0};
    CHECK(terrain_from_heights(2, 2, 1, 1, nan_h, &hf, &he) == SY_ERR_INPUT);
    return 0;
}

/* Every side of a loaded terrain is 1..1e7 m, whatever sets it; the message
 * names the file and what set the size. */
static void expect_size_refused(const char *name, const void *data, size_t n, terrain_desc d, const char *want)
{
    sy_error e = {0};
    load_refused(name, data, n, d, name, &e);
    CHECK_MSG(strstr(e.msg, want) && strstr(e.msg, "1..1e7"), "%s: '%s'", name, e.msg);
}

static int t_sizes_bounded(void)
{
    terrain_desc d = {0};
    /* The fuzzer's grid: cells of 1e-44 m, a terrain no float can step across. */
    const char *tiny = "ncols 2\nnrows 2\nxllcorner 1000\nyllcorner 1000\ncellsize 1e-44\n1 2\n3 4\n";
    expect_size_refused("tiny.asc", tiny, strlen(tiny), d, "cellsize 1e-44 makes the terrain 1e-44 x 1e-44 m");
    const char *small = "ncols 2\nnrows 3\nxllcorner 0\nyllcorner 0\ncellsize 0.5\n1 2\n3 4\n5 6\n";
    expect_size_refused("small.asc", small, strlen(small), d, "cellsize 0.5 makes the terrain 0.5 x 1 m");
    const char *huge = "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 6e6\n1 2 3\n4 5 6\n";
    expect_size_refused("huge.asc", huge, strlen(huge), d, "cellsize 6e+06 makes the terrain 1.2e+07 x 6e+06 m");
    /* Near a pole a grid in degrees is next to nothing east to west. */
    const char *pole = "ncols 3\nnrows 3\nxllcorner 10\nyllcorner 89.9995\ncellsize 0.0001\n1 2 3\n4 5 6\n7 8 9\n";
    expect_size_refused("pole.asc", pole, strlen(pole), d, "cellsize 0.0001 degrees at latitude 89.9997 makes the terrain 0.000");
    const char *past = "ncols 3\nnrows 3\nxllcorner 10\nyllcorner 89.999\ncellsize 0.001\n1 2 3\n4 5 6\n7 8 9\n";
    const char *pp = test_path("past.asc");
    REQUIRE(test_write(pp, past, strlen(past)));
    sy_error pe = {0};
    terrain_heightfield hf;
    CHECK(terrain_load(&(terrain_desc){.source = pp}, &hf, &pe) == SY_ERR_INPUT && strstr(pe.msg, "past.asc") &&
          strstr(pe.msg, "past the pole"));
    /* Sizes given would keep such grids. */
    REQUIRE(load(test_path("tiny.asc"), (terrain_desc){.size_x_m = 10, .size_z_m = 10}, &hf, &pe));
    CHECK(hf.size_x == 10 && hf.size_z == 10);
    terrain_free(&hf);
    /* A thin heightmap: 2048 m on its long side leaves half a metre on the
     * other; one size given keeps the aspect; both given are taken. */
    static unsigned char pgm[16384];
    size_t n = make_pgm(pgm, 4097, 2, 255);
    expect_size_refused("thin.pgm", pgm, n, d, "a 4097x2 heightmap makes the terrain 2048 x 0.5 m");
    expect_size_refused("thin.pgm", pgm, n, (terrain_desc){.size_x_m = 1000},
                        "terrain.size_x_m = 1000 with a 4097x2 heightmap makes the terrain 1000 x 0.244");
    REQUIRE(load(test_path("thin.pgm"), (terrain_desc){.size_x_m = 1000, .size_z_m = 1}, &hf, &pe));
    CHECK(hf.size_x == 1000 && hf.size_z == 1);
    terrain_free(&hf);
    /* Sizes given outside the bounds, for any source. */
    float bad[4] = {0.5f, 1e-30f, 2e7f, -1.0f};
    for (int k = 0; k < 4; k++) {
        sy_error se = {0};
        CHECK(terrain_load(&(terrain_desc){.size_z_m = bad[k], .resolution = 9}, &hf, &se) == SY_ERR_INPUT &&
              strstr(se.msg, "terrain.size_z_m") && strstr(se.msg, "1..1e7"));
    }
    /* The bounds themselves are sizes. */
    const char *one = "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n3 4\n";
    const char *po = test_path("one.asc");
    REQUIRE(test_write(po, one, strlen(one)));
    REQUIRE(load(po, d, &hf, &pe));
    CHECK(hf.size_x == 1 && hf.size_z == 1);
    terrain_free(&hf);
    REQUIRE(terrain_load(&(terrain_desc){.size_x_m = 1e7f, .resolution = 9}, &hf, &pe) == SY_OK);
    CHECK(hf.size_x == 1e7f && hf.size_z == 1e7f);
    terrain_free(&hf);
    return 0;
}

/* ---- procedural ----------------------------------------------------------- */

static int t_procedural(void)
{
    sy_error e = {0};
    terrain_heightfield a, b, b3, c;
    /* 457 samples: 4x4 erosion tiles, several of each colour at once. */
    terrain_desc d = {.seed = 11, .resolution = 457, .size_x_m = 2048};
    REQUIRE(terrain_load(&d, &a, &e) == SY_OK);
    /* The same landscape and erosion on one thread or three. */
    d.threads = 1;
    REQUIRE(terrain_load(&d, &b, &e) == SY_OK);
    d.threads = 3;
    REQUIRE(terrain_load(&d, &b3, &e) == SY_OK);
    d.seed = 12;
    REQUIRE(terrain_load(&d, &c, &e) == SY_OK);
    size_t n = 457 * 457;
    CHECK(memcmp(a.h, b.h, n * sizeof(float)) == 0);
    CHECK(memcmp(a.h, b3.h, n * sizeof(float)) == 0);
    CHECK(memcmp(a.h, c.h, n * sizeof(float)) != 0);
    CHECK_NEAR(a.h_min, 0, 1e-3);
    CHECK_NEAR(a.h_max, 350, 1e-3);
    CHECK_NEAR(a.size_z, 2048, 1e-3);
    /* A landscape, not noise or a plain: flat valley floors, steep ridges. */
    int flat = 0, steep = 0, total = 0;
    for (float z = 20; z < 2028; z += 16)
        for (float x = 20; x < 2028; x += 16) {
            float s = terrain_slope_deg(&a, x, z);
            flat += s < 5.0f;
            steep += s > 30.0f;
            total++;
        }
    CHECK_MSG(flat > total / 10, "%d of %d points flat", flat, total);
    CHECK_MSG(steep > total / 100 && steep < total / 3, "%d of %d points steep", steep, total);
    terrain_free(&a);
    terrain_free(&b);
    terrain_free(&b3);
    terrain_free(&c);
    return 0;
}

/* ---- raycasts ------------------------------------------------------------- */

static int t_raycast_matches_mesh(void)
{
    sy_error e = {0};
    terrain_heightfield hf;
    REQUIRE(terrain_load(&(terrain_desc){.seed = 3, .resolution = 513}, &hf, &e) == SY_OK);
    for (int kind = 0; kind < 2; kind++) {
        terrain_rt *rt;
        REQUIRE(terrain_rt_create(&hf, kind ? TERRAIN_RT_TRIANGLES : TERRAIN_RT_GRID, &rt, &e) == SY_OK);
        enum { N = 100000 };
        float *xz = malloc(2 * N * sizeof(float)), *y = malloc(N * sizeof(float)), *nrm = malloc(3 * N * sizeof(float));
        uint32_t *g = malloc(N * sizeof(uint32_t));
        sy_rng r;
        sy_rng_init(&r, 99, (uint64_t)kind);
        for (int k = 0; k < N; k++) {
            xz[2 * k] = sy_rng_range(&r, 0, hf.size_x);
            xz[2 * k + 1] = sy_rng_range(&r, 0, hf.size_z);
        }
        /* Exactly on grid lines and corners too. */
        for (int k = 0; k < 512; k++) {
            xz[2 * k] = (float)(k % 64) * hf.size_x / 512.0f;
            xz[2 * k + 1] = (float)(k / 8) * hf.size_z / 512.0f;
        }
        terrain_raycast_down(rt, N, xz, y, nrm, g, 2);
        double worst = 0;
        int misses = 0, wrong_geom = 0, down = 0;
        for (int k = 0; k < N; k++) {
            if (!isfinite(y[k])) {
                misses++;
                continue;
            }
            double d = fabs(y[k] - terrain_height_tri(&hf, xz[2 * k], xz[2 * k + 1]));
            worst = d > worst ? d : worst;
            wrong_geom += g[k] != TERRAIN_GEOM_GROUND;
            down += nrm[3 * k + 1] <= 0;
        }
        CHECK_MSG(worst <= 1e-3, "%s: worst height difference %g m", kind ? "triangles" : "grid", worst);
        CHECK(misses == 0 && wrong_geom == 0 && down == 0);
        /* One thread gives the same answers; so does the single-ray call. */
        float *y1 = malloc(N * sizeof(float));
        terrain_raycast_down(rt, N, xz, y1, NULL, NULL, 1);
        CHECK(memcmp(y, y1, N * sizeof(float)) == 0);
        for (int k = 0; k < 1000; k++) CHECK_NEAR(terrain_raycast_down1(rt, xz[2 * k], xz[2 * k + 1], NULL), y[k], 1e-4);
        /* Off the terrain: a miss. */
        uint32_t gid;
        CHECK(isnan(terrain_raycast_down1(rt, -10.0f, 5.0f, &gid)) && gid == TERRAIN_GEOM_NONE);
        free(y1);
        free(xz);
        free(y);
        free(nrm);
        free(g);
        terrain_rt_destroy(rt);
    }
    terrain_rt_destroy(NULL);
    terrain_free(&hf);
    return 0;
}

static int t_raycast_obstacle(void)
{
    sy_error e = {0};
    terrain_heightfield hf;
    REQUIRE(make_surface(33, 33, 100, 100, plane, &hf));
    terrain_rt *rt;
    REQUIRE(terrain_rt_create(&hf, TERRAIN_RT_GRID, &rt, &e) == SY_OK);
    /* A flat roof 40 m up over x, z in [20, 40]. */
    float roof[12] = {20, 40, 20, 40, 40, 20, 40, 40, 40, 20, 40, 40};
    uint32_t idx[6] = {0, 2, 1, 1, 2, 3}, id = 0;
    REQUIRE(terrain_rt_add_mesh(rt, roof, 4, idx, 6, TERRAIN_OBSTACLE_BLOCKS, &id, &e) == SY_OK);
    terrain_rt_commit(rt);
    CHECK(id != TERRAIN_GEOM_GROUND && id != TERRAIN_GEOM_NONE);
    float xz[4] = {30, 30, 60, 60}, y[2], n[6];
    uint32_t g[2];
    terrain_raycast_down(rt, 2, xz, y, n, g, 0);
    CHECK(g[0] == id && g[1] == TERRAIN_GEOM_GROUND);
    CHECK_NEAR(y[0], 40, 1e-3);
    CHECK_NEAR(n[1], 1, 1e-5);
    CHECK_NEAR(y[1], plane(60, 60), 1e-3);
    uint32_t bad_idx[3] = {0, 1, 9};
    sy_error be = {0};
    CHECK(terrain_rt_add_mesh(rt, roof, 4, bad_idx, 3, TERRAIN_OBSTACLE_BLOCKS, &id, &be) == SY_ERR_INPUT);
    CHECK(terrain_rt_geometry_flags(rt, id) == TERRAIN_OBSTACLE_BLOCKS);
    CHECK(terrain_rt_geometry_flags(rt, TERRAIN_GEOM_GROUND) == TERRAIN_OBSTACLE_CARRIES);
    /* Rays in any direction: a slanting one meets the ground where the
     * height query says, one under the roof sees its underside, one
     * pointing away or of no length meets nothing. */
    terrain_hit hit;
    const float from[3] = {5, 80, 60}, slant[3] = {0.5f, -1, 0.3f};
    REQUIRE(terrain_raycast(rt, from, slant, 1000, &hit));
    CHECK(hit.geom == TERRAIN_GEOM_GROUND);
    CHECK_NEAR(hit.point[1], terrain_height(&hf, hit.point[0], hit.point[2]), 0.05);
    CHECK(hit.normal[1] > 0.5f && hit.dist > 0);
    const float below[3] = {30, 10, 30}, up[3] = {0, 3, 0}, none[3] = {0, 0, 0};
    REQUIRE(terrain_raycast(rt, below, up, 1000, &hit));
    CHECK(hit.geom == id);
    CHECK_NEAR(hit.dist, 30, 1e-3);
    CHECK_NEAR(hit.normal[1], -1, 1e-5);
    CHECK(!terrain_raycast(rt, from, up, 1000, &hit) && hit.geom == TERRAIN_GEOM_NONE);
    CHECK(!terrain_raycast(rt, from, none, 1000, &hit));
    CHECK(!terrain_raycast(rt, from, slant, 1.0f, &hit)); /* too short to reach */
    terrain_rt_destroy(rt);
    terrain_free(&hf);
    return 0;
}

/* ---- chunks ----------------------------------------------------------------- */

typedef struct {
    float *xyz;
    uint32_t *idx;
    size_t nv, ni;
} mesh;

/* Height of a chunk's boundary polyline along x = const (axis 0) or
 * z = const (axis 2) at coordinate t along the other axis. */
static int edge_height(const mesh *m, int axis, float at, float t, float *out)
{
    int other = axis == 0 ? 2 : 0;
    float best_lo = -INFINITY, best_hi = INFINITY, y_lo = 0, y_hi = 0;
    for (size_t v = 0; v < m->nv; v++) {
        const float *p = m->xyz + 3 * v;
        if (fabsf(p[axis] - at) > 1e-3f) continue;
        float c = p[other];
        if (c <= t && c > best_lo) best_lo = c, y_lo = p[1];
        if (c >= t && c < best_hi) best_hi = c, y_hi = p[1];
    }
    if (!isfinite(best_lo) || !isfinite(best_hi)) return 0;
    *out = best_hi > best_lo ? y_lo + (y_hi - y_lo) * (t - best_lo) / (best_hi - best_lo) : y_lo;
    return 1;
}

/* Of the vertices on the shared edges of chunks (16 quads of 1 m a side)
 * with meshes m, how many lie off the neighbour's edge; `checked` counts
 * them all. */
static int edge_gaps(const terrain_chunks *c, const mesh *m, int *checked)
{
    int gaps = 0;
    for (int k = 0; k < c->chunks_x * c->chunks_z; k++) {
        int cx = k % c->chunks_x, cz = k / c->chunks_x;
        for (int dir = 0; dir < 2; dir++) {
            int nx = cx + (dir == 0), nz = cz + (dir == 1);
            if (nx >= c->chunks_x || nz >= c->chunks_z) continue;
            int axis = dir == 0 ? 0 : 2;
            float at = dir == 0 ? (float)(nx * 16) : (float)(nz * 16);
            const mesh *pair[2] = {&m[k], &m[nz * c->chunks_x + nx]};
            for (int side = 0; side < 2; side++)
                for (size_t v = 0; v < pair[side]->nv; v++) {
                    const float *p = pair[side]->xyz + 3 * v;
                    if (fabsf(p[axis] - at) > 1e-3f) continue;
                    float y;
                    (*checked)++;
                    if (!edge_height(pair[1 - side], axis, at, p[axis == 0 ? 2 : 0], &y) || fabsf(y - p[1]) > 1e-4f)
                        gaps++;
                }
        }
    }
    return gaps;
}

static float rough(float x, float z) { return 20.0f * sinf(x * 0.7f) * cosf(z * 0.45f) + 3.0f * sinf(x * 3.1f + z * 2.3f); }

/* The rough surface on 129 x 99 samples, 1 m apart, in chunks of 16
 * quads: the last column and row of chunks are ragged. */
static int rough_chunks(terrain_heightfield *hf, terrain_chunks *c)
{
    sy_error e = {0};
    if (!make_surface(129, 99, 128, 98, rough, hf)) return 0;
    if (terrain_chunks_create(hf, 16, c, &e) == SY_OK) return 1;
    terrain_free(hf);
    return 0;
}

static int t_chunks_no_cracks(void)
{
    terrain_heightfield hf;
    terrain_chunks c;
    REQUIRE(rough_chunks(&hf, &c));
    CHECK(c.chunks_x == 8 && c.chunks_z == 7 && c.lod_count == TERRAIN_LODS);
    int nc = c.chunks_x * c.chunks_z;
    mesh *m = calloc((size_t)nc, sizeof *m);
    int *lod = malloc((size_t)nc * sizeof(int));
    sy_rng r;
    sy_rng_init(&r, 1, 2);
    for (int trial = 0; trial < 6; trial++) {
        for (int k = 0; k < nc; k++) lod[k] = trial == 0 ? 0 : (int)sy_rng_below(&r, (uint32_t)c.lod_count);
        for (int cz = 0; cz < c.chunks_z; cz++)
            for (int cx = 0; cx < c.chunks_x; cx++) {
                int k = cz * c.chunks_x + cx;
                int nb[4] = {cx > 0 ? lod[k - 1] : -1, cx + 1 < c.chunks_x ? lod[k + 1] : -1,
                             cz > 0 ? lod[k - c.chunks_x] : -1, cz + 1 < c.chunks_z ? lod[k + c.chunks_x] : -1};
                free(m[k].xyz);
                free(m[k].idx);
                m[k].xyz = malloc(terrain_chunk_vertex_bound(&c) * 3 * sizeof(float));
                m[k].idx = malloc(terrain_chunk_index_bound(&c) * sizeof(uint32_t));
                m[k].ni = terrain_chunk_mesh(&hf, &c, cx, cz, lod[k], nb, m[k].xyz, m[k].idx, &m[k].nv);
                CHECK(m[k].nv <= terrain_chunk_vertex_bound(&c) && m[k].ni <= terrain_chunk_index_bound(&c));
                /* The neighbours move vertices, never the triangles. */
                CHECK(m[k].ni == 3 * (size_t)c.triangles[(size_t)k * TERRAIN_LODS + (size_t)lod[k]]);
                CHECK(m[k].ni / 3 <= terrain_chunk_level_triangles(&c, lod[k]));
                /* Every triangle faces up: counter-clockwise from above. */
                for (size_t t = 0; t < m[k].ni; t += 3) {
                    const float *a = m[k].xyz + 3 * m[k].idx[t], *b = m[k].xyz + 3 * m[k].idx[t + 1],
                                *d = m[k].xyz + 3 * m[k].idx[t + 2];
                    float ux = b[0] - a[0], uz = b[2] - a[2], vx = d[0] - a[0], vz = d[2] - a[2];
                    CHECK(uz * vx - ux * vz > 0);
                }
            }
        /* Along every shared edge each side's vertices lie on the other's edge. */
        int checked = 0, gaps = edge_gaps(&c, m, &checked);
        CHECK_MSG(gaps == 0, "trial %d: %d of %d edge vertices off the neighbour's edge", trial, gaps, checked);
        CHECK(checked > 0);
        /* Every sample lies within the worst error of the LODs that meet
         * around it; trial 1 has all chunks at one LOD past 0. */
        if (trial == 1)
            for (int k = 0; k < nc; k++) lod[k] = 3;
        if (trial != 1) continue;
        for (int cz = 0; cz < c.chunks_z; cz++)
            for (int cx = 0; cx < c.chunks_x; cx++) {
                int k = cz * c.chunks_x + cx;
                int nb[4] = {cx > 0 ? 3 : -1, cx + 1 < c.chunks_x ? 3 : -1, cz > 0 ? 3 : -1, cz + 1 < c.chunks_z ? 3 : -1};
                m[k].ni = terrain_chunk_mesh(&hf, &c, cx, cz, 3, nb, m[k].xyz, m[k].idx, &m[k].nv);
                float allowed = 0.0f;
                for (int dz = -1; dz <= 1; dz++)
                    for (int dx = -1; dx <= 1; dx++) {
                        int x = cx + dx, z = cz + dz;
                        if (x >= 0 && z >= 0 && x < c.chunks_x && z < c.chunks_z)
                            allowed = fmaxf(allowed, c.error_m[(size_t)(z * c.chunks_x + x) * TERRAIN_LODS + 3]);
                    }
                float worst = 0.0f;
                for (int j = cz * 16; j <= (cz + 1) * 16 && j < 99; j++)
                    for (int i = cx * 16; i <= (cx + 1) * 16 && i < 129; i++) {
                        float x = (float)i, z = (float)j, y = NAN;
                        for (size_t t = 0; t < m[k].ni && isnan(y); t += 3) {
                            const float *a = m[k].xyz + 3 * m[k].idx[t], *b = m[k].xyz + 3 * m[k].idx[t + 1],
                                        *d = m[k].xyz + 3 * m[k].idx[t + 2];
                            float den = (b[2] - d[2]) * (a[0] - d[0]) + (d[0] - b[0]) * (a[2] - d[2]);
                            float l1 = ((b[2] - d[2]) * (x - d[0]) + (d[0] - b[0]) * (z - d[2])) / den;
                            float l2 = ((d[2] - a[2]) * (x - d[0]) + (a[0] - d[0]) * (z - d[2])) / den;
                            if (l1 >= -1e-5f && l2 >= -1e-5f && 1 - l1 - l2 >= -1e-5f) y = l1 * a[1] + l2 * b[1] + (1 - l1 - l2) * d[1];
                        }
                        CHECK(!isnan(y));
                        if (!isnan(y)) worst = fmaxf(worst, fabsf(y - terrain_sample(&hf, i, j)));
                    }
                CHECK_MSG(worst <= allowed + 1e-3f, "chunk %d: %.3f m off, LODs around allow %.3f", k, (double)worst,
                          (double)allowed);
            }
        /* Past LOD 0 the bisection leaves out what the rough surface lets
         * it: fewer triangles than the full grid. */
        CHECK(c.triangles[3 * TERRAIN_LODS + 3] < c.triangles[3 * TERRAIN_LODS]);
    }
    /* At full detail the mesh is the terrain's triangulated surface. */
    for (int k = 0; k < 2000; k++) {
        float x = sy_rng_range(&r, 0, 128), z = sy_rng_range(&r, 0, 98);
        int cx = (int)(x / 16), cz = (int)(z / 16);
        cx = cx >= c.chunks_x ? c.chunks_x - 1 : cx;
        cz = cz >= c.chunks_z ? c.chunks_z - 1 : cz;
        size_t nv;
        int nb[4] = {0, 0, 0, 0};
        mesh mm = {malloc(terrain_chunk_vertex_bound(&c) * 3 * sizeof(float)),
                   malloc(terrain_chunk_index_bound(&c) * sizeof(uint32_t)), 0, 0};
        mm.ni = terrain_chunk_mesh(&hf, &c, cx, cz, 0, nb, mm.xyz, mm.idx, &nv);
        int found = 0;
        for (size_t t = 0; t < mm.ni && !found; t += 3) {
            const float *a = mm.xyz + 3 * mm.idx[t], *b = mm.xyz + 3 * mm.idx[t + 1], *d = mm.xyz + 3 * mm.idx[t + 2];
            float den = (b[2] - d[2]) * (a[0] - d[0]) + (d[0] - b[0]) * (a[2] - d[2]);
            float l1 = ((b[2] - d[2]) * (x - d[0]) + (d[0] - b[0]) * (z - d[2])) / den;
            float l2 = ((d[2] - a[2]) * (x - d[0]) + (a[0] - d[0]) * (z - d[2])) / den;
            float l3 = 1 - l1 - l2;
            if (l1 >= -1e-5f && l2 >= -1e-5f && l3 >= -1e-5f) {
                found = 1;
                CHECK_NEAR(l1 * a[1] + l2 * b[1] + l3 * d[1], terrain_height_tri(&hf, x, z), 1e-3);
            }
        }
        CHECK(found);
        free(mm.xyz);
        free(mm.idx);
    }
    for (int k = 0; k < nc; k++) {
        free(m[k].xyz);
        free(m[k].idx);
    }
    free(m);
    free(lod);
    terrain_chunks_free(&c);
    terrain_free(&hf);
    return 0;
}

/* Height of mesh m at (x, z) from its triangles; NAN outside them. */
static float mesh_height(const mesh *m, float x, float z)
{
    for (size_t t = 0; t < m->ni; t += 3) {
        const float *a = m->xyz + 3 * m->idx[t], *b = m->xyz + 3 * m->idx[t + 1], *d = m->xyz + 3 * m->idx[t + 2];
        float den = (b[2] - d[2]) * (a[0] - d[0]) + (d[0] - b[0]) * (a[2] - d[2]);
        float l1 = ((b[2] - d[2]) * (x - d[0]) + (d[0] - b[0]) * (z - d[2])) / den;
        float l2 = ((d[2] - a[2]) * (x - d[0]) + (a[0] - d[0]) * (z - d[2])) / den;
        if (l1 >= -1e-5f && l2 >= -1e-5f && 1 - l1 - l2 >= -1e-5f) return l1 * a[1] + l2 * b[1] + (1 - l1 - l2) * d[1];
    }
    return NAN;
}

/* Morphing (so no chunk pops when its LOD changes): chunks morphing by
 * any amounts still meet without cracks; a chunk morphed whole shows its
 * next level's surface, so the switch changes nothing; and as the allowed
 * error grows a chunk's morph reaches 1 as it switches and starts again
 * from 0 after. */
static int t_chunks_morph(void)
{
    terrain_heightfield hf;
    terrain_chunks c;
    REQUIRE(rough_chunks(&hf, &c));
    int nc = c.chunks_x * c.chunks_z;
    size_t vb = terrain_chunk_vertex_bound(&c), ib = terrain_chunk_index_bound(&c);
    mesh *m = calloc((size_t)nc, sizeof *m);
    float *morph = malloc((size_t)nc * sizeof(float)), *targets = malloc(vb * 4 * sizeof(float));
    int *lod = malloc((size_t)nc * sizeof(int));
    for (int k = 0; k < nc; k++) m[k].xyz = malloc(vb * 3 * sizeof(float)), m[k].idx = malloc(ib * sizeof(uint32_t));
    mesh next = {malloc(vb * 3 * sizeof(float)), malloc(ib * sizeof(uint32_t)), 0, 0};
    sy_rng r;
    sy_rng_init(&r, 3, 4);
    int steps[4][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}}, moved = 0, fully = 0;
    for (int trial = 0; trial < 6; trial++) {
        for (int k = 0; k < nc; k++) {
            lod[k] = (int)sy_rng_below(&r, (uint32_t)c.lod_count);
            morph[k] = trial == 0 ? 1.0f : trial == 1 ? 0.5f : sy_rng_range(&r, 0, 1);
        }
        for (int k = 0; k < nc; k++) {
            int cx = k % c.chunks_x, cz = k / c.chunks_x, nb[4], nbk[4];
            for (int s = 0; s < 4; s++) {
                int x = cx + steps[s][0], z = cz + steps[s][1];
                int in = x >= 0 && z >= 0 && x < c.chunks_x && z < c.chunks_z;
                nb[s] = in ? lod[z * c.chunks_x + x] : -1, nbk[s] = in ? z * c.chunks_x + x : k;
            }
            m[k].ni = terrain_chunk_mesh(&hf, &c, cx, cz, lod[k], nb, m[k].xyz, m[k].idx, &m[k].nv);
            terrain_chunk_morph_targets(&hf, &c, cx, cz, lod[k], nb, m[k].xyz, m[k].nv, targets);
            /* With no morph nothing moves; whole, the mesh is the next level's surface. */
            int nl = terrain_chunk_next_lod(&c, cx, cz, lod[k]);
            if (trial == 0 && nl > lod[k]) {
                next.ni = terrain_chunk_mesh(&hf, &c, cx, cz, nl, nb, next.xyz, next.idx, &next.nv);
                mesh whole = {malloc(vb * 3 * sizeof(float)), m[k].idx, m[k].nv, m[k].ni};
                for (size_t v = 0; v < m[k].nv; v++) {
                    memcpy(whole.xyz + 3 * v, m[k].xyz + 3 * v, 3 * sizeof(float));
                    float *t = targets + 4 * v;
                    int side = (int)t[3] - 1;
                    whole.xyz[3 * v + 1] = terrain_morph_height(m[k].xyz[3 * v + 1], t, (size_t)k,
                                                                (size_t)(side >= 0 ? nbk[side] : k), 1.0f, 0.0f);
                }
                float worst = 0.0f;
                for (int q = 0; q < 200; q++) {
                    float x = (float)(cx * 16) + sy_rng_range(&r, 0, 16), z = (float)(cz * 16) + sy_rng_range(&r, 0, 16);
                    float a = mesh_height(&whole, x, z), b = mesh_height(&next, x, z);
                    if (!isnan(a) && !isnan(b)) worst = fmaxf(worst, fabsf(a - b));
                }
                CHECK_MSG(worst < 1e-3f, "chunk %d morphed whole from LOD %d is %.4f m off LOD %d", k, lod[k], (double)worst, nl);
                fully++;
                free(whole.xyz);
            }
            for (size_t v = 0; v < m[k].nv; v++) {
                float *t = targets + 4 * v, y = m[k].xyz[3 * v + 1];
                int side = (int)t[3] - 1;
                CHECK(side >= -1 && side < 4);
                size_t other = (size_t)(side >= 0 ? nbk[side] : k);
                CHECK(terrain_morph_height(y, t, (size_t)k, other, 0.0f, 0.0f) == y);
                float ym = terrain_morph_height(y, t, (size_t)k, other, morph[k], morph[other]);
                moved += fabsf(ym - y) > 1e-3f;
                m[k].xyz[3 * v + 1] = ym;
            }
        }
        /* Along every shared edge each side's morphed vertices lie on the
         * other's morphed edge. */
        int checked = 0, gaps = edge_gaps(&c, m, &checked);
        CHECK_MSG(gaps == 0, "trial %d: %d of %d morphed edge vertices off the neighbour's edge", trial, gaps, checked);
    }
    CHECK(moved > 1000 && fully > 10);
    /* From one eye, the allowed error grown 1% a step: a chunk switches
     * only with its morph at (nearly) 1, and starts the next level at 0. */
    float eye[3] = {20, 60, 30}, *before = malloc((size_t)nc * sizeof(float));
    int *was = malloc((size_t)nc * sizeof(int)), switches = 0;
    for (int s = 0; s <= 600; s++) {
        float px = 0.05f * powf(1.01f, (float)s);
        terrain_chunks_select(&c, &hf, eye, 0.9f, 720, px, NULL, NULL, lod);
        terrain_chunks_morph(&c, &hf, eye, 0.9f, 720, px, NULL, NULL, lod, morph);
        for (int k = 0; k < nc; k++) {
            CHECK(morph[k] >= 0.0f && morph[k] <= 1.0f);
            if (s > 0 && lod[k] != was[k]) {
                switches++;
                CHECK(lod[k] == terrain_chunk_next_lod(&c, k % c.chunks_x, k / c.chunks_x, was[k]));
                CHECK_MSG(before[k] > 0.9f && morph[k] < 0.1f, "chunk %d: LOD %d to %d with morph %.2f, then %.2f", k,
                          was[k], lod[k], (double)before[k], (double)morph[k]);
            }
            if (s > 0 && lod[k] == was[k]) CHECK(morph[k] >= before[k] - 1e-6f && morph[k] - before[k] < 0.3f);
            was[k] = lod[k], before[k] = morph[k];
        }
    }
    CHECK(switches > 50);
    for (int k = 0; k < nc; k++) free(m[k].xyz), free(m[k].idx);
    free(m), free(morph), free(targets), free(lod), free(next.xyz), free(next.idx), free(before), free(was);
    terrain_chunks_free(&c);
    terrain_free(&hf);
    return 0;
}

/* Builds chunk k's mesh for the LODs in `lods` (neighbours as the renderer
 * passes them). */
static void chunk_mesh_for(const terrain_heightfield *hf, const terrain_chunks *c, const int *lods, int k, mesh *out)
{
    int cx = k % c->chunks_x, cz = k / c->chunks_x;
    int nb[4] = {cx > 0 ? lods[k - 1] : -1, cx + 1 < c->chunks_x ? lods[k + 1] : -1,
                 cz > 0 ? lods[k - c->chunks_x] : -1, cz + 1 < c->chunks_z ? lods[k + c->chunks_x] : -1};
    out->ni = terrain_chunk_mesh(hf, c, cx, cz, lods[k], nb, out->xyz, out->idx, &out->nv);
}

static int same_mesh(const mesh *a, const mesh *b)
{
    return a->nv == b->nv && a->ni == b->ni && memcmp(a->xyz, b->xyz, a->nv * 3 * sizeof(float)) == 0 &&
           memcmp(a->idx, b->idx, a->ni * sizeof(uint32_t)) == 0;
}

static int t_chunks_dirty(void)
{
    terrain_heightfield hf;
    terrain_chunks c;
    REQUIRE(rough_chunks(&hf, &c));
    int nc = c.chunks_x * c.chunks_z, w = c.chunks_x;
    int *old_lods = malloc((size_t)nc * sizeof(int)), *new_lods = malloc((size_t)nc * sizeof(int));
    unsigned char *dirty = malloc((size_t)nc);
    mesh ma = {malloc(terrain_chunk_vertex_bound(&c) * 3 * sizeof(float)),
               malloc(terrain_chunk_index_bound(&c) * sizeof(uint32_t)), 0, 0};
    mesh mb = {malloc(terrain_chunk_vertex_bound(&c) * 3 * sizeof(float)),
               malloc(terrain_chunk_index_bound(&c) * sizeof(uint32_t)), 0, 0};
    REQUIRE(old_lods && new_lods && dirty && ma.xyz && ma.idx && mb.xyz && mb.idx);

    /* Nothing built yet: everything; no change: nothing. */
    for (int k = 0; k < nc; k++) old_lods[k] = new_lods[k] = 1;
    CHECK(terrain_chunks_dirty(&c, NULL, new_lods, dirty) == (size_t)nc);
    for (int k = 0; k < nc; k++) CHECK(dirty[k] == 1);
    CHECK(terrain_chunks_dirty(&c, old_lods, new_lods, dirty) == 0);
    for (int k = 0; k < nc; k++) CHECK(dirty[k] == 0);

    /* One chunk in the middle of a field changes LOD: it and the four it
     * meets, whose edges follow it, whether it gets finer or coarser. */
    int mid = 3 * w + 4, around[4] = {mid - 1, mid + 1, mid - w, mid + w};
    int cases[][3] = {{1, 1, 2}, {1, 2, 1}, {1, 1, 0}, {3, 1, 2}, {0, 1, 2}, {1, 2, 3}};
    for (size_t t = 0; t < sizeof cases / sizeof cases[0]; t++) {
        for (int k = 0; k < nc; k++) old_lods[k] = new_lods[k] = cases[t][0];
        old_lods[mid] = cases[t][1];
        new_lods[mid] = cases[t][2];
        CHECK_MSG(terrain_chunks_dirty(&c, old_lods, new_lods, dirty) == 5, "case %zu", t);
        CHECK(dirty[mid] == 1);
        for (int n = 0; n < 4; n++) CHECK_MSG(dirty[around[n]] == 1, "case %zu edge %d", t, n);
    }

    /* Random changes: exactly the chunks whose own or a neighbour's LOD
     * changed are marked; a chunk left clean keeps exactly its mesh, and a
     * square chunk whose new LOD has another triangle count really gets
     * another mesh (the last row, two quads tall, keeps its grid). */
    sy_rng r;
    sy_rng_init(&r, 7, 3);
    for (int trial = 0; trial < 20; trial++) {
        for (int k = 0; k < nc; k++) {
            old_lods[k] = (int)sy_rng_below(&r, (uint32_t)c.lod_count);
            new_lods[k] = sy_rng_below(&r, 4) == 0 ? (int)sy_rng_below(&r, (uint32_t)c.lod_count) : old_lods[k];
        }
        size_t marked = terrain_chunks_dirty(&c, old_lods, new_lods, dirty), count = 0;
        for (int k = 0; k < nc; k++) {
            int x = k % w, z = k / w, moved = old_lods[k] != new_lods[k];
            for (int n = 0; n < 4; n++) {
                int nx = x + (n == 1) - (n == 0), nz = z + (n == 3) - (n == 2);
                if (nx >= 0 && nz >= 0 && nx < w && nz < c.chunks_z) moved |= old_lods[nz * w + nx] != new_lods[nz * w + nx];
            }
            CHECK_MSG(dirty[k] == moved, "trial %d: chunk %d", trial, k);
            chunk_mesh_for(&hf, &c, old_lods, k, &ma);
            chunk_mesh_for(&hf, &c, new_lods, k, &mb);
            int same = same_mesh(&ma, &mb);
            if (!dirty[k]) CHECK_MSG(same, "trial %d: chunk %d changed unmarked", trial, k);
            else if (z < c.chunks_z - 1 && c.triangles[(size_t)k * TERRAIN_LODS + (size_t)old_lods[k]] !=
                                               c.triangles[(size_t)k * TERRAIN_LODS + (size_t)new_lods[k]])
                CHECK_MSG(!same, "trial %d: chunk %d changed LOD, same mesh", trial, k);
            count += dirty[k];
        }
        CHECK(count == marked);
    }
    free(ma.xyz);
    free(ma.idx);
    free(mb.xyz);
    free(mb.idx);
    free(old_lods);
    free(new_lods);
    free(dirty);
    terrain_chunks_free(&c);
    terrain_free(&hf);
    return 0;
}

static float hills(float x, float z) { return 50.0f * sinf(x / 100.0f) * cosf(z / 130.0f); }

/* Shares of contrast for terrain_chunks_select: one value everywhere, or
 * a haze that halves it every `reach` metres. */
static float _constant_share(float dist, void *user)
{
    (void)dist;
    return *(const float *)user;
}

static float _haze_share(float dist, void *user) { return exp2f(-dist / *(const float *)user); }

static int t_chunks_lod_select(void)
{
    sy_error e = {0};
    terrain_heightfield hf;
    REQUIRE(make_surface(257, 257, 1024, 1024, hills, &hf));
    terrain_chunks c;
    REQUIRE(terrain_chunks_create(&hf, 0, &c, &e) == SY_OK);
    CHECK(c.chunk_quads == 16 && c.chunks_x == 16); /* the default */
    terrain_chunks_free(&c);
    /* In chunks of 32 this smooth surface's error is even enough that a
     * farther chunk is never finer; smaller ones follow its curvature. */
    REQUIRE(terrain_chunks_create(&hf, 32, &c, &e) == SY_OK);
    CHECK(c.chunk_quads == 32 && c.chunks_x == 8);
    int nc = c.chunks_x * c.chunks_z;
    for (int k = 0; k < nc; k++) {
        CHECK(c.error_m[k * c.lod_count] == 0.0f);
        for (int l = 1; l < c.lod_count; l++) CHECK(c.error_m[k * c.lod_count + l] >= c.error_m[k * c.lod_count + l - 1]);
        CHECK(c.bounds[2 * k] <= c.bounds[2 * k + 1]);
    }
    int lods[64];
    float eye[3] = {16, 30, 16};
    terrain_chunks_select(&c, &hf, eye, 0.9f, 720, 1.5f, NULL, NULL, lods);
    CHECK(lods[0] == 0);                 /* under the eye: full detail */
    CHECK(lods[nc - 1] > lods[0]);       /* the far corner: coarser */
    for (int cx = 1; cx < c.chunks_x; cx++) CHECK(lods[cx] >= lods[cx - 1]); /* never finer farther away */
    float high[3] = {16, 1000, 16};
    /* Through haze an error shows less: half the contrast allows twice the
     * error, a haze closing with distance coarsens only the far chunks,
     * and a contrast of nothing (or not a number) allows 20 times. */
    int hazy[64], twice[64];
    float half = 0.5f, nan_share = NAN;
    terrain_chunks_select(&c, &hf, eye, 0.9f, 720, 1.5f, _constant_share, &half, hazy);
    terrain_chunks_select(&c, &hf, eye, 0.9f, 720, 3.0f, NULL, NULL, twice);
    CHECK(memcmp(hazy, twice, sizeof(int) * (size_t)nc) == 0);
    terrain_chunks_select(&c, &hf, eye, 0.9f, 720, 1.5f, _constant_share, &nan_share, hazy);
    terrain_chunks_select(&c, &hf, eye, 0.9f, 720, 30.0f, NULL, NULL, twice);
    CHECK(memcmp(hazy, twice, sizeof(int) * (size_t)nc) == 0);
    float reach = 60.0f;
    terrain_chunks_select(&c, &hf, eye, 0.9f, 720, 1.5f, _haze_share, &reach, hazy);
    int coarser = 0;
    for (int k = 0; k < nc; k++) {
        CHECK(hazy[k] >= lods[k]);
        coarser += hazy[k] > lods[k];
    }
    CHECK(hazy[0] == lods[0] && coarser > 0);
    terrain_chunks_select(&c, &hf, high, 0.9f, 720, 1e9f, NULL, NULL, lods);
    for (int k = 0; k < nc; k++) CHECK(lods[k] == c.lod_count - 1);
    sy_error be = {0};
    terrain_chunks bad;
    CHECK(terrain_chunks_create(&hf, 24, &bad, &be) == SY_ERR_INPUT);
    terrain_chunks_free(&c);
    terrain_free(&hf);
    /* The default size grows past 128 chunks a side. */
    REQUIRE(make_surface(4097, 5, 4096, 4, hills, &hf));
    REQUIRE(terrain_chunks_create(&hf, 0, &c, &e) == SY_OK);
    CHECK(c.chunk_quads == 32 && c.chunks_x == 128 && c.chunks_z == 1);
    terrain_chunks_free(&c);
    terrain_free(&hf);
    return 0;
}

/* ---- lighting and views ---------------------------------------------------------- */

static float ramp_east(float x, float z) { (void)z; return 0.1f * x; }
static float wall(float x, float z) { (void)z; return fabsf(x - 50.0f) < 2.0f ? 30.0f : 0.0f; }

/* Chunks behind nearer ground: every sample of a hidden chunk is out of
 * sight (a ray to it hits the ground first), on the default landscape from
 * many eyes; from a valley most of the land is hidden; nothing is over flat
 * ground, from under the ground or from outside the terrain. */
static int t_chunks_hidden(void)
{
    sy_error e = {0};
    terrain_heightfield hf;
    REQUIRE(terrain_load(&(terrain_desc){.seed = 11, .resolution = 513, .size_x_m = 2048}, &hf, &e) == SY_OK);
    terrain_chunks c;
    REQUIRE(terrain_chunks_create(&hf, 16, &c, &e) == SY_OK);
    terrain_rt *rt;
    REQUIRE(terrain_rt_create(&hf, TERRAIN_RT_TRIANGLES, &rt, &e) == SY_OK);
    size_t nc = (size_t)c.chunks_x * (size_t)c.chunks_z, *all = malloc(nc * sizeof *all);
    unsigned char *hidden = malloc(nc);
    for (size_t k = 0; k < nc; k++) all[k] = k;
    float dx = hf.size_x / (float)(hf.width - 1);
    sy_rng r;
    sy_rng_init(&r, 21, 0);
    size_t total = 0, seen_wrongly = 0, most = 0, boxes_hidden = 0;
    terrain_horizon *horizon;
    REQUIRE(terrain_horizon_create(&horizon, &e) == SY_OK);
    float nowhere[3] = {0, 0, 0}, somewhere[3] = {10, 10, 10};
    CHECK(!terrain_horizon_hides(horizon, nowhere, somewhere)); /* empty */
    static const float above[] = {1.7f, 12.0f, 40.0f, 200.0f};
    for (int k = 0; k < 24; k++) {
        float eye[3] = {sy_rng_range(&r, 50, 1998), 0, sy_rng_range(&r, 50, 1998)};
        eye[1] = terrain_height(&hf, eye[0], eye[2]) + above[k % 4];
        size_t n = terrain_chunks_hidden(&c, &hf, eye, all, nc, hidden, horizon);
        size_t counted = 0;
        for (size_t q = 0; q < nc; q++) {
            counted += hidden[q];
            if (!hidden[q]) continue;
            int cx = (int)(q % (size_t)c.chunks_x), cz = (int)(q / (size_t)c.chunks_x);
            for (int j = cz * 16; j <= cz * 16 + 16; j += 2)
                for (int i = cx * 16; i <= cx * 16 + 16; i += 2) {
                    float p[3] = {(float)i * dx, terrain_sample(&hf, i, j), (float)j * dx};
                    float d[3] = {p[0] - eye[0], p[1] - eye[1], p[2] - eye[2]};
                    float len = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                    terrain_hit hit;
                    /* Out of sight: the ray meets the ground well before the point. */
                    if (!terrain_raycast(rt, eye, d, len, &hit) || hit.dist > len - 0.5f) seen_wrongly++;
                }
        }
        CHECK(counted == n);
        total += n;
        /* Boxes like cells of plants (16 m across, up to 25 m over their
         * ground) that the horizon hides: the top face, whose rays are the
         * highest at each place, is out of sight everywhere. */
        for (int q = 0; q < 100; q++) {
            float lo[3] = {sy_rng_range(&r, 0, 2032), 0, sy_rng_range(&r, 0, 2032)}, hi[3] = {lo[0] + 16, 0, lo[2] + 16};
            lo[1] = INFINITY, hi[1] = -INFINITY;
            for (float z = lo[2]; z <= hi[2]; z += 4)
                for (float x = lo[0]; x <= hi[0]; x += 4)
                    lo[1] = fminf(lo[1], terrain_height(&hf, x, z)), hi[1] = fmaxf(hi[1], terrain_height(&hf, x, z));
            hi[1] += 25.0f;
            if (!terrain_horizon_hides(horizon, lo, hi)) continue;
            boxes_hidden++;
            for (float z = lo[2]; z <= hi[2]; z += 4)
                for (float x = lo[0]; x <= hi[0]; x += 4) {
                    float d[3] = {x - eye[0], hi[1] - eye[1], z - eye[2]};
                    float len = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                    terrain_hit hit;
                    if (!terrain_raycast(rt, eye, d, len, &hit) || hit.dist > len - 0.5f) seen_wrongly++;
                }
        }
        most = n > most ? n : most;
    }
    CHECK_MSG(seen_wrongly == 0, "%zu samples of hidden chunks in sight", seen_wrongly);
    CHECK_MSG(most > nc / 2 && total > nc, "at most %zu of %zu chunks hidden (%zu over 24 eyes)", most, nc, total);
    CHECK_MSG(boxes_hidden > 200, "%zu of 2400 boxes hidden", boxes_hidden);
    printf("hidden chunks: %zu of %zu on average over 24 eyes, at most %zu; %zu of 2400 boxes hidden\n", total / 24,
           nc, most, boxes_hidden);
    /* Under the ground, outside the terrain, or over a plain: nothing. */
    float low[3] = {1000, terrain_height(&hf, 1000, 1000) - 1.0f, 1000}, out[3] = {-5, 400, 1000};
    CHECK(terrain_chunks_hidden(&c, &hf, low, all, nc, hidden, NULL) == 0 && !memchr(hidden, 1, nc));
    CHECK(terrain_chunks_hidden(&c, &hf, out, all, nc, hidden, horizon) == 0);
    CHECK(!terrain_horizon_hides(horizon, (float[3]){1500, -100, 1500}, (float[3]){1510, -90, 1510}));
    terrain_horizon_destroy(horizon);
    terrain_rt_destroy(rt);
    terrain_chunks_free(&c);
    terrain_free(&hf);
    REQUIRE(make_surface(129, 129, 512, 512, plane, &hf));
    REQUIRE(terrain_chunks_create(&hf, 16, &c, &e) == SY_OK);
    float eye[3] = {256, plane(256, 256) + 1.7f, 256};
    CHECK(terrain_chunks_hidden(&c, &hf, eye, all, (size_t)c.chunks_x * (size_t)c.chunks_z, hidden, NULL) == 0);
    terrain_chunks_free(&c);
    terrain_free(&hf);
    free(all);
    free(hidden);
    return 0;
}

static int t_lighting(void)
{
    terrain_heightfield hf;
    REQUIRE(make_surface(101, 101, 100, 100, wall, &hf));
    float sun_west[3] = {-0.7071f, 0.7071f, 0.0f}; /* 45 degrees up, in the west */
    float vis[101 * 101], sky[101 * 101];
    terrain_sun_visibility(&hf, sun_west, 101, 101, vis, 0);
    CHECK(vis[50 * 101 + 20] > 0.99f); /* west of the wall, facing the sun */
    CHECK(vis[50 * 101 + 60] < 0.01f); /* 8 m east of a 30 m wall: shadow */
    CHECK(vis[50 * 101 + 95] > 0.99f); /* beyond its 30 m shadow */
    terrain_sky_visibility(&hf, 101, 101, sky, 0);
    /* The wall hides more sky the closer one stands. */
    CHECK(sky[50 * 101 + 53] < sky[50 * 101 + 70]);
    CHECK(sky[50 * 101 + 70] < sky[50 * 101 + 95]);
    CHECK(sky[50 * 101 + 53] < 0.8f);
    terrain_free(&hf);
    REQUIRE(make_surface(33, 33, 100, 100, plane, &hf));
    terrain_sky_visibility(&hf, 33, 33, sky, 0);
    terrain_sun_visibility(&hf, sun_west, 33, 33, vis, 0);
    for (int k = 0; k < 33 * 33; k++) {
        CHECK(sky[k] > 0.85f); /* a gentle plane sees nearly all its sky */
        CHECK(vis[k] > 0.99f); /* and no shadow */
    }
    terrain_free(&hf);
    return 0;
}

static int t_suggest_view(void)
{
    terrain_heightfield hf;
    REQUIRE(make_surface(129, 129, 1000, 1000, ramp_east, &hf));
    terrain_view v;
    terrain_suggest_view(&hf, &v);
    /* On a slope rising to the east, the eye stands high and looks down it
     * (straight west or across the square's diagonal). */
    CHECK(v.eye[0] > 600);
    CHECK(v.eye[1] > terrain_height(&hf, v.eye[0], v.eye[2]));
    CHECK_MSG(sinf(v.yaw_deg * (float)M_PI / 180.0f) < -0.6f, "yaw %g", (double)v.yaw_deg);
    CHECK(v.pitch_deg < 0 && v.pitch_deg >= -45);
    terrain_free(&hf);
    sy_error e = {0};
    REQUIRE(terrain_load(&(terrain_desc){.resolution = 257}, &hf, &e) == SY_OK);
    terrain_suggest_view(&hf, &v);
    CHECK(v.eye[0] > 0 && v.eye[0] < hf.size_x && v.eye[2] > 0 && v.eye[2] < hf.size_z);
    CHECK(v.eye[1] > terrain_height(&hf, v.eye[0], v.eye[2]));
    terrain_free(&hf);
    /* Any terrain the library takes gets a view in bounded time: one so
     * small a step along it is zero, and one near the largest float. A
     * walk that never ends is cut off here by the alarm. */
    float sizes[2] = {1e-44f, 3e38f}, heights[33 * 33];
    for (int k = 0; k < 33 * 33; k++) heights[k] = (float)(k % 33) * 0.1f + (float)(k % 7);
    for (int k = 0; k < 2; k++) {
        REQUIRE(terrain_from_heights(33, 33, sizes[k], sizes[k], heights, &hf, &e) == SY_OK);
        alarm(60);
        terrain_suggest_view(&hf, &v);
        alarm(0);
        CHECK(v.eye[0] >= 0 && v.eye[0] <= hf.size_x && v.eye[2] >= 0 && v.eye[2] <= hf.size_z);
        CHECK(isfinite(v.yaw_deg) && v.pitch_deg >= -45 && v.pitch_deg <= 10);
        terrain_free(&hf);
    }
    return 0;
}

/* The one terrain-*.bin in `dir` (its path in `out`), or 0 when there are
 * none or several. */
static int cache_entry(const char *dir, char *out, size_t size)
{
    DIR *d = opendir(dir);
    int n = 0;
    struct dirent *e;
    while (d && (e = readdir(d)))
        if (strncmp(e->d_name, "terrain-", 8) == 0) n++, snprintf(out, size, "%s/%s", dir, e->d_name);
    if (d) closedir(d);
    return n == 1;
}

static int same_heights(const terrain_heightfield *a, const terrain_heightfield *b)
{
    return a->width == b->width && a->height == b->height &&
           memcmp(a->h, b->h, (size_t)a->width * (size_t)a->height * sizeof(float)) == 0;
}

/* A generated terrain is kept in the cache and taken from it again: the
 * same heights to the bit; what the file holds is what is taken; a damaged
 * or truncated entry is made again and rewritten; other inputs get their own
 * entry; a cache that cannot be written costs nothing but the keeping. */
static int t_cache(void)
{
    char dir[600], entry[900];
    snprintf(dir, sizeof dir, "%s/cache/sylva", test_dir());
    terrain_desc d = {.resolution = 97, .seed = 11, .size_x_m = 400};
    terrain_heightfield ref, hf;
    sy_error e = {0};
    REQUIRE(terrain_load(&d, &ref, &e) == SY_OK);
    d.cache_dir = dir;
    REQUIRE(terrain_load(&d, &hf, &e) == SY_OK);
    CHECK(same_heights(&hf, &ref));
    terrain_free(&hf);
    REQUIRE(cache_entry(dir, entry, sizeof entry));
    void *data;
    size_t size;
    REQUIRE(sy_file_read(entry, &data, &size, &e) == SY_OK);
    CHECK(size == 32 + 97u * 97u * 4u + 8u);
    /* A sound entry of other samples: taken as they are. */
    unsigned char *b = data;
    for (size_t k = 0; k < 97u * 97u; k++) {
        float v = k % 2 ? 0.25f : 0.75f;
        memcpy(b + 32 + 4 * k, &v, 4);
    }
    uint64_t sum = sy_hash_bytes(SY_FNV_START, b, size - 8);
    memcpy(b + size - 8, &sum, 8);
    REQUIRE(test_write(entry, b, size));
    REQUIRE(terrain_load(&d, &hf, &e) == SY_OK);
    CHECK_NEAR(hf.h[0], 0.75 * 350.0, 1e-3);
    CHECK_NEAR(hf.h[1], 0.25 * 350.0, 1e-3);
    terrain_free(&hf);
    /* One byte changed, then the file cut short: made again, kept again. */
    b[40] ^= 0x5a;
    REQUIRE(test_write(entry, b, size));
    for (int pass = 0; pass < 2; pass++) {
        REQUIRE(terrain_load(&d, &hf, &e) == SY_OK);
        CHECK(same_heights(&hf, &ref));
        terrain_free(&hf);
        void *again;
        size_t n;
        REQUIRE(sy_file_read(entry, &again, &n, &e) == SY_OK);
        CHECK(n == size && memcmp(again, (unsigned char *)data, 32) == 0);
        sy_free(again);
        REQUIRE(test_write(entry, b, size / 2));
    }
    sy_free(data);
    REQUIRE(terrain_load(&d, &hf, &e) == SY_OK);
    CHECK(same_heights(&hf, &ref));
    terrain_free(&hf);
    /* Another seed is another entry; the first stays. */
    d.seed = 12;
    REQUIRE(terrain_load(&d, &hf, &e) == SY_OK);
    CHECK(!same_heights(&hf, &ref));
    terrain_free(&hf);
    CHECK(!cache_entry(dir, entry, sizeof entry) && test_exists(entry));
    /* A cache under a file: nothing kept, the terrain made all the same. */
    char blocked[700];
    snprintf(blocked, sizeof blocked, "%s/file", test_dir());
    REQUIRE(test_write(blocked, "x", 1));
    snprintf(dir, sizeof dir, "%s/file/sylva", test_dir());
    d.seed = 11;
    REQUIRE(terrain_load(&d, &hf, &e) == SY_OK);
    CHECK(same_heights(&hf, &ref));
    terrain_free(&hf);
    terrain_free(&ref);
    return 0;
}

TEST_MAIN(TEST(t_sample_analytic), TEST(t_loader_png), TEST(t_loader_pgm), TEST(t_loader_r16),
          TEST(t_loader_asc), TEST(t_bad_inputs), TEST(t_sizes_bounded), TEST(t_procedural), TEST(t_cache), TEST(t_raycast_matches_mesh),
          TEST(t_raycast_obstacle), TEST(t_chunks_no_cracks), TEST(t_chunks_morph), TEST(t_chunks_dirty), TEST(t_chunks_lod_select), TEST(t_chunks_hidden),
          TEST(t_lighting),
          TEST(t_suggest_view))
