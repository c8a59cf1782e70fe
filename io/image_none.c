/* image_none.c - rt_image.h in a build without OpenImageIO (RT_WITH_OIIO=OFF): every write fails
 * with a message that says why. */
#include "rt_image.h"

#ifndef RT_HAVE_OIIO
rt_status rt_image_write_u8(const char *path, const uint8_t *pixels, int width, int height,
                            int channels)
{
    (void)pixels;
    (void)width;
    (void)height;
    (void)channels;
    return rt_fail(RT_ERR_RUNTIME, "%s: this build has no image output (built with RT_WITH_OIIO=OFF)",
                   path);
}
#endif
