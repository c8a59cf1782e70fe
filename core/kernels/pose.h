/* pose.h - one deformed vertex: morph targets, then linear blend skinning (glTF 2.0).
 *
 * p_m = p + sum_t w_t d_t (targets in order), then p' = sum over every JOINTS_n/WEIGHTS_n slot
 * of w (J p_m), weights as stored (not renormalised), J a joint matrix world(joint) *
 * inverseBindMatrix that the host composes in double, moves by -o (the instance origin,
 * rt_pose_recentre) and rounds to float rows (x y z | t). Every
 * product and sum is an RT_PRECISE local, left to right, so the C loop (core/pose.c) and a GLSL
 * dispatch round the same operations: a posed position is the same bits on both backends.
 * Normals take the blend's linear part and are renormalised (a rigid joint's rotation keeps
 * them unit; blends of rotations shorten them). Morph targets' NORMAL deltas move normals the way
 * POSITION deltas move positions (rt_pose_morph, before skinning), then the normal is
 * renormalised; a mesh whose targets have no NORMAL keeps its normals as stored. */
#ifndef RT_KERNELS_POSE_H
#define RT_KERNELS_POSE_H
#include "prelude.h"
#include "numeric.h"

/* p + w d */
RT_FN vec3 rt_pose_morph(vec3 p, float w, vec3 d)
{
    RT_PRECISE float x = w * d.x;
    RT_PRECISE float y = w * d.y;
    RT_PRECISE float z = w * d.z;
    RT_PRECISE float px = p.x + x;
    RT_PRECISE float py = p.y + y;
    RT_PRECISE float pz = p.z + z;
    return make_vec3(px, py, pz);
}

/* (r.x p.x + r.y p.y) + r.z p.z, plus r.w when affine is true */
RT_FN float rt_pose_row(vec4 r, vec3 p, bool affine)
{
    RT_PRECISE float a = r.x * p.x;
    RT_PRECISE float b = a + r.y * p.y;
    RT_PRECISE float c = b + r.z * p.z;
    RT_PRECISE float d = affine ? c + r.w : c;
    return d;
}

/* w (J p) for the joint rows r0 r1 r2; affine false applies the linear part (normals). The first
 * slot's term starts a vertex's sum: a sum started at a constant 0 is folded to its term by
 * Mesa, which turns the IEEE +0 of (+0) + (-0) into -0 (kernel-check found it). */
RT_FN vec3 rt_pose_skin(float w, vec4 r0, vec4 r1, vec4 r2, vec3 p, bool affine)
{
    RT_PRECISE float x = w * rt_pose_row(r0, p, affine);
    RT_PRECISE float y = w * rt_pose_row(r1, p, affine);
    RT_PRECISE float z = w * rt_pose_row(r2, p, affine);
    return make_vec3(x, y, z);
}

/* acc + w (J p), the later slots */
RT_FN vec3 rt_pose_skin_add(vec3 acc, float w, vec4 r0, vec4 r1, vec4 r2, vec3 p, bool affine)
{
    RT_PRECISE vec3 t = rt_pose_skin(w, r0, r1, r2, p, affine);
    RT_PRECISE float ax = acc.x + t.x;
    RT_PRECISE float ay = acc.y + t.y;
    RT_PRECISE float az = acc.z + t.z;
    return make_vec3(ax, ay, az);
}

/* a + b: a vertex's weight sum, slot by slot in the order of the skin sums */
RT_FN float rt_pose_wsum(float a, float b)
{
    RT_PRECISE float r = a + b;
    return r;
}

/* The skinned vertex relative to o, the instance origin the host placed the mesh at (a joint's
 * world translation): the joint rows came with o subtracted from their translations (in double),
 * so the sum is sum w (J p) - (sum w) o, and p + (sum w - 1) o restores sum w (J p) - o with the
 * weights as stored (not renormalised). The product is small where the weights sum to about 1,
 * so the large terms never meet in float: a mesh far from the origin keeps the precision of its
 * distance from o (xform.h), not of |o|. */
RT_FN vec3 rt_pose_recentre(vec3 p, float wsum, vec3 o)
{
    RT_PRECISE float e = wsum - 1.0f;
    return rt_pose_morph(p, e, o);
}

/* n / |n|; a zero, denormal or non-finite length gives (0 0 0), "no normal" (render_layout.h) */
RT_FN vec3 rt_pose_unit(vec3 n)
{
    RT_PRECISE float l2 = v3_dot(n, n);
    RT_PRECISE float s = rt_rsqrt(l2);
    bool ok = rt_isfinite(s) && l2 > 0.0f;
    RT_PRECISE float k = ok ? s : 0.0f;
    return v3_scale(n, k);
}

#endif
