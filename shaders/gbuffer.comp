// gbuffer.comp - the G-buffer pass (core/kernels/gbuffer.h): one camera ray per full-resolution
// pixel. Entry point only: the pixel's coordinates in, rt_gbuffer_pixel's texel out.
#include "core/kernels/debug_log.h" // first: with RT_DEBUG_LOG it defines the step-log hooks
#include "core/kernels/gbuffer.h"
#include "core/kernels/loop_guard.h"

layout(local_size_x = 8, local_size_y = 8) in;
uniform uvec2 rt_tile_origin;

void main()
{
    uint x = rt_tile_origin.x + gl_GlobalInvocationID.x;
    uint y = rt_tile_origin.y + gl_GlobalInvocationID.y;
    if (x >= b_frame.width || y >= b_frame.height)
        return;
    RT_DEBUG_INVOCATION(0u, x, y);
    b_gbuf[y * b_frame.width + x] = rt_gbuffer_pixel(RT_KG_NONE, b_frame, x, y);
    rt_loop_guard();
}
