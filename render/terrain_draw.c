#include "world_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Chunk meshes live in pages: a vertex and an index buffer cut into slots
 * of one size, that of the largest mesh of one LOD. Each LOD has its own
 * pages, added as more of its chunks are drawn and dropped when they empty,
 * so memory follows the LODs in use rather than the full-detail worst case.
 * When LODs change, only the chunks whose mesh changes (their own LOD, or
 * a neighbour's, whose edge they share) are made again, and only once they
 * are in view; out of view their stale meshes give their slots back. Chunks
 * behind nearer ground are skipped (terrain_chunks_hidden), and the rest
 * drawn nearest first, those short of the canopy band by a shader
 * without it.
 *
 * The ground's material and light depend on the place and the sun, not on
 * the view, so they are baked once per sun direction into a surface texture
 * (from the full-resolution relief, so coarse distant chunks keep the look
 * of the real ground). A frame fetches it, adds near the eye the noise
 * octaves finer than a texel, and applies the fog. */

typedef struct _page {
    GLuint vao, vbo, ibo;
    int used; /* slots taken */
} _page;

typedef struct _near {
    int canopy; /* drawn with the canopy layer: its box reaches into the band */
    float d;    /* from the eye to the chunk's box */
    size_t k;
} _near;

typedef struct _pool {
    size_t slot_v, slot_i; /* vertices and indices a slot holds */
    int per_page;          /* slots per page */
    int max_pages;         /* enough for every chunk at this LOD */
    int npages;            /* pages that exist, the first ones of `pages` */
    int lowest_free;       /* no slot below it is free */
    _page *pages;          /* max_pages */
    unsigned char *taken;  /* per slot of max_pages * per_page */
} _pool;

struct render_terrain {
    const terrain_heightfield *hf;
    const terrain_chunks *chunks;
    GLuint program[2]; /* the ground without, and with, the canopy layer */
    GLuint normal_tex, light_tex;
    float light_sun[3]; /* the sun direction light_tex was baked for */
    float *sun_vis;     /* that bake's sun visibility, light_w x light_h */
    int light_w, light_h;
    /* A bake for another sun under way (render_terrain_relight_step):
     * its rows so far, pending_rows of them, for pending_sun. */
    float *pending_vis;
    float pending_sun[3];
    int pending_rows;
    float *sky;         /* sky visibility at half the light's resolution: the sun does not change it */
    const char *cache_dir; /* where the first light is kept between runs, or NULL */
    uint64_t hf_key;       /* the heights' hash for its entries (0: not made yet) */
    GLuint bake_program, surface_tex;
    int surface_w, surface_h;
    GLuint canopy_tex;     /* the forest's far field, or 0 (render_terrain_set_canopy) */
    GLuint grain_tex;      /* the crowns' grain over the canopy layer (_make_grain) */
    float canopy_band[2];
    float surface_sun[3]; /* the sun direction surface_tex was baked for */
    size_t nchunks;
    _pool *pools;         /* per LOD */
    int built_any;        /* 0 until the first frame's LODs are in prev_lod */
    int *lod, *prev_lod;  /* per chunk: LOD this frame and the last */
    int *built_lod;       /* per chunk: LOD of its stored mesh (-1: none) */
    int *slot;            /* per chunk: slot in that LOD's pool (-1: none) */
    GLsizei *count;       /* per chunk: indices stored */
    unsigned char *dirty; /* per chunk: mesh changed by this frame's LODs */
    unsigned char *stale; /* per chunk: stored mesh out of date, or none */
    unsigned char *hidden; /* per chunk in view: behind nearer ground (terrain_chunks_hidden) */
    terrain_horizon *horizon; /* what the chunks drawn raise, for the plants */
    size_t *todo;         /* the chunks whose meshes a frame makes */
    float *stage_v;       /* a batch of them being made (_batch), kept from frame to frame */
    uint32_t *stage_i;
    size_t *stage_n;
    size_t stage_v_cap, stage_i_cap, stage_n_cap;
    float *morph;         /* per chunk: this frame's morph toward its next LOD */
    GLuint morph_tex;     /* the same, chunks_x x chunks_z, for the vertex shader */
    /* draw lists, nearest chunk first */
    size_t *visible;
    _near *order;
    GLsizei *draw_count;
    const void **draw_offset;
    GLint *draw_base;
};

/* A vertex: its position, its morph targets (terrain_chunk_morph_targets)
 * and its chunk's index. */
enum { _VERTEX = 8 };

/* Per vertex, what is smooth across a triangle: the haze, and how far into
 * the band where the canopy takes over from the plants the vertex lies.
 * First the vertex morphs with its chunk (and the neighbour whose edge
 * it lies on) toward the next LOD: terrain_morph_height, term for term. */
static const char *_terrain_vs_main =
    "layout(location = 0) in vec3 a_xyz;\n"
    "layout(location = 1) in vec4 a_morph;\n" /* height at own, neighbour's, both morphs; 1 + edge or 0 */
    "layout(location = 2) in float a_chunk;\n"
    "uniform mat4 u_view_proj;\n"
    "uniform vec3 u_canopy_band;\n" /* start, end (m from the eye), 1 when there is a canopy */
    "uniform sampler2D u_morph;\n"
    "uniform int u_chunks_x;\n"
    "out vec3 v_world;\n"
    "out vec4 v_air;\n"
    "out vec2 v_canopy;\n" /* the canopy's weight, and the layers of it a slanting view crosses */
    "float morph_of(int k) { return texelFetch(u_morph, ivec2(k % u_chunks_x, k / u_chunks_x), 0).r; }\n"
    "void main() {\n"
    "    int own = int(a_chunk + 0.5), edge = int(a_morph.w + 0.5) - 1;\n"
    "    float ma = morph_of(own), y = a_xyz.y;\n"
    "    if (edge < 0) {\n"
    "        y = y + (a_morph.x - y) * ma;\n"
    "    } else {\n"
    "        int nb = own + (edge == 0 ? -1 : edge == 1 ? 1 : edge == 2 ? -u_chunks_x : u_chunks_x);\n"
    "        float mb = morph_of(nb), b = a_morph.x, c = a_morph.y;\n"
    "        if (own > nb) { b = a_morph.y; c = a_morph.x; float m = ma; ma = mb; mb = m; }\n"
    "        float lo = y + (b - y) * ma, hi = c + (a_morph.z - c) * ma;\n"
    "        y = lo + (hi - lo) * mb;\n"
    "    }\n"
    "    vec3 a_pos = vec3(a_xyz.x, y, a_xyz.z);\n"
    "    v_world = a_pos;\n"
    "    v_air = air(a_pos);\n"
    "    vec3 d = a_pos - u_eye;\n"
    "    float dist = length(d);\n"
    "    float w = u_canopy_band.z * clamp((dist - u_canopy_band.x) / (u_canopy_band.y - u_canopy_band.x), 0.0, 1.0);\n"
    "    v_canopy = vec2(w, 1.0 / max(abs(d.y) / max(dist, 1e-3), 0.08));\n"
    "    gl_Position = u_view_proj * vec4(a_pos, 1.0);\n"
    "}\n";

/* Value noise and fbm shared by the surface bake and the near-field detail,
 * so the detail a pixel adds continues the octaves the bake left out. */
static const char *_terrain_noise_glsl =
    "float hash(vec2 p) {\n"
    "    p = fract(p * vec2(443.897, 441.423));\n"
    "    p += dot(p, p.yx + 19.19);\n"
    "    return fract((p.x + p.y) * p.x);\n"
    "}\n"
    "float vnoise(vec2 p) {\n"
    "    vec2 i = floor(p), f = fract(p);\n"
    "    vec2 u = f * f * (3.0 - 2.0 * f);\n"
    "    return mix(mix(hash(i), hash(i + vec2(1, 0)), u.x),\n"
    "               mix(hash(i + vec2(0, 1)), hash(i + vec2(1, 1)), u.x), u.y);\n"
    "}\n"
    "const mat2 OCTAVE = mat2(1.6, 1.2, -1.2, 1.6);\n"
    /* How much of an octave survives a footprint of x cycles: octaves finer
     * than a pixel (or a texel) fade to their mean instead of shimmering. */
    "float fade(float x) { return 1.0 - smoothstep(0.25, 0.6, x); }\n"
    "float fbm(vec2 p, float px) {\n"
    "    float s = 0.0, a = 0.5, n = 0.0;\n"
    "    for (int o = 0; o < 5; o++) {\n"
    "        s += a * mix(0.5, vnoise(p), fade(px));\n"
    "        n += a;\n"
    "        p = OCTAVE * p;\n"
    "        px *= 2.0;\n"
    "        a *= 0.5;\n"
    "    }\n"
    "    return s / n;\n"
    "}\n"
    /* The lit colour is kept gamma-encoded (gamma 2: a pixel decodes it
     * with one multiply) over [0, SURFACE_RANGE], so dark ground keeps its
     * precision in 8 bits. */
    "const float SURFACE_RANGE = 2.0;\n"
    /* The forest's canopy layer is kept the same way (render_forest_canopy). */
    "const float CANOPY_RANGE = 2.0;\n";

/* One triangle over the whole surface texture, x and z in metres. */
static const char *_terrain_bake_vs =
    "uniform vec2 u_size;\n"
    "out vec2 v_xz;\n"
    "void main() {\n"
    "    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));\n"
    "    v_xz = p * u_size;\n"
    "    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);\n"
    "}\n";

/* The lit ground colour before fog, seen from straight above. Alpha holds
 * how strongly the colour follows the `fine` noise (relative change per
 * unit), which the near-field detail needs to continue it. */
static const char *_terrain_bake_fs_main =
    "in vec2 v_xz;\n"
    "uniform sampler2D u_normals;\n"
    "uniform sampler2D u_light;\n"
    "uniform sampler2D u_heights;\n"
    "uniform vec2 u_size;\n"
    "uniform vec2 u_samples;\n"
    "uniform vec2 u_height_range;\n"
    "out vec4 o_color;\n"
    "void main() {\n"
    /* Sample k of the heightfield sits at the centre of texel k. */
    "    vec2 huv = (v_xz / u_size * (u_samples - 1.0) + 0.5) / u_samples;\n"
    "    float y = u_height_range.x + texture(u_heights, huv).r * (u_height_range.y - u_height_range.x);\n"
    "    vec3 v_world = vec3(v_xz.x, y, v_xz.y);\n"
    "    vec2 uv = v_world.xz / u_size;\n"
    "    vec3 n = normalize(texture(u_normals, uv).xyz * 2.0 - 1.0);\n"
    "    vec2 light = texture(u_light, uv).rg;\n"
    "    float px = length(fwidth(v_world.xz));\n"
    "    float slope = degrees(acos(clamp(n.y, 0.0, 1.0)));\n"
    "    float alt = (v_world.y - u_height_range.x) / max(u_height_range.y - u_height_range.x, 1.0);\n"
    "    float big = fbm(v_world.xz * 0.012, px * 0.012);\n"
    "    float mid = fbm(v_world.xz * 0.11, px * 0.11);\n"
    "    float fine = fbm(v_world.xz * 0.9, px * 0.9);\n"
    "    vec3 grass = mix(vec3(0.080, 0.135, 0.030), vec3(0.165, 0.190, 0.055), big);\n"
    "    grass = mix(grass, vec3(0.190, 0.170, 0.070), smoothstep(0.55, 0.8, mid) * 0.5);\n"
    "    vec3 d_grass = grass * 0.5;\n"
    "    grass *= 0.75 + 0.5 * fine;\n"
    "    vec3 soil = mix(vec3(0.150, 0.105, 0.065), vec3(0.230, 0.180, 0.120), mid);\n"
    "    vec3 d_soil = soil * 0.4;\n"
    "    soil *= 0.8 + 0.4 * fine;\n"
    "    float strata = fbm(vec2(v_world.y * 0.35, (v_world.x + v_world.z) * 0.01), px * 0.35);\n"
    "    vec3 rock = mix(vec3(0.075, 0.070, 0.063), vec3(0.185, 0.165, 0.145), 0.5 * strata + 0.5 * big);\n"
    "    rock *= 0.75 + 0.5 * mid;\n"
    "    vec3 d_rock = rock * 0.8;\n"
    "    rock *= 0.6 + 0.8 * fine;\n"
    "    vec3 snow = vec3(0.80, 0.83, 0.88);\n"
    "    vec3 d_snow = snow * 0.08;\n"
    "    snow *= 0.92 + 0.08 * fine;\n"
    "    float s = slope + (mid - 0.5) * 14.0 + (fine - 0.5) * 6.0;\n"
    "    float w_soil = smoothstep(27.0, 31.0, s) * 0.85 + smoothstep(0.64, 0.74, mid) * (1.0 - smoothstep(0.0, 0.25, alt)) * 0.7;\n"
    "    float w_rock = smoothstep(32.0, 37.0, s);\n"
    "    float snow_line = 0.78 + (big - 0.5) * 0.12;\n"
    "    float w_snow = smoothstep(snow_line, snow_line + 0.05, alt) * (1.0 - smoothstep(38.0, 48.0, s));\n"
    "    vec3 albedo = mix(grass, soil, clamp(w_soil, 0.0, 1.0));\n"
    "    albedo = mix(albedo, rock, w_rock);\n"
    "    albedo = mix(albedo, snow, w_snow);\n"
    "    vec3 d_albedo = mix(d_grass, d_soil, clamp(w_soil, 0.0, 1.0));\n"
    "    d_albedo = mix(d_albedo, d_rock, w_rock);\n"
    "    d_albedo = mix(d_albedo, d_snow, w_snow);\n"
    "    float sun = max(dot(n, u_sun_dir), 0.0) * light.r;\n"
    "    float sky = light.g * light.g;\n"
    "    vec3 sky_amb = mix(u_horizon * 0.5, u_zenith * 1.2, 0.5 + 0.5 * n.y) * sky;\n"
    "    vec3 bounce = u_sun_color * 0.10 * (1.0 - n.y) * sky;\n"
    "    vec3 c = albedo * (u_sun_color * sun * 2.0 + sky_amb * 0.85 + bounce);\n"
    "    const vec3 lum = vec3(0.3, 0.55, 0.15);\n"
    "    float gain = dot(d_albedo, lum) / max(dot(albedo, lum), 1e-4);\n"
    "    o_color = vec4(sqrt(clamp(c / SURFACE_RANGE, 0.0, 1.0)), clamp(gain, 0.0, 1.0));\n"
    "}\n";

/* Per pixel: the baked colour, plus the octaves the bake averaged out where
 * a texel is bigger than the pixel; each detail loop stops at the first
 * octave finer than the pixel, so distant ground pays for one fetch.
 * FIRST_FINE and FIRST_STRATA, the first octave of each noise the bake
 * leaves out, are compiled in. The loops' end, u_octaves (5), is a uniform
 * on purpose: a loop bounded at compile time is unrolled into masked code
 * that pays for every octave on every pixel (llvmpipe, which runs pixels
 * in SIMD groups, only leaves a real loop once all of a group is done).
 * The `mid` noise gets no detail: its octaves finer than a metre change
 * the colour by 2% at most, and its hue more than its brightness. */
static const char *_terrain_fs_main =
    "in vec3 v_world;\n"
    "in vec4 v_air;\n"
    "in vec2 v_canopy;\n"
    "uniform sampler2D u_surface;\n"
    "uniform sampler2D u_canopy;\n"
    "uniform sampler2D u_grain;\n"
    "uniform vec2 u_size;\n"
    "uniform int u_wireframe;\n"
    "uniform float u_bake_px;\n"     /* footprint the bake faded its octaves with */
    "uniform int u_octaves;\n"
    "const float GRAIN_PER_M = 0.01875;\n" /* _make_grain's tile: 8 crowns of 6.7 m */
    "out vec4 o_color;\n"
    /* fbm(p, px) minus what the bake kept of it. */
    "float detail(vec2 p, float f, int first, float px) {\n"
    "    float s = 0.0, a = 0.5;\n"
    "    for (int o = 0; o < first; o++) { p = OCTAVE * p; f *= 2.0; a *= 0.5; }\n"
    "    for (int o = first; o < u_octaves; o++) {\n"
    "        float w = fade(px * f) - fade(u_bake_px * f);\n"
    "        if (w <= 0.0) break;\n"
    "        s += a * (vnoise(p) - 0.5) * w;\n"
    "        p = OCTAVE * p;\n"
    "        f *= 2.0;\n"
    "        a *= 0.5;\n"
    "    }\n"
    "    return s / 0.96875;\n"
    "}\n"
    "void main() {\n"
    "    if (u_wireframe != 0) { o_color = vec4(0.05, 0.08, 0.05, 1.0); return; }\n"
    "    vec2 uv = v_world.xz / u_size;\n"
    "    vec4 surf = texture(u_surface, uv);\n"
    "    vec3 ground = surf.rgb * surf.rgb * SURFACE_RANGE;\n"
    "    float px = length(fwidth(v_world.xz));\n"
    "    float d_fine = detail(v_world.xz * 0.9, 0.9, FIRST_FINE, px);\n"
    /* The gain says which material is there: rock follows `fine` most.
     * Only rock has strata; elsewhere an endless footprint stops their
     * loop at once. */
    "    float rock = clamp((surf.a - 0.5) / 0.3, 0.0, 1.0);\n"
    "    float d_strata = detail(vec2(v_world.y * 0.35, (v_world.x + v_world.z) * 0.01), 0.35, FIRST_STRATA,\n"
    "                            rock > 0.0 ? px : 1e9);\n"
    "    ground *= max(1.0 + surf.a * d_fine + 0.42 * rock * d_strata, 0.0);\n"
    /* The far-field canopy comes in across the band as the plants leave.
     * Seen at a slant a wood hides more of the ground than its crowns'
     * share from above: the light crosses 1/|dir.y| layers of it. Both
     * fetches are made by every pixel, outside the branch, where the
     * rasteriser takes one level of detail per 2x2 quad: cheaper than
     * gradients carried into the branch. Chunks wholly short of the band
     * are drawn without any of it (CANOPY 0). */
    "#if CANOPY\n"
    "    vec4 cn = texture(u_canopy, uv);\n"
    "    float crowns = texture(u_grain, v_world.xz * GRAIN_PER_M).r * 1.5 - 0.75;\n"
    "    if (v_canopy.x > 0.0) {\n"
    "        float seen = 1.0 - pow(1.0 - min(cn.a, 0.999), v_canopy.y);\n"
    /* The layer's texels hold a wood's mean; crowns lit on one side and
     * dark on the other, and the gaps between them, make its grain: two
     * octaves of noise at a crown's size from a tiling texture, whose
     * mipmaps fade it to its mean (0) as the pixel outgrows a crown. */
    "        vec3 wood = cn.rgb * cn.rgb * CANOPY_RANGE * max(1.0 + 2.0 * crowns, 0.0);\n"
    "        ground = mix(ground, wood, seen * v_canopy.x);\n"
    "    }\n"
    "#endif\n"
    "    o_color = vec4(to_display(mix(ground, v_air.rgb, v_air.a)), 1.0);\n"
    "}\n";

/* The canopy's grain: value noise of two octaves, 8 and 16 cells across
 * a 64-texel tile that repeats (each lattice value taken modulo the
 * tile), stored as (v + 0.75) / 1.5 for v in [-0.75, 0.75], mipmapped so
 * a distant pixel gets the mean. One fetch stands for the 8 hashes the
 * same noise costs worked out per pixel. */
static void _make_grain(render_terrain *t)
{
    enum { N = 64 };
    unsigned char px[N * N];
    for (int y = 0; y < N; y++)
        for (int x = 0; x < N; x++) {
            float v = 0.0f, amp = 1.0f;
            for (int cells = 8; cells <= 16; cells *= 2, amp *= 0.5f) {
                float fx = (float)x * (float)cells / N, fy = (float)y * (float)cells / N;
                int ix = (int)fx, iy = (int)fy;
                float ux = fx - (float)ix, uy = fy - (float)iy;
                ux = ux * ux * (3.0f - 2.0f * ux), uy = uy * uy * (3.0f - 2.0f * uy);
                float c[4];
                for (int k = 0; k < 4; k++) {
                    uint32_t h = (uint32_t)((ix + (k & 1)) % cells) * 73856093u ^
                                 (uint32_t)((iy + (k >> 1)) % cells) * 19349663u ^ (uint32_t)cells * 83492791u;
                    h ^= h >> 13, h *= 0x5bd1e995u, h ^= h >> 15;
                    c[k] = (float)(h & 0xffffu) / 65535.0f;
                }
                float bottom = c[0] + (c[1] - c[0]) * ux, top = c[2] + (c[3] - c[2]) * ux;
                v += amp * (bottom + (top - bottom) * uy - 0.5f);
            }
            px[y * N + x] = (unsigned char)lrintf(255.0f * ((v + 0.75f) / 1.5f));
        }
    rgl.GenTextures(1, &t->grain_tex);
    rgl.BindTexture(GL_TEXTURE_2D, t->grain_tex);
    rgl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    rgl.TexImage2D(GL_TEXTURE_2D, 0, GL_R8, N, N, 0, GL_RED, GL_UNSIGNED_BYTE, px);
    rgl.GenerateMipmap(GL_TEXTURE_2D);
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
}

/* Normals of the full heightfield, at most 4096 texels a side. */
static void _texture_params(void)
{
    rgl.GenerateMipmap(GL_TEXTURE_2D);
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

#ifndef RENDER_LIGHT_ID
#define RENDER_LIGHT_ID "unversioned"
#endif

/* The heights' and size's hash, made once: every bake's key starts from it. */
static uint64_t _hf_key(render_terrain *t)
{
    const terrain_heightfield *hf = t->hf;
    if (!t->hf_key) {
        uint64_t k = sy_hash_bytes(SY_FNV_START, hf->h, (size_t)hf->width * (size_t)hf->height * sizeof(float));
        const float dims[4] = {(float)hf->width, (float)hf->height, hf->size_x, hf->size_z};
        t->hf_key = sy_hash_bytes(k, dims, sizeof dims) | 1u;
    }
    return t->hf_key;
}

/* The cache key of a light bake of w x h texels (kind "sky" or "sun"; the
 * sun's direction for the latter): the ground's heights and size, and the
 * code that bakes it (RENDER_LIGHT_ID, from CMake). */
static uint64_t _light_key(render_terrain *t, const char *kind, const float *sun, int w, int h)
{
    uint64_t k = sy_hash_bytes(_hf_key(t), RENDER_LIGHT_ID, strlen(RENDER_LIGHT_ID));
    const int sides[2] = {w, h};
    k = sy_hash_bytes(k, kind, strlen(kind));
    k = sy_hash_bytes(k, sides, sizeof sides);
    if (sun) k = sy_hash_bytes(k, sun, 3 * sizeof(float));
    return sy_hash64(k);
}

/* A light term from the cache into out (w x h floats in 0..1); 0 when it
 * holds none, or one with values out of range. */
static int _light_cached(render_terrain *t, const char *kind, const float *sun, int w, int h, float *out)
{
    return t->cache_dir && sy_cache_read_unit(t->cache_dir, kind, _light_key(t, kind, sun, w, h), (size_t)w * (size_t)h, out);
}

static void _light_keep(render_terrain *t, const char *kind, const float *sun, int w, int h, const float *v)
{
    if (t->cache_dir)
        sy_cache_write(t->cache_dir, kind, _light_key(t, kind, sun, w, h), v, (size_t)w * (size_t)h * sizeof(float));
}

/* Sun and sky visibility, baked for one sun direction at up to 1024 texels
 * a side (they are soft terms) and re-baked when the sun moves. A bake
 * goes row by row into pending_vis; when the last row is in, it becomes
 * the light (sun_vis and light_tex). pending_sun is then the light's sun,
 * so any other sun starts a bake of its own.
 *
 * Bakes pending rows for `sun` until they are all in or `until` (a
 * sy_time_now) has passed; returns 1 when the light is now `sun`'s. */
static int _light_rows(render_terrain *t, const float sun[3], double until)
{
    if (t->light_tex && memcmp(sun, t->light_sun, sizeof t->light_sun) == 0) return 1;
    const terrain_heightfield *hf = t->hf;
    int tw = hf->width < 1024 ? hf->width : 1024, th = hf->height < 1024 ? hf->height : 1024;
    size_t n = (size_t)tw * (size_t)th;
    /* The sky term is smoother still: bake it at half resolution. */
    int sw = (tw + 1) / 2, sh = (th + 1) / 2;
    int sky_new = !t->sky;
    if (!t->sky) t->sky = sy_malloc((size_t)sw * (size_t)sh * sizeof(float));
    if (!t->pending_vis) t->pending_vis = sy_malloc(n * sizeof(float));
    if (!t->sky || !t->pending_vis) {
        sy_log(SY_LOG_ERROR, "out of memory baking terrain light");
        return 0;
    }
    if (sky_new) sky_new = !_light_cached(t, "sky", NULL, sw, sh, t->sky);
    if (memcmp(sun, t->pending_sun, sizeof t->pending_sun) != 0 || !t->pending_rows) {
        memcpy(t->pending_sun, sun, sizeof t->pending_sun);
        t->pending_rows = _light_cached(t, "sun", sun, tw, th, t->pending_vis) ? th : 0;
    }
    /* A bake done in one go is kept (and said, as it may take seconds); the
     * explorer's steps of the sun are not. */
    int keep = t->pending_rows == 0 && until == INFINITY;
    if (keep || (sky_new && until == INFINITY))
        sy_log(SY_LOG_INFO, "baking the ground's %s light at %dx%d", keep && sky_new ? "sun and sky" : keep ? "sun" : "sky",
               tw, th);
    if (sky_new) {
        terrain_sky_visibility(hf, sw, sh, t->sky, 0);
        _light_keep(t, "sky", NULL, sw, sh, t->sky);
    }
    while (t->pending_rows < th) {
        int rows = th - t->pending_rows < 16 ? th - t->pending_rows : 16;
        terrain_sun_visibility_rows(hf, sun, tw, th, t->pending_rows, rows, t->pending_vis, 0);
        t->pending_rows += rows;
        if (t->pending_rows < th && sy_time_now() > until) return 0;
    }
    if (keep) _light_keep(t, "sun", sun, tw, th, t->pending_vis);
    unsigned char *px = sy_malloc(n * 2);
    if (!px) {
        sy_log(SY_LOG_ERROR, "out of memory baking terrain light");
        return 0;
    }
    const float *sunv = t->pending_vis, *skyv = t->sky;
    for (int j = 0; j < th; j++)
        for (int i = 0; i < tw; i++) {
            size_t k = (size_t)j * (size_t)tw + (size_t)i;
            float sky = skyv[(size_t)(j / 2) * (size_t)sw + (size_t)(i / 2)];
            px[2 * k] = (unsigned char)lrintf(sunv[k] * 255.0f);
            px[2 * k + 1] = (unsigned char)lrintf(sky * 255.0f);
        }
    if (!t->light_tex) rgl.GenTextures(1, &t->light_tex);
    rgl.BindTexture(GL_TEXTURE_2D, t->light_tex);
    rgl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    rgl.TexImage2D(GL_TEXTURE_2D, 0, GL_RG8, tw, th, 0, GL_RG, GL_UNSIGNED_BYTE, px);
    _texture_params();
    sy_free(px);
    /* The finished rows are the light now; the old buffer takes the next bake. */
    float *old = t->sun_vis;
    t->sun_vis = t->pending_vis, t->pending_vis = old;
    memcpy(t->light_sun, sun, sizeof t->light_sun);
    t->light_w = tw, t->light_h = th;
    return 1;
}

static void _bake_light(render_terrain *t, const float sun[3])
{
    if (t->light_tex && memcmp(sun, t->light_sun, sizeof t->light_sun) == 0) return;
    double t0 = sy_time_now();
    if (_light_rows(t, sun, INFINITY)) sy_log(SY_LOG_DEBUG, "terrain light baked in %.2f s", sy_time_now() - t0);
}

/* The pixel footprint the bake faded its octaves with: length(fwidth(xz))
 * of a texel seen from straight above. */
static float _bake_footprint(const render_terrain *t)
{
    float tx = t->hf->size_x / (float)t->surface_w, tz = t->hf->size_z / (float)t->surface_h;
    return sqrtf(tx * tx + tz * tz);
}

/* The first octave of a detail noise (by its base frequency, and its
 * largest gain on the colour) that the bake leaves out enough of to be
 * seen: the per-pixel detail starts there. */
static int _detail_first(float bake_px, float base_freq, float gain)
{
    int o = 0;
    for (; o < 5; o++) {
        float x = (bake_px * base_freq * (float)(1 << o) - 0.25f) / 0.35f;
        x = x < 0.0f ? 0.0f : x > 1.0f ? 1.0f : x;
        float missing = x * x * (3.0f - 2.0f * x); /* 1 - fade() of the shader */
        if (missing * gain / (float)(2 << o) >= 0.01f) break;
    }
    return o;
}

/* Runs the material and light shader once per texel of the surface
 * texture, over the terrain seen from straight above, with heights from a
 * texture of the heightfield. The caller's framebuffer and viewport come
 * back as they were. */
/* The surface bake's cache key: the heights, the bake's size and code
 * (RENDER_LIGHT_ID covers this file), the GL that draws it, and what of
 * the frame it reads: the sun's direction and the sun's and sky's colours
 * (nothing of the eye: one bake serves every view). */
static uint64_t _surface_key(render_terrain *t, const render_frame_state *fs)
{
    uint64_t k = render_gl_key(sy_hash_bytes(_hf_key(t), RENDER_LIGHT_ID, strlen(RENDER_LIGHT_ID)));
    const int sides[2] = {t->surface_w, t->surface_h};
    k = sy_hash_bytes(k, sides, sizeof sides);
    k = sy_hash_bytes(k, fs->sun_dir, 3 * sizeof(float));
    k = sy_hash_bytes(k, fs->sun_color, 3 * sizeof(float));
    k = sy_hash_bytes(k, fs->sky_zenith, 3 * sizeof(float));
    k = sy_hash_bytes(k, fs->sky_horizon, 3 * sizeof(float));
    return sy_hash64(k);
}

static void _bake_surface(render_terrain *t, const render_frame_state *fs)
{
    if (t->surface_tex && memcmp(fs->sun_dir, t->surface_sun, sizeof t->surface_sun) == 0) return;
    const terrain_heightfield *hf = t->hf;
    double t0 = sy_time_now();
    /* The first bake is kept in the cache (the explorer's sun steps are
     * not); any bake may come from it. */
    int first = !t->surface_tex;
    size_t bytes = (size_t)t->surface_w * (size_t)t->surface_h * 4u;
    uint64_t key = t->cache_dir ? _surface_key(t, fs) : 0;
    unsigned char *kept = NULL;
    if (sy_cache_read(t->cache_dir, "surface", key, bytes, (void **)&kept)) {
        rgl.ActiveTexture(GL_TEXTURE0);
        if (!t->surface_tex) rgl.GenTextures(1, &t->surface_tex);
        rgl.BindTexture(GL_TEXTURE_2D, t->surface_tex);
        rgl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
        rgl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, t->surface_w, t->surface_h, 0, GL_RGBA, GL_UNSIGNED_BYTE, kept);
        rgl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
        _texture_params();
        memcpy(t->surface_sun, fs->sun_dir, sizeof t->surface_sun);
        sy_free(kept);
        return;
    }
    sy_free(kept);
    if (first) sy_log(SY_LOG_INFO, "baking the ground's surface at %dx%d", t->surface_w, t->surface_h);
    /* 16 bits over the height range: millimetres on any real terrain. A
     * heightfield finer than the bake is resampled to a texel per sample. */
    int hw = hf->width < t->surface_w + 1 ? hf->width : t->surface_w + 1;
    int hh = hf->height < t->surface_h + 1 ? hf->height : t->surface_h + 1;
    uint16_t *h16 = sy_malloc((size_t)hw * (size_t)hh * sizeof *h16);
    if (!h16) {
        sy_log(SY_LOG_ERROR, "out of memory baking the terrain surface");
        return;
    }
    float range = hf->h_max - hf->h_min, scale = range > 0.0f ? 65535.0f / range : 0.0f;
    for (int j = 0; j < hh; j++)
        for (int i = 0; i < hw; i++) {
            float h = hw == hf->width && hh == hf->height
                          ? terrain_sample(hf, i, j)
                          : terrain_height(hf, hf->size_x * (float)i / (float)(hw - 1),
                                           hf->size_z * (float)j / (float)(hh - 1));
            h16[(size_t)j * (size_t)hw + (size_t)i] = (uint16_t)lrintf((h - hf->h_min) * scale);
        }
    rgl.ActiveTexture(GL_TEXTURE0);
    if (!t->surface_tex) {
        rgl.GenTextures(1, &t->surface_tex);
        rgl.BindTexture(GL_TEXTURE_2D, t->surface_tex);
        rgl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, t->surface_w, t->surface_h, 0, GL_RGBA, GL_UNSIGNED_BYTE, NULL);
    }
    GLuint height_tex;
    rgl.GenTextures(1, &height_tex);
    rgl.ActiveTexture(GL_TEXTURE2);
    rgl.BindTexture(GL_TEXTURE_2D, height_tex);
    rgl.PixelStorei(GL_UNPACK_ALIGNMENT, 2);
    rgl.TexImage2D(GL_TEXTURE_2D, 0, GL_R16, hw, hh, 0, GL_RED, GL_UNSIGNED_SHORT, h16);
    rgl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    sy_free(h16);
    GLint old_draw = 0, old_read = 0, old_vp[4] = {0, 0, 0, 0};
    rgl.GetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &old_draw);
    rgl.GetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &old_read);
    rgl.GetIntegerv(GL_VIEWPORT, old_vp);
    GLuint fbo, vao;
    rgl.GenFramebuffers(1, &fbo);
    rgl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    rgl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, t->surface_tex, 0);
    rgl.DrawBuffer(GL_COLOR_ATTACHMENT0);
    if (rgl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        sy_log(SY_LOG_ERROR, "terrain surface framebuffer incomplete (%dx%d)", t->surface_w, t->surface_h);
    } else {
        rgl.Viewport(0, 0, t->surface_w, t->surface_h);
        rgl.Disable(GL_DEPTH_TEST);
        rgl.Disable(GL_CULL_FACE);
        GLuint p = t->bake_program;
        rgl.UseProgram(p);
        rgl.Uniform2f(render_uniform(p, "u_size"), hf->size_x, hf->size_z);
        rgl.Uniform2f(render_uniform(p, "u_height_range"), hf->h_min, hf->h_max);
        rgl.Uniform2f(render_uniform(p, "u_samples"), (float)hw, (float)hh);
        rgl.Uniform1i(render_uniform(p, "u_normals"), 0);
        rgl.Uniform1i(render_uniform(p, "u_light"), 1);
        rgl.Uniform1i(render_uniform(p, "u_heights"), 2);
        render_sky_set_uniforms(p, fs);
        rgl.ActiveTexture(GL_TEXTURE1);
        rgl.BindTexture(GL_TEXTURE_2D, t->light_tex);
        rgl.ActiveTexture(GL_TEXTURE0);
        rgl.BindTexture(GL_TEXTURE_2D, t->normal_tex);
        rgl.GenVertexArrays(1, &vao);
        rgl.BindVertexArray(vao);
        rgl.DrawArrays(GL_TRIANGLES, 0, 3);
        rgl.BindVertexArray(0);
        rgl.DeleteVertexArrays(1, &vao);
        rgl.Enable(GL_DEPTH_TEST);
        if (first && t->cache_dir && (kept = sy_malloc(bytes)) != NULL) {
            rgl.ReadBuffer(GL_COLOR_ATTACHMENT0);
            rgl.PixelStorei(GL_PACK_ALIGNMENT, 4);
            rgl.ReadPixels(0, 0, t->surface_w, t->surface_h, GL_RGBA, GL_UNSIGNED_BYTE, kept);
            sy_cache_write(t->cache_dir, "surface", key, kept, bytes);
            sy_free(kept);
        }
        rgl.BindTexture(GL_TEXTURE_2D, t->surface_tex);
        _texture_params();
        memcpy(t->surface_sun, fs->sun_dir, sizeof t->surface_sun);
        sy_log(SY_LOG_DEBUG, "terrain surface baked at %dx%d in %.2f s", t->surface_w, t->surface_h,
               sy_time_now() - t0);
    }
    rgl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    rgl.DeleteFramebuffers(1, &fbo);
    rgl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, (GLuint)old_draw);
    rgl.BindFramebuffer(GL_READ_FRAMEBUFFER, (GLuint)old_read);
    rgl.Viewport(old_vp[0], old_vp[1], old_vp[2], old_vp[3]);
    rgl.DeleteTextures(1, &height_tex);
}

