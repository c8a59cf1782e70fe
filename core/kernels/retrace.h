/* retrace.h - the re-trace pass of --upsample retrace (upsample.h's header comment says what it
 * does): after the columns pass, full resolution, in place on RT_UPSAMPLED. A header of its own
 * because it includes the path tracer, which the interpolating passes do not need. */
#ifndef RT_KERNELS_RETRACE_H
#define RT_KERNELS_RETRACE_H
#include "upsample.h"
#include "indirect.h"

/* A sample agrees with a pixel when the range weights that carry it there, from the sample to
 * the rows pass's guide and from the guide to the pixel, multiply to at least 0.75 (with the
 * default sigmas, rt_frame.h: a depth step of ~5 % or a crease of ~15 degrees on either step
 * is too much), the pixel lies on the sample's tangent plane and both have the pixel's class.
 * With at least RT_RETRACE_PAIR_PATHS re-trace paths, a pixel between samples needs two
 * agreeing ones: one alone is a nearest-neighbour copy, which carries the light of another
 * point unchecked (near an emitter, in a contact shadow). With fewer paths the re-trace's own
 * noise costs more than that copy's bias (320x180, 2 bounces, against converged images: with
 * the pair rule at 4 paths 2CylinderEngine fell from 28.9 to 25.9 dB, kenney_town from 28.8 to
 * 27.5; at 16 paths StainedGlassLamp rose from 45.0 to 45.8, kenney_town from 33.7 to 34.1).
 * Measured in experiments/goal11.sh (closing note of issue 11). */
#define RT_RETRACE_MIN_RANGE 0.75f
#define RT_RETRACE_PAIR_PATHS 8u
#define RT_RETRACE_SEED_XOR 0x5BD1E995u

/* retrace: the frame the re-traced paths of a pixel see (full resolution, their spp and seed) */
RT_FN RtFrame rt_retrace_frame(RtFrame f)
{
    RtFrame r = f;
    r.spp = rt_maxu(f.spp / (f.scale * f.scale), 1u);
    r.scale = 1u;
    r.lo_width = f.width;
    r.lo_height = f.height;
    r.seed = f.seed ^ RT_RETRACE_SEED_XOR;
    r.aov_vertex_base = f.aov_vertex_base + f.lo_width * f.lo_height * f.bounces;
    return r;
}

/* retrace: whether full-res pixel (x, y) is path traced again (upsample.h's header comment). */
RT_FN bool rt_retrace_needed(RT_KG kg, RtFrame f, uint x, uint y)
{
    RtGBufferTexel p = RT_GBUF(kg, y * f.width + x);
    if (!rt_frame_retraces(f) || !rt_gbuf_is_hit(p))
        return false;
    uint lx0 = x / f.scale;
    uint ly0 = y / f.scale;
    /* its own sample: more paths than a re-trace would spend */
    if (x % f.scale == 0u && y % f.scale == 0u && RT_LOWRES(kg, ly0 * f.lo_width + lx0).w > 0.0f)
        return false;
    uint cls = rt_retrace_class(p);
    if ((cls & RT_RETRACE_GLOSSY) != 0u)
        return true;
    uint lx1 = x % f.scale == 0u ? lx0 : rt_minu(lx0 + 1u, f.lo_width - 1u);
    uint ly1 = y % f.scale == 0u ? ly0 : rt_minu(ly0 + 1u, f.lo_height - 1u);
    uint agree = 0u;
    for (uint ly = ly0; ly <= ly1; ++ly) {
        RtGBufferTexel r = RT_GBUF(kg, ly * f.scale * f.width + x);
        if (!rt_gbuf_is_hit(r) || rt_retrace_class(r) != cls)
            continue;
        RT_PRECISE float to_p = rt_upsample_range(f, p, r);
        for (uint lx = lx0; lx <= lx1; ++lx) {
            vec4 s = RT_LOWRES(kg, ly * f.lo_width + lx);
            RtGBufferTexel q = RT_GBUF(kg, ly * f.scale * f.width + lx * f.scale);
            if (!(s.w > 0.0f) || !rt_gbuf_is_hit(q) || rt_retrace_class(q) != cls)
                continue;
            if (!rt_retrace_on_plane(p, q))
                continue;
            RT_PRECISE float chain = rt_upsample_range(f, r, q) * to_p;
            if (chain >= RT_RETRACE_MIN_RANGE)
                agree = agree + 1u;
        }
    }
    uint cell = (lx1 - lx0 + 1u) * (ly1 - ly0 + 1u);
    uint need = rt_retrace_frame(f).spp >= RT_RETRACE_PAIR_PATHS ? rt_minu(cell, 2u) : 1u;
    return agree < need;
}

/* retrace: paths [s_begin, s_end) of pixel (x, y)'s re-trace on top of acc, as
 * rt_indirect_chunk (the sum, or the mean once s_end is the re-trace's spp); only for pixels
 * rt_retrace_needed selects. */
RT_FN vec4 rt_retrace_chunk(RT_KG kg, RtFrame f, uint x, uint y, uint s_begin, uint s_end, vec4 acc)
{
    return rt_indirect_chunk(kg, rt_retrace_frame(f), x, y, s_begin, s_end, acc);
}

/* retrace, whole pixel (CPU): the re-traced estimate where needed, else the upsampled value */
RT_FN vec4 rt_retrace_pixel(RT_KG kg, RtFrame f, uint x, uint y)
{
    if (!rt_retrace_needed(kg, f, x, y))
        return RT_UPSAMPLED(kg, y * f.width + x);
    return rt_retrace_chunk(kg, f, x, y, 0u, rt_retrace_frame(f).spp, make_vec4(0.0f, 0.0f, 0.0f, 0.0f));
}

#endif
