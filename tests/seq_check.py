#!/usr/bin/python3
"""CLI checks of `ropetrace render --frames` sequences (tests/seq.cmake runs one per test).

usage: seq_check.py CHECK ROPETRACE WORKDIR SCENE [BACKEND...]
  alone     a 3-frame sequence (--start 0.3 --fps 2.5) on each BACKEND: every frame is
            bit-identical (all EXR channels, oiiotool --diff --fail 0) to `render --time t_k
            --frame k` alone, t_k = 0.3 + k / 2.5 computed in double as the renderer does; with two
            backends, frame k of one equals frame k of the other; the frames differ from each
            other; --stats has one "frames" entry per frame with its time; each EXR header
            records its own time and frame
  frame     `--frame 0` is the image without --frame, `--frame 1` is not (noise keyed by frame)
  upload    GL: SCENE is static, the second SCENE (argument after it) moves: after the first
            frame a static scene uploads the same few bytes every frame (the frame constants) and
            its scene tree is left as it is ("none"); a moving one uploads more than that, far less
            than its first frame, and refits or rebuilds
  aov       `--aov-stats` with a 3-frame sequence (fixed rope order on every backend): each frame's
            EXR has the statistics channels and its "frames" entry a "traced" object (rays in
            every pass, nodes changing as the scene moves), the top level none; the colours equal
            the frame rendered alone; with two backends every channel, statistics included, and
            every frame's "traced" are equal
"""
import json
import os
import re
import subprocess
import sys

failures = 0
COMMON = ["--size", "24x16", "--spp", "2", "--bounces", "2", "--quiet"]


def check(cond, msg):
    global failures
    if not cond:
        failures += 1
        print("FAIL:", msg)
    else:
        print("ok:", msg)


def run(*args):
    print("$", " ".join(str(a) for a in args))
    r = subprocess.run([str(a) for a in args], capture_output=True, text=True)
    if r.stdout:
        print(r.stdout.rstrip())
    if r.stderr:
        print(r.stderr.rstrip())
    return r


def same(a, b):
    """Every channel of two EXR files equal (oiiotool's largest error 0)."""
    r = run("oiiotool", "--fail", "0", "--warn", "0", a, b, "--diff")
    return r.returncode == 0


def header_config(path):
    info = run("oiiotool", "--info", "-v", path).stdout
    m = re.search(r'ropetrace\.configuration: "(.*)"\s*$', info, re.M)
    if not m:
        return {}
    return json.loads(m.group(1).encode().decode("unicode_escape"))


def check_alone(exe, wd, scene, backends):
    start, fps, n = 0.3, 2.5, 3
    times = [start + k / fps for k in range(n)]
    for be in backends:
        pat, stats = wd + "/" + be + "_%02d.exr", wd + "/" + be + ".json"
        r = run(exe, "render", scene, "--backend", be, *COMMON, "--frames", n, "--start", repr(start), "--fps",
                repr(fps), "-o", pat, "--stats", stats)
        check(r.returncode == 0, be + ": the sequence renders")
        if r.returncode != 0:
            continue
        st = json.load(open(stats))
        fr = st.get("frames", [])
        check([f.get("frame") for f in fr] == list(range(n)) and [f.get("time") for f in fr] == times,
              be + ": --stats frames carry index and time %s" % times)
        check(all(set(f) >= {"scene_tree", "mesh_update_us", "upload_bytes", "timings"} for f in fr)
              and all(set(f["scene_tree"]) >= {"us", "method", "sah"} for f in fr), be + ": frame entry keys")
        for k, t in enumerate(times):
            seq = pat.replace("%02d", "%02d" % k)
            cfg = header_config(seq)
            check(cfg.get("time") == t and cfg.get("frame") == k, "%s: %s header: time %r frame %r" % (
                be, os.path.basename(seq), cfg.get("time"), cfg.get("frame")))
            alone = wd + "/%s_alone_%d.exr" % (be, k)
            r = run(exe, "render", scene, "--backend", be, *COMMON, "--time", repr(t), "--frame", k, "-o", alone)
            check(r.returncode == 0 and same(seq, alone), "%s: frame %d equals --time %r --frame %d alone" % (
                be, k, t, k))
        check(not same(pat.replace("%02d", "00"), pat.replace("%02d", "02")), be + ": frames 0 and 2 differ")
    if len(backends) == 2:
        for k in range(n):
            a, b = (wd + "/" + be + "_%02d.exr" % k for be in backends)
            check(same(a, b), "frame %d: %s equals %s" % (k, backends[0], backends[1]))


