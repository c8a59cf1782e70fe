/* test_hard_far.c - precision far from the origin (issue 9), judged by a float64 evaluation of
 * the exact scene: object-space float vertices under the scene's double transforms.
 *
 * Scenes, at 1e3, 1e5, 1e6 and 1e7: a district (a parent transform - translation float cannot
 * represent, rotation - composed in double with each child's: terrain tiles and closed meshes,
 * rotated and non-uniformly scaled) and, at 1e5, issue 9's terrain (one 40 x 40 height field at
 * translation (1e5, -3e4, 2.5e5), scale 50, rays from about 60 units above it). Rays start near
 * the surfaces and aim at random surface points. Every ray runs on every backend (rt_hard.h: CPU
 * and GL, two-level and flat).
 *
 * The rule (issue 9), with delta = 4e-6 (|o - T| + t |d|) + 1e-6 (T the hit instance's
 * translation, t the exact hit's): a ray is decidable when its exact first hit lies farther than
 * delta from its triangle's boundary and every other triangle's (hit or passed by) is farther than
 * delta along the ray from that hit. Decidable rays: the same (inst, prim) and |dt| |d| <= delta,
 * grazing rays included (issue 9's two 2CylinderEngine rays cross a 230-unit sliver at cos 0.0047:
 * the float object-space origin alone would put t 1.6 delta off; xform.h's rt_inst_refine_t
 * recomputes the final t in double). The cosine between ray and normal is printed with failures.
 * Every ray: a reported hit must lie within delta of its triangle, and every exact hit in front of
 * it within delta of its triangle's boundary (a surface that float32 may miss); a reported miss
 * likewise. Then watertightness (rays from inside the closed meshes: no miss) and re-intersection
 * (rays spawned by spawn.h from the CPU's hits: no self-hit) at every distance, and the two
 * 2CylinderEngine rays of issue 9 under the same rule.
 * RT_HARD_FAR_RAYS=N scales the ray counts (default 1: CI's). */
#include "rt_hard.h"
#include "core/kernels/spawn.h"
#include "io/rt_io.h"

static int g_scale = 1;

/* ------------------------------------------------------------------------------ meshes */
static uint32_t mesh_terrain(rt_scene *s, int n)
{
    float *pos = malloc(sizeof(float) * 3 * (size_t)(n + 1) * (n + 1));
    uint32_t *idx = malloc(sizeof(uint32_t) * 6 * (size_t)n * n), nt = 0;
    REQUIRE(pos && idx, "oom");
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            double x = -1.0 + 2.0 * i / n, y = -1.0 + 2.0 * j / n;
            float *p = &pos[3 * (j * (n + 1) + i)];
            p[0] = (float)x;
            p[1] = (float)(0.2 * sin(4.0 * x + 1.0) * cos(3.0 * y) + 0.1 * sin(9.0 * x * y));
            p[2] = (float)y;
        }
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            uint32_t a = (uint32_t)(j * (n + 1) + i), b = a + 1, c = a + (uint32_t)n + 1, d = c + 1;
            uint32_t q[6] = {a, c, b, b, c, d};
            memcpy(&idx[3 * nt], q, sizeof q);
            nt += 2;
        }
    uint32_t m = hard_add_mesh(s, pos, (uint32_t)((n + 1) * (n + 1)), idx, nt);
    free(pos);
    free(idx);
    return m;
}

/* A closed UV sphere of radius 1 (shared vertices, one vertex per pole). */
static uint32_t mesh_sphere(rt_scene *s, int seg, int rings)
{
    uint32_t nv = (uint32_t)(2 + seg * (rings - 1)), nt = 0;
    float *pos = malloc(sizeof(float) * 3 * nv);
    uint32_t *idx = malloc(sizeof(uint32_t) * 6 * (size_t)seg * rings);
    REQUIRE(pos && idx, "oom");
    pos[0] = 0, pos[1] = 1, pos[2] = 0, pos[3] = 0, pos[4] = -1, pos[5] = 0;
    for (int r = 1; r < rings; ++r)
        for (int k = 0; k < seg; ++k) {
            double th = 3.141592653589793 * r / rings, ph = 6.283185307179586 * k / seg;
            float *p = &pos[3 * (2 + (r - 1) * seg + k)];
            p[0] = (float)(sin(th) * cos(ph));
            p[1] = (float)cos(th);
            p[2] = (float)(sin(th) * sin(ph));
        }
#define SV(r, k) ((r) == 0 ? 0u : (r) == rings ? 1u : (uint32_t)(2 + ((r) - 1) * seg + ((k) % seg)))
    for (int r = 0; r < rings; ++r)
        for (int k = 0; k < seg; ++k) {
            uint32_t a = SV(r, k), b = SV(r, k + 1), c = SV(r + 1, k), d = SV(r + 1, k + 1);
            if (r > 0) {
                uint32_t q[3] = {a, b, c};
                memcpy(&idx[3 * nt++], q, sizeof q);
            }
            if (r < rings - 1) {
                uint32_t q[3] = {b, d, c};
                memcpy(&idx[3 * nt++], q, sizeof q);
            }
        }
#undef SV
    uint32_t m = hard_add_mesh(s, pos, nv, idx, nt);
    free(pos);
    free(idx);
    return m;
}

