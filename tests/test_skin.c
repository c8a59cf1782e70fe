/* test_skin.c - skinning through the loader, posing and the per-frame update on a generated file:
 * a closed tube (rings of shared vertices, capped) bent by a joint that rotates 90 degrees about
 * x over one second, its weights split over JOINTS_0/WEIGHTS_0 and JOINTS_1/WEIGHTS_1; and a
 * morphed triangle (two targets, mesh weights, a CUBICSPLINE weights channel) posed at times whose
 * weights are derived by hand.
 *
 * The hard case: at every frame, rays from inside the bent tube (ring centres, random directions)
 * all hit it - the posed mesh stays watertight, on a fresh build and on the refit tree. Also the
 * top cap's centre at t = 1 against its position derived by hand, and bad skin data (a JOINTS
 * value beyond the joints, too few inverse bind matrices, a WEIGHTS count unlike POSITION's):
 * one line naming the file, no crash. Writes skin_gen.gltf and the bad variants (fixture
 * skin_files) for tests/bad_input.cmake. */
#include "rt_test.h"
#include "core/rt_accel.h"
#include "core/rt_anim.h"
#include "core/kernels/traverse.h"
#include "io/rt_io.h"
#include <math.h>
#include <string.h>

#define PI 3.14159265358979323846
enum { RINGS = 16, SEGS = 24, NV = (RINGS + 1) * SEGS + 2, NT = RINGS * SEGS * 2 + 2 * SEGS };
enum { GOOD, FAR, BAD_JOINT, BAD_IBM, BAD_WEIGHTS_COUNT, NUM_VARIANTS };
static const char *const variant_names[] = {"skin_gen.gltf", "skin_far.gltf", "skin_bad_joint.gltf", "skin_bad_ibm.gltf",
                                            "skin_bad_weights_count.gltf"};
#define FAR_X 100000.0

static unsigned long long rng_state = 4242;
static double rnd(void) { return rt_test_u01(&rng_state); }

/* Buffer sections, in bytes: positions, indices, JOINTS_0, WEIGHTS_0, JOINTS_1, WEIGHTS_1, two
 * inverse bind matrices, two key times, two rotations. */
#define OFF_POS 0
#define OFF_IDX (OFF_POS + 12 * NV)
#define OFF_J0 (OFF_IDX + 12 * NT)
#define OFF_W0 (OFF_J0 + 4 * NV)
#define OFF_J1 (OFF_W0 + 16 * NV)
#define OFF_W1 (OFF_J1 + 4 * NV)
#define OFF_IBM (OFF_W1 + 16 * NV)
#define OFF_TIME (OFF_IBM + 128)
#define OFF_ROT (OFF_TIME + 8)
#define BUF_BYTES (OFF_ROT + 32)

/* Joint 0 at the origin, joint 1 one unit up (its child); the tube (radius 0.3) runs from y = 0 to
 * 2, joint 1's weight ramping from 0 at y = 0.7 to 1 at y = 1.3, each vertex's weights halved
 * into the two sets. Joint 1 turns from no rotation (t = 0) to 90 degrees about x (t = 1). */
