/* deform_bench.c - per-frame cost of a skinned / morphed clip: posing (rt_anim_pose), the deformed
 * mesh trees' update (rt_accel_update_scene: refit, the whole accel built again when the rule
 * says) against building the accel from scratch for each pose, and the SAH drift of the refit
 * trees against the fresh ones.
 *
 * usage: deform_bench SCENE ANIMATION [FPS]
 * The clip is the animation's key range at FPS (default 30). One line per frame (time, pose us,
 * update us and method, fresh build us, deformed-mesh SAH refit / fresh), then a summary line of
 * medians and the largest SAH ratio. */
#include "core/rt_accel.h"
#include "core/rt_anim.h"
#include "io/rt_io.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp);
    return n ? v[n / 2] : NAN;
}

/* The deformed meshes' tree SAH, summed. */
static double deformed_sah(const rt_accel *a, const rt_scene *s)
{
    double sum = 0.0;
    for (uint32_t m = 0; m < s->num_meshes; ++m)
        if (s->meshes[m].deform)
            sum += a->meshes[m].stats.sah;
    return sum;
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: deform_bench SCENE ANIMATION [FPS]\n");
        return 2;
    }
    const int anim = atoi(argv[2]);
    const double fps = argc > 3 ? atof(argv[3]) : 30.0;
    rt_set_quiet(1);
    rt_scene *s = NULL;
    if (rt_scene_load(argv[1], &s) != RT_OK || anim < 0 || (uint32_t)anim >= s->num_animations || !(fps > 0)) {
        fprintf(stderr, "deform_bench: %s: %s\n", argv[1], s ? "bad animation or fps" : rt_last_error());
        return 2;
    }
    double t0, t1;
    rt_anim_time_range(&s->animations[anim], &t0, &t1);
    const int frames = (int)floor((t1 - t0) * fps) + 1;
    rt_accel_desc d = {0};
    rt_accel *acc = NULL;
    if (rt_anim_pose(s, anim, t0) != RT_OK || rt_accel_build(s, &d, &acc) != RT_OK) {
        fprintf(stderr, "deform_bench: %s\n", rt_last_error());
        return 1;
    }
    double *pose = calloc((size_t)frames * 3, sizeof *pose), *upd = pose + frames, *fresh = upd + frames;
    double worst = 1.0;
    int rebuilds = 0;
    printf("# %s animation %d: %d frames at %g fps, %u deformed-scene triangles\n", argv[1], anim, frames, fps,
           acc->num_tris);
    printf("# frame time pose_us update_us method fresh_build_us refit_sah fresh_sah ratio\n");
    for (int f = 1; f < frames; ++f) {
        const double t = t0 + f / fps;
        double a = now_us();
        if (rt_anim_pose(s, anim, t) != RT_OK) {
            fprintf(stderr, "deform_bench: %s\n", rt_last_error());
            return 1;
        }
        double b = now_us();
        rt_scene_update u;
        if (rt_accel_update_scene(acc, s, &d, &u) != RT_OK) {
            fprintf(stderr, "deform_bench: %s\n", rt_last_error());
            return 1;
        }
        double c = now_us();
        rt_accel *fr = NULL;
        if (rt_accel_build(s, &d, &fr) != RT_OK) {
            fprintf(stderr, "deform_bench: %s\n", rt_last_error());
            return 1;
        }
        double e = now_us();
        const double rs = deformed_sah(acc, s), fs = deformed_sah(fr, s);
        pose[f - 1] = b - a;
        upd[f - 1] = c - b;
        fresh[f - 1] = e - c;
        rebuilds += u.meshes_rebuilt;
        if (rs / fs > worst)
            worst = rs / fs;
        printf("%d %.4f %.1f %.1f %s %.1f %.4f %.4f %.3f\n", f, t, b - a, c - b, u.meshes_rebuilt ? "rebuild" : "refit",
               e - c, rs, fs, rs / fs);
        rt_accel_release(fr);
    }
    const int n = frames - 1;
    const double mp = median(pose, n), mu = median(upd, n), mf = median(fresh, n);
    printf("summary: %d frames, median pose %.1f us, update %.1f us (%d rule rebuilds), fresh build %.1f us, "
           "largest refit/fresh SAH %.3f\n", n, mp, mu, rebuilds, mf, worst);
    free(pose);
    rt_accel_release(acc);
    rt_scene_release(s);
    return 0;
}
