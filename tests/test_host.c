/* sylva inside a host's own GL context, as a game uses it: the host's GL
 * state comes back as it was, a host's camera draws what sylva's camera
 * draws, two worlds in one context draw what one draws, and the forest can
 * be drawn over a host's own ground. */
#include "../examples/host_gl.h"

#include <math.h>
#include <stdlib.h>

#include "test.h"

#define W 192
#define H 108

static host_headless host;
static scene sc;
static int ready;

static void close_all(void)
{
    scene_free(&sc);
    host_headless_close(&host);
}

static int setup(void)
{
    if (ready) return ready > 0;
    ready = -1;
    if (!host_headless_open(&host, W, H) || !render_gl_load(host_egl_proc)) {
        fprintf(stderr, "no headless EGL context here\n");
        return 0;
    }
    static const char *const sets[] = {"terrain.size_x_m=768", "terrain.size_z_m=768", "terrain.resolution=257"};
    sy_error e = {0};
    if (scene_open(NULL, sets, 3, &sc, &e)) {
        fprintf(stderr, "scene: %s\n", e.msg);
        return 0;
    }
    atexit(close_all);
    ready = 1;
    return 1;
}

static render_world *make_world(void)
{
    sy_error e = {0};
    render_world *w = NULL;
    if (render_world_create(&sc.terrain, &sc.chunks, &w, &e) ||
        render_world_set_plants(w, (const veg_species *const *)sc.species, sc.species_count, &e)) {
        fprintf(stderr, "world: %s\n", e.msg);
        render_world_destroy(w);
        return NULL;
    }
    return w;
}

static render_camera view_of(void)
{
    terrain_view v;
    terrain_suggest_view(&sc.terrain, &v);
    return (render_camera){{v.eye[0], v.eye[1], v.eye[2]}, v.yaw_deg, v.pitch_deg, 0};
}

static render_frame_desc frame_of(void)
{
    return (render_frame_desc){.width = W, .height = H, .sun_azimuth_deg = 200, .sun_elevation_deg = 35,
                               .plants = sc.store, .ground = sc.ground, .lod_scale = 720.0f / H};
}

static int same(const sy_image *a, const sy_image *b)
{
    return memcmp(a->pixels, b->pixels, (size_t)W * H * 4) == 0;
}

/* Distinct colours in a picture, up to 64: a blank one has one. */
static int colours(const sy_image *img)
{
    unsigned seen[64];
    int n = 0;
    for (size_t k = 0; k < (size_t)W * H && n < 64; k++) {
        const unsigned char *p = img->pixels + 4 * k;
        unsigned c = (unsigned)p[0] << 16 | (unsigned)p[1] << 8 | p[2];
        int found = 0;
        for (int j = 0; j < n && !found; j++) found = seen[j] == c;
        if (!found) seen[n++] = c;
    }
    return n;
}

typedef struct {
    GLint program, vao, buffer, active, tex[4], viewport[4], scissor[4], depth_func, cull_mode, front_face, polygon[2];
    GLint unpack, pack;
    GLint draw_fbo, read_fbo;
    GLboolean blend, scissor_on, cull, depth_test, depth_mask, color_mask[4];
    GLfloat clear[4], clear_depth;
} host_state;

