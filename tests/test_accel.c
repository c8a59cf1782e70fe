/* test_accel.c - the two-level roped BVH and its flattened form on hand-made scenes. The scene
 * structs are filled by hand (the scene module is not used here). */
#include "rt_test.h"
#include "rt_scene_tree_check.h"
#include "core/rt_accel.h"
#include <math.h>
#include <string.h>

/* REQUIRE evaluates its condition twice: call once, then require. */
#define REQUIRE_OK(call, ...)                                                                     \
    do {                                                                                          \
        rt_status st_ = (call);                                                                   \
        REQUIRE(st_ == RT_OK, __VA_ARGS__);                                                       \
    } while (0)

static unsigned long long rng_state = 12345;
static double rnd(void) { return rt_test_u01(&rng_state); }

/* A mesh of separate random triangles (3 vertices each) in the unit cube; bad[] lists triangle
 * ids made degenerate or non-finite. */
static void make_mesh(rt_mesh *m, uint32_t ntris, const uint32_t *bad, uint32_t nbad, uint32_t submeshes)
{
    memset(m, 0, sizeof *m);
    m->num_tris = ntris;
    m->num_vertices = 3 * ntris;
    m->positions = malloc(9 * (size_t)ntris * sizeof(float));
    m->indices = malloc(3 * (size_t)ntris * sizeof(uint32_t));
    m->tri_submesh = malloc((size_t)ntris * sizeof(uint32_t));
    m->num_submeshes = submeshes;
    for (uint32_t t = 0; t < ntris; ++t) {
        double c[3] = {rnd(), rnd(), rnd()};
        for (int k = 0; k < 3; ++k) {
            for (int a = 0; a < 3; ++a)
                m->positions[9 * t + 3 * k + a] = (float)(c[a] + 0.1 * (rnd() - 0.5));
            m->indices[3 * t + k] = 3 * t + k;
        }
        m->tri_submesh[t] = t % submeshes;
    }
    for (uint32_t b = 0; b < nbad; ++b) {
        float *v = m->positions + 9 * bad[b];
        switch (b % 4) {
        case 0: memcpy(v + 3, v, 3 * sizeof(float)); break;                       /* two equal vertices */
        case 1: /* collinear, exactly representable */
            for (int a = 0; a < 3; ++a)
                v[a] = 0.5f, v[3 + a] = 0.75f, v[6 + a] = 1.0f;
            break;
        case 2: v[4] = NAN; break;
        case 3: v[0] = INFINITY; break;
        }
    }
}

static void free_mesh(rt_mesh *m)
{
    free(m->positions);
    free(m->indices);
    free(m->tri_submesh);
}

/* object_to_world = T * R(axis z, then x) * S, with its inverse in double. */
static void set_xform(rt_instance *in, double angle, double scale, double tx, double ty, double tz)
{
    double c = cos(angle), s = sin(angle);
    double rz[9] = {c, -s, 0, s, c, 0, 0, 0, 1}, rx[9] = {1, 0, 0, 0, c, -s, 0, s, c}, r[9];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            r[3 * i + j] = 0;
            for (int k = 0; k < 3; ++k)
                r[3 * i + j] += rx[3 * i + k] * rz[3 * k + j];
        }
    double t[3] = {tx, ty, tz};
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            in->object_to_world[4 * i + j] = r[3 * i + j] * scale;
            in->world_to_object[4 * i + j] = r[3 * j + i] / scale; /* R^T / s */
        }
        in->object_to_world[4 * i + 3] = t[i];
    }
    for (int i = 0; i < 3; ++i) {
        double v = 0;
        for (int j = 0; j < 3; ++j)
            v -= in->world_to_object[4 * i + j] * t[j];
        in->world_to_object[4 * i + 3] = v;
    }
}

static void set_identity(rt_instance *in)
{
    memset(in->object_to_world, 0, sizeof in->object_to_world);
    memset(in->world_to_object, 0, sizeof in->world_to_object);
    for (int i = 0; i < 3; ++i)
        in->object_to_world[5 * i] = in->world_to_object[5 * i] = 1.0;
}

