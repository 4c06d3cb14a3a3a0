/* The program has its own renderer; sylva gives it plain data only.
 *
 * Per frame sylva says which plants are visible and at which level (one
 * run of instances per species, variant and level), and the wind field
 * gives each wind group's bend; the species give their meshes, textures
 * and blend weights. This program uploads the meshes once and draws them
 * with its own small shader, bending each vertex as sylva does. sylva
 * makes no GL call here.
 *
 *   own_renderer [--scene F.ini] [--out F.png] [--width W --height H]
 *                [--camera X,Y,Z,YAW,PITCH] [--time SECONDS]
 *
 * Impostors are baked by sylva's GL renderer, which a program with its own
 * renderer does not run: plants at the impostor level are drawn here with
 * their LOD1 mesh, and, as there is no canopy layer either, out to where
 * the haze would close. */
#include <math.h>
#include <stdlib.h>

#include <cglm/cglm.h>

#include "host_gl.h"

/* The program's plant shader. Instances carry position and scale, yaw and
 * the up vector's tilt, and the wind group's bend (axis x, axis z, angle,
 * local speed) looked up on the CPU from the field's group array. The bend
 * is sylva's: a rotation about the horizontal axis by (1 - weight) times
 * the group's angle (wind.h, wind_group_state). */
static const char *plant_vs =
    "#version 330 core\n"
    "layout(location = 0) in vec3 a_pos;\n"
    "layout(location = 1) in vec3 a_normal;\n"
    "layout(location = 2) in vec2 a_uv;\n"
    "layout(location = 3) in float a_weight;\n"
    "layout(location = 4) in vec4 i_pos_scale;\n"
    "layout(location = 5) in vec3 i_yaw_tilt;\n"
    "layout(location = 6) in vec4 i_bend;\n"
    "uniform mat4 u_vp;\n"
    "out vec3 v_normal;\n"
    "out vec2 v_uv;\n"
    "vec3 rotate_axis(vec3 p, vec3 k, float a) {\n"
    "    float c = cos(a), s = sin(a);\n"
    "    return p * c + cross(k, p) * s + k * dot(k, p) * (1.0 - c);\n"
    "}\n"
    "vec3 place(vec3 p) {\n"
    "    float c = cos(i_yaw_tilt.x), s = sin(i_yaw_tilt.x);\n"
    "    p = vec3(c * p.x + s * p.z, p.y, -s * p.x + c * p.z);\n"
    "    vec3 up = vec3(i_yaw_tilt.y, 0.0, i_yaw_tilt.z);\n"
    "    up.y = sqrt(max(1.0 - dot(up.xz, up.xz), 0.0));\n"
    "    vec3 k = cross(vec3(0.0, 1.0, 0.0), up);\n"
    "    float sa = length(k);\n"
    "    if (sa > 1e-4) p = rotate_axis(p, k / sa, asin(min(sa, 1.0)));\n"
    "    return p;\n"
    "}\n"
    "void main() {\n"
    "    vec3 axis = vec3(i_bend.x, 0.0, i_bend.y);\n"
    "    float angle = (1.0 - a_weight) * i_bend.z;\n"
    "    vec3 p = rotate_axis(place(a_pos * i_pos_scale.w), axis, angle);\n"
    "    v_normal = rotate_axis(place(a_normal), axis, angle);\n"
    "    v_uv = a_uv;\n"
    "    gl_Position = u_vp * vec4(i_pos_scale.xyz + p, 1.0);\n"
    "}\n";
static const char *plant_fs =
    "#version 330 core\n"
    "in vec3 v_normal;\n"
    "in vec2 v_uv;\n"
    "uniform sampler2D u_tex;\n"
    "uniform vec3 u_color;\n"
    "uniform int u_cutout;\n"
    "out vec4 o_color;\n"
    "void main() {\n"
    "    vec4 t = texture(u_tex, v_uv);\n"
    "    if (u_cutout != 0 && t.a < 0.5) discard;\n"
    "    float light = 0.45 + 0.55 * abs(dot(normalize(v_normal), normalize(vec3(0.4, 0.8, 0.3))));\n"
    "    o_color = vec4(pow(t.rgb * u_color * light, vec3(1.0 / 2.2)), 1.0);\n"
    "}\n";

/* What the program keeps per species: one mesh per variant and level, one
 * texture per material. */
typedef struct host_plant {
    GLuint vao[VEG_MAX_VARIANTS][2], vbo[VEG_MAX_VARIANTS][2], ibo[VEG_MAX_VARIANTS][2];
    GLuint *textures;
} host_plant;

