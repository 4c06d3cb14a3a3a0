/* sylva draws; the program owns everything else.
 *
 * The program makes its own GL context (its own GLFW window with --window,
 * else a headless EGL one), hands sylva the context's GetProcAddress,
 * builds a world from a scene file with one call, and each frame draws
 * sylva's terrain and forest with its own view and projection, then its
 * own object (a cube standing on the terrain, placed with the height
 * query) with depth working between the two, then sylva's sky behind both.
 *
 *   own_context [--scene F.ini] [--out F.png] [--width W --height H]
 *               [--camera X,Y,Z,YAW,PITCH] [--no-cube] [--plants-only]
 *               [--window [--frames N]]
 *
 * Headless, it draws one frame into F.png (default own_context.png). In a
 * window it turns slowly on the spot, the wind blowing, until Esc or the
 * window closes (or N frames).
 *
 * --plants-only draws the forest over the program's own ground (a coarse
 * mesh of the same heightfield, drawn with the cube's shader) instead of
 * sylva's terrain. */
#include <math.h>
#include <stdlib.h>

#include <cglm/cglm.h>

#define GLFW_INCLUDE_NONE /* the GL declarations come from host_gl.h */
#include <GLFW/glfw3.h>

#include "host_gl.h"

/* ---- the program's own object: a cube with its own shader ------------------ */

static const char *cube_vs =
    "#version 330 core\n"
    "layout(location = 0) in vec3 a_pos;\n"
    "layout(location = 1) in vec3 a_normal;\n"
    "uniform mat4 u_mvp;\n"
    "out vec3 v_normal;\n"
    "void main() { v_normal = a_normal; gl_Position = u_mvp * vec4(a_pos, 1.0); }\n";
static const char *cube_fs =
    "#version 330 core\n"
    "in vec3 v_normal;\n"
    "uniform vec3 u_color;\n"
    "out vec4 o_color;\n"
    "void main() {\n"
    "    float light = 0.35 + 0.65 * max(dot(normalize(v_normal), normalize(vec3(0.4, 0.8, 0.3))), 0.0);\n"
    "    o_color = vec4(u_color * light, 1.0);\n"
    "}\n";

typedef struct host_mesh {
    GLuint program, vao, vbo;
    GLsizei vertices;
} host_mesh;

static GLuint compile(GLenum type, const char *src)
{
    GLuint s = hgl.CreateShader(type);
    hgl.ShaderSource(s, 1, &src, NULL);
    hgl.CompileShader(s);
    GLint ok = 0;
    hgl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    return ok ? s : 0;
}

/* Triangles of (position, normal), 6 floats a vertex. */
static int mesh_create(host_mesh *m, const float *v, int vertices)
{
    GLuint vs = compile(GL_VERTEX_SHADER, cube_vs), fs = compile(GL_FRAGMENT_SHADER, cube_fs);
    if (!vs || !fs) return 0;
    m->program = hgl.CreateProgram();
    hgl.AttachShader(m->program, vs);
    hgl.AttachShader(m->program, fs);
    hgl.LinkProgram(m->program);
    hgl.DeleteShader(vs);
    hgl.DeleteShader(fs);
    GLint ok = 0;
    hgl.GetProgramiv(m->program, GL_LINK_STATUS, &ok);
    hgl.GenVertexArrays(1, &m->vao);
    hgl.BindVertexArray(m->vao);
    hgl.GenBuffers(1, &m->vbo);
    hgl.BindBuffer(GL_ARRAY_BUFFER, m->vbo);
    hgl.BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)((size_t)vertices * 6 * sizeof(float)), v, GL_STATIC_DRAW);
    hgl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), (const void *)0);
    hgl.EnableVertexAttribArray(0);
    hgl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), (const void *)(3 * sizeof(float)));
    hgl.EnableVertexAttribArray(1);
    hgl.BindVertexArray(0);
    m->vertices = vertices;
    return ok != 0;
}

