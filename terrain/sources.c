#include "terrain/terrain.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* ---- binary PGM (P5) ----------------------------------------------------- */

static int _pgm_skip(const unsigned char *p, size_t n, size_t *pos)
{
    for (;;) {
        while (*pos < n && isspace(p[*pos])) (*pos)++;
        if (*pos < n && p[*pos] == '#') {
            while (*pos < n && p[*pos] != '\n') (*pos)++;
            continue;
        }
        return *pos < n;
    }
}

static int _pgm_int(const unsigned char *p, size_t n, size_t *pos, long *out)
{
    if (!_pgm_skip(p, n, pos) || !isdigit(p[*pos])) return 0;
    long v = 0;
    while (*pos < n && isdigit(p[*pos])) {
        v = v * 10 + (p[*pos] - '0');
        if (v > 1000000000L) return 0;
        (*pos)++;
    }
    *out = v;
    return 1;
}

sy_status terrain_parse_pgm(const void *data, size_t size, const char *name, int *w, int *h,
                            float **out01, sy_error *err)
{
    const unsigned char *p = data;
    size_t pos = 2;
    long lw, lh, maxval;
    *out01 = NULL;
    if (size == 0) return sy_fail(err, SY_ERR_INPUT, "%s: empty file", name);
    if (size < 2 || p[0] != 'P' || p[1] != '5')
        return sy_fail(err, SY_ERR_INPUT, "%s: not a binary PGM (expected 'P5' at the start)", name);
    if (!_pgm_int(p, size, &pos, &lw) || !_pgm_int(p, size, &pos, &lh) ||
        !_pgm_int(p, size, &pos, &maxval))
        return sy_fail(err, SY_ERR_INPUT, "%s: PGM header is truncated or not numeric", name);
    if (pos >= size || !isspace(p[pos]))
        return sy_fail(err, SY_ERR_INPUT, "%s: PGM header is truncated", name);
    pos++;
    if (maxval < 1 || maxval > 65535)
        return sy_fail(err, SY_ERR_INPUT, "%s: PGM maxval %ld outside 1..65535", name, maxval);
    if (lw < TERRAIN_MIN_SIDE || lh < TERRAIN_MIN_SIDE || lw > TERRAIN_MAX_SIDE || lh > TERRAIN_MAX_SIDE)
        return sy_fail(err, SY_ERR_INPUT, "%s: heightmap is %ldx%ld; each side must be %d..%d samples",
                       name, lw, lh, TERRAIN_MIN_SIDE, TERRAIN_MAX_SIDE);
    size_t bps = maxval > 255 ? 2 : 1, count = (size_t)lw * (size_t)lh;
    if (size - pos < count * bps)
        return sy_fail(err, SY_ERR_INPUT, "%s: PGM data truncated: %zu bytes of %zu", name, size - pos,
                       count * bps);
    float *v = sy_malloc(count * sizeof(float));
    if (!v) return sy_fail(err, SY_ERR_RUNTIME, "%s: out of memory", name);
    const unsigned char *d = p + pos;
    float scale = 1.0f / (float)maxval;
    for (size_t k = 0; k < count; k++) {
        unsigned s = bps == 2 ? (unsigned)(d[2 * k] << 8 | d[2 * k + 1]) : d[k];
        if (s > (unsigned)maxval) {
            sy_free(v);
            return sy_fail(err, SY_ERR_INPUT, "%s: PGM sample %zu is %u, above maxval %ld", name, k, s,
                           maxval);
        }
        v[k] = (float)s * scale;
    }
    *w = (int)lw;
    *h = (int)lh;
    *out01 = v;
    return SY_OK;
}

/* ---- raw little-endian 16-bit ---------------------------------------------- */

sy_status terrain_parse_r16(const void *data, size_t size, const char *name, int want_w,
                            int want_h, int *w, int *h, float **out01, sy_error *err)
{
    *out01 = NULL;
    if (size == 0) return sy_fail(err, SY_ERR_INPUT, "%s: empty file", name);
    if (size % 2) return sy_fail(err, SY_ERR_INPUT, "%s: odd size %zu: not 16-bit samples", name, size);
    if (want_w < 0 || want_h < 0 || want_w > TERRAIN_MAX_SIDE || want_h > TERRAIN_MAX_SIDE)
        return sy_fail(err, SY_ERR_INPUT, "%s: raw size %dx%d: each side must be %d..%d", name, want_w,
                       want_h, TERRAIN_MIN_SIDE, TERRAIN_MAX_SIDE);
    size_t n = size / 2;
    size_t sw = (size_t)want_w, sh = (size_t)want_h;
    if (!sw && !sh) {
        sw = (size_t)llround(sqrt((double)n));
        if (sw * sw != n)
            return sy_fail(err, SY_ERR_INPUT,
                           "%s: %zu samples do not make a square; set terrain.raw_width and raw_height",
                           name, n);
        sh = sw;
    } else if (!sh) {
        sh = n / sw;
    } else if (!sw) {
        sw = n / sh;
    }
    if (sw * sh != n)
        return sy_fail(err, SY_ERR_INPUT, "%s: file holds %zu samples but %zux%zu needs %zu", name, n, sw,
                       sh, sw * sh);
    if (sw < TERRAIN_MIN_SIDE || sh < TERRAIN_MIN_SIDE || sw > TERRAIN_MAX_SIDE || sh > TERRAIN_MAX_SIDE)
        return sy_fail(err, SY_ERR_INPUT, "%s: heightmap is %zux%zu; each side must be %d..%d samples",
                       name, sw, sh, TERRAIN_MIN_SIDE, TERRAIN_MAX_SIDE);
    float *v = sy_malloc(n * sizeof(float));
    if (!v) return sy_fail(err, SY_ERR_RUNTIME, "%s: out of memory", name);
    const unsigned char *d = data;
    for (size_t k = 0; k < n; k++) v[k] = (float)(d[2 * k] | d[2 * k + 1] << 8) / 65535.0f;
    *w = (int)sw;
    *h = (int)sh;
    *out01 = v;
    return SY_OK;
}

