#include "world_internal.h"

#include <math.h>
#include <string.h>

#include <cglm/cglm.h>

/* The forest: every frame the visible plants come from veg_select as runs
 * of (species, variant, level); all of them go up in one instance buffer
 * and each run is one instanced draw. LOD0 and LOD1 draw the species'
 * meshes; beyond them an impostor (a quad showing the plant baked from 8
 * sides at two elevations) stands in. Wind groups arrive as a float
 * texture, one texel per group, read by every vertex shader. */

#define _TILE 128
#define _VIEWS VEG_IMPOSTOR_VIEWS
#define _CARD 8 /* corners of an impostor's card */

typedef struct {
    GLuint albedo, normal; /* atlases: views across, (variant, elevation) down */
    float width, height;   /* world size of a tile, fitted to the plant, not square */
    float bottom;          /* the tile's lower edge, above the plant's base */
    int tile_w, tile_h;    /* texels */
    int rows;
    float mean_rgb[3];     /* linear albedo over the covered texels (the canopy's colour) */
    /* Per row and view k, the card of views k and k + 1 blended: its
     * corners in tile coordinates, a convex fan (_fit_card). */
    float card[2 * VEG_MAX_VARIANTS][_VIEWS][_CARD][2];
} _impostor;

struct render_forest {
    const veg_species *const *species;
    int count;
    render_plant **plants;
    _impostor *imp;
    GLuint program[2], imp_program; /* meshes: LOD0 lit per pixel, LOD1 per vertex */
    GLuint instance_vbo, group_tex, quad_vao;
    size_t instance_cap;
    int group_w, group_h, groups_too_many;
    veg_selection sel;
    /* The canopy layer of the store it was made from (RGBA8: colour
     * gamma-encoded, cover), and this frame's band. */
    GLuint canopy_tex;
    veg_canopy canopy;
    const veg_store *canopy_of;
    uint64_t canopy_revision;
    float canopy_sun[3];
    float canopy_band[2];
    float *group_row; /* the last, partial row of the wind groups */
    size_t group_row_cap;
    veg_draw *small;  /* _split_small's scratch */
    size_t small_cap;
    size_t *big;      /* per (species, variant): this frame's impostors drawn as whole cards */
    int max_texture;  /* GL_MAX_TEXTURE_SIZE */
};

/* Instance attributes: 4 (pos, scale), 5 (yaw, tilt x, tilt z, colour),
 * 6 (phase, group, fade, distance from the eye). */
static const char *_instance_glsl =
    "layout(location = 4) in vec4 i_pos_scale;\n"
    "layout(location = 5) in vec4 i_yaw_tilt_color;\n"
    "layout(location = 6) in vec4 i_phase_group_fade;\n"
    "uniform sampler2D u_groups;\n"
    "uniform int u_groups_width;\n"
    "uniform float u_time;\n"
    "uniform sampler2D u_light;\n"
    "uniform vec2 u_size;\n"
    "vec4 wind_group() {\n"
    "    int g = int(i_phase_group_fade.y + 0.5);\n"
    "    vec4 w = texelFetch(u_groups, ivec2(g % u_groups_width, g / u_groups_width), 0);\n"
    /* Each plant sways a little out of step with its group. */
    "    w.z *= 0.85 + 0.3 * sin(u_time * 0.9 + i_phase_group_fade.x * 6.2832);\n"
    "    return w;\n"
    "}\n"
    "vec3 place(vec3 p) {\n"
    "    float c = cos(i_yaw_tilt_color.x), s = sin(i_yaw_tilt_color.x);\n"
    "    p = vec3(c * p.x + s * p.z, p.y, -s * p.x + c * p.z);\n"
    "    vec3 up = vec3(i_yaw_tilt_color.y, 0.0, i_yaw_tilt_color.z);\n"
    "    up.y = sqrt(max(1.0 - dot(up.xz, up.xz), 0.0));\n"
    "    vec3 k = cross(vec3(0.0, 1.0, 0.0), up);\n"
    "    float sa = length(k);\n"
    "    if (sa > 1e-4) p = rotate_axis(p, k / sa, asin(min(sa, 1.0)));\n"
    "    return p;\n"
    "}\n"
    "float sun_shadow() {\n"
    "    return textureLod(u_light, i_pos_scale.xz / u_size, 0.0).r;\n"
    "}\n";

static const char *_forest_vs =
    "uniform mat4 u_view_proj;\n"
    "out vec3 v_world;\n"
    "out vec3 v_normal;\n"
    "out vec2 v_uv;\n"
    "out float v_ao;\n"
    "flat out float v_shadow;\n" /* the same for the whole plant */
    "flat out float v_fade;\n"
    "flat out float v_tint;\n"
    "out vec4 v_air;\n"      /* fog colour and amount */
    "out float v_through;\n"
    "#if VERTEX_LIGHT\n"
    "uniform int u_foliage;\n"
    "out vec3 v_light;\n"
    "#endif\n"
    "void main() {\n"
    "    vec4 g = wind_group();\n"
    "    vec3 axis = vec3(g.x, 0.0, g.y);\n"
    "    float scale = i_pos_scale.w;\n"
    "    vec3 p = place(a_pos * scale);\n"
    "    vec3 n = place(a_normal);\n"
    "    p = bend(p, a_wind.x, axis, g.z);\n"
    "    n = bend(n, a_wind.x, axis, g.z);\n"
    "    float gust = clamp(g.w / 12.0, 0.0, 1.5);\n"
    "    p += n * a_wind.y * gust * 0.06 * scale * sin(u_time * 7.0 + (a_wind.z + i_phase_group_fade.x) * 6.2832 + a_pos.y);\n"
    "    v_world = i_pos_scale.xyz + p;\n"
    "    v_normal = n;\n"
    "    v_uv = a_uv;\n"
    "    v_ao = a_wind.w;\n"
    "    v_color = plant_vertex_color();\n"
    "    v_shadow = sun_shadow();\n"
    "    v_fade = i_phase_group_fade.z;\n"
    "    v_tint = i_yaw_tilt_color.w;\n"
    "    v_air = plant_air(v_world, v_through);\n"
    "#if VERTEX_LIGHT\n"
    /* LOD1 is lit per vertex (its crowns' normals are smooth, its bark
     * thin): the light without the texture, the plant's tint in it, and
     * bark turned toward the eye as the per-pixel flip turns it. */
    "    vec3 nl = normalize(n);\n"
    "    if (u_foliage == 0 && dot(nl, u_eye - v_world) < 0.0) nl = -nl;\n"
    "    v_light = light_plant(mix(vec3(0.85, 1.0, 0.8), vec3(1.15, 1.05, 0.75), v_tint), nl, v_ao, v_shadow, u_foliage,\n"
    "                          v_through);\n"
    "#endif\n"
    "    gl_Position = u_view_proj * vec4(v_world, 1.0);\n"
    "}\n";


