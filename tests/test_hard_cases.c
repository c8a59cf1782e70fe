/* test_hard_cases.c - axis-parallel rays, degenerate triangles, coplanar
 * overlaps. Every scene is generated here; every ray is answered by each backend (rt_hard.h) and
 * decided by the float64 reference.
 *
 * (3) axis-parallel: a grid of axis-aligned boxes; directions with +0 and -0 components, origins
 *     exactly on box faces and edges, tmin = tmax (at 0 and at the hit's own t), denormal
 *     direction components (treated as zero by the kernels, as a GPU flushes them) and huge ones
 *     (1e15 and 1e30, beyond the kernels' documented 2^60 range: reported, must not give a wrong
 *     hit).
 * (4) far from the origin: tests/test_hard_far.c (issue 9's rule).
 * (5) degenerate triangles (zero area: collinear, repeated vertices, a point) are never hit;
 *     needles (1 x 1e-6) and slivers (angles of 1e-5 rad) agree with float64 away from edges.
 * (6) coplanar overlapping triangles (several prims of one mesh, several instances with the same
 *     transform): of hits at equal t the lowest (inst, prim) wins (traverse.h's documented
 *     tie-break), two-level and flat, checked against every candidate's own float t.
 * Each case's rays run as one batch on every backend (rt_hard.h: CPU and GL, two-level and flat,
 * closest and any hit; Embree robust beside); GL must equal the CPU bit for bit on every ray. */
#include "rt_hard.h"
#include "core/kernels/intersect.h"

/* ---------------------------------------------------------------------------- geometry */
typedef struct soup {
    float *pos;
    uint32_t *idx;
    uint32_t nv, nt, cap;
} soup;

static void soup_tri(soup *s, const double a[3], const double b[3], const double c[3])
{
    if (s->nt == s->cap) {
        s->cap = s->cap ? 2 * s->cap : 64;
        s->pos = realloc(s->pos, sizeof(float) * 9 * s->cap);
        s->idx = realloc(s->idx, sizeof(uint32_t) * 3 * s->cap);
        REQUIRE(s->pos && s->idx, "oom");
    }
    const double *v[3] = {a, b, c};
    for (int k = 0; k < 3; ++k) {
        for (int j = 0; j < 3; ++j)
            s->pos[3 * s->nv + j] = (float)v[k][j];
        s->idx[3 * s->nt + k] = s->nv++;
    }
    s->nt++;
}

static void soup_free(soup *s) { free(s->pos), free(s->idx), memset(s, 0, sizeof *s); }

/* An axis-aligned box [lo, hi] as 12 triangles. */
static void soup_box(soup *s, const double lo[3], const double hi[3])
{
    for (int axis = 0; axis < 3; ++axis)
        for (int sg = 0; sg < 2; ++sg) {
            int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
            double q[4][3];
            for (int k = 0; k < 4; ++k) {
                q[k][axis] = sg ? hi[axis] : lo[axis];
                q[k][a1] = (k == 1 || k == 2) ? hi[a1] : lo[a1];
                q[k][a2] = (k >= 2) ? hi[a2] : lo[a2];
            }
            soup_tri(s, q[0], q[1], q[2]);
            soup_tri(s, q[0], q[2], q[3]);
        }
}

static rt_scene *scene_one(const char *name, const soup *g, const double xf[12])
{
    rt_scene *s = rt_scene_new(name);
    REQUIRE(s, "oom");
    hard_add_instance(s, hard_add_mesh(s, g->pos, g->nv, g->idx, g->nt), xf);
    return s;
}

static const double k_identity[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};

/* Tally ray i of a batch (answered on every backend: hard_batch_run) against the reference.
 * Ours' any-hit answer must agree with its closest hit (occluded exactly when something is
 * hit); a disagreement is a mismatch. */
