/* rt_scene.c - ownership, growth helpers, transforms and the default camera of rt_scene. */
#include "rt_scene.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

static char *dup_string(const char *s)
{
    if (!s)
        return NULL;
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d)
        memcpy(d, s, n);
    return d;
}

rt_scene *rt_scene_new(const char *source)
{
    rt_scene *s = calloc(1, sizeof *s);
    if (!s)
        return NULL;
    s->source = dup_string(source ? source : "");
    if (!s->source) {
        free(s);
        return NULL;
    }
    s->camera.node = -1;
    s->env[0] = RT_DEFAULT_ENV_R;
    s->env[1] = RT_DEFAULT_ENV_G;
    s->env[2] = RT_DEFAULT_ENV_B;
    return s;
}

void rt_scene_release(rt_scene *scene)
{
    if (!scene)
        return;
    for (uint32_t i = 0; i < scene->num_meshes; ++i) {
        rt_mesh *m = &scene->meshes[i];
        free(m->name);
        free(m->positions);
        free(m->normals);
        free(m->texcoords);
        free(m->indices);
        free(m->tri_submesh);
        if (m->deform) {
            free(m->deform->base_positions);
            free(m->deform->base_normals);
            free(m->deform->target_deltas);
            free(m->deform->target_normal_deltas);
            free(m->deform->weights);
            free(m->deform->joints);
            free(m->deform->joint_weights);
            free(m->deform);
        }
    }
    free(scene->meshes);
    free(scene->instances);
    free(scene->instance_materials);
    for (uint32_t i = 0; i < scene->num_materials; ++i)
        free(scene->materials[i].name);
    free(scene->materials);
    for (uint32_t i = 0; i < scene->num_textures; ++i)
        free(scene->textures[i].rgba8);
    free(scene->textures);
    for (uint32_t i = 0; i < scene->num_nodes; ++i)
        free(scene->nodes[i].name);
    free(scene->nodes);
    free(scene->cameras);
    for (uint32_t i = 0; i < scene->num_animations; ++i) {
        rt_animation *a = &scene->animations[i];
        for (uint32_t c = 0; c < a->num_channels; ++c) {
            free(a->channels[c].times);
            free(a->channels[c].values);
        }
        free(a->channels);
        free(a->name);
    }
    free(scene->animations);
    for (uint32_t i = 0; i < scene->num_skins; ++i) {
        free(scene->skins[i].joints);
        free(scene->skins[i].inverse_bind);
    }
    free(scene->skins);
    free(scene->source);
    free(scene);
}

/* Arrays carry no capacity field: the capacity is max(4, the next power of two of the count),
 * so growth is amortised O(1) and the public struct needs no extra state. */
static void *grow(void *array, uint32_t *count, size_t elem)
{
    uint32_t n = *count;
    if (n >= UINT32_MAX / 2)
        return NULL;
    if (n == 0 || (n >= 4 && (n & (n - 1)) == 0)) { /* full */
        size_t cap = n ? (size_t)n * 2 : 4;
        void *p = realloc(array, cap * elem);
        if (!p)
            return NULL;
        array = p;
    }
    memset((char *)array + (size_t)n * elem, 0, elem);
    *count = n + 1;
    return array;
}

#define RT_GROW(scene, field, countfield)                                                         \
    do {                                                                                          \
        void *p_ = grow((scene)->field, &(scene)->countfield, sizeof *(scene)->field);             \
        if (!p_)                                                                                  \
            return NULL;                                                                          \
        (scene)->field = p_;                                                                      \
        return &(scene)->field[(scene)->countfield - 1];                                          \
    } while (0)

rt_mesh *rt_scene_add_mesh(rt_scene *scene) { RT_GROW(scene, meshes, num_meshes); }
rt_instance *rt_scene_add_instance(rt_scene *scene) { RT_GROW(scene, instances, num_instances); }
rt_material *rt_scene_add_material(rt_scene *scene) { RT_GROW(scene, materials, num_materials); }
rt_texture *rt_scene_add_texture(rt_scene *scene) { RT_GROW(scene, textures, num_textures); }

void rt_material_default(rt_material *m)
{
    memset(m, 0, sizeof *m);
    m->base_color[0] = m->base_color[1] = m->base_color[2] = 0.8f;
    m->base_color[3] = 1.0f;
    m->metallic = 0.0f;
    m->roughness = 1.0f;
    m->base_color_tex = m->metal_rough_tex = m->emissive_tex = RT_NO_TEXTURE;
}