static int tri_is_bad(const rt_mesh *m, uint32_t t, const uint32_t *bad, uint32_t nbad)
{
    (void)m;
    for (uint32_t b = 0; b < nbad; ++b)
        if (bad[b] == t)
            return 1;
    return 0;
}

/* Boxes of the tris in a tree's leaf order, for rt_bvh_validate (leaf slot = primitive). */
static void tri_boxes(const RtTri *tris, uint32_t n, float *bmin, float *bmax)
{
    for (uint32_t i = 0; i < n; ++i)
        for (int a = 0; a < 3; ++a) {
            bmin[3 * i + a] = fminf(tris[i].v0[a], fminf(tris[i].v1[a], tris[i].v2[a]));
            bmax[3 * i + a] = fmaxf(tris[i].v0[a], fmaxf(tris[i].v1[a], tris[i].v2[a]));
        }
}

static void check_mesh_tree(const rt_accel *acc, uint32_t mi, const char *what)
{
    const rt_accel_mesh *am = &acc->meshes[mi];
    float *bmin = malloc(3 * (size_t)(am->tri_count + 1) * sizeof(float));
    float *bmax = malloc(3 * (size_t)(am->tri_count + 1) * sizeof(float));
    tri_boxes(acc->tris + am->tri_offset, am->tri_count, bmin, bmax);
    CHECK(rt_bvh_validate(acc->nodes + am->node_offset, am->node_count, am->tri_count, bmin, bmax, NULL) == 0,
          "%s: mesh %u tree invalid: %s", what, mi, rt_last_error());
    CHECK(am->node_count == (am->tri_count ? 2 * am->tri_count - 1 : 0), "%s: mesh %u node count", what, mi);
    CHECK(am->stats.nodes == am->node_count && am->stats.leaves == am->tri_count, "%s: mesh %u stats", what, mi);
    free(bmin);
    free(bmax);
}


enum { NA = 400, NB = 300, NC = 5 };
static const uint32_t bad_a[] = {3, 17, 18, 250, 399};
static const uint32_t bad_c[] = {0, 1, 2, 3, 4};

/* Nodes compared without their skip: the box and the leaf word. */
static int cmp_node(const void *pa, const void *pb)
{
    RtNode a = *(const RtNode *)pa, b = *(const RtNode *)pb;
    a.skip = b.skip = 0;
    return memcmp(&a, &b, sizeof a);
}

static double node_area(const RtNode *n)
{
    double e[3];
    for (int k = 0; k < 3; ++k)
        e[k] = (double)n->bmax[k] - (double)n->bmin[k];
    return e[0] * e[1] + e[1] * e[2] + e[2] * e[0];
}

/* One copy t[0..n) of the canonical tree c[0..n): the same nodes, roped (a leaf continues at
 * i + 1, an inner node where its right child's subtree ends, the root at n), each inner node's
 * first child the one the order puts first (rope_order.c). */
static void check_order_copy(const RtNode *c, const RtNode *t, uint32_t n, rt_rope_order mode, uint32_t o,
                             const char *what)
{
    int ok = n == 0 || t[0].skip == n;
    for (uint32_t i = 0; i < n && ok; ++i) {
        if (t[i].leaf) {
            ok = t[i].skip == i + 1;
            continue;
        }
        uint32_t l = i + 1, r = l < n ? t[l].skip : n;
        ok = l < n && r < n && t[i].skip == t[r].skip;
        if (!ok)
            break;
        if (mode == RT_ROPE_AREA) {
            ok = node_area(&t[l]) >= node_area(&t[r]);
        } else {
            uint32_t k = o >> 1;
            double cl = (double)t[l].bmin[k] + t[l].bmax[k], cr = (double)t[r].bmin[k] + t[r].bmax[k];
            ok = (o & 1u) ? cl >= cr : cl <= cr;
        }
    }
    CHECK(ok, "%s: rope order %u is not a roped tree in its order", what, o);
    RtNode *a = malloc((n ? n : 1) * sizeof *a), *b = malloc((n ? n : 1) * sizeof *b);
    REQUIRE(a && b, "out of memory");
    memcpy(a, c, n * sizeof *a);
    memcpy(b, t, n * sizeof *b);
    qsort(a, n, sizeof *a, cmp_node);
    qsort(b, n, sizeof *b, cmp_node);
    for (uint32_t i = 0; i < n; ++i)
        a[i].skip = b[i].skip = 0;
    CHECK(n == 0 || memcmp(a, b, n * sizeof *a) == 0, "%s: rope order %u holds other nodes than the tree", what, o);
    free(a);
    free(b);
}

