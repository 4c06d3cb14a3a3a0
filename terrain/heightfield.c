#include "terrain_internal.h"

#include <math.h>
#include <string.h>

terrain_desc terrain_desc_defaults(const terrain_desc *desc)
{
    terrain_desc d = desc ? *desc : (terrain_desc){0};
    if (!d.source || !d.source[0]) d.source = "procedural";
    if (d.height_min_m == 0.0f && d.height_max_m == 0.0f) d.height_max_m = 350.0f;
    if (d.resolution == 0) d.resolution = 1025;
    return d;
}

static int _terrain_size_ok(double v) { return v >= TERRAIN_MIN_SIZE_M && v <= TERRAIN_MAX_SIZE_M; }
/* TERRAIN_MIN_SIZE_M..TERRAIN_MAX_SIZE_M as messages write it. */
#define _SIZE_RANGE "1..1e7"

static sy_status _terrain_check_size(const char *name, float v, sy_error *err)
{
    if (v != 0.0f && !_terrain_size_ok(v))
        return sy_fail_key(err, SY_ERR_INPUT, "terrain", name, " = %g: must be a size in metres, " _SIZE_RANGE ", or 0 for the source's own",
                           (double)v);
    return SY_OK;
}

static sy_status _terrain_check_side(const char *what, int w, int h, sy_error *err)
{
    if (w < TERRAIN_MIN_SIDE || h < TERRAIN_MIN_SIDE || w > TERRAIN_MAX_SIDE || h > TERRAIN_MAX_SIDE)
        return sy_fail(err, SY_ERR_INPUT, "%s: heightmap is %dx%d; each side must be %d..%d samples",
                       what, w, h, TERRAIN_MIN_SIDE, TERRAIN_MAX_SIDE);
    return SY_OK;
}

static void _terrain_minmax(terrain_heightfield *hf)
{
    size_t n = (size_t)hf->width * (size_t)hf->height;
    float lo = hf->h[0], hi = hf->h[0];
    for (size_t k = 1; k < n; k++) {
        lo = hf->h[k] < lo ? hf->h[k] : lo;
        hi = hf->h[k] > hi ? hf->h[k] : hi;
    }
    hf->h_min = lo;
    hf->h_max = hi;
}

sy_status terrain_from_heights(int width, int height, float size_x, float size_z,
                               const float *heights, terrain_heightfield *out, sy_error *err)
{
    memset(out, 0, sizeof *out);
    sy_status st = _terrain_check_side("terrain", width, height, err);
    if (st) return st;
    if (!(size_x > 0.0f) || !(size_z > 0.0f) || !isfinite(size_x) || !isfinite(size_z))
        return sy_fail(err, SY_ERR_INPUT, "terrain size %gx%g m: must be positive and finite",
                       (double)size_x, (double)size_z);
    size_t n = (size_t)width * (size_t)height;
    for (size_t k = 0; k < n; k++)
        if (!isfinite(heights[k]))
            return sy_fail(err, SY_ERR_INPUT, "terrain: height sample %zu is not a finite number", k);
    out->h = sy_malloc(n * sizeof(float));
    if (!out->h) return sy_fail(err, SY_ERR_RUNTIME, "out of memory for a %dx%d terrain", width, height);
    memcpy(out->h, heights, n * sizeof(float));
    out->width = width;
    out->height = height;
    out->size_x = size_x;
    out->size_z = size_z;
    _terrain_minmax(out);
    return SY_OK;
}

void terrain_free(terrain_heightfield *hf)
{
    if (!hf) return;
    sy_free(hf->h);
    memset(hf, 0, sizeof *hf);
}

