/* bvh_eval.c - the evaluator and the validator, for any roped tree (layout.h).
 *
 * In a roped array an inner node i has its left child at i + 1 and its right child at
 * nodes[i + 1].skip (the node after the left subtree).
 * SAH: (C_trav * sum of inner-node areas + C_isect * sum of leaf area * primitive count) / area
 * of the root, with RT_SAH_C_TRAV = RT_SAH_C_ISECT = 1 (rt_bvh.h): the expected number of box
 * and primitive tests per ray that hits the root box, for uniformly distributed rays. When the
 * root box has zero area (every primitive on one point or one axis-parallel segment) every node
 * counts as hit, so the cost becomes the plain count. */
#include "rt_bvh.h"
#include <stdlib.h>
#include <string.h>

static double rt_node_area(const RtNode *n)
{
    double dx = (double)n->bmax[0] - (double)n->bmin[0];
    double dy = (double)n->bmax[1] - (double)n->bmin[1];
    double dz = (double)n->bmax[2] - (double)n->bmin[2];
    if (!(dx >= 0.0) || !(dy >= 0.0) || !(dz >= 0.0))
        return 0.0;
    return 2.0 * (dx * dy + dy * dz + dz * dx);
}

void rt_bvh_eval(const RtNode *nodes, uint32_t num_nodes, rt_bvh_stats *s)
{
    memset(s, 0, sizeof *s);
    s->nodes = num_nodes;
    if (num_nodes == 0)
        return;
    double root = rt_node_area(&nodes[0]);
    double inner = 0.0, leaf = 0.0;
    /* depth: ancestors whose range [i, skip) still contains the node; the ends are a stack */
    uint32_t *ends = malloc((size_t)num_nodes * sizeof *ends), sp = 0;
    for (uint32_t i = 0; i < num_nodes; ++i) {
        const RtNode *n = &nodes[i];
        double a = root > 0.0 ? rt_node_area(n) : 1.0;
        if (ends) {
            while (sp && ends[sp - 1] <= i)
                --sp;
            if (sp > s->depth)
                s->depth = sp;
        }
        if (n->leaf == 0) {
            ++s->inner;
            inner += a;
            if (ends)
                ends[sp++] = n->skip;
        } else {
            uint32_t c = n->leaf & RT_LEAF_COUNT_MASK;
            ++s->leaves;
            ++s->leaf_hist[c];
            leaf += a * c;
        }
    }
    free(ends);
    s->sah = (RT_SAH_C_TRAV * inner + RT_SAH_C_ISECT * leaf) / (root > 0.0 ? root : 1.0);
}

static int rt_box_inside(const float *lo, const float *hi, const RtNode *p)
{
    for (int a = 0; a < 3; ++a)
        if (!(lo[a] >= p->bmin[a]) || !(hi[a] <= p->bmax[a]))
            return 0;
    return 1;
}

int rt_bvh_validate(const RtNode *nodes, uint32_t num_nodes, uint32_t num_prims, const float *prim_bmin,
                    const float *prim_bmax, const uint32_t *leaf_order)
{
    if (num_nodes == 0) {
        if (num_prims != 0)
            return rt_fail(RT_ERR_RUNTIME, "bvh validate: empty tree over %u primitives", num_prims), 1;
        return 0;
    }
    /* the recursive definition, with an explicit stack: (node, the skip it must have, parent) */
    typedef struct { uint32_t node, skip, parent; } item;
    item *stack = malloc((size_t)num_nodes * sizeof *stack);
    unsigned char *seen = calloc(num_prims ? num_prims : 1, 1);
    unsigned char *slot_seen = calloc(num_prims ? num_prims : 1, 1);
    int bad = 0;
    if (!stack || !seen || !slot_seen) {
        rt_fail(RT_ERR_RUNTIME, "bvh validate: out of memory for %u nodes", num_nodes);
        bad = 1;
        goto done;
    }
    uint32_t sp = 0, visited = 0, covered = 0;
    stack[sp++] = (item){0, num_nodes, UINT32_MAX};
    while (sp && !bad) {
        item it = stack[--sp];
        uint32_t i = it.node;
        const RtNode *n = &nodes[i];
        ++visited;
        if (n->skip != it.skip) {
            rt_fail(RT_ERR_RUNTIME, "bvh validate: node %u has skip %u, traversal says %u", i, n->skip, it.skip);
            bad = 1;
            break;
        }
        if (it.parent != UINT32_MAX && !rt_box_inside(n->bmin, n->bmax, &nodes[it.parent])) {
            rt_fail(RT_ERR_RUNTIME, "bvh validate: node %u's box is not inside its parent %u's", i, it.parent);
            bad = 1;
            break;
        }
        if (n->leaf == 0) {
            /* left child at i + 1, right child at the left child's skip, both inside [i+1, skip) */
            if (i + 1 >= it.skip) {
                rt_fail(RT_ERR_RUNTIME, "bvh validate: inner node %u has no room for children", i);
                bad = 1;
                break;
            }
            uint32_t r = nodes[i + 1].skip;
            if (r <= i + 1 || r >= it.skip) {
                rt_fail(RT_ERR_RUNTIME, "bvh validate: inner node %u: right child %u outside (%u, %u)", i, r,
                        i + 1, it.skip);
                bad = 1;
                break;
            }
            stack[sp++] = (item){r, it.skip, i};
            stack[sp++] = (item){i + 1, r, i};
            continue;
        }
        if (it.skip != i + 1) {
            rt_fail(RT_ERR_RUNTIME, "bvh validate: leaf %u has a subtree: its skip must be %u", i, i + 1);
            bad = 1;
            break;
        }
        uint32_t first = n->leaf >> RT_LEAF_COUNT_BITS, count = n->leaf & RT_LEAF_COUNT_MASK;
        if (count == 0 || first > num_prims || count > num_prims - first) {
            rt_fail(RT_ERR_RUNTIME, "bvh validate: leaf %u's range [%u, +%u) is outside %u primitives", i, first,
                    count, num_prims);
            bad = 1;
            break;
        }
        for (uint32_t s = first; s < first + count && !bad; ++s) {
            uint32_t prim = leaf_order ? leaf_order[s] : s;
            if (slot_seen[s] || prim >= num_prims || seen[prim]) {
                rt_fail(RT_ERR_RUNTIME, "bvh validate: leaf %u: slot %u (primitive %u) %s", i, s, prim,
                        prim >= num_prims ? "is out of range" : "appears twice");
                bad = 1;
                break;
            }
            slot_seen[s] = seen[prim] = 1;
            ++covered;
            if (prim_bmin && prim_bmax && !rt_box_inside(prim_bmin + 3 * (size_t)prim, prim_bmax + 3 * (size_t)prim, n)) {
                rt_fail(RT_ERR_RUNTIME, "bvh validate: leaf %u does not contain primitive %u's box", i, prim);
                bad = 1;
            }
        }
    }
    if (!bad && visited != num_nodes) {
        rt_fail(RT_ERR_RUNTIME, "bvh validate: traversal reaches %u of %u nodes", visited, num_nodes);
        bad = 1;
    }
    if (!bad && covered != num_prims) {
        rt_fail(RT_ERR_RUNTIME, "bvh validate: leaves hold %u of %u primitives", covered, num_prims);
        bad = 1;
    }
done:
    free(stack);
    free(seen);
    free(slot_seen);
    return bad;
}
