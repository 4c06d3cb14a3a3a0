#include "world_internal.h"

#include <math.h>
#include <string.h>

#include <cglm/cglm.h>

/* Plants on the GPU: one vertex and index buffer per (variant, LOD) and
 * one mipmapped texture per material, drawn textured, alpha-tested and
 * two-sided, bent by the wind in the vertex shader. The same program and
 * buffers serve the species sheet here and the instanced forest. */

struct render_plant {
    const veg_species *sp;
    GLuint program;
    GLuint vao[VEG_MAX_VARIANTS][2], vbo[VEG_MAX_VARIANTS][2], ibo[VEG_MAX_VARIANTS][2];
    GLuint *textures;
    GLuint ground_vao, ground_vbo, ground_tex;
    render_overlay *overlay; /* the species sheet's labels */
    render_sky sky; /* for the species sheet */
};

/* The bend: each vertex rotates about the horizontal axis through the
 * plant's base by (1 - weight) * angle (length-preserving), or, in the
 * seed's way, blends its rest position with the fully rotated one by its
 * weight. Flutter then shakes leaves along their normals with the local
 * wind. */
const char *render_plant_bend_glsl =
    "uniform int u_bend_linear;\n"
    "vec3 rotate_axis(vec3 p, vec3 k, float a) {\n"
    "    float c = cos(a), s = sin(a);\n"
    "    return p * c + cross(k, p) * s + k * dot(k, p) * (1.0 - c);\n"
    "}\n"
    "vec3 bend(vec3 p, float weight, vec3 axis, float angle) {\n"
    "    if (u_bend_linear != 0) return mix(rotate_axis(p, axis, angle), p, weight);\n"
    "    return rotate_axis(p, axis, (1.0 - weight) * angle);\n"
    "}\n";

/* The plant vertex (veg_vertex) as every plant program reads it; the
 * attribute locations are the ones render_plant binds. */
const char *render_plant_vertex_glsl =
    "layout(location = 0) in vec3 a_pos;\n"
    "layout(location = 1) in vec3 a_normal;\n"
    "layout(location = 2) in vec2 a_uv;\n"
    "layout(location = 3) in vec4 a_wind;\n" /* weight, flutter, phase, ao */
    "layout(location = 7) in vec4 a_color;\n"
    "uniform int u_vertex_color;\n"
    "out vec3 v_color;\n"
    /* A model's vertex colour, linear; white for materials without. */
    "vec3 plant_vertex_color() { return u_vertex_color != 0 ? pow(a_color.rgb, vec3(2.2)) : vec3(1.0); }\n";

static const char *_plant_vs =
    "uniform mat4 u_view_proj;\n"
    "uniform mat4 u_model;\n"
    "uniform vec4 u_bend;\n" /* axis x, axis z, angle, local wind speed */
    "uniform float u_time;\n"
    "out vec3 v_world;\n"
    "out vec3 v_normal;\n"
    "out vec2 v_uv;\n"
    "out float v_ao;\n"
    "void main() {\n"
    "    vec3 axis = vec3(u_bend.x, 0.0, u_bend.y);\n"
    "    vec3 p = bend(a_pos, a_wind.x, axis, u_bend.z);\n"
    "    vec3 n = bend(a_normal, a_wind.x, axis, u_bend.z);\n"
    "    float gust = clamp(u_bend.w / 12.0, 0.0, 1.5);\n"
    "    p += n * a_wind.y * gust * 0.06 * sin(u_time * 7.0 + a_wind.z * 6.2832 + a_pos.y);\n"
    "    vec4 w = u_model * vec4(p, 1.0);\n"
    "    v_world = w.xyz;\n"
    "    v_normal = mat3(u_model) * n;\n"
    "    v_uv = a_uv;\n"
    "    v_ao = a_wind.w;\n"
    "    v_color = plant_vertex_color();\n"
    "    gl_Position = u_view_proj * w;\n"
    "}\n";

/* Shared by every plant program: the dithered crossfade, and the light.
 * A plant dissolving (fade f > 0) keeps the pixels whose dither is under
 * 1 - f; the level appearing in its place (fade -f) takes exactly the
 * others, so halfway the two share the pixels and the plant keeps its
 * coverage (test_forest t_crossfade_between_levels). */
