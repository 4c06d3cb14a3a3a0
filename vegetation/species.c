#include "veg_internal.h"

#include <math.h>
#include <string.h>

#include <meshoptimizer.h>

veg_species_desc veg_species_desc_defaults(const veg_species_desc *desc)
{
    veg_species_desc d = desc ? *desc : (veg_species_desc){0};
    if (!d.name) d.name = "plant";
    if (!d.model) d.model = "builtin:broadleaf";
    veg_builtin_defaults(&d);
    int builtin = strncmp(d.model, "builtin:", 8) == 0;
    if (d.variants == 0) d.variants = builtin ? 4 : 1;
    if (!builtin) d.variants = 1;
    if (d.upper_weight == 0.0f) d.upper_weight = 0.90f;
    if (d.lod1_ratio == 0.0f) d.lod1_ratio = 1.0f;
    if (d.lod1_silhouette == 0.0f) d.lod1_silhouette = 0.85f;
    if (d.scale == 0.0f) d.scale = 1.0f;
    if (d.length == 0.0f) d.length = 300.0f;
    if (d.damping == 0.0f) d.damping = 0.985f;
    if (d.flutter == 0.0f) d.flutter = 0.5f;
    return d;
}

static sy_status _check(const veg_species_desc *d, sy_error *err)
{
    char section[128];
    snprintf(section, sizeof section, "species.%s", d->name ? d->name : "");
#define _RANGE(field, lo, hi)                                                                             \
    if (!(d->field >= (lo) && d->field <= (hi)))                                                          \
        return sy_fail_key(err, SY_ERR_INPUT, section, #field, " = %g: must be %g..%g", (double)d->field, \
                           (double)(lo), (double)(hi));
    _RANGE(upper_weight, 0.0f, 1.0f)
    _RANGE(distance_weight, 0.0f, 1.0f)
    _RANGE(flutter, 0.0f, 1.0f)
    _RANGE(lod1_ratio, 0.01f, 1.0f)
    _RANGE(lod1_silhouette, 0.0f, 1.0f)
    _RANGE(scale, 1e-6f, 1e6f)
    _RANGE(length, 1.0f, 100000.0f)
    _RANGE(damping, 1e-6f, 1.0f)
#undef _RANGE
    if (d->variants < 1 || d->variants > VEG_MAX_VARIANTS)
        return sy_fail_key(err, SY_ERR_INPUT, section, "variants", " = %d: must be 1..%d", d->variants, VEG_MAX_VARIANTS);
    if (d->up_axis < 0 || d->up_axis > 2) return sy_fail_key(err, SY_ERR_INPUT, section, "up_axis", ": must be auto, y or z");
    return SY_OK;
}

void veg_species_destroy(veg_species *s)
{
    if (!s) return;
    for (int v = 0; v < VEG_MAX_VARIANTS; v++) {
        veg_mesh_free(&s->lod[v][0]);
        veg_mesh_free(&s->lod[v][1]);
    }
    for (int m = 0; m < s->material_count; m++) veg_material_free(&s->materials[m]);
    sy_free(s->materials);
    sy_free(s);
}

/* Flutter scaled by the species' setting; the seed rule's weights. */
static void _finish_weights(veg_species *s, const veg_species_desc *d, int weights_set)
{
    for (int v = 0; v < s->variant_count; v++) {
        veg_mesh *m = &s->lod[v][0];
        if (!weights_set) veg_weights_by_height(m, d->upper_weight, d->distance_weight);
        for (size_t k = 0; k < m->vertex_count; k++) m->vertices[k].flutter *= d->flutter;
    }
}

/* An imported model tells nothing of its trunk: take the horizontal spread
 * of its lowest few percent as the footprint. */
static void _measure(veg_species *s, int measure_trunk)
{
    for (int a = 0; a < 3; a++) s->bounds_min[a] = INFINITY, s->bounds_max[a] = -INFINITY;
    float reach = 0.0f, trunk = 0.0f;
    for (int v = 0; v < s->variant_count; v++) {
        float lo[3], hi[3];
        const veg_mesh *m = &s->lod[v][0];
        veg_mesh_bounds(m, lo, hi);
        for (int a = 0; a < 3; a++) s->bounds_min[a] = fminf(s->bounds_min[a], lo[a]), s->bounds_max[a] = fmaxf(s->bounds_max[a], hi[a]);
        for (size_t k = 0; k < m->vertex_count; k++) {
            const float *p = m->vertices[k].pos;
            float r = sqrtf(p[0] * p[0] + p[2] * p[2]);
            reach = fmaxf(reach, r);
            if (p[1] < lo[1] + 0.03f * (hi[1] - lo[1])) trunk = fmaxf(trunk, r);
        }
    }
    s->height = s->bounds_max[1];
    if (measure_trunk) {
        s->crown_radius = reach;
        s->trunk_radius = trunk;
    }
}

