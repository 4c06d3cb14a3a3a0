#include "cli.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

/* The explorer's on-screen text, kept apart from the window for tests. */

const explore_key explore_keys[] = {
    {"W A S D", "move"},
    {"E Q (Space C)", "up, down"},
    {"Shift", "five times faster"},
    {"wheel", "base speed"},
    {"right mouse", "drag to look"},
    {"H or F1", "this help"},
    {"F2", "wireframe"},
    {"F3", "the figures on screen"},
    {"P or F12", "screenshot (sylva-NNN.png here)"},
    {"[ ]", "choose a setting (shown at the bottom)"},
    {"- =", "change it (keypad - + too)"},
    {"F5", "save the settings changed (sylva-NNN.ini here)"},
    {"Esc", "quit"},
    {NULL, NULL},
};

/* Where the top goes, as a compass bearing (0 north = -z, 90 east = +x). */
static float _bearing(const float dir[2])
{
    float b = atan2f(dir[0], -dir[1]) * (180.0f / 3.14159265f);
    return b < 0.0f ? b + 360.0f : b;
}

static const char *_si(double v, char *buf, size_t n)
{
    if (v >= 1e6) snprintf(buf, n, "%.2f M", v / 1e6);
    else if (v >= 1e4) snprintf(buf, n, "%.0f k", v / 1e3);
    else snprintf(buf, n, "%.0f", v);
    return buf;
}

/* Appends to buf (n bytes, *len used), cutting what does not fit. */
static void _put(char *buf, size_t n, size_t *len, const char *fmt, ...) __attribute__((format(printf, 4, 5)));
static void _put(char *buf, size_t n, size_t *len, const char *fmt, ...)
{
    if (*len + 1 >= n) return;
    va_list ap;
    va_start(ap, fmt);
    int w = vsnprintf(buf + *len, n - *len, fmt, ap);
    va_end(ap);
    if (w > 0) *len = *len + (size_t)w < n ? *len + (size_t)w : n - 1;
}

size_t explore_hud_format(const explore_hud *h, char *buf, size_t n)
{
    char a[32], b[32];
    const render_stats *st = &h->stats;
    size_t len = 0;
    if (!n) return 0;
    buf[0] = '\0';
    if (h->frame_ms > 0.0) _put(buf, n, &len, "%.1f ms a frame (%.1f fps)", h->frame_ms, 1e3 / h->frame_ms);
    else _put(buf, n, &len, "frame time: measuring");
    if (h->target_ms > 0.0)
        _put(buf, n, &len, ", target %g ms %s: lod scale %.2f, terrain %.1f px", h->target_ms,
             h->target_state == FRAME_TARGET_SETTLED    ? "held"
             : h->target_state == FRAME_TARGET_SEEKING  ? "seeking"
             : h->target_state == FRAME_TARGET_TOO_SLOW ? "out of reach"
                                                        : "at the richest",
             (double)h->lod_scale, (double)h->pixel_error);
    else
        _put(buf, n, &len, ", lod scale %.2f", (double)h->lod_scale);
    _put(buf, n, &len, "\nplants %zu LOD0, %zu LOD1, %zu impostors (%zu ground cover), %zu draws", st->plants[0],
         st->plants[1], st->plants[2], st->ground_cover, st->plant_draws);
    _put(buf, n, &len, "\ntriangles %s plants, %s terrain", _si((double)st->plant_triangles, a, sizeof a),
         _si((double)st->terrain_triangles, b, sizeof b));
    if (st->terrain_chunks_hidden > 0)
        _put(buf, n, &len, " (%d of %d ground chunks hidden by nearer ground)", st->terrain_chunks_hidden,
             st->terrain_chunks_hidden + st->terrain_chunks_drawn);
    if (h->have_wind)
        _put(buf, n, &len, "\nwind %.1f m/s toward %03.0f deg, gust %s", (double)h->wind.speed,
             (double)_bearing(h->wind.dir), wind_phase_name(h->wind.phase));
    else
        _put(buf, n, &len, "\nno wind");
    _put(buf, n, &len, "\neye %.0f, %.0f, %.0f m, heading %03.0f deg, speed %.0f m/s%s", (double)h->eye[0],
         (double)h->eye[1], (double)h->eye[2], (double)h->yaw_deg, (double)h->speed_mps, h->wireframe ? ", wireframe" : "");
    if (h->setting) _put(buf, n, &len, "\n%s  ([ ] choose, - = change, F5 save)", h->setting);
    _put(buf, n, &len, "\nH: keys");
    return len;
}

int explore_hud_arrow(const explore_hud *h, float cx, float cy, float radius, float xy[18])
{
    if (!h->have_wind || !(h->wind.speed > 0.05f)) return 0;
    /* Up on the screen is the way the eye looks. */
    float a = (_bearing(h->wind.dir) - h->yaw_deg) * (3.14159265f / 180.0f);
    float fx = sinf(a), fy = -cosf(a), sx = -fy, sy = fx; /* forward and side, y down */
    float tip = radius, tail = -radius, head = radius * 0.25f, w = radius * 0.45f, shaft = radius * 0.14f;
    const float pts[9][2] = {
        {tip, 0}, {head, w}, {head, -w},                  /* the head */
        {head, shaft}, {tail, shaft}, {tail, -shaft},     /* the shaft */
        {head, shaft}, {tail, -shaft}, {head, -shaft},
    };
    for (int k = 0; k < 9; k++) {
        xy[2 * k] = cx + fx * pts[k][0] + sx * pts[k][1];
        xy[2 * k + 1] = cy + fy * pts[k][0] + sy * pts[k][1];
    }
    return 9;
}

int explore_free_name(char *buf, size_t n, const char *ext, int (*exists)(const char *path))
{
    for (int k = 1; k <= 999; k++) {
        snprintf(buf, n, "sylva-%03d.%s", k, ext);
        if (!exists(buf)) return k;
    }
    return 0;
}
