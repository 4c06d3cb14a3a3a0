/* A host that runs GLFW itself: sylva's window backend must leave the
 * host's GLFW up, its window alive and its error callback in place.
 * Exits 0 when it does, 1 when not, 77 without a display. Run by
 * window_test.sh under a virtual X server. */
#include "render/render.h"

#include <stdio.h>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

static int host_errors;
static void host_on_error(int code, const char *msg)
{
    (void)code;
    (void)msg;
    host_errors++;
}

int main(void)
{
    glfwSetErrorCallback(host_on_error);
    if (!glfwInit()) return 77;
    glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
    GLFWwindow *mine = glfwCreateWindow(64, 64, "host", NULL, NULL);
    if (!mine) {
        glfwTerminate();
        return 77;
    }
    int fails = 0;
    if (!render_window_available()) fails++, fprintf(stderr, "glfw_host: no window available beside the host's\n");
    for (int round = 0; round < 2; round++) { /* twice: a second open and close must not stop GLFW either */
        render_context_desc cd = {.backend = RENDER_BACKEND_WINDOW, .width = 96, .height = 64, .hidden = 1};
        render_context *ctx = NULL;
        sy_error err = {0};
        if (render_context_create(&cd, &ctx, &err)) {
            fprintf(stderr, "glfw_host: %s\n", err.msg);
            fails++;
        }
        render_context_destroy(ctx);
    }
    glfwGetError(NULL);
    glfwMakeContextCurrent(mine);
    int visible = glfwGetWindowAttrib(mine, GLFW_VISIBLE);
    int code = glfwGetError(NULL);
    if (code != GLFW_NO_ERROR || visible) fails++, fprintf(stderr, "glfw_host: the host's window is gone (0x%x)\n", code);
    GLFWerrorfun cb = glfwSetErrorCallback(NULL);
    if (cb != host_on_error) fails++, fprintf(stderr, "glfw_host: the host's error callback was replaced\n");
    glfwDestroyWindow(mine);
    glfwTerminate();
    if (!fails) printf("glfw_host: the host's GLFW, window and error callback are as it left them\n");
    return fails ? 1 : 0;
}
