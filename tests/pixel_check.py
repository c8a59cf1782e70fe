#!/usr/bin/env python3
"""pixel_check.py CHECK ROPETRACE OUTDIR SHARED - CLI checks of `ropetrace pixel`.

exact: render EXRs (builtin:cornell at indirect scale 1 and 2, SimpleInstancing at scale 2) and
       require `pixel --compare` to call several pixels equal bit for bit (the comparison is done
       in C against rt_exr_read_rgb, float32 as written); the pixels must include hits, odd
       coordinates (upsampled between samples) and non-black values, and a render with another
       seed must be reported DIFFERENT with exit 1; at scale 2 (the default --upsample retrace)
       some pixels are re-traced and list their spp / 4 re-trace paths.
steps: --steps: the logged node visits equal the statistics (nodes, boxes, tris), the last
       accepted triangle is the reported hit, the text log has the same count; --sample K prints
       only sample K and does not change the value."""
import json
import os
import subprocess
import sys

CHECK, EXE, OUT, SHARED = sys.argv[1:5]
os.makedirs(OUT, exist_ok=True)
# small, untextured (fast to load), 125 instances with non-identity transforms
GLTF = os.path.join(SHARED, "scenes", "simple_instancing", "SimpleInstancing.glb")
fails = []


def run(args, rc=0):
    p = subprocess.run([EXE] + args, capture_output=True, text=True)
    if p.returncode != rc:
        fails.append(f"exit {p.returncode}, expected {rc}: {' '.join(args)}\n{p.stderr}")
    return p


def pixel_json(cfg, x, y, extra=(), rc=0):
    p = run(["pixel"] + cfg + ["--quiet", "--json", "--pixel", f"{x},{y}"] + list(extra), rc)
    return json.loads(p.stdout) if p.returncode == 0 or p.stdout.strip() else None


def check(cond, msg):
    if not cond:
        fails.append(msg)


def exact():
    cornell = ["builtin:cornell", "--size", "64x48", "--spp", "16"]
    gltf = [GLTF, "--size", "80x48", "--spp", "4", "--env", "0.8,0.7,0.6"]
    cases = [  # (configuration, indirect scale, pixels)
        (cornell + ["--seed", "3", "--indirect-scale", "2"], 2,
         [(31, 23), (7, 5), (20, 30), (63, 47), (45, 12), (49, 11), (17, 27), (33, 19)]),
        (cornell + ["--seed", "3", "--indirect-scale", "1"], 1, [(0, 0), (20, 20), (30, 40), (12, 8)]),
        (gltf, 2, [(40, 24), (41, 25), (50, 35), (45, 27)]),
    ]
    for n, (cfg, scale, pixels) in enumerate(cases):
        exr = os.path.join(OUT, f"case{n}.exr")
        run(["render"] + cfg + ["--quiet", "-o", exr])
        hits = odd = lit = retraced = 0
        for x, y in pixels:
            d = pixel_json(cfg, x, y, ["--compare", exr])
            if d is None:
                continue
            check(d["compare"]["result"] == "equal", f"case {n} ({x},{y}): {d['compare']} vs {d['compose']}")
            check(d["compare"]["exr"] == d["compose"][:3], f"case {n} ({x},{y}): JSON values differ")
            check("run" in d, f"case {n}: no run record")
            hit = d["gbuffer"].get("inst") is not None
            hits += hit
            odd += hit and (x % 2 == 1 or y % 2 == 1)
            lit += hit and max(d["indirect"]["value"][:3]) > 0
            if "retrace" in d["upsample"]:
                retraced += 1
                spp = int(cfg[cfg.index("--spp") + 1])
                got = len(d["upsample"].get("retrace_samples", []))
                check(got == max(spp // 4, 1), f"case {n} ({x},{y}): {got} re-trace paths listed, spp {spp}")
        check(hits >= 3 and lit >= 2, f"case {n}: only {hits} hits, {lit} with indirect light: a weak test")
        check(n != 0 or retraced >= 2, f"case {n}: {retraced} re-traced pixels: the re-trace pass is untested")
        check(scale == 1 or odd >= 1, f"case {n}: no odd hit pixel (nothing between upsampling samples)")
    # the comparison can fail: another seed changes the indirect light
    other = os.path.join(OUT, "seed4.exr")
    run(["render"] + cornell + ["--seed", "4", "--quiet", "-o", other])
    p = run(["pixel"] + cornell + ["--seed", "3"] + ["--quiet", "--pixel", "31,23", "--compare", other], rc=1)
    check("DIFFERENT" in p.stdout and p.stderr.count("\n") == 1, f"seed 4: {p.stdout[-200:]} {p.stderr}")


def steps():
    cfg_c = ["builtin:cornell", "--size", "64x48", "--spp", "3"]
    cfg_h = [GLTF, "--size", "80x48", "--spp", "1", "--env", "0.8,0.7,0.6"]
    instanced = 0
    for cfg, (x, y) in [(cfg_c, (31, 23)), (cfg_c, (2, 45)), (cfg_h, (40, 24)), (cfg_h, (20, 20))]:
        d = pixel_json(cfg, x, y, ["--steps"])
        if d is None:
            continue
        pr = d["primary"]
        st = pr["stats"]
        visits = [s for s in pr["steps"] if s["step"] == "visit"]
        tris = [s for s in pr["steps"] if s["step"] == "tri"]
        check(len(visits) == st["nodes"] == st["boxes"] == pr["step_nodes"],
              f"({x},{y}): {len(visits)} visits logged, stats {st}")
        check(len(tris) == st["tris"], f"({x},{y}): {len(tris)} tri steps, stats {st}")
        check(len(visits) > 0 and visits[0]["tree"] == "scene" and visits[0]["node"] == 0,
              f"({x},{y}): the log does not start at the scene root")
        acc = [s for s in tris if s["result"] == "closest so far"]
        if pr["hit"]["result"] == "hit":
            check(acc and acc[-1]["t"] == pr["hit"]["t"] and acc[-1]["prim"] == pr["hit"]["prim"],
                  f"({x},{y}): last accepted triangle {acc[-1:]} is not the hit {pr['hit']}")
        else:
            check(not acc, f"({x},{y}): a miss with accepted triangles")
        instanced += any("object_to_world" in s for s in pr["steps"])
        if cfg is cfg_h and pr["hit"]["result"] == "hit":
            text = run(["pixel"] + cfg + ["--quiet", "--steps", "--pixel", f"{x},{y}"]).stdout
            check(text.count("step visit") == st["nodes"], f"({x},{y}): text log has {text.count('step visit')} visits")
    check(instanced >= 1, "no step log entered a non-identity instance transform")
    full = pixel_json(cfg_c, 31, 23)
    one = pixel_json(cfg_c, 31, 23, ["--sample", "2"])
    if full and one:
        check([s["sample"] for s in full["indirect"]["samples"]] == [0, 1, 2], "not all samples printed")
        check([s["sample"] for s in one["indirect"]["samples"]] == [2], "--sample 2 printed others")
        check(one["indirect"]["samples"][0] == full["indirect"]["samples"][2], "--sample 2 differs")
        check(one["compose"] == full["compose"], "--sample changed the value")
        b = full["indirect"]["samples"][0]["bounces"]
        check(b and all(k in b[0] for k in ("lobe", "weight", "throughput", "ray", "hit", "radiance")),
              f"bounce record incomplete: {b[:1]}")


{"exact": exact, "steps": steps}[CHECK]()
for f in fails:
    print("FAIL:", f)
print("ok" if not fails else f"{len(fails)} failures")
sys.exit(1 if fails else 0)
