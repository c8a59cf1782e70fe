/* rt_embree.h - Embree 3 as the oracle: the same scene, the same queries, the same hit record.
 *
 * One Embree scene per rt_mesh holding one triangle geometry with every triangle (so Embree's
 * primID is our prim id, dropped triangles included: Embree skips degenerate and non-finite ones
 * itself), and one instance geometry per rt_instance attached by its instance id with the float
 * object-to-world transform, so Embree reports instID/primID directly. Only built with
 * RT_HAVE_EMBREE. */
#ifndef RT_EMBREE_H
#define RT_EMBREE_H
#include "core/rt_scene.h"
#include "core/rt_error.h"
#include "core/kernels/traverse.h"

typedef struct rt_embree rt_embree;

/* robust: RTC_SCENE_FLAG_ROBUST (watertight mode). threads: Embree's worker threads (0: all). */
rt_status rt_embree_create(const rt_scene *scene, int robust, int threads, rt_embree **out);
void rt_embree_release(rt_embree *e);
/* Closest hit in the closed interval [tmin, tmax]; a miss is t = +inf, prim = inst = RT_INVALID_ID. */
RtHit rt_embree_closest(const rt_embree *e, RtRay ray);
/* Is any triangle hit in [tmin, tmax]? */
bool rt_embree_any(const rt_embree *e, RtRay ray);

#endif
