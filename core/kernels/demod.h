/* demod.h - the albedo factor the indirect term is demodulated by (indirect.h divides by it,
 * compose.h multiplies by it; material.h explains why). A header of its own, free of buffer
 * accesses, so that compose.h does not pull the scene and material buffers in: a compute shader
 * may have at most 16 active storage blocks. */
#ifndef RT_KERNELS_DEMOD_H
#define RT_KERNELS_DEMOD_H
#include "prelude.h"

#define RT_DEMOD_MIN 0.001f

/* max(albedo, RT_DEMOD_MIN) per channel */
RT_FN vec3 rt_demod_factor(vec3 albedo)
{
    return v3_max(albedo, make_vec3(RT_DEMOD_MIN, RT_DEMOD_MIN, RT_DEMOD_MIN));
}

#endif
