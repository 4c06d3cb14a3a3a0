#include "terrain_internal.h"

#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

/* Generated terrains kept on disk, one file per set of inputs, so a second
 * start of a scene skips the landscape and the erosion. The file's name is
 * a hash of everything the samples follow from: the generator's own source
 * and the build that compiled it (TERRAIN_GENERATOR_ID, from CMake), the
 * sides, the size, the relief and the seed. A file that does not hold what
 * its name promises (truncated, damaged, another version) is made again.
 *
 *   "SYLVATRN" | u32 version | u32 width | u32 height | u32 0 | u64 key
 *   | f32 samples (0..1, row-major) | u64 FNV-1a of everything before
 * in the byte order of the machine that wrote it (a foreign one fails the
 * checksum and is made again). */

#ifndef TERRAIN_GENERATOR_ID
#define TERRAIN_GENERATOR_ID "unversioned"
#endif

#define _MAGIC "SYLVATRN"
#define _VERSION 1u
#define _HEADER 32u

typedef struct {
    uint64_t key;
    int w, h;
    size_t bytes; /* the whole file */
} _entry;

static _entry _entry_of(int w, int h, float size_x, float size_z, float relief_m, uint64_t seed)
{
    const char *id = TERRAIN_GENERATOR_ID;
    uint64_t k = sy_fnv1a64(SY_FNV_START, id, strlen(id));
    int32_t sides[2] = {w, h};
    float dims[3] = {size_x, size_z, relief_m};
    k = sy_fnv1a64(k, sides, sizeof sides);
    k = sy_fnv1a64(k, dims, sizeof dims);
    k = sy_fnv1a64(k, &seed, sizeof seed);
    return (_entry){sy_hash64(k), w, h, _HEADER + (size_t)w * (size_t)h * sizeof(float) + 8u};
}

/* NULL when `data` is the entry, else what is wrong with it. */
static const char *_check(const unsigned char *data, size_t size, const _entry *e)
{
    uint32_t head[4];
    uint64_t key, sum;
    if (size < _HEADER + 8u || memcmp(data, _MAGIC, 8) != 0) return "not a terrain cache file";
    memcpy(head, data + 8, sizeof head);
    memcpy(&key, data + 24, sizeof key);
    if (head[0] != _VERSION) return "another version";
    if (size != e->bytes) return "truncated or of another size";
    memcpy(&sum, data + size - 8, sizeof sum);
    if (sy_fnv1a64(SY_FNV_START, data, size - 8) != sum) return "damaged (checksum mismatch)";
    if (key != e->key || head[1] != (uint32_t)e->w || head[2] != (uint32_t)e->h) return "made from other inputs";
    return NULL;
}

static char *_path(const char *dir, const _entry *e)
{
    char name[48];
    snprintf(name, sizeof name, "terrain-%016" PRIx64 ".bin", e->key);
    return sy_path_join(dir, name);
}

static void _keep(const char *dir, const char *path, const _entry *e, const float *v)
{
    sy_error err = {0};
    unsigned char *buf = sy_malloc(e->bytes);
    if (!buf) {
        sy_log(SY_LOG_WARN, "terrain cache: out of memory; the terrain is not kept");
        return;
    }
    uint32_t head[4] = {_VERSION, (uint32_t)e->w, (uint32_t)e->h, 0u};
    memcpy(buf, _MAGIC, 8);
    memcpy(buf + 8, head, sizeof head);
    memcpy(buf + 24, &e->key, sizeof e->key);
    memcpy(buf + _HEADER, v, e->bytes - _HEADER - 8u);
    uint64_t sum = sy_fnv1a64(SY_FNV_START, buf, e->bytes - 8u);
    memcpy(buf + e->bytes - 8u, &sum, sizeof sum);
    if (sy_make_dirs(dir, &err) || sy_file_write_atomic(path, buf, e->bytes, &err))
        sy_log(SY_LOG_WARN, "terrain cache: %s; the terrain is made again next time", err.msg);
    sy_free(buf);
}

sy_status terrain_procedural_cached(const char *cache_dir, int w, int h, float size_x, float size_z, float relief_m,
                                    uint64_t seed, int threads, float *out01, sy_error *err)
{
    if (!cache_dir || !cache_dir[0]) return terrain_procedural(w, h, size_x, size_z, relief_m, seed, threads, out01, err);
    _entry e = _entry_of(w, h, size_x, size_z, relief_m, seed);
    char *path = _path(cache_dir, &e);
    if (!path) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    void *data = NULL;
    size_t size = 0;
    sy_error rerr = {0};
    FILE *probe = fopen(path, "rb");
    if (probe) {
        fclose(probe);
        if (sy_file_read(path, &data, &size, &rerr) == SY_OK) {
            const char *why = _check(data, size, &e);
            size_t n = (size_t)w * (size_t)h;
            /* Even a sound file is taken only with samples the generator
             * could have made. */
            if (!why) {
                memcpy(out01, (const unsigned char *)data + _HEADER, n * sizeof(float));
                for (size_t k = 0; k < n && !why; k++)
                    if (!(out01[k] >= 0.0f && out01[k] <= 1.0f)) why = "holds samples outside 0..1";
            }
            if (!why) {
                sy_free(data);
                sy_log(SY_LOG_INFO, "terrain %dx%d from the cache (%s)", w, h, path);
                sy_free(path);
                return SY_OK;
            }
            sy_log(SY_LOG_WARN, "%s: %s; making the terrain again", path, why);
        } else {
            sy_log(SY_LOG_WARN, "%s; making the terrain again", rerr.msg);
        }
        sy_free(data);
    }
    sy_status st = terrain_procedural(w, h, size_x, size_z, relief_m, seed, threads, out01, err);
    if (st == SY_OK) _keep(cache_dir, path, &e, out01);
    sy_free(path);
    return st;
}
