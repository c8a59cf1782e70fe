#!/usr/bin/env python3
"""`render --aov-stats` through the CLI on both backends (2 bounces, 2 spp, scale 2, the fixed rope
order on both): usage: aov_stats_check.py ROPETRACE OIIOTOOL WORKDIR [SCENE [RENDER OPTION...]]
(default builtin:cornell; e.g. a shared scene posed with --time T: the per-pixel node counts of a
posed frame, refit trees included, are the same on both backends)

  channels  each EXR has exactly stats.primary.{nodes,tris,rays} and stats.bounceK.* for K = 1..B,
            and with the re-trace pass (the default --upsample retrace) stats.retrace.bounceK.*;
            a render without --aov-stats has none and its --stats no "traced";
  backends  every stats channel of the CPU's EXR equals the GL's, and the --stats "traced" objects
            are equal; the gl-bench line's gbuffer_traced / indirect_traced / retrace_traced are
            those rays;
  mapping   primary rays sum to the pixel count; each bounce channel is constant over the scale x
            scale block of the low-res pixel it shows, and the blocks' values sum (over K) to the
            indirect pass's traced totals; the retrace channels sum to the re-trace pass's.
Channels are read with oiiotool (uint32 read back as normalised float, scaled back exactly for
counts below 2^24)."""
import json, os, re, subprocess, sys

W, H, SPP, B, S = 32, 18, 2, 2, 2
NAMES = ("nodes", "tris", "rays")
failures = []


def fail(msg):
    failures.append(msg)
    print("FAIL: " + msg)


def run(cmd):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
    if p.returncode != 0:
        print(p.stdout + p.stderr)
        sys.exit("FAIL: exit %d: %s" % (p.returncode, " ".join(cmd)))
    return p


def channels(oiio, path):
    info = run([oiio, "--info", "-v", path]).stdout
    m = re.search(r"channel list: (.*)", info)
    return [c.split(" ")[0] for c in m.group(1).split(", ")] if m else []


def read_stats(oiio, path, work):
    """{channel: [[value per x] per y]} for the stats.* channels of path (in name order, the order
    an EXR stores them in, so the converted file's channels are in the order asked for)"""
    names = sorted(c for c in channels(oiio, path) if c.startswith("stats."))
    tmp = os.path.join(work, "planes.exr")
    run([oiio, path, "--ch", ",".join(names), "--mulc", "4294967295", "-d", "float", "-o", tmp])
    if channels(oiio, tmp) != names:
        fail("%s: oiiotool gave the channels %s for %s" % (path, channels(oiio, tmp), names))
    out = {name: [[0] * W for _ in range(H)] for name in names}
    for line in run([oiio, "--dumpdata", tmp]).stdout.splitlines():
        m = re.match(r"\s*Pixel \((\d+), (\d+)\):(.*)", line)
        if m:
            for name, v in zip(names, m.group(3).split()):
                out[name][int(m.group(2))][int(m.group(1))] = int(round(float(v)))
    return out


