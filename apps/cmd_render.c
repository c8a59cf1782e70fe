/* cmd_render.c - `ropetrace render SCENE`: the whole pipeline on the CPU backend, written as
 * EXR (linear radiance + AOVs + the run in the header) and/or 8-bit sRGB PNG. */
#include "rt_cli.h"
#include "rt_render_cli.h"
#include "backend_cpu/rt_cpu.h"
#include "core/rt_render_data.h"
#include "core/rt_frame.h"
#include "core/rt_anim.h"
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

enum {
    OPT_OUT = 'o',
    OPT_BACKEND = RT_OPT_FIRST_FRAME_LOCAL,
    OPT_STATS,
    OPT_TILE,
    OPT_REPEAT,
    OPT_FRAMES,
    OPT_FPS,
    OPT_START,
    OPT_REFERENCE,
    OPT_AOV_STATS
};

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
            "  --frames N            a sequence: frame k = 0 .. N-1 posed at --start + k / --fps\n"
            "                        seconds (glTF animation --animation, default 0) with frame\n"
            "                        index k, written to every -o PATTERN formatted with k:\n"
            "                        one %%d (flags 0 and -, width <= 9; %%%% for a %%), e.g.\n"
            "                        -o seq_%%04d.exr; frame k equals `--time t_k --frame k`\n"
            "                        alone; --stats gets a \"frames\" array\n"
            "  --fps F               frames per second of --frames (default 30)\n"
            "  --start T0            the first frame's time in seconds (default 0)\n"
            "  --frame K             frame index: keys the random numbers (default 0, the same\n"
            "                        images as without it)\n"
            "  --repeat N            gl only: render one frame N times, report per-pass GPU\n"
            "                        medians of all but the first (default 1)\n"
            "  --size WxH            image size (default 640x360)\n"
            "  --spp N               indirect samples per pixel (default 16)\n"
            "  --bounces B           surface interactions after the primary hit (default 2;\n"
            "                        0: emission only)\n"
            "  --indirect-scale S    1: indirect light per pixel; 2: per 2x2 block, 4: per 4x4\n"
            "                        block, upsampled (default 2)\n"
            "  --upsample MODE       scale 2, 4 only: nearest | bilinear | joint-bilateral (these\n"
            "                        three interpolate) | retrace (default: joint-bilateral,\n"
            "                        then a full-resolution path trace of the pixels too few\n"
            "                        low-res samples agree with, spp/scale^2 paths)\n"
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
            "  --aov-stats           one more frame, untimed, through kernels that count (the same\n"
            "                        images): every EXR gets uint32 channels stats.primary.nodes,\n"
            "                        .tris, .rays (the camera ray) and stats.bounceK.nodes, .tris,\n"
            "                        .rays for K = 1 .. B (what vertex K-1 of the paths traced:\n"
            "                        the ray leaving it and, with --nee, its shadow ray; summed\n"
            "                        over the paths; at scale S pixel (x, y) shows low-res pixel\n"
            "                        (x/S, y/S)); with a re-trace pass also\n"
            "                        stats.retrace.bounceK.* (each pixel's own re-traced paths);\n"
            "                        --stats gets \"traced\" totals per pass (rays, nodes, tris);\n"
            "                        with --frames for every frame (its EXR, its frames entry)\n"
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
    const char *outputs[MAX_OUTPUTS]; /* paths, or with --frames patterns (format_output) */
    int num_outputs;
    int gl;               /* --backend gl */
    unsigned long repeat; /* --repeat: gl timing of one still frame */
    unsigned long frames; /* --frames: a sequence */
    double fps, start;
    int tile_set, repeat_set, frames_set, fps_set, start_set;
    int aov_stats; /* --aov-stats: one more, untimed frame through core/kernels/stats_aov.h */
} render_opts;

/* An output path of a sequence: PATTERN with its one %d (flags 0 and -, width <= 9) replaced by
 * the frame number and %% by %. The pattern never reaches printf: only the number is formatted,
 * by a fixed format. Returns 0, or -1 with *why set (a bad pattern, or a path too long for out);
 * *has_d tells whether the pattern held a %d. */
