/* layout.h - every struct the GPU receives, declared once for C and GLSL (std430).
 *
 * Rules: no vec3 in a buffer struct (std430 pads vec3 to 16 bytes; C does not), float[3] instead;
 * every struct is a multiple of 16 bytes; sizes and offsets are asserted on the C side below and
 * checked against the linked GL program at start-up by the GL backend. */
#ifndef RT_KERNELS_LAYOUT_H
#define RT_KERNELS_LAYOUT_H
#include "prelude.h"

/* One node of a roped BVH: two 16-byte words.
 *   word 0: bmin[3], skip
 *   word 1: bmax[3], leaf
 * skip  absolute index, local to the node's own tree (0 = that tree's root), of the node where
 *       traversal continues when the box is missed or after a leaf: the next node in depth-first,
 *       left-to-right order that is not in this node's subtree. The end is marked by
 *       skip == the tree's node count, so the loop is Pseudocode 1's "while i < size".
 *       A hit inner node continues at i + 1 (its left child); a leaf's skip is always i + 1.
 * leaf  0 for an inner node; for a leaf (first << RT_LEAF_COUNT_BITS) | count, count >= 1:
 *       a range of triangles (mesh trees: first is relative to the instance's tri_offset) or of
 *       instances (the scene tree). The scene tree's leaves always have count 1 and first = the
 *       instance id (an index into the instances array; in flat mode the pseudo-instance). */
#define RT_LEAF_COUNT_BITS 4u
#define RT_LEAF_COUNT_MASK 15u
#define RT_LEAF_MAX_COUNT 15u
#define RT_LEAF_MAX_FIRST 0x0FFFFFFFu

RT_STRUCT_BEGIN(RtNode)
    float bmin[3];
    uint skip;
    float bmax[3];
    uint leaf;
RT_STRUCT_END(RtNode)

/* A triangle as intersection needs it, in the leaf order of its tree (so a leaf's range is
 * contiguous). prim: the triangle's id in its mesh (glTF primitives concatenated). inst: the
 * instance id in a flattened single-level tree, RT_INVALID_ID otherwise. submesh: the glTF
 * primitive within the mesh, which selects the (instance, primitive) material. */
RT_STRUCT_BEGIN(RtTri)
    float v0[3];
    uint prim;
    float v1[3];
    uint inst;
    float v2[3];
    uint submesh;
RT_STRUCT_END(RtTri)

/* An instance of a mesh tree, placed by x = L v + T (L, T: the composed world matrix in double).
 * object_to_world is 3x4 row-major (x' = m[0]x + m[1]y + m[2]z + m[3], ...): L rounded to float
 * in columns 0..2 and T_hi = fl(T) in column 3; t_lo = fl(T - T_hi), so translations float
 * cannot represent keep their precision; inv_linear is L^-1 (computed in double on the host),
 * row-major 3x3, and inv_linear_lo its remainder fl(L^-1 - inv_linear). Rays enter as L^-1 ((o - T_hi) - T_lo), hit points leave as (L p + T_lo) +
 * T_hi (xform.h, which derives the error bounds). */
RT_STRUCT_BEGIN(RtInstance)
    float inv_linear[9];
    float t_lo[3];
    float object_to_world[12];
    uint node_offset;     /* the mesh tree's root in the node array */
    uint node_count;      /* the mesh tree's size: its end marker */
    uint tri_offset;      /* leaf ranges of the mesh tree are relative to this */
    uint material_offset; /* (instance, submesh) material table: material_offset + submesh */
    uint mesh;
    uint flags;           /* RT_INST_* */
    float inv_linear_lo[9]; /* fl(L^-1 - inv_linear): the final hit's t is refined in double (xform.h) */
    uint pad0;
RT_STRUCT_END(RtInstance)

/* RT_INST_IDENTITY: the transform is the identity: the ray is not transformed, so world-space
 * t and the triangle test are bit-identical to a single-level tree.
 * RT_INST_FLAT: triangles carry their own instance id (the flattened single-level tree). */
#define RT_INST_IDENTITY 1u
#define RT_INST_FLAT 2u
#define RT_INVALID_ID 0xFFFFFFFFu

