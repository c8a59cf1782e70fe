/* texture.h - sampling the RGBA8 atlas (render_layout.h: RtTexture, b_texels).
 *
 * What a sample is, exactly (both backends compute it the same way):
 * - The coordinate is wrapped per axis first (RT_WRAP_REPEAT: fract; RT_WRAP_MIRROR: period 2,
 *   mirrored in [1, 2); RT_WRAP_CLAMP: clamp to [0, 1]); a non-finite coordinate becomes 0.
 * - glTF's uv (0, 0) is the top-left corner of the image and the atlas stores the top row
 *   first, so texel row = v * height with no flip.
 * - Nearest (RT_TEX_NEAREST): texel floor(u * w). Bilinear: texels floor(u * w - 1/2) and the
 *   next, neighbours wrapped by the same mode (repeat wraps around, clamp and mirror clamp to
 *   the edge, which is what mirrored repeat gives at the mirror seam).
 * - Texels are decoded BEFORE filtering (as GL does for sRGB textures): RGB by the exact sRGB
 *   table when RT_TEX_SRGB, else code / 255; alpha is always code / 255.
 * - No mip-mapping: the base level only (primary rays are one sample per pixel centre; the
 *   indirect term is averaged anyway). */
#ifndef RT_KERNELS_TEXTURE_H
#define RT_KERNELS_TEXTURE_H
#include "render_layout.h"
#include "mathx.h"

/* A texture coordinate wrapped into [0, 1] (repeat: [0, 1)). */
RT_FN float rt_tex_wrap(float c, uint mode)
{
    if (!rt_isfinite(c))
        return 0.0f;
    if (mode == RT_WRAP_CLAMP)
        return rt_clampf(c, 0.0f, 1.0f);
    if (mode == RT_WRAP_MIRROR) {
        RT_PRECISE float m = c - 2.0f * rt_floorf(c * 0.5f); /* [0, 2] */
        RT_PRECISE float r = m > 1.0f ? rt_maxf(2.0f - m, 0.0f) : m;
        return r;
    }
    return rt_fractf(c);
}

/* An integer-valued texel coordinate i in [-1, n] wrapped into [0, n - 1]. */
RT_FN uint rt_tex_index(float i, float n, uint mode)
{
    RT_PRECISE float j = i;
    if (mode == RT_WRAP_REPEAT) {
        if (j < 0.0f)
            j = j + n;
        if (j >= n)
            j = j - n;
    }
    j = rt_clampf(j, 0.0f, n - 1.0f);
    return rt_float_to_uint(j);
}

RT_FN vec4 rt_tex_texel(RT_KG kg, RtTexture t, uint ix, uint iy)
{
    uint c = RT_TEXEL(kg, t.offset + iy * t.width + ix);
    float a = rt_unorm8_to_float(c >> 24u);
    if ((t.flags & RT_TEX_SRGB) != 0u)
        return make_vec4(rt_srgb8_to_linear(c), rt_srgb8_to_linear(c >> 8u), rt_srgb8_to_linear(c >> 16u), a);
    return make_vec4(rt_unorm8_to_float(c), rt_unorm8_to_float(c >> 8u), rt_unorm8_to_float(c >> 16u), a);
}

/* The filtered, decoded value of texture 'tex' (an index into b_textures) at uv. */
RT_FN vec4 rt_tex_sample(RT_KG kg, int tex, vec2 uv)
{
    RtTexture t = RT_TEXTURE(kg, tex);
    uint ms = (t.flags >> RT_TEX_WRAP_S_SHIFT) & 3u;
    uint mt = (t.flags >> RT_TEX_WRAP_T_SHIFT) & 3u;
    RT_PRECISE float w = rt_uint_to_float(t.width);
    RT_PRECISE float h = rt_uint_to_float(t.height);
    RT_PRECISE float x = rt_tex_wrap(uv.x, ms) * w;
    RT_PRECISE float y = rt_tex_wrap(uv.y, mt) * h;
    if ((t.flags & RT_TEX_NEAREST) != 0u)
        return rt_tex_texel(kg, t, rt_tex_index(rt_floorf(x), w, ms), rt_tex_index(rt_floorf(y), h, mt));
    RT_PRECISE float xb = x - 0.5f;
    RT_PRECISE float yb = y - 0.5f;
    RT_PRECISE float x0 = rt_floorf(xb);
    RT_PRECISE float y0 = rt_floorf(yb);
    RT_PRECISE float fx = xb - x0;
    RT_PRECISE float fy = yb - y0;
    uint ix0 = rt_tex_index(x0, w, ms);
    uint ix1 = rt_tex_index(x0 + 1.0f, w, ms);
    uint iy0 = rt_tex_index(y0, h, mt);
    uint iy1 = rt_tex_index(y0 + 1.0f, h, mt);
    RT_PRECISE float gx = 1.0f - fx;
    RT_PRECISE float gy = 1.0f - fy;
    vec4 acc = make_vec4(0.0f, 0.0f, 0.0f, 0.0f);
    acc = rt_v4_madd(acc, rt_tex_texel(kg, t, ix0, iy0), gx * gy);
    acc = rt_v4_madd(acc, rt_tex_texel(kg, t, ix1, iy0), fx * gy);
    acc = rt_v4_madd(acc, rt_tex_texel(kg, t, ix0, iy1), gx * fy);
    acc = rt_v4_madd(acc, rt_tex_texel(kg, t, ix1, iy1), fx * fy);
    return acc;
}

#endif