static void write_gltf(int variant, char *path, size_t cap)
{
    static unsigned char buf[BUF_BYTES];
    float *pos = (float *)(buf + OFF_POS), *w0 = (float *)(buf + OFF_W0), *w1 = (float *)(buf + OFF_W1);
    uint32_t *idx = (uint32_t *)(buf + OFF_IDX);
    unsigned char *j0 = buf + OFF_J0, *j1 = buf + OFF_J1;
    for (int v = 0; v < NV; ++v) {
        double x, y, z;
        if (v < (RINGS + 1) * SEGS) {
            int i = v / SEGS, s = v % SEGS;
            x = 0.3 * cos(2 * PI * s / SEGS);
            z = 0.3 * sin(2 * PI * s / SEGS);
            y = 2.0 * i / RINGS;
        } else {
            x = z = 0.0;
            y = v == NV - 2 ? 0.0 : 2.0;
        }
        pos[3 * v] = (float)x;
        pos[3 * v + 1] = (float)y;
        pos[3 * v + 2] = (float)z;
        float b = (float)fmin(1.0, fmax(0.0, (y - 0.7) / 0.6)), a = 1.0f - b;
        const float ws[4] = {0.5f * a, 0.5f * b, 0.0f, 0.0f};
        const unsigned char js[4] = {0, 1, 0, 0};
        memcpy(w0 + 4 * v, ws, sizeof ws);
        memcpy(w1 + 4 * v, ws, sizeof ws);
        memcpy(j0 + 4 * v, js, sizeof js);
        memcpy(j1 + 4 * v, js, sizeof js);
    }
    if (variant == BAD_JOINT)
        j1[4 * (NV - 1) + 1] = 2; /* the top centre's weight on a third joint of two */
    int t = 0;
    for (int i = 0; i < RINGS; ++i)
        for (int s = 0; s < SEGS; ++s) {
            uint32_t a = (uint32_t)(i * SEGS + s), b = (uint32_t)(i * SEGS + (s + 1) % SEGS);
            const uint32_t q[6] = {a, b, a + SEGS, b, b + SEGS, a + SEGS};
            memcpy(idx + 6 * t++, q, sizeof q);
        }
    uint32_t *cap_idx = idx + 6 * t;
    for (int s = 0; s < SEGS; ++s) {
        uint32_t a = (uint32_t)s, b = (uint32_t)((s + 1) % SEGS);
        const uint32_t lo[3] = {NV - 2, b, a}, hi[3] = {NV - 1, RINGS * SEGS + a, RINGS * SEGS + b};
        memcpy(cap_idx + 6 * s, lo, sizeof lo);
        memcpy(cap_idx + 6 * s + 3, hi, sizeof hi);
    }
    float ibm[32] = {0};
    for (int k = 0; k < 4; ++k)
        ibm[5 * k] = ibm[16 + 5 * k] = 1.0f;
    ibm[16 + 13] = -1.0f; /* joint 1's bind pose is one unit up: its inverse moves down */
    memcpy(buf + OFF_IBM, ibm, sizeof ibm);
    const float times[2] = {0.0f, 1.0f}, rot[8] = {0, 0, 0, 1, (float)sin(PI / 4), 0, 0, (float)cos(PI / 4)};
    memcpy(buf + OFF_TIME, times, sizeof times);
    memcpy(buf + OFF_ROT, rot, sizeof rot);
    char *b64 = malloc(4 * (BUF_BYTES / 3 + 2) + 1);
    REQUIRE(b64, "out of memory");
    rt_test_base64(buf, BUF_BYTES, b64);
    snprintf(path, cap, "%s/%s", RT_BINARY_DIR, variant_names[variant]);
    FILE *f = fopen(path, "w");
    REQUIRE(f, "cannot write %s", path);
    fprintf(f,
            "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0,2]}],"
            "\"nodes\":[{\"name\":\"root\",\"children\":[1],\"translation\":[%.1f,0,0]},{\"name\":\"bend\",\"translation\":[0,1,0]},"
            "{\"name\":\"tube\",\"mesh\":0,\"skin\":0,\"translation\":[5,0,0]}],"
            "\"skins\":[{\"joints\":[0,1],\"inverseBindMatrices\":6}],"
            "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"JOINTS_0\":2,\"WEIGHTS_0\":3,"
            "\"JOINTS_1\":4,\"WEIGHTS_1\":5},\"indices\":1}]}],"
            "\"buffers\":[{\"byteLength\":%d,\"uri\":\"data:application/octet-stream;base64,%s\"}],"
            "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":%d,\"byteLength\":%d},{\"buffer\":0,\"byteOffset\":%d,\"byteLength\":%d},"
            "{\"buffer\":0,\"byteOffset\":%d,\"byteLength\":%d},{\"buffer\":0,\"byteOffset\":%d,\"byteLength\":%d},"
            "{\"buffer\":0,\"byteOffset\":%d,\"byteLength\":%d},{\"buffer\":0,\"byteOffset\":%d,\"byteLength\":%d},"
            "{\"buffer\":0,\"byteOffset\":%d,\"byteLength\":128},{\"buffer\":0,\"byteOffset\":%d,\"byteLength\":8},"
            "{\"buffer\":0,\"byteOffset\":%d,\"byteLength\":32}],"
            "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":%d,\"type\":\"VEC3\"},"
            "{\"bufferView\":1,\"componentType\":5125,\"count\":%d,\"type\":\"SCALAR\"},"
            "{\"bufferView\":2,\"componentType\":5121,\"count\":%d,\"type\":\"VEC4\"},"
            "{\"bufferView\":3,\"componentType\":5126,\"count\":%d,\"type\":\"VEC4\"},"
            "{\"bufferView\":4,\"componentType\":5121,\"count\":%d,\"type\":\"VEC4\"},"
            "{\"bufferView\":5,\"componentType\":5126,\"count\":%d,\"type\":\"VEC4\"},"
            "{\"bufferView\":6,\"componentType\":5126,\"count\":%d,\"type\":\"MAT4\"},"
            "{\"bufferView\":7,\"componentType\":5126,\"count\":2,\"type\":\"SCALAR\"},"
            "{\"bufferView\":8,\"componentType\":5126,\"count\":2,\"type\":\"VEC4\"}],"
            "\"animations\":[{\"name\":\"bend\",\"samplers\":[{\"input\":7,\"output\":8,\"interpolation\":\"LINEAR\"}],"
            "\"channels\":[{\"sampler\":0,\"target\":{\"node\":1,\"path\":\"rotation\"}}]}]}\n",
            variant == FAR ? FAR_X : 0.0, BUF_BYTES, b64, OFF_POS, 12 * NV, OFF_IDX, 12 * NT, OFF_J0, 4 * NV, OFF_W0, 16 * NV, OFF_J1, 4 * NV, OFF_W1,
            16 * NV, OFF_IBM, OFF_TIME, OFF_ROT, NV, 3 * NT, NV, NV, NV, variant == BAD_WEIGHTS_COUNT ? NV - 1 : NV,
            variant == BAD_IBM ? 1 : 2);
    free(b64);
    REQUIRE(fclose(f) == 0, "cannot write %s", path);
}

