/* test_hard_reintersect.c - rays leaving a surface never hit it again and lose nothing beyond
 * the offset.
 *
 * Scene (generated): per instance one mesh of 48 clusters; cluster k sits at magnitude
 * 10^(-8 + 16 k / 47) (log-uniform 1e-8 .. 1e8) in a random direction, with a random orientation,
 * and holds a base triangle and two larger companions parallel to it at +-gap along its normal,
 * gap = 2^-12 of the magnitudes involved (|p_obj| + size + |T| / scale): about 32 times the spawn
 * offset bound, so a companion is "other geometry farther than the offset". Instances: a pure
 * rotation, and rotation + scale 1.5 + translations 1e3, 1e5, 1e7.
 * Per ray: a primary ray from between base and companion hits the base; the secondary ray is
 * made by the shared spawn code (core/kernels/spawn.h: rt_inst_point_to_world, rt_spawn_error,
 * rt_spawn_obj_magnitude, rt_inst_normal_to_world, rt_spawn_ray, rt_trace_spawned - never
 * re-implemented here) towards a random direction within 60 degrees of either side's normal.
 * Counted: self-hits of the plain closest-hit query on the spawned ray (the offset alone), of
 * rt_trace_spawned (offset + skipping the (inst, prim) just left), and lost hits: the float64
 * reference (the left triangle excluded) hits a companion and ours misses it or hits something
 * farther (beyond 1e-5 of the world's magnitude). The spawned rays run on every backend in one
 * batch; GL's skip is rt_trace_spawned's two closest-hit queries, the second batched, and both
 * GL rows must equal the CPU's bit for bit. Primaries that do not land on their base (a
 * cluster below the float resolution of its instance's world position) are counted, not used. */
#include "rt_hard.h"
#if __has_include("core/kernels/spawn.h")
#include "core/kernels/spawn.h"
#define HAVE_SPAWN 1
#else
#define HAVE_SPAWN 0
#endif

#if !HAVE_SPAWN
int main(void)
{
    printf("test_hard_reintersect: core/kernels/spawn.h is not in this tree yet: skipped\n");
    return 77;
}
#else

#define CLUSTERS 48
#define RAYS 40000

typedef struct cluster_geo {
    double c[3], n[3], u[3], w[3], size;
} cluster_geo;

static void cross(const double a[3], const double b[3], double o[3])
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

static void normalize(double a[3])
{
    double l = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    for (int k = 0; k < 3; ++k)
        a[k] /= l;
}

/* One mesh: cluster k = prims 3k (base), 3k+1, 3k+2 (companions). */
static uint32_t add_cluster_mesh(rt_scene *s, double tscale, cluster_geo *cg)
{
    float pos[CLUSTERS * 27];
    uint32_t idx[CLUSTERS * 9];
    for (int k = 0; k < CLUSTERS; ++k) {
        cluster_geo *g = &cg[k];
        double mag = pow(10.0, -8.0 + 16.0 * k / (CLUSTERS - 1)), dir[3], a[3];
        hard_unit(dir);
        hard_unit(g->n);
        hard_unit(a);
        cross(g->n, a, g->u);
        normalize(g->u);
        cross(g->n, g->u, g->w);
        g->size = mag * hard_range(0.05, 0.3);
        for (int j = 0; j < 3; ++j)
            g->c[j] = dir[j] * mag;
        double gap = 0x1.0p-12 * (mag + g->size + tscale);
        for (int t = 0; t < 3; ++t) {
            double off = t == 0 ? 0.0 : (t == 1 ? gap : -gap);
            double sz = t == 0 ? g->size : 4.0 * (g->size + 2.0 * gap); /* companions catch 60-degree rays */
            double v[3][3];
            for (int j = 0; j < 3; ++j) {
                double base = g->c[j] + off * g->n[j];
                v[0][j] = base + sz * (g->u[j]);
                v[1][j] = base + sz * (-0.5 * g->u[j] + 0.866 * g->w[j]);
                v[2][j] = base + sz * (-0.5 * g->u[j] - 0.866 * g->w[j]);
            }
            for (int q = 0; q < 3; ++q) {
                for (int j = 0; j < 3; ++j)
                    pos[27 * k + 9 * t + 3 * q + j] = (float)v[q][j];
                idx[9 * k + 3 * t + q] = (uint32_t)(9 * k + 3 * t + q);
            }
        }
    }
    return hard_add_mesh(s, pos, CLUSTERS * 9, idx, CLUSTERS * 3);
}

