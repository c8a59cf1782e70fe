/* gl_debug.c - the GL step log's host side (rt_gl_debug.h). */
#include "rt_gl_debug.h"
#include "gl_internal.h"
#include "core/kernels/debug_log.h"
#include <stdlib.h>
#include <string.h>

static float word_float(uint32_t w)
{
    float f;
    memcpy(&f, &w, sizeof f);
    return f;
}

static rt_status one_target(rt_gl *gl, rt_gl_renderer *r, const RtFrame *frame, const rt_gl_debug_target *t,
                            uint32_t cap, rt_gl_debug_log *log, rt_cpu_images *out)
{
    uint32_t head[RT_DBG_HEAD_WORDS] = {0u};
    head[RT_DBG_PASS] = t->pass;
    head[RT_DBG_X] = t->x;
    head[RT_DBG_Y] = t->y;
    head[RT_DBG_SAMPLE] = t->sample;
    head[RT_DBG_BOUNCE] = t->bounce;
    rt_status st = rt_gl_guard_log_begin(gl, head, cap);
    if (st == RT_OK)
        st = rt_gl_renderer_render(r, frame, out, NULL);
    if (st == RT_OK)
        st = rt_gl_guard_log_read(gl, head, NULL, 0);
    if (st == RT_OK) {
        log->count = head[RT_DBG_COUNT];
        log->stored = log->count < cap ? log->count : cap;
        log->found = head[RT_DBG_FOUND];
        log->traced = head[RT_DBG_TRACED] != 0u;
        const uint32_t *w = head + RT_DBG_RAY;
        log->ray = rt_make_ray(make_vec3(word_float(w[0]), word_float(w[1]), word_float(w[2])),
                               make_vec3(word_float(w[4]), word_float(w[5]), word_float(w[6])),
                               word_float(w[3]), word_float(w[7]));
        w = head + RT_DBG_HIT;
        log->hit.t = word_float(w[0]);
        log->hit.u = word_float(w[1]);
        log->hit.v = word_float(w[2]);
        log->hit.prim = w[3];
        log->hit.inst = w[4];
        log->ev = calloc(log->stored ? log->stored : 1u, sizeof *log->ev);
        if (!log->ev)
            st = rt_fail(RT_ERR_RUNTIME, "GL: out of memory for a step log of %u events", log->stored);
    }
    if (st == RT_OK)
        st = rt_gl_guard_log_read(gl, head, log->ev, log->stored);
    rt_status end = rt_gl_guard_log_end(gl);
    return st == RT_OK ? end : st;
}

rt_status rt_gl_debug_run(const rt_gl_render_run *run, const rt_accel *accel, const rt_render_data *rd,
                          const RtFrame *frame, const rt_gl_debug_target *targets, uint32_t n,
                          uint32_t cap, rt_gl_debug_log *logs, rt_cpu_images *out)
{
    memset(logs, 0, n * sizeof *logs);
    if (out)
        memset(out, 0, sizeof *out);
    /* a smaller capacity makes the overflow report testable (tests/compare.cmake) */
    const char *env = getenv("RT_GL_STEP_LOG_CAP");
    if (env && *env) {
        char *end = NULL;
        unsigned long v = strtoul(env, &end, 10);
        if (*end || v == 0 || v > cap)
            return rt_fail(RT_ERR_INPUT, "RT_GL_STEP_LOG_CAP=%s: not a whole number in 1..%u", env, cap);
        cap = (uint32_t)v;
    }
    rt_gl_desc desc;
    rt_gl_desc_init(&desc);
    desc.platform = run->platform;
    rt_gl *gl = NULL;
    rt_gl_renderer *r = NULL;
    rt_status st = rt_gl_create(&desc, &gl);
    if (st == RT_OK)
        st = rt_gl_renderer_create_variant(gl, run->tile, RT_GL_DEBUG_DEFINES, &r);
    if (st == RT_OK)
        st = rt_gl_renderer_set_scene(r, accel, rd);
    for (uint32_t i = 0; i < n && st == RT_OK; ++i)
        st = one_target(gl, r, frame, &targets[i], cap, &logs[i], i == 0 ? out : NULL);
    rt_gl_renderer_release(r);
    if (gl)
        rt_gl_release(gl);
    if (st != RT_OK)
        for (uint32_t i = 0; i < n; ++i)
            rt_gl_debug_log_free(&logs[i]);
    return st;
}

void rt_gl_debug_log_free(rt_gl_debug_log *log)
{
    free(log->ev);
    log->ev = NULL;
}
