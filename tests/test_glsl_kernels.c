/* test_glsl_kernels - every header under core/kernels/ must compile as GLSL.
 *
 * For each header (and each configuration variant listed below) a small compute shader is
 * written that #includes it and calls its main functions with values read from a buffer and
 * writes the results back (so nothing is trivially dead); rt_glsl_expand turns it into the text
 * a driver would get, and `glslangValidator -S comp` must accept it. A failure prints the
 * validator's log with positions mapped back to file:line by rt_glsl_translate_log. Headers
 * without an entry in the table below are still compiled (include only) and named in the output.
 * Also checked: the expander's #line mapping (a deliberately broken file must be reported at its
 * own file:line), include-once, the log translation of the three drivers' formats, and the
 * sources built into the binary: the same files as the tree's shaders/ and core/kernels/, and
 * every entry point expanding from them to the same text and file numbering as from the tree. */
#include "rt_glsl_source.h"
#include "rt_test.h"

#include <dirent.h>
#include <errno.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>

#ifndef RT_GLSLANG
#define RT_GLSLANG ""
#endif

/* Wrapper parts: `pre` goes before the #include (buffers and macros a variant needs), `body` is
 * main()'s body. io[] is a uint buffer at binding 7 (the kernels' buffers use 0..3). */
typedef struct glsl_case {
    const char *header;
    const char *variant;
    const char *pre;
    const char *body;
} glsl_case;

#define IN_F(k) "uintBitsToFloat(io[" #k "])"
#define IN_V3(k) "make_vec3(" IN_F(k) ", " IN_F(k) ", " IN_F(k) ")"

