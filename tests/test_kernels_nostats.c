/* test_kernels_nostats - traverse.h with RT_TRAVERSE_STATS 0: the counters are compiled out (the
 * caller's RtTraceStats is not touched) and the hits are unchanged. One hand-built two-node tree. */
#define RT_TRAVERSE_STATS 0
#include "core/kernels/traverse.h"
#include "rt_test.h"

#include <math.h>

int main(void)
{
    /* one mesh tree: root (inner) over two leaves of one triangle each; one scene leaf */
    RtTri tris[2] = {{{0, 0, 0}, 7u, {1, 0, 0}, RT_INVALID_ID, {0, 1, 0}, 0u},
                     {{0, 0, 1}, 9u, {1, 0, 1}, RT_INVALID_ID, {0, 1, 1}, 0u}};
    RtNode nodes[4] = {{{0, 0, 0}, 3u, {1, 1, 1}, 0u},
                       {{0, 0, 0}, 2u, {1, 1, 0}, (0u << RT_LEAF_COUNT_BITS) | 1u},
                       {{0, 0, 1}, 3u, {1, 1, 1}, (1u << RT_LEAF_COUNT_BITS) | 1u},
                       {{0, 0, 0}, 1u, {1, 1, 1}, (0u << RT_LEAF_COUNT_BITS) | 1u}};
    RtInstance inst;
    memset(&inst, 0, sizeof inst);
    inst.node_offset = 0;
    inst.node_count = 3;
    inst.tri_offset = 0;
    inst.flags = RT_INST_IDENTITY;
    RtKernelData kd;
    memset(&kd, 0, sizeof kd);
    kd.nodes = nodes;
    kd.tris = tris;
    kd.instances = &inst;
    kd.header.scene_node_offset = 3u;
    kd.header.scene_node_count = 1u;
    kd.header.num_instances = 1u;
    kd.header.num_tris = 2u;
    RtTraceStats st = {111u, 222u, 333u, 444u};
    RtHit h = rt_trace_closest(&kd, rt_make_ray(make_vec3(0.25f, 0.25f, 2.0f), make_vec3(0, 0, -1), 0.0f, INFINITY), &st);
    CHECK(h.prim == 9u && h.inst == 0u && h.t == 1.0f && h.u == 0.25f && h.v == 0.25f, "hit %u %u %g %g %g", h.prim,
          h.inst, h.t, h.u, h.v);
    h = rt_trace_closest(&kd, rt_make_ray(make_vec3(0.25f, 0.25f, 2.0f), make_vec3(0, 0, -1), 1.5f, INFINITY), &st);
    CHECK(h.prim == 7u && h.t == 2.0f, "hit behind tmin: %u %g", h.prim, h.t);
    CHECK(!rt_trace_any(&kd, rt_make_ray(make_vec3(0.75f, 0.75f, 2.0f), make_vec3(0, 0, -1), 0.0f, INFINITY), &st),
          "a ray beside both triangles");
    CHECK(rt_trace_any(&kd, rt_make_ray(make_vec3(0.1f, 0.1f, -2.0f), make_vec3(0, 0, 1), 0.0f, INFINITY), &st),
          "any hit from below");
    CHECK(st.nodes == 111u && st.boxes == 222u && st.tris == 333u && st.rays == 444u, "stats touched: %u %u %u %u", st.nodes, st.boxes,
          st.tris, st.rays);
    return rt_test_finish("test_kernels_nostats");
}
