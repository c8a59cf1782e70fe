/* spawn.h - the ONE place where a secondary ray leaves a surface.
 *
 * The hit point is reconstructed from the barycentrics in object space, p_obj = (1-u-v) v0 +
 * u v1 + v v2, and moved to world space, p = (M p_obj + T_lo) + T_hi (xform.h; skipped for
 * RT_INST_IDENTITY), so the world's magnitude meets the point only in the last rounding. Its
 * float error is bounded per component, in the spirit of Waechter and Binder (Ray Tracing Gems,
 * ch. 6) and pbrt-v3 (sec. 3.9), by a multiple of the magnitudes the sums went through:
 *   e_obj   = |1-u-v| |v0| + |u| |v1| + |v| |v2|          (componentwise)
 *   e_world = |M| e_obj + |T|                              (|M|: elementwise absolute matrix)
 *   err     = RT_SPAWN_REL * e_world
 * |M| |p_obj| + |T| rather than |p| because the transform can cancel: a point far from its
 * object's origin mapped near the world origin carries the error of the large terms; and |T|
 * stays, because a float world point near T is only good to u |T| (the spawned origin is such a
 * point), whatever the object-space precision. The ray moved back into the instance,
 * L^-1 ((o - T_hi) - T_lo), adds 6u |L^-1| |o - T| <= 6u |L^-1| |M| e_obj (xform.h), inside the
 * margin below. The same
 * bound also covers the intersector's own error (its edge functions work on v_i - org, of the
 * same magnitudes) and the world-space copies of the triangles in a flattened tree (rounded from
 * the same M v + T). RT_SPAWN_REL = 2^-17, i.e. 128 units of float rounding (2^-24): about ten
 * times the sum of the operation counts, as margin; tests/test_shading.c shoots rays off random
 * triangles at scales 1e-4 .. 1e4 under random instance transforms (grazing directions
 * included) and finds no self-hit; measured there, 1 unit (2^-24) still self-hits (73 of 15k
 * rays) and 2 units do not, so the margin is 64x.
 *
 * The origin is moved along the geometric normal, towards the side the new direction goes, by
 * d = dot(err, |ng|) (the error's extent along ng), then each component is pushed one more float
 * away (the addition itself rounds; a zero one 2^-64 away, rt_spawn_push). And a small check: if the closest hit is still the (inst,
 * prim) just left (a ray leaving a plane cannot meet it again), the query is repeated once with
 * tmin just past that t. */
#ifndef RT_KERNELS_SPAWN_H
#define RT_KERNELS_SPAWN_H
#include "layout.h"
#include "traverse.h"
#include "xform.h"

#define RT_SPAWN_REL 7.62939453125e-06f /* 2^-17 */

/* e_obj of the header comment */
RT_FN vec3 rt_spawn_obj_magnitude(float u, float v, vec3 v0, vec3 v1, vec3 v2)
{
    RT_PRECISE float w = rt_absf(1.0f - u - v);
    RT_PRECISE float au = rt_absf(u);
    RT_PRECISE float av = rt_absf(v);
    return v3_add(v3_add(v3_scale(v3_abs(v0), w), v3_scale(v3_abs(v1), au)), v3_scale(v3_abs(v2), av));
}

/* err of the header comment, for a point whose object-space magnitude is e_obj */
RT_FN vec3 rt_spawn_error(RtInstance inst, vec3 e_obj)
{
    if ((inst.flags & RT_INST_IDENTITY) != 0u)
        return v3_scale(e_obj, RT_SPAWN_REL);
    RT_PRECISE float x = rt_absf(inst.object_to_world[0]) * e_obj.x + rt_absf(inst.object_to_world[1]) * e_obj.y + rt_absf(inst.object_to_world[2]) * e_obj.z + rt_absf(inst.object_to_world[3]);
    RT_PRECISE float y = rt_absf(inst.object_to_world[4]) * e_obj.x + rt_absf(inst.object_to_world[5]) * e_obj.y + rt_absf(inst.object_to_world[6]) * e_obj.z + rt_absf(inst.object_to_world[7]);
    RT_PRECISE float z = rt_absf(inst.object_to_world[8]) * e_obj.x + rt_absf(inst.object_to_world[9]) * e_obj.y + rt_absf(inst.object_to_world[10]) * e_obj.z + rt_absf(inst.object_to_world[11]);
    return v3_scale(make_vec3(x, y, z), RT_SPAWN_REL);
}

/* the next float after x towards +inf (up) or -inf; x finite */
RT_FN float rt_next_float(float x, bool up)
{
    if (x == 0.0f)
        return up ? rt_as_float(0x00800000u) : rt_as_float(0x80800000u); /* +-smallest normal: GPUs flush denormals */
    uint b = rt_as_uint(x);
    bool away = (x > 0.0f) == up;
    return rt_as_float(away ? b + 1u : b - 1u);
}

/* One origin component pushed off its surface (up: towards +inf): the next float, but from 0
 * +-2^-64 rather than the smallest normal. A ray leaving the plane y = 0 from 2^-126 has vertex
 * coordinates of that size relative to its origin, and the intersector's products of them
 * underflow, to denormals in C and to 0 on a GPU (a shadow ray met the floor it left at t = +0 on
 * an H200 and at -0 in C: test_ftz). 2^-64 keeps those products normal for triangles down to
 * ~2^-30 across; it is no nearer a real neighbour than any nonzero coordinate's next float at
 * that scale. */
RT_FN float rt_spawn_push(float x, bool up)
{
    if (x == 0.0f)
        return up ? rt_as_float(0x1F800000u) : rt_as_float(0x9F800000u);
    return rt_next_float(x, up);
}

/* The origin for a ray leaving point p (error bound err) with geometric normal ng (unit) in
 * direction dir. */
RT_FN vec3 rt_spawn_origin(vec3 p, vec3 err, vec3 ng, vec3 dir)
{
    RT_PRECISE float d = v3_dot(v3_abs(ng), err);
    RT_PRECISE vec3 n = v3_dot(ng, dir) < 0.0f ? v3_neg(ng) : ng;
    RT_PRECISE vec3 o = v3_add(p, v3_scale(n, d));
    if (n.x != 0.0f)
        o.x = rt_spawn_push(o.x, n.x > 0.0f);
    if (n.y != 0.0f)
        o.y = rt_spawn_push(o.y, n.y > 0.0f);
    if (n.z != 0.0f)
        o.z = rt_spawn_push(o.z, n.z > 0.0f);
    return o;
}

RT_FN RtRay rt_spawn_ray(vec3 p, vec3 err, vec3 ng, vec3 dir)
{
    return rt_make_ray(rt_spawn_origin(p, err, ng, dir), dir, 0.0f, rt_inf());
}

/* Closest hit of a spawned ray, ignoring the (inst, prim) it left (see the header comment). */
RT_FN RtHit rt_trace_spawned(RT_KG kg, RtRay ray, uint from_inst, uint from_prim, RT_INOUT(RtTraceStats) stats)
{
    RtHit h = rt_trace_closest(kg, ray, stats);
    if (h.inst == from_inst && h.prim == from_prim) {
        RtRay again = ray;
        again.tmin = rt_next_float(h.t, true);
        h = rt_trace_closest(kg, again, stats);
    }
    return h;
}

#endif
