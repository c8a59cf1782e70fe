/* xform.h - an instance's transform, both ways, without cancellation far from the origin.
 *
 * The exact scene places object-space float vertices v by x = L v + T (L the linear part and T
 * the translation of the instance's composed world matrix, in double). RtInstance keeps
 * L^-1 rounded to float (inv_linear), T as the float pair T_hi = fl(T), T_lo = fl(T - T_hi)
 * (object_to_world's column 3 and t_lo) and L (object_to_world's columns 0..2).
 *
 * World to object: o' = L^-1 ((o - T_hi) - T_lo), d' = L^-1 d. The subtraction comes first, so
 * the large terms never meet in the product: with u = 2^-24, (o - T_hi) - T_lo = (o - T)(1 + 2u)
 * + 2u^2 |T| componentwise (T_lo carries T to u^2), and the product adds 4u of |L^-1| |o - T|
 * (the rounded matrix and the three-term sum). Hence
 *     |o' - L^-1 (o - T)| <= 6u |L^-1| |o - T| + 3u^2 |L^-1| |T|,   |d' - L^-1 d| <= 4u |L^-1| |d|
 * (|.| elementwise; O(u^2) of the main terms dropped): an error relative to the ray's distance
 * from the instance, not to |o|. M^-1 o + (-M^-1 T) instead loses u |M^-1| (|o| + |T|), 2000
 * object units' worth at |o| = 2.5e5 for an object at scale 50 (issue 9).
 *
 * Object to world (a hit point leaving the surface): p = ((L p' + T_lo) + T_hi), T_hi added
 * last, so the only rounding at the world's magnitude is the final one, u |p|, which no float
 * world point avoids (spawn.h's bound covers it with |T|). Normals go through the inverse
 * transpose, the transpose of inv_linear. Sums are left to right, each term an RT_PRECISE local:
 * both languages round the same operations.
 *
 * Grazing hits (rt_inst_refine_t). The bound above moves the object-space origin by up to
 * 6u |L^-1| |o - T| in every direction, and a ray that crosses its triangle at a grazing angle
 * (cos c between ray and normal) turns an offset e across the plane into e / c along the ray:
 * 2CylinderEngine's sliver ray (issue 9: |o - T| = 127, c = 0.0047) landed 1.6 delta away, with
 * delta = 4e-6 (|o - T| + t |d|) + 1e-6; for c >= 1/8 the float t stays inside delta. No float
 * ray does better (the vertices around it are 127 object units out, spaced u * 127), so once
 * traversal has chosen the hit with float t, a grazing hit's t is recomputed from the plane
 * equation in double with the world ray and L^-1 to about u^2 (inv_linear + inv_linear_lo):
 * t = n.(v0 - o') / n.d', n = (v1 - v0) x (v2 - v0), every difference of floats exact in
 * double, o' = L^-1 ((o - T_hi) - T_lo) and d' = L^-1 d to a few 2^-53 of |L^-1| |o - T| and
 * |L^-1| |d|. Numerator and denominator are rounded to float and divided by rt_div:
 * |t - t_exact| <= 3.006 u |t| + 2^-50 |n| |v0 - o'| / |n.d'|, inside delta for any cos above
 * ~1e-7. Which triangle is hit, ties and (u, v) stay the float test's (traversal's boxes hold the
 * float t, not this one), so a grazing hit reports a t that a tmin = tmax query at it need not
 * find again; every other hit reports its float t, bit for bit as before. One plane test in
 * double per ray with a grazing hit, none per triangle. */
#ifndef RT_KERNELS_XFORM_H
#define RT_KERNELS_XFORM_H
#include "layout.h"
#include "numeric.h"

/* (p - T_hi) - T_lo: p relative to the instance's origin, to 2u of |p - T| */
RT_FN vec3 rt_inst_offset(RtInstance xi, vec3 p)
{
    RT_PRECISE float x0 = p.x - xi.object_to_world[3];
    RT_PRECISE float y0 = p.y - xi.object_to_world[7];
    RT_PRECISE float z0 = p.z - xi.object_to_world[11];
    RT_PRECISE float x = x0 - xi.t_lo[0];
    RT_PRECISE float y = y0 - xi.t_lo[1];
    RT_PRECISE float z = z0 - xi.t_lo[2];
    return make_vec3(x, y, z);
}

