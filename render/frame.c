#include "world_internal.h"

#include <math.h>
#include <string.h>

#include <cglm/cglm.h>

struct render_world {
    const terrain_heightfield *hf;
    render_gl_table gl; /* the functions of the context the world was made in */
    render_sky sky;
    render_terrain *terrain;
    render_forest *forest;
    char *cache_dir; /* render_world_set_cache */
};

/* The GL state a world's calls change, saved before and put back after,
 * so a host's own drawing goes on as it left it. */
typedef struct _gl_state {
    GLint program, vao, array_buffer, active_texture, textures[4], draw_fbo, read_fbo, renderbuffer;
    GLint viewport[4], depth_func, polygon_mode[2], unpack_alignment, pack_alignment, cull_face_mode, front_face;
    GLboolean depth_test, cull_face, blend, stencil_test, scissor_test, depth_mask, color_mask[4];
    GLfloat clear_color[4], clear_depth;
} _gl_state;

static void _gl_save(_gl_state *g)
{
    rgl.GetIntegerv(GL_CURRENT_PROGRAM, &g->program);
    rgl.GetIntegerv(GL_VERTEX_ARRAY_BINDING, &g->vao);
    rgl.GetIntegerv(GL_ARRAY_BUFFER_BINDING, &g->array_buffer);
    rgl.GetIntegerv(GL_ACTIVE_TEXTURE, &g->active_texture);
    for (int k = 0; k < 4; k++) {
        rgl.ActiveTexture(GL_TEXTURE0 + (GLenum)k);
        rgl.GetIntegerv(GL_TEXTURE_BINDING_2D, &g->textures[k]);
    }
    rgl.GetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &g->draw_fbo);
    rgl.GetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &g->read_fbo);
    rgl.GetIntegerv(GL_RENDERBUFFER_BINDING, &g->renderbuffer);
    rgl.GetIntegerv(GL_VIEWPORT, g->viewport);
    rgl.GetIntegerv(GL_DEPTH_FUNC, &g->depth_func);
    rgl.GetIntegerv(GL_CULL_FACE_MODE, &g->cull_face_mode);
    rgl.GetIntegerv(GL_FRONT_FACE, &g->front_face);
    rgl.GetIntegerv(GL_POLYGON_MODE, g->polygon_mode);
    rgl.GetIntegerv(GL_UNPACK_ALIGNMENT, &g->unpack_alignment);
    rgl.GetIntegerv(GL_PACK_ALIGNMENT, &g->pack_alignment);
    g->depth_test = rgl.IsEnabled(GL_DEPTH_TEST);
    g->cull_face = rgl.IsEnabled(GL_CULL_FACE);
    g->blend = rgl.IsEnabled(GL_BLEND);
    g->stencil_test = rgl.IsEnabled(GL_STENCIL_TEST);
    g->scissor_test = rgl.IsEnabled(GL_SCISSOR_TEST);
    rgl.GetBooleanv(GL_DEPTH_WRITEMASK, &g->depth_mask);
    rgl.GetBooleanv(GL_COLOR_WRITEMASK, g->color_mask);
    rgl.GetFloatv(GL_COLOR_CLEAR_VALUE, g->clear_color);
    rgl.GetFloatv(GL_DEPTH_CLEAR_VALUE, &g->clear_depth);
}

static void _gl_enable(GLenum cap, GLboolean on)
{
    if (on) rgl.Enable(cap);
    else rgl.Disable(cap);
}

