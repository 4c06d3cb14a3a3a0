/* vegetation: what plant instances share — species.
 *
 * What it does: builds species from a descriptor: built-in procedural
 * plants (builtin:pine, builtin:broadleaf, builtin:shrub, builtin:grass,
 * seeded, with variants so a forest is not a field of clones) or a model
 * imported through assimp (OBJ+MTL, glTF/GLB, FBX, 3DS, DirectX .x); their
 * materials and textures (generated ones too, with mipmaps that keep alpha
 * coverage); per-vertex blend weights for wind (the seed's height rule, a
 * horizontal distance term, a fast flutter weight, or a vertex colour
 * channel); and levels of detail (LOD1 reduced with meshoptimizer, leaf
 * cards thinned with area compensation; the impostor's bounds and views).
 * Through the same import, the bare triangles of a model for obstacles.
 * What it does not: draw (render/ uploads these arrays) or place plants.
 * Depends on: core, terrain (placement), meshoptimizer, assimp. Pendulum
 * parameters are plain numbers here; scene/ hands them to wind/.
 *
 * Plant space: metres, y up, the base of the trunk at the origin.
 *
 * Threads: species are only read once made, and any number of threads and
 * worlds may share them. A store takes many readers at once (get, the
 * queries, veg_select with a selection each) or one writer alone (add,
 * finish, remove). A ground cache makes cells as they are gathered: one
 * thread at a time. veg_place runs on threads of its own.
 */
#ifndef SYLVA_VEGETATION_H
#define SYLVA_VEGETATION_H

#include "core/core.h"
#include "terrain/terrain.h"

/* ---- meshes ------------------------------------------------------------- */

typedef struct veg_vertex {
    float pos[3];
    float normal[3];
    float uv[2];     /* v = 0 is the top row of the texture image */
    float weight;    /* main blend weight: 1 unaffected by wind .. upper_weight */
    float flutter;   /* 0..1: how much the fast branch and leaf flutter moves it */
    float phase;     /* 0..1: flutter phase, constant along a branch */
    float ao;        /* 0..1: ambient light reaching it (1 open, less inside a crown) */
    unsigned char color[4]; /* a model's vertex colour (display RGBA), used where its material says so */
} veg_vertex;

typedef struct veg_submesh {
    uint32_t first_index;
    uint32_t index_count;
    int material;
} veg_submesh;

typedef struct veg_mesh {
    veg_vertex *vertices;
    size_t vertex_count;
    uint32_t *indices;   /* triangles, counter-clockwise from the front */
    size_t index_count;
    veg_submesh *submeshes; /* one per material, in material order */
    int submesh_count;
} veg_mesh;

size_t veg_mesh_triangles(const veg_mesh *m);
/* Hashes of what a plant's looks follow from, continuing from h (cache
 * keys of what is made from them): a mesh's vertices, indices and
 * submeshes; materials' flags, colours and textures' level-0 pixels. */
uint64_t veg_mesh_hash(const veg_mesh *m, uint64_t h);

/* ---- materials ------------------------------------------------------------ */

/* An RGBA8 texture with its whole mip chain, level 0 first. */
typedef struct veg_texture {
    int width, height, levels;
    unsigned char *pixels;  /* all levels, back to back */
    size_t offset[16];      /* byte offset of each level */
} veg_texture;

typedef struct veg_material {
    char name[64];
    veg_texture texture;
    float color[3];   /* multiplies the texture (an imported diffuse colour) */
    int alpha_cutout; /* leaves, needles, grass: alpha-tested at 0.5 */
    int two_sided;    /* its back faces can show: never culled. 0 only where the mesh is known to be
                         closed and wound outward (the built-in bark); LOD0 of such a material is
                         drawn with its back faces culled */
    int foliage;      /* made of cards: LOD1 thins them instead of simplifying */
    int vertex_colors; /* its albedo is also multiplied by each vertex's colour */
} veg_material;

/* Builds the mip chain of an RGBA8 image. With alpha_cutout, each level's
 * alpha is scaled so the share of texels passing the 0.5 test stays that of
 * level 0: leaves do not melt away in the distance. */
