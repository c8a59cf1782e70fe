#!/usr/bin/env bash
# scene_update_bench.sh [BUILD_DIR] [FRAMES] - build experiments/scene_update_bench.c against
# BUILD_DIR's libraries (default build/release) and run it for 10^2 .. 10^5 moving instances:
# per-frame scene tree update us, refit (rt_accel_update_scene's refit frames) against rebuild
# (rt_accel_rebuild_scene every frame), SAH drift and the rule's rebuild count (issue 12 items 3, 9),
# for both rope orders (fixed: GL's default; direction: the CPU renderer's, six more tree copies).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bd=$root/build/release
if [ -d "${1:-}" ]; then bd=$1; shift; fi
frames=${1:-60}
[ -f "$bd/librt_core.a" ] || { echo "scene_update_bench.sh: $bd: no librt_core.a (build first)" >&2; exit 2; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
libs=$(tr ' ' '\n' < "$bd/CMakeFiles/ropetrace.dir/link.txt" | grep -E '\.(a|so[.0-9]*)$|^-l' | grep -v '^CMakeFiles' |
       sed "s|^librt|$bd/librt|" | tr '\n' ' ')
cc -std=c11 -O3 -ffp-contract=off -fno-fast-math -D_POSIX_C_SOURCE=200809L -I"$root" -I"$root/core" -I"$root/io" \
   -c "$root/experiments/scene_update_bench.c" -o "$tmp/b.o"
# shellcheck disable=SC2086
c++ -o "$tmp/scene_update_bench" "$tmp/b.o" $libs -lpthread
for rope in fixed direction; do
  for n in 100 1000 10000 100000; do
    "$tmp/scene_update_bench" "$n" "$frames" "$rope"
  done
done
