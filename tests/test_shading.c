/* test_shading - the shading kernels (core/kernels: rng, mathx, sampling, texture, material,
 * spawn, upsample, compose, gbuffer, indirect) and the host-side frame / render data.
 * Sizes are kept small for CI on 2 cores (well under 10 s). */
#include "core/kernels/rng.h"
#include "core/kernels/mathx.h"
#include "core/kernels/sampling.h"
#include "core/kernels/texture.h"
#include "core/kernels/material.h"
#include "core/kernels/spawn.h"
#include "core/kernels/upsample.h"
#include "core/kernels/compose.h"
#include "core/kernels/gbuffer.h"
#include "core/kernels/indirect.h"
#include "core/rt_frame.h"
#include "core/rt_render_data.h"
#include "core/rt_accel.h"
#include "rt_test.h"

#include <math.h>
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#include <string.h>

/* a test-local generator (the kernels' rng is under test) */
static uint64_t g_state = 0x853c49e6748fea9bull;
static double urand(void)
{
    g_state = g_state * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(g_state >> 11) * (1.0 / 9007199254740992.0);
}

static vec3 uniform_sphere(void)
{
    double z = 2.0 * urand() - 1.0, phi = 2.0 * M_PI * urand(), r = sqrt(fmax(0.0, 1.0 - z * z));
    return make_vec3((float)(r * cos(phi)), (float)(r * sin(phi)), (float)z);
}

/* ------------------------------------------------------------------------------------ rng */
static void test_rng(void)
{
    enum { BINS = 64, N = 64000 };
    unsigned hist[BINS] = {0};
    double sum = 0.0, prod = 0.0;
    float lo = 1.0f, hi = 0.0f;
    for (uint i = 0; i < N; ++i) {
        float a = rt_rng_float(i, 3u, 1u, RT_DIM_DIR_U, 7u);
        float b = rt_rng_float(i, 3u, 1u, RT_DIM_DIR_V, 7u);
        hist[(int)(a * BINS)]++;
        sum += a;
        prod += (double)a * b;
        lo = a < lo ? a : lo;
        hi = a > hi ? a : hi;
    }
    double chi2 = 0.0, e = (double)N / BINS;
    for (int k = 0; k < BINS; ++k)
        chi2 += (hist[k] - e) * (hist[k] - e) / e;
    /* 63 degrees of freedom: the 99.99th percentile is about 116 */
    CHECK(chi2 < 116.0, "rng chi^2 %.1f over 64 bins", chi2);
    CHECK(fabs(sum / N - 0.5) < 0.005, "rng mean %.4f", sum / N);
    CHECK(fabs(prod / N - 0.25) < 0.005, "rng dimensions correlated: E[ab] = %.4f", prod / N);
    CHECK(lo >= 0.0f && hi < 1.0f, "rng range [%g, %g]", lo, hi);
    /* a pure function of its counters: the same values in any order, and every input matters */
    uint fwd[256], changed = 0;
    for (uint i = 0; i < 256; ++i)
        fwd[i] = rt_rng_uint(i, i / 3u, i % 5u, i % 7u, 42u);
    for (int i = 255; i >= 0; --i)
        CHECK(rt_rng_uint((uint)i, (uint)i / 3u, (uint)i % 5u, (uint)i % 7u, 42u) == fwd[i], "rng order dependence at %d", i);
    uint base = rt_rng_uint(10u, 20u, 3u, 4u, 5u);
    changed += rt_rng_uint(11u, 20u, 3u, 4u, 5u) != base;
    changed += rt_rng_uint(10u, 21u, 3u, 4u, 5u) != base;
    changed += rt_rng_uint(10u, 20u, 2u, 4u, 5u) != base;
    changed += rt_rng_uint(10u, 20u, 3u, 5u, 5u) != base;
    changed += rt_rng_uint(10u, 20u, 3u, 4u, 6u) != base;
    CHECK(changed == 5, "rng ignores an input (%u of 5 change the value)", changed);
    /* 24-bit floats: exactly k * 2^-24 */
    float f = rt_rng_float(1u, 2u, 3u, 4u, 5u);
    CHECK(f * 16777216.0f == floorf(f * 16777216.0f), "rng float not on the 2^-24 grid: %.9g", f);
}

