/* rt_gl_render.h - the GL compute renderer: the passes of core/kernels/render_layout.h from the
 * very kernel sources the CPU backend compiles (shaders/NAME.comp are entry points only).
 *
 * Same order and the same pass images as backend_cpu/cpu_render.c: gbuffer (full res) ->
 * indirect (lo res) -> rows, cols (scale 2 only; at scale 1 the upsampled image is the indirect
 * image) -> compose. The images are returned in the CPU backend's rt_cpu_images, so callers
 * (the CLI's render, the cross-backend tests) treat both backends alike; only the struct is
 * shared, the GL library calls nothing in backend_cpu.
 *
 * Upload: only what the scene uses, the node/triangle/instance arrays of rt_accel and the
 * arrays of rt_render_data (which holds only used textures and vertex attributes); each buffer
 * is checked against GL_MAX_SHADER_STORAGE_BLOCK_SIZE (rt_gl_buffer_create: a clear error that
 * suggests --backend cpu). At start-up every program's std430 layout is checked against the C
 * structs of layout.h and render_layout.h (rt_gl_layout_check). Dispatches are tiled; every
 * pass is timed with GL timestamp queries. */
#ifndef RT_GL_RENDER_H
#define RT_GL_RENDER_H
#include <stdint.h>
#include <stdio.h>
#include "rt_gl.h"
#include "core/rt_accel.h"
#include "core/rt_render_data.h"
#include "backend_cpu/rt_cpu.h"
#include "core/kernels/traverse.h"

/* Tile side (pixels of each pass's own grid) of one dispatch: about one wave of a large GPU
 * (262k invocations), and a few seconds at most of llvmpipe at 1080p. */
#define RT_GL_RENDER_DEFAULT_TILE 512u

/* SSBO bindings shaders/rays.comp adds to layout.h's (0..3). */
#define RT_GL_BINDING_RAYS_IN 18u
#define RT_GL_BINDING_RAYS_OUT 19u

typedef struct rt_gl_renderer rt_gl_renderer;

/* Compiles the five pass programs on the current context of gl and checks their layouts.
 * tile: 0 for RT_GL_RENDER_DEFAULT_TILE. */
rt_status rt_gl_renderer_create(rt_gl *gl, uint32_t tile, rt_gl_renderer **out);
/* The same programs compiled with 'defines' (GLSL lines, may be NULL) before their own: a
 * variant such as the step log's (rt_gl_debug.h), from the same sources at run time. */
rt_status rt_gl_renderer_create_variant(rt_gl *gl, uint32_t tile, const char *defines, rt_gl_renderer **out);
void rt_gl_renderer_release(rt_gl_renderer *r);
/* Number of (program, struct) pairs the start-up layout check compared. */
int rt_gl_renderer_layouts_checked(const rt_gl_renderer *r);

/* Uploads the scene (replacing an earlier one). accel and rd must describe the same scene. */
rt_status rt_gl_renderer_set_scene(rt_gl_renderer *r, const rt_accel *accel, const rt_render_data *rd);
/* What changed since the scene was uploaded, for rt_gl_renderer_update_scene. */
typedef struct rt_gl_scene_change {
    int everything; /* upload it all again (rt_gl_renderer_set_scene) */
    int instances;  /* instances moved: the instance records, the header and the scene tree */
    int emitters;   /* the emitter table (next-event estimation: world areas move with instances) */
    int deformed;   /* deformed meshes were posed and their trees refit: their triangles, their
                       trees' nodes in every rope-order copy and their vertex positions and normals */
    const rt_scene *scene; /* with deformed: the posed scene (which meshes are deformed) */
} rt_gl_scene_change;
/* Per frame: only what ch names (the scene tree's nodes in every rope-order copy, never the mesh
 * trees, triangles or render data but a deformed mesh's); the whole scene instead where the accel's
 * shape differs from the uploaded one (node, triangle, instance or emitter counts) or it is flat. */
rt_status rt_gl_renderer_update_scene(rt_gl_renderer *r, const rt_accel *accel, const rt_render_data *rd,
                                      const rt_gl_scene_change *ch);
/* A progress bar on stderr while a frame renders (rt_progress.h: only on a terminal, after a
 * second). It waits for every tile, so timing runs leave it off (the default). */
