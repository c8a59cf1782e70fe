/* pixel_from.c - `pixel --from F.exr` (rt_pixel_cli.h): render's EXR header carries its
 * configuration as JSON (ropetrace.configuration, cmd_render.c); the options that set the frame
 * and the tree are read back from it and put before the command line's own (so those override),
 * the recorded scene after them, and --compare F.exr is implied. Not recorded there, so not
 * restored: a --fov given to render (the camera records the field of view in degrees converted
 * from the float radians, which need not convert back to the same float) and --bin-bits,
 * --bin-cap, --ploc-radius. */
#include "rt_pixel_cli.h"
#ifdef RT_HAVE_EXR
#include "io/rt_exr.h"
#include <stdlib.h>
#include <string.h>

/* The value after "key": in the configuration. Its keys are unique (the camera object's differ
 * from the top level's) and no string value holds a quoted key, so a plain search finds each. */
static const char *json_at(const char *j, const char *key)
{
    char pat[64];
    snprintf(pat, sizeof pat, "\"%s\": ", key);
    const char *v = strstr(j, pat);
    return v ? v + strlen(pat) : NULL;
}

static int json_num(const char *j, const char *key, double *out)
{
    const char *v = json_at(j, key);
    char *end = NULL;
    if (!v)
        return 0;
    *out = strtod(v, &end);
    return end != v;
}

/* "[a, b, c]" as "a,b,c" */
static int json_vec3(const char *j, const char *key, char *out, size_t size)
{
    const char *v = json_at(j, key);
    double a[3];
    if (!v || *v != '[' || sscanf(v, "[%lf, %lf, %lf]", &a[0], &a[1], &a[2]) != 3)
        return 0;
    snprintf(out, size, "%.17g,%.17g,%.17g", a[0], a[1], a[2]);
    return 1;
}

static int json_str(const char *j, const char *key, char *out, size_t size)
{
    const char *v = json_at(j, key);
    if (!v || *v != '"')
        return 0;
    size_t n = 0;
    for (++v; *v && *v != '"' && n + 1 < size; ++v) {
        if (*v == '\\' && v[1])
            ++v;
        out[n++] = *v;
    }
    out[n] = 0;
    return *v == '"';
}

/* argv and the strings it points to, freed as one block by rt_pixel_from_free */
typedef struct from_args {
    char **argv;
    int argc;
    char pool[8192];
    size_t used;
} from_args;

static void from_push(from_args *a, const char *s)
{
    size_t n = strlen(s) + 1;
    if (a->used + n > sizeof a->pool)
        return; /* cannot happen: a few short options */
    memcpy(a->pool + a->used, s, n);
    a->argv[a->argc++] = a->pool + a->used;
    a->used += n;
}

static void from_opt(from_args *a, const char *opt, const char *fmt, double v)
{
    char buf[64];
    from_push(a, opt);
    snprintf(buf, sizeof buf, fmt, v);
    from_push(a, buf);
}