sy_status veg_texture_from_image(const sy_image *rgba, int alpha_cutout, veg_texture *out, sy_error *err);
void veg_texture_free(veg_texture *t);
uint64_t veg_materials_hash(const veg_material *m, int count, uint64_t h);
/* Share of texels of a level with alpha >= 128. */
float veg_texture_coverage(const veg_texture *t, int level);

/* ---- species ---------------------------------------------------------------- */

typedef enum veg_kind {
    VEG_TREE = 0,
    VEG_SHRUB = 1,
    VEG_GROUND_COVER = 2 /* generated around the camera, never stored */
} veg_kind;

typedef struct veg_texture_binding {
    const char *material; /* a material's name in the model */
    const char *path;     /* an image file */
} veg_texture_binding;

typedef struct veg_species_desc {
    const char *name;
    const char *model;          /* "builtin:pine" ... or a model file path */
    const veg_texture_binding *textures; /* for materials that name none, or to override */
    int texture_count;
    uint64_t seed;
    int variants;               /* built-ins: 0 -> 4; models: always 1 */
    float upper_weight;         /* blend weight at the top; 0 -> 0.90 */
    float distance_weight;      /* 0..1: horizontal distance from the trunk adds wind; default 0 */
    float flutter;              /* 0..1: strength of the fast second blend; 0 -> the kind's default */
    const char *weight_channel; /* NULL or "": the height rule; "r" "g" "b" "a": vertex colours */
    float lod1_ratio;           /* most LOD1 triangles / LOD0; 0 -> 1 */
    float lod1_silhouette;      /* LOD1 is the cheapest reduction whose silhouette agreement
                                   reaches this (0 -> 0.85); 1: LOD1 is lod1_ratio of LOD0 */
    float scale;                /* models: multiplies the model's metres; 0 -> 1 */
    int up_axis;                /* models: 0 from the file, 1 y up, 2 z up */
    float length;               /* the seed pendulum's length; 0 -> the kind's default */
    float damping;              /* its damping; 0 -> the kind's default */
    const char *cache_dir;      /* where each variant's LOD1 choice is kept between runs (by
                                   everything the search reads), or NULL */
} veg_species_desc;

#define VEG_MAX_VARIANTS 16
#define VEG_IMPOSTOR_VIEWS 8 /* azimuths of the impostor's views, from the side */

typedef struct veg_species {
    char name[64];
    veg_kind kind;
    int variant_count;
    veg_mesh lod[VEG_MAX_VARIANTS][2]; /* [variant][0: full, 1: reduced] */
    veg_material *materials;
    int material_count;
    float bounds_min[3], bounds_max[3]; /* over every variant, plant space */
    float height;        /* bounds_max[1] */
    float crown_radius;  /* horizontal extent from the trunk axis */
    float trunk_radius;  /* at the base: nothing else grows inside it */
    float upper_weight;
    float lod1_ratio;
    /* How well LOD1's outline keeps LOD0's from the impostor's views: the
     * overlap of the two coverages over their union (1 the same), the
     * lowest of the variants'. */
    float lod1_silhouette;
    float length, damping; /* pendulum parameters for the wind */
    /* The impostor (LOD2, baked by the renderer) views the plant from
     * VEG_IMPOSTOR_VIEWS azimuths at these elevations (degrees). */
    float impostor_elevations[2];
} veg_species;

/* Zero fields filled with defaults (the one place they live). */
veg_species_desc veg_species_desc_defaults(const veg_species_desc *d);
sy_status veg_species_create(const veg_species_desc *desc, veg_species **out, sy_error *err);
/* The silhouette agreement of two levels of one plant (materials shared):
 * their coverages from the impostor's views, overlap over union. */
float veg_silhouette_agreement(const veg_mesh *lod0, const veg_mesh *lod1, const veg_material *materials);
void veg_species_destroy(veg_species *s);
/* Names of the built-in models, NULL-terminated. */
const char *const *veg_builtin_names(void);

/* ---- the triangles of a model that is no plant ------------------------------ */

