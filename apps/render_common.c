/* render_common.c - see rt_render_cli.h. */
#include "rt_render_cli.h"
#include "core/kernels/compose.h"
#ifdef RT_HAVE_EXR
#include "io/rt_exr.h"
#endif
#ifdef RT_HAVE_OIIO
#include "io/rt_image_read.h"
#endif
#include "core/rt_frame.h"
#include "core/rt_render_data.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

void rt_cli_tonemap_rgb8(const float *linear, size_t n, size_t stride, uint8_t *rgb)
{
    for (size_t i = 0; i < n; ++i) {
        const float *p = linear + i * stride;
        uvec4 q = rt_tonemap_pixel(make_vec4(p[0], p[1], p[2], 1.0f));
        rgb[3 * i + 0] = (uint8_t)q.x;
        rgb[3 * i + 1] = (uint8_t)q.y;
        rgb[3 * i + 2] = (uint8_t)q.z;
    }
}

int rt_cli_is_exr(const char *path)
{
    size_t n = strlen(path);
    return n >= 4 && strcasecmp(path + n - 4, ".exr") == 0;
}

rt_status rt_cli_read_rgb8(const char *path, uint8_t **rgb, int *width, int *height)
{
    *rgb = NULL;
    if (rt_cli_is_exr(path)) {
#ifdef RT_HAVE_EXR
        float *lin = NULL;
        uint32_t w, h;
        rt_status st = rt_exr_read_rgb(path, &lin, &w, &h);
        if (st != RT_OK)
            return st;
        uint8_t *out = malloc((size_t)w * h * 3);
        if (!out) {
            free(lin);
            return rt_fail(RT_ERR_RUNTIME, "%s: out of memory for %ux%u pixels", path, w, h);
        }
        rt_cli_tonemap_rgb8(lin, (size_t)w * h, 3, out);
        free(lin);
        *rgb = out;
        *width = (int)w;
        *height = (int)h;
        return RT_OK;
#else
        return rt_fail(RT_ERR_INPUT, "%s: this build has no OpenEXR support (RT_WITH_EXR=OFF)", path);
#endif
    }
#ifdef RT_HAVE_OIIO
    uint8_t *px = NULL;
    int w, h, c;
    rt_status st = rt_image_read_u8(path, &px, &w, &h, &c);
    if (st != RT_OK)
        return st;
    uint8_t *out = c == 3 ? px : malloc((size_t)w * (size_t)h * 3);
    if (!out) {
        free(px);
        return rt_fail(RT_ERR_RUNTIME, "%s: out of memory for %dx%d pixels", path, w, h);
    }
    if (c != 3) {
        /* grey (and grey + alpha) replicated, alpha and extra channels ignored */
        for (size_t i = 0; i < (size_t)w * (size_t)h; ++i)
            for (int k = 0; k < 3; ++k)
                out[3 * i + (size_t)k] = px[i * (size_t)c + (size_t)(c >= 3 ? k : 0)];
        free(px);
    }
    *rgb = out;
    *width = w;
    *height = h;
    return RT_OK;
#else
    return rt_fail(RT_ERR_INPUT, "%s: this build reads only EXR (built without OpenImageIO)", path);
#endif
}

const char *const rt_cli_upsample_names[4] = {"nearest", "bilinear", "joint-bilateral", "retrace"};

static int parse_env(const char *cmd, const char *s, float env[3])
{
    const char *p = s;
    for (int k = 0; k < 3; ++k) {
        char *end;
        double v = strtod(p, &end);
        if (end == p || !isfinite(v) || v < 0.0 || v > 1e6 || (k < 2 && *end != ','))
            return rt_cli_usage(cmd, "--env: '%s' is not R,G,B (three numbers >= 0)", s);
        env[k] = (float)v;
        p = end + (k < 2);
    }
    if (*p)
        return rt_cli_usage(cmd, "--env: '%s' is not R,G,B (three numbers >= 0)", s);
    return 0;
}

