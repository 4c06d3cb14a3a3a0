#include "cli.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

static const float _text_rgba[4] = {1.0f, 1.0f, 0.92f, 1.0f}, _panel_rgba[4] = {0.0f, 0.0f, 0.0f, 0.55f};

/* The figures at the top left, the wind's arrow at the top right, the key
 * help in the middle; sized for the window's height. */
static void _draw_hud(render_overlay *o, const explore_hud *h, int width, int height, int hud, int help)
{
    float scale = fmaxf(1.0f, (float)height / 540.0f);
    if (hud) {
        char text[1024];
        explore_hud_format(h, text, sizeof text);
        render_overlay_text(o, width, height, 10.0f * scale, 10.0f * scale, scale, text, _text_rgba, _panel_rgba);
        float xy[18], r = 22.0f * scale, cx = (float)width - r - 14.0f * scale, cy = r + 14.0f * scale;
        const float disc[12] = {cx - r - 4, cy - r - 4, cx + r + 4, cy - r - 4, cx + r + 4, cy + r + 4,
                                cx - r - 4, cy - r - 4, cx + r + 4, cy + r + 4, cx - r - 4, cy + r + 4};
        render_overlay_triangles(o, width, height, disc, 6, _panel_rgba);
        int n = explore_hud_arrow(h, cx, cy, r, xy);
        render_overlay_triangles(o, width, height, xy, n, _text_rgba);
    }
    if (help) {
        char keys[512] = "keys\n", what[1024] = "\n";
        for (const explore_key *k = explore_keys; k->keys; k++) {
            size_t a = strlen(keys), b = strlen(what);
            snprintf(keys + a, sizeof keys - a, "%s%s", k->keys, k[1].keys ? "\n" : "");
            snprintf(what + b, sizeof what - b, "%s%s", k->what, k[1].keys ? "\n" : "");
        }
        float kw, kh, ww, wh;
        render_overlay_text_size(keys, 1.0f, &kw, &kh);
        render_overlay_text_size(what, 1.0f, &ww, &wh);
        float gap = 16.0f, w = kw + gap + ww, hh = fmaxf(kh, wh);
        /* As large as fits in the window, up to one and a half the HUD's size. */
        float s = fminf(scale * 1.5f, fminf(0.9f * (float)width / (w + 8.0f), 0.9f * (float)height / (hh + 8.0f)));
        float x = 0.5f * ((float)width - w * s), y = 0.5f * ((float)height - hh * s), m = 4.0f * s;
        const float box[12] = {x - m, y - m, x + w * s + m, y - m, x + w * s + m, y + hh * s + m,
                               x - m, y - m, x + w * s + m, y + hh * s + m, x - m, y + hh * s + m};
        render_overlay_triangles(o, width, height, box, 6, _panel_rgba);
        render_overlay_text(o, width, height, x, y, s, keys, _text_rgba, NULL);
        render_overlay_text(o, width, height, x + (kw + gap) * s, y, s, what, _text_rgba, NULL);
    }
}

static int _exists(const char *path) { return access(path, F_OK) == 0; }

/* A changed setting takes effect at once: the wind's generator or the
 * pendulums, the plant LOD scale (which turns the frame-time target off:
 * the user holds it now) or the sun. */
static void _apply(cli_session *s, const explore_settings *set, int param, const wind_pendulum_params *base, int n,
                   render_frame_desc *frame, double *target_ms)
{
    sy_error e = {0};
    wind_field *w = s->scene.wind;
    if (param <= EXPLORE_DIR_MAX && w) {
        if (wind_field_set_gust(w, &set->gust, &e)) fprintf(stderr, "sylva: explore: %s\n", e.msg);
    } else if ((param == EXPLORE_LENGTH || param == EXPLORE_DAMPING) && w) {
        for (int k = 0; k < n; k++) {
            wind_pendulum_params p = explore_settings_pendulum(set, &base[k]);
            if (wind_field_set_pendulum(w, k, &p, &e)) fprintf(stderr, "sylva: explore: %s\n", e.msg);
        }
    } else if (param == EXPLORE_PENDULUM && w) {
        wind_field_set_mode(w, set->seed_pendulum ? WIND_PENDULUM_SEED : WIND_PENDULUM_SMOOTH);
    } else if (param == EXPLORE_LOD_SCALE) {
        frame->lod_scale = set->lod_scale;
        if (*target_ms > 0.0) {
            printf("explore: frame-time target off: the lod scale is set by hand now\n");
            fflush(stdout);
        }
        *target_ms = 0.0;
    } else if (param == EXPLORE_SUN_ELEVATION || param == EXPLORE_SUN_AZIMUTH) {
        frame->sun_elevation_deg = set->sun_elevation_deg;
        frame->sun_azimuth_deg = set->sun_azimuth_deg;
    }
}

