/* The explorer's camera logic, without a window. */
#include "../apps/cli.h"
#include "../apps/progress.h"

#include "test.h"

static float bumpy(int i, int j) { return 40.0f * sinf((float)i * 0.3f) * cosf((float)j * 0.2f); }

static int t_camera_never_below_ground(void)
{
    static float h[65 * 65];
    for (int j = 0; j < 65; j++)
        for (int i = 0; i < 65; i++) h[j * 65 + i] = bumpy(i, j);
    terrain_heightfield hf;
    sy_error e = {0};
    REQUIRE(terrain_from_heights(65, 65, 640, 640, h, &hf, &e) == SY_OK);
    render_camera cam = {{320, 10, 320}, 45, -30, 0};
    explore_motion m = {20};
    sy_rng r;
    sy_rng_init(&r, 4, 4);
    for (int step = 0; step < 20000; step++) {
        render_input in = {0};
        in.forward = sy_rng_below(&r, 3) == 0;
        in.back = sy_rng_below(&r, 5) == 0;
        in.left = sy_rng_below(&r, 4) == 0;
        in.down = sy_rng_below(&r, 2) == 0; /* pressing down often */
        in.fast = sy_rng_below(&r, 3) == 0;
        in.looking = 1;
        in.look_dx = sy_rng_range(&r, -30, 30);
        in.look_dy = sy_rng_range(&r, -20, 25);
        in.scroll = sy_rng_below(&r, 50) == 0 ? 1.0 : 0.0;
        explore_camera_step(&cam, &in, 1.0f / 60.0f, &m, &hf);
        CHECK(cam.eye[1] >= terrain_height(&hf, cam.eye[0], cam.eye[2]) + EXPLORE_EYE_HEIGHT_M - 1e-3f);
        CHECK(cam.pitch_deg >= -89.0f && cam.pitch_deg <= 89.0f);
        CHECK(cam.yaw_deg >= 0.0f && cam.yaw_deg < 360.0f);
    }
    /* W moves along the view: yaw 90 looks east, +x. */
    render_camera east = {{100, 200, 100}, 90, 0, 0};
    render_input fwd = {.forward = 1};
    explore_motion m2 = {10};
    explore_camera_step(&east, &fwd, 1.0f, &m2, &hf);
    CHECK_NEAR(east.eye[0], 110, 1e-3);
    CHECK_NEAR(east.eye[2], 100, 1e-3);
    terrain_free(&hf);
    return 0;
}

/* ---- the frame-time controller, on a made-up cost ------------------------- */

/* Milliseconds a frame: plants grow with the square of the LOD distance,
 * terrain with its detail, over a fixed floor. Cheapest (lod 0.1, 8 px)
 * about 7.4 ms at cost 1; richest (lod 4, 1 px) about 668 ms. */
static double frame_cost(float lod_scale, float pixel_error, double scale)
{
    return scale * (4.0 + 40.0 * (double)lod_scale * (double)lod_scale + 24.0 / (double)pixel_error);
}

/* Runs n frames; noise is a +-fraction drawn per frame, and each frame
 * costs what the settings of `lag` frames before cost (a GPU works that
 * far behind). Counts the frames on which the settings changed after the
 * controller first settled, and those on which it called the target out
 * of reach. */
typedef struct {
    double scale, noise;
    int lag;
    sy_rng *rng;
    int moves_after_settling, unreachable_frames;
} flight;

