/* material.h - what a surface is at a hit, and how light scatters off it.
 *
 * Material: glTF metallic-roughness with every texture applied: base colour = factor x
 * base-colour texture (rgb; alpha is ignored: opaque), roughness = factor x texture G,
 * metallic = factor x texture B, emission = factor x emissive texture. The material of a hit is
 * RT_INST_MATERIAL(kg, inst.material_offset + submesh), the submesh read from b_indices.
 *
 * BSDF - "GGX or simpler: GGX". A stochastic mix of two lobes, chosen per scattering event:
 *   with probability metallic: the GGX specular lobe (Trowbridge-Reitz NDF, height-correlated
 *     Smith masking-shadowing, Schlick Fresnel with F0 = base colour), sampled by visible normals
 *     (Heitz 2018), so the estimator weight is F(v.h) G2(v,l) / G1(v) <= 1 (F <= 1 for F0 <= 1);
 *     alpha = r^2 with r = max(roughness, RT_MIN_ROUGHNESS) (0.045: below that alpha^2 ~ 4e-6
 *     and the lobe is a mirror that float NDF evaluation no longer resolves);
 *   otherwise: Lambert, cosine-weighted, weight = base colour exactly.
 * So a metallic 0 material is exactly Lambert and the furnace test is exact; metals get coloured
 * reflections; there is no dielectric specular layer for non-metals (simpler than glTF's model).
 * Both lobes sample around the shading normal. A sampled direction below the GEOMETRIC surface
 * (possible when shading and geometric normals differ) is mirrored about the geometric tangent
 * plane, keeping its weight, so no energy is lost to shading normals; a specular direction below
 * the shading hemisphere (l.z <= 0), or a view below it, ends the path (weight 0).
 * Emission is two-sided, as is every surface (glTF doubleSided is not consulted).
 *
 * Demodulation (demod.h; indirect.h, compose.h): the expected weight of a scattering event at a surface
 * is base colour for both lobes when F ~ F0, so the indirect term is stored divided by
 * rt_demod_factor(albedo) = max(albedo, RT_DEMOD_MIN) per channel, and compose multiplies it back
 * by the same factor computed from the same G-buffer albedo. F ~ F0 fails for metals at grazing
 * views; --upsample retrace divides by the directional albedo instead (demod.h
 * rt_demod_factor_of). */
#ifndef RT_KERNELS_MATERIAL_H
#define RT_KERNELS_MATERIAL_H
#include "render_layout.h"
#include "traverse.h"
#include "mathx.h"
#include "sampling.h"
#include "texture.h"
#include "spawn.h"
#include "demod.h"

#define RT_MIN_ROUGHNESS 0.045f

RT_STRUCT_BEGIN(RtSurface)
    vec3 albedo;     /* base colour, linear */
    float metallic;  /* [0, 1] */
    vec3 emission;   /* linear radiance */
    float roughness; /* [0, 1], as authored (the BSDF clamps to RT_MIN_ROUGHNESS) */
RT_STRUCT_END(RtSurface)

/* A hit, resolved: geometry in world space plus the surface. */
RT_STRUCT_BEGIN(RtShadePoint)
    vec3 pos;   /* from barycentrics in object space, then object->world */
    vec3 err;   /* spawn.h's error bound of pos */
    vec3 ng;    /* unit, facing against the ray */
    vec3 ns;    /* unit, in ng's hemisphere; ng when the mesh has no normals */
    RtSurface surf;
RT_STRUCT_END(RtShadePoint)

RT_STRUCT_BEGIN(RtBsdfSample)
    vec3 dir;    /* world space, unit */
    vec3 weight; /* f cos / pdf; zero: the path ends */
RT_STRUCT_END(RtBsdfSample)

/* What rt_bsdf_sample does, as a density over directions (for next-event estimation, light.h):
 * fcos = the mean sample weight per unit solid angle (f cos theta: weight x pdf summed over
 * every way the sampler reaches the direction), pdf = the sampler's solid-angle density. */
RT_STRUCT_BEGIN(RtBsdfEval)
    vec3 fcos;
    float pdf;
RT_STRUCT_END(RtBsdfEval)

