#include "veg_internal.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* 16 bytes a plant: see veg_store in vegetation.h. */
typedef struct {
    uint16_t x, z;        /* within the cell, in 1/65536ths of its side */
    uint16_t y;           /* within the cell's height range */
    uint16_t yaw_variant; /* yaw in 4096 steps << 4 | variant */
    uint8_t scale;        /* within the species' scale range */
    uint8_t species;
    uint8_t color;
    uint8_t phase;
    int8_t tilt_x, tilt_z; /* the up vector's x and z, times 127 */
    uint16_t reserved;
} _packed;

_Static_assert(sizeof(_packed) == 16, "a stored plant is 16 bytes");

struct veg_store {
    float size_x, size_z, cell;
    int cells_x, cells_z;
    veg_store_species *species;
    int species_count;
    veg_instance *staged; /* before veg_store_finish */
    size_t nstaged, capstaged;
    _packed *inst;
    size_t count;
    uint32_t *first;      /* cells + 1 prefix sums */
    float *base, *step;   /* per cell: height quantisation */
    uint64_t revision;    /* counts the changes of the stored plants */
};

sy_status veg_store_create(float size_x, float size_z, float cell_m, const veg_store_species *species,
                           int species_count, veg_store **out, sy_error *err)
{
    *out = NULL;
    if (!(size_x > 0 && size_z > 0 && cell_m >= 1.0f && cell_m <= 10000.0f) || !isfinite(size_x) || !isfinite(size_z))
        return sy_fail(err, SY_ERR_INPUT, "instance store: cell size %g m over %gx%g m is not usable", (double)cell_m,
                       (double)size_x, (double)size_z);
    if (species_count < 1 || species_count > 255)
        return sy_fail(err, SY_ERR_INPUT, "instance store: %d species (1..255)", species_count);
    double cells = ceil((double)size_x / cell_m) * ceil((double)size_z / cell_m);
    if (cells > 64e6) return sy_fail(err, SY_ERR_INPUT, "instance store: %.0f cells of %g m is too many", cells, (double)cell_m);
    veg_store *s = sy_calloc(1, sizeof *s);
    if (!s) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    s->size_x = size_x;
    s->size_z = size_z;
    s->cell = cell_m;
    s->cells_x = (int)ceil((double)size_x / cell_m);
    s->cells_z = (int)ceil((double)size_z / cell_m);
    size_t nc = (size_t)s->cells_x * (size_t)s->cells_z;
    s->species = sy_calloc((size_t)species_count, sizeof *s->species);
    s->first = sy_calloc(nc + 1, sizeof *s->first);
    s->base = sy_calloc(nc, sizeof(float));
    s->step = sy_calloc(nc, sizeof(float));
    if (!s->species || !s->first || !s->base || !s->step) {
        veg_store_destroy(s);
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory for an instance store");
    }
    memcpy(s->species, species, (size_t)species_count * sizeof *species);
    s->species_count = species_count;
    *out = s;
    return SY_OK;
}

void veg_store_destroy(veg_store *s)
{
    if (!s) return;
    sy_free(s->species);
    sy_free(s->staged);
    sy_free(s->inst);
    sy_free(s->first);
    sy_free(s->base);
    sy_free(s->step);
    sy_free(s);
}

sy_status veg_store_add(veg_store *s, const veg_instance *in, size_t n, sy_error *err)
{
    if (!sy_grow((void **)&s->staged, &s->capstaged, s->nstaged + n, sizeof *s->staged))
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory for %zu instances", s->nstaged + n);
    for (size_t k = 0; k < n; k++) {
        const veg_instance *v = &in[k];
        /* Within the terrain (a metre of slack for plants on its edge) and
         * a sane height, so quantisation steps stay finite. */
        if (v->species < 0 || v->species >= s->species_count || v->variant < 0 || v->variant > 15 ||
            !(v->pos[0] >= -1.0f && v->pos[0] <= s->size_x + 1.0f) || !(v->pos[2] >= -1.0f && v->pos[2] <= s->size_z + 1.0f) ||
            !(fabsf(v->pos[1]) <= 1e6f) || !isfinite(v->yaw_deg) || !isfinite(v->scale) || !isfinite(v->color) ||
            !isfinite(v->phase) || !isfinite(v->tilt[0]) || !isfinite(v->tilt[1]))
            return sy_fail(err, SY_ERR_INPUT, "instance %zu: species %d, variant %d or a value out of range",
                           s->nstaged + k, v->species, v->variant);
    }
    memcpy(s->staged + s->nstaged, in, n * sizeof *in);
    s->nstaged += n;
    return SY_OK;
}

