/* gl_context_egl.c - the headless EGL provider, reached through dlopen("libEGL.so.1") so the same
 * binary runs on Mesa here and on NVIDIA's EGL through glvnd. Displays are tried in order:
 * EGL_EXT_platform_device devices (hardware before software), then EGL_MESA_platform_surfaceless.
 * The context is surfaceless (EGL_KHR_surfaceless_context): compute needs no framebuffer. */
#define EGL_EGL_PROTOTYPES 0
#include "gl_provider.h"
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct rt_egl_lib {
    const char *libname;
    PFNEGLGETPROCADDRESSPROC GetProcAddress;
    PFNEGLGETERRORPROC GetError;
    PFNEGLQUERYSTRINGPROC QueryString;
    PFNEGLINITIALIZEPROC Initialize;
    PFNEGLTERMINATEPROC Terminate;
    PFNEGLBINDAPIPROC BindAPI;
    PFNEGLCHOOSECONFIGPROC ChooseConfig;
    PFNEGLCREATECONTEXTPROC CreateContext;
    PFNEGLDESTROYCONTEXTPROC DestroyContext;
    PFNEGLMAKECURRENTPROC MakeCurrent;
    PFNEGLRELEASETHREADPROC ReleaseThread;
    /* extensions, NULL when absent */
    PFNEGLGETPLATFORMDISPLAYEXTPROC GetPlatformDisplayEXT;
    PFNEGLQUERYDEVICESEXTPROC QueryDevicesEXT;
    PFNEGLQUERYDEVICESTRINGEXTPROC QueryDeviceStringEXT;
} rt_egl_lib;

typedef struct rt_egl {
    rt_egl_lib lib;
    EGLDisplay dpy;
    EGLContext ctx;
} rt_egl;

static const char *egl_error_name(EGLint e)
{
    switch (e) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    default: return "EGL error";
    }
}

/* Whole-token search in an extension string. */
static int egl_has(const char *list, const char *name)
{
    size_t n = strlen(name);
    for (const char *p = list; p && (p = strstr(p, name)) != NULL; p += n)
        if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0'))
            return 1;
    return 0;
}

static rt_status egl_load(const char *libname, rt_egl_lib *L)
{
    void *lib = dlopen(libname, RTLD_NOW | RTLD_LOCAL);
    if (!lib)
        return rt_fail(RT_ERR_RUNTIME, "GL: cannot load %s for EGL (%s); install libegl1 (glvnd) and a driver",
                       libname, dlerror());
    memset(L, 0, sizeof *L);
    L->libname = libname;
    /* Core EGL 1.4 entry points are exported by every libEGL; the rest come from GetProcAddress. */
    struct { const char *name; void **slot; } syms[] = {
        {"eglGetProcAddress", (void **)&L->GetProcAddress}, {"eglGetError", (void **)&L->GetError},
        {"eglQueryString", (void **)&L->QueryString},       {"eglInitialize", (void **)&L->Initialize},
        {"eglTerminate", (void **)&L->Terminate},           {"eglBindAPI", (void **)&L->BindAPI},
        {"eglChooseConfig", (void **)&L->ChooseConfig},     {"eglCreateContext", (void **)&L->CreateContext},
        {"eglDestroyContext", (void **)&L->DestroyContext}, {"eglMakeCurrent", (void **)&L->MakeCurrent},
        {"eglReleaseThread", (void **)&L->ReleaseThread},
    };
    for (size_t i = 0; i < sizeof syms / sizeof syms[0]; ++i) {
        void *p = dlsym(lib, syms[i].name);
        if (!p)
            return rt_fail(RT_ERR_RUNTIME, "GL: %s has no %s", libname, syms[i].name);
        memcpy(syms[i].slot, &p, sizeof p);
    }
    L->GetPlatformDisplayEXT = (PFNEGLGETPLATFORMDISPLAYEXTPROC)L->GetProcAddress("eglGetPlatformDisplayEXT");
    L->QueryDevicesEXT = (PFNEGLQUERYDEVICESEXTPROC)L->GetProcAddress("eglQueryDevicesEXT");
    L->QueryDeviceStringEXT = (PFNEGLQUERYDEVICESTRINGEXTPROC)L->GetProcAddress("eglQueryDeviceStringEXT");
    return RT_OK;
}

/* Initialise dpy and make a current surfaceless core context on it; on failure say why in 'why'
 * and leave nothing behind. */
