/* Runs a fuzz target once on each file named, or on each file of each
 * folder named (in name order), without libFuzzer: the corpus as a test.
 * Fails when it finds nothing to run. */
#include "fuzz.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static int _run(const char *path)
{
    void *data = NULL;
    size_t size = 0;
    sy_error err = {0};
    if (sy_file_read(path, &data, &size, &err)) {
        fprintf(stderr, "replay: %s\n", err.msg);
        exit(1);
    }
    /* An exact copy, so that a read past the end is seen. */
    void *exact = malloc(size ? size : 1);
    if (!exact) return 0;
    memcpy(exact, data, size);
    sy_free(data);
    printf("%s (%zu bytes)\n", path, size);
    fflush(stdout);
    LLVMFuzzerTestOneInput(exact, size);
    free(exact);
    return 1;
}

static int _by_name(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

int main(int argc, char **argv)
{
    sy_log_set_level(SY_LOG_ERROR);
    fuzz_verbose = 1;
    int done = 0;
    for (int a = 1; a < argc; a++) {
        struct stat st;
        if (stat(argv[a], &st) != 0) {
            perror(argv[a]);
            return 1;
        }
        if (!S_ISDIR(st.st_mode)) {
            done += _run(argv[a]);
            continue;
        }
        DIR *d = opendir(argv[a]);
        if (!d) {
            perror(argv[a]);
            return 1;
        }
        char **names = NULL;
        size_t n = 0, cap = 0;
        for (struct dirent *e; (e = readdir(d));) {
            if (e->d_name[0] == '.') continue;
            if (!sy_grow((void **)&names, &cap, n + 1, sizeof *names)) return 1;
            size_t len = strlen(argv[a]) + strlen(e->d_name) + 2;
            names[n] = sy_malloc(len);
            if (!names[n]) return 1;
            snprintf(names[n++], len, "%s/%s", argv[a], e->d_name);
        }
        closedir(d);
        qsort(names, n, sizeof *names, _by_name);
        for (size_t k = 0; k < n; k++) {
            done += _run(names[k]);
            sy_free(names[k]);
        }
        sy_free(names);
    }
    printf("replay: %d inputs ran\n", done);
    return done > 0 ? 0 : 1;
}
