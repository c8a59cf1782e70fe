/* gl_render.c - the GL compute renderer (rt_gl_render.h): buffers, the pass sequence, timers. */
#define _POSIX_C_SOURCE 200809L
#include "rt_gl_render.h"
#include "gl_internal.h"
#include "rt_progress.h"
#include "core/kernels/retrace.h"
#include "core/kernels/stats_aov.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* Indices are the bindings of layout.h (0..3) and render_layout.h (4..14). */
enum {
    BUF_NODES = 0,
    BUF_TRIS,
    BUF_INSTANCES,
    BUF_HEADER,
    BUF_MATERIALS,
    BUF_INST_MATERIALS,
    BUF_TEXTURES,
    BUF_TEXELS,
    BUF_MESH_ATTRS,
    BUF_INDICES,
    BUF_VFLOATS, /* positions | normals | uvs, at b_bases.positions, .normals, .uvs */
    BUF_GBUF,
    BUF_IMAGES,  /* lowres | rows | upsampled | colour, at b_bases.lowres, ... */
    BUF_CONSTS,  /* RtFrame b_frame; RtBufferBases b_bases */
    BUF_EMITTERS, /* only for next-event estimation on a scene with emitters */
    BUF_COUNT
};

static const char *const g_buf_names[BUF_COUNT] = {
    "nodes", "triangles", "instances", "scene header", "materials", "instance materials",
    "textures", "texels", "mesh attributes", "indices", "vertex floats", "G-buffer",
    "pass images", "frame constants", "emitters"};

/* b_frame and b_bases as one std430 block (render_layout.h's RtConstsBuf) */
typedef struct consts {
    RtFrame frame;
    RtBufferBases bases;
} consts;
_Static_assert(sizeof(consts) == 176, "RtConstsBuf");

/* the re-trace pass has no program of its own: indirect.comp runs it (rt_retrace = 1) */
static const char *const g_pass_entry[RT_PASS_COUNT] = {
    "shaders/gbuffer.comp", "shaders/indirect.comp", "shaders/upsample_rows.comp",
    "shaders/upsample_cols.comp", "shaders/compose.comp", NULL};
static const char *const g_pass_name[RT_PASS_COUNT] = {"gbuffer", "indirect", "rows", "cols", "compose",
                                                       "retrace"};

struct rt_gl_renderer {
    rt_gl *gl;
    uint32_t tile;
    rt_gl_program *prog[RT_PASS_COUNT]; /* prog[RT_PASS_RETRACE] stays NULL (g_pass_entry) */
    rt_gl_buffer buf[BUF_COUNT];
    int layouts_checked;
    uint64_t scene_bytes;
    int have_scene;
    uint32_t img_w, img_h, img_lw, img_lh, img_scale; /* what the frame images were made for */
    RtBufferBases bases;
    GLint sample_range;       /* indirect.comp's "uvec2 rt_sample_range" */
    rt_gl_program *prog_nee;  /* indirect.comp with RT_INDIRECT_NEE 1, made for the first NEE frame */
    GLint sample_range_nee;
    uint32_t spp_per_dispatch; /* 0: all paths in one dispatch; shrinks when the loop guard trips */
    int spp_fixed;             /* set by RT_GL_SPP_PER_DISPATCH: never changed */
    double wall_ms;            /* host time of the last frame's passes, up to the GPU's finish */
    uint64_t uploaded;         /* bytes sent to the GPU since the last rt_gl_renderer_take_uploaded */
    char defines[256];         /* a variant's defines before every program's own (gl_debug.c) */
    /* core/kernels/stats_aov.h's programs (gbuffer, indirect, indirect with RT_INDIRECT_NEE 1),
     * made for the first statistics frame; aov_on: the frame running uses them */
    rt_gl_program *aov_prog[3];
    GLint aov_range[3];
    int aov_on;
    int progress_on;           /* rt_gl_renderer_set_progress */
    rt_progress bar;
    char bar_pass[64];
};

/* The variant's defines, then the program's own. */
static rt_status make_program(rt_gl_renderer *r, const char *entry, const char *own, rt_gl_program **out)
{
    char defines[512];
    snprintf(defines, sizeof defines, "%s%s", r->defines, own ? own : "");
    return rt_gl_program_create(r->gl, entry, defines, out);
}

static void destroy_images(rt_gl_renderer *r)
{
    rt_gl_buffer_destroy(r->gl, &r->buf[BUF_GBUF]);
    rt_gl_buffer_destroy(r->gl, &r->buf[BUF_IMAGES]);
    r->img_w = r->img_h = r->img_lw = r->img_lh = r->img_scale = 0;
}

static void destroy_scene(rt_gl_renderer *r)
{
    for (int b = BUF_NODES; b < BUF_COUNT; ++b)
        if (b != BUF_GBUF && b != BUF_IMAGES && b != BUF_CONSTS)
            rt_gl_buffer_destroy(r->gl, &r->buf[b]);
    r->scene_bytes = 0;
    r->have_scene = 0;
}

rt_status rt_gl_renderer_create(rt_gl *gl, uint32_t tile, rt_gl_renderer **out)
{
    return rt_gl_renderer_create_variant(gl, tile, NULL, out);
}

