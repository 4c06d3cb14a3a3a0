#include "terrain_internal.h"

#include <string.h>

/* Generated terrains kept on disk, one file per set of inputs, so a second
 * start of a scene skips the landscape and the erosion. The file's name is
 * a hash of everything the samples follow from: the generator's own source
 * and the build that compiled it (TERRAIN_GENERATOR_ID, from CMake), the
 * sides, the size, the relief and the seed. A file that does not hold what
 * its name promises (truncated, damaged, another version) is made again.
 *
 * The entry (sy_cache_write) holds the f32 samples, 0..1, row-major. */

#ifndef TERRAIN_GENERATOR_ID
#define TERRAIN_GENERATOR_ID "unversioned"
#endif

static uint64_t _key(int w, int h, float size_x, float size_z, float relief_m, uint64_t seed)
{
    const char *id = TERRAIN_GENERATOR_ID;
    uint64_t k = sy_fnv1a64(SY_FNV_START, id, strlen(id));
    int32_t sides[2] = {w, h};
    float dims[3] = {size_x, size_z, relief_m};
    k = sy_fnv1a64(k, sides, sizeof sides);
    k = sy_fnv1a64(k, dims, sizeof dims);
    k = sy_fnv1a64(k, &seed, sizeof seed);
    return sy_hash64(k);
}

sy_status terrain_procedural_cached(const char *cache_dir, int w, int h, float size_x, float size_z, float relief_m,
                                    uint64_t seed, int threads, float *out01, sy_error *err)
{
    uint64_t key = _key(w, h, size_x, size_z, relief_m, seed);
    size_t n = (size_t)w * (size_t)h;
    /* Even a sound entry is taken only with samples the generator could
     * have made. */
    if (sy_cache_read_unit(cache_dir, "terrain", key, n, out01)) {
        sy_log(SY_LOG_INFO, "terrain %dx%d from the cache (%s)", w, h, cache_dir);
        return SY_OK;
    }
    sy_status st = terrain_procedural(w, h, size_x, size_z, relief_m, seed, threads, out01, err);
    if (st == SY_OK) sy_cache_write(cache_dir, "terrain", key, out01, n * sizeof(float));
    return st;
}