static void judge(const hard_ctx *c, const hard_batch *bt, size_t i, double world_scale, hard_tally t[HARD_BACKENDS],
                  int verbose, const char *cas)
{
    const RtRay ray = bt->rays[i];
    hard_ref ref = hard_reference(c->scene, ray, RT_INVALID_ID, RT_INVALID_ID);
    double dl = sqrt((double)ray.dir.x * ray.dir.x + (double)ray.dir.y * ray.dir.y + (double)ray.dir.z * ray.dir.z);
    double ol = fabs(ray.org.x) + fabs(ray.org.y) + fabs(ray.org.z);
    double tol = (1e-5 * (world_scale + ref.t * dl) + 1e-6 * ol) / dl;
    hard_count_differ(bt, i, t);
    for (int b = 0; b < HARD_BACKENDS; ++b) {
        if (!hard_have((hard_backend)b) || !hard_accepts((hard_backend)b, ray))
            continue;
        RtHit h = bt->hit[b][i];
        t[b].rays++;
        if (hard_ours(b) && bt->occluded[b][i] != (h.prim != RT_INVALID_ID)) {
            t[b].mismatches++;
            if (verbose && t[b].misses + t[b].mismatches <= 3)
                printf("  ANY-HIT %s %s: occluded %d but closest (%u, %u) t %.9g\n", cas, hard_backend_names[b],
                       bt->occluded[b][i], h.inst, h.prim, h.t);
            continue;
        }
        if (hard_agrees(h, &ref, tol))
            continue;
        if (hard_graze(c->scene, ray, h, &ref, tol) || hard_defensible(c->scene, ray, h, &ref) ||
            (ref.t < INFINITY && (ref.t <= (double)ray.tmin + tol || ref.t >= (double)ray.tmax - tol))) {
            t[b].extra++; /* grazing or at an end of [tmin, tmax]: both answers defensible */
            continue;
        }
        if (h.prim == RT_INVALID_ID)
            t[b].misses++;
        else
            t[b].mismatches++;
        if (verbose && b != HARD_EMBREE && t[b].misses + t[b].mismatches <= 3)
            printf("  DISAGREE %s %s: o %a %a %a d %a %a %a [%g, %g]: t %.9g prim %u vs ref %.9g prim %u\n", cas,
                   hard_backend_names[b], ray.org.x, ray.org.y, ray.org.z, ray.dir.x, ray.dir.y, ray.dir.z, ray.tmin,
                   ray.tmax, h.t, h.prim, ref.t, ref.prim);
    }
}

/* Ours (CPU and GL, both trees) with no misses and no mismatches in t. */
static int ours_clean(const hard_tally t[HARD_BACKENDS])
{
    int ok = 1;
    for (int b = 0; b < HARD_BACKENDS; ++b)
        if (hard_ours(b) && hard_have((hard_backend)b))
            ok = ok && t[b].misses == 0 && t[b].mismatches == 0;
    return ok;
}

static uint64_t gl_differ(const hard_tally t[HARD_BACKENDS]) { return t[HARD_GL].differ + t[HARD_GL_FLAT].differ; }