static int _cell_index(const veg_store *s, float x, float z)
{
    int i = (int)floorf(x / s->cell), j = (int)floorf(z / s->cell);
    i = i < 0 ? 0 : (i >= s->cells_x ? s->cells_x - 1 : i);
    j = j < 0 ? 0 : (j >= s->cells_z ? s->cells_z - 1 : j);
    return j * s->cells_x + i;
}

static uint16_t _q16(float v)
{
    float q = v * 65535.0f + 0.5f;
    return (uint16_t)(q < 0 ? 0 : q > 65535.0f ? 65535 : q);
}

/* Within a cell: 65536 steps that never reach the next cell's edge. */
static uint16_t _qcell(float v)
{
    float q = v * 65536.0f + 0.5f;
    return (uint16_t)(q < 0 ? 0 : q > 65535.0f ? 65535 : q);
}

static uint8_t _q8(float v)
{
    float q = v * 255.0f + 0.5f;
    return (uint8_t)(q < 0 ? 0 : q > 255.0f ? 255 : q);
}

static _packed _pack(const veg_store *s, int c, const veg_instance *v)
{
    int ci = c % s->cells_x, cj = c / s->cells_x;
    float x0 = (float)ci * s->cell, z0 = (float)cj * s->cell;
    const veg_store_species *sp = &s->species[v->species];
    float range = sp->scale_max - sp->scale_min;
    float yaw = fmodf(v->yaw_deg, 360.0f);
    yaw = yaw < 0 ? yaw + 360.0f : yaw;
    _packed p;
    p.x = _qcell((v->pos[0] - x0) / s->cell);
    p.z = _qcell((v->pos[2] - z0) / s->cell);
    p.y = s->step[c] > 0 ? _q16((v->pos[1] - s->base[c]) / (s->step[c] * 65535.0f)) : 0;
    p.yaw_variant = (uint16_t)(((unsigned)lrintf(yaw / 360.0f * 4096.0f) & 4095u) << 4 | ((unsigned)v->variant & 15u));
    p.scale = range > 0 ? _q8((v->scale - sp->scale_min) / range) : 0;
    p.species = (uint8_t)v->species;
    p.color = _q8(v->color);
    p.phase = _q8(v->phase);
    p.tilt_x = (int8_t)lrintf(fminf(fmaxf(v->tilt[0], -1.0f), 1.0f) * 127.0f);
    p.tilt_z = (int8_t)lrintf(fminf(fmaxf(v->tilt[1], -1.0f), 1.0f) * 127.0f);
    p.reserved = 0;
    return p;
}

