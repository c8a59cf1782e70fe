/* sampling.h - direction sampling in a local frame whose z axis is the surface normal.
 *
 *   rt_onb_from_normal   Duff et al. 2017, "Building an Orthonormal Basis, Revisited" (branchless,
 *                        continuous except at n.z = -0 / +0, where copysign picks a side)
 *   rt_sample_cosine     cosine-weighted hemisphere, pdf cos(theta) / pi (Malley's method)
 *   rt_sample_ggx_vndf   Heitz 2018, "Sampling the GGX Distribution of Visible Normals" (JCGT 7(4))
 *   rt_ggx_*             the GGX (Trowbridge-Reitz) NDF and Smith's masking for it, alpha = the
 *                        width parameter (material.h passes roughness^2)
 * All trigonometry is rt_cos_sin_2pi; square roots and divisions are numeric.h's. */
#ifndef RT_KERNELS_SAMPLING_H
#define RT_KERNELS_SAMPLING_H
#include "prelude.h"
#include "numeric.h"
#include "mathx.h"

#define RT_PI 3.14159274f
#define RT_INV_PI 0.318309873f

RT_STRUCT_BEGIN(RtOnb)
    vec3 t;
    vec3 b;
    vec3 n;
RT_STRUCT_END(RtOnb)

RT_FN RtOnb rt_onb_from_normal(vec3 n)
{
    RT_PRECISE float sgn = rt_copysignf(1.0f, n.z);
    RT_PRECISE float a = rt_negf(rt_rcp(sgn + n.z));
    RT_PRECISE float b = n.x * n.y * a;
    RT_PRECISE float sx = sgn * n.x;
    RT_PRECISE vec3 t = make_vec3(1.0f + sx * n.x * a, sgn * b, rt_negf(sx));
    RT_PRECISE vec3 bt = make_vec3(b, sgn + n.y * n.y * a, rt_negf(n.y));
    RtOnb o;
    o.t = t;
    o.b = bt;
    o.n = n;
    return o;
}

RT_FN vec3 rt_onb_to_world(RtOnb o, vec3 v)
{
    return v3_add(v3_add(v3_scale(o.t, v.x), v3_scale(o.b, v.y)), v3_scale(o.n, v.z));
}

RT_FN vec3 rt_onb_to_local(RtOnb o, vec3 v)
{
    return make_vec3(v3_dot(v, o.t), v3_dot(v, o.b), v3_dot(v, o.n));
}

/* Cosine-weighted direction in the local hemisphere z >= 0 from u1, u2 in [0, 1). */
RT_FN vec3 rt_sample_cosine(float u1, float u2)
{
    RT_PRECISE float r = rt_sqrt(u1);
    vec2 cs = rt_cos_sin_2pi(u2);
    RT_PRECISE float z = rt_sqrt(rt_maxf(0.0f, 1.0f - u1));
    RT_PRECISE vec3 l = make_vec3(r * cs.x, r * cs.y, z);
    return l;
}

RT_FN float rt_pdf_cosine(vec3 l)
{
    RT_PRECISE float p = rt_maxf(l.z, 0.0f) * RT_INV_PI;
    return p;
}

/* GGX NDF D(h) for a local half vector h (unit). */
RT_FN float rt_ggx_d(vec3 h, float alpha)
{
    RT_PRECISE float a2 = alpha * alpha;
    RT_PRECISE float xy = h.x * h.x + h.y * h.y;
    RT_PRECISE float k = rt_div(xy, a2) + h.z * h.z;
    RT_PRECISE float den = RT_PI * a2 * k * k;
    RT_PRECISE float d = rt_rcp(den);
    return d;
}

/* Smith's Lambda for GGX: (sqrt(1 + alpha^2 tan^2 theta) - 1) / 2; 0 at the pole. */
RT_FN float rt_ggx_lambda(vec3 v, float alpha)
{
    RT_PRECISE float z2 = v.z * v.z;
    RT_PRECISE float xy = v.x * v.x + v.y * v.y;
    if (!(z2 > 0.0f))
        return rt_inf();
    RT_PRECISE float a2t2 = alpha * alpha * rt_div(xy, z2);
    RT_PRECISE float lambda = 0.5f * (rt_sqrt(1.0f + a2t2) - 1.0f);
    return lambda;
}

RT_FN float rt_ggx_g1(vec3 v, float alpha)
{
    RT_PRECISE float g = rt_rcp(1.0f + rt_ggx_lambda(v, alpha));
    return g;
}

/* A visible normal for the local view direction v (v.z > 0) from u1, u2 in [0, 1). */
RT_FN vec3 rt_sample_ggx_vndf(vec3 v, float alpha, float u1, float u2)
{
    /* the view direction in the hemisphere configuration (alpha = 1) */
    RT_PRECISE vec3 vh = rt_normalize3(make_vec3(alpha * v.x, alpha * v.y, v.z));
    RT_PRECISE float lensq = vh.x * vh.x + vh.y * vh.y;
    RT_PRECISE vec3 t1 = make_vec3(1.0f, 0.0f, 0.0f);
    if (lensq > 0.0f)
        t1 = v3_scale(make_vec3(rt_negf(vh.y), vh.x, 0.0f), rt_rsqrt(lensq));
    RT_PRECISE vec3 t2 = v3_cross(vh, t1);
    /* a point on the disk, warped towards the visible half */
    RT_PRECISE float r = rt_sqrt(u1);
    vec2 cs = rt_cos_sin_2pi(u2);
    RT_PRECISE float p1 = r * cs.x;
    RT_PRECISE float p2r = r * cs.y;
    RT_PRECISE float s = 0.5f * (1.0f + vh.z);
    RT_PRECISE float p2 = (1.0f - s) * rt_sqrt(rt_maxf(0.0f, 1.0f - p1 * p1)) + s * p2r;
    RT_PRECISE float pz = rt_sqrt(rt_maxf(0.0f, 1.0f - p1 * p1 - p2 * p2));
    RT_PRECISE vec3 nh = v3_add(v3_add(v3_scale(t1, p1), v3_scale(t2, p2)), v3_scale(vh, pz));
    /* back to the ellipsoid configuration */
    RT_PRECISE vec3 ne = make_vec3(alpha * nh.x, alpha * nh.y, rt_maxf(0.0f, nh.z));
    RT_PRECISE vec3 m = rt_normalize3(ne);
    return m;
}

/* mirror v about the unit normal h: 2 (v.h) h - v */
RT_FN vec3 rt_reflect_about(vec3 v, vec3 h)
{
    RT_PRECISE float s = 2.0f * v3_dot(v, h);
    RT_PRECISE vec3 l = v3_sub(v3_scale(h, s), v);
    return l;
}

/* pdf (solid angle) of the reflected direction l when h is drawn by rt_sample_ggx_vndf for v:
 * D_v(h) / (4 v.h) with D_v(h) = G1(v) max(0, v.h) D(h) / v.z. */
RT_FN float rt_pdf_ggx_vndf_reflect(vec3 v, vec3 l, float alpha)
{
    RT_PRECISE vec3 h = rt_normalize3(v3_add(v, l));
    RT_PRECISE float vh = v3_dot(v, h);
    if (!(vh > 0.0f) || !(v.z > 0.0f) || !(h.z > 0.0f))
        return 0.0f;
    RT_PRECISE float dv = rt_div(rt_ggx_g1(v, alpha) * vh * rt_ggx_d(h, alpha), v.z);
    RT_PRECISE float vh4 = 4.0f * vh;
    RT_PRECISE float p = rt_div(dv, vh4);
    return p;
}

#endif