/* For obstacles (rocks, buildings) that plants grow around or on: the
 * triangles of a model file, imported as a species' model is (checked
 * first, then read through assimp in a child process with memory and time
 * limits) and turned to metres with y up the same way (up_axis 0: from the
 * file, 1: y, 2: z), but with every mesh merged into one, no materials or
 * textures, and the file's own origin kept (nothing is moved to a base).
 * A file of more than max_triangles triangles (0 or more than
 * VEG_TRIANGLES_MAX: VEG_TRIANGLES_MAX) is an input error, found before the
 * mesh is built. Free with veg_triangles_free (NULL or empty: a no-op). */
#define VEG_TRIANGLES_MAX 4000000
typedef struct veg_triangles {
    float *xyz;          /* vertex_count positions, x y z each */
    size_t vertex_count;
    uint32_t *indices;   /* 3 per triangle */
    size_t index_count;
} veg_triangles;
sy_status veg_import_triangles(const char *path, int up_axis, size_t max_triangles, veg_triangles *out, sy_error *err);
void veg_triangles_free(veg_triangles *t);

/* ---- blend weights (exposed for custom meshes and tests) --------------------- */

/* The seed's rule: 1.0 at the lowest vertex, upper_weight at the highest,
 * lerped by height; distance_weight adds the horizontal distance from the
 * trunk axis (farther: more wind). */
void veg_weights_by_height(veg_mesh *m, float upper_weight, float distance_weight);

/* ---- placement rules ------------------------------------------------------------- */

typedef struct veg_rules {
    float density_per_ha;   /* plants per hectare where every rule allows; 0: by kind */
    float min_spacing_m;    /* no two closer (own species, and plants placed before); 0: by kind */
    float altitude_min_m;   /* both 0: no altitude limit */
    float altitude_max_m;
    float slope_min_deg;    /* 0 .. slope_max_deg */
    float slope_max_deg;    /* 0: by kind (trees 35, shrubs 40, grass 45) */
    const sy_image *mask;   /* grey image over the whole terrain: 0..1 scales density; NULL: none */
    float cluster;          /* 0..1: noise-modulated density, stands with clearings between */
    float cluster_scale_m;  /* 0: 150 */
    float scale_min;        /* uniform scale range; both 0: 0.8 .. 1.2 */
    float scale_max;
    float yaw_min_deg;      /* both 0: 0 .. 360 */
    float yaw_max_deg;
    float align_to_normal;  /* 0 upright .. 1 perpendicular to the ground */
    int on_obstacles;       /* 0 (default) or 1: grows on obstacles that carry plants; -1: never */
} veg_rules;

/* Fills zero fields with the defaults for a kind; the one place they live. */
veg_rules veg_rules_defaults(const veg_rules *r, veg_kind kind);
sy_status veg_rules_check(const veg_rules *r, const char *species, sy_error *err);

/* ---- the instance store --------------------------------------------------------- */

/* Stored plants live in square cells; each is kept in 16 bytes: position
 * quantised within its cell (about a millimetre; height within the
 * cell's range), yaw, variant, scale within its species' range, species,
 * colour variation, wind phase and the tilt toward the ground normal. */
typedef struct veg_instance {
    float pos[3];
    float yaw_deg;
    float scale;
    float tilt[2];    /* x, z of the unit "up" the plant stands along */
    int species;
    int variant;
    float color;      /* 0..1: a tint variation */
    float phase;      /* 0..1: a wind phase offset */
} veg_instance;

typedef struct veg_store veg_store;

typedef struct veg_store_species {
    char name[64];
    float scale_min, scale_max;
} veg_store_species;

/* An empty store over the terrain's extent, cells of cell_m metres. */
sy_status veg_store_create(float size_x, float size_z, float cell_m, const veg_store_species *species,
                           int species_count, veg_store **out, sy_error *err);
void veg_store_destroy(veg_store *s);
/* Adds instances (any order); they are sorted into cells by veg_store_finish.
 * A finished store takes more the same way: add, then finish again (a
 * tree planted at run time; indices of stored plants may change). */
sy_status veg_store_add(veg_store *s, const veg_instance *in, size_t n, sy_error *err);
sy_status veg_store_finish(veg_store *s, sy_error *err);
/* Removes stored plants by index (a felled tree), in any order, repeats
 * allowed; the rest keep their order within each cell but not their
 * indices. The renderer sees the change at the next frame, on every level
 * and in the far field. Not while plants are added and not finished. */
