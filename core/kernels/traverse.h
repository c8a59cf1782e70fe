/* traverse.h - the roped, stackless, two-level traversal (the paper's Pseudocode 1), for closest
 * hit and any hit, identical in C and GLSL.
 *
 * The loop: i = 0 (the scene tree's root); while i < the scene tree's size: test node i's box;
 * missed -> i = skip; hit inner node -> i + 1; hit leaf -> for each of its instances (scene leaves
 * hold one: first = the instance id) transform the ray into object space (unless RT_INST_IDENTITY)
 * and walk that instance's mesh tree with the same loop, testing the triangles of hit leaves; then
 * i = skip. Leaf boxes are tested too (Pseudocode 1 has single-primitive leaves without boxes;
 * ours hold up to 15 triangles or an instance, whose box is cheaper than its contents), so
 * RtTraceStats.boxes == RtTraceStats.nodes. skip indices are absolute within their own tree and
 * the end is skip == the tree's node count (layout.h). Stackless: the only state is i (and j in
 * the mesh tree); after a mesh tree ends, the scene loop continues at the scene leaf's skip.
 *
 * Closest hit: a hit shrinks tmax to its t; of hits at equal t the lowest (inst, prim) wins,
 * whatever the visiting order, because the test accepts t <= tmax (closed) and compares keys on
 * equality. inst is the instance id, or RtTri.inst for an RT_INST_FLAT instance.
 * Any hit: returns at the first triangle hit in [tmin, tmax].
 *
 * A ray with a non-finite origin or direction component, a zero (or all-denormal) direction, or
 * not tmin <= tmax (NaN included) misses everything. An instance whose transform maps the
 * direction to zero is skipped.
 *
 * Statistics: RT_TRAVERSE_STATS (default 1 in both languages; define it to 0 before including
 * this header, or in the GLSL defines, to compile the counters out) counts queries on usable rays,
 * nodes visited (both levels), slab tests and triangle tests into the caller's RtTraceStats (which
 * must be a valid object even when compiled out; it is then not touched).
 *
 * Step log: RT_TRACE_EVENT(kind, tree, node, extra) is invoked at every step (empty by default).
 * kind is an RT_EV_* below; tree is RT_TREE_SCENE for the scene tree or the instance id for its
 * mesh tree; node is the index within that tree; extra is described per kind. To print the path
 * of one pixel's ray from C, define the macro before including this header, e.g.
 *     static int g_log_on;
 *     #define RT_TRACE_EVENT(kind, tree, node, extra) \
 *         do { if (g_log_on) printf("%u %u %u %u\n", kind, tree, node, extra); } while (0)
 *     #include "core/kernels/traverse.h"
 * and set g_log_on around the one call (tests/test_kernels.c does exactly this). */
#ifndef RT_KERNELS_TRAVERSE_H
#define RT_KERNELS_TRAVERSE_H
#include "layout.h"
#include "intersect.h"
#include "xform.h"

#ifndef RT_TRAVERSE_STATS
#define RT_TRAVERSE_STATS 1
#endif
#ifndef RT_TRACE_EVENT
#define RT_TRACE_EVENT(kind, tree, node, extra)
#endif

#define RT_TREE_SCENE RT_INVALID_ID
#define RT_EV_MISS 0u       /* box missed, continue at skip; extra = skip */
#define RT_EV_ENTER 1u      /* inner box hit, continue at node + 1; extra = 0 */
#define RT_EV_LEAF 2u       /* leaf box hit; extra = the leaf word (first << 4 | count) */
#define RT_EV_INSTANCE 3u   /* about to walk a mesh tree (tree = scene); extra = instance id */
#define RT_EV_TRI 4u        /* triangle test (tree = instance); extra = index into the tris */
#define RT_EV_HIT 5u        /* that triangle became the hit; extra = its prim */
#define RT_EV_COUNT 6u

RT_STRUCT_BEGIN(RtRay)
    vec3 org; float tmin;
    vec3 dir; float tmax; /* direction need not be normalised; t in units of dir; closed interval */
RT_STRUCT_END(RtRay)

RT_STRUCT_BEGIN(RtHit)
    float t; float u; float v; /* Embree's convention: p = (1-u-v) v0 + u v1 + v v2 */
    uint prim; uint inst;      /* miss: t = +inf, prim = inst = RT_INVALID_ID */
