/* rt_io.h - getting scenes in and images out. C API over the C++ adapters. */
#ifndef RT_IO_H
#define RT_IO_H
#include "rt_scene.h"
#include "rt_error.h"

/* Load a scene: a .gltf/.glb path or "builtin:NAME" (builtin:cornell). On failure returns
 * RT_ERR_INPUT (bad or unsupported input) or RT_ERR_RUNTIME and records a one-line message that
 * names the file and the problem; *out is NULL. Warnings (skipped features) go to rt_warn. */
rt_status rt_scene_load(const char *path, rt_scene **out);

/* Builtin scenes (builtin_scenes.c). names: NULL-terminated list for --help. */
rt_status rt_builtin_load(const char *name, rt_scene **out);
extern const char *const rt_builtin_names[];

#endif
