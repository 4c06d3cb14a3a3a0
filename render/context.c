#include "context_internal.h"

#include <stdlib.h>
#include <string.h>

/* The build's backends (SYLVA_WITH_*); a build without the options has all. */
#ifndef SYLVA_HAVE_EGL
#define SYLVA_HAVE_EGL 1
#endif
#ifndef SYLVA_HAVE_OSMESA
#define SYLVA_HAVE_OSMESA 1
#endif
#ifndef SYLVA_HAVE_GLFW
#define SYLVA_HAVE_GLFW 1
#endif

int render_backend_built(render_backend b)
{
    switch (b) {
    case RENDER_BACKEND_EGL: return SYLVA_HAVE_EGL;
    case RENDER_BACKEND_OSMESA: return SYLVA_HAVE_OSMESA;
    case RENDER_BACKEND_WINDOW: return SYLVA_HAVE_GLFW;
    default: return SYLVA_HAVE_EGL || SYLVA_HAVE_OSMESA;
    }
}

const char *render_backend_name(render_backend b)
{
    switch (b) {
    case RENDER_BACKEND_EGL: return "egl";
    case RENDER_BACKEND_OSMESA: return "osmesa";
    case RENDER_BACKEND_WINDOW: return "window";
    default: return "auto";
    }
}

static void _destroy_backend(render_context *ctx)
{
    if (ctx->backend == RENDER_BACKEND_EGL) _render_egl_destroy(ctx);
    else if (ctx->backend == RENDER_BACKEND_OSMESA) _render_osmesa_destroy(ctx);
    else if (ctx->backend == RENDER_BACKEND_WINDOW) _render_glfw_destroy(ctx);
}

static void _release(render_context *ctx);

static void _free_offscreen(render_context *ctx)
{
    if (ctx->backend != RENDER_BACKEND_AUTO && rgl.DeleteFramebuffers) {
        GLuint fbos[2] = {ctx->fbo, ctx->resolve_fbo};
        GLuint rbs[3] = {ctx->color_rb, ctx->depth_rb, ctx->resolve_rb};
        if (ctx->fbo) rgl.DeleteFramebuffers(2, fbos);
        if (ctx->color_rb) rgl.DeleteRenderbuffers(3, rbs);
    }
    ctx->fbo = ctx->resolve_fbo = ctx->color_rb = ctx->depth_rb = ctx->resolve_rb = 0;
}

/* Colour and depth renderbuffers of the context's size and sample count
 * in a framebuffer (and a resolve target when multisampled); 0, with
 * nothing left behind, when the GL cannot make them: out of memory, or a
 * size it refuses for all its limits say. */
static int _try_offscreen(render_context *ctx)
{
    for (int k = 0; k < 16 && rgl.GetError() != GL_NO_ERROR; k++) {
    }
    int ms = ctx->samples > 1 ? ctx->samples : 0;
    rgl.GenFramebuffers(1, &ctx->fbo);
    rgl.BindFramebuffer(GL_FRAMEBUFFER, ctx->fbo);
    rgl.GenRenderbuffers(1, &ctx->color_rb);
    rgl.BindRenderbuffer(GL_RENDERBUFFER, ctx->color_rb);
    rgl.RenderbufferStorageMultisample(GL_RENDERBUFFER, ms, GL_RGBA8, ctx->width, ctx->height);
    rgl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, ctx->color_rb);
    rgl.GenRenderbuffers(1, &ctx->depth_rb);
    rgl.BindRenderbuffer(GL_RENDERBUFFER, ctx->depth_rb);
    rgl.RenderbufferStorageMultisample(GL_RENDERBUFFER, ms, GL_DEPTH_COMPONENT24, ctx->width, ctx->height);
    rgl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, ctx->depth_rb);
    int ok = rgl.CheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    if (ok && ms) {
        rgl.GenFramebuffers(1, &ctx->resolve_fbo);
        rgl.BindFramebuffer(GL_FRAMEBUFFER, ctx->resolve_fbo);
        rgl.GenRenderbuffers(1, &ctx->resolve_rb);
        rgl.BindRenderbuffer(GL_RENDERBUFFER, ctx->resolve_rb);
        rgl.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, ctx->width, ctx->height);
        rgl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, ctx->resolve_rb);
        ok = rgl.CheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    }
    ok = ok && rgl.GetError() == GL_NO_ERROR;
    if (!ok) _free_offscreen(ctx);
    rgl.BindFramebuffer(GL_FRAMEBUFFER, ctx->fbo);
    return ok;
}

/* Every backend draws into these; a window blits them to its own
 * framebuffer at swap, so multisampling is chosen after we know the GPU.
 * A size past what the context can do is the caller's input, and the
 * message says the most it can. */