static sy_status _terrain_load_image(const char *path, int *w, int *h, float **out01, sy_error *err)
{
    void *data;
    size_t size;
    sy_status st = sy_file_read(path, &data, &size, err);
    if (st) return st;
    /* The sides from the header, before a byte is decoded. */
    sy_image img;
    st = sy_image_info_memory(data, size, path, &img, err);
    if (st == SY_OK) st = _terrain_check_side(path, img.width, img.height, err);
    if (st == SY_OK) st = sy_image_load_memory(data, size, path, 1, &img, err);
    sy_free(data);
    if (st) return st;
    size_t n = (size_t)img.width * (size_t)img.height;
    float *v = sy_malloc(n * sizeof(float));
    if (!v) {
        sy_image_free(&img);
        return sy_fail(err, SY_ERR_RUNTIME, "%s: out of memory", path);
    }
    if (img.bits == 16) {
        const uint16_t *p = img.pixels;
        for (size_t k = 0; k < n; k++) v[k] = (float)p[k] / 65535.0f;
    } else {
        const uint8_t *p = img.pixels;
        for (size_t k = 0; k < n; k++) v[k] = (float)p[k] / 255.0f;
    }
    *w = img.width;
    *h = img.height;
    *out01 = v;
    sy_image_free(&img);
    return SY_OK;
}

/* Sizes a file's terrain: unset sizes come from the source (an .asc's cell
 * size, or 2048 m on an image's long side) and one given size keeps the
 * aspect. Each side must end up within the bounds; the message names what
 * set the size that breaks them. */
static sy_status _terrain_source_size(terrain_desc *d, int w, int h, const terrain_asc_info *asc,
                                      sy_error *err)
{
    double ax = (double)(w - 1), az = (double)(h - 1), sx = d->size_x_m, sz = d->size_z_m;
    if (sx == 0 && sz == 0) {
        if (asc) {
            sx = ax * asc->cell_x_m;
            sz = az * asc->cell_z_m;
        } else if (ax >= az) {
            sx = 2048.0;
            sz = 2048.0 * az / ax;
        } else {
            sz = 2048.0;
            sx = 2048.0 * ax / az;
        }
    } else if (sz == 0) {
        sz = sx * az / ax;
    } else if (sx == 0) {
        sx = sz * ax / az;
    }
    if (!_terrain_size_ok(sx) || !_terrain_size_ok(sz)) {
        if (d->size_x_m != 0 || d->size_z_m != 0)
            return sy_fail(err, SY_ERR_INPUT,
                           "%s: terrain.%s = %g with a %dx%d heightmap makes the terrain %g x %g m; each side must be " _SIZE_RANGE " m",
                           d->source, d->size_x_m != 0 ? "size_x_m" : "size_z_m",
                           (double)(d->size_x_m != 0 ? d->size_x_m : d->size_z_m), w, h, sx, sz);
        if (asc && asc->geographic)
            return sy_fail(err, SY_ERR_INPUT,
                           "%s: cellsize %g degrees at latitude %.6g makes the terrain %g x %g m; each side must be " _SIZE_RANGE " m",
                           d->source, asc->cellsize, asc->latitude_deg, sx, sz);
        if (asc)
            return sy_fail(err, SY_ERR_INPUT,
                           "%s: cellsize %g makes the terrain %g x %g m; each side must be " _SIZE_RANGE " m", d->source,
                           asc->cellsize, sx, sz);
        return sy_fail(err, SY_ERR_INPUT,
                       "%s: a %dx%d heightmap makes the terrain %g x %g m; each side must be " _SIZE_RANGE " m: set terrain.size_x_m and size_z_m",
                       d->source, w, h, sx, sz);
    }
    d->size_x_m = (float)sx;
    d->size_z_m = (float)sz;
    return SY_OK;
}

