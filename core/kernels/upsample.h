/* upsample.h - the indirect term from low to full resolution, separably: rows, then columns.
 *
 * Geometry: low-res sample i along an axis sits at full-res coordinate X_i = i * scale (it
 * continued the G-buffer sample there, indirect.h). A full-res coordinate x takes the samples
 * with |x - X_i| <= W, W = max(radius, scale), in increasing i.
 *   rows pass, output (x, ly) over width x lo_height: samples RT_LOWRES(lx, ly); the pass is
 *     guided by the full-res G-buffer at (x, ly*scale) (the row the low-res row continued), and
 *     sample lx by the G-buffer at its own position (lx*scale, ly*scale);
 *   cols pass, output (x, y) over width x height: samples RT_ROWS(x, ly); guided by the G-buffer
 *     at (x, y), sample ly by the G-buffer at (x, ly*scale), the guide its rows pass used.
 *
 * Rules common to the modes:
 * - an interpolator, not a filter: a pixel on a sample's own position (d = 0) takes that sample
 *   unchanged when it is valid, so every mode is the identity at scale 1;
 * - misses never mix with hits: a target whose guide is a miss gives (0, 0, 0, 0) (compose adds
 *   only the environment there); a sample is valid when its w is > 0 (indirect.h: 1 for a hit)
 *   and its guide is a hit; invalid samples get no weight;
 * - output w = 1 when valid data was found, 0 otherwise;
 * - fallback when all weights vanish (or underflow): the nearest valid sample (ties: lower i);
 *   none in the window: (0, 0, 0, 0).
 * Modes (RT_UPSAMPLE_*):
 *   nearest          the fallback alone: the nearest valid sample (x / scale when valid)
 *   bilinear         tent weights scale - |x - X_i| for |x - X_i| < scale
 *   joint-bilateral  f(d) g(p, q) with the paper's spatial kernel f(d) = exp(-(2d/s)^2), s =
 *                    sigma_spatial in full-res pixels, d = |x - X_i|, and the range term
 *                      g = exp(-((z_p - z_q) / (sigma_depth z_p))^2) * max(0, n_p . n_q)^k,
 *                    k = sigma_normal rounded to an integer, z the view depth, n the shading
 *                    normal. The paper prints g = |z_p - z_q| (n_p . n_q), which GROWS with the
 *                    depth difference (it would prefer samples across an edge) and is 0 for
 *                    equal depths: it cannot be meant. Ours is 1 on a smooth surface and falls
 *                    off across a depth discontinuity (relative depth, so the tolerance scales
 *                    with distance like the depth step between neighbouring pixels does) and
 *                    across a crease (normals).
 * Those three are interpolators. One mode adds a re-trace pass after them (a filter of the
 * upsampled image, no longer the identity where it acts):
 *   retrace          joint-bilateral, then every full-res pixel that too few low-res samples
 *                    of its cell agree with (the up to 2x2 samples X_i <= x < X_i + scale
 *                    around it, per axis; rt_retrace_needed) is path traced again at full
 *                    resolution with spp / scale^2 paths (at least 1: the path count per full-res
 *                    pixel the low-res pass spent) and that estimate replaces the upsampled one.
 *                    "Agree": same class (rt_retrace_class, demod.h: glossy, albedo channels
 *                    demodulation cannot undo), the pixel on the sample's tangent plane, and the
 *                    range weights of the two steps that carry the sample to the pixel (sample
 *                    to the rows pass's guide, guide to pixel) multiplying to at least
 *                    RT_RETRACE_MIN_RANGE; a pixel between samples needs two (with at least
 *                    RT_RETRACE_PAIR_PATHS re-trace paths, else one), one on a sample's
 *                    row or column one; a glossy pixel (a sharp reflection, which no nearby
 *                    sample stands for) is always re-traced. In the rows and columns passes a
 *                    sample of another class gets no weight. Those are the pixels
 *                    joint-bilateral fills from another surface (an edge, a thin object, a
 *                    crease) or from one sample alone, where its bias does not fall with more
 *                    samples. The re-traced paths use pixel index y * width + x and seed f.seed ^
 *                    RT_RETRACE_SEED_XOR, so they do not repeat a low-res pixel's random numbers.
 *                    A pixel on a valid sample's own position is never re-traced. Glossy
 *                    samples stand for no other pixel, so the indirect pass does not trace them
 *                    (w = 0, indirect.h) and their own pixels are re-traced like every glossy
 *                    pixel: a glossy region costs spp / scale^2 paths a pixel, as at scale 1,
 *                    not that plus the low-res paths. The mode also demodulates by the BSDF's
 *                    directional albedo rather than the albedo alone (rt_demod_factor_of,
 *                    demod.h). The pass is in retrace.h (it needs the path tracer; the
 *                    interpolators do not). */
#ifndef RT_KERNELS_UPSAMPLE_H
#define RT_KERNELS_UPSAMPLE_H
#include "render_layout.h"
#include "mathx.h"
#include "demod.h"


RT_FN bool rt_gbuf_is_hit(RtGBufferTexel g) { return g.inst != RT_INVALID_ID; }

RT_FN float rt_upsample_spatial(RtFrame f, uint d)
{
    RT_PRECISE float a = rt_div(2.0f * rt_uint_to_float(d), f.sigma_spatial);
    RT_PRECISE float e = rt_negf(a * a);
    RT_PRECISE float r = rt_exp(e);
    return r;
}

