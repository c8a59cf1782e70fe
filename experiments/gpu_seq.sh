#!/bin/sh
# gpu_seq.sh - issue 12's sequences on the GPU machine through EGL: the animated shared scenes and
# the generated town (builtin:town:N) at 10^4 and 10^5 moving instances, 1920x1080, 1 spp,
# 2 bounces, 30 frames at 30 fps; per frame the scene update (CPU: pose, mesh and scene tree refit
# or rebuild), the bytes uploaded and the GL pass times, as medians over frames 1..29 (frame 0
# uploads the whole scene). Uses the binary `experiments/gpu_bench.sh prepare` collected.
#   for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig; sh experiments/gpu_seq.sh
set -u
root=$(cd "$(dirname "$0")/.." && pwd)
dist="$root/build/gpu_bench"
[ -x "$dist/bin/ropetrace" ] || { echo "gpu_seq: run 'experiments/gpu_bench.sh prepare' first" >&2; exit 2; }
export LD_LIBRARY_PATH="$dist/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
V=/usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json
[ -f "$V" ] && export __EGL_VENDOR_LIBRARY_FILENAMES="$V"
tmp=$(mktemp -d)
size=${RT_SEQ_SIZE:-1920x1080}
n=${RT_SEQ_FRAMES:-30}
echo "# GL sequences: $size, 1 spp, 2 bounces, $n frames at 30 fps (binary $(cat "$dist/commit"), $(date -u '+%F %H:%M') UTC)"
echo
echo "| scene | update ms (pose + tree) | method | upload bytes | render ms (GL passes) | frame 0 upload bytes |"
echo "|---|---|---|---|---|---|"
for s in box_animated/BoxAnimated.glb cesium_man/CesiumMan.glb fox/Fox.glb cesium_milk_truck/CesiumMilkTruck.glb \
    recursive_skeletons/RecursiveSkeletons.glb builtin:town:10000 builtin:town:100000; do
    case "$s" in builtin:*) f=$s ;; *) f="$dist/scenes/$s"; [ -f "$f" ] || continue ;; esac
    if ! "$dist/bin/ropetrace" render "$f" --backend gl --gl-platform egl --size "$size" --spp 1 --bounces 2 \
        --frames "$n" --fps 30 -o "$tmp/f_%03d.exr" --stats "$tmp/s.json" --quiet >"$tmp/log" 2>&1; then
        echo "| $s | failed: $(tail -n 1 "$tmp/log") |"
        continue
    fi
    python3 - "$tmp/s.json" "$s" <<'PY' 2>/dev/null || echo "| $s | (no python3 here: $tmp/s.json) |"
import json, statistics, sys
fr = json.load(open(sys.argv[1]))["frames"]
rest = fr[1:] or fr
med = lambda xs: statistics.median(xs)
upd = med([(f.get("pose_us", 0) + f["scene_tree"]["us"]) * 1e-3 for f in rest])  # tree us includes the meshes' refit
meth = sorted(set(f["scene_tree"]["method"] for f in rest))
up = med([f["upload_bytes"] for f in rest])
rnd = med([f["timings"].get("render_ms", 0) for f in rest])
print("| %s | %.3f | %s | %d | %.3f | %d |" % (sys.argv[2], upd, "/".join(meth), up, rnd, fr[0]["upload_bytes"]))
PY
done
rm -rf "$tmp"
