/* intersect.h - the per-ray set-up, the conservative slab test and the watertight ray/triangle
 * test, shared by the C and the GLSL traversal.
 *
 * Denormals: GPUs may flush them to zero, C does not. Values that feed a decision or a later ray
 * (the prepared ray's origin and direction, edge functions, the determinant, t, the barycentrics)
 * are flushed explicitly (rt_ftz), so both sides see the same zeros. Bit identity still assumes
 * no intermediate product underflows (vertex coordinates relative to the ray origin not below
 * about 2^-60 unless zero) and nothing overflows (coordinates below 2^60). */
#ifndef RT_KERNELS_INTERSECT_H
#define RT_KERNELS_INTERSECT_H
#include "numeric.h"

/* A ray prepared for box and triangle tests (in one coordinate system: world, or an instance's
 * object space). Not a buffer struct, so vec3 is fine. */
RT_STRUCT_BEGIN(RtRayPre)
    vec3 org;
    vec3 dir;
    vec3 inv;          /* rt_rcp of each direction component (+-2^64 for +-0) */
    uint kx; uint ky; uint kz; /* Woop et al.: kz = the largest |dir| axis */
    bool zero_axis;    /* some direction component is zero (after flushing): rt_slab's exact case */
    float sx; float sy; float sz; /* the shear: dir[kx]/dir[kz], dir[ky]/dir[kz], 1/dir[kz] */
RT_STRUCT_END(RtRayPre)

RT_FN_FLAT RtRayPre rt_ray_prepare(vec3 org, vec3 dir)
{
    RtRayPre r;
    /* denormal components are flushed here, once, as a GPU would: both tests then see the same
     * ray (a denormal origin inside a zero-width slab would otherwise pass the triangle test,
     * whose products underflow, and fail the box's exact face comparison) */
    r.org = make_vec3(rt_ftz(org.x), rt_ftz(org.y), rt_ftz(org.z));
    r.dir = make_vec3(rt_ftz(dir.x), rt_ftz(dir.y), rt_ftz(dir.z));
    r.inv = make_vec3(rt_rcp(r.dir.x), rt_rcp(r.dir.y), rt_rcp(r.dir.z));
    r.zero_axis = rt_is_tiny(r.dir.x) || rt_is_tiny(r.dir.y) || rt_is_tiny(r.dir.z);
    vec3 ad = v3_abs(r.dir);
    /* ties go to the lower axis, the same in both languages */
    uint kz = 0u;
    if (ad.y > ad.x)
        kz = 1u;
    if (ad.z > v3_get(ad, kz))
        kz = 2u;
    uint kx = kz == 2u ? 0u : kz + 1u;
    uint ky = kx == 2u ? 0u : kx + 1u;
    /* keep the winding: swapping kx and ky when dir[kz] < 0 makes the sheared ray point along
     * +z in a right-handed frame, so the edge functions keep their signs */
    if (v3_get(r.dir, kz) < 0.0f) {
        uint tmp = kx;
        kx = ky;
        ky = tmp;
    }
    r.kx = kx;
    r.ky = ky;
    r.kz = kz;
    RT_PRECISE float rz = v3_get(r.inv, kz);
    RT_PRECISE float sx = v3_get(r.dir, kx) * rz;
    RT_PRECISE float sy = v3_get(r.dir, ky) * rz;
    r.sx = sx;
    r.sy = sy;
    r.sz = rz;
    return r;
}

