/* scene_update_bench.c - per-frame scene tree update cost, refit against rebuild, over N moving
 * instances (a generated "town": N instances of 4 small meshes on a 2D grid, each driving on a
 * circle of its own radius and speed, 30 frames per second).
 *
 * usage: scene_update_bench N FRAMES [fixed|direction]
 * (the rope order: fixed, GL's default, one tree; direction, the CPU renderer's default, six
 * more copies of the tree that a refit or rebuild updates too; default fixed)
 * For every frame both ways are timed on their own accel: rt_accel_rebuild_scene (always a new
 * tree) and rt_accel_update_scene (refit, rebuild when the rule says). One line per N:
 * median us of refit-only frames, of rebuilds, the SAH of the rule's tree and of the rebuilt tree
 * at the last frame, how many frames the rule rebuilt, and the bytes per instance. */
#include "core/rt_accel.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}

static uint64_t rng_state = 99;
static double rnd(void)
{
    uint64_t z = (rng_state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return (double)((z ^ (z >> 31)) >> 11) * (1.0 / 9007199254740992.0);
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    if (n == 0)
        return NAN;
    qsort(v, (size_t)n, sizeof *v, cmp);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

typedef struct car {
    double cx, cy, r, w, phase;
} car;

static void place(rt_instance *in, const car *c, double t)
{
    double a = c->phase + c->w * t, co = cos(a), si = sin(a);
    double m[12] = {co, 0, si, c->cx + c->r * co, 0, 1, 0, 0, -si, 0, co, c->cy + c->r * si};
    rt_instance_set_transform(in, m);
}

int main(int argc, char **argv)
{
    if (argc != 3 && !(argc == 4 && (!strcmp(argv[3], "fixed") || !strcmp(argv[3], "direction")))) {
        fprintf(stderr, "usage: scene_update_bench N FRAMES [fixed|direction]\n");
        return 2;
    }
    uint32_t n = (uint32_t)strtoul(argv[1], NULL, 10), frames = (uint32_t)strtoul(argv[2], NULL, 10);
    if (n == 0 || frames == 0)
        return 2;
    rt_mesh meshes[4];
    for (int m = 0; m < 4; ++m) {
        uint32_t nt = 16u << m;
        memset(&meshes[m], 0, sizeof meshes[m]);
        meshes[m].num_tris = nt;
        meshes[m].num_vertices = 3 * nt;
        meshes[m].num_submeshes = 1;
        meshes[m].positions = malloc(9 * (size_t)nt * sizeof(float));
        meshes[m].indices = malloc(3 * (size_t)nt * sizeof(uint32_t));
        meshes[m].tri_submesh = calloc(nt, sizeof(uint32_t));
        for (uint32_t t = 0; t < nt; ++t) {
            double c[3] = {4 * rnd() - 2, 1.5 * rnd(), 2 * rnd() - 1};
            for (int k = 0; k < 3; ++k) {
                for (int a = 0; a < 3; ++a)
                    meshes[m].positions[9 * t + 3 * k + a] = (float)(c[a] + 0.5 * (rnd() - 0.5));
                meshes[m].indices[3 * t + k] = 3 * t + k;
            }
        }
    }
    /* a town of side ~ 10 sqrt(N) units: about one car per 100 square units */
    double side = 10.0 * sqrt((double)n);
    car *cars = malloc(n * sizeof *cars);
    rt_instance *insts = calloc(n, sizeof *insts);
    for (uint32_t i = 0; i < n; ++i) {
        cars[i] = (car){side * rnd(), side * rnd(), 5 + 30 * rnd(), (rnd() - 0.5) * 1.0, 6.283185307 * rnd()};
        insts[i].mesh = i % 4;
        insts[i].node = -1;
        place(&insts[i], &cars[i], 0.0);
    }
    rt_scene sc;
    memset(&sc, 0, sizeof sc);
    sc.source = "town";
    sc.meshes = meshes;
    sc.num_meshes = 4;
    sc.instances = insts;
    sc.num_instances = n;
    sc.animated = 1;
    rt_accel_desc d = {.build = {.builder = RT_BUILDER_PLOC}, .flatten = RT_FLATTEN_AUTO, .rope_order = RT_ROPE_FIXED};
    if (argc == 4 && !strcmp(argv[3], "direction"))
        d.rope_order = RT_ROPE_DIRECTION;
    rt_accel *rule = NULL, *fresh = NULL;
    if (rt_accel_build(&sc, &d, &rule) != RT_OK || rt_accel_build(&sc, &d, &fresh) != RT_OK) {
        fprintf(stderr, "scene_update_bench: %s\n", rt_last_error());
        return 1;
    }
    double *refit_us = malloc(frames * sizeof *refit_us), *rule_rebuild_us = malloc(frames * sizeof *refit_us),
           *rebuild_us = malloc(frames * sizeof *refit_us);
    int nrefit = 0, nrule_rebuild = 0;
    double max_drift = 0.0;
    for (uint32_t f = 1; f <= frames; ++f) {
        for (uint32_t i = 0; i < n; ++i)
            place(&insts[i], &cars[i], f / 30.0);
        rt_scene_update u;
        if (rt_accel_update_scene(rule, &sc, &d, &u) != RT_OK)
            return 1;
        if (u.rebuilt)
            rule_rebuild_us[nrule_rebuild++] = u.us;
        else
            refit_us[nrefit++] = u.us;
        double t0 = now_us();
        if (rt_accel_rebuild_scene(fresh, &sc, &d) != RT_OK)
            return 1;
        rebuild_us[f - 1] = now_us() - t0;
        double drift = u.refit_sah / fresh->scene_stats.sah;
        if (drift > max_drift)
            max_drift = drift;
    }
    size_t per_inst = sizeof(RtInstance) + (size_t)2 * sizeof(RtNode); /* record + ~2 scene nodes */
    printf("N %u rope %s frames %u refit_us %.1f rebuild_us %.1f rule_rebuilds %d refit_frames %d sah_rule %.4f "
           "sah_rebuilt %.4f max_refit_over_rebuilt %.4f scene_nodes %u bytes_per_instance %zu\n",
           n, d.rope_order == RT_ROPE_FIXED ? "fixed" : "direction", frames, median(refit_us, nrefit), median(rebuild_us, (int)frames), nrule_rebuild, nrefit,
           rule->scene_stats.sah, fresh->scene_stats.sah, max_drift, rule->header.scene_node_count, per_inst);
    (void)rule_rebuild_us;
    return 0;
}
