#include "core/core.h"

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
    /* Dropping the final IEND chunk may still decode; anything shorter must not. */
    CHECK(accepted <= 12);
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
    unsigned char big[] = {0x89, 'P', 'N', 'G', 13, 10, 26, 10, 0, 0, 0, 13, 'I', 'H', 'D', 'R', 0, 0, 0x40, 0,
                           0, 0, 0x40, 0, 16, 6, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 4, 'I', 'D', 'A', 'T', 0x78, 0x9c, 0, 0};
    sy_error be = {0};
    sy_image t;
    CHECK(sy_image_load_memory(big, sizeof big, "big.png", 0, &t, &be) == SY_ERR_INPUT && strstr(be.msg, "too large"));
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

TEST_MAIN(TEST(t_error_first_wins), TEST(t_log_capture), TEST(t_rng), TEST(t_alloc_hooks),
          TEST(t_png_roundtrip), TEST(t_png_truncated_every_length), TEST(t_atomic_write), TEST(t_paths),
          TEST(t_parallel_for))