/* ------------------------------------------------------------------------------ slab test
 * Conservative in the manner of Ize 2013 / pbrt: each slab distance is t = fl(fl(b - o) * r) with
 * r = rt_rcp(d) = (1/d)(1 + rho). With u = 2^-24 and rt_rcp's bound RT_RCP_MAX_ULP = 0.503 ulp,
 * |rho| <= 0.503 * 2^-23 = 1.006 u, so t = t_exact (1 + d1)(1 + rho)(1 + d2), |d1|, |d2| <= u:
 * the relative error is at most 3.006 u + O(u^2). The computed near end tn (a max of such t) is
 * then at most Tn + 3.006 u |Tn| (x -> x (1 +- 3.006 u) is increasing), the far end tf at least
 * Tf - 3.006 u |Tf|, Tn and Tf the exact ends.
 *
 * That covers the box, not the triangle test's own error in t, which is absolute, not relative
 * to t: rt_intersect_tri computes t = sum(e_i s_i) / sum(e_i) with the edge functions e_i all of
 * one sign and s_i = fl(rt_rcp(d_kz) fl(v_i[kz] - o[kz])) = t_i (1 + 3.006 u), t_i the exact
 * parameter at which the ray reaches vertex i's kz plane. A weighted mean with weights of one
 * sign lies in [min s_i, max s_i] whatever the weights' own error; the sum's rounding (gamma_3 of
 * sum |e_i s_i| <= gamma_3 det max|s_i|), det's (gamma_2), rt_rcp's (1.006 u) and the product's
 * (u) add 7.006 u max|s_i|. So the reported t is in [min t_i, max t_i] +- 10.012 u M,
 * M = max|t_i| (+ O(u^2)): near t = 0 on a big triangle that is far more than ulps of t (a ray
 * leaving a surface, a tmin = tmax = t query, equal-t ties decided on a neighbour's t). Every
 * vertex of a triangle in the box lies between the box's kz faces, so M <= K, K = max(|t0|, |t1|)
 * of the box's exact kz slab, computed as mk to 3.006 u.
 *
 * One absolute widening covers both: the interval becomes [tn - P, tf + P] with P = 288 u mk
 * (2^-16 + 2^-19). Whenever the exact interval [Tn, Tf] is not empty, -K <= Tn <= Tf <= K (the kz
 * slab contains it), so the relative error above is at most 3.006 u K, and the reported t of a
 * triangle in the box at most 10.012 u K outside it; with the two roundings of tn - P and
 * tf + P (u (K + P) each) that is under 15 u K of the 288 u K: the rest (x19) is left for the
 * other axes, where the reported t is off the exact hit by the edge-function weights' error
 * times the triangle's extent (well conditioned triangles; slivers and grazing rays beyond that
 * are the documented grazing cases). An empty exact interval can only be accepted, never the
 * other way round, so culling is conservative. This accepts every box that the previous form
 * (a relative factor 1 +- 2^-20 by sign, then 2^-16 mk) accepted: that form accepts only with
 * |tn|, |tf| <= mk (1 + 545 u), where 288 u mk covers its 16 u |t| + 256 u mk plus a rounding;
 * it is one subtraction per end instead of a comparison, a select, a product and a subtraction,
 * on the path from a node's load to the next node's index. Cost: the box keeps at most
 * 2^-16 + 2^-19 of its own kz extent in t more. P is clamped to 2^127 so inf - P never gives NaN
 * (kz slab values overflow only for coordinates beyond the documented 2^60 range); the clamp
 * still exceeds the previous form's widening for every finite mk.
 *
 * Zero (or denormal) direction components: rt_rcp gives +-2^64, finite, so no product is NaN;
 * but an origin exactly on a face would give 0 * 2^64 = 0 instead of an unbounded interval (and
 * a flat box the interval [0, 0]), so such an axis is decided exactly instead: the whole line if
 * lo <= o <= hi (faces included), else nothing. NaN-free for finite bounds and origin; a product
 * may overflow to +-inf (|b - o| * |r| >= 2^128), which only widens or empties as it should. kz
 * (the largest |d| axis) is never such an axis for a usable ray. */
#define RT_SLAB_PAD_BITS 0x37900000u     /* 2^-16 + 2^-19 = 288 u */
#define RT_SLAB_PAD_MAX_BITS 0x7F000000u /* 2^127 */

/* (near, far) of one axis' slab; zero_axis: the ray's flag, so the common ray (no zero
 * component) skips the per-axis test */
RT_FN vec2 rt_slab_axis(float lo, float hi, float o, float d, float inv, bool zero_axis)
{
    RT_PRECISE float t0 = (lo - o) * inv;
    RT_PRECISE float t1 = (hi - o) * inv;
    RT_PRECISE float n = rt_minf(t0, t1);
    RT_PRECISE float f = rt_maxf(t0, t1);
    if (zero_axis && rt_is_tiny(d)) {
        bool inside = lo <= o && o <= hi;
        n = inside ? -rt_inf() : rt_inf();
        f = inside ? rt_inf() : -rt_inf();
    }
    return make_vec2(n, f);
}