rt_status rt_gl_renderer_create_variant(rt_gl *gl, uint32_t tile, const char *defines, rt_gl_renderer **out)
{
    *out = NULL;
    if (defines && strlen(defines) >= sizeof ((rt_gl_renderer *)0)->defines)
        return rt_fail(RT_ERR_INPUT, "GL renderer: variant defines longer than %zu bytes",
                       sizeof ((rt_gl_renderer *)0)->defines - 1);
    rt_gl_renderer *r = calloc(1, sizeof *r);
    if (!r)
        return rt_fail(RT_ERR_RUNTIME, "GL renderer: out of memory");
    r->gl = gl;
    snprintf(r->defines, sizeof r->defines, "%s", defines ? defines : "");
    r->tile = tile ? tile : RT_GL_RENDER_DEFAULT_TILE;
    rt_status st = RT_OK;
    for (int p = 0; p < RT_PASS_COUNT && st == RT_OK; ++p) {
        if (!g_pass_entry[p])
            continue;
        st = make_program(r, g_pass_entry[p], p == RT_PASS_INDIRECT ? "#define RT_INDIRECT_NEE 0\n" : NULL,
                          &r->prog[p]);
        int n = 0;
        if (st == RT_OK)
            st = rt_gl_layout_check(r->prog[p], rt_gl_layout_kernels, rt_gl_layout_kernels_count, &n);
        r->layouts_checked += n;
    }
    if (st == RT_OK && (r->sample_range = rt_glt.GetUniformLocation(r->prog[RT_PASS_INDIRECT]->id,
                                                                     "rt_sample_range")) < 0)
        st = rt_fail(RT_ERR_RUNTIME, "GL renderer: shaders/indirect.comp has no uniform rt_sample_range");
    const char *chunk = getenv("RT_GL_SPP_PER_DISPATCH");
    if (st == RT_OK && chunk && *chunk) {
        char *end = NULL;
        unsigned long v = strtoul(chunk, &end, 10);
        if (*end || v == 0 || v > UINT32_MAX)
            st = rt_fail(RT_ERR_INPUT, "RT_GL_SPP_PER_DISPATCH=%s: not a whole number >= 1", chunk);
        r->spp_per_dispatch = (uint32_t)v;
        r->spp_fixed = 1;
    }
    if (st != RT_OK) {
        rt_gl_renderer_release(r);
        return st;
    }
    *out = r;
    return RT_OK;
}

void rt_gl_renderer_release(rt_gl_renderer *r)
{
    if (!r)
        return;
    destroy_images(r);
    destroy_scene(r);
    rt_gl_buffer_destroy(r->gl, &r->buf[BUF_CONSTS]);
    for (int p = 0; p < RT_PASS_COUNT; ++p)
        rt_gl_program_release(r->prog[p]);
    rt_gl_program_release(r->prog_nee);
    for (int i = 0; i < 3; ++i)
        rt_gl_program_release(r->aov_prog[i]);
    free(r);
}

static double host_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

double rt_gl_renderer_last_wall_ms(const rt_gl_renderer *r) { return r->wall_ms; }
uint32_t rt_gl_renderer_spp_per_dispatch(const rt_gl_renderer *r) { return r->spp_per_dispatch; }

int rt_gl_renderer_layouts_checked(const rt_gl_renderer *r) { return r->layouts_checked; }
uint64_t rt_gl_renderer_scene_bytes(const rt_gl_renderer *r) { return r->scene_bytes; }

static rt_status upload(rt_gl_renderer *r, int b, uint64_t bytes, const void *data)
{
    r->scene_bytes += bytes;
    r->uploaded += data ? bytes : 0u;
    return rt_gl_buffer_create(r->gl, g_buf_names[b], bytes, data, &r->buf[b]);
}

/* Part of an existing buffer. */
static rt_status upload_part(rt_gl_renderer *r, int b, uint64_t offset, uint64_t bytes, const void *data)
{
    r->uploaded += bytes;
    return rt_gl_buffer_upload(r->gl, &r->buf[b], offset, bytes, data);
}

void rt_gl_renderer_set_progress(rt_gl_renderer *r, int enabled) { r->progress_on = enabled; }

uint64_t rt_gl_renderer_take_uploaded(rt_gl_renderer *r)
{
    uint64_t n = r->uploaded;
    r->uploaded = 0;
    return n;
}

