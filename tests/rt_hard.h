/* rt_hard.h - what the hard-case tests (tests/test_hard_*.c) share: generated scenes, the
 * float64 brute-force reference that decides, the backends under test, and the per-case tally.
 *
 * Backends: HARD_CPU is the roped traversal (rt_trace_closest on the accel's arrays),
 * HARD_CPU_FLAT the same on the flattened single-level tree, HARD_GL / HARD_GL_FLAT the same two
 * trees on the GL compute backend (shaders/rays.comp through rt_gl_trace_rays, under OSMesa /
 * llvmpipe here and in CI), HARD_EMBREE Embree 3 with RTC_SCENE_FLAG_ROBUST (apps/embree_oracle.c,
 * linked into these tests by tests/hard.cmake).
 *
 * GL work is batched: a case collects its rays in a hard_batch, hard_batch_run answers all of
 * them on every backend at once (closest hit, and any hit on ours and GL), and the case tallies
 * from the batch. hard_batch_run also compares GL's answers with the CPU's bit for bit (t, u, v,
 * prim, inst; the occlusion flag) and counts the differing rays per GL row (expected 0): the two
 * backends run the same kernel source, so any difference is a bug, not rounding. One GL context
 * serves the whole test executable (hard_gl); no GL context is a failure, never a skip.
 *
 * The reference: every triangle of every instance, the ray moved into object space with the
 * double-precision world_to_object of the scene (the exact inverse of the placement, not the float
 * copy the kernels use), a double-precision ray/triangle test with closed edges. It is the truth
 * up to double rounding (about 1e-16 relative); tests compare with tolerances far above that. */
#ifndef RT_HARD_H
#define RT_HARD_H
#include "rt_test.h"
#include "core/rt_accel.h"
#include "core/rt_scene.h"
#include "core/kernels/traverse.h"
#ifdef RT_HAVE_EMBREE
#include "apps/rt_embree.h"
#endif
#ifdef RT_HAVE_GL
#include "backend_gl/rt_gl_render.h"
#endif
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* ---------------------------------------------------------------------------- randomness */
static uint64_t hard_rng = 0x243F6A8885A308D3ull;
static inline uint64_t hard_next(void)
{
    uint64_t z = (hard_rng += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
static inline double hard_u01(void) { return (double)(hard_next() >> 11) * 0x1.0p-53; }
static inline double hard_range(double a, double b) { return a + (b - a) * hard_u01(); }
static inline void hard_unit(double d[3])
{
    double z = 2.0 * hard_u01() - 1.0, a = 6.283185307179586 * hard_u01(), r = sqrt(1.0 - z * z);
    d[0] = r * cos(a);
    d[1] = r * sin(a);
    d[2] = z;
}

static inline double hard_now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e3 + (double)t.tv_nsec * 1e-6;
}

/* ------------------------------------------------------------------------ scene building */
/* A mesh from float positions and indices (copied); returns its id. */
static inline uint32_t hard_add_mesh(rt_scene *s, const float *pos, uint32_t nv, const uint32_t *idx, uint32_t nt)
{
    rt_mesh *m = rt_scene_add_mesh(s);
    REQUIRE(m, "out of memory");
    m->positions = malloc(sizeof(float) * 3 * (nv ? nv : 1));
    m->indices = malloc(sizeof(uint32_t) * 3 * (nt ? nt : 1));
    m->tri_submesh = calloc(nt ? nt : 1, sizeof(uint32_t));
    REQUIRE(m->positions && m->indices && m->tri_submesh, "out of memory");
    memcpy(m->positions, pos, sizeof(float) * 3 * nv);
    memcpy(m->indices, idx, sizeof(uint32_t) * 3 * nt);
    m->num_vertices = nv;
    m->num_tris = nt;
    m->num_submeshes = 1;
    return s->num_meshes - 1;
}

static inline uint32_t hard_add_instance(rt_scene *s, uint32_t mesh, const double xf[12])
{
    rt_instance *in = rt_scene_add_instance(s);
    REQUIRE(in, "out of memory");
    in->mesh = mesh;
    in->node = -1;
    REQUIRE(rt_instance_set_transform(in, xf), "singular transform");
    return s->num_instances - 1;
}

/* object_to_world = T(t) R(axis, angle) S(scale), row-major 3x4. */
static inline void hard_xform(double out[12], const double axis[3], double angle, double scale, const double t[3])
{
    double n = sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    double x = axis[0] / n, y = axis[1] / n, z = axis[2] / n, c = cos(angle), s = sin(angle), C = 1.0 - c;
    double r[9] = {c + x * x * C,     x * y * C - z * s, x * z * C + y * s, y * x * C + z * s, c + y * y * C,
                   y * z * C - x * s, z * x * C - y * s, z * y * C + x * s, c + z * z * C};
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j)
            out[4 * i + j] = r[3 * i + j] * scale;
        out[4 * i + 3] = t[i];
    }
}

