#include "world_internal.h"

#include <string.h>

/* Text and flat shapes over a finished frame, in pixels from the top-left
 * corner: stb's easy font (strokes as quads) made into triangles, one
 * colour a draw, blended so a panel behind text can be translucent. */

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wmissing-braces"
#pragma GCC diagnostic ignored "-Wunused-function"
#include <stb_easy_font.h>
#pragma GCC diagnostic pop

struct render_overlay {
    GLuint program, vao, vbo;
    GLint u_screen, u_color;
};

static const char *_overlay_vs =
    "layout(location = 0) in vec2 a_pos;\n"
    "uniform vec2 u_screen;\n"
    "void main() { gl_Position = vec4(a_pos.x / u_screen.x * 2.0 - 1.0, 1.0 - a_pos.y / u_screen.y * 2.0, 0.0, 1.0); }\n";
static const char *_overlay_fs = "uniform vec4 u_color;\nout vec4 o_color;\nvoid main() { o_color = u_color; }\n";

sy_status render_overlay_create(render_overlay **out, sy_error *err)
{
    *out = NULL;
    render_overlay *o = sy_calloc(1, sizeof *o);
    if (!o) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    o->program = render_program("overlay", (const char *[]){_overlay_vs, NULL}, (const char *[]){_overlay_fs, NULL}, err);
    if (!o->program) {
        sy_free(o);
        return SY_ERR_RUNTIME; /* the shader has said why */
    }
    o->u_screen = render_uniform(o->program, "u_screen");
    o->u_color = render_uniform(o->program, "u_color");
    rgl.GenVertexArrays(1, &o->vao);
    rgl.GenBuffers(1, &o->vbo);
    *out = o;
    return SY_OK;
}

void render_overlay_destroy(render_overlay *o)
{
    if (!o) return;
    rgl.DeleteProgram(o->program);
    rgl.DeleteVertexArrays(1, &o->vao);
    rgl.DeleteBuffers(1, &o->vbo);
    sy_free(o);
}

void render_overlay_triangles(render_overlay *o, int width, int height, const float *xy, int vertex_count,
                              const float rgba[4])
{
    if (!o || vertex_count < 3) return;
    rgl.Viewport(0, 0, width, height);
    rgl.BindVertexArray(o->vao);
    rgl.BindBuffer(GL_ARRAY_BUFFER, o->vbo);
    rgl.BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)((size_t)vertex_count * 2 * sizeof(float)), xy, GL_STREAM_DRAW);
    rgl.EnableVertexAttribArray(0);
    rgl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 2 * sizeof(float), (const void *)0);
    rgl.UseProgram(o->program);
    rgl.Uniform2f(o->u_screen, (float)width, (float)height);
    rgl.Uniform4fv(o->u_color, 1, rgba);
    GLboolean depth = rgl.IsEnabled(GL_DEPTH_TEST), blend = rgl.IsEnabled(GL_BLEND);
    rgl.Disable(GL_DEPTH_TEST);
    rgl.Enable(GL_BLEND);
    rgl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    rgl.DrawArrays(GL_TRIANGLES, 0, vertex_count);
    if (depth) rgl.Enable(GL_DEPTH_TEST);
    if (!blend) rgl.Disable(GL_BLEND);
    rgl.BindVertexArray(0);
}

void render_overlay_text_size(const char *text, float scale, float *w, float *h)
{
    char *copy = sy_strdup(text ? text : "");
    *w = copy ? (float)stb_easy_font_width(copy) * scale : 0.0f;
    *h = copy ? (float)stb_easy_font_height(copy) * scale : 0.0f;
    sy_free(copy);
}

void render_overlay_text(render_overlay *o, int width, int height, float x, float y, float scale, const char *text,
                         const float rgba[4], const float panel_rgba[4])
{
    if (!o || !text || !text[0]) return;
    enum { QUAD_BYTES = 4 * 16 };
    size_t n = strlen(text);
    char *copy = sy_strdup(text);
    /* stb needs at most about 270 bytes a character. */
    size_t bytes = 300 * n + QUAD_BYTES;
    char *buf = sy_malloc(bytes);
    float *tri = sy_malloc(bytes / QUAD_BYTES * 12 * sizeof(float));
    if (copy && buf && tri) {
        if (panel_rgba) {
            float w = (float)stb_easy_font_width(copy) * scale, h = (float)stb_easy_font_height(copy) * scale;
            float m = 4.0f * scale, x0 = x - m, y0 = y - m, x1 = x + w + m, y1 = y + h + m;
            const float box[12] = {x0, y0, x1, y0, x1, y1, x0, y0, x1, y1, x0, y1};
            render_overlay_triangles(o, width, height, box, 6, panel_rgba);
        }
        int quads = stb_easy_font_print(0, 0, copy, NULL, buf, (int)(bytes < 0x7fffffff ? bytes : 0x7fffffff));
        /* stb gives quads of 4 vertices of (x, y, z, colour); make triangles. */
        int k = 0;
        for (int q = 0; q < quads; q++) {
            const char *v = buf + (size_t)q * QUAD_BYTES;
            static const int order[6] = {0, 1, 2, 0, 2, 3};
            for (int i = 0; i < 6; i++) {
                const float *c = (const float *)(v + order[i] * 16);
                tri[k++] = x + c[0] * scale;
                tri[k++] = y + c[1] * scale;
            }
        }
        render_overlay_triangles(o, width, height, tri, k / 2, rgba);
    }
    sy_free(copy);
    sy_free(buf);
    sy_free(tri);
}
