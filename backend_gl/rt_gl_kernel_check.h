/* rt_gl_kernel_check.h - every shared kernel on both backends over the same generated inputs,
 * compared bit for bit (what `ropetrace kernel-check` and tests/test_gl_render.c run).
 *
 * The C side calls core/kernels directly; the GL side runs the entry points in shaders/ (the
 * render passes themselves for gbuffer, indirect, upsample and compose, shaders/rays.comp for
 * the traversal, shaders/kernel_check_*.comp for the others). Output words must be equal; NaN
 * equals NaN whatever its payload. rt_div is compared only where its operand and result are
 * not denormal (a GPU may flush them; core/kernels/README.md). The first differing element of
 * each kernel is printed with its inputs. */
#ifndef RT_GL_KERNEL_CHECK_H
#define RT_GL_KERNEL_CHECK_H
#include <stdio.h>
#include "rt_gl.h"
#include "core/rt_accel.h"
#include "core/rt_render_data.h"
#include "core/rt_scene.h"

/* A scene for the kernels that need one (traverse, gbuffer, indirect, upsample, compose). */
typedef struct rt_kcheck_scene {
    const char *name;
    const rt_scene *scene;
    const rt_accel *accel;
    const rt_render_data *rd;
} rt_kcheck_scene;

/* NULL-terminated: numeric intersect slab traverse rng sampling texture gbuffer indirect
 * upsample compose (the order they run in). */
extern const char *const rt_kcheck_names[];

/* Runs the named kernels (names NULL or n 0: all) on the current context of gl. A line per
 * check goes to log. *differences gets the number of differing elements over all checks.
 * An unknown name is RT_ERR_INPUT; GL failures RT_ERR_RUNTIME. */
rt_status rt_gl_kernel_check(rt_gl *gl, const char *const *names, int n, const rt_kcheck_scene *scenes,
                             int num_scenes, FILE *log, long *differences);

#endif
