/* gl_guard.c - the host side of core/kernels/loop_guard.h: one small buffer at binding 15,
 * bound for the context's whole life, so every program that ends with rt_loop_guard() finds it.
 * Reading it waits for the GPU: callers read once per unit of work they can redo (a frame, a
 * ray batch, a kernel-check run), not per dispatch. */
#include "gl_internal.h"
#include "core/kernels/debug_log.h"
#include <stdlib.h>
#include <string.h>

rt_status rt_gl_guard_init(rt_gl *gl)
{
    const uint32_t init[2] = {0u, 2u}; /* cut, trips */
    rt_status st = rt_gl_buffer_create(gl, "loop guard", sizeof init, init, &gl->guard);
    if (st == RT_OK)
        rt_gl_buffer_bind(gl, &gl->guard, RT_GL_GUARD_BINDING);
    return st;
}

rt_status rt_gl_guard_clear(rt_gl *gl)
{
    const uint32_t zero[RT_DBG_RAY] = {0u};
    rt_gl_buffer_bind(gl, &gl->guard, RT_GL_GUARD_BINDING);
    rt_status st = rt_gl_buffer_upload(gl, &gl->guard, 0, sizeof zero[0], zero);
    if (st == RT_OK && gl->guard_log) {
        st = rt_gl_buffer_upload(gl, &gl->guard, 8u + 4u * RT_DBG_COUNT, sizeof zero[0], zero);
        if (st == RT_OK)
            st = rt_gl_buffer_upload(gl, &gl->guard, 8u + 4u * RT_DBG_FOUND, 2u * sizeof zero[0], zero);
    }
    if (st == RT_OK && gl->guard_aov) {
        uint32_t *z = calloc(gl->guard_aov, sizeof *z);
        st = z ? rt_gl_buffer_upload(gl, &gl->guard, 8u, 4u * gl->guard_aov, z)
               : rt_fail(RT_ERR_RUNTIME, "GL: out of memory clearing the statistics records");
        free(z);
    }
    return st;
}

rt_status rt_gl_guard_read(rt_gl *gl, int *cut)
{
    uint32_t v = 0u;
    rt_status st = rt_gl_buffer_download(gl, &gl->guard, 0, sizeof v, &v);
    *cut = st == RT_OK && v != 0u;
    return st;
}

/* the guard's two words, the log's header, then cap uvec4 events (std430: 16-aligned at 128) */
#define LOG_EVENTS_OFFSET (8u + 4u * RT_DBG_HEAD_WORDS)
_Static_assert(LOG_EVENTS_OFFSET == 128u, "loop_guard.h's RtLoopGuardBuf with RT_DEBUG_LOG");

rt_status rt_gl_guard_log_begin(rt_gl *gl, const uint32_t *head, uint32_t cap)
{
    const uint64_t bytes = LOG_EVENTS_OFFSET + 16u * (uint64_t)cap;
    uint32_t *init = calloc(1, LOG_EVENTS_OFFSET);
    if (!init)
        return rt_fail(RT_ERR_RUNTIME, "GL: out of memory for the step log");
    init[1] = 2u; /* trips */
    memcpy(init + 2, head, 4u * RT_DBG_HEAD_WORDS);
    init[2 + RT_DBG_CAP] = cap;
    rt_gl_buffer_destroy(gl, &gl->guard);
    rt_status st = rt_gl_buffer_create(gl, "step log", bytes, NULL, &gl->guard);
    if (st == RT_OK)
        st = rt_gl_buffer_upload(gl, &gl->guard, 0, LOG_EVENTS_OFFSET, init);
    free(init);
    if (st != RT_OK) {
        rt_gl_buffer_destroy(gl, &gl->guard);
        rt_status again = rt_gl_guard_init(gl);
        return again == RT_OK ? st : again;
    }
    gl->guard_log = 1;
    rt_gl_buffer_bind(gl, &gl->guard, RT_GL_GUARD_BINDING);
    return RT_OK;
}

rt_status rt_gl_guard_log_read(rt_gl *gl, uint32_t *head, uint32_t (*ev)[4], uint32_t n)
{
    rt_status st = rt_gl_buffer_download(gl, &gl->guard, 8u, 4u * RT_DBG_HEAD_WORDS, head);
    if (st == RT_OK && n)
        st = rt_gl_buffer_download(gl, &gl->guard, LOG_EVENTS_OFFSET, 16u * (uint64_t)n, ev);
    return st;
}

rt_status rt_gl_guard_log_end(rt_gl *gl)
{
    rt_gl_buffer_destroy(gl, &gl->guard);
    gl->guard_log = 0;
    gl->guard_aov = 0;
    return rt_gl_guard_init(gl);
}

rt_status rt_gl_guard_aov_begin(rt_gl *gl, uint64_t words)
{
    const uint64_t bytes = 8u + 4u * words;
    if (bytes > (uint64_t)gl->info.max_ssbo_block_size)
        return rt_fail(RT_ERR_RUNTIME, "GL: the statistics records (%.1f MiB) exceed the driver's storage block size; "
                                       "use a smaller --size or --backend cpu", (double)bytes / 1048576.0);
    const uint32_t init[2] = {0u, 2u}; /* cut, trips */
    rt_gl_buffer_destroy(gl, &gl->guard);
    rt_status st = rt_gl_buffer_create(gl, "statistics records", bytes, NULL, &gl->guard);
    if (st == RT_OK)
        st = rt_gl_buffer_upload(gl, &gl->guard, 0, sizeof init, init);
    if (st != RT_OK) {
        rt_gl_buffer_destroy(gl, &gl->guard);
        rt_status again = rt_gl_guard_init(gl);
        return again == RT_OK ? st : again;
    }
    gl->guard_aov = words;
    rt_gl_buffer_bind(gl, &gl->guard, RT_GL_GUARD_BINDING);
    return RT_OK;
}

rt_status rt_gl_guard_aov_read(rt_gl *gl, uint32_t *out, uint64_t words)
{
    return rt_gl_buffer_download(gl, &gl->guard, 8u, 4u * words, out);
}
