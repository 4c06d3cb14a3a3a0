#include "wind/wind.h"

#include <stdlib.h>

#include "test.h"
#include "test_alloc.h"

/* ---- the gust generator ---------------------------------------------------- */

typedef struct {
    wind_gust_desc d;
    long ticks;
} gust_case;

static void gust_statistics(const gust_case *gc)
{
    wind_gust g;
    sy_error e = {0};
    if (wind_gust_init(&g, &gc->d, &e) != SY_OK) {
        CHECK_MSG(0, "%s", e.msg);
        return;
    }
    const wind_gust_desc *d = &g.desc;
    double span = d->dir_max_deg - d->dir_min_deg;
    span = span < 0 ? span + 360 : span;
    long dir_bins[8] = {0}, peak_bins[4] = {0}, out_of_range = 0, off_arc = 0, not_unit = 0;
    double peak_lo = 1e9, peak_hi = -1e9;
    uint64_t gusts = 0;
    for (long t = 0; t < gc->ticks; t++) {
        wind_gust_step(&g);
        if (!(g.speed >= d->speed_min && g.speed <= d->speed_max)) out_of_range++;
        if (!wind_arc_contains(d->dir_min_deg, d->dir_max_deg, g.bearing_deg)) off_arc++;
        float len = sqrtf(g.dir[0] * g.dir[0] + g.dir[1] * g.dir[1]);
        if (fabsf(len - 1.0f) > 1e-5f) not_unit++;
        float want[2];
        wind_bearing_vector(g.bearing_deg, want);
        if (fabsf(want[0] - g.dir[0]) > 1e-6f || fabsf(want[1] - g.dir[1]) > 1e-6f) not_unit++;
        if (g.gusts != gusts) { /* a gust started this tick */
            gusts = g.gusts;
            double off = fmod(g.bearing_deg - d->dir_min_deg + 720.0, 360.0);
            if (span > 0) dir_bins[(int)fmin(7, off / span * 8)]++;
            if (d->speed_max > d->speed_min)
                peak_bins[(int)fmin(3, (g.peak - d->speed_min) / (d->speed_max - d->speed_min) * 4)]++;
            peak_lo = fmin(peak_lo, g.peak);
            peak_hi = fmax(peak_hi, g.peak);
        }
    }
    CHECK(out_of_range == 0 && off_arc == 0 && not_unit == 0);
    double expect = (double)gc->ticks / d->volatility;
    CHECK_MSG(fabs((double)g.gusts - expect) <= 0.1 * expect, "volatility %g: %llu gusts in %ld ticks, expected %.0f",
              (double)d->volatility, (unsigned long long)g.gusts, gc->ticks, expect);
    if (d->speed_max > d->speed_min) {
        for (int b = 0; b < 4; b++)
            CHECK_MSG((double)peak_bins[b] > 0.18 * (double)g.gusts, "peak quarter %d holds %ld of %llu", b, peak_bins[b],
                      (unsigned long long)g.gusts);
        CHECK(peak_lo < d->speed_min + 0.05 * (d->speed_max - d->speed_min));
        CHECK(peak_hi > d->speed_max - 0.05 * (d->speed_max - d->speed_min));
    }
    if (span > 0)
        for (int b = 0; b < 8; b++)
            CHECK_MSG((double)dir_bins[b] > 0.08 * (double)g.gusts, "arc %g..%g: eighth %d holds %ld of %llu",
                      (double)d->dir_min_deg, (double)d->dir_max_deg, b, dir_bins[b], (unsigned long long)g.gusts);
}

