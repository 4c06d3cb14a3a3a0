#include "wind/wind.h"

#include <math.h>

/* D3DXToRadian(90.0f), as the article computes it. */
#define _RAD90 (90.0f * (3.141592654f / 180.0f))

wind_pendulum_params wind_pendulum_params_defaults(const wind_pendulum_params *p)
{
    wind_pendulum_params d = p ? *p : (wind_pendulum_params){0};
    if (d.length == 0.0f) d.length = 300.0f;
    if (d.damping == 0.0f) d.damping = 0.985f;
    return d;
}

sy_status wind_pendulum_params_check(const wind_pendulum_params *p, const char *where, sy_error *err)
{
    if (!(p->length >= 1.0f && p->length <= 100000.0f))
        return sy_fail(err, SY_ERR_INPUT, "%s: length = %g: must be 1..100000", where, (double)p->length);
    if (!(p->damping > 0.0f && p->damping <= 1.0f))
        return sy_fail(err, SY_ERR_INPUT, "%s: damping = %g: must be above 0 and at most 1", where,
                       (double)p->damping);
    return SY_OK;
}

void wind_pendulum_step_seed(wind_pendulum *p, const wind_pendulum_params *prm, float wind_speed)
{
    float increment = (wind_speed * WIND_DT) * 0.02f;
    if (p->velocity < wind_speed) p->velocity += increment;
    p->angle = p->angle + p->velocity;
    p->angle = fminf(p->angle, _RAD90);
    p->angle = fmaxf(p->angle, -_RAD90);
    float s = sinf(p->angle);
    p->velocity = p->velocity + (-s) / prm->length;
    p->velocity = p->velocity * prm->damping;
}

/* The smooth pendulum keeps the seed's two numbers but not its faults.
 * The seed settles where sin(angle) = q = speed * dt * 0.02 * length; the
 * smooth rest lean follows that asin(q) closely in light wind (x = q + q^3/6
 * is its series) and bends over as x / sqrt(1 + (x / 80 deg)^2) so a gale
 * saturates toward 80 degrees instead of pinning at the 90 degree clamp.
 * Its small-swing stiffness is the seed's 1/length per tick;
 * and its damping is the seed's, raised where needed to a damping ratio of
 * at least 0.2 so every swing dies out. The lean is a 2-D vector, so a new
 * wind direction swings the crown round instead of snapping it onto a new
 * plane. Semi-implicit Euler in tick units is stable for length >= 1. */
#define _MAX_LEAN 1.3962634f /* 80 degrees */

/* The rest lean for q = speed * dt * 0.02 * length. */
static inline float _rest(float q)
{
    float x = q * (1.0f + q * q * (1.0f / 6.0f));
    return x / sqrtf(1.0f + x * x * (1.0f / (_MAX_LEAN * _MAX_LEAN)));
}

float wind_pendulum_rest(float speed, float length) { return _rest(speed * WIND_DT * 0.02f * length); }

/* Written over arrays so that the field's groups vectorise: the length
 * clamp is a select, not a branch. */
void wind_pendulum_step_smooth_n(size_t n, const wind_pendulum_params *prm, const float *restrict speed,
                                 const float *restrict dir_x, const float *restrict dir_z, float *restrict lean_x,
                                 float *restrict lean_z, float *restrict vel_x, float *restrict vel_z)
{
    const float kq = WIND_DT * 0.02f * prm->length, k = 1.0f / prm->length;
    const float damp = 1.0f - fminf(fmaxf(1.0f - prm->damping, 0.4f * sqrtf(k)), 1.0f);
    for (size_t c = 0; c < n; c++) {
        float rest = _rest(speed[c] * kq);
        float vx = (vel_x[c] + k * (rest * dir_x[c] - lean_x[c])) * damp;
        float vz = (vel_z[c] + k * (rest * dir_z[c] - lean_z[c])) * damp;
        float lx = lean_x[c] + vx, lz = lean_z[c] + vz;
        float scale = _MAX_LEAN / sqrtf(lx * lx + lz * lz + 1e-30f);
        scale = scale < 1.0f ? scale : 1.0f;
        vel_x[c] = vx;
        vel_z[c] = vz;
        lean_x[c] = lx * scale;
        lean_z[c] = lz * scale;
    }
}

void wind_pendulum_step_smooth(wind_pendulum *p, const wind_pendulum_params *prm, float speed,
                               const float dir[2])
{
    wind_pendulum_step_smooth_n(1, prm, &speed, &dir[0], &dir[1], &p->lean[0], &p->lean[1], &p->lean_vel[0],
                                &p->lean_vel[1]);
}

float wind_pendulum_angle(const wind_pendulum *p, wind_pendulum_mode mode, const float dir[2])
{
    if (mode == WIND_PENDULUM_SEED) return p->angle;
    return p->lean[0] * dir[0] + p->lean[1] * dir[1];
}

float wind_pendulum_velocity(const wind_pendulum *p, wind_pendulum_mode mode, const float dir[2])
{
    if (mode == WIND_PENDULUM_SEED) return p->velocity;
    return p->lean_vel[0] * dir[0] + p->lean_vel[1] * dir[1];
}