/* ---------------------------------------------------------------------------------- mathx */
static void test_mathx(void)
{
    double max_rel = 0.0;
    for (int i = 0; i <= 20000; ++i) {
        float x = -87.0f + 175.0f * (float)i / 20000.0f;
        double r = exp((double)x), got = rt_exp(x);
        double rel = fabs(got - r) / r;
        max_rel = rel > max_rel ? rel : max_rel;
    }
    CHECK(max_rel < 3e-7, "rt_exp max relative error %.3g", max_rel);
    CHECK(rt_exp(0.0f) == 1.0f, "rt_exp(0) = %.9g", rt_exp(0.0f));
    CHECK(rt_exp(-100.0f) == 0.0f && isinf(rt_exp(100.0f)), "rt_exp range ends");

    double max_abs = 0.0;
    for (int i = 0; i <= 40000; ++i) {
        float u = (float)i / 40000.0f * 1.5f - 0.25f; /* also outside [0, 1) */
        vec2 cs = rt_cos_sin_2pi(u);
        double a = 2.0 * M_PI * (double)u;
        double e1 = fabs(cs.x - cos(a)), e2 = fabs(cs.y - sin(a));
        max_abs = fmax(max_abs, fmax(e1, e2));
    }
    CHECK(max_abs < 3e-7, "rt_cos_sin_2pi max abs error %.3g", max_abs);

    for (int i = 0; i < 10000; ++i) {
        float x = (float)((urand() - 0.5) * 2e7);
        CHECK(rt_floorf(x) == floorf(x), "rt_floorf(%.9g) = %.9g", x, rt_floorf(x));
    }
    CHECK(rt_floorf(-0.5f) == -1.0f && rt_floorf(3.0f) == 3.0f && rt_floorf(1e30f) == 1e30f, "rt_floorf edges");
    CHECK(rt_powu(0.5f, 10u) == 0.0009765625f && rt_powu(3.0f, 0u) == 1.0f, "rt_powu");

    /* sRGB tables against the formula (double), and the exact 8-bit encode */
    for (uint c = 0; c < 256; ++c) {
        double v = c / 255.0;
        double lin = v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4);
        CHECK(fabs(rt_srgb8_to_linear(c) - lin) <= 1e-7 * fmax(lin, 1e-3), "sRGB decode %u: %.9g vs %.9g", c, rt_srgb8_to_linear(c), lin);
        CHECK(rt_unorm8_to_float(c) == (float)c / 255.0f, "unorm %u", c);
        CHECK(rt_linear_to_srgb8(rt_srgb8_to_linear(c)) == c, "sRGB round trip %u -> %u", c, rt_linear_to_srgb8(rt_srgb8_to_linear(c)));
    }
    int mismatches = 0;
    for (int i = 0; i < 100000; ++i) {
        float x = (float)urand();
        double enc = x <= 0.0031308 ? 12.92 * x : 1.055 * pow(x, 1.0 / 2.4) - 0.055;
        double t = 255.0 * enc;
        uint want = (uint)floor(t + 0.5);
        /* exactly at a rounding boundary the float threshold may decide either way */
        if (rt_linear_to_srgb8(x) != want && fabs(t - floor(t) - 0.5) > 1e-4)
            ++mismatches;
    }
    CHECK(mismatches == 0, "sRGB encode differs from round(255 OETF) at %d points", mismatches);
    CHECK(rt_linear_to_srgb8(-1.0f) == 0u && rt_linear_to_srgb8(7.0f) == 255u && rt_linear_to_srgb8(NAN) == 0u, "encode clamp");
}

/* ------------------------------------------------------------------------------- sampling */
static void test_sampling(void)
{
    /* ONB */
    for (int i = 0; i < 1000; ++i) {
        vec3 n = uniform_sphere();
        if (i == 0)
            n = make_vec3(0.0f, 0.0f, -1.0f);
        RtOnb o = rt_onb_from_normal(n);
        double d1 = v3_dot(o.t, o.b), d2 = v3_dot(o.t, o.n), d3 = v3_dot(o.b, o.n);
        double l1 = v3_dot(o.t, o.t), l2 = v3_dot(o.b, o.b);
        CHECK(fabs(d1) < 1e-6 && fabs(d2) < 1e-6 && fabs(d3) < 1e-6 && fabs(l1 - 1) < 1e-6 && fabs(l2 - 1) < 1e-6,
              "ONB not orthonormal for n = (%g %g %g)", n.x, n.y, n.z);
    }
    enum { N = 200000 };
    /* cosine: pdf integrates to 1 (uniform sphere estimator), E[cos] = 2/3 under the sampler */
    double integ = 0.0, mean_cos = 0.0;
    for (int i = 0; i < N; ++i) {
        integ += rt_pdf_cosine(uniform_sphere()) * 4.0 * M_PI;
        vec3 l = rt_sample_cosine((float)urand(), (float)urand());
        mean_cos += l.z;
        if (i < 1000)
            CHECK(fabs(v3_dot(l, l) - 1.0) < 1e-6 && l.z >= 0.0f, "cosine sample not a unit upper direction");
    }
    CHECK(fabs(integ / N - 1.0) < 0.01, "cosine pdf integrates to %.4f", integ / N);
    CHECK(fabs(mean_cos / N - 2.0 / 3.0) < 0.003, "cosine sampling mean cos %.4f (2/3)", mean_cos / N);

    /* GGX VNDF: the reflected pdf integrates to 1 over the sphere, the sampler follows it (the
     * share of samples in a cone around the mirror direction matches the integral of the pdf
     * there), and the weight F G2/G1 with F0 = 1 never exceeds 1 */
    const float alphas[3] = {0.3f, 0.6f, 1.0f};
    const float views[3] = {0.95f, 0.6f, 0.2f};
    for (int ai = 0; ai < 3; ++ai) {
        for (int vi = 0; vi < 3; ++vi) {
            float a = alphas[ai], vz = views[vi];
            vec3 v = make_vec3(sqrtf(1.0f - vz * vz), 0.0f, vz);
            vec3 mirror = make_vec3(-v.x, 0.0f, v.z);
            double integ_g = 0.0, cone_pdf = 0.0;
            int n = 100000;
            for (int i = 0; i < n; ++i) {
                vec3 l = uniform_sphere();
                double p = rt_pdf_ggx_vndf_reflect(v, l, a) * 4.0 * M_PI;
                integ_g += p;
                if (v3_dot(l, mirror) > 0.8f)
                    cone_pdf += p;
            }
            int in_cone = 0;
            float wmax = 0.0f;
            for (int i = 0; i < n; ++i) {
                vec3 h = rt_sample_ggx_vndf(v, a, (float)urand(), (float)urand());
                vec3 l = rt_reflect_about(v, h);
                in_cone += v3_dot(l, mirror) > 0.8f;
                RtBsdfSample s = rt_ggx_sample_local(make_vec3(1.0f, 1.0f, 1.0f), sqrtf(a), v, (float)urand(), (float)urand());
                wmax = fmaxf(wmax, v3_max_comp(s.weight));
            }
            CHECK(fabs(integ_g / n - 1.0) < 0.03, "GGX alpha %.1f v.z %.2f: pdf integrates to %.4f", a, vz, integ_g / n);
            CHECK(fabs(cone_pdf / n - (double)in_cone / n) < 0.02, "GGX alpha %.1f v.z %.2f: sampler %.4f vs pdf %.4f in the cone",
                  a, vz, (double)in_cone / n, cone_pdf / n);
            CHECK(wmax <= 1.0f + 1e-6f, "GGX weight %.7f > 1 for F0 = 1 (alpha %.1f)", wmax, a);
        }
    }
}

