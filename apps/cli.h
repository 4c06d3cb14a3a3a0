/* Private to apps/: the command line shared by the subcommands. */
#ifndef SYLVA_APPS_CLI_H
#define SYLVA_APPS_CLI_H

#include <signal.h>

#include "render/render.h"
#include "scene/scene.h"

enum {
    CLI_SCENE = 1 << 0,    /* --scene --set --terrain --seed --lod-scale */
    CLI_BACKEND = 1 << 1,  /* --backend */
    CLI_SIZE = 1 << 2,     /* --width --height */
    CLI_CAMERA = 1 << 3,   /* --camera */
    CLI_OUT = 1 << 4,      /* --out */
    CLI_LOD = 1 << 5,      /* --lod */
    CLI_FRAMES = 1 << 6,   /* --frames */
    CLI_SCREENSHOT = 1 << 7, /* --screenshot */
    CLI_WIND = 1 << 8,       /* --ticks --csv --at */
    CLI_SPECIES = 1 << 9,    /* --species */
    CLI_SCATTER = 1 << 10,   /* --out F.csv|F.svi --map */
    CLI_INSTANCES = 1 << 11, /* --instances */
    CLI_TIME = 1 << 12,      /* --time */
    CLI_BENCH = 1 << 13,     /* --mode --json --frames --compare --png-every */
    CLI_TARGET = 1 << 14,    /* --target-ms */
    CLI_TOUR = 1 << 15       /* --tour */
};

typedef struct cli_options {
    const char *command;
    scene_config *config;
    render_backend backend;
    int width, height;
    int have_camera;
    render_camera camera;
    const char *out;
    int full_lod;
    int have_lod;        /* --lod given */
    long frames;         /* 0: unlimited */
    const char *screenshot;
    long ticks;          /* wind: 0 when not given */
    const char *csv;
    const char *plot;     /* wind --plot F.png */
    int have_at;
    float at[2];
    const char *species;
    const char *map;       /* scatter --map */
    const char *instances; /* --instances F.svi|F.csv */
    float time_s;          /* render --time: seconds of wind before the frame */
    int bench_mode;        /* RENDER_PLANTS_* */
    int have_mode;         /* --mode given */
    const char *json;      /* bench --json */
    int compare;           /* bench --compare */
    long png_every;        /* bench --png-every K: keep every K-th frame, 0 none */
#define CLI_SWEEP_MAX 8
    long sweep[CLI_SWEEP_MAX]; /* bench --sweep trees=N,...: worlds of these many stored plants */
    int sweep_count;
    double target_ms;      /* --target-ms: -1 when not given, 0 off */
    int no_cache;          /* --no-cache: make the terrain anew, keep nothing */
    int tour;              /* explore --tour: fly the bench's circle */
} cli_options;

/* Parses argv[first..argc) for `command`, accepting the flag groups in
 * `allowed`. On error the message names the flag and its allowed values. */
sy_status cli_parse(int argc, char **argv, int first, const char *command, unsigned allowed,
                    cli_options *o, sy_error *err);
void cli_free(cli_options *o);
/* Where sylva keeps what it can make again ($XDG_CACHE_HOME/sylva, else
 * ~/.cache/sylva) in buf; 0 when neither variable gives a place. */
int cli_cache_dir(char *buf, size_t size);
/* The circle bench flies and explore --tour follows, `lap` of the way
 * round (0..1) the terrain's centre at 0.3 of its shorter side, 40 m over
 * the ground, heading along the way. */
render_camera cli_tour_camera(const terrain_heightfield *hf, float lap);
/* Its length in metres. */
float cli_tour_length(const terrain_heightfield *hf);

/* Builds the scene and, headless or windowed, a context and world for it. */
typedef struct cli_session {
    scene scene;
    render_context *ctx;
    render_world *world;
} cli_session;

/* The frame's plant inputs from a session, its plant LOD scale
 * (scene.lod_scale, --lod-scale), terrain error (scene.terrain_error_px)
 * and visibility (scene.visibility_m); 0 when unset. */
void cli_frame_plants(cli_session *s, render_frame_desc *frame);

sy_status cli_session_open(const cli_options *o, int window, cli_session *s, sy_error *err);
/* The stored plants of each species of the scene. */
void cli_species_counts(const scene *sc, size_t count[SCENE_MAX_SPECIES]);
/* Warns when plants read from `path` stand off this scene's ground. */
void cli_off_ground(const scene *sc, const char *path);
void cli_session_close(cli_session *s);
/* The --camera view, or one chosen from the terrain. */
render_camera cli_camera(const cli_options *o, const scene *sc);
/* The sun of a session: behind the first view's right shoulder, 32 degrees
 * high, so relief reads in the opening picture; it stays put afterwards. */
void cli_sun(const render_camera *first_view, render_frame_desc *frame);
/* Writes the frame just drawn as a PNG into the claimed file `af` and gives
 * it its name; on failure the file is dropped. */
sy_status cli_write_frame(render_context *ctx, sy_atomic_file *af, const char *path, sy_error *err);
/* The same for an image made on the CPU. */
sy_status cli_write_png(const sy_image *img, sy_atomic_file *af, const char *path, sy_error *err);

/* SIGINT and SIGTERM: a command that can stop cleanly (bench between
 * frames, the explorer) sets cli_graceful while it can, and the first
 * signal then only sets cli_interrupted for it to see; otherwise, or at a
 * second signal, the temporaries are removed and the program exits with
 * "sylva: interrupted" and status 128 + the signal. */
extern volatile sig_atomic_t cli_graceful, cli_interrupted;
void cli_catch_signals(void);
/* sy_time_now() when main began: the explorer says how long its first
 * frame took to reach the screen. */
