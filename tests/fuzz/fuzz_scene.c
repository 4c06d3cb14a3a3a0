/* Scene settings read from text, then everything that is derived from
 * them without building the scene: the terrain, wind and species
 * descriptors, and where each setting came from. Built twice: as a scene
 * file, and (FUZZ_SET) as one `section.key=value` per line, as --set
 * gives them. */
#include "fuzz.h"
#include "scene/scene.h"

#include <stdlib.h>
#include <string.h>

static void _derive(const scene_config *cfg)
{
    terrain_desc td = scene_config_terrain(cfg);
    td = terrain_desc_defaults(&td);
    static wind_pendulum_params pendulums[SCENE_MAX_SPECIES];
    wind_field_desc wd = scene_config_wind(cfg, pendulums);
    /* The wind as the scene would make it, over flat ground of the
     * terrain's size: sizes that follow from the settings are bounded. */
    wd.size_x_m = td.size_x_m > 0.0f ? td.size_x_m : 2048.0f;
    wd.size_z_m = td.size_z_m > 0.0f ? td.size_z_m : wd.size_x_m;
    wind_field *wind = NULL;
    sy_error werr = {0};
    sy_status wst = wind_field_create(&wd, &wind, &werr);
    fuzz_check_error(wst, &werr);
    if (!wst) {
        wind_field_run(wind, 2);
        wind_field_destroy(wind);
    }
    volatile float sink = td.size_x_m;
    for (int k = 0; k < scene_config_species_count(cfg); k++) {
        veg_species_desc sd;
        veg_texture_binding bindings[8];
        sy_error err = {0};
        sy_status st = scene_config_species_desc(cfg, k, &sd, bindings, 8, &err);
        fuzz_check_error(st, &err);
        const char *name = scene_config_species_name(cfg, k);
        if (!name || scene_config_species_index(cfg, name) != k) abort();
        wind_pendulum_params p = scene_config_species_pendulum(cfg, k);
        sink += p.length + (st ? 0.0f : sd.upper_weight);
        (void)scene_config_where(cfg, name, "height");
    }
    (void)sink;
    (void)scene_config_get(cfg, "terrain", "source");
    (void)scene_config_where(cfg, "terrain", "source");
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (!text) return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    scene_config *cfg = NULL;
    sy_error err = {0};
    sy_status st = scene_config_create(&cfg, &err);
    if (st) abort(); /* the built-in scene must always load */
#ifdef FUZZ_SET
    for (char *line = text, *next; line; line = next) {
        next = strchr(line, '\n');
        if (next) *next++ = '\0';
        sy_error e = {0};
        fuzz_check_error(scene_config_set(cfg, line, "--set", &e), &e);
    }
#else
    st = scene_config_load_text(cfg, text, "fuzz.ini", &err);
    fuzz_check_error(st, &err);
#endif
    _derive(cfg);
    scene_config_destroy(cfg);
    free(text);
    return 0;
}
