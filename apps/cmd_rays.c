/* cmd_rays.c - `ropetrace rays`: batch ray queries from a binary file, answered by the roped
 * traversal (cpu) or by Embree (the oracle). */
#define _DEFAULT_SOURCE /* madvise's MADV_HUGEPAGE */
#include "rt_cli.h"
/* the timed traversal has no counters; --stats counts nodes in an untimed pass (rays_count.c) */
#define RT_TRAVERSE_STATS 0
#include "core/kernels/traverse.h"
#ifdef RT_HAVE_EMBREE
#include "rt_embree.h"
#endif
#ifdef RT_HAVE_GL
#include "backend_gl/rt_gl_render.h"
#endif
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>

enum { OPT_RAYS = RT_OPT_FIRST_LOCAL, OPT_HITS, OPT_BACKEND, OPT_ANY, OPT_STATS, OPT_ROBUST };

#define RAY_BYTES 32u
#define HIT_BYTES 20u

void rt_help_rays(FILE *out)
{
    fprintf(out,
            "usage: ropetrace rays SCENE --rays IN --hits OUT [options]\n\n"
            "Answers ray queries. IN holds little-endian float32 records\n"
            "  ox oy oz dx dy dz tmin tmax   (32 bytes a ray)\n"
            "Directions need not be normalised; t is in units of the given direction; [tmin, tmax]\n"
            "is closed. A file whose size is not a multiple of 32, or a record with tmin > tmax, a\n"
            "NaN bound, a non-finite origin or direction or a zero direction is refused (exit 2).\n"
            "OUT gets per ray float32 t, u, v, uint32 prim, uint32 inst (20 bytes; u, v in Embree's\n"
            "convention p = (1-u-v)*v0 + u*v1 + v*v2); a miss is t = +inf, prim = inst = 0xFFFFFFFF.\n"
            "With --any-hit, t = 0 marks an occluded ray (u = v = 0, prim = inst = 0xFFFFFFFF) and\n"
            "a free ray is written as a miss.\n\n"
            "options:\n"
            "  --rays IN         ray records\n"
            "  --hits OUT        hit records (written to a temporary file, then renamed)\n"
            "  --backend B       cpu (the roped traversal, default) | embree (the oracle%s;\n"
            "                    it refuses, exit 2, a record with an origin or direction component\n"
            "                    of magnitude >= 1.844e18, beyond Embree's valid ray range)\n"
            "                    | gl (the roped traversal on the GL compute backend)\n"
            "  --gl-platform P   gl: osmesa (default; $RT_GL_PLATFORM overrides) | egl\n" RT_CLI_SHADER_DIR_HELP
            "  --robust          embree: RTC_SCENE_FLAG_ROBUST\n"
            "  --any-hit         occlusion queries instead of closest hit\n"
            "  --stats           print rays/s and (cpu) nodes visited per ray\n" RT_CLI_ACCEL_HELP RT_CLI_ANIM_HELP
                RT_CLI_COMMON_HELP,
#ifdef RT_HAVE_EMBREE
            ""
#else
            "; not in this build"
#endif
    );
}