static int format_output(const char *pat, unsigned long frame, char *out, size_t size, int *has_d, const char **why)
{
    size_t n = 0;
    *has_d = 0;
    for (const char *p = pat; *p; ++p) {
        char num[32];
        const char *piece = num;
        if (*p != '%') {
            num[0] = *p;
            num[1] = '\0';
        } else if (p[1] == '%') {
            piece = "%";
            ++p;
        } else {
            int zero = 0, left = 0, width = 0;
            for (++p; *p == '0' || *p == '-'; ++p) {
                zero |= *p == '0';
                left |= *p == '-';
            }
            if (*p >= '1' && *p <= '9')
                width = *p++ - '0';
            if (*p != 'd') {
                *why = *p >= '0' && *p <= '9' ? "a %d width over 9" : "a '%' that is neither %d nor %%";
                return -1;
            }
            if ((*has_d)++) {
                *why = "more than one %d";
                return -1;
            }
            if (left)
                snprintf(num, sizeof num, "%-*lu", width, frame);
            else if (zero)
                snprintf(num, sizeof num, "%0*lu", width, frame);
            else
                snprintf(num, sizeof num, "%*lu", width, frame);
        }
        size_t len = strlen(piece);
        if (n + len >= size) {
            *why = "the path is too long";
            return -1;
        }
        memcpy(out + n, piece, len);
        n += len;
    }
    out[n] = '\0';
    return 0;
}

static int parse_double(const char *what, const char *s, double *out)
{
    char *end = NULL;
    double v = strtod(s, &end);
    if (!*s || *end || !isfinite(v))
        return rt_cli_usage("render", "%s: '%s' is not a finite number", what, s);
    *out = v;
    return 0;
}

/* Some -o is an EXR (a sequence's pattern has its frames' extension). */
static int any_exr_output(const render_opts *r)
{
    for (int i = 0; i < r->num_outputs; ++i)
        if (rt_cli_is_exr(r->outputs[i]))
            return 1;
    return 0;
}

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
        {"repeat", required_argument, 0, OPT_REPEAT},
        {"frames", required_argument, 0, OPT_FRAMES},
        {"fps", required_argument, 0, OPT_FPS},
        {"start", required_argument, 0, OPT_START},
        {"reference", required_argument, 0, OPT_REFERENCE},
        {"aov-stats", no_argument, 0, OPT_AOV_STATS},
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
        case OPT_REPEAT:
            bad = rt_cli_parse_uint("render", "--repeat", optarg, 1, 100000, &r->repeat);
            r->repeat_set = 1;
            break;
        case OPT_FRAMES:
            bad = rt_cli_parse_uint("render", "--frames", optarg, 1, 100000, &r->frames);
            r->frames_set = o->sequence = 1;
            break;
        case OPT_FPS:
            bad = parse_double("--fps", optarg, &r->fps);
            if (!bad && !(r->fps > 0.0))
                bad = rt_cli_usage("render", "--fps: '%s' is not > 0", optarg);
            r->fps_set = 1;
            break;
        case OPT_START:
            bad = parse_double("--start", optarg, &r->start);
            r->start_set = 1;
            break;
        case OPT_TILE:
            bad = rt_cli_parse_uint("render", "--tile", optarg, 1, 4096, &r->tile);
            r->tile_set = 1;
            break;
        case OPT_STATS: r->stats = optarg; break;
        case OPT_REFERENCE: r->reference = optarg; break;
        case OPT_AOV_STATS: r->aov_stats = 1; break;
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
    if (!r->gl && r->repeat_set)
        return rt_cli_usage("render", "--repeat has no effect on the cpu backend (give --backend gl)");
    if (!r->gl && o->gl_platform)
        return rt_cli_usage("render", "--gl-platform has no effect on the cpu backend (give --backend gl)");
    if (r->gl && o->threads_set)
        return rt_cli_usage("render", "--threads has no effect on the gl backend (cpu only)");
    if ((r->fps_set || r->start_set) && !r->frames_set)
        return rt_cli_usage("render", "--%s needs --frames", r->fps_set ? "fps" : "start");
    if (r->frames_set && r->repeat_set)
        return rt_cli_usage("render", "--repeat times one still frame; it does not go with --frames");
    if (r->frames > 1 && (o->time_set || r->frame.frame_set))
        return rt_cli_usage("render", "--%s is for one frame: --frames %lu gives frame k the time --start + k / --fps "
                            "and the index k", o->time_set ? "time" : "frame", r->frames);
    if (r->frames_set && o->time_set && r->start_set)
        return rt_cli_usage("render", "--time and --start both set the first frame's time");
    if (r->frames > 1 && r->reference)
        return rt_cli_usage("render", "--reference compares one image; it does not go with --frames %lu", r->frames);
    if (r->aov_stats && !any_exr_output(r) && !r->stats)
        return rt_cli_usage("render", "--aov-stats writes EXR channels and --stats totals: give -o OUT.exr or --stats");
    ur = rt_cli_frame_check("render", &r->frame);
    if (ur)
        return ur;
    for (int i = 0; i < r->num_outputs; ++i) {
        char path[4096];
        const char *p = r->outputs[i], *why = NULL;
        int has_d = 0;
        if (r->frames_set) {
            if (format_output(p, 0, path, sizeof path, &has_d, &why))
                return rt_cli_usage("render", "-o %s: %s (a pattern holds one %%d, with flags 0 or - and a width up "
                                    "to 9, and %%%% for a %%)", p, why);
            if (r->frames > 1 && !has_d)
                return rt_cli_usage("render", "-o %s: --frames %lu needs a pattern with a %%d for the frame number",
                                    p, r->frames);
            p = path;
        }
        const char *dot = strrchr(p, '.');
        const char *slash = strrchr(p, '/');
        if (!dot || (slash && dot < slash))
            return rt_cli_usage("render", "%s: no extension to choose the format by", r->outputs[i]);
#ifndef RT_HAVE_EXR
        if (rt_cli_is_exr(p))
            return rt_cli_usage("render", "%s: this build has no OpenEXR output", r->outputs[i]);
#endif
#ifndef RT_HAVE_OIIO
        if (!rt_cli_is_exr(p))
            return rt_cli_usage("render", "%s: this build writes only EXR (no OpenImageIO)",
                                r->outputs[i]);
#endif
    }
    return 0;
}

