/* builtin_scenes.c - scenes that need no file.
 *
 * builtin:cornell: a closed Cornell-style room (x in [-1, 1], y in [0, 2], z in [-1, 3]; red left
 * wall, green right wall, white floor, ceiling, back and front walls) with an emissive panel just
 * below the ceiling, two boxes (one unit-cube mesh, two instances) and one icosphere mesh (80
 * triangles, with normals) instanced four times with different transforms and materials. The
 * walls face inwards and share their corners, so the room is a closed, consistently oriented
 * surface; the camera stands inside, near the front wall, looking at the back wall. */
#include "rt_io.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

const char *const rt_builtin_names[] = {"cornell", NULL};

enum { MAT_WHITE, MAT_RED, MAT_GREEN, MAT_LIGHT, MAT_MIRROR, MAT_BLUE, MAT_GOLD, MAT_COUNT };

static int add_material(rt_scene *s, const char *name, float r, float g, float b, float metallic, float rough,
                        float emit)
{
    rt_material *m = rt_scene_add_material(s);
    if (!m)
        return 0;
    rt_material_default(m);
    m->name = malloc(strlen(name) + 1);
    if (!m->name)
        return 0;
    strcpy(m->name, name);
    m->base_color[0] = r;
    m->base_color[1] = g;
    m->base_color[2] = b;
    m->metallic = metallic;
    m->roughness = rough;
    m->emissive[0] = m->emissive[1] = m->emissive[2] = emit;
    return 1;
}

/* Fills a mesh from arrays (copied). */
static int set_mesh(rt_mesh *m, const char *name, const float *pos, uint32_t nv, const float *nrm,
                    const uint32_t *idx, const uint32_t *sub, uint32_t nt, uint32_t nsub)
{
    m->name = malloc(strlen(name) + 1);
    m->positions = malloc(sizeof(float) * 3 * nv);
    m->indices = malloc(sizeof(uint32_t) * 3 * nt);
    m->tri_submesh = malloc(sizeof(uint32_t) * nt);
    m->normals = nrm ? malloc(sizeof(float) * 3 * nv) : NULL;
    if (!m->name || !m->positions || !m->indices || !m->tri_submesh || (nrm && !m->normals))
        return 0;
    strcpy(m->name, name);
    memcpy(m->positions, pos, sizeof(float) * 3 * nv);
    memcpy(m->indices, idx, sizeof(uint32_t) * 3 * nt);
    memcpy(m->tri_submesh, sub, sizeof(uint32_t) * nt);
    if (nrm)
        memcpy(m->normals, nrm, sizeof(float) * 3 * nv);
    m->num_vertices = nv;
    m->num_tris = nt;
    m->num_submeshes = nsub;
    return 1;
}

/* Room corners: bit 0 -> x, bit 1 -> y, bit 2 -> z. Each wall is a quad (a, b, c, d) wound
 * counter-clockwise as seen from inside the room, split into (a, b, c) and (a, c, d). */
static int build_room(rt_mesh *m)
{
    float pos[12 * 3];
    for (int i = 0; i < 8; ++i) {
        pos[3 * i + 0] = (i & 1) ? 1.0f : -1.0f;
        pos[3 * i + 1] = (i & 2) ? 2.0f : 0.0f;
        pos[3 * i + 2] = (i & 4) ? 3.0f : -1.0f;
    }
    /* the light panel, 0.02 below the ceiling, facing down */
    const float lp[4][3] = {{-0.5f, 1.98f, -0.1f}, {0.5f, 1.98f, -0.1f}, {0.5f, 1.98f, 0.9f}, {-0.5f, 1.98f, 0.9f}};
    memcpy(&pos[24], lp, sizeof lp);
    static const uint32_t quads[7][5] = {
        /* a, b, c, d, submesh */
        {0, 4, 5, 1, 0},   /* floor y = 0, normal +y */
        {2, 3, 7, 6, 0},   /* ceiling y = 2, normal -y */
        {0, 1, 3, 2, 0},   /* back z = -1, normal +z */
        {4, 6, 7, 5, 0},   /* front z = 3, normal -z */
        {0, 2, 6, 4, 1},   /* left x = -1, normal +x (red) */
        {1, 5, 7, 3, 2},   /* right x = 1, normal -x (green) */
        {8, 9, 10, 11, 3}, /* light, normal -y */
    };
    uint32_t idx[14 * 3], sub[14];
    for (int q = 0; q < 7; ++q) {
        const uint32_t *v = quads[q];
        uint32_t t[6] = {v[0], v[1], v[2], v[0], v[2], v[3]};
        memcpy(&idx[6 * q], t, sizeof t);
        sub[2 * q] = sub[2 * q + 1] = v[4];
    }
    return set_mesh(m, "room", pos, 12, NULL, idx, sub, 14, 4);
}

