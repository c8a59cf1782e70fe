/* debug_log.h - GLSL only: the traversal step log of one invocation, the GL side of
 * `ropetrace pixel --backend gl|both --steps` (backend_gl/gl_debug.c is the host side).
 *
 * Inert unless RT_DEBUG_LOG is defined (a run-time define: the renderer's debug variant compiles
 * the same sources with it, no second C build). Then traverse.h's RT_TRACE_EVENT and indirect.h's
 * path hooks are defined here, before those headers are included (every pass entry point
 * includes this header first), and they append (kind | line << 8, tree, node, extra) to a bounded array for
 * the one chosen invocation: the G-buffer pass at pixel (x, y) logs its camera ray; the indirect
 * pass at low-res pixel (x, y) logs the ray leaving vertex `bounce` of path `sample`, between
 * that vertex's RT_PATH_SCATTER and RT_PATH_SEGMENT (so neither the next-event shadow rays nor
 * other bounces are logged), and records that ray and its hit. Nothing the passes write depends
 * on the log: the debug variant's images equal the normal programs' bit for bit
 * (tests/debug_log.cmake checks it).
 *
 * The log shares binding 15 with loop_guard.h's two words: llvmpipe allows 16 storage blocks
 * per stage and the next-event indirect pass already uses bindings 0..15. Its header is
 * RT_DBG_HEAD_WORDS words after them (RT_DBG_* indices below), then the events as uvec4s. Events
 * past the capacity are counted but not stored, so the host sees an overflow, never a short log. */
#ifndef RT_KERNELS_DEBUG_LOG_H
#define RT_KERNELS_DEBUG_LOG_H
#include "loop_guard.h"

#define RT_DBG_COUNT 0u   /* events logged (may exceed the capacity) */
#define RT_DBG_CAP 1u     /* events the array holds */
#define RT_DBG_PASS 2u    /* 0: the G-buffer pass, 1: the indirect pass (rt_pass's numbers) */
#define RT_DBG_X 3u       /* the pixel in that pass's grid */
#define RT_DBG_Y 4u
#define RT_DBG_SAMPLE 5u  /* indirect: the path */
#define RT_DBG_BOUNCE 6u  /* indirect: the vertex the logged ray leaves */
#define RT_DBG_FOUND 7u   /* dispatches in which the chosen invocation ran */
#define RT_DBG_TRACED 8u  /* indirect: 1 once the chosen ray was traced */
#define RT_DBG_RAY 9u     /* its org xyz, tmin, dir xyz, tmax (float bits) */
#define RT_DBG_HIT 17u    /* its hit: t, u, v (float bits), prim, inst; 22 < RT_DBG_HEAD_WORDS */

#ifdef RT_GLSL
#ifdef RT_DEBUG_LOG
bool rt_dbg_self = false; /* this invocation is the chosen one of the chosen pass */
bool rt_dbg_on = false;   /* ... and is inside the chosen trace */

void rt_dbg_begin(uint pass, uint x, uint y)
{
    rt_dbg_self = pass == b_loop_guard.dbg[RT_DBG_PASS] && x == b_loop_guard.dbg[RT_DBG_X] &&
                  y == b_loop_guard.dbg[RT_DBG_Y];
    rt_dbg_on = rt_dbg_self && pass == 0u;
    if (rt_dbg_self)
        b_loop_guard.dbg[RT_DBG_FOUND] += 1u;
}

void rt_dbg_event(uint kind, uint tree, uint node, uint extra)
{
    if (!rt_dbg_on)
        return;
    uint i = b_loop_guard.dbg[RT_DBG_COUNT];
    b_loop_guard.dbg[RT_DBG_COUNT] = i + 1u;
    if (i < b_loop_guard.dbg[RT_DBG_CAP])
        b_loop_guard.dbg_ev[i] = uvec4(kind, tree, node, extra);
}

void rt_dbg_scatter(uint s, uint b)
{
    rt_dbg_on = rt_dbg_self && s == b_loop_guard.dbg[RT_DBG_SAMPLE] && b == b_loop_guard.dbg[RT_DBG_BOUNCE];
}

void rt_dbg_segment(vec3 org, float tmin, vec3 dir, float tmax, float t, float u, float v, uint prim, uint inst)
{
    if (!rt_dbg_on)
        return;
    b_loop_guard.dbg[RT_DBG_RAY + 0u] = floatBitsToUint(org.x);
    b_loop_guard.dbg[RT_DBG_RAY + 1u] = floatBitsToUint(org.y);
    b_loop_guard.dbg[RT_DBG_RAY + 2u] = floatBitsToUint(org.z);
    b_loop_guard.dbg[RT_DBG_RAY + 3u] = floatBitsToUint(tmin);
    b_loop_guard.dbg[RT_DBG_RAY + 4u] = floatBitsToUint(dir.x);
    b_loop_guard.dbg[RT_DBG_RAY + 5u] = floatBitsToUint(dir.y);
    b_loop_guard.dbg[RT_DBG_RAY + 6u] = floatBitsToUint(dir.z);
    b_loop_guard.dbg[RT_DBG_RAY + 7u] = floatBitsToUint(tmax);
    b_loop_guard.dbg[RT_DBG_HIT + 0u] = floatBitsToUint(t);
    b_loop_guard.dbg[RT_DBG_HIT + 1u] = floatBitsToUint(u);
    b_loop_guard.dbg[RT_DBG_HIT + 2u] = floatBitsToUint(v);
    b_loop_guard.dbg[RT_DBG_HIT + 3u] = prim;
    b_loop_guard.dbg[RT_DBG_HIT + 4u] = inst;
    b_loop_guard.dbg[RT_DBG_TRACED] = 1u;
    rt_dbg_on = false;
}

/* the kernel line that logged the event rides in the kind word's upper bits */
#define RT_TRACE_EVENT(kind, tree, node, extra) rt_dbg_event((kind) | (uint(__LINE__) << 8u), tree, node, extra)
#define RT_PATH_SCATTER(s, b, sp, ul, bs, w, thr) rt_dbg_scatter(s, b)
#define RT_PATH_SEGMENT(s, b, ray, hit, le, radiance) \
    rt_dbg_segment(ray.org, ray.tmin, ray.dir, ray.tmax, hit.t, hit.u, hit.v, hit.prim, hit.inst)
#define RT_PATH_END(s, radiance) rt_dbg_on = false
#define RT_DEBUG_INVOCATION(pass, x, y) rt_dbg_begin(pass, x, y)
#else
#define RT_DEBUG_INVOCATION(pass, x, y)
#endif
#endif
#endif
