#include "veg_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <meshoptimizer.h>

/* LOD1. A plant's triangles split into parts that share vertices: cards,
 * branch tubes, the trunk. From afar the crown's leaf area and outline
 * matter and the small branches do not, so:
 * - foliage keeps the larger share of the budget: whole cards are dropped
 *   at random, never simplified into slivers, and the ones kept grow about
 *   their own centres to make up part of the lost leaf area;
 * - solid parts lose their smallest pieces first (twigs, then branches),
 *   and what remains goes through meshoptimizer's simplifier. */

typedef struct {
    uint32_t root;
    uint32_t key;   /* sort key: random order (foliage) or size (solid) */
    uint32_t tris;
    int foliage;
} _part;

static uint32_t _find(uint32_t *parent, uint32_t x)
{
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
}

static int _by_key_desc(const void *a, const void *b)
{
    uint32_t x = ((const _part *)a)->key, y = ((const _part *)b)->key;
    return x > y ? -1 : x < y;
}

sy_status veg_lod_reduce(const veg_mesh *lod0, const veg_material *materials, float ratio, uint64_t seed,
                         veg_mesh *out, sy_error *err)
{
    memset(out, 0, sizeof *out);
    size_t nv = lod0->vertex_count, ni = lod0->index_count, ntri = ni / 3;
    veg_vertex *verts = sy_malloc((nv ? nv : 1) * sizeof *verts);
    uint32_t *parent = sy_malloc((nv ? nv : 1) * sizeof *parent);
    uint32_t *idx = sy_malloc((ni ? ni : 1) * sizeof *idx), *tmp = sy_malloc((ni ? ni : 1) * sizeof *tmp);
    veg_submesh *subs = sy_malloc((size_t)(lod0->submesh_count ? lod0->submesh_count : 1) * sizeof *subs);
    _part *parts = sy_malloc((ntri ? ntri : 1) * sizeof *parts);
    float *box = sy_malloc((nv ? nv : 1) * 7 * sizeof(float)); /* per root: min xyz, max xyz, kept flag */
    if (!verts || !parent || !idx || !tmp || !subs || !parts || !box) {
        sy_free(verts), sy_free(parent), sy_free(idx), sy_free(tmp), sy_free(subs), sy_free(parts), sy_free(box);
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory reducing a mesh");
    }
    memcpy(verts, lod0->vertices, nv * sizeof *verts);
    for (size_t v = 0; v < nv; v++) parent[v] = (uint32_t)v;
    size_t foliage_tris = 0;
    for (int s = 0; s < lod0->submesh_count; s++) {
        const veg_submesh *sm = &lod0->submeshes[s];
        const uint32_t *src = lod0->indices + sm->first_index;
        if (materials[sm->material].foliage) foliage_tris += sm->index_count / 3;
        for (size_t t = 0; t < sm->index_count; t += 3) {
            uint32_t a = _find(parent, src[t]);
            parent[_find(parent, src[t + 1])] = a;
            parent[_find(parent, src[t + 2])] = a;
        }
    }
    size_t solid_tris = ntri - foliage_tris, target = (size_t)lrintf((float)ntri * ratio);
    /* Foliage takes up to twice its even share; the solid parts get the rest. */
    size_t foliage_target = foliage_tris ? (size_t)fminf((float)foliage_tris, fmaxf((float)target * 0.5f,
                                           (float)target - (float)solid_tris * ratio * 0.5f)) : 0;
    if (foliage_target < 4 && foliage_tris >= 4) foliage_target = 4; /* at least two crossed cards */
    size_t solid_target = target > foliage_target ? target - foliage_target : 0;

    /* Parts: bounding boxes and triangle counts per root. */
    for (size_t v = 0; v < nv; v++) {
        float *b = box + 7 * (size_t)_find(parent, (uint32_t)v);
        if (_find(parent, (uint32_t)v) == v) b[0] = b[1] = b[2] = INFINITY, b[3] = b[4] = b[5] = -INFINITY, b[6] = 0;
    }
    for (size_t v = 0; v < nv; v++) {
        float *b = box + 7 * (size_t)_find(parent, (uint32_t)v);
        for (int a = 0; a < 3; a++) b[a] = fminf(b[a], verts[v].pos[a]), b[3 + a] = fmaxf(b[3 + a], verts[v].pos[a]);
    }
    sy_rng r;
    sy_rng_init(&r, seed, 0x10d1ull);
    size_t nparts = 0;
    for (int s = 0; s < lod0->submesh_count; s++) {
        const veg_submesh *sm = &lod0->submeshes[s];
        int fol = materials[sm->material].foliage;
        for (size_t t = 0; t < sm->index_count; t += 3) {
            uint32_t root = _find(parent, lod0->indices[sm->first_index + t]);
            float *b = box + 7 * (size_t)root;
            if (b[6] == 0.0f) {
                float size = sqrtf((b[3] - b[0]) * (b[3] - b[0]) + (b[4] - b[1]) * (b[4] - b[1]) + (b[5] - b[2]) * (b[5] - b[2]));
                uint32_t key = fol ? sy_rng_u32(&r) : (uint32_t)fminf(size * 1000.0f, 4e9f);
                parts[nparts++] = (_part){root, key, 0, fol};
                b[6] = (float)nparts; /* index + 1 */
            }
            parts[(size_t)b[6] - 1].tris++;
        }
    }
    qsort(parts, nparts, sizeof *parts, _by_key_desc);
    /* Keep parts in order: foliage until its target, solid (largest first)
     * until twice its target so the simplifier has room to work. */
    size_t kept_foliage = 0, kept_solid = 0;
    for (size_t k = 0; k < nparts; k++) {
        float *b = box + 7 * (size_t)parts[k].root;
        b[6] = 0.0f;
        if (parts[k].foliage && kept_foliage < foliage_target) {
            kept_foliage += parts[k].tris;
            b[6] = 1.0f;
        } else if (!parts[k].foliage && kept_solid < 2 * solid_target) {
            kept_solid += parts[k].tris;
            b[6] = 1.0f;
        }
    }
    /* Kept cards grow about their own centres: a share of the lost leaf area
     * comes back without the crown swelling past its outline. */
    float grow = kept_foliage ? powf((float)foliage_tris / (float)kept_foliage, 0.3f) : 1.0f;
    for (size_t k = 0; k < nparts; k++) {
        if (!parts[k].foliage) continue;
        float *b = box + 7 * (size_t)parts[k].root;
        if (b[6] != 0.0f) b[6] = 2.0f; /* a kept card */
    }
    for (size_t v = 0; v < nv; v++) {
        const float *b = box + 7 * (size_t)_find(parent, (uint32_t)v);
        if (b[6] != 2.0f) continue;
        for (int a = 0; a < 3; a++) {
            float c = 0.5f * (b[a] + b[3 + a]);
            verts[v].pos[a] = c + (lod0->vertices[v].pos[a] - c) * grow;
        }
    }

    size_t n = 0;
    for (int s = 0; s < lod0->submesh_count; s++) {
        const veg_submesh *sm = &lod0->submeshes[s];
        subs[s] = (veg_submesh){(uint32_t)n, 0, sm->material};
        size_t m = 0;
        for (size_t t = 0; t < sm->index_count; t += 3) {
            const uint32_t *tri = lod0->indices + sm->first_index + t;
            if (box[7 * (size_t)_find(parent, tri[0]) + 6] != 0.0f) {
                memcpy(tmp + m, tri, 3 * sizeof(uint32_t));
                m += 3;
            }
        }
        if (!materials[sm->material].foliage && m > 0 && kept_solid > 0) {
            /* This submesh's share of the solid target. */
            size_t want = (size_t)((double)m / (double)(3 * kept_solid) * (double)(3 * solid_target)) / 3 * 3;
            want = want < 3 ? 3 : want;
            size_t got = meshopt_simplify(idx + n, tmp, m, &verts[0].pos[0], nv, sizeof(veg_vertex), want, 0.08f, 0, NULL);
            if (got > want + want / 2)
                got = meshopt_simplifySloppy(idx + n, tmp, m, &verts[0].pos[0], nv, sizeof(veg_vertex), want, 0.3f, NULL);
            /* Drop what the simplifiers collapsed to slivers of no area. */
            size_t keep = 0;
            for (size_t t = 0; t < got; t += 3) {
                const float *a = verts[idx[n + t]].pos, *b = verts[idx[n + t + 1]].pos, *c = verts[idx[n + t + 2]].pos;
                float u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
                float x = u[1] * w[2] - u[2] * w[1], y = u[2] * w[0] - u[0] * w[2], z = u[0] * w[1] - u[1] * w[0];
                if (x * x + y * y + z * z > 4e-14f) {
                    memmove(idx + n + keep, idx + n + t, 3 * sizeof(uint32_t));
                    keep += 3;
                }
            }
            m = keep;
        } else {
            memcpy(idx + n, tmp, m * sizeof(uint32_t));
        }
        subs[s].index_count = (uint32_t)m;
        n += m;
    }

    /* Keep only the vertices still used. */
    uint32_t *remap = parent;
    for (size_t v = 0; v < nv; v++) remap[v] = UINT32_MAX;
    size_t used = 0;
    for (size_t k = 0; k < n; k++)
        if (remap[idx[k]] == UINT32_MAX) remap[idx[k]] = (uint32_t)used++;
    out->vertices = sy_malloc((used ? used : 1) * sizeof *out->vertices);
    if (!out->vertices) {
        sy_free(verts), sy_free(parent), sy_free(idx), sy_free(tmp), sy_free(subs), sy_free(parts), sy_free(box);
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory reducing a mesh");
    }
    for (size_t v = 0; v < nv; v++)
        if (remap[v] != UINT32_MAX) out->vertices[remap[v]] = verts[v];
    for (size_t k = 0; k < n; k++) idx[k] = remap[idx[k]];
    out->vertex_count = used;
    out->indices = idx;
    out->index_count = n;
    int ns = 0;
    for (int s = 0; s < lod0->submesh_count; s++)
        if (subs[s].index_count) subs[ns++] = subs[s];
    out->submeshes = subs;
    out->submesh_count = ns;
    sy_free(verts), sy_free(parent), sy_free(tmp), sy_free(parts), sy_free(box);
    return SY_OK;
}

