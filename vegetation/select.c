#include "veg_internal.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

/* Each frame: cells out of the frustum or past the canopy distance are
 * skipped whole; a cell that lies whole inside the frustum and whose
 * plants, whatever their size, all fall inside one band is taken at that
 * level without testing each plant; in the others every plant is tested
 * as a sphere and given a level from its height on screen in pixels, so a
 * shrub drops to its impostor sooner than a pine and a larger viewport or
 * a narrower field of view moves every switch outward. Picks are sorted
 * into (species, variant, level) runs with a counting sort, so the
 * renderer issues one instanced draw per run. In the last stretch of a
 * band a plant is listed twice: at its level with a positive fade (it
 * dissolves) and at the next with a negative one (it appears), which the
 * renderer turns into a dithered crossfade; in the canopy band the
 * impostor dissolves into the ground's canopy layer. */

void veg_lod_policy_defaults(veg_lod_policy *p)
{
    if (p->lod0_px == 0.0f) p->lod0_px = 250.0f;
    if (p->lod1_px == 0.0f) p->lod1_px = 165.0f;
    if (p->impostor_max_px == 0.0f) p->impostor_max_px = 165.0f;
    if (p->canopy_px == 0.0f) p->canopy_px = 8.0f;
    if (p->min_px == 0.0f) p->min_px = 3.0f;
    if (p->fade_share == 0.0f) p->fade_share = 0.15f;
    if (p->ground_m == 0.0f) p->ground_m = 70.0f;
}

void veg_selection_free(veg_selection *sel)
{
    if (!sel) return;
    sy_free(sel->items);
    sy_free(sel->picks);
    sy_free(sel->order);
    sy_free(sel->first);
    sy_free(sel->n);
    memset(sel, 0, sizeof *sel);
}

static int _sphere_visible(const veg_view *v, const float c[3], float r)
{
    for (int p = 0; p < 6; p++) {
        const float *pl = v->planes[p];
        if (pl[0] * c[0] + pl[1] * c[1] + pl[2] * c[2] + pl[3] < -r) return 0;
    }
    return 1;
}

typedef struct {
    uint32_t bucket;
    veg_draw d;
} _pick;

static float _px_per_m(const veg_view *v) { return v->px_per_m > 0 ? v->px_per_m : 772.0f; }

/* Metres per metre of plant height at which a plant is `px` pixels tall. */
static float _reach(const veg_view *v, float px)
{
    return _px_per_m(v) * (v->lod_scale > 0 ? v->lod_scale : 1.0f) / px;
}

/* Where LOD1 gives way to the impostor, per metre of height: lod_scale
 * moves it, but never nearer than where the impostor is impostor_max_px
 * tall, past which its texels show. */
static float _impostor_reach(const veg_view *v, const veg_lod_policy *p)
{
    return fmaxf(_reach(v, p->lod1_px), _px_per_m(v) / p->impostor_max_px);
}

/* The level and crossfade of a plant `dist` away whose bands end at t0, t1. */
static int _level(float dist, float t0, float t1, float share, float *fade)
{
    *fade = 0.0f;
    if (dist < t0) {
        float start = t0 * (1.0f - share);
        if (dist > start) *fade = (dist - start) / (t0 - start);
        return VEG_LOD0;
    }
    if (dist < t1) {
        float start = t1 * (1.0f - share);
        if (dist > start) *fade = (dist - start) / (t1 - start);
        return VEG_LOD1;
    }
    return VEG_IMPOSTOR;
}

int veg_lod_level(const veg_lod_policy *policy, const veg_view *view, float height, float dist, float *fade)
{
    return _level(dist, height * _reach(view, policy->lod0_px), height * _impostor_reach(view, policy),
                  policy->fade_share, fade);
}

float veg_ground_reach(const veg_lod_policy *policy, const veg_view *view)
{
    return policy->ground_m * _reach(view, 772.0f);
}