static inline void hard_apply(const double m[12], const double p[3], double out[3], int point)
{
    for (int r = 0; r < 3; ++r)
        out[r] = m[4 * r] * p[0] + m[4 * r + 1] * p[1] + m[4 * r + 2] * p[2] + (point ? m[4 * r + 3] : 0.0);
}

/* Triangle t of mesh m, vertex k, as doubles. */
static inline void hard_vertex(const rt_mesh *m, uint32_t t, int k, double out[3])
{
    const float *p = &m->positions[3 * (size_t)m->indices[3 * (size_t)t + k]];
    out[0] = p[0];
    out[1] = p[1];
    out[2] = p[2];
}

/* ----------------------------------------------------------------------- the reference */
typedef struct hard_ref {
    double t;       /* INFINITY: miss */
    uint32_t inst, prim;
    double b[3];    /* barycentrics of the hit (weights of v0, v1, v2) */
    double cosine;  /* |cos| between the ray and the triangle's normal */
} hard_ref;

/* Double-precision ray/triangle test with closed edges: edge functions by the scalar triple
 * product relative to the origin (signs agree with the watertight test's in exact arithmetic). */
static inline int hard_ref_tri(const double o[3], const double d[3], const double a[3], const double b[3],
                               const double c[3], double tmin, double tmax, double *t, double bary[3], double *cosine)
{
    double A[3], B[3], C[3];
    for (int k = 0; k < 3; ++k) {
        A[k] = a[k] - o[k];
        B[k] = b[k] - o[k];
        C[k] = c[k] - o[k];
    }
#define HARD_TRIPLE(P, Q)                                                                                    \
    (d[0] * (P[1] * Q[2] - P[2] * Q[1]) + d[1] * (P[2] * Q[0] - P[0] * Q[2]) + d[2] * (P[0] * Q[1] - P[1] * Q[0]))
    double u = HARD_TRIPLE(C, B), v = HARD_TRIPLE(A, C), w = HARD_TRIPLE(B, A);
#undef HARD_TRIPLE
    if ((u < 0 || v < 0 || w < 0) && (u > 0 || v > 0 || w > 0))
        return 0;
    double det = u + v + w;
    if (det == 0.0)
        return 0;
    double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    double nd = n[0] * d[0] + n[1] * d[1] + n[2] * d[2];
    if (nd == 0.0)
        return 0;
    double tt = (n[0] * A[0] + n[1] * A[1] + n[2] * A[2]) / nd;
    if (!(tt >= tmin && tt <= tmax))
        return 0;
    *t = tt;
    bary[0] = u / det;
    bary[1] = v / det;
    bary[2] = w / det;
    double nl = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), dl = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    *cosine = fabs(nd) / (nl * dl);
    return 1;
}

/* Closest hit by brute force; skip_inst/skip_prim (RT_INVALID_ID: none) is left out. */
static inline hard_ref hard_reference(const rt_scene *s, RtRay ray, uint32_t skip_inst, uint32_t skip_prim)
{
    hard_ref r = {INFINITY, RT_INVALID_ID, RT_INVALID_ID, {0, 0, 0}, 0};
    double wo[3] = {ray.org.x, ray.org.y, ray.org.z}, wd[3] = {ray.dir.x, ray.dir.y, ray.dir.z};
    for (uint32_t i = 0; i < s->num_instances; ++i) {
        const rt_instance *in = &s->instances[i];
        const rt_mesh *m = &s->meshes[in->mesh];
        double o[3], d[3];
        hard_apply(in->world_to_object, wo, o, 1);
        hard_apply(in->world_to_object, wd, d, 0);
        for (uint32_t t = 0; t < m->num_tris; ++t) {
            if (i == skip_inst && t == skip_prim)
                continue;
            double a[3], b[3], c[3], tt, bary[3], cs;
            hard_vertex(m, t, 0, a);
            hard_vertex(m, t, 1, b);
            hard_vertex(m, t, 2, c);
            if (!isfinite(a[0] + a[1] + a[2] + b[0] + b[1] + b[2] + c[0] + c[1] + c[2]))
                continue;
            if (hard_ref_tri(o, d, a, b, c, ray.tmin, r.t < ray.tmax ? r.t : ray.tmax, &tt, bary, &cs) &&
                (tt < r.t || (tt == r.t && rt_key_less(i, t, r.inst, r.prim)))) {
                r.t = tt;
                r.inst = i;
                r.prim = t;
                memcpy(r.b, bary, sizeof bary);
                r.cosine = cs;
            }
        }
    }
    return r;
}