RT_STRUCT_END(RtHit)

RT_STRUCT_BEGIN(RtTraceStats)
    uint nodes; /* nodes visited (scene tree + mesh trees) */
    uint boxes; /* slab tests */
    uint tris;  /* triangle tests */
    uint rays;  /* queries on usable rays (rt_ray_usable): the traced-ray counts of issue 10 */
RT_STRUCT_END(RtTraceStats)

/* What one query carries from node to node. */
RT_STRUCT_BEGIN(RtTraceState)
    float tmin;
    float tmax; /* ray.tmax, then the closest hit's t */
    RtHit hit;
    bool any;   /* stop at the first hit */
    bool done;
    uint hit_tri;  /* the hit's triangle record and the instance whose walk found it (the */
    uint hit_walk; /* flat pseudo-instance in flat mode): rt_trace_closest refines t from them */
RT_STRUCT_END(RtTraceState)

RT_FN RtRay rt_make_ray(vec3 org, vec3 dir, float tmin, float tmax)
{
    RtRay r;
    r.org = org;
    r.tmin = tmin;
    r.dir = dir;
    r.tmax = tmax;
    return r;
}

RT_FN RtHit rt_miss_hit(void)
{
    RtHit h;
    h.t = rt_inf();
    h.u = 0.0f;
    h.v = 0.0f;
    h.prim = RT_INVALID_ID;
    h.inst = RT_INVALID_ID;
    return h;
}

RT_FN bool rt_v3_finite(vec3 a) { return rt_isfinite(a.x) && rt_isfinite(a.y) && rt_isfinite(a.z); }
RT_FN bool rt_v3_tiny(vec3 a) { return rt_is_tiny(a.x) && rt_is_tiny(a.y) && rt_is_tiny(a.z); }

RT_FN bool rt_ray_usable(RtRay ray)
{
    return rt_v3_finite(ray.org) && rt_v3_finite(ray.dir) && !rt_v3_tiny(ray.dir) &&
           ray.tmin <= ray.tmax;
}

RT_FN void rt_count_node(RT_INOUT(RtTraceStats) stats)
{
#if RT_TRAVERSE_STATS
    RT_DEREF(stats).nodes += 1u;
    RT_DEREF(stats).boxes += 1u;
#else
    RT_UNUSED(stats);
#endif
}
RT_FN void rt_count_ray(RT_INOUT(RtTraceStats) stats)
{
#if RT_TRAVERSE_STATS
    RT_DEREF(stats).rays += 1u;
#else
    RT_UNUSED(stats);
#endif
}
RT_FN void rt_count_tri(RT_INOUT(RtTraceStats) stats)
{
#if RT_TRAVERSE_STATS
    RT_DEREF(stats).tris += 1u;
#else
    RT_UNUSED(stats);
#endif
}

/* The node order a direction walks (rope_order.c): 2 k + (d[k] < 0) for k the largest |d| axis
 * (ties to the lower axis, as rt_ray_prepare's kz), the copy whose near children come first
 * along k. Hosts may group rays by it (cache reuse); hits do not depend on it. */
RT_FN uint rt_dir_order(vec3 d)
{
    vec3 ad = v3_abs(d);
    uint k = 0u;
    if (ad.y > ad.x)
        k = 1u;
    if (ad.z > v3_get(ad, k))
        k = 2u;
    return 2u * k + (v3_get(d, k) < 0.0f ? 1u : 0u);
}

/* The first node of that order's copy: the header's stride apart (0: one order for all rays). */
RT_FN uint rt_ray_order_base(RT_KG kg, RtRayPre r)
{
    return rt_dir_order(r.dir) * RT_HEADER(kg).node_order_stride;
}

RT_FN vec3 rt_node_lo(RtNode n) { return make_vec3(n.bmin[0], n.bmin[1], n.bmin[2]); }
RT_FN vec3 rt_node_hi(RtNode n) { return make_vec3(n.bmax[0], n.bmax[1], n.bmax[2]); }

/* A world point (point = true) or direction into instance inst's object space (xform.h). */
RT_FN vec3 rt_w2o(RT_KG kg, uint inst, vec3 p, bool point)
{
    return rt_inst_to_object(RT_INSTANCE(kg, inst), p, point);
}

