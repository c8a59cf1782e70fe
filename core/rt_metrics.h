/* rt_metrics.h - the paper's Table 3 statistics between two 8-bit sRGB images.
 *
 * Every per pixel and channel difference |a - b| is expressed in percent of 255. mean and std
 * (population, divided by N) are over all pixel channels, mean_plus_2std = mean + 2 std, min and
 * max are the extreme channel differences. rmse is the root of the mean squared channel difference,
 * also in percent of 255, and psnr = 20 log10(255 / rms) in dB (+inf for identical images): these
 * are oiiotool --diff's "Mean error", "RMS error", "Peak SNR" and "Max error" on 8-bit inputs,
 * where oiiotool works in [0, 1] units (so its values are ours / 100). over_1/5/20 are the share
 * of pixels, in percent, in which any channel differs by more than 1, 5 or 20 % of 255. */
#ifndef RT_METRICS_H
#define RT_METRICS_H
#include <stdint.h>
#include "rt_error.h"

typedef struct rt_image_stats {
    double mean, std, mean_plus_2std, min, max; /* percent of 255 */
    double rmse;                                 /* percent of 255 */
    double psnr;                                 /* dB; +inf when the images are identical */
    double over_1, over_5, over_20;              /* percent of pixels */
    uint64_t pixels;
} rt_image_stats;

/* a and b: width * height pixels of 'channels' interleaved 8-bit values each. */
rt_status rt_metrics_compare_u8(const uint8_t *a, const uint8_t *b, uint32_t width, uint32_t height,
                                uint32_t channels, rt_image_stats *out);

#endif