/* ------------------------------------------------------------------- (3) axis-parallel */
#define GRID 4
static void test_axis_parallel(void)
{
    soup g = {0};
    for (int i = 0; i < GRID; ++i)
        for (int j = 0; j < GRID; ++j)
            for (int k = 0; k < GRID; ++k) {
                double lo[3] = {3.0 * i, 3.0 * j, 3.0 * k}, hi[3] = {3.0 * i + 2, 3.0 * j + 2, 3.0 * k + 2};
                soup_box(&g, lo, hi);
            }
    rt_scene *s = scene_one("axis-parallel boxes", &g, k_identity);
    hard_ctx c;
    hard_ctx_init(&c, s, RT_BUILDER_BINNED);
    hard_tally in_range[HARD_BACKENDS], extreme[HARD_BACKENDS], pinned[HARD_BACKENDS], atzero[HARD_BACKENDS];
    memset(in_range, 0, sizeof in_range);
    memset(atzero, 0, sizeof atzero);
    memset(extreme, 0, sizeof extreme);
    memset(pinned, 0, sizeof pinned);
    static const float zeros[2] = {0.0f, -0.0f};
    /* per generated ray its tally: 0 in range (verbose), 1 tmin = tmax = 0, 2 odd in range, 3 huge */
    enum { AP_MAIN, AP_ZERO, AP_ODD, AP_HUGE };
    hard_batch bt = {0};
    uint8_t *cat = malloc(60000 * 6);
    REQUIRE(cat, "out of memory");
    for (int r = 0; r < 60000; ++r) {
        /* origin: on a face plane (x = 3i or 3i+2 exactly), an edge (two such), or free */
        double o[3];
        int on = r % 3; /* 0: free, 1: on a face plane, 2: on an edge line */
        for (int k = 0; k < 3; ++k) {
            double cell = (double)(hard_next() % GRID) * 3.0;
            o[k] = hard_range(-1.0, 3.0 * GRID);
            if (k < on)
                o[k] = cell + (hard_next() & 1 ? 2.0 : 0.0);
        }
        int axis = (int)(hard_next() % 3);
        float d[3];
        d[axis] = hard_next() & 1 ? 1.0f : -1.0f;
        d[(axis + 1) % 3] = zeros[hard_next() & 1];
        d[(axis + 2) % 3] = zeros[hard_next() & 1];
        if (r % 5 == 4) /* a second non-zero component: rays in a face plane */
            d[(axis + 1) % 3] = (float)hard_range(-1, 1);
        RtRay ray = rt_make_ray(make_vec3((float)o[0], (float)o[1], (float)o[2]), make_vec3(d[0], d[1], d[2]), 0.0f,
                                INFINITY);
        cat[hard_batch_add(&bt, ray)] = AP_MAIN;
        /* tmin = tmax = 0: a ray from a face point may or may not see that face (closed interval,
         * t rounded), never another one */
        RtRay zero = ray;
        zero.tmax = 0.0f;
        cat[hard_batch_add(&bt, zero)] = AP_ZERO;
        /* denormal and huge components on the zero axes */
        float odd[4] = {1e-40f, -1e-42f, 1e15f, 1e30f};
        for (int q = 0; q < 4; ++q) {
            RtRay x = ray;
            float *dx = (axis == 0) ? &x.dir.y : &x.dir.x;
            *dx = odd[q];
            if (q >= 2) /* huge: the large component on a zero axis, the old one kept */
                *dx = (hard_next() & 1) ? odd[q] : -odd[q];
            cat[hard_batch_add(&bt, x)] = q < 2 ? AP_ODD : AP_HUGE;
        }
    }
    hard_batch_run(&c, &bt, "axis-parallel");
    /* tmin = tmax at the hit's own t: the same hit must come back (a second batch, from the CPU's
     * first answers, which GL's equal bit for bit or are counted as differing) */
    hard_batch pin = {0};
    for (size_t i = 0; i < bt.n; ++i) {
        hard_tally *t = cat[i] == AP_ZERO ? atzero : cat[i] == AP_HUGE ? extreme : in_range;
        judge(&c, &bt, i, 10.0, t, cat[i] == AP_MAIN, cat[i] == AP_ZERO ? "tmin = tmax = 0" : cat[i] == AP_MAIN ? "axis-parallel" : "odd components");
        RtHit h = bt.hit[HARD_CPU][i];
        if (cat[i] == AP_MAIN && h.prim != RT_INVALID_ID) {
            RtRay r = bt.rays[i];
            r.tmin = r.tmax = h.t;
            hard_batch_add(&pin, r);
        }
    }
    hard_batch_run(&c, &pin, "tmin = tmax at the hit's own t");
    size_t next = 0;
    for (size_t i = 0; i < bt.n; ++i) {
        RtHit h = bt.hit[HARD_CPU][i];
        if (cat[i] != AP_MAIN || h.prim == RT_INVALID_ID)
            continue;
        size_t j = next++;
        hard_count_differ(&pin, j, pinned);
        for (int b = 0; b < HARD_BACKENDS; ++b) {
            /* two-level only: the flat tree's world-space triangle copies have t values of their own */
            if (!hard_ours(b) || hard_tree(b) || !hard_have((hard_backend)b))
                continue;
            RtHit h2 = pin.hit[b][j];
            if (hard_grazing(c.scene, &c.accel[0]->instances[h.inst], bt.rays[i], h))
                continue; /* a grazing hit reports its refined t, which its float test need not find */
            pinned[b].rays++;
            if (h2.prim != h.prim || h2.t != h.t || !pin.occluded[b][j]) {
                pinned[b].mismatches++;
                if (pinned[b].mismatches <= 3)
                    printf("  PINNED %s o %a %a %a d %a %a %a: first (%u, %u) t %a; at tmin = tmax = t: (%u, %u) t %a, "
                           "occluded %d\n",
                           hard_backend_names[b], pin.rays[j].org.x, pin.rays[j].org.y, pin.rays[j].org.z,
                           pin.rays[j].dir.x, pin.rays[j].dir.y, pin.rays[j].dir.z, h.inst, h.prim, h.t, h2.inst,
                           h2.prim, h2.t, pin.occluded[b][j]);
            }
        }
    }
    hard_batch_free(&pin);
    hard_batch_free(&bt);
    free(cat);
    hard_print("axis-parallel", "+-0 dirs, face/edge origins, denormal", in_range, "defensible");
    hard_print("axis-parallel", "tmin = tmax at the hit's own t", pinned, NULL);
    hard_print("axis-parallel", "tmin = tmax = 0", atzero, "defensible");
    hard_print("axis-parallel", "huge components 1e15, 1e30", extreme, "defensible");
    CHECK(ours_clean(in_range), "axis-parallel: ours (CPU or GL, two-level or flat) disagrees with float64");
    CHECK(pinned[HARD_CPU].mismatches == 0 && pinned[HARD_GL].mismatches == 0,
          "tmin = tmax at the hit's t did not return the same hit");
    for (int b = 0; b < HARD_BACKENDS; ++b)
        if (hard_ours(b)) {
            CHECK(atzero[b].mismatches == 0, "tmin = tmax = 0: a wrong hit (%s)", hard_backend_names[b]);
            CHECK(extreme[b].mismatches == 0, "huge components gave a wrong hit on %s (a miss is allowed out of range)",
                  hard_backend_names[b]);
        }
    CHECK(gl_differ(in_range) + gl_differ(atzero) + gl_differ(extreme) + gl_differ(pinned) == 0,
          "axis-parallel: GL and CPU differ on %llu rays",
          (unsigned long long)(gl_differ(in_range) + gl_differ(atzero) + gl_differ(extreme) + gl_differ(pinned)));
    hard_ctx_free(&c);
    rt_scene_release(s);
    soup_free(&g);
}