/* ---------------------------------------------------------------------------- transforms */
static void mat_mul(const double a[12], const double b[12], double out[12])
{
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c)
            out[4 * r + c] = a[4 * r] * b[c] + a[4 * r + 1] * b[4 + c] + a[4 * r + 2] * b[8 + c] + (c == 3 ? a[4 * r + 3] : 0.0);
}

/* T(t) R(axis, angle) diag(sx, sy, sz) */
static void xform_nonuniform(double out[12], const double axis[3], double angle, const double sc[3], const double t[3])
{
    hard_xform(out, axis, angle, 1.0, t);
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            out[4 * r + c] *= sc[c];
}

/* ------------------------------------------------------------------- the exact scene */
typedef struct far_scene {
    rt_scene *s;
    double *w;       /* world vertices per (instance, triangle), 9 doubles */
    double *lo, *hi; /* world boxes per (instance, triangle) */
    uint32_t *inst, *prim, n;
    uint32_t closed[8], num_closed; /* instances of closed meshes */
    double center[3];
} far_scene;

static void far_finish(far_scene *f)
{
    const rt_scene *s = f->s;
    uint32_t total = 0;
    for (uint32_t i = 0; i < s->num_instances; ++i)
        total += s->meshes[s->instances[i].mesh].num_tris;
    f->w = malloc(sizeof(double) * 9 * total);
    f->lo = malloc(sizeof(double) * 3 * total);
    f->hi = malloc(sizeof(double) * 3 * total);
    f->inst = malloc(sizeof(uint32_t) * total);
    f->prim = malloc(sizeof(uint32_t) * total);
    REQUIRE(f->w && f->lo && f->hi && f->inst && f->prim, "oom");
    f->n = 0;
    for (uint32_t i = 0; i < s->num_instances; ++i) {
        const rt_mesh *m = &s->meshes[s->instances[i].mesh];
        for (uint32_t t = 0; t < m->num_tris; ++t, ++f->n) {
            double *w = &f->w[9 * f->n];
            for (int k = 0; k < 3; ++k) {
                double v[3];
                hard_vertex(m, t, k, v);
                hard_apply(s->instances[i].object_to_world, v, w + 3 * k, 1);
            }
            for (int c = 0; c < 3; ++c) {
                f->lo[3 * f->n + c] = fmin(w[c], fmin(w[3 + c], w[6 + c]));
                f->hi[3 * f->n + c] = fmax(w[c], fmax(w[3 + c], w[6 + c]));
            }
            f->inst[f->n] = i;
            f->prim[f->n] = t;
        }
    }
}

static void far_free(far_scene *f)
{
    free(f->w), free(f->lo), free(f->hi), free(f->inst), free(f->prim);
    rt_scene_release(f->s);
}

