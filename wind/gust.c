#include "wind/wind.h"

#include <math.h>

#define _PI 3.14159265358979323846

const char *wind_phase_name(wind_phase p)
{
    return p == WIND_RISING ? "rising" : p == WIND_FALLING ? "falling" : "calm";
}

void wind_bearing_vector(float bearing_deg, float out[2])
{
    double b = (double)bearing_deg * (_PI / 180.0);
    out[0] = (float)sin(b);
    out[1] = (float)-cos(b);
}

/* Clockwise extent of the arc, in degrees: 0 for a single bearing, 360 for
 * the whole compass (dir_min 0 and dir_max 360). */
static double _arc_span(double lo, double hi)
{
    double span = hi - lo;
    return span < 0.0 ? span + 360.0 : span;
}

int wind_arc_contains(float dir_min_deg, float dir_max_deg, float bearing_deg)
{
    double span = _arc_span(dir_min_deg, dir_max_deg);
    double off = fmod((double)bearing_deg - (double)dir_min_deg + 720.0, 360.0);
    return off <= span + 1e-3 || span >= 360.0 - 1e-9 || off >= 360.0 - 1e-3;
}

static sy_status _range(const char *key, float v, float lo, float hi, sy_error *err)
{
    if (!(v >= lo && v <= hi))
        return sy_fail_key(err, SY_ERR_INPUT, "wind", key, " = %g: must be %g..%g", (double)v, (double)lo, (double)hi);
    return SY_OK;
}

static void _new_direction(wind_gust *g)
{
    double span = _arc_span(g->desc.dir_min_deg, g->desc.dir_max_deg);
    double b = fmod((double)g->desc.dir_min_deg + span * sy_rng_double(&g->rng), 360.0);
    g->bearing_deg = (float)b;
    wind_bearing_vector(g->bearing_deg, g->dir);
}

sy_status wind_gust_init(wind_gust *g, const wind_gust_desc *desc, sy_error *err)
{
    wind_gust_desc d = desc ? *desc : (wind_gust_desc){0};
    if (d.speed_min == 0.0f && d.speed_max == 0.0f) d.speed_min = 1.0f, d.speed_max = 12.0f;
    if (d.inc_min == 0.0f && d.inc_max == 0.0f) d.inc_min = 0.02f, d.inc_max = 0.12f;
    if (d.volatility == 0.0f) d.volatility = 600.0f;
    if (d.dir_min_deg == 0.0f && d.dir_max_deg == 0.0f) d.dir_min_deg = 315.0f, d.dir_max_deg = 45.0f;
    sy_status st;
    if ((st = _range("speed_min", d.speed_min, 0.0f, 100.0f, err)) ||
        (st = _range("speed_max", d.speed_max, 0.0f, 100.0f, err)))
        return st;
    if (d.speed_min > d.speed_max)
        return sy_fail_key(err, SY_ERR_INPUT, "wind", "speed_min", " = %g is above speed_max = %g", (double)d.speed_min,
                           (double)d.speed_max);
    if (!(d.inc_min > 0.0f) || !(d.inc_max >= d.inc_min) || !(d.inc_max <= 100.0f))
        return sy_fail_key(err, SY_ERR_INPUT, "wind", "inc_min", " = %g, inc_max = %g: need 0 < inc_min <= inc_max <= 100",
                           (double)d.inc_min, (double)d.inc_max);
    if ((st = _range("volatility", d.volatility, 50.0f, 10000.0f, err)) ||
        (st = _range("dir_min_deg", d.dir_min_deg, 0.0f, 360.0f, err)) ||
        (st = _range("dir_max_deg", d.dir_max_deg, 0.0f, 360.0f, err)))
        return st;
    *g = (wind_gust){.desc = d, .phase = WIND_CALM, .speed = d.speed_min};
    sy_rng_init(&g->rng, d.seed, 0x9057ull);
    _new_direction(g);
    g->peak = d.speed_min;
    g->inc = d.inc_min;
    return SY_OK;
}

void wind_gust_step(wind_gust *g)
{
    const wind_gust_desc *d = &g->desc;
    g->tick++;
    /* Whatever the phase, a new gust may start, rising from where we are. */
    if (sy_rng_double(&g->rng) * (double)d->volatility < 1.0) {
        g->gusts++;
        g->phase = WIND_RISING;
        g->peak = sy_rng_range(&g->rng, d->speed_min, d->speed_max);
        g->inc = sy_rng_range(&g->rng, d->inc_min, d->inc_max);
        if (d->speed_max == d->speed_min) g->peak = d->speed_max;
        if (d->inc_max == d->inc_min) g->inc = d->inc_max;
        _new_direction(g);
    }
    switch (g->phase) {
    case WIND_RISING:
        /* A gust whose peak is below the current speed just starts falling:
         * the speed never jumps. */
        if (g->speed < g->peak) {
            g->speed += g->inc;
            if (g->speed > g->peak) g->speed = g->peak;
        }
        if (g->speed >= g->peak) g->phase = WIND_FALLING;
        break;
    case WIND_FALLING:
        g->speed -= g->inc;
        if (g->speed <= d->speed_min) {
            g->speed = d->speed_min;
            g->phase = WIND_CALM;
        }
        break;
    case WIND_CALM:
        g->speed = d->speed_min;
        break;
    }
}