/* What one run renders: frame indices first .. first + count - 1 (a still: one frame, --frame
 * K). */
typedef struct render_plan {
    uint32_t count, first;
    int posed; /* the scene is posed every frame (--time or --frames) */
} render_plan;

static double frame_time(const rt_cli_opts *o, const render_opts *r, uint32_t k)
{
    if (o->time_set)
        return o->time;
    /* in double, from the index: no drift accumulates over a long sequence */
    return (r->start_set ? r->start : 0.0) + (double)k / (r->fps_set ? r->fps : 30.0);
}

/* The output paths of frame k: the patterns formatted (checked by parse_args) or, without
 * --frames, the paths as given. */
static void frame_paths(const render_opts *r, uint32_t k, char paths[][4096])
{
    for (int i = 0; i < r->num_outputs; ++i) {
        int has_d;
        const char *why;
        if (!r->frames_set || format_output(r->outputs[i], k, paths[i], sizeof paths[i], &has_d, &why))
            snprintf(paths[i], sizeof paths[i], "%s", r->outputs[i]);
    }
}

/* Every output's directory, for every frame, before the scene is loaded (an error names the
 * path). */
static rt_status check_outputs(const render_opts *r, const render_plan *plan)
{
    rt_status st = r->stats ? rt_cli_check_output(r->stats) : RT_OK;
    char paths[MAX_OUTPUTS][4096];
    for (uint32_t k = 0; k < plan->count && st == RT_OK; ++k) {
        frame_paths(r, plan->first + k, paths);
        for (int i = 0; i < r->num_outputs && st == RT_OK; ++i)
            st = rt_cli_check_output(paths[i]);
        if (!r->frames_set)
            break;
    }
    return st;
}

/* The configuration as JSON: everything that determines the image of frame 'index' at time t
 * (posed: --time or --frames given; else no time is recorded, so a still scene's record is
 * unchanged). */
