#include "scene/scene.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <ini.h>

/* Every setting a scene may hold is one row of this table: its section,
 * its key, how its text is read and the range it must lie in. Sections
 * named "species.NAME" all follow the "species" rows, and those named
 * "obstacle.NAME" the "obstacle" rows. Values are kept as
 * text with the place they came from, and turned into descriptors on
 * demand, so an error found late can still name its file and line. */

typedef enum {
    _K_PATH, _K_SIZE, _K_HEIGHT, _K_U64, _K_U64_AUTO, _K_INT, _K_FLOAT, _K_FLOAT_AUTO, _K_CHOICE,
    _K_POSITION, /* x, y, z in metres; y may be auto */
    _K_SCALE3,   /* one number, or three (x, y, z), each in lo..hi */
    _K_ALTITUDE  /* a height in metres, or a share of the terrain's height range ("80%") */
} _key_kind;

typedef struct {
    const char *section;
    const char *key;
    _key_kind kind;
    double lo, hi;       /* numeric range */
    const char *choices; /* _K_CHOICE: "a|b" */
} _key_def;

static const _key_def _keys[] = {
    {"scene", "seed", _K_U64, 0, 0, NULL},
    {"scene", "cell_m", _K_FLOAT, 8, 1024, NULL},
    {"scene", "tile_m", _K_FLOAT, 8, 1024, NULL},
    {"scene", "plants", _K_CHOICE, 0, 0, "on|off"},
    {"scene", "lod_scale", _K_FLOAT, 0.05, 20, NULL},
    {"scene", "visibility_m", _K_FLOAT, 100, 1e6, NULL},
    {"scene", "terrain_error_px", _K_FLOAT, 0.5, 50, NULL},
    {"terrain", "source", _K_PATH, 0, 0, NULL},
    {"terrain", "size_x_m", _K_SIZE, 0, 0, NULL},
    {"terrain", "size_z_m", _K_SIZE, 0, 0, NULL},
    {"terrain", "height_min_m", _K_HEIGHT, 0, 0, NULL},
    {"terrain", "height_max_m", _K_HEIGHT, 0, 0, NULL},
    {"terrain", "seed", _K_U64_AUTO, 0, 0, NULL},
    {"terrain", "resolution", _K_INT, TERRAIN_MIN_SIDE, TERRAIN_MAX_SIDE, NULL},
    {"terrain", "raw_width", _K_INT, 0, TERRAIN_MAX_SIDE, NULL},
    {"terrain", "raw_height", _K_INT, 0, TERRAIN_MAX_SIDE, NULL},
    {"wind", "speed_min", _K_FLOAT, 0, 100, NULL},
    {"wind", "speed_max", _K_FLOAT, 0, 100, NULL},
    {"wind", "inc_min", _K_FLOAT, 1e-6, 100, NULL},
    {"wind", "inc_max", _K_FLOAT, 1e-6, 100, NULL},
    {"wind", "volatility", _K_FLOAT, 50, 10000, NULL},
    {"wind", "dir_min_deg", _K_FLOAT, 0, 360, NULL},
    {"wind", "dir_max_deg", _K_FLOAT, 0, 360, NULL},
    {"wind", "seed", _K_U64_AUTO, 0, 0, NULL},
    {"wind", "cell_m", _K_FLOAT, 1, 10000, NULL},
    {"wind", "front_speed_mps", _K_FLOAT_AUTO, 0.1, 1000, NULL},
    {"wind", "noise_scale_m", _K_FLOAT, 1, 1e6, NULL},
    {"wind", "noise_amount", _K_FLOAT, 0, 1, NULL},
    {"wind", "exposure", _K_FLOAT, 0, 1, NULL},
    {"wind", "pendulum", _K_CHOICE, 0, 0, "smooth|seed"},
    {"species", "model", _K_PATH, 0, 0, NULL},
    {"species", "texture.", _K_PATH, 0, 0, NULL}, /* texture.MATERIAL: any material name */
    {"species", "seed", _K_U64, 0, 0, NULL},
    {"species", "variants", _K_INT, 1, VEG_MAX_VARIANTS, NULL},
    {"species", "length", _K_FLOAT, 1, 100000, NULL},
    {"species", "damping", _K_FLOAT, 1e-6, 1, NULL},
    {"species", "upper_weight", _K_FLOAT, 0, 1, NULL},
    {"species", "distance_weight", _K_FLOAT, 0, 1, NULL},
    {"species", "flutter", _K_FLOAT, 0, 1, NULL},
    {"species", "weight_channel", _K_CHOICE, 0, 0, "height|r|g|b|a"},
    {"species", "lod1_ratio", _K_FLOAT, 0.01, 1, NULL},
    {"species", "lod1_silhouette", _K_FLOAT, 0.01, 1, NULL},
    {"species", "scale", _K_FLOAT, 1e-6, 1e6, NULL},
    {"species", "up_axis", _K_CHOICE, 0, 0, "auto|y|z"},
    {"species", "kind", _K_CHOICE, 0, 0, "auto|tree|shrub|ground_cover"},
    {"species", "density_per_ha", _K_FLOAT, 1e-6, 1e6, NULL},
    {"species", "min_spacing_m", _K_FLOAT, 0.01, 100, NULL},
    {"species", "altitude_min_m", _K_ALTITUDE, 0, 0, NULL},
    {"species", "altitude_max_m", _K_ALTITUDE, 0, 0, NULL},
    {"species", "slope_min_deg", _K_FLOAT, 0, 90, NULL},
    {"species", "slope_max_deg", _K_FLOAT, 0.01, 90, NULL},
    {"species", "mask", _K_PATH, 0, 0, NULL},
    {"species", "cluster", _K_FLOAT, 0, 1, NULL},
    {"species", "cluster_scale_m", _K_FLOAT, 1, 1e5, NULL},
    {"species", "scale_min", _K_FLOAT, 0.01, 100, NULL},
    {"species", "scale_max", _K_FLOAT, 0.01, 100, NULL},
    {"species", "yaw_min_deg", _K_FLOAT, -360, 720, NULL},
    {"species", "yaw_max_deg", _K_FLOAT, -360, 720, NULL},
    {"species", "align_to_normal", _K_FLOAT, 0, 1, NULL},
    {"species", "on_obstacles", _K_CHOICE, 0, 0, "yes|no"},
    {"obstacle", "model", _K_PATH, 0, 0, NULL},
    {"obstacle", "up_axis", _K_CHOICE, 0, 0, "auto|y|z"},
    {"obstacle", "position", _K_POSITION, 0, 0, NULL},
    {"obstacle", "yaw_deg", _K_FLOAT, -360, 360, NULL},
    {"obstacle", "scale", _K_SCALE3, 1e-3, 1e6, NULL},
    {"obstacle", "mode", _K_CHOICE, 0, 0, "blocks|carries"},
};
#define _NKEYS (sizeof _keys / sizeof _keys[0])

typedef struct {
    char *section, *key, *value, *where;
    unsigned gen; /* the load or --set that gave the value */
    int builtin;  /* from the built-in default scene, not from a user's file or flag */
} _entry;

struct scene_config {
    _entry *e;
    size_t n, cap;
    unsigned gen;
    char *cache_dir; /* scene_config_set_cache_dir */
};

static const char *_template(const char *section)
{
    if (strncmp(section, "species.", 8) == 0) return "species";
    if (strncmp(section, "obstacle.", 9) == 0) return "obstacle";
    /* A bare [obstacle] would be no obstacle at all: not a section. */
    return strcmp(section, "obstacle") == 0 ? "" : section;
}

static const _key_def *_key_def_of(const char *section, const char *key)
{
    const char *t = _template(section);
    for (size_t k = 0; k < _NKEYS; k++) {
        if (strcmp(_keys[k].section, t) != 0) continue;
        size_t n = strlen(_keys[k].key);
        /* A key ending in '.' names a family: "texture." takes texture.ANY. */
        if (_keys[k].key[n - 1] == '.' ? strncmp(_keys[k].key, key, n) == 0 && key[n] : strcmp(_keys[k].key, key) == 0)
            return &_keys[k];
    }
    return NULL;
}

static int _section_known(const char *section)
{
    const char *t = _template(section);
    for (size_t k = 0; k < _NKEYS; k++)
        if (strcmp(_keys[k].section, t) == 0) return 1;
    return 0;
}

