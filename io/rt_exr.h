/* rt_exr.h - OpenEXR output of a render and read-back of its colour (OpenEXR's C API, compiled
 * only with RT_WITH_EXR, which defines RT_HAVE_EXR).
 *
 * Channels written (float32 unless noted, ZIP compressed, scanlines):
 *   R G B                       linear radiance
 *   albedo.R albedo.G albedo.B  base colour of the primary hit (the environment's: 0)
 *   normal.X normal.Y normal.Z  world-space shading normal facing the camera ray (miss: 0)
 *   depth.Z                     the camera ray's t, view-space depth (miss: +inf)
 *   id.instance id.primitive    uint32 ids of the primary hit (miss: 0xFFFFFFFF)
 *   the caller's planes         uint32 (render --aov-stats: stats.*), names not among the above
 * plus string attributes given by the caller (configuration, seed, run record, pass timings).
 * The file is written under a temporary name in the same directory and renamed, so a reader never
 * sees a partial file and an earlier file of that name survives a crash. */
#ifndef RT_EXR_H
#define RT_EXR_H
#include <stdint.h>
#include "core/rt_error.h"
#include "core/kernels/render_layout.h"

typedef struct rt_exr_attr {
    const char *name;
    const char *value;
} rt_exr_attr;

/* An extra uint32 channel (render --aov-stats: stats.*), width x height values. */
typedef struct rt_exr_plane {
    const char *name;
    const uint32_t *data;
} rt_exr_plane;

typedef struct rt_exr_image {
    uint32_t width, height;
    const vec4 *color;           /* width x height, .w ignored */
    const RtGBufferTexel *gbuf;  /* width x height, or NULL: no AOV channels */
    const rt_exr_attr *attrs;
    uint32_t num_attrs;
    const rt_exr_plane *planes;  /* may be NULL */
    uint32_t num_planes;
} rt_exr_image;

rt_status rt_exr_write(const char *path, const rt_exr_image *img);

/* Read channels R, G, B (found by name; half or float) of the first part as float32 RGB
 * interleaved; *rgb is malloc'ed. A file without them is RT_ERR_INPUT. */
rt_status rt_exr_read_rgb(const char *path, float **rgb, uint32_t *width, uint32_t *height);

/* One string attribute of the first part, malloc'ed into *value (NULL if absent). */
rt_status rt_exr_read_attr(const char *path, const char *name, char **value);

#endif
