/* stack_traversal.c - the baseline roping is judged against (issue 10): an ordered traversal with
 * a stack, near child first by the children's slab entry distances, over the same trees (the
 * builder's node order: inner node i has children i + 1 and nodes[i + 1].skip), with the same
 * slab and triangle tests and the same closest-hit tie rule as traverse.h. A box is tested when
 * its parent is entered (two per inner node, like the roped walk's visits); a popped box whose
 * entry lies beyond the current closest hit is re-tested with rt_slab (the entry distance is
 * unpadded; the padded test decides, so no hit is lost). Built and run by stack_traversal.sh.
 *
 * --parent: instead, Hapala et al.'s stackless traversal ("Efficient Stack-less BVH Traversal for
 * Ray Tracing", SCCG 2011): parent and sibling links per node and a three-state walk (from the
 * parent, from the sibling, from a child) that visits the near child first; near is by the ray's
 * sign along the node's split axis (the axis of the largest distance between the children's box
 * centres, computed here once per node), the order the paper's axis-ordered children give.
 *
 * usage: stack_traversal SCENE RAYS [--flatten] [--parent]  -> one line: rays, hits, ms, Mrays/s,
 * boxes/ray, and whether every hit equals the roped traversal's (rt_trace_closest, fixed order;
 * both refine a grazing hit's t the same way). */
#include "core/rt_accel.h"
#include "io/rt_io.h"
#include "core/kernels/traverse.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <math.h>

typedef struct entry {
    uint32_t node;
    float tnear;
} entry;

static float slab_near(RtRayPre r, const RtNode *n)
{
    vec2 sx = rt_slab_axis(n->bmin[0], n->bmax[0], r.org.x, r.dir.x, r.inv.x, r.zero_axis);
    vec2 sy = rt_slab_axis(n->bmin[1], n->bmax[1], r.org.y, r.dir.y, r.inv.y, r.zero_axis);
    vec2 sz = rt_slab_axis(n->bmin[2], n->bmax[2], r.org.z, r.dir.z, r.inv.z, r.zero_axis);
    return rt_maxf(rt_maxf(sx.x, sy.x), sz.x);
}

static int test_box(RtRayPre r, const RtNode *n, const RtTraceState *st, uint64_t *boxes)
{
    ++*boxes;
    return rt_slab(r, rt_node_lo(*n), rt_node_hi(*n), st->tmin, st->tmax);
}

/* One tree [base, base + count); leaf(k) handles a leaf's word. */
static void walk(const RtKernelData *kg, RtRayPre r, uint32_t base, RtTraceState *st, uint64_t *boxes, int scene,
                 RtRay ray, uint32_t inst);

static void leaf_tris(const RtKernelData *kg, RtRayPre r, uint32_t inst, uint32_t word, RtTraceState *st)
{
    uint32_t tri_base = kg->instances[inst].tri_offset;
    int per_tri = (kg->instances[inst].flags & RT_INST_FLAT) != 0;
    for (uint32_t k = 0; k < (word & RT_LEAF_COUNT_MASK); ++k) {
        const RtTri *t = &kg->tris[tri_base + (word >> RT_LEAF_COUNT_BITS) + k];
        vec3 tuv;
        if (!rt_intersect_tri(r, make_vec3(t->v0[0], t->v0[1], t->v0[2]), make_vec3(t->v1[0], t->v1[1], t->v1[2]),
                              make_vec3(t->v2[0], t->v2[1], t->v2[2]), st->tmin, st->tmax, &tuv))
            continue;
        uint32_t hinst = per_tri ? t->inst : inst;
        if (tuv.x < st->tmax || rt_key_less(hinst, t->prim, st->hit.inst, st->hit.prim)) {
            st->tmax = st->hit.t = tuv.x;
            st->hit.u = tuv.y;
            st->hit.v = tuv.z;
            st->hit.prim = t->prim;
            st->hit.inst = hinst;
            st->hit_tri = tri_base + (word >> RT_LEAF_COUNT_BITS) + k;
            st->hit_walk = inst;
        }
    }
}

