/* prelude.h - the C side and the GLSL side of the kernel common subset.
 *
 * Every file in core/kernels/ is compiled twice: by the C compiler (RT_GLSL undefined) and by the
 * GL driver (the host prepends "#define RT_GLSL 1"). This header is the only place where the two
 * languages are told apart; kernels themselves never test RT_GLSL except to declare buffers.
 * The rules of the subset are in core/kernels/README.md. */
#ifndef RT_KERNELS_PRELUDE_H
#define RT_KERNELS_PRELUDE_H

#ifdef RT_GLSL
/* ------------------------------------------------------------------------------------ GLSL */
#define RT_FN
#define RT_FN_FLAT
#define RT_FN_DISPATCH
#define RT_PRECISE precise
#define RT_STRUCT_BEGIN(name) struct name {
#define RT_STRUCT_END(name) };
#define RT_STATIC_ASSERT(cond, msg)
#define make_vec2 vec2
#define make_vec3 vec3
#define make_vec4 vec4
#define make_uvec4 uvec4
#define RT_INOUT(T) inout T
#define RT_REF(x) (x)
#define RT_DEREF(x) (x)
#define RT_UNUSED(x)
/* kg is a dummy in GLSL: the buffers are globals. */
#define RT_KG int
#define RT_KG_NONE 0
#define rt_as_uint floatBitsToUint
#define rt_as_float uintBitsToFloat
#define rt_float_to_uint(x) uint(x)
#define rt_uint_to_float(x) float(x)
#define rt_int_to_float(x) float(x)
#define rt_float_to_int(x) int(x)
#define rt_double(x) double(x)
#define rt_double_to_float(x) float(x)
/* The float classifications below are bit tests here and float operations in C (the same
 * answer for every input, NaN and both zeros included): in C the bit form moves each value
 * between the vector and the integer registers, which lengthened traversal's chain from a node's
 * load to its decision by about 5 cycles (10 % of issue 10's random rays). */
float rt_absf(float a) { return uintBitsToFloat(floatBitsToUint(a) & 0x7FFFFFFFu); }
bool rt_isfinite(float a) { return (floatBitsToUint(a) & 0x7F800000u) != 0x7F800000u; }
/* zero or denormal */
bool rt_is_tiny(float x) { return (floatBitsToUint(x) & 0x7F800000u) == 0u; }
/* +-0 for zero and denormal x (what a flushing GPU would produce), x otherwise */
float rt_ftz(float x)
{
    uint u = floatBitsToUint(x);
    return (u & 0x7F800000u) == 0u ? uintBitsToFloat(u & 0x80000000u) : x;
}

#else
/* --------------------------------------------------------------------------------------- C */
#include <stdint.h>
#include <string.h>
#include <stdbool.h>

#if defined(__FP_FAST_FMAF) && !defined(RT_ALLOW_FMA)
/* Not an error on its own, but -ffp-contract=off must be set: CMake does it for every target. */
#endif

#define RT_FN static inline
/* The traversal's entry point (rt_trace_query), compiled once per x86-64 level (AVX-512, AVX2,
 * baseline) and picked at load time by the CPU (GCC's target_clones: an ifunc). Every clone runs
 * the same IEEE operations (-ffp-contract=off holds; no approximate instruction is used without
 * -ffast-math), so hits are bit-identical. AVX-512's 32 vector registers keep the walk's ray,
 * interval and constants out of memory: +5-7 % on issue 10's rays. The ISA names, not
 * "arch=...": GCC inlines a baseline function into a clone only when their arch and tuning
 * match. SLP vectorization is off in them: GCC 12 miscompiles (float)(d - (double)(float)d) under
 * AVX-512 (it folds it to 0; CMakeLists.txt says where that bit). RT_NO_TARGET_CLONES builds one
 * copy. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(RT_NO_TARGET_CLONES) && \
    !defined(__SANITIZE_THREAD__) /* TSan's runtime is not up when ifunc resolvers run: a crash at start */
#define RT_FN_DISPATCH static __attribute__((target_clones("avx512f", "avx2", "default"), optimize("no-tree-slp-vectorize")))
#else
#define RT_FN_DISPATCH static inline
#endif
/* inlined into every caller, whatever its target (the walk inside each clone of the query) */
#define RT_FN_FLAT static inline __attribute__((always_inline))
#define RT_PRECISE
#define RT_STRUCT_BEGIN(name) typedef struct name {
#define RT_STRUCT_END(name) } name;
#define RT_STATIC_ASSERT(cond, msg) _Static_assert(cond, msg)
#define RT_INOUT(T) T *
#define RT_REF(x) (&(x))
#define RT_DEREF(x) (*(x))
/* a parameter a configuration leaves unused (GLSL has no void casts) */
#define RT_UNUSED(x) ((void)(x))
#define RT_KG const struct RtKernelData *
#define RT_KG_NONE ((const struct RtKernelData *)0)

typedef unsigned int uint;
typedef struct vec2 { float x, y; } vec2;
typedef struct vec3 { float x, y, z; } vec3;
typedef struct vec4 { float x, y, z, w; } vec4;
typedef struct uvec4 { uint x, y, z, w; } uvec4;

static inline vec2 make_vec2(float x, float y) { vec2 r = {x, y}; return r; }
static inline vec3 make_vec3(float x, float y, float z) { vec3 r = {x, y, z}; return r; }
static inline vec4 make_vec4(float x, float y, float z, float w) { vec4 r = {x, y, z, w}; return r; }
static inline uvec4 make_uvec4(uint x, uint y, uint z, uint w) { uvec4 r = {x, y, z, w}; return r; }

