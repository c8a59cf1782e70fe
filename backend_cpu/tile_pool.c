/* tile_pool.c - see rt_tile_pool.h. Workers sleep on a condition variable between jobs; a job is
 * published by bumping a generation counter, tiles are claimed with one atomic fetch-add each, and
 * the caller waits (waking for progress reports) until every worker has left the job. */
#include "rt_tile_pool.h"
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <time.h>
#include <errno.h>

struct rt_tile_pool {
    pthread_t *threads;
    uint32_t num_threads;
    pthread_mutex_t lock;
    pthread_cond_t wake;      /* a new job or shutdown */
    pthread_cond_t finished;  /* a worker left the job */
    uint64_t generation;
    uint32_t idle_workers;    /* workers done with the current generation */
    int shutdown;
    /* the current job */
    uint32_t width, height, tile, tiles_x;
    uint64_t num_tiles;
    rt_tile_fn fn;
    void *ctx;
    atomic_uint_fast64_t next_tile;
    atomic_uint_fast64_t done_tiles;
};

static void run_tiles(rt_tile_pool *p)
{
    for (;;) {
        uint64_t t = atomic_fetch_add(&p->next_tile, 1);
        if (t >= p->num_tiles)
            return;
        uint32_t tx = (uint32_t)(t % p->tiles_x), ty = (uint32_t)(t / p->tiles_x);
        uint32_t x0 = tx * p->tile, y0 = ty * p->tile;
        uint32_t x1 = x0 + p->tile < p->width ? x0 + p->tile : p->width;
        uint32_t y1 = y0 + p->tile < p->height ? y0 + p->tile : p->height;
        p->fn(p->ctx, x0, y0, x1, y1);
        atomic_fetch_add(&p->done_tiles, 1);
    }
}

static void *worker_main(void *arg)
{
    rt_tile_pool *p = arg;
    uint64_t seen = 0;
    pthread_mutex_lock(&p->lock);
    for (;;) {
        while (!p->shutdown && p->generation == seen)
            pthread_cond_wait(&p->wake, &p->lock);
        if (p->shutdown)
            break;
        seen = p->generation;
        pthread_mutex_unlock(&p->lock);
        run_tiles(p);
        pthread_mutex_lock(&p->lock);
        ++p->idle_workers;
        pthread_cond_signal(&p->finished);
    }
    pthread_mutex_unlock(&p->lock);
    return NULL;
}

rt_status rt_tile_pool_create(uint32_t threads, rt_tile_pool **out)
{
    *out = NULL;
    if (threads == 0)
        threads = 1;
    rt_tile_pool *p = calloc(1, sizeof *p);
    if (!p || !(p->threads = calloc(threads, sizeof *p->threads))) {
        free(p);
        return rt_fail(RT_ERR_RUNTIME, "cpu renderer: out of memory for %u threads", threads);
    }
    pthread_condattr_t ca;
    pthread_condattr_init(&ca);
    pthread_condattr_setclock(&ca, CLOCK_MONOTONIC);
    pthread_mutex_init(&p->lock, NULL);
    pthread_cond_init(&p->wake, NULL);
    pthread_cond_init(&p->finished, &ca);
    pthread_condattr_destroy(&ca);
    for (uint32_t i = 0; i < threads; ++i) {
        int err = pthread_create(&p->threads[i], NULL, worker_main, p);
        if (err) {
            p->num_threads = i;
            rt_tile_pool_release(p);
            return rt_fail(RT_ERR_RUNTIME, "cpu renderer: cannot start worker thread %u of %u (error %d)",
                           i + 1, threads, err);
        }
    }
    p->num_threads = threads;
    *out = p;
    return RT_OK;
}

void rt_tile_pool_release(rt_tile_pool *p)
{
    if (!p)
        return;
    pthread_mutex_lock(&p->lock);
    p->shutdown = 1;
    pthread_cond_broadcast(&p->wake);
    pthread_mutex_unlock(&p->lock);
    for (uint32_t i = 0; i < p->num_threads; ++i)
        pthread_join(p->threads[i], NULL);
    pthread_cond_destroy(&p->wake);
    pthread_cond_destroy(&p->finished);
    pthread_mutex_destroy(&p->lock);
    free(p->threads);
    free(p);
}

uint32_t rt_tile_pool_threads(const rt_tile_pool *p) { return p->num_threads; }

void rt_tile_pool_run(rt_tile_pool *p, uint32_t width, uint32_t height, uint32_t tile,
                      rt_tile_fn fn, void *ctx, rt_tile_progress_fn progress, void *progress_ctx)
{
    if (width == 0 || height == 0)
        return;
    tile = tile ? tile : 1;
    pthread_mutex_lock(&p->lock);
    p->width = width;
    p->height = height;
    p->tile = tile;
    p->tiles_x = (width + tile - 1) / tile;
    p->num_tiles = (uint64_t)p->tiles_x * ((height + tile - 1) / tile);
    p->fn = fn;
    p->ctx = ctx;
    atomic_store(&p->next_tile, 0);
    atomic_store(&p->done_tiles, 0);
    p->idle_workers = 0;
    ++p->generation;
    pthread_cond_broadcast(&p->wake);
    while (p->idle_workers < p->num_threads) {
        struct timespec ts;
        clock_gettime(CLOCK_MONOTONIC, &ts);
        ts.tv_nsec += 100000000L;
        if (ts.tv_nsec >= 1000000000L) {
            ts.tv_nsec -= 1000000000L;
            ++ts.tv_sec;
        }
        int err = pthread_cond_timedwait(&p->finished, &p->lock, &ts);
        if (err == ETIMEDOUT && progress) {
            uint64_t done = atomic_load(&p->done_tiles);
            pthread_mutex_unlock(&p->lock);
            progress(progress_ctx, done, p->num_tiles);
            pthread_mutex_lock(&p->lock);
        }
    }
    pthread_mutex_unlock(&p->lock);
}
