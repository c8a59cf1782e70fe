/* accel.c - the two-level roped BVH (Section 3.2): one object-space tree per unique mesh (the
 * per-model pool, built once) and one scene tree over instances (rebuilt per frame), all in one
 * RtNode array, or one world-space tree when flattened.
 *
 * Pool layout: the mesh trees in mesh order, then the scene tree; RtTri in each mesh tree's leaf
 * order, mesh after mesh, so a leaf's range is relative to its mesh's tri_offset. A mesh whose
 * triangles were all dropped has node_count 0; its instances stay in the instance array but are
 * left out of the scene tree.
 * Dropped triangles: a vertex not finite, or zero area by an exact cross product of the float
 * edges (v1 - v0, v2 - v0 rounded to float; their products are exact in double, so a component
 * is zero exactly when its two products are equal). An edge that overflows counts as non-finite.
 * Mesh trees (and the flat tree) have leaves of up to desc.max_leaf triangles (rt_rope_link_leaves).
 * Scene tree: a leaf per instance (count 1, first = instance id); its box is the world AABB of
 * the mesh tree's root box (8 corners transformed in double) rounded outward to float, and its
 * centroid the box centre.
 * Flat mode: one tree over every instance's triangles transformed to world space in double and
 * rounded to nearest float (identity instances are copied bit for bit). A triangle is dropped
 * when its object-space form is (the same set as two-level mode) or its world-space form became
 * degenerate or non-finite by the rounding; dropped_tris counts instanced triangles there. RtTri.inst is the
 * instance id; the real instances keep their transforms and materials (for shading) but own no
 * nodes (node_offset = node_count = tri_offset = 0); instances[num real] is the pseudo-instance
 * (RT_INST_FLAT | RT_INST_IDENTITY, mesh = RT_INVALID_ID) holding the world tree, and the scene
 * tree is one leaf pointing at it. accel->num_instances counts the array (real + 1 in flat
 * mode); header.num_instances counts the real ones. */
#include "rt_accel.h"
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <time.h>

static double rt_now_us(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e6 + (double)t.tv_nsec * 1e-3;
}

static const char *rt_src(const rt_scene *scene)
{
    return scene->source ? scene->source : "scene";
}

/* Builder input arrays for up to cap primitives. */
typedef struct rt_prims {
    float *bmin, *bmax, *centroid;
    uint32_t count;
} rt_prims;

static rt_status rt_prims_alloc(rt_prims *p, uint32_t cap)
{
    size_t n = 3 * (size_t)(cap ? cap : 1);
    p->bmin = malloc(n * sizeof(float));
    p->bmax = malloc(n * sizeof(float));
    p->centroid = malloc(n * sizeof(float));
    p->count = 0;
    if (!p->bmin || !p->bmax || !p->centroid)
        return rt_fail(RT_ERR_RUNTIME, "accel: out of memory for %u primitives", cap);
    return RT_OK;
}

static void rt_prims_free(rt_prims *p)
{
    free(p->bmin);
    free(p->bmax);
    free(p->centroid);
    memset(p, 0, sizeof *p);
}

static void rt_prims_add_tri(rt_prims *p, const float v[9])
{
    uint32_t i = p->count++;
    for (int a = 0; a < 3; ++a) {
        float x = v[a], y = v[3 + a], z = v[6 + a];
        p->bmin[3 * (size_t)i + a] = fminf(x, fminf(y, z));
        p->bmax[3 * (size_t)i + a] = fmaxf(x, fmaxf(y, z));
        p->centroid[3 * (size_t)i + a] = (float)(((double)x + (double)y + (double)z) / 3.0);
    }
}

int rt_tri_keep(const float v[9])
{
    for (int k = 0; k < 9; ++k)
        if (!isfinite(v[k]))
            return 0;
    float e1[3], e2[3];
    for (int a = 0; a < 3; ++a) {
        e1[a] = v[3 + a] - v[a];
        e2[a] = v[6 + a] - v[a];
        if (!isfinite(e1[a]) || !isfinite(e2[a]))
            return 0;
    }
    return (double)e1[1] * e2[2] != (double)e1[2] * e2[1] || (double)e1[2] * e2[0] != (double)e1[0] * e2[2] ||
           (double)e1[0] * e2[1] != (double)e1[1] * e2[0];
}

static rt_status rt_mesh_tri(const rt_scene *scene, uint32_t mi, uint32_t t, float v[9])
{
    const rt_mesh *m = &scene->meshes[mi];
    for (int k = 0; k < 3; ++k) {
        uint32_t idx = m->indices[3 * (size_t)t + k];
        if (idx >= m->num_vertices)
            return rt_fail(RT_ERR_INPUT, "%s: mesh %u triangle %u: vertex index %u out of %u vertices", rt_src(scene),
                           mi, t, idx, m->num_vertices);
        memcpy(v + 3 * k, m->positions + 3 * (size_t)idx, 3 * sizeof(float));
    }
    return RT_OK;
}

