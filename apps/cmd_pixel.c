/* cmd_pixel.c - `ropetrace pixel SCENE --pixel X,Y`: one pixel of `ropetrace render`, re-run on
 * the CPU through the same kernel functions, with every step printed (in the manner of pbrt-v4's
 * --pixel / --debugstart).
 *
 * The passes are pure functions of their pixel (backend_cpu/rt_cpu.h), so re-running only the
 * pixels the result depends on gives exactly the values of a full render: the G-buffer texels,
 * low-res indirect pixels and row-pass pixels in the upsampling window of (X, Y), then its column
 * pass and compose. They are written into full-size images at their own indices (calloc'ed, so
 * the untouched pages cost nothing), because the kernels address the images by pixel index.
 * The traversal step log comes from traverse.h's RT_TRACE_EVENT hook, the path log from
 * indirect.h's RT_PATH_* hooks; both are switched on only around the one pixel being explained. */
#include "rt_cli.h"
#include "rt_pixel_cli.h"
#include "rt_render_cli.h"
#include "core/rt_render_data.h"
#include "core/rt_frame.h"
#ifdef RT_HAVE_EXR
#include "io/rt_exr.h"
#endif

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------- traversal step log */
typedef struct step {
    unsigned kind, tree, node, extra;
    unsigned line; /* of core/kernels/traverse.h that logged it */
} step;
/* defined below traverse.h, whose RtRay and RtHit a log carries */
static void steps_push(unsigned kind, unsigned tree, unsigned node, unsigned extra, unsigned line);

#define RT_TRACE_EVENT(kind, tree, node, extra) steps_push(kind, tree, node, extra, __LINE__)
#include "core/kernels/traverse.h"
#include "core/kernels/material.h"

/* One ray's log: the primary ray's, or the ray leaving one vertex of one path. */
typedef struct steplog {
    step *v;
    size_t n, cap;
    int traced; /* the ray was traced (a path may end before the vertex) */
    RtRay ray;  /* that ray and its hit */
    RtHit hit;
} steplog;
/* The logs being captured: [0] the primary ray, [1 + b] the ray leaving vertex b of path
 * 'sample' of the explained low-res pixel (only with --bounce or --backend both). */
static struct {
    steplog *logs;
    unsigned nlogs, sample;
    int cur; /* the log being written; -1: none */
    int oom;
} g_cap = {NULL, 0, 0, -1, 0};

static int log_push(steplog *l, step s)
{
    if (l->n == l->cap) {
        size_t cap = l->cap ? 2 * l->cap : 256;
        step *v = realloc(l->v, cap * sizeof *v);
        if (!v)
            return -1;
        l->v = v;
        l->cap = cap;
    }
    l->v[l->n++] = s;
    return 0;
}

static void steps_push(unsigned kind, unsigned tree, unsigned node, unsigned extra, unsigned line)
{
    if (g_cap.cur < 0 || g_cap.oom)
        return;
    if (log_push(&g_cap.logs[g_cap.cur], (step){kind, tree, node, extra, line}))
        g_cap.oom = 1;
}


/* ---------------------------------------------------------------- output: text or JSON
 * One emitter for both: nested objects and arrays of key/value pairs. JSON gets commas and
 * quotes (non-finite floats as the strings "inf", "-inf", "nan"); text gets one "key: value" line
 * per member, indented, and "inline" objects (the steps) on one line. */
typedef struct emitter {
    int json;
    rt_json j;
    int depth;
    int first[32];
    int inline_depth; /* text: members at depth >= this go on the current line; 0: none */
} emitter;

static emitter g_em;

static void em_raw(const char *s)
{
    rt_json_printf(&g_em.j, "%s", s);
}

static void em_sep(const char *key)
{
    emitter *e = &g_em;
    int first = e->first[e->depth];
    e->first[e->depth] = 0;
    if (e->json) {
        if (!first)
            em_raw(", ");
        if (key) {
            rt_json_string(&e->j, key);
            em_raw(": ");
        }
        return;
    }
    if (e->inline_depth && e->depth >= e->inline_depth) {
        if (!first)
            em_raw(", ");
    } else {
        rt_json_printf(&e->j, "\n%*s", 2 * (e->depth - 1), "");
        if (!key)
            em_raw("- ");
    }
    if (key)
        rt_json_printf(&e->j, "%s%s", key, e->inline_depth && e->depth >= e->inline_depth ? " " : ": ");
}

static void em_open(const char *key, int array, int inl)
{
    emitter *e = &g_em;
    if (e->depth > 0)
        em_sep(key);
    if (e->json)
        em_raw(array ? "[" : "{");
    else if (inl && !e->inline_depth)
        e->inline_depth = e->depth + 1;
    else if (!e->inline_depth && e->j.len && e->j.buf[e->j.len - 1] == ' ')
        e->j.buf[--e->j.len] = 0; /* "key:" or "-" alone on its line */
    e->depth++;
    e->first[e->depth] = 1;
}

static void em_close(int array)
{
    emitter *e = &g_em;
    if (e->json)
        em_raw(array ? "]" : "}");
    if (e->inline_depth == e->depth)
        e->inline_depth = 0;
    e->depth--;
}

static void em_fval(float f)
{
    if (isfinite(f))
        rt_json_printf(&g_em.j, "%.9g", (double)f);
    else
        rt_json_printf(&g_em.j, g_em.json ? "\"%s\"" : "%s", isnan(f) ? "nan" : f > 0 ? "inf" : "-inf");
}

static void em_float(const char *key, float f)
{
    em_sep(key);
    em_fval(f);
}

static void em_uint(const char *key, unsigned u)
{
    em_sep(key);
    rt_json_printf(&g_em.j, "%u", u);
}

static void em_pair(const char *key, unsigned a, unsigned b)
{
    em_sep(key);
    rt_json_printf(&g_em.j, g_em.json ? "[%u, %u]" : "(%u, %u)", a, b);
}

static void em_str(const char *key, const char *s)
{
    em_sep(key);
    if (g_em.json)
        rt_json_string(&g_em.j, s);
    else
        em_raw(s);
}

static void em_floats(const char *key, const float *v, int n)
{
    em_sep(key);
    em_raw(g_em.json ? "[" : "(");
    for (int i = 0; i < n; ++i) {
        if (i)
            em_raw(", ");
        em_fval(v[i]);
    }
    em_raw(g_em.json ? "]" : ")");
}

static void em_vec3(const char *key, vec3 v)
{
    float a[3] = {v.x, v.y, v.z};
    em_floats(key, a, 3);
}

static void em_vec4(const char *key, vec4 v)
{
    float a[4] = {v.x, v.y, v.z, v.w};
    em_floats(key, a, 4);
}

static void em_ray(const char *key, RtRay r)
{
    em_open(key, 0, 0);
    em_vec3("org", r.org);
    em_vec3("dir", r.dir);
    em_float("tmin", r.tmin);
    em_float("tmax", r.tmax);
    em_close(0);
}

static void em_hit(const char *key, RtHit h)
{
    em_open(key, 0, 1);
    if (h.inst == RT_INVALID_ID) {
        em_str("result", "miss");
    } else {
        em_str("result", "hit");
        em_float("t", h.t);
        em_float("u", h.u);
        em_float("v", h.v);
        em_uint("inst", h.inst);
        em_uint("prim", h.prim);
    }
    em_close(0);
}

/* ---------------------------------------------------------------- path log (indirect.h hooks) */
static struct {
    int on;
    long only;      /* --sample K, or -1: every sample */
    long open_s;    /* the sample whose object is open, or -1 */
    int bounce_open;
    int cap;        /* 1: the chosen sample's vertices fill the step log (the indirect pass's) */
} g_path = {0, -1, -1, 0, 1};

static int path_shown(unsigned s) { return g_path.on && (g_path.only < 0 || (long)s == g_path.only); }

static void path_open_sample(unsigned s)
{
    if (g_path.open_s == (long)s)
        return;
    em_open(NULL, 0, 0);
    em_uint("sample", s);
    em_open("bounces", 1, 0);
    g_path.open_s = (long)s;
}

static void path_close_bounce(void)
{
    if (g_path.bounce_open)
        em_close(0);
    g_path.bounce_open = 0;
}

