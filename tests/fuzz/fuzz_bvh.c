/* fuzz_bvh.c - libFuzzer target: build + traverse arbitrary triangle soups.
 *
 * The input is read as little-endian records: a header byte (builder, flatten, instancing), then
 * triangles of 9 float32 (any bits: NaN, Inf, denormals, huge) and rays of 6 float32 taken from
 * the tail. Per input: rt_accel_build (binned or naive, two-level or flat, one or two
 * instances), rt_bvh_validate on every mesh tree, and every ray's rt_trace_closest compared to a
 * brute force over the kept triangles with the same kernel test (rt_intersect_tri). Always: a
 * hit has a finite t no smaller than brute force's, rt_trace_any agrees on hit/miss. Within the
 * kernels' range (in_range below): hit/miss and the closest t equal brute force's (ties may
 * differ in prim only at equal t).
 * The brute force uses the kernel's triangle test, so this checks the BVH and the traversal
 * (box culling, ropes, leaf ranges), not the triangle test itself. */
#include "core/rt_accel.h"
#include "core/rt_bvh.h"
#include "core/kernels/traverse.h"
#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define MAX_TRIS 2000
#define MAX_RAYS 64

static float f32(const uint8_t *p)
{
    float f;
    memcpy(&f, p, 4);
    return f;
}

/* Inside the kernels' documented range (intersect.h: coordinates 0 or of magnitude in
 * [2^-60, 2^60], so no product under- or overflows) box culling is consistent with the triangle
 * test: brute force's closest t is the traversal's. Outside it (random float bits: 2^-103 vertex
 * coordinates whose edge functions underflow to "on the edge", 2^108 directions whose t
 * underflows) the two tests may disagree, and only crashes, NaN/inf hits and any-vs-closest
 * disagreement are failures. */
static bool in_range(float x)
{
    float ax = fabsf(x);
    return ax == 0.0f || (ax >= 0x1.0p-60f && ax <= 0x1.0p60f);
}

