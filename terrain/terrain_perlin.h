/* Private to terrain/: stb_perlin under names of terrain's own, compiled
 * once in terrain_perlin.c. Renamed, they cannot meet the stb_perlin of a program
 * that links sylva, statically or not, and the shared library keeps them
 * to itself. */
#ifndef SYLVA_TERRAIN_PERLIN_H
#define SYLVA_TERRAIN_PERLIN_H

#define stb_perlin_noise3 _terrain_perlin_noise3
#define stb_perlin_noise3_seed _terrain_perlin_noise3_seed
#define stb_perlin_ridge_noise3 _terrain_perlin_ridge_noise3
#define stb_perlin_fbm_noise3 _terrain_perlin_fbm_noise3
#define stb_perlin_turbulence_noise3 _terrain_perlin_turbulence_noise3
#define stb_perlin_noise3_wrap_nonpow2 _terrain_perlin_noise3_wrap_nonpow2
#define stb_perlin_noise3_internal _terrain_perlin_noise3_internal
#include <stb_perlin.h>

#endif