static void _known_keys(const char *section, char *buf, size_t n)
{
    const char *t = _template(section);
    buf[0] = '\0';
    for (size_t k = 0; k < _NKEYS; k++)
        if (strcmp(_keys[k].section, t) == 0) {
            size_t len = strlen(buf);
            snprintf(buf + len, n - len, "%s%s%s", len ? ", " : "", _keys[k].key,
                     _keys[k].key[strlen(_keys[k].key) - 1] == '.' ? "NAME" : "");
        }
}

static int _parse_double(const char *text, double *out)
{
    char *end;
    errno = 0;
    double v = sy_strtod(text, &end);
    if (end == text || *end != '\0' || errno == ERANGE || !isfinite(v)) return 0;
    *out = v;
    return 1;
}

static int _blank(char c) { return c == ' ' || c == '\t'; }

/* An altitude: metres, or "P%" (P in 0..100, a share of the terrain's
 * height range, known only once the terrain is loaded). Returns 1 for
 * metres, 2 for a share (*out then 0..1), 0 for anything else. */
static int _parse_altitude(const char *text, double *out)
{
    size_t len = strlen(text);
    while (len && _blank(text[len - 1])) len--;
    if (len && text[len - 1] == '%') {
        char num[64];
        len--;
        while (len && _blank(text[len - 1])) len--;
        if (len == 0 || len >= sizeof num) return 0;
        memcpy(num, text, len);
        num[len] = '\0';
        double p;
        if (!_parse_double(num, &p) || !(p >= 0.0 && p <= 100.0)) return 0;
        *out = p / 100.0;
        return 2;
    }
    double m;
    if (!_parse_double(text, &m) || fabs(m) > 1e6) return 0;
    *out = m;
    return 1;
}

/* Comma-separated numbers, at most `max`; where bit k of auto_ok is set,
 * item k may be "auto" (read as NAN). Returns how many were read, or -1
 * when an item is no finite number or there are too many. */
static int _parse_list(const char *text, double *out, int max, unsigned auto_ok)
{
    for (int n = 0;; text++) {
        const char *comma = strchr(text, ',');
        size_t len = comma ? (size_t)(comma - text) : strlen(text);
        while (len && _blank(*text)) text++, len--;
        while (len && _blank(text[len - 1])) len--;
        char item[64];
        if (n == max || len == 0 || len >= sizeof item) return -1;
        memcpy(item, text, len);
        item[len] = '\0';
        if (((auto_ok >> n) & 1u) && strcmp(item, "auto") == 0) out[n] = NAN;
        else if (!_parse_double(item, &out[n])) return -1;
        n++;
        if (!comma) return n;
        text = comma;
    }
}

/* Checks a value against its key's rules; on success *canon holds the text
 * to store (a resolved path for paths). */
static sy_status _check(const _key_def *d, const char *section, const char *key, const char *value,
                        const char *where, const char *base, char **canon, sy_error *err)
{
    double v;
    *canon = NULL;
    switch (d->kind) {
    case _K_PATH:
        if (!value[0]) return sy_fail(err, SY_ERR_INPUT, "%s: %s.%s is empty", where, section, key);
        if (strcmp(d->section, "obstacle") == 0 && strncmp(value, "builtin:", 8) == 0 && strcmp(value, "builtin:box") != 0)
            return sy_fail(err, SY_ERR_INPUT, "%s: %s.%s = '%s': the built-in obstacle is builtin:box; others are model files",
                           where, section, key, value);
        if (base && strcmp(value, "procedural") != 0 && strncmp(value, "builtin:", 8) != 0) {
            *canon = sy_path_join_dir(base, value);
            if (!*canon) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
            return SY_OK;
        }
        break;
    case _K_SIZE:
        if (strcmp(value, "auto") == 0) break;
        if (!_parse_double(value, &v) || !(v >= 1.0) || v > 1e7)
            return sy_fail(err, SY_ERR_INPUT, "%s: %s.%s = '%s': must be a size in metres, 1..1e7, or auto",
                           where, section, key, value);
        break;
    case _K_HEIGHT:
        if (!_parse_double(value, &v) || fabs(v) > 1e6)
            return sy_fail(err, SY_ERR_INPUT, "%s: %s.%s = '%s': must be a height in metres within +-1e6", where,
                           section, key, value);
        break;
    case _K_ALTITUDE:
        if (!_parse_altitude(value, &v))
            return sy_fail(err, SY_ERR_INPUT, "%s: %s.%s = '%s': must be a height in metres within +-1e6, or a share "
                           "of the terrain's height range 0%%..100%%", where, section, key, value);
        break;
    case _K_FLOAT_AUTO:
        if (strcmp(value, "auto") == 0) break;
        /* fall through */
    case _K_FLOAT:
        if (!_parse_double(value, &v) || v < d->lo || v > d->hi)
            return sy_fail(err, SY_ERR_INPUT, "%s: %s.%s = '%s': must be a number %g..%g%s", where, section, key,
                           value, d->lo, d->hi, d->kind == _K_FLOAT_AUTO ? " or auto" : "");
        break;
    case _K_U64_AUTO:
        if (strcmp(value, "auto") == 0) break;
        /* fall through */
    case _K_U64: {
        char *end;
        errno = 0;
        unsigned long long u = strtoull(value, &end, 10);
        (void)u;
        if (value[0] == '-' || end == value || *end || errno == ERANGE)
            return sy_fail(err, SY_ERR_INPUT, "%s: %s.%s = '%s': must be an integer 0..18446744073709551615%s", where,
                           section, key, value, d->kind == _K_U64_AUTO ? " or auto" : "");
        break;
    }
    case _K_INT: {
        char *end;
        errno = 0;
        long n = strtol(value, &end, 10);
        if (end == value || *end || errno == ERANGE || (double)n < d->lo || (double)n > d->hi)
            return sy_fail(err, SY_ERR_INPUT, "%s: %s.%s = '%s': must be an integer %g..%g", where, section, key,
                           value, d->lo, d->hi);
        break;
    }
    case _K_POSITION: {
        double p[3];
        if (_parse_list(value, p, 3, 2u) != 3 || fabs(p[0]) > 1e7 || fabs(p[2]) > 1e7 || fabs(p[1]) > 1e6)
            return sy_fail(err, SY_ERR_INPUT, "%s: %s.%s = '%s': must be x, y, z in metres (x and z within +-1e7, "
                           "y within +-1e6 or auto)", where, section, key, value);
        break;
    }
    case _K_SCALE3: {
        double f[3];
        int n = _parse_list(value, f, 3, 0u), ok = n == 1 || n == 3;
        for (int k = 0; k < n && ok; k++) ok = f[k] >= d->lo && f[k] <= d->hi;
        if (!ok)
            return sy_fail(err, SY_ERR_INPUT, "%s: %s.%s = '%s': must be one number %g..%g, or three (x, y, z)", where,
                           section, key, value, d->lo, d->hi);
        break;
    }
    case _K_CHOICE: {
        size_t n = strlen(value);
        int ok = 0;
        for (const char *c = d->choices; *c;) {
            const char *bar = strchr(c, '|');
            size_t len = bar ? (size_t)(bar - c) : strlen(c);
            ok |= len == n && strncmp(c, value, n) == 0;
            c += len + (bar ? 1 : 0);
        }
        if (!ok)
            return sy_fail(err, SY_ERR_INPUT, "%s: %s.%s = '%s': must be one of %s", where, section, key, value,
                           d->choices);
        break;
    }
    }
    *canon = sy_strdup(value);
    return *canon ? SY_OK : sy_fail(err, SY_ERR_RUNTIME, "out of memory");
}

static _entry *_find(const scene_config *cfg, const char *section, const char *key)
{
    for (size_t k = 0; k < cfg->n; k++)
        if (strcmp(cfg->e[k].section, section) == 0 && strcmp(cfg->e[k].key, key) == 0) return &cfg->e[k];
    return NULL;
}

static void _entry_free(_entry *e)
{
    sy_free(e->section);
    sy_free(e->key);
    sy_free(e->value);
    sy_free(e->where);
}