/* Hapala et al.'s links, over kg's whole node array (every tree: the scene tree and each mesh
 * tree, in the builder's order, so inner node i has children i + 1 and nodes[i + 1].skip). */
static uint32_t *g_parent, *g_sib;
static uint8_t *g_axis, *g_left_low; /* split axis; 1: the left child's centre is the lower on it */

static void link_tree(const RtNode *all, uint32_t base, uint32_t count)
{
    const RtNode *nodes = all + base;
    g_parent[base] = UINT32_MAX;
    for (uint32_t i = 0; i < count; ++i) {
        if (nodes[i].leaf)
            continue;
        uint32_t l = i + 1, r = nodes[l].skip;
        g_parent[base + l] = g_parent[base + r] = i;
        g_sib[base + l] = r;
        g_sib[base + r] = l;
        float best = -1.0f;
        for (uint8_t a = 0; a < 3; ++a) {
            float cl = nodes[l].bmin[a] + nodes[l].bmax[a], cr = nodes[r].bmin[a] + nodes[r].bmax[a];
            if (fabsf(cl - cr) > best) {
                best = fabsf(cl - cr);
                g_axis[base + i] = a;
                g_left_low[base + i] = cl <= cr;
            }
        }
    }
}

static uint32_t near_child(const RtNode *nodes, uint32_t base, uint32_t i, RtRayPre r)
{
    uint32_t l = i + 1, rr = nodes[l].skip;
    int pos = v3_get(r.dir, g_axis[base + i]) >= 0.0f;
    return pos == g_left_low[base + i] ? l : rr;
}

static void walk_parent(const RtKernelData *kg, RtRayPre r, uint32_t base, RtTraceState *st, uint64_t *boxes,
                        int scene, RtRay ray);

static void leaf(const RtKernelData *kg, RtRayPre r, const RtNode *n, RtTraceState *st, uint64_t *boxes, int scene,
                 RtRay ray, uint32_t inst)
{
    if (!scene) {
        leaf_tris(kg, r, inst, n->leaf, st);
        return;
    }
    uint32_t i = n->leaf >> RT_LEAF_COUNT_BITS;
    const RtInstance *in = &kg->instances[i];
    if (in->flags & RT_INST_IDENTITY) {
        walk_parent(kg, r, in->node_offset, st, boxes, 0, ray);
    } else {
        vec3 od = rt_w2o(kg, i, ray.dir, false);
        if (!rt_v3_tiny(od))
            walk_parent(kg, rt_ray_prepare(rt_w2o(kg, i, ray.org, true), od), in->node_offset, st, boxes, 0, ray);
    }
}

/* The mesh tree's instance, for its triangles' hit ids: the walk of instance i starts at its
 * node_offset, and the mesh trees of instances sharing a mesh are one tree, so the instance is
 * passed down through g_inst. */
static uint32_t g_inst;

static void walk_parent(const RtKernelData *kg, RtRayPre r, uint32_t base, RtTraceState *st, uint64_t *boxes,
                        int scene, RtRay ray)
{
    enum { FROM_PARENT, FROM_SIBLING, FROM_CHILD };
    const RtNode *nodes = kg->nodes + base;
    uint32_t inst = g_inst;
    if (!test_box(r, &nodes[0], st, boxes))
        return;
    if (nodes[0].leaf) {
        if (scene)
            g_inst = nodes[0].leaf >> RT_LEAF_COUNT_BITS;
        leaf(kg, r, &nodes[0], st, boxes, scene, ray, inst);
        return;
    }
    uint32_t c = near_child(nodes, base, 0, r);
    int state = FROM_PARENT;
    for (;;) {
        if (state == FROM_CHILD) {
            if (c == 0)
                return;
            uint32_t p = g_parent[base + c];
            if (c == near_child(nodes, base, p, r)) {
                c = g_sib[base + c];
                state = FROM_SIBLING;
            } else {
                c = p;
            }
            continue;
        }
        int hit = test_box(r, &nodes[c], st, boxes);
        if (hit && !nodes[c].leaf) {
            c = near_child(nodes, base, c, r);
            state = FROM_PARENT;
            continue;
        }
        if (hit) {
            if (scene)
                g_inst = nodes[c].leaf >> RT_LEAF_COUNT_BITS;
            leaf(kg, r, &nodes[c], st, boxes, scene, ray, inst);
        }
        if (state == FROM_PARENT) {
            c = g_sib[base + c];
            state = FROM_SIBLING;
        } else {
            c = g_parent[base + c];
            state = FROM_CHILD;
        }
    }
}

