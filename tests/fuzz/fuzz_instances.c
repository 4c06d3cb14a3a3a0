/* Plant instance files: the binary .svi from memory (FUZZ_SVI) or a CSV
 * from a file, mapped onto the default scene's species, then walked as a
 * renderer and a game would. An .svi is trusted only once its checksum
 * holds, so the input's checksum (and scene fingerprint) are made to
 * match: mutations reach the checks behind them. */
#include "fuzz.h"
#include "vegetation/vegetation.h"

#include <stdlib.h>
#include <string.h>

static const veg_store_species _species[] = {
    {"pine", 0.7f, 1.3f}, {"broadleaf", 0.7f, 1.3f}, {"shrub", 0.6f, 1.4f}, {"grass", 0.5f, 1.5f}, {"birch", 0.8f, 1.2f}};
enum { NSPECIES = sizeof _species / sizeof _species[0] };

static void _walk(const veg_store *s)
{
    size_t n = veg_store_count(s);
    volatile float sink = 0.0f;
    for (size_t k = 0; k < n; k++) {
        veg_instance v;
        veg_store_get(s, k, &v);
        if (v.species < 0 || v.species >= NSPECIES) abort();
        sink += v.pos[1] + v.scale;
    }
    size_t found = veg_store_query_box(s, -1e9f, -1e9f, 1e9f, 1e9f, NULL, 0);
    if (found != n) abort();
    (void)veg_store_nearest(s, 100.0f, 100.0f, 50.0f, -1);
    (void)sink;
}

#ifdef FUZZ_SVI
static uint64_t _fnv(const unsigned char *p, size_t n)
{
    uint64_t h = 1469598103934665603ull;
    for (size_t k = 0; k < n; k++) h = (h ^ p[k]) * 1099511628211ull;
    return h;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    unsigned char *b = malloc(size ? size : 1);
    if (!b) return 0;
    memcpy(b, data, size);
    /* The fingerprint at byte 44 is taken as the scene's; the last 8 bytes
     * become the FNV-1a of the rest. */
    uint64_t fp = 0;
    for (int k = 7; size >= 52 && k >= 0; k--) fp = fp << 8 | b[44 + k];
    if (size >= 16) {
        uint64_t sum = _fnv(b, size - 8);
        for (int k = 0; k < 8; k++) b[size - 8 + (size_t)k] = (unsigned char)(sum >> (8 * k));
    }
    veg_store *s = NULL;
    sy_error err = {0};
    sy_status st = veg_store_read_svi_memory(b, size, "fuzz.svi", fp, _species, NSPECIES, &s, &err);
    fuzz_check_error(st, &err);
    if (!st) _walk(s);
    veg_store_destroy(s);
    free(b);
    return 0;
}
#else
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file("plants.csv", data, size);
    if (!path) return 0;
    veg_store *s = NULL;
    sy_error err = {0};
    sy_status st = veg_store_read_csv(path, 2048.0f, 2048.0f, 32.0f, _species, NSPECIES, &s, &err);
    fuzz_check_error(st, &err);
    if (!st) _walk(s);
    veg_store_destroy(s);
    return 0;
}
#endif
