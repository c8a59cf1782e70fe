/* test_kernels - the C side of core/kernels: numeric bounds, the triangle test against float64,
 * watertightness, the conservative slab test, and the roped traversal against brute force on
 * hand-built trees (single level with exact ties, two levels with rotated/scaled/mirrored
 * instances, the flat single-level mode), plus the step log of one ray.
 * The trees are built here by a tiny median-split builder (the real builders are elsewhere). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The step-log hook, compiled into every traversal below: records while g_log_on. */
static void log_event(unsigned kind, unsigned tree, unsigned node, unsigned extra);
#define RT_TRACE_EVENT(kind, tree, node, extra) log_event(kind, tree, node, extra)
#include "core/kernels/traverse.h"
#include "kernel_scenes.h"
#include "rt_test.h"

#define MAX_EVENTS 100000
static int g_log_on;
static unsigned g_log[MAX_EVENTS][4];
static int g_log_n;
static void log_event(unsigned kind, unsigned tree, unsigned node, unsigned extra)
{
    if (!g_log_on || g_log_n >= MAX_EVENTS)
        return;
    g_log[g_log_n][0] = kind;
    g_log[g_log_n][1] = tree;
    g_log[g_log_n][2] = node;
    g_log[g_log_n][3] = extra;
    g_log_n++;
}

static double ulp_err(float got, double ref)
{
    int e;
    frexp(ref, &e);
    return fabs((double)got - ref) / ldexp(1.0, e - 24);
}


/* --------------------------------------------------------------------------- numeric.h */
static void test_numeric(void)
{
    double m_rcp = 0, m_div = 0, m_sqrt = 0, m_rsqrt = 0;
    long n_rcp = 0, n_div = 0, n_sqrt = 0;
    /* every mantissa, at a few exponents */
    const int exps[] = {0, -100, 60, 125};
    for (int ei = 0; ei < 4; ei++) {
        for (uint b = 0x3F800000u; b < 0x40000000u; b += (ei == 0 ? 1u : 7u)) {
            float x = ldexpf(rt_as_float(b), exps[ei]);
            double e = ulp_err(rt_rcp(x), 1.0 / (double)x);
            m_rcp = e > m_rcp ? e : m_rcp;
            n_rcp++;
        }
    }
    for (uint b = 0x3F800000u; b < 0x40800000u; b++) { /* [1, 4): every square-root mantissa */
        float x = rt_as_float(b);
        double s = sqrt((double)x);
        double e1 = ulp_err(rt_sqrt(x), s), e2 = ulp_err(rt_rsqrt(x), 1.0 / s);
        m_sqrt = e1 > m_sqrt ? e1 : m_sqrt;
        m_rsqrt = e2 > m_rsqrt ? e2 : m_rsqrt;
        n_sqrt++;
    }
    /* random over the whole normal range */
    for (int i = 0; i < 2000000; i++) {
        uint ua = rnd_u32(), ub = rnd_u32();
        float a = rt_as_float(ua), b = rt_as_float(ub);
        if (!isnormal(a) || !isnormal(b))
            continue;
        if (fabsf(a) < 0x1p126f) {
            double e = ulp_err(rt_rcp(a), 1.0 / (double)a);
            m_rcp = e > m_rcp ? e : m_rcp;
            n_rcp++;
        }
        float pa = fabsf(a);
        double s = sqrt((double)pa);
        double e1 = ulp_err(rt_sqrt(pa), s), e2 = ulp_err(rt_rsqrt(pa), 1.0 / s);
        m_sqrt = e1 > m_sqrt ? e1 : m_sqrt;
        m_rsqrt = e2 > m_rsqrt ? e2 : m_rsqrt;
        n_sqrt++;
        double q = (double)a / (double)b;
        if (fabsf(b) < 0x1p126f && fabs(q) >= 0x1p-126 && fabs(q) < 0x1p127) {
            double e = ulp_err(rt_div(a, b), q);
            m_div = e > m_div ? e : m_div;
            n_div++;
        }
    }
    printf("numeric: rt_rcp max %.4f ulp (%ld inputs), rt_div max %.4f ulp (%ld), rt_sqrt max %.4f ulp, "
           "rt_rsqrt max %.4f ulp (%ld each)\n", m_rcp, n_rcp, m_div, n_div, m_sqrt, m_rsqrt, n_sqrt);
    CHECK(m_rcp <= RT_RCP_MAX_ULP, "rt_rcp error %.4f ulp > %.4f", m_rcp, RT_RCP_MAX_ULP);
    CHECK(m_div <= RT_DIV_MAX_ULP, "rt_div error %.4f ulp > %.4f", m_div, RT_DIV_MAX_ULP);
    CHECK(m_sqrt <= RT_SQRT_MAX_ULP, "rt_sqrt error %.4f ulp > %.4f", m_sqrt, RT_SQRT_MAX_ULP);
    CHECK(m_rsqrt <= RT_RSQRT_MAX_ULP, "rt_rsqrt error %.4f ulp > %.4f", m_rsqrt, RT_RSQRT_MAX_ULP);

    /* exact where the result is representable */
    for (int k = -125; k <= 125; k++) {
        CHECK(rt_rcp(ldexpf(1.0f, k)) == ldexpf(1.0f, -k), "rt_rcp(2^%d)", k);
        CHECK(rt_rcp(-ldexpf(1.0f, k)) == -ldexpf(1.0f, -k), "rt_rcp(-2^%d)", k);
    }
    for (int k = -63; k <= 63; k++) {
        CHECK(rt_sqrt(ldexpf(1.0f, 2 * k)) == ldexpf(1.0f, k), "rt_sqrt(4^%d)", k);
        CHECK(rt_rsqrt(ldexpf(1.0f, 2 * k)) == ldexpf(1.0f, -k), "rt_rsqrt(4^%d)", k);
    }
    CHECK(rt_sqrt(9.0f) == 3.0f && rt_div(1.0f, 4.0f) == 0.25f && rt_div(6.0f, 3.0f) == 2.0f, "exact cases");
    /* odd symmetry, bit for bit */
    for (int i = 0; i < 100000; i++) {
        float x = rt_as_float(rnd_u32() & 0x7FFFFFFFu);
        CHECK(bits(rt_rcp(-x)) == (bits(rt_rcp(x)) ^ 0x80000000u) || rt_isnan(x), "rt_rcp(-x) != -rt_rcp(x) at %a", x);
    }
    /* the edges of the domain */
    const float big = rt_as_float(RT_RCP_ZERO_BITS);
    CHECK(big == 0x1p64f, "RT_RCP_ZERO is 2^64");
    CHECK(bits(rt_rcp(0.0f)) == bits(big) && bits(rt_rcp(-0.0f)) == bits(-big), "rt_rcp(+-0) = +-2^64");
    CHECK(bits(rt_rcp(0x1p-140f)) == bits(big) && bits(rt_rcp(-0x1p-130f)) == bits(-big), "rt_rcp(denormal)");
    CHECK(bits(rt_rcp(0x1p-126f)) == bits(0x1p126f), "rt_rcp(smallest normal)");
    CHECK(bits(rt_rcp(INFINITY)) == bits(0.0f) && bits(rt_rcp(-INFINITY)) == bits(-0.0f), "rt_rcp(+-inf) = +-0");
    CHECK(bits(rt_rcp(0x1p126f)) == bits(0.0f) && bits(rt_rcp(-3e38f)) == bits(-0.0f), "rt_rcp(huge) = +-0");
    CHECK(rt_isnan(rt_rcp(NAN)), "rt_rcp(NaN)");
    CHECK(rt_div(3.0f, 0.0f) == 3.0f * big && rt_div(-3.0f, -0.0f) == 3.0f * big, "rt_div by +-0");
    CHECK(bits(rt_sqrt(0.0f)) == bits(0.0f) && bits(rt_sqrt(-0.0f)) == bits(-0.0f), "rt_sqrt(+-0)");
    CHECK(bits(rt_sqrt(0x1p-140f)) == bits(0.0f), "rt_sqrt(denormal) = 0");
    CHECK(rt_isnan(rt_sqrt(-1.0f)) && rt_isnan(rt_sqrt(NAN)), "rt_sqrt(<0), rt_sqrt(NaN)");
    CHECK(rt_sqrt(INFINITY) == INFINITY, "rt_sqrt(inf)");
    CHECK(rt_rsqrt(0.0f) == INFINITY && rt_rsqrt(-0.0f) == -INFINITY && rt_rsqrt(0x1p-140f) == INFINITY,
          "rt_rsqrt(+-0, denormal)");
    CHECK(bits(rt_rsqrt(INFINITY)) == 0u && rt_isnan(rt_rsqrt(-2.0f)) && rt_isnan(rt_rsqrt(NAN)),
          "rt_rsqrt(inf, <0, NaN)");
    CHECK(isnormal(rt_rsqrt(3.4028235e38f)) && isnormal(rt_sqrt(0x1p-126f)) &&
              ulp_err(rt_sqrt(0x1p-126f), 0x1p-63) == 0.0,
          "extremes of the normal range");
}

