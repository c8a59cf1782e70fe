// kernels_gl_check.comp - core/kernels evaluated by the GL driver for tests/test_kernels_gl.c,
// which runs the same functions in C and compares every output word.
// RT_CHECK_MODE 0: numeric.h on pairs (x, y): rt_rcp(x), rt_div(x, y), rt_sqrt(x), rt_rsqrt(x).
// RT_CHECK_MODE 1: traverse.h on rays (8 floats each): closest hit, any hit, statistics.
// RT_CHECK_MODE 2: pose.h on vertices (40 floats each: p, n, 2 morph weights, 2 deltas, 2 skin
//                  weights, 2 joint matrices as 3 rows of 4): the posed position (recentred on an
//                  origin made of inputs 0, 8, 13) and unit normal.
// RT_CHECK_N: the number of items (the grid may overhang it).
#include "core/kernels/traverse.h"
#include "core/kernels/loop_guard.h"
#include "core/kernels/pose.h"

layout(local_size_x = 64) in;
layout(std430, binding = 4) readonly buffer RtCheckIn { uint b_check_in[]; };
layout(std430, binding = 5) writeonly buffer RtCheckOut { uint b_check_out[]; };
uniform uvec2 rt_tile_origin;

void main()
{
    uint i = rt_tile_origin.x + gl_GlobalInvocationID.x;
    if (i >= RT_CHECK_N)
        return;
#if RT_CHECK_MODE == 0
    float x = uintBitsToFloat(b_check_in[2u * i]);
    float y = uintBitsToFloat(b_check_in[2u * i + 1u]);
    b_check_out[4u * i] = floatBitsToUint(rt_rcp(x));
    b_check_out[4u * i + 1u] = floatBitsToUint(rt_div(x, y));
    b_check_out[4u * i + 2u] = floatBitsToUint(rt_sqrt(x));
    b_check_out[4u * i + 3u] = floatBitsToUint(rt_rsqrt(x));
#elif RT_CHECK_MODE == 2
    uint b = 40u * i;
#define RT_IN(k) uintBitsToFloat(b_check_in[b + (k)])
    vec3 p = make_vec3(RT_IN(0u), RT_IN(1u), RT_IN(2u));
    vec3 n = make_vec3(RT_IN(3u), RT_IN(4u), RT_IN(5u));
    p = rt_pose_morph(p, RT_IN(6u), make_vec3(RT_IN(8u), RT_IN(9u), RT_IN(10u)));
    p = rt_pose_morph(p, RT_IN(7u), make_vec3(RT_IN(11u), RT_IN(12u), RT_IN(13u)));
    vec4 r0 = make_vec4(RT_IN(16u), RT_IN(17u), RT_IN(18u), RT_IN(19u));
    vec4 r1 = make_vec4(RT_IN(20u), RT_IN(21u), RT_IN(22u), RT_IN(23u));
    vec4 r2 = make_vec4(RT_IN(24u), RT_IN(25u), RT_IN(26u), RT_IN(27u));
    vec3 sp = rt_pose_skin(RT_IN(14u), r0, r1, r2, p, true);
    vec3 sn = rt_pose_skin(RT_IN(14u), r0, r1, r2, n, false);
    r0 = make_vec4(RT_IN(28u), RT_IN(29u), RT_IN(30u), RT_IN(31u));
    r1 = make_vec4(RT_IN(32u), RT_IN(33u), RT_IN(34u), RT_IN(35u));
    r2 = make_vec4(RT_IN(36u), RT_IN(37u), RT_IN(38u), RT_IN(39u));
    sp = rt_pose_skin_add(sp, RT_IN(15u), r0, r1, r2, p, true);
    sn = rt_pose_skin_add(sn, RT_IN(15u), r0, r1, r2, n, false);
    sp = rt_pose_recentre(sp, rt_pose_wsum(RT_IN(14u), RT_IN(15u)), make_vec3(RT_IN(0u), RT_IN(8u), RT_IN(13u)));
    n = rt_pose_unit(sn);
    b_check_out[8u * i] = floatBitsToUint(sp.x);
    b_check_out[8u * i + 1u] = floatBitsToUint(sp.y);
    b_check_out[8u * i + 2u] = floatBitsToUint(sp.z);
    b_check_out[8u * i + 3u] = floatBitsToUint(n.x);
    b_check_out[8u * i + 4u] = floatBitsToUint(n.y);
    b_check_out[8u * i + 5u] = floatBitsToUint(n.z);
    b_check_out[8u * i + 6u] = 0u;
    b_check_out[8u * i + 7u] = 0u;
#else
    uint b = 8u * i;
    RtRay ray = rt_make_ray(make_vec3(uintBitsToFloat(b_check_in[b]), uintBitsToFloat(b_check_in[b + 1u]),
                                      uintBitsToFloat(b_check_in[b + 2u])),
                            make_vec3(uintBitsToFloat(b_check_in[b + 3u]), uintBitsToFloat(b_check_in[b + 4u]),
                                      uintBitsToFloat(b_check_in[b + 5u])),
                            uintBitsToFloat(b_check_in[b + 6u]), uintBitsToFloat(b_check_in[b + 7u]));
    RtTraceStats st = RtTraceStats(0u, 0u, 0u, 0u);
    RtHit h = rt_trace_closest(RT_KG_NONE, ray, st);
    RtTraceStats sa = RtTraceStats(0u, 0u, 0u, 0u);
    bool any = rt_trace_any(RT_KG_NONE, ray, sa);
    b_check_out[b] = floatBitsToUint(h.t);
    b_check_out[b + 1u] = floatBitsToUint(h.u);
    b_check_out[b + 2u] = floatBitsToUint(h.v);
    b_check_out[b + 3u] = h.prim;
    b_check_out[b + 4u] = h.inst;
    b_check_out[b + 5u] = any ? 1u : 0u;
    b_check_out[b + 6u] = st.nodes;
    b_check_out[b + 7u] = st.tris + (sa.tris << 16u);
#endif
    rt_loop_guard();
}