sy_status terrain_load(const terrain_desc *desc, terrain_heightfield *out, sy_error *err)
{
    memset(out, 0, sizeof *out);
    terrain_desc d = terrain_desc_defaults(desc);
    sy_status st;
    if ((st = _terrain_check_size("size_x_m", d.size_x_m, err)) ||
        (st = _terrain_check_size("size_z_m", d.size_z_m, err)))
        return st;
    if (!isfinite(d.height_min_m) || !isfinite(d.height_max_m) || fabsf(d.height_min_m) > 1e6f ||
        fabsf(d.height_max_m) > 1e6f || !(d.height_max_m > d.height_min_m))
        return sy_fail(err, SY_ERR_INPUT,
                       "terrain.height_min_m = %g, height_max_m = %g: need min < max, both within +-1e6",
                       (double)d.height_min_m, (double)d.height_max_m);

    int w = 0, h = 0, metric = 0;
    float *v = NULL;
    terrain_asc_info info;
    if (strcmp(d.source, "procedural") == 0) {
        if (d.resolution < TERRAIN_MIN_SIDE || d.resolution > TERRAIN_MAX_SIDE)
            return sy_fail_key(err, SY_ERR_INPUT, "terrain", "resolution", " = %d: must be %d..%d", d.resolution,
                               TERRAIN_MIN_SIDE, TERRAIN_MAX_SIDE);
        w = h = d.resolution;
        v = sy_malloc((size_t)w * (size_t)h * sizeof(float));
        if (!v) return sy_fail(err, SY_ERR_RUNTIME, "out of memory for a %dx%d terrain", w, h);
        float sx = d.size_x_m > 0 ? d.size_x_m : 2048.0f;
        float sz = d.size_z_m > 0 ? d.size_z_m : sx;
        if (d.size_x_m == 0 && d.size_z_m > 0) sx = sz;
        st = terrain_procedural_cached(d.cache_dir, w, h, sx, sz, d.height_max_m - d.height_min_m, d.seed, d.threads, v,
                                       err);
        d.size_x_m = sx;
        d.size_z_m = sz;
    } else {
        char ext[16];
        sy_path_ext(d.source, ext, sizeof ext);
        void *data = NULL;
        size_t size = 0;
        if (strcmp(ext, "png") == 0) {
            st = _terrain_load_image(d.source, &w, &h, &v, err);
        } else if (strcmp(ext, "pgm") == 0 || strcmp(ext, "r16") == 0 || strcmp(ext, "raw") == 0 ||
                   strcmp(ext, "asc") == 0) {
            st = sy_file_read(d.source, &data, &size, err);
            if (st == SY_OK && strcmp(ext, "pgm") == 0) {
                st = terrain_parse_pgm(data, size, d.source, &w, &h, &v, err);
            } else if (st == SY_OK && ext[0] == 'r') {
                st = terrain_parse_r16(data, size, d.source, d.raw_width, d.raw_height, &w, &h, &v, err);
            } else if (st == SY_OK) {
                st = terrain_parse_asc(data, size, d.source, &w, &h, &v, &info, err);
                metric = 1;
                if (st == SY_OK && info.nodata_count)
                    sy_log(SY_LOG_INFO, "%s: %zu NODATA cells filled with the lowest height",
                           d.source, info.nodata_count);
            }
            sy_free(data);
        } else {
            return sy_fail(err, SY_ERR_INPUT,
                           "%s: unknown heightmap format '.%s' (expected .png, .pgm, .r16, .raw or .asc)",
                           d.source, ext);
        }
        if (st == SY_OK) st = _terrain_check_side(d.source, w, h, err);
        int sized_by_cells = metric && d.size_x_m == 0 && d.size_z_m == 0;
        if (st == SY_OK) st = _terrain_source_size(&d, w, h, metric ? &info : NULL, err);
        if (st == SY_OK && sized_by_cells && info.geographic)
            sy_log(SY_LOG_INFO, "%s: cell size is in degrees; using %.2f x %.2f m", d.source, info.cell_x_m,
                   info.cell_z_m);
    }
    if (st) {
        sy_free(v);
        return st;
    }
    if (!metric) {
        size_t n = (size_t)w * (size_t)h;
        float lo = d.height_min_m, range = d.height_max_m - d.height_min_m;
        for (size_t k = 0; k < n; k++) v[k] = lo + range * v[k];
    }
    out->width = w;
    out->height = h;
    out->size_x = d.size_x_m;
    out->size_z = d.size_z_m;
    out->h = v;
    _terrain_minmax(out);
    return SY_OK;
}
