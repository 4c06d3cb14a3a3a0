#include "cli.h"

#include <math.h>
#include <stdio.h>

int cmd_explore(int argc, char **argv, int first)
{
    sy_error err = {0};
    cli_options o;
    if (cli_parse(argc, argv, first, "explore",
                  CLI_SCENE | CLI_SIZE | CLI_CAMERA | CLI_FRAMES | CLI_SCREENSHOT | CLI_INSTANCES | CLI_TARGET, &o,
                  &err)) {
        fprintf(stderr, "sylva: %s\n", err.msg);
        return (int)err.status;
    }
    /* A screenshot path that cannot be written fails before the window opens. */
    sy_atomic_file shot = {0};
    if (o.screenshot && sy_atomic_open(&shot, o.screenshot, &err)) {
        fprintf(stderr, "sylva: %s\n", err.msg);
        cli_free(&o);
        return (int)err.status;
    }
    cli_session s;
    if (cli_session_open(&o, 1, &s, &err)) {
        fprintf(stderr, "sylva: %s\n", err.msg);
        if (o.screenshot) sy_atomic_abort(&shot);
        cli_free(&o);
        return (int)err.status;
    }
    render_camera cam = cli_camera(&o, &s.scene);
    explore_motion motion = {20.0f};
    render_frame_desc frame = {0};
    cli_sun(&cam, &frame);
    cli_frame_plants(&s, &frame);
    /* A software rasteriser gets a coarser terrain and shorter plant LOD
     * bands to stay interactive; a lod_scale the user gave wins. */
    int software = render_context_software(s.ctx);
    if (software) {
        frame.pixel_error = 4.0f;
        if (frame.lod_scale <= 0.0f) frame.lod_scale = 0.5f;
    }
    /* And there, by default, the detail follows the frame time. */
    double target_ms = o.target_ms >= 0.0 ? o.target_ms : software ? EXPLORE_TARGET_MS : 0.0;
    frame_target ft = {0};
    if (target_ms > 0.0) {
        frame_target_init(&ft, target_ms, frame.lod_scale, frame.pixel_error);
        printf("explore: holding frames near %g ms%s by moving plant LOD distances (lod_scale %.3g..%.3g) and "
               "terrain error (%g..%g px); --target-ms 0 turns it off\n",
               target_ms, o.target_ms < 0.0 ? " on a software rasteriser" : "", (double)ft.lod_min,
               (double)ft.lod_max, (double)ft.px_min, (double)ft.px_max);
    }
    frame_target_state shown = FRAME_TARGET_SEEKING;
    cli_graceful = 1;
    printf("explore: W/A/S/D move, E/Q (Space/C) up and down, Shift five times faster, the wheel sets the speed, "
           "the right mouse button drags the view, F2 wireframe, Esc (or Ctrl-C here) quits\n");
    fflush(stdout);
    double start = sy_time_now();
    double last = sy_time_now(), title_t = last;
    long frames = 0, title_frames = 0, timed = 0;
    sy_status st = SY_OK;
    for (;;) {
        render_input in;
        render_window_poll(s.ctx, &in);
        /* Esc, a closed window or Ctrl-C: one more frame for a pending
         * screenshot, then out. */
        int quitting = in.quit || cli_interrupted;
        if (quitting && !o.screenshot) break;
        double now = sy_time_now();
        /* The time since the last frame is what the user sees: taken when
         * one frame was drawn in it (not while minimised), and not for the
         * first, which compiles shaders and is no measure of the settings. */
        int one_frame = frames == timed + 1;
        timed = frames;
        if (target_ms > 0.0 && one_frame && frames >= 2) {
            frame_target_update(&ft, (now - last) * 1e3);
            frame.lod_scale = ft.lod_scale;
            frame.pixel_error = ft.pixel_error;
            if (ft.state != shown && ft.state != FRAME_TARGET_SEEKING) {
                printf("explore: %s (lod_scale %.3g, terrain error %.1f px): %.0f ms a frame against %g\n",
                       ft.state == FRAME_TARGET_SETTLED    ? "settled"
                       : ft.state == FRAME_TARGET_TOO_SLOW ? "target out of reach even at the cheapest settings"
                                                           : "target out of reach even at the richest settings",
                       (double)ft.lod_scale, (double)ft.pixel_error, ft.smoothed_ms, target_ms);
                fflush(stdout);
            }
            shown = ft.state;
        }
        float dt = (float)fmin(now - last, 0.25);
        last = now;
        if (in.toggle_wireframe & 1) frame.wireframe = !frame.wireframe;
        if (s.scene.wind) wind_field_advance(s.scene.wind, dt);
        frame.time_s = (float)(now - start);
        explore_camera_step(&cam, &in, dt, &motion, &s.scene.terrain);
        render_context_size(s.ctx, &frame.width, &frame.height);
        if (frame.width < 1 || frame.height < 1) { /* minimised */
            if (quitting) break;
            continue;
        }
        render_stats stats;
        render_context_begin_frame(s.ctx);
        render_world_draw(s.world, &cam, &frame, &stats);
        frames++;
        title_frames++;
        int last_frame = quitting || (o.frames && frames >= o.frames);
        if (last_frame && o.screenshot) {
            st = cli_write_frame(s.ctx, &shot, o.screenshot, &err);
            o.screenshot = NULL;
        }
        render_window_swap(s.ctx);
        if (now - title_t > 0.5) {
            char title[320], target[128] = "";
            if (target_ms > 0.0)
                snprintf(target, sizeof target, " - target %g ms (%s): lod %.2f, %.1f px", target_ms,
                         ft.state == FRAME_TARGET_SETTLED    ? "held"
                         : ft.state == FRAME_TARGET_SEEKING  ? "seeking"
                         : ft.state == FRAME_TARGET_TOO_SLOW ? "out of reach"
                                                             : "richest",
                         (double)ft.lod_scale, (double)ft.pixel_error);
            snprintf(title, sizeof title,
                     "sylva - %.0f fps%s - %zu terrain triangles - %.0f,%.0f,%.0f - speed %.0f m/s",
                     (double)title_frames / (now - title_t), target, stats.terrain_triangles, (double)cam.eye[0],
                     (double)cam.eye[1], (double)cam.eye[2], (double)motion.speed_mps);
            render_window_set_title(s.ctx, title);
            title_t = now;
            title_frames = 0;
        }
        if (last_frame) break;
    }
    cli_graceful = 0;
    if (o.screenshot) sy_atomic_abort(&shot); /* closed before the last frame */
    cli_session_close(&s);
    cli_free(&o);
    if (cli_interrupted && !st) {
        fprintf(stderr, "sylva: explore: interrupted after %ld frames\n", frames);
        return 128 + (int)cli_interrupted;
    }
    if (st) {
        fprintf(stderr, "sylva: %s\n", err.msg);
        return (int)st;
    }
    return 0;
}
