/* gl_layout_check.c - the linked program's std430 layout against the C structs.
 * The same header declares each struct for both languages, but only the driver knows how it
 * laid the GLSL side out; this check makes a disagreement a start-up error instead of garbage. */
#include "gl_internal.h"
#include "core/kernels/render_layout.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const rt_gl_layout_member node_members[] = {
    RT_GL_ARRAY_MEMBER(RtNode, bmin), RT_GL_MEMBER(RtNode, skip),
    RT_GL_ARRAY_MEMBER(RtNode, bmax), RT_GL_MEMBER(RtNode, leaf),
};
static const rt_gl_layout_member tri_members[] = {
    RT_GL_ARRAY_MEMBER(RtTri, v0), RT_GL_MEMBER(RtTri, prim), RT_GL_ARRAY_MEMBER(RtTri, v1),
    RT_GL_MEMBER(RtTri, inst),     RT_GL_ARRAY_MEMBER(RtTri, v2), RT_GL_MEMBER(RtTri, submesh),
};
static const rt_gl_layout_member instance_members[] = {
    RT_GL_ARRAY_MEMBER(RtInstance, inv_linear),   RT_GL_ARRAY_MEMBER(RtInstance, t_lo),
    RT_GL_ARRAY_MEMBER(RtInstance, object_to_world),
    RT_GL_MEMBER(RtInstance, node_offset), RT_GL_MEMBER(RtInstance, node_count),
    RT_GL_MEMBER(RtInstance, tri_offset),  RT_GL_MEMBER(RtInstance, material_offset),
    RT_GL_MEMBER(RtInstance, mesh),        RT_GL_MEMBER(RtInstance, flags),
    RT_GL_ARRAY_MEMBER(RtInstance, inv_linear_lo), RT_GL_MEMBER(RtInstance, pad0),
};
static const rt_gl_layout_member header_members[] = {
    RT_GL_MEMBER(RtSceneHeader, scene_node_offset), RT_GL_MEMBER(RtSceneHeader, scene_node_count),
    RT_GL_MEMBER(RtSceneHeader, num_instances),     RT_GL_MEMBER(RtSceneHeader, num_tris),
    RT_GL_MEMBER(RtSceneHeader, node_order_stride), RT_GL_MEMBER(RtSceneHeader, pad0),
    RT_GL_MEMBER(RtSceneHeader, pad1),              RT_GL_MEMBER(RtSceneHeader, pad2),
};
static const rt_gl_layout_member material_members[] = {
    RT_GL_ARRAY_MEMBER(RtMaterial, base_color), RT_GL_ARRAY_MEMBER(RtMaterial, emissive),
    RT_GL_MEMBER(RtMaterial, metallic),         RT_GL_MEMBER(RtMaterial, roughness),
    RT_GL_MEMBER(RtMaterial, base_color_tex),   RT_GL_MEMBER(RtMaterial, metal_rough_tex),
    RT_GL_MEMBER(RtMaterial, emissive_tex),
};
static const rt_gl_layout_member texture_members[] = {
    RT_GL_MEMBER(RtTexture, offset), RT_GL_MEMBER(RtTexture, width),
    RT_GL_MEMBER(RtTexture, height), RT_GL_MEMBER(RtTexture, flags),
};
static const rt_gl_layout_member mesh_attr_members[] = {
    RT_GL_MEMBER(RtMeshAttr, index_offset), RT_GL_MEMBER(RtMeshAttr, vertex_offset),
    RT_GL_MEMBER(RtMeshAttr, normal_offset), RT_GL_MEMBER(RtMeshAttr, uv_offset),
    RT_GL_MEMBER(RtMeshAttr, flags),        RT_GL_MEMBER(RtMeshAttr, num_vertices),
    RT_GL_MEMBER(RtMeshAttr, num_prims),    RT_GL_MEMBER(RtMeshAttr, pad0),
};
static const rt_gl_layout_member emitter_members[] = {
    RT_GL_MEMBER(RtEmitter, inst),  RT_GL_MEMBER(RtEmitter, prim),
    RT_GL_MEMBER(RtEmitter, alias), RT_GL_MEMBER(RtEmitter, prob),
};
static const rt_gl_layout_member gbuffer_members[] = {
    RT_GL_ARRAY_MEMBER(RtGBufferTexel, pos),    RT_GL_MEMBER(RtGBufferTexel, depth),
    RT_GL_ARRAY_MEMBER(RtGBufferTexel, ng),     RT_GL_MEMBER(RtGBufferTexel, inst),
    RT_GL_ARRAY_MEMBER(RtGBufferTexel, ns),     RT_GL_MEMBER(RtGBufferTexel, prim),
    RT_GL_ARRAY_MEMBER(RtGBufferTexel, albedo), RT_GL_MEMBER(RtGBufferTexel, metallic),
    RT_GL_ARRAY_MEMBER(RtGBufferTexel, emission), RT_GL_MEMBER(RtGBufferTexel, roughness),
    RT_GL_MEMBER(RtGBufferTexel, bary_u),       RT_GL_MEMBER(RtGBufferTexel, bary_v),
    RT_GL_MEMBER(RtGBufferTexel, pad0),         RT_GL_MEMBER(RtGBufferTexel, pad1),
};
static const rt_gl_layout_member frame_members[] = {
    RT_GL_ARRAY_MEMBER(RtFrame, cam_pos),   RT_GL_MEMBER(RtFrame, width),
    RT_GL_ARRAY_MEMBER(RtFrame, cam_fwd),   RT_GL_MEMBER(RtFrame, height),
    RT_GL_ARRAY_MEMBER(RtFrame, cam_right), RT_GL_MEMBER(RtFrame, lo_width),
    RT_GL_ARRAY_MEMBER(RtFrame, cam_up),    RT_GL_MEMBER(RtFrame, lo_height),
    RT_GL_ARRAY_MEMBER(RtFrame, env),       RT_GL_MEMBER(RtFrame, seed),
    RT_GL_MEMBER(RtFrame, spp),             RT_GL_MEMBER(RtFrame, bounces),
    RT_GL_MEMBER(RtFrame, scale),           RT_GL_MEMBER(RtFrame, flags),
    RT_GL_MEMBER(RtFrame, sigma_spatial),   RT_GL_MEMBER(RtFrame, sigma_depth),
    RT_GL_MEMBER(RtFrame, sigma_normal),    RT_GL_MEMBER(RtFrame, upsample),
    RT_GL_MEMBER(RtFrame, radius),          RT_GL_MEMBER(RtFrame, tile_x0),
    RT_GL_MEMBER(RtFrame, tile_y0),         RT_GL_MEMBER(RtFrame, num_emitters),
    RT_GL_MEMBER(RtFrame, light_norm),      RT_GL_MEMBER(RtFrame, aov_vertex_base),
    RT_GL_MEMBER(RtFrame, pad1),            RT_GL_MEMBER(RtFrame, pad2),
};
static const rt_gl_layout_member bases_members[] = {
    RT_GL_MEMBER(RtBufferBases, positions), RT_GL_MEMBER(RtBufferBases, normals),
    RT_GL_MEMBER(RtBufferBases, uvs),       RT_GL_MEMBER(RtBufferBases, lowres),
    RT_GL_MEMBER(RtBufferBases, rows),      RT_GL_MEMBER(RtBufferBases, upsampled),
    RT_GL_MEMBER(RtBufferBases, color),     RT_GL_MEMBER(RtBufferBases, pad0),
};