/* Build and rope one tree; max_leaf: the leaf size (the scene tree's leaves hold one instance). */
static rt_status rt_accel_tree(const rt_prims *p, const rt_build_desc *desc, uint32_t max_leaf, RtNode **nodes,
                               uint32_t *nn, uint32_t **order)
{
    rt_build_input in = {p->count, p->bmin, p->bmax, p->centroid};
    rt_bvh bvh;
    rt_status st = rt_build(&in, desc, &bvh);
    if (st != RT_OK)
        return st;
    st = rt_rope_link_leaves(&bvh, max_leaf, nodes, nn, order);
    rt_bvh_free(&bvh);
    return st;
}

/* Append n nodes to the pool. */
static rt_status rt_accel_append_nodes(rt_accel *a, const RtNode *nodes, uint32_t n)
{
    if (n == 0)
        return RT_OK;
    if ((uint64_t)a->num_nodes + n > UINT32_MAX)
        return rt_fail(RT_ERR_INPUT, "accel: more than 2^32 nodes");
    RtNode *grown = realloc(a->nodes, ((size_t)a->num_nodes + n) * sizeof *grown);
    if (!grown)
        return rt_fail(RT_ERR_RUNTIME, "accel: out of memory for %u nodes", a->num_nodes + n);
    a->nodes = grown;
    memcpy(a->nodes + a->num_nodes, nodes, (size_t)n * sizeof *nodes);
    a->num_nodes += n;
    return RT_OK;
}

static int rt_is_identity(const double m[12])
{
    static const double id[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    for (int k = 0; k < 12; ++k)
        if (m[k] != id[k])
            return 0;
    return 1;
}

static int rt_transform_finite(const rt_instance *in)
{
    for (int k = 0; k < 12; ++k)
        if (!isfinite(in->object_to_world[k]) || !isfinite(in->world_to_object[k]))
            return 0;
    return 1;
}

static void rt_xform(const double m[12], const double p[3], double out[3])
{
    for (int r = 0; r < 3; ++r)
        out[r] = m[4 * r] * p[0] + m[4 * r + 1] * p[1] + m[4 * r + 2] * p[2] + m[4 * r + 3];
}

static float rt_round_down(double d)
{
    float f = (float)d;
    return (double)f > d ? nextafterf(f, -INFINITY) : f;
}

static float rt_round_up(double d)
{
    float f = (float)d;
    return (double)f < d ? nextafterf(f, INFINITY) : f;
}

void rt_instance_pack_transform(RtInstance *dst, const double object_to_world[12], const double world_to_object[12])
{
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 4; ++c)
            dst->object_to_world[4 * r + c] = (float)object_to_world[4 * r + c];
        for (int c = 0; c < 3; ++c) {
            dst->inv_linear[3 * r + c] = (float)world_to_object[4 * r + c];
            dst->inv_linear_lo[3 * r + c] =
                (float)(world_to_object[4 * r + c] - (double)dst->inv_linear[3 * r + c]);
        }
        /* exact in double: T and fl(T) share their leading bits */
        dst->t_lo[r] = (float)(object_to_world[4 * r + 3] - (double)dst->object_to_world[4 * r + 3]);
    }
}

static void rt_fill_instance(RtInstance *dst, const rt_instance *src)
{
    memset(dst, 0, sizeof *dst);
    rt_instance_pack_transform(dst, src->object_to_world, src->world_to_object);
    dst->material_offset = src->material_offset;
    dst->mesh = src->mesh;
    dst->flags = rt_is_identity(src->object_to_world) ? RT_INST_IDENTITY : 0u;
}

/* The scene tree's box of instance i (its mesh root's box in world space, widened for the
 * kernels' transform error) and its centroid: 0, 1 when the instance's mesh has no tree (not in
 * the scene tree), or -1 with the error recorded when the bounds overflow float. */
static int rt_instance_box(const rt_accel *a, const rt_scene *scene, uint32_t i, float bmin[3], float bmax[3],
                           float centroid[3])
{
    const rt_instance *inst = &scene->instances[i];
    const rt_accel_mesh *am = &a->meshes[inst->mesh];
    if (am->node_count == 0)
        return 1;
    const RtNode *root = &a->nodes[am->node_offset];
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int c = 0; c < 8; ++c) {
        double q[3] = {(c & 1) ? root->bmax[0] : root->bmin[0], (c & 2) ? root->bmax[1] : root->bmin[1],
                       (c & 4) ? root->bmax[2] : root->bmin[2]}, w[3];
        rt_xform(inst->object_to_world, q, w);
        /* comparisons, not fmin / fmax: those are libm calls here (12 % of a refit), and the
         * transform is finite (rt_accel_check_scene) */
        for (int k = 0; k < 3; ++k) {
            lo[k] = w[k] < lo[k] ? w[k] : lo[k];
            hi[k] = w[k] > hi[k] ? w[k] : hi[k];
        }
    }
    /* The kernels test the mesh tree with L^-1 ((o - T_hi) - T_lo), which is the world ray
     * moved by up to |L| (6u |L^-1| |o - T| + 4u t |L^-1| |d|) (xform.h). The t part is
     * inside the slab test's widening (288u of the box's kz reach in t, which bounds |t| of
     * any exact hit: 6.4u of it for kappa = max row of |L| |L^-1| up to 1.6, intersect.h);
     * the |o - T| part, for a ray that reaches the box (|o - T| <= R + t |d|, R = the box's
     * reach from T), is this widening, 2^-20 kappa R = 16u kappa R: a box never culls a hit
     * its instance's mesh tree reports. */
    double kappa = 0, reach = 0;
    for (int r = 0; r < 3; ++r) {
        double row = 0;
        for (int c = 0; c < 3; ++c)
            for (int m = 0; m < 3; ++m)
                row += fabs(inst->object_to_world[4 * r + m]) * fabs(inst->world_to_object[4 * m + c]);
        kappa = fmax(kappa, row);
        reach = fmax(reach, fmax(fabs(lo[r] - inst->object_to_world[4 * r + 3]),
                                 fabs(hi[r] - inst->object_to_world[4 * r + 3])));
    }
    double widen = rt_is_identity(inst->object_to_world) ? 0.0 : 0x1p-20 * kappa * reach * sqrt(3.0);
    for (int k = 0; k < 3; ++k) {
        bmin[k] = rt_round_down(lo[k] - widen);
        bmax[k] = rt_round_up(hi[k] + widen);
        if (!isfinite(bmin[k]) || !isfinite(bmax[k])) {
            rt_fail(RT_ERR_INPUT, "%s: instance %u's world bounds overflow float", rt_src(scene), i);
            return -1;
        }
        centroid[k] = (float)(0.5 * (lo[k] + hi[k]));
    }
    return 0;
}