static sy_status _assign(scene_config *cfg, const char *section, const char *key, const char *value,
                         const char *where, const char *base, int builtin, sy_error *err)
{
    const _entry *before = _find(cfg, section, key);
    if (before && before->gen == cfg->gen)
        return sy_fail(err, SY_ERR_INPUT, "%s: %s.%s is set twice (first at %s)", where, section, key, before->where);
    if (!_section_known(section))
        return sy_fail(err, SY_ERR_INPUT,
                       "%s: unknown section [%s] (known: [scene], [terrain], [wind], [species.NAME], [obstacle.NAME])",
                       where, section);
    int species = strncmp(section, "species.", 8) == 0;
    if (species || strncmp(section, "obstacle.", 9) == 0) {
        const char *name = section + (species ? 8 : 9);
        int ok = name[0] != '\0' && strlen(name) <= 64;
        for (const char *c = name; *c; c++) ok &= sy_ascii_isalnum((unsigned char)*c) || *c == '_' || *c == '-';
        if (!ok)
            return sy_fail(err, SY_ERR_INPUT, "%s: %s name '%s': use 1..64 letters, digits, '_' or '-'", where,
                           species ? "species" : "obstacle", name);
    }
    const _key_def *d = _key_def_of(section, key);
    if (!d) {
        char known[512];
        _known_keys(section, known, sizeof known);
        return sy_fail(err, SY_ERR_INPUT, "%s: unknown key '%s' in [%s] (known: %s)", where, key, section, known);
    }
    char *canon;
    sy_status st = _check(d, section, key, value, where, base, &canon, err);
    if (st) return st;
    char *w = sy_strdup(where);
    _entry *e = _find(cfg, section, key);
    if (!w || (!e && !sy_grow((void **)&cfg->e, &cfg->cap, cfg->n + 1, sizeof *cfg->e))) {
        sy_free(canon);
        sy_free(w);
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    }
    if (e) {
        sy_free(e->value);
        sy_free(e->where);
    } else {
        e = &cfg->e[cfg->n];
        e->builtin = builtin; /* new here: nothing to move below */
        e->section = sy_strdup(section);
        e->key = sy_strdup(key);
        if (!e->section || !e->key) {
            sy_free(e->section);
            sy_free(e->key);
            sy_free(canon);
            sy_free(w);
            return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
        }
        cfg->n++;
    }
    /* A species of a user's own that takes the name of a default one is
     * ordered where the user wrote it, not in the default's place: the
     * order of species is the order plants are placed in. */
    if (species && e->builtin && !builtin) {
        _entry moved = *e;
        size_t at = (size_t)(e - cfg->e);
        memmove(cfg->e + at, cfg->e + at + 1, (cfg->n - at - 1) * sizeof *cfg->e);
        e = &cfg->e[cfg->n - 1];
        *e = moved;
    }
    e->value = canon;
    e->where = w;
    e->gen = cfg->gen;
    e->builtin = builtin;
    return SY_OK;
}

/* ---- INI text through inih, one line at a time so errors know their line */

enum { _MAX_LINE = 4096 };
/* Every section a scene may hold and some: past it, a header given twice
 * is still refused where it sets a key twice. */
enum { _MAX_SECTIONS = 16 + SCENE_MAX_SPECIES + SCENE_MAX_OBSTACLES };

typedef struct {
    scene_config *cfg;
    const char *name;
    int builtin; /* the text is the built-in default scene */
    const char *p, *end;
    int line;
    int too_long;
    int bad_header; /* the line of a section header that is wrong */
    const char *why; /* what is wrong; NULL: given twice */
    char sections[_MAX_SECTIONS][72]; /* headers seen, to refuse one given twice */
    int section_line[_MAX_SECTIONS];
    int nsections;
    char dup_name[72];
    int dup_first;
    /* inih copies a section name into a fixed buffer and cuts what does not
     * fit; the raw text tells what the file really said. */
    char raw[_MAX_LINE];  /* the current line as read, before inih edits it */
    size_t header_len;    /* length of the current section's name in the file */
    int header_line;
    sy_error *err;
} _ini_state;

/* A "[name]" line: nothing but a comment may follow, and each section
 * comes once, so a repeated or misspelt header is not silently merged. */
static void _ini_header(_ini_state *s, const char *line, size_t len)
{
    const char *p = line, *end = line + len;
    while (p < end && isspace((unsigned char)*p)) p++; /* as inih skips */
    if (p == end || *p != '[') return;
    const char *close = memchr(p, ']', (size_t)(end - p));
    if (!close) return; /* inih reports it */
    for (const char *q = close + 1; q < end && *q != ';' && *q != '#'; q++)
        if (!isspace((unsigned char)*q)) {
            s->bad_header = s->line, s->why = "text after the section's ']'";
            return;
        }
    size_t n = (size_t)(close - p - 1);
    s->header_len = n;
    s->header_line = s->line;
    if (n >= sizeof s->sections[0]) return; /* the length check reports it */
    for (int k = 0; k < s->nsections; k++)
        if (strlen(s->sections[k]) == n && memcmp(s->sections[k], p + 1, n) == 0) {
            s->bad_header = s->line, s->why = NULL, s->dup_first = s->section_line[k];
            memcpy(s->dup_name, s->sections[k], n + 1);
            return;
        }
    if (s->nsections < _MAX_SECTIONS) {
        memcpy(s->sections[s->nsections], p + 1, n);
        s->sections[s->nsections][n] = '\0';
        s->section_line[s->nsections++] = s->line;
    }
}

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
    /* inih skips a UTF-8 byte order mark before the first line. */
    size_t bom = s->line == 1 && len >= 3 && memcmp(str, "\xEF\xBB\xBF", 3) == 0 ? 3 : 0;
    memcpy(s->raw, str + bom, len - bom + 1);
    s->p = nl ? nl + 1 : s->end;
    _ini_header(s, s->raw, len - bom);
    return s->bad_header ? NULL : str;
}

/* The key of a "key = value" line as the file has it: what inih takes,
 * the text before the first '=' or ':', without surrounding blanks. */
static size_t _ini_raw_key_len(const char *line)
{
    while (*line && isspace((unsigned char)*line)) line++;
    size_t n = strcspn(line, "=:");
    while (n && isspace((unsigned char)line[n - 1])) n--;
    return n;
}

/* A name inih cut to fit its buffer would silently be another name (two
 * long species would become one), so it is refused, with the most that fits:
 * the length inih cut it to. */
static int _ini_truncated(_ini_state *s, const char *section, const char *key)
{
    size_t n = strlen(section);
    if (n < s->header_len) {
        sy_fail(s->err, SY_ERR_INPUT, "%s:%d: section [%.*s...] is %zu characters long; a section name may have at most %zu",
                s->name, s->header_line, (int)n, section, s->header_len, n);
        return 1;
    }
    size_t raw = _ini_raw_key_len(s->raw), k = strlen(key);
    if (k < raw) {
        sy_fail(s->err, SY_ERR_INPUT, "%s:%d: key '%.*s...' is %zu characters long; a key may have at most %zu", s->name,
                s->line, (int)k, key, raw, k);
        return 1;
    }
    return 0;
}

static int _ini_handler(void *user, const char *section, const char *key, const char *value)
{
    _ini_state *s = user;
    if (s->too_long || _ini_truncated(s, section, key)) return 0;
    char where[600];
    snprintf(where, sizeof where, "%s:%d", s->name, s->line);
    return _assign(s->cfg, section, key, value, where, s->name, s->builtin, s->err) == SY_OK;
}

static sy_status _ini_result(const _ini_state *s, int line, int max_line, sy_error *err)
{
    if (s->err->status) return sy_fail(err, s->err->status, "%s", s->err->msg);
    if (s->bad_header && s->why) return sy_fail(err, SY_ERR_INPUT, "%s:%d: %s", s->name, s->bad_header, s->why);
    if (s->bad_header)
        return sy_fail(err, SY_ERR_INPUT, "%s:%d: section [%s] again (first at line %d); give each section once",
                       s->name, s->bad_header, s->dup_name, s->dup_first);
    if (s->too_long)
        return sy_fail(err, SY_ERR_INPUT, "%s:%d: line longer than %d characters", s->name, s->line, max_line);
    if (line > 0)
        return sy_fail(err, SY_ERR_INPUT, "%s:%d: not a '[section]' or 'key = value' line", s->name, line);
    if (line < 0) return sy_fail(err, SY_ERR_RUNTIME, "%s: out of memory while parsing", s->name);
    return SY_OK;
}

static sy_status _load_text(scene_config *cfg, const char *text, const char *name, int builtin, sy_error *err)
{
    ini_use_stack = false;
    /* Without realloc inih's heap line buffer is its initial size, so that
     * is the line limit. */
    ini_max_line = _MAX_LINE;
    ini_initial_alloc = _MAX_LINE;
    ini_allow_realloc = false;
    ini_stop_on_first_error = true;
    ini_allow_multiline = false;
    sy_error local = {0};
    _ini_state *s = sy_calloc(1, sizeof *s);
    if (!s) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    *s = (_ini_state){.cfg = cfg, .name = name, .builtin = builtin, .p = text, .end = text + strlen(text), .err = &local};
    cfg->gen++; /* keys given twice in this text are refused */
    int line = ini_parse_stream(_ini_reader, s, _ini_handler, s);
    sy_status st = _ini_result(s, line, _MAX_LINE, err);
    sy_free(s);
    return st;
}

