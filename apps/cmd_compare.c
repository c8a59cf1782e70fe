/* cmd_compare.c - `ropetrace compare SCENE [render options]`: validate a shader change in one
 * command. Renders the frame on both backends, counts the pixels that differ in each pass, lists
 * the worst, and explains one pixel through both step logs (cmd_pixel.c's rt_pixel_both): the
 * first differing pixel, or, when the images agree, the centre pixel and the pixel whose primary
 * ray visits the most nodes, whose logs must agree as well. The step-log variant's pass images are
 * checked against the normal programs' on the way (they must be the same bits). */
#include "rt_cli.h"
#include "rt_pixel_cli.h"
#include "rt_render_cli.h"
#include "core/rt_render_data.h"
#include "core/rt_frame.h"
#include "core/kernels/traverse.h"
#include "core/kernels/camera.h"
#include "backend_cpu/rt_cpu.h"
#ifdef RT_HAVE_GL
#include "backend_gl/rt_gl_render.h"
#endif
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* a backend could not run (RT_EXIT_* are 0, 1, 2) */
#define EXIT_BACKEND 3

enum { OPT_WORST = RT_OPT_FIRST_FRAME_LOCAL, OPT_SAMPLE, OPT_PIXEL };

void rt_help_compare(FILE *out)
{
    fprintf(out,
            "usage: ropetrace compare SCENE [render options] [--worst N] [--sample K] [--pixel X,Y]\n\n"
            "Renders the frame (render's options and defaults) on the cpu and the gl backend, both\n"
            "walking the same nodes (the fixed rope order unless --rope-order is given), and\n"
            "reports the pixels whose G-buffer ids or t differ, the low-res pixels whose indirect\n"
            "value differs and the pixels whose final value differs (bit for bit), with the N\n"
            "worst; then `pixel --backend both` on the worst pixel (or, if nothing differs, on the\n"
            "centre pixel and the pixel whose primary ray visits the most nodes): the first\n"
            "differing traversal step of the primary ray and of every bounce of path K, with both\n"
            "sides' inputs and kernel line. The step-log variant's pass images must equal the\n"
            "normal programs'.\n\n"
            "exit status: 0 identical, 1 they differ, 2 bad usage or input, 3 a backend could\n"
            "not run.\n\n"
            "options:\n"
            "  --worst N             worst pixels listed (default 5)\n"
            "  --sample K            the path whose bounce rays are compared (default 0)\n"
            "  --pixel X,Y           explain this pixel instead\n"
            "  --size, --spp, --bounces, --indirect-scale, --upsample, --seed, --env, --nee,\n"
            "  CAMERA                as render's\n"
            "  --gl-platform P       osmesa (default; $RT_GL_PLATFORM overrides) | egl\n" RT_CLI_SHADER_DIR_HELP
                RT_CLI_ACCEL_HELP RT_CLI_ANIM_HELP RT_CLI_COMMON_HELP);
}

typedef struct compare_opts {
    rt_cli_frame_args frame;
    unsigned long worst, sample;
    int have_pixel;
    unsigned long x, y;
} compare_opts;

static int parse_args(int argc, char **argv, rt_cli_opts *o, compare_opts *c, const char **scene)
{
    static const struct option opts[] = {RT_CLI_COMMON_OPTIONS, RT_CLI_ACCEL_OPTIONS, RT_CLI_ANIM_OPTIONS,
                                         RT_CLI_FRAME_OPTIONS, RT_CLI_GL_OPTION,
                                         {"worst", required_argument, 0, OPT_WORST},
                                         {"sample", required_argument, 0, OPT_SAMPLE},
                                         {"pixel", required_argument, 0, OPT_PIXEL},
                                         {0, 0, 0, 0}};
    int ch;
    while ((ch = rt_cli_next_frame_option(o, &c->frame, argc, argv, ":h", opts)) != -1) {
        int bad = 0;
        switch (ch) {
        case OPT_WORST: bad = rt_cli_parse_uint("compare", "--worst", optarg, 0, 1000, &c->worst); break;
        case OPT_SAMPLE: bad = rt_cli_parse_uint("compare", "--sample", optarg, 0, 1u << 20, &c->sample); break;
        case OPT_PIXEL:
            bad = rt_cli_parse_pixel("compare", optarg, &c->x, &c->y);
            c->have_pixel = 1;
            break;
        default: return RT_EXIT_USAGE; /* RT_OPT_BAD */
        }
        if (bad)
            return RT_EXIT_USAGE;
    }
    if (o->help)
        return -1;
    int ur = rt_cli_frame_scene_arg(o, argc, argv, scene);
    if (ur)
        return ur;
    ur = rt_cli_frame_check("compare", &c->frame);
    if (ur)
        return ur;
    if (c->have_pixel && (c->x >= (unsigned long)c->frame.width || c->y >= (unsigned long)c->frame.height))
        return rt_cli_usage("compare", "--pixel %lu,%lu is outside the %dx%d image", c->x, c->y, c->frame.width,
                            c->frame.height);
    if (c->sample >= c->frame.spp)
        return rt_cli_usage("compare", "--sample %lu: there are %lu samples (0..%lu)", c->sample, c->frame.spp,
                            c->frame.spp - 1);
    return 0;
}

