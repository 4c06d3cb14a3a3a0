#include "world_internal.h"

#include <math.h>
#include <string.h>

/* The terrain is drawn from one vertex and one index buffer holding every
 * chunk at its current LOD; they are rebuilt only when some chunk's LOD
 * changes. Visible chunks go out in one multi-draw. Shading takes normals
 * from a texture of the full-resolution heightfield, so coarse distant
 * chunks keep the lighting of the real relief. */

struct render_terrain {
    const terrain_heightfield *hf;
    const terrain_chunks *chunks;
    GLuint program, vao, vbo, ibo, normal_tex, light_tex;
    float light_sun[3]; /* the sun direction light_tex was baked for */
    size_t nchunks;
    int *lod, *built_lod; /* per chunk: wanted and in the buffers (-1: nothing) */
    GLsizei *count;       /* per chunk: indices */
    size_t *first;        /* per chunk: first index */
    GLint *base;          /* per chunk: first vertex */
    float *xyz;           /* scratch for rebuilding */
    uint32_t *idx;
    size_t xyz_cap, idx_cap;
    /* multi-draw lists */
    GLsizei *draw_count;
    const void **draw_offset;
    GLint *draw_base;
};

static const char *_terrain_vs =
    "layout(location = 0) in vec3 a_pos;\n"
    "uniform mat4 u_view_proj;\n"
    "out vec3 v_world;\n"
    "void main() {\n"
    "    v_world = a_pos;\n"
    "    gl_Position = u_view_proj * vec4(a_pos, 1.0);\n"
    "}\n";

