/* rt_progress.h - a one-line progress bar on stderr, for both backends' renders and for
 * sequences. It appears only once a render has run for a second, only when stderr is a terminal,
 * and never when disabled (--quiet), so logs and pipes stay clean. */
#ifndef RT_PROGRESS_H
#define RT_PROGRESS_H
#include <stdint.h>

typedef struct rt_progress {
    int enabled;
    int shown;        /* something was drawn: finish clears it */
    double start_s;
} rt_progress;

void rt_progress_begin(rt_progress *p, int enabled);
/* 'pass' done out of total work units. Cheap when nothing is drawn. */
void rt_progress_update(rt_progress *p, const char *pass, uint64_t done, uint64_t total);
void rt_progress_end(rt_progress *p);

#endif