/* Rays from the posed ring centres (rings 1 .. RINGS-1, placed by instance 0) in random
 * directions: how many miss. */
static uint32_t misses(const rt_accel *acc, const rt_scene *s, uint32_t nrays)
{
    const rt_mesh *m = &s->meshes[0];
    const double *w = s->instances[0].object_to_world;
    RtKernelData kd = rt_accel_kernel_data(acc);
    uint32_t miss = 0;
    for (uint32_t k = 0; k < nrays; ++k) {
        int ring = 1 + (int)(k % (RINGS - 1));
        double c[3] = {w[3], w[7], w[11]};
        for (int s = 0; s < SEGS; ++s)
            for (int a = 0; a < 3; ++a)
                c[a] += m->positions[3 * (ring * SEGS + s) + a] / SEGS;
        double d[3] = {rnd() - 0.5, rnd() - 0.5, rnd() - 0.5};
        RtRay r = rt_make_ray(make_vec3((float)c[0], (float)c[1], (float)c[2]),
                              make_vec3((float)d[0], (float)d[1], (float)d[2]), 0.0f, INFINITY);
        RtTraceStats st = {0, 0, 0, 0};
        miss += rt_trace_closest(&kd, r, &st).inst == RT_INVALID_ID;
    }
    return miss;
}

