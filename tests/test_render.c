/* test_render.c - the CPU renderer against exact answers and against itself (issue 3, item 6):
 *   furnace      a closed diffuse sphere seen from inside: radiance e * sum_{k<=B} a^k, 1e-5 rel.
 *   convergence  RMSE against a 256 spp render falls like spp^-1/2 (log-log slope)
 *   determinism  bit-identical images with 1 and 2 threads and with two tile sizes
 *   identity     at --indirect-scale 1 every upsampling mode gives the same image
 *   upsampling   on builtin:cornell joint-bilateral beats bilinear and nearest (RMSE against the
 *                full-resolution render)
 *   metrics      rt_metrics_compare_u8 on a hand-computed pair */
#include "rt_test.h"
#include "backend_cpu/rt_cpu.h"
#include "core/rt_accel.h"
#include "core/rt_frame.h"
#include "core/rt_metrics.h"
#include "core/rt_render_data.h"
#include "core/kernels/upsample.h"
#include "core/kernels/compose.h"
#include "io/rt_io.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct scene_gpu {
    rt_scene *scene;
    rt_accel *accel;
    rt_render_data *rd;
} scene_gpu;

typedef struct cfg {
    uint32_t w, h, spp, bounces, scale, upsample, seed, threads, tile;
} cfg;

static cfg cfg_make(uint32_t w, uint32_t h, uint32_t spp, uint32_t bounces, uint32_t scale)
{
    cfg c = {w, h, spp, bounces, scale, RT_UPSAMPLE_JOINT_BILATERAL, 1, 2, 16};
    return c;
}

static void prepare(scene_gpu *g, rt_scene *scene)
{
    g->scene = scene;
    rt_accel_desc ad;
    memset(&ad, 0, sizeof ad);
    ad.build = rt_build_desc_defaults(ad.build);
    REQUIRE(rt_accel_build(scene, &ad, &g->accel) == RT_OK, "accel: %s", rt_last_error());
    REQUIRE(rt_render_data_build(scene, g->accel, &g->rd) == RT_OK, "render data: %s",
            rt_last_error());
}

static void release(scene_gpu *g)
{
    rt_render_data_release(g->rd);
    rt_accel_release(g->accel);
    rt_scene_release(g->scene);
}

static void render(const scene_gpu *g, const cfg *c, rt_cpu_images *img)
{
    rt_frame_options fo = rt_frame_options_default();
    fo.width = c->w;
    fo.height = c->h;
    fo.spp = c->spp;
    fo.bounces = c->bounces;
    fo.scale = c->scale;
    fo.upsample = c->upsample;
    fo.seed = c->seed;
    RtFrame f;
    REQUIRE(rt_frame_make(g->scene, &fo, &f) == RT_OK, "frame: %s", rt_last_error());
    rt_cpu_desc d;
    rt_cpu_desc_default(&d);
    d.threads = c->threads;
    d.tile_size = c->tile;
    d.progress = 0;
    rt_cpu_renderer *cpu = NULL;
    REQUIRE(rt_cpu_create(&d, &cpu) == RT_OK, "cpu: %s", rt_last_error());
    RtRenderData view = rt_render_data_view(g->rd);
    RtKernelData kd = rt_accel_kernel_data(g->accel);
    kd.render = &view;
    REQUIRE(rt_cpu_render(cpu, &kd, &f, img) == RT_OK, "render: %s", rt_last_error());
    rt_cpu_release(cpu);
}

/* ------------------------------------------------------------------------------- furnace */
/* An icosphere of radius 1 around the origin, subdivided 'levels' times, vertices shared so the
 * mesh is closed and the watertight triangle test lets no ray out. */
typedef struct icosphere {
    float *pos;
    uint32_t nv, cap_v;
    uint32_t *idx;
    uint32_t nt;
} icosphere;

static uint32_t ico_vertex(icosphere *s, double x, double y, double z)
{
    double l = sqrt(x * x + y * y + z * z);
    for (uint32_t i = 0; i < s->nv; ++i) /* small meshes: a linear search keeps it short */
        if (fabs(s->pos[3 * i] - x / l) < 1e-6 && fabs(s->pos[3 * i + 1] - y / l) < 1e-6 &&
            fabs(s->pos[3 * i + 2] - z / l) < 1e-6)
            return i;
    s->pos[3 * s->nv] = (float)(x / l);
    s->pos[3 * s->nv + 1] = (float)(y / l);
    s->pos[3 * s->nv + 2] = (float)(z / l);
    return s->nv++;
}

