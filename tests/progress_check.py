#!/usr/bin/python3
"""progress_check.py ROPETRACE BACKEND - the progress bar (core/progress.c) of `render`.

On a terminal (a pseudo-terminal from util-linux `script`) a render that runs for more than a
second draws the bar on stderr and clears it at the end; with stderr on a pipe, and with --quiet on
the terminal, no bar is drawn. The image is the same in all three cases. The frame is sized to run
for a few seconds on llvmpipe (GL) or on 2 CPU threads, so the one-second delay is passed.
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

BAR = "] "  # "\r<pass> [====   ]  42%  1.3 s"


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def main():
    exe, backend = sys.argv[1], sys.argv[2]
    script = shutil.which("script")
    if not script:
        print("SKIP: no util-linux script(1) for a pseudo-terminal")
        sys.exit(77)
    tmp = tempfile.mkdtemp()
    spp = "48" if backend == "gl" else "512"
    args = [exe, "render", "builtin:cornell", "--backend", backend, "--size", "160x90", "--spp", spp,
            "--threads", "2"]
    if backend == "gl":
        args.remove("--threads")
        args.remove("2")

    def tty_run(extra, out):
        log = os.path.join(tmp, out + ".log")
        cmd = " ".join(args + extra + ["-o", os.path.join(tmp, out)])
        p = subprocess.run([script, "-qec", cmd, log], stdin=subprocess.DEVNULL, capture_output=True)
        if p.returncode != 0:
            fail("%s: exit %d" % (cmd, p.returncode))
        with open(log, "rb") as f:
            return f.read().decode("utf-8", "replace")

    shown = tty_run([], "tty.exr")
    bars = [s for s in shown.split("\r") if BAR in s and "%" in s]
    if not bars:
        fail("no progress bar on a terminal:\n" + shown[-800:])
    if "\x1b[K" not in shown:
        fail("the bar is not cleared at the end")
    print("terminal: %d bar updates, last: %r" % (len(bars), bars[-1].strip()))
    quiet = tty_run(["--quiet"], "quiet.exr")
    if any(BAR in s and "%" in s for s in quiet.split("\r")):
        fail("--quiet drew a bar:\n" + quiet[-800:])
    p = subprocess.run(args + ["-o", os.path.join(tmp, "pipe.exr")], capture_output=True, text=True)
    if p.returncode != 0 or "\r" in p.stderr:
        fail("stderr on a pipe: exit %d, %r" % (p.returncode, p.stderr[-400:]))
    for other in ("quiet.exr", "pipe.exr"):
        d = subprocess.run([exe, "diff", os.path.join(tmp, "tty.exr"), os.path.join(tmp, other), "--json"],
                           capture_output=True, text=True)
        if d.returncode != 0 or json.loads(d.stdout)["differing_pixels"] != 0:
            fail("%s differs from the terminal's image: %s" % (other, d.stdout.strip()))
    print("ok: %s bar on a terminal only, images identical" % backend)
    shutil.rmtree(tmp)


if __name__ == "__main__":
    main()