static void walk(const RtKernelData *kg, RtRayPre r, uint32_t base, RtTraceState *st, uint64_t *boxes, int scene,
                 RtRay ray, uint32_t inst)
{
    entry stack[128];
    int sp = 0;
    const RtNode *nodes = kg->nodes + base;
    if (!test_box(r, &nodes[0], st, boxes))
        return;
    stack[sp++] = (entry){0, slab_near(r, &nodes[0])};
    while (sp) {
        entry e = stack[--sp];
        const RtNode *n = &nodes[e.node];
        if (e.tnear > st->tmax && !rt_slab(r, rt_node_lo(*n), rt_node_hi(*n), st->tmin, st->tmax))
            continue;
        if (n->leaf) {
            if (!scene) {
                leaf_tris(kg, r, inst, n->leaf, st);
                continue;
            }
            uint32_t i = n->leaf >> RT_LEAF_COUNT_BITS;
            const RtInstance *in = &kg->instances[i];
            if (in->flags & RT_INST_IDENTITY) {
                walk(kg, r, in->node_offset, st, boxes, 0, ray, i);
            } else {
                vec3 od = rt_w2o(kg, i, ray.dir, false);
                if (rt_v3_tiny(od))
                    continue;
                walk(kg, rt_ray_prepare(rt_w2o(kg, i, ray.org, true), od), in->node_offset, st, boxes, 0, ray, i);
            }
            continue;
        }
        uint32_t l = e.node + 1, rr = nodes[l].skip;
        int hl = test_box(r, &nodes[l], st, boxes), hr = test_box(r, &nodes[rr], st, boxes);
        float tl = hl ? slab_near(r, &nodes[l]) : 0.0f, tr = hr ? slab_near(r, &nodes[rr]) : 0.0f;
        if (hl && hr) {
            int lf = tl <= tr;
            if (sp + 2 > 128)
                abort(); /* deeper than any tree here */
            stack[sp++] = lf ? (entry){rr, tr} : (entry){l, tl};
            stack[sp++] = lf ? (entry){l, tl} : (entry){rr, tr};
        } else if (hl || hr) {
            stack[sp++] = hl ? (entry){l, tl} : (entry){rr, tr};
        }
    }
}

static RtHit trace_stack(const RtKernelData *kg, RtRay ray, uint64_t *boxes, int parent)
{
    RtTraceState st;
    st.tmin = ray.tmin;
    st.tmax = ray.tmax;
    st.hit = rt_miss_hit();
    st.any = false;
    st.done = false;
    st.hit_tri = st.hit_walk = 0;
    if (rt_ray_usable(ray) && kg->header.scene_node_count) {
        if (parent)
            walk_parent(kg, rt_ray_prepare(ray.org, ray.dir), kg->header.scene_node_offset, &st, boxes, 1, ray);
        else
            walk(kg, rt_ray_prepare(ray.org, ray.dir), kg->header.scene_node_offset, &st, boxes, 1, ray, 0);
    }
    if (st.hit.prim != RT_INVALID_ID) /* as rt_trace_closest */
        st.hit.t = rt_refine_hit_t(kg, ray, st.hit_walk, st.hit_tri, st.hit.t);
    return st.hit;
}

