/* embree_oracle.c - the Embree mirror of an rt_scene (see rt_embree.h). */
#ifdef RT_HAVE_EMBREE
#include "rt_embree.h"
#include <embree3/rtcore.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

struct rt_embree {
    RTCDevice device;
    RTCScene top;
    RTCScene *mesh_scenes;
    uint32_t num_meshes;
};

static void rt_embree_error(void *user, enum RTCError code, const char *str)
{
    (void)user;
    rt_fail(RT_ERR_RUNTIME, "embree: error %d: %s", (int)code, str ? str : "");
}

void rt_embree_release(rt_embree *e)
{
    if (!e)
        return;
    if (e->top)
        rtcReleaseScene(e->top);
    for (uint32_t m = 0; m < e->num_meshes; ++m)
        if (e->mesh_scenes[m])
            rtcReleaseScene(e->mesh_scenes[m]);
    free(e->mesh_scenes);
    if (e->device)
        rtcReleaseDevice(e->device);
    free(e);
}

static rt_status embree_check(rt_embree *e, const rt_scene *scene, const char *what)
{
    enum RTCError err = rtcGetDeviceError(e->device);
    if (err == RTC_ERROR_NONE)
        return RT_OK;
    return rt_fail(RT_ERR_RUNTIME, "%s: embree failed to %s (error %d)", scene->source, what, (int)err);
}

rt_status rt_embree_create(const rt_scene *scene, int robust, int threads, rt_embree **out)
{
    *out = NULL;
    rt_embree *e = calloc(1, sizeof *e);
    if (!e)
        return rt_fail(RT_ERR_RUNTIME, "%s: out of memory", scene->source);
    char cfg[64];
    snprintf(cfg, sizeof cfg, "threads=%d", threads > 0 ? threads : 0);
    e->device = rtcNewDevice(cfg);
    if (!e->device) {
        free(e);
        return rt_fail(RT_ERR_RUNTIME, "%s: embree: rtcNewDevice failed", scene->source);
    }
    rtcSetDeviceErrorFunction(e->device, rt_embree_error, NULL);
    enum RTCSceneFlags flags = robust ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE;

    e->mesh_scenes = calloc(scene->num_meshes ? scene->num_meshes : 1, sizeof *e->mesh_scenes);
    if (!e->mesh_scenes) {
        rt_embree_release(e);
        return rt_fail(RT_ERR_RUNTIME, "%s: out of memory", scene->source);
    }
    e->num_meshes = scene->num_meshes;
    for (uint32_t m = 0; m < scene->num_meshes; ++m) {
        const rt_mesh *mesh = &scene->meshes[m];
        if (mesh->num_tris == 0)
            continue;
        RTCScene s = rtcNewScene(e->device);
        rtcSetSceneFlags(s, flags);
        RTCGeometry g = rtcNewGeometry(e->device, RTC_GEOMETRY_TYPE_TRIANGLE);
        /* rtcSetNewGeometryBuffer pads the vertex buffer as Embree's SIMD loads need */
        float *v = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                           3 * sizeof(float), mesh->num_vertices);
        unsigned *idx = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                3 * sizeof(unsigned), mesh->num_tris);
        if (!v || !idx) {
            rtcReleaseGeometry(g);
            rtcReleaseScene(s);
            rt_status st = embree_check(e, scene, "allocate a mesh");
            rt_embree_release(e);
            return st ? st : rt_fail(RT_ERR_RUNTIME, "%s: embree: out of memory", scene->source);
        }
        for (size_t i = 0; i < 3 * (size_t)mesh->num_vertices; ++i)
            v[i] = mesh->positions[i];
        for (size_t i = 0; i < 3 * (size_t)mesh->num_tris; ++i) {
            if (mesh->indices[i] >= mesh->num_vertices) {
                rtcReleaseGeometry(g);
                rtcReleaseScene(s);
                rt_embree_release(e);
                return rt_fail(RT_ERR_INPUT, "%s: mesh %u triangle %zu: vertex index %u out of %u vertices",
                               scene->source, m, i / 3, mesh->indices[i], mesh->num_vertices);
            }
            idx[i] = mesh->indices[i];
        }
        rtcCommitGeometry(g);
        rtcAttachGeometryByID(s, g, 0);
        rtcReleaseGeometry(g);
        rtcCommitScene(s);
        e->mesh_scenes[m] = s;
    }

    e->top = rtcNewScene(e->device);
    rtcSetSceneFlags(e->top, flags);
    for (uint32_t i = 0; i < scene->num_instances; ++i) {
        const rt_instance *in = &scene->instances[i];
        if (in->mesh >= scene->num_meshes || !e->mesh_scenes[in->mesh])
            continue; /* an empty mesh can never be hit */
        RTCGeometry g = rtcNewGeometry(e->device, RTC_GEOMETRY_TYPE_INSTANCE);
        rtcSetGeometryInstancedScene(g, e->mesh_scenes[in->mesh]);
        float xf[12];
        for (int k = 0; k < 12; ++k)
            xf[k] = (float)in->object_to_world[k];
        rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, xf);
        rtcCommitGeometry(g);
        rtcAttachGeometryByID(e->top, g, i); /* instID == our instance id */
        rtcReleaseGeometry(g);
    }
    rtcCommitScene(e->top);
    rt_status st = embree_check(e, scene, "build the scene");
    if (st) {
        rt_embree_release(e);
        return st;
    }
    *out = e;
    return RT_OK;
}

static void fill_ray(struct RTCRay *r, RtRay ray)
{
    r->org_x = ray.org.x;
    r->org_y = ray.org.y;
    r->org_z = ray.org.z;
    r->tnear = ray.tmin;
    r->dir_x = ray.dir.x;
    r->dir_y = ray.dir.y;
    r->dir_z = ray.dir.z;
    r->time = 0.0f;
    r->tfar = ray.tmax;
    r->mask = 0xFFFFFFFFu;
    r->id = 0;
    r->flags = 0;
}

RtHit rt_embree_closest(const rt_embree *e, RtRay ray)
{
    struct RTCRayHit rh;
    fill_ray(&rh.ray, ray);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rtcIntersect1(e->top, &ctx, &rh);
    RtHit h;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
        h.t = INFINITY;
        h.u = h.v = 0.0f;
        h.prim = h.inst = RT_INVALID_ID;
    } else {
        h.t = rh.ray.tfar;
        h.u = rh.hit.u;
        h.v = rh.hit.v;
        h.prim = rh.hit.primID;
        h.inst = rh.hit.instID[0];
    }
    return h;
}

bool rt_embree_any(const rt_embree *e, RtRay ray)
{
    struct RTCRay r;
    fill_ray(&r, ray);
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rtcOccluded1(e->top, &ctx, &r);
    return r.tfar == -INFINITY; /* Embree marks an occluded ray so */
}
#endif
