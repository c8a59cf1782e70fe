/* test_scene_update.c - the per-frame scene tree update (rt_accel_update_scene) over whole clips:
 * the shared animated scenes (BoxAnimated, CesiumMilkTruck, RecursiveSkeletons; skinned: CesiumMan
 * and Fox's Run, whose mesh trees are refit: valid roped trees over the posed triangles) and a generated
 * swarm of instances that scatter, so that refit degrades until the rule rebuilds. After every
 * frame the scene tree is a valid roped tree whose leaf boxes hold their instances' world
 * triangles (check_scene_tree), the method is the one the rule names, and the closest hits of a
 * ray batch are those of an accel built from scratch for that pose, bit for bit. */
#include "rt_test.h"
#include "rt_scene_tree_check.h"
#include "core/rt_anim.h"
#include "core/kernels/traverse.h"
#include "io/rt_io.h"
#include <math.h>
#include <string.h>

#define NRAYS 2048

static unsigned long long rng_state = 777;
static double rnd(void) { return rt_test_u01(&rng_state); }

/* Rays from outside the scene's box towards points inside it, and from points inside in random
 * directions. */
static void make_rays(const rt_accel *acc, RtRay *rays, uint32_t n)
{
    const RtNode *root = &acc->nodes[acc->header.scene_node_offset];
    double c[3], e[3];
    for (int k = 0; k < 3; ++k) {
        c[k] = 0.5 * ((double)root->bmin[k] + root->bmax[k]);
        e[k] = 0.5 * ((double)root->bmax[k] - root->bmin[k]) + 1e-3;
    }
    for (uint32_t i = 0; i < n; ++i) {
        double o[3], d[3];
        for (int k = 0; k < 3; ++k) {
            double inside = c[k] + e[k] * (2.0 * rnd() - 1.0);
            o[k] = i % 2 ? inside : c[k] + 3.0 * e[k] * (k == 1 ? 0.8 : 1.0);
            d[k] = i % 2 ? 2.0 * rnd() - 1.0 : inside - o[k];
        }
        rays[i].org = make_vec3((float)o[0], (float)o[1], (float)o[2]);
        rays[i].dir = make_vec3((float)d[0], (float)d[1], (float)d[2]);
        rays[i].tmin = 0.0f;
        rays[i].tmax = INFINITY;
    }
}

typedef struct clip_count {
    uint32_t refit, rebuild, frames;
} clip_count;

/* One frame: update acc (posed scene sc), check the tree, the rule and the hits against a fresh
 * build. */
/* A deformed mesh's tree after the update: a valid roped tree over its kept triangles, whose RtTri
 * are the posed mesh's triangles (by prim id) and whose leaf boxes hold them. */
static void check_mesh_trees(const rt_accel *acc, const rt_scene *sc, const char *what)
{
    for (uint32_t mi = 0; mi < sc->num_meshes; ++mi) {
        const rt_accel_mesh *am = &acc->meshes[mi];
        const rt_mesh *m = &sc->meshes[mi];
        if (!m->deform || !am->node_count)
            continue;
        float *bmin = malloc(6 * (size_t)am->tri_count * sizeof *bmin), *bmax = bmin + 3 * (size_t)am->tri_count;
        int same = 1;
        for (uint32_t k = 0; k < am->tri_count; ++k) {
            const RtTri *tri = &acc->tris[am->tri_offset + k];
            const float *vs[3] = {tri->v0, tri->v1, tri->v2};
            for (int c = 0; c < 3; ++c) {
                same &= memcmp(vs[c], m->positions + 3 * (size_t)m->indices[3 * (size_t)tri->prim + c], 12) == 0;
                for (int a = 0; a < 3; ++a) {
                    float lo = fminf(vs[0][a], fminf(vs[1][a], vs[2][a])), hi = fmaxf(vs[0][a], fmaxf(vs[1][a], vs[2][a]));
                    bmin[3 * (size_t)k + a] = lo;
                    bmax[3 * (size_t)k + a] = hi;
                }
            }
        }
        CHECK(same, "%s: mesh %u: the tree's triangles are the posed mesh's", what, mi);
        CHECK(rt_bvh_validate(acc->nodes + am->node_offset, am->node_count, am->tri_count, bmin, bmax, NULL) == 0,
              "%s: mesh %u tree invalid after the update: %s", what, mi, rt_last_error());
        free(bmin);
    }
}