/* The kernels' node array: the builder's (fixed), or its copies in every order. */
static void check_orders(const rt_accel *acc, const char *what)
{
    uint32_t count;
    const RtNode *kn = rt_accel_kernel_nodes(acc, &count);
    RtKernelData kd = rt_accel_kernel_data(acc);
    CHECK(kd.nodes == kn, "%s: kernel data nodes", what);
    if (acc->rope_order == RT_ROPE_FIXED) {
        CHECK(kn == acc->nodes && count == acc->num_nodes && acc->header.node_order_stride == 0, "%s: fixed order",
              what);
        return;
    }
    uint32_t copies = rt_rope_order_count(acc->rope_order);
    CHECK(count == copies * acc->num_nodes &&
              acc->header.node_order_stride == (acc->rope_order == RT_ROPE_DIRECTION ? acc->num_nodes : 0u),
          "%s: %u kernel nodes, stride %u for %u copies of %u", what, count, acc->header.node_order_stride, copies,
          acc->num_nodes);
    for (uint32_t o = 0; o < copies; ++o) {
        const RtNode *t = kn + (size_t)o * acc->num_nodes;
        for (uint32_t m = 0; m < acc->num_meshes; ++m)
            check_order_copy(acc->nodes + acc->meshes[m].node_offset, t + acc->meshes[m].node_offset,
                             acc->meshes[m].node_count, acc->rope_order, o, what);
        check_order_copy(acc->nodes + acc->header.scene_node_offset, t + acc->header.scene_node_offset,
                         acc->header.scene_node_count, acc->rope_order, o, what);
    }
}

