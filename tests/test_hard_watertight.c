/* test_hard_watertight.c - rays from inside closed meshes never escape.
 *
 * Shapes (generated here), each one instance with a non-identity transform (rotation about an
 * odd axis, scale, translation): a subdivided cube (shared vertices), a perturbed icosphere
 * (radially jittered, star-shaped but not convex), and a grid of quads folded into a 2 x 1 x 0.5
 * box whose seams duplicate vertices at identical coordinates (shared edges by position only,
 * alternating quad diagonals). Rays start strictly inside: random directions, rays aimed exactly
 * at vertices (the world-space vertex minus the origin), at edge midpoints and random edge points,
 * and axis-parallel rays. Every ray must hit (a miss is a leak); the hit's t is compared to the
 * float64 reference (a mismatch: |t - t_ref| beyond 1e-5 of the scale, away from grazing angles).
 * The any-hit query must report every such ray occluded (a free ray counts as a miss too).
 * Ours (two-level and flat, CPU and GL) must have zero misses, GL must answer every ray exactly
 * as the CPU does; Embree robust's count is reported beside.
 *
 * Then the same subdivided cube split into six instances, one per face, each face stored once in
 * a canonical frame and placed by its own transform: shared edges now come from different float
 * transforms, so watertightness is not guaranteed by construction; the leak rate is reported. */
#include "rt_hard.h"

#define RAYS_PER_KIND 70000

typedef struct geo {
    float *pos;
    uint32_t nv, cap_v;
    uint32_t *idx;
    uint32_t nt, cap_t;
} geo;

static uint32_t geo_vertex(geo *g, double x, double y, double z)
{
    if (g->nv == g->cap_v) {
        g->cap_v = g->cap_v ? 2 * g->cap_v : 256;
        g->pos = realloc(g->pos, sizeof(float) * 3 * g->cap_v);
        REQUIRE(g->pos, "oom");
    }
    g->pos[3 * g->nv] = (float)x;
    g->pos[3 * g->nv + 1] = (float)y;
    g->pos[3 * g->nv + 2] = (float)z;
    return g->nv++;
}

static void geo_tri(geo *g, uint32_t a, uint32_t b, uint32_t c)
{
    if (g->nt == g->cap_t) {
        g->cap_t = g->cap_t ? 2 * g->cap_t : 256;
        g->idx = realloc(g->idx, sizeof(uint32_t) * 3 * g->cap_t);
        REQUIRE(g->idx, "oom");
    }
    g->idx[3 * g->nt] = a;
    g->idx[3 * g->nt + 1] = b;
    g->idx[3 * g->nt + 2] = c;
    g->nt++;
}

static void geo_free(geo *g) { free(g->pos), free(g->idx), memset(g, 0, sizeof *g); }

/* Cube [-1,1]^3, n x n quads a face, vertices shared by lattice position. */
static void make_cube(geo *g, int n)
{
    int side = n + 1;
    uint32_t *id = malloc(sizeof(uint32_t) * (size_t)side * side * side);
    REQUIRE(id, "oom");
    for (int i = 0; i < side * side * side; ++i)
        id[i] = UINT32_MAX;
    for (int axis = 0; axis < 3; ++axis)
        for (int sgn = 0; sgn < 2; ++sgn)
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) {
                    uint32_t q[4];
                    int di[4] = {0, 1, 1, 0}, dj[4] = {0, 0, 1, 1};
                    for (int k = 0; k < 4; ++k) {
                        int l[3];
                        l[axis] = sgn ? n : 0;
                        l[(axis + 1) % 3] = i + di[k];
                        l[(axis + 2) % 3] = j + dj[k];
                        int key = (l[0] * side + l[1]) * side + l[2];
                        if (id[key] == UINT32_MAX)
                            id[key] = geo_vertex(g, -1.0 + 2.0 * l[0] / n, -1.0 + 2.0 * l[1] / n, -1.0 + 2.0 * l[2] / n);
                        q[k] = id[key];
                    }
                    if (sgn) {
                        geo_tri(g, q[0], q[1], q[2]);
                        geo_tri(g, q[0], q[2], q[3]);
                    } else {
                        geo_tri(g, q[0], q[2], q[1]);
                        geo_tri(g, q[0], q[3], q[2]);
                    }
                }
    free(id);
}

