/* test_kernels_gl - the kernels' central promise: the GL driver takes the same branches as C, bit
 * for bit. numeric.h over ~1.2M inputs (every class: random bits, all mantissas of [1,2) at a few
 * exponents, zeros, denormals, infinities, NaN), pose.h (morph targets, two skin slots and the
 * normal's renormalisation over random vertices, weights and joint matrices) and the whole traversal (closest hit, any hit and
 * the node/triangle counts) over rays on the three test scenes of kernel_scenes.h run in
 * tests/kernels_gl_check.comp and in C; every output word must be equal (NaN = NaN, payload
 * aside). Runs under OSMesa (llvmpipe) here; RT_GL_PLATFORM=egl selects EGL (the GPU machine). */
#include "core/kernels/traverse.h"
#include "core/kernels/pose.h"
#include "kernel_scenes.h"
#include "rt_gl.h"
#include "rt_test.h"

#include <stdio.h>

static rt_gl *g_gl;

static void run_check(const char *defines, const void *in, size_t in_size, void *out, size_t out_size, uint32_t n)
{
    rt_gl_program *prog = NULL;
    REQUIRE(rt_gl_program_create(g_gl, "tests/kernels_gl_check.comp", defines, &prog) == RT_OK, "%s", rt_last_error());
    rt_gl_buffer bin, bout;
    REQUIRE(rt_gl_buffer_create(g_gl, "check_in", in_size, in, &bin) == RT_OK, "%s", rt_last_error());
    REQUIRE(rt_gl_buffer_create(g_gl, "check_out", out_size, NULL, &bout) == RT_OK, "%s", rt_last_error());
    rt_gl_buffer_bind(g_gl, &bin, 4);
    rt_gl_buffer_bind(g_gl, &bout, 5);
    rt_gl_dispatch d;
    memset(&d, 0, sizeof d);
    d.width = n;
    d.height = 1;
    REQUIRE(rt_gl_dispatch_run(g_gl, prog, &d) == RT_OK, "dispatch: %s", rt_last_error());
    REQUIRE(rt_gl_buffer_download(g_gl, &bout, 0, out_size, out) == RT_OK, "%s", rt_last_error());
    rt_gl_buffer_destroy(g_gl, &bin);
    rt_gl_buffer_destroy(g_gl, &bout);
    rt_gl_program_release(prog);
}

static int same_word(uint a, uint b)
{
    return a == b || (rt_isnan(rt_as_float(a)) && rt_isnan(rt_as_float(b)));
}

static void check_numeric(void)
{
    enum { N = 1200000 };
    static uint in[2 * N], gpu[4 * N];
    static const float special[] = {0.0f, -0.0f, 0x1p-149f, -0x1p-140f, 0x1p-126f, -0x1p-126f, 0x1p126f,
                                    -0x1.fffffep125f, 0x1p127f, 3.4028235e38f, INFINITY, -INFINITY, NAN,
                                    1.0f, -1.0f, 2.0f, 0.5f, 3.0f, 0x1p-64f, 0x1p64f};
    const uint ns = sizeof special / sizeof *special;
    for (uint i = 0; i < N; i++) {
        float x, y;
        if (i < ns * ns) {
            x = special[i / ns];
            y = special[i % ns];
        } else if (i < (1u << 20)) { /* mantissas of [1,2) with a varying exponent and sign */
            x = ldexpf(rt_as_float(0x3F800000u | (i * 8u % 0x800000u)), (int)(i % 250u) - 125);
            y = rt_as_float(rnd_u32());
            if (i & 1u)
                x = -x;
        } else {
            x = rt_as_float(rnd_u32());
            y = rt_as_float(rnd_u32());
        }
        in[2 * i] = rt_as_uint(x);
        in[2 * i + 1] = rt_as_uint(y);
    }
    char defines[128];
    snprintf(defines, sizeof defines, "#define RT_CHECK_MODE 0\n#define RT_CHECK_N %uu\n", (unsigned)N);
    run_check(defines, in, sizeof in, gpu, sizeof gpu, N);
    long differ = 0;
    for (uint i = 0; i < N; i++) {
        float x = rt_as_float(in[2 * i]), y = rt_as_float(in[2 * i + 1]);
        uint c[4] = {rt_as_uint(rt_rcp(x)), rt_as_uint(rt_div(x, y)), rt_as_uint(rt_sqrt(x)), rt_as_uint(rt_rsqrt(x))};
        for (int k = 0; k < 4; k++) {
            if (!same_word(gpu[4 * i + k], c[k]) && differ++ < 10)
                fprintf(stderr, "numeric: %s(%a%s%a): GL 0x%08x, C 0x%08x\n",
                        (const char *[]){"rt_rcp", "rt_div", "rt_sqrt", "rt_rsqrt"}[k], x, k == 1 ? ", " : "",
                        k == 1 ? y : 0.0f, gpu[4 * i + k], c[k]);
        }
    }
    printf("numeric.h: %d inputs x 4 functions, %ld words differ between GL and C\n", N, differ);
    CHECK(differ == 0, "numeric.h: %ld results differ between GL and C", differ);
}

