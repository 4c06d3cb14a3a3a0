#include "scene/scene.h"

#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#include <ini.h>

/* Every setting is one entry of this table: its section and key, how its
 * text is read and the range it must lie in. Values are kept as text with
 * the place they came from, and turned into descriptors on demand. */

typedef enum { _K_TEXT, _K_PATH, _K_SIZE, _K_HEIGHT, _K_U64, _K_INT } _key_kind;

typedef struct {
    const char *section;
    const char *key;
    _key_kind kind;
    double lo, hi; /* _K_INT range */
} _key_def;

static const _key_def _keys[] = {
    {"terrain", "source", _K_PATH, 0, 0},
    {"terrain", "size_x_m", _K_SIZE, 0, 0},
    {"terrain", "size_z_m", _K_SIZE, 0, 0},
    {"terrain", "height_min_m", _K_HEIGHT, 0, 0},
    {"terrain", "height_max_m", _K_HEIGHT, 0, 0},
    {"terrain", "seed", _K_U64, 0, 0},
    {"terrain", "resolution", _K_INT, TERRAIN_MIN_SIDE, TERRAIN_MAX_SIDE},
    {"terrain", "raw_width", _K_INT, 0, TERRAIN_MAX_SIDE},
    {"terrain", "raw_height", _K_INT, 0, TERRAIN_MAX_SIDE},
};
#define _NKEYS (sizeof _keys / sizeof _keys[0])

struct scene_config {
    char *value[_NKEYS]; /* text as given (paths resolved) */
    char *where[_NKEYS]; /* "file:line" or the flag */
    terrain_desc terrain;
};

static int _key_index(const char *section, const char *key)
{
    for (size_t k = 0; k < _NKEYS; k++)
        if (strcmp(_keys[k].section, section) == 0 && strcmp(_keys[k].key, key) == 0) return (int)k;
    return -1;
}

static int _section_known(const char *section)
{
    for (size_t k = 0; k < _NKEYS; k++)
        if (strcmp(_keys[k].section, section) == 0) return 1;
    return 0;
}

static void _known_keys(const char *section, char *buf, size_t n)
{
    buf[0] = '\0';
    for (size_t k = 0; k < _NKEYS; k++)
        if (strcmp(_keys[k].section, section) == 0) {
            size_t len = strlen(buf);
            snprintf(buf + len, n - len, "%s%s", len ? ", " : "", _keys[k].key);
        }
}

static int _parse_double(const char *text, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    if (end == text || *end != '\0' || errno == ERANGE || !isfinite(v)) return 0;
    *out = v;
    return 1;
}

/* Checks a value against its key's rules; on success *canon holds the text
 * to store (a resolved path for paths). */
static sy_status _check(const _key_def *d, const char *value, const char *where, const char *base,
                        char **canon, sy_error *err)
{
    double v;
    *canon = NULL;
    switch (d->kind) {
    case _K_TEXT:
        break;
    case _K_PATH:
        if (!value[0])
            return sy_fail(err, SY_ERR_INPUT, "%s: %s.%s is empty", where, d->section, d->key);
        if (base && strcmp(value, "procedural") != 0 && strncmp(value, "builtin:", 8) != 0) {
            *canon = sy_path_join_dir(base, value);
            if (!*canon) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
            return SY_OK;
        }
        break;
    case _K_SIZE:
        if (strcmp(value, "auto") == 0) break;
        if (!_parse_double(value, &v) || !(v > 0.0) || v > 1e7)
            return sy_fail(err, SY_ERR_INPUT,
                           "%s: %s.%s = '%s': must be a size in metres, 0 < size <= 1e7, or auto",
                           where, d->section, d->key, value);
        break;
    case _K_HEIGHT:
        if (!_parse_double(value, &v) || fabs(v) > 1e6)
            return sy_fail(err, SY_ERR_INPUT, "%s: %s.%s = '%s': must be a height in metres within +-1e6",
                           where, d->section, d->key, value);
        break;
    case _K_U64: {
        char *end;
        errno = 0;
        unsigned long long u = strtoull(value, &end, 10);
        (void)u;
        if (value[0] == '-' || end == value || *end || errno == ERANGE)
            return sy_fail(err, SY_ERR_INPUT, "%s: %s.%s = '%s': must be an integer 0..18446744073709551615",
                           where, d->section, d->key, value);
        break;
    }
    case _K_INT: {
        char *end;
        errno = 0;
        long n = strtol(value, &end, 10);
        if (end == value || *end || errno == ERANGE || (double)n < d->lo || (double)n > d->hi)
            return sy_fail(err, SY_ERR_INPUT, "%s: %s.%s = '%s': must be an integer %g..%g", where,
                           d->section, d->key, value, d->lo, d->hi);
        break;
    }
    }
    *canon = sy_strdup(value);
    return *canon ? SY_OK : sy_fail(err, SY_ERR_RUNTIME, "out of memory");
}