static const char *_forest_fs_main =
    "in vec3 v_world;\n"
    "in vec3 v_normal;\n"
    "in vec2 v_uv;\n"
    "in float v_ao;\n"
    "flat in float v_shadow;\n"
    "flat in float v_fade;\n"
    "flat in float v_tint;\n"
    "in vec4 v_air;\n"
    "in float v_through;\n"
    "out vec4 o_color;\n"
    "#if VERTEX_LIGHT\n"
    "in vec3 v_light;\n"
    "void main() {\n"
    "    vec3 albedo = plant_albedo(v_uv);\n"
    "    crossfade(v_fade);\n"
    "    o_color = vec4(to_display(mix(albedo * v_light, v_air.rgb, v_air.a)), 1.0);\n"
    "}\n"
    "#else\n"
    "void main() {\n"
    "    vec3 albedo = plant_albedo(v_uv);\n"
    "    crossfade(v_fade);\n"
    /* A plant's own tint, some greener, some yellower: the whole plant,
     * as its impostor (whose bake cannot tell bark from leaves) takes it. */
    "    albedo *= mix(vec3(0.85, 1.0, 0.8), vec3(1.15, 1.05, 0.75), v_tint);\n"
    "    vec3 n = normalize(v_normal);\n"
    "    if (u_foliage == 0 && !gl_FrontFacing) n = -n;\n"
    "    vec3 c = light_plant(albedo, n, v_ao, v_shadow, u_foliage, v_through);\n"
    "    o_color = vec4(to_display(mix(c, v_air.rgb, v_air.a)), 1.0);\n"
    "}\n"
    "#endif\n";

/* Impostors: a quad turned to face the eye about the vertical, fitted to
 * the plant, its top pushed downwind by the group's lean, showing the
 * plant blended from the two baked azimuths nearest the eye's bearing, so
 * circling a plant turns it smoothly instead of snapping from view to
 * view. Between the two baked elevations each plant takes the upper one
 * past its own threshold, so a rising eye turns the wood over gradually.
 * Impostors are the forest's most numerous fragments: everything that is
 * the same across the card (fog, light through the crown, sun shadow,
 * tint, fade) is worked out once for it and passed flat, so no pixel
 * interpolates it. */
static const char *_imp_vs =
    "uniform mat4 u_view_proj;\n"
    "uniform vec3 u_tile;\n" /* width, height, bottom above the base */
    "uniform float u_upper_weight;\n"
    "uniform vec2 u_elevations;\n" /* of the two baked rows, radians */
    "uniform float u_variant;\n"
    "uniform float u_rows;\n"
    "uniform vec2 u_card[128];\n" /* the variant's cards: per row, per view pair, 8 corners */
    "uniform int u_box;\n" /* 1: four corners, the card's box */
    "out vec2 v_uv;\n"
    "flat out vec4 v_views;\n" /* u of the first azimuth, of the next, their blend, the row's v */
    "flat out vec2 v_yaw;\n"   /* cos, sin */
    "flat out vec3 v_tint;\n"
    "flat out vec3 v_fade_shadow_through;\n"
    "flat out vec4 v_fog;\n"   /* fog colour, amount */
    "void main() {\n"
    "    vec3 base = i_pos_scale.xyz;\n"
    "    vec3 tile = u_tile * i_pos_scale.w;\n"
    "    vec3 to_eye = u_eye - base;\n"
    /* The eye's bearing in the plant's own frame, in views. */
    "    float a = fract((atan(to_eye.x, to_eye.z) - i_yaw_tilt_color.x) / 6.2831853) * 8.0;\n"
    "    float elev = atan(to_eye.y, length(to_eye.xz));\n"
    "    float e = clamp((elev - u_elevations.x) / (u_elevations.y - u_elevations.x), 0.0, 1.0);\n"
    /* Each plant switches row at its own point of the middle third, so
     * the wood turns over gradually, yet no plant shows a view more than
     * two thirds of the way to the other row. */
    "    int upper = e > 0.35 + 0.3 * i_phase_group_fade.x ? 1 : 0;\n"
    "    float row = u_variant * 2.0 + float(upper);\n"
    "    float v0 = floor(a);\n"
    /* The card of this row's views v0 and v0 + 1. */
    "    int card = (upper * 8 + int(v0)) * 8;\n"
    "    vec2 q = u_card[card + gl_VertexID];\n"
    "    if (u_box != 0) {\n" /* corner 0 bottom left, then counter-clockwise */
    "        int c = gl_VertexID;\n"
    "        q = vec2(c == 1 || c == 2 ? u_card[card + 2].x : u_card[card + 6].x,\n"
    "                 c >= 2 ? u_card[card + 4].y : u_card[card].y);\n"
    "    }\n"
    "    vec3 side = normalize(vec3(to_eye.z, 0.0, -to_eye.x));\n"
    "    float y = tile.z + q.y * tile.y;\n"
    "    vec3 p = base + side * (q.x - 0.5) * tile.x + vec3(0.0, y, 0.0);\n"
    "    vec4 g = wind_group();\n"
    "    vec3 lean = cross(vec3(g.x, 0.0, g.y), vec3(0.0, 1.0, 0.0));\n"
    "    float up = max(y, 0.0) / max(tile.y + tile.z, 1e-3);\n"
    "    p += lean * g.z * (1.0 - u_upper_weight) * up * up * (tile.y + tile.z);\n"
    "    v_uv = q;\n"
    "    v_views = vec4(v0 / 8.0, mod(v0 + 1.0, 8.0) / 8.0, fract(a), row / u_rows);\n"
    "    v_yaw = vec2(cos(i_yaw_tilt_color.x), sin(i_yaw_tilt_color.x));\n"
    "    v_tint = mix(vec3(0.85, 1.0, 0.8), vec3(1.15, 1.05, 0.75), i_yaw_tilt_color.w);\n"
    /* Fog and the light through the crown at the card's middle: the same
     * at every corner, so no triangle of the fan shows a seam. */
    "    float through;\n"
    "    v_fog = plant_air(base + vec3(0.0, tile.z + 0.5 * tile.y, 0.0), through);\n"
    "    v_fade_shadow_through = vec3(i_phase_group_fade.z, sun_shadow(), through);\n"
    "    gl_Position = u_view_proj * vec4(p, 1.0);\n"
    "}\n";

/* Coverage blends first and the alpha test cuts the blended silhouette,
 * so one view's outline morphs into the next's. Halfway, a texel only one
 * view covers has half the coverage: the threshold falls toward a quarter
 * there, or the crown would shrink to the views' intersection. The colour
 * is the covered taps' weighted mean, the normal the nearer view's. */
static const char *_imp_fs_main =
    "in vec2 v_uv;\n"
    "flat in vec4 v_views;\n"
    "flat in vec2 v_yaw;\n"
    "flat in vec3 v_tint;\n"
    "flat in vec3 v_fade_shadow_through;\n"
    "flat in vec4 v_fog;\n"
    "uniform sampler2D u_albedo;\n"
    "uniform sampler2D u_normals;\n"
    "uniform float u_rows;\n"
    "out vec4 o_color;\n"
    "void main() {\n"
    "    crossfade(v_fade_shadow_through.x);\n"
    "    vec2 tile = vec2(v_uv.x / 8.0, v_uv.y / u_rows);\n"
    "    vec2 uv0 = vec2(v_views.x, v_views.w) + tile, uv1 = vec2(v_views.y, v_views.w) + tile;\n"
    "    vec4 t0 = texture(u_albedo, uv0), t1 = texture(u_albedo, uv1);\n"
    "    float c0 = (1.0 - v_views.z) * t0.a, c1 = v_views.z * t1.a, cover = c0 + c1;\n"
    "    if (cover < 0.5 - 0.25 * (1.0 - abs(2.0 * v_views.z - 1.0))) discard;\n"
    "    vec3 rgb = (t0.rgb * c0 + t1.rgb * c1) / cover;\n"
    "    vec3 n = texture(u_normals, c1 > c0 ? uv1 : uv0).xyz * 2.0 - 1.0;\n"
    "    n = normalize(vec3(v_yaw.x * n.x + v_yaw.y * n.z, n.y, -v_yaw.y * n.x + v_yaw.x * n.z));\n"
    "    vec3 c = light_plant(rgb * rgb * v_tint, n, 1.0, v_fade_shadow_through.y, 1, v_fade_shadow_through.z);\n"
    "    o_color = vec4(to_display(mix(c, v_fog.rgb, v_fog.w)), 1.0);\n"
    "}\n";

