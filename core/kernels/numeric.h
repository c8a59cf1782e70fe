/* numeric.h - reciprocal, division, square root and reciprocal square root from +, -, *,
 * comparisons and bit operations only.
 *
 * Why: C and GLSL round +, -, * identically (correctly rounded, no fma: -ffp-contract=off in C,
 * RT_PRECISE in GLSL), but GLSL's '/' is only good to 2.5 ulp and its sqrt/inversesqrt are looser
 * still, so a decision taken on a quotient could go one way on the CPU and the other on the GPU.
 * Every function here is the same sequence of correctly rounded operations in both languages and
 * therefore returns the same bits in both.
 *
 * Method: the exponent is split off with bit operations, the mantissa m (in [1,2), or [1,4) for
 * the square roots) gets an initial guess and Newton-Raphson steps, and the last step computes its
 * residual exactly (Dekker's product with the mantissas split into 12-bit halves by masking), so
 * the result is within about half an ulp. The exponent is put back with integer arithmetic.
 *
 * Error bounds, measured by tests/test_kernels.c against double precision (every one of the 2^23
 * mantissas of [1,2) for rt_rcp, 2^24 mantissas of [1,4) for the square roots, plus random inputs
 * over the whole normal range): see RT_RCP_MAX_ULP and friends below; the test fails if they are
 * exceeded.
 *
 * Domain, identical in both languages (denormal inputs are treated as zero, because GPUs flush
 * them; no function returns a denormal):
 *   rt_rcp(x)   normal |x| < 2^126: 1/x.  +-0, denormal: +-2^64 (RT_RCP_ZERO: a large *finite*
 *               value of the right sign, so (b - o) * rt_rcp(d) is never 0 * inf = NaN; it only
 *               overflows to +-inf for |b - o| >= 2^64).  |x| >= 2^126, +-inf: +-0 (the true
 *               result would be denormal).  NaN: x.
 *   rt_div(a,b) a * rt_rcp(b) (so b = +-0 gives a * +-2^64, not inf).  Accurate where a / b is
 *               normal and b is in rt_rcp's accurate range.
 *   rt_rsqrt(x) normal x > 0: 1/sqrt(x).  +-0, denormal: +-inf.  x < 0: NaN.  +inf: +0.  NaN: x.
 *   rt_sqrt(x)  normal x > 0: sqrt(x).  +-0, denormal: +-0.  x < 0: NaN.  +inf: +inf.  NaN: x. */
#ifndef RT_KERNELS_NUMERIC_H
#define RT_KERNELS_NUMERIC_H
#include "prelude.h"

#define RT_RCP_ZERO_BITS 0x5F800000u /* 2^64 */
#define RT_QNAN_BITS 0x7FC00000u
/* Measured bounds (tests/test_kernels.c checks them), in ulps of the exact result. */
#define RT_RCP_MAX_ULP 0.503
#define RT_DIV_MAX_ULP 1.5
#define RT_RSQRT_MAX_ULP 0.501
#define RT_SQRT_MAX_ULP 0.501

/* The high 12 significant bits of a float (a Dekker split by masking: exact, both halves fit in
 * 12 bits, so products of halves are exact in float). */
RT_FN float rt_split_hi(float a) { return rt_as_float(rt_as_uint(a) & 0xFFFFF000u); }

/* The rounding error of a * b, exactly: a * b == fl(a * b) + rt_mul_err(a, b, fl(a * b)) for
 * normal a, b whose product and partial products are normal. */
RT_FN float rt_mul_err(float a, float b, float p)
{
    RT_PRECISE float ah = rt_split_hi(a);
    RT_PRECISE float al = a - ah;
    RT_PRECISE float bh = rt_split_hi(b);
    RT_PRECISE float bl = b - bh;
    RT_PRECISE float e0 = ah * bh - p;
    RT_PRECISE float e1 = e0 + ah * bl;
    RT_PRECISE float e2 = e1 + al * bh;
    RT_PRECISE float e3 = e2 + al * bl;
    return e3;
}

/* 1/m for m in [0.5,1): linear minimax guess 48/17 - 32/17 m (relative error <= 1/17), two plain
 * Newton steps (<= 1.3e-5), one step with an exact residual. */
RT_FN float rt_rcp_mant(float m)
{
    RT_PRECISE float c48 = rt_as_float(0x4034B4B5u); /* 48/17 */
    RT_PRECISE float c32 = rt_as_float(0x3FF0F0F1u); /* 32/17 */
    RT_PRECISE float r0 = c48 - c32 * m;
    RT_PRECISE float e0 = 1.0f - m * r0;
    RT_PRECISE float r1 = r0 + r0 * e0;
    RT_PRECISE float e1 = 1.0f - m * r1;
    RT_PRECISE float r2 = r1 + r1 * e1;
    RT_PRECISE float p = m * r2;
    /* 1 - p is exact (Sterbenz: p is within 2^-16 of 1) */
    RT_PRECISE float e2 = (1.0f - p) - rt_mul_err(m, r2, p);
    RT_PRECISE float r3 = r2 + r2 * e2;
    return r3;
}