/* -------------------------------------------------------------------- triangle, float64 */

/* Moller-Trumbore in double on the float inputs: returns 0 for (near) parallel rays, else 1 with
 * the line's t and barycentrics (u: weight of v1, v: weight of v2), whether inside or not, and
 * the sine of the angle between ray and plane. */
typedef struct ref_hit { double t, u, v, sin_angle; } ref_hit;
static int ref_tri(vec3 o, vec3 d, vec3 v0, vec3 v1, vec3 v2, ref_hit *h)
{
    dvec e1 = dsub(dv(v1), dv(v0)), e2 = dsub(dv(v2), dv(v0)), dd = dv(d);
    dvec p = dcross(dd, e2);
    double det = ddot(e1, p);
    dvec n = dcross(e1, e2);
    if (dlen(n) == 0)
        return 0;
    h->sin_angle = fabs(ddot(n, dd)) / (dlen(n) * dlen(dd));
    if (det == 0)
        return 0;
    dvec s = dsub(dv(o), dv(v0));
    dvec q = dcross(s, e1);
    h->u = ddot(s, p) / det;
    h->v = ddot(dd, q) / det;
    h->t = ddot(e2, q) / det;
    return 1;
}

static void test_triangle(void)
{
    /* the convention, exactly: p = (1-u-v) v0 + u v1 + v v2 */
    {
        RtRayPre r = rt_ray_prepare(make_vec3(0.25f, 0.5f, 1.0f), make_vec3(0.0f, 0.0f, -1.0f));
        vec3 tuv = make_vec3(0, 0, 0);
        int hit = rt_intersect_tri(r, make_vec3(0, 0, 0), make_vec3(1, 0, 0), make_vec3(0, 1, 0), 0.0f,
                                   INFINITY, &tuv);
        CHECK(hit && tuv.x == 1.0f && tuv.y == 0.25f && tuv.z == 0.5f, "convention: hit %d t %g u %g v %g",
              hit, tuv.x, tuv.y, tuv.z);
        /* closed interval: tmin = tmax = 1 hits, [0, 1 - ulp] and [1 + ulp, 2] do not */
        CHECK(rt_intersect_tri(r, make_vec3(0, 0, 0), make_vec3(1, 0, 0), make_vec3(0, 1, 0), 1.0f, 1.0f, &tuv),
              "tmin = tmax = t must hit");
        CHECK(!rt_intersect_tri(r, make_vec3(0, 0, 0), make_vec3(1, 0, 0), make_vec3(0, 1, 0), 0.0f,
                                nextafterf(1.0f, 0.0f), &tuv), "t > tmax must miss");
        CHECK(!rt_intersect_tri(r, make_vec3(0, 0, 0), make_vec3(1, 0, 0), make_vec3(0, 1, 0),
                                nextafterf(1.0f, 2.0f), 2.0f, &tuv), "t < tmin must miss");
        /* both faces; a degenerate triangle never hits */
        r = rt_ray_prepare(make_vec3(0.25f, 0.5f, -1.0f), make_vec3(0.0f, 0.0f, 1.0f));
        CHECK(rt_intersect_tri(r, make_vec3(0, 0, 0), make_vec3(1, 0, 0), make_vec3(0, 1, 0), 0.0f, INFINITY, &tuv) &&
                  tuv.y == 0.25f && tuv.z == 0.5f, "back face");
        CHECK(!rt_intersect_tri(r, make_vec3(0, 0, 0), make_vec3(1, 1, 0), make_vec3(2, 2, 0), 0.0f, INFINITY, &tuv),
              "degenerate triangle");
    }
    long agree = 0, ambiguous = 0, mismatch = 0, hits = 0, well = 0;
    double max_t = 0, max_uv = 0, max_p = 0, wmax_t = 0, wmax_uv = 0;
    for (int i = 0; i < 300000; i++) {
        double scale = i % 3 == 0 ? 1.0 : (i % 3 == 1 ? 1000.0 : 0.01);
        vec3 v0 = rnd_v3(-scale, scale), v1 = rnd_v3(-scale, scale), v2 = rnd_v3(-scale, scale);
        vec3 o = rnd_v3(-3 * scale, 3 * scale);
        /* aim at a point of the plane with barycentrics in [-0.2, 1.2] */
        double b1 = -0.2 + 1.4 * rnd01(), b2 = -0.2 + 1.4 * rnd01();
        dvec target = {(1 - b1 - b2) * v0.x + b1 * v1.x + b2 * v2.x, (1 - b1 - b2) * v0.y + b1 * v1.y + b2 * v2.y,
                       (1 - b1 - b2) * v0.z + b1 * v1.z + b2 * v2.z};
        double len = 0.1 + 10 * rnd01();
        vec3 d = make_vec3((float)((target.x - o.x) * len), (float)((target.y - o.y) * len),
                           (float)((target.z - o.z) * len));
        if (i % 7 == 0) /* and some arbitrary directions */
            d = rnd_dir();
        ref_hit ref;
        int ok = ref_tri(o, d, v0, v1, v2, &ref);
        RtRayPre r = rt_ray_prepare(o, d);
        vec3 tuv = make_vec3(0, 0, 0);
        int hit = rt_intersect_tri(r, v0, v1, v2, 0.0f, INFINITY, &tuv);
        if (!ok || ref.sin_angle < 1e-3) {
            ambiguous++;
            continue;
        }
        double edge = fmin(fmin(ref.u, ref.v), 1 - ref.u - ref.v);
        int ref_hit_ = edge >= 0 && ref.t >= 0;
        if (fabs(edge) < 1e-5 || fabs(ref.t) * dlen(dv(d)) < 1e-5 * scale) {
            ambiguous++;
            continue;
        }
        if (hit != ref_hit_) {
            if (mismatch++ < 5)
                fprintf(stderr, "triangle: hit %d, float64 %d (edge %g, t %g)\n", hit, ref_hit_, edge, ref.t);
            continue;
        }
        agree++;
        if (!hit)
            continue;
        hits++;
        /* the error in t as a distance along the ray, relative to the scene's size */
        double et = fabs(tuv.x - ref.t) * dlen(dv(d)) / scale;
        double eu = fmax(fabs(tuv.y - ref.u), fabs(tuv.z - ref.v));
        max_t = fmax(max_t, et * ref.sin_angle); /* error in t grows as the ray grazes the plane */
        max_uv = fmax(max_uv, eu * ref.sin_angle);
        /* well-conditioned: a fat triangle (area >= 0.1 size^2) hit at an angle >= 0.3 rad */
        double area2 = dlen(dcross(dsub(dv(v1), dv(v0)), dsub(dv(v2), dv(v0))));
        if (ref.sin_angle >= 0.3 && area2 >= 0.2 * scale * scale) {
            well++;
            wmax_t = fmax(wmax_t, et);
            wmax_uv = fmax(wmax_uv, eu);
        }
        dvec p = {o.x + (double)tuv.x * d.x, o.y + (double)tuv.x * d.y, o.z + (double)tuv.x * d.z};
        double w0 = 1 - (double)tuv.y - tuv.z;
        dvec q = {w0 * v0.x + tuv.y * (double)v1.x + tuv.z * (double)v2.x, w0 * v0.y + tuv.y * (double)v1.y + tuv.z * (double)v2.y,
                  w0 * v0.z + tuv.y * (double)v1.z + tuv.z * (double)v2.z};
        max_p = fmax(max_p, dlen(dsub(p, q)) / scale * ref.sin_angle);
    }
    printf("triangle vs float64: %ld agree (%ld hits), %ld within slack, %ld mismatches; all hits: max t "
           "error %.3g, max u,v error %.3g, max |o+td - p(u,v)|/size %.3g (each times sin angle); %ld well-conditioned "
           "hits: max t error %.3g, max u,v error %.3g (t errors: distance along the ray / scene size)\n",
           agree, hits, ambiguous, mismatch, max_t, max_uv, max_p, well, wmax_t, wmax_uv);
    CHECK(mismatch == 0, "%ld hit/miss disagreements outside float slack", mismatch);
    CHECK(hits > 50000, "too few hits (%ld) to mean anything", hits);
    CHECK(max_t < 1e-5 && max_uv < 1e-4 && max_p < 1e-5, "accuracy: t %g, uv %g, point %g", max_t, max_uv, max_p);
    CHECK(well > 10000 && wmax_t < 2e-6 && wmax_uv < 5e-6, "well-conditioned accuracy: t %g, uv %g (%ld)", wmax_t,
          wmax_uv, well);
}