static const char *_terrain_fs_main =
    "in vec3 v_world;\n"
    "uniform sampler2D u_normals;\n"
    "uniform sampler2D u_light;\n"
    "uniform vec2 u_size;\n"
    "uniform vec2 u_height_range;\n"
    "uniform vec3 u_eye;\n"
    "uniform float u_fog_density;\n"
    "uniform int u_wireframe;\n"
    "out vec4 o_color;\n"
    "float hash(vec2 p) {\n"
    "    p = fract(p * vec2(443.897, 441.423));\n"
    "    p += dot(p, p.yx + 19.19);\n"
    "    return fract((p.x + p.y) * p.x);\n"
    "}\n"
    "float vnoise(vec2 p) {\n"
    "    vec2 i = floor(p), f = fract(p);\n"
    "    vec2 u = f * f * (3.0 - 2.0 * f);\n"
    "    return mix(mix(hash(i), hash(i + vec2(1, 0)), u.x),\n"
    "               mix(hash(i + vec2(0, 1)), hash(i + vec2(1, 1)), u.x), u.y);\n"
    "}\n"
    /* Octaves finer than a pixel fade out instead of shimmering. */
    "float fbm(vec2 p, float px) {\n"
    "    float s = 0.0, a = 0.5, n = 0.0;\n"
    "    for (int o = 0; o < 5; o++) {\n"
    "        float fade = 1.0 - smoothstep(0.25, 0.6, px);\n"
    "        s += a * mix(0.5, vnoise(p), fade);\n"
    "        n += a;\n"
    "        p = mat2(1.6, 1.2, -1.2, 1.6) * p;\n"
    "        px *= 2.0;\n"
    "        a *= 0.5;\n"
    "    }\n"
    "    return s / n;\n"
    "}\n"
    "void main() {\n"
    "    if (u_wireframe != 0) { o_color = vec4(0.05, 0.08, 0.05, 1.0); return; }\n"
    "    vec2 uv = v_world.xz / u_size;\n"
    "    vec3 n = normalize(texture(u_normals, uv).xyz * 2.0 - 1.0);\n"
    "    vec2 light = texture(u_light, uv).rg;\n"
    "    float px = length(fwidth(v_world.xz));\n"
    "    float slope = degrees(acos(clamp(n.y, 0.0, 1.0)));\n"
    "    float alt = (v_world.y - u_height_range.x) / max(u_height_range.y - u_height_range.x, 1.0);\n"
    "    float big = fbm(v_world.xz * 0.012, px * 0.012);\n"
    "    float mid = fbm(v_world.xz * 0.11, px * 0.11);\n"
    "    float fine = fbm(v_world.xz * 0.9, px * 0.9);\n"
    "    vec3 grass = mix(vec3(0.080, 0.135, 0.030), vec3(0.165, 0.190, 0.055), big);\n"
    "    grass = mix(grass, vec3(0.190, 0.170, 0.070), smoothstep(0.55, 0.8, mid) * 0.5);\n"
    "    grass *= 0.75 + 0.5 * fine;\n"
    "    vec3 soil = mix(vec3(0.150, 0.105, 0.065), vec3(0.230, 0.180, 0.120), mid) * (0.8 + 0.4 * fine);\n"
    "    float strata = fbm(vec2(v_world.y * 0.35, (v_world.x + v_world.z) * 0.01), px * 0.35);\n"
    "    vec3 rock = mix(vec3(0.075, 0.070, 0.063), vec3(0.185, 0.165, 0.145), 0.5 * strata + 0.5 * big);\n"
    "    rock *= (0.6 + 0.8 * fine) * (0.75 + 0.5 * mid);\n"
    "    vec3 snow = vec3(0.80, 0.83, 0.88) * (0.92 + 0.08 * fine);\n"
    "    float s = slope + (mid - 0.5) * 14.0 + (fine - 0.5) * 6.0;\n"
    "    float w_soil = smoothstep(27.0, 31.0, s) * 0.85 + smoothstep(0.64, 0.74, mid) * (1.0 - smoothstep(0.0, 0.25, alt)) * 0.7;\n"
    "    float w_rock = smoothstep(32.0, 37.0, s);\n"
    "    float snow_line = 0.78 + (big - 0.5) * 0.12;\n"
    "    float w_snow = smoothstep(snow_line, snow_line + 0.05, alt) * (1.0 - smoothstep(38.0, 48.0, s));\n"
    "    vec3 albedo = mix(grass, soil, clamp(w_soil, 0.0, 1.0));\n"
    "    albedo = mix(albedo, rock, w_rock);\n"
    "    albedo = mix(albedo, snow, w_snow);\n"
    "    float sun = max(dot(n, u_sun_dir), 0.0) * light.r;\n"
    "    float sky = light.g * light.g;\n"
    "    vec3 sky_amb = mix(u_horizon * 0.5, u_zenith * 1.2, 0.5 + 0.5 * n.y) * sky;\n"
    "    vec3 bounce = u_sun_color * 0.10 * (1.0 - n.y) * sky;\n"
    "    vec3 c = albedo * (u_sun_color * sun * 2.0 + sky_amb * 0.85 + bounce);\n"
    "    vec3 to_eye = v_world - u_eye;\n"
    "    float dist = length(to_eye);\n"
    "    vec3 dir = to_eye / max(dist, 1e-3);\n"
    "    float fog = 1.0 - exp(-dist * u_fog_density);\n"
    "    c = mix(c, sky_color(normalize(vec3(dir.x, max(dir.y, 0.0) * 0.3, dir.z))), fog);\n"
    "    o_color = vec4(to_display(c), 1.0);\n"
    "}\n";

