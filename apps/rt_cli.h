/* rt_cli.h - what every ropetrace subcommand shares: exit codes, option parsing helpers, scene
 * loading, the JSON run record, and files written through a temporary name and a rename. */
#ifndef RT_CLI_H
#define RT_CLI_H
#include <stdio.h>
#include <stddef.h>
#include <stdint.h>
#include <getopt.h>
#include "core/rt_error.h"
#include "core/rt_scene.h"
#include "core/rt_accel.h"
#include "core/rt_render_data.h"

/* exit codes: the contract of every subcommand */
#define RT_EXIT_OK 0
#define RT_EXIT_RUNTIME 1
#define RT_EXIT_USAGE 2

typedef int (*rt_cmd_fn)(int argc, char **argv);
typedef struct rt_cmd {
    const char *name;
    const char *summary;
    rt_cmd_fn run;
    void (*help)(FILE *out);
} rt_cmd;

int rt_cmd_bvh(int argc, char **argv);
int rt_cmd_rays(int argc, char **argv);
int rt_cmd_triangles(int argc, char **argv);
int rt_cmd_depth(int argc, char **argv);
void rt_help_bvh(FILE *out);
void rt_help_rays(FILE *out);
void rt_help_triangles(FILE *out);
void rt_help_depth(FILE *out);

/* Long-option codes shared by the subcommands (above any short option character). */
enum {
    RT_OPT_HELP = 'h',
    RT_OPT_THREADS = 1000,
    RT_OPT_QUIET,
    RT_OPT_BUILDER,
    RT_OPT_BIN_BITS,
    RT_OPT_BIN_CAP,
    RT_OPT_FLATTEN,
    RT_OPT_MAX_LEAF,
    RT_OPT_PLOC_RADIUS,
    RT_OPT_ROPE_ORDER,
    RT_OPT_GL_PLATFORM,
    RT_OPT_SHADER_DIR,
    RT_OPT_CAMERA,
    RT_OPT_EYE,
    RT_OPT_TARGET,
    RT_OPT_UP,
    RT_OPT_FOV,
    RT_OPT_TIME,
    RT_OPT_ANIMATION,
    RT_OPT_BAD, /* rt_cli_next_option: a bad option or value, the message printed */
    RT_OPT_FIRST_LOCAL /* subcommands number their own options from here */
};
#define RT_CLI_COMMON_OPTIONS                                                                   \
    {"help", no_argument, 0, RT_OPT_HELP}, {"threads", required_argument, 0, RT_OPT_THREADS},  \
        {"quiet", no_argument, 0, RT_OPT_QUIET}
#define RT_CLI_ACCEL_OPTIONS                                                                    \
    {"builder", required_argument, 0, RT_OPT_BUILDER},                                         \
        {"bin-bits", required_argument, 0, RT_OPT_BIN_BITS},                                   \
        {"bin-cap", required_argument, 0, RT_OPT_BIN_CAP},                                     \
        {"flatten", no_argument, 0, RT_OPT_FLATTEN},                                           \
        {"max-leaf", required_argument, 0, RT_OPT_MAX_LEAF},                                   \
        {"ploc-radius", required_argument, 0, RT_OPT_PLOC_RADIUS},                             \
        {"rope-order", required_argument, 0, RT_OPT_ROPE_ORDER}
#define RT_CLI_ANIM_OPTIONS                                                                     \
    {"time", required_argument, 0, RT_OPT_TIME}, {"animation", required_argument, 0, RT_OPT_ANIMATION}
#define RT_CLI_ANIM_HELP                                                                        \
    "  --time T          pose the glTF nodes at T seconds of the file's own timeline\n"        \
    "                    (translation/rotation/scale/weights channels, skins, morph targets)\n" \
    "  --animation K     which of the file's animations --time (render: --frames) plays\n"     \
    "                    (default 0; -1: none)\n"
#define RT_CLI_GL_OPTION                                                                        \
    {"gl-platform", required_argument, 0, RT_OPT_GL_PLATFORM},                                 \
        {"shader-dir", required_argument, 0, RT_OPT_SHADER_DIR}
#define RT_CLI_SHADER_DIR_HELP                                                                  \
    "  --shader-dir DIR  gl: compile shaders/ and core/kernels/ of the source tree DIR, not\n"   \
    "                    the copies built into this binary (live editing; also $RT_SHADER_DIR;\n" \
    "                    warns, and the C side stays this build's)\n"
#define RT_CLI_COMMON_HELP                                                                      \
    "  --threads N       worker threads (default: the number of online CPUs)\n"                 \
    "  --quiet           no warnings\n"                                                         \
    "  -h, --help        this text\n"
/* For commands on which --threads has no effect (they refuse it). */
#define RT_CLI_BASIC_HELP                                                                       \
    "  --quiet           no warnings\n"                                                         \
    "  -h, --help        this text\n"