static void _gl_restore(const _gl_state *g)
{
    rgl.UseProgram((GLuint)g->program);
    rgl.BindVertexArray((GLuint)g->vao);
    rgl.BindBuffer(GL_ARRAY_BUFFER, (GLuint)g->array_buffer);
    for (int k = 0; k < 4; k++) {
        rgl.ActiveTexture(GL_TEXTURE0 + (GLenum)k);
        rgl.BindTexture(GL_TEXTURE_2D, (GLuint)g->textures[k]);
    }
    rgl.ActiveTexture((GLenum)g->active_texture);
    rgl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, (GLuint)g->draw_fbo);
    rgl.BindFramebuffer(GL_READ_FRAMEBUFFER, (GLuint)g->read_fbo);
    rgl.BindRenderbuffer(GL_RENDERBUFFER, (GLuint)g->renderbuffer);
    rgl.Viewport(g->viewport[0], g->viewport[1], g->viewport[2], g->viewport[3]);
    rgl.DepthFunc((GLenum)g->depth_func);
    rgl.CullFace((GLenum)g->cull_face_mode);
    rgl.FrontFace((GLenum)g->front_face);
    rgl.PolygonMode(GL_FRONT_AND_BACK, (GLenum)g->polygon_mode[0]);
    rgl.PixelStorei(GL_UNPACK_ALIGNMENT, g->unpack_alignment);
    rgl.PixelStorei(GL_PACK_ALIGNMENT, g->pack_alignment);
    _gl_enable(GL_DEPTH_TEST, g->depth_test);
    _gl_enable(GL_CULL_FACE, g->cull_face);
    _gl_enable(GL_BLEND, g->blend);
    _gl_enable(GL_STENCIL_TEST, g->stencil_test);
    _gl_enable(GL_SCISSOR_TEST, g->scissor_test);
    rgl.DepthMask(g->depth_mask);
    rgl.ColorMask(g->color_mask[0], g->color_mask[1], g->color_mask[2], g->color_mask[3]);
    rgl.ClearColor(g->clear_color[0], g->clear_color[1], g->clear_color[2], g->clear_color[3]);
    rgl.ClearDepth(g->clear_depth);
}

/* Entered by every call of a world that draws or makes GL objects: its
 * own GL functions bound, the host's state saved. */
typedef struct _entry {
    const render_gl_table *prev;
    _gl_state saved;
} _entry;

static void _enter(render_world *w, _entry *e)
{
    e->prev = render_gl_bind(&w->gl);
    _gl_save(&e->saved);
}

static void _leave(_entry *e)
{
    _gl_restore(&e->saved);
    render_gl_bind(e->prev);
}

sy_status render_world_create(const terrain_heightfield *hf, const terrain_chunks *chunks,
                              render_world **out, sy_error *err)
{
    *out = NULL;
    if (!render_gl_filled(render_gl_current))
        return sy_fail(err, SY_ERR_RUNTIME,
                       "no OpenGL functions on this thread: make a context and call render_gl_load first");
    render_world *w = sy_calloc(1, sizeof *w);
    if (!w) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    w->hf = hf;
    w->gl = *render_gl_current;
    _entry e;
    _enter(w, &e);
    sy_status st = render_sky_create(&w->sky, err);
    if (st == SY_OK) st = render_terrain_create(hf, chunks, &w->terrain, err);
    _leave(&e);
    if (st) {
        render_world_destroy(w);
        return st;
    }
    *out = w;
    return SY_OK;
}

sy_status render_world_set_cache(render_world *w, const char *dir, sy_error *err)
{
    char *copy = NULL;
    if (dir && dir[0] && !(copy = sy_strdup(dir))) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    render_terrain_set_cache(w->terrain, copy);
    sy_free(w->cache_dir);
    w->cache_dir = copy;
    return SY_OK;
}

sy_status render_world_set_plants(render_world *w, const veg_species *const *species, int count, sy_error *err)
{
    _entry e;
    _enter(w, &e);
    render_forest_destroy(w->forest);
    w->forest = NULL;
    sy_status st = count > 0 ? render_forest_create(species, count, w->cache_dir, &w->forest, err) : SY_OK;
    _leave(&e);
    return st;
}

void render_world_destroy(render_world *w)
{
    if (!w) return;
    const render_gl_table *prev = render_gl_bind(&w->gl);
    render_forest_destroy(w->forest);
    render_sky_destroy(&w->sky);
    render_terrain_destroy(w->terrain);
    render_gl_bind(prev == &w->gl ? NULL : prev);
    sy_free(w->cache_dir);
    sy_free(w);
}