/* ------------------------------------------------------------------------ texture, material */
static RtKernelData kd_with(const RtRenderData *rd)
{
    RtKernelData kd;
    memset(&kd, 0, sizeof kd);
    kd.render = rd;
    return kd;
}

static void test_texture(void)
{
    /* 4 x 2 texture, codes chosen so decode tables are hit at known entries */
    uint texels[8];
    for (uint i = 0; i < 8; ++i)
        texels[i] = (i * 30u) | ((255u - i * 30u) << 8) | ((i * 7u) << 16) | ((100u + i) << 24);
    RtTexture tex[2] = {{0u, 4u, 2u, RT_TEX_SRGB | RT_TEX_NEAREST},
                        {0u, 4u, 2u, (RT_WRAP_REPEAT << RT_TEX_WRAP_S_SHIFT) | (RT_WRAP_CLAMP << RT_TEX_WRAP_T_SHIFT)}};
    RtRenderData rd;
    memset(&rd, 0, sizeof rd);
    rd.textures = tex;
    rd.texels = texels;
    RtKernelData kd = kd_with(&rd);
    /* nearest, sRGB: every texel centre gives exactly the table values */
    for (uint y = 0; y < 2; ++y)
        for (uint x = 0; x < 4; ++x) {
            uint c = texels[y * 4 + x];
            vec4 t = rt_tex_sample(&kd, 0, make_vec2((x + 0.5f) / 4.0f, (y + 0.5f) / 2.0f));
            CHECK(t.x == rt_srgb8_to_linear(c & 255u) && t.y == rt_srgb8_to_linear((c >> 8) & 255u) &&
                  t.z == rt_srgb8_to_linear((c >> 16) & 255u) && t.w == rt_unorm8_to_float(c >> 24),
                  "nearest sRGB texel (%u %u)", x, y);
        }
    /* linear, bilinear: centres are exact, the midpoint of two texels is their mean */
    vec4 a = rt_tex_sample(&kd, 1, make_vec2(0.125f, 0.25f));
    CHECK(a.x == rt_unorm8_to_float(0u) && a.y == rt_unorm8_to_float(255u), "bilinear at a texel centre");
    vec4 m = rt_tex_sample(&kd, 1, make_vec2(0.25f, 0.25f));
    CHECK(fabsf(m.x - 0.5f * (rt_unorm8_to_float(0u) + rt_unorm8_to_float(30u))) < 1e-7f, "bilinear midpoint %.7f", m.x);
    /* repeat in s: u and u + 3 agree; u = 0 blends the first and the last texel */
    vec4 r0 = rt_tex_sample(&kd, 1, make_vec2(0.3f, 0.25f)), r1 = rt_tex_sample(&kd, 1, make_vec2(3.3f, 0.25f));
    CHECK(fabsf(r0.x - r1.x) < 1e-5f, "repeat: %.7f vs %.7f", r0.x, r1.x);
    vec4 e = rt_tex_sample(&kd, 1, make_vec2(0.0f, 0.25f));
    CHECK(fabsf(e.x - 0.5f * (rt_unorm8_to_float(0u) + rt_unorm8_to_float(90u))) < 1e-7f, "repeat wraps bilinear at u = 0: %.7f", e.x);
    /* clamp in t: far outside equals the edge row */
    vec4 c0 = rt_tex_sample(&kd, 1, make_vec2(0.125f, -5.0f)), c1 = rt_tex_sample(&kd, 1, make_vec2(0.125f, 0.0f));
    CHECK(c0.x == c1.x && c0.x == rt_unorm8_to_float(0u), "clamp: %.7f vs %.7f", c0.x, c1.x);
    /* mirror: 1.25 reads like 0.75 */
    tex[1].flags = RT_TEX_NEAREST | (RT_WRAP_MIRROR << RT_TEX_WRAP_S_SHIFT);
    vec4 m0 = rt_tex_sample(&kd, 1, make_vec2(1.125f, 0.25f)), m1 = rt_tex_sample(&kd, 1, make_vec2(0.875f, 0.25f));
    CHECK(m0.x == m1.x && m0.x == rt_unorm8_to_float(90u), "mirror: %.7f vs %.7f", m0.x, m1.x);
    CHECK(rt_tex_wrap(NAN, RT_WRAP_REPEAT) == 0.0f && rt_tex_wrap(INFINITY, RT_WRAP_MIRROR) == 0.0f, "non-finite uv");

    /* material: factor x texture, metallic 0 is exactly Lambert with weight = base colour */
    RtMaterial mat;
    memset(&mat, 0, sizeof mat);
    mat.base_color[0] = 0.5f; mat.base_color[1] = 1.0f; mat.base_color[2] = 0.25f; mat.base_color[3] = 1.0f;
    mat.roughness = 1.0f;
    mat.emissive[1] = 2.0f;
    mat.base_color_tex = 0;
    mat.metal_rough_tex = -1;
    mat.emissive_tex = -1;
    rd.materials = &mat;
    RtSurface s = rt_material_eval(&kd, 0u, make_vec2(0.125f, 0.25f));
    CHECK(s.albedo.x == 0.5f * rt_srgb8_to_linear(0u) && s.albedo.y == 1.0f * rt_srgb8_to_linear(255u) &&
          s.emission.y == 2.0f && s.metallic == 0.0f, "material factor x texture");
    for (int i = 0; i < 100; ++i) {
        vec3 n = uniform_sphere();
        RtBsdfSample b = rt_bsdf_sample(s, n, n, n, (float)urand(), (float)urand(), (float)urand());
        CHECK(b.weight.x == s.albedo.x && b.weight.y == s.albedo.y && b.weight.z == s.albedo.z && v3_dot(b.dir, n) > 0.0f,
              "metallic 0 is not exactly Lambert");
    }
}

