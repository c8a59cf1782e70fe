// indirect.comp - the two path-tracing passes, entry point only. rt_retrace = 0: the indirect
// pass (core/kernels/indirect.h) over the low-resolution grid, rt_indirect_chunk's demodulated
// radiance out. rt_retrace = 1: the re-trace pass of --upsample retrace (core/kernels/retrace.h)
// over width x height, in place on the upsampled image, writing only the pixels
// rt_retrace_needed picks. One program for both, so the driver compiles the path tracer once
// (a second program cost llvmpipe about 4 s a process). One dispatch runs paths
// [rt_sample_range.x, .y): the host may split a pixel's paths over several dispatches
// (gl_render.c), each continuing the running sum the one before left in the image.
#include "core/kernels/debug_log.h" // first: with RT_DEBUG_LOG it defines the step-log hooks
#include "core/kernels/retrace.h"
#include "core/kernels/loop_guard.h"

layout(local_size_x = 8, local_size_y = 8) in;
uniform uvec2 rt_tile_origin;
uniform uvec2 rt_sample_range;
uniform uint rt_retrace;

void main()
{
    uint x = rt_tile_origin.x + gl_GlobalInvocationID.x;
    uint y = rt_tile_origin.y + gl_GlobalInvocationID.y;
    bool re = rt_retrace != 0u;
    RtFrame f = re ? rt_retrace_frame(b_frame) : b_frame;
    if (x >= f.lo_width || y >= f.lo_height)
        return;
    if (re && !rt_retrace_needed(RT_KG_NONE, b_frame, x, y))
        return;
    if (!re)
        RT_DEBUG_INVOCATION(1u, x, y);
    uint i = y * f.lo_width + x;
    vec4 acc = vec4(0.0f, 0.0f, 0.0f, 0.0f);
    if (rt_sample_range.x != 0u)
        acc = re ? RT_UPSAMPLED(RT_KG_NONE, i) : RT_LOWRES(RT_KG_NONE, i);
    vec4 v = rt_indirect_chunk(RT_KG_NONE, f, x, y, rt_sample_range.x, rt_sample_range.y, acc);
    if (re)
        RT_UPSAMPLED(RT_KG_NONE, i) = v;
    else
        RT_LOWRES(RT_KG_NONE, i) = v;
    rt_loop_guard();
}