/* Read and check the ray file; the message names the file and the first bad record. */
static rt_status load_rays(const char *path, RtRay **out, size_t *count)
{
    *out = NULL;
    *count = 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return rt_fail(errno == ENOENT || errno == EACCES || errno == EISDIR ? RT_ERR_INPUT : RT_ERR_RUNTIME,
                       "%s: cannot open: %s", path, strerror(errno));
    if (fseek(f, 0, SEEK_END) != 0) {
        fclose(f);
        return rt_fail(RT_ERR_INPUT, "%s: not a seekable file", path);
    }
    long size = ftell(f);
    rewind(f);
    if (size < 0) {
        fclose(f);
        return rt_fail(RT_ERR_INPUT, "%s: not a regular file", path);
    }
    if (size % RAY_BYTES) {
        fclose(f);
        return rt_fail(RT_ERR_INPUT, "%s: size %ld is not a multiple of %u (record %ld is truncated)",
                       path, size, RAY_BYTES, size / RAY_BYTES);
    }
    size_t n = (size_t)size / RAY_BYTES;
    unsigned char *raw = malloc(n ? (size_t)size : 1);
    RtRay *rays = malloc((n ? n : 1) * sizeof *rays);
    if (!raw || !rays) {
        fclose(f);
        free(raw);
        free(rays);
        return rt_fail(RT_ERR_RUNTIME, "%s: out of memory for %zu rays", path, n);
    }
    if (fread(raw, 1, (size_t)size, f) != (size_t)size) {
        fclose(f);
        free(raw);
        free(rays);
        return rt_fail(RT_ERR_RUNTIME, "%s: read failed", path);
    }
    fclose(f);
    for (size_t i = 0; i < n; ++i) {
        float v[8];
        for (int k = 0; k < 8; ++k)
            v[k] = rt_load_f32le(raw + i * RAY_BYTES + 4 * (size_t)k);
        const char *bad = NULL;
        for (int k = 0; k < 3; ++k)
            if (!isfinite(v[k]))
                bad = "non-finite origin";
        for (int k = 3; k < 6; ++k)
            if (!isfinite(v[k]))
                bad = "non-finite direction";
        if (!bad && v[3] == 0.0f && v[4] == 0.0f && v[5] == 0.0f)
            bad = "zero direction";
        if (!bad && (isnan(v[6]) || isnan(v[7])))
            bad = "NaN tmin or tmax";
        if (!bad && v[6] > v[7])
            bad = "tmin > tmax";
        if (bad) {
            free(raw);
            free(rays);
            return rt_fail(RT_ERR_INPUT, "%s: record %zu: %s (origin %g %g %g, direction %g %g %g, tmin %g, tmax %g)",
                           path, i, bad, v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]);
        }
        rays[i] = rt_make_ray(make_vec3(v[0], v[1], v[2]), make_vec3(v[3], v[4], v[5]), v[6], v[7]);
    }
    free(raw);
    *out = rays;
    *count = n;
    return RT_OK;
}

#ifdef RT_HAVE_EMBREE
/* Embree 3 asserts (aborts) on a ray outside RayK::valid(): every origin and direction component
 * within FLT_LARGE = 1.844e18 (its common/math/constants.h). Such rays are refused for the embree
 * backend rather than rescaled: scaling d by 2^-k and t by 2^k would be exact for the direction,
 * but not for a huge origin, and the oracle should answer the query as given or not at all. The
 * cpu backend takes them (its documented range is smaller still: a miss is allowed, a wrong hit
 * is not). */
static rt_status check_embree_range(const char *path, const RtRay *rays, size_t n)
{
    const float big = 1.844e18f;
    for (size_t i = 0; i < n; ++i) {
        const float c[6] = {rays[i].org.x, rays[i].org.y, rays[i].org.z, rays[i].dir.x, rays[i].dir.y, rays[i].dir.z};
        for (int k = 0; k < 6; ++k)
            if (fabsf(c[k]) >= big)
                return rt_fail(RT_ERR_INPUT,
                               "%s: record %zu: %s component %g is beyond Embree's ray range (|x| < 1.844e18); "
                               "use --backend cpu",
                               path, i, k < 3 ? "origin" : "direction", c[k]);
    }
    return RT_OK;
}
#endif

typedef struct rays_job {
    const RtRay *rays;
    const uint32_t *perm; /* cpu: the rays in this order (NULL: as given) */
    RtHit *hits;
    int any;
    RtKernelData kd;
#ifdef RT_HAVE_EMBREE
    const rt_embree *embree;
#endif
    uint64_t nodes[256];
} rays_job;

static RtHit occluded_hit(bool occluded)
{
    RtHit h;
    h.t = occluded ? 0.0f : INFINITY;
    h.u = h.v = 0.0f;
    h.prim = h.inst = RT_INVALID_ID;
    return h;
}

/* Rays are gathered into trace order and hits scattered back a group at a time: the gathers
 * and scatters of a group are independent loads and stores the CPU overlaps, where reading each
 * ray and writing each hit inside the traversal loop added two cache misses per ray to its
 * dependent chain (the batch is larger than the caches and the order is a permutation). */
#define RT_TRACE_GROUP 256

