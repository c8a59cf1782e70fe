#!/usr/bin/env python3
"""cli_check.py ROPETRACE WORKDIR CHECK - functional checks of the ropetrace CLI (stdlib only).

CHECK is one of:
  rays       triangles + rays on builtin:cornell: the hits of `rays` (cpu, and embree when built)
             equal a float64 brute force over the `triangles` output (t within tolerance, hit/miss)
  badrays    malformed ray files exit 2 with one line naming the file and the record index
  bvhjson    `bvh --json` is one JSON object with the documented keys and a run record
  depth      `depth` writes PNGs of the requested size (depth and heat map)
  diff       `diff` on two PNGs written here that differ in known pixels: --fail-above exit codes
             0/1/2, the worst pixels in order with coordinates and values, --map's size and
             levels, --csv and --json agree
  envdefault a scene without emitters and no --env: one warning, white environment, recorded as
             defaulted in --stats; --env 0,0,0 and a scene with an emitter keep black, no warning
  camera     the camera recorded in --stats: default framing, --eye/--target/--up/--fov, glTF
             --camera 0 equal to the file's first camera (Cameras.gltf); pixel records what render records;
             --camera K out of range names the file and the count; depth takes the same options
  animrays   `rays --time T` on BoxAnimated at three times equals a brute force over
             `triangles --time T` (cpu and embree)
  outputs    an unwritable output of render/depth/triangles/rays/bvh fails (exit 2, one line
             naming the path) before the scene is loaded
  lazyimage  OpenImageIO is loaded only by a command that reads or writes an 8-bit image (the
             dynamic loader's LD_DEBUG=files log): not by bvh or an EXR-only render
  builders   --builder ploc and --max-leaf: range errors exit 2 with one line; naive and binned
             default to one triangle per leaf (the same tree as --max-leaf 1); ploc's hits are
             the same for rays --threads 1 and 2; leaf histograms stay within --max-leaf
The optional fourth argument is the shared directory (RT_SHARED_DIR) for the glTF scenes.
"""
import csv, io, json, math, os, random, struct, subprocess, sys, zlib

exe, work, check = sys.argv[1], sys.argv[2], sys.argv[3]
shared = sys.argv[4] if len(sys.argv) > 4 else None
os.makedirs(work, exist_ok=True)
failures = []


def fail(msg):
    failures.append(msg)
    print("FAIL:", msg, file=sys.stderr)


def run(args, want=0):
    p = subprocess.run([exe] + args, capture_output=True, text=True)
    if p.returncode != want:
        fail("%s: exit %d, expected %d; stderr: %s" % (" ".join(args), p.returncode, want, p.stderr.strip()))
    return p


def read_tris(path):
    data = open(path, "rb").read()
    if len(data) % 36:
        fail("%s: size %d is not a multiple of 36" % (path, len(data)))
    return [struct.unpack_from("<9f", data, o) for o in range(0, len(data) - len(data) % 36, 36)]


def intersect(o, d, tri):
    """float64 Moller-Trumbore: (t, b1, b2) or None"""
    v0, v1, v2 = tri[0:3], tri[3:6], tri[6:9]
    e1 = [v1[k] - v0[k] for k in range(3)]
    e2 = [v2[k] - v0[k] for k in range(3)]
    p = [d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2], d[0] * e2[1] - d[1] * e2[0]]
    det = sum(e1[k] * p[k] for k in range(3))
    if det == 0.0:
        return None
    s = [o[k] - v0[k] for k in range(3)]
    b1 = sum(s[k] * p[k] for k in range(3)) / det
    q = [s[1] * e1[2] - s[2] * e1[1], s[2] * e1[0] - s[0] * e1[2], s[0] * e1[1] - s[1] * e1[0]]
    b2 = sum(d[k] * q[k] for k in range(3)) / det
    t = sum(e2[k] * q[k] for k in range(3)) / det
    return t, b1, b2


def scene_triangles(scene, extra, tag):
    """`triangles SCENE EXTRA` and their bounds (lo, hi per axis), or None (a failure) if there are none."""
    tri_path = os.path.join(work, tag + "_tris.bin")
    run(["triangles", scene, "-o", tri_path] + extra)
    tris = read_tris(tri_path)
    if not tris:
        fail("%s has no triangles" % scene)
        return None
    lo = [min(t[k + 3 * a] for t in tris for a in range(3)) for k in range(3)]
    hi = [max(t[k + 3 * a] for t in tris for a in range(3)) for k in range(3)]
    return tris, lo, hi


def write_rays(rays, tag):
    """The records as float32 ray files (ox oy oz dx dy dz tmin tmax), their path."""
    rays_path = os.path.join(work, tag + "_rays.bin")
    with open(rays_path, "wb") as f:
        for r in rays:
            f.write(struct.pack("<8f", *r))
    return rays_path