/* What the kernels need to know about the whole scene; one per frame. */
RT_STRUCT_BEGIN(RtSceneHeader)
    uint scene_node_offset; /* the scene tree over instances */
    uint scene_node_count;
    uint num_instances;
    uint num_tris;
    uint node_order_stride; /* 0: one node order; else six, this many nodes apart (traverse.h) */
    uint pad0;
    uint pad1;
    uint pad2;
RT_STRUCT_END(RtSceneHeader)

#ifdef RT_GLSL
layout(std430, binding = 0) readonly buffer RtNodesBuf { RtNode b_nodes[]; };
layout(std430, binding = 1) readonly buffer RtTrisBuf { RtTri b_tris[]; };
layout(std430, binding = 2) readonly buffer RtInstancesBuf { RtInstance b_instances[]; };
layout(std430, binding = 3) readonly buffer RtHeaderBuf { RtSceneHeader b_header; };
#ifdef RT_PERTURB_NODE
/* GLSL only, a run-time define that tests the cross-backend tools (RT_GL_DEFINES, gl_program.c):
 * node RT_PERTURB_NODE (an index into b_nodes) gets bmin.x past its bmax.x, so every slab test
 * of it misses on GL alone; `compare` and `pixel --backend both` must report that node's step. */
RtNode rt_perturbed_node(uint i)
{
    RtNode n = b_nodes[i];
    if (i == uint(RT_PERTURB_NODE))
        n.bmin[0] = n.bmax[0] + 1.0f;
    return n;
}
#define RT_NODE(kg, i) rt_perturbed_node(i)
#else
#define RT_NODE(kg, i) b_nodes[(i)]
#endif
#define RT_TRI(kg, i) b_tris[(i)]
#define RT_INSTANCE(kg, i) b_instances[(i)]
#define RT_HEADER(kg) b_header
#define RT_NODE_PREFETCH(kg, i)
#else
/* The C side of the same buffers: plain pointers, set once per frame, read-only in kernels. */
struct RtRenderData; /* render_layout.h: materials, textures, images of the passes */
typedef struct RtKernelData {
    const RtNode *nodes;
    const RtTri *tris;
    const RtInstance *instances;
    RtSceneHeader header;
    const struct RtRenderData *render; /* NULL for ray queries */
} RtKernelData;
#define RT_NODE(kg, i) ((kg)->nodes[(i)])
#define RT_TRI(kg, i) ((kg)->tris[(i)])
#define RT_INSTANCE(kg, i) ((kg)->instances[(i)])
#define RT_HEADER(kg) ((kg)->header)
/* a hint, no result depends on it: the node a miss continues at, loaded during the slab test */
#define RT_NODE_PREFETCH(kg, i) __builtin_prefetch(&(kg)->nodes[(i)])

#include <stddef.h>
RT_STATIC_ASSERT(sizeof(RtNode) == 32, "RtNode is two 16-byte words");
RT_STATIC_ASSERT(offsetof(RtNode, skip) == 12, "RtNode.skip");
RT_STATIC_ASSERT(offsetof(RtNode, bmax) == 16, "RtNode.bmax");
RT_STATIC_ASSERT(offsetof(RtNode, leaf) == 28, "RtNode.leaf");
RT_STATIC_ASSERT(sizeof(RtTri) == 48, "RtTri");
RT_STATIC_ASSERT(offsetof(RtTri, prim) == 12, "RtTri.prim");
RT_STATIC_ASSERT(offsetof(RtTri, inst) == 28, "RtTri.inst");
RT_STATIC_ASSERT(offsetof(RtTri, submesh) == 44, "RtTri.submesh");
RT_STATIC_ASSERT(sizeof(RtInstance) == 160, "RtInstance");
RT_STATIC_ASSERT(offsetof(RtInstance, t_lo) == 36, "RtInstance.t_lo");
RT_STATIC_ASSERT(offsetof(RtInstance, object_to_world) == 48, "RtInstance.object_to_world");
RT_STATIC_ASSERT(offsetof(RtInstance, node_offset) == 96, "RtInstance.node_offset");
RT_STATIC_ASSERT(offsetof(RtInstance, flags) == 116, "RtInstance.flags");
RT_STATIC_ASSERT(offsetof(RtInstance, inv_linear_lo) == 120, "RtInstance.inv_linear_lo");
RT_STATIC_ASSERT(sizeof(RtSceneHeader) == 32, "RtSceneHeader");
#endif

#endif
