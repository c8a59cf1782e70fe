/* test_embree_crosscheck.c - the roped traversal answers >= 10^5 rays per scene like Embree.
 *
 * Scenes: builtin:cornell, every glTF file under RT_SHARED_DIR/scenes and every glTF 2.0 model
 * of Debian's assimp-testmodels that loads (those that do not are listed, not hidden). Rays:
 * jittered camera rays over the image plane and random rays through the scene bounds (origins
 * inside, and from a surrounding sphere through the box), unnormalised directions, fixed seed.
 *
 * Per ray the project (rt_trace_closest, binned builder; two-level, and for a few scenes also
 * flattened, and built by ploc with its default and the largest leaves, and by binned with
 * multi-triangle leaves) and Embree (robust mode) must agree on hit/miss, on t within
 *   |t - t_ref| |d| <= 1e-4 max(1, t |d|) + 1e-6 (|o| + t |d| + |T_inst|)
 * and on (inst, prim) up to a tie at equal t. A disagreement is decided by re-evaluating both
 * candidate triangles in float64 (Moller-Trumbore on the double-precision instance transform):
 *   tie        different triangles at equal t within the tolerance
 *   graze      the deciding candidate lies within float slack of an edge: barycentric within
 *              max(1e-6, 32 eps32 * the conditioning of that barycentric) of 0, or t at the
 *              interval's ends, or our t off float64's by more than the tolerance but within
 *              the tolerance times 1/|cos| of a grazing ray (t is ill-conditioned there) -
 *              both answers are defensible in float32
 *   oracle     float64 says ours is right and Embree is not (counted, allowed)
 *   unexplained anything else: must be zero. Each one prints the ray and both answers.
 * rt_trace_any must also agree with rt_trace_closest's hit/miss on every ray. */
#include "rt_test.h"
#include "rt_cli.h"
#include "rt_embree.h"
#include "io/rt_io.h"
#include "core/rt_accel.h"
#include "core/kernels/traverse.h"
#include <dirent.h>
#include <math.h>
#include <stdint.h>
#include <string.h>
#include <sys/stat.h>

#ifndef RT_HAVE_EMBREE
int main(void)
{
    printf("test_embree_crosscheck: built without Embree (RT_WITH_EMBREE=OFF): skipped\n");
    return 77;
}
#else

#define CAM_W 256
#define CAM_H 196
#define RANDOM_RAYS 50000
#define MAX_PRINT 5
#define RT_PI 3.14159265358979323846

/* ----------------------------------------------------------------------------- scene list */
typedef struct name_list {
    char **v;
    size_t n, cap;
} name_list;

static void list_add(name_list *l, const char *s)
{
    if (l->n == l->cap) {
        l->cap = l->cap ? 2 * l->cap : 64;
        l->v = realloc(l->v, l->cap * sizeof *l->v);
        REQUIRE(l->v, "out of memory");
    }
    l->v[l->n] = strdup(s);
    REQUIRE(l->v[l->n], "out of memory");
    l->n++;
}

static void list_free(name_list *l)
{
    for (size_t i = 0; i < l->n; ++i)
        free(l->v[i]);
    free(l->v);
    memset(l, 0, sizeof *l);
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static int is_gltf(const char *name)
{
    size_t n = strlen(name);
    return (n > 5 && strcmp(name + n - 5, ".gltf") == 0) || (n > 4 && strcmp(name + n - 4, ".glb") == 0);
}

/* All .gltf/.glb files below dir, recursively; returns 0 if dir cannot be opened. */
static int find_gltf(const char *dir, name_list *out)
{
    DIR *d = opendir(dir);
    if (!d)
        return 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.')
            continue;
        char path[4096];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        struct stat st;
        if (stat(path, &st) != 0)
            continue;
        if (S_ISDIR(st.st_mode))
            find_gltf(path, out);
        else if (is_gltf(e->d_name))
            list_add(out, path);
    }
    closedir(d);
    return 1;
}