/* (inst, prim) lexicographic order: the closest-hit tie rule. */
RT_FN bool rt_key_less(uint inst_a, uint prim_a, uint inst_b, uint prim_b)
{
    return inst_a < inst_b || (inst_a == inst_b && prim_a < prim_b);
}

/* One mesh tree, in the ray space r (the instance's object space). */
RT_FN_FLAT void rt_walk_mesh(RT_KG kg, RtRayPre r, uint inst, RT_INOUT(RtTraceState) st,
                        RT_INOUT(RtTraceStats) stats)
{
    uint base = RT_INSTANCE(kg, inst).node_offset + rt_ray_order_base(kg, r);
    uint count = RT_INSTANCE(kg, inst).node_count;
    uint tri_base = RT_INSTANCE(kg, inst).tri_offset;
    bool per_tri_inst = (RT_INSTANCE(kg, inst).flags & RT_INST_FLAT) != 0u;
    uint j = 0u;
    while (j < count) {
        RtNode n = RT_NODE(kg, base + j);
        RT_NODE_PREFETCH(kg, base + n.skip);
        rt_count_node(stats);
        bool hit = rt_slab(r, rt_node_lo(n), rt_node_hi(n), RT_DEREF(st).tmin, RT_DEREF(st).tmax);
        /* GCC makes this a branch on the box test, and keeps it one on purpose: a branch-free
         * select (tried, with bit masks) puts the whole slab test between a node's
         * load and the next one's, and was 27 % slower on issue 10's random rays than the
         * branch, mispredicted as it is about half the time; a leaf's skip is j + 1 anyway */
        uint next = hit && n.leaf == 0u ? j + 1u : n.skip;
        RT_TRACE_EVENT(hit ? (n.leaf == 0u ? RT_EV_ENTER : RT_EV_LEAF) : RT_EV_MISS, inst, j,
                       hit ? n.leaf : n.skip);
        uint cnt = hit ? n.leaf & RT_LEAF_COUNT_MASK : 0u;
        uint first = n.leaf >> RT_LEAF_COUNT_BITS;
        for (uint k = 0u; k < cnt; k++) {
            uint ti = tri_base + first + k;
            rt_count_tri(stats);
            RT_TRACE_EVENT(RT_EV_TRI, inst, j, ti);
            vec3 v0 = make_vec3(RT_TRI(kg, ti).v0[0], RT_TRI(kg, ti).v0[1], RT_TRI(kg, ti).v0[2]);
            vec3 v1 = make_vec3(RT_TRI(kg, ti).v1[0], RT_TRI(kg, ti).v1[1], RT_TRI(kg, ti).v1[2]);
            vec3 v2 = make_vec3(RT_TRI(kg, ti).v2[0], RT_TRI(kg, ti).v2[1], RT_TRI(kg, ti).v2[2]);
            vec3 tuv = make_vec3(0.0f, 0.0f, 0.0f);
            if (!rt_intersect_tri(r, v0, v1, v2, RT_DEREF(st).tmin, RT_DEREF(st).tmax, RT_REF(tuv)))
                continue;
            uint prim = RT_TRI(kg, ti).prim;
            uint hinst = per_tri_inst ? RT_TRI(kg, ti).inst : inst;
            /* t <= tmax is guaranteed; at t == tmax the lower key wins (the first hit at
             * t == ray.tmax is taken because a miss carries the largest key) */
            if (tuv.x < RT_DEREF(st).tmax ||
                rt_key_less(hinst, prim, RT_DEREF(st).hit.inst, RT_DEREF(st).hit.prim)) {
                RT_TRACE_EVENT(RT_EV_HIT, inst, j, prim);
                RT_DEREF(st).tmax = tuv.x;
                RT_DEREF(st).hit.t = tuv.x;
                RT_DEREF(st).hit.u = tuv.y;
                RT_DEREF(st).hit.v = tuv.z;
                RT_DEREF(st).hit.prim = prim;
                RT_DEREF(st).hit.inst = hinst;
                RT_DEREF(st).hit_tri = ti;
                RT_DEREF(st).hit_walk = inst;
                if (RT_DEREF(st).any) {
                    RT_DEREF(st).done = true;
                    return;
                }
            }
        }
        j = next;
    }
}