rt_status rt_gl_renderer_set_scene(rt_gl_renderer *r, const rt_accel *accel, const rt_render_data *rd)
{
    destroy_scene(r);
    if (accel->num_instances < accel->header.num_instances)
        return rt_fail(RT_ERR_INPUT, "GL renderer: accel has %u instance records for %u instances",
                       accel->num_instances, accel->header.num_instances);
    uint32_t num_nodes;
    const RtNode *nodes = rt_accel_kernel_nodes(accel, &num_nodes);
    rt_status st = upload(r, BUF_NODES, (uint64_t)num_nodes * sizeof(RtNode), nodes);
    if (st == RT_OK)
        st = upload(r, BUF_TRIS, (uint64_t)accel->num_tris * sizeof(RtTri), accel->tris);
    if (st == RT_OK)
        st = upload(r, BUF_INSTANCES, (uint64_t)accel->num_instances * sizeof(RtInstance), accel->instances);
    if (st == RT_OK)
        st = upload(r, BUF_HEADER, sizeof accel->header, &accel->header);
    if (st == RT_OK)
        st = upload(r, BUF_MATERIALS, rd->materials_bytes, rd->materials);
    if (st == RT_OK)
        st = upload(r, BUF_INST_MATERIALS, rd->inst_materials_bytes, rd->inst_materials);
    if (st == RT_OK)
        st = upload(r, BUF_TEXTURES, rd->textures_bytes, rd->textures);
    if (st == RT_OK)
        st = upload(r, BUF_TEXELS, rd->texels_bytes, rd->texels);
    if (st == RT_OK)
        st = upload(r, BUF_MESH_ATTRS, rd->mesh_attrs_bytes, rd->mesh_attrs);
    if (st == RT_OK)
        st = upload(r, BUF_INDICES, rd->indices_bytes, rd->indices);
    /* the vertex floats: positions, normals, uvs back to back */
    const uint64_t vf = (uint64_t)rd->positions_bytes + rd->normals_bytes + rd->uvs_bytes;
    if (st == RT_OK && vf / 4u > UINT32_MAX)
        st = rt_fail(RT_ERR_RUNTIME, "GL renderer: %llu vertex floats exceed 32-bit indices; use --backend cpu",
                     (unsigned long long)(vf / 4u));
    if (st == RT_OK)
        st = upload(r, BUF_VFLOATS, vf, NULL);
    if (st == RT_OK)
        st = upload_part(r, BUF_VFLOATS, 0, rd->positions_bytes, rd->positions);
    if (st == RT_OK)
        st = upload_part(r, BUF_VFLOATS, rd->positions_bytes, rd->normals_bytes, rd->normals);
    if (st == RT_OK)
        st = upload_part(r, BUF_VFLOATS, (uint64_t)rd->positions_bytes + rd->normals_bytes, rd->uvs_bytes, rd->uvs);
    if (st == RT_OK && rd->num_emitters)
        st = upload(r, BUF_EMITTERS, rd->emitters_bytes, rd->emitters);
    r->bases.positions = 0;
    r->bases.normals = (uint32_t)(rd->positions_bytes / 4u);
    r->bases.uvs = (uint32_t)((rd->positions_bytes + rd->normals_bytes) / 4u);
    if (st != RT_OK) {
        destroy_scene(r);
        return st;
    }
    r->have_scene = 1;
    return RT_OK;
}

rt_status rt_gl_renderer_update_scene(rt_gl_renderer *r, const rt_accel *accel, const rt_render_data *rd,
                                      const rt_gl_scene_change *ch)
{
    uint32_t num_nodes;
    const RtNode *nodes = rt_accel_kernel_nodes(accel, &num_nodes);
    /* anything but moved instances in a two-level accel of the uploaded shape: everything again */
    if (!r->have_scene || ch->everything || accel->flat || r->buf[BUF_NODES].size != (uint64_t)num_nodes * sizeof(RtNode) ||
        r->buf[BUF_INSTANCES].size != (uint64_t)accel->num_instances * sizeof(RtInstance) ||
        r->buf[BUF_TRIS].size != (uint64_t)accel->num_tris * sizeof(RtTri) ||
        (rd->num_emitters && r->buf[BUF_EMITTERS].size != rd->emitters_bytes))
        return rt_gl_renderer_set_scene(r, accel, rd);
    rt_status st = RT_OK;
    const uint32_t copies = num_nodes / (accel->num_nodes ? accel->num_nodes : 1u);
    /* CPU posing (core/pose.c) and refit, then each deformed mesh's own ranges: its triangles,
     * its tree in every rope-order copy, its vertices (the same triangles and tree shape: a refit
     * changes no count and no offset) */
    for (uint32_t mi = 0; ch->deformed && ch->scene && mi < ch->scene->num_meshes && mi < accel->num_meshes &&
                          st == RT_OK; ++mi) {
        if (!ch->scene->meshes[mi].deform)
            continue;
        const rt_accel_mesh *am = &accel->meshes[mi];
        st = upload_part(r, BUF_TRIS, (uint64_t)am->tri_offset * sizeof(RtTri), (uint64_t)am->tri_count * sizeof(RtTri),
                         accel->tris + am->tri_offset);
        for (uint32_t o = 0; o < copies && st == RT_OK; ++o) {
            const uint64_t first = (uint64_t)o * accel->num_nodes + am->node_offset;
            st = upload_part(r, BUF_NODES, first * sizeof(RtNode), (uint64_t)am->node_count * sizeof(RtNode),
                             nodes + first);
        }
        uint64_t pos, npos, nrm, nnrm;
        if (st == RT_OK && rt_render_data_deformed_range(rd, ch->scene, mi, &pos, &npos, &nrm, &nnrm)) {
            st = upload_part(r, BUF_VFLOATS, pos * sizeof(float), npos * sizeof(float), rd->positions + pos);
            if (st == RT_OK && nnrm)
                st = upload_part(r, BUF_VFLOATS, rd->positions_bytes + nrm * sizeof(float), nnrm * sizeof(float),
                                 rd->normals + nrm);
        }
    }
    if (ch->instances && st == RT_OK) {
        st = upload_part(r, BUF_INSTANCES, 0, r->buf[BUF_INSTANCES].size, accel->instances);
        if (st == RT_OK)
            st = upload_part(r, BUF_HEADER, 0, sizeof accel->header, &accel->header);
        /* the scene tree's nodes in each rope-order copy (the mesh trees stay) */
        for (uint32_t o = 0; o < copies && st == RT_OK; ++o) {
            const uint64_t first = (uint64_t)o * accel->num_nodes + accel->header.scene_node_offset;
            st = upload_part(r, BUF_NODES, first * sizeof(RtNode), (uint64_t)accel->header.scene_node_count * sizeof(RtNode),
                             nodes + first);
        }
    }
    if (st == RT_OK && ch->emitters && rd->num_emitters)
        st = upload_part(r, BUF_EMITTERS, 0, rd->emitters_bytes, rd->emitters);
    return st;
}

