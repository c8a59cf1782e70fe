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
#ifdef RT_HAVE_GL
#define GL_DEFAULT_TILE RT_GL_RENDER_DEFAULT_TILE
#else
#define GL_DEFAULT_TILE 0u
#endif

enum { OPT_OUT = 'o', OPT_BACKEND = RT_OPT_FIRST_FRAME_LOCAL, OPT_STATS, OPT_TILE, OPT_FRAMES, OPT_REFERENCE };

#define RENDER_WORST 5u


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
            "  --gl-platform P       gl only: osmesa (default; $RT_GL_PLATFORM overrides) | egl\n"
            "  --shader-dir DIR      gl only: compile shaders/ and core/kernels/ of the source tree\n"
            "                        DIR, not the copies built in (live editing; also\n"
            "                        $RT_SHADER_DIR; warns)\n"
            "  --frames N            gl only: render N frames, report per-pass GPU medians of\n"
            "                        all but the first (default 1)\n"
            "  --size WxH            image size (default 640x360)\n"
            "  --spp N               indirect samples per pixel (default 16)\n"
            "  --bounces B           surface interactions after the primary hit (default 2;\n"
            "                        0: emission only)\n"
            "  --indirect-scale S    1: indirect light per pixel; 2: per 2x2 block, 4: per 4x4\n"
            "                        block, upsampled (default 2)\n"
            "  --upsample MODE       scale 2, 4 only: nearest | bilinear | joint-bilateral\n"
            "                        (default; these three interpolate) | retrace\n"
            "                        (joint-bilateral, then a full-resolution path trace of the\n"
            "                        pixels no low-res sample agrees with, spp/scale^2 paths)\n"
            "  --seed S              random seed (default 0)\n"
            RT_CLI_CAMERA_HELP
            "  --env R,G,B           uniform environment radiance (default: black if the scene\n"
            "                        has an emissive material, else 1,1,1 with a warning)\n"
            "  --tile N              tile side in pixels (default %u on cpu, %u on gl; results\n"
            "                        do not depend on it)\n"
            "  --nee                 next-event estimation: sample the emissive triangles at every\n"
            "                        bounce, MIS-weighted against the BSDF samples (power\n"
            "                        heuristic); no effect on a scene without emitters\n"
            "  --stats FILE.json     the configuration, timings and run record as JSON\n"
            "  --reference REF       compare the image (8-bit sRGB, as `diff` does: this render is\n"
            "                        A, REF is B) with REF (EXR or PNG of the same size): psnr,\n"
            "                        max and rmse on the summary line, and an \"error\" object\n"
            "                        with the keys of `diff --json` (and \"reference\") in --stats\n" RT_CLI_ACCEL_HELP RT_CLI_ANIM_HELP
            "  --threads N           cpu only: worker threads (default: the online CPUs)\n"
            "  --quiet               no warnings\n"
            "  -h, --help            this text\n"
            "Options without effect on the chosen backend are refused (exit 2). Every output's\n"
            "directory is checked before the scene is loaded.\n",
            RT_CPU_DEFAULT_TILE, GL_DEFAULT_TILE);
}

typedef struct render_opts {
    rt_cli_frame_args frame;
    unsigned long tile;
    const char *stats;
    const char *reference; /* --reference */
    const char *outputs[MAX_OUTPUTS];
    int num_outputs;
    int gl;               /* --backend gl */
    unsigned long frames;
    int tile_set, frames_set;
} render_opts;

