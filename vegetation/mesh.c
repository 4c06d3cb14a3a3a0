#include "veg_internal.h"

#include <math.h>
#include <string.h>

uint32_t veg_build_vertex(veg_build *b, const veg_vertex *v)
{
    if (b->nomem || !sy_grow((void **)&b->v, &b->capv, b->nv + 1, sizeof *b->v) || b->nv >= UINT32_MAX) {
        b->nomem = 1;
        return 0;
    }
    b->v[b->nv] = *v;
    return (uint32_t)b->nv++;
}

void veg_build_tri(veg_build *b, uint32_t a, uint32_t c, uint32_t d, int material)
{
    if (b->nomem || !sy_grow((void **)&b->tri_mat, &b->capt, b->ntri + 1, sizeof *b->tri_mat) ||
        !sy_grow((void **)&b->idx, &b->capi, 3 * (b->ntri + 1), sizeof *b->idx)) {
        b->nomem = 1;
        return;
    }
    b->idx[3 * b->ntri] = a;
    b->idx[3 * b->ntri + 1] = c;
    b->idx[3 * b->ntri + 2] = d;
    b->tri_mat[b->ntri] = material;
    b->ntri++;
}

sy_status veg_build_finish(veg_build *b, int material_count, veg_mesh *out, sy_error *err)
{
    memset(out, 0, sizeof *out);
    if (b->nomem) return sy_fail(err, SY_ERR_RUNTIME, "out of memory building a plant mesh");
    out->vertices = sy_malloc((b->nv ? b->nv : 1) * sizeof *out->vertices);
    out->indices = sy_malloc((b->ntri ? 3 * b->ntri : 1) * sizeof *out->indices);
    out->submeshes = sy_calloc((size_t)(material_count > 0 ? material_count : 1), sizeof *out->submeshes);
    if (!out->vertices || !out->indices || !out->submeshes) {
        veg_mesh_free(out);
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory building a plant mesh");
    }
    if (b->nv) memcpy(out->vertices, b->v, b->nv * sizeof *out->vertices);
    out->vertex_count = b->nv;
    size_t n = 0;
    int sub = 0;
    for (int m = 0; m < material_count; m++) {
        size_t first = n;
        for (size_t t = 0; t < b->ntri; t++)
            if (b->tri_mat[t] == m) {
                memcpy(out->indices + n, b->idx + 3 * t, 3 * sizeof(uint32_t));
                n += 3;
            }
        if (n > first) out->submeshes[sub++] = (veg_submesh){(uint32_t)first, (uint32_t)(n - first), m};
    }
    out->index_count = n;
    out->submesh_count = sub;
    return SY_OK;
}

void veg_build_free(veg_build *b)
{
    sy_free(b->v);
    sy_free(b->idx);
    sy_free(b->tri_mat);
    memset(b, 0, sizeof *b);
}

void veg_mesh_free(veg_mesh *m)
{
    if (!m) return;
    sy_free(m->vertices);
    sy_free(m->indices);
    sy_free(m->submeshes);
    memset(m, 0, sizeof *m);
}

sy_status veg_mesh_copy(const veg_mesh *src, veg_mesh *dst, sy_error *err)
{
    memset(dst, 0, sizeof *dst);
    dst->vertices = sy_malloc((src->vertex_count ? src->vertex_count : 1) * sizeof *dst->vertices);
    dst->indices = sy_malloc((src->index_count ? src->index_count : 1) * sizeof *dst->indices);
    dst->submeshes = sy_malloc((size_t)(src->submesh_count ? src->submesh_count : 1) * sizeof *dst->submeshes);
    if (!dst->vertices || !dst->indices || !dst->submeshes) {
        veg_mesh_free(dst);
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory copying a mesh");
    }
    memcpy(dst->vertices, src->vertices, src->vertex_count * sizeof *dst->vertices);
    memcpy(dst->indices, src->indices, src->index_count * sizeof *dst->indices);
    memcpy(dst->submeshes, src->submeshes, (size_t)src->submesh_count * sizeof *dst->submeshes);
    dst->vertex_count = src->vertex_count;
    dst->index_count = src->index_count;
    dst->submesh_count = src->submesh_count;
    return SY_OK;
}

size_t veg_mesh_triangles(const veg_mesh *m) { return m->index_count / 3; }

uint64_t veg_mesh_hash(const veg_mesh *m, uint64_t h)
{
    h = sy_hash_bytes(h, m->vertices, m->vertex_count * sizeof *m->vertices);
    h = sy_hash_bytes(h, m->indices, m->index_count * sizeof *m->indices);
    return sy_hash_bytes(h, m->submeshes, (size_t)m->submesh_count * sizeof *m->submeshes);
}

uint64_t veg_materials_hash(const veg_material *m, int count, uint64_t h)
{
    for (int i = 0; i < count; i++) {
        const int flags[6] = {m[i].alpha_cutout, m[i].two_sided, m[i].foliage, m[i].vertex_colors, m[i].texture.width,
                              m[i].texture.height};
        h = sy_hash_bytes(h, flags, sizeof flags);
        h = sy_hash_bytes(h, m[i].color, sizeof m[i].color);
        if (m[i].texture.pixels)
            h = sy_hash_bytes(h, m[i].texture.pixels, (size_t)m[i].texture.width * (size_t)m[i].texture.height * 4u);
    }
    return h;
}

void veg_mesh_bounds(const veg_mesh *m, float lo[3], float hi[3])
{
    for (int a = 0; a < 3; a++) lo[a] = INFINITY, hi[a] = -INFINITY;
    for (size_t k = 0; k < m->vertex_count; k++)
        for (int a = 0; a < 3; a++) {
            lo[a] = fminf(lo[a], m->vertices[k].pos[a]);
            hi[a] = fmaxf(hi[a], m->vertices[k].pos[a]);
        }
}

void veg_material_free(veg_material *m)
{
    if (m) veg_texture_free(&m->texture);
}

void veg_weights_by_height(veg_mesh *m, float upper_weight, float distance_weight)
{
    if (!m->vertex_count) return;
    float lo[3], hi[3];
    veg_mesh_bounds(m, lo, hi);
    float height = hi[1] - lo[1], reach = 0.0f;
    for (size_t k = 0; k < m->vertex_count; k++) {
        const float *p = m->vertices[k].pos;
        reach = fmaxf(reach, sqrtf(p[0] * p[0] + p[2] * p[2]));
    }
    for (size_t k = 0; k < m->vertex_count; k++) {
        const float *p = m->vertices[k].pos;
        float t = height > 0.0f ? (p[1] - lo[1]) / height : 0.0f;
        /* The seed's rule: 1 at the root, upper_weight at the top. The
         * distance term adds pull by horizontal reach, so long low branches
         * of an oak move too; it fades in above the root (which stays at 1)
         * and out toward the top (which stays at upper_weight). */
        float r = reach > 0.0f ? sqrtf(p[0] * p[0] + p[2] * p[2]) / reach : 0.0f;
        float rise = fminf(t / 0.15f, 1.0f);
        float pull = t + distance_weight * (1.0f - t) * r * rise * rise * (3.0f - 2.0f * rise);
        m->vertices[k].weight = 1.0f - (1.0f - upper_weight) * fminf(pull, 1.0f);
    }
}
