/* Private to terrain/: the procedural source and its cache. */
#ifndef SYLVA_TERRAIN_INTERNAL_H
#define SYLVA_TERRAIN_INTERNAL_H

#include "terrain/terrain.h"

/* Shared between the files of the module only: kept out of the shared
 * library's exported names. */
#pragma GCC visibility push(hidden)

/* Fills w * h samples in 0..1 of a landscape covering size_x by size_z metres
 * whose heights will span relief_m metres (erosion needs true slopes). */
sy_status terrain_procedural(int w, int h, float size_x, float size_z, float relief_m, uint64_t seed,
                             int threads, float *out01, sy_error *err);
/* The same, taken from the cache in `cache_dir` when it holds this
 * landscape, else made and kept there (NULL or "": made, not kept). A
 * cache that cannot be read or written costs a log line, never the load. */
sy_status terrain_procedural_cached(const char *cache_dir, int w, int h, float size_x, float size_z, float relief_m,
                                    uint64_t seed, int threads, float *out01, sy_error *err);

#pragma GCC visibility pop

#endif