RT_FN float rt_upsample_range(RtFrame f, RtGBufferTexel p, RtGBufferTexel q)
{
    RT_PRECISE float dz = p.depth - q.depth;
    RT_PRECISE float tol = f.sigma_depth * p.depth;
    RT_PRECISE float a = tol > 0.0f ? rt_div(dz, tol) : (dz == 0.0f ? 0.0f : 1.0e4f);
    RT_PRECISE float nd = p.ns[0] * q.ns[0] + p.ns[1] * q.ns[1] + p.ns[2] * q.ns[2];
    RT_PRECISE float k = rt_maxf(f.sigma_normal, 0.0f) + 0.5f;
    RT_PRECISE float e = rt_negf(a * a);
    RT_PRECISE float g = rt_exp(e) * rt_powu(rt_maxf(nd, 0.0f), rt_float_to_uint(rt_minf(k, 1024.0f)));
    return g;
}

/* retrace (rt_retrace_needed): whether p lies on q's tangent plane, within RT_RETRACE_PLANE of p's depth. The range
 * term's relative depth tolerance (10 %) is far wider than the depth steps of small detail seen
 * from afar (a window recess, a step between two instances); the plane distance is 0 for any
 * two points of one flat surface, however oblique. */
#define RT_RETRACE_PLANE rt_as_float(0x3B03126Fu) /* 0.002f */
RT_FN bool rt_retrace_on_plane(RtGBufferTexel p, RtGBufferTexel q)
{
    RT_PRECISE float dx = p.pos[0] - q.pos[0];
    RT_PRECISE float dy = p.pos[1] - q.pos[1];
    RT_PRECISE float dz = p.pos[2] - q.pos[2];
    RT_PRECISE float a = q.ng[0] * dx;
    RT_PRECISE float b = a + q.ng[1] * dy;
    RT_PRECISE float pd = b + q.ng[2] * dz;
    RT_PRECISE float tol = RT_RETRACE_PLANE * p.depth;
    return rt_absf(pd) <= tol;
}

RT_FN float rt_upsample_weight(RtFrame f, RtGBufferTexel p, RtGBufferTexel q, uint d)
{
    RT_PRECISE float w = 0.0f;
    if (f.upsample == RT_UPSAMPLE_RETRACE && rt_retrace_class(p) != rt_retrace_class(q))
        return w;
    if (f.upsample == RT_UPSAMPLE_BILINEAR && d < f.scale)
        w = rt_uint_to_float(f.scale - d);
    if ((f.upsample == RT_UPSAMPLE_JOINT_BILATERAL || f.upsample == RT_UPSAMPLE_RETRACE) && d <= f.radius)
        w = rt_ftz(rt_upsample_spatial(f, d) * rt_upsample_range(f, p, q));
    return w;
}

RT_FN vec4 rt_upsample_normalize(vec4 acc, float wsum)
{
    RT_PRECISE float r = rt_rcp(wsum);
    RT_PRECISE vec4 n = make_vec4(acc.x * r, acc.y * r, acc.z * r, 1.0f);
    return n;
}

RT_FN float rt_wsum_add(float a, float b)
{
    RT_PRECISE float r = a + b;
    return r;
}

/* One 1-D pass. rows: output (t, line) from RT_LOWRES row 'line'; otherwise output
 * (line, t) from RT_ROWS column 'line'. */
RT_FN vec4 rt_upsample_1d(RT_KG kg, RtFrame f, bool rows, uint t, uint line)
{
    uint full = rows ? f.width : f.height;
    uint n = rows ? f.lo_width : f.lo_height;
    uint gx = rows ? t : line;
    uint gy = rows ? line * f.scale : t;
    RtGBufferTexel p = RT_GBUF(kg, gy * f.width + gx);
    vec4 zero = make_vec4(0.0f, 0.0f, 0.0f, 0.0f);
    if (!rt_gbuf_is_hit(p) || n == 0u || full == 0u)
        return zero;
    uint win = rt_maxu(f.radius, f.scale);
    uint i_lo = t > win ? (t - win + f.scale - 1u) / f.scale : 0u;
    uint i_hi = rt_minu((t + win) / f.scale, n - 1u);
    vec4 acc = zero;
    float wsum = 0.0f;
    vec4 nearest = zero;
    uint nearest_d = 0xFFFFFFFFu;
    for (uint i = i_lo; i <= i_hi; ++i) {
        uint pos = i * f.scale;
        uint d = pos > t ? pos - t : t - pos;
        vec4 s = rows ? RT_LOWRES(kg, line * f.lo_width + i) : RT_ROWS(kg, i * f.width + line);
        RtGBufferTexel q = rows ? RT_GBUF(kg, gy * f.width + pos) : RT_GBUF(kg, pos * f.width + gx);
        if (!(s.w > 0.0f) || !rt_gbuf_is_hit(q))
            continue;
        if (d == 0u)
            return make_vec4(s.x, s.y, s.z, 1.0f);
        if (d < nearest_d) {
            nearest_d = d;
            nearest = make_vec4(s.x, s.y, s.z, 1.0f);
        }
        float w = rt_upsample_weight(f, p, q, d);
        if (w > 0.0f) {
            acc = rt_v4_madd(acc, s, w);
            wsum = rt_wsum_add(wsum, w);
        }
    }
    if (wsum > 0.0f)
        return rt_upsample_normalize(acc, wsum);
    return nearest;
}

RT_FN vec4 rt_upsample_rows_pixel(RT_KG kg, RtFrame f, uint x, uint ly)
{
    return rt_upsample_1d(kg, f, true, x, ly);
}

RT_FN vec4 rt_upsample_cols_pixel(RT_KG kg, RtFrame f, uint x, uint y)
{
    return rt_upsample_1d(kg, f, false, y, x);
}

#endif
