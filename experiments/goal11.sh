#!/bin/sh
# goal11.sh - issue 11's goal, measured exactly as the issue states it: per shared scene and
# N in RT_NS, the accelerated default (--indirect-scale 2 --spp 4N) against full resolution
# (--indirect-scale 1 --spp N), both compared by `ropetrace diff` with a converged reference
# (--indirect-scale 1 --spp RT_REF_SPP, another seed), over seeds RT_SEEDS.
set -eu
here=$(cd "$(dirname "$0")" && pwd)

usage() {
    cat <<EOF
usage: experiments/goal11.sh [--quick] [--build DIR] [--cache DIR] [--out FILE.md [--overwrite]]
                             [-- RENDER_OPTION...]

For every .glb/.gltf under ../shared/scenes (or RT_SCENES) renders, on the CPU backend,
  reference  --indirect-scale 1 --spp RT_REF_SPP --seed RT_REF_SEED (cached, see --cache)
  full N     --indirect-scale 1 --spp N            --seed S
  accel N    --indirect-scale 2 --spp 4N           --seed S   (plus the RENDER_OPTIONs)
at RT_SIZE, --bounces RT_BOUNCES, --env RT_ENV, for N in RT_NS and S in RT_SEEDS, diffs full
and accel against the reference (\`ropetrace diff --json\`) and writes a markdown table:
PSNR per configuration (min..max over the seeds), the worst-case margin min(accel) - max(full),
the median render_ms (timings.render_ms of --stats: every per-frame pass, load and build
excluded; one run per seed, so the median is over len(RT_SEEDS) runs) and the pixels with a
channel off by more than 20 % of 255 (median over the seeds), with the goal's three checks:
  (a) min over seeds of the accel PSNR >= max over seeds of the full PSNR
  (b) median accel render_ms <= median full render_ms (the issue's aim: <= 0.9x)
  (c) median accel pixels over 20 % <= median full pixels over 20 %
and an estimate of each reference's own noise (below the table).

  --build DIR    the build holding ropetrace (default: build/release)
  --cache DIR    the reference cache (default: out/references, git-ignored); a reference is
                 reused when scene path, size, bounces, environment, spp, seed and the
                 kernels' source hash (\`ropetrace --version\`) all match: change a kernel and
                 the references are rendered again
  --out FILE     the table (default: experiments/results/goal11_cpu-<UTC time>.md, a new file;
                 an existing file is replaced only with --overwrite)
  --quick        RT_SIZE=80x45 RT_REF_SPP=16 RT_SEEDS="1 2" RT_NS=4 and builtin:cornell unless
                 set: checks that the script works in a few seconds
  -- OPTIONS     extra render options for the accelerated renders only (e.g. --upsample MODE)
environment: RT_SIZE (320x180) RT_BOUNCES (2) RT_ENV (1,1,1) RT_NS ("4 16") RT_SEEDS
  ("1 2 3 4 5") RT_REF_SPP (1024) RT_REF_SEED (1000) RT_THREADS (all cores) RT_SCENES
  (space-separated scene paths) RT_ACCEL (';'-separated option sets: one accelerated
  configuration each, all measured against the same full-resolution runs; replaces -- OPTIONS;
  e.g. RT_ACCEL="--upsample joint-bilateral;--upsample retrace")
EOF
}

build=$here/../build/release
cache=$here/../out/references
out=
overwrite=0
quick=0
while [ $# -gt 0 ]; do
    case "$1" in
    -h|--help) usage; exit 0 ;;
    --build) [ $# -ge 2 ] || { usage >&2; exit 2; }; build=$2; shift ;;
    --cache) [ $# -ge 2 ] || { usage >&2; exit 2; }; cache=$2; shift ;;
    --out) [ $# -ge 2 ] || { usage >&2; exit 2; }; out=$2; shift ;;
    --overwrite) overwrite=1 ;;
    --quick) quick=1 ;;
    --) shift; break ;;
    *) echo "goal11.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
    esac
    shift
done
# options with spaces are not supported: render's options have none
extra="$*"
variants=${RT_ACCEL:-$extra}
. "$here/common.sh"
exe=$(rt_exp_binary goal11.sh "$build")
if [ "$quick" = 1 ]; then
    RT_SIZE=${RT_SIZE:-80x45} RT_REF_SPP=${RT_REF_SPP:-16} RT_SEEDS=${RT_SEEDS:-1 2}
    RT_NS=${RT_NS:-4} RT_SCENES=${RT_SCENES:-builtin:cornell}
fi
[ -n "$out" ] || out=$here/results/goal11_cpu-$(date -u +%Y%m%dT%H%M%SZ).md
rt_exp_output goal11.sh "$out" "$overwrite"
mkdir -p "$cache" || { echo "goal11.sh: $cache: cannot create the reference cache" >&2; exit 2; }
size=${RT_SIZE:-320x180}
bounces=${RT_BOUNCES:-2}
env=${RT_ENV:-1,1,1}
ns=${RT_NS:-4 16}
seeds=${RT_SEEDS:-1 2 3 4 5}
ref_spp=${RT_REF_SPP:-1024}
ref_seed=${RT_REF_SEED:-1000}
threads=${RT_THREADS:-$(nproc)}
for s in $seeds; do
    [ "$s" != "$ref_seed" ] || { echo "goal11.sh: RT_REF_SEED $ref_seed is one of RT_SEEDS" >&2; exit 2; }
done
shared=$(cd "$here/../.." && pwd)/shared/scenes
scenes=${RT_SCENES:-$(find "$shared" -name '*.glb' -o -name '*.gltf' | sort | tr '\n' ' ')}
khash=$("$exe" --version | sed -n 's/^kernel sources fnv64 //p')
[ -n "$khash" ] || { echo "goal11.sh: $exe --version names no kernel source hash" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
rows=$tmp/rows.tsv
: >"$rows"
common="--size $size --bounces $bounces --env $env --threads $threads --quiet"

# ms SCENE_STATS: timings.render_ms of a --stats file
ms() { /usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["timings"]["render_ms"])' "$1"; }

# reference SCENE: prints the cached reference's path, rendering it first when missing
reference() {
    rt_exp_reference "$exe" "$cache" "$1" "$size" "$bounces" "$env" "$ref_spp" "$ref_seed" "$khash" \
        "$threads" goal11
}

# table: the markdown table of the rows so far, into $out (rewritten after every scene, so an
# interrupted run leaves the scenes it finished)
table() {
    /usr/bin/python3 - "$rows" "$size" "$bounces" "$env" "$ref_spp" "$ref_seed" "$seeds" "$khash" \
    "$threads" "$variants" "$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores" \
    "$("$exe" --version | head -n 1 | cut -d' ' -f2-)" >"$tmp/table.md" <<'PY'
import json, math, statistics, sys, time
(rows, size, bounces, env, ref_spp, ref_seed, seeds, khash, threads, extra, machine,
 version) = sys.argv[1:]
w, h = (int(v) for v in size.split("x"))
runs = {}
ref_ms = {}
for line in open(rows):
    name, n, s, cfg, t, rt, dj = line.rstrip("\n").split("\t")
    d = json.load(open(dj))
    psnr = math.inf if d["psnr"] is None else d["psnr"]
    runs.setdefault((name, int(n)), {}).setdefault(cfg, []).append(
        (float(t), psnr, d["rmse"], round(d["over_20"] * w * h / 100.0)))
    ref_ms[name] = float(rt)
med = statistics.median
print("# Issue 11's goal: accelerated default vs full resolution against a converged reference")
print()
labels = extra.split(";")
print("CPU backend, %s, --bounces %s, --env %s, %s threads; accel N = `--indirect-scale 2 --spp 4N`"
      " plus the options in the table's second column (none: the defaults)," % (size, bounces, env, threads))
print("full N = `--indirect-scale 1 --spp N`; seeds %s; reference `--indirect-scale 1 --spp %s"
      " --seed %s` (kernels fnv64 %s)." % (", ".join(seeds.split()), ref_spp, ref_seed, khash))
print("PSNR of 8-bit sRGB from `ropetrace diff --json` against the reference, min..max over the seeds;")
print("margin = min(accel) - max(full); ms = median timings.render_ms over the seeds' runs;")
print("over 20 % = pixels with a channel off by more than 20 % of 255 (median over the seeds).")
print("Machine: %s (shared with other jobs); ropetrace %s; %s." % (
    machine, version, time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())))
