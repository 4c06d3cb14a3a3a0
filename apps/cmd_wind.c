#include "cli.h"
#include "progress.h"

#include <stdio.h>
#include <string.h>

/* sylva wind: the wind at one point, tick by tick, as CSV. */

static int _fail(const sy_error *err)
{
    fprintf(stderr, "sylva: %s\n", err->msg);
    return (int)err->status;
}

int cmd_wind(int argc, char **argv, int first)
{
    sy_error err = {0};
    cli_options o;
    if (cli_parse(argc, argv, first, "wind", CLI_SCENE | CLI_WIND | CLI_SPECIES, &o, &err)) return _fail(&err);
    if (!o.ticks || !o.csv) {
        sy_fail(&err, SY_ERR_INPUT, "wind: needs --ticks N (1..10000000) and --csv F.csv");
        cli_free(&o);
        return _fail(&err);
    }
    int species = 0;
    if (o.species) {
        species = scene_config_species_index(o.config, o.species);
        if (species < 0) {
            char known[512] = "";
            for (int s = 0; s < scene_config_species_count(o.config); s++) {
                size_t len = strlen(known);
                snprintf(known + len, sizeof known - len, "%s%s", s ? ", " : "", scene_config_species_name(o.config, s));
            }
            sy_fail(&err, SY_ERR_INPUT, "--species '%s': no such species in the scene (species: %s)", o.species,
                    known[0] ? known : "none");
            cli_free(&o);
            return _fail(&err);
        }
    }
    sy_atomic_file af;
    if (sy_atomic_open(&af, o.csv, &err)) {
        cli_free(&o);
        return _fail(&err);
    }
    scene sc;
    if (scene_build(o.config, &sc, &err)) {
        sy_atomic_abort(&af);
        cli_free(&o);
        return _fail(&err);
    }
    float x = o.have_at ? o.at[0] : sc.terrain.size_x * 0.5f, z = o.have_at ? o.at[1] : sc.terrain.size_z * 0.5f;
    if (x < 0 || z < 0 || x > sc.terrain.size_x || z > sc.terrain.size_z) {
        sy_fail(&err, SY_ERR_INPUT, "--at %g,%g: outside the terrain (x 0..%g, z 0..%g)", (double)x, (double)z,
                (double)sc.terrain.size_x, (double)sc.terrain.size_z);
        sy_atomic_abort(&af);
        scene_free(&sc);
        cli_free(&o);
        return _fail(&err);
    }
    wind_field *f = sc.wind;
    size_t group = wind_group_index(f, x, z, species);
    wind_pendulum_mode mode = wind_field_mode(f);
    double t0 = sy_time_now();
    fputs("tick,t,phase,speed_global,dir_x,dir_z,speed_local,angle,velocity\n", af.fp);
    /* Ten million ticks run for most of an hour: say how far it is. */
    cli_progress pr;
    cli_progress_begin(&pr, "wind", "ticks", t0);
    for (long t = 0; t < o.ticks; t++) {
        char line[160];
        if ((t & 255) == 0 && cli_progress_due(&pr, (uint64_t)t, (uint64_t)o.ticks, sy_time_now(), line, sizeof line))
            fprintf(stderr, "sylva: %s\n", line);
        wind_field_tick(f);
        const wind_gust *g = wind_field_gust(f);
        wind_local local = wind_cell_sample(f, x, z);
        wind_pendulum p = wind_field_pendulum(f, group);
        fprintf(af.fp, "%llu,%.4f,%s,%.4f,%.5f,%.5f,%.4f,%.6f,%.7f\n", (unsigned long long)g->tick,
                (double)g->tick / WIND_TICK_HZ, wind_phase_name(g->phase), (double)g->speed, (double)g->dir[0],
                (double)g->dir[1], (double)local.speed, (double)wind_pendulum_angle(&p, mode, local.dir),
                (double)wind_pendulum_velocity(&p, mode, local.dir));
    }
    sy_status st = sy_atomic_commit(&af, &err);
    if (st == SY_OK)
        printf("wrote %s (%ld ticks at %.1f,%.1f, %s pendulum, species %s, %zu groups, %.2f s)\n", o.csv, o.ticks,
               (double)x, (double)z, mode == WIND_PENDULUM_SEED ? "seed" : "smooth",
               o.species ? o.species : "default", wind_field_group_count(f), sy_time_now() - t0);
    scene_free(&sc);
    cli_free(&o);
    return st ? _fail(&err) : 0;
}