/* The bake: LOD0 unlit, ambient occlusion in its colour, and its normal
 * in the plant's own frame, from each of the impostor's views. */
static const char *_bake_vs =
    "uniform mat4 u_view_proj;\n"
    "out vec3 v_normal;\n"
    "out vec2 v_uv;\n"
    "out float v_ao;\n"
    "void main() {\n"
    "    v_normal = a_normal;\n"
    "    v_uv = a_uv;\n"
    "    v_ao = a_wind.w;\n"
    "    v_color = plant_vertex_color();\n"
    "    gl_Position = u_view_proj * vec4(a_pos, 1.0);\n"
    "}\n";

static const char *_bake_fs =
    "in vec3 v_normal;\n"
    "in vec2 v_uv;\n"
    "in float v_ao;\n"
    "uniform vec3 u_view_dir;\n"
    "layout(location = 0) out vec4 o_albedo;\n"
    "layout(location = 1) out vec4 o_normal;\n"
    "void main() {\n"
    /* Darkened by ambient occlusion: the impostor has no vertices to carry
     * it. Kept gamma 2 (the square root), so the impostor decodes it with
     * one multiply. */
    "    vec3 c = plant_albedo(v_uv) * (0.45 + 0.55 * v_ao);\n"
    "    vec3 n = normalize(v_normal);\n"
    "    if (u_foliage == 0 && dot(n, u_view_dir) > 0.0) n = -n;\n"
    "    o_albedo = vec4(sqrt(c), 1.0);\n"
    "    o_normal = vec4(n * 0.5 + 0.5, 1.0);\n"
    "}\n";

/* An atlas's mipmaps built tile by tile: each view keeps its own alpha
 * coverage down the chain (one factor for the whole atlas would fill the
 * sparse tiles into blocks), and no tile bleeds into its neighbours. The
 * chain is every level's RGBA8 rows back to back, level 0 first. */
static int _atlas_levels(int tw, int th)
{
    int levels = 1;
    while ((tw >> levels) >= 1 && (th >> levels) >= 1 && levels < 8) levels++;
    return levels;
}

static size_t _atlas_chain_bytes(int tw, int th, int rows)
{
    size_t bytes = 0;
    for (int l = 0; l < _atlas_levels(tw, th); l++)
        bytes += (size_t)((tw >> l) * _VIEWS) * (size_t)((th >> l) * rows) * 4u;
    return bytes;
}

static sy_status _atlas_chain(const sy_image *atlas, int tw, int th, int rows, unsigned char *chain, sy_error *err)
{
    int levels = _atlas_levels(tw, th);
    veg_texture tiles[_VIEWS * 2 * VEG_MAX_VARIANTS];
    int ntiles = _VIEWS * rows;
    sy_image tile;
    sy_status st = sy_image_alloc(&tile, tw, th, 4, 8, err);
    if (st) return st;
    for (int t = 0; t < ntiles && st == SY_OK; t++) {
        int tx = t % _VIEWS, ty = t / _VIEWS;
        for (int y = 0; y < th; y++)
            memcpy((unsigned char *)tile.pixels + (size_t)y * (size_t)tw * 4,
                   (const unsigned char *)atlas->pixels + ((size_t)(ty * th + y) * (size_t)atlas->width + (size_t)(tx * tw)) * 4,
                   (size_t)tw * 4);
        st = veg_texture_from_image(&tile, 1, &tiles[t], err);
        if (st) ntiles = t;
    }
    sy_image_free(&tile);
    unsigned char *px = chain;
    for (int l = 0; l < levels && st == SY_OK; l++) {
        int lw = tw >> l, lh = th >> l, w = lw * _VIEWS;
        for (int t = 0; t < ntiles; t++) {
            int tx = t % _VIEWS, ty = t / _VIEWS;
            const unsigned char *src = tiles[t].pixels + tiles[t].offset[l];
            for (int y = 0; y < lh; y++)
                memcpy(px + ((size_t)(ty * lh + y) * (size_t)w + (size_t)(tx * lw)) * 4, src + (size_t)y * (size_t)lw * 4,
                       (size_t)lw * 4);
        }
        px += (size_t)w * (size_t)(lh * rows) * 4u;
    }
    for (int t = 0; t < ntiles; t++) veg_texture_free(&tiles[t]);
    return st;
}

static void _upload_chain(GLuint tex, const unsigned char *chain, int tw, int th, int rows)
{
    int levels = _atlas_levels(tw, th);
    rgl.BindTexture(GL_TEXTURE_2D, tex);
    rgl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    for (int l = 0; l < levels; l++) {
        int w = (tw >> l) * _VIEWS, h = (th >> l) * rows;
        rgl.TexImage2D(GL_TEXTURE_2D, l, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, chain);
        chain += (size_t)w * (size_t)h * 4u;
    }
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, levels - 1);
    /* Nearest mip: half the texel reads of trilinear, and these are small
     * on screen; the coverage-keeping chain hides the level steps. */
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_NEAREST);
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

/* An impostor's card: the tile's box shrunk to the texels its views
 * cover, its four corners cut off as far as no covered texel is lost,
 * each along whichever of a few slopes cuts off the most. A pine's
 * triangle or a round crown leaves a third or more of its rectangle
 * empty, and on a software rasteriser every fragment inside the card
 * costs, discarded or not. Coverage is dilated by MARGIN texels first,
 * for the filtering and the coarser mips that spread it. `rgba` is the
 * albedo atlas as read back, rows from the bottom: tiles of tw x th,
 * `across` of them a row; the card fits the n tiles listed (index
 * row * across + column). A card under SMALL_CARD_PX tall on screen is
 * drawn as its box (_split_small). */
