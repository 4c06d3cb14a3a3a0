/* What a host program brings of its own when it draws with sylva: its GL
 * function loader, and here, for running without a display, a headless
 * EGL context drawing into its own framebuffer. A game has all of this
 * already (from GLFW, SDL, glad...); sylva never sees it except through the
 * GetProcAddress handed to render_gl_load.
 *
 * Include it in one .c file of a program. */
#ifndef SYLVA_EXAMPLE_HOST_GL_H
#define SYLVA_EXAMPLE_HOST_GL_H

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <cglm/cglm.h>

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/glcorearb.h>

#include <sylva/sylva.h>

/* The host's own GL functions: only what it calls itself. */
#define HOST_GL_FUNCS(X)                                                                 \
    X(PFNGLGETERRORPROC, GetError)                                                       \
    X(PFNGLGETINTEGERVPROC, GetIntegerv)                                                 \
    X(PFNGLGETFLOATVPROC, GetFloatv)                                                     \
    X(PFNGLGETBOOLEANVPROC, GetBooleanv)                                                 \
    X(PFNGLISENABLEDPROC, IsEnabled)                                                     \
    X(PFNGLSCISSORPROC, Scissor)                                                         \
    X(PFNGLDEPTHMASKPROC, DepthMask)                                                     \
    X(PFNGLCOLORMASKPROC, ColorMask)                                                     \
    X(PFNGLCLEARDEPTHPROC, ClearDepth)                                                   \
    X(PFNGLGENTEXTURESPROC, GenTextures)                                                 \
    X(PFNGLDELETETEXTURESPROC, DeleteTextures)                                           \
    X(PFNGLBINDTEXTUREPROC, BindTexture)                                                 \
    X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                                             \
    X(PFNGLVIEWPORTPROC, Viewport)                                                       \
    X(PFNGLENABLEPROC, Enable)                                                           \
    X(PFNGLDISABLEPROC, Disable)                                                         \
    X(PFNGLCLEARPROC, Clear)                                                             \
    X(PFNGLCLEARCOLORPROC, ClearColor)                                                   \
    X(PFNGLDEPTHFUNCPROC, DepthFunc)                                                     \
    X(PFNGLCULLFACEPROC, CullFace)                                                       \
    X(PFNGLFRONTFACEPROC, FrontFace)                                                     \
    X(PFNGLPIXELSTOREIPROC, PixelStorei)                                                 \
    X(PFNGLREADPIXELSPROC, ReadPixels)                                                   \
    X(PFNGLCREATESHADERPROC, CreateShader)                                               \
    X(PFNGLSHADERSOURCEPROC, ShaderSource)                                               \
    X(PFNGLCOMPILESHADERPROC, CompileShader)                                             \
    X(PFNGLGETSHADERIVPROC, GetShaderiv)                                                 \
    X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                             \
    X(PFNGLATTACHSHADERPROC, AttachShader)                                               \
    X(PFNGLLINKPROGRAMPROC, LinkProgram)                                                 \
    X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                               \
    X(PFNGLDELETESHADERPROC, DeleteShader)                                               \
    X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                             \
    X(PFNGLUSEPROGRAMPROC, UseProgram)                                                   \
    X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                                   \
    X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                                       \
    X(PFNGLUNIFORM3FPROC, Uniform3f)                                                     \
    X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                                         \
    X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                                   \
    X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                                         \
    X(PFNGLGENBUFFERSPROC, GenBuffers)                                                   \
    X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                             \
    X(PFNGLBINDBUFFERPROC, BindBuffer)                                                   \
    X(PFNGLBUFFERDATAPROC, BufferData)                                                   \
    X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                                 \
    X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)                         \
    X(PFNGLDRAWARRAYSPROC, DrawArrays)                                                   \
    X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                                         \
    X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                                   \
    X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                                         \
    X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)                                         \
    X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                                       \
    X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                                 \
    X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                                       \
    X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, RenderbufferStorageMultisample)           \
    X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)                         \
    X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)

