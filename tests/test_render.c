/* Image tests: the default scene drawn headless, on each backend. */
#include "render/render.h"
#include "scene/scene.h"

#include "test.h"
#include "test_util.h"

typedef struct {
    double r, g, b;
} rgb;

static rgb mean_rows(const sy_image *img, int y0, int y1)
{
    rgb m = {0, 0, 0};
    const unsigned char *p = img->pixels;
    size_t n = 0;
    for (int y = y0; y < y1; y++)
        for (int x = 0; x < img->width; x++, n++) {
            const unsigned char *q = p + 4 * ((size_t)y * (size_t)img->width + (size_t)x);
            m.r += q[0];
            m.g += q[1];
            m.b += q[2];
        }
    m.r /= (double)n;
    m.g /= (double)n;
    m.b /= (double)n;
    return m;
}

static scene test_scene;
static int scene_ready;
static void free_scene(void) { scene_free(&test_scene); }

static const scene *get_scene(void)
{
    if (scene_ready) return &test_scene;
    sy_error e = {0};
    scene_config *cfg;
    if (scene_config_create(&cfg, &e) || scene_config_set(cfg, "terrain.resolution=257", "--set", &e) ||
        scene_build(cfg, &test_scene, &e)) {
        fprintf(stderr, "scene: %s\n", e.msg);
        exit(1);
    }
    scene_config_destroy(cfg);
    scene_ready = 1;
    atexit(free_scene);
    return &test_scene;
}

/* The suggested view of the test scene; visibility_m 0 is the default. */
static int draw_seen(render_backend b, int w, int h, int wireframe, int full, float visibility_m, sy_image *out,
                     render_stats *st)
{
    sy_error e = {0};
    render_context *ctx;
    render_context_desc cd = {.backend = b, .width = w, .height = h};
    if (render_context_create(&cd, &ctx, &e)) {
        fprintf(stderr, "%s: %s\n", render_backend_name(b), e.msg);
        return 0;
    }
    CHECK(render_context_backend(ctx) == b);
    CHECK(strlen(render_context_renderer(ctx)) > 0);
    const scene *sc = get_scene();
    render_world *world;
    if (render_world_create(&sc->terrain, &sc->chunks, &world, &e)) {
        fprintf(stderr, "world: %s\n", e.msg);
        render_context_destroy(ctx);
        return 0;
    }
    terrain_view v;
    terrain_suggest_view(&sc->terrain, &v);
    render_camera cam = {{v.eye[0], v.eye[1], v.eye[2]}, v.yaw_deg, v.pitch_deg, 0};
    render_frame_desc f = {.width = w, .height = h, .wireframe = wireframe, .full_detail = full,
                           .sun_azimuth_deg = 300, .sun_elevation_deg = 30, .visibility_m = visibility_m};
    render_context_begin_frame(ctx);
    render_world_draw(world, &cam, &f, st);
    CHECK(st->terrain_triangles > 0 && st->terrain_chunks_drawn > 0);
    int ok = render_context_read(ctx, out, &e) == SY_OK;
    render_world_destroy(world);
    render_context_destroy(ctx);
    return ok;
}

static int draw(render_backend b, int w, int h, int wireframe, int full, sy_image *out)
{
    render_stats st;
    return draw_seen(b, w, h, wireframe, full, 0.0f, out, &st);
}

static void check_landscape(const sy_image *img)
{
    CHECK(img->width == 320 && img->height == 180 && img->channels == 4);
    rgb top = mean_rows(img, 0, 12), bottom = mean_rows(img, 160, 180);
    /* Sky above: bright and blue. Ground below: darker and not blue. */
    CHECK_MSG(top.b > top.r + 15 && top.b > 120, "top %.0f %.0f %.0f", top.r, top.g, top.b);
    CHECK_MSG(bottom.g > bottom.b && bottom.r + bottom.g + bottom.b < top.r + top.g + top.b,
              "bottom %.0f %.0f %.0f", bottom.r, bottom.g, bottom.b);
}

