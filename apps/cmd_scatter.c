#include "cli.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* sylva scatter: place the scene's plants, report each stage, write them
 * as CSV or .svi, and draw a map of them. */

static int _fail(const sy_error *err)
{
    fprintf(stderr, "sylva: %s\n", err->msg);
    return (int)err->status;
}

/* Species colours on the map: saturated hues far from the terrain's
 * pale greens and browns, one per species. */
static void _species_color(const veg_species *sp, int index, unsigned char out[3])
{
    static const unsigned char palette[8][3] = {{16, 92, 48},  {230, 60, 30},  {40, 80, 220}, {240, 180, 0},
                                                {150, 40, 170}, {0, 170, 200}, {120, 60, 20}, {255, 110, 180}};
    (void)sp;
    memcpy(out, palette[index % 8], 3);
}

/* The legend at the top left: each species' colour, name and count. */
static void _legend(sy_image *img, const scene *sc)
{
    size_t count[SCENE_MAX_SPECIES];
    cli_species_counts(sc, count);
    float scale = fmaxf(1.0f, (float)img->width / 512.0f), line = 14.0f * scale, pad = 6.0f * scale, wmax = 0.0f;
    char text[SCENE_MAX_SPECIES][160];
    int n = 0;
    for (int k = 0; k < sc->species_count && k < SCENE_MAX_SPECIES; k++) {
        if (sc->species[k]->kind == VEG_GROUND_COVER) continue;
        snprintf(text[k], sizeof text[k], "%s  %zu", sc->species[k]->name, count[k]);
        wmax = fmaxf(wmax, sy_text_width(text[k], scale));
        n++;
    }
    if (!n) return;
    static const unsigned char white[3] = {255, 255, 255}, ink[3] = {20, 20, 20};
    float box = 9.0f * scale, x0 = pad, y0 = pad;
    sy_image_fill(img, x0, y0, x0 + 3 * pad + box + wmax, y0 + 2 * pad + line * (float)n - (line - box), white, 0.85f);
    float y = y0 + pad;
    for (int k = 0; k < sc->species_count && k < SCENE_MAX_SPECIES; k++) {
        if (sc->species[k]->kind == VEG_GROUND_COVER) continue;
        unsigned char col[3];
        _species_color(sc->species[k], k, col);
        sy_image_fill(img, x0 + pad, y, x0 + pad + box, y + box, col, 1.0f);
        sy_image_text(img, x0 + 2 * pad + box, y + 1.0f * scale, scale, text[k], ink);
        y += line;
    }
}

/* Shaded terrain seen from above, every stored plant a dot of its crown's
 * size in its species' colour. */
static sy_status _map(const scene *sc, const char *path, int width, sy_error *err)
{
    const terrain_heightfield *hf = &sc->terrain;
    int w = width, h = (int)lrintf((float)width * hf->size_z / hf->size_x);
    h = h < 1 ? 1 : (h > 16384 ? 16384 : h);
    sy_image img;
    sy_status st = sy_image_alloc(&img, w, h, 3, 8, err);
    if (st) return st;
    unsigned char *px = img.pixels;
    float mpp = hf->size_x / (float)w, relief = fmaxf(hf->h_max - hf->h_min, 1.0f);
    const float light[3] = {-0.5f, 0.7f, -0.5f};
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            float wx = ((float)x + 0.5f) * mpp, wz = ((float)y + 0.5f) * hf->size_z / (float)h, n[3];
            terrain_normal(hf, wx, wz, n);
            float shade = 0.55f + 0.45f * fmaxf(0.0f, n[0] * light[0] + n[1] * light[1] + n[2] * light[2]);
            float t = (terrain_height(hf, wx, wz) - hf->h_min) / relief;
            float base[3] = {0.62f + 0.25f * t, 0.66f + 0.12f * t, 0.50f + 0.3f * t};
            unsigned char *p = px + 3 * ((size_t)y * (size_t)w + (size_t)x);
            for (int a = 0; a < 3; a++) p[a] = (unsigned char)fminf(255.0f, 255.0f * base[a] * shade);
        }
    const veg_store *s = sc->store;
    /* Shrubs first, trees over them. */
    for (int pass = 0; pass < 2; pass++)
        for (size_t k = 0; s && k < veg_store_count(s); k++) {
            veg_instance v;
            veg_store_get(s, k, &v);
            const veg_species *sp = sc->species[v.species];
            if ((sp->kind == VEG_TREE) != (pass == 1)) continue;
            unsigned char col[3];
            _species_color(sp, v.species, col);
            float cx = v.pos[0] / mpp, cy = v.pos[2] / (hf->size_z / (float)h);
            float r = fmaxf(0.6f, sp->crown_radius * v.scale / mpp * 0.8f);
            int x0 = (int)floorf(cx - r - 1), x1 = (int)ceilf(cx + r + 1);
            int y0 = (int)floorf(cy - r - 1), y1 = (int)ceilf(cy + r + 1);
            for (int y = y0; y <= y1; y++)
                for (int x = x0; x <= x1; x++) {
                    if (x < 0 || y < 0 || x >= w || y >= h) continue;
                    float d = sqrtf(((float)x + 0.5f - cx) * ((float)x + 0.5f - cx) + ((float)y + 0.5f - cy) * ((float)y + 0.5f - cy));
                    float a = fminf(1.0f, fmaxf(0.0f, r - d + 0.5f)) * 0.9f;
                    if (a <= 0.0f) continue;
                    unsigned char *p = px + 3 * ((size_t)y * (size_t)w + (size_t)x);
                    for (int c = 0; c < 3; c++) p[c] = (unsigned char)((float)p[c] * (1 - a) + (float)col[c] * a);
                }
        }
    _legend(&img, sc);
    st = sy_image_write_png(path, &img, err);
    sy_image_free(&img);
    return st;
}