RT_FN_DISPATCH RtTraceState rt_trace_query(RT_KG kg, RtRay ray, bool any, RT_INOUT(RtTraceStats) stats)
{
    RtTraceState st;
    st.tmin = ray.tmin;
    st.tmax = ray.tmax;
    st.hit = rt_miss_hit();
    st.any = any;
    st.done = false;
    st.hit_tri = 0u;
    st.hit_walk = 0u;
    if (!rt_ray_usable(ray))
        return st;
    rt_count_ray(stats);
    RtRayPre wr = rt_ray_prepare(ray.org, ray.dir);
    uint sbase = RT_HEADER(kg).scene_node_offset + rt_ray_order_base(kg, wr);
    uint scount = RT_HEADER(kg).scene_node_count;
    uint i = 0u;
    while (i < scount) {
        RtNode n = RT_NODE(kg, sbase + i);
        rt_count_node(stats);
        if (!rt_slab(wr, rt_node_lo(n), rt_node_hi(n), st.tmin, st.tmax)) {
            RT_TRACE_EVENT(RT_EV_MISS, RT_TREE_SCENE, i, n.skip);
            i = n.skip;
            continue;
        }
        if (n.leaf == 0u) {
            RT_TRACE_EVENT(RT_EV_ENTER, RT_TREE_SCENE, i, 0u);
            i = i + 1u;
            continue;
        }
        RT_TRACE_EVENT(RT_EV_LEAF, RT_TREE_SCENE, i, n.leaf);
        uint first = n.leaf >> RT_LEAF_COUNT_BITS;
        uint cnt = n.leaf & RT_LEAF_COUNT_MASK;
        for (uint k = 0u; k < cnt; k++) {
            uint inst = first + k;
            RT_TRACE_EVENT(RT_EV_INSTANCE, RT_TREE_SCENE, i, inst);
            if ((RT_INSTANCE(kg, inst).flags & RT_INST_IDENTITY) != 0u) {
                rt_walk_mesh(kg, wr, inst, RT_REF(st), stats);
            } else {
                /* t is preserved: the direction is mapped linearly, not renormalised */
                vec3 od = rt_w2o(kg, inst, ray.dir, false);
                if (rt_v3_tiny(od))
                    continue;
                RtRayPre orr = rt_ray_prepare(rt_w2o(kg, inst, ray.org, true), od);
                rt_walk_mesh(kg, orr, inst, RT_REF(st), stats);
            }
            if (st.done)
                return st;
        }
        i = n.skip;
    }
    return st;
}

/* rt_inst_refine_t on triangle record ti, found by the walk of instance inst at float t. */
RT_FN float rt_refine_hit_t(RT_KG kg, RtRay ray, uint inst, uint ti, float t)
{
    vec3 v0 = make_vec3(RT_TRI(kg, ti).v0[0], RT_TRI(kg, ti).v0[1], RT_TRI(kg, ti).v0[2]);
    vec3 v1 = make_vec3(RT_TRI(kg, ti).v1[0], RT_TRI(kg, ti).v1[1], RT_TRI(kg, ti).v1[2]);
    vec3 v2 = make_vec3(RT_TRI(kg, ti).v2[0], RT_TRI(kg, ti).v2[1], RT_TRI(kg, ti).v2[2]);
    return rt_inst_refine_t(RT_INSTANCE(kg, inst), ray.org, ray.dir, v0, v1, v2, t, ray.tmin, ray.tmax);
}

RT_FN RtHit rt_trace_closest(RT_KG kg, RtRay ray, RT_INOUT(RtTraceStats) stats)
{
    RtTraceState st = rt_trace_query(kg, ray, false, stats);
    if (st.hit.prim != RT_INVALID_ID) /* grazing hits: t in double (xform.h) */
        st.hit.t = rt_refine_hit_t(kg, ray, st.hit_walk, st.hit_tri, st.hit.t);
    return st.hit;
}

RT_FN bool rt_trace_any(RT_KG kg, RtRay ray, RT_INOUT(RtTraceStats) stats)
{
    RtTraceState st = rt_trace_query(kg, ray, true, stats);
    return st.done;
}

#endif
