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
#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------- traversal step log */
typedef struct step {
    unsigned kind, tree, node, extra;
} step;
static struct {
    int on;
    step *v;
    size_t n, cap;
    int oom;
} g_steps;

static void steps_push(unsigned kind, unsigned tree, unsigned node, unsigned extra)
{
    if (!g_steps.on || g_steps.oom)
        return;
    if (g_steps.n == g_steps.cap) {
        size_t cap = g_steps.cap ? 2 * g_steps.cap : 256;
        step *v = realloc(g_steps.v, cap * sizeof *v);
        if (!v) {
            g_steps.oom = 1;
            return;
        }
        g_steps.v = v;
        g_steps.cap = cap;
    }
    g_steps.v[g_steps.n++] = (step){kind, tree, node, extra};
}

#define RT_TRACE_EVENT(kind, tree, node, extra) steps_push(kind, tree, node, extra)
#include "core/kernels/traverse.h"
#include "core/kernels/material.h"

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
} g_path = {0, -1, -1, 0};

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
enum { OPT_PIXEL = RT_OPT_FIRST_FRAME_LOCAL, OPT_SAMPLE, OPT_JSON, OPT_STEPS, OPT_COMPARE };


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
            "  --upsample MODE       scale 2, 4 only: nearest | bilinear | joint-bilateral (default)\n"
            "                        | retrace\n"
            "  --seed S              random seed (default 0)\n"
            "  --sample K            print only indirect sample K (all are still computed)\n"
            RT_CLI_CAMERA_HELP
            "  --env R,G,B           uniform environment radiance (default as render's: black\n"
            "                        with an emitter, else 1,1,1 with a warning)\n"
            "  --nee                 next-event estimation: sample the emissive triangles at every\n"
            "                        bounce, MIS-weighted against the BSDF samples (power\n"
            "                        heuristic); no effect on a scene without emitters\n"
            "  --steps               the traversal step log of the primary ray\n"
            "  --json                one JSON object (with the run record) instead of text\n"
            "  --compare FILE.exr    compare the composed value with pixel (X, Y) of a render's\n"
            "                        EXR bit for bit; exit 1 if they differ\n" RT_CLI_ACCEL_HELP RT_CLI_ANIM_HELP
                RT_CLI_BASIC_HELP);
}

typedef struct pixel_opts {
    rt_cli_frame_args frame; /* render's options and defaults */
    unsigned long x, y;
    int have_pixel;
    long sample;
    int json, steps;
    const char *compare;
} pixel_opts;

