/* scene: one scene file in, a terrain, its wind and its plant species out.
 *
 * What it does: reads scene settings from INI text (a file, the built-in
 * default scene, or `section.key=value` overrides), checks every value
 * against its allowed range, remembers where each value came from so errors
 * name the file and line (or the flag), and builds the scene's objects.
 * What it does not: draw, or parse the command line.
 * Depends on: core, terrain, vegetation, wind, inih.
 *
 * Relative paths in a scene file are relative to that file's folder; paths
 * given with --set are relative to the working directory.
 *
 * Threads: a config and a scene belong to one thread at a time while they
 * are built or changed; what a built scene holds then follows the rules of
 * its modules (terrain, wind, vegetation).
 */
#ifndef SYLVA_SCENE_H
#define SYLVA_SCENE_H

#include "core/core.h"
#include "terrain/terrain.h"
#include "vegetation/vegetation.h"
#include "wind/wind.h"

/* The built-in default scene, the same text as data/default.ini. */
extern const char scene_default_ini[];

typedef struct scene_config scene_config;

/* A config holding the built-in default scene. */
sy_status scene_config_create(scene_config **out, sy_error *err);
void scene_config_destroy(scene_config *cfg);

/* Replaces the settings with those of a scene file (keys it leaves out keep
 * their defaults; a file with [species.NAME] sections has only its own
 * species, whatever the file is called). */
sy_status scene_config_load_file(scene_config *cfg, const char *path, sy_error *err);
/* Applies INI text; `name` is used in messages and relative paths. */
sy_status scene_config_load_text(scene_config *cfg, const char *text, const char *name, sy_error *err);
/* Applies one `section.key=value`; `where` names its origin in messages
 * ("--set", "--terrain"). */
sy_status scene_config_set(scene_config *cfg, const char *assignment, const char *where,
                           sy_error *err);

/* The terrain settings, with paths resolved (its strings stay valid while
 * cfg is unchanged). Reading a config never changes it. */
terrain_desc scene_config_terrain(const scene_config *cfg);
/* Where building keeps what it makes from the settings alone (the
 * generated terrain) to take it again next time; NULL or "": nowhere (the
 * default). Not a scene setting: it is not written with the scene. */
sy_status scene_config_set_cache_dir(scene_config *cfg, const char *dir, sy_error *err);
/* The wind settings (no terrain heights: scene_build adds them), with one
 * pendulum per species written to `pendulums` (room for SCENE_MAX_SPECIES;
 * NULL: none), at which the descriptor points. */
wind_field_desc scene_config_wind(const scene_config *cfg, wind_pendulum_params *pendulums);
/* The value of section.key as text, or NULL when unset. */
const char *scene_config_get(const scene_config *cfg, const char *section, const char *key);
/* Where section.key was set ("file:line" or the flag), or "scene". */
const char *scene_config_where(const scene_config *cfg, const char *section, const char *key);

/* Writes every setting in force as a scene file that loads back to the
 * same scene (paths made absolute unless the file goes in the working
 * folder), through a temporary renamed into place; `comment` (or NULL)
 * heads it. */
sy_status scene_config_write(const scene_config *cfg, const char *path, const char *comment, sy_error *err);

/* Species are the [species.NAME] sections, in the order they first appear. */
int scene_config_species_count(const scene_config *cfg);
const char *scene_config_species_name(const scene_config *cfg, int index);
int scene_config_species_index(const scene_config *cfg, const char *name); /* -1: none */
wind_pendulum_params scene_config_species_pendulum(const scene_config *cfg, int index);
/* The species' descriptor; texture bindings are written to `bindings`
 * (up to max_bindings; NULL: none collected). Strings stay valid while cfg
 * is unchanged. */
sy_status scene_config_species_desc(const scene_config *cfg, int index, veg_species_desc *out,
                                    veg_texture_binding *bindings, int max_bindings, sy_error *err);

/* Builds one species of the config; errors name the line of its model. */
sy_status scene_species_create(const scene_config *cfg, int index, veg_species **out, sy_error *err);

/* The most [species.NAME] sections a scene may hold: placement's limit. */
#define SCENE_MAX_SPECIES 64

