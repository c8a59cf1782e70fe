/* image_exr.c - see rt_exr.h. OpenEXR's C API sorts channels by name, so every channel is
 * matched by its name, never by position. */
#include "rt_exr.h"
#include <openexr.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

typedef struct exr_src {
    const char *name;
    exr_pixel_type_t type;
    exr_perceptual_treatment_t percept;
    size_t offset;  /* bytes from the start of a pixel */
    int gbuf;       /* 1: from the G-buffer, 0: from the colour image */
} exr_src;

static const exr_src g_channels[] = {
    {"R", EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LOGARITHMIC, offsetof(vec4, x), 0},
    {"G", EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LOGARITHMIC, offsetof(vec4, y), 0},
    {"B", EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LOGARITHMIC, offsetof(vec4, z), 0},
    {"albedo.R", EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LOGARITHMIC, offsetof(RtGBufferTexel, albedo), 1},
    {"albedo.G", EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LOGARITHMIC, offsetof(RtGBufferTexel, albedo) + 4, 1},
    {"albedo.B", EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LOGARITHMIC, offsetof(RtGBufferTexel, albedo) + 8, 1},
    {"normal.X", EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LINEAR, offsetof(RtGBufferTexel, ns), 1},
    {"normal.Y", EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LINEAR, offsetof(RtGBufferTexel, ns) + 4, 1},
    {"normal.Z", EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LINEAR, offsetof(RtGBufferTexel, ns) + 8, 1},
    {"depth.Z", EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LINEAR, offsetof(RtGBufferTexel, depth), 1},
    {"id.instance", EXR_PIXEL_UINT, EXR_PERCEPTUALLY_LINEAR, offsetof(RtGBufferTexel, inst), 1},
    {"id.primitive", EXR_PIXEL_UINT, EXR_PERCEPTUALLY_LINEAR, offsetof(RtGBufferTexel, prim), 1},
};
#define NUM_CHANNELS (sizeof g_channels / sizeof g_channels[0])

static const exr_src *find_src(const char *name)
{
    for (size_t i = 0; i < NUM_CHANNELS; ++i)
        if (strcmp(g_channels[i].name, name) == 0)
            return &g_channels[i];
    return NULL;
}

/* Failures while writing are the machine's (RT_ERR_RUNTIME); a file that opens but does not
 * decode is bad input (RT_ERR_INPUT): each function sets fail_as. */
/* The library's own messages go nowhere: each failure is reported once, naming the file. */
static void quiet_handler(exr_const_context_t ctxt, exr_result_t code, const char *msg)
{
    (void)ctxt, (void)code, (void)msg;
}

static rt_status exr_error(rt_status as, const char *path, const char *what, exr_result_t rv)
{
    return rt_fail(as, "%s: OpenEXR %s failed: %s", path, what,
                   exr_get_default_error_message(rv));
}

#define EXR_TRY(call, what)                                                                       \
    do {                                                                                          \
        exr_result_t rv_ = (call);                                                                \
        if (rv_ != EXR_ERR_SUCCESS) {                                                             \
            st = exr_error(fail_as, path, what, rv_);                                                      \
            goto done;                                                                            \
        }                                                                                         \
    } while (0)

