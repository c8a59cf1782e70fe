/* rt_pixel_cli.h - `ropetrace pixel`: one pixel of `ropetrace render`, re-run with every step
 * printed (cmd_pixel.c). */
#ifndef RT_PIXEL_CLI_H
#define RT_PIXEL_CLI_H
#include <stdio.h>

int rt_cmd_pixel(int argc, char **argv);
void rt_help_pixel(FILE *out);

#endif
