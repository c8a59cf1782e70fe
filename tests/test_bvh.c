/* test_bvh.c - both builders, rope linking, the evaluator and the validator, Morton codes. */
#include "rt_test.h"
#include "core/rt_bvh.h"
#include <math.h>
#include <string.h>

/* REQUIRE evaluates its condition twice: call once, then require. */
#define REQUIRE_OK(call, ...)                                                                     \
    do {                                                                                          \
        rt_status st_ = (call);                                                                   \
        REQUIRE(st_ == RT_OK, __VA_ARGS__);                                                       \
    } while (0)
#include <time.h>

typedef struct soup {
    uint32_t n;
    float *bmin, *bmax, *centroid;
} soup;

static unsigned long long rng_state = 0x9E3779B97F4A7C15ull;
static double rnd(void) { return rt_test_u01(&rng_state); }

static void soup_alloc(soup *s, uint32_t n)
{
    s->n = n;
    s->bmin = malloc(3 * (size_t)(n ? n : 1) * sizeof(float));
    s->bmax = malloc(3 * (size_t)(n ? n : 1) * sizeof(float));
    s->centroid = malloc(3 * (size_t)(n ? n : 1) * sizeof(float));
    REQUIRE(s->bmin && s->bmax && s->centroid, "out of memory");
}

static void soup_free(soup *s)
{
    free(s->bmin);
    free(s->bmax);
    free(s->centroid);
}

/* A triangle: box and vertex average from three vertices. */
static void soup_tri(soup *s, uint32_t i, const float v[9])
{
    for (int a = 0; a < 3; ++a) {
        float x = v[a], y = v[3 + a], z = v[6 + a];
        s->bmin[3 * i + a] = fminf(x, fminf(y, z));
        s->bmax[3 * i + a] = fmaxf(x, fmaxf(y, z));
        s->centroid[3 * i + a] = (float)(((double)x + y + z) / 3.0);
    }
}

/* Random small triangles in the unit cube (flat: z = 0 when plane). */
static void soup_random(soup *s, uint32_t n, int plane, double size)
{
    soup_alloc(s, n);
    for (uint32_t i = 0; i < n; ++i) {
        double c[3] = {rnd(), rnd(), plane ? 0.0 : rnd()};
        float v[9];
        for (int k = 0; k < 3; ++k)
            for (int a = 0; a < 3; ++a)
                v[3 * k + a] = (float)(c[a] + (plane && a == 2 ? 0.0 : size * (rnd() - 0.5)));
        soup_tri(s, i, v);
    }
}

static double now_us(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e6 + t.tv_nsec * 1e-3;
}

