// indirect.comp - the indirect pass (core/kernels/indirect.h) over the low-resolution grid.
// Entry point only: the low-res pixel in, rt_indirect_pixel's demodulated radiance out.
#include "core/kernels/indirect.h"

layout(local_size_x = 8, local_size_y = 8) in;
uniform uvec2 rt_tile_origin;

void main()
{
    uint x = rt_tile_origin.x + gl_GlobalInvocationID.x;
    uint y = rt_tile_origin.y + gl_GlobalInvocationID.y;
    if (x >= b_frame.lo_width || y >= b_frame.lo_height)
        return;
    RT_LOWRES(RT_KG_NONE, y * b_frame.lo_width + x) = rt_indirect_pixel(RT_KG_NONE, b_frame, x, y);
}
