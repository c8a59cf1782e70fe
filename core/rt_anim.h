/* rt_anim.h - glTF 2.0 animation: node translation / rotation / scale / weights channels sampled
 * at a time, the instance transforms recomposed from the posed node tree, and skinned or morphed
 * meshes (rt_deform) posed (core/kernels/pose.h).
 *
 * Posing changes transforms and deformed meshes' vertices: the instances (their count, order and
 * meshes) and the triangles stay those of the unposed scene, so (inst, prim) ids mean the same at
 * every time. Animation data is checked here, where it is used, so a file with a bad animation
 * still loads and renders its stored pose without --time. */
#ifndef RT_ANIM_H
#define RT_ANIM_H
#include "rt_scene.h"
#include "rt_error.h"

/* The value of one channel at time t (seconds on the file's timeline), clamped to the first /
 * last key; a time equal to a key time gives that key's value. out gets 3 (translation, scale) or
 * 4 (rotation, x y z w, unit) values. RT_ERR_INPUT, naming scene->source, for bad channel data
 * (unknown interpolation, output type or key count, key times not finite and increasing). */
rt_status rt_anim_sample(const rt_scene *scene, uint32_t animation, uint32_t channel, double t, double out[4]);

/* Apply animation's node channels at time t to scene->nodes, recompose the transforms of the
 * instances below an animated node and pose every deformed mesh (morph targets with the stored
 * weights or the animation's weights channel, then the skin at the posed joints); animation -1
 * poses no node but still poses deformed meshes at the stored TRS and weights. A skinned mesh's
 * instance is placed at its first joint's world translation o (identity linear part) and its
 * vertices posed relative to o, so a skin far from the origin keeps xform.h's precision. Sets
 * scene->animated when anything moved or was deformed. RT_ERR_INPUT for an index beyond the file's
 * animations, bad channel data (a weights channel's values per key must be the target count), or
 * a pose that gives an instance a singular transform or a joint a non-finite matrix. */
rt_status rt_anim_pose(rt_scene *scene, int32_t animation, double t);

/* Smallest first key time and largest last key time over the animation's channels (0, 0 if it
 * has none). */
void rt_anim_time_range(const rt_animation *a, double *t0, double *t1);

/* pose.c: mesh->positions (and normals) from mesh->deform, with the morph weights (deform's
 * num_targets) and, for a skin, its joint matrices as float rows (12 per joint: x y z t of rows
 * 0..2) with origin (3 floats) subtracted from their translations: positions relative to origin
 * (pose.h's rt_pose_recentre). joint_rows NULL applies the morph targets only. */
void rt_pose_mesh(rt_mesh *mesh, const float *joint_rows, const float *origin, const float *weights);

#endif