static void trace_cpu(void *arg, size_t b, size_t e, int worker)
{
    rays_job *job = arg;
    RtTraceStats st = {0, 0, 0, 0}; /* not touched: RT_TRAVERSE_STATS 0 */
    RtRay ray[RT_TRACE_GROUP];
    RtHit hit[RT_TRACE_GROUP];
    (void)worker;
    for (size_t g = b; g < e; g += RT_TRACE_GROUP) {
        size_t m = e - g < RT_TRACE_GROUP ? e - g : RT_TRACE_GROUP;
        for (size_t k = 0; k < m; ++k)
            ray[k] = job->rays[job->perm ? job->perm[g + k] : g + k];
        for (size_t k = 0; k < m; ++k)
            hit[k] = job->any ? occluded_hit(rt_trace_any(&job->kd, ray[k], &st))
                              : rt_trace_closest(&job->kd, ray[k], &st);
        for (size_t k = 0; k < m; ++k)
            job->hits[job->perm ? job->perm[g + k] : g + k] = hit[k];
    }
}

/* The order the cpu traces the rays in (part of the timed work; hits do not depend on it):
 * by direction class (rt_dir_order), and within a class by the Morton code of the origin's cell
 * in a 16^3 grid over the batch's origin bounds, in one counting sort (stable: rays of one
 * bucket keep their order). With per-direction rope orders each class walks its own node copy,
 * so the classes keep one copy in the caches at a time instead of all six; within a class, rays
 * from nearby origins with similar directions visit mostly the same nodes and triangles, so
 * consecutive rays find them in the caches. Issue 10's random rays (given in random order):
 * about 1.35x faster; finer cells (up to 2^10 per axis, a full radix sort) bought no more. */
#define RT_TRACE_CELL_BITS 4
#define RT_TRACE_BUCKETS (6u << (3 * RT_TRACE_CELL_BITS))

/* Scratch of the timed window in 2 MiB pages where the kernel allows it: a first touch of a 4 KiB
 * page costs about 11 us on the development VM (2.8 ms per MiB, 27 ms for issue 10's batch), a
 * 2 MiB page about 0.4 us per 4 KiB of it. */
static void *big_alloc(size_t bytes)
{
    const size_t huge = (size_t)2 << 20;
    size_t size = (bytes + huge - 1) / huge * huge;
    void *p = aligned_alloc(huge, size ? size : huge);
#ifdef MADV_HUGEPAGE
    if (p)
        (void)madvise(p, size ? size : huge, MADV_HUGEPAGE); /* only a hint: 4 KiB pages otherwise */
#endif
    return p;
}

static uint32_t *trace_order(const RtRay *rays, size_t n)
{
    uint32_t *perm = big_alloc(n * sizeof *perm);
    uint16_t *key = big_alloc(n * sizeof *key);
    uint32_t *start = calloc(RT_TRACE_BUCKETS + 1, sizeof *start);
    if (!perm || !key || !start) {
        free(perm);
        free(key);
        free(start);
        return NULL; /* the rays as given: only slower */
    }
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < n; ++i)
        for (int a = 0; a < 3; ++a) {
            float c = v3_get(rays[i].org, (uint)a);
            if (isfinite(c)) { /* not fminf/fmaxf: libm calls, a fifth of this function's time */
                lo[a] = c < lo[a] ? c : lo[a];
                hi[a] = c > hi[a] ? c : hi[a];
            }
        }
    const float cells = (float)(1 << RT_TRACE_CELL_BITS);
    float scale[3];
    for (int a = 0; a < 3; ++a)
        scale[a] = hi[a] > lo[a] ? cells / (hi[a] - lo[a]) : 0.0f;
    /* bit b of a cell coordinate to bit 3 b of the Morton code */
    _Static_assert(RT_TRACE_CELL_BITS == 4, "the spread table below is for 4-bit cells");
    static const uint16_t spread[1 << RT_TRACE_CELL_BITS] = {0x000, 0x001, 0x008, 0x009, 0x040, 0x041, 0x048, 0x049,
                                                             0x200, 0x201, 0x208, 0x209, 0x240, 0x241, 0x248, 0x249};
    for (size_t i = 0; i < n; ++i) {
        uint32_t code = 0;
        for (int a = 0; a < 3; ++a) {
            float q = (v3_get(rays[i].org, (uint)a) - lo[a]) * scale[a];
            uint32_t c = q > 0.0f ? (q < cells ? (uint32_t)q : (1u << RT_TRACE_CELL_BITS) - 1u) : 0u; /* NaN: 0 */
            code |= (uint32_t)spread[c] << (2 - a);
        }
        key[i] = (uint16_t)((rt_dir_order(rays[i].dir) << (3 * RT_TRACE_CELL_BITS)) | code);
        start[key[i] + 1]++;
    }
    for (uint32_t k = 0; k < RT_TRACE_BUCKETS; ++k)
        start[k + 1] += start[k];
    for (size_t i = 0; i < n; ++i)
        perm[start[key[i]]++] = (uint32_t)i;
    free(key);
    free(start);
    return perm;
}