static const glsl_case k_cases[] = {
    {"prelude.h", "default", "",
     "vec3 a = make_vec3(" IN_F(0) ", " IN_F(1) ", " IN_F(2) ");\n"
     "vec3 b = v3_cross(a, v3_sub(a, v3_scale(a, " IN_F(3) ")));\n"
     "io[4] = floatBitsToUint(v3_dot(b, v3_max(a, v3_min(b, v3_abs(a)))) + rt_clampf(" IN_F(5)
     ", 0.0f, 1.0f));\n"
     "io[5] = floatBitsToUint(rt_copysignf(v3_max_comp(a), " IN_F(6) ") + rt_xorsignf(rt_inf(), "
     IN_F(7) "));\n"
     "io[6] = (rt_isnan(b.x) ? 1u : 0u) + (rt_isfinite(b.y) ? 2u : 0u) + (rt_signbit(b.z) ? 4u : 0u)"
     " + rt_minu(io[8], rt_maxu(io[9], 3u)) + uint(rt_mini(int(io[10]), rt_maxi(1, 2)));\n"
     "io[7] = floatBitsToUint(v3_get(v3_add(v3_neg(a), v3_mul(a, v3_from_array(1.0f, 2.0f, 3.0f))), io[11] % 3u));\n"},
    {"layout.h", "default", "",
     "RtNode n = RT_NODE(RT_KG_NONE, io[0]);\n"
     "RtTri t = RT_TRI(RT_KG_NONE, io[1]);\n"
     "RtInstance in_ = RT_INSTANCE(RT_KG_NONE, io[2]);\n"
     "RtSceneHeader h = RT_HEADER(RT_KG_NONE);\n"
     "io[3] = n.skip + n.leaf + floatBitsToUint(n.bmin[0] + n.bmax[2]) + t.prim + t.inst + t.submesh"
     " + floatBitsToUint(t.v0[0] + t.v1[1] + t.v2[2]) + in_.node_offset + in_.node_count + in_.tri_offset"
     " + in_.material_offset + in_.mesh + in_.flags + floatBitsToUint(in_.inv_linear[8] + in_.t_lo[2] +"
     " in_.object_to_world[0]) + h.scene_node_offset + h.scene_node_count + h.num_instances + h.num_tris;\n"},
    {"pose.h", "default", "",
     "vec4 r = make_vec4(" IN_F(0) ", " IN_F(1) ", " IN_F(2) ", " IN_F(3) ");\n"
     "vec3 p = rt_pose_morph(" IN_V3(4) ", " IN_F(5) ", " IN_V3(6) ");\n"
     "vec3 q = rt_pose_skin_add(rt_pose_skin(" IN_F(7) ", r, r, r, p, true), " IN_F(8) ", r, r, r, p, io[9] != 0u);\n"
     "io[10] = floatBitsToUint(v3_dot(rt_pose_unit(q), p));\n"},
    {"numeric.h", "default", "",
     "io[4] = floatBitsToUint(rt_rcp(" IN_F(0) "));\n"
     "io[5] = floatBitsToUint(rt_div(" IN_F(0) ", " IN_F(1) "));\n"
     "io[6] = floatBitsToUint(rt_sqrt(" IN_F(2) "));\n"
     "io[7] = floatBitsToUint(rt_rsqrt(" IN_F(3) "));\n"},
    {"intersect.h", "default", "",
     "RtRayPre r = rt_ray_prepare(make_vec3(" IN_F(0) ", " IN_F(1) ", " IN_F(2) "), make_vec3(" IN_F(3)
     ", " IN_F(4) ", " IN_F(5) "));\n"
     "vec3 tuv = make_vec3(0.0f, 0.0f, 0.0f);\n"
     "bool tri = rt_intersect_tri(r, " IN_V3(6) ", " IN_V3(7) ", " IN_V3(8) ", " IN_F(9) ", " IN_F(10)
     ", tuv);\n"
     "bool box = rt_slab(r, " IN_V3(11) ", " IN_V3(12) ", " IN_F(9) ", " IN_F(10) ");\n"
     "io[13] = (tri ? 1u : 0u) + (box ? 2u : 0u) + floatBitsToUint(tuv.x + tuv.y + tuv.z + rt_ftz(" IN_F(14) "));\n"},
#define TRAVERSE_BODY                                                                             \
    "RtTraceStats st = RtTraceStats(0u, 0u, 0u, 0u);\n"                                               \
    "RtRay ray = rt_make_ray(make_vec3(" IN_F(0) ", " IN_F(1) ", " IN_F(2) "), make_vec3(" IN_F(3)  \
    ", " IN_F(4) ", " IN_F(5) "), " IN_F(6) ", " IN_F(7) ");\n"                                      \
    "RtHit h = rt_trace_closest(RT_KG_NONE, ray, st);\n"                                          \
    "bool any = rt_trace_any(RT_KG_NONE, ray, st);\n"                                             \
    "io[8] = floatBitsToUint(h.t); io[9] = floatBitsToUint(h.u); io[10] = floatBitsToUint(h.v);\n"  \
    "io[11] = h.prim; io[12] = h.inst; io[13] = any ? 1u : 0u;\n"                                 \
    "io[14] = st.nodes; io[15] = st.boxes; io[16] = st.tris;\n"
    {"traverse.h", "stats on (default)", "", TRAVERSE_BODY},
    {"traverse.h", "RT_TRAVERSE_STATS 0", "#define RT_TRAVERSE_STATS 0\n", TRAVERSE_BODY},
    {"traverse.h", "RT_TRACE_EVENT to a buffer",
     "layout(std430, binding = 8) buffer RtTraceLog { uint log_n; uvec4 log_ev[]; };\n"
     "#define RT_TRACE_EVENT(kind, tree, node, extra) "
     "{ uint slot_ = atomicAdd(log_n, 1u); if (slot_ < 256u) log_ev[slot_] = uvec4(kind, tree, node, extra); }\n",
     TRAVERSE_BODY},
    /* the statistics records behind the loop guard (render --aov-stats) */
    {"stats_aov.h", "RT_AOV_STATS 1", "#define RT_AOV_STATS 1\n",
     "RtTraceStats st = rt_aov_zero();\n"
     "st.nodes = io[0]; st.tris = io[1]; st.rays = io[2];\n"
     "rt_aov_gbuffer(RT_KG_NONE, b_frame, io[3], io[4], st);\n"
     "rt_aov_vertex(RT_KG_NONE, b_frame, io[5], io[6], st);\n"
     "io[7] = rt_aov_records(b_frame);\n"},
};

static char *read_all(FILE *f)
{
    size_t cap = 4096, n = 0;
    char *s = malloc(cap);
    if (!s)
        return NULL;
    size_t k;
    while ((k = fread(s + n, 1, cap - n - 1, f)) > 0) {
        n += k;
        if (n + 1 == cap) {
            char *t = realloc(s, cap *= 2);
            if (!t) {
                free(s);
                return NULL;
            }
            s = t;
        }
    }
    s[n] = '\0';
    return s;
}