/* Build, rope, validate, evaluate. Returns the SAH (or -1 on failure). */
static double check_build(const char *what, const soup *s, rt_builder b, const rt_build_desc *extra)
{
    rt_build_desc desc = extra ? *extra : (rt_build_desc){0};
    desc.builder = b;
    desc = rt_build_desc_defaults(desc);
    rt_build_input in = {s->n, s->bmin, s->bmax, s->centroid};
    rt_bvh bvh;
    double t0 = now_us();
    rt_status st = rt_build(&in, &desc, &bvh);
    double t1 = now_us();
    CHECK(st == RT_OK, "%s %s: build failed: %s", what, rt_builder_name(b), rt_last_error());
    if (st != RT_OK)
        return -1.0;
    CHECK(bvh.num_nodes == (s->n ? 2 * s->n - 1 : 0), "%s %s: %u nodes for %u prims", what, rt_builder_name(b),
          bvh.num_nodes, s->n);
    RtNode *nodes;
    uint32_t nn, *order;
    st = rt_rope_link(&bvh, &nodes, &nn, &order);
    CHECK(st == RT_OK, "%s %s: rope failed: %s", what, rt_builder_name(b), rt_last_error());
    if (st != RT_OK) {
        rt_bvh_free(&bvh);
        return -1.0;
    }
    int bad = rt_bvh_validate(nodes, nn, s->n, s->bmin, s->bmax, order);
    CHECK(!bad, "%s %s: invalid tree: %s", what, rt_builder_name(b), rt_last_error());
    rt_bvh_stats stats;
    rt_bvh_eval(nodes, nn, &stats);
    CHECK(stats.nodes == nn && stats.leaves == s->n && stats.leaf_hist[1] == s->n, "%s: eval counts", what);
    CHECK(s->n < 2 || stats.depth >= (uint32_t)ceil(log2((double)s->n)), "%s: depth %u below log2(%u)", what,
          stats.depth, s->n);
    printf("%-28s %-6s n=%-8u %10.0f us  depth %3u  SAH %.3f\n", what, rt_builder_name(b), s->n, t1 - t0,
           stats.depth, stats.sah);
    /* leaves of up to max_leaf: valid, the same leaf order, every size within the limit, and the
     * SAH collapse never raises the cost it minimises */
    uint32_t leaf_sizes[] = {desc.max_leaf, 2, RT_LEAF_MAX_COUNT};
    for (size_t k = 0; k < sizeof leaf_sizes / sizeof *leaf_sizes; ++k) {
        uint32_t L = leaf_sizes[k];
        if (L <= 1)
            continue;
        RtNode *ln;
        uint32_t lnn, *lorder;
        st = rt_rope_link_leaves(&bvh, L, &ln, &lnn, &lorder);
        CHECK(st == RT_OK, "%s %s: rope (max leaf %u) failed: %s", what, rt_builder_name(b), L, rt_last_error());
        if (st != RT_OK)
            continue;
        bad = rt_bvh_validate(ln, lnn, s->n, s->bmin, s->bmax, lorder);
        CHECK(!bad, "%s %s max leaf %u: invalid tree: %s", what, rt_builder_name(b), L, rt_last_error());
        CHECK(s->n == 0 || memcmp(order, lorder, s->n * sizeof *order) == 0, "%s: max leaf %u changed the leaf order",
              what, L);
        rt_bvh_stats ls;
        rt_bvh_eval(ln, lnn, &ls);
        uint32_t prims = 0;
        for (uint32_t c = 0; c <= RT_LEAF_MAX_COUNT; ++c) {
            prims += c * ls.leaf_hist[c];
            CHECK(c <= L || ls.leaf_hist[c] == 0, "%s: %u leaves of %u > max leaf %u", what, ls.leaf_hist[c], c, L);
        }
        CHECK(prims == s->n && lnn <= nn, "%s max leaf %u: %u primitives in leaves, %u nodes", what, L, prims, lnn);
        CHECK(ls.sah <= stats.sah * (1.0 + 1e-9), "%s max leaf %u: SAH %.6f above one-per-leaf %.6f", what, L,
              ls.sah, stats.sah);
        free(ln);
        free(lorder);
    }
    rt_bvh_free(&bvh);
    free(nodes);
    free(order);
    return stats.sah;
}

static void test_morton(void)
{
    const float lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    CHECK(rt_morton3(0, 0, 0, lo, hi) == 0, "origin");
    CHECK(rt_morton3(1, 1, 1, lo, hi) == 0x3FFFFFFFu, "far corner is all 30 bits: %08x", rt_morton3(1, 1, 1, lo, hi));
    /* one cell step along each axis: x is the most significant of each triple */
    float step = 1.0f / 1024.0f * 1.5f;
    CHECK(rt_morton3(step, 0, 0, lo, hi) == 4u, "x lsb");
    CHECK(rt_morton3(0, step, 0, lo, hi) == 2u, "y lsb");
    CHECK(rt_morton3(0, 0, step, lo, hi) == 1u, "z lsb");
    /* the top octant bit is the x half */
    CHECK(rt_morton3(0.75f, 0.25f, 0.25f, lo, hi) >> 27 == 4u, "octant x");
    CHECK(rt_morton3(0.25f, 0.25f, 0.75f, lo, hi) >> 27 == 1u, "octant z");
    /* clamping and degenerate axes */
    CHECK(rt_morton3(-5, -5, -5, lo, hi) == 0, "below clamps to 0");
    CHECK(rt_morton3(7, 7, 7, lo, hi) == 0x3FFFFFFFu, "above clamps to the last cell");
    CHECK(rt_morton3(NAN, 0, 0, lo, hi) == 0, "NaN to cell 0");
    const float flat[3] = {2, 2, 2};
    CHECK(rt_morton3(2, 2, 2, flat, flat) == 0, "a flat range is one cell");
    /* monotone along an axis */
    uint32_t prev = 0;
    int mono = 1;
    for (int i = 0; i < 1024; ++i) {
        uint32_t c = rt_morton3((i + 0.5f) / 1024.0f, 0, 0, lo, hi);
        if (i && c <= prev)
            mono = 0;
        prev = c;
    }
    CHECK(mono, "x cells increase the code");
}

