/* cpu_render.c - runs the passes of render_layout.h in order on the tile pool:
 *   gbuffer (full res) -> indirect (lo res) -> rows, cols (scale > 1 only) -> retrace (--upsample
 *   retrace only, in place on the upsampled image) -> compose (full res).
 * Between passes the next pass's RtRenderData input pointer is aimed at the previous output; the
 * kernels never write memory, the tile callbacks here do. At scale 1 the upsampling passes are
 * skipped and the indirect image is the upsampled image, as render_layout.h prescribes. */
#include "rt_cpu.h"
#include "rt_tile_pool.h"
#include "rt_progress.h"
#include "cpu_stats.h"
#include "core/kernels/gbuffer.h"
#include "core/kernels/indirect.h"
#include "core/kernels/retrace.h"
#include "core/kernels/compose.h"
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

const char *const rt_pass_names[RT_PASS_COUNT] = {"gbuffer", "indirect", "rows", "cols", "compose", "retrace"};

struct rt_cpu_renderer {
    rt_tile_pool *pool;
    uint32_t tile;
    int progress;
};

void rt_cpu_desc_default(rt_cpu_desc *d)
{
    d->threads = 0;
    d->tile_size = RT_CPU_DEFAULT_TILE;
    d->progress = 1;
}

rt_status rt_cpu_create(const rt_cpu_desc *desc, rt_cpu_renderer **out)
{
    *out = NULL;
    rt_cpu_desc d;
    rt_cpu_desc_default(&d);
    if (desc)
        d = *desc;
    uint32_t threads = d.threads;
    if (threads == 0) {
        long n = sysconf(_SC_NPROCESSORS_ONLN);
        threads = n > 0 ? (uint32_t)n : 1u;
    }
    rt_cpu_renderer *r = calloc(1, sizeof *r);
    if (!r)
        return rt_fail(RT_ERR_RUNTIME, "cpu renderer: out of memory");
    rt_status st = rt_tile_pool_create(threads, &r->pool);
    if (st != RT_OK) {
        free(r);
        return st;
    }
    r->tile = d.tile_size ? d.tile_size : RT_CPU_DEFAULT_TILE;
    r->progress = d.progress;
    *out = r;
    return RT_OK;
}

void rt_cpu_release(rt_cpu_renderer *r)
{
    if (!r)
        return;
    rt_tile_pool_release(r->pool);
    free(r);
}

uint32_t rt_cpu_threads(const rt_cpu_renderer *r) { return rt_tile_pool_threads(r->pool); }
uint32_t rt_cpu_tile_size(const rt_cpu_renderer *r) { return r->tile; }

/* A pass kernel that returns a float4 per pixel (all passes but the G-buffer). */
typedef vec4 (*rt_vec4_kernel)(RT_KG kg, RtFrame f, uint x, uint y);
typedef RtGBufferTexel (*rt_gbuffer_kernel)(RT_KG kg, RtFrame f, uint x, uint y);

/* What every tile callback needs: the kernel data (pointing at this frame's images), the output
 * image of the running pass and, for float4 passes, its kernel. */
typedef struct pass_ctx {
    const RtKernelData *kd;
    RtFrame frame;
    uint32_t out_width; /* row pitch of the pass's output, in pixels */
    void *out;
    rt_vec4_kernel kernel;
    rt_gbuffer_kernel gbuffer; /* rt_gbuffer_pixel, or its statistics twin (cpu_stats.h) */
    rt_progress *progress;
    const char *name;
} pass_ctx;

static void tile_gbuffer(void *vc, uint32_t x0, uint32_t y0, uint32_t x1, uint32_t y1)
{
    pass_ctx *c = vc;
    RtGBufferTexel *out = c->out;
    for (uint32_t y = y0; y < y1; ++y)
        for (uint32_t x = x0; x < x1; ++x)
            out[(size_t)y * c->out_width + x] = c->gbuffer(c->kd, c->frame, x, y);
}

static void tile_vec4(void *vc, uint32_t x0, uint32_t y0, uint32_t x1, uint32_t y1)
{
    pass_ctx *c = vc;
    vec4 *out = c->out;
    for (uint32_t y = y0; y < y1; ++y)
        for (uint32_t x = x0; x < x1; ++x)
            out[(size_t)y * c->out_width + x] = c->kernel(c->kd, c->frame, x, y);
}

static void on_progress(void *vc, uint64_t done, uint64_t total)
{
    pass_ctx *c = vc;
    rt_progress_update(c->progress, c->name, done, total);
}

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return 1e3 * (double)ts.tv_sec + 1e-6 * (double)ts.tv_nsec;
}

/* Runs one pass over a w x h grid: the G-buffer when kernel is NULL, else a float4 kernel. */
static double run_pass(rt_cpu_renderer *r, pass_ctx *c, rt_pass pass, uint32_t w, uint32_t h,
                       rt_vec4_kernel kernel, void *out)
{
    double t0 = now_ms();
    c->name = rt_pass_names[pass];
    c->out = out;
    c->out_width = w;
    c->kernel = kernel;
    rt_tile_pool_run(r->pool, w, h, r->tile, kernel ? tile_vec4 : tile_gbuffer, c, on_progress, c);
    return now_ms() - t0;
}

