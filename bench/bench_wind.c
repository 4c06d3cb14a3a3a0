/* Wind benchmark: stepping the field and its pendulum groups for a 4 km x
 * 4 km terrain with 4 species, against stepping one seed pendulum per plant
 * for a million plants, in one run on one core.
 * usage: bench_wind [ticks] [instances] */
#include "wind/wind.h"

#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
    int ticks = argc > 1 ? atoi(argv[1]) : 600;
    size_t instances = argc > 2 ? (size_t)atol(argv[2]) : 1000000;
    const wind_pendulum_params species[4] = {{300, 0.985f}, {120, 0.97f}, {60, 0.95f}, {20, 0.9f}};
    double best_group[2] = {1e9, 1e9};
    size_t groups = 0;
    for (int mode = 0; mode < 2; mode++) {
        wind_field_desc d = {.gust = {.seed = 1}, .size_x_m = 4096, .size_z_m = 4096, .species = species,
                             .species_count = 4, .pendulum = (wind_pendulum_mode)mode};
        wind_field *f;
        sy_error e = {0};
        if (wind_field_create(&d, &f, &e)) {
            fprintf(stderr, "%s\n", e.msg);
            return 1;
        }
        groups = wind_field_group_count(f);
        for (int rep = 0; rep < 3; rep++) {
            double t0 = sy_time_now();
            for (int t = 0; t < ticks; t++) wind_field_tick(f);
            double per = (sy_time_now() - t0) / ticks;
            best_group[mode] = per < best_group[mode] ? per : best_group[mode];
        }
        wind_field_destroy(f);
    }
    double t_groups_frame = 0;
    {
        wind_field_desc d = {.gust = {.seed = 1}, .size_x_m = 4096, .size_z_m = 4096, .species = species,
                             .species_count = 4};
        wind_field *f;
        sy_error e = {0};
        wind_field_create(&d, &f, &e);
        double t0 = sy_time_now();
        for (int k = 0; k < 100; k++) {
            wind_field_run(f, 1);
            wind_field_groups(f);
        }
        t_groups_frame = (sy_time_now() - t0) / 100 - best_group[0];
        wind_field_destroy(f);
    }

    /* One pendulum per plant: each plant reads its own cell's wind. */
    wind_field_desc d = {.gust = {.seed = 1}, .size_x_m = 4096, .size_z_m = 4096};
    wind_field *f;
    sy_error e = {0};
    wind_field_create(&d, &f, &e);
    wind_pendulum *p = calloc(instances, sizeof *p);
    float *x = malloc(instances * sizeof(float)), *z = malloc(instances * sizeof(float));
    sy_rng r;
    sy_rng_init(&r, 2, 2);
    for (size_t k = 0; k < instances; k++) x[k] = sy_rng_range(&r, 0, 4096), z[k] = sy_rng_range(&r, 0, 4096);
    int per_ticks = ticks / 10 > 5 ? ticks / 10 : 5;
    double best_inst = 1e9;
    for (int rep = 0; rep < 3; rep++) {
        double t0 = sy_time_now();
        for (int t = 0; t < per_ticks; t++) {
            wind_field_tick(f);
            for (size_t k = 0; k < instances; k++)
                wind_pendulum_step_seed(&p[k], &species[k & 3], wind_cell_sample(f, x[k], z[k]).speed);
        }
        double per = (sy_time_now() - t0) / per_ticks;
        best_inst = per < best_inst ? per : best_inst;
    }
    printf("wind field 4096 x 4096 m, 32 m cells, 4 species: %zu groups, 1 core\n", groups);
    printf("grouped, smooth pendulums (default): %.3f ms per tick (%.0f ticks/s)\n", best_group[0] * 1e3,
           1.0 / best_group[0]);
    printf("grouped, seed pendulums:             %.3f ms per tick\n", best_group[1] * 1e3);
    printf("renderer's group array, per frame:   %.3f ms\n", t_groups_frame * 1e3);
    printf("%zu individual seed pendulums:   %.3f ms per tick\n", instances, best_inst * 1e3);
    printf("grouped is %.0fx cheaper than per-instance (smooth groups), %.0fx (seed groups)\n",
           best_inst / best_group[0], best_inst / best_group[1]);
    free(p);
    free(x);
    free(z);
    wind_field_destroy(f);
    return 0;
}