static sy_status _make_normals(render_terrain *t, sy_error *err)
{
    const terrain_heightfield *hf = t->hf;
    int tw = hf->width < 4096 ? hf->width : 4096, th = hf->height < 4096 ? hf->height : 4096;
    unsigned char *px = sy_malloc((size_t)tw * (size_t)th * 4);
    if (!px) return sy_fail(err, SY_ERR_RUNTIME, "out of memory for terrain normals");
    for (int j = 0; j < th; j++)
        for (int i = 0; i < tw; i++) {
            float n[3];
            float x = hf->size_x * ((float)i + 0.5f) / (float)tw;
            float z = hf->size_z * ((float)j + 0.5f) / (float)th;
            terrain_normal(hf, x, z, n);
            unsigned char *p = px + 4 * ((size_t)j * (size_t)tw + (size_t)i);
            for (int c = 0; c < 3; c++) p[c] = (unsigned char)lrintf((n[c] * 0.5f + 0.5f) * 255.0f);
            p[3] = 255;
        }
    rgl.GenTextures(1, &t->normal_tex);
    rgl.BindTexture(GL_TEXTURE_2D, t->normal_tex);
    rgl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    rgl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, tw, th, 0, GL_RGBA, GL_UNSIGNED_BYTE, px);
    _texture_params();
    sy_free(px);
    return SY_OK;
}