/* row k of L^-1 applied to q: (m0 x + m1 y) + m2 z */
RT_FN float rt_inst_inv_row(RtInstance xi, uint k, vec3 q)
{
    uint b = 3u * k;
    RT_PRECISE float s0 = xi.inv_linear[b] * q.x;
    RT_PRECISE float s1 = s0 + xi.inv_linear[b + 1u] * q.y;
    RT_PRECISE float s2 = s1 + xi.inv_linear[b + 2u] * q.z;
    return s2;
}

/* A world point (point = true) or direction into the instance's object space. */
RT_FN vec3 rt_inst_to_object(RtInstance xi, vec3 p, bool point)
{
    vec3 q = point ? rt_inst_offset(xi, p) : p;
    return make_vec3(rt_inst_inv_row(xi, 0u, q), rt_inst_inv_row(xi, 1u, q), rt_inst_inv_row(xi, 2u, q));
}

/* An object-space point to world space: ((L p + T_lo) + T_hi). */
RT_FN vec3 rt_inst_point_to_world(RtInstance xi, vec3 p)
{
    if ((xi.flags & RT_INST_IDENTITY) != 0u)
        return p;
    RT_PRECISE float x0 = xi.object_to_world[0] * p.x;
    RT_PRECISE float x1 = x0 + xi.object_to_world[1] * p.y;
    RT_PRECISE float x2 = x1 + xi.object_to_world[2] * p.z;
    RT_PRECISE float x3 = x2 + xi.t_lo[0];
    RT_PRECISE float x = x3 + xi.object_to_world[3];
    RT_PRECISE float y0 = xi.object_to_world[4] * p.x;
    RT_PRECISE float y1 = y0 + xi.object_to_world[5] * p.y;
    RT_PRECISE float y2 = y1 + xi.object_to_world[6] * p.z;
    RT_PRECISE float y3 = y2 + xi.t_lo[1];
    RT_PRECISE float y = y3 + xi.object_to_world[7];
    RT_PRECISE float z0 = xi.object_to_world[8] * p.x;
    RT_PRECISE float z1 = z0 + xi.object_to_world[9] * p.y;
    RT_PRECISE float z2 = z1 + xi.object_to_world[10] * p.z;
    RT_PRECISE float z3 = z2 + xi.t_lo[2];
    RT_PRECISE float z = z3 + xi.object_to_world[11];
    return make_vec3(x, y, z);
}

/* A normal (or any covector) to world space: the inverse transpose of L, the transpose of
 * inv_linear. Not normalised. */
RT_FN vec3 rt_inst_normal_to_world(RtInstance xi, vec3 n)
{
    if ((xi.flags & RT_INST_IDENTITY) != 0u)
        return n;
    RT_PRECISE float x0 = xi.inv_linear[0] * n.x;
    RT_PRECISE float x1 = x0 + xi.inv_linear[3] * n.y;
    RT_PRECISE float x = x1 + xi.inv_linear[6] * n.z;
    RT_PRECISE float y0 = xi.inv_linear[1] * n.x;
    RT_PRECISE float y1 = y0 + xi.inv_linear[4] * n.y;
    RT_PRECISE float y = y1 + xi.inv_linear[7] * n.z;
    RT_PRECISE float z0 = xi.inv_linear[2] * n.x;
    RT_PRECISE float z1 = z0 + xi.inv_linear[5] * n.y;
    RT_PRECISE float z = z1 + xi.inv_linear[8] * n.z;
    return make_vec3(x, y, z);
}

RT_FN double rt_absd(double a) { return a < rt_double(0.0f) ? -a : a; }

/* Row k of L^-1 (inv_linear + inv_linear_lo, exact in double) applied to a double vector. */
RT_FN double rt_inst_inv_row_d(RtInstance xi, uint k, double x, double y, double z)
{
    uint b = 3u * k;
    RT_PRECISE double m0 = rt_double(xi.inv_linear[b]) + rt_double(xi.inv_linear_lo[b]);
    RT_PRECISE double m1 = rt_double(xi.inv_linear[b + 1u]) + rt_double(xi.inv_linear_lo[b + 1u]);
    RT_PRECISE double m2 = rt_double(xi.inv_linear[b + 2u]) + rt_double(xi.inv_linear_lo[b + 2u]);
    RT_PRECISE double s0 = m0 * x;
    RT_PRECISE double s1 = s0 + m1 * y;
    RT_PRECISE double s2 = s1 + m2 * z;
    return s2;
}

/* The t a closest hit reports for the world ray (o, d) whose traversal chose the object-space
 * triangle (v0, v1, v2) of instance xi at float t (see the header): t itself unless the hit is
 * grazing, 8 |n.d'| < |n|_1 |d'|_1 in double (so cos(n, d') < 3/8; never above), else the
 * plane-equation t in double, clamped to [tmin, tmax]. */