static void check_frame(rt_accel *acc, const rt_scene *sc, const rt_accel_desc *d, clip_count *cc, const char *what)
{
    const double built = acc->scene_built_sah;
    rt_scene_update u;
    rt_status st = rt_accel_update_scene(acc, sc, d, &u);
    CHECK(st == RT_OK, "%s: update: %s", what, rt_last_error());
    if (st != RT_OK)
        return;
    check_scene_tree(acc, sc, what);
    check_mesh_trees(acc, sc, what);
    CHECK(u.meshes_rebuilt || (u.moved || u.deformed ? u.rebuilt == !(u.refit_sah <= RT_REFIT_MAX_SAH_GROWTH * built) : !u.rebuilt),
          "%s: %s with refit SAH %.4f against %.4f at the last build", what, u.rebuilt ? "rebuilt" : "refit",
          u.refit_sah, built);
    CHECK(u.sah == acc->scene_stats.sah && (u.rebuilt || u.sah == u.refit_sah), "%s: reported SAH", what);
    ++cc->frames;
    ++*(u.rebuilt ? &cc->rebuild : &cc->refit);
    rt_accel *fresh = NULL;
    st = rt_accel_build(sc, d, &fresh);
    CHECK(st == RT_OK, "%s: fresh build: %s", what, rt_last_error());
    if (st != RT_OK)
        return;
    CHECK(fresh->flat == acc->flat && !acc->flat, "%s: two-level both ways (an animated scene is never flattened)",
          what);
    static RtRay rays[NRAYS];
    make_rays(fresh, rays, NRAYS);
    RtKernelData ka = rt_accel_kernel_data(acc), kf = rt_accel_kernel_data(fresh);
    uint32_t differ = 0, hits = 0;
    for (uint32_t i = 0; i < NRAYS; ++i) {
        RtTraceStats s = {0, 0, 0, 0};
        RtHit a = rt_trace_closest(&ka, rays[i], &s), b = rt_trace_closest(&kf, rays[i], &s);
        differ += memcmp(&a, &b, sizeof a) != 0;
        hits += b.inst != RT_INVALID_ID;
    }
    CHECK(differ == 0, "%s: %u of %u closest hits differ from a fresh build's", what, differ, NRAYS);
    CHECK(hits > 0, "%s: the ray batch hits something", what);
    rt_accel_release(fresh);
}

static void check_clip(const char *rel, uint32_t anim, uint32_t frames, rt_rope_order order)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/scenes/%s", RT_SHARED_DIR, rel);
    rt_scene *sc = NULL;
    rt_set_quiet(1);
    REQUIRE(rt_scene_load(path, &sc) == RT_OK, "%s: %s", rel, rt_last_error());
    REQUIRE(sc->num_animations > anim, "%s: has animation %u", rel, anim);
    double t0, t1;
    rt_anim_time_range(&sc->animations[anim], &t0, &t1);
    rt_accel_desc d = {.build = {.builder = RT_BUILDER_PLOC}, .flatten = RT_FLATTEN_AUTO, .rope_order = order};
    REQUIRE(rt_anim_pose(sc, (int32_t)anim, t0) == RT_OK, "%s: pose: %s", rel, rt_last_error());
    rt_accel *acc = NULL;
    REQUIRE(rt_accel_build(sc, &d, &acc) == RT_OK, "%s: build: %s", rel, rt_last_error());
    clip_count cc = {0, 0, 0};
    for (uint32_t f = 1; f <= frames; ++f) {
        char what[1100];
        double t = t0 + (t1 - t0) * f / frames;
        snprintf(what, sizeof what, "%s at %.4f s", rel, t);
        REQUIRE(rt_anim_pose(sc, (int32_t)anim, t) == RT_OK, "%s: pose: %s", what, rt_last_error());
        check_frame(acc, sc, &d, &cc, what);
    }
    printf("%s: %u frames, %u refit, %u rebuilt\n", rel, cc.frames, cc.refit, cc.rebuild);
    rt_accel_release(acc);
    rt_scene_release(sc);
}

