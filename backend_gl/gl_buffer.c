/* gl_buffer.c - shader storage buffers: creation within the driver's limits, upload, readback. */
#include "gl_internal.h"
#include <inttypes.h>
#include <stdio.h>

static double mib(uint64_t bytes) { return (double)bytes / (1024.0 * 1024.0); }

rt_status rt_gl_buffer_create(rt_gl *gl, const char *what, uint64_t size, const void *data, rt_gl_buffer *out)
{
    out->id = 0;
    out->size = size;
    out->what = what;
    if (size > (uint64_t)gl->info.max_ssbo_block_size)
        return rt_fail(RT_ERR_RUNTIME,
                       "GL: buffer '%s' needs %" PRIu64 " bytes (%.1f MiB), over GL_MAX_SHADER_STORAGE_BLOCK_SIZE "
                       "(%.1f MiB) of %s; use a smaller scene or --backend cpu",
                       what, size, mib(size), mib((uint64_t)gl->info.max_ssbo_block_size), gl->info.renderer);
    /* An error left by someone else must not be blamed on this allocation. */
    rt_status st = rt_gl_check(gl, "an earlier call (found before creating a buffer)");
    if (st != RT_OK)
        return st;
    GLuint id = 0;
    rt_glt.GenBuffers(1, &id);
    rt_glt.BindBuffer(GL_SHADER_STORAGE_BUFFER, id);
    /* An empty scene part is still bound: give it a few bytes so every driver accepts it. */
    GLsizeiptr bytes = size ? (GLsizeiptr)size : 16;
    rt_glt.BufferData(GL_SHADER_STORAGE_BUFFER, bytes, size ? data : NULL, GL_DYNAMIC_DRAW);
    rt_glt.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    GLenum err = rt_glt.GetError();
    if (err != GL_NO_ERROR) {
        rt_glt.DeleteBuffers(1, &id);
        return rt_fail(RT_ERR_RUNTIME, "GL: %s creating buffer '%s' of %.1f MiB on %s; use --backend cpu",
                       rt_gl_error_name(err), what, mib(size), gl->info.renderer);
    }
    out->id = id;
    return RT_OK;
}

static rt_status check_range(const rt_gl_buffer *buf, uint64_t offset, uint64_t size, const char *op)
{
    if (offset > buf->size || size > buf->size - offset)
        return rt_fail(RT_ERR_RUNTIME, "GL: %s of %" PRIu64 " bytes at %" PRIu64 " outside buffer '%s' (%" PRIu64 " bytes)",
                       op, size, offset, buf->what, buf->size);
    return RT_OK;
}

rt_status rt_gl_buffer_upload(rt_gl *gl, const rt_gl_buffer *buf, uint64_t offset, uint64_t size, const void *data)
{
    rt_status st = check_range(buf, offset, size, "upload");
    if (st != RT_OK || size == 0)
        return st;
    rt_glt.BindBuffer(GL_SHADER_STORAGE_BUFFER, buf->id);
    rt_glt.BufferSubData(GL_SHADER_STORAGE_BUFFER, (GLintptr)offset, (GLsizeiptr)size, data);
    rt_glt.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    char what[96];
    snprintf(what, sizeof what, "uploading buffer '%s'", buf->what);
    return rt_gl_check(gl, what);
}

rt_status rt_gl_buffer_download(rt_gl *gl, const rt_gl_buffer *buf, uint64_t offset, uint64_t size, void *out)
{
    rt_status st = check_range(buf, offset, size, "download");
    if (st != RT_OK || size == 0)
        return st;
    rt_glt.MemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    rt_glt.BindBuffer(GL_SHADER_STORAGE_BUFFER, buf->id);
    rt_glt.GetBufferSubData(GL_SHADER_STORAGE_BUFFER, (GLintptr)offset, (GLsizeiptr)size, out);
    rt_glt.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    char what[96];
    snprintf(what, sizeof what, "reading buffer '%s' back", buf->what);
    return rt_gl_check(gl, what);
}

void rt_gl_buffer_bind(rt_gl *gl, const rt_gl_buffer *buf, uint32_t binding)
{
    (void)gl;
    rt_glt.BindBufferBase(GL_SHADER_STORAGE_BUFFER, binding, buf->id);
}

void rt_gl_buffer_destroy(rt_gl *gl, rt_gl_buffer *buf)
{
    (void)gl;
    if (buf->id)
        rt_glt.DeleteBuffers(1, &buf->id);
    buf->id = 0;
    buf->size = 0;
}