static void _fit_card(const unsigned char *rgba, int tw, int th, int across, const int *tiles, int n,
                      float card[_CARD][2])
{
    enum { MARGIN = 2 };
    int *lo = sy_malloc((size_t)th * 2 * sizeof *lo), *hi = lo ? lo + th : NULL;
    static const float unit[_CARD][2] = {{0, 0}, {1, 0}, {1, 0}, {1, 1}, {1, 1}, {0, 1}, {0, 1}, {0, 0}};
    memcpy(card, unit, sizeof unit);
    if (!lo) return;
    for (int y = 0; y < th; y++) lo[y] = tw, hi[y] = -1;
    int w = tw * across;
    for (int i = 0; i < n; i++)
        for (int y = 0; y < th; y++) {
            int t = tiles[i];
            const unsigned char *row = rgba + ((size_t)((t / across) * th + y) * (size_t)w + (size_t)((t % across) * tw)) * 4;
            for (int x = 0; x < tw; x++)
                if (row[4 * x + 3]) {
                    int a = y - MARGIN < 0 ? 0 : y - MARGIN, b = y + MARGIN >= th ? th - 1 : y + MARGIN;
                    for (int k = a; k <= b; k++) {
                        if (x - MARGIN < lo[k]) lo[k] = x - MARGIN < 0 ? 0 : x - MARGIN;
                        if (x + 1 + MARGIN > hi[k]) hi[k] = x + 1 + MARGIN > tw ? tw : x + 1 + MARGIN;
                    }
                }
        }
    int y0 = 0, y1 = th;
    while (y0 < th && hi[y0] < 0) y0++;
    while (y1 > y0 && hi[y1 - 1] < 0) y1--;
    if (y0 >= y1) {
        sy_free(lo);
        return;
    }
    int x0 = tw, x1 = 0;
    for (int y = y0; y < y1; y++) x0 = lo[y] < x0 ? lo[y] : x0, x1 = hi[y] > x1 ? hi[y] : x1;
    float u0 = (float)x0 / (float)tw, u1 = (float)x1 / (float)tw, v0 = (float)y0 / (float)th, v1 = (float)y1 / (float)th;
    float W = u1 - u0, H = v1 - v0;
    /* Corner c (0 bottom left, 1 bottom right, 2 top right, 3 top left): its
     * legs along the horizontal (du) and the vertical (dv) edge. */
    float du[4], dv[4];
    static const float slopes[] = {0.25f, 0.5f, 1.0f, 2.0f, 4.0f};
    for (int c = 0; c < 4; c++) {
        int right = c == 1 || c == 2, top = c >= 2;
        du[c] = dv[c] = 0.0f;
        for (size_t k = 0; k < sizeof slopes / sizeof *slopes; k++) {
            float sl = slopes[k], d = INFINITY;
            /* The cut's line a + b / sl = d, with a and b the distances
             * from the corner along its edges, keeps every covered texel. */
            for (int y = y0; y < y1; y++) {
                float a = right ? u1 - (float)hi[y] / (float)tw : (float)lo[y] / (float)tw - u0;
                float b = top ? v1 - (float)(y + 1) / (float)th : (float)y / (float)th - v0;
                d = fminf(d, a + b / sl);
            }
            d = fminf(d, fminf(W, H / sl));
            if (d * d * sl > du[c] * dv[c]) du[c] = d, dv[c] = d * sl;
        }
    }
    /* Two cuts on one edge must not cross: shrink both toward their corners. */
    for (int pass = 0; pass < 3; pass++)
        for (int e = 0; e < 4; e++) {
            int a = e, b = (e + 1) % 4; /* bottom (0,1), right (1,2), top (2,3), left (3,0) */
            float sum = e % 2 ? dv[a] + dv[b] : du[a] + du[b], len = e % 2 ? H : W;
            if (sum > len) {
                float k = len / sum;
                du[a] *= k, dv[a] *= k, du[b] *= k, dv[b] *= k;
            }
        }
    const float out[_CARD][2] = {{u0 + du[0], v0}, {u1 - du[1], v0}, {u1, v0 + dv[1]}, {u1, v1 - dv[2]},
                                 {u1 - du[2], v1}, {u0 + du[3], v1}, {u0, v1 - dv[3]}, {u0, v0 + dv[0]}};
    memcpy(card, out, sizeof out);
    sy_free(lo);
}

#ifndef RENDER_IMPOSTOR_ID
#define RENDER_IMPOSTOR_ID "unversioned"
#endif

/* What an impostor's bake leaves besides its two atlases' chains, which
 * follow it in a cache entry. */
typedef struct {
    float mean_rgb[3];
    float card[2 * VEG_MAX_VARIANTS][_VIEWS][_CARD][2];
} _imp_kept;

/* The cache key of a species' impostor: everything its bake reads. The
 * code that bakes it and builds its mips (RENDER_IMPOSTOR_ID, from CMake),
 * the GL that rasterises it, the tile layout, and the plant itself: each
 * variant's full mesh and every material, its texture's pixels included. */
static uint64_t _impostor_key(const veg_species *sp, const _impostor *imp)
{
    uint64_t k = render_gl_key(sy_hash_bytes(SY_FNV_START, RENDER_IMPOSTOR_ID, strlen(RENDER_IMPOSTOR_ID)));
    const int ints[5] = {sp->variant_count, imp->tile_w, imp->tile_h, imp->rows, (int)sp->kind};
    const float dims[5] = {imp->width, imp->height, imp->bottom, sp->impostor_elevations[0], sp->impostor_elevations[1]};
    k = sy_hash_bytes(k, ints, sizeof ints);
    k = sy_hash_bytes(k, dims, sizeof dims);
    for (int v = 0; v < sp->variant_count; v++) k = veg_mesh_hash(&sp->lod[v][0], k);
    return sy_hash64(veg_materials_hash(sp->materials, sp->material_count, k));
}

static void _impostor_textures(_impostor *imp, const unsigned char *chains, size_t chain_bytes)
{
    GLuint out[2];
    rgl.GenTextures(2, out);
    for (int k = 0; k < 2; k++) _upload_chain(out[k], chains + (size_t)k * chain_bytes, imp->tile_w, imp->tile_h, imp->rows);
    imp->albedo = out[0];
    imp->normal = out[1];
}

/* Bakes species s's impostor, or takes it from the cache in cache_dir
 * (*cached 1). */