/* Normals of the full heightfield, at most 4096 texels a side. */
static void _texture_params(void)
{
    rgl.GenerateMipmap(GL_TEXTURE_2D);
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

/* Sun and sky visibility, baked for one sun direction at up to 1024 texels
 * a side (they are soft terms) and re-baked when the sun moves. */
static void _bake_light(render_terrain *t, const float sun[3])
{
    if (t->light_tex && memcmp(sun, t->light_sun, sizeof t->light_sun) == 0) return;
    const terrain_heightfield *hf = t->hf;
    int tw = hf->width < 1024 ? hf->width : 1024, th = hf->height < 1024 ? hf->height : 1024;
    size_t n = (size_t)tw * (size_t)th;
    /* The sky term is smoother still: bake it at half resolution. */
    int sw = (tw + 1) / 2, sh = (th + 1) / 2;
    float *sunv = sy_malloc(n * sizeof(float)), *skyv = sy_malloc((size_t)sw * (size_t)sh * sizeof(float));
    unsigned char *px = sy_malloc(n * 2);
    if (sunv && skyv && px) {
        double t0 = sy_time_now();
        terrain_sun_visibility(hf, sun, tw, th, sunv, 0);
        terrain_sky_visibility(hf, sw, sh, skyv, 0);
        for (int j = 0; j < th; j++)
            for (int i = 0; i < tw; i++) {
                size_t k = (size_t)j * (size_t)tw + (size_t)i;
                float sky = skyv[(size_t)(j / 2) * (size_t)sw + (size_t)(i / 2)];
                px[2 * k] = (unsigned char)lrintf(sunv[k] * 255.0f);
                px[2 * k + 1] = (unsigned char)lrintf(sky * 255.0f);
            }
        if (!t->light_tex) rgl.GenTextures(1, &t->light_tex);
        rgl.BindTexture(GL_TEXTURE_2D, t->light_tex);
        rgl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
        rgl.TexImage2D(GL_TEXTURE_2D, 0, GL_RG8, tw, th, 0, GL_RG, GL_UNSIGNED_BYTE, px);
        _texture_params();
        memcpy(t->light_sun, sun, sizeof t->light_sun);
        sy_log(SY_LOG_DEBUG, "terrain light baked at %dx%d in %.2f s", tw, th, sy_time_now() - t0);
    } else {
        sy_log(SY_LOG_ERROR, "out of memory baking terrain light");
    }
    sy_free(sunv);
    sy_free(skyv);
    sy_free(px);
}

static sy_status _make_normals(render_terrain *t, sy_error *err)
{
    const terrain_heightfield *hf = t->hf;
    int tw = hf->width < 4096 ? hf->width : 4096, th = hf->height < 4096 ? hf->height : 4096;
    unsigned char *px = sy_malloc((size_t)tw * (size_t)th * 4);
    if (!px) return sy_fail(err, SY_ERR_RUNTIME, "out of memory for terrain normals");
    for (int j = 0; j < th; j++)
        for (int i = 0; i < tw; i++) {
            float n[3];
            float x = hf->size_x * ((float)i + 0.5f) / (float)tw;
            float z = hf->size_z * ((float)j + 0.5f) / (float)th;
            terrain_normal(hf, x, z, n);
            unsigned char *p = px + 4 * ((size_t)j * (size_t)tw + (size_t)i);
            for (int c = 0; c < 3; c++) p[c] = (unsigned char)lrintf((n[c] * 0.5f + 0.5f) * 255.0f);
            p[3] = 255;
        }
    rgl.GenTextures(1, &t->normal_tex);
    rgl.BindTexture(GL_TEXTURE_2D, t->normal_tex);
    rgl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    rgl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, tw, th, 0, GL_RGBA, GL_UNSIGNED_BYTE, px);
    _texture_params();
    sy_free(px);
    return SY_OK;
}

sy_status render_terrain_create(const terrain_heightfield *hf, const terrain_chunks *chunks,
                                render_terrain **out, sy_error *err)
{
    *out = NULL;
    render_terrain *t = sy_calloc(1, sizeof *t);
    if (!t) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    t->hf = hf;
    t->chunks = chunks;
    t->nchunks = (size_t)chunks->chunks_x * (size_t)chunks->chunks_z;
    size_t n = t->nchunks;
    t->lod = sy_calloc(n, sizeof *t->lod);
    t->built_lod = sy_calloc(n, sizeof *t->built_lod);
    t->count = sy_calloc(n, sizeof *t->count);
    t->first = sy_calloc(n, sizeof *t->first);
    t->base = sy_calloc(n, sizeof *t->base);
    t->draw_count = sy_calloc(n, sizeof *t->draw_count);
    t->draw_offset = sy_calloc(n, sizeof *t->draw_offset);
    t->draw_base = sy_calloc(n, sizeof *t->draw_base);
    if (!t->lod || !t->built_lod || !t->count || !t->first || !t->base || !t->draw_count ||
        !t->draw_offset || !t->draw_base) {
        render_terrain_destroy(t);
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    }
    for (size_t c = 0; c < n; c++) t->built_lod[c] = -1;

    char fs[16384];
    snprintf(fs, sizeof fs, "%s%s", render_sky_glsl, _terrain_fs_main);
    t->program = render_program("terrain", _terrain_vs, fs, err);
    sy_status st = t->program ? _make_normals(t, err) : SY_ERR_RUNTIME;
    if (st) {
        render_terrain_destroy(t);
        return st;
    }
    rgl.GenVertexArrays(1, &t->vao);
    rgl.GenBuffers(1, &t->vbo);
    rgl.GenBuffers(1, &t->ibo);
    rgl.BindVertexArray(t->vao);
    rgl.BindBuffer(GL_ARRAY_BUFFER, t->vbo);
    rgl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, t->ibo);
    rgl.EnableVertexAttribArray(0);
    rgl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), (const void *)0);
    rgl.BindVertexArray(0);
    *out = t;
    return SY_OK;
}

