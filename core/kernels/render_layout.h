/* render_layout.h - what the render passes read and write, declared once for C and GLSL (std430).
 * The geometry and BVH buffers are in layout.h; the same rules hold here (no vec3 in buffers,
 * 16-byte multiples, sizes asserted in C and checked against the GL program at start-up).
 *
 * The pipeline (paper Section 3.3, Figure 10), one kernel per pass, each a function of one pixel:
 *   gbuffer   full resolution, ray cast from the camera          -> b_gbuf      (RtGBufferTexel)
 *   indirect  lo resolution (lo_width = ceil(width/scale) x lo_height = ceil(height/scale));
 *             pixel (lx, ly) continues the G-buffer sample at (lx*scale, ly*scale);
 *             demodulated radiance (indirect.h), w = 1 for a hit, 0 for a miss -> RT_LOWRES (float[4])
 *   up rows   width x lo_height: upsampling along rows (upsample.h) -> RT_ROWS (float[4], w: valid)
 *   up cols   width x height: upsampling along columns        -> RT_UPSAMPLED (float[4], w: valid)
 *   compose   emission + remodulated indirect, linear radiance   -> b_images at b_bases.color (GL) (float[4])
 * At scale 1 the upsampling passes are skipped and RT_UPSAMPLED is the RT_LOWRES image. */
#ifndef RT_KERNELS_RENDER_LAYOUT_H
#define RT_KERNELS_RENDER_LAYOUT_H
#include "layout.h"

/* A material, factors pre-multiplied (emissive includes KHR_materials_emissive_strength).
 * Texture fields index b_textures, -1 for none. */
RT_STRUCT_BEGIN(RtMaterial)
    float base_color[4];
    float emissive[3];
    float metallic;
    float roughness;
    int base_color_tex;
    int metal_rough_tex;
    int emissive_tex;
RT_STRUCT_END(RtMaterial)

/* One emissive triangle (instance, prim id) in Vose's alias table over the emitters (built by
 * core/render_data.c, read by light.h): entry i is kept with probability prob, else its alias
 * is taken. Only uploaded for --nee on a scene with emitters. */
RT_STRUCT_BEGIN(RtEmitter)
    uint inst;
    uint prim;
    uint alias;
    float prob;
RT_STRUCT_END(RtEmitter)

/* A texture in the atlas b_texels (one uint per RGBA8 texel, R in the low byte), row-major from
 * the top row, starting at texel 'offset'. flags: RT_TEX_*. */
RT_STRUCT_BEGIN(RtTexture)
    uint offset;
    uint width;
    uint height;
    uint flags;
RT_STRUCT_END(RtTexture)
#define RT_TEX_SRGB 1u
#define RT_TEX_NEAREST 2u
#define RT_TEX_WRAP_S_SHIFT 2u /* 2 bits each: RT_WRAP_* */
#define RT_TEX_WRAP_T_SHIFT 4u
#define RT_WRAP_REPEAT 0u
#define RT_WRAP_CLAMP 1u
#define RT_WRAP_MIRROR 2u

/* Shading attributes of a unique mesh (one per rt_mesh, indexed by RtInstance.mesh). Its
 * triangles start at index_offset in b_indices, 4 uints per prim id in prim id order: the three
 * vertex indices and the submesh (the glTF primitive, which selects the material; a hit carries
 * only (inst, prim)). Vertex i's object-space position is RT_POSITION_F(kg, 3 * (vertex_offset + i) ..),
 * its normal RT_NORMAL_F(kg, 3 * (normal_offset + i) ..) and its uv RT_UV_F(kg, 2 * (uv_offset + i) ..);
 * meshes without normals or uvs (or whose materials sample no texture) upload none (flags). */
RT_STRUCT_BEGIN(RtMeshAttr)
    uint index_offset;
    uint vertex_offset;
    uint normal_offset;
    uint uv_offset;
    uint flags;
    uint num_vertices;
    uint num_prims;
    uint pad0;
RT_STRUCT_END(RtMeshAttr)
#define RT_MESH_INDEX_STRIDE 4u
#define RT_MESH_HAS_NORMALS 1u
#define RT_MESH_HAS_UVS 2u

/* Per-frame constants. The camera ray of pixel (x, y) has origin cam_pos and direction
 * cam_fwd + cam_right * sx + cam_up * sy with (sx, sy) the pixel centre on the image plane at
 * distance 1 (cam_right and cam_up already scaled by tan(fov/2) and the aspect), not normalised:
 * so a hit's t is its view-space depth. */