static sy_status _bake_impostor(render_forest *f, int s, GLuint bake_prog, const char *cache_dir, int *cached,
                                sy_error *err)
{
    const veg_species *sp = f->species[s];
    _impostor *imp = &f->imp[s];
    imp->rows = sp->variant_count * 2;
    /* The tile fits the plant seen from any bearing (its crown radius) and
     * from the upper elevation (a crown seen from above reaches higher and
     * lower than its height): a narrow pine gets a narrow quad, and fewer
     * empty fragments are shaded. Texels follow the same shape. */
    float r = fmaxf(fmaxf(fmaxf(-sp->bounds_min[0], sp->bounds_max[0]), fmaxf(-sp->bounds_min[2], sp->bounds_max[2])),
                    sp->crown_radius);
    float top_el = glm_rad(fmaxf(fabsf(sp->impostor_elevations[0]), fabsf(sp->impostor_elevations[1])));
    float tall = sp->bounds_max[1] - fminf(sp->bounds_min[1], 0.0f);
    imp->width = 2.0f * r * 1.04f;
    imp->height = fmaxf(tall, tall * cosf(top_el) + 2.0f * r * sinf(top_el)) * 1.04f;
    imp->bottom = 0.5f * (sp->bounds_max[1] + fminf(sp->bounds_min[1], 0.0f)) - 0.5f * imp->height;
    imp->tile_h = _TILE;
    imp->tile_w = _TILE;
    while (imp->tile_w > 16 && (float)(imp->tile_w / 2) >= (float)_TILE * imp->width / imp->height) imp->tile_w /= 2;
    int w = imp->tile_w * _VIEWS, h = imp->tile_h * imp->rows;
    size_t chain = _atlas_chain_bytes(imp->tile_w, imp->tile_h, imp->rows), bytes = sizeof(_imp_kept) + 2 * chain;
    uint64_t key = cache_dir ? _impostor_key(sp, imp) : 0;
    unsigned char *entry = NULL;
    if (sy_cache_read(cache_dir, "impostor", key, bytes, (void **)&entry)) {
        _imp_kept kept;
        memcpy(&kept, entry, sizeof kept);
        memcpy(imp->mean_rgb, kept.mean_rgb, sizeof imp->mean_rgb);
        memcpy(imp->card, kept.card, sizeof imp->card);
        _impostor_textures(imp, entry + sizeof kept, chain);
        sy_free(entry);
        *cached = 1;
        return SY_OK;
    }
    sy_free(entry);
    GLuint fbo, tex[2], depth;
    rgl.GenFramebuffers(1, &fbo);
    rgl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    rgl.GenTextures(2, tex);
    for (int k = 0; k < 2; k++) {
        rgl.BindTexture(GL_TEXTURE_2D, tex[k]);
        rgl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, NULL);
        rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        rgl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + (GLenum)k, GL_TEXTURE_2D, tex[k], 0);
    }
    rgl.GenRenderbuffers(1, &depth);
    rgl.BindRenderbuffer(GL_RENDERBUFFER, depth);
    rgl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
    rgl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
    const GLenum bufs[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    rgl.DrawBuffers(2, bufs);
    sy_status st = SY_OK;
    if (rgl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        st = sy_fail(err, SY_ERR_RUNTIME, "impostor framebuffer incomplete");
    if (st == SY_OK) {
        rgl.ClearColor(0, 0, 0, 0);
        rgl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        rgl.Enable(GL_DEPTH_TEST);
        rgl.Disable(GL_CULL_FACE);
        rgl.UseProgram(bake_prog);
        rgl.Uniform1i(render_uniform(bake_prog, "u_tex"), 0);
        rgl.ActiveTexture(GL_TEXTURE0);
        float half_w = 0.5f * imp->width, half_h = 0.5f * imp->height, reach = fmaxf(imp->width, imp->height);
        for (int v = 0; v < sp->variant_count; v++)
            for (int e = 0; e < 2; e++)
                for (int k = 0; k < _VIEWS; k++) {
                    /* View k looks from bearing k * 45 degrees in the plant's frame. */
                    float az = (float)k * (2.0f * GLM_PIf / (float)_VIEWS), el = glm_rad(sp->impostor_elevations[e]);
                    vec3 dir = {sinf(az) * cosf(el), sinf(el), cosf(az) * cosf(el)};
                    vec3 centre = {0, imp->bottom + half_h, 0}, eye, up = {0, 1, 0};
                    glm_vec3_scale(dir, reach * 4.0f, eye);
                    glm_vec3_add(eye, centre, eye);
                    mat4 view, proj, vp;
                    glm_lookat(eye, centre, up, view);
                    glm_ortho(-half_w, half_w, -half_h, half_h, reach * 2.0f, reach * 6.0f, proj);
                    glm_mat4_mul(proj, view, vp);
                    rgl.UniformMatrix4fv(render_uniform(bake_prog, "u_view_proj"), 1, GL_FALSE, (const float *)vp);
                    vec3 into;
                    glm_vec3_negate_to(dir, into);
                    rgl.Uniform3fv(render_uniform(bake_prog, "u_view_dir"), 1, into);
                    rgl.Viewport(k * imp->tile_w, (v * 2 + e) * imp->tile_h, imp->tile_w, imp->tile_h);
                    render_plant_draw_raw(f->plants[s], bake_prog, v, 0);
                }
        /* Read back and build mipmaps that keep the crown's coverage. */
        sy_image img[2];
        memset(img, 0, sizeof img);
        for (int k = 0; k < 2 && st == SY_OK; k++) {
            st = sy_image_alloc(&img[k], w, h, 4, 8, err);
            if (st) break;
            rgl.ReadBuffer(GL_COLOR_ATTACHMENT0 + (GLenum)k);
            rgl.PixelStorei(GL_PACK_ALIGNMENT, 1);
            rgl.ReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, img[k].pixels);
        }
        if (st == SY_OK) {
            /* The normals' alpha is the albedo's, so their mips match. */
            unsigned char *a = img[0].pixels, *n = img[1].pixels;
            double sum[3] = {0, 0, 0}, covered = 0;
            for (size_t p = 0; p < (size_t)w * (size_t)h; p++) {
                n[4 * p + 3] = a[4 * p + 3];
                if (a[4 * p + 3] < 128) continue;
                for (int c = 0; c < 3; c++) {
                    double v = a[4 * p + (size_t)c] / 255.0; /* stored gamma 2: _bake_fs */
                    sum[c] += v * v;
                }
                covered++;
            }
            for (int c = 0; c < 3; c++) imp->mean_rgb[c] = covered > 0 ? (float)(sum[c] / covered) : 0.1f;
            /* A plant shows two neighbouring views of one row blended: a
             * card per pair fits the two silhouettes, not the union of
             * every view and variant (half again as many fragments). */
            float area = 0.0f;
            for (int row = 0; row < imp->rows; row++)
                for (int k = 0; k < _VIEWS; k++) {
                    const int pair[2] = {row * _VIEWS + k, row * _VIEWS + (k + 1) % _VIEWS};
                    float(*card)[2] = imp->card[row][k];
                    _fit_card(a, imp->tile_w, imp->tile_h, _VIEWS, pair, 2, card);
                    for (int c = 0; c < _CARD; c++)
                        area += card[c][0] * card[(c + 1) % _CARD][1] - card[(c + 1) % _CARD][0] * card[c][1];
                }
            sy_log(SY_LOG_DEBUG, "impostor of %s: its cards cover %.0f%% of the tile", sp->name,
                   50.0 * area / (float)(imp->rows * _VIEWS));
            entry = sy_malloc(bytes);
            if (!entry) st = sy_fail(err, SY_ERR_RUNTIME, "out of memory for impostors");
            for (int k = 0; k < 2 && st == SY_OK; k++)
                st = _atlas_chain(&img[k], imp->tile_w, imp->tile_h, imp->rows, entry + sizeof(_imp_kept) + (size_t)k * chain,
                                  err);
            if (st == SY_OK) {
                _imp_kept kept;
                memcpy(kept.mean_rgb, imp->mean_rgb, sizeof kept.mean_rgb);
                memcpy(kept.card, imp->card, sizeof kept.card);
                memcpy(entry, &kept, sizeof kept);
                _impostor_textures(imp, entry + sizeof kept, chain);
                sy_cache_write(cache_dir, "impostor", key, entry, bytes);
            }
            sy_free(entry);
        }
        for (int k = 0; k < 2; k++) sy_image_free(&img[k]);
    }
    rgl.DeleteRenderbuffers(1, &depth);
    rgl.DeleteTextures(2, tex);
    rgl.DeleteFramebuffers(1, &fbo);
    return st;
}

sy_status render_forest_create(const veg_species *const *species, int count, const char *cache_dir, render_forest **out,
                               sy_error *err)
{
    *out = NULL;
    render_forest *f = sy_calloc(1, sizeof *f);
    if (!f) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    f->species = species;
    f->count = count;
    f->plants = sy_calloc((size_t)(count ? count : 1), sizeof *f->plants);
    f->imp = sy_calloc((size_t)(count ? count : 1), sizeof *f->imp);
    f->big = sy_calloc((size_t)(count ? count : 1) * VEG_MAX_VARIANTS, sizeof *f->big);
    if (!f->plants || !f->imp || !f->big) {
        render_forest_destroy(f);
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    }
    GLint prev_fbo = 0, vp[4], max_texture = 0;
    rgl.GetIntegerv(GL_MAX_TEXTURE_SIZE, &max_texture);
    f->max_texture = max_texture < 1024 ? 1024 : max_texture;
    rgl.GetIntegerv(GL_FRAMEBUFFER_BINDING, &prev_fbo);
    rgl.GetIntegerv(GL_VIEWPORT, vp);
    for (int l = 0; l < 2 && (l == 0 || f->program[0]); l++) {
        const char *light = l ? "#define VERTEX_LIGHT 1\n" : "#define VERTEX_LIGHT 0\n";
        f->program[l] = render_program(l ? "forest LOD1" : "forest",
                                       (const char *[]){light, render_sky_glsl, render_plant_air_glsl,
                                                        render_plant_light_glsl, render_plant_vertex_glsl,
                                                        render_plant_bend_glsl, _instance_glsl, _forest_vs, NULL},
                                       (const char *[]){light, render_sky_glsl, render_plant_crossfade_glsl,
                                                        render_plant_light_glsl, render_plant_material_glsl,
                                                        _forest_fs_main, NULL},
                                       err);
    }
    f->imp_program =
        f->program[1] ? render_program("impostor",
                                    (const char *[]){render_sky_glsl, render_plant_air_glsl, render_plant_bend_glsl,
                                                     _instance_glsl, _imp_vs, NULL},
                                    (const char *[]){render_sky_glsl, render_plant_crossfade_glsl,
                                                     render_plant_light_glsl, _imp_fs_main, NULL},
                                    err)
                   : 0;
    GLuint bake = f->imp_program ? render_program("impostor bake",
                                                  (const char *[]){render_plant_vertex_glsl, _bake_vs, NULL},
                                                  (const char *[]){render_plant_material_glsl, _bake_fs, NULL}, err)
                                 : 0;
    sy_status st = bake ? SY_OK : SY_ERR_RUNTIME;
    int cached = 0;
    for (int s = 0; s < count && st == SY_OK; s++) {
        int hit = 0;
        st = render_plant_create(species[s], &f->plants[s], err);
        if (st == SY_OK) st = _bake_impostor(f, s, bake, cache_dir, &hit, err);
        cached += hit;
    }
    if (st == SY_OK && cached) sy_log(SY_LOG_INFO, "impostors of %d of %d species from the cache", cached, count);
    if (bake) rgl.DeleteProgram(bake);
    rgl.BindFramebuffer(GL_FRAMEBUFFER, (GLuint)prev_fbo);
    rgl.Viewport(vp[0], vp[1], vp[2], vp[3]);
    if (st) {
        render_forest_destroy(f);
        return st; /* each failing step has said why */
    }
    rgl.GenBuffers(1, &f->instance_vbo);
    rgl.GenTextures(1, &f->group_tex);
    rgl.GenVertexArrays(1, &f->quad_vao);
    *out = f;
    return SY_OK;
}

