/* test_anim.c - rigid glTF animation (core/anim.c): poses at key times equal the file's key values
 * (read with the same loader), LINEAR / slerp midpoints, clamping, and a generated file with STEP
 * and CUBICSPLINE samplers against hand-derived values. Also writes the bad-animation files that
 * tests/anim.cmake feeds to the CLI (this test is their fixture). */
#include "rt_test.h"
#include "core/rt_anim.h"
#include "io/rt_io.h"
#include <math.h>
#include <string.h>

static void key_value(const rt_anim_channel *ch, uint32_t k, double out[4])
{
    uint32_t w = ch->path == 1 ? 4 : 3, off = ch->interpolation == 2 ? w : 0;
    for (uint32_t i = 0; i < w; ++i)
        out[i] = ch->values[(size_t)k * ch->components + off + i];
    if (ch->path == 1) {
        double n = sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2] + out[3] * out[3]);
        for (int i = 0; i < 4; ++i)
            out[i] /= n;
    }
}

static double max_diff(const double *a, const double *b, uint32_t n)
{
    double d = 0.0;
    for (uint32_t i = 0; i < n; ++i)
        d = fmax(d, fabs(a[i] - b[i]));
    return d;
}

/* Row-major 3x4 of a node's world transform, composed here from the posed TRS (independently of
 * core/anim.c's column-major code). */
static void node_world(const rt_scene *s, int32_t n, double out[12])
{
    const rt_node *nd = &s->nodes[n];
    double l[12];
    if (nd->has_matrix) {
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c)
                l[4 * r + c] = nd->matrix[4 * c + r];
    } else {
        const double *q = nd->rotation, *t = nd->translation, *sc = nd->scale;
        /* the loader normalises a stored quaternion that is not unit to float precision */
        double qn = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        double x = q[0] / qn, y = q[1] / qn, z = q[2] / qn, w = q[3] / qn;
        double rm[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
                        2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                        2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)};
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c)
                l[4 * r + c] = rm[3 * r + c] * sc[c];
            l[4 * r + 3] = t[r];
        }
    }
    if (nd->parent < 0) {
        memcpy(out, l, sizeof l);
        return;
    }
    double p[12];
    node_world(s, nd->parent, p);
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c)
            out[4 * r + c] = p[4 * r] * l[c] + p[4 * r + 1] * l[4 + c] + p[4 * r + 2] * l[8 + c] + (c == 3 ? p[4 * r + 3] : 0);
}