/* ------------------------------------------------------------------------------------ rays */
static uint64_t g_rng;
static uint64_t g_salt;
static uint64_t splitmix(void)
{
    uint64_t z = (g_rng += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
static double urand(void) { return (double)(splitmix() >> 11) * 0x1.0p-53; }

static uint64_t fnv(const char *s)
{
    uint64_t h = 1469598103934665603ull;
    for (; *s; ++s)
        h = (h ^ (unsigned char)*s) * 1099511628211ull;
    return h;
}

/* Bounds of the finite instanced vertices (rt_scene_bounds would include dropped inf vertices). */
static int finite_bounds(const rt_scene *s, double lo[3], double hi[3])
{
    int any = 0;
    for (int k = 0; k < 3; ++k) {
        lo[k] = INFINITY;
        hi[k] = -INFINITY;
    }
    for (uint32_t i = 0; i < s->num_instances; ++i) {
        const rt_instance *in = &s->instances[i];
        const rt_mesh *m = &s->meshes[in->mesh];
        if (!m->num_tris)
            continue;
        for (uint32_t v = 0; v < m->num_vertices; ++v) {
            const float *p = &m->positions[3 * (size_t)v];
            if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2]))
                continue;
            for (int r = 0; r < 3; ++r) {
                const double *x = &in->object_to_world[4 * r];
                double w = x[0] * p[0] + x[1] * p[1] + x[2] * p[2] + x[3];
                lo[r] = fmin(lo[r], w);
                hi[r] = fmax(hi[r], w);
            }
            any = 1;
        }
    }
    if (!any)
        for (int k = 0; k < 3; ++k) {
            lo[k] = -1.0;
            hi[k] = 1.0;
        }
    return any;
}

static RtRay mk(const double o[3], const double d[3])
{
    return rt_make_ray(make_vec3((float)o[0], (float)o[1], (float)o[2]),
                       make_vec3((float)d[0], (float)d[1], (float)d[2]), 0.0f, INFINITY);
}

static size_t make_rays(const rt_scene *s, RtRay *rays)
{
    size_t n = 0;
    const rt_camera *c = &s->camera;
    double th = tan(0.5 * c->yfov), aspect = c->aspect > 0.0 ? c->aspect : (double)CAM_W / CAM_H;
    const double *f = c->forward, *u = c->up;
    double r[3] = {f[1] * u[2] - f[2] * u[1], f[2] * u[0] - f[0] * u[2], f[0] * u[1] - f[1] * u[0]};
    for (int y = 0; y < CAM_H; ++y)
        for (int x = 0; x < CAM_W; ++x) {
            double sx = (2.0 * (x + urand()) / CAM_W - 1.0) * th * aspect;
            double sy = (1.0 - 2.0 * (y + urand()) / CAM_H) * th;
            double d[3];
            for (int k = 0; k < 3; ++k)
                d[k] = f[k] + sx * r[k] + sy * u[k];
            rays[n++] = mk(c->position, d);
        }
    double lo[3], hi[3], ctr[3], diag = 0.0;
    finite_bounds(s, lo, hi);
    for (int k = 0; k < 3; ++k)
        diag += (hi[k] - lo[k]) * (hi[k] - lo[k]);
    diag = sqrt(diag);
    if (!(diag > 0.0))
        diag = 1.0;
    for (int k = 0; k < 3; ++k) {
        lo[k] -= 0.01 * diag;
        hi[k] += 0.01 * diag;
        ctr[k] = 0.5 * (lo[k] + hi[k]);
    }
    for (int i = 0; i < RANDOM_RAYS; ++i) {
        double o[3], d[3], len = 0.0, scale = exp2(4.0 * urand() - 2.0);
        if (i % 2 == 0) { /* from inside the box, any direction */
            double z = 2.0 * urand() - 1.0, a = 2.0 * RT_PI * urand(), rr = sqrt(1.0 - z * z);
            double dir[3] = {rr * cos(a), rr * sin(a), z};
            for (int k = 0; k < 3; ++k) {
                o[k] = lo[k] + (hi[k] - lo[k]) * urand();
                d[k] = dir[k] * scale;
            }
        } else { /* from a sphere around the box, through a point inside it */
            double z = 2.0 * urand() - 1.0, a = 2.0 * RT_PI * urand(), rr = sqrt(1.0 - z * z);
            double dir[3] = {rr * cos(a), rr * sin(a), z};
            for (int k = 0; k < 3; ++k) {
                o[k] = ctr[k] + diag * dir[k];
                d[k] = lo[k] + (hi[k] - lo[k]) * urand() - o[k];
                len += d[k] * d[k];
            }
            len = sqrt(len);
            for (int k = 0; k < 3; ++k)
                d[k] *= scale / len;
        }
        rays[n++] = mk(o, d);
    }
    return n;
}