static int t_gust_statistics(void)
{
    const gust_case cases[] = {
        {{.seed = 1}, 1000000}, /* defaults: 1..12 m/s, NW..NE through north, volatility 600 */
        {{.speed_min = 0, .speed_max = 30, .inc_min = 0.05f, .inc_max = 0.5f, .volatility = 50,
          .dir_min_deg = 300, .dir_max_deg = 60, .seed = 2}, 1000000},
        {{.speed_min = 5, .speed_max = 5, .inc_min = 0.1f, .inc_max = 0.1f, .volatility = 2000,
          .dir_min_deg = 90, .dir_max_deg = 180, .seed = 3}, 1000000},
        {{.speed_min = 2, .speed_max = 80, .inc_min = 0.01f, .inc_max = 2, .volatility = 10000,
          .dir_min_deg = 0, .dir_max_deg = 360, .seed = 4}, 10000000},
        {{.speed_min = 0.5f, .speed_max = 9, .inc_min = 0.02f, .inc_max = 0.03f, .volatility = 400,
          .dir_min_deg = 350, .dir_max_deg = 10, .seed = 5}, 1000000},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) gust_statistics(&cases[k]);
    return 0;
}

static int t_gust_phases_and_seed(void)
{
    wind_gust a, b, c;
    sy_error e = {0};
    wind_gust_desc d = {.speed_min = 2, .speed_max = 20, .volatility = 300, .seed = 9};
    REQUIRE(wind_gust_init(&a, &d, &e) == SY_OK);
    REQUIRE(wind_gust_init(&b, &d, &e) == SY_OK);
    d.seed = 10;
    REQUIRE(wind_gust_init(&c, &d, &e) == SY_OK);
    CHECK(a.phase == WIND_CALM && a.speed == 2.0f);
    int differ = 0, rises = 0, falls = 0, jumps = 0;
    float last = a.speed;
    for (int t = 0; t < 100000; t++) {
        wind_gust_step(&a);
        wind_gust_step(&b);
        wind_gust_step(&c);
        CHECK(a.speed == b.speed && a.phase == b.phase);
        differ += a.speed != c.speed;
        rises += a.phase == WIND_RISING;
        falls += a.phase == WIND_FALLING;
        /* The speed moves by at most one increment per tick. */
        jumps += fabsf(a.speed - last) > a.desc.inc_max + 1e-4f;
        last = a.speed;
    }
    CHECK(differ > 1000 && rises > 1000 && falls > 1000 && jumps == 0);
    CHECK(strcmp(wind_phase_name(WIND_RISING), "rising") == 0 && strcmp(wind_phase_name(WIND_CALM), "calm") == 0);
    return 0;
}

static int t_gust_validation(void)
{
    const wind_gust_desc bad[] = {
        {.speed_min = 5, .speed_max = 2},     {.speed_min = -1, .speed_max = 2}, {.speed_min = 1, .speed_max = 101},
        {.speed_min = 1, .speed_max = NAN},   {.inc_min = 0.2f, .inc_max = 0.1f},
        {.inc_min = -1, .inc_max = 1},        {.volatility = 20},                {.volatility = 20000},
        {.dir_min_deg = 400, .dir_max_deg = 10},
    };
    const char *names[] = {"speed_min", "speed_min", "speed_max", "speed_max", "inc_min",
                           "inc_min",   "volatility", "volatility", "dir_min_deg"};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        wind_gust g;
        sy_error e = {0};
        CHECK(wind_gust_init(&g, &bad[k], &e) == SY_ERR_INPUT);
        CHECK_MSG(strstr(e.msg, names[k]) != NULL, "case %zu: %s", k, e.msg);
    }
    CHECK(wind_arc_contains(315, 45, 0) && wind_arc_contains(315, 45, 350) && !wind_arc_contains(315, 45, 180));
    CHECK(wind_arc_contains(90, 180, 135) && !wind_arc_contains(90, 180, 200) && wind_arc_contains(0, 360, 123));
    float v[2];
    wind_bearing_vector(90, v); /* toward the east: +x */
    CHECK_NEAR(v[0], 1, 1e-6);
    CHECK_NEAR(v[1], 0, 1e-6);
    wind_bearing_vector(180, v); /* toward the south: +z */
    CHECK_NEAR(v[1], 1, 1e-6);
    return 0;
}

/* ---- pendulums --------------------------------------------------------------- */

/* The article's qxTree::Frame, transcribed as printed, at a 60 Hz tick. */
#define RADIANS(degree) ((degree) * (3.141592654f / 180.0f))
typedef struct {
    float m_fVelocityCurrent, m_fAngleCurrent, m_fAngleLength, m_fAngleDampening;
} qxTree;

