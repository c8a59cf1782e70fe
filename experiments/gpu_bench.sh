#!/bin/sh
# gpu_bench.sh - the GL renderer on the H100 machine (issue 4, item 7).
#
#   experiments/gpu_bench.sh prepare   here: builds the lean binary (CMakePresets.json's "lean",
#                                      plus OpenEXR for the reference images), collects it, the
#                                      few shared libraries it still needs and the scenes into
#                                      build/gpu_bench/ (ignored by git, about 35 MiB), and renders
#                                      the CPU reference images of three scenes there (ref/).
#   experiments/gpu_bench.sh run       there (or here under EGL on Mesa): kernel-check and the
#                                      reference scenes on the GPU against the CPU reference, then
#                                      every scene at 1920x1080, 1 spp, 2 bounces, indirect scale 1
#                                      and 2, per-pass GPU medians of >= 20 frames after a warm-up;
#                                      the CPU backend's figures at 320x180 for scale. A markdown
#                                      table goes to stdout and to $OUT/gpu_bench.md if $OUT is set.
#
# On the device (carry build/gpu_bench and .gl):
#   for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig; experiments/gpu_bench.sh run
# Environment for a try on llvmpipe: RT_BENCH_SIZE=64x36 RT_BENCH_FRAMES=2 RT_BENCH_FRAMES_HIGH_SPP=2
# RT_BENCH_CPU_SIZE=32x18 RT_BENCH_SCENES="damaged_helmet/DamagedHelmet.glb" (a subset, paths under
# scenes/), RT_BENCH_SPP="1 16" (the spp of the GPU table).
# Duration: prepare builds the lean preset here (a few minutes on 2 cores); run renders 17 scenes x
# 2 scales x (21 frames at 1 spp + 11 at 16 spp) at 1920x1080 plus the checks (about 8 minutes on
# an H100; hours under llvmpipe: use the RT_BENCH_* settings above there).
# On a fresh machine the NVIDIA driver first compiles every program (kernel-check's alone took
# over 120 s on an H200, 2026-12-24; later runs hit its disk cache): give the first call minutes.
set -eu

root=$(cd "$(dirname "$0")/.." && pwd)
dist="$root/build/gpu_bench"
ref_size=160x90
ref_spps="1 64" # the references' spp: 64 spends llvmpipe's loop budget (core/kernels/loop_guard.h)
ref_args="--bounces 2 --indirect-scale 2 --seed 0 --env 0.6,0.6,0.6"
ref_scenes="builtin:cornell damaged_helmet/DamagedHelmet.glb two_cylinder_engine/2CylinderEngine.glb kenney_town/kenney_town.glb"

scene_path() { # builtin:NAME stays, anything else is under the collected scenes
    case "$1" in builtin:*) echo "$1" ;; *) echo "$dist/scenes/$1" ;; esac
}
tag_of() { echo "$1" | sed 's|.*/||; s|\..*||; s|:|_|'; }

prepare() {
    cd "$root"
    cmake --preset lean -DRT_WITH_EXR=ON >/dev/null
    cmake --build --preset lean -j2 >/dev/null
    rm -rf "$dist"
    mkdir -p "$dist/bin" "$dist/lib" "$dist/ref"
    cp build/lean/ropetrace "$dist/bin/"
    git rev-parse --short HEAD >"$dist/commit" 2>/dev/null || echo unknown >"$dist/commit"
    # Every shared library except glibc's own and the GL stack (libEGL comes from the driver and
    # glvnd at run time and is dlopen'ed, never linked).
    ldd "$dist/bin/ropetrace" | awk '/=> \//{print $3}' | while read -r lib; do
        case "$(basename "$lib")" in
        libc.so*|libm.so*|libdl.so*|libpthread.so*|librt.so*|ld-linux*) ;;
        *) cp -L "$lib" "$dist/lib/" ;;
        esac
    done
    if ldd "$dist/bin/ropetrace" | grep -qiE 'libGL|libEGL|libOSMesa'; then
        echo "gpu_bench: the lean binary links a GL library; it must dlopen them" >&2
        exit 1
    fi
    cp -r "$root/../shared/scenes" "$dist/scenes"
    chmod -R u+w "$dist/scenes"
    for s in $ref_scenes; do
        for spp in $ref_spps; do
            t=$(tag_of "$s")_$spp
            LD_LIBRARY_PATH="$dist/lib" "$dist/bin/ropetrace" render "$(scene_path "$s")" --backend cpu \
                --size $ref_size --spp $spp $ref_args --quiet -o "$dist/ref/$t.exr"
        done
    done
    echo "gpu_bench: prepared $dist ($(du -sh "$dist" | cut -f1)): binary, libraries:" \
        "$(ls "$dist/lib" | tr '\n' ' ')"
    echo "gpu_bench: CPU references: $(ls "$dist/ref" | tr '\n' ' ')"
}

. "$root/experiments/common.sh"