static void query(host_state *s)
{
    memset(s, 0, sizeof *s);
    hgl.GetIntegerv(GL_CURRENT_PROGRAM, &s->program);
    hgl.GetIntegerv(GL_VERTEX_ARRAY_BINDING, &s->vao);
    hgl.GetIntegerv(GL_ARRAY_BUFFER_BINDING, &s->buffer);
    hgl.GetIntegerv(GL_ACTIVE_TEXTURE, &s->active);
    for (int k = 0; k < 4; k++) {
        hgl.ActiveTexture(GL_TEXTURE0 + (GLenum)k);
        hgl.GetIntegerv(GL_TEXTURE_BINDING_2D, &s->tex[k]);
    }
    hgl.ActiveTexture((GLenum)s->active);
    hgl.GetIntegerv(GL_VIEWPORT, s->viewport);
    hgl.GetIntegerv(GL_SCISSOR_BOX, s->scissor);
    hgl.GetIntegerv(GL_DEPTH_FUNC, &s->depth_func);
    hgl.GetIntegerv(GL_CULL_FACE_MODE, &s->cull_mode);
    hgl.GetIntegerv(GL_FRONT_FACE, &s->front_face);
    hgl.GetIntegerv(GL_POLYGON_MODE, s->polygon);
    hgl.GetIntegerv(GL_UNPACK_ALIGNMENT, &s->unpack);
    hgl.GetIntegerv(GL_PACK_ALIGNMENT, &s->pack);
    hgl.GetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &s->draw_fbo);
    hgl.GetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &s->read_fbo);
    s->blend = hgl.IsEnabled(GL_BLEND);
    s->scissor_on = hgl.IsEnabled(GL_SCISSOR_TEST);
    s->cull = hgl.IsEnabled(GL_CULL_FACE);
    s->depth_test = hgl.IsEnabled(GL_DEPTH_TEST);
    hgl.GetBooleanv(GL_DEPTH_WRITEMASK, &s->depth_mask);
    hgl.GetBooleanv(GL_COLOR_WRITEMASK, s->color_mask);
    hgl.GetFloatv(GL_COLOR_CLEAR_VALUE, s->clear);
    hgl.GetFloatv(GL_DEPTH_CLEAR_VALUE, &s->clear_depth);
}

/* A host's state, unlike sylva's own in every piece it names, survives
 * making a world, a whole frame and a plants-only pass; and the frame is
 * really drawn. */
static int t_host_state_is_kept(void)
{
    REQUIRE(setup());
    static const char *vs = "#version 330 core\nvoid main() { gl_Position = vec4(0.0); }\n";
    static const char *fs = "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n";
    GLuint prog = hgl.CreateProgram(), s1 = hgl.CreateShader(GL_VERTEX_SHADER), s2 = hgl.CreateShader(GL_FRAGMENT_SHADER);
    hgl.ShaderSource(s1, 1, &vs, NULL);
    hgl.ShaderSource(s2, 1, &fs, NULL);
    hgl.CompileShader(s1);
    hgl.CompileShader(s2);
    hgl.AttachShader(prog, s1);
    hgl.AttachShader(prog, s2);
    hgl.LinkProgram(prog);
    GLuint vao, buf, tex[4];
    hgl.GenVertexArrays(1, &vao);
    hgl.GenBuffers(1, &buf);
    hgl.GenTextures(4, tex);
    for (int k = 0; k < 4; k++) {
        hgl.ActiveTexture(GL_TEXTURE0 + (GLenum)k);
        hgl.BindTexture(GL_TEXTURE_2D, tex[k]);
    }
    hgl.ActiveTexture(GL_TEXTURE2);
    hgl.UseProgram(prog);
    hgl.BindVertexArray(vao);
    hgl.BindBuffer(GL_ARRAY_BUFFER, buf);
    hgl.Enable(GL_BLEND);
    hgl.Enable(GL_SCISSOR_TEST);
    hgl.Scissor(0, 0, W, H);
    hgl.Enable(GL_CULL_FACE);
    hgl.CullFace(GL_FRONT);
    hgl.FrontFace(GL_CW);
    hgl.DepthFunc(GL_GEQUAL);
    hgl.DepthMask(GL_FALSE);
    hgl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_FALSE);
    hgl.ClearColor(0.1f, 0.2f, 0.3f, 0.4f);
    hgl.ClearDepth(0.75);
    hgl.PixelStorei(GL_UNPACK_ALIGNMENT, 2);
    hgl.PixelStorei(GL_PACK_ALIGNMENT, 8);
    hgl.Viewport(0, 0, W, H);
    host_state before, after;
    query(&before);
    /* Making a world (uploads, the impostors' bake) keeps it too. */
    render_world *w = make_world();
    REQUIRE(w);
    query(&after);
    CHECK_MSG(memcmp(&before, &after, sizeof before) == 0, "the host's GL state changed as a world was made");

    render_camera cam = view_of();
    render_frame_desc f = frame_of();
    float view[16], proj[16];
    render_camera_matrices(&cam, &sc.terrain, W, H, &f, view, proj);
    render_stats st;
    render_world_draw_view(w, view, proj, &f, RENDER_DRAW_ALL, &st);
    query(&after);
    CHECK_MSG(memcmp(&before, &after, sizeof before) == 0, "the host's GL state changed across a frame");
    CHECK(before.program == (GLint)prog && after.active == GL_TEXTURE2 && after.blend && after.depth_func == GL_GEQUAL &&
          after.cull_mode == GL_FRONT && after.front_face == GL_CW);
    CHECK(st.terrain_triangles > 0 && st.plants[0] + st.plants[1] + st.plants[2] > 0);
    render_world_draw_view(w, view, proj, &f, RENDER_DRAW_PLANTS, &st);
    query(&after);
    CHECK_MSG(memcmp(&before, &after, sizeof before) == 0, "the host's GL state changed across a plants-only pass");
    /* What the host set is what sylva draws with no more: put the usual
     * state back and look at the frame. */
    hgl.Disable(GL_BLEND);
    hgl.Disable(GL_SCISSOR_TEST);
    hgl.Disable(GL_CULL_FACE);
    hgl.CullFace(GL_BACK);
    hgl.FrontFace(GL_CCW);
    hgl.DepthFunc(GL_LESS);
    hgl.DepthMask(GL_TRUE);
    hgl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    hgl.PixelStorei(GL_PACK_ALIGNMENT, 4);
    sy_image img = {0};
    REQUIRE(host_headless_read(&host, &img));
    CHECK_MSG(colours(&img) >= 64, "the frame has %d colours", colours(&img));
    sy_image_free(&img);
    hgl.UseProgram(0);
    hgl.BindVertexArray(0);
    hgl.DeleteProgram(prog);
    hgl.DeleteShader(s1);
    hgl.DeleteShader(s2);
    hgl.DeleteVertexArrays(1, &vao);
    hgl.DeleteBuffers(1, &buf);
    hgl.DeleteTextures(4, tex);
    hgl.ActiveTexture(GL_TEXTURE0);
    render_world_destroy(w);
    return 0;
}