/* The scene tree over the instances (two-level mode), appended at the end of the pool. */
static rt_status rt_accel_scene_tree(rt_accel *a, const rt_scene *scene, const rt_build_desc *desc)
{
    double t0 = rt_now_us();
    uint32_t n = scene->num_instances;
    rt_prims p = {0};
    uint32_t *ids = malloc((size_t)(n ? n : 1) * sizeof *ids);
    rt_status st = ids ? rt_prims_alloc(&p, n) : rt_fail(RT_ERR_RUNTIME, "accel: out of memory");
    RtNode *nodes = NULL;
    uint32_t nn = 0, *order = NULL;
    if (st != RT_OK)
        goto done;
    for (uint32_t i = 0; i < n; ++i) {
        uint32_t j = p.count;
        int r = rt_instance_box(a, scene, i, p.bmin + 3 * (size_t)j, p.bmax + 3 * (size_t)j, p.centroid + 3 * (size_t)j);
        if (r < 0) {
            st = RT_ERR_INPUT;
            goto done;
        }
        if (r > 0)
            continue;
        p.count++;
        ids[j] = i;
    }
    st = rt_accel_tree(&p, desc, 1, &nodes, &nn, &order);
    if (st != RT_OK)
        goto done;
    for (uint32_t i = 0; i < nn; ++i)
        if (nodes[i].leaf)
            nodes[i].leaf = (ids[order[nodes[i].leaf >> RT_LEAF_COUNT_BITS]] << RT_LEAF_COUNT_BITS) | 1u;
    a->header.scene_node_offset = a->num_nodes;
    a->header.scene_node_count = nn;
    st = rt_accel_append_nodes(a, nodes, nn);
    if (st != RT_OK)
        goto done;
    rt_bvh_eval(nodes, nn, &a->scene_stats);
    a->scene_built_sah = a->scene_stats.sah;
done:
    free(nodes);
    free(order);
    free(ids);
    rt_prims_free(&p);
    a->scene_build_us = rt_now_us() - t0;
    return st;
}

/* The per-mesh pool (two-level mode). */
static rt_status rt_accel_pool(rt_accel *a, const rt_scene *scene, const rt_build_desc *desc)
{
    uint64_t total = 0;
    uint32_t maxt = 0;
    for (uint32_t m = 0; m < scene->num_meshes; ++m) {
        total += scene->meshes[m].num_tris;
        if (scene->meshes[m].num_tris > maxt)
            maxt = scene->meshes[m].num_tris;
    }
    if (total > RT_LEAF_MAX_FIRST)
        return rt_fail(RT_ERR_INPUT, "%s: %llu triangles is more than the node layout holds", rt_src(scene),
                       (unsigned long long)total);
    a->num_meshes = scene->num_meshes;
    a->meshes = calloc(a->num_meshes ? a->num_meshes : 1, sizeof *a->meshes);
    a->tris = malloc((size_t)(total ? total : 1) * sizeof *a->tris);
    uint32_t *kept = malloc((size_t)(maxt ? maxt : 1) * sizeof *kept);
    rt_prims p = {0};
    rt_status st = a->meshes && a->tris && kept ? rt_prims_alloc(&p, maxt)
                                                : rt_fail(RT_ERR_RUNTIME, "accel: out of memory for %llu triangles",
                                                          (unsigned long long)total);
    for (uint32_t mi = 0; mi < scene->num_meshes && st == RT_OK; ++mi) {
        const rt_mesh *m = &scene->meshes[mi];
        p.count = 0;
        for (uint32_t t = 0; t < m->num_tris; ++t) {
            float v[9];
            if ((st = rt_mesh_tri(scene, mi, t, v)) != RT_OK)
                break;
            if (!rt_tri_keep(v)) {
                ++a->dropped_tris;
                continue;
            }
            kept[p.count] = t;
            rt_prims_add_tri(&p, v);
        }
        if (st != RT_OK)
            break;
        RtNode *nodes = NULL;
        uint32_t nn = 0, *order = NULL;
        double t0 = rt_now_us();
        st = rt_accel_tree(&p, desc, desc->max_leaf, &nodes, &nn, &order);
        rt_accel_mesh *am = &a->meshes[mi];
        am->build_us = rt_now_us() - t0;
        am->node_offset = a->num_nodes;
        am->node_count = nn;
        am->tri_offset = a->num_tris;
        am->tri_count = p.count;
        if (st == RT_OK)
            st = rt_accel_append_nodes(a, nodes, nn);
        if (st == RT_OK) {
            for (uint32_t k = 0; k < p.count; ++k) {
                uint32_t prim = kept[order[k]];
                RtTri *tri = &a->tris[a->num_tris++];
                float v[9];
                rt_mesh_tri(scene, mi, prim, v);
                memcpy(tri->v0, v, sizeof tri->v0);
                memcpy(tri->v1, v + 3, sizeof tri->v1);
                memcpy(tri->v2, v + 6, sizeof tri->v2);
                tri->prim = prim;
                tri->inst = RT_INVALID_ID;
                tri->submesh = m->tri_submesh ? m->tri_submesh[prim] : 0u;
            }
            rt_bvh_eval(nodes, nn, &am->stats);
            am->built_sah = am->stats.sah;
        }
        free(nodes);
        free(order);
    }
    free(kept);
    rt_prims_free(&p);
    return st;
}