static void check_two_level(const rt_scene *sc, rt_accel *acc, const char *what)
{
    CHECK(!acc->flat, "%s: two-level", what);
    CHECK(acc->num_meshes == sc->num_meshes && acc->num_instances == sc->num_instances &&
              acc->header.num_instances == sc->num_instances,
          "%s: counts", what);
    CHECK(acc->dropped_tris == 5 + NC, "%s: dropped %u", what, acc->dropped_tris);
    CHECK(acc->num_tris == NA - 5 + NB && acc->header.num_tris == acc->num_tris, "%s: num_tris %u", what, acc->num_tris);
    for (uint32_t mi = 0; mi < sc->num_meshes; ++mi) {
        const rt_mesh *m = &sc->meshes[mi];
        const rt_accel_mesh *am = &acc->meshes[mi];
        check_mesh_tree(acc, mi, what);
        const uint32_t *bad = mi == 0 ? bad_a : mi == 2 ? bad_c : NULL;
        uint32_t nbad = mi == 1 ? 0 : 5;
        /* prim ids: a permutation of the kept triangles, with their vertices and submesh */
        unsigned char *seen = calloc(m->num_tris, 1);
        int ok = am->tri_count == m->num_tris - nbad;
        for (uint32_t k = 0; k < am->tri_count && ok; ++k) {
            const RtTri *tri = &acc->tris[am->tri_offset + k];
            ok &= tri->prim < m->num_tris && !seen[tri->prim] && !tri_is_bad(m, tri->prim, bad, nbad);
            if (!ok)
                break;
            seen[tri->prim] = 1;
            ok &= memcmp(tri->v0, m->positions + 9 * tri->prim, 3 * sizeof(float)) == 0 &&
                  memcmp(tri->v1, m->positions + 9 * tri->prim + 3, 3 * sizeof(float)) == 0 &&
                  memcmp(tri->v2, m->positions + 9 * tri->prim + 6, 3 * sizeof(float)) == 0;
            ok &= tri->inst == RT_INVALID_ID && tri->submesh == m->tri_submesh[tri->prim];
        }
        CHECK(ok, "%s: mesh %u: RtTri prims are the kept triangles, once each, object space", what, mi);
        free(seen);
    }
    for (uint32_t i = 0; i < sc->num_instances; ++i) {
        const RtInstance *ri = &acc->instances[i];
        const rt_instance *si = &sc->instances[i];
        const rt_accel_mesh *am = &acc->meshes[si->mesh];
        int ok = ri->node_offset == am->node_offset && ri->node_count == am->node_count &&
                 ri->tri_offset == am->tri_offset && ri->mesh == si->mesh && ri->material_offset == si->material_offset;
        for (int k = 0; k < 12; ++k)
            ok &= ri->object_to_world[k] == (float)si->object_to_world[k];
        for (int r = 0; r < 3; ++r) { /* T = T_hi + T_lo to float's precision twice over */
            double t = si->object_to_world[4 * r + 3];
            ok &= ri->t_lo[r] == (float)(t - (double)ri->object_to_world[4 * r + 3]) &&
                  fabs((double)ri->object_to_world[4 * r + 3] + (double)ri->t_lo[r] - t) <= 0x1p-46 * fabs(t);
            for (int c = 0; c < 3; ++c)
                ok &= ri->inv_linear[3 * r + c] == (float)si->world_to_object[4 * r + c];
        }
        CHECK(ok, "%s: instance %u fields", what, i);
    }
    check_scene_tree(acc, sc, what);
    CHECK(acc->meshes[0].build_us > 0 && acc->mesh_build_us >= acc->meshes[0].build_us && acc->scene_build_us > 0,
          "%s: build times", what);
    check_orders(acc, what);
    RtKernelData kd = rt_accel_kernel_data(acc);
    CHECK(kd.tris == acc->tris && kd.instances == acc->instances &&
              kd.header.scene_node_offset == acc->header.scene_node_offset &&
              kd.header.scene_node_count == acc->header.scene_node_count,
          "%s: kernel data", what);
}

static void check_flat(const rt_scene *sc, rt_accel *acc, const char *what)
{
    CHECK(acc->flat, "%s: flat", what);
    CHECK(acc->num_meshes == 1 && acc->num_instances == sc->num_instances + 1 &&
              acc->header.num_instances == sc->num_instances,
          "%s: counts", what);
    const rt_accel_mesh *am = &acc->meshes[0];
    check_mesh_tree(acc, 0, what);
    check_orders(acc, what);
    /* (inst, prim): every kept instanced triangle once, in world space */
    uint64_t expect = 0;
    for (uint32_t i = 0; i < sc->num_instances; ++i) {
        uint32_t mi = sc->instances[i].mesh;
        expect += sc->meshes[mi].num_tris - (mi == 1 ? 0 : 5);
    }
    CHECK(am->tri_count == expect && acc->num_tris == expect, "%s: %u flat tris, expected %llu", what, am->tri_count,
          (unsigned long long)expect);
    unsigned char *seen = calloc(sc->num_instances * 512, 1);
    int ok = 1;
    for (uint32_t k = 0; k < acc->num_tris && ok; ++k) {
        const RtTri *t = &acc->tris[k];
        ok &= t->inst < sc->num_instances && t->prim < 512 && !seen[t->inst * 512 + t->prim];
        if (!ok)
            break;
        seen[t->inst * 512 + t->prim] = 1;
        const rt_instance *si = &sc->instances[t->inst];
        const rt_mesh *m = &sc->meshes[si->mesh];
        ok &= t->prim < m->num_tris && t->submesh == m->tri_submesh[t->prim];
        const float *vs[3] = {t->v0, t->v1, t->v2};
        for (int v = 0; v < 3 && ok; ++v) {
            double w[3];
            xform(si->object_to_world, m->positions + 9 * t->prim + 3 * v, w);
            for (int a = 0; a < 3; ++a)
                ok &= vs[v][a] == (float)w[a];
        }
    }
    CHECK(ok, "%s: flat tris are the world-space (inst, prim) triangles once each", what);
    free(seen);
    const RtInstance *pi = &acc->instances[sc->num_instances];
    CHECK(pi->flags == (RT_INST_FLAT | RT_INST_IDENTITY) && pi->node_offset == 0 && pi->node_count == am->node_count &&
              pi->tri_offset == 0,
          "%s: the pseudo-instance", what);
    CHECK(acc->header.scene_node_count == 1 && acc->header.scene_node_offset == am->node_count &&
              acc->nodes[acc->header.scene_node_offset].leaf == ((sc->num_instances << RT_LEAF_COUNT_BITS) | 1u) &&
              acc->nodes[acc->header.scene_node_offset].skip == 1,
          "%s: flat scene tree is one leaf on the pseudo-instance", what);
}