sy_status scene_config_load_text(scene_config *cfg, const char *text, const char *name, sy_error *err)
{
    return _load_text(cfg, text, name, 0, err);
}

static void _clear(scene_config *cfg)
{
    for (size_t k = 0; k < cfg->n; k++) _entry_free(&cfg->e[k]);
    cfg->n = 0;
}

/* The built-in scene's name in messages; which settings came from it is
 * told by _entry.builtin, since a user's file may have the same name. */
#define _DEFAULT_NAME "data/default.ini"

static sy_status _load_default(scene_config *cfg, sy_error *err)
{
    return _load_text(cfg, scene_default_ini, _DEFAULT_NAME, 1, err);
}

sy_status scene_config_create(scene_config **out, sy_error *err)
{
    *out = NULL;
    scene_config *cfg = sy_calloc(1, sizeof *cfg);
    if (!cfg) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    sy_status st = _load_default(cfg, err);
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
    sy_free(cfg->e);
    sy_free(cfg->cache_dir);
    sy_free(cfg);
}

sy_status scene_config_set_cache_dir(scene_config *cfg, const char *dir, sy_error *err)
{
    char *copy = dir && dir[0] ? sy_strdup(dir) : NULL;
    if (dir && dir[0] && !copy) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    sy_free(cfg->cache_dir);
    cfg->cache_dir = copy;
    return SY_OK;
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
    /* A scene file replaces the settings as a whole: start from the
     * built-in scene so omitted keys keep their defaults, then apply the
     * file. A file that has species of its own replaces the default ones
     * as a whole, also where it reuses their names: an edited copy of the
     * default scene without grass has no grass. */
    _clear(cfg);
    st = _load_default(cfg, err);
    if (st == SY_OK) st = _load_text(cfg, text, path, 0, err);
    sy_free(text);
    if (st) return st;
    int own_species = 0;
    for (size_t k = 0; k < cfg->n; k++) own_species |= strncmp(cfg->e[k].section, "species.", 8) == 0 && !cfg->e[k].builtin;
    if (!own_species) return SY_OK;
    size_t kept = 0;
    for (size_t k = 0; k < cfg->n; k++) {
        int drop = strncmp(cfg->e[k].section, "species.", 8) == 0 && cfg->e[k].builtin;
        if (drop) _entry_free(&cfg->e[k]);
        else cfg->e[kept++] = cfg->e[k];
    }
    cfg->n = kept;
    return SY_OK;
}

sy_status scene_config_set(scene_config *cfg, const char *assignment, const char *where, sy_error *err)
{
    const char *eq = strchr(assignment, '=');
    const char *dot = strchr(assignment, '.');
    if (!eq || !dot || dot > eq || dot == assignment || dot + 1 == eq)
        return sy_fail(err, SY_ERR_INPUT, "%s '%s': expected section.key=value", where, assignment);
    /* "species.NAME.key" and "obstacle.NAME.key": the section takes two parts. */
    size_t first = (size_t)(dot - assignment);
    if ((first == 7 && strncmp(assignment, "species", 7) == 0) || (first == 8 && strncmp(assignment, "obstacle", 8) == 0)) {
        const char *dot2 = strchr(dot + 1, '.');
        if (!dot2 || dot2 > eq || dot2 == dot + 1 || dot2 + 1 == eq)
            return sy_fail(err, SY_ERR_INPUT, "%s '%s': expected %.*s.NAME.key=value", where, assignment, (int)first,
                           assignment);
        dot = dot2;
    }
    char section[128], key[256];
    size_t slen = (size_t)(dot - assignment), klen = (size_t)(eq - dot - 1);
    if (slen >= sizeof section || klen >= sizeof key)
        return sy_fail(err, SY_ERR_INPUT, "%s '%s': name too long", where, assignment);
    memcpy(section, assignment, slen);
    section[slen] = '\0';
    memcpy(key, dot + 1, klen);
    key[klen] = '\0';
    cfg->gen++; /* a later --set overrides an earlier one */
    return _assign(cfg, section, key, eq + 1, where, NULL, 0, err);
}

/* A path as stored (resolved against the working folder) as it must be
 * written into a file elsewhere: absolute when it is relative and the file
 * is not in the working folder. */
static char *_path_for(const char *value, const char *dest)
{
    if (value[0] == '/' || !strchr(dest, '/') || strncmp(value, "builtin:", 8) == 0 || strcmp(value, "procedural") == 0)
        return sy_strdup(value);
    char cwd[4096];
    return getcwd(cwd, sizeof cwd) ? sy_path_join(cwd, value) : sy_strdup(value);
}

sy_status scene_config_write(const scene_config *cfg, const char *path, const char *comment, sy_error *err)
{
    /* Values the INI reader would cut or misread are refused, not bent. */
    for (size_t k = 0; k < cfg->n; k++) {
        const _entry *e = &cfg->e[k];
        if (strpbrk(e->value, ";#\n\r") || strpbrk(e->section, "[]\n\r"))
            return sy_fail(err, SY_ERR_INPUT, "%s: %s.%s = '%s' cannot be written to a scene file", path, e->section, e->key,
                           e->value);
    }
    sy_atomic_file af;
    sy_status st = sy_atomic_open(&af, path, err);
    if (st) return st;
    if (comment) fprintf(af.fp, "; %s\n", comment);
    /* Sections in the order they first appear, each key once (the value in force). */
    for (size_t k = 0; k < cfg->n && !st; k++) {
        int seen = 0;
        for (size_t j = 0; j < k && !seen; j++) seen = strcmp(cfg->e[j].section, cfg->e[k].section) == 0;
        if (seen) continue;
        fprintf(af.fp, "%s[%s]\n", k ? "\n" : "", cfg->e[k].section);
        for (size_t j = k; j < cfg->n && !st; j++) {
            const _entry *e = &cfg->e[j];
            if (strcmp(e->section, cfg->e[k].section) != 0) continue;
            const _key_def *d = _key_def_of(e->section, e->key);
            char *v = d && d->kind == _K_PATH ? _path_for(e->value, path) : sy_strdup(e->value);
            if (!v) st = sy_fail(err, SY_ERR_RUNTIME, "out of memory");
            else fprintf(af.fp, "%s = %s\n", e->key, v);
            sy_free(v);
        }
    }
    if (!st && ferror(af.fp)) st = sy_fail(err, SY_ERR_RUNTIME, "%s: write failed", path);
    if (st) sy_atomic_abort(&af);
    else st = sy_atomic_commit(&af, err);
    return st;
}

const char *scene_config_get(const scene_config *cfg, const char *section, const char *key)
{
    const _entry *e = _find(cfg, section, key);
    return e ? e->value : NULL;
}

const char *scene_config_where(const scene_config *cfg, const char *section, const char *key)
{
    const _entry *e = _find(cfg, section, key);
    return e ? e->where : "scene";
}

static double _num(const scene_config *cfg, const char *section, const char *key)
{
    const char *v = scene_config_get(cfg, section, key);
    return v && strcmp(v, "auto") != 0 ? sy_strtod(v, NULL) : 0.0;
}

/* A seed; "auto" (or unset) takes the scene's seed. */
static uint64_t _u64(const scene_config *cfg, const char *section, const char *key)
{
    const char *v = scene_config_get(cfg, section, key);
    if (!v || strcmp(v, "auto") == 0) {
        const char *scene_seed = scene_config_get(cfg, "scene", "seed");
        return scene_seed ? strtoull(scene_seed, NULL, 10) : 1;
    }
    return strtoull(v, NULL, 10);
}

terrain_desc scene_config_terrain(const scene_config *cfg)
{
    return (terrain_desc){
        .source = scene_config_get(cfg, "terrain", "source"),
        .size_x_m = (float)_num(cfg, "terrain", "size_x_m"),
        .size_z_m = (float)_num(cfg, "terrain", "size_z_m"),
        .height_min_m = (float)_num(cfg, "terrain", "height_min_m"),
        .height_max_m = (float)_num(cfg, "terrain", "height_max_m"),
        .seed = _u64(cfg, "terrain", "seed"),
        .resolution = (int)_num(cfg, "terrain", "resolution"),
        .raw_width = (int)_num(cfg, "terrain", "raw_width"),
        .raw_height = (int)_num(cfg, "terrain", "raw_height"),
        .cache_dir = cfg->cache_dir,
    };
}

