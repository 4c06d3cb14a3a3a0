/* wind: a wind that changes in time and across the land, and the pendulums
 * it drives.
 *
 * What it does: the seed's gust generator (gusting phases between a speed
 * range, directions on a compass arc, a volatility that sets how often
 * gusts start), exactly parameterised and run at a fixed 60 Hz tick; a
 * field over the terrain in which the generator's gusts travel as fronts,
 * slow noise drifts with the wind and ridges get more wind than lee slopes;
 * and pendulum states grouped per (field cell, species), either the seed's
 * own equations or a stable "smooth" 2-D pendulum (the default).
 * What it does not: know about plants or drawing. Species hand it plain
 * pendulum parameters; the renderer reads the group array.
 * Depends on: core.
 *
 * Directions are compass bearings in degrees clockwise from north (the way
 * the wind blows toward); as vectors, x points east and z south. An arc
 * runs clockwise from dir_min to dir_max.
 *
 * Threads: advancing or ticking a field changes it and belongs to one thread;
 * between advances any number of threads may sample it and read its groups.
 */
#ifndef SYLVA_WIND_H
#define SYLVA_WIND_H

#include "core/core.h"

#define WIND_TICK_HZ 60
#define WIND_DT (1.0f / (float)WIND_TICK_HZ)

/* ---- gust generator ---------------------------------------------------- */

typedef struct wind_gust_desc {
    float speed_min;    /* m/s, 0 <= min <= max <= 100; both 0: 1 .. 12 */
    float speed_max;
    float inc_min;      /* speed change per tick, m/s; > 0; both 0: 0.02 .. 0.12 */
    float inc_max;
    float volatility;   /* 50..10000: a new gust starts with probability 1/volatility per tick; 0: 600 */
    float dir_min_deg;  /* 0..360; both 0: NW (315) .. NE (45) */
    float dir_max_deg;
    uint64_t seed;
} wind_gust_desc;

typedef enum wind_phase { WIND_CALM = 0, WIND_RISING = 1, WIND_FALLING = 2 } wind_phase;

typedef struct wind_gust {
    wind_gust_desc desc; /* with defaults filled */
    sy_rng rng;
    uint64_t tick;
    wind_phase phase;
    float speed;         /* m/s */
    float peak;          /* of the current gust */
    float inc;           /* per tick, of the current gust */
    float bearing_deg;   /* of the current gust */
    float dir[2];        /* unit (x east, z south) */
    uint64_t gusts;      /* gusts started so far */
} wind_gust;

/* Checks every value (the message names the key and its range) and starts
 * calm at speed_min, facing a direction drawn on the arc. */
sy_status wind_gust_init(wind_gust *g, const wind_gust_desc *desc, sy_error *err);
void wind_gust_step(wind_gust *g);
const char *wind_phase_name(wind_phase p);
/* Unit vector of a compass bearing. */
void wind_bearing_vector(float bearing_deg, float out[2]);
/* Whether a bearing lies on the arc from dir_min clockwise to dir_max. */
int wind_arc_contains(float dir_min_deg, float dir_max_deg, float bearing_deg);

/* ---- pendulums --------------------------------------------------------- */

typedef enum wind_pendulum_mode {
    WIND_PENDULUM_SMOOTH = 0, /* default: a damped 2-D spring, stable at any wind */
    WIND_PENDULUM_SEED = 1    /* the article's qxTree::Frame, exactly, in float */
} wind_pendulum_mode;

/* What a species hands the wind: the seed's parameters. `length` is the
 * pendulum's "angle length" (larger sways more and slower), `damping` the
 * factor applied to the angular velocity each tick. */
typedef struct wind_pendulum_params {
    float length;   /* 1..100000; 0: 300 */
    float damping;  /* 0..1; 0: 0.985 */
} wind_pendulum_params;

typedef struct wind_pendulum {
    float angle;    /* radians: seed mode, in the plane of the wind */
    float velocity; /* radians per tick */
    float lean[2];  /* smooth mode: lean vector (x, z), radians, toward where the top goes */
    float lean_vel[2];
} wind_pendulum;

sy_status wind_pendulum_params_check(const wind_pendulum_params *p, const char *where, sy_error *err);
wind_pendulum_params wind_pendulum_params_defaults(const wind_pendulum_params *p);

/* One tick of the article's update, in this order: if velocity < wind
 * speed, velocity += speed * dt * 0.02; angle += velocity; clamp angle to
 * +-90 degrees; velocity += -sin(angle) / length; velocity *= damping. */
void wind_pendulum_step_seed(wind_pendulum *p, const wind_pendulum_params *prm, float wind_speed);
/* The lean the smooth pendulum settles at in a steady wind (radians). */
float wind_pendulum_rest(float speed, float length);
/* One tick of the smooth pendulum driven by a wind of `speed` toward dir. */
void wind_pendulum_step_smooth(wind_pendulum *p, const wind_pendulum_params *prm, float speed,
                               const float dir[2]);
/* The same tick for n pendulums at once, over plain arrays: pendulum c is
 * driven by speed[c] toward (dir_x[c], dir_z[c]) and its lean and lean
 * rate are (lean_x[c], lean_z[c]) and (vel_x[c], vel_z[c]). The arrays
 * must not overlap. */
void wind_pendulum_step_smooth_n(size_t n, const wind_pendulum_params *prm, const float *speed, const float *dir_x,
                                 const float *dir_z, float *lean_x, float *lean_z, float *vel_x, float *vel_z);