static rt_status write_exr(const char *path, const char *file, const rt_exr_image *img)
{
    rt_status st = RT_OK;
    const rt_status fail_as = RT_ERR_RUNTIME;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = quiet_handler;
    exr_context_t f = NULL;
    exr_encode_pipeline_t enc = EXR_ENCODE_PIPELINE_INITIALIZER;
    int enc_live = 0, part = 0;
    EXR_TRY(exr_start_write(&f, file, EXR_WRITE_FILE_DIRECTLY, &init), "open for writing");
    EXR_TRY(exr_add_part(f, "render", EXR_STORAGE_SCANLINE, &part), "add part");
    EXR_TRY(exr_initialize_required_attr_simple(f, part, (int32_t)img->width,
                                                (int32_t)img->height, EXR_COMPRESSION_ZIP),
            "header");
    for (size_t i = 0; i < NUM_CHANNELS; ++i)
        if (!g_channels[i].gbuf || img->gbuf)
            EXR_TRY(exr_add_channel(f, part, g_channels[i].name, g_channels[i].type,
                                    g_channels[i].percept, 1, 1),
                    "add channel");
    for (uint32_t i = 0; i < img->num_planes; ++i)
        EXR_TRY(exr_add_channel(f, part, img->planes[i].name, EXR_PIXEL_UINT, EXR_PERCEPTUALLY_LINEAR, 1, 1),
                "add channel");
    for (uint32_t i = 0; i < img->num_attrs; ++i)
        EXR_TRY(exr_attr_set_string(f, part, img->attrs[i].name, img->attrs[i].value),
                "set attribute");
    EXR_TRY(exr_write_header(f), "write header");

    int32_t lines = 1;
    EXR_TRY(exr_get_scanlines_per_chunk(f, part, &lines), "chunk size");
    for (int32_t y = 0; y < (int32_t)img->height; y += lines) {
        exr_chunk_info_t cinfo;
        EXR_TRY(exr_write_scanline_chunk_info(f, part, y, &cinfo), "chunk info");
        if (!enc_live) {
            EXR_TRY(exr_encoding_initialize(f, part, &cinfo, &enc), "encoder");
            enc_live = 1;
        } else {
            EXR_TRY(exr_encoding_update(f, part, &cinfo, &enc), "encoder update");
        }
        for (int16_t c = 0; c < enc.channel_count; ++c) {
            exr_coding_channel_info_t *ch = &enc.channels[c];
            const exr_src *src = find_src(ch->channel_name);
            if (!src) { /* one of the caller's planes */
                const uint32_t *data = NULL;
                for (uint32_t i = 0; i < img->num_planes && !data; ++i)
                    if (strcmp(img->planes[i].name, ch->channel_name) == 0)
                        data = img->planes[i].data;
                ch->user_pixel_stride = 4;
                ch->user_line_stride = 4 * (int32_t)img->width;
                ch->user_bytes_per_element = 4;
                ch->user_data_type = (uint16_t)EXR_PIXEL_UINT;
                ch->encode_from_ptr = (const uint8_t *)(data + (size_t)cinfo.start_y * img->width);
                continue;
            }
            const uint8_t *base = src->gbuf ? (const uint8_t *)img->gbuf : (const uint8_t *)img->color;
            int32_t stride = src->gbuf ? (int32_t)sizeof(RtGBufferTexel) : (int32_t)sizeof(vec4);
            ch->user_pixel_stride = stride;
            ch->user_line_stride = stride * (int32_t)img->width;
            ch->user_bytes_per_element = 4;
            ch->user_data_type = (uint16_t)src->type;
            ch->encode_from_ptr = base + (size_t)cinfo.start_y * (size_t)ch->user_line_stride + src->offset;
        }
        if (y == 0)
            EXR_TRY(exr_encoding_choose_default_routines(f, part, &enc), "encoder routines");
        EXR_TRY(exr_encoding_run(f, part, &enc), "encode");
    }
done:
    if (enc_live)
        exr_encoding_destroy(f, &enc);
    if (f) {
        exr_result_t rv = exr_finish(&f);
        if (st == RT_OK && rv != EXR_ERR_SUCCESS)
            st = exr_error(fail_as, path, "finish", rv);
    }
    return st;
}

rt_status rt_exr_write(const char *path, const rt_exr_image *img)
{
    if (img->width == 0 || img->height == 0 || !img->color)
        return rt_fail(RT_ERR_INPUT, "%s: nothing to write (%ux%u)", path, img->width, img->height);
    size_t n = strlen(path);
    char *tmp = malloc(n + 16);
    if (!tmp)
        return rt_fail(RT_ERR_RUNTIME, "%s: out of memory", path);
    memcpy(tmp, path, n);
    memcpy(tmp + n, ".tmp.XXXXXX", 12);
    int fd = mkstemp(tmp);
    if (fd < 0) {
        free(tmp);
        return rt_fail(RT_ERR_RUNTIME, "%s: cannot create a temporary file beside it", path);
    }
    fchmod(fd, 0644); /* mkstemp makes it 0600; the renamed file is an ordinary output */
    close(fd);
    rt_status st = write_exr(path, tmp, img);
    if (st == RT_OK && rename(tmp, path) != 0)
        st = rt_fail(RT_ERR_RUNTIME, "%s: cannot rename the temporary file into place", path);
    if (st != RT_OK)
        unlink(tmp);
    free(tmp);
    return st;
}

static rt_status open_read(const char *path, exr_context_t *f)
{
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = quiet_handler;
    exr_result_t rv = exr_start_read(f, path, &init);
    if (rv != EXR_ERR_SUCCESS) {
        *f = NULL;
        /* a missing or unreadable file the user named is bad input, as for scenes and PNGs (exit 2:
         * `diff --fail-above` keeps exit 1 for "the images differ") */
        return rt_fail(RT_ERR_INPUT, "%s: not a readable OpenEXR file: %s", path, exr_get_default_error_message(rv));
    }
    return RT_OK;
}

