/* A small test harness: each runner lists its cases in a table; CHECK
 * macros count failures and print file:line; floats compare within a
 * tolerance. Return 77 from a case to mark it skipped. */
#ifndef SYLVA_TEST_H
#define SYLVA_TEST_H

#include <math.h>
#include <stdio.h>
#include <string.h>

static int test_failures;

#define CHECK(cond)                                                                  \
    do {                                                                             \
        if (!(cond)) {                                                               \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
            test_failures++;                                                         \
        }                                                                            \
    } while (0)

#define CHECK_MSG(cond, ...)                                                         \
    do {                                                                             \
        if (!(cond)) {                                                               \
            fprintf(stderr, "%s:%d: check failed: %s: ", __FILE__, __LINE__, #cond); \
            fprintf(stderr, __VA_ARGS__);                                            \
            fputc('\n', stderr);                                                     \
            test_failures++;                                                         \
        }                                                                            \
    } while (0)

#define CHECK_NEAR(a, b, tol)                                                        \
    do {                                                                             \
        double _a = (double)(a), _b = (double)(b), _t = (double)(tol);               \
        if (!(fabs(_a - _b) <= _t)) {                                                \
            fprintf(stderr, "%s:%d: %s = %.9g, %s = %.9g, differ by more than %g\n", \
                    __FILE__, __LINE__, #a, _a, #b, _b, _t);                         \
            test_failures++;                                                         \
        }                                                                            \
    } while (0)

/* Stops the current case (use where going on would crash). */
#define REQUIRE(cond)                                                                \
    do {                                                                             \
        if (!(cond)) {                                                               \
            fprintf(stderr, "%s:%d: required: %s\n", __FILE__, __LINE__, #cond);     \
            test_failures++;                                                         \
            return 0;                                                                \
        }                                                                            \
    } while (0)

typedef int (*test_fn)(void); /* 0 ran, 77 skipped */

typedef struct {
    const char *name;
    test_fn fn;
} test_case;

#define TEST(name) {#name, name}

static int test_run(int argc, char **argv, const test_case *cases, size_t n)
{
    int skipped = 0, ran = 0;
    for (size_t k = 0; k < n; k++) {
        if (argc > 1 && strcmp(argv[1], cases[k].name) != 0) continue;
        int before = test_failures;
        int r = cases[k].fn();
        ran++;
        if (r == 77) {
            skipped++;
            printf("skip %s\n", cases[k].name);
        } else {
            printf("%s %s\n", test_failures == before ? "ok  " : "FAIL", cases[k].name);
        }
    }
    if (ran == 0) {
        fprintf(stderr, "no test case named %s\n", argc > 1 ? argv[1] : "(any)");
        return 1;
    }
    printf("%d cases, %d failed checks, %d skipped\n", ran, test_failures, skipped);
    if (test_failures) return 1;
    return skipped == ran ? 77 : 0;
}

#define TEST_MAIN(...)                                                                  \
    int main(int argc, char **argv)                                                     \
    {                                                                                   \
        static const test_case cases[] = {__VA_ARGS__};                                 \
        return test_run(argc, argv, cases, sizeof cases / sizeof cases[0]);             \
    }

#endif