static void _direction(float yaw_deg, float pitch_deg, vec3 out)
{
    float yaw = glm_rad(yaw_deg), pitch = glm_rad(pitch_deg);
    out[0] = sinf(yaw) * cosf(pitch);
    out[1] = sinf(pitch);
    out[2] = -cosf(yaw) * cosf(pitch);
}

/* What follows from the view and projection alone, with the light. */
static void _frame_state(const render_world *w, const float view[16], const float proj[16], const render_frame_desc *frame,
                         render_frame_state *fs)
{
    const terrain_heightfield *hf = w->hf;
    memset(fs, 0, sizeof *fs);
    mat4 v, p, vp, inv, inv_view;
    memcpy(v, view, sizeof v);
    memcpy(p, proj, sizeof p);
    glm_mat4_mul(p, v, vp);
    glm_mat4_inv(vp, inv);
    glm_mat4_inv(v, inv_view);
    memcpy(fs->view_proj, vp, sizeof fs->view_proj);
    memcpy(fs->inv_view_proj, inv, sizeof fs->inv_view_proj);
    vec4 planes[6];
    glm_frustum_planes(vp, planes);
    memcpy(fs->planes, planes, sizeof fs->planes);
    for (int k = 0; k < 3; k++) fs->eye[k] = inv_view[3][k];
    /* proj[1][1] is 1 / tan(fov_y / 2) for any perspective projection. */
    fs->px_per_m = 0.5f * (float)frame->height * p[1][1];
    fs->perspective = p[3][3] == 0.0f && p[2][3] != 0.0f;
    render_frame_light(frame, fmaxf(hf->size_x, hf->size_z), fs);
    /* From high above, the ground below stays in sight. */
    fs->fog_end = fmaxf(fs->fog_end, 2.0f * (fs->eye[1] - hf->h_min));
}

void render_frame_light(const render_frame_desc *frame, float extent, render_frame_state *fs)
{
    float az = frame->sun_azimuth_deg, el = frame->sun_elevation_deg;
    if (az == 0.0f && el == 0.0f) az = 205.0f, el = 34.0f;
    vec3 sun;
    _direction(az, el, sun);
    memcpy(fs->sun_dir, sun, sizeof fs->sun_dir);
    const float sun_color[3] = {1.00f, 0.90f, 0.76f};
    const float zenith[3] = {0.11f, 0.25f, 0.58f};
    const float horizon[3] = {0.56f, 0.66f, 0.78f};
    memcpy(fs->sun_color, sun_color, sizeof sun_color);
    memcpy(fs->sky_zenith, zenith, sizeof zenith);
    memcpy(fs->sky_horizon, horizon, sizeof horizon);
    /* Haze that takes about a third of the light over the terrain's extent:
     * far ridges fade, near ground keeps its colour. It closes over the
     * last stretch before the visibility, so a world of any size costs a
     * frame of what lies within it, not of the whole world. */
    fs->fog_end = frame->visibility_m > 0.0f ? frame->visibility_m : 3000.0f;
    fs->fog_density = 1.0f / (2.2f * fminf(extent, fs->fog_end * (2.0f / 3.0f)));
}

