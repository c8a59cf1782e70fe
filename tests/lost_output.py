"""lost_output.py EXE WORKDIR - no lost output (issue 5).

Writes a small depth image OUT.png, then starts `ropetrace depth` at a large size writing over it
and kills it with SIGKILL at several moments (while tracing, and while the PNG is written - the
last delays are taken from a timed full run). After every kill OUT.png must be byte-identical to
the earlier image, and the next run must succeed and produce the same file a clean run does.
Temporaries left by a kill (OUT.png.tmp.XXXXXX: a killed process cannot remove them) are counted
and reported; they must never be mistaken for the output or stop the next run."""
import glob, hashlib, os, signal, subprocess, sys, time

exe, work = sys.argv[1], sys.argv[2]
os.makedirs(work, exist_ok=True)
out = os.path.join(work, "out.png")
for f in glob.glob(out + "*"):
    os.remove(f)
big = ["depth", "builtin:cornell", "--size", "2000x2000", "--threads", "2", "-o", out]
failures = []


def digest(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


subprocess.run([exe, "depth", "builtin:cornell", "--size", "64x48", "-o", out], check=True)
before = digest(out)
t0 = time.monotonic()
subprocess.run([exe] + big, check=True)
full = time.monotonic() - t0
reference = digest(out)
subprocess.run([exe, "depth", "builtin:cornell", "--size", "64x48", "-o", out], check=True)
assert digest(out) == before
print("full run %.2f s" % full)
# kills at fixed times (loading, tracing) and as soon as the temporary appears (writing), 0..3 ms
# in; the PNG write of this size is so short that the latter usually finds the run finished.
moments = [("after", 0.05), ("after", 0.3), ("after", full * 0.5)] + [("tmp", k * 0.001) for k in range(4)]
for how, d in moments:
    p = subprocess.Popen([exe] + big, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    if how == "tmp":
        while p.poll() is None and not glob.glob(out + ".tmp.*"):
            time.sleep(0.0002)
    time.sleep(d)
    p.send_signal(signal.SIGKILL)
    rc = p.wait()
    now = digest(out)
    finished = now == reference
    if finished:  # it completed before the kill: put the small image back for the next round
        subprocess.run([exe, "depth", "builtin:cornell", "--size", "64x48", "-o", out], check=True)
    elif now != before:
        failures.append("killed %s %.3f s: out.png is neither the old image nor the new one" % (how, d))
    strays = glob.glob(out + ".tmp.*")
    print("kill %s %.3f s: exit %d, %s, %d temporaries on disk" %
          ("after start" if how == "after" else "after the temporary appeared", d, rc, "run had finished" if finished else "old image intact" if now == before else "OUTPUT DAMAGED",
           len(strays)))
# the next run after all the kills works and gives the clean result
r = subprocess.run([exe] + big, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
if r.returncode != 0 or digest(out) != reference:
    failures.append("the run after the kills failed (%d: %s) or differs" % (r.returncode, r.stderr.strip()))
strays = glob.glob(out + ".tmp.*")
print("after the kills: %d stray temporaries (named %s.tmp.XXXXXX; never read)" % (len(strays), os.path.basename(out)))
for f in strays:
    os.remove(f)
for f in failures:
    print("FAIL:", f, file=sys.stderr)
sys.exit(1 if failures else 0)