/* ---------------------------------------------------------------------------------- upsample */
typedef struct synth {
    RtFrame f;
    RtGBufferTexel *gbuf;
    vec4 *lowres, *rows, *up;
    RtRenderData rd;
    RtKernelData kd;
} synth;

static void synth_free(synth *s)
{
    free(s->gbuf);
    free(s->lowres);
    free(s->rows);
    free(s->up);
}

/* A W x H G-buffer of a step: x < edge at depth 1, the rest at depth zfar (both facing the
 * camera), the indirect value 1 on the near and 0 on the far side; pixels with miss_col miss. */
static void synth_make(synth *s, uint W, uint H, uint scale, uint mode, uint edge, float zfar, int miss_col)
{
    memset(s, 0, sizeof *s);
    RtFrame *f = &s->f;
    f->width = W;
    f->height = H;
    f->scale = scale;
    f->lo_width = (W + scale - 1) / scale;
    f->lo_height = (H + scale - 1) / scale;
    f->upsample = mode;
    f->sigma_spatial = RT_FRAME_DEFAULT_SIGMA_SPATIAL;
    f->sigma_depth = RT_FRAME_DEFAULT_SIGMA_DEPTH;
    f->sigma_normal = RT_FRAME_DEFAULT_SIGMA_NORMAL;
    f->radius = RT_FRAME_DEFAULT_RADIUS;
    s->gbuf = calloc((size_t)W * H, sizeof *s->gbuf);
    s->lowres = calloc((size_t)f->lo_width * f->lo_height, sizeof(vec4));
    s->rows = calloc((size_t)W * f->lo_height, sizeof(vec4));
    s->up = calloc((size_t)W * H, sizeof(vec4));
    for (uint y = 0; y < H; ++y)
        for (uint x = 0; x < W; ++x) {
            RtGBufferTexel *g = &s->gbuf[y * W + x];
            int miss = (int)x == miss_col;
            g->inst = miss ? RT_INVALID_ID : 0u;
            g->prim = miss ? RT_INVALID_ID : 0u;
            g->depth = miss ? INFINITY : (x < edge ? 1.0f : zfar) * (1.0f + 0.001f * (float)y);
            g->ns[2] = miss ? 0.0f : 1.0f;
            g->albedo[0] = g->albedo[1] = g->albedo[2] = 0.5f;
        }
    for (uint ly = 0; ly < f->lo_height; ++ly)
        for (uint lx = 0; lx < f->lo_width; ++lx) {
            uint x = lx * scale;
            int miss = (int)x == miss_col;
            float v = x < edge ? 1.0f : 0.0f;
            if (scale == 1)
                v = (float)urand(); /* identity test: arbitrary values */
            s->lowres[ly * f->lo_width + lx] = make_vec4(miss ? 0.0f : v, miss ? 0.0f : v * 0.5f, 0.0f, miss ? 0.0f : 1.0f);
        }
    s->rd.gbuf = s->gbuf;
    s->rd.lowres = s->lowres;
    s->rd.rows = s->rows;
    s->rd.upsampled = s->up;
    s->kd = kd_with(&s->rd);
}

