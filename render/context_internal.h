/* Private to render/: what every context backend fills in. */
#ifndef SYLVA_RENDER_CONTEXT_INTERNAL_H
#define SYLVA_RENDER_CONTEXT_INTERNAL_H

#include "render/render.h"

#include "gl.h"

/* Shared between the files of the module only: kept out of the shared
 * library's exported names. */
#pragma GCC visibility push(hidden)

struct render_context {
    render_backend backend;
    int width, height, samples;
    char renderer[256];
    /* Headless contexts draw into these framebuffer objects. */
    GLuint fbo, color_rb, depth_rb;
    GLuint resolve_fbo, resolve_rb;
    void *impl; /* the backend's own state */
    render_gl_table gl; /* this context's GL functions */
};

sy_status _render_egl_create(render_context *ctx, sy_error *err);
void _render_egl_destroy(render_context *ctx);
render_gl_proc _render_egl_proc(const char *name);

sy_status _render_osmesa_create(render_context *ctx, sy_error *err);
void _render_osmesa_destroy(render_context *ctx);
render_gl_proc _render_osmesa_proc(const char *name);

sy_status _render_glfw_create(render_context *ctx, const render_context_desc *desc, sy_error *err);
void _render_glfw_destroy(render_context *ctx);
render_gl_proc _render_glfw_proc(const char *name);
void _render_glfw_size(const render_context *ctx, int *w, int *h);
void _render_glfw_swap(render_context *ctx);

#pragma GCC visibility pop

#endif