static sy_status _pools_create(render_terrain *t, sy_error *err)
{
    const terrain_chunks *c = t->chunks;
    t->pools = sy_calloc((size_t)c->lod_count, sizeof *t->pools);
    if (!t->pools) return sy_fail(err, SY_ERR_RUNTIME, "out of memory for terrain chunk storage");
    for (int l = 0; l < c->lod_count; l++) {
        _pool *p = &t->pools[l];
        /* The LOD's largest mesh: a triangulated patch of T triangles
         * and B edges on its rim has 1 + (T + B) / 2 vertices, and a
         * chunk's rim is at most 4 chunk_quads edges. */
        size_t tris = terrain_chunk_level_triangles(c, l), full = terrain_chunk_vertex_bound(c);
        size_t verts = 1 + (tris + 4 * (size_t)c->chunk_quads + 1) / 2;
        tris = tris < 1 ? 1 : tris;
        p->slot_v = verts < full ? verts : full;
        p->slot_i = tris * 3;
        /* About a MiB a page: few draws, little room left over. */
        size_t bytes = p->slot_v * _VERTEX * sizeof(float) + p->slot_i * sizeof(uint32_t);
        size_t per = ((size_t)1 << 20) / bytes;
        per = per < 1 ? 1 : per > t->nchunks ? t->nchunks : per;
        p->per_page = (int)per;
        p->max_pages = (int)((t->nchunks + per - 1) / per);
        p->pages = sy_calloc((size_t)p->max_pages, sizeof *p->pages);
        p->taken = sy_calloc((size_t)p->max_pages * per, 1);
        if (!p->pages || !p->taken) return sy_fail(err, SY_ERR_RUNTIME, "out of memory for terrain chunk storage");
    }
    return SY_OK;
}

