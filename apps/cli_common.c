/* cli_common.c - shared pieces of the ropetrace subcommands (see rt_cli.h). */
#include "rt_cli.h"
#include "io/rt_io.h"
#include "core/rt_anim.h"
#include "core/rt_frame.h"
#ifdef RT_HAVE_GL
#include "backend_gl/rt_gl.h"
#include "backend_gl/rt_glsl_source.h"
#endif
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

void rt_cli_opts_init(rt_cli_opts *o, const char *cmd)
{
    memset(o, 0, sizeof *o);
    o->cmd = cmd;
    o->threads = rt_cli_default_threads();
    /* ploc: SAH within 1.05x of Embree MEDIUM at under 2x binned's build time, and the tie rule
     * makes every hit (so every image) the same for every builder (README, Decisions) */
    o->accel.build.builder = RT_BUILDER_PLOC;
    o->accel.flatten = RT_FLATTEN_AUTO;
    o->accel.rope_order = RT_ROPE_DIRECTION;
}

void rt_cli_default_rope_order(rt_cli_opts *o, int gl)
{
    if (!o->rope_order_set)
        o->accel.rope_order = gl ? RT_ROPE_FIXED : RT_ROPE_DIRECTION;
}

int rt_cli_default_threads(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : (n > 256 ? 256 : (int)n);
}

double rt_cli_now_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e6 + (double)ts.tv_nsec * 1e-3;
}

int rt_cli_usage(const char *cmd, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (cmd)
        fprintf(stderr, "ropetrace: %s: %s (see 'ropetrace help %s')\n", cmd, msg, cmd);
    else
        fprintf(stderr, "ropetrace: %s (see 'ropetrace --help')\n", msg);
    return RT_EXIT_USAGE;
}

int rt_cli_fail(rt_status st)
{
    const char *msg = rt_last_error();
    fprintf(stderr, "ropetrace: %s\n", msg && *msg ? msg : "failed (no message recorded)");
    return st == RT_ERR_INPUT ? RT_EXIT_USAGE : RT_EXIT_RUNTIME;
}

int rt_cli_parse_uint(const char *cmd, const char *what, const char *s, unsigned long lo,
                      unsigned long hi, unsigned long *out)
{
    char *end = NULL;
    errno = 0;
    if (!s || !*s || *s == '-' || *s == '+') {
        rt_cli_usage(cmd, "%s: '%s' is not a non-negative integer", what, s ? s : "");
        return -1;
    }
    unsigned long v = strtoul(s, &end, 10);
    if (errno || *end) {
        rt_cli_usage(cmd, "%s: '%s' is not a non-negative integer", what, s);
        return -1;
    }
    if (v < lo || v > hi) {
        rt_cli_usage(cmd, "%s: %lu is outside [%lu, %lu]", what, v, lo, hi);
        return -1;
    }
    *out = v;
    return 0;
}

int rt_cli_parse_pixel(const char *cmd, const char *s, unsigned long *x, unsigned long *y)
{
    const char *comma = strchr(s, ',');
    char buf[64];
    size_t n = comma ? (size_t)(comma - s) : 0;
    if (!comma || n == 0 || n >= sizeof buf || !isdigit((unsigned char)s[0]) ||
        !isdigit((unsigned char)comma[1]))
        return rt_cli_usage(cmd, "--pixel: '%s' is not X,Y", s);
    memcpy(buf, s, n);
    buf[n] = 0;
    if (rt_cli_parse_uint(cmd, "--pixel X", buf, 0, RT_FRAME_MAX_SIZE, x) ||
        rt_cli_parse_uint(cmd, "--pixel Y", comma + 1, 0, RT_FRAME_MAX_SIZE, y))
        return RT_EXIT_USAGE;
    return 0;
}

int rt_cli_parse_size(const char *cmd, const char *s, int *w, int *h)
{
    char buf[64];
    const char *x = strchr(s, 'x');
    if (!x || (size_t)(x - s) >= sizeof buf) {
        rt_cli_usage(cmd, "--size: '%s' is not WxH", s);
        return -1;
    }
    memcpy(buf, s, (size_t)(x - s));
    buf[x - s] = '\0';
    unsigned long a, b;
    if (rt_cli_parse_uint(cmd, "--size width", buf, 1, 16384, &a) ||
        rt_cli_parse_uint(cmd, "--size height", x + 1, 1, 16384, &b))
        return -1;
    *w = (int)a;
    *h = (int)b;
    return 0;
}

