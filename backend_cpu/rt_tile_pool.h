/* rt_tile_pool.h - a fixed pool of pthreads that cut a pixel grid into square tiles and pull
 * them from an atomic counter. The kernels are pure functions of the pixel, so which worker gets
 * which tile, and in what order, cannot change a result. */
#ifndef RT_TILE_POOL_H
#define RT_TILE_POOL_H
#include <stdint.h>
#include "core/rt_error.h"

typedef struct rt_tile_pool rt_tile_pool;
/* One tile: pixels [x0, x1) x [y0, y1) of the grid. Called concurrently from the workers. */
typedef void (*rt_tile_fn)(void *ctx, uint32_t x0, uint32_t y0, uint32_t x1, uint32_t y1);
/* Called on the thread that called rt_tile_pool_run, about every 100 ms, with tiles done/total. */
typedef void (*rt_tile_progress_fn)(void *ctx, uint64_t done, uint64_t total);

rt_status rt_tile_pool_create(uint32_t threads, rt_tile_pool **out);
void rt_tile_pool_release(rt_tile_pool *pool);
uint32_t rt_tile_pool_threads(const rt_tile_pool *pool);
/* Blocks until every tile of the width x height grid has been processed. */
void rt_tile_pool_run(rt_tile_pool *pool, uint32_t width, uint32_t height, uint32_t tile,
                      rt_tile_fn fn, void *ctx, rt_tile_progress_fn progress, void *progress_ctx);

#endif