void render_forest_destroy(render_forest *f)
{
    if (!f) return;
    for (int s = 0; s < f->count; s++) {
        render_plant_destroy(f->plants ? f->plants[s] : NULL);
        if (f->imp && f->imp[s].albedo) rgl.DeleteTextures(1, &f->imp[s].albedo);
        if (f->imp && f->imp[s].normal) rgl.DeleteTextures(1, &f->imp[s].normal);
    }
    for (int l = 0; l < 2; l++)
        if (f->program[l]) rgl.DeleteProgram(f->program[l]);
    if (f->imp_program) rgl.DeleteProgram(f->imp_program);
    if (f->instance_vbo) rgl.DeleteBuffers(1, &f->instance_vbo);
    if (f->group_tex) rgl.DeleteTextures(1, &f->group_tex);
    if (f->quad_vao) rgl.DeleteVertexArrays(1, &f->quad_vao);
    if (f->canopy_tex) rgl.DeleteTextures(1, &f->canopy_tex);
    veg_canopy_free(&f->canopy);
    veg_selection_free(&f->sel);
    sy_free(f->group_row);
    sy_free(f->small);
    sy_free(f->big);
    sy_free(f->plants);
    sy_free(f->imp);
    sy_free(f);
}

static void _instance_attribs(size_t first)
{
    GLsizei stride = (GLsizei)sizeof(veg_draw);
    const char *base = (const char *)(first * sizeof(veg_draw));
    for (GLuint a = 4; a <= 6; a++) {
        rgl.EnableVertexAttribArray(a);
        rgl.VertexAttribPointer(a, 4, GL_FLOAT, GL_FALSE, stride, base + (a - 4) * 4 * sizeof(float));
        rgl.VertexAttribDivisor(a, 1);
    }
}

static size_t _group_of(float x, float z, int species, void *user)
{
    return wind_group_index(user, x, z, species);
}

/* The wind groups as a float texture, 1024 texels a row, or as wide as the
 * driver allows when that makes too many rows. A group's 16 bytes are
 * already one RGBA32F texel, so whole rows go up straight from the wind
 * field; only the last, partial row passes through a buffer. */
_Static_assert(sizeof(wind_group_state) == 4 * sizeof(float), "a wind group is one RGBA32F texel");

static void _upload_groups(render_forest *f, const wind_field *wind)
{
    int max = f->max_texture;
    size_t n = wind ? wind_field_group_count(wind) : 1;
    int w = n > (size_t)1024 * (size_t)max ? max : 1024;
    size_t rows = (n + (size_t)w - 1) / (size_t)w;
    if (rows > (size_t)max) {
        if (!f->groups_too_many)
            sy_log(SY_LOG_ERROR, "wind: %zu groups do not fit a %dx%d texture; plants are drawn still (raise wind.cell_m)",
                   n, max, max);
        f->groups_too_many = 1;
        wind = NULL, n = 1, w = 1024, rows = 1;
    }
    int h = (int)rows;
    if (!sy_grow((void **)&f->group_row, &f->group_row_cap, (size_t)w * 4, sizeof(float))) return;
    rgl.BindTexture(GL_TEXTURE_2D, f->group_tex);
    rgl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    if (w != f->group_w || h != f->group_h) {
        rgl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, w, h, 0, GL_RGBA, GL_FLOAT, NULL);
        rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        f->group_w = w;
        f->group_h = h;
    }
    const float *g = wind ? (const float *)wind_field_groups(wind) : NULL;
    size_t full = n / (size_t)w, rest = n % (size_t)w;
    if (full) rgl.TexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, (GLsizei)full, GL_RGBA, GL_FLOAT, g);
    if (rest || !g) {
        memset(f->group_row, 0, (size_t)w * 4 * sizeof(float));
        if (g) memcpy(f->group_row, g + full * (size_t)w * 4, rest * 4 * sizeof(float));
        else f->group_row[0] = 1.0f; /* no wind: one calm group, its axis along x */
        rgl.TexSubImage2D(GL_TEXTURE_2D, 0, 0, (GLint)full, w, 1, GL_RGBA, GL_FLOAT, f->group_row);
    }
}

static void _common_uniforms(render_forest *f, GLuint p, const render_frame_state *fs, const render_frame_desc *frame,
                             GLuint light_tex, const terrain_heightfield *hf)
{
    (void)f;
    rgl.UseProgram(p);
    rgl.UniformMatrix4fv(render_uniform(p, "u_view_proj"), 1, GL_FALSE, fs->view_proj);
    rgl.Uniform1f(render_uniform(p, "u_time"), frame->time_s);
    rgl.Uniform1i(render_uniform(p, "u_groups_width"), f->group_w > 0 ? f->group_w : 1024);
    rgl.Uniform1i(render_uniform(p, "u_bend_linear"), frame->wind && wind_field_mode(frame->wind) == WIND_PENDULUM_SEED);
    rgl.Uniform2f(render_uniform(p, "u_size"), hf->size_x, hf->size_z);
    rgl.Uniform1i(render_uniform(p, "u_groups"), 1);
    rgl.Uniform1i(render_uniform(p, "u_light"), 2);
    render_sky_set_uniforms(p, fs);
    rgl.ActiveTexture(GL_TEXTURE1);
    rgl.BindTexture(GL_TEXTURE_2D, f->group_tex);
    rgl.ActiveTexture(GL_TEXTURE2);
    rgl.BindTexture(GL_TEXTURE_2D, light_tex);
    rgl.ActiveTexture(GL_TEXTURE0);
}

/* A light map's value at (x, z) metres, bilinear between texel centres. */
static float _map_at(const float *m, int w, int h, const terrain_heightfield *hf, float x, float z)
{
    float u = x / hf->size_x * (float)w - 0.5f, v = z / hf->size_z * (float)h - 0.5f;
    u = fminf(fmaxf(u, 0.0f), (float)(w - 1)), v = fminf(fmaxf(v, 0.0f), (float)(h - 1));
    int i = (int)u, j = (int)v, i1 = i + 1 < w ? i + 1 : i, j1 = j + 1 < h ? j + 1 : j;
    float fu = u - (float)i, fv = v - (float)j;
    const float *r0 = m + (size_t)j * (size_t)w, *r1 = m + (size_t)j1 * (size_t)w;
    return (r0[i] * (1 - fu) + r0[i1] * fu) * (1 - fv) + (r1[i] * (1 - fu) + r1[i1] * fu) * fv;
}

