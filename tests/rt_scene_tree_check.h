/* rt_scene_tree_check.h - the scene tree checks test_accel and test_scene_update share (include
 * after rt_test.h). */
#ifndef RT_SCENE_TREE_CHECK_H
#define RT_SCENE_TREE_CHECK_H
#include "core/rt_accel.h"
#include <stdlib.h>
#include <string.h>

static void xform(const double m[12], const float p[3], double w[3])
{
    for (int r = 0; r < 3; ++r)
        w[r] = m[4 * r] * p[0] + m[4 * r + 1] * p[1] + m[4 * r + 2] * p[2] + m[4 * r + 3];
}

/* Scene tree: a valid roped tree over the instances that have triangles; each leaf box holds
 * the instance's world-space triangles. The same for every rope-order copy the kernels read
 * (a refit updates them in their own layouts). */
static void check_scene_tree(const rt_accel *acc, const rt_scene *sc, const char *what)
{
    uint32_t n = acc->header.scene_node_count, off = acc->header.scene_node_offset;
    CHECK(off + n == acc->num_nodes, "%s: the scene tree is last", what);
    uint32_t *compact = malloc((sc->num_instances + 1) * sizeof *compact), nin = 0;
    for (uint32_t i = 0; i < sc->num_instances; ++i)
        compact[i] = acc->meshes[sc->instances[i].mesh].tri_count ? nin++ : UINT32_MAX;
    RtNode *copy = malloc((n + 1) * sizeof *copy);
    uint32_t copies = acc->kernel_nodes ? rt_rope_order_count(acc->rope_order) : 0u;
    for (uint32_t o = 0; o <= copies; ++o) {
        memcpy(copy, o ? acc->kernel_nodes + (size_t)(o - 1) * acc->num_nodes + off : acc->nodes + off,
               n * sizeof *copy);
        int ok = 1;
        for (uint32_t i = 0; i < n; ++i) {
            if (!copy[i].leaf)
                continue;
            uint32_t inst = copy[i].leaf >> RT_LEAF_COUNT_BITS;
            ok &= (copy[i].leaf & RT_LEAF_COUNT_MASK) == 1 && inst < sc->num_instances && compact[inst] != UINT32_MAX;
            if (!ok)
                break;
            /* every vertex of every kept triangle of the instance, in world space (double), inside */
            const rt_accel_mesh *am = &acc->meshes[sc->instances[inst].mesh];
            for (uint32_t t = 0; t < am->tri_count; ++t) {
                const RtTri *tri = &acc->tris[am->tri_offset + t];
                const float *vs[3] = {tri->v0, tri->v1, tri->v2};
                for (int k = 0; k < 3; ++k) {
                    double w[3];
                    xform(sc->instances[inst].object_to_world, vs[k], w);
                    for (int a = 0; a < 3; ++a)
                        ok &= w[a] >= copy[i].bmin[a] && w[a] <= copy[i].bmax[a];
                }
            }
            copy[i].leaf = (compact[inst] << RT_LEAF_COUNT_BITS) | 1u;
        }
        CHECK(ok, "%s: scene leaves (rope copy %u): count 1, a real instance with triangles, world triangles inside",
              what, o);
        CHECK(rt_bvh_validate(copy, n, nin, NULL, NULL, NULL) == 0, "%s: scene tree (rope copy %u) invalid: %s", what,
              o, rt_last_error());
    }
    CHECK(acc->scene_stats.leaves == nin, "%s: scene stats %u leaves for %u instances", what, acc->scene_stats.leaves,
          nin);
    free(copy);
    free(compact);
}

#endif