sy_status veg_store_remove(veg_store *s, const size_t *indices, size_t n, sy_error *err);
/* Changes with every finish and removal: what was made from the store
 * (a canopy layer, a cache) is out of date when it differs. */
uint64_t veg_store_revision(const veg_store *s);

size_t veg_store_count(const veg_store *s);
int veg_store_cells_x(const veg_store *s);
int veg_store_cells_z(const veg_store *s);
float veg_store_cell_size(const veg_store *s);
/* Instances of a cell are a contiguous index range. */
void veg_store_cell(const veg_store *s, int cx, int cz, size_t *first, size_t *count);
/* The world-space box of a cell's plants' bases: min_y, max_y. */
void veg_store_cell_heights(const veg_store *s, int cx, int cz, float *min_y, float *max_y);
void veg_store_get(const veg_store *s, size_t index, veg_instance *out);
int veg_store_species_count(const veg_store *s);
const veg_store_species *veg_store_species_info(const veg_store *s, int index);
size_t veg_store_bytes(const veg_store *s); /* memory held, all included */
/* Gameplay queries (collision, harvesting, AI), read-only and safe from
 * many threads. The stored plants whose base lies in [x0, x1] x [z0, z1]
 * (metres): their indices go to out, up to cap (out may be NULL); returns
 * how many there are in all, so a second call can size the array. */
size_t veg_store_query_box(const veg_store *s, float x0, float z0, float x1, float z1, size_t *out, size_t cap);
/* The index of the stored plant nearest (x, z) within radius metres, of
 * one species (species < 0: any), or SIZE_MAX when there is none. */
size_t veg_store_nearest(const veg_store *s, float x, float z, float radius, int species);

/* CSV: species,x,y,z,yaw_deg,scale with a header; values as stored. */
sy_status veg_store_write_csv(const veg_store *s, const char *path, sy_error *err);
/* Reads a CSV written by veg_store_write_csv (or by hand) into a new store;
 * variant, colour and phase come from a hash of the position, tilt from
 * upright. Species names are looked up in `species`. */
sy_status veg_store_read_csv(const char *path, float size_x, float size_z, float cell_m,
                             const veg_store_species *species, int species_count, veg_store **out, sy_error *err);

/* The binary instance file (.svi): a versioned header, the species table by
 * name, the cells and their packed instances, the scene's fingerprint and a
 * checksum; written atomically. */
sy_status veg_store_write_svi(const veg_store *s, uint64_t scene_fingerprint, const char *path, sy_error *err);
/* The same bytes in memory (*data sy_free'd). */
sy_status veg_store_encode_svi(const veg_store *s, uint64_t scene_fingerprint, void **data, size_t *size, sy_error *err);
/* Loads a .svi made for the scene with this fingerprint. A truncated,
 * corrupted, other-version or other-scene file is an input error. Its
 * species are mapped by name onto `species`; a name not there is an error. */
sy_status veg_store_read_svi(const char *path, uint64_t scene_fingerprint, const veg_store_species *species,
                             int species_count, veg_store **out, sy_error *err);
sy_status veg_store_read_svi_memory(const void *data, size_t size, const char *name, uint64_t scene_fingerprint,
                                    const veg_store_species *species, int species_count, veg_store **out,
                                    sy_error *err);

/* ---- placement ---------------------------------------------------------------- */

typedef struct veg_place_desc {
    const terrain_heightfield *terrain;
    const terrain_rt *rt;             /* the terrain's Embree scene, obstacles included */
    const veg_species *const *species; /* any order: bigger plants are placed first */
    const veg_rules *rules;           /* one per species */
    int species_count;
    uint64_t seed;
    float tile_m;                     /* candidate tiles; 0: 64 */
    float cell_m;                     /* store cells; 0: 64 */
    int threads;                      /* 0: all cores */
} veg_place_desc;

typedef struct veg_place_stats {
    double t_candidates, t_raycast, t_rules, t_spacing, t_store; /* seconds per stage */
    size_t candidates, rays, placed;
    size_t placed_per_species[64];
    int cached; /* scene_place took the plants from its cache: no stage ran */
} veg_place_stats;

/* Places every tree and shrub (ground cover is made per cell on demand)
 * into a new store. The same seed gives byte-identical stores whatever the
 * thread count. */
