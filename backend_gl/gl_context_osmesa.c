/* gl_context_osmesa.c - the OSMesa provider (llvmpipe on the CPU), reached through dlopen so no
 * GL library is linked. <GL/osmesa.h> is used for its types and enums only. */
#include "gl_provider.h"
#include <GL/osmesa.h>
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef OSMesaContext (*rt_osmesa_create_fn)(const int *attribs, OSMesaContext share);
typedef GLboolean (*rt_osmesa_make_current_fn)(OSMesaContext, void *, GLenum, GLsizei, GLsizei);
typedef void (*rt_osmesa_destroy_fn)(OSMesaContext);
typedef OSMESAproc (*rt_osmesa_getproc_fn)(const char *);

typedef struct rt_osmesa {
    OSMesaContext ctx;
    rt_osmesa_make_current_fn make_current;
    rt_osmesa_destroy_fn destroy;
    rt_osmesa_getproc_fn getproc;
    /* OSMesaMakeCurrent wants a colour buffer even for compute-only work: the smallest one. */
    unsigned char pixel[4 * 4 * 4];
} rt_osmesa;

static rt_gl_proc osmesa_getproc(void *impl, const char *name)
{
    rt_osmesa *o = impl;
    return (rt_gl_proc)o->getproc(name);
}

static rt_status osmesa_make_current(void *impl)
{
    rt_osmesa *o = impl;
    if (!o->make_current(o->ctx, o->pixel, GL_UNSIGNED_BYTE, 4, 4))
        return rt_fail(RT_ERR_RUNTIME, "GL: OSMesaMakeCurrent failed");
    return RT_OK;
}

static void osmesa_release(void *impl)
{
    rt_osmesa *o = impl;
    /* The library stays loaded: Mesa does not survive dlclose inside a running process. */
    o->make_current(NULL, NULL, GL_UNSIGNED_BYTE, 0, 0);
    o->destroy(o->ctx);
    free(o);
}

/* dlsym into a function pointer slot (memcpy: ISO C has no object-to-function pointer cast). */
static rt_status osmesa_sym(void *lib, const char *libname, const char *name, void *slot)
{
    void *p = dlsym(lib, name);
    if (!p)
        return rt_fail(RT_ERR_RUNTIME, "GL: %s has no %s", libname, name);
    memcpy(slot, &p, sizeof p);
    return RT_OK;
}

rt_status rt_gl_osmesa_open(const rt_gl_desc *desc, rt_gl_provider *out)
{
    const char *libname = desc->library ? desc->library : "libOSMesa.so.8";
    void *lib = dlopen(libname, RTLD_NOW | RTLD_LOCAL);
    if (!lib)
        return rt_fail(RT_ERR_RUNTIME, "GL: cannot load %s for OSMesa (%s); install libosmesa6 or use --gl-platform egl",
                       libname, dlerror());
    rt_status st;
    rt_osmesa_create_fn create = NULL;
    rt_osmesa *o = calloc(1, sizeof *o);
    if (!o)
        return rt_fail(RT_ERR_RUNTIME, "GL: out of memory");
    if ((st = osmesa_sym(lib, libname, "OSMesaCreateContextAttribs", &create)) != RT_OK ||
        (st = osmesa_sym(lib, libname, "OSMesaMakeCurrent", &o->make_current)) != RT_OK ||
        (st = osmesa_sym(lib, libname, "OSMesaDestroyContext", &o->destroy)) != RT_OK ||
        (st = osmesa_sym(lib, libname, "OSMesaGetProcAddress", &o->getproc)) != RT_OK) {
        free(o);
        return st;
    }
    /* The requested version first, then the oldest acceptable one (OSMesa refuses 4.6 core). */
    int versions[2][2] = {{desc->major, desc->minor}, {RT_GL_MIN_MAJOR, RT_GL_MIN_MINOR}};
    for (int v = 0; v < 2 && !o->ctx; ++v) {
        const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                               OSMESA_ACCUM_BITS, 0, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                               OSMESA_CONTEXT_MAJOR_VERSION, versions[v][0],
                               OSMESA_CONTEXT_MINOR_VERSION, versions[v][1], 0};
        o->ctx = create(attribs, NULL);
    }
    if (!o->ctx) {
        free(o);
        return rt_fail(RT_ERR_RUNTIME, "GL: %s cannot create a core %d.%d (or %d.%d) context",
                       libname, desc->major, desc->minor, RT_GL_MIN_MAJOR, RT_GL_MIN_MINOR);
    }
    out->impl = o;
    out->getproc = osmesa_getproc;
    out->make_current = osmesa_make_current;
    out->release = osmesa_release;
    out->name = "OSMesa";
    snprintf(out->detail, sizeof out->detail, "OSMesa (%s)", libname);
    if ((st = osmesa_make_current(o)) != RT_OK) {
        osmesa_release(o);
        return st;
    }
    return RT_OK;
}
