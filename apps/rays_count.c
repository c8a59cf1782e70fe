/* rays_count.c - the nodes/ray figure of `rays --stats`: the same traversal as cmd_rays.c's timed
 * pass, compiled with RT_TRAVERSE_STATS (its counters), run again untimed, so the timed loop
 * carries no counters (issue 10: --stats times the code that runs without it). */
#include "rt_cli.h"
#include "core/kernels/traverse.h"

uint64_t rt_rays_count_nodes(const RtKernelData *kd, const RtRay *rays, size_t b, size_t e, int any)
{
    RtTraceStats st = {0, 0, 0, 0};
    uint64_t nodes = 0;
    for (size_t i = b; i < e; ++i) {
        if (any)
            (void)rt_trace_any(kd, rays[i], &st);
        else
            (void)rt_trace_closest(kd, rays[i], &st);
        nodes += st.nodes;
        st.nodes = 0;
    }
    return nodes;
}
