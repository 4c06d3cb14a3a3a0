#include "cli.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

typedef struct {
    const char *name;
    unsigned group;
    int takes_value;
} _flag;

static const _flag _flags[] = {
    {"--scene", CLI_SCENE, 1},      {"--set", CLI_SCENE, 1},         {"--terrain", CLI_SCENE, 1},
    {"--seed", CLI_SCENE, 1},       {"--backend", CLI_BACKEND, 1},   {"--width", CLI_SIZE, 1},
    {"--height", CLI_SIZE, 1},      {"--camera", CLI_CAMERA, 1},     {"--out", CLI_OUT, 1},
    {"--lod", CLI_LOD, 1},          {"--frames", CLI_FRAMES, 1},     {"--screenshot", CLI_SCREENSHOT, 1},
    {"--ticks", CLI_WIND, 1},       {"--csv", CLI_WIND, 1},          {"--at", CLI_WIND, 1},
    {"--plot", CLI_WIND, 1},
    {"--species", CLI_SPECIES, 1},  {"--map", CLI_SCATTER, 1},       {"--instances", CLI_INSTANCES, 1},
    {"--out", CLI_SCATTER, 1},      {"--time", CLI_TIME, 1},         {"--mode", CLI_BENCH, 1},
    {"--json", CLI_BENCH, 1},       {"--frames", CLI_BENCH, 1},      {"--compare", CLI_BENCH, 0},
    {"--lod-scale", CLI_SCENE, 1},  {"--target-ms", CLI_TARGET, 1},   {"--png-every", CLI_BENCH, 1},
    {"--sweep", CLI_BENCH, 1},      {"--no-cache", CLI_SCENE, 0},    {"--tour", CLI_TOUR, 0},
};

static sy_status _int_arg(const char *flag, const char *v, long lo, long hi, long *out, sy_error *err)
{
    char *end;
    errno = 0;
    long n = strtol(v, &end, 10);
    if (end == v || *end || errno == ERANGE || n < lo || n > hi)
        return sy_fail(err, SY_ERR_INPUT, "%s '%s': must be an integer %ld..%ld", flag, v, lo, hi);
    *out = n;
    return SY_OK;
}

static sy_status _file_arg(const char *flag, const char *v, const char *want_ext, sy_error *err)
{
    char ext[8];
    if (!v[0] || strcmp(sy_path_ext(v, ext, sizeof ext), want_ext) != 0)
        return sy_fail(err, SY_ERR_INPUT, "%s '%s': must be a .%s file name", flag, v, want_ext);
    return SY_OK;
}

/* n comma-separated numbers, each finite and within +-1e7; a failure names
 * the value at fault: not a number, out of range, or too few or many. */
static sy_status _floats_arg(const char *flag, const char *v, int n, const char *what, float *out, sy_error *err)
{
    const char *p = v;
    for (int k = 0; k < n; k++) {
        char *end;
        errno = 0;
        out[k] = strtof(p, &end);
        size_t len = strcspn(p, ",");
        int shown = (int)(len > 40 ? 40 : len), got = *end == ',' ? n : k + 1;
        if (end == p || (*end != ',' && *end != '\0'))
            return sy_fail(err, SY_ERR_INPUT, "%s '%s': value %d of %d, '%.*s', is not a number; expected %s", flag, v,
                           k + 1, n, shown, p, what);
        if (errno == ERANGE || !isfinite(out[k]) || fabsf(out[k]) > 1e7f)
            return sy_fail(err, SY_ERR_INPUT, "%s '%s': value %d of %d, '%.*s', is %s", flag, v, k + 1, n, shown, p,
                           isnan(out[k]) ? "not a number" : "outside -1e7..1e7");
        if ((*end == ',') != (k < n - 1))
            return sy_fail(err, SY_ERR_INPUT, "%s '%s': %s %d value%s; expected %s", flag, v,
                           *end == ',' ? "more than" : "only", got, got == 1 ? "" : "s", what);
        p = end + 1;
    }
    return SY_OK;
}

static sy_status _camera_arg(const char *v, render_camera *cam, sy_error *err)
{
    float f[5];
    sy_status st = _floats_arg("--camera", v, 5, "X,Y,Z,YAW,PITCH (metres and degrees)", f, err);
    if (st) return st;
    if (f[4] < -89.9f || f[4] > 89.9f)
        return sy_fail(err, SY_ERR_INPUT, "--camera '%s': pitch %g outside -89.9..89.9 degrees", v, (double)f[4]);
    *cam = (render_camera){{f[0], f[1], f[2]}, f[3], f[4], 0.0f};
    return SY_OK;
}