/* Icosphere with 'levels' subdivisions, vertices pushed radially by a factor in [0.9, 1.1]. */
static void make_icosphere(geo *g, int levels)
{
    const double t = (1.0 + sqrt(5.0)) / 2.0;
    double v[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                       {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    static const int f[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8},   {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                                 {3, 8, 9},  {4, 9, 5},  {2, 4, 11},  {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    /* unit vertices in double, subdivided with a midpoint cache (a linear scan: small meshes) */
    int cap = 12 + 30 * (1 << (2 * levels));
    double(*p)[3] = malloc(sizeof *p * (size_t)cap);
    int(*tri)[3] = malloc(sizeof *tri * (size_t)(20 << (2 * levels)));
    int(*mid)[3] = malloc(sizeof *mid * (size_t)cap); /* (a, b, midpoint) */
    REQUIRE(p && tri && mid, "oom");
    int np = 12, nt = 20, nm = 0;
    for (int i = 0; i < 12; ++i) {
        double l = sqrt(v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2]);
        for (int k = 0; k < 3; ++k)
            p[i][k] = v[i][k] / l;
    }
    memcpy(tri, f, sizeof f);
    for (int lv = 0; lv < levels; ++lv) {
        int(*nt2)[3] = malloc(sizeof *nt2 * (size_t)nt * 4);
        REQUIRE(nt2, "oom");
        nm = 0;
        for (int i = 0; i < nt; ++i) {
            int m[3];
            for (int e = 0; e < 3; ++e) {
                int a = tri[i][e], b = tri[i][(e + 1) % 3], lo = a < b ? a : b, hi = a < b ? b : a, found = -1;
                for (int k = 0; k < nm; ++k)
                    if (mid[k][0] == lo && mid[k][1] == hi)
                        found = mid[k][2];
                if (found < 0) {
                    double q[3], l = 0;
                    for (int k = 0; k < 3; ++k) {
                        q[k] = 0.5 * (p[a][k] + p[b][k]);
                        l += q[k] * q[k];
                    }
                    for (int k = 0; k < 3; ++k)
                        p[np][k] = q[k] / sqrt(l);
                    mid[nm][0] = lo, mid[nm][1] = hi, mid[nm][2] = np;
                    found = np++;
                    nm++;
                }
                m[e] = found;
            }
            int a = tri[i][0], b = tri[i][1], c = tri[i][2];
            int q[4][3] = {{a, m[0], m[2]}, {b, m[1], m[0]}, {c, m[2], m[1]}, {m[0], m[1], m[2]}};
            memcpy(nt2[4 * i], q, sizeof q);
        }
        free(tri);
        tri = nt2;
        nt *= 4;
    }
    for (int i = 0; i < np; ++i) {
        double r = hard_range(0.9, 1.1);
        geo_vertex(g, p[i][0] * r, p[i][1] * r, p[i][2] * r);
    }
    for (int i = 0; i < nt; ++i)
        geo_tri(g, (uint32_t)tri[i][0], (uint32_t)tri[i][1], (uint32_t)tri[i][2]);
    free(p);
    free(tri);
    free(mid);
}

/* A box [-1,1] x [-0.5,0.5] x [-0.25,0.25] from six m x m grids folded from a net: every face has
 * its own vertices, seams coincide by position only; diagonals alternate per quad. */
static void make_folded_box(geo *g, int m)
{
    const double h[3] = {1.0, 0.5, 0.25};
    for (int axis = 0; axis < 3; ++axis)
        for (int sgn = 0; sgn < 2; ++sgn) {
            uint32_t base = g->nv;
            int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
            for (int i = 0; i <= m; ++i)
                for (int j = 0; j <= m; ++j) {
                    double c[3];
                    c[axis] = sgn ? h[axis] : -h[axis];
                    c[a1] = -h[a1] + 2.0 * h[a1] * i / m;
                    c[a2] = -h[a2] + 2.0 * h[a2] * j / m;
                    geo_vertex(g, c[0], c[1], c[2]);
                }
            for (int i = 0; i < m; ++i)
                for (int j = 0; j < m; ++j) {
                    uint32_t q0 = base + (uint32_t)(i * (m + 1) + j), q1 = q0 + (uint32_t)(m + 1), q2 = q1 + 1, q3 = q0 + 1;
                    if ((i + j) % 2) {
                        geo_tri(g, q0, q1, q2);
                        geo_tri(g, q0, q2, q3);
                    } else {
                        geo_tri(g, q0, q1, q3);
                        geo_tri(g, q1, q2, q3);
                    }
                }
        }
}

/* ------------------------------------------------------------------------ ray generation */
typedef int (*inside_fn)(void *arg, double p[3]); /* a random object-space point strictly inside */

static int inside_cube(void *arg, double p[3])
{
    (void)arg;
    for (int k = 0; k < 3; ++k)
        p[k] = hard_range(-0.97, 0.97);
    return 1;
}

static int inside_sphere(void *arg, double p[3])
{
    (void)arg;
    double d[3], r = 0.85 * cbrt(hard_u01());
    hard_unit(d);
    for (int k = 0; k < 3; ++k)
        p[k] = d[k] * r;
    return 1;
}

static int inside_box(void *arg, double p[3])
{
    (void)arg;
    const double h[3] = {1.0, 0.5, 0.25};
    for (int k = 0; k < 3; ++k)
        p[k] = hard_range(-0.97, 0.97) * h[k];
    return 1;
}

/* Run all ray kinds from inside one closed shape; tally per backend. A t that disagrees with the
 * reference at a silhouette edge of the (non-convex) icosphere, where the ray touches the edge
 * exactly, is counted as an edge graze, not a mismatch. */
static void run_shape(const char *name, const rt_scene *s, inside_fn inside, hard_tally tally[HARD_BACKENDS],
                      uint64_t *total_rays)
{
    hard_ctx c;
    hard_ctx_init(&c, s, RT_BUILDER_BINNED);
    const rt_instance *in0 = &s->instances[0];
    const rt_mesh *m = &s->meshes[in0->mesh];
    static const char *kinds[] = {"random dir", "at vertex", "at edge midpoint", "at edge point", "axis-parallel"};
    /* every kind's rays in one batch (one GL call per tree and query): kind = index / RAYS_PER_KIND */
    hard_batch bt = {0};
    for (int kind = 0; kind < 5; ++kind)
        for (int r = 0; r < RAYS_PER_KIND; ++r) {
            double po[3], o[3], d[3];
            inside(NULL, po);
            hard_apply(in0->object_to_world, po, o, 1);
            if (kind == 0) {
                hard_unit(d);
                double len = exp2(hard_range(-4, 4));
                for (int k = 0; k < 3; ++k)
                    d[k] *= len;
            } else if (kind == 4) {
                memset(d, 0, sizeof d);
                d[r % 3] = (r / 3) % 2 ? -1.0 : 1.0;
                if ((r / 6) % 2) /* -0 components too */
                    d[(r + 1) % 3] = -0.0;
            } else {
                uint32_t tri = (uint32_t)(hard_next() % m->num_tris);
                int e = (int)(hard_next() % 3);
                double a[3], b[3], target[3], w[3];
                hard_vertex(m, tri, e, a);
                hard_vertex(m, tri, (e + 1) % 3, b);
                double sp = kind == 1 ? 0.0 : kind == 2 ? 0.5 : hard_u01();
                for (int k = 0; k < 3; ++k)
                    target[k] = a[k] + sp * (b[k] - a[k]);
                hard_apply(in0->object_to_world, target, w, 1);
                /* the ray starts at the float origin: aim from there */
                for (int k = 0; k < 3; ++k)
                    d[k] = w[k] - (double)(float)o[k];
            }
            hard_batch_add(&bt, hard_ray(o, d, 0.0f, INFINITY));
        }
    hard_batch_run(&c, &bt, name);
    for (int kind = 0; kind < 5; ++kind) {
        hard_tally t[HARD_BACKENDS];
        memset(t, 0, sizeof t);
        for (size_t i = (size_t)kind * RAYS_PER_KIND; i < (size_t)(kind + 1) * RAYS_PER_KIND; ++i) {
            RtRay ray = bt.rays[i];
            hard_ref ref = hard_reference(s, ray, RT_INVALID_ID, RT_INVALID_ID);
            double dl = sqrt((double)ray.dir.x * ray.dir.x + (double)ray.dir.y * ray.dir.y + (double)ray.dir.z * ray.dir.z);
            double ol = fabs(ray.org.x) + fabs(ray.org.y) + fabs(ray.org.z);
            hard_count_differ(&bt, i, t);
            for (int b = 0; b < HARD_BACKENDS; ++b) {
                if (!hard_have((hard_backend)b))
                    continue;
                RtHit h = bt.hit[b][i];
                t[b].rays++;
                /* from inside a closed mesh every ray is occluded too: a free any-hit ray leaks */
                if (h.prim == RT_INVALID_ID || (hard_ours(b) && !bt.occluded[b][i])) {
                    t[b].misses++;
                    if (b != HARD_EMBREE && t[b].misses <= 3)
                        printf("  LEAK %s %s %s: o %a %a %a d %a %a %a (ref t %.9g prim %u; closest prim %u, "
                               "occluded %d)\n",
                               name, kinds[kind], hard_backend_names[b], ray.org.x, ray.org.y, ray.org.z, ray.dir.x,
                               ray.dir.y, ray.dir.z, ref.t, ref.prim, h.prim, bt.occluded[b][i]);
                    continue;
                }
                double tol = 1e-5 * (1.0 + ol + ref.t * dl) / dl;
                if (ref.t < INFINITY && !hard_agrees(h, &ref, tol)) {
                    if (hard_graze(s, ray, h, &ref, tol)) { /* grazing a fold's edge: either is right */
                        t[b].extra++;
                        continue;
                    }
                    t[b].mismatches++;
                    if (b != HARD_EMBREE && t[b].mismatches <= 3)
                        printf("  MISMATCH %s %s %s: t %.9g vs ref %.9g (cos %.3g, ref cos %.3g, u %g v %g)\n", name,
                               kinds[kind], hard_backend_names[b], h.t, ref.t, hard_hit_cosine(s, ray, h), ref.cosine,
                               h.u, h.v);
                }
            }
            CHECK(ref.t < INFINITY, "%s: the reference misses from inside (o %g %g %g)", name, ray.org.x, ray.org.y,
                  ray.org.z);
        }
        char cas[64];
        snprintf(cas, sizeof cas, "%s, %s", name, kinds[kind]);
        hard_print("watertight", cas, t, "edge-grazes");
        hard_sum(tally, t);
        *total_rays += RAYS_PER_KIND;
    }
    hard_batch_free(&bt);
    hard_ctx_free(&c);
}

static rt_scene *scene_of(const char *name, const geo *g, const double xf[12])
{
    rt_scene *s = rt_scene_new(name);
    REQUIRE(s, "oom");
    uint32_t mesh = hard_add_mesh(s, g->pos, g->nv, g->idx, g->nt);
    hard_add_instance(s, mesh, xf);
    return s;
}

/* ------------------------------------------------------------- one shape, six instances */
static void split_cube(int n, hard_tally t[HARD_BACKENDS])
{
    /* the +z face of the [-1,1]^3 cube, outward normal +z */
    geo g = {0};
    for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j)
            geo_vertex(&g, -1.0 + 2.0 * i / n, -1.0 + 2.0 * j / n, 1.0);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            uint32_t q0 = (uint32_t)(i * (n + 1) + j), q1 = q0 + (uint32_t)(n + 1);
            geo_tri(&g, q0, q1, q1 + 1);
            geo_tri(&g, q0, q1 + 1, q0 + 1);
        }
    rt_scene *s = rt_scene_new("split cube");
    uint32_t mesh = hard_add_mesh(s, g.pos, g.nv, g.idx, g.nt);
    /* the common placement A, then per face a signed permutation R_k taking +z to that face */
    double axis[3] = {0.3, -0.8, 0.5}, tr[3] = {2.25, -1.5, 0.75}, A[12];
    hard_xform(A, axis, 0.7, 1.7, tr);
    static const double R[6][9] = {{1, 0, 0, 0, 1, 0, 0, 0, 1},  {1, 0, 0, 0, -1, 0, 0, 0, -1},
                                   {0, 0, 1, 1, 0, 0, 0, 1, 0},  {0, 0, -1, -1, 0, 0, 0, 1, 0},
                                   {0, 1, 0, 0, 0, 1, 1, 0, 0},  {0, -1, 0, 0, 0, -1, 1, 0, 0}};
    for (int k = 0; k < 6; ++k) {
        double M[12];
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j)
                M[4 * i + j] = A[4 * i] * R[k][j] + A[4 * i + 1] * R[k][3 + j] + A[4 * i + 2] * R[k][6 + j];
            M[4 * i + 3] = A[4 * i + 3];
        }
        hard_add_instance(s, mesh, M);
    }
    hard_ctx c;
    hard_ctx_init(&c, s, RT_BUILDER_BINNED);
    memset(t, 0, sizeof(hard_tally) * HARD_BACKENDS);
    hard_batch bt = {0};
    for (int r = 0; r < 4 * RAYS_PER_KIND; ++r) {
        double po[3], o[3], d[3], w[3];
        inside_cube(NULL, po);
        hard_apply(A, po, o, 1);
        if (r % 2) { /* aim at a seam: a point on a cube edge (two coordinates +-1) */
            double q[3];
            int free_axis = (int)(hard_next() % 3);
            for (int k = 0; k < 3; ++k)
                q[k] = k == free_axis ? (r % 4 == 1 ? hard_range(-1, 1) : -1.0 + 2.0 * (double)(hard_next() % (uint64_t)(n + 1)) / n)
                                      : (hard_next() & 1 ? 1.0 : -1.0);
            hard_apply(A, q, w, 1);
            for (int k = 0; k < 3; ++k)
                d[k] = w[k] - (double)(float)o[k];
        } else {
            hard_unit(d);
        }
        hard_batch_add(&bt, hard_ray(o, d, 0.0f, INFINITY));
    }
    hard_batch_run(&c, &bt, "split cube");
    for (size_t i = 0; i < bt.n; ++i) {
        hard_count_differ(&bt, i, t);
        for (int b = 0; b < HARD_BACKENDS; ++b) {
            if (!hard_have((hard_backend)b))
                continue;
            t[b].rays++;
            t[b].misses += bt.hit[b][i].prim == RT_INVALID_ID || (hard_ours(b) && !bt.occluded[b][i]);
        }
    }
    hard_batch_free(&bt);
    hard_print("watertight", "cube split over 6 instances (leaks)", t, NULL);
    for (int b = 0; b < HARD_BACKENDS; ++b)
        if (hard_have((hard_backend)b))
            printf("watertight | split cube leak rate %-13s %.3g%% (%llu of %llu)\n", hard_backend_names[b],
                   100.0 * (double)t[b].misses / (double)t[b].rays, (unsigned long long)t[b].misses,
                   (unsigned long long)t[b].rays);
    hard_ctx_free(&c);
    rt_scene_release(s);
    geo_free(&g);
}

