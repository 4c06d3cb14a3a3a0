/* Headless GL through EGL without any window system: a GPU's EGL device
 * when there is one, else Mesa's surfaceless platform (llvmpipe). Drawing
 * goes into framebuffer objects, so no EGL surface is needed. */
#include "context_internal.h"

#ifndef SYLVA_HAVE_EGL
#define SYLVA_HAVE_EGL 1
#endif

#if SYLVA_HAVE_EGL
#include <string.h>

#include <EGL/egl.h>
#include <EGL/eglext.h>

typedef struct {
    EGLDisplay dpy;
    EGLContext ctx;
} _egl;

static int _has_ext(const char *list, const char *name)
{
    size_t n = strlen(name);
    for (const char *p = list; p && (p = strstr(p, name)); p += n)
        if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return 1;
    return 0;
}

/* A hardware EGL device if any, else a software one, else none. */
static EGLDisplay _device_display(PFNEGLGETPLATFORMDISPLAYEXTPROC get_display)
{
    PFNEGLQUERYDEVICESEXTPROC query_devices =
        (PFNEGLQUERYDEVICESEXTPROC)eglGetProcAddress("eglQueryDevicesEXT");
    PFNEGLQUERYDEVICESTRINGEXTPROC query_string =
        (PFNEGLQUERYDEVICESTRINGEXTPROC)eglGetProcAddress("eglQueryDeviceStringEXT");
    if (!query_devices || !query_string) return EGL_NO_DISPLAY;
    EGLDeviceEXT devices[16];
    EGLint n = 0;
    if (!query_devices(16, devices, &n) || n <= 0) return EGL_NO_DISPLAY;
    int pick = -1;
    for (int pass = 0; pass < 2 && pick < 0; pass++)
        for (EGLint i = 0; i < n && pick < 0; i++) {
            const char *ext = query_string(devices[i], EGL_EXTENSIONS);
            int software = _has_ext(ext, "EGL_MESA_device_software");
            if (pass == 1 || !software) pick = (int)i;
        }
    return pick < 0 ? EGL_NO_DISPLAY : get_display(EGL_PLATFORM_DEVICE_EXT, devices[pick], NULL);
}

static int _egl_try(_egl *e, EGLDisplay dpy)
{
    EGLint major, minor;
    if (dpy == EGL_NO_DISPLAY || !eglInitialize(dpy, &major, &minor)) return 0;
    e->dpy = dpy;
    const char *ext = eglQueryString(dpy, EGL_EXTENSIONS);
    if (!_has_ext(ext, "EGL_KHR_surfaceless_context") || !eglBindAPI(EGL_OPENGL_API)) return 0;
    /* Surfaceless configs only offer pbuffers; the default asks for windows. */
    static const EGLint cfg_attr[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                      EGL_OPENGL_BIT, EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8,
                                      EGL_BLUE_SIZE, 8, EGL_NONE};
    EGLConfig cfg = NULL;
    EGLint count = 0;
    if (!eglChooseConfig(dpy, cfg_attr, &cfg, 1, &count) || count < 1) {
        if (!_has_ext(ext, "EGL_KHR_no_config_context")) return 0;
        cfg = (EGLConfig)0; /* EGL_NO_CONFIG_KHR */
    }
    static const EGLint ctx_attr[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                      EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                      EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    e->ctx = eglCreateContext(dpy, cfg, EGL_NO_CONTEXT, ctx_attr);
    if (e->ctx == EGL_NO_CONTEXT) return 0;
    return eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, e->ctx) == EGL_TRUE;
}

static void _egl_release(_egl *e)
{
    if (e->dpy != EGL_NO_DISPLAY) {
        eglMakeCurrent(e->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        if (e->ctx != EGL_NO_CONTEXT) eglDestroyContext(e->dpy, e->ctx);
        eglTerminate(e->dpy);
    }
    e->dpy = EGL_NO_DISPLAY;
    e->ctx = EGL_NO_CONTEXT;
}

sy_status _render_egl_create(render_context *ctx, sy_error *err)
{
    const char *client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    PFNEGLGETPLATFORMDISPLAYEXTPROC get_display =
        (PFNEGLGETPLATFORMDISPLAYEXTPROC)eglGetProcAddress("eglGetPlatformDisplayEXT");
    if (!client || !get_display)
        return sy_fail(err, SY_ERR_RUNTIME, "EGL: no platform display support");
    _egl *e = sy_calloc(1, sizeof *e);
    if (!e) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    e->dpy = EGL_NO_DISPLAY;
    e->ctx = EGL_NO_CONTEXT;
    int ok = 0;
    if (_has_ext(client, "EGL_EXT_platform_device")) {
        ok = _egl_try(e, _device_display(get_display));
        if (!ok) _egl_release(e);
    }
    if (!ok && _has_ext(client, "EGL_MESA_platform_surfaceless")) {
        ok = _egl_try(e, get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL));
        if (!ok) _egl_release(e);
    }
    if (!ok) {
        EGLint code = eglGetError();
        sy_free(e);
        return sy_fail(err, SY_ERR_RUNTIME, "EGL: no OpenGL 3.3 core context (error 0x%x)", code);
    }
    ctx->impl = e;
    return SY_OK;
}

void _render_egl_destroy(render_context *ctx)
{
    if (!ctx->impl) return;
    _egl_release(ctx->impl);
    sy_free(ctx->impl);
    ctx->impl = NULL;
}

render_gl_proc _render_egl_proc(const char *name) { return (render_gl_proc)eglGetProcAddress(name); }

#else /* built without EGL: creating a context says so */

sy_status _render_egl_create(render_context *ctx, sy_error *err)
{
    (void)ctx;
    return sy_fail(err, SY_ERR_INPUT, "this sylva was built without EGL (SYLVA_WITH_EGL=OFF)");
}

void _render_egl_destroy(render_context *ctx) { (void)ctx; }

render_gl_proc _render_egl_proc(const char *name)
{
    (void)name;
    return NULL;
}

#endif
