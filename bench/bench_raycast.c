/* Raycast benchmark: Embree grid vs triangle geometry for the terrain, and
 * batched packet rays vs a plain one-ray-at-a-time loop, in one run.
 * usage: bench_raycast [resolution] [rays] */
#include "terrain/terrain.h"

#include <stdio.h>
#include <stdlib.h>

static long rss_kb(void)
{
    FILE *f = fopen("/proc/self/statm", "r");
    long pages = 0, resident = 0;
    if (f) {
        if (fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
        fclose(f);
    }
    return resident * 4;
}

int main(int argc, char **argv)
{
    int res = argc > 1 ? atoi(argv[1]) : 2049;
    size_t n = argc > 2 ? (size_t)atol(argv[2]) : 4000000;
    sy_error e = {0};
    terrain_heightfield hf;
    terrain_desc d = {.resolution = res, .size_x_m = 4096};
    if (terrain_load(&d, &hf, &e)) {
        fprintf(stderr, "%s\n", e.msg);
        return 1;
    }
    float *xz = malloc(2 * n * sizeof(float)), *y = malloc(n * sizeof(float));
    sy_rng r;
    sy_rng_init(&r, 1, 1);
    /* Placement order: random points within 32 m tiles, tile after tile. */
    size_t tiles_x = (size_t)(hf.size_x / 32.0f), tiles = tiles_x * tiles_x, per = n / tiles + 1;
    for (size_t k = 0; k < n; k++) {
        size_t t = k / per;
        xz[2 * k] = ((float)(t % tiles_x) + sy_rng_float(&r)) * 32.0f;
        xz[2 * k + 1] = ((float)(t / tiles_x) + sy_rng_float(&r)) * 32.0f;
    }
    printf("terrain %dx%d, %zu downward rays in 32 m tiles, %d cores\n", res, res, n, sy_cpu_count());
    const char *names[2] = {"grid", "triangles"};
    for (int kind = 0; kind < 2; kind++) {
        long m0 = rss_kb();
        double t0 = sy_time_now();
        terrain_rt *rt;
        if (terrain_rt_create(&hf, (terrain_rt_geometry)kind, &rt, &e)) {
            fprintf(stderr, "%s\n", e.msg);
            return 1;
        }
        double build = sy_time_now() - t0;
        long mem = rss_kb() - m0;
        double t1 = sy_time_now();
        volatile float sink = 0;
        for (size_t k = 0; k < n; k++) sink += terrain_raycast_down1(rt, xz[2 * k], xz[2 * k + 1], NULL);
        double single = sy_time_now() - t1;
        double t2 = sy_time_now();
        terrain_raycast_down(rt, n, xz, y, NULL, NULL, 1);
        double packets1 = sy_time_now() - t2;
        double t3 = sy_time_now();
        terrain_raycast_down(rt, n, xz, y, NULL, NULL, 0);
        double packets = sy_time_now() - t3;
        printf("%-9s build %.3f s, +%ld MiB; rtcIntersect1 loop %.2f Mrays/s; batched 1 thread %.2f Mrays/s "
               "(%.2fx); batched all cores %.2f Mrays/s (%.2fx)\n",
               names[kind], build, mem / 1024, (double)n / single / 1e6, (double)n / packets1 / 1e6,
               single / packets1, (double)n / packets / 1e6, single / packets);
        terrain_rt_destroy(rt);
        (void)sink;
    }
    free(xz);
    free(y);
    terrain_free(&hf);
    return 0;
}
