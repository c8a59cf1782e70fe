/* gl_internal.h - the GL layer's private state, shared by its modules (not by callers). */
#ifndef RT_GL_INTERNAL_H
#define RT_GL_INTERNAL_H
#include "gl_table.h"

/* begin/end pairs that may wait for collection at once */
#define RT_GL_MAX_PENDING_TIMERS 256
/* core/kernels/loop_guard.h's binding */
#define RT_GL_GUARD_BINDING 15u

rt_status rt_gl_guard_init(rt_gl *gl);
/* The step log of core/kernels/debug_log.h behind the guard's two words: the guard buffer is
 * made again with room for cap events and the header head (RT_DBG_HEAD_WORDS words); _end makes
 * it the plain guard again. While it is on, rt_gl_guard_clear also zeroes the event count and
 * the found/traced words, so a frame the loop guard makes the renderer redo logs afresh. */
rt_status rt_gl_guard_log_begin(rt_gl *gl, const uint32_t *head, uint32_t cap);
rt_status rt_gl_guard_log_read(rt_gl *gl, uint32_t *head, uint32_t (*ev)[4], uint32_t n);
rt_status rt_gl_guard_log_end(rt_gl *gl);
/* The statistics records of core/kernels/stats_aov.h behind the guard's two words, words uints
 * zeroed by every rt_gl_guard_clear (a frame the renderer redoes counts afresh); _end (the same
 * as rt_gl_guard_log_end) makes it the plain guard again. */
rt_status rt_gl_guard_aov_begin(rt_gl *gl, uint64_t words);
rt_status rt_gl_guard_aov_read(rt_gl *gl, uint32_t *out, uint64_t words);

struct rt_gl {
    rt_gl_provider provider;
    rt_gl_info info;
    char source_root[1024]; /* "": the built-in sources */
    GLuint queries[2 * RT_GL_MAX_PENDING_TIMERS]; /* begin and end timestamps, created on first use */
    int query_pass[RT_GL_MAX_PENDING_TIMERS]; /* index into passes */
    int num_pending;
    int timing;                               /* a begin without its end */
    int wall;                                 /* timed by the host clock (gl_dispatch.c says why) */
    uint64_t wall_ns[2 * RT_GL_MAX_PENDING_TIMERS];
    rt_gl_pass_time passes[RT_GL_MAX_PASSES];
    int num_passes;
    rt_gl_buffer guard; /* core/kernels/loop_guard.h's b_loop_guard (gl_guard.c) */
    int guard_log;      /* the guard carries debug_log.h's step log */
    uint64_t guard_aov; /* words of stats_aov.h's records the guard carries (0: none) */
    struct rt_gl_program *rays_prog[2]; /* shaders/rays.comp, closest and any hit (gl_rays.c) */
};

struct rt_gl_program {
    rt_gl *gl;
    GLuint id;
    char entry[256];
    uint32_t local_size[3];
    GLint tile_origin; /* location of "uvec2 rt_tile_origin", -1 if the shader has none */
};

#endif
