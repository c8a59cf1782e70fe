/* demod.h - the albedo factor the indirect term is demodulated by (indirect.h divides by it,
 * compose.h multiplies by it; material.h explains why). A header of its own, free of buffer
 * accesses, so that compose.h does not pull the scene and material buffers in: a compute shader
 * may have at most 16 active storage blocks. */
#ifndef RT_KERNELS_DEMOD_H
#define RT_KERNELS_DEMOD_H
#include "render_layout.h"

#define RT_DEMOD_MIN 0.001f

/* max(albedo, RT_DEMOD_MIN) per channel */
RT_FN vec3 rt_demod_factor(vec3 albedo)
{
    return v3_max(albedo, make_vec3(RT_DEMOD_MIN, RT_DEMOD_MIN, RT_DEMOD_MIN));
}

/* retrace (upsample.h): which pixels' demodulated indirect values may stand for each other (the
 * rows and columns passes give a sample of another class no weight; rt_retrace_needed counts
 * only samples of the target's class; the indirect pass does not trace glossy samples, which
 * stand for no other pixel). Here, not in upsample.h, because the indirect pass needs it too.
 * Bit 0 (RT_RETRACE_GLOSSY), glossy: the GGX lobe (taken with probability metallic,
 * material.h) is narrow, roughness below 0.4 (alpha below 0.16) and taken at least every fourth
 * path: the indirect light is mostly a sharp reflection, which changes with the view and the
 * normal faster than one sample per scale x scale block follows. Bits 1-3, per channel: an
 * albedo below RT_DEMOD_MIN, where demodulation (demod.h) cannot undo the albedo (a texel of 0
 * leaves that channel's demodulated value 0, not the light arriving). */
#define RT_RETRACE_GLOSSY 1u
RT_FN uint rt_retrace_class(RtGBufferTexel g)
{
    uint c = g.metallic > 0.25f && g.roughness < rt_as_float(0x3ECCCCCDu) ? RT_RETRACE_GLOSSY : 0u; /* 0.4f */
    if (g.albedo[0] < RT_DEMOD_MIN)
        c = c | 2u;
    if (g.albedo[1] < RT_DEMOD_MIN)
        c = c | 4u;
    if (g.albedo[2] < RT_DEMOD_MIN)
        c = c | 8u;
    return c;
}

#endif