void rt_mat4_trs(const double t[3], const double q_in[4], const double s[3], double m[16])
{
    double n = sqrt(q_in[0] * q_in[0] + q_in[1] * q_in[1] + q_in[2] * q_in[2] + q_in[3] * q_in[3]);
    double x = 0, y = 0, z = 0, w = 1;
    if (n > 0.0) {
        x = q_in[0] / n;
        y = q_in[1] / n;
        z = q_in[2] / n;
        w = q_in[3] / n;
    }
    memset(m, 0, 16 * sizeof *m);
    m[0] = (1 - 2 * (y * y + z * z)) * s[0];
    m[1] = (2 * (x * y + z * w)) * s[0];
    m[2] = (2 * (x * z - y * w)) * s[0];
    m[4] = (2 * (x * y - z * w)) * s[1];
    m[5] = (1 - 2 * (x * x + z * z)) * s[1];
    m[6] = (2 * (y * z + x * w)) * s[1];
    m[8] = (2 * (x * z + y * w)) * s[2];
    m[9] = (2 * (y * z - x * w)) * s[2];
    m[10] = (1 - 2 * (x * x + y * y)) * s[2];
    m[12] = t[0];
    m[13] = t[1];
    m[14] = t[2];
    m[15] = 1.0;
}

void rt_mat4_mul(const double a[16], const double b[16], double r[16])
{
    for (int c = 0; c < 4; ++c)
        for (int row = 0; row < 4; ++row) {
            double s = 0.0;
            for (int k = 0; k < 4; ++k)
                s += a[k * 4 + row] * b[c * 4 + k];
            r[c * 4 + row] = s;
        }
}

int rt_instance_set_transform(rt_instance *inst, const double m[12])
{
    /* 3x4 row-major: rows (m0 m1 m2 | m3), (m4 m5 m6 | m7), (m8 m9 m10 | m11). */
    double c00 = m[5] * m[10] - m[6] * m[9];
    double c01 = m[6] * m[8] - m[4] * m[10];
    double c02 = m[4] * m[9] - m[5] * m[8];
    double det = m[0] * c00 + m[1] * c01 + m[2] * c02;
    /* Singular relative to the matrix's scale: |det| against the product of the row norms
     * (Hadamard's bound), so a uniformly tiny but well-conditioned transform still passes. */
    double r0 = sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
    double r1 = sqrt(m[4] * m[4] + m[5] * m[5] + m[6] * m[6]);
    double r2 = sqrt(m[8] * m[8] + m[9] * m[9] + m[10] * m[10]);
    double bound = r0 * r1 * r2;
    for (int i = 0; i < 12; ++i)
        if (!isfinite(m[i]))
            return 0;
    if (!(bound > 0.0) || !(fabs(det) > 1e-12 * bound) || !isfinite(det))
        return 0;
    double id = 1.0 / det;
    double inv[9];
    inv[0] = c00 * id;
    inv[1] = (m[2] * m[9] - m[1] * m[10]) * id;
    inv[2] = (m[1] * m[6] - m[2] * m[5]) * id;
    inv[3] = c01 * id;
    inv[4] = (m[0] * m[10] - m[2] * m[8]) * id;
    inv[5] = (m[2] * m[4] - m[0] * m[6]) * id;
    inv[6] = c02 * id;
    inv[7] = (m[1] * m[8] - m[0] * m[9]) * id;
    inv[8] = (m[0] * m[5] - m[1] * m[4]) * id;
    double *w = inst->world_to_object;
    for (int r = 0; r < 3; ++r) {
        w[4 * r + 0] = inv[3 * r + 0];
        w[4 * r + 1] = inv[3 * r + 1];
        w[4 * r + 2] = inv[3 * r + 2];
        /* -inv * t */
        w[4 * r + 3] = -(inv[3 * r + 0] * m[3] + inv[3 * r + 1] * m[7] + inv[3 * r + 2] * m[11]);
    }
    memcpy(inst->object_to_world, m, 12 * sizeof m[0]);
    return 1;
}

static void xform_point(const double m[12], const float p[3], double out[3])
{
    for (int r = 0; r < 3; ++r)
        out[r] = m[4 * r] * p[0] + m[4 * r + 1] * p[1] + m[4 * r + 2] * p[2] + m[4 * r + 3];
}

/* Exact bounds: every vertex referenced by a triangle, transformed; non-finite vertices are left
 * out as the BVH leaves out their triangles. Empty scene: lo = hi = 0. */
void rt_scene_bounds(const rt_scene *scene, double lo[3], double hi[3])
{
    for (int k = 0; k < 3; ++k) {
        lo[k] = INFINITY;
        hi[k] = -INFINITY;
    }
    for (uint32_t i = 0; i < scene->num_instances; ++i) {
        const rt_instance *in = &scene->instances[i];
        const rt_mesh *m = &scene->meshes[in->mesh];
        for (uint64_t t = 0; t < 3ull * m->num_tris; ++t) {
            uint32_t v = m->indices[t];
            if (v >= m->num_vertices)
                continue;
            const float *p = &m->positions[3 * (size_t)v];
            if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2]))
                continue;
            double w[3];
            xform_point(in->object_to_world, p, w);
            for (int k = 0; k < 3; ++k) {
                if (w[k] < lo[k])
                    lo[k] = w[k];
                if (w[k] > hi[k])
                    hi[k] = w[k];
            }
        }
    }
    if (!(lo[0] <= hi[0]))
        for (int k = 0; k < 3; ++k)
            lo[k] = hi[k] = 0.0;
}