RT_FN RtSurface rt_material_eval(RT_KG kg, uint material, vec2 uv)
{
    RtMaterial m = RT_MATERIAL(kg, material);
    RT_PRECISE vec3 base = make_vec3(m.base_color[0], m.base_color[1], m.base_color[2]);
    RT_PRECISE float metallic = m.metallic;
    RT_PRECISE float roughness = m.roughness;
    RT_PRECISE vec3 emission = make_vec3(m.emissive[0], m.emissive[1], m.emissive[2]);
    if (m.base_color_tex >= 0) {
        vec4 t = rt_tex_sample(kg, m.base_color_tex, uv);
        base = v3_mul(base, make_vec3(t.x, t.y, t.z));
    }
    if (m.metal_rough_tex >= 0) {
        vec4 t = rt_tex_sample(kg, m.metal_rough_tex, uv);
        roughness = roughness * t.y;
        metallic = metallic * t.z;
    }
    if (m.emissive_tex >= 0) {
        vec4 t = rt_tex_sample(kg, m.emissive_tex, uv);
        emission = v3_mul(emission, make_vec3(t.x, t.y, t.z));
    }
    RtSurface s;
    s.albedo = v3_max(base, make_vec3(0.0f, 0.0f, 0.0f));
    s.metallic = rt_clampf(metallic, 0.0f, 1.0f);
    s.emission = v3_max(emission, make_vec3(0.0f, 0.0f, 0.0f));
    s.roughness = rt_clampf(roughness, 0.0f, 1.0f);
    return s;
}

RT_FN vec3 rt_vertex3(RT_KG kg, bool normals, uint offset, uint i)
{
    uint b = 3u * (offset + i);
    if (normals)
        return make_vec3(RT_NORMAL_F(kg, b), RT_NORMAL_F(kg, b + 1u), RT_NORMAL_F(kg, b + 2u));
    return make_vec3(RT_POSITION_F(kg, b), RT_POSITION_F(kg, b + 1u), RT_POSITION_F(kg, b + 2u));
}

RT_FN vec2 rt_vertex_uv(RT_KG kg, uint offset, uint i)
{
    uint b = 2u * (offset + i);
    return make_vec2(RT_UV_F(kg, b), RT_UV_F(kg, b + 1u));
}

/* The hit of 'ray' (not a miss), resolved. */
RT_FN RtShadePoint rt_shade_hit(RT_KG kg, RtRay ray, RtHit hit)
{
    RtInstance inst = RT_INSTANCE(kg, hit.inst);
    RtMeshAttr ma = RT_MESH_ATTR(kg, inst.mesh);
    uint ib = ma.index_offset + RT_MESH_INDEX_STRIDE * hit.prim;
    uint i0 = RT_INDEX(kg, ib);
    uint i1 = RT_INDEX(kg, ib + 1u);
    uint i2 = RT_INDEX(kg, ib + 2u);
    uint submesh = RT_INDEX(kg, ib + 3u);
    RT_PRECISE vec3 v0 = rt_vertex3(kg, false, ma.vertex_offset, i0);
    RT_PRECISE vec3 v1 = rt_vertex3(kg, false, ma.vertex_offset, i1);
    RT_PRECISE vec3 v2 = rt_vertex3(kg, false, ma.vertex_offset, i2);
    RT_PRECISE float w = 1.0f - hit.u - hit.v;
    RT_PRECISE vec3 p_obj = v3_add(v3_add(v3_scale(v0, w), v3_scale(v1, hit.u)), v3_scale(v2, hit.v));

    RtShadePoint sp;
    sp.pos = rt_inst_point_to_world(inst, p_obj);
    sp.err = rt_spawn_error(inst, rt_spawn_obj_magnitude(hit.u, hit.v, v0, v1, v2));
    RT_PRECISE vec3 ng = rt_normalize3(rt_inst_normal_to_world(inst, v3_cross(v3_sub(v1, v0), v3_sub(v2, v0))));
    if (v3_dot(ng, ng) == 0.0f)
        ng = rt_normalize3(ray.dir); /* degenerate triangles are not in the BVH; stay finite anyway */
    if (v3_dot(ng, ray.dir) > 0.0f)
        ng = v3_neg(ng);
    sp.ng = ng;
    RT_PRECISE vec3 ns = ng;
    if ((ma.flags & RT_MESH_HAS_NORMALS) != 0u) {
        RT_PRECISE vec3 n0 = rt_vertex3(kg, true, ma.normal_offset, i0);
        RT_PRECISE vec3 n1 = rt_vertex3(kg, true, ma.normal_offset, i1);
        RT_PRECISE vec3 n2 = rt_vertex3(kg, true, ma.normal_offset, i2);
        RT_PRECISE vec3 n_obj = v3_add(v3_add(v3_scale(n0, w), v3_scale(n1, hit.u)), v3_scale(n2, hit.v));
        ns = rt_normalize3(rt_inst_normal_to_world(inst, n_obj));
        if (v3_dot(ns, ns) == 0.0f)
            ns = ng;
        if (v3_dot(ns, ng) < 0.0f)
            ns = v3_neg(ns);
    }
    sp.ns = ns;
    RT_PRECISE vec2 uv = make_vec2(0.0f, 0.0f);
    if ((ma.flags & RT_MESH_HAS_UVS) != 0u) {
        RT_PRECISE vec2 t0 = rt_vertex_uv(kg, ma.uv_offset, i0);
        RT_PRECISE vec2 t1 = rt_vertex_uv(kg, ma.uv_offset, i1);
        RT_PRECISE vec2 t2 = rt_vertex_uv(kg, ma.uv_offset, i2);
        RT_PRECISE float ux = t0.x * w + t1.x * hit.u + t2.x * hit.v;
        RT_PRECISE float uy = t0.y * w + t1.y * hit.u + t2.y * hit.v;
        uv = make_vec2(ux, uy);
    }
    sp.surf = rt_material_eval(kg, RT_INST_MATERIAL(kg, inst.material_offset + submesh), uv);
    return sp;
}