def rays_vs_triangles(scene, extra, tag, min_hits):
    """The hits of `rays SCENE EXTRA` (cpu, embree) against a brute force over `triangles SCENE EXTRA`."""
    st = scene_triangles(scene, extra, tag)
    if not st:
        return
    tris, lo, hi = st
    rng = random.Random(12345)
    ctr = [(lo[k] + hi[k]) / 2 for k in range(3)]
    rays = []
    # aimed at triangle centroids from points inside the room, plus random directions
    for i in range(300):
        o = [lo[k] + (hi[k] - lo[k]) * (0.05 + 0.9 * rng.random()) for k in range(3)]
        if i % 3:
            t = tris[rng.randrange(len(tris))]
            c = [(t[k] + t[k + 3] + t[k + 6]) / 3 for k in range(3)]
            d = [(c[k] - o[k]) * rng.uniform(0.5, 2.0) for k in range(3)]
        else:
            d = [rng.gauss(0, 1) for _ in range(3)]
        tmax = math.inf if i % 5 else rng.uniform(0.0, 2.0)
        rays.append(o + d + [0.0, tmax])
    rays = [[struct.unpack("<f", struct.pack("<f", x))[0] for x in r] for r in rays]
    rays_path = write_rays(rays, tag)
    help_text = run(["rays", "--help"]).stdout
    backends = ["cpu"] + ([] if "not in this build" in help_text else ["embree"])
    for backend in backends:
        hits_path = os.path.join(work, "%s_hits_%s.bin" % (tag, backend))
        p = run(["rays", scene, "--rays", rays_path, "--hits", hits_path,
                 "--backend", backend, "--stats"] + extra)
        if backend == "cpu" and "rays/s" not in p.stdout:
            fail("--stats printed no rays/s: %r" % p.stdout)
        data = open(hits_path, "rb").read()
        if len(data) != 20 * len(rays):
            fail("%s: %d bytes for %d rays" % (hits_path, len(data), len(rays)))
            continue
        nhit = 0
        for i, r in enumerate(rays):
            t, u, v, prim, inst = struct.unpack_from("<3f2I", data, 20 * i)
            o, d, tmin, tmax = r[0:3], r[3:6], r[6], r[7]
            best = math.inf
            for tri in tris:
                h = intersect(o, d, tri)
                if h and tmin <= h[0] <= tmax and min(h[1], h[2], 1 - h[1] - h[2]) >= 0:
                    best = min(best, h[0])
            dl = math.sqrt(sum(x * x for x in d))
            tol = (1e-4 * max(1.0, best * dl) + 1e-6 * (math.sqrt(sum(x * x for x in o)) + best * dl)) / dl
            if math.isinf(best) != math.isinf(t) or (not math.isinf(t) and abs(t - best) > tol):
                fail("%s ray %d: t %r, brute force %r" % (backend, i, t, best))
            if math.isinf(t) != (prim == 0xFFFFFFFF and inst == 0xFFFFFFFF):
                fail("%s ray %d: t %r with prim %#x inst %#x" % (backend, i, t, prim, inst))
            nhit += not math.isinf(t)
        if nhit < min_hits * len(rays):
            fail("%s %s: only %d of %d rays hit" % (scene, backend, nhit, len(rays)))
        # any-hit: occluded exactly where closest hit found something
        any_path = hits_path + ".any"
        run(["rays", scene, "--rays", rays_path, "--hits", any_path, "--backend", backend, "--any-hit"] + extra)
        adata = open(any_path, "rb").read()
        for i in range(len(rays)):
            t = struct.unpack_from("<f", data, 20 * i)[0]
            ta = struct.unpack_from("<f", adata, 20 * i)[0]
            if (ta == 0.0) != (not math.isinf(t)):
                fail("%s ray %d: any-hit t %r but closest t %r" % (backend, i, ta, t))
        print("rays %s %s %s: %d rays, %d hits, brute force agrees" % (scene, " ".join(extra), backend, len(rays), nhit))


def check_rays():
    rays_vs_triangles("builtin:cornell", [], "cornell", 0.5)  # a closed room: most rays hit


def check_animrays():
    """Posed scenes: rays --time T traces the triangles that triangles --time T writes."""
    box = os.path.join(shared, "scenes", "box_animated", "BoxAnimated.glb")
    for t in ("0.5", "1.9", "3.0"):
        rays_vs_triangles(box, ["--time", t, "--quiet"], "box_%s" % t, 0.3)


