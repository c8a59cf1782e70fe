#!/usr/bin/env bash
# stack_traversal.sh [BUILD_DIR] SCENE RAYS [--flatten] [--parent] - build experiments/stack_traversal.c
# against BUILD_DIR's libraries (default build/release, linked as ropetrace is) and run it: the
# stack-ordered baseline's (--parent: Hapala's parent-pointer walk's) Mrays/s and boxes/ray on RAYS (traversal_rays.py's files), one thread.
# Seconds per million rays.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bd=$root/build/release
if [ -d "${1:-}" ]; then bd=$1; shift; fi
[ -f "$bd/librt_core.a" ] || { echo "stack_traversal.sh: $bd: no librt_core.a (build first)" >&2; exit 2; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
libs=$(tr ' ' '\n' < "$bd/CMakeFiles/ropetrace.dir/link.txt" | grep -E '\.(a|so[.0-9]*)$|^-l' | grep -v '^CMakeFiles' |
       sed "s|^librt|$bd/librt|" | tr '\n' ' ')
cc -std=c11 -O3 -ffp-contract=off -fno-fast-math -D_POSIX_C_SOURCE=200809L -I"$root" -I"$root/core" -I"$root/io" \
   -c "$root/experiments/stack_traversal.c" -o "$tmp/st.o"
# shellcheck disable=SC2086
c++ -o "$tmp/stack_traversal" "$tmp/st.o" $libs -lpthread
"$tmp/stack_traversal" "$@"
