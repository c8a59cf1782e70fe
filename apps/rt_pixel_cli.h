/* rt_pixel_cli.h - `ropetrace pixel`: one pixel of `ropetrace render`, re-run with every step
 * printed (cmd_pixel.c). */
#ifndef RT_PIXEL_CLI_H
#define RT_PIXEL_CLI_H
#include <stdio.h>
#include "rt_cli.h"
#include "core/rt_accel.h"
#include "core/rt_render_data.h"
#include "backend_cpu/rt_cpu.h"

int rt_cmd_pixel(int argc, char **argv);
void rt_help_pixel(FILE *out);
/* `ropetrace compare` (cmd_compare.c) */
int rt_cmd_compare(int argc, char **argv);
void rt_help_compare(FILE *out);

#ifdef RT_HAVE_EXR
/* --from F or --from=F on the command line: F, "" when F is missing, or NULL (pixel_from.c). */
const char *rt_pixel_from_path(int argc, char **argv);
/* argv with --from F replaced by the options recorded in F's header, --compare F (unless given,
 * or --backend both) and the recorded scene; free it with rt_pixel_from_free. */
rt_status rt_pixel_from_exr(const char *path, int argc, char **argv, int *out_argc, char ***out_argv);
void rt_pixel_from_free(char **argv);
#endif

#ifdef RT_HAVE_GL
/* `pixel --backend both` on npix pixels of one frame (what `compare` runs): the GL step-log
 * variant renders the frame once for each pixel's primary ray and each bounce ray of path
 * 'sample' (one context, one compile), and each pixel's report goes to stdout. gl_images gets
 * the variant's pass images (the caller frees them). Returns 1 if any pixel differs; *st says
 * whether it could run. */
int rt_pixel_both(const rt_cli_opts *o, const rt_accel *accel, const rt_render_data *rd, const RtFrame *f,
                  const uint32_t (*px)[2], unsigned npix, unsigned sample, rt_cpu_images *gl_images,
                  rt_status *st);
#endif

#endif