static void mesh_draw(const host_mesh *m, mat4 mvp, const float color[3])
{
    hgl.UseProgram(m->program);
    hgl.UniformMatrix4fv(hgl.GetUniformLocation(m->program, "u_mvp"), 1, GL_FALSE, (const float *)mvp);
    hgl.Uniform3f(hgl.GetUniformLocation(m->program, "u_color"), color[0], color[1], color[2]);
    hgl.BindVertexArray(m->vao);
    hgl.DrawArrays(GL_TRIANGLES, 0, m->vertices);
    hgl.BindVertexArray(0);
}

static void mesh_destroy(host_mesh *m)
{
    if (m->program) hgl.DeleteProgram(m->program);
    if (m->vao) hgl.DeleteVertexArrays(1, &m->vao);
    if (m->vbo) hgl.DeleteBuffers(1, &m->vbo);
}

/* A unit cube from -0.5 to 0.5. */
static int unit_cube(float *out)
{
    int n = 0;
    for (int axis = 0; axis < 3; axis++)
        for (int side = -1; side <= 1; side += 2) {
            static const float quad[6][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, -1}, {1, 1}, {-1, 1}};
            for (int k = 0; k < 6; k++) {
                float p[3], nrm[3] = {0, 0, 0};
                int u = (axis + 1) % 3, w = (axis + 2) % 3;
                p[axis] = 0.5f * (float)side;
                p[u] = 0.5f * quad[side > 0 ? k : 5 - k][0];
                p[w] = 0.5f * quad[side > 0 ? k : 5 - k][1];
                nrm[axis] = (float)side;
                memcpy(out + 6 * n, p, sizeof p);
                memcpy(out + 6 * n + 3, nrm, sizeof nrm);
                n++;
            }
        }
    return n;
}

/* The program's own ground for --plants-only: the heightfield sampled on a
 * coarse grid through sylva's height and normal queries, `cells` a side. */
static float *ground_grid(const terrain_heightfield *hf, int cells, int *vertices)
{
    float *v = malloc((size_t)cells * (size_t)cells * 6 * 6 * sizeof(float));
    if (!v) return NULL;
    int n = 0;
    for (int j = 0; j < cells; j++)
        for (int i = 0; i < cells; i++) {
            static const int corner[6][2] = {{0, 0}, {0, 1}, {1, 1}, {0, 0}, {1, 1}, {1, 0}};
            for (int k = 0; k < 6; k++) {
                float x = hf->size_x * (float)(i + corner[k][0]) / (float)cells;
                float z = hf->size_z * (float)(j + corner[k][1]) / (float)cells;
                float *out = v + 6 * n++;
                out[0] = x, out[1] = terrain_height(hf, x, z), out[2] = z;
                terrain_normal(hf, x, z, out + 3);
            }
        }
    *vertices = n;
    return v;
}

/* Where the view's centre line meets the ground (marching the height
 * query), or 200 m ahead when it does not within 3 km. */
static void ground_ahead(const terrain_heightfield *hf, const float eye[3], const float dir[3], vec3 out)
{
    float t = 200.0f;
    for (float s = 1.0f; s < 3000.0f; s += 1.0f) {
        float x = eye[0] + s * dir[0], z = eye[2] + s * dir[2];
        if (eye[1] + s * dir[1] <= terrain_height(hf, x, z)) {
            t = s;
            break;
        }
    }
    out[0] = eye[0] + t * dir[0];
    out[2] = eye[2] + t * dir[2];
    out[1] = terrain_height(hf, out[0], out[2]);
}

/* ---- the program ------------------------------------------------------------ */

typedef struct app {
    scene sc;
    render_world *world;
    host_mesh box, ground;
    int cube, plants_only, width, height;
} app;