/* The single-level world-space tree (flat mode). */
static rt_status rt_accel_flat(rt_accel *a, const rt_scene *scene, const rt_build_desc *desc)
{
    uint64_t total = 0;
    for (uint32_t i = 0; i < scene->num_instances; ++i)
        total += scene->meshes[scene->instances[i].mesh].num_tris;
    if (total > RT_LEAF_MAX_FIRST)
        return rt_fail(RT_ERR_INPUT, "%s: %llu instanced triangles is more than the node layout holds",
                       rt_src(scene), (unsigned long long)total);
    a->num_meshes = 1;
    a->meshes = calloc(1, sizeof *a->meshes);
    a->tris = malloc((size_t)(total ? total : 1) * sizeof *a->tris);
    float *world = malloc(9 * (size_t)(total ? total : 1) * sizeof *world);
    uint32_t *src = malloc(2 * (size_t)(total ? total : 1) * sizeof *src); /* (inst, prim) */
    rt_prims p = {0};
    rt_status st = a->meshes && a->tris && world && src
                       ? rt_prims_alloc(&p, (uint32_t)total)
                       : rt_fail(RT_ERR_RUNTIME, "accel: out of memory for %llu triangles", (unsigned long long)total);
    for (uint32_t i = 0; i < scene->num_instances && st == RT_OK; ++i) {
        const rt_instance *inst = &scene->instances[i];
        int identity = rt_is_identity(inst->object_to_world);
        for (uint32_t t = 0; t < scene->meshes[inst->mesh].num_tris; ++t) {
            float *v = world + 9 * (size_t)p.count;
            if ((st = rt_mesh_tri(scene, inst->mesh, t, v)) != RT_OK)
                break;
            int keep = rt_tri_keep(v);
            if (keep && !identity)
                for (int k = 0; k < 3; ++k) {
                    double q[3] = {v[3 * k], v[3 * k + 1], v[3 * k + 2]}, w[3];
                    rt_xform(inst->object_to_world, q, w);
                    for (int c = 0; c < 3; ++c)
                        v[3 * k + c] = (float)w[c];
                }
            if (!keep || !rt_tri_keep(v)) {
                ++a->dropped_tris;
                continue;
            }
            src[2 * (size_t)p.count] = i;
            src[2 * (size_t)p.count + 1] = t;
            rt_prims_add_tri(&p, v);
        }
    }
    RtNode *nodes = NULL;
    uint32_t nn = 0, *order = NULL;
    double t0 = rt_now_us();
    if (st == RT_OK)
        st = rt_accel_tree(&p, desc, desc->max_leaf, &nodes, &nn, &order);
    double build_us = rt_now_us() - t0;
    if (st == RT_OK)
        st = rt_accel_append_nodes(a, nodes, nn);
    if (st == RT_OK) {
        for (uint32_t k = 0; k < p.count; ++k) {
            uint32_t j = order[k], ii = src[2 * (size_t)j], prim = src[2 * (size_t)j + 1];
            const rt_mesh *m = &scene->meshes[scene->instances[ii].mesh];
            const float *v = world + 9 * (size_t)j;
            RtTri *tri = &a->tris[a->num_tris++];
            memcpy(tri->v0, v, sizeof tri->v0);
            memcpy(tri->v1, v + 3, sizeof tri->v1);
            memcpy(tri->v2, v + 6, sizeof tri->v2);
            tri->prim = prim;
            tri->inst = ii;
            tri->submesh = m->tri_submesh ? m->tri_submesh[prim] : 0u;
        }
        rt_accel_mesh *am = &a->meshes[0];
        am->node_offset = 0;
        am->node_count = nn;
        am->tri_offset = 0;
        am->tri_count = p.count;
        am->build_us = build_us;
        rt_bvh_eval(nodes, nn, &am->stats);
    }
    free(nodes);
    free(order);
    free(world);
    free(src);
    rt_prims_free(&p);
    return st;
}

