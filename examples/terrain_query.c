/* terrain_query: a scene's ground and plants, asked without drawing.
 *
 *     terrain_query [scene.ini]
 *
 * Builds the terrain of the built-in default scene (or of the scene file
 * given), prints the height and normal of the ground at a few points,
 * places the plants and counts them by species. It checks what it prints
 * and exits 1 when an answer is not one the terrain allows (2 for a bad
 * scene file).
 */
#include <sylva/sylva.h>

#include <stdio.h>

static int fail(const char *what, const sy_error *err)
{
    fprintf(stderr, "terrain_query: %s: %s\n", what, err->msg);
    return err->status == SY_ERR_INPUT ? 2 : 1;
}

int main(int argc, char **argv)
{
    printf("sylva %s (headers %s)\n", sylva_version(), SYLVA_VERSION_STRING);

    /* The scene: the built-in default, or a file's settings over it. */
    sy_error err = {0};
    scene_config *cfg = NULL;
    if (scene_config_create(&cfg, &err)) return fail("scene", &err);
    if (argc > 1 && scene_config_load_file(cfg, argv[1], &err)) {
        scene_config_destroy(cfg);
        return fail(argv[1], &err);
    }
    scene sc;
    sy_status st = scene_build(cfg, &sc, &err);
    scene_config_destroy(cfg);
    if (st) return fail("building the scene", &err);

    /* The ground: heights in metres, anywhere (x east, z south, y up). */
    const terrain_heightfield *hf = &sc.terrain;
    printf("terrain: %.0f x %.0f m, %d x %d samples, heights %.1f .. %.1f m\n", hf->size_x, hf->size_z, hf->width,
           hf->height, hf->h_min, hf->h_max);
    int bad = 0;
    const float at[][2] = {{0.5f, 0.5f}, {0.1f, 0.1f}, {0.9f, 0.2f}, {0.3f, 0.8f}, {1.0f, 1.0f}};
    for (size_t k = 0; k < sizeof at / sizeof at[0]; k++) {
        float x = at[k][0] * hf->size_x, z = at[k][1] * hf->size_z, n[3];
        float y = terrain_height(hf, x, z);
        terrain_normal(hf, x, z, n);
        printf("  at x %7.1f z %7.1f: height %6.1f m, normal (%6.3f %6.3f %6.3f), slope %4.1f deg\n", x, z, y, n[0],
               n[1], n[2], terrain_slope_deg(hf, x, z));
        float len2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2]; /* a unit normal, facing up */
        if (!(y >= hf->h_min && y <= hf->h_max) || !(len2 > 0.998f && len2 < 1.002f) || !(n[1] > 0.0f)) {
            fprintf(stderr, "terrain_query: at x %.1f z %.1f: height or normal out of range\n", x, z);
            bad = 1;
        }
    }

    /* The plants: placed once by the scene's rules (0: on every core). */
    veg_place_stats stats;
    if (scene_place(&sc, 0, &stats, &err)) {
        scene_free(&sc);
        return fail("placing the plants", &err);
    }
    size_t count[SCENE_MAX_SPECIES] = {0}, total = veg_store_count(sc.store);
    for (size_t k = 0; k < total; k++) {
        veg_instance p;
        veg_store_get(sc.store, k, &p);
        if (p.species < 0 || p.species >= sc.species_count || !(p.pos[1] >= hf->h_min - 0.5f) ||
            !(p.pos[1] <= hf->h_max + 0.5f)) {
            fprintf(stderr, "terrain_query: plant %zu: species %d at height %.1f m\n", k, p.species, p.pos[1]);
            bad = 1;
            break;
        }
        count[p.species]++;
    }
    printf("plants: %zu stored\n", total);
    for (int s = 0; s < sc.species_count; s++) {
        if (sc.species[s]->kind == VEG_GROUND_COVER)
            printf("  %-12s ground cover, made around the camera when drawn\n", sc.species[s]->name);
        else
            printf("  %-12s %zu\n", sc.species[s]->name, count[s]);
    }
    if (total == 0 && argc < 2) { /* the default scene has woods */
        fprintf(stderr, "terrain_query: no plant placed\n");
        bad = 1;
    }
    scene_free(&sc);
    return bad;
}