static int draw_view(render_world *w, unsigned what, sy_image *out, render_stats *st)
{
    render_camera cam = view_of();
    render_frame_desc f = frame_of();
    float view[16], proj[16];
    render_camera_matrices(&cam, &sc.terrain, W, H, &f, view, proj);
    hgl.Viewport(0, 0, W, H);
    if (!(what & RENDER_DRAW_CLEAR)) {
        hgl.ClearColor(0, 0, 0, 1);
        hgl.ClearDepth(1.0);
        hgl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    }
    render_world_draw_view(w, view, proj, &f, what, st);
    return host_headless_read(&host, out);
}

/* The host's matrices draw exactly the picture of sylva's own camera; two
 * worlds in one context each draw the same as one alone, and one going
 * away leaves the other drawing as before. */
static int t_views_and_worlds_agree(void)
{
    REQUIRE(setup());
    render_world *a = make_world(), *b = make_world();
    REQUIRE(a && b);
    render_stats st;
    sy_image own = {0}, alone = {0}, other = {0}, after = {0};
    render_camera cam = view_of();
    render_frame_desc f = frame_of();
    render_world_draw(a, &cam, &f, &st);
    REQUIRE(host_headless_read(&host, &own));
    REQUIRE(draw_view(a, RENDER_DRAW_ALL, &alone, &st));
    CHECK_MSG(same(&own, &alone), "render_world_draw and render_world_draw_view of its matrices differ");
    REQUIRE(draw_view(b, RENDER_DRAW_ALL, &other, &st));
    CHECK_MSG(same(&alone, &other), "a second world draws a different picture");
    render_world_destroy(b);
    REQUIRE(draw_view(a, RENDER_DRAW_ALL, &after, &st));
    CHECK_MSG(same(&alone, &after), "a world draws differently after another is destroyed");
    sy_image_free(&own);
    sy_image_free(&alone);
    sy_image_free(&other);
    sy_image_free(&after);
    render_world_destroy(a);
    return 0;
}

