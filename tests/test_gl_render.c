/* test_gl_render - the GL renderer against the CPU reference, same scene, seed and frame.
 *
 * Arguments: [--tile N] [--nee] [--upsample retrace] scenes (paths relative to RT_SHARED_DIR/scenes, or builtin:NAME), then
 * optionally WxH SPP SCALE; no arguments: builtin:cornell at 160x90, 4 spp, scales 2 and 1.
 * --tile (default the renderer's 512) is the side of one dispatch: a small one makes every pass
 * several dispatches. --nee renders with next-event estimation (core/kernels/light.h; every scene
 * named must have emitters). --upsample retrace: the re-trace pass (core/kernels/retrace.h) after
 * the interpolation, its image (the upsampled one) compared too. RT_GL_SPP_PER_DISPATCH (read by the renderer) splits the indirect pass's paths.
 * Per scene:
 *   primary   the G-buffer's (inst, prim) and t (depth) bit-identical for >= 99.99 % of the
 *             pixels; every other pixel is listed with both answers;
 *   nodes     the camera rays of every pixel (rt_camera_ray) traced by shaders/rays.comp and by
 *             the C traversal: nodes visited per pixel identical for >= 99.99 %, and the whole
 *             hit (t, u, v, prim, inst) with it: the GL rays path is the CPU's, bit for bit, so
 *             it inherits the CPU's Embree cross-check (tests/test_embree_crosscheck.c);
 *   images    every pass image (G-buffer, indirect, upsample rows and columns, composed colour)
 *             identical bit for bit: the backends run one kernel source, so they differ only
 *             where a driver rounds differently, which llvmpipe does not. The first differing
 *             pixel of each image is printed with both values. The 8-bit statistics against the
 *             Monte Carlo noise at this spp (the CPU at seeds 0 and 1) are printed for scale.
 *             glTF scenes are lit by a uniform environment of 0.6 besides their emitters.
 *   RT_TEST_EXPECT_CUT=1: the frame must instead fail with the renderer's loop-guard message
 *             (core/kernels/loop_guard.h): with all paths in one dispatch (RT_GL_SPP_PER_DISPATCH
 *             = spp), llvmpipe's loop budget is spent and the guard must see it.
 * A failing scene writes CPU, GL and diff images (PPM) to RT_BINARY_DIR/gl_render_fail/. */
#include "rt_test.h"
#include "rt_test_scene.h"
#include "backend_gl/rt_gl_render.h"
#include "backend_cpu/rt_cpu.h"
#include "core/rt_frame.h"
#include "core/kernels/camera.h"
#include "core/kernels/compose.h"
#include "core/kernels/retrace.h"
#include "io/rt_io.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static rt_gl *g_gl;
static rt_gl_renderer *g_r;
static rt_cpu_renderer *g_cpu;
static int g_nee;
static int g_retrace; /* --upsample retrace */

typedef struct img_stats {
    double mean_pct; /* mean |delta| over channels, % of 255 */
    int p999;        /* 99.9th percentile of |delta|, 8-bit levels */
    double identical_pct;
} img_stats;

static void to_rgb8(const rt_cpu_images *img, uint8_t *rgb)
{
    size_t n = (size_t)img->width * img->height;
    for (size_t i = 0; i < n; ++i) {
        uvec4 q = rt_tonemap_pixel(img->color[i]);
        rgb[3 * i] = (uint8_t)q.x;
        rgb[3 * i + 1] = (uint8_t)q.y;
        rgb[3 * i + 2] = (uint8_t)q.z;
    }
}

static img_stats compare_rgb8(const uint8_t *a, const uint8_t *b, size_t n)
{
    long hist[256] = {0};
    double sum = 0.0;
    size_t same = 0;
    for (size_t i = 0; i < n; ++i) {
        int px_same = 1;
        for (int c = 0; c < 3; ++c) {
            int d = abs((int)a[3 * i + c] - (int)b[3 * i + c]);
            hist[d]++;
            sum += d;
            px_same &= d == 0;
        }
        same += (size_t)px_same;
    }
    img_stats s;
    s.mean_pct = 100.0 * sum / (3.0 * (double)n * 255.0);
    long need = (long)(0.999 * 3.0 * (double)n), acc = 0;
    s.p999 = 255;
    for (int d = 0; d < 256; ++d) {
        acc += hist[d];
        if (acc >= need) {
            s.p999 = d;
            break;
        }
    }
    s.identical_pct = 100.0 * (double)same / (double)n;
    return s;
}

static void write_ppm(const char *path, const uint8_t *rgb, uint32_t w, uint32_t h)
{
    FILE *f = fopen(path, "wb");
    if (!f) {
        fprintf(stderr, "cannot write %s\n", path);
        return;
    }
    fprintf(f, "P6\n%u %u\n255\n", w, h);
    fwrite(rgb, 3, (size_t)w * h, f);
    fclose(f);
    printf("  wrote %s\n", path);
}

