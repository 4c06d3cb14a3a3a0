/* The one copy of stb_perlin in terrain/ (see terrain_perlin.h). */
#define STB_PERLIN_IMPLEMENTATION
#include "terrain_perlin.h"