static int fly_target(frame_target *ft, int n, flight *fl)
{
    float hist[8][2];
    for (int k = 0; k < 8; k++) hist[k][0] = ft->lod_scale, hist[k][1] = ft->pixel_error;
    int settled_once = 0;
    fl->moves_after_settling = fl->unreachable_frames = 0;
    for (int f = 0; f < n; f++) {
        float lod = ft->lod_scale, px = ft->pixel_error;
        for (int k = 7; k > 0; k--) hist[k][0] = hist[k - 1][0], hist[k][1] = hist[k - 1][1];
        hist[0][0] = lod, hist[0][1] = px;
        double jitter = fl->noise > 0 ? sy_rng_range(fl->rng, (float)-fl->noise, (float)fl->noise) : 0.0;
        frame_target_update(ft, frame_cost(hist[fl->lag][0], hist[fl->lag][1], fl->scale) * (1.0 + jitter));
        /* Bounded steps, inside the clamps. */
        CHECK(fabsf(logf(ft->lod_scale / lod)) <= 0.1001f);
        CHECK(ft->lod_scale >= 0.1f * ft->base_lod_scale - 1e-6f && ft->lod_scale <= 4.0f * ft->base_lod_scale + 1e-5f);
        CHECK(ft->lod_scale >= ft->lod_min && ft->lod_scale <= ft->lod_max);
        CHECK(ft->pixel_error >= 1.0f - 1e-6f && ft->pixel_error <= 8.0f + 1e-5f);
        if (settled_once && (ft->lod_scale != lod || ft->pixel_error != px)) fl->moves_after_settling++;
        fl->unreachable_frames += ft->state == FRAME_TARGET_TOO_SLOW || ft->state == FRAME_TARGET_TOO_FAST;
        settled_once |= ft->state == FRAME_TARGET_SETTLED;
    }
    return settled_once;
}

static int t_target_converges(void)
{
    /* Base 1 at the default 3 px reaches 7.4..668 ms, base 0.5 at 4 px 7.1..188 ms,
     * base 2 at 1 px 8.6..2588 ms. */
    static const double targets[] = {10, 20, 50, 100, 150};
    static const float bases[][2] = {{1.0f, 0.0f}, {0.5f, 4.0f}, {2.0f, 1.0f}};
    for (int lag = 0; lag <= 2; lag++)
        for (size_t t = 0; t < sizeof targets / sizeof targets[0]; t++)
            for (size_t b = 0; b < sizeof bases / sizeof bases[0]; b++) {
                frame_target ft;
                frame_target_init(&ft, targets[t], bases[b][0], bases[b][1]);
                flight fl = {.scale = 1.0, .lag = lag};
                fly_target(&ft, 150, &fl);
                double ms = frame_cost(ft.lod_scale, ft.pixel_error, 1.0);
                CHECK_MSG(ft.state == FRAME_TARGET_SETTLED, "target %g base %g lag %d: %s", targets[t],
                          (double)bases[b][0], lag, frame_target_state_name(ft.state));
                /* Within the 10% dead band, where the controller stops. */
                CHECK_MSG(fabs(ms / targets[t] - 1.0) <= 0.10, "target %g base %g lag %d: %.2f ms", targets[t],
                          (double)bases[b][0], lag, ms);
                CHECK_MSG(ft.settled_at >= 0 && ft.settled_at < 60, "target %g base %g lag %d: settled at %ld",
                          targets[t], (double)bases[b][0], lag, ft.settled_at);
                CHECK(fl.moves_after_settling == 0 && fl.unreachable_frames == 0);
            }
    return 0;
}

static int t_target_holds_when_settled(void)
{
    sy_rng r;
    sy_rng_init(&r, 9, 1);
    frame_target ft;
    frame_target_init(&ft, 40.0, 1.0f, 0.0f);
    /* Frame times jitter by 15% each way: once settled it stays put. */
    flight noisy = {.scale = 1.0, .noise = 0.15, .lag = 1, .rng = &r};
    CHECK(fly_target(&ft, 1000, &noisy));
    CHECK_MSG(noisy.moves_after_settling == 0, "settings moved on %d frames after settling",
              noisy.moves_after_settling);
    CHECK(ft.state == FRAME_TARGET_SETTLED);
    double ms = frame_cost(ft.lod_scale, ft.pixel_error, 1.0);
    CHECK_MSG(fabs(ms / 40.0 - 1.0) <= 0.25, "%.2f ms", ms);
    /* One hiccup of ten times the frame does not wake it either. */
    float lod = ft.lod_scale;
    frame_target_update(&ft, 10.0 * ms);
    flight calm = {.scale = 1.0};
    fly_target(&ft, 5, &calm);
    CHECK(ft.lod_scale == lod && ft.state == FRAME_TARGET_SETTLED);
    /* A lasting change in what a frame costs (a denser view) does, and it
     * settles again on cheaper settings. */
    flight dense = {.scale = 1.8};
    fly_target(&ft, 200, &dense);
    CHECK(ft.state == FRAME_TARGET_SETTLED);
    CHECK(ft.lod_scale < lod);
    ms = frame_cost(ft.lod_scale, ft.pixel_error, 1.8);
    CHECK_MSG(fabs(ms / 40.0 - 1.0) <= 0.10, "after the change: %.2f ms", ms);
    return 0;
}

