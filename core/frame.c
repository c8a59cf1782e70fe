/* frame.c - RtFrame from the camera and the options (rt_frame.h). */
#include "rt_frame.h"
#include "kernels/rng.h"
#include <math.h>
#include <string.h>

rt_frame_options rt_frame_options_default(void)
{
    rt_frame_options o;
    memset(&o, 0, sizeof o);
    o.width = RT_FRAME_DEFAULT_WIDTH;
    o.height = RT_FRAME_DEFAULT_HEIGHT;
    o.spp = RT_FRAME_DEFAULT_SPP;
    o.bounces = RT_FRAME_DEFAULT_BOUNCES;
    o.scale = RT_FRAME_DEFAULT_SCALE;
    o.upsample = RT_FRAME_DEFAULT_UPSAMPLE;
    o.seed = RT_FRAME_DEFAULT_SEED;
    o.sigma_spatial = RT_FRAME_DEFAULT_SIGMA_SPATIAL;
    o.sigma_depth = RT_FRAME_DEFAULT_SIGMA_DEPTH;
    o.sigma_normal = RT_FRAME_DEFAULT_SIGMA_NORMAL;
    o.radius = RT_FRAME_DEFAULT_RADIUS;
    o.env_set = 0;
    return o;
}

static void rt_cross_d(const double a[3], const double b[3], double r[3])
{
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}

static double rt_normalize_d(double v[3])
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (l > 0.0)
        for (int k = 0; k < 3; ++k)
            v[k] /= l;
    return l;
}

rt_status rt_frame_make(const rt_scene *scene, const rt_frame_options *opt, RtFrame *out)
{
    const char *src = scene && scene->source ? scene->source : "frame";
    if (!scene || !opt || !out)
        return rt_fail(RT_ERR_INPUT, "%s: rt_frame_make needs a scene, options and an output", src);
    if (opt->width == 0 || opt->height == 0 || opt->width > RT_FRAME_MAX_SIZE || opt->height > RT_FRAME_MAX_SIZE)
        return rt_fail(RT_ERR_INPUT, "%s: image size %ux%u must be 1..%u per side", src, opt->width,
                       opt->height, RT_FRAME_MAX_SIZE);
    if (opt->spp == 0)
        return rt_fail(RT_ERR_INPUT, "%s: spp must be at least 1", src);
    if (opt->bounces > RT_FRAME_MAX_BOUNCES)
        return rt_fail(RT_ERR_INPUT, "%s: bounces %u over the limit %u", src, opt->bounces, RT_FRAME_MAX_BOUNCES);
    if (opt->scale != 1 && opt->scale != 2 && opt->scale != 4)
        return rt_fail(RT_ERR_INPUT, "%s: indirect scale %u must be 1, 2 or 4", src, opt->scale);
    if (opt->upsample > RT_UPSAMPLE_RETRACE)
        return rt_fail(RT_ERR_INPUT, "%s: unknown upsampling mode %u", src, opt->upsample);
    if (!(opt->sigma_spatial > 0.0f) || !(opt->sigma_depth > 0.0f) || !(opt->sigma_normal >= 0.0f) ||
        !isfinite(opt->sigma_spatial) || !isfinite(opt->sigma_depth) || !(opt->sigma_normal <= 1024.0f))
        return rt_fail(RT_ERR_INPUT, "%s: joint-bilateral sigmas must be finite, spatial and depth > 0, "
                       "normal in [0, 1024]", src);
    if (opt->radius > 64)
        return rt_fail(RT_ERR_INPUT, "%s: upsampling radius %u over the limit 64", src, opt->radius);
    const float *env = opt->env_set ? opt->env : scene->env;
    for (int k = 0; k < 3; ++k)
        if (!(env[k] >= 0.0f) || !isfinite(env[k]))
            return rt_fail(RT_ERR_INPUT, "%s: environment radiance must be finite and >= 0", src);

    const rt_camera *cam = opt->camera ? opt->camera : &scene->camera;
    rt_camera fit;
    if (cam->framed && cam->yfov > 0.0 && cam->yfov < 3.14159265358979323846) {
        rt_scene_fit_camera(scene, cam->yfov, (double)opt->width / (double)opt->height, &fit);
        cam = &fit;
    }
    double fwd[3] = {cam->forward[0], cam->forward[1], cam->forward[2]};
    double up[3] = {cam->up[0], cam->up[1], cam->up[2]};
    double right[3], up2[3];
    if (!(rt_normalize_d(fwd) > 0.0))
        return rt_fail(RT_ERR_INPUT, "%s: camera forward vector is zero", src);
    rt_cross_d(fwd, up, right);
    if (!(rt_normalize_d(right) > 1e-12))
        return rt_fail(RT_ERR_INPUT, "%s: camera up is parallel to forward", src);
    rt_cross_d(right, fwd, up2);
    rt_normalize_d(up2);
    double yfov = cam->yfov;
    if (!(yfov > 0.0 && yfov < 3.14159265358979323846))
        return rt_fail(RT_ERR_INPUT, "%s: camera vertical field of view %g rad out of (0, pi)", src, yfov);
    double aspect = cam->aspect > 0.0 ? cam->aspect : (double)opt->width / (double)opt->height;
    double ty = tan(0.5 * yfov), tx = ty * aspect;

    memset(out, 0, sizeof *out);
    for (int k = 0; k < 3; ++k) {
        out->cam_pos[k] = (float)cam->position[k];
        out->cam_fwd[k] = (float)fwd[k];
        out->cam_right[k] = (float)(right[k] * tx);
        out->cam_up[k] = (float)(up2[k] * ty);
        out->env[k] = env[k];
        if (!isfinite(out->cam_pos[k]))
            return rt_fail(RT_ERR_INPUT, "%s: camera position is not finite", src);
    }
    out->width = opt->width;
    out->height = opt->height;
    out->scale = opt->scale;
    out->lo_width = (opt->width + opt->scale - 1) / opt->scale;
    out->lo_height = (opt->height + opt->scale - 1) / opt->scale;
    out->seed = rt_rng_frame_key(opt->seed, opt->frame);
    out->spp = opt->spp;
    out->bounces = opt->bounces;
    out->flags = 0;
    out->sigma_spatial = opt->sigma_spatial;
    out->sigma_depth = opt->sigma_depth;
    out->sigma_normal = opt->sigma_normal;
    /* nothing is upsampled at scale 1; the mode would still change the demodulation factor
     * (demod.h), so scale 1 renders the same bits with any mode */
    out->upsample = opt->scale == 1 ? RT_UPSAMPLE_JOINT_BILATERAL : opt->upsample;
    out->radius = opt->radius;
    out->tile_x0 = 0;
    out->tile_y0 = 0;
    out->aov_vertex_base = out->width * out->height;
    return RT_OK;
}