/* The instance attributes of one run, built on the CPU per frame. */
typedef struct host_instance {
    float pos_scale[4];
    float yaw_tilt[3];
    float bend[4];
} host_instance;

/* The host's own GL, beyond host_gl.h's: what drawing meshes takes. */
#define PLANT_GL_FUNCS(X)                                                     \
    X(PFNGLTEXIMAGE2DPROC, TexImage2D)                                        \
    X(PFNGLTEXPARAMETERIPROC, TexParameteri)                                  \
    X(PFNGLUNIFORM1IPROC, Uniform1i)                                          \
    X(PFNGLVERTEXATTRIBDIVISORPROC, VertexAttribDivisor)                      \
    X(PFNGLDRAWELEMENTSINSTANCEDPROC, DrawElementsInstanced)
static struct {
#define PLANT_GL_FIELD(type, name) type name;
    PLANT_GL_FUNCS(PLANT_GL_FIELD)
#undef PLANT_GL_FIELD
} pgl;

static GLuint program_of(const char *vs_src, const char *fs_src)
{
    GLuint vs = hgl.CreateShader(GL_VERTEX_SHADER), fs = hgl.CreateShader(GL_FRAGMENT_SHADER), p = hgl.CreateProgram();
    hgl.ShaderSource(vs, 1, &vs_src, NULL);
    hgl.ShaderSource(fs, 1, &fs_src, NULL);
    hgl.CompileShader(vs);
    hgl.CompileShader(fs);
    hgl.AttachShader(p, vs);
    hgl.AttachShader(p, fs);
    hgl.LinkProgram(p);
    hgl.DeleteShader(vs);
    hgl.DeleteShader(fs);
    GLint ok = 0;
    hgl.GetProgramiv(p, GL_LINK_STATUS, &ok);
    return ok ? p : 0;
}

/* The species' meshes and textures, from sylva's plain arrays. */
static void plant_upload(host_plant *hp, const veg_species *sp, GLuint instance_vbo)
{
    for (int v = 0; v < sp->variant_count; v++)
        for (int l = 0; l < 2; l++) {
            const veg_mesh *m = &sp->lod[v][l];
            hgl.GenVertexArrays(1, &hp->vao[v][l]);
            hgl.BindVertexArray(hp->vao[v][l]);
            hgl.GenBuffers(1, &hp->vbo[v][l]);
            hgl.BindBuffer(GL_ARRAY_BUFFER, hp->vbo[v][l]);
            hgl.BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(m->vertex_count * sizeof(veg_vertex)), m->vertices,
                           GL_STATIC_DRAW);
            const GLsizei stride = sizeof(veg_vertex);
            hgl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, (const void *)offsetof(veg_vertex, pos));
            hgl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, (const void *)offsetof(veg_vertex, normal));
            hgl.VertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride, (const void *)offsetof(veg_vertex, uv));
            hgl.VertexAttribPointer(3, 1, GL_FLOAT, GL_FALSE, stride, (const void *)offsetof(veg_vertex, weight));
            for (GLuint a = 0; a < 4; a++) hgl.EnableVertexAttribArray(a);
            hgl.GenBuffers(1, &hp->ibo[v][l]);
            hgl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, hp->ibo[v][l]);
            hgl.BufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)(m->index_count * sizeof(uint32_t)), m->indices,
                           GL_STATIC_DRAW);
            hgl.BindBuffer(GL_ARRAY_BUFFER, instance_vbo);
            const GLsizei istride = sizeof(host_instance);
            hgl.VertexAttribPointer(4, 4, GL_FLOAT, GL_FALSE, istride, (const void *)offsetof(host_instance, pos_scale));
            hgl.VertexAttribPointer(5, 3, GL_FLOAT, GL_FALSE, istride, (const void *)offsetof(host_instance, yaw_tilt));
            hgl.VertexAttribPointer(6, 4, GL_FLOAT, GL_FALSE, istride, (const void *)offsetof(host_instance, bend));
            for (GLuint a = 4; a < 7; a++) {
                hgl.EnableVertexAttribArray(a);
                pgl.VertexAttribDivisor(a, 1);
            }
            hgl.BindVertexArray(0);
        }
    hp->textures = calloc((size_t)sp->material_count, sizeof(GLuint));
    if (!hp->textures) return;
    hgl.GenTextures(sp->material_count, hp->textures);
    for (int k = 0; k < sp->material_count; k++) {
        const veg_texture *t = &sp->materials[k].texture;
        hgl.BindTexture(GL_TEXTURE_2D, hp->textures[k]);
        hgl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
        for (int lv = 0; lv < t->levels; lv++) {
            int w = t->width >> lv, h = t->height >> lv;
            pgl.TexImage2D(GL_TEXTURE_2D, lv, GL_RGBA8, w > 0 ? w : 1, h > 0 ? h : 1, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                           t->pixels + t->offset[lv]);
        }
        pgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, t->levels > 0 ? t->levels - 1 : 0);
        pgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, t->levels > 1 ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR);
        pgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    }
}

