#!/bin/sh
# reproduce.sh - the paper's tables and figures (issue 11, item 5) in one command, on the CPU
# backend of this machine: each one from the experiment script that measures it.
set -eu
here=$(cd "$(dirname "$0")" && pwd)

usage() {
    cat <<EOF
usage: experiments/reproduce.sh [--quick] [--gpu] [--build DIR] [--cache DIR] [--out DIR]

Writes DIR (default experiments/results/<UTC date>/, which must not exist) with
  table1.md           Table 1, naive vs binned build (experiments/table1.sh)
  table2_3_samespp.md Tables 2 and 3 as the paper measures them: render time at indirect scale 1
                      and 2 and the error of scale 2 against the same-spp scale 1 image
                      (experiments/scale_vs_error.sh)
  table3_reference.md Table 3 against the converged reference, the accelerated defaults vs full
                      resolution at equal paths (experiments/goal11.sh, joint-bilateral and retrace)
  figure3/            time and error vs spp for every configuration family, CSV, Markdown, PNG
                      (experiments/pareto.py)
  figure11/           one scene at scale 2 with each --upsample mode (nearest, bilinear,
                      joint-bilateral, retrace), its reference and \`ropetrace diff\` of each
                      against it (text and difference map)
  figure13/           nodes-visited heat maps (\`ropetrace depth --heatmap --colorbar\`) for the
                      naive, binned and ploc builders
  figure14/           reference, the accelerated default and their difference map
  table2_gpu.md       with --gpu: Table 2 on the GL backend through EGL (GPU timestamp queries),
                      the paper's configuration: 1920x1080, 1 spp, 2 bounces, scale 1 vs scale 2
                      with joint-bilateral; table2_gpu_retrace.md the same with the default retrace
                      (experiments/scale_vs_error.sh, RT_BACKEND=gl; --quick: builtin:cornell, 160x90)
GL times are GPU times only on a GPU machine: --gpu on llvmpipe measures the CPU (the tables name
the GL renderer). On the GPU machine the steps run alone as
  RT_BACKEND=gl RT_SIZE=1920x1080 RT_SPP=1 RT_RUNS=1 experiments/scale_vs_error.sh --build DIR
(experiments/gpu_bench.sh's table has the same scale 1 / 2 per-pass times).
The full run took 18 minutes on this 2-core machine on 2026-12-24 (references rendered anew:
the kernels had changed), Table 1 and pareto.py about 4 minutes each; it needs
python3-matplotlib for the plots (tools/setup.sh installs it). --quick runs every step at a
small size on builtin:cornell (Table 1: every scene, as always).

  --build DIR   the build holding ropetrace (default: build/release)
  --cache DIR   the reference cache shared with goal11.sh / pareto.py (default: out/references)
  --out DIR     the output directory
environment: RT_FIG_SCENE (figures 11, 13, 14; default the shared DamagedHelmet)
EOF
}

build=$here/../build/release
cache=$here/../out/references
out=
quick=0
gpu=0
while [ $# -gt 0 ]; do
    case "$1" in
    -h|--help) usage; exit 0 ;;
    --build) [ $# -ge 2 ] || { usage >&2; exit 2; }; build=$2; shift ;;
    --cache) [ $# -ge 2 ] || { usage >&2; exit 2; }; cache=$2; shift ;;
    --out) [ $# -ge 2 ] || { usage >&2; exit 2; }; out=$2; shift ;;
    --quick) quick=1 ;;
    --gpu) gpu=1 ;;
    *) echo "reproduce.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
    esac
    shift
done
# the figures are PNG plots: refuse now rather than write figure3/ without them after 18 minutes
if [ "$quick" = 0 ] && ! /usr/bin/python3 -c 'import matplotlib' 2>/dev/null; then
    echo "reproduce.sh: python3-matplotlib is not installed (the plots of figure3/ need it): apt-get install python3-matplotlib, or bash tools/setup.sh" >&2
    exit 2
fi
. "$here/common.sh"
exe=$(rt_exp_binary reproduce.sh "$build")
[ -n "$out" ] || out=$here/results/$(date -u +%Y-%m-%d)
if [ -e "$out" ]; then
    echo "reproduce.sh: $out exists: give a new --out DIR" >&2
    exit 2
fi
mkdir -p "$out" || { echo "reproduce.sh: $out: cannot create it" >&2; exit 2; }
mkdir -p "$cache"
shared=$(cd "$here/../.." && pwd)/shared/scenes
scene=${RT_FIG_SCENE:-$shared/damaged_helmet/DamagedHelmet.glb}
if [ "$quick" = 1 ]; then
    scene=${RT_FIG_SCENE:-builtin:cornell}
    size=80x45 spp=4 ref_spp=16 q=--quick
else
    size=320x180 spp=64 ref_spp=1024 q=
fi
if [ "$gpu" = 1 ] && ! msg=$("$exe" kernel-check numeric --gl-platform egl --quiet 2>&1); then
    echo "reproduce.sh: --gpu: no EGL context: $(echo "$msg" | tail -n 1)" >&2
    exit 2
fi
khash=$("$exe" --version | sed -n 's/^kernel sources fnv64 //p')
threads=$(nproc)

echo "reproduce: Table 1" >&2
"$here/table1.sh" --build "$build" --out "$out/table1.md" >/dev/null
echo "reproduce: Tables 2 and 3 (same spp)" >&2
"$here/scale_vs_error.sh" $q --build "$build" --out "$out/table2_3_samespp.md"
echo "reproduce: Table 3 (converged reference)" >&2
RT_ACCEL="--upsample joint-bilateral;--upsample retrace" \
    "$here/goal11.sh" $q --build "$build" --cache "$cache" --out "$out/table3_reference.md"
if [ "$gpu" = 1 ]; then
    echo "reproduce: Table 2 on the GL backend (EGL)" >&2
    if [ "$quick" = 1 ]; then gs=160x90 gr=3; else gs=1920x1080 gr=21; fi
    for m in joint-bilateral retrace; do
        f=$out/table2_gpu.md
        [ "$m" = joint-bilateral ] || f=$out/table2_gpu_$m.md
        RT_BACKEND=gl RT_SIZE=$gs RT_SPP=1 RT_REPEAT=$gr RT_UPSAMPLE=$m \
            "$here/scale_vs_error.sh" $q --build "$build" --out "$f"
    done
fi
echo "reproduce: Figure 3" >&2
/usr/bin/python3 "$here/pareto.py" $q --build "$build" --cache "$cache" --out "$out/figure3"

ref=$(rt_exp_reference "$exe" "$cache" "$scene" "$size" 2 1,1,1 "$ref_spp" 1000 "$khash" "$threads" reproduce).exr
o="--size $size --bounces 2 --env 1,1,1 --spp $spp --seed 1 --quiet"
echo "reproduce: Figure 11" >&2
mkdir "$out/figure11"
cp "$ref" "$out/figure11/reference.exr"
for m in nearest bilinear joint-bilateral retrace; do
    "$exe" render "$scene" $o --indirect-scale 2 --upsample $m -o "$out/figure11/$m.exr" >/dev/null
    "$exe" render "$scene" $o --indirect-scale 2 --upsample $m -o "$out/figure11/$m.png" >/dev/null
    "$exe" diff "$ref" "$out/figure11/$m.exr" --map "$out/figure11/${m}_diff.png" >"$out/figure11/${m}_diff.txt" || true
    rm "$out/figure11/$m.exr"
done
echo "reproduce: Figure 13" >&2
mkdir "$out/figure13"
# the paper's builders (one triangle a leaf) and today's default; each map scaled to its own
# maximum, which its colour bar prints (also in maxima.txt)
for b in "naive --max-leaf 1" "binned --max-leaf 1" "ploc --max-leaf 1" "ploc"; do
    t=$(echo "$b" | sed 's/ --max-leaf /_leaf/')
    # shellcheck disable=SC2086
    msg=$("$exe" depth "$scene" --size "$size" --heatmap --colorbar --builder $b -o "$out/figure13/heatmap_$t.png" 2>&1) ||
        { echo "reproduce.sh: figure 13, $b: $msg" >&2; exit 1; }
    echo "$t: $msg" >>"$out/figure13/maxima.txt"
done
echo "reproduce: Figure 14" >&2
mkdir "$out/figure14"
cp "$ref" "$out/figure14/reference.exr"
"$exe" render "$scene" $o -o "$out/figure14/ours.exr" >/dev/null
"$exe" render "$scene" $o -o "$out/figure14/ours.png" >/dev/null
"$exe" diff "$ref" "$out/figure14/ours.exr" --map "$out/figure14/difference.png" >"$out/figure14/diff.txt" || true
{
    echo "# Reproduction of the paper's tables and figures"
    echo
    echo "$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores;"
    echo "$("$exe" --version | tr '\n' ' ' | sed 's/ $//'); $(date -u '+%Y-%m-%d %H:%M UTC')$( [ "$quick" = 1 ] && echo '; --quick (small sizes: checks only)')."
    echo "Figures 11, 13, 14: $scene, $size, 2 bounces, --env 1,1,1, $spp spp, seed 1; reference"
    echo "\`--indirect-scale 1 --spp $ref_spp --seed 1000\`. Figure 13: naive, binned and ploc at one"
    echo "triangle a leaf (the paper's trees) and the default (ploc, leaves of up to 4), the CPU's default"
    echo "rope order; figure13/maxima.txt has each map's maximum."
    echo
    for f in table2_gpu.md table2_gpu_retrace.md; do
        [ -f "$out/$f" ] && printf '%s: %s\n\n' "$f" "$(sed -n 's/^# Indirect light.*(GL backend: \(.*\))$/GL \1/p' "$out/$f")"
    done
    for f in figure11/nearest_diff.txt figure11/bilinear_diff.txt figure11/joint-bilateral_diff.txt \
        figure11/retrace_diff.txt figure14/diff.txt; do
        printf '%s: %s\n\n' "$f" "$(grep -E '^  (max|psnr)' "$out/$f" | tr -s ' ' | tr '\n' ';')"
    done
} >"$out/README.md"
echo "wrote $out" >&2