static int write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return -1;
    size_t n = strlen(text);
    int ok = fwrite(text, 1, n, f) == n;
    return (fclose(f) == 0 && ok) ? 0 : -1;
}

/* Runs the validator on path; returns its exit status, *log its output (caller frees). */
static int validate(const char *path, char **log)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "'%s' -S comp '%s' 2>&1", RT_GLSLANG, path);
    FILE *p = popen(cmd, "r");
    REQUIRE(p, "cannot run %s", cmd);
    *log = read_all(p);
    int st = pclose(p);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 255;
}

/* Expand root/entry, validate it; returns the validator's status (-1: expansion failed) and the
 * translated log in *tlog. */
static int expand_and_validate(const char *root, const char *entry, const char *out_path,
                               rt_glsl_source *src, char **tlog)
{
    *tlog = NULL;
    if (rt_glsl_expand(root, entry, NULL, src) != RT_OK)
        return -1;
    REQUIRE(write_file(out_path, src->text) == 0, "cannot write %s", out_path);
    char *log = NULL;
    int rc = validate(out_path, &log);
    *tlog = rt_glsl_translate_log(src, log ? log : "");
    free(log);
    return rc;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

static void check_header(const char *dir, const char *header, const glsl_case *c)
{
    char wrapper[8192], wpath[1024], xpath[1024];
    const char *pre = c ? c->pre : "";
    const char *body = c ? c->body : "io[0] = 0u;\n";
    snprintf(wrapper, sizeof wrapper,
             "layout(local_size_x = 1) in;\n"
             "layout(std430, binding = 7) buffer RtCheckIo { uint io[]; };\n"
             "%s#include \"core/kernels/%s\"\n"
             "void main()\n{\n%s}\n",
             pre, header, body);
    int idx = (int)(c ? c - k_cases : 99);
    snprintf(wpath, sizeof wpath, "%s/%s.%d.comp", dir, header, idx);
    snprintf(xpath, sizeof xpath, "%s/%s.%d.expanded.comp", dir, header, idx);
    REQUIRE(write_file(wpath, wrapper) == 0, "cannot write %s", wpath);
    rt_glsl_source src;
    char *tlog = NULL;
    int rc = expand_and_validate(RT_SOURCE_DIR, wpath, xpath, &src, &tlog);
    CHECK(rc == 0, "core/kernels/%s [%s] does not compile as GLSL (%s, expanded text in %s):\n%s",
          header, c ? c->variant : "include only", rc < 0 ? rt_last_error() : "glslangValidator",
          xpath, tlog ? tlog : "");
    if (rc == 0)
        printf("ok  core/kernels/%s [%s]%s\n", header, c ? c->variant : "include only",
               c ? "" : " (no call snippet in tests/test_glsl_kernels.c: declarations checked only)");
    free(tlog);
    rt_glsl_source_free(&src);
}

/* What glslang accepts but a driver rejects, checked on the text: precise on a return type
 * (Mesa: "return type has qualifiers"). */
static void lint_header(const char *header)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/core/kernels/%s", RT_SOURCE_DIR, header);
    FILE *f = fopen(path, "rb");
    REQUIRE(f, "cannot read %s", path);
    char line[4096];
    int n = 0;
    while (fgets(line, sizeof line, f)) {
        n++;
        const char *p = strstr(line, "RT_FN");
        if (!p)
            continue;
        p += 5;
        while (*p == ' ' || *p == '\t')
            p++;
        CHECK(strncmp(p, "RT_PRECISE", 10) != 0,
              "core/kernels/%s:%d: RT_PRECISE on a return type (Mesa rejects it; return a precise local)",
              header, n);
    }
    fclose(f);
}

static void check_headers(const char *dir)
{
    char kdir[1024];
    snprintf(kdir, sizeof kdir, "%s/core/kernels", RT_SOURCE_DIR);
    DIR *d = opendir(kdir);
    REQUIRE(d, "cannot list %s", kdir);
    char *names[256];
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)) && n < 256) {
        size_t len = strlen(e->d_name);
        if (len > 2 && strcmp(e->d_name + len - 2, ".h") == 0)
            names[n++] = strdup(e->d_name);
    }
    closedir(d);
    qsort(names, (size_t)n, sizeof *names, cmp_str);
    CHECK(n >= 5, "expected at least prelude, layout, numeric, intersect, traverse in %s", kdir);
    for (int i = 0; i < n; i++) {
        lint_header(names[i]);
        int found = 0;
        for (size_t k = 0; k < sizeof k_cases / sizeof *k_cases; k++) {
            if (strcmp(k_cases[k].header, names[i]) == 0) {
                check_header(dir, names[i], &k_cases[k]);
                found = 1;
            }
        }
        if (!found)
            check_header(dir, names[i], NULL);
        free(names[i]);
    }
}