/* Flat mode's scene tree: one leaf over the pseudo-instance. */
static rt_status rt_accel_flat_scene(rt_accel *a)
{
    double t0 = rt_now_us();
    uint32_t pseudo = a->header.num_instances;
    RtInstance *pi = &a->instances[pseudo];
    memset(pi, 0, sizeof *pi);
    for (int r = 0; r < 3; ++r)
        pi->inv_linear[4 * r] = pi->object_to_world[5 * r] = 1.0f;
    pi->node_offset = 0;
    pi->node_count = a->meshes[0].node_count;
    pi->tri_offset = 0;
    pi->mesh = RT_INVALID_ID;
    pi->flags = RT_INST_FLAT | RT_INST_IDENTITY;
    a->header.scene_node_offset = a->num_nodes;
    a->header.scene_node_count = 0;
    memset(&a->scene_stats, 0, sizeof a->scene_stats);
    rt_status st = RT_OK;
    if (pi->node_count) {
        RtNode leaf = a->nodes[0];
        leaf.skip = 1;
        leaf.leaf = (pseudo << RT_LEAF_COUNT_BITS) | 1u;
        st = rt_accel_append_nodes(a, &leaf, 1);
        if (st == RT_OK) {
            a->header.scene_node_count = 1;
            rt_bvh_eval(&leaf, 1, &a->scene_stats);
        }
    }
    a->scene_build_us = rt_now_us() - t0;
    return st;
}

static int rt_accel_want_flat(const rt_scene *scene, rt_flatten f)
{
    if (f == RT_FLATTEN_ON)
        return 1;
    if (f != RT_FLATTEN_AUTO || scene->animated)
        return 0;
    uint32_t *uses = calloc(scene->num_meshes ? scene->num_meshes : 1, sizeof *uses);
    if (!uses)
        return 0; /* two-level is always correct */
    int flat = 1;
    for (uint32_t i = 0; i < scene->num_instances && flat; ++i) {
        if (!rt_is_identity(scene->instances[i].object_to_world))
            flat = 0;
        else if (++uses[scene->instances[i].mesh] > 1)
            flat = 0;
    }
    for (uint32_t m = 0; m < scene->num_meshes && flat; ++m)
        if (uses[m] != 1)
            flat = 0;
    free(uses);
    return flat;
}

static rt_status rt_accel_check_scene(const rt_scene *scene)
{
    if (scene->num_instances >= RT_LEAF_MAX_FIRST)
        return rt_fail(RT_ERR_INPUT, "%s: %u instances is more than the node layout holds", rt_src(scene),
                       scene->num_instances);
    for (uint32_t i = 0; i < scene->num_instances; ++i) {
        const rt_instance *in = &scene->instances[i];
        if (in->mesh >= scene->num_meshes)
            return rt_fail(RT_ERR_INPUT, "%s: instance %u names mesh %u of %u", rt_src(scene), i, in->mesh,
                           scene->num_meshes);
        if (!rt_transform_finite(in))
            return rt_fail(RT_ERR_INPUT, "%s: instance %u has a non-finite transform", rt_src(scene), i);
    }
    for (uint32_t m = 0; m < scene->num_meshes; ++m)
        if (scene->meshes[m].num_tris && (!scene->meshes[m].indices || !scene->meshes[m].positions))
            return rt_fail(RT_ERR_INPUT, "%s: mesh %u has triangles but no indices or positions", rt_src(scene), m);
    return RT_OK;
}

rt_status rt_accel_build(const rt_scene *scene, const rt_accel_desc *desc_in, rt_accel **out)
{
    *out = NULL;
    rt_accel_desc desc = desc_in ? *desc_in : (rt_accel_desc){0};
    desc.build = rt_build_desc_defaults(desc.build);
    if (desc.build.max_leaf > RT_LEAF_MAX_COUNT)
        return rt_fail(RT_ERR_INPUT, "accel: max_leaf %u is more than a leaf holds (%u)", desc.build.max_leaf,
                       RT_LEAF_MAX_COUNT);
    rt_status st = rt_accel_check_scene(scene);
    if (st != RT_OK)
        return st;
    rt_accel *a = calloc(1, sizeof *a);
    if (!a)
        return rt_fail(RT_ERR_RUNTIME, "accel: out of memory");
    a->flat = rt_accel_want_flat(scene, desc.flatten);
    a->header.num_instances = scene->num_instances;
    a->num_instances = scene->num_instances + (a->flat ? 1u : 0u);
    a->instances = calloc(a->num_instances ? a->num_instances : 1, sizeof *a->instances);
    if (!a->instances) {
        st = rt_fail(RT_ERR_RUNTIME, "accel: out of memory for %u instances", a->num_instances);
        rt_accel_release(a);
        return st;
    }
    double t0 = rt_now_us();
    st = a->flat ? rt_accel_flat(a, scene, &desc.build) : rt_accel_pool(a, scene, &desc.build);
    a->mesh_build_us = rt_now_us() - t0;
    if (st == RT_OK) {
        for (uint32_t i = 0; i < scene->num_instances; ++i) {
            rt_fill_instance(&a->instances[i], &scene->instances[i]);
            if (!a->flat) {
                const rt_accel_mesh *am = &a->meshes[scene->instances[i].mesh];
                a->instances[i].node_offset = am->node_offset;
                a->instances[i].node_count = am->node_count;
                a->instances[i].tri_offset = am->tri_offset;
            }
        }
        st = a->flat ? rt_accel_flat_scene(a) : rt_accel_scene_tree(a, scene, &desc.build);
    }
    a->header.num_tris = a->num_tris;
    a->rope_order = desc.rope_order;
    if (st == RT_OK)
        st = rt_rope_order_all(a);
    if (st != RT_OK) {
        rt_accel_release(a);
        return st;
    }
    *out = a;
    return RT_OK;
}

