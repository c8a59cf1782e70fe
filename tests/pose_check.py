#!/usr/bin/python3
"""Posed skinned / morphed vertices against values derived from the file (issue 12 item 4).

usage: pose_check.py ROPETRACE WORKDIR SCENE ANIMATION KEY...

SCENE holds one mesh node (CesiumMan, Fox, AnimatedMorphCube). For each KEY (an index into the
key times every channel of ANIMATION shares, so every channel's value there is its stored key value,
no interpolation) the file's JSON and buffers are read here, independently of the loader: node
TRS (the animated ones replaced by the key values), world matrices, joint matrices world(joint) *
inverseBindMatrix, morph weights, and every vertex = sum over JOINTS_n/WEIGHTS_n of
w * J * (p + sum_t w_t d_t) (a skinned node's own transform ignored, a morphed node's applied), in
double with numpy. `triangles SCENE --time t --animation ANIMATION` must give the same triangles
to a tolerance of float rounding (2e-6 of the scene's extent), and differ from the stored pose.
"""
import json
import os
import struct
import subprocess
import sys

import numpy as np

exe, work, scene, anim = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
keys = [int(k) for k in sys.argv[5:]]
os.makedirs(work, exist_ok=True)

CT = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
NC = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}


def load(path):
    data = open(path, "rb").read()
    if data[:4] == b"glTF":
        jl = struct.unpack_from("<I", data, 12)[0]
        j = json.loads(data[20:20 + jl])
        bl = struct.unpack_from("<I", data, 20 + jl)[0]
        bufs = [data[28 + jl:28 + jl + bl]]
    else:
        j = json.loads(data)
        bufs = [open(os.path.join(os.path.dirname(path), b["uri"]), "rb").read() for b in j["buffers"]]
    return j, bufs


j, bufs = load(scene)


def acc(i):
    a = j["accessors"][i]
    bv = j["bufferViews"][a["bufferView"]]
    n, dt = NC[a["type"]], np.dtype(CT[a["componentType"]])
    stride = bv.get("byteStride", n * dt.itemsize)
    base = bv.get("byteOffset", 0) + a.get("byteOffset", 0)
    raw = bufs[bv["buffer"]]
    out = np.array([np.frombuffer(raw, dt, n, base + k * stride) for k in range(a["count"])], dtype=np.float64)
    if a.get("normalized"):
        out /= float(np.iinfo(dt).max)
    return out


def quat(q):
    x, y, z, w = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def local(n, trs):
    if "matrix" in n:
        return np.array(n["matrix"], dtype=np.float64).reshape(4, 4).T
    t, r, s = trs
    m = np.eye(4)
    m[:3, :3] = quat(np.array(r)) * np.array(s)
    m[:3, 3] = t
    return m


nodes = j["nodes"]
parent = {c: i for i, n in enumerate(nodes) for c in n.get("children", [])}
an = j["animations"][anim]
inputs = [acc(an["samplers"][c["sampler"]]["input"])[:, 0].astype(np.float32) for c in an["channels"]]
common = sorted(set(inputs[0]).intersection(*[set(x) for x in inputs[1:]]))
mesh_node = next(i for i, n in enumerate(nodes) if "mesh" in n)
mn = nodes[mesh_node]
mesh = j["meshes"][mn["mesh"]]
failures = 0


def triangles(extra):
    out = os.path.join(work, "tris.bin")
    r = subprocess.run([exe, "triangles", scene, "--quiet", "-o", out] + extra, capture_output=True, text=True)
    if r.returncode != 0:
        print(r.stderr)
        sys.exit(1)
    return np.fromfile(out, np.float32).astype(np.float64).reshape(-1, 9)


still = triangles([])
for key in keys:
    t = float(common[key])
    trs = {i: [list(n.get("translation", [0, 0, 0])), list(n.get("rotation", [0, 0, 0, 1])),
               list(n.get("scale", [1, 1, 1]))] for i, n in enumerate(nodes)}
    weights = list(mn.get("weights", mesh.get("weights", [])))
    for c, inp in zip(an["channels"], inputs):
        k = int(np.nonzero(inp == np.float32(t))[0][0])
        out = acc(an["samplers"][c["sampler"]]["output"])
        path, node = c["target"]["path"], c["target"]["node"]
        if path == "weights":
            nw = len(weights)
            weights = list(out[:, 0][k * nw:(k + 1) * nw])
        else:
            trs[node][["translation", "rotation", "scale"].index(path)] = list(out[k])
    world = {}

    def w_of(i):
        if i not in world:
            m = local(nodes[i], trs[i])
            world[i] = w_of(parent[i]) @ m if i in parent else m
        return world[i]

    posed = []
    for pr in mesh["primitives"]:
        p = acc(pr["attributes"]["POSITION"])
        for ti, tg in enumerate(pr.get("targets", [])):
            if "POSITION" in tg:
                p = p + weights[ti] * acc(tg["POSITION"])
        ph = np.hstack([p, np.ones((len(p), 1))])
        if "skin" in mn:
            sk = j["skins"][mn["skin"]]
            ibm = acc(sk["inverseBindMatrices"]).reshape(-1, 4, 4).transpose(0, 2, 1)
            jm = np.array([w_of(jn) @ ibm[q] for q, jn in enumerate(sk["joints"])])
            v = np.zeros((len(p), 4))
            s = 0
            while "JOINTS_%d" % s in pr["attributes"]:
                jj = acc(pr["attributes"]["JOINTS_%d" % s]).astype(int)
                ww = acc(pr["attributes"]["WEIGHTS_%d" % s])
                for c in range(4):
                    v += ww[:, c:c + 1] * np.einsum("vij,vj->vi", jm[jj[:, c]], ph)
                s += 1
        else:
            v = ph @ w_of(mesh_node).T
        idx = (acc(pr["indices"])[:, 0].astype(int) if "indices" in pr else np.arange(len(p))).reshape(-1, 3)
        posed.append(v[idx][:, :, :3].reshape(-1, 9))
    want = np.vstack(posed)
    got = triangles(["--time", repr(t), "--animation", str(anim)])
    extent = float(np.ptp(want.reshape(-1, 3), axis=0).max())
    err = float(np.abs(got - want).max()) if got.shape == want.shape else float("inf")
    moved = float(np.abs(got - still).max()) if got.shape == still.shape else float("inf")
    ok = err <= 2e-6 * extent and moved > 1e-3 * extent
    failures += not ok
    print("%s: %s key %d (t = %r): %d triangles, largest error %.3g (extent %.3g), %.3g from the stored pose" % (
        "ok" if ok else "FAIL", os.path.basename(scene), key, t, len(want), err, extent, moved))
sys.exit(1 if failures else 0)