/* The expander's own contract, with a broken file the validator must reject at its own line. */
static void check_expander(const char *dir)
{
    char root[1100], sub[1200], path[1300];
    snprintf(root, sizeof root, "%s/neg", dir);
    snprintf(sub, sizeof sub, "%s/inc", root);
    mkdir(root, 0777);
    mkdir(sub, 0777);
    snprintf(path, sizeof path, "%s/entry.comp", root);
    REQUIRE(write_file(path, "layout(local_size_x = 1) in;\n"
                             "#include \"inc/a.h\"\n"
                             "/* #include \"missing.h\" is in a comment and must stay text\n"
                             "#include \"missing.h\" */\n"
                             "#include \"inc/b.h\"\n"
                             "void main() { int x = rt_a() + rt_b(); }\n") == 0, "write");
    snprintf(path, sizeof path, "%s/a.h", sub);
    REQUIRE(write_file(path, "#include \"b.h\"\nint rt_a() { return rt_b(); }\n") == 0, "write");
    snprintf(path, sizeof path, "%s/b.h", sub);
    REQUIRE(write_file(path, "// b.h\n"
                             "int rt_b()\n"
                             "{ return undeclared_name_in_b; }\n") == 0, "write");
    rt_glsl_source src;
    char *tlog = NULL;
    snprintf(path, sizeof path, "%s/entry.expanded.comp", root);
    int rc = expand_and_validate(root, "entry.comp", path, &src, &tlog);
    REQUIRE(rc >= 0, "expansion failed: %s", rt_last_error());
    CHECK(rc != 0, "the validator accepted a broken shader");
    CHECK(tlog && strstr(tlog, "inc/b.h:3"), "error not mapped to inc/b.h:3:\n%s", tlog ? tlog : "");
    CHECK(strncmp(src.text, "#version 450\n#define RT_GLSL 1\n", 31) == 0, "prelude: %.40s", src.text);
    const char *first = strstr(src.text, "int rt_b()");
    CHECK(first && !strstr(first + 1, "int rt_b()"), "b.h must be included exactly once");
    CHECK(src.num_files == 4, "files: prelude, entry, a.h, b.h; got %d", src.num_files);
    CHECK(src.num_files >= 4 && strcmp(src.files[1], "entry.comp") == 0 &&
              strcmp(src.files[3], "inc/b.h") == 0,
          "file names: %s %s", src.num_files > 1 ? src.files[1] : "?", src.num_files > 3 ? src.files[3] : "?");
    free(tlog);

    /* the three drivers' position formats */
    char *t = rt_glsl_translate_log(&src, "ERROR: 3:7: 'x' : undeclared\n"
                                          "1:5(12): error: bad\n2(9) : error C0000: 12:30 is not\n");
    CHECK(t && strcmp(t, "ERROR: inc/b.h:7: 'x' : undeclared\n"
                         "entry.comp:5(12): error: bad\ninc/a.h:9 : error C0000: 12:30 is not\n") == 0,
          "translate: %s", t ? t : "(null)");
    free(t);
    rt_glsl_source_free(&src);

    /* a missing include is an input error naming the file and line */
    snprintf(path, sizeof path, "%s/bad.comp", root);
    REQUIRE(write_file(path, "\n#include \"nowhere.h\"\n") == 0, "write");
    rt_clear_error();
    CHECK(rt_glsl_expand(root, "bad.comp", NULL, &src) == RT_ERR_INPUT, "missing include accepted");
    CHECK(strstr(rt_last_error(), "bad.comp:2") && strstr(rt_last_error(), "nowhere.h"),
          "message: %s", rt_last_error());
}