extern double cli_start_time;

int cmd_render(int argc, char **argv, int first);
int cmd_explore(int argc, char **argv, int first);
int cmd_wind(int argc, char **argv, int first);
int cmd_scatter(int argc, char **argv, int first);
int cmd_bench(int argc, char **argv, int first);

/* Camera motion in the explorer, kept apart from the window for tests. */
typedef struct explore_motion {
    float speed_mps; /* base speed; Shift multiplies it by 5 */
} explore_motion;

void explore_camera_step(render_camera *cam, const render_input *in, float dt, explore_motion *m,
                         const terrain_heightfield *hf);

#define EXPLORE_EYE_HEIGHT_M 1.7f

/* The explorer's figures on screen (F3 hides them) and its key help (H, F1). */
typedef struct explore_hud {
    double frame_ms;             /* the last frame's, as the user sees it */
    render_stats stats;
    int have_wind;
    wind_local wind;             /* at the eye */
    double target_ms;            /* 0: no frame-time target */
    int target_state;            /* frame_target_state */
    float lod_scale, pixel_error;
    float eye[3], yaw_deg, speed_mps;
    int wireframe;
    const char *setting;         /* the live setting chosen, described, or NULL */
} explore_hud;

/* The keys and what they do, for the help; ends with {NULL, NULL}. */
typedef struct explore_key {
    const char *keys, *what;
} explore_key;
extern const explore_key explore_keys[];
/* The HUD's lines into buf (cut to n); returns their length. */
size_t explore_hud_format(const explore_hud *h, char *buf, size_t n);
/* The wind as an arrow on screen (up: the way the eye looks) centred on
 * (cx, cy): 9 vertices (3 triangles) into xy; 0 when there is no wind. */
int explore_hud_arrow(const explore_hud *h, float cx, float cy, float radius, float xy[18]);
/* The explorer's live settings, moved a step at a time by keys. */
enum {
    EXPLORE_SPEED_MIN, EXPLORE_SPEED_MAX, EXPLORE_INC_MIN, EXPLORE_INC_MAX, EXPLORE_VOLATILITY, EXPLORE_DIR_MIN,
    EXPLORE_DIR_MAX, EXPLORE_LENGTH, EXPLORE_DAMPING, EXPLORE_PENDULUM, EXPLORE_LOD_SCALE, EXPLORE_SUN_ELEVATION,
    EXPLORE_SUN_AZIMUTH, EXPLORE_PARAM_COUNT
};

typedef struct explore_settings {
    wind_gust_desc gust;       /* the generator's ranges, defaults filled */
    float length_k, loss_k;    /* on each species' pendulum length and (1 - damping) */
    int seed_pendulum;         /* the article's pendulum instead of the smooth one */
    float lod_scale;
    float sun_elevation_deg, sun_azimuth_deg;
} explore_settings;

const char *explore_param_name(int param);
/* Moves one setting by `steps` (each +-0.5 m/s, x1.25, 15 or 5 degrees as
 * suits it), within its range and keeping min <= max; 1 when it changed. */
int explore_settings_step(explore_settings *s, int param, int steps);
/* "wind speed max 12.0 m/s" */
void explore_settings_describe(const explore_settings *s, int param, char *buf, size_t n);
/* A species' pendulum with the settings' factors on it. */
wind_pendulum_params explore_settings_pendulum(const explore_settings *s, const wind_pendulum_params *base);
/* The settings touched (a bit per EXPLORE_*) as scene assignments
 * ("wind.speed_max=14"), at most max into out; returns how many there are. */
int explore_settings_assignments(const explore_settings *s, unsigned touched, const char *const *species,
                                 const wind_pendulum_params *base, int nspecies, char (*out)[160], int max);

/* The first free name sylva-NNN.EXT (NNN 001..999) for a screenshot or a
 * saved scene; returns NNN, 0 when all are taken. */
int explore_free_name(char *buf, size_t n, const char *ext, int (*exists)(const char *path));

/* Holding a frame time: fed each frame's measured time, it moves the plant
 * LOD distances and the terrain's pixel error for the next frame, smoothly
 * and with hysteresis, within limits around the user's own settings. */
typedef enum frame_target_state {
    FRAME_TARGET_SEEKING = 0,
    FRAME_TARGET_SETTLED,  /* near the target; holds until it drifts well off */
    FRAME_TARGET_TOO_SLOW, /* at the cheapest settings and still over the target */
    FRAME_TARGET_TOO_FAST  /* at the richest settings and still under it */
} frame_target_state;

typedef struct frame_target {
    double target_ms;
    float base_lod_scale, base_pixel_error; /* where it starts */
    float lod_scale, pixel_error;           /* for the next frame */
    float lod_min, lod_max, px_min, px_max; /* the ranges it keeps them in */
    double smoothed_ms;                     /* 0 before the first frame */
    frame_target_state state;
    long frames;                            /* frames fed */
    long settled_at; /* the first frame (from 0) drawn with the settings it rests on; -1 while seeking */
    /* private */
    float level, level_min, level_max;
    int pinned, calm;
    long still_from;
} frame_target;

/* base_lod_scale 0 means 1, base_pixel_error 0 means RENDER_PIXEL_ERROR_DEFAULT
 * (the render defaults); target_ms must be above 0. */
void frame_target_init(frame_target *ft, double target_ms, float base_lod_scale, float base_pixel_error);
void frame_target_update(frame_target *ft, double frame_ms);
const char *frame_target_state_name(frame_target_state s);

/* The explorer's target on a software rasteriser, where the default
 * settings run at a few frames a second. */
#define EXPLORE_TARGET_MS 50.0

#endif