/* ------------------------------------------------------------------------------ tracing */
typedef struct trace_job {
    const RtRay *rays;
    RtKernelData kd;
    const rt_embree *emb;
    RtHit *ours, *ref;
    uint8_t *any;
} trace_job;

static void trace_ours(void *arg, size_t b, size_t e, int worker)
{
    trace_job *j = arg;
    (void)worker;
    RtTraceStats st = {0, 0, 0, 0};
    for (size_t i = b; i < e; ++i) {
        j->ours[i] = rt_trace_closest(&j->kd, j->rays[i], &st);
        if (j->any)
            j->any[i] = rt_trace_any(&j->kd, j->rays[i], &st) ? 1 : 0;
    }
}

static void trace_ref(void *arg, size_t b, size_t e, int worker)
{
    trace_job *j = arg;
    (void)worker;
    for (size_t i = b; i < e; ++i)
        j->ref[i] = rt_embree_closest(j->emb, j->rays[i]);
}

/* --------------------------------------------------------------------- float64 arbitration */
enum { C_OUTSIDE, C_EDGE, C_INSIDE };
typedef struct cand {
    int where;       /* C_* */
    double t, bmin;  /* t in units of the world direction; the smallest barycentric */
    double slack;    /* barycentric slack */
    double t_slack;  /* t slack: the t tolerance times the conditioning 1/|cos| of a grazing ray */
} cand;

static double len3(const double v[3]) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

static double inst_translation(const rt_scene *s, uint32_t inst)
{
    if (inst >= s->num_instances)
        return 0.0;
    const double *m = s->instances[inst].object_to_world;
    double t[3] = {m[3], m[7], m[11]};
    return len3(t);
}

/* t tolerance in units of the direction */
static double t_tol(const rt_scene *s, RtRay r, double t, uint32_t inst)
{
    double o[3] = {r.org.x, r.org.y, r.org.z}, d[3] = {r.dir.x, r.dir.y, r.dir.z};
    double dl = len3(d), td = fabs(t) * dl;
    if (!isfinite(td))
        return INFINITY;
    return (1e-4 * fmax(1.0, td) + 1e-6 * (len3(o) + td + inst_translation(s, inst))) / dl;
}