/* A float in [-s, s] of random bits' uniform value, or zero one time in 16 (zero weights and
 * joint entries are common in real skins). */
static float rnd_in(float s)
{
    uint r = rnd_u32();
    return (r & 15u) == 0u ? 0.0f : s * (2.0f * (float)(r >> 8) * 0x1p-24f - 1.0f);
}

static void check_pose(void)
{
    enum { N = 200000, W = 40 };
    static uint in[W * N], gpu[8 * N];
    for (uint i = 0; i < N; i++) {
        float f[W];
        for (int k = 0; k < W; k++)
            f[k] = rnd_in(k < 6 ? 4.0f : k < 8 || (k >= 14 && k < 16) ? 1.0f : 2.0f);
        if (i % 97u == 0u) /* a zero normal stays zero */
            f[3] = f[4] = f[5] = 0.0f;
        if (i % 3u == 0u) /* far from the origin: a large recentring origin (input 0) */
            f[0] += 1e5f;
        memcpy(in + W * i, f, sizeof f);
    }
    char defines[128];
    snprintf(defines, sizeof defines, "#define RT_CHECK_MODE 2\n#define RT_CHECK_N %uu\n", (unsigned)N);
    run_check(defines, in, sizeof in, gpu, sizeof gpu, N);
    long differ = 0;
    for (uint i = 0; i < N; i++) {
        float f[W];
        memcpy(f, in + W * i, sizeof f);
        vec3 p = make_vec3(f[0], f[1], f[2]), n = make_vec3(f[3], f[4], f[5]);
        p = rt_pose_morph(p, f[6], make_vec3(f[8], f[9], f[10]));
        p = rt_pose_morph(p, f[7], make_vec3(f[11], f[12], f[13]));
        vec3 sp = make_vec3(0.0f, 0.0f, 0.0f), sn = sp;
        for (int s = 0; s < 2; s++) {
            const float *j = f + 16 + 12 * s;
            vec4 r0 = make_vec4(j[0], j[1], j[2], j[3]), r1 = make_vec4(j[4], j[5], j[6], j[7]),
                 r2 = make_vec4(j[8], j[9], j[10], j[11]);
            sp = s ? rt_pose_skin_add(sp, f[15], r0, r1, r2, p, true) : rt_pose_skin(f[14], r0, r1, r2, p, true);
            sn = s ? rt_pose_skin_add(sn, f[15], r0, r1, r2, n, false) : rt_pose_skin(f[14], r0, r1, r2, n, false);
        }
        sp = rt_pose_recentre(sp, rt_pose_wsum(f[14], f[15]), make_vec3(f[0], f[8], f[13]));
        n = rt_pose_unit(sn);
        uint c[6] = {bits(sp.x), bits(sp.y), bits(sp.z), bits(n.x), bits(n.y), bits(n.z)};
        for (int k = 0; k < 6; k++)
            if (!same_word(gpu[8 * i + k], c[k]) && differ++ < 10)
                fprintf(stderr, "pose: vertex %u word %d: GL 0x%08x, C 0x%08x\n", i, k, gpu[8 * i + k], c[k]);
    }
    printf("pose.h: %d vertices, %ld words differ between GL and C\n", N, differ);
    CHECK(differ == 0, "pose.h: %ld results differ between GL and C", differ);
}