static bool tri_in_range(const RtTri *tr)
{
    bool ok = true;
    for (int k = 0; k < 3; ++k)
        ok = ok && in_range(tr->v0[k]) && in_range(tr->v1[k]) && in_range(tr->v2[k]);
    return ok;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1 + 36)
        return 0;
    uint8_t mode = data[0];
    size_t body = size - 1;
    size_t nrays = (mode >> 4) % (MAX_RAYS + 1);
    if (nrays * 24 > body)
        nrays = body / 24 / 2;
    size_t ntris = (body - nrays * 24) / 36;
    if (ntris > MAX_TRIS)
        ntris = MAX_TRIS;
    if (ntris == 0)
        return 0;
    const uint8_t *tp = data + 1, *rp = data + size - nrays * 24;

    rt_scene *s = rt_scene_new("fuzz");
    rt_mesh *m = rt_scene_add_mesh(s);
    m->num_vertices = (uint32_t)(3 * ntris);
    m->num_tris = (uint32_t)ntris;
    m->num_submeshes = 1;
    m->positions = malloc(sizeof(float) * 9 * ntris);
    m->indices = malloc(sizeof(uint32_t) * 3 * ntris);
    m->tri_submesh = calloc(ntris, sizeof(uint32_t));
    for (size_t i = 0; i < 9 * ntris; ++i)
        m->positions[i] = f32(tp + 4 * i);
    for (size_t i = 0; i < 3 * ntris; ++i)
        m->indices[i] = (uint32_t)i;
    double id[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    double xf[12] = {0, -2, 0, 3, 1, 0, 0, -1, 0, 0, 0.5, 7}; /* a second, non-identity placement */
    rt_instance *in = rt_scene_add_instance(s);
    in->mesh = 0;
    rt_instance_set_transform(in, id);
    if (mode & 4) {
        in = rt_scene_add_instance(s);
        in->mesh = 0;
        rt_instance_set_transform(in, xf);
    }
    rt_accel_desc d;
    memset(&d, 0, sizeof d);
    d.build.builder = (mode & 1) && ntris <= 300 ? RT_BUILDER_NAIVE : RT_BUILDER_BINNED;
    d.build = rt_build_desc_defaults(d.build);
    d.flatten = (mode & 2) ? RT_FLATTEN_ON : RT_FLATTEN_OFF;
    rt_accel *a = NULL;
    if (rt_accel_build(s, &d, &a) != RT_OK) {
        rt_scene_release(s);
        return 0; /* refused (e.g. non-finite transform): fine, as long as it did not crash */
    }
    for (uint32_t k = 0; k < a->num_meshes; ++k) {
        const rt_accel_mesh *am = &a->meshes[k];
        if (am->node_count && rt_bvh_validate(a->nodes + am->node_offset, am->node_count, am->tri_count, NULL,
                                              NULL, NULL) != 0)
            abort();
    }
    RtKernelData kd = rt_accel_kernel_data(a);
    for (size_t r = 0; r < nrays; ++r) {
        vec3 o = make_vec3(f32(rp + 24 * r), f32(rp + 24 * r + 4), f32(rp + 24 * r + 8));
        vec3 dir = make_vec3(f32(rp + 24 * r + 12), f32(rp + 24 * r + 16), f32(rp + 24 * r + 20));
        RtRay ray = rt_make_ray(o, dir, 0.0f, INFINITY);
        RtTraceStats st = {0, 0, 0, 0};
        RtHit h = rt_trace_closest(&kd, ray, &st);
        bool any = rt_trace_any(&kd, ray, &st);
        if (any != (h.prim != RT_INVALID_ID) || (h.prim != RT_INVALID_ID && !isfinite(h.t)))
            abort(); /* any hit disagrees with closest hit, or a hit at a non-finite t */
        if (!rt_ray_usable(ray) || a->flat)
            continue; /* brute force below mirrors the two-level form only */
        /* brute force with the kernel's own ray set-up and triangle test, over the kept triangles */
        float best = INFINITY, reported = NAN, reported_float = NAN;
        const RtTri *best_tri = NULL;
        for (uint32_t i = 0; i < a->header.num_instances; ++i) {
            const RtInstance *gi = &a->instances[i];
            if (gi->node_count == 0)
                continue;
            RtRayPre pre;
            if (gi->flags & RT_INST_IDENTITY) {
                pre = rt_ray_prepare(o, dir);
            } else {
                vec3 od = rt_w2o(&kd, i, dir, false);
                if (rt_v3_tiny(od))
                    continue;
                pre = rt_ray_prepare(rt_w2o(&kd, i, o, true), od);
            }
            for (uint32_t t = 0; t < a->meshes[gi->mesh].tri_count; ++t) {
                const RtTri *tr = &a->tris[gi->tri_offset + t];
                vec3 tuv;
                if (!rt_intersect_tri(pre, make_vec3(tr->v0[0], tr->v0[1], tr->v0[2]),
                                      make_vec3(tr->v1[0], tr->v1[1], tr->v1[2]),
                                      make_vec3(tr->v2[0], tr->v2[1], tr->v2[2]), 0.0f, INFINITY, &tuv))
                    continue;
                if (tuv.x < best) {
                    best = tuv.x;
                    best_tri = tr;
                }
                if (i == h.inst && tr->prim == h.prim) {
                    reported_float = tuv.x;
                    reported = rt_refine_hit_t(&kd, ray, i, gi->tri_offset + t, tuv.x);
                }
            }
        }
        /* the reported triangle's own float t is no closer than the closest one's, and the reported
         * t is its t as traversal reports it (a grazing hit's refined in double: xform.h) */
        if (h.prim != RT_INVALID_ID && (reported_float < best || h.t != reported))
            abort(); /* closer than any triangle's own t, or a hit where none is: impossible */
        if (best < INFINITY && !tri_in_range(best_tri))
            continue;
        bool ray_in_range = in_range(o.x) && in_range(o.y) && in_range(o.z) && in_range(dir.x) &&
                            in_range(dir.y) && in_range(dir.z);
        if (!ray_in_range)
            continue;
        /* in range: a miss where brute force hits, or a farther hit, means a box was culled
         * against a smaller triangle t inside it (rt_slab's absolute widening covers the
         * triangle test's t error, t ~ 0 on a surface included); float t, as traversal decides */
        if ((best < INFINITY) != (h.prim != RT_INVALID_ID) || (best < INFINITY && reported_float != best)) {
            fprintf(stderr, "fuzz_bvh: ray %zu o %a %a %a d %a %a %a: traversal float t %a (prim %u), brute force t %a\n",
                    r, o.x, o.y, o.z, dir.x, dir.y, dir.z, reported_float, h.prim, best);
            abort();
        }
    }
    rt_accel_release(a);
    rt_scene_release(s);
    return 0;
}