def main():
    exe, oiio, work = sys.argv[1:4]
    scene = sys.argv[4] if len(sys.argv) > 4 else "builtin:cornell"
    os.makedirs(work, exist_ok=True)
    base = ["render", scene, "--size", "%dx%d" % (W, H), "--spp", str(SPP), "--bounces", str(B),
            "--indirect-scale", str(S), "--rope-order", "fixed"] + sys.argv[5:]
    out = {}
    for be in ("cpu", "gl"):
        exr, js = os.path.join(work, be + ".exr"), os.path.join(work, be + ".json")
        p = run([exe] + base + ["--backend", be, "--aov-stats", "-o", exr, "--stats", js])
        out[be] = (exr, json.load(open(js)), p.stderr)
    plain_exr, plain_js = os.path.join(work, "plain.exr"), os.path.join(work, "plain.json")
    run([exe] + base + ["--quiet", "-o", plain_exr, "--stats", plain_js])

    extra = sys.argv[5:]
    mode = extra[extra.index("--upsample") + 1] if "--upsample" in extra else "retrace"
    retrace = S > 1 and mode == "retrace"
    want = sorted(["stats.primary." + n for n in NAMES] +
                  ["stats.bounce%d.%s" % (k, n) for k in range(1, B + 1) for n in NAMES] +
                  (["stats.retrace.bounce%d.%s" % (k, n) for k in range(1, B + 1) for n in NAMES] if retrace else []))
    for be, (exr, _, _) in out.items():
        got = sorted(c for c in channels(oiio, exr) if c.startswith("stats."))
        if got != want:
            fail("%s: stats channels %s, want %s" % (be, got, want))
    if any(c.startswith("stats.") for c in channels(oiio, plain_exr)):
        fail("a render without --aov-stats wrote stats channels")
    if "traced" in json.load(open(plain_js)):
        fail("a render without --aov-stats has \"traced\" in --stats")

    tc, tg = out["cpu"][1].get("traced"), out["gl"][1].get("traced")
    if tc is None or tc != tg:
        fail("--stats traced: cpu %s, gl %s" % (tc, tg))
    if tg and ("retrace" in tg) != retrace:
        fail("--stats traced: a retrace entry %s with --upsample %s" % ("retrace" in tg, mode))
    m = re.search(r"gl-bench:.* gbuffer_traced (\d+) indirect_traced (\d+) retrace_traced (\d+)", out["gl"][2])
    if not m:
        fail("no gbuffer_traced/indirect_traced/retrace_traced on the gl-bench line:\n" + out["gl"][2])
    elif tg and (int(m.group(1)), int(m.group(2)), int(m.group(3))) != (
            tg["gbuffer"]["rays"], tg["indirect"]["rays"], tg.get("retrace", {"rays": 0})["rays"]):
        fail("gl-bench traced %s, --stats %s" % (m.groups(), tg))

    planes = {be: read_stats(oiio, exr, work) for be, (exr, _, _) in out.items()}
    for name in want:
        if planes["cpu"].get(name) != planes["gl"].get(name):
            fail("%s differs between the CPU's and the GL's EXR" % name)
    p = planes["cpu"]
    if tc and all(n in p for n in want):
        if sum(map(sum, p["stats.primary.rays"])) != W * H or tc["gbuffer"]["rays"] != W * H:
            fail("primary rays: channel sum %d, traced %d, pixels %d" %
                 (sum(map(sum, p["stats.primary.rays"])), tc["gbuffer"]["rays"], W * H))
        for n in NAMES:
            if sum(map(sum, p["stats.primary." + n])) != tc["gbuffer"][n]:
                fail("stats.primary.%s sums to %d, traced gbuffer %s %d" %
                     (n, sum(map(sum, p["stats.primary." + n])), n, tc["gbuffer"][n]))
            total = 0
            for k in range(1, B + 1):
                ch = p["stats.bounce%d.%s" % (k, n)]
                for y in range(H):
                    for x in range(W):
                        if ch[y][x] != ch[y - y % S][x - x % S]:
                            fail("stats.bounce%d.%s at (%d, %d) is not its block's value" % (k, n, x, y))
                total += sum(ch[y][x] for y in range(0, H, S) for x in range(0, W, S))
            if total != tc["indirect"][n]:
                fail("stats.bounce*.%s blocks sum to %d, traced indirect %s %d" % (n, total, n, tc["indirect"][n]))
            if retrace:
                rtotal = sum(sum(map(sum, p["stats.retrace.bounce%d.%s" % (k, n)])) for k in range(1, B + 1))
                if rtotal != tc["retrace"][n]:
                    fail("stats.retrace.bounce*.%s sum to %d, traced retrace %s %d" % (n, rtotal, n, tc["retrace"][n]))
        if tc["indirect"]["rays"] == 0:
            fail("no indirect ray traced: the check tests nothing")
        if retrace and tc["retrace"]["rays"] == 0:
            fail("no re-trace ray traced: the retrace check tests nothing")
    print("aov_stats_check: traced %s; %d failure(s)" % (tc, len(failures)))
    sys.exit(1 if failures else 0)


main()