#define RT_CLI_ACCEL_HELP                                                                       \
    "  --builder B       naive | binned | ploc (default ploc: Meister & Bittner's clustering\n" \
    "                    by merged-box area with an SAH top; naive, binned: the paper's)\n"     \
    "  --max-leaf N      leaves of up to N triangles, 1..15, by SAH (default 1 for naive and\n"  \
    "                    binned, the paper's trees; 4 for ploc)\n"                              \
    "  --ploc-radius N   ploc's search radius in Morton order, 0..64 (0 = the default, 16)\n"    \
    "  --bin-bits N      Morton prefix bits that define a bin (0 = the builder's default)\n"    \
    "  --bin-cap N       largest bin before it is split (0 = the builder's default)\n"          \
    "  --flatten         one single-level tree over world-space triangles\n"                 \
    "  --rope-order O    the node order traversal walks: direction (default on the cpu: six\n" \
    "                    copies of the nodes, near child first along each major axis and sign,\n" \
    "                    picked per ray) | fixed (default on gl: the builder's) | area\n"     \
    "                    (larger child first); hits are the same in every order\n"

#define RT_CLI_CAMERA_OPTIONS                                                                   \
    {"camera", required_argument, 0, RT_OPT_CAMERA}, {"eye", required_argument, 0, RT_OPT_EYE}, \
        {"target", required_argument, 0, RT_OPT_TARGET},                                       \
        {"up", required_argument, 0, RT_OPT_UP}, {"fov", required_argument, 0, RT_OPT_FOV}
#define RT_CLI_CAMERA_HELP                                                                      \
    "  --camera K            glTF camera K (index into the file's cameras, placed by the\n"     \
    "                        first node that refers to it); default: the first camera\n"        \
    "                        node in depth-first order, else the default framing (the\n"        \
    "                        scene's bounds fit to the image, seen from front-right-above)\n"   \
    "  --eye X,Y,Z           camera position; needs --target, replaces the file's camera\n"     \
    "  --target X,Y,Z        the point looked at\n"                                             \
    "  --up X,Y,Z            up direction with --eye/--target (default 0,1,0)\n"                \
    "  --fov DEG             vertical field of view, 0 < DEG < 180 (default: the camera's;\n"   \
    "                        45 for --eye/--target and the default framing)\n"

/* Options every subcommand has, and the acceleration structure settings. */
typedef struct rt_cli_opts {
    const char *cmd;     /* subcommand name, for messages */
    int threads;
    int threads_set; /* --threads given */
    int quiet;
    int help;
    rt_accel_desc accel;
    int rope_order_set; /* --rope-order given (else the backend's default: rt_cli_default_rope_order) */
    int gl_platform; /* rt_gl_platform of --gl-platform; 0: the backend's default */
    const char *shader_dir; /* --shader-dir; NULL: $RT_SHADER_DIR, else the built-in sources */
    int time_set;        /* --time given: the scene is posed (rt_anim.h) after loading */
    double time;
    int animation_set;
    long animation;      /* --animation; -1 poses no node */
    int sequence;        /* render --frames: the command poses every frame itself */
} rt_cli_opts;

void rt_cli_opts_init(rt_cli_opts *o, const char *cmd);
/* Without --rope-order: direction on the CPU (6 copies of the nodes; 2CylinderEngine's issue-10
 * batch 0.37x of Embree against 0.28x with fixed), fixed on GL (one copy to upload). Hits and
 * images are the same in every order. */
void rt_cli_default_rope_order(rt_cli_opts *o, int gl);
/* getopt_long with the common, accel and --gl-platform options applied to o: returns the next
 * option that is the command's own, -1 after the last, or RT_OPT_BAD for an unknown option, a
 * missing value or a bad value (the one-line usage message already printed). */
int rt_cli_next_option(rt_cli_opts *o, int argc, char **argv, const char *shortopts,
                       const struct option *longopts);
/* Settles where GL shaders come from (rt_glsl_choose_sources: --shader-dir, $RT_SHADER_DIR or
 * built in) before any work, so a bad directory is one line and exit 2 up front: 0, or the exit
 * code after the message. Call it only when the command will use GL. */
int rt_cli_choose_shaders(const rt_cli_opts *o);
/* The one SCENE operand after the options: 0 with *path set, or a usage error's exit code. */
int rt_cli_scene_arg(const rt_cli_opts *o, int argc, char **argv, const char **path);
/* --animation without --time (or render's --frames): a usage error's exit code, else 0 (called
 * by the SCENE operand helpers). */
int rt_cli_anim_check(const rt_cli_opts *o);
/* The animation --time / --frames plays on scene: --animation, else 0, or -1 (no node posed) for
 * a file without animations. */
