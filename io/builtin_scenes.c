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

const char *const rt_builtin_names[] = {"cornell", "town[:N]", NULL};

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

/* An axis-aligned box [lo, hi] as 8 vertices (bit 0 of the index -> x, bit 1 -> y, bit 2 -> z)
 * from vertex `first` and 12 triangles: the room's quads reversed, counter-clockwise seen from
 * outside. */
static void box_tris(const float lo[3], const float hi[3], uint32_t first, float *pos, uint32_t *idx)
{
    static const uint32_t quads[6][4] = {{0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1},
                                         {4, 5, 7, 6}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (int i = 0; i < 8; ++i)
        for (int k = 0; k < 3; ++k)
            pos[3 * i + k] = (i >> k & 1) ? hi[k] : lo[k];
    for (int q = 0; q < 6; ++q) {
        const uint32_t *v = quads[q];
        uint32_t t[6] = {first + v[0], first + v[1], first + v[2], first + v[0], first + v[2], first + v[3]};
        memcpy(&idx[6 * q], t, sizeof t);
    }
}

static int build_box(rt_mesh *m)
{
    static const float lo[3] = {-0.5f, -0.5f, -0.5f}, hi[3] = {0.5f, 0.5f, 0.5f};
    float pos[8 * 3];
    uint32_t idx[12 * 3], sub[12] = {0};
    box_tris(lo, hi, 0, pos, idx);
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

/* An instance of mesh at object_to_world m (3x4 rows), placed by node (-1: none) with its
 * materials at instance_materials[mat_offset ...]; local (object -> node) is the identity. */
static int add_instance(rt_scene *s, uint32_t mesh, int32_t node, const double m[12], uint32_t mat_offset)
{
    rt_instance *in = rt_scene_add_instance(s);
    if (!in || !rt_instance_set_transform(in, m))
        return 0;
    in->mesh = mesh;
    in->node = node;
    in->material_offset = mat_offset;
    const double id[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    memcpy(in->local, id, sizeof id);
    return 1;
}

/* object_to_world = translate(t) * rotate_y(deg) * scale(s), with materials mats of its own */
static int place(rt_scene *s, uint32_t mesh, const uint32_t *mats, uint32_t nmats, const float t[3], float deg,
                 const float sc[3])
{
    double a = deg * 3.14159265358979323846 / 180.0, c = cos(a), sn = sin(a);
    double m[12] = {c * sc[0], 0, sn * sc[2], t[0], 0, sc[1], 0, t[1], -sn * sc[0], 0, c * sc[2], t[2]};
    const uint32_t offset = s->num_instance_materials;
    uint32_t *p = realloc(s->instance_materials, sizeof(uint32_t) * (offset + nmats));
    if (!p)
        return 0;
    s->instance_materials = p;
    memcpy(p + offset, mats, sizeof(uint32_t) * nmats);
    s->num_instance_materials += nmats;
    return add_instance(s, mesh, -1, m, offset);
}

/* The default material (rt_material_default), last, as the loader adds it. */
static int add_default_material(rt_scene *s)
{
    rt_material *def = rt_scene_add_material(s);
    if (!def)
        return 0;
    rt_material_default(def);
    if (!(def->name = malloc(8)))
        return 0;
    strcpy(def->name, "default");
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
    if (!ok || !add_default_material(s))
        return 0;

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

/* builtin:town:N - a benchmark for moving instances (issue 12): N vehicles of three meshes
 * (a car of two boxes with two materials, a van box and an icosphere "pod") driving straight down
 * the streets of a G x G grid of blocks, G = ceil(sqrt(N / 4)), 12 units a block; one box
 * building per block (height 3-12) and one ground quad, under a sky (env 0.75, 0.8, 0.9). Each
 * vehicle is a node with a translation channel of two keys (linear, t = 0 and t = 20 s, 4-12
 * units/s along its lane), so `--frames`, `--time` and the GL upload path treat it as any glTF
 * node animation; buildings and ground are static instances without a node. Everything is a
 * hash of the index, so a given N is the same scene on every machine. */
enum { TOWN_ASPHALT, TOWN_CONCRETE, TOWN_GLASS, TOWN_PAINT0, TOWN_PAINTS = 4, TOWN_MATS = TOWN_PAINT0 + TOWN_PAINTS };
#define TOWN_MAX 1000000u
#define TOWN_BLOCK 12.0
#define TOWN_CLIP 20.0f

static double town_hash(uint32_t i, uint32_t salt)
{
    uint64_t z = ((uint64_t)i << 8 | salt) * 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return (double)((z ^ (z >> 31)) >> 11) * (1.0 / 9007199254740992.0);
}

/* Two boxes, body and cabin, as one mesh of two submeshes (paint, glass); 4 long along +z. */
static int build_car(rt_mesh *m)
{
    static const float lo[2][3] = {{-0.9f, 0.2f, -2.0f}, {-0.75f, 0.9f, -1.0f}};
    static const float hi[2][3] = {{0.9f, 0.9f, 2.0f}, {0.75f, 1.5f, 0.9f}};
    float pos[16 * 3];
    uint32_t idx[24 * 3], sub[24];
    for (uint32_t b = 0; b < 2; ++b) {
        box_tris(lo[b], hi[b], 8u * b, pos + 24 * b, idx + 36 * b);
        for (int t = 0; t < 12; ++t)
            sub[12 * b + t] = b;
    }
    return set_mesh(m, "car", pos, 16, NULL, idx, sub, 24, 2);
}

static int build_ground(rt_mesh *m, float lo, float hi)
{
    const float pos[12] = {lo, 0, lo, hi, 0, lo, hi, 0, hi, lo, 0, hi};
    static const uint32_t idx[6] = {0, 2, 1, 0, 3, 2}, sub[2] = {0, 0};
    return set_mesh(m, "ground", pos, 4, NULL, idx, sub, 2, 1);
}

static int build_town(rt_scene *s, uint32_t n)
{
    static const float paints[TOWN_PAINTS][3] = {{0.7f, 0.08f, 0.06f}, {0.1f, 0.2f, 0.6f}, {0.85f, 0.7f, 0.1f},
                                                 {0.9f, 0.9f, 0.9f}};
    int ok = add_material(s, "asphalt", 0.25f, 0.25f, 0.27f, 0.0f, 1.0f, 0.0f) &&
             add_material(s, "concrete", 0.7f, 0.66f, 0.6f, 0.0f, 0.9f, 0.0f) &&
             add_material(s, "glass", 0.05f, 0.06f, 0.08f, 1.0f, 0.1f, 0.0f);
    for (int p = 0; ok && p < TOWN_PAINTS; ++p)
        ok = add_material(s, "paint", paints[p][0], paints[p][1], paints[p][2], 0.3f, 0.4f, 0.0f);
    if (!ok || !add_default_material(s))
        return 0;
    const uint32_t g = (uint32_t)ceil(sqrt(n / 4.0));
    const double side = g * TOWN_BLOCK;
    rt_mesh *ground = rt_scene_add_mesh(s), *box = ground && build_ground(ground, (float)(-0.5 * TOWN_BLOCK),
                                                                          (float)(side + 0.5 * TOWN_BLOCK))
                                                        ? rt_scene_add_mesh(s) : NULL;
    rt_mesh *car = box && build_box(box) ? rt_scene_add_mesh(s) : NULL, *pod = car && build_car(car)
                                                                                    ? rt_scene_add_mesh(s) : NULL;
    if (!pod || !build_icosphere(pod))
        return 0;
    /* instance materials: one slot per (static kind) and per (vehicle kind, paint) */
    enum { SLOT_GROUND, SLOT_BUILDING, SLOT_VAN = 2, SLOT_POD = SLOT_VAN + TOWN_PAINTS,
           SLOT_CAR = SLOT_POD + TOWN_PAINTS, SLOTS = SLOT_CAR + 2 * TOWN_PAINTS };
    if (!(s->instance_materials = malloc(SLOTS * sizeof(uint32_t))))
        return 0;
    s->num_instance_materials = SLOTS;
    uint32_t *im = s->instance_materials;
    im[SLOT_GROUND] = TOWN_ASPHALT;
    im[SLOT_BUILDING] = TOWN_CONCRETE;
    for (uint32_t p = 0; p < TOWN_PAINTS; ++p) {
        im[SLOT_VAN + p] = im[SLOT_POD + p] = im[SLOT_CAR + 2 * p] = TOWN_PAINT0 + p;
        im[SLOT_CAR + 2 * p + 1] = TOWN_GLASS;
    }
    const double id[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    if (!add_instance(s, 0, -1, id, SLOT_GROUND))
        return 0;
    for (uint32_t b = 0; b < g * g; ++b) {
        double h = 3.0 + 9.0 * town_hash(b, 0), cx = (b % g + 0.5) * TOWN_BLOCK, cz = (b / g + 0.5) * TOWN_BLOCK;
        const double m[12] = {8, 0, 0, cx, 0, h, 0, 0.5 * h, 0, 0, 8, cz};
        if (!add_instance(s, 1, -1, m, SLOT_BUILDING))
            return 0;
    }
    if (!(s->nodes = calloc(n, sizeof *s->nodes)) || !(s->animations = calloc(1, sizeof *s->animations)))
        return 0;
    s->num_nodes = n;
    s->num_animations = 1;
    rt_animation *an = s->animations;
    if (!(an->name = malloc(6)) || !(an->channels = calloc(n, sizeof *an->channels)))
        return 0;
    strcpy(an->name, "drive");
    for (uint32_t i = 0; i < n; ++i) {
        /* a street (x- or z-aligned, one of g + 1), a lane (right-hand traffic), a start, a speed */
        int along_x = town_hash(i, 1) < 0.5;
        int dir = town_hash(i, 2) < 0.5 ? 1 : -1;
        double street = floor(town_hash(i, 3) * (g + 1)) * TOWN_BLOCK, lane = street - 1.2 * dir;
        double start = town_hash(i, 4) * side, speed = 4.0 + 8.0 * town_hash(i, 5), k = town_hash(i, 6);
        uint32_t kind = k < 0.6 ? 2u : k < 0.85 ? 1u : 3u, paint = (uint32_t)(town_hash(i, 7) * TOWN_PAINTS);
        /* the mesh's +z turned to the direction of travel: a rotation about y */
        double yaw = along_x ? (dir > 0 ? 0.5 : -0.5) * 3.14159265358979323846 : (dir > 0 ? 0.0 : 3.14159265358979323846);
        float p0[3] = {(float)(along_x ? start : lane), kind == 1 ? 1.0f : kind == 3 ? 0.6f : 0.0f,
                       (float)(along_x ? lane : start)};
        float p1[3] = {p0[0], p0[1], p0[2]};
        p1[along_x ? 0 : 2] += (float)(dir * speed * TOWN_CLIP);
        rt_node *nd = &s->nodes[i];
        nd->parent = -1;
        nd->mesh = (int32_t)kind;
        nd->skin = nd->camera = -1;
        for (int c = 0; c < 3; ++c) {
            nd->translation[c] = p0[c];
            nd->scale[c] = kind == 1 ? (c == 0 ? 2.0 : c == 1 ? 2.0 : 5.0) : kind == 3 ? 0.6 : 1.0;
        }
        nd->rotation[1] = sin(0.5 * yaw);
        nd->rotation[3] = cos(0.5 * yaw);
        rt_anim_channel *ch = &an->channels[i];
        ch->node = (int32_t)i;
        ch->path = 0;
        ch->interpolation = 0;
        ch->value_width = ch->components = 3;
        ch->num_keys = 2;
        if (!(ch->times = malloc(2 * sizeof(float))) || !(ch->values = malloc(6 * sizeof(float))))
            return 0;
        an->num_channels = i + 1;
        ch->times[0] = 0.0f;
        ch->times[1] = TOWN_CLIP;
        memcpy(ch->values, p0, sizeof p0);
        memcpy(ch->values + 3, p1, sizeof p1);
        /* the instance at the stored pose, composed as rt_anim_pose composes it */
        double w[16];
        rt_mat4_trs(nd->translation, nd->rotation, nd->scale, w);
        const double m[12] = {w[0], w[4], w[8], w[12], w[1], w[5], w[9], w[13], w[2], w[6], w[10], w[14]};
        uint32_t slot = kind == 2 ? SLOT_CAR + 2 * paint : kind == 1 ? SLOT_VAN + paint : SLOT_POD + paint;
        if (!add_instance(s, kind, (int32_t)i, m, slot))
            return 0;
    }
    s->env[0] = 0.75f;
    s->env[1] = 0.8f;
    s->env[2] = 0.9f;
    rt_camera *cam = &s->camera;
    /* from above one corner, looking at the town's centre */
    const double eye[3] = {-0.15 * side, 0.3 * side + 10.0, -0.15 * side}, at[3] = {0.5 * side, 0.0, 0.5 * side};
    double f[3] = {at[0] - eye[0], at[1] - eye[1], at[2] - eye[2]};
    double fl = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (int k = 0; k < 3; ++k)
        f[k] /= fl;
    /* up = normalise(y - (y.f) f) */
    double u[3] = {-f[1] * f[0], 1.0 - f[1] * f[1], -f[1] * f[2]};
    double ul = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    for (int k = 0; k < 3; ++k) {
        cam->position[k] = eye[k];
        cam->forward[k] = f[k];
        cam->up[k] = u[k] / ul;
    }
    cam->yfov = 50.0 * 3.14159265358979323846 / 180.0;
    cam->aspect = 0.0;
    cam->znear = 0.05;
    cam->from_file = 0;
    return 1;
}

rt_status rt_builtin_load(const char *name, rt_scene **out)
{
    *out = NULL;
    uint32_t town = 0;
    if (strncmp(name, "town", 4) == 0 && (name[4] == '\0' || name[4] == ':')) {
        town = 1000;
        if (name[4] == ':') {
            char *end = NULL;
            unsigned long v = name[5] >= '0' && name[5] <= '9' ? strtoul(name + 5, &end, 10) : 0;
            if (!end || *end || v < 1 || v > TOWN_MAX)
                return rt_fail(RT_ERR_INPUT, "builtin:%s: N must be an integer in [1, %u]", name, TOWN_MAX);
            town = (uint32_t)v;
        }
    } else if (strcmp(name, "cornell") != 0) {
        return rt_fail(RT_ERR_INPUT, "builtin:%s: unknown builtin scene (known: builtin:cornell, builtin:town[:N])",
                       name);
    }
    char source[64] = "builtin:";
    strncat(source, name, sizeof source - 9);
    rt_scene *s = rt_scene_new(source);
    if (!s || !(town ? build_town(s, town) : build_cornell(s))) {
        rt_scene_release(s);
        return rt_fail(RT_ERR_RUNTIME, "builtin:%s: out of memory", name);
    }
    *out = s;
    return RT_OK;
}