static double mean_abs_diff(const sy_image *a, const sy_image *b)
{
    size_t n = (size_t)a->width * (size_t)a->height * 4;
    const unsigned char *p = a->pixels, *q = b->pixels;
    double s = 0;
    for (size_t k = 0; k < n; k++) s += abs(p[k] - q[k]);
    return s / (double)n;
}

static void backend_case(render_backend b)
{
    sy_image a = {0}, again = {0}, wire = {0}, full = {0};
    if (!draw(b, 320, 180, 0, 0, &a) || !draw(b, 320, 180, 0, 0, &again) || !draw(b, 320, 180, 1, 0, &wire) ||
        !draw(b, 320, 180, 0, 1, &full)) {
        CHECK_MSG(0, "%s could not draw", render_backend_name(b));
    } else {
        check_landscape(&a);
        check_landscape(&full);
        CHECK(memcmp(a.pixels, again.pixels, 320 * 180 * 4) == 0); /* deterministic */
        CHECK(mean_abs_diff(&a, &wire) > 10);  /* wireframe looks different */
        CHECK(mean_abs_diff(&a, &full) < 3);   /* LOD keeps the picture */
        char name[64];
        snprintf(name, sizeof name, "render_%s.png", render_backend_name(b));
        sy_error e = {0};
        CHECK(sy_image_write_png(test_path(name), &a, &e) == SY_OK);
    }
    sy_image_free(&a);
    sy_image_free(&again);
    sy_image_free(&wire);
    sy_image_free(&full);
}

static int t_osmesa(void)
{
    backend_case(RENDER_BACKEND_OSMESA);
    return 0;
}

static int t_egl(void)
{
    backend_case(RENDER_BACKEND_EGL);
    return 0;
}

/* Past the visibility the haze is total and nothing is drawn: a short one
 * draws fewer ground chunks and triangles, and the far half of the picture turns to
 * the haze's colour, brighter and bluer than the ground. */
static int t_visibility_closes(void)
{
    sy_image open = {0}, close = {0};
    render_stats st_open, st_close;
    if (!draw_seen(RENDER_BACKEND_EGL, 320, 180, 0, 0, 0.0f, &open, &st_open) ||
        !draw_seen(RENDER_BACKEND_EGL, 320, 180, 0, 0, 150.0f, &close, &st_close)) {
        CHECK_MSG(0, "could not draw");
    } else {
        CHECK_MSG(st_close.terrain_chunks_drawn < st_open.terrain_chunks_drawn / 2, "%d of %d chunks",
                  st_close.terrain_chunks_drawn, st_open.terrain_chunks_drawn);
        CHECK_MSG(st_close.terrain_triangles < st_open.terrain_triangles, "%zu of %zu triangles",
                  st_close.terrain_triangles, st_open.terrain_triangles);
        rgb a = mean_rows(&open, 90, 130), b = mean_rows(&close, 90, 130);
        CHECK_MSG(b.b > a.b + 20 && b.b > b.g, "ground %.0f %.0f %.0f, hazed %.0f %.0f %.0f", a.r, a.g, a.b, b.r, b.g,
                  b.b);
    }
    sy_image_free(&open);
    sy_image_free(&close);
    return 0;
}

static int t_auto_and_bad_sizes(void)
{
    sy_error e = {0};
    render_context *ctx;
    REQUIRE(render_context_create(&(render_context_desc){.width = 64, .height = 32}, &ctx, &e) == SY_OK);
    render_backend b = render_context_backend(ctx);
    CHECK(b == RENDER_BACKEND_EGL || b == RENDER_BACKEND_OSMESA);
    int w, h;
    render_context_size(ctx, &w, &h);
    CHECK(w == 64 && h == 32);
    render_context_destroy(ctx);
    render_context_destroy(NULL);
    sy_error be = {0};
    CHECK(render_context_create(&(render_context_desc){.width = -3}, &ctx, &be) == SY_ERR_INPUT);
    CHECK(render_context_create(&(render_context_desc){.width = 20000}, &ctx, &be) == SY_ERR_INPUT);
    return 0;
}