/* The default camera, used when the file has none: the framing of rt_scene_fit_camera for
 * yfov = 45 degrees and the default image (RT_SCENE_DEFAULT_ASPECT); aspect 0 and framed = 1, so
 * a frame of another shape refits it (rt_frame_make). */
#define RT_SCENE_DEFAULT_ASPECT (640.0 / 360.0)
void rt_scene_default_camera(rt_scene *scene)
{
    rt_scene_fit_camera(scene, 45.0 * 3.14159265358979323846 / 180.0, RT_SCENE_DEFAULT_ASPECT,
                        &scene->camera);
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* The default framing:
 *   the view direction is fixed: forward = -d, d = normalize(0.35, 0.5, 1) (from +Z, raised
 *   about 25 degrees and turned about 19 degrees, so flat scenes such as a town are not seen
 *   edge-on and boxes show three faces); up = +Y orthogonalised; right = forward x up;
 *   in that basis, with tx = tan(yfov / 2) * aspect and ty = tan(yfov / 2), a corner at
 *   (a, b, z) from the bounds' centre c lies inside the frame for an eye at
 *   c + s_r right + s_u up - D forward iff |a - s_r| <= tx (z + D) and |b - s_u| <= ty (z + D).
 *   Per axis the least D is (P + Q) / 2 with P = max(a / tx - z), Q = max(-a / tx - z), at
 *   s_r = tx (P - Q) / 2 (the extreme corners of both sides then touch the frame's edges); D is
 *   the larger of the two axes' and the other axis stays centred, inside the frame;
 *   znear = max(1e-4 D, 1e-6).
 * Empty or point-like bounds are taken as the cube of half-side 1 around their centre. */
void rt_scene_fit_camera(const rt_scene *scene, double yfov, double aspect, rt_camera *cam)
{
    double lo[3], hi[3], c[3], ext = 0.0;
    rt_scene_bounds(scene, lo, hi);
    for (int k = 0; k < 3; ++k) {
        c[k] = 0.5 * (lo[k] + hi[k]);
        ext = fmax(ext, hi[k] - lo[k]);
    }
    if (!(ext > 0.0))
        for (int k = 0; k < 3; ++k) {
            lo[k] = c[k] - 1.0;
            hi[k] = c[k] + 1.0;
        }
    double d[3] = {0.35, 0.5, 1.0}, f[3], up[3], right[3];
    double dl = sqrt(dot3(d, d));
    for (int k = 0; k < 3; ++k)
        f[k] = -d[k] / dl;
    /* up = +Y minus its component along forward */
    up[0] = -f[1] * f[0];
    up[1] = 1.0 - f[1] * f[1];
    up[2] = -f[1] * f[2];
    double ul = sqrt(dot3(up, up));
    for (int k = 0; k < 3; ++k)
        up[k] /= ul;
    right[0] = f[1] * up[2] - f[2] * up[1];
    right[1] = f[2] * up[0] - f[0] * up[2];
    right[2] = f[0] * up[1] - f[1] * up[0];
    double ty = tan(0.5 * yfov), tx = ty * (aspect > 0.0 ? aspect : RT_SCENE_DEFAULT_ASPECT);
    double pa = -INFINITY, qa = -INFINITY, pb = -INFINITY, qb = -INFINITY;
    for (int i = 0; i < 8; ++i) {
        double x[3] = {(i & 1 ? hi : lo)[0] - c[0], (i & 2 ? hi : lo)[1] - c[1], (i & 4 ? hi : lo)[2] - c[2]};
        double a = dot3(x, right), b = dot3(x, up), z = dot3(x, f);
        pa = fmax(pa, a / tx - z);
        qa = fmax(qa, -a / tx - z);
        pb = fmax(pb, b / ty - z);
        qb = fmax(qb, -b / ty - z);
    }
    double dist = fmax(0.5 * (pa + qa), 0.5 * (pb + qb));
    double sr = 0.5 * tx * (pa - qa), su = 0.5 * ty * (pb - qb);
    for (int k = 0; k < 3; ++k) {
        cam->position[k] = c[k] + sr * right[k] + su * up[k] - dist * f[k];
        cam->forward[k] = f[k];
        cam->up[k] = up[k];
    }
    cam->yfov = yfov;
    cam->aspect = 0.0;
    cam->znear = fmax(1e-4 * dist, 1e-6);
    cam->from_file = 0;
    cam->framed = 1;
    cam->node = -1;
    cam->problem = NULL;
}

int rt_scene_has_emission(const rt_scene *scene)
{
    for (uint32_t i = 0; i < scene->num_instance_materials; ++i) {
        uint32_t m = scene->instance_materials[i];
        if (m < scene->num_materials)
            for (int k = 0; k < 3; ++k)
                if (scene->materials[m].emissive[k] > 0.0f)
                    return 1;
    }
    return 0;
}

uint64_t rt_scene_instanced_tris(const rt_scene *scene)
{
    uint64_t n = 0;
    for (uint32_t i = 0; i < scene->num_instances; ++i)
        n += scene->meshes[scene->instances[i].mesh].num_tris;
    return n;
}
