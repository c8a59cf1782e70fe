#!/usr/bin/python3
"""pareto.py - issue 11's Pareto experiment: speed against error per scene.

For every scene, bounces B and configuration family (indirect scale 1; scales 2 and 4 with every
--upsample mode) and spp in the grid, renders once on the CPU (320x180, --env 1,1,1, seed 1) and
compares the image with the converged reference of (scene, size, B, env) from the cache that
experiments/goal11.sh shares (common.sh rt_exp_reference: --indirect-scale 1 --spp RT_REF_SPP
--seed RT_REF_SEED, keyed by the kernels' source hash). Writes into OUT/:
  pareto.csv   one row per render: configuration, per-pass ms and render_ms from --stats, the
               `ropetrace diff --json` statistics against the reference (the paper's mean, std,
               mean+2std, max; RMSE, PSNR, pixels over 1/5/20 %), on_front (1: on the scene's
               (render_ms, RMSE) Pareto front for that B)
  summary.md   per scene and B: the front's configurations, fastest first
  SCENE_bB.png error (RMSE, % of 255) against render_ms, log-log, one curve per family over spp,
               the front marked (needs Debian's python3-matplotlib; without it only CSV and
               Markdown are written, with a note)
--spp is the indirect pass's samples per pixel: at scale s a configuration casts spp / s^2
paths per full-resolution pixel. Timings are single runs on a shared machine (+-15 %).
"""
import argparse
import csv
import datetime
import json
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
MODES = ["nearest", "bilinear", "joint-bilateral", "retrace"]
PASSES = ["gbuffer", "indirect", "rows", "cols", "retrace", "compose"]
STATS = ["mean", "std", "mean_plus_2std", "max", "rmse", "psnr", "over_1", "over_5", "over_20"]


def fail(msg):
    print("pareto.py: " + msg, file=sys.stderr)
    sys.exit(2)


def families(scales):
    out = [("1", "none", [])] if 1 in scales else []
    for s in scales:
        if s > 1:
            out += [("%d" % s, m, ["--upsample", m]) for m in MODES]
    return out