/* Without sylva's ground the plants still stand (on the host's depth)
 * and go on past where the canopy layer would have taken over; only the
 * sky and no ground is drawn where there are none. */
static int t_plants_over_a_host_ground(void)
{
    REQUIRE(setup());
    render_world *w = make_world();
    REQUIRE(w);
    render_stats full, plants, sky;
    sy_image a = {0}, b = {0}, c = {0};
    REQUIRE(draw_view(w, RENDER_DRAW_ALL, &a, &full));
    REQUIRE(draw_view(w, RENDER_DRAW_PLANTS | RENDER_DRAW_SKY, &b, &plants));
    REQUIRE(draw_view(w, RENDER_DRAW_SKY, &c, &sky));
    size_t n_full = full.plants[0] + full.plants[1] + full.plants[2];
    size_t n_plants = plants.plants[0] + plants.plants[1] + plants.plants[2];
    CHECK(plants.terrain_triangles == 0 && sky.terrain_triangles == 0);
    CHECK_MSG(n_plants >= n_full, "%zu plants over a host's ground, %zu over sylva's", n_plants, n_full);
    CHECK(sky.plants[0] + sky.plants[1] + sky.plants[2] == 0);
    /* Plants cover some of what would otherwise be sky. */
    size_t covered = 0;
    for (size_t k = 0; k < (size_t)W * H; k++) covered += memcmp(b.pixels + 4 * k, c.pixels + 4 * k, 3) != 0;
    CHECK_MSG(covered > (size_t)W * H / 50, "plants cover %zu of %d pixels", covered, W * H);
    printf("plants over a host's ground: %zu drawn (%zu with sylva's ground), covering %.1f%% of the picture\n",
           n_plants, n_full, 100.0 * (double)covered / (W * H));
    sy_image_free(&a);
    sy_image_free(&b);
    sy_image_free(&c);
    render_world_destroy(w);
    return 0;
}

static size_t group_of(float x, float z, int species, void *user)
{
    return user ? wind_group_index(user, x, z, species) : 0;
}

/* A program with its own renderer asks sylva's selection itself, from its
 * own frustum (examples/own_renderer.c): it gets the plants, levels and
 * wind groups sylva's renderer draws for the same matrices. */
static int t_plain_data_agrees(void)
{
    REQUIRE(setup());
    render_world *w = make_world();
    REQUIRE(w);
    render_camera cam = view_of();
    render_frame_desc f = frame_of();
    f.wind = sc.wind;
    float view[16], proj[16], vp[16];
    render_camera_matrices(&cam, &sc.terrain, W, H, &f, view, proj);
    render_stats st;
    hgl.Viewport(0, 0, W, H);
    render_world_draw_view(w, view, proj, &f, RENDER_DRAW_CLEAR | RENDER_DRAW_PLANTS, &st);
    /* The program's side: plain C on plain data. */
    for (int c = 0; c < 4; c++)
        for (int r = 0; r < 4; r++) {
            float sum = 0;
            for (int k = 0; k < 4; k++) sum += proj[k * 4 + r] * view[c * 4 + k];
            vp[c * 4 + r] = sum;
        }
    veg_view vv = {.lod_scale = f.lod_scale, .px_per_m = 0.5f * (float)H * proj[5]};
    memcpy(vv.eye, cam.eye, sizeof vv.eye);
    for (int p = 0; p < 6; p++) { /* Gribb and Hartmann: rows of vp, added or subtracted */
        int row = p / 2;
        float sign = p % 2 ? -1.0f : 1.0f, len = 0;
        for (int k = 0; k < 4; k++) vv.planes[p][k] = vp[k * 4 + 3] + sign * vp[k * 4 + row];
        for (int k = 0; k < 3; k++) len += vv.planes[p][k] * vv.planes[p][k];
        for (int k = 0; k < 4; k++) vv.planes[p][k] /= sqrtf(len);
    }
    veg_lod_policy policy = {0};
    veg_lod_policy_defaults(&policy);
    policy.canopy_px = -1.0f;
    size_t nground = 0;
    const veg_instance *ground = NULL;
    veg_selection sel = {0};
    sy_error e = {0};
    REQUIRE(veg_ground_cache_gather(sc.ground, cam.eye[0], cam.eye[2], veg_ground_reach(&policy, &vv), &ground, &nground,
                                    &e) == SY_OK);
    REQUIRE(veg_select(sc.store, (const veg_species *const *)sc.species, sc.species_count, &vv, &policy, ground, nground,
                       group_of, sc.wind, &sel, &e) == SY_OK);
    size_t per_level[3] = {0, 0, 0}, bad_group = 0;
    for (size_t b = 0; b < (size_t)sc.species_count * VEG_MAX_VARIANTS * VEG_LODS; b++) per_level[b % VEG_LODS] += sel.n[b];
    for (size_t k = 0; k < sel.count; k++) bad_group += (size_t)sel.items[k].group >= wind_field_group_count(sc.wind);
    printf("plain data: %zu LOD0, %zu LOD1, %zu impostors; the renderer drew %zu, %zu, %zu\n", per_level[0], per_level[1],
           per_level[2], st.plants[0], st.plants[1], st.plants[2]);
    for (int l = 0; l < 3; l++) CHECK_MSG(per_level[l] == st.plants[l], "level %d: %zu selected, %zu drawn", l, per_level[l], st.plants[l]);
    CHECK(sel.count > 0 && bad_group == 0);
    veg_selection_free(&sel);
    render_world_destroy(w);
    return 0;
}