sy_status veg_store_finish(veg_store *s, sy_error *err)
{
    size_t nc = (size_t)s->cells_x * (size_t)s->cells_z, n = s->nstaged;
    uint32_t *cell_of = sy_malloc((n ? n : 1) * sizeof *cell_of);
    _packed *inst = sy_realloc(s->inst, (s->count + n ? s->count + n : 1) * sizeof *inst);
    if (!cell_of || !inst) {
        sy_free(cell_of);
        if (inst) s->inst = inst;
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory for %zu instances", n);
    }
    s->inst = inst;
    if (s->count) {
        /* Unpack what is already stored and place everything again. */
        sy_free(cell_of);
        size_t total = s->count + n;
        veg_instance *all = sy_malloc(total * sizeof *all);
        if (!all) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
        for (size_t c = 0; c < nc; c++)
            for (size_t k = s->first[c]; k < s->first[c + 1]; k++) veg_store_get_at(s, c, k, &all[k]);
        if (n) memcpy(all + s->count, s->staged, n * sizeof *all);
        sy_free(s->staged);
        s->staged = all;
        s->nstaged = s->capstaged = total;
        s->count = 0;
        return veg_store_finish(s, err);
    }
    memset(s->first, 0, (nc + 1) * sizeof *s->first);
    for (size_t c = 0; c < nc; c++) s->base[c] = INFINITY, s->step[c] = -INFINITY; /* min, max for now */
    for (size_t k = 0; k < n; k++) {
        const veg_instance *v = &s->staged[k];
        int c = _cell_index(s, v->pos[0], v->pos[2]);
        cell_of[k] = (uint32_t)c;
        s->first[c + 1]++;
        s->base[c] = fminf(s->base[c], v->pos[1]);
        s->step[c] = fmaxf(s->step[c], v->pos[1]);
    }
    for (size_t c = 0; c < nc; c++) {
        s->first[c + 1] += s->first[c];
        if (s->base[c] == INFINITY) s->base[c] = 0, s->step[c] = 0;
        else s->step[c] = (s->step[c] - s->base[c]) / 65535.0f;
    }
    /* A stable counting sort: within a cell, plants keep their order. */
    uint32_t *fill = sy_malloc((nc ? nc : 1) * sizeof *fill);
    if (!fill) {
        sy_free(cell_of);
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    }
    memcpy(fill, s->first, nc * sizeof *fill);
    for (size_t k = 0; k < n; k++) s->inst[fill[cell_of[k]]++] = _pack(s, (int)cell_of[k], &s->staged[k]);
    sy_free(fill);
    sy_free(cell_of);
    s->count = n;
    sy_free(s->staged);
    s->staged = NULL;
    s->nstaged = s->capstaged = 0;
    s->revision++;
    return SY_OK;
}

static int _by_index(const void *a, const void *b)
{
    size_t x = *(const size_t *)a, y = *(const size_t *)b;
    return x < y ? -1 : x > y;
}

sy_status veg_store_remove(veg_store *s, const size_t *indices, size_t n, sy_error *err)
{
    if (s->nstaged) return sy_fail(err, SY_ERR_INPUT, "instance store: plants added and not finished");
    for (size_t k = 0; k < n; k++)
        if (indices[k] >= s->count)
            return sy_fail(err, SY_ERR_INPUT, "instance store: no plant %zu to remove (%zu stored)", indices[k], s->count);
    if (!n) return SY_OK;
    size_t *gone = sy_malloc(n * sizeof *gone);
    veg_instance *keep = sy_malloc((s->count ? s->count : 1) * sizeof *keep);
    if (!gone || !keep) {
        sy_free(gone);
        sy_free(keep);
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory removing %zu plants", n);
    }
    memcpy(gone, indices, n * sizeof *gone);
    qsort(gone, n, sizeof *gone, _by_index);
    size_t nc = (size_t)s->cells_x * (size_t)s->cells_z, kept = 0, g = 0;
    for (size_t c = 0; c < nc; c++)
        for (size_t k = s->first[c]; k < s->first[c + 1]; k++) {
            while (g < n && gone[g] < k) g++;
            if (g < n && gone[g] == k) continue;
            veg_store_get_at(s, c, k, &keep[kept++]);
        }
    sy_free(gone);
    /* What is left, placed again as if just added. */
    sy_free(s->staged);
    s->staged = keep;
    s->nstaged = s->capstaged = kept;
    s->count = 0;
    return veg_store_finish(s, err);
}

uint64_t veg_store_revision(const veg_store *s) { return s->revision; }

size_t veg_store_count(const veg_store *s) { return s->count; }
int veg_store_cells_x(const veg_store *s) { return s->cells_x; }
int veg_store_cells_z(const veg_store *s) { return s->cells_z; }
float veg_store_cell_size(const veg_store *s) { return s->cell; }
int veg_store_species_count(const veg_store *s) { return s->species_count; }
const veg_store_species *veg_store_species_info(const veg_store *s, int index) { return &s->species[index]; }

