/* rt_render_cli.h - what `render`, `pixel` and `diff` share: the frame options (so pixel re-runs
 * exactly what render ran), the 8-bit sRGB view of a linear image (the tone map of
 * core/kernels/compose.h, so a PNG written by `render` and an EXR tone-mapped by `diff` are the
 * same bytes) and reading either kind of file as 8-bit RGB. */
#ifndef RT_RENDER_CLI_H
#define RT_RENDER_CLI_H
#include <stddef.h>
#include <stdint.h>
#include "core/rt_error.h"
#include "core/kernels/render_layout.h"
#include <stdio.h>
#include "rt_cli.h"
#include "core/rt_metrics.h"

int rt_cmd_render(int argc, char **argv);
int rt_cmd_diff(int argc, char **argv);
void rt_help_render(FILE *out);
void rt_help_diff(FILE *out);

/* n linear RGB(A) pixels (stride 'stride' floats, the first three used) to n * 3 sRGB bytes. */
void rt_cli_tonemap_rgb8(const float *linear, size_t n, size_t stride, uint8_t *rgb);

/* The options that set the frame, with render's defaults (rt_cli_frame_args_init). */
typedef struct rt_cli_frame_args {
    int width, height;
    unsigned long spp, bounces, scale, seed;
    unsigned long frame; /* --frame K: keys the random numbers (rt_rng_frame_key) */
    int frame_set;
    uint32_t upsample;
    int upsample_set;
    int nee;        /* --nee: next-event estimation where the scene has emitters */
    int env_set;
    float env[3];
    rt_cli_camera_args camera;
} rt_cli_frame_args;
/* What rt_cli_frame_make chose: the camera and whether the environment was defaulted. */
typedef struct rt_cli_frame_info {
    rt_cli_camera camera;
    int env_defaulted; /* no --env and no emitter: RT_CLI_UNLIT_ENV */
} rt_cli_frame_info;
/* The environment of a scene without emissive materials when no --env is given: white, so the
 * scene shows lit by a uniform sky instead of rendering black. */
#define RT_CLI_UNLIT_ENV 1.0f
enum {
    RT_OPT_SIZE = RT_OPT_FIRST_LOCAL,
    RT_OPT_SPP,
    RT_OPT_BOUNCES,
    RT_OPT_SCALE,
    RT_OPT_UPSAMPLE,
    RT_OPT_SEED,
    RT_OPT_ENV,
    RT_OPT_NEE,
    RT_OPT_FRAME,
    RT_OPT_FIRST_FRAME_LOCAL /* render and pixel number their own options from here */
};
#define RT_CLI_FRAME_OPTIONS                                                                    \
    {"size", required_argument, 0, RT_OPT_SIZE}, {"spp", required_argument, 0, RT_OPT_SPP},    \
        {"bounces", required_argument, 0, RT_OPT_BOUNCES},                                     \
        {"indirect-scale", required_argument, 0, RT_OPT_SCALE},                                \
        {"upsample", required_argument, 0, RT_OPT_UPSAMPLE},                                   \
        {"seed", required_argument, 0, RT_OPT_SEED}, {"env", required_argument, 0, RT_OPT_ENV},   \
        RT_CLI_CAMERA_OPTIONS, \
        {"nee", no_argument, 0, RT_OPT_NEE}, {"frame", required_argument, 0, RT_OPT_FRAME}
void rt_cli_frame_args_init(rt_cli_frame_args *a);
/* rt_cli_next_option that also applies the frame options to a. */
int rt_cli_next_frame_option(rt_cli_opts *o, rt_cli_frame_args *a, int argc, char **argv,
                             const char *shortopts, const struct option *longopts);
/* After the options, before loading: combinations without effect (--upsample at indirect scale
 * 1) or contradictory (rt_cli_camera_check): 0 or a usage error's exit code. */
int rt_cli_frame_check(const char *cmd, const rt_cli_frame_args *a);
/* After the options: 0 with *path set to the one SCENE operand, or a usage error's exit code. */
int rt_cli_frame_scene_arg(const rt_cli_opts *o, int argc, char **argv, const char **path);
/* The frame of a for the scene at path: the camera resolved (rt_cli_camera_resolve) and, for a
 * scene without emitters and no --env, the environment RT_CLI_UNLIT_ENV with one warning. */
rt_status rt_cli_frame_make(const rt_cli_frame_args *a, const char *path, const rt_scene *scene,
                            RtFrame *frame, rt_cli_frame_info *info);
/* "env": [...], "env_defaulted": 0|1, "camera": {...} (members, leading comma included). */
struct rt_json;
void rt_cli_frame_info_json(struct rt_json *j, const RtFrame *f, const rt_cli_frame_info *info);
struct rt_render_data;
/* --nee: the scene's emitters into rd and RT_FRAME_NEE on the frame (nothing for a scene
 * without emitters, or without --nee). */
rt_status rt_cli_frame_nee(const rt_cli_frame_args *a, const rt_scene *scene, struct rt_render_data *rd,
                           RtFrame *frame);
extern const char *const rt_cli_upsample_names[4]; /* by RT_UPSAMPLE_* */

/* diff --json's statistics keys (width, height, mean .. over_20, differing_pixels, worst), with
 * no braces around them: `diff --json` and `render --reference` write the same object. */
void rt_cli_error_json(rt_json *j, int w, int h, const rt_image_stats *s, const rt_worst_pixel *worst,
                       uint32_t nworst, uint64_t differing);

/* 1 if the path ends in .exr (any case). */
int rt_cli_is_exr(const char *path);

/* An image file as 8-bit RGB: EXR (R, G, B by name, tone-mapped) or anything OpenImageIO reads
 * (grey replicated, channels past the third ignored). *rgb is malloc'ed. */
rt_status rt_cli_read_rgb8(const char *path, uint8_t **rgb, int *width, int *height);

#endif