RT_STRUCT_BEGIN(RtFrame)
    float cam_pos[3];
    uint width;
    float cam_fwd[3];
    uint height;
    float cam_right[3];
    uint lo_width;
    float cam_up[3];
    uint lo_height;
    float env[3];
    uint seed;
    uint spp;
    uint bounces;
    uint scale;           /* 1, 2 or 4: indirect resolution divisor per axis */
    uint flags;           /* RT_FRAME_* */
    float sigma_spatial;  /* joint bilateral: s of f(x) = exp(-(2x/s)^2), full-res pixels */
    float sigma_depth;    /* range term, relative depth */
    float sigma_normal;   /* range term, normal exponent */
    uint upsample;        /* RT_UPSAMPLE_* */
    uint radius;          /* upsampling half-width in full-res pixels */
    uint tile_x0;         /* dispatch tile origin (pixels of the pass's own grid) */
    uint tile_y0;
    uint num_emitters;    /* RT_FRAME_NEE: entries of b_emitters */
    float light_norm;     /* RT_FRAME_NEE: 1 / sum of the emitters' selection weights (light.h) */
    uint aov_vertex_base; /* stats_aov.h: the first path-vertex record of the pass (rt_frame_make:
                           * width * height; rt_retrace_frame: after the indirect pass's) */
    uint pad1;
    uint pad2;
RT_STRUCT_END(RtFrame)
/* flags: RT_FRAME_NEE: the indirect pass samples emitters too (light.h; only set when the scene
 * has emitters and b_emitters is bound). */
#define RT_FRAME_NEE 1u
#define RT_UPSAMPLE_NEAREST 0u
#define RT_UPSAMPLE_BILINEAR 1u
#define RT_UPSAMPLE_JOINT_BILATERAL 2u
#define RT_UPSAMPLE_RETRACE 3u /* joint-bilateral + the re-trace pass (upsample.h) */
/* whether frame f runs the re-trace pass (retrace.h): retrace upsampling at scale 2 or 4. False
 * for the frame the re-traced paths see (rt_retrace_frame: scale 1). */
RT_FN bool rt_frame_retraces(RtFrame f) { return f.upsample == RT_UPSAMPLE_RETRACE && f.scale > 1u; }

/* One full-resolution G-buffer sample. A miss has inst = prim = RT_INVALID_ID, depth = +inf,
 * emission = the environment, every other field 0. depth is the camera ray's t (view-space
 * depth). */
RT_STRUCT_BEGIN(RtGBufferTexel)
    float pos[3];
    float depth;
    float ng[3];          /* geometric normal, world space, unit, facing the camera ray */
    uint inst;
    float ns[3];          /* shading normal, world space, unit, same hemisphere as ng */
    uint prim;
    float albedo[3];      /* base colour (texture x factor), linear */
    float metallic;
    float emission[3];    /* emitted radiance, linear */
    float roughness;
    float bary_u;         /* the hit's barycentrics (RtHit.u, .v): later passes re-resolve the */
    float bary_v;         /* hit (material.h rt_shade_hit) without tracing it again */
    uint pad0;
    uint pad1;
RT_STRUCT_END(RtGBufferTexel)

/* GL allows only 16 active storage blocks per compute shader (llvmpipe and NVIDIA alike), and
 * a declared block counts even when a pass does not use it. So in GLSL the three vertex-attribute
 * arrays share one block (b_vfloats) and the three float4 pass images share another (b_images),
 * each array at a base offset given in RtBufferBases; the C side keeps separate pointers. The
 * macros hide the difference, so kernels read the same element either way. */
RT_STRUCT_BEGIN(RtBufferBases)
    uint positions; /* in b_vfloats */
    uint normals;
    uint uvs;
    uint lowres;    /* in b_images */
    uint rows;
    uint upsampled;
    uint color;     /* compose's output, written by the entry point only */
    uint pad0;
RT_STRUCT_END(RtBufferBases)

#ifdef RT_GLSL
layout(std430, binding = 4) readonly buffer RtMaterialsBuf { RtMaterial b_materials[]; };
layout(std430, binding = 5) readonly buffer RtInstMaterialsBuf { uint b_inst_materials[]; };
layout(std430, binding = 6) readonly buffer RtTexturesBuf { RtTexture b_textures[]; };
layout(std430, binding = 7) readonly buffer RtTexelsBuf { uint b_texels[]; };
layout(std430, binding = 8) readonly buffer RtMeshAttrsBuf { RtMeshAttr b_mesh_attrs[]; };
layout(std430, binding = 9) readonly buffer RtIndicesBuf { uint b_indices[]; };
layout(std430, binding = 10) readonly buffer RtVFloatsBuf { float b_vfloats[]; };
layout(std430, binding = 11) buffer RtGBufBuf { RtGBufferTexel b_gbuf[]; };
layout(std430, binding = 12) buffer RtImagesBuf { vec4 b_images[]; };
layout(std430, binding = 13) readonly buffer RtConstsBuf { RtFrame b_frame; RtBufferBases b_bases; };
#define RT_MATERIAL(kg, i) b_materials[(i)]
#define RT_INST_MATERIAL(kg, i) b_inst_materials[(i)]
#define RT_TEXTURE(kg, i) b_textures[(i)]
#define RT_TEXEL(kg, i) b_texels[(i)]
#define RT_MESH_ATTR(kg, i) b_mesh_attrs[(i)]
#define RT_INDEX(kg, i) b_indices[(i)]
#define RT_POSITION_F(kg, i) b_vfloats[b_bases.positions + (i)]
#define RT_NORMAL_F(kg, i) b_vfloats[b_bases.normals + (i)]
#define RT_UV_F(kg, i) b_vfloats[b_bases.uvs + (i)]
#define RT_GBUF(kg, i) b_gbuf[(i)]
#define RT_LOWRES(kg, i) b_images[b_bases.lowres + (i)]
#define RT_ROWS(kg, i) b_images[b_bases.rows + (i)]
#define RT_UPSAMPLED(kg, i) b_images[b_bases.upsampled + (i)]
/* stats_aov.h's records, behind loop_guard.h's two words (declared only with RT_AOV_STATS) */
#define RT_AOV_STAT(kg, i) b_loop_guard.aov[(i)]
/* b_emitters (binding 14) is declared in light.h: std430 blocks count against a program's 16
 * shader storage blocks (llvmpipe's and NVIDIA's GL_MAX_COMPUTE_SHADER_STORAGE_BLOCKS) even
 * unused, and only the indirect pass needs it. */