static void synth_run(synth *s)
{
    for (uint ly = 0; ly < s->f.lo_height; ++ly)
        for (uint x = 0; x < s->f.width; ++x)
            s->rows[ly * s->f.width + x] = rt_upsample_rows_pixel(&s->kd, s->f, x, ly);
    for (uint y = 0; y < s->f.height; ++y)
        for (uint x = 0; x < s->f.width; ++x)
            s->up[y * s->f.width + x] = rt_upsample_cols_pixel(&s->kd, s->f, x, y);
}

static void test_upsample(void)
{
    /* scale 1: every mode is the identity */
    for (uint mode = 0; mode <= RT_UPSAMPLE_JOINT_BILATERAL; ++mode) {
        synth s;
        synth_make(&s, 13, 7, 1, mode, 6, 10.0f, 4);
        synth_run(&s);
        int bad = 0;
        for (uint i = 0; i < 13 * 7; ++i) {
            vec4 a = s.up[i], b = s.lowres[i];
            bad += a.x != b.x || a.y != b.y || a.z != b.z || (b.w > 0.0f) != (a.w > 0.0f);
        }
        CHECK(bad == 0, "mode %u at scale 1 is not the identity (%d pixels)", mode, bad);
        synth_free(&s);
    }
    /* scale 2 at a depth edge between x = 10 and 11 (odd: interpolated pixels on both sides):
     * joint-bilateral keeps it sharp, bilinear blurs it */
    double err[3] = {0, 0, 0};
    for (uint mode = 0; mode <= RT_UPSAMPLE_JOINT_BILATERAL; ++mode) {
        synth s;
        synth_make(&s, 24, 8, 2, mode, 11, 10.0f, 17);
        synth_run(&s);
        for (uint y = 0; y < 8; ++y)
            for (uint x = 0; x < 24; ++x) {
                vec4 u = s.up[y * 24 + x];
                if ((int)x == 17) {
                    CHECK(u.x == 0.0f && u.w == 0.0f, "a miss pixel got indirect light (mode %u)", mode);
                    continue;
                }
                float want = x < 11 ? 1.0f : 0.0f;
                CHECK(u.w == 1.0f, "mode %u: pixel (%u %u) has no data", mode, x, y);
                err[mode] = fmax(err[mode], fabs(u.x - want));
            }
        /* the miss column never leaks into its neighbours: x = 16 and 18 see only far samples */
        CHECK(s.up[3 * 24 + 16].x == 0.0f && s.up[3 * 24 + 18].x == 0.0f, "miss mixed into hits");
        synth_free(&s);
    }
    CHECK(err[RT_UPSAMPLE_JOINT_BILATERAL] < 1e-3, "joint-bilateral blurs the depth edge: max error %.4f", err[2]);
    CHECK(err[RT_UPSAMPLE_BILINEAR] > 0.2, "bilinear should blur the edge (max error %.4f)", err[1]);
    /* compose: emission + upsampled x max(albedo, RT_DEMOD_MIN) */
    synth s;
    synth_make(&s, 4, 2, 1, RT_UPSAMPLE_NEAREST, 2, 1.0f, 3);
    s.gbuf[0].emission[0] = 0.25f;
    s.gbuf[3].emission[2] = 0.75f; /* the miss: env */
    s.up[0] = make_vec4(0.5f, 0.25f, 2.0f, 1.0f);
    s.gbuf[0].albedo[2] = 0.0f;
    vec4 c = rt_compose_pixel(&s.kd, s.f, 0, 0);
    CHECK(c.x == 0.25f + 0.5f * 0.5f && c.y == 0.25f * 0.5f && c.z == 2.0f * RT_DEMOD_MIN, "compose (%g %g %g)", c.x, c.y, c.z);
    vec4 cm = rt_compose_pixel(&s.kd, s.f, 3, 0);
    CHECK(cm.x == 0.0f && cm.z == 0.75f, "compose of a miss is its emission");
    uvec4 t = rt_tonemap_pixel(make_vec4(0.0f, 1.0f, 0.2140f, 1.0f));
    CHECK(t.x == 0u && t.y == 255u && t.z == 127u && t.w == 255u, "tone map (%u %u %u)", t.x, t.y, t.z);
    synth_free(&s);
}

/* ------------------------------------------------------------------- scenes through the kernels */
static rt_mesh *add_mesh(rt_scene *sc, uint32_t nv, uint32_t nt)
{
    rt_mesh *m = rt_scene_add_mesh(sc);
    m->name = strdup("test");
    m->num_vertices = nv;
    m->num_tris = nt;
    m->positions = calloc(3 * nv, sizeof(float));
    m->indices = calloc(3 * nt, sizeof(uint32_t));
    m->tri_submesh = calloc(nt, sizeof(uint32_t));
    m->num_submeshes = 1;
    return m;
}

static void one_material(rt_scene *sc, float albedo, float emission)
{
    rt_material *mat = rt_scene_add_material(sc);
    rt_material_default(mat);
    mat->base_color[0] = mat->base_color[1] = mat->base_color[2] = albedo;
    mat->emissive[0] = mat->emissive[1] = mat->emissive[2] = emission;
    sc->instance_materials = calloc(1, sizeof(uint32_t));
    sc->num_instance_materials = 1;
}

