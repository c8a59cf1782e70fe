#!/usr/bin/env bash
# The paper's Table 1 on our scenes: naive (the paper's previous method) vs binned (its method).
# For every scene in ../shared/scenes (and builtin:cornell): one naive build with a 60 s limit
# decides whether naive is measured; then both builders run 20 times when a build takes under
# 5 s, else 5 times; medians. Also one row per unique mesh of >= 10k triangles (the >= 5x rule).
# Usage: experiments/table1.sh [BUILD_DIR]  -> markdown on stdout
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-$root/build/release}/ropetrace
shared=${RT_SHARED_DIR:-$root/../shared}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
scenes="builtin:cornell $(find "$shared/scenes" -name '*.glb' -o -name '*.gltf' | sort)"
echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores; builds are single-threaded; $(date -u +%F)"
echo
echo "| scene | triangles (pool) | naive µs (median) | binned µs (median) | ratio | SAH naive | SAH binned | runs |"
echo "|---|---|---|---|---|---|---|---|"
for s in $scenes; do
  name=${s#$shared/scenes/}
  "$bin" bvh "$s" --builder binned --per-mesh --json --quiet > "$tmp/b1.json" 2>/dev/null || { echo "| $name | load failed | | | | | | |"; continue; }
  naive_ok=1
  timeout 60 "$bin" bvh "$s" --builder naive --per-mesh --json --quiet > "$tmp/n1.json" 2>/dev/null || naive_ok=0
  if [ $naive_ok = 1 ]; then
    t=$(/usr/bin/python3 -c "import json;print(json.load(open('$tmp/n1.json'))['build_us_median'])")
    runs=$(/usr/bin/python3 -c "print(20 if $t < 5e6 else 5)")
    "$bin" bvh "$s" --builder naive --per-mesh --repeat "$runs" --json --quiet > "$tmp/n.json" 2>/dev/null
  else
    runs=20
  fi
  "$bin" bvh "$s" --builder binned --per-mesh --repeat "$runs" --json --quiet > "$tmp/b.json" 2>/dev/null
  /usr/bin/python3 - "$name" "$naive_ok" "$runs" "$tmp" <<'PY' >> "$tmp/rows"
import json, sys
name, naive_ok, runs, tmp = sys.argv[1], sys.argv[2] == "1", sys.argv[3], sys.argv[4]
b = json.load(open(f"{tmp}/b.json"))
n = json.load(open(f"{tmp}/n.json")) if naive_ok else None
def row(label, tris, nb, bb):
    if nb:
        print(f"| {label} | {tris} | {nb['build_us_median']:.0f} | {bb['build_us_median']:.0f} | "
              f"{nb['build_us_median']/bb['build_us_median']:.1f}x | {nb['sah']:.2f} | {bb['sah']:.2f} | {runs} |")
    else:
        print(f"| {label} | {tris} | > 60 s, not run | {bb['build_us_median']:.0f} | | | {bb['sah']:.2f} | {runs} |")
row(name, b["triangles"], n, b)
for i, m in enumerate(b.get("per_mesh", [])):
    if m["triangles"] >= 10000 and len(b["per_mesh"]) > 1:
        row(f"{name} / mesh {m['mesh']} {m['name'][:20]}", m["triangles"], n["per_mesh"][i] if n else None, m)
PY
  tail -n +1 "$tmp/rows"; : > "$tmp/rows"
done
