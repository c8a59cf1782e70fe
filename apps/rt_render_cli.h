/* rt_render_cli.h - what `render` and `diff` share: the 8-bit sRGB view of a linear image (the
 * tone map of core/kernels/compose.h, so a PNG written by `render` and an EXR tone-mapped by
 * `diff` are the same bytes) and reading either kind of file as 8-bit RGB. */
#ifndef RT_RENDER_CLI_H
#define RT_RENDER_CLI_H
#include <stddef.h>
#include <stdint.h>
#include "core/rt_error.h"
#include "core/kernels/render_layout.h"
#include <stdio.h>

int rt_cmd_render(int argc, char **argv);
int rt_cmd_diff(int argc, char **argv);
void rt_help_render(FILE *out);
void rt_help_diff(FILE *out);

/* n linear RGB(A) pixels (stride 'stride' floats, the first three used) to n * 3 sRGB bytes. */
void rt_cli_tonemap_rgb8(const float *linear, size_t n, size_t stride, uint8_t *rgb);

/* 1 if the path ends in .exr (any case). */
int rt_cli_is_exr(const char *path);

/* An image file as 8-bit RGB: EXR (R, G, B by name, tone-mapped) or anything OpenImageIO reads
 * (grey replicated, channels past the third ignored). *rgb is malloc'ed. */
rt_status rt_cli_read_rgb8(const char *path, uint8_t **rgb, int *width, int *height);

#endif