run() {
    cd "$root"
    [ -x "$dist/bin/ropetrace" ] || { echo "gpu_bench: run 'experiments/gpu_bench.sh prepare' first" >&2; exit 1; }
    export LD_LIBRARY_PATH="$dist/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
    rt="$dist/bin/ropetrace"
    size=${RT_BENCH_SIZE:-1920x1080}
    frames=${RT_BENCH_FRAMES:-21}
    frames16=${RT_BENCH_FRAMES_HIGH_SPP:-11}
    cpu_size=${RT_BENCH_CPU_SIZE:-320x180}
    tmp=$(mktemp -d)
    # straight into $OUT when set: a run cut short by its time limit still brings back what it did
    md=${OUT:+$OUT/gpu_bench.md}
    md=${md:-$tmp/gpu_bench.md}
    if ! "$rt" kernel-check numeric --gl-platform egl --quiet >"$tmp/egl.log" 2>&1; then
        export __EGL_VENDOR_LIBRARY_FILENAMES=/usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json
        "$rt" kernel-check numeric --gl-platform egl --quiet >"$tmp/egl.log" 2>&1 ||
            { cat "$tmp/egl.log" >&2; echo "gpu_bench: no EGL context" >&2; exit 1; }
    fi
    gpu=$(sed -n 's/^kernel-check: GL //p' "$tmp/egl.log" | head -n 1)
    driver=$(command -v nvidia-smi >/dev/null 2>&1 &&
        nvidia-smi --query-gpu=name,driver_version --format=csv,noheader 2>/dev/null | head -n 1 || echo "n/a")
    {
        echo "# GL renderer benchmark"
        echo
        echo "- date: $(date -u '+%Y-%m-%d %H:%M UTC'); commit: $(cat "$dist/commit") (of the binary)"
        echo "- GL: $gpu"
        echo "- GPU, driver (nvidia-smi): $driver"
        echo "- CPU: $(sed -n 's/^model name[^:]*: //p' /proc/cpuinfo | head -n 1), $(nproc) threads"
        echo
        echo "## Agreement with the CPU backend"
        echo
    } >"$md"

    # 1. every kernel, bit for bit, on the reference scenes
    ks=""
    for s in $ref_scenes; do ks="$ks --scene $(scene_path "$s")"; done
    # shellcheck disable=SC2086
    if "$rt" kernel-check --gl-platform egl --quiet $ks >"$tmp/kc.log" 2>&1; then kc=passed; else kc=FAILED; fi
    [ -z "${OUT:-}" ] || cp "$tmp/kc.log" "$OUT/kernel_check.log"
    echo "- kernel-check ($ref_scenes): **$kc**; $(tail -n 1 "$tmp/kc.log" | sed 's/^kernel-check: //')" >>"$md"
    grep -v ' 0 differ$' "$tmp/kc.log" | grep -v '^kernel-check: \(GL\|passed\|FAILED\)' | sed 's/^/    /' >>"$md" || true

    # 2. the reference renders: GL here vs CPU there, and CPU here vs CPU there
    echo >>"$md"
    echo "| reference scene ($ref_size, $ref_args) | spp | GL vs CPU ref: mean / max % of 255 | pixels > 1 % | CPU here vs ref: max |" >>"$md"
    echo "|---|---|---|---|---|" >>"$md"
    for s in $ref_scenes; do
        for spp in $ref_spps; do
            t=$(tag_of "$s")_$spp
            "$rt" render "$(scene_path "$s")" --backend gl --gl-platform egl --size $ref_size --spp $spp $ref_args \
                --quiet -o "$tmp/${t}_gl.exr"
            "$rt" render "$(scene_path "$s")" --backend cpu --size $ref_size --spp $spp $ref_args --quiet \
                -o "$tmp/${t}_cpu.exr"
            "$rt" diff "$dist/ref/$t.exr" "$tmp/${t}_gl.exr" --json >"$tmp/d_gl.json"
            "$rt" diff "$dist/ref/$t.exr" "$tmp/${t}_cpu.exr" --json >"$tmp/d_cpu.json"
            echo "| $s | $spp | $(rt_exp_json_num "$tmp/d_gl.json" mean) / $(rt_exp_json_num "$tmp/d_gl.json" max) |" \
                "$(rt_exp_json_num "$tmp/d_gl.json" over_1) | $(rt_exp_json_num "$tmp/d_cpu.json" max) |" >>"$md"
        done
    done

    # 3. every scene on the GPU, at each spp of RT_BENCH_SPP
    {
        echo
        echo "## GPU: $size, 2 bounces, per-pass GPU ms (median of the frames after 1 warm-up: $((frames - 1)) at 1 spp, $((frames16 - 1)) above)"
        echo
        echo "Times are GL timestamp queries around each pass; 'sum' is their sum and 'frame' the host's time from"
        echo "the first dispatch to the GPU's finish of the last (readback excluded): the check that the passes add up."
        echo "Grays/s: rays traced (traversal queries on usable rays, self-hit re-queries and --nee shadow rays"
        echo "included), counted by one more, untimed frame through the statistics programs (\`render --aov-stats\`,"
        echo "the gl-bench line's gbuffer_traced / indirect_traced / retrace_traced), / that pass's GPU time (the normal programs';"
        echo "G-buffer shading included). 'traced / issued' = bounce rays traced / the old upper bound (low-res hit"
        echo "pixels x spp x bounces), which this table showed as 'bounce Mrays/s (<=)' before."
        echo "Upsampling: 'jb' = --upsample joint-bilateral, the paper's configuration at scale 2; 'retrace' = the"
        echo "default (bounce Grays/s: the indirect and re-trace passes' rays over their GPU time together)."
        echo
        echo "| scene | triangles | spp | scale | gbuffer | indirect | rows | cols | retrace | compose | sum | frame | primary Grays/s | bounce Grays/s | traced / issued |"
        echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    } >>"$md"
    scenes=${RT_BENCH_SCENES:-$(cd "$dist/scenes" && find . -name '*.glb' -o -name '*.gltf' | sed 's|^\./||' | sort)}
    for spp in ${RT_BENCH_SPP:-1 16}; do
    for s in $scenes; do
        for cfg in 1 2:joint-bilateral 2:retrace; do
            scale=${cfg%%:*} up=
            [ "$scale" = 1 ] || up="--upsample ${cfg#*:}"
            label=$scale; [ "$scale" = 1 ] || label="$scale ${cfg#*:}"; label=${label%oint-bilateral}
            n=$frames; [ "$spp" = 1 ] || n=$frames16
            # shellcheck disable=SC2086
            if ! "$rt" render "$(scene_path "$s")" --backend gl --gl-platform egl --size "$size" --spp $spp \
                --bounces 2 --indirect-scale $scale $up --repeat "$n" --stats "$tmp/st.json" --aov-stats \
                >"$tmp/r.log" 2>&1; then
                echo "| $s | | $spp | $label | failed: $(grep -v '^render:' "$tmp/r.log" | tail -n 1) |" >>"$md"
                continue
            fi
            tris=$(rt_exp_json_num "$tmp/st.json" triangles)
            grep '^gl-bench:' "$tmp/r.log" | awk -v s="$s" -v t="$tris" -v sc="$label" -v spp=$spp '{
                for (i = 2; i < NF; i += 2) v[$i] = $(i + 1)
                tot = v["gbuffer_ms"] + v["indirect_ms"] + v["rows_ms"] + v["cols_ms"] + v["retrace_ms"] + v["compose_ms"]
                bt = v["indirect_ms"] + v["retrace_ms"] # mawk wants each ?: on one line
                printf "| %s | %s | %d | %s | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f |\n", s, t,
                    spp, sc, v["gbuffer_ms"], v["indirect_ms"], v["rows_ms"], v["cols_ms"], v["retrace_ms"], v["compose_ms"],
                    tot, v["frame_ms"],
                    (v["gbuffer_ms"] > 0 ? v["gbuffer_traced"] / (v["gbuffer_ms"] * 1e6) : 0),
                    (bt > 0 ? (v["indirect_traced"] + v["retrace_traced"]) / (bt * 1e6) : 0),
                    (v["bounce_rays_max"] > 0 ? v["indirect_traced"] / v["bounce_rays_max"] : 0) }' >>"$md"
        done
    done
    done

    # 4. the CPU backend for scale
    {
        echo
        echo "## CPU backend: $cpu_size, 1 spp, 2 bounces, scale 1, black environment, $(nproc) threads (wall ms, one frame)"
        echo
        echo "| scene | gbuffer | indirect | compose | primary Mrays/s | bounce Mrays/s (traced, --aov-stats) |"
        echo "|---|---|---|---|---|---|"
    } >>"$md"
    for s in $ref_scenes; do
        "$rt" render "$(scene_path "$s")" --backend cpu --size "$cpu_size" --spp 1 --bounces 2 --indirect-scale 1 \
            --quiet --stats "$tmp/c.json" --aov-stats
        g=$(rt_exp_json_num "$tmp/c.json" gbuffer_ms)
        tg=$(sed -n 's/.*"gbuffer": {"rays": \([0-9]*\).*/\1/p' "$tmp/c.json")
        ti=$(sed -n 's/.*"indirect": {"rays": \([0-9]*\).*/\1/p' "$tmp/c.json")
        i=$(rt_exp_json_num "$tmp/c.json" indirect_ms)
        c=$(rt_exp_json_num "$tmp/c.json" compose_ms)
        awk -v s="$s" -v g="$g" -v i="$i" -v c="$c" -v tg="$tg" -v ti="$ti" 'BEGIN {
            printf "| %s | %.2f | %.2f | %.2f | %.2f | %.2f |\n", s, g, i, c, (g > 0 ? tg / (g * 1e3) : 0),
                (i > 0 ? ti / (i * 1e3) : 0) }' >>"$md"
    done
    cat "$md"
    rm -rf "$tmp"
    [ "$kc" = passed ]
}

case "${1:-}" in
prepare) prepare ;;
run) run ;;
-h|--help) sed -n '2,/^set -eu/p' "$0" | sed '$d; s/^# \{0,1\}//' ;;
*) echo "usage: experiments/gpu_bench.sh prepare|run|--help" >&2; exit 2 ;;
esac