/* ------------------------------------------------------------------------ watertightness */

static int count_hits(const tri9 *t, int n, vec3 o, vec3 d)
{
    RtRayPre r = rt_ray_prepare(o, d);
    int k = 0;
    vec3 tuv;
    for (int i = 0; i < n; i++)
        k += rt_intersect_tri(r, t[i].v0, t[i].v1, t[i].v2, 0.0f, INFINITY, &tuv);
    return k;
}

static void test_watertight(void)
{
    enum { G = 12 };
    static tri9 grid[2 * G * G];
    static vec3 vert[(G + 1) * (G + 1)];
    long rays = 0, misses = 0;
    for (int config = 0; config < 3; config++) {
        double scale = config == 0 ? 1.0 : (config == 1 ? 1000.0 : 0.001);
        double off = config == 1 ? 12345.0 : (config == 2 ? 0.5 : 0.0);
        for (int y = 0; y <= G; y++)
            for (int x = 0; x <= G; x++)
                vert[y * (G + 1) + x] = make_vec3((float)(off + scale * (x + 0.3 * (rnd01() - 0.5)) / G),
                                                  (float)(off + scale * (y + 0.3 * (rnd01() - 0.5)) / G),
                                                  (float)(off + scale * 0.01 * (rnd01() - 0.5)));
        int n = 0;
        for (int y = 0; y < G; y++)
            for (int x = 0; x < G; x++) {
                vec3 a = vert[y * (G + 1) + x], b = vert[y * (G + 1) + x + 1];
                vec3 c = vert[(y + 1) * (G + 1) + x], e = vert[(y + 1) * (G + 1) + x + 1];
                tri9 t1 = {a, b, e}, t2 = {a, e, c};
                if ((x + y) & 1) { /* alternate the diagonal */
                    t1.v2 = c;
                    t2.v0 = b;
                    t2.v1 = e;
                    t2.v2 = c;
                }
                if (rnd_u32() & 1) { /* and the winding */
                    vec3 s = t1.v1; t1.v1 = t1.v2; t1.v2 = s;
                }
                grid[n++] = t1;
                grid[n++] = t2;
            }
        /* targets: every interior vertex and points on every interior edge (computed in float) */
        for (int org = 0; org < 40; org++) {
            double side = (org & 1) ? 1 : -1;
            vec3 o = make_vec3((float)(off + scale * (rnd01() * 2 - 0.5)), (float)(off + scale * (rnd01() * 2 - 0.5)),
                               (float)(off + side * scale * (0.5 + 2 * rnd01())));
            for (int y = 1; y < G; y++)
                for (int x = 1; x < G; x++) {
                    vec3 p = vert[y * (G + 1) + x];
                    vec3 nb[3] = {vert[y * (G + 1) + x + 1], vert[(y + 1) * (G + 1) + x], vert[(y + 1) * (G + 1) + x + 1]};
                    for (int k = -1; k < 6; k++) {
                        vec3 t = p;
                        if (k >= 0) {
                            vec3 q = nb[k % 3];
                            float f = k < 3 ? 0.5f : (float)rnd01();
                            t = make_vec3(p.x + f * (q.x - p.x), p.y + f * (q.y - p.y), p.z + f * (q.z - p.z));
                        }
                        vec3 d = v3_sub(t, o);
                        /* steeper than any facet, so the ray really crosses the surface there */
                        if (fabs(d.z) < 0.5 * hypot(d.x, d.y))
                            continue;
                        rays++;
                        if (count_hits(grid, n, o, d) == 0) {
                            if (misses++ < 5)
                                fprintf(stderr, "watertight: ray %a %a %a -> %a %a %a hits nothing\n", o.x, o.y,
                                        o.z, t.x, t.y, t.z);
                        }
                    }
                }
        }
    }
    /* a fan of 13 triangles around one vertex, rays exactly through the centre */
    {
        tri9 fan[13];
        vec3 c = make_vec3(0.3f, -0.7f, 0.1f);
        vec3 ring[13];
        for (int k = 0; k < 13; k++) {
            double a = 2 * 3.14159265358979323846 * (k + 0.4 * rnd01()) / 13;
            ring[k] = make_vec3((float)(c.x + cos(a)), (float)(c.y + sin(a)), (float)(c.z + 0.05 * (rnd01() - 0.5)));
        }
        for (int k = 0; k < 13; k++) {
            tri9 t = {c, ring[k], ring[(k + 1) % 13]};
            if (k & 1) {
                t.v1 = ring[(k + 1) % 13];
                t.v2 = ring[k];
            }
            fan[k] = t;
        }
        for (int i = 0; i < 50000; i++) {
            vec3 o = v3_add(c, v3_scale(rnd_dir(), 0.1f + 5.0f * (float)rnd01()));
            if (fabs(o.z - c.z) < 0.5 * hypot(o.x - c.x, o.y - c.y))
                continue;
            rays++;
            if (count_hits(fan, 13, o, v3_sub(c, o)) == 0 && misses++ < 5)
                fprintf(stderr, "watertight: fan ray from %a %a %a through the centre hits nothing\n", o.x, o.y, o.z);
        }
    }
    printf("watertight: %ld rays through shared vertices and edges, %ld misses\n", rays, misses);
    CHECK(misses == 0, "%ld rays slipped between neighbouring triangles", misses);
}