static void qxTree_Frame(qxTree *tree, float fWindSpeed)
{
    float fTime = 1.0f / 60.0f;
    float fWindSpeedIncrement = (fWindSpeed * fTime) * 0.02f;
    if (tree->m_fVelocityCurrent < fWindSpeed) tree->m_fVelocityCurrent += fWindSpeedIncrement;
    tree->m_fAngleCurrent = (tree->m_fAngleCurrent + tree->m_fVelocityCurrent);
    tree->m_fAngleCurrent = fminf(tree->m_fAngleCurrent, RADIANS(90.0f));
    tree->m_fAngleCurrent = fmaxf(tree->m_fAngleCurrent, RADIANS(-90.0f));
    float s = sinf(tree->m_fAngleCurrent);
    tree->m_fVelocityCurrent = tree->m_fVelocityCurrent + ((-s) / tree->m_fAngleLength);
    tree->m_fVelocityCurrent = tree->m_fVelocityCurrent * tree->m_fAngleDampening;
}

static int t_seed_pendulum_is_the_article(void)
{
    /* Recorded inputs: a gusty wind, then a gale. */
    enum { N = 200000 };
    float *speeds = malloc(N * sizeof(float));
    wind_gust g;
    sy_error e = {0};
    REQUIRE(wind_gust_init(&g, &(wind_gust_desc){.speed_min = 0, .speed_max = 25, .volatility = 200, .seed = 7}, &e) ==
            SY_OK);
    for (int t = 0; t < N; t++) {
        wind_gust_step(&g);
        speeds[t] = t < N / 2 ? g.speed : 40.0f + g.speed;
    }
    const wind_pendulum_params params[3] = {{300, 0.985f}, {25, 0.9f}, {5000, 1.0f}};
    for (int k = 0; k < 3; k++) {
        qxTree tree = {0, 0, params[k].length, params[k].damping};
        wind_pendulum p = {0};
        int same = 1;
        for (int t = 0; t < N; t++) {
            qxTree_Frame(&tree, speeds[t]);
            wind_pendulum_step_seed(&p, &params[k], speeds[t]);
            same &= memcmp(&p.angle, &tree.m_fAngleCurrent, sizeof(float)) == 0 &&
                    memcmp(&p.velocity, &tree.m_fVelocityCurrent, sizeof(float)) == 0;
        }
        CHECK_MSG(same, "length %g damping %g: the seed mode left the article's numbers", (double)params[k].length,
                  (double)params[k].damping);
    }
    free(speeds);
    return 0;
}

static int t_hurricane_soak(void)
{
    wind_gust g;
    sy_error e = {0};
    REQUIRE(wind_gust_init(&g, &(wind_gust_desc){.speed_min = 0, .speed_max = 100, .inc_min = 0.1f, .inc_max = 5,
                                                 .volatility = 50, .dir_min_deg = 0, .dir_max_deg = 360, .seed = 11},
                           &e) == SY_OK);
    const wind_pendulum_params prm[2] = {{300, 0.985f}, {1, 1.0f}};
    wind_pendulum seed[2] = {{0}}, smooth[2] = {{0}};
    long bad = 0;
    const float lim = 90.0f * (3.141592654f / 180.0f);
    for (long t = 0; t < 10000000; t++) {
        wind_gust_step(&g);
        for (int k = 0; k < 2; k++) {
            wind_pendulum_step_seed(&seed[k], &prm[k], g.speed);
            wind_pendulum_step_smooth(&smooth[k], &prm[k], g.speed, g.dir);
            float lean = sqrtf(smooth[k].lean[0] * smooth[k].lean[0] + smooth[k].lean[1] * smooth[k].lean[1]);
            int b1 = !isfinite(seed[k].angle) || !isfinite(seed[k].velocity) || fabsf(seed[k].angle) > lim;
            int b2 = !isfinite(lean) || lean > 1.3962634f * (1.0f + 1e-6f) || !isfinite(smooth[k].lean_vel[0]);
            if ((b1 || b2) && bad < 3)
                fprintf(stderr, "tick %ld k %d: seed %g %g smooth %g\n", t, k, (double)seed[k].angle,
                        (double)seed[k].velocity, (double)lean);
            bad += b1 + b2;
        }
    }
    CHECK_MSG(bad == 0, "%ld bad ticks", bad);
    return 0;
}

