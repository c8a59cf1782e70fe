// retrace.comp - the re-trace pass of --upsample retrace (core/kernels/retrace.h) over
// width x height, in place on the upsampled image. Entry point only. Like indirect.comp, one
// dispatch runs paths [rt_sample_range.x, .y) of the re-traced pixels, each continuing the
// running sum the one before left in the image; other pixels are not written.
#include "core/kernels/retrace.h"
#include "core/kernels/loop_guard.h"

layout(local_size_x = 8, local_size_y = 8) in;
uniform uvec2 rt_tile_origin;
uniform uvec2 rt_sample_range;

void main()
{
    uint x = rt_tile_origin.x + gl_GlobalInvocationID.x;
    uint y = rt_tile_origin.y + gl_GlobalInvocationID.y;
    if (x >= b_frame.width || y >= b_frame.height || !rt_retrace_needed(RT_KG_NONE, b_frame, x, y))
        return;
    uint i = y * b_frame.width + x;
    vec4 acc = rt_sample_range.x == 0u ? vec4(0.0f, 0.0f, 0.0f, 0.0f) : RT_UPSAMPLED(RT_KG_NONE, i);
    RT_UPSAMPLED(RT_KG_NONE, i) = rt_retrace_chunk(RT_KG_NONE, b_frame, x, y, rt_sample_range.x, rt_sample_range.y, acc);
    rt_loop_guard();
}
