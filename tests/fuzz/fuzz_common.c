#include "fuzz.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

enum { MAX_FILES = 8 };
static char _dir[256];
static char _names[MAX_FILES][64];
static int _nnames;

/* The path of `name` in the scratch folder. */
static void _path(char out[512], const char *name)
{
    if (snprintf(out, 512, "%s/%s", _dir, name) >= 512) abort();
}

static void _clean(void)
{
    char path[512];
    for (int k = 0; k < _nnames; k++) {
        _path(path, _names[k]);
        remove(path);
    }
    if (_dir[0]) rmdir(_dir);
}

const char *fuzz_file(const char *name, const void *data, size_t size)
{
    static char path[MAX_FILES][512];
    if (!_dir[0]) {
        const char *tmp = getenv("TMPDIR");
        snprintf(_dir, sizeof _dir, "%s/sylva-fuzz-XXXXXX", tmp && tmp[0] ? tmp : "/tmp");
        if (!mkdtemp(_dir)) {
            perror(_dir);
            abort();
        }
        atexit(_clean);
    }
    int slot = 0;
    while (slot < _nnames && strcmp(_names[slot], name) != 0) slot++;
    if (slot == _nnames) {
        if (_nnames == MAX_FILES || strlen(name) >= sizeof _names[0]) abort();
        snprintf(_names[_nnames++], sizeof _names[0], "%s", name);
    }
    _path(path[slot], name);
    FILE *f = fopen(path[slot], "wb");
    if (!f) return NULL;
    int ok = fwrite(data, 1, size, f) == size;
    ok = fclose(f) == 0 && ok;
    return ok ? path[slot] : NULL;
}

void fuzz_split(const uint8_t *data, size_t size, size_t *main_size, const uint8_t **side, size_t *side_size)
{
    static const char mark[] = "\n#--side\n";
    const size_t n = sizeof mark - 1;
    *main_size = size, *side = data + size, *side_size = 0;
    for (size_t k = 0; k + n <= size; k++)
        if (memcmp(data + k, mark, n) == 0) {
            *main_size = k + 1;
            *side = data + k + n, *side_size = size - k - n;
            return;
        }
}

int fuzz_verbose;

void fuzz_check_error(sy_status st, const sy_error *err)
{
    if (fuzz_verbose) printf("  %s%s\n", st == SY_OK ? "ok" : "error: ", st == SY_OK ? "" : err->msg);
    if (st == SY_OK) return;
    const char *why = NULL;
    if (st != SY_ERR_INPUT && st != SY_ERR_RUNTIME) why = "a status that is neither input nor runtime";
    else if (err->status != st) why = "a status other than the one returned";
    else if (!err->msg[0]) why = "no message";
    else if (strchr(err->msg, '\n')) why = "a message of more than one line";
    if (!why) return;
    fprintf(stderr, "fuzz: a failure with %s: status %d, '%s'\n", why, (int)st, err->msg);
    abort();
}