/* The README's figures for the smooth pendulum's rest lean (length 300,
 * the seed's damping), reached by the array step the field's groups run,
 * five pendulums at once. */
static int t_smooth_rest_figures(void)
{
    const wind_pendulum_params prm = {300, 0.985f};
    enum { N = 5 };
    const float speed[N] = {2, 3, 4, 10, 20}, want_deg[N] = {11.4f, 17.0f, 22.6f, 51.0f, 74.0f};
    const float dx[N] = {0.6f, 0.6f, 0.6f, 0.6f, 0.6f}, dz[N] = {0.8f, 0.8f, 0.8f, 0.8f, 0.8f};
    float lx[N] = {0}, lz[N] = {0}, vx[N] = {0}, vz[N] = {0};
    for (int t = 0; t < 20000; t++) wind_pendulum_step_smooth_n(N, &prm, speed, dx, dz, lx, lz, vx, vz);
    for (int k = 0; k < N; k++) {
        float deg = hypotf(lx[k], lz[k]) * (180.0f / 3.14159265f);
        CHECK_MSG(fabsf(deg - want_deg[k]) < 0.5f, "%g m/s: rest lean %.2f deg, the README says %.1f", (double)speed[k],
                  (double)deg, (double)want_deg[k]);
        CHECK_NEAR(hypotf(lx[k], lz[k]), wind_pendulum_rest(speed[k], prm.length), 1e-4);
        CHECK_NEAR(lz[k] / lx[k], 0.8 / 0.6, 1e-3); /* downwind */
        /* One pendulum stepped alone follows the same arithmetic. */
        wind_pendulum p = {.lean = {lx[k], lz[k]}, .lean_vel = {vx[k], vz[k]}};
        float dir[2] = {dx[k], dz[k]}, a[1] = {lx[k]}, b[1] = {lz[k]}, c[1] = {vx[k]}, d[1] = {vz[k]};
        wind_pendulum_step_smooth(&p, &prm, speed[k] * 1.5f, dir);
        wind_pendulum_step_smooth_n(1, &prm, (float[1]){speed[k] * 1.5f}, &dx[k], &dz[k], a, b, c, d);
        CHECK(p.lean[0] == a[0] && p.lean[1] == b[0] && p.lean_vel[0] == c[0] && p.lean_vel[1] == d[0]);
        CHECK(p.lean[0] != lx[k]);
    }
    return 0;
}