/* The .comp (shaders/) or .h (core/kernels/) names of one source directory, sorted. */
static int list_dir(const char *sub, const char *ext, char **names, int cap)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", RT_SOURCE_DIR, sub);
    DIR *d = opendir(path);
    REQUIRE(d, "cannot list %s", path);
    int n = 0;
    struct dirent *e;
    size_t el = strlen(ext);
    while ((e = readdir(d)) && n < cap) {
        size_t len = strlen(e->d_name);
        if (len > el && strcmp(e->d_name + len - el, ext) == 0) {
            names[n] = malloc(strlen(sub) + len + 2);
            sprintf(names[n++], "%s/%s", sub, e->d_name);
        }
    }
    closedir(d);
    qsort(names, (size_t)n, sizeof *names, cmp_str);
    return n;
}

static void check_builtin(void)
{
    char *names[512];
    int n = list_dir("core/kernels", ".h", names, 256);
    n += list_dir("shaders", ".comp", names + n, 256);
    qsort(names, (size_t)n, sizeof *names, cmp_str);
    CHECK(n == rt_glsl_embedded_count, "%d files in the tree, %d built in: rebuild (the table is generated at "
                                       "build time from shaders/ and core/kernels/)",
          n, rt_glsl_embedded_count);
    for (int i = 0; i < n && i < rt_glsl_embedded_count; i++) {
        const rt_glsl_file *f = &rt_glsl_embedded[i];
        CHECK(strcmp(names[i], f->path) == 0, "tree file %s, built-in %s", names[i], f->path);
        char path[1024];
        snprintf(path, sizeof path, "%s/%s", RT_SOURCE_DIR, f->path);
        FILE *in = fopen(path, "rb");
        REQUIRE(in, "cannot read %s", path);
        char *text = read_all(in);
        fclose(in);
        CHECK(text && strlen(text) == f->size && strcmp(text, f->text) == 0,
              "%s differs from its built-in copy: rebuild", f->path);
        free(text);
        if (strncmp(f->path, "shaders/", 8) == 0) {
            rt_glsl_source a, b;
            REQUIRE(rt_glsl_expand(NULL, f->path, "#define RT_X 1\n", &a) == RT_OK, "%s", rt_last_error());
            REQUIRE(rt_glsl_expand(RT_SOURCE_DIR, f->path, "#define RT_X 1\n", &b) == RT_OK, "%s", rt_last_error());
            CHECK(strcmp(a.text, b.text) == 0, "%s: built-in expansion differs from the tree's", f->path);
            CHECK(a.num_files == b.num_files && a.num_files >= 2, "%s: %d files built in, %d from the tree",
                  f->path, a.num_files, b.num_files);
            for (int k = 0; k < a.num_files && k < b.num_files; k++)
                CHECK(strcmp(a.files[k], b.files[k]) == 0, "%s: source string %d is %s built in, %s from the tree",
                      f->path, k, a.files[k], b.files[k]);
            rt_glsl_source_free(&a);
            rt_glsl_source_free(&b);
        }
    }
    for (int i = 0; i < n; i++)
        free(names[i]);

    /* paths are normalised as on disk; what is not built in is an input error naming it */
    rt_glsl_source src;
    CHECK(rt_glsl_expand(NULL, "./shaders/../shaders/selftest.comp", NULL, &src) == RT_OK &&
              strcmp(src.files[1], "shaders/selftest.comp") == 0,
          "normalised entry: %s", rt_last_error());
    rt_glsl_source_free(&src);
    const char *bad[] = {"shaders/no_such.comp", "../shaders/selftest.comp", "tests/gl/syntax_error.comp"};
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        rt_clear_error();
        CHECK(rt_glsl_expand(NULL, bad[i], NULL, &src) == RT_ERR_INPUT && strstr(rt_last_error(), "built-in"),
              "%s: %s", bad[i], rt_last_error());
        printf("built in, %s -> %s\n", bad[i], rt_last_error());
    }
    printf("ok  %d built-in sources match the tree\n", rt_glsl_embedded_count);
}

int main(void)
{
    check_builtin();
    REQUIRE(RT_GLSLANG[0] != '\0',
            "glslangValidator was not found at configure time (Debian package glslang-tools, see "
            "tools/setup.sh); the GLSL side of the kernels cannot be checked");
    char dir[1024];
    snprintf(dir, sizeof dir, "%s/glsl_check", RT_BINARY_DIR);
    REQUIRE(mkdir(dir, 0777) == 0 || errno == EEXIST, "cannot create %s", dir);
    check_expander(dir);
    check_headers(dir);
    return rt_test_finish("test_glsl_kernels");
}
