/* rng.h - counter-based random numbers: a pure function of (pixel, sample, bounce, dimension,
 * seed), so a pixel's numbers do not depend on thread count, tile size or evaluation order, and
 * the GLSL side computes exactly the same ones (only 32-bit unsigned xor, shift and wrapping
 * multiply).
 *
 * The mixer is Chris Wellons' "lowbias32" (hash-prospector; bias 0.17, an avalanche close to a
 * random permutation). The inputs are absorbed one per round, seed first:
 *   h = mix(seed ^ 0x9E3779B9), h = mix(h ^ pixel), h = mix(h ^ sample_id),
 *   h = mix(h ^ (bounce << 16 | dimension))
 * pixel is the linear index of the pixel in its pass's grid (y * width + x); dimension < 65536.
 * A float is the top 24 bits times 2^-24: exactly representable, in [0, 1), never 1.
 *
 * A frame of a sequence keys the stream through the seed (rt_rng_frame_key, applied once on the
 * host when the frame is made, so both backends read the same RtFrame.seed). */
#ifndef RT_KERNELS_RNG_H
#define RT_KERNELS_RNG_H
#include "prelude.h"

RT_FN uint rt_rng_mix(uint x)
{
    uint h = x;
    h = h ^ (h >> 16u);
    h = h * 0x7FEB352Du;
    h = h ^ (h >> 15u);
    h = h * 0x846CA68Bu;
    h = h ^ (h >> 16u);
    return h;
}

RT_FN uint rt_rng_uint(uint pixel, uint sample_id, uint bounce, uint dim, uint seed)
{
    uint h = rt_rng_mix(seed ^ 0x9E3779B9u);
    h = rt_rng_mix(h ^ pixel);
    h = rt_rng_mix(h ^ sample_id);
    h = rt_rng_mix(h ^ ((bounce << 16u) | (dim & 0xFFFFu)));
    return h;
}

RT_FN float rt_rng_float(uint pixel, uint sample_id, uint bounce, uint dim, uint seed)
{
    RT_PRECISE float r = rt_uint_to_float(rt_rng_uint(pixel, sample_id, bounce, dim, seed) >> 8u) * 5.9604644775390625e-08f;
    return r;
}

/* The seed the kernels read for frame 'frame' of a run seeded 'seed': seed ^ mix(frame). mix is
 * a bijection with mix(0) = 0, so frame 0 is the seed itself (every still image stays what it
 * was) and the frames of one seed get distinct, decorrelated streams. */
RT_FN uint rt_rng_frame_key(uint seed, uint frame)
{
    return seed ^ rt_rng_mix(frame);
}

/* The dimensions one bounce consumes (sampling.h / material.h). */
#define RT_DIM_LOBE 0u
#define RT_DIM_DIR_U 1u
#define RT_DIM_DIR_V 2u

#endif