/* A common, accel or GL option: 1 if handled, 0 if not ours, -1 on a bad value (message
 * printed). */
static int common_option(rt_cli_opts *o, int c, const char *arg)
{
    unsigned long v;
    switch (c) {
    case RT_OPT_HELP:
        o->help = 1;
        return 1;
    case RT_OPT_QUIET:
        o->quiet = 1;
        return 1;
    case RT_OPT_THREADS:
        if (rt_cli_parse_uint(o->cmd, "--threads", arg, 1, 256, &v))
            return -1;
        o->threads = (int)v;
        o->threads_set = 1;
        return 1;
    case RT_OPT_BUILDER:
        if (strcmp(arg, "naive") == 0)
            o->accel.build.builder = RT_BUILDER_NAIVE;
        else if (strcmp(arg, "binned") == 0)
            o->accel.build.builder = RT_BUILDER_BINNED;
        else if (strcmp(arg, "ploc") == 0)
            o->accel.build.builder = RT_BUILDER_PLOC;
        else {
            rt_cli_usage(o->cmd, "--builder: '%s' is not naive, binned or ploc", arg);
            return -1;
        }
        return 1;
    case RT_OPT_BIN_BITS:
        if (rt_cli_parse_uint(o->cmd, "--bin-bits", arg, 0, RT_MORTON_BITS, &v))
            return -1;
        o->accel.build.bin_bits = (uint32_t)v;
        return 1;
    case RT_OPT_BIN_CAP:
        if (rt_cli_parse_uint(o->cmd, "--bin-cap", arg, 0, UINT32_MAX, &v))
            return -1;
        o->accel.build.bin_cap = (uint32_t)v;
        return 1;
    case RT_OPT_FLATTEN:
        o->accel.flatten = RT_FLATTEN_ON;
        return 1;
    case RT_OPT_MAX_LEAF:
        if (rt_cli_parse_uint(o->cmd, "--max-leaf", arg, 1, RT_LEAF_MAX_COUNT, &v))
            return -1;
        o->accel.build.max_leaf = (uint32_t)v;
        return 1;
    case RT_OPT_PLOC_RADIUS:
        if (rt_cli_parse_uint(o->cmd, "--ploc-radius", arg, 0, RT_PLOC_RADIUS_MAX, &v))
            return -1;
        o->accel.build.ploc_radius = (uint32_t)v;
        return 1;
    case RT_OPT_ROPE_ORDER:
        o->rope_order_set = 1;
        if (strcmp(arg, "direction") == 0)
            o->accel.rope_order = RT_ROPE_DIRECTION;
        else if (strcmp(arg, "fixed") == 0)
            o->accel.rope_order = RT_ROPE_FIXED;
        else if (strcmp(arg, "area") == 0)
            o->accel.rope_order = RT_ROPE_AREA;
        else {
            rt_cli_usage(o->cmd, "--rope-order: '%s' is not direction, fixed or area", arg);
            return -1;
        }
        return 1;
    case RT_OPT_GL_PLATFORM: {
#ifdef RT_HAVE_GL
        rt_gl_platform p;
        if (rt_gl_platform_parse(arg, &p) != RT_OK) {
            rt_cli_usage(o->cmd, "--gl-platform: '%s' is neither osmesa nor egl", arg);
            return -1;
        }
        o->gl_platform = (int)p;
        return 1;
#else
        rt_cli_usage(o->cmd, "--gl-platform '%s': this build has no GL backend", arg);
        return -1;
#endif
    }
    case RT_OPT_SHADER_DIR:
        o->shader_dir = arg;
        return 1;
    case RT_OPT_TIME: {
        char *end = NULL;
        double t = strtod(arg, &end);
        if (!*arg || *end || !isfinite(t)) {
            rt_cli_usage(o->cmd, "--time: '%s' is not a finite number of seconds", arg);
            return -1;
        }
        o->time = t;
        o->time_set = 1;
        return 1;
    }
    case RT_OPT_ANIMATION: {
        if (strcmp(arg, "-1") == 0)
            o->animation = -1;
        else if (rt_cli_parse_uint(o->cmd, "--animation", arg, 0, INT32_MAX, &v))
            return -1;
        else
            o->animation = (long)v;
        o->animation_set = 1;
        return 1;
    }
    default:
        return 0;
    }
}

