#include "core/core.h"
#include <string.h>

/* PCG32 (O'Neill, pcg-random.org): 64-bit LCG state, xorshift-rotate output. */

uint64_t sy_fnv1a64(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = data;
    for (size_t k = 0; k < n; k++) h = (h ^ p[k]) * 1099511628211ull;
    return h;
}

uint64_t sy_hash_bytes(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = data;
    uint64_t lane[4] = {h, h ^ 0x9e3779b97f4a7c15ull, h ^ 0xbf58476d1ce4e5b9ull, h ^ 0x94d049bb133111ebull};
    size_t k = 0;
    for (; k + 32 <= n; k += 32)
        for (int l = 0; l < 4; l++) {
            uint64_t w;
            memcpy(&w, p + k + 8 * (size_t)l, 8);
            lane[l] = (lane[l] ^ w) * 0x9e3779b97f4a7c15ull;
            lane[l] ^= lane[l] >> 32;
        }
    uint64_t out = sy_fnv1a64(n, p + k, n - k);
    for (int l = 0; l < 4; l++) out = sy_hash64(out ^ lane[l]);
    return out;
}

uint64_t sy_hash64(uint64_t x)
{
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}

void sy_rng_init(sy_rng *rng, uint64_t seed, uint64_t stream)
{
    rng->state = 0;
    rng->inc = (sy_hash64(stream) << 1u) | 1u;
    sy_rng_u32(rng);
    rng->state += sy_hash64(seed ^ 0x5f3759dfull);
    sy_rng_u32(rng);
}

uint32_t sy_rng_u32(sy_rng *rng)
{
    uint64_t old = rng->state;
    rng->state = old * 6364136223846793005ull + rng->inc;
    uint32_t xorshifted = (uint32_t)(((old >> 18u) ^ old) >> 27u);
    uint32_t rot = (uint32_t)(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((-rot) & 31u));
}

float sy_rng_float(sy_rng *rng) { return (float)(sy_rng_u32(rng) >> 8) * (1.0f / 16777216.0f); }

double sy_rng_double(sy_rng *rng)
{
    uint64_t hi = sy_rng_u32(rng) >> 5, lo = sy_rng_u32(rng) >> 6;
    return (double)(hi * 67108864ull + lo) * (1.0 / 9007199254740992.0);
}

float sy_rng_range(sy_rng *rng, float lo, float hi)
{
    float v = lo + (hi - lo) * sy_rng_float(rng);
    return v < hi ? v : lo; /* rounding can reach hi; keep the range half-open */
}

uint32_t sy_rng_below(sy_rng *rng, uint32_t n)
{
    /* Lemire's multiply-and-reject. */
    uint64_t m = (uint64_t)sy_rng_u32(rng) * n;
    uint32_t low = (uint32_t)m;
    if (low < n) {
        uint32_t threshold = (uint32_t)(-n) % n;
        while (low < threshold) {
            m = (uint64_t)sy_rng_u32(rng) * n;
            low = (uint32_t)m;
        }
    }
    return (uint32_t)(m >> 32);
}
