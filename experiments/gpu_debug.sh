#!/bin/sh
# gpu_debug.sh - issue 13's checks on the GPU machine, through EGL: `compare` and
# `pixel --backend both --steps` on two scenes (every bounce of sample 0), each timed, and the
# debug (step-log) variant's cost against the normal programs. Runs the binary that
# `experiments/gpu_bench.sh prepare` collected (build/gpu_bench); carry it and .gl.
#
# On the device:
#   for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig; sh experiments/gpu_debug.sh
# Writes a markdown report to stdout (and $OUT/gpu_debug.md when $OUT is set); exit 1 if a
# compare does not say "identical" (exit 0), 3 if a backend could not run.
# Environment: RT_DEBUG_SIZE (default 640x360), RT_DEBUG_SPP (default 16).
# On a fresh machine the first compare waits for the driver to compile the normal and step-log
# programs (more than 100 s for the first scene on an H200, 2026-12-24; then 0.9 s a compare).
set -u
root=$(cd "$(dirname "$0")/.." && pwd)
dist="$root/build/gpu_bench"
[ -x "$dist/bin/ropetrace" ] || { echo "gpu_debug: run 'experiments/gpu_bench.sh prepare' first" >&2; exit 2; }
export LD_LIBRARY_PATH="$dist/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
V=/usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json
[ -f "$V" ] && export __EGL_VENDOR_LIBRARY_FILENAMES="$V"
rt="$dist/bin/ropetrace"
size=${RT_DEBUG_SIZE:-640x360}
spp=${RT_DEBUG_SPP:-16}
tmp=$(mktemp -d)
# straight into $OUT when set: a run cut short by its time limit still brings back what it did
md=${OUT:+$OUT/gpu_debug.md}
md=${md:-$tmp/gpu_debug.md}
status=0
now() { date +%s.%N; }
secs() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", b - a }'; }

{
    echo "# compare and pixel --backend both through EGL"
    echo
    echo "- date: $(date -u '+%Y-%m-%d %H:%M UTC'); binary commit $(cat "$dist/commit")"
    echo "- GPU: $(nvidia-smi --query-gpu=name,driver_version --format=csv,noheader 2>/dev/null | head -n 1 || echo n/a)"
    echo "- render options: --size $size --spp $spp --bounces 2 --indirect-scale 2 --env 0.6,0.6,0.6 (compare's defaults otherwise)"
    echo
} >"$md"
for s in two_cylinder_engine/2CylinderEngine.glb damaged_helmet/DamagedHelmet.glb; do
    f="$dist/scenes/$s"
    t0=$(now)
    "$rt" compare "$f" --gl-platform egl --size "$size" --spp "$spp" --bounces 2 --env 0.6,0.6,0.6 >"$tmp/c.txt" 2>&1
    rc=$?
    t1=$(now)
    [ $rc -eq 0 ] || status=$rc
    w=${size%x*}
    h=${size#*x}
    "$rt" pixel "$f" --gl-platform egl --backend both --pixel $((w / 2)),$((h / 2)) --size "$size" --spp "$spp" \
        --bounces 2 --env 0.6,0.6,0.6 --bounce 1 --sample 0 --steps >"$tmp/p.txt" 2>&1
    prc=$?
    t2=$(now)
    # the normal programs against the step-log variant's cost: a plain GL render of the same frame
    "$rt" render "$f" --backend gl --gl-platform egl --size "$size" --spp "$spp" --bounces 2 --env 0.6,0.6,0.6 \
        --quiet -o "$tmp/r.exr" >/dev/null 2>&1
    t3=$(now)
    {
        echo "## $s"
        echo
        echo "- \`compare\`: exit $rc in $(secs "$t0" "$t1") s; \`pixel --backend both --bounce 1 --sample 0 --steps\` at the centre: exit $prc in $(secs "$t1" "$t2") s; a plain \`render --backend gl\` of the same frame: $(secs "$t2" "$t3") s (wall, process start and scene load included)"
        echo
        echo '```'
        head -n 40 "$tmp/c.txt"
        echo '...'
        grep -iE 'identical|differ|first' "$tmp/p.txt" | head -n 12
        echo '```'
        echo
    } >>"$md"
done
cat "$md"
rm -rf "$tmp"
exit $status