/* A hand tree of 3 primitives on a line: naive pairs 0 with its nearest (1), carries 2. */
static void test_naive_small(void)
{
    soup s;
    soup_alloc(&s, 3);
    const float xs[3] = {0.0f, 1.0f, 10.0f};
    for (int i = 0; i < 3; ++i) {
        float v[9] = {xs[i], 0, 0, xs[i], 0, 0, xs[i], 0, 0};
        soup_tri(&s, i, v);
    }
    rt_build_input in = {3, s.bmin, s.bmax, s.centroid};
    rt_bvh bvh;
    REQUIRE_OK(rt_build_naive(&in, &bvh), "naive 3");
    REQUIRE(bvh.num_nodes == 5, "5 nodes");
    const rt_bvh_node *r = &bvh.nodes[bvh.root];
    CHECK(r->child[0] >= 0, "root is inner");
    const rt_bvh_node *l = &bvh.nodes[r->child[0]], *rr = &bvh.nodes[r->child[1]];
    CHECK(l->child[0] >= 0 && bvh.nodes[l->child[0]].prim == 0 && bvh.nodes[l->child[1]].prim == 1,
          "(0,1) paired first, 0 on the left");
    CHECK(rr->child[0] < 0 && rr->prim == 2, "2 carried as the odd node");
    /* ties go to the lowest index: 1 is equidistant from 0 and 2 */
    s.centroid[0] = 0.0f, s.centroid[3] = 1.0f, s.centroid[6] = 2.0f;
    rt_bvh_free(&bvh);
    /* order 1, 0, 2 as positions: put the equidistant one first */
    s.centroid[0] = 1.0f, s.centroid[3] = 0.0f, s.centroid[6] = 2.0f;
    REQUIRE_OK(rt_build_naive(&in, &bvh), "naive 3 ties");
    r = &bvh.nodes[bvh.root];
    l = &bvh.nodes[r->child[0]];
    CHECK(l->child[0] >= 0 && bvh.nodes[l->child[0]].prim == 0 && bvh.nodes[l->child[1]].prim == 1,
          "a tie goes to the lower index");
    rt_bvh_free(&bvh);
    soup_free(&s);
}

/* ploc on 4 boxes on a line at 0, 1, 10, 11 (input order 2, 0, 3, 1): the mutual nearest pairs
 * by merged area are (0, 1) and (10, 11), each with its lower Morton position on the left. */
static void test_ploc_small(void)
{
    soup s;
    soup_alloc(&s, 4);
    const float xs[4] = {10.0f, 0.0f, 11.0f, 1.0f};
    for (int i = 0; i < 4; ++i) {
        float v[9] = {xs[i], 0, 0, xs[i] + 0.5f, 0, 0, xs[i], 0.5f, 0};
        soup_tri(&s, i, v);
    }
    rt_build_input in = {4, s.bmin, s.bmax, s.centroid};
    rt_build_desc d = rt_build_desc_defaults((rt_build_desc){.builder = RT_BUILDER_PLOC});
    rt_bvh bvh;
    REQUIRE_OK(rt_build(&in, &d, &bvh), "ploc 4");
    REQUIRE(bvh.num_nodes == 7, "7 nodes");
    const rt_bvh_node *r = &bvh.nodes[bvh.root];
    REQUIRE(r->child[0] >= 0 && r->child[1] >= 0, "root is inner");
    const rt_bvh_node *l = &bvh.nodes[r->child[0]], *rr = &bvh.nodes[r->child[1]];
    CHECK(l->child[0] >= 0 && bvh.nodes[l->child[0]].prim == 1 && bvh.nodes[l->child[1]].prim == 3,
          "(x=0, x=1) paired, on the left");
    CHECK(rr->child[0] >= 0 && bvh.nodes[rr->child[0]].prim == 0 && bvh.nodes[rr->child[1]].prim == 2,
          "(x=10, x=11) paired, on the right");
    rt_bvh_free(&bvh);
    soup_free(&s);
}