/* ------------------------------------------------------------------------- the backends */
typedef enum hard_backend {
    HARD_CPU = 0,      /* roped two-level traversal */
    HARD_CPU_FLAT = 1, /* roped traversal of the flattened single-level tree */
    HARD_GL = 2,       /* HARD_CPU's tree on the GL backend (batched only) */
    HARD_GL_FLAT = 3,  /* HARD_CPU_FLAT's tree on the GL backend (batched only) */
    HARD_EMBREE = 4,   /* Embree 3, RTC_SCENE_FLAG_ROBUST */
    HARD_BACKENDS = 5
} hard_backend;
static const char *const hard_backend_names[HARD_BACKENDS] = {"ours", "ours-flat", "gl", "gl-flat", "embree-robust"};

static inline int hard_is_gl(int b) { return b == HARD_GL || b == HARD_GL_FLAT; }
/* The tree a backend of ours traverses: 0 two-level, 1 flat. */
static inline int hard_tree(int b) { return b == HARD_CPU_FLAT || b == HARD_GL_FLAT; }
/* Ours: the backends that share the kernels (CPU and GL), held to zero misses and mismatches. */
static inline int hard_ours(int b) { return b != HARD_EMBREE; }

/* ----------------------------------------------------------------- the one GL context */
#ifdef RT_HAVE_GL
static rt_gl *hard_gl_context;
static double hard_gl_ms; /* wall time spent in rt_gl_trace_rays, all batches */
static int hard_gl_calls;

static inline rt_gl *hard_gl(void)
{
    if (!hard_gl_context) {
        rt_gl_desc desc;
        rt_gl_desc_init(&desc);
        REQUIRE(rt_gl_create(&desc, &hard_gl_context) == RT_OK, "no GL context (OSMesa expected): %s", rt_last_error());
        printf("GL: %s, %s\n", rt_gl_get_info(hard_gl_context)->renderer, rt_gl_get_info(hard_gl_context)->version);
    }
    return hard_gl_context;
}
#endif

/* What main returns: releases the GL context, reports GL's share of the time, finishes. */
static inline int hard_finish(const char *name)
{
#ifdef RT_HAVE_GL
    printf("%s: GL batches %d, %.0f ms in rt_gl_trace_rays\n", name, hard_gl_calls, hard_gl_ms);
    if (hard_gl_context)
        rt_gl_release(hard_gl_context);
    hard_gl_context = NULL;
#else
    CHECK(0, "built without the GL backend (backend_gl): the hard cases need it");
#endif
    return rt_test_finish(name);
}

typedef struct hard_ctx {
    const rt_scene *scene;
    rt_accel *accel[2]; /* two-level, flat */
    RtKernelData kd[2];
#ifdef RT_HAVE_EMBREE
    rt_embree *embree;
#endif
    double build_ms[2];
} hard_ctx;

static inline void hard_ctx_init(hard_ctx *c, const rt_scene *s, rt_builder builder)
{
    memset(c, 0, sizeof *c);
    c->scene = s;
    for (int f = 0; f < 2; ++f) {
        rt_accel_desc d;
        memset(&d, 0, sizeof d);
        d.build.builder = builder;
        d.build = rt_build_desc_defaults(d.build);
        d.flatten = f ? RT_FLATTEN_ON : RT_FLATTEN_OFF;
        double t0 = hard_now_ms();
        rt_status st = rt_accel_build(s, &d, &c->accel[f]);
        c->build_ms[f] = hard_now_ms() - t0;
        REQUIRE(st == RT_OK, "%s: accel build (%s) failed: %s", s->source, f ? "flat" : "two-level", rt_last_error());
        c->kd[f] = rt_accel_kernel_data(c->accel[f]);
        c->kd[f].render = NULL;
    }
#ifdef RT_HAVE_EMBREE
    REQUIRE(rt_embree_create(s, 1, 1, &c->embree) == RT_OK, "%s: embree: %s", s->source, rt_last_error());
#endif
}

