/* retrace.h - the re-trace pass of --upsample retrace (upsample.h's header comment says what it
 * does): after the columns pass, full resolution, in place on RT_UPSAMPLED. A header of its own
 * because it includes the path tracer, which the interpolating passes do not need. */
#ifndef RT_KERNELS_RETRACE_H
#define RT_KERNELS_RETRACE_H
#include "upsample.h"
#include "indirect.h"

/* g below 0.5: a depth step over ~8 % of the depth or a crease over ~24 degrees (with the
 * default sigmas, rt_frame.h) from every sample; measured in experiments/goal11.sh */
#define RT_RETRACE_MIN_RANGE 0.5f
#define RT_RETRACE_SEED_XOR 0x5BD1E995u

/* retrace: whether full-res pixel (x, y) is path traced again (upsample.h's header comment). */
RT_FN bool rt_retrace_needed(RT_KG kg, RtFrame f, uint x, uint y)
{
    RtGBufferTexel p = RT_GBUF(kg, y * f.width + x);
    if (f.upsample != RT_UPSAMPLE_RETRACE || f.scale < 2u || !rt_gbuf_is_hit(p))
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
    RT_PRECISE float best = 0.0f;
    bool any = false;
    for (uint ly = ly0; ly <= ly1; ++ly) {
        for (uint lx = lx0; lx <= lx1; ++lx) {
            vec4 s = RT_LOWRES(kg, ly * f.lo_width + lx);
            RtGBufferTexel q = RT_GBUF(kg, ly * f.scale * f.width + lx * f.scale);
            if (!(s.w > 0.0f) || !rt_gbuf_is_hit(q) || rt_retrace_class(q) != cls)
                continue;
            if (!rt_retrace_on_plane(p, q))
                continue;
            any = true;
            best = rt_maxf(best, rt_upsample_range(f, p, q));
        }
    }
    return !any || best < RT_RETRACE_MIN_RANGE;
}

/* retrace: the frame the re-traced paths of a pixel see (full resolution, their spp and seed) */
RT_FN RtFrame rt_retrace_frame(RtFrame f)
{
    RtFrame r = f;
    r.spp = rt_maxu(f.spp / (f.scale * f.scale), 1u);
    r.scale = 1u;
    r.lo_width = f.width;
    r.lo_height = f.height;
    r.seed = f.seed ^ RT_RETRACE_SEED_XOR;
    return r;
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
