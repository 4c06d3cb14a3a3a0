#include "cli.h"
#include "progress.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* sylva wind: the wind at one point, tick by tick, as CSV and as a plot. */

static int _fail(const sy_error *err)
{
    fprintf(stderr, "sylva: %s\n", err->msg);
    return (int)err->status;
}

/* --plot: the run drawn in three bands over time, each pixel column the
 * range of its ticks: the speed (the generator's and the local wind's),
 * the bearing the wind blows toward, and the pendulum's angle, with the
 * start of every gust marked above the speed. */
enum { _PW = 1200, _PH = 620, _PANEL = 170, _LEFT = 70, _TOP = 24 };

typedef struct {
    float lo, hi;
} _span;

typedef struct {
    long ticks;
    float arc_from, arc_span; /* bearings are drawn from arc_from on, so an arc over north stays whole */
    _span *col; /* 4 per column: generator speed, local speed, bearing, angle */
    unsigned char *gust;
    float speed_max, angle_max;
} _plot;

static sy_status _plot_init(_plot *p, long ticks, sy_error *err)
{
    p->ticks = ticks;
    p->arc_span = 360.0f;
    p->col = sy_malloc(4 * _PW * sizeof *p->col);
    p->gust = sy_calloc(_PW, 1);
    if (!p->col || !p->gust) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    for (int k = 0; k < 4 * _PW; k++) p->col[k] = (_span){INFINITY, -INFINITY};
    return SY_OK;
}

static void _plot_free(_plot *p)
{
    sy_free(p->col);
    sy_free(p->gust);
    memset(p, 0, sizeof *p);
}

static void _grow(_span *s, float v)
{
    s->lo = fminf(s->lo, v);
    s->hi = fmaxf(s->hi, v);
}

static void _plot_add(_plot *p, long t, float speed, float local, const float dir[2], float angle, int gust)
{
    int c = (int)((double)t * _PW / (double)p->ticks);
    c = c < _PW - 1 ? c : _PW - 1;
    float bearing = atan2f(dir[0], -dir[1]) * (180.0f / 3.14159265f);
    _grow(&p->col[4 * c], speed);
    _grow(&p->col[4 * c + 1], local);
    _grow(&p->col[4 * c + 2], p->arc_from + fmodf(bearing - p->arc_from + 720.0f, 360.0f));
    _grow(&p->col[4 * c + 3], angle * (180.0f / 3.14159265f));
    p->gust[c] |= (unsigned char)gust;
    p->speed_max = fmaxf(p->speed_max, fmaxf(speed, local));
    p->angle_max = fmaxf(p->angle_max, fabsf(angle) * (180.0f / 3.14159265f));
}

