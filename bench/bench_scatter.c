/* Placement benchmark: about a million stored trees and shrubs on a
 * 4 km x 4 km terrain, ground cover per cell on one core, and Embree ray
 * rates of the batched call against a plain one-ray loop, in one run.
 * usage: bench_scatter [plants_per_ha] */
#include "vegetation/vegetation.h"

#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
    float per_ha = argc > 1 ? (float)atof(argv[1]) : 650.0f;
    sy_error e = {0};
    terrain_heightfield hf;
    double t0 = sy_time_now();
    if (terrain_load(&(terrain_desc){.size_x_m = 4096, .resolution = 2049, .seed = 1}, &hf, &e)) {
        fprintf(stderr, "%s\n", e.msg);
        return 1;
    }
    terrain_rt *rt;
    double t1 = sy_time_now();
    terrain_rt_create(&hf, TERRAIN_RT_GRID, &rt, &e);
    double t2 = sy_time_now();
    const char *models[4] = {"builtin:pine", "builtin:broadleaf", "builtin:shrub", "builtin:grass"};
    const char *names[4] = {"pine", "broadleaf", "shrub", "grass"};
    veg_species *sp[4];
    veg_rules rules[4];
    float share[3] = {0.3f, 0.25f, 0.45f}, spacing[3] = {2.5f, 3.0f, 1.2f};
    for (int k = 0; k < 4; k++) {
        veg_species_create(&(veg_species_desc){.name = names[k], .model = models[k], .seed = 1, .variants = 2}, &sp[k], &e);
        rules[k] = veg_rules_defaults(NULL, sp[k]->kind);
        if (k < 3) {
            rules[k].density_per_ha = per_ha * share[k];
            rules[k].min_spacing_m = spacing[k];
            rules[k].slope_max_deg = 60.0f;
        }
    }
    printf("terrain 2049x2049 over 4096x4096 m (%.2f s), Embree grid scene %.2f s, %d cores\n", t1 - t0, t2 - t1,
           sy_cpu_count());
    for (int threads = 2; threads >= 1; threads--) {
        veg_place_desc d = {&hf, rt, (const veg_species *const *)sp, rules, 3, 7, 64, 64, threads};
        veg_store *s;
        veg_place_stats ps;
        double a = sy_time_now();
        if (veg_place(&d, &s, &ps, &e)) {
            fprintf(stderr, "%s\n", e.msg);
            return 1;
        }
        double b = sy_time_now();
        printf("%d thread%s: %zu plants in %.2f s (candidates %.2f, raycasts %.2f = %.1f Mrays/s, rules %.2f, spacing %.2f, "
               "store %.2f); %.1f bytes per plant\n",
               threads, threads > 1 ? "s" : "", ps.placed, b - a, ps.t_candidates, ps.t_raycast,
               (double)ps.rays / ps.t_raycast / 1e6, ps.t_rules, ps.t_spacing, ps.t_store,
               (double)veg_store_bytes(s) / (double)ps.placed);
        if (threads == 1) {
            /* Ground cover: 64 m cells around the middle, one core. */
            veg_place_desc g = {&hf, rt, (const veg_species *const *)sp, rules, 4, 7, 64, 64, 1};
            size_t bound = veg_ground_bound(&g, 3, 64), total = 0;
            veg_instance *buf = malloc(bound * sizeof *buf);
            double c = sy_time_now();
            int cells = 0;
            for (int cz = 28; cz < 36; cz++)
                for (int cx = 28; cx < 36; cx++, cells++) {
                    size_t n = 0;
                    if (veg_ground_cell(&g, 3, s, 64, cx, cz, buf, bound, &n, &e)) {
                        fprintf(stderr, "bench_scatter: %s\n", e.msg);
                        return 1;
                    }
                    total += n;
                }
            double dt = sy_time_now() - c;
            printf("ground cover: %zu clumps in %d cells of 64 m in %.3f s on 1 core: %.2f M clumps/s, %.2f ms a cell\n",
                   total, cells, dt, (double)total / dt / 1e6, dt / cells * 1e3);
            free(buf);
        }
        veg_store_destroy(s);
    }
    /* Rays: the batched call against a plain loop of single rays. */
    size_t n = 2000000;
    float *xz = malloc(2 * n * sizeof(float)), *y = malloc(n * sizeof(float));
    sy_rng r;
    sy_rng_init(&r, 1, 1);
    for (size_t k = 0; k < n; k++) {
        size_t t = k / 4000;
        xz[2 * k] = ((float)(t % 64) + sy_rng_float(&r)) * 64.0f, xz[2 * k + 1] = ((float)(t / 64) + sy_rng_float(&r)) * 64.0f;
    }
    double a = sy_time_now();
    volatile float sink = 0;
    for (size_t k = 0; k < n; k++) sink += terrain_raycast_down1(rt, xz[2 * k], xz[2 * k + 1], NULL);
    double b = sy_time_now();
    terrain_raycast_down(rt, n, xz, y, NULL, NULL, 0);
    double c = sy_time_now();
    printf("rays: plain rtcIntersect1 loop %.2f Mrays/s; batched on all cores %.2f Mrays/s (%.2fx)\n", (double)n / (b - a) / 1e6,
           (double)n / (c - b) / 1e6, (b - a) / (c - b));
    (void)sink;
    free(xz), free(y);
    for (int k = 0; k < 4; k++) veg_species_destroy(sp[k]);
    terrain_rt_destroy(rt);
    terrain_free(&hf);
    return 0;
}
