// compose.comp - the compose pass (core/kernels/compose.h): linear radiance per full-res pixel.
// Entry point only; the colour image is its own buffer (binding 18: no kernel reads it).
#include "core/kernels/compose.h"

layout(local_size_x = 8, local_size_y = 8) in;
layout(std430, binding = 17) readonly buffer RtFrameBuf { RtFrame b_frame; };
layout(std430, binding = 18) writeonly buffer RtColorBuf { vec4 b_color[]; };
uniform uvec2 rt_tile_origin;

void main()
{
    uint x = rt_tile_origin.x + gl_GlobalInvocationID.x;
    uint y = rt_tile_origin.y + gl_GlobalInvocationID.y;
    if (x >= b_frame.width || y >= b_frame.height)
        return;
    b_color[y * b_frame.width + x] = rt_compose_pixel(RT_KG_NONE, b_frame, x, y);
}
