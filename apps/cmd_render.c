/* cmd_render.c - `ropetrace render SCENE`: the whole pipeline on the CPU backend, written as
 * EXR (linear radiance + AOVs + the run in the header) and/or 8-bit sRGB PNG. */
#include "rt_cli.h"
#include "rt_render_cli.h"
#include "backend_cpu/rt_cpu.h"
#include "core/rt_render_data.h"
#include "core/rt_frame.h"
#ifdef RT_HAVE_GL
#include "backend_gl/rt_gl_render.h"
#endif
#ifdef RT_HAVE_EXR
#include "io/rt_exr.h"
#endif
#ifdef RT_HAVE_OIIO
#include "io/rt_image.h"
#endif
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define MAX_OUTPUTS 8

enum {
    OPT_OUT = 'o',
    OPT_BACKEND = RT_OPT_FIRST_LOCAL,
    OPT_SIZE,
    OPT_SPP,
    OPT_BOUNCES,
    OPT_SCALE,
    OPT_UPSAMPLE,
    OPT_SEED,
    OPT_CAMERA,
    OPT_ENV,
    OPT_STATS,
    OPT_TILE,
    OPT_GL_PLATFORM,
    OPT_FRAMES
};

static const char *const g_upsample_names[] = {"nearest", "bilinear", "joint-bilateral"};

void rt_help_render(FILE *out)
{
    fprintf(out,
            "usage: ropetrace render SCENE [options] -o OUT.exr|OUT.png [-o ...]\n\n"
            "Renders the scene with the paper's pipeline (CPU reference backend, or GL compute): a G-buffer\n"
            "at full resolution, indirect light (N samples, B bounces) at full or half resolution,\n"
            "upsampling guided by depth and normals, and a compose pass. EXR files hold linear\n"
            "radiance (R, G, B) and AOVs (albedo.*, normal.*, depth.Z, id.instance, id.primitive)\n"
            "with the configuration, seed, run record and pass timings as header attributes; PNG\n"
            "files hold 8-bit sRGB after the compose kernel's tone map. Every file is written under\n"
            "a temporary name and renamed, so an earlier file survives an interrupted render.\n\n"
            "options:\n"
            "  -o, --output FILE     .exr or an 8-bit format by extension (.png); repeatable\n"
            "  --backend cpu|gl      the renderer: cpu (default) or the GL compute backend\n"
            "  --gl-platform P       gl: osmesa (default; $RT_GL_PLATFORM overrides) | egl\n"
            "  --frames N            gl: render N frames, report per-pass GPU medians of all\n"
            "                        but the first (default 1)\n"
            "  --size WxH            image size (default 640x360)\n"
            "  --spp N               indirect samples per pixel (default 16)\n"
            "  --bounces B           surface interactions after the primary hit (default 2;\n"
            "                        0: emission only)\n"
            "  --indirect-scale S    1: indirect light per pixel; 2: per 2x2 block, upsampled\n"
            "                        (default 2)\n"
            "  --upsample MODE       nearest | bilinear | joint-bilateral (default)\n"
            "  --seed S              random seed (default 0)\n"
            "  --camera I            the scene camera; only 0: the scene model keeps one (the\n"
            "                        first glTF camera, else the default framing)\n"
            "  --env R,G,B           uniform environment radiance (default: the scene's)\n"
            "  --tile N              tile side in pixels (default %u; results do not depend on it)\n"
            "  --stats FILE.json     the configuration, timings and run record as JSON\n" RT_CLI_ACCEL_HELP
                RT_CLI_COMMON_HELP,
            RT_CPU_DEFAULT_TILE);
}

typedef struct render_opts {
    int width, height;
    unsigned long spp, bounces, scale, seed, camera, tile;
    uint32_t upsample;
    int env_set;
    float env[3];
    const char *stats;
    const char *outputs[MAX_OUTPUTS];
    int num_outputs;
    int gl;               /* --backend gl */
    int gl_platform;      /* rt_gl_platform; 0: auto */
    unsigned long frames; /* 0: 1 */
} render_opts;

static int parse_env(const char *s, float env[3])
{
    char *end;
    const char *p = s;
    for (int k = 0; k < 3; ++k) {
        double v = strtod(p, &end);
        if (end == p || !isfinite(v) || v < 0.0 || v > 1e6)
            return rt_cli_usage("render", "--env: '%s' is not R,G,B (three numbers >= 0)", s);
        env[k] = (float)v;
        p = end;
        if (k < 2) {
            if (*p != ',')
                return rt_cli_usage("render", "--env: '%s' is not R,G,B (three numbers >= 0)", s);
            ++p;
        }
    }
    if (*p)
        return rt_cli_usage("render", "--env: '%s' is not R,G,B (three numbers >= 0)", s);
    return 0;
}