/* The frame's images, made again only when the size changes. */
static rt_status make_images(rt_gl_renderer *r, const RtFrame *f)
{
    if (r->img_w == f->width && r->img_h == f->height && r->img_lw == f->lo_width &&
        r->img_lh == f->lo_height && r->img_scale == f->scale && r->buf[BUF_GBUF].id)
        return RT_OK;
    destroy_images(r);
    const uint64_t full = (uint64_t)f->width * f->height, lo = (uint64_t)f->lo_width * f->lo_height;
    const uint64_t rows = f->scale == 1u ? 0u : (uint64_t)f->width * f->lo_height;
    const uint64_t up = f->scale == 1u ? 0u : full;
    /* lowres | rows | upsampled | colour; at scale 1 upsampled is lowres */
    if ((lo + rows + up + full) * sizeof(vec4) > (uint64_t)rt_gl_get_info(r->gl)->max_ssbo_block_size ||
        lo + rows + up + full > UINT32_MAX)
        return rt_fail(RT_ERR_RUNTIME, "GL renderer: the pass images of a %ux%u frame (%.1f MiB) exceed the "
                                       "driver's storage block size; use a smaller --size or --backend cpu",
                       f->width, f->height, (double)((lo + rows + up + full) * sizeof(vec4)) / 1048576.0);
    r->bases.lowres = 0;
    r->bases.rows = (uint32_t)lo;
    r->bases.upsampled = f->scale == 1u ? 0u : (uint32_t)(lo + rows);
    r->bases.color = (uint32_t)(lo + rows + up);
    r->bases.pad0 = 0;
    rt_status st = rt_gl_buffer_create(r->gl, g_buf_names[BUF_GBUF], full * sizeof(RtGBufferTexel), NULL,
                                       &r->buf[BUF_GBUF]);
    if (st == RT_OK)
        st = rt_gl_buffer_create(r->gl, g_buf_names[BUF_IMAGES], (lo + rows + up + full) * sizeof(vec4), NULL,
                                 &r->buf[BUF_IMAGES]);
    if (st != RT_OK) {
        destroy_images(r);
        return st;
    }
    r->img_w = f->width;
    r->img_h = f->height;
    r->img_lw = f->lo_width;
    r->img_lh = f->lo_height;
    r->img_scale = f->scale;
    return RT_OK;
}

/* A pass's w x h grid in the renderer's tiles. */
static rt_gl_dispatch pass_grid(const rt_gl_renderer *r, uint32_t w, uint32_t h)
{
    rt_gl_dispatch d;
    memset(&d, 0, sizeof d);
    d.width = w;
    d.height = h;
    d.tile_width = d.tile_height = r->tile;
    return d;
}

/* The progress bar's callback, only where the bar can show: it waits for every tile (glFinish) */
static void on_progress(void *vr, uint32_t done, uint32_t total)
{
    rt_gl_renderer *r = vr;
    rt_progress_update(&r->bar, r->bar_pass, done, total);
}

static void progress_grid(rt_gl_renderer *r, rt_gl_dispatch *d, const char *pass)
{
    if (!r->bar.enabled)
        return;
    snprintf(r->bar_pass, sizeof r->bar_pass, "%s", pass);
    d->progress = on_progress;
    d->user = r;
}

static rt_status run_pass(rt_gl_renderer *r, rt_pass p, uint32_t w, uint32_t h)
{
    rt_gl_dispatch d = pass_grid(r, w, h);
    progress_grid(r, &d, g_pass_name[p]);
    rt_status st = rt_gl_timer_begin(r->gl, g_pass_name[p]);
    if (st == RT_OK)
        st = rt_gl_dispatch_run(r->gl, r->aov_on && p == RT_PASS_GBUFFER ? r->aov_prog[0] : r->prog[p], &d);
    if (st == RT_OK)
        st = rt_gl_timer_end(r->gl);
    return st;
}

/* A path-tracing pass (indirect, retrace: prog is an indirect.comp program, its rt_retrace set to
 * pass == RT_PASS_RETRACE) over a w x h grid as sample ranges of at most spp_per_dispatch paths:
 * every range is a whole tiled dispatch that continues the running sums of the one before
 * (indirect.h's rt_indirect_chunk), so the image is the same for every split. */