void rt_gl_renderer_set_progress(rt_gl_renderer *r, int enabled);
/* Bytes sent to the GPU (scene data and frame constants) since the last call; resets the count. */
uint64_t rt_gl_renderer_take_uploaded(rt_gl_renderer *r);
/* Bytes of scene data on the GPU. */
uint64_t rt_gl_renderer_scene_bytes(const rt_gl_renderer *r);

/* Runs the passes of one frame. out (may be NULL: nothing is read back) receives the pass
 * images like rt_cpu_render's, with pass_ms the GPU time of each pass (GL timer queries) and
 * total_ms their sum. pass_ms (may be NULL) receives the same GPU times. */
rt_status rt_gl_renderer_render(rt_gl_renderer *r, const RtFrame *frame, rt_cpu_images *out,
                                double pass_ms[RT_PASS_COUNT]);

/* The same frame through the G-buffer and indirect programs compiled with RT_AOV_STATS
 * (core/kernels/stats_aov.h; compiled on the first call): the same images, bit for bit, and
 * out->aov, the records behind the loop guard's words at binding 15 for this frame. Untimed:
 * pass_ms are those of the statistics programs. Not on a variant renderer (the step log's
 * array and the records cannot share the binding). */
rt_status rt_gl_renderer_render_stats(rt_gl_renderer *r, const RtFrame *frame, rt_cpu_images *out);

/* Host time of the last rt_gl_renderer_render's passes (submission to the GPU's finish, reads
 * back excluded): the check that the per-pass times add up. */
double rt_gl_renderer_last_wall_ms(const rt_gl_renderer *r);
/* Paths per indirect dispatch (0: all of a frame's). It starts at $RT_GL_SPP_PER_DISPATCH or 0
 * and falls by 4x whenever the loop guard (core/kernels/loop_guard.h) finds a frame cut short;
 * the frame is then rendered again. Any split gives the same image. */
uint32_t rt_gl_renderer_spp_per_dispatch(const rt_gl_renderer *r);

/* What `ropetrace render --backend gl` runs: a context on 'platform', the renderer, the scene,
 * then 'frames' frames (frames > 1: the first is a warm-up, not counted; out->pass_ms are the
 * per-pass medians of the others), the last frame's images in out. Unless quiet, a summary goes
 * to 'report': the GL renderer, the per-pass medians and the primary and bounce Mrays/s, plus
 * one machine-readable line starting with "gl-bench:" (with run->stats also gbuffer_traced and
 * indirect_traced: the rays the passes traced, stats_aov.h's totals). */
typedef struct rt_gl_render_run {
    rt_gl_platform platform;
    uint32_t frames; /* >= 1 */
    uint32_t tile;   /* 0: default */
    int quiet;
    /* 1: after the timed frames one untimed statistics frame (rt_gl_renderer_render_stats), whose
     * images must equal the last timed frame's: its records in out->aov, its traced rays per pass
     * in the report (the timing stays the normal programs') */
    int stats;
} rt_gl_render_run;

rt_status rt_gl_render_frames(const rt_gl_render_run *run, const rt_accel *accel,
                              const rt_render_data *rd, const RtFrame *frame, rt_cpu_images *out,
                              FILE *report);

/* ------------------------------------------------------------- batch rays (gl_rays.c) */
/* The roped traversal of shaders/rays.comp over n rays (the accel's arrays uploaded for the
 * call), in batches within the driver's buffer limit. any = 0: closest hits; any = 1: occlusion,
 * written like `rays --any-hit` writes them (t = 0, prim = inst = RT_INVALID_ID for an occluded
 * ray, a miss otherwise). nodes (may be NULL): nodes visited per ray. gpu_ms (may be NULL): the
 * GPU time of the dispatches (GL timer queries), uploads and readbacks excluded. */
rt_status rt_gl_trace_rays(rt_gl *gl, const rt_accel *accel, const RtRay *rays, size_t n, int any,
                           RtHit *hits, uint32_t *nodes, double *gpu_ms);
/* The same on a context of its own on 'platform' (what `rays --backend gl` runs); *renderer
 * (may be NULL) gets the GL renderer's name, for the stats line. */
rt_status rt_gl_trace_rays_run(rt_gl_platform platform, const rt_accel *accel, const RtRay *rays, size_t n,
                               int any, RtHit *hits, uint64_t *nodes_total, double *gpu_ms,
                               char *renderer, size_t renderer_size);

#endif