/* ---------------------------------------------------------------------------- slab test */
/* The exact slab test, in double (errors ~1e-16, far inside the kernel's padding). */
static int ref_slab(vec3 o, vec3 d, vec3 lo, vec3 hi, float tmin, float tmax)
{
    double t0 = tmin, t1 = tmax;
    const float oo[3] = {o.x, o.y, o.z}, dd[3] = {d.x, d.y, d.z}, l[3] = {lo.x, lo.y, lo.z}, h[3] = {hi.x, hi.y, hi.z};
    for (int a = 0; a < 3; a++) {
        if (dd[a] == 0) {
            if (oo[a] < l[a] || oo[a] > h[a])
                return 0;
            continue;
        }
        double u = ((double)l[a] - oo[a]) / dd[a], v = ((double)h[a] - oo[a]) / dd[a];
        if (u > v) {
            double s = u; u = v; v = s;
        }
        t0 = fmax(t0, u);
        t1 = fmin(t1, v);
    }
    return t0 <= t1;
}

static float pick_coord(float lo, float hi, int mode)
{
    switch (mode) {
    case 0: return lo;                            /* on the face */
    case 1: return hi;
    case 2: return nextafterf(lo, -INFINITY);     /* just outside */
    case 3: return nextafterf(hi, INFINITY);
    case 4: return rndf(lo, hi);                  /* inside the slab */
    default: return rndf(lo - 2 * (hi - lo) - 1, hi + 2 * (hi - lo) + 1);
    }
}