/* variant GOOD, or FAR: the root joint 10^5 out along x */
static void check_watertight(int variant)
{
    char path[1024];
    const double ox = variant == FAR ? FAR_X : 0.0;
    write_gltf(variant, path, sizeof path);
    rt_scene *s = NULL;
    REQUIRE(rt_scene_load(path, &s) == RT_OK, "%s", rt_last_error());
    REQUIRE(s->num_meshes == 1 && s->meshes[0].deform && s->meshes[0].deform->num_sets == 2,
            "%s: one deformed mesh with two JOINTS/WEIGHTS sets", path);
    REQUIRE(s->meshes[0].num_tris == NT, "%u triangles", s->meshes[0].num_tris);
    rt_accel_desc d = {0};
    rt_accel *upd = NULL;
    REQUIRE(rt_anim_pose(s, 0, 0.0) == RT_OK, "pose: %s", rt_last_error());
    REQUIRE(rt_accel_build(s, &d, &upd) == RT_OK, "build: %s", rt_last_error());
    const uint32_t nrays = 4000;
    for (int f = 0; f <= 10; ++f) {
        const double t = 0.1 * f;
        REQUIRE(rt_anim_pose(s, 0, t) == RT_OK, "pose at %g: %s", t, rt_last_error());
        rt_scene_update u;
        CHECK(rt_accel_update_scene(upd, s, &d, &u) == RT_OK, "update at %g: %s", t, rt_last_error());
        CHECK(u.deformed == 1, "at %g: %u meshes deformed", t, u.deformed);
        rt_accel *fresh = NULL;
        REQUIRE(rt_accel_build(s, &d, &fresh) == RT_OK, "build at %g: %s", t, rt_last_error());
        uint32_t mf = misses(fresh, s, nrays), mu = misses(upd, s, nrays);
        CHECK(mf == 0 && mu == 0, "t = %g: %u (fresh build) and %u (updated tree) of %u rays from inside miss", t, mf,
              mu, nrays);
        rt_accel_release(fresh);
    }
    printf("bent tube at x = %g: 11 frames x %u rays from inside, fresh and updated trees checked\n", ox, nrays);
    /* at t = 1 the top centre (0,2,0), all joint 1: T(ox,0,0) T(0,1,0) Rx(90) T(0,-1,0) takes it to
     * (ox,1,1); the tube node's own translation (5,0,0) is ignored, as glTF says for a skinned mesh.
     * The instance sits at the root joint (ox,0,0) and the vertices relative to it keep the
     * precision of their distance from it (world-space floats at 10^5 would be 2^-7 apart) */
    const double *o2w = s->instances[0].object_to_world;
    CHECK(o2w[3] == ox && o2w[7] == 0.0 && o2w[11] == 0.0 && o2w[0] == 1.0 && o2w[5] == 1.0 && o2w[10] == 1.0,
          "the skinned instance at its root joint (%g %g %g)", o2w[3], o2w[7], o2w[11]);
    const float *top = s->meshes[0].positions + 3 * (NV - 1);
    CHECK(fabs(top[0]) < 1e-6 && fabs(top[1] - 1.0) < 1e-6 && fabs(top[2] - 1.0) < 1e-6,
          "top centre at t = 1, relative to the instance: (%.9g %.9g %.9g)", top[0], top[1], top[2]);
    const float *bottom = s->meshes[0].positions + 3 * (NV - 2);
    CHECK(bottom[0] == 0.0f && bottom[1] == 0.0f && bottom[2] == 0.0f, "bottom centre stays at the origin");
    rt_accel_release(upd);
    rt_scene_release(s);
}

/* Morph targets on one triangle: target 0 lifts every vertex by (0,0,1), target 1 moves vertex 1 by
 * (1,0,0); mesh weights (0.5, 0); a CUBICSPLINE weights channel over keys 0 and 2 s:
 * (in-tangent, value, out-tangent) = ((0,0), (0,0), (1,0)) and ((0,2), (1,1), (0,0)). Variants:
 * three mesh weights for two targets (refused at load), and five output values per key where the
 * cubic spline needs six (refused where --time uses it). */
enum { MORPH_GOOD, MORPH_BAD_WEIGHTS, MORPH_BAD_CHANNEL, MORPH_VARIANTS };
static const char *const morph_names[] = {"morph_gen.gltf", "morph_bad_weights.gltf", "morph_bad_channel.gltf"};