static void count_cpu(void *arg, size_t b, size_t e, int worker)
{
    rays_job *job = arg;
    job->nodes[worker] += rt_rays_count_nodes(&job->kd, job->rays, b, e, job->any);
}

#ifdef RT_HAVE_EMBREE
static void trace_embree(void *arg, size_t b, size_t e, int worker)
{
    rays_job *job = arg;
    (void)worker;
    for (size_t i = b; i < e; ++i)
        job->hits[i] = job->any ? occluded_hit(rt_embree_any(job->embree, job->rays[i]))
                                : rt_embree_closest(job->embree, job->rays[i]);
}
#endif

static rt_status write_hits(const char *path, const RtHit *hits, size_t n)
{
    rt_atomic_file af;
    rt_status st = rt_atomic_open(&af, path);
    if (st)
        return st;
    unsigned char buf[HIT_BYTES * 1024];
    for (size_t i = 0; i < n;) {
        size_t k = 0;
        for (; k < 1024 && i < n; ++k, ++i) {
            unsigned char *p = buf + k * HIT_BYTES;
            rt_store_f32le(p, hits[i].t);
            rt_store_f32le(p + 4, hits[i].u);
            rt_store_f32le(p + 8, hits[i].v);
            rt_store_u32le(p + 12, hits[i].prim);
            rt_store_u32le(p + 16, hits[i].inst);
        }
        st = rt_atomic_write(&af, buf, HIT_BYTES * k);
        if (st)
            return st;
    }
    return rt_atomic_commit(&af);
}

