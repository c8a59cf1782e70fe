/* cpu_stats.c - the G-buffer, indirect and re-trace kernels compiled with RT_AOV_STATS
 * (core/kernels/stats_aov.h), in a translation unit of their own, so cpu_render.c's normal
 * passes count and store nothing. */
#define RT_AOV_STATS 1
#include "cpu_stats.h"
#include "core/kernels/gbuffer.h"
#include "core/kernels/retrace.h"

_Static_assert(RT_AOV_WORDS == 3u && RT_AOV_NODES == 0u && RT_AOV_TRIS == 1u && RT_AOV_RAYS == 2u,
               "rt_cpu_images_traced's record layout");

RtGBufferTexel rt_cpu_gbuffer_stats_pixel(RT_KG kg, RtFrame f, uint x, uint y)
{
    return rt_gbuffer_pixel(kg, f, x, y);
}

vec4 rt_cpu_indirect_stats_pixel(RT_KG kg, RtFrame f, uint x, uint y)
{
    return rt_indirect_pixel(kg, f, x, y);
}

vec4 rt_cpu_retrace_stats_pixel(RT_KG kg, RtFrame f, uint x, uint y)
{
    return rt_retrace_pixel(kg, f, x, y);
}
