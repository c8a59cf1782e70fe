#include "gl_table.h"
#include <stdio.h>
#include <string.h>

_Thread_local rt_gl_table rt_glt;

rt_status rt_gl_table_load(const rt_gl_provider *p)
{
    rt_gl_table t;
    memset(&t, 0, sizeof t);
    /* Function pointer to function pointer casts are well defined; the table's types are
     * glcorearb.h's, the provider's are generic. */
#define RT_GL_TABLE_LOAD(type, fn)                                                                \
    t.fn = (type)p->getproc(p->impl, "gl" #fn);                                                   \
    if (!t.fn)                                                                                    \
        return rt_fail(RT_ERR_RUNTIME, "GL: %s has no entry point gl" #fn, p->detail);
    RT_GL_FUNCTIONS(RT_GL_TABLE_LOAD)
#undef RT_GL_TABLE_LOAD
    rt_glt = t;
    return RT_OK;
}

const char *rt_gl_error_name(GLenum err)
{
    switch (err) {
    case GL_NO_ERROR: return "GL_NO_ERROR";
    case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION: return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
    case GL_STACK_OVERFLOW: return "GL_STACK_OVERFLOW";
    case GL_STACK_UNDERFLOW: return "GL_STACK_UNDERFLOW";
    case GL_CONTEXT_LOST: return "GL_CONTEXT_LOST";
    default: {
        static _Thread_local char buf[16];
        snprintf(buf, sizeof buf, "0x%04x", (unsigned)err);
        return buf;
    }
    }
}
