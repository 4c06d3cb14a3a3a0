/* The interactive window: every GLFW call of sylva lives in this file. */
#include "context_internal.h"

#include <stdlib.h>
#include <string.h>

#ifndef SYLVA_HAVE_GLFW
#define SYLVA_HAVE_GLFW 1
#endif

#if SYLVA_HAVE_GLFW
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

typedef struct {
    GLFWwindow *win;
    int wireframe_presses, help_presses, hud_presses, shot_presses, select, change, saves;
    double scroll;
    double last_x, last_y;
    int have_last;
} _glfw;

static char _glfw_error[256];

static void _on_error(int code, const char *msg)
{
    snprintf(_glfw_error, sizeof _glfw_error, "%s (GLFW error 0x%x)", msg, code);
}

static void _on_key(GLFWwindow *win, int key, int scancode, int action, int mods)
{
    (void)scancode;
    (void)mods;
    _glfw *g = glfwGetWindowUserPointer(win);
    /* Held, - and = go on changing a setting. */
    if (action == GLFW_PRESS || action == GLFW_REPEAT) {
        if (key == GLFW_KEY_EQUAL || key == GLFW_KEY_KP_ADD) g->change++;
        if (key == GLFW_KEY_MINUS || key == GLFW_KEY_KP_SUBTRACT) g->change--;
    }
    if (action != GLFW_PRESS) return;
    if (key == GLFW_KEY_RIGHT_BRACKET) g->select++;
    if (key == GLFW_KEY_LEFT_BRACKET) g->select--;
    if (key == GLFW_KEY_F5) g->saves++;
    if (key == GLFW_KEY_F2) g->wireframe_presses++;
    if (key == GLFW_KEY_H || key == GLFW_KEY_F1) g->help_presses++;
    if (key == GLFW_KEY_F3) g->hud_presses++;
    if (key == GLFW_KEY_P || key == GLFW_KEY_F12) g->shot_presses++;
    if (key == GLFW_KEY_ESCAPE) glfwSetWindowShouldClose(win, GLFW_TRUE);
}

static void _on_scroll(GLFWwindow *win, double dx, double dy)
{
    (void)dx;
    _glfw *g = glfwGetWindowUserPointer(win);
    g->scroll += dy;
}

/* A host may run GLFW itself: sylva never terminates a GLFW it did not
 * start, and keeps it up while any of its own windows is open. GLFW runs
 * on the main thread only, so these need no lock. */
static int _windows;     /* sylva's windows open */
static int _started_it;  /* sylva's glfwInit started GLFW */

/* Whether GLFW is initialised (by the host, or by sylva's open windows),
 * asked without disturbing the host's error callback. */
static int _glfw_up(void)
{
    GLFWerrorfun prev = glfwSetErrorCallback(NULL);
    glfwGetError(NULL);
    glfwGetTime(); /* GLFW_NOT_INITIALIZED before glfwInit */
    int up = glfwGetError(NULL) != GLFW_NOT_INITIALIZED;
    glfwSetErrorCallback(prev);
    return up;
}

/* glfwInit with sylva's error message, the host's callback put back after. */
static int _glfw_start(void)
{
    int was_up = _glfw_up();
    _glfw_error[0] = '\0';
    GLFWerrorfun prev = glfwSetErrorCallback(_on_error);
    int ok = glfwInit();
    glfwSetErrorCallback(prev);
    if (ok && !was_up && _windows == 0) _started_it = 1;
    return ok;
}

static void _glfw_stop(void)
{
    if (_windows == 0 && _started_it) {
        glfwTerminate();
        _started_it = 0;
    }
}

int render_window_available(void)
{
    const char *x = getenv("DISPLAY"), *wl = getenv("WAYLAND_DISPLAY");
    if ((!x || !x[0]) && (!wl || !wl[0])) return 0;
    if (_glfw_up()) return 1;
    if (!_glfw_start()) return 0;
    _glfw_stop();
    return 1;
}

sy_status _render_glfw_create(render_context *ctx, const render_context_desc *desc, sy_error *err)
{
    if (!_glfw_start()) return sy_fail(err, SY_ERR_RUNTIME, "window: %s", _glfw_error);
    GLFWerrorfun host_callback = glfwSetErrorCallback(_on_error);
    glfwDefaultWindowHints();
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_SAMPLES, 0); /* multisampling happens in the offscreen target */
    glfwWindowHint(GLFW_DEPTH_BITS, 0);
    glfwWindowHint(GLFW_VISIBLE, desc->hidden ? GLFW_FALSE : GLFW_TRUE);
    GLFWwindow *win = glfwCreateWindow(ctx->width, ctx->height, desc->title ? desc->title : "sylva",
                                       NULL, NULL);
    glfwSetErrorCallback(host_callback);
    if (!win) {
        _glfw_stop();
        return sy_fail(err, SY_ERR_RUNTIME, "window: cannot open a %dx%d OpenGL 3.3 window: %s",
                       ctx->width, ctx->height, _glfw_error);
    }
    _glfw *g = sy_calloc(1, sizeof *g);
    if (!g) {
        glfwDestroyWindow(win);
        _glfw_stop();
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    }
    _windows++;
    g->win = win;
    glfwSetWindowUserPointer(win, g);
    glfwSetKeyCallback(win, _on_key);
    glfwSetScrollCallback(win, _on_scroll);
    glfwMakeContextCurrent(win);
    glfwSwapInterval(1);
    ctx->impl = g;
    return SY_OK;
}

