/* fuzz_rays.c - libFuzzer target: the ray-file reader of `ropetrace rays`.
 *
 * The reader (load_rays in apps/cmd_rays.c) is static, so it is fuzzed through the subcommand's
 * own entry rt_cmd_rays on builtin:cornell: the input is the ray file, the answer goes to a
 * temporary hits file. The exit code must be 0 (then the hits file has 20 bytes a ray) or 2.
 * A separate rt_read_rays(path, ...) in apps/ would make this target cheaper (no scene load per
 * input); see the report. */
#include "apps/rt_cli.h"
#include <getopt.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static char in[64], out[64];
    if (!in[0]) {
        snprintf(in, sizeof in, "/tmp/fuzz_rays_%d.bin", (int)getpid());
        snprintf(out, sizeof out, "/tmp/fuzz_rays_%d.hits", (int)getpid());
        rt_set_quiet(1);
    }
    if (size > 32 * 4096) /* keep an input cheap: the reader is the target, not the tracer */
        return 0;
    FILE *f = fopen(in, "wb");
    if (!f)
        return 0;
    fwrite(data, 1, size, f);
    fclose(f);
    unlink(out);
    char *argv[] = {"rays", "builtin:cornell", "--rays", in, "--hits", out, "--threads", "1", "--quiet", NULL};
    optind = 0; /* glibc: full re-initialisation of getopt for every call */
    int rc = rt_cmd_rays(9, argv);
    struct stat st;
    if (rc == 0) {
        if (stat(out, &st) != 0 || (size_t)st.st_size != size / 32 * 20 || size % 32)
            abort(); /* accepted: one 20-byte hit per 32-byte ray */
    } else if (rc != 2) {
        abort(); /* bad input is exit 2, never 1 (and never a crash) */
    } else if (stat(out, &st) == 0) {
        abort(); /* refused input must leave no hits file */
    }
    return 0;
}