def front(points):
    """indices of the points no other point beats in both time and error"""
    keep = []
    for i, (t, e) in enumerate(points):
        if not any((t2 <= t and e2 <= e) and (t2 < t or e2 < e) for t2, e2 in points):
            keep.append(i)
    return keep


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(HERE, "..", "build", "release"))
    ap.add_argument("--cache", default=os.path.join(HERE, "..", "out", "references"))
    ap.add_argument("--out", help="output directory (default experiments/results/pareto-<UTC time>; "
                    "must not exist)")
    ap.add_argument("--quick", action="store_true",
                    help="builtin:cornell, 80x45, spp 1 4, bounces 2, reference 16 spp: checks the script")
    a = ap.parse_args()
    exe = os.path.join(a.build, "ropetrace")
    if not os.access(exe, os.X_OK):
        fail("%s: no ropetrace executable (build it: cmake --preset release && cmake --build "
             "--preset release, or give --build DIR)" % exe)
    env = os.environ
    shared = os.path.normpath(os.path.join(HERE, "..", "..", "shared", "scenes"))
    if a.quick:
        scenes, size, spps, bounces, ref_spp = ["builtin:cornell"], "80x45", [1, 4], [2], "16"
    else:
        scenes = sorted(os.path.join(d, f) for d, _, fs in os.walk(shared) for f in fs
                        if f.endswith((".glb", ".gltf")))
        size, spps, bounces, ref_spp = "320x180", [1, 4, 16, 64], [1, 2], "1024"
    scenes = env.get("RT_SCENES", "").split() or scenes
    size = env.get("RT_SIZE", size)
    spps = [int(v) for v in env.get("RT_SPPS", "").split()] or spps
    bounces = [int(v) for v in env.get("RT_BOUNCES", "").split()] or bounces
    scales = [int(v) for v in env.get("RT_SCALES", "1 2 4").split()]
    ref_spp = env.get("RT_REF_SPP", ref_spp)
    ref_seed = env.get("RT_REF_SEED", "1000")
    envr = env.get("RT_ENV", "1,1,1")
    threads = env.get("RT_THREADS", str(os.cpu_count() or 1))
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y%m%dT%H%M%SZ")
    out = a.out or os.path.join(HERE, "results", "pareto-" + stamp)
    if os.path.exists(out):
        fail("%s exists: give a new --out directory" % out)
    if not os.path.isdir(os.path.dirname(os.path.abspath(out))):
        fail("%s: its directory does not exist" % out)
    os.makedirs(a.cache, exist_ok=True)
    version = subprocess.run([exe, "--version"], capture_output=True, text=True, check=True).stdout
    khash = version.split("fnv64 ")[1].split()[0]
    tmp = tempfile.mkdtemp()
    work = out + ".tmp"
    os.makedirs(work)
    rows = []
    try:
        for scene in scenes:
            name = os.path.relpath(scene, shared) if scene.startswith(shared) else scene
            for b in bounces:
                ref = subprocess.run(
                    ["sh", "-c", '. "$0"; rt_exp_reference "$@"', os.path.join(HERE, "common.sh"), exe,
                     a.cache, scene, size, str(b), envr, ref_spp, ref_seed, khash, threads, "pareto"],
                    capture_output=True, text=True)
                if ref.returncode:
                    fail("%s: the reference failed: %s" % (scene, ref.stderr.strip()))
                ref = ref.stdout.strip() + ".exr"
                for scale, mode, opts in families(scales):
                    for spp in spps:
                        print("pareto: %s b%d scale %s %s spp %d" % (name, b, scale, mode, spp), file=sys.stderr)
                        img, st = os.path.join(tmp, "i.exr"), os.path.join(tmp, "s.json")
                        subprocess.run([exe, "render", scene, "--size", size, "--bounces", str(b), "--env", envr,
                                        "--threads", threads, "--quiet", "--seed", "1", "--spp", str(spp),
                                        "--indirect-scale", scale, *opts, "--stats", st, "-o", img],
                                       check=True, stdout=subprocess.DEVNULL)
                        t = json.load(open(st))["timings"]
                        d = json.loads(subprocess.run([exe, "diff", ref, img, "--json"], capture_output=True,
                                                      text=True, check=True).stdout)
                        row = {"scene": name, "bounces": b, "scale": scale, "upsample": mode, "spp": spp}
                        row.update({p + "_ms": t.get(p + "_ms", 0.0) for p in PASSES})
                        row["render_ms"] = t["render_ms"]
                        row.update({k: ("inf" if d[k] is None else d[k]) for k in STATS})
                        rows.append(row)
        groups = {}
        for i, r in enumerate(rows):
            groups.setdefault((r["scene"], r["bounces"]), []).append(i)
        for idx in groups.values():
            on = front([(rows[i]["render_ms"], rows[i]["rmse"]) for i in idx])
            for k, i in enumerate(idx):
                rows[i]["on_front"] = int(k in on)
        with open(os.path.join(work, "pareto.csv"), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            w.writerows(rows)
        plots = write_plots(work, rows, groups)
        with open(os.path.join(work, "summary.md"), "w") as f:
            f.write("# Speed against error (issue 11's Pareto experiment)\n\n")
            f.write("CPU backend, %s, --env %s, seed 1, %s threads, one run per point; reference "
                    "`--indirect-scale 1 --spp %s --seed %s` (kernels fnv64 %s); error = RMSE of 8-bit "
                    "sRGB against it, %% of 255. %s; %s.\n\n" % (
                        size, envr, threads, ref_spp, ref_seed, khash, version.splitlines()[0],
                        datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")))
            if not plots:
                f.write("No plots: python3-matplotlib is not installed.\n\n")
            f.write("| scene | bounces | Pareto front, fastest first (scale/upsample/spp: ms, RMSE, PSNR) |\n")
            f.write("|---|---:|---|\n")
            for (scene, b), idx in groups.items():
                pts = sorted((rows[i] for i in idx if rows[i]["on_front"]), key=lambda r: r["render_ms"])
                f.write("| %s | %d | %s |\n" % (scene, b, "; ".join(
                    "%s/%s/%d: %.0f ms, %.2f, %s dB" % (r["scale"], r["upsample"], r["spp"], r["render_ms"],
                                                       r["rmse"], r["psnr"] if r["psnr"] == "inf" else
                                                       "%.1f" % r["psnr"]) for r in pts)))
        os.rename(work, out)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
        shutil.rmtree(work, ignore_errors=True)
    print("wrote %s" % out, file=sys.stderr)


def write_plots(work, rows, groups):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return False
    for (scene, b), idx in groups.items():
        fig, ax = plt.subplots(figsize=(7, 5))
        fams = {}
        for i in idx:
            fams.setdefault((rows[i]["scale"], rows[i]["upsample"]), []).append(rows[i])
        for (scale, mode), rs in fams.items():
            rs.sort(key=lambda r: r["spp"])
            ax.plot([r["render_ms"] for r in rs], [max(r["rmse"], 1e-3) for r in rs], "o-", ms=3,
                    label="scale %s" % scale + ("" if mode == "none" else " " + mode))
        fr = sorted((rows[i] for i in idx if rows[i]["on_front"]), key=lambda r: r["render_ms"])
        ax.plot([r["render_ms"] for r in fr], [max(r["rmse"], 1e-3) for r in fr], "k--", lw=1,
                label="Pareto front")
        ax.scatter([r["render_ms"] for r in fr], [max(r["rmse"], 1e-3) for r in fr], s=60,
                   facecolors="none", edgecolors="k")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("render_ms (CPU, all passes)")
        ax.set_ylabel("RMSE vs converged reference (% of 255)")
        ax.set_title("%s, %d bounces" % (scene, b))
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(work, "%s_b%d.png" % (os.path.basename(scene).split(".")[0].replace(":", "_"), b)),
                    dpi=100)
        plt.close(fig)
    return True


if __name__ == "__main__":
    main()