int main(void)
{
    rt_mesh meshes[3];
    make_mesh(&meshes[0], NA, bad_a, 5, 3);
    make_mesh(&meshes[1], NB, NULL, 0, 1);
    make_mesh(&meshes[2], NC, bad_c, 5, 1);
    rt_instance insts[5];
    memset(insts, 0, sizeof insts);
    insts[0].mesh = 0, set_identity(&insts[0]);
    insts[1].mesh = 0, set_xform(&insts[1], 0.7, 2.5, 3, -1, 0.5);
    insts[2].mesh = 1, set_xform(&insts[2], -1.3, 0.25, -2, 4, 1);
    insts[3].mesh = 2, set_xform(&insts[3], 0.1, 1.0, 0, 0, 0);
    insts[4].mesh = 1, set_xform(&insts[4], 2.0, 7.0, 10, 10, -10);
    for (uint32_t i = 0; i < 5; ++i)
        insts[i].material_offset = 3 * i;
    rt_scene sc;
    memset(&sc, 0, sizeof sc);
    sc.source = "hand-made";
    sc.meshes = meshes;
    sc.num_meshes = 3;
    sc.instances = insts;
    sc.num_instances = 5;

    /* both builders, in every rope order */
    static const char *const order_names[] = {"direction", "fixed", "area"};
    for (int bo = 0; bo < 6; ++bo) {
        int b = bo % 2;
        char what[64];
        rt_accel_desc d = {.build = {.builder = (rt_builder)b}, .flatten = RT_FLATTEN_AUTO, .rope_order = (rt_rope_order)(bo / 2)};
        rt_accel *acc = NULL;
        snprintf(what, sizeof what, "two-level %s %s", rt_builder_name((rt_builder)b), order_names[bo / 2]);
        REQUIRE_OK(rt_accel_build(&sc, &d, &acc), "%s: %s", what, rt_last_error());
        CHECK(acc->instances[0].flags == RT_INST_IDENTITY && acc->instances[1].flags == 0, "%s: identity flags", what);
        check_two_level(&sc, acc, what);
        /* move an instance: only the scene tree changes */
        size_t pool = acc->header.scene_node_offset;
        RtNode *before = malloc(pool * sizeof *before);
        memcpy(before, acc->nodes, pool * sizeof *before);
        set_xform(&insts[2], 0.4, 3.0, 20, 0, 0);
        REQUIRE_OK(rt_accel_rebuild_scene(acc, &sc, &d), "%s: rebuild: %s", what, rt_last_error());
        CHECK(acc->header.scene_node_offset == pool && memcmp(before, acc->nodes, pool * sizeof *before) == 0,
              "%s: the pool is untouched by a scene rebuild", what);
        check_two_level(&sc, acc, what);
        free(before);
        set_xform(&insts[2], -1.3, 0.25, -2, 4, 1);
        rt_accel_release(acc);

        d.flatten = RT_FLATTEN_ON;
        snprintf(what, sizeof what, "flat %s %s", rt_builder_name((rt_builder)b), order_names[bo / 2]);
        REQUIRE_OK(rt_accel_build(&sc, &d, &acc), "%s: %s", what, rt_last_error());
        check_flat(&sc, acc, what);
        CHECK(acc->dropped_tris == 2 * 5 + 5, "%s: dropped %u instanced triangles", what, acc->dropped_tris);
        REQUIRE_OK(rt_accel_rebuild_scene(acc, &sc, &d), "%s: rebuild: %s", what, rt_last_error());
        check_flat(&sc, acc, what);
        rt_accel_release(acc);
    }

    /* AUTO picks one level only when each mesh is used once with the identity */
    {
        rt_instance two[2];
        memset(two, 0, sizeof two);
        two[0].mesh = 0, set_identity(&two[0]);
        two[1].mesh = 1, set_identity(&two[1]);
        rt_scene s2 = sc;
        s2.instances = two;
        s2.num_instances = 2;
        s2.num_meshes = 2;
        rt_accel_desc d = {.build = {.builder = RT_BUILDER_BINNED}, .flatten = RT_FLATTEN_AUTO, .rope_order = RT_ROPE_DIRECTION};
        rt_accel *acc;
        REQUIRE_OK(rt_accel_build(&s2, &d, &acc), "auto: %s", rt_last_error());
        check_flat(&s2, acc, "auto identity");
        CHECK(acc->dropped_tris == 5, "auto: dropped");
        rt_accel_release(acc);
        d.flatten = RT_FLATTEN_OFF;
        REQUIRE_OK(rt_accel_build(&s2, &d, &acc), "off: %s", rt_last_error());
        CHECK(!acc->flat, "OFF keeps two levels");
        rt_accel_release(acc);
        d.flatten = RT_FLATTEN_AUTO;
        two[1].object_to_world[3] = 1.0; /* a translation */
        REQUIRE_OK(rt_accel_build(&s2, &d, &acc), "auto: %s", rt_last_error());
        CHECK(!acc->flat, "AUTO: a non-identity transform keeps two levels");
        rt_accel_release(acc);
        two[1].object_to_world[3] = 0.0;
        two[1].mesh = 0; /* mesh 0 twice, mesh 1 unused */
        REQUIRE_OK(rt_accel_build(&s2, &d, &acc), "auto: %s", rt_last_error());
        CHECK(!acc->flat, "AUTO: a mesh used twice keeps two levels");
        rt_accel_release(acc);
        s2.num_instances = 1; /* mesh 1 unused */
        REQUIRE_OK(rt_accel_build(&s2, &d, &acc), "auto: %s", rt_last_error());
        CHECK(!acc->flat, "AUTO: an unused mesh keeps two levels");
        rt_accel_release(acc);
    }

    /* an empty scene, and bad input */
    {
        rt_scene e;
        memset(&e, 0, sizeof e);
        e.source = "empty";
        rt_accel_desc d = {.build = {.builder = RT_BUILDER_BINNED}, .flatten = RT_FLATTEN_OFF, .rope_order = RT_ROPE_DIRECTION};
        rt_accel *acc;
        REQUIRE_OK(rt_accel_build(&e, &d, &acc), "empty: %s", rt_last_error());
        CHECK(acc->num_nodes == 0 && acc->header.scene_node_count == 0 && acc->num_tris == 0, "empty accel");
        rt_accel_release(acc);
        meshes[1].indices[7] = meshes[1].num_vertices;
        CHECK(rt_accel_build(&sc, &d, &acc) == RT_ERR_INPUT && acc == NULL && strstr(rt_last_error(), "hand-made"),
              "an index out of range is refused: %s", rt_last_error());
        meshes[1].indices[7] = 7;
        insts[4].mesh = 9;
        CHECK(rt_accel_build(&sc, &d, &acc) == RT_ERR_INPUT, "a bad mesh id is refused");
        insts[4].mesh = 1;
        insts[4].object_to_world[0] = NAN;
        CHECK(rt_accel_build(&sc, &d, &acc) == RT_ERR_INPUT, "a non-finite transform is refused");
    }
    for (int m = 0; m < 3; ++m)
        free_mesh(&meshes[m]);
    return rt_test_finish("test_accel");
}
