/* terrain: the ground plants stand on.
 *
 * What it does: a heightfield in metres from a built-in procedural source or
 * from heightmap files (8/16-bit grey PNG, binary PGM, raw little-endian
 * 16-bit .r16, ESRI ASCII grid .asc); bilinear sampling of height, normal
 * and slope anywhere; an Embree scene of the terrain (plus obstacle meshes)
 * with a batched, multi-threaded downward raycast; chunked meshes with a
 * level of detail per chunk that never crack against a neighbour of other
 * detail; and a suggested viewpoint for any terrain.
 * What it does not: draw anything (render/ uploads the chunk meshes).
 * Depends on: core, Embree 3, stb_perlin.
 *
 * Conventions: metres; y up; x in [0, size_x] runs east, z in [0, size_z]
 * runs south. Column i sits at x = i * size_x / (width - 1) and row j at
 * z = j * size_z / (height - 1); row 0 is the north edge (the top row of a
 * heightmap image). Each grid quad is split into two triangles along the
 * diagonal from (i+1, j) to (i, j+1), the same split Embree uses for grids,
 * so the drawn surface and the raycast surface are one surface.
 *
 * Threads: a heightfield, its chunks and a committed ray scene are only
 * read once made, so any number of threads may query them at once (height,
 * normal, raycasts); making, adding obstacles and committing must not run
 * beside a query.
 */
#ifndef SYLVA_TERRAIN_H
#define SYLVA_TERRAIN_H

#include "core/core.h"

#define TERRAIN_MIN_SIDE 2
#define TERRAIN_MAX_SIDE 16384
/* Each side of a loaded terrain in metres, however its size was set. */
#define TERRAIN_MIN_SIZE_M 1.0
#define TERRAIN_MAX_SIZE_M 1.0e7

/* ---- heightfield ---------------------------------------------------------- */

typedef struct terrain_desc {
    const char *source;   /* NULL or "procedural": built-in; otherwise a file path */
    float size_x_m;       /* 0: from the source (.asc) or 2048; one of x/z alone keeps aspect */
    float size_z_m;
    float height_min_m;   /* image sources map sample 0 .. max to min .. max;  */
    float height_max_m;   /* both 0: 0 .. 350. Ignored for .asc (real heights) */
    uint64_t seed;        /* procedural source */
    int resolution;       /* procedural samples per side; 0: 1025 */
    int raw_width;        /* .r16: samples per row and rows; 0: square from the size */
    int raw_height;
    int threads;          /* 0: all cores */
    const char *cache_dir; /* procedural source: generated terrains are kept here by their inputs
                              and taken from it again (a damaged entry is made anew); NULL: none */
} terrain_desc;

typedef struct terrain_heightfield {
    int width;      /* samples per row (x) */
    int height;     /* rows (z) */
    float size_x;   /* metres */
    float size_z;
    float *h;       /* width * height heights in metres, row-major */
    float h_min;    /* lowest and highest sample */
    float h_max;
} terrain_heightfield;

/* Fills defaults for zero fields into a copy; the one place defaults live. */
terrain_desc terrain_desc_defaults(const terrain_desc *desc);
sy_status terrain_load(const terrain_desc *desc, terrain_heightfield *out, sy_error *err);
/* Wraps a copy of caller heights (width * height, row-major). */
sy_status terrain_from_heights(int width, int height, float size_x, float size_z,
                               const float *heights, terrain_heightfield *out, sy_error *err);
void terrain_free(terrain_heightfield *hf);

/* Loaders for one format each, for callers that know what they hold. `name`
 * is used in messages. Image formats return samples in 0..1. */
sy_status terrain_parse_pgm(const void *data, size_t size, const char *name, int *w, int *h,
                            float **out01, sy_error *err);
sy_status terrain_parse_r16(const void *data, size_t size, const char *name, int want_w,
                            int want_h, int *w, int *h, float **out01, sy_error *err);
typedef struct terrain_asc_info {
    double cell_x_m;    /* sample spacing east-west and north-south, in metres */
    double cell_z_m;    /* (converted from degrees when the grid is geographic) */
    double cellsize;    /* as the file gives it */
    int geographic;     /* cellsize was in degrees */
    double latitude_deg;/* of the grid's centre, when geographic */
    size_t nodata_count;
} terrain_asc_info;
sy_status terrain_parse_asc(const char *text, size_t size, const char *name, int *w, int *h,
                            float **out_m, terrain_asc_info *info, sy_error *err);

/* ---- sampling ------------------------------------------------------------ */
/* Outside the terrain, x and z are clamped to its edges: a query there
 * answers for the nearest point of the terrain. */

