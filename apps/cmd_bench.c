#include "cli.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* sylva bench: frames flown headless along a fixed path over the scene,
 * timed to completion (glFinish), with the plants drawn by sylva (culled,
 * LOD, impostors), plain instancing or one draw per plant; or, with
 * --compare, all of them and the bare terrain: sylva and the bare terrain
 * side by side, frame by frame, then the baselines. */

static int _fail(const sy_error *err)
{
    fprintf(stderr, "sylva: %s\n", err->msg);
    return (int)err->status;
}

static int _cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* A circle around the terrain's middle, a third of the way out, 40 m above
 * the ground, looking ahead and a little down: the same path every run. */
static render_camera _path(const terrain_heightfield *hf, int frame, int frames)
{
    return cli_tour_camera(hf, (float)frame / (float)(frames > 1 ? frames : 1));
}

/* The metres _path flies a frame: one lap in the run's frames, so a bigger
 * world or a shorter run flies faster. */
static double _path_step(const terrain_heightfield *hf, int frames) { return (double)cli_tour_length(hf) / frames; }

/* Order statistics of n frame times, sorted in place. */
typedef struct {
    double mean, median, p95;
    int p95_rank; /* 1-based: the p95 is the p95_rank-th smallest of n */
} _stats;

static _stats _order_stats(double *ms, int n)
{
    _stats s = {0};
    if (n < 1) return s;
    double total = 0.0;
    for (int k = 0; k < n; k++) total += ms[k];
    qsort(ms, (size_t)n, sizeof *ms, _cmp_double);
    s.mean = total / n;
    s.median = n % 2 ? ms[n / 2] : 0.5 * (ms[n / 2 - 1] + ms[n / 2]);
    /* Nearest rank: the smallest time that at least 95% of frames do not
     * exceed; with few frames that is the slowest, never below the median. */
    s.p95_rank = (int)ceil(0.95 * n);
    if (s.p95_rank < 1) s.p95_rank = 1;
    s.p95 = ms[s.p95_rank - 1];
    return s;
}

/* The median of the first n times, leaving them in flight order. */
static double _median_of(const double *ms, int n, double *scratch)
{
    memcpy(scratch, ms, (size_t)n * sizeof *ms);
    return _order_stats(scratch, n).median;
}

typedef struct {
    const char *name;
    int frames;  /* measured */
    int planned; /* to fly: all of the path, or a capped baseline's few */
    double *ms;      /* per frame, in flight order */
    double *cpu_ms;  /* CPU time of all threads per frame, in flight order */
    _stats st, cpu;
    render_stats sum;
    double select_ms;
} _run;

#define _MAX_PAIRED 2 /* runs flown side by side (_fly) */

typedef struct {
    cli_session *s;
    int path_frames; /* the path's length: a capped run flies its first frames */
    const render_camera *held; /* --camera: this view every frame instead of the tour */
    frame_target *target;
    long png_every; /* keep every K-th frame as a PNG; 0: none */
} _bench;

/* Keeps the frame just drawn as bench-MODE-NNNN.png in the current folder. */
static sy_status _keep_frame(const _bench *b, const char *mode, int frame, sy_error *err)
{
    char path[64];
    snprintf(path, sizeof path, "bench-%s-%04d.png", mode, frame);
    sy_atomic_file af;
    sy_status st = sy_atomic_open(&af, path, err);
    if (st == SY_OK) st = cli_write_frame(b->s->ctx, &af, path, err);
    if (st == SY_OK) fprintf(stderr, "bench %s: kept frame %d as %s\n", mode, frame, path);
    return st;
}

/* Flies the path once for each of n runs side by side: each frame of the
 * path is drawn once per run, the runs taking turns at going first (so
 * none always finds the caches the other left), each after one
 * unmeasured frame (shaders compile and buffers grow on the first). A run
 * flies `r->frames` frames; runs[0] the most. A load that comes and goes
 * on the host weighs on every run alike, so their ratio holds. Says on
 * stderr how it goes every few seconds. Kept frames are read back after
 * their time is taken. Interrupted, it stops between frames and keeps in
 * each `r->frames` those it measured. */
