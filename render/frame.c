#include "world_internal.h"

#include <math.h>
#include <string.h>

#include <cglm/cglm.h>

struct render_world {
    const terrain_heightfield *hf;
    render_sky sky;
    render_terrain *terrain;
    render_forest *forest;
};

sy_status render_world_create(const terrain_heightfield *hf, const terrain_chunks *chunks,
                              render_world **out, sy_error *err)
{
    *out = NULL;
    render_world *w = sy_calloc(1, sizeof *w);
    if (!w) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    w->hf = hf;
    sy_status st = render_sky_create(&w->sky, err);
    if (st == SY_OK) st = render_terrain_create(hf, chunks, &w->terrain, err);
    if (st) {
        render_world_destroy(w);
        return st;
    }
    *out = w;
    return SY_OK;
}

sy_status render_world_set_plants(render_world *w, const veg_species *const *species, int count, sy_error *err)
{
    render_forest_destroy(w->forest);
    w->forest = NULL;
    if (count <= 0) return SY_OK;
    return render_forest_create(species, count, &w->forest, err);
}

void render_world_destroy(render_world *w)
{
    if (!w) return;
    render_forest_destroy(w->forest);
    render_sky_destroy(&w->sky);
    render_terrain_destroy(w->terrain);
    sy_free(w);
}

static void _direction(float yaw_deg, float pitch_deg, vec3 out)
{
    float yaw = glm_rad(yaw_deg), pitch = glm_rad(pitch_deg);
    out[0] = sinf(yaw) * cosf(pitch);
    out[1] = sinf(pitch);
    out[2] = -cosf(yaw) * cosf(pitch);
}

static void _frame_state(const render_world *w, const render_camera *cam, const render_frame_desc *frame,
                         float fov_y, render_frame_state *fs)
{
    const terrain_heightfield *hf = w->hf;
    memset(fs, 0, sizeof *fs);
    vec3 eye = {cam->eye[0], cam->eye[1], cam->eye[2]}, fwd, target, up = {0, 1, 0};
    _direction(cam->yaw_deg, cam->pitch_deg, fwd);
    glm_vec3_add(eye, fwd, target);
    if (fabsf(fwd[1]) > 0.999f) up[0] = 0, up[1] = 0, up[2] = fwd[1] > 0 ? 1.0f : -1.0f;
    mat4 view, proj, vp, inv;
    glm_lookat(eye, target, up, view);
    float extent = fmaxf(hf->size_x, hf->size_z);
    float above = cam->eye[1] - terrain_height(hf, cam->eye[0], cam->eye[2]);
    float near_m = glm_clamp(0.25f * above, 0.2f, 50.0f);
    render_frame_light(frame, extent, fs);
    /* From high above, the ground below stays in sight. */
    fs->fog_end = fmaxf(fs->fog_end, 2.0f * (cam->eye[1] - hf->h_min));
    /* Nothing is drawn past the haze: the far plane culls it. */
    float far_m = fminf(fmaxf(3.0f * extent, 4.0f * (hf->h_max - hf->h_min)), fs->fog_end);
    glm_perspective(fov_y, (float)frame->width / (float)frame->height, near_m, far_m, proj);
    glm_mat4_mul(proj, view, vp);
    glm_mat4_inv(vp, inv);
    memcpy(fs->view_proj, vp, sizeof fs->view_proj);
    memcpy(fs->inv_view_proj, inv, sizeof fs->inv_view_proj);
    vec4 planes[6];
    glm_frustum_planes(vp, planes);
    memcpy(fs->planes, planes, sizeof fs->planes);
    memcpy(fs->eye, cam->eye, sizeof fs->eye);
    fs->px_per_m = (float)frame->height / (2.0f * tanf(0.5f * fov_y));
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

void render_world_draw(render_world *w, const render_camera *cam, const render_frame_desc *frame,
                       render_stats *stats)
{
    float fov_y = glm_rad(cam->fov_y_deg > 0 ? cam->fov_y_deg : 50.0f);
    render_frame_state fs;
    _frame_state(w, cam, frame, fov_y, &fs);
    rgl.Viewport(0, 0, frame->width, frame->height);
    rgl.ClearColor(0, 0, 0, 1);
    rgl.ClearDepth(1.0);
    rgl.Enable(GL_DEPTH_TEST);
    rgl.DepthFunc(GL_LESS);
    rgl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    if (stats) memset(stats, 0, sizeof *stats);
    /* The ground first, with the plants' far field. The flush sends it to
     * the rasteriser, which on a software renderer shades it on its own
     * threads while this one chooses the plants and transforms them. */
    int plants = w->forest && (frame->plants || frame->ground);
    float band[2] = {0.0f, 0.0f};
    if (plants) render_forest_far_field(w->forest, &fs, frame, w->hf);
    render_terrain_set_canopy(w->terrain, plants ? render_forest_canopy(w->forest, band) : 0, band);
    render_terrain_draw(w->terrain, &fs, frame, fov_y, stats);
    rgl.Flush();
    if (plants) render_forest_draw(w->forest, &fs, frame, render_terrain_light_texture(w->terrain), w->hf, stats);
    /* Last, so that only what the ground and the plants left open is shaded. */
    render_sky_draw(&w->sky, &fs);
}
