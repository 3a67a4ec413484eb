#!/usr/bin/env python3
"""A glTF scene of any size for loading and solving at scale: a rippled heightfield of n x n cells
(two triangles each, no two coplanar neighbours to merge but by chance) 20 m across, under a
4 m x 4 m emitting quad 6 m up, as one .glb (standard library only).

    python3 benchmarks/heightfield_gltf.py 708 big.glb     # 1 002 530 triangles, 18 MB
    python3 benchmarks/heightfield_gltf.py 224 mid.glb     #   100 354 triangles
    build/release/examples/01_scene_info big.glb            # load and report
    build/release/examples/hrad solve big.glb --stats big.json
"""
import array
import json
import math
import struct
import sys

n = int(sys.argv[1])
out = sys.argv[2]
size = 20.0
pos = array.array('f')
for j in range(n + 1):
    for i in range(n + 1):
        x = size * i / n; z = size * j / n
        y = 0.15 * math.sin(1.7 * x) * math.cos(1.3 * z) + 0.05 * math.sin(7.1 * x + 3.3 * z)
        pos.extend((x, y, z))
idx = array.array('I')
for j in range(n):
    for i in range(n):
        a = j * (n + 1) + i; b = a + 1; c = a + n + 1; d = c + 1
        idx.extend((a, c, b, b, c, d))  # normals up (+y)
# the lamp: a quad at y = 6 facing down
lp = array.array('f', (8, 6, 8, 12, 6, 8, 12, 6, 12, 8, 6, 12))
li = array.array('I', (0, 1, 2, 0, 2, 3))
blobs = [pos.tobytes(), idx.tobytes(), lp.tobytes(), li.tobytes()]
views, off, binary = [], 0, b''
for k, b in enumerate(blobs):
    views.append({"buffer": 0, "byteOffset": off, "byteLength": len(b),
                  "target": 34962 if k % 2 == 0 else 34963})
    binary += b; off += len(b)
    pad = (-len(binary)) % 4; binary += b'\0' * pad; off += pad
lo = [min(pos[0::3]), min(pos[1::3]), min(pos[2::3])]; hi = [max(pos[0::3]), max(pos[1::3]), max(pos[2::3])]
doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1]}],
       "nodes": [{"mesh": 0, "name": "ground"}, {"mesh": 1, "name": "lamp"}],
       "materials": [{"name": "ground", "pbrMetallicRoughness": {"baseColorFactor": [0.6, 0.6, 0.6, 1], "metallicFactor": 0}},
                     {"name": "lamp", "emissiveFactor": [1, 1, 1], "pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1], "metallicFactor": 0}}],
       "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]},
                  {"primitives": [{"attributes": {"POSITION": 2}, "indices": 3, "material": 1}]}],
       "accessors": [{"bufferView": 0, "componentType": 5126, "count": len(pos) // 3, "type": "VEC3", "min": lo, "max": hi},
                     {"bufferView": 1, "componentType": 5125, "count": len(idx), "type": "SCALAR"},
                     {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC3", "min": [8, 6, 8], "max": [12, 6, 12]},
                     {"bufferView": 3, "componentType": 5125, "count": 6, "type": "SCALAR"}],
       "bufferViews": views, "buffers": [{"byteLength": len(binary)}]}
j = json.dumps(doc).encode(); j += b' ' * ((-len(j)) % 4)
with open(out, 'wb') as f:
    f.write(struct.pack('<III', 0x46546C67, 2, 12 + 8 + len(j) + 8 + len(binary)))
    f.write(struct.pack('<II', len(j), 0x4E4F534A)); f.write(j)
    f.write(struct.pack('<II', len(binary), 0x004E4942)); f.write(binary)
print(out, 2 * n * n + 2, "triangles")