static sy_status _fly(const _bench *b, const render_frame_desc *frames, _run *const *runs, int n, double *scratch,
                      sy_error *err)
{
    if (n < 1 || n > _MAX_PAIRED) return sy_fail(err, SY_ERR_RUNTIME, "bench: %d runs side by side", n);
    cli_session *s = b->s;
    render_stats st = {0};
    double told = sy_time_now();
    int planned = runs[0]->frames, done[_MAX_PAIRED] = {0};
    for (int f = -1; f < planned && !cli_interrupted; f++) {
        render_camera cam = b->held ? *b->held : _path(&s->scene.terrain, f < 0 ? 0 : f, b->path_frames);
        if (s->scene.wind) wind_field_run(s->scene.wind, 1);
        for (int turn = 0; turn < n && !cli_interrupted; turn++) {
            int k = (f + 1 + turn) % n;
            _run *r = runs[k];
            if (f >= r->frames) continue;
            render_frame_desc frame = frames[k];
            frame.time_s = (float)(f + 1) / 60.0f;
            if (b->target && f >= 0) {
                frame.lod_scale = b->target->lod_scale;
                frame.pixel_error = b->target->pixel_error;
            }
            double a = sy_time_now(), cpu_a = sy_cpu_time_now();
            render_context_begin_frame(s->ctx);
            render_world_draw(s->world, &cam, &frame, &st);
            render_context_finish(s->ctx);
            double now = sy_time_now(), cpu_now = sy_cpu_time_now();
            if (f < 0) continue;
            r->ms[f] = (now - a) * 1e3;
            r->cpu_ms[f] = (cpu_now - cpu_a) * 1e3;
            done[k] = f + 1;
            if (b->png_every && f % b->png_every == 0) {
                sy_status kept = _keep_frame(b, r->name, f + 1, err);
                if (kept) return kept;
            }
            if (b->target) frame_target_update(b->target, r->ms[f]);
            for (int l = 0; l < 3; l++) r->sum.plants[l] += st.plants[l];
            r->sum.ground_cover += st.ground_cover;
            r->sum.terrain_error_px += st.terrain_error_px;
            r->sum.plant_triangles += st.plant_triangles;
            r->sum.terrain_triangles += st.terrain_triangles;
            r->sum.terrain_chunks_drawn += st.terrain_chunks_drawn;
            r->sum.terrain_chunks_hidden += st.terrain_chunks_hidden;
            r->sum.plant_draws += st.plant_draws;
            r->select_ms += st.select_ms;
        }
        double now = sy_time_now();
        if (f >= 0 && (f + 1 == planned || now - told >= 2.0)) {
            for (int k = 0; k < n; k++)
                fprintf(stderr, "%s%s", k ? "+" : "bench ", runs[k]->name);
            fprintf(stderr, ": %d/%d frames, running median", f + 1, planned);
            for (int k = 0; k < n; k++)
                fprintf(stderr, "%s %.2f ms", k ? "," : "", done[k] ? _median_of(runs[k]->ms, done[k], scratch) : 0.0);
            fprintf(stderr, "\n");
            told = now;
        }
    }
    for (int k = 0; k < n; k++) {
        _run *r = runs[k];
        r->frames = done[k];
        r->st = _order_stats(memcpy(scratch, r->ms, (size_t)done[k] * sizeof *scratch), done[k]);
        r->cpu = _order_stats(memcpy(scratch, r->cpu_ms, (size_t)done[k] * sizeof *scratch), done[k]);
    }
    return SY_OK;
}

static double _ratio(double a, double b) { return b > 0.0 ? a / b : 0.0; }

static double _per_frame(size_t total, const _run *r) { return (double)total / (double)r->frames; }

static double _triangles(const _run *r)
{
    return _per_frame(r->sum.plant_triangles, r) + _per_frame(r->sum.terrain_triangles, r);
}

static void _print_run(const _run *r, size_t stored)
{
    printf("  frame: mean %.2f ms (%.1f fps), median %.2f ms, 95th percentile %.2f ms (rank %d of %d frames), %.2fx the "
           "median; selection %.2f ms of CPU\n",
           r->st.mean, 1000.0 / r->st.mean, r->st.median, r->st.p95, r->st.p95_rank, r->frames, r->st.p95 / r->st.median,
           r->select_ms / r->frames);
    printf("  CPU time a frame, all threads: median %.2f ms, 95th percentile %.2f ms\n", r->cpu.median, r->cpu.p95);
    printf("  per frame: plants %.0f LOD0, %.0f LOD1, %.0f impostors (%.0f of them ground cover made around the eye, "
           "the rest of %zu stored trees and shrubs); %.0f plant triangles, %.0f terrain triangles (error %.2f px; "
           "%.0f chunks drawn, %.0f more in view hidden behind nearer ground), %.0f plant draw calls\n",
           _per_frame(r->sum.plants[0], r), _per_frame(r->sum.plants[1], r), _per_frame(r->sum.plants[2], r),
           _per_frame(r->sum.ground_cover, r), stored,
           _per_frame(r->sum.plant_triangles, r), _per_frame(r->sum.terrain_triangles, r),
           (double)r->sum.terrain_error_px / r->frames, _per_frame((size_t)r->sum.terrain_chunks_drawn, r),
           _per_frame((size_t)r->sum.terrain_chunks_hidden, r), _per_frame(r->sum.plant_draws, r));
}