int scene_config_species_count(const scene_config *cfg)
{
    int n = 0;
    for (size_t k = 0; k < cfg->n; k++) {
        if (strncmp(cfg->e[k].section, "species.", 8) != 0) continue;
        int first = 1;
        for (size_t j = 0; j < k && first; j++) first = strcmp(cfg->e[j].section, cfg->e[k].section) != 0;
        n += first;
    }
    return n;
}

const char *scene_config_species_name(const scene_config *cfg, int index)
{
    int n = 0;
    for (size_t k = 0; k < cfg->n; k++) {
        if (strncmp(cfg->e[k].section, "species.", 8) != 0) continue;
        int first = 1;
        for (size_t j = 0; j < k && first; j++) first = strcmp(cfg->e[j].section, cfg->e[k].section) != 0;
        if (first && n++ == index) return cfg->e[k].section + 8;
    }
    return NULL;
}

int scene_config_species_index(const scene_config *cfg, const char *name)
{
    for (int s = 0; s < scene_config_species_count(cfg); s++)
        if (strcmp(scene_config_species_name(cfg, s), name) == 0) return s;
    return -1;
}

wind_pendulum_params scene_config_species_pendulum(const scene_config *cfg, int index)
{
    /* The species' own defaults (a pine sways slower than grass) come from
     * vegetation/, so the wind of a species does not depend on building it. */
    veg_species_desc d;
    sy_error ignore = {0};
    wind_pendulum_params p = {0};
    if (scene_config_species_desc(cfg, index, &d, NULL, 0, &ignore) == SY_OK) {
        veg_species_desc full = veg_species_desc_defaults(&d);
        p = (wind_pendulum_params){full.length, full.damping};
    }
    return wind_pendulum_params_defaults(&p);
}

/* FNV-1a, then mixed. */
static uint64_t _hash_text(const char *t)
{
    return sy_hash64(sy_fnv1a64(SY_FNV_START, t, strlen(t)));
}

sy_status scene_config_species_desc(const scene_config *cfg, int index, veg_species_desc *out,
                                    veg_texture_binding *bindings, int max_bindings, sy_error *err)
{
    const char *name = scene_config_species_name(cfg, index);
    if (!name) return sy_fail(err, SY_ERR_INPUT, "species %d: no such species", index);
    char section[80];
    snprintf(section, sizeof section, "species.%s", name);
    const char *wc = scene_config_get(cfg, section, "weight_channel");
    const char *up = scene_config_get(cfg, section, "up_axis");
    const char *seed = scene_config_get(cfg, section, "seed");
    *out = (veg_species_desc){
        .name = name,
        .model = scene_config_get(cfg, section, "model"),
        /* Without a seed of its own a species takes one from its name, so
         * two species of one model still differ. */
        .seed = seed ? strtoull(seed, NULL, 10) : _hash_text(name),
        .variants = (int)_num(cfg, section, "variants"),
        .upper_weight = (float)_num(cfg, section, "upper_weight"),
        .distance_weight = (float)_num(cfg, section, "distance_weight"),
        .flutter = (float)_num(cfg, section, "flutter"),
        .weight_channel = wc && strcmp(wc, "height") != 0 ? wc : NULL,
        .lod1_ratio = (float)_num(cfg, section, "lod1_ratio"),
        .lod1_silhouette = (float)_num(cfg, section, "lod1_silhouette"),
        .cache_dir = cfg->cache_dir,
        .scale = (float)_num(cfg, section, "scale"),
        .up_axis = up && strcmp(up, "y") == 0 ? 1 : up && strcmp(up, "z") == 0 ? 2 : 0,
        .length = (float)_num(cfg, section, "length"),
        .damping = (float)_num(cfg, section, "damping"),
    };
    if (!out->model) {
        const char *where = "scene";
        for (size_t k = 0; k < cfg->n && where[0] == 's'; k++)
            if (strcmp(cfg->e[k].section, section) == 0) where = cfg->e[k].where;
        return sy_fail(err, SY_ERR_INPUT, "%s: [%s] has no model (builtin:pine, builtin:broadleaf, builtin:shrub, "
                       "builtin:grass or a model file)", where, section);
    }
    int nb = 0;
    for (size_t k = 0; bindings && k < cfg->n; k++) {
        const _entry *e = &cfg->e[k];
        if (strcmp(e->section, section) != 0 || strncmp(e->key, "texture.", 8) != 0) continue;
        if (nb == max_bindings) return sy_fail(err, SY_ERR_INPUT, "%s: [%s] binds more than %d textures", e->where, section, max_bindings);
        bindings[nb++] = (veg_texture_binding){e->key + 8, e->value};
    }
    out->textures = bindings;
    out->texture_count = nb;
    return SY_OK;
}

/* A module's failure, put where the setting it names was given (the
 * error's key, "section.key") when the config holds it, else at
 * `fallback` (NULL: nowhere). */
static sy_status _locate(const scene_config *cfg, sy_status st, const sy_error *local, const char *fallback,
                         sy_error *err)
{
    const char *dot = strrchr(local->key, '.');
    char section[sizeof local->key];
    if (dot) {
        snprintf(section, sizeof section, "%.*s", (int)(dot - local->key), local->key);
        if (_find(cfg, section, dot + 1))
            return sy_fail(err, st, "%s: %s", scene_config_where(cfg, section, dot + 1), local->msg);
    }
    if (fallback) return sy_fail(err, st, "%s: %s", fallback, local->msg);
    return sy_fail(err, st, "%s", local->msg);
}

sy_status scene_species_create(const scene_config *cfg, int index, veg_species **out, sy_error *err)
{
    *out = NULL;
    veg_species_desc d;
    veg_texture_binding bindings[32];
    sy_status st = scene_config_species_desc(cfg, index, &d, bindings, 32, err);
    if (st) return st;
    char section[80];
    snprintf(section, sizeof section, "species.%s", d.name);
    sy_error local = {0};
    st = veg_species_create(&d, out, &local);
    if (!st) return SY_OK;
    /* Name the line of the setting refused, or else the one that chose the model. */
    return _locate(cfg, st, &local, scene_config_where(cfg, section, "model"), err);
}

wind_field_desc scene_config_wind(const scene_config *cfg, wind_pendulum_params *pendulums)
{
    /* In the file 0 means none; in the descriptor, negative does. */
    float noise = (float)_num(cfg, "wind", "noise_amount"), exposure = (float)_num(cfg, "wind", "exposure");
    const char *pendulum = scene_config_get(cfg, "wind", "pendulum");
    wind_field_desc w = {
        .gust = {.speed_min = (float)_num(cfg, "wind", "speed_min"),
                 .speed_max = (float)_num(cfg, "wind", "speed_max"),
                 .inc_min = (float)_num(cfg, "wind", "inc_min"),
                 .inc_max = (float)_num(cfg, "wind", "inc_max"),
                 .volatility = (float)_num(cfg, "wind", "volatility"),
                 .dir_min_deg = (float)_num(cfg, "wind", "dir_min_deg"),
                 .dir_max_deg = (float)_num(cfg, "wind", "dir_max_deg"),
                 .seed = _u64(cfg, "wind", "seed")},
        .cell_m = (float)_num(cfg, "wind", "cell_m"),
        .front_speed_mps = (float)_num(cfg, "wind", "front_speed_mps"),
        .noise_scale_m = (float)_num(cfg, "wind", "noise_scale_m"),
        .noise_amount = noise > 0.0f ? noise : -1.0f,
        .exposure = exposure > 0.0f ? exposure : -1.0f,
        .pendulum = pendulum && strcmp(pendulum, "seed") == 0 ? WIND_PENDULUM_SEED : WIND_PENDULUM_SMOOTH,
    };
    int ns = scene_config_species_count(cfg);
    if (pendulums && ns > 0) {
        if (ns > SCENE_MAX_SPECIES) ns = SCENE_MAX_SPECIES;
        for (int s = 0; s < ns; s++) pendulums[s] = scene_config_species_pendulum(cfg, s);
        w.species = pendulums;
        w.species_count = ns;
    }
    return w;
}