static int parse_args(int argc, char **argv, rt_cli_opts *o, render_opts *r, const char **scene)
{
    static const struct option opts[] = {
        RT_CLI_COMMON_OPTIONS,
        RT_CLI_ACCEL_OPTIONS,
        {"output", required_argument, 0, OPT_OUT},
        {"backend", required_argument, 0, OPT_BACKEND},
        {"size", required_argument, 0, OPT_SIZE},
        {"spp", required_argument, 0, OPT_SPP},
        {"bounces", required_argument, 0, OPT_BOUNCES},
        {"indirect-scale", required_argument, 0, OPT_SCALE},
        {"upsample", required_argument, 0, OPT_UPSAMPLE},
        {"seed", required_argument, 0, OPT_SEED},
        {"camera", required_argument, 0, OPT_CAMERA},
        {"env", required_argument, 0, OPT_ENV},
        {"stats", required_argument, 0, OPT_STATS},
        {"tile", required_argument, 0, OPT_TILE},
        {"gl-platform", required_argument, 0, OPT_GL_PLATFORM},
        {"frames", required_argument, 0, OPT_FRAMES},
        {0, 0, 0, 0}};
    int c;
    while ((c = getopt_long(argc, argv, ":ho:", opts, NULL)) != -1) {
        int h = rt_cli_common_option(o, c, optarg);
        if (h < 0)
            return RT_EXIT_USAGE;
        if (h > 0)
            continue;
        int bad = 0;
        switch (c) {
        case OPT_OUT:
            if (r->num_outputs == MAX_OUTPUTS)
                return rt_cli_usage("render", "at most %d outputs", MAX_OUTPUTS);
            r->outputs[r->num_outputs++] = optarg;
            break;
        case OPT_BACKEND:
#ifdef RT_HAVE_GL
            r->gl = strcmp(optarg, "gl") == 0;
#endif
            if (strcmp(optarg, "cpu") != 0 && !r->gl)
                return rt_cli_usage("render", "--backend: '%s' is not available here (cpu%s)", optarg,
#ifdef RT_HAVE_GL
                                    ", gl"
#else
                                    ""
#endif
                );
            break;
        case OPT_GL_PLATFORM: {
#ifdef RT_HAVE_GL
            rt_gl_platform p;
            if (rt_gl_platform_parse(optarg, &p) != RT_OK)
                return rt_cli_usage("render", "--gl-platform: '%s' is neither osmesa nor egl", optarg);
            r->gl_platform = (int)p;
#endif
            break;
        }
        case OPT_FRAMES: bad = rt_cli_parse_uint("render", "--frames", optarg, 1, 100000, &r->frames); break;
        case OPT_SIZE: bad = rt_cli_parse_size("render", optarg, &r->width, &r->height); break;
        case OPT_SPP: bad = rt_cli_parse_uint("render", "--spp", optarg, 1, 1u << 20, &r->spp); break;
        case OPT_BOUNCES: bad = rt_cli_parse_uint("render", "--bounces", optarg, 0, 64, &r->bounces); break;
        case OPT_SCALE: bad = rt_cli_parse_uint("render", "--indirect-scale", optarg, 1, 2, &r->scale); break;
        case OPT_SEED: bad = rt_cli_parse_uint("render", "--seed", optarg, 0, UINT32_MAX, &r->seed); break;
        case OPT_CAMERA: bad = rt_cli_parse_uint("render", "--camera", optarg, 0, 1u << 20, &r->camera); break;
        case OPT_TILE: bad = rt_cli_parse_uint("render", "--tile", optarg, 1, 4096, &r->tile); break;
        case OPT_ENV:
            bad = parse_env(optarg, r->env);
            r->env_set = 1;
            break;
        case OPT_STATS: r->stats = optarg; break;
        case OPT_UPSAMPLE: {
            int found = -1;
            for (int i = 0; i < 3; ++i)
                if (strcmp(optarg, g_upsample_names[i]) == 0)
                    found = i;
            if (found < 0)
                return rt_cli_usage("render", "--upsample: '%s' is not nearest, bilinear or "
                                              "joint-bilateral", optarg);
            r->upsample = (uint32_t)found;
            break;
        }
        default: return rt_cli_bad_option(o, c, argv);
        }
        if (bad)
            return RT_EXIT_USAGE;
    }
    if (o->help)
        return -1;
    if (argc - optind != 1)
        return rt_cli_usage("render", "needs exactly one SCENE, got %d", argc - optind);
    *scene = argv[optind];
    if (r->num_outputs == 0 && !r->stats)
        return rt_cli_usage("render", "nothing to write: give -o OUT.exr|OUT.png or --stats");
    for (int i = 0; i < r->num_outputs; ++i) {
        const char *dot = strrchr(r->outputs[i], '.');
        const char *slash = strrchr(r->outputs[i], '/');
        if (!dot || (slash && dot < slash))
            return rt_cli_usage("render", "%s: no extension to choose the format by", r->outputs[i]);
#ifndef RT_HAVE_EXR
        if (rt_cli_is_exr(r->outputs[i]))
            return rt_cli_usage("render", "%s: this build has no OpenEXR output", r->outputs[i]);
#endif
#ifndef RT_HAVE_OIIO
        if (!rt_cli_is_exr(r->outputs[i]))
            return rt_cli_usage("render", "%s: this build writes only EXR (no OpenImageIO)",
                                r->outputs[i]);
#endif
    }
    return 0;
}