int rt_cli_next_option(rt_cli_opts *o, int argc, char **argv, const char *shortopts,
                       const struct option *longopts)
{
    for (;;) {
        int c = getopt_long(argc, argv, shortopts, longopts, NULL);
        if (c == '?' || c == ':') {
            const char *arg = optind > 0 ? argv[optind - 1] : "?";
            if (c == ':')
                rt_cli_usage(o->cmd, "option '%s' needs a value", arg);
            else
                rt_cli_usage(o->cmd, "unknown option '%s'", arg);
            return RT_OPT_BAD;
        }
        int r = c == -1 ? 0 : common_option(o, c, optarg);
        if (r < 0)
            return RT_OPT_BAD;
        if (r == 0)
            return c;
    }
}

int rt_cli_choose_shaders(const rt_cli_opts *o)
{
#ifdef RT_HAVE_GL
    rt_set_quiet(o->quiet);
    rt_status st = rt_glsl_choose_sources(o->shader_dir);
    return st == RT_OK ? 0 : rt_cli_fail(st);
#else
    (void)o;
    return 0;
#endif
}

int rt_cli_scene_arg(const rt_cli_opts *o, int argc, char **argv, const char **path)
{
    if (optind != argc - 1)
        return rt_cli_usage(o->cmd, optind >= argc ? "no SCENE given" : "more than one SCENE given");
    *path = argv[optind];
    return rt_cli_anim_check(o);
}

int rt_cli_anim_check(const rt_cli_opts *o)
{
    if (o->animation_set && !o->time_set && !o->sequence)
        return rt_cli_usage(o->cmd, "--animation needs --time (or render --frames)");
    return 0;
}

int32_t rt_cli_animation(const rt_cli_opts *o, const rt_scene *scene)
{
    return !o->animation_set && scene->num_animations == 0 ? -1 : (int32_t)o->animation;
}

rt_status rt_cli_load_scene(const rt_cli_opts *o, const char *path, rt_scene **out)
{
    rt_set_quiet(o->quiet);
    *out = NULL;
    rt_clear_error();
    rt_status st = rt_scene_load(path, out);
    if (st != RT_OK || !o->time_set)
        return st;
    st = rt_anim_pose(*out, rt_cli_animation(o, *out), o->time);
    if (st != RT_OK) {
        rt_scene_release(*out);
        *out = NULL;
    }
    return st;
}

rt_status rt_cli_load_accel(const rt_cli_opts *o, const char *path, rt_scene **scene,
                            rt_accel **accel, rt_render_data **rdata, double ms[3])
{
    double t0 = rt_cli_now_us();
    rt_status st = rt_cli_load_scene(o, path, scene);
    double t1 = rt_cli_now_us();
    if (st == RT_OK)
        st = rt_accel_build(*scene, &o->accel, accel);
    double t2 = rt_cli_now_us();
    if (st == RT_OK && rdata)
        st = rt_render_data_build(*scene, *accel, rdata);
    double t3 = rt_cli_now_us();
    if (ms) {
        ms[0] = (t1 - t0) * 1e-3;
        ms[1] = (t2 - t1) * 1e-3;
        ms[2] = (t3 - t2) * 1e-3;
    }
    return st;
}

/* ------------------------------------------------------------------------------------ JSON */
void rt_json_printf(rt_json *j, const char *fmt, ...)
{
    if (j->oom)
        return;
    for (;;) {
        size_t room = j->cap - j->len;
        va_list ap;
        va_start(ap, fmt);
        int n = vsnprintf(j->buf ? j->buf + j->len : NULL, j->buf ? room : 0, fmt, ap);
        va_end(ap);
        if (n < 0) {
            j->oom = 1;
            return;
        }
        if (j->buf && (size_t)n < room) {
            j->len += (size_t)n;
            return;
        }
        size_t cap = j->cap ? j->cap : 256;
        while (cap < j->len + (size_t)n + 1)
            cap *= 2;
        char *b = realloc(j->buf, cap);
        if (!b) {
            j->oom = 1;
            return;
        }
        j->buf = b;
        j->cap = cap;
    }
}

void rt_json_string(rt_json *j, const char *s)
{
    rt_json_printf(j, "\"");
    for (const unsigned char *p = (const unsigned char *)(s ? s : ""); *p; ++p) {
        if (*p == '"' || *p == '\\')
            rt_json_printf(j, "\\%c", *p);
        else if (*p < 0x20)
            rt_json_printf(j, "\\u%04x", *p);
        else
            rt_json_printf(j, "%c", *p);
    }
    rt_json_printf(j, "\"");
}

void rt_json_free(rt_json *j)
{
    free(j->buf);
    memset(j, 0, sizeof *j);
}