static void test_slab(void)
{
    long tests = 0, ref_hits = 0, missed = 0, extra = 0, general = 0, general_extra = 0;
    for (int i = 0; i < 1500000; i++) {
        double scale = (i % 4 == 0) ? 1000.0 : 1.0;
        vec3 a = rnd_v3(-scale, scale), b = rnd_v3(-scale, scale);
        vec3 lo = v3_min(a, b), hi = v3_max(a, b);
        if (i % 11 == 0)
            hi.x = lo.x; /* flat box */
        vec3 o, d;
        int kind = i % 5;
        if (kind == 0) { /* general */
            o = rnd_v3(-3 * scale, 3 * scale);
            d = rnd_dir();
        } else if (kind == 1) { /* aimed at a corner, edge point or face point */
            o = rnd_v3(-3 * scale, 3 * scale);
            vec3 t = make_vec3(pick_coord(lo.x, hi.x, (int)(rnd_u32() % 5)), pick_coord(lo.y, hi.y, (int)(rnd_u32() % 5)),
                               pick_coord(lo.z, hi.z, (int)(rnd_u32() % 5)));
            d = v3_sub(t, o);
        } else { /* axis-parallel: some components +0 / -0, origins on faces, just outside, inside */
            o = make_vec3(pick_coord(lo.x, hi.x, (int)(rnd_u32() % 6)), pick_coord(lo.y, hi.y, (int)(rnd_u32() % 6)),
                          pick_coord(lo.z, hi.z, (int)(rnd_u32() % 6)));
            d = rnd_dir();
            uint zero = 1u + rnd_u32() % 6u; /* which components are zero (never all three) */
            if (zero & 1u) d.x = (rnd_u32() & 1) ? 0.0f : -0.0f;
            if (zero & 2u) d.y = (rnd_u32() & 1) ? 0.0f : -0.0f;
            if (zero & 4u) d.z = (rnd_u32() & 1) ? 0.0f : -0.0f;
        }
        float tmin = 0.0f, tmax = INFINITY;
        int range = (int)(rnd_u32() % 4);
        if (range == 1) {
            tmin = rndf(0, 2);
            tmax = tmin + rndf(0, 3);
        } else if (range == 2) { /* a single point */
            tmin = tmax = rndf(0, 3);
        } else if (range == 3) {
            tmin = -rndf(0, 2);
            tmax = rndf(0, 2);
        }
        int ref = ref_slab(o, d, lo, hi, tmin, tmax);
        int got = rt_slab(rt_ray_prepare(o, d), lo, hi, tmin, tmax);
        tests++;
        ref_hits += ref;
        if (ref && !got) {
            if (missed++ < 5)
                fprintf(stderr, "slab: missed box [%a %a %a]-[%a %a %a] o %a %a %a d %a %a %a t [%a %a]\n", lo.x,
                        lo.y, lo.z, hi.x, hi.y, hi.z, o.x, o.y, o.z, d.x, d.y, d.z, tmin, tmax);
        }
        extra += got && !ref;
        if (kind == 0) {
            general++;
            general_extra += got && !ref;
        }
    }
    printf("slab: %ld tests, %ld float64 hits, %ld missed (must be 0), %ld conservative extra hits (%ld of %ld "
           "general rays; the rest aim at corners, edges and faces on purpose)\n",
           tests, ref_hits, missed, extra, general_extra, general);
    CHECK(missed == 0, "the slab test missed %ld boxes that float64 hits", missed);
    CHECK(general_extra * 10000 < general, "too many extra hits for general rays: %ld", general_extra);
    /* exact cases */
    vec3 lo = make_vec3(0, 0, 0), hi = make_vec3(1, 1, 1);
    CHECK(rt_slab(rt_ray_prepare(make_vec3(0.5f, 0.5f, -1), make_vec3(0.0f, -0.0f, 1)), lo, hi, 0, INFINITY), "+0/-0 inside");
    CHECK(rt_slab(rt_ray_prepare(make_vec3(1, 0.5f, -1), make_vec3(-0.0f, 0.0f, 1)), lo, hi, 0, INFINITY), "on the face");
    CHECK(rt_slab(rt_ray_prepare(make_vec3(0, 0, -1), make_vec3(0.0f, -0.0f, 1)), lo, hi, 0, INFINITY), "on an edge");
    CHECK(!rt_slab(rt_ray_prepare(make_vec3(nextafterf(1, 2), 0.5f, -1), make_vec3(0, 0, 1)), lo, hi, 0, INFINITY),
          "parallel, just outside");
    CHECK(!rt_slab(rt_ray_prepare(make_vec3(0.5f, 0.5f, -1), make_vec3(0, 0, 1)), lo, hi, 0, 0.9f), "before tmax");
    CHECK(!rt_slab(rt_ray_prepare(make_vec3(0.5f, 0.5f, -1), make_vec3(0, 0, -1)), lo, hi, 0, INFINITY), "behind");
    CHECK(rt_slab(rt_ray_prepare(make_vec3(0.5f, 0.5f, -1), make_vec3(0, 0, 1)), lo, hi, 1, 1), "tmin = tmax on the face");
    CHECK(rt_slab(rt_ray_prepare(make_vec3(0.5f, 0.5f, 0.5f), make_vec3(0, 0, 1)), lo, hi, 0, 0), "tmin = tmax = 0 inside");
    CHECK(rt_slab(rt_ray_prepare(make_vec3(0.5f, 0.5f, -1), make_vec3(0, 0, 1)), hi, hi, 0, INFINITY) == 0 &&
              rt_slab(rt_ray_prepare(make_vec3(1, 1, -1), make_vec3(0, 0, 1)), hi, hi, 0, INFINITY),
          "point box");
}