/* The canopy layer: its cover and colour made once per store (4 m texels,
 * coarser on a big terrain, at most 2048 a side, each species coloured by
 * its impostor's mean albedo), lit once per sun like the impostors (crowns
 * facing up and out from the slope, the hills' shadows, the open sky), and
 * kept as RGBA8: the lit colour gamma-encoded over [0, 2] (gamma 2, as the
 * terrain's surface: CANOPY_RANGE), and the cover. */
static void _make_canopy(render_forest *f, const veg_store *store, const terrain_heightfield *hf,
                         const render_frame_state *fs, const render_light_maps *light)
{
    int same_store = f->canopy_of == store && f->canopy_revision == veg_store_revision(store);
    if (same_store && memcmp(f->canopy_sun, fs->sun_dir, sizeof f->canopy_sun) == 0) return;
    sy_error err = {0};
    if (!same_store) {
        veg_canopy_free(&f->canopy);
        f->canopy_of = store;
        f->canopy_revision = veg_store_revision(store);
        float texel = fmaxf(4.0f, fmaxf(hf->size_x, hf->size_z) / 2048.0f);
        float (*rgb)[3] = sy_malloc((size_t)f->count * sizeof *rgb);
        if (rgb) {
            for (int s = 0; s < f->count; s++) memcpy(rgb[s], f->imp[s].mean_rgb, sizeof rgb[s]);
            veg_canopy_build(store, f->species, f->count, (const float(*)[3])rgb, hf->size_x, hf->size_z, texel,
                             &f->canopy, &err);
        }
        sy_free(rgb);
    }
    memcpy(f->canopy_sun, fs->sun_dir, sizeof f->canopy_sun);
    const veg_canopy *c = &f->canopy;
    size_t n = (size_t)c->width * (size_t)c->height;
    unsigned char *px = c->cover ? sy_malloc(n * 4) : NULL;
    /* Lit from the ground's own bake of the hills' shadows and the open
     * sky, sampled at each texel, rather than marched across the
     * heightfield again. */
    if (px && light->sun && light->sky) {
        const float ao = 0.75f; /* inside a crown */
        for (int j = 0; j < c->height; j++)
            for (int i = 0; i < c->width; i++) {
                size_t t = (size_t)j * (size_t)c->width + (size_t)i;
                float nt[3], x = ((float)i + 0.5f) * c->texel_m, z = ((float)j + 0.5f) * c->texel_m;
                float sun = _map_at(light->sun, light->sun_w, light->sun_h, hf, x, z);
                float open = _map_at(light->sky, light->sky_w, light->sky_h, hf, x, z);
                terrain_normal(hf, x, z, nt);
                float nn[3] = {nt[0], nt[1] + 1.0f, nt[2]}, len = sqrtf(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
                for (int k = 0; k < 3; k++) nn[k] /= len;
                float ndl = nn[0] * fs->sun_dir[0] + nn[1] * fs->sun_dir[1] + nn[2] * fs->sun_dir[2];
                float diffuse = fmaxf((ndl + 0.35f) / 1.35f, 0.0f), up = 0.5f + 0.5f * nn[1];
                for (int k = 0; k < 3; k++) {
                    float amb = (fs->sky_horizon[k] * 0.5f * (1.0f - up) + fs->sky_zenith[k] * 1.1f * up) * open;
                    float lit = c->rgb[3 * t + (size_t)k] *
                                (fs->sun_color[k] * diffuse * 2.0f * sun * (0.4f + 0.6f * ao) + amb * ao * 0.9f);
                    px[4 * t + (size_t)k] = (unsigned char)lrintf(255.0f * sqrtf(fminf(lit * 0.5f, 1.0f)));
                }
                px[4 * t + 3] = (unsigned char)lrintf(255.0f * c->cover[t]);
            }
        if (!f->canopy_tex) rgl.GenTextures(1, &f->canopy_tex);
        rgl.BindTexture(GL_TEXTURE_2D, f->canopy_tex);
        rgl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
        rgl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, c->width, c->height, 0, GL_RGBA, GL_UNSIGNED_BYTE, px);
        rgl.GenerateMipmap(GL_TEXTURE_2D);
        rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
        rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        rgl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    } else {
        /* Without the layer the far forest is missing, not wrong: say so. */
        sy_log(SY_LOG_ERROR, "canopy layer: %s", err.msg[0] ? err.msg : "out of memory");
        if (f->canopy_tex) rgl.DeleteTextures(1, &f->canopy_tex);
        veg_canopy_free(&f->canopy);
        f->canopy_tex = 0;
    }
    sy_free(px);
}

/* The view and the level policy a frame picks its plants with. */
static void _view_policy(const render_frame_state *fs, const render_frame_desc *frame, veg_view *view,
                         veg_lod_policy *policy)
{
    *view = (veg_view){.eye = {fs->eye[0], fs->eye[1], fs->eye[2]},
                       .lod_scale = frame->lod_scale,
                       .max_distance = frame->max_distance,
                       .px_per_m = fs->px_per_m,
                       .horizon = fs->horizon};
    memcpy(view->planes, fs->planes, sizeof view->planes);
    int brute = frame->plant_mode != RENDER_PLANTS_SYLVA;
    *policy = (veg_lod_policy){0};
    /* The reference (--lod full) and the baselines: every plant at LOD0,
     * ground cover as far as usual; the baselines cull nothing either. */
    policy->all_lod0 = brute || frame->full_detail;
    veg_lod_policy_defaults(policy);
    if (fs->no_canopy) policy->canopy_px = -1.0f;
    if (brute) {
        for (int p = 0; p < 6; p++)
            view->planes[p][0] = view->planes[p][1] = view->planes[p][2] = 0.0f, view->planes[p][3] = 1.0f;
        view->max_distance = 0.0f;
        view->horizon = NULL;
    }
}

void render_forest_far_field(render_forest *f, const render_frame_state *fs, const render_frame_desc *frame,
                             const terrain_heightfield *hf, const render_light_maps *light)
{
    f->canopy_band[0] = f->canopy_band[1] = INFINITY;
    if (!frame->plants) return;
    veg_view view;
    veg_lod_policy policy;
    _view_policy(fs, frame, &view, &policy);
    float start, end;
    veg_canopy_band(&policy, &view, veg_store_tallest(frame->plants, f->species), &start, &end);
    if (!isfinite(end)) return;
    _make_canopy(f, frame->plants, hf, fs, light);
    if (f->canopy_tex) f->canopy_band[0] = start, f->canopy_band[1] = end;
}

/* This frame's draw lists, in f->sel (empty on failure, which is logged). */
static void _select(render_forest *f, const render_frame_state *fs, const render_frame_desc *frame,
                    render_stats *stats)
{
    f->sel.count = 0;
    veg_view view;
    veg_lod_policy policy;
    _view_policy(fs, frame, &view, &policy);
    /* The thread's own CPU time: on a software rasteriser the wall clock
     * also counts the time its threads held the cores. */
    double t_select = sy_thread_cpu_time_now();
    size_t nground = 0;
    const veg_instance *ground = NULL;
    sy_error err = {0};
    /* Ground cover that could not be made is missing, not wrong: say so. */
    if (frame->ground &&
        veg_ground_cache_gather(frame->ground, fs->eye[0], fs->eye[2], veg_ground_reach(&policy, &view), &ground, &nground,
                                &err)) {
        sy_log(SY_LOG_ERROR, "%s", err.msg);
        err = (sy_error){0};
    }
    if (veg_select(frame->plants, f->species, f->count, &view, &policy, ground, nground, frame->wind ? _group_of : NULL,
                   (void *)frame->wind, &f->sel, &err)) {
        sy_log(SY_LOG_ERROR, "%s", err.msg);
        f->sel.count = 0;
    }
    if (stats) stats->select_ms = (sy_thread_cpu_time_now() - t_select) * 1e3;
}

