#include "render/render.h"

#include <string.h>

#include "gl.h"

static const render_gl_table _empty;
_Thread_local const render_gl_table *render_gl_current = &_empty;
/* render_gl_load's table, one per thread: for a host that loads GL
 * functions itself and then makes worlds, which copy it. */
static _Thread_local render_gl_table _loaded;

int render_gl_fill(render_gl_table *out, render_gl_proc (*get_proc)(const char *name))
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
    if (ok) *out = t;
    return ok;
}

int render_gl_filled(const render_gl_table *t) { return t->GetError != NULL; }

const render_gl_table *render_gl_bind(const render_gl_table *t)
{
    const render_gl_table *prev = render_gl_current;
    render_gl_current = t ? t : &_empty;
    return prev;
}

int render_gl_load(render_gl_proc (*get_proc)(const char *name))
{
    if (!render_gl_fill(&_loaded, get_proc)) return 0;
    render_gl_bind(&_loaded);
    return 1;
}