const char *render_plant_crossfade_glsl =
    "float dither() {\n"
    "    return fract(52.9829189 * fract(dot(gl_FragCoord.xy, vec2(0.06711056, 0.00583715))));\n"
    "}\n"
    "void crossfade(float fade) {\n"
    "    if (fade > 0.0 && dither() >= 1.0 - fade) discard;\n"
    "    if (fade < 0.0 && dither() < 1.0 + fade) discard;\n"
    "}\n";
/* The light of a plant, split so the parts that are the same across a
 * triangle or a quad (fog, light through the crown) can be worked out per
 * vertex: plant_air(world) gives the fog colour and amount and the light
 * through foliage seen from the eye; light_plant the lit colour before fog.
 * Foliage wraps light around (a crown is soft) and lets some sun through. */
const char *render_plant_air_glsl =
    "vec4 plant_air(vec3 world, out float through) {\n"
    "    through = max(dot(normalize(world - u_eye), u_sun_dir), 0.0);\n"
    "    through *= through;\n"
    "    through *= through * 0.6;\n"
    "    return air(world);\n"
    "}\n";
const char *render_plant_light_glsl =
    "vec3 light_plant(vec3 albedo, vec3 n, float ao, float shadow, int foliage, float through) {\n"
    "    float ndl = dot(n, u_sun_dir);\n"
    "    float diffuse = foliage != 0 ? max((ndl + 0.35) / 1.35, 0.0) : max(ndl, 0.0);\n"
    "    vec3 sky_amb = mix(u_horizon * 0.5, u_zenith * 1.1, 0.5 + 0.5 * n.y);\n"
    "    return albedo * (u_sun_color * (diffuse + (foliage != 0 ? through : 0.0)) * 2.0 * shadow * (0.4 + 0.6 * ao) +\n"
    "                     sky_amb * ao * 0.9);\n"
    "}\n";

/* A submesh's material in every plant program: the texture's linear
 * colour times the material's, alpha-tested cut-outs discarded. Textures
 * are kept gamma 2 on the GPU (render_upload_texture), so the decode is
 * one multiply, not pow's logarithm and exponential per channel. */
const char *render_plant_material_glsl =
    "uniform sampler2D u_tex;\n"
    "uniform vec3 u_color;\n"
    "uniform int u_cutout;\n"
    "uniform int u_foliage;\n"
    "in vec3 v_color;\n"
    "vec3 plant_albedo(vec2 uv) {\n"
    "    vec4 t = texture(u_tex, uv);\n"
    "    if (u_cutout != 0 && t.a < 0.5) discard;\n"
    "    return t.rgb * t.rgb * u_color * v_color;\n"
    "}\n";

static const char *_plant_fs_main =
    "in vec3 v_world;\n"
    "in vec3 v_normal;\n"
    "in vec2 v_uv;\n"
    "in float v_ao;\n"
    "uniform float u_sun_shadow;\n"
    "out vec4 o_color;\n"
    "void main() {\n"
    "    vec3 albedo = plant_albedo(v_uv);\n"
    "    vec3 n = normalize(v_normal);\n"
    /* Bark faces flip to face the viewer; foliage keeps its crown normal. */
    "    if (u_foliage == 0 && !gl_FrontFacing) n = -n;\n"
    "    float through;\n"
    "    vec4 air = plant_air(v_world, through);\n"
    "    vec3 c = light_plant(albedo, n, v_ao, u_sun_shadow, u_foliage, through);\n"
    "    o_color = vec4(to_display(mix(c, air.rgb, air.a)), 1.0);\n"
    "}\n";

/* Uploads a plant texture (colour gamma 2.2, as images are) with its
 * colour re-encoded gamma 2: v' = v^(2.2/2), whose square is the linear
 * colour. Alpha is kept. */
