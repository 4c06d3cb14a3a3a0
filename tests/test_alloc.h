/* A counting allocator for tests that bound memory: it keeps each block's
 * size in front of it and tracks the bytes live and their peak, from any
 * thread, and refuses to go past a limit (so code that would take
 * gigabytes fails at once instead). Install it with test_alloc_begin()
 * before creating the objects to measure and remove it with
 * test_alloc_end() after destroying them all (a block must be freed by the
 * allocator that made it). */
#ifndef SYLVA_TEST_ALLOC_H
#define SYLVA_TEST_ALLOC_H

#include "core/core.h"

#include <stdalign.h>
#include <stdatomic.h>
#include <stdlib.h>

#define TEST_ALLOC_HEAD ((size_t)alignof(max_align_t) > 16 ? (size_t)alignof(max_align_t) : (size_t)16)

static atomic_size_t test_alloc_live, test_alloc_peak;
static size_t test_alloc_limit = SIZE_MAX;

/* Counts n more bytes live; 0 (and nothing counted) past the limit. */
static int test_alloc_count(size_t n)
{
    size_t now = atomic_fetch_add(&test_alloc_live, n) + n;
    if (now < n || now > test_alloc_limit) {
        atomic_fetch_sub(&test_alloc_live, n);
        return 0;
    }
    size_t peak = atomic_load(&test_alloc_peak);
    while (now > peak && !atomic_compare_exchange_weak(&test_alloc_peak, &peak, now)) {
    }
    return 1;
}

static void *test_alloc_alloc(size_t n, void *user)
{
    (void)user;
    if (n > SIZE_MAX - TEST_ALLOC_HEAD || !test_alloc_count(n)) return NULL;
    unsigned char *p = malloc(n + TEST_ALLOC_HEAD);
    if (!p) {
        atomic_fetch_sub(&test_alloc_live, n);
        return NULL;
    }
    *(size_t *)p = n;
    return p + TEST_ALLOC_HEAD;
}

static void test_alloc_free(void *q, void *user)
{
    (void)user;
    if (!q) return;
    unsigned char *p = (unsigned char *)q - TEST_ALLOC_HEAD;
    atomic_fetch_sub(&test_alloc_live, *(size_t *)p);
    free(p);
}

static void *test_alloc_realloc(void *q, size_t n, void *user)
{
    if (!q) return test_alloc_alloc(n, user);
    if (n > SIZE_MAX - TEST_ALLOC_HEAD) return NULL;
    unsigned char *p = (unsigned char *)q - TEST_ALLOC_HEAD;
    size_t old = *(size_t *)p;
    if (!test_alloc_count(n)) return NULL; /* both blocks, while it copies */
    unsigned char *r = realloc(p, n + TEST_ALLOC_HEAD);
    if (!r) {
        atomic_fetch_sub(&test_alloc_live, n);
        return NULL;
    }
    *(size_t *)r = n;
    atomic_fetch_sub(&test_alloc_live, old);
    return r + TEST_ALLOC_HEAD;
}

/* limit: the most bytes live at once; 0 for no limit. */
static inline void test_alloc_begin(size_t limit)
{
    test_alloc_limit = limit ? limit : SIZE_MAX;
    atomic_store(&test_alloc_live, 0);
    atomic_store(&test_alloc_peak, 0);
    sy_allocator a = {test_alloc_alloc, test_alloc_realloc, test_alloc_free, NULL};
    sy_set_allocator(&a);
}

/* Restores libc; returns the peak of bytes live since test_alloc_begin. */
static inline size_t test_alloc_end(void)
{
    sy_set_allocator(NULL);
    return atomic_load(&test_alloc_peak);
}

#endif
