/* rt_cpu.h - the CPU reference renderer: the passes of render_layout.h on a pthreads tile pool.
 *
 * backend_cpu/ only schedules: every pixel is computed by the shared kernels in core/kernels/,
 * which are pure functions of the pixel, so images are bit-identical for any thread count, tile
 * size or tile order. Each pass writes its own output image; the next pass reads it through
 * RtRenderData's input pointers (gbuf, lowres, rows, upsampled). */
#ifndef RT_CPU_H
#define RT_CPU_H
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "core/rt_error.h"
#include "core/kernels/render_layout.h"

#define RT_CPU_DEFAULT_TILE 16u

typedef struct rt_cpu_desc {
    uint32_t threads;   /* worker threads; 0: the number of online CPUs */
    uint32_t tile_size; /* tile side in pixels of each pass's own grid; 0: RT_CPU_DEFAULT_TILE */
    int progress;       /* 1: a progress bar on stderr (only on a terminal, only after 1 s) */
} rt_cpu_desc;

void rt_cpu_desc_default(rt_cpu_desc *desc);

typedef enum rt_pass {
    RT_PASS_GBUFFER = 0,
    RT_PASS_INDIRECT,
    RT_PASS_ROWS,
    RT_PASS_COLS,
    RT_PASS_COMPOSE,
    RT_PASS_RETRACE, /* --upsample retrace, between cols and compose (retrace.h); last, so the
                      * indices of the others stay what reports print them by */
    RT_PASS_COUNT
} rt_pass;
extern const char *const rt_pass_names[RT_PASS_COUNT]; /* "gbuffer", "indirect", "rows", ... "retrace" */

/* The images of one frame, owned by the caller after rt_cpu_render (rt_cpu_images_free). */
typedef struct rt_cpu_images {
    uint32_t width, height, lo_width, lo_height, scale;
    RtGBufferTexel *gbuf; /* width x height */
    vec4 *lowres;         /* lo_width x lo_height: demodulated indirect radiance */
    vec4 *rows;           /* width x lo_height; NULL at scale 1 */
    vec4 *upsampled;      /* width x height (after the re-trace pass, if any); the same memory as
                           * lowres at scale 1 */
    vec4 *color;          /* width x height: linear radiance */
    double pass_ms[RT_PASS_COUNT]; /* wall time of each pass; 0 for a skipped pass */
    double total_ms;
    /* a statistics frame only (rt_cpu_render_stats, rt_gl_renderer_render_stats), else NULL:
     * core/kernels/stats_aov.h's records, width x height of the G-buffer pass, then lo_width x
     * lo_height x aov_bounces of the indirect pass, then (aov_retrace = 1) width x height x
     * aov_bounces of the re-trace pass, RT_AOV_WORDS uints each */
    uint32_t *aov;
    uint32_t aov_bounces;
    uint32_t aov_retrace;
} rt_cpu_images;

/* The frame's totals of stats_aov.h's records (nodes, tris, rays: its RT_AOV_WORDS = 3 in the
 * RT_AOV_* order, asserted in cpu_stats.c) for the G-buffer, indirect and re-trace passes (zero
 * without one): rays are the traced-ray counts of `--stats` and `gl-bench:`. */
static inline void rt_cpu_images_traced(const rt_cpu_images *img, uint64_t gbuffer[3], uint64_t indirect[3],
                                        uint64_t retrace[3])
{
    const uint64_t full = (uint64_t)img->width * img->height;
    const uint64_t ind = full + (uint64_t)img->lo_width * img->lo_height * img->aov_bounces;
    const uint64_t all = ind + (img->aov_retrace ? full * img->aov_bounces : 0u);
    for (int k = 0; k < 3; ++k)
        gbuffer[k] = indirect[k] = retrace[k] = 0;
    for (uint64_t i = 0; img->aov && i < all; ++i)
        for (int k = 0; k < 3; ++k)
            (i < full ? gbuffer : i < ind ? indirect : retrace)[k] += img->aov[3 * i + (uint64_t)k];
}

/* The words of a statistics frame's records (3 a record: stats_aov.h's RT_AOV_WORDS). The
 * kernels index them with a uint, so both renderers refuse a frame of more than 2^32 words (e.g.
 * 16384x16384 with 16 bounces at --indirect-scale 1) rather than let the index wrap. */