static void path_scatter(unsigned s, unsigned b, const RtShadePoint *sp, float ul,
                         const RtBsdfSample *bs, vec3 w, vec3 thr)
{
    /* the ray leaving this vertex is traced next (indirect.h), after nothing else is */
    if (g_path.on && g_path.cap && s == g_cap.sample && 1u + b < g_cap.nlogs)
        g_cap.cur = (int)(1u + b);
    if (!path_shown(s))
        return;
    path_open_sample(s);
    path_close_bounce();
    em_open(NULL, 0, 0);
    g_path.bounce_open = 1;
    em_uint("vertex", b);
    em_vec3("pos", sp->pos);
    em_vec3("ng", sp->ng);
    em_vec3("ns", sp->ns);
    /* rt_bsdf_sample's lobe rule (material.h): u_lobe < metallic picks GGX */
    em_str("lobe", ul < sp->surf.metallic ? "ggx" : "lambert");
    em_float("u_lobe", ul);
    em_float("metallic", sp->surf.metallic);
    em_float("roughness", sp->surf.roughness);
    em_vec3("albedo", sp->surf.albedo);
    em_vec3("dir", bs->dir);
    em_vec3("bsdf_weight", bs->weight);
    em_vec3("weight", w);
    em_vec3("throughput", thr);
    if (!(v3_max_comp(thr) > 0.0f))
        em_str("end", "zero throughput");
}

static void path_segment(unsigned s, unsigned b, RtRay ray, RtHit hit, vec3 le, vec3 radiance)
{
    (void)b;
    if (g_cap.cur > 0) {
        steplog *l = &g_cap.logs[g_cap.cur];
        l->traced = 1;
        l->ray = ray;
        l->hit = hit;
        g_cap.cur = -1;
    }
    if (!path_shown(s))
        return;
    em_ray("ray", ray);
    em_hit("hit", hit);
    em_vec3(hit.inst == RT_INVALID_ID ? "environment" : "emission", le);
    em_vec3("radiance", radiance);
    if (hit.inst == RT_INVALID_ID)
        em_str("end", "escaped");
}

static void path_end(unsigned s, vec3 radiance)
{
    if (g_cap.cur > 0)
        g_cap.cur = -1; /* the path ended before the logged vertex's ray */
    if (!path_shown(s))
        return;
    path_open_sample(s);
    path_close_bounce();
    em_close(1);
    em_vec3("radiance", radiance);
    em_close(0);
    g_path.open_s = -1;
}

#define RT_PATH_SCATTER(s, b, sp, ul, bs, w, thr) path_scatter(s, b, &(sp), ul, &(bs), w, thr)
#define RT_PATH_SEGMENT(s, b, ray, hit, le, radiance) path_segment(s, b, ray, hit, le, radiance)
#define RT_PATH_END(s, radiance) path_end(s, radiance)
#include "core/kernels/gbuffer.h"
#include "core/kernels/indirect.h"
#include "core/kernels/retrace.h"
#include "core/kernels/compose.h"

/* ---------------------------------------------------------------- options */
enum { OPT_PIXEL = RT_OPT_FIRST_FRAME_LOCAL, OPT_SAMPLE, OPT_JSON, OPT_STEPS, OPT_COMPARE, OPT_BOUNCE, OPT_BACKEND, OPT_FROM };
enum { BACKEND_CPU, BACKEND_GL, BACKEND_BOTH };


void rt_help_pixel(FILE *out)
{
    fprintf(out,
            "usage: ropetrace pixel SCENE --pixel X,Y [options]\n\n"
            "Re-runs one pixel of `ropetrace render` (same options, same defaults) on the CPU\n"
            "through the same kernels and prints how its value came about: the primary ray, its\n"
            "hit and traversal statistics (with --steps every node and triangle visited), the\n"
            "G-buffer texel, each indirect path of the low-res pixel that continues it (every\n"
            "bounce: ray, hit, BSDF lobe, weight, throughput, radiance), and the pixel's indirect,\n"
            "upsampled and composed values: exactly what `render` writes for that pixel.\n\n"
            "options:\n"
            "  --pixel X,Y           the pixel (column, row; row 0 at the top); required\n"
            "  --size WxH            image size (default 640x360)\n"
            "  --spp N               indirect samples per pixel (default 16)\n"
            "  --bounces B           surface interactions after the primary hit (default 2)\n"
            "  --indirect-scale S    1 or 2 (default 2)\n"
            "  --upsample MODE       scale 2, 4 only: nearest | bilinear | joint-bilateral\n"
            "                        | retrace (default)\n"
            "  --seed S              random seed (default 0)\n"
            "  --frame K             frame index keying the random numbers, as render's (default 0)\n"
            "  --sample K            print only sample K of the indirect and re-trace paths (all\n"
            "                        are still computed)\n"
            "  --bounce B            also the ray leaving vertex B (0: the primary hit) of path K\n"
            "                        (--sample, default 0): ray, hit, statistics, --steps\n"
            "  --backend cpu|gl|both cpu (default): the kernels in C; gl: the same frame on the GL\n"
            "                        backend through its step-log variant (the primary ray's and\n"
            "                        --bounce's steps, the pixel's pass values); both: run both and\n"
            "                        print \"identical\" or the first differing traversal step\n"
            "                        (of the primary ray and of every bounce of path K) with both\n"
            "                        sides' inputs and kernel line, and the pass values; exit 1 if\n"
            "                        anything differs. gl and both use the fixed rope order (gl's\n"
            "                        default) unless --rope-order is given\n"
            "  --gl-platform P       gl, both: osmesa (default; $RT_GL_PLATFORM overrides) | egl\n"
            RT_CLI_SHADER_DIR_HELP
            RT_CLI_CAMERA_HELP
            "  --env R,G,B           uniform environment radiance (default as render's: black\n"
            "                        with an emitter, else 1,1,1 with a warning)\n"
            "  --nee                 next-event estimation: sample the emissive triangles at every\n"
            "                        bounce, MIS-weighted against the BSDF samples (power\n"
            "                        heuristic); no effect on a scene without emitters\n"
            "  --steps               the traversal step log of the primary ray (and of --bounce's)\n"
            "  --json                one JSON object (with the run record) instead of text\n"
            "  --from FILE.exr       the scene and render's options from the EXR's header (size,\n"
            "                        spp, bounces, scale, upsample, seed, --env, --nee, camera,\n"
            "                        --time/--animation, builder, max leaf, flatten; options given\n"
            "                        here override them), and --compare FILE.exr. Not recorded\n"
            "                        there: a --fov given to render, --bin-bits/--bin-cap/\n"
            "                        --ploc-radius (give them again)\n"
            "  --compare FILE.exr    compare the composed value with pixel (X, Y) of a render's\n"
            "                        EXR bit for bit; exit 1 if they differ\n" RT_CLI_ACCEL_HELP RT_CLI_ANIM_HELP
                RT_CLI_BASIC_HELP);
}

typedef struct pixel_opts {
    rt_cli_frame_args frame; /* render's options and defaults */
    unsigned long x, y;
    int have_pixel;
    long sample;
    long bounce;           /* --bounce B, or -1 */
    unsigned log_sample;   /* the path whose bounce rays are logged: --sample K, else 0 */
    int backend;           /* BACKEND_* */
    int json, steps;
    const char *compare;
} pixel_opts;

