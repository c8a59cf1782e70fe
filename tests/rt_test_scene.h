/* rt_test_scene.h - a test's scene, its accel (the default builder) and its render data, with the
 * emitter table when nee is set (a next-event test on a scene without emitters tests nothing). */
#ifndef RT_TEST_SCENE_H
#define RT_TEST_SCENE_H
#include <string.h>
#include "rt_test.h"
#include "core/rt_accel.h"
#include "core/rt_render_data.h"
#include "core/rt_error.h"
#include "io/rt_io.h"

static inline void rt_test_scene(const char *path, int nee, rt_scene **scene, rt_accel **accel, rt_render_data **rd)
{
    *scene = NULL;
    *accel = NULL;
    *rd = NULL;
    REQUIRE(rt_scene_load(path, scene) == RT_OK, "%s", rt_last_error());
    rt_accel_desc ad;
    memset(&ad, 0, sizeof ad);
    ad.build = rt_build_desc_defaults(ad.build);
    REQUIRE(rt_accel_build(*scene, &ad, accel) == RT_OK, "%s", rt_last_error());
    REQUIRE(rt_render_data_build(*scene, *accel, rd) == RT_OK, "%s", rt_last_error());
    if (nee) {
        REQUIRE(rt_render_data_add_emitters(*rd, *scene) == RT_OK, "%s", rt_last_error());
        REQUIRE((*rd)->num_emitters > 0, "%s: next-event estimation on a scene without emitters tests nothing", path);
    }
}
#endif