typedef struct bound {
    rt_accel *accel;
    rt_render_data *rd;
    RtRenderData view;
    RtKernelData kd;
} bound;

static int bind_scene(const rt_scene *sc, bound *b)
{
    rt_accel_desc desc;
    memset(&desc, 0, sizeof desc);
    desc.build = rt_build_desc_defaults(desc.build);
    desc.flatten = RT_FLATTEN_OFF;
    if (rt_accel_build(sc, &desc, &b->accel) != RT_OK || rt_render_data_build(sc, b->accel, &b->rd) != RT_OK) {
        fprintf(stderr, "bind: %s\n", rt_last_error());
        return 0;
    }
    b->view = rt_render_data_view(b->rd);
    b->kd = rt_accel_kernel_data(b->accel);
    b->kd.render = &b->view;
    return 1;
}

static void unbind(bound *b)
{
    rt_render_data_release(b->rd);
    rt_accel_release(b->accel);
}

/* random rotation * scale, translation; 3x4 row-major */
static void random_transform(double m[12], double scale, double offset)
{
    double q[4], n = 0.0;
    for (int k = 0; k < 4; ++k) {
        q[k] = urand() - 0.5;
        n += q[k] * q[k];
    }
    n = sqrt(n);
    double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
    double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                   2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                   2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)};
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j)
            m[4 * i + j] = r[3 * i + j] * scale * (j == 1 ? 0.5 + urand() : 1.0); /* a little shear/anisotropy */
        m[4 * i + 3] = (urand() - 0.5) * offset;
    }
}

/* Spawn: rays leaving random triangles under random instance transforms never hit the triangle
 * they left (offset alone, without the retry of rt_trace_spawned). */
static void test_spawn(void)
{
    const double scales[5] = {1e-4, 1e-2, 1.0, 1e2, 1e4};
    int self_hits = 0, tried = 0, grazing = 0;
    for (int si = 0; si < 5; ++si) {
        double sc_ = scales[si];
        rt_scene *sc = rt_scene_new("test:spawn");
        enum { TRIS = 24 };
        rt_mesh *m = add_mesh(sc, 3 * TRIS, TRIS);
        for (uint32_t t = 0; t < TRIS; ++t) {
            /* isolated triangles far from the object origin (cancellation in the transform) */
            double cx = (urand() - 0.5) * 40.0 + 100.0, cy = (urand() - 0.5) * 40.0, cz = (urand() - 0.5) * 40.0;
            for (int k = 0; k < 3; ++k) {
                m->positions[9 * t + 3 * k + 0] = (float)((cx + (urand() - 0.5) * 2.0) * sc_);
                m->positions[9 * t + 3 * k + 1] = (float)((cy + (urand() - 0.5) * 2.0) * sc_);
                m->positions[9 * t + 3 * k + 2] = (float)((cz + (urand() - 0.5) * 2.0) * sc_);
                m->indices[3 * t + k] = 3 * t + k;
            }
        }
        one_material(sc, 0.5f, 0.0f);
        for (int i = 0; i < 4; ++i) {
            rt_instance *in = rt_scene_add_instance(sc);
            in->mesh = 0;
            in->material_offset = 0;
            in->node = -1;
            double xf[12];
            random_transform(xf, 1.0, i == 0 ? 0.0 : 200.0 * sc_);
            if (i == 0)
                memcpy(xf, (double[12]){1, 0, 0, -100.0 * sc_, 0, 1, 0, 0, 0, 0, 1, 0}, sizeof xf);
            REQUIRE(rt_instance_set_transform(in, xf), "singular test transform");
        }
        bound b;
        REQUIRE(bind_scene(sc, &b), "binding the spawn scene");
        RtTraceStats st = {0, 0, 0, 0};
        for (uint32_t i = 0; i < sc->num_instances; ++i)
            for (uint32_t t = 0; t < TRIS; ++t) {
                RtInstance inst = b.kd.instances[i];
                /* a point on the triangle in world space, and a ray to it from outside */
                float u = (float)urand(), v = (float)urand();
                if (u + v > 1.0f) { u = 1.0f - u; v = 1.0f - v; }
                vec3 v0 = v3_from_array(m->positions[9 * t], m->positions[9 * t + 1], m->positions[9 * t + 2]);
                vec3 v1 = v3_from_array(m->positions[9 * t + 3], m->positions[9 * t + 4], m->positions[9 * t + 5]);
                vec3 v2 = v3_from_array(m->positions[9 * t + 6], m->positions[9 * t + 7], m->positions[9 * t + 8]);
                vec3 p = rt_inst_point_to_world(inst, v3_add(v3_add(v3_scale(v0, 1.0f - u - v), v3_scale(v1, u)), v3_scale(v2, v)));
                for (int rep = 0; rep < 8; ++rep) {
                    vec3 d = uniform_sphere();
                    vec3 org = v3_sub(p, v3_scale(d, (float)(3.0 * sc_)));
                    RtHit h = rt_trace_closest(&b.kd, rt_make_ray(org, d, 0.0f, INFINITY), &st);
                    if (h.inst != i || h.prim != t)
                        continue; /* occluded by another triangle, or slipped off an edge */
                    RtRay ray = rt_make_ray(org, d, 0.0f, INFINITY);
                    RtShadePoint sp = rt_shade_hit(&b.kd, ray, h);
                    /* leave to either side, grazing directions included */
                    for (int k = 0; k < 4; ++k) {
                        vec3 dir = uniform_sphere();
                        if (k == 3) { /* nearly in the plane */
                            dir = rt_normalize3(v3_add(v3_sub(dir, v3_scale(sp.ng, v3_dot(dir, sp.ng))), v3_scale(sp.ng, 1e-3f)));
                            ++grazing;
                        }
                        RtRay out = rt_spawn_ray(sp.pos, sp.err, sp.ng, dir);
                        RtHit h2 = rt_trace_closest(&b.kd, out, &st);
                        ++tried;
                        self_hits += h2.inst == i && h2.prim == t;
                    }
                }
            }
        unbind(&b);
        rt_scene_release(sc);
    }
    CHECK(tried > 5000, "spawn test ran only %d rays", tried);
    CHECK(self_hits == 0, "spawned rays hit their own triangle %d times of %d (%d grazing)", self_hits, tried, grazing);
}