static int parse_args(int argc, char **argv, rt_cli_opts *o, pixel_opts *p, const char **scene)
{
    static const struct option opts[] = {RT_CLI_COMMON_OPTIONS,
                                         RT_CLI_ACCEL_OPTIONS, RT_CLI_ANIM_OPTIONS,
                                         RT_CLI_FRAME_OPTIONS,
                                         {"pixel", required_argument, 0, OPT_PIXEL},
                                         {"sample", required_argument, 0, OPT_SAMPLE},
                                         {"json", no_argument, 0, OPT_JSON},
                                         {"steps", no_argument, 0, OPT_STEPS},
                                         {"compare", required_argument, 0, OPT_COMPARE},
                                         {"bounce", required_argument, 0, OPT_BOUNCE},
                                         {"from", required_argument, 0, OPT_FROM},
                                         {"backend", required_argument, 0, OPT_BACKEND},
                                         RT_CLI_GL_OPTION,
                                         {0, 0, 0, 0}};
    unsigned long bounce = 0;
    int have_bounce = 0;
    unsigned long sample = 0;
    int have_sample = 0;
    int c;
    while ((c = rt_cli_next_frame_option(o, &p->frame, argc, argv, ":h", opts)) != -1) {
        int bad = 0;
        switch (c) {
        case OPT_PIXEL:
            bad = rt_cli_parse_pixel("pixel", optarg, &p->x, &p->y);
            p->have_pixel = 1;
            break;
        case OPT_SAMPLE:
            bad = rt_cli_parse_uint("pixel", "--sample", optarg, 0, 1u << 20, &sample);
            have_sample = 1;
            break;
        case OPT_BOUNCE:
            bad = rt_cli_parse_uint("pixel", "--bounce", optarg, 0, 1u << 20, &bounce);
            have_bounce = 1;
            break;
        case OPT_BACKEND:
            if (!strcmp(optarg, "cpu"))
                p->backend = BACKEND_CPU;
#ifdef RT_HAVE_GL
            else if (!strcmp(optarg, "gl"))
                p->backend = BACKEND_GL;
            else if (!strcmp(optarg, "both"))
                p->backend = BACKEND_BOTH;
#endif
            else
                return rt_cli_usage("pixel", "--backend: '%s' is not available here (cpu%s)", optarg,
#ifdef RT_HAVE_GL
                                    ", gl, both"
#else
                                    ""
#endif
                );
            break;
        case OPT_FROM: /* replaced by the file's options before the parse (rt_cmd_pixel) */
            return rt_cli_usage("pixel", "--from: this build has no OpenEXR support");
        case OPT_JSON: p->json = 1; break;
        case OPT_STEPS: p->steps = 1; break;
        case OPT_COMPARE:
#ifndef RT_HAVE_EXR
            return rt_cli_usage("pixel", "--compare: this build has no OpenEXR support");
#endif
            p->compare = optarg;
            break;
        default: return RT_EXIT_USAGE; /* RT_OPT_BAD */
        }
        if (bad)
            return RT_EXIT_USAGE;
    }
    if (o->help)
        return -1;
    int ur = rt_cli_frame_scene_arg(o, argc, argv, scene);
    if (ur)
        return ur;
    const rt_cli_frame_args *fa = &p->frame;
    if (o->threads_set)
        return rt_cli_usage("pixel", "--threads has no effect (one pixel runs on one thread)");
    ur = rt_cli_frame_check("pixel", fa);
    if (ur)
        return ur;
    if (!p->have_pixel)
        return rt_cli_usage("pixel", "needs --pixel X,Y");
    if (p->x >= (unsigned long)fa->width || p->y >= (unsigned long)fa->height)
        return rt_cli_usage("pixel", "--pixel %lu,%lu is outside the %dx%d image", p->x, p->y,
                            fa->width, fa->height);
    if (have_sample && sample >= fa->spp)
        return rt_cli_usage("pixel", "--sample %lu: there are %lu samples (0..%lu)", sample, fa->spp,
                            fa->spp - 1);
    p->sample = have_sample ? (long)sample : -1;
    p->log_sample = have_sample ? (unsigned)sample : 0u;
    if (have_bounce && fa->bounces == 0)
        return rt_cli_usage("pixel", "--bounce %lu: with --bounces 0 a path traces no bounce ray", bounce);
    if (have_bounce && bounce >= fa->bounces)
        return rt_cli_usage("pixel", "--bounce %lu: a path has %lu bounce ray%s (0..%lu)", bounce, fa->bounces,
                            fa->bounces == 1 ? "" : "s", fa->bounces - 1);
    p->bounce = have_bounce ? (long)bounce : -1;
    if (p->backend == BACKEND_CPU && (o->gl_platform || o->shader_dir))
        return rt_cli_usage("pixel", "%s has no effect on the cpu backend (give --backend gl or both)",
                            o->gl_platform ? "--gl-platform" : "--shader-dir");
    if (p->backend == BACKEND_BOTH && p->compare)
        return rt_cli_usage("pixel", "--compare needs one backend (cpu or gl), not both");
    return 0;
}

/* ---------------------------------------------------------------- the step log, printed */
/* Where a tree's nodes start for a ray (in that tree's space): with the direction rope order,
 * in the copy of the ray's direction class, as rt_trace_query and rt_walk_mesh index them. */
static uint32_t tree_base(const RtKernelData *kd, unsigned tree, RtRayPre r)
{
    return (tree == RT_TREE_SCENE ? RT_HEADER(kd).scene_node_offset : RT_INSTANCE(kd, tree).node_offset) +
           rt_ray_order_base(kd, r);
}

/* The ray in instance inst's object space, as rt_trace_query prepares it. */
static RtRayPre inst_ray(const RtKernelData *kd, RtRay ray, unsigned inst)
{
    if (RT_INSTANCE(kd, inst).flags & RT_INST_IDENTITY)
        return rt_ray_prepare(ray.org, ray.dir);
    return rt_ray_prepare(rt_w2o(kd, inst, ray.org, true), rt_w2o(kd, inst, ray.dir, false));
}

/* Replaying a log: the box decisions are the logged ones; the slab interval (before the
 * conservative widening) and the triangle results are recomputed with the kernel's own
 * functions on the same inputs, so they are the values the traversal saw. The state is what the
 * traversal carried from step to step: the ray in the current tree's space and the t interval.
 * A log may hold two queries: rt_trace_spawned traces again from just past a hit on the
 * triangle the ray left (spawn.h); the second starts at the scene root again. */
/* --backend gl|both: visits also name their index into the node array (what RT_PERTURB_NODE
 * takes); the CPU's output keeps its fields */
static int g_show_node_index;

typedef struct replay {
    RtRay ray;
    RtRayPre wr, r; /* world space, the current mesh tree's space */
    float tmin, tmax;
    unsigned query; /* 0, or 1 in rt_trace_spawned's second query */
} replay;

static replay replay_start(RtRay ray)
{
    replay rp;
    rp.ray = ray;
    rp.wr = rt_ray_prepare(ray.org, ray.dir);
    rp.r = rp.wr;
    rp.tmin = ray.tmin;
    rp.tmax = ray.tmax;
    rp.query = 0;
    return rp;
}

static void em_slab_inputs(RtRayPre rr, const RtNode *n, vec2 sx, vec2 sy, vec2 sz)
{
    em_vec3("org", rr.org);
    em_vec3("dir", rr.dir);
    em_vec3("inv", rr.inv);
    em_floats("bmin", n->bmin, 3);
    em_floats("bmax", n->bmax, 3);
    float ax[6] = {sx.x, sx.y, sy.x, sy.y, sz.x, sz.y};
    em_floats("slabs", ax, 6);
}

/* Step i of log l: emitted (with every input of the decision when 'inputs') if emit, and the
 * state advanced. Returns 1 for a node visit. */