/* The instance records of a moved scene (same instances, same meshes, new transforms). */
static rt_status rt_accel_move_instances(rt_accel *a, const rt_scene *scene, uint32_t *moved)
{
    *moved = 0;
    rt_status st = rt_accel_check_scene(scene);
    if (st != RT_OK)
        return st;
    if (scene->num_instances != a->header.num_instances || scene->num_meshes != a->num_meshes)
        return rt_fail(RT_ERR_INPUT, "%s: %u instances of %u meshes, the accel was built for %u of %u", rt_src(scene),
                       scene->num_instances, scene->num_meshes, a->header.num_instances, a->num_meshes);
    for (uint32_t i = 0; i < scene->num_instances; ++i) {
        RtInstance keep = a->instances[i];
        if (keep.mesh != scene->instances[i].mesh)
            return rt_fail(RT_ERR_INPUT, "%s: instance %u changed its mesh; rebuild the accel", rt_src(scene), i);
        rt_fill_instance(&a->instances[i], &scene->instances[i]);
        a->instances[i].node_offset = keep.node_offset;
        a->instances[i].node_count = keep.node_count;
        a->instances[i].tri_offset = keep.tri_offset;
        *moved += memcmp(&keep, &a->instances[i], sizeof keep) != 0;
    }
    return RT_OK;
}

/* A new scene tree for the moved instances (the pool stays), and its rope-order copies. */
static rt_status rt_accel_new_scene_tree(rt_accel *a, const rt_scene *scene, const rt_build_desc *build)
{
    uint32_t old_nodes = a->num_nodes;
    a->num_nodes = a->header.scene_node_offset; /* drop the old scene tree; the pool stays */
    rt_status st = rt_accel_scene_tree(a, scene, build);
    if (st != RT_OK)
        return st;
    /* the same size keeps the copies' layout: only the scene tree's part changes */
    return a->num_nodes == old_nodes && a->kernel_nodes
               ? rt_rope_order_tree(a, a->header.scene_node_offset, a->header.scene_node_count)
               : rt_rope_order_all(a);
}

/* Everything built again in place (flat mode: the world-space triangles are the scene, so moving
 * an instance means this; two-level: a deformed mesh's refit broke the SAH rule). */
static rt_status rt_accel_build_again(rt_accel *a, const rt_scene *scene, const rt_accel_desc *desc)
{
    rt_accel *fresh;
    rt_status st = rt_accel_build(scene, desc, &fresh);
    if (st != RT_OK)
        return st;
    rt_accel old = *a;
    *a = *fresh;
    *fresh = old;
    rt_accel_release(fresh);
    return RT_OK;
}

rt_status rt_accel_rebuild_scene(rt_accel *a, const rt_scene *scene, const rt_accel_desc *desc_in)
{
    rt_accel_desc desc = desc_in ? *desc_in : (rt_accel_desc){0};
    desc.build = rt_build_desc_defaults(desc.build);
    if (a->flat)
        return rt_accel_build_again(a, scene, &desc);
    uint32_t moved;
    rt_status st = rt_accel_move_instances(a, scene, &moved);
    return st == RT_OK ? rt_accel_new_scene_tree(a, scene, &desc.build) : st;
}

/* One roped tree refit in place: a node's children follow it (left at i + 1, right at the left
 * child's skip), so one pass from the last node to the first sees every child before its parent.
 * Leaves take their instance's box from box (6 floats an instance). Returns the index of a leaf
 * naming an instance without a tree, or UINT32_MAX. */
static uint32_t rt_refit_roped(RtNode *nodes, uint32_t n, const float *box, const unsigned char *no_tree,
                               uint32_t ni)
{
    for (uint32_t i = n; i-- > 0;) {
        RtNode *nd = &nodes[i];
        if (nd->leaf) {
            uint32_t inst = nd->leaf >> RT_LEAF_COUNT_BITS;
            if (inst >= ni || no_tree[inst])
                return i;
            memcpy(nd->bmin, box + 6 * (size_t)inst, 3 * sizeof *box);
            memcpy(nd->bmax, box + 6 * (size_t)inst + 3, 3 * sizeof *box);
            continue;
        }
        const RtNode *l = &nodes[i + 1], *r = &nodes[l->skip];
        for (int k = 0; k < 3; ++k) {
            nd->bmin[k] = fminf(l->bmin[k], r->bmin[k]);
            nd->bmax[k] = fmaxf(l->bmax[k], r->bmax[k]);
        }
    }
    return UINT32_MAX;
}

