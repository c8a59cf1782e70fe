#include "rt_error.h"
#include <stdio.h>
#include <string.h>

static _Thread_local char g_message[1024];
static _Thread_local rt_status g_status;
static rt_error_fn g_fn;
static void *g_user;
static int g_quiet;

void rt_set_error_callback(rt_error_fn fn, void *user)
{
    g_fn = fn;
    g_user = user;
}

const char *rt_last_error(void) { return g_message; }
rt_status rt_last_status(void) { return g_status; }

void rt_clear_error(void)
{
    g_message[0] = '\0';
    g_status = RT_OK;
}

rt_status rt_fail(rt_status status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(g_message, sizeof g_message, fmt, ap);
    va_end(ap);
    /* one line: a message with a newline inside would break the one-line contract */
    for (char *p = g_message; *p; ++p)
        if (*p == '\n' || *p == '\r')
            *p = ' ';
    g_status = status;
    if (g_fn)
        g_fn(g_user, status, g_message);
    return status;
}

void rt_set_quiet(int quiet) { g_quiet = quiet; }
int rt_is_quiet(void) { return g_quiet; }

void rt_warn(const char *fmt, ...)
{
    if (g_quiet)
        return;
    va_list ap;
    va_start(ap, fmt);
    fputs("ropetrace: warning: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}