static void make_icosphere(icosphere *s, int levels)
{
    const double t = (1.0 + sqrt(5.0)) / 2.0;
    static const int faces[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                     {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                     {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                     {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    const double base[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    uint32_t nt = 20;
    for (int l = 0; l < levels; ++l)
        nt *= 4;
    s->cap_v = nt * 3;
    s->pos = malloc(sizeof(float) * 3 * s->cap_v);
    s->idx = malloc(sizeof(uint32_t) * 3 * nt);
    uint32_t *tmp = malloc(sizeof(uint32_t) * 3 * nt);
    REQUIRE(s->pos && s->idx && tmp, "out of memory");
    s->nv = 0;
    for (int i = 0; i < 12; ++i)
        ico_vertex(s, base[i][0], base[i][1], base[i][2]);
    for (int f = 0; f < 20; ++f)
        for (int k = 0; k < 3; ++k)
            s->idx[3 * f + k] = (uint32_t)faces[f][k];
    s->nt = 20;
    for (int l = 0; l < levels; ++l) {
        uint32_t n = 0;
        for (uint32_t f = 0; f < s->nt; ++f) {
            uint32_t v[3] = {s->idx[3 * f], s->idx[3 * f + 1], s->idx[3 * f + 2]}, m[3];
            for (int k = 0; k < 3; ++k) {
                const float *a = &s->pos[3 * v[k]], *b = &s->pos[3 * v[(k + 1) % 3]];
                m[k] = ico_vertex(s, (double)a[0] + b[0], (double)a[1] + b[1], (double)a[2] + b[2]);
            }
            uint32_t tris[4][3] = {{v[0], m[0], m[2]}, {v[1], m[1], m[0]}, {v[2], m[2], m[1]},
                                   {m[0], m[1], m[2]}};
            memcpy(&tmp[3 * n], tris, sizeof tris);
            n += 4;
        }
        memcpy(s->idx, tmp, sizeof(uint32_t) * 3 * n);
        s->nt = n;
    }
    free(tmp);
}

static rt_scene *furnace_scene(float albedo, float emission)
{
    rt_scene *s = rt_scene_new("test:furnace");
    REQUIRE(s, "rt_scene_new");
    icosphere ico;
    make_icosphere(&ico, 2);
    rt_mesh *m = rt_scene_add_mesh(s);
    REQUIRE(m, "add mesh");
    m->num_vertices = ico.nv;
    m->num_tris = ico.nt;
    m->positions = ico.pos;
    m->indices = ico.idx;
    m->tri_submesh = calloc(ico.nt, sizeof(uint32_t));
    m->num_submeshes = 1;
    rt_material *mat = rt_scene_add_material(s);
    REQUIRE(mat && m->tri_submesh, "add material");
    rt_material_default(mat);
    for (int k = 0; k < 3; ++k) {
        mat->base_color[k] = albedo;
        mat->emissive[k] = emission;
    }
    mat->base_color[3] = 1.0f;
    mat->metallic = 0.0f;
    mat->roughness = 1.0f;
    mat->flags |= RT_MAT_DOUBLE_SIDED;
    uint32_t mat_index = s->num_materials - 1;
    rt_material *def = rt_scene_add_material(s); /* the scene model keeps a default last */
    REQUIRE(def, "add material");
    rt_material_default(def);
    s->instance_materials = malloc(sizeof(uint32_t));
    REQUIRE(s->instance_materials, "out of memory");
    s->instance_materials[0] = mat_index;
    s->num_instance_materials = 1;
    rt_instance *inst = rt_scene_add_instance(s);
    REQUIRE(inst, "add instance");
    inst->mesh = 0;
    inst->material_offset = 0;
    inst->node = -1;
    const double id[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    REQUIRE(rt_instance_set_transform(inst, id), "identity transform");
    s->env[0] = s->env[1] = s->env[2] = 0.0f;
    rt_camera *c = &s->camera;
    memset(c, 0, sizeof *c);
    c->forward[2] = -1.0;
    c->up[1] = 1.0;
    c->yfov = 1.2;
    c->znear = 0.01;
    c->from_file = 1;
    return s;
}

static void test_furnace(void)
{
    const float a = 0.6f, e = 0.5f;
    scene_gpu g;
    prepare(&g, furnace_scene(a, e));
    for (uint32_t b = 0; b <= 3; ++b)
        for (uint32_t scale = 1; scale <= 2; ++scale) {
            double expect = 0.0, ak = 1.0;
            for (uint32_t k = 0; k <= b; ++k, ak *= a)
                expect += e * ak;
            cfg c = cfg_make(24, 16, 2, b, scale);
            rt_cpu_images img;
            render(&g, &c, &img);
            double worst = 0.0;
            for (size_t i = 0; i < (size_t)c.w * c.h; ++i) {
                const float *p = &img.color[i].x;
                for (int k = 0; k < 3; ++k) {
                    double rel = fabs(p[k] - expect) / expect;
                    worst = rel > worst ? rel : worst;
                }
            }
            CHECK(worst <= 1e-5, "furnace B=%u scale %u: worst relative error %.3g (expect %.6f)",
                  b, scale, worst, expect);
            rt_cpu_images_free(&img);
        }
    release(&g);
}

/* ---------------------------------------------------------------------- shared helpers */
static scene_gpu load_builtin(const char *name)
{
    scene_gpu g;
    rt_scene *s = NULL;
    REQUIRE(rt_scene_load(name, &s) == RT_OK, "load %s: %s", name, rt_last_error());
    prepare(&g, s);
    return g;
}

static double rmse_linear(const rt_cpu_images *x, const rt_cpu_images *ref)
{
    double sum = 0.0;
    size_t n = (size_t)x->width * x->height;
    for (size_t i = 0; i < n; ++i) {
        const float *p = &x->color[i].x, *q = &ref->color[i].x;
        for (int k = 0; k < 3; ++k)
            sum += ((double)p[k] - q[k]) * ((double)p[k] - q[k]);
    }
    return sqrt(sum / (3.0 * (double)n));
}

/* ---------------------------------------------------------------------------- convergence */
static void test_convergence(const scene_gpu *g)
{
    cfg ref_c = cfg_make(48, 27, 2048, 2, 1);
    ref_c.seed = 1000;
    rt_cpu_images ref;
    render(g, &ref_c, &ref);
    const uint32_t spps[3] = {1, 4, 16};
    double lx[3], ly[3];
    for (int i = 0; i < 3; ++i) {
        cfg c = cfg_make(48, 27, spps[i], 2, 1);
        rt_cpu_images img;
        render(g, &c, &img);
        double e = rmse_linear(&img, &ref);
        REQUIRE(e > 0.0, "spp %u: no noise at all", spps[i]);
        lx[i] = log((double)spps[i]);
        ly[i] = log(e);
        printf("convergence: spp %3u  rmse %.6f\n", spps[i], e);
        rt_cpu_images_free(&img);
    }
    double mx = (lx[0] + lx[1] + lx[2]) / 3, my = (ly[0] + ly[1] + ly[2]) / 3, sxy = 0, sxx = 0;
    for (int i = 0; i < 3; ++i) {
        sxy += (lx[i] - mx) * (ly[i] - my);
        sxx += (lx[i] - mx) * (lx[i] - mx);
    }
    double slope = sxy / sxx;
    printf("convergence: log-log slope %.3f (1/sqrt(spp): -0.5)\n", slope);
    /* Linear radiance: the estimator is unbiased, so E[rmse^2] = var (1/spp + 1/2048); the
     * reference's own share flattens the 16 spp point by under 0.5 %. */
    CHECK(slope < -0.4 && slope > -0.6, "RMSE vs spp slope %.3f is not near -0.5", slope);
    rt_cpu_images_free(&ref);
}

/* ---------------------------------------------------------------------------- determinism */
static int same_images(const rt_cpu_images *a, const rt_cpu_images *b)
{
    size_t full = (size_t)a->width * a->height, lo = (size_t)a->lo_width * a->lo_height;
    return memcmp(a->gbuf, b->gbuf, full * sizeof *a->gbuf) == 0 &&
           memcmp(a->lowres, b->lowres, lo * sizeof *a->lowres) == 0 &&
           memcmp(a->upsampled, b->upsampled, full * sizeof *a->upsampled) == 0 &&
           memcmp(a->color, b->color, full * sizeof *a->color) == 0;
}

static void test_determinism(const scene_gpu *g)
{
    for (uint32_t scale = 1; scale <= 2; ++scale) {
        cfg c = cfg_make(61, 35, 2, 2, scale); /* odd sizes: partial tiles and lo-res edges */
        c.threads = 1;
        c.tile = 16;
        rt_cpu_images a, b, d;
        render(g, &c, &a);
        c.threads = 2;
        render(g, &c, &b);
        c.tile = 5;
        render(g, &c, &d);
        CHECK(same_images(&a, &b), "scale %u: 1 and 2 threads differ", scale);
        CHECK(same_images(&b, &d), "scale %u: tiles 16 and 5 differ", scale);
        c.seed = 2;
        rt_cpu_images e;
        render(g, &c, &e);
        CHECK(!same_images(&d, &e), "scale %u: the seed changes nothing", scale);
        rt_cpu_images_free(&a);
        rt_cpu_images_free(&b);
        rt_cpu_images_free(&d);
        rt_cpu_images_free(&e);
    }
}

/* ---------------------------------------------------------------- upsampling at scale 1 */
/* The renderer skips the upsampling passes at scale 1; the kernels themselves must be the
 * identity there too (every mode interpolates, a sample on its own position is kept), so a GPU
 * backend that runs them anyway gets the same image. */
static void test_scale1_identity(const scene_gpu *g)
{
    rt_cpu_images img[3];
    for (uint32_t m = 0; m < 3; ++m) {
        cfg c = cfg_make(40, 24, 2, 1, 1);
        c.upsample = m;
        render(g, &c, &img[m]);
        CHECK(img[m].pass_ms[RT_PASS_ROWS] == 0.0 && img[m].pass_ms[RT_PASS_COLS] == 0.0,
              "scale 1 ran an upsampling pass");
        CHECK(img[m].upsampled == img[m].lowres, "scale 1: upsampled is not the indirect image");
    }
    CHECK(same_images(&img[0], &img[1]) && same_images(&img[1], &img[2]),
          "scale 1: the upsampling mode changed the image");

    rt_frame_options fo = rt_frame_options_default();
    fo.width = 40;
    fo.height = 24;
    fo.scale = 1;
    const size_t n = 40 * 24;
    vec4 *rows = malloc(n * sizeof *rows);
    REQUIRE(rows, "out of memory");
    RtRenderData view = rt_render_data_view(g->rd);
    view.gbuf = img[0].gbuf;
    view.lowres = img[0].lowres;
    view.rows = rows;
    RtKernelData kd = rt_accel_kernel_data(g->accel);
    kd.render = &view;
    uint64_t hits = 0;
    for (uint32_t m = 0; m < 3; ++m) {
        fo.upsample = m;
        RtFrame f;
        REQUIRE(rt_frame_make(g->scene, &fo, &f) == RT_OK, "frame: %s", rt_last_error());
        for (uint32_t y = 0; y < 24; ++y)
            for (uint32_t x = 0; x < 40; ++x)
                rows[y * 40 + x] = rt_upsample_rows_pixel(&kd, f, x, y);
        size_t bad = 0;
        for (uint32_t y = 0; y < 24; ++y)
            for (uint32_t x = 0; x < 40; ++x) {
                vec4 v = rt_upsample_cols_pixel(&kd, f, x, y);
                bad += memcmp(&v, &img[0].lowres[y * 40 + x], sizeof v) != 0;
                bad += memcmp(&rows[y * 40 + x], &img[0].lowres[y * 40 + x], sizeof v) != 0;
                hits += img[0].gbuf[y * 40 + x].inst != RT_INVALID_ID;
            }
        CHECK(bad == 0, "upsampling mode %u at scale 1 changed %zu values", m, bad);
    }
    CHECK(hits > 0, "the identity test saw no hit pixel");
    free(rows);
    for (int m = 0; m < 3; ++m)
        rt_cpu_images_free(&img[m]);
}

/* ------------------------------------------------------------- upsampling on depth edges */
/* Compared as `ropetrace diff` compares (8-bit sRGB through the compose tone map, rmse in % of
 * 255), at 256 spp. In linear radiance the few bright paths of a 1-bounce Cornell box dominate
 * the RMSE and the widest blur wins; in the 8-bit images the paper's Table 3 is about,
 * joint-bilateral keeps the edges of the boxes and wins (measured with seeds 1-3, bounces 1-2:
 * about 11.8 vs 12.5 vs 14.3). */
static uint8_t *to_srgb8(const rt_cpu_images *img)
{
    size_t n = (size_t)img->width * img->height;
    uint8_t *rgb = malloc(3 * n);
    REQUIRE(rgb, "out of memory");
    for (size_t i = 0; i < n; ++i) {
        uvec4 q = rt_tonemap_pixel(img->color[i]);
        rgb[3 * i] = (uint8_t)q.x;
        rgb[3 * i + 1] = (uint8_t)q.y;
        rgb[3 * i + 2] = (uint8_t)q.z;
    }
    return rgb;
}

static void test_upsampling_quality(const scene_gpu *g)
{
    cfg c = cfg_make(96, 54, 256, 1, 1);
    rt_cpu_images ref;
    render(g, &c, &ref);
    uint8_t *ref8 = to_srgb8(&ref);
    double err[3];
    static const char *names[3] = {"nearest", "bilinear", "joint-bilateral"};
    for (uint32_t m = 0; m < 3; ++m) {
        cfg h = c;
        h.scale = 2;
        h.upsample = m;
        h.seed = 11; /* noise independent of the reference's */
        rt_cpu_images img;
        render(g, &h, &img);
        uint8_t *img8 = to_srgb8(&img);
        rt_image_stats st;
        REQUIRE(rt_metrics_compare_u8(img8, ref8, 96, 54, 3, &st) == RT_OK, "metrics");
        err[m] = st.rmse;
        printf("upsampling: %-16s rmse %.3f %% against the full-resolution render\n", names[m],
               err[m]);
        free(img8);
        rt_cpu_images_free(&img);
    }
    CHECK(err[2] < err[1], "joint-bilateral (%.3f) does not beat bilinear (%.3f)", err[2], err[1]);
    CHECK(err[2] < err[0], "joint-bilateral (%.3f) does not beat nearest (%.3f)", err[2], err[0]);
    free(ref8);
    rt_cpu_images_free(&ref);
}

/* --------------------------------------------------------------------------------- metrics */
static void test_metrics(void)
{
    /* 2x2 RGB; |delta| per channel: 0 0 3 | 5 0 0 | 0 0 0 | 20 10 0 (8-bit units) */
    const uint8_t a[12] = {0, 0, 0, 255, 255, 255, 10, 20, 30, 100, 100, 100};
    const uint8_t b[12] = {0, 0, 3, 250, 255, 255, 10, 20, 30, 120, 90, 100};
    rt_image_stats s;
    REQUIRE(rt_metrics_compare_u8(a, b, 2, 2, 3, &s) == RT_OK, "compare");
    const double d[12] = {0, 0, 3, 5, 0, 0, 0, 0, 0, 20, 10, 0};
    double sum = 0, sq = 0;
    for (int i = 0; i < 12; ++i) {
        sum += d[i];
        sq += d[i] * d[i];
    }
    double mean = sum / 12, sd = sqrt(sq / 12 - mean * mean);
    const double pct = 100.0 / 255.0;
    CHECK(fabs(s.mean - mean * pct) < 1e-12, "mean %.15g", s.mean);
    CHECK(fabs(s.mean - 1.24183006535947712) < 1e-12, "mean %.15g vs oiiotool's 0.0124183", s.mean);
    CHECK(fabs(s.std - sd * pct) < 1e-12, "std %.15g", s.std);
    CHECK(fabs(s.mean_plus_2std - (mean + 2 * sd) * pct) < 1e-12, "mean+2std");
    CHECK(s.min == 0.0 && fabs(s.max - 20 * pct) < 1e-12, "min %g max %g", s.min, s.max);
    CHECK(fabs(s.rmse - sqrt(sq / 12) * pct) < 1e-12, "rmse %.15g", s.rmse);
    CHECK(fabs(s.psnr - 31.6472034988698) < 1e-9, "psnr %.15g", s.psnr);
    /* pixels over 1 % (2.55): three; over 5 % (12.75): one; over 20 % (51): none */
    CHECK(s.over_1 == 75.0 && s.over_5 == 25.0 && s.over_20 == 0.0, "over %g %g %g", s.over_1,
          s.over_5, s.over_20);
    REQUIRE(rt_metrics_compare_u8(a, a, 2, 2, 3, &s) == RT_OK, "compare");
    CHECK(s.mean == 0.0 && s.max == 0.0 && isinf(s.psnr) && s.over_1 == 0.0, "identical images");
    CHECK(rt_metrics_compare_u8(a, b, 0, 2, 3, &s) == RT_ERR_INPUT, "empty image accepted");
}

int main(void)
{
    test_metrics();
    test_furnace();
    scene_gpu cornell = load_builtin("builtin:cornell");
    test_determinism(&cornell);
    test_scale1_identity(&cornell);
    test_convergence(&cornell);
    test_upsampling_quality(&cornell);
    release(&cornell);
    return rt_test_finish("test_render");
}