static void check_traversal(const char *name, const scene *s, uint32_t nrays)
{
    RtKernelData kd = kernel_data(s);
    world_triangles(s);
    vec3 lo = make_vec3(INFINITY, INFINITY, INFINITY), hi = v3_neg(lo);
    for (uint i = 0; i < g_num_world; i++) {
        lo = v3_min(lo, v3_min(g_world[i].v0, v3_min(g_world[i].v1, g_world[i].v2)));
        hi = v3_max(hi, v3_max(g_world[i].v0, v3_max(g_world[i].v1, g_world[i].v2)));
    }
    uint *in = malloc(32u * nrays), *gpu = malloc(32u * nrays);
    REQUIRE(in && gpu, "out of memory");
    for (uint32_t k = 0; k < nrays; k++) {
        RtRay r = random_ray((int)k, lo, hi);
        const float f[8] = {r.org.x, r.org.y, r.org.z, r.dir.x, r.dir.y, r.dir.z, r.tmin, r.tmax};
        memcpy(in + 8 * k, f, sizeof f);
    }
    rt_gl_buffer b[4];
    REQUIRE(rt_gl_buffer_create(g_gl, "nodes", s->num_nodes * sizeof(RtNode), s->nodes, &b[0]) == RT_OK, "%s", rt_last_error());
    REQUIRE(rt_gl_buffer_create(g_gl, "tris", s->num_tris * sizeof(RtTri), s->tris, &b[1]) == RT_OK, "%s", rt_last_error());
    REQUIRE(rt_gl_buffer_create(g_gl, "instances", s->num_inst * sizeof(RtInstance), s->inst, &b[2]) == RT_OK, "%s",
            rt_last_error());
    REQUIRE(rt_gl_buffer_create(g_gl, "header", sizeof s->header, &s->header, &b[3]) == RT_OK, "%s", rt_last_error());
    for (uint k = 0; k < 4; k++)
        rt_gl_buffer_bind(g_gl, &b[k], k);
    char defines[128];
    snprintf(defines, sizeof defines, "#define RT_CHECK_MODE 1\n#define RT_CHECK_N %uu\n", (unsigned)nrays);
    run_check(defines, in, 32u * nrays, gpu, 32u * nrays, nrays);
    long differ = 0, hits = 0;
    for (uint32_t k = 0; k < nrays; k++) {
        float f[8];
        memcpy(f, in + 8 * k, sizeof f);
        RtRay ray = rt_make_ray(make_vec3(f[0], f[1], f[2]), make_vec3(f[3], f[4], f[5]), f[6], f[7]);
        RtTraceStats st = {0, 0, 0, 0}, sa = {0, 0, 0, 0};
        RtHit h = rt_trace_closest(&kd, ray, &st);
        int any = rt_trace_any(&kd, ray, &sa);
        uint c[8] = {bits(h.t), bits(h.u), bits(h.v), h.prim, h.inst, any ? 1u : 0u, st.nodes, st.tris + (sa.tris << 16)};
        hits += h.prim != RT_INVALID_ID;
        for (int w = 0; w < 8; w++)
            if (gpu[8 * k + w] != c[w]) {
                if (differ++ < 10)
                    fprintf(stderr, "%s: ray %u word %d: GL 0x%08x, C 0x%08x (ray %a %a %a  %a %a %a  [%a, %a])\n",
                            name, k, w, gpu[8 * k + w], c[w], f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7]);
                break;
            }
    }
    printf("%s: %u rays (%ld hits), %ld differ between GL and C (hit, any hit, nodes and triangles visited)\n", name,
           nrays, hits, differ);
    CHECK(differ == 0, "%s: %ld rays differ between GL and C", name, differ);
    CHECK(hits > (long)nrays / 5, "%s: only %ld hits", name, hits);
    for (uint k = 0; k < 4; k++)
        rt_gl_buffer_destroy(g_gl, &b[k]);
    free(in);
    free(gpu);
}

int main(void)
{
    rt_gl_desc desc;
    rt_gl_desc_init(&desc);
    desc.source_root = RT_SOURCE_DIR; /* tests/kernels_gl_check.comp is not built in */
    REQUIRE(rt_gl_create(&desc, &g_gl) == RT_OK, "no GL context: %s", rt_last_error());
    const rt_gl_info *info = rt_gl_get_info(g_gl);
    printf("GL: %s, %s\n", info->renderer, info->version);
    check_numeric();
    check_pose();
    build_scenes();
    check_traversal("single level", &g_s1, 20000);
    check_traversal("two level", &g_s2, 20000);
    check_traversal("flat", &g_s3, 20000);
    rt_gl_release(g_gl);
    return rt_test_finish("test_kernels_gl");
}
