/* mathx.h - the few transcendental functions the render kernels need, built only from +, -, *,
 * comparisons and bit operations, so C and GLSL compute them bit for bit alike (GLSL's exp, sin,
 * cos and pow have implementation-defined precision; libm's differ between libc versions).
 * Division and square roots go through numeric.h (rt_rcp, rt_div, rt_sqrt, rt_rsqrt).
 *
 *   rt_floorf          exact (integer-valued floats are exact below 2^24; above, x is integral)
 *   rt_exp             Cody-Waite reduction to |r| <= ln2/2, degree-7 Taylor; relative error
 *                      < 2e-7 on [-87, 88]; 0 below -87 (no subnormals), +inf above 88
 *   rt_cos_sin_2pi     cos and sin of 2*pi*u: reduction to quarter turns is exact, then Taylor
 *                      polynomials on [-pi/4, pi/4]; absolute error < 3e-7
 *   rt_powu            x^n by repeated squaring (integer n)
 *   sRGB               8-bit decode and encode by tables of exact float literals: srgb_tables.h,
 *                      generated once by tools/gen_srgb_tables.py (committed) */
#ifndef RT_KERNELS_MATHX_H
#define RT_KERNELS_MATHX_H
#include "prelude.h"
#include "numeric.h"
#include "srgb_tables.h"

RT_FN float rt_floorf(float x)
{
    /* |x| >= 2^23 (and inf, NaN): already integral; converting would overflow the int */
    if (!(rt_absf(x) < 8388608.0f))
        return x;
    RT_PRECISE float t = rt_int_to_float(rt_float_to_int(x)); /* toward zero */
    RT_PRECISE float r = t > x ? t - 1.0f : t;
    return r;
}

/* x - floor(x), in [0, 1) (exact) */
RT_FN float rt_fractf(float x)
{
    RT_PRECISE float f = x - rt_floorf(x);
    return f < 1.0f ? f : 0.0f;
}

RT_FN float rt_exp(float x)
{
    if (x < -87.0f)
        return 0.0f;
    if (x > 88.0f)
        return rt_inf();
    if (rt_isnan(x))
        return x;
    RT_PRECISE float t = x * 1.44269502f; /* log2(e) */
    RT_PRECISE float kf = rt_int_to_float(rt_float_to_int(t < 0.0f ? t - 0.5f : t + 0.5f));
    /* ln2 split in a high part with 11 significant bits (kf * hi is exact for |k| <= 2^12) and
     * the rest, so r is accurate to the last bit */
    RT_PRECISE float r0 = x - kf * 0.693145751953125f;
    RT_PRECISE float r = r0 - kf * 1.42860677e-06f;
    RT_PRECISE float p = r * 1.98412698e-04f + 1.38888889e-03f;
    p = p * r + 8.33333333e-03f;
    p = p * r + 4.16666667e-02f;
    p = p * r + 1.66666667e-01f;
    p = p * r + 0.5f;
    p = p * r + 1.0f;
    p = p * r + 1.0f;
    /* 2^k, k in [-126, 127]: build the exponent field directly */
    RT_PRECISE float scale = rt_as_float(rt_float_to_uint(kf + 127.0f) << 23u);
    RT_PRECISE float e = p * scale;
    return rt_ftz(e); /* x in [-87, -86]: a denormal, which a GPU makes 0 */
}

/* (cos, sin) of 2*pi*u for any finite u. */
RT_FN vec2 rt_cos_sin_2pi(float u)
{
    RT_PRECISE float t = rt_fractf(u) * 4.0f;        /* quarter turns in [0, 4), exact */
    RT_PRECISE float q = rt_floorf(t + 0.5f);         /* nearest quarter, 0..4 */
    RT_PRECISE float f = t - q;                       /* [-0.5, 0.5], exact (Sterbenz) */
    RT_PRECISE float a = f * 1.57079637f;             /* [-pi/4, pi/4] */
    RT_PRECISE float a2 = a * a;
    RT_PRECISE float sp = a2 * 2.75573192e-06f - 1.98412698e-04f;
    sp = sp * a2 + 8.33333333e-03f;
    sp = sp * a2 - 1.66666667e-01f;
    RT_PRECISE float s_a = sp * a2;
    RT_PRECISE float s = a + a * s_a;
    RT_PRECISE float cp = a2 * -2.75573192e-07f + 2.48015873e-05f;
    cp = cp * a2 - 1.38888889e-03f;
    cp = cp * a2 + 4.16666667e-02f;
    cp = cp * a2 - 0.5f;
    RT_PRECISE float c = cp * a2 + 1.0f;
    uint quadrant = rt_float_to_uint(q) & 3u;
    if (quadrant == 0u)
        return make_vec2(c, s);
    if (quadrant == 1u)
        return make_vec2(rt_negf(s), c);
    if (quadrant == 2u)
        return make_vec2(rt_negf(c), rt_negf(s));
    return make_vec2(s, rt_negf(c));
}

RT_FN float rt_powu(float x, uint n)
{
    RT_PRECISE float r = 1.0f;
    RT_PRECISE float b = x;
    uint e = n;
    while (e != 0u) {
        if ((e & 1u) != 0u)
            r = r * b;
        b = b * b;
        e = e >> 1u;
    }
    return rt_ftz(r); /* once a product underflows C and a GPU differ only in denormals, which this makes 0 */
}

/* sRGB EOTF of an 8-bit code, and code / 255, both correctly rounded. */
RT_FN float rt_srgb8_to_linear(uint c) { return rt_srgb8_table[c & 255u]; }
RT_FN float rt_unorm8_to_float(uint c) { return rt_unorm8_table[c & 255u]; }

/* The 8-bit sRGB code of a linear value: clamp to [0, 1] (NaN -> 0), then round(255 * OETF(x))
 * evaluated exactly: the number of thresholds EOTF((k + 0.5) / 255) that x reaches, found by an
 * 8-step binary search. */
RT_FN uint rt_linear_to_srgb8(float x)
{
    RT_PRECISE float c = rt_clampf(x, 0.0f, 1.0f);
    uint lo = 0u;
    for (uint stride = 128u; stride > 0u; stride = stride >> 1u) {
        if (c >= rt_srgb8_threshold_table[lo + stride - 1u])
            lo = lo + stride;
    }
    return lo;
}

/* vector helpers on top of numeric.h */
RT_FN float rt_length3(vec3 v) { return rt_sqrt(v3_dot(v, v)); }
/* v / |v|; the zero vector stays zero (no NaN) */
RT_FN vec3 rt_normalize3(vec3 v)
{
    RT_PRECISE float d = v3_dot(v, v);
    if (!(d > 0.0f))
        return make_vec3(0.0f, 0.0f, 0.0f);
    return v3_scale(v, rt_rsqrt(d));
}
RT_FN vec3 rt_lerp3(vec3 a, vec3 b, float t)
{
    return v3_add(a, v3_scale(v3_sub(b, a), t));
}
/* acc + a * w, componentwise; a product that underflows counts 0, as on a GPU */
RT_FN vec4 rt_v4_madd(vec4 acc, vec4 a, float w)
{
    RT_PRECISE vec4 r = make_vec4(acc.x + rt_ftz(a.x * w), acc.y + rt_ftz(a.y * w), acc.z + rt_ftz(a.z * w),
                                  acc.w + rt_ftz(a.w * w));
    return r;
}

#endif