static void write_morph(int variant, char *path, size_t cap)
{
    float buf[9 + 9 + 9 + 2 + 12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, /* POSITION */
                                     0, 0, 1, 0, 0, 1, 0, 0, 1, /* target 0 */
                                     0, 0, 0, 1, 0, 0, 0, 0, 0, /* target 1 */
                                     0, 2,                      /* key times */
                                     0, 0, 0, 0, 1, 0, 0, 2, 1, 1, 0, 0};
    char b64[256];
    rt_test_base64((const unsigned char *)buf, sizeof buf, b64);
    snprintf(path, cap, "%s/%s", RT_BINARY_DIR, morph_names[variant]);
    FILE *f = fopen(path, "w");
    REQUIRE(f, "cannot write %s", path);
    fprintf(f,
            "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],"
            "\"nodes\":[{\"mesh\":0,\"translation\":[10,0,0]}],"
            "\"meshes\":[{\"weights\":[0.5,0%s],\"primitives\":[{\"attributes\":{\"POSITION\":0},"
            "\"targets\":[{\"POSITION\":1},{\"POSITION\":2}]}]}],"
            "\"buffers\":[{\"byteLength\":%zu,\"uri\":\"data:application/octet-stream;base64,%s\"}],"
            "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":36},"
            "{\"buffer\":0,\"byteOffset\":72,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":108,\"byteLength\":8},"
            "{\"buffer\":0,\"byteOffset\":116,\"byteLength\":48}],"
            "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]},"
            "{\"bufferView\":1,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
            "{\"bufferView\":2,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
            "{\"bufferView\":3,\"componentType\":5126,\"count\":2,\"type\":\"SCALAR\"},"
            "{\"bufferView\":4,\"componentType\":5126,\"count\":%d,\"type\":\"SCALAR\"}],"
            "\"animations\":[{\"samplers\":[{\"input\":3,\"output\":4,\"interpolation\":\"CUBICSPLINE\"}],"
            "\"channels\":[{\"sampler\":0,\"target\":{\"node\":0,\"path\":\"weights\"}}]}]}\n",
            variant == MORPH_BAD_WEIGHTS ? ",0" : "", sizeof buf, b64, variant == MORPH_BAD_CHANNEL ? 10 : 12);
    REQUIRE(fclose(f) == 0, "cannot write %s", path);
}

static void check_morph(void)
{
    char path[1024];
    write_morph(MORPH_GOOD, path, sizeof path);
    rt_scene *s = NULL;
    REQUIRE(rt_scene_load(path, &s) == RT_OK, "%s", rt_last_error());
    REQUIRE(s->num_meshes == 1 && s->meshes[0].deform && s->meshes[0].deform->num_targets == 2, "%s: two targets", path);
    const float *p = s->meshes[0].positions;
    CHECK(p[2] == 0.0f && p[3] == 1.0f, "without posing the base shape");
    /* (time, animation, weights) and the positions of vertices 0 and 1 they give: at t = 1 (u = 1/2,
     * interval 2) w = v0/2 + 2 b0/8 + v1/2 - 2 a1/8 = (0.75, 0); at 2 the key (1, 1); animation -1
     * the mesh weights (0.5, 0) */
    static const struct { double t; int anim; float z, x1; } want[] = {
        {0.0, 0, 0.0f, 1.0f}, {1.0, 0, 0.75f, 1.0f}, {2.0, 0, 1.0f, 2.0f}, {5.0, 0, 1.0f, 2.0f}, {1.0, -1, 0.5f, 1.0f}};
    for (size_t i = 0; i < sizeof want / sizeof *want; ++i) {
        REQUIRE(rt_anim_pose(s, want[i].anim, want[i].t) == RT_OK, "pose: %s", rt_last_error());
        CHECK(p[0] == 0.0f && p[2] == want[i].z && p[3] == want[i].x1 && p[5] == want[i].z && p[8] == want[i].z,
              "morph at t = %g, animation %d: v0 (%g %g %g), v1 (%g %g %g)", want[i].t, want[i].anim, p[0], p[1], p[2],
              p[3], p[4], p[5]);
    }
    CHECK(s->instances[0].object_to_world[3] == 10.0, "a morphed node keeps its own transform");
    rt_scene_release(s);
    write_morph(MORPH_BAD_WEIGHTS, path, sizeof path);
    CHECK(rt_scene_load(path, &s) == RT_ERR_INPUT && strstr(rt_last_error(), path) == rt_last_error(),
          "three weights for two targets: %s", rt_last_error());
    rt_scene_release(s);
    s = NULL;
    write_morph(MORPH_BAD_CHANNEL, path, sizeof path);
    REQUIRE(rt_scene_load(path, &s) == RT_OK, "%s: read as stored without --time: %s", path, rt_last_error());
    CHECK(rt_anim_pose(s, 0, 1.0) == RT_ERR_INPUT && !strchr(rt_last_error(), '\n'),
          "five values a key for two cubic-spline weights: %s", rt_last_error());
    printf("%s -> %s\n", morph_names[MORPH_BAD_CHANNEL], rt_last_error());
    rt_scene_release(s);
}