static double now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e3 + (double)t.tv_nsec * 1e-6;
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: stack_traversal SCENE RAYS [--flatten] [--parent]\n");
        return 2;
    }
    int flatten = 0, parent = 0;
    for (int a = 3; a < argc; ++a) {
        if (strcmp(argv[a], "--flatten") == 0) {
            flatten = 1;
        } else if (strcmp(argv[a], "--parent") == 0) {
            parent = 1;
        } else {
            fprintf(stderr, "stack_traversal: unknown option %s\n", argv[a]);
            return 2;
        }
    }
    rt_scene *scene = NULL;
    if (rt_scene_load(argv[1], &scene) != RT_OK) {
        fprintf(stderr, "stack_traversal: %s\n", rt_last_error());
        return 2;
    }
    rt_accel_desc d;
    memset(&d, 0, sizeof d);
    d.flatten = flatten ? RT_FLATTEN_ON : RT_FLATTEN_AUTO;
    d.build.builder = RT_BUILDER_PLOC; /* the CLI's default tree: ploc, leaves of up to 4 */
    d.build = rt_build_desc_defaults(d.build);
    d.rope_order = RT_ROPE_FIXED;
    rt_accel *acc = NULL;
    if (rt_accel_build(scene, &d, &acc) != RT_OK) {
        fprintf(stderr, "stack_traversal: %s\n", rt_last_error());
        return 2;
    }
    FILE *f = fopen(argv[2], "rb");
    if (!f) {
        fprintf(stderr, "stack_traversal: %s: cannot open\n", argv[2]);
        return 2;
    }
    fseek(f, 0, SEEK_END);
    size_t n = (size_t)ftell(f) / 32;
    rewind(f);
    float *raw = malloc(n * 32 + 1);
    RtRay *rays = malloc(n * sizeof *rays + 1);
    RtHit *hits = malloc(n * sizeof *hits + 1);
    if (!raw || !rays || !hits || fread(raw, 32, n, f) != n)
        return 2;
    fclose(f);
    for (size_t i = 0; i < n; ++i) {
        const float *v = raw + 8 * i;
        rays[i] = rt_make_ray(make_vec3(v[0], v[1], v[2]), make_vec3(v[3], v[4], v[5]), v[6], v[7]);
    }
    RtKernelData kd = rt_accel_kernel_data(acc);
    g_parent = malloc(acc->num_nodes * sizeof *g_parent + 1);
    g_sib = malloc(acc->num_nodes * sizeof *g_sib + 1);
    g_axis = calloc(acc->num_nodes + 1, 1);
    g_left_low = calloc(acc->num_nodes + 1, 1);
    if (!g_parent || !g_sib || !g_axis || !g_left_low)
        return 2;
    link_tree(acc->nodes, acc->header.scene_node_offset, acc->header.scene_node_count);
    for (uint32_t m = 0; m < acc->num_meshes; ++m)
        if (acc->meshes[m].node_count)
            link_tree(acc->nodes, acc->meshes[m].node_offset, acc->meshes[m].node_count);
    uint64_t boxes = 0;
    double t0 = now_ms();
    for (size_t i = 0; i < n; ++i)
        hits[i] = trace_stack(&kd, rays[i], &boxes, parent);
    double ms = now_ms() - t0;
    size_t nhit = 0, differ = 0;
    RtTraceStats st = {0, 0, 0, 0};
    for (size_t i = 0; i < n; ++i) {
        RtHit h = rt_trace_closest(&kd, rays[i], &st);
        nhit += hits[i].prim != RT_INVALID_ID;
        differ += memcmp(&h, &hits[i], sizeof h) != 0;
    }
    printf("rays %zu, hits %zu, %s (one thread), %.3f ms, %.3f Mrays/s, %.2f boxes/ray; roped fixed "
           "order %.2f nodes/ray; %zu hits differ from the roped traversal's\n",
           n, nhit, parent ? "parent-pointer stackless (Hapala)" : "stack ordered", ms, ms > 0 ? (double)n / ms * 1e-3 : 0.0, (double)boxes / (double)n,
           (double)st.nodes / (double)n, differ);
    free(raw);
    free(rays);
    free(hits);
    rt_accel_release(acc);
    rt_scene_release(scene);
    return differ != 0;
}