/* F5: the scene as loaded with the settings changed here, as sylva-NNN.ini,
 * which --scene loads again. Written whole first, then read back and
 * changed, so the scene the session runs on is never touched. */
static void _save(const scene_config *cfg, const explore_settings *set, unsigned touched, const char *const *names,
                  const wind_pendulum_params *base, int n)
{
    char name[32], sets[2 * SCENE_MAX_SPECIES + 16][160];
    if (!explore_free_name(name, sizeof name, "ini", _exists)) {
        fprintf(stderr, "sylva: explore: not saved: sylva-001.ini .. sylva-999.ini all exist here\n");
        return;
    }
    int m = explore_settings_assignments(set, touched, names, base, n, sets, (int)(sizeof sets / sizeof sets[0]));
    sy_error e = {0};
    scene_config *copy = NULL;
    sy_status st = scene_config_write(cfg, name, "the scene sylva explore ran, with the settings changed in it", &e);
    if (!st) st = scene_config_create(&copy, &e);
    if (!st) st = scene_config_load_file(copy, name, &e);
    for (int k = 0; k < m && !st; k++) st = scene_config_set(copy, sets[k], "explore", &e);
    if (!st) st = scene_config_write(copy, name, "the scene sylva explore ran, with the settings changed in it", &e);
    scene_config_destroy(copy);
    if (st) {
        remove(name);
        fprintf(stderr, "sylva: explore: not saved: %s\n", e.msg);
    } else {
        printf("explore: wrote %s (%d setting%s changed here; sylva explore --scene %s)\n", name, m, m == 1 ? "" : "s",
               name);
    }
    fflush(stdout);
}

/* P or F12: the frame as drawn, HUD and all, as sylva-NNN.png here. */
static void _screenshot(render_context *ctx)
{
    char name[32];
    if (!explore_free_name(name, sizeof name, "png", _exists)) {
        fprintf(stderr, "sylva: explore: no screenshot: sylva-001.png .. sylva-999.png all exist here\n");
        return;
    }
    sy_atomic_file af = {0};
    sy_error e = {0};
    sy_status st = sy_atomic_open(&af, name, &e);
    if (!st) st = cli_write_frame(ctx, &af, name, &e);
    if (st) fprintf(stderr, "sylva: explore: no screenshot: %s\n", e.msg); /* the session goes on */
    else printf("explore: wrote %s\n", name);
    fflush(stdout);
}