static cand eval64(const rt_scene *s, RtRay r, uint32_t inst, uint32_t prim)
{
    cand c = {C_OUTSIDE, INFINITY, -INFINITY, 0.0, 0.0};
    if (inst >= s->num_instances)
        return c;
    const rt_instance *in = &s->instances[inst];
    const rt_mesh *m = &s->meshes[in->mesh];
    if (prim >= m->num_tris)
        return c;
    const double *w = in->world_to_object;
    double ow[3] = {r.org.x, r.org.y, r.org.z}, dw[3] = {r.dir.x, r.dir.y, r.dir.z};
    double o[3], d[3], v[3][3];
    for (int k = 0; k < 3; ++k) {
        o[k] = w[4 * k] * ow[0] + w[4 * k + 1] * ow[1] + w[4 * k + 2] * ow[2] + w[4 * k + 3];
        d[k] = w[4 * k] * dw[0] + w[4 * k + 1] * dw[1] + w[4 * k + 2] * dw[2];
    }
    for (int a = 0; a < 3; ++a)
        for (int k = 0; k < 3; ++k)
            v[a][k] = m->positions[3 * (size_t)m->indices[3 * (size_t)prim + a] + k];
    double e1[3], e2[3], sv[3], p[3], q[3];
    for (int k = 0; k < 3; ++k) {
        e1[k] = v[1][k] - v[0][k];
        e2[k] = v[2][k] - v[0][k];
        sv[k] = o[k] - v[0][k];
    }
    p[0] = d[1] * e2[2] - d[2] * e2[1];
    p[1] = d[2] * e2[0] - d[0] * e2[2];
    p[2] = d[0] * e2[1] - d[1] * e2[0];
    double det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
    if (det == 0.0 || !isfinite(det)) {
        c.where = isfinite(det) ? C_EDGE : C_OUTSIDE; /* edge-on: only a graze can hit it */
        return c;
    }
    q[0] = sv[1] * e1[2] - sv[2] * e1[1];
    q[1] = sv[2] * e1[0] - sv[0] * e1[2];
    q[2] = sv[0] * e1[1] - sv[1] * e1[0];
    double b1 = (sv[0] * p[0] + sv[1] * p[1] + sv[2] * p[2]) / det;
    double b2 = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) / det;
    c.t = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) / det;
    c.bmin = fmin(1.0 - b1 - b2, fmin(b1, b2));
    /* float32 slack of a barycentric: rounding of the (transformed) origin and the vertices,
     * times the direction and edge lengths, over the determinant (its conditioning). */
    double mag = len3(sv) + len3(o) + len3(v[0]) + len3(ow) + inst_translation(s, inst);
    double emax = fmax(len3(e1), fmax(len3(e2), len3((double[3]){v[2][0] - v[1][0], v[2][1] - v[1][1], v[2][2] - v[1][2]})));
    c.slack = fmax(1e-6, 32.0 * 0x1.0p-24 * mag * len3(d) * emax / fabs(det));
    double tt = t_tol(s, r, c.t, inst);
    double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    c.t_slack = tt * fmax(1.0, len3(d) * len3(n) / fabs(det));
    int t_in = c.t >= (double)r.tmin - tt && c.t <= (double)r.tmax + tt;
    int t_clear = c.t > (double)r.tmin + tt && c.t < (double)r.tmax - tt;
    if (!t_in || c.bmin < -c.slack)
        c.where = C_OUTSIDE;
    else if (!t_clear || c.bmin <= c.slack)
        c.where = C_EDGE;
    else
        c.where = C_INSIDE;
    return c;
}

typedef struct counts {
    size_t rays, hits, agree, ties, grazes, oracle, unexplained, any_mismatch;
} counts;

enum { V_AGREE, V_TIE, V_GRAZE, V_ORACLE, V_UNEXPLAINED };

static int is_hit(RtHit h) { return h.prim != RT_INVALID_ID; }

/* Is our own hit consistent with float64 (the triangle is hit there, at our t)? 0: no, 1: yes,
 * 2: only within the slack of a grazing ray (t is ill-conditioned there: a graze). */
static int ours_consistent(const rt_scene *s, RtRay r, RtHit h, cand co)
{
    if (co.where == C_OUTSIDE)
        return 0;
    if (co.where == C_EDGE && !isfinite(co.t))
        return 1; /* edge-on triangle: t is undefined in float64 too */
    double dt = fabs((double)h.t - co.t);
    return dt <= t_tol(s, r, co.t, h.inst) ? 1 : (dt <= co.t_slack ? 2 : 0);
}

