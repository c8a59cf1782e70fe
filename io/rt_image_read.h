/* rt_image_read.h - 8-bit image input through OpenImageIO (RT_HAVE_OIIO only), for `diff`.
 * Any format OIIO reads; values are converted to 8 bits as OIIO does (no colour conversion). */
#ifndef RT_IMAGE_READ_H
#define RT_IMAGE_READ_H
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif
#include "core/rt_error.h"

/* *pixels: malloc'ed width * height * channels bytes, rows top to bottom. An unreadable file is
 * RT_ERR_INPUT, with the file named in the message. */
rt_status rt_image_read_u8(const char *path, uint8_t **pixels, int *width, int *height,
                           int *channels);

#ifdef __cplusplus
}
#endif
#endif