sy_status veg_place(const veg_place_desc *desc, veg_store **out, veg_place_stats *stats, sy_error *err);

/* Ground cover of one square cell (cell_m a side, index cx, cz) for the
 * ground-cover species `s` of the descriptor: the same rules, trunks of
 * `stored` avoided, made from (seed, species, cell) alone so a cell made
 * again is identical. Heights come from the heightfield where no obstacle
 * covers the cell, else from raycasts. Writes up to max instances and
 * their number to *count (0 on failure: out of memory, a runtime error);
 * veg_ground_bound gives a safe max. */
size_t veg_ground_bound(const veg_place_desc *desc, int s, float cell_m);
sy_status veg_ground_cell(const veg_place_desc *desc, int s, const veg_store *stored, float cell_m, int cx, int cz,
                          veg_instance *out, size_t max, size_t *count, sy_error *err);

/* ---- choosing what to draw -------------------------------------------------------- */

/* One plant as the renderer draws it: 48 bytes, uploaded as is. */
typedef struct veg_draw {
    float pos[3];
    float scale;
    float yaw;        /* radians */
    float tilt[2];    /* x, z of the plant's up vector */
    float color;
    float phase;
    float group;      /* wind group index (exact as a float below 2^24) */
    float fade;       /* crossfade: > 0 dissolving into the next level, < 0 appearing from the previous */
    float dist;       /* metres from the eye to pos: what each run is sorted by */
} veg_draw;

enum { VEG_LOD0 = 0, VEG_LOD1 = 1, VEG_IMPOSTOR = 2, VEG_LODS = 3 };

typedef struct veg_view {
    float eye[3];
    float planes[6][4]; /* frustum: inside where a x + b y + c z + d >= 0 */
    float lod_scale;    /* quality against cost: multiplies every plant's size on screen; 0: 1 */
    float max_distance; /* nothing drawn beyond; 0: no limit */
    /* Pixels one metre covers one metre from the eye: the viewport's
     * height over 2 tan(fov_y / 2); 0: 772 (720 rows at 50 degrees). */
    float px_per_m;
    const terrain_horizon *horizon; /* ground that hides whole cells of plants, or NULL */
} veg_view;

/* Levels follow a plant's height on screen in pixels (times lod_scale):
 * LOD0 from `lod0_px`, LOD1 from `lod1_px`, the impostor below, but never
 * an impostor taller than `impostor_max_px` (a lod_scale under 1 keeps the
 * plants between as LOD1). Where the
 * tallest stored plant is under `canopy_px` the forest is the ground's
 * canopy layer and nothing is drawn plant by plant; a plant under `min_px`
 * (a far shrub) is not drawn either. The last `fade_share`
 * of each band (in distance) crossfades into the next level. */
typedef struct veg_lod_policy {
    float lod0_px;     /* 0: 250 */
    float lod1_px;     /* 0: 165 (a 128-texel impostor tile is about 0.7 texel a pixel there) */
    float impostor_max_px; /* the tallest an impostor is drawn, whatever lod_scale: taller, its
                              tile's texels would show as blocks; 0: 165 */
    float canopy_px;   /* 0: 8; negative: no canopy, impostors to the horizon */
    float min_px;      /* a plant under this many pixels tall is not drawn (it fades out first); 0: 3 */
    float fade_share;  /* 0: 0.15 */
    float ground_m;    /* ground cover is drawn within this at 772 px per m (720 rows at 50 degrees),
                          farther in proportion to px_per_m and lod_scale; 0: 70 */
    int per_plant;     /* classify every plant, no whole-cell shortcut (tests) */
    int all_lod0;      /* every plant at LOD0 and no canopy (references); ground cover keeps its reach */
} veg_lod_policy;

/* Draw lists: for every (species, variant, lod) a run of veg_draw, in one
 * array, each run near to far (so depth testing spares the hidden
 * fragments). Reused from frame to frame (arrays grow as needed). */
