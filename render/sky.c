#include "world_internal.h"

/* The ray through a pixel, eye to far plane, is inv_view_proj of its
 * far point over that point's w, less the eye. Its direction is that of
 * the numerator alone, (far.xyz - eye * far.w), which is linear across
 * the screen: worked out per corner and interpolated, it spares every
 * pixel two matrix products. */
static const char *_sky_vs =
    "uniform mat4 u_inv_view_proj;\n"
    "uniform vec3 u_eye;\n"
    "noperspective out vec3 v_ray;\n"
    "void main() {\n"
    "    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2)) * 2.0 - 1.0;\n"
    "    vec4 far = u_inv_view_proj * vec4(p, 1.0, 1.0);\n"
    "    v_ray = far.xyz - u_eye * far.w;\n"
    "    gl_Position = vec4(p, 1.0, 1.0);\n"
    "}\n";

/* Shared with the terrain so the fog fades into exactly this sky. */
const char *render_sky_glsl =
    "uniform vec3 u_sun_dir, u_sun_color, u_zenith, u_horizon;\n"
    /* x^(1/2.2) on [0, 1] within 0.55/255, exact at 0 and 1: three square
     * roots and a multiply-add cost a software rasteriser a fraction of
     * pow's logarithm and exponential, on every pixel of every pass. */
    "vec3 gamma_encode(vec3 x) {\n"
    "    vec3 s = sqrt(x), q = sqrt(s);\n"
    "    return 0.99788 * s + 0.07334 * q - 0.07122 * x;\n"
    "}\n"
    "vec3 sky_color(vec3 dir) {\n"
    "    float up = max(dir.y, 0.0);\n"
    "    vec3 c = mix(u_horizon, u_zenith, gamma_encode(vec3(up)).x);\n" /* up^0.45 */
    "    float below = clamp(-dir.y * 4.0, 0.0, 1.0);\n"
    "    c = mix(c, u_horizon * 0.82, below);\n"
    "    float s = max(dot(dir, u_sun_dir), 0.0);\n"
    "    float s8 = s * s;\n"
    "    s8 *= s8;\n"
    "    s8 *= s8;\n"
    "    float s64 = s8 * s8;\n"
    "    s64 *= s64 * s64 * s64;\n"
    "    c += u_sun_color * (0.22 * s8 + 0.35 * s64);\n"
    "    return c;\n"
    "}\n"
    /* The haze between the eye and a point: its colour (the sky's, the
     * horizon's below it) and how much of the point's light it takes. */
    "uniform vec3 u_eye;\n"
    "uniform vec2 u_fog;\n" /* density per metre, where it closes */
    "vec4 air(vec3 world) {\n"
    "    vec3 d = world - u_eye;\n"
    "    float dist = length(d);\n"
    "    d /= max(dist, 1e-3);\n"
    /* The terrain's LOD choice weighs errors by the same fog (_contrast in terrain_draw.c). */
    "    float fog = max(1.0 - exp(-dist * u_fog.x), smoothstep(0.6 * u_fog.y, u_fog.y, dist));\n"
    "    return vec4(sky_color(normalize(vec3(d.x, max(d.y, 0.0) * 0.3, d.z))), fog);\n"
    "}\n"
    "vec3 to_display(vec3 c) {\n"
    "    c = c / (1.0 + 0.18 * c);\n"
    "    return gamma_encode(clamp(c, 0.0, 1.0));\n"
    "}\n";

static const char *_sky_fs_main =
    "noperspective in vec3 v_ray;\n"
    "out vec4 o_color;\n"
    "void main() {\n"
    "    vec3 dir = normalize(v_ray);\n"
    "    vec3 c = sky_color(dir);\n"
    "    float s = dot(dir, u_sun_dir);\n"
    "    c += u_sun_color * 6.0 * smoothstep(0.99985, 0.99993, s);\n"
    "    o_color = vec4(to_display(c), 1.0);\n"
    "}\n";

sy_status render_sky_create(render_sky *sky, sy_error *err)
{
    sky->program = render_program("sky", (const char *[]){_sky_vs, NULL},
                                  (const char *[]){render_sky_glsl, _sky_fs_main, NULL}, err);
    if (!sky->program) return SY_ERR_RUNTIME;
    rgl.GenVertexArrays(1, &sky->vao);
    return SY_OK;
}

void render_sky_destroy(render_sky *sky)
{
    if (sky->program) rgl.DeleteProgram(sky->program);
    if (sky->vao) rgl.DeleteVertexArrays(1, &sky->vao);
    sky->program = sky->vao = 0;
}

void render_sky_set_uniforms(GLuint p, const render_frame_state *fs)
{
    rgl.Uniform3fv(render_uniform(p, "u_sun_dir"), 1, fs->sun_dir);
    rgl.Uniform3fv(render_uniform(p, "u_sun_color"), 1, fs->sun_color);
    rgl.Uniform3fv(render_uniform(p, "u_zenith"), 1, fs->sky_zenith);
    rgl.Uniform3fv(render_uniform(p, "u_horizon"), 1, fs->sky_horizon);
    rgl.Uniform3fv(render_uniform(p, "u_eye"), 1, fs->eye);
    rgl.Uniform2f(render_uniform(p, "u_fog"), fs->fog_density, fs->fog_end);
}

/* Drawn last, at the far plane, through the depth test: only the pixels
 * that nothing else covered run the sky's shader. */
void render_sky_draw(render_sky *sky, const render_frame_state *fs)
{
    rgl.UseProgram(sky->program);
    rgl.UniformMatrix4fv(render_uniform(sky->program, "u_inv_view_proj"), 1, GL_FALSE, fs->inv_view_proj);
    render_sky_set_uniforms(sky->program, fs);
    rgl.Enable(GL_DEPTH_TEST);
    rgl.DepthFunc(GL_LEQUAL);
    rgl.DepthMask(GL_FALSE);
    rgl.Disable(GL_CULL_FACE);
    rgl.BindVertexArray(sky->vao);
    rgl.DrawArrays(GL_TRIANGLES, 0, 3);
    rgl.BindVertexArray(0);
    rgl.DepthMask(GL_TRUE);
    rgl.DepthFunc(GL_LESS);
}
