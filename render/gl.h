/* Private to render/: GL function tables, each filled from one context's
 * GetProcAddress. Code calls GL as rgl.Clear(...), through the table bound
 * on the calling thread: a context binds its own while it is used, a world
 * its own (taken from the context it was made in) inside each of its
 * calls, so worlds in different contexts, or in a host's, never share one. */
#ifndef SYLVA_RENDER_GL_H
#define SYLVA_RENDER_GL_H

#include <GL/glcorearb.h>

#include "render/render.h"

/* Shared between the files of the module only: kept out of the shared
 * library's exported names. */
#pragma GCC visibility push(hidden)

#define RENDER_GL_FUNCS(X)                                                            \
    X(PFNGLGETERRORPROC, GetError)                                                    \
    X(PFNGLGETSTRINGPROC, GetString)                                                  \
    X(PFNGLGETINTEGERVPROC, GetIntegerv)                                              \
    X(PFNGLGETFLOATVPROC, GetFloatv)                                                  \
    X(PFNGLGETBOOLEANVPROC, GetBooleanv)                                              \
    X(PFNGLISENABLEDPROC, IsEnabled)                                                  \
    X(PFNGLCLEARPROC, Clear)                                                          \
    X(PFNGLCLEARCOLORPROC, ClearColor)                                                \
    X(PFNGLCLEARDEPTHPROC, ClearDepth)                                                \
    X(PFNGLVIEWPORTPROC, Viewport)                                                    \
    X(PFNGLENABLEPROC, Enable)                                                        \
    X(PFNGLDISABLEPROC, Disable)                                                      \
    X(PFNGLDEPTHFUNCPROC, DepthFunc)                                                  \
    X(PFNGLDEPTHMASKPROC, DepthMask)                                                  \
    X(PFNGLCOLORMASKPROC, ColorMask)                                                  \
    X(PFNGLCULLFACEPROC, CullFace)                                                    \
    X(PFNGLFRONTFACEPROC, FrontFace)                                                  \
    X(PFNGLPOLYGONMODEPROC, PolygonMode)                                              \
    X(PFNGLPOLYGONOFFSETPROC, PolygonOffset)                                          \
    X(PFNGLBLENDFUNCPROC, BlendFunc)                                                  \
    X(PFNGLFINISHPROC, Finish)                                                        \
    X(PFNGLFLUSHPROC, Flush)                                                          \
    X(PFNGLPIXELSTOREIPROC, PixelStorei)                                              \
    X(PFNGLREADPIXELSPROC, ReadPixels)                                                \
    X(PFNGLREADBUFFERPROC, ReadBuffer)                                                \
    X(PFNGLDRAWBUFFERPROC, DrawBuffer)                                                \
    X(PFNGLDRAWBUFFERSPROC, DrawBuffers)                                              \
    X(PFNGLGENTEXTURESPROC, GenTextures)                                              \
    X(PFNGLDELETETEXTURESPROC, DeleteTextures)                                        \
    X(PFNGLBINDTEXTUREPROC, BindTexture)                                              \
    X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                                          \
    X(PFNGLTEXIMAGE2DPROC, TexImage2D)                                                \
    X(PFNGLTEXSUBIMAGE2DPROC, TexSubImage2D)                                          \
    X(PFNGLTEXIMAGE3DPROC, TexImage3D)                                                \
    X(PFNGLTEXSUBIMAGE3DPROC, TexSubImage3D)                                          \
    X(PFNGLTEXPARAMETERIPROC, TexParameteri)                                          \
    X(PFNGLTEXPARAMETERFPROC, TexParameterf)                                          \
    X(PFNGLGENERATEMIPMAPPROC, GenerateMipmap)                                        \
    X(PFNGLGENBUFFERSPROC, GenBuffers)                                                \
    X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                          \
    X(PFNGLBINDBUFFERPROC, BindBuffer)                                                \
    X(PFNGLBUFFERDATAPROC, BufferData)                                                \
    X(PFNGLBUFFERSUBDATAPROC, BufferSubData)                                          \
    X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                                      \
    X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                                \
    X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                                      \
    X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)                      \
    X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                              \
    X(PFNGLVERTEXATTRIBIPOINTERPROC, VertexAttribIPointer)                            \
    X(PFNGLVERTEXATTRIBDIVISORPROC, VertexAttribDivisor)                              \
    X(PFNGLCREATESHADERPROC, CreateShader)                                            \
    X(PFNGLSHADERSOURCEPROC, ShaderSource)                                            \
    X(PFNGLCOMPILESHADERPROC, CompileShader)                                          \
    X(PFNGLGETSHADERIVPROC, GetShaderiv)                                              \
    X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                                    \
    X(PFNGLDELETESHADERPROC, DeleteShader)                                            \
    X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                          \
    X(PFNGLATTACHSHADERPROC, AttachShader)                                            \
    X(PFNGLBINDATTRIBLOCATIONPROC, BindAttribLocation)                                \
    X(PFNGLLINKPROGRAMPROC, LinkProgram)                                              \
    X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                            \
    X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                                  \
    X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                          \
    X(PFNGLUSEPROGRAMPROC, UseProgram)                                                \
    X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                                \
    X(PFNGLUNIFORM1IPROC, Uniform1i)                                                  \
    X(PFNGLUNIFORM1FPROC, Uniform1f)                                                  \
    X(PFNGLUNIFORM2FPROC, Uniform2f)                                                  \
    X(PFNGLUNIFORM3FPROC, Uniform3f)                                                  \
    X(PFNGLUNIFORM4FPROC, Uniform4f)                                                  \
    X(PFNGLUNIFORM2FVPROC, Uniform2fv)                                                \
    X(PFNGLUNIFORM3FVPROC, Uniform3fv)                                                \
    X(PFNGLUNIFORM4FVPROC, Uniform4fv)                                                \
    X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                                    \
    X(PFNGLDRAWARRAYSPROC, DrawArrays)                                                \
    X(PFNGLDRAWELEMENTSPROC, DrawElements)                                            \
    X(PFNGLDRAWELEMENTSBASEVERTEXPROC, DrawElementsBaseVertex)                        \
    X(PFNGLMULTIDRAWELEMENTSBASEVERTEXPROC, MultiDrawElementsBaseVertex)              \
    X(PFNGLDRAWARRAYSINSTANCEDPROC, DrawArraysInstanced)                              \
    X(PFNGLDRAWELEMENTSINSTANCEDPROC, DrawElementsInstanced)                          \
    X(PFNGLDRAWELEMENTSINSTANCEDBASEVERTEXPROC, DrawElementsInstancedBaseVertex)      \
    X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                                      \
    X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                                \
    X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                                      \
    X(PFNGLFRAMEBUFFERTEXTURE2DPROC, FramebufferTexture2D)                            \
    X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)                      \
    X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)                        \
    X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)                                      \
    X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                                    \
    X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                              \
    X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                                    \
    X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)                              \
    X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, RenderbufferStorageMultisample)        \
    X(PFNGLGENQUERIESPROC, GenQueries)                                                \
    X(PFNGLDELETEQUERIESPROC, DeleteQueries)                                          \
    X(PFNGLBEGINQUERYPROC, BeginQuery)                                                \
    X(PFNGLENDQUERYPROC, EndQuery)                                                    \
    X(PFNGLGETQUERYOBJECTUI64VPROC, GetQueryObjectui64v)

