/* gl_program.c - compute programs from shader entry points, with errors in original positions. */
#include "gl_internal.h"
#include "rt_glsl_source.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* One message for a failed compile or link: the driver's log with positions rewritten to
 * original file:line, on one line (rt_fail joins its lines). */
static rt_status report_log(const rt_glsl_source *src, const char *entry, const char *stage, const char *log)
{
    char *translated = rt_glsl_translate_log(src, log);
    const char *text = translated ? translated : log;
    while (*text == ' ' || *text == '\n')
        ++text;
    rt_status st = rt_fail(RT_ERR_RUNTIME, "GL: %s does not %s: %s", entry, stage, text);
    free(translated);
    return st;
}

static char *shader_log(GLuint shader)
{
    GLint len = 0;
    rt_glt.GetShaderiv(shader, GL_INFO_LOG_LENGTH, &len);
    char *log = calloc((size_t)len + 1, 1);
    if (log && len > 0)
        rt_glt.GetShaderInfoLog(shader, len, NULL, log);
    return log;
}

static char *program_log(GLuint prog)
{
    GLint len = 0;
    rt_glt.GetProgramiv(prog, GL_INFO_LOG_LENGTH, &len);
    char *log = calloc((size_t)len + 1, 1);
    if (log && len > 0)
        rt_glt.GetProgramInfoLog(prog, len, NULL, log);
    return log;
}

static rt_status build(rt_gl *gl, const rt_glsl_source *src, const char *entry, GLuint *out)
{
    GLuint sh = rt_glt.CreateShader(GL_COMPUTE_SHADER);
    const GLchar *text = src->text;
    rt_glt.ShaderSource(sh, 1, &text, NULL);
    rt_glt.CompileShader(sh);
    GLint ok = 0;
    rt_glt.GetShaderiv(sh, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char *log = shader_log(sh);
        rt_status st = report_log(src, entry, "compile", log ? log : "(no log)");
        free(log);
        rt_glt.DeleteShader(sh);
        return st;
    }
    GLuint prog = rt_glt.CreateProgram();
    rt_glt.AttachShader(prog, sh);
    rt_glt.LinkProgram(prog);
    rt_glt.DetachShader(prog, sh);
    rt_glt.DeleteShader(sh);
    rt_glt.GetProgramiv(prog, GL_LINK_STATUS, &ok);
    if (!ok) {
        char *log = program_log(prog);
        rt_status st = report_log(src, entry, "link", log ? log : "(no log)");
        free(log);
        rt_glt.DeleteProgram(prog);
        return st;
    }
    *out = prog;
    char what[300];
    snprintf(what, sizeof what, "building %s", entry);
    return rt_gl_check(gl, what);
}

/* $RT_GL_DEFINES, "NAME[=VALUE],...", as #define lines before the caller's: GLSL-only switches
 * (layout.h's RT_PERTURB_NODE) for testing the cross-backend tools without a C build. */
static rt_status env_defines(const char *defines, char **out)
{
    static int warned;
    const char *env = getenv("RT_GL_DEFINES");
    /* an entry of k >= 1 characters becomes at most 11 + k ("A" -> "#define A 1\n") */
    size_t n = (env ? 12 * strlen(env) : 0) + (defines ? strlen(defines) : 0) + 1;
    char *s = malloc(n), *w = s;
    if (!s)
        return rt_fail(RT_ERR_RUNTIME, "GL: out of memory");
    *w = 0;
    for (const char *p = env; p && *p;) {
        size_t len = strcspn(p, ",");
        const char *eq = memchr(p, '=', len);
        size_t name = eq ? (size_t)(eq - p) : len;
        for (size_t i = 0; i < name || name == 0; ++i)
            if (name == 0 || !(p[i] == '_' || (p[i] >= 'A' && p[i] <= 'Z') || (p[i] >= '0' && p[i] <= '9' && i > 0))) {
                free(s);
                return rt_fail(RT_ERR_INPUT, "RT_GL_DEFINES=%s: '%.*s' is not a macro name (NAME[=VALUE],...)", env,
                               (int)name, p);
            }
        w += sprintf(w, "#define %.*s %.*s\n", (int)name, p, eq ? (int)(len - name - 1) : 1, eq ? eq + 1 : "1");
        p += len + (p[len] == ',');
    }
    if (env && *env && !warned++)
        rt_warn("GL shaders compiled with RT_GL_DEFINES=%s", env);
    strcpy(w, defines ? defines : "");
    *out = s;
    return RT_OK;
}

rt_status rt_gl_program_create(rt_gl *gl, const char *entry, const char *defines, rt_gl_program **out)
{
    *out = NULL;
    rt_glsl_source src;
    memset(&src, 0, sizeof src);
    char *all = NULL;
    rt_status st = env_defines(defines, &all);
    if (st == RT_OK)
        st = rt_glsl_expand(gl->source_root[0] ? gl->source_root : NULL, entry, all, &src);
    free(all);
    if (st != RT_OK)
        return st;
    GLuint id = 0;
    st = build(gl, &src, entry, &id);
    rt_glsl_source_free(&src);
    if (st != RT_OK)
        return st;
    rt_gl_program *p = calloc(1, sizeof *p);
    if (!p) {
        rt_glt.DeleteProgram(id);
        return rt_fail(RT_ERR_RUNTIME, "GL: out of memory");
    }
    p->gl = gl;
    p->id = id;
    snprintf(p->entry, sizeof p->entry, "%s", entry);
    GLint ls[3] = {1, 1, 1};
    rt_glt.GetProgramiv(id, GL_COMPUTE_WORK_GROUP_SIZE, ls);
    for (int i = 0; i < 3; ++i)
        p->local_size[i] = (uint32_t)ls[i];
    p->tile_origin = rt_glt.GetUniformLocation(id, "rt_tile_origin");
    *out = p;
    return RT_OK;
}

void rt_gl_program_release(rt_gl_program *prog)
{
    if (!prog)
        return;
    rt_glt.DeleteProgram(prog->id);
    free(prog);
}

uint32_t rt_gl_program_id(const rt_gl_program *prog) { return prog->id; }
const char *rt_gl_program_entry(const rt_gl_program *prog) { return prog->entry; }

void rt_gl_program_local_size(const rt_gl_program *prog, uint32_t size[3])
{
    memcpy(size, prog->local_size, sizeof prog->local_size);
}