static int replay_step(const RtKernelData *kd, replay *rp, const steplog *l, size_t i, const char *key, int emit,
                       int inputs)
{
    const step *s = &l->v[i];
    int visit = 0;
    if (s->kind == RT_EV_HIT && !inputs)
        return 0; /* reported with its tri step */
    if (s->tree == RT_TREE_SCENE && s->node == 0u && s->kind <= RT_EV_LEAF && i > 0) {
        rp->tmin = rt_next_float(rp->tmax, true);
        rp->tmax = rp->ray.tmax;
        rp->r = rp->wr;
        rp->query = 1;
    }
    if (emit) {
        em_open(key, 0, 1);
        em_str("tree", s->tree == RT_TREE_SCENE ? "scene" : "mesh");
        if (s->tree != RT_TREE_SCENE)
            em_uint("inst", s->tree);
        em_uint("node", s->node);
    }
    if (s->kind <= RT_EV_LEAF) {
        visit = 1;
        RtRayPre rr = s->tree == RT_TREE_SCENE ? rp->wr : rp->r;
        RtNode n = RT_NODE(kd, tree_base(kd, s->tree, rr) + s->node);
        vec2 sx = rt_slab_axis(n.bmin[0], n.bmax[0], rr.org.x, rr.dir.x, rr.inv.x, rr.zero_axis);
        vec2 sy = rt_slab_axis(n.bmin[1], n.bmax[1], rr.org.y, rr.dir.y, rr.inv.y, rr.zero_axis);
        vec2 sz = rt_slab_axis(n.bmin[2], n.bmax[2], rr.org.z, rr.dir.z, rr.inv.z, rr.zero_axis);
        if (emit) {
            em_str("step", "visit");
            if (rp->query && s->node == 0u && s->tree == RT_TREE_SCENE)
                em_str("query", "again past the hit on the triangle the ray left");
            em_str("kind", n.leaf ? "leaf" : "inner");
            em_str("box", s->kind == RT_EV_MISS ? "miss" : "hit");
            em_float("tnear", rt_maxf(rt_maxf(sx.x, sy.x), sz.x));
            em_float("tfar", rt_minf(rt_minf(sx.y, sy.y), sz.y));
            if (inputs)
                em_float("tmin", rp->tmin);
            em_float("tmax", rp->tmax);
            if (s->kind == RT_EV_MISS)
                em_uint("next", s->extra);
            if (s->kind == RT_EV_LEAF) {
                em_uint("first", s->extra >> RT_LEAF_COUNT_BITS);
                em_uint("count", s->extra & RT_LEAF_COUNT_MASK);
            }
            if (inputs || g_show_node_index)
                em_uint("node_index", tree_base(kd, s->tree, rr) + s->node);
            if (inputs) {
                em_slab_inputs(rr, &n, sx, sy, sz);
            }
        }
    } else if (s->kind == RT_EV_INSTANCE) {
        const RtInstance *in = &RT_INSTANCE(kd, s->extra);
        rp->r = inst_ray(kd, rp->ray, s->extra);
        if (emit) {
            em_str("step", "instance");
            em_uint("enter", s->extra);
            if (in->flags & RT_INST_IDENTITY) {
                em_str("transform", "identity");
            } else {
                em_floats("object_to_world", in->object_to_world, 12);
                em_vec3("object_org", rp->r.org);
                em_vec3("object_dir", rp->r.dir);
                if (rt_v3_tiny(rp->r.dir))
                    em_str("skipped", "direction maps to zero");
            }
            if (in->flags & RT_INST_FLAT)
                em_str("flat", "yes");
        }
    } else if (s->kind == RT_EV_TRI) {
        uint ti = s->extra;
        vec3 v0 = make_vec3(RT_TRI(kd, ti).v0[0], RT_TRI(kd, ti).v0[1], RT_TRI(kd, ti).v0[2]);
        vec3 v1 = make_vec3(RT_TRI(kd, ti).v1[0], RT_TRI(kd, ti).v1[1], RT_TRI(kd, ti).v1[2]);
        vec3 v2 = make_vec3(RT_TRI(kd, ti).v2[0], RT_TRI(kd, ti).v2[1], RT_TRI(kd, ti).v2[2]);
        vec3 tuv = make_vec3(0.0f, 0.0f, 0.0f);
        int accepted = i + 1 < l->n && l->v[i + 1].kind == RT_EV_HIT;
        int hit = rt_intersect_tri(rp->r, v0, v1, v2, rp->tmin, rp->tmax, &tuv);
        if (emit) {
            em_str("step", "tri");
            em_uint("tri", ti);
            em_uint("prim", RT_TRI(kd, ti).prim);
            if (hit) {
                em_float("t", tuv.x);
                em_float("u", tuv.y);
                em_float("v", tuv.z);
                em_str("result", accepted ? "closest so far" : "hit, not closer");
            } else {
                em_str("result", "miss");
            }
            if (inputs) {
                em_vec3("org", rp->r.org);
                em_vec3("dir", rp->r.dir);
                em_vec3("v0", v0);
                em_vec3("v1", v1);
                em_vec3("v2", v2);
                em_float("tmin", rp->tmin);
                em_float("tmax", rp->tmax);
            }
        }
        if (hit && accepted)
            rp->tmax = tuv.x;
    } else if (s->kind == RT_EV_HIT && emit) {
        em_str("step", "hit");
        em_uint("prim", s->extra);
    }
    if (emit && inputs) {
        char where[64];
        snprintf(where, sizeof where, "core/kernels/traverse.h:%u", s->line);
        em_str("source", where);
    }
    if (emit)
        em_close(0);
    return visit;
}

/* What RtTraceStats would have counted for the logged ray (every visit is one slab test). */
static RtTraceStats log_stats(const steplog *l)
{
    RtTraceStats ts = {0, 0, 0, 0};
    for (size_t i = 0; i < l->n; ++i) {
        ts.nodes += l->v[i].kind <= RT_EV_LEAF;
        ts.tris += l->v[i].kind == RT_EV_TRI;
    }
    ts.boxes = ts.nodes;
    return ts;
}

static void em_stats(RtTraceStats ts)
{
    em_open("stats", 0, 1);
    em_uint("nodes", ts.nodes);
    em_uint("boxes", ts.boxes);
    em_uint("tris", ts.tris);
    em_close(0);
}

/* The whole log, as the steps array. Returns the number of node visits (miss + inner + leaf). */
static unsigned print_steps(const RtKernelData *kd, const steplog *l)
{
    replay rp = replay_start(l->ray);
    unsigned visits = 0;
    em_open("steps", 1, 0);
    for (size_t i = 0; i < l->n; ++i)
        visits += (unsigned)replay_step(kd, &rp, l, i, NULL, 1, 0);
    em_close(1);
    return visits;
}

/* --bounce B: the ray leaving vertex B of the chosen path, its hit and its steps. */
static void em_bounce(const RtKernelData *kd, const pixel_opts *p, const steplog *l)
{
    em_open("bounce", 0, 0);
    em_uint("sample", p->log_sample);
    em_uint("vertex", (unsigned)p->bounce);
    if (!l->traced) {
        em_str("note", "the path ended before this vertex: no ray");
    } else {
        em_ray("ray", l->ray);
        em_hit("hit", l->hit);
        em_stats(log_stats(l));
        if (p->steps)
            em_uint("step_nodes", print_steps(kd, l));
    }
    em_close(0);
}

/* ---------------------------------------------------------------- the pixel's neighbourhood */
typedef struct images {
    RtGBufferTexel *gbuf;
    vec4 *lowres, *rows, *upsampled;
} images;

/* Low-res indices an upsampling output at full-res coordinate t reads (upsample.h: |t - i s| <=
 * max(radius, scale)); a superset by at most one index, which is harmless: it is computed
 * exactly like the rest. */
static void window(const RtFrame *f, uint32_t t, uint32_t n, uint32_t *lo, uint32_t *hi)
{
    uint32_t win = f->radius > f->scale ? f->radius : f->scale;
    *lo = t > win ? (t - win) / f->scale : 0u;
    *hi = (t + win) / f->scale;
    if (*hi > n - 1u)
        *hi = n - 1u;
}

static void gbuffer_at(const RtKernelData *kd, const RtFrame *f, images *im, uint32_t x, uint32_t y)
{
    im->gbuf[(size_t)y * f->width + x] = rt_gbuffer_pixel(kd, *f, x, y);
}

static void em_texel(const RtGBufferTexel *g)
{
    em_open("gbuffer", 0, 0);
    if (g->inst == RT_INVALID_ID) {
        em_str("hit", "miss");
        em_float("depth", g->depth);
        em_floats("emission", g->emission, 3);
    } else {
        em_float("depth", g->depth);
        em_floats("pos", g->pos, 3);
        em_floats("ng", g->ng, 3);
        em_floats("ns", g->ns, 3);
        em_floats("albedo", g->albedo, 3);
        em_float("metallic", g->metallic);
        em_float("roughness", g->roughness);
        em_floats("emission", g->emission, 3);
        em_uint("inst", g->inst);
        em_uint("prim", g->prim);
        em_float("bary_u", g->bary_u);
        em_float("bary_v", g->bary_v);
    }
    em_close(0);
}

