/* The one copy of stb_perlin in vegetation/ (see veg_perlin.h). */
#define STB_PERLIN_IMPLEMENTATION
#include "veg_perlin.h"
