#include "core/core.h"

#include <stdlib.h>
#include <string.h>

static void *_sy_libc_alloc(size_t size, void *user) { (void)user; return malloc(size); }
static void *_sy_libc_realloc(void *p, size_t size, void *user) { (void)user; return realloc(p, size); }
static void _sy_libc_free(void *p, void *user) { (void)user; free(p); }

static sy_allocator _sy_alloc = {_sy_libc_alloc, _sy_libc_realloc, _sy_libc_free, NULL};

void sy_set_allocator(const sy_allocator *a)
{
    if (a && a->alloc && a->realloc && a->free) {
        _sy_alloc = *a;
    } else {
        _sy_alloc = (sy_allocator){_sy_libc_alloc, _sy_libc_realloc, _sy_libc_free, NULL};
    }
}

void *sy_malloc(size_t size) { return _sy_alloc.alloc(size ? size : 1, _sy_alloc.user); }

int sy_size_mul(size_t n, size_t size, size_t *out)
{
    if (size && n > SIZE_MAX / size) return 0;
    *out = n * size;
    return 1;
}

int sy_grow(void **p, size_t *cap, size_t need, size_t elem)
{
    if (need <= *cap) return 1;
    size_t c = *cap ? *cap : 64, bytes;
    while (c < need) {
        if (c > SIZE_MAX / 2) return 0;
        c *= 2;
    }
    if (!sy_size_mul(c, elem, &bytes)) return 0;
    void *q = sy_realloc(*p, bytes);
    if (!q) return 0;
    *p = q;
    *cap = c;
    return 1;
}

void *sy_calloc(size_t n, size_t size)
{
    size_t total;
    if (!sy_size_mul(n, size, &total)) return NULL;
    void *p = sy_malloc(total);
    if (p) memset(p, 0, total);
    return p;
}

void *sy_realloc(void *ptr, size_t size)
{
    return _sy_alloc.realloc(ptr, size ? size : 1, _sy_alloc.user);
}

void sy_free(void *ptr)
{
    if (ptr) _sy_alloc.free(ptr, _sy_alloc.user);
}

char *sy_strdup(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = sy_malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}
