#include "veg_internal.h"

#include <math.h>
#include <string.h>

/* The far field: past the distance where a tree is a few pixels tall the
 * forest is drawn as a property of the ground. Each stored plant's crown
 * area is spread over the texels under it, so the layer keeps exactly the
 * crowns' area; crowns overlap at random, so the share of ground they hide
 * is 1 - exp(-area / texel area), the chance that a point lies under none
 * of them. Colour and height are the crowns' means weighted by area. */

/* A plant's own tint, as the plant shaders apply it to foliage. */
static void _tint(float t, float out[3])
{
    const float lo[3] = {0.85f, 1.0f, 0.8f}, hi[3] = {1.15f, 1.05f, 0.75f};
    for (int c = 0; c < 3; c++) out[c] = lo[c] + (hi[c] - lo[c]) * t;
}

void veg_canopy_free(veg_canopy *c)
{
    if (!c) return;
    sy_free(c->cover);
    sy_free(c->rgb);
    sy_free(c->top);
    memset(c, 0, sizeof *c);
}

sy_status veg_canopy_build(const veg_store *store, const veg_species *const *species, int species_count,
                           const float (*species_rgb)[3], float size_x, float size_z, float texel_m, veg_canopy *out,
                           sy_error *err)
{
    memset(out, 0, sizeof *out);
    if (!(size_x > 0 && size_z > 0 && texel_m > 0) || !isfinite(size_x / texel_m) || !isfinite(size_z / texel_m))
        return sy_fail(err, SY_ERR_INPUT, "canopy: %g x %g m at %g m a texel", (double)size_x, (double)size_z,
                       (double)texel_m);
    if (species_count < veg_store_species_count(store))
        return sy_fail(err, SY_ERR_INPUT, "canopy: %d species for a store of %d", species_count,
                       veg_store_species_count(store));
    double wx = ceil((double)size_x / texel_m), wz = ceil((double)size_z / texel_m);
    if (wx * wz > (double)VEG_CANOPY_MAX_TEXELS)
        return sy_fail(err, SY_ERR_INPUT, "canopy: %.0f x %.0f texels, at most %d in all (raise the texel size)", wx,
                       wz, VEG_CANOPY_MAX_TEXELS);
    int w = (int)wx, h = (int)wz;
    size_t n = (size_t)w * (size_t)h;
    out->cover = sy_calloc(n, sizeof *out->cover);
    out->rgb = sy_calloc(3 * n, sizeof *out->rgb);
    out->top = sy_calloc(n, sizeof *out->top);
    if (!out->cover || !out->rgb || !out->top) {
        veg_canopy_free(out);
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory for the canopy layer");
    }
    out->width = w, out->height = h, out->texel_m = texel_m;
    /* Sums first: area in cover, area-weighted colour and height. A crown
     * spreads its area over the texels under it (each by how much of it
     * the crown's disk covers, the weights scaled to sum to one), so a
     * texel holds the crowns' real share of it and mipmaps average a
     * smooth field, not isolated full texels. */
    size_t count = veg_store_count(store);
    for (size_t k = 0; k < count; k++) {
        veg_instance v;
        veg_store_get(store, k, &v);
        const veg_species *sp = species[v.species];
        float r = sp->crown_radius * v.scale, area = 3.14159265f * r * r, reach = r + 0.5f * texel_m;
        float tint[3], col[3];
        _tint(v.color, tint);
        for (int c = 0; c < 3; c++) col[c] = tint[c] * (species_rgb ? species_rgb[v.species][c] : 1.0f);
        float top = sp->height * v.scale;
        int i0 = (int)floorf((v.pos[0] - reach) / texel_m), i1 = (int)floorf((v.pos[0] + reach) / texel_m);
        int j0 = (int)floorf((v.pos[2] - reach) / texel_m), j1 = (int)floorf((v.pos[2] + reach) / texel_m);
        float wsum = 0.0f;
        for (int pass = 0; pass < 2; pass++)
            for (int j = j0; j <= j1; j++)
                for (int i = i0; i <= i1; i++) {
                    float dx = ((float)i + 0.5f) * texel_m - v.pos[0], dz = ((float)j + 0.5f) * texel_m - v.pos[2];
                    float wt = fminf(fmaxf((r - sqrtf(dx * dx + dz * dz)) / texel_m + 0.5f, 0.0f), 1.0f);
                    if (pass == 0) {
                        wsum += wt;
                        continue;
                    }
                    /* Off the terrain's edge: onto the nearest texel, so no area is lost. */
                    int ci = i < 0 ? 0 : i >= w ? w - 1 : i, cj = j < 0 ? 0 : j >= h ? h - 1 : j;
                    size_t t = (size_t)cj * (size_t)w + (size_t)ci;
                    float a = wsum > 0.0f ? area * wt / wsum : (i == i0 && j == j0 ? area : 0.0f);
                    out->cover[t] += a;
                    for (int c = 0; c < 3; c++) out->rgb[3 * t + (size_t)c] += a * col[c];
                    out->top[t] += a * top;
                }
    }
    float texel_area = texel_m * texel_m;
    for (size_t t = 0; t < n; t++) {
        float a = out->cover[t];
        if (a <= 0.0f) continue;
        for (int c = 0; c < 3; c++) out->rgb[3 * t + (size_t)c] /= a;
        out->top[t] /= a;
        out->cover[t] = 1.0f - expf(-a / texel_area);
    }
    return SY_OK;
}
