#!/bin/sh
# scale_vs_error.sh - issue 3's done-when table, the paper's Tables 2 and 3: per scene, the render
# time at --indirect-scale 1 and 2 (CPU: median of RT_RUNS runs of the whole pipeline; GL: the
# per-pass GPU medians of `render --repeat`; load and BVH excluded) and `ropetrace diff` between
# the two images. sed/awk only (no python), so RT_BACKEND=gl runs on the bare GPU machine too.
set -eu
here=$(cd "$(dirname "$0")" && pwd)

usage() {
    cat <<EOF
usage: experiments/scale_vs_error.sh [--quick] [--build DIR] [--out FILE.md [--overwrite]]

Renders every scene (builtin:cornell and every .glb/.gltf under ../shared/scenes) on the CPU
backend (or RT_BACKEND=gl) at indirect scale 1 and 2 and writes a markdown table: the median
render time (every pass; loading and BVH build excluded) and \`ropetrace diff\` of the scale 2
image against the scale 1 image. Scale 2 upsamples with RT_UPSAMPLE (default joint-bilateral,
the paper's; retrace is ropetrace's default).
Takes about 5-10 minutes on a 2-core machine with the defaults (17 scenes x 2 scales x 5 runs;
the render passes alone took 71 s there); --quick: a few seconds.

  --build DIR    the build holding ropetrace (default: build/release)
  --out FILE     the table (default: experiments/results/scale_vs_error_cpu-<UTC time>.md, a
                 new file; the committed results are never overwritten unless named here and
                 --overwrite is given)
  --overwrite    allow --out to replace an existing file
  --quick        RT_SIZE=160x90 RT_SPP=2 RT_RUNS=1 RT_SCENES=builtin:cornell unless set: checks
                 that the script works
environment: RT_SIZE (640x360) RT_SPP (16) RT_BOUNCES (2) RT_RUNS (5) RT_THREADS (all cores)
  RT_SCENES (space-separated scene paths) RT_ENV (R,G,B environment radiance; default
  ropetrace's: black for scenes with emitters, white otherwise) RT_UPSAMPLE (joint-bilateral)
  RT_BACKEND (cpu, or gl: --gl-platform RT_GL_PLATFORM (egl), each time the median of the
  per-pass GPU times of --repeat RT_REPEAT (21) frames after a warm-up, one run)
EOF
}

build=$here/../build/release
out=
overwrite=0
quick=0
while [ $# -gt 0 ]; do
    case "$1" in
    -h|--help) usage; exit 0 ;;
    --build) [ $# -ge 2 ] || { usage >&2; exit 2; }; build=$2; shift ;;
    --out) [ $# -ge 2 ] || { usage >&2; exit 2; }; out=$2; shift ;;
    --overwrite) overwrite=1 ;;
    --quick) quick=1 ;;
    *) echo "scale_vs_error.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
    esac
    shift
done
. "$here/common.sh"
exe=$(rt_exp_binary scale_vs_error.sh "$build")
if [ "$quick" = 1 ]; then
    RT_SIZE=${RT_SIZE:-160x90} RT_SPP=${RT_SPP:-2} RT_RUNS=${RT_RUNS:-1} RT_SCENES=${RT_SCENES:-builtin:cornell}
fi
backend=${RT_BACKEND:-cpu}
case "$backend" in cpu|gl) ;; *) echo "scale_vs_error.sh: RT_BACKEND=$backend: cpu or gl" >&2; exit 2 ;; esac
[ -n "$out" ] || out=$here/results/scale_vs_error_$backend-$(date -u +%Y%m%dT%H%M%SZ).md
rt_exp_output scale_vs_error.sh "$out" "$overwrite"
size=${RT_SIZE:-640x360}
spp=${RT_SPP:-16}
bounces=${RT_BOUNCES:-2}
runs=${RT_RUNS:-5}
threads=${RT_THREADS:-$(nproc)}
env_opt=${RT_ENV:+--env $RT_ENV}
upsample=${RT_UPSAMPLE:-joint-bilateral}
backend_opt="--threads $threads" ext=png
if [ "$backend" = gl ]; then
    runs=1 ext=exr # the lean GPU-machine binary writes no PNG
    backend_opt="--backend gl --gl-platform ${RT_GL_PLATFORM:-egl} --repeat ${RT_REPEAT:-21}"
    gl=$("$exe" kernel-check numeric --gl-platform "${RT_GL_PLATFORM:-egl}" --quiet 2>&1) ||
        { echo "scale_vs_error.sh: RT_BACKEND=gl: no GL context: $(echo "$gl" | tail -n 1)" >&2; exit 2; }
    gl=$(echo "$gl" | sed -n 's/^kernel-check: GL //p' | head -n 1)
fi
shared=$(cd "$here/../.." && pwd)/shared/scenes
scenes=${RT_SCENES:-"builtin:cornell $(find "$shared" -name '*.glb' -o -name '*.gltf' | sort | tr '\n' ' ')"}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
table=$tmp/table.md

# median of the render_ms of RT_RUNS renders; the last image stays in $tmp/s$scale.$ext
median_ms() {
    scene=$1 scale=$2 up=
    [ "$scale" = 1 ] || up="--upsample $upsample"
    for i in $(seq "$runs"); do
        # shellcheck disable=SC2086
        "$exe" render "$scene" --size "$size" --spp "$spp" --bounces "$bounces" \
            --indirect-scale "$scale" $up $backend_opt --quiet $env_opt \
            --stats "$tmp/s.json" -o "$tmp/s$scale.$ext" >/dev/null || return 1
        rt_exp_json_num "$tmp/s.json" render_ms
    done | sort -g | awk '{v[NR]=$1} END {print (NR%2) ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2}'
}

{
    if [ "$backend" = gl ]; then
        echo "# Indirect light at full vs half resolution (GL backend: $gl)"
        echo
        echo "$size, $spp spp, $bounces bounces, \`--upsample $upsample\` at scale 2, seed 0, GL timestamp"
        echo "queries: render time = the sum of the passes' GPU medians over ${RT_REPEAT:-21} frames after a warm-up;"
    else
        echo "# Indirect light at full vs half resolution (CPU backend)"
        echo
        echo "$size, $spp spp, $bounces bounces, \`--upsample $upsample\` at scale 2, seed 0, $threads threads,"
    fi
    echo "environment ${RT_ENV:-ropetrace's default (black with emitters, else white)}; cameras: the"
    echo "file's first, else ropetrace's default framing;"
    [ "$backend" = gl ] || echo "render time = every pass (median of $runs runs; scene loading and BVH build excluded);"
    echo "diff = \`ropetrace diff\` of the scale 2 image against the scale 1 image (8-bit sRGB,"
    echo "percent of 255; over N %: share of pixels with a channel off by more than N % of 255)."
    echo "Machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores;"
    echo "ropetrace $("$exe" --version | cut -d' ' -f2- | tr '\n' ' ' | sed 's/ $//'); $(date -u '+%Y-%m-%d %H:%M UTC')."
    echo
    echo "| scene | scale 1 ms | scale 2 ms | speed-up | mean | std | mean+2std | max | RMSE | PSNR dB | over 1 % | over 5 % | over 20 % |"
    echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
} >"$table"

for scene in $scenes; do
    name=$(echo "$scene" | sed "s|^$shared/||")
    echo "scale_vs_error: $name" >&2
    t1=$(median_ms "$scene" 1)
    t2=$(median_ms "$scene" 2)
    if [ -z "$t1" ] || [ -z "$t2" ]; then
        echo "| $name | failed |" >>"$table"
        continue
    fi
    "$exe" diff "$tmp/s1.$ext" "$tmp/s2.$ext" --json >"$tmp/d.json"
    j() { rt_exp_json_num "$tmp/d.json" "$1"; }
    awk -v n="$name" -v t1="$t1" -v t2="$t2" -v mean="$(j mean)" -v std="$(j std)" -v m2="$(j mean_plus_2std)" \
        -v max="$(j max)" -v rmse="$(j rmse)" -v psnr="$(j psnr)" -v o1="$(j over_1)" -v o5="$(j over_5)" \
        -v o20="$(j over_20)" 'BEGIN {
        d = t1 < 100 ? 2 : 0 # GPU times are a few ms
        printf "| %s | %.*f | %.*f | %.2f | %.3f | %.3f | %.3f | %.2f | %.3f | %s | %.2f | %.2f | %.3f |\n", n, d, t1, d,
            t2, t1 / t2, mean, std, m2, max, rmse, psnr == "" ? "inf" : sprintf("%.2f", psnr), o1, o5, o20 }' >>"$table"
done
# only a finished table reaches $out
cp "$table" "$out.tmp.$$" && mv "$out.tmp.$$" "$out"
echo "wrote $out" >&2