/* Schlick's Fresnel: F0 + (1 - F0) (1 - c)^5 */
RT_FN vec3 rt_fresnel_schlick(vec3 f0, float c)
{
    RT_PRECISE float m = 1.0f - rt_clampf(c, 0.0f, 1.0f);
    RT_PRECISE float m2 = m * m;
    RT_PRECISE float m5 = m2 * m2 * m;
    RT_PRECISE vec3 f = v3_add(f0, v3_scale(v3_sub(make_vec3(1.0f, 1.0f, 1.0f), f0), m5));
    return f;
}

/* The GGX lobe in the local frame: reflected direction and weight F G2 / G1 (zero: path ends). */
RT_FN RtBsdfSample rt_ggx_sample_local(vec3 f0, float roughness, vec3 v, float u1, float u2)
{
    RtBsdfSample r;
    r.dir = make_vec3(0.0f, 0.0f, 1.0f);
    r.weight = make_vec3(0.0f, 0.0f, 0.0f);
    if (!(v.z > 0.0f))
        return r;
    RT_PRECISE float rr = rt_maxf(roughness, RT_MIN_ROUGHNESS);
    RT_PRECISE float alpha = rr * rr;
    RT_PRECISE vec3 h = rt_sample_ggx_vndf(v, alpha, u1, u2);
    RT_PRECISE vec3 l = rt_reflect_about(v, h);
    r.dir = l;
    if (!(l.z > 0.0f))
        return r;
    RT_PRECISE float lv = rt_ggx_lambda(v, alpha);
    RT_PRECISE float ll = rt_ggx_lambda(l, alpha);
    RT_PRECISE float g2_over_g1 = rt_div(1.0f + lv, 1.0f + lv + ll);
    r.weight = v3_scale(rt_fresnel_schlick(f0, v3_dot(v, h)), g2_over_g1);
    return r;
}

/* The material index of triangle prim of instance inst (as rt_shade_hit picks it). */
RT_FN uint rt_hit_material(RT_KG kg, uint inst_id, uint prim)
{
    RtInstance inst = RT_INSTANCE(kg, inst_id);
    RtMeshAttr ma = RT_MESH_ATTR(kg, inst.mesh);
    uint submesh = RT_INDEX(kg, ma.index_offset + RT_MESH_INDEX_STRIDE * prim + 3u);
    return RT_INST_MATERIAL(kg, inst.material_offset + submesh);
}