static int t_target_unreachable(void)
{
    frame_target ft;
    flight fl = {.scale = 1.0};
    /* The cheapest settings cost 7.4 ms: 3 ms cannot be had. */
    frame_target_init(&ft, 3.0, 1.0f, 0.0f);
    fly_target(&ft, 200, &fl);
    CHECK_MSG(ft.state == FRAME_TARGET_TOO_SLOW, "%s", frame_target_state_name(ft.state));
    CHECK_NEAR(ft.lod_scale, 0.1, 1e-5);
    CHECK_NEAR(ft.pixel_error, 8.0, 1e-5);
    /* The richest cost 668 ms: a 2 s frame is never needed. */
    frame_target_init(&ft, 2000.0, 1.0f, 0.0f);
    fly_target(&ft, 200, &fl);
    CHECK_MSG(ft.state == FRAME_TARGET_TOO_FAST, "%s", frame_target_state_name(ft.state));
    CHECK_NEAR(ft.lod_scale, 4.0, 1e-4);
    CHECK_NEAR(ft.pixel_error, 1.0, 1e-5);
    /* Reachable again once frames cost more: it leaves the limit. */
    flight dearer = {.scale = 4.0};
    fly_target(&ft, 200, &dearer);
    CHECK_MSG(ft.state == FRAME_TARGET_SETTLED, "%s", frame_target_state_name(ft.state));
    /* Targets that the limits just reach settle there, and are not called
     * out of reach on the way while the measured time still lags. */
    static const double edges[] = {7.6, 620.0};
    for (int e = 0; e < 2; e++)
        for (int lag = 0; lag <= 2; lag++) {
            frame_target_init(&ft, edges[e], 1.0f, 0.0f);
            flight edge = {.scale = 1.0, .lag = lag};
            fly_target(&ft, 200, &edge);
            CHECK_MSG(ft.state == FRAME_TARGET_SETTLED && edge.unreachable_frames == 0,
                      "target %g lag %d: %s, %d frames out of reach", edges[e], lag, frame_target_state_name(ft.state),
                      edge.unreachable_frames);
        }
    return 0;
}

/* ---- long work says so ------------------------------------------------------- */

typedef struct {
    int lines, bad, progress, done;
    double last_s;
    char first[200];
} log_seen;

static void _see_log(sy_log_level level, const char *msg, void *user)
{
    log_seen *s = user;
    int w, h, pct, n = 0;
    char stage[32];
    double at;
    s->lines++;
    if (level != SY_LOG_INFO) return;
    if (!s->first[0]) snprintf(s->first, sizeof s->first, "%s", msg);
    if (sscanf(msg, "terrain %dx%d: %31[a-z] %d%% (%lf s)%n", &w, &h, stage, &pct, &at, &n) == 5 && !msg[n]) {
        s->progress++;
        s->bad += !(at >= 1.0 && pct >= 0 && pct < 100);
        s->last_s = at;
    } else if (sscanf(msg, "terrain %dx%d: %31[a-z] done (%lf s)%n", &w, &h, stage, &at, &n) == 4 && !msg[n]) {
        s->done++;
        s->bad += !(at >= s->last_s);
    } else {
        s->bad++;
    }
}

static int t_long_terrain_says_so(void)
{
    /* A procedural terrain of 1449^2 samples on one thread runs for some
     * seconds; each of its stages that runs a second tells its stage,
     * percent and elapsed time, and when it is done. */
    log_seen seen = {0};
    sy_log_set_callback(_see_log, &seen);
    terrain_desc d = {.resolution = 1449, .threads = 1, .seed = 3};
    terrain_heightfield hf;
    sy_error e = {0};
    double t0 = sy_time_now();
    sy_status st = terrain_load(&d, &hf, &e);
    double took = sy_time_now() - t0;
    sy_log_set_callback(NULL, NULL);
    REQUIRE(st == SY_OK);
    terrain_free(&hf);
    CHECK_MSG(seen.bad == 0, "%d of %d lines not progress lines (first: %s)", seen.bad, seen.lines, seen.first);
    /* On one thread erosion takes about half the time and the landscape
     * most of the rest: past 2.5 s erosion ran well over a second. */
    CHECK_MSG(took < 2.5 || seen.progress > 0, "%.1f s without a progress line", took);
    CHECK(seen.done <= 3 && (seen.progress == 0) == (seen.done == 0));
    /* A small terrain stays quiet. */
    log_seen quiet = {0};
    sy_log_set_callback(_see_log, &quiet);
    d.resolution = 129;
    st = terrain_load(&d, &hf, &e);
    sy_log_set_callback(NULL, NULL);
    REQUIRE(st == SY_OK);
    terrain_free(&hf);
    CHECK(quiet.lines == 0);
    return 0;
}