static int t_smooth_settles_and_turns(void)
{
    const wind_pendulum_params prm = {300, 1.0f}; /* no damping at all: the seed would swing forever */
    float north[2] = {0, -1}, east[2] = {1, 0};
    wind_pendulum seed = {0}, smooth = {0};
    for (int t = 0; t < 20000; t++) {
        wind_pendulum_step_seed(&seed, &prm, 3.0f);
        wind_pendulum_step_smooth(&smooth, &prm, 3.0f, north);
    }
    /* The seed under constant wind is still swinging; the smooth one rests
     * at the seed's equilibrium lean, asin(speed * dt * 0.02 * length). */
    float seed_swing = 0, smooth_swing = 0;
    for (int t = 0; t < 600; t++) {
        wind_pendulum_step_seed(&seed, &prm, 3.0f);
        wind_pendulum_step_smooth(&smooth, &prm, 3.0f, north);
        seed_swing = fmaxf(seed_swing, fabsf(seed.velocity));
        smooth_swing = fmaxf(smooth_swing, fabsf(wind_pendulum_velocity(&smooth, WIND_PENDULUM_SMOOTH, north)));
    }
    CHECK_MSG(seed_swing > 1e-3f, "seed swing %g", (double)seed_swing);
    CHECK_MSG(smooth_swing < 1e-6f, "smooth swing %g", (double)smooth_swing);
    float q = 3.0f / 60.0f * 0.02f * 300.0f;
    CHECK_NEAR(wind_pendulum_angle(&smooth, WIND_PENDULUM_SMOOTH, north), asinf(q), 0.1 * asinf(q));
    /* The wind turns east: the crown swings round; snapping onto the new
     * plane would move the lean by sqrt(2) times its length in one tick. */
    float rest = hypotf(smooth.lean[0], smooth.lean[1]), max_step = 0;
    for (int t = 0; t < 3000; t++) {
        float before[2] = {smooth.lean[0], smooth.lean[1]};
        wind_pendulum_step_smooth(&smooth, &prm, 3.0f, east);
        max_step = fmaxf(max_step, hypotf(smooth.lean[0] - before[0], smooth.lean[1] - before[1]));
    }
    CHECK_MSG(max_step < 0.2f * rest, "step %g of a lean %g", (double)max_step, (double)rest);
    CHECK(wind_pendulum_angle(&smooth, WIND_PENDULUM_SMOOTH, east) > 0.9f * asinf(q));
    CHECK(fabsf(wind_pendulum_angle(&smooth, WIND_PENDULUM_SMOOTH, north)) < 0.01f);
    /* Calm again: it comes back upright. */
    for (int t = 0; t < 5000; t++) wind_pendulum_step_smooth(&smooth, &prm, 0.0f, east);
    CHECK(hypotf(smooth.lean[0], smooth.lean[1]) < 1e-3f);
    sy_error e = {0};
    CHECK(wind_pendulum_params_check(&(wind_pendulum_params){0.5f, 0.9f}, "species.x", &e) == SY_ERR_INPUT);
    CHECK(strstr(e.msg, "species.x") && strstr(e.msg, "length"));
    return 0;
}

/* ---- the field ------------------------------------------------------------------ */

static double correlation_lag(const float *a, const float *b, int n, int max_lag)
{
    double best = -1e300;
    int best_lag = 0;
    for (int lag = 0; lag <= max_lag; lag++) {
        double ma = 0, mb = 0;
        int m = n - lag;
        for (int t = 0; t < m; t++) ma += a[t], mb += b[t + lag];
        ma /= m;
        mb /= m;
        double s = 0, sa = 0, sb = 0;
        for (int t = 0; t < m; t++) {
            s += (a[t] - ma) * (b[t + lag] - mb);
            sa += (a[t] - ma) * (a[t] - ma);
            sb += (b[t + lag] - mb) * (b[t + lag] - mb);
        }
        double r = s / sqrt(sa * sb + 1e-30);
        if (r > best) best = r, best_lag = lag;
    }
    return best_lag;
}

static int t_front_delay(void)
{
    /* Flat 4 km, wind toward the north (-z), fronts at 10 m/s. */
    wind_field_desc d = {.gust = {.speed_min = 0, .speed_max = 20, .inc_min = 0.05f, .inc_max = 0.2f,
                                  .volatility = 400, .dir_min_deg = 0, .dir_max_deg = 0, .seed = 5},
                         .front_speed_mps = 10, .noise_amount = -1, .exposure = -1,
                         .size_x_m = 4000, .size_z_m = 4000};
    wind_field *f;
    sy_error e = {0};
    REQUIRE(wind_field_create(&d, &f, &e) == SY_OK);
    enum { N = 60000 };
    float *a = malloc(N * sizeof(float)), *b = malloc(N * sizeof(float));
    for (int t = 0; t < N; t++) {
        wind_field_tick(f);
        a[t] = wind_sample(f, 1900, 3100).speed; /* upwind */
        b[t] = wind_sample(f, 1900, 2600).speed; /* 500 m downwind */
    }
    double lag_s = correlation_lag(a, b, N, 6000) / 60.0;
    CHECK_MSG(fabs(lag_s - 50.0) <= 5.0, "front took %.1f s over 500 m at 10 m/s", lag_s);
    free(a);
    free(b);
    wind_field_destroy(f);
    return 0;
}

