/* progress.c - see rt_progress.h. */
#include "rt_progress.h"
#include <stdio.h>
#include <time.h>
#include <unistd.h>

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void rt_progress_begin(rt_progress *p, int enabled)
{
    p->enabled = enabled && isatty(STDERR_FILENO);
    p->shown = 0;
    p->start_s = now_s();
}

void rt_progress_update(rt_progress *p, const char *pass, uint64_t done, uint64_t total)
{
    if (!p->enabled || total == 0)
        return;
    double elapsed = now_s() - p->start_s;
    if (elapsed < 1.0)
        return;
    enum { BAR = 30 };
    char bar[BAR + 1];
    int fill = (int)(BAR * done / total);
    for (int i = 0; i < BAR; ++i)
        bar[i] = i < fill ? '=' : ' ';
    bar[BAR] = 0;
    fprintf(stderr, "\r%-9s [%s] %3d%%  %.1f s", pass, bar, (int)(100 * done / total), elapsed);
    fflush(stderr);
    p->shown = 1;
}

void rt_progress_end(rt_progress *p)
{
    if (p->shown) {
        fputs("\r\033[K", stderr);
        fflush(stderr);
    }
    p->shown = 0;
}