static sy_status _rules(const scene_config *cfg, int index, scene *sc, sy_error *err)
{
    char section[80];
    snprintf(section, sizeof section, "species.%s", scene_config_species_name(cfg, index));
    const char *kind = scene_config_get(cfg, section, "kind");
    veg_species *sp = sc->species[index];
    if (kind && strcmp(kind, "tree") == 0) sp->kind = VEG_TREE;
    if (kind && strcmp(kind, "shrub") == 0) sp->kind = VEG_SHRUB;
    if (kind && strcmp(kind, "ground_cover") == 0) sp->kind = VEG_GROUND_COVER;
    veg_rules r = {
        .density_per_ha = (float)_num(cfg, section, "density_per_ha"),
        .min_spacing_m = (float)_num(cfg, section, "min_spacing_m"),
        .slope_min_deg = (float)_num(cfg, section, "slope_min_deg"),
        .slope_max_deg = (float)_num(cfg, section, "slope_max_deg"),
        .cluster = (float)_num(cfg, section, "cluster"),
        .cluster_scale_m = (float)_num(cfg, section, "cluster_scale_m"),
        .scale_min = (float)_num(cfg, section, "scale_min"),
        .scale_max = (float)_num(cfg, section, "scale_max"),
        .yaw_min_deg = (float)_num(cfg, section, "yaw_min_deg"),
        .yaw_max_deg = (float)_num(cfg, section, "yaw_max_deg"),
        .align_to_normal = (float)_num(cfg, section, "align_to_normal"),
        .on_obstacles = 0, /* set below */
    };
    const char *obst = scene_config_get(cfg, section, "on_obstacles");
    r.on_obstacles = obst && strcmp(obst, "no") == 0 ? -1 : 1;
    /* An altitude range given on one side only is open on the other. */
    const char *amin = scene_config_get(cfg, section, "altitude_min_m"), *amax = scene_config_get(cfg, section, "altitude_max_m");
    /* A share ("80%") is of the loaded terrain's height range, so the same
     * rules fit a terrain of any relief. */
    if (amin || amax) {
        double lo = (double)sc->terrain.h_min, span = (double)sc->terrain.h_max - lo, vmin = -1e9, vmax = 1e9;
        int kmin = amin ? _parse_altitude(amin, &vmin) : 0, kmax = amax ? _parse_altitude(amax, &vmax) : 0;
        if (kmin == 2) vmin = lo + vmin * span;
        if (kmax == 2) vmax = lo + vmax * span;
        r.altitude_min_m = (float)vmin;
        r.altitude_max_m = (float)vmax;
        if (amin && amax && (r.altitude_min_m > r.altitude_max_m ||
                             (r.altitude_min_m == r.altitude_max_m && (kmin == 2 || kmax == 2))))
            return sy_fail(err, SY_ERR_INPUT,
                           "%s: %s.altitude_min_m = %s (%g m) must be below %s.altitude_max_m = %s (%g m, at %s) on "
                           "this terrain's heights %g..%g m",
                           scene_config_where(cfg, section, "altitude_min_m"), section, amin, (double)r.altitude_min_m,
                           section, amax, (double)r.altitude_max_m, scene_config_where(cfg, section, "altitude_max_m"),
                           (double)sc->terrain.h_min, (double)sc->terrain.h_max);
    }
    const char *mask = scene_config_get(cfg, section, "mask");
    if (mask) {
        sy_error local = {0};
        sy_status st = sy_image_load(mask, 1, &sc->masks[index], &local);
        if (st) return sy_fail(err, st, "%s: %s.mask: %s", scene_config_where(cfg, section, "mask"), section, local.msg);
        r.mask = &sc->masks[index];
    }
    sc->rules[index] = veg_rules_defaults(&r, sp->kind);
    sy_error local = {0};
    sy_status st = veg_rules_check(&sc->rules[index], sp->name, &local);
    return st ? _locate(cfg, st, &local, NULL, err) : SY_OK;
}

/* ---- obstacles ------------------------------------------------------------ */

/* builtin:box, the unit cube on its floor: x, z in -0.5..0.5, y in 0..1;
 * triangles counter-clockwise seen from outside. */
static const float _box_xyz[8 * 3] = {
    -0.5f, 0.0f, -0.5f, 0.5f, 0.0f, -0.5f, 0.5f, 0.0f, 0.5f, -0.5f, 0.0f, 0.5f,
    -0.5f, 1.0f, -0.5f, 0.5f, 1.0f, -0.5f, 0.5f, 1.0f, 0.5f, -0.5f, 1.0f, 0.5f,
};
static const uint32_t _box_idx[12 * 3] = {
    0, 1, 2, 0, 2, 3, /* floor */
    4, 6, 5, 4, 7, 6, /* roof */
    0, 4, 5, 0, 5, 1, /* north */
    1, 5, 6, 1, 6, 2, /* east */
    2, 6, 7, 2, 7, 3, /* south */
    3, 7, 4, 3, 4, 0, /* west */
};

/* A model file imported once however many obstacles use it. */
typedef struct {
    const char *model;
    int up_axis;
    veg_triangles t;
} _obstacle_model;

/* The entry that opens each [obstacle.NAME] section, in the order they
 * first appear; returns how many there are. */
static int _obstacle_sections(const scene_config *cfg, size_t *first)
{
    int n = 0;
    for (size_t k = 0; k < cfg->n; k++) {
        if (strncmp(cfg->e[k].section, "obstacle.", 9) != 0) continue;
        int seen = 0;
        for (int j = n - 1; j >= 0 && !seen; j--) seen = strcmp(cfg->e[first[j]].section, cfg->e[k].section) == 0;
        if (!seen) first[n++] = k;
    }
    return n;
}

/* One obstacle: its triangles scaled, turned about +y, moved, and added
 * to the raycast scene. */
static sy_status _obstacle(const scene_config *cfg, const char *section, const char *where, scene *sc,
                           _obstacle_model *models, int *model_count, size_t *total, sy_error *err)
{
    const terrain_heightfield *hf = &sc->terrain;
    const char *model = scene_config_get(cfg, section, "model");
    const char *pos = scene_config_get(cfg, section, "position");
    if (!model)
        return sy_fail(err, SY_ERR_INPUT, "%s: [%s] has no model (builtin:box or a model file)", where, section);
    if (!pos)
        return sy_fail(err, SY_ERR_INPUT, "%s: [%s] has no position (x, y, z in metres; y may be auto)", where,
                       section);
    double p[3], f[3] = {1.0, 1.0, 1.0};
    _parse_list(pos, p, 3, 2u); /* checked when it was set */
    if (!(p[0] >= 0.0 && p[0] <= (double)hf->size_x && p[2] >= 0.0 && p[2] <= (double)hf->size_z))
        return sy_fail(err, SY_ERR_INPUT, "%s: %s.position = '%s': x, z = %g, %g is off the terrain (x 0..%g, z 0..%g)",
                       scene_config_where(cfg, section, "position"), section, pos, p[0], p[2], (double)hf->size_x,
                       (double)hf->size_z);
    const char *scale = scene_config_get(cfg, section, "scale");
    if (scale && _parse_list(scale, f, 3, 0u) == 1) f[1] = f[2] = f[0];
    const char *mode = scene_config_get(cfg, section, "mode");
    const char *up = scene_config_get(cfg, section, "up_axis");
    int flags = mode && strcmp(mode, "carries") == 0 ? TERRAIN_OBSTACLE_CARRIES : TERRAIN_OBSTACLE_BLOCKS;
    int up_axis = up && strcmp(up, "y") == 0 ? 1 : up && strcmp(up, "z") == 0 ? 2 : 0;

    const float *xyz = _box_xyz;
    const uint32_t *idx = _box_idx;
    size_t nv = 8, ni = 36;
    if (strcmp(model, "builtin:box") != 0) {
        int m = 0;
        while (m < *model_count && (strcmp(models[m].model, model) != 0 || models[m].up_axis != up_axis)) m++;
        if (m == *model_count) {
            sy_error local = {0};
            models[m] = (_obstacle_model){.model = model, .up_axis = up_axis};
            sy_status st = veg_import_triangles(model, up_axis, SCENE_MAX_OBSTACLE_TRIANGLES, &models[m].t, &local);
            if (st)
                return sy_fail(err, st, "%s: %s.model: %s", scene_config_where(cfg, section, "model"), section,
                               local.msg);
            (*model_count)++;
        }
        xyz = models[m].t.xyz, idx = models[m].t.indices;
        nv = models[m].t.vertex_count, ni = models[m].t.index_count;
    }
    size_t tris = ni / 3;
    if (tris > SCENE_MAX_OBSTACLE_TRIANGLES_TOTAL - *total)
        return sy_fail(err, SY_ERR_INPUT, "%s: %s.model: its %zu triangles bring the obstacles to %zu; a scene's "
                       "obstacles may have at most %d triangles in all", scene_config_where(cfg, section, "model"),
                       section, tris, *total + tris, SCENE_MAX_OBSTACLE_TRIANGLES_TOTAL);
    *total += tris;

    float *w = sy_malloc(3 * nv * sizeof *w);
    if (!w) return sy_fail(err, SY_ERR_RUNTIME, "%s: out of memory", section);
    double yaw = _num(cfg, section, "yaw_deg") * (3.14159265358979323846 / 180.0);
    double c = cos(yaw), s = sin(yaw), low = INFINITY;
    for (size_t k = 0; k < nv; k++) low = fmin(low, (double)xyz[3 * k + 1] * f[1]);
    /* On the ground as the rays see it: the terrain's triangles. */
    double ty = isnan(p[1]) ? (double)terrain_height_tri(hf, (float)p[0], (float)p[2]) - low : p[1];
    scene_obstacle *o = &sc->obstacles[sc->obstacle_count];
    snprintf(o->name, sizeof o->name, "%s", section + 9);
    o->flags = flags;
    o->triangles = tris;
    for (int a = 0; a < 3; a++) o->bounds_min[a] = INFINITY, o->bounds_max[a] = -INFINITY;
    for (size_t k = 0; k < nv; k++) {
        /* Plants' yaw turns the same way: x toward -z. */
        double x = (double)xyz[3 * k] * f[0], y = (double)xyz[3 * k + 1] * f[1], z = (double)xyz[3 * k + 2] * f[2];
        float *v = w + 3 * k;
        v[0] = (float)(c * x + s * z + p[0]);
        v[1] = (float)(y + ty);
        v[2] = (float)(-s * x + c * z + p[2]);
        for (int a = 0; a < 3; a++) {
            o->bounds_min[a] = fminf(o->bounds_min[a], v[a]);
            o->bounds_max[a] = fmaxf(o->bounds_max[a], v[a]);
        }
    }
    uint64_t h = sy_fnv1a64(SY_FNV_START, &flags, sizeof flags);
    h = sy_fnv1a64(h, w, 3 * nv * sizeof *w);
    o->fingerprint = sy_fnv1a64(h, idx, ni * sizeof *idx);
    sy_error local = {0};
    sy_status st = terrain_rt_add_mesh(sc->rt, w, nv, idx, ni, flags, &o->geom, &local);
    sy_free(w);
    if (st) return sy_fail(err, st, "%s: %s.model: %s", scene_config_where(cfg, section, "model"), section, local.msg);
    sc->obstacle_count++;
    return SY_OK;
}