static int verdict(const rt_scene *s, RtRay r, RtHit h, RtHit e, cand *co, cand *ce)
{
    int hh = is_hit(h), eh = is_hit(e);
    const cand none = {-1, 0.0, 0.0, 0.0, 0.0}; /* where < 0: not evaluated */
    *co = *ce = none;
    if (!hh && !eh)
        return V_AGREE;
    if (hh && eh) {
        int same = h.prim == e.prim && h.inst == e.inst;
        int t_ok = fabs((double)h.t - (double)e.t) <= t_tol(s, r, e.t, e.inst);
        if (same && t_ok)
            return V_AGREE;
        *co = eval64(s, r, h.inst, h.prim);
        int ok = ours_consistent(s, r, h, *co);
        if (ok != 1)
            return ok == 2 || co->where == C_EDGE ? V_GRAZE : V_UNEXPLAINED;
        if (same)
            return V_ORACLE; /* same triangle, our t is float64's, Embree's is not */
        if (t_ok)
            return V_TIE;
        *ce = eval64(s, r, e.inst, e.prim);
        if (ce->where == C_OUTSIDE)
            return V_ORACLE;
        if (ce->t < co->t - t_tol(s, r, co->t, h.inst)) /* Embree's is nearer: did we miss it? */
            return ce->where == C_INSIDE ? V_UNEXPLAINED : V_GRAZE;
        /* ours is nearer (or equal): Embree missed ours */
        return co->where == C_INSIDE ? V_ORACLE : V_GRAZE;
    }
    if (hh) {
        *co = eval64(s, r, h.inst, h.prim);
        int ok = ours_consistent(s, r, h, *co);
        if (ok != 1)
            return ok == 2 || co->where == C_EDGE ? V_GRAZE : V_UNEXPLAINED;
        return co->where == C_INSIDE ? V_ORACLE : V_GRAZE;
    }
    *ce = eval64(s, r, e.inst, e.prim);
    return ce->where == C_INSIDE ? V_UNEXPLAINED : (ce->where == C_EDGE ? V_GRAZE : V_ORACLE);
}

static void print_hit(const char *who, RtHit h, cand c)
{
    fprintf(stderr, "    %-6s t %.9g u %.9g v %.9g prim %u inst %u", who, h.t, h.u, h.v, h.prim, h.inst);
    if (c.where >= 0)
        fprintf(stderr, "; float64: %s t %.17g (slack %.3g) min-barycentric %.3g (slack %.3g)",
                c.where == C_INSIDE ? "inside" : (c.where == C_EDGE ? "edge" : "outside"), c.t,
                c.t_slack, c.bmin, c.slack);
    fprintf(stderr, "\n");
}

static void compare(const char *label, const rt_scene *s, const RtRay *rays, size_t n,
                    const RtHit *ours, const RtHit *ref, const uint8_t *any, counts *ct)
{
    memset(ct, 0, sizeof *ct);
    ct->rays = n;
    size_t printed = 0;
    for (size_t i = 0; i < n; ++i) {
        cand co, ce;
        int v = verdict(s, rays[i], ours[i], ref[i], &co, &ce);
        ct->hits += is_hit(ours[i]);
        switch (v) {
        case V_AGREE: ct->agree++; break;
        case V_TIE: ct->ties++; break;
        case V_GRAZE: ct->grazes++; break;
        case V_ORACLE: ct->oracle++; break;
        default: ct->unexplained++; break;
        }
        if (any && any[i] != (uint8_t)is_hit(ours[i])) {
            ct->any_mismatch++;
            if (printed++ < MAX_PRINT)
                fprintf(stderr, "  %s: ray %zu: rt_trace_any says %s but rt_trace_closest %s\n", label,
                        i, any[i] ? "hit" : "miss", is_hit(ours[i]) ? "hits" : "misses");
        }
        if (v == V_UNEXPLAINED && printed++ < MAX_PRINT) {
            const RtRay *r = &rays[i];
            fprintf(stderr, "  %s: UNEXPLAINED ray %zu: origin %.9g %.9g %.9g direction %.9g %.9g %.9g [%g, %g]\n",
                    label, i, r->org.x, r->org.y, r->org.z, r->dir.x, r->dir.y, r->dir.z, r->tmin, r->tmax);
            print_hit("ours", ours[i], co);
            print_hit("embree", ref[i], ce);
        }
    }
}

/* ------------------------------------------------------------------------------- the test */
typedef struct totals {
    size_t scenes, rays, unexplained, any_mismatch;
} totals;