/* The taps of one upsampling output, as rt_upsample_1d weighs them (rows: output (t, line) of
 * the rows pass; cols: output (line, t) of the columns pass): per sample its distance, the
 * spatial and range terms (joint-bilateral; bilinear: the tent weight alone) and the weight, or
 * why it has none. The images it reads are the ones the passes above filled. */
static void em_taps(const RtKernelData *kd, const RtFrame *f, int rows, uint32_t t, uint32_t line)
{
    const uint32_t n = rows ? f->lo_width : f->lo_height;
    const uint32_t gx = rows ? t : line, gy = rows ? line * f->scale : t;
    const RtGBufferTexel p = RT_GBUF(kd, gy * f->width + gx);
    const uint32_t win = rt_maxu(f->radius, f->scale);
    const uint32_t i_lo = t > win ? (t - win + f->scale - 1u) / f->scale : 0u;
    const uint32_t i_hi = rt_minu((t + win) / f->scale, n - 1u);
    /* a valid sample at d = 0 is the value alone (the kernel returns it): show only that one */
    int exact = 0;
    for (uint32_t i = i_lo; i <= i_hi; ++i) {
        const uint32_t pos = i * f->scale;
        const vec4 smp = rows ? RT_LOWRES(kd, line * f->lo_width + i) : RT_ROWS(kd, i * f->width + line);
        const RtGBufferTexel q = rows ? RT_GBUF(kd, gy * f->width + pos) : RT_GBUF(kd, pos * f->width + gx);
        exact |= pos == t && smp.w > 0.0f && rt_gbuf_is_hit(q);
    }
    for (uint32_t i = i_lo; rt_gbuf_is_hit(p) && i <= i_hi; ++i) {
        const uint32_t pos = i * f->scale, d = pos > t ? pos - t : t - pos;
        const vec4 smp = rows ? RT_LOWRES(kd, line * f->lo_width + i) : RT_ROWS(kd, i * f->width + line);
        const RtGBufferTexel q = rows ? RT_GBUF(kd, gy * f->width + pos) : RT_GBUF(kd, pos * f->width + gx);
        if (exact && d != 0u)
            continue;
        em_open(NULL, 0, 1);
        em_str("pass", rows ? "rows" : "cols");
        em_uint(rows ? "x" : "y", t);
        em_uint(rows ? "ly" : "x", line);
        em_uint(rows ? "lx" : "ly", i);
        em_uint("d", d);
        if (!(smp.w > 0.0f) || !rt_gbuf_is_hit(q)) {
            em_str("weight", "none (invalid sample)");
        } else if (d == 0u) {
            em_str("weight", "the value itself (d = 0; no other sample counts)");
        } else if (f->upsample == RT_UPSAMPLE_JOINT_BILATERAL) {
            em_float("spatial", d <= f->radius ? rt_upsample_spatial(*f, d) : 0.0f);
            em_float("range", rt_upsample_range(*f, p, q));
            em_float("weight", rt_upsample_weight(*f, p, q, d));
        } else {
            em_float("weight", rt_upsample_weight(*f, p, q, d));
        }
        em_close(0);
    }
}

/* Everything after the parse: the pixel's passes, printed. Returns the composed colour. */
static vec4 explain(const RtKernelData *kd0, const RtRenderData *view, const RtFrame *f,
                    const pixel_opts *p, images *im, rt_status *st)
{
    const uint32_t x = (uint32_t)p->x, y = (uint32_t)p->y, s = f->scale;
    RtRenderData rd = *view;
    rd.gbuf = im->gbuf;
    rd.lowres = im->lowres;
    rd.rows = im->rows;
    rd.upsampled = im->upsampled;
    RtKernelData k = *kd0;
    k.render = &rd;
    const RtKernelData *kd = &k;

    /* primary ray: traced once more with the log on (the G-buffer kernel below traces it again) */
    RtRay ray = rt_camera_ray(*f, x, y);
    RtTraceStats ts = {0, 0, 0, 0};
    steplog *pl = &g_cap.logs[0];
    g_cap.cur = 0;
    RtHit hit = rt_trace_closest(kd, ray, &ts);
    g_cap.cur = -1;
    pl->traced = 1;
    pl->ray = ray;
    pl->hit = hit;
    if (g_cap.oom) {
        *st = rt_fail(RT_ERR_RUNTIME, "pixel: out of memory for the step log");
        return make_vec4(0, 0, 0, 0);
    }
    em_open("primary", 0, 0);
    em_ray("ray", ray);
    em_hit("hit", hit);
    em_stats(ts);
    if (p->steps) {
        unsigned visits = print_steps(kd, pl);
        em_uint("step_nodes", visits);
        if (visits != ts.nodes)
            *st = rt_fail(RT_ERR_RUNTIME, "pixel: the step log has %u node visits, the stats %u",
                          visits, ts.nodes);
    }
    em_close(0);

    /* the G-buffer texels, low-res pixels and row-pass pixels the result depends on */
    uint32_t lx0 = x / s, lx1 = x / s, ly0 = y / s, ly1 = y / s;
    if (s > 1u) {
        window(f, x, f->lo_width, &lx0, &lx1);
        window(f, y, f->lo_height, &ly0, &ly1);
    }
    gbuffer_at(kd, f, im, x, y);
    for (uint32_t ly = ly0; ly <= ly1; ++ly) {
        gbuffer_at(kd, f, im, x, ly * s);
        for (uint32_t lx = lx0; lx <= lx1; ++lx)
            gbuffer_at(kd, f, im, lx * s, ly * s);
    }
    const RtGBufferTexel *g = &im->gbuf[(size_t)y * f->width + x];
    em_texel(g);

    /* indirect: the low-res pixel that continues (x, y), with its paths logged */
    const uint32_t lxp = x / s, lyp = y / s;
    const uint32_t sx = lxp * s < f->width ? lxp * s : f->width - 1u;
    const uint32_t sy = lyp * s < f->height ? lyp * s : f->height - 1u;
    const RtGBufferTexel *gs = &im->gbuf[(size_t)sy * f->width + sx];
    em_open("indirect", 0, 0);
    em_pair("lowres_pixel", lxp, lyp);
    em_pair("continues", sx, sy);
    if (gs->inst == RT_INVALID_ID)
        em_str("note", "its primary ray missed: no paths, value 0 (w = 0)");
    else if (rt_retrace_skips_sample(*f, *gs))
        em_str("note", "glossy, with --upsample retrace: no paths here (w = 0), the re-trace pass traces its pixels");
    else if (f->bounces == 0u)
        em_str("note", "--bounces 0: no paths, value (0, 0, 0, 1)");
    em_open("samples", 1, 0);
    g_path.on = 1;
    g_path.only = p->sample;
    vec4 ind = rt_indirect_pixel(kd, *f, lxp, lyp);
    g_path.on = 0;
    em_close(1);
    im->lowres[(size_t)lyp * f->lo_width + lxp] = ind;
    em_vec4("value", ind);
    em_close(0);
    if (g_cap.oom) {
        *st = rt_fail(RT_ERR_RUNTIME, "pixel: out of memory for the step log");
        return make_vec4(0, 0, 0, 0);
    }
    if (p->bounce >= 0)
        em_bounce(kd, p, &g_cap.logs[1 + p->bounce]);
    for (uint32_t ly = ly0; ly <= ly1; ++ly)
        for (uint32_t lx = lx0; lx <= lx1; ++lx)
            if (lx != lxp || ly != lyp)
                im->lowres[(size_t)ly * f->lo_width + lx] = rt_indirect_pixel(kd, *f, lx, ly);

    em_open("upsample", 0, 0);
    if (s == 1u) {
        em_str("mode", "none (scale 1: the indirect value itself)");
    } else {
        em_str("mode", rt_cli_upsample_names[f->upsample]);
        em_open("lowres", 1, 0);
        for (uint32_t ly = ly0; ly <= ly1; ++ly)
            for (uint32_t lx = lx0; lx <= lx1; ++lx) {
                em_open(NULL, 0, 1);
                em_uint("lx", lx);
                em_uint("ly", ly);
                em_vec4("value", im->lowres[(size_t)ly * f->lo_width + lx]);
                em_close(0);
            }
        em_close(1);
        em_open("rows", 1, 0);
        for (uint32_t ly = ly0; ly <= ly1; ++ly) {
            vec4 v = rt_upsample_rows_pixel(kd, *f, x, ly);
            im->rows[(size_t)ly * f->width + x] = v;
            em_open(NULL, 0, 1);
            em_uint("x", x);
            em_uint("ly", ly);
            em_vec4("value", v);
            em_close(0);
        }
        em_close(1);
        im->upsampled[(size_t)y * f->width + x] = rt_upsample_cols_pixel(kd, *f, x, y);
        if (f->upsample != RT_UPSAMPLE_NEAREST) {
            em_open("weights", 1, 0);
            for (uint32_t ly = ly0; ly <= ly1; ++ly)
                em_taps(kd, f, 1, x, ly);
            em_taps(kd, f, 0, y, x);
            em_close(1);
        }
        if (rt_retrace_needed(kd, *f, x, y)) {
            em_vec4("interpolated", im->upsampled[(size_t)y * f->width + x]);
            em_str("retrace", "yes: too few low-res samples of the cell agree with the guide; the value is "
                   "the full-resolution path trace of retrace_samples (spp / scale^2 paths)");
            em_open("retrace_samples", 1, 0);
            g_path.on = 1;
            g_path.cap = 0; /* --bounce and --steps stay the indirect pass's */
            g_path.only = p->sample;
            im->upsampled[(size_t)y * f->width + x] = rt_retrace_pixel(kd, *f, x, y);
            g_path.on = 0;
            g_path.cap = 1;
            em_close(1);
        }
    }
    em_vec4("value", im->upsampled[(size_t)y * f->width + x]);
    em_close(0);

    vec4 c = rt_compose_pixel(kd, *f, x, y);
    em_vec4("compose", c);
    return c;
}

