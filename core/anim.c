/* anim.c - glTF 2.0 rigid animation (see rt_anim.h). Keys are float32 as stored; interpolation
 * runs in double. The node tree math repeats the loader's (column-major T*R*S, parent * local)
 * so a posed node's instance is composed the way the file's stored pose is. */
#include "rt_anim.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *const path_names[] = {"translation", "rotation", "scale", "weights"};

static uint32_t path_width(int path)
{
    return path == 1 ? 4u : 3u;
}

/* The checks of sample_channel, before any value is read; w: values per key (weights: the
 * node's morph target count). */
static rt_status check_channel(const rt_scene *s, uint32_t a, const rt_anim_channel *ch, uint32_t w)
{
    const char *src = s->source ? s->source : "scene";
    if (ch->node < 0 || (uint32_t)ch->node >= s->num_nodes)
        return rt_fail(RT_ERR_INPUT, "%s: animation %u: target node %d out of range (%u nodes)", src, a,
                       ch->node, s->num_nodes);
    if (ch->path < 0 || ch->path > 3)
        return rt_fail(RT_ERR_INPUT, "%s: animation %u: node %d: path %d is not translation, rotation, scale or "
                       "weights", src, a, ch->node, ch->path);
    const char *pn = path_names[ch->path];
    if (ch->interpolation < 0 || ch->interpolation > 2)
        return rt_fail(RT_ERR_INPUT, "%s: animation %u: node %d %s: unknown interpolation", src, a, ch->node, pn);
    const uint32_t ew = ch->path == 3 ? 1u : w; /* components of one output element */
    if (ch->value_width != ew)
        return rt_fail(RT_ERR_INPUT, "%s: animation %u: node %d %s: output accessor has %u components per element, "
                       "needs %s", src, a, ch->node, pn, ch->value_width, ew == 1 ? "SCALAR" : ew == 4 ? "VEC4" : "VEC3");
    uint32_t per_key = ch->interpolation == 2 ? 3 * w : w;
    if (ch->num_keys == 0 || ch->components != per_key || !ch->times || !ch->values)
        return rt_fail(RT_ERR_INPUT, "%s: animation %u: node %d %s: %llu output elements for %u input keys "
                       "(needs %s%u per key)", src, a, ch->node, pn,
                       (unsigned long long)ch->num_keys * ch->components / ew, ch->num_keys,
                       ch->interpolation == 2 ? "CUBICSPLINE: " : "", per_key / ew);
    for (uint32_t k = 0; k < ch->num_keys; ++k) {
        if (!isfinite(ch->times[k]))
            return rt_fail(RT_ERR_INPUT, "%s: animation %u: node %d %s: key time %u is not finite", src, a,
                           ch->node, pn, k);
        if (k > 0 && !(ch->times[k] > ch->times[k - 1]))
            return rt_fail(RT_ERR_INPUT, "%s: animation %u: node %d %s: key times not increasing (key %u: %.9g "
                           "after %.9g)", src, a, ch->node, pn, k, ch->times[k], ch->times[k - 1]);
    }
    for (uint64_t i = 0; i < (uint64_t)ch->num_keys * ch->components; ++i)
        if (!isfinite(ch->values[i]))
            return rt_fail(RT_ERR_INPUT, "%s: animation %u: node %d %s: output value %llu is not finite", src, a,
                           ch->node, pn, (unsigned long long)i);
    return RT_OK;
}

static void normalize4(double q[4])
{
    double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (n > 0.0)
        for (int i = 0; i < 4; ++i)
            q[i] /= n;
    else {
        q[0] = q[1] = q[2] = 0.0;
        q[3] = 1.0;
    }
}

/* Slerp between unit quaternions on the shorter arc. */
static void slerp(const double a[4], const double b_in[4], double u, double out[4])
{
    double b[4] = {b_in[0], b_in[1], b_in[2], b_in[3]};
    double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    if (d < 0.0) {
        d = -d;
        for (int i = 0; i < 4; ++i)
            b[i] = -b[i];
    }
    double ka = 1.0 - u, kb = u;
    /* nearly parallel: sin(theta) ~ 0 would divide by ~0; the lerp is exact to double there */
    if (d < 1.0 - 1e-9) {
        double th = acos(d), st = sin(th);
        ka = sin((1.0 - u) * th) / st;
        kb = sin(u * th) / st;
    }
    for (int i = 0; i < 4; ++i)
        out[i] = ka * a[i] + kb * b[i];
}

