#include "cli.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* sylva bench: frames flown headless along a fixed path over the scene,
 * timed to completion (glFinish), with the plants drawn by sylva (culled,
 * LOD, impostors), plain instancing or one draw per plant. */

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
    float a = 2.0f * 3.14159265f * (float)frame / (float)(frames > 1 ? frames : 1);
    float r = 0.3f * fminf(hf->size_x, hf->size_z);
    float x = 0.5f * hf->size_x + r * cosf(a), z = 0.5f * hf->size_z + r * sinf(a);
    /* Travelling counter-clockwise on the map: heading along the tangent. */
    float tx = -sinf(a), tz = cosf(a);
    float yaw = atan2f(tx, -tz) * 57.29578f;
    return (render_camera){{x, terrain_height(hf, x, z) + 40.0f, z}, yaw, -8.0f, 0.0f};
}

int cmd_bench(int argc, char **argv, int first)
{
    sy_error err = {0};
    cli_options o;
    if (cli_parse(argc, argv, first, "bench", CLI_SCENE | CLI_BACKEND | CLI_SIZE | CLI_INSTANCES | CLI_BENCH, &o, &err))
        return _fail(&err);
    int frames = o.frames ? (int)o.frames : 120;
    sy_atomic_file json = {0};
    if (o.json && sy_atomic_open(&json, o.json, &err)) {
        cli_free(&o);
        return _fail(&err);
    }
    double t0 = sy_time_now();
    cli_session s;
    if (cli_session_open(&o, 0, &s, &err)) {
        if (o.json) sy_atomic_abort(&json);
        cli_free(&o);
        return _fail(&err);
    }
    double setup = sy_time_now() - t0;
    static const char *modes[3] = {"sylva", "instanced", "naive"};
    render_frame_desc frame = {.width = o.width, .height = o.height, .plant_mode = o.bench_mode};
    cli_frame_plants(&s, &frame);
    render_camera first_view = _path(&s.scene.terrain, 0, frames);
    cli_sun(&first_view, &frame);
    double *ms = sy_malloc((size_t)frames * sizeof *ms);
    if (!ms) {
        sy_fail(&err, SY_ERR_RUNTIME, "out of memory");
        if (o.json) sy_atomic_abort(&json);
        cli_session_close(&s);
        cli_free(&o);
        return _fail(&err);
    }
    render_stats sum = {0}, st = {0};
    double select_ms = 0.0;
    /* One frame unmeasured: shaders compile and buffers grow on the first. */
    for (int f = -1; f < frames; f++) {
        render_camera cam = _path(&s.scene.terrain, f < 0 ? 0 : f, frames);
        if (s.scene.wind) wind_field_tick(s.scene.wind);
        frame.time_s = (float)(f + 1) / 60.0f;
        double a = sy_time_now();
        render_context_begin_frame(s.ctx);
        render_world_draw(s.world, &cam, &frame, &st);
        render_context_finish(s.ctx);
        double b = sy_time_now();
        if (f < 0) continue;
        ms[f] = (b - a) * 1e3;
        for (int l = 0; l < 3; l++) sum.plants[l] += st.plants[l];
        sum.plant_triangles += st.plant_triangles;
        sum.terrain_triangles += st.terrain_triangles;
        sum.plant_draws += st.plant_draws;
        select_ms += st.select_ms;
    }
    double total = 0.0;
    for (int f = 0; f < frames; f++) total += ms[f];
    qsort(ms, (size_t)frames, sizeof *ms, _cmp_double);
    double mean = total / frames, median = ms[frames / 2], p95 = ms[(int)(0.95 * (frames - 1))];
    double n = (double)frames;
    size_t stored = s.scene.store ? veg_store_count(s.scene.store) : 0;
    printf("bench %s: %d frames at %dx%d on %s (%s), %d cores; setup %.2f s\n", modes[o.bench_mode], frames, o.width,
           o.height, render_backend_name(render_context_backend(s.ctx)), render_context_renderer(s.ctx), sy_cpu_count(),
           setup);
    printf("  frame: mean %.2f ms (%.1f fps), median %.2f ms, 95th percentile %.2f ms; selection %.2f ms\n", mean,
           1000.0 / mean, median, p95, select_ms / n);
    printf("  per frame: plants %.0f LOD0, %.0f LOD1, %.0f impostors of %zu stored; %.0f plant triangles, %.0f terrain "
           "triangles, %.0f plant draw calls\n",
           (double)sum.plants[0] / n, (double)sum.plants[1] / n, (double)sum.plants[2] / n, stored,
           (double)sum.plant_triangles / n, (double)sum.terrain_triangles / n, (double)sum.plant_draws / n);
    sy_status rc = SY_OK;
    if (o.json) {
        fprintf(json.fp,
                "{\n  \"mode\": \"%s\",\n  \"frames\": %d,\n  \"width\": %d,\n  \"height\": %d,\n  \"backend\": \"%s\",\n"
                "  \"renderer\": \"%s\",\n  \"cores\": %d,\n  \"setup_s\": %.4f,\n  \"frame_ms_mean\": %.4f,\n"
                "  \"frame_ms_median\": %.4f,\n  \"frame_ms_p95\": %.4f,\n  \"fps\": %.3f,\n  \"select_ms\": %.4f,\n"
                "  \"plants_stored\": %zu,\n  \"plants_lod0\": %.1f,\n  \"plants_lod1\": %.1f,\n  \"plants_impostor\": %.1f,\n"
                "  \"plant_triangles\": %.0f,\n  \"terrain_triangles\": %.0f,\n  \"plant_draw_calls\": %.1f\n}\n",
                modes[o.bench_mode], frames, o.width, o.height, render_backend_name(render_context_backend(s.ctx)),
                render_context_renderer(s.ctx), sy_cpu_count(), setup, mean, median, p95, 1000.0 / mean, select_ms / n,
                stored, (double)sum.plants[0] / n, (double)sum.plants[1] / n, (double)sum.plants[2] / n,
                (double)sum.plant_triangles / n, (double)sum.terrain_triangles / n, (double)sum.plant_draws / n);
        rc = sy_atomic_commit(&json, &err);
        if (rc == SY_OK) printf("wrote %s\n", o.json);
    }
    sy_free(ms);
    cli_session_close(&s);
    cli_free(&o);
    return rc ? _fail(&err) : 0;
}