/* Per species, the share of the terrain's samples its altitude and slope
 * rules allow (masks, clusters and obstacles aside): rules fitted to
 * another terrain's heights show here as a species with nowhere to grow. */
static sy_status _rule_shares(const scene *sc, sy_error *err)
{
    const terrain_heightfield *hf = &sc->terrain;
    size_t n = (size_t)hf->width * (size_t)hf->height;
    if (sc->species_count == 0 || n == 0) return SY_OK;
    float *slope = sy_malloc(n * sizeof *slope);
    if (!slope) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    float dx = hf->width > 1 ? hf->size_x / (float)(hf->width - 1) : 0.0f;
    float dz = hf->height > 1 ? hf->size_z / (float)(hf->height - 1) : 0.0f;
    for (int j = 0; j < hf->height; j++)
        for (int i = 0; i < hf->width; i++)
            slope[(size_t)j * (size_t)hf->width + (size_t)i] = terrain_slope_deg(hf, (float)i * dx, (float)j * dz);
    for (int k = 0; k < sc->species_count; k++) {
        const veg_rules *r = &sc->rules[k];
        size_t ok = 0;
        for (size_t s = 0; s < n; s++)
            ok += hf->h[s] >= r->altitude_min_m && hf->h[s] <= r->altitude_max_m && slope[s] >= r->slope_min_deg &&
                  slope[s] <= r->slope_max_deg;
        double share = 100.0 * (double)ok / (double)n;
        char alt[64], slo[64];
        if (r->altitude_min_m <= -1e8f && r->altitude_max_m >= 1e8f) snprintf(alt, sizeof alt, "any");
        else if (r->altitude_min_m <= -1e8f) snprintf(alt, sizeof alt, "<= %.0f m", (double)r->altitude_max_m);
        else if (r->altitude_max_m >= 1e8f) snprintf(alt, sizeof alt, ">= %.0f m", (double)r->altitude_min_m);
        else snprintf(alt, sizeof alt, "%.0f..%.0f m", (double)r->altitude_min_m, (double)r->altitude_max_m);
        if (r->slope_min_deg > 0.0f) snprintf(slo, sizeof slo, "%g..%g deg", (double)r->slope_min_deg, (double)r->slope_max_deg);
        else snprintf(slo, sizeof slo, "<= %g deg", (double)r->slope_max_deg);
        const char *name = sc->species[k]->name;
        printf("  %-12s rules allow %.1f%% of the terrain (altitude %s, slope %s)\n", name, share, alt, slo);
        if (share < 2.0)
            fprintf(stderr, "sylva: warning: species %s: its rules leave it %.1f%% of the terrain (altitude %s, slope %s)\n",
                    name, share, alt, slo);
    }
    sy_free(slope);
    return SY_OK;
}

/* A path that cannot be written fails before minutes of work. */
static sy_status _claim(const char *path, sy_error *err)
{
    sy_atomic_file af;
    sy_status st = sy_atomic_open(&af, path, err);
    if (st == SY_OK) sy_atomic_abort(&af);
    return st;
}