static int parse_pixel(const char *s, unsigned long *x, unsigned long *y)
{
    const char *comma = strchr(s, ',');
    char buf[64];
    size_t n = comma ? (size_t)(comma - s) : 0;
    if (!comma || n == 0 || n >= sizeof buf || !isdigit((unsigned char)s[0]) ||
        !isdigit((unsigned char)comma[1]))
        return rt_cli_usage("pixel", "--pixel: '%s' is not X,Y", s);
    memcpy(buf, s, n);
    buf[n] = 0;
    if (rt_cli_parse_uint("pixel", "--pixel X", buf, 0, RT_FRAME_MAX_SIZE, x) ||
        rt_cli_parse_uint("pixel", "--pixel Y", comma + 1, 0, RT_FRAME_MAX_SIZE, y))
        return RT_EXIT_USAGE;
    return 0;
}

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
                                         {0, 0, 0, 0}};
    unsigned long sample = 0;
    int have_sample = 0;
    int c;
    while ((c = rt_cli_next_frame_option(o, &p->frame, argc, argv, ":h", opts)) != -1) {
        int bad = 0;
        switch (c) {
        case OPT_PIXEL:
            bad = parse_pixel(optarg, &p->x, &p->y);
            p->have_pixel = 1;
            break;
        case OPT_SAMPLE:
            bad = rt_cli_parse_uint("pixel", "--sample", optarg, 0, 1u << 20, &sample);
            have_sample = 1;
            break;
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
    return 0;
}

/* ---------------------------------------------------------------- the step log, printed */
static uint32_t tree_base(const RtKernelData *kd, unsigned tree)
{
    return tree == RT_TREE_SCENE ? RT_HEADER(kd).scene_node_offset : RT_INSTANCE(kd, tree).node_offset;
}

/* The ray in instance inst's object space, as rt_trace_query prepares it. */
static RtRayPre inst_ray(const RtKernelData *kd, RtRay ray, unsigned inst)
{
    if (RT_INSTANCE(kd, inst).flags & RT_INST_IDENTITY)
        return rt_ray_prepare(ray.org, ray.dir);
    return rt_ray_prepare(rt_w2o(kd, inst, ray.org, true), rt_w2o(kd, inst, ray.dir, false));
}

/* Replays the log of one closest-hit query: the box decisions are the logged ones; the slab
 * interval (before the conservative widening) and the triangle results are recomputed with the
 * kernel's own functions on the same inputs, so they are the values the traversal saw. Returns
 * the number of node visits (miss + inner + leaf steps). */
static unsigned print_steps(const RtKernelData *kd, RtRay ray)
{
    RtRayPre wr = rt_ray_prepare(ray.org, ray.dir);
    RtRayPre r = wr;
    float tmax = ray.tmax;
    unsigned visits = 0;
    em_open("steps", 1, 0);
    for (size_t i = 0; i < g_steps.n; ++i) {
        const step *s = &g_steps.v[i];
        if (s->kind == RT_EV_HIT)
            continue; /* reported with its tri step */
        em_open(NULL, 0, 1);
        em_str("tree", s->tree == RT_TREE_SCENE ? "scene" : "mesh");
        if (s->tree != RT_TREE_SCENE)
            em_uint("inst", s->tree);
        em_uint("node", s->node);
        if (s->kind <= RT_EV_LEAF) {
            ++visits;
            RtRayPre rr = s->tree == RT_TREE_SCENE ? wr : r;
            RtNode n = RT_NODE(kd, tree_base(kd, s->tree) + s->node);
            em_str("step", "visit");
            em_str("kind", n.leaf ? "leaf" : "inner");
            vec2 sx = rt_slab_axis(n.bmin[0], n.bmax[0], rr.org.x, rr.dir.x, rr.inv.x, rr.zero_axis);
            vec2 sy = rt_slab_axis(n.bmin[1], n.bmax[1], rr.org.y, rr.dir.y, rr.inv.y, rr.zero_axis);
            vec2 sz = rt_slab_axis(n.bmin[2], n.bmax[2], rr.org.z, rr.dir.z, rr.inv.z, rr.zero_axis);
            em_str("box", s->kind == RT_EV_MISS ? "miss" : "hit");
            em_float("tnear", rt_maxf(rt_maxf(sx.x, sy.x), sz.x));
            em_float("tfar", rt_minf(rt_minf(sx.y, sy.y), sz.y));
            em_float("tmax", tmax);
            if (s->kind == RT_EV_MISS)
                em_uint("next", s->extra);
            if (s->kind == RT_EV_LEAF) {
                em_uint("first", s->extra >> RT_LEAF_COUNT_BITS);
                em_uint("count", s->extra & RT_LEAF_COUNT_MASK);
            }
        } else if (s->kind == RT_EV_INSTANCE) {
            const RtInstance *in = &RT_INSTANCE(kd, s->extra);
            em_str("step", "instance");
            em_uint("enter", s->extra);
            r = inst_ray(kd, ray, s->extra);
            if (in->flags & RT_INST_IDENTITY) {
                em_str("transform", "identity");
            } else {
                em_floats("object_to_world", in->object_to_world, 12);
                em_vec3("object_org", r.org);
                em_vec3("object_dir", r.dir);
                if (rt_v3_tiny(r.dir))
                    em_str("skipped", "direction maps to zero");
            }
            if (in->flags & RT_INST_FLAT)
                em_str("flat", "yes");
        } else if (s->kind == RT_EV_TRI) {
            uint ti = s->extra;
            vec3 v0 = make_vec3(RT_TRI(kd, ti).v0[0], RT_TRI(kd, ti).v0[1], RT_TRI(kd, ti).v0[2]);
            vec3 v1 = make_vec3(RT_TRI(kd, ti).v1[0], RT_TRI(kd, ti).v1[1], RT_TRI(kd, ti).v1[2]);
            vec3 v2 = make_vec3(RT_TRI(kd, ti).v2[0], RT_TRI(kd, ti).v2[1], RT_TRI(kd, ti).v2[2]);
            vec3 tuv = make_vec3(0.0f, 0.0f, 0.0f);
            int accepted = i + 1 < g_steps.n && g_steps.v[i + 1].kind == RT_EV_HIT;
            em_str("step", "tri");
            em_uint("tri", ti);
            em_uint("prim", RT_TRI(kd, ti).prim);
            if (rt_intersect_tri(r, v0, v1, v2, ray.tmin, tmax, &tuv)) {
                em_float("t", tuv.x);
                em_float("u", tuv.y);
                em_float("v", tuv.z);
                em_str("result", accepted ? "closest so far" : "hit, not closer");
                if (accepted)
                    tmax = tuv.x;
            } else {
                em_str("result", "miss");
            }
        }
        em_close(0);
    }
    em_close(1);
    return visits;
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
    RtTraceStats ts = {0, 0, 0};
    g_steps.on = 1;
    RtHit hit = rt_trace_closest(kd, ray, &ts);
    g_steps.on = 0;
    if (g_steps.oom) {
        *st = rt_fail(RT_ERR_RUNTIME, "pixel: out of memory for the step log");
        return make_vec4(0, 0, 0, 0);
    }
    em_open("primary", 0, 0);
    em_ray("ray", ray);
    em_hit("hit", hit);
    em_open("stats", 0, 1);
    em_uint("nodes", ts.nodes);
    em_uint("boxes", ts.boxes);
    em_uint("tris", ts.tris);
    em_close(0);
    if (p->steps) {
        unsigned visits = print_steps(kd, ray);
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
        if (rt_retrace_needed(kd, *f, x, y)) {
            em_vec4("interpolated", im->upsampled[(size_t)y * f->width + x]);
            em_str("retrace", "yes: no low-res sample of the cell agrees with the guide; the value is "
                   "a full-resolution path trace (paths not logged)");
            im->upsampled[(size_t)y * f->width + x] = rt_retrace_pixel(kd, *f, x, y);
        }
    }
    em_vec4("value", im->upsampled[(size_t)y * f->width + x]);
    em_close(0);

    vec4 c = rt_compose_pixel(kd, *f, x, y);
    em_vec4("compose", c);
    return c;
}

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

int rt_cmd_pixel(int argc, char **argv)
{
    rt_cli_opts o;
    rt_cli_opts_init(&o, "pixel");
    pixel_opts p = {.sample = -1};
    rt_cli_frame_args_init(&p.frame);
    const char *scene_path = NULL;
    int pr = parse_args(argc, argv, &o, &p, &scene_path);
    if (pr < 0) {
        rt_help_pixel(stdout);
        return RT_EXIT_OK;
    }
    if (pr > 0)
        return pr;

    rt_scene *scene = NULL;
    rt_accel *accel = NULL;
    rt_render_data *rdata = NULL;
    images im = {0};
    rt_json cfg = {0};
    int differ = 0;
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
        if (!im.gbuf || !im.lowres || !im.upsampled || (frame.scale > 1u && !im.rows))
            st = rt_fail(RT_ERR_RUNTIME, "pixel: out of memory for a %ux%u frame", frame.width,
                         frame.height);
    }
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
        RtRenderData view = rt_render_data_view(rdata);
        RtKernelData kd = rt_accel_kernel_data(accel);
        vec4 c = explain(&kd, &view, &frame, &p, &im, &st);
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
    free(g_steps.v);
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
    return RT_EXIT_OK;
}
