#include "render/render.h"

#include "gl.h"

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

static GLuint _stage(GLenum type, const char *src, const char *name, sy_error *err)
{
    GLuint s = rgl.CreateShader(type);
    const char *parts[2] = {"#version 330 core\n", src};
    rgl.ShaderSource(s, 2, parts, NULL);
    rgl.CompileShader(s);
    if (!_shader_ok(s, 0, name, type == GL_VERTEX_SHADER ? "vertex" : "fragment", err)) {
        rgl.DeleteShader(s);
        return 0;
    }
    return s;
}

GLuint render_program(const char *name, const char *vs, const char *fs, sy_error *err)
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