static const char *cpu_model(void)
{
    static char model[256];
    if (model[0])
        return model;
    snprintf(model, sizeof model, "unknown");
    FILE *f = fopen("/proc/cpuinfo", "r");
    if (!f)
        return model;
    char line[512];
    while (fgets(line, sizeof line, f)) {
        if (strncmp(line, "model name", 10) != 0)
            continue;
        const char *c = strchr(line, ':');
        if (!c)
            continue;
        ++c;
        while (*c == ' ' || *c == '\t')
            ++c;
        snprintf(model, sizeof model, "%s", c);
        model[strcspn(model, "\r\n")] = '\0';
        break;
    }
    fclose(f);
    return model;
}

#ifndef RT_VERSION
#define RT_VERSION "unknown"
#endif
#ifndef RT_GIT_COMMIT
#define RT_GIT_COMMIT "unknown"
#endif

void rt_json_run_record(rt_json *j, const char *command, int threads, const rt_json *config)
{
    rt_json_printf(j, "\"run\": {\"program\": \"ropetrace\", \"version\": ");
    rt_json_string(j, RT_VERSION);
    rt_json_printf(j, ", \"commit\": ");
    rt_json_string(j, RT_GIT_COMMIT);
    rt_json_printf(j, ", \"command\": ");
    rt_json_string(j, command);
    rt_json_printf(j, ", \"cpu\": ");
    rt_json_string(j, cpu_model());
#ifdef RT_HAVE_GL
    /* The kernels this build was compiled from (C and built-in GLSL alike), and a tree that
     * replaced the latter. */
    rt_json_printf(j, ", \"kernel_sources_fnv64\": \"%016llx\"", (unsigned long long)rt_glsl_sources_hash());
    const char *origin = NULL, *dir = rt_glsl_sources_dir(&origin);
    if (dir) {
        rt_json_printf(j, ", \"shader_dir\": ");
        rt_json_string(j, dir);
    }
#endif
    rt_json_printf(j, ", \"cpus_online\": %d, \"threads\": %d, \"configuration\": %s}",
                   rt_cli_default_threads(), threads, config->oom ? "{}" : config->buf);
}

/* ---------------------------------------------------------------------------- atomic files */
static char *rt_strdup(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d)
        memcpy(d, s, n);
    return d;
}

rt_status rt_cli_check_output(const char *path)
{
    struct stat sb;
    if (!*path)
        return rt_fail(RT_ERR_INPUT, "an output path is empty");
    if (stat(path, &sb) == 0 && S_ISDIR(sb.st_mode))
        return rt_fail(RT_ERR_INPUT, "%s: is a directory, not an output file", path);
    const char *slash = strrchr(path, '/');
    char *dir = slash ? malloc((size_t)(slash - path) + 2) : NULL;
    if (slash && !dir)
        return rt_fail(RT_ERR_RUNTIME, "%s: out of memory", path);
    if (dir) {
        size_t n = slash == path ? 1 : (size_t)(slash - path); /* "/x" lives in "/" */
        memcpy(dir, path, n);
        dir[n] = '\0';
    }
    const char *d = dir ? dir : ".";
    rt_status st = RT_OK;
    if (stat(d, &sb) != 0)
        st = rt_fail(RT_ERR_INPUT, "%s: directory '%s' does not exist", path, d);
    else if (!S_ISDIR(sb.st_mode))
        st = rt_fail(RT_ERR_INPUT, "%s: '%s' is not a directory", path, d);
    else if (access(d, W_OK | X_OK) != 0)
        st = rt_fail(RT_ERR_INPUT, "%s: directory '%s' is not writable", path, d);
    free(dir);
    return st;
}

rt_status rt_atomic_open(rt_atomic_file *af, const char *path)
{
    memset(af, 0, sizeof *af);
    size_t n = strlen(path);
    af->path = rt_strdup(path);
    af->tmp = malloc(n + 16);
    if (!af->path || !af->tmp) {
        rt_atomic_abort(af);
        return rt_fail(RT_ERR_RUNTIME, "%s: out of memory", path);
    }
    /* same directory as the target, so rename() cannot cross file systems */
    snprintf(af->tmp, n + 16, "%s.tmp.XXXXXX", path);
    int fd = mkstemp(af->tmp);
    if (fd < 0) {
        rt_status st = rt_fail(RT_ERR_RUNTIME, "%s: cannot create a temporary file: %s", path,
                               strerror(errno));
        rt_atomic_abort(af);
        return st;
    }
    af->created = 1;
    fchmod(fd, 0644);
    af->f = fdopen(fd, "wb");
    if (!af->f) {
        close(fd);
        rt_status st = rt_fail(RT_ERR_RUNTIME, "%s: %s", path, strerror(errno));
        rt_atomic_abort(af);
        return st;
    }
    return RT_OK;
}

