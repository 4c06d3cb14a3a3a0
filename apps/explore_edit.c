#include "cli.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* The explorer's live settings: the seed demo's wind and pendulum
 * parameters, the LOD scale and the sun, each moved a step at a time by a
 * key. Pure C over plain values, so tests need no window. */

static float _clampf(float v, float lo, float hi) { return v < lo ? lo : v > hi ? hi : v; }

static const char *const _names[EXPLORE_PARAM_COUNT] = {
    "wind speed min", "wind speed max", "gust increment min", "gust increment max", "volatility",
    "wind arc from", "wind arc to", "pendulum length", "pendulum swing loss", "pendulum",
    "lod scale", "sun elevation", "sun bearing",
};

const char *explore_param_name(int param)
{
    return param >= 0 && param < EXPLORE_PARAM_COUNT ? _names[param] : "";
}

int explore_settings_step(explore_settings *s, int param, int steps)
{
    if (!steps) return 0;
    explore_settings before = *s;
    wind_gust_desc *g = &s->gust;
    float k = powf(1.25f, (float)steps);
    switch (param) {
    case EXPLORE_SPEED_MIN:
        g->speed_min = _clampf(g->speed_min + 0.5f * (float)steps, 0.0f, 99.5f);
        if (g->speed_max < g->speed_min) g->speed_max = g->speed_min;
        if (g->speed_max < 0.5f) g->speed_max = 0.5f; /* both 0 would mean the defaults */
        break;
    case EXPLORE_SPEED_MAX:
        g->speed_max = _clampf(g->speed_max + 0.5f * (float)steps, 0.5f, 100.0f);
        if (g->speed_min > g->speed_max) g->speed_min = g->speed_max;
        break;
    case EXPLORE_INC_MIN:
        g->inc_min = _clampf(g->inc_min * k, 0.001f, 100.0f);
        if (g->inc_max < g->inc_min) g->inc_max = g->inc_min;
        break;
    case EXPLORE_INC_MAX:
        g->inc_max = _clampf(g->inc_max * k, 0.001f, 100.0f);
        if (g->inc_min > g->inc_max) g->inc_min = g->inc_max;
        break;
    case EXPLORE_VOLATILITY: g->volatility = _clampf(g->volatility * k, 50.0f, 10000.0f); break;
    case EXPLORE_DIR_MIN:
    case EXPLORE_DIR_MAX: {
        float *d = param == EXPLORE_DIR_MIN ? &g->dir_min_deg : &g->dir_max_deg;
        *d = _clampf(*d + 15.0f * (float)steps, 0.0f, 360.0f);
        /* Both 0 would mean the default arc; north alone is 360..360. */
        if (g->dir_min_deg == 0.0f && g->dir_max_deg == 0.0f) g->dir_min_deg = g->dir_max_deg = 360.0f;
        break;
    }
    case EXPLORE_LENGTH: s->length_k = _clampf(s->length_k * k, 0.05f, 20.0f); break;
    case EXPLORE_DAMPING: s->loss_k = _clampf(s->loss_k * k, 0.05f, 20.0f); break;
    case EXPLORE_PENDULUM: s->seed_pendulum = !s->seed_pendulum; break;
    case EXPLORE_LOD_SCALE: s->lod_scale = _clampf(s->lod_scale * k, 0.05f, 20.0f); break;
    case EXPLORE_SUN_ELEVATION: s->sun_elevation_deg = _clampf(s->sun_elevation_deg + 5.0f * (float)steps, 2.0f, 85.0f); break;
    case EXPLORE_SUN_AZIMUTH: s->sun_azimuth_deg = fmodf(s->sun_azimuth_deg + 15.0f * (float)steps + 3600.0f, 360.0f); break;
    default: return 0;
    }
    return memcmp(&before, s, sizeof before) != 0;
}