static int parse_args(int argc, char **argv, rt_cli_opts *o, render_opts *r, const char **scene)
{
    static const struct option opts[] = {
        RT_CLI_COMMON_OPTIONS,
        RT_CLI_ACCEL_OPTIONS, RT_CLI_ANIM_OPTIONS,
        RT_CLI_FRAME_OPTIONS,
        RT_CLI_GL_OPTION,
        {"output", required_argument, 0, OPT_OUT},
        {"backend", required_argument, 0, OPT_BACKEND},
        {"stats", required_argument, 0, OPT_STATS},
        {"tile", required_argument, 0, OPT_TILE},
        {"frames", required_argument, 0, OPT_FRAMES},
        {"reference", required_argument, 0, OPT_REFERENCE},
        {0, 0, 0, 0}};
    int c;
    while ((c = rt_cli_next_frame_option(o, &r->frame, argc, argv, ":ho:", opts)) != -1) {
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
        case OPT_FRAMES:
            bad = rt_cli_parse_uint("render", "--frames", optarg, 1, 100000, &r->frames);
            r->frames_set = 1;
            break;
        case OPT_TILE:
            bad = rt_cli_parse_uint("render", "--tile", optarg, 1, 4096, &r->tile);
            r->tile_set = 1;
            break;
        case OPT_STATS: r->stats = optarg; break;
        case OPT_REFERENCE: r->reference = optarg; break;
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
    if (o->shader_dir && !r->gl)
        return rt_cli_usage("render", "--shader-dir is for --backend gl");
    if (r->num_outputs == 0 && !r->stats && !r->reference)
        return rt_cli_usage("render", "nothing to write: give -o OUT.exr|OUT.png, --stats or --reference");
    if (!r->gl && r->frames_set)
        return rt_cli_usage("render", "--frames has no effect on the cpu backend (give --backend gl)");
    if (!r->gl && o->gl_platform)
        return rt_cli_usage("render", "--gl-platform has no effect on the cpu backend (give --backend gl)");
    if (r->gl && o->threads_set)
        return rt_cli_usage("render", "--threads has no effect on the gl backend (cpu only)");
    ur = rt_cli_frame_check("render", &r->frame);
    if (ur)
        return ur;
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

/* Every output's directory, before the scene is loaded (an error names the path). */
static rt_status check_outputs(const render_opts *r)
{
    rt_status st = r->stats ? rt_cli_check_output(r->stats) : RT_OK;
    for (int i = 0; i < r->num_outputs && st == RT_OK; ++i)
        st = rt_cli_check_output(r->outputs[i]);
    return st;
}

/* The configuration as JSON: everything that determines the image. */
static void config_json(rt_json *j, const char *scene, const rt_cli_opts *o, const render_opts *r,
                        const RtFrame *f, const rt_cli_frame_info *info, unsigned tile)
{
    rt_json_printf(j, "{\"scene\": ");
    rt_json_string(j, scene);
    rt_json_printf(j, ", \"backend\": \"%s\"", r->gl ? "gl" : "cpu");
    rt_json_printf(j,
                   ", \"width\": %u, \"height\": %u, \"spp\": %u, "
                   "\"bounces\": %u, \"indirect_scale\": %u, \"upsample\": \"%s\", \"seed\": %u",
                   f->width, f->height, f->spp, f->bounces, f->scale, rt_cli_upsample_names[f->upsample],
                   f->seed);
    rt_cli_frame_info_json(j, f, info);
    /* the pose as given on the command line; absent without --time, so a still scene's record is
     * unchanged */
    if (o->time_set)
        rt_json_printf(j, ", \"time\": %.17g", o->time);
    if (o->animation_set)
        rt_json_printf(j, ", \"animation\": %ld", o->animation);
    rt_json_printf(j, ", \"threads\": %d, \"tile\": %u, \"builder\": \"%s\", \"max_leaf\": %u, \"flatten\": %d, "
                      "\"nee\": %s}",
                   o->threads, tile, rt_builder_name(o->accel.build.builder),
                   rt_build_desc_defaults(o->accel.build).max_leaf, (int)o->accel.flatten,
                   (f->flags & RT_FRAME_NEE) ? "true" : "false");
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

/* The image against --reference (rgb: its 8-bit sRGB, read before rendering): diff's statistics
 * into *err as the stats JSON's "error" object, *out for the summary line. */
static rt_status reference_error(const char *ref, const uint8_t *ref_rgb, int rw, int rh, const rt_cpu_images *img,
                                 rt_json *err, rt_image_stats *out)
{
    if ((uint32_t)rw != img->width || (uint32_t)rh != img->height)
        return rt_fail(RT_ERR_INPUT, "%s: %dx%d, but the render is %ux%u", ref, rw, rh, img->width, img->height);
    const size_t n = (size_t)img->width * img->height;
    uint8_t *rgb = malloc(n * 3);
    rt_worst_pixel worst[RENDER_WORST];
    uint32_t nworst = 0;
    uint64_t differing = 0;
    rt_status st = rgb ? RT_OK : rt_fail(RT_ERR_RUNTIME, "render: out of memory for the reference comparison");
    if (st == RT_OK) {
        rt_cli_tonemap_rgb8(&img->color[0].x, n, 4, rgb);
        st = rt_metrics_compare_u8(rgb, ref_rgb, img->width, img->height, 3, out);
    }
    if (st == RT_OK)
        st = rt_metrics_worst_u8(rgb, ref_rgb, img->width, img->height, 3, RENDER_WORST, worst, &nworst, &differing);
    if (st == RT_OK) {
        rt_json_printf(err, "{\"reference\": ");
        rt_json_string(err, ref);
        rt_json_printf(err, ", ");
        rt_cli_error_json(err, (int)img->width, (int)img->height, out, worst, nworst, differing);
        rt_json_printf(err, "}");
    }
    free(rgb);
    return st;
}

int rt_cmd_render(int argc, char **argv)
{
    rt_cli_opts o;
    rt_cli_opts_init(&o, "render");
    render_opts r = {.tile = RT_CPU_DEFAULT_TILE, .frames = 1};
    rt_cli_frame_args_init(&r.frame);
    const char *scene_path = NULL;
    int pr = parse_args(argc, argv, &o, &r, &scene_path);
    if (pr < 0) {
        rt_help_render(stdout);
        return RT_EXIT_OK;
    }
    if (pr > 0)
        return pr;
    rt_cli_default_rope_order(&o, r.gl);
    if (r.gl && (pr = rt_cli_choose_shaders(&o)) != 0)
        return pr;

    rt_scene *scene = NULL;
    rt_accel *accel = NULL;
    rt_render_data *rdata = NULL;
    rt_cpu_renderer *cpu = NULL;
    rt_cpu_images img = {0};
    rt_json cfg = {0}, run = {0}, tim = {0}, stats = {0}, err = {0};
    double ms[3] = {0, 0, 0}; /* load, accel, render data */
    rt_cli_frame_info info;
    uint8_t *ref_rgb = NULL;
    int ref_w = 0, ref_h = 0;
    rt_image_stats es;
    rt_status st = check_outputs(&r);
    /* the reference first: a bad one fails before the render, not after */
    if (st == RT_OK && r.reference)
        st = rt_cli_read_rgb8(r.reference, &ref_rgb, &ref_w, &ref_h);
    if (st == RT_OK)
        st = rt_cli_load_accel(&o, scene_path, &scene, &accel, &rdata, ms);
    RtFrame frame;
    double t2 = rt_cli_now_us();
    if (st == RT_OK)
        st = rt_cli_frame_make(&r.frame, scene_path, scene, &frame, &info);
    if (st == RT_OK)
        st = rt_cli_frame_nee(&r.frame, scene, rdata, &frame);
    double t3 = rt_cli_now_us();
#ifdef RT_HAVE_GL
    if (st == RT_OK && r.gl) {
        rt_gl_render_run gr = {(rt_gl_platform)o.gl_platform, (uint32_t)r.frames,
                               r.tile_set ? (uint32_t)r.tile : 0u, o.quiet};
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
        config_json(&cfg, scene_path, &o, &r, &frame, &info,
                    (unsigned)(r.gl && !r.tile_set ? GL_DEFAULT_TILE : r.tile));
        rt_json_printf(&run, "{");
        rt_json_run_record(&run, "render", o.threads, &cfg);
        rt_json_printf(&run, "}");
        timings_json(&tim, ms[0], ms[1], ms[2] + (t3 - t2) * 1e-3, &img);
        char seed[16];
        snprintf(seed, sizeof seed, "%u", frame.seed);
        if (r.reference)
            st = reference_error(r.reference, ref_rgb, ref_w, ref_h, &img, &err, &es);
        if (st != RT_OK)
            ;
        else if (cfg.oom || run.oom || tim.oom || err.oom)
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
            if (r.reference)
                rt_json_printf(&stats, "\"error\": %s, ", err.buf);
            rt_json_run_record(&stats, "render", o.threads, &cfg);
            rt_json_printf(&stats, "}\n");
            st = stats.oom ? rt_fail(RT_ERR_RUNTIME, "render: out of memory for --stats")
                           : rt_write_file_atomic(r.stats, stats.buf, stats.len);
        }
    }
    char esum[160] = "";
    if (st == RT_OK && r.reference)
        snprintf(esum, sizeof esum, "; vs reference: psnr %.2f dB, max %.2f %%, rmse %.3f %%, over 20%% %.3f %% of pixels",
                 es.psnr, es.max, es.rmse, es.over_20);
    if (st == RT_OK && !o.quiet && cpu)
        fprintf(stderr, "render: %ux%u, %u spp, %u bounces, scale %u%s: %.1f ms (%u threads)%s\n",
                frame.width, frame.height, frame.spp, frame.bounces, frame.scale,
                (frame.flags & RT_FRAME_NEE) ? ", nee" : "", img.total_ms, rt_cpu_threads(cpu), esum);
    else if (st == RT_OK && !o.quiet && r.reference)
        fprintf(stderr, "render: %s%s\n", r.reference, esum);
    rt_json_free(&cfg);
    rt_json_free(&run);
    rt_json_free(&tim);
    rt_json_free(&stats);
    rt_json_free(&err);
    free(ref_rgb);
    rt_cpu_images_free(&img);
    rt_cpu_release(cpu);
    rt_render_data_release(rdata);
    rt_accel_release(accel);
    rt_scene_release(scene);
    return st == RT_OK ? RT_EXIT_OK : rt_cli_fail(st);
}