/* The scene tree refit: leaves get their instance's box as the build computes it, computed
 * first in instance order (the leaves name instances in tree order, and reading the ~300-byte
 * instances in that order was a cache miss per leaf, 40 % of a 10^5-instance refit). Each rope
 * order copy is refit the same way in its own layout, keeping the child order it was built with
 * (re-deriving the copies from the refit tree was 30 % of a frame at 10^5 instances): a union of
 * boxes does not depend on the order of its operands, so every copy's boxes equal the tree's,
 * and the hits do not depend on the order (rope_order.c). */
static rt_status rt_accel_refit_scene_tree(rt_accel *a, const rt_scene *scene)
{
    const uint32_t off = a->header.scene_node_offset, n = a->header.scene_node_count, ni = scene->num_instances;
    float *box = malloc(6 * (size_t)(ni ? ni : 1) * sizeof *box);
    unsigned char *no_tree = calloc(ni ? ni : 1, 1);
    if (!box || !no_tree) {
        free(box);
        free(no_tree);
        return rt_fail(RT_ERR_RUNTIME, "%s: out of memory refitting %u instances", rt_src(scene), ni);
    }
    rt_status st = RT_OK;
    for (uint32_t i = 0; i < ni && st == RT_OK; ++i) {
        float c[3];
        int r = rt_instance_box(a, scene, i, box + 6 * (size_t)i, box + 6 * (size_t)i + 3, c);
        if (r < 0)
            st = RT_ERR_INPUT;
        no_tree[i] = r > 0;
    }
    const uint32_t copies = a->kernel_nodes ? rt_rope_order_count(a->rope_order) : 0u;
    for (uint32_t o = 0; o <= copies && st == RT_OK; ++o) {
        RtNode *nodes = o == 0 ? a->nodes + off : a->kernel_nodes + (size_t)(o - 1) * a->num_nodes + off;
        uint32_t bad = rt_refit_roped(nodes, n, box, no_tree, ni);
        if (bad != UINT32_MAX)
            st = rt_fail(RT_ERR_INPUT, "%s: scene tree leaf %u names instance %u, which has no tree", rt_src(scene),
                         bad, nodes[bad].leaf >> RT_LEAF_COUNT_BITS);
    }
    free(box);
    free(no_tree);
    if (st == RT_OK)
        rt_bvh_eval(a->nodes + off, n, &a->scene_stats);
    return st;
}

/* A deformed mesh's tree refit to its posed vertices: the RtTri of its leaves rewritten from the
 * mesh (prim ids say which triangle), leaf boxes the float min / max of their vertices (what the
 * build gives a leaf), inner boxes the union of their children, children before parents as in
 * rt_accel_refit_scene_tree. */
static rt_status rt_accel_refit_mesh(rt_accel *a, const rt_scene *scene, uint32_t mi)
{
    rt_accel_mesh *am = &a->meshes[mi];
    for (uint32_t k = 0; k < am->tri_count; ++k) {
        RtTri *tri = &a->tris[am->tri_offset + k];
        float v[9];
        rt_status st = rt_mesh_tri(scene, mi, tri->prim, v);
        if (st != RT_OK)
            return st;
        memcpy(tri->v0, v, sizeof tri->v0);
        memcpy(tri->v1, v + 3, sizeof tri->v1);
        memcpy(tri->v2, v + 6, sizeof tri->v2);
    }
    RtNode *nodes = a->nodes + am->node_offset;
    for (uint32_t i = am->node_count; i-- > 0;) {
        RtNode *nd = &nodes[i];
        if (nd->leaf) {
            const uint32_t first = nd->leaf >> RT_LEAF_COUNT_BITS, count = nd->leaf & ((1u << RT_LEAF_COUNT_BITS) - 1u);
            if ((uint64_t)first + count > am->tri_count)
                return rt_fail(RT_ERR_INPUT, "%s: mesh %u tree leaf %u names triangles beyond the mesh's", rt_src(scene),
                               mi, i);
            for (int c = 0; c < 3; ++c) {
                nd->bmin[c] = INFINITY;
                nd->bmax[c] = -INFINITY;
            }
            for (uint32_t k = 0; k < count; ++k) {
                const RtTri *tri = &a->tris[am->tri_offset + first + k];
                for (int c = 0; c < 3; ++c) {
                    nd->bmin[c] = fminf(nd->bmin[c], fminf(tri->v0[c], fminf(tri->v1[c], tri->v2[c])));
                    nd->bmax[c] = fmaxf(nd->bmax[c], fmaxf(tri->v0[c], fmaxf(tri->v1[c], tri->v2[c])));
                }
            }
            continue;
        }
        const RtNode *l = &nodes[i + 1], *r = &nodes[l->skip];
        for (int k = 0; k < 3; ++k) {
            nd->bmin[k] = fminf(l->bmin[k], r->bmin[k]);
            nd->bmax[k] = fmaxf(l->bmax[k], r->bmax[k]);
        }
    }
    rt_bvh_eval(nodes, am->node_count, &am->stats);
    return rt_rope_order_tree(a, am->node_offset, am->node_count);
}