RT_FN bool rt_slab(RtRayPre r, vec3 lo, vec3 hi, float tmin, float tmax)
{
    RT_PRECISE vec2 sx = rt_slab_axis(lo.x, hi.x, r.org.x, r.dir.x, r.inv.x, r.zero_axis);
    RT_PRECISE vec2 sy = rt_slab_axis(lo.y, hi.y, r.org.y, r.dir.y, r.inv.y, r.zero_axis);
    RT_PRECISE vec2 sz = rt_slab_axis(lo.z, hi.z, r.org.z, r.dir.z, r.inv.z, r.zero_axis);
    RT_PRECISE float tn = rt_maxf(rt_maxf(sx.x, sy.x), sz.x);
    RT_PRECISE float tf = rt_minf(rt_minf(sx.y, sy.y), sz.y);
    RT_PRECISE vec2 sk = r.kz == 0u ? sx : (r.kz == 1u ? sy : sz);
    RT_PRECISE float mk = rt_maxf(rt_absf(sk.x), rt_absf(sk.y));
    RT_PRECISE float pad = rt_minf(mk * rt_as_float(RT_SLAB_PAD_BITS), rt_as_float(RT_SLAB_PAD_MAX_BITS));
    RT_PRECISE float tnp = tn - pad;
    RT_PRECISE float tfp = tf + pad;
    RT_PRECISE float a = rt_maxf(tnp, tmin);
    RT_PRECISE float b = rt_minf(tfp, tmax);
    return a <= b;
}

/* --------------------------------------------------------------------------- triangle test
 * Woop, Benthin and Wald, "Watertight Ray/Triangle Intersection", JCGT 2013. The vertices are
 * translated to the ray origin and sheared so the ray becomes the +z axis; U, V, W are the 2D edge
 * functions of the edges (v1,v2), (v2,v0), (v0,v1). An edge shared by two triangles gets exactly
 * negated values in its two triangles (the same products, subtracted the other way round), so a
 * ray through an edge or a vertex cannot slip between neighbours. When an edge function is zero
 * (or denormal) all three are recomputed in double: products of two floats are exact in double,
 * so the sign is exact. U, V, W weight v0, v1, v2: p = (U v0 + V v1 + W v2) / det, hence Embree's
 * u = V / det (weight of v1) and v = W / det (weight of v2), p = (1-u-v) v0 + u v1 + v v2.
 *
 * The t range [tmin, tmax] is closed and tested on the returned t = T * rt_rcp(det), not on the
 * paper's T against tmax * det: the scaled test and the rounded t can differ by an ulp, and the
 * closest-hit tie rule (equal t -> lowest (inst, prim)) must only depend on the t that is
 * reported, or the winner of a tie would depend on the order triangles are visited. rt_slab's
 * absolute widening is derived from this t's error bound, so a box is never culled against a t
 * this test reports for a triangle inside it.
 * A hit has a finite t: T * rt_rcp(det) overflows to +-inf for a nearly edge-on triangle far away
 * (T huge, det tiny), which tmax = +inf would otherwise accept. For |det| >= 2^126 (coordinates
 * beyond the documented range) rt_rcp's result would be 0 and t = 0: det is scaled by 1/4 first.
 * t near zero: T = +-0 reports t = +0 (a hit at the origin, whatever det's sign, so never -0 from
 * 0 * negative). T itself is not flushed: a denormal T over a tiny det is an ordinary t (edge
 * functions near 2^-126), and flushing it would report t = 0 far from the origin; that case is
 * outside the bit-identity assumptions above (a GPU may flush T). A non-zero T whose quotient
 * underflows is a t of |t| < 2^-126 with the sign of T * det: a negative one is reported as -0 and
 * counts as below every tmin >= 0 (-0 included), so a ray leaving a surface with tmin = 0 does not
 * see a triangle just behind its origin (IEEE -0 >= 0 would accept it); a positive one is +0.
 * Both faces count (no culling). Returns true on a hit, with tuv = (t, u, v). */