static int parse_upsample(const char *cmd, const char *s, uint32_t *mode)
{
    for (uint32_t i = 0; i < 4; ++i)
        if (strcmp(s, rt_cli_upsample_names[i]) == 0) {
            *mode = i;
            return 0;
        }
    return rt_cli_usage(cmd, "--upsample: '%s' is not nearest, bilinear, joint-bilateral or retrace", s);
}

void rt_cli_frame_args_init(rt_cli_frame_args *a)
{
    memset(a, 0, sizeof *a);
    a->width = 640;
    a->height = 360;
    a->spp = 16;
    a->bounces = 2;
    a->scale = 2;
    a->upsample = RT_FRAME_DEFAULT_UPSAMPLE;
    rt_cli_camera_args_init(&a->camera);
}

/* A frame or camera option: 0 if not one, 1 if applied, -1 on a bad value (message printed). */
static int frame_option(const char *cmd, rt_cli_frame_args *a, int c, const char *arg)
{
    int bad = 0;
    switch (c) {
    case RT_OPT_SIZE: bad = rt_cli_parse_size(cmd, arg, &a->width, &a->height); break;
    case RT_OPT_SPP: bad = rt_cli_parse_uint(cmd, "--spp", arg, 1, 1u << 20, &a->spp); break;
    case RT_OPT_BOUNCES: bad = rt_cli_parse_uint(cmd, "--bounces", arg, 0, 64, &a->bounces); break;
    case RT_OPT_SCALE:
        bad = rt_cli_parse_uint(cmd, "--indirect-scale", arg, 1, 4, &a->scale);
        if (!bad && a->scale == 3)
            bad = rt_cli_usage(cmd, "--indirect-scale: '%s' is not 1, 2 or 4", arg);
        break;
    case RT_OPT_SEED: bad = rt_cli_parse_uint(cmd, "--seed", arg, 0, UINT32_MAX, &a->seed); break;
    case RT_OPT_ENV:
        bad = parse_env(cmd, arg, a->env);
        a->env_set = 1;
        break;
    case RT_OPT_UPSAMPLE:
        bad = parse_upsample(cmd, arg, &a->upsample);
        a->upsample_set = 1;
        break;
    case RT_OPT_NEE: a->nee = 1; break;
    case RT_OPT_FRAME:
        bad = rt_cli_parse_uint(cmd, "--frame", arg, 0, UINT32_MAX, &a->frame);
        a->frame_set = 1;
        break;
    default: return rt_cli_camera_option(cmd, &a->camera, c, arg);
    }
    return bad ? -1 : 1;
}

int rt_cli_next_frame_option(rt_cli_opts *o, rt_cli_frame_args *a, int argc, char **argv,
                             const char *shortopts, const struct option *longopts)
{
    for (;;) {
        int c = rt_cli_next_option(o, argc, argv, shortopts, longopts);
        int r = c == -1 || c == RT_OPT_BAD ? 0 : frame_option(o->cmd, a, c, optarg);
        if (r < 0)
            return RT_OPT_BAD;
        if (r == 0)
            return c;
    }
}

int rt_cli_frame_check(const char *cmd, const rt_cli_frame_args *a)
{
    if (a->upsample_set && a->scale == 1)
        return rt_cli_usage(cmd, "--upsample has no effect at --indirect-scale 1 (nothing is upsampled)");
    return rt_cli_camera_check(cmd, &a->camera);
}

int rt_cli_frame_scene_arg(const rt_cli_opts *o, int argc, char **argv, const char **path)
{
    if (argc - optind != 1)
        return rt_cli_usage(o->cmd, "needs exactly one SCENE, got %d", argc - optind);
    *path = argv[optind];
    return rt_cli_anim_check(o);
}

