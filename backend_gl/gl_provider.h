/* gl_provider.h - what a context provider (OSMesa, EGL) gives the rest of the GL layer.
 * Free of GL headers on purpose: gl_context_osmesa.c includes <GL/osmesa.h> (hence <GL/gl.h>),
 * which clashes with the <GL/glcorearb.h> the table uses. */
#ifndef RT_GL_PROVIDER_H
#define RT_GL_PROVIDER_H
#include "rt_gl.h"

typedef void (*rt_gl_proc)(void);

typedef struct rt_gl_provider {
    void *impl;
    rt_gl_proc (*getproc)(void *impl, const char *name);
    rt_status (*make_current)(void *impl);
    void (*release)(void *impl);
    const char *name;  /* "OSMesa", "EGL" */
    char detail[256];  /* how the context was made, for rt_gl_info.display */
} rt_gl_provider;

/* Each creates a core-profile context of at least version desc->major.desc->minor if it can,
 * falling back to RT_GL_MIN_MAJOR.RT_GL_MIN_MINOR, and leaves it current. */
rt_status rt_gl_osmesa_open(const rt_gl_desc *desc, rt_gl_provider *out);
rt_status rt_gl_egl_open(const rt_gl_desc *desc, rt_gl_provider *out);

#endif