/* A morph target's NORMAL deltas: one triangle with normals (0,0,1), one target whose only
 * attribute is NORMAL with delta (1,0,-1) at every vertex, mesh weight w: the posed normal is
 * (w, 0, 1 - w) renormalised and the positions do not move; a NORMAL delta accessor one vertex
 * short is refused at load, naming the target. */
static void write_morph_normals(int short_delta, char *path, size_t cap)
{
    float buf[27] = {0, 0, 0, 1, 0, 0, 0, 1, 0, /* POSITION */
                     0, 0, 1, 0, 0, 1, 0, 0, 1, /* NORMAL */
                     1, 0, -1, 1, 0, -1, 1, 0, -1};
    char b64[256];
    rt_test_base64((const unsigned char *)buf, sizeof buf, b64);
    snprintf(path, cap, "%s/%s", RT_BINARY_DIR, short_delta ? "morph_normals_short.gltf" : "morph_normals.gltf");
    FILE *f = fopen(path, "w");
    REQUIRE(f, "cannot write %s", path);
    fprintf(f,
            "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
            "\"meshes\":[{\"weights\":[0.25],\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":1},"
            "\"targets\":[{\"NORMAL\":2}]}]}],"
            "\"buffers\":[{\"byteLength\":%zu,\"uri\":\"data:application/octet-stream;base64,%s\"}],"
            "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":36},"
            "{\"buffer\":0,\"byteOffset\":72,\"byteLength\":36}],"
            "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]},"
            "{\"bufferView\":1,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
            "{\"bufferView\":2,\"componentType\":5126,\"count\":%d,\"type\":\"VEC3\"}]}\n",
            sizeof buf, b64, short_delta ? 2 : 3);
    REQUIRE(fclose(f) == 0, "cannot write %s", path);
}

static void check_morph_normals(void)
{
    char path[1024];
    write_morph_normals(0, path, sizeof path);
    rt_scene *s = NULL;
    REQUIRE(rt_scene_load(path, &s) == RT_OK, "%s", rt_last_error());
    REQUIRE(s->num_meshes == 1 && s->meshes[0].deform && s->meshes[0].deform->target_normal_deltas && s->meshes[0].normals,
            "%s: a target with NORMAL deltas", path);
    const float *n = s->meshes[0].normals, *p = s->meshes[0].positions;
    CHECK(n[0] == 0.0f && n[2] == 1.0f, "without posing the stored normals");
    REQUIRE(rt_anim_pose(s, -1, 0.0) == RT_OK, "pose: %s", rt_last_error());
    const double w = 0.25, len = sqrt(w * w + (1 - w) * (1 - w));
    for (int v = 0; v < 3; ++v)
        CHECK(fabs(n[3 * v] - w / len) < 1e-6 && n[3 * v + 1] == 0.0f && fabs(n[3 * v + 2] - (1 - w) / len) < 1e-6,
              "vertex %d: morphed normal (%.9g %.9g %.9g), want (%.9g 0 %.9g)", v, n[3 * v], n[3 * v + 1], n[3 * v + 2],
              w / len, (1 - w) / len);
    CHECK(p[0] == 0.0f && p[3] == 1.0f && p[7] == 1.0f && p[2] == 0.0f, "a NORMAL-only target moves no position");
    rt_scene_release(s);
    s = NULL;
    write_morph_normals(1, path, sizeof path);
    CHECK(rt_scene_load(path, &s) == RT_ERR_INPUT && strstr(rt_last_error(), "target 0 NORMAL"),
          "a NORMAL delta accessor one vertex short: %s", rt_last_error());
    rt_scene_release(s);
}

static void check_bad(void)
{
    for (int v = BAD_JOINT; v < NUM_VARIANTS; ++v) {
        char path[1024];
        write_gltf(v, path, sizeof path);
        rt_scene *b = NULL;
        rt_status st = rt_scene_load(path, &b);
        if (st == RT_OK)
            st = rt_anim_pose(b, 0, 0.5);
        CHECK(st == RT_ERR_INPUT, "%s accepted", path);
        rt_test_bad_file_message(variant_names[v], path, rt_last_error());
        rt_scene_release(b);
    }
}

int main(void)
{
    rt_set_quiet(1);
    check_watertight(GOOD);
    check_watertight(FAR);
    check_morph();
    check_morph_normals();
    check_bad();
    return rt_test_finish("test_skin");
}