rt_status rt_exr_read_rgb(const char *path, float **rgb, uint32_t *width, uint32_t *height)
{
    *rgb = NULL;
    exr_context_t f = NULL;
    rt_status st = open_read(path, &f);
    if (st != RT_OK)
        return st;
    const rt_status fail_as = RT_ERR_INPUT;
    exr_decode_pipeline_t dec = EXR_DECODE_PIPELINE_INITIALIZER;
    int dec_live = 0;
    float *pix = NULL;
    exr_storage_t storage;
    EXR_TRY(exr_get_storage(f, 0, &storage), "storage");
    if (storage != EXR_STORAGE_SCANLINE) {
        st = rt_fail(RT_ERR_INPUT, "%s: only scanline OpenEXR files are read", path);
        goto done;
    }
    const exr_attr_chlist_t *chl = NULL;
    EXR_TRY(exr_get_channels(f, 0, &chl), "channels");
    int found = 0;
    for (int i = 0; i < chl->num_channels; ++i) {
        const exr_attr_chlist_entry_t *e = &chl->entries[i];
        for (int k = 0; k < 3; ++k)
            if (strcmp(e->name.str, (const char *[]){"R", "G", "B"}[k]) == 0) {
                if (e->x_sampling != 1 || e->y_sampling != 1) {
                    st = rt_fail(RT_ERR_INPUT, "%s: channel %s is subsampled", path, e->name.str);
                    goto done;
                }
                found |= 1 << k;
            }
    }
    if (found != 7) {
        st = rt_fail(RT_ERR_INPUT, "%s: no R, G and B channels", path);
        goto done;
    }
    exr_attr_box2i_t dw;
    EXR_TRY(exr_get_data_window(f, 0, &dw), "data window");
    int64_t w = (int64_t)dw.max.x - dw.min.x + 1, h = (int64_t)dw.max.y - dw.min.y + 1;
    if (w <= 0 || h <= 0 || w * h > (int64_t)1 << 28) {
        st = rt_fail(RT_ERR_INPUT, "%s: unsupported data window %lldx%lld", path, (long long)w,
                     (long long)h);
        goto done;
    }
    pix = malloc((size_t)(w * h) * 3 * sizeof(float));
    if (!pix) {
        st = rt_fail(RT_ERR_RUNTIME, "%s: out of memory for %lldx%lld pixels", path, (long long)w,
                     (long long)h);
        goto done;
    }
    int32_t lines = 1;
    EXR_TRY(exr_get_scanlines_per_chunk(f, 0, &lines), "chunk size");
    for (int64_t y = dw.min.y; y <= dw.max.y; y += lines) {
        exr_chunk_info_t cinfo;
        EXR_TRY(exr_read_scanline_chunk_info(f, 0, (int)y, &cinfo), "chunk info");
        if (!dec_live) {
            EXR_TRY(exr_decoding_initialize(f, 0, &cinfo, &dec), "decoder");
            dec_live = 1;
        } else {
            EXR_TRY(exr_decoding_update(f, 0, &cinfo, &dec), "decoder update");
        }
        for (int16_t c = 0; c < dec.channel_count; ++c) {
            exr_coding_channel_info_t *ch = &dec.channels[c];
            int k = strcmp(ch->channel_name, "R") == 0   ? 0
                    : strcmp(ch->channel_name, "G") == 0 ? 1
                    : strcmp(ch->channel_name, "B") == 0 ? 2
                                                         : -1;
            if (k < 0) {
                ch->decode_to_ptr = NULL;
                continue;
            }
            ch->user_bytes_per_element = 4;
            ch->user_data_type = EXR_PIXEL_FLOAT;
            ch->user_pixel_stride = 3 * (int32_t)sizeof(float);
            ch->user_line_stride = 3 * (int32_t)sizeof(float) * (int32_t)w;
            ch->decode_to_ptr = (uint8_t *)(pix + (size_t)(cinfo.start_y - dw.min.y) * 3 * (size_t)w + k);
        }
        if (y == dw.min.y)
            EXR_TRY(exr_decoding_choose_default_routines(f, 0, &dec), "decoder routines");
        EXR_TRY(exr_decoding_run(f, 0, &dec), "decode");
    }
    *rgb = pix;
    pix = NULL;
    *width = (uint32_t)w;
    *height = (uint32_t)h;
done:
    if (dec_live)
        exr_decoding_destroy(f, &dec);
    free(pix);
    exr_finish(&f);
    return st;
}

rt_status rt_exr_read_attr(const char *path, const char *name, char **value)
{
    *value = NULL;
    exr_context_t f = NULL;
    rt_status st = open_read(path, &f);
    if (st != RT_OK)
        return st;
    int32_t len = 0;
    const char *s = NULL;
    if (exr_attr_get_string(f, 0, name, &len, &s) == EXR_ERR_SUCCESS && s) {
        *value = malloc((size_t)len + 1);
        if (*value) {
            memcpy(*value, s, (size_t)len);
            (*value)[len] = 0;
        } else {
            st = rt_fail(RT_ERR_RUNTIME, "%s: out of memory", path);
        }
    }
    exr_finish(&f);
    return st;
}
