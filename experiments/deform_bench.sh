#!/usr/bin/env bash
# deform_bench.sh [BUILD_DIR] - build experiments/deform_bench.c against BUILD_DIR's libraries
# (default build/release) and run it over the skinned shared clips (Fox's three animations,
# CesiumMan, RecursiveSkeletons) at 30 fps: per-frame posing us, deformed-mesh refit against a
# fresh build, SAH drift (issue 12 item 4).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bd=$root/build/release
if [ -d "${1:-}" ]; then bd=$1; shift; fi
[ -f "$bd/librt_core.a" ] || { echo "deform_bench.sh: $bd: no librt_core.a (build first)" >&2; exit 2; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
libs=$(tr ' ' '\n' < "$bd/CMakeFiles/ropetrace.dir/link.txt" | grep -E '\.(a|so[.0-9]*)$|^-l' | grep -v '^CMakeFiles' |
       sed "s|^librt|$bd/librt|" | tr '\n' ' ')
cc -std=c11 -O3 -ffp-contract=off -fno-fast-math -D_POSIX_C_SOURCE=200809L -I"$root" -I"$root/core" -I"$root/io" \
   -c "$root/experiments/deform_bench.c" -o "$tmp/b.o"
# shellcheck disable=SC2086
c++ -o "$tmp/deform_bench" "$tmp/b.o" $libs -lpthread
sc=$root/../shared/scenes
[ -d "$sc" ] || sc=/work/shared/scenes
for a in 0 1 2; do "$tmp/deform_bench" "$sc/fox/Fox.glb" $a; done
"$tmp/deform_bench" "$sc/cesium_man/CesiumMan.glb" 0
"$tmp/deform_bench" "$sc/recursive_skeletons/RecursiveSkeletons.glb" 0