/* The configuration as JSON: everything that determines the image. */
static void config_json(rt_json *j, const char *scene, const rt_cli_opts *o, const render_opts *r,
                        const RtFrame *f, unsigned tile)
{
    rt_json_printf(j, "{\"scene\": ");
    rt_json_string(j, scene);
    rt_json_printf(j, ", \"backend\": \"%s\"", r->gl ? "gl" : "cpu");
    rt_json_printf(j,
                   ", \"width\": %u, \"height\": %u, \"spp\": %u, "
                   "\"bounces\": %u, \"indirect_scale\": %u, \"upsample\": \"%s\", \"seed\": %u, "
                   "\"camera\": %lu, \"env\": [%.9g, %.9g, %.9g], \"threads\": %d, \"tile\": %u, "
                   "\"builder\": \"%s\", \"flatten\": %d}",
                   f->width, f->height, f->spp, f->bounces, f->scale, g_upsample_names[r->upsample],
                   f->seed, r->camera, f->env[0], f->env[1], f->env[2], o->threads, tile,
                   o->accel.build.builder == RT_BUILDER_NAIVE ? "naive" : "binned",
                   (int)o->accel.flatten);
}

static void timings_json(rt_json *j, double load_ms, double accel_ms, double prep_ms,
                         const rt_cpu_images *img)
{
    rt_json_printf(j, "{\"load_ms\": %.3f, \"accel_ms\": %.3f, \"prepare_ms\": %.3f", load_ms,
                   accel_ms, prep_ms);
    for (int p = 0; p < RT_PASS_COUNT; ++p)
        rt_json_printf(j, ", \"%s_ms\": %.3f", rt_pass_names[p], img->pass_ms[p]);
    rt_json_printf(j, ", \"render_ms\": %.3f}", img->total_ms);
}

static rt_status write_outputs(const render_opts *r, const rt_cpu_images *img, const char *cfg,
                               const char *seed, const char *run, const char *timings)
{
    uint8_t *rgb = NULL;
    rt_status st = RT_OK;
    for (int i = 0; i < r->num_outputs && st == RT_OK; ++i) {
        const char *path = r->outputs[i];
        if (rt_cli_is_exr(path)) {
#ifdef RT_HAVE_EXR
            const rt_exr_attr attrs[] = {{"ropetrace.configuration", cfg},
                                         {"ropetrace.seed", seed},
                                         {"ropetrace.run", run},
                                         {"ropetrace.timings", timings}};
            rt_exr_image e = {img->width, img->height, img->color, img->gbuf, attrs, 4};
            st = rt_exr_write(path, &e);
#endif
        } else {
#ifdef RT_HAVE_OIIO
            size_t n = (size_t)img->width * img->height;
            if (!rgb && !(rgb = malloc(n * 3))) {
                st = rt_fail(RT_ERR_RUNTIME, "%s: out of memory", path);
                break;
            }
            rt_cli_tonemap_rgb8(&img->color[0].x, n, 4, rgb);
            st = rt_image_write_u8(path, rgb, (int)img->width, (int)img->height, 3);
#endif
        }
    }
    (void)cfg, (void)seed, (void)run, (void)timings;
    free(rgb);
    return st;
}

