/* gl_kernel_check.c - the shared kernels on GL and in C, bit for bit (rt_gl_kernel_check.h). */
#include "rt_gl_kernel_check.h"
#include "rt_gl_render.h"
#include "core/rt_frame.h"
#include "core/kernels/numeric.h"
#include "core/kernels/intersect.h"
#include "core/kernels/xform.h"
#include "core/kernels/rng.h"
#include "core/kernels/sampling.h"
#include "core/kernels/texture.h"
#include "core/kernels/gbuffer.h"
#include "core/kernels/indirect.h"
#include "core/kernels/upsample.h"
#include "core/kernels/compose.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

const char *const rt_kcheck_names[] = {"numeric",  "intersect", "slab",     "xform",    "traverse", "rng",
                                       "sampling", "texture",   "gbuffer",  "indirect", "upsample",
                                       "compose",  "frame",     NULL};

#define KC_BINDING 20u /* inputs, then outputs from word RT_KC_OUT (shaders/kernel_check_*.comp) */

typedef struct kc {
    rt_gl *gl;
    FILE *log;
    long differ;
    uint64_t rng;
    rt_gl_renderer *renderer; /* made on first use by the pass checks */
    rt_gl_renderer *tiled;    /* the frame check's: small tiles, so a pass takes several dispatches */
} kc;