/* Whether two-level hit h of ray is grazing (xform.h's rt_inst_refine_t recomputes its t). */
static inline int hard_grazing(const rt_scene *s, const RtInstance *gi, RtRay ray, RtHit h)
{
    const rt_mesh *m = &s->meshes[s->instances[h.inst].mesh];
    vec3 v[3];
    for (int k = 0; k < 3; ++k) {
        const float *p = &m->positions[3 * m->indices[3 * h.prim + k]];
        v[k] = make_vec3(p[0], p[1], p[2]);
    }
    return rt_inst_refine_t(*gi, ray.org, ray.dir, v[0], v[1], v[2], -1.0f, -INFINITY, INFINITY) != -1.0f;
}

static inline void hard_ctx_free(hard_ctx *c)
{
    for (int f = 0; f < 2; ++f)
        rt_accel_release(c->accel[f]);
#ifdef RT_HAVE_EMBREE
    rt_embree_release(c->embree);
#endif
}

static inline int hard_have(hard_backend b)
{
    int ok = b < HARD_BACKENDS;
#ifndef RT_HAVE_EMBREE
    ok = ok && b != HARD_EMBREE;
#endif
#ifndef RT_HAVE_GL
    ok = ok && !hard_is_gl(b);
#endif
    return ok;
}

/* Embree asserts (aborts) on rays outside its valid range: components beyond FLT_LARGE
 * (1.844e18), see embree's RayK::valid(). Such rays are not given to it. */
static inline int hard_accepts(hard_backend b, RtRay r)
{
    if (b != HARD_EMBREE)
        return 1;
    const float big = 1.844e18f;
    return fabsf(r.org.x) < big && fabsf(r.org.y) < big && fabsf(r.org.z) < big && fabsf(r.dir.x) < big &&
           fabsf(r.dir.y) < big && fabsf(r.dir.z) < big;
}

/* Closest hit of one ray on backend b (not GL: GL is batched, hard_batch_run). */
static inline RtHit hard_trace(const hard_ctx *c, hard_backend b, RtRay ray)
{
    RtTraceStats st = {0, 0, 0, 0};
    switch (b) {
    case HARD_CPU: return rt_trace_closest(&c->kd[0], ray, &st);
    case HARD_CPU_FLAT: return rt_trace_closest(&c->kd[1], ray, &st);
#ifdef RT_HAVE_EMBREE
    case HARD_EMBREE: return rt_embree_closest(c->embree, ray);
#endif
    default: break;
    }
    REQUIRE(0, "backend %d not in this build", (int)b);
    return rt_miss_hit();
}

/* ----------------------------------------------------------------------------- batches */
typedef struct hard_batch {
    RtRay *rays;
    size_t n, cap;
    RtHit *hit[HARD_BACKENDS];       /* closest hits; Embree: a miss where it does not accept the ray */
    uint8_t *occluded[HARD_BACKENDS]; /* any-hit answers of ours (CPU and GL) */
    uint8_t *differ[HARD_BACKENDS];   /* GL rows: 1 where closest or any hit differs from the CPU's */
    double gl_ms;
} hard_batch;

static inline size_t hard_batch_add(hard_batch *bt, RtRay r)
{
    if (bt->n == bt->cap) {
        bt->cap = bt->cap ? 2 * bt->cap : 1024;
        bt->rays = realloc(bt->rays, bt->cap * sizeof *bt->rays);
        REQUIRE(bt->rays, "out of memory");
    }
    bt->rays[bt->n] = r;
    return bt->n++;
}

static inline void hard_batch_free(hard_batch *bt)
{
    free(bt->rays);
    for (int b = 0; b < HARD_BACKENDS; ++b) {
        free(bt->hit[b]);
        free(bt->occluded[b]);
        free(bt->differ[b]);
    }
    memset(bt, 0, sizeof *bt);
}

static inline int hard_same_hit(RtHit a, RtHit b)
{
    return rt_as_uint(a.t) == rt_as_uint(b.t) && rt_as_uint(a.u) == rt_as_uint(b.u) &&
           rt_as_uint(a.v) == rt_as_uint(b.v) && a.prim == b.prim && a.inst == b.inst;
}