/* ---- silhouettes -------------------------------------------------------- */

/* What a level looks like from afar is mostly its outline: the plant's
 * coverage drawn in software from the impostor's views (8 azimuths at 0 and
 * 40 degrees), orthographic, on a grid framed by LOD0's bounds, cards
 * tested against their texture's alpha at the mip level a GPU would take. */
_Static_assert(VEG_OUTLINE_BYTES == 2 * VEG_IMPOSTOR_VIEWS * 80 * 80, "the outline grid");
#define _SIL_N 80

static void _sil_draw(const veg_mesh *m, const veg_material *mats, const float right[3], const float up[3],
                      const float centre[3], float scale, unsigned char *bits)
{
    for (int s = 0; s < m->submesh_count; s++) {
        const veg_submesh *sm = &m->submeshes[s];
        const veg_material *mat = &mats[sm->material];
        const veg_texture *t = mat->alpha_cutout && mat->texture.pixels ? &mat->texture : NULL;
        for (uint32_t k = 0; k + 2 < sm->index_count; k += 3) {
            const veg_vertex *v[3];
            float x[3], y[3];
            for (int i = 0; i < 3; i++) {
                v[i] = &m->vertices[m->indices[sm->first_index + k + (uint32_t)i]];
                float d[3] = {v[i]->pos[0] - centre[0], v[i]->pos[1] - centre[1], v[i]->pos[2] - centre[2]};
                x[i] = ((d[0] * right[0] + d[1] * right[1] + d[2] * right[2]) * scale + 0.5f) * _SIL_N;
                y[i] = ((d[0] * up[0] + d[1] * up[1] + d[2] * up[2]) * scale + 0.5f) * _SIL_N;
            }
            float area = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
            if (!(fabsf(area) > 1e-9f)) continue; /* edge-on, or not finite */
            int level = 0;
            if (t) {
                float du1 = (v[1]->uv[0] - v[0]->uv[0]) * (float)t->width, dv1 = (v[1]->uv[1] - v[0]->uv[1]) * (float)t->height;
                float du2 = (v[2]->uv[0] - v[0]->uv[0]) * (float)t->width, dv2 = (v[2]->uv[1] - v[0]->uv[1]) * (float)t->height;
                float texels = fabsf(du1 * dv2 - du2 * dv1); /* per the triangle's pixels */
                float l = 0.5f * log2f(fmaxf(texels / fabsf(area), 1.0f));
                level = (int)fminf(l + 0.5f, (float)(t->levels - 1));
            }
            /* Clamped on both sides before the conversion: a vertex far off the grid stays a valid int. */
            const float last = (float)_SIL_N - 1;
            int x0 = (int)fminf(fmaxf(floorf(fminf(fminf(x[0], x[1]), x[2])), 0.0f), (float)_SIL_N);
            int x1 = (int)fmaxf(fminf(ceilf(fmaxf(fmaxf(x[0], x[1]), x[2])), last), -1.0f);
            int y0 = (int)fminf(fmaxf(floorf(fminf(fminf(y[0], y[1]), y[2])), 0.0f), (float)_SIL_N);
            int y1 = (int)fmaxf(fminf(ceilf(fmaxf(fmaxf(y[0], y[1]), y[2])), last), -1.0f);
            float inv = 1.0f / area;
            for (int py = y0; py <= y1; py++)
                for (int px = x0; px <= x1; px++) {
                    float cx = (float)px + 0.5f, cy = (float)py + 0.5f;
                    float w0 = ((x[1] - cx) * (y[2] - cy) - (x[2] - cx) * (y[1] - cy)) * inv;
                    float w1 = ((x[2] - cx) * (y[0] - cy) - (x[0] - cx) * (y[2] - cy)) * inv;
                    float w2 = 1.0f - w0 - w1;
                    if (w0 < 0.0f || w1 < 0.0f || w2 < 0.0f) continue;
                    unsigned char *b = &bits[py * _SIL_N + px];
                    if (*b) continue;
                    if (t) {
                        int w = t->width >> level, h = t->height >> level;
                        w = w > 0 ? w : 1;
                        h = h > 0 ? h : 1;
                        float u = w0 * v[0]->uv[0] + w1 * v[1]->uv[0] + w2 * v[2]->uv[0];
                        float vv = w0 * v[0]->uv[1] + w1 * v[1]->uv[1] + w2 * v[2]->uv[1];
                        long tx = (long)floorf((u - floorf(u)) * (float)w), ty = (long)floorf((vv - floorf(vv)) * (float)h);
                        tx = tx < 0 ? 0 : tx >= w ? w - 1 : tx;
                        ty = ty < 0 ? 0 : ty >= h ? h - 1 : ty;
                        if (t->pixels[t->offset[level] + 4 * ((size_t)ty * (size_t)w + (size_t)tx) + 3] < 128) continue;
                    }
                    *b = 1;
                }
        }
    }
}