int cmd_scatter(int argc, char **argv, int first)
{
    sy_error err = {0};
    cli_options o;
    if (cli_parse(argc, argv, first, "scatter", CLI_SCENE | CLI_SCATTER | CLI_INSTANCES | CLI_SIZE, &o, &err))
        return _fail(&err);
    if (!o.out && !o.map) {
        sy_fail(&err, SY_ERR_INPUT, "scatter: needs --out F.csv|F.svi and/or --map F.png");
        cli_free(&o);
        return _fail(&err);
    }
    if ((o.out && _claim(o.out, &err)) || (o.map && _claim(o.map, &err))) {
        cli_free(&o);
        return _fail(&err);
    }
    double t0 = sy_time_now();
    scene sc;
    if (scene_build(o.config, &sc, &err)) {
        cli_free(&o);
        return _fail(&err);
    }
    double t1 = sy_time_now();
    printf("scene: terrain %dx%d over %.0fx%.0f m, %d species (%.2f s)\n", sc.terrain.width, sc.terrain.height,
           (double)sc.terrain.size_x, (double)sc.terrain.size_z, sc.species_count, t1 - t0);
    printf("terrain heights %.1f..%.1f m\n", (double)sc.terrain.h_min, (double)sc.terrain.h_max);
    sy_status st = _rule_shares(&sc, &err);
    if (st) {
        scene_free(&sc);
        cli_free(&o);
        return _fail(&err);
    }
    if (o.instances) {
        st = scene_load_instances(&sc, o.instances, &err);
        if (st == SY_OK) {
            printf("loaded %zu plants from %s (%.2f s)\n", veg_store_count(sc.store), o.instances, sy_time_now() - t1);
            cli_off_ground(&sc, o.instances);
        }
    } else {
        veg_place_stats ps;
        double tr = sy_time_now();
        st = scene_place(&sc, 0, &ps, &err);
        double rt_s = sy_time_now() - tr - (ps.t_candidates + ps.t_raycast + ps.t_rules + ps.t_spacing + ps.t_store);
        if (st == SY_OK && ps.cached)
            printf("placement: %zu plants from the cache, as placed before (%.3f s; --no-cache places them again)\n",
                   ps.placed, sy_time_now() - tr);
        else if (st == SY_OK) {
            printf("placement on %d cores: %zu candidates, %zu rays -> %zu plants\n", sy_cpu_count(), ps.candidates, ps.rays,
                   ps.placed);
            printf("  embree scene %.3f s, candidates %.3f s, raycasts %.3f s (%.1f Mrays/s), rules %.3f s, "
                   "spacing %.3f s, store %.3f s; total %.3f s\n",
                   rt_s, ps.t_candidates, ps.t_raycast, (double)ps.rays / (ps.t_raycast > 0 ? ps.t_raycast : 1e-9) / 1e6,
                   ps.t_rules, ps.t_spacing, ps.t_store, sy_time_now() - tr);
        }
        if (st == SY_OK) {
            for (int k = 0; k < sc.species_count; k++) {
                const veg_species *sp = sc.species[k];
                unsigned char col[3];
                _species_color(sp, k, col);
                double area_ha = (double)sc.terrain.size_x * sc.terrain.size_z / 10000.0;
                if (sp->kind == VEG_GROUND_COVER)
                    printf("  %-12s ground cover: made per cell around the camera (%.0f per ha)\n", sp->name,
                           (double)sc.rules[k].density_per_ha);
                else
                    printf("  %-12s %9zu plants (%.1f per ha over the whole terrain, %.0f where the rules allow); "
                           "map colour #%02x%02x%02x\n",
                           sp->name, ps.placed_per_species[k], (double)ps.placed_per_species[k] / area_ha,
                           (double)sc.rules[k].density_per_ha, col[0], col[1], col[2]);
            }
        }
    }
    if (st == SY_OK && veg_store_count(sc.store))
        printf("store: %zu plants in %dx%d cells of %.0f m, %.1f bytes per plant (%.1f with the cell tables)\n",
               veg_store_count(sc.store), veg_store_cells_x(sc.store), veg_store_cells_z(sc.store),
               (double)veg_store_cell_size(sc.store), 16.0,
               (double)veg_store_bytes(sc.store) / (double)veg_store_count(sc.store));
    if (st == SY_OK && o.out) {
        char ext[8];
        sy_path_ext(o.out, ext, sizeof ext);
        double tw = sy_time_now();
        st = strcmp(ext, "svi") == 0 ? veg_store_write_svi(sc.store, scene_fingerprint(&sc), o.out, &err)
                                     : veg_store_write_csv(sc.store, o.out, &err);
        if (st == SY_OK) printf("wrote %s (%.2f s)\n", o.out, sy_time_now() - tw);
    }
    if (st == SY_OK && o.map) {
        int width = o.width != 1280 ? o.width : 1024; /* --width sets the map's size */
        st = _map(&sc, o.map, width, &err);
        if (st == SY_OK) printf("wrote %s (%d px wide)\n", o.map, width);
    }
    scene_free(&sc);
    cli_free(&o);
    return st ? _fail(&err) : 0;
}