/* One frame into the bound framebuffer, from the program's camera. */
static void draw_frame(app *a, const host_camera *c, float time_s, render_stats *stats)
{
    const terrain_heightfield *hf = &a->sc.terrain;
    mat4 vp;
    memcpy(vp, c->view_proj, sizeof vp);
    /* The sun as `sylva render` puts it, so the two agree. */
    render_frame_desc frame = {.width = a->width, .height = a->height,
                               .sun_azimuth_deg = fmodf(c->yaw_deg + 135.0f, 360.0f), .sun_elevation_deg = 32.0f,
                               .plants = a->sc.store, .ground = a->sc.ground, .wind = a->sc.wind, .time_s = time_s,
                               .lod_scale = a->sc.lod_scale, .pixel_error = a->sc.terrain_error_px,
                               .visibility_m = a->sc.visibility_m};
    hgl.Viewport(0, 0, a->width, a->height);
    hgl.Enable(GL_DEPTH_TEST);
    hgl.DepthFunc(GL_LESS);
    if (a->plants_only) {
        /* The program's own ground first; the forest stands on its depth. */
        hgl.ClearColor(0.5f, 0.6f, 0.7f, 1.0f);
        hgl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        mesh_draw(&a->ground, vp, (const float[3]){0.42f, 0.40f, 0.34f});
        render_world_draw_view(a->world, c->view, c->proj, &frame, RENDER_DRAW_PLANTS, stats);
    } else {
        render_world_draw_view(a->world, c->view, c->proj, &frame,
                               RENDER_DRAW_CLEAR | RENDER_DRAW_TERRAIN | RENDER_DRAW_PLANTS, stats);
    }
    if (a->cube) {
        /* Where the eye looks, standing on the ground the height query
         * gives, and big enough to be seen from there. */
        vec3 at;
        ground_ahead(hf, c->eye, c->dir, at);
        float size = fmaxf(2.0f, 0.025f * glm_vec3_distance((float *)c->eye, at));
        mat4 model, mvp;
        glm_translate_make(model, (vec3){at[0], at[1] + 0.5f * size, at[2]});
        glm_scale_uni(model, size);
        glm_mat4_mul(vp, model, mvp);
        mesh_draw(&a->box, mvp, (const float[3]){0.85f, 0.25f, 0.15f});
    }
    /* sylva's sky where neither drew. */
    render_world_draw_view(a->world, c->view, c->proj, &frame, RENDER_DRAW_SKY, NULL);
}

static render_gl_proc glfw_proc(const char *name) { return (render_gl_proc)glfwGetProcAddress(name); }