static rt_status run_paths(rt_gl_renderer *r, rt_pass pass, rt_gl_program *prog, GLint range, uint32_t w,
                           uint32_t h, uint32_t spp)
{
    const GLint mode = rt_glt.GetUniformLocation(prog->id, "rt_retrace");
    if (mode < 0)
        return rt_fail(RT_ERR_RUNTIME, "GL renderer: shaders/indirect.comp has no uniform rt_retrace");
    rt_glt.ProgramUniform1ui(prog->id, mode, pass == RT_PASS_RETRACE ? 1u : 0u);
    const uint32_t chunk = r->spp_per_dispatch ? r->spp_per_dispatch : spp;
    rt_gl_dispatch d = pass_grid(r, w, h);
    rt_status st = rt_gl_timer_begin(r->gl, g_pass_name[pass]);
    uint32_t s0 = 0;
    do { /* at least once: the last range writes the mean (or 0 paths, 0) */
        const uint32_t s1 = spp - s0 < chunk ? spp : s0 + chunk;
        char what[64];
        snprintf(what, sizeof what, "indirect %u/%u", s1, spp);
        progress_grid(r, &d, what);
        rt_glt.ProgramUniform2ui(prog->id, range, s0, s1);
        if (st == RT_OK)
            st = rt_gl_dispatch_run(r->gl, prog, &d);
        s0 = s1;
    } while (st == RT_OK && s0 < spp);
    if (st == RT_OK)
        st = rt_gl_timer_end(r->gl);
    return st;
}

/* The indirect or the re-trace pass (indirect.comp runs both): the statistics program of the
 * frame's NEE setting while one runs, else the normal one. */
static rt_status run_path_pass(rt_gl_renderer *r, rt_pass pass, const RtFrame *f)
{
    const int nee = (f->flags & RT_FRAME_NEE) != 0u;
    const int re = pass == RT_PASS_RETRACE;
    const uint32_t w = re ? f->width : f->lo_width, h = re ? f->height : f->lo_height;
    const uint32_t spp = re ? rt_retrace_frame(*f).spp : f->spp;
    if (r->aov_on)
        return run_paths(r, pass, r->aov_prog[1 + nee], r->aov_range[1 + nee], w, h, spp);
    return run_paths(r, pass, nee ? r->prog_nee : r->prog[RT_PASS_INDIRECT], nee ? r->sample_range_nee : r->sample_range,
                     w, h, spp);
}

/* One attempt at the passes of a frame; *cut: the loop guard tripped (the images are wrong). */
static rt_status run_frame(rt_gl_renderer *r, const RtFrame *f, int *cut)
{
    *cut = 0;
    rt_status st = rt_gl_guard_clear(r->gl);
    if (st == RT_OK)
        st = run_pass(r, RT_PASS_GBUFFER, f->width, f->height);
    if (st == RT_OK)
        st = run_path_pass(r, RT_PASS_INDIRECT, f);
    if (st == RT_OK && f->scale > 1u)
        st = run_pass(r, RT_PASS_ROWS, f->width, f->lo_height);
    if (st == RT_OK && f->scale > 1u)
        st = run_pass(r, RT_PASS_COLS, f->width, f->height);
    if (st == RT_OK && rt_frame_retraces(*f))
        st = run_path_pass(r, RT_PASS_RETRACE, f);
    if (st == RT_OK)
        st = run_pass(r, RT_PASS_COMPOSE, f->width, f->height);
    if (st == RT_OK)
        st = rt_gl_guard_read(r->gl, cut);
    return st;
}

static rt_status download(rt_gl_renderer *r, int b, uint64_t offset, void **dst, uint64_t bytes)
{
    *dst = malloc(bytes ? bytes : 1);
    if (!*dst)
        return rt_fail(RT_ERR_RUNTIME, "GL renderer: out of memory reading back the %s", g_buf_names[b]);
    return rt_gl_buffer_download(r->gl, &r->buf[b], offset, bytes, *dst);
}

