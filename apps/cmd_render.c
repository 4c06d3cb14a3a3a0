#include "cli.h"
#include "progress.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static int _fail(const sy_error *err)
{
    fprintf(stderr, "sylva: %s\n", err->msg);
    return err->status ? (int)err->status : 1;
}

/* render --species NAME: one plant on a neutral ground, four sides at LOD0
 * over the same at LOD1. NAME is a species of the scene or a built-in. */
static int _species_sheet(cli_options *o, sy_atomic_file *af, const char *out)
{
    sy_error err = {0};
    veg_species_desc d = {.name = o->species, .model = o->species};
    int index = scene_config_species_index(o->config, o->species);
    sy_status st = SY_OK;
    veg_species *sp = NULL;
    if (index >= 0) {
        st = scene_species_create(o->config, index, &sp, &err);
    } else if (strncmp(o->species, "builtin:", 8) != 0) {
        char known[512] = "";
        for (int s = 0; s < scene_config_species_count(o->config); s++) {
            size_t len = strlen(known);
            snprintf(known + len, sizeof known - len, "%s%s", s ? ", " : "", scene_config_species_name(o->config, s));
        }
        st = sy_fail(&err, SY_ERR_INPUT, "--species '%s': not a species of the scene (%s) nor builtin:NAME", o->species,
                     known[0] ? known : "none");
    } else {
        st = veg_species_create(&d, &sp, &err);
    }
    render_context *ctx = NULL;
    render_plant *plant = NULL;
    render_context_desc cd = {.backend = o->backend, .width = o->width, .height = o->height, .samples = 4};
    if (st == SY_OK) st = render_context_create(&cd, &ctx, &err);
    if (st == SY_OK) {
        sy_log(SY_LOG_INFO, "rendering with %s (%s)", render_backend_name(render_context_backend(ctx)),
               render_context_renderer(ctx));
        st = render_plant_create(sp, &plant, &err);
    }
    render_plant_stats stats = {0};
    if (st == SY_OK) {
        render_frame_desc frame = {.width = o->width, .height = o->height, .sun_azimuth_deg = 150,
                                   .sun_elevation_deg = 40};
        render_context_begin_frame(ctx);
        render_plant_sheet(plant, &frame, &stats);
        st = cli_write_frame(ctx, af, out, &err);
    } else {
        sy_atomic_abort(af);
    }
    if (st == SY_OK)
        printf("wrote %s (%s, %.1f m tall, crown %.1f m, %d variant%s; LOD0 %zu triangles, LOD1 %zu triangles, "
               "silhouette agreement %.2f)\n",
               out, sp->name, (double)sp->height, (double)sp->crown_radius, sp->variant_count,
               sp->variant_count > 1 ? "s" : "", stats.lod0_triangles, stats.lod1_triangles, (double)sp->lod1_silhouette);
    render_plant_destroy(plant);
    render_context_destroy(ctx);
    veg_species_destroy(sp);
    cli_free(o);
    return st ? _fail(&err) : 0;
}

int cmd_render(int argc, char **argv, int first)
{
    sy_error err = {0};
    cli_options o;
    if (cli_parse(argc, argv, first, "render",
                  CLI_SCENE | CLI_BACKEND | CLI_SIZE | CLI_CAMERA | CLI_OUT | CLI_LOD | CLI_SPECIES | CLI_INSTANCES | CLI_TIME,
                  &o, &err))
        return _fail(&err);
    if (o.species && (o.instances || o.have_camera || o.have_lod)) {
        sy_fail(&err, SY_ERR_INPUT, "%s: a --species sheet draws one plant from fixed views, at LOD0 over LOD1",
                o.instances ? "--instances" : o.have_camera ? "--camera" : "--lod");
        cli_free(&o);
        return _fail(&err);
    }
    const char *out = o.out ? o.out : (o.species ? "species.png" : "forest.png");
    /* Claim the output first, so an unwritable path fails before any work;
     * the picture only takes the name once it is complete. */
    sy_atomic_file af;
    if (sy_atomic_open(&af, out, &err)) {
        cli_free(&o);
        return _fail(&err);
    }
    if (o.species) return _species_sheet(&o, &af, out);
    cli_session s;
    if (cli_session_open(&o, 0, &s, &err)) {
        sy_atomic_abort(&af);
        cli_free(&o);
        return _fail(&err);
    }
    render_camera cam = cli_camera(&o, &s.scene);
    render_frame_desc frame = {.width = o.width, .height = o.height, .full_detail = o.full_lod};
    cli_sun(&cam, &frame);
    cli_frame_plants(&s, &frame);
    /* --time: the wind as it stands that many seconds in, run at its fixed
     * tick (only where there are plants for it to move), saying how far a
     * long run has got. */
    frame.time_s = o.time_s;
    if (s.scene.wind && (frame.plants || frame.ground)) {
        uint64_t ticks = (uint64_t)llrint((double)o.time_s * WIND_TICK_HZ), done = 0;
        cli_progress pr;
        cli_progress_begin(&pr, "wind warm-up", "ticks", sy_time_now());
        while (done < ticks) {
            uint64_t step = ticks - done < 4096 ? ticks - done : 4096;
            wind_field_run(s.scene.wind, step);
            done += step;
            char line[160];
            if (cli_progress_due(&pr, done, ticks, sy_time_now(), line, sizeof line)) sy_log(SY_LOG_INFO, "%s", line);
        }
    }
    render_stats stats = {0};
    double t0 = sy_time_now();
    render_context_begin_frame(s.ctx);
    render_world_draw(s.world, &cam, &frame, &stats);
    double t1 = sy_time_now();
    sy_status st = cli_write_frame(s.ctx, &af, out, &err);
    if (st == SY_OK)
        printf("wrote %s (%dx%d; camera %.1f,%.1f,%.1f,%.1f,%.1f; %zu terrain triangles at %.2f px; plants %zu "
               "LOD0, %zu LOD1, %zu impostors, %zu triangles; drawn in %.0f ms)\n",
               out, o.width, o.height, (double)cam.eye[0], (double)cam.eye[1], (double)cam.eye[2], (double)cam.yaw_deg,
               (double)cam.pitch_deg, stats.terrain_triangles, (double)stats.terrain_error_px, stats.plants[0],
               stats.plants[1], stats.plants[2], stats.plant_triangles, (t1 - t0) * 1000.0);
    cli_session_close(&s);
    cli_free(&o);
    return st ? _fail(&err) : 0;
}
