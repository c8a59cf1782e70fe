/* metrics.c - Table 3 statistics; see rt_metrics.h for the definitions. Sums are exact integers
 * (|delta| <= 255), so the result does not depend on summation order. */
#include "rt_metrics.h"
#include <math.h>

rt_status rt_metrics_compare_u8(const uint8_t *a, const uint8_t *b, uint32_t width, uint32_t height,
                                uint32_t channels, rt_image_stats *out)
{
    uint64_t n_px = (uint64_t)width * height;
    if (n_px == 0 || channels == 0)
        return rt_fail(RT_ERR_INPUT, "metrics: empty image (%ux%u, %u channels)", width, height,
                       channels);
    uint64_t sum = 0, sum_sq = 0, over1 = 0, over5 = 0, over20 = 0;
    unsigned lo = 255, hi = 0;
    for (uint64_t p = 0; p < n_px; ++p) {
        unsigned px_max = 0;
        for (uint32_t c = 0; c < channels; ++c) {
            int ia = a[p * channels + c], ib = b[p * channels + c];
            unsigned d = (unsigned)(ia > ib ? ia - ib : ib - ia);
            sum += d;
            sum_sq += (uint64_t)d * d;
            lo = d < lo ? d : lo;
            px_max = d > px_max ? d : px_max;
        }
        hi = px_max > hi ? px_max : hi;
        /* over k %: d / 255 > k / 100, compared in integers */
        over1 += (uint64_t)px_max * 100u > 255u * 1u;
        over5 += (uint64_t)px_max * 100u > 255u * 5u;
        over20 += (uint64_t)px_max * 100u > 255u * 20u;
    }
    double n = (double)(n_px * channels);
    double mean = (double)sum / n;              /* in 8-bit units */
    double mean_sq = (double)sum_sq / n;
    double var = mean_sq - mean * mean;
    var = var > 0.0 ? var : 0.0;
    double rms = sqrt(mean_sq);
    const double pct = 100.0 / 255.0;
    out->mean = mean * pct;
    out->std = sqrt(var) * pct;
    out->mean_plus_2std = out->mean + 2.0 * out->std;
    out->min = lo * pct;
    out->max = hi * pct;
    out->rmse = rms * pct;
    out->psnr = rms > 0.0 ? 20.0 * log10(255.0 / rms) : INFINITY;
    out->over_1 = 100.0 * (double)over1 / (double)n_px;
    out->over_5 = 100.0 * (double)over5 / (double)n_px;
    out->over_20 = 100.0 * (double)over20 / (double)n_px;
    out->pixels = n_px;
    return RT_OK;
}