int cmd_explore(int argc, char **argv, int first)
{
    sy_error err = {0};
    cli_options o;
    if (cli_parse(argc, argv, first, "explore",
                  CLI_SCENE | CLI_SIZE | CLI_CAMERA | CLI_FRAMES | CLI_SCREENSHOT | CLI_INSTANCES | CLI_TARGET | CLI_TOUR,
                  &o, &err)) {
        fprintf(stderr, "sylva: %s\n", err.msg);
        return (int)err.status;
    }
    if (o.tour && o.have_camera) {
        fprintf(stderr, "sylva: explore: --tour and --camera both place the eye; give one\n");
        cli_free(&o);
        return SY_ERR_INPUT;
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
    render_camera cam = o.tour ? cli_tour_camera(&s.scene.terrain, 0.0f) : cli_camera(&o, &s.scene);
    explore_motion motion = {20.0f};
    /* A sun step is relit across the next frames, not in one stalled frame. */
    render_frame_desc frame = {.relight_over_frames = 1};
    cli_sun(&cam, &frame);
    cli_frame_plants(&s, &frame);
    /* A software rasteriser gets a coarser terrain and shorter plant LOD
     * bands to stay interactive; what the scene gives wins. */
    int software = render_context_software(s.ctx);
    if (software) {
        if (frame.pixel_error <= 0.0f) frame.pixel_error = 4.0f;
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
    render_overlay *overlay = NULL;
    if (render_overlay_create(&overlay, &err)) {
        fprintf(stderr, "sylva: warning: no figures on screen: %s\n", err.msg);
        overlay = NULL;
        memset(&err, 0, sizeof err);
    }
    int show_hud = 1, show_help = 0;
    double frame_ms = 0.0;
    /* The live settings start from the scene's. */
    explore_settings set = {.length_k = 1.0f, .loss_k = 1.0f, .lod_scale = frame.lod_scale > 0.0f ? frame.lod_scale : 1.0f,
                            .sun_elevation_deg = frame.sun_elevation_deg, .sun_azimuth_deg = frame.sun_azimuth_deg};
    wind_pendulum_params base[SCENE_MAX_SPECIES];
    const char *names[SCENE_MAX_SPECIES];
    int nspecies = scene_config_species_count(o.config);
    nspecies = nspecies < SCENE_MAX_SPECIES ? nspecies : SCENE_MAX_SPECIES;
    for (int k = 0; k < nspecies; k++) {
        base[k] = scene_config_species_pendulum(o.config, k);
        names[k] = scene_config_species_name(o.config, k);
    }
    if (s.scene.wind) {
        set.gust = wind_field_gust(s.scene.wind)->desc;
        set.seed_pendulum = wind_field_mode(s.scene.wind) == WIND_PENDULUM_SEED;
    }
    int edit = EXPLORE_SPEED_MAX;
    unsigned touched = 0;
    cli_graceful = 1;
    printf("explore: W/A/S/D move, E/Q (Space/C) up and down, Shift five times faster, the wheel sets the speed, "
           "the right mouse button drags the view, H or F1 key help, F2 wireframe, F3 figures on screen, P or F12 "
           "screenshot, Esc (or Ctrl-C here) quits\n");
    fflush(stdout);
    double start = sy_time_now();
    double last = sy_time_now(), title_t = last;
    long frames = 0, title_frames = 0, timed = 0;
    double toured = 0.0; /* metres along the tour */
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
        /* The HUD's frame time: smoothed over about ten frames, so it can be read. */
        if (one_frame && frames >= 2) frame_ms = frame_ms > 0.0 ? 0.9 * frame_ms + 0.1 * (now - last) * 1e3 : (now - last) * 1e3;
        float dt = (float)fmin(now - last, 0.25);
        last = now;
        if (in.toggle_wireframe & 1) frame.wireframe = !frame.wireframe;
        if (in.toggle_help & 1) show_help = !show_help;
        if (in.toggle_hud & 1) show_hud = !show_hud;
        if (in.edit_select)
            edit = ((edit + in.edit_select) % EXPLORE_PARAM_COUNT + EXPLORE_PARAM_COUNT) % EXPLORE_PARAM_COUNT;
        set.lod_scale = frame.lod_scale > 0.0f ? frame.lod_scale : 1.0f; /* where the target left it */
        if (in.edit_change && explore_settings_step(&set, edit, in.edit_change)) {
            touched |= 1u << edit;
            _apply(&s, &set, edit, base, nspecies, &frame, &target_ms);
        }
        if (in.save_scene) _save(o.config, &set, touched, names, base, nspecies);
        if (s.scene.wind) wind_field_advance(s.scene.wind, dt);
        frame.time_s = (float)(now - start);
        explore_camera_step(&cam, &in, dt, &motion, &s.scene.terrain);
        /* The tour flies on at the speed the wheel sets, whatever else moves the eye. */
        if (o.tour) {
            toured += motion.speed_mps * dt;
            cam = cli_tour_camera(&s.scene.terrain, (float)fmod(toured / cli_tour_length(&s.scene.terrain), 1.0));
        }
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
        /* --screenshot keeps the picture alone; P and F12 what is on screen. */
        int last_frame = quitting || (o.frames && frames >= o.frames);
        if (last_frame && o.screenshot) {
            st = cli_write_frame(s.ctx, &shot, o.screenshot, &err);
            o.screenshot = NULL;
        }
        if (show_hud || show_help) {
            explore_hud h = {.frame_ms = frame_ms, .stats = stats, .have_wind = s.scene.wind != NULL,
                             .target_ms = target_ms, .target_state = (int)ft.state, .lod_scale = frame.lod_scale,
                             .pixel_error = frame.pixel_error, .yaw_deg = cam.yaw_deg, .speed_mps = motion.speed_mps,
                             .wireframe = frame.wireframe};
            char line[160];
            explore_settings_describe(&set, edit, line, sizeof line);
            if (!s.scene.wind && edit <= EXPLORE_PENDULUM) snprintf(line, sizeof line, "%s: no wind in this scene", explore_param_name(edit));
            h.setting = line;
            memcpy(h.eye, cam.eye, sizeof h.eye);
            if (h.have_wind) h.wind = wind_sample(s.scene.wind, cam.eye[0], cam.eye[2]);
            _draw_hud(overlay, &h, frame.width, frame.height, show_hud, show_help);
        }
        if (in.screenshot) _screenshot(s.ctx);
        render_window_swap(s.ctx);
        if (frames == 1) {
            printf("explore: the first frame on screen %.2f s after start\n", sy_time_now() - cli_start_time);
            fflush(stdout);
        }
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
    render_overlay_destroy(overlay);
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
