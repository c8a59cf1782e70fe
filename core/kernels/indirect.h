/* indirect.h - the indirect illumination pass: the paper's I = A I' + E, pure path tracing.
 *
 * Low-resolution pixel (lx, ly) continues the G-buffer sample at (lx*scale, ly*scale) (its
 * primary hit is re-resolved from the texel's (inst, prim, barycentrics), no second trace).
 * f.spp paths, each of at most B = f.bounces surface interactions after the primary hit: at each
 * vertex the BSDF (material.h) picks a direction and a weight, the ray is spawned (spawn.h) and
 * the emission of the surface it reaches (or the environment, ending the path) is added with the
 * path's throughput. So B = 0 gives 0 (the image is the G-buffer's emission only) and B = 1
 * gives the emission of the surfaces (or env) seen from the primary hit after one bounce.
 * No Russian roulette (bounce counts mean what they say).
 *
 * Next-event estimation (f.flags & RT_FRAME_NEE, light.h): at every vertex b, before its BSDF
 * sample, one emitter point is sampled and added with the throughput so far and its MIS weight;
 * emission that a BSDF sample then hits is weighted by w_b (rt_nee_bsdf_weight) instead of 1.
 * A path of B bounces thus still ends with light that left an emitter B interactions after the
 * primary hit. Without the flag the code and its random numbers are exactly the pure path
 * tracer's (light.h's dimensions are used only by the light samples).
 *
 * Random numbers (rng.h): pixel = ly * lo_width + lx, sample = path index, bounce = the vertex
 * (0: the primary hit), dimensions RT_DIM_LOBE, RT_DIM_DIR_U, RT_DIM_DIR_V; seed = f.seed.
 *
 * DEMODULATED: the first weight (the primary hit's BSDF sample weight, base colour for Lambert
 * and F G2/G1 for the metal lobe) is divided per channel by rt_demod_factor_of(f, texel) =
 * max(albedo, RT_DEMOD_MIN) (demod.h; with --upsample retrace the directional albedo), and
 * compose.h multiplies by the same factor of the same G-buffer texel: at scale 1 the composed
 * image is the un-demodulated estimate up to rounding, and at scale 2 texture detail of the
 * primary hit stays at full resolution.
 * Result: rgb = the mean over paths, w = 1 (a hit, valid for upsampling) or 0 (primary miss, or
 * with --upsample retrace a glossy hit, which the re-trace pass traces at full resolution).
 *
 * Sample ranges: rt_indirect_chunk runs paths [s_begin, s_end) on top of acc (the rgb sum of the
 * paths before s_begin; zero when s_begin = 0) and returns that running sum, or the mean once
 * s_end = f.spp. The sum is carried in float32 exactly as the one loop of rt_indirect_pixel
 * carries it, so any split of [0, spp) gives the same bits. The GL backend splits where a driver
 * limits the work of one invocation (llvmpipe's loop budget: core/kernels/loop_guard.h).
 *
 * Path log (empty by default; GLSL defines them only in the step-log variant, debug_log.h): RT_PATH_SCATTER(s, b, sp, ul, bs, w,
 * thr) after vertex b of path s sampled its BSDF (sp the vertex, ul the lobe number, bs the
 * sample, w its weight as applied, thr the throughput after it), RT_PATH_SEGMENT(s, b, ray, hit,
 * le, radiance) after the ray leaving that vertex was traced (le: the emission, MIS-weighted with
 * RT_FRAME_NEE, or environment it brought back, radiance: the path's sum so far), RT_PATH_END(s, radiance) after path s. Define
 * them before including this header to print one pixel's paths (apps/cmd_pixel.c).
 *
 * No RT_PRECISE locals here: every operation is inside an RT_PRECISE helper (v3_*, rt_div, ...),
 * and glslang's precise propagation through these loop-carried values takes exponential memory
 * (a precise local in the path loop exhausted 4 GiB in glslangValidator 12). */
#ifndef RT_KERNELS_INDIRECT_H
#define RT_KERNELS_INDIRECT_H
#include "render_layout.h"
#include "traverse.h"
#include "rng.h"
#include "camera.h"
#include "material.h"
#include "spawn.h"
#include "gbuffer.h"
#include "light.h"
#include "stats_aov.h"

/* RT_INDIRECT_NEE (default 1): 0 compiles the light samples out. The GL backend builds the pass
 * that way for frames without RT_FRAME_NEE (and a second program only when one has it): with
 * them in, llvmpipe took 3x as long to compile the pass and ran it 15 % slower. */
#ifndef RT_INDIRECT_NEE
#define RT_INDIRECT_NEE 1
#endif
#ifndef RT_PATH_SCATTER
#define RT_PATH_SCATTER(s, b, sp, ul, bs, w, thr)
#endif
#ifndef RT_PATH_SEGMENT
#define RT_PATH_SEGMENT(s, b, ray, hit, le, radiance)
#endif
#ifndef RT_PATH_END
#define RT_PATH_END(s, radiance)
#endif

