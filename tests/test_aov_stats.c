/* test_aov_stats - the statistics frames of `render --aov-stats` (core/kernels/stats_aov.h) on
 * both backends, one GL context and one program set for every case.
 *
 * Per case (scene, size, spp, scale, --nee; 2 bounces):
 *   images   rt_cpu_render_stats's pass images equal rt_cpu_render's, and
 *            rt_gl_renderer_render_stats's equal rt_gl_renderer_render's, bit for bit (the
 *            counting kernels change no image); the GL colour equals the CPU's;
 *   records  GL's records equal the CPU's word for word (one accel, so one rope order); the
 *            first differing record is printed with its pass, pixel and bounce;
 *   primary  each camera ray's record equals nodes, tris and rays of rt_trace_closest on
 *            rt_camera_ray in this test (traverse.h's counters, counted here);
 *   indirect a low-res pixel whose G-buffer sample misses traced nothing; a vertex traces per
 *            path at most its shadow ray (--nee) and a spawned ray, which re-queries at most
 *            once (spawn.h): rays <= spp x (2 + nee); the frame traced some bounce rays;
 *   retrace  (scale 2, the default --upsample retrace) a pixel rt_retrace_needed does not pick
 *            traced nothing, the others at most spp/4 x (2 + nee) rays a vertex, some did;
 *   totals   rt_cpu_images_traced's sums are the records'.
 * ctest sets RT_GL_SPP_PER_DISPATCH=1, so the GL counts are summed over one dispatch per path. */
#include "rt_test.h"
#include "rt_test_scene.h"
#include "backend_gl/rt_gl_render.h"
#include "backend_cpu/rt_cpu.h"
#include "core/rt_frame.h"
#include "core/kernels/camera.h"
#include "core/kernels/stats_aov.h"
#include "core/kernels/retrace.h"
#include "io/rt_io.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static rt_gl *g_gl;
static rt_gl_renderer *g_r;
static rt_cpu_renderer *g_cpu;

