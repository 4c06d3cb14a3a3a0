#include "wind/wind.h"

#include <math.h>
#include <string.h>

/* The field keeps the generator's recent history in a ring. Gust fronts
 * travel along the prevailing wind (the middle of the direction arc): a
 * cell sees the generator as it was (distance from the upwind edge) /
 * front speed ago. Delays are fixed per cell, so time at a cell never runs
 * backwards however the gust directions swing. On top of that, each cell
 * scales its speed by its terrain exposure (computed once) and by slow
 * noise that drifts with the fronts. */

#define _NOISE_N 64

struct wind_field {
    wind_gust gust;
    wind_field_desc desc; /* defaults filled; heights and species not kept */
    wind_pendulum_mode mode;
    int cells_x, cells_z;
    size_t ncells;
    float cell_w, cell_h; /* actual cell size, so cells tile the terrain exactly */
    float size_x, size_z;
    float prevailing[2];  /* unit direction fronts travel in */
    float front_speed, noise_scale, noise_amount;
    /* generator history */
    size_t hist_len, hist_mask;
    float *h_speed, *h_dx, *h_dz;
    unsigned char *h_phase;
    /* per cell */
    uint32_t *delay;
    float *exposure, *gain, *cx, *cz;
    float *speed, *dir_x, *dir_z;
    unsigned char *phase;
    /* pendulums, species-major: index s * ncells + c */
    int species_count;
    wind_pendulum_params *params;
    float *p0, *p1, *p2, *p3; /* seed: angle, velocity; smooth: lean x, lean z, vel x, vel z */
    /* what the renderer reads, cell-major, made on demand */
    wind_group_state *groups;
    double accum; /* seconds not yet run as ticks */
    float lattice[_NOISE_N * _NOISE_N];
};

static float _lerp(float a, float b, float t) { return a + (b - a) * t; }

/* Bilinear height on the plain heights grid, clamped at the edges. */
static float _height(const wind_field_desc *d, float x, float z)
{
    if (!d->heights) return 0.0f;
    float u = x / d->size_x_m * (float)(d->heights_w - 1), v = z / d->size_z_m * (float)(d->heights_h - 1);
    u = fminf(fmaxf(u, 0.0f), (float)(d->heights_w - 1));
    v = fminf(fmaxf(v, 0.0f), (float)(d->heights_h - 1));
    int i = (int)u, j = (int)v;
    i = i > d->heights_w - 2 ? d->heights_w - 2 : i;
    j = j > d->heights_h - 2 ? d->heights_h - 2 : j;
    float fu = u - (float)i, fv = v - (float)j;
    const float *r0 = d->heights + (size_t)j * (size_t)d->heights_w + (size_t)i, *r1 = r0 + d->heights_w;
    return _lerp(_lerp(r0[0], r0[1], fu), _lerp(r1[0], r1[1], fu), fv);
}

/* Ridges and windward faces get more wind; lee slopes behind higher ground
 * upwind and hollows get less. 1 on open flat ground. */
static float _exposure(const wind_field_desc *d, const float pdir[2], float x, float z)
{
    if (!d->heights || d->exposure <= 0.0f) return 1.0f;
    float h0 = _height(d, x, z), ring = 0.0f;
    for (int k = 0; k < 8; k++) {
        float a = (float)k * 0.785398f;
        ring += _height(d, x + 150.0f * cosf(a), z + 150.0f * sinf(a)) +
                _height(d, x + 60.0f * cosf(a + 0.39f), z + 60.0f * sinf(a + 0.39f));
    }
    float rise = h0 - ring / 16.0f; /* above (ridge) or below (hollow) its surroundings */
    float horizon = 0.0f;          /* steepest rise of the ground upwind */
    for (float t = 30.0f; t <= 300.0f; t += 30.0f)
        horizon = fmaxf(horizon, (_height(d, x - pdir[0] * t, z - pdir[1] * t) - h0) / t);
    float windward = (_height(d, x + pdir[0] * 20.0f, z + pdir[1] * 20.0f) -
                      _height(d, x - pdir[0] * 20.0f, z - pdir[1] * 20.0f)) / 40.0f;
    float e = 0.6f * fminf(fmaxf(rise / 40.0f, -1.0f), 1.0f) + 0.4f * fminf(fmaxf(windward * 2.0f, -1.0f), 1.0f) -
              0.8f * fminf(horizon * 3.0f, 1.0f);
    return fminf(fmaxf(1.0f + d->exposure * e, 0.15f), 2.0f);
}