/* LOD1 by its error: the cheapest of a ladder of reductions (each about
 * 1.4 times the last) whose outline agrees with LOD0's to the species'
 * bound, found by bisection (more triangles agree better), at most
 * lod1_ratio; where none does, lod1_ratio itself. */
#define _LOD1_MIN_SAVING 64

static const float _ladder[] = {0.05f, 0.07f, 0.1f, 0.14f, 0.2f, 0.28f, 0.4f, 0.56f, 0.8f};
enum { _LOD1_COPY = -1, _LOD1_CAP = -2 }; /* LOD0 itself; lod1_ratio of it */

#ifndef VEG_LOD1_ID
#define VEG_LOD1_ID "unversioned"
#endif

/* What a variant's search chose, kept in the cache by everything it reads:
 * the search's code and meshoptimizer's version, the variant's LOD0 and
 * the species' materials (mhash), the bounds and the seed. */
typedef struct {
    int32_t choice; /* a _ladder index, _LOD1_COPY or _LOD1_CAP */
    float agree;
} _lod1_kept;

static uint64_t _lod1_key(const veg_mesh *lod0, uint64_t mhash, const veg_species_desc *d, uint64_t seed)
{
    uint64_t k = sy_hash_bytes(mhash, VEG_LOD1_ID, strlen(VEG_LOD1_ID));
    const int32_t version = MESHOPTIMIZER_VERSION;
    const float bounds[2] = {d->lod1_ratio, d->lod1_silhouette};
    k = sy_hash_bytes(k, &version, sizeof version);
    k = sy_hash_bytes(k, bounds, sizeof bounds);
    k = sy_hash_bytes(k, &seed, sizeof seed);
    return sy_hash64(veg_mesh_hash(lod0, k));
}

/* The LOD1 a choice stands for. */
static sy_status _lod1_build(const veg_species *s, int v, const veg_species_desc *d, int choice, uint64_t seed,
                             veg_mesh *out, sy_error *err)
{
    const veg_mesh *lod0 = &s->lod[v][0];
    if (choice == _LOD1_COPY) return veg_mesh_copy(lod0, out, err);
    return veg_lod_reduce(lod0, s->materials, choice == _LOD1_CAP ? d->lod1_ratio : _ladder[choice], seed, out, err);
}

/* Variant v's LOD1 by that search, or by the choice the cache kept for
 * the same inputs. */
static sy_status _lod1(veg_species *s, int v, const veg_species_desc *d, uint64_t mhash, float *agree, sy_error *err)
{
    const veg_mesh *lod0 = &s->lod[v][0];
    uint64_t seed = d->seed + (uint64_t)v;
    size_t lo = 0, hi = 0;
    while (hi < sizeof _ladder / sizeof _ladder[0] && _ladder[hi] < d->lod1_ratio) hi++;
    int search = d->lod1_silhouette < 1.0f && hi > 0;
    uint64_t key = search && d->cache_dir ? _lod1_key(lod0, mhash, d, seed) : 0;
    _lod1_kept *kept = NULL;
    if (search && sy_cache_read(d->cache_dir, "lod1", key, sizeof *kept, (void **)&kept)) {
        _lod1_kept k = *kept;
        sy_free(kept);
        kept = NULL;
        if ((k.choice == _LOD1_COPY || k.choice == _LOD1_CAP || (k.choice >= 0 && (size_t)k.choice < hi)) &&
            k.agree >= 0.0f && k.agree <= 1.0f) {
            *agree = k.agree;
            return _lod1_build(s, v, d, k.choice, seed, &s->lod[v][1], err);
        }
    }
    sy_free(kept);
    unsigned char *full = NULL, *cur = NULL;
    if (search) {
        full = sy_malloc(2 * VEG_OUTLINE_BYTES);
        if (!full) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
        cur = full + VEG_OUTLINE_BYTES;
        veg_outline(lod0, lod0, s->materials, full);
    }
    veg_mesh best = {0};
    float best_agree = 0.0f;
    int choice = _LOD1_CAP;
    sy_status st = SY_OK;
    while (full && lo < hi && !st) { /* _ladder[hi], or the cap, is known to pass or be the last resort */
        size_t mid = (lo + hi) / 2;
        veg_mesh m;
        st = veg_lod_reduce(lod0, s->materials, _ladder[mid], seed, &m, err);
        if (st) break;
        veg_outline(lod0, &m, s->materials, cur);
        float a = veg_outline_agreement(full, cur);
        if (a >= d->lod1_silhouette) {
            veg_mesh_free(&best);
            best = m;
            best_agree = a;
            choice = (int)mid;
            hi = mid;
        } else {
            veg_mesh_free(&m);
            lo = mid + 1;
        }
    }
    /* A level that saves a few dozen triangles is not worth what it loses
     * (a low-poly model's whole trunk): without a cap, such a plant's LOD1
     * is LOD0, as it is where no reduction keeps the outline. */
    size_t n0 = veg_mesh_triangles(lod0);
    if (!st && full && d->lod1_ratio >= 1.0f &&
        (!best.vertices || veg_mesh_triangles(&best) + _LOD1_MIN_SAVING > n0)) {
        veg_mesh_free(&best);
        choice = _LOD1_COPY;
        st = _lod1_build(s, v, d, choice, seed, &s->lod[v][1], err);
        *agree = 1.0f;
    } else if (!st && best.vertices) {
        s->lod[v][1] = best;
        *agree = best_agree;
    } else if (!st) {
        st = _lod1_build(s, v, d, _LOD1_CAP, seed, &s->lod[v][1], err);
        if (!st && full) veg_outline(lod0, &s->lod[v][1], s->materials, cur);
        *agree = st ? 0.0f : full ? veg_outline_agreement(full, cur) : veg_silhouette_agreement(lod0, &s->lod[v][1], s->materials);
    } else {
        veg_mesh_free(&best);
    }
    if (!st && search) sy_cache_write(d->cache_dir, "lod1", key, &(_lod1_kept){choice, *agree}, sizeof(_lod1_kept));
    sy_free(full);
    return st;
}