int main(int argc, char **argv)
{
    const char *scene_path = NULL, *out = "own_context.png";
    int have_camera = 0, window = 0;
    long frames = 0;
    float cam[5] = {0};
    app a = {.cube = 1, .width = 640, .height = 360};
    for (int i = 1; i < argc; i++) {
        int more = i + 1 < argc;
        if (!strcmp(argv[i], "--scene") && more) scene_path = argv[++i];
        else if (!strcmp(argv[i], "--out") && more) out = argv[++i];
        else if (!strcmp(argv[i], "--width") && more) a.width = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--height") && more) a.height = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--frames") && more) frames = atol(argv[++i]);
        else if (!strcmp(argv[i], "--no-cube")) a.cube = 0;
        else if (!strcmp(argv[i], "--plants-only")) a.plants_only = 1;
        else if (!strcmp(argv[i], "--window")) window = 1;
        else if (!strcmp(argv[i], "--camera") && more &&
                 sscanf(argv[++i], "%f,%f,%f,%f,%f", &cam[0], &cam[1], &cam[2], &cam[3], &cam[4]) == 5)
            have_camera = 1;
        else {
            fprintf(stderr, "own_context: bad argument '%s'\n", argv[i]);
            return 2;
        }
    }
    if (a.width < 16 || a.height < 16 || a.width > 4096 || a.height > 4096 || frames < 0) {
        fprintf(stderr, "own_context: --width/--height must be 16..4096, --frames 0 or more\n");
        return 2;
    }

    /* 1. The program's own context, and sylva's GL functions from it. */
    host_headless host = {0};
    GLFWwindow *win = NULL;
    if (window) {
        if (!glfwInit()) {
            fprintf(stderr, "own_context: no display for a window\n");
            return 77;
        }
        glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
        glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
        glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
        glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
        win = glfwCreateWindow(a.width, a.height, "own_context: sylva in the program's window", NULL, NULL);
        if (win) glfwMakeContextCurrent(win);
        if (!win || !host_gl_load(glfw_proc) || !render_gl_load(glfw_proc)) {
            fprintf(stderr, "own_context: no OpenGL 3.3 window here\n");
            glfwTerminate();
            return 77;
        }
        glfwGetFramebufferSize(win, &a.width, &a.height);
    } else if (!host_headless_open(&host, a.width, a.height) || !render_gl_load(host_egl_proc)) {
        /* Nothing to draw with here (no EGL, or no GL 3.3): a skip, not a failure. */
        fprintf(stderr, "own_context: no OpenGL 3.3 context through EGL here\n");
        host_headless_close(&host);
        return 77;
    }

    /* 2. The world, from a scene file, in one call; then onto the GPU. */
    sy_error err = {0};
    int status = 0;
    if (scene_open(scene_path, NULL, 0, &a.sc, &err)) {
        fprintf(stderr, "own_context: %s\n", err.msg);
        status = 2;
    } else if (render_world_create(&a.sc.terrain, &a.sc.chunks, &a.world, &err) ||
               render_world_set_plants(a.world, (const veg_species *const *)a.sc.species, a.sc.species_count, &err)) {
        fprintf(stderr, "own_context: %s\n", err.msg);
        status = 1;
    }
    float verts[36 * 6];
    if (!status && !mesh_create(&a.box, verts, unit_cube(verts))) status = 1;
    if (!status && a.plants_only) {
        int n = 0;
        float *grid = ground_grid(&a.sc.terrain, 128, &n);
        if (!grid || !mesh_create(&a.ground, grid, n)) status = 1;
        free(grid);
    }

    /* 3. The program's camera, and its frames. */
    host_camera c;
    render_stats stats = {0};
    if (!status && win) {
        float view0[5];
        host_camera_make(&c, &a.sc.terrain, have_camera ? cam : NULL, a.width, a.height);
        memcpy(view0, c.eye, sizeof c.eye);
        view0[3] = c.yaw_deg;
        view0[4] = asinf(c.dir[1]) * 57.29578f;
        double t0 = glfwGetTime(), last = t0;
        for (long f = 0; !glfwWindowShouldClose(win) && (!frames || f < frames); f++) {
            double now = glfwGetTime();
            wind_field_advance(a.sc.wind, (float)(now - last));
            last = now;
            view0[3] = fmodf(view0[3] + 0.1f, 360.0f); /* a slow turn on the spot */
            glfwGetFramebufferSize(win, &a.width, &a.height);
            if (a.width < 1 || a.height < 1) {
                glfwPollEvents();
                continue;
            }
            host_camera_make(&c, &a.sc.terrain, view0, a.width, a.height);
            hgl.BindFramebuffer(GL_FRAMEBUFFER, 0);
            draw_frame(&a, &c, (float)(now - t0), &stats);
            glfwSwapBuffers(win);
            glfwPollEvents();
            if (glfwGetKey(win, GLFW_KEY_ESCAPE) == GLFW_PRESS) glfwSetWindowShouldClose(win, GLFW_TRUE);
        }
    } else if (!status) {
        host_camera_make(&c, &a.sc.terrain, have_camera ? cam : NULL, a.width, a.height);
        draw_frame(&a, &c, 0.0f, &stats);
        /* 4. The picture, written whole or not at all. */
        if (host_headless_write_png(&host, out, &err)) printf("own_context: wrote %s\n", out);
        else fprintf(stderr, "own_context: %s\n", err.msg[0] ? err.msg : "drawing failed"), status = 1;
    }
    if (!status)
        printf("own_context: %zu terrain triangles, %zu plants (%zu LOD0, %zu LOD1, %zu impostors)%s\n",
               stats.terrain_triangles, stats.plants[0] + stats.plants[1] + stats.plants[2], stats.plants[0],
               stats.plants[1], stats.plants[2], a.cube ? ", and a cube" : "");
    mesh_destroy(&a.box);
    mesh_destroy(&a.ground);
    render_world_destroy(a.world);
    scene_free(&a.sc);
    if (win) {
        glfwDestroyWindow(win);
        glfwTerminate();
    } else {
        host_headless_close(&host);
    }
    return status;
}
