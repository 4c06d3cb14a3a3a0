#include "render/render.h"

#include <string.h>

#include "gl.h"

render_gl_table rgl;

int render_gl_load(render_gl_proc (*get_proc)(const char *name))
{
    render_gl_table t;
    int ok = 1;
    memset(&t, 0, sizeof t);
#define RENDER_GL_LOAD(type, name)                                             \
    t.name = (type)get_proc("gl" #name);                                        \
    if (!t.name) {                                                              \
        sy_log(SY_LOG_ERROR, "OpenGL function gl%s is missing", #name);         \
        ok = 0;                                                                 \
    }
    RENDER_GL_FUNCS(RENDER_GL_LOAD)
#undef RENDER_GL_LOAD
    if (ok) rgl = t;
    return ok;
}