/* An icosphere (subdivided icosahedron) of radius 1 around the origin, outward normals. */
static void icosphere(rt_scene *sc, int levels, int with_normals)
{
    static const float X = 0.525731112f, Z = 0.850650808f;
    float vs[12][3] = {{-X, 0, Z}, {X, 0, Z}, {-X, 0, -Z}, {X, 0, -Z}, {0, Z, X}, {0, Z, -X},
                       {0, -Z, X}, {0, -Z, -X}, {Z, X, 0}, {-Z, X, 0}, {Z, -X, 0}, {-Z, -X, 0}};
    int ts[20][3] = {{0, 4, 1}, {0, 9, 4}, {9, 5, 4}, {4, 5, 8}, {4, 8, 1}, {8, 10, 1}, {8, 3, 10},
                     {5, 3, 8}, {5, 2, 3}, {2, 7, 3}, {7, 10, 3}, {7, 6, 10}, {7, 11, 6}, {11, 0, 6},
                     {0, 1, 6}, {6, 1, 10}, {9, 0, 11}, {9, 11, 2}, {9, 2, 5}, {7, 2, 11}};
    int nt = 20;
    float *tri = malloc(sizeof(float) * 9 * 20);
    for (int t = 0; t < 20; ++t)
        for (int k = 0; k < 3; ++k)
            memcpy(tri + 9 * t + 3 * k, vs[ts[t][k]], 3 * sizeof(float));
    for (int l = 0; l < levels; ++l) {
        float *nx = malloc(sizeof(float) * 9 * 4 * nt);
        for (int t = 0; t < nt; ++t) {
            float p[6][3];
            for (int k = 0; k < 3; ++k) {
                memcpy(p[k], tri + 9 * t + 3 * k, sizeof p[k]);
                const float *a = tri + 9 * t + 3 * k, *b2 = tri + 9 * t + 3 * ((k + 1) % 3);
                double mx = 0.5 * (a[0] + b2[0]), my = 0.5 * (a[1] + b2[1]), mz = 0.5 * (a[2] + b2[2]);
                double ln = sqrt(mx * mx + my * my + mz * mz);
                p[3 + k][0] = (float)(mx / ln); p[3 + k][1] = (float)(my / ln); p[3 + k][2] = (float)(mz / ln);
            }
            int sub[4][3] = {{0, 3, 5}, {3, 1, 4}, {5, 4, 2}, {3, 4, 5}};
            for (int s = 0; s < 4; ++s)
                for (int k = 0; k < 3; ++k)
                    memcpy(nx + 9 * (4 * t + s) + 3 * k, p[sub[s][k]], 3 * sizeof(float));
        }
        free(tri);
        tri = nx;
        nt *= 4;
    }
    rt_mesh *m = add_mesh(sc, 3 * nt, nt);
    memcpy(m->positions, tri, sizeof(float) * 9 * nt);
    if (with_normals) {
        m->normals = malloc(sizeof(float) * 9 * nt);
        memcpy(m->normals, tri, sizeof(float) * 9 * nt); /* unit sphere: position = normal */
    }
    for (int i = 0; i < 3 * nt; ++i)
        m->indices[i] = (uint32_t)i;
    free(tri);
}

/* The furnace: from inside a closed sphere of albedo a and emission e, black environment, the
 * composed radiance is e * sum_{k <= B} a^k for every pixel, every sample, exactly up to rounding
 * (metallic 0 = exact Lambert; sampled directions below the geometric surface are mirrored, so
 * even interpolated normals lose nothing). Also: at scale 1 the demodulated indirect term times
 * the albedo is the plain estimate, and frame/render-data plumbing works end to end. */