/* Answers every ray of the batch on every backend of this build; GL in one call per tree and
 * query kind, on the executable's one context. 'what' names the case in messages. */
static inline void hard_batch_run(const hard_ctx *c, hard_batch *bt, const char *what)
{
    const size_t n = bt->n, m = n ? n : 1;
    for (int b = 0; b < HARD_BACKENDS; ++b) {
        free(bt->hit[b]);
        free(bt->occluded[b]);
        free(bt->differ[b]);
        bt->hit[b] = malloc(m * sizeof(RtHit));
        bt->occluded[b] = calloc(m, 1);
        bt->differ[b] = calloc(m, 1);
        REQUIRE(bt->hit[b] && bt->occluded[b] && bt->differ[b], "out of memory");
    }
    for (size_t i = 0; i < n; ++i)
        for (int b = 0; b < HARD_BACKENDS; ++b) {
            if (!hard_have((hard_backend)b) || hard_is_gl(b))
                continue;
            bt->hit[b][i] = hard_accepts((hard_backend)b, bt->rays[i]) ? hard_trace(c, (hard_backend)b, bt->rays[i])
                                                                         : rt_miss_hit();
            if (b != HARD_EMBREE) {
                RtTraceStats st = {0, 0, 0, 0};
                bt->occluded[b][i] = rt_trace_any(&c->kd[hard_tree(b)], bt->rays[i], &st);
            }
        }
#ifdef RT_HAVE_GL
    RtHit *any = malloc(m * sizeof *any);
    REQUIRE(any, "out of memory");
    for (int b = HARD_GL; b <= HARD_GL_FLAT && n; ++b) { /* n = 0: nothing to compile a shader for */
        const int f = hard_tree(b), cpu = f ? HARD_CPU_FLAT : HARD_CPU;
        double t0 = hard_now_ms();
        REQUIRE(rt_gl_trace_rays(hard_gl(), c->accel[f], bt->rays, n, 0, bt->hit[b], NULL, NULL) == RT_OK,
                "%s: GL closest hits (%s): %s", what, hard_backend_names[b], rt_last_error());
        REQUIRE(rt_gl_trace_rays(hard_gl(), c->accel[f], bt->rays, n, 1, any, NULL, NULL) == RT_OK,
                "%s: GL any hits (%s): %s", what, hard_backend_names[b], rt_last_error());
        double ms = hard_now_ms() - t0;
        bt->gl_ms += ms;
        hard_gl_ms += ms;
        hard_gl_calls += 2;
        size_t listed = 0;
        for (size_t i = 0; i < n; ++i) {
            RtHit g = bt->hit[b][i], h = bt->hit[cpu][i];
            bt->occluded[b][i] = any[i].t == 0.0f;
            bt->differ[b][i] = !hard_same_hit(g, h) || bt->occluded[b][i] != bt->occluded[cpu][i];
            if (bt->differ[b][i] && listed++ < 3) {
                const RtRay *r = &bt->rays[i];
                printf("  GL != CPU %s %s: o %a %a %a d %a %a %a [%a, %a]: GL (%u, %u) t %a u %a v %a occ %d, "
                       "CPU (%u, %u) t %a u %a v %a occ %d\n",
                       what, hard_backend_names[b], r->org.x, r->org.y, r->org.z, r->dir.x, r->dir.y, r->dir.z,
                       r->tmin, r->tmax, g.inst, g.prim, g.t, g.u, g.v, bt->occluded[b][i], h.inst, h.prim, h.t,
                       h.u, h.v, bt->occluded[cpu][i]);
            }
        }
    }
    free(any);
#else
    (void)what;
#endif
}

/* ----------------------------------------------------------------------------- the tally */
typedef struct hard_tally {
    uint64_t rays, misses, self_hits, mismatches, extra; /* extra: a case-specific count */
    uint64_t differ; /* GL rows: rays whose answers differ from the CPU's in any bit */
} hard_tally;

static inline void hard_sum(hard_tally *dst, const hard_tally *src)
{
    for (int b = 0; b < HARD_BACKENDS; ++b) {
        dst[b].rays += src[b].rays;
        dst[b].misses += src[b].misses;
        dst[b].self_hits += src[b].self_hits;
        dst[b].mismatches += src[b].mismatches;
        dst[b].extra += src[b].extra;
        dst[b].differ += src[b].differ;
    }
}