static void write_failure(const char *tag, const uint8_t *cpu, const uint8_t *gl, uint32_t w, uint32_t h)
{
    char dir[1024], path[1200];
    snprintf(dir, sizeof dir, "%s/gl_render_fail", RT_BINARY_DIR);
    mkdir(dir, 0777);
    size_t n = (size_t)w * h * 3;
    uint8_t *diff = malloc(n);
    if (!diff)
        return;
    for (size_t i = 0; i < n; ++i) { /* |delta| x 16, so one level shows */
        int d = 16 * abs((int)cpu[i] - (int)gl[i]);
        diff[i] = (uint8_t)(d > 255 ? 255 : d);
    }
    snprintf(path, sizeof path, "%s/%s_cpu.ppm", dir, tag);
    write_ppm(path, cpu, w, h);
    snprintf(path, sizeof path, "%s/%s_gl.ppm", dir, tag);
    write_ppm(path, gl, w, h);
    snprintf(path, sizeof path, "%s/%s_diff.ppm", dir, tag);
    write_ppm(path, diff, w, h);
    free(diff);
}

static void check_scene(const char *arg, uint32_t w, uint32_t h, uint32_t spp, uint32_t scale)
{
    char path[1024], tag[128];
    if (!strncmp(arg, "builtin:", 8))
        snprintf(path, sizeof path, "%s", arg);
    else
        snprintf(path, sizeof path, "%s/scenes/%s", RT_SHARED_DIR, arg);
    const char *base = strrchr(arg, '/') ? strrchr(arg, '/') + 1 : arg;
    snprintf(tag, sizeof tag, "%.*s_s%u", (int)strcspn(base, ".:"), base, scale);
    if (!strncmp(arg, "builtin:", 8))
        snprintf(tag, sizeof tag, "%s_s%u", arg + 8, scale);
    if (g_nee)
        strncat(tag, "_nee", sizeof tag - strlen(tag) - 1);
    if (g_retrace)
        strncat(tag, "_retrace", sizeof tag - strlen(tag) - 1);

    rt_scene *scene;
    rt_accel *accel;
    rt_render_data *rd;
    rt_test_scene(path, g_nee, &scene, &accel, &rd);
    if (g_nee)
        printf("%s: %u emitters\n", arg, rd->num_emitters);
    REQUIRE(rt_gl_renderer_set_scene(g_r, accel, rd) == RT_OK, "%s", rt_last_error());

    rt_frame_options fo = rt_frame_options_default();
    fo.width = w;
    fo.height = h;
    fo.spp = spp;
    fo.bounces = 2;
    fo.scale = scale;
    if (g_retrace)
        fo.upsample = RT_UPSAMPLE_RETRACE;
    fo.seed = 0;
    if (strncmp(arg, "builtin:", 8)) { /* glTF scenes bring no light of their own beyond emitters */
        fo.env_set = 1;
        fo.env[0] = fo.env[1] = fo.env[2] = 0.6f;
    }
    RtFrame frame, frame1;
    REQUIRE(rt_frame_make(scene, &fo, &frame) == RT_OK, "%s", rt_last_error());
    fo.seed = 1;
    REQUIRE(rt_frame_make(scene, &fo, &frame1) == RT_OK, "%s", rt_last_error());
    if (g_nee) {
        rt_frame_enable_nee(&frame, rd);
        rt_frame_enable_nee(&frame1, rd);
    }

    RtRenderData view = rt_render_data_view(rd);
    RtKernelData kd = rt_accel_kernel_data(accel);
    kd.render = &view;
    rt_cpu_images cpu, cpu1, gl;
    REQUIRE(rt_cpu_render(g_cpu, &kd, &frame, &cpu) == RT_OK, "%s", rt_last_error());
    REQUIRE(rt_cpu_render(g_cpu, &kd, &frame1, &cpu1) == RT_OK, "%s", rt_last_error());
    const char *expect_cut = getenv("RT_TEST_EXPECT_CUT");
    if (expect_cut && !strcmp(expect_cut, "1")) {
        rt_status st = rt_gl_renderer_render(g_r, &frame, &gl, NULL);
        CHECK(st != RT_OK && strstr(rt_last_error(), "cut shader loops short"),
              "%s: %u paths in one dispatch: expected the loop guard's error, got %s", tag, spp,
              st == RT_OK ? "a frame" : rt_last_error());
        printf("gl-render: %s %ux%u %u spp scale %u | one dispatch: %s\n", tag, w, h, spp, scale,
               st == RT_OK ? "rendered" : rt_last_error());
        if (st == RT_OK)
            rt_cpu_images_free(&gl);
        rt_cpu_images_free(&cpu);
        rt_cpu_images_free(&cpu1);
        rt_render_data_release(rd);
        rt_accel_release(accel);
        rt_scene_release(scene);
        return;
    }
    REQUIRE(rt_gl_renderer_render(g_r, &frame, &gl, NULL) == RT_OK, "%s", rt_last_error());

    /* primary visibility */
    const size_t n = (size_t)w * h;
    size_t prim_same = 0;
    int listed = 0;
    for (size_t i = 0; i < n; ++i) {
        const RtGBufferTexel *a = &cpu.gbuf[i], *b = &gl.gbuf[i];
        if (a->inst == b->inst && a->prim == b->prim && rt_as_uint(a->depth) == rt_as_uint(b->depth)) {
            ++prim_same;
        } else if (listed++ < 20) {
            printf("  %s: pixel (%zu, %zu): CPU (inst %u, prim %u, t %a), GL (inst %u, prim %u, t %a)\n", tag, i % w,
                   i / w, a->inst, a->prim, (double)a->depth, b->inst, b->prim, (double)b->depth);
        }
    }
    /* the camera rays through the batch path: nodes visited and the whole hit */
    RtRay *rays = malloc(n * sizeof *rays);
    RtHit *hits = malloc(n * sizeof *hits);
    uint32_t *nodes = malloc(n * sizeof *nodes);
    REQUIRE(rays && hits && nodes, "out of memory");
    for (size_t i = 0; i < n; ++i)
        rays[i] = rt_camera_ray(frame, (uint)(i % w), (uint)(i / w));
    REQUIRE(rt_gl_trace_rays(g_gl, accel, rays, n, 0, hits, nodes, NULL) == RT_OK, "%s", rt_last_error());
    size_t nodes_same = 0, hit_same = 0;
    uint64_t nodes_total = 0;
    for (size_t i = 0; i < n; ++i) {
        RtTraceStats st = {0, 0, 0, 0};
        RtHit c = rt_trace_closest(&kd, rays[i], &st);
        nodes_total += st.nodes;
        nodes_same += st.nodes == nodes[i];
        hit_same += rt_as_uint(c.t) == rt_as_uint(hits[i].t) && rt_as_uint(c.u) == rt_as_uint(hits[i].u) &&
                    rt_as_uint(c.v) == rt_as_uint(hits[i].v) && c.prim == hits[i].prim && c.inst == hits[i].inst;
        if (st.nodes != nodes[i] && listed++ < 20)
            printf("  %s: pixel (%zu, %zu): nodes visited CPU %u, GL %u\n", tag, i % w, i / w, st.nodes, nodes[i]);
    }
    uint8_t *a8 = malloc(n * 3), *b8 = malloc(n * 3), *c8 = malloc(n * 3);
    REQUIRE(a8 && b8 && c8, "out of memory");
    to_rgb8(&cpu, a8);
    to_rgb8(&gl, b8);
    to_rgb8(&cpu1, c8);
    img_stats s = compare_rgb8(a8, b8, n), noise = compare_rgb8(a8, c8, n);
    const double prim_pct = 100.0 * (double)prim_same / (double)n;
    const double nodes_pct = 100.0 * (double)nodes_same / (double)n;
    printf("gl-render: %-22s %ux%u %u spp scale %u | primary identical %.3f%% | nodes identical %.3f%% "
           "(%.1f nodes/px) | rays identical %.3f%% | 8-bit mean |d| %.4f%%, p99.9 %d, pixels identical %.2f%% | "
           "MC noise (seeds 0/1) mean %.3f%%, p99.9 %d | GPU ms gbuffer %.1f indirect %.1f\n",
           tag, w, h, spp, scale, prim_pct, nodes_pct, (double)nodes_total / (double)n,
           100.0 * (double)hit_same / (double)n, s.mean_pct, s.p999, s.identical_pct, noise.mean_pct, noise.p999,
           gl.pass_ms[RT_PASS_GBUFFER], gl.pass_ms[RT_PASS_INDIRECT]);
    CHECK(prim_pct >= 99.99, "%s: primary (inst, prim, t) identical for %.3f%% < 99.99%%", tag, prim_pct);
    CHECK(nodes_pct >= 99.99, "%s: nodes visited identical for %.3f%% < 99.99%%", tag, nodes_pct);
    CHECK(hit_same == n, "%s: %zu camera rays differ between GL and C", tag, n - hit_same);
    const size_t lo = (size_t)frame.lo_width * frame.lo_height;
    size_t bad = rt_test_image_diffs(tag, "G-buffer", cpu.gbuf, gl.gbuf, n, sizeof(RtGBufferTexel) / 4, w, "CPU", "GL");
    bad += rt_test_image_diffs(tag, "indirect", cpu.lowres, gl.lowres, lo, 4, frame.lo_width, "CPU", "GL");
    if (scale > 1u) {
        bad += rt_test_image_diffs(tag, "upsample rows", cpu.rows, gl.rows, (size_t)w * frame.lo_height, 4, w, "CPU", "GL");
        bad += rt_test_image_diffs(tag, "upsample cols", cpu.upsampled, gl.upsampled, n, 4, w, "CPU", "GL");
    }
    bad += rt_test_image_diffs(tag, "colour", cpu.color, gl.color, n, 4, w, "CPU", "GL");
    if (g_retrace) { /* the re-trace pass ran on some pixels, or the comparison shows nothing new */
        view.gbuf = cpu.gbuf;
        view.lowres = cpu.lowres;
        size_t retraced = 0;
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x)
                retraced += rt_retrace_needed(&kd, frame, x, y);
        printf("gl-render: %s: %zu of %zu pixels re-traced\n", tag, retraced, n);
        CHECK(retraced > 0, "%s: no pixel re-traced", tag);
    }
    const int ok = prim_pct >= 99.99 && nodes_pct >= 99.99 && hit_same == n && bad == 0;
    if (!ok) {
        write_failure(tag, a8, b8, w, h);
        /* the command that explains the first differing pixel through both step logs (the
         * accel here is the CLI's for gl: ploc, fixed rope order) */
        size_t i = 0;
        while (i < n && !memcmp(&cpu.color[i], &gl.color[i], sizeof(vec4)))
            ++i;
        if (i < n)
            printf("  %s: explain: ropetrace pixel %s --pixel %zu,%zu --size %ux%u --spp %u --bounces 2 "
                   "--indirect-scale %u%s%s --backend both\n",
                   tag, path, i % w, i / w, w, h, spp, scale, strncmp(arg, "builtin:", 8) ? " --env 0.6,0.6,0.6" : "",
                   g_nee ? " --nee" : "");
    }
    free(a8);
    free(b8);
    free(c8);
    free(rays);
    free(hits);
    free(nodes);
    rt_cpu_images_free(&cpu);
    rt_cpu_images_free(&cpu1);
    rt_cpu_images_free(&gl);
    rt_render_data_release(rd);
    rt_accel_release(accel);
    rt_scene_release(scene);
}

