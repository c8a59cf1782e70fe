/* rt_scene.h - the scene model: only what a ray tracer needs, owned by one rt_scene.
 *
 * Filled by io/ (glTF, builtin scenes), read by core/accel (BVHs) and the renderers. Arrays are
 * plain malloc'ed memory owned by the scene; rt_scene_release frees everything. */
#ifndef RT_SCENE_H
#define RT_SCENE_H
#include <stdint.h>
#include <stddef.h>

/* A unique geometry: a glTF mesh's primitives concatenated (strips and fans as triangles). A
 * triangle's prim id is its index here. Two glTF meshes whose primitives use the same POSITION
 * and index accessors share one rt_mesh. */
/* Loaders store no mesh without triangles (e.g. only POINTS/LINES primitives) and place no
 * instance of one. */
/* The unposed data of a skinned or morphed mesh, kept for posing (rt_anim_pose); posing writes
 * rt_mesh.positions / normals from it. Static meshes have none. The loader checked every index and
 * count against the mesh (JOINTS values < the skin's joints, one delta per vertex per target). */
typedef struct rt_deform {
    int32_t skin;             /* rt_scene.skins index, -1: morph targets only */
    int32_t node;             /* the node placing the mesh: its morph weights apply */
    float *base_positions;    /* 3 * num_vertices, the file's POSITION */
    float *base_normals;      /* 3 * num_vertices, or NULL */
    uint32_t num_targets;
    float *target_deltas;     /* num_targets * 3 * num_vertices, POSITION deltas (0 where absent) */
    float *target_normal_deltas; /* the same for NORMAL; NULL if no target has one (or no normals) */
    double *weights;          /* num_targets: node.weights, else mesh.weights, else 0 */
    uint32_t num_sets;        /* JOINTS_n / WEIGHTS_n sets */
    uint32_t *joints;         /* num_sets * 4 * num_vertices (set-major), < the skin's num_joints */
    float *joint_weights;     /* num_sets * 4 * num_vertices, as stored (not renormalised) */
} rt_deform;

typedef struct rt_mesh {
    char *name;
    rt_deform *deform;    /* NULL for a static mesh */
    uint32_t num_vertices;
    uint32_t num_tris;
    float *positions;     /* 3 * num_vertices, object space */
    float *normals;       /* 3 * num_vertices, or NULL; (0,0,0) where a primitive had none */
    float *texcoords;     /* 2 * num_vertices (TEXCOORD_0), or NULL; (0,0) where a primitive had none */
    uint32_t *indices;    /* 3 * num_tris */
    uint32_t *tri_submesh;/* num_tris: which glTF primitive (0..num_submeshes-1) the triangle came from */
    uint32_t num_submeshes;
} rt_mesh;

#define RT_NO_TEXTURE (-1)

/* glTF metallic-roughness, factors already multiplied (emissive includes
 * KHR_materials_emissive_strength). Texture indices refer to rt_scene.textures. */
typedef struct rt_material {
    char *name;
    float base_color[4];
    float metallic;
    float roughness;
    float emissive[3];
    int32_t base_color_tex;   /* sRGB */
    int32_t metal_rough_tex;  /* linear; G = roughness, B = metallic */
    int32_t emissive_tex;     /* sRGB */
    uint32_t flags;           /* RT_MAT_* */
} rt_material;

#define RT_MAT_DOUBLE_SIDED 1u
#define RT_MAT_ALPHA_IGNORED 2u /* MASK/BLEND treated as opaque */

/* A texture as the kernels will sample it: RGBA8, sRGB-encoded when srgb != 0. */
typedef struct rt_texture {
    uint32_t width, height;
    uint8_t *rgba8;   /* 4 * width * height */
    int srgb;
    int wrap_s, wrap_t; /* glTF sampler wrap modes (10497 repeat, 33071 clamp, 33648 mirror) */
    int nearest;        /* 1: nearest filter, 0: bilinear */
} rt_texture;

/* A placed mesh. Transforms are 3x4 row-major object->world and its inverse; the inverse is
 * computed once in double precision. Instance ids are indices into rt_scene.instances: the
 * depth-first order of the scene's node hierarchy, EXT_mesh_gpu_instancing instances taking
 * consecutive ids at their node's position. */
typedef struct rt_instance {
    uint32_t mesh;
    uint32_t material_offset; /* rt_scene.instance_materials[material_offset + submesh] */
    int32_t node;             /* the glTF node it came from, -1 for builtin scenes */
    int skinned;              /* 1: vertices baked at the skin's rest pose, transform identity */
    /* object->node: the EXT_mesh_gpu_instancing TRS, identity otherwise; posing (rt_anim.h)
     * recomposes object_to_world = world(node) * local without re-reading the file */
    double local[12];
    double object_to_world[12];
    double world_to_object[12];
} rt_instance;

typedef struct rt_camera {
    double position[3];
    double forward[3];  /* unit */
    double up[3];       /* unit, orthogonal to forward */
    double yfov;        /* radians */
    double aspect;      /* 0: take the image's */
    double znear;
    int from_file;      /* 1: a glTF camera; 0: the default framing or a builtin scene's own */
    int framed;         /* 1: the default framing (rt_scene_fit_camera), refit to each image */
    int32_t node;       /* glTF node that places it (the first in depth-first order); -1: none */
    const char *problem; /* rt_scene.cameras: why it cannot be used (a static string), or NULL */
} rt_camera;

