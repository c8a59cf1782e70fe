/* demod.h - the factor the indirect term is demodulated by (indirect.h divides by it, compose.h
 * multiplies by it; material.h explains why). A header of its own, free of buffer accesses, so
 * that compose.h does not pull the scene and material buffers in: a compute shader may have at
 * most 16 active storage blocks. */
#ifndef RT_KERNELS_DEMOD_H
#define RT_KERNELS_DEMOD_H
#include "render_layout.h"
#include "mathx.h"

#define RT_DEMOD_MIN 0.001f

/* max(albedo, RT_DEMOD_MIN) per channel */
RT_FN vec3 rt_demod_factor(vec3 albedo)
{
    return v3_max(albedo, make_vec3(RT_DEMOD_MIN, RT_DEMOD_MIN, RT_DEMOD_MIN));
}

/* The factor of texel g in frame f. With --upsample retrace: the BSDF's directional albedo
 * towards the camera, the expected weight of the primary hit's BSDF sample: (1 - metallic)
 * albedo + metallic E_ggx, E_ggx = albedo A + B with Karis's fit of the GGX/Smith/Schlick
 * split-sum terms A, B in (roughness, n.v) ("Physically Based Shading on Mobile", 2014; n the
 * shading normal, v towards the camera). Not the albedo alone: a metal's reflectance rises at
 * grazing views, so albedo-demodulated values of a dark metal change with the view angle over a
 * few pixels, and a sample near a silhouette stood for its neighbours with half their light
 * (StainedGlassLamp, 320x180, 64 spp at scale 2: 41.4 -> 45.0 dB against the converged image).
 * A function of the texel and the camera alone, so the indirect, re-trace and compose passes
 * compute the same factor for a pixel; a fit, not exact, and it need not be: compose multiplies
 * back what indirect divided by. Every other mode keeps rt_demod_factor(albedo), so their images
 * do not change. */
RT_FN vec3 rt_demod_factor_of(RtFrame f, RtGBufferTexel g)
{
    vec3 a = make_vec3(g.albedo[0], g.albedo[1], g.albedo[2]);
    if (f.upsample != RT_UPSAMPLE_RETRACE)
        return rt_demod_factor(a);
    RT_PRECISE vec3 v =
        rt_normalize3(make_vec3(f.cam_pos[0] - g.pos[0], f.cam_pos[1] - g.pos[1], f.cam_pos[2] - g.pos[2]));
    RT_PRECISE float c = rt_clampf(g.ns[0] * v.x + g.ns[1] * v.y + g.ns[2] * v.z, 0.0f, 1.0f);
    /* Karis's constants, as floats' bits: c0 = (-1, -0.0275, -0.572, 0.022), c1 = (1, 0.0425,
     * 1.04, -0.04), exp2(-9.28 c) = exp(-6.4324 c) */
    RT_PRECISE float r = g.roughness;
    RT_PRECISE float r0 = 1.0f - r;
    RT_PRECISE float r1 = rt_as_float(0x3D2E147Bu) - rt_as_float(0x3CE147AEu) * r;
    RT_PRECISE float r2 = rt_as_float(0x3F851EB8u) - rt_as_float(0x3F126E98u) * r;
    RT_PRECISE float r3 = rt_as_float(0x3CB43958u) * r - rt_as_float(0x3D23D70Au);
    RT_PRECISE float a004 = rt_minf(r0 * r0, rt_exp(rt_negf(rt_as_float(0x40CDD639u) * c))) * r0 + r1;
    RT_PRECISE float sa = r2 - rt_as_float(0x3F851EB8u) * a004;
    RT_PRECISE float sb = r3 + rt_as_float(0x3F851EB8u) * a004;
    RT_PRECISE vec3 fr = make_vec3(a.x * sa + sb, a.y * sa + sb, a.z * sa + sb);
    RT_PRECISE vec3 e = v3_add(v3_scale(a, 1.0f - g.metallic), v3_scale(fr, g.metallic));
    return rt_demod_factor(e);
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

/* retrace: whether the indirect pass leaves g's sample to the re-trace pass (a glossy sample
 * stands for no pixel but its own, and the re-trace pass traces every glossy pixel) */
RT_FN bool rt_retrace_skips_sample(RtFrame f, RtGBufferTexel g)
{
    return rt_frame_retraces(f) && (rt_retrace_class(g) & RT_RETRACE_GLOSSY) != 0u;
}

#endif