rt_status rt_gl_renderer_render(rt_gl_renderer *r, const RtFrame *frame, rt_cpu_images *out,
                                double pass_ms[RT_PASS_COUNT])
{
    if (out)
        memset(out, 0, sizeof *out);
    const uint32_t w = frame->width, h = frame->height;
    const uint32_t lw = frame->lo_width, lh = frame->lo_height, s = frame->scale;
    /* the same consistency rule as the CPU backend */
    if (w == 0 || h == 0 || (s != 1u && s != 2u && s != 4u) || lw == 0 || lh == 0 || (lw - 1u) * s >= w ||
        (lh - 1u) * s >= h || (s == 1u && (lw != w || lh != h)))
        return rt_fail(RT_ERR_INPUT, "GL renderer: inconsistent frame (%ux%u, scale %u, indirect %ux%u)", w, h,
                       s, lw, lh);
    if (!r->have_scene)
        return rt_fail(RT_ERR_INPUT, "GL renderer: no scene uploaded");
    if ((frame->flags & RT_FRAME_NEE) && (!r->buf[BUF_EMITTERS].id || frame->num_emitters == 0))
        return rt_fail(RT_ERR_INPUT, "GL renderer: a next-event frame for a scene uploaded without emitters");
    rt_status st = RT_OK;
    if ((frame->flags & RT_FRAME_NEE) && !r->prog_nee) {
        int n = 0;
        st = make_program(r, g_pass_entry[RT_PASS_INDIRECT], "#define RT_INDIRECT_NEE 1\n", &r->prog_nee);
        if (st == RT_OK)
            st = rt_gl_layout_check(r->prog_nee, rt_gl_layout_kernels, rt_gl_layout_kernels_count, &n);
        if (st == RT_OK && (r->sample_range_nee = rt_glt.GetUniformLocation(r->prog_nee->id, "rt_sample_range")) < 0)
            st = rt_fail(RT_ERR_RUNTIME, "GL renderer: shaders/indirect.comp has no uniform rt_sample_range");
        r->layouts_checked += n;
        if (st != RT_OK) {
            rt_gl_program_release(r->prog_nee);
            r->prog_nee = NULL;
            return st;
        }
    }
    st = make_images(r, frame);
    if (st != RT_OK)
        return st;
    consts c;
    c.frame = *frame;
    c.frame.tile_x0 = 0; /* the entry points add the dispatch layer's rt_tile_origin themselves */
    c.frame.tile_y0 = 0;
    c.bases = r->bases;
    if (!r->buf[BUF_CONSTS].id)
        st = rt_gl_buffer_create(r->gl, g_buf_names[BUF_CONSTS], sizeof c, &c, &r->buf[BUF_CONSTS]);
    else
        st = rt_gl_buffer_upload(r->gl, &r->buf[BUF_CONSTS], 0, sizeof c, &c);
    r->uploaded += sizeof c;
    if (st != RT_OK)
        return st;
    for (int b = 0; b < BUF_COUNT; ++b)
        if (r->buf[b].id)
            rt_gl_buffer_bind(r->gl, &r->buf[b], (uint32_t)b);

    /* A driver that cuts loops short (loop_guard.h) gets fewer paths per dispatch until the frame
     * is whole; the split is kept for later frames. Only the path-tracing passes (indirect,
     * retrace) can be split. */
    rt_gl_pass_time times[RT_GL_MAX_PASSES];
    int nt = 0, cut = 1;
    rt_progress_begin(&r->bar, r->progress_on);
    while (st == RT_OK && cut) {
        const double t0 = host_ms();
        st = run_frame(r, frame, &cut); /* ends with the guard's read: the GPU has finished */
        r->wall_ms = host_ms() - t0;
        if (st == RT_OK)
            st = rt_gl_timer_collect(r->gl, times, RT_GL_MAX_PASSES, &nt);
        if (st != RT_OK || !cut)
            break;
        const uint32_t chunk = r->spp_per_dispatch ? r->spp_per_dispatch : frame->spp;
        if (chunk <= 1u || r->spp_fixed) {
            rt_progress_end(&r->bar);
            return rt_fail(RT_ERR_RUNTIME,
                           "GL renderer: %s cut shader loops short (llvmpipe ends all loops of a group of "
                           "invocations after 65535 iterations) with %u path%s per dispatch, %ux%u, %u bounces; "
                           "use --backend cpu",
                           rt_gl_get_info(r->gl)->renderer, chunk, chunk == 1u ? "" : "s", w, h, frame->bounces);
        }
        r->spp_per_dispatch = chunk / 4u > 1u ? chunk / 4u : 1u;
    }
    rt_progress_end(&r->bar);
    if (st != RT_OK)
        return st;
    double ms[RT_PASS_COUNT] = {0}, total = 0.0;
    for (int i = 0; i < nt; ++i)
        for (int p = 0; p < RT_PASS_COUNT; ++p)
            if (!strcmp(times[i].pass, g_pass_name[p])) {
                ms[p] = times[i].ms;
                total += times[i].ms;
            }
    if (pass_ms)
        memcpy(pass_ms, ms, sizeof ms);
    if (!out)
        return RT_OK;
    out->width = w;
    out->height = h;
    out->lo_width = lw;
    out->lo_height = lh;
    out->scale = s;
    memcpy(out->pass_ms, ms, sizeof ms);
    out->total_ms = total;
    const uint64_t full = (uint64_t)w * h, lo = (uint64_t)lw * lh;
    const uint64_t v4 = sizeof(vec4);
    st = download(r, BUF_GBUF, 0, (void **)&out->gbuf, full * sizeof(RtGBufferTexel));
    if (st == RT_OK)
        st = download(r, BUF_IMAGES, (uint64_t)r->bases.lowres * v4, (void **)&out->lowres, lo * v4);
    if (st == RT_OK && s > 1u)
        st = download(r, BUF_IMAGES, (uint64_t)r->bases.rows * v4, (void **)&out->rows, (uint64_t)w * lh * v4);
    if (st == RT_OK && s > 1u)
        st = download(r, BUF_IMAGES, (uint64_t)r->bases.upsampled * v4, (void **)&out->upsampled, full * v4);
    if (st == RT_OK && s == 1u)
        out->upsampled = out->lowres;
    if (st == RT_OK)
        st = download(r, BUF_IMAGES, (uint64_t)r->bases.color * v4, (void **)&out->color, full * v4);
    if (st != RT_OK)
        rt_cpu_images_free(out);
    return st;
}

/* A statistics program (stats_aov.h) of pass p: slot 0 gbuffer, 1 and 2 indirect without and
 * with the light samples. */