rt_status rt_cli_frame_make(const rt_cli_frame_args *a, const char *path, const rt_scene *scene,
                            RtFrame *frame, rt_cli_frame_info *info)
{
    memset(info, 0, sizeof *info);
    rt_status st = rt_cli_camera_resolve(&a->camera, path, scene, (uint32_t)a->width,
                                         (uint32_t)a->height, &info->camera);
    if (st != RT_OK)
        return st;
    rt_frame_options fo = rt_frame_options_default();
    fo.width = (uint32_t)a->width;
    fo.height = (uint32_t)a->height;
    fo.spp = (uint32_t)a->spp;
    fo.bounces = (uint32_t)a->bounces;
    fo.scale = (uint32_t)a->scale;
    fo.upsample = a->upsample;
    fo.seed = (uint32_t)a->seed;
    fo.frame = (uint32_t)a->frame;
    fo.env_set = a->env_set;
    memcpy(fo.env, a->env, sizeof fo.env);
    fo.camera = &info->camera.cam;
    int dark_env = !(scene->env[0] > 0.0f || scene->env[1] > 0.0f || scene->env[2] > 0.0f);
    if (!a->env_set && dark_env && !rt_scene_has_emission(scene)) {
        fo.env_set = 1;
        fo.env[0] = fo.env[1] = fo.env[2] = RT_CLI_UNLIT_ENV;
        info->env_defaulted = 1;
        rt_warn("%s: no emissive material and no --env: lit by a white environment (--env %g,%g,%g); "
                "give --env R,G,B to choose (--env 0,0,0: black)",
                path, RT_CLI_UNLIT_ENV, RT_CLI_UNLIT_ENV, RT_CLI_UNLIT_ENV);
    }
    return rt_frame_make(scene, &fo, frame);
}

void rt_cli_frame_info_json(rt_json *j, const RtFrame *f, const rt_cli_frame_info *info)
{
    rt_json_printf(j, ", \"env\": [%.9g, %.9g, %.9g], \"env_defaulted\": %d, \"camera\": ", f->env[0],
                   f->env[1], f->env[2], info->env_defaulted);
    rt_cli_camera_json(j, &info->camera);
}

rt_status rt_cli_frame_nee(const rt_cli_frame_args *a, const rt_scene *scene, rt_render_data *rd, RtFrame *frame)
{
    if (!a->nee)
        return RT_OK;
    rt_status st = rt_render_data_add_emitters(rd, scene);
    if (st == RT_OK)
        rt_frame_enable_nee(frame, rd);
    return st;
}

void rt_cli_error_json(rt_json *j, int w, int h, const rt_image_stats *s, const rt_worst_pixel *worst,
                       uint32_t nworst, uint64_t differing)
{
    rt_json_printf(j, "\"width\": %d, \"height\": %d, \"mean\": %.17g, \"std\": %.17g, "
                      "\"mean_plus_2std\": %.17g, \"min\": %.17g, \"max\": %.17g, "
                      "\"rmse\": %.17g, ",
                   w, h, s->mean, s->std, s->mean_plus_2std, s->min, s->max, s->rmse);
    if (isfinite(s->psnr))
        rt_json_printf(j, "\"psnr\": %.17g, ", s->psnr);
    else
        rt_json_printf(j, "\"psnr\": null, ");
    rt_json_printf(j, "\"over_1\": %.17g, \"over_5\": %.17g, \"over_20\": %.17g, ", s->over_1,
                   s->over_5, s->over_20);
    rt_json_printf(j, "\"differing_pixels\": %llu, \"worst\": [", (unsigned long long)differing);
    for (uint32_t i = 0; i < nworst; ++i) {
        const rt_worst_pixel *p = &worst[i];
        rt_json_printf(j,
                       "%s{\"x\": %u, \"y\": %u, \"max\": %.17g, \"delta\": [%d, %d, %d], "
                       "\"a\": [%u, %u, %u], \"b\": [%u, %u, %u]}",
                       i ? ", " : "", p->x, p->y, p->max * (100.0 / 255.0),
                       (int)p->b[0] - (int)p->a[0], (int)p->b[1] - (int)p->a[1],
                       (int)p->b[2] - (int)p->a[2], p->a[0], p->a[1], p->a[2], p->b[0], p->b[1],
                       p->b[2]);
    }
    rt_json_printf(j, "]");
}