/* Adds ray i's GL-vs-CPU differences to the tally's GL rows. */
static inline void hard_count_differ(const hard_batch *bt, size_t i, hard_tally *t)
{
    for (int b = HARD_GL; b <= HARD_GL_FLAT; ++b)
        if (hard_have((hard_backend)b))
            t[b].differ += bt->differ[b][i];
}

static inline void hard_print(const char *test, const char *cas, const hard_tally t[HARD_BACKENDS],
                              const char *extra_name)
{
    for (int b = 0; b < HARD_BACKENDS; ++b) {
        if (!hard_have((hard_backend)b))
            continue;
        printf("%s | %-34s | %-13s | rays %8llu  misses %6llu  self-hits %6llu  mismatches %6llu", test, cas,
               hard_backend_names[b], (unsigned long long)t[b].rays, (unsigned long long)t[b].misses,
               (unsigned long long)t[b].self_hits, (unsigned long long)t[b].mismatches);
        if (extra_name)
            printf("  %s %llu", extra_name, (unsigned long long)t[b].extra);
        if (hard_is_gl(b))
            printf("  gl-vs-cpu-differing %llu", (unsigned long long)t[b].differ);
        printf("\n");
    }
}

static inline RtRay hard_ray(const double o[3], const double d[3], float tmin, float tmax)
{
    return rt_make_ray(make_vec3((float)o[0], (float)o[1], (float)o[2]), make_vec3((float)d[0], (float)d[1], (float)d[2]),
                       tmin, tmax);
}

/* A hit agrees with the reference when both miss, or both hit at t within tol (relative to the
 * world-space distance scale) - the triangle may differ at a tie (edges, vertices, overlaps). */
static inline int hard_agrees(RtHit h, const hard_ref *r, double tol)
{
    int hit = h.prim != RT_INVALID_ID, rhit = r->t < INFINITY;
    if (hit != rhit)
        return 0;
    return !hit || fabs((double)h.t - r->t) <= tol;
}

/* A ray that meets the surface within 'eps' of an edge (barycentric) in the reference's or in
 * the backend's answer: both the near and the far answer are defensible in float32 (a ray
 * grazing a silhouette edge, an edge shared by a fold). */
static inline int hard_near_edge(RtHit h, const hard_ref *r, double eps)
{
    double w = 1.0 - (double)h.u - (double)h.v;
    int ours = h.prim != RT_INVALID_ID && (w < eps || h.u < eps || h.v < eps);
    int ref = r->t < INFINITY && (r->b[0] < eps || r->b[1] < eps || r->b[2] < eps);
    return ours || ref;
}

/* |cos| between the ray and the normal of the triangle a backend reported (world space). */
static inline double hard_hit_cosine(const rt_scene *s, RtRay ray, RtHit h)
{
    const rt_instance *in = &s->instances[h.inst];
    const rt_mesh *m = &s->meshes[in->mesh];
    double v[3][3], w[3][3];
    for (int k = 0; k < 3; ++k) {
        hard_vertex(m, h.prim, k, v[k]);
        hard_apply(in->object_to_world, v[k], w[k], 1);
    }
    double e1[3], e2[3], d[3] = {ray.dir.x, ray.dir.y, ray.dir.z};
    for (int k = 0; k < 3; ++k) {
        e1[k] = w[1][k] - w[0][k];
        e2[k] = w[2][k] - w[0][k];
    }
    double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    double nl = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), dl = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    return fabs(n[0] * d[0] + n[1] * d[1] + n[2] * d[2]) / (nl * dl);
}

/* A disagreement both of whose answers are defensible in float32: the ray meets (in either
 * answer) a triangle within a barycentric eps / cos of an edge, or at a grazing angle where t's
 * own conditioning (tol / cos) covers the difference. */
static inline int hard_graze(const rt_scene *s, RtRay ray, RtHit h, const hard_ref *r, double tol)
{
    double c = h.prim != RT_INVALID_ID ? hard_hit_cosine(s, ray, h) : 1.0;
    double cr = r->t < INFINITY ? r->cosine : 1.0;
    double cm = c < cr ? c : cr;
    if (cm < 1e-9)
        return 1;
    if (hard_near_edge(h, r, 1e-5 / cm))
        return 1;
    return h.prim != RT_INVALID_ID && r->t < INFINITY && fabs((double)h.t - r->t) <= tol / cm;
}