void render_terrain_destroy(render_terrain *t)
{
    if (!t) return;
    if (t->program) rgl.DeleteProgram(t->program);
    if (t->normal_tex) rgl.DeleteTextures(1, &t->normal_tex);
    if (t->light_tex) rgl.DeleteTextures(1, &t->light_tex);
    if (t->vao) rgl.DeleteVertexArrays(1, &t->vao);
    if (t->vbo) rgl.DeleteBuffers(1, &t->vbo);
    if (t->ibo) rgl.DeleteBuffers(1, &t->ibo);
    sy_free(t->lod);
    sy_free(t->built_lod);
    sy_free(t->count);
    sy_free(t->first);
    sy_free(t->base);
    sy_free(t->draw_count);
    sy_free(t->draw_offset);
    sy_free(t->draw_base);
    sy_free(t->xyz);
    sy_free(t->idx);
    sy_free(t);
}

static int _lod_at(const render_terrain *t, int cx, int cz)
{
    const terrain_chunks *c = t->chunks;
    if (cx < 0 || cz < 0 || cx >= c->chunks_x || cz >= c->chunks_z) return -1;
    return t->lod[(size_t)cz * (size_t)c->chunks_x + (size_t)cx];
}

/* Rebuilds the buffers when any chunk's LOD changed. A chunk's mesh depends
 * on its neighbours' LODs too, so the whole set is rebuilt at once. */
static void _rebuild(render_terrain *t)
{
    if (memcmp(t->lod, t->built_lod, t->nchunks * sizeof(int)) == 0) return;
    const terrain_chunks *c = t->chunks;
    size_t vb = terrain_chunk_vertex_bound(c), ib = terrain_chunk_index_bound(c);
    size_t nv = 0, ni = 0;
    for (int cz = 0; cz < c->chunks_z; cz++)
        for (int cx = 0; cx < c->chunks_x; cx++) {
            size_t k = (size_t)cz * (size_t)c->chunks_x + (size_t)cx;
            if (!sy_grow((void **)&t->xyz, &t->xyz_cap, 3 * (nv + vb), sizeof(float)) ||
                !sy_grow((void **)&t->idx, &t->idx_cap, ni + ib, sizeof(uint32_t))) {
                /* Nothing drawn rather than tables that point past the old buffers. */
                sy_log(SY_LOG_ERROR, "out of memory building terrain meshes");
                for (size_t j = 0; j < t->nchunks; j++) t->count[j] = 0;
                memcpy(t->built_lod, t->lod, t->nchunks * sizeof(int));
                return;
            }
            int nb[4] = {_lod_at(t, cx - 1, cz), _lod_at(t, cx + 1, cz), _lod_at(t, cx, cz - 1),
                         _lod_at(t, cx, cz + 1)};
            size_t v = 0;
            size_t count = terrain_chunk_mesh(t->hf, c, cx, cz, t->lod[k], nb, t->xyz + 3 * nv, t->idx + ni, &v);
            t->first[k] = ni;
            t->count[k] = (GLsizei)count;
            t->base[k] = (GLint)nv;
            nv += v;
            ni += count;
        }
    rgl.BindBuffer(GL_ARRAY_BUFFER, t->vbo);
    rgl.BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(nv * 3 * sizeof(float)), t->xyz, GL_DYNAMIC_DRAW);
    rgl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, t->ibo);
    rgl.BufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)(ni * sizeof(uint32_t)), t->idx, GL_DYNAMIC_DRAW);
    memcpy(t->built_lod, t->lod, t->nchunks * sizeof(int));
}