float terrain_height(const terrain_heightfield *hf, float x, float z);         /* bilinear */
float terrain_height_tri(const terrain_heightfield *hf, float x, float z);     /* the mesh */
void terrain_normal(const terrain_heightfield *hf, float x, float z, float out_n[3]);
float terrain_slope_deg(const terrain_heightfield *hf, float x, float z);
/* The height of sample (i, j), clamped to the grid. */
float terrain_sample(const terrain_heightfield *hf, int i, int j);

/* ---- raycasts (Embree) --------------------------------------------------- */

#define TERRAIN_GEOM_NONE 0xffffffffu
#define TERRAIN_GEOM_GROUND 0u

typedef struct terrain_rt terrain_rt;

/* How the ground enters the scene. Grids are Embree's own heightfield-like
 * primitive (the default: less memory and faster to build, see README);
 * triangles are kept for comparison. */
typedef enum terrain_rt_geometry {
    TERRAIN_RT_GRID = 0,
    TERRAIN_RT_TRIANGLES = 1
} terrain_rt_geometry;

sy_status terrain_rt_create(const terrain_heightfield *hf, terrain_rt_geometry geometry,
                            terrain_rt **out, sy_error *err);
/* What an obstacle does to plants that land on it. */
enum { TERRAIN_OBSTACLE_BLOCKS = 0, TERRAIN_OBSTACLE_CARRIES = 1 };

/* Adds a triangle mesh (obstacles: rocks, buildings) and returns its
 * geometry id through out_id; takes effect at the next terrain_rt_commit.
 * `flags`: TERRAIN_OBSTACLE_BLOCKS (nothing grows on or under it) or
 * TERRAIN_OBSTACLE_CARRIES (plants may grow on it). */
sy_status terrain_rt_add_mesh(terrain_rt *rt, const float *xyz, size_t vertex_count,
                              const uint32_t *indices, size_t index_count, int flags, uint32_t *out_id,
                              sy_error *err);
/* The flags a geometry was added with (the ground: CARRIES). */
int terrain_rt_geometry_flags(const terrain_rt *rt, uint32_t geom);
void terrain_rt_commit(terrain_rt *rt);
/* Whether any obstacle mesh's bounding box overlaps the rectangle
 * [x0, x1] x [z0, z1] (elsewhere the heightfield alone is the surface). */
int terrain_rt_obstacles_overlap(const terrain_rt *rt, float x0, float z0, float x1, float z1);
void terrain_rt_destroy(terrain_rt *rt);

/* Casts n rays straight down through the points xz[2k], xz[2k+1] from above
 * everything in the scene. Per ray: height of the first surface hit, its
 * unit upward-facing geometric normal (out_n may be NULL) and geometry id
 * (out_geom may be NULL; TERRAIN_GEOM_NONE and NaN height on a miss).
 * Runs on `threads` threads (0: all cores). */
void terrain_raycast_down(const terrain_rt *rt, size_t n, const float *xz, float *out_y,
                          float *out_n, uint32_t *out_geom, int threads);
/* One ray per call, for comparison in benchmarks and tests. */
float terrain_raycast_down1(const terrain_rt *rt, float x, float z, uint32_t *out_geom);

/* A ray in any direction (need not be unit length) against the ground and
 * the obstacles, up to max_dist metres: 1 and the nearest hit (its point,
 * distance, unit normal facing the ray, geometry id), or 0 on a miss or a
 * degenerate ray. Safe to call from many threads once committed. */
typedef struct terrain_hit {
    float point[3];
    float dist;
    float normal[3];
    uint32_t geom; /* TERRAIN_GEOM_GROUND or an obstacle's id; TERRAIN_GEOM_NONE on a miss */
} terrain_hit;
int terrain_raycast(const terrain_rt *rt, const float origin[3], const float dir[3], float max_dist,
                    terrain_hit *out);

/* ---- chunked meshes with levels of detail -------------------------------- */

/* LOD 0 of a chunk is its full grid, split as the terrain is (a quad that
 * LOD 1 cuts the other way also has a vertex in its middle, on that
 * split, so LOD 0 can morph into LOD 1). At LOD l >= 1 a square chunk is a
 * right-triangle bisection of the grid that keeps a sample only where
 * leaving it out would move the surface by more than the level's
 * tolerance (an eighth of the sample spacing at LOD 1, twice as much at
 * each level after), so triangles follow the relief instead of a
 * chunk's roughest corner. A chunk at the terrain's ragged east or south
 * edge keeps its full grid at every LOD. */
#define TERRAIN_LODS 10