static double v3len(const double a[3]) { return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

/* delta of issue 9 for a hit at t on instance inst */
static double far_delta(const rt_scene *s, uint32_t inst, const double o[3], const double d[3], double t)
{
    const double *m = s->instances[inst].object_to_world;
    double r[3] = {o[0] - m[3], o[1] - m[7], o[2] - m[11]};
    return 4e-6 * (v3len(r) + (t > 0 ? t : 0) * v3len(d)) + 1e-6;
}

/* Distance between the half-line o + s d (s >= 0) and segment [a, b]; *s_at = the ray's s there. */
static double ray_seg_dist(const double o[3], const double d[3], const double a[3], const double b[3], double *s_at)
{
    double e[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w[3] = {o[0] - a[0], o[1] - a[1], o[2] - a[2]};
    double A = d[0] * d[0] + d[1] * d[1] + d[2] * d[2], B = d[0] * e[0] + d[1] * e[1] + d[2] * e[2];
    double C = e[0] * e[0] + e[1] * e[1] + e[2] * e[2], D = d[0] * w[0] + d[1] * w[1] + d[2] * w[2];
    double E = e[0] * w[0] + e[1] * w[1] + e[2] * w[2], den = A * C - B * B, sr = 0, se = 0;
    if (den > 1e-300 * A * C) {
        sr = (B * E - C * D) / den;
        se = (A * E - B * D) / den;
    }
    /* clamp, then re-project each parameter on the other: exact for a convex quadratic */
    for (int it = 0; it < 3; ++it) {
        sr = sr < 0 ? 0 : sr;
        se = se < 0 ? 0 : se > 1 ? 1 : se;
        double ns = (B * se - D) / A;
        sr = ns < 0 ? 0 : ns;
        double ne = C > 0 ? (E + B * sr) / C : 0;
        se = ne < 0 ? 0 : ne > 1 ? 1 : ne;
    }
    double q[3];
    for (int k = 0; k < 3; ++k)
        q[k] = o[k] + sr * d[k] - (a[k] + se * e[k]);
    *s_at = sr;
    return v3len(q);
}

/* Per ray: the exact first hit, and what makes the ray undecidable or an answer defensible. */
typedef struct far_ref {
    double t, b[3];
    uint32_t inst, prim; /* RT_INVALID_ID: miss */
    double bdist;        /* the first hit's distance to its triangle's boundary */
    double cosine;
    int decidable;
} far_ref;

#define FAR_MAX_HITS 64
typedef struct far_event {
    double t, dist; /* exact hit: t and boundary distance; near pass: t of closest approach, -1 */
    double cosine;  /* exact hit: |cos| between the ray and the normal */
    uint32_t k;     /* triangle index in far_scene */
} far_event;

/* Every triangle the ray hits or passes within (its) delta of, into ev (sorted by nothing). */
static int far_events(const far_scene *f, const double o[3], const double d[3], far_event *ev, double tmax)
{
    int n = 0;
    double dl = v3len(d);
    for (uint32_t k = 0; k < f->n; ++k) {
        /* a box test with the largest delta the ray can have up to tmax */
        double pad = far_delta(f->s, f->inst[k], o, d, tmax < 1e30 ? tmax : 1e30), t0 = 0, t1 = tmax;
        const double *lo = &f->lo[3 * k], *hi = &f->hi[3 * k];
        int in = 1;
        for (int c = 0; c < 3 && in; ++c) {
            double a = lo[c] - pad, b = hi[c] + pad;
            if (d[c] == 0) {
                in = o[c] >= a && o[c] <= b;
                continue;
            }
            double ta = (a - o[c]) / d[c], tb = (b - o[c]) / d[c];
            if (ta > tb) {
                double x = ta;
                ta = tb, tb = x;
            }
            t0 = ta > t0 ? ta : t0;
            t1 = tb < t1 ? tb : t1;
            in = t0 <= t1;
        }
        if (!in)
            continue;
        const double *w = &f->w[9 * k];
        double t, bary[3], cs, sa, sb, sc;
        double e0 = ray_seg_dist(o, d, w, w + 3, &sa), e1 = ray_seg_dist(o, d, w + 3, w + 6, &sb),
               e2 = ray_seg_dist(o, d, w + 6, w, &sc);
        double emin = e0, s_at = sa;
        if (e1 < emin)
            emin = e1, s_at = sb;
        if (e2 < emin)
            emin = e2, s_at = sc;
        far_event e;
        e.k = k;
        if (hard_ref_tri(o, d, w, w + 3, w + 6, 0.0, INFINITY, &t, bary, &cs)) {
            double p[3] = {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]}, edge, plane;
            double tw[3][3];
            memcpy(tw, w, sizeof tw);
            hard_tri_dists((const double(*)[3])tw, p, &edge, &plane);
            e.t = t;
            e.dist = edge;
            e.cosine = cs;
        } else {
            /* not hit: the closest approach of the half-line, edges or the origin over the face */
            double a[3] = {w[3] - w[0], w[4] - w[1], w[5] - w[2]}, b[3] = {w[6] - w[0], w[7] - w[1], w[8] - w[2]};
            double nrm[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
            double nl = v3len(nrm), tt, bb[3], cc;
            if (nl > 0) {
                double od[3] = {nrm[0] / nl, nrm[1] / nl, nrm[2] / nl};
                double h = (o[0] - w[0]) * od[0] + (o[1] - w[1]) * od[1] + (o[2] - w[2]) * od[2];
                double nd[3] = {-od[0], -od[1], -od[2]};
                if (hard_ref_tri(o, nd, w, w + 3, w + 6, 0.0, INFINITY, &tt, bb, &cc) && fabs(h) < emin)
                    emin = fabs(h), s_at = 0;
            }
            if (emin > far_delta(f->s, f->inst[k], o, d, s_at))
                continue;
            e.t = s_at;
            e.dist = -1;
            e.cosine = 0;
        }
        (void)dl;
        REQUIRE(n < FAR_MAX_HITS, "too many candidates along one ray");
        ev[n++] = e;
    }
    return n;
}

static far_ref far_reference(const far_scene *f, const double o[3], const double d[3], far_event *ev, int *nev)
{
    far_ref r;
    memset(&r, 0, sizeof r);
    r.t = INFINITY;
    r.inst = r.prim = RT_INVALID_ID;
    *nev = far_events(f, o, d, ev, INFINITY);
    int best = -1;
    for (int i = 0; i < *nev; ++i)
        if (ev[i].dist >= 0 && (best < 0 || ev[i].t < ev[best].t))
            best = i;
    double dl = v3len(d);
    if (best < 0) { /* a miss: decidable when nothing passes within delta */
        r.decidable = *nev == 0;
        return r;
    }
    r.t = ev[best].t;
    r.inst = f->inst[ev[best].k];
    r.prim = f->prim[ev[best].k];
    r.bdist = ev[best].dist;
    r.cosine = ev[best].cosine;
    double delta = far_delta(f->s, r.inst, o, d, r.t);
    r.decidable = r.bdist > delta;
    for (int i = 0; i < *nev && r.decidable; ++i) {
        if (i == best)
            continue;
        double dj = far_delta(f->s, f->inst[ev[i].k], o, d, ev[i].t);
        if (ev[i].t < r.t || fabs(ev[i].t - r.t) * dl <= (delta > dj ? delta : dj))
            r.decidable = 0;
    }
    return r;
}

typedef struct far_tally {
    uint64_t rays, decidable, wrong, undefended; /* wrong: decidable rays failed; undefended: the every-ray rule */
    uint64_t other_tri; /* decidable rays answered with another triangle (or hit / miss swapped) */
    double worst; /* largest |dt| |d| / delta on decidable rays */
} far_tally;

/* Judges one backend's answer h. */
static void far_judge(const far_scene *f, RtRay ray, RtHit h, const far_ref *r, const far_event *ev, int nev,
                      far_tally *t, const char *what, const char *backend)
{
    double o[3] = {ray.org.x, ray.org.y, ray.org.z}, d[3] = {ray.dir.x, ray.dir.y, ray.dir.z}, dl = v3len(d);
    t->rays++;
    int bad = 0;
    if (r->decidable) {
        t->decidable++;
        if (r->inst == RT_INVALID_ID)
            bad = h.prim != RT_INVALID_ID;
        else if (h.inst != r->inst || h.prim != r->prim)
            bad = 1;
        t->other_tri += bad;
        if (!bad && r->inst != RT_INVALID_ID) {
            double q = fabs((double)h.t - r->t) * dl / far_delta(f->s, r->inst, o, d, r->t);
            t->worst = q > t->worst ? q : t->worst;
            bad = q > 1.0;
        }
        t->wrong += bad;
    }
    /* every ray: what was reported is there, and whatever lies in front of it may be missed */
    double th = h.prim == RT_INVALID_ID ? INFINITY : (double)h.t;
    int undefended = 0;
    if (h.prim != RT_INVALID_ID) {
        double w[3][3], p[3], edge, plane;
        hard_tri_world(f->s, h.inst, h.prim, w);
        for (int k = 0; k < 3; ++k)
            p[k] = o[k] + th * d[k];
        hard_tri_dists((const double(*)[3])w, p, &edge, &plane);
        double far = 0;
        {
            /* distance from p to the triangle: the plane distance inside, else the nearest edge */
            double tt, bb[3], cc, n3[3], a[3], b[3];
            for (int k = 0; k < 3; ++k)
                a[k] = w[1][k] - w[0][k], b[k] = w[2][k] - w[0][k];
            n3[0] = a[1] * b[2] - a[2] * b[1], n3[1] = a[2] * b[0] - a[0] * b[2], n3[2] = a[0] * b[1] - a[1] * b[0];
            int inside = hard_ref_tri(p, n3, w[0], w[1], w[2], -INFINITY, INFINITY, &tt, bb, &cc);
            far = inside ? plane : edge;
        }
        undefended |= far > far_delta(f->s, h.inst, o, d, th);
    }
    for (int i = 0; i < nev; ++i)
        if (ev[i].dist >= 0 && ev[i].t * dl < th * dl - far_delta(f->s, f->inst[ev[i].k], o, d, ev[i].t) &&
            ev[i].dist > far_delta(f->s, f->inst[ev[i].k], o, d, ev[i].t) &&
            !(f->inst[ev[i].k] == h.inst && f->prim[ev[i].k] == h.prim))
            undefended = 1;
    t->undefended += undefended;
    if ((bad || undefended) && t->wrong + t->undefended <= 3)
        printf("  WRONG %s %s: o %.9g %.9g %.9g d %.9g %.9g %.9g: (%u, %u) t %.9g vs exact (%u, %u) t %.9g cos %.3g%s%s\n", what,
               backend, o[0], o[1], o[2], d[0], d[1], d[2], h.inst, h.prim, h.t, r->inst, r->prim, r->t, r->cosine,
               r->decidable ? " decidable" : "", undefended ? " undefended" : "");
}

static void far_print(const char *what, const char *backend, const far_tally *t)
{
    printf("far | %-28s | %-9s | rays %6llu  decidable %6llu  wrong %4llu  undefended %4llu  worst |dt||d|/delta %.3g"
           "  (another triangle %llu)\n", what, backend, (unsigned long long)t->rays,
           (unsigned long long)t->decidable, (unsigned long long)t->wrong, (unsigned long long)t->undefended, t->worst,
           (unsigned long long)t->other_tri);
}

/* ----------------------------------------------------------------------- the scenes */
/* issue 9's district, centred at scale * (1, 0.004, -1.333) + 0.37: a parent rotated about a
 * tilted axis; terrain tiles (each its own child: rotated, scaled (50, 40, 60)-ish) and closed
 * meshes (spheres, scaled non-uniformly). */
static void scene_district(far_scene *f, double scale, const char *name)
{
    memset(f, 0, sizeof *f);
    f->s = rt_scene_new(name);
    REQUIRE(f->s, "oom");
    uint32_t terrain = mesh_terrain(f->s, 24), sphere = mesh_sphere(f->s, 16, 10);
    double parent[12], axis[3] = {0.2, 1.0, 0.1}, tr[3] = {scale + 0.37, 0.004 * scale + 0.37, -1.333 * scale + 0.37};
    double one[3] = {1, 1, 1};
    xform_nonuniform(parent, axis, 0.7, one, tr);
    for (int k = 0; k < 3; ++k)
        f->center[k] = tr[k];
    for (int c = 0; c < 6; ++c) {
        double local[12], world[12], ax[3], sc[3] = {hard_range(40, 60), hard_range(30, 50), hard_range(40, 60)};
        double lt[3] = {(c % 3 - 1) * 95.0 + hard_range(-3, 3), hard_range(-2, 2), (c / 3 - 0.5) * 100.0};
        ax[0] = hard_range(-0.1, 0.1), ax[1] = 1.0, ax[2] = hard_range(-0.1, 0.1);
        xform_nonuniform(local, ax, hard_range(0, 6.28), sc, lt);
        mat_mul(parent, local, world);
        hard_add_instance(f->s, terrain, world);
    }
    for (int c = 0; c < 3; ++c) {
        double local[12], world[12], ax[3], sc[3] = {hard_range(6, 12), hard_range(4, 9), hard_range(6, 12)};
        double lt[3] = {hard_range(-120, 120), hard_range(8, 20), hard_range(-80, 80)};
        hard_unit(ax);
        xform_nonuniform(local, ax, hard_range(0, 6.28), sc, lt);
        mat_mul(parent, local, world);
        f->closed[f->num_closed++] = hard_add_instance(f->s, sphere, world);
    }
    far_finish(f);
}

/* issue 9's terrain: one 40 x 40 height field, translation (1e5, -3e4, 2.5e5), scale 50 */
static void scene_terrain(far_scene *f)
{
    memset(f, 0, sizeof *f);
    f->s = rt_scene_new("issue 9 terrain");
    REQUIRE(f->s, "oom");
    uint32_t terrain = mesh_terrain(f->s, 40);
    double xf[12], axis[3] = {0, 1, 0}, tr[3] = {1e5, -3e4, 2.5e5};
    hard_xform(xf, axis, 0.0, 50.0, tr);
    hard_add_instance(f->s, terrain, xf);
    memcpy(f->center, tr, sizeof tr);
    far_finish(f);
}

/* A random point on a random triangle of instance inst (world, double), and its world normal. */
static void surface_point(const far_scene *f, uint32_t inst, double p[3])
{
    uint32_t first = 0;
    while (f->inst[first] != inst)
        ++first;
    uint32_t cnt = f->s->meshes[f->s->instances[inst].mesh].num_tris;
    const double *w = &f->w[9 * (first + (uint32_t)(hard_next() % cnt))];
    double a = hard_u01(), b = hard_u01();
    if (a + b > 1)
        a = 1 - a, b = 1 - b;
    for (int k = 0; k < 3; ++k)
        p[k] = (1 - a - b) * w[k] + a * w[3 + k] + b * w[6 + k];
}

/* Primary rays: from 5..60 units above a surface point (the parent's up, about), at another. */
static void add_primary_rays(const far_scene *f, hard_batch *bt, int n)
{
    const rt_scene *s = f->s;
    for (int r = 0; r < n; ++r) {
        double a[3], b[3], o[3], d[3];
        surface_point(f, (uint32_t)(hard_next() % s->num_instances), a);
        surface_point(f, (uint32_t)(hard_next() % s->num_instances), b);
        double up = hard_range(5, 60);
        for (int k = 0; k < 3; ++k)
            o[k] = a[k] + (k == 1 ? up : hard_range(-20, 20));
        double sc = hard_range(0.005, 2.0);
        for (int k = 0; k < 3; ++k)
            d[k] = (b[k] - (double)(float)o[k]) * sc;
        if (r % 3 == 0) /* downwards, at the terrain below */
            d[0] = hard_range(-0.6, 0.6), d[1] = -1, d[2] = hard_range(-0.6, 0.6);
        hard_batch_add(bt, hard_ray(o, d, 0.0f, INFINITY));
    }
}

static const int k_backends[] = {HARD_CPU, HARD_CPU_FLAT, HARD_GL, HARD_GL_FLAT};

/* Primary rays judged by the rule; returns the wrong + undefended count of ours. */
static uint64_t run_primary(const far_scene *f, int n, const char *what)
{
    hard_ctx c;
    hard_ctx_init(&c, f->s, RT_BUILDER_BINNED);
    hard_batch bt = {0};
    add_primary_rays(f, &bt, n);
    hard_batch_run(&c, &bt, what);
    far_tally t[HARD_BACKENDS];
    memset(t, 0, sizeof t);
    far_event *ev = malloc(sizeof *ev * FAR_MAX_HITS);
    REQUIRE(ev, "oom");
    uint64_t differ = 0;
    for (size_t i = 0; i < bt.n; ++i) {
        RtRay ray = bt.rays[i];
        double o[3] = {ray.org.x, ray.org.y, ray.org.z}, d[3] = {ray.dir.x, ray.dir.y, ray.dir.z};
        int nev = 0;
        far_ref r = far_reference(f, o, d, ev, &nev);
        for (size_t b = 0; b < sizeof k_backends / sizeof *k_backends; ++b) {
            int be = k_backends[b];
            if (!hard_have((hard_backend)be))
                continue;
            far_judge(f, ray, bt.hit[be][i], &r, ev, nev, &t[be], what, hard_backend_names[be]);
            if (hard_is_gl(be))
                differ += bt.differ[be][i];
        }
    }
    uint64_t bad = 0;
    for (size_t b = 0; b < sizeof k_backends / sizeof *k_backends; ++b)
        if (hard_have((hard_backend)k_backends[b])) {
            far_print(what, hard_backend_names[k_backends[b]], &t[k_backends[b]]);
            if (!hard_tree(k_backends[b])) /* flat: world-space float triangles, reported only */
                bad += t[k_backends[b]].wrong + t[k_backends[b]].undefended;
        }
    CHECK(differ == 0, "%s: GL and CPU differ on %llu rays", what, (unsigned long long)differ);
    CHECK(t[HARD_CPU].decidable * 2 > t[HARD_CPU].rays, "%s: only %llu of %llu rays decidable", what,
          (unsigned long long)t[HARD_CPU].decidable, (unsigned long long)t[HARD_CPU].rays);
    free(ev);
    hard_batch_free(&bt);
    hard_ctx_free(&c);
    return bad;
}

/* Watertightness (rays from inside the closed meshes hit something) and re-intersection
 * (spawned rays do not hit the triangle they leave), every backend. */
static void run_closed_and_spawn(const far_scene *f, int n, const char *what)
{
    hard_ctx c;
    hard_ctx_init(&c, f->s, RT_BUILDER_BINNED);
    const rt_scene *s = f->s;
    hard_batch inside = {0}, prim = {0}, spawn = {0};
    for (int r = 0; r < n; ++r) {
        uint32_t inst = f->closed[hard_next() % f->num_closed];
        double po[3], o[3], d[3];
        hard_unit(po);
        double rad = hard_range(0.0, 0.9);
        for (int k = 0; k < 3; ++k)
            po[k] *= rad;
        hard_apply(s->instances[inst].object_to_world, po, o, 1);
        hard_unit(d);
        hard_batch_add(&inside, hard_ray(o, d, 0.0f, INFINITY));
    }
    add_primary_rays(f, &prim, n);
    hard_batch_run(&c, &inside, what);
    uint64_t leaks[HARD_BACKENDS] = {0};
    for (size_t i = 0; i < inside.n; ++i)
        for (size_t b = 0; b < sizeof k_backends / sizeof *k_backends; ++b)
            if (hard_have((hard_backend)k_backends[b]))
                leaks[k_backends[b]] += inside.hit[k_backends[b]][i].prim == RT_INVALID_ID;
    /* spawned rays from the CPU's primary hits, through spawn.h, into random directions */
    uint32_t *from = malloc(sizeof(uint32_t) * 2 * (size_t)n);
    REQUIRE(from, "oom");
    for (size_t i = 0; i < prim.n; ++i) {
        RtHit h = hard_trace(&c, HARD_CPU, prim.rays[i]);
        if (h.prim == RT_INVALID_ID)
            continue;
        const RtInstance *gi = &c.accel[0]->instances[h.inst];
        const rt_mesh *m = &s->meshes[s->instances[h.inst].mesh];
        const float *f0 = &m->positions[3 * m->indices[3 * h.prim]], *f1 = &m->positions[3 * m->indices[3 * h.prim + 1]],
                    *f2 = &m->positions[3 * m->indices[3 * h.prim + 2]];
        vec3 v0 = make_vec3(f0[0], f0[1], f0[2]), v1 = make_vec3(f1[0], f1[1], f1[2]), v2 = make_vec3(f2[0], f2[1], f2[2]);
        vec3 pobj = v3_add(v3_add(v3_scale(v0, 1.0f - h.u - h.v), v3_scale(v1, h.u)), v3_scale(v2, h.v));
        vec3 P = rt_inst_point_to_world(*gi, pobj);
        vec3 err = rt_spawn_error(*gi, rt_spawn_obj_magnitude(h.u, h.v, v0, v1, v2));
        vec3 ng = rt_inst_normal_to_world(*gi, v3_cross(v3_sub(v1, v0), v3_sub(v2, v0)));
        double nl = sqrt((double)ng.x * ng.x + (double)ng.y * ng.y + (double)ng.z * ng.z);
        ng = make_vec3((float)(ng.x / nl), (float)(ng.y / nl), (float)(ng.z / nl));
        double dd[3];
        hard_unit(dd);
        if (i % 2) /* grazing: nearly in the plane */
            for (int k = 0; k < 3; ++k)
                dd[k] -= 0.999 * (dd[0] * ng.x + dd[1] * ng.y + dd[2] * ng.z) * v3_get(ng, (uint32_t)k);
        vec3 dir = make_vec3((float)dd[0], (float)dd[1], (float)dd[2]);
        from[2 * spawn.n] = h.inst;
        from[2 * spawn.n + 1] = h.prim;
        hard_batch_add(&spawn, rt_spawn_ray(P, err, ng, dir));
    }
    hard_batch_run(&c, &spawn, what);
    uint64_t self[HARD_BACKENDS] = {0};
    for (size_t i = 0; i < spawn.n; ++i)
        for (size_t b = 0; b < sizeof k_backends / sizeof *k_backends; ++b) {
            int be = k_backends[b];
            if (hard_have((hard_backend)be))
                self[be] += spawn.hit[be][i].inst == from[2 * i] && spawn.hit[be][i].prim == from[2 * i + 1];
        }
    for (size_t b = 0; b < sizeof k_backends / sizeof *k_backends; ++b) {
        int be = k_backends[b];
        if (!hard_have((hard_backend)be))
            continue;
        printf("far | %-28s | %-9s | inside rays %6zu  misses %4llu | spawned %6zu  self-hits %4llu\n", what,
               hard_backend_names[be], inside.n, (unsigned long long)leaks[be], spawn.n, (unsigned long long)self[be]);
        /* flat: world copies rounded to float can collapse into dropped, degenerate triangles
         * (at 1e7 the float grid is 1 unit): reported only */
        CHECK(leaks[be] == 0 || hard_tree(be), "%s %s: %llu rays from inside a closed mesh missed", what,
              hard_backend_names[be], (unsigned long long)leaks[be]);
        CHECK(self[be] == 0, "%s %s: %llu spawned rays hit the triangle they left", what, hard_backend_names[be],
              (unsigned long long)self[be]);
    }
    free(from);
    hard_batch_free(&inside);
    hard_batch_free(&prim);
    hard_batch_free(&spawn);
    hard_ctx_free(&c);
}

/* Issue 9's two 2CylinderEngine rays (instances placed far from their object origin). */
static void run_engine(void)
{
    const char *path = RT_SHARED_DIR "/scenes/two_cylinder_engine/2CylinderEngine.glb";
    far_scene f;
    memset(&f, 0, sizeof f);
    if (rt_scene_load(path, &f.s) != RT_OK) {
        CHECK(0, "%s does not load: %s", path, rt_last_error());
        return;
    }
    far_finish(&f);
    static const float rays[2][6] = {{113.8225f, 49.1493f, 78.0997f, -1.22749f, 0.564609f, 0.427638f},
                                     {-298.993f, 25.3265f, -62.3806f, -0.0636231f, -0.823477f, 0.818999f}};
    hard_ctx c;
    hard_ctx_init(&c, f.s, RT_BUILDER_BINNED);
    hard_batch bt = {0};
    for (int r = 0; r < 2; ++r)
        hard_batch_add(&bt, rt_make_ray(make_vec3(rays[r][0], rays[r][1], rays[r][2]),
                                        make_vec3(rays[r][3], rays[r][4], rays[r][5]), 0.0f, INFINITY));
    hard_batch_run(&c, &bt, "2CylinderEngine");
    far_event ev[FAR_MAX_HITS];
    for (size_t i = 0; i < bt.n; ++i) {
        double o[3] = {bt.rays[i].org.x, bt.rays[i].org.y, bt.rays[i].org.z};
        double d[3] = {bt.rays[i].dir.x, bt.rays[i].dir.y, bt.rays[i].dir.z};
        int nev = 0;
        far_ref r = far_reference(&f, o, d, ev, &nev);
        CHECK(r.decidable, "2CylinderEngine ray %zu: not decidable (the regression needs it to be)", i);
        for (size_t b = 0; b < sizeof k_backends / sizeof *k_backends; ++b) {
            int be = k_backends[b];
            if (!hard_have((hard_backend)be))
                continue;
            far_tally t;
            memset(&t, 0, sizeof t);
            far_judge(&f, bt.rays[i], bt.hit[be][i], &r, ev, nev, &t, "2CylinderEngine", hard_backend_names[be]);
            printf("2CylinderEngine ray %zu %-9s: (%u, %u) t %.9g, exact (%u, %u) t %.9g, cos %.3g, |dt||d|/delta %.3g\n",
                   i, hard_backend_names[be], bt.hit[be][i].inst, bt.hit[be][i].prim, bt.hit[be][i].t, r.inst, r.prim,
                   r.t, r.cosine, t.worst);
            CHECK(t.wrong == 0 && t.undefended == 0, "2CylinderEngine ray %zu (%s) fails the rule", i,
                  hard_backend_names[be]);
        }
    }
    hard_batch_free(&bt);
    hard_ctx_free(&c);
    far_free(&f);
}

int main(void)
{
    double t0 = hard_now_ms();
    const char *env = getenv("RT_HARD_FAR_RAYS");
    if (env && atoi(env) > 0)
        g_scale = atoi(env);
    static const int exps[4] = {3, 5, 6, 7};
    for (int e = 0; e < 4; ++e) {
        char name[64];
        snprintf(name, sizeof name, "district 1e%d", exps[e]);
        far_scene f;
        scene_district(&f, pow(10.0, exps[e]), name);
        uint64_t bad = run_primary(&f, 800 * g_scale, name);
        CHECK(bad == 0, "%s: %llu rays fail issue 9's rule", name, (unsigned long long)bad);
        run_closed_and_spawn(&f, 300 * g_scale, name);
        rt_accel_desc d;
        memset(&d, 0, sizeof d);
        d.build = rt_build_desc_defaults(d.build);
        d.flatten = RT_FLATTEN_AUTO;
        rt_accel *a = NULL;
        REQUIRE(rt_accel_build(f.s, &d, &a) == RT_OK, "build");
        CHECK(!(a->instances[0].flags & RT_INST_FLAT), "%s: auto mode flattened a scene where it costs the bound", name);
        rt_accel_release(a);
        far_free(&f);
    }
    far_scene f;
    scene_terrain(&f);
    uint64_t bad = run_primary(&f, 800 * g_scale, "issue 9 terrain");
    CHECK(bad == 0, "issue 9 terrain: %llu rays fail issue 9's rule", (unsigned long long)bad);
    far_free(&f);
    run_engine();
    printf("test_hard_far: %.0f ms\n", hard_now_ms() - t0);
    return hard_finish("test_hard_far");
}