/* One frame's passes, with the world's functions bound. */
static void _draw(render_world *w, const float view[16], const float proj[16], const render_frame_desc *frame,
                  unsigned what, render_stats *stats)
{
    render_frame_state fs;
    _frame_state(w, view, proj, frame, &fs);
    /* Until the ground's light has caught up with a new sun, the whole
     * frame (ground, plants, sky) keeps the sun it was baked for. */
    float baked[3];
    if (frame->relight_over_frames && (what & RENDER_DRAW_TERRAIN) &&
        !render_terrain_relight_step(w->terrain, fs.sun_dir, 0.020, baked))
        memcpy(fs.sun_dir, baked, sizeof fs.sun_dir);
    float fov_y = 2.0f * atanf(1.0f / proj[5]);
    if (stats) memset(stats, 0, sizeof *stats);
    /* What the passes take for granted, whatever the host left. */
    rgl.Disable(GL_BLEND);
    rgl.Disable(GL_STENCIL_TEST);
    rgl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    rgl.DepthMask(GL_TRUE);
    rgl.PolygonMode(GL_FRONT_AND_BACK, GL_FILL);
    rgl.Enable(GL_DEPTH_TEST);
    rgl.DepthFunc(GL_LESS);
    if (what & RENDER_DRAW_CLEAR) {
        rgl.ClearColor(0, 0, 0, 1);
        rgl.ClearDepth(1.0);
        rgl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    }
    int terrain = (what & RENDER_DRAW_TERRAIN) != 0;
    int plants = (what & RENDER_DRAW_PLANTS) && w->forest && (frame->plants || frame->ground);
    /* Over a host's own ground there is no canopy layer to hand the far
     * forest to: the plants go on to the visibility as impostors. */
    fs.no_canopy = !terrain;
    /* The ground first, with the plants' far field. The flush sends it to
     * the rasteriser, which on a software renderer shades it on its own
     * threads while this one chooses the plants and transforms them. */
    if (terrain) {
        float band[2] = {0.0f, 0.0f};
        if (plants) {
            render_light_maps light = render_terrain_light_maps(w->terrain, &fs);
            render_forest_far_field(w->forest, &fs, frame, w->hf, &light);
        }
        render_terrain_set_canopy(w->terrain, plants ? render_forest_canopy(w->forest, band) : 0, band);
        render_terrain_draw(w->terrain, &fs, frame, fov_y, stats);
        fs.horizon = render_terrain_horizon(w->terrain);
        rgl.Flush();
    }
    if (plants) render_forest_draw(w->forest, &fs, frame, render_terrain_light_texture(w->terrain, &fs), w->hf, stats);
    /* Last, so that only what the ground and the plants left open is shaded. */
    if (what & RENDER_DRAW_SKY) render_sky_draw(&w->sky, &fs);
}

void render_world_draw_view(render_world *w, const float view[16], const float proj[16],
                            const render_frame_desc *frame, unsigned what, render_stats *stats)
{
    _entry e;
    _enter(w, &e);
    _draw(w, view, proj, frame, what, stats);
    _leave(&e);
}

void render_camera_matrices(const render_camera *cam, const terrain_heightfield *hf, int width, int height,
                            const render_frame_desc *frame, float view[16], float proj[16])
{
    float fov_y = glm_rad(cam->fov_y_deg > 0 ? cam->fov_y_deg : 50.0f);
    vec3 eye = {cam->eye[0], cam->eye[1], cam->eye[2]}, fwd, target, up = {0, 1, 0};
    _direction(cam->yaw_deg, cam->pitch_deg, fwd);
    glm_vec3_add(eye, fwd, target);
    if (fabsf(fwd[1]) > 0.999f) up[0] = 0, up[1] = 0, up[2] = fwd[1] > 0 ? 1.0f : -1.0f;
    mat4 v, p;
    glm_lookat(eye, target, up, v);
    float extent = fmaxf(hf->size_x, hf->size_z);
    float above = cam->eye[1] - terrain_height(hf, cam->eye[0], cam->eye[2]);
    float near_m = glm_clamp(0.25f * above, 0.2f, 50.0f);
    render_frame_state light;
    render_frame_light(frame, extent, &light);
    /* Nothing is drawn past the haze (never nearer than twice the eye's
     * height over the lowest ground): the far plane culls it. */
    float fog_end = fmaxf(light.fog_end, 2.0f * (cam->eye[1] - hf->h_min));
    float far_m = fminf(fmaxf(3.0f * extent, 4.0f * (hf->h_max - hf->h_min)), fog_end);
    glm_perspective(fov_y, (float)width / (float)height, near_m, far_m, p);
    memcpy(view, v, 16 * sizeof(float));
    memcpy(proj, p, 16 * sizeof(float));
}

void render_world_draw(render_world *w, const render_camera *cam, const render_frame_desc *frame,
                       render_stats *stats)
{
    float view[16], proj[16];
    render_camera_matrices(cam, w->hf, frame->width, frame->height, frame, view, proj);
    _entry e;
    _enter(w, &e);
    rgl.Viewport(0, 0, frame->width, frame->height);
    _draw(w, view, proj, frame, RENDER_DRAW_ALL, stats);
    _leave(&e);
}