static struct {
#define HOST_GL_FIELD(type, name) type name;
    HOST_GL_FUNCS(HOST_GL_FIELD)
#undef HOST_GL_FIELD
} hgl;

static inline int host_gl_load(render_gl_proc (*get_proc)(const char *name))
{
#define HOST_GL_GET(type, name)                                        \
    if (!(hgl.name = (type)get_proc("gl" #name))) {                     \
        fprintf(stderr, "host: gl%s is missing\n", #name);              \
        return 0;                                                       \
    }
    HOST_GL_FUNCS(HOST_GL_GET)
#undef HOST_GL_GET
    return 1;
}

/* ---- the program's camera ----------------------------------------------- */

/* A yaw/pitch camera (`cam`: x, y, z, yaw, pitch; NULL: sylva's suggested
 * view of the terrain) as the program's own column-major view and
 * projection matrices, and its eye and view direction. */
typedef struct host_camera {
    float eye[3], dir[3], yaw_deg;
    float view[16], proj[16], view_proj[16];
} host_camera;

static inline void host_camera_make(host_camera *c, const terrain_heightfield *hf, const float *cam, int width, int height)
{
    float pitch;
    if (cam) {
        memcpy(c->eye, cam, 3 * sizeof(float));
        c->yaw_deg = cam[3], pitch = cam[4];
    } else {
        terrain_view v;
        terrain_suggest_view(hf, &v);
        memcpy(c->eye, v.eye, sizeof c->eye);
        c->yaw_deg = v.yaw_deg, pitch = v.pitch_deg;
    }
    float yaw = glm_rad(c->yaw_deg), p = glm_rad(pitch);
    vec3 eye = {c->eye[0], c->eye[1], c->eye[2]}, dir = {sinf(yaw) * cosf(p), sinf(p), -cosf(yaw) * cosf(p)},
         target, up = {0, 1, 0};
    memcpy(c->dir, dir, sizeof c->dir);
    glm_vec3_add(eye, dir, target);
    mat4 view, proj, vp;
    glm_lookat(eye, target, up, view);
    glm_perspective(glm_rad(50.0f), (float)width / (float)height, 0.5f, 3000.0f, proj);
    glm_mat4_mul(proj, view, vp);
    memcpy(c->view, view, sizeof c->view);
    memcpy(c->proj, proj, sizeof c->proj);
    memcpy(c->view_proj, vp, sizeof c->view_proj);
}

/* ---- a headless context, as a game's window would give it ---------------- */

typedef struct host_headless {
    EGLDisplay dpy;
    EGLContext ctx;
    int width, height;
    GLuint fbo, color, depth;     /* multisampled, as `sylva render` draws stills */
    GLuint resolve, resolve_color;
} host_headless;

static inline render_gl_proc host_egl_proc(const char *name) { return (render_gl_proc)eglGetProcAddress(name); }

/* Mesa's surfaceless platform: a GL 3.3 core context with no window. */
static inline int host_headless_open(host_headless *h, int width, int height)
{
    memset(h, 0, sizeof *h);
    h->width = width;
    h->height = height;
    PFNEGLGETPLATFORMDISPLAYEXTPROC get_display =
        (PFNEGLGETPLATFORMDISPLAYEXTPROC)eglGetProcAddress("eglGetPlatformDisplayEXT");
    if (!get_display) return 0;
    h->dpy = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL);
    EGLint major, minor, count = 0;
    if (h->dpy == EGL_NO_DISPLAY || !eglInitialize(h->dpy, &major, &minor) || !eglBindAPI(EGL_OPENGL_API))
        return 0;
    static const EGLint cfg_attr[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                      EGL_NONE};
    EGLConfig cfg = NULL;
    if (!eglChooseConfig(h->dpy, cfg_attr, &cfg, 1, &count) || count < 1) return 0;
    static const EGLint ctx_attr[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                      EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                      EGL_NONE};
    h->ctx = eglCreateContext(h->dpy, cfg, EGL_NO_CONTEXT, ctx_attr);
    if (h->ctx == EGL_NO_CONTEXT || !eglMakeCurrent(h->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, h->ctx)) return 0;
    if (!host_gl_load(host_egl_proc)) return 0;
    hgl.GenFramebuffers(1, &h->fbo);
    hgl.BindFramebuffer(GL_FRAMEBUFFER, h->fbo);
    hgl.GenRenderbuffers(1, &h->color);
    hgl.BindRenderbuffer(GL_RENDERBUFFER, h->color);
    hgl.RenderbufferStorageMultisample(GL_RENDERBUFFER, 4, GL_RGBA8, width, height);
    hgl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, h->color);
    hgl.GenRenderbuffers(1, &h->depth);
    hgl.BindRenderbuffer(GL_RENDERBUFFER, h->depth);
    hgl.RenderbufferStorageMultisample(GL_RENDERBUFFER, 4, GL_DEPTH_COMPONENT24, width, height);
    hgl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, h->depth);
    int ok = hgl.CheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    hgl.GenFramebuffers(1, &h->resolve);
    hgl.BindFramebuffer(GL_FRAMEBUFFER, h->resolve);
    hgl.GenRenderbuffers(1, &h->resolve_color);
    hgl.BindRenderbuffer(GL_RENDERBUFFER, h->resolve_color);
    hgl.RenderbufferStorageMultisample(GL_RENDERBUFFER, 0, GL_RGBA8, width, height);
    hgl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, h->resolve_color);
    ok = ok && hgl.CheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    hgl.BindFramebuffer(GL_FRAMEBUFFER, h->fbo);
    hgl.Viewport(0, 0, width, height);
    return ok;
}