static sy_status _make_offscreen(render_context *ctx, sy_error *err)
{
    GLint max_samples = 1, max_rb = 0, vp[2] = {0, 0};
    rgl.GetIntegerv(GL_MAX_SAMPLES, &max_samples);
    rgl.GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_rb);
    rgl.GetIntegerv(GL_MAX_VIEWPORT_DIMS, vp);
    int max_w = max_rb < vp[0] ? max_rb : vp[0], max_h = max_rb < vp[1] ? max_rb : vp[1];
    if (max_w > 0 && max_h > 0 && (ctx->width > max_w || ctx->height > max_h))
        return sy_fail(err, SY_ERR_INPUT, "a %dx%d frame: %s draws at most %dx%d", ctx->width, ctx->height,
                       ctx->renderer, max_w, max_h);
    int samples = ctx->samples > max_samples ? max_samples : ctx->samples;
    ctx->samples = samples < 1 ? 1 : samples;
    if (_try_offscreen(ctx)) return SY_OK;
    if (ctx->samples > 1) {
        int asked = ctx->samples;
        ctx->samples = 1;
        if (_try_offscreen(ctx)) {
            sy_log(SY_LOG_INFO, "a %dx%d frame with %d samples does not fit; drawing it without multisampling",
                   ctx->width, ctx->height, asked);
            return SY_OK;
        }
    }
    /* Not even without multisampling: find a large frame of this shape
     * that the context does make, so the message can say it. Each try
     * costs its size in memory touched, so the sides shrink by sqrt(2) a
     * try until one fits, then the gap is halved until within an eighth. */
    int w = ctx->width, h = ctx->height, lo = 0, hi = 1024; /* lo/1024 of the size fits, hi/1024 fails */
    for (int tries = 0; tries < 24 && hi - lo > 1; tries++) {
        int mid = lo ? (lo + hi) / 2 : (int)((double)hi / 1.41421356);
        ctx->width = (int)((long long)w * mid / 1024);
        ctx->height = (int)((long long)h * mid / 1024);
        if (ctx->width < 1 || ctx->height < 1) break;
        int fits = _try_offscreen(ctx);
        if (fits) _free_offscreen(ctx);
        *(fits ? &lo : &hi) = mid;
        if (lo && tries > 0 && hi - lo < hi / 8) break; /* within an eighth: enough to say */
    }
    ctx->width = w;
    ctx->height = h;
    int fit_w = (int)((long long)w * lo / 1024), fit_h = (int)((long long)h * lo / 1024);
    if (fit_w < 1 || fit_h < 1)
        return sy_fail(err, SY_ERR_RUNTIME, "%s cannot make a %dx%d frame, nor any of that shape", ctx->renderer, w, h);
    return sy_fail(err, SY_ERR_INPUT, "a %dx%d frame: %s cannot hold it; at most about %dx%d of this shape", w, h,
                   ctx->renderer, fit_w, fit_h);
}

static sy_status _create_one(render_context *ctx, render_backend b, const render_context_desc *desc,
                             sy_error *err)
{
    ctx->backend = b;
    sy_status st;
    render_gl_proc (*proc)(const char *);
    if (b == RENDER_BACKEND_EGL) {
        st = _render_egl_create(ctx, err);
        proc = _render_egl_proc;
    } else if (b == RENDER_BACKEND_OSMESA) {
        st = _render_osmesa_create(ctx, err);
        proc = _render_osmesa_proc;
    } else {
        st = _render_glfw_create(ctx, desc, err);
        proc = _render_glfw_proc;
    }
    if (st) {
        ctx->backend = RENDER_BACKEND_AUTO;
        return st;
    }
    if (!render_gl_fill(&ctx->gl, proc)) {
        _destroy_backend(ctx);
        ctx->backend = RENDER_BACKEND_AUTO;
        return sy_fail(err, SY_ERR_RUNTIME, "%s: OpenGL 3.3 core functions missing", render_backend_name(b));
    }
    render_gl_bind(&ctx->gl);
    const char *r = (const char *)rgl.GetString(GL_RENDERER);
    snprintf(ctx->renderer, sizeof ctx->renderer, "%s", r ? r : "unknown");
    /* Multisampling costs a software rasteriser about three times the frame;
     * by default it is kept for GPUs. */
    if (ctx->samples == 0) ctx->samples = render_context_software(ctx) ? 1 : 4;
    if (b == RENDER_BACKEND_WINDOW) _render_glfw_size(ctx, &ctx->width, &ctx->height);
    return _make_offscreen(ctx, err);
}

sy_status render_context_create(const render_context_desc *desc, render_context **out, sy_error *err)
{
    *out = NULL;
    render_context_desc d = desc ? *desc : (render_context_desc){0};
    if (!d.width) d.width = 1280;
    if (!d.height) d.height = 720;
    if (d.width < 1 || d.height < 1 || d.width > 16384 || d.height > 16384)
        return sy_fail(err, SY_ERR_INPUT, "image size %dx%d: each side must be 1..16384", d.width, d.height);
    render_context *ctx = sy_calloc(1, sizeof *ctx);
    if (!ctx) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    ctx->width = d.width;
    ctx->height = d.height;
    ctx->samples = d.samples;
    sy_status st;
    if (d.backend == RENDER_BACKEND_AUTO) {
        sy_error egl_err = {0};
        st = _create_one(ctx, RENDER_BACKEND_EGL, &d, &egl_err);
        if (st) {
            _release(ctx);
            sy_log(SY_LOG_INFO, "EGL unavailable (%s); trying OSMesa", egl_err.msg);
            st = _create_one(ctx, RENDER_BACKEND_OSMESA, &d, err);
        }
    } else {
        st = _create_one(ctx, d.backend, &d, err);
    }
    if (st) {
        render_context_destroy(ctx);
        return st;
    }
    *out = ctx;
    return SY_OK;
}

