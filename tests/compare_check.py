#!/usr/bin/python3
"""compare_check.py MODE ROPETRACE SHARED_DIR - `ropetrace compare` and `pixel --backend both`.

identical SCENE [ARGS...]: compare exits 0, reports 0 differing pixels in every pass, explains
    the centre pixel and the busiest one (primary + every bounce of path 0: the GL and CPU step
    logs equal event for event) and the step-log variant's images equal the normal programs'.
perturbed: a node that the centre pixel's primary ray enters on builtin:cornell (taken from that
    ray's GL step log, not written here) is moved off its box on GL only by the run-time define
    RT_GL_DEFINES=RT_PERTURB_NODE=N; compare must exit 1 and report the divergence at a visit of
    node N (GL: box miss, CPU: box hit) of the centre pixel (compare --pixel), at the event where
    that pixel's log first visits N.
"""
import json
import os
import re
import subprocess
import sys

ARGS = ["--size", "32x18", "--spp", "1"]


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def run(cmd, env=None):
    print("$ " + " ".join(cmd), flush=True)
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    sys.stdout.write(p.stdout)
    sys.stdout.write(p.stderr)
    return p


def scene_path(shared, s):
    return s if s.startswith("builtin:") else os.path.join(shared, "scenes", s)


def identical(exe, shared, scene, extra):
    p = run([exe, "compare", scene_path(shared, scene)] + ARGS + extra)
    if p.returncode != 0:
        fail("compare exited %d, expected 0" % p.returncode)
    out = p.stdout
    for what in ("gbuffer", "indirect", "final"):
        if not re.search(r"^%s: 0 of \d+ " % what, out, re.M):
            fail("%s: pixels differ" % what)
    m = re.search(r"explained: the centre pixel \((\d+), (\d+)\) and the pixel with the most nodes visited", out)
    if not m:
        fail("no explained pixels")
    blocks = re.findall(r"^pixel: \((\d+), (\d+)\)$", out, re.M)
    if len(blocks) < 1 or blocks[0] != m.groups():
        fail("the centre pixel was not explained")
    # one primary log and one log per bounce, each identical with events, per explained pixel
    bounces = 2
    logs = re.findall(r"result: identical\n\s+events: (\d+)", out)
    if len(logs) != len(blocks) * (1 + bounces):
        fail("%d identical logs for %d pixels x %d rays" % (len(logs), len(blocks), 1 + bounces))
    if int(logs[0]) == 0:
        fail("the centre pixel's primary log is empty: nothing was compared")
    if "step-log variant: every pass image identical" not in out or "compare: identical" not in out:
        fail("the step-log variant or the summary")
    print("ok: %s, %d pixels x %d logs identical event for event" % (scene, len(blocks), 1 + bounces))


def events_before_first_visit(steps, index):
    """The event index of the first visit of node_index: the steps list folds each HIT event
    into the triangle step before it ("closest so far")."""
    k = 0
    for s in steps:
        if s["step"] == "visit" and s.get("node_index") == index:
            return k
        k += 1 + (s["step"] == "tri" and s.get("result") == "closest so far")
    return None


def perturbed(exe, shared):
    scene = "builtin:cornell"
    cx, cy = 16, 9
    p = run([exe, "pixel", scene, "--pixel", "%d,%d" % (cx, cy), "--backend", "gl", "--steps", "--json"] + ARGS)
    if p.returncode != 0:
        fail("pixel --backend gl exited %d" % p.returncode)
    steps = json.loads(p.stdout)["primary"]["steps"]
    # an inner node of a mesh tree that the ray enters below the root (the root would make every
    # ray into that mesh diverge at once)
    cand = [s for s in steps if s["step"] == "visit" and s["tree"] == "mesh" and s["kind"] == "inner" and s["box"] == "hit"]
    if not cand:
        fail("the centre ray enters no inner mesh node")
    n = cand[1 if len(cand) > 1 else 0]["node_index"]
    env = dict(os.environ, RT_GL_DEFINES="RT_PERTURB_NODE=%d" % n)
    p = run([exe, "compare", scene, "--pixel", "%d,%d" % (cx, cy)] + ARGS, env=env)
    if p.returncode != 1:
        fail("perturbed compare exited %d, expected 1" % p.returncode)
    out = p.stdout
    if not re.search(r"^final: [1-9]\d* of ", out, re.M):
        fail("the perturbed node changed no final pixel")
    m = re.search(r"^primary:\n\s+result: DIFFERENT\n\s+event: (\d+)\n\s+cpu: (.*)\n\s+gl: (.*)$", out, re.M)
    if not m:
        fail("no primary divergence reported")
    event, cpu, gl = int(m.group(1)), m.group(2), m.group(3)
    for side, text, box in (("cpu", cpu, "box hit"), ("gl", gl, "box miss")):
        if "node_index %d," % n not in text or box not in text or "source core/kernels/traverse.h:" not in text:
            fail("%s side: expected node_index %d with '%s' and the kernel line: %s" % (side, n, box, text))
    # the pixel's unperturbed log: the divergence is its first visit of node n
    want = events_before_first_visit(steps, n)
    if want != event:
        fail("divergence reported at event %d, the pixel's first visit of node %d is event %s" % (event, n, want))
    px, py = cx, cy
    print("ok: RT_PERTURB_NODE=%d reported at pixel (%d, %d), event %d" % (n, px, py, event))


def main(argv):
    mode, exe, shared = argv[1], argv[2], argv[3]
    if mode == "identical":
        identical(exe, shared, argv[4], argv[5:])
    elif mode == "perturbed":
        perturbed(exe, shared)
    else:
        fail("unknown mode " + mode)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