/* The group a plant follows, as sylva's renderer looks it up. */
static size_t group_of(float x, float z, int species, void *user)
{
    return user ? wind_group_index(user, x, z, species) : 0;
}

int main(int argc, char **argv)
{
    const char *scene_path = NULL, *out = "own_renderer.png";
    int width = 640, height = 360, have_camera = 0;
    float cam[5] = {0}, time_s = 0.0f;
    for (int i = 1; i < argc; i++) {
        int more = i + 1 < argc;
        if (!strcmp(argv[i], "--scene") && more) scene_path = argv[++i];
        else if (!strcmp(argv[i], "--out") && more) out = argv[++i];
        else if (!strcmp(argv[i], "--width") && more) width = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--height") && more) height = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--time") && more) time_s = (float)atof(argv[++i]);
        else if (!strcmp(argv[i], "--camera") && more &&
                 sscanf(argv[++i], "%f,%f,%f,%f,%f", &cam[0], &cam[1], &cam[2], &cam[3], &cam[4]) == 5)
            have_camera = 1;
        else {
            fprintf(stderr, "own_renderer: bad argument '%s'\n", argv[i]);
            return 2;
        }
    }
    if (width < 16 || height < 16 || width > 4096 || height > 4096 || !(time_s >= 0.0f && time_s <= 3600.0f)) {
        fprintf(stderr, "own_renderer: --width/--height must be 16..4096, --time 0..3600\n");
        return 2;
    }
    host_headless host;
    int ok = host_headless_open(&host, width, height);
#define PLANT_GL_GET(type, name) ok = ok && (pgl.name = (type)host_egl_proc("gl" #name)) != NULL;
    PLANT_GL_FUNCS(PLANT_GL_GET)