/* ------------------------------------------------------------------ traversal vs brute force */
typedef struct cand { uint key_inst, prim, inst, tri; } cand;
static int cmp_cand(const void *pa, const void *pb)
{
    const cand *a = pa, *b = pb;
    if (a->key_inst != b->key_inst)
        return a->key_inst < b->key_inst ? -1 : 1;
    return a->prim < b->prim ? -1 : (a->prim > b->prim);
}
static cand g_cand[8192];
static uint g_num_cand;

static void make_candidates(const scene *s)
{
    g_num_cand = 0;
    for (uint i = 0; i < s->num_inst; i++)
        for (uint k = 0; k < s->inst_tris[i]; k++) {
            const RtTri *t = &s->tris[s->inst[i].tri_offset + k];
            cand c = {(s->inst[i].flags & RT_INST_FLAT) ? t->inst : i, t->prim, i, s->inst[i].tri_offset + k};
            g_cand[g_num_cand++] = c;
        }
    qsort(g_cand, g_num_cand, sizeof *g_cand, cmp_cand);
}

/* Every triangle of every instance in (inst, prim) order, with the traversal's own ray transform
 * and triangle test; a hit replaces the best only when strictly closer, so of equal t the lowest
 * key stays; the winner's t then goes through the grazing-hit refinement (xform.h). */
static RtHit brute_closest_t(const RtKernelData *kd, const scene *s, RtRay ray, float *tfloat)
{
    RtHit best = rt_miss_hit();
    *tfloat = INFINITY;
    if (!rt_ray_usable(ray))
        return best;
    RtRayPre pre[16];
    int usable[16];
    RtRayPre wr = rt_ray_prepare(ray.org, ray.dir);
    for (uint i = 0; i < s->num_inst; i++) {
        usable[i] = 1;
        if (s->inst[i].flags & RT_INST_IDENTITY) {
            pre[i] = wr;
        } else {
            vec3 od = rt_w2o(kd, i, ray.dir, false);
            usable[i] = !rt_v3_tiny(od);
            pre[i] = rt_ray_prepare(rt_w2o(kd, i, ray.org, true), od);
        }
    }
    int found = 0;
    uint best_walk = 0, best_tri = 0;
    for (uint c = 0; c < g_num_cand; c++) {
        const cand *cd = &g_cand[c];
        if (!usable[cd->inst])
            continue;
        const RtTri *t = &s->tris[cd->tri];
        vec3 tuv;
        if (!rt_intersect_tri(pre[cd->inst], make_vec3(t->v0[0], t->v0[1], t->v0[2]),
                              make_vec3(t->v1[0], t->v1[1], t->v1[2]), make_vec3(t->v2[0], t->v2[1], t->v2[2]),
                              ray.tmin, found ? best.t : ray.tmax, &tuv))
            continue;
        if (!found || tuv.x < best.t) {
            found = 1;
            best.t = tuv.x;
            best.u = tuv.y;
            best.v = tuv.z;
            best.prim = cd->prim;
            best.inst = cd->key_inst;
            best_walk = cd->inst;
            best_tri = cd->tri;
        }
    }
    *tfloat = best.t;
    if (found)
        best.t = rt_refine_hit_t(kd, ray, best_walk, best_tri, best.t);
    return best;
}

static RtHit brute_closest(const RtKernelData *kd, const scene *s, RtRay ray)
{
    float tf;
    return brute_closest_t(kd, s, ray, &tf);
}

static int same_hit(RtHit a, RtHit b)
{
    return bits(a.t) == bits(b.t) && bits(a.u) == bits(b.u) && bits(a.v) == bits(b.v) && a.prim == b.prim &&
           a.inst == b.inst;
}

/* world-space triangles of a scene (for aiming rays) */

