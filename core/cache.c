#include "core/core.h"

#include <dirent.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/stat.h>

/* One file per entry, in the byte order of the machine that wrote it (a
 * foreign one fails the checksum and is made again):
 *
 *   "SYLVACCH" | u32 version | u32 0 | u64 payload bytes | u64 key
 *   | payload | u64 sy_hash_bytes(SY_FNV_START, everything before) */

#define _MAGIC "SYLVACCH"
#define _VERSION 1u

static uint64_t _limit = SY_CACHE_LIMIT_DEFAULT; /* sy_cache_set_limit */
static size_t _trim(const char *dir, uint64_t max_bytes, const char *keep);

static char *_cache_path(const char *dir, const char *kind, uint64_t key)
{
    char name[96];
    snprintf(name, sizeof name, "%.40s-%016" PRIx64 ".bin", kind, key);
    return sy_path_join(dir, name);
}

/* NULL when `data` is the entry of `payload` bytes (SIZE_MAX: any), else
 * what is wrong with it. */
static const char *_cache_check(const unsigned char *data, size_t size, uint64_t key, size_t payload)
{
    uint32_t head[2];
    uint64_t bytes, k, sum;
    if (size < SY_CACHE_HEADER + 8u || memcmp(data, _MAGIC, 8) != 0) return "not a cache file";
    memcpy(head, data + 8, sizeof head);
    memcpy(&bytes, data + 16, sizeof bytes);
    memcpy(&k, data + 24, sizeof k);
    if (head[0] != _VERSION) return "another version";
    if (payload == SIZE_MAX && bytes == size - SY_CACHE_HEADER - 8u) payload = (size_t)bytes;
    if (size != SY_CACHE_HEADER + payload + 8u || bytes != payload) return "truncated or of another size";
    memcpy(&sum, data + size - 8, sizeof sum);
    if (sy_hash_bytes(SY_FNV_START, data, size - 8) != sum) return "damaged (checksum mismatch)";
    if (k != key) return "made from other inputs";
    return NULL;
}

static int _cache_read(const char *dir, const char *kind, uint64_t key, size_t size, void **data, size_t *got)
{
    *data = NULL;
    if (!dir || !dir[0]) return 0;
    char *path = _cache_path(dir, kind, key);
    if (!path) return 0;
    FILE *probe = fopen(path, "rb");
    int hit = 0;
    if (probe) {
        fclose(probe);
        void *file = NULL;
        size_t n = 0;
        sy_error e = {0};
        if (sy_file_read(path, &file, &n, &e) == SY_OK) {
            const char *why = _cache_check(file, n, key, size);
            if (!why) {
                /* Used now: the trim keeps what was used last. */
                utimensat(AT_FDCWD, path, NULL, 0);
                /* The payload to the front of the file's own buffer. */
                size = n - SY_CACHE_HEADER - 8u;
                memmove(file, (unsigned char *)file + SY_CACHE_HEADER, size);
                *data = file;
                file = NULL;
                hit = 1;
                if (got) *got = size;
            } else {
                sy_log(SY_LOG_WARN, "%s: %s; made again", path, why);
            }
        } else {
            sy_log(SY_LOG_WARN, "%s; made again", e.msg);
        }
        sy_free(file);
    }
    sy_free(path);
    return hit;
}

int sy_cache_read(const char *dir, const char *kind, uint64_t key, size_t size, void **data)
{
    return _cache_read(dir, kind, key, size, data, NULL);
}

int sy_cache_read_any(const char *dir, const char *kind, uint64_t key, void **data, size_t *size)
{
    *size = 0;
    return _cache_read(dir, kind, key, SIZE_MAX, data, size);
}

int sy_cache_read_unit(const char *dir, const char *kind, uint64_t key, size_t n, float *out)
{
    float *kept = NULL;
    if (!sy_cache_read(dir, kind, key, n * sizeof(float), (void **)&kept)) return 0;
    size_t k = 0;
    while (k < n && kept[k] >= 0.0f && kept[k] <= 1.0f) k++;
    if (k == n) memcpy(out, kept, n * sizeof *out);
    else sy_log(SY_LOG_WARN, "%s cache entry %016" PRIx64 " holds values outside 0..1; made again", kind, key);
    sy_free(kept);
    return k == n;
}

