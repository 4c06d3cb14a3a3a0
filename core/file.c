#include "core/core.h"

#include <errno.h>
#include <fcntl.h>
#include <locale.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

sy_status sy_file_read(const char *path, void **data, size_t *size, sy_error *err)
{
    *data = NULL;
    *size = 0;
    FILE *fp = fopen(path, "rb");
    if (!fp) return sy_fail(err, SY_ERR_INPUT, "%s: cannot open: %s", path, strerror(errno));
    struct stat st;
    if (fstat(fileno(fp), &st) != 0 || !S_ISREG(st.st_mode)) {
        fclose(fp);
        return sy_fail(err, SY_ERR_INPUT, "%s: not a regular file", path);
    }
    size_t n = (size_t)st.st_size;
    char *buf = sy_malloc(n + 1);
    if (!buf) {
        fclose(fp);
        return sy_fail(err, SY_ERR_RUNTIME, "%s: out of memory reading %zu bytes", path, n);
    }
    size_t got = fread(buf, 1, n, fp);
    int bad = ferror(fp);
    fclose(fp);
    if (bad || got != n) {
        sy_free(buf);
        return sy_fail(err, SY_ERR_INPUT, "%s: read error", path);
    }
    buf[n] = '\0';
    *data = buf;
    *size = n;
    return SY_OK;
}

/* The temporaries being written, so that an interrupted program can take
 * them away: lock-free slots a signal handler may read. One list per
 * process, as signals are; a temporary that finds every slot taken is
 * written as usual, only not removed on a signal. */
#define _LIVE_SLOTS 64
static _Atomic(char *) _live[_LIVE_SLOTS];
static atomic_uint _tmp_serial;

static void _live_add(char *p)
{
    for (int k = 0; k < _LIVE_SLOTS; k++) {
        char *none = NULL;
        if (atomic_compare_exchange_strong(&_live[k], &none, p)) return;
    }
}

static void _live_drop(char *p)
{
    for (int k = 0; p && k < _LIVE_SLOTS; k++) {
        char *mine = p;
        if (atomic_compare_exchange_strong(&_live[k], &mine, NULL)) return;
    }
}

void sy_atomic_remove_temporaries(void)
{
    for (int k = 0; k < _LIVE_SLOTS; k++) {
        char *p = atomic_exchange(&_live[k], NULL);
        if (p) unlink(p);
    }
}

sy_status sy_atomic_open(sy_atomic_file *af, const char *path, sy_error *err)
{
    af->fp = NULL;
    af->tmp_path = NULL;
    af->path = NULL;
    struct stat st;
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode))
        return sy_fail(err, SY_ERR_INPUT, "%s: is a directory, not a file name", path);
    af->path = sy_strdup(path);
    size_t n = strlen(path) + 40;
    af->tmp_path = sy_malloc(n);
    if (!af->path || !af->tmp_path) {
        sy_atomic_abort(af);
        return sy_fail(err, SY_ERR_RUNTIME, "%s: out of memory", path);
    }
    /* A fresh name beside the target, created exclusively with the usual
     * permissions (the process's umask applies as for any new file). */
    int fd = -1;
    for (int attempt = 0; attempt < 64 && fd < 0; attempt++) {
        snprintf(af->tmp_path, n, "%s.tmp.%ld.%u", path, (long)getpid(), atomic_fetch_add(&_tmp_serial, 1));
        fd = open(af->tmp_path, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd < 0 && errno != EEXIST) break;
    }
    if (fd < 0) {
        int e = errno;
        sy_free(af->tmp_path);
        af->tmp_path = NULL;
        sy_atomic_abort(af);
        return sy_fail(err, SY_ERR_INPUT, "%s: cannot create: %s", path, strerror(e));
    }
    _live_add(af->tmp_path);
    af->fp = fdopen(fd, "wb");
    if (!af->fp) {
        close(fd);
        sy_atomic_abort(af);
        return sy_fail(err, SY_ERR_RUNTIME, "%s: cannot open for writing", path);
    }
    return SY_OK;
}

void sy_atomic_abort(sy_atomic_file *af)
{
    if (af->fp) fclose(af->fp);
    if (af->tmp_path) remove(af->tmp_path);
    _live_drop(af->tmp_path);
    sy_free(af->tmp_path);
    sy_free(af->path);
    af->fp = NULL;
    af->tmp_path = NULL;
    af->path = NULL;
}

sy_status sy_atomic_commit(sy_atomic_file *af, sy_error *err)
{
    int bad = ferror(af->fp) != 0;
    bad |= fflush(af->fp) != 0;
    bad |= fsync(fileno(af->fp)) != 0 && errno != EINVAL;
    bad |= fclose(af->fp) != 0;
    af->fp = NULL;
    if (bad) {
        int e = errno;
        sy_fail(err, SY_ERR_RUNTIME, "%s: write failed: %s", af->path, strerror(e));
        sy_atomic_abort(af);
        return SY_ERR_RUNTIME;
    }
    if (rename(af->tmp_path, af->path) != 0) {
        int e = errno;
        sy_fail(err, SY_ERR_RUNTIME, "%s: cannot rename into place: %s", af->path, strerror(e));
        sy_atomic_abort(af);
        return SY_ERR_RUNTIME;
    }
    _live_drop(af->tmp_path);
    sy_free(af->tmp_path);
    sy_free(af->path);
    af->tmp_path = NULL;
    af->path = NULL;
    return SY_OK;
}