static int t_progress_lines(void)
{
    /* Driven by a clock of our own: ten million ticks at 3500 a second. */
    cli_progress p;
    char line[160];
    const uint64_t total = 10000000;
    cli_progress_begin(&p, "wind", "ticks", 100.0);
    CHECK(!cli_progress_due(&p, 3000, total, 100.9, line, sizeof line));
    CHECK(cli_progress_due(&p, 3500, total, 101.0, line, sizeof line));
    CHECK_MSG(strcmp(line, "wind: 3500/10000000 ticks (0.0%), 1.0 s, about 2856 s left") == 0, "%s", line);
    /* Then every few seconds, not more often. */
    CHECK(!cli_progress_due(&p, 7000, total, 102.0, line, sizeof line));
    CHECK(!cli_progress_due(&p, 20000, total, 105.9, line, sizeof line));
    CHECK(cli_progress_due(&p, 21000, total, 106.0, line, sizeof line));
    CHECK_MSG(strncmp(line, "wind: 21000/10000000 ticks (0.2%), 6.0 s, about ", 48) == 0, "%s", line);
    int lines = 0;
    for (double t = 106.0; t < 160.0; t += 0.25)
        lines += cli_progress_due(&p, (uint64_t)((t - 100.0) * 3500), total, t, line, sizeof line);
    CHECK(lines == 10);
    /* A run that will soon be over stays quiet until its fifth second. */
    cli_progress_begin(&p, "wind", "ticks", 0.0);
    CHECK(!cli_progress_due(&p, 40000, 60000, 1.0, line, sizeof line));
    CHECK(!cli_progress_due(&p, 59000, 60000, 1.5, line, sizeof line));
    cli_progress_begin(&p, "wind", "ticks", 0.0);
    CHECK(!cli_progress_due(&p, 12500, 60000, 1.0, line, sizeof line)); /* 3.8 s left */
    CHECK(!cli_progress_due(&p, 40000, 60000, 4.9, line, sizeof line));
    CHECK(!cli_progress_due(&p, 40000, 60000, 5.0, line, sizeof line)); /* looks once a second */
    CHECK(cli_progress_due(&p, 40000, 60000, 5.9, line, sizeof line));
    CHECK_MSG(strcmp(line, "wind: 40000/60000 ticks (66.7%), 5.9 s, about 3 s left") == 0, "%s", line);
    /* Nothing done yet: no guess at the time left, and done is done. */
    cli_progress_begin(&p, "wind", "ticks", 0.0);
    CHECK(cli_progress_due(&p, 0, 60000, 7.0, line, sizeof line));
    CHECK_MSG(strcmp(line, "wind: 0/60000 ticks (0.0%), 7.0 s") == 0, "%s", line);
    CHECK(!cli_progress_due(&p, 60000, 60000, 20.0, line, sizeof line));
    return 0;
}

/* The HUD says what the frame drew and where the wind goes; its arrow
 * points the wind's way relative to the view; screenshots take the first
 * free name. */
static const char *taken_upto;
static int taken(const char *path) { return strcmp(path, taken_upto) <= 0; }

