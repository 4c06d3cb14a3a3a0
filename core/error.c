#include "core/core.h"

#include <stdio.h>
#include <string.h>

sy_status sy_failv(sy_error *err, sy_status st, const char *fmt, va_list ap)
{
    if (!err || err->status != SY_OK) return st;
    err->status = st;
    err->key[0] = '\0';
    /* Numbers as the files spell them: a range a message names is one the
     * user can type back, whatever the program's locale. */
    sy_vsnprintf(err->msg, sizeof err->msg, fmt, ap);
    /* Keep the promise of one line even when a message quotes user text. */
    for (char *c = err->msg; *c; c++)
        if (*c == '\n' || *c == '\r') *c = ' ';
    return st;
}

sy_status sy_fail(sy_error *err, sy_status st, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    sy_failv(err, st, fmt, ap);
    va_end(ap);
    return st;
}

sy_status sy_fail_key(sy_error *err, sy_status st, const char *section, const char *name, const char *fmt, ...)
{
    if (!err || err->status != SY_OK) return st;
    char rest[sizeof err->msg];
    va_list ap;
    va_start(ap, fmt);
    sy_vsnprintf(rest, sizeof rest, fmt, ap);
    va_end(ap);
    sy_fail(err, st, "%s.%s%s", section, name, rest);
    snprintf(err->key, sizeof err->key, "%s.%s", section, name);
    return st;
}

void sy_error_clear(sy_error *err)
{
    if (!err) return;
    err->status = SY_OK;
    err->msg[0] = '\0';
    err->key[0] = '\0';
}
