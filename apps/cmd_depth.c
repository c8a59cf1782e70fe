/* cmd_depth.c - `ropetrace depth`: ray-casts the scene's camera into a depth image or, with
 * --heatmap, an image of the nodes each pixel's ray visited. The main job until the renderer
 * exists. */
#include "rt_cli.h"
#include "core/kernels/traverse.h"
#include "io/rt_image.h"
#ifdef RT_HAVE_GL
#include "backend_gl/rt_gl_render.h"
#endif
#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { OPT_OUT = 'o', OPT_SIZE = RT_OPT_FIRST_LOCAL, OPT_HEATMAP, OPT_BACKEND, OPT_COLORBAR };

void rt_help_depth(FILE *out)
{
    fprintf(out,
            "usage: ropetrace depth SCENE [--size WxH] [--heatmap] [--backend cpu|gl] [camera options] -o OUT.png\n\n"
            "Casts one ray per pixel centre from the camera (a pinhole, chosen as render chooses\n"
            "it: the first glTF camera, else the default framing of the scene bounds fit to the\n"
            "image; the aspect ratio is the image's when the camera has none) and writes an 8-bit\n"
            "grey PNG: the hit's distance along the\n"
            "camera axis mapped linearly from the nearest hit (white) to the farthest (dark grey),\n"
            "misses black. With --heatmap the image shows the nodes visited per ray instead\n"
            "(black = 0 to white = the image's maximum, through red and yellow).\n\n"
            "options:\n"
            "  -o, --output OUT  the image (format from the extension; temporary file, then renamed)\n"
            "  --size WxH        image size (default 640x480)\n"
            "  --heatmap         nodes visited per pixel instead of depth\n"
            "  --colorbar        with --heatmap: a vertical scale drawn over the right edge of the\n"
            "                    image (0 nodes at the bottom, the maximum at the top; the\n"
            "                    maximum is printed), the image keeps its size\n"
            "  --backend cpu|gl  trace on the CPU (default) or with GL's shaders/rays.comp (the\n"
            "                    same traversal; gl walks the fixed rope order unless --rope-order\n"
            "                    is given, and with --rope-order fixed both give the same image)\n"
            "  --gl-platform P   gl only: osmesa (default; $RT_GL_PLATFORM overrides) | egl\n" RT_CLI_CAMERA_HELP
                RT_CLI_ACCEL_HELP RT_CLI_ANIM_HELP
                RT_CLI_COMMON_HELP);
}

typedef struct depth_job {
    RtKernelData kd;
    int w, h;
    double org[3], fwd[3], right[3], up[3]; /* right and up scaled to the image plane at distance 1 */
    float *depth;                             /* camera-axis distance, +inf for a miss */
    uint32_t *nodes;
} depth_job;

static RtRay pixel_ray(const depth_job *j, int x, size_t y)
{
    double sx = 2.0 * (x + 0.5) / j->w - 1.0, sy = 1.0 - 2.0 * ((double)y + 0.5) / j->h;
    double d[3];
    for (int k = 0; k < 3; ++k)
        d[k] = j->fwd[k] + sx * j->right[k] + sy * j->up[k];
    return rt_make_ray(make_vec3((float)j->org[0], (float)j->org[1], (float)j->org[2]),
                       make_vec3((float)d[0], (float)d[1], (float)d[2]), 0.0f, INFINITY);
}

static void trace_rows(void *arg, size_t b, size_t e, int worker)
{
    depth_job *j = arg;
    (void)worker;
    for (size_t y = b; y < e; ++y)
        for (int x = 0; x < j->w; ++x) {
            RtTraceStats st = {0, 0, 0, 0};
            RtHit hit = rt_trace_closest(&j->kd, pixel_ray(j, x, y), &st);
            size_t i = y * (size_t)j->w + (size_t)x;
            /* fwd is unit and d = fwd + in-plane offsets, so t is the distance along the axis */
            j->depth[i] = hit.prim == RT_INVALID_ID ? INFINITY : hit.t;
            j->nodes[i] = st.nodes;
        }
}

#ifdef RT_HAVE_GL
/* The same rays through GL's batch traversal (shaders/rays.comp), which counts nodes the same way. */
static rt_status trace_gl(const rt_cli_opts *o, const rt_accel *accel, depth_job *j)
{
    const size_t n = (size_t)j->w * (size_t)j->h;
    RtRay *rays = malloc(n * sizeof *rays);
    RtHit *hits = malloc(n * sizeof *hits);
    rt_status st = rays && hits ? RT_OK : rt_fail(RT_ERR_RUNTIME, "depth: out of memory for %zu rays", n);
    for (size_t i = 0; i < n && st == RT_OK; ++i)
        rays[i] = pixel_ray(j, (int)(i % (size_t)j->w), i / (size_t)j->w);
    rt_gl_desc desc;
    rt_gl_desc_init(&desc);
    desc.platform = (rt_gl_platform)o->gl_platform;
    rt_gl *gl = NULL;
    if (st == RT_OK)
        st = rt_gl_create(&desc, &gl);
    if (st == RT_OK)
        st = rt_gl_trace_rays(gl, accel, rays, n, 0, hits, j->nodes, NULL);
    for (size_t i = 0; i < n && st == RT_OK; ++i)
        j->depth[i] = hits[i].prim == RT_INVALID_ID ? INFINITY : hits[i].t;
    if (gl)
        rt_gl_release(gl);
    free(rays);
    free(hits);
    return st;
}
#endif