static int t_ridge_exposure(void)
{
    /* A ridge along x at z = 2000, wind blowing north across it (-z), so the
     * windward face is south of the crest and the lee north of it. */
    enum { W = 201 };
    float *h = malloc(W * W * sizeof(float));
    for (int j = 0; j < W; j++)
        for (int i = 0; i < W; i++) {
            float z = (float)j * 4000.0f / (W - 1) - 2000.0f;
            h[j * W + i] = 250.0f * expf(-z * z / (300.0f * 300.0f));
        }
    wind_field_desc d = {.gust = {.speed_min = 4, .speed_max = 12, .dir_min_deg = 0, .dir_max_deg = 0, .seed = 2},
                         .noise_amount = -1, .heights = h, .heights_w = W, .heights_h = W,
                         .size_x_m = 4000, .size_z_m = 4000};
    wind_field *f;
    sy_error e = {0};
    REQUIRE(wind_field_create(&d, &f, &e) == SY_OK);
    float crest = wind_field_exposure(f, 2000, 2000), lee = wind_field_exposure(f, 2000, 1700);
    float windward = wind_field_exposure(f, 2000, 2300), open = wind_field_exposure(f, 2000, 3800);
    CHECK_MSG(crest > lee && windward > lee && crest > open && lee < open,
              "crest %.2f windward %.2f lee %.2f open %.2f", (double)crest, (double)windward, (double)lee, (double)open);
    CHECK_NEAR(open, 1.0, 0.05);
    double sum_crest = 0, sum_lee = 0;
    for (int t = 0; t < 6000; t++) {
        wind_field_tick(f);
        sum_crest += wind_sample(f, 2000, 2000).speed;
        sum_lee += wind_sample(f, 2000, 1700).speed;
    }
    CHECK(sum_lee < 0.8 * sum_crest);
    free(h);
    wind_field_destroy(f);
    return 0;
}

/* Live changes: new gust ranges bound the gusts started after them, a
 * stiffer pendulum leans less, a mode change starts at rest; bad values are
 * refused and change nothing. */
static int t_live_changes(void)
{
    const wind_pendulum_params sp[1] = {{300, 0.985f}};
    wind_field_desc d = {.gust = {.seed = 9, .volatility = 60, .speed_min = 1, .speed_max = 4}, .species = sp,
                         .species_count = 1, .size_x_m = 400, .size_z_m = 400, .cell_m = 100, .front_speed_mps = 400,
                         .noise_amount = -1,
                         .exposure = -1};
    wind_field *f;
    sy_error e = {0};
    REQUIRE(wind_field_create(&d, &f, &e) == SY_OK);
    wind_field_run(f, 3000);
    float top = 0;
    for (int t = 0; t < 3000; t++) wind_field_tick(f), top = fmaxf(top, wind_field_gust(f)->speed);
    CHECK(top <= 4.0f);
    wind_gust_desc g = d.gust;
    g.speed_min = 20, g.speed_max = 30, g.seed = 12345; /* the seed is kept */
    REQUIRE(wind_field_set_gust(f, &g, &e) == SY_OK);
    CHECK(wind_field_gust(f)->desc.speed_max == 30 && wind_field_gust(f)->desc.seed == 9);
    float low = 1e9f;
    wind_field_run(f, 3000);
    for (int t = 0; t < 3000; t++) wind_field_tick(f), low = fminf(low, wind_field_gust(f)->speed);
    CHECK_MSG(low >= 20.0f, "slowest %g after the change to 20..30", (double)low);
    wind_pendulum before = wind_field_pendulum(f, 0);
    float lean = hypotf(before.lean[0], before.lean[1]);
    REQUIRE(wind_field_set_pendulum(f, 0, &(wind_pendulum_params){60, 0.985f}, &e) == SY_OK);
    wind_field_run(f, 3000);
    wind_pendulum after = wind_field_pendulum(f, 0);
    CHECK_MSG(hypotf(after.lean[0], after.lean[1]) < 0.6f * lean, "lean %g then %g", (double)lean,
              (double)hypotf(after.lean[0], after.lean[1]));
    wind_field_set_mode(f, WIND_PENDULUM_SEED);
    wind_pendulum rest = wind_field_pendulum(f, 0);
    CHECK(wind_field_mode(f) == WIND_PENDULUM_SEED && rest.angle == 0.0f && rest.velocity == 0.0f);
    CHECK(wind_field_groups(f)[0].angle == 0.0f);
    g.speed_min = 50, g.speed_max = 10;
    CHECK(wind_field_set_gust(f, &g, &e) == SY_ERR_INPUT && strstr(e.msg, "speed_min"));
    CHECK(wind_field_gust(f)->desc.speed_min == 20);
    CHECK(wind_field_set_pendulum(f, 1, sp, &e) == SY_ERR_INPUT);
    CHECK(wind_field_set_pendulum(f, 0, &(wind_pendulum_params){0.5f, 0.9f}, &e) == SY_ERR_INPUT);
    wind_field_destroy(f);
    return 0;
}

