// indirect.comp - the indirect pass (core/kernels/indirect.h) over the low-resolution grid.
// Entry point only: the low-res pixel in, rt_indirect_chunk's demodulated radiance out. One
// dispatch runs paths [rt_sample_range.x, .y): the host may split a pixel's paths over several
// dispatches (gl_render.c), each continuing the running sum the one before left in the image.
#include "core/kernels/debug_log.h" // first: with RT_DEBUG_LOG it defines the step-log hooks
#include "core/kernels/indirect.h"
#include "core/kernels/loop_guard.h"

layout(local_size_x = 8, local_size_y = 8) in;
uniform uvec2 rt_tile_origin;
uniform uvec2 rt_sample_range;

void main()
{
    uint x = rt_tile_origin.x + gl_GlobalInvocationID.x;
    uint y = rt_tile_origin.y + gl_GlobalInvocationID.y;
    if (x >= b_frame.lo_width || y >= b_frame.lo_height)
        return;
    RT_DEBUG_INVOCATION(1u, x, y);
    uint i = y * b_frame.lo_width + x;
    vec4 acc = rt_sample_range.x == 0u ? vec4(0.0f, 0.0f, 0.0f, 0.0f) : RT_LOWRES(RT_KG_NONE, i);
    RT_LOWRES(RT_KG_NONE, i) = rt_indirect_chunk(RT_KG_NONE, b_frame, x, y, rt_sample_range.x, rt_sample_range.y, acc);
    rt_loop_guard();
}