static int t_hud(void)
{
    explore_hud h = {.frame_ms = 40.0, .have_wind = 1, .target_ms = 50.0, .target_state = FRAME_TARGET_SETTLED,
                     .lod_scale = 0.5f, .pixel_error = 3.0f, .eye = {100, 200, 300}, .yaw_deg = 90.0f, .speed_mps = 20.0f};
    h.stats.plants[0] = 3, h.stats.plants[1] = 40, h.stats.plants[2] = 9000, h.stats.ground_cover = 500;
    h.stats.plant_draws = 24, h.stats.plant_triangles = 92137, h.stats.terrain_triangles = 1430000;
    h.stats.terrain_chunks_drawn = 400, h.stats.terrain_chunks_hidden = 300;
    h.wind = (wind_local){6.5f, {1.0f, 0.0f}, WIND_RISING}; /* toward the east */
    char text[1024];
    size_t n = explore_hud_format(&h, text, sizeof text);
    printf("%s\n", text);
    CHECK(n == strlen(text));
    CHECK(strstr(text, "40.0 ms a frame (25.0 fps)") && strstr(text, "target 50 ms held: lod scale 0.50, terrain 3.0 px"));
    CHECK(strstr(text, "3 LOD0, 40 LOD1, 9000 impostors (500 ground cover), 24 draws"));
    CHECK(strstr(text, "92 k plants, 1.43 M terrain (300 of 700 ground chunks hidden by nearer ground)"));
    CHECK(strstr(text, "wind 6.5 m/s toward 090 deg, gust rising"));
    CHECK(strstr(text, "eye 100, 200, 300 m, heading 090 deg, speed 20 m/s") && strstr(text, "H: keys"));
    /* Cut short, it still ends in a terminator within the buffer. */
    char small[16];
    CHECK(explore_hud_format(&h, small, sizeof small) == sizeof small - 1 && strlen(small) == sizeof small - 1);
    /* The eye looks east, the wind goes east: the arrow points up the screen. */
    float xy[18];
    REQUIRE(explore_hud_arrow(&h, 100, 100, 20, xy) == 9);
    CHECK_NEAR(xy[0], 100, 1e-3);
    CHECK_NEAR(xy[1], 80, 1e-3);
    h.yaw_deg = 0.0f; /* looking north, the wind goes to the right */
    explore_hud_arrow(&h, 100, 100, 20, xy);
    CHECK_NEAR(xy[0], 120, 1e-3);
    CHECK_NEAR(xy[1], 100, 1e-3);
    h.wind.speed = 0.0f;
    CHECK(explore_hud_arrow(&h, 100, 100, 20, xy) == 0);
    h.have_wind = 0, h.target_ms = 0.0, h.frame_ms = 0.0, h.stats.terrain_chunks_hidden = 0;
    explore_hud_format(&h, text, sizeof text);
    CHECK(strstr(text, "no wind") && strstr(text, "lod scale 0.50") && !strstr(text, "target") && !strstr(text, "hidden"));
    CHECK(strstr(text, "frame time: measuring"));
    /* The help lists every key the explorer takes. */
    int keys = 0;
    for (const explore_key *k = explore_keys; k->keys; k++) {
        keys++;
        CHECK(k->what && k->what[0]);
    }
    CHECK(keys >= 10);
    char name[32];
    taken_upto = "sylva-003.png";
    CHECK(explore_free_name(name, sizeof name, "png", taken) == 4 && strcmp(name, "sylva-004.png") == 0);
    taken_upto = "sylva-999.png";
    CHECK(explore_free_name(name, sizeof name, "png", taken) == 0);
    return 0;
}

/* The live settings move a step at a time within their ranges, keep
 * min <= max, never fall into the values that mean "defaults", and come
 * out as the scene assignments that set them. */