/* Channel c of animation a at time t: w values into out (w: path_width, or a weights channel's
 * target count). */
static rt_status sample_channel(const rt_scene *s, uint32_t a, const rt_anim_channel *ch, double t, uint32_t w,
                                double *out)
{
    rt_status st = check_channel(s, a, ch, w);
    if (st != RT_OK)
        return st;
    uint32_t n = ch->num_keys, stride = ch->components;
    /* the value of key k: CUBICSPLINE stores (in-tangent, value, out-tangent) per key */
    uint32_t voff = ch->interpolation == 2 ? w : 0;
    uint32_t k = 0;
    double u = 0.0;
    if (t >= (double)ch->times[n - 1])
        k = n - 1;
    else if (t > (double)ch->times[0]) {
        uint32_t lo = 0, hi = n - 1; /* times[lo] <= t < times[hi] */
        while (hi - lo > 1) {
            uint32_t mid = lo + (hi - lo) / 2;
            if ((double)ch->times[mid] <= t)
                lo = mid;
            else
                hi = mid;
        }
        k = lo;
        u = (t - (double)ch->times[lo]) / ((double)ch->times[hi] - (double)ch->times[lo]);
    }
    const float *v0 = ch->values + (size_t)k * stride;
    for (uint32_t i = 0; i < w; ++i)
        out[i] = v0[voff + i];
    if (u > 0.0 && ch->interpolation != 1) {
        const float *v1 = v0 + stride;
        if (ch->interpolation == 2) {
            double td = (double)ch->times[k + 1] - (double)ch->times[k];
            double u2 = u * u, u3 = u2 * u;
            double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
            for (uint32_t i = 0; i < w; ++i)
                out[i] = h00 * v0[w + i] + h10 * td * v0[2 * w + i] + h01 * v1[w + i] + h11 * td * v1[i];
        } else if (ch->path == 1) {
            double qa[4], qb[4];
            for (int i = 0; i < 4; ++i) {
                qa[i] = v0[i];
                qb[i] = v1[i];
            }
            normalize4(qa);
            normalize4(qb);
            slerp(qa, qb, u, out);
        } else {
            for (uint32_t i = 0; i < w; ++i)
                out[i] = (1.0 - u) * v0[i] + u * v1[i];
        }
    }
    if (ch->path == 1)
        normalize4(out);
    return RT_OK;
}

rt_status rt_anim_sample(const rt_scene *s, uint32_t a, uint32_t c, double t, double out[4])
{
    if (a >= s->num_animations || c >= s->animations[a].num_channels)
        return rt_fail(RT_ERR_INPUT, "%s: animation %u channel %u out of range", s->source ? s->source : "scene", a, c);
    const rt_anim_channel *ch = &s->animations[a].channels[c];
    if (ch->path == 3)
        return rt_fail(RT_ERR_INPUT, "%s: animation %u channel %u: weights (sampled by rt_anim_pose)",
                       s->source ? s->source : "scene", a, c);
    return sample_channel(s, a, ch, t, path_width(ch->path), out);
}

void rt_anim_time_range(const rt_animation *a, double *t0, double *t1)
{
    int any = 0;
    *t0 = *t1 = 0.0;
    for (uint32_t c = 0; c < a->num_channels; ++c) {
        const rt_anim_channel *ch = &a->channels[c];
        if (!ch->num_keys || !ch->times)
            continue;
        double lo = ch->times[0], hi = ch->times[ch->num_keys - 1];
        if (!any || lo < *t0)
            *t0 = lo;
        if (!any || hi > *t1)
            *t1 = hi;
        any = 1;
    }
}

/* World matrices of every node (parents first, by walking each node's ancestor chain) and
 * whether the node or an ancestor is animated. */