int32_t rt_cli_animation(const rt_cli_opts *o, const rt_scene *scene);
/* One line "ropetrace: CMD: message (see 'ropetrace help CMD')" and RT_EXIT_USAGE. */
int rt_cli_usage(const char *cmd, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* Print rt_last_error as "ropetrace: <message>" and map its status to an exit code. */
int rt_cli_fail(rt_status st);

/* Strict number parsing: the whole string, inside [lo, hi]. Return 0 on success. */
int rt_cli_parse_uint(const char *cmd, const char *what, const char *s, unsigned long lo,
                      unsigned long hi, unsigned long *out);
/* "WxH" */
int rt_cli_parse_size(const char *cmd, const char *s, int *w, int *h);
/* --pixel's "X,Y": two non-negative integers up to RT_FRAME_MAX_SIZE. Return 0 on success. */
int rt_cli_parse_pixel(const char *cmd, const char *s, unsigned long *x, unsigned long *y);

int rt_cli_default_threads(void);
double rt_cli_now_us(void);

/* The scene at path, posed at o->time with animation o->animation where --time was given
 * (without --time exactly as stored). */
rt_status rt_cli_load_scene(const rt_cli_opts *o, const char *path, rt_scene **out);
/* The scene at path (rt_cli_load_scene), its acceleration structure built with o's settings and,
 * where rdata is not NULL, its render data. What was made is returned on failure too, for the
 * caller to release. ms, where not NULL, gets each step's wall time: load, accel, render data. */
rt_status rt_cli_load_accel(const rt_cli_opts *o, const char *path, rt_scene **scene,
                            rt_accel **accel, rt_render_data **rdata, double ms[3]);

/* The camera options (RT_CLI_CAMERA_OPTIONS). index -1: no --camera. */
typedef struct rt_cli_camera_args {
    long index;
    int have_eye, have_target, have_up, have_fov;
    double eye[3], target[3], up[3], fov_deg;
} rt_cli_camera_args;
/* The camera a command renders with, and where it came from. */
typedef struct rt_cli_camera {
    rt_camera cam;      /* framed = 0: already fit to the image */
    const char *source; /* "file" (glTF camera index), "cli", "default" (framing) or "builtin" */
    long index;         /* the glTF camera index for "file", else -1 */
    int has_target;
    double target[3];   /* cli: --target; default: the axis point at the bounds' centre depth */
} rt_cli_camera;
void rt_cli_camera_args_init(rt_cli_camera_args *a);
/* A camera option: 1 if applied, 0 if not one, -1 on a bad value (message printed). */
int rt_cli_camera_option(const char *cmd, rt_cli_camera_args *a, int c, const char *arg);
/* After the options, before loading: combinations (eye without target, --up alone, eye ==
 * target, up parallel to the view): 0 or a usage error's exit code. */
int rt_cli_camera_check(const char *cmd, const rt_cli_camera_args *a);
/* The camera for a width x height image of the scene at path: RT_ERR_INPUT naming the file for
 * --camera K out of range or unusable. */
rt_status rt_cli_camera_resolve(const rt_cli_camera_args *a, const char *path,
                                const rt_scene *scene, uint32_t width, uint32_t height,
                                rt_cli_camera *out);
/* { source, index, eye, dir, target, up, yfov_deg, aspect } */
struct rt_json;
void rt_cli_camera_json(struct rt_json *j, const rt_cli_camera *c);

/* Before loading the scene: the directory of an output path exists and is writable, and the path
 * is not a directory. RT_ERR_INPUT naming the path otherwise. */
rt_status rt_cli_check_output(const char *path);

/* A growing text buffer for JSON. Out of memory is remembered and reported by rt_json_take. */
typedef struct rt_json {
    char *buf;
    size_t len, cap;
    int oom;
} rt_json;
void rt_json_printf(rt_json *j, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void rt_json_string(rt_json *j, const char *s); /* quoted and escaped */
void rt_json_free(rt_json *j);
/* The run record: "run": {version, commit, cpu, threads, configuration}. config holds a JSON
 * object (the command's settings; {} if it ran out of memory). Appended as a member, without a
 * leading comma. */
void rt_json_run_record(rt_json *j, const char *command, int threads, const rt_json *config);

/* A file written under a temporary name in the same directory and renamed on commit, so a
 * reader never sees half a file. Errors name the file. */
typedef struct rt_atomic_file {
    FILE *f;
    char *path;
    char *tmp;
    int created; /* tmp exists on disk */
} rt_atomic_file;
rt_status rt_atomic_open(rt_atomic_file *af, const char *path);
/* Writes size bytes; on failure aborts af and fails naming the file. */
rt_status rt_atomic_write(rt_atomic_file *af, const void *data, size_t size);
rt_status rt_atomic_commit(rt_atomic_file *af);
void rt_atomic_abort(rt_atomic_file *af);
rt_status rt_write_file_atomic(const char *path, const void *data, size_t size);

/* Little-endian float32/uint32 stores and loads for the binary file formats. */
void rt_store_f32le(unsigned char *p, float f);
void rt_store_u32le(unsigned char *p, uint32_t u);
float rt_load_f32le(const unsigned char *p);

/* Run fn(arg, begin, end) over [0, n) in chunks of 'chunk' items on 'threads' pthreads. */
typedef void (*rt_range_fn)(void *arg, size_t begin, size_t end, int worker);
rt_status rt_parallel_for(size_t n, size_t chunk, int threads, rt_range_fn fn, void *arg);

/* Nodes visited by rays [b, e) (closest hit, or any hit), with the counting traversal. */
struct RtKernelData;
struct RtRay;
uint64_t rt_rays_count_nodes(const struct RtKernelData *kd, const struct RtRay *rays, size_t b, size_t e, int any);

#endif