/* ---- obstacles -------------------------------------------------------------
 * Rocks, buildings, walls: meshes that keep plants off (and from under)
 * them, or carry plants on them (a roof garden, moss on a boulder). One
 * [obstacle.NAME] section each (NAME as for species), in any number up to
 * SCENE_MAX_OBSTACLES:
 *   model = builtin:box, or a model file (.obj .gltf .glb .fbx .3ds .x ...),
 *           relative to the scene file. builtin:box is the unit cube
 *           x, z in -0.5..0.5, y in 0..1: its origin is the middle of its
 *           floor, and scale gives its size in metres. A model keeps the
 *           origin it has in its file, in metres (FBX units converted).
 *   up_axis = auto | y | z: the model's up axis (auto: from the file)
 *   position = x, y, z in metres, x and z on the terrain; y = auto stands
 *           the mesh's lowest point on the ground at (x, z) (the ground as
 *           placement sees it; on a slope the uphill side sinks into it)
 *   yaw_deg = -360..360, a turn about +y as plants' yaw turns them
 *           (counter-clockwise seen from above); default 0
 *   scale = one factor, or three (x, y, z), each 0.001..1e6; default 1
 *   mode = blocks (default: nothing grows on or under it) | carries
 *           (plants grow on it where their rules allow; a species with
 *           on_obstacles = no still keeps off)
 * Each is scaled, then turned, then moved. model and position are needed.
 * A model may have at most SCENE_MAX_OBSTACLE_TRIANGLES triangles and all
 * obstacles together SCENE_MAX_OBSTACLE_TRIANGLES_TOTAL (a model used
 * twice counts twice); more is an input error, not an attempt.
 * scene_build loads them, puts them in place and adds them to the scene's
 * raycast scene (s->rt, made there when the scene has any), so placement,
 * ground cover and terrain_raycast all see them. They are not drawn: a
 * program that shows them draws them itself, from the same files. */
#define SCENE_MAX_OBSTACLES 1024
#define SCENE_MAX_OBSTACLE_TRIANGLES 1000000
#define SCENE_MAX_OBSTACLE_TRIANGLES_TOTAL 4000000

typedef struct scene_obstacle {
    char name[65];          /* the NAME of [obstacle.NAME] */
    int flags;              /* TERRAIN_OBSTACLE_BLOCKS or TERRAIN_OBSTACLE_CARRIES */
    float bounds_min[3];    /* the world-space box of its triangles, as placed */
    float bounds_max[3];
    uint32_t geom;          /* its geometry id in the scene's rt */
    size_t triangles;
    uint64_t fingerprint;   /* of its placed triangles and mode: part of scene_fingerprint */
} scene_obstacle;

typedef struct scene {
    terrain_heightfield terrain;
    terrain_chunks chunks;
    wind_field *wind; /* one pendulum group per species per cell */
    veg_species **species; /* in scene order */
    veg_rules *rules;      /* one per species, defaults by kind filled */
    sy_image *masks;       /* one per species (empty when it has none) */
    int species_count;
    uint64_t seed;         /* scene.seed */
    float cell_m, tile_m;  /* scene.cell_m, scene.tile_m */
    float lod_scale;       /* scene.lod_scale, the plant LOD distances' factor; 0: unset */
    float terrain_error_px; /* scene.terrain_error_px, the ground's LOD error in pixels; 0: unset */
    float visibility_m;    /* scene.visibility_m, where the haze closes; 0: unset */
    terrain_rt *rt;        /* with obstacles: made by scene_build; else by scene_place */
    veg_store *store;      /* stored plants: scene_place or scene_load_instances */
    veg_ground_cache *ground; /* ground cover around the eye, made with the store */
    scene_obstacle *obstacles; /* in scene order; in rt from scene_build on */
    int obstacle_count;
    char *cache_dir;       /* the config's (scene_config_set_cache_dir): scene_place keeps its plants there */
} scene;

/* The whole scene in one call: the settings of the scene file at `path`
 * (NULL: the built-in default scene) with `sets` ("section.key=value")
 * applied over them, built, and its plants placed. Free with scene_free.
 * Errors name the file and line, or the set, of the value at fault. */
sy_status scene_open(const char *path, const char *const *sets, int set_count, scene *out, sy_error *err);

/* Terrain, chunks, wind, species (with their rules and masks) and the
 * obstacles, added to s->rt; plants are placed separately.
 * A species' altitude_min_m / altitude_max_m is metres, or a share of the
 * terrain's height range, "P%" with P in 0..100: h_min + P/100 * (h_max -
 * h_min) of the samples of the terrain loaded here, so one scene file fits
 * terrains of any relief. Shares and metres may be mixed; s->rules holds
 * metres. A minimum above its maximum once resolved is an input error that
 * names both settings. */
sy_status scene_build(const scene_config *cfg, scene *out, sy_error *err);
void scene_free(scene *s);
/* Places the stored plants (trees, shrubs) into s->store, and makes the
 * ground cover's cache (s->ground) for them. With a cache folder the
 * plants are kept there as an instance file, by everything placement
 * reads (terrain, obstacles, species, rules and masks, seeds, the code),
 * and taken from there the next time (stats->cached set; no stage ran). */
sy_status scene_place(scene *s, int threads, veg_place_stats *stats, sy_error *err);
/* The placement descriptor of the scene (ground cover is made from it). */
veg_place_desc scene_place_desc(const scene *s);
/* Loads stored plants from a .svi or .csv file instead of placing them
 * (and makes s->ground likewise). */
sy_status scene_load_instances(scene *s, const char *path, sy_error *err);
/* What a .svi file must match: the terrain, the species' names and the
 * obstacles (a scene without obstacles has the fingerprint it had before
 * there were any). */
uint64_t scene_fingerprint(const scene *s);

#endif
