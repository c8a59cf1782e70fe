/* scene_load.c - rt_scene_load: builtin:NAME or a glTF file, with the file checks that need no
 * parser (missing, unreadable, empty, wrong extension) done before tinygltf sees it. */
#include "rt_io.h"
#include "rt_gltf.h"
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

static int has_suffix(const char *s, const char *suffix)
{
    size_t n = strlen(s), k = strlen(suffix);
    return n >= k && strcasecmp(s + n - k, suffix) == 0;
}

rt_status rt_scene_load(const char *path, rt_scene **out)
{
    *out = NULL;
    if (!path || !*path)
        return rt_fail(RT_ERR_INPUT, "(empty scene name): expected a .gltf/.glb path or builtin:NAME");
    if (strncmp(path, "builtin:", 8) == 0)
        return rt_builtin_load(path + 8, out);

    struct stat st;
    if (stat(path, &st) != 0)
        return rt_fail(RT_ERR_INPUT, "%s: cannot open: %s", path, strerror(errno));
    if (!S_ISREG(st.st_mode))
        return rt_fail(RT_ERR_INPUT, "%s: not a regular file", path);
    if (st.st_size == 0)
        return rt_fail(RT_ERR_INPUT, "%s: empty file (0 bytes)", path);
    FILE *f = fopen(path, "rb");
    if (!f)
        return rt_fail(RT_ERR_INPUT, "%s: cannot open: %s", path, strerror(errno));
    fclose(f);
    if (!has_suffix(path, ".gltf") && !has_suffix(path, ".glb"))
        return rt_fail(RT_ERR_INPUT, "%s: unsupported scene type (expected .gltf, .glb or builtin:NAME)", path);
#ifdef RT_HAVE_GLTF
    rt_scene *scene = rt_scene_new(path);
    if (!scene)
        return rt_fail(RT_ERR_RUNTIME, "%s: out of memory", path);
    rt_status st_load = rt_gltf_load(path, scene);
    if (st_load != RT_OK) {
        rt_scene_release(scene);
        return st_load;
    }
    *out = scene;
    return RT_OK;
#else
    return rt_fail(RT_ERR_INPUT, "%s: this build has no glTF support (RT_WITH_GLTF=OFF)", path);
#endif
}