static int _page_add(_pool *p)
{
    if (p->npages == p->max_pages) return 0;
    _page *g = &p->pages[p->npages];
    rgl.GenVertexArrays(1, &g->vao);
    rgl.GenBuffers(1, &g->vbo);
    rgl.GenBuffers(1, &g->ibo);
    rgl.BindVertexArray(g->vao);
    rgl.BindBuffer(GL_ARRAY_BUFFER, g->vbo);
    rgl.BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(p->slot_v * (size_t)p->per_page * _VERTEX * sizeof(float)), NULL,
                   GL_DYNAMIC_DRAW);
    rgl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, g->ibo);
    rgl.BufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)(p->slot_i * (size_t)p->per_page * sizeof(uint32_t)), NULL,
                   GL_DYNAMIC_DRAW);
    const GLsizei stride = _VERTEX * sizeof(float);
    rgl.EnableVertexAttribArray(0);
    rgl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, (const void *)0);
    rgl.EnableVertexAttribArray(1);
    rgl.VertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, stride, (const void *)(3 * sizeof(float)));
    rgl.EnableVertexAttribArray(2);
    rgl.VertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, stride, (const void *)(7 * sizeof(float)));
    rgl.BindVertexArray(0);
    g->used = 0;
    p->npages++;
    return 1;
}