static void test_sizes(void)
{
    const uint32_t sizes[] = {0, 1, 2, 3, 7, 100, 1000, 5000, 20000};
    for (size_t k = 0; k < sizeof sizes / sizeof *sizes; ++k) {
        soup s;
        soup_random(&s, sizes[k], 0, 0.02);
        char what[64];
        snprintf(what, sizeof what, "random soup %u", sizes[k]);
        double sn = check_build(what, &s, RT_BUILDER_NAIVE, NULL);
        double sb = check_build(what, &s, RT_BUILDER_BINNED, NULL);
        double sp = check_build(what, &s, RT_BUILDER_PLOC, NULL);
        if (sizes[k] >= 1000)
            CHECK(sb > 0 && sn > 0 && sb / sn < 1.5 && sb / sn > 0.3, "%s: SAH binned %.3f vs naive %.3f", what,
                  sb, sn);
        if (sizes[k] >= 1000) /* the point of ploc: a better tree than the Morton-bin pairing */
            CHECK(sp > 0 && sp < sb, "%s: SAH ploc %.3f not below binned %.3f", what, sp, sb);
        soup_free(&s);
    }
    soup s;
    soup_random(&s, 200000, 0, 0.005);
    check_build("random soup 200k", &s, RT_BUILDER_BINNED, NULL);
    check_build("random soup 200k", &s, RT_BUILDER_PLOC, NULL);
    soup t;
    soup_random(&t, 20000, 0, 0.005);
    for (uint32_t r = 1; r <= RT_PLOC_RADIUS_MAX; r *= 4) {
        char what[64];
        snprintf(what, sizeof what, "soup 20k ploc radius %u", r);
        rt_build_desc d = {.builder = RT_BUILDER_PLOC, .ploc_radius = r};
        check_build(what, &t, RT_BUILDER_PLOC, &d);
    }
    soup_free(&t);
    /* extreme bin parameters still give valid trees */
    const rt_build_desc odd[] = {{.builder = RT_BUILDER_BINNED, .bin_bits = 30, .bin_cap = 2},
                                 {.builder = RT_BUILDER_BINNED, .bin_bits = 1, .bin_cap = 1000},
                                 {.builder = RT_BUILDER_BINNED, .bin_bits = 30, .bin_cap = 3}};
    for (size_t k = 0; k < sizeof odd / sizeof *odd; ++k) {
        char what[64];
        snprintf(what, sizeof what, "soup 200k bits %u cap %u", odd[k].bin_bits, odd[k].bin_cap);
        if (odd[k].bin_cap > 100) { /* a wide cap makes pairing the cost: keep it small */
            soup t;
            soup_random(&t, 20000, 0, 0.005);
            check_build(what, &t, RT_BUILDER_BINNED, &odd[k]);
            soup_free(&t);
        } else {
            check_build(what, &s, RT_BUILDER_BINNED, &odd[k]);
        }
    }
    soup_free(&s);
}

static void test_bad_desc(void)
{
    soup s;
    soup_random(&s, 10, 0, 0.1);
    rt_build_input in = {10, s.bmin, s.bmax, s.centroid};
    rt_bvh bvh;
    rt_build_desc d = {.builder = RT_BUILDER_BINNED, .bin_bits = 31, .bin_cap = 8};
    CHECK(rt_build(&in, &d, &bvh) == RT_ERR_INPUT && bvh.num_nodes == 0, "bin_bits 31 refused");
    d = (rt_build_desc){.builder = RT_BUILDER_BINNED, .bin_bits = 10, .bin_cap = 1};
    CHECK(rt_build(&in, &d, &bvh) == RT_ERR_INPUT, "bin_cap 1 refused");
    d = (rt_build_desc){.builder = (rt_builder)7};
    CHECK(rt_build(&in, &d, &bvh) == RT_ERR_INPUT, "unknown builder refused");
    CHECK(strcmp(rt_builder_name(RT_BUILDER_NAIVE), "naive") == 0 && strcmp(rt_builder_name(RT_BUILDER_BINNED), "binned") == 0, "names");
    CHECK(strcmp(rt_builder_name(RT_BUILDER_PLOC), "ploc") == 0, "ploc's name");
    d = (rt_build_desc){.builder = RT_BUILDER_PLOC, .ploc_radius = RT_PLOC_RADIUS_MAX + 1};
    CHECK(rt_build(&in, &d, &bvh) == RT_ERR_INPUT && bvh.num_nodes == 0, "ploc radius above the maximum refused");
    /* naive and binned default to the paper's one primitive per leaf */
    CHECK(rt_build_desc_defaults((rt_build_desc){.builder = RT_BUILDER_NAIVE}).max_leaf == 1 &&
              rt_build_desc_defaults((rt_build_desc){.builder = RT_BUILDER_BINNED}).max_leaf == 1 &&
              rt_build_desc_defaults((rt_build_desc){.builder = RT_BUILDER_PLOC}).max_leaf == RT_PLOC_DEFAULT_MAX_LEAF,
          "default leaf sizes");
    soup_free(&s);
}