RT_FN float rt_rcp(float x)
{
    uint ux = rt_as_uint(x);
    uint sign = ux & 0x80000000u;
    uint ax = ux & 0x7FFFFFFFu;
    if (ax > RT_INF_BITS)
        return x;
    if (ax < 0x00800000u)
        return rt_as_float(sign | RT_RCP_ZERO_BITS);
    if (ax >= 0x7E800000u)
        return rt_as_float(sign);
    uint e = ax >> 23u; /* biased exponent, 1..252 */
    RT_PRECISE float m = rt_as_float((ax & 0x007FFFFFu) | 0x3F000000u); /* [0.5, 1) */
    RT_PRECISE float r = rt_rcp_mant(m); /* (1, 2]: 1/x = r * 2^(126 - e), always normal here */
    return rt_as_float(((rt_as_uint(r) + 0x3F000000u) - (e << 23u)) | sign);
}

RT_FN float rt_div(float a, float b)
{
    RT_PRECISE float q = a * rt_rcp(b);
    return q;
}

/* 1/sqrt(m) for m in [1,4): the classic bit-level guess (relative error <= 3.5e-2), two plain
 * Newton steps (<= 1.8e-3, <= 5e-6), one step whose residual 1 - m y^2 is computed exactly. */
RT_FN float rt_rsqrt_mant(float m)
{
    RT_PRECISE float y0 = rt_as_float(0x5F375A86u - (rt_as_uint(m) >> 1u));
    RT_PRECISE float h = 0.5f * m;
    RT_PRECISE float yy0 = y0 * y0;
    RT_PRECISE float ya = y0 * (1.5f - h * yy0);
    RT_PRECISE float yya = ya * ya;
    RT_PRECISE float y1 = ya * (1.5f - h * yya);
    RT_PRECISE float p = y1 * y1;
    RT_PRECISE float pl = rt_mul_err(y1, y1, p); /* y1^2 = p + pl exactly */
    RT_PRECISE float q = m * p;
    RT_PRECISE float ql = rt_mul_err(m, p, q); /* m p = q + ql exactly */
    RT_PRECISE float mpl = m * pl;
    /* 1 - q is exact (q is within 2^-16 of 1) */
    RT_PRECISE float e = ((1.0f - q) - ql) - mpl;
    RT_PRECISE float hy = 0.5f * y1;
    RT_PRECISE float y2 = y1 + hy * e;
    return y2;
}

/* x = m * 2^(2(k-64)) with m in [1,4): k = (e + 1) / 2 for the biased exponent e, and m's own
 * biased exponent is 127 for odd e, 128 for even e. */
RT_FN float rt_sqrt_mant_of(uint ax)
{
    uint e = ax >> 23u;
    return rt_as_float((ax & 0x007FFFFFu) | ((128u - (e & 1u)) << 23u));
}

RT_FN float rt_rsqrt(float x)
{
    uint ux = rt_as_uint(x);
    uint sign = ux & 0x80000000u;
    uint ax = ux & 0x7FFFFFFFu;
    if (ax > RT_INF_BITS)
        return x;
    if (ax < 0x00800000u)
        return rt_as_float(sign | RT_INF_BITS);
    if (sign != 0u)
        return rt_as_float(RT_QNAN_BITS);
    if (ax == RT_INF_BITS)
        return 0.0f;
    uint k = ((ax >> 23u) + 1u) >> 1u;
    RT_PRECISE float y = rt_rsqrt_mant(rt_sqrt_mant_of(ax)); /* (0.5, 1] */
    return rt_as_float((rt_as_uint(y) + (64u << 23u)) - (k << 23u));
}

RT_FN float rt_sqrt(float x)
{
    uint ux = rt_as_uint(x);
    uint sign = ux & 0x80000000u;
    uint ax = ux & 0x7FFFFFFFu;
    if (ax > RT_INF_BITS)
        return x;
    if (ax < 0x00800000u)
        return rt_as_float(sign);
    if (sign != 0u)
        return rt_as_float(RT_QNAN_BITS);
    if (ax == RT_INF_BITS)
        return x;
    uint k = ((ax >> 23u) + 1u) >> 1u;
    RT_PRECISE float m = rt_sqrt_mant_of(ax);
    RT_PRECISE float y = rt_rsqrt_mant(m);
    RT_PRECISE float s = m * y;
    RT_PRECISE float ss = s * s;
    /* m - ss is exact (ss is within 2^-20 relative of m); the residual m - s^2 exactly: */
    RT_PRECISE float d = (m - ss) - rt_mul_err(s, s, ss);
    RT_PRECISE float hy = 0.5f * y;
    RT_PRECISE float s1 = s + hy * d; /* [1, 2]: sqrt(x) = s1 * 2^(k - 64) */
    return rt_as_float((rt_as_uint(s1) + (k << 23u)) - (64u << 23u));
}

#endif
