/* intersect.h - the per-ray set-up, the conservative slab test and the watertight ray/triangle
 * test, shared by the C and the GLSL traversal.
 *
 * Denormals: GPUs may flush them to zero, C does not. Values that feed a decision (edge functions,
 * the determinant, t) are flushed explicitly (rt_ftz), so both sides see the same zeros. Bit
 * identity still assumes no intermediate product underflows (vertex coordinates relative to the
 * ray origin not below about 2^-60 unless zero) and nothing overflows (coordinates below 2^60). */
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
    float sx; float sy; float sz; /* the shear: dir[kx]/dir[kz], dir[ky]/dir[kz], 1/dir[kz] */
RT_STRUCT_END(RtRayPre)

/* +-0 for zero and denormal x (what a flushing GPU would produce), x otherwise. */
RT_FN float rt_ftz(float x)
{
    uint u = rt_as_uint(x);
    return (u & 0x7F800000u) == 0u ? rt_as_float(u & 0x80000000u) : x;
}
RT_FN bool rt_is_tiny(float x) { return (rt_as_uint(x) & 0x7F800000u) == 0u; }

RT_FN RtRayPre rt_ray_prepare(vec3 org, vec3 dir)
{
    RtRayPre r;
    r.org = org;
    r.dir = dir;
    r.inv = make_vec3(rt_rcp(dir.x), rt_rcp(dir.y), rt_rcp(dir.z));
    vec3 ad = v3_abs(dir);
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
    if (v3_get(dir, kz) < 0.0f) {
        uint tmp = kx;
        kx = ky;
        ky = tmp;
    }
    r.kx = kx;
    r.ky = ky;
    r.kz = kz;
    RT_PRECISE float rz = v3_get(r.inv, kz);
    RT_PRECISE float sx = v3_get(dir, kx) * rz;
    RT_PRECISE float sy = v3_get(dir, ky) * rz;
    r.sx = sx;
    r.sy = sy;
    r.sz = rz;
    return r;
}

/* ------------------------------------------------------------------------------ slab test
 * Conservative in the manner of Ize 2013 / pbrt: each slab distance is t = fl(fl(b - o) * r) with
 * r = rt_rcp(d) = (1/d)(1 + rho). With u = 2^-24 and rt_rcp's bound RT_RCP_MAX_ULP = 0.503 ulp,
 * |rho| <= 0.503 * 2^-23 = 1.006 u, so t = t_exact (1 + d1)(1 + rho)(1 + d2), |d1|, |d2| <= u:
 * the relative error is at most 3.006 u + O(u^2). Widening the interval by a factor (1 +- P),
 * itself rounded (another u), keeps every exact intersection inside when P >= 4.006 u + O(u^2),
 * i.e. P > 2^-22. RT_SLAB_PAD uses 2^-20 = 16 u: the extra factor 4 covers the triangle test's
 * own error in t, so that a box is not culled against a closest hit whose computed t is a few
 * ulps off (box culling then agrees with brute force for all but grazing near-ties). The widening
 * is applied by sign (tnear moves down, tfar up) so negative tmin works, and by multiplication so
 * +-inf stays +-inf and no inf - inf = NaN can arise.
 * Zero (or denormal) direction components: rt_rcp gives +-2^64, finite, so no product is NaN;
 * but an origin exactly on a face would give 0 * 2^64 = 0 instead of an unbounded interval (and
 * a flat box the interval [0, 0]), so such an axis is decided exactly instead: the whole line if
 * lo <= o <= hi (faces included), else nothing. NaN-free for finite bounds and origin; a product
 * may overflow to +-inf (|b - o| * |r| >= 2^128), which only widens or empties as it should. */
#define RT_SLAB_PAD_DOWN_BITS 0x3F7FFFF0u /* 1 - 2^-20 */
#define RT_SLAB_PAD_UP_BITS 0x3F800008u   /* 1 + 2^-20 */

/* (near, far) of one axis' slab */
RT_FN vec2 rt_slab_axis(float lo, float hi, float o, float d, float inv)
{
    RT_PRECISE float t0 = (lo - o) * inv;
    RT_PRECISE float t1 = (hi - o) * inv;
    RT_PRECISE float n = rt_minf(t0, t1);
    RT_PRECISE float f = rt_maxf(t0, t1);
    if (rt_is_tiny(d)) {
        bool inside = lo <= o && o <= hi;
        n = inside ? -rt_inf() : rt_inf();
        f = inside ? rt_inf() : -rt_inf();
    }
    return make_vec2(n, f);
}

RT_FN bool rt_slab(RtRayPre r, vec3 lo, vec3 hi, float tmin, float tmax)
{
    RT_PRECISE vec2 sx = rt_slab_axis(lo.x, hi.x, r.org.x, r.dir.x, r.inv.x);
    RT_PRECISE vec2 sy = rt_slab_axis(lo.y, hi.y, r.org.y, r.dir.y, r.inv.y);
    RT_PRECISE vec2 sz = rt_slab_axis(lo.z, hi.z, r.org.z, r.dir.z, r.inv.z);
    RT_PRECISE float tn = rt_maxf(rt_maxf(sx.x, sy.x), sz.x);
    RT_PRECISE float tf = rt_minf(rt_minf(sx.y, sy.y), sz.y);
    RT_PRECISE float pdown = rt_as_float(RT_SLAB_PAD_DOWN_BITS);
    RT_PRECISE float pup = rt_as_float(RT_SLAB_PAD_UP_BITS);
    RT_PRECISE float tnp = tn * (tn > 0.0f ? pdown : pup);
    RT_PRECISE float tfp = tf * (tf > 0.0f ? pup : pdown);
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
 * reported, or the winner of a tie would depend on the order triangles are visited.
 * Both faces count (no culling). Returns true on a hit, with tuv = (t, u, v). */
RT_FN bool rt_intersect_tri(RtRayPre r, vec3 v0, vec3 v1, vec3 v2, float tmin, float tmax,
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
    RT_PRECISE float rcpdet = rt_rcp(det);
    RT_PRECISE float t = rt_ftz(tt * rcpdet);
    if (!(t >= tmin && t <= tmax))
        return false;
    RT_PRECISE float hu = ev * rcpdet;
    RT_PRECISE float hv = ew * rcpdet;
    RT_DEREF(tuv) = make_vec3(t, hu, hv);
    return true;
}

#endif