static float max_abs_delta(vec4 a, vec4 b)
{
    float d = fabsf(a.x - b.x);
    d = fmaxf(d, fabsf(a.y - b.y));
    d = fmaxf(d, fabsf(a.z - b.z));
    return isnan(d) ? INFINITY : d;
}

/* Pixels whose colour differs, the worst first (ties by y, then x, as diff lists them). */
typedef struct worst_px {
    uint32_t x, y;
    float d;
} worst_px;

static int cmp_worst(const void *a, const void *b)
{
    const worst_px *p = a, *q = b;
    if (p->d != q->d)
        return p->d < q->d ? 1 : -1;
    if (p->y != q->y)
        return p->y < q->y ? -1 : 1;
    return p->x < q->x ? -1 : p->x > q->x;
}

/* The pixel whose camera ray visits the most nodes (the first in scan order on a tie). */
static void busiest(const RtKernelData *kd, const RtFrame *f, uint32_t *bx, uint32_t *by)
{
    uint32_t most = 0;
    *bx = *by = 0;
    for (uint32_t y = 0; y < f->height; ++y)
        for (uint32_t x = 0; x < f->width; ++x) {
            RtTraceStats ts = {0, 0, 0, 0};
            rt_trace_closest(kd, rt_camera_ray(*f, x, y), &ts);
            if (ts.nodes > most) {
                most = ts.nodes;
                *bx = x;
                *by = y;
            }
        }
}