void veg_canopy_band(const veg_lod_policy *policy, const veg_view *view, float tallest, float *start, float *end)
{
    *start = *end = INFINITY;
    if (policy->all_lod0 || policy->canopy_px <= 0.0f || !(tallest > 0.0f)) return;
    *end = tallest * _reach(view, policy->canopy_px);
    *start = *end * (1.0f - policy->fade_share);
}

float veg_store_tallest(const veg_store *store, const veg_species *const *species)
{
    float tallest = 0.0f;
    for (int s = 0; store && s < veg_store_species_count(store); s++)
        tallest = fmaxf(tallest, species[s]->height * fmaxf(veg_store_species_info(store, s)->scale_max, 1.0f));
    return tallest;
}

static void _add(_pick **picks, size_t *np, size_t *cap, int *nomem, uint32_t bucket, const veg_draw *d)
{
    if (*nomem) return;
    if (!sy_grow((void **)picks, cap, *np + 1, sizeof **picks)) {
        *nomem = 1;
        return;
    }
    (*picks)[*np].bucket = bucket;
    (*picks)[(*np)++].d = *d;
}

/* The draw list of a plant. Stored variants come from the 16 the store
 * keeps; a species with fewer shapes folds them onto its own. */
static int _variant(const veg_species *sp, int variant)
{
    int nv = sp->variant_count < 1 ? 1 : (sp->variant_count > VEG_MAX_VARIANTS ? VEG_MAX_VARIANTS : sp->variant_count);
    return (int)((unsigned)variant % (unsigned)nv); /* a caller's negative variant still lands on a shape */
}

static uint32_t _bucket(const veg_species *sp, int species, int variant, int lod)
{
    return (uint32_t)(((size_t)species * VEG_MAX_VARIANTS + (size_t)_variant(sp, variant)) * VEG_LODS + (size_t)lod);
}

/* The one level every plant of a cell takes, or -1 when they may differ or
 * fade: sizes on screen from the shortest plant at the far corner to the
 * tallest at the near one, kept 1% clear of every switch so rounding can
 * not put a plant on the other side. */
static int _cell_level(const veg_lod_policy *p, const veg_view *v, float h_lo, float h_hi, float d_min, float d_max,
                       float canopy_start)
{
    float share = 1.0f - p->fade_share;
    if (d_min <= 0.0f || d_max >= 0.99f * fminf(canopy_start, h_lo * _reach(v, p->min_px) * share)) return -1;
    float r0 = _reach(v, p->lod0_px), r1 = _impostor_reach(v, p);
    float near0 = h_lo * r0 * share, far0 = h_hi * r0, near1 = h_lo * r1 * share, far1 = h_hi * r1;
    if (d_max < 0.99f * near0) return VEG_LOD0;
    if (d_min > 1.01f * far0 && d_max < 0.99f * near1) return VEG_LOD1;
    if (d_min > 1.01f * far1) return VEG_IMPOSTOR;
    return -1;
}

