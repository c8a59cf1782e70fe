/* test_ftz - the kernels give the same bits when every float operation flushes denormals, as a
 * GPU does (NVIDIA's GL compiler flushes fp32 denormals; C keeps them).
 *
 * Two CPU renderers run the same frames: one with the default floating-point environment, one
 * whose worker threads start with the SSE control bits FTZ (results that would be denormal are
 * 0) and DAZ (denormal inputs read as 0) set - threads inherit the creating thread's
 * environment, so the main thread sets them only around rt_cpu_create. Every pass image (G-buffer,
 * low-res, rows, upsampled, colour) must be bit-identical. The kernels flush the values they
 * decide on (rt_ftz, intersect.h) and keep a spawned ray well clear of the underflow range
 * (spawn.h); where one is missed, this test sees it on the CPU of any machine, without a GPU.
 * Found on an H200: a path leaving builtin:cornell's floor-wall edge got a denormal barycentric
 * (0 on the GPU), and a shadow ray leaving the floor (y = 0) from the smallest normal float above
 * it met the floor at t = +0 on the GPU and -0 in C (a lost light sample in 21 % of kernel-check's
 * pixels). The first two frames below are those two. With spawn.h's old step from zero this
 * test fails, the first frame at its low-res pixel 11 with the value kernel-check's GL gave there
 * on the H200 (0x1.2ed6a4p-5), and cornell at 16 spp too; the flushes of rt_exp, rt_powu and the
 * upsampling weight are not exercised by these frames (they are there because a GPU flushes
 * those values too). */
#include "backend_cpu/rt_cpu.h"
#include "core/rt_frame.h"
#include "rt_test.h"
#include "rt_test_scene.h"
#include <stdio.h>
#include <string.h>
#if defined(__SSE2__)
#include <pmmintrin.h>
#include <xmmintrin.h>

typedef struct frame_case {
    const char *scene;
    uint32_t w, h, spp, scale, upsample, seed;
    int nee;
    float env; /* < 0: the scene's default */
} frame_case;

static rt_cpu_renderer *renderer(int flush)
{
    rt_cpu_desc d;
    rt_cpu_desc_default(&d);
    d.threads = 2;
    d.progress = 0;
    rt_cpu_renderer *r = NULL;
    unsigned int saved = _mm_getcsr();
    if (flush) {
        _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
        _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    }
    rt_status st = rt_cpu_create(&d, &r);
    _mm_setcsr(saved);
    REQUIRE(st == RT_OK, "cpu: %s", rt_last_error());
    return r;
}

static void check(rt_cpu_renderer *keep, rt_cpu_renderer *flush, const frame_case *c)
{
    rt_scene *scene;
    rt_accel *accel;
    rt_render_data *rd;
    rt_test_scene(c->scene, c->nee, &scene, &accel, &rd);
    rt_frame_options fo = rt_frame_options_default();
    fo.width = c->w;
    fo.height = c->h;
    fo.spp = c->spp;
    fo.bounces = 2;
    fo.scale = c->scale;
    fo.upsample = c->upsample;
    fo.seed = c->seed;
    if (c->env >= 0.0f) {
        fo.env_set = 1;
        fo.env[0] = fo.env[1] = fo.env[2] = c->env;
    }
    RtFrame f;
    REQUIRE(rt_frame_make(scene, &fo, &f) == RT_OK, "frame: %s", rt_last_error());
    if (c->nee)
        REQUIRE(rt_frame_enable_nee(&f, rd), "%s: NEE not enabled", c->scene);
    RtRenderData view = rt_render_data_view(rd);
    RtKernelData kd = rt_accel_kernel_data(accel);
    kd.render = &view;
    rt_cpu_images a, b;
    REQUIRE(rt_cpu_render(keep, &kd, &f, &a) == RT_OK, "render: %s", rt_last_error());
    REQUIRE(rt_cpu_render(flush, &kd, &f, &b) == RT_OK, "render: %s", rt_last_error());
    char what[160];
    snprintf(what, sizeof what, "%s %ux%u, %u spp, scale %u, upsample %u, seed %u%s", c->scene, c->w, c->h, c->spp,
             c->scale, c->upsample, c->seed, c->nee ? ", nee" : "");
    const size_t full = (size_t)c->w * c->h, lo = (size_t)f.lo_width * f.lo_height;
    const char *k = "kept", *z = "flushed";
    size_t bad = rt_test_image_diffs(what, "G-buffer", a.gbuf, b.gbuf, full, sizeof *a.gbuf / 4, c->w, k, z);
    bad += rt_test_image_diffs(what, "indirect", a.lowres, b.lowres, lo, 4, f.lo_width, k, z);
    if (c->scale > 1) {
        bad += rt_test_image_diffs(what, "upsample rows", a.rows, b.rows, (size_t)c->w * f.lo_height, 4, c->w, k, z);
        bad += rt_test_image_diffs(what, "upsample cols", a.upsampled, b.upsampled, full, 4, c->w, k, z);
    }
    bad += rt_test_image_diffs(what, "colour", a.color, b.color, full, 4, c->w, k, z);
    if (bad == 0)
        printf("test_ftz: %s: every pass image identical\n", what);
    rt_cpu_images_free(&a);
    rt_cpu_images_free(&b);
    rt_render_data_release(rd);
    rt_accel_release(accel);
    rt_scene_release(scene);
}

int main(void)
{
    /* kernel-check's indirect frame (the lost light samples) and gpu_bench's cornell reference
     * frame (the corner's barycentric), then the same scenes at users' sample counts */
    static const frame_case cases[] = {
        {"builtin:cornell", 40, 23, 2, 1, RT_UPSAMPLE_BILINEAR, 7, 1, -1.0f},
        {"builtin:cornell", 160, 90, 1, 2, RT_UPSAMPLE_RETRACE, 0, 0, 0.6f},
        {"builtin:cornell", 160, 90, 16, 2, RT_UPSAMPLE_RETRACE, 3, 1, -1.0f},
        {"builtin:cornell", 160, 90, 16, 1, RT_UPSAMPLE_RETRACE, 5, 0, 0.6f},
        {RT_SHARED_DIR "/scenes/simple_instancing/SimpleInstancing.glb", 96, 54, 16, 2, RT_UPSAMPLE_RETRACE, 1, 0, 1.0f},
        {RT_SHARED_DIR "/scenes/emissive_strength_test/EmissiveStrengthTest.glb", 96, 54, 8, 2, RT_UPSAMPLE_RETRACE, 2, 1, -1.0f},
    };
    rt_cpu_renderer *keep = renderer(0), *flush = renderer(1);
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i)
        check(keep, flush, &cases[i]);
    rt_cpu_release(keep);
    rt_cpu_release(flush);
    return rt_test_finish("test_ftz");
}
#else
int main(void)
{
    printf("test_ftz: no SSE control register on this CPU: nothing to emulate\n");
    return 77;
}
#endif