static float _noise(const wind_field *f, float u, float v)
{
    float fu = floorf(u), fv = floorf(v);
    int i = (int)fu & (_NOISE_N - 1), j = (int)fv & (_NOISE_N - 1);
    int i1 = (i + 1) & (_NOISE_N - 1), j1 = (j + 1) & (_NOISE_N - 1);
    float a = u - fu, b = v - fv;
    a = a * a * (3.0f - 2.0f * a);
    b = b * b * (3.0f - 2.0f * b);
    const float *L = f->lattice;
    return _lerp(_lerp(L[j * _NOISE_N + i], L[j * _NOISE_N + i1], a),
                 _lerp(L[j1 * _NOISE_N + i], L[j1 * _NOISE_N + i1], a), b);
}

void wind_field_destroy(wind_field *f)
{
    if (!f) return;
    void *blocks[] = {f->h_speed, f->h_dx, f->h_dz, f->h_phase, f->delay, f->exposure, f->gain, f->cx, f->cz,
                      f->speed, f->dir_x, f->dir_z, f->phase, f->params, f->p0, f->p1, f->p2, f->p3, f->groups};
    for (size_t k = 0; k < sizeof blocks / sizeof blocks[0]; k++) sy_free(blocks[k]);
    sy_free(f);
}

static sy_status _check(const char *key, float v, float lo, float hi, sy_error *err)
{
    if (!(v >= lo && v <= hi))
        return sy_fail_key(err, SY_ERR_INPUT, "wind", key, " = %g: must be %g..%g", (double)v, (double)lo, (double)hi);
    return SY_OK;
}

/* Rounded up to three significant digits: a bound to quote that passes. */
static double _ceil3(double v)
{
    double m = pow(10.0, floor(log10(v)) - 2.0);
    return ceil(v / m) * m;
}

static void _refresh_groups(wind_field *f);