/* ---- ESRI ASCII grid --------------------------------------------------------- */

typedef struct {
    const char *p, *end;
    int line;
} _asc_reader;

/* Next line into [*b, *e); returns 0 at the end of the text. */
static int _asc_line(_asc_reader *r, const char **b, const char **e)
{
    if (r->p >= r->end) return 0;
    *b = r->p;
    while (r->p < r->end && *r->p != '\n') r->p++;
    *e = r->p;
    if (*e > *b && (*e)[-1] == '\r') (*e)--;
    if (r->p < r->end) r->p++;
    r->line++;
    return 1;
}

static int _asc_blank(const char *b, const char *e)
{
    for (; b < e; b++)
        if (!isspace((unsigned char)*b)) return 0;
    return 1;
}

/* Parses one number token [b, e); 0 when it is not a whole finite number. */
static int _asc_number(const char *b, const char *e, double *out)
{
    char tok[64];
    size_t n = (size_t)(e - b);
    if (n == 0 || n >= sizeof tok) return 0;
    memcpy(tok, b, n);
    tok[n] = '\0';
    char *stop;
    errno = 0;
    double v = sy_strtod(tok, &stop);
    if (stop != tok + n || errno == ERANGE || !isfinite(v)) return 0;
    *out = v;
    return 1;
}

