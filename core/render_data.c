/* render_data.c - the shading buffers of a scene (rt_render_data.h). */
#include "rt_render_data.h"
#include "kernels/light.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

static void *rt_rd_alloc(uint64_t n, size_t size, const char *src, const char *what, rt_status *st)
{
    if (*st != RT_OK)
        return NULL;
    if (n > (uint64_t)SIZE_MAX / size) {
        *st = rt_fail(RT_ERR_INPUT, "%s: %s too large (%llu elements)", src, what, (unsigned long long)n);
        return NULL;
    }
    void *p = calloc(n ? (size_t)n : 1, size);
    if (!p)
        *st = rt_fail(RT_ERR_RUNTIME, "%s: out of memory for %s (%llu elements)", src, what, (unsigned long long)n);
    return p;
}

static uint32_t rt_wrap_mode(int gl)
{
    if (gl == 33071)
        return RT_WRAP_CLAMP;
    if (gl == 33648)
        return RT_WRAP_MIRROR;
    return RT_WRAP_REPEAT;
}

static int rt_mat_textured(const rt_material *m)
{
    return m->base_color_tex >= 0 || m->metal_rough_tex >= 0 || m->emissive_tex >= 0;
}

rt_status rt_render_data_build(const rt_scene *scene, const rt_accel *accel, rt_render_data **out)
{
    *out = NULL;
    const char *src = scene->source ? scene->source : "scene";
    if (accel && accel->header.num_instances != scene->num_instances)
        return rt_fail(RT_ERR_INPUT, "%s: accel has %u instances, scene %u", src, accel->header.num_instances,
                       scene->num_instances);
    rt_status st = RT_OK;
    rt_render_data *rd = calloc(1, sizeof *rd);
    uint8_t *mat_used = rt_rd_alloc(scene->num_materials, 1, src, "material marks", &st);
    uint8_t *mesh_used = rt_rd_alloc(scene->num_meshes, 1, src, "mesh marks", &st);
    uint8_t *mesh_textured = rt_rd_alloc(scene->num_meshes, 1, src, "mesh marks", &st);
    int32_t *tex_map = rt_rd_alloc(scene->num_textures, sizeof(int32_t), src, "texture map", &st);
    if (!rd && st == RT_OK)
        st = rt_fail(RT_ERR_RUNTIME, "%s: out of memory for render data", src);

    /* what the instances use: materials, meshes, and meshes drawn with a textured material */
    for (uint32_t i = 0; i < scene->num_instances && st == RT_OK; ++i) {
        const rt_instance *in = &scene->instances[i];
        if (in->mesh >= scene->num_meshes) {
            st = rt_fail(RT_ERR_INPUT, "%s: instance %u names mesh %u of %u", src, i, in->mesh, scene->num_meshes);
            break;
        }
        const rt_mesh *m = &scene->meshes[in->mesh];
        mesh_used[in->mesh] = 1;
        for (uint32_t s = 0; s < m->num_submeshes; ++s) {
            uint64_t k = (uint64_t)in->material_offset + s;
            if (k >= scene->num_instance_materials || scene->instance_materials[k] >= scene->num_materials) {
                st = rt_fail(RT_ERR_INPUT, "%s: instance %u has no valid material for submesh %u", src, i, s);
                break;
            }
            uint32_t mi = scene->instance_materials[k];
            mat_used[mi] = 1;
            if (rt_mat_textured(&scene->materials[mi]))
                mesh_textured[in->mesh] = 1;
        }
    }

    /* textures referenced by used materials, in first-use order */
    uint64_t texels = 0;
    uint32_t ntex = 0;
    for (uint32_t t = 0; t < scene->num_textures && st == RT_OK; ++t)
        tex_map[t] = -1;
    for (uint32_t mi = 0; mi < scene->num_materials && st == RT_OK; ++mi) {
        if (!mat_used[mi])
            continue;
        const rt_material *m = &scene->materials[mi];
        int32_t refs[3] = {m->base_color_tex, m->metal_rough_tex, m->emissive_tex};
        for (int r = 0; r < 3; ++r) {
            if (refs[r] < 0)
                continue;
            if ((uint32_t)refs[r] >= scene->num_textures) {
                st = rt_fail(RT_ERR_INPUT, "%s: material %u names texture %d of %u", src, mi, refs[r], scene->num_textures);
                break;
            }
            if (tex_map[refs[r]] < 0) {
                const rt_texture *tx = &scene->textures[refs[r]];
                if (tx->width == 0 || tx->height == 0 || !tx->rgba8) {
                    st = rt_fail(RT_ERR_INPUT, "%s: texture %d is empty", src, refs[r]);
                    break;
                }
                tex_map[refs[r]] = (int32_t)ntex++;
                texels += (uint64_t)tx->width * tx->height;
            }
        }
    }
    if (st == RT_OK && texels > 0xFFFFFFFFull)
        st = rt_fail(RT_ERR_INPUT, "%s: the used textures have %llu texels, over 2^32", src, (unsigned long long)texels);

    /* materials and the instance table */
    if (st == RT_OK) {
        rd->num_materials = scene->num_materials;
        rd->materials = rt_rd_alloc(scene->num_materials, sizeof(RtMaterial), src, "materials", &st);
        rd->num_inst_materials = scene->num_instance_materials;
        rd->inst_materials = rt_rd_alloc(scene->num_instance_materials, sizeof(uint32_t), src, "instance materials", &st);
    }
    for (uint32_t mi = 0; mi < scene->num_materials && st == RT_OK; ++mi) {
        const rt_material *m = &scene->materials[mi];
        RtMaterial *g = &rd->materials[mi];
        memcpy(g->base_color, m->base_color, sizeof g->base_color);
        memcpy(g->emissive, m->emissive, sizeof g->emissive);
        g->metallic = m->metallic;
        g->roughness = m->roughness;
        g->base_color_tex = mat_used[mi] && m->base_color_tex >= 0 ? tex_map[m->base_color_tex] : -1;
        g->metal_rough_tex = mat_used[mi] && m->metal_rough_tex >= 0 ? tex_map[m->metal_rough_tex] : -1;
        g->emissive_tex = mat_used[mi] && m->emissive_tex >= 0 ? tex_map[m->emissive_tex] : -1;
    }
    if (st == RT_OK && scene->num_instance_materials)
        memcpy(rd->inst_materials, scene->instance_materials, scene->num_instance_materials * sizeof(uint32_t));

    /* the atlas */
    if (st == RT_OK) {
        rd->num_textures = ntex;
        rd->textures = rt_rd_alloc(ntex, sizeof(RtTexture), src, "textures", &st);
        rd->num_texels = texels;
        rd->texels = rt_rd_alloc(texels, sizeof(uint32_t), src, "texture atlas", &st);
    }
    uint32_t offset = 0;
    for (uint32_t t = 0; t < scene->num_textures && st == RT_OK; ++t) {
        if (tex_map[t] < 0)
            continue;
        const rt_texture *tx = &scene->textures[t];
        RtTexture *g = &rd->textures[tex_map[t]];
        g->offset = offset;
        g->width = tx->width;
        g->height = tx->height;
        g->flags = (tx->srgb ? RT_TEX_SRGB : 0u) | (tx->nearest ? RT_TEX_NEAREST : 0u) |
                   (rt_wrap_mode(tx->wrap_s) << RT_TEX_WRAP_S_SHIFT) | (rt_wrap_mode(tx->wrap_t) << RT_TEX_WRAP_T_SHIFT);
        uint64_t n = (uint64_t)tx->width * tx->height;
        for (uint64_t i = 0; i < n; ++i) {
            const uint8_t *p = tx->rgba8 + 4 * i;
            rd->texels[offset + i] = (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
        }
        offset += (uint32_t)n;
    }

    /* meshes */
    uint64_t nidx = 0, npos = 0, nnrm = 0, nuv = 0;
    for (uint32_t mi = 0; mi < scene->num_meshes && st == RT_OK; ++mi) {
        const rt_mesh *m = &scene->meshes[mi];
        if (!mesh_used[mi])
            continue;
        nidx += (uint64_t)RT_MESH_INDEX_STRIDE * m->num_tris;
        npos += 3ull * m->num_vertices;
        if (m->normals)
            nnrm += 3ull * m->num_vertices;
        if (m->texcoords && mesh_textured[mi])
            nuv += 2ull * m->num_vertices;
    }
    if (st == RT_OK && (nidx > 0xFFFFFFFFull || npos > 0xFFFFFFFFull))
        st = rt_fail(RT_ERR_INPUT, "%s: the meshes are too large for 32-bit buffer offsets", src);
    if (st == RT_OK) {
        rd->num_mesh_attrs = scene->num_meshes;
        rd->mesh_attrs = rt_rd_alloc(scene->num_meshes, sizeof(RtMeshAttr), src, "mesh attributes", &st);
        rd->num_indices = nidx;
        rd->indices = rt_rd_alloc(nidx, sizeof(uint32_t), src, "indices", &st);
        rd->num_positions = npos;
        rd->positions = rt_rd_alloc(npos, sizeof(float), src, "positions", &st);
        rd->num_normals = nnrm;
        rd->normals = rt_rd_alloc(nnrm, sizeof(float), src, "normals", &st);
        rd->num_uvs = nuv;
        rd->uvs = rt_rd_alloc(nuv, sizeof(float), src, "uvs", &st);
    }
    uint64_t oi = 0, op = 0, on = 0, ou = 0;
    for (uint32_t mi = 0; mi < scene->num_meshes && st == RT_OK; ++mi) {
        const rt_mesh *m = &scene->meshes[mi];
        RtMeshAttr *a = &rd->mesh_attrs[mi];
        a->num_vertices = m->num_vertices;
        a->num_prims = m->num_tris;
        if (!mesh_used[mi])
            continue;
        a->index_offset = (uint32_t)oi;
        a->vertex_offset = (uint32_t)(op / 3);
        for (uint32_t t = 0; t < m->num_tris && st == RT_OK; ++t) {
            for (int k = 0; k < 3; ++k) {
                uint32_t v = m->indices[3 * t + k];
                if (v >= m->num_vertices) {
                    st = rt_fail(RT_ERR_INPUT, "%s: mesh %u triangle %u has vertex %u of %u", src, mi, t, v, m->num_vertices);
                    break;
                }
                rd->indices[oi + 4 * t + k] = v;
            }
            rd->indices[oi + 4 * t + 3] = m->tri_submesh ? m->tri_submesh[t] : 0u;
        }
        oi += 4ull * m->num_tris;
        memcpy(rd->positions + op, m->positions, 3ull * m->num_vertices * sizeof(float));
        op += 3ull * m->num_vertices;
        if (m->normals) {
            a->flags |= RT_MESH_HAS_NORMALS;
            a->normal_offset = (uint32_t)(on / 3);
            memcpy(rd->normals + on, m->normals, 3ull * m->num_vertices * sizeof(float));
            on += 3ull * m->num_vertices;
        }
        if (m->texcoords && mesh_textured[mi]) {
            a->flags |= RT_MESH_HAS_UVS;
            a->uv_offset = (uint32_t)(ou / 2);
            memcpy(rd->uvs + ou, m->texcoords, 2ull * m->num_vertices * sizeof(float));
            ou += 2ull * m->num_vertices;
        }
    }

    free(mat_used);
    if (rd)
        rd->mesh_used = mesh_used; /* rt_render_data_deformed_range asks it per frame */
    else
        free(mesh_used);
    free(mesh_textured);
    free(tex_map);
    if (st != RT_OK) {
        rt_render_data_release(rd);
        return st;
    }
    rd->materials_bytes = rd->num_materials * sizeof(RtMaterial);
    rd->inst_materials_bytes = rd->num_inst_materials * sizeof(uint32_t);
    rd->textures_bytes = rd->num_textures * sizeof(RtTexture);
    rd->texels_bytes = (size_t)rd->num_texels * sizeof(uint32_t);
    rd->mesh_attrs_bytes = rd->num_mesh_attrs * sizeof(RtMeshAttr);
    rd->indices_bytes = (size_t)rd->num_indices * sizeof(uint32_t);
    rd->positions_bytes = (size_t)rd->num_positions * sizeof(float);
    rd->normals_bytes = (size_t)rd->num_normals * sizeof(float);
    rd->uvs_bytes = (size_t)rd->num_uvs * sizeof(float);
    rd->total_bytes = rd->materials_bytes + rd->inst_materials_bytes + rd->textures_bytes + rd->texels_bytes +
                      rd->mesh_attrs_bytes + rd->indices_bytes + rd->positions_bytes + rd->normals_bytes + rd->uvs_bytes;
    *out = rd;
    return RT_OK;
}

static void rt_xform_point(const double m[12], const float p[3], double out[3])
{
    for (int r = 0; r < 3; ++r)
        out[r] = m[4 * r] * p[0] + m[4 * r + 1] * p[1] + m[4 * r + 2] * p[2] + m[4 * r + 3];
}

/* The world area of triangle t of mesh m placed by inst (0 for a degenerate or non-finite one,
 * which the BVH leaves out too). */
static double rt_world_area(const rt_mesh *m, const rt_instance *inst, uint32_t t)
{
    double v[3][3];
    for (int k = 0; k < 3; ++k)
        rt_xform_point(inst->object_to_world, m->positions + 3u * m->indices[3u * t + (uint32_t)k], v[k]);
    double a[3], b[3];
    for (int k = 0; k < 3; ++k) {
        a[k] = v[1][k] - v[0][k];
        b[k] = v[2][k] - v[0][k];
    }
    double c0 = a[1] * b[2] - a[2] * b[1], c1 = a[2] * b[0] - a[0] * b[2], c2 = a[0] * b[1] - a[1] * b[0];
    double area = 0.5 * sqrt(c0 * c0 + c1 * c1 + c2 * c2);
    return isfinite(area) ? area : 0.0;
}

rt_status rt_render_data_add_emitters(rt_render_data *rd, const rt_scene *scene)
{
    const char *src = scene->source ? scene->source : "scene";
    free(rd->emitters);
    rd->emitters = NULL;
    rd->num_emitters = 0;
    rd->emitters_bytes = 0;
    rd->light_norm = 0.0f;
    /* two passes: count, then fill (weights in double: the alias table's probabilities) */
    uint64_t n = 0;
    for (int pass = 0; pass < 2; ++pass) {
        double *wt = NULL;
        if (pass == 1) {
            if (n == 0)
                return RT_OK;
            if (n > 0xFFFFFFFFull)
                return rt_fail(RT_ERR_INPUT, "%s: %llu emissive triangles, over 2^32", src, (unsigned long long)n);
            rd->emitters = calloc((size_t)n, sizeof(RtEmitter));
            wt = malloc((size_t)n * sizeof *wt);
            if (!rd->emitters || !wt) {
                free(wt);
                free(rd->emitters);
                rd->emitters = NULL;
                return rt_fail(RT_ERR_RUNTIME, "%s: out of memory for %llu emitters", src, (unsigned long long)n);
            }
        }
        uint64_t k = 0;
        double total = 0.0;
        for (uint32_t i = 0; i < scene->num_instances; ++i) {
            const rt_instance *in = &scene->instances[i];
            const rt_mesh *m = &scene->meshes[in->mesh];
            for (uint32_t t = 0; t < m->num_tris; ++t) {
                uint32_t sub = m->tri_submesh ? m->tri_submesh[t] : 0u;
                const rt_material *mat = &scene->materials[scene->instance_materials[in->material_offset + sub]];
                float w = rt_emitter_weight(make_vec3(mat->emissive[0], mat->emissive[1], mat->emissive[2]));
                if (!(w > 0.0f))
                    continue;
                double a = rt_world_area(m, in, t);
                if (!(a > 0.0))
                    continue;
                if (pass == 1) {
                    rd->emitters[k].inst = i;
                    rd->emitters[k].prim = t;
                    wt[k] = a * (double)w;
                    total += wt[k];
                }
                ++k;
            }
        }
        n = k;
        if (pass == 0)
            continue;
        /* Vose's alias method: scaled weights n w / total, small ones topped up by large ones */
        uint32_t *small = malloc((size_t)n * sizeof *small), *large = malloc((size_t)n * sizeof *large);
        if (!small || !large) {
            free(small);
            free(large);
            free(wt);
            free(rd->emitters);
            rd->emitters = NULL;
            return rt_fail(RT_ERR_RUNTIME, "%s: out of memory for the emitter table", src);
        }
        uint32_t ns = 0, nl = 0;
        for (uint64_t j = 0; j < n; ++j) {
            wt[j] *= (double)n / total;
            if (wt[j] < 1.0)
                small[ns++] = (uint32_t)j;
            else
                large[nl++] = (uint32_t)j;
        }
        while (ns && nl) {
            uint32_t s = small[--ns], l = large[nl - 1];
            rd->emitters[s].prob = (float)wt[s];
            rd->emitters[s].alias = l;
            wt[l] -= 1.0 - wt[s];
            if (wt[l] < 1.0) {
                --nl;
                small[ns++] = l;
            }
        }
        while (nl) { /* what rounding leaves: probability 1 */
            uint32_t l = large[--nl];
            rd->emitters[l].prob = 1.0f;
            rd->emitters[l].alias = l;
        }
        while (ns) {
            uint32_t s = small[--ns];
            rd->emitters[s].prob = 1.0f;
            rd->emitters[s].alias = s;
        }
        free(small);
        free(large);
        free(wt);
        rd->num_emitters = (uint32_t)n;
        rd->light_norm = (float)(1.0 / total);
        rd->emitters_bytes = (size_t)n * sizeof(RtEmitter);
        rd->total_bytes += rd->emitters_bytes;
    }
    return RT_OK;
}

int rt_frame_enable_nee(RtFrame *frame, const rt_render_data *rd)
{
    if (!rd->num_emitters)
        return 0;
    frame->flags |= RT_FRAME_NEE;
    frame->num_emitters = rd->num_emitters;
    frame->light_norm = rd->light_norm;
    return 1;
}

int rt_render_data_deformed_range(const rt_render_data *rd, const rt_scene *scene, uint32_t mi, uint64_t *pos,
                                  uint64_t *npos, uint64_t *nrm, uint64_t *nnrm)
{
    if (mi >= scene->num_meshes || mi >= rd->num_mesh_attrs)
        return 0;
    const rt_mesh *m = &scene->meshes[mi];
    const RtMeshAttr *a = &rd->mesh_attrs[mi];
    if (!m->deform || a->num_vertices != m->num_vertices ||
        3ull * ((uint64_t)a->vertex_offset + m->num_vertices) > rd->num_positions)
        return 0;
    if (!rd->mesh_used[mi]) /* no instance places it: no vertices in rd */
        return 0;
    *pos = 3ull * a->vertex_offset;
    *npos = 3ull * m->num_vertices;
    const int normals = (a->flags & RT_MESH_HAS_NORMALS) && m->normals &&
                        3ull * ((uint64_t)a->normal_offset + m->num_vertices) <= rd->num_normals;
    *nrm = normals ? 3ull * a->normal_offset : 0;
    *nnrm = normals ? 3ull * m->num_vertices : 0;
    return 1;
}

void rt_render_data_update_deformed(rt_render_data *rd, const rt_scene *scene, uint64_t *bytes)
{
    *bytes = 0;
    for (uint32_t mi = 0; mi < scene->num_meshes; ++mi) {
        uint64_t pos, npos, nrm, nnrm;
        if (!rt_render_data_deformed_range(rd, scene, mi, &pos, &npos, &nrm, &nnrm))
            continue;
        const rt_mesh *m = &scene->meshes[mi];
        memcpy(rd->positions + pos, m->positions, npos * sizeof(float));
        if (nnrm)
            memcpy(rd->normals + nrm, m->normals, nnrm * sizeof(float));
        *bytes += (npos + nnrm) * sizeof(float);
    }
}

void rt_render_data_release(rt_render_data *rd)
{
    if (!rd)
        return;
    free(rd->emitters);
    free(rd->materials);
    free(rd->inst_materials);
    free(rd->textures);
    free(rd->texels);
    free(rd->mesh_attrs);
    free(rd->mesh_used);
    free(rd->indices);
    free(rd->positions);
    free(rd->normals);
    free(rd->uvs);
    free(rd);
}

RtRenderData rt_render_data_view(const rt_render_data *rd)
{
    RtRenderData v;
    memset(&v, 0, sizeof v);
    v.materials = rd->materials;
    v.inst_materials = rd->inst_materials;
    v.textures = rd->textures;
    v.texels = rd->texels;
    v.mesh_attrs = rd->mesh_attrs;
    v.indices = rd->indices;
    v.positions = rd->positions;
    v.normals = rd->normals;
    v.uvs = rd->uvs;
    v.emitters = rd->emitters;
    return v;
}
