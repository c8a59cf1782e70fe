/* rope.c - rope linking (Section 3.1, Figure 8): the builder's tree flattened depth-first,
 * left to right, into the RtNode array of layout.h.
 *
 * skip is absolute and local to the tree: the index just past the node's subtree, so the root's
 * skip (and the last node's) is the node count, the end marker of Pseudocode 1's loop. Leaves get
 * ordinals k in that same order, leaf = (k << RT_LEAF_COUNT_BITS) | 1, and leaf_order[k] names
 * the primitive. Iterative (an explicit stack), so a degenerate deep tree cannot overflow the C
 * stack. */
#include "rt_bvh.h"
#include <stdlib.h>

rt_status rt_rope_link(const rt_bvh *bvh, RtNode **nodes_out, uint32_t *num_out, uint32_t **order_out)
{
    *nodes_out = NULL;
    *num_out = 0;
    *order_out = NULL;
    uint32_t n = bvh->num_nodes;
    if (n == 0)
        return RT_OK;
    if (bvh->root >= n)
        return rt_fail(RT_ERR_RUNTIME, "rope link: root %u out of %u nodes", bvh->root, n);
    uint32_t leaves = n / 2 + 1;
    if (n % 2 == 0 || leaves - 1 > RT_LEAF_MAX_FIRST)
        return rt_fail(RT_ERR_RUNTIME, "rope link: %u nodes is not a binary tree the layout can hold", n);
    RtNode *out = malloc((size_t)n * sizeof *out);
    uint32_t *order = malloc((size_t)leaves * sizeof *order);
    /* Pending right children: at most depth + 1 entries are ever touched, so the n-sized
     * allocation costs no page faults beyond the tree's depth. */
    uint32_t *stack = malloc((size_t)n * sizeof *stack);
    rt_status st = RT_OK;
    if (!out || !order || !stack) {
        st = rt_fail(RT_ERR_RUNTIME, "rope link: out of memory for %u nodes", n);
        goto fail;
    }
    /* Preorder pass: boxes, leaf ordinals; inner nodes get leaf = 0 and their skip below. */
    uint32_t sp = 0, np = 0, k = 0;
    stack[sp++] = bvh->root;
    while (sp) {
        uint32_t id = stack[--sp];
        if (np == n) {
            st = rt_fail(RT_ERR_RUNTIME, "rope link: the tree has a cycle or shared node");
            goto fail;
        }
        const rt_bvh_node *b = &bvh->nodes[id];
        RtNode *r = &out[np++];
        for (int a = 0; a < 3; ++a) {
            r->bmin[a] = b->bmin[a];
            r->bmax[a] = b->bmax[a];
        }
        if (b->child[0] < 0) {
            order[k] = b->prim;
            r->leaf = (k << RT_LEAF_COUNT_BITS) | 1u;
            ++k;
            continue;
        }
        r->leaf = 0;
        if ((uint32_t)b->child[0] >= n || b->child[1] < 0 || (uint32_t)b->child[1] >= n) {
            st = rt_fail(RT_ERR_RUNTIME, "rope link: node %u has a bad child", id);
            goto fail;
        }
        stack[sp++] = (uint32_t)b->child[1]; /* popped after the left subtree */
        stack[sp++] = (uint32_t)b->child[0];
    }
    if (np != n) {
        st = rt_fail(RT_ERR_RUNTIME, "rope link: %u of %u nodes reachable from the root", np, n);
        goto fail;
    }
    /* Backwards over the preorder: an inner node's left child is the next node and its right
     * child starts where the left subtree ends, so its subtree ends where the right one does;
     * both lie after it and are done already. */
    for (uint32_t i = n; i-- > 0;)
        out[i].skip = out[i].leaf ? i + 1 : out[out[i + 1].skip].skip;
    free(stack);
    *nodes_out = out;
    *num_out = n;
    *order_out = order;
    return RT_OK;
fail:
    free(out);
    free(order);
    free(stack);
    return st;
}
