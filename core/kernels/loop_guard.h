/* loop_guard.h - GLSL only: tells the host when the driver cut a shader's loops short.
 *
 * Why: llvmpipe (gallivm) gives each SIMD group of invocations one budget of 65535 loop
 * iterations for all the loops of the shader together (LP_MAX_TGSI_LOOP_ITERATIONS); once it is
 * spent, every loop leaves after its current iteration, with no error. A path tracer's indirect
 * pass spends that budget at a few tens of samples (traversal steps x bounces x samples, the
 * slowest lane of 8 setting the pace), and the lost paths silently darkened the GL image.
 *
 * rt_loop_guard() is called last in every entry point's main(). It runs a loop whose trip count
 * (b_loop_guard.trips, 2, written by the host) the compiler cannot know, so it can be neither
 * unrolled nor folded; a group whose budget is spent runs it once, and sets b_loop_guard.cut.
 * The budget only falls, so any loop cut earlier in the invocation is caught. The one false
 * alarm (a budget that runs out exactly in the guard) errs on the safe side. The host
 * (backend_gl/gl_guard.c) clears cut before the work it checks and reads it after; the renderer
 * then splits the indirect pass into smaller sample ranges (indirect.h's rt_indirect_chunk). */
#ifndef RT_KERNELS_LOOP_GUARD_H
#define RT_KERNELS_LOOP_GUARD_H
/* words of debug_log.h's header (its RT_DBG_* indices), so the events start at byte 128 */
#define RT_DBG_HEAD_WORDS 30u
#ifndef RT_AOV_STATS
#define RT_AOV_STATS 0
#endif
#ifdef RT_GLSL
#if defined(RT_DEBUG_LOG) && RT_AOV_STATS
#error "RT_DEBUG_LOG and RT_AOV_STATS both need the open-ended array after the guard's words"
#endif
/* with RT_DEBUG_LOG the step log (debug_log.h), with RT_AOV_STATS the statistics records
 * (stats_aov.h) follow the two words: their own binding would be a 17th storage block in the
 * next-event indirect pass */
layout(std430, binding = 15) coherent buffer RtLoopGuardBuf {
    uint cut;
    uint trips;
#ifdef RT_DEBUG_LOG
    uint dbg[RT_DBG_HEAD_WORDS];
    uvec4 dbg_ev[];
#endif
#if RT_AOV_STATS
    uint aov[]; /* stats_aov.h's records */
#endif
} b_loop_guard;

void rt_loop_guard()
{
    uint n = 0u;
    for (uint i = 0u; i < b_loop_guard.trips; ++i)
        n += 1u;
    if (n != b_loop_guard.trips)
        atomicOr(b_loop_guard.cut, 1u);
}
#endif
#endif