sy_status sy_file_write_atomic(const char *path, const void *data, size_t size, sy_error *err)
{
    sy_atomic_file af;
    sy_status st = sy_atomic_open(&af, path, err);
    if (st) return st;
    if (size && fwrite(data, 1, size, af.fp) != size) {
        sy_fail(err, SY_ERR_RUNTIME, "%s: write failed", path);
        sy_atomic_abort(&af);
        return SY_ERR_RUNTIME;
    }
    return sy_atomic_commit(&af, err);
}

const char *sy_path_ext(const char *path, char *buf, size_t bufsize)
{
    const char *slash = strrchr(path, '/');
    const char *base = slash ? slash + 1 : path;
    const char *dot = strrchr(base, '.');
    size_t i = 0;
    if (dot && dot != base) {
        for (const char *c = dot + 1; *c && i + 1 < bufsize; c++)
            buf[i++] = (char)sy_ascii_tolower((unsigned char)*c);
    }
    if (bufsize) buf[i] = '\0';
    return buf;
}

char *sy_path_join_dir(const char *path_in_dir, const char *rel)
{
    const char *slash = strrchr(path_in_dir, '/');
    if (rel[0] == '/' || !slash) return sy_strdup(rel);
    size_t dir = (size_t)(slash - path_in_dir) + 1;
    size_t n = dir + strlen(rel) + 1;
    char *out = sy_malloc(n);
    if (!out) return NULL;
    memcpy(out, path_in_dir, dir);
    memcpy(out + dir, rel, strlen(rel) + 1);
    return out;
}

char *sy_path_join(const char *dir, const char *name)
{
    if (!dir[0] || strcmp(dir, ".") == 0) return sy_strdup(name);
    size_t a = strlen(dir), b = strlen(name);
    char *out = sy_malloc(a + b + 2);
    if (!out) return NULL;
    memcpy(out, dir, a);
    out[a] = '/';
    memcpy(out + a + 1, name, b + 1);
    return out;
}

/* ---- text whatever the locale ------------------------------------------------ */

/* One "C" locale for the process, made at first use. Two threads that both
 * make one keep the first; should none be had (newlocale may run out of
 * memory), a call goes on in its thread's locale and the next one tries
 * again. */
static _Atomic(locale_t) _c_locale;

static locale_t _c_locale_get(void)
{
    locale_t c = atomic_load(&_c_locale);
    if (c) return c;
    c = newlocale(LC_ALL_MASK, "C", (locale_t)0);
    if (!c) return (locale_t)0;
    locale_t none = (locale_t)0;
    if (!atomic_compare_exchange_strong(&_c_locale, &none, c)) {
        freelocale(c);
        c = none;
    }
    return c;
}

/* Switches the calling thread to the "C" locale; returns what to give
 * _c_end to put back the thread's own (the global one included). */
static locale_t _c_begin(void)
{
    locale_t c = _c_locale_get();
    return c ? uselocale(c) : (locale_t)0;
}

static void _c_end(locale_t old)
{
    if (!old) return;
    int e = errno;
    uselocale(old);
    errno = e;
}

double sy_strtod(const char *s, char **end)
{
    locale_t old = _c_begin();
    double v = strtod(s, end);
    _c_end(old);
    return v;
}

int sy_vsnprintf(char *buf, size_t size, const char *fmt, va_list ap)
{
    locale_t old = _c_begin();
    int n = vsnprintf(buf, size, fmt, ap);
    _c_end(old);
    return n;
}

int sy_snprintf(char *buf, size_t size, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = sy_vsnprintf(buf, size, fmt, ap);
    va_end(ap);
    return n;
}

int sy_fprintf(FILE *fp, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    locale_t old = _c_begin();
    int n = vfprintf(fp, fmt, ap);
    _c_end(old);
    va_end(ap);
    return n;
}

int sy_ascii_isalnum(int c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }

int sy_ascii_tolower(int c) { return c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c; }

sy_status sy_make_dirs(const char *path, sy_error *err)
{
    if (!path[0]) return sy_fail(err, SY_ERR_INPUT, "an empty directory name");
    char *p = sy_strdup(path);
    if (!p) return sy_fail(err, SY_ERR_RUNTIME, "out of memory");
    sy_status st = SY_OK;
    /* Each parent in turn, then the whole path. */
    for (char *c = p + 1;; c++) {
        if (*c != '/' && *c != '\0') continue;
        char keep = *c;
        *c = '\0';
        struct stat sb;
        if (mkdir(p, 0755) != 0 && errno != EEXIST) {
            st = sy_fail(err, SY_ERR_RUNTIME, "%s: cannot make the directory (%s)", p, strerror(errno));
        } else if (stat(p, &sb) != 0 || !S_ISDIR(sb.st_mode)) {
            st = sy_fail(err, SY_ERR_RUNTIME, "%s: exists and is not a directory", p);
        }
        *c = keep;
        if (st || keep == '\0') break;
    }
    sy_free(p);
    return st;
}