static void test_furnace(void)
{
    const float a = 0.6f, e = 0.5f;
    rt_scene *sc = rt_scene_new("test:furnace");
    icosphere(sc, 2, 1);
    one_material(sc, a, e);
    rt_instance *in = rt_scene_add_instance(sc);
    in->mesh = 0;
    in->material_offset = 0;
    in->node = -1;
    double xf[12] = {3, 0, 0, 1, 0, 3, 0, -2, 0, 0, 3, 0.5}; /* scaled and moved: the instance path */
    REQUIRE(rt_instance_set_transform(in, xf), "furnace transform");
    sc->camera.position[0] = 1.0; sc->camera.position[1] = -2.0; sc->camera.position[2] = 0.5;
    sc->camera.forward[2] = -1.0;
    sc->camera.up[1] = 1.0;
    sc->camera.yfov = 1.2;
    bound b;
    REQUIRE(bind_scene(sc, &b), "binding the furnace");
    CHECK(b.rd->num_normals > 0 && b.rd->num_uvs == 0 && b.rd->num_textures == 0, "render data: normals only");
    rt_frame_options opt = rt_frame_options_default();
    opt.width = 12;
    opt.height = 8;
    opt.spp = 3;
    for (uint32_t B = 0; B <= 3; ++B) {
        opt.bounces = B;
        RtFrame f;
        REQUIRE(rt_frame_make(sc, &opt, &f) == RT_OK, "frame: %s", rt_last_error());
        RtGBufferTexel gb[96];
        vec4 lo[96];
        for (uint y = 0; y < 8; ++y)
            for (uint x = 0; x < 12; ++x)
                gb[y * 12 + x] = rt_gbuffer_pixel(&b.kd, f, x, y);
        b.view.gbuf = gb;
        for (uint y = 0; y < 8; ++y)
            for (uint x = 0; x < 12; ++x)
                lo[y * 12 + x] = rt_indirect_pixel(&b.kd, f, x, y);
        b.view.lowres = lo;
        b.view.upsampled = lo;
        double want = 0.0, ak = 1.0, worst = 0.0;
        for (uint32_t k = 0; k <= B; ++k, ak *= a)
            want += e * ak;
        for (uint i = 0; i < 96; ++i) {
            CHECK(gb[i].inst == 0u && gb[i].depth > 0.0f, "furnace: pixel %u missed the sphere", i);
            vec4 c = rt_compose_pixel(&b.kd, f, i % 12, i / 12);
            worst = fmax(worst, fabs(c.x - want) / want);
        }
        CHECK(worst < 1e-5, "furnace B = %u: relative error %.3g (want %.6f)", B, worst, want);
    }
    b.view.gbuf = NULL;
    b.view.lowres = b.view.upsampled = NULL;
    unbind(&b);
    rt_scene_release(sc);
}

static void test_frame(void)
{
    rt_scene *sc = rt_scene_new("test:frame");
    sc->camera.forward[2] = -1.0;
    sc->camera.up[1] = 1.0;
    sc->camera.yfov = 1.0;
    rt_frame_options o = rt_frame_options_default();
    CHECK(o.spp == 1 && o.bounces == 2 && o.scale == 1 && o.upsample == RT_UPSAMPLE_RETRACE, "defaults");
    o.width = 161;
    o.height = 90;
    o.scale = 2;
    RtFrame f;
    REQUIRE(rt_frame_make(sc, &o, &f) == RT_OK, "frame: %s", rt_last_error());
    CHECK(f.lo_width == 81 && f.lo_height == 45, "lo size %ux%u", f.lo_width, f.lo_height);
    CHECK(f.upsample == RT_UPSAMPLE_RETRACE, "scale 2 frame: upsample %u", f.upsample);
    CHECK(fabs(f.cam_up[1] - tan(0.5)) < 1e-6 && fabs(f.cam_right[0] - tan(0.5) * 161.0 / 90.0) < 1e-6, "camera basis");
    /* the centre pixel's ray of an odd-sized image is the forward axis; depth = t */
    o.width = 9;
    o.height = 5;
    REQUIRE(rt_frame_make(sc, &o, &f) == RT_OK, "frame: %s", rt_last_error());
    RtRay r = rt_camera_ray(f, 4, 2);
    CHECK(fabsf(r.dir.x) < 1e-7f && fabsf(r.dir.y) < 1e-7f && r.dir.z == -1.0f, "centre ray (%g %g %g)", r.dir.x, r.dir.y, r.dir.z);
    o.scale = 3;
    CHECK(rt_frame_make(sc, &o, &f) == RT_ERR_INPUT, "scale 3 accepted");
    o.scale = 1;
    /* scale 1 upsamples nothing: joint-bilateral's demodulation, whatever the mode */
    REQUIRE(rt_frame_make(sc, &o, &f) == RT_OK, "frame: %s", rt_last_error());
    CHECK(f.upsample == RT_UPSAMPLE_JOINT_BILATERAL, "scale 1 frame: upsample %u", f.upsample);
    o.spp = 0;
    CHECK(rt_frame_make(sc, &o, &f) == RT_ERR_INPUT, "spp 0 accepted");
    rt_scene_release(sc);
}

int main(void)
{
    test_rng();
    test_mathx();
    test_sampling();
    test_texture();
    test_upsample();
    test_frame();
    test_spawn();
    test_furnace();
    return rt_test_finish("test_shading");
}