#undef PLANT_GL_GET
    if (!ok) {
        /* Nothing to draw with here (no EGL, or no GL 3.3): a skip, not a failure. */
        fprintf(stderr, "own_renderer: no OpenGL 3.3 context through EGL here\n");
        host_headless_close(&host);
        return 77;
    }
    sy_error err = {0};
    scene sc;
    if (scene_open(scene_path, NULL, 0, &sc, &err)) {
        fprintf(stderr, "own_renderer: %s\n", err.msg);
        host_headless_close(&host);
        return 2;
    }
    /* The wind, run for a while so the plants lean. */
    wind_field_advance(sc.wind, time_s);

    /* The program's camera and matrices. */
    host_camera c;
    host_camera_make(&c, &sc.terrain, have_camera ? cam : NULL, width, height);
    mat4 vp;
    memcpy(vp, c.view_proj, sizeof vp);

    /* 1. Which plants, at which level: sylva's selection, from the
     * program's own frustum and its pixels per metre. */
    veg_view vv = {.eye = {c.eye[0], c.eye[1], c.eye[2]}, .lod_scale = sc.lod_scale,
                   .px_per_m = 0.5f * (float)height * c.proj[5]}; /* proj[1][1] */
    vec4 planes[6];
    glm_frustum_planes(vp, planes);
    memcpy(vv.planes, planes, sizeof vv.planes);
    veg_lod_policy policy = {0};
    veg_lod_policy_defaults(&policy);
    policy.canopy_px = -1.0f; /* no canopy layer here: the forest goes on to the haze */
    size_t nground = 0;
    const veg_instance *ground = NULL;
    veg_selection sel = {0};
    if (veg_ground_cache_gather(sc.ground, c.eye[0], c.eye[2], veg_ground_reach(&policy, &vv), &ground, &nground, &err) ||
        veg_select(sc.store, (const veg_species *const *)sc.species, sc.species_count, &vv, &policy, ground, nground,
                   group_of, sc.wind, &sel, &err)) {
        fprintf(stderr, "own_renderer: %s\n", err.msg);
        scene_free(&sc);
        host_headless_close(&host);
        return 1;
    }

    /* 2. The program's own drawing of it. */
    GLuint prog = program_of(plant_vs, plant_fs), instance_vbo = 0;
    hgl.GenBuffers(1, &instance_vbo);
    host_plant *plants = calloc((size_t)sc.species_count, sizeof *plants);
    host_instance *inst = malloc((sel.count ? sel.count : 1) * sizeof *inst);
    ok = prog && plants && inst;
    for (int s = 0; ok && s < sc.species_count; s++) plant_upload(&plants[s], sc.species[s], instance_vbo);
    const wind_group_state *groups = wind_field_groups(sc.wind);
    size_t ngroups = wind_field_group_count(sc.wind), drawn[3] = {0, 0, 0};
    for (size_t k = 0; ok && k < sel.count; k++) {
        const veg_draw *d = &sel.items[k];
        size_t g = (size_t)d->group;
        wind_group_state w = g < ngroups ? groups[g] : (wind_group_state){1, 0, 0, 0};
        inst[k] = (host_instance){{d->pos[0], d->pos[1], d->pos[2], d->scale},
                                  {d->yaw, d->tilt[0], d->tilt[1]},
                                  {w.axis_x, w.axis_z, w.angle, w.speed}};
    }
    hgl.BindBuffer(GL_ARRAY_BUFFER, instance_vbo);
    hgl.BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)((sel.count ? sel.count : 1) * sizeof *inst), inst, GL_STREAM_DRAW);
    hgl.ClearColor(0.62f, 0.72f, 0.84f, 1.0f);
    hgl.Enable(GL_DEPTH_TEST);
    hgl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    hgl.UseProgram(prog);
    hgl.UniformMatrix4fv(hgl.GetUniformLocation(prog, "u_vp"), 1, GL_FALSE, (const float *)vp);
    pgl.Uniform1i(hgl.GetUniformLocation(prog, "u_tex"), 0);
    hgl.ActiveTexture(GL_TEXTURE0);
    for (int s = 0; ok && s < sc.species_count; s++) {
        const veg_species *sp = sc.species[s];
        for (int v = 0; v < sp->variant_count; v++)
            for (int l = 0; l < VEG_LODS; l++) {
                size_t b = ((size_t)s * VEG_MAX_VARIANTS + (size_t)v) * VEG_LODS + (size_t)l;
                if (!sel.n[b]) continue;
                int mesh = l == VEG_LOD0 ? 0 : 1; /* impostor-level plants: their LOD1 mesh */
                const veg_mesh *m = &sp->lod[v][mesh];
                hgl.BindVertexArray(plants[s].vao[v][mesh]);
                hgl.BindBuffer(GL_ARRAY_BUFFER, instance_vbo);
                /* The run's instances start at sel.first[b]: point the
                 * instance attributes there. */
                const GLsizei istride = sizeof(host_instance);
                size_t base = sel.first[b] * sizeof(host_instance);
                hgl.VertexAttribPointer(4, 4, GL_FLOAT, GL_FALSE, istride, (const void *)(base + offsetof(host_instance, pos_scale)));
                hgl.VertexAttribPointer(5, 3, GL_FLOAT, GL_FALSE, istride, (const void *)(base + offsetof(host_instance, yaw_tilt)));
                hgl.VertexAttribPointer(6, 4, GL_FLOAT, GL_FALSE, istride, (const void *)(base + offsetof(host_instance, bend)));
                for (int sm = 0; sm < m->submesh_count; sm++) {
                    const veg_submesh *sub = &m->submeshes[sm];
                    const veg_material *mat = &sp->materials[sub->material];
                    hgl.BindTexture(GL_TEXTURE_2D, plants[s].textures ? plants[s].textures[sub->material] : 0);
                    hgl.Uniform3f(hgl.GetUniformLocation(prog, "u_color"), mat->color[0], mat->color[1], mat->color[2]);
                    pgl.Uniform1i(hgl.GetUniformLocation(prog, "u_cutout"), mat->alpha_cutout);
                    pgl.DrawElementsInstanced(GL_TRIANGLES, (GLsizei)sub->index_count, GL_UNSIGNED_INT,
                                              (const void *)((size_t)sub->first_index * sizeof(uint32_t)),
                                              (GLsizei)sel.n[b]);
                }
                drawn[l] += sel.n[b];
            }
    }
    hgl.BindVertexArray(0);
    printf("own_renderer: %zu plants drawn from sylva's data (%zu LOD0, %zu LOD1, %zu at the impostor level)\n",
           drawn[0] + drawn[1] + drawn[2], drawn[0], drawn[1], drawn[2]);

    /* 3. The picture, written whole or not at all. */
    ok = ok && host_headless_write_png(&host, out, &err);
    if (ok) printf("own_renderer: wrote %s\n", out);
    else fprintf(stderr, "own_renderer: %s\n", err.msg[0] ? err.msg : "drawing failed");
    free(inst);
    free(plants);
    veg_selection_free(&sel);
    scene_free(&sc);
    host_headless_close(&host);
    return ok ? 0 : 1;
}