int main(int argc, char **argv)
{
    rt_gl_desc desc;
    rt_gl_desc_init(&desc);
    REQUIRE(rt_gl_create(&desc, &g_gl) == RT_OK, "no GL context: %s", rt_last_error());
    printf("GL: %s, %s\n", rt_gl_get_info(g_gl)->renderer, rt_gl_get_info(g_gl)->version);
    uint32_t tile = 0;
    if (argc >= 3 && !strcmp(argv[1], "--tile")) {
        tile = (uint32_t)atoi(argv[2]);
        argv += 2;
        argc -= 2;
    }
    if (argc >= 2 && !strcmp(argv[1], "--nee")) {
        g_nee = 1;
        ++argv;
        --argc;
    }
    if (argc >= 3 && !strcmp(argv[1], "--upsample") && !strcmp(argv[2], "retrace")) {
        g_retrace = 1;
        argv += 2;
        argc -= 2;
    }
    REQUIRE(rt_gl_renderer_create(g_gl, tile, &g_r) == RT_OK, "%s", rt_last_error());
    CHECK(rt_gl_renderer_layouts_checked(g_r) >= 5, "layout check compared only %d structs",
          rt_gl_renderer_layouts_checked(g_r));
    rt_cpu_desc cd;
    rt_cpu_desc_default(&cd);
    cd.threads = 2;
    cd.progress = 0;
    REQUIRE(rt_cpu_create(&cd, &g_cpu) == RT_OK, "%s", rt_last_error());
    if (argc < 2) {
        check_scene("builtin:cornell", 160, 90, 4, 2);
        check_scene("builtin:cornell", 160, 90, 4, 1);
    } else {
        int nscenes = argc - 1;
        uint32_t w = 160, h = 90, spp = 4, scale = 2;
        /* a trailing WxH SPP SCALE */
        if (argc >= 5 && sscanf(argv[argc - 3], "%ux%u", &w, &h) == 2) {
            spp = (uint32_t)atoi(argv[argc - 2]);
            scale = (uint32_t)atoi(argv[argc - 1]);
            nscenes -= 3;
        }
        for (int i = 1; i <= nscenes; ++i)
            check_scene(argv[i], w, h, spp, scale);
    }
    rt_cpu_release(g_cpu);
    rt_gl_renderer_release(g_r);
    rt_gl_release(g_gl);
    return rt_test_finish("test_gl_render");
}