RT_FN float rt_inst_refine_t(RtInstance xi, vec3 o, vec3 d, vec3 v0, vec3 v1, vec3 v2, float t, float tmin,
                             float tmax)
{
    bool ident = (xi.flags & RT_INST_IDENTITY) != 0u;
    RT_PRECISE double dx0 = rt_double(d.x);
    RT_PRECISE double dy0 = rt_double(d.y);
    RT_PRECISE double dz0 = rt_double(d.z);
    RT_PRECISE double dx = ident ? dx0 : rt_inst_inv_row_d(xi, 0u, dx0, dy0, dz0);
    RT_PRECISE double dy = ident ? dy0 : rt_inst_inv_row_d(xi, 1u, dx0, dy0, dz0);
    RT_PRECISE double dz = ident ? dz0 : rt_inst_inv_row_d(xi, 2u, dx0, dy0, dz0);
    RT_PRECISE double ax = rt_double(v1.x) - rt_double(v0.x);
    RT_PRECISE double ay = rt_double(v1.y) - rt_double(v0.y);
    RT_PRECISE double az = rt_double(v1.z) - rt_double(v0.z);
    RT_PRECISE double bx = rt_double(v2.x) - rt_double(v0.x);
    RT_PRECISE double by = rt_double(v2.y) - rt_double(v0.y);
    RT_PRECISE double bz = rt_double(v2.z) - rt_double(v0.z);
    RT_PRECISE double nx0 = ay * bz;
    RT_PRECISE double nx1 = az * by;
    RT_PRECISE double ny0 = az * bx;
    RT_PRECISE double ny1 = ax * bz;
    RT_PRECISE double nz0 = ax * by;
    RT_PRECISE double nz1 = ay * bx;
    RT_PRECISE double nx = nx0 - nx1;
    RT_PRECISE double ny = ny0 - ny1;
    RT_PRECISE double nz = nz0 - nz1;
    RT_PRECISE double den0 = nx * dx;
    RT_PRECISE double den1 = den0 + ny * dy;
    RT_PRECISE double den = den1 + nz * dz;
    RT_PRECISE double nl1 = (rt_absd(nx) + rt_absd(ny)) + rt_absd(nz);
    RT_PRECISE double dl1 = (rt_absd(dx) + rt_absd(dy)) + rt_absd(dz);
    RT_PRECISE double den8 = rt_double(8.0f) * rt_absd(den);
    if (!(den8 < nl1 * dl1))
        return t;
    RT_PRECISE double qx0 = rt_double(o.x) - rt_double(ident ? 0.0f : xi.object_to_world[3]);
    RT_PRECISE double qy0 = rt_double(o.y) - rt_double(ident ? 0.0f : xi.object_to_world[7]);
    RT_PRECISE double qz0 = rt_double(o.z) - rt_double(ident ? 0.0f : xi.object_to_world[11]);
    RT_PRECISE double qx = qx0 - rt_double(ident ? 0.0f : xi.t_lo[0]);
    RT_PRECISE double qy = qy0 - rt_double(ident ? 0.0f : xi.t_lo[1]);
    RT_PRECISE double qz = qz0 - rt_double(ident ? 0.0f : xi.t_lo[2]);
    RT_PRECISE double ox = ident ? qx : rt_inst_inv_row_d(xi, 0u, qx, qy, qz);
    RT_PRECISE double oy = ident ? qy : rt_inst_inv_row_d(xi, 1u, qx, qy, qz);
    RT_PRECISE double oz = ident ? qz : rt_inst_inv_row_d(xi, 2u, qx, qy, qz);
    RT_PRECISE double px = rt_double(v0.x) - ox;
    RT_PRECISE double py = rt_double(v0.y) - oy;
    RT_PRECISE double pz = rt_double(v0.z) - oz;
    RT_PRECISE double num0 = nx * px;
    RT_PRECISE double num1 = num0 + ny * py;
    RT_PRECISE double num = num1 + nz * pz;
    RT_PRECISE float denf = rt_double_to_float(den);
    RT_PRECISE float tr = rt_div(rt_double_to_float(num), denf);
    /* a zero keeps the traversal's signed t (its -0 marks a hit just behind the origin) */
    if (denf == 0.0f || !rt_isfinite(tr) || tr == 0.0f)
        return t;
    return tr < tmin ? tmin : (tr > tmax ? tmax : tr);
}

#endif