def rays_cpu_vs_embree(scene, extra, tag):
    """`rays SCENE EXTRA` on the roped traversal and on Embree, over rays aimed at the triangles of
    `triangles SCENE EXTRA`: the same hit (prim, inst) wherever t is not a near tie, t within
    rays_vs_triangles' tolerance, misses alike. For scenes too large for the Python brute force."""
    st = scene_triangles(scene, extra, tag)
    if not st:
        return
    tris, lo, hi = st
    rng = random.Random(777)
    rays = []
    for i in range(400):
        o = [lo[k] + (hi[k] - lo[k]) * (-0.5 + 2.0 * rng.random()) for k in range(3)]
        t = tris[rng.randrange(len(tris))]
        c = [(t[k] + t[k + 3] + t[k + 6]) / 3 for k in range(3)]
        rays.append(o + [c[k] - o[k] for k in range(3)] + [0.0, math.inf])
    rays_path = write_rays(rays, tag)
    if "not in this build" in run(["rays", "--help"]).stdout:
        print("rays %s: no Embree in this build, skipped" % scene)
        return
    hits = {}
    for backend in ("cpu", "embree"):
        out = os.path.join(work, "%s_hits_%s.bin" % (tag, backend))
        run(["rays", scene, "--rays", rays_path, "--hits", out, "--backend", backend] + extra)
        hits[backend] = open(out, "rb").read()
    nhit = 0
    for i in range(len(rays)):
        a = struct.unpack_from("<3f2I", hits["cpu"], 20 * i)
        b = struct.unpack_from("<3f2I", hits["embree"], 20 * i)
        if math.isinf(a[0]) != math.isinf(b[0]):
            fail("%s ray %d: roped t %r, embree t %r" % (tag, i, a[0], b[0]))
            continue
        if math.isinf(a[0]):
            continue
        nhit += 1
        # rays_vs_triangles' tolerance: Embree's float instance transforms round differently
        r = rays[i]
        dl = math.sqrt(sum(x * x for x in r[3:6]))
        tol = (1e-4 * max(1.0, a[0] * dl) + 1e-6 * (math.sqrt(sum(x * x for x in r[0:3])) + a[0] * dl)) / dl
        if abs(a[0] - b[0]) > tol:
            fail("%s ray %d: roped t %r, embree t %r" % (tag, i, a[0], b[0]))
        elif a[3:] != b[3:] and abs(a[0] - b[0]) > 1e-7 * a[0]:
            fail("%s ray %d: roped (prim, inst) %r, embree %r at t %r" % (tag, i, a[3:], b[3:], a[0]))
    if nhit < 0.5 * len(rays):
        fail("%s: only %d of %d rays hit" % (tag, nhit, len(rays)))
    print("rays %s %s: %d rays, %d hits, roped = embree" % (scene, " ".join(extra), len(rays), nhit))


def check_skinrays():
    """Skinned and morphed scenes posed at several times (issue 12 item 4): rays --time traces the
    triangles that triangles --time writes (Fox and AnimatedMorphCube by brute force, CesiumMan and
    RecursiveSkeletons roped against Embree)."""
    fox = os.path.join(shared, "scenes", "fox", "Fox.glb")
    for anim, t in (("0", "1.7"), ("1", "0.3"), ("2", "0.55")):
        rays_vs_triangles(fox, ["--time", t, "--animation", anim, "--quiet"], "fox_%s_%s" % (anim, t), 0.3)
    cube = "/usr/share/assimp/models/glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf"
    if os.path.exists(cube):
        for t in ("0.6", "1.4"):
            rays_vs_triangles(cube, ["--time", t, "--quiet"], "morphcube_%s" % t, 0.2)
    man = os.path.join(shared, "scenes", "cesium_man", "CesiumMan.glb")
    skel = os.path.join(shared, "scenes", "recursive_skeletons", "RecursiveSkeletons.glb")
    for scene, times in ((man, ("0.4", "1.3", "2.0")), (skel, ("0.25", "1.5"))):
        for t in times:
            rays_cpu_vs_embree(scene, ["--time", t, "--quiet"], "%s_%s" % (os.path.basename(scene), t))


def check_badrays():
    good = struct.pack("<8f", 0, 0, 0, 1, 0, 0, 0, math.inf)
    cases = {
        "size.bin": good + b"\0",
        "tmin.bin": good + struct.pack("<8f", 0, 0, 0, 1, 0, 0, 2, 1),
        "nan_origin.bin": good + good + struct.pack("<8f", math.nan, 0, 0, 1, 0, 0, 0, 1),
        "inf_dir.bin": struct.pack("<8f", 0, 0, 0, math.inf, 0, 0, 0, 1),
        "zero_dir.bin": good + struct.pack("<8f", 0, 0, 0, 0, 0, 0, 0, 1),
    }
    index = {"size.bin": "1", "tmin.bin": "1", "nan_origin.bin": "2", "inf_dir.bin": "0", "zero_dir.bin": "1"}
    for name, data in cases.items():
        path = os.path.join(work, name)
        open(path, "wb").write(data)
        out = os.path.join(work, name + ".hits")
        p = run(["rays", "builtin:cornell", "--rays", path, "--hits", out], want=2)
        lines = p.stderr.strip().splitlines()
        if len(lines) != 1 or path not in lines[0] or ("record " + index[name]) not in lines[0]:
            fail("%s: expected one line naming the file and record %s, got %r" % (name, index[name], p.stderr))
        if os.path.exists(out):
            fail("%s: a hits file was written for refused input" % name)
        print("badrays %s -> %s" % (name, lines[0] if lines else ""))