#ifdef RT_HAVE_GL
/* here, not at the top: it includes traverse.h, which must see this file's RT_TRACE_EVENT first */
#include "backend_gl/rt_gl_debug.h"

/* A GL traversal log holds this many events at most (4 MiB); more is an error, never a cut log. */
#define GL_LOG_CAP (1u << 18)

/* The frame on GL through the step-log variant, for npix pixels: logs[j * nlogs] the camera ray
 * of pixel j, logs[j * nlogs + 1 + b] the ray leaving vertex b of path 'sample' of its low-res
 * pixel; img the pass images (of the first render; every render is the same frame). */
static rt_status run_gl(const rt_cli_opts *o, const rt_accel *accel, const rt_render_data *rd, const RtFrame *f,
                        const uint32_t (*px)[2], unsigned npix, unsigned sample, steplog *logs, unsigned nlogs,
                        rt_cpu_images *img)
{
    const unsigned n = npix * nlogs;
    rt_gl_debug_target *t = calloc(n, sizeof *t);
    rt_gl_debug_log *gl = calloc(n, sizeof *gl);
    if (!t || !gl) {
        free(t);
        free(gl);
        return rt_fail(RT_ERR_RUNTIME, "pixel: out of memory for %u GL logs", n);
    }
    for (unsigned i = 0; i < n; ++i) {
        const unsigned j = i / nlogs, b = i % nlogs;
        t[i].pass = b == 0 ? RT_PASS_GBUFFER : RT_PASS_INDIRECT;
        t[i].x = b == 0 ? px[j][0] : px[j][0] / f->scale;
        t[i].y = b == 0 ? px[j][1] : px[j][1] / f->scale;
        t[i].sample = sample;
        t[i].bounce = b == 0 ? 0u : b - 1u;
    }
    rt_gl_render_run run = {(rt_gl_platform)o->gl_platform, 1u, 0u, o->quiet, 0};
    rt_status st = rt_gl_debug_run(&run, accel, rd, f, t, n, GL_LOG_CAP, gl, img);
    for (unsigned i = 0; i < n && st == RT_OK; ++i) {
        const unsigned j = i / nlogs, b = i % nlogs;
        if (gl[i].count > gl[i].stored)
            st = rt_fail(RT_ERR_RUNTIME, "pixel: the GL step log of %s overflowed: %u events, room for %u",
                         b ? "a bounce ray" : "the primary ray", gl[i].count, gl[i].stored);
        else if (!gl[i].found)
            st = rt_fail(RT_ERR_RUNTIME, "pixel: the GL %s pass never ran the logged invocation",
                         b ? "indirect" : "G-buffer");
        for (uint32_t k = 0; k < gl[i].stored && st == RT_OK; ++k)
            if (log_push(&logs[i], (step){gl[i].ev[k][0] & 0xFFu, gl[i].ev[k][1], gl[i].ev[k][2], gl[i].ev[k][3],
                                          gl[i].ev[k][0] >> 8}))
                st = rt_fail(RT_ERR_RUNTIME, "pixel: out of memory for the step log");
        logs[i].traced = b == 0 || gl[i].traced;
        logs[i].ray = b == 0 ? rt_camera_ray(*f, px[j][0], px[j][1]) : gl[i].ray;
        logs[i].hit = b == 0 ? rt_gbuffer_hit(img->gbuf[(size_t)px[j][1] * f->width + px[j][0]]) : gl[i].hit;
    }
    for (unsigned i = 0; i < n; ++i)
        rt_gl_debug_log_free(&gl[i]);
    free(t);
    free(gl);
    return st;
}

/* --backend gl: what GL computed for the pixel, in the CPU's format (the sections GL has). */
static vec4 explain_gl(const RtKernelData *kd, const RtFrame *f, const pixel_opts *p, const steplog *logs,
                       const rt_cpu_images *img)
{
    const size_t xy = (size_t)p->y * f->width + p->x;
    em_open("primary", 0, 0);
    em_ray("ray", logs[0].ray);
    em_hit("hit", logs[0].hit);
    em_stats(log_stats(&logs[0]));
    if (p->steps)
        em_uint("step_nodes", print_steps(kd, &logs[0]));
    em_close(0);
    em_texel(&img->gbuf[xy]);
    const uint32_t lxp = (uint32_t)p->x / f->scale, lyp = (uint32_t)p->y / f->scale;
    em_open("indirect", 0, 0);
    em_pair("lowres_pixel", lxp, lyp);
    em_vec4("value", img->lowres[(size_t)lyp * f->lo_width + lxp]);
    em_close(0);
    if (p->bounce >= 0)
        em_bounce(kd, p, &logs[1 + p->bounce]);
    em_open("upsample", 0, 0);
    em_vec4("value", img->upsampled[xy]);
    em_close(0);
    em_vec4("compose", img->color[xy]);
    return img->color[xy];
}

/* One log of both backends: "identical", or the first differing event with both sides' state. */
static int compare_log(const RtKernelData *kd, const char *key, const steplog *c, const steplog *g)
{
    size_t k = 0;
    while (k < c->n && k < g->n && c->v[k].kind == g->v[k].kind && c->v[k].tree == g->v[k].tree &&
           c->v[k].node == g->v[k].node && c->v[k].extra == g->v[k].extra)
        ++k;
    const int rays = c->traced == g->traced && (!c->traced || !memcmp(&c->ray, &g->ray, sizeof c->ray));
    const int hits = !c->traced || !memcmp(&c->hit, &g->hit, sizeof c->hit);
    em_open(key, 0, 0);
    if (k == c->n && k == g->n && rays && hits) {
        em_str("result", "identical");
        em_uint("events", (unsigned)k);
        em_close(0);
        return 0;
    }
    em_str("result", "DIFFERENT");
    if (c->traced != g->traced) {
        /* an earlier difference (the primary hit, a bounce) ended one side's path first */
        em_str(c->traced ? "gl" : "cpu", "no ray: the path ended before this vertex");
        em_close(0);
        return 1;
    }
    if (!rays) {
        em_str("first", "the ray itself");
        em_ray("cpu_ray", c->ray);
        em_ray("gl_ray", g->ray);
    }
    if (k < c->n || k < g->n) {
        em_uint("event", (unsigned)k);
        const steplog *side[2] = {c, g};
        const char *name[2] = {"cpu", "gl"};
        for (int i = 0; i < 2; ++i) {
            if (k >= side[i]->n) {
                char what[64];
                snprintf(what, sizeof what, "the log ends (%zu events)", side[i]->n);
                em_str(name[i], what);
                continue;
            }
            replay rp = replay_start(side[i]->ray);
            for (size_t j = 0; j < k; ++j)
                replay_step(kd, &rp, side[i], j, NULL, 0, 0);
            replay_step(kd, &rp, side[i], k, name[i], 1, 1);
        }
    }
    em_hit("cpu_hit", c->hit);
    em_hit("gl_hit", g->hit);
    em_close(0);
    return 1;
}

