/* pairing.c - see pairing.h. This is the baseline's inner loop: it is kept exhaustive on purpose
 * (no spatial acceleration); the binned builder is fast only because it hands it small lists.
 * Distances are computed in double so far-apart centroids cannot overflow to +inf and make
 * every candidate look equal. */
#include "pairing.h"
#include <stdlib.h>
#include <math.h>

rt_status rt_pairing_init(rt_pairing *p, uint32_t capacity)
{
    size_t n = capacity ? capacity : 1;
    p->capacity = capacity;
    p->cx = malloc(n * sizeof *p->cx);
    p->cy = malloc(n * sizeof *p->cy);
    p->cz = malloc(n * sizeof *p->cz);
    p->cur = malloc(n * sizeof *p->cur);
    p->next = malloc(n * sizeof *p->next);
    p->paired = malloc(n);
    if (!p->cx || !p->cy || !p->cz || !p->cur || !p->next || !p->paired) {
        rt_pairing_free(p);
        return rt_fail(RT_ERR_RUNTIME, "bvh build: out of memory for %u pairing items", capacity);
    }
    return RT_OK;
}

void rt_pairing_free(rt_pairing *p)
{
    free(p->cx);
    free(p->cy);
    free(p->cz);
    free(p->cur);
    free(p->next);
    free(p->paired);
    p->cx = p->cy = p->cz = NULL;
    p->cur = p->next = NULL;
    p->paired = NULL;
}

void rt_pairing_leaf(rt_bvh_node *node, const rt_build_input *in, uint32_t prim)
{
    for (int a = 0; a < 3; ++a) {
        node->bmin[a] = in->bmin[3 * (size_t)prim + a];
        node->bmax[a] = in->bmax[3 * (size_t)prim + a];
    }
    node->child[0] = node->child[1] = -1;
    node->prim = prim;
}

static void rt_pairing_centroid(const rt_pairing *p, uint32_t node, double c[3])
{
    const rt_bvh_node *n = &p->nodes[node];
    if (n->child[0] < 0) {
        const float *lc = p->leaf_centroid + 3 * (size_t)n->prim;
        c[0] = lc[0], c[1] = lc[1], c[2] = lc[2];
    } else {
        for (int a = 0; a < 3; ++a)
            c[a] = 0.5 * ((double)n->bmin[a] + (double)n->bmax[a]);
    }
}

static uint32_t rt_pairing_parent(rt_pairing *p, uint32_t left, uint32_t right)
{
    uint32_t id = p->num_nodes++;
    rt_bvh_node *n = &p->nodes[id];
    const rt_bvh_node *l = &p->nodes[left], *r = &p->nodes[right];
    for (int a = 0; a < 3; ++a) {
        n->bmin[a] = fminf(l->bmin[a], r->bmin[a]);
        n->bmax[a] = fmaxf(l->bmax[a], r->bmax[a]);
    }
    n->child[0] = (int32_t)left;
    n->child[1] = (int32_t)right;
    n->prim = 0;
    return id;
}

uint32_t rt_pair_build(rt_pairing *p, const uint32_t *items, uint32_t count)
{
    if (count == 1)
        return items[0];
    uint32_t m = count;
    for (uint32_t i = 0; i < m; ++i)
        p->cur[i] = items[i];
    while (m > 1) {
        double *cx = p->cx, *cy = p->cy, *cz = p->cz;
        unsigned char *paired = p->paired;
        for (uint32_t i = 0; i < m; ++i) {
            double c[3];
            rt_pairing_centroid(p, p->cur[i], c);
            cx[i] = c[0], cy[i] = c[1], cz[i] = c[2];
            paired[i] = 0;
        }
        uint32_t nm = 0;
        for (uint32_t i = 0; i < m; ++i) {
            if (paired[i])
                continue;
            /* Every position before i is already paired (visited in order), so the unpaired
             * nodes of the level are exactly the unpaired ones after i. */
            uint32_t best = UINT32_MAX;
            double bestd = INFINITY;
            const double xi = cx[i], yi = cy[i], zi = cz[i];
            for (uint32_t j = i + 1; j < m; ++j) {
                if (paired[j])
                    continue;
                double dx = cx[j] - xi, dy = cy[j] - yi, dz = cz[j] - zi;
                double d = dx * dx + dy * dy + dz * dz;
                if (d < bestd) { /* strict: ties keep the lowest position */
                    bestd = d;
                    best = j;
                }
            }
            if (best == UINT32_MAX) {
                /* No finite distance: take the first unpaired node, so non-finite input still
                 * pairs every level down and the loop ends. */
                for (uint32_t j = i + 1; j < m && best == UINT32_MAX; ++j)
                    if (!paired[j])
                        best = j;
            }
            paired[i] = 1;
            if (best == UINT32_MAX) { /* the odd node: carried unchanged */
                p->next[nm++] = p->cur[i];
                continue;
            }
            paired[best] = 1;
            p->next[nm++] = rt_pairing_parent(p, p->cur[i], p->cur[best]);
        }
        uint32_t *t = p->cur;
        p->cur = p->next;
        p->next = t;
        m = nm;
    }
    return p->cur[0];
}