typedef struct veg_selection {
    veg_draw *items;
    size_t count, capacity;
    size_t *first; /* [(species * VEG_MAX_VARIANTS + variant) * VEG_LODS + lod] */
    size_t *n;
    int species_count;
    size_t culled_cells, visible_cells, considered;
    size_t whole_cells;  /* visible cells taken at one level without testing each plant */
    size_t hidden_cells; /* cells in the frustum that the view's horizon hides */
    /* The canopy band in metres from the eye: stored plants fade out from
     * start to end and are not drawn beyond (both infinite without one). */
    float canopy_start, canopy_end;
    void *picks; /* scratch kept between calls */
    size_t picks_cap;
    uint32_t *order; /* scratch: picks near to far */
    size_t order_cap;
} veg_selection;

void veg_selection_free(veg_selection *sel);
void veg_lod_policy_defaults(veg_lod_policy *p);
/* The level (VEG_LOD0, VEG_LOD1, VEG_IMPOSTOR) of a plant `height` metres
 * tall `dist` metres from the eye, and its crossfade (0 outside a band's
 * last stretch, else how far into it, 0..1). `policy` has its defaults. */
int veg_lod_level(const veg_lod_policy *policy, const veg_view *view, float height, float dist, float *fade);
/* How far ground cover is drawn (metres). */
float veg_ground_reach(const veg_lod_policy *policy, const veg_view *view);
/* Where the canopy band of a store whose tallest plant is `tallest`
 * metres begins and ends (metres from the eye; infinite without one, as
 * under `all_lod0`): veg_select's band, known before it runs. */
void veg_canopy_band(const veg_lod_policy *policy, const veg_view *view, float tallest, float *start, float *end);
/* The tallest a stored plant can be: its species' height at the largest
 * scale placement gives it. */
float veg_store_tallest(const veg_store *store, const veg_species *const *species);

/* Culls the store's cells against the view, picks a level per plant from
 * its projected height in pixels, and fills the draw lists; cells that lie
 * whole inside the frustum and inside one band are taken without testing
 * each plant, cells past the canopy distance are skipped whole; `group_of`
 * (may be NULL) gives each plant its wind group. Ground cover made around
 * the eye (ground, may be NULL) joins the lists too. */
typedef size_t (*veg_group_fn)(float x, float z, int species, void *user);
sy_status veg_select(const veg_store *store, const veg_species *const *species, int species_count,
                     const veg_view *view, const veg_lod_policy *policy, const veg_instance *ground,
                     size_t ground_count, veg_group_fn group_of, void *group_user, veg_selection *out, sy_error *err);

/* ---- the far field ---------------------------------------------------------------- */

/* The stored plants as a property of the ground, drawn past the canopy
 * band instead of plant by plant: per texel (texel_m a side, from the
 * terrain's origin) the share of ground under their crowns, 1 - exp(-A/a)
 * for crowns of total area A over a texel of area a (crowns overlap at
 * random), their mean colour (species_rgb, linear, times each plant's
 * tint; NULL: white) and their mean height, both weighted by crown area. */
#define VEG_CANOPY_MAX_TEXELS (4096 * 4096)
typedef struct veg_canopy {
    int width, height;
    float texel_m;
    float *cover; /* width * height, 0..1 */
    float *rgb;   /* width * height * 3 */
    float *top;   /* width * height: metres above the plants' bases */
} veg_canopy;

sy_status veg_canopy_build(const veg_store *store, const veg_species *const *species, int species_count,
                           const float (*species_rgb)[3], float size_x, float size_z, float texel_m, veg_canopy *out,
                           sy_error *err);
void veg_canopy_free(veg_canopy *c);

/* Ground cover around a point, made cell by cell and kept while in reach. */
typedef struct veg_ground_cache veg_ground_cache;
sy_status veg_ground_cache_create(const veg_place_desc *desc, const veg_store *stored, float cell_m,
                                  veg_ground_cache **out, sy_error *err);
void veg_ground_cache_destroy(veg_ground_cache *c);
/* The clumps of every ground-cover species within `radius` of (x, z), in
 * *out (valid until the next call) and *count; made again around the
 * stored plants when they have changed (felled, planted) since. Out of
 * memory is a runtime error, with the cells that could be made kept. */
sy_status veg_ground_cache_gather(veg_ground_cache *c, float x, float z, float radius, const veg_instance **out,
                                  size_t *count, sy_error *err);

#endif