static rt_status render(rt_cpu_renderer *r, const RtKernelData *kd, const RtFrame *frame, int stats,
                        rt_cpu_images *out)
{
    memset(out, 0, sizeof *out);
    const uint32_t w = frame->width, h = frame->height;
    const uint32_t lw = frame->lo_width, lh = frame->lo_height, s = frame->scale;
    if (w == 0 || h == 0 || (s != 1u && s != 2u && s != 4u) || lw == 0 || lh == 0 || (lw - 1u) * s >= w ||
        (lh - 1u) * s >= h || (s == 1u && (lw != w || lh != h)))
        return rt_fail(RT_ERR_INPUT,
                       "cpu renderer: inconsistent frame (%ux%u, scale %u, indirect %ux%u)", w, h, s,
                       lw, lh);
    if (!kd->render)
        return rt_fail(RT_ERR_INPUT, "cpu renderer: kernel data without render data");
    if (stats && rt_aov_frame_check("cpu renderer", frame))
        return RT_ERR_INPUT;
    if ((frame->flags & RT_FRAME_NEE) && (!kd->render->emitters || frame->num_emitters == 0))
        return rt_fail(RT_ERR_INPUT, "cpu renderer: a next-event frame without emitters");
    const size_t full = (size_t)w * h, lo = (size_t)lw * lh;
    out->width = w;
    out->height = h;
    out->lo_width = lw;
    out->lo_height = lh;
    out->scale = s;
    out->gbuf = malloc(full * sizeof *out->gbuf);
    out->lowres = malloc(lo * sizeof *out->lowres);
    out->color = malloc(full * sizeof *out->color);
    if (s > 1u) {
        out->rows = malloc((size_t)w * lh * sizeof *out->rows);
        out->upsampled = malloc(full * sizeof *out->upsampled);
    } else {
        out->upsampled = out->lowres;
    }
    if (stats) {
        out->aov_bounces = frame->bounces;
        out->aov_retrace = rt_frame_retraces(*frame);
        out->aov = calloc(rt_aov_frame_words(frame), sizeof *out->aov);
    }
    if (!out->gbuf || !out->lowres || !out->color || !out->upsampled || (s > 1u && !out->rows) || (stats && !out->aov)) {
        rt_cpu_images_free(out);
        return rt_fail(RT_ERR_RUNTIME, "cpu renderer: out of memory for a %ux%u frame", w, h);
    }

    /* The scene's render data with this frame's images as the passes' inputs. */
    RtRenderData rd = *kd->render;
    rd.gbuf = out->gbuf;
    rd.lowres = out->lowres;
    rd.rows = out->rows;
    rd.upsampled = out->upsampled;
    rd.aov = out->aov;
    RtKernelData k = *kd;
    k.render = &rd;

    rt_progress prog;
    rt_progress_begin(&prog, r->progress);
    pass_ctx c = {&k, *frame, 0, NULL, NULL, stats ? rt_cpu_gbuffer_stats_pixel : rt_gbuffer_pixel, &prog, NULL};
    c.frame.tile_x0 = 0; /* the CPU passes absolute pixel coordinates */
    c.frame.tile_y0 = 0;
    double t0 = now_ms();
    out->pass_ms[RT_PASS_GBUFFER] = run_pass(r, &c, RT_PASS_GBUFFER, w, h, NULL, out->gbuf);
    out->pass_ms[RT_PASS_INDIRECT] = run_pass(r, &c, RT_PASS_INDIRECT, lw, lh,
                                              stats ? rt_cpu_indirect_stats_pixel : rt_indirect_pixel, out->lowres);
    if (s > 1u) {
        out->pass_ms[RT_PASS_ROWS] = run_pass(r, &c, RT_PASS_ROWS, w, lh, rt_upsample_rows_pixel, out->rows);
        out->pass_ms[RT_PASS_COLS] = run_pass(r, &c, RT_PASS_COLS, w, h, rt_upsample_cols_pixel, out->upsampled);
    }
    /* in place: a pixel's re-trace reads only its own upsampled value (and the G-buffer and
     * low-res image, which no one writes now) */
    if (rt_frame_retraces(*frame))
        out->pass_ms[RT_PASS_RETRACE] = run_pass(r, &c, RT_PASS_RETRACE, w, h,
                                                 stats ? rt_cpu_retrace_stats_pixel : rt_retrace_pixel, out->upsampled);
    out->pass_ms[RT_PASS_COMPOSE] = run_pass(r, &c, RT_PASS_COMPOSE, w, h, rt_compose_pixel, out->color);
    out->total_ms = now_ms() - t0;
    rt_progress_end(&prog);
    return RT_OK;
}

rt_status rt_cpu_render(rt_cpu_renderer *r, const RtKernelData *kd, const RtFrame *frame,
                        rt_cpu_images *out)
{
    return render(r, kd, frame, 0, out);
}

rt_status rt_cpu_render_stats(rt_cpu_renderer *r, const RtKernelData *kd, const RtFrame *frame,
                              rt_cpu_images *out)
{
    return render(r, kd, frame, 1, out);
}