static void test_stress(void)
{
    /* all centroids equal */
    soup s;
    soup_alloc(&s, 20000);
    for (uint32_t i = 0; i < s.n; ++i) {
        float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
        soup_tri(&s, i, v);
    }
    check_build("equal centroids 20k", &s, RT_BUILDER_NAIVE, NULL);
    check_build("equal centroids 20k", &s, RT_BUILDER_BINNED, NULL);
    check_build("equal centroids 20k", &s, RT_BUILDER_PLOC, NULL);
    soup_free(&s);
    soup_alloc(&s, 1000000);
    for (uint32_t i = 0; i < s.n; ++i) {
        float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
        soup_tri(&s, i, v);
    }
    check_build("equal centroids 1M", &s, RT_BUILDER_BINNED, NULL);
    soup_free(&s);
    /* all but two in one Morton cell: two far outliers stretch the centroid bounds */
    soup_random(&s, 20000, 0, 1e-7);
    for (uint32_t i = 0; i < s.n; ++i)
        for (int a = 0; a < 3; ++a) {
            float c = 0.5f + (float)(rnd() * 1e-6);
            s.centroid[3 * i + a] = c;
            s.bmin[3 * i + a] = c - 1e-7f;
            s.bmax[3 * i + a] = c + 1e-7f;
        }
    for (int a = 0; a < 3; ++a) {
        s.centroid[a] = s.bmin[a] = s.bmax[a] = -1000.0f;
        s.centroid[3 + a] = s.bmin[3 + a] = s.bmax[3 + a] = 1000.0f;
    }
    check_build("one Morton cell 20k", &s, RT_BUILDER_NAIVE, NULL);
    check_build("one Morton cell 20k", &s, RT_BUILDER_BINNED, NULL);
    check_build("one Morton cell 20k", &s, RT_BUILDER_PLOC, NULL);
    soup_free(&s);
    /* triangles on one plane */
    soup_random(&s, 20000, 1, 0.001);
    check_build("one plane 20k", &s, RT_BUILDER_NAIVE, NULL);
    check_build("one plane 20k", &s, RT_BUILDER_BINNED, NULL);
    check_build("one plane 20k", &s, RT_BUILDER_PLOC, NULL);
    soup_free(&s);
    soup_random(&s, 1000000, 1, 0.0005);
    check_build("one plane 1M", &s, RT_BUILDER_BINNED, NULL);
    check_build("one plane 1M", &s, RT_BUILDER_PLOC, NULL);
    soup_free(&s);
    /* boxes so large that every merged area overflows float: ploc's pairwise fallback */
    soup_random(&s, 20000, 0, 0.01);
    for (uint32_t i = 0; i < 3 * s.n; ++i) {
        s.bmin[i] *= 1e30f;
        s.bmax[i] *= 1e30f;
        s.centroid[i] *= 1e30f;
    }
    check_build("boxes of 1e30 20k", &s, RT_BUILDER_PLOC, NULL);
    soup_free(&s);
    /* non-finite centroids must not hang or crash */
    soup_random(&s, 1000, 0, 0.01);
    for (uint32_t i = 0; i < s.n; i += 3)
        s.centroid[3 * i] = (i % 2) ? NAN : INFINITY;
    rt_build_input in = {s.n, s.bmin, s.bmax, s.centroid};
    for (int b = 0; b < 3; ++b) {
        rt_build_desc d = rt_build_desc_defaults((rt_build_desc){.builder = (rt_builder)b});
        rt_bvh bvh;
        CHECK(rt_build(&in, &d, &bvh) == RT_OK && bvh.num_nodes == 2 * s.n - 1, "non-finite centroids build");
        rt_bvh_free(&bvh);
    }
    soup_free(&s);
}