print()
print("| scene | accel options | N | accel PSNR | full PSNR | margin dB | accel ms | full ms | ms ratio | accel >20 % | full >20 % | (a) | (b) | (c) |")
print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|:-:|:-:|:-:|")
ok = {"a": 0, "b": 0, "c": 0}
total = 0
noise = {}
for (name, n), c in runs.items():
    f = c["full"]
    pf = [r[1] for r in f]
    tf, of = med(r[0] for r in f), med(r[3] for r in f)
    # full N is unbiased: mse = var/N + var/ref_spp, so two N give var (below)
    noise.setdefault(name, {})[n] = statistics.fmean(r[2] ** 2 for r in f)
    for i, label in enumerate(labels, 1):
        a = c.get("accel%d" % i)
        if not a:
            continue
        pa = [r[1] for r in a]
        ta, oa = med(r[0] for r in a), med(r[3] for r in a)
        margin = min(pa) - max(pf)
        checks = (margin >= 0, ta <= tf, oa <= of)
        for k, v in zip("abc", checks):
            ok[k] += v
        total += 1
        print("| %s | %s | %d | %.2f..%.2f | %.2f..%.2f | %+.2f | %.0f | %.0f | %.2f | %g | %g | %s | %s | %s |" % (
            name, ("`%s`" % label.strip()) if label.strip() else "(defaults)", n, min(pa), max(pa),
            min(pf), max(pf), margin, ta, tf, ta / tf, oa, of,
            *("yes" if v else "**no**" for v in checks)))