void _render_glfw_destroy(render_context *ctx)
{
    _glfw *g = ctx->impl;
    if (!g) return;
    glfwDestroyWindow(g->win);
    _windows--;
    _glfw_stop();
    sy_free(g);
    ctx->impl = NULL;
}

render_gl_proc _render_glfw_proc(const char *name) { return (render_gl_proc)glfwGetProcAddress(name); }

void _render_glfw_size(const render_context *ctx, int *w, int *h)
{
    const _glfw *g = ctx->impl;
    glfwGetFramebufferSize(g->win, w, h);
}

void render_window_poll(render_context *ctx, render_input *out)
{
    memset(out, 0, sizeof *out);
    _glfw *g = ctx->impl;
    if (ctx->backend != RENDER_BACKEND_WINDOW || !g) {
        out->quit = 1;
        return;
    }
    glfwPollEvents();
    GLFWwindow *w = g->win;
    out->forward = glfwGetKey(w, GLFW_KEY_W) == GLFW_PRESS;
    out->back = glfwGetKey(w, GLFW_KEY_S) == GLFW_PRESS;
    out->left = glfwGetKey(w, GLFW_KEY_A) == GLFW_PRESS;
    out->right = glfwGetKey(w, GLFW_KEY_D) == GLFW_PRESS;
    out->up = glfwGetKey(w, GLFW_KEY_E) == GLFW_PRESS || glfwGetKey(w, GLFW_KEY_SPACE) == GLFW_PRESS;
    out->down = glfwGetKey(w, GLFW_KEY_Q) == GLFW_PRESS || glfwGetKey(w, GLFW_KEY_C) == GLFW_PRESS;
    out->fast = glfwGetKey(w, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS ||
                glfwGetKey(w, GLFW_KEY_RIGHT_SHIFT) == GLFW_PRESS;
    out->quit = glfwWindowShouldClose(w);
    out->toggle_wireframe = g->wireframe_presses;
    g->wireframe_presses = 0;
    out->toggle_help = g->help_presses;
    out->toggle_hud = g->hud_presses;
    out->screenshot = g->shot_presses;
    g->help_presses = g->hud_presses = g->shot_presses = 0;
    out->edit_select = g->select;
    out->edit_change = g->change;
    out->save_scene = g->saves;
    g->select = g->change = g->saves = 0;
    out->scroll = g->scroll;
    g->scroll = 0;
    out->looking = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
    /* While the right button is held the cursor is captured, so a drag
     * never runs into the screen edge. */
    glfwSetInputMode(w, GLFW_CURSOR, out->looking ? GLFW_CURSOR_DISABLED : GLFW_CURSOR_NORMAL);
    double x, y;
    glfwGetCursorPos(w, &x, &y);
    if (out->looking && g->have_last) {
        out->look_dx = x - g->last_x;
        out->look_dy = y - g->last_y;
    }
    g->last_x = x;
    g->last_y = y;
    g->have_last = out->looking;
}

void _render_glfw_swap(render_context *ctx)
{
    _glfw *g = ctx->impl;
    if (g) glfwSwapBuffers(g->win);
}

void render_window_set_title(render_context *ctx, const char *title)
{
    _glfw *g = ctx->impl;
    if (g) glfwSetWindowTitle(g->win, title);
}

#else /* built without GLFW: no window can be opened, and creating one says so */

int render_window_available(void) { return 0; }

sy_status _render_glfw_create(render_context *ctx, const render_context_desc *desc, sy_error *err)
{
    (void)ctx;
    (void)desc;
    return sy_fail(err, SY_ERR_INPUT, "this sylva was built without GLFW (SYLVA_WITH_GLFW=OFF)");
}

void _render_glfw_destroy(render_context *ctx) { (void)ctx; }

render_gl_proc _render_glfw_proc(const char *name)
{
    (void)name;
    return NULL;
}

void _render_glfw_size(const render_context *ctx, int *w, int *h)
{
    *w = ctx->width;
    *h = ctx->height;
}

void render_window_poll(render_context *ctx, render_input *out)
{
    (void)ctx;
    memset(out, 0, sizeof *out);
    out->quit = 1;
}

void _render_glfw_swap(render_context *ctx) { (void)ctx; }

void render_window_set_title(render_context *ctx, const char *title)
{
    (void)ctx;
    (void)title;
}

#endif