int rt_cmd_render(int argc, char **argv)
{
    rt_cli_opts o;
    rt_cli_opts_init(&o, "render");
    render_opts r = {640, 360, 16, 2, 2, 0, 0, RT_CPU_DEFAULT_TILE, RT_UPSAMPLE_JOINT_BILATERAL,
                     0, {0, 0, 0}, NULL, {0}, 0, 0, 0, 1};
    const char *scene_path = NULL;
    int pr = parse_args(argc, argv, &o, &r, &scene_path);
    if (pr < 0) {
        rt_help_render(stdout);
        return RT_EXIT_OK;
    }
    if (pr > 0)
        return pr;
    o.accel.build = rt_build_desc_defaults(o.accel.build);

    rt_scene *scene = NULL;
    rt_accel *accel = NULL;
    rt_render_data *rdata = NULL;
    rt_cpu_renderer *cpu = NULL;
    rt_cpu_images img = {0};
    rt_json cfg = {0}, run = {0}, tim = {0}, stats = {0};
    double t0 = rt_cli_now_us();
    rt_status st = rt_cli_load_scene(scene_path, o.quiet, &scene);
    double t1 = rt_cli_now_us();
    if (st == RT_OK)
        st = rt_accel_build(scene, &o.accel, &accel);
    double t2 = rt_cli_now_us();
    RtFrame frame;
    if (st == RT_OK)
        st = rt_render_data_build(scene, accel, &rdata);
    if (st == RT_OK && r.camera != 0)
        st = rt_fail(RT_ERR_INPUT, "%s: --camera %lu: the scene model keeps one camera (0)",
                     scene_path, r.camera);
    if (st == RT_OK) {
        rt_frame_options fo = rt_frame_options_default();
        fo.width = (uint32_t)r.width;
        fo.height = (uint32_t)r.height;
        fo.spp = (uint32_t)r.spp;
        fo.bounces = (uint32_t)r.bounces;
        fo.scale = (uint32_t)r.scale;
        fo.upsample = r.upsample;
        fo.seed = (uint32_t)r.seed;
        fo.env_set = r.env_set;
        memcpy(fo.env, r.env, sizeof fo.env);
        st = rt_frame_make(scene, &fo, &frame);
    }
    double t3 = rt_cli_now_us();
#ifdef RT_HAVE_GL
    if (st == RT_OK && r.gl) {
        rt_gl_render_run gr = {(rt_gl_platform)r.gl_platform, (uint32_t)r.frames, 0, o.quiet};
        st = rt_gl_render_frames(&gr, accel, rdata, &frame, &img, stderr);
    }
#endif
    if (st == RT_OK && !r.gl) {
        rt_cpu_desc cd;
        rt_cpu_desc_default(&cd);
        cd.threads = (uint32_t)o.threads;
        cd.tile_size = (uint32_t)r.tile;
        cd.progress = !o.quiet;
        st = rt_cpu_create(&cd, &cpu);
    }
    if (st == RT_OK && !r.gl) {
        RtRenderData view = rt_render_data_view(rdata);
        RtKernelData kd = rt_accel_kernel_data(accel);
        kd.render = &view;
        st = rt_cpu_render(cpu, &kd, &frame, &img);
    }
    if (st == RT_OK) {
        config_json(&cfg, scene_path, &o, &r, &frame, (unsigned)r.tile);
        rt_json_printf(&run, "{");
        rt_json_run_record(&run, "render", o.threads, cfg.oom ? "{}" : cfg.buf);
        rt_json_printf(&run, "}");
        timings_json(&tim, (t1 - t0) * 1e-3, (t2 - t1) * 1e-3, (t3 - t2) * 1e-3, &img);
        char seed[16];
        snprintf(seed, sizeof seed, "%u", frame.seed);
        if (cfg.oom || run.oom || tim.oom)
            st = rt_fail(RT_ERR_RUNTIME, "render: out of memory for the run record");
        else
            st = write_outputs(&r, &img, cfg.buf, seed, run.buf, tim.buf);
        if (st == RT_OK && r.stats) {
            rt_json_printf(&stats, "{\"configuration\": %s, \"seed\": %u, \"timings\": %s, "
                                   "\"instances\": %u, \"triangles\": %llu, \"outputs\": [",
                           cfg.buf, frame.seed, tim.buf, scene->num_instances,
                           (unsigned long long)rt_scene_instanced_tris(scene));
            for (int i = 0; i < r.num_outputs; ++i) {
                rt_json_printf(&stats, i ? ", " : "");
                rt_json_string(&stats, r.outputs[i]);
            }
            rt_json_printf(&stats, "], ");
            rt_json_run_record(&stats, "render", o.threads, cfg.buf);
            rt_json_printf(&stats, "}\n");
            st = stats.oom ? rt_fail(RT_ERR_RUNTIME, "render: out of memory for --stats")
                           : rt_write_file_atomic(r.stats, stats.buf, stats.len);
        }
    }
    if (st == RT_OK && !o.quiet && cpu)
        fprintf(stderr, "render: %ux%u, %u spp, %u bounces, scale %u: %.1f ms (%u threads)\n",
                frame.width, frame.height, frame.spp, frame.bounces, frame.scale, img.total_ms,
                rt_cpu_threads(cpu));
    rt_json_free(&cfg);
    rt_json_free(&run);
    rt_json_free(&tim);
    rt_json_free(&stats);
    rt_cpu_images_free(&img);
    rt_cpu_release(cpu);
    rt_render_data_release(rdata);
    rt_accel_release(accel);
    rt_scene_release(scene);
    return st == RT_OK ? RT_EXIT_OK : rt_cli_fail(st);
}