/* A unit-cube mesh of random small triangles. */
static void make_mesh(rt_mesh *m, uint32_t ntris)
{
    memset(m, 0, sizeof *m);
    m->num_tris = ntris;
    m->num_vertices = 3 * ntris;
    m->num_submeshes = 1;
    m->positions = malloc(9 * (size_t)ntris * sizeof(float));
    m->indices = malloc(3 * (size_t)ntris * sizeof(uint32_t));
    m->tri_submesh = calloc(ntris, sizeof(uint32_t));
    for (uint32_t t = 0; t < ntris; ++t) {
        double c[3] = {rnd(), rnd(), rnd()};
        for (int k = 0; k < 3; ++k) {
            for (int a = 0; a < 3; ++a)
                m->positions[9 * t + 3 * k + a] = (float)(c[a] + 0.2 * (rnd() - 0.5));
            m->indices[3 * t + k] = 3 * t + k;
        }
    }
}

/* Instance i at frame f: turned about z by f * w_i, moved from a shared cluster along v_i, so the
 * refit boxes of the cluster's tree overlap more every frame. */
static void place(rt_instance *in, const double base[3], const double v[3], double w, uint32_t f)
{
    double c = cos(w * f), s = sin(w * f), m[12] = {c, -s, 0, base[0] + v[0] * f, s, c, 0, base[1] + v[1] * f,
                                                   0, 0, 1, base[2] + v[2] * f};
    REQUIRE(rt_instance_set_transform(in, m), "swarm: a singular transform");
}

static void check_swarm(uint32_t n, uint32_t frames, rt_rope_order order)
{
    rt_mesh meshes[3];
    for (int m = 0; m < 3; ++m)
        make_mesh(&meshes[m], 8 + 8 * (uint32_t)m);
    rt_instance *insts = calloc(n, sizeof *insts);
    double *base = malloc(6 * (size_t)n * sizeof *base), *vel = base + 3 * (size_t)n, *w = malloc(n * sizeof *w);
    for (uint32_t i = 0; i < n; ++i) {
        insts[i].mesh = i % 3;
        insts[i].node = -1;
        for (int k = 0; k < 3; ++k) {
            base[3 * i + k] = 20.0 * rnd();
            vel[3 * i + k] = 4.0 * (rnd() - 0.5);
        }
        w[i] = rnd();
        place(&insts[i], base + 3 * i, vel + 3 * i, w[i], 0);
    }
    rt_scene sc;
    memset(&sc, 0, sizeof sc);
    sc.source = "swarm";
    sc.meshes = meshes;
    sc.num_meshes = 3;
    sc.instances = insts;
    sc.num_instances = n;
    sc.animated = 1;
    rt_accel_desc d = {.build = {.builder = RT_BUILDER_PLOC}, .flatten = RT_FLATTEN_AUTO, .rope_order = order};
    rt_accel *acc = NULL;
    REQUIRE(rt_accel_build(&sc, &d, &acc) == RT_OK, "swarm: build: %s", rt_last_error());
    clip_count cc = {0, 0, 0};
    for (uint32_t f = 1; f <= frames; ++f) {
        char what[64];
        snprintf(what, sizeof what, "swarm of %u, order %d, frame %u", n, (int)order, f);
        for (uint32_t i = 0; i < n; ++i)
            place(&insts[i], base + 3 * i, vel + 3 * i, w[i], f);
        check_frame(acc, &sc, &d, &cc, what);
    }
    printf("swarm of %u, order %d: %u frames, %u refit, %u rebuilt\n", n, (int)order, cc.frames, cc.refit, cc.rebuild);
    /* the clip is made to need both: small steps refit, the scattered cluster rebuilds */
    CHECK(cc.refit > 0 && cc.rebuild > 0, "swarm: both methods ran (%u refit, %u rebuilt)", cc.refit, cc.rebuild);
    rt_accel_release(acc);
    for (int m = 0; m < 3; ++m) {
        free(meshes[m].positions);
        free(meshes[m].indices);
        free(meshes[m].tri_submesh);
    }
    free(insts);
    free(base);
    free(w);
}

int main(void)
{
    check_clip("box_animated/BoxAnimated.glb", 0, 12, RT_ROPE_DIRECTION);
    check_clip("cesium_milk_truck/CesiumMilkTruck.glb", 0, 12, RT_ROPE_FIXED);
    check_clip("recursive_skeletons/RecursiveSkeletons.glb", 0, 6, RT_ROPE_DIRECTION);
    check_clip("cesium_man/CesiumMan.glb", 0, 8, RT_ROPE_DIRECTION);
    check_clip("fox/Fox.glb", 2, 12, RT_ROPE_FIXED);
    check_swarm(300, 12, RT_ROPE_DIRECTION);
    check_swarm(300, 12, RT_ROPE_FIXED);
    return rt_test_finish("test_scene_update");
}