typedef struct terrain_chunks {
    int chunk_quads; /* quads per chunk side at full detail (power of two) */
    int chunks_x;
    int chunks_z;
    int lod_count;   /* TERRAIN_LODS */
    float *error_m;  /* chunks_x * chunks_z * lod_count: worst height error of each LOD, never
                        less than the LOD before */
    uint32_t *triangles; /* chunks_x * chunks_z * lod_count: triangles of each LOD */
    unsigned char *keep; /* per chunk, (chunk_quads + 1)^2 samples: the coarsest LOD that keeps each
                            (a byte a sample, a quarter of the heights' own memory) */
    float *bounds;   /* per chunk: min_y, max_y */
} terrain_chunks;

/* chunk_quads 0 picks one of at least 16 so there are at most 128 chunks
 * on a side. */
sy_status terrain_chunks_create(const terrain_heightfield *hf, int chunk_quads,
                                terrain_chunks *out, sy_error *err);
void terrain_chunks_free(terrain_chunks *c);
/* The most vertices and indices any chunk mesh takes, and the most
 * triangles any chunk has at `lod`. */
size_t terrain_chunk_vertex_bound(const terrain_chunks *c);
size_t terrain_chunk_index_bound(const terrain_chunks *c);
size_t terrain_chunk_level_triangles(const terrain_chunks *c, int lod);

/* Edge order for neighbour LODs. */
enum { TERRAIN_WEST = 0, TERRAIN_EAST = 1, TERRAIN_NORTH = 2, TERRAIN_SOUTH = 3 };

/* Builds chunk (cx, cz) at `lod`. neighbour_lod[edge] is the LOD of the chunk
 * across that edge (or -1 at the terrain border). Along a shared edge the
 * samples only one side keeps are placed on the polyline of the samples
 * both keep, so the two meshes meet without cracks. Writes xyz triples and
 * triangle indices (counter-clockwise seen from above) and returns the
 * index count; 0 with no vertices when out of memory. */
size_t terrain_chunk_mesh(const terrain_heightfield *hf, const terrain_chunks *c, int cx, int cz,
                          int lod, const int neighbour_lod[4], float *out_xyz,
                          uint32_t *out_indices, size_t *out_vertex_count);

/* Which chunk meshes change when the chunks' LODs go from old_lods to
 * new_lods (chunks_x * chunks_z each; old_lods NULL: nothing built yet).
 * A chunk's mesh follows its own LOD and, along each edge, the LOD of the
 * neighbour it meets there; so it changes when either changes. Sets
 * out_dirty[k] to 1 for those, 0 for the rest, and returns how many were
 * marked. */
size_t terrain_chunks_dirty(const terrain_chunks *c, const int *old_lods, const int *new_lods,
                            unsigned char *out_dirty);

/* The share of the ground's contrast a view keeps at `dist_m` metres from
 * the eye, 1 in clear air falling toward 0 where haze closes. */
typedef float (*terrain_contrast_fn)(float dist_m, void *user);

/* Picks a LOD per chunk so that its height error seen from `eye` stays under
 * `pixel_error` pixels on a viewport `viewport_h` pixels tall with vertical
 * field of view `fov_y` (radians). With `contrast` (may be NULL), an error
 * seen through haze counts for what shows of it: a chunk may be off by
 * pixel_error / contrast(d) pixels, d its nearest distance, contrast taken
 * as at least 1/20. Fills chunks_x * chunks_z LODs. */
void terrain_chunks_select(const terrain_chunks *c, const terrain_heightfield *hf,
                           const float eye[3], float fov_y, float viewport_h, float pixel_error,
                           terrain_contrast_fn contrast, void *user, int *out_lods);

/* Morphing, so no chunk pops when its LOD changes. A chunk at `lod` moves
 * toward the level it coarsens to next (terrain_chunk_next_lod) as its
 * allowed error nears that level's: morph 0 shows its own mesh, 1 the
 * next level's surface, which it reaches as it switches; just after any
 * switch its morph is 0 again. Fills
 * chunks_x * chunks_z morphs in [0, 1] for the LODs `lods` that
 * terrain_chunks_select gave for the same view and error. */
void terrain_chunks_morph(const terrain_chunks *c, const terrain_heightfield *hf, const float eye[3], float fov_y,
                          float viewport_h, float pixel_error, terrain_contrast_fn contrast, void *user,
                          const int *lods, float *out_morph);

/* The LOD chunk (cx, cz) at `lod` coarsens to next, and morphs toward:
 * the first with half as much error again (or, from one without error,
 * any more), the coarsest of those with that error. terrain_chunks_select
 * only picks levels reached so from LOD 0. `lod` at the coarsest. */
int terrain_chunk_next_lod(const terrain_chunks *c, int cx, int cz, int lod);