void veg_store_cell(const veg_store *s, int cx, int cz, size_t *first, size_t *count)
{
    size_t c = (size_t)cz * (size_t)s->cells_x + (size_t)cx;
    *first = s->first[c];
    *count = s->first[c + 1] - s->first[c];
}

void veg_store_cell_heights(const veg_store *s, int cx, int cz, float *min_y, float *max_y)
{
    size_t c = (size_t)cz * (size_t)s->cells_x + (size_t)cx;
    *min_y = s->base[c];
    *max_y = s->base[c] + s->step[c] * 65535.0f;
}

size_t veg_store_bytes(const veg_store *s)
{
    size_t nc = (size_t)s->cells_x * (size_t)s->cells_z;
    return sizeof *s + s->count * sizeof(_packed) + (nc + 1) * sizeof(uint32_t) + 2 * nc * sizeof(float) +
           (size_t)s->species_count * sizeof(veg_store_species);
}

void veg_store_get(const veg_store *s, size_t index, veg_instance *out)
{
    /* The cell of an instance: a binary search in the prefix sums. */
    size_t nc = (size_t)s->cells_x * (size_t)s->cells_z, lo = 0, hi = nc;
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (s->first[mid] <= index) lo = mid;
        else hi = mid;
    }
    veg_store_get_at(s, lo, index, out);
}

void veg_store_get_at(const veg_store *s, size_t lo, size_t index, veg_instance *out)
{
    const _packed *p = &s->inst[index];
    int ci = (int)(lo % (size_t)s->cells_x), cj = (int)(lo / (size_t)s->cells_x);
    const veg_store_species *sp = &s->species[p->species];
    out->pos[0] = (float)ci * s->cell + (float)p->x / 65536.0f * s->cell;
    out->pos[2] = (float)cj * s->cell + (float)p->z / 65536.0f * s->cell;
    out->pos[1] = s->base[lo] + (float)p->y * s->step[lo];
    out->yaw_deg = (float)(p->yaw_variant >> 4) * (360.0f / 4096.0f);
    out->variant = p->yaw_variant & 15;
    out->scale = sp->scale_min + (sp->scale_max - sp->scale_min) * (float)p->scale / 255.0f;
    out->species = p->species;
    out->color = (float)p->color / 255.0f;
    out->phase = (float)p->phase / 255.0f;
    out->tilt[0] = (float)p->tilt_x / 127.0f;
    out->tilt[1] = (float)p->tilt_z / 127.0f;
}

/* ---- CSV ------------------------------------------------------------------------ */

sy_status veg_store_write_csv(const veg_store *s, const char *path, sy_error *err)
{
    sy_atomic_file af;
    sy_status st = sy_atomic_open(&af, path, err);
    if (st) return st;
    fputs("species,x,y,z,yaw_deg,scale\n", af.fp);
    size_t nc = (size_t)s->cells_x * (size_t)s->cells_z;
    for (size_t c = 0; c < nc; c++)
        for (size_t k = s->first[c]; k < s->first[c + 1]; k++) {
            veg_instance v;
            veg_store_get_at(s, c, k, &v);
            sy_fprintf(af.fp, "%s,%.4f,%.4f,%.4f,%.3f,%.5f\n", s->species[v.species].name, (double)v.pos[0],
                       (double)v.pos[1], (double)v.pos[2], (double)v.yaw_deg, (double)v.scale);
        }
    return sy_atomic_commit(&af, err);
}

static int _num(const char **p, double *out)
{
    char *end;
    errno = 0;
    double v = sy_strtod(*p, &end);
    if (end == *p || errno == ERANGE || !isfinite(v) || (*end != ',' && *end != '\n' && *end != '\r' && *end != '\0'))
        return 0;
    *out = v;
    *p = *end == ',' ? end + 1 : end;
    return 1;
}