/* The validator must catch broken trees. */
static void test_validator(void)
{
    soup s;
    soup_random(&s, 50, 0, 0.05);
    rt_build_input in = {s.n, s.bmin, s.bmax, s.centroid};
    rt_build_desc d = rt_build_desc_defaults((rt_build_desc){0});
    rt_bvh bvh;
    REQUIRE_OK(rt_build(&in, &d, &bvh), "build");
    RtNode *nodes;
    uint32_t nn, *order;
    REQUIRE_OK(rt_rope_link(&bvh, &nodes, &nn, &order), "rope");
    rt_bvh_free(&bvh);
    CHECK(nodes[0].skip == nn && nodes[0].leaf == 0, "root skip is the end marker");
    CHECK(rt_bvh_validate(nodes, nn, s.n, s.bmin, s.bmax, order) == 0, "valid");
    /* a wrong skip */
    uint32_t i = 1;
    while (nodes[i].leaf)
        ++i;
    uint32_t keep = nodes[i].skip;
    nodes[i].skip = keep + 1;
    CHECK(rt_bvh_validate(nodes, nn, s.n, s.bmin, s.bmax, order) != 0 && strstr(rt_last_error(), "skip"),
          "wrong skip caught: %s", rt_last_error());
    nodes[i].skip = keep;
    /* a child box poking out of its parent */
    float kb = nodes[i + 1].bmax[0];
    nodes[i + 1].bmax[0] = nodes[i].bmax[0] + 1.0f;
    CHECK(rt_bvh_validate(nodes, nn, s.n, s.bmin, s.bmax, order) != 0, "child box outside caught");
    nodes[i + 1].bmax[0] = kb;
    /* a primitive twice */
    uint32_t o = order[1];
    order[1] = order[0];
    CHECK(rt_bvh_validate(nodes, nn, s.n, s.bmin, s.bmax, order) != 0 && strstr(rt_last_error(), "twice"),
          "duplicate primitive caught: %s", rt_last_error());
    order[1] = o;
    /* a leaf box that misses its primitive */
    uint32_t l = 0;
    while (!nodes[l].leaf)
        ++l;
    float kl = nodes[l].bmin[1];
    nodes[l].bmin[1] = nodes[l].bmax[1];
    int caught = rt_bvh_validate(nodes, nn, s.n, s.bmin, s.bmax, order) != 0;
    CHECK(caught || s.bmin[3 * order[nodes[l].leaf >> 4] + 1] == s.bmax[3 * order[nodes[l].leaf >> 4] + 1],
          "leaf box not covering its primitive caught");
    nodes[l].bmin[1] = kl;
    CHECK(rt_bvh_validate(nodes, nn, s.n, s.bmin, s.bmax, order) == 0, "restored");
    /* the evaluator on a hand-made 3-node tree: root area 6 (unit cube), leaves 0 area */
    RtNode t[3] = {{{0, 0, 0}, 3, {1, 1, 1}, 0}, {{0, 0, 0}, 2, {0, 0, 0}, (0u << 4) | 1}, {{1, 1, 1}, 3, {1, 1, 1}, (1u << 4) | 2}};
    rt_bvh_stats st;
    rt_bvh_eval(t, 3, &st);
    CHECK(st.inner == 1 && st.leaves == 2 && st.depth == 1 && st.leaf_hist[1] == 1 && st.leaf_hist[2] == 1,
          "eval counts");
    CHECK(fabs(st.sah - RT_SAH_C_TRAV) < 1e-12, "eval SAH %.6f", st.sah);
    CHECK(rt_bvh_validate(t, 3, 3, NULL, NULL, NULL) == 0, "3-node tree valid: %s", rt_last_error());
    free(nodes);
    free(order);
    soup_free(&s);
}

int main(void)
{
    test_morton();
    test_naive_small();
    test_ploc_small();
    test_validator();
    test_bad_desc();
    test_sizes();
    test_stress();
    return rt_test_finish("test_bvh");
}