def check_bvhjson():
    for builder in ("binned", "naive"):
        p = run(["bvh", "builtin:cornell", "--builder", builder, "--repeat", "3", "--json", "--per-mesh"])
        try:
            j = json.loads(p.stdout)
        except ValueError as e:
            fail("bvh --json output is not JSON: %s: %r" % (e, p.stdout[:200]))
            continue
        for k in ("builder", "triangles", "build_us_median", "build_us_mean", "nodes", "depth", "sah", "run", "per_mesh"):
            if k not in j:
                fail("bvh --json: key %s missing" % k)
        run_rec = j.get("run", {})
        for k in ("version", "commit", "cpu", "threads", "configuration"):
            if k not in run_rec:
                fail("bvh --json run record: key %s missing" % k)
        if j.get("builder") != builder:
            fail("bvh --json: builder %r, expected %r" % (j.get("builder"), builder))
        if not j.get("triangles", 0) > 0 or not j.get("nodes", 0) >= 2 * j.get("triangles", 0) - 1:
            fail("bvh --json: %d nodes for %d triangles" % (j.get("nodes", 0), j.get("triangles", 0)))
        path = os.path.join(work, "bvh_%s.json" % builder)
        run(["bvh", "builtin:cornell", "--builder", builder, "--json=" + path])
        try:
            if json.load(open(path)).get("builder") != builder:
                fail("%s: builder is not %s" % (path, builder))
        except (OSError, ValueError) as e:
            fail("bvh --json=FILE: %s" % e)
        print("bvh --json %s: %d triangles, %d nodes, depth %d, sah %.3f, %.1f us median"
              % (builder, j.get("triangles", 0), j.get("nodes", 0), j.get("depth", 0), j.get("sah", 0.0),
                 j.get("build_us_median", 0.0)))


def bvh_json(args):
    p = run(["bvh"] + args + ["--json", "--quiet"])
    try:
        return json.loads(p.stdout)
    except ValueError as e:
        fail("bvh %s --json: not JSON: %s" % (" ".join(args), e))
        return {}


def tree_key(j):
    return (j.get("nodes"), j.get("depth"), j.get("sah"), j.get("scene_sah"), j.get("leaf_sizes"))


def check_builders():
    for cmd, bad in (("bvh", "0"), ("bvh", "16"), ("rays", "x")):
        args = [cmd, "builtin:cornell", "--max-leaf", bad] + (["--rays", "r", "--hits", "h"] if cmd == "rays" else [])
        p = run(args, want=2)
        lines = p.stderr.strip().splitlines()
        if len(lines) != 1 or "--max-leaf" not in lines[0]:
            fail("%s: expected one line naming --max-leaf, got %r" % (" ".join(args), p.stderr))
    run(["bvh", "builtin:cornell", "--builder", "ploc", "--ploc-radius", "65"], want=2)
    scene = "builtin:cornell"
    for builder in ("naive", "binned"):
        d, one = bvh_json([scene, "--builder", builder]), bvh_json([scene, "--builder", builder, "--max-leaf", "1"])
        if tree_key(d) != tree_key(one) or list(d.get("leaf_sizes", {})) != ["1"]:
            fail("%s: default tree %r differs from --max-leaf 1's %r" % (builder, tree_key(d), tree_key(one)))
        if d.get("run", {}).get("configuration", {}).get("max_leaf") != 1:
            fail("%s: configuration max_leaf is not 1" % builder)
    for leaf in ("1", "15"):
        a = bvh_json([scene, "--builder", "ploc", "--max-leaf", leaf])
        sizes = [int(k) for k in a.get("leaf_sizes", {})]
        if not sizes or max(sizes) > int(leaf) or sum(int(k) * v for k, v in a["leaf_sizes"].items()) != a.get("triangles"):
            fail("ploc --max-leaf %s: leaf sizes %r for %r triangles" % (leaf, a.get("leaf_sizes"), a.get("triangles")))
        print("bvh ploc --max-leaf %s: %d nodes, sah %.3f, leaves %r" % (leaf, a.get("nodes", 0), a.get("sah", 0.0),
                                                                        a.get("leaf_sizes")))
    # hits: the same for both thread counts (the builders run on one thread, so bvh refuses
    # --threads; the traversal is per ray)
    tris = os.path.join(work, "tris.bin")
    run(["triangles", scene, "-o", tris])
    t = read_tris(tris)
    rng = random.Random(7)
    lo = [min(v[k + 3 * i] for v in t for i in range(3)) for k in range(3)]
    hi = [max(v[k + 3 * i] for v in t for i in range(3)) for k in range(3)]
    rays = b"".join(struct.pack("<8f", *[lo[k] + rng.random() * (hi[k] - lo[k]) for k in range(3)],
                                *[rng.gauss(0, 1) for _ in range(3)], 0.0, float("inf")) for _ in range(4000))
    rp = os.path.join(work, "rays.bin")
    open(rp, "wb").write(rays)
    hits = []
    for th in ("1", "2"):
        hp = os.path.join(work, "hits%s.bin" % th)
        run(["rays", scene, "--rays", rp, "--hits", hp, "--builder", "ploc", "--threads", th])
        hits.append(open(hp, "rb").read() if os.path.exists(hp) else b"")
    if hits[0] != hits[1] or not hits[0]:
        fail("ploc: hits differ between --threads 1 and 2")