/* The node hierarchy and animations are kept for the dynamic-scene work; the static renderer
 * only uses the flattened instances. */
typedef struct rt_node {
    char *name;
    int32_t parent;       /* -1 for a root */
    int32_t mesh;         /* glTF mesh index, -1 if none */
    int32_t skin;         /* -1 if none */
    int32_t camera;       /* -1 if none */
    double translation[3], rotation[4] /* x y z w */, scale[3];
    double matrix[16];    /* column-major local matrix when has_matrix */
    int has_matrix;
} rt_node;

typedef struct rt_anim_channel {
    int32_t node;
    int path;             /* 0 translation, 1 rotation, 2 scale, 3 weights */
    int interpolation;    /* 0 linear, 1 step, 2 cubic spline, -1 unknown (refused when used) */
    uint32_t value_width; /* components of the output accessor's type (3 VEC3, 4 VEC4, 1 SCALAR) */
    uint32_t num_keys;
    uint32_t components;  /* values per key (x3 for cubic spline: in-tangent, value, out-tangent) */
    float *times;         /* num_keys */
    float *values;        /* num_keys * components */
} rt_anim_channel;

typedef struct rt_animation {
    char *name;
    uint32_t num_channels;
    rt_anim_channel *channels;
} rt_animation;

/* A glTF skin: joint nodes and their inverse bind matrices (column-major, identity if absent). */
typedef struct rt_skin {
    uint32_t num_joints;
    int32_t *joints;          /* node indices, checked < num_nodes */
    double *inverse_bind;     /* 16 * num_joints */
} rt_skin;

typedef struct rt_scene {
    char *source;         /* file path or builtin:NAME, for messages */
    rt_mesh *meshes;
    uint32_t num_meshes;
    rt_instance *instances;
    uint32_t num_instances;
    uint32_t *instance_materials; /* indices into materials */
    uint32_t num_instance_materials;
    rt_material *materials;       /* the last one is the default material */
    uint32_t num_materials;
    rt_texture *textures;
    uint32_t num_textures;
    rt_camera camera;             /* the first camera node's if usable, else the default framing
                                     (builtin scenes: their own) */
    rt_camera *cameras;           /* by glTF camera index (--camera K); problem set if unusable */
    uint32_t num_cameras;
    float env[3];                 /* uniform radiance for escaped rays */
    rt_node *nodes;
    uint32_t num_nodes;
    rt_animation *animations;
    uint32_t num_animations;
    rt_skin *skins;               /* only those a placed skinned mesh uses are filled */
    uint32_t num_skins;
    int animated;                 /* rt_anim_pose moved nodes: the instances move from frame to
                                     frame, so the scene is never auto-flattened */
    uint32_t dropped_tris;        /* degenerate or non-finite triangles left out of the BVH */
} rt_scene;

/* Default environment radiance for escaped rays (overridden by --env). */
#define RT_DEFAULT_ENV_R 0.0f
#define RT_DEFAULT_ENV_G 0.0f
#define RT_DEFAULT_ENV_B 0.0f

rt_scene *rt_scene_new(const char *source);
void rt_scene_release(rt_scene *scene);
/* Helpers for loaders: grow arrays, returning the new element (zeroed) or NULL on OOM. */
rt_mesh *rt_scene_add_mesh(rt_scene *scene);
rt_instance *rt_scene_add_instance(rt_scene *scene);
rt_material *rt_scene_add_material(rt_scene *scene);
rt_texture *rt_scene_add_texture(rt_scene *scene);
/* A default material (grey 0.8, metallic 0, roughness 1), as glTF prescribes for none. */
void rt_material_default(rt_material *m);
/* Node transforms, column-major 4x4 in double as glTF writes them: m = T * R * S with the
 * quaternion (x y z w) normalised (a zero one is the identity), and r = a * b (r must not alias
 * a or b). The loader and rt_anim_pose both compose with these, so a pose at a key time gives
 * the loader's bits. */
void rt_mat4_trs(const double t[3], const double q[4], const double s[3], double m[16]);
void rt_mat4_mul(const double a[16], const double b[16], double r[16]);
/* Set inverse from object_to_world (double precision); returns 0 if singular. */
int rt_instance_set_transform(rt_instance *inst, const double object_to_world[12]);
/* World-space bounds of all instanced triangles. */
void rt_scene_bounds(const rt_scene *scene, double lo[3], double hi[3]);
/* The documented default camera: see rt_scene.c. Used when the file has no camera. */
void rt_scene_default_camera(rt_scene *scene);
/* The default framing for vertical field of view yfov (radians, in (0, pi)) and an image of
 * width / height = aspect: fixed view direction, the eye placed so the scene bounds' eight corners
 * project inside the frame and the bounds touch it on both sides of at least one axis. */
void rt_scene_fit_camera(const rt_scene *scene, double yfov, double aspect, rt_camera *cam);
/* 1 if any material placed by an instance emits (an emissive factor above zero). */
int rt_scene_has_emission(const rt_scene *scene);
uint64_t rt_scene_instanced_tris(const rt_scene *scene);

#endif
