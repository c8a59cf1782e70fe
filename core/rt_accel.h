/* rt_accel.h - the two-level roped BVH: a per-mesh pool built once, a scene tree per frame.
 *
 * The arrays here are exactly what the kernels read (layout.h): the CPU backend points
 * RtKernelData at them, the GL backend uploads them. */
#ifndef RT_ACCEL_H
#define RT_ACCEL_H
#include "rt_bvh.h"
#include "rt_scene.h"

typedef enum rt_flatten {
    RT_FLATTEN_AUTO = 0, /* single level when instancing buys nothing: each mesh used once,
                            every transform the identity, no node animated (rt_scene.animated) */
    RT_FLATTEN_ON = 1,   /* --flatten: one tree over world-space triangles */
    RT_FLATTEN_OFF = 2
} rt_flatten;

/* The node order the kernels walk (rope_order.c): the builder's (the zero default), larger
 * surface area first, or six copies, one per ray direction class (6x the node memory; the CLI's
 * default on the CPU backend: apps/cli_common.c). */
typedef enum rt_rope_order {
    RT_ROPE_FIXED = 0,
    RT_ROPE_DIRECTION = 1,
    RT_ROPE_AREA = 2
} rt_rope_order;

typedef struct rt_accel_desc {
    rt_build_desc build;
    rt_flatten flatten;
    rt_rope_order rope_order;
} rt_accel_desc;

typedef struct rt_accel_mesh {
    uint32_t node_offset, node_count;
    uint32_t tri_offset, tri_count; /* triangles that made it into the tree */
    double build_us;                /* builder + rope linking */
    rt_bvh_stats stats;             /* now (a deformed mesh's tree: after its last refit) */
    double built_sah;               /* the tree's SAH when it was built (the refit rule's yardstick) */
} rt_accel_mesh;

typedef struct rt_accel {
    RtNode *nodes;            /* mesh trees, then the scene tree, in the builder's order */
    uint32_t num_nodes;
    rt_rope_order rope_order;
    RtNode *kernel_nodes;     /* NULL for RT_ROPE_FIXED (the kernels read nodes), else
                                 rt_rope_order_count copies of nodes, num_nodes apart */
    RtTri *tris;
    uint32_t num_tris;
    RtInstance *instances;    /* by instance id; in flat mode one more: the flat pseudo-instance */
    uint32_t num_instances;   /* entries in instances (flat mode: real + 1); header.num_instances
                                 counts the real ones */
    RtSceneHeader header;
    int flat;
    rt_accel_mesh *meshes;    /* per rt_mesh (flat mode: one, the world-space tree) */
    uint32_t num_meshes;
    rt_bvh_stats scene_stats;
    double mesh_build_us;     /* the whole pool */
    double scene_build_us;    /* the scene tree */
    double scene_built_sah;   /* the scene tree's SAH when it was last built (the refit rule's
                                 yardstick: rt_accel_update_scene) */
    uint32_t dropped_tris;    /* degenerate or non-finite, left out (they keep their ids) */
} rt_accel;

rt_status rt_accel_build(const rt_scene *scene, const rt_accel_desc *desc, rt_accel **out);
/* Rebuild only the scene tree (per frame: instances moved). */
rt_status rt_accel_rebuild_scene(rt_accel *accel, const rt_scene *scene, const rt_accel_desc *desc);

/* The per-frame update. Deformed meshes first (posed by rt_anim_pose): their RtTri vertices are
 * read again from rt_mesh.positions (same triangles, same leaf order) and their trees refit
 * bottom-up; if a refit tree's SAH exceeds RT_REFIT_MAX_SAH_GROWTH times its SAH at build, the
 * whole accel is built again (the pool's layout cannot hold a tree of another size in place).
 * Then the scene tree: refit (boxes recomputed bottom-up in the roped array; layout,
 * skip indices and leaf order unchanged), then rebuild if the refit tree's SAH exceeds
 * RT_REFIT_MAX_SAH_GROWTH times the SAH the tree had when it was last built. The rule reads only
 * the data (no clock, no thread count), so a sequence updates the same way on every machine. Both
 * give the same hits (the closest-hit rule does not depend on the visiting order); node counts may
 * differ. Where no instance moved nothing is done; a flat accel where one did is rebuilt whole. */
#define RT_REFIT_MAX_SAH_GROWTH 1.5
typedef struct rt_scene_update {
    int rebuilt;      /* 0: refit, or nothing moved */
    uint32_t deformed;     /* deformed meshes (rt_mesh.deform) whose trees were updated */
    int meshes_rebuilt;    /* 1: a deformed mesh's refit SAH broke the rule: the accel was built again */
    double mesh_refit_sah; /* the deformed meshes' refit trees' SAH, summed (NaN: none) */
    double mesh_us;        /* wall time of the deformed meshes' update (part of us) */
    uint32_t moved;   /* instances whose kernel record changed (0: the tree is left as it is) */
    double refit_sah; /* the refit tree's SAH (NaN in flat mode, where nothing is refit) */
    double sah;       /* the scene tree's SAH after the update */
    double us;        /* wall time of the update */
} rt_scene_update;
rt_status rt_accel_update_scene(rt_accel *accel, const rt_scene *scene, const rt_accel_desc *desc,
                                rt_scene_update *out);
void rt_accel_release(rt_accel *accel);
RtKernelData rt_accel_kernel_data(const rt_accel *accel);
/* The node array the kernels read (the GL backends upload it) and its length. */
const RtNode *rt_accel_kernel_nodes(const rt_accel *accel, uint32_t *count);
/* rope_order.c: copies of the order; (re)build kernel_nodes for every tree, or for one tree
 * [offset, offset + count) of nodes after it was rebuilt in place. */
uint32_t rt_rope_order_count(rt_rope_order mode);
rt_status rt_rope_order_all(rt_accel *accel);
rt_status rt_rope_order_tree(rt_accel *accel, uint32_t offset, uint32_t count);
/* The kernels' transform fields of an instance placed by object_to_world (double, 3x4 row-major)
 * with inverse world_to_object: L and T_hi = fl(T), t_lo = fl(T - T_hi), inv_linear = L^-1
 * (layout.h, xform.h). Other fields are left as they are. */
void rt_instance_pack_transform(RtInstance *dst, const double object_to_world[12], const double world_to_object[12]);

/* 1 if the float triangle (3 vertices) goes into a tree: finite, with finite edges whose cross
 * product is not exactly zero. The trees' triangle set; the Embree references use it too. */
int rt_tri_keep(const float v[9]);

#endif