/* Where each vertex of a mesh from terrain_chunk_mesh (same chunk, lod and
 * neighbour_lod; xyz, nv its vertices) goes as the chunk and the neighbour
 * it borders morph. Per vertex 4 floats: its height with this chunk's
 * morph at 1, with the neighbour's at 1, with both, and 1 + the edge
 * (TERRAIN_WEST ...) of that neighbour: the edge the vertex lies on, or
 * for one inside, the edge whose neighbour's morph moves it most; 0 for a
 * vertex only this chunk's morph moves. Its height at morphs (m_own, m_nb) is
 * terrain_morph_height(), the same on both sides of a shared edge, so
 * morphing meshes meet as the unmorphed ones do. Out of memory, every
 * vertex keeps its height. */
void terrain_chunk_morph_targets(const terrain_heightfield *hf, const terrain_chunks *c, int cx, int cz, int lod,
                                 const int neighbour_lod[4], const float *xyz, size_t nv, float *out_targets);

/* A vertex's height at morphs m_own (its chunk, index own) and m_nb (the
 * neighbour across its edge, index nb): bilinear in the two, taken in the
 * order of the chunks' indices so both sides of an edge round alike. The
 * terrain shader evaluates the same expression. */
static inline float terrain_morph_height(float y, const float targets[4], size_t own, size_t nb, float m_own,
                                         float m_nb)
{
    float a = y, b = targets[0], c = targets[1], d = targets[2], ma = m_own, mb = m_nb;
    if (targets[3] == 0.0f) return a + (b - a) * ma;
    if (own > nb) b = targets[1], c = targets[0], ma = m_nb, mb = m_own;
    float lo = a + (b - a) * ma, hi = c + (d - c) * ma;
    return lo + (hi - lo) * mb;
}

/* Which of the `n` chunks listed (indices into the chunks_x * chunks_z
 * grid, e.g. those in a view) nearer ground hides from `eye`, for any
 * perspective view from there. Each chunk's mesh, at any LOD, lies within
 * its height bounds, so a chunk is hidden where the bounds say so: its
 * highest point lies, at every bearing of its footprint, under the ground
 * of chunks entirely nearer that were not hidden themselves. The test
 * holds for an eye over the ground: inside the terrain and above the four
 * samples of its quad; elsewhere nothing is hidden. Sets hidden[k] to 1
 * or 0 for each listed chunk k and returns how many are hidden (0 also
 * when out of memory). With `horizon` (may be NULL), also keeps what the
 * chunks not hidden raise, for anything else on the ground (n = 0 just
 * empties it). */
typedef struct terrain_horizon terrain_horizon;
size_t terrain_chunks_hidden(const terrain_chunks *c, const terrain_heightfield *hf, const float eye[3],
                             const size_t *chunks, size_t n, unsigned char *hidden, terrain_horizon *horizon);

/* The ground's horizon from one eye, as rings of distance: ring k holds
 * the horizon of the chunks wholly nearer than its radius, so a box (a
 * cell of plants) is tested against the ground entirely in front of it,
 * in any order and from any thread. Made empty; terrain_chunks_hidden
 * fills it. An empty horizon hides nothing. */
sy_status terrain_horizon_create(terrain_horizon **out, sy_error *err);
void terrain_horizon_destroy(terrain_horizon *h);
/* Whether ground nearer than every point of the box [lo, hi] hides all of
 * it from the horizon's eye. */
int terrain_horizon_hides(const terrain_horizon *h, const float lo[3], const float hi[3]);

/* ---- lighting terms baked from the heightfield -------------------------------- */

/* Fills out_w * out_h values (row-major over the whole terrain) with how much
 * of the sun each point sees: 1 in full light, 0 in a hill's shadow, soft in
 * between. sun_dir points toward the sun. */
void terrain_sun_visibility(const terrain_heightfield *hf, const float sun_dir[3], int out_w,
                            int out_h, float *out, int threads);
/* The same for rows [row0, row0 + rows) of that grid only (out points at
 * the whole grid), so a caller can spread one bake over several frames;
 * the rows come out exactly as the whole bake makes them. */
void terrain_sun_visibility_rows(const terrain_heightfield *hf, const float sun_dir[3], int out_w, int out_h,
                                 int row0, int rows, float *out, int threads);
/* Fills out_w * out_h values with the share of open sky seen by each point
 * (1 on an open plain or a crest, less in valleys and gullies). */
void terrain_sky_visibility(const terrain_heightfield *hf, int out_w, int out_h, float *out,
                            int threads);

/* ---- a viewpoint ----------------------------------------------------------- */

typedef struct terrain_view {
    float eye[3];
    float yaw_deg;   /* compass bearing of the view: 0 north (-z), 90 east (+x) */
    float pitch_deg; /* up positive */
} terrain_view;

/* An eye a little above a high point, looking along the longest stretch of
 * terrain that can be seen from there, pitched to show ground and sky. */
void terrain_suggest_view(const terrain_heightfield *hf, terrain_view *out);

#endif