typedef struct {
    veg_species *s;
    const veg_species_desc *d;
    uint64_t mhash;
    sy_status st[VEG_MAX_VARIANTS];
    sy_error err[VEG_MAX_VARIANTS];
    float agree[VEG_MAX_VARIANTS];
} _lod1_job;

static void _lod1_range(size_t begin, size_t end, int thread, void *user)
{
    (void)thread;
    _lod1_job *j = user;
    for (size_t v = begin; v < end; v++) {
        j->err[v] = (sy_error){0};
        j->agree[v] = 0.0f;
        j->st[v] = _lod1(j->s, (int)v, j->d, j->mhash, &j->agree[v], &j->err[v]);
    }
}

sy_status veg_species_create(const veg_species_desc *desc, veg_species **out, sy_error *err)
{
    *out = NULL;
    veg_species_desc d = veg_species_desc_defaults(desc);
    sy_status st = _check(&d, err);
    if (st) return st;
    veg_species *s = sy_calloc(1, sizeof *s);
    if (!s) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    snprintf(s->name, sizeof s->name, "%s", d.name);
    s->upper_weight = d.upper_weight;
    s->lod1_ratio = d.lod1_ratio;
    s->length = d.length;
    s->damping = d.damping;
    s->impostor_elevations[0] = 0.0f;
    s->impostor_elevations[1] = 40.0f;
    int weights_set = 0, builtin = strncmp(d.model, "builtin:", 8) == 0;
    if (builtin) {
        if (d.texture_count)
            st = sy_fail(err, SY_ERR_INPUT, "species.%s: texture.* keys apply to model files, not %s", d.name, d.model);
        else
            st = veg_builtin_create(&d, s, err);
    } else {
        s->kind = VEG_TREE;
        s->variant_count = 1;
        st = veg_import(&d, &s->lod[0][0], &s->materials, &s->material_count, &weights_set, err);
    }
    if (st) {
        veg_species_destroy(s);
        return st;
    }
    _finish_weights(s, &d, weights_set);
    /* The variants' searches on all cores: each reads its own LOD0 and the
     * shared materials, and writes its own LOD1. The first error in
     * variant order is the one told. */
    _lod1_job job = {.s = s, .d = &d, .mhash = d.cache_dir ? veg_materials_hash(s->materials, s->material_count, SY_FNV_START) : 0};
    sy_parallel_for((size_t)s->variant_count, 1, 0, _lod1_range, &job);
    s->lod1_silhouette = 1.0f;
    for (int v = 0; v < s->variant_count && st == SY_OK; v++) {
        st = job.st[v];
        if (st) *err = job.err[v];
        s->lod1_silhouette = fminf(s->lod1_silhouette, job.agree[v]);
    }
    if (st) {
        veg_species_destroy(s);
        return st;
    }
    _measure(s, !builtin);
    /* A plant, not a landscape: catches models in the wrong units. */
    if (!(s->height >= 0.01f && s->height <= 500.0f && s->crown_radius <= 500.0f && s->bounds_min[1] >= -500.0f)) {
        st = sy_fail(err, SY_ERR_INPUT,
                     "species.%s: the model stands %.3g m tall and reaches %.3g m from its trunk; a plant must be "
                     "0.01..500 m (set species.%s.scale)",
                     d.name, (double)s->height, (double)s->crown_radius, d.name);
        veg_species_destroy(s);
        return st;
    }
    *out = s;
    return SY_OK;
}