void render_upload_texture(GLuint tex, const veg_texture *t, int clamp)
{
    unsigned char lut[256];
    for (int v = 0; v < 256; v++) lut[v] = (unsigned char)lrint(255.0 * pow(v / 255.0, 1.1));
    rgl.BindTexture(GL_TEXTURE_2D, tex);
    rgl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    /* Level 0 is the largest: one buffer serves the whole chain. */
    unsigned char *px = sy_malloc((size_t)t->width * (size_t)t->height * 4);
    if (!px) {
        sy_log(SY_LOG_ERROR, "out of memory for a %dx%d plant texture", t->width, t->height);
        return;
    }
    for (int l = 0; l < t->levels; l++) {
        int w = t->width >> l, h = t->height >> l;
        w = w > 0 ? w : 1, h = h > 0 ? h : 1;
        size_t n = (size_t)w * (size_t)h * 4;
        const unsigned char *src = t->pixels + t->offset[l];
        for (size_t k = 0; k < n; k++) px[k] = (k & 3) == 3 ? src[k] : lut[src[k]];
        rgl.TexImage2D(GL_TEXTURE_2D, l, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, px);
    }
    sy_free(px);
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, t->levels - 1);
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    /* Cards span their texture once: clamp, or the far edge bleeds in. */
    GLint wrap = clamp ? GL_CLAMP_TO_EDGE : GL_REPEAT;
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, wrap);
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, wrap);
}

/* veg_vertex as attributes 0-3 and 7 of the bound vertex array and buffer
 * (4-6 are the forest's per-instance data). */
static void _vertex_attribs(void)
{
    GLsizei stride = (GLsizei)sizeof(veg_vertex);
    rgl.EnableVertexAttribArray(0);
    rgl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, (const void *)offsetof(veg_vertex, pos));
    rgl.EnableVertexAttribArray(1);
    rgl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, (const void *)offsetof(veg_vertex, normal));
    rgl.EnableVertexAttribArray(2);
    rgl.VertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride, (const void *)offsetof(veg_vertex, uv));
    rgl.EnableVertexAttribArray(3);
    rgl.VertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, stride, (const void *)offsetof(veg_vertex, weight));
    rgl.EnableVertexAttribArray(7);
    rgl.VertexAttribPointer(7, 4, GL_UNSIGNED_BYTE, GL_TRUE, stride, (const void *)offsetof(veg_vertex, color));
}

static void _upload_mesh(render_plant *p, int v, int l)
{
    const veg_mesh *m = &p->sp->lod[v][l];
    rgl.GenVertexArrays(1, &p->vao[v][l]);
    rgl.GenBuffers(1, &p->vbo[v][l]);
    rgl.GenBuffers(1, &p->ibo[v][l]);
    rgl.BindVertexArray(p->vao[v][l]);
    rgl.BindBuffer(GL_ARRAY_BUFFER, p->vbo[v][l]);
    rgl.BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(m->vertex_count * sizeof(veg_vertex)), m->vertices, GL_STATIC_DRAW);
    rgl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, p->ibo[v][l]);
    rgl.BufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)(m->index_count * sizeof(uint32_t)), m->indices, GL_STATIC_DRAW);
    _vertex_attribs();
    rgl.BindVertexArray(0);
}

sy_status render_plant_create(const veg_species *sp, render_plant **out, sy_error *err)
{
    *out = NULL;
    render_plant *p = sy_calloc(1, sizeof *p);
    if (!p) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    p->sp = sp;
    p->program = render_program("plant", (const char *[]){render_plant_vertex_glsl, render_plant_bend_glsl, _plant_vs, NULL},
                                (const char *[]){render_sky_glsl, render_plant_air_glsl, render_plant_light_glsl,
                                                 render_plant_material_glsl, _plant_fs_main, NULL},
                                err);
    if (p->program && render_overlay_create(&p->overlay, err)) p->overlay = NULL;
    p->textures = sy_calloc((size_t)(sp->material_count ? sp->material_count : 1), sizeof(GLuint));
    int shaders = p->program && p->overlay;
    if (!shaders || !p->textures) {
        render_plant_destroy(p);
        /* A shader that failed has said why. */
        return shaders ? sy_fail(err, SY_ERR_RUNTIME, "out of memory") : SY_ERR_RUNTIME;
    }
    rgl.GenTextures(sp->material_count, p->textures);
    for (int m = 0; m < sp->material_count; m++) render_upload_texture(p->textures[m], &sp->materials[m].texture, sp->materials[m].foliage);
    for (int v = 0; v < sp->variant_count; v++)
        for (int l = 0; l < 2; l++) _upload_mesh(p, v, l);
    *out = p;
    return SY_OK;
}