sy_status wind_field_create(const wind_field_desc *desc, wind_field **out, sy_error *err)
{
    *out = NULL;
    wind_field_desc d = desc ? *desc : (wind_field_desc){0};
    wind_gust gust;
    sy_status st = wind_gust_init(&gust, &d.gust, err);
    if (st) return st;
    d.gust = gust.desc;
    if (d.cell_m == 0.0f) d.cell_m = 32.0f;
    if (d.front_speed_mps == 0.0f) d.front_speed_mps = fmaxf(2.0f, 0.5f * (d.gust.speed_min + d.gust.speed_max));
    if (d.noise_scale_m == 0.0f) d.noise_scale_m = 240.0f;
    if (d.noise_amount == 0.0f) d.noise_amount = 0.25f;
    if (d.exposure == 0.0f) d.exposure = 0.5f;
    d.noise_amount = d.noise_amount < 0.0f ? 0.0f : d.noise_amount;
    d.exposure = d.exposure < 0.0f ? 0.0f : d.exposure;
    if (d.size_x_m == 0.0f) d.size_x_m = 1024.0f;
    if (d.size_z_m == 0.0f) d.size_z_m = 1024.0f;
    if ((st = _check("cell_m", d.cell_m, 1.0f, 10000.0f, err)) ||
        (st = _check("front_speed_mps", d.front_speed_mps, 0.1f, 1000.0f, err)) ||
        (st = _check("noise_scale_m", d.noise_scale_m, 1.0f, 1e6f, err)) ||
        (st = _check("noise_amount", d.noise_amount, 0.0f, 1.0f, err)) ||
        (st = _check("exposure", d.exposure, 0.0f, 1.0f, err)))
        return st;
    if (!(d.size_x_m > 0.0f && d.size_x_m <= 1e7f) || !(d.size_z_m > 0.0f && d.size_z_m <= 1e7f))
        return sy_fail(err, SY_ERR_INPUT, "wind field over %gx%g m: sizes must be 0..1e7", (double)d.size_x_m,
                       (double)d.size_z_m);
    if (d.heights && (d.heights_w < 2 || d.heights_h < 2))
        return sy_fail(err, SY_ERR_INPUT, "wind field: heights grid %dx%d too small", d.heights_w, d.heights_h);
    double cells = ceil((double)d.size_x_m / d.cell_m) * ceil((double)d.size_z_m / d.cell_m);
    int species = d.species_count > 0 ? d.species_count : 1;
    /* At most 2^24 groups: an index then travels exactly as a float. */
    if (cells * species > 16.0 * 1024 * 1024 || species > 1024)
        return sy_fail_key(err, SY_ERR_INPUT, "wind", "cell_m", " = %g: %.0f cells x %d species is too many groups",
                           (double)d.cell_m, cells, species);

    /* Fronts travel along the prevailing direction, the middle of the arc.
     * The history holds the generator for as long as a front takes to cross
     * the terrain, so that time is bounded: the ring stays within 2^23
     * ticks (109 MB) whatever the terrain and speed. */
    float prevailing[2];
    double span = d.gust.dir_max_deg - d.gust.dir_min_deg;
    span = span < 0.0 ? span + 360.0 : span;
    wind_bearing_vector((float)fmod(d.gust.dir_min_deg + 0.5 * span, 360.0), prevailing);
    float corners[4][2] = {{0, 0}, {d.size_x_m, 0}, {0, d.size_z_m}, {d.size_x_m, d.size_z_m}};
    float upwind = INFINITY, downwind = -INFINITY;
    for (int k = 0; k < 4; k++) {
        float s = corners[k][0] * prevailing[0] + corners[k][1] * prevailing[1];
        upwind = fminf(upwind, s);
        downwind = fmaxf(downwind, s);
    }
    double across = (double)(downwind - upwind), cross_s = across / d.front_speed_mps;
    if (cross_s > WIND_FRONT_MAX_CROSS_S)
        return sy_fail_key(err, SY_ERR_INPUT, "wind", "front_speed_mps",
                       " = %g: a gust front takes %.1f h to cross the %.0fx%.0f m terrain "
                       "(terrain.size_x_m, terrain.size_z_m), at most %d h; for this terrain wind.front_speed_mps "
                       "must be at least %.3g",
                       (double)d.front_speed_mps, cross_s / 3600.0, (double)d.size_x_m, (double)d.size_z_m,
                       WIND_FRONT_MAX_CROSS_S / 3600, _ceil3(across / WIND_FRONT_MAX_CROSS_S));

    wind_field *f = sy_calloc(1, sizeof *f);
    if (!f) return sy_fail(err, SY_ERR_RUNTIME, "out of memory for the wind field");
    f->gust = gust;
    f->desc = d;
    f->mode = d.pendulum;
    f->size_x = d.size_x_m;
    f->size_z = d.size_z_m;
    f->cells_x = (int)ceil((double)d.size_x_m / d.cell_m);
    f->cells_z = (int)ceil((double)d.size_z_m / d.cell_m);
    f->ncells = (size_t)f->cells_x * (size_t)f->cells_z;
    f->cell_w = d.size_x_m / (float)f->cells_x;
    f->cell_h = d.size_z_m / (float)f->cells_z;
    f->front_speed = d.front_speed_mps;
    f->noise_scale = d.noise_scale_m;
    f->noise_amount = d.noise_amount;
    f->species_count = species;

    /* Delays from the upwind edge along the prevailing direction. */
    f->prevailing[0] = prevailing[0];
    f->prevailing[1] = prevailing[1];
    size_t max_delay = (size_t)ceil(cross_s * WIND_TICK_HZ) + 1;
    f->hist_len = 64;
    while (f->hist_len <= max_delay + 1) f->hist_len *= 2;
    f->hist_mask = f->hist_len - 1;

    size_t n = f->ncells, g = n * (size_t)species;
    f->h_speed = sy_calloc(f->hist_len, sizeof(float));
    f->h_dx = sy_calloc(f->hist_len, sizeof(float));
    f->h_dz = sy_calloc(f->hist_len, sizeof(float));
    f->h_phase = sy_calloc(f->hist_len, 1);
    f->delay = sy_calloc(n, sizeof(uint32_t));
    f->exposure = sy_calloc(n, sizeof(float));
    f->gain = sy_calloc(n, sizeof(float));
    f->cx = sy_calloc(n, sizeof(float));
    f->cz = sy_calloc(n, sizeof(float));
    f->speed = sy_calloc(n, sizeof(float));
    f->dir_x = sy_calloc(n, sizeof(float));
    f->dir_z = sy_calloc(n, sizeof(float));
    f->phase = sy_calloc(n, 1);
    f->params = sy_calloc((size_t)species, sizeof *f->params);
    f->p0 = sy_calloc(g, sizeof(float));
    f->p1 = sy_calloc(g, sizeof(float));
    f->p2 = sy_calloc(g, sizeof(float));
    f->p3 = sy_calloc(g, sizeof(float));
    f->groups = sy_calloc(g, sizeof(wind_group_state));
    if (!f->h_speed || !f->h_dx || !f->h_dz || !f->h_phase || !f->delay || !f->exposure || !f->gain || !f->cx || !f->cz ||
        !f->speed || !f->dir_x || !f->dir_z || !f->phase || !f->params || !f->p0 || !f->p1 || !f->p2 || !f->p3 ||
        !f->groups) {
        wind_field_destroy(f);
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory for a wind field of %zu groups", g);
    }
    for (int s = 0; s < species; s++) {
        wind_pendulum_params p = wind_pendulum_params_defaults(d.species ? &d.species[s] : NULL);
        char where[32];
        snprintf(where, sizeof where, "wind species %d", s);
        if ((st = wind_pendulum_params_check(&p, where, err))) {
            wind_field_destroy(f);
            return st;
        }
        f->params[s] = p;
    }
    for (size_t k = 0; k < f->hist_len; k++) {
        f->h_speed[k] = gust.speed;
        f->h_dx[k] = gust.dir[0];
        f->h_dz[k] = gust.dir[1];
        f->h_phase[k] = (unsigned char)gust.phase;
    }
    for (int j = 0; j < f->cells_z; j++)
        for (int i = 0; i < f->cells_x; i++) {
            size_t c = (size_t)j * (size_t)f->cells_x + (size_t)i;
            float x = ((float)i + 0.5f) * f->cell_w, z = ((float)j + 0.5f) * f->cell_h;
            f->cx[c] = x;
            f->cz[c] = z;
            float along = x * f->prevailing[0] + z * f->prevailing[1] - upwind;
            f->delay[c] = (uint32_t)lrint((double)along / f->front_speed * WIND_TICK_HZ);
            f->exposure[c] = _exposure(&d, f->prevailing, x, z);
            f->gain[c] = f->exposure[c];
            f->speed[c] = gust.speed * f->exposure[c];
            f->dir_x[c] = gust.dir[0];
            f->dir_z[c] = gust.dir[1];
        }
    sy_rng r;
    sy_rng_init(&r, d.gust.seed, 0x4015eull);
    for (int k = 0; k < _NOISE_N * _NOISE_N; k++) f->lattice[k] = sy_rng_range(&r, -1.0f, 1.0f);
    f->desc.heights = NULL; /* not kept */
    f->desc.species = NULL;
    _refresh_groups(f);
    *out = f;
    return SY_OK;
}