#else
typedef struct RtRenderData {
    const RtMaterial *materials;
    const uint *inst_materials;
    const RtTexture *textures;
    const uint *texels;
    const RtMeshAttr *mesh_attrs;
    const uint *indices;
    const float *positions;
    const float *normals;
    const float *uvs;
    const RtEmitter *emitters;  /* NULL unless the frame has RT_FRAME_NEE */
    const RtGBufferTexel *gbuf; /* inputs of later passes; each pass's output is written by the backend */
    const vec4 *lowres;
    const vec4 *rows;
    const vec4 *upsampled;
    uint *aov; /* stats_aov.h's records, written by kernels compiled with RT_AOV_STATS; else NULL */
} RtRenderData;
#define RT_MATERIAL(kg, i) ((kg)->render->materials[(i)])
#define RT_INST_MATERIAL(kg, i) ((kg)->render->inst_materials[(i)])
#define RT_TEXTURE(kg, i) ((kg)->render->textures[(i)])
#define RT_TEXEL(kg, i) ((kg)->render->texels[(i)])
#define RT_MESH_ATTR(kg, i) ((kg)->render->mesh_attrs[(i)])
#define RT_INDEX(kg, i) ((kg)->render->indices[(i)])
#define RT_POSITION_F(kg, i) ((kg)->render->positions[(i)])
#define RT_NORMAL_F(kg, i) ((kg)->render->normals[(i)])
#define RT_UV_F(kg, i) ((kg)->render->uvs[(i)])
#define RT_GBUF(kg, i) ((kg)->render->gbuf[(i)])
#define RT_LOWRES(kg, i) ((kg)->render->lowres[(i)])
#define RT_ROWS(kg, i) ((kg)->render->rows[(i)])
#define RT_UPSAMPLED(kg, i) ((kg)->render->upsampled[(i)])
#define RT_AOV_STAT(kg, i) ((kg)->render->aov[(i)])
#define RT_EMITTER(kg, i) ((kg)->render->emitters[(i)])

RT_STATIC_ASSERT(sizeof(vec4) == 16, "vec4 is std430's vec4");
RT_STATIC_ASSERT(sizeof(RtMaterial) == 48, "RtMaterial");
RT_STATIC_ASSERT(offsetof(RtMaterial, roughness) == 32, "RtMaterial.roughness");
RT_STATIC_ASSERT(sizeof(RtTexture) == 16, "RtTexture");
RT_STATIC_ASSERT(sizeof(RtBufferBases) == 32, "RtBufferBases");
RT_STATIC_ASSERT(sizeof(RtMeshAttr) == 32, "RtMeshAttr");
RT_STATIC_ASSERT(offsetof(RtMeshAttr, flags) == 16, "RtMeshAttr.flags");
RT_STATIC_ASSERT(sizeof(RtEmitter) == 16, "RtEmitter");
RT_STATIC_ASSERT(sizeof(RtFrame) == 144, "RtFrame");
RT_STATIC_ASSERT(offsetof(RtFrame, light_norm) == 128, "RtFrame.light_norm");
RT_STATIC_ASSERT(offsetof(RtFrame, env) == 64, "RtFrame.env");
RT_STATIC_ASSERT(offsetof(RtFrame, sigma_spatial) == 96, "RtFrame.sigma_spatial");
RT_STATIC_ASSERT(sizeof(RtGBufferTexel) == 96, "RtGBufferTexel");
RT_STATIC_ASSERT(offsetof(RtGBufferTexel, bary_u) == 80, "RtGBufferTexel.bary_u");
RT_STATIC_ASSERT(offsetof(RtGBufferTexel, inst) == 28, "RtGBufferTexel.inst");
RT_STATIC_ASSERT(offsetof(RtGBufferTexel, prim) == 44, "RtGBufferTexel.prim");
RT_STATIC_ASSERT(offsetof(RtGBufferTexel, roughness) == 76, "RtGBufferTexel.roughness");
#endif

#endif