/* black -> red -> yellow -> white */
static void heat(double s, uint8_t *rgb)
{
    double r = s * 3.0, g = s * 3.0 - 1.0, b = s * 3.0 - 2.0;
    rgb[0] = (uint8_t)lrint(255.0 * fmin(fmax(r, 0.0), 1.0));
    rgb[1] = (uint8_t)lrint(255.0 * fmin(fmax(g, 0.0), 1.0));
    rgb[2] = (uint8_t)lrint(255.0 * fmin(fmax(b, 0.0), 1.0));
}

static void camera_basis(const rt_camera *cam, int w, int h, depth_job *j)
{
    double aspect = cam->aspect > 0.0 ? cam->aspect : (double)w / h;
    double th = tan(0.5 * cam->yfov);
    const double *f = cam->forward, *u = cam->up;
    double r[3] = {f[1] * u[2] - f[2] * u[1], f[2] * u[0] - f[0] * u[2], f[0] * u[1] - f[1] * u[0]};
    for (int k = 0; k < 3; ++k) {
        j->org[k] = cam->position[k];
        j->fwd[k] = f[k];
        j->right[k] = r[k] * th * aspect;
        j->up[k] = u[k] * th;
    }
}

int rt_cmd_depth(int argc, char **argv)
{
    static const struct option longopts[] = {
        RT_CLI_COMMON_OPTIONS, RT_CLI_ACCEL_OPTIONS, RT_CLI_ANIM_OPTIONS, RT_CLI_CAMERA_OPTIONS,
        {"output", required_argument, 0, OPT_OUT},
        {"size", required_argument, 0, OPT_SIZE},
        {"heatmap", no_argument, 0, OPT_HEATMAP},
        {"backend", required_argument, 0, OPT_BACKEND},
        {"colorbar", no_argument, 0, OPT_COLORBAR},
        RT_CLI_GL_OPTION,
        {0, 0, 0, 0}};
    rt_cli_opts o;
    rt_cli_opts_init(&o, "depth");
    const char *outp = NULL;
    int w = 640, h = 480, heatmap = 0, use_gl = 0, colorbar = 0, c;
    rt_cli_camera_args ca;
    rt_cli_camera_args_init(&ca);
    while ((c = rt_cli_next_option(&o, argc, argv, ":ho:", longopts)) != -1) {
        int r = rt_cli_camera_option("depth", &ca, c, optarg);
        if (r < 0)
            return RT_EXIT_USAGE;
        if (r > 0)
            continue;
        switch (c) {
        case OPT_OUT: outp = optarg; break;
        case OPT_SIZE:
            if (rt_cli_parse_size("depth", optarg, &w, &h))
                return RT_EXIT_USAGE;
            break;
        case OPT_HEATMAP: heatmap = 1; break;
        case OPT_COLORBAR: colorbar = 1; break;
        case OPT_BACKEND:
#ifdef RT_HAVE_GL
            use_gl = strcmp(optarg, "gl") == 0;
#endif
            if (strcmp(optarg, "cpu") != 0 && !use_gl)
                return rt_cli_usage("depth", "--backend: '%s' is not available here (cpu%s)", optarg,
#ifdef RT_HAVE_GL
                                    ", gl"
#else
                                    ""
#endif
                );
            break;
        default: return RT_EXIT_USAGE; /* RT_OPT_BAD */
        }
    }
    if (o.help) {
        rt_help_depth(stdout);
        return RT_EXIT_OK;
    }
    const char *path;
    int ur = rt_cli_scene_arg(&o, argc, argv, &path);
    if (ur)
        return ur;
    if (!outp)
        return rt_cli_usage("depth", "-o OUT.png is required");
    if (colorbar && !heatmap)
        return rt_cli_usage("depth", "--colorbar needs --heatmap");
    if (!use_gl && (o.gl_platform || o.shader_dir))
        return rt_cli_usage("depth", "%s has no effect on the cpu backend (give --backend gl)",
                            o.gl_platform ? "--gl-platform" : "--shader-dir");
    if (use_gl && o.threads_set)
        return rt_cli_usage("depth", "--threads has no effect on the gl backend (cpu only)");
    rt_cli_default_rope_order(&o, use_gl);
    if (use_gl && (ur = rt_cli_choose_shaders(&o)) != 0)
        return ur;
    ur = rt_cli_camera_check("depth", &ca);
    if (ur)
        return ur;
    rt_status st = rt_cli_check_output(outp);
    if (st)
        return rt_cli_fail(st);
    rt_scene *scene = NULL;
    st = rt_cli_load_scene(&o, path, &scene);
    if (st)
        return rt_cli_fail(st);
    rt_cli_camera cam;
    st = rt_cli_camera_resolve(&ca, path, scene, (uint32_t)w, (uint32_t)h, &cam);
    if (st) {
        rt_scene_release(scene);
        return rt_cli_fail(st);
    }
    int rc = RT_EXIT_OK;
    rt_accel *accel = NULL;
    depth_job job;
    memset(&job, 0, sizeof job);
    size_t npix = (size_t)w * (size_t)h;
    job.depth = malloc(npix * sizeof *job.depth);
    job.nodes = malloc(npix * sizeof *job.nodes);
    uint8_t *img = malloc(npix * 3);
    if (!job.depth || !job.nodes || !img) {
        rt_fail(RT_ERR_RUNTIME, "%s: out of memory for a %dx%d image", outp, w, h);
        rc = rt_cli_fail(RT_ERR_RUNTIME);
        goto done;
    }
    st = rt_accel_build(scene, &o.accel, &accel);
    if (st) {
        rc = rt_cli_fail(st);
        goto done;
    }
    job.kd = rt_accel_kernel_data(accel);
    job.w = w;
    job.h = h;
    camera_basis(&cam.cam, w, h, &job);
    double t0 = rt_cli_now_us();
#ifdef RT_HAVE_GL
    if (use_gl && (st = trace_gl(&o, accel, &job)) != RT_OK) {
        rc = rt_cli_fail(st);
        goto done;
    }
#endif
    if (!use_gl)
        rt_parallel_for((size_t)h, 4, o.threads, trace_rows, &job);
    double t1 = rt_cli_now_us();

    float tnear = INFINITY, tfar = -INFINITY;
    uint32_t nmax = 0;
    uint64_t nsum = 0, hits = 0;
    for (size_t i = 0; i < npix; ++i) {
        if (isfinite(job.depth[i])) {
            tnear = fminf(tnear, job.depth[i]);
            tfar = fmaxf(tfar, job.depth[i]);
            ++hits;
        }
        nmax = job.nodes[i] > nmax ? job.nodes[i] : nmax;
        nsum += job.nodes[i];
    }
    int channels = heatmap ? 3 : 1;
    for (size_t i = 0; i < npix; ++i) {
        if (heatmap) {
            heat(nmax ? (double)job.nodes[i] / nmax : 0.0, img + 3 * i);
        } else if (!isfinite(job.depth[i])) {
            img[i] = 0;
        } else {
            double s = tfar > tnear ? (job.depth[i] - tnear) / (double)(tfar - tnear) : 0.0;
            img[i] = (uint8_t)lrint(255.0 - 191.0 * s); /* 255 nearest .. 64 farthest */
        }
    }
    if (colorbar) {
        /* the scale's own columns: a black gap, then the ramp, bottom 0 to top nmax */
        const int bar = w / 24 > 3 ? w / 24 : 3, x0 = w > bar + 1 ? w - bar - 1 : 0;
        for (int y = 0; y < h; ++y)
            for (int x = x0; x < w; ++x)
                if (x == x0)
                    memset(img + 3 * ((size_t)y * w + x), 0, 3);
                else
                    heat(h > 1 ? (double)(h - 1 - y) / (h - 1) : 1.0, img + 3 * ((size_t)y * w + x));
    }
    st = rt_image_write_u8(outp, img, w, h, channels);
    if (st) {
        rc = rt_cli_fail(st);
        goto done;
    }
    if (!o.quiet) {
        printf("%s: %dx%d %s, %s camera", outp, w, h, heatmap ? "nodes-visited heat map" : "depth",
               cam.source);
        if (cam.index >= 0)
            printf(" %ld", cam.index);
        printf(" (eye %.6g,%.6g,%.6g, dir %.6g,%.6g,%.6g, yfov %.6g deg), %.1f%% of pixels hit",
               cam.cam.position[0], cam.cam.position[1], cam.cam.position[2], cam.cam.forward[0],
               cam.cam.forward[1], cam.cam.forward[2], cam.cam.yfov * 57.29577951308232,
               100.0 * (double)hits / (double)npix);
        if (hits)
            printf(", depth %.4g .. %.4g", tnear, tfar);
        printf(", %.1f nodes/ray (max %u%s), %.1f ms ", (double)nsum / (double)npix, nmax,
               colorbar ? ": the colour bar's top" : "", (t1 - t0) * 1e-3);
        if (use_gl)
            printf("on GL, context and compile included (%s)\n", accel->flat ? "single-level" : "two-level");
        else
            printf("on %d threads (%s)\n", o.threads, accel->flat ? "single-level" : "two-level");
    }
done:
    free(job.depth);
    free(job.nodes);
    free(img);
    if (accel)
        rt_accel_release(accel);
    rt_scene_release(scene);
    return rc;
}
