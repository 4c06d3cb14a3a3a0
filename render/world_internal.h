/* Private to render/: shared by the world's passes. */
#ifndef SYLVA_RENDER_WORLD_INTERNAL_H
#define SYLVA_RENDER_WORLD_INTERNAL_H

#include "render/render.h"

#include "gl.h"

/* Shared between the files of the module only: kept out of the shared
 * library's exported names. */
#pragma GCC visibility push(hidden)

/* Lighting and view state of one frame, shared by the sky and terrain passes. */
typedef struct render_frame_state {
    float view_proj[16];
    float inv_view_proj[16];
    float eye[3];
    float sun_dir[3];   /* unit vector toward the sun */
    float sun_color[3]; /* linear */
    float sky_zenith[3];
    float sky_horizon[3];
    float fog_density;  /* per metre */
    float fog_end;      /* metres from the eye where the haze closes; the far plane */
    float planes[6][4]; /* frustum planes, inside where dot(p, (x,1)) >= 0 */
    float px_per_m;     /* pixels a metre covers a metre away: height / (2 tan(fov_y / 2)) */
    int no_canopy;      /* no canopy layer is drawn (a host's own ground): impostors go on to the haze */
    int perspective;    /* a perspective projection, with the eye at `eye` */
    const terrain_horizon *horizon; /* the drawn ground's, once it is drawn (NULL: none) */
} render_frame_state;

/* Sun, sky and fog of a frame; the fog takes about a third of the light
 * over `extent` metres (at most two thirds of the visibility) and closes
 * at the visibility. */
void render_frame_light(const render_frame_desc *frame, float extent, render_frame_state *fs);

typedef struct render_sky {
    GLuint program, vao;
} render_sky;

sy_status render_sky_create(render_sky *sky, sy_error *err);
void render_sky_destroy(render_sky *sky);
/* Draws at the far plane where the depth buffer is still clear: call it
 * after everything else of the frame. */
void render_sky_draw(render_sky *sky, const render_frame_state *fs);
/* GLSL of sky_color(dir) and to_display(c), and its uniforms' setter. */
extern const char *render_sky_glsl;
void render_sky_set_uniforms(GLuint program, const render_frame_state *fs);

typedef struct render_terrain render_terrain;

sy_status render_terrain_create(const terrain_heightfield *hf, const terrain_chunks *chunks,
                                render_terrain **out, sy_error *err);
void render_terrain_destroy(render_terrain *t);
/* Where the ground's first light and surface bakes are kept between runs (NULL: nowhere);
 * the string must outlive the terrain or the next call. */
void render_terrain_set_cache(render_terrain *t, const char *cache_dir);
void render_terrain_draw(render_terrain *t, const render_frame_state *fs, const render_frame_desc *frame,
                         float fov_y, render_stats *stats);

/* The ground's sun and sky visibility for this frame's sun (the plants
 * are lit by it), baked now if the ground has not been drawn with it. */
GLuint render_terrain_light_texture(render_terrain *t, const render_frame_state *fs);
/* The same bake as plain arrays (0..1, row-major, texel centres spread
 * evenly over the terrain), so the canopy layer is lit from it instead of
 * marching the heightfield again; NULL maps when baking ran out of memory. */
typedef struct render_light_maps {
    const float *sun, *sky;
    int sun_w, sun_h, sky_w, sky_h;
} render_light_maps;
render_light_maps render_terrain_light_maps(render_terrain *t, const render_frame_state *fs);
/* Moves the ground's light toward `sun` by baking for about budget_s
 * seconds; returns 1 once it is `sun`'s. baked_sun gets the sun the light
 * stands for now, which the frame draws with until then. */
int render_terrain_relight_step(render_terrain *t, const float sun[3], double budget_s, float baked_sun[3]);
/* The horizon of the ground its last draw left standing (hides nothing
 * when that draw hid nothing). */
const terrain_horizon *render_terrain_horizon(const render_terrain *t);
/* The forest's canopy layer for the coming draws (0: none), blended over the
 * ground across `band` (metres from the eye). */
void render_terrain_set_canopy(render_terrain *t, GLuint tex, const float band[2]);

typedef struct render_forest render_forest;
/* cache_dir (or NULL): where impostor atlases are kept between runs, by
 * everything their bake reads. */
sy_status render_forest_create(const veg_species *const *species, int count, const char *cache_dir, render_forest **out,
                               sy_error *err);
void render_forest_destroy(render_forest *f);
/* The far field of a frame, before the ground that draws it: the canopy
 * band for this view, and the canopy layer (made the first time a store
 * is seen, lit again when the sun moves). */
void render_forest_far_field(render_forest *f, const render_frame_state *fs, const render_frame_desc *frame,
                             const terrain_heightfield *hf, const render_light_maps *light);
/* Chooses this frame's plants and draws them. */
void render_forest_draw(render_forest *f, const render_frame_state *fs, const render_frame_desc *frame, GLuint light_tex,
                        const terrain_heightfield *hf, render_stats *stats);
/* This frame's canopy layer (0 when there is none) and the band, in metres
 * from the eye, across which it replaces the stored plants. */
GLuint render_forest_canopy(const render_forest *f, float band[2]);

/* Uploads a texture with its whole mip chain. */
void render_upload_texture(GLuint tex, const veg_texture *t, int clamp);
/* Draws a plant's submeshes with `program` bound (material uniforms set
 * here), once, or instanced from `first` in the instance buffer (attrib
 * points the instance attributes there); returns triangles drawn. */
void render_plant_draw_raw(render_plant *p, GLuint program, int variant, int lod);
size_t render_plant_draw_instanced(render_plant *p, GLuint program, int variant, int lod, GLuint instance_vbo,
                                   size_t first, size_t count, void (*attrib)(size_t first));

/* A plant drawn once with a model matrix and a bend (axis x, axis z,
 * angle, local wind speed). */
void render_plant_draw(render_plant *p, const render_frame_state *fs, int variant, int lod, const float model[16],
                       const float bend[4], float time_s, int linear_bend);
extern const char *render_plant_bend_glsl;
extern const char *render_plant_crossfade_glsl;
extern const char *render_plant_air_glsl;
extern const char *render_plant_light_glsl;
extern const char *render_plant_material_glsl;
extern const char *render_plant_vertex_glsl;

#pragma GCC visibility pop

#endif
