/* rt_gltf.h - the tinygltf adapter's C entry point (gltf_tinygltf.cpp). */
#ifndef RT_GLTF_H
#define RT_GLTF_H
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

/* rt_scene.h and rt_error.h are C headers without linkage guards: give them C linkage here. */
#ifdef __cplusplus
extern "C" {
#endif
#include "rt_scene.h"
#include "rt_error.h"

/* Fill an empty scene (from rt_scene_new) from a glTF 2.0 .gltf or .glb file. On failure returns
 * RT_ERR_INPUT or RT_ERR_RUNTIME with a one-line message that starts with the path; the scene
 * is then partially filled and must be released by the caller. */
rt_status rt_gltf_load(const char *path, rt_scene *scene);

#ifdef __cplusplus
}
#endif
#endif