/* argv with --from F replaced by the recorded options, --compare F and the recorded scene. */
static rt_status from_exr(const char *path, int argc, char **argv, from_args *a)
{
    char *j = NULL;
    if (rt_exr_read_attr(path, "ropetrace.configuration", &j) != RT_OK) {
        char why[512]; /* rt_fail overwrites the message it would format */
        snprintf(why, sizeof why, "%s", rt_last_error());
        return rt_fail(RT_ERR_INPUT, "--from %s", why); /* a bad input file: exit 2 */
    }
    if (!j)
        return rt_fail(RT_ERR_INPUT, "%s: no ropetrace.configuration in its header (not written by render)", path);
    char scene[4096], buf[256], eye[160], target[160], up[160];
    double w, h, v;
    if (!json_str(j, "scene", scene, sizeof scene) || !json_num(j, "width", &w) || !json_num(j, "height", &h)) {
        free(j);
        return rt_fail(RT_ERR_INPUT, "%s: its ropetrace.configuration has no scene or size", path);
    }
    from_push(a, argv[0]);
    snprintf(buf, sizeof buf, "%.0fx%.0f", w, h);
    from_push(a, "--size");
    from_push(a, buf);
    if (json_num(j, "spp", &v))
        from_opt(a, "--spp", "%.0f", v);
    if (json_num(j, "bounces", &v))
        from_opt(a, "--bounces", "%.0f", v);
    if (json_num(j, "indirect_scale", &v)) {
        from_opt(a, "--indirect-scale", "%.0f", v);
        if (v == 2.0 && json_str(j, "upsample", buf, sizeof buf)) {
            from_push(a, "--upsample");
            from_push(a, buf);
        }
    }
    if (json_num(j, "seed", &v))
        from_opt(a, "--seed", "%.0f", v);
    if (json_num(j, "env_defaulted", &v) && v == 0.0 && json_vec3(j, "env", buf, sizeof buf)) {
        from_push(a, "--env");
        from_push(a, buf);
    }
    const char *nee = json_at(j, "nee");
    if (nee && !strncmp(nee, "true", 4))
        from_push(a, "--nee");
    if (json_str(j, "source", buf, sizeof buf)) {
        if (!strcmp(buf, "file") && json_num(j, "index", &v)) {
            from_opt(a, "--camera", "%.0f", v);
        } else if (!strcmp(buf, "cli") && json_vec3(j, "eye", eye, sizeof eye) &&
                   json_vec3(j, "target", target, sizeof target) && json_vec3(j, "up", up, sizeof up)) {
            from_push(a, "--eye");
            from_push(a, eye);
            from_push(a, "--target");
            from_push(a, target);
            from_push(a, "--up");
            from_push(a, up);
        }
    }
    if (json_num(j, "time", &v))
        from_opt(a, "--time", "%.17g", v);
    if (json_num(j, "animation", &v))
        from_opt(a, "--animation", "%.0f", v);
    if (json_str(j, "builder", buf, sizeof buf)) {
        from_push(a, "--builder");
        from_push(a, buf);
    }
    if (json_num(j, "max_leaf", &v))
        from_opt(a, "--max-leaf", "%.0f", v);
    if (json_num(j, "flatten", &v) && v != 0.0)
        from_push(a, "--flatten");
    free(j);
    int compare = 0;
    for (int i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--from")) {
            ++i;
            continue;
        }
        if (!strncmp(argv[i], "--from=", 7))
            continue;
        compare |= !strcmp(argv[i], "--compare") || !strncmp(argv[i], "--compare=", 10) ||
                   !strcmp(argv[i], "--backend=both") || (!strcmp(argv[i], "--backend") && i + 1 < argc &&
                                                          !strcmp(argv[i + 1], "both"));
        a->argv[a->argc++] = argv[i];
    }
    if (!compare) {
        from_push(a, "--compare");
        from_push(a, path);
    }
    from_push(a, scene);
    a->argv[a->argc] = NULL;
    return RT_OK;
}

/* The value of --from F or --from=F, or NULL. */
const char *rt_pixel_from_path(int argc, char **argv)
{
    for (int i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--from"))
            return i + 1 < argc ? argv[i + 1] : "";
        if (!strncmp(argv[i], "--from=", 7))
            return argv[i] + 7;
    }
    return NULL;
}

rt_status rt_pixel_from_exr(const char *path, int argc, char **argv, int *out_argc, char ***out_argv)
{
    *out_argc = 0;
    *out_argv = NULL;
    /* the recorded options (at most 37 words with argv[0], the scene and NULL) and the command
     * line's */
    from_args *a = calloc(1, sizeof *a + ((size_t)argc + 48) * sizeof(char *));
    if (!a)
        return rt_fail(RT_ERR_RUNTIME, "pixel: out of memory");
    a->argv = (char **)(a + 1);
    rt_status st = from_exr(path, argc, argv, a);
    if (st != RT_OK) {
        free(a);
        return st;
    }
    *out_argc = a->argc;
    *out_argv = a->argv;
    return RT_OK;
}

void rt_pixel_from_free(char **argv)
{
    if (argv)
        free((from_args *)argv - 1);
}
#endif
