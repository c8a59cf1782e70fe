#!/bin/sh
# scale_vs_error.sh - issue 3's done-when table: per scene, the CPU render time at
# --indirect-scale 1 and 2 (median of RUNS runs of the whole pipeline, load and BVH excluded)
# and `ropetrace diff` between the two images.
#
# usage: experiments/scale_vs_error.sh [BUILD_DIR [OUT.md]]
#   env: SIZE (640x360) SPP (16) BOUNCES (2) RUNS (5) SCENES (default: builtin:cornell and every
#        .glb/.gltf under ../shared/scenes) THREADS (all cores) ENV (R,G,B environment radiance;
#        default: the scene's, black, so scenes without emitters render black and compare equal)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../build}
out=${2:-$here/results/scale_vs_error_cpu.md}
exe=$build/ropetrace
size=${SIZE:-640x360}
spp=${SPP:-16}
bounces=${BOUNCES:-2}
runs=${RUNS:-5}
threads=${THREADS:-$(nproc)}
env_opt=${ENV:+--env $ENV}
shared=$(cd "$here/../.." && pwd)/shared/scenes
if [ -z "${SCENES:-}" ]; then
    SCENES="builtin:cornell $(find "$shared" -name '*.glb' -o -name '*.gltf' | sort | tr '\n' ' ')"
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# median of the render_ms of RUNS renders; the last image stays in $tmp/s$scale.png
median_ms() {
    scene=$1 scale=$2
    for i in $(seq "$runs"); do
        "$exe" render "$scene" --size "$size" --spp "$spp" --bounces "$bounces" \
            --indirect-scale "$scale" --threads "$threads" --quiet $env_opt \
            --stats "$tmp/s.json" -o "$tmp/s$scale.png" >/dev/null
        /usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["timings"]["render_ms"])' "$tmp/s.json"
    done | sort -g | awk '{v[NR]=$1} END {print (NR%2) ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2}'
}

{
    echo "# Indirect light at full vs half resolution (CPU backend)"
    echo
    echo "$size, $spp spp, $bounces bounces, joint-bilateral upsampling, seed 0, $threads threads,"
    echo "environment ${ENV:-of the scene (black)};"
    echo "render time = the five passes (median of $runs runs; scene loading and BVH build excluded);"
    echo "diff = \`ropetrace diff\` of the scale 2 image against the scale 1 image (8-bit sRGB,"
    echo "percent of 255; over N %: share of pixels with a channel off by more than N % of 255)."
    echo "Machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores;"
    echo "ropetrace $("$exe" --version | cut -d' ' -f2-)."
    echo
    echo "| scene | scale 1 ms | scale 2 ms | speed-up | mean | std | mean+2std | max | RMSE | PSNR dB | over 1 % | over 5 % | over 20 % |"
    echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
} >"$out"

for scene in $SCENES; do
    name=$(echo "$scene" | sed "s|^$shared/||")
    echo "scale_vs_error: $name" >&2
    t1=$(median_ms "$scene" 1)
    t2=$(median_ms "$scene" 2)
    "$exe" diff "$tmp/s1.png" "$tmp/s2.png" --json >"$tmp/d.json"
    /usr/bin/python3 - "$name" "$t1" "$t2" "$tmp/d.json" >>"$out" <<'PY'
import json, sys
name, t1, t2, d = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), json.load(open(sys.argv[4]))
psnr = "inf" if d["psnr"] is None else "%.2f" % d["psnr"]
print("| %s | %.0f | %.0f | %.2f | %.3f | %.3f | %.3f | %.2f | %.3f | %s | %.2f | %.2f | %.3f |" % (
    name, t1, t2, t1 / t2, d["mean"], d["std"], d["mean_plus_2std"], d["max"], d["rmse"], psnr,
    d["over_1"], d["over_5"], d["over_20"]))
PY
done
echo "wrote $out" >&2