static sy_status _plot_write(const _plot *p, sy_atomic_file *af, const char *path, const wind_gust_desc *g,
                             wind_pendulum_mode mode, sy_error *err)
{
    sy_image img;
    sy_status st = sy_image_alloc(&img, _PW + _LEFT + 20, _PH, 3, 8, err);
    if (st) {
        sy_atomic_abort(af);
        return st;
    }
    memset(img.pixels, 255, (size_t)img.width * (size_t)img.height * 3);
    static const unsigned char ink[3] = {30, 30, 30}, grid[3] = {225, 225, 225}, light[3] = {150, 190, 230},
                               dark[3] = {20, 70, 160}, dirc[3] = {30, 130, 60}, ang[3] = {170, 60, 30},
                               mark[3] = {220, 30, 30};
    float smax = fmaxf(4.0f, ceilf(p->speed_max / 4.0f) * 4.0f), amax = fmaxf(4.0f, ceilf(p->angle_max / 8.0f) * 8.0f);
    float blo = p->arc_span < 330.0f ? p->arc_from - 15.0f : 0.0f, bhi = p->arc_span < 330.0f ? p->arc_from + p->arc_span + 15.0f : 360.0f;
    /* Each band: its range, the y of a value, a title and its scale. */
    struct { float lo, hi; const char *title; } band[3] = {
        {0.0f, smax, "speed, m/s: the generator (light) and here (dark)"},
        {blo, bhi, "bearing the wind blows toward, degrees"},
        {-amax, amax, mode == WIND_PENDULUM_SEED ? "pendulum angle (seed), degrees" : "pendulum lean downwind (smooth), degrees"},
    };
    char label[256];
    for (int b = 0; b < 3; b++) {
        float y0 = (float)(_TOP + b * (_PANEL + 26)), y1 = y0 + _PANEL;
        sy_image_text(&img, _LEFT, y0 - 16, 1.0f, band[b].title, ink);
        for (int k = 0; k <= 4; k++) {
            float y = y1 - (y1 - y0) * (float)k / 4.0f, v = band[b].lo + (band[b].hi - band[b].lo) * (float)k / 4.0f;
            sy_image_fill(&img, _LEFT, y, _LEFT + _PW, y + 1, grid, 1.0f);
            snprintf(label, sizeof label, "%g", (double)(b == 1 ? fmodf(v + 720.0f, 360.0f) : v));
            sy_image_text(&img, _LEFT - 8 - sy_text_width(label, 1.0f), y - 5, 1.0f, label, ink);
        }
        for (int c = 0; c < _PW; c++) {
            for (int s = 0; s < (b == 0 ? 2 : 1); s++) {
                const _span *sp = &p->col[4 * c + (b == 0 ? s : b + 1)];
                if (!(sp->hi >= sp->lo)) continue;
                float ya = y1 - (sp->hi - band[b].lo) / (band[b].hi - band[b].lo) * _PANEL;
                float yb = y1 - (sp->lo - band[b].lo) / (band[b].hi - band[b].lo) * _PANEL;
                sy_image_fill(&img, (float)(_LEFT + c), ya, (float)(_LEFT + c + 1), fmaxf(yb, ya + 1.0f),
                              b == 0 ? (s ? dark : light) : b == 1 ? dirc : ang, 1.0f);
            }
            if (b == 0 && p->gust[c]) sy_image_fill(&img, (float)(_LEFT + c), y0 - 4, (float)(_LEFT + c + 1), y0 + 4, mark, 1.0f);
        }
    }
    float yt = (float)(_TOP + 3 * (_PANEL + 26)) - 20;
    double secs = (double)p->ticks / WIND_TICK_HZ;
    for (int k = 0; k <= 4; k++) {
        snprintf(label, sizeof label, "%.4g s", secs * k / 4.0);
        float x = _LEFT + _PW * (float)k / 4.0f - (k == 4 ? sy_text_width(label, 1.0f) : k ? sy_text_width(label, 1.0f) / 2 : 0);
        sy_image_text(&img, x, yt, 1.0f, label, ink);
    }
    snprintf(label, sizeof label, "red ticks: a gust starts. speed %g..%g m/s, increments %g..%g, volatility %g, arc %g..%g deg",
             (double)g->speed_min, (double)g->speed_max, (double)g->inc_min, (double)g->inc_max, (double)g->volatility,
             (double)g->dir_min_deg, (double)g->dir_max_deg);
    sy_image_text(&img, _LEFT, yt + 14, 1.0f, label, ink);
    st = cli_write_png(&img, af, path, err);
    sy_image_free(&img);
    return st;
}

