/* rt_error.h - how every module reports a problem.
 *
 * A failing call returns an error value and records a one-line message (the file or object it
 * concerns and what is wrong). The message goes to the error callback if one is set, and can be
 * read back with rt_last_error() on the same thread (Embree's model: no check after every call). */
#ifndef RT_ERROR_H
#define RT_ERROR_H
#include <stdarg.h>

typedef enum rt_status {
    RT_OK = 0,
    RT_ERR_RUNTIME = 1, /* the machine failed us: out of memory, I/O, GL: exit code 1 */
    RT_ERR_INPUT = 2    /* the user's input is bad or unsupported: exit code 2 */
} rt_status;

typedef void (*rt_error_fn)(void *user, rt_status status, const char *message);

void rt_set_error_callback(rt_error_fn fn, void *user);
/* The message of the last error on this thread ("" if none) and its status. */
const char *rt_last_error(void);
rt_status rt_last_status(void);
void rt_clear_error(void);

/* Record an error and return its status, so callers can write: return rt_fail(RT_ERR_INPUT, ...) */
rt_status rt_fail(rt_status status, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Warnings go to stderr as "ropetrace: warning: ..." unless silenced (--quiet). */
void rt_warn(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
void rt_set_quiet(int quiet);
int rt_is_quiet(void);

#endif
