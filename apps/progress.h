/* Progress of a long loop in the sylva program, told every few seconds:
 * what is done of how much, the percent, the time so far and a guess at
 * the time left. Plain logic: the caller passes the clock and prints the
 * line, so tests can drive it without waiting. */
#ifndef SYLVA_APPS_PROGRESS_H
#define SYLVA_APPS_PROGRESS_H

#include <stdint.h>
#include <stdio.h>

#define CLI_PROGRESS_EVERY_S 5.0

typedef struct cli_progress {
    const char *what, *unit; /* "wind", "ticks" */
    double start, next;      /* seconds on the caller's clock */
} cli_progress;

static inline void cli_progress_begin(cli_progress *p, const char *what, const char *unit, double now)
{
    p->what = what;
    p->unit = unit;
    p->start = now;
    p->next = now + 1.0;
}

/* Whether a line is due at `now` with `done` of `total` finished; when it
 * is, the line is in buf. A run that will soon be over stays quiet: the
 * first line comes after a second once the rest looks like seconds more,
 * or after CLI_PROGRESS_EVERY_S in any case, then every CLI_PROGRESS_EVERY_S. */
static inline int cli_progress_due(cli_progress *p, uint64_t done, uint64_t total, double now, char *buf,
                                   size_t size)
{
    if (now < p->next || done >= total) return 0;
    double elapsed = now - p->start, left = done ? elapsed * (double)(total - done) / (double)done : 1e30;
    if (elapsed < CLI_PROGRESS_EVERY_S && left < CLI_PROGRESS_EVERY_S - 1.0) {
        p->next = now + 1.0;
        return 0;
    }
    p->next = now + CLI_PROGRESS_EVERY_S;
    int n = snprintf(buf, size, "%s: %llu/%llu %s (%.1f%%), %.1f s", p->what, (unsigned long long)done,
                     (unsigned long long)total, p->unit, 100.0 * (double)done / (double)total, elapsed);
    if (done && n > 0 && (size_t)n < size) snprintf(buf + n, size - (size_t)n, ", about %.0f s left", left);
    return 1;
}

#endif