sy_status terrain_parse_asc(const char *text, size_t size, const char *name, int *w, int *h,
                            float **out_m, terrain_asc_info *info, sy_error *err)
{
    enum { NCOLS, NROWS, XLL, YLL, CELL, NODATA, NKEYS };
    static const char *keys[NKEYS] = {"ncols", "nrows", "xllcorner", "yllcorner", "cellsize",
                                      "nodata_value"};
    double val[NKEYS] = {0};
    int have[NKEYS] = {0};
    _asc_reader r = {text, text + size, 0};
    const char *b, *e;
    *out_m = NULL;
    memset(info, 0, sizeof *info);
    if (size == 0) return sy_fail(err, SY_ERR_INPUT, "%s: empty file", name);

    /* Header: "key value" lines until the first line that starts with a number. */
    const char *data_start = NULL;
    int data_line = 0;
    while (_asc_line(&r, &b, &e)) {
        if (_asc_blank(b, e)) continue;
        while (b < e && isspace((unsigned char)*b)) b++;
        if (isdigit((unsigned char)*b) || *b == '-' || *b == '+' || *b == '.') {
            data_start = b;
            data_line = r.line;
            break;
        }
        const char *k = b;
        while (b < e && !isspace((unsigned char)*b)) b++;
        size_t klen = (size_t)(b - k);
        while (b < e && isspace((unsigned char)*b)) b++;
        const char *ve = e;
        while (ve > b && isspace((unsigned char)ve[-1])) ve--;
        int idx = -1;
        for (int i = 0; i < NKEYS; i++)
            if (strlen(keys[i]) == klen && strncasecmp(k, keys[i], klen) == 0) idx = i;
        if (idx < 0 && klen == 9 && strncasecmp(k, "xllcenter", 9) == 0) idx = XLL;
        if (idx < 0 && klen == 9 && strncasecmp(k, "yllcenter", 9) == 0) idx = YLL;
        if (idx < 0)
            return sy_fail(err, SY_ERR_INPUT, "%s:%d: unknown header line '%.*s'", name, r.line,
                           (int)klen, k);
        if (!_asc_number(b, ve, &val[idx]))
            return sy_fail(err, SY_ERR_INPUT, "%s:%d: %s value '%.*s' is not a number", name, r.line,
                           keys[idx], (int)(ve - b), b);
        have[idx] = 1;
    }
    for (int i = 0; i < NODATA; i++)
        if (!have[i])
            return sy_fail(err, SY_ERR_INPUT, "%s: missing header line '%s'", name, keys[i]);
    if (!data_start) return sy_fail(err, SY_ERR_INPUT, "%s: no data rows after the header", name);
    if (val[NCOLS] != floor(val[NCOLS]) || val[NROWS] != floor(val[NROWS]) ||
        val[NCOLS] < TERRAIN_MIN_SIDE || val[NROWS] < TERRAIN_MIN_SIDE ||
        val[NCOLS] > TERRAIN_MAX_SIDE || val[NROWS] > TERRAIN_MAX_SIDE)
        return sy_fail(err, SY_ERR_INPUT, "%s: heightmap is %gx%g; each side must be %d..%d samples",
                       name, val[NCOLS], val[NROWS], TERRAIN_MIN_SIDE, TERRAIN_MAX_SIDE);
    if (!(val[CELL] > 0.0))
        return sy_fail(err, SY_ERR_INPUT, "%s: cellsize %g: must be a positive number", name, val[CELL]);
    /* A cell size below a hundredth with corner coordinates that fit the
     * globe is a grid in degrees; it must not run past a pole. */
    double cell = val[CELL];
    int geographic = cell < 0.01 && fabs(val[XLL]) <= 180.0 && fabs(val[YLL]) <= 90.0;
    double top = val[YLL] + val[NROWS] * cell;
    if (geographic && top > 90.0)
        return sy_fail(err, SY_ERR_INPUT,
                       "%s: yllcorner %g plus nrows %g of cellsize %g degrees reaches latitude %g, past the pole",
                       name, val[YLL], val[NROWS], cell, top);
    int cols = (int)val[NCOLS], rows = (int)val[NROWS];
    size_t count = (size_t)cols * (size_t)rows;
    float *v = sy_malloc(count * sizeof(float));
    unsigned char *missing = sy_calloc(count, 1);
    if (!v || !missing) {
        sy_free(v);
        sy_free(missing);
        return sy_fail(err, SY_ERR_RUNTIME, "%s: out of memory", name);
    }

    /* Data: one row of `cols` numbers per line, north row first. */
    sy_status st = SY_OK;
    int row = 0;
    r.p = data_start;
    r.line = data_line - 1;
    double lo = INFINITY;
    while (st == SY_OK && _asc_line(&r, &b, &e)) {
        if (_asc_blank(b, e)) continue;
        if (row >= rows) {
            st = sy_fail(err, SY_ERR_INPUT, "%s:%d: more data rows than nrows %d", name, r.line, rows);
            break;
        }
        int col = 0;
        while (st == SY_OK) {
            while (b < e && isspace((unsigned char)*b)) b++;
            if (b >= e) break;
            const char *t = b;
            while (b < e && !isspace((unsigned char)*b)) b++;
            double x;
            if (!_asc_number(t, b, &x)) {
                st = sy_fail(err, SY_ERR_INPUT, "%s:%d: '%.*s' is not a number", name, r.line,
                             (int)(b - t > 32 ? 32 : b - t), t);
                break;
            }
            if (col < cols) {
                size_t k = (size_t)row * (size_t)cols + (size_t)col;
                if (have[NODATA] && x == val[NODATA]) {
                    missing[k] = 1;
                    info->nodata_count++;
                } else if (fabs(x) > 1e6) {
                    st = sy_fail(err, SY_ERR_INPUT, "%s:%d: height %g is beyond +-1e6 m", name, r.line, x);
                } else {
                    v[k] = (float)x;
                    lo = x < lo ? x : lo;
                }
            }
            col++;
        }
        if (st == SY_OK && col != cols)
            st = sy_fail(err, SY_ERR_INPUT, "%s:%d: row %d has %d values, ncols is %d", name, r.line,
                         row + 1, col, cols);
        row++;
    }
    if (st == SY_OK && row < rows)
        st = sy_fail(err, SY_ERR_INPUT, "%s: %d data rows, nrows is %d", name, row, rows);
    if (st == SY_OK && info->nodata_count == count)
        st = sy_fail(err, SY_ERR_INPUT, "%s: every cell is NODATA", name);
    if (st) {
        sy_free(v);
        sy_free(missing);
        return st;
    }
    for (size_t k = 0; k < count; k++)
        if (missing[k]) v[k] = (float)lo;
    sy_free(missing);

    /* Degrees become metres at the latitude of the grid's centre. */
    info->cellsize = cell;
    if (geographic) {
        info->geographic = 1;
        info->latitude_deg = val[YLL] + 0.5 * rows * cell;
        info->cell_x_m = cell * 111320.0 * cos(info->latitude_deg * (3.14159265358979323846 / 180.0));
        info->cell_z_m = cell * 110574.0;
    } else {
        info->cell_x_m = info->cell_z_m = cell;
    }
    *w = cols;
    *h = rows;
    *out_m = v;
    return SY_OK;
}