RT_FN_FLAT bool rt_intersect_tri(RtRayPre r, vec3 v0, vec3 v1, vec3 v2, float tmin, float tmax,
                            RT_INOUT(vec3) tuv)
{
    RT_PRECISE vec3 a = v3_sub(v0, r.org);
    RT_PRECISE vec3 b = v3_sub(v1, r.org);
    RT_PRECISE vec3 c = v3_sub(v2, r.org);
    RT_PRECISE float az = v3_get(a, r.kz);
    RT_PRECISE float bz = v3_get(b, r.kz);
    RT_PRECISE float cz = v3_get(c, r.kz);
    RT_PRECISE float ax = v3_get(a, r.kx) - r.sx * az;
    RT_PRECISE float ay = v3_get(a, r.ky) - r.sy * az;
    RT_PRECISE float bx = v3_get(b, r.kx) - r.sx * bz;
    RT_PRECISE float by = v3_get(b, r.ky) - r.sy * bz;
    RT_PRECISE float cx = v3_get(c, r.kx) - r.sx * cz;
    RT_PRECISE float cy = v3_get(c, r.ky) - r.sy * cz;
    RT_PRECISE float eu = rt_ftz(cx * by - cy * bx);
    RT_PRECISE float ev = rt_ftz(ax * cy - ay * cx);
    RT_PRECISE float ew = rt_ftz(bx * ay - by * ax);
    if (rt_is_tiny(eu) || rt_is_tiny(ev) || rt_is_tiny(ew)) {
        RT_PRECISE double cxby = rt_double(cx) * rt_double(by);
        RT_PRECISE double cybx = rt_double(cy) * rt_double(bx);
        RT_PRECISE double axcy = rt_double(ax) * rt_double(cy);
        RT_PRECISE double aycx = rt_double(ay) * rt_double(cx);
        RT_PRECISE double bxay = rt_double(bx) * rt_double(ay);
        RT_PRECISE double byax = rt_double(by) * rt_double(ax);
        eu = rt_ftz(rt_double_to_float(cxby - cybx));
        ev = rt_ftz(rt_double_to_float(axcy - aycx));
        ew = rt_ftz(rt_double_to_float(bxay - byax));
    }
    if ((eu < 0.0f || ev < 0.0f || ew < 0.0f) && (eu > 0.0f || ev > 0.0f || ew > 0.0f))
        return false;
    RT_PRECISE float det = rt_ftz(eu + ev + ew);
    if (det == 0.0f)
        return false;
    RT_PRECISE float saz = r.sz * az;
    RT_PRECISE float sbz = r.sz * bz;
    RT_PRECISE float scz = r.sz * cz;
    RT_PRECISE float tu = eu * saz;
    RT_PRECISE float tuv_ = tu + ev * sbz;
    RT_PRECISE float tt = tuv_ + ew * scz;
    /* rt_rcp is 0 for |det| >= 2^126 (a denormal 1/det): divide by det / 4 instead, then scale
     * back by the exact 1/4; dsc = 1 leaves every other case's bits unchanged */
    RT_PRECISE float dsc = rt_absf(det) >= rt_as_float(0x7E800000u) ? 0.25f : 1.0f;
    RT_PRECISE float rcpdet = rt_rcp(det * dsc);
    RT_PRECISE float tq0 = tt * rcpdet;
    RT_PRECISE float tq = rt_ftz(tq0 * dsc);
    RT_PRECISE float tw = tt == 0.0f ? 0.0f : tq;
    /* Woop's t is a det-weighted average of the vertices' kz-plane distances; on long slivers
     * the weighted terms cancel and t loses ~1e-3 relative (2CylinderEngine, found by the Embree
     * cross-check). The plane equation t = n.(v0 - o) / n.d keeps full precision there; it is
     * used when Woop's sum cancels and it stays inside the vertices' kz range [min, max](s*z), the range Woop's t lies
     * in exactly, so a box that holds the triangle still holds the reported t. */
    /* only where Woop's sum cancels (its terms 16x larger than the result): elsewhere it is
     * the more accurate of the two (and the plane equation is not computed) */
    RT_PRECISE float tsum = rt_absf(tu) + rt_absf(ev * sbz) + rt_absf(ew * scz);
    bool cancels = tsum > 16.0f * rt_absf(tt);
    RT_PRECISE float t = tw;
    if (cancels && tt != 0.0f) {
        RT_PRECISE vec3 n = v3_cross(v3_sub(v1, v0), v3_sub(v2, v0));
        RT_PRECISE float nd = v3_dot(n, r.dir);
        RT_PRECISE float tp = rt_div(v3_dot(n, a), nd);
        RT_PRECISE float zlo = rt_minf(saz, rt_minf(sbz, scz));
        RT_PRECISE float zhi = rt_maxf(saz, rt_maxf(sbz, scz));
        if (nd != 0.0f && rt_isfinite(tp) && tp >= zlo && tp <= zhi)
            t = rt_ftz(tp);
    }
    bool below_zero = rt_as_uint(t) == 0x80000000u; /* a negative t that underflowed */
    if (!(t >= tmin && t <= tmax) || !rt_isfinite(t) || (below_zero && tmin >= 0.0f))
        return false;
    RT_PRECISE float hu0 = ev * rcpdet;
    RT_PRECISE float hv0 = ew * rcpdet;
    /* flushed too: a ray starting on a triangle's edge (a path leaving a concave corner) gives
     * a denormal barycentric there, which a GPU makes 0; the hit point, and the next ray's
     * origin, would then differ (builtin:cornell's floor-wall edge on an H200) */
    RT_PRECISE float hu = rt_ftz(hu0 * dsc);
    RT_PRECISE float hv = rt_ftz(hv0 * dsc);
    RT_DEREF(tuv) = make_vec3(t, hu, hv);
    return true;
}

#endif