rt_status rt_atomic_write(rt_atomic_file *af, const void *data, size_t size)
{
    if (size && fwrite(data, 1, size, af->f) != size) {
        rt_status st = rt_fail(RT_ERR_RUNTIME, "%s: write failed: %s", af->path, strerror(errno));
        rt_atomic_abort(af);
        return st;
    }
    return RT_OK;
}

rt_status rt_atomic_commit(rt_atomic_file *af)
{
    int bad = ferror(af->f);
    int err = errno;
    if (fclose(af->f) != 0 && !bad) {
        bad = 1;
        err = errno;
    }
    af->f = NULL;
    if (bad) {
        rt_status st = rt_fail(RT_ERR_RUNTIME, "%s: write failed: %s", af->path, strerror(err));
        rt_atomic_abort(af);
        return st;
    }
    if (rename(af->tmp, af->path) != 0) {
        rt_status st = rt_fail(RT_ERR_RUNTIME, "%s: cannot rename the temporary file into place: %s",
                               af->path, strerror(errno));
        rt_atomic_abort(af);
        return st;
    }
    free(af->tmp);
    free(af->path);
    memset(af, 0, sizeof *af);
    return RT_OK;
}

void rt_atomic_abort(rt_atomic_file *af)
{
    if (af->f)
        fclose(af->f);
    if (af->created)
        unlink(af->tmp);
    free(af->tmp);
    free(af->path);
    memset(af, 0, sizeof *af);
}

rt_status rt_write_file_atomic(const char *path, const void *data, size_t size)
{
    rt_atomic_file af;
    rt_status st = rt_atomic_open(&af, path);
    if (st == RT_OK)
        st = rt_atomic_write(&af, data, size);
    return st == RT_OK ? rt_atomic_commit(&af) : st;
}

/* ------------------------------------------------------------------------- binary records */
void rt_store_u32le(unsigned char *p, uint32_t u)
{
    p[0] = (unsigned char)u;
    p[1] = (unsigned char)(u >> 8);
    p[2] = (unsigned char)(u >> 16);
    p[3] = (unsigned char)(u >> 24);
}

void rt_store_f32le(unsigned char *p, float f)
{
    uint32_t u;
    memcpy(&u, &f, 4);
    rt_store_u32le(p, u);
}

float rt_load_f32le(const unsigned char *p)
{
    uint32_t u = (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
    float f;
    memcpy(&f, &u, 4);
    return f;
}

/* ------------------------------------------------------------------------------- threading */
typedef struct rt_pfor {
    size_t n, chunk;
    atomic_size_t next;
    rt_range_fn fn;
    void *arg;
} rt_pfor;

typedef struct rt_pfor_worker {
    rt_pfor *job;
    int id;
} rt_pfor_worker;

static void *rt_pfor_main(void *p)
{
    rt_pfor_worker *w = p;
    rt_pfor *job = w->job;
    for (;;) {
        size_t b = atomic_fetch_add(&job->next, job->chunk);
        if (b >= job->n)
            break;
        size_t e = b + job->chunk < job->n ? b + job->chunk : job->n;
        job->fn(job->arg, b, e, w->id);
    }
    return NULL;
}

rt_status rt_parallel_for(size_t n, size_t chunk, int threads, rt_range_fn fn, void *arg)
{
    rt_pfor job;
    job.n = n;
    job.chunk = chunk ? chunk : 1;
    atomic_init(&job.next, 0);
    job.fn = fn;
    job.arg = arg;
    if (threads < 1)
        threads = 1;
    pthread_t tid[256];
    rt_pfor_worker w[256];
    int started = 0;
    for (int i = 1; i < threads && i < 256; ++i) {
        w[i].job = &job;
        w[i].id = i;
        if (pthread_create(&tid[i], NULL, rt_pfor_main, &w[i]) != 0)
            break;
        started = i;
    }
    w[0].job = &job;
    w[0].id = 0;
    rt_pfor_main(&w[0]); /* the calling thread works too; failed starts just mean fewer workers */
    for (int i = 1; i <= started; ++i)
        pthread_join(tid[i], NULL);
    return RT_OK;
}