/* Every channel of animation 0 of a shared scene: keys, midpoints, clamping, and the posed nodes. */
static void check_shared(const char *rel)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/scenes/%s", RT_SHARED_DIR, rel);
    rt_scene *s = NULL;
    REQUIRE(rt_scene_load(path, &s) == RT_OK, "%s: %s", path, rt_last_error());
    REQUIRE(s->num_animations > 0 && s->animations[0].num_channels > 0, "%s: no animation", rel);
    const rt_animation *an = &s->animations[0];
    int midpoints = 0;
    for (uint32_t c = 0; c < an->num_channels; ++c) {
        const rt_anim_channel *ch = &an->channels[c];
        if (ch->path == 3)
            continue;
        uint32_t w = ch->path == 1 ? 4 : 3, n = ch->num_keys;
        double v[4], want[4], want2[4];
        for (uint32_t k = 0; k < n; ++k) {
            REQUIRE(rt_anim_sample(s, 0, c, (double)ch->times[k], v) == RT_OK, "%s", rt_last_error());
            key_value(ch, k, want);
            CHECK(max_diff(v, want, w) == 0.0, "%s channel %u key %u: off by %g", rel, c, k, max_diff(v, want, w));
        }
        REQUIRE(rt_anim_sample(s, 0, c, (double)ch->times[0] - 1.0, v) == RT_OK, "%s", rt_last_error());
        key_value(ch, 0, want);
        CHECK(max_diff(v, want, w) == 0.0, "%s channel %u before the first key", rel, c);
        REQUIRE(rt_anim_sample(s, 0, c, (double)ch->times[n - 1] + 1.0, v) == RT_OK, "%s", rt_last_error());
        key_value(ch, n - 1, want);
        CHECK(max_diff(v, want, w) == 0.0, "%s channel %u after the last key", rel, c);
        if (ch->interpolation != 0)
            continue;
        for (uint32_t k = 0; k + 1 < n; ++k) {
            double t = 0.5 * ((double)ch->times[k] + (double)ch->times[k + 1]);
            REQUIRE(rt_anim_sample(s, 0, c, t, v) == RT_OK, "%s", rt_last_error());
            key_value(ch, k, want);
            key_value(ch, k + 1, want2);
            if (ch->path == 1) {
                /* the slerp midpoint on the shorter arc is the normalised sum of the two ends */
                double d = want[0] * want2[0] + want[1] * want2[1] + want[2] * want2[2] + want[3] * want2[3];
                double sg = d < 0.0 ? -1.0 : 1.0, len = 0.0;
                for (int i = 0; i < 4; ++i) {
                    want[i] += sg * want2[i];
                    len += want[i] * want[i];
                }
                for (int i = 0; i < 4; ++i)
                    want[i] /= sqrt(len);
            } else {
                for (uint32_t i = 0; i < w; ++i)
                    want[i] = 0.5 * (want[i] + want2[i]);
            }
            CHECK(max_diff(v, want, w) < 1e-9, "%s channel %u between keys %u and %u: off by %g", rel, c, k, k + 1,
                  max_diff(v, want, w));
            ++midpoints;
        }
    }
    CHECK(midpoints > 0, "%s: no LINEAR channel checked between keys", rel);

    /* posing at channel c's second key time puts that key's value on the target node, and keeps
     * the instances (count, order, meshes) */
    for (uint32_t c = 0; c < an->num_channels; ++c) {
        const rt_anim_channel *ch = &an->channels[c];
        if (ch->path == 3 || ch->num_keys < 2)
            continue;
        rt_scene *p = NULL;
        REQUIRE(rt_scene_load(path, &p) == RT_OK, "%s", rt_last_error());
        REQUIRE(rt_anim_pose(p, 0, (double)ch->times[1]) == RT_OK, "%s", rt_last_error());
        double want[4];
        key_value(ch, 1, want);
        const rt_node *nd = &p->nodes[ch->node];
        const double *got = ch->path == 0 ? nd->translation : ch->path == 1 ? nd->rotation : nd->scale;
        CHECK(max_diff(got, want, ch->path == 1 ? 4 : 3) == 0.0, "%s: node %d after posing channel %u", rel,
              ch->node, c);
        CHECK(p->num_instances == s->num_instances, "%s: instance count changed", rel);
        for (uint32_t i = 0; i < p->num_instances && i < s->num_instances; ++i) {
            const rt_instance *in = &p->instances[i];
            CHECK(in->mesh == s->instances[i].mesh && in->node == s->instances[i].node, "%s: instance %u changed",
                  rel, i);
            if (in->node < 0 || in->skinned)
                continue;
            /* the instance sits at its node's posed world transform (no GPU instancing here) */
            double w[12];
            node_world(p, in->node, w);
            CHECK(max_diff(w, in->object_to_world, 12) < 1e-9, "%s: instance %u off its posed node by %g", rel, i,
                  max_diff(w, in->object_to_world, 12));
        }
        rt_scene_release(p);
    }
    rt_scene_release(s);
}

enum { GOOD, BAD_DECREASING, BAD_CUBIC_COUNT, BAD_ROTATION_TYPE, BAD_INTERPOLATION, BAD_NAN_TIME, NUM_VARIANTS };
static const char *const variant_names[] = {"anim_gen.gltf", "anim_bad_decreasing.gltf", "anim_bad_cubic_count.gltf",
                                            "anim_bad_rotation_type.gltf", "anim_bad_interpolation.gltf",
                                            "anim_bad_nan_time.gltf"};