static sy_status _assign(scene_config *cfg, const char *section, const char *key, const char *value,
                         const char *where, const char *base, sy_error *err)
{
    if (!_section_known(section))
        return sy_fail(err, SY_ERR_INPUT, "%s: unknown section [%s] (known: [terrain])", where, section);
    int k = _key_index(section, key);
    if (k < 0) {
        char known[512];
        _known_keys(section, known, sizeof known);
        return sy_fail(err, SY_ERR_INPUT, "%s: unknown key '%s' in [%s] (known: %s)", where, key, section,
                       known);
    }
    char *canon, *w = sy_strdup(where);
    sy_status st = w ? _check(&_keys[k], value, where, base, &canon, err)
                     : sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    if (st) {
        sy_free(w);
        return st;
    }
    sy_free(cfg->value[k]);
    sy_free(cfg->where[k]);
    cfg->value[k] = canon;
    cfg->where[k] = w;
    return SY_OK;
}

/* ---- INI text through inih, one line at a time so errors know their line */

typedef struct {
    scene_config *cfg;
    const char *name;
    const char *p, *end;
    int line;
    int too_long;
    sy_error *err;
} _ini_state;

static char *_ini_reader(char *str, int num, void *stream)
{
    _ini_state *s = stream;
    if (s->p >= s->end) return NULL;
    const char *nl = memchr(s->p, '\n', (size_t)(s->end - s->p));
    size_t len = nl ? (size_t)(nl - s->p) + 1 : (size_t)(s->end - s->p);
    s->line++;
    if (len + 1 > (size_t)num) {
        s->too_long = 1;
        len = (size_t)num - 1;
    }
    memcpy(str, s->p, len);
    str[len] = '\0';
    s->p = nl ? nl + 1 : s->end;
    return str;
}

static int _ini_handler(void *user, const char *section, const char *key, const char *value)
{
    _ini_state *s = user;
    if (s->too_long) return 0;
    char where[600];
    snprintf(where, sizeof where, "%s:%d", s->name, s->line);
    return _assign(s->cfg, section, key, value, where, s->name, s->err) == SY_OK;
}

sy_status scene_config_load_text(scene_config *cfg, const char *text, const char *name, sy_error *err)
{
    enum { MAX_LINE = 4096 };
    ini_use_stack = false;
    ini_max_line = MAX_LINE;
    ini_stop_on_first_error = true;
    ini_allow_multiline = false;
    sy_error local = {0};
    _ini_state s = {cfg, name, text, text + strlen(text), 0, 0, &local};
    int line = ini_parse_stream(_ini_reader, &s, _ini_handler, &s);
    if (local.status) return sy_fail(err, local.status, "%s", local.msg);
    if (s.too_long)
        return sy_fail(err, SY_ERR_INPUT, "%s:%d: line longer than %d characters", name, s.line, MAX_LINE);
    if (line > 0)
        return sy_fail(err, SY_ERR_INPUT, "%s:%d: not a '[section]' or 'key = value' line", name, line);
    if (line < 0) return sy_fail(err, SY_ERR_RUNTIME, "%s: out of memory while parsing", name);
    return SY_OK;
}

static void _clear(scene_config *cfg)
{
    for (size_t k = 0; k < _NKEYS; k++) {
        sy_free(cfg->value[k]);
        sy_free(cfg->where[k]);
        cfg->value[k] = cfg->where[k] = NULL;
    }
}

sy_status scene_config_create(scene_config **out, sy_error *err)
{
    *out = NULL;
    scene_config *cfg = sy_calloc(1, sizeof *cfg);
    if (!cfg) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    sy_status st = scene_config_load_text(cfg, scene_default_ini, "data/default.ini", err);
    if (st) {
        scene_config_destroy(cfg);
        return st;
    }
    *out = cfg;
    return SY_OK;
}