static void node_worlds(const rt_scene *s, const unsigned char *animated, double *world, unsigned char *moved,
                        unsigned char *done, uint32_t *chain)
{
    for (uint32_t i = 0; i < s->num_nodes; ++i) {
        uint32_t len = 0;
        /* the loader refused cycles, so the chain ends within num_nodes steps */
        for (int32_t j = (int32_t)i; j >= 0 && !done[j] && len < s->num_nodes; j = s->nodes[j].parent)
            chain[len++] = (uint32_t)j;
        while (len-- > 0) {
            uint32_t j = chain[len];
            const rt_node *nd = &s->nodes[j];
            double local[16];
            if (nd->has_matrix)
                memcpy(local, nd->matrix, sizeof local);
            else
                rt_mat4_trs(nd->translation, nd->rotation, nd->scale, local);
            int32_t p = nd->parent;
            if (p >= 0) {
                rt_mat4_mul(world + 16 * (size_t)p, local, world + 16 * (size_t)j);
                moved[j] = animated[j] | moved[p];
            } else {
                memcpy(world + 16 * (size_t)j, local, sizeof local);
                moved[j] = animated[j];
            }
            done[j] = 1;
        }
    }
}

/* Every deformed mesh at time t: its morph weights (the stored ones, or the animation's weights
 * channel on its node) and its skin's joint matrices world(joint) * inverseBindMatrix (double,
 * then rounded to float rows for pose.h). */
static rt_status pose_meshes(rt_scene *s, const rt_animation *an, uint32_t a, double t, const double *world)
{
    const char *src = s->source ? s->source : "scene";
    uint32_t max_joints = 1, max_targets = 1;
    for (uint32_t k = 0; k < s->num_skins; ++k)
        if (s->skins[k].num_joints > max_joints)
            max_joints = s->skins[k].num_joints;
    for (uint32_t m = 0; m < s->num_meshes; ++m)
        if (s->meshes[m].deform && s->meshes[m].deform->num_targets > max_targets)
            max_targets = s->meshes[m].deform->num_targets;
    float *rows = malloc((size_t)max_joints * 12 * sizeof *rows);
    double *wd = malloc((size_t)max_targets * sizeof *wd);
    float *wf = malloc((size_t)max_targets * sizeof *wf);
    rt_status st = rows && wd && wf ? RT_OK : rt_fail(RT_ERR_RUNTIME, "%s: out of memory posing meshes", src);
    for (uint32_t m = 0; m < s->num_meshes && st == RT_OK; ++m) {
        rt_mesh *mesh = &s->meshes[m];
        const rt_deform *df = mesh->deform;
        if (!df)
            continue;
        for (uint32_t k = 0; k < df->num_targets; ++k)
            wd[k] = df->weights[k];
        for (uint32_t c = 0; c < an->num_channels && st == RT_OK; ++c)
            if (an->channels[c].path == 3 && an->channels[c].node == df->node)
                st = sample_channel(s, a, &an->channels[c], t, df->num_targets, wd);
        for (uint32_t k = 0; k < df->num_targets && st == RT_OK; ++k) {
            wf[k] = (float)wd[k];
            if (!isfinite(wf[k]))
                st = rt_fail(RT_ERR_INPUT, "%s: node %d: morph weight %u is not finite", src, df->node, k);
        }
        const rt_skin *sk = df->skin >= 0 && (uint32_t)df->skin < s->num_skins ? &s->skins[df->skin] : NULL;
        /* the instance origin: the first joint's world translation, exact in double */
        const double *o = sk ? world + 16 * (size_t)sk->joints[0] + 12 : NULL;
        for (uint32_t j = 0; sk && j < sk->num_joints && st == RT_OK; ++j) {
            double jm[16];
            rt_mat4_mul(world + 16 * (size_t)sk->joints[j], sk->inverse_bind + 16 * (size_t)j, jm);
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 4; ++c) {
                    float f = (float)(c == 3 ? jm[12 + r] - o[r] : jm[4 * c + r]);
                    if (!isfinite(f))
                        st = rt_fail(RT_ERR_INPUT, "%s: skin %d joint %u: the joint matrix is not finite at time %.9g",
                                     src, df->skin, j, t);
                    rows[12 * j + 4 * r + c] = f;
                }
        }
        const float origin[3] = {sk ? (float)o[0] : 0.0f, sk ? (float)o[1] : 0.0f, sk ? (float)o[2] : 0.0f};
        for (uint32_t i = 0; sk && i < s->num_instances && st == RT_OK; ++i) {
            if (s->instances[i].mesh != m)
                continue;
            const double place[12] = {1, 0, 0, o[0], 0, 1, 0, o[1], 0, 0, 1, o[2]};
            if (!rt_instance_set_transform(&s->instances[i], place) || !isfinite(origin[0]) || !isfinite(origin[1]) ||
                !isfinite(origin[2]))
                st = rt_fail(RT_ERR_INPUT, "%s: skin %d: its first joint's world translation is not finite at time "
                             "%.9g", src, df->skin, t);
        }
        if (st == RT_OK)
            rt_pose_mesh(mesh, sk ? rows : NULL, origin, wf);
    }
    if (st == RT_OK)
        s->animated = 1;
    free(rows);
    free(wd);
    free(wf);
    return st;
}