static void _page_drop(_page *g)
{
    if (g->vao) rgl.DeleteVertexArrays(1, &g->vao);
    if (g->vbo) rgl.DeleteBuffers(1, &g->vbo);
    if (g->ibo) rgl.DeleteBuffers(1, &g->ibo);
    memset(g, 0, sizeof *g);
}

/* The lowest free slot, so that chunks gather in the first pages and the
 * last ones can empty and go. -1: no storage. */
static int _slot_take(_pool *p)
{
    int cap = p->npages * p->per_page, s = p->lowest_free;
    while (s < cap && p->taken[s]) s++;
    if (s >= cap) {
        if (!_page_add(p)) return -1;
        s = cap;
    }
    p->taken[s] = 1;
    p->pages[s / p->per_page].used++;
    p->lowest_free = s + 1;
    return s;
}

static void _slot_give(_pool *p, int s)
{
    p->taken[s] = 0;
    p->pages[s / p->per_page].used--;
    if (s < p->lowest_free) p->lowest_free = s;
}

/* Drops empty pages at the end of a pool, keeping one spare so that a
 * chunk going back and forth between two LODs does not churn buffers. */
static void _pool_trim(_pool *p)
{
    while (p->npages >= 2 && p->pages[p->npages - 1].used == 0 && p->pages[p->npages - 2].used == 0)
        _page_drop(&p->pages[--p->npages]);
}