int main(void)
{
    double t0 = hard_now_ms();
    rt_scene *s = rt_scene_new("re-intersection clusters");
    static const double shifts[4] = {0.0, 1e3, 1e5, 1e7};
    cluster_geo geo[4][CLUSTERS];
    for (int i = 0; i < 4; ++i) {
        double axis[3], tr[3], xf[12], sc = i ? 1.5 : 1.0;
        hard_unit(axis);
        double dir[3];
        hard_unit(dir);
        for (int k = 0; k < 3; ++k)
            tr[k] = dir[k] * shifts[i];
        hard_xform(xf, axis, hard_range(0.3, 3.0), sc, tr);
        uint32_t mesh = add_cluster_mesh(s, shifts[i] / sc, geo[i]);
        hard_add_instance(s, mesh, xf);
    }
    hard_ctx c;
    hard_ctx_init(&c, s, RT_BUILDER_BINNED);
    hard_tally raw[HARD_BACKENDS], skip[HARD_BACKENDS];
    memset(raw, 0, sizeof raw);
    memset(skip, 0, sizeof skip);
    uint64_t primary_missed = 0;
    hard_batch bt = {0};
    static uint32_t from[RAYS][3]; /* per spawned ray: the (inst, prim) it left, its cluster */
    for (int r = 0; r < RAYS; ++r) {
        uint32_t inst = (uint32_t)(hard_next() % 4), k = (uint32_t)(hard_next() % CLUSTERS), prim = 3 * k;
        const rt_instance *in = &s->instances[inst];
        const rt_mesh *m = &s->meshes[in->mesh];
        const cluster_geo *g = &geo[inst][k];
        /* primary: from between the base and a companion, towards a random point of the base */
        double b0 = hard_u01(), b1 = hard_u01() * (1.0 - b0), v[3][3], p[3] = {0, 0, 0}, pw[3], side = hard_next() & 1 ? 1 : -1;
        double bw[3] = {1.0 - b0 - b1, b0, b1};
        for (int q = 0; q < 3; ++q) {
            hard_vertex(m, prim, q, v[q]);
            for (int j = 0; j < 3; ++j)
                p[j] += bw[q] * v[q][j];
        }
        double gap = 0x1.0p-12 * (sqrt(g->c[0] * g->c[0] + g->c[1] * g->c[1] + g->c[2] * g->c[2]) + g->size +
                                  shifts[inst] / (inst ? 1.5 : 1.0));
        double po[3], ow[3], dw[3];
        for (int j = 0; j < 3; ++j)
            po[j] = p[j] + side * 0.5 * gap * g->n[j];
        hard_apply(in->object_to_world, p, pw, 1);
        hard_apply(in->object_to_world, po, ow, 1);
        for (int j = 0; j < 3; ++j)
            dw[j] = pw[j] - (double)(float)ow[j];
        RtRay primary = hard_ray(ow, dw, 0.0f, INFINITY);
        RtHit h = hard_trace(&c, HARD_CPU, primary);
        if (h.inst != inst || h.prim != prim) {
            primary_missed++; /* the primary did not land on the base: not a spawn case */
            continue;
        }
        /* secondary, through the shared spawn code */
        const RtInstance *gi = &c.accel[0]->instances[inst];
        const float *f0 = &m->positions[3 * m->indices[3 * prim]], *f1 = &m->positions[3 * m->indices[3 * prim + 1]],
                    *f2 = &m->positions[3 * m->indices[3 * prim + 2]];
        vec3 v0 = make_vec3(f0[0], f0[1], f0[2]), v1 = make_vec3(f1[0], f1[1], f1[2]), v2 = make_vec3(f2[0], f2[1], f2[2]);
        vec3 pobj = v3_add(v3_add(v3_scale(v0, 1.0f - h.u - h.v), v3_scale(v1, h.u)), v3_scale(v2, h.v));
        vec3 P = rt_inst_point_to_world(*gi, pobj);
        vec3 err = rt_spawn_error(*gi, rt_spawn_obj_magnitude(h.u, h.v, v0, v1, v2));
        vec3 nobj = v3_cross(v3_sub(v1, v0), v3_sub(v2, v0));
        vec3 ng = rt_inst_normal_to_world(*gi, nobj);
        double nl = sqrt((double)ng.x * ng.x + (double)ng.y * ng.y + (double)ng.z * ng.z);
        ng = make_vec3((float)(ng.x / nl), (float)(ng.y / nl), (float)(ng.z / nl));
        double d[3], nw[3] = {ng.x, ng.y, ng.z}, sgn = hard_next() & 1 ? 1.0 : -1.0;
        do { /* within 60 degrees of the chosen side's normal */
            hard_unit(d);
        } while (sgn * (d[0] * nw[0] + d[1] * nw[1] + d[2] * nw[2]) < 0.5);
        RtRay ray = rt_spawn_ray(P, err, ng, make_vec3((float)d[0], (float)d[1], (float)d[2]));
        size_t i = hard_batch_add(&bt, ray);
        REQUIRE(i < RAYS, "batch overflow");
        from[i][0] = inst;
        from[i][1] = prim;
        from[i][2] = k;
    }
    hard_batch_run(&c, &bt, "spawned rays");
    /* offset + skip: rt_trace_spawned on the CPU; on GL the same two closest-hit queries it makes
     * (again from the next float after the left triangle's t), the second one batched */
    RtHit *skipped[HARD_BACKENDS] = {0};
    hard_batch again = {0};
    size_t *again_of = malloc((bt.n ? bt.n : 1) * sizeof *again_of);
    REQUIRE(again_of, "out of memory");
    for (int b = 0; b < HARD_BACKENDS; ++b) {
        skipped[b] = malloc((bt.n ? bt.n : 1) * sizeof(RtHit));
        REQUIRE(skipped[b], "out of memory");
        for (size_t i = 0; i < bt.n; ++i) {
            if (b == HARD_CPU || b == HARD_CPU_FLAT) {
                RtTraceStats st = {0, 0, 0, 0};
                skipped[b][i] = rt_trace_spawned(&c.kd[hard_tree(b)], bt.rays[i], from[i][0], from[i][1], &st);
            } else {
                skipped[b][i] = bt.hit[b][i];
            }
        }
    }
    for (int b = HARD_GL; b <= HARD_GL_FLAT; ++b) {
        if (!hard_have((hard_backend)b))
            continue;
        hard_batch_free(&again);
        for (size_t i = 0; i < bt.n; ++i)
            if (bt.hit[b][i].inst == from[i][0] && bt.hit[b][i].prim == from[i][1]) {
                RtRay r = bt.rays[i];
                r.tmin = rt_next_float(bt.hit[b][i].t, true);
                again_of[hard_batch_add(&again, r)] = i;
            }
        hard_batch_run(&c, &again, "spawned rays, again past the left triangle");
        for (size_t j = 0; j < again.n; ++j)
            skipped[b][again_of[j]] = again.hit[b][j];
    }
    hard_batch_free(&again);
    free(again_of);
    for (size_t i = 0; i < bt.n; ++i) {
        const uint32_t inst = from[i][0], prim = from[i][1], k = from[i][2];
        const RtRay ray = bt.rays[i];
        hard_ref ref = hard_reference(s, ray, inst, prim);
        hard_count_differ(&bt, i, raw);
        for (int b = HARD_GL; b <= HARD_GL_FLAT; ++b) /* skipping too: bit for bit the CPU's */
            skip[b].differ += hard_have((hard_backend)b) && !hard_same_hit(skipped[b][i], skipped[hard_tree(b)][i]);
        for (int b = 0; b < HARD_BACKENDS; ++b) {
            if (!hard_have((hard_backend)b))
                continue;
            RtHit hr = bt.hit[b][i];
            raw[b].rays++;
            raw[b].self_hits += hr.inst == inst && hr.prim == prim;
            RtHit hs = skipped[b][i];
            if (b != HARD_EMBREE) {
                skip[b].rays++;
                skip[b].self_hits += hs.inst == inst && hs.prim == prim;
            }
            hard_tally *t = b == HARD_EMBREE ? &raw[b] : &skip[b];
            double dl = sqrt((double)ray.dir.x * ray.dir.x + (double)ray.dir.y * ray.dir.y + (double)ray.dir.z * ray.dir.z);
            double tol = 1e-5 * (fabs(ray.org.x) + fabs(ray.org.y) + fabs(ray.org.z) + shifts[inst] + ref.t * dl) / dl;
            int found = hs.prim != RT_INVALID_ID &&
                        ((hs.inst == ref.inst && hs.prim == ref.prim) || (double)hs.t <= ref.t + tol);
            if (ref.t < INFINITY && !found && !(hs.inst == inst && hs.prim == prim)) {
                if (hard_defensible(s, ray, hs, &ref)) {
                    t->extra++;
                } else {
                    t->misses++; /* a lost hit beyond the offset */
                    if (t->misses <= 3 && b != HARD_EMBREE)
                        printf("  LOST %s inst %u cluster %u: (%u, %u) t %.9g, ref (%u, %u) t %.9g\n",
                               hard_backend_names[b], inst, k, hs.inst, hs.prim, hs.t, ref.inst, ref.prim, ref.t);
                }
            }
        }
    }
    for (int b = 0; b < HARD_BACKENDS; ++b)
        free(skipped[b]);
    hard_batch_free(&bt);
    hard_print("reintersect", "spawn offset only (closest hit)", raw, NULL);
    hard_print("reintersect", "offset + skip (inst, prim) left", skip, "defensible");
    printf("reintersect | primaries that missed their base triangle (not counted): %llu\n",
           (unsigned long long)primary_missed);
    CHECK(raw[HARD_CPU].rays > RAYS / 2, "too few spawn cases: %llu", (unsigned long long)raw[HARD_CPU].rays);
    CHECK(raw[HARD_CPU].self_hits == 0 && raw[HARD_CPU_FLAT].self_hits == 0, "self-hits with the spawn offset alone");
    CHECK(skip[HARD_CPU].self_hits == 0 && skip[HARD_CPU_FLAT].self_hits == 0, "self-hits after skipping");
    CHECK(skip[HARD_CPU].misses == 0 && skip[HARD_CPU_FLAT].misses == 0, "hits beyond the offset were lost");
    CHECK(raw[HARD_GL].self_hits == 0 && raw[HARD_GL_FLAT].self_hits == 0, "GL: self-hits with the spawn offset alone");
    CHECK(skip[HARD_GL].self_hits == 0 && skip[HARD_GL_FLAT].self_hits == 0, "GL: self-hits after skipping");
    CHECK(skip[HARD_GL].misses == 0 && skip[HARD_GL_FLAT].misses == 0, "GL: hits beyond the offset were lost");
    CHECK(raw[HARD_GL].differ == 0 && raw[HARD_GL_FLAT].differ == 0 && skip[HARD_GL].differ == 0 &&
              skip[HARD_GL_FLAT].differ == 0,
          "GL and CPU differ (closest/any: %llu, %llu; skipping: %llu, %llu)", (unsigned long long)raw[HARD_GL].differ,
          (unsigned long long)raw[HARD_GL_FLAT].differ, (unsigned long long)skip[HARD_GL].differ,
          (unsigned long long)skip[HARD_GL_FLAT].differ);
    hard_ctx_free(&c);
    rt_scene_release(s);
    printf("test_hard_reintersect: %.0f ms\n", hard_now_ms() - t0);
    return hard_finish("test_hard_reintersect");
}
#endif
