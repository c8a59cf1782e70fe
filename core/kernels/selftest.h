/* selftest.h - the GL backend's self-test kernel, compiled by C and by the GL driver.
 *
 * rt_selftest_eval reads the scene buffers of layout.h at indices derived from i and computes an
 * integer hash, a slab test, a cross product and a transform round trip with +, -, * only, so
 * both languages must agree bit for bit; a struct laid out differently by the driver, a fused
 * multiply-add or a NaN handled differently shows up as a differing element. */
#ifndef RT_KERNELS_SELFTEST_H
#define RT_KERNELS_SELFTEST_H
#include "layout.h"
#include "xform.h"

/* The grid the test dispatches: not a multiple of any work-group size, so edge tiles overhang. */
#define RT_SELFTEST_WIDTH 100u
#define RT_SELFTEST_HEIGHT 37u

RT_STRUCT_BEGIN(RtSelftestOut)
    uint hash;
    uint tmin_bits;
    uint tmax_bits;
    uint hit;
    uint cross_bits[3];
    uint ids;          /* every integer member of the structs read, mixed */
    uint xform_bits[3];
    uint header;       /* the scene header's members, mixed */
RT_STRUCT_END(RtSelftestOut)

/* lowbias32 (Chris Wellons): a full-avalanche 32-bit integer hash. */
RT_FN uint rt_selftest_hash(uint x)
{
    x ^= x >> 16u;
    x *= 0x7feb352du;
    x ^= x >> 15u;
    x *= 0x846ca68bu;
    x ^= x >> 16u;
    return x;
}

/* A float in [lo, lo + 2) from 23 hash bits: exact in both languages. */
RT_FN float rt_selftest_float(uint h, float lo)
{
    RT_PRECISE float f = rt_as_float(0x3F800000u | (h >> 9u)) * 2.0f - 2.0f + lo;
    return f;
}

RT_FN RtSelftestOut rt_selftest_eval(RT_KG kg, uint i)
{
    RtSceneHeader hd = RT_HEADER(kg);
    RtNode node = RT_NODE(kg, i % hd.scene_node_count);
    RtTri tri = RT_TRI(kg, i % hd.num_tris);
    RtInstance inst = RT_INSTANCE(kg, i % hd.num_instances);
    RtSelftestOut r;
    uint h = rt_selftest_hash(i);
    r.hash = h;

    /* a ray against the node's box; some inverse directions are infinite or zero */
    uint h1 = rt_selftest_hash(h ^ 0x9e3779b9u);
    uint h2 = rt_selftest_hash(h1);
    uint h3 = rt_selftest_hash(h2);
    RT_PRECISE vec3 o = make_vec3(rt_selftest_float(h1, -1.0f), rt_selftest_float(h2, -1.0f), rt_selftest_float(h3, -1.0f));
    uint h4 = rt_selftest_hash(h3);
    uint h5 = rt_selftest_hash(h4);
    uint h6 = rt_selftest_hash(h5);
    RT_PRECISE vec3 inv = make_vec3(rt_selftest_float(h4, -5.0f), rt_selftest_float(h5, 3.0f), rt_selftest_float(h6, -1.0f));
    uint sel = h & 15u;
    if (sel == 0u)
        inv.x = rt_inf();
    if (sel == 1u)
        inv.y = -rt_inf();
    if (sel == 2u)
        inv.z = 0.0f;
    vec3 bmin = make_vec3(node.bmin[0], node.bmin[1], node.bmin[2]);
    vec3 bmax = make_vec3(node.bmax[0], node.bmax[1], node.bmax[2]);
    RT_PRECISE vec3 t0 = v3_mul(v3_sub(bmin, o), inv);
    RT_PRECISE vec3 t1 = v3_mul(v3_sub(bmax, o), inv);
    RT_PRECISE vec3 tn = v3_min(t0, t1);
    RT_PRECISE vec3 tf = v3_max(t0, t1);
    RT_PRECISE float tmin = rt_maxf(rt_maxf(tn.x, tn.y), rt_maxf(tn.z, 0.0f));
    RT_PRECISE float tmax = rt_minf(rt_minf(tf.x, tf.y), tf.z);
    r.tmin_bits = rt_as_uint(tmin);
    r.tmax_bits = rt_as_uint(tmax);
    r.hit = tmin <= tmax ? 1u : 0u;

    /* the triangle's unnormalised normal */
    vec3 v0 = make_vec3(tri.v0[0], tri.v0[1], tri.v0[2]);
    vec3 v1 = make_vec3(tri.v1[0], tri.v1[1], tri.v1[2]);
    vec3 v2 = make_vec3(tri.v2[0], tri.v2[1], tri.v2[2]);
    RT_PRECISE vec3 c = v3_cross(v3_sub(v1, v0), v3_sub(v2, v0));
    r.cross_bits[0] = rt_as_uint(c.x);
    r.cross_bits[1] = rt_as_uint(c.y);
    r.cross_bits[2] = rt_as_uint(c.z);

    /* the ray origin into the instance and back */
    RT_PRECISE vec3 p = rt_inst_point_to_world(inst, rt_inst_to_object(inst, o, true));
    r.xform_bits[0] = rt_as_uint(p.x);
    r.xform_bits[1] = rt_as_uint(p.y);
    r.xform_bits[2] = rt_as_uint(p.z);

    /* odd multipliers, so two members swapped by a layout error change the sum */
    r.ids = node.skip + 3u * node.leaf + 5u * tri.prim + 7u * tri.inst + 11u * tri.submesh +
            13u * inst.node_offset + 17u * inst.node_count + 19u * inst.tri_offset + 23u * inst.material_offset +
            29u * inst.mesh + 31u * inst.flags + 37u * inst.pad0;
    r.header = hd.scene_node_offset + 3u * hd.scene_node_count + 5u * hd.num_instances + 7u * hd.num_tris;
    return r;
}

#endif