def check_frame(exe, wd, scene, backends):
    for be in backends:
        outs = [wd + "/%s_f%s.exr" % (be, f) for f in ("none", "0", "1")]
        run(exe, "render", scene, "--backend", be, *COMMON, "-o", outs[0])
        run(exe, "render", scene, "--backend", be, *COMMON, "--frame", "0", "-o", outs[1])
        run(exe, "render", scene, "--backend", be, *COMMON, "--frame", "1", "-o", outs[2])
        check(all(os.path.isfile(o) for o in outs), be + ": three renders")
        check(same(outs[0], outs[1]), be + ": --frame 0 is the image without --frame")
        check(not same(outs[0], outs[2]), be + ": --frame 1 draws other random numbers")


def upload_frames(exe, wd, scene, tag):
    stats = wd + "/" + tag + ".json"
    r = run(exe, "render", scene, "--backend", "gl", *COMMON, "--frames", "3", "--fps", "2", "-o",
            wd + "/" + tag + "_%d.exr", "--stats", stats)
    check(r.returncode == 0, tag + ": the gl sequence renders")
    return json.load(open(stats))["frames"] if r.returncode == 0 else []


def check_upload(exe, wd, scene, backends):
    static, moving = upload_frames(exe, wd, scene, "static"), upload_frames(exe, wd, backends[0], "moving")
    if len(static) != 3 or len(moving) != 3:
        return
    consts = static[1]["upload_bytes"]
    check(static[2]["upload_bytes"] == consts and 0 < consts < 1024,
          "static: frames 1 and 2 upload %d and %d bytes (the frame constants)" % (consts, static[2]["upload_bytes"]))
    check([f["scene_tree"]["method"] for f in static] == ["build", "none", "none"], "static: the tree is left as built")
    for f in moving[1:]:
        check(consts < f["upload_bytes"] < moving[0]["upload_bytes"] / 10,
              "moving: frame %d uploads %d bytes (frame 0: %d)" % (f["frame"], f["upload_bytes"], moving[0]["upload_bytes"]))
        check(f["scene_tree"]["method"] in ("refit", "rebuild"), "moving: frame %d updates its tree" % f["frame"])


def check_aov(exe, wd, scene, backends):
    n, fps, traced = 3, 2.0, {}
    for be in backends:
        pat, stats = wd + "/aov_" + be + "_%d.exr", wd + "/aov_" + be + ".json"
        r = run(exe, "render", scene, "--backend", be, "--rope-order", "fixed", *COMMON, "--frames", n, "--fps",
                repr(fps), "--aov-stats", "-o", pat, "--stats", stats)
        check(r.returncode == 0, be + ": the sequence renders with --aov-stats")
        if r.returncode != 0:
            continue
        st = json.load(open(stats))
        fr = st.get("frames", [])
        check("traced" not in st, be + ": no top-level traced in a sequence's --stats")
        tr = [f.get("traced", {}) for f in fr]
        traced[be] = tr
        check(len(tr) == n and all(t.get(p, {}).get("rays", 0) > 0 for t in tr for p in ("gbuffer", "indirect")),
              be + ": every frame entry has traced rays for the G-buffer and indirect passes")
        nodes = [t.get("indirect", {}).get("nodes") for t in tr]
        check(len(set(nodes)) > 1, be + ": the indirect pass's nodes change over the frames %s" % nodes)
        for k in range(n):
            seq = pat.replace("%d", str(k))
            info = run("oiiotool", "--info", "-v", seq).stdout
            check("stats.primary.nodes" in info and "stats.bounce1.rays" in info, "%s: frame %d has the statistics channels" % (be, k))
            alone = wd + "/aov_%s_alone_%d.exr" % (be, k)
            r = run(exe, "render", scene, "--backend", be, "--rope-order", "fixed", *COMMON, "--time", repr(k / fps),
                    "--frame", k, "-o", alone)
            r2 = run("oiiotool", "--fail", "0", "--warn", "0", seq, "--ch", "R,G,B", alone, "--ch", "R,G,B", "--diff")
            check(r.returncode == 0 and r2.returncode == 0, "%s: frame %d's colours equal the frame alone" % (be, k))
    if len(backends) == 2 and len(traced) == 2:
        for k in range(n):
            a, b = (wd + "/aov_%s_%d.exr" % (be, k) for be in backends)
            check(same(a, b), "frame %d: every channel of %s equals %s's" % (k, backends[0], backends[1]))
        check(traced[backends[0]] == traced[backends[1]], "the frames' traced totals are equal on both backends")


def main():
    name, exe, wd, scene = sys.argv[1:5]
    backends = sys.argv[5:] or ["cpu"]
    os.makedirs(wd, exist_ok=True)
    {"alone": check_alone, "frame": check_frame, "upload": check_upload, "aov": check_aov}[name](exe, wd, scene, backends)
    print("%d failure(s)" % failures)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