static int egl_try_display(rt_egl *e, EGLDisplay dpy, const rt_gl_desc *desc, char *why, size_t why_size)
{
    const rt_egl_lib *L = &e->lib;
    EGLint major = 0, minor = 0;
    if (dpy == EGL_NO_DISPLAY) {
        snprintf(why, why_size, "no display (%s)", egl_error_name(L->GetError()));
        return 0;
    }
    if (!L->Initialize(dpy, &major, &minor)) {
        snprintf(why, why_size, "eglInitialize failed (%s)", egl_error_name(L->GetError()));
        return 0;
    }
    const char *exts = L->QueryString(dpy, EGL_EXTENSIONS);
    const char *missing = NULL;
    if (!egl_has(exts, "EGL_KHR_surfaceless_context"))
        missing = "EGL_KHR_surfaceless_context";
    else if ((major == 1 && minor < 5) && !egl_has(exts, "EGL_KHR_create_context"))
        missing = "EGL_KHR_create_context (or EGL 1.5)";
    if (missing) {
        snprintf(why, why_size, "EGL %d.%d lacks %s", major, minor, missing);
        L->Terminate(dpy);
        return 0;
    }
    if (!L->BindAPI(EGL_OPENGL_API)) {
        snprintf(why, why_size, "no desktop OpenGL API (%s)", egl_error_name(L->GetError()));
        L->Terminate(dpy);
        return 0;
    }
    EGLConfig config = EGL_NO_CONFIG_KHR;
    if (!egl_has(exts, "EGL_KHR_no_config_context")) {
        /* A surface type of 0 matches every config: a headless device may offer no window ones. */
        const EGLint attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, 0, EGL_NONE};
        EGLint n = 0;
        if (!L->ChooseConfig(dpy, attribs, &config, 1, &n) || n < 1) {
            snprintf(why, why_size, "no OpenGL config");
            L->Terminate(dpy);
            return 0;
        }
    }
    /* The requested version, then the oldest acceptable one (Mesa refuses 4.6 with EGL_BAD_MATCH). */
    const EGLint versions[2][2] = {{desc->major, desc->minor}, {RT_GL_MIN_MAJOR, RT_GL_MIN_MINOR}};
    EGLint err = EGL_SUCCESS;
    for (int v = 0; v < 2 && e->ctx == EGL_NO_CONTEXT; ++v) {
        const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION, versions[v][0], EGL_CONTEXT_MINOR_VERSION, versions[v][1],
                                  EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
        e->ctx = L->CreateContext(dpy, config, EGL_NO_CONTEXT, attribs);
        if (e->ctx == EGL_NO_CONTEXT)
            err = L->GetError();
    }
    if (e->ctx == EGL_NO_CONTEXT) {
        snprintf(why, why_size, "no core %d.%d or %d.%d context (%s)", desc->major, desc->minor, RT_GL_MIN_MAJOR,
                 RT_GL_MIN_MINOR, egl_error_name(err));
        L->Terminate(dpy);
        return 0;
    }
    if (!L->MakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, e->ctx)) {
        snprintf(why, why_size, "eglMakeCurrent failed (%s)", egl_error_name(L->GetError()));
        L->DestroyContext(dpy, e->ctx);
        e->ctx = EGL_NO_CONTEXT;
        L->Terminate(dpy);
        return 0;
    }
    e->dpy = dpy;
    return 1;
}

static rt_gl_proc egl_getproc(void *impl, const char *name)
{
    rt_egl *e = impl;
    return (rt_gl_proc)e->lib.GetProcAddress(name);
}

static rt_status egl_make_current(void *impl)
{
    rt_egl *e = impl;
    if (!e->lib.MakeCurrent(e->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, e->ctx))
        return rt_fail(RT_ERR_RUNTIME, "GL: eglMakeCurrent failed (%s)", egl_error_name(e->lib.GetError()));
    return RT_OK;
}