/* One line per struct the GPU reads; the variables are those layout.h / render_layout.h declare. */
const rt_gl_layout_struct rt_gl_layout_kernels[] = {
    RT_GL_LAYOUT(RtNode, "b_nodes", 1, node_members),
    RT_GL_LAYOUT(RtTri, "b_tris", 1, tri_members),
    RT_GL_LAYOUT(RtInstance, "b_instances", 1, instance_members),
    RT_GL_LAYOUT(RtSceneHeader, "b_header", 0, header_members),
    RT_GL_LAYOUT(RtMaterial, "b_materials", 1, material_members),
    RT_GL_LAYOUT(RtTexture, "b_textures", 1, texture_members),
    RT_GL_LAYOUT(RtMeshAttr, "b_mesh_attrs", 1, mesh_attr_members),
    RT_GL_LAYOUT(RtEmitter, "b_emitters", 1, emitter_members),
    RT_GL_LAYOUT(RtGBufferTexel, "b_gbuf", 1, gbuffer_members),
    RT_GL_LAYOUT(RtFrame, "b_frame", 0, frame_members),
    RT_GL_LAYOUT(RtBufferBases, "b_bases", 0, bases_members),
};
const int rt_gl_layout_kernels_count = (int)(sizeof rt_gl_layout_kernels / sizeof rt_gl_layout_kernels[0]);

typedef struct gl_var {
    char *name;
    GLint offset, array_stride, top_stride, block;
} gl_var;