void render_plant_destroy(render_plant *p)
{
    if (!p) return;
    if (p->program) rgl.DeleteProgram(p->program);
    render_overlay_destroy(p->overlay);
    if (p->textures && p->sp->material_count) rgl.DeleteTextures(p->sp->material_count, p->textures);
    for (int v = 0; v < VEG_MAX_VARIANTS; v++)
        for (int l = 0; l < 2; l++) {
            if (p->vao[v][l]) rgl.DeleteVertexArrays(1, &p->vao[v][l]);
            if (p->vbo[v][l]) rgl.DeleteBuffers(1, &p->vbo[v][l]);
            if (p->ibo[v][l]) rgl.DeleteBuffers(1, &p->ibo[v][l]);
        }
    if (p->ground_vao) rgl.DeleteVertexArrays(1, &p->ground_vao);
    if (p->ground_vbo) rgl.DeleteBuffers(1, &p->ground_vbo);
    if (p->ground_tex) rgl.DeleteTextures(1, &p->ground_tex);
    render_sky_destroy(&p->sky);
    sy_free(p->textures);
    sy_free(p);
}

void render_plant_draw(render_plant *p, const render_frame_state *fs, int variant, int lod, const float model[16],
                       const float bend[4], float time_s, int linear_bend)
{
    GLuint prog = p->program;
    rgl.UseProgram(prog);
    rgl.UniformMatrix4fv(render_uniform(prog, "u_view_proj"), 1, GL_FALSE, fs->view_proj);
    rgl.UniformMatrix4fv(render_uniform(prog, "u_model"), 1, GL_FALSE, model);
    rgl.Uniform4fv(render_uniform(prog, "u_bend"), 1, bend);
    rgl.Uniform1f(render_uniform(prog, "u_time"), time_s);
    rgl.Uniform1i(render_uniform(prog, "u_bend_linear"), linear_bend);
    rgl.Uniform1f(render_uniform(prog, "u_sun_shadow"), 1.0f);
    rgl.Uniform1i(render_uniform(prog, "u_tex"), 0);
    render_sky_set_uniforms(prog, fs);
    rgl.ActiveTexture(GL_TEXTURE0);
    rgl.Disable(GL_CULL_FACE);
    render_plant_draw_raw(p, prog, variant, lod);
}

/* One submesh's material, then its triangles. LOD0 of a one-sided
 * material (closed and wound outward, as the built-in bark's tubes) is
 * drawn with its back faces culled: they lie behind its front ones, yet a
 * software rasteriser pays for every 4x4 block a thin branch's faces
 * cross. LOD1 keeps both sides: simplifying a thin tube can flatten it
 * into a ribbon that is seen from behind. */
static void _submeshes(render_plant *p, GLuint prog, int variant, int lod, GLsizei instances)
{
    const veg_species *sp = p->sp;
    const veg_mesh *m = &sp->lod[variant][lod];
    GLint color = render_uniform(prog, "u_color"), cutout = render_uniform(prog, "u_cutout"),
          foliage = render_uniform(prog, "u_foliage"), vcolor = render_uniform(prog, "u_vertex_color");
    for (int s = 0; s < m->submesh_count; s++) {
        const veg_submesh *sm = &m->submeshes[s];
        const veg_material *mat = &sp->materials[sm->material];
        rgl.BindTexture(GL_TEXTURE_2D, p->textures[sm->material]);
        rgl.Uniform3fv(color, 1, mat->color);
        rgl.Uniform1i(cutout, mat->alpha_cutout);
        rgl.Uniform1i(foliage, mat->foliage);
        rgl.Uniform1i(vcolor, mat->vertex_colors);
        const void *offset = (const void *)((size_t)sm->first_index * sizeof(uint32_t));
        int cull = lod == 0 && !mat->two_sided;
        if (cull) {
            rgl.Enable(GL_CULL_FACE);
            rgl.CullFace(GL_BACK);
            rgl.FrontFace(GL_CCW);
        }
        if (instances) rgl.DrawElementsInstanced(GL_TRIANGLES, (GLsizei)sm->index_count, GL_UNSIGNED_INT, offset, instances);
        else rgl.DrawElements(GL_TRIANGLES, (GLsizei)sm->index_count, GL_UNSIGNED_INT, offset);
        if (cull) rgl.Disable(GL_CULL_FACE);
    }
}