/* The frame drawn so far, top row first, into `img` (8-bit RGBA). */
static inline int host_headless_read(host_headless *h, sy_image *img)
{
    sy_error err = {0};
    if (sy_image_alloc(img, h->width, h->height, 4, 8, &err)) return 0;
    hgl.BindFramebuffer(GL_READ_FRAMEBUFFER, h->fbo);
    hgl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, h->resolve);
    hgl.BlitFramebuffer(0, 0, h->width, h->height, 0, 0, h->width, h->height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    hgl.BindFramebuffer(GL_READ_FRAMEBUFFER, h->resolve);
    hgl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    unsigned char *px = img->pixels;
    size_t row = (size_t)h->width * 4;
    for (int y = 0; y < h->height; y++) /* GL rows run bottom-up */
        hgl.ReadPixels(0, h->height - 1 - y, h->width, 1, GL_RGBA, GL_UNSIGNED_BYTE, px + row * (size_t)y);
    hgl.BindFramebuffer(GL_FRAMEBUFFER, h->fbo);
    return hgl.GetError() == GL_NO_ERROR;
}

/* The frame as a PNG at `path`, written whole or not at all. */
static inline int host_headless_write_png(host_headless *h, const char *path, sy_error *err)
{
    sy_image img = {0};
    void *png = NULL;
    size_t size = 0;
    sy_atomic_file af;
    int ok = host_headless_read(h, &img) && sy_image_encode_png(&img, &png, &size, err) == SY_OK &&
             sy_atomic_open(&af, path, err) == SY_OK;
    if (ok) {
        ok = fwrite(png, 1, size, af.fp) == size;
        if (ok) ok = sy_atomic_commit(&af, err) == SY_OK;
        else sy_atomic_abort(&af);
    }
    sy_free(png);
    sy_image_free(&img);
    return ok;
}

static inline void host_headless_close(host_headless *h)
{
    if (h->ctx && hgl.DeleteFramebuffers) {
        GLuint fbos[2] = {h->fbo, h->resolve}, rbs[3] = {h->color, h->depth, h->resolve_color};
        hgl.DeleteFramebuffers(2, fbos);
        hgl.DeleteRenderbuffers(3, rbs);
        eglMakeCurrent(h->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(h->dpy, h->ctx);
    }
    if (h->dpy) eglTerminate(h->dpy);
    memset(h, 0, sizeof *h);
}

#endif