sy_status veg_select(const veg_store *store, const veg_species *const *species, int species_count,
                     const veg_view *view, const veg_lod_policy *policy_in, const veg_instance *ground,
                     size_t ground_count, veg_group_fn group_of, void *group_user, veg_selection *out, sy_error *err)
{
    if (species_count < 1 || (store && veg_store_species_count(store) > species_count))
        return sy_fail(err, SY_ERR_INPUT, "plant selection: %d species for a store of %d", species_count,
                       store ? veg_store_species_count(store) : 0);
    veg_lod_policy policy = policy_in ? *policy_in : (veg_lod_policy){0};
    if (policy.all_lod0) policy.lod0_px = 1e-30f, policy.min_px = 1e-30f; /* and no canopy: veg_canopy_band */
    veg_lod_policy_defaults(&policy);
    float max_d = view->max_distance > 0 ? view->max_distance : INFINITY;
    size_t buckets = (size_t)species_count * VEG_MAX_VARIANTS * VEG_LODS;
    if (out->species_count != species_count) {
        sy_free(out->first);
        sy_free(out->n);
        out->first = sy_calloc(buckets + 1, sizeof *out->first);
        out->n = sy_calloc(buckets, sizeof *out->n);
        out->species_count = species_count;
        if (!out->first || !out->n) {
            veg_selection_free(out);
            return sy_fail(err, SY_ERR_RUNTIME, "out of memory for draw lists");
        }
    }
    memset(out->n, 0, buckets * sizeof *out->n);
    out->culled_cells = out->visible_cells = out->considered = out->whole_cells = out->hidden_cells = 0;
    /* A cell's box grows by its largest plant: crowns reach past the cell's
     * edges and tops rise above its highest root. */
    float tallest = veg_store_tallest(store, species), margin = 0.0f, h_lo = INFINITY;
    for (int s = 0; store && s < veg_store_species_count(store); s++) {
        const veg_store_species *info = veg_store_species_info(store, s);
        float big = fmaxf(info->scale_max, 1.0f);
        h_lo = fminf(h_lo, species[s]->height * fminf(info->scale_min, 1.0f));
        margin = fmaxf(margin, fmaxf(species[s]->crown_radius, 0.5f * species[s]->height) * big);
    }
    float canopy_start, canopy_end;
    veg_canopy_band(&policy, view, tallest, &canopy_start, &canopy_end);
    out->canopy_start = canopy_start, out->canopy_end = canopy_end;
    float far_d = fminf(max_d, canopy_end);

    /* The picks array is kept from frame to frame in the selection. */
    _pick *picks = out->picks;
    size_t np = 0, cap = out->picks_cap;
    int nomem = 0;
    const float *eye = view->eye;
    if (store) {
        float cell = veg_store_cell_size(store);
        int cells_x = veg_store_cells_x(store), cells_z = veg_store_cells_z(store);
        /* Only the cells within reach are visited, so a bigger world costs
         * nothing more once its far side lies past the canopy. */
        int cx0 = 0, cx1 = cells_x - 1, cz0 = 0, cz1 = cells_z - 1;
        if (isfinite(far_d)) {
            float r = far_d + margin;
            cx0 = (int)fmaxf(floorf((eye[0] - r) / cell), 0.0f), cx1 = (int)fminf(floorf((eye[0] + r) / cell), (float)(cells_x - 1));
            cz0 = (int)fmaxf(floorf((eye[2] - r) / cell), 0.0f), cz1 = (int)fminf(floorf((eye[2] + r) / cell), (float)(cells_z - 1));
        }
        for (int cz = cz0; cz <= cz1; cz++)
            for (int cx = cx0; cx <= cx1; cx++) {
                size_t first, count;
                veg_store_cell(store, cx, cz, &first, &count);
                if (!count) continue;
                float lo[3], hi[3];
                veg_store_cell_heights(store, cx, cz, &lo[1], &hi[1]);
                lo[0] = (float)cx * cell - margin, hi[0] = (float)(cx + 1) * cell + margin;
                lo[2] = (float)cz * cell - margin, hi[2] = (float)(cz + 1) * cell + margin;
                lo[1] -= margin, hi[1] += tallest;
                float bx = fmaxf(fmaxf(lo[0] - eye[0], 0.0f), eye[0] - hi[0]);
                float bz = fmaxf(fmaxf(lo[2] - eye[2], 0.0f), eye[2] - hi[2]);
                if (bx * bx + bz * bz > far_d * far_d || !sy_box_in_planes((const float(*)[4])view->planes, lo, hi)) {
                    out->culled_cells++;
                    continue;
                }
                if (terrain_horizon_hides(view->horizon, lo, hi)) {
                    out->hidden_cells++;
                    continue;
                }
                out->visible_cells++;
                size_t ci = (size_t)cz * (size_t)cells_x + (size_t)cx;
                int whole = -1;
                if (!policy.per_plant && sy_box_inside_planes((const float(*)[4])view->planes, lo, hi)) {
                    float by = fmaxf(fmaxf(lo[1] - eye[1], 0.0f), eye[1] - hi[1]);
                    float fx = fmaxf(fabsf(lo[0] - eye[0]), fabsf(hi[0] - eye[0]));
                    float fy = fmaxf(fabsf(lo[1] - eye[1]), fabsf(hi[1] - eye[1]));
                    float fz = fmaxf(fabsf(lo[2] - eye[2]), fabsf(hi[2] - eye[2]));
                    float d_max = sqrtf(fx * fx + fy * fy + fz * fz);
                    if (d_max < 0.99f * max_d)
                        whole = _cell_level(&policy, view, h_lo, tallest, sqrtf(bx * bx + by * by + bz * bz), d_max,
                                            canopy_start);
                }
                if (whole >= 0) out->whole_cells++;
                for (size_t k = first; k < first + count; k++) {
                    veg_instance v;
                    veg_store_get_at(store, ci, k, &v);
                    const veg_species *sp = species[v.species];
                    float h = sp->height * v.scale;
                    out->considered++;
                    float fade = 0.0f;
                    int lod = whole;
                    if (lod < 0) {
                        float r = fmaxf(sp->crown_radius * v.scale, 0.5f * h);
                        float c[3] = {v.pos[0], v.pos[1] + 0.5f * h, v.pos[2]};
                        if (!_sphere_visible(view, c, r)) continue;
                        float dx = v.pos[0] - eye[0], dy = c[1] - eye[1], dz = v.pos[2] - eye[2];
                        float dist = sqrtf(dx * dx + dy * dy + dz * dz);
                        /* Past the canopy, or under min_px tall: not drawn,
                         * after a fade across the band's last stretch. */
                        float gone = fminf(canopy_end, h * _reach(view, policy.min_px));
                        if (dist > max_d || dist >= gone) continue;
                        lod = veg_lod_level(&policy, view, h, dist, &fade);
                        float fade_from = gone * (1.0f - policy.fade_share);
                        if (lod == VEG_IMPOSTOR && dist > fade_from) fade = (dist - fade_from) / (gone - fade_from);
                    }
                    veg_draw d = {{v.pos[0], v.pos[1], v.pos[2]}, v.scale, v.yaw_deg * 0.017453293f, {v.tilt[0], v.tilt[1]},
                                  v.color, v.phase, group_of ? (float)group_of(v.pos[0], v.pos[2], v.species, group_user) : 0.0f,
                                  fade, 0.0f};
                    uint32_t b = _bucket(sp, v.species, v.variant, lod);
                    _add(&picks, &np, &cap, &nomem, b, &d);
                    /* Fading out: the next level fades in at the same spot. */
                    if (fade > 0.0f && lod < VEG_IMPOSTOR) {
                        d.fade = -fade;
                        _add(&picks, &np, &cap, &nomem, b + 1, &d);
                    }
                }
            }
    }
    /* Ground cover: full detail near, thinner LOD1 farther, none beyond. */
    for (size_t k = 0; k < ground_count; k++) {
        const veg_instance *v = &ground[k];
        if (v->species < 0 || v->species >= species_count) {
            out->picks = picks, out->picks_cap = cap, out->count = 0;
            return sy_fail(err, SY_ERR_INPUT, "plant selection: ground plant %zu has species %d of %d", k, v->species,
                           species_count);
        }
        const veg_species *sp = species[v->species];
        float h = sp->height * v->scale;
        float c[3] = {v->pos[0], v->pos[1] + 0.5f * h, v->pos[2]};
        if (!_sphere_visible(view, c, fmaxf(h, sp->crown_radius * v->scale))) continue;
        float dx = v->pos[0] - eye[0], dy = c[1] - eye[1], dz = v->pos[2] - eye[2];
        float dist = sqrtf(dx * dx + dy * dy + dz * dz), reach = veg_ground_reach(&policy, view);
        if (dist > reach) continue;
        float fade = 0.0f;
        int lod = _level(dist, 0.4f * reach, reach, policy.fade_share * 2.0f, &fade);
        if (lod == VEG_IMPOSTOR) continue;
        /* The reference keeps LOD0 throughout but dissolves at the reach as
         * the levels do, so the two differ only in the levels. So does a
         * clump whose LOD1 is no reduction (the built-in grass, 6
         * triangles): lit per vertex at both levels, it looks the same at
         * either, and a crossfade would only draw it twice. */
        const veg_mesh *lods = sp->lod[_variant(sp, v->variant)];
        int one_level = policy.all_lod0 || lods[1].index_count >= lods[0].index_count;
        if (one_level) {
            if (lod == VEG_LOD0) fade = 0.0f;
            lod = VEG_LOD0;
        }
        veg_draw d = {{v->pos[0], v->pos[1], v->pos[2]}, v->scale, v->yaw_deg * 0.017453293f, {v->tilt[0], v->tilt[1]},
                      v->color, v->phase, group_of ? (float)group_of(v->pos[0], v->pos[2], v->species, group_user) : 0.0f,
                      fade, 0.0f};
        uint32_t b = _bucket(sp, v->species, v->variant, lod);
        _add(&picks, &np, &cap, &nomem, b, &d);
        if (fade > 0.0f && lod == VEG_LOD0 && !one_level) {
            d.fade = -fade;
            _add(&picks, &np, &cap, &nomem, b + 1, &d);
        }
    }
    out->picks = picks;
    out->picks_cap = cap;
    if (nomem) return sy_fail(err, SY_ERR_RUNTIME, "out of memory selecting plants");
    if (!sy_grow((void **)&out->items, &out->capacity, np, sizeof *out->items))
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory for draw lists");
    /* Near to far: a radix sort of the picks by their distance in 16 bits,
     * two passes of 8 into an order (the second half of the scratch), then
     * the stable counting sort below keeps that order inside each run. */
    if (!sy_grow((void **)&out->order, &out->order_cap, 2 * np + 1, sizeof *out->order))
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory for draw lists");
    uint32_t *order = out->order, *tmp = out->order + np;
    float far = 0.0f;
    for (size_t k = 0; k < np; k++) {
        const float *p = picks[k].d.pos;
        float d2 = (p[0] - eye[0]) * (p[0] - eye[0]) + (p[1] - eye[1]) * (p[1] - eye[1]) + (p[2] - eye[2]) * (p[2] - eye[2]);
        picks[k].d.dist = sqrtf(d2);
        far = fmaxf(far, picks[k].d.dist);
        order[k] = (uint32_t)k;
    }
    float q = far > 0.0f ? 65535.0f / far : 0.0f;
    for (int pass = 0; pass < 2; pass++) {
        size_t count[257] = {0};
        for (size_t k = 0; k < np; k++) count[((uint32_t)(picks[order[k]].d.dist * q) >> (8 * pass) & 255u) + 1]++;
        for (int c = 0; c < 256; c++) count[c + 1] += count[c];
        for (size_t k = 0; k < np; k++) tmp[count[(uint32_t)(picks[order[k]].d.dist * q) >> (8 * pass) & 255u]++] = order[k];
        uint32_t *t = order;
        order = tmp, tmp = t;
    }
    /* A counting sort into the runs: count, prefix sums, then place, with
     * n counting up again as each run fills. */
    for (size_t k = 0; k < np; k++) out->n[picks[k].bucket]++;
    out->first[0] = 0;
    for (size_t b = 0; b < buckets; b++) out->first[b + 1] = out->first[b] + out->n[b], out->n[b] = 0;
    for (size_t k = 0; k < np; k++) {
        const _pick *pk = &picks[order[k]];
        size_t b = pk->bucket;
        out->items[out->first[b] + out->n[b]++] = pk->d;
    }
    out->count = np;
    return SY_OK;
}