/* The height query agrees with the ground sylva draws: pixels of a frame
 * of bare terrain, taken back to the world through the host's depth buffer
 * and matrices, lie on terrain_height within the drawn mesh's error (its
 * pixel error at that distance) and the depth buffer's own steps. */
static int t_height_query_matches_the_drawn_ground(void)
{
    REQUIRE(setup());
    render_world *w = make_world();
    REQUIRE(w);
    render_camera cam = view_of();
    render_frame_desc f = {.width = W, .height = H, .sun_azimuth_deg = 200, .sun_elevation_deg = 35};
    float view[16], proj[16];
    render_camera_matrices(&cam, &sc.terrain, W, H, &f, view, proj);
    render_stats st;
    hgl.Viewport(0, 0, W, H);
    render_world_draw_view(w, view, proj, &f, RENDER_DRAW_CLEAR | RENDER_DRAW_TERRAIN, &st);
    /* The multisampled depth, resolved into a plain buffer the host reads. */
    GLuint fbo, depth;
    hgl.GenFramebuffers(1, &fbo);
    hgl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    hgl.GenRenderbuffers(1, &depth);
    hgl.BindRenderbuffer(GL_RENDERBUFFER, depth);
    hgl.RenderbufferStorageMultisample(GL_RENDERBUFFER, 0, GL_DEPTH_COMPONENT24, W, H);
    hgl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
    REQUIRE(hgl.CheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE);
    hgl.BindFramebuffer(GL_READ_FRAMEBUFFER, host.fbo);
    hgl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo);
    hgl.BlitFramebuffer(0, 0, W, H, 0, 0, W, H, GL_DEPTH_BUFFER_BIT, GL_NEAREST);
    hgl.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
    float *z = malloc((size_t)W * H * sizeof *z);
    REQUIRE(z);
    hgl.PixelStorei(GL_PACK_ALIGNMENT, 4);
    hgl.ReadPixels(0, 0, W, H, GL_DEPTH_COMPONENT, GL_FLOAT, z);
    CHECK(hgl.GetError() == GL_NO_ERROR);
    hgl.BindFramebuffer(GL_FRAMEBUFFER, host.fbo);
    hgl.DeleteFramebuffers(1, &fbo);
    hgl.DeleteRenderbuffers(1, &depth);
    /* The inverse of proj * view, by cofactors: plain C as a host has it. */
    double m[16], inv[16];
    for (int c = 0; c < 4; c++)
        for (int r = 0; r < 4; r++) {
            double sum = 0;
            for (int k = 0; k < 4; k++) sum += (double)proj[k * 4 + r] * view[c * 4 + k];
            m[c * 4 + r] = sum;
        }
    for (int i = 0; i < 16; i++) {
        int r = i % 4, c = i / 4; /* inv[c][r] = cofactor of m[r][c] / det */
        double sub[9];
        int n = 0;
        for (int cc = 0; cc < 4; cc++)
            for (int rr = 0; rr < 4; rr++)
                if (cc != r && rr != c) sub[n++] = m[cc * 4 + rr];
        double det3 = sub[0] * (sub[4] * sub[8] - sub[5] * sub[7]) - sub[3] * (sub[1] * sub[8] - sub[2] * sub[7]) +
                      sub[6] * (sub[1] * sub[5] - sub[2] * sub[4]);
        inv[i] = ((r + c) % 2 ? -1.0 : 1.0) * det3;
    }
    double det = 0;
    for (int k = 0; k < 4; k++) det += m[k * 4] * inv[k];
    REQUIRE(fabs(det) > 0);
    for (int k = 0; k < 16; k++) inv[k] /= det;
    size_t seen = 0, off = 0;
    double worst = 0;
    float px_per_m = 0.5f * (float)H * proj[5];
    for (int y = 2; y < H; y += 5)
        for (int x = 2; x < W; x += 5) {
            float d = z[(size_t)y * W + (size_t)x];
            if (!(d < 1.0f)) continue; /* sky */
            double ndc[4] = {(x + 0.5) / W * 2 - 1, (y + 0.5) / H * 2 - 1, 2.0 * d - 1, 1}, p[4] = {0, 0, 0, 0};
            for (int r = 0; r < 4; r++)
                for (int k = 0; k < 4; k++) p[r] += inv[k * 4 + r] * ndc[k];
            double wx = p[0] / p[3], wy = p[1] / p[3], wz = p[2] / p[3];
            if (wx < 0 || wz < 0 || wx > sc.terrain.size_x || wz > sc.terrain.size_z) continue;
            double dist = sqrt((wx - cam.eye[0]) * (wx - cam.eye[0]) + (wy - cam.eye[1]) * (wy - cam.eye[1]) +
                               (wz - cam.eye[2]) * (wz - cam.eye[2]));
            /* The mesh may stand off the full-detail ground by its pixel
             * error; a depth step at that distance moves the point along
             * the ray; and the sample the depth came from may lie anywhere
             * in the pixel, whose patch of ground grows as the view grazes
             * it, and rises with the slope across it. */
            float n[3];
            terrain_normal(&sc.terrain, (float)wx, (float)wz, n);
            double ray[3] = {(wx - cam.eye[0]) / dist, (wy - cam.eye[1]) / dist, (wz - cam.eye[2]) / dist};
            double facing = fmax(fabs(ray[0] * n[0] + ray[1] * n[1] + ray[2] * n[2]), 0.05);
            double rise = sqrt(n[0] * n[0] + n[2] * n[2]) / fmax(n[1], 0.05);
            double pixel_m = dist / px_per_m;
            double allowed = st.terrain_error_px * pixel_m + pixel_m / facing * rise + 4e-7 * dist * dist + 0.05;
            double dy = fabs(wy - terrain_height(&sc.terrain, (float)wx, (float)wz));
            worst = fmax(worst, dy / allowed);
            off += dy > allowed;
            seen++;
        }
    printf("height query against the drawn ground: %zu pixels, %zu off, worst %.2f of the allowance (error %.2f px)\n",
           seen, off, worst, (double)st.terrain_error_px);
    CHECK_MSG(seen > (size_t)(W / 5) * (H / 5) / 3, "only %zu ground pixels", seen);
    CHECK_MSG(off == 0, "%zu of %zu pixels off the height query (worst %.2fx)", off, seen, worst);
    free(z);
    render_world_destroy(w);
    return 0;
}

TEST_MAIN(TEST(t_host_state_is_kept), TEST(t_views_and_worlds_agree), TEST(t_plants_over_a_host_ground),
          TEST(t_plain_data_agrees), TEST(t_height_query_matches_the_drawn_ground))