/* The pixel's values on both: the G-buffer texel, its low-res indirect, upsampled, composed. */
static int compare_values(const RtFrame *f, const pixel_opts *p, const images *im, vec4 cpu_color,
                          const rt_cpu_images *img)
{
    const size_t xy = (size_t)p->y * f->width + p->x;
    const size_t lo = (size_t)(p->y / f->scale) * f->lo_width + p->x / f->scale;
    const char *names[4] = {"gbuffer", "indirect", "upsample", "compose"};
    const void *cv[4] = {&im->gbuf[xy], &im->lowres[lo], &im->upsampled[xy], &cpu_color};
    const void *gv[4] = {&img->gbuf[xy], &img->lowres[lo], &img->upsampled[xy], &img->color[xy]};
    const size_t sz[4] = {sizeof(RtGBufferTexel), sizeof(vec4), sizeof(vec4), sizeof(vec4)};
    int differ = 0;
    em_open("values", 0, 1);
    for (int i = 0; i < 4; ++i) {
        int d = memcmp(cv[i], gv[i], sz[i]) != 0;
        differ |= d;
        em_str(names[i], d ? "DIFFERENT" : "identical");
    }
    em_close(0);
    return differ;
}

/* --backend both for pixel p: the CPU's explanation is computed for its logs and values (its text
 * dropped) and compared with GL's logs gl[0 .. g_cap.nlogs) and images. Returns 1 if they differ. */
static int both_pixel(const RtKernelData *kd, const RtRenderData *view, const RtFrame *f, const pixel_opts *p,
                      images *im, const steplog *gl, const rt_cpu_images *img, rt_status *st)
{
    for (unsigned i = 0; i < g_cap.nlogs; ++i) { /* the pixel before's ray must not stay "traced" */
        g_cap.logs[i].n = 0;
        g_cap.logs[i].traced = 0;
    }
    emitter shown = g_em;
    memset(&g_em, 0, sizeof g_em);
    g_em.json = shown.json;
    em_open(NULL, 0, 0);
    vec4 c = explain(kd, view, f, p, im, st);
    rt_json_free(&g_em.j);
    g_em = shown;
    if (*st != RT_OK)
        return 0;
    int differ = compare_log(kd, "primary", &g_cap.logs[0], &gl[0]);
    em_open("bounces", 1, 0);
    for (unsigned b = 1; b < g_cap.nlogs; ++b) {
        em_open(NULL, 0, 0);
        em_uint("sample", p->log_sample);
        em_uint("vertex", b - 1u);
        differ |= compare_log(kd, "log", &g_cap.logs[b], &gl[b]);
        em_close(0);
    }
    em_close(1);
    differ |= compare_values(f, p, im, c, img);
    em_str("result", differ ? "DIFFERENT" : "identical");
    return differ;
}

int rt_pixel_both(const rt_cli_opts *o, const rt_accel *accel, const rt_render_data *rd, const RtFrame *f,
                  const uint32_t (*px)[2], unsigned npix, unsigned sample, rt_cpu_images *gl_images,
                  rt_status *st)
{
    pixel_opts p;
    memset(&p, 0, sizeof p);
    p.sample = -1;
    p.bounce = -1;
    p.log_sample = sample;
    p.backend = BACKEND_BOTH;
    const size_t full = (size_t)f->width * f->height;
    images im = {0};
    im.gbuf = calloc(full, sizeof *im.gbuf);
    im.lowres = calloc((size_t)f->lo_width * f->lo_height, sizeof *im.lowres);
    im.rows = f->scale > 1u ? calloc((size_t)f->width * f->lo_height, sizeof *im.rows) : NULL;
    im.upsampled = f->scale > 1u ? calloc(full, sizeof *im.upsampled) : im.lowres;
    g_cap.nlogs = 1u + f->bounces;
    g_cap.sample = sample;
    g_cap.logs = calloc(g_cap.nlogs, sizeof *g_cap.logs);
    steplog *gl = calloc((size_t)npix * g_cap.nlogs, sizeof *gl);
    *st = RT_OK;
    if (!im.gbuf || !im.lowres || !im.upsampled || (f->scale > 1u && !im.rows) || !g_cap.logs || !gl)
        *st = rt_fail(RT_ERR_RUNTIME, "compare: out of memory for a %ux%u frame", f->width, f->height);
    if (*st == RT_OK)
        *st = run_gl(o, accel, rd, f, px, npix, sample, gl, g_cap.nlogs, gl_images);
    int differ = 0;
    RtRenderData view = rt_render_data_view(rd);
    RtKernelData kd = rt_accel_kernel_data(accel);
    for (unsigned j = 0; j < npix && *st == RT_OK; ++j) {
        p.x = px[j][0];
        p.y = px[j][1];
        memset(&g_em, 0, sizeof g_em);
        em_open(NULL, 0, 0);
        em_pair("pixel", px[j][0], px[j][1]);
        differ |= both_pixel(&kd, &view, f, &p, &im, gl + (size_t)j * g_cap.nlogs, gl_images, st);
        em_close(0);
        if (*st == RT_OK && g_em.j.oom)
            *st = rt_fail(RT_ERR_RUNTIME, "compare: out of memory for the output");
        if (*st == RT_OK)
            printf("%s\n", g_em.j.buf + (g_em.j.buf[0] == '\n'));
        rt_json_free(&g_em.j);
    }
    for (unsigned i = 0; i < g_cap.nlogs; ++i)
        free(g_cap.logs[i].v);
    for (size_t i = 0; gl && i < (size_t)npix * g_cap.nlogs; ++i)
        free(gl[i].v);
    free(g_cap.logs);
    g_cap.logs = NULL;
    g_cap.nlogs = 0;
    free(gl);
    if (im.upsampled != im.lowres)
        free(im.upsampled);
    free(im.gbuf);
    free(im.lowres);
    free(im.rows);
    return differ;
}
#endif

static void config_json(rt_json *j, const char *scene, const rt_cli_opts *o, const pixel_opts *p,
                        const RtFrame *f, const rt_cli_frame_info *info)
{
    rt_json_printf(j, "{\"scene\": ");
    rt_json_string(j, scene);
    rt_json_printf(j,
                   ", \"pixel\": [%lu, %lu], \"width\": %u, \"height\": %u, \"spp\": %u, "
                   "\"bounces\": %u, \"indirect_scale\": %u, \"upsample\": \"%s\", \"seed\": %u, "
                   "\"sample\": %ld",
                   p->x, p->y, f->width, f->height, f->spp, f->bounces, f->scale,
                   rt_cli_upsample_names[f->upsample], f->seed, p->sample);
    rt_cli_frame_info_json(j, f, info);
    if (p->bounce >= 0)
        rt_json_printf(j, ", \"bounce\": %ld", p->bounce);
    if (p->backend != BACKEND_CPU)
        rt_json_printf(j, ", \"backend\": \"%s\", \"rope_order\": \"%s\"", p->backend == BACKEND_GL ? "gl" : "both",
                       o->accel.rope_order == RT_ROPE_FIXED       ? "fixed"
                       : o->accel.rope_order == RT_ROPE_DIRECTION ? "direction"
                                                                  : "area");
    rt_json_printf(j, ", \"builder\": \"%s\", \"max_leaf\": %u, \"flatten\": %d}",
                   rt_builder_name(o->accel.build.builder), rt_build_desc_defaults(o->accel.build).max_leaf,
                   (int)o->accel.flatten);
}