static void check_scene(const char *name, const scene *s, int nrays, long *ties_out)
{
    RtKernelData kd = kernel_data(s);
    make_candidates(s);
    world_triangles(s);
    vec3 lo = make_vec3(INFINITY, INFINITY, INFINITY), hi = v3_neg(lo);
    for (uint i = 0; i < g_num_world; i++) {
        lo = v3_min(lo, v3_min(g_world[i].v0, v3_min(g_world[i].v1, g_world[i].v2)));
        hi = v3_max(hi, v3_max(g_world[i].v0, v3_max(g_world[i].v1, g_world[i].v2)));
    }
    long bad_closest = 0, bad_any = 0, hits = 0, point_rays = 0;
    RtTraceStats st = {0, 0, 0, 0}, stc = {0, 0, 0, 0};
    for (int k = 0; k < nrays; k++) {
        RtRay ray = random_ray(k, lo, hi);
        for (int pass = 0; pass < 2; pass++) {
            float tf;
            RtHit ref = brute_closest_t(&kd, s, ray, &tf);
            RtHit got = rt_trace_closest(&kd, ray, pass == 0 ? &stc : &st);
            int any = rt_trace_any(&kd, ray, &st);
            CHECK(pass == 0 || ref.prim != RT_INVALID_ID, "%s: tmin = tmax = t lost the hit", name);
            if (!same_hit(got, ref) && bad_closest++ < 5)
                fprintf(stderr, "%s: closest hit differs: traversal t %a prim %u inst %u, brute force t %a prim %u inst %u "
                        "(ray %a %a %a  %a %a %a  [%a, %a])\n", name, got.t, got.prim, got.inst, ref.t, ref.prim,
                        ref.inst, ray.org.x, ray.org.y, ray.org.z, ray.dir.x, ray.dir.y, ray.dir.z, ray.tmin, ray.tmax);
            if (any != (ref.prim != RT_INVALID_ID) && bad_any++ < 5)
                fprintf(stderr, "%s: any hit %d, brute force %d\n", name, any, ref.prim != RT_INVALID_ID);
            /* a grazing hit reports the refined t, which its float test need not reproduce */
            if (ref.prim == RT_INVALID_ID || pass == 1 || bits(tf) != bits(ref.t))
                break;
            hits++;
            /* the same ray with tmin = tmax = the hit's t: the closed interval must keep it */
            ray.tmin = ray.tmax = ref.t;
            point_rays++;
        }
    }
    /* unusable rays miss everything */
    RtRay bad[4] = {rt_make_ray(make_vec3(NAN, 0, 0), make_vec3(1, 0, 0), 0, INFINITY),
                    rt_make_ray(make_vec3(0, 0, 0), make_vec3(0, -0.0f, 0x1p-140f), 0, INFINITY),
                    rt_make_ray(make_vec3(0, 0, 0), make_vec3(1, 1, 1), 2, 1),
                    rt_make_ray(make_vec3(0, 0, 0), make_vec3(INFINITY, 1, 1), 0, NAN)};
    /* every query above was on a usable ray, one count each: stc got the first closest-hit queries,
     * st the any-hit queries and the closest-hit queries at tmin = tmax = t */
    CHECK(stc.rays == (uint)nrays && st.rays == (uint)(nrays + 2 * point_rays), "%s: rays counted %u %u, queries %d %ld",
          name, stc.rays, st.rays, nrays, nrays + 2 * point_rays);
    uint counted = st.rays;
    for (int k = 0; k < 4; k++) {
        RtHit h = rt_trace_closest(&kd, bad[k], &st);
        CHECK(h.prim == RT_INVALID_ID && h.inst == RT_INVALID_ID && h.t == INFINITY && !rt_trace_any(&kd, bad[k], &st),
              "%s: unusable ray %d must miss", name, k);
    }
    CHECK(st.rays == counted, "%s: unusable rays counted as traced", name);
    /* ties: rays at duplicated triangles must report the lowest (inst, prim) */
    long ties = 0;
    for (uint a = 0; a < g_num_world; a++) {
        for (uint b = a + 1; b < g_num_world && ties < 2000; b++) {
            if (memcmp(&g_world[a], &g_world[b], sizeof(tri9)) != 0)
                continue;
            const tri9 *t = &g_world[a];
            vec3 c = v3_scale(v3_add(t->v0, v3_add(t->v1, t->v2)), 1.0f / 3.0f);
            for (int r = 0; r < 20; r++) {
                vec3 o = v3_add(c, v3_scale(rnd_dir(), 3.0f));
                RtRay ray = rt_make_ray(o, v3_sub(c, o), 0.0f, INFINITY);
                RtHit ref = brute_closest(&kd, s, ray);
                RtHit got = rt_trace_closest(&kd, ray, &st);
                CHECK(same_hit(got, ref), "%s: tie ray: traversal (%u, %u) brute force (%u, %u)", name, got.inst,
                      got.prim, ref.inst, ref.prim);
                uint ka = g_world_inst[a], kb = g_world_inst[b];
                int a_lower = rt_key_less(ka, g_world_prim[a], kb, g_world_prim[b]);
                uint lo_inst = a_lower ? ka : kb, lo_prim = a_lower ? g_world_prim[a] : g_world_prim[b];
                /* if the duplicate pair is what the ray hits first, the lower key must win */
                if (got.t == ref.t && ((got.inst == ka && got.prim == g_world_prim[a]) || (got.inst == kb && got.prim == g_world_prim[b])))
                    CHECK(got.inst == lo_inst && got.prim == lo_prim, "%s: tie went to (%u, %u), not (%u, %u)", name,
                          got.inst, got.prim, lo_inst, lo_prim);
                ties++;
            }
        }
    }
    *ties_out = ties;
    printf("%s: %d rays (+%ld with tmin = tmax = t), %ld hits, %ld tie rays; closest mismatches %ld, any-hit "
           "mismatches %ld; per ray %.1f nodes, %.1f triangles (brute force %u)\n",
           name, nrays, point_rays, hits, ties, bad_closest, bad_any,
           (double)stc.nodes / nrays, (double)stc.tris / nrays, g_num_cand);
    CHECK(bad_closest == 0, "%s: %ld closest hits differ from brute force", name, bad_closest);
    CHECK(bad_any == 0, "%s: %ld any hits differ from brute force", name, bad_any);
    CHECK(hits > nrays / 5, "%s: only %ld hits", name, hits);
    CHECK(stc.nodes == stc.boxes && stc.nodes > 0 && stc.tris > 0 && stc.tris < (uint)nrays * g_num_cand / 2,
          "%s: stats %u %u %u", name, stc.nodes, stc.boxes, stc.tris);
}