/* Median of the frames after the controller came to rest (0 when it did not). */
static double _settled_median(const frame_target *t, const _run *r, double *scratch)
{
    if (t->settled_at < 0 || t->settled_at >= r->frames) return 0.0;
    int first = (int)t->settled_at;
    return _median_of(r->ms + first, r->frames - first, scratch);
}

static const char *_target_words(frame_target_state s)
{
    switch (s) {
    case FRAME_TARGET_SETTLED: return "reached";
    case FRAME_TARGET_TOO_SLOW: return "out of reach: still slower at the cheapest settings";
    case FRAME_TARGET_TOO_FAST: return "out of reach: still faster at the richest settings";
    default: return "not settled in these frames";
    }
}

enum { _SYLVA, _INSTANCED, _NAIVE, _BARE, _NMODES };
static const char *_mode_names[_NMODES] = {"sylva", "instanced", "naive", "bare"};
static const int _plant_modes[_NMODES] = {RENDER_PLANTS_SYLVA, RENDER_PLANTS_INSTANCED, RENDER_PLANTS_NAIVE,
                                          RENDER_PLANTS_SYLVA};
/* The baselines take seconds a frame: a compare flies a few of them. */
#define _NAIVE_CAP 3
#define _INSTANCED_CAP 5

/* Resident memory of this process now, in bytes (0 where unknown). */
static size_t _resident_bytes(void)
{
    FILE *f = fopen("/proc/self/statm", "r");
    unsigned long pages_total = 0, pages_resident = 0;
    int got = f ? fscanf(f, "%lu %lu", &pages_total, &pages_resident) : 0;
    if (f) fclose(f);
    long page = sysconf(_SC_PAGESIZE);
    return got == 2 && page > 0 ? (size_t)pages_resident * (size_t)page : 0;
}

typedef struct {
    long want;
    size_t stored, store_bytes, resident;
    float size_x, size_z;
    int resolution;
    double setup_s, tour_m; /* tour_m: metres the tour flies a frame */
    _run run;
} _world;

/* --sweep trees=N1,N2,...: for each count, the scene's procedural world
 * grown (or shrunk) to the area that holds that many stored trees and
 * shrubs at the density the scene as given has, with the same sample
 * spacing, then the sylva mode flown on the same path. */