static inline uint rt_as_uint(float f) { uint u; memcpy(&u, &f, 4); return u; }
static inline float rt_as_float(uint u) { float f; memcpy(&f, &u, 4); return f; }
/* Conversions are C casts; GLSL constructors round the same way (toward zero for float->int). */
#define rt_float_to_uint(x) ((uint)(x))
#define rt_uint_to_float(x) ((float)(x))
#define rt_int_to_float(x) ((float)(x))
#define rt_float_to_int(x) ((int)(x))
#define rt_double(x) ((double)(x))
#define rt_double_to_float(x) ((float)(x))
/* GLSL's bit tests, as float operations (same results; see the GLSL side) */
static inline float rt_absf(float a) { return __builtin_fabsf(a); }
static inline bool rt_isfinite(float a) { return __builtin_fabsf(a) <= 0x1.fffffep127f; }
static inline bool rt_is_tiny(float x) { return __builtin_fabsf(x) < 0x1p-126f; }
static inline float rt_ftz(float x) { return rt_is_tiny(x) ? __builtin_copysignf(0.0f, x) : x; }
#endif

/* ------------------------------------------------------------------- shared, written once */
/* min/max/abs are spelled out so NaN and signed-zero behaviour is the same in both languages
 * (GLSL's min() and C's fminf() disagree on NaN). */
RT_FN float rt_minf(float a, float b) { return a < b ? a : b; }
RT_FN float rt_maxf(float a, float b) { return a > b ? a : b; }
RT_FN float rt_clampf(float x, float lo, float hi) { return rt_minf(rt_maxf(x, lo), hi); }
RT_FN uint rt_minu(uint a, uint b) { return a < b ? a : b; }
RT_FN uint rt_maxu(uint a, uint b) { return a > b ? a : b; }
RT_FN int rt_mini(int a, int b) { return a < b ? a : b; }
RT_FN int rt_maxi(int a, int b) { return a > b ? a : b; }
RT_FN bool rt_signbit(float a) { return (rt_as_uint(a) & 0x80000000u) != 0u; }
RT_FN bool rt_isnan(float a) { return (rt_as_uint(a) & 0x7FFFFFFFu) > 0x7F800000u; }
/* copysign through bits: exact in both languages */
RT_FN float rt_copysignf(float mag, float sgn)
{
    return rt_as_float((rt_as_uint(mag) & 0x7FFFFFFFu) | (rt_as_uint(sgn) & 0x80000000u));
}
RT_FN float rt_xorsignf(float x, float sgn)
{
    return rt_as_float(rt_as_uint(x) ^ (rt_as_uint(sgn) & 0x80000000u));
}

#define RT_INF_BITS 0x7F800000u
RT_FN float rt_inf(void) { return rt_as_float(RT_INF_BITS); }

RT_FN vec3 v3_add(vec3 a, vec3 b) { RT_PRECISE vec3 r = make_vec3(a.x + b.x, a.y + b.y, a.z + b.z); return r; }
RT_FN vec3 v3_sub(vec3 a, vec3 b) { RT_PRECISE vec3 r = make_vec3(a.x - b.x, a.y - b.y, a.z - b.z); return r; }
RT_FN vec3 v3_mul(vec3 a, vec3 b) { RT_PRECISE vec3 r = make_vec3(a.x * b.x, a.y * b.y, a.z * b.z); return r; }
RT_FN vec3 v3_scale(vec3 a, float s) { RT_PRECISE vec3 r = make_vec3(a.x * s, a.y * s, a.z * s); return r; }
/* Negation flips the sign bit: NVIDIA's GLSL compiler may turn -x into 0 - x, which makes
 * -(+0) = +0 where C gives -0 (found by kernel-check on an H100). Kernels negate floats with
 * rt_negf wherever the sign of a zero can reach an output. */
RT_FN float rt_negf(float a) { return rt_as_float(rt_as_uint(a) ^ 0x80000000u); }
RT_FN vec3 v3_neg(vec3 a) { return make_vec3(rt_negf(a.x), rt_negf(a.y), rt_negf(a.z)); }
RT_FN vec3 v3_min(vec3 a, vec3 b) { return make_vec3(rt_minf(a.x, b.x), rt_minf(a.y, b.y), rt_minf(a.z, b.z)); }
RT_FN vec3 v3_max(vec3 a, vec3 b) { return make_vec3(rt_maxf(a.x, b.x), rt_maxf(a.y, b.y), rt_maxf(a.z, b.z)); }
RT_FN vec3 v3_abs(vec3 a) { return make_vec3(rt_absf(a.x), rt_absf(a.y), rt_absf(a.z)); }
/* Products are summed left to right with every intermediate rounded: precise stops the GLSL
 * compiler from fusing them into fma, -ffp-contract=off does the same for C.
 * precise qualifies variables only: Mesa rejects it on a function's return type ("return type
 * has qualifiers"), so arithmetic is assigned to a precise local before it is returned. */
RT_FN float v3_dot(vec3 a, vec3 b)
{
    RT_PRECISE float ab = a.x * b.x;
    RT_PRECISE float s = ab + a.y * b.y;
    RT_PRECISE float r = s + a.z * b.z;
    return r;
}
RT_FN vec3 v3_cross(vec3 a, vec3 b)
{
    RT_PRECISE float x = a.y * b.z - a.z * b.y;
    RT_PRECISE float y = a.z * b.x - a.x * b.z;
    RT_PRECISE float z = a.x * b.y - a.y * b.x;
    return make_vec3(x, y, z);
}
RT_FN float v3_get(vec3 v, uint i) { return i == 0u ? v.x : (i == 1u ? v.y : v.z); }
RT_FN float v3_max_comp(vec3 v) { return rt_maxf(v.x, rt_maxf(v.y, v.z)); }
RT_FN vec3 v3_from_array(float a0, float a1, float a2) { return make_vec3(a0, a1, a2); }

#endif
