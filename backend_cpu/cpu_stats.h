/* cpu_stats.h - cpu_stats.c's passes: rt_gbuffer_pixel, rt_indirect_pixel and rt_retrace_pixel
 * that also add their traversal statistics to kg->render->aov (core/kernels/stats_aov.h). */
#ifndef RT_CPU_STATS_H
#define RT_CPU_STATS_H
#include "core/kernels/render_layout.h"

RtGBufferTexel rt_cpu_gbuffer_stats_pixel(RT_KG kg, RtFrame f, uint x, uint y);
vec4 rt_cpu_indirect_stats_pixel(RT_KG kg, RtFrame f, uint x, uint y);
vec4 rt_cpu_retrace_stats_pixel(RT_KG kg, RtFrame f, uint x, uint y);

#endif
