#include "render/render.h"

#include "gl.h"

#include <string.h>

static int _shader_ok(GLuint obj, int is_program, const char *name, const char *stage, sy_error *err)
{
    GLint ok = 0;
    if (is_program) rgl.GetProgramiv(obj, GL_LINK_STATUS, &ok);
    else rgl.GetShaderiv(obj, GL_COMPILE_STATUS, &ok);
    if (ok) return 1;
    char log[1024] = "";
    if (is_program) rgl.GetProgramInfoLog(obj, sizeof log, NULL, log);
    else rgl.GetShaderInfoLog(obj, sizeof log, NULL, log);
    sy_fail(err, SY_ERR_RUNTIME, "shader %s (%s): %s", name, stage, log);
    return 0;
}

/* One stage from its pieces in order (NULL-terminated), after the version
 * line: the GL joins them, so no source is cut to fit a buffer. */
static GLuint _stage(GLenum type, const char *const *src, const char *name, sy_error *err)
{
    enum { MAX_PARTS = 16 };
    const char *parts[MAX_PARTS + 1] = {"#version 330 core\n"};
    GLsizei n = 1;
    while (n <= MAX_PARTS && src[n - 1]) {
        parts[n] = src[n - 1];
        n++;
    }
    if (n > MAX_PARTS && src[n - 1]) {
        sy_fail(err, SY_ERR_RUNTIME, "shader %s: more than %d source parts", name, MAX_PARTS);
        return 0;
    }
    GLuint s = rgl.CreateShader(type);
    rgl.ShaderSource(s, n, parts, NULL);
    rgl.CompileShader(s);
    if (!_shader_ok(s, 0, name, type == GL_VERTEX_SHADER ? "vertex" : "fragment", err)) {
        rgl.DeleteShader(s);
        return 0;
    }
    return s;
}

GLuint render_program(const char *name, const char *const *vs, const char *const *fs, sy_error *err)
{
    GLuint v = _stage(GL_VERTEX_SHADER, vs, name, err);
    if (!v) return 0;
    GLuint f = _stage(GL_FRAGMENT_SHADER, fs, name, err);
    if (!f) {
        rgl.DeleteShader(v);
        return 0;
    }
    GLuint p = rgl.CreateProgram();
    rgl.AttachShader(p, v);
    rgl.AttachShader(p, f);
    rgl.LinkProgram(p);
    rgl.DeleteShader(v);
    rgl.DeleteShader(f);
    if (!_shader_ok(p, 1, name, "link", err)) {
        rgl.DeleteProgram(p);
        return 0;
    }
    return p;
}

GLint render_uniform(GLuint program, const char *name) { return rgl.GetUniformLocation(program, name); }

uint64_t render_gl_key(uint64_t h)
{
    const GLenum names[2] = {GL_RENDERER, GL_VERSION};
    for (int i = 0; i < 2; i++) {
        const char *s = (const char *)rgl.GetString(names[i]);
        h = sy_hash_bytes(h, s ? s : "", s ? strlen(s) + 1 : 1);
    }
    return h;
}