static void check_case(const char *arg, uint32_t w, uint32_t h, uint32_t spp, uint32_t scale, int nee)
{
    char path[1024], tag[160];
    const int builtin = !strncmp(arg, "builtin:", 8);
    if (builtin)
        snprintf(path, sizeof path, "%s", arg);
    else
        snprintf(path, sizeof path, "%s/scenes/%s", RT_SHARED_DIR, arg);
    snprintf(tag, sizeof tag, "%s %ux%u %u spp scale %u%s", arg, w, h, spp, scale, nee ? " nee" : "");

    rt_scene *scene;
    rt_accel *accel;
    rt_render_data *rd;
    rt_test_scene(path, nee, &scene, &accel, &rd);
    REQUIRE(rt_gl_renderer_set_scene(g_r, accel, rd) == RT_OK, "%s", rt_last_error());
    rt_frame_options fo = rt_frame_options_default();
    fo.width = w;
    fo.height = h;
    fo.spp = spp;
    fo.bounces = 2;
    fo.scale = scale;
    if (!builtin) { /* lit by a uniform environment besides its emitters */
        fo.env_set = 1;
        fo.env[0] = fo.env[1] = fo.env[2] = 0.6f;
    }
    RtFrame frame;
    REQUIRE(rt_frame_make(scene, &fo, &frame) == RT_OK, "%s", rt_last_error());
    if (nee)
        rt_frame_enable_nee(&frame, rd);

    RtRenderData view = rt_render_data_view(rd);
    RtKernelData kd = rt_accel_kernel_data(accel);
    kd.render = &view;
    rt_cpu_images cpu, cpus, gl, gls;
    REQUIRE(rt_cpu_render(g_cpu, &kd, &frame, &cpu) == RT_OK, "%s", rt_last_error());
    REQUIRE(rt_cpu_render_stats(g_cpu, &kd, &frame, &cpus) == RT_OK, "%s", rt_last_error());
    REQUIRE(rt_gl_renderer_render(g_r, &frame, &gl, NULL) == RT_OK, "%s", rt_last_error());
    REQUIRE(rt_gl_renderer_render_stats(g_r, &frame, &gls) == RT_OK, "%s", rt_last_error());
    REQUIRE(!cpu.aov && !gl.aov && cpus.aov && gls.aov, "%s: records only from the statistics frames", tag);

    const char *d = rt_cpu_images_differ(&cpu, &cpus);
    CHECK(!d, "%s: the CPU statistics kernels' %s image differs from the normal kernels'", tag, d);
    d = rt_cpu_images_differ(&gl, &gls);
    CHECK(!d, "%s: the GL statistics programs' %s image differs from the normal programs'", tag, d);
    const size_t full = (size_t)w * h, lo = (size_t)frame.lo_width * frame.lo_height;
    CHECK(!memcmp(cpu.color, gl.color, full * sizeof *cpu.color), "%s: GL colour differs from the CPU's", tag);

    const int retrace = rt_frame_retraces(frame);
    CHECK(cpus.aov_retrace == (uint32_t)retrace && gls.aov_retrace == (uint32_t)retrace, "%s: retrace records %u/%u",
          tag, cpus.aov_retrace, gls.aov_retrace);
    const size_t ind_end = full + lo * frame.bounces;
    const size_t records = ind_end + (retrace ? full * frame.bounces : 0u);
    CHECK(records == rt_aov_records(frame), "%s: %zu records, stats_aov.h counts %u", tag, records,
          rt_aov_records(frame));
    size_t differ = 0;
    for (size_t i = 0; i < records * RT_AOV_WORDS; ++i) {
        if (cpus.aov[i] == gls.aov[i])
            continue;
        if (differ++ == 0) {
            const size_t rec = i / RT_AOV_WORDS;
            if (rec < full)
                printf("  %s: G-buffer record of pixel (%zu, %zu) word %zu: CPU %u, GL %u\n", tag, rec % w, rec / w,
                       i % RT_AOV_WORDS, cpus.aov[i], gls.aov[i]);
            else if (rec < ind_end)
                printf("  %s: indirect record of low-res pixel %zu, vertex %zu, word %zu: CPU %u, GL %u\n", tag,
                       (rec - full) / frame.bounces, (rec - full) % frame.bounces, i % RT_AOV_WORDS, cpus.aov[i],
                       gls.aov[i]);
            else
                printf("  %s: retrace record of pixel %zu, vertex %zu, word %zu: CPU %u, GL %u\n", tag,
                       (rec - ind_end) / frame.bounces, (rec - ind_end) % frame.bounces, i % RT_AOV_WORDS,
                       cpus.aov[i], gls.aov[i]);
        }
    }
    CHECK(differ == 0, "%s: %zu record words differ between GL and CPU", tag, differ);

    size_t primary_bad = 0;
    for (size_t i = 0; i < full; ++i) {
        RtTraceStats st = rt_aov_zero();
        rt_trace_closest(&kd, rt_camera_ray(frame, (uint)(i % w), (uint)(i / w)), &st);
        const uint32_t *a = cpus.aov + RT_AOV_WORDS * i;
        if (a[RT_AOV_NODES] != st.nodes || a[RT_AOV_TRIS] != st.tris || a[RT_AOV_RAYS] != st.rays) {
            if (primary_bad++ == 0)
                printf("  %s: pixel (%zu, %zu): record %u/%u/%u, camera ray traced %u/%u/%u\n", tag, i % w, i / w,
                       a[0], a[1], a[2], st.nodes, st.tris, st.rays);
        }
    }
    CHECK(primary_bad == 0, "%s: %zu G-buffer records are not their camera ray's counts", tag, primary_bad);

    size_t miss_bad = 0, over = 0;
    uint64_t bounce_rays = 0;
    for (uint32_t ly = 0; ly < frame.lo_height; ++ly)
        for (uint32_t lx = 0; lx < frame.lo_width; ++lx) {
            const uint32_t x = lx * scale < w ? lx * scale : w - 1u, y = ly * scale < h ? ly * scale : h - 1u;
            const int miss = cpus.gbuf[(size_t)y * w + x].inst == RT_INVALID_ID;
            for (uint32_t b = 0; b < frame.bounces; ++b) {
                const uint32_t *a = cpus.aov + RT_AOV_WORDS * (full + ((size_t)ly * frame.lo_width + lx) * frame.bounces + b);
                miss_bad += miss && (a[0] | a[1] | a[2]);
                over += a[RT_AOV_RAYS] > spp * (2u + (nee ? 1u : 0u));
                bounce_rays += a[RT_AOV_RAYS];
            }
        }
    CHECK(miss_bad == 0, "%s: %zu indirect records of primary misses are not zero", tag, miss_bad);
    CHECK(over == 0, "%s: %zu indirect records count more rays than a vertex can trace", tag, over);
    CHECK(bounce_rays > 0, "%s: no bounce ray traced: the case tests nothing", tag);
    uint64_t retrace_rays = 0;
    if (retrace) {
        RtRenderData imgs = view;
        imgs.gbuf = cpus.gbuf;
        imgs.lowres = cpus.lowres;
        RtKernelData ki = kd;
        ki.render = &imgs;
        const uint32_t rspp = rt_retrace_frame(frame).spp;
        size_t idle_bad = 0, rover = 0;
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x) {
                const int picked = rt_retrace_needed(&ki, frame, x, y);
                for (uint32_t b = 0; b < frame.bounces; ++b) {
                    const uint32_t *a = cpus.aov + RT_AOV_WORDS * (ind_end + ((size_t)y * w + x) * frame.bounces + b);
                    idle_bad += !picked && (a[0] | a[1] | a[2]);
                    rover += a[RT_AOV_RAYS] > rspp * (2u + (nee ? 1u : 0u));
                    retrace_rays += a[RT_AOV_RAYS];
                }
            }
        CHECK(idle_bad == 0, "%s: %zu retrace records of pixels not re-traced are not zero", tag, idle_bad);
        CHECK(rover == 0, "%s: %zu retrace records count more rays than a vertex can trace", tag, rover);
        CHECK(retrace_rays > 0, "%s: no re-trace ray counted: the case tests nothing", tag);
    }
    uint64_t tg[3], ti[3], tr[3];
    rt_cpu_images_traced(&gls, tg, ti, tr);
    CHECK(tr[RT_AOV_RAYS] == retrace_rays, "%s: retrace totals %llu, records %llu", tag, (unsigned long long)tr[2],
          (unsigned long long)retrace_rays);
    CHECK(tg[RT_AOV_RAYS] == full, "%s: %llu camera rays traced for %zu pixels", tag, (unsigned long long)tg[2], full);
    CHECK(ti[RT_AOV_RAYS] == bounce_rays, "%s: traced totals %llu, records %llu", tag, (unsigned long long)ti[2],
          (unsigned long long)bounce_rays);
    printf("aov-stats: %-52s | primary %.1f nodes/ray, %.2f tris/ray | indirect %llu rays, %.1f nodes/ray | "
           "retrace %llu rays | records %s\n",
           tag, (double)tg[0] / (double)full, (double)tg[1] / (double)full, (unsigned long long)ti[2],
           ti[2] ? (double)ti[0] / (double)ti[2] : 0.0, (unsigned long long)tr[2], differ ? "DIFFER" : "identical");
    rt_cpu_images_free(&cpu);
    rt_cpu_images_free(&cpus);
    rt_cpu_images_free(&gl);
    rt_cpu_images_free(&gls);
    rt_render_data_release(rd);
    rt_accel_release(accel);
    rt_scene_release(scene);
}

int main(void)
{
    rt_gl_desc desc;
    rt_gl_desc_init(&desc);
    REQUIRE(rt_gl_create(&desc, &g_gl) == RT_OK, "no GL context: %s", rt_last_error());
    REQUIRE(rt_gl_renderer_create(g_gl, 0, &g_r) == RT_OK, "%s", rt_last_error());
    rt_cpu_desc cd;
    rt_cpu_desc_default(&cd);
    cd.threads = 2;
    cd.progress = 0;
    REQUIRE(rt_cpu_create(&cd, &g_cpu) == RT_OK, "%s", rt_last_error());
    /* --nee: the next-event indirect program uses all 16 storage blocks, the records' included */
    check_case("builtin:cornell", 48, 27, 2, 2, 1);
    check_case("builtin:cornell", 24, 14, 2, 1, 0);
    check_case("damaged_helmet/DamagedHelmet.glb", 48, 27, 2, 2, 0);
    rt_cpu_release(g_cpu);
    rt_gl_renderer_release(g_r);
    rt_gl_release(g_gl);
    return rt_test_finish("test_aov_stats");
}
