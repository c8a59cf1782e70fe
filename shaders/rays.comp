// rays.comp - batch ray queries (core/kernels/traverse.h), the GL side of `ropetrace rays`.
// Input: 8 floats a ray (org, dir, tmin, tmax); output: 6 words a ray, t u v prim inst nodes.
// RT_RAYS_ANY 1: occlusion queries, output (occluded ? 1 : 0, 0, 0, 0, 0, nodes).
// The output buffer's length gives the number of rays (the grid may overhang it). Entry point only.
#include "core/kernels/traverse.h"
#include "core/kernels/loop_guard.h"

#ifndef RT_RAYS_ANY
#define RT_RAYS_ANY 0
#endif

layout(local_size_x = 64) in;
layout(std430, binding = 18) readonly buffer RtRaysInBuf { float b_rays_in[]; };
layout(std430, binding = 19) writeonly buffer RtRaysOutBuf { uint b_rays_out[]; };
uniform uvec2 rt_tile_origin;

void main()
{
    uint i = rt_tile_origin.x + gl_GlobalInvocationID.x;
    if (i >= uint(b_rays_out.length()) / 6u)
        return;
    uint b = 8u * i;
    RtRay ray = rt_make_ray(make_vec3(b_rays_in[b], b_rays_in[b + 1u], b_rays_in[b + 2u]),
                            make_vec3(b_rays_in[b + 3u], b_rays_in[b + 4u], b_rays_in[b + 5u]),
                            b_rays_in[b + 6u], b_rays_in[b + 7u]);
    RtTraceStats st = RtTraceStats(0u, 0u, 0u, 0u);
    uint o = 6u * i;
#if RT_RAYS_ANY
    bool occluded = rt_trace_any(RT_KG_NONE, ray, st);
    b_rays_out[o] = occluded ? 1u : 0u;
    b_rays_out[o + 1u] = 0u;
    b_rays_out[o + 2u] = 0u;
    b_rays_out[o + 3u] = 0u;
    b_rays_out[o + 4u] = 0u;
#else
    RtHit h = rt_trace_closest(RT_KG_NONE, ray, st);
    b_rays_out[o] = floatBitsToUint(h.t);
    b_rays_out[o + 1u] = floatBitsToUint(h.u);
    b_rays_out[o + 2u] = floatBitsToUint(h.v);
    b_rays_out[o + 3u] = h.prim;
    b_rays_out[o + 4u] = h.inst;
#endif
    b_rays_out[o + 5u] = st.nodes;
    rt_loop_guard();
}