static void config_json(rt_json *j, const char *scene, const rt_cli_opts *o, const render_opts *r,
                        const RtFrame *f, const rt_cli_frame_info *info, unsigned tile, int posed,
                        double t, int32_t animation, uint32_t index)
{
    rt_json_printf(j, "{\"scene\": ");
    rt_json_string(j, scene);
    rt_json_printf(j, ", \"backend\": \"%s\"", r->gl ? "gl" : "cpu");
    rt_json_printf(j,
                   ", \"width\": %u, \"height\": %u, \"spp\": %u, "
                   "\"bounces\": %u, \"indirect_scale\": %u, \"upsample\": \"%s\", \"seed\": %lu",
                   f->width, f->height, f->spp, f->bounces, f->scale, rt_cli_upsample_names[f->upsample],
                   r->frame.seed);
    rt_cli_frame_info_json(j, f, info);
    if (posed)
        rt_json_printf(j, ", \"time\": %.17g", t);
    if (posed && (o->animation_set || r->frames_set))
        rt_json_printf(j, ", \"animation\": %d", (int)animation);
    if (r->frame.frame_set || r->frames_set)
        rt_json_printf(j, ", \"frame\": %u", index);
    if (r->frames_set)
        rt_json_printf(j, ", \"frames\": %lu, \"fps\": %.17g, \"start\": %.17g", r->frames, r->fps_set ? r->fps : 30.0,
                       r->start_set ? r->start : 0.0);
    rt_json_printf(j, ", \"threads\": %d, \"tile\": %u, \"builder\": \"%s\", \"max_leaf\": %u, \"flatten\": %d, "
                      "\"nee\": %s}",
                   o->threads, tile, rt_builder_name(o->accel.build.builder),
                   rt_build_desc_defaults(o->accel.build).max_leaf, (int)o->accel.flatten,
                   (f->flags & RT_FRAME_NEE) ? "true" : "false");
}

/* "traced": the rays, nodes and triangles each pass's statistics records add up to */
static void traced_json(rt_json *j, const rt_cpu_images *img)
{
    uint64_t tg[3], ti[3], tr[3];
    rt_cpu_images_traced(img, tg, ti, tr);
    rt_json_printf(j, "\"traced\": {\"gbuffer\": {\"rays\": %llu, \"nodes\": %llu, \"tris\": %llu}, "
                      "\"indirect\": {\"rays\": %llu, \"nodes\": %llu, \"tris\": %llu}",
                   (unsigned long long)tg[2], (unsigned long long)tg[0], (unsigned long long)tg[1],
                   (unsigned long long)ti[2], (unsigned long long)ti[0], (unsigned long long)ti[1]);
    if (img->aov_retrace)
        rt_json_printf(j, ", \"retrace\": {\"rays\": %llu, \"nodes\": %llu, \"tris\": %llu}",
                       (unsigned long long)tr[2], (unsigned long long)tr[0], (unsigned long long)tr[1]);
    rt_json_printf(j, "}");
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

#ifdef RT_HAVE_EXR
#define STATS_NAMES 3
static const char *const g_stat_names[STATS_NAMES] = {"nodes", "tris", "rays"}; /* stats_aov.h's RT_AOV_* order */

/* stats_aov.h's records as full-resolution uint32 planes stats.primary.* and stats.bounceK.*
 * (K = 1 .. bounces: the rays leaving vertex K - 1 of the paths): pixel (x, y) carries low-res
 * pixel (x / scale, y / scale), the block of scale x scale pixels it lies in; with a re-trace
 * pass also stats.retrace.bounceK.*, pixel (x, y)'s own re-traced paths (0 where none). */
static rt_status stats_planes(const rt_cpu_images *img, rt_exr_plane **planes, char (**names)[48], uint32_t **data,
                              uint32_t *num)
{
    const uint32_t w = img->width, h = img->height, s = img->scale, B = img->aov_bounces;
    const uint32_t n = STATS_NAMES * (1u + B + (img->aov_retrace ? B : 0u));
    const size_t full = (size_t)w * h, ind_end = full + (size_t)img->lo_width * img->lo_height * B;
    *num = 0;
    *planes = calloc(n, sizeof **planes);
    *names = calloc(n, sizeof **names);
    *data = malloc(full * n * sizeof **data);
    if (!*planes || !*names || !*data)
        return rt_fail(RT_ERR_RUNTIME, "render: out of memory for the --aov-stats channels");
    for (uint32_t c = 0; c < n; ++c) {
        const uint32_t group = c / STATS_NAMES, k = c % STATS_NAMES;
        uint32_t *plane = *data + full * c;
        const int re = group > B;
        if (group == 0)
            snprintf((*names)[c], sizeof (*names)[c], "stats.primary.%s", g_stat_names[k]);
        else if (!re)
            snprintf((*names)[c], sizeof (*names)[c], "stats.bounce%u.%s", group, g_stat_names[k]);
        else
            snprintf((*names)[c], sizeof (*names)[c], "stats.retrace.bounce%u.%s", group - B, g_stat_names[k]);
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x) {
                const uint32_t lx = x / s < img->lo_width ? x / s : img->lo_width - 1u;
                const uint32_t ly = y / s < img->lo_height ? y / s : img->lo_height - 1u;
                const size_t rec = group == 0 ? (size_t)y * w + x
                                   : !re      ? full + ((size_t)ly * img->lo_width + lx) * B + group - 1u
                                              : ind_end + ((size_t)y * w + x) * B + (group - B - 1u);
                plane[(size_t)y * w + x] = img->aov[STATS_NAMES * rec + k];
            }
        (*planes)[c].name = (*names)[c];
        (*planes)[c].data = plane;
    }
    *num = n;
    return RT_OK;
}
#endif

