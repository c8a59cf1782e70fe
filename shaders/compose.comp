// compose.comp - the compose pass (core/kernels/compose.h): linear radiance per full-res pixel.
// Entry point only; the colour image is RT_COLOR's region of the pass images (render_layout.h).
#include "core/kernels/compose.h"

layout(local_size_x = 8, local_size_y = 8) in;
layout(std430, binding = 17) readonly buffer RtFrameBuf { RtFrame b_frame; };
uniform uvec2 rt_tile_origin;

void main()
{
    uint x = rt_tile_origin.x + gl_GlobalInvocationID.x;
    uint y = rt_tile_origin.y + gl_GlobalInvocationID.y;
    if (x >= b_frame.width || y >= b_frame.height)
        return;
    RT_COLOR(RT_KG_NONE, y * b_frame.width + x) = rt_compose_pixel(RT_KG_NONE, b_frame, x, y);
}