static rt_status check_struct(const rt_gl_program *prog, const rt_gl_layout_struct *s, const gl_var *vars, int nv,
                              int *used)
{
    const char *entry = prog->entry;
    char prefix[160];
    snprintf(prefix, sizeof prefix, s->array ? "%s[0]." : "%s.", s->variable);
    size_t plen = strlen(prefix);
    char seen[64] = {0};
    if (s->num_members > (int)sizeof seen)
        return rt_fail(RT_ERR_RUNTIME, "GL layout: %s has more than %d members in its table", s->type, (int)sizeof seen);
    GLint block = -1;
    *used = 0;
    /* A struct that shares its block with another variable (b_frame and b_bases) starts at the
     * smallest offset of its members: offsets are compared relative to that. */
    GLint base = -1;
    for (int v = 0; v < nv; ++v)
        if (!strncmp(vars[v].name, prefix, plen) && (base < 0 || vars[v].offset < base))
            base = vars[v].offset;
    for (int v = 0; v < nv; ++v) {
        if (strncmp(vars[v].name, prefix, plen))
            continue;
        *used = 1;
        block = vars[v].block;
        /* "b_nodes[0].bmin[0]" -> "bmin": GL names an array member by its first element. */
        char member[160];
        snprintf(member, sizeof member, "%s", vars[v].name + plen);
        size_t mlen = strlen(member);
        int gl_is_array = mlen > 3 && !strcmp(member + mlen - 3, "[0]");
        if (gl_is_array)
            member[mlen - 3] = '\0';
        int m = 0;
        while (m < s->num_members && strcmp(s->members[m].name, member))
            ++m;
        if (m == s->num_members)
            return rt_fail(RT_ERR_RUNTIME, "GL layout: %s: %s.%s (offset %d in the program) is missing from the C layout table",
                           entry, s->type, member, vars[v].offset);
        const rt_gl_layout_member *cm = &s->members[m];
        seen[m] = 1;
        if ((uint32_t)(vars[v].offset - base) != cm->offset)
            return rt_fail(RT_ERR_RUNTIME, "GL layout: %s: %s.%s is at offset %u in C but %d in the program", entry,
                           s->type, member, cm->offset, vars[v].offset - base);
        if ((uint32_t)vars[v].array_stride != cm->array_stride)
            return rt_fail(RT_ERR_RUNTIME, "GL layout: %s: %s.%s has array stride %u in C but %d in the program", entry,
                           s->type, member, cm->array_stride, vars[v].array_stride);
        if (s->array && (uint32_t)vars[v].top_stride != s->size)
            return rt_fail(RT_ERR_RUNTIME, "GL layout: %s: sizeof(%s) is %u in C but the program's %s[] stride is %d",
                           entry, s->type, s->size, s->variable, vars[v].top_stride);
    }
    if (!*used)
        return RT_OK;
    for (int m = 0; m < s->num_members; ++m)
        if (!seen[m])
            return rt_fail(RT_ERR_RUNTIME, "GL layout: %s: %s.%s of the C layout table is not in the program's %s", entry,
                           s->type, s->members[m].name, s->variable);
    int shared = 0; /* other variables in the same block (RtConstsBuf: b_frame, b_bases) */
    for (int v = 0; v < nv; ++v)
        shared |= vars[v].block == block && strncmp(vars[v].name, prefix, plen) != 0;
    if (!s->array && !shared) {
        const GLenum prop = GL_BUFFER_DATA_SIZE;
        GLint size = -1;
        rt_glt.GetProgramResourceiv(prog->id, GL_SHADER_STORAGE_BLOCK, (GLuint)block, 1, &prop, 1, NULL, &size);
        if ((uint32_t)size != s->size)
            return rt_fail(RT_ERR_RUNTIME, "GL layout: %s: sizeof(%s) is %u in C but the block of %s has %d bytes", entry,
                           s->type, s->size, s->variable, size);
    }
    return RT_OK;
}

rt_status rt_gl_layout_check(const rt_gl_program *prog, const rt_gl_layout_struct *structs, int n, int *num_checked)
{
    GLint nv = 0, max_len = 0;
    rt_glt.GetProgramInterfaceiv(prog->id, GL_BUFFER_VARIABLE, GL_ACTIVE_RESOURCES, &nv);
    rt_glt.GetProgramInterfaceiv(prog->id, GL_BUFFER_VARIABLE, GL_MAX_NAME_LENGTH, &max_len);
    gl_var *vars = calloc((size_t)nv + 1, sizeof *vars);
    if (!vars)
        return rt_fail(RT_ERR_RUNTIME, "GL: out of memory");
    rt_status st = RT_OK;
    for (GLint v = 0; v < nv && st == RT_OK; ++v) {
        vars[v].name = calloc((size_t)max_len + 1, 1);
        if (!vars[v].name) {
            st = rt_fail(RT_ERR_RUNTIME, "GL: out of memory");
            break;
        }
        rt_glt.GetProgramResourceName(prog->id, GL_BUFFER_VARIABLE, (GLuint)v, max_len + 1, NULL, vars[v].name);
        const GLenum props[4] = {GL_OFFSET, GL_ARRAY_STRIDE, GL_TOP_LEVEL_ARRAY_STRIDE, GL_BLOCK_INDEX};
        GLint vals[4] = {0, 0, 0, 0};
        rt_glt.GetProgramResourceiv(prog->id, GL_BUFFER_VARIABLE, (GLuint)v, 4, props, 4, NULL, vals);
        vars[v].offset = vals[0];
        vars[v].array_stride = vals[1];
        vars[v].top_stride = vals[2];
        vars[v].block = vals[3];
    }
    int checked = 0;
    for (int s = 0; s < n && st == RT_OK; ++s) {
        int used = 0;
        st = check_struct(prog, &structs[s], vars, nv, &used);
        checked += used;
    }
    for (GLint v = 0; v < nv; ++v)
        free(vars[v].name);
    free(vars);
    if (num_checked)
        *num_checked = checked;
    if (st != RT_OK)
        return st;
    char what[300];
    snprintf(what, sizeof what, "querying the layout of %s", prog->entry);
    return rt_gl_check(prog->gl, what);
}