static int _sweep(cli_options *o, int frames, sy_atomic_file *json, sy_error *err)
{
    terrain_desc td = scene_config_terrain(o->config);
    if (td.source && strcmp(td.source, "procedural") != 0) {
        sy_fail(err, SY_ERR_INPUT, "--sweep: grows the procedural terrain; terrain.source = %s has a size of its own",
                td.source);
        return _fail(err);
    }
    if (o->instances) {
        sy_fail(err, SY_ERR_INPUT, "--sweep: places the plants of each world; not with --instances");
        return _fail(err);
    }
    /* The density: the scene as given, placed once. */
    cli_session s;
    double t0 = sy_time_now();
    if (cli_session_open(o, 0, &s, err)) return _fail(err);
    float x0 = s.scene.terrain.size_x, z0 = s.scene.terrain.size_z;
    int r0 = s.scene.terrain.width;
    size_t n0 = s.scene.store ? veg_store_count(s.scene.store) : 0;
    cli_session_close(&s);
    if (n0 == 0) {
        sy_fail(err, SY_ERR_INPUT, "--sweep: the scene stores no trees or shrubs to grow");
        return _fail(err);
    }
    printf("bench --sweep: the scene holds %zu stored plants on %.0fx%.0f m (%d samples a side; %.1f s to find out)\n", n0,
           (double)x0, (double)z0, r0, sy_time_now() - t0);
    fflush(stdout);
    _world worlds[CLI_SWEEP_MAX];
    memset(worlds, 0, sizeof worlds);
    double *buf = sy_malloc((size_t)(3 * frames) * sizeof *buf);
    if (!buf) {
        sy_fail(err, SY_ERR_RUNTIME, "out of memory");
        return _fail(err);
    }
    sy_status st = SY_OK;
    int done = 0;
    cli_graceful = 1;
    for (int k = 0; k < o->sweep_count && !st && !cli_interrupted; k++) {
        _world *w = &worlds[k];
        w->want = o->sweep[k];
        double scale = sqrt((double)w->want / (double)n0);
        w->size_x = (float)(x0 * scale), w->size_z = (float)(z0 * scale);
        double res = (double)(r0 - 1) * scale + 1.0;
        w->resolution = res < 65 ? 65 : res > 8193 ? 8193 : (int)lrint(res);
        char a[3][96];
        snprintf(a[0], sizeof a[0], "terrain.size_x_m=%.9g", (double)w->size_x);
        snprintf(a[1], sizeof a[1], "terrain.size_z_m=%.9g", (double)w->size_z);
        snprintf(a[2], sizeof a[2], "terrain.resolution=%d", w->resolution);
        for (int i = 0; i < 3 && !st; i++) st = scene_config_set(o->config, a[i], "--sweep", err);
        if (st) break;
        double ts = sy_time_now();
        st = cli_session_open(o, 0, &s, err);
        if (st) break;
        w->setup_s = sy_time_now() - ts;
        w->tour_m = _path_step(&s.scene.terrain, frames);
        w->stored = s.scene.store ? veg_store_count(s.scene.store) : 0;
        w->store_bytes = s.scene.store ? veg_store_bytes(s.scene.store) : 0;
        render_frame_desc frame = {.width = o->width, .height = o->height};
        cli_frame_plants(&s, &frame);
        render_camera first_view = _path(&s.scene.terrain, 0, frames);
        cli_sun(&first_view, &frame);
        _bench b = {.s = &s, .path_frames = frames};
        char name[32];
        snprintf(name, sizeof name, "sylva %ld", w->want);
        w->run = (_run){.name = name, .frames = frames, .planned = frames, .ms = buf, .cpu_ms = buf + frames};
        _run *one = &w->run;
        st = _fly(&b, &frame, &one, 1, buf + 2 * frames, err);
        w->run.name = NULL;
        w->resident = _resident_bytes();
        cli_session_close(&s);
        if (!st && w->run.frames > 0) done = k + 1;
    }
    cli_graceful = 0;
    sy_free(buf);
    if (st) return _fail(err);
    printf("bench --sweep: %d frames each at %dx%d, %d cores; each world at the area that holds the trees asked for at "
           "the scene's density, with its sample spacing and height range (the rules' share of it varies, so the "
           "stored count does too)\n",
           frames, o->width, o->height, sy_cpu_count());
    printf("  %9s %9s %11s %7s %8s %9s %10s %10s %10s %9s %9s %10s\n", "asked", "stored", "world m", "samples", "setup s",
           "tour m/f", "median ms", "CPU ms", "select ms", "store MB", "RSS MB", "vs first");
    for (int k = 0; k < done; k++) {
        const _world *w = &worlds[k];
        const _run *r = &w->run;
        printf("  %9ld %9zu %5.0fx%-5.0f %7d %8.1f %9.1f %10.2f %10.2f %10.2f %9.1f %9.0f %9.2fx\n", w->want, w->stored,
               (double)w->size_x, (double)w->size_z, w->resolution, w->setup_s, w->tour_m, r->st.median, r->cpu.median,
               r->select_ms / r->frames,
               (double)w->store_bytes / 1048576.0, (double)w->resident / 1048576.0,
               _ratio(r->st.median, worlds[0].run.st.median));
    }
    if (o->json) {
        fprintf(json->fp, "{\n  \"mode\": \"sweep\",\n  \"frames\": %d,\n  \"width\": %d,\n  \"height\": %d,\n"
                          "  \"cores\": %d,\n  \"base_stored\": %zu,\n  \"interrupted\": %s,\n  \"sweep\": [",
                frames, o->width, o->height, sy_cpu_count(), n0, cli_interrupted ? "true" : "false");
        for (int k = 0; k < done; k++) {
            const _world *w = &worlds[k];
            const _run *r = &w->run;
            fprintf(json->fp,
                    "%s\n    {\"trees_wanted\": %ld, \"plants_stored\": %zu, \"size_x_m\": %.2f, \"size_z_m\": %.2f, "
                    "\"resolution\": %d, \"setup_s\": %.4f, \"tour_m_per_frame\": %.4f, \"frames\": %d, "
                    "\"frame_ms_median\": %.4f, \"frame_cpu_ms_median\": %.4f, \"select_ms\": %.4f, \"store_bytes\": %zu, "
                    "\"resident_bytes\": %zu}",
                    k ? "," : "", w->want, w->stored, (double)w->size_x, (double)w->size_z, w->resolution, w->setup_s,
                    w->tour_m, r->frames, r->st.median, r->cpu.median, r->select_ms / r->frames, w->store_bytes, w->resident);
        }
        fprintf(json->fp, "\n  ]\n}\n");
        if (sy_atomic_commit(json, err)) return _fail(err);
        printf("wrote %s\n", o->json);
    }
    if (cli_interrupted) {
        fprintf(stderr, "sylva: bench: interrupted; the figures above are for the %d worlds measured\n", done);
        return 128 + (int)cli_interrupted;
    }
    return 0;
}