static void run_flavour(const char *path, rt_builder builder, uint32_t max_leaf, rt_scene *s, const rt_embree *emb,
                        const RtRay *rays, size_t n, RtHit *ours, RtHit *ref, uint8_t *any,
                        rt_flatten flatten, int threads, totals *tot)
{
    rt_accel_desc desc;
    memset(&desc, 0, sizeof desc);
    desc.build.builder = builder;
    desc.build.max_leaf = max_leaf;
    desc.build = rt_build_desc_defaults(desc.build);
    char flavour[96];
    snprintf(flavour, sizeof flavour, "%s --max-leaf %u%s", rt_builder_name(builder), desc.build.max_leaf,
             flatten == RT_FLATTEN_ON ? " --flatten" : "");
    desc.flatten = flatten;
    rt_accel *accel = NULL;
    double t0 = rt_cli_now_us();
    rt_status st = rt_accel_build(s, &desc, &accel);
    CHECK(st == RT_OK, "%s: rt_accel_build (%s) failed: %s", path, flavour, rt_last_error());
    if (st)
        return;
    double t1 = rt_cli_now_us();
    trace_job j = {rays, rt_accel_kernel_data(accel), emb, ours, ref, any};
    rt_parallel_for(n, 2048, threads, trace_ours, &j);
    double t2 = rt_cli_now_us();
    char label[600];
    snprintf(label, sizeof label, "%s [%s%s]", path, flavour, accel->flat ? ", single-level" : ", two-level");
    counts ct;
    compare(label, s, rays, n, ours, ref, any, &ct);
    printf("%-90s rays %zu hits %zu ties %zu grazes %zu oracle %zu unexplained %zu%s (build %.0f ms, trace %.0f ms)\n",
           label, ct.rays, ct.hits, ct.ties, ct.grazes, ct.oracle, ct.unexplained,
           ct.any_mismatch ? " ANY-HIT MISMATCH" : "", (t1 - t0) * 1e-3, (t2 - t1) * 1e-3);
    fflush(stdout);
    CHECK(ct.unexplained == 0, "%s: %zu unexplained disagreements with Embree", label, ct.unexplained);
    CHECK(ct.any_mismatch == 0, "%s: rt_trace_any disagrees with rt_trace_closest on %zu rays", label,
          ct.any_mismatch);
    tot->rays += n;
    tot->unexplained += ct.unexplained;
    tot->any_mismatch += ct.any_mismatch;
    rt_accel_release(accel);
}

static int in_list(const char *path, const char *const *names, size_t count)
{
    for (size_t i = 0; i < count; ++i) {
        size_t a = strlen(path), b = strlen(names[i]);
        if (a >= b && strcmp(path + a - b, names[i]) == 0)
            return strstr(path, "assimp") == NULL; /* the shared copy only, not Debian's twin */
    }
    return 0;
}

static int wants_flatten(const char *path)
{
    static const char *const names[] = {"builtin:cornell", "2CylinderEngine.glb", "SimpleInstancing.glb",
                                        "retroufo.glb", "CesiumMilkTruck.glb"};
    return in_list(path, names, sizeof names / sizeof names[0]);
}

/* ploc and multi-triangle leaves: a few scenes, instanced and not */
static int wants_leaves(const char *path)
{
    static const char *const names[] = {"builtin:cornell", "2CylinderEngine.glb", "SimpleInstancing.glb",
                                        "DamagedHelmet.glb"};
    return in_list(path, names, sizeof names / sizeof names[0]);
}

