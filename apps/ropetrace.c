/* ropetrace.c - the CLI's entry point: dispatches to one subcommand per file (cmd_*.c). */
#include "rt_cli.h"
#include "io/rt_io.h"
#include "rt_render_cli.h"
#include "rt_kcheck_cli.h"
#include "rt_pixel_cli.h"
#include "backend_gl/rt_glsl_source.h"
#include <string.h>

static const rt_cmd g_cmds[] = {
    {"bvh", "build the per-mesh pool and the scene tree; print timings and tree figures",
     rt_cmd_bvh, rt_help_bvh},
    {"rays", "answer a file of ray queries (closest or any hit) on the CPU or with Embree",
     rt_cmd_rays, rt_help_rays},
    {"triangles", "write the scene's world-space triangles in (instance, primitive) order",
     rt_cmd_triangles, rt_help_triangles},
    {"depth", "ray-cast the scene's camera into a depth or nodes-visited PNG", rt_cmd_depth,
     rt_help_depth},
    {"render", "render the scene (CPU or GL backend) to EXR (radiance + AOVs) and/or PNG", rt_cmd_render, rt_help_render},
    {"pixel", "re-run one pixel of a render: its ray, traversal steps, paths and values",
     rt_cmd_pixel, rt_help_pixel},
    {"compare", "render on both backends and report the first divergence (validate a shader change)",
     rt_cmd_compare, rt_help_compare},
    {"diff", "compare two images: the paper's Table 3 statistics, RMSE and PSNR", rt_cmd_diff, rt_help_diff},
    {"kernel-check", "run every shared kernel on GL and in C and compare bit for bit",
     rt_cmd_kernel_check, rt_help_kernel_check},
};
#define RT_NUM_CMDS (sizeof g_cmds / sizeof g_cmds[0])

static const rt_cmd *find_cmd(const char *name)
{
    for (size_t i = 0; i < RT_NUM_CMDS; ++i)
        if (strcmp(g_cmds[i].name, name) == 0)
            return &g_cmds[i];
    return NULL;
}

static void usage(FILE *out)
{
    fprintf(out, "usage: ropetrace COMMAND [options]\n"
                 "       ropetrace help COMMAND\n\n"
                 "Ray tracing with the paper's binned pairing BVH builder and a roped, stackless,\n"
                 "two-level BVH. SCENE is a .gltf/.glb path or builtin:NAME (");
    for (int i = 0; rt_builtin_names[i]; ++i)
        fprintf(out, "%sbuiltin:%s", i ? ", " : "", rt_builtin_names[i]);
    fprintf(out, ").\n\ncommands:\n");
    for (size_t i = 0; i < RT_NUM_CMDS; ++i)
        fprintf(out, "  %-10s %s\n", g_cmds[i].name, g_cmds[i].summary);
    fprintf(out, "\nexit status: 0 success, 1 runtime failure, 2 bad usage or bad input\n");
}

int main(int argc, char **argv)
{
    if (argc < 2)
        return rt_cli_usage(NULL, "no command given");
    const char *name = argv[1];
    if (strcmp(name, "--help") == 0 || strcmp(name, "-h") == 0) {
        usage(stdout);
        return RT_EXIT_OK;
    }
    if (strcmp(name, "--version") == 0) {
        /* the second line lets experiment scripts key cached references on the kernels
         * without rendering anything */
        printf("ropetrace %s (%s)\nkernel sources fnv64 %016llx\n", RT_VERSION, RT_GIT_COMMIT,
               (unsigned long long)rt_glsl_sources_hash());
        return RT_EXIT_OK;
    }
    if (strcmp(name, "help") == 0) {
        if (argc == 2) {
            usage(stdout);
            return RT_EXIT_OK;
        }
        const rt_cmd *c = find_cmd(argv[2]);
        if (!c || argc > 3)
            return rt_cli_usage(NULL, "help: unknown command '%s'", argv[2]);
        c->help(stdout);
        return RT_EXIT_OK;
    }
    const rt_cmd *c = find_cmd(name);
    if (!c)
        return rt_cli_usage(NULL, "unknown command '%s'", name);
    opterr = 0; /* our own one-line messages */
    optind = 1;
    return c->run(argc - 1, argv + 1);
}