/* 1 when both paths name one existing file. */
static int _same_file(const char *a, const char *b)
{
    struct stat sa, sb;
    return a && b && stat(a, &sa) == 0 && stat(b, &sb) == 0 && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

/* No output may overwrite one of the run's inputs (a heightmap, a scene
 * file, the plants, a model). */
static sy_status _outputs_not_inputs(const cli_options *o, const char *scene_file, sy_error *err)
{
    const char *outs[][2] = {{"--out", o->out}, {"--map", o->map}, {"--screenshot", o->screenshot},
                             {"--csv", o->csv}, {"--json", o->json}, {"--plot", o->plot}};
    terrain_desc td = scene_config_terrain(o->config);
    const char *ins[3 + SCENE_MAX_SPECIES][2] = {{"terrain.source", td.source}, {"--instances", o->instances},
                                                 {"--scene", scene_file}};
    int nin = 3;
    for (int k = 0; k < scene_config_species_count(o->config) && nin < (int)(sizeof ins / sizeof ins[0]); k++) {
        veg_species_desc d;
        if (scene_config_species_desc(o->config, k, &d, NULL, 0, NULL) == SY_OK && d.model)
            ins[nin][0] = "a species' model", ins[nin++][1] = d.model;
    }
    for (size_t a = 0; a < sizeof outs / sizeof outs[0]; a++)
        for (int b = 0; b < nin; b++)
            if (_same_file(outs[a][1], ins[b][1]))
                return sy_fail(err, SY_ERR_INPUT, "%s '%s': that is this run's input (%s); write to another file",
                               outs[a][0], outs[a][1], ins[b][0]);
    return SY_OK;
}

/* SYLVA_CACHE_MAX_MB: how big the cache folder may grow, in MiB (0: no
 * limit), into *limit; unset, *limit is left as it is. */
static sy_status _cache_limit(uint64_t *limit, sy_error *err)
{
    const char *v = getenv("SYLVA_CACHE_MAX_MB");
    if (!v) return SY_OK;
    char *end;
    errno = 0;
    unsigned long long mb = strtoull(v, &end, 10);
    if (end == v || *end || errno || v[0] < '0' || v[0] > '9' || mb > 16777216ull)
        return sy_fail(err, SY_ERR_INPUT, "SYLVA_CACHE_MAX_MB '%s': must be whole megabytes, 0 (no limit) to 16777216", v);
    *limit = (uint64_t)mb << 20;
    return SY_OK;
}

sy_status cli_parse(int argc, char **argv, int first, const char *command, unsigned allowed,
                    cli_options *o, sy_error *err)
{
    memset(o, 0, sizeof *o);
    o->command = command;
    o->width = 1280;
    o->height = 720;
    o->target_ms = -1.0;
    sy_status st = scene_config_create(&o->config, err);
    if (st) return st;
    const char *seen[64], *scene_file = NULL;
    int nseen = 0;
    /* A scene file is applied first wherever it stands, so every --set
     * overrides it whatever the order on the line. */
    for (int pass = 0; pass < 2 && st == SY_OK; pass++) {
        for (int a = first; a < argc && st == SY_OK; a++) {
            char name[64];
            const char *arg = argv[a], *value = NULL, *eq = strchr(arg, '=');
            if (strncmp(arg, "--", 2) != 0) {
                st = sy_fail(err, SY_ERR_INPUT, "%s: unexpected argument '%s' (see sylva --help)", command, arg);
                break;
            }
            size_t nlen = eq ? (size_t)(eq - arg) : strlen(arg);
            if (nlen >= sizeof name) nlen = sizeof name - 1;
            memcpy(name, arg, nlen);
            name[nlen] = '\0';
            const _flag *f = NULL;
            for (size_t k = 0; k < sizeof _flags / sizeof _flags[0]; k++)
                if (strcmp(_flags[k].name, name) == 0 && (_flags[k].group & allowed)) f = &_flags[k];
            if (!f) {
                st = sy_fail(err, SY_ERR_INPUT, "%s: unknown option '%s' (see sylva --help)", command, name);
                break;
            }
            if (!f->takes_value) {
                if (eq) {
                    st = sy_fail(err, SY_ERR_INPUT, "%s: takes no value", name);
                    break;
                }
                if (pass == 1 && strcmp(name, "--compare") == 0) o->compare = 1;
                if (pass == 1 && strcmp(name, "--no-cache") == 0) o->no_cache = 1;
                if (pass == 1 && strcmp(name, "--tour") == 0) o->tour = 1;
                continue;
            }
            if (eq) {
                value = eq + 1;
            } else if (a + 1 < argc) {
                value = argv[++a];
            } else {
                st = sy_fail(err, SY_ERR_INPUT, "%s: needs a value", name);
                break;
            }
            int is_scene = strcmp(name, "--scene") == 0;
            if (pass == 0) {
                if (is_scene) st = scene_config_load_file(o->config, value, err), scene_file = value;
                continue;
            }
            /* Every flag but --set once: a second would silently win. */
            for (int k = 0; k < nseen && strcmp(name, "--set") != 0; k++)
                if (strcmp(seen[k], f->name) == 0) st = sy_fail(err, SY_ERR_INPUT, "%s: given twice; give it once", name);
            if (st) break;
            if (nseen < (int)(sizeof seen / sizeof seen[0])) seen[nseen++] = f->name;
            if (is_scene) continue;
            long n = 0;
            if (strcmp(name, "--set") == 0) {
                st = scene_config_set(o->config, value, "--set", err);
            } else if (strcmp(name, "--terrain") == 0) {
                char buf[4200];
                if (strlen(value) > 4096) {
                    st = sy_fail(err, SY_ERR_INPUT, "--terrain: path too long");
                } else {
                    snprintf(buf, sizeof buf, "terrain.source=%s", value);
                    st = scene_config_set(o->config, buf, "--terrain", err);
                }
            } else if (strcmp(name, "--seed") == 0) {
                char buf[128];
                if (strlen(value) > 64) {
                    st = sy_fail(err, SY_ERR_INPUT, "--seed '%.20s...': must be an integer", value);
                } else {
                    snprintf(buf, sizeof buf, "scene.seed=%s", value);
                    st = scene_config_set(o->config, buf, "--seed", err);
                }
            } else if (strcmp(name, "--lod-scale") == 0) {
                /* The same as --set scene.lod_scale=X: one range, one message. */
                char buf[128];
                if (strlen(value) > 64) {
                    st = sy_fail(err, SY_ERR_INPUT, "--lod-scale '%.20s...': scene.lod_scale must be a number 0.05..20",
                                 value);
                } else {
                    snprintf(buf, sizeof buf, "scene.lod_scale=%s", value);
                    st = scene_config_set(o->config, buf, "--lod-scale", err);
                }
            } else if (strcmp(name, "--target-ms") == 0) {
                char *end;
                errno = 0;
                double t = strtod(value, &end);
                if (end == value || *end || errno == ERANGE || !(t == 0.0 || (t >= 1.0 && t <= 10000.0)))
                    st = sy_fail(err, SY_ERR_INPUT, "--target-ms '%s': must be milliseconds, 1..10000, or 0 for off",
                                 value);
                o->target_ms = t;
            } else if (strcmp(name, "--backend") == 0) {
                if (strcmp(value, "egl") == 0) o->backend = RENDER_BACKEND_EGL;
                else if (strcmp(value, "osmesa") == 0) o->backend = RENDER_BACKEND_OSMESA;
                else st = sy_fail(err, SY_ERR_INPUT, "--backend '%s': must be egl or osmesa", value);
            } else if (strcmp(name, "--width") == 0) {
                st = _int_arg(name, value, 1, 16384, &n, err);
                o->width = (int)n;
            } else if (strcmp(name, "--height") == 0) {
                st = _int_arg(name, value, 1, 16384, &n, err);
                o->height = (int)n;
            } else if (strcmp(name, "--camera") == 0) {
                st = _camera_arg(value, &o->camera, err);
                o->have_camera = 1;
            } else if (strcmp(name, "--out") == 0) {
                char ext[8];
                sy_path_ext(value, ext, sizeof ext);
                /* scatter writes plants, the others pictures */
                if (allowed & CLI_SCATTER) {
                    if (strcmp(ext, "csv") != 0 && strcmp(ext, "svi") != 0)
                        st = sy_fail(err, SY_ERR_INPUT, "--out '%s': must be a .csv or .svi file name", value);
                } else {
                    st = _file_arg(name, value, "png", err);
                }
                o->out = value;
            } else if (strcmp(name, "--map") == 0) {
                st = _file_arg(name, value, "png", err);
                o->map = value;
            } else if (strcmp(name, "--instances") == 0) {
                char ext[8];
                sy_path_ext(value, ext, sizeof ext);
                if (strcmp(ext, "csv") != 0 && strcmp(ext, "svi") != 0)
                    st = sy_fail(err, SY_ERR_INPUT, "--instances '%s': must be a .svi or .csv file", value);
                o->instances = value;
            } else if (strcmp(name, "--lod") == 0) {
                o->have_lod = 1;
                if (strcmp(value, "auto") == 0) o->full_lod = 0;
                else if (strcmp(value, "full") == 0) o->full_lod = 1;
                else st = sy_fail(err, SY_ERR_INPUT, "--lod '%s': must be auto or full", value);
            } else if (strcmp(name, "--frames") == 0) {
                st = _int_arg(name, value, 1, 100000000, &n, err);
                o->frames = n;
            } else if (strcmp(name, "--screenshot") == 0) {
                st = _file_arg(name, value, "png", err);
                o->screenshot = value;
            } else if (strcmp(name, "--ticks") == 0) {
                st = _int_arg(name, value, 1, 10000000, &n, err);
                o->ticks = n;
            } else if (strcmp(name, "--csv") == 0) {
                st = _file_arg(name, value, "csv", err);
                o->csv = value;
            } else if (strcmp(name, "--plot") == 0) {
                st = _file_arg(name, value, "png", err);
                o->plot = value;
            } else if (strcmp(name, "--at") == 0) {
                st = _floats_arg(name, value, 2, "X,Z in metres", o->at, err);
                o->have_at = 1;
            } else if (strcmp(name, "--species") == 0) {
                o->species = value;
            } else if (strcmp(name, "--mode") == 0) {
                if (strcmp(value, "sylva") == 0) o->bench_mode = RENDER_PLANTS_SYLVA;
                else if (strcmp(value, "instanced") == 0) o->bench_mode = RENDER_PLANTS_INSTANCED;
                else if (strcmp(value, "naive") == 0) o->bench_mode = RENDER_PLANTS_NAIVE;
                else st = sy_fail(err, SY_ERR_INPUT, "--mode '%s': must be sylva, instanced or naive", value);
                o->have_mode = 1;
            } else if (strcmp(name, "--sweep") == 0) {
                /* trees=N1,N2,...: the stored trees and shrubs of each world */
                const char *p = strncmp(value, "trees=", 6) == 0 ? value + 6 : NULL;
                o->sweep_count = 0;
                while (p && *p && o->sweep_count < CLI_SWEEP_MAX) {
                    char *end;
                    errno = 0;
                    long v = strtol(p, &end, 10);
                    if (end == p || errno || v < 100 || v > 10000000 || (*end && *end != ',')) break;
                    o->sweep[o->sweep_count++] = v;
                    p = *end ? end + 1 : end;
                }
                if (!p || *p || o->sweep_count == 0 || value[strlen(value) - 1] == ',')
                    st = sy_fail(err, SY_ERR_INPUT,
                                 "--sweep '%s': want trees=N1,N2,... (1 to %d counts, each 100..10000000)", value,
                                 CLI_SWEEP_MAX);
            } else if (strcmp(name, "--png-every") == 0) {
                st = _int_arg(name, value, 1, 100000000, &n, err);
                o->png_every = n;
            } else if (strcmp(name, "--json") == 0) {
                st = _file_arg(name, value, "json", err);
                o->json = value;
            } else if (strcmp(name, "--time") == 0) {
                char *end;
                double t = strtod(value, &end);
                if (end == value || *end || !(t >= 0.0 && t <= 86400.0))
                    st = sy_fail(err, SY_ERR_INPUT, "--time '%s': must be seconds, 0..86400", value);
                o->time_s = (float)t;
            }
        }
    }
    if (st == SY_OK) st = _outputs_not_inputs(o, scene_file, err);
    char cache[4200];
    uint64_t limit = SY_CACHE_LIMIT_DEFAULT;
    if (st == SY_OK && (allowed & CLI_SCENE) && !o->no_cache && (st = _cache_limit(&limit, err)) == SY_OK)
        sy_cache_set_limit(limit);
    if (st == SY_OK && (allowed & CLI_SCENE) && !o->no_cache && cli_cache_dir(cache, sizeof cache)) {
        st = scene_config_set_cache_dir(o->config, cache, err);
        /* A folder already over the limit (one just lowered, say) comes
         * down at the start, not only at the next new entry. */
        sy_cache_trim(cache, limit);
    }
    if (st) cli_free(o);
    return st;
}

int cli_cache_dir(char *buf, size_t size)
{
    /* The XDG base directory rule: a relative XDG_CACHE_HOME is ignored. */
    const char *xdg = getenv("XDG_CACHE_HOME"), *home = getenv("HOME");
    int n = 0;
    if (xdg && xdg[0] == '/') n = snprintf(buf, size, "%s/sylva", xdg);
    else if (home && home[0]) n = snprintf(buf, size, "%s/.cache/sylva", home);
    return n > 0 && (size_t)n < size;
}

render_camera cli_tour_camera(const terrain_heightfield *hf, float lap)
{
    float angle = 6.2831853f * lap, r = 0.3f * fminf(hf->size_x, hf->size_z);
    float x = 0.5f * hf->size_x + r * cosf(angle), z = 0.5f * hf->size_z + r * sinf(angle);
    /* Travelling counter-clockwise on the map: heading along the tangent. */
    float tx = -sinf(angle), tz = cosf(angle);
    float yaw = atan2f(tx, -tz) * 57.29578f;
    return (render_camera){{x, terrain_height(hf, x, z) + 40.0f, z}, yaw, -8.0f, 0.0f};
}

float cli_tour_length(const terrain_heightfield *hf) { return 6.2831853f * 0.3f * fminf(hf->size_x, hf->size_z); }

void cli_free(cli_options *o)
{
    scene_config_destroy(o->config);
    o->config = NULL;
}

void cli_species_counts(const scene *sc, size_t count[SCENE_MAX_SPECIES])
{
    memset(count, 0, SCENE_MAX_SPECIES * sizeof *count);
    for (size_t k = 0; sc->store && k < veg_store_count(sc->store); k++) {
        veg_instance in;
        veg_store_get(sc->store, k, &in);
        if (in.species >= 0 && in.species < SCENE_MAX_SPECIES) count[in.species]++;
    }
}

/* The plants of a session per species, on one line. */
static void _per_species(const scene *sc)
{
    size_t count[SCENE_MAX_SPECIES];
    cli_species_counts(sc, count);
    char line[1024] = "";
    for (int k = 0; k < sc->species_count && k < SCENE_MAX_SPECIES; k++) {
        size_t len = strlen(line);
        if (sc->species[k]->kind == VEG_GROUND_COVER)
            snprintf(line + len, sizeof line - len, "%s%s made around the eye", len ? ", " : "", sc->species[k]->name);
        else
            snprintf(line + len, sizeof line - len, "%s%zu %s", len ? ", " : "", count[k], sc->species[k]->name);
    }
    sy_log(SY_LOG_INFO, "plants: %s", line);
}

/* Plants read from a file that do not stand on this scene's ground were
 * most likely placed on another terrain (another --seed or source): said
 * once, with how many. Over obstacles a plant may stand higher. */
void cli_off_ground(const scene *sc, const char *path)
{
    size_t n = veg_store_count(sc->store), off = 0;
    for (size_t k = 0; k < n; k++) {
        veg_instance in;
        veg_store_get(sc->store, k, &in);
        float d = in.pos[1] - terrain_height_tri(&sc->terrain, in.pos[0], in.pos[2]);
        off += d < -1.0f || (d > 1.0f && sc->obstacle_count == 0);
    }
    if (off)
        sy_log(SY_LOG_WARN, "%zu of %zu plants in %s stand more than 1 m off this scene's ground (placed on another "
               "terrain, or with another --seed?)", off, n, path);
}

sy_status cli_session_open(const cli_options *o, int window, cli_session *s, sy_error *err)
{
    memset(s, 0, sizeof *s);
    double t0 = sy_time_now();
    sy_status st = scene_build(o->config, &s->scene, err);
    if (st) return st;
    const terrain_heightfield *hf = &s->scene.terrain;
    sy_log(SY_LOG_INFO, "terrain %dx%d samples, %.0fx%.0f m, heights %.1f..%.1f m (%.2f s)", hf->width,
           hf->height, (double)hf->size_x, (double)hf->size_z, (double)hf->h_min, (double)hf->h_max,
           sy_time_now() - t0);
    render_context_desc cd = {
        .backend = window ? RENDER_BACKEND_WINDOW : o->backend,
        .width = o->width,
        .height = o->height,
        /* Stills are always antialiased; windows and benchmarks as the GPU allows. */
        .samples = window || strcmp(o->command, "bench") == 0 ? 0 : 4,
        .title = "sylva",
    };
    /* The plants: stored ones placed (or loaded), ground cover on demand. */
    if (s->scene.species_count > 0) {
        double tp = sy_time_now();
        if (o->instances) {
            st = scene_load_instances(&s->scene, o->instances, err);
            if (st == SY_OK) {
                sy_log(SY_LOG_INFO, "loaded %zu plants from %s (%.2f s)", veg_store_count(s->scene.store), o->instances,
                       sy_time_now() - tp);
                cli_off_ground(&s->scene, o->instances);
            }
        } else {
            veg_place_stats ps;
            st = scene_place(&s->scene, 0, &ps, err);
            if (st == SY_OK)
                sy_log(SY_LOG_INFO, "placed %zu plants%s (%.2f s)", ps.placed, ps.cached ? ", from the cache" : "",
                       sy_time_now() - tp);
        }
        if (st == SY_OK) _per_species(&s->scene);
        if (st) {
            cli_session_close(s);
            return st;
        }
    }
    st = render_context_create(&cd, &s->ctx, err);
    if (st == SY_ERR_INPUT && err && render_backend_built(cd.backend)) {
        /* Beside a backend this build left out (whose message says so),
         * the only input a context takes from the line is its size. */
        char msg[sizeof err->msg];
        snprintf(msg, sizeof msg, "%s", err->msg);
        sy_error_clear(err);
        st = sy_fail(err, SY_ERR_INPUT, "--width/--height: %s", msg);
    }
    if (st == SY_OK) {
        sy_log(SY_LOG_INFO, "rendering with %s (%s, %d sample%s)", render_backend_name(render_context_backend(s->ctx)),
               render_context_renderer(s->ctx), render_context_samples(s->ctx),
               render_context_samples(s->ctx) > 1 ? "s" : "");
        st = render_world_create(hf, &s->scene.chunks, &s->world, err);
    }
    char cache[4096];
    if (st == SY_OK && !o->no_cache && cli_cache_dir(cache, sizeof cache))
        st = render_world_set_cache(s->world, cache, err);
    if (st == SY_OK && s->scene.species_count > 0) {
        double tb = sy_time_now();
        st = render_world_set_plants(s->world, (const veg_species *const *)s->scene.species, s->scene.species_count, err);
        if (st == SY_OK) sy_log(SY_LOG_INFO, "plants on the GPU with their impostors (%.2f s)", sy_time_now() - tb);
    }
    if (st) cli_session_close(s);
    return st;
}

void cli_frame_plants(cli_session *s, render_frame_desc *frame)
{
    frame->plants = s->scene.store;
    frame->ground = s->scene.ground;
    frame->wind = s->scene.wind;
    frame->lod_scale = s->scene.lod_scale;
    frame->pixel_error = s->scene.terrain_error_px;
    frame->visibility_m = s->scene.visibility_m;
}

void cli_session_close(cli_session *s)
{
    render_world_destroy(s->world);
    render_context_destroy(s->ctx);
    scene_free(&s->scene);
    memset(s, 0, sizeof *s);
}

render_camera cli_camera(const cli_options *o, const scene *sc)
{
    if (o->have_camera) return o->camera;
    terrain_view v;
    terrain_suggest_view(&sc->terrain, &v);
    return (render_camera){{v.eye[0], v.eye[1], v.eye[2]}, v.yaw_deg, v.pitch_deg, 0.0f};
}

sy_status cli_write_png(const sy_image *img, sy_atomic_file *af, const char *path, sy_error *err)
{
    void *png = NULL;
    size_t size = 0;
    sy_status st = sy_image_encode_png(img, &png, &size, err);
    if (st == SY_OK && fwrite(png, 1, size, af->fp) != size) st = sy_fail(err, SY_ERR_RUNTIME, "%s: write failed", path);
    if (st == SY_OK) st = sy_atomic_commit(af, err);
    else sy_atomic_abort(af);
    sy_free(png);
    return st;
}

sy_status cli_write_frame(render_context *ctx, sy_atomic_file *af, const char *path, sy_error *err)
{
    sy_image img = {0};
    sy_status st = render_context_read(ctx, &img, err);
    if (st == SY_OK) st = cli_write_png(&img, af, path, err);
    else sy_atomic_abort(af);
    sy_image_free(&img);
    return st;
}

void cli_sun(const render_camera *first_view, render_frame_desc *frame)
{
    frame->sun_azimuth_deg = fmodf(first_view->yaw_deg + 135.0f, 360.0f);
    frame->sun_elevation_deg = 32.0f;
}