sy_status render_terrain_create(const terrain_heightfield *hf, const terrain_chunks *chunks,
                                render_terrain **out, sy_error *err)
{
    *out = NULL;
    render_terrain *t = sy_calloc(1, sizeof *t);
    if (!t) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    t->hf = hf;
    t->chunks = chunks;
    t->nchunks = (size_t)chunks->chunks_x * (size_t)chunks->chunks_z;
    size_t n = t->nchunks;
    sy_status st = _pools_create(t, err);
    if (st) {
        render_terrain_destroy(t);
        return st;
    }
    t->lod = sy_calloc(n, sizeof *t->lod);
    t->prev_lod = sy_calloc(n, sizeof *t->prev_lod);
    t->stale = sy_calloc(n, sizeof *t->stale);
    t->built_lod = sy_calloc(n, sizeof *t->built_lod);
    t->slot = sy_calloc(n, sizeof *t->slot);
    t->count = sy_calloc(n, sizeof *t->count);
    t->dirty = sy_calloc(n, sizeof *t->dirty);
    t->hidden = sy_calloc(n, sizeof *t->hidden);
    if (terrain_horizon_create(&t->horizon, err)) {
        render_terrain_destroy(t);
        return SY_ERR_RUNTIME;
    }
    t->todo = sy_calloc(n, sizeof *t->todo);
    t->morph = sy_calloc(n, sizeof *t->morph);
    t->visible = sy_calloc(n, sizeof *t->visible);
    t->order = sy_calloc(n, sizeof *t->order);
    t->draw_count = sy_calloc(n, sizeof *t->draw_count);
    t->draw_offset = sy_calloc(n, sizeof *t->draw_offset);
    t->draw_base = sy_calloc(n, sizeof *t->draw_base);
    if (!t->lod || !t->prev_lod || !t->stale || !t->built_lod || !t->slot || !t->count || !t->dirty || !t->hidden || !t->todo || !t->morph || !t->visible ||
        !t->order || !t->draw_count || !t->draw_offset || !t->draw_base) {
        render_terrain_destroy(t);
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    }
    for (size_t c = 0; c < n; c++) t->built_lod[c] = t->slot[c] = -1, t->stale[c] = 1;

    /* About a metre per texel: the scale of the finest noise a bake can
     * hold without the near-field detail taking over. */
    t->surface_w = (int)fminf(fmaxf(ceilf(hf->size_x), 16.0f), 4096.0f);
    t->surface_h = (int)fminf(fmaxf(ceilf(hf->size_z), 16.0f), 4096.0f);

    /* Gains as the shader applies them: at most 0.8 for fine, 0.42 for
     * strata. */
    float bake_px = _bake_footprint(t);
    for (int canopy = 0; canopy < 2 && (canopy == 0 || t->program[0]); canopy++) {
        char first[96];
        snprintf(first, sizeof first, "#define FIRST_FINE %d\n#define FIRST_STRATA %d\n#define CANOPY %d\n",
                 _detail_first(bake_px, 0.9f, 0.8f), _detail_first(bake_px, 0.35f, 0.42f), canopy);
        t->program[canopy] =
            render_program(canopy ? "terrain with canopy" : "terrain", (const char *[]){render_sky_glsl, _terrain_vs_main, NULL},
                           (const char *[]){first, render_sky_glsl, _terrain_noise_glsl, _terrain_fs_main, NULL}, err);
    }
    if (t->program[1])
        t->bake_program = render_program("terrain surface", (const char *[]){_terrain_bake_vs, NULL},
                                         (const char *[]){render_sky_glsl, _terrain_noise_glsl, _terrain_bake_fs_main, NULL},
                                         err);
    st = t->program[1] && t->bake_program ? _make_normals(t, err) : SY_ERR_RUNTIME;
    if (st == SY_OK) _make_grain(t);
    if (st) {
        render_terrain_destroy(t);
        return st;
    }
    *out = t;
    return SY_OK;
}

void render_terrain_set_cache(render_terrain *t, const char *cache_dir) { t->cache_dir = cache_dir; }

void render_terrain_destroy(render_terrain *t)
{
    if (!t) return;
    for (int k = 0; k < 2; k++)
        if (t->program[k]) rgl.DeleteProgram(t->program[k]);
    if (t->bake_program) rgl.DeleteProgram(t->bake_program);
    if (t->surface_tex) rgl.DeleteTextures(1, &t->surface_tex);
    if (t->normal_tex) rgl.DeleteTextures(1, &t->normal_tex);
    if (t->light_tex) rgl.DeleteTextures(1, &t->light_tex);
    sy_free(t->sky);
    sy_free(t->sun_vis);
    sy_free(t->pending_vis);
    if (t->grain_tex) rgl.DeleteTextures(1, &t->grain_tex);
    for (int l = 0; t->pools && l < t->chunks->lod_count; l++) {
        _pool *p = &t->pools[l];
        for (int g = 0; p->pages && g < p->npages; g++) _page_drop(&p->pages[g]);
        sy_free(p->pages);
        sy_free(p->taken);
    }
    sy_free(t->pools);
    sy_free(t->lod);
    sy_free(t->prev_lod);
    sy_free(t->stale);
    sy_free(t->built_lod);
    sy_free(t->slot);
    sy_free(t->count);
    sy_free(t->dirty);
    sy_free(t->hidden);
    terrain_horizon_destroy(t->horizon);
    sy_free(t->todo);
    sy_free(t->stage_v);
    sy_free(t->stage_i);
    sy_free(t->stage_n);
    sy_free(t->morph);
    if (t->morph_tex) rgl.DeleteTextures(1, &t->morph_tex);
    sy_free(t->visible);
    sy_free(t->order);
    sy_free(t->draw_count);
    sy_free(t->draw_offset);
    sy_free(t->draw_base);
    sy_free(t);
}

static int _lod_at(const render_terrain *t, int cx, int cz)
{
    const terrain_chunks *c = t->chunks;
    if (cx < 0 || cz < 0 || cx >= c->chunks_x || cz >= c->chunks_z) return -1;
    return t->lod[(size_t)cz * (size_t)c->chunks_x + (size_t)cx];
}

/* Gives chunk k a slot in its LOD's pool for the current LODs; 0 when
 * there is no storage for it. */
static int _take_slot(render_terrain *t, size_t k)
{
    int l = t->lod[k];
    if (t->slot[k] >= 0 && t->built_lod[k] != l) {
        _slot_give(&t->pools[t->built_lod[k]], t->slot[k]);
        t->slot[k] = -1;
    }
    if (t->slot[k] < 0) t->slot[k] = _slot_take(&t->pools[l]);
    t->built_lod[k] = t->slot[k] >= 0 ? l : -1;
    t->count[k] = 0;
    return t->slot[k] >= 0;
}

/* Chunks' meshes being made, a batch at a time: their vertices as the
 * vertex buffer holds them and their indices, each in its stretch. */
typedef struct {
    render_terrain *t;
    const size_t *chunks;
    float *vertices;   /* per chunk, vertex bound * _VERTEX */
    uint32_t *indices; /* per chunk, index bound */
    size_t *nv, *ni;
} _batch;

static void _make_meshes(size_t begin, size_t end, int thread, void *user)
{
    (void)thread;
    const _batch *b = user;
    const render_terrain *t = b->t;
    const terrain_chunks *c = t->chunks;
    size_t vb = terrain_chunk_vertex_bound(c), ib = terrain_chunk_index_bound(c);
    float *xyz = sy_malloc(vb * 7 * sizeof(float)), *targets = xyz ? xyz + vb * 3 : NULL;
    for (size_t q = begin; q < end; q++) {
        size_t k = b->chunks[q];
        int l = t->lod[k], cx = (int)(k % (size_t)c->chunks_x), cz = (int)(k / (size_t)c->chunks_x);
        int nb[4] = {_lod_at(t, cx - 1, cz), _lod_at(t, cx + 1, cz), _lod_at(t, cx, cz - 1), _lod_at(t, cx, cz + 1)};
        size_t nv = 0, ni = xyz ? terrain_chunk_mesh(t->hf, c, cx, cz, l, nb, xyz, b->indices + q * ib, &nv) : 0;
        if (ni) terrain_chunk_morph_targets(t->hf, c, cx, cz, l, nb, xyz, nv, targets);
        for (size_t v = 0; v < nv; v++) {
            float *o = b->vertices + (q * vb + v) * _VERTEX;
            memcpy(o, xyz + 3 * v, 3 * sizeof(float));
            memcpy(o + 3, targets + 4 * v, 4 * sizeof(float));
            o[7] = (float)k;
        }
        b->nv[q] = nv, b->ni[q] = ni;
    }
    sy_free(xyz);
}

/* Puts chunk k's mesh, made in stretch q of the batch, in its slot. */
static void _upload_mesh(render_terrain *t, const _batch *b, size_t q, size_t k)
{
    const terrain_chunks *c = t->chunks;
    size_t vb = terrain_chunk_vertex_bound(c), ib = terrain_chunk_index_bound(c);
    const _pool *p = &t->pools[t->built_lod[k]];
    const _page *g = &p->pages[t->slot[k] / p->per_page];
    size_t at = (size_t)(t->slot[k] % p->per_page);
    /* Binding the page's VAO makes its index buffer the element buffer. */
    rgl.BindVertexArray(g->vao);
    rgl.BindBuffer(GL_ARRAY_BUFFER, g->vbo);
    rgl.BufferSubData(GL_ARRAY_BUFFER, (GLintptr)(at * p->slot_v * _VERTEX * sizeof(float)),
                      (GLsizeiptr)(b->nv[q] * _VERTEX * sizeof(float)), b->vertices + q * vb * _VERTEX);
    rgl.BufferSubData(GL_ELEMENT_ARRAY_BUFFER, (GLintptr)(at * p->slot_i * sizeof(uint32_t)),
                      (GLsizeiptr)(b->ni[q] * sizeof(uint32_t)), b->indices + q * ib);
    t->count[k] = (GLsizei)b->ni[q];
}

