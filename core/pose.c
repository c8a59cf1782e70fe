/* pose.c - the CPU side of core/kernels/pose.h: a deformed mesh's positions and normals from its
 * unposed data (rt_deform), one kernel call per vertex and slot, in the order the kernel's
 * comment gives (targets, then sets, then the four slots of a set). */
#include "rt_anim.h"
#include "kernels/pose.h"

static vec3 load3(const float *p)
{
    return make_vec3(p[0], p[1], p[2]);
}

static void store3(float *p, vec3 v)
{
    p[0] = v.x;
    p[1] = v.y;
    p[2] = v.z;
}

void rt_pose_mesh(rt_mesh *m, const float *joint_rows, const float *origin, const float *weights)
{
    const rt_deform *df = m->deform;
    const size_t nv = m->num_vertices;
    for (size_t v = 0; v < nv; ++v) {
        vec3 p = load3(df->base_positions + 3 * v);
        for (uint32_t t = 0; t < df->num_targets; ++t)
            p = rt_pose_morph(p, weights[t], load3(df->target_deltas + 3 * ((size_t)t * nv + v)));
        vec3 n = df->base_normals ? load3(df->base_normals + 3 * v) : make_vec3(0.0f, 0.0f, 0.0f);
        for (uint32_t t = 0; df->target_normal_deltas && t < df->num_targets; ++t)
            n = rt_pose_morph(n, weights[t], load3(df->target_normal_deltas + 3 * ((size_t)t * nv + v)));
        if (df->target_normal_deltas && !(joint_rows && df->num_sets))
            n = rt_pose_unit(n); /* a morphed normal is no longer unit; skinning renormalises below */
        if (joint_rows && df->num_sets) {
            vec3 sp = make_vec3(0.0f, 0.0f, 0.0f), sn = sp;
            float wsum = 0.0f;
            for (uint32_t s = 0; s < df->num_sets; ++s)
                for (uint32_t k = 0; k < 4; ++k) {
                    const size_t i = ((size_t)s * nv + v) * 4 + k;
                    const float *j = joint_rows + 12 * (size_t)df->joints[i];
                    const vec4 r0 = make_vec4(j[0], j[1], j[2], j[3]), r1 = make_vec4(j[4], j[5], j[6], j[7]),
                               r2 = make_vec4(j[8], j[9], j[10], j[11]);
                    const float w = df->joint_weights[i];
                    const int first = s == 0 && k == 0;
                    wsum = first ? w : rt_pose_wsum(wsum, w);
                    sp = first ? rt_pose_skin(w, r0, r1, r2, p, true) : rt_pose_skin_add(sp, w, r0, r1, r2, p, true);
                    sn = first ? rt_pose_skin(w, r0, r1, r2, n, false) : rt_pose_skin_add(sn, w, r0, r1, r2, n, false);
                }
            p = rt_pose_recentre(sp, wsum, load3(origin));
            n = rt_pose_unit(sn);
        }
        store3(m->positions + 3 * v, p);
        if (m->normals && df->base_normals)
            store3(m->normals + 3 * v, n);
    }
}
