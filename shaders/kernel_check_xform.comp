// kernel_check_xform.comp - xform.h for `ropetrace kernel-check xform`.
// In: inv_linear[9] t_lo[3] object_to_world[12] flags p[3] n[3] inv_linear_lo[9] v0 v1 v2 (49 words).
// Out: rt_inst_to_object(p, point), rt_inst_to_object(n, direction), rt_inst_point_to_world(p),
// rt_inst_normal_to_world(n), rt_inst_refine_t(ray (p, n), v0, v1, v2, t = -1, [0, inf]) (13 words).
#include "core/kernels/xform.h"
#include "core/kernels/loop_guard.h"

layout(local_size_x = 64) in;
layout(std430, binding = 20) buffer RtKcBuf { uint b_kc[]; };
uniform uvec2 rt_tile_origin;

float kc_f(uint w) { return uintBitsToFloat(b_kc[w]); }
vec3 kc_v3(uint w) { return make_vec3(kc_f(w), kc_f(w + 1u), kc_f(w + 2u)); }
void kc_put3(uint w, vec3 v)
{
    b_kc[RT_KC_OUT + w] = floatBitsToUint(v.x);
    b_kc[RT_KC_OUT + w + 1u] = floatBitsToUint(v.y);
    b_kc[RT_KC_OUT + w + 2u] = floatBitsToUint(v.z);
}

void main()
{
    uint i = rt_tile_origin.x + gl_GlobalInvocationID.x;
    if (i >= RT_KC_N)
        return;
    uint w = 49u * i;
    RtInstance in_;
    for (uint k = 0u; k < 9u; k++)
        in_.inv_linear[k] = kc_f(w + k);
    for (uint k = 0u; k < 3u; k++)
        in_.t_lo[k] = kc_f(w + 9u + k);
    for (uint k = 0u; k < 12u; k++)
        in_.object_to_world[k] = kc_f(w + 12u + k);
    in_.node_offset = 0u;
    in_.node_count = 0u;
    in_.tri_offset = 0u;
    in_.material_offset = 0u;
    in_.mesh = 0u;
    in_.flags = b_kc[w + 24u];
    for (uint k = 0u; k < 9u; k++)
        in_.inv_linear_lo[k] = kc_f(w + 31u + k);
    in_.pad0 = 0u;
    vec3 p = kc_v3(w + 25u);
    vec3 n = kc_v3(w + 28u);
    kc_put3(13u * i, rt_inst_to_object(in_, p, true));
    kc_put3(13u * i + 3u, rt_inst_to_object(in_, n, false));
    kc_put3(13u * i + 6u, rt_inst_point_to_world(in_, p));
    kc_put3(13u * i + 9u, rt_inst_normal_to_world(in_, n));
    b_kc[RT_KC_OUT + 13u * i + 12u] = floatBitsToUint(
        rt_inst_refine_t(in_, p, n, kc_v3(w + 40u), kc_v3(w + 43u), kc_v3(w + 46u), -1.0f, 0.0f, rt_inf()));
    rt_loop_guard();
}