void wind_field_tick(wind_field *f)
{
    wind_gust_step(&f->gust);
    uint64_t t = f->gust.tick;
    size_t slot = (size_t)(t & f->hist_mask);
    f->h_speed[slot] = f->gust.speed;
    f->h_dx[slot] = f->gust.dir[0];
    f->h_dz[slot] = f->gust.dir[1];
    f->h_phase[slot] = (unsigned char)f->gust.phase;

    /* The noise drifts with the fronts, a few metres a second across
     * features hundreds of metres wide: each cell's gain (exposure times
     * noise) is refreshed every fourth tick, a quarter of the cells a tick. */
    if (f->noise_amount > 0.0f) {
        float drift = f->front_speed * (float)((double)t * (double)WIND_DT);
        float inv_scale = 1.0f / f->noise_scale;
        float ox = f->prevailing[0] * drift, oz = f->prevailing[1] * drift;
        for (size_t c = (size_t)(t & 3u); c < f->ncells; c += 4) {
            float n = _noise(f, (f->cx[c] - ox) * inv_scale, (f->cz[c] - oz) * inv_scale);
            f->gain[c] = f->exposure[c] * (1.0f + f->noise_amount * n);
        }
    }
    for (size_t c = 0; c < f->ncells; c++) {
        size_t h = (size_t)(t - f->delay[c]) & f->hist_mask;
        float s = f->h_speed[h] * f->gain[c];
        f->speed[c] = s > 0.0f ? s : 0.0f;
        f->dir_x[c] = f->h_dx[h];
        f->dir_z[c] = f->h_dz[h];
        f->phase[c] = f->h_phase[h];
    }

    size_t n = f->ncells;
    for (int s = 0; s < f->species_count; s++) {
        const wind_pendulum_params prm = f->params[s];
        float *a0 = f->p0 + (size_t)s * n, *a1 = f->p1 + (size_t)s * n;
        float *v0 = f->p2 + (size_t)s * n, *v1 = f->p3 + (size_t)s * n;
        if (f->mode == WIND_PENDULUM_SEED) {
            for (size_t c = 0; c < n; c++) {
                wind_pendulum p = {.angle = a0[c], .velocity = a1[c]};
                wind_pendulum_step_seed(&p, &prm, f->speed[c]);
                a0[c] = p.angle;
                a1[c] = p.velocity;
            }
        } else {
            wind_pendulum_step_smooth_n(n, &prm, f->speed, f->dir_x, f->dir_z, a0, a1, v0, v1);
        }
    }
}