int main(void)
{
    int threads = rt_cli_default_threads();
    rt_set_quiet(1);
    const char *salt = getenv("RT_CROSSCHECK_SALT");
    g_salt = salt ? strtoull(salt, NULL, 0) : 0;
    name_list must = {0}, optional = {0};
    list_add(&must, "builtin:cornell");
    name_list shared = {0};
    CHECK(find_gltf(RT_SHARED_DIR "/scenes", &shared), "cannot open %s", RT_SHARED_DIR "/scenes");
    CHECK(shared.n > 0, "no glTF files under %s", RT_SHARED_DIR "/scenes");
    qsort(shared.v, shared.n, sizeof *shared.v, cmp_str);
    for (size_t i = 0; i < shared.n; ++i)
        list_add(&must, shared.v[i]);
    const char *assimp = "/usr/share/assimp/models/glTF2";
    CHECK(find_gltf(assimp, &optional), "cannot open %s (install assimp-testmodels)", assimp);
    qsort(optional.v, optional.n, sizeof *optional.v, cmp_str);

    size_t cap = (size_t)CAM_W * CAM_H + RANDOM_RAYS;
    RtRay *rays = malloc(cap * sizeof *rays);
    RtHit *ours = malloc(cap * sizeof *ours), *ref = malloc(cap * sizeof *ref);
    uint8_t *any = malloc(cap);
    REQUIRE(rays && ours && ref && any, "out of memory");
    totals tot = {0, 0, 0, 0};
    size_t not_loaded = 0;
    for (int pass = 0; pass < 2; ++pass) {
        name_list *l = pass == 0 ? &must : &optional;
        for (size_t i = 0; i < l->n; ++i) {
            const char *path = l->v[i];
            rt_scene *s = NULL;
            rt_clear_error();
            rt_status st = rt_scene_load(path, &s);
            if (st) {
                if (pass == 0)
                    CHECK(0, "%s does not load: %s", path, rt_last_error());
                else
                    printf("%-90s does not load, not checked: %s\n", path, rt_last_error());
                ++not_loaded;
                continue;
            }
            rt_embree *emb = NULL;
            st = rt_embree_create(s, 1, threads, &emb);
            CHECK(st == RT_OK, "%s: Embree scene failed: %s", path, rt_last_error());
            if (st) {
                rt_scene_release(s);
                continue;
            }
            /* seeded by the file name alone, so every checkout (CI clones elsewhere) casts the
             * same rays; RT_CROSSCHECK_SALT picks another ray set for a wider search */
            const char *base = strrchr(path, '/');
            g_rng = fnv(base ? base + 1 : path) ^ g_salt;
            size_t n = make_rays(s, rays);
            trace_job j = {rays, {0}, emb, ours, ref, NULL};
            rt_parallel_for(n, 2048, threads, trace_ref, &j);
            run_flavour(path, RT_BUILDER_BINNED, 0, s, emb, rays, n, ours, ref, any, RT_FLATTEN_AUTO, threads, &tot);
            if (wants_flatten(path))
                run_flavour(path, RT_BUILDER_BINNED, 0, s, emb, rays, n, ours, ref, NULL, RT_FLATTEN_ON, threads,
                            &tot);
            if (wants_leaves(path)) {
                run_flavour(path, RT_BUILDER_PLOC, 0, s, emb, rays, n, ours, ref, any, RT_FLATTEN_AUTO, threads, &tot);
                run_flavour(path, RT_BUILDER_PLOC, RT_LEAF_MAX_COUNT, s, emb, rays, n, ours, ref, any, RT_FLATTEN_ON,
                            threads, &tot);
                run_flavour(path, RT_BUILDER_BINNED, 8, s, emb, rays, n, ours, ref, any, RT_FLATTEN_AUTO, threads,
                            &tot);
            }
            ++tot.scenes;
            rt_embree_release(emb);
            rt_scene_release(s);
        }
    }
    printf("embree cross-check: %zu scenes checked, %zu files did not load, %zu rays, %zu unexplained, "
           "%zu any-hit mismatches\n", tot.scenes, not_loaded, tot.rays, tot.unexplained, tot.any_mismatch);
    CHECK(tot.scenes >= 1 + shared.n, "only %zu scenes checked", tot.scenes);
    free(rays);
    free(ours);
    free(ref);
    free(any);
    list_free(&must);
    list_free(&optional);
    list_free(&shared);
    return rt_test_finish("test_embree_crosscheck");
}
#endif
