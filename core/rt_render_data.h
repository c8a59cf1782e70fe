/* rt_render_data.h - the shading buffers of render_layout.h, built once per scene (host side).
 *
 * What is uploaded (and only that):
 * - materials: every rt_material as an RtMaterial (factors as loaded; texture indices remapped
 *   into the atlas' texture list, -1 for none); inst_materials copied;
 * - the texture atlas: ONLY the textures that materials used by some instance reference, each
 *   once, RGBA8 as one uint per texel (R in the low byte), row-major from the top row; sRGB,
 *   wrap and filter from the glTF sampler into RtTexture.flags;
 * - per rt_mesh one RtMeshAttr: 4 uints per triangle (3 vertex indices, submesh) in prim id
 *   order, object-space positions, normals when the mesh has them, uvs when it has them AND a
 *   material it is drawn with samples a texture. Meshes no instance uses upload no vertices.
 * Arrays are never NULL (at least one zeroed element, so GL can bind them); the *_bytes fields
 * give the real sizes, which the GL backend checks against MAX_SHADER_STORAGE_BLOCK_SIZE. */
#ifndef RT_RENDER_DATA_H
#define RT_RENDER_DATA_H
#include <stddef.h>
#include <stdint.h>
#include "rt_error.h"
#include "rt_scene.h"
#include "rt_accel.h"
#include "kernels/render_layout.h"

typedef struct rt_render_data {
    RtMaterial *materials;
    uint32_t num_materials;
    uint32_t *inst_materials;
    uint32_t num_inst_materials;
    RtTexture *textures;
    uint32_t num_textures;
    uint32_t *texels;
    uint64_t num_texels;
    RtMeshAttr *mesh_attrs;
    uint32_t num_mesh_attrs;
    uint8_t *mesh_used;       /* num_mesh_attrs: 1 if an instance places the mesh (only those have
                                 vertices here); host-only, never uploaded */
    uint32_t *indices;
    uint64_t num_indices;
    float *positions;
    uint64_t num_positions; /* floats */
    float *normals;
    uint64_t num_normals;   /* floats */
    float *uvs;
    uint64_t num_uvs;       /* floats */
    RtEmitter *emitters;    /* NULL until rt_render_data_add_emitters finds some */
    uint32_t num_emitters;
    float light_norm;       /* light.h: 1 / sum of area x rt_emitter_weight */
    /* byte sizes of the buffers above, in binding order of render_layout.h */
    size_t materials_bytes, inst_materials_bytes, textures_bytes, texels_bytes, mesh_attrs_bytes,
        indices_bytes, positions_bytes, normals_bytes, uvs_bytes, emitters_bytes;
    size_t total_bytes;
} rt_render_data;

/* accel: the acceleration structure the kernels will traverse (may be NULL): its instance
 * count must match the scene's, since hits index both by instance id. */
rt_status rt_render_data_build(const rt_scene *scene, const rt_accel *accel, rt_render_data **out);
void rt_render_data_release(rt_render_data *rd);
/* The positions and normals of every deformed mesh (rt_mesh.deform) copied again from the posed
 * scene (the one rd was built from); *bytes gets how many (0 if none is deformed). */
void rt_render_data_update_deformed(rt_render_data *rd, const rt_scene *scene, uint64_t *bytes);
/* Where mesh mi's vertices sit in rd: the float index of its first position and normal and their
 * float counts (normals: 0 where rd holds none for it). 0 if mi is not deformed (rt_mesh.deform)
 * or rd holds no vertices for it (an unused mesh); then nothing is set. */
int rt_render_data_deformed_range(const rt_render_data *rd, const rt_scene *scene, uint32_t mi, uint64_t *pos,
                                  uint64_t *npos, uint64_t *nrm, uint64_t *nnrm);
/* For next-event estimation (core/kernels/light.h): the alias table over every instanced
 * triangle with a non-zero emissive factor and a finite world area > 0, weighted by area x
 * rt_emitter_weight. Leaves num_emitters 0 for a scene without emitters (nothing to upload). */
rt_status rt_render_data_add_emitters(rt_render_data *rd, const rt_scene *scene);
/* Turns on RT_FRAME_NEE (with the emitter count and light_norm) if rd has emitters; returns
 * whether it did. */
int rt_frame_enable_nee(RtFrame *frame, const rt_render_data *rd);
/* The kernels' view (RtKernelData.render); the pass images (gbuf, lowres, ...) are left NULL
 * for the backend to set. */
RtRenderData rt_render_data_view(const rt_render_data *rd);

#endif