/* What the renderer reads, made by the writer after each run of ticks so
 * that readers never write. */
static void _refresh_groups(wind_field *f)
{
    size_t n = f->ncells;
    for (size_t c = 0; c < n; c++)
        for (int s = 0; s < f->species_count; s++) {
            size_t k = (size_t)s * n + c;
            wind_group_state *g = &f->groups[c * (size_t)f->species_count + (size_t)s];
            g->speed = f->speed[c];
            if (f->mode == WIND_PENDULUM_SEED) {
                g->axis_x = f->dir_x[c];
                g->axis_z = f->dir_z[c];
                g->angle = f->p0[k];
            } else {
                float lx = f->p0[k], lz = f->p1[k], len = sqrtf(lx * lx + lz * lz);
                /* Rotating +angle about (lz, -lx)/len moves the top toward the lean. */
                g->axis_x = len > 1e-9f ? lz / len : f->dir_z[c];
                g->axis_z = len > 1e-9f ? -lx / len : -f->dir_x[c];
                g->angle = len;
            }
        }
}

void wind_field_run(wind_field *f, uint64_t ticks)
{
    for (uint64_t t = 0; t < ticks; t++) wind_field_tick(f);
    if (ticks) _refresh_groups(f);
}

int wind_field_advance(wind_field *f, float dt)
{
    if (!(dt > 0.0f)) return 0;
    f->accum += (double)dt;
    int ticks = 0;
    /* A long stall (a debugger, a minimised window) does not replay minutes
     * of wind in one frame: at most two seconds are caught up. */
    if (f->accum > 2.0) f->accum = 2.0;
    while (f->accum >= 1.0 / WIND_TICK_HZ) {
        f->accum -= 1.0 / WIND_TICK_HZ;
        ticks++;
    }
    wind_field_run(f, (uint64_t)ticks);
    return ticks;
}

uint64_t wind_field_ticks(const wind_field *f) { return f->gust.tick; }
const wind_gust *wind_field_gust(const wind_field *f) { return &f->gust; }
int wind_field_cells_x(const wind_field *f) { return f->cells_x; }
int wind_field_cells_z(const wind_field *f) { return f->cells_z; }
size_t wind_field_group_count(const wind_field *f) { return f->ncells * (size_t)f->species_count; }
wind_pendulum_mode wind_field_mode(const wind_field *f) { return f->mode; }

sy_status wind_field_set_gust(wind_field *f, const wind_gust_desc *desc, sy_error *err)
{
    wind_gust_desc d = desc ? *desc : (wind_gust_desc){0};
    d.seed = f->gust.desc.seed;
    wind_gust check;
    sy_status st = wind_gust_init(&check, &d, err);
    if (st) return st;
    /* The generator goes on from where it is, with the new ranges. */
    f->gust.desc = check.desc;
    f->desc.gust = check.desc;
    return SY_OK;
}

sy_status wind_field_set_pendulum(wind_field *f, int species, const wind_pendulum_params *p, sy_error *err)
{
    if (species < 0 || species >= f->species_count)
        return sy_fail(err, SY_ERR_INPUT, "wind: no species %d among %d", species, f->species_count);
    wind_pendulum_params d = wind_pendulum_params_defaults(p);
    sy_status st = wind_pendulum_params_check(&d, "wind", err);
    if (st) return st;
    f->params[species] = d;
    return SY_OK;
}