static rt_status write_outputs(const render_opts *r, char paths[][4096], const rt_cpu_images *img,
                               const char *cfg, const char *seed, const char *run, const char *timings)
{
    uint8_t *rgb = NULL;
    rt_status st = RT_OK;
#ifdef RT_HAVE_EXR
    rt_exr_plane *planes = NULL;
    char (*names)[48] = NULL;
    uint32_t *data = NULL, num_planes = 0;
    if (img->aov && any_exr_output(r))
        st = stats_planes(img, &planes, &names, &data, &num_planes);
#endif
    for (int i = 0; i < r->num_outputs && st == RT_OK; ++i) {
        const char *path = paths[i];
        if (rt_cli_is_exr(path)) {
#ifdef RT_HAVE_EXR
            const rt_exr_attr attrs[] = {{"ropetrace.configuration", cfg},
                                         {"ropetrace.seed", seed},
                                         {"ropetrace.run", run},
                                         {"ropetrace.timings", timings}};
            rt_exr_image e = {img->width, img->height, img->color, img->gbuf, attrs, 4, planes, num_planes};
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
#ifdef RT_HAVE_EXR
    free(planes);
    free(names);
    free(data);
#endif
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

/* The statistics frame's records into img (rt_cpu_images_adopt_stats); si is freed either way. */
static rt_status take_stats(rt_status st, rt_cpu_images *img, rt_cpu_images *si, const char *backend)
{
    const char *differs = st == RT_OK ? rt_cpu_images_adopt_stats(img, si) : NULL;
    if (st != RT_OK)
        rt_cpu_images_free(si);
    if (differs)
        st = rt_fail(RT_ERR_RUNTIME, "render --aov-stats: %s: the statistics kernels' %s image differs from the "
                                     "normal kernels' (core/kernels/stats_aov.h must not change an image)",
                     backend, differs);
    return st;
}

/* The backend of a run, made for the first frame and kept for the others. */
typedef struct render_backend {
    rt_cpu_renderer *cpu;
#ifdef RT_HAVE_GL
    rt_gl *gl;              /* a sequence's context; a still uses rt_gl_render_frames */
    rt_gl_renderer *glr;
    int scene_set; /* the scene is on the GPU: later frames upload what changed */
#endif
} render_backend;

/* One frame's images on the chosen backend; *upload gets the bytes sent to the GPU for it
 * (moved: instances moved since the last frame; the first frame uploads the whole scene). */
static rt_status render_frame(const rt_cli_opts *o, const render_opts *r, render_backend *b, const rt_scene *scene,
                              const rt_accel *accel, const rt_render_data *rdata, const RtFrame *frame, int moved, int deformed,
                              rt_cpu_images *img, uint64_t *upload)
{
    *upload = 0;
    rt_status st = r->aov_stats ? rt_aov_frame_check("render --aov-stats", frame) : RT_OK;
    if (st)
        return st; /* before the normal frame: a frame that cannot be counted is not rendered */
#ifdef RT_HAVE_GL
    if (r->gl && !r->frames_set) {
        rt_gl_render_run gr = {(rt_gl_platform)o->gl_platform, (uint32_t)(r->repeat_set ? r->repeat : 1u),
                               r->tile_set ? (uint32_t)r->tile : 0u, o->quiet, r->aov_stats};
        return rt_gl_render_frames(&gr, accel, rdata, frame, img, stderr);
    }
    if (r->gl) {
        if (!b->gl) {
            rt_gl_desc desc;
            rt_gl_desc_init(&desc);
            desc.platform = (rt_gl_platform)o->gl_platform;
            st = rt_gl_create(&desc, &b->gl);
            if (st == RT_OK)
                st = rt_gl_renderer_create(b->gl, r->tile_set ? (uint32_t)r->tile : 0u, &b->glr);
            if (st == RT_OK)
                rt_gl_renderer_set_progress(b->glr, !o->quiet);
            if (st == RT_OK && !o->quiet) {
                const rt_gl_info *info = rt_gl_get_info(b->gl);
                fprintf(stderr, "render: GL %s (%s), %s\n", info->renderer, info->version, info->display);
            }
        }
        const int first = !b->scene_set;
        const rt_gl_scene_change ch = {first || deformed > 1, moved || deformed,
                                       (moved || deformed) && (frame->flags & RT_FRAME_NEE), deformed, scene};
        if (st == RT_OK)
            st = rt_gl_renderer_update_scene(b->glr, accel, rdata, &ch);
        b->scene_set = st == RT_OK;
        if (st == RT_OK)
            st = rt_gl_renderer_render(b->glr, frame, img, NULL);
        *upload = b->glr ? rt_gl_renderer_take_uploaded(b->glr) : 0u;
        if (st == RT_OK && r->aov_stats) { /* after the timed frame, as on the CPU */
            rt_cpu_images si = {0};
            st = take_stats(rt_gl_renderer_render_stats(b->glr, frame, &si), img, &si, "gl");
        }
        return st;
    }
#endif
    if (!b->cpu) {
        rt_cpu_desc cd;
        rt_cpu_desc_default(&cd);
        cd.threads = (uint32_t)o->threads;
        cd.tile_size = (uint32_t)r->tile;
        cd.progress = !o->quiet;
        st = rt_cpu_create(&cd, &b->cpu);
    }
    if (st == RT_OK) {
        RtRenderData view = rt_render_data_view(rdata);
        RtKernelData kd = rt_accel_kernel_data(accel);
        kd.render = &view;
        st = rt_cpu_render(b->cpu, &kd, frame, img);
        /* after the timed frame, so the timings are the normal kernels' */
        if (st == RT_OK && r->aov_stats) {
            rt_cpu_images si = {0};
            st = take_stats(rt_cpu_render_stats(b->cpu, &kd, frame, &si), img, &si, "cpu");
        }
    }
    (void)o, (void)scene, (void)moved, (void)deformed;
    return st;
}

static void backend_release(render_backend *b)
{
    rt_cpu_release(b->cpu);
#ifdef RT_HAVE_GL
    rt_gl_renderer_release(b->glr);
    if (b->gl)
        rt_gl_release(b->gl);
#endif
}

int rt_cmd_render(int argc, char **argv)
{
    rt_cli_opts o;
    rt_cli_opts_init(&o, "render");
    render_opts r = {.tile = RT_CPU_DEFAULT_TILE};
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
    const render_plan plan = {r.frames_set ? (uint32_t)r.frames : 1u, r.frames > 1 ? 0u : (uint32_t)r.frame.frame,
                              o.time_set || r.frames_set};

    rt_scene *scene = NULL;
    rt_accel *accel = NULL;
    rt_render_data *rdata = NULL;
    render_backend be = {0};
    rt_cpu_images img = {0};
    rt_json cfg = {0}, run = {0}, tim = {0}, stats = {0}, err = {0}, seq = {0}, cfg0 = {0}, tim0 = {0};
    rt_cli_frame_info info;
    uint8_t *ref_rgb = NULL;
    int ref_w = 0, ref_h = 0;
    rt_image_stats es;
    RtFrame frame;
    char (*paths)[4096] = malloc(MAX_OUTPUTS * sizeof *paths);
    rt_status st = paths ? check_outputs(&r, &plan) : rt_fail(RT_ERR_RUNTIME, "render: out of memory");
    /* the reference first: a bad one fails before the render, not after */
    if (st == RT_OK && r.reference)
        st = rt_cli_read_rgb8(r.reference, &ref_rgb, &ref_w, &ref_h);
    int32_t animation = 0;
    double total_ms = 0.0;
    for (uint32_t k = 0; k < plan.count && st == RT_OK; ++k) {
        const uint32_t index = plan.first + k;
        const double t = frame_time(&o, &r, k);
        double ms[3] = {0, 0, 0}; /* load (later frames: posing), accel (later: scene tree), render data */
        const char *method = "build";
        double refit_sah = NAN; /* the refit tree's SAH, also where the rule then rebuilt */
        int moved = 1;          /* an instance moved since the last frame (the first: all new) */
        int deformed = 0;       /* 1: deformed meshes' trees refit, 2: the accel built again for them */
        double mesh_us = 0.0;
        if (k == 0) {
            /* exactly what `render --time t` loads and builds, so frame 0 is that render */
            rt_cli_opts lo = o;
            lo.time = t;
            lo.time_set = plan.posed;
            st = rt_cli_load_accel(&lo, scene_path, &scene, &accel, &rdata, ms);
            if (st == RT_OK)
                animation = rt_cli_animation(&o, scene);
        } else {
            /* the first frame's warnings stand for the sequence's */
            rt_set_quiet(1);
            double t0 = rt_cli_now_us();
            st = rt_anim_pose(scene, animation, t);
            double t1 = rt_cli_now_us();
            rt_scene_update up = {0};
            if (st == RT_OK)
                st = rt_accel_update_scene(accel, scene, &o.accel, &up);
            ms[0] = (t1 - t0) * 1e-3;
            ms[1] = (rt_cli_now_us() - t1) * 1e-3;
            method = !up.moved && !up.deformed ? "none" : up.rebuilt || up.meshes_rebuilt ? "rebuild" : "refit";
            refit_sah = up.refit_sah;
            moved = up.moved > 0;
            deformed = up.meshes_rebuilt ? 2 : up.deformed ? 1 : 0;
            mesh_us = up.mesh_us;
            if (st == RT_OK && deformed) {
                uint64_t vbytes;
                rt_render_data_update_deformed(rdata, scene, &vbytes);
            }
        }
        double t2 = rt_cli_now_us();
        r.frame.frame = index; /* keys the random numbers, as --frame K alone does */
        if (st == RT_OK)
            st = rt_cli_frame_make(&r.frame, scene_path, scene, &frame, &info);
        if (st == RT_OK)
            st = rt_cli_frame_nee(&r.frame, scene, rdata, &frame);
        rt_set_quiet(o.quiet);
        double t3 = rt_cli_now_us();
        uint64_t upload = 0;
        rt_cpu_images_free(&img);
        if (st == RT_OK)
            st = render_frame(&o, &r, &be, scene, accel, rdata, &frame, moved, deformed, &img, &upload);
        if (st != RT_OK)
            break;
        total_ms += img.total_ms;
        rt_json_free(&cfg);
        rt_json_free(&run);
        rt_json_free(&tim);
        config_json(&cfg, scene_path, &o, &r, &frame, &info,
                    (unsigned)(r.gl && !r.tile_set ? GL_DEFAULT_TILE : r.tile), plan.posed, t, animation, index);
        rt_json_printf(&run, "{");
        rt_json_run_record(&run, "render", o.threads, &cfg);
        rt_json_printf(&run, "}");
        timings_json(&tim, ms[0], ms[1], ms[2] + (t3 - t2) * 1e-3, &img);
        if (k == 0 && r.frames_set) { /* a sequence's --stats: the first frame's record on top */
            config_json(&cfg0, scene_path, &o, &r, &frame, &info,
                        (unsigned)(r.gl && !r.tile_set ? GL_DEFAULT_TILE : r.tile), plan.posed, t, animation, index);
            timings_json(&tim0, ms[0], ms[1], ms[2] + (t3 - t2) * 1e-3, &img);
        }
        char seed[24];
        snprintf(seed, sizeof seed, "%lu", r.frame.seed);
        if (r.reference)
            st = reference_error(r.reference, ref_rgb, ref_w, ref_h, &img, &err, &es);
        frame_paths(&r, index, paths);
        if (st != RT_OK)
            ;
        else if (cfg.oom || run.oom || tim.oom || err.oom)
            st = rt_fail(RT_ERR_RUNTIME, "render: out of memory for the run record");
        else
            st = write_outputs(&r, paths, &img, cfg.buf, seed, run.buf, tim.buf);
        if (r.frames_set) {
            rt_json_printf(&seq, "%s{\"frame\": %u, \"time\": %.17g, \"scene_tree\": {\"us\": %.1f, \"method\": \"%s\", "
                                 "\"sah\": %.17g, \"nodes\": %u", k ? ", " : "", index, t,
                           k ? ms[1] * 1e3 : accel->scene_build_us, method, accel->scene_stats.sah,
                           accel->header.scene_node_count);
            if (isfinite(refit_sah))
                rt_json_printf(&seq, ", \"refit_sah\": %.17g", refit_sah);
            rt_json_printf(&seq, "}, \"pose_us\": %.1f, \"mesh_update_us\": %.1f, \"upload_bytes\": %llu, \"timings\": %s",
                           ms[0] * 1e3 * (k > 0), mesh_us, (unsigned long long)upload, tim.buf);
            if (img.aov) {
                rt_json_printf(&seq, ", ");
                traced_json(&seq, &img);
            }
            rt_json_printf(&seq, "}");
        }
        if (st == RT_OK && !o.quiet && r.frames_set)
            fprintf(stderr, "render: frame %u (time %.9g): %ux%u, %u spp, %u bounces, scale %u%s: %.1f ms -> %s%s\n",
                    index, t, frame.width, frame.height, frame.spp, frame.bounces, frame.scale,
                    (frame.flags & RT_FRAME_NEE) ? ", nee" : "", img.total_ms, r.num_outputs ? paths[0] : "(no image)",
                    r.num_outputs > 1 ? ", ..." : "");
    }
    if (st == RT_OK && r.stats) {
        rt_json_printf(&stats, "{\"configuration\": %s, \"seed\": %lu, \"timings\": %s, "
                               "\"instances\": %u, \"triangles\": %llu, \"outputs\": [",
                       r.frames_set ? cfg0.buf : cfg.buf, r.frame.seed, r.frames_set ? tim0.buf : tim.buf,
                       scene->num_instances,
                       (unsigned long long)rt_scene_instanced_tris(scene));
        for (int i = 0; i < r.num_outputs; ++i) {
            rt_json_printf(&stats, i ? ", " : "");
            rt_json_string(&stats, r.outputs[i]);
        }
        rt_json_printf(&stats, "], ");
        if (r.reference)
            rt_json_printf(&stats, "\"error\": %s, ", err.buf);
        if (img.aov && !r.frames_set) {
            traced_json(&stats, &img);
            rt_json_printf(&stats, ", ");
        }
        if (r.frames_set)
            rt_json_printf(&stats, "\"frames\": [%s], ", seq.buf ? seq.buf : "");
        rt_json_run_record(&stats, "render", o.threads, r.frames_set ? &cfg0 : &cfg);
        rt_json_printf(&stats, "}\n");
        st = stats.oom || seq.oom || cfg0.oom || tim0.oom ? rt_fail(RT_ERR_RUNTIME, "render: out of memory for --stats")
                                  : rt_write_file_atomic(r.stats, stats.buf, stats.len);
    }
    char esum[160] = "";
    if (st == RT_OK && r.reference)
        snprintf(esum, sizeof esum, "; vs reference: psnr %.2f dB, max %.2f %%, rmse %.3f %%, over 20%% %.3f %% of pixels",
                 es.psnr, es.max, es.rmse, es.over_20);
    if (st == RT_OK && !o.quiet && r.frames_set)
        fprintf(stderr, "render: %u frame%s, %.1f ms rendering\n", plan.count, plan.count > 1 ? "s" : "", total_ms);
    else if (st == RT_OK && !o.quiet && be.cpu)
        fprintf(stderr, "render: %ux%u, %u spp, %u bounces, scale %u%s: %.1f ms (%u threads)%s\n",
                frame.width, frame.height, frame.spp, frame.bounces, frame.scale,
                (frame.flags & RT_FRAME_NEE) ? ", nee" : "", img.total_ms, rt_cpu_threads(be.cpu), esum);
    else if (st == RT_OK && !o.quiet && r.reference)
        fprintf(stderr, "render: %s%s\n", r.reference, esum);
    rt_json_free(&cfg);
    rt_json_free(&run);
    rt_json_free(&tim);
    rt_json_free(&stats);
    rt_json_free(&err);
    rt_json_free(&seq);
    rt_json_free(&cfg0);
    rt_json_free(&tim0);
    free(ref_rgb);
    free(paths);
    rt_cpu_images_free(&img);
    backend_release(&be);
    rt_render_data_release(rdata);
    rt_accel_release(accel);
    rt_scene_release(scene);
    return st == RT_OK ? RT_EXIT_OK : rt_cli_fail(st);
}