def png_size(path):
    data = open(path, "rb").read(32)
    if data[:8] != b"\x89PNG\r\n\x1a\n" or data[12:16] != b"IHDR":
        fail("%s is not a PNG" % path)
        return None
    return struct.unpack(">II", data[16:24])


def check_depth():
    for extra, name in (([], "depth.png"), (["--heatmap"], "heat.png")):
        path = os.path.join(work, name)
        run(["depth", "builtin:cornell", "--size", "64x48", "-o", path] + extra)
        size = png_size(path) if os.path.exists(path) else fail("%s not written" % path)
        if size and size != (64, 48):
            fail("%s: size %r, expected (64, 48)" % (path, size))
        leftovers = [f for f in os.listdir(work) if ".tmp" in f]
        if leftovers:
            fail("temporary files left behind: %r" % leftovers)
        print("depth %s: %r" % (name, size))


def png_write(path, w, h, rgb):
    """8-bit RGB, rows top to bottom, filter 0"""
    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data))
    raw = b"".join(b"\0" + bytes(rgb[3 * w * y:3 * w * (y + 1)]) for y in range(h))
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def png_read_rgb8(path):
    """(w, h, flat RGB list) of an 8-bit RGB, non-interlaced PNG (what OpenImageIO writes)"""
    data = open(path, "rb").read()
    pos, idat, hdr = 8, b"", None
    while pos < len(data):
        n, tag = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if tag == b"IHDR":
            hdr = struct.unpack(">IIBBBBB", body)
        elif tag == b"IDAT":
            idat += body
        pos += 12 + n
    w, h, depth, ctype, _, _, interlace = hdr
    if (depth, ctype, interlace) != (8, 2, 0):
        fail("%s: PNG depth %d colour type %d interlace %d, expected 8-bit RGB" % (path, depth, ctype, interlace))
        return w, h, None
    raw, stride, out, prev = zlib.decompress(idat), 3 * w, [], [0] * (3 * w)
    for y in range(h):
        ft, line = raw[y * (stride + 1)], list(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - 3] if i >= 3 else 0
            b, c = prev[i], prev[i - 3] if i >= 3 else 0
            if ft == 1:
                line[i] = (line[i] + a) & 255
            elif ft == 2:
                line[i] = (line[i] + b) & 255
            elif ft == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif ft == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        out += line
        prev = line
    return w, h, out