/* ---- ground cover around the camera -------------------------------------------------- */

typedef struct {
    int cx, cz, species;
    veg_instance *items;
    size_t n;
    uint64_t used; /* frame it was last gathered */
} _gcell;

struct veg_ground_cache {
    veg_place_desc desc;
    const veg_store *stored;
    float cell;
    _gcell *cells;
    size_t ncells, capcells;
    veg_instance *out;
    size_t nout, capout;
    uint64_t frame;
    uint64_t revision; /* of the stored plants the cells were made around */
};

sy_status veg_ground_cache_create(const veg_place_desc *desc, const veg_store *stored, float cell_m,
                                  veg_ground_cache **out, sy_error *err)
{
    *out = NULL;
    veg_ground_cache *c = sy_calloc(1, sizeof *c);
    if (!c) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    c->desc = *desc;
    c->stored = stored;
    c->revision = stored ? veg_store_revision(stored) : 0;
    c->cell = cell_m > 0 ? cell_m : 32.0f;
    *out = c;
    return SY_OK;
}

void veg_ground_cache_destroy(veg_ground_cache *c)
{
    if (!c) return;
    for (size_t k = 0; k < c->ncells; k++) sy_free(c->cells[k].items);
    sy_free(c->cells);
    sy_free(c->out);
    sy_free(c);
}

