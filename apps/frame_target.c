#include "cli.h"

#include <math.h>

/* The frame-time controller. Both knobs hang on one level, the log of the
 * detail relative to the user's settings: plant LOD distances grow with
 * e^level and the terrain's pixel error shrinks with it, each within its
 * own clamp, so there is one number to steer and the two never fight.
 *
 * The level moves in proportion to the log of (smoothed time / target),
 * a bounded step a frame, and stops inside a dead band. Once settled it
 * holds until the time leaves a wider band: a camera turning from meadow
 * to forest should not make the picture pump, and a controller that
 * chases every frame on a noisy machine never stops moving. */

#define FT_SETTLE_BAND 0.10    /* settles within 10% of the target */
#define FT_LEAVE_BAND 0.25     /* and only moves again beyond 25% */
#define FT_GAIN 0.15 /* level change per unit of log error: slow enough for a GPU queue of 2-3 frames */
#define FT_MAX_STEP 0.10       /* at most ~10% more or less detail a frame */
/* Seeking follows the latest frames closely so a step's effect shows
 * before the next step is taken; settled, it smooths harder so one slow
 * frame does not wake it. */
#define FT_ALPHA_SEEKING 0.5
#define FT_ALPHA_SETTLED 0.15
/* A frame far over the smoothed time is a hiccup (a window moved, a page
 * fault) rather than the cost of the settings: it counts as twice the
 * smoothed time, which alone does not leave the settled band. */
#define FT_SPIKE 2.0
/* Frames the smoothed time must stay in the dead band, the settings
 * still, before it counts as settled: the smoothing lags a step, so the
 * time the last step led to only shows after a few frames. */
#define FT_CALM_FRAMES 6
/* Frames pinned at a limit before the target is called unreachable: the
 * smoothed time needs that long to show what the limit costs. */
#define FT_PINNED_FRAMES 4

#define FT_LOD_MIN 0.1f  /* times the base lod_scale */
#define FT_LOD_MAX 4.0f
#define FT_PX_MIN 1.0f   /* terrain pixel error */
#define FT_PX_MAX 8.0f

static float _clampf(float v, float lo, float hi) { return v < lo ? lo : v > hi ? hi : v; }

static void _apply(frame_target *ft)
{
    float e = expf(ft->level);
    ft->lod_scale = _clampf(ft->base_lod_scale * e, ft->lod_min, ft->lod_max);
    ft->pixel_error = _clampf(ft->base_pixel_error / e, ft->px_min, ft->px_max);
}

void frame_target_init(frame_target *ft, double target_ms, float base_lod_scale, float base_pixel_error)
{
    *ft = (frame_target){0};
    ft->target_ms = target_ms;
    ft->base_lod_scale = base_lod_scale > 0 ? base_lod_scale : 1.0f;
    ft->base_pixel_error = _clampf(base_pixel_error > 0 ? base_pixel_error : RENDER_PIXEL_ERROR_DEFAULT, FT_PX_MIN, FT_PX_MAX);
    ft->lod_min = FT_LOD_MIN * ft->base_lod_scale;
    ft->lod_max = FT_LOD_MAX * ft->base_lod_scale;
    ft->px_min = FT_PX_MIN;
    ft->px_max = FT_PX_MAX;
    /* The level's range is the union of the knobs' ranges: at the bottom
     * both are at their cheapest, at the top both at their richest. */
    ft->level_min = fminf(logf(FT_LOD_MIN), logf(ft->base_pixel_error / FT_PX_MAX));
    ft->level_max = fmaxf(logf(FT_LOD_MAX), logf(ft->base_pixel_error / FT_PX_MIN));
    ft->settled_at = -1;
    _apply(ft);
}

void frame_target_update(frame_target *ft, double frame_ms)
{
    if (!(frame_ms >= 0.0) || ft->target_ms <= 0.0) return;
    ft->frames++;
    if (ft->smoothed_ms <= 0.0) {
        ft->smoothed_ms = frame_ms;
    } else {
        double a = ft->state == FRAME_TARGET_SETTLED ? FT_ALPHA_SETTLED : FT_ALPHA_SEEKING;
        double x = fmin(frame_ms, FT_SPIKE * ft->smoothed_ms);
        ft->smoothed_ms += a * (x - ft->smoothed_ms);
    }
    double r = log(fmax(ft->smoothed_ms, 1e-6) / ft->target_ms);
    if (ft->state == FRAME_TARGET_SETTLED) {
        if (fabs(r) <= log(1.0 + FT_LEAVE_BAND)) return;
        ft->state = FRAME_TARGET_SEEKING;
        ft->settled_at = -1;
        ft->calm = 0;
    }
    if (fabs(r) <= log(1.0 + FT_SETTLE_BAND)) {
        ft->pinned = 0;
        if (++ft->calm >= FT_CALM_FRAMES) {
            ft->state = FRAME_TARGET_SETTLED;
            ft->settled_at = ft->still_from;
        }
        return;
    }
    ft->calm = 0;
    float step = _clampf((float)(-FT_GAIN * r), -(float)FT_MAX_STEP, (float)FT_MAX_STEP);
    float level = _clampf(ft->level + step, ft->level_min, ft->level_max);
    if (level == ft->level) {
        /* Pinned at a limit and still off target. */
        if (++ft->pinned >= FT_PINNED_FRAMES) {
            ft->settled_at = ft->still_from;
            ft->state = r > 0 ? FRAME_TARGET_TOO_SLOW : FRAME_TARGET_TOO_FAST;
        }
        return;
    }
    ft->pinned = 0;
    ft->state = FRAME_TARGET_SEEKING;
    ft->settled_at = -1;
    ft->level = level;
    ft->still_from = ft->frames; /* the next frame is the first drawn so */
    _apply(ft);
}

const char *frame_target_state_name(frame_target_state s)
{
    switch (s) {
    case FRAME_TARGET_SETTLED: return "settled";
    case FRAME_TARGET_TOO_SLOW: return "too_slow";
    case FRAME_TARGET_TOO_FAST: return "too_fast";
    default: return "seeking";
    }
}
