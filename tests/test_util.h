/* Helpers shared by test runners: a scratch folder and small file writers. */
#ifndef SYLVA_TEST_UTIL_H
#define SYLVA_TEST_UTIL_H

#include "core/core.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char test_dir_path[256];

/* Removes a folder and everything in it. */
static void test_remove_tree(const char *path)
{
    DIR *d = opendir(path);
    if (!d) {
        remove(path);
        return;
    }
    struct dirent *e;
    char p[1024];
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0) {
            snprintf(p, sizeof p, "%s/%s", path, e->d_name);
            test_remove_tree(p);
        }
    closedir(d);
    rmdir(path);
}

/* A fresh folder per runner, removed with everything in it at exit. */
static void test_dir_cleanup(void) { test_remove_tree(test_dir_path); }

static inline const char *test_dir(void)
{
    if (!test_dir_path[0]) {
        const char *tmp = getenv("TMPDIR");
        snprintf(test_dir_path, sizeof test_dir_path, "%s/sylva-test-XXXXXX", tmp && tmp[0] ? tmp : "/tmp");
        if (!mkdtemp(test_dir_path)) {
            perror("mkdtemp");
            exit(1);
        }
        atexit(test_dir_cleanup);
    }
    return test_dir_path;
}

static inline const char *test_path(const char *name)
{
    static char buf[4][512];
    static int next;
    char *p = buf[next++ & 3];
    snprintf(p, 512, "%s/%s", test_dir(), name);
    return p;
}

static inline int test_write(const char *path, const void *data, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f) return 0;
    size_t w = fwrite(data, 1, n, f);
    fclose(f);
    return w == n;
}

static inline int test_exists(const char *path) { return access(path, F_OK) == 0; }

/* Number of entries in the scratch folder (to spot leftover temp files). */
static inline int test_dir_count(void)
{
    DIR *d = opendir(test_dir());
    int n = 0;
    struct dirent *e;
    while (d && (e = readdir(d)))
        if (e->d_name[0] != '.') n++;
    if (d) closedir(d);
    return n;
}

#endif