/* Distance (world units, double) from point P to the world-space form of triangle (inst, prim),
 * and from P to that triangle's nearest edge line. */
static inline void hard_tri_world(const rt_scene *s, uint32_t inst, uint32_t prim, double w[3][3])
{
    const rt_instance *in = &s->instances[inst];
    for (int k = 0; k < 3; ++k) {
        double v[3];
        hard_vertex(&s->meshes[in->mesh], prim, k, v);
        hard_apply(in->object_to_world, v, w[k], 1);
    }
}

static inline double hard_seg_dist(const double p[3], const double a[3], const double b[3])
{
    double ab[3], ap[3], l2 = 0, dot = 0;
    for (int k = 0; k < 3; ++k) {
        ab[k] = b[k] - a[k];
        ap[k] = p[k] - a[k];
        l2 += ab[k] * ab[k];
        dot += ab[k] * ap[k];
    }
    double t = l2 > 0 ? dot / l2 : 0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    double d2 = 0;
    for (int k = 0; k < 3; ++k) {
        double e = ap[k] - t * ab[k];
        d2 += e * e;
    }
    return sqrt(d2);
}

/* Distance from p to the nearest edge of the triangle, and to its plane (inf if degenerate). */
static inline void hard_tri_dists(const double w[3][3], const double p[3], double *edge, double *plane)
{
    double e0 = hard_seg_dist(p, w[0], w[1]), e1 = hard_seg_dist(p, w[1], w[2]), e2 = hard_seg_dist(p, w[2], w[0]);
    *edge = e0 < e1 ? (e0 < e2 ? e0 : e2) : (e1 < e2 ? e1 : e2);
    double a[3], b[3];
    for (int k = 0; k < 3; ++k) {
        a[k] = w[1][k] - w[0][k];
        b[k] = w[2][k] - w[0][k];
    }
    double n[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    double nl = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    *plane = nl > 0 ? fabs(n[0] * (p[0] - w[0][0]) + n[1] * (p[1] - w[0][1]) + n[2] * (p[2] - w[0][2])) / nl : INFINITY;
}

/* The float32 resolution band at a point: 2^-19 (32 units of float rounding) of the magnitudes
 * involved (the point, the instance translation, the placed vertices). */
static inline double hard_band(const rt_scene *s, uint32_t inst, const double p[3])
{
    const double *m = s->instances[inst].object_to_world;
    double mag = fabs(p[0]) + fabs(p[1]) + fabs(p[2]) + fabs(m[3]) + fabs(m[7]) + fabs(m[11]);
    return 0x1.0p-19 * mag;
}

/* A disagreement is defensible in float32 when what ours reports lies on the true (double)
 * triangle up to the band, or what the reference reports lies within the band of its triangle's
 * edge (the ray passes that close to the boundary: rounding the ray or the scene decides). */
static inline int hard_defensible(const rt_scene *s, RtRay ray, RtHit h, const hard_ref *r)
{
    double o[3] = {ray.org.x, ray.org.y, ray.org.z}, d[3] = {ray.dir.x, ray.dir.y, ray.dir.z};
    int ours_ok = 1, ref_ok = 1;
    if (h.prim != RT_INVALID_ID && (r->t == INFINITY || (double)h.t < r->t)) {
        /* ours claims something in front of the reference's answer: it must be really there */
        double p[3], w[3][3], edge, plane;
        for (int k = 0; k < 3; ++k)
            p[k] = o[k] + (double)h.t * d[k];
        hard_tri_world(s, h.inst, h.prim, w);
        hard_tri_dists(w, p, &edge, &plane);
        ours_ok = plane <= hard_band(s, h.inst, p);
    }
    if (r->t < INFINITY && (h.prim == RT_INVALID_ID || (double)h.t > r->t)) {
        /* ours passed the reference's hit: only allowed at the triangle's boundary */
        double p[3], w[3][3], edge, plane;
        for (int k = 0; k < 3; ++k)
            p[k] = o[k] + r->t * d[k];
        hard_tri_world(s, r->inst, r->prim, w);
        hard_tri_dists(w, p, &edge, &plane);
        ref_ok = edge <= hard_band(s, r->inst, p);
    }
    return ours_ok && ref_ok;
}

#endif