static sy_status _obstacles(const scene_config *cfg, scene *sc, sy_error *err)
{
    size_t *first = sy_malloc((cfg->n ? cfg->n : 1) * sizeof *first);
    if (!first) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    int n = _obstacle_sections(cfg, first);
    sy_status st = SY_OK;
    if (n > SCENE_MAX_OBSTACLES) {
        const _entry *e = &cfg->e[first[SCENE_MAX_OBSTACLES]];
        st = sy_fail(err, SY_ERR_INPUT, "%s: [%s] is obstacle %d; a scene holds at most %d", e->where, e->section,
                     SCENE_MAX_OBSTACLES + 1, SCENE_MAX_OBSTACLES);
    }
    _obstacle_model *models = NULL;
    int model_count = 0;
    if (st == SY_OK && n > 0) {
        sc->obstacles = sy_calloc((size_t)n, sizeof *sc->obstacles);
        models = sy_calloc((size_t)n, sizeof *models);
        if (!sc->obstacles || !models) st = sy_fail(err, SY_ERR_RUNTIME, "out of memory");
        if (st == SY_OK) st = terrain_rt_create(&sc->terrain, TERRAIN_RT_GRID, &sc->rt, err);
    }
    size_t total = 0;
    for (int k = 0; k < n && st == SY_OK; k++)
        st = _obstacle(cfg, cfg->e[first[k]].section, cfg->e[first[k]].where, sc, models, &model_count, &total, err);
    if (st == SY_OK && n > 0) terrain_rt_commit(sc->rt);
    for (int m = 0; m < model_count; m++) veg_triangles_free(&models[m].t);
    sy_free(models);
    sy_free(first);
    return st;
}

sy_status scene_build(const scene_config *cfg, scene *out, sy_error *err)
{
    memset(out, 0, sizeof *out);
    out->seed = _u64(cfg, "scene", "seed");
    out->cell_m = (float)_num(cfg, "scene", "cell_m");
    out->tile_m = (float)_num(cfg, "scene", "tile_m");
    out->lod_scale = (float)_num(cfg, "scene", "lod_scale");
    out->visibility_m = (float)_num(cfg, "scene", "visibility_m");
    out->terrain_error_px = (float)_num(cfg, "scene", "terrain_error_px");
    terrain_desc tdesc = scene_config_terrain(cfg);
    const terrain_desc *td = &tdesc;
    if (!(td->height_max_m > td->height_min_m))
        return sy_fail(err, SY_ERR_INPUT, "%s: terrain.height_max_m = %g must be above height_min_m = %g",
                       scene_config_where(cfg, "terrain", "height_max_m"), (double)td->height_max_m,
                       (double)td->height_min_m);
    sy_error local = {0};
    sy_status st = terrain_load(td, &out->terrain, &local);
    /* A setting refused, or else the file itself. */
    if (st && !local.key[0] && td->source && strcmp(td->source, "procedural") != 0)
        return sy_fail(err, st, "%s: terrain.source: %s", scene_config_where(cfg, "terrain", "source"), local.msg);
    if (st) return _locate(cfg, st, &local, NULL, err);
    st = terrain_chunks_create(&out->terrain, 0, &out->chunks, err);
    if (st == SY_OK) {
        wind_pendulum_params pendulums[SCENE_MAX_SPECIES];
        wind_field_desc wd = scene_config_wind(cfg, pendulums);
        wd.heights = out->terrain.h;
        wd.heights_w = out->terrain.width;
        wd.heights_h = out->terrain.height;
        wd.size_x_m = out->terrain.size_x;
        wd.size_z_m = out->terrain.size_z;
        st = wind_field_create(&wd, &out->wind, &local);
        if (st) st = _locate(cfg, st, &local, NULL, err);
    }
    /* plants = off: the bare terrain, for terrain work and quick looks. */
    const char *plants = scene_config_get(cfg, "scene", "plants");
    int ns = plants && strcmp(plants, "off") == 0 ? 0 : scene_config_species_count(cfg);
    if (st == SY_OK && ns > SCENE_MAX_SPECIES) {
        char section[80];
        snprintf(section, sizeof section, "species.%s", scene_config_species_name(cfg, SCENE_MAX_SPECIES));
        const char *where = "scene";
        for (size_t k = 0; k < cfg->n && strcmp(where, "scene") == 0; k++)
            if (strcmp(cfg->e[k].section, section) == 0) where = cfg->e[k].where;
        st = sy_fail(err, SY_ERR_INPUT, "%s: [%s] is species %d; a scene holds at most %d", where, section,
                     SCENE_MAX_SPECIES + 1, SCENE_MAX_SPECIES);
    }
    if (st == SY_OK && ns > 0) {
        out->species = sy_calloc((size_t)ns, sizeof *out->species);
        out->rules = sy_calloc((size_t)ns, sizeof *out->rules);
        out->masks = sy_calloc((size_t)ns, sizeof *out->masks);
        if (!out->species || !out->rules || !out->masks) st = sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    }
    for (int k = 0; k < ns && st == SY_OK; k++) {
        st = scene_species_create(cfg, k, &out->species[k], err);
        if (st == SY_OK) {
            out->species_count = k + 1;
            st = _rules(cfg, k, out, err);
        }
    }
    if (st == SY_OK) st = _obstacles(cfg, out, err);
    if (st == SY_OK && cfg->cache_dir && !(out->cache_dir = sy_strdup(cfg->cache_dir)))
        st = sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    if (st) scene_free(out);
    return st;
}

void scene_free(scene *s)
{
    if (!s) return;
    veg_ground_cache_destroy(s->ground);
    veg_store_destroy(s->store);
    terrain_rt_destroy(s->rt);
    for (int k = 0; k < s->species_count; k++) {
        veg_species_destroy(s->species[k]);
        if (s->masks) sy_image_free(&s->masks[k]);
    }
    sy_free(s->species);
    sy_free(s->rules);
    sy_free(s->masks);
    sy_free(s->obstacles);
    wind_field_destroy(s->wind);
    terrain_chunks_free(&s->chunks);
    terrain_free(&s->terrain);
    sy_free(s->cache_dir);
    memset(s, 0, sizeof *s);
}