void wind_field_set_mode(wind_field *f, wind_pendulum_mode mode)
{
    if (mode == f->mode) return;
    /* The two keep different states: every plant starts again at rest. */
    size_t n = f->ncells * (size_t)f->species_count;
    memset(f->p0, 0, n * sizeof *f->p0);
    memset(f->p1, 0, n * sizeof *f->p1);
    memset(f->p2, 0, n * sizeof *f->p2);
    memset(f->p3, 0, n * sizeof *f->p3);
    f->mode = mode;
    f->desc.pendulum = mode;
    _refresh_groups(f);
}

static size_t _cell_of(const wind_field *f, float x, float z)
{
    /* Clamped as floats first: far-off or NaN positions land on an edge cell. */
    float fi = floorf(x / f->cell_w), fj = floorf(z / f->cell_h);
    int i = fi > 0.0f ? (int)fminf(fi, (float)(f->cells_x - 1)) : 0;
    int j = fj > 0.0f ? (int)fminf(fj, (float)(f->cells_z - 1)) : 0;
    return (size_t)j * (size_t)f->cells_x + (size_t)i;
}

size_t wind_group_index(const wind_field *f, float x, float z, int species)
{
    int s = species < 0 ? 0 : (species >= f->species_count ? f->species_count - 1 : species);
    return _cell_of(f, x, z) * (size_t)f->species_count + (size_t)s;
}

float wind_field_exposure(const wind_field *f, float x, float z) { return f->exposure[_cell_of(f, x, z)]; }

wind_local wind_sample(const wind_field *f, float x, float z)
{
    /* Bilinear between cell centres. */
    float u = x / f->cell_w - 0.5f, v = z / f->cell_h - 0.5f;
    u = fminf(fmaxf(u, 0.0f), (float)(f->cells_x - 1));
    v = fminf(fmaxf(v, 0.0f), (float)(f->cells_z - 1));
    int i = (int)u, j = (int)v;
    int i1 = i + 1 < f->cells_x ? i + 1 : i, j1 = j + 1 < f->cells_z ? j + 1 : j;
    float a = u - (float)i, b = v - (float)j;
    size_t c00 = (size_t)j * (size_t)f->cells_x + (size_t)i, c10 = (size_t)j * (size_t)f->cells_x + (size_t)i1;
    size_t c01 = (size_t)j1 * (size_t)f->cells_x + (size_t)i, c11 = (size_t)j1 * (size_t)f->cells_x + (size_t)i1;
    wind_local s;
    s.speed = _lerp(_lerp(f->speed[c00], f->speed[c10], a), _lerp(f->speed[c01], f->speed[c11], a), b);
    float dx = _lerp(_lerp(f->dir_x[c00], f->dir_x[c10], a), _lerp(f->dir_x[c01], f->dir_x[c11], a), b);
    float dz = _lerp(_lerp(f->dir_z[c00], f->dir_z[c10], a), _lerp(f->dir_z[c01], f->dir_z[c11], a), b);
    float len = sqrtf(dx * dx + dz * dz);
    if (len > 1e-6f) {
        s.dir[0] = dx / len;
        s.dir[1] = dz / len;
    } else {
        s.dir[0] = f->dir_x[c00];
        s.dir[1] = f->dir_z[c00];
    }
    s.phase = (wind_phase)f->phase[_cell_of(f, x, z)];
    return s;
}

wind_local wind_cell_sample(const wind_field *f, float x, float z)
{
    size_t c = _cell_of(f, x, z);
    wind_local s = {f->speed[c], {f->dir_x[c], f->dir_z[c]}, (wind_phase)f->phase[c]};
    return s;
}

wind_pendulum wind_field_pendulum(const wind_field *f, size_t group)
{
    size_t c = group / (size_t)f->species_count, s = group % (size_t)f->species_count;
    size_t k = s * f->ncells + c;
    wind_pendulum p = {0};
    if (f->mode == WIND_PENDULUM_SEED) {
        p.angle = f->p0[k];
        p.velocity = f->p1[k];
    } else {
        p.lean[0] = f->p0[k];
        p.lean[1] = f->p1[k];
        p.lean_vel[0] = f->p2[k];
        p.lean_vel[1] = f->p3[k];
    }
    return p;
}

const wind_group_state *wind_field_groups(const wind_field *f) { return f->groups; }