/* ------------------------------------------------------------------- (5) degenerates */
static void test_degenerate(void)
{
    soup g = {0};
    /* zero-area triangles first: prims 0 .. nd-1 */
    for (int i = 0; i < 200; ++i) {
        double a[3], b[3], c[3];
        for (int k = 0; k < 3; ++k) { /* multiples of 2^-10: the collinear c below is exact in float */
            a[k] = (double)((int)(hard_next() % 2048) - 1024) / 1024.0;
            b[k] = (double)((int)(hard_next() % 2048) - 1024) / 1024.0;
        }
        int kind = i % 4;
        for (int k = 0; k < 3; ++k) {
            if (kind == 0) /* collinear: c = 2b - a, exact */
                c[k] = 2.0 * b[k] - a[k];
            else if (kind == 1) /* repeated vertex */
                c[k] = b[k];
            else if (kind == 2) /* a point */
                b[k] = c[k] = a[k];
            else /* collinear along an axis-aligned line */
                c[k] = k == 0 ? hard_range(-1, 1) : a[k], b[k] = k == 0 ? hard_range(-1, 1) : a[k];
        }
        soup_tri(&g, a, b, c);
    }
    uint32_t nd = g.nt;
    /* needles: long, 1e-6 wide; slivers: a 1e-5 rad angle; placed apart in z slabs */
    for (int i = 0; i < 200; ++i) {
        double z = 2.0 + 0.05 * i, a[3] = {hard_range(-1, 1), hard_range(-1, 1), z}, dir[3], b[3], c[3];
        hard_unit(dir);
        dir[2] = 0.0;
        for (int k = 0; k < 3; ++k)
            b[k] = a[k] + dir[k];
        double w = i % 4 == 1 ? 1e-6 : 1e-4 * hard_range(0.5, 2.0); /* 1e-6: below float resolution */
        c[0] = a[0] + 0.5 * dir[0] - w * dir[1];
        c[1] = a[1] + 0.5 * dir[1] + w * dir[0];
        c[2] = z + (i % 3 == 0 ? 1e-3 : 0.0);
        if (i % 2 == 0) { /* sliver: apex far along */
            c[0] = a[0] + 2.0 * dir[0] - 2.0 * w * dir[1];
            c[1] = a[1] + 2.0 * dir[1] + 2.0 * w * dir[0];
        }
        soup_tri(&g, a, b, c);
    }
    double axis[3] = {0.2, 0.3, 1.0}, tr[3] = {0.5, 0.25, -1.0}, xf[12];
    hard_xform(xf, axis, 0.3, 1.0, tr);
    rt_scene *s = scene_one("degenerates", &g, xf);
    hard_ctx c;
    hard_ctx_init(&c, s, RT_BUILDER_BINNED);
    hard_tally t[HARD_BACKENDS];
    memset(t, 0, sizeof t);
    uint64_t degenerate_hits[HARD_BACKENDS] = {0}, lost_inside[HARD_BACKENDS] = {0};
    double worst_t[HARD_BACKENDS] = {0};
    CHECK(c.accel[0]->dropped_tris == nd, "accel dropped %u of %u zero-area triangles", c.accel[0]->dropped_tris, nd);
    hard_batch bt = {0};
    for (int r = 0; r < 60000; ++r) {
        /* aim at a random point of a random triangle (degenerate ones too: at their vertices) */
        uint32_t tri = (uint32_t)(hard_next() % g.nt);
        double v[3][3], p[3] = {0, 0, 0}, w[3], o[3], d[3], bw[3] = {hard_u01(), hard_u01(), hard_u01()};
        double sum = bw[0] + bw[1] + bw[2];
        for (int k = 0; k < 3; ++k) {
            hard_vertex(&s->meshes[0], tri, k, v[k]);
            for (int j = 0; j < 3; ++j)
                p[j] += bw[k] / sum * v[k][j];
        }
        hard_apply(xf, p, w, 1);
        hard_unit(d);
        for (int k = 0; k < 3; ++k)
            o[k] = w[k] - 3.0 * d[k];
        for (int k = 0; k < 3; ++k)
            d[k] = w[k] - (double)(float)o[k];
        hard_batch_add(&bt, hard_ray(o, d, 0.0f, INFINITY));
    }
    hard_batch_run(&c, &bt, "degenerate/needle/sliver");
    for (size_t i = 0; i < bt.n; ++i) {
        const RtRay ray = bt.rays[i];
        judge(&c, &bt, i, 3.0, t, 0, "degenerate/needle/sliver");
        hard_ref ref = hard_reference(s, ray, RT_INVALID_ID, RT_INVALID_ID);
        /* the reference hit's distance to its triangle's edges, in bands projected onto the
         * plane: a ray error of one band (the float ray itself, its float move into object space)
         * moves the hit by band / cos along the plane, so a grazing ray (cos 3e-4 on a lifted
         * sliver) is not "well inside" at 10 bands - the same scaling as hard_graze */
        double interior = 0.0;
        if (ref.t < INFINITY) {
            double wp[3], tw[3][3], edge, plane;
            for (int k = 0; k < 3; ++k)
                wp[k] = (double)(&ray.org.x)[k] + ref.t * (double)(&ray.dir.x)[k];
            hard_tri_world(s, ref.inst, ref.prim, tw);
            hard_tri_dists(tw, wp, &edge, &plane);
            interior = edge * ref.cosine / hard_band(s, ref.inst, wp);
        }
        for (int b = 0; b < HARD_BACKENDS; ++b)
            if (hard_have((hard_backend)b)) {
                RtHit h = bt.hit[b][i];
                degenerate_hits[b] += h.prim < nd;
                if (interior > 8.0 && (h.prim == RT_INVALID_ID || (h.prim != ref.prim && (double)h.t > ref.t))) {
                    lost_inside[b]++;
                    if (b != HARD_EMBREE && lost_inside[b] <= 3)
                        printf("  LOST %s: o %a %a %a d %a %a %a: (%u, %u) t %.9g, ref prim %u t %.9g %.1f bands inside\n",
                               hard_backend_names[b], ray.org.x, ray.org.y, ray.org.z, ray.dir.x, ray.dir.y, ray.dir.z,
                               h.inst, h.prim, h.t, ref.prim, ref.t, interior);
                }
                if (h.prim != RT_INVALID_ID && h.prim == ref.prim) {
                    double rel = fabs((double)h.t - ref.t) / ref.t;
                    worst_t[b] = rel > worst_t[b] ? rel : worst_t[b];
                }
            }
    }
    hard_batch_free(&bt);
    hard_print("degenerate", "zero-area, needles, slivers", t, "defensible");
    for (int b = 0; b < HARD_BACKENDS; ++b)
        if (hard_have((hard_backend)b))
            printf("degenerate | %-13s zero-area hits %llu, lost hits > 8 bands inside a needle/sliver %llu, "
                   "worst relative t error on the right triangle %.3g\n",
                   hard_backend_names[b], (unsigned long long)degenerate_hits[b], (unsigned long long)lost_inside[b],
                   worst_t[b]);
    for (int b = 0; b < HARD_BACKENDS; ++b)
        if (hard_ours(b) && hard_have((hard_backend)b)) {
            CHECK(degenerate_hits[b] == 0, "a zero-area triangle was hit (%s)", hard_backend_names[b]);
            CHECK(lost_inside[b] == 0, "needles/slivers: hits well inside lost (%s)", hard_backend_names[b]);
        }
    CHECK(gl_differ(t) == 0, "degenerates: GL and CPU differ on %llu rays", (unsigned long long)gl_differ(t));
    /* t on a needle is ill-conditioned (T / det with det ~ its area): the mismatches above are
     * reported; what must hold is that no hit well inside (8 float bands from every edge) is lost */
    hard_ctx_free(&c);
    rt_scene_release(s);
    soup_free(&g);
}