def check_diff():
    w, h = 7, 5
    a = [(x * 37 + y * 11 + k * 50) % 256 for y in range(h) for x in range(w) for k in range(3)]
    # (x, y, channel, B - A): two ties at the largest |delta| in one row (x decides), one in an
    # earlier row (y decides first), and a single level, the smallest that can differ
    changes = [(3, 2, 1, +40), (5, 1, 0, -40), (1, 2, 1, -40), (0, 4, 2, +10), (6, 4, 0, +1)]
    b = list(a)
    for x, y, k, d in changes:
        i = 3 * (y * w + x) + k
        a[i] = 100  # room for +-40 either way
        b[i] = 100 + d
    pa, pb = os.path.join(work, "a.png"), os.path.join(work, "b.png")
    png_write(pa, w, h, a)
    png_write(pb, w, h, b)
    max_pct = max(abs(d) for *_, d in changes) * 100.0 / 255.0
    want = sorted(changes, key=lambda c: (-abs(c[3]), c[1], c[0]))
    expect_exit(0, ["diff", pa, pa, "--fail-above", "0"])
    expect_exit(0, ["diff", pa, pb])
    expect_exit(1, ["diff", pa, pb, "--fail-above", "0"])
    expect_exit(1, ["diff", pa, pb, "--fail-above", repr(max_pct * (1 - 1e-9))])
    expect_exit(0, ["diff", pa, pb, "--fail-above", repr(max_pct)])
    expect_exit(0, ["diff", pa, pb, "--fail-above", "100"])
    for bad in ("-1", "nan", "inf", "x", ""):
        expect_exit(2, ["diff", pa, pb, "--fail-above", bad])
    for bad in (["--worst", "-1"], ["--worst", "x"], ["--json", "--csv"], ["--map", ""]):
        expect_exit(2, ["diff", pa, pb] + bad)

    text = run(["diff", pa, pb]).stdout.splitlines()
    if len(text) < 11 or not text[5].startswith("  max ") or float(text[5].split()[1]) != round(max_pct, 4):
        fail("diff: the max line is not line 6 with %.4f: %r" % (max_pct, text[:11]))
    rows = [l.split() for l in text if l.startswith("    x ")]
    got = [(int(r[1]), int(r[3])) for r in rows]
    if got != [(x, y) for x, y, *_ in want]:
        fail("diff: worst pixels at %r, expected %r" % (got, [(x, y) for x, y, *_ in want]))
    for r, (x, y, k, d) in zip(rows, want):
        delta = [int(v) for v in r[7:10]]
        va, vb = [int(v) for v in r[11:14]], [int(v) for v in r[15:18]]
        i = 3 * (y * w + x)
        if delta != [d if c == k else 0 for c in range(3)] or va != a[i:i + 3] or vb != b[i:i + 3]:
            fail("diff: worst pixel line %r, expected delta %d in channel %d, A %r, B %r"
                 % (" ".join(r), d, k, a[i:i + 3], b[i:i + 3]))
    two = [l for l in run(["diff", pa, pb, "--worst", "2"]).stdout.splitlines() if l.startswith("    x ")]
    none = [l for l in run(["diff", pa, pb, "--worst", "0"]).stdout.splitlines() if l.startswith("    x ")]
    # the quota at a tied level: 2 of the three pixels at 40 levels, the first by y, then x
    two = [(int(l.split()[1]), int(l.split()[3])) for l in two]
    if two != [(x, y) for x, y, *_ in want[:2]] or none:
        fail("diff --worst 2 listed %r, expected %r; --worst 0 listed %d"
             % (two, [(x, y) for x, y, *_ in want[:2]], len(none)))

    j = json.loads(run(["diff", pa, pb, "--json", "--worst", "10", "--fail-above", "1"], want=1).stdout)
    jw = [(p["x"], p["y"], p["delta"], p["a"], p["b"]) for p in j.get("worst", [])]
    ew = [(x, y, [d if c == k else 0 for c in range(3)], a[3 * (y * w + x):3 * (y * w + x) + 3],
           b[3 * (y * w + x):3 * (y * w + x) + 3]) for x, y, k, d in want]
    if jw != ew or j.get("differing_pixels") != len(changes) or j.get("failed") is not True \
            or j.get("fail_above") != 1 or abs(j.get("max", 0) - max_pct) > 1e-12:
        fail("diff --json: worst %r, differing %r, failed %r, fail_above %r, max %r; expected %r"
             % (jw, j.get("differing_pixels"), j.get("failed"), j.get("fail_above"), j.get("max"), ew))

    c = list(csv.reader(io.StringIO(run(["diff", pa, pb, "--csv", "--worst", "6"]).stdout)))
    if len(c) != 2 or len(c[0]) != len(c[1]):
        fail("diff --csv: %d lines, expected a header and one row of the same length: %r" % (len(c), c))
    else:
        row = dict(zip(c[0], c[1]))
        for k in ("mean", "std", "mean_plus_2std", "min", "max", "rmse", "psnr", "over_1", "over_5", "over_20"):
            if k not in row or float(row[k]) != j.get(k):
                fail("diff --csv: %s = %r, --json says %r" % (k, row.get(k), j.get(k)))
        if (row.get("a"), row.get("b"), row.get("width"), row.get("height")) != (pa, pb, str(w), str(h)):
            fail("diff --csv: a, b, width, height = %r" % ([row.get(k) for k in ("a", "b", "width", "height")],))
        cw = [(int(row["worst%d_x" % n]), int(row["worst%d_y" % n])) for n in range(1, len(want) + 1)]
        if cw != [(x, y) for x, y, *_ in want] or row.get("worst6_x") != "":
            fail("diff --csv: worst pixels %r, worst6_x %r" % (cw, row.get("worst6_x")))
    c = list(csv.reader(io.StringIO(run(["diff", pa, pa, "--csv"]).stdout)))
    if len(c) != 2 or dict(zip(c[0], c[1])).get("psnr") != "inf":
        fail("diff --csv of identical images: psnr is not inf: %r" % c)

    pm = os.path.join(work, "map.png")
    run(["diff", pa, pb, "--map", pm])
    if not os.path.exists(pm):
        fail("diff --map: %s not written" % pm)
        return
    mw, mh, m = png_read_rgb8(pm)
    if (mw, mh) != (w, h):
        fail("diff --map: %dx%d, expected %dx%d" % (mw, mh, w, h))
    elif m is not None:
        for i in range(3 * w * h):
            d = abs(a[i] - b[i])
            level = 0 if d == 0 else int(math.floor(64 + 191 * math.log2(d) / math.log2(255) + 0.5))
            if m[i] != level:
                fail("diff --map: pixel %d channel %d is %d, expected %d for |delta| %d"
                     % (i // 3, i % 3, m[i], level, d))
                break
    leftovers = [f for f in os.listdir(work) if ".tmp" in f]
    if leftovers:
        fail("temporary files left behind: %r" % leftovers)
    if not failures:
        print("diff: %d worst pixels in order, exit codes, --csv, --json and --map (%dx%d) as constructed"
              % (len(want), mw, mh))


def expect_exit(rc, args):
    """exit status rc; a failing run prints exactly one line on stderr, starting 'ropetrace: '"""
    p = run(args, want=rc)
    lines = p.stderr.strip().splitlines()
    if rc != 0 and (len(lines) != 1 or not lines[0].startswith("ropetrace: ")):
        fail("%s: stderr is not one 'ropetrace: ' line: %r" % (" ".join(args), p.stderr))


def scene(rel):
    return os.path.join(shared, "scenes", rel)


def render_stats(args, name):
    """render ARGS --stats: (configuration dict, stderr lines)"""
    st = os.path.join(work, name + ".json")
    p = run(["render"] + args + ["--size", "32x18", "--spp", "1", "--stats", st, "-o",
                                 os.path.join(work, name + ".exr")])
    cfg = json.load(open(st))["configuration"] if os.path.exists(st) else {}
    return cfg, [l for l in p.stderr.splitlines() if l.startswith("ropetrace:")]


def check_envdefault():
    unlit = scene("simple_instancing/SimpleInstancing.glb")
    cfg, err = render_stats([unlit], "unlit")
    warn = [l for l in err if "warning" in l and "--env" in l]
    if len(warn) != 1 or cfg.get("env") != [1, 1, 1] or cfg.get("env_defaulted") != 1:
        fail("no emitter, no --env: want one warning and env [1, 1, 1] defaulted; got %r, %r, %r" % (
            err, cfg.get("env"), cfg.get("env_defaulted")))
    cfg0, err0 = render_stats([unlit, "--env", "0,0,0"], "unlit_black")
    if err0 or cfg0.get("env") != [0, 0, 0] or cfg0.get("env_defaulted") != 0:
        fail("--env 0,0,0: want black, no warning; got %r, %r" % (err0, cfg0.get("env")))
    d = json.loads(run(["diff", os.path.join(work, "unlit.exr"), os.path.join(work, "unlit_black.exr"),
                        "--json"]).stdout or "{}")
    if not d.get("mean", 0) > 0:
        fail("the defaulted environment lights nothing: diff against --env 0,0,0 %r" % d)
    cfgc, errc = render_stats(["builtin:cornell"], "cornell")
    if errc or cfgc.get("env") != [0, 0, 0] or cfgc.get("env_defaulted") != 0:
        fail("builtin:cornell (emitter): want black, no warning; got %r, %r" % (errc, cfgc.get("env")))
    q = run(["render", unlit, "--size", "8x8", "--spp", "1", "--quiet", "--stats",
             os.path.join(work, "q.json")])
    if q.stderr:
        fail("--quiet still warns: %r" % q.stderr)
    print("envdefault: warning %r" % warn)


def unit(v):
    n = math.sqrt(sum(x * x for x in v))
    return [x / n for x in v]


def close(a, b, tol=1e-9):
    return all(abs(x - y) <= tol * max(1.0, abs(y)) for x, y in zip(a, b))


def check_camera():
    unlit = scene("simple_instancing/SimpleInstancing.glb")
    cfg, _ = render_stats([unlit, "--env", "1,1,1"], "default")
    cam = cfg.get("camera", {})
    if cam.get("source") != "default" or cam.get("index") is not None or abs(cam.get("yfov_deg", 0) - 45) > 1e-9:
        fail("default framing: %r" % cam)
    else:
        dirv = unit([cam["target"][k] - cam["eye"][k] for k in range(3)])
        if not close(dirv, cam["dir"], 1e-6):
            fail("default framing: target - eye %r is not dir %r" % (dirv, cam["dir"]))
    eye, target, up = [3.0, 4.0, 5.0], [0.5, 0.25, -1.0], [0.0, 0.0, 1.0]
    cfg, _ = render_stats([unlit, "--env", "1,1,1", "--eye", "3,4,5", "--target", "0.5,0.25,-1", "--up", "0,0,1",
                           "--fov", "30"], "cli")
    cam = cfg.get("camera", {})
    d = unit([target[k] - eye[k] for k in range(3)])
    u = [up[k] - sum(up[i] * d[i] for i in range(3)) * d[k] for k in range(3)]
    if (cam.get("source") != "cli" or not close(cam.get("eye", []), eye) or not close(cam.get("target", []), target)
            or not close(cam.get("dir", []), d) or not close(cam.get("up", []), unit(u))
            or abs(cam.get("yfov_deg", 0) - 30) > 1e-9):
        fail("--eye/--target/--up/--fov: %r" % cam)
    # two cameras: 0 perspective (node 1, at 0.5, 0.5, 3 looking down -Z, yfov 0.7, aspect 1), 1 orthographic
    cams = "/usr/share/assimp/models/glTF2/cameras/Cameras.gltf"
    first, _ = render_stats([cams, "--env", "1,1,1"], "cams")
    k0, _ = render_stats([cams, "--env", "1,1,1", "--camera", "0"], "cams0")
    c = first.get("camera", {})
    if c.get("source") != "file" or c != k0.get("camera") or c.get("index") != 0 or \
            not close(c.get("eye", []), [0.5, 0.5, 3]) or not close(c.get("dir", []), [0, 0, -1]) or \
            abs(c.get("yfov_deg", 0) - math.degrees(0.7)) > 1e-9 or c.get("aspect") != 1:
        fail("Cameras.gltf: the file's first camera %r vs --camera 0 %r" % (c, k0.get("camera")))
    p = run(["render", cams, "--camera", "2", "-o", os.path.join(work, "x.exr")], want=2)
    if cams not in p.stderr or "2 cameras" not in p.stderr or len(p.stderr.splitlines()) != 1:
        fail("--camera 2 on a file with two cameras: %r" % p.stderr)
    px = run(["pixel", unlit, "--env", "1,1,1", "--size", "32x18", "--spp", "1", "--pixel", "3,4", "--fov", "60",
              "--json"])
    pcam = json.loads(px.stdout or "{}").get("run", {}).get("configuration", {}).get("camera")
    rcfg, _ = render_stats([unlit, "--env", "1,1,1", "--fov", "60"], "fov60")
    if pcam != rcfg.get("camera") or abs(pcam.get("yfov_deg", 0) - 60) > 1e-9:
        fail("pixel records %r, render %r" % (pcam, rcfg.get("camera")))
    dp = run(["depth", unlit, "--size", "32x18", "--eye", "3,4,5", "--target", "0.5,0.25,-1", "-o",
              os.path.join(work, "d.png")])
    if "cli camera" not in dp.stdout:
        fail("depth --eye/--target: %r" % dp.stdout)
    print("camera: default, cli, file 0, pixel = render, depth ok")


def check_outputs():
    missing = os.path.join(work, "no-such-dir")
    blocker = os.path.join(work, "a-file")
    open(blocker, "w").close()
    # the scene does not exist either: the output is checked first, so its error is the one seen
    nosuch = os.path.join(work, "no-such-scene.glb")
    rays = os.path.join(work, "one.rays")
    open(rays, "wb").write(struct.pack("<8f", 0, 0, 0, 0, 0, -1, 0, 1e30))
    for bad in (os.path.join(missing, "x.out"), os.path.join(blocker, "x.out"), work):
        for args in (["render", nosuch, "-o", bad + ".exr"] if bad != work else ["render", nosuch, "-o", bad],
                     ["render", nosuch, "-o", os.path.join(work, "ok.png"), "--stats", bad],
                     ["depth", nosuch, "-o", bad],
                     ["triangles", nosuch, "-o", bad],
                     ["rays", nosuch, "--rays", rays, "--hits", bad],
                     ["bvh", nosuch, "--json=" + bad]):
            p = run(args, want=2)
            lines = p.stderr.splitlines()
            if len(lines) != 1 or bad not in lines[0] or nosuch in lines[0]:
                fail("%s: want one line naming %s; got %r" % (" ".join(args), bad, p.stderr))
    if os.path.exists(os.path.join(work, "ok.png")):
        fail("a render with a bad --stats path wrote its image")
    print("outputs: checked before loading")


def loads_oiio(args):
    env = dict(os.environ, LD_DEBUG="files")
    p = subprocess.run([exe] + args, capture_output=True, text=True, env=env)
    if p.returncode != 0:
        fail("%s: exit %d: %s" % (" ".join(args), p.returncode, p.stderr[-500:]))
    return "libOpenImageIO" in p.stderr


def check_lazyimage():
    for args in (["bvh", "builtin:cornell"],
                 ["render", "builtin:cornell", "--size", "8x8", "--spp", "1", "-o", os.path.join(work, "x.exr")]):
        if loads_oiio(args):
            fail("%s loads OpenImageIO" % " ".join(args))
    if not loads_oiio(["depth", "builtin:cornell", "--size", "8x8", "-o", os.path.join(work, "x.png")]):
        fail("depth -o x.png does not load OpenImageIO: is the log check blind?")
    print("lazyimage: OpenImageIO loaded only for PNG")


{"rays": check_rays, "badrays": check_badrays, "bvhjson": check_bvhjson, "depth": check_depth,
 "lazyimage": check_lazyimage, "diff": check_diff,
 "envdefault": check_envdefault, "builders": check_builders, "camera": check_camera, "outputs": check_outputs,
 "animrays": check_animrays, "skinrays": check_skinrays}[check]()
sys.exit(1 if failures else 0)