GLuint render_forest_canopy(const render_forest *f, float band[2])
{
    band[0] = f->canopy_band[0], band[1] = f->canopy_band[1];
    return isfinite(band[1]) ? f->canopy_tex : 0;
}

/* A software rasteriser shades each triangle in blocks of 4x4 pixels, so
 * a small card's six triangles cost more than the empty corners they cut
 * off, and its eight corners twice the vertex work of four. Each
 * impostor run is reordered so the cards at least SMALL_CARD_PX tall come
 * first (f->big counts them), the rest after them as their boxes; both
 * keep their order, nearest first. */
#define SMALL_CARD_PX 64.0f

/* The draw list veg_select fills for species s, variant v at level l. */
static size_t _run(int s, int v, int l)
{
    return ((size_t)s * VEG_MAX_VARIANTS + (size_t)v) * VEG_LODS + (size_t)l;
}

static void _split_small(render_forest *f, const render_frame_state *fs)
{
    veg_selection *sel = &f->sel;
    for (int s = 0; s < f->count; s++)
        for (int v = 0; v < f->species[s]->variant_count; v++) {
            size_t b = _run(s, v, VEG_IMPOSTOR), n = sel->n[b];
            size_t *big = &f->big[b / VEG_LODS];
            *big = n;
            if (!n || !sy_grow((void **)&f->small, &f->small_cap, n, sizeof *f->small)) continue;
            veg_draw *run = sel->items + sel->first[b];
            float tall = f->imp[s].height * fs->px_per_m;
            size_t kept = 0, small = 0;
            for (size_t k = 0; k < n; k++) {
                if (tall * run[k].scale >= SMALL_CARD_PX * run[k].dist) run[kept++] = run[k];
                else f->small[small++] = run[k];
            }
            memcpy(run + kept, f->small, small * sizeof *run);
            *big = kept;
        }
}

void render_forest_draw(render_forest *f, const render_frame_state *fs, const render_frame_desc *frame, GLuint light_tex,
                        const terrain_heightfield *hf, render_stats *stats)
{
    _select(f, fs, frame, stats);
    const veg_selection *sel = &f->sel;
    if (!sel->count) return;
    _split_small(f, fs);
    rgl.BindBuffer(GL_ARRAY_BUFFER, f->instance_vbo);
    if (sel->count > f->instance_cap) {
        f->instance_cap = sel->count + sel->count / 2;
        rgl.BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)(f->instance_cap * sizeof(veg_draw)), NULL, GL_STREAM_DRAW);
    }
    rgl.BufferSubData(GL_ARRAY_BUFFER, 0, (GLsizeiptr)(sel->count * sizeof(veg_draw)), sel->items);
    _upload_groups(f, frame->wind);
    rgl.Disable(GL_CULL_FACE);
    if (frame->wireframe) rgl.PolygonMode(GL_FRONT_AND_BACK, GL_LINE);

    /* Meshes: LOD0 and LOD1. */
    _common_uniforms(f, f->program[1], fs, frame, light_tex, hf);
    _common_uniforms(f, f->program[0], fs, frame, light_tex, hf);
    for (int s = 0; s < f->count; s++)
        for (int v = 0; v < f->species[s]->variant_count; v++)
            for (int l = 0; l < 2; l++) {
                size_t b = _run(s, v, l);
                if (!sel->n[b]) continue;
                /* Ground cover is lit per vertex at both levels, as LOD1 is:
                 * its small cards' normals are smooth, and lit per pixel it
                 * cost about 6% more of a frame at eye height in grass for a
                 * picture the same to 0.4/255. */
                GLuint prog = f->program[l || f->species[s]->kind == VEG_GROUND_COVER];
                size_t tris = 0, draws = 0;
                if (frame->plant_mode == RENDER_PLANTS_NAIVE) {
                    for (size_t k = 0; k < sel->n[b]; k++)
                        tris += render_plant_draw_instanced(f->plants[s], prog, v, l, f->instance_vbo,
                                                            sel->first[b] + k, 1, _instance_attribs);
                    draws = sel->n[b] * (size_t)f->species[s]->lod[v][l].submesh_count;
                } else {
                    tris = render_plant_draw_instanced(f->plants[s], prog, v, l, f->instance_vbo, sel->first[b],
                                                       sel->n[b], _instance_attribs);
                    draws = (size_t)f->species[s]->lod[v][l].submesh_count;
                }
                if (stats) {
                    stats->plants[l] += sel->n[b];
                    if (f->species[s]->kind == VEG_GROUND_COVER) stats->ground_cover += sel->n[b];
                    stats->plant_triangles += tris;
                    stats->plant_draws += draws;
                }
            }
    /* Impostors. */
    GLuint ip = f->imp_program;
    _common_uniforms(f, ip, fs, frame, light_tex, hf);
    rgl.Uniform1i(render_uniform(ip, "u_albedo"), 0);
    rgl.Uniform1i(render_uniform(ip, "u_normals"), 3);
    rgl.BindVertexArray(f->quad_vao);
    rgl.BindBuffer(GL_ARRAY_BUFFER, f->instance_vbo);
    for (int s = 0; s < f->count; s++) {
        const _impostor *imp = &f->imp[s];
        rgl.Uniform3f(render_uniform(ip, "u_tile"), imp->width, imp->height, imp->bottom);
        rgl.Uniform1f(render_uniform(ip, "u_rows"), (float)imp->rows);
        rgl.Uniform1f(render_uniform(ip, "u_upper_weight"), f->species[s]->upper_weight);
        rgl.Uniform2f(render_uniform(ip, "u_elevations"), glm_rad(f->species[s]->impostor_elevations[0]),
                      glm_rad(f->species[s]->impostor_elevations[1]));
        rgl.ActiveTexture(GL_TEXTURE3);
        rgl.BindTexture(GL_TEXTURE_2D, imp->normal);
        rgl.ActiveTexture(GL_TEXTURE0);
        rgl.BindTexture(GL_TEXTURE_2D, imp->albedo);
        for (int v = 0; v < f->species[s]->variant_count; v++) {
            size_t b = _run(s, v, VEG_IMPOSTOR);
            if (!sel->n[b]) continue;
            rgl.Uniform1f(render_uniform(ip, "u_variant"), (float)v);
            rgl.Uniform2fv(render_uniform(ip, "u_card"), 2 * _VIEWS * _CARD, &imp->card[2 * v][0][0][0]);
            size_t big = f->big[b / VEG_LODS], part[2] = {big, sel->n[b] - big};
            for (int box = 0; box < 2; box++) {
                if (!part[box]) continue;
                rgl.Uniform1i(render_uniform(ip, "u_box"), box);
                _instance_attribs(sel->first[b] + (box ? big : 0));
                rgl.DrawArraysInstanced(GL_TRIANGLE_FAN, 0, box ? 4 : _CARD, (GLsizei)part[box]);
                if (stats) {
                    stats->plant_triangles += (size_t)(box ? 2 : _CARD - 2) * part[box];
                    stats->plant_draws++;
                }
            }
            if (stats) stats->plants[VEG_IMPOSTOR] += sel->n[b];
        }
    }
    rgl.BindVertexArray(0);
    if (frame->wireframe) rgl.PolygonMode(GL_FRONT_AND_BACK, GL_FILL);
}