/* Two one-triangle nodes: node 0 moved by a STEP translation over keys 0, 1, 2 s; node 1 by a
 * CUBICSPLINE translation over keys 0, 2 s. */
static void write_gltf(int variant, char *path, size_t cap)
{
    float buf[3 + 9 + 2 + 18 + 9];
    const float times3[3] = {0, variant == BAD_NAN_TIME ? NAN : 1, variant == BAD_DECREASING ? 0.5f : 2};
    const float step[9] = {0, 0, 0, 1, 2, 3, 4, 5, 6};
    const float times2[2] = {0, 2};
    /* (in-tangent, value, out-tangent) per key */
    const float cubic[18] = {0, 0, 0, 0, 0, 0, 4, 0, 0, 0, 8, 0, 2, 2, 0, 0, 0, 0};
    const float tri[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    memcpy(buf, times3, sizeof times3);
    memcpy(buf + 3, step, sizeof step);
    memcpy(buf + 12, times2, sizeof times2);
    memcpy(buf + 14, cubic, sizeof cubic);
    memcpy(buf + 32, tri, sizeof tri);
    char b64[256];
    rt_test_base64((const unsigned char *)buf, sizeof buf, b64);
    snprintf(path, cap, "%s/%s", RT_BINARY_DIR, variant_names[variant]);
    FILE *f = fopen(path, "w");
    REQUIRE(f, "cannot write %s", path);
    fprintf(f,
            "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0,1]}],"
            "\"nodes\":[{\"mesh\":0},{\"mesh\":0}],"
            "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":4}}]}],"
            "\"buffers\":[{\"byteLength\":%zu,\"uri\":\"data:application/octet-stream;base64,%s\"}],"
            "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":12},"
            "{\"buffer\":0,\"byteOffset\":12,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":48,\"byteLength\":8},"
            "{\"buffer\":0,\"byteOffset\":56,\"byteLength\":72},{\"buffer\":0,\"byteOffset\":128,\"byteLength\":36}],"
            "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"SCALAR\"},"
            "{\"bufferView\":1,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
            "{\"bufferView\":2,\"componentType\":5126,\"count\":2,\"type\":\"SCALAR\"},"
            "{\"bufferView\":3,\"componentType\":5126,\"count\":%d,\"type\":\"VEC3\"},"
            "{\"bufferView\":4,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]}],"
            "\"animations\":[{\"name\":\"gen\",\"samplers\":[{\"input\":0,\"output\":1,\"interpolation\":\"%s\"},"
            "{\"input\":2,\"output\":3,\"interpolation\":\"CUBICSPLINE\"}],"
            "\"channels\":[{\"sampler\":0,\"target\":{\"node\":0,\"path\":\"%s\"}},"
            "{\"sampler\":1,\"target\":{\"node\":1,\"path\":\"translation\"}}]}]}\n",
            sizeof buf, b64, variant == BAD_CUBIC_COUNT ? 2 : 6,
            variant == BAD_INTERPOLATION ? "QUADRATIC" : "STEP",
            variant == BAD_ROTATION_TYPE ? "rotation" : "translation");
    REQUIRE(fclose(f) == 0, "cannot write %s", path);
}