/* ------------------------------------------------------------------------ inputs */
static uint64_t rnd_u64(kc *k)
{
    uint64_t z = (k->rng += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
static uint32_t rnd_u32(kc *k) { return (uint32_t)(rnd_u64(k) >> 32); }
static double rnd01(kc *k) { return (double)(rnd_u64(k) >> 11) * 0x1p-53; }
static float rndf(kc *k, double lo, double hi) { return (float)(lo + (hi - lo) * rnd01(k)); }
/* [0, 1) on the 24-bit grid, like rt_rng_float */
static float rnd_unit(kc *k) { return (float)(rnd_u32(k) >> 8) * 0x1p-24f; }
static vec3 rnd_v3(kc *k, double lo, double hi) { return make_vec3(rndf(k, lo, hi), rndf(k, lo, hi), rndf(k, lo, hi)); }
static vec3 rnd_unit_v3(kc *k)
{
    for (;;) {
        vec3 d = rnd_v3(k, -1, 1);
        double l = (double)d.x * d.x + (double)d.y * d.y + (double)d.z * d.z;
        if (l > 1e-4 && l <= 1) {
            double s = 1.0 / sqrt(l);
            return make_vec3((float)(d.x * s), (float)(d.y * s), (float)(d.z * s));
        }
    }
}
static uint32_t fbits(float f) { return rt_as_uint(f); }
static void put3(uint32_t *w, vec3 v)
{
    w[0] = fbits(v.x);
    w[1] = fbits(v.y);
    w[2] = fbits(v.z);
}
static vec3 get3(const uint32_t *w) { return make_vec3(rt_as_float(w[0]), rt_as_float(w[1]), rt_as_float(w[2])); }

/* ------------------------------------------------------------------- GL and compare */
/* Runs entry (with RT_KC_N, RT_KC_FN and RT_KC_OUT defined) over n items. */
static rt_status run_words(kc *k, const char *entry, int fn, const uint32_t *in, size_t in_words, uint32_t *out,
                           size_t out_words, uint32_t n)
{
    char defines[128];
    snprintf(defines, sizeof defines, "#define RT_KC_N %uu\n#define RT_KC_FN %d\n#define RT_KC_OUT %zuu\n", n, fn,
             in_words);
    rt_gl_program *prog = NULL;
    rt_gl_buffer buf = {0, 0, "check data"};
    rt_status st = rt_gl_program_create(k->gl, entry, defines, &prog);
    if (st == RT_OK)
        st = rt_gl_layout_check(prog, rt_gl_layout_kernels, rt_gl_layout_kernels_count, NULL);
    if (st == RT_OK)
        st = rt_gl_buffer_create(k->gl, "check data", (in_words + out_words) * 4u, NULL, &buf);
    if (st == RT_OK)
        st = rt_gl_buffer_upload(k->gl, &buf, 0, in_words * 4u, in);
    if (st == RT_OK) {
        rt_gl_buffer_bind(k->gl, &buf, KC_BINDING);
        rt_gl_dispatch d;
        memset(&d, 0, sizeof d);
        d.width = n;
        d.height = 1;
        d.tile_width = 1u << 18;
        st = rt_gl_guard_clear(k->gl);
        if (st == RT_OK)
            st = rt_gl_dispatch_run(k->gl, prog, &d);
        int cut = 0;
        if (st == RT_OK)
            st = rt_gl_guard_read(k->gl, &cut);
        if (st == RT_OK && cut)
            st = rt_fail(RT_ERR_RUNTIME, "kernel-check: %s: the driver cut shader loops short (loop_guard.h)", entry);
    }
    if (st == RT_OK)
        st = rt_gl_buffer_download(k->gl, &buf, in_words * 4u, out_words * 4u, out);
    rt_gl_buffer_destroy(k->gl, &buf);
    rt_gl_program_release(prog);
    return st;
}

static int same_word(uint32_t a, uint32_t b)
{
    return a == b || (rt_isnan(rt_as_float(a)) && rt_isnan(rt_as_float(b)));
}

/* Compares n elements of out_stride words; skip (may be NULL) excludes elements from the
 * comparison. Prints the first difference with the element's input words (as hex and as
 * floats) and one summary line; returns the number of differing elements. */
static long compare(kc *k, const char *what, const char *where, size_t n, const uint32_t *in, size_t in_stride,
                    const uint32_t *gl, const uint32_t *c, size_t out_stride, const unsigned char *skip)
{
    long differ = 0, compared = 0;
    for (size_t i = 0; i < n; ++i) {
        if (skip && skip[i])
            continue;
        ++compared;
        for (size_t w = 0; w < out_stride; ++w) {
            if (same_word(gl[i * out_stride + w], c[i * out_stride + w]))
                continue;
            if (differ++ == 0) {
                fprintf(k->log, "kernel-check: %s: first difference at %s %zu, word %zu: GL 0x%08x (%a), C 0x%08x (%a)\n",
                        what, where, i, w, gl[i * out_stride + w], (double)rt_as_float(gl[i * out_stride + w]),
                        c[i * out_stride + w], (double)rt_as_float(c[i * out_stride + w]));
                if (in_stride) {
                    fprintf(k->log, "kernel-check: %s: inputs:", what);
                    for (size_t q = 0; q < in_stride; ++q)
                        fprintf(k->log, " 0x%08x (%a)", in[i * in_stride + q], (double)rt_as_float(in[i * in_stride + q]));
                    fprintf(k->log, "\n");
                }
            }
            break;
        }
    }
    fprintf(k->log, "kernel-check: %-34s %8ld compared, %ld differ\n", what, compared, differ);
    k->differ += differ;
    return differ;
}

/* ----------------------------------------------------------------------- numeric.h */
static rt_status check_numeric(kc *k)
{
    const uint32_t n = 1u << 20;
    static const float special[] = {0.0f, -0.0f, 0x1p-149f, -0x1p-140f, 0x1p-126f, -0x1p-126f, 0x1p126f,
                                    -0x1.fffffep125f, 0x1p127f, 3.4028235e38f, INFINITY, -INFINITY, NAN,
                                    1.0f, -1.0f, 2.0f, 0.5f, 3.0f, 0x1p-64f, 0x1p64f};
    const uint32_t ns = sizeof special / sizeof *special;
    uint32_t *in = malloc((size_t)n * 2 * 4), *gl = malloc((size_t)n * 4), *c = malloc((size_t)n * 4);
    unsigned char *skip = calloc(n, 1);
    rt_status st = in && gl && c && skip ? RT_OK : rt_fail(RT_ERR_RUNTIME, "kernel-check: out of memory");
    for (uint32_t i = 0; i < n && st == RT_OK; ++i) {
        float x, y;
        if (i < ns * ns) {
            x = special[i / ns];
            y = special[i % ns];
        } else if (i < n / 2u) { /* mantissas of [1,2) at varying exponents and signs */
            x = ldexpf(rt_as_float(0x3F800000u | (i * 8u % 0x800000u)), (int)(i % 250u) - 125);
            y = rt_as_float(rnd_u32(k));
            if (i & 1u)
                x = -x;
        } else {
            x = rt_as_float(rnd_u32(k));
            y = rt_as_float(rnd_u32(k));
        }
        in[2 * i] = fbits(x);
        in[2 * i + 1] = fbits(y);
    }
    static const char *const fns[4] = {"numeric rt_rcp", "numeric rt_div", "numeric rt_sqrt", "numeric rt_rsqrt"};
    for (int f = 0; f < 4 && st == RT_OK; ++f) {
        st = run_words(k, "shaders/kernel_check_numeric.comp", f, in, (size_t)n * 2, gl, n, n);
        for (uint32_t i = 0; i < n && st == RT_OK; ++i) {
            float x = rt_as_float(in[2 * i]), y = rt_as_float(in[2 * i + 1]);
            float r = f == 0 ? rt_rcp(x) : f == 1 ? rt_div(x, y) : f == 2 ? rt_sqrt(x) : rt_rsqrt(x);
            c[i] = fbits(r);
            skip[i] = f == 1 && ((rt_is_tiny(x) && x != 0.0f) || (rt_is_tiny(r) && r != 0.0f));
        }
        if (st == RT_OK)
            compare(k, fns[f], "input", n, in, 2, gl, c, 1, f == 1 ? skip : NULL);
    }
    free(in);
    free(gl);
    free(c);
    free(skip);
    return st;
}

/* -------------------------------------------------------------------- intersect.h */
/* fn 0: triangles, rays aimed at points around them (barycentrics a little outside [0, 1]
 * and exactly on edges and vertices); fn 1: boxes, rays aimed around them. */
static rt_status check_intersect(kc *k, int fn)
{
    const uint32_t n = 1u << 17;
    uint32_t *in = malloc((size_t)n * 17 * 4), *gl = malloc((size_t)n * 16), *c = malloc((size_t)n * 16);
    rt_status st = in && gl && c ? RT_OK : rt_fail(RT_ERR_RUNTIME, "kernel-check: out of memory");
    for (uint32_t i = 0; i < n && st == RT_OK; ++i) {
        uint32_t *w = in + (size_t)i * 17;
        vec3 a = rnd_v3(k, -4, 4), b = rnd_v3(k, -4, 4), cc = rnd_v3(k, -4, 4);
        vec3 target;
        if (fn == 1) {
            vec3 lo = v3_min(a, b), hi = v3_max(a, b);
            if (i % 7u == 0)
                hi.x = lo.x; /* flat boxes */
            a = lo;
            b = hi;
            target = v3_add(lo, v3_mul(v3_sub(hi, lo), rnd_v3(k, -0.2, 1.2)));
        } else {
            float u = i % 5u == 0 ? 0.0f : rndf(k, -0.1, 1.1), v = i % 11u == 0 ? 0.0f : rndf(k, -0.1, 1.1);
            if (i % 13u == 0)
                v = 1.0f - u; /* the third edge */
            double wa = 1.0 - u - v;
            target = make_vec3((float)(wa * a.x + u * b.x + v * cc.x), (float)(wa * a.y + u * b.y + v * cc.y),
                               (float)(wa * a.z + u * b.z + v * cc.z));
        }
        vec3 org = i % 3u == 0 ? rnd_v3(k, -20, 20) : v3_add(target, v3_scale(rnd_unit_v3(k), rndf(k, 0.5, 30)));
        vec3 dir = v3_sub(target, org);
        if (i % 17u == 0)
            dir = rnd_unit_v3(k);
        if (i % 19u == 0)
            dir.y = 0.0f; /* axis-parallel components: the slab's infinities */
        float tmin = i % 4u == 0 ? rndf(k, 0, 0.5) : 0.0f;
        float tmax = i % 5u == 1 ? rndf(k, 0.5, 1.5) : INFINITY;
        put3(w, org);
        put3(w + 3, dir);
        w[6] = fbits(tmin);
        w[7] = fbits(tmax);
        put3(w + 8, a);
        put3(w + 11, b);
        put3(w + 14, cc);
        if (dir.x == 0.0f && dir.y == 0.0f && dir.z == 0.0f)
            w[3] = fbits(1.0f);
    }
    if (st == RT_OK)
        st = run_words(k, "shaders/kernel_check_intersect.comp", fn, in, (size_t)n * 17, gl, (size_t)n * 4, n);
    for (uint32_t i = 0; i < n && st == RT_OK; ++i) {
        const uint32_t *w = in + (size_t)i * 17;
        RtRayPre pre = rt_ray_prepare(get3(w), get3(w + 3));
        uint32_t *o = c + (size_t)i * 4;
        if (fn == 0) {
            vec3 tuv = make_vec3(0.0f, 0.0f, 0.0f);
            bool hit = rt_intersect_tri(pre, get3(w + 8), get3(w + 11), get3(w + 14), rt_as_float(w[6]),
                                        rt_as_float(w[7]), &tuv);
            o[0] = hit ? 1u : 0u;
            put3(o + 1, tuv);
        } else {
            o[0] = rt_slab(pre, get3(w + 8), get3(w + 11), rt_as_float(w[6]), rt_as_float(w[7])) ? 1u : 0u;
            o[1] = o[2] = o[3] = 0u;
        }
    }
    if (st == RT_OK)
        compare(k, fn == 0 ? "intersect rt_intersect_tri" : "slab rt_slab", "ray", n, in, 17, gl, c, 4, NULL);
    free(in);
    free(gl);
    free(c);
    return st;
}

/* ------------------------------------------------------------------------ xform.h */
/* Instances as accel.c packs them (rotation, non-uniform scale, translations from 1 to 1e7 that
 * float cannot represent), points near and far from their origin, directions and normals, and the
 * double-precision t of a grazing hit (ray: the point, the normal as direction; t = -1 where the
 * hit is not grazing). */
static rt_status check_xform(kc *k)
{
    enum { XW = 49, XO = 13 }; /* words in and out per instance (kernel_check_xform.comp) */
    const uint32_t n = 1u << 16;
    uint32_t *in = malloc((size_t)n * XW * 4), *gl = malloc((size_t)n * XO * 4), *c = malloc((size_t)n * XO * 4);
    rt_status st = in && gl && c ? RT_OK : rt_fail(RT_ERR_RUNTIME, "kernel-check: out of memory");
    for (uint32_t i = 0; i < n && st == RT_OK; ++i) {
        double o2w[12], w2o[12], a = rnd01(k) * 6.283185307179586, ca = cos(a), sa = sin(a);
        double s[3] = {rnd01(k) * 3 + 0.1, rnd01(k) * 3 + 0.1, rnd01(k) * 3 + 0.1};
        double r[9] = {ca, -sa, 0, sa, ca, 0, 0, 0, 1}; /* about z, then the scale */
        double mag = pow(10.0, (double)(i % 8u));
        for (int row = 0; row < 3; ++row) {
            for (int col = 0; col < 3; ++col) {
                o2w[4 * row + col] = r[3 * row + col] * s[col];
                w2o[4 * row + col] = r[3 * col + row] / s[row];
            }
            o2w[4 * row + 3] = mag * (2 * rnd01(k) - 1) + 0.37;
        }
        for (int row = 0; row < 3; ++row)
            w2o[4 * row + 3] = -(w2o[4 * row] * o2w[3] + w2o[4 * row + 1] * o2w[7] + w2o[4 * row + 2] * o2w[11]);
        RtInstance inst;
        memset(&inst, 0, sizeof inst);
        rt_instance_pack_transform(&inst, o2w, w2o);
        inst.flags = i % 16u == 0 ? RT_INST_IDENTITY : 0u;
        vec3 p = i % 3u == 0 ? rnd_v3(k, -mag, mag)
                             : make_vec3((float)(o2w[3] + rndf(k, -10, 10)), (float)(o2w[7] + rndf(k, -10, 10)),
                                         (float)(o2w[11] + rndf(k, -10, 10)));
        uint32_t *w = in + (size_t)i * XW;
        memcpy(w, inst.inv_linear, 9 * 4);
        memcpy(w + 9, inst.t_lo, 3 * 4);
        memcpy(w + 12, inst.object_to_world, 12 * 4);
        w[24] = inst.flags;
        put3(w + 25, p);
        put3(w + 28, rnd_unit_v3(k));
        memcpy(w + 31, inst.inv_linear_lo, 9 * 4);
        /* a triangle near the ray in object space, every other one nearly parallel to it
         * (grazing: the double-precision t) */
        vec3 po = rt_inst_to_object(inst, p, true), dn = rt_inst_to_object(inst, rnd_unit_v3(k), false);
        vec3 dd = rt_inst_to_object(inst, get3(w + 28), false);
        for (int v = 0; v < 3; ++v) {
            float s1 = rndf(k, 0.5, 4.0), s2 = i % 2u ? rndf(k, -0.01, 0.01) : rndf(k, -2, 2);
            put3(w + 40 + 3 * v, make_vec3(po.x + s1 * dd.x + s2 * dn.x + rndf(k, -1, 1) * (v == 1),
                                           po.y + s1 * dd.y + s2 * dn.y, po.z + s1 * dd.z + s2 * dn.z));
        }
    }
    if (st == RT_OK)
        st = run_words(k, "shaders/kernel_check_xform.comp", 0, in, (size_t)n * XW, gl, (size_t)n * XO, n);
    for (uint32_t i = 0; i < n && st == RT_OK; ++i) {
        const uint32_t *w = in + (size_t)i * XW;
        RtInstance inst;
        memset(&inst, 0, sizeof inst);
        memcpy(inst.inv_linear, w, 9 * 4);
        memcpy(inst.t_lo, w + 9, 3 * 4);
        memcpy(inst.object_to_world, w + 12, 12 * 4);
        inst.flags = w[24];
        memcpy(inst.inv_linear_lo, w + 31, 9 * 4);
        vec3 p = get3(w + 25), nv = get3(w + 28);
        uint32_t *o = c + (size_t)i * XO;
        put3(o, rt_inst_to_object(inst, p, true));
        put3(o + 3, rt_inst_to_object(inst, nv, false));
        put3(o + 6, rt_inst_point_to_world(inst, p));
        put3(o + 9, rt_inst_normal_to_world(inst, nv));
        o[12] = rt_as_uint(rt_inst_refine_t(inst, p, nv, get3(w + 40), get3(w + 43), get3(w + 46), -1.0f, 0.0f,
                                            INFINITY));
    }
    if (st == RT_OK)
        compare(k, "xform rt_inst_*", "instance", n, in, XW, gl, c, XO, NULL);
    free(in);
    free(gl);
    free(c);
    return st;
}

/* --------------------------------------------------------------------- traverse.h */
static rt_status check_traverse(kc *k, const rt_kcheck_scene *s)
{
    const uint32_t n = 20000;
    double lo[3], hi[3];
    rt_scene_bounds(s->scene, lo, hi);
    RtRay *rays = malloc(n * sizeof *rays);
    RtHit *hits = malloc(n * sizeof *hits);
    uint32_t *nodes = malloc(n * 4), *in = malloc((size_t)n * 8 * 4);
    uint32_t *gl = malloc((size_t)n * 6 * 4), *c = malloc((size_t)n * 6 * 4);
    rt_status st = rays && hits && nodes && in && gl && c ? RT_OK : rt_fail(RT_ERR_RUNTIME, "kernel-check: out of memory");
    for (uint32_t i = 0; i < n && st == RT_OK; ++i) {
        double ext = 0.0;
        for (int a = 0; a < 3; ++a)
            ext = fmax(ext, hi[a] - lo[a]);
        vec3 target, org;
        float t[3], o[3];
        for (int a = 0; a < 3; ++a) {
            t[a] = (float)(lo[a] + (hi[a] - lo[a]) * rnd01(k));
            o[a] = (float)(lo[a] - 0.5 * ext + (hi[a] - lo[a] + ext) * rnd01(k));
        }
        target = make_vec3(t[0], t[1], t[2]);
        org = make_vec3(o[0], o[1], o[2]);
        vec3 dir = v3_sub(target, org);
        if (dir.x == 0.0f && dir.y == 0.0f && dir.z == 0.0f)
            dir.x = 1.0f;
        rays[i] = rt_make_ray(org, dir, 0.0f, i % 4u == 0 ? rndf(k, 0.2, 1.0) : INFINITY);
        float f[8] = {org.x, org.y, org.z, dir.x, dir.y, dir.z, rays[i].tmin, rays[i].tmax};
        memcpy(in + (size_t)i * 8, f, sizeof f);
    }
    RtKernelData kd = rt_accel_kernel_data(s->accel);
    for (int any = 0; any < 2 && st == RT_OK; ++any) {
        st = rt_gl_trace_rays(k->gl, s->accel, rays, n, any, hits, nodes, NULL);
        for (uint32_t i = 0; i < n && st == RT_OK; ++i) {
            uint32_t *g = gl + (size_t)i * 6, *e = c + (size_t)i * 6;
            RtTraceStats ts = {0, 0, 0, 0};
            if (any) {
                int occ = rt_trace_any(&kd, rays[i], &ts);
                e[0] = occ ? 1u : 0u;
                e[1] = e[2] = e[3] = e[4] = 0u;
                g[0] = hits[i].t == 0.0f ? 1u : 0u;
                g[1] = g[2] = g[3] = g[4] = 0u;
            } else {
                RtHit h = rt_trace_closest(&kd, rays[i], &ts);
                const uint32_t ew[5] = {fbits(h.t), fbits(h.u), fbits(h.v), h.prim, h.inst};
                const uint32_t gw[5] = {fbits(hits[i].t), fbits(hits[i].u), fbits(hits[i].v), hits[i].prim,
                                        hits[i].inst};
                memcpy(e, ew, sizeof ew);
                memcpy(g, gw, sizeof gw);
            }
            e[5] = ts.nodes;
            g[5] = nodes[i];
        }
        char what[96];
        snprintf(what, sizeof what, "traverse %s (%s)", any ? "any" : "closest", s->name);
        if (st == RT_OK)
            compare(k, what, "ray", n, in, 8, gl, c, 6, NULL);
    }
    free(rays);
    free(hits);
    free(nodes);
    free(in);
    free(gl);
    free(c);
    return st;
}

/* -------------------------------------------------------------------------- rng.h */
static rt_status check_rng(kc *k)
{
    const uint32_t n = 1u << 18;
    uint32_t *in = malloc((size_t)n * 5 * 4), *gl = malloc((size_t)n * 8), *c = malloc((size_t)n * 8);
    rt_status st = in && gl && c ? RT_OK : rt_fail(RT_ERR_RUNTIME, "kernel-check: out of memory");
    for (uint32_t i = 0; i < n && st == RT_OK; ++i) {
        uint32_t *w = in + (size_t)i * 5;
        if (i < n / 2u) { /* the values a frame uses: small pixel, sample, bounce, dim */
            w[0] = i;
            w[1] = i % 7u;
            w[2] = i % 5u;
            w[3] = i % 3u;
            w[4] = i % 4u;
        } else {
            for (int q = 0; q < 5; ++q)
                w[q] = rnd_u32(k);
        }
    }
    if (st == RT_OK)
        st = run_words(k, "shaders/kernel_check_rng.comp", 0, in, (size_t)n * 5, gl, (size_t)n * 2, n);
    for (uint32_t i = 0; i < n && st == RT_OK; ++i) {
        const uint32_t *w = in + (size_t)i * 5;
        c[2 * i] = rt_rng_uint(w[0], w[1], w[2], w[3], w[4]);
        c[2 * i + 1] = fbits(rt_rng_float(w[0], w[1], w[2], w[3], w[4]));
    }
    if (st == RT_OK)
        compare(k, "rng rt_rng_uint, rt_rng_float", "input", n, in, 5, gl, c, 2, NULL);
    free(in);
    free(gl);
    free(c);
    return st;
}

/* --------------------------------------------------------------------- sampling.h */
static rt_status check_sampling(kc *k)
{
    const uint32_t n = 1u << 17;
    uint32_t *in = malloc((size_t)n * 6 * 4), *gl = malloc((size_t)n * 9 * 4), *c = malloc((size_t)n * 9 * 4);
    rt_status st = in && gl && c ? RT_OK : rt_fail(RT_ERR_RUNTIME, "kernel-check: out of memory");
    static const char *const fns[3] = {"sampling rt_sample_cosine", "sampling rt_sample_ggx_vndf",
                                       "sampling rt_onb_from_normal"};
    for (int f = 0; f < 3 && st == RT_OK; ++f) {
        for (uint32_t i = 0; i < n; ++i) {
            uint32_t *w = in + (size_t)i * 6;
            vec3 v = rnd_unit_v3(k);
            if (f == 1)
                v.z = rt_absf(v.z) > 1e-3f ? rt_absf(v.z) : 1e-3f; /* the upper hemisphere */
            if (f == 2 && i < 6u) /* the poles and the equator */
                v = make_vec3(i == 2 ? 1.0f : 0.0f, 0.0f, i == 0 ? 1.0f : i == 1 ? -1.0f : 0.0f);
            put3(w, v);
            w[3] = fbits(i % 9u == 0 ? 1.0f : rndf(k, 1e-3, 1.0));
            w[4] = fbits(i % 23u == 0 ? 0.0f : rnd_unit(k));
            w[5] = fbits(i % 29u == 0 ? 0.0f : rnd_unit(k));
        }
        st = run_words(k, "shaders/kernel_check_sampling.comp", f, in, (size_t)n * 6, gl, (size_t)n * 9, n);
        for (uint32_t i = 0; i < n && st == RT_OK; ++i) {
            const uint32_t *w = in + (size_t)i * 6;
            uint32_t *o = c + (size_t)i * 9;
            memset(o, 0, 9 * 4);
            if (f == 2) {
                RtOnb b = rt_onb_from_normal(get3(w));
                put3(o, b.t);
                put3(o + 3, b.b);
                put3(o + 6, b.n);
            } else {
                put3(o, f == 0 ? rt_sample_cosine(rt_as_float(w[4]), rt_as_float(w[5]))
                               : rt_sample_ggx_vndf(get3(w), rt_as_float(w[3]), rt_as_float(w[4]), rt_as_float(w[5])));
            }
        }
        if (st == RT_OK)
            compare(k, fns[f], "input", n, in, 6, gl, c, 9, NULL);
    }
    free(in);
    free(gl);
    free(c);
    return st;
}

/* ---------------------------------------------------------------------- texture.h */
static rt_status check_texture(kc *k)
{
    enum { NT = 8 };
    static const uint32_t size[NT][2] = {{1, 1}, {3, 5}, {16, 16}, {7, 2}, {64, 32}, {5, 5}, {2, 9}, {33, 17}};
    RtTexture tex[NT];
    uint32_t total = 0;
    for (int t = 0; t < NT; ++t) {
        tex[t].offset = total;
        tex[t].width = size[t][0];
        tex[t].height = size[t][1];
        tex[t].flags = ((t & 1) ? RT_TEX_SRGB : 0u) | ((t & 2) ? RT_TEX_NEAREST : 0u) |
                       ((uint32_t)(t % 3) << RT_TEX_WRAP_S_SHIFT) | ((uint32_t)((t / 3) % 3) << RT_TEX_WRAP_T_SHIFT);
        total += size[t][0] * size[t][1];
    }
    const uint32_t n = 1u << 17;
    uint32_t *texels = malloc((size_t)total * 4), *in = malloc((size_t)n * 3 * 4);
    uint32_t *gl = malloc((size_t)n * 16), *c = malloc((size_t)n * 16);
    rt_status st = texels && in && gl && c ? RT_OK : rt_fail(RT_ERR_RUNTIME, "kernel-check: out of memory");
    for (uint32_t i = 0; i < total && st == RT_OK; ++i)
        texels[i] = rnd_u32(k);
    for (uint32_t i = 0; i < n && st == RT_OK; ++i) {
        uint32_t t = i % NT;
        float u = rndf(k, -2, 3), v = rndf(k, -2, 3);
        if (i % 5u == 0) /* texel centres and edges */
            u = (float)(rnd_u32(k) % (4 * size[t][0])) * 0.5f / (float)size[t][0];
        if (i % 7u == 0)
            v = (float)(rnd_u32(k) % (4 * size[t][1])) * 0.5f / (float)size[t][1];
        in[3 * i] = t;
        in[3 * i + 1] = fbits(u);
        in[3 * i + 2] = fbits(v);
    }
    rt_gl_buffer bt = {0, 0, "textures"}, bx = {0, 0, "texels"};
    if (st == RT_OK)
        st = rt_gl_buffer_create(k->gl, "textures", sizeof tex, tex, &bt);
    if (st == RT_OK)
        st = rt_gl_buffer_create(k->gl, "texels", (uint64_t)total * 4, texels, &bx);
    if (st == RT_OK) {
        rt_gl_buffer_bind(k->gl, &bt, 6);
        rt_gl_buffer_bind(k->gl, &bx, 7);
        st = run_words(k, "shaders/kernel_check_texture.comp", 0, in, (size_t)n * 3, gl, (size_t)n * 4, n);
    }
    RtRenderData rd;
    memset(&rd, 0, sizeof rd);
    rd.textures = tex;
    rd.texels = texels;
    RtKernelData kd;
    memset(&kd, 0, sizeof kd);
    kd.render = &rd;
    for (uint32_t i = 0; i < n && st == RT_OK; ++i) {
        vec4 r = rt_tex_sample(&kd, (int)in[3 * i], make_vec2(rt_as_float(in[3 * i + 1]), rt_as_float(in[3 * i + 2])));
        const uint32_t w[4] = {fbits(r.x), fbits(r.y), fbits(r.z), fbits(r.w)};
        memcpy(c + (size_t)i * 4, w, sizeof w);
    }
    if (st == RT_OK)
        compare(k, "texture rt_tex_sample", "lookup", n, in, 3, gl, c, 4, NULL);
    rt_gl_buffer_destroy(k->gl, &bt);
    rt_gl_buffer_destroy(k->gl, &bx);
    free(texels);
    free(in);
    free(gl);
    free(c);
    return st;
}

/* ---------------------------------------------------------------- the render passes */
/* The C passes, serially (backend_cpu does the same on threads). */
static void cpu_passes(const RtKernelData *kd0, const RtFrame *f, rt_cpu_images *img)
{
    RtRenderData rd = *kd0->render;
    rd.gbuf = img->gbuf;
    rd.lowres = img->lowres;
    rd.rows = img->rows;
    rd.upsampled = img->upsampled;
    RtKernelData kd = *kd0;
    kd.render = &rd;
    for (uint32_t y = 0; y < f->height; ++y)
        for (uint32_t x = 0; x < f->width; ++x)
            img->gbuf[(size_t)y * f->width + x] = rt_gbuffer_pixel(&kd, *f, x, y);
    for (uint32_t y = 0; y < f->lo_height; ++y)
        for (uint32_t x = 0; x < f->lo_width; ++x)
            img->lowres[(size_t)y * f->lo_width + x] = rt_indirect_pixel(&kd, *f, x, y);
    if (f->scale == 2u) {
        for (uint32_t y = 0; y < f->lo_height; ++y)
            for (uint32_t x = 0; x < f->width; ++x)
                img->rows[(size_t)y * f->width + x] = rt_upsample_rows_pixel(&kd, *f, x, y);
        for (uint32_t y = 0; y < f->height; ++y)
            for (uint32_t x = 0; x < f->width; ++x)
                img->upsampled[(size_t)y * f->width + x] = rt_upsample_cols_pixel(&kd, *f, x, y);
    }
    for (uint32_t y = 0; y < f->height; ++y)
        for (uint32_t x = 0; x < f->width; ++x)
            img->color[(size_t)y * f->width + x] = rt_compose_pixel(&kd, *f, x, y);
}

/* The C side's pass images of frame f (at scale 1 the upsampled image is the low-res one). */
static rt_status alloc_images(const RtFrame *f, rt_cpu_images *c)
{
    const size_t full = (size_t)f->width * f->height, lo = (size_t)f->lo_width * f->lo_height;
    c->gbuf = malloc(full * sizeof *c->gbuf);
    c->lowres = malloc(lo * sizeof *c->lowres);
    c->rows = f->scale == 2u ? malloc((size_t)f->width * f->lo_height * sizeof *c->rows) : NULL;
    c->upsampled = f->scale == 2u ? malloc(full * sizeof *c->upsampled) : c->lowres;
    c->color = malloc(full * sizeof *c->color);
    if (!c->gbuf || !c->lowres || !c->upsampled || !c->color || (f->scale == 2u && !c->rows))
        return rt_fail(RT_ERR_RUNTIME, "kernel-check: out of memory");
    return RT_OK;
}

/* pass: 0 gbuffer, 1 indirect, 2 upsample (rows and cols, all three modes), 3 compose */
static rt_status check_pass(kc *k, const rt_kcheck_scene *s, int pass)
{
    static const char *const modes[3] = {"nearest", "bilinear", "joint-bilateral"};
    rt_status st = RT_OK;
    if (!k->renderer)
        st = rt_gl_renderer_create(k->gl, 0, &k->renderer);
    if (st == RT_OK)
        st = rt_gl_renderer_set_scene(k->renderer, s->accel, s->rd);
    RtRenderData view = rt_render_data_view(s->rd);
    RtKernelData kd = rt_accel_kernel_data(s->accel);
    kd.render = &view;
    /* upsample: every mode at scale 2; indirect, compose: bilinear at scale 1, joint-bilateral at 2 */
    const int first_mode = pass == 2 ? 0 : pass == 0 ? 2 : 1, last_mode = RT_UPSAMPLE_JOINT_BILATERAL;
    /* indirect: once more with next-event estimation where the scene has emitters */
    const int last_nee = pass == 1 && s->rd->num_emitters ? 1 : 0;
    for (int nee = 0; nee <= last_nee && st == RT_OK; ++nee)
    for (int mode = first_mode; mode <= last_mode && st == RT_OK; ++mode) {
        rt_frame_options fo = rt_frame_options_default();
        fo.width = 40;
        fo.height = 23; /* odd: the last low-res row and column are clamped */
        fo.spp = 2;
        fo.bounces = 2;
        fo.scale = pass == 1 || pass == 3 ? (uint32_t)mode : pass == 0 ? 1u : 2u;
        fo.upsample = (uint32_t)mode;
        fo.seed = 7;
        RtFrame f;
        st = rt_frame_make(s->scene, &fo, &f);
        if (nee)
            rt_frame_enable_nee(&f, s->rd);
        rt_cpu_images g, c;
        memset(&g, 0, sizeof g);
        memset(&c, 0, sizeof c);
        if (st == RT_OK)
            st = rt_gl_renderer_render(k->renderer, &f, &g, NULL);
        if (st == RT_OK) {
            st = alloc_images(&f, &c);
        }
        if (st == RT_OK) {
            cpu_passes(&kd, &f, &c);
            char what[128];
            const size_t full = (size_t)f.width * f.height, lo = (size_t)f.lo_width * f.lo_height;
            if (pass == 0) {
                snprintf(what, sizeof what, "gbuffer rt_gbuffer_pixel (%s)", s->name);
                compare(k, what, "pixel", full, NULL, 0, (const uint32_t *)g.gbuf, (const uint32_t *)c.gbuf,
                        sizeof(RtGBufferTexel) / 4, NULL);
            } else if (pass == 1) {
                snprintf(what, sizeof what, "indirect rt_indirect_pixel (%s, scale %u%s)", s->name, f.scale,
                         nee ? ", nee" : "");
                compare(k, what, "low-res pixel", lo, NULL, 0, (const uint32_t *)g.lowres, (const uint32_t *)c.lowres,
                        4, NULL);
            } else if (pass == 2) {
                snprintf(what, sizeof what, "upsample rows (%s, %s)", s->name, modes[mode]);
                compare(k, what, "pixel", (size_t)f.width * f.lo_height, NULL, 0, (const uint32_t *)g.rows,
                        (const uint32_t *)c.rows, 4, NULL);
                snprintf(what, sizeof what, "upsample cols (%s, %s)", s->name, modes[mode]);
                compare(k, what, "pixel", full, NULL, 0, (const uint32_t *)g.upsampled, (const uint32_t *)c.upsampled,
                        4, NULL);
            } else {
                snprintf(what, sizeof what, "compose rt_compose_pixel (%s, scale %u)", s->name, f.scale);
                compare(k, what, "pixel", full, NULL, 0, (const uint32_t *)g.color, (const uint32_t *)c.color, 4, NULL);
            }
        }
        rt_cpu_images_free(&g);
        rt_cpu_images_free(&c);
    }
    return st;
}

/* One whole frame at the sample counts users render (check_pass's frames have 2 spp, one tile
 * a pass): 64 spp is enough work per invocation to exhaust a driver's loop budget
 * (loop_guard.h), and tiles of 16 make every pass several dispatches; all pass images are
 * compared. */
static rt_status check_frame(kc *k, const rt_kcheck_scene *s)
{
    rt_status st = RT_OK;
    if (!k->tiled)
        st = rt_gl_renderer_create(k->gl, 16, &k->tiled);
    if (st == RT_OK)
        st = rt_gl_renderer_set_scene(k->tiled, s->accel, s->rd);
    RtRenderData view = rt_render_data_view(s->rd);
    RtKernelData kd = rt_accel_kernel_data(s->accel);
    kd.render = &view;
    rt_frame_options fo = rt_frame_options_default();
    fo.width = 48;
    fo.height = 27;
    fo.spp = 64;
    fo.bounces = 2;
    fo.scale = 2;
    fo.upsample = RT_UPSAMPLE_JOINT_BILATERAL;
    fo.seed = 11;
    fo.env_set = 1;
    fo.env[0] = fo.env[1] = fo.env[2] = 0.6f;
    RtFrame f;
    rt_cpu_images g, c;
    memset(&g, 0, sizeof g);
    memset(&c, 0, sizeof c);
    if (st == RT_OK)
        st = rt_frame_make(s->scene, &fo, &f);
    if (st == RT_OK)
        st = rt_gl_renderer_render(k->tiled, &f, &g, NULL);
    const size_t full = (size_t)f.width * f.height, lo = (size_t)f.lo_width * f.lo_height;
    if (st == RT_OK)
        st = alloc_images(&f, &c);
    if (st == RT_OK) {
        cpu_passes(&kd, &f, &c);
        char what[160];
        snprintf(what, sizeof what, "frame gbuffer (%s, 48x27, 64 spp)", s->name);
        compare(k, what, "pixel", full, NULL, 0, (const uint32_t *)g.gbuf, (const uint32_t *)c.gbuf,
                sizeof(RtGBufferTexel) / 4, NULL);
        snprintf(what, sizeof what, "frame indirect (%s, 48x27, 64 spp)", s->name);
        compare(k, what, "low-res pixel", lo, NULL, 0, (const uint32_t *)g.lowres, (const uint32_t *)c.lowres, 4, NULL);
        snprintf(what, sizeof what, "frame upsample rows (%s, 48x27, 64 spp)", s->name);
        compare(k, what, "pixel", (size_t)f.width * f.lo_height, NULL, 0, (const uint32_t *)g.rows,
                (const uint32_t *)c.rows, 4, NULL);
        snprintf(what, sizeof what, "frame upsample cols (%s, 48x27, 64 spp)", s->name);
        compare(k, what, "pixel", full, NULL, 0, (const uint32_t *)g.upsampled, (const uint32_t *)c.upsampled, 4, NULL);
        snprintf(what, sizeof what, "frame compose (%s, 48x27, 64 spp)", s->name);
        compare(k, what, "pixel", full, NULL, 0, (const uint32_t *)g.color, (const uint32_t *)c.color, 4, NULL);
    }
    rt_cpu_images_free(&g);
    rt_cpu_images_free(&c);
    return st;
}

/* compose.h's tone map on random, special and threshold-adjacent values */
static rt_status check_tonemap(kc *k)
{
    const uint32_t n = 1u << 16;
    uint32_t *in = malloc((size_t)n * 16), *gl = malloc((size_t)n * 16), *c = malloc((size_t)n * 16);
    rt_status st = in && gl && c ? RT_OK : rt_fail(RT_ERR_RUNTIME, "kernel-check: out of memory");
    static const float special[] = {0.0f, -0.0f, 1.0f, -1.0f, INFINITY, -INFINITY, NAN, 0x1p-149f, 2.0f, 0.5f};
    for (uint32_t i = 0; i < 4 * n && st == RT_OK; ++i) {
        float v = i < 40u ? special[i % 10u] : i % 2u ? rndf(k, -0.1, 1.1) : (float)(rnd01(k) * rnd01(k));
        if (i % 3u == 0 && i >= 40u) /* near an 8-bit decision threshold: k/255 in linear-ish steps */
            v = rt_as_float(fbits((float)(rnd_u32(k) % 256u) / 255.0f) + (rnd_u32(k) % 5u) - 2u);
        in[i] = fbits(v);
    }
    if (st == RT_OK)
        st = run_words(k, "shaders/kernel_check_tonemap.comp", 0, in, (size_t)n * 4, gl, (size_t)n * 4, n);
    for (uint32_t i = 0; i < n && st == RT_OK; ++i) {
        const uint32_t *w = in + (size_t)i * 4;
        uvec4 q = rt_tonemap_pixel(make_vec4(rt_as_float(w[0]), rt_as_float(w[1]), rt_as_float(w[2]), rt_as_float(w[3])));
        const uint32_t o[4] = {q.x, q.y, q.z, q.w};
        memcpy(c + (size_t)i * 4, o, sizeof o);
    }
    if (st == RT_OK)
        compare(k, "compose rt_tonemap_pixel", "pixel", n, in, 4, gl, c, 4, NULL);
    free(in);
    free(gl);
    free(c);
    return st;
}

/* ------------------------------------------------------------------------- driver */
static int wanted(const char *name, const char *const *names, int n)
{
    if (!names || n == 0)
        return 1;
    for (int i = 0; i < n; ++i)
        if (!strcmp(names[i], name))
            return 1;
    return 0;
}

rt_status rt_gl_kernel_check(rt_gl *gl, const char *const *names, int n, const rt_kcheck_scene *scenes,
                             int num_scenes, FILE *log, long *differences)
{
    *differences = 0;
    for (int i = 0; names && i < n; ++i) {
        int known = 0;
        for (int j = 0; rt_kcheck_names[j]; ++j)
            known |= !strcmp(names[i], rt_kcheck_names[j]);
        if (!known)
            return rt_fail(RT_ERR_INPUT, "kernel-check: unknown kernel '%s' (known: numeric intersect slab xform "
                                         "traverse rng sampling texture gbuffer indirect upsample compose frame)",
                           names[i]);
    }
    kc k;
    memset(&k, 0, sizeof k);
    k.gl = gl;
    k.log = log;
    k.rng = 0x5EED5EEDull;
    rt_status st = RT_OK;
    if (wanted("numeric", names, n))
        st = check_numeric(&k);
    if (st == RT_OK && wanted("intersect", names, n))
        st = check_intersect(&k, 0);
    if (st == RT_OK && wanted("slab", names, n))
        st = check_intersect(&k, 1);
    if (st == RT_OK && wanted("xform", names, n))
        st = check_xform(&k);
    for (int s = 0; s < num_scenes && st == RT_OK && wanted("traverse", names, n); ++s)
        st = check_traverse(&k, &scenes[s]);
    if (st == RT_OK && wanted("rng", names, n))
        st = check_rng(&k);
    if (st == RT_OK && wanted("sampling", names, n))
        st = check_sampling(&k);
    if (st == RT_OK && wanted("texture", names, n))
        st = check_texture(&k);
    static const char *const passes[4] = {"gbuffer", "indirect", "upsample", "compose"};
    for (int p = 0; p < 4 && st == RT_OK; ++p)
        for (int s = 0; s < num_scenes && st == RT_OK && wanted(passes[p], names, n); ++s)
            st = check_pass(&k, &scenes[s], p);
    if (st == RT_OK && wanted("compose", names, n))
        st = check_tonemap(&k);
    for (int s = 0; s < num_scenes && st == RT_OK && wanted("frame", names, n); ++s)
        st = check_frame(&k, &scenes[s]);
    rt_gl_renderer_release(k.renderer);
    rt_gl_renderer_release(k.tiled);
    *differences = k.differ;
    return st;
}