void scene_config_destroy(scene_config *cfg)
{
    if (!cfg) return;
    _clear(cfg);
    sy_free(cfg);
}

sy_status scene_config_load_file(scene_config *cfg, const char *path, sy_error *err)
{
    void *text;
    size_t size;
    sy_status st = sy_file_read(path, &text, &size, err);
    if (st) return st;
    if (memchr(text, '\0', size)) {
        sy_free(text);
        return sy_fail(err, SY_ERR_INPUT, "%s: not a text file", path);
    }
    /* A scene file replaces the defaults as a whole: start from the
     * built-in scene, then apply the file, so omitted keys keep defaults. */
    _clear(cfg);
    st = scene_config_load_text(cfg, scene_default_ini, "data/default.ini", err);
    if (st == SY_OK) st = scene_config_load_text(cfg, text, path, err);
    sy_free(text);
    return st;
}

sy_status scene_config_set(scene_config *cfg, const char *assignment, const char *where,
                           sy_error *err)
{
    const char *eq = strchr(assignment, '=');
    const char *dot = strchr(assignment, '.');
    if (!eq || !dot || dot > eq || dot == assignment || dot + 1 == eq)
        return sy_fail(err, SY_ERR_INPUT, "%s '%s': expected section.key=value", where, assignment);
    char section[128], key[256];
    size_t slen = (size_t)(dot - assignment), klen = (size_t)(eq - dot - 1);
    if (slen >= sizeof section || klen >= sizeof key)
        return sy_fail(err, SY_ERR_INPUT, "%s '%s': name too long", where, assignment);
    memcpy(section, assignment, slen);
    section[slen] = '\0';
    memcpy(key, dot + 1, klen);
    key[klen] = '\0';
    return _assign(cfg, section, key, eq + 1, where, NULL, err);
}

const char *scene_config_get(const scene_config *cfg, const char *section, const char *key)
{
    int k = _key_index(section, key);
    return k < 0 ? NULL : cfg->value[k];
}

static double _num(const scene_config *cfg, const char *section, const char *key)
{
    const char *v = scene_config_get(cfg, section, key);
    return v && strcmp(v, "auto") != 0 ? strtod(v, NULL) : 0.0;
}

const terrain_desc *scene_config_terrain(const scene_config *cfg)
{
    scene_config *c = (scene_config *)cfg; /* the descriptor is a cache of the text */
    const char *seed = scene_config_get(cfg, "terrain", "seed");
    c->terrain = (terrain_desc){
        .source = scene_config_get(cfg, "terrain", "source"),
        .size_x_m = (float)_num(cfg, "terrain", "size_x_m"),
        .size_z_m = (float)_num(cfg, "terrain", "size_z_m"),
        .height_min_m = (float)_num(cfg, "terrain", "height_min_m"),
        .height_max_m = (float)_num(cfg, "terrain", "height_max_m"),
        .seed = seed ? strtoull(seed, NULL, 10) : 0,
        .resolution = (int)_num(cfg, "terrain", "resolution"),
        .raw_width = (int)_num(cfg, "terrain", "raw_width"),
        .raw_height = (int)_num(cfg, "terrain", "raw_height"),
    };
    return &c->terrain;
}

sy_status scene_build(const scene_config *cfg, scene *out, sy_error *err)
{
    memset(out, 0, sizeof *out);
    const terrain_desc *td = scene_config_terrain(cfg);
    if (!(td->height_max_m > td->height_min_m)) {
        int k = _key_index("terrain", "height_max_m");
        return sy_fail(err, SY_ERR_INPUT, "%s: terrain.height_max_m = %g must be above height_min_m = %g",
                       cfg->where[k] ? cfg->where[k] : "scene", (double)td->height_max_m,
                       (double)td->height_min_m);
    }
    sy_status st = terrain_load(td, &out->terrain, err);
    if (st == SY_OK) st = terrain_chunks_create(&out->terrain, 0, &out->chunks, err);
    if (st) scene_free(out);
    return st;
}

void scene_free(scene *s)
{
    if (!s) return;
    terrain_chunks_free(&s->chunks);
    terrain_free(&s->terrain);
}