int cmd_wind(int argc, char **argv, int first)
{
    sy_error err = {0};
    cli_options o;
    if (cli_parse(argc, argv, first, "wind", CLI_SCENE | CLI_WIND | CLI_SPECIES, &o, &err)) return _fail(&err);
    if (!o.ticks || (!o.csv && !o.plot)) {
        sy_fail(&err, SY_ERR_INPUT, "wind: needs --ticks N (1..10000000) and --csv F.csv and/or --plot F.png");
        cli_free(&o);
        return _fail(&err);
    }
    int species = 0;
    if (o.species) {
        species = scene_config_species_index(o.config, o.species);
        if (species < 0) {
            char known[512] = "";
            for (int s = 0; s < scene_config_species_count(o.config); s++) {
                size_t len = strlen(known);
                snprintf(known + len, sizeof known - len, "%s%s", s ? ", " : "", scene_config_species_name(o.config, s));
            }
            sy_fail(&err, SY_ERR_INPUT, "--species '%s': no such species in the scene (species: %s)", o.species,
                    known[0] ? known : "none");
            cli_free(&o);
            return _fail(&err);
        }
    }
    /* Both outputs claimed before any work, so an unwritable one fails first. */
    sy_atomic_file af = {0}, pf = {0};
    if ((o.csv && sy_atomic_open(&af, o.csv, &err)) || (o.plot && sy_atomic_open(&pf, o.plot, &err))) {
        if (af.fp) sy_atomic_abort(&af);
        cli_free(&o);
        return _fail(&err);
    }
    _plot pl = {0};
    scene sc;
    if ((o.plot && _plot_init(&pl, o.ticks, &err)) || scene_build(o.config, &sc, &err)) {
        if (af.fp) sy_atomic_abort(&af);
        if (pf.fp) sy_atomic_abort(&pf);
        _plot_free(&pl);
        cli_free(&o);
        return _fail(&err);
    }
    float x = o.have_at ? o.at[0] : sc.terrain.size_x * 0.5f, z = o.have_at ? o.at[1] : sc.terrain.size_z * 0.5f;
    if (x < 0 || z < 0 || x > sc.terrain.size_x || z > sc.terrain.size_z) {
        sy_fail(&err, SY_ERR_INPUT, "--at %g,%g: outside the terrain (x 0..%g, z 0..%g)", (double)x, (double)z,
                (double)sc.terrain.size_x, (double)sc.terrain.size_z);
        if (af.fp) sy_atomic_abort(&af);
        if (pf.fp) sy_atomic_abort(&pf);
        _plot_free(&pl);
        scene_free(&sc);
        cli_free(&o);
        return _fail(&err);
    }
    wind_field *f = sc.wind;
    size_t group = wind_group_index(f, x, z, species);
    wind_pendulum_mode mode = wind_field_mode(f);
    double t0 = sy_time_now();
    if (af.fp) fputs("tick,t,phase,speed_global,dir_x,dir_z,speed_local,angle,velocity\n", af.fp);
    const wind_gust_desc *gd = &wind_field_gust(f)->desc;
    pl.arc_from = gd->dir_min_deg;
    pl.arc_span = fmodf(gd->dir_max_deg - gd->dir_min_deg + 360.0f, 360.0f);
    if (gd->dir_max_deg - gd->dir_min_deg >= 360.0f) pl.arc_span = 360.0f;
    uint64_t gusts = wind_field_gust(f)->gusts;
    /* Ten million ticks run for most of an hour: say how far it is. */
    cli_progress pr;
    cli_progress_begin(&pr, "wind", "ticks", t0);
    for (long t = 0; t < o.ticks; t++) {
        char line[160];
        if ((t & 255) == 0 && cli_progress_due(&pr, (uint64_t)t, (uint64_t)o.ticks, sy_time_now(), line, sizeof line))
            fprintf(stderr, "sylva: %s\n", line);
        wind_field_tick(f);
        const wind_gust *g = wind_field_gust(f);
        wind_local local = wind_cell_sample(f, x, z);
        wind_pendulum p = wind_field_pendulum(f, group);
        float angle = wind_pendulum_angle(&p, mode, local.dir);
        if (af.fp)
            fprintf(af.fp, "%llu,%.4f,%s,%.4f,%.5f,%.5f,%.4f,%.6f,%.7f\n", (unsigned long long)g->tick,
                    (double)g->tick / WIND_TICK_HZ, wind_phase_name(g->phase), (double)g->speed, (double)g->dir[0],
                    (double)g->dir[1], (double)local.speed, (double)angle,
                    (double)wind_pendulum_velocity(&p, mode, local.dir));
        if (pl.col) _plot_add(&pl, t, g->speed, local.speed, local.dir, angle, g->gusts != gusts);
        gusts = g->gusts;
    }
    sy_status st = af.fp ? sy_atomic_commit(&af, &err) : SY_OK;
    if (pf.fp) {
        if (st == SY_OK) st = _plot_write(&pl, &pf, o.plot, &wind_field_gust(f)->desc, mode, &err);
        else sy_atomic_abort(&pf);
    }
    if (st == SY_OK)
        printf("wrote %s%s%s (%ld ticks at %.1f,%.1f, %s pendulum, species %s, %zu groups, %.2f s)\n",
               o.csv ? o.csv : o.plot, o.csv && o.plot ? " and " : "", o.csv && o.plot ? o.plot : "", o.ticks, (double)x,
               (double)z, mode == WIND_PENDULUM_SEED ? "seed" : "smooth", o.species ? o.species : "default",
               wind_field_group_count(f), sy_time_now() - t0);
    _plot_free(&pl);
    scene_free(&sc);
    cli_free(&o);
    return st ? _fail(&err) : 0;
}
