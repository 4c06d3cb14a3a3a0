#include "core/core.h"

#include <stdio.h>

static struct {
    sy_log_fn fn;
    void *user;
    sy_log_level min_level;
} _sy_log = {NULL, NULL, SY_LOG_INFO};

void sy_log_set_callback(sy_log_fn fn, void *user)
{
    _sy_log.fn = fn;
    _sy_log.user = user;
}

void sy_log_set_level(sy_log_level min_level) { _sy_log.min_level = min_level; }

void sy_log(sy_log_level level, const char *fmt, ...)
{
    if (level < _sy_log.min_level) return;
    char msg[1024];
    va_list ap;
    va_start(ap, fmt);
    sy_vsnprintf(msg, sizeof msg, fmt, ap); /* numbers as in errors and files */
    va_end(ap);
    if (_sy_log.fn) {
        _sy_log.fn(level, msg, _sy_log.user);
        return;
    }
    /* Progress goes to stdout; stderr carries only what went wrong, so a
     * failure is exactly one line there. */
    static const char *names[] = {"debug: ", "", "warning: ", "error: "};
    fprintf(level >= SY_LOG_WARN ? stderr : stdout, "sylva: %s%s\n", names[level], msg);
    if (level < SY_LOG_WARN) fflush(stdout);
}