/* Both lobes at the local direction l (shading frame) for the local view v, as sampled before
 * the geometric-normal mirror: Lambert with probability 1 - metallic, pdf l.z / pi, weight
 * albedo; GGX with probability metallic, pdf rt_pdf_ggx_vndf_reflect, weight F G2 / G1 (zero
 * for a view or direction below the shading hemisphere, as rt_ggx_sample_local ends the path). */
RT_FN RtBsdfEval rt_bsdf_eval_local(RtSurface s, vec3 v, vec3 l)
{
    RtBsdfEval e;
    e.fcos = make_vec3(0.0f, 0.0f, 0.0f);
    e.pdf = 0.0f;
    if (!(l.z > 0.0f))
        return e;
    RT_PRECISE float pd = (1.0f - s.metallic) * rt_pdf_cosine(l);
    e.fcos = v3_scale(s.albedo, pd);
    e.pdf = pd;
    if (s.metallic > 0.0f && v.z > 0.0f) {
        RT_PRECISE float rr = rt_maxf(s.roughness, RT_MIN_ROUGHNESS);
        RT_PRECISE float alpha = rr * rr;
        RT_PRECISE float pg = s.metallic * rt_pdf_ggx_vndf_reflect(v, l, alpha);
        RT_PRECISE vec3 h = rt_normalize3(v3_add(v, l));
        RT_PRECISE float lv = rt_ggx_lambda(v, alpha);
        RT_PRECISE float ll = rt_ggx_lambda(l, alpha);
        RT_PRECISE float g2_over_g1 = rt_div(1.0f + lv, 1.0f + lv + ll);
        RT_PRECISE vec3 w = v3_scale(rt_fresnel_schlick(s.albedo, v3_dot(v, h)), g2_over_g1);
        e.fcos = v3_add(e.fcos, v3_scale(w, pg));
        e.pdf = e.pdf + pg;
    }
    return e;
}

/* rt_bsdf_sample's density at the world direction d (unit): the direction itself and its
 * mirror about the geometric tangent plane (a sample below ng is mirrored up, keeping its
 * weight), both seen in the shading frame. Zero at or below the geometric surface. */
RT_FN RtBsdfEval rt_bsdf_eval(RtSurface s, vec3 ns, vec3 ng, vec3 wo, vec3 d)
{
    RtBsdfEval e;
    e.fcos = make_vec3(0.0f, 0.0f, 0.0f);
    e.pdf = 0.0f;
    RT_PRECISE float dn = v3_dot(d, ng);
    if (!(dn > 0.0f))
        return e;
    RtOnb onb = rt_onb_from_normal(ns);
    RT_PRECISE vec3 v = rt_onb_to_local(onb, wo);
    RT_PRECISE vec3 m = v3_sub(d, v3_scale(ng, 2.0f * dn));
    RtBsdfEval a = rt_bsdf_eval_local(s, v, rt_onb_to_local(onb, d));
    RtBsdfEval b = rt_bsdf_eval_local(s, v, rt_onb_to_local(onb, m));
    e.fcos = v3_add(a.fcos, b.fcos);
    e.pdf = a.pdf + b.pdf;
    return e;
}

/* Sample the BSDF of s at a point with shading normal ns and geometric normal ng (both unit,
 * same hemisphere), towards the viewer wo (unit, pointing away from the surface). u_lobe picks
 * the lobe, u1 u2 the direction. */
RT_FN RtBsdfSample rt_bsdf_sample(RtSurface s, vec3 ns, vec3 ng, vec3 wo, float u_lobe, float u1, float u2)
{
    RtOnb onb = rt_onb_from_normal(ns);
    RtBsdfSample r;
    if (u_lobe < s.metallic) {
        r = rt_ggx_sample_local(s.albedo, s.roughness, rt_onb_to_local(onb, wo), u1, u2);
    } else {
        r.dir = rt_sample_cosine(u1, u2);
        r.weight = s.albedo;
    }
    RT_PRECISE vec3 d = rt_normalize3(rt_onb_to_world(onb, r.dir));
    RT_PRECISE float dn = v3_dot(d, ng);
    if (dn < 0.0f)
        d = v3_sub(d, v3_scale(ng, 2.0f * dn));
    if (!(v3_dot(d, ng) > 0.0f))
        r.weight = make_vec3(0.0f, 0.0f, 0.0f);
    r.dir = d;
    return r;
}

#endif