/* -------------------------------------------------------------------- (6) coplanar ties */
/* The expected winner under the documented rule: of all candidates (inst, prim) whose own float
 * t (rt_intersect_tri on the ray as the traversal prepares it) is the smallest, the lowest key;
 * its t as reported (refined if the hit is grazing). */
static void expected_winner(const hard_ctx *c, int flat, RtRay ray, uint32_t *inst, uint32_t *prim, float *tbest)
{
    const rt_scene *s = c->scene;
    *inst = *prim = RT_INVALID_ID;
    *tbest = INFINITY;
    RtInstance walk, flat_inst; /* the walk's instance: the flat tree's is the identity */
    memset(&flat_inst, 0, sizeof flat_inst);
    flat_inst.flags = RT_INST_IDENTITY | RT_INST_FLAT;
    walk = flat_inst;
    vec3 wv[3] = {make_vec3(0, 0, 0), make_vec3(0, 0, 0), make_vec3(0, 0, 0)};
    for (uint32_t i = 0; i < s->num_instances; ++i) {
        const RtInstance *gi = &c->accel[0]->instances[i];
        RtRayPre pre;
        if (flat || (gi->flags & RT_INST_IDENTITY))
            pre = rt_ray_prepare(ray.org, ray.dir);
        else
            pre = rt_ray_prepare(rt_w2o(&c->kd[0], i, ray.org, true), rt_w2o(&c->kd[0], i, ray.dir, false));
        const rt_mesh *m = &s->meshes[s->instances[i].mesh];
        for (uint32_t t = 0; t < m->num_tris; ++t) {
            vec3 v[3];
            for (int k = 0; k < 3; ++k) {
                const float *p = &m->positions[3 * m->indices[3 * t + k]];
                v[k] = make_vec3(p[0], p[1], p[2]);
                if (flat && !(gi->flags & RT_INST_IDENTITY)) { /* the flat tree's world-space copy */
                    double q[3] = {p[0], p[1], p[2]}, w[3];
                    hard_apply(s->instances[i].object_to_world, q, w, 1);
                    v[k] = make_vec3((float)w[0], (float)w[1], (float)w[2]);
                }
            }
            vec3 tuv;
            if (!rt_intersect_tri(pre, v[0], v[1], v[2], ray.tmin, ray.tmax, &tuv))
                continue;
            if (tuv.x < *tbest || (tuv.x == *tbest && rt_key_less(i, t, *inst, *prim))) {
                *tbest = tuv.x;
                *inst = i;
                *prim = t;
                wv[0] = v[0], wv[1] = v[1], wv[2] = v[2];
                walk = flat ? flat_inst : *gi;
            }
        }
    }
    if (*inst != RT_INVALID_ID) /* the winner reports its grazing-hit refined t (xform.h) */
        *tbest = rt_inst_refine_t(walk, ray.org, ray.dir, wv[0], wv[1], wv[2], *tbest, ray.tmin, ray.tmax);
}

