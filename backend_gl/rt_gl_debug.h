/* rt_gl_debug.h - the GL step log (core/kernels/debug_log.h): the renderer's debug variant, the
 * same programs compiled with RT_DEBUG_LOG at run time, renders the frame once per chosen
 * invocation and the traversal events that invocation logged are read back, in the (kind, tree,
 * node, extra) form of traverse.h's RT_TRACE_EVENT, so the CPU's printer and comparison serve both
 * backends (apps/cmd_pixel.c). */
#ifndef RT_GL_DEBUG_H
#define RT_GL_DEBUG_H
#include "rt_gl_render.h"

typedef struct rt_gl_debug_target {
    uint32_t pass;    /* RT_PASS_GBUFFER: the camera ray of pixel (x, y); RT_PASS_INDIRECT: the ray
                         leaving vertex 'bounce' of path 'sample' of low-res pixel (x, y) */
    uint32_t x, y, sample, bounce;
} rt_gl_debug_target;

typedef struct rt_gl_debug_log {
    uint32_t count;    /* events the invocation logged */
    uint32_t stored;   /* of them in ev; count > stored: the log overflowed its capacity */
    uint32_t (*ev)[4]; /* kind | the kernel line << 8, tree, node, extra */
    uint32_t found;    /* dispatches that ran the invocation (0: outside the pass's grid) */
    int traced;        /* indirect: the ray was traced (0: the path ended before that vertex) */
    RtRay ray;         /* indirect: that ray and its hit, as the GL pass computed them */
    RtHit hit;
} rt_gl_debug_log;

/* n targets, up to cap events each ($RT_GL_STEP_LOG_CAP may lower it); logs[n] are filled (free
 * them with rt_gl_debug_log_free).
 * out (may be NULL) receives the first render's pass images. */
rt_status rt_gl_debug_run(const rt_gl_render_run *run, const rt_accel *accel, const rt_render_data *rd,
                          const RtFrame *frame, const rt_gl_debug_target *targets, uint32_t n,
                          uint32_t cap, rt_gl_debug_log *logs, rt_cpu_images *out);
void rt_gl_debug_log_free(rt_gl_debug_log *log);

/* What the debug variant adds to every program's defines. */
#define RT_GL_DEBUG_DEFINES "#define RT_DEBUG_LOG 1\n"

#endif