static void test_traversal(void)
{
    long ties1 = 0, ties2 = 0, ties3 = 0;
    build_scenes();
    check_scene("single level", &g_s1, 20000, &ties1);
    check_scene("two level", &g_s2, 20000, &ties2);
    check_scene("flat", &g_s3, 20000, &ties3);
    CHECK(ties1 > 0 && ties2 > 0 && ties3 > 0, "tie rays: %ld %ld %ld", ties1, ties2, ties3);
}
/* ------------------------------------------------------------------------------ step log */
static void test_step_log(void)
{
    const scene *s = &g_s2;
    RtKernelData kd = kernel_data(s);
    make_candidates(s);
    world_triangles(s);
    /* a ray at the centre of a triangle of instance 2 (rotated, scaled grid) */
    uint w = 0;
    while (w < g_num_world && g_world_inst[w] != 2u)
        w++;
    REQUIRE(w < g_num_world, "no triangle of instance 2");
    const tri9 *t = &g_world[w + 5];
    vec3 c = v3_scale(v3_add(t->v0, v3_add(t->v1, t->v2)), 1.0f / 3.0f);
    vec3 o = v3_add(c, make_vec3(0.1f, 5.0f, 0.2f));
    RtRay ray = rt_make_ray(o, v3_sub(c, o), 0.0f, INFINITY);
    RtTraceStats st = {0, 0, 0, 0};
    g_log_n = 0;
    g_log_on = 1;
    RtHit h = rt_trace_closest(&kd, ray, &st);
    g_log_on = 0;
    RtHit ref = brute_closest(&kd, s, ray);
    CHECK(same_hit(h, ref) && h.prim != RT_INVALID_ID, "step-log ray: hit (%u, %u), brute force (%u, %u)", h.inst,
          h.prim, ref.inst, ref.prim);
    /* replay the log: every step must go where Pseudocode 1 says */
    static const char *const names[RT_EV_COUNT] = {"miss", "enter", "leaf", "instance", "tri", "hit"};
    uint node_events = 0, tri_events = 0, last_hit_prim = RT_INVALID_ID, last_hit_tree = RT_INVALID_ID;
    uint expect_scene = 0, expect_mesh = 0, cur_inst = RT_INVALID_ID;
    int ok = 1;
    for (int e = 0; e < g_log_n; e++) {
        uint kind = g_log[e][0], tree = g_log[e][1], node = g_log[e][2], extra = g_log[e][3];
        if (e < 60)
            printf("  step %3d: %-8s tree %-10d node %3u extra %u\n", e, names[kind], (int)tree, node, extra);
        if (kind == RT_EV_INSTANCE) {
            cur_inst = extra;
            expect_mesh = 0;
            continue;
        }
        if (kind == RT_EV_TRI) {
            tri_events++;
            continue;
        }
        if (kind == RT_EV_HIT) {
            last_hit_prim = extra;
            last_hit_tree = tree;
            continue;
        }
        node_events++;
        uint *expect = tree == RT_TREE_SCENE ? &expect_scene : &expect_mesh;
        if (tree != RT_TREE_SCENE && tree != cur_inst)
            ok = 0;
        if (node != *expect) {
            ok = 0;
            fprintf(stderr, "step %d: node %u, expected %u\n", e, node, *expect);
        }
        uint base = tree == RT_TREE_SCENE ? s->header.scene_node_offset : s->inst[tree].node_offset;
        const RtNode *n = &s->nodes[base + node];
        if (kind == RT_EV_MISS)
            *expect = extra, ok &= extra == n->skip;
        else if (kind == RT_EV_ENTER)
            *expect = node + 1, ok &= n->leaf == 0u;
        else
            *expect = n->skip, ok &= n->leaf == extra && n->leaf != 0u;
    }
    printf("step log: %d events for one ray (hit inst %u prim %u t %g)\n", g_log_n, h.inst, h.prim, h.t);
    CHECK(ok, "the step log does not follow the ropes");
    CHECK(expect_scene == s->header.scene_node_count, "the scene walk ended at %u, not %u", expect_scene,
          s->header.scene_node_count);
    CHECK(node_events == st.nodes && tri_events == st.tris, "log vs stats: %u/%u nodes, %u/%u tris", node_events,
          st.nodes, tri_events, st.tris);
    CHECK(last_hit_prim == h.prim && last_hit_tree == h.inst, "the last hit event (%u, %u) is not the hit", last_hit_tree,
          last_hit_prim);
    CHECK(g_log_n > 5, "too few events");
}

int main(void)
{
    test_numeric();
    test_triangle();
    test_watertight();
    test_slab();
    test_traversal();
    test_step_log();
    return rt_test_finish("test_kernels");
}
