/* Headless GL through OSMesa (Mesa's older off-screen interface, gone from
 * current Mesa releases but present in Debian 12): the fallback when EGL
 * cannot give a context. */
#include "context_internal.h"

#ifndef SYLVA_HAVE_OSMESA
#define SYLVA_HAVE_OSMESA 1
#endif

#if SYLVA_HAVE_OSMESA
#include <GL/osmesa.h>

typedef struct {
    OSMesaContext ctx;
    unsigned char *buffer;
} _osmesa;

sy_status _render_osmesa_create(render_context *ctx, sy_error *err)
{
    static const int attr[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24,
                               OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                               OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    _osmesa *o = sy_calloc(1, sizeof *o);
    if (!o) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    o->ctx = OSMesaCreateContextAttribs(attr, NULL);
    if (!o->ctx) {
        sy_free(o);
        return sy_fail(err, SY_ERR_RUNTIME, "OSMesa: cannot create an OpenGL 3.3 core context");
    }
    /* Drawing goes to framebuffer objects; the context's own buffer is only
     * needed to make it current. */
    o->buffer = sy_malloc(4 * 16);
    if (!o->buffer || !OSMesaMakeCurrent(o->ctx, o->buffer, GL_UNSIGNED_BYTE, 4, 4)) {
        OSMesaDestroyContext(o->ctx);
        sy_free(o->buffer);
        sy_free(o);
        return sy_fail(err, SY_ERR_RUNTIME, "OSMesa: cannot make the context current");
    }
    ctx->impl = o;
    return SY_OK;
}

void _render_osmesa_destroy(render_context *ctx)
{
    _osmesa *o = ctx->impl;
    if (!o) return;
    OSMesaMakeCurrent(NULL, NULL, GL_UNSIGNED_BYTE, 0, 0);
    OSMesaDestroyContext(o->ctx);
    sy_free(o->buffer);
    sy_free(o);
    ctx->impl = NULL;
}

render_gl_proc _render_osmesa_proc(const char *name) { return (render_gl_proc)OSMesaGetProcAddress(name); }

#else /* built without OSMesa: creating a context says so */

sy_status _render_osmesa_create(render_context *ctx, sy_error *err)
{
    (void)ctx;
    return sy_fail(err, SY_ERR_INPUT, "this sylva was built without OSMesa (SYLVA_WITH_OSMESA=OFF)");
}

void _render_osmesa_destroy(render_context *ctx) { (void)ctx; }

render_gl_proc _render_osmesa_proc(const char *name)
{
    (void)name;
    return NULL;
}

#endif
