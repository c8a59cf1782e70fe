/* gl_table.h - the one table through which every GL call of the backend goes.
 *
 * Nothing links libGL: the table is filled from the current provider's getproc
 * (OSMesaGetProcAddress or eglGetProcAddress) each time a context is made current, because the
 * same name can resolve to different code under OSMesa and EGL in one process. The table is
 * per thread, like the current context it belongs to. Add an entry point with one line below.
 * This header uses <GL/glcorearb.h> for types and enums only (no prototypes are declared);
 * never include it next to <GL/osmesa.h>, which drags in <GL/gl.h>. */
#ifndef RT_GL_TABLE_H
#define RT_GL_TABLE_H
#include <GL/glcorearb.h>
#include "gl_provider.h"

#define RT_GL_FUNCTIONS(X)                                                                        \
    X(PFNGLGETSTRINGPROC, GetString)                                                              \
    X(PFNGLGETSTRINGIPROC, GetStringi)                                                            \
    X(PFNGLGETINTEGERVPROC, GetIntegerv)                                                          \
    X(PFNGLGETINTEGER64VPROC, GetInteger64v)                                                      \
    X(PFNGLGETINTEGERI_VPROC, GetIntegeri_v)                                                      \
    X(PFNGLGETERRORPROC, GetError)                                                                \
    X(PFNGLFINISHPROC, Finish)                                                                    \
    X(PFNGLFLUSHPROC, Flush)                                                                      \
    X(PFNGLCREATESHADERPROC, CreateShader)                                                        \
    X(PFNGLSHADERSOURCEPROC, ShaderSource)                                                        \
    X(PFNGLCOMPILESHADERPROC, CompileShader)                                                      \
    X(PFNGLGETSHADERIVPROC, GetShaderiv)                                                          \
    X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                                                \
    X(PFNGLDELETESHADERPROC, DeleteShader)                                                        \
    X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                                      \
    X(PFNGLATTACHSHADERPROC, AttachShader)                                                        \
    X(PFNGLDETACHSHADERPROC, DetachShader)                                                        \
    X(PFNGLLINKPROGRAMPROC, LinkProgram)                                                          \
    X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                                        \
    X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                                              \
    X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                                      \
    X(PFNGLUSEPROGRAMPROC, UseProgram)                                                            \
    X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                                            \
    X(PFNGLPROGRAMUNIFORM2UIPROC, ProgramUniform2ui)                                              \
    X(PFNGLPROGRAMUNIFORM1UIPROC, ProgramUniform1ui)                                              \
    X(PFNGLGETPROGRAMINTERFACEIVPROC, GetProgramInterfaceiv)                                      \
    X(PFNGLGETPROGRAMRESOURCEIVPROC, GetProgramResourceiv)                                        \
    X(PFNGLGETPROGRAMRESOURCENAMEPROC, GetProgramResourceName)                                    \
    X(PFNGLGENBUFFERSPROC, GenBuffers)                                                            \
    X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                                      \
    X(PFNGLBINDBUFFERPROC, BindBuffer)                                                            \
    X(PFNGLBINDBUFFERBASEPROC, BindBufferBase)                                                    \
    X(PFNGLBUFFERDATAPROC, BufferData)                                                            \
    X(PFNGLBUFFERSUBDATAPROC, BufferSubData)                                                      \
    X(PFNGLGETBUFFERSUBDATAPROC, GetBufferSubData)                                                \
    X(PFNGLDISPATCHCOMPUTEPROC, DispatchCompute)                                                  \
    X(PFNGLMEMORYBARRIERPROC, MemoryBarrier)                                                      \
    X(PFNGLGENQUERIESPROC, GenQueries)                                                            \
    X(PFNGLDELETEQUERIESPROC, DeleteQueries)                                                      \
    X(PFNGLQUERYCOUNTERPROC, QueryCounter)                                                        \
    X(PFNGLGETQUERYIVPROC, GetQueryiv)                                                            \
    X(PFNGLGETQUERYOBJECTUI64VPROC, GetQueryObjectui64v)

typedef struct rt_gl_table {
#define RT_GL_TABLE_MEMBER(type, name) type name;
    RT_GL_FUNCTIONS(RT_GL_TABLE_MEMBER)
#undef RT_GL_TABLE_MEMBER
} rt_gl_table;

/* The table of the context current on this thread: rt_glt.GetString(GL_RENDERER). */
extern _Thread_local rt_gl_table rt_glt;

/* Fill rt_glt from the provider; a missing entry point is an error naming it. */
rt_status rt_gl_table_load(const rt_gl_provider *p);
/* GL error name for messages ("GL_OUT_OF_MEMORY"), or "0x...." for unknown codes. */
const char *rt_gl_error_name(GLenum err);

#endif