int rt_cmd_compare(int argc, char **argv)
{
    rt_cli_opts o;
    rt_cli_opts_init(&o, "compare");
    compare_opts c = {.worst = 5};
    rt_cli_frame_args_init(&c.frame);
    const char *scene_path = NULL;
    int pr = parse_args(argc, argv, &o, &c, &scene_path);
    if (pr < 0) {
        rt_help_compare(stdout);
        return RT_EXIT_OK;
    }
    if (pr > 0)
        return pr;
#ifndef RT_HAVE_GL
    return rt_cli_usage("compare", "this build has no GL backend");
#else
    rt_cli_default_rope_order(&o, 1);
    if ((pr = rt_cli_choose_shaders(&o)) != 0)
        return pr;
    rt_scene *scene = NULL;
    rt_accel *accel = NULL;
    rt_render_data *rdata = NULL;
    rt_cpu_renderer *cpu = NULL;
    rt_cpu_images ci = {0}, gi = {0}, di = {0};
    worst_px *worst = NULL;
    RtFrame frame;
    rt_cli_frame_info info;
    int backend_failed = 0, differ = 0;
    rt_status st = rt_cli_load_accel(&o, scene_path, &scene, &accel, &rdata, NULL);
    if (st == RT_OK)
        st = rt_cli_frame_make(&c.frame, scene_path, scene, &frame, &info);
    if (st == RT_OK)
        st = rt_cli_frame_nee(&c.frame, scene, rdata, &frame);
    RtRenderData view = st == RT_OK ? rt_render_data_view(rdata) : (RtRenderData){0};
    RtKernelData kd = st == RT_OK ? rt_accel_kernel_data(accel) : (RtKernelData){0};
    kd.render = &view;
    if (st == RT_OK) {
        rt_cpu_desc cd;
        rt_cpu_desc_default(&cd);
        cd.threads = (uint32_t)o.threads;
        cd.progress = 0;
        st = rt_cpu_create(&cd, &cpu);
        if (st == RT_OK)
            st = rt_cpu_render(cpu, &kd, &frame, &ci);
        backend_failed = st != RT_OK;
    }
    if (st == RT_OK) {
        rt_gl_render_run gr = {(rt_gl_platform)o.gl_platform, 1u, 0u, 1, 0};
        st = rt_gl_render_frames(&gr, accel, rdata, &frame, &gi, stderr);
        backend_failed = st != RT_OK;
    }
    const size_t full = (size_t)frame.width * frame.height;
    if (st == RT_OK && !(worst = calloc(full, sizeof *worst)))
        st = rt_fail(RT_ERR_RUNTIME, "compare: out of memory");
    uint32_t px[2][2];
    unsigned npix = 0;
    if (st == RT_OK) {
        size_t g = 0, lo = 0, n = 0;
        long first_g = -1, first_lo = -1;
        for (size_t i = 0; i < full; ++i) {
            const RtGBufferTexel *a = &ci.gbuf[i], *b = &gi.gbuf[i];
            if (a->inst != b->inst || a->prim != b->prim || memcmp(&a->depth, &b->depth, sizeof a->depth)) {
                if (!g++)
                    first_g = (long)i;
            }
            if (memcmp(&ci.color[i], &gi.color[i], sizeof(vec4)))
                worst[n++] = (worst_px){(uint32_t)(i % frame.width), (uint32_t)(i / frame.width),
                                        max_abs_delta(ci.color[i], gi.color[i])};
        }
        const size_t nlo = (size_t)frame.lo_width * frame.lo_height;
        for (size_t i = 0; i < nlo; ++i)
            if (memcmp(&ci.lowres[i], &gi.lowres[i], sizeof(vec4)) && !lo++)
                first_lo = (long)i;
        qsort(worst, n, sizeof *worst, cmp_worst);
        printf("compare: %s, %ux%u, %u spp, %u bounces, scale %u, %s, seed %u: cpu against gl\n", scene_path,
               frame.width, frame.height, frame.spp, frame.bounces, frame.scale,
               rt_cli_upsample_names[frame.upsample], frame.seed);
        printf("gbuffer: %zu of %zu pixels differ in (inst, prim) or t\n", g, full);
        printf("indirect: %zu of %zu low-res pixels differ\n", lo, nlo);
        printf("final: %zu of %zu pixels differ\n", n, full);
        for (size_t i = 0; i < n && i < c.worst; ++i) {
            const vec4 a = ci.color[(size_t)worst[i].y * frame.width + worst[i].x];
            const vec4 b = gi.color[(size_t)worst[i].y * frame.width + worst[i].x];
            printf("  worst %zu: (%u, %u) cpu (%.9g, %.9g, %.9g) gl (%.9g, %.9g, %.9g) max |delta| %.9g\n", i + 1,
                   worst[i].x, worst[i].y, (double)a.x, (double)a.y, (double)a.z, (double)b.x, (double)b.y,
                   (double)b.z, (double)worst[i].d);
        }
        differ = g || lo || n;
        if (c.have_pixel) {
            px[npix][0] = (uint32_t)c.x;
            px[npix++][1] = (uint32_t)c.y;
        } else if (n) {
            px[npix][0] = worst[0].x;
            px[npix++][1] = worst[0].y;
        } else if (first_g >= 0) {
            px[npix][0] = (uint32_t)(first_g % frame.width);
            px[npix++][1] = (uint32_t)(first_g / frame.width);
        } else if (first_lo >= 0) {
            px[npix][0] = (uint32_t)(first_lo % frame.lo_width) * frame.scale;
            px[npix++][1] = (uint32_t)(first_lo / frame.lo_width) * frame.scale;
        } else {
            px[npix][0] = frame.width / 2u;
            px[npix++][1] = frame.height / 2u;
            busiest(&kd, &frame, &px[npix][0], &px[npix][1]);
            printf("explained: the centre pixel (%u, %u) and the pixel with the most nodes visited (%u, %u)\n",
                   px[0][0], px[0][1], px[1][0], px[1][1]);
            npix += px[1][0] != px[0][0] || px[1][1] != px[0][1];
        }
        fflush(stdout);
        differ |= rt_pixel_both(&o, accel, rdata, &frame, (const uint32_t(*)[2])px, npix, (unsigned)c.sample, &di,
                                &st);
        backend_failed = st != RT_OK;
    }
    if (st == RT_OK) {
        const char *pass = rt_cpu_images_differ(&gi, &di);
        if (pass)
            printf("step-log variant: its %s image DIFFERS from the normal programs'\n", pass);
        else
            printf("step-log variant: every pass image identical to the normal programs'\n");
        differ |= pass != NULL;
        printf("compare: %s\n", differ ? "DIFFERENT" : "identical");
    }
    free(worst);
    rt_cpu_images_free(&ci);
    rt_cpu_images_free(&gi);
    rt_cpu_images_free(&di);
    rt_cpu_release(cpu);
    rt_render_data_release(rdata);
    rt_accel_release(accel);
    rt_scene_release(scene);
    if (st != RT_OK) {
        int rc = rt_cli_fail(st);
        return backend_failed && rc != RT_EXIT_USAGE ? EXIT_BACKEND : rc;
    }
    return differ ? RT_EXIT_RUNTIME : RT_EXIT_OK;
#endif
}