static void egl_release(void *impl)
{
    rt_egl *e = impl;
    /* The library stays loaded: drivers do not survive dlclose inside a running process. */
    e->lib.MakeCurrent(e->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    e->lib.DestroyContext(e->dpy, e->ctx);
    e->lib.Terminate(e->dpy);
    e->lib.ReleaseThread();
    free(e);
}

static void egl_append(char *buf, size_t size, const char *what, const char *why)
{
    size_t len = strlen(buf);
    snprintf(buf + len, size - len, "%s%s: %s", len ? "; " : "", what, why);
}

rt_status rt_gl_egl_open(const rt_gl_desc *desc, rt_gl_provider *out)
{
    rt_egl *e = calloc(1, sizeof *e);
    if (!e)
        return rt_fail(RT_ERR_RUNTIME, "GL: out of memory");
    rt_status st = egl_load(desc->library ? desc->library : "libEGL.so.1", &e->lib);
    if (st != RT_OK) {
        free(e);
        return st;
    }
    const rt_egl_lib *L = &e->lib;
    e->ctx = EGL_NO_CONTEXT;
    const char *client = L->QueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    int platform_base = egl_has(client, "EGL_EXT_platform_base") && L->GetPlatformDisplayEXT;
    char tried[768] = "";
    char why[256];
    int found = 0;

    int want_devices = desc->egl_device != RT_GL_EGL_SURFACELESS;
    int want_surfaceless = desc->egl_device < 0;
    if (!platform_base) {
        snprintf(tried, sizeof tried, "no EGL_EXT_platform_base in the client extensions");
        want_devices = want_surfaceless = 0;
    }
    if (want_devices && !(egl_has(client, "EGL_EXT_platform_device") && L->QueryDevicesEXT)) {
        egl_append(tried, sizeof tried, "device platform", "no EGL_EXT_platform_device");
        want_devices = 0;
    }
    if (want_devices) {
        EGLDeviceEXT devices[32];
        EGLint num = 0;
        if (!L->QueryDevicesEXT(32, devices, &num))
            num = 0;
        if (desc->egl_device >= num) {
            st = rt_fail(RT_ERR_INPUT, "GL: EGL device %d requested, %s has %d", desc->egl_device, L->libname, num);
            free(e);
            return st;
        }
        if (num == 0)
            egl_append(tried, sizeof tried, "device platform", "no devices");
        /* Two sweeps: hardware devices, then Mesa's software device. */
        for (int sweep = 0; sweep < 2 && !found; ++sweep)
            for (EGLint i = 0; i < num && !found; ++i) {
                const char *dexts = L->QueryDeviceStringEXT ? L->QueryDeviceStringEXT(devices[i], EGL_EXTENSIONS) : NULL;
                int software = egl_has(dexts, "EGL_MESA_device_software");
                if (software != sweep || (desc->egl_device >= 0 && desc->egl_device != i))
                    continue;
                EGLDisplay dpy = L->GetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], NULL);
                char what[64];
                snprintf(what, sizeof what, "device %d (%s)", (int)i, software ? "software" : "hardware");
                if (!egl_try_display(e, dpy, desc, why, sizeof why)) {
                    egl_append(tried, sizeof tried, what, why);
                    continue;
                }
                const char *drm = egl_has(dexts, "EGL_EXT_device_drm")
                                      ? L->QueryDeviceStringEXT(devices[i], EGL_DRM_DEVICE_FILE_EXT) : NULL;
                snprintf(out->detail, sizeof out->detail, "EGL %s (%s), device %d of %d, %s%s%s",
                         L->QueryString(e->dpy, EGL_VERSION), L->QueryString(e->dpy, EGL_VENDOR), (int)i, (int)num,
                         software ? "software" : "hardware", drm ? ", " : "", drm ? drm : "");
                found = 1;
            }
    }
    if (!found && want_surfaceless && !egl_has(client, "EGL_MESA_platform_surfaceless")) {
        egl_append(tried, sizeof tried, "surfaceless", "no EGL_MESA_platform_surfaceless");
        want_surfaceless = 0;
    }
    if (!found && want_surfaceless) {
        EGLDisplay dpy = L->GetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL);
        if (egl_try_display(e, dpy, desc, why, sizeof why)) {
            snprintf(out->detail, sizeof out->detail, "EGL %s (%s), surfaceless platform",
                     L->QueryString(e->dpy, EGL_VERSION), L->QueryString(e->dpy, EGL_VENDOR));
            found = 1;
        } else {
            egl_append(tried, sizeof tried, "surfaceless", why);
        }
    }
    if (!found) {
        st = rt_fail(RT_ERR_RUNTIME, "GL: no headless EGL context from %s: %s", L->libname, tried);
        free(e);
        return st;
    }
    out->impl = e;
    out->getproc = egl_getproc;
    out->make_current = egl_make_current;
    out->release = egl_release;
    out->name = "EGL";
    return RT_OK;
}
