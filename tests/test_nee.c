/* test_nee - next-event estimation (core/kernels/light.h) is unbiased: its mean agrees with the
 * pure path tracer's.
 *
 * Per scene (builtin:cornell; EmissiveStrengthTest, lit only by its 60 emitters), the indirect
 * pass at scale 1, 2 bounces, runs every path of every pixel on its own (rt_indirect_chunk over
 * [s, s+1)), once without and once with RT_FRAME_NEE (other seeds, so the two are independent),
 * and keeps per pixel and channel the sum and sum of squares. Per 8x8 block and channel, the
 * block means of the two estimators differ by z standard errors, the error from the per-pixel
 * sample variances (var(block mean) = sum over the block of var_p / N / 64^2). Every |z| must be
 * below 4.
 *
 * Built a second time as test_nee_broken (tests/nee.cmake) with RT_NEE_MIS_SCALE 2 (the light
 * samples' MIS weight doubled): that build passes only if some |z| is at least 4 in each scene,
 * so the test is seen to catch a wrong weight. Both print the largest |z| and where it is. */
#include "core/kernels/gbuffer.h"
#include "core/kernels/indirect.h"
#include "core/rt_frame.h"
#include "core/rt_render_data.h"
#include "core/rt_accel.h"
#include "io/rt_io.h"
#include "rt_test.h"
#include "rt_test_scene.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef RT_TEST_NEE_BROKEN
#define RT_TEST_NEE_BROKEN 0
#endif

enum { BLOCK = 8 };

typedef struct moments {
    double *sum, *sq; /* 3 per pixel */
} moments;

/* N paths of every pixel, one at a time, into m */
static void run(const RtKernelData *kd, RtFrame f, uint32_t n, moments *m)
{
    f.spp = n + 1u; /* rt_indirect_chunk returns the running sum below spp: one path's value */
    for (uint32_t y = 0; y < f.height; ++y)
        for (uint32_t x = 0; x < f.width; ++x) {
            size_t p = 3u * ((size_t)y * f.width + x);
            for (uint32_t s = 0; s < n; ++s) {
                vec4 v = rt_indirect_chunk(kd, f, x, y, s, s + 1u, make_vec4(0.0f, 0.0f, 0.0f, 0.0f));
                const double c[3] = {v.x, v.y, v.z};
                for (int k = 0; k < 3; ++k) {
                    m->sum[p + k] += c[k];
                    m->sq[p + k] += c[k] * c[k];
                }
            }
        }
}

/* the block mean and the variance of that mean, channel k of block (bx, by) */
static void block_stats(const moments *m, uint32_t w, uint32_t n, uint32_t bx, uint32_t by, int k, double *mean,
                        double *var)
{
    double s = 0.0, v = 0.0;
    for (uint32_t y = by * BLOCK; y < (by + 1) * BLOCK; ++y)
        for (uint32_t x = bx * BLOCK; x < (bx + 1) * BLOCK; ++x) {
            size_t p = 3u * ((size_t)y * w + x) + (size_t)k;
            double mu = m->sum[p] / n;
            s += mu;
            v += fmax(0.0, (m->sq[p] - n * mu * mu) / (n - 1.0)) / n;
        }
    *mean = s / (BLOCK * BLOCK);
    *var = v / ((double)BLOCK * BLOCK * BLOCK * BLOCK);
}

static void check_scene(const char *name, const char *path, uint32_t w, uint32_t h, uint32_t n)
{
    rt_scene *scene;
    rt_accel *accel;
    rt_render_data *rd;
    rt_test_scene(path, 1, &scene, &accel, &rd);

    rt_frame_options fo = rt_frame_options_default();
    fo.width = w;
    fo.height = h;
    fo.bounces = 2;
    fo.scale = 1;
    RtFrame f;
    REQUIRE(rt_frame_make(scene, &fo, &f) == RT_OK, "%s", rt_last_error());

    RtGBufferTexel *gbuf = malloc((size_t)w * h * sizeof *gbuf);
    moments pt = {calloc((size_t)w * h * 3, sizeof(double)), calloc((size_t)w * h * 3, sizeof(double))};
    moments ne = {calloc((size_t)w * h * 3, sizeof(double)), calloc((size_t)w * h * 3, sizeof(double))};
    REQUIRE(gbuf && pt.sum && pt.sq && ne.sum && ne.sq, "out of memory");
    RtRenderData view = rt_render_data_view(rd);
    RtKernelData kd = rt_accel_kernel_data(accel);
    kd.render = &view;
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x)
            gbuf[(size_t)y * w + x] = rt_gbuffer_pixel(&kd, f, x, y);
    view.gbuf = gbuf;

    f.seed = 1;
    run(&kd, f, n, &pt);
    f.seed = 2;
    REQUIRE(rt_frame_enable_nee(&f, rd), "%s: NEE not enabled", name);
    run(&kd, f, n, &ne);

    double zmax = 0.0, se_pt = 0.0, se_ne = 0.0;
    uint32_t at_x = 0, at_y = 0;
    int at_k = 0, blocks = 0;
    for (uint32_t by = 0; by < h / BLOCK; ++by)
        for (uint32_t bx = 0; bx < w / BLOCK; ++bx)
            for (int k = 0; k < 3; ++k) {
                double m0, v0, m1, v1;
                block_stats(&pt, w, n, bx, by, k, &m0, &v0);
                block_stats(&ne, w, n, bx, by, k, &m1, &v1);
                ++blocks;
                if (!(v0 + v1 > 0.0)) {
                    CHECK(m0 == m1, "%s: block (%u, %u) channel %d: no variance, means %g and %g", name, bx, by, k,
                          m0, m1);
                    continue;
                }
                double z = (m1 - m0) / sqrt(v0 + v1);
                if (fabs(z) > zmax) {
                    zmax = fabs(z);
                    at_x = bx;
                    at_y = by;
                    at_k = k;
                    se_pt = sqrt(v0) / (m0 > 0.0 ? m0 : 1.0);
                    se_ne = sqrt(v1) / (m1 > 0.0 ? m1 : 1.0);
                }
            }
    printf("test_nee%s: %s %ux%u, %u paths per pixel each: max |z| %.2f over %d block-channels (block %u,%u "
           "channel %d; relative standard error there: path tracing %.4f, NEE %.4f)\n",
           RT_TEST_NEE_BROKEN ? " (MIS weight x2)" : "", name, w, h, n, zmax, blocks, at_x, at_y, at_k, se_pt, se_ne);
    if (RT_TEST_NEE_BROKEN)
        CHECK(zmax >= 4.0, "%s: a doubled MIS weight went unnoticed (max |z| %.2f)", name, zmax);
    else
        CHECK(zmax < 4.0, "%s: NEE and path tracing disagree by %.2f standard errors", name, zmax);
    free(gbuf);
    free(pt.sum);
    free(pt.sq);
    free(ne.sum);
    free(ne.sq);
    rt_render_data_release(rd);
    rt_accel_release(accel);
    rt_scene_release(scene);
}

int main(void)
{
    check_scene("builtin:cornell", "builtin:cornell", 64, 48, 512);
    check_scene("EmissiveStrengthTest", RT_SHARED_DIR "/scenes/emissive_strength_test/EmissiveStrengthTest.glb", 64,
                48, 512);
    return rt_test_finish(RT_TEST_NEE_BROKEN ? "test_nee_broken" : "test_nee");
}