static void check_generated(void)
{
    char path[1024];
    write_gltf(GOOD, path, sizeof path);
    rt_scene *s = NULL;
    REQUIRE(rt_scene_load(path, &s) == RT_OK, "%s", rt_last_error());
    REQUIRE(s->num_animations == 1 && s->animations[0].num_channels == 2, "%s: channels", path);
    /* STEP: the value of the last key at or before t */
    static const struct { double t; double v[3]; } step[] = {
        {-1, {0, 0, 0}}, {0, {0, 0, 0}}, {0.999, {0, 0, 0}}, {1, {1, 2, 3}}, {1.5, {1, 2, 3}}, {2, {4, 5, 6}}, {9, {4, 5, 6}}};
    for (size_t i = 0; i < sizeof step / sizeof step[0]; ++i) {
        double v[4];
        REQUIRE(rt_anim_sample(s, 0, 0, step[i].t, v) == RT_OK, "%s", rt_last_error());
        CHECK(max_diff(v, step[i].v, 3) == 0.0, "STEP at %g: (%g %g %g)", step[i].t, v[0], v[1], v[2]);
    }
    /* CUBICSPLINE, keys at 0 and 2 s (td = 2): v0 = 0, b0 = (4,0,0), a1 = (0,8,0), v1 = (2,2,0).
     * At u = 1/2: h00 = h01 = 1/2, h10 = 1/8, h11 = -1/8, so p = v1/2 + 2*b0/8 - 2*a1/8 = (2,-1,0).
     * At u = 1/4 (t = 0.5): h00 = 27/32, h10 = 9/64, h01 = 5/32, h11 = -3/64:
     * p = (5/32)*(2,2,0) + (18/64)*(4,0,0) - (6/64)*(0,8,0) = (1.4375, -0.4375, 0). */
    static const struct { double t; double v[3]; } cub[] = {
        {-1, {0, 0, 0}}, {0, {0, 0, 0}}, {0.5, {1.4375, -0.4375, 0}}, {1, {2, -1, 0}}, {2, {2, 2, 0}}, {3, {2, 2, 0}}};
    for (size_t i = 0; i < sizeof cub / sizeof cub[0]; ++i) {
        double v[4];
        REQUIRE(rt_anim_sample(s, 0, 1, cub[i].t, v) == RT_OK, "%s", rt_last_error());
        CHECK(max_diff(v, cub[i].v, 3) < 1e-12, "CUBICSPLINE at %g: (%g %g %g)", cub[i].t, v[0], v[1], v[2]);
    }
    /* the instances of the posed roots carry the translations */
    REQUIRE(s->num_instances == 2, "%u instances", s->num_instances);
    REQUIRE(rt_anim_pose(s, 0, 1.0) == RT_OK, "%s", rt_last_error());
    const double *m0 = s->instances[0].object_to_world, *m1 = s->instances[1].object_to_world;
    CHECK(m0[3] == 1 && m0[7] == 2 && m0[11] == 3, "instance 0 at (%g %g %g)", m0[3], m0[7], m0[11]);
    CHECK(fabs(m1[3] - 2) < 1e-12 && fabs(m1[7] + 1) < 1e-12 && m1[11] == 0, "instance 1 at (%g %g %g)", m1[3],
          m1[7], m1[11]);
    CHECK(s->instances[0].world_to_object[3] == -1, "inverse not updated");
    CHECK(rt_anim_pose(s, 1, 1.0) == RT_ERR_INPUT, "animation 1 of 1 accepted");
    rt_scene_release(s);

    for (int v = BAD_DECREASING; v < NUM_VARIANTS; ++v) {
        write_gltf(v, path, sizeof path);
        rt_scene *b = NULL;
        /* read as today without posing; refused where the animation is used */
        REQUIRE(rt_scene_load(path, &b) == RT_OK, "%s: %s", path, rt_last_error());
        CHECK(rt_anim_pose(b, 0, 0.5) == RT_ERR_INPUT, "%s posed", path);
        rt_test_bad_file_message(variant_names[v], path, rt_last_error());
        rt_scene_release(b);
    }
}

int main(void)
{
    rt_set_quiet(1);
    check_shared("box_animated/BoxAnimated.glb");
    check_shared("cesium_milk_truck/CesiumMilkTruck.glb");
    check_generated();
    return rt_test_finish("test_anim");
}