RT_FN vec4 rt_indirect_chunk(RT_KG kg, RtFrame f, uint lx, uint ly, uint s_begin, uint s_end, vec4 acc)
{
    uint x = rt_minu(lx * f.scale, f.width - 1u);
    uint y = rt_minu(ly * f.scale, f.height - 1u);
    RtGBufferTexel g = RT_GBUF(kg, y * f.width + x);
    if (g.inst == RT_INVALID_ID)
        return make_vec4(0.0f, 0.0f, 0.0f, 0.0f);
    /* --upsample retrace gives a glossy sample weight only for glossy pixels, and re-traces every
     * glossy pixel: its paths would reach no pixel. The re-trace pass traces this pixel too. */
    if (rt_retrace_skips_sample(f, g))
        return make_vec4(0.0f, 0.0f, 0.0f, 0.0f);
    if (f.bounces == 0u)
        return make_vec4(0.0f, 0.0f, 0.0f, 1.0f);
    RtRay cam = rt_camera_ray(f, x, y);
    RtShadePoint sp0 = rt_shade_hit(kg, cam, rt_gbuffer_hit(g));
    vec3 wo0 = v3_neg(rt_normalize3(cam.dir));
    vec3 demod = rt_demod_factor_of(f, g);
    vec3 env = make_vec3(f.env[0], f.env[1], f.env[2]);
    uint pixel = ly * f.lo_width + lx;
#if RT_INDIRECT_NEE
    bool nee = (f.flags & RT_FRAME_NEE) != 0u;
#else
    bool nee = false;
#endif
    vec3 sum = make_vec3(acc.x, acc.y, acc.z);
    for (uint s = s_begin; s < s_end; ++s) {
        RtShadePoint sp = sp0;
        vec3 wo = wo0;
        uint from_inst = g.inst;
        uint from_prim = g.prim;
        vec3 thr = make_vec3(1.0f, 1.0f, 1.0f);
        vec3 radiance = make_vec3(0.0f, 0.0f, 0.0f);
        for (uint b = 0u; b < f.bounces; ++b) {
            RtTraceStats st = rt_aov_zero(); /* what vertex b traces (stats_aov.h) */
            if (nee) {
                vec3 c = rt_nee_sample(kg, f, sp, wo, pixel, s, b, RT_REF(st));
                if (b == 0u)
                    c = make_vec3(rt_div(c.x, demod.x), rt_div(c.y, demod.y), rt_div(c.z, demod.z));
                radiance = v3_add(radiance, v3_mul(thr, c));
            }
            float ul = rt_rng_float(pixel, s, b, RT_DIM_LOBE, f.seed);
            float u1 = rt_rng_float(pixel, s, b, RT_DIM_DIR_U, f.seed);
            float u2 = rt_rng_float(pixel, s, b, RT_DIM_DIR_V, f.seed);
            RtBsdfSample bs = rt_bsdf_sample(sp.surf, sp.ns, sp.ng, wo, ul, u1, u2);
            vec3 w = bs.weight;
            if (b == 0u)
                w = make_vec3(rt_div(w.x, demod.x), rt_div(w.y, demod.y), rt_div(w.z, demod.z));
            thr = v3_mul(thr, w);
            RT_PATH_SCATTER(s, b, sp, ul, bs, w, thr);
            if (!(v3_max_comp(thr) > 0.0f)) {
                rt_aov_vertex(kg, f, pixel, b, st);
                break;
            }
            RtRay ray = rt_spawn_ray(sp.pos, sp.err, sp.ng, bs.dir);
            RtHit hit = rt_trace_spawned(kg, ray, from_inst, from_prim, RT_REF(st));
            rt_aov_vertex(kg, f, pixel, b, st);
            if (hit.inst == RT_INVALID_ID) {
                radiance = v3_add(radiance, v3_mul(thr, env));
                RT_PATH_SEGMENT(s, b, ray, hit, env, radiance);
                break;
            }
            RtShadePoint prev = sp;
            sp = rt_shade_hit(kg, ray, hit);
            vec3 le = sp.surf.emission;
            if (nee && v3_max_comp(le) > 0.0f) {
                float pdf_b = rt_bsdf_eval(prev.surf, prev.ns, prev.ng, wo, bs.dir).pdf;
                le = v3_scale(le, rt_nee_bsdf_weight(kg, f, hit.inst, hit.prim, pdf_b, hit.t, v3_dot(sp.ng, bs.dir)));
            }
            radiance = v3_add(radiance, v3_mul(thr, le));
            RT_PATH_SEGMENT(s, b, ray, hit, le, radiance);
            wo = v3_neg(bs.dir);
            from_inst = hit.inst;
            from_prim = hit.prim;
        }
        RT_PATH_END(s, radiance);
        sum = v3_add(sum, radiance);
    }
    if (s_end < f.spp)
        return make_vec4(sum.x, sum.y, sum.z, 1.0f);
    vec3 mean = v3_scale(sum, rt_rcp(rt_uint_to_float(f.spp)));
    return make_vec4(mean.x, mean.y, mean.z, 1.0f);
}

RT_FN vec4 rt_indirect_pixel(RT_KG kg, RtFrame f, uint lx, uint ly)
{
    return rt_indirect_chunk(kg, f, lx, ly, 0u, f.spp, make_vec4(0.0f, 0.0f, 0.0f, 0.0f));
}

#endif
