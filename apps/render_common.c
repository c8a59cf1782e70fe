/* render_common.c - see rt_render_cli.h. */
#include "rt_render_cli.h"
#include "core/kernels/compose.h"
#ifdef RT_HAVE_EXR
#include "io/rt_exr.h"
#endif
#ifdef RT_HAVE_OIIO
#include "io/rt_image_read.h"
#endif
#include <stdlib.h>
#include <string.h>
#include <strings.h>

void rt_cli_tonemap_rgb8(const float *linear, size_t n, size_t stride, uint8_t *rgb)
{
    for (size_t i = 0; i < n; ++i) {
        const float *p = linear + i * stride;
        uvec4 q = rt_tonemap_pixel(make_vec4(p[0], p[1], p[2], 1.0f));
        rgb[3 * i + 0] = (uint8_t)q.x;
        rgb[3 * i + 1] = (uint8_t)q.y;
        rgb[3 * i + 2] = (uint8_t)q.z;
    }
}

int rt_cli_is_exr(const char *path)
{
    size_t n = strlen(path);
    return n >= 4 && strcasecmp(path + n - 4, ".exr") == 0;
}

rt_status rt_cli_read_rgb8(const char *path, uint8_t **rgb, int *width, int *height)
{
    *rgb = NULL;
    if (rt_cli_is_exr(path)) {
#ifdef RT_HAVE_EXR
        float *lin = NULL;
        uint32_t w, h;
        rt_status st = rt_exr_read_rgb(path, &lin, &w, &h);
        if (st != RT_OK)
            return st;
        uint8_t *out = malloc((size_t)w * h * 3);
        if (!out) {
            free(lin);
            return rt_fail(RT_ERR_RUNTIME, "%s: out of memory for %ux%u pixels", path, w, h);
        }
        rt_cli_tonemap_rgb8(lin, (size_t)w * h, 3, out);
        free(lin);
        *rgb = out;
        *width = (int)w;
        *height = (int)h;
        return RT_OK;
#else
        return rt_fail(RT_ERR_INPUT, "%s: this build has no OpenEXR support (RT_WITH_EXR=OFF)", path);
#endif
    }
#ifdef RT_HAVE_OIIO
    uint8_t *px = NULL;
    int w, h, c;
    rt_status st = rt_image_read_u8(path, &px, &w, &h, &c);
    if (st != RT_OK)
        return st;
    uint8_t *out = c == 3 ? px : malloc((size_t)w * (size_t)h * 3);
    if (!out) {
        free(px);
        return rt_fail(RT_ERR_RUNTIME, "%s: out of memory for %dx%d pixels", path, w, h);
    }
    if (c != 3) {
        /* grey (and grey + alpha) replicated, alpha and extra channels ignored */
        for (size_t i = 0; i < (size_t)w * (size_t)h; ++i)
            for (int k = 0; k < 3; ++k)
                out[3 * i + (size_t)k] = px[i * (size_t)c + (size_t)(c >= 3 ? k : 0)];
        free(px);
    }
    *rgb = out;
    *width = w;
    *height = h;
    return RT_OK;
#else
    return rt_fail(RT_ERR_INPUT, "%s: this build reads only EXR (built without OpenImageIO)", path);
#endif
}