/* Every deformed mesh's tree refit; *rebuild set when one broke the SAH rule. */
static rt_status rt_accel_refit_meshes(rt_accel *a, const rt_scene *scene, rt_scene_update *u, int *rebuild)
{
    *rebuild = 0;
    u->mesh_refit_sah = NAN;
    if (scene->num_meshes != a->num_meshes)
        return rt_fail(RT_ERR_INPUT, "%s: %u meshes, the accel was built for %u", rt_src(scene), scene->num_meshes,
                       a->num_meshes);
    double sum = 0.0;
    for (uint32_t mi = 0; mi < scene->num_meshes; ++mi) {
        if (!scene->meshes[mi].deform || a->meshes[mi].node_count == 0)
            continue;
        rt_status st = rt_accel_refit_mesh(a, scene, mi);
        if (st != RT_OK)
            return st;
        ++u->deformed;
        sum += a->meshes[mi].stats.sah;
        *rebuild |= !(a->meshes[mi].stats.sah <= RT_REFIT_MAX_SAH_GROWTH * a->meshes[mi].built_sah);
    }
    if (u->deformed)
        u->mesh_refit_sah = sum;
    return RT_OK;
}

rt_status rt_accel_update_scene(rt_accel *a, const rt_scene *scene, const rt_accel_desc *desc_in,
                                rt_scene_update *out)
{
    double t0 = rt_now_us();
    rt_accel_desc desc = desc_in ? *desc_in : (rt_accel_desc){0};
    desc.build = rt_build_desc_defaults(desc.build);
    rt_scene_update u = {.rebuilt = 1, .refit_sah = NAN, .moved = scene->num_instances, .mesh_refit_sah = NAN};
    rt_status st;
    int deforms = 0;
    for (uint32_t mi = 0; mi < scene->num_meshes; ++mi)
        deforms |= scene->meshes[mi].deform != NULL;
    if (!a->flat && deforms) {
        int rebuild = 0;
        st = rt_accel_refit_meshes(a, scene, &u, &rebuild);
        if (st == RT_OK && rebuild) {
            /* a fresh accel: its pool and scene tree are the posed scene's own */
            st = rt_accel_build_again(a, scene, &desc);
            u.meshes_rebuilt = 1;
            u.sah = a->scene_stats.sah;
            u.mesh_us = u.us = rt_now_us() - t0;
            if (out)
                *out = u;
            return st;
        }
        u.mesh_us = rt_now_us() - t0;
        if (st != RT_OK) {
            if (out)
                *out = u;
            return st;
        }
    }
    if (a->flat) {
        /* the instance records stay as built (no tree offsets in flat mode): compare them */
        if (scene->num_instances == a->header.num_instances) {
            u.moved = 0;
            for (uint32_t i = 0; i < scene->num_instances; ++i) {
                RtInstance now;
                rt_fill_instance(&now, &scene->instances[i]);
                u.moved += memcmp(&now, &a->instances[i], sizeof now) != 0;
            }
        }
        /* the world-space triangles of a deformed mesh changed even where no instance moved */
        u.rebuilt = u.moved > 0 || deforms;
        st = u.rebuilt ? rt_accel_build_again(a, scene, &desc) : RT_OK;
    } else {
        st = rt_accel_move_instances(a, scene, &u.moved);
        const double built = a->scene_built_sah;
        if (st == RT_OK && (u.moved || u.deformed)) {
            st = rt_accel_refit_scene_tree(a, scene);
            if (st == RT_OK) {
                u.refit_sah = a->scene_stats.sah;
                u.rebuilt = !(u.refit_sah <= RT_REFIT_MAX_SAH_GROWTH * built);
            }
            if (st == RT_OK && u.rebuilt)
                st = rt_accel_new_scene_tree(a, scene, &desc.build);
        } else if (st == RT_OK) { /* nothing moved: the tree stands as it is */
            u.rebuilt = 0;
            u.refit_sah = a->scene_stats.sah;
        }
    }
    u.sah = a->scene_stats.sah;
    u.us = rt_now_us() - t0;
    if (out)
        *out = u;
    return st;
}

void rt_accel_release(rt_accel *a)
{
    if (!a)
        return;
    free(a->nodes);
    free(a->kernel_nodes);
    free(a->tris);
    free(a->instances);
    free(a->meshes);
    free(a);
}

const RtNode *rt_accel_kernel_nodes(const rt_accel *a, uint32_t *count)
{
    *count = a->kernel_nodes ? a->num_nodes * rt_rope_order_count(a->rope_order) : a->num_nodes;
    return a->kernel_nodes ? a->kernel_nodes : a->nodes;
}

RtKernelData rt_accel_kernel_data(const rt_accel *a)
{
    RtKernelData kd;
    uint32_t count;
    kd.nodes = rt_accel_kernel_nodes(a, &count);
    kd.tris = a->tris;
    kd.instances = a->instances;
    kd.header = a->header;
    kd.render = NULL; /* ray queries only; a renderer points it at its RtRenderData */
    return kd;
}