void render_plant_draw_raw(render_plant *p, GLuint program, int variant, int lod)
{
    rgl.ActiveTexture(GL_TEXTURE0);
    rgl.BindVertexArray(p->vao[variant][lod]);
    _submeshes(p, program, variant, lod, 0);
    rgl.BindVertexArray(0);
}

size_t render_plant_draw_instanced(render_plant *p, GLuint program, int variant, int lod, GLuint instance_vbo,
                                   size_t first, size_t count, void (*attrib)(size_t first))
{
    rgl.UseProgram(program);
    rgl.ActiveTexture(GL_TEXTURE0);
    rgl.BindVertexArray(p->vao[variant][lod]);
    rgl.BindBuffer(GL_ARRAY_BUFFER, instance_vbo);
    attrib(first);
    _submeshes(p, program, variant, lod, (GLsizei)count);
    rgl.BindVertexArray(0);
    return veg_mesh_triangles(&p->sp->lod[variant][lod]) * count;
}

/* ---- the species sheet -------------------------------------------------------- */


/* A neutral ground under the sheet's plant: a square of the plant program
 * with a plain texture, so it takes the same light. */
static void _ground(render_plant *p, const render_frame_state *fs, float radius)
{
    if (!p->ground_vao) {
        veg_vertex q[6];
        const float c[6][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, -1}, {1, 1}, {-1, 1}};
        for (int k = 0; k < 6; k++)
            q[k] = (veg_vertex){{c[k][0], 0, c[k][1]}, {0, 1, 0}, {0, 0}, 1, 0, 0, 1, {255, 255, 255, 255}};
        rgl.GenVertexArrays(1, &p->ground_vao);
        rgl.GenBuffers(1, &p->ground_vbo);
        rgl.BindVertexArray(p->ground_vao);
        rgl.BindBuffer(GL_ARRAY_BUFFER, p->ground_vbo);
        rgl.BufferData(GL_ARRAY_BUFFER, sizeof q, q, GL_STATIC_DRAW);
        _vertex_attribs();
        const unsigned char grey[4] = {150, 146, 132, 255};
        rgl.GenTextures(1, &p->ground_tex);
        rgl.BindTexture(GL_TEXTURE_2D, p->ground_tex);
        rgl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 1, 1, 0, GL_RGBA, GL_UNSIGNED_BYTE, grey);
        rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    }
    GLuint prog = p->program;
    float model[16] = {radius, 0, 0, 0, 0, 1, 0, 0, 0, 0, radius, 0, 0, 0, 0, 1}, still[4] = {1, 0, 0, 0};
    const float white[3] = {0.9f, 0.9f, 0.85f};
    rgl.UseProgram(prog);
    rgl.UniformMatrix4fv(render_uniform(prog, "u_view_proj"), 1, GL_FALSE, fs->view_proj);
    rgl.UniformMatrix4fv(render_uniform(prog, "u_model"), 1, GL_FALSE, model);
    rgl.Uniform4fv(render_uniform(prog, "u_bend"), 1, still);
    rgl.Uniform1i(render_uniform(prog, "u_bend_linear"), 0);
    rgl.Uniform1f(render_uniform(prog, "u_sun_shadow"), 1.0f);
    rgl.Uniform3fv(render_uniform(prog, "u_color"), 1, white);
    rgl.Uniform1i(render_uniform(prog, "u_cutout"), 0);
    rgl.Uniform1i(render_uniform(prog, "u_foliage"), 0);
    rgl.Uniform1i(render_uniform(prog, "u_vertex_color"), 0);
    rgl.Uniform1i(render_uniform(prog, "u_tex"), 0);
    render_sky_set_uniforms(prog, fs);
    rgl.ActiveTexture(GL_TEXTURE0);
    rgl.BindTexture(GL_TEXTURE_2D, p->ground_tex);
    rgl.Disable(GL_CULL_FACE);
    rgl.BindVertexArray(p->ground_vao);
    rgl.DrawArrays(GL_TRIANGLES, 0, 6);
    rgl.BindVertexArray(0);
}