rt_status rt_anim_pose(rt_scene *s, int32_t animation, double t)
{
    const char *src = s->source ? s->source : "scene";
    if (animation < -1 || animation >= (int64_t)s->num_animations)
        return rt_fail(RT_ERR_INPUT, "%s: --animation %d: the file has %u animation(s)", src, (int)animation,
                       s->num_animations);
    static const rt_animation none = {0};
    const uint32_t a = animation < 0 ? 0 : (uint32_t)animation;
    const rt_animation *an = animation < 0 ? &none : &s->animations[a];
    int deformed = 0;
    for (uint32_t m = 0; m < s->num_meshes; ++m)
        deformed |= s->meshes[m].deform != NULL;
    if (an->num_channels == 0 && !deformed)
        return RT_OK; /* nothing moves: the stored pose, bit for bit */
    size_t n = s->num_nodes ? s->num_nodes : 1;
    unsigned char *animated = calloc(n, 3);
    double *world = malloc(n * 16 * sizeof *world);
    uint32_t *chain = malloc(n * sizeof *chain);
    if (!animated || !world || !chain) {
        free(animated);
        free(world);
        free(chain);
        return rt_fail(RT_ERR_RUNTIME, "%s: out of memory posing animation %u", src, a);
    }
    unsigned char *moved = animated + n, *done = animated + 2 * n;
    rt_status st = RT_OK;
    for (uint32_t c = 0; c < an->num_channels && st == RT_OK; ++c) {
        if (an->channels[c].path == 3)
            continue; /* sampled per deformed mesh below */
        double v[4];
        st = rt_anim_sample(s, a, c, t, v);
        if (st != RT_OK)
            break;
        rt_node *nd = &s->nodes[an->channels[c].node];
        if (nd->has_matrix) {
            st = rt_fail(RT_ERR_INPUT, "%s: animation %u: node %d has a matrix, which glTF forbids for an animated "
                         "node", src, a, an->channels[c].node);
            break;
        }
        double *dst = an->channels[c].path == 0 ? nd->translation : an->channels[c].path == 1 ? nd->rotation : nd->scale;
        memcpy(dst, v, path_width(an->channels[c].path) * sizeof *v);
        animated[an->channels[c].node] = 1;
        s->animated = 1;
    }
    if (st == RT_OK)
        node_worlds(s, animated, world, moved, done, chain);
    for (uint32_t i = 0; i < s->num_instances && st == RT_OK; ++i) {
        rt_instance *inst = &s->instances[i];
        if (inst->node < 0 || (uint32_t)inst->node >= s->num_nodes || inst->skinned || !moved[inst->node])
            continue;
        /* object_to_world = world(node) * local, both as 3x4 rows with an implied (0 0 0 1) */
        const double *w = world + 16 * (size_t)inst->node, *l = inst->local;
        double m[12];
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) {
                double sum = 0.0;
                for (int k = 0; k < 3; ++k)
                    sum += w[k * 4 + r] * l[4 * k + c];
                m[4 * r + c] = c == 3 ? sum + w[12 + r] : sum;
            }
        if (!rt_instance_set_transform(inst, m))
            st = rt_fail(RT_ERR_INPUT, "%s: animation %u at time %.9g gives node %d a singular transform", src, a, t,
                         inst->node);
    }
    if (st == RT_OK && deformed)
        st = pose_meshes(s, an, a, t, world);
    free(animated);
    free(world);
    free(chain);
    return st;
}