static rt_status make_aov_program(rt_gl_renderer *r, int slot)
{
    if (r->aov_prog[slot])
        return RT_OK;
    static const char *const own[3] = {"#define RT_AOV_STATS 1\n", "#define RT_AOV_STATS 1\n#define RT_INDIRECT_NEE 0\n",
                                       "#define RT_AOV_STATS 1\n#define RT_INDIRECT_NEE 1\n"};
    int n = 0;
    rt_status st = make_program(r, g_pass_entry[slot ? RT_PASS_INDIRECT : RT_PASS_GBUFFER], own[slot], &r->aov_prog[slot]);
    if (st == RT_OK)
        st = rt_gl_layout_check(r->aov_prog[slot], rt_gl_layout_kernels, rt_gl_layout_kernels_count, &n);
    r->layouts_checked += n;
    if (st == RT_OK && slot && (r->aov_range[slot] = rt_glt.GetUniformLocation(r->aov_prog[slot]->id, "rt_sample_range")) < 0)
        st = rt_fail(RT_ERR_RUNTIME, "GL renderer: shaders/indirect.comp has no uniform rt_sample_range");
    if (st != RT_OK) {
        rt_gl_program_release(r->aov_prog[slot]);
        r->aov_prog[slot] = NULL;
    }
    return st;
}

rt_status rt_gl_renderer_render_stats(rt_gl_renderer *r, const RtFrame *frame, rt_cpu_images *out)
{
    memset(out, 0, sizeof *out);
    if (r->defines[0])
        return rt_fail(RT_ERR_INPUT, "GL renderer: statistics frames need the normal programs, not a variant");
    if (rt_aov_frame_check("GL renderer", frame))
        return RT_ERR_INPUT;
    const int nee = (frame->flags & RT_FRAME_NEE) != 0u;
    rt_status st = make_aov_program(r, 0);
    if (st == RT_OK)
        st = make_aov_program(r, 1 + nee);
    const uint64_t words = rt_aov_frame_words(frame);
    uint32_t *aov = st == RT_OK ? malloc(words ? words * sizeof *aov : 1u) : NULL;
    if (st == RT_OK && !aov)
        st = rt_fail(RT_ERR_RUNTIME, "GL renderer: out of memory for the statistics records");
    if (st == RT_OK)
        st = rt_gl_guard_aov_begin(r->gl, words);
    if (st == RT_OK) {
        r->aov_on = 1;
        st = rt_gl_renderer_render(r, frame, out, NULL);
        r->aov_on = 0;
        if (st == RT_OK)
            st = rt_gl_guard_aov_read(r->gl, aov, words);
        rt_status end = rt_gl_guard_log_end(r->gl);
        st = st == RT_OK ? end : st;
    }
    if (st != RT_OK) {
        free(aov);
        rt_cpu_images_free(out);
        return st;
    }
    out->aov = aov;
    out->aov_bounces = frame->bounces;
    out->aov_retrace = rt_frame_retraces(*frame);
    return RT_OK;
}

/* ------------------------------------------------------------------ the CLI's frame loop */
static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double median(double *v, uint32_t n)
{
    qsort(v, n, sizeof *v, cmp_double);
    return n % 2u ? v[n / 2u] : 0.5 * (v[n / 2u - 1u] + v[n / 2u]);
}

