/* camera.h - the primary ray of a pixel (render_layout.h, RtFrame).
 *
 * One ray through the pixel centre, no jitter: the G-buffer is a deterministic ray cast (the
 * paper's deferred pass) and every later pass continues exactly that sample. With x, y the
 * pixel's column and row (row 0 at the top):
 *   sx = (2x + 1) / width - 1,  sy = 1 - (2y + 1) / height
 *   dir = cam_fwd + cam_right * sx + cam_up * sy   (not normalised: t is view-space depth) */
#ifndef RT_KERNELS_CAMERA_H
#define RT_KERNELS_CAMERA_H
#include "render_layout.h"
#include "numeric.h"
#include "traverse.h"

RT_FN RtRay rt_camera_ray(RtFrame f, uint x, uint y)
{
    RT_PRECISE float sx = rt_div(rt_uint_to_float(2u * x + 1u), rt_uint_to_float(f.width)) - 1.0f;
    RT_PRECISE float sy = 1.0f - rt_div(rt_uint_to_float(2u * y + 1u), rt_uint_to_float(f.height));
    RT_PRECISE vec3 fwd = make_vec3(f.cam_fwd[0], f.cam_fwd[1], f.cam_fwd[2]);
    RT_PRECISE vec3 right = make_vec3(f.cam_right[0], f.cam_right[1], f.cam_right[2]);
    RT_PRECISE vec3 up = make_vec3(f.cam_up[0], f.cam_up[1], f.cam_up[2]);
    RT_PRECISE vec3 dir = v3_add(v3_add(fwd, v3_scale(right, sx)), v3_scale(up, sy));
    return rt_make_ray(make_vec3(f.cam_pos[0], f.cam_pos[1], f.cam_pos[2]), dir, 0.0f, rt_inf());
}

#endif