int rt_cmd_rays(int argc, char **argv)
{
    static const struct option longopts[] = {
        RT_CLI_COMMON_OPTIONS, RT_CLI_ACCEL_OPTIONS, RT_CLI_ANIM_OPTIONS,
        {"rays", required_argument, 0, OPT_RAYS},
        {"hits", required_argument, 0, OPT_HITS},
        {"backend", required_argument, 0, OPT_BACKEND},
        {"any-hit", no_argument, 0, OPT_ANY},
        {"stats", no_argument, 0, OPT_STATS},
        {"robust", no_argument, 0, OPT_ROBUST},
        RT_CLI_GL_OPTION,
        {0, 0, 0, 0}};
    rt_cli_opts o;
    rt_cli_opts_init(&o, "rays");
    const char *in = NULL, *outp = NULL;
    int embree = 0, any = 0, stats = 0, robust = 0, gl = 0, c;
    while ((c = rt_cli_next_option(&o, argc, argv, ":h", longopts)) != -1) {
        switch (c) {
        case OPT_RAYS: in = optarg; break;
        case OPT_HITS: outp = optarg; break;
        case OPT_BACKEND:
            if (strcmp(optarg, "cpu") == 0)
                embree = 0;
            else if (strcmp(optarg, "embree") == 0)
                embree = 1;
#ifdef RT_HAVE_GL
            else if (strcmp(optarg, "gl") == 0)
                gl = 1;
#endif
            else
                return rt_cli_usage("rays", "--backend: '%s' is neither cpu nor embree", optarg);
            break;
        case OPT_ANY: any = 1; break;
        case OPT_STATS: stats = 1; break;
        case OPT_ROBUST: robust = 1; break;
        default: return RT_EXIT_USAGE; /* RT_OPT_BAD */
        }
    }
    if (o.help) {
        rt_help_rays(stdout);
        return RT_EXIT_OK;
    }
    const char *path;
    int ur = rt_cli_scene_arg(&o, argc, argv, &path);
    if (ur)
        return ur;
    if (!in || !outp)
        return rt_cli_usage("rays", "both --rays IN and --hits OUT are required");
    if (o.shader_dir && !gl)
        return rt_cli_usage("rays", "--shader-dir is for --backend gl");
    rt_cli_default_rope_order(&o, gl);
    if (gl && (ur = rt_cli_choose_shaders(&o)) != 0)
        return ur;
    if (!gl && o.gl_platform)
        return rt_cli_usage("rays", "--gl-platform has no effect without --backend gl");
    if (gl && o.threads_set)
        return rt_cli_usage("rays", "--threads has no effect on the gl backend");
    if (!embree && robust)
        return rt_cli_usage("rays", "--robust has no effect without --backend embree");
    {
        rt_status ost = rt_cli_check_output(outp);
        if (ost)
            return rt_cli_fail(ost);
    }
#ifndef RT_HAVE_EMBREE
    if (embree) {
        rt_fail(RT_ERR_INPUT, "rays: --backend embree: this build has no Embree (RT_WITH_EMBREE=OFF)");
        return rt_cli_fail(RT_ERR_INPUT);
    }
#endif
    RtRay *rays = NULL;
    size_t n = 0;
    rt_status st = load_rays(in, &rays, &n);
#ifdef RT_HAVE_EMBREE
    if (!st && embree)
        st = check_embree_range(in, rays, n);
#endif
    if (st) {
        free(rays);
        return rt_cli_fail(st);
    }
    rt_scene *scene = NULL;
    st = rt_cli_load_scene(&o, path, &scene);
    if (st) {
        free(rays);
        return rt_cli_fail(st);
    }
    int rc = RT_EXIT_OK;
    rt_accel *accel = NULL;
    RtHit *hits = malloc((n ? n : 1) * sizeof *hits);
    rays_job *job = calloc(1, sizeof *job);
    if (!hits || !job) {
        rt_fail(RT_ERR_RUNTIME, "%s: out of memory for %zu hits", outp, n);
        rc = rt_cli_fail(RT_ERR_RUNTIME);
        goto done;
    }
    job->rays = rays;
    job->hits = hits;
    job->any = any;
    double t0 = 0.0, t1 = 0.0;
    if (embree) {
#ifdef RT_HAVE_EMBREE
        rt_embree *e = NULL;
        st = rt_embree_create(scene, robust, o.threads, &e);
        if (st) {
            rc = rt_cli_fail(st);
            goto done;
        }
        job->embree = e;
        t0 = rt_cli_now_us();
        rt_parallel_for(n, 4096, o.threads, trace_embree, job);
        t1 = rt_cli_now_us();
        rt_embree_release(e);
#endif
    } else {
        st = rt_accel_build(scene, &o.accel, &accel);
        if (st) {
            rc = rt_cli_fail(st);
            goto done;
        }
        job->kd = rt_accel_kernel_data(accel);
#ifdef RT_HAVE_GL
        if (gl) {
            double gpu_ms = 0.0;
            st = rt_gl_trace_rays_run((rt_gl_platform)o.gl_platform, accel, rays, n, any, hits, &job->nodes[0],
                                      &gpu_ms, NULL, 0);
            if (st) {
                rc = rt_cli_fail(st);
                goto done;
            }
            t1 = gpu_ms * 1e3; /* rays/s of the GPU time alone */
        }
#endif
        if (!gl) {
            t0 = rt_cli_now_us();
            uint32_t *perm = n <= UINT32_MAX ? trace_order(rays, n) : NULL;
            job->perm = perm;
            rt_parallel_for(n, 4096, o.threads, trace_cpu, job);
            t1 = rt_cli_now_us();
            job->perm = NULL;
            free(perm);
            if (stats)
                rt_parallel_for(n, 4096, o.threads, count_cpu, job);
        }
    }
    st = write_hits(outp, hits, n);
    if (st) {
        rc = rt_cli_fail(st);
        goto done;
    }
    if (stats) {
        size_t nhit = 0;
        for (size_t i = 0; i < n; ++i)
            nhit += any ? hits[i].t == 0.0f : hits[i].prim != RT_INVALID_ID;
        uint64_t nodes = 0;
        for (int w = 0; w < 256; ++w)
            nodes += job->nodes[w];
        double sec = (t1 - t0) * 1e-6;
        printf("rays %zu, %s %zu, backend %s, threads %d, %.3f ms, %.3f Mrays/s", n,
               any ? "occluded" : "hits", nhit, embree ? "embree" : gl ? "gl" : "cpu", o.threads, sec * 1e3,
               sec > 0.0 ? (double)n / sec * 1e-6 : 0.0);
        if (!embree)
            printf(", %.2f nodes/ray (%s)", n ? (double)nodes / (double)n : 0.0,
                   accel->flat ? "single-level" : "two-level");
        printf("\n");
    }
done:
    free(job);
    free(hits);
    free(rays);
    if (accel)
        rt_accel_release(accel);
    rt_scene_release(scene);
    return rc;
}