int main(void)
{
    double t0 = hard_now_ms();
    hard_tally all[HARD_BACKENDS];
    memset(all, 0, sizeof all);
    uint64_t total = 0;
    double axis1[3] = {1, 2, 3}, tr1[3] = {1.5, -2.25, 0.625}, xf[12];

    geo g = {0};
    make_cube(&g, 6);
    hard_xform(xf, axis1, 0.9, 1.3, tr1);
    rt_scene *s = scene_of("subdivided cube", &g, xf);
    run_shape("subdivided cube", s, inside_cube, all, &total);
    rt_scene_release(s);
    geo_free(&g);

    make_icosphere(&g, 2);
    double axis2[3] = {-0.4, 0.1, 0.9}, tr2[3] = {-3.0, 0.1, 7.5};
    hard_xform(xf, axis2, 2.1, 0.6, tr2);
    s = scene_of("perturbed icosphere", &g, xf);
    run_shape("perturbed icosphere", s, inside_sphere, all, &total);
    rt_scene_release(s);
    geo_free(&g);

    make_folded_box(&g, 5);
    double axis3[3] = {0.7, 0.7, -0.1}, tr3[3] = {10.0, 20.0, -5.0};
    hard_xform(xf, axis3, -1.2, 2.5, tr3);
    s = scene_of("folded grid box", &g, xf);
    run_shape("folded grid box", s, inside_box, all, &total);
    rt_scene_release(s);
    geo_free(&g);

    hard_print("watertight", "TOTAL closed meshes", all, "edge-grazes");
    CHECK(total >= 1000000, "only %llu rays", (unsigned long long)total);
    CHECK(all[HARD_CPU].misses == 0, "%llu rays escaped the two-level traversal",
          (unsigned long long)all[HARD_CPU].misses);
    CHECK(all[HARD_CPU_FLAT].misses == 0, "%llu rays escaped the flat traversal",
          (unsigned long long)all[HARD_CPU_FLAT].misses);
    CHECK(all[HARD_CPU].mismatches == 0 && all[HARD_CPU_FLAT].mismatches == 0, "t disagrees with float64");
    CHECK(all[HARD_GL].misses == 0 && all[HARD_GL_FLAT].misses == 0, "%llu / %llu rays escaped on GL (two-level / flat)",
          (unsigned long long)all[HARD_GL].misses, (unsigned long long)all[HARD_GL_FLAT].misses);
    CHECK(all[HARD_GL].mismatches == 0 && all[HARD_GL_FLAT].mismatches == 0, "GL: t disagrees with float64");
    CHECK(all[HARD_GL].differ == 0 && all[HARD_GL_FLAT].differ == 0,
          "GL and CPU differ on %llu / %llu rays (two-level / flat)", (unsigned long long)all[HARD_GL].differ,
          (unsigned long long)all[HARD_GL_FLAT].differ);

    hard_tally split[HARD_BACKENDS];
    split_cube(6, split);
    CHECK(split[HARD_CPU].rays > 0, "split cube ran");
    CHECK(split[HARD_GL].differ == 0 && split[HARD_GL_FLAT].differ == 0, "split cube: GL and CPU differ");
    printf("test_hard_watertight: %.0f ms\n", hard_now_ms() - t0);
    return hard_finish("test_hard_watertight");
}