/* The terrain's triangle budget: under it the pixel error holds; over it
 * the error rises just enough to fit (the budget binds within 5% of the
 * error, and the stitching adds only a few triangles), and the picture
 * changes little. */
static int t_terrain_budget(void)
{
    sy_error e = {0};
    render_context *ctx;
    REQUIRE(render_context_create(&(render_context_desc){.width = 320, .height = 180}, &ctx, &e) == SY_OK);
    const scene *sc = get_scene();
    render_world *w;
    REQUIRE(render_world_create(&sc->terrain, &sc->chunks, &w, &e) == SY_OK);
    terrain_view v;
    terrain_suggest_view(&sc->terrain, &v);
    render_camera cam = {{v.eye[0], v.eye[1], v.eye[2]}, v.yaw_deg, v.pitch_deg, 0};
    render_frame_desc f = {.width = 320, .height = 180, .sun_azimuth_deg = 300, .sun_elevation_deg = 30,
                           .terrain_triangles_max = (size_t)1 << 30};
    render_stats open, tight;
    sy_image a = {0}, b = {0};
    render_context_begin_frame(ctx);
    render_world_draw(w, &cam, &f, &open);
    REQUIRE(render_context_read(ctx, &a, &e) == SY_OK);
    CHECK(open.terrain_error_px == RENDER_PIXEL_ERROR_DEFAULT);
    f.terrain_triangles_max = open.terrain_triangles / 3;
    render_context_begin_frame(ctx);
    render_world_draw(w, &cam, &f, &tight);
    REQUIRE(render_context_read(ctx, &b, &e) == SY_OK);
    CHECK_MSG(tight.terrain_triangles <= f.terrain_triangles_max * 21 / 20 &&
                  tight.terrain_triangles > f.terrain_triangles_max / 2,
              "%zu triangles for a budget of %zu", tight.terrain_triangles, f.terrain_triangles_max);
    CHECK_MSG(tight.terrain_error_px > RENDER_PIXEL_ERROR_DEFAULT, "error %.2f px", (double)tight.terrain_error_px);
    CHECK_MSG(mean_abs_diff(&a, &b) < 2.0, "picture moved %.2f/255", mean_abs_diff(&a, &b));
    sy_image_free(&a);
    sy_image_free(&b);
    render_world_destroy(w);
    render_context_destroy(ctx);
    return 0;
}

/* Terrain meshes are kept per chunk and only those whose mesh changes are
 * made again: after a flight that changes many LODs, the picture must be
 * the one a world drawing that view first gives. */
static int t_terrain_updates_match_fresh(void)
{
    sy_error e = {0};
    render_context *ctx;
    REQUIRE(render_context_create(&(render_context_desc){.width = 640, .height = 360}, &ctx, &e) == SY_OK);
    const scene *sc = get_scene();
    const terrain_heightfield *hf = &sc->terrain;
    render_world *flown, *fresh;
    REQUIRE(render_world_create(hf, &sc->chunks, &flown, &e) == SY_OK);
    REQUIRE(render_world_create(hf, &sc->chunks, &fresh, &e) == SY_OK);
    /* In wireframe, an edge vertex a little off moves its lines' pixels. */
    render_frame_desc f = {.width = 640, .height = 360, .wireframe = 1, .sun_azimuth_deg = 300, .sun_elevation_deg = 30};
    render_camera cam = {{0, 0, 0}, 0, -10, 0};
    render_stats st = {0}, st_fresh = {0};
    for (int k = 0; k <= 12; k++) {
        float a = 6.2831853f * (float)k / 12.0f;
        cam.eye[0] = hf->size_x * (0.5f + 0.35f * cosf(a));
        cam.eye[2] = hf->size_z * (0.5f + 0.35f * sinf(a));
        cam.eye[1] = terrain_height(hf, cam.eye[0], cam.eye[2]) + (k % 3 == 0 ? 15.0f : 120.0f);
        cam.yaw_deg = (float)(k * 97 % 360);
        render_context_begin_frame(ctx);
        render_world_draw(flown, &cam, &f, &st);
    }
    sy_image a = {0}, b = {0};
    REQUIRE(render_context_read(ctx, &a, &e) == SY_OK);
    render_context_begin_frame(ctx);
    render_world_draw(fresh, &cam, &f, &st_fresh);
    REQUIRE(render_context_read(ctx, &b, &e) == SY_OK);
    CHECK(st.terrain_triangles > 0 && st.terrain_triangles == st_fresh.terrain_triangles);
    CHECK(st.terrain_chunks_drawn == st_fresh.terrain_chunks_drawn);
    CHECK(memcmp(a.pixels, b.pixels, (size_t)a.width * (size_t)a.height * 4) == 0);
    sy_image_free(&a);
    sy_image_free(&b);
    render_world_destroy(flown);
    render_world_destroy(fresh);
    render_context_destroy(ctx);
    return 0;
}