static void test_coplanar(void)
{
    /* a mesh of 8 overlapping triangles in the plane z = 1 (integer vertices: exact), placed by
     * three instances: two with the same non-identity transform, one identity */
    soup g = {0};
    for (int i = 0; i < 8; ++i) {
        double a[3] = {-4.0 + (i % 3), -4.0 + (i % 2), 1}, b[3] = {4.0 - (i % 2), -3.0, 1}, cc[3] = {0.0 + (i % 3) - 1, 4.0, 1};
        soup_tri(&g, a, b, cc);
    }
    rt_scene *s = rt_scene_new("coplanar overlaps");
    uint32_t mesh = hard_add_mesh(s, g.pos, g.nv, g.idx, g.nt);
    double axis[3] = {1, 1, 0}, tr[3] = {0.5, 0.0, 0.0}, xf[12];
    hard_xform(xf, axis, 0.4, 2.0, tr);
    hard_add_instance(s, mesh, xf);
    hard_add_instance(s, mesh, xf);
    hard_add_instance(s, mesh, k_identity);
    hard_ctx c;
    hard_ctx_init(&c, s, RT_BUILDER_BINNED);
    hard_tally t[HARD_BACKENDS];
    memset(t, 0, sizeof t);
    uint64_t ties = 0, lowest_overall[HARD_BACKENDS] = {0}, violations[HARD_BACKENDS] = {0};
    hard_batch bt = {0};
    for (int r = 0; r < 40000; ++r) {
        double o[3], d[3];
        int which = r % 3;
        if (which == 2) { /* the identity copy: exact axis ray straight down on integer/half grid */
            o[0] = (double)((int)(hard_next() % 16) - 8) * 0.25;
            o[1] = (double)((int)(hard_next() % 16) - 8) * 0.25;
            o[2] = 5.0;
            d[0] = d[1] = 0.0;
            d[2] = -1.0;
        } else { /* towards the instanced copies */
            double p[3] = {hard_range(-2, 2), hard_range(-2, 2), 1.0}, w[3];
            hard_apply(xf, p, w, 1);
            hard_unit(d);
            for (int k = 0; k < 3; ++k)
                o[k] = w[k] + 5.0 * d[k];
            for (int k = 0; k < 3; ++k)
                d[k] = w[k] - (double)(float)o[k];
        }
        hard_batch_add(&bt, hard_ray(o, d, 0.0f, INFINITY));
    }
    hard_batch_run(&c, &bt, "coplanar");
    for (size_t i = 0; i < bt.n; ++i) {
        const RtRay ray = bt.rays[i];
        judge(&c, &bt, i, 10.0, t, 0, "coplanar");
        for (int f = 0; f < 2; ++f) {
            uint32_t ei, ep;
            float et;
            expected_winner(&c, f, ray, &ei, &ep, &et);
            for (int b = 0; b < HARD_BACKENDS; ++b) { /* the rule holds for ours, CPU and GL alike */
                if (!hard_ours(b) || hard_tree(b) != f || !hard_have((hard_backend)b))
                    continue;
                RtHit h = bt.hit[b][i];
                if (h.inst != ei || h.prim != ep || h.t != et) {
                    violations[b]++;
                    if (violations[b] <= 3)
                        printf("  TIE-BREAK %s: o %a %a %a d %a %a %a got (%u, %u) t %a, rule says (%u, %u) t %a\n",
                               hard_backend_names[b], ray.org.x, ray.org.y, ray.org.z, ray.dir.x, ray.dir.y, ray.dir.z,
                               h.inst, h.prim, h.t, ei, ep, et);
                }
            }
            ties += f == 0 && ei != RT_INVALID_ID;
        }
        hard_ref ref = hard_reference(s, ray, RT_INVALID_ID, RT_INVALID_ID);
        for (int b = 0; b < HARD_BACKENDS; ++b)
            if (hard_have((hard_backend)b)) {
                RtHit h = bt.hit[b][i];
                lowest_overall[b] += h.inst == ref.inst && h.prim == ref.prim;
            }
    }
    hard_batch_free(&bt);
    hard_print("coplanar", "overlapping triangles", t, "defensible");
    for (int b = 0; b < HARD_BACKENDS; ++b)
        if (hard_ours(b) && hard_have((hard_backend)b))
            printf("coplanar | %-13s tie-rule violations %llu of %llu rays (%llu with a hit)\n", hard_backend_names[b],
               (unsigned long long)violations[b], (unsigned long long)t[b].rays, (unsigned long long)ties);
    for (int b = 0; b < HARD_BACKENDS; ++b)
        if (hard_have((hard_backend)b))
            printf("coplanar | %-13s picks the float64 lowest (inst, prim) on %llu of %llu rays\n",
                   hard_backend_names[b], (unsigned long long)lowest_overall[b], (unsigned long long)t[b].rays);
    CHECK(ties > 0, "no coplanar hits generated");
    for (int b = 0; b < HARD_BACKENDS; ++b)
        if (hard_ours(b) && hard_have((hard_backend)b)) {
            CHECK(violations[b] == 0, "the lowest-(inst, prim) tie-break was violated (%s)", hard_backend_names[b]);
            CHECK(t[b].misses == 0, "coplanar: lost hits (%s)", hard_backend_names[b]);
        }
    CHECK(gl_differ(t) == 0, "coplanar: GL and CPU differ on %llu rays", (unsigned long long)gl_differ(t));
    hard_ctx_free(&c);
    rt_scene_release(s);
    soup_free(&g);
}

int main(void)
{
    double t0 = hard_now_ms();
    test_axis_parallel();
    test_degenerate();
    test_coplanar();
    printf("test_hard_cases: %.0f ms\n", hard_now_ms() - t0);
    return hard_finish("test_hard_cases");
}
