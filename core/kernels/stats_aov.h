/* stats_aov.h - per-pixel traversal statistics of the G-buffer and indirect passes
 * (`ropetrace render --aov-stats`, and the traced-ray totals of `render --stats` / `gl-bench:`).
 *
 * Inert unless RT_AOV_STATS is 1: the CPU backend compiles the two passes a second time with it
 * (backend_cpu/cpu_stats.c), the GL backend compiles a second gbuffer and indirect program with
 * it at run time (backend_gl/gl_render.c); normal renders count and store nothing. Nothing the
 * passes write to their images depends on it, so the variant's images equal the normal ones bit
 * for bit (tests/test_aov_stats.c checks it on both backends).
 *
 * The records: RT_AOV_WORDS uints each, traverse.h's RtTraceStats nodes, tris and rays (rays:
 * queries on usable rays, so a spawned ray that re-queries past its own triangle counts twice).
 *   G-buffer: full-resolution pixel (x, y), the camera ray: record y * width + x;
 *   indirect: low-res pixel p = ly * lo_width + lx, vertex b (0: the primary hit) of every path,
 *             summed over the frame's paths: record f.aov_vertex_base (= width * height) + p *
 *             bounces + b; vertex b counts what it traces: its next-event shadow ray (--nee) and
 *             the ray leaving it;
 *   retrace:  with --upsample retrace at scale > 1, the re-trace pass's paths the same way, by
 *             full-res pixel p = y * width + x, after the indirect pass's records
 *             (rt_retrace_frame's aov_vertex_base); zero for the pixels it does not re-trace.
 * Integer sums, so any split of the paths over dispatches gives the same counts. Storage:
 * RT_AOV_STAT (render_layout.h): on GL the array after loop_guard.h's two words at binding 15
 * (a 17th storage block would exceed llvmpipe's 16 in the next-event indirect pass), in C
 * RtRenderData.aov. */
#ifndef RT_KERNELS_STATS_AOV_H
#define RT_KERNELS_STATS_AOV_H
#include "loop_guard.h"
#include "render_layout.h"
#include "traverse.h"

#ifndef RT_AOV_STATS
#define RT_AOV_STATS 0
#endif

#define RT_AOV_WORDS 3u
#define RT_AOV_NODES 0u
#define RT_AOV_TRIS 1u
#define RT_AOV_RAYS 2u

RT_FN RtTraceStats rt_aov_zero(void)
{
    RtTraceStats st;
    st.nodes = 0u;
    st.boxes = 0u;
    st.tris = 0u;
    st.rays = 0u;
    return st;
}

/* Records of a frame: the G-buffer's, the indirect pass's, then the re-trace pass's (if any). */
RT_FN uint rt_aov_records(RtFrame f)
{
    uint n = f.width * f.height + f.lo_width * f.lo_height * f.bounces;
    if (rt_frame_retraces(f))
        n = n + f.width * f.height * f.bounces;
    return n;
}

RT_FN void rt_aov_add(RT_KG kg, uint record, RtTraceStats st)
{
#if RT_AOV_STATS
    uint i = record * RT_AOV_WORDS;
    RT_AOV_STAT(kg, i + RT_AOV_NODES) += st.nodes;
    RT_AOV_STAT(kg, i + RT_AOV_TRIS) += st.tris;
    RT_AOV_STAT(kg, i + RT_AOV_RAYS) += st.rays;
#else
    RT_UNUSED(kg);
    RT_UNUSED(record);
    RT_UNUSED(st);
#endif
}

RT_FN void rt_aov_gbuffer(RT_KG kg, RtFrame f, uint x, uint y, RtTraceStats st)
{
    rt_aov_add(kg, y * f.width + x, st);
}

RT_FN void rt_aov_vertex(RT_KG kg, RtFrame f, uint pixel, uint b, RtTraceStats st)
{
    rt_aov_add(kg, f.aov_vertex_base + pixel * f.bounces + b, st);
}

#endif