print()
print("Rows meeting (a): %d/%d, (b): %d/%d, (c): %d/%d." % (ok["a"], total, ok["b"], total, ok["c"], total))
print()
print("References' own noise (estimate): full N is unbiased, so its mean squared error against the")
print("reference is var/N + var/%s; two N give the per-sample variance var and the reference's own" % ref_spp)
print("error var/%s, shown as the PSNR the reference has against the true image (8-bit sRGB is" % ref_spp)
print("nonlinear: an estimate). Reference render_ms is the cached render's own.")
print()
print("| scene | reference PSNR vs truth (est.) | reference render_ms |")
print("|---|---:|---:|")
for name, m in noise.items():
    ns = sorted(m)
    if len(ns) < 2:
        print("| %s | (needs two N) | %.0f |" % (name, ref_ms[name]))
        continue
    lo, hi = ns[0], ns[-1]
    var = (m[lo] - m[hi]) / (1.0 / lo - 1.0 / hi)
    est = var / float(ref_spp)
    txt = "%.1f dB" % (10 * math.log10(100.0 ** 2 / est)) if est > 0 else "(below the seeds' spread)"
    print("| %s | %s | %.0f |" % (name, txt, ref_ms[name]))
PY

    cp "$tmp/table.md" "$out.tmp.$$" && mv "$out.tmp.$$" "$out"
}

k=0
for scene in $scenes; do
    name=$(echo "$scene" | sed "s|^$shared/||")
    ref=$(reference "$scene")
    ref_ms=$(ms "$ref.json")
    for n in $ns; do
        for s in $seeds; do
            echo "goal11: $name N=$n seed $s" >&2
            v=0
            printf '%s\n' "$variants" | tr ';' '\n' >"$tmp/variants"
            # full first, then each accelerated configuration (v = its line in $tmp/variants)
            while [ "$v" -le "$(wc -l <"$tmp/variants")" ]; do
                if [ "$v" = 0 ]; then
                    cfg=full opts="--indirect-scale 1 --spp $n"
                else
                    cfg=accel$v opts="--indirect-scale 2 --spp $((4 * n)) $(sed -n "${v}p" "$tmp/variants")"
                fi
                v=$((v + 1))
                k=$((k + 1))
                "$exe" render "$scene" $common $opts --seed "$s" --stats "$tmp/s.json" \
                    -o "$tmp/i.exr" >/dev/null
                "$exe" diff "$ref.exr" "$tmp/i.exr" --json >"$tmp/d_$k.json"
                printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$name" "$n" "$s" "$cfg" "$(ms "$tmp/s.json")" \
                    "$ref_ms" "$tmp/d_$k.json" >>"$rows"
            done
        done
    done
    table
done

echo "wrote $out" >&2