/* Marks stale the chunks whose mesh this frame's LODs change, drops the
 * stale meshes of chunks out of view (their storage goes back to the
 * pools) and makes again those in view: a chunk's mesh is only made
 * when it is to be drawn. The meshes and their morph targets are made on
 * every core, a batch of a few MiB at a time, before the frame's first
 * draw leaves the cores to the rasteriser. */
static void _update_meshes(render_terrain *t, size_t nvisible)
{
    const terrain_chunks *c = t->chunks;
    terrain_chunks_dirty(c, t->built_any ? t->prev_lod : NULL, t->lod, t->dirty);
    memcpy(t->prev_lod, t->lod, t->nchunks * sizeof *t->prev_lod);
    t->built_any = 1;
    for (size_t k = 0; k < t->nchunks; k++) {
        t->stale[k] |= t->dirty[k];
        if (t->stale[k] && t->slot[k] >= 0) {
            _slot_give(&t->pools[t->built_lod[k]], t->slot[k]);
            t->slot[k] = t->built_lod[k] = -1;
            t->count[k] = 0;
        }
    }
    int lost = 0;
    size_t todo = 0;
    for (size_t v = 0; v < nvisible; v++) {
        size_t k = t->visible[v];
        if (!t->stale[k]) continue;
        if (_take_slot(t, k)) t->todo[todo++] = k;
        else lost++;
    }
    size_t vb = terrain_chunk_vertex_bound(c), ib = terrain_chunk_index_bound(c);
    size_t per_chunk = vb * _VERTEX * sizeof(float) + ib * sizeof(uint32_t) + 2 * sizeof(size_t);
    size_t most = ((size_t)8 << 20) / per_chunk, made = 0;
    most = most < 1 ? 1 : most;
    while (made < todo) {
        size_t n = todo - made < most ? todo - made : most;
        if (!sy_grow((void **)&t->stage_v, &t->stage_v_cap, n * vb * _VERTEX, sizeof(float)) ||
            !sy_grow((void **)&t->stage_i, &t->stage_i_cap, n * ib, sizeof(uint32_t)) ||
            !sy_grow((void **)&t->stage_n, &t->stage_n_cap, n * 2, sizeof(size_t))) {
            lost += (int)(todo - made);
            break;
        }
        _batch b = {t, t->todo + made, t->stage_v, t->stage_i, t->stage_n, t->stage_n + n};
        sy_parallel_for(n, 4, 0, _make_meshes, &b);
        for (size_t q = 0; q < n; q++) {
            size_t k = b.chunks[q];
            if (b.ni[q]) {
                _upload_mesh(t, &b, q, k);
                t->stale[k] = 0;
            } else {
                lost++;
            }
        }
        made += n;
    }
    rgl.BindVertexArray(0);
    for (int l = 0; l < c->lod_count; l++) _pool_trim(&t->pools[l]);
    if (lost) sy_log(SY_LOG_ERROR, "no storage for %d terrain chunks: not drawn", lost);
}

/* Triangles of the visible chunks at this frame's LODs. */
static size_t _visible_triangles(const render_terrain *t, size_t nvisible)
{
    const terrain_chunks *c = t->chunks;
    size_t n = 0;
    for (size_t v = 0; v < nvisible; v++) {
        size_t k = t->visible[v];
        n += c->triangles[k * (size_t)c->lod_count + (size_t)t->lod[k]];
    }
    return n;
}

/* What the haze leaves of the ground's contrast at `dist` metres: one less
 * the fog amount of the shaders' air(). A misplaced ridge seen through
 * half the haze shows half as much, so the far ground, whose chunks are
 * the most and the smallest on screen, may err in proportion. */
static float _contrast(float dist, void *user)
{
    const render_frame_state *fs = user;
    float x = fminf(fmaxf((dist - 0.6f * fs->fog_end) / (0.4f * fs->fog_end), 0.0f), 1.0f);
    float fog = fmaxf(1.0f - expf(-dist * fs->fog_density), x * x * (3.0f - 2.0f * x));
    return 1.0f - fog;
}

/* The LODs for the pixel error, or, when the chunks in view would take more
 * triangles than the budget, for the smallest error (found by bisection,
 * within 5%) that keeps them under it: a view over many ridges or a huge
 * world gets a coarser far field, not a slower frame. Returns the error. */
static float _select_lods(render_terrain *t, const render_frame_state *fs, const render_frame_desc *frame, float fov_y,
                          size_t nvisible)
{
    const terrain_chunks *c = t->chunks;
    float err_px = frame->pixel_error > 0 ? frame->pixel_error : RENDER_PIXEL_ERROR_DEFAULT;
    terrain_chunks_select(c, t->hf, fs->eye, fov_y, (float)frame->height, err_px, _contrast, (void *)fs, t->lod);
    size_t budget = frame->terrain_triangles_max;
    if (!budget) {
        /* Half a triangle per pixel, and never under what any renderer
         * takes in its stride, so small views keep their error. */
        budget = (size_t)frame->width * (size_t)frame->height / 2;
        if (budget < 250000) budget = 250000;
    }
    if (_visible_triangles(t, nvisible) <= budget) return err_px;
    float lo = err_px, hi = err_px;
    do {
        lo = hi;
        hi *= 2.0f;
        terrain_chunks_select(c, t->hf, fs->eye, fov_y, (float)frame->height, hi, _contrast, (void *)fs, t->lod);
    } while (_visible_triangles(t, nvisible) > budget && hi < 4096.0f);
    int at_hi = 1; /* t->lod holds the LODs for hi */
    while (hi > 1.05f * lo) {
        float mid = 0.5f * (lo + hi);
        terrain_chunks_select(c, t->hf, fs->eye, fov_y, (float)frame->height, mid, _contrast, (void *)fs, t->lod);
        at_hi = _visible_triangles(t, nvisible) <= budget;
        if (at_hi) hi = mid;
        else lo = mid;
    }
    if (!at_hi) terrain_chunks_select(c, t->hf, fs->eye, fov_y, (float)frame->height, hi, _contrast, (void *)fs, t->lod);
    return hi;
}

/* Chunk k's bounding box in metres. */
static void _chunk_box(const render_terrain *t, size_t k, float lo[3], float hi[3])
{
    const terrain_chunks *c = t->chunks;
    const terrain_heightfield *hf = t->hf;
    int cx = (int)(k % (size_t)c->chunks_x), cz = (int)(k / (size_t)c->chunks_x);
    int i1 = (cx + 1) * c->chunk_quads, j1 = (cz + 1) * c->chunk_quads;
    i1 = i1 < hf->width - 1 ? i1 : hf->width - 1;
    j1 = j1 < hf->height - 1 ? j1 : hf->height - 1;
    float dx = hf->size_x / (float)(hf->width - 1), dz = hf->size_z / (float)(hf->height - 1);
    lo[0] = (float)(cx * c->chunk_quads) * dx, lo[1] = c->bounds[2 * k], lo[2] = (float)(cz * c->chunk_quads) * dz;
    hi[0] = (float)i1 * dx, hi[1] = c->bounds[2 * k + 1], hi[2] = (float)j1 * dz;
}

/* Squared distance from the eye to chunk k's box. */
static float _box_distance(const render_terrain *t, size_t k, const float eye[3])
{
    float lo[3], hi[3], d2 = 0.0f;
    _chunk_box(t, k, lo, hi);
    for (int a = 0; a < 3; a++) {
        float d = fmaxf(fmaxf(lo[a] - eye[a], 0.0f), eye[a] - hi[a]);
        d2 += d * d;
    }
    return d2;
}

/* The chunks without the canopy first (they are the near ones), each
 * kind nearest first. */
static int _near_cmp(const void *a, const void *b)
{
    const _near *x = a, *y = b;
    if (x->canopy != y->canopy) return x->canopy - y->canopy;
    return x->d < y->d ? -1 : x->d > y->d ? 1 : (x->k > y->k) - (x->k < y->k);
}

/* Distance from the eye to the farthest corner of chunk k's box. */
static float _box_far(const render_terrain *t, size_t k, const float eye[3])
{
    float lo[3], hi[3], d2 = 0.0f;
    _chunk_box(t, k, lo, hi);
    for (int a = 0; a < 3; a++) {
        float d = fmaxf(fabsf(lo[a] - eye[a]), fabsf(hi[a] - eye[a]));
        d2 += d * d;
    }
    return sqrtf(d2);
}