sy_status veg_store_read_csv(const char *path, float size_x, float size_z, float cell_m,
                             const veg_store_species *species, int species_count, veg_store **out, sy_error *err)
{
    *out = NULL;
    void *data;
    size_t size;
    sy_status st = sy_file_read(path, &data, &size, err);
    if (st) return st;
    veg_store *s;
    st = veg_store_create(size_x, size_z, cell_m, species, species_count, &s, err);
    if (st) {
        sy_free(data);
        return st;
    }
    const char *p = data, *end = (const char *)data + size;
    int line = 1;
    const char *head = "species,x,y,z,yaw_deg,scale";
    if (size < strlen(head) || strncmp(p, head, strlen(head)) != 0)
        st = sy_fail(err, SY_ERR_INPUT, "%s:1: expected the header '%s'", path, head);
    while (st == SY_OK && (p = memchr(p, '\n', (size_t)(end - p))) && ++p < end) {
        line++;
        if (*p == '\n' || (*p == '\r' && p[1] == '\n')) continue;
        const char *comma = memchr(p, ',', (size_t)(end - p));
        const char *nl = memchr(p, '\n', (size_t)(end - p));
        if (!comma || (nl && comma > nl)) {
            st = sy_fail(err, SY_ERR_INPUT, "%s:%d: expected species,x,y,z,yaw_deg,scale", path, line);
            break;
        }
        veg_instance v = {0};
        v.species = -1;
        for (int k = 0; k < species_count; k++)
            if (strlen(species[k].name) == (size_t)(comma - p) && strncmp(species[k].name, p, (size_t)(comma - p)) == 0)
                v.species = k;
        if (v.species < 0) {
            st = sy_fail(err, SY_ERR_INPUT, "%s:%d: species '%.*s' is not in the scene", path, line,
                         (int)(comma - p > 64 ? 64 : comma - p), p);
            break;
        }
        const char *q = comma + 1;
        double f[5];
        for (int k = 0; k < 5 && st == SY_OK; k++)
            if (!_num(&q, &f[k]))
                st = sy_fail(err, SY_ERR_INPUT, "%s:%d: column %d is not a number", path, line, k + 2);
        if (st) break;
        if (q[-1] == ',' || (q < end && *q != '\n' && *q != '\r')) {
            st = sy_fail(err, SY_ERR_INPUT, "%s:%d: more than the six columns species,x,y,z,yaw_deg,scale", path, line);
            break;
        }
        if (fabs(f[3]) > 1e6) {
            st = sy_fail(err, SY_ERR_INPUT, "%s:%d: yaw_deg %g is outside -1e6..1e6", path, line, f[3]);
            break;
        }
        if (f[0] < 0 || f[2] < 0 || f[0] > size_x || f[2] > size_z || fabs(f[1]) > 1e6) {
            st = sy_fail(err, SY_ERR_INPUT, "%s:%d: position %g,%g,%g is outside the terrain", path, line, f[0], f[1], f[2]);
            break;
        }
        const veg_store_species *sp = &species[v.species];
        if (f[4] < sp->scale_min - 1e-3 || f[4] > sp->scale_max + 1e-3) {
            st = sy_fail(err, SY_ERR_INPUT, "%s:%d: scale %g outside the species' %g..%g", path, line, f[4],
                         (double)sp->scale_min, (double)sp->scale_max);
            break;
        }
        v.pos[0] = (float)f[0], v.pos[1] = (float)f[1], v.pos[2] = (float)f[2];
        v.yaw_deg = (float)f[3];
        v.scale = (float)f[4];
        uint64_t h = sy_hash64((uint64_t)lrint(f[0] * 1000.0) * 73856093ull ^ (uint64_t)lrint(f[2] * 1000.0));
        v.variant = (int)(h & 3u);
        v.color = (float)((h >> 8) & 255u) / 255.0f;
        v.phase = (float)((h >> 16) & 255u) / 255.0f;
        st = veg_store_add(s, &v, 1, err);
    }
    sy_free(data);
    if (st == SY_OK) st = veg_store_finish(s, err);
    if (st) {
        veg_store_destroy(s);
        return st;
    }
    *out = s;
    return SY_OK;
}

