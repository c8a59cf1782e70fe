/* pairing.h - the exhaustive nearest-centroid pairing shared by both builders (internal).
 *
 * The paper's bottom-up, breadth-first step: the nodes of a level are visited in their order in
 * the level; every node still unpaired takes the nearest unpaired node of the level (squared
 * distance between centroids, exhaustive search; ties to the lowest position); their parent is
 * appended to the next level. The one node left without partner (an odd level) is carried to
 * the end of the next level unchanged. Levels repeat until one node is left. A leaf's centroid
 * is its primitive's centroid from the build input; an inner node's centroid is the centre of
 * its bounds. */
#ifndef RT_PAIRING_H
#define RT_PAIRING_H
#include "rt_bvh.h"

typedef struct rt_pairing {
    rt_bvh_node *nodes;           /* room for every node the build will create */
    uint32_t num_nodes;           /* nodes created so far; parents are appended here */
    const float *leaf_centroid;   /* build input centroids, 3 per primitive */
    uint32_t capacity;            /* largest item list rt_pair_build will be given */
    double *cx, *cy, *cz;         /* scratch, capacity each */
    uint32_t *cur, *next;         /* scratch, capacity each */
    unsigned char *paired;        /* scratch, capacity */
} rt_pairing;

/* Scratch for lists of up to capacity items; nodes/num_nodes/leaf_centroid are set by the caller. */
rt_status rt_pairing_init(rt_pairing *p, uint32_t capacity);
void rt_pairing_free(rt_pairing *p);
/* Pair items[0..count-1] (node indices, count <= capacity) level by level into one tree and
 * return its root. count == 1 returns items[0]. */
uint32_t rt_pair_build(rt_pairing *p, const uint32_t *items, uint32_t count);
/* A leaf node for primitive prim with the input's box. */
void rt_pairing_leaf(rt_bvh_node *node, const rt_build_input *in, uint32_t prim);

#endif