/* The lean along dir (smooth mode) or the angle (seed mode), and its rate. */
float wind_pendulum_angle(const wind_pendulum *p, wind_pendulum_mode mode, const float dir[2]);
float wind_pendulum_velocity(const wind_pendulum *p, wind_pendulum_mode mode, const float dir[2]);

/* ---- the field and its pendulum groups ------------------------------------ */

/* The longest a gust front may take to cross the terrain along the
 * prevailing wind: the field keeps the generator's history for that long. */
#define WIND_FRONT_MAX_CROSS_S (24 * 3600)

typedef struct wind_field_desc {
    wind_gust_desc gust;
    float cell_m;          /* field cell size; 0: 32 */
    float front_speed_mps; /* how fast gust fronts cross the land; 0: mean of speed_min and max, >= 2;
                              a front must cross the terrain within WIND_FRONT_MAX_CROSS_S */
    float noise_scale_m;   /* size of the slow drifting variation; 0: 240 */
    float noise_amount;    /* 0..1: how much it scales the local speed; default 0.25 (set < 0 for none) */
    float exposure;        /* 0..1: how much ridges gain and lees lose; default 0.5 (set < 0 for none) */
    wind_pendulum_mode pendulum;
    /* The terrain, as plain heights (row-major, row 0 north): */
    const float *heights;  /* NULL: flat ground */
    int heights_w, heights_h;
    float size_x_m, size_z_m; /* 0: 1024 */
    /* One pendulum group per species per cell, at most 2^24 groups: */
    const wind_pendulum_params *species;
    int species_count;     /* 0: one default species */
} wind_field_desc;

typedef struct wind_field wind_field;

/* What the renderer uploads: one per group, 16 bytes. The tree bends by
 * `angle` (radians, times each vertex's blend) about the horizontal axis
 * (axis_x, axis_z): perpendicular to the lean in smooth mode so tops move
 * downwind, the wind direction itself in seed mode (the article's axis).
 * Exactly, for a vertex p (plant space, placed and scaled, base at the
 * origin) of blend weight w (veg_vertex.weight: 1 at the base), with R(a)
 * the rotation by a about the axis: smooth mode p' = R((1 - w) angle) p;
 * seed mode p' = mix(R(angle) p, p, w). A program with its own renderer
 * applies the same to its vertices (examples/own_renderer.c). */
typedef struct wind_group_state {
    float axis_x, axis_z;
    float angle;
    float speed; /* local wind, m/s */
} wind_group_state;

typedef struct wind_local {
    float speed;   /* m/s */
    float dir[2];  /* unit (x, z) */
    wind_phase phase; /* of the gust that is passing here */
} wind_local;

sy_status wind_field_create(const wind_field_desc *desc, wind_field **out, sy_error *err);
void wind_field_destroy(wind_field *f);
/* Advances by dt seconds: whole 60 Hz ticks run, the remainder carries to
 * the next call, so the result never depends on the frame rate. Returns
 * the ticks run. */
int wind_field_advance(wind_field *f, float dt);
/* `ticks` ticks (one a frame, or a warm-up), the groups' state made once
 * at the end. */
void wind_field_run(wind_field *f, uint64_t ticks);
/* One tick of the generator, the cells and the pendulums alone: the
 * groups' state (wind_field_groups) stays as the last advance or run left
 * it. For what reads a point's wind or pendulum every tick. */
void wind_field_tick(wind_field *f);
uint64_t wind_field_ticks(const wind_field *f);
const wind_gust *wind_field_gust(const wind_field *f);

/* Local wind anywhere (clamped to the terrain), bilinear between cells. */
wind_local wind_sample(const wind_field *f, float x, float z);
/* A cell's terrain exposure factor (1 on open flat ground). */
float wind_field_exposure(const wind_field *f, float x, float z);

int wind_field_cells_x(const wind_field *f);
int wind_field_cells_z(const wind_field *f);
size_t wind_field_group_count(const wind_field *f);
/* The group a plant of `species` at (x, z) follows. */
size_t wind_group_index(const wind_field *f, float x, float z, int species);
/* group_count states, cell-major: group = cell * species_count + species;
 * as of the last wind_field_advance or wind_field_run (made by them, so
 * reading never writes). */
const wind_group_state *wind_field_groups(const wind_field *f);
/* The pendulum behind a group (for the CSV and tests). */
wind_pendulum wind_field_pendulum(const wind_field *f, size_t group);
/* The wind of the cell holding (x, z): exactly what its pendulums are fed. */
wind_local wind_cell_sample(const wind_field *f, float x, float z);
wind_pendulum_mode wind_field_mode(const wind_field *f);
/* Live changes (from one thread, as advancing is). The generator's ranges
 * (its seed kept; checked as at creation) for the gusts it starts from the
 * next tick on: the gust blowing goes on from its speed, and fronts keep
 * the speed and heading they were made with. A species' pendulum, from the
 * next tick. The pendulum mode: every group starts again at rest. */
sy_status wind_field_set_gust(wind_field *f, const wind_gust_desc *desc, sy_error *err);
sy_status wind_field_set_pendulum(wind_field *f, int species, const wind_pendulum_params *p, sy_error *err);
void wind_field_set_mode(wind_field *f, wind_pendulum_mode mode);

#endif