void veg_outline(const veg_mesh *frame, const veg_mesh *m, const veg_material *materials, unsigned char *bits)
{
    memset(bits, 0, VEG_OUTLINE_BYTES);
    float lo[3], hi[3], c[3], r2 = 0.0f;
    veg_mesh_bounds(frame, lo, hi);
    for (int a = 0; a < 3; a++) c[a] = 0.5f * (lo[a] + hi[a]), r2 += 0.25f * (hi[a] - lo[a]) * (hi[a] - lo[a]);
    if (!(r2 > 0.0f) || !isfinite(r2)) return;
    float scale = 0.5f / sqrtf(r2); /* the bounding sphere fills the grid in every view */
    static const float elevations[2] = {0.0f, 40.0f};
    for (int e = 0; e < 2; e++)
        for (int k = 0; k < VEG_IMPOSTOR_VIEWS; k++) {
            float az = 6.2831853f * (float)k / VEG_IMPOSTOR_VIEWS, el = elevations[e] * 0.017453293f;
            float right[3] = {cosf(az), 0.0f, -sinf(az)};
            float up[3] = {-sinf(el) * sinf(az), cosf(el), -sinf(el) * cosf(az)};
            _sil_draw(m, materials, right, up, c, scale, bits + (size_t)(e * VEG_IMPOSTOR_VIEWS + k) * _SIL_N * _SIL_N);
        }
}

float veg_outline_agreement(const unsigned char *a, const unsigned char *b)
{
    size_t both = 0, either = 0;
    for (size_t p = 0; p < VEG_OUTLINE_BYTES; p++) both += a[p] & b[p], either += a[p] | b[p];
    return either ? (float)((double)both / (double)either) : 1.0f;
}

float veg_silhouette_agreement(const veg_mesh *lod0, const veg_mesh *lod1, const veg_material *materials)
{
    unsigned char *a = sy_malloc(2 * VEG_OUTLINE_BYTES);
    if (!a) return 0.0f;
    veg_outline(lod0, lod0, materials, a);
    veg_outline(lod0, lod1, materials, a + VEG_OUTLINE_BYTES);
    float r = veg_outline_agreement(a, a + VEG_OUTLINE_BYTES);
    sy_free(a);
    return r;
}