/* ---- the .svi file ---------------------------------------------------------------
 * little-endian throughout:
 *   "SYLVASVI" | u32 version | u32 species | u32 cells_x | u32 cells_z
 *   | f32 size_x | f32 size_z | f32 cell | u64 instances | u64 scene fingerprint
 *   | species: (u8 name length, name, f32 scale_min, f32 scale_max) each
 *   | cells: (u32 count, f32 base_y, f32 step_y) each
 *   | instances: 16 bytes each | u64 FNV-1a of everything before */

#define _SVI_VERSION 1u

typedef struct {
    unsigned char *p;
    size_t n, cap;
    int nomem;
} _buf;

static void _put(_buf *b, const void *data, size_t n)
{
    if (b->nomem) return;
    if (!sy_grow((void **)&b->p, &b->cap, b->n + n, 1)) {
        b->nomem = 1;
        return;
    }
    memcpy(b->p + b->n, data, n);
    b->n += n;
}

static void _put32(_buf *b, uint32_t v)
{
    unsigned char c[4] = {(unsigned char)v, (unsigned char)(v >> 8), (unsigned char)(v >> 16), (unsigned char)(v >> 24)};
    _put(b, c, 4);
}
static void _put64(_buf *b, uint64_t v)
{
    _put32(b, (uint32_t)v);
    _put32(b, (uint32_t)(v >> 32));
}
static void _putf(_buf *b, float f)
{
    uint32_t u;
    memcpy(&u, &f, 4);
    _put32(b, u);
}

sy_status veg_store_encode_svi(const veg_store *s, uint64_t scene_fingerprint, void **data, size_t *size, sy_error *err)
{
    _buf b = {0};
    _put(&b, "SYLVASVI", 8);
    _put32(&b, _SVI_VERSION);
    _put32(&b, (uint32_t)s->species_count);
    _put32(&b, (uint32_t)s->cells_x);
    _put32(&b, (uint32_t)s->cells_z);
    _putf(&b, s->size_x);
    _putf(&b, s->size_z);
    _putf(&b, s->cell);
    _put64(&b, s->count);
    _put64(&b, scene_fingerprint);
    for (int k = 0; k < s->species_count; k++) {
        unsigned char len = (unsigned char)strnlen(s->species[k].name, 63);
        _put(&b, &len, 1);
        _put(&b, s->species[k].name, len);
        _putf(&b, s->species[k].scale_min);
        _putf(&b, s->species[k].scale_max);
    }
    size_t nc = (size_t)s->cells_x * (size_t)s->cells_z;
    for (size_t c = 0; c < nc; c++) {
        _put32(&b, s->first[c + 1] - s->first[c]);
        _putf(&b, s->base[c]);
        _putf(&b, s->step[c]);
    }
    for (size_t k = 0; k < s->count; k++) {
        const _packed *p = &s->inst[k];
        unsigned char r[16] = {(unsigned char)p->x, (unsigned char)(p->x >> 8), (unsigned char)p->z,
                               (unsigned char)(p->z >> 8), (unsigned char)p->y, (unsigned char)(p->y >> 8),
                               (unsigned char)p->yaw_variant, (unsigned char)(p->yaw_variant >> 8), p->scale,
                               p->species, p->color, p->phase, (unsigned char)p->tilt_x, (unsigned char)p->tilt_z, 0, 0};
        _put(&b, r, 16);
    }
    if (!b.nomem) _put64(&b, sy_fnv1a64(SY_FNV_START, b.p, b.n));
    if (b.nomem) {
        sy_free(b.p);
        *data = NULL, *size = 0;
        return sy_fail(err, SY_ERR_RUNTIME, "out of memory for the instance file");
    }
    *data = b.p, *size = b.n;
    return SY_OK;
}

