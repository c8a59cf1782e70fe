/* rt_image.h - 8-bit image output (PNG or any format OpenImageIO picks by extension).
 *
 * Written to a temporary file in the same directory and renamed, so a reader never sees half an
 * image. Written by OpenImageIO (image_oiio.cpp); without it (RT_WITH_OIIO=OFF) every write fails
 * (image_none.c). Errors name the file. */
#ifndef RT_IMAGE_H
#define RT_IMAGE_H
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif
#include "core/rt_error.h" /* a C header without its own extern "C" */

/* pixels: width * height * channels bytes, rows top to bottom; channels 1 (grey), 3 or 4. */
rt_status rt_image_write_u8(const char *path, const uint8_t *pixels, int width, int height,
                            int channels);

#ifdef __cplusplus
}
#endif
#endif