int cmd_bench(int argc, char **argv, int first)
{
    sy_error err = {0};
    cli_options o;
    if (cli_parse(argc, argv, first, "bench",
                  CLI_SCENE | CLI_BACKEND | CLI_SIZE | CLI_CAMERA | CLI_INSTANCES | CLI_BENCH | CLI_TARGET, &o, &err))
        return _fail(&err);
    sy_status rc = SY_OK;
    if (o.compare && o.have_mode)
        rc = sy_fail(&err, SY_ERR_INPUT, "--mode: --compare runs every mode; give one or the other");
    else if (o.compare && o.target_ms > 0.0)
        rc = sy_fail(&err, SY_ERR_INPUT,
                     "--target-ms: not with --compare, which draws every mode at the same settings");
    else if (o.sweep_count && (o.compare || o.have_mode || o.target_ms > 0.0 || o.png_every || o.have_camera))
        rc = sy_fail(&err, SY_ERR_INPUT, "--sweep: flies the sylva mode at the scene's settings; not with %s",
                     o.compare               ? "--compare"
                     : o.have_mode           ? "--mode"
                     : o.target_ms > 0.0     ? "--target-ms"
                     : o.png_every           ? "--png-every"
                                             : "--camera (each world has its own tour)");
    if (rc) {
        cli_free(&o);
        return _fail(&err);
    }
    int frames = o.frames ? (int)o.frames : 120;
    sy_atomic_file json = {0};
    if (o.json && sy_atomic_open(&json, o.json, &err)) {
        cli_free(&o);
        return _fail(&err);
    }
    if (o.sweep_count) {
        int code = _sweep(&o, frames, &json, &err);
        if (code && o.json && json.fp) sy_atomic_abort(&json);
        cli_free(&o);
        return code;
    }
    double t0 = sy_time_now();
    cli_session s;
    if (cli_session_open(&o, 0, &s, &err)) {
        if (o.json) sy_atomic_abort(&json);
        cli_free(&o);
        return _fail(&err);
    }
    double setup = sy_time_now() - t0;
    render_frame_desc frame = {.width = o.width, .height = o.height};
    cli_frame_plants(&s, &frame);
    render_camera first_view = o.have_camera ? o.camera : _path(&s.scene.terrain, 0, frames);
    cli_sun(&first_view, &frame);
    float lod_scale = frame.lod_scale > 0.0f ? frame.lod_scale : 1.0f;
    double tour_m = o.have_camera ? 0.0 : _path_step(&s.scene.terrain, frames);
    /* Where the frames are drawn from, for the header line. */
    char where[128];
    if (o.have_camera)
        snprintf(where, sizeof where, "the camera held at %.1f,%.1f,%.1f,%.1f,%.1f", (double)o.camera.eye[0],
                 (double)o.camera.eye[1], (double)o.camera.eye[2], (double)o.camera.yaw_deg, (double)o.camera.pitch_deg);
    else
        snprintf(where, sizeof where, "the tour flies %.1f m a frame", tour_m);

    /* Which runs: the one mode, or every mode in turn on the same path. */
    _run runs[_NMODES] = {{0}};
    int order[_NMODES], nruns = 0;
    if (o.compare) {
        for (int m = 0; m < _NMODES; m++) order[nruns++] = m;
    } else {
        order[nruns++] = o.bench_mode == RENDER_PLANTS_INSTANCED ? _INSTANCED
                         : o.bench_mode == RENDER_PLANTS_NAIVE   ? _NAIVE
                                                                 : _SYLVA;
    }
    double *buf = sy_malloc((size_t)(2 * nruns + 1) * (size_t)frames * sizeof *buf);
    if (!buf) {
        sy_fail(&err, SY_ERR_RUNTIME, "out of memory");
        if (o.json) sy_atomic_abort(&json);
        cli_session_close(&s);
        cli_free(&o);
        return _fail(&err);
    }
    double *scratch = buf + (size_t)(2 * nruns) * (size_t)frames;
    frame_target target;
    if (o.target_ms > 0.0) frame_target_init(&target, o.target_ms, frame.lod_scale, frame.pixel_error);
    _bench b = {.s = &s, .path_frames = frames, .held = o.have_camera ? &o.camera : NULL,
                .target = o.target_ms > 0.0 ? &target : NULL, .png_every = o.png_every};
    for (int m = 0; m < _NMODES; m++) runs[m].name = _mode_names[m];
    cli_graceful = 1; /* Ctrl-C stops between frames; what was measured is reported */
    render_frame_desc descs[_NMODES] = {{0}};
    for (int k = 0; k < nruns; k++) {
        int m = order[k];
        _run *r = &runs[m];
        int cap = m == _NAIVE ? _NAIVE_CAP : m == _INSTANCED ? _INSTANCED_CAP : frames;
        r->frames = r->planned = o.compare && frames > cap ? cap : frames;
        r->ms = buf + (size_t)(2 * k) * (size_t)frames;
        r->cpu_ms = r->ms + frames;
        descs[m] = frame;
        descs[m].plant_mode = _plant_modes[m];
        if (m == _BARE) descs[m].plants = NULL, descs[m].ground = NULL; /* what scene.plants=off draws */
    }
    /* A compare flies sylva and the bare terrain side by side, frame by
     * frame, so their ratio is measured under one load; the capped
     * baselines after them. */
    for (int k = 0; k < nruns && !rc && !cli_interrupted; k++) {
        int m = order[k], paired = o.compare && m == _SYLVA;
        if (o.compare && m == _BARE) continue;
        _run *group[2] = {&runs[m], &runs[_BARE]};
        render_frame_desc group_desc[2] = {descs[m], descs[_BARE]};
        rc = _fly(&b, group_desc, group, paired ? 2 : 1, scratch, &err);
    }
    cli_graceful = 0;
    const _run *main_run = &runs[order[0]];
    if (!rc && main_run->frames == 0)
        rc = sy_fail(&err, SY_ERR_RUNTIME, "bench: interrupted before the first frame was measured");
    if (rc) {
        if (o.json) sy_atomic_abort(&json);
        sy_free(buf);
        cli_session_close(&s);
        cli_free(&o);
        return _fail(&err);
    }

    size_t stored = s.scene.store ? veg_store_count(s.scene.store) : 0;
    const char *backend = render_backend_name(render_context_backend(s.ctx));
    const char *renderer = render_context_renderer(s.ctx);
    /* naive/sylva on the frames both flew, so a capped run is not set
     * against a median taken over more of the path. */
    double naive_ratio = 0.0, instanced_ratio = 0.0, bare_ratio = 0.0, naive_cpu_ratio = 0.0, bare_cpu_ratio = 0.0;
    int naive_frames = runs[_NAIVE].frames;
    int all_flown = 1;
    for (int k = 0; k < nruns; k++) all_flown &= runs[order[k]].frames > 0;
    if (o.compare && all_flown) {
        double sylva_head = _median_of(runs[_SYLVA].ms, naive_frames, scratch);
        naive_ratio = _ratio(_median_of(runs[_NAIVE].ms, naive_frames, scratch), sylva_head);
        int inst_frames = runs[_INSTANCED].frames;
        instanced_ratio = _ratio(_median_of(runs[_INSTANCED].ms, inst_frames, scratch),
                                 _median_of(runs[_SYLVA].ms, inst_frames, scratch));
        bare_ratio = _ratio(runs[_SYLVA].st.median, runs[_BARE].st.median);
        naive_cpu_ratio = _ratio(_median_of(runs[_NAIVE].cpu_ms, naive_frames, scratch),
                                 _median_of(runs[_SYLVA].cpu_ms, naive_frames, scratch));
        bare_cpu_ratio = _ratio(runs[_SYLVA].cpu.median, runs[_BARE].cpu.median);
    }
    if (o.compare) {
        printf("bench --compare: %d frames at %dx%d on %s (%s), %d cores, lod_scale %.2f; setup %.2f s; %s\n", frames,
               o.width, o.height, backend, renderer, sy_cpu_count(), (double)lod_scale, setup, where);
        for (int m = 0; m < _NMODES; m++) {
            const _run *r = &runs[m];
            if (!r->frames) {
                printf("  %-9s not flown: interrupted\n", r->name);
                continue;
            }
            printf("  %-9s median %9.2f ms, mean %9.2f ms, 95th percentile %9.2f ms (rank %d of %d frames), %.2fx the "
                   "median; CPU median %9.2f ms; %.0f triangles a frame%s\n",
                   r->name, r->st.median, r->st.mean, r->st.p95, r->st.p95_rank, r->frames, r->st.p95 / r->st.median,
                   r->cpu.median, _triangles(r),
                   r->frames < r->planned ? " (interrupted)"
                   : r->planned < frames  ? " (capped: a frame takes seconds)"
                                          : "");
        }
        if (all_flown)
            printf("  ratios of medians: naive/sylva %.1fx (over the first %d frames of each), instanced/sylva %.1fx (first "
               "%d), sylva/bare %.2fx (flown side by side)\n",
               naive_ratio, naive_frames, instanced_ratio, runs[_INSTANCED].frames, bare_ratio);
        if (all_flown)
            printf("  ratios of CPU medians: naive/sylva %.1fx, sylva/bare %.2fx\n", naive_cpu_ratio, bare_cpu_ratio);
    } else {
        printf("bench %s: %d frames at %dx%d on %s (%s), %d cores, lod_scale %.2f; setup %.2f s; %s\n", main_run->name,
               frames, o.width, o.height, backend, renderer, sy_cpu_count(), (double)lod_scale, setup, where);
        _print_run(main_run, stored);
    }
    double settled_median = 0.0;
    if (b.target) {
        settled_median = _settled_median(&target, main_run, scratch);
        printf("  target %.1f ms: %s; lod_scale %.3f, terrain error %.2f px, smoothed %.2f ms", target.target_ms,
               _target_words(target.state), (double)target.lod_scale, (double)target.pixel_error, target.smoothed_ms);
        if (target.settled_at >= 0)
            printf(", at rest from frame %ld (median %.2f ms after)", target.settled_at + 1, settled_median);
        printf("\n");
    }

    if (o.json) {
        const _run *r = main_run;
        double n = (double)r->frames;
        fprintf(json.fp,
                "{\n  \"mode\": \"%s\",\n  \"frames\": %d,\n  \"width\": %d,\n  \"height\": %d,\n"
                "  \"backend\": \"%s\",\n  \"renderer\": \"%s\",\n  \"cores\": %d,\n  \"setup_s\": %.4f,\n  \"tour_m_per_frame\": %.4f,\n"
                "  \"frame_ms_mean\": %.4f,\n  \"frame_ms_median\": %.4f,\n  \"frame_ms_p95\": %.4f,\n"
                "  \"frame_ms_p95_rank\": %d,\n  \"frame_cpu_ms_median\": %.4f,\n  \"frame_cpu_ms_p95\": %.4f,\n  \"fps\": %.3f,\n  \"select_ms\": %.4f,\n  \"plants_stored\": %zu,\n"
                "  \"plants_lod0\": %.1f,\n  \"plants_lod1\": %.1f,\n"
                "  \"plants_impostor\": %.1f,\n  \"plants_ground_cover\": %.1f,\n  \"plant_triangles\": %.0f,\n  \"terrain_triangles\": %.0f,\n"
                "  \"terrain_error_px\": %.4f,\n  \"terrain_chunks_drawn\": %.1f,\n  \"terrain_chunks_hidden\": %.1f,\n"
                "  \"plant_draw_calls\": %.1f,\n  \"lod_scale\": %.4f,\n"
                "  \"interrupted\": %s",
                r->name, r->frames, o.width, o.height, backend, renderer, sy_cpu_count(), setup, tour_m, r->st.mean,
                r->st.median, r->st.p95, r->st.p95_rank, r->cpu.median, r->cpu.p95, 1000.0 / r->st.mean, r->select_ms / n, stored,
                _per_frame(r->sum.plants[0], r), _per_frame(r->sum.plants[1], r), _per_frame(r->sum.plants[2], r),
                _per_frame(r->sum.ground_cover, r), _per_frame(r->sum.plant_triangles, r), _per_frame(r->sum.terrain_triangles, r),
                (double)r->sum.terrain_error_px / n, _per_frame((size_t)r->sum.terrain_chunks_drawn, r),
                _per_frame((size_t)r->sum.terrain_chunks_hidden, r), _per_frame(r->sum.plant_draws, r), (double)lod_scale,
                cli_interrupted ? "true" : "false");
        if (o.have_camera)
            fprintf(json.fp, ",\n  \"camera\": [%.4f, %.4f, %.4f, %.4f, %.4f]", (double)o.camera.eye[0],
                    (double)o.camera.eye[1], (double)o.camera.eye[2], (double)o.camera.yaw_deg, (double)o.camera.pitch_deg);
        /* Each frame in flight order, so a slow one can be found on the
         * path (and kept with --png-every 1 for a look). */
        for (int k = 0; k < 2; k++) {
            const double *v = k ? r->cpu_ms : r->ms;
            fprintf(json.fp, ",\n  \"%s\": [", k ? "frame_cpu_ms" : "frame_ms");
            for (int f = 0; f < r->frames; f++) fprintf(json.fp, "%s%.3f", f ? ", " : "", v[f]);
            fprintf(json.fp, "]");
        }
        if (b.target)
            fprintf(json.fp,
                    ",\n  \"target\": {\"target_ms\": %.4f, \"state\": \"%s\", \"reached\": %s, \"lod_scale\": %.4f, "
                    "\"pixel_error\": %.4f, \"smoothed_ms\": %.4f, \"settled_frame\": %ld, \"settled_median_ms\": %.4f}",
                    target.target_ms, frame_target_state_name(target.state),
                    target.state == FRAME_TARGET_SETTLED ? "true" : "false", (double)target.lod_scale,
                    (double)target.pixel_error, target.smoothed_ms,
                    target.settled_at >= 0 ? target.settled_at + 1 : -1, settled_median);
        if (o.compare) {
            fprintf(json.fp, ",\n  \"modes\": {");
            for (int m = 0; m < _NMODES; m++) {
                const _run *q = &runs[m];
                fprintf(json.fp,
                        "%s\n    \"%s\": {\"frames\": %d, \"frame_ms_median\": %.4f, \"frame_ms_mean\": %.4f, "
                        "\"frame_ms_p95\": %.4f, \"frame_ms_p95_rank\": %d, \"frame_cpu_ms_median\": %.4f, \"triangles\": %.0f, "
                        "\"plant_triangles\": %.0f, \"terrain_triangles\": %.0f, \"plant_draw_calls\": %.1f}",
                        m ? "," : "", q->name, q->frames, q->st.median, q->st.mean, q->st.p95, q->st.p95_rank, q->cpu.median,
                        _triangles(q), _per_frame(q->sum.plant_triangles, q), _per_frame(q->sum.terrain_triangles, q),
                        _per_frame(q->sum.plant_draws, q));
            }
            fprintf(json.fp,
                    "\n  },\n  \"ratios\": {\"naive_over_sylva\": %.4f, \"naive_over_sylva_frames\": %d, "
                    "\"instanced_over_sylva\": %.4f, \"sylva_over_bare\": %.4f, \"naive_over_sylva_cpu\": %.4f, "
                    "\"sylva_over_bare_cpu\": %.4f}",
                    naive_ratio, naive_frames, instanced_ratio, bare_ratio, naive_cpu_ratio, bare_cpu_ratio);
        }
        fprintf(json.fp, "\n}\n");
        rc = sy_atomic_commit(&json, &err);
        if (rc == SY_OK) printf("wrote %s\n", o.json);
    }
    sy_free(buf);
    cli_session_close(&s);
    cli_free(&o);
    if (rc) return _fail(&err);
    if (cli_interrupted) {
        fprintf(stderr, "sylva: bench: interrupted; the figures above are for the %d frames measured\n",
                main_run->frames);
        return 128 + (int)cli_interrupted;
    }
    return 0;
}