void render_plant_sheet(render_plant *p, const render_frame_desc *frame, render_plant_stats *stats)
{
    int width = frame->width, height = frame->height;
    if (!p->sky.program) {
        sy_error err = {0};
        if (render_sky_create(&p->sky, &err)) {
            sy_log(SY_LOG_ERROR, "%s", err.msg);
            return;
        }
    }
    const veg_species *sp = p->sp;
    int cols = 4, rows = 2, cw = width / cols, ch = height / rows;
    float h = fmaxf(sp->height, 0.2f), r = fmaxf(sp->crown_radius, 0.1f);
    float fov = glm_rad(40.0f), aspect = (float)cw / (float)ch;
    /* Far enough to fit the whole plant with a margin, from a little above
     * the ground: tall trees are seen from below, grass from above. */
    float fit = fmaxf(0.62f * h / tanf(fov * 0.5f), 1.2f * r / (tanf(fov * 0.5f) * aspect));
    float eye_y = h > 3.0f ? 1.7f : h * 1.6f;
    rgl.Viewport(0, 0, width, height);
    rgl.ClearColor(0.1f, 0.1f, 0.1f, 1);
    rgl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    for (int row = 0; row < rows; row++)
        for (int col = 0; col < cols; col++) {
            int lod = row, x0 = col * cw, y0 = height - (row + 1) * ch;
            float az = (float)col * 0.5f * GLM_PIf + 0.3f;
            vec3 eye = {sinf(az) * fit, eye_y, cosf(az) * fit}, target = {0, h * 0.5f, 0}, up = {0, 1, 0};
            render_frame_state fs;
            memset(&fs, 0, sizeof fs);
            mat4 view, proj, vp, inv;
            glm_lookat(eye, target, up, view);
            glm_perspective(fov, aspect, fmaxf(0.05f, fit * 0.05f), fit * 20.0f, proj);
            glm_mat4_mul(proj, view, vp);
            glm_mat4_inv(vp, inv);
            memcpy(fs.view_proj, vp, sizeof fs.view_proj);
            memcpy(fs.inv_view_proj, inv, sizeof fs.inv_view_proj);
            memcpy(fs.eye, eye, sizeof fs.eye);
            render_frame_light(frame, fit * 60.0f, &fs);
            rgl.Viewport(x0, y0, cw, ch);
            render_sky_draw(&p->sky, &fs);
            _ground(p, &fs, fit * 4.0f);
            float ident[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}, still[4] = {1, 0, 0, 0};
            for (int v = 0; v < 1 && v < sp->variant_count; v++) render_plant_draw(p, &fs, v, lod, ident, still, 0, 0);
        }
    rgl.Viewport(0, 0, width, height);
    size_t t0 = veg_mesh_triangles(&sp->lod[0][0]), t1 = veg_mesh_triangles(&sp->lod[0][1]);
    char line[256];
    snprintf(line, sizeof line, "%s  LOD0: %zu triangles", sp->name, t0);
    static const float white[4] = {1, 1, 1, 1};
    render_overlay_text(p->overlay, width, height, 12, 10, 2.0f, line, white, NULL);
    snprintf(line, sizeof line, "LOD1: %zu triangles (%.0f%%), outline %.2f", t1, t0 ? 100.0 * (double)t1 / (double)t0 : 0.0,
             (double)sp->lod1_silhouette);
    render_overlay_text(p->overlay, width, height, 12, (float)ch + 10, 2.0f, line, white, NULL);
    if (stats) {
        stats->lod0_triangles = t0;
        stats->lod1_triangles = t1;
    }
}