/* A sun step relit across frames (relight_over_frames): each frame until
 * the new light is baked shows the old sun exactly, byte for byte, and
 * the first frame with the new sun is exactly what a world that bakes it
 * at once draws. (A 513-sample terrain takes several 20 ms steps here;
 * how many depends on the machine, so it is printed, not checked.) */
static int t_relight_over_frames(void)
{
    sy_error e = {0};
    scene_config *cfg;
    scene sc;
    REQUIRE(scene_config_create(&cfg, &e) == SY_OK);
    REQUIRE(scene_config_set(cfg, "terrain.resolution=513", "--set", &e) == SY_OK && scene_build(cfg, &sc, &e) == SY_OK);
    scene_config_destroy(cfg);
    render_context *ctx;
    REQUIRE(render_context_create(&(render_context_desc){.width = 320, .height = 180}, &ctx, &e) == SY_OK);
    render_world *w, *at_once;
    REQUIRE(render_world_create(&sc.terrain, &sc.chunks, &w, &e) == SY_OK);
    REQUIRE(render_world_create(&sc.terrain, &sc.chunks, &at_once, &e) == SY_OK);
    terrain_view v;
    terrain_suggest_view(&sc.terrain, &v);
    render_camera cam = {{v.eye[0], v.eye[1], v.eye[2]}, v.yaw_deg, v.pitch_deg, 0};
    render_frame_desc f = {.width = 320, .height = 180, .sun_azimuth_deg = 300, .sun_elevation_deg = 30,
                           .relight_over_frames = 1};
    sy_image old_sun = {0}, new_sun = {0}, cur = {0};
    render_context_begin_frame(ctx);
    render_world_draw(w, &cam, &f, NULL); /* the first light: baked at once */
    REQUIRE(render_context_read(ctx, &old_sun, &e) == SY_OK);
    render_frame_desc g = f;
    g.sun_azimuth_deg = 120, g.sun_elevation_deg = 12, g.relight_over_frames = 0;
    render_context_begin_frame(ctx);
    render_world_draw(at_once, &cam, &g, NULL);
    REQUIRE(render_context_read(ctx, &new_sun, &e) == SY_OK);
    size_t bytes = 320 * 180 * 4;
    CHECK(memcmp(old_sun.pixels, new_sun.pixels, bytes) != 0);
    f.sun_azimuth_deg = g.sun_azimuth_deg, f.sun_elevation_deg = g.sun_elevation_deg;
    int frames = 0, done = 0, stale_ok = 1;
    while (!done && frames < 500) {
        render_context_begin_frame(ctx);
        render_world_draw(w, &cam, &f, NULL);
        REQUIRE(render_context_read(ctx, &cur, &e) == SY_OK);
        frames++;
        done = memcmp(cur.pixels, new_sun.pixels, bytes) == 0;
        if (!done) stale_ok &= memcmp(cur.pixels, old_sun.pixels, bytes) == 0;
        sy_image_free(&cur);
    }
    printf("relit over %d frames\n", frames);
    CHECK_MSG(done, "the new sun never came in %d frames", frames);
    CHECK_MSG(stale_ok, "a frame before the new light showed neither sun exactly");
    sy_image_free(&old_sun);
    sy_image_free(&new_sun);
    render_world_destroy(w);
    render_world_destroy(at_once);
    render_context_destroy(ctx);
    scene_free(&sc);
    return 0;
}

