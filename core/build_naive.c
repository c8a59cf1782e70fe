/* build_naive.c - the paper's previous method, the baseline: do not accelerate it.
 *
 * Bottom-up and breadth-first (Section 3.1, Figure 6). Leaves are single primitives, level 0 in
 * primitive index order. At each level, in order, every node still unpaired takes its exact
 * nearest unpaired node by exhaustive search over all unpaired nodes of the level: squared
 * distance between centroids (a leaf: the primitive centroid from the input; an inner node: the
 * centre of its bounds), computed in double.
 * Tie-breaking: among equally near candidates the lowest position in the level wins; the node
 * taking its partner becomes the left child. The next level lists the parents in the order they
 * were made.
 * Odd node: when a level has an odd count, the one node left without partner (always the last
 * unpaired one reached) is carried to the end of the next level unchanged.
 * Levels repeat until one root is left. Iterative; O(n^2) per build (each level costs m^2/2
 * distance evaluations for m nodes), which is the point of the comparison. The level loop is
 * rt_pair_build (pairing.c), shared with the binned builder. */
#include "pairing.h"
#include <stdlib.h>

rt_status rt_build_naive(const rt_build_input *in, rt_bvh *out)
{
    out->nodes = NULL;
    out->num_nodes = 0;
    out->root = 0;
    uint32_t n = in->count;
    if (n == 0)
        return RT_OK;
    if (n > 0x7FFFFFFFu)
        return rt_fail(RT_ERR_INPUT, "bvh build: %u primitives is too many", n);
    rt_pairing p = {0};
    p.nodes = malloc((2 * (size_t)n - 1) * sizeof *p.nodes);
    uint32_t *items = malloc((size_t)n * sizeof *items);
    rt_status st = p.nodes && items ? rt_pairing_init(&p, n)
                                    : rt_fail(RT_ERR_RUNTIME, "bvh build: out of memory for %u primitives", n);
    if (st != RT_OK) {
        free(p.nodes);
        free(items);
        return st;
    }
    p.leaf_centroid = in->centroid;
    for (uint32_t i = 0; i < n; ++i) {
        rt_pairing_leaf(&p.nodes[i], in, i);
        items[i] = i;
    }
    p.num_nodes = n;
    out->root = rt_pair_build(&p, items, n);
    out->nodes = p.nodes;
    out->num_nodes = p.num_nodes;
    rt_pairing_free(&p);
    free(items);
    return RT_OK;
}