static int t_live_settings(void)
{
    explore_settings s = {.gust = {.speed_min = 1, .speed_max = 12, .inc_min = 0.02f, .inc_max = 0.12f, .volatility = 600,
                                   .dir_min_deg = 315, .dir_max_deg = 45},
                          .length_k = 1, .loss_k = 1, .lod_scale = 1, .sun_elevation_deg = 32, .sun_azimuth_deg = 350};
    CHECK(explore_settings_step(&s, EXPLORE_SPEED_MAX, 4) && s.gust.speed_max == 14.0f);
    CHECK(explore_settings_step(&s, EXPLORE_SPEED_MIN, 40) && s.gust.speed_min == 21.0f && s.gust.speed_max == 21.0f);
    CHECK(explore_settings_step(&s, EXPLORE_SPEED_MAX, -100) && s.gust.speed_max == 0.5f && s.gust.speed_min == 0.5f);
    CHECK(explore_settings_step(&s, EXPLORE_SPEED_MIN, -10) && s.gust.speed_min == 0.0f && s.gust.speed_max == 0.5f);
    CHECK(!explore_settings_step(&s, EXPLORE_SPEED_MIN, -1)); /* at its end: nothing changes */
    CHECK(explore_settings_step(&s, EXPLORE_INC_MAX, -20) && s.gust.inc_max < 0.02f && s.gust.inc_min == s.gust.inc_max);
    CHECK(explore_settings_step(&s, EXPLORE_VOLATILITY, 100) && s.gust.volatility == 10000.0f);
    CHECK(explore_settings_step(&s, EXPLORE_DIR_MIN, -30) && s.gust.dir_min_deg == 0.0f);
    CHECK(explore_settings_step(&s, EXPLORE_DIR_MAX, -3) && s.gust.dir_min_deg == 360.0f && s.gust.dir_max_deg == 360.0f);
    CHECK(explore_settings_step(&s, EXPLORE_SUN_AZIMUTH, 2) && s.sun_azimuth_deg == 20.0f);
    CHECK(explore_settings_step(&s, EXPLORE_SUN_ELEVATION, 100) && s.sun_elevation_deg == 85.0f);
    CHECK(explore_settings_step(&s, EXPLORE_PENDULUM, 1) && s.seed_pendulum == 1);
    CHECK(explore_settings_step(&s, EXPLORE_LENGTH, 1) && fabsf(s.length_k - 1.25f) < 1e-6f);
    CHECK(explore_settings_step(&s, EXPLORE_DAMPING, -1) && fabsf(s.loss_k - 0.8f) < 1e-6f);
    CHECK(!explore_settings_step(&s, EXPLORE_PARAM_COUNT, 1));
    /* Whatever the steps, the generator takes the result. */
    wind_gust g;
    sy_error e = {0};
    CHECK(wind_gust_init(&g, &s.gust, &e) == SY_OK);
    CHECK(g.desc.dir_min_deg == 360.0f && g.desc.speed_max == 0.5f);
    char line[160];
    explore_settings_describe(&s, EXPLORE_PENDULUM, line, sizeof line);
    CHECK(strcmp(line, "pendulum seed") == 0);
    explore_settings_describe(&s, EXPLORE_SPEED_MAX, line, sizeof line);
    CHECK(strcmp(line, "wind speed max 0.5 m/s") == 0);
    const wind_pendulum_params base[2] = {{400, 0.985f}, {60, 0.96f}};
    wind_pendulum_params p = explore_settings_pendulum(&s, &base[1]);
    CHECK_NEAR(p.length, 75, 1e-3);
    CHECK_NEAR(p.damping, 1 - 0.04 * 0.8, 1e-6);
    const char *names[2] = {"pine", "shrub"};
    char sets[16][160];
    unsigned touched = 1u << EXPLORE_SPEED_MAX | 1u << EXPLORE_LENGTH | 1u << EXPLORE_PENDULUM;
    int n = explore_settings_assignments(&s, touched, names, base, 2, sets, 16);
    REQUIRE(n == 5);
    CHECK(strcmp(sets[0], "wind.speed_min=0") == 0 && strcmp(sets[1], "wind.speed_max=0.5") == 0);
    CHECK(strcmp(sets[2], "wind.pendulum=seed") == 0 && strcmp(sets[3], "species.pine.length=500") == 0);
    CHECK(strcmp(sets[4], "species.shrub.length=75") == 0);
    CHECK(explore_settings_assignments(&s, 0, names, base, 2, sets, 16) == 0);
    CHECK(explore_settings_assignments(&s, ~0u, names, base, 2, sets, 3) > 3); /* counts past max */
    /* Each assignment is one the scene takes. */
    scene_config *cfg;
    REQUIRE(scene_config_create(&cfg, &e) == SY_OK);
    n = explore_settings_assignments(&s, ~0u, names, base, 2, sets, 16);
    REQUIRE(n <= 16);
    for (int k = 0; k < n; k++) CHECK_MSG(scene_config_set(cfg, sets[k], "test", &e) == SY_OK, "%s: %s", sets[k], e.msg);
    scene_config_destroy(cfg);
    return 0;
}

TEST_MAIN(TEST(t_camera_never_below_ground), TEST(t_hud), TEST(t_live_settings), TEST(t_target_converges), TEST(t_target_holds_when_settled),
          TEST(t_target_unreachable), TEST(t_long_terrain_says_so),
          TEST(t_progress_lines))
