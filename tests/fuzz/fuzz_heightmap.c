/* A heightmap file of one format (FUZZ_EXT, the name's extension, which
 * picks the loader), loaded as the terrain, and the view the renderer
 * would suggest for it. */
#include "fuzz.h"
#include "terrain/terrain.h"

#ifndef FUZZ_EXT
#error "FUZZ_EXT names the heightmap format: png, pgm, r16 or asc"
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file("heightmap." FUZZ_EXT, data, size);
    if (!path) return 0;
    terrain_desc desc = {.source = path, .threads = 1};
    terrain_heightfield hf;
    sy_error err = {0};
    sy_status st = terrain_load(&desc, &hf, &err);
    fuzz_check_error(st, &err);
    if (st) return 0;
    terrain_view view;
    terrain_suggest_view(&hf, &view);
    float n[3];
    terrain_normal(&hf, view.eye[0], view.eye[2], n);
    volatile float h = terrain_height(&hf, view.eye[0], view.eye[2]) + n[1];
    (void)h;
    terrain_free(&hf);
    return 0;
}
