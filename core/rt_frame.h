/* rt_frame.h - the per-frame constants of the render passes (RtFrame, render_layout.h) from a
 * scene's camera and the render options.
 *
 * Options follow sokol's convention: start from rt_frame_options_default() (or the RT_FRAME_*
 * defaults below), change what you need, and rt_frame_make validates and fills the RtFrame. */
#ifndef RT_FRAME_H
#define RT_FRAME_H
#include <stdint.h>
#include "rt_error.h"
#include "rt_scene.h"
#include "kernels/render_layout.h"

#define RT_FRAME_DEFAULT_WIDTH 640u
#define RT_FRAME_DEFAULT_HEIGHT 360u
#define RT_FRAME_DEFAULT_SPP 1u
#define RT_FRAME_DEFAULT_BOUNCES 2u
#define RT_FRAME_DEFAULT_SCALE 1u
/* retrace: at equal paths it is closer to the converged image than joint-bilateral on every
 * shared scene (experiments/results/goal11_cpu_2026-12-18_s5.md); at scale 1 the frame carries
 * joint-bilateral whatever the options say (rt_frame_make) */
#define RT_FRAME_DEFAULT_UPSAMPLE RT_UPSAMPLE_RETRACE
#define RT_FRAME_DEFAULT_SEED 0u
/* joint bilateral (upsample.h): f(d) = exp(-(2d/s)^2) with s = 4 full-res pixels gives the
 * neighbours of an odd pixel at scale 2 (d = 1) weight 0.78 and the next ones (d = 3) 0.11;
 * radius 3 takes both. sigma_depth 0.1: a 10 % depth step weighs e^-1. sigma_normal 8:
 * cos^8, a 30 degree crease weighs 0.32. */
#define RT_FRAME_DEFAULT_SIGMA_SPATIAL 4.0f
#define RT_FRAME_DEFAULT_SIGMA_DEPTH 0.1f
#define RT_FRAME_DEFAULT_SIGMA_NORMAL 8.0f
#define RT_FRAME_DEFAULT_RADIUS 3u
#define RT_FRAME_MAX_BOUNCES 64u
#define RT_FRAME_MAX_SIZE 16384u

typedef struct rt_frame_options {
    uint32_t width, height;
    uint32_t spp;        /* >= 1 */
    uint32_t bounces;    /* 0 .. RT_FRAME_MAX_BOUNCES: surface interactions after the primary hit */
    uint32_t scale;      /* 1, 2 or 4 */
    uint32_t upsample;   /* RT_UPSAMPLE_* */
    uint32_t seed;
    uint32_t frame;      /* frame index: keys the random numbers with seed (rt_rng_frame_key) */
    float sigma_spatial; /* > 0, full-res pixels */
    float sigma_depth;   /* > 0, relative */
    float sigma_normal;  /* >= 0, rounded to an integer exponent */
    uint32_t radius;     /* full-res pixels, <= 64 */
    int env_set;         /* 1: env below overrides the scene's environment */
    float env[3];
    const rt_camera *camera; /* NULL: the scene's */
} rt_frame_options;

rt_frame_options rt_frame_options_default(void);

/* Fill *out from the camera (opt->camera, else rt_scene.camera; aspect 0 takes width / height;
 * a framed camera is refit to width / height by rt_scene_fit_camera, keeping its yfov) and the
 * options. RT_ERR_INPUT with a one-line message for an invalid option. lo_width =
 * ceil(width / scale), lo_height = ceil(height / scale). The camera basis is computed in double
 * and rounded once: right = normalize(forward x up) * tan(yfov / 2) * aspect, up' =
 * normalize(right x forward) * tan(yfov / 2). */
rt_status rt_frame_make(const rt_scene *scene, const rt_frame_options *opt, RtFrame *out);

#endif