static render_gl_proc no_proc(const char *name)
{
    (void)name;
    return NULL;
}

static int t_loader_reports_missing(void)
{
    sy_log_set_level(SY_LOG_ERROR + 1); /* silence the per-function messages */
    CHECK(render_gl_load(no_proc) == 0);
    sy_log_set_level(SY_LOG_INFO);
    return 0;
}

/* A model with flat vertex colours and no texture (as many CC0 packs
 * come) is drawn in its colours; the same colours read as wind weights
 * leave it white. Counted on the species sheet: pixels far redder than
 * they are green or blue. */
static size_t red_pixels(const char *weight_channel)
{
    const char *obj = "v -1 0 0 0.8 0.1 0.05\nv 1 0 0 0.8 0.1 0.05\nv 1 3 0 0.8 0.1 0.05\nv -1 3 0 0.8 0.1 0.05\n"
                      "v 0 0 -1 0.8 0.1 0.05\nv 0 0 1 0.8 0.1 0.05\nv 0 3 1 0.8 0.1 0.05\nv 0 3 -1 0.8 0.1 0.05\n"
                      "f 1 2 3\nf 1 3 4\nf 5 6 7\nf 5 7 8\n";
    const char *path = test_path("red.obj");
    if (!test_write(path, obj, strlen(obj))) return 0;
    sy_error e = {0};
    veg_species *sp = NULL;
    veg_species_desc d = {.name = "red", .model = path, .weight_channel = weight_channel};
    render_context *ctx = NULL;
    render_plant *pl = NULL;
    render_context_desc cd = {.width = 320, .height = 180};
    size_t n = 0;
    if (veg_species_create(&d, &sp, &e) || render_context_create(&cd, &ctx, &e) || render_plant_create(sp, &pl, &e)) {
        fprintf(stderr, "red plant: %s\n", e.msg);
    } else {
        render_frame_desc fd = {.width = 320, .height = 180, .sun_azimuth_deg = 150, .sun_elevation_deg = 40};
        render_context_begin_frame(ctx);
        render_plant_sheet(pl, &fd, NULL);
        sy_image img = {0};
        if (render_context_read(ctx, &img, &e) == SY_OK) {
            const unsigned char *p = img.pixels;
            for (size_t k = 0; k < (size_t)img.width * (size_t)img.height; k++)
                n += p[4 * k] > 50 && p[4 * k] > 2 * p[4 * k + 1] && p[4 * k] > 2 * p[4 * k + 2];
            sy_image_free(&img);
        }
    }
    render_plant_destroy(pl);
    render_context_destroy(ctx);
    veg_species_destroy(sp);
    return n;
}

static int t_vertex_colours(void)
{
    size_t coloured = red_pixels(NULL), weights = red_pixels("r");
    printf("red pixels: %zu in its colours, %zu with the colours as weights\n", coloured, weights);
    CHECK(coloured > 320 * 180 / 50);
    CHECK(weights < coloured / 20);
    return 0;
}

TEST_MAIN(TEST(t_osmesa), TEST(t_vertex_colours), TEST(t_egl), TEST(t_visibility_closes), TEST(t_terrain_budget), TEST(t_auto_and_bad_sizes), TEST(t_terrain_updates_match_fresh), TEST(t_relight_over_frames),
          TEST(t_loader_reports_missing))