void sy_cache_write(const char *dir, const char *kind, uint64_t key, const void *data, size_t size)
{
    if (!dir || !dir[0]) return;
    sy_error err = {0};
    char *path = _cache_path(dir, kind, key);
    size_t total = SY_CACHE_HEADER + size + 8u;
    unsigned char *buf = path && total > size ? sy_malloc(total) : NULL;
    if (!buf) {
        sy_log(SY_LOG_WARN, "%s cache: out of memory; not kept", kind);
        sy_free(path);
        return;
    }
    uint32_t head[2] = {_VERSION, 0u};
    uint64_t bytes = size;
    memcpy(buf, _MAGIC, 8);
    memcpy(buf + 8, head, sizeof head);
    memcpy(buf + 16, &bytes, sizeof bytes);
    memcpy(buf + 24, &key, sizeof key);
    if (size) memcpy(buf + SY_CACHE_HEADER, data, size);
    uint64_t sum = sy_hash_bytes(SY_FNV_START, buf, total - 8u);
    memcpy(buf + total - 8u, &sum, sizeof sum);
    if (sy_make_dirs(dir, &err) || sy_file_write_atomic(path, buf, total, &err))
        sy_log(SY_LOG_WARN, "%s cache: %s; it is made again next time", kind, err.msg);
    else if (_limit)
        _trim(dir, _limit, path);
    sy_free(buf);
    sy_free(path);
}

void sy_cache_set_limit(uint64_t max_bytes) { _limit = max_bytes; }

/* KIND-KEY.bin with KEY 16 hex digits, as _cache_path names entries. */
static int _is_entry(const char *name)
{
    size_t n = strlen(name);
    if (n < 22 || strcmp(name + n - 4, ".bin") != 0 || name[n - 21] != '-') return 0;
    for (size_t k = n - 20; k < n - 4; k++)
        if (!((name[k] >= '0' && name[k] <= '9') || (name[k] >= 'a' && name[k] <= 'f'))) return 0;
    return 1;
}

typedef struct {
    char *path;
    uint64_t bytes;
    struct timespec used;
} _entry;

/* Newest first; ties by name, so the order is the same on every run. */
static int _newer_first(const void *a, const void *b)
{
    const _entry *x = a, *y = b;
    if (x->used.tv_sec != y->used.tv_sec) return x->used.tv_sec > y->used.tv_sec ? -1 : 1;
    if (x->used.tv_nsec != y->used.tv_nsec) return x->used.tv_nsec > y->used.tv_nsec ? -1 : 1;
    return strcmp(x->path, y->path);
}

/* Removes the entries used longest ago until the rest fit in max_bytes,
 * always keeping `keep` (a path as sy_path_join(dir, name) spells it) or,
 * when that is NULL, the newest entry. */
static size_t _trim(const char *dir, uint64_t max_bytes, const char *keep)
{
    if (!dir || !dir[0] || !max_bytes) return 0;
    DIR *d = opendir(dir);
    if (!d) return 0;
    _entry *e = NULL;
    size_t n = 0, cap = 0, removed = 0;
    int nomem = 0;
    for (struct dirent *de; (de = readdir(d)) != NULL;) {
        if (!_is_entry(de->d_name)) continue;
        char *path = sy_path_join(dir, de->d_name);
        struct stat st;
        int ok = path && stat(path, &st) == 0 && S_ISREG(st.st_mode);
        if (!path || (ok && !sy_grow((void **)&e, &cap, n + 1, sizeof *e))) ok = 0, nomem = 1;
        if (ok) e[n++] = (_entry){path, (uint64_t)st.st_size, st.st_mtim};
        else sy_free(path);
    }
    closedir(d);
    /* Without the whole list the oldest are not known: remove nothing. */
    if (nomem) {
        sy_log(SY_LOG_WARN, "cache %s: out of memory listing it; not trimmed", dir);
        for (size_t k = 0; k < n; k++) sy_free(e[k].path);
        sy_free(e);
        return 0;
    }
    if (n > 1) qsort(e, n, sizeof *e, _newer_first);
    size_t keep_at = keep ? SIZE_MAX : 0;
    for (size_t k = 0; keep && k < n; k++)
        if (strcmp(e[k].path, keep) == 0) keep_at = k;
    uint64_t kept = keep_at < n ? e[keep_at].bytes : 0;
    for (size_t k = 0; k < n; k++) {
        if (k != keep_at) {
            kept += e[k].bytes;
            /* One another run removed first, or a read-only folder's, stays
             * as it is. */
            if (kept > max_bytes && remove(e[k].path) == 0) removed++;
        }
        sy_free(e[k].path);
    }
    sy_free(e);
    return removed;
}

size_t sy_cache_trim(const char *dir, uint64_t max_bytes) { return _trim(dir, max_bytes, NULL); }