sy_status veg_store_write_svi(const veg_store *s, uint64_t scene_fingerprint, const char *path, sy_error *err)
{
    void *data;
    size_t size;
    sy_status st = veg_store_encode_svi(s, scene_fingerprint, &data, &size, err);
    if (st == SY_OK) st = sy_file_write_atomic(path, data, size, err);
    sy_free(data);
    return st;
}

typedef struct {
    const unsigned char *p;
    size_t n, at;
    int short_read;
} _rd;

static const unsigned char *_take(_rd *r, size_t n)
{
    if (r->short_read || r->n - r->at < n) {
        r->short_read = 1;
        return NULL;
    }
    const unsigned char *q = r->p + r->at;
    r->at += n;
    return q;
}
static uint32_t _get32(_rd *r)
{
    const unsigned char *c = _take(r, 4);
    return c ? (uint32_t)c[0] | (uint32_t)c[1] << 8 | (uint32_t)c[2] << 16 | (uint32_t)c[3] << 24 : 0;
}
static uint64_t _get64(_rd *r)
{
    uint64_t lo = _get32(r);
    return lo | (uint64_t)_get32(r) << 32;
}
static float _getf(_rd *r)
{
    uint32_t u = _get32(r);
    float f;
    memcpy(&f, &u, 4);
    return f;
}

