#!/usr/bin/python3
"""glb_tris.py GLB OUT - every mode-4 (triangles) primitive of every glTF mesh, once, in object
space, as float32 x 9 per triangle (v0 v1 v2). A stand-in loader for the builder measurements
(bin_granularity.sh), so they do not depend on the io module. Only plain (non-sparse) accessors."""
import json, struct, sys
import numpy as np

def main(path, out):
    data = open(path, 'rb').read()
    magic, _, _ = struct.unpack_from('<III', data, 0)
    assert magic == 0x46546C67, 'not a glb'
    off, js, binc = 12, None, None
    while off < len(data):
        ln, typ = struct.unpack_from('<II', data, off)
        chunk = data[off + 8:off + 8 + ln]
        if typ == 0x4E4F534A: js = json.loads(chunk)
        elif typ == 0x004E4942: binc = chunk
        off += 8 + ln
    comp = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
    ncomp = {'SCALAR': 1, 'VEC2': 2, 'VEC3': 3, 'VEC4': 4}
    def acc(i):
        a = js['accessors'][i]
        bv = js['bufferViews'][a['bufferView']]
        dt = np.dtype(comp[a['componentType']])
        n, k = a['count'], ncomp[a['type']]
        start = bv.get('byteOffset', 0) + a.get('byteOffset', 0)
        stride = bv.get('byteStride', 0) or dt.itemsize * k
        raw = np.frombuffer(binc, dtype=np.uint8, count=stride * (n - 1) + dt.itemsize * k, offset=start)
        rows = np.lib.stride_tricks.as_strided(raw, shape=(n, dt.itemsize * k), strides=(stride, 1))
        return np.ascontiguousarray(rows).view(dt).reshape(n, k)
    tris = []
    for mesh in js['meshes']:
        for prim in mesh['primitives']:
            if prim.get('mode', 4) != 4: continue
            pos = acc(prim['attributes']['POSITION']).astype(np.float32)
            idx = acc(prim['indices']).reshape(-1).astype(np.int64) if 'indices' in prim else np.arange(len(pos))
            tris.append(pos[idx.reshape(-1, 3)].reshape(-1, 9))
    t = np.concatenate(tris).astype('<f4')
    t.tofile(out)
    print(f'{path}: {len(t)} triangles -> {out}')

main(sys.argv[1], sys.argv[2])