static int build_box(rt_mesh *m)
{
    float pos[8 * 3];
    for (int i = 0; i < 8; ++i) {
        pos[3 * i + 0] = (i & 1) ? 0.5f : -0.5f;
        pos[3 * i + 1] = (i & 2) ? 0.5f : -0.5f;
        pos[3 * i + 2] = (i & 4) ? 0.5f : -0.5f;
    }
    /* the room's quads reversed: counter-clockwise seen from outside */
    static const uint32_t quads[6][4] = {{0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1},
                                         {4, 5, 7, 6}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    uint32_t idx[12 * 3], sub[12] = {0};
    for (int q = 0; q < 6; ++q) {
        const uint32_t *v = quads[q];
        uint32_t t[6] = {v[0], v[1], v[2], v[0], v[2], v[3]};
        memcpy(&idx[6 * q], t, sizeof t);
    }
    return set_mesh(m, "box", pos, 8, NULL, idx, sub, 12, 1);
}

/* Vertex index of the unit-sphere midpoint of a and b, appended if new. */
static uint32_t midpoint(float *pos, uint32_t *nv, uint32_t a, uint32_t b)
{
    float p[3];
    for (int k = 0; k < 3; ++k)
        p[k] = 0.5f * (pos[3 * a + k] + pos[3 * b + k]);
    float l = sqrtf(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    for (int k = 0; k < 3; ++k)
        p[k] /= l;
    for (uint32_t i = 0; i < *nv; ++i)
        if (pos[3 * i] == p[0] && pos[3 * i + 1] == p[1] && pos[3 * i + 2] == p[2])
            return i;
    memcpy(&pos[3 * *nv], p, sizeof p);
    return (*nv)++;
}

/* An icosahedron subdivided once and projected onto the unit sphere: 42 vertices, 80 triangles,
 * normals = positions. */
static int build_icosphere(rt_mesh *m)
{
    const float t = 1.6180339887f;
    const float base[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                               {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    static const uint32_t faces[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                          {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                          {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                          {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    float pos[42 * 3];
    uint32_t nv = 12;
    for (int i = 0; i < 12; ++i) {
        float l = sqrtf(base[i][0] * base[i][0] + base[i][1] * base[i][1] + base[i][2] * base[i][2]);
        for (int k = 0; k < 3; ++k)
            pos[3 * i + k] = base[i][k] / l;
    }
    uint32_t idx[80 * 3], sub[80] = {0};
    for (int f = 0; f < 20; ++f) {
        uint32_t a = faces[f][0], b = faces[f][1], c = faces[f][2];
        uint32_t ab = midpoint(pos, &nv, a, b), bc = midpoint(pos, &nv, b, c), ca = midpoint(pos, &nv, c, a);
        uint32_t tris[12] = {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca};
        memcpy(&idx[12 * f], tris, sizeof tris);
    }
    if (nv != 42)
        return 0;
    return set_mesh(m, "icosphere", pos, 42, pos, idx, sub, 80, 1);
}

/* object_to_world = translate(t) * rotate_y(deg) * scale(s) */
static int place(rt_scene *s, uint32_t mesh, const uint32_t *mats, uint32_t nmats, const float t[3], float deg,
                 const float sc[3])
{
    rt_instance *in = rt_scene_add_instance(s);
    if (!in)
        return 0;
    double a = deg * 3.14159265358979323846 / 180.0, c = cos(a), sn = sin(a);
    double m[12] = {c * sc[0], 0, sn * sc[2], t[0], 0, sc[1], 0, t[1], -sn * sc[0], 0, c * sc[2], t[2]};
    if (!rt_instance_set_transform(in, m))
        return 0;
    in->mesh = mesh;
    in->node = -1;
    in->material_offset = s->num_instance_materials;
    uint32_t *p = realloc(s->instance_materials, sizeof(uint32_t) * (s->num_instance_materials + nmats));
    if (!p)
        return 0;
    s->instance_materials = p;
    memcpy(p + s->num_instance_materials, mats, sizeof(uint32_t) * nmats);
    s->num_instance_materials += nmats;
    return 1;
}

static int build_cornell(rt_scene *s)
{
    int ok = add_material(s, "white", 0.73f, 0.73f, 0.73f, 0.0f, 1.0f, 0.0f) &&
             add_material(s, "red", 0.65f, 0.05f, 0.05f, 0.0f, 1.0f, 0.0f) &&
             add_material(s, "green", 0.12f, 0.45f, 0.15f, 0.0f, 1.0f, 0.0f) &&
             add_material(s, "light", 0.78f, 0.78f, 0.78f, 0.0f, 1.0f, 6.0f) &&
             add_material(s, "mirror", 0.95f, 0.95f, 0.95f, 1.0f, 0.02f, 0.0f) &&
             add_material(s, "blue", 0.2f, 0.3f, 0.8f, 0.0f, 0.6f, 0.0f) &&
             add_material(s, "gold", 1.0f, 0.78f, 0.34f, 1.0f, 0.3f, 0.0f);
    rt_material *def = ok ? rt_scene_add_material(s) : NULL;
    if (!def)
        return 0;
    rt_material_default(def);
    def->name = malloc(8);
    if (!def->name)
        return 0;
    strcpy(def->name, "default");

    rt_mesh *room = rt_scene_add_mesh(s);
    if (!room || !build_room(room))
        return 0;
    rt_mesh *box = rt_scene_add_mesh(s);
    if (!box || !build_box(box))
        return 0;
    rt_mesh *ico = rt_scene_add_mesh(s);
    if (!ico || !build_icosphere(ico))
        return 0;

    const float one[3] = {1, 1, 1}, zero[3] = {0, 0, 0};
    const uint32_t room_mats[4] = {MAT_WHITE, MAT_RED, MAT_GREEN, MAT_LIGHT};
    const uint32_t white = MAT_WHITE, mirror = MAT_MIRROR, blue = MAT_BLUE, gold = MAT_GOLD;
    const float tall_t[3] = {-0.4f, 0.6f, -0.3f}, tall_s[3] = {0.6f, 1.2f, 0.6f};
    const float short_t[3] = {0.4f, 0.3f, 0.3f}, short_s[3] = {0.6f, 0.6f, 0.6f};
    const float s1_t[3] = {0.4f, 0.8f, 0.3f}, s1_s[3] = {0.2f, 0.2f, 0.2f};
    const float s2_t[3] = {-0.5f, 0.25f, 1.2f}, s2_s[3] = {0.25f, 0.25f, 0.25f};
    const float s3_t[3] = {0.55f, 0.2f, 1.6f}, s3_s[3] = {0.2f, 0.2f, 0.2f};
    const float s4_t[3] = {0.0f, 1.3f, 1.0f}, s4_s[3] = {0.15f, 0.25f, 0.15f};
    if (!place(s, 0, room_mats, 4, zero, 0.0f, one) || !place(s, 1, &white, 1, tall_t, 15.0f, tall_s) ||
        !place(s, 1, &white, 1, short_t, -18.0f, short_s) || !place(s, 2, &mirror, 1, s1_t, 0.0f, s1_s) ||
        !place(s, 2, &blue, 1, s2_t, 30.0f, s2_s) || !place(s, 2, &gold, 1, s3_t, 0.0f, s3_s) ||
        !place(s, 2, &white, 1, s4_t, 45.0f, s4_s))
        return 0;

    rt_camera *cam = &s->camera;
    const double p[3] = {0.0, 1.0, 2.9}, f[3] = {0.0, 0.0, -1.0}, u[3] = {0.0, 1.0, 0.0};
    memcpy(cam->position, p, sizeof p);
    memcpy(cam->forward, f, sizeof f);
    memcpy(cam->up, u, sizeof u);
    cam->yfov = 40.0 * 3.14159265358979323846 / 180.0;
    cam->aspect = 0.0;
    cam->znear = 0.01;
    cam->from_file = 0;
    return 1;
}

rt_status rt_builtin_load(const char *name, rt_scene **out)
{
    *out = NULL;
    if (strcmp(name, "cornell") != 0)
        return rt_fail(RT_ERR_INPUT, "builtin:%s: unknown builtin scene (known: builtin:cornell)", name);
    char source[64] = "builtin:";
    strncat(source, name, sizeof source - 9);
    rt_scene *s = rt_scene_new(source);
    if (!s || !build_cornell(s)) {
        rt_scene_release(s);
        return rt_fail(RT_ERR_RUNTIME, "builtin:%s: out of memory", name);
    }
    *out = s;
    return RT_OK;
}