static int t_field_groups_and_frame_rate(void)
{
    const wind_pendulum_params sp[3] = {{300, 0.985f}, {60, 0.95f}, {2000, 0.99f}};
    wind_field_desc d = {.gust = {.seed = 3, .volatility = 100}, .species = sp, .species_count = 3,
                         .size_x_m = 1000, .size_z_m = 700, .cell_m = 50};
    wind_field *a, *b;
    sy_error e = {0};
    REQUIRE(wind_field_create(&d, &a, &e) == SY_OK);
    REQUIRE(wind_field_create(&d, &b, &e) == SY_OK);
    CHECK(wind_field_cells_x(a) == 20 && wind_field_cells_z(a) == 14);
    CHECK(wind_field_group_count(a) == 20 * 14 * 3);
    CHECK(wind_group_index(a, 75, 25, 2) == (size_t)(0 * 20 + 1) * 3 + 2);
    CHECK(wind_group_index(a, -50, 5000, 0) == (size_t)(13 * 20 + 0) * 3);
    /* Far off or NaN: an edge cell, never a wrapped index. */
    CHECK(wind_group_index(a, 1e30f, 1e30f, 1) == (size_t)(13 * 20 + 19) * 3 + 1);
    CHECK(wind_group_index(a, -1e30f, NAN, 0) == 0);
    /* At most 2^24 groups, so an index travels exactly as a float. */
    wind_field *huge;
    wind_field_desc dh = d;
    dh.size_x_m = dh.size_z_m = 4096, dh.cell_m = 1; /* 16.8M cells, 3 species */
    CHECK(wind_field_create(&dh, &huge, &e) == SY_ERR_INPUT && strstr(e.msg, "cell_m"));
    /* Frame rate does not matter: ragged frames reach the same state. */
    sy_rng r;
    sy_rng_init(&r, 1, 1);
    int ticks = 0;
    double total = 0;
    while (total < 30.0) {
        float dt = sy_rng_range(&r, 0.001f, 0.1f);
        total += dt;
        ticks += wind_field_advance(a, dt);
    }
    CHECK(abs(ticks - (int)lrint(total * 60)) <= 1);
    wind_field_run(b, (uint64_t)ticks);
    CHECK(wind_field_ticks(a) == wind_field_ticks(b));
    const wind_group_state *ga = wind_field_groups(a), *gb = wind_field_groups(b);
    CHECK(memcmp(ga, gb, wind_field_group_count(a) * sizeof *ga) == 0);
    int bad_axis = 0, leaning = 0;
    for (size_t k = 0; k < wind_field_group_count(a); k++) {
        bad_axis += fabsf(hypotf(ga[k].axis_x, ga[k].axis_z) - 1.0f) > 1e-4f;
        leaning += ga[k].angle > 0.0f;
        wind_pendulum p = wind_field_pendulum(a, k);
        CHECK_NEAR(hypotf(p.lean[0], p.lean[1]), ga[k].angle, 1e-6);
    }
    CHECK(bad_axis == 0 && leaning > 0);
    /* Tops move downwind: the lean points along the local wind. */
    wind_local s = wind_cell_sample(a, 500, 300);
    wind_pendulum p = wind_field_pendulum(a, wind_group_index(a, 500, 300, 0));
    CHECK(p.lean[0] * s.dir[0] + p.lean[1] * s.dir[1] > 0);
    wind_field_destroy(a);
    wind_field_destroy(b);
    wind_field_destroy(NULL);

    /* Seed mode: the axis is the wind direction itself. */
    d.pendulum = WIND_PENDULUM_SEED;
    REQUIRE(wind_field_create(&d, &a, &e) == SY_OK);
    wind_field_run(a, 600);
    const wind_group_state *gs = wind_field_groups(a);
    wind_local c0 = wind_cell_sample(a, 25, 25);
    CHECK_NEAR(gs[0].axis_x, c0.dir[0], 1e-6);
    CHECK_NEAR(gs[0].axis_z, c0.dir[1], 1e-6);
    CHECK_NEAR(gs[0].angle, wind_field_pendulum(a, 0).angle, 1e-7);
    wind_field_destroy(a);

    sy_error be = {0};
    wind_field_desc bad = {.cell_m = -3};
    CHECK(wind_field_create(&bad, &a, &be) == SY_ERR_INPUT && strstr(be.msg, "cell_m"));
    return 0;
}