typedef struct render_gl_table {
#define RENDER_GL_FIELD(type, name) type name;
    RENDER_GL_FUNCS(RENDER_GL_FIELD)
#undef RENDER_GL_FIELD
} render_gl_table;

/* The table this thread calls through; never NULL (an empty table before
 * any is bound). */
extern _Thread_local const render_gl_table *render_gl_current;
#define rgl (*render_gl_current)
/* Fills a table from get_proc; 0 (with the missing function logged) when
 * a GL 3.3 core function is missing. */
int render_gl_fill(render_gl_table *t, render_gl_proc (*get_proc)(const char *name));
/* Binds a table on this thread and returns the one bound before, for the
 * caller to bind again when it is done. */
const render_gl_table *render_gl_bind(const render_gl_table *t);
/* Whether a table has been filled. */
int render_gl_filled(const render_gl_table *t);

/* Private helpers shared inside render/. */
/* Compiles and links a program from the pieces of each stage's source, in
 * order, each list ending with NULL. */
GLuint render_program(const char *name, const char *const *vs, const char *const *fs, sy_error *err);
GLint render_uniform(GLuint program, const char *name);
/* h continued by the current context's GL_RENDERER and GL_VERSION: what a
 * cached bake of this GL must be keyed by. */
uint64_t render_gl_key(uint64_t h);

#pragma GCC visibility pop

#endif