#ifdef RT_HAVE_EXR
/* The EXR's R, G, B at (x, y) against c, bit for bit: *equal. */
static rt_status compare_exr(const char *path, const RtFrame *f, const pixel_opts *p, vec4 c,
                             int *equal)
{
    float *rgb = NULL;
    uint32_t w, h;
    rt_status st = rt_exr_read_rgb(path, &rgb, &w, &h);
    if (st != RT_OK)
        return st;
    if (w != f->width || h != f->height) {
        free(rgb);
        return rt_fail(RT_ERR_INPUT, "%s: %ux%u, but --size is %ux%u", path, w, h, f->width,
                       f->height);
    }
    const float *e = rgb + 3 * ((size_t)p->y * w + p->x);
    float mine[3] = {c.x, c.y, c.z};
    *equal = memcmp(e, mine, sizeof mine) == 0;
    em_open("compare", 0, 0);
    em_str("file", path);
    em_floats("exr", e, 3);
    em_str("result", *equal ? "equal" : "DIFFERENT");
    em_close(0);
    free(rgb);
    return RT_OK;
}
#endif


static int pixel_run(int argc, char **argv)
{
    rt_cli_opts o;
    rt_cli_opts_init(&o, "pixel");
    pixel_opts p = {.sample = -1, .bounce = -1};
    rt_cli_frame_args_init(&p.frame);
    const char *scene_path = NULL;
    int pr = parse_args(argc, argv, &o, &p, &scene_path);
    if (pr < 0) {
        rt_help_pixel(stdout);
        return RT_EXIT_OK;
    }
    if (pr > 0)
        return pr;
    rt_cli_default_rope_order(&o, p.backend != BACKEND_CPU);
    g_show_node_index = p.backend != BACKEND_CPU;
    if (p.backend != BACKEND_CPU && (pr = rt_cli_choose_shaders(&o)) != 0)
        return pr;

    rt_scene *scene = NULL;
    rt_accel *accel = NULL;
    rt_render_data *rdata = NULL;
    images im = {0};
    rt_json cfg = {0};
    int differ = 0, backends_differ = 0;
    steplog *gl_logs = NULL;
#ifdef RT_HAVE_GL
    rt_cpu_images gl_img = {0};
#endif
    RtFrame frame;
    rt_cli_frame_info info;
    rt_status st = rt_cli_load_accel(&o, scene_path, &scene, &accel, &rdata, NULL);
    if (st == RT_OK)
        st = rt_cli_frame_make(&p.frame, scene_path, scene, &frame, &info);
    if (st == RT_OK)
        st = rt_cli_frame_nee(&p.frame, scene, rdata, &frame);
    if (st == RT_OK) {
        frame.tile_x0 = 0; /* absolute pixel coordinates, as the CPU backend passes them */
        frame.tile_y0 = 0;
        size_t full = (size_t)frame.width * frame.height;
        im.gbuf = calloc(full, sizeof *im.gbuf);
        im.lowres = calloc((size_t)frame.lo_width * frame.lo_height, sizeof *im.lowres);
        im.rows = frame.scale > 1u ? calloc((size_t)frame.width * frame.lo_height, sizeof *im.rows) : NULL;
        im.upsampled = frame.scale > 1u ? calloc(full, sizeof *im.upsampled) : im.lowres;
        g_cap.nlogs = 1u + (p.bounce >= 0 || p.backend == BACKEND_BOTH ? frame.bounces : 0u);
        g_cap.sample = p.log_sample;
        g_cap.logs = calloc(g_cap.nlogs, sizeof *g_cap.logs);
        gl_logs = calloc(g_cap.nlogs, sizeof *gl_logs);
        if (!im.gbuf || !im.lowres || !im.upsampled || (frame.scale > 1u && !im.rows) || !g_cap.logs || !gl_logs)
            st = rt_fail(RT_ERR_RUNTIME, "pixel: out of memory for a %ux%u frame", frame.width,
                         frame.height);
    }
#ifdef RT_HAVE_GL
    if (st == RT_OK && p.backend != BACKEND_CPU)
    {
        const uint32_t px[1][2] = {{(uint32_t)p.x, (uint32_t)p.y}};
        st = run_gl(&o, accel, rdata, &frame, px, 1, p.log_sample, gl_logs, g_cap.nlogs, &gl_img);
    }
#endif
    if (st == RT_OK) {
        g_em.json = p.json;
        em_open(NULL, 0, 0);
        em_pair("pixel", (unsigned)p.x, (unsigned)p.y);
        em_str("scene", scene_path);
        config_json(&cfg, scene_path, &o, &p, &frame, &info);
        if (!p.json) {
            em_sep("configuration");
            rt_json_printf(&g_em.j, "%ux%u, %u spp, %u bounces, scale %u, %s, seed %u", frame.width,
                           frame.height, frame.spp, frame.bounces, frame.scale,
                           rt_cli_upsample_names[frame.upsample], frame.seed);
        }
        if (p.backend != BACKEND_CPU)
            em_str("backend", p.backend == BACKEND_GL ? "gl" : "both (cpu and gl)");
        RtRenderData view = rt_render_data_view(rdata);
        RtKernelData kd = rt_accel_kernel_data(accel);
        vec4 c = make_vec4(0.0f, 0.0f, 0.0f, 0.0f);
        if (p.backend == BACKEND_CPU) {
            c = explain(&kd, &view, &frame, &p, &im, &st);
        }
#ifdef RT_HAVE_GL
        else if (p.backend == BACKEND_GL) {
            c = explain_gl(&kd, &frame, &p, gl_logs, &gl_img);
        } else {
            backends_differ = both_pixel(&kd, &view, &frame, &p, &im, gl_logs, &gl_img, &st);
        }
#endif
#ifdef RT_HAVE_EXR
        if (st == RT_OK && p.compare) {
            int eq = 0;
            st = compare_exr(p.compare, &frame, &p, c, &eq);
            differ = !eq;
        }
#else
        (void)c;
#endif
        if (p.json && st == RT_OK) {
            em_sep(NULL);
            rt_json_run_record(&g_em.j, "pixel", 1, &cfg);
        }
        em_close(0);
        if (st == RT_OK && (g_em.j.oom || cfg.oom))
            st = rt_fail(RT_ERR_RUNTIME, "pixel: out of memory for the output");
        if (st == RT_OK)
            printf("%s\n", g_em.j.buf + (!p.json && g_em.j.buf[0] == '\n'));
    }
    rt_json_free(&g_em.j);
    rt_json_free(&cfg);
    for (unsigned i = 0; i < g_cap.nlogs; ++i) {
        free(g_cap.logs[i].v);
        if (gl_logs)
            free(gl_logs[i].v);
    }
    free(g_cap.logs);
    free(gl_logs);
#ifdef RT_HAVE_GL
    rt_cpu_images_free(&gl_img);
#endif
    if (im.upsampled != im.lowres)
        free(im.upsampled);
    free(im.gbuf);
    free(im.lowres);
    free(im.rows);
    rt_render_data_release(rdata);
    rt_accel_release(accel);
    rt_scene_release(scene);
    if (st != RT_OK)
        return rt_cli_fail(st);
    if (differ) {
        fprintf(stderr, "ropetrace: pixel: (%lu, %lu) differs from %s\n", p.x, p.y, p.compare);
        return RT_EXIT_RUNTIME;
    }
    if (backends_differ) {
        fprintf(stderr, "ropetrace: pixel: (%lu, %lu) differs between the cpu and gl backends\n", p.x, p.y);
        return RT_EXIT_RUNTIME;
    }
    return RT_EXIT_OK;
}

int rt_cmd_pixel(int argc, char **argv)
{
#ifdef RT_HAVE_EXR
    const char *from = rt_pixel_from_path(argc, argv);
    if (from && !*from)
        return rt_cli_usage("pixel", "--from needs a FILE.exr written by render");
    if (from) {
        int fargc = 0;
        char **fargv = NULL;
        rt_status fs = rt_pixel_from_exr(from, argc, argv, &fargc, &fargv);
        int rc = fs == RT_OK ? pixel_run(fargc, fargv) : rt_cli_fail(fs);
        rt_pixel_from_free(fargv);
        return rc;
    }
#endif
    return pixel_run(argc, argv);
}