void explore_settings_describe(const explore_settings *s, int param, char *buf, size_t n)
{
    const wind_gust_desc *g = &s->gust;
    const char *name = explore_param_name(param);
    switch (param) {
    case EXPLORE_SPEED_MIN: snprintf(buf, n, "%s %.1f m/s", name, (double)g->speed_min); break;
    case EXPLORE_SPEED_MAX: snprintf(buf, n, "%s %.1f m/s", name, (double)g->speed_max); break;
    case EXPLORE_INC_MIN: snprintf(buf, n, "%s %.3g m/s a tick", name, (double)g->inc_min); break;
    case EXPLORE_INC_MAX: snprintf(buf, n, "%s %.3g m/s a tick", name, (double)g->inc_max); break;
    case EXPLORE_VOLATILITY: snprintf(buf, n, "%s %.0f (a gust in that many ticks)", name, (double)g->volatility); break;
    case EXPLORE_DIR_MIN: snprintf(buf, n, "%s %03.0f deg", name, (double)g->dir_min_deg); break;
    case EXPLORE_DIR_MAX: snprintf(buf, n, "%s %03.0f deg", name, (double)g->dir_max_deg); break;
    case EXPLORE_LENGTH: snprintf(buf, n, "%s x%.2f of each species'", name, (double)s->length_k); break;
    case EXPLORE_DAMPING: snprintf(buf, n, "%s x%.2f of each species' (1 - damping)", name, (double)s->loss_k); break;
    case EXPLORE_PENDULUM: snprintf(buf, n, "%s %s", name, s->seed_pendulum ? "seed" : "smooth"); break;
    case EXPLORE_LOD_SCALE: snprintf(buf, n, "%s %.2f", name, (double)s->lod_scale); break;
    case EXPLORE_SUN_ELEVATION: snprintf(buf, n, "%s %.0f deg", name, (double)s->sun_elevation_deg); break;
    case EXPLORE_SUN_AZIMUTH: snprintf(buf, n, "%s %03.0f deg", name, (double)s->sun_azimuth_deg); break;
    default: snprintf(buf, n, "%s", name);
    }
}

wind_pendulum_params explore_settings_pendulum(const explore_settings *s, const wind_pendulum_params *base)
{
    wind_pendulum_params p = wind_pendulum_params_defaults(base);
    p.length = _clampf(p.length * s->length_k, 1.0f, 100000.0f);
    p.damping = _clampf(1.0f - (1.0f - p.damping) * s->loss_k, 1e-6f, 1.0f);
    return p;
}

int explore_settings_assignments(const explore_settings *s, unsigned touched, const char *const *species,
                                 const wind_pendulum_params *base, int nspecies, char (*out)[160], int max)
{
    int n = 0;
#define _ADD(...)                                         \
    do {                                                  \
        if (n < max) snprintf(out[n], 160, __VA_ARGS__);  \
        n++;                                              \
    } while (0)
    const wind_gust_desc *g = &s->gust;
    if (touched & (1u << EXPLORE_SPEED_MIN | 1u << EXPLORE_SPEED_MAX)) {
        _ADD("wind.speed_min=%.9g", (double)g->speed_min);
        _ADD("wind.speed_max=%.9g", (double)g->speed_max);
    }
    if (touched & (1u << EXPLORE_INC_MIN | 1u << EXPLORE_INC_MAX)) {
        _ADD("wind.inc_min=%.9g", (double)g->inc_min);
        _ADD("wind.inc_max=%.9g", (double)g->inc_max);
    }
    if (touched & 1u << EXPLORE_VOLATILITY) _ADD("wind.volatility=%.9g", (double)g->volatility);
    if (touched & (1u << EXPLORE_DIR_MIN | 1u << EXPLORE_DIR_MAX)) {
        _ADD("wind.dir_min_deg=%.9g", (double)g->dir_min_deg);
        _ADD("wind.dir_max_deg=%.9g", (double)g->dir_max_deg);
    }
    if (touched & 1u << EXPLORE_PENDULUM) _ADD("wind.pendulum=%s", s->seed_pendulum ? "seed" : "smooth");
    for (int k = 0; k < nspecies && (touched & (1u << EXPLORE_LENGTH | 1u << EXPLORE_DAMPING)); k++) {
        wind_pendulum_params p = explore_settings_pendulum(s, &base[k]);
        if (touched & 1u << EXPLORE_LENGTH) _ADD("species.%s.length=%.9g", species[k], (double)p.length);
        if (touched & 1u << EXPLORE_DAMPING) _ADD("species.%s.damping=%.9g", species[k], (double)p.damping);
    }
    if (touched & 1u << EXPLORE_LOD_SCALE) _ADD("scene.lod_scale=%.9g", (double)s->lod_scale);
#undef _ADD
    return n;
}