veg_place_desc scene_place_desc(const scene *s)
{
    return (veg_place_desc){
        .terrain = &s->terrain,
        .rt = s->rt,
        .species = (const veg_species *const *)s->species,
        .rules = s->rules,
        .species_count = s->species_count,
        .seed = s->seed,
        .tile_m = s->tile_m,
        .cell_m = s->cell_m,
    };
}

/* The ground cover of the stored plants' scene, made around the eye. */
static sy_status _make_ground(scene *s, sy_error *err)
{
    veg_ground_cache_destroy(s->ground);
    s->ground = NULL;
    veg_place_desc pd = scene_place_desc(s);
    return veg_ground_cache_create(&pd, s->store, 32.0f, &s->ground, err);
}

/* The species as a store names them. */
static int _store_species(const scene *s, veg_store_species table[64])
{
    int n = s->species_count < 64 ? s->species_count : 64;
    for (int k = 0; k < n; k++) {
        snprintf(table[k].name, sizeof table[k].name, "%s", s->species[k]->name);
        table[k].scale_min = s->rules[k].scale_min;
        table[k].scale_max = s->rules[k].scale_max;
    }
    return n;
}

#ifndef SCENE_PLACE_ID
#define SCENE_PLACE_ID "unversioned"
#endif

/* The placement cache's key: what veg_place reads. The terrain, the
 * species' names and the obstacles (scene_fingerprint), each species'
 * kind and measures, its rules and mask, the seeds and sizes, and the
 * code (SCENE_PLACE_ID, from CMake). */
static uint64_t _place_key(const scene *s, uint64_t fp)
{
    uint64_t k = sy_hash_bytes(fp, SCENE_PLACE_ID, strlen(SCENE_PLACE_ID));
    const float sizes[2] = {s->tile_m, s->cell_m};
    k = sy_hash_bytes(k, &s->seed, sizeof s->seed);
    k = sy_hash_bytes(k, sizes, sizeof sizes);
    for (int i = 0; i < s->species_count; i++) {
        const veg_species *sp = s->species[i];
        const float m[3] = {sp->height, sp->crown_radius, sp->trunk_radius};
        const int kind[2] = {(int)sp->kind, sp->variant_count};
        const veg_rules *r = &s->rules[i];
        const sy_image *mask = r->mask;
        const float rule[14] = {r->density_per_ha, r->min_spacing_m, r->altitude_min_m, r->altitude_max_m,
                                r->slope_min_deg,  r->slope_max_deg, r->cluster,        r->cluster_scale_m,
                                r->scale_min,      r->scale_max,     r->yaw_min_deg,    r->yaw_max_deg,
                                r->align_to_normal, (float)r->on_obstacles};
        k = sy_hash_bytes(k, m, sizeof m);
        k = sy_hash_bytes(k, kind, sizeof kind);
        k = sy_hash_bytes(k, rule, sizeof rule);
        if (mask && mask->pixels) {
            const int shape[4] = {mask->width, mask->height, mask->channels, mask->bits};
            k = sy_hash_bytes(k, shape, sizeof shape);
            k = sy_hash_bytes(k, mask->pixels,
                              (size_t)mask->width * (size_t)mask->height * (size_t)mask->channels * (size_t)(mask->bits / 8));
        }
    }
    return sy_hash64(k);
}

sy_status scene_place(scene *s, int threads, veg_place_stats *stats, sy_error *err)
{
    if (s->species_count == 0) return sy_fail(err, SY_ERR_INPUT, "the scene has no [species.NAME] to place");
    if (!s->rt) {
        sy_status st = terrain_rt_create(&s->terrain, TERRAIN_RT_GRID, &s->rt, err);
        if (st) return st;
    }
    veg_place_desc d = scene_place_desc(s);
    d.threads = threads;
    veg_store_destroy(s->store);
    s->store = NULL;
    uint64_t fp = s->cache_dir ? scene_fingerprint(s) : 0, key = s->cache_dir ? _place_key(s, fp) : 0;
    void *kept = NULL;
    size_t size = 0;
    if (sy_cache_read_any(s->cache_dir, "plants", key, &kept, &size)) {
        veg_store_species table[64];
        int n = _store_species(s, table);
        sy_error local = {0};
        if (veg_store_read_svi_memory(kept, size, "placement cache", fp, table, n, &s->store, &local) == SY_OK) {
            sy_free(kept);
            if (stats) {
                memset(stats, 0, sizeof *stats);
                stats->cached = 1;
                stats->placed = veg_store_count(s->store);
                for (size_t k = 0; k < stats->placed; k++) {
                    veg_instance v;
                    veg_store_get(s->store, k, &v);
                    if (v.species >= 0 && v.species < 64) stats->placed_per_species[v.species]++;
                }
            }
            return _make_ground(s, err);
        }
        sy_log(SY_LOG_WARN, "%s; placing the plants again", local.msg);
    }
    sy_free(kept);
    sy_status st = veg_place(&d, &s->store, stats, err);
    if (st == SY_OK && s->cache_dir) {
        sy_error local = {0};
        if (veg_store_encode_svi(s->store, fp, &kept, &size, &local) == SY_OK)
            sy_cache_write(s->cache_dir, "plants", key, kept, size);
        sy_free(kept);
    }
    return st ? st : _make_ground(s, err);
}

uint64_t scene_fingerprint(const scene *s)
{
    const terrain_heightfield *hf = &s->terrain;
    uint64_t h = sy_fnv1a64(SY_FNV_START, hf->h, (size_t)hf->width * (size_t)hf->height * sizeof(float));
    float dims[4] = {(float)hf->width, (float)hf->height, hf->size_x, hf->size_z};
    h = sy_fnv1a64(h, dims, sizeof dims);
    for (int k = 0; k < s->species_count; k++) h = sy_fnv1a64(h, s->species[k]->name, strlen(s->species[k]->name));
    /* Plants placed around obstacles belong to those obstacles. */
    for (int k = 0; k < s->obstacle_count; k++)
        h = sy_fnv1a64(h, &s->obstacles[k].fingerprint, sizeof s->obstacles[k].fingerprint);
    return sy_hash64(h);
}

sy_status scene_load_instances(scene *s, const char *path, sy_error *err)
{
    if (s->species_count == 0) return sy_fail(err, SY_ERR_INPUT, "%s: the scene has no species to hold its plants", path);
    veg_store_species table[64];
    int n = _store_species(s, table);
    char ext[8];
    sy_path_ext(path, ext, sizeof ext);
    veg_store *store = NULL;
    sy_status st;
    float cell = s->cell_m > 0 ? s->cell_m : 64.0f;
    if (strcmp(ext, "svi") == 0) st = veg_store_read_svi(path, scene_fingerprint(s), table, n, &store, err);
    else if (strcmp(ext, "csv") == 0)
        st = veg_store_read_csv(path, s->terrain.size_x, s->terrain.size_z, cell, table, n, &store, err);
    else st = sy_fail(err, SY_ERR_INPUT, "%s: instances must be a .svi or .csv file", path);
    if (st) return st;
    /* Ground cover is made around the camera, never stored. */
    size_t ground[64] = {0};
    for (size_t k = 0; k < veg_store_count(store); k++) {
        veg_instance v;
        veg_store_get(store, k, &v);
        ground[v.species] += s->species[v.species]->kind == VEG_GROUND_COVER;
    }
    for (int k = 0; k < n; k++)
        if (ground[k]) {
            veg_store_destroy(store);
            return sy_fail(err, SY_ERR_INPUT, "%s: %s is ground cover, made around the camera and never stored, yet the "
                           "file holds %zu of it", path, s->species[k]->name, ground[k]);
        }
    veg_store_destroy(s->store);
    s->store = store;
    return _make_ground(s, err);
}

sy_status scene_open(const char *path, const char *const *sets, int set_count, scene *out, sy_error *err)
{
    memset(out, 0, sizeof *out);
    scene_config *cfg = NULL;
    sy_status st = scene_config_create(&cfg, err);
    if (st == SY_OK && path) st = scene_config_load_file(cfg, path, err);
    for (int k = 0; st == SY_OK && k < set_count; k++) st = scene_config_set(cfg, sets[k], "set", err);
    if (st == SY_OK) st = scene_build(cfg, out, err);
    scene_config_destroy(cfg);
    veg_place_stats ps;
    if (st == SY_OK && out->species_count > 0) st = scene_place(out, 0, &ps, err);
    if (st) scene_free(out);
    return st;
}
