/* rt_glsl_source.h - turns a shader entry point into the exact source the driver compiles.
 *
 * Expands #include "path" (paths relative to the source root, e.g. "core/kernels/traverse.h";
 * each file included once, so header guards are not required but harmless), prepends the
 * generated prelude (#version 450, #define RT_GLSL 1, the caller's defines), and inserts
 * "#line N K" directives so that a compile error's source-string number K and line N name the
 * original file and line (rt_glsl_file_name). No GL here: tests and tools use it too. */
#ifndef RT_GLSL_SOURCE_H
#define RT_GLSL_SOURCE_H
#include "rt_error.h"

typedef struct rt_glsl_source {
    char *text;         /* NUL-terminated, the whole program */
    char **files;       /* files[K] is the path of source-string number K */
    int num_files;
} rt_glsl_source;

/* root: the source root directory (RT_SOURCE_DIR at build time, or a runtime override).
 * entry: path relative to root ("shaders/gbuffer.comp"). defines: extra lines placed after the
 * prelude (may be NULL), e.g. "#define RT_LOCAL_SIZE_X 8\n". */
rt_status rt_glsl_expand(const char *root, const char *entry, const char *defines, rt_glsl_source *out);
void rt_glsl_source_free(rt_glsl_source *src);
/* Rewrite a driver's info log so "K:N(...)" / "K(N)" positions read "file:N". Caller frees. */
char *rt_glsl_translate_log(const rt_glsl_source *src, const char *log);

#endif