rt_status rt_gl_render_frames(const rt_gl_render_run *run, const rt_accel *accel,
                              const rt_render_data *rd, const RtFrame *frame, rt_cpu_images *out,
                              FILE *report)
{
    memset(out, 0, sizeof *out);
    const uint32_t frames = run->frames ? run->frames : 1u;
    rt_gl_desc desc;
    rt_gl_desc_init(&desc);
    desc.platform = run->platform;
    rt_gl *gl = NULL;
    rt_gl_renderer *r = NULL;
    double *samples = NULL;
    rt_status st = rt_gl_create(&desc, &gl);
    if (st == RT_OK)
        st = rt_gl_renderer_create(gl, run->tile, &r);
    if (st == RT_OK)
        st = rt_gl_renderer_set_scene(r, accel, rd);
    if (st == RT_OK) /* not for --repeat: waiting for every tile would change what it times */
        rt_gl_renderer_set_progress(r, !run->quiet && frames == 1u);
    const uint32_t counted = frames > 1u ? frames - 1u : 1u;
    if (st == RT_OK && !(samples = calloc((size_t)counted * (RT_PASS_COUNT + 1), sizeof *samples)))
        st = rt_fail(RT_ERR_RUNTIME, "GL renderer: out of memory");
    for (uint32_t i = 0; i < frames && st == RT_OK; ++i) {
        double ms[RT_PASS_COUNT];
        const int last = i + 1u == frames;
        st = rt_gl_renderer_render(r, frame, last ? out : NULL, ms);
        if (st == RT_OK && (frames == 1u || i > 0u))
            for (int p = 0; p <= RT_PASS_COUNT; ++p)
                samples[(size_t)p * counted + (frames == 1u ? 0u : i - 1u)] =
                    p < RT_PASS_COUNT ? ms[p] : rt_gl_renderer_last_wall_ms(r);
    }
    if (st == RT_OK && run->stats) {
        rt_cpu_images si = {0};
        st = rt_gl_renderer_render_stats(r, frame, &si);
        const char *differs = st == RT_OK ? rt_cpu_images_adopt_stats(out, &si) : NULL;
        if (st != RT_OK)
            rt_cpu_images_free(&si);
        if (differs)
            st = rt_fail(RT_ERR_RUNTIME, "GL renderer: the statistics programs' %s image differs from the normal "
                                         "programs' (core/kernels/stats_aov.h must not change an image)", differs);
    }
    if (st == RT_OK) {
        double total = 0.0;
        for (int p = 0; p < RT_PASS_COUNT; ++p) {
            out->pass_ms[p] = median(samples + (size_t)p * counted, counted);
            total += out->pass_ms[p];
        }
        out->total_ms = total;
        const double wall = median(samples + (size_t)RT_PASS_COUNT * counted, counted);
        /* Rays: one primary ray a pixel; bounce rays at most spp x bounces for every low-res
         * pixel whose G-buffer sample is a hit (a path that leaves the scene stops early). */
        uint64_t lo_hits = 0;
        for (uint32_t ly = 0; ly < frame->lo_height; ++ly)
            for (uint32_t lx = 0; lx < frame->lo_width; ++lx) {
                uint32_t x = lx * frame->scale < frame->width ? lx * frame->scale : frame->width - 1u;
                uint32_t y = ly * frame->scale < frame->height ? ly * frame->scale : frame->height - 1u;
                lo_hits += out->gbuf[(size_t)y * frame->width + x].inst != RT_INVALID_ID;
            }
        const double primary = (double)frame->width * frame->height;
        const double bounce = (double)lo_hits * frame->spp * frame->bounces;
        const double g = out->pass_ms[RT_PASS_GBUFFER], ind = out->pass_ms[RT_PASS_INDIRECT];
        uint64_t traced_g[3], traced_i[3], traced_r[3];
        rt_cpu_images_traced(out, traced_g, traced_i, traced_r);
        const double rt_ms = out->pass_ms[RT_PASS_RETRACE];
        if (report && !run->quiet) {
            const rt_gl_info *info = rt_gl_get_info(gl);
            fprintf(report, "render: GL %s (%s), %s; %u frame%s%s\n", info->renderer, info->version,
                    info->display, frames, frames > 1u ? "s" : "",
                    frames > 1u ? ", medians after 1 warm-up" : "");
            const char *timer = rt_gl_timer_uses_wall(gl) ? "host clock" : "GPU timestamps";
            const uint32_t chunk = rt_gl_renderer_spp_per_dispatch(r) ? rt_gl_renderer_spp_per_dispatch(r) : frame->spp;
            fprintf(report, "render: %s ms gbuffer %.3f, indirect %.3f, rows %.3f, cols %.3f, retrace %.3f, "
                            "compose %.3f (sum %.3f, frame %.3f); primary %.1f Mrays/s, bounce <= %.1f Mrays/s; "
                            "%u path%s per indirect dispatch\n",
                    timer, out->pass_ms[RT_PASS_GBUFFER], out->pass_ms[RT_PASS_INDIRECT], out->pass_ms[RT_PASS_ROWS],
                    out->pass_ms[RT_PASS_COLS], rt_ms, out->pass_ms[RT_PASS_COMPOSE], total, wall,
                    g > 0.0 ? primary / (g * 1e3) : 0.0, ind > 0.0 ? bounce / (ind * 1e3) : 0.0, chunk,
                    chunk == 1u ? "" : "s");
            fprintf(report, "gl-bench: frames %u gbuffer_ms %.4f indirect_ms %.4f rows_ms %.4f cols_ms %.4f "
                            "compose_ms %.4f retrace_ms %.4f primary_rays %.0f bounce_rays_max %.0f scene_bytes %llu "
                            "frame_ms %.4f timer %s spp_per_dispatch %u",
                    counted, out->pass_ms[RT_PASS_GBUFFER], out->pass_ms[RT_PASS_INDIRECT], out->pass_ms[RT_PASS_ROWS],
                    out->pass_ms[RT_PASS_COLS], out->pass_ms[RT_PASS_COMPOSE], rt_ms, primary, bounce,
                    (unsigned long long)rt_gl_renderer_scene_bytes(r), wall,
                    rt_gl_timer_uses_wall(gl) ? "wall" : "query", chunk);
            /* from the untimed statistics frame: rays traced, not issued */
            if (out->aov)
                fprintf(report, " gbuffer_traced %llu indirect_traced %llu retrace_traced %llu",
                        (unsigned long long)traced_g[2], (unsigned long long)traced_i[2],
                        (unsigned long long)traced_r[2]);
            fprintf(report, "\n");
            if (out->aov)
                fprintf(report, "render: traced (one statistics frame) gbuffer %llu rays, %.1f Mrays/s; indirect %llu "
                                "rays, %.1f Mrays/s; retrace %llu rays, %.1f Mrays/s\n",
                        (unsigned long long)traced_g[2], g > 0.0 ? (double)traced_g[2] / (g * 1e3) : 0.0,
                        (unsigned long long)traced_i[2], ind > 0.0 ? (double)traced_i[2] / (ind * 1e3) : 0.0,
                        (unsigned long long)traced_r[2], rt_ms > 0.0 ? (double)traced_r[2] / (rt_ms * 1e3) : 0.0);
        }
    }
    free(samples);
    rt_gl_renderer_release(r);
    if (gl)
        rt_gl_release(gl);
    return st;
}