#define RT_AOV_MAX_WORDS (UINT64_C(1) << 32)
static inline uint64_t rt_aov_frame_words(const RtFrame *f)
{
    const uint64_t full = (uint64_t)f->width * f->height;
    return 3u * (full + (uint64_t)f->lo_width * f->lo_height * f->bounces +
                 (rt_frame_retraces(*f) ? full * f->bounces : 0u));
}
static inline rt_status rt_aov_frame_check(const char *who, const RtFrame *f)
{
    const uint64_t words = rt_aov_frame_words(f);
    if (words <= RT_AOV_MAX_WORDS)
        return RT_OK;
    return rt_fail(RT_ERR_INPUT,
                   "%s: statistics for a %ux%u frame with %u bounces need %llu words, beyond the 2^32 the "
                   "kernels index; use a smaller --size, fewer --bounces or a larger --indirect-scale",
                   who, f->width, f->height, f->bounces, (unsigned long long)words);
}

typedef struct rt_cpu_renderer rt_cpu_renderer;

rt_status rt_cpu_create(const rt_cpu_desc *desc, rt_cpu_renderer **out);
void rt_cpu_release(rt_cpu_renderer *r);
uint32_t rt_cpu_threads(const rt_cpu_renderer *r);
uint32_t rt_cpu_tile_size(const rt_cpu_renderer *r);

/* Render one frame. kd: the geometry (rt_accel_kernel_data) with kd->render pointing at the
 * scene's materials and textures (rt_render_data.h); its image pointers are not read, the
 * renderer sets its own. frame: from rt_frame.h (width, height, lo_*, scale 1, 2 or 4, ...). */
rt_status rt_cpu_render(rt_cpu_renderer *r, const RtKernelData *kd, const RtFrame *frame,
                        rt_cpu_images *out);
/* The same frame through the G-buffer and indirect kernels compiled with RT_AOV_STATS
 * (core/kernels/stats_aov.h, backend_cpu/cpu_stats.c): the same images, bit for bit, and
 * out->aov. */
rt_status rt_cpu_render_stats(rt_cpu_renderer *r, const RtKernelData *kd, const RtFrame *frame,
                              rt_cpu_images *out);
/* Inline, like rt_cpu_images_traced: the GL backend fills and frees these images too and links
 * nothing of backend_cpu. */
static inline void rt_cpu_images_free(rt_cpu_images *img)
{
    if (img->upsampled != img->lowres)
        free(img->upsampled);
    free(img->aov);
    free(img->gbuf);
    free(img->lowres);
    free(img->rows);
    free(img->color);
    memset(img, 0, sizeof *img);
}

/* The first pass image of b whose bits differ from a's (frames of one size and scale), as its
 * pass name ("gbuffer", "indirect", "rows", "cols": the upsampled image, "compose"), or NULL.
 * Shared by the checks that a debug or statistics variant leaves the images as they were. */
static inline const char *rt_cpu_images_differ(const rt_cpu_images *a, const rt_cpu_images *b)
{
    const size_t full = (size_t)a->width * a->height, lo = (size_t)a->lo_width * a->lo_height;
    if (memcmp(a->gbuf, b->gbuf, full * sizeof *a->gbuf))
        return "gbuffer";
    if (memcmp(a->lowres, b->lowres, lo * sizeof *a->lowres))
        return "indirect";
    /* at scale 1 there are no rows and the upsampled image is the indirect one */
    if (a->scale > 1u && a->rows && b->rows &&
        memcmp(a->rows, b->rows, (size_t)a->width * a->lo_height * sizeof *a->rows))
        return "rows";
    if (a->scale > 1u && a->upsampled && b->upsampled && memcmp(a->upsampled, b->upsampled, full * sizeof *a->upsampled))
        return "cols";
    if (memcmp(a->color, b->color, full * sizeof *a->color))
        return "compose";
    return NULL;
}

/* A statistics frame's records (stats, from rt_cpu_render_stats or rt_gl_renderer_render_stats)
 * moved into img, the normal frame's images, when their images agree; stats is freed either way.
 * Returns rt_cpu_images_differ's pass name when they do not (img then gets no records). */
static inline const char *rt_cpu_images_adopt_stats(rt_cpu_images *img, rt_cpu_images *stats)
{
    const char *differs = rt_cpu_images_differ(img, stats);
    if (!differs) {
        img->aov = stats->aov;
        img->aov_bounces = stats->aov_bounces;
        img->aov_retrace = stats->aov_retrace;
        stats->aov = NULL;
    }
    rt_cpu_images_free(stats);
    return differs;
}

#endif
