/* gbuffer.h - the G-buffer pass: one camera ray per full-resolution pixel (camera.h), its hit
 * resolved by material.h (position from barycentrics, normals object->world by the inverse
 * transpose, both facing the ray, textured material). A miss: render_layout.h (inst = prim =
 * RT_INVALID_ID, depth = +inf, emission = the environment, everything else 0). */
#ifndef RT_KERNELS_GBUFFER_H
#define RT_KERNELS_GBUFFER_H
#include "render_layout.h"
#include "traverse.h"
#include "camera.h"
#include "material.h"
#include "stats_aov.h"

RT_FN RtGBufferTexel rt_gbuffer_miss(RtFrame f)
{
    RtGBufferTexel g;
    g.pos[0] = 0.0f; g.pos[1] = 0.0f; g.pos[2] = 0.0f;
    g.depth = rt_inf();
    g.ng[0] = 0.0f; g.ng[1] = 0.0f; g.ng[2] = 0.0f;
    g.inst = RT_INVALID_ID;
    g.ns[0] = 0.0f; g.ns[1] = 0.0f; g.ns[2] = 0.0f;
    g.prim = RT_INVALID_ID;
    g.albedo[0] = 0.0f; g.albedo[1] = 0.0f; g.albedo[2] = 0.0f;
    g.metallic = 0.0f;
    g.emission[0] = f.env[0]; g.emission[1] = f.env[1]; g.emission[2] = f.env[2];
    g.roughness = 0.0f;
    g.bary_u = 0.0f;
    g.bary_v = 0.0f;
    g.pad0 = 0u;
    g.pad1 = 0u;
    return g;
}

/* The RtHit a G-buffer texel recorded (a hit texel). */
RT_FN RtHit rt_gbuffer_hit(RtGBufferTexel g)
{
    RtHit h;
    h.t = g.depth;
    h.u = g.bary_u;
    h.v = g.bary_v;
    h.prim = g.prim;
    h.inst = g.inst;
    return h;
}

RT_FN RtGBufferTexel rt_gbuffer_pixel(RT_KG kg, RtFrame f, uint x, uint y)
{
    RtRay ray = rt_camera_ray(f, x, y);
    RtTraceStats st = rt_aov_zero();
    RtHit hit = rt_trace_closest(kg, ray, RT_REF(st));
    rt_aov_gbuffer(kg, f, x, y, st);
    RtGBufferTexel g = rt_gbuffer_miss(f);
    if (hit.inst == RT_INVALID_ID)
        return g;
    RtShadePoint sp = rt_shade_hit(kg, ray, hit);
    g.pos[0] = sp.pos.x; g.pos[1] = sp.pos.y; g.pos[2] = sp.pos.z;
    g.depth = hit.t;
    g.ng[0] = sp.ng.x; g.ng[1] = sp.ng.y; g.ng[2] = sp.ng.z;
    g.inst = hit.inst;
    g.ns[0] = sp.ns.x; g.ns[1] = sp.ns.y; g.ns[2] = sp.ns.z;
    g.prim = hit.prim;
    g.albedo[0] = sp.surf.albedo.x; g.albedo[1] = sp.surf.albedo.y; g.albedo[2] = sp.surf.albedo.z;
    g.metallic = sp.surf.metallic;
    g.emission[0] = sp.surf.emission.x; g.emission[1] = sp.surf.emission.y; g.emission[2] = sp.surf.emission.z;
    g.roughness = sp.surf.roughness;
    g.bary_u = hit.u;
    g.bary_v = hit.v;
    return g;
}

#endif