void render_terrain_draw(render_terrain *t, const render_frame_state *fs, const render_frame_desc *frame,
                         float fov_y, render_stats *stats)
{
    const terrain_chunks *c = t->chunks;
    const terrain_heightfield *hf = t->hf;
    if (frame->full_detail) {
        memset(t->lod, 0, t->nchunks * sizeof(int));
    } else {
        float err_px = frame->pixel_error > 0 ? frame->pixel_error : 1.5f;
        terrain_chunks_select(c, hf, fs->eye, fov_y, (float)frame->height, err_px, t->lod);
    }
    _rebuild(t);
    _bake_light(t, fs->sun_dir);

    float dx = hf->size_x / (float)(hf->width - 1), dz = hf->size_z / (float)(hf->height - 1);
    GLsizei draws = 0;
    size_t tris = 0;
    for (int cz = 0; cz < c->chunks_z; cz++)
        for (int cx = 0; cx < c->chunks_x; cx++) {
            size_t k = (size_t)cz * (size_t)c->chunks_x + (size_t)cx;
            int i1 = (cx + 1) * c->chunk_quads, j1 = (cz + 1) * c->chunk_quads;
            i1 = i1 < hf->width - 1 ? i1 : hf->width - 1;
            j1 = j1 < hf->height - 1 ? j1 : hf->height - 1;
            float lo[3] = {(float)(cx * c->chunk_quads) * dx, c->bounds[2 * k], (float)(cz * c->chunk_quads) * dz};
            float hi[3] = {(float)i1 * dx, c->bounds[2 * k + 1], (float)j1 * dz};
            if (!sy_box_in_planes((const float(*)[4])fs->planes, lo, hi) || t->count[k] == 0) continue;
            t->draw_count[draws] = t->count[k];
            t->draw_offset[draws] = (const void *)(t->first[k] * sizeof(uint32_t));
            t->draw_base[draws] = t->base[k];
            tris += (size_t)t->count[k] / 3;
            draws++;
        }
    if (stats) {
        stats->terrain_triangles = tris;
        stats->terrain_chunks_drawn = draws;
    }
    if (!draws) return;

    GLuint p = t->program;
    rgl.UseProgram(p);
    rgl.UniformMatrix4fv(render_uniform(p, "u_view_proj"), 1, GL_FALSE, fs->view_proj);
    rgl.Uniform2f(render_uniform(p, "u_size"), hf->size_x, hf->size_z);
    rgl.Uniform2f(render_uniform(p, "u_height_range"), hf->h_min, hf->h_max);
    rgl.Uniform3fv(render_uniform(p, "u_eye"), 1, fs->eye);
    rgl.Uniform1f(render_uniform(p, "u_fog_density"), fs->fog_density);
    rgl.Uniform1i(render_uniform(p, "u_wireframe"), frame->wireframe);
    rgl.Uniform1i(render_uniform(p, "u_normals"), 0);
    rgl.Uniform1i(render_uniform(p, "u_light"), 1);
    render_sky_set_uniforms(p, fs);
    rgl.ActiveTexture(GL_TEXTURE1);
    rgl.BindTexture(GL_TEXTURE_2D, t->light_tex);
    rgl.ActiveTexture(GL_TEXTURE0);
    rgl.BindTexture(GL_TEXTURE_2D, t->normal_tex);
    rgl.Enable(GL_CULL_FACE);
    rgl.CullFace(GL_BACK);
    rgl.FrontFace(GL_CCW);
    if (frame->wireframe) rgl.PolygonMode(GL_FRONT_AND_BACK, GL_LINE);
    rgl.BindVertexArray(t->vao);
    rgl.MultiDrawElementsBaseVertex(GL_TRIANGLES, t->draw_count, GL_UNSIGNED_INT, t->draw_offset, draws,
                                    t->draw_base);
    if (frame->wireframe) rgl.PolygonMode(GL_FRONT_AND_BACK, GL_FILL);
    rgl.BindVertexArray(0);
}

GLuint render_terrain_light_texture(const render_terrain *t) { return t->light_tex; }