static int _cell_of(float v, float cell, float last) { return (int)fminf(fmaxf(floorf(v / cell), 0.0f), last); }

sy_status veg_ground_cache_gather(veg_ground_cache *c, float x, float z, float radius, const veg_instance **out,
                                  size_t *count, sy_error *err)
{
    c->frame++;
    c->nout = 0;
    *count = 0;
    *out = c->out;
    sy_status st = SY_OK;
    /* Trees felled or planted since: the cells around them are made again. */
    if (c->stored && veg_store_revision(c->stored) != c->revision) {
        for (size_t k = 0; k < c->ncells; k++) sy_free(c->cells[k].items);
        c->ncells = 0;
        c->revision = veg_store_revision(c->stored);
    }
    if (!(isfinite(x) && isfinite(z) && radius >= 0.0f && isfinite(radius)))
        return sy_fail(err, SY_ERR_INPUT, "ground cover: point %g,%g and radius %g must be finite, radius >= 0",
                       (double)x, (double)z, (double)radius);
    /* Only the cells of the terrain, whatever the eye and the reach. */
    const terrain_heightfield *hf = c->desc.terrain;
    float last_x = ceilf(hf->size_x / c->cell) - 1.0f, last_z = ceilf(hf->size_z / c->cell) - 1.0f;
    int c0 = _cell_of(x - radius, c->cell, last_x), c1 = _cell_of(x + radius, c->cell, last_x);
    int r0 = _cell_of(z - radius, c->cell, last_z), r1 = _cell_of(z + radius, c->cell, last_z);
    for (int s = 0; s < c->desc.species_count; s++) {
        if (c->desc.species[s]->kind != VEG_GROUND_COVER) continue;
        for (int cz = r0; cz <= r1; cz++)
            for (int cx = c0; cx <= c1; cx++) {
                /* The nearest point of the cell within reach? */
                float nx = fmaxf((float)cx * c->cell, fminf(x, (float)(cx + 1) * c->cell));
                float nz = fmaxf((float)cz * c->cell, fminf(z, (float)(cz + 1) * c->cell));
                if ((nx - x) * (nx - x) + (nz - z) * (nz - z) > radius * radius) continue;
                _gcell *g = NULL;
                for (size_t k = 0; k < c->ncells && !g; k++)
                    if (c->cells[k].cx == cx && c->cells[k].cz == cz && c->cells[k].species == s) g = &c->cells[k];
                if (!g) {
                    size_t bound = veg_ground_bound(&c->desc, s, c->cell), n = 0;
                    veg_instance *items = NULL;
                    sy_status made;
                    if (!sy_grow((void **)&c->cells, &c->capcells, c->ncells + 1, sizeof *c->cells) ||
                        !(items = sy_malloc((bound ? bound : 1) * sizeof *items)))
                        made = sy_fail(err, SY_ERR_RUNTIME, "ground cover: out of memory for cell %d,%d", cx, cz);
                    else
                        made = veg_ground_cell(&c->desc, s, c->stored, c->cell, cx, cz, items, bound, &n, err);
                    if (made) {
                        sy_free(items);
                        st = st ? st : made;
                        continue;
                    }
                    g = &c->cells[c->ncells++];
                    *g = (_gcell){cx, cz, s, items, n, 0};
                }
                g->used = c->frame;
                if (!g->n) continue;
                if (!sy_grow((void **)&c->out, &c->capout, c->nout + g->n, sizeof *c->out)) {
                    st = st ? st : sy_fail(err, SY_ERR_RUNTIME, "ground cover: out of memory for %zu clumps", c->nout + g->n);
                    continue;
                }
                memcpy(c->out + c->nout, g->items, g->n * sizeof *g->items);
                c->nout += g->n;
            }
    }
    /* Cells left out of reach for a few frames are dropped; made again
     * later they come out the same. */
    for (size_t k = 0; k < c->ncells;) {
        if (c->frame - c->cells[k].used > 30) {
            sy_free(c->cells[k].items);
            c->cells[k] = c->cells[--c->ncells];
        } else {
            k++;
        }
    }
    *out = c->out;
    *count = c->nout;
    return st;
}