static int t_front_history_is_bounded(void)
{
    /* A slow front over a wide terrain once sized the history from the
     * crossing time alone (3.5 GB at 300 km and 0.1 m/s): now it is an
     * input error that names the keys and the speed this terrain needs. */
    wind_field_desc d = {.size_x_m = 300000, .size_z_m = 300000, .front_speed_mps = 0.1f, .cell_m = 10000};
    wind_field *f = NULL;
    sy_error e = {0};
    CHECK(wind_field_create(&d, &f, &e) == SY_ERR_INPUT && f == NULL);
    CHECK_MSG(strncmp(e.msg, "wind.front_speed_mps = 0.1:", 27) == 0 && strstr(e.msg, "terrain.size_x_m") &&
                  strstr(e.msg, "at most 24 h"),
              "%s", e.msg);
    const char *least = strstr(e.msg, "at least ");
    REQUIRE(least);
    float need = strtof(least + 9, NULL);
    /* The default arc (NW..NE) makes fronts travel north: 300 km in 24 h. */
    CHECK_MSG(need >= 300000.0f / (24 * 3600) && need <= 1.01f * 300000.0f / (24 * 3600), "%s", e.msg);
    /* The speed it quotes is enough, and the history at that limit stays
     * within its 2^23 ticks. */
    d.front_speed_mps = need;
    test_alloc_begin(0);
    sy_error e2 = {0};
    sy_status st = wind_field_create(&d, &f, &e2);
    if (st == SY_OK) wind_field_tick(f);
    wind_field_destroy(f);
    size_t peak = test_alloc_end();
    CHECK_MSG(st == SY_OK, "%s", e2.msg);
    CHECK_MSG(peak < (size_t)120 << 20, "a field at the limit took %zu bytes", peak);
    d.front_speed_mps = need * 0.99f;
    CHECK(wind_field_create(&d, &f, &e2) == SY_ERR_INPUT);
    /* The limit is on the crossing time, not the size: the largest terrain
     * takes fast fronts (10000 km in under 3 h) and refuses the default. */
    wind_field_desc big = {.size_x_m = 1e7f, .size_z_m = 1e7f, .front_speed_mps = 1000, .cell_m = 10000};
    sy_error e3 = {0};
    CHECK_MSG(wind_field_create(&big, &f, &e3) == SY_OK, "%s", e3.msg);
    wind_field_destroy(f);
    big.front_speed_mps = 0;
    CHECK_MSG(wind_field_create(&big, &f, &e3) == SY_ERR_INPUT && strstr(e3.msg, "wind.front_speed_mps = 6.5:"),
              "%s", e3.msg);
    return 0;
}

TEST_MAIN(TEST(t_gust_statistics), TEST(t_gust_phases_and_seed), TEST(t_gust_validation),
          TEST(t_seed_pendulum_is_the_article), TEST(t_hurricane_soak), TEST(t_smooth_settles_and_turns), TEST(t_smooth_rest_figures), TEST(t_live_changes),
          TEST(t_front_delay), TEST(t_ridge_exposure), TEST(t_field_groups_and_frame_rate),
          TEST(t_front_history_is_bounded))