/* Frees the framebuffers (while the context is current) and the backend. */
static void _release(render_context *ctx)
{
    _free_offscreen(ctx);
    _destroy_backend(ctx);
    ctx->backend = RENDER_BACKEND_AUTO;
}

void render_context_destroy(render_context *ctx)
{
    if (!ctx) return;
    const render_gl_table *prev = render_gl_bind(&ctx->gl);
    _release(ctx);
    render_gl_bind(prev == &ctx->gl ? NULL : prev);
    sy_free(ctx);
}

render_backend render_context_backend(const render_context *ctx) { return ctx->backend; }
const char *render_context_renderer(const render_context *ctx) { return ctx->renderer; }

int render_context_software(const render_context *ctx)
{
    static const char *soft[] = {"llvmpipe", "softpipe", "swrast", "SwiftShader"};
    for (size_t k = 0; k < sizeof soft / sizeof soft[0]; k++)
        if (strstr(ctx->renderer, soft[k])) return 1;
    return 0;
}

int render_context_samples(const render_context *ctx) { return ctx->samples; }

void render_context_size(const render_context *ctx, int *width, int *height)
{
    *width = ctx->width;
    *height = ctx->height;
}

void render_context_begin_frame(render_context *ctx)
{
    render_gl_bind(&ctx->gl);
    if (ctx->backend == RENDER_BACKEND_WINDOW) {
        /* Follow the window's size; a minimised window keeps the old one. */
        int w, h;
        _render_glfw_size(ctx, &w, &h);
        if (w > 0 && h > 0 && (w != ctx->width || h != ctx->height)) {
            _free_offscreen(ctx);
            ctx->width = w;
            ctx->height = h;
            sy_error err = {0};
            if (_make_offscreen(ctx, &err)) sy_log(SY_LOG_ERROR, "%s", err.msg);
        }
    }
    rgl.BindFramebuffer(GL_FRAMEBUFFER, ctx->fbo);
}

void render_window_swap(render_context *ctx)
{
    if (ctx->backend != RENDER_BACKEND_WINDOW) return;
    render_gl_bind(&ctx->gl);
    rgl.BindFramebuffer(GL_READ_FRAMEBUFFER, ctx->fbo);
    rgl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    rgl.BlitFramebuffer(0, 0, ctx->width, ctx->height, 0, 0, ctx->width, ctx->height, GL_COLOR_BUFFER_BIT,
                        GL_NEAREST);
    rgl.BindFramebuffer(GL_FRAMEBUFFER, ctx->fbo);
    _render_glfw_swap(ctx);
}

sy_status render_context_read(render_context *ctx, sy_image *out, sy_error *err)
{
    int w, h;
    render_context_size(ctx, &w, &h);
    sy_status st = sy_image_alloc(out, w, h, 4, 8, err);
    if (st) return st;
    render_gl_bind(&ctx->gl);
    if (ctx->resolve_fbo) {
        rgl.BindFramebuffer(GL_READ_FRAMEBUFFER, ctx->fbo);
        rgl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, ctx->resolve_fbo);
        rgl.BlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
        rgl.BindFramebuffer(GL_READ_FRAMEBUFFER, ctx->resolve_fbo);
    } else {
        rgl.BindFramebuffer(GL_READ_FRAMEBUFFER, ctx->fbo);
    }
    rgl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    rgl.ReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, out->pixels);
    rgl.BindFramebuffer(GL_FRAMEBUFFER, ctx->fbo);
    GLenum e = rgl.GetError();
    if (e != GL_NO_ERROR) {
        sy_image_free(out);
        return sy_fail(err, SY_ERR_RUNTIME, "reading the frame failed (GL error 0x%x)", e);
    }
    /* GL rows run bottom-up; images run top-down. */
    size_t row = (size_t)w * 4;
    unsigned char *p = out->pixels, tmp[4 * 4096];
    for (int y = 0; y < h / 2; y++) {
        unsigned char *a = p + row * (size_t)y, *b = p + row * (size_t)(h - 1 - y);
        for (size_t off = 0; off < row; off += sizeof tmp) {
            size_t n = row - off < sizeof tmp ? row - off : sizeof tmp;
            memcpy(tmp, a + off, n);
            memcpy(a + off, b + off, n);
            memcpy(b + off, tmp, n);
        }
    }
    return SY_OK;
}

void render_context_finish(render_context *ctx)
{
    render_gl_bind(&ctx->gl);
    rgl.Finish();
}