/* ---- gameplay queries ------------------------------------------------------- */

/* The cells a rectangle touches, clamped to the store; 0 when it misses. */
static int _cell_span(const veg_store *s, float x0, float z0, float x1, float z1, int span[4])
{
    if (!(x0 <= x1 && z0 <= z1) || !veg_store_count(s)) return 0;
    float cell = veg_store_cell_size(s);
    int nx = veg_store_cells_x(s), nz = veg_store_cells_z(s);
    span[0] = _cell_of(x0, cell, (float)(nx - 1));
    span[1] = _cell_of(z0, cell, (float)(nz - 1));
    span[2] = _cell_of(x1, cell, (float)(nx - 1));
    span[3] = _cell_of(z1, cell, (float)(nz - 1));
    return 1;
}

size_t veg_store_query_box(const veg_store *s, float x0, float z0, float x1, float z1, size_t *out, size_t cap)
{
    int span[4];
    if (!_cell_span(s, x0, z0, x1, z1, span)) return 0;
    size_t found = 0;
    for (int cz = span[1]; cz <= span[3]; cz++)
        for (int cx = span[0]; cx <= span[2]; cx++) {
            size_t first, count;
            veg_store_cell(s, cx, cz, &first, &count);
            for (size_t k = first; k < first + count; k++) {
                veg_instance v;
                veg_store_get(s, k, &v);
                if (v.pos[0] < x0 || v.pos[0] > x1 || v.pos[2] < z0 || v.pos[2] > z1) continue;
                if (out && found < cap) out[found] = k;
                found++;
            }
        }
    return found;
}

size_t veg_store_nearest(const veg_store *s, float x, float z, float radius, int species)
{
    int span[4];
    if (!(radius >= 0.0f) || !_cell_span(s, x - radius, z - radius, x + radius, z + radius, span)) return SIZE_MAX;
    size_t best = SIZE_MAX;
    float best_d2 = radius * radius;
    for (int cz = span[1]; cz <= span[3]; cz++)
        for (int cx = span[0]; cx <= span[2]; cx++) {
            size_t first, count;
            veg_store_cell(s, cx, cz, &first, &count);
            for (size_t k = first; k < first + count; k++) {
                veg_instance v;
                veg_store_get(s, k, &v);
                float dx = v.pos[0] - x, dz = v.pos[2] - z, d2 = dx * dx + dz * dz;
                if ((species < 0 || v.species == species) && d2 <= best_d2) best = k, best_d2 = d2;
            }
        }
    return best;
}
