#!/usr/bin/env bash
# traversal_bench.sh - issue 10's CPU traversal benchmark: `ropetrace rays --stats` on the roped
# traversal (--backend cpu) against Embree (--backend embree: rtcIntersect1 per ray) on the same
# rays, per scene, for the whole batch, its primary part and its random part, on one thread and
# on all threads. Each (scene, set, threads) cell runs cpu, embree, cpu, embree, ... RT_REPS
# times (alternating, because the machine is shared) and reports medians of Mrays/s, the ratio
# cpu/embree (and the min..max of the pairs' own ratios) and the cpu's nodes/ray. The rays:
# experiments/traversal_rays.py (a 1024x576 pinhole view + 1,000,000 random rays inside the
# bounds = 1,589,824 rays, issue 10's batch).
#
# Environment (all optional):
#   RT_BIN        ropetrace binary (default build/release/ropetrace of this checkout)
#   RT_SCENES     space-separated scene files (default 2CylinderEngine, dragon_res2, macross_diorama
#                 under RT_SHARED_DIR/scenes)
#   RT_SHARED_DIR the shared directory (default ../shared next to the checkout, else /work/shared)
#   RT_REPS       alternating cpu/embree pairs per cell (default 3)
#   RT_THREADS    thread counts (default "1 $(nproc)")
#   RT_SETS       ray sets (default "all primary random")
#   RT_OPTS       extra options for the cpu runs (e.g. "--builder ploc --max-leaf 4")
#   RT_OUT        the markdown report (default experiments/results/traversal_<UTC date>.md; an
#                 existing file is never overwritten: _2, _3, ... are appended instead)
#   RT_TASKSET    a CPU list to pin every run to with taskset (default: none)
# Time: about 4 minutes on the 2-core development machine with the defaults (most of it the
# cpu backend's random rays on 2CylinderEngine, one thread).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
if [ "${1:-}" = "--help" ] || [ "${1:-}" = "-h" ]; then
  sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'
  exit 0
fi
bin=${RT_BIN:-$root/build/release/ropetrace}
[ -x "$bin" ] || { echo "traversal_bench.sh: $bin: no such binary (build it: cmake --preset release && cmake --build --preset release)" >&2; exit 2; }
shared=${RT_SHARED_DIR:-$root/../shared}
[ -d "$shared/scenes" ] || shared=/work/shared
scenes=${RT_SCENES:-"$shared/scenes/two_cylinder_engine/2CylinderEngine.glb $shared/scenes/stanford_dragon/dragon_res2.glb $shared/scenes/macross_diorama/scene.glb"}
reps=${RT_REPS:-3}
threads=${RT_THREADS:-"1 $(nproc)"}
sets=${RT_SETS:-"all primary random"}
opts=${RT_OPTS:-}
pin=()
[ -n "${RT_TASKSET:-}" ] && pin=(taskset -c "$RT_TASKSET")
out=${RT_OUT:-$root/experiments/results/traversal_$(date -u +%F).md}
if [ -z "${RT_OUT:-}" ] && [ -e "$out" ]; then
  k=2; while [ -e "${out%.md}_$k.md" ]; do k=$((k + 1)); done; out=${out%.md}_$k.md
elif [ -e "$out" ]; then
  echo "traversal_bench.sh: $out exists; not overwritten" >&2; exit 2
fi
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
commit=$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)
dirty=$(git -C "$root" status --porcelain --untracked-files=no 2>/dev/null | grep -q . && echo " (with uncommitted changes)" || true)
{
  echo "# Traversal: ropetrace (roped, cpu) vs Embree (rtcIntersect1), $(date -u '+%F %H:%M') UTC"
  echo
  echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores (shared: load average at start $(cut -d' ' -f1-3 /proc/loadavg)); checkout $commit$dirty; binary $bin ($("$bin" --version 2>/dev/null | head -n 1), the commit it was built from); cpu options: ${opts:-defaults}; $reps alternating cpu/embree pairs per cell, medians"
  echo
  echo "| scene | rays | threads | cpu Mrays/s | embree Mrays/s | cpu/embree | pairs' cpu/embree, min..max | cpu nodes/ray |"
  echo "|---|---|---|---|---|---|---|---|"
} > "$tmp/report"
field() { # the number before $2 in the --stats line $1
  echo "$1" | sed -n "s|.* \([0-9.]*\) $2.*|\1|p"
}
for s in $scenes; do
  name=$(basename "$s")
  /usr/bin/python3 "$root/experiments/traversal_rays.py" "$bin" "$s" "$tmp/r" || { echo "| $name | rays not generated | | | | | | |" >> "$tmp/report"; continue; }
  for set in $sets; do
    for th in $threads; do
      cpu=(); emb=(); nodes=()
      for ((r = 0; r < reps; r++)); do
        # shellcheck disable=SC2086
        l=$("${pin[@]}" "$bin" rays "$s" --rays "$tmp/r.$set.rays" --hits "$tmp/h" --threads "$th" --stats --quiet $opts)
        cpu+=("$(field "$l" Mrays/s)"); nodes+=("$(field "$l" nodes/ray)")
        l=$("${pin[@]}" "$bin" rays "$s" --rays "$tmp/r.$set.rays" --hits "$tmp/he" --threads "$th" --stats --quiet --backend embree)
        emb+=("$(field "$l" Mrays/s)")
      done
      /usr/bin/python3 - "$name" "$set" "$th" "${cpu[*]}" "${emb[*]}" "${nodes[*]}" >> "$tmp/report" <<'PY'
import statistics, sys
name, rset, th = sys.argv[1:4]
cpu, emb, nodes = ([float(x) for x in a.split()] for a in sys.argv[4:7])
c, e, n = statistics.median(cpu), statistics.median(emb), statistics.median(nodes)
pairs = [a / b for a, b in zip(cpu, emb)]  # the spread the machine's noise gives one pair
print(f"| {name} | {rset} | {th} | {c:.3f} | {e:.3f} | {c / e:.3f}x | {min(pairs):.3f}..{max(pairs):.3f}x | {n:.1f} |")
PY
      tail -n 1 "$tmp/report" >&2
    done
  done
done
echo >> "$tmp/report"
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)" >> "$tmp/report"
mkdir -p "$(dirname "$out")"
cp "$tmp/report" "$out.tmp" && mv "$out.tmp" "$out"
cat "$out"