sy_status veg_store_read_svi_memory(const void *data, size_t size, const char *name, uint64_t scene_fingerprint,
                                    const veg_store_species *species, int species_count, veg_store **out,
                                    sy_error *err)
{
    *out = NULL;
    _rd r = {data, size, 0, 0};
    const unsigned char *magic = _take(&r, 8);
    if (!magic || memcmp(magic, "SYLVASVI", 8) != 0)
        return sy_fail(err, SY_ERR_INPUT, "%s: not a sylva instance file", name);
    uint32_t version = _get32(&r);
    if (!r.short_read && version != _SVI_VERSION)
        return sy_fail(err, SY_ERR_INPUT, "%s: instance file version %u; this sylva reads version %u", name, version,
                       _SVI_VERSION);
    /* Everything else is trusted only once the checksum holds. */
    const unsigned char *bytes = data;
    uint64_t sum = 0;
    for (int k = 7; size >= 16 && k >= 0; k--) sum = sum << 8 | bytes[size - 8 + (size_t)k];
    if (size < 16 || sy_fnv1a64(SY_FNV_START, bytes, size - 8) != sum)
        return sy_fail(err, SY_ERR_INPUT, "%s: truncated or corrupted (checksum mismatch)", name);
    r.n = size - 8;
    uint32_t nsp = _get32(&r), cx = _get32(&r), cz = _get32(&r);
    float sx = _getf(&r), sz = _getf(&r), cell = _getf(&r);
    uint64_t count = _get64(&r), fp = _get64(&r);
    if (r.short_read) return sy_fail(err, SY_ERR_INPUT, "%s: truncated header", name);
    if (fp != scene_fingerprint)
        return sy_fail(err, SY_ERR_INPUT, "%s: made for another scene (terrain or species differ); scatter again", name);
    /* Sizes are checked before they are used, even under a good checksum:
     * the file may come from anywhere. */
    if (nsp < 1 || nsp > 255 || !(cell >= 1.0f && cell <= 10000.0f) || !(sx > 0 && sx <= 1e7f) ||
        !(sz > 0 && sz <= 1e7f) || cx != (uint32_t)ceil((double)sx / cell) || cz != (uint32_t)ceil((double)sz / cell) ||
        count > (r.n - r.at) / 16)
        return sy_fail(err, SY_ERR_INPUT, "%s: inconsistent header", name);
    veg_store_species table[255];
    int map[255];
    for (uint32_t k = 0; k < nsp; k++) {
        const unsigned char *len = _take(&r, 1);
        const unsigned char *str = len ? _take(&r, *len) : NULL;
        table[k].scale_min = _getf(&r);
        table[k].scale_max = _getf(&r);
        if (r.short_read || !str || *len > 63) return sy_fail(err, SY_ERR_INPUT, "%s: truncated species table", name);
        if (!(isfinite(table[k].scale_min) && isfinite(table[k].scale_max) && table[k].scale_min > 0 &&
              table[k].scale_min <= table[k].scale_max))
            return sy_fail(err, SY_ERR_INPUT, "%s: species %u has a bad scale range", name, k);
        memcpy(table[k].name, str, *len);
        table[k].name[*len] = '\0';
        map[k] = -1;
        for (int j = 0; j < species_count; j++)
            if (strcmp(species[j].name, table[k].name) == 0) map[k] = j;
        if (map[k] < 0)
            return sy_fail(err, SY_ERR_INPUT, "%s: species '%s' is not in the scene", name, table[k].name);
    }
    size_t nc = (size_t)cx * (size_t)cz;
    if ((uint64_t)(r.n - r.at) != (uint64_t)nc * 12u + count * 16u)
        return sy_fail(err, SY_ERR_INPUT, "%s: cells and instances do not add up", name);
    veg_store *s;
    /* The store keeps the file's scale ranges, under the scene's indices. */
    veg_store_species mapped[255];
    for (int j = 0; j < species_count && j < 255; j++) {
        mapped[j] = species[j];
        for (uint32_t k = 0; k < nsp; k++)
            if (map[k] == j) mapped[j] = table[k];
    }
    sy_status st = veg_store_create(sx, sz, cell, mapped, species_count, &s, err);
    if (st) return st;
    uint64_t total = 0;
    int bad_heights = 0;
    for (size_t c = 0; c < nc && !r.short_read; c++) {
        uint32_t n = _get32(&r);
        s->base[c] = _getf(&r);
        s->step[c] = _getf(&r);
        bad_heights |= !(fabsf(s->base[c]) <= 1e6f && s->step[c] >= 0.0f && s->step[c] * 65535.0f <= 2e6f);
        total += n;
        s->first[c + 1] = (uint32_t)(total > UINT32_MAX ? UINT32_MAX : total);
    }
    if (bad_heights) {
        veg_store_destroy(s);
        return sy_fail(err, SY_ERR_INPUT, "%s: a cell's height range is not usable", name);
    }
    if (r.short_read || total != count || r.n - r.at != count * 16) {
        veg_store_destroy(s);
        return sy_fail(err, SY_ERR_INPUT, "%s: cells and instances do not add up", name);
    }
    s->inst = sy_malloc((count ? count : 1) * sizeof *s->inst);
    if (!s->inst) {
        veg_store_destroy(s);
        return sy_fail(err, SY_ERR_RUNTIME, "%s: out of memory for %llu instances", name, (unsigned long long)count);
    }
    for (size_t k = 0; k < count; k++) {
        const unsigned char *q = _take(&r, 16);
        _packed *p = &s->inst[k];
        p->x = (uint16_t)(q[0] | q[1] << 8);
        p->z = (uint16_t)(q[2] | q[3] << 8);
        p->y = (uint16_t)(q[4] | q[5] << 8);
        p->yaw_variant = (uint16_t)(q[6] | q[7] << 8);
        p->scale = q[8];
        p->color = q[10];
        p->phase = q[11];
        p->tilt_x = (int8_t)q[12];
        p->tilt_z = (int8_t)q[13];
        p->reserved = 0;
        if (q[9] >= nsp) {
            veg_store_destroy(s);
            return sy_fail(err, SY_ERR_INPUT, "%s: instance %zu names species %u of %u", name, k, q[9], nsp);
        }
        p->species = (uint8_t)map[q[9]];
    }
    s->count = count;
    *out = s;
    return SY_OK;
}

sy_status veg_store_read_svi(const char *path, uint64_t scene_fingerprint, const veg_store_species *species,
                             int species_count, veg_store **out, sy_error *err)
{
    *out = NULL;
    void *data;
    size_t size;
    sy_status st = sy_file_read(path, &data, &size, err);
    if (st) return st;
    st = veg_store_read_svi_memory(data, size, path, scene_fingerprint, species, species_count, out, err);
    sy_free(data);
    return st;
}
