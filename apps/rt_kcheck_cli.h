/* rt_kcheck_cli.h - `ropetrace kernel-check` (cmd_kernel_check.c). */
#ifndef RT_KCHECK_CLI_H
#define RT_KCHECK_CLI_H
#include <stdio.h>

int rt_cmd_kernel_check(int argc, char **argv);
void rt_help_kernel_check(FILE *out);

#endif