static void _set_uniforms(const render_terrain *t, GLuint p, const render_frame_state *fs,
                          const render_frame_desc *frame)
{
    rgl.UseProgram(p);
    rgl.UniformMatrix4fv(render_uniform(p, "u_view_proj"), 1, GL_FALSE, fs->view_proj);
    rgl.Uniform2f(render_uniform(p, "u_size"), t->hf->size_x, t->hf->size_z);
    rgl.Uniform1i(render_uniform(p, "u_wireframe"), frame->wireframe);
    rgl.Uniform1i(render_uniform(p, "u_surface"), 0);
    rgl.Uniform1i(render_uniform(p, "u_canopy"), 1);
    rgl.Uniform1i(render_uniform(p, "u_grain"), 2);
    rgl.Uniform1i(render_uniform(p, "u_morph"), 3);
    rgl.Uniform1i(render_uniform(p, "u_chunks_x"), t->chunks->chunks_x);
    rgl.Uniform3f(render_uniform(p, "u_canopy_band"), t->canopy_tex ? t->canopy_band[0] : 0.0f,
                  t->canopy_tex ? t->canopy_band[1] : 1.0f, t->canopy_tex ? 1.0f : 0.0f);
    rgl.Uniform1f(render_uniform(p, "u_bake_px"), _bake_footprint(t));
    rgl.Uniform1i(render_uniform(p, "u_octaves"), 5);
    render_sky_set_uniforms(p, fs);
}

/* This frame's morphs, a texel per chunk, for the vertex shader. */
static void _upload_morph(render_terrain *t)
{
    const terrain_chunks *c = t->chunks;
    rgl.ActiveTexture(GL_TEXTURE3);
    if (!t->morph_tex) {
        rgl.GenTextures(1, &t->morph_tex);
        rgl.BindTexture(GL_TEXTURE_2D, t->morph_tex);
        rgl.TexImage2D(GL_TEXTURE_2D, 0, GL_R32F, c->chunks_x, c->chunks_z, 0, GL_RED, GL_FLOAT, NULL);
        rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    }
    rgl.BindTexture(GL_TEXTURE_2D, t->morph_tex);
    rgl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    rgl.TexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, c->chunks_x, c->chunks_z, GL_RED, GL_FLOAT, t->morph);
    rgl.ActiveTexture(GL_TEXTURE0);
}

static GLuint _chunk_vao(const render_terrain *t, size_t k)
{
    const _pool *p = &t->pools[t->built_lod[k]];
    return p->pages[t->slot[k] / p->per_page].vao;
}

void render_terrain_draw(render_terrain *t, const render_frame_state *fs, const render_frame_desc *frame,
                         float fov_y, render_stats *stats)
{
    const terrain_heightfield *hf = t->hf;
    size_t nvisible = 0;
    for (size_t k = 0; k < t->nchunks; k++) {
        float lo[3], hi[3];
        _chunk_box(t, k, lo, hi);
        if (sy_box_in_planes((const float(*)[4])fs->planes, lo, hi)) t->visible[nvisible++] = k;
    }
    /* Chunks behind nearer ground are neither drawn nor counted against the
     * budget. Wireframe shows the ground through itself, so all of it: no
     * chunk is listed, which also leaves the plants' horizon empty. */
    size_t listed = fs->perspective && !frame->wireframe ? nvisible : 0;
    size_t hidden = terrain_chunks_hidden(t->chunks, hf, fs->eye, t->visible, listed, t->hidden, t->horizon);
    if (hidden) {
        size_t kept = 0;
        for (size_t v = 0; v < nvisible; v++)
            if (!t->hidden[v]) t->visible[kept++] = t->visible[v];
        nvisible = kept;
    }
    float err_px = 0.0f;
    if (frame->full_detail) {
        memset(t->lod, 0, t->nchunks * sizeof(int));
        memset(t->morph, 0, t->nchunks * sizeof *t->morph);
    } else {
        err_px = _select_lods(t, fs, frame, fov_y, nvisible);
        terrain_chunks_morph(t->chunks, hf, fs->eye, fov_y, (float)frame->height, err_px, _contrast, (void *)fs, t->lod,
                             t->morph);
    }
    _upload_morph(t);
    _update_meshes(t, nvisible);
    _bake_light(t, fs->sun_dir);
    _bake_surface(t, fs);

    /* Nearest first, so that the depth test spares the ground shader the
     * hills behind; runs of chunks in one page still go out as one draw. */
    GLsizei draws = 0;
    size_t tris = 0;
    for (size_t v = 0; v < nvisible; v++) {
        size_t k = t->visible[v];
        if (t->count[k] == 0) continue;
        t->order[draws].canopy = t->canopy_tex && _box_far(t, k, fs->eye) > t->canopy_band[0];
        t->order[draws].d = _box_distance(t, k, fs->eye);
        t->order[draws++].k = k;
        tris += (size_t)t->count[k] / 3;
    }
    qsort(t->order, (size_t)draws, sizeof *t->order, _near_cmp);
    for (GLsizei d = 0; d < draws; d++) {
        size_t k = t->order[d].k;
        const _pool *p = &t->pools[t->built_lod[k]];
        size_t at = (size_t)(t->slot[k] % p->per_page);
        t->draw_count[d] = t->count[k];
        t->draw_offset[d] = (const void *)(at * p->slot_i * sizeof(uint32_t));
        t->draw_base[d] = (GLint)(at * p->slot_v);
    }
    if (stats) {
        stats->terrain_triangles = tris;
        stats->terrain_chunks_drawn = draws;
        stats->terrain_chunks_hidden = (int)hidden;
        stats->terrain_error_px = err_px;
    }
    if (!draws) return;

    rgl.ActiveTexture(GL_TEXTURE1);
    rgl.BindTexture(GL_TEXTURE_2D, t->canopy_tex);
    rgl.ActiveTexture(GL_TEXTURE2);
    rgl.BindTexture(GL_TEXTURE_2D, t->grain_tex);
    rgl.ActiveTexture(GL_TEXTURE3);
    rgl.BindTexture(GL_TEXTURE_2D, t->morph_tex);
    rgl.ActiveTexture(GL_TEXTURE0);
    rgl.BindTexture(GL_TEXTURE_2D, t->surface_tex);
    rgl.Enable(GL_CULL_FACE);
    rgl.CullFace(GL_BACK);
    rgl.FrontFace(GL_CCW);
    if (frame->wireframe) rgl.PolygonMode(GL_FRONT_AND_BACK, GL_LINE);
    int bound = -1;
    for (GLsizei d = 0, n; d < draws; d += n) {
        GLuint vao = _chunk_vao(t, t->order[d].k);
        int canopy = t->order[d].canopy;
        for (n = 1; d + n < draws && _chunk_vao(t, t->order[d + n].k) == vao && t->order[d + n].canopy == canopy; n++) {}
        if (canopy != bound) _set_uniforms(t, t->program[canopy], fs, frame), bound = canopy;
        rgl.BindVertexArray(vao);
        rgl.MultiDrawElementsBaseVertex(GL_TRIANGLES, t->draw_count + d, GL_UNSIGNED_INT, t->draw_offset + d, n,
                                        t->draw_base + d);
    }
    if (frame->wireframe) rgl.PolygonMode(GL_FRONT_AND_BACK, GL_FILL);
    rgl.BindVertexArray(0);
}

GLuint render_terrain_light_texture(render_terrain *t, const render_frame_state *fs)
{
    _bake_light(t, fs->sun_dir);
    return t->light_tex;
}

int render_terrain_relight_step(render_terrain *t, const float sun[3], double budget_s, float baked_sun[3])
{
    /* The first light is baked whole: there is none to show meanwhile. */
    int ready = t->light_tex ? _light_rows(t, sun, sy_time_now() + budget_s) : (_bake_light(t, sun), 1);
    memcpy(baked_sun, t->light_tex ? t->light_sun : sun, 3 * sizeof(float));
    return ready;
}

render_light_maps render_terrain_light_maps(render_terrain *t, const render_frame_state *fs)
{
    _bake_light(t, fs->sun_dir);
    render_light_maps m = {0};
    if (!t->light_tex || !t->sun_vis || !t->sky) return m;
    m.sun = t->sun_vis, m.sun_w = t->light_w, m.sun_h = t->light_h;
    m.sky = t->sky, m.sky_w = (t->light_w + 1) / 2, m.sky_h = (t->light_h + 1) / 2;
    return m;
}

const terrain_horizon *render_terrain_horizon(const render_terrain *t) { return t->horizon; }

void render_terrain_set_canopy(render_terrain *t, GLuint tex, const float band[2])
{
    t->canopy_tex = tex;
    t->canopy_band[0] = band[0];
    t->canopy_band[1] = band[1] > band[0] ? band[1] : band[0] + 1.0f;
}
