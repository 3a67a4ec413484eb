#!/usr/bin/env python3
"""Writes wall_on_floor.gltf: the lightmap leak scene of hrad's tests and examples.

A 2 m x 2 m floor (y = 0, facing up, lightmap coordinates TEXCOORD_1 = (0.1 + 0.4 x, 0.1 + 0.4 z),
so the chart leaves a border for padding) with a closed box standing on it, x in [0.9, 1.1],
z in [0.2, 1.8], 0.5 m tall, its six faces outward (the bottom one coplanar with the floor), and
a 0.4 m square lamp 1.5 m up facing down. The box has its own lightmap strip. Run it to remake the
file: python3 make_wall_on_floor.py > wall_on_floor.gltf
"""
import base64, json, math, struct

def quad_mesh(quads, uvs):
    pos, uv1, idx = [], [], []
    for q, u in zip(quads, uvs):
        b = len(pos)
        pos += q
        uv1 += u
        idx += [b, b + 1, b + 2, b, b + 2, b + 3]
    return pos, uv1, idx

floor = [[(0, 0, 0), (0, 0, 2), (2, 0, 2), (2, 0, 0)]]  # counter-clockwise seen from +y
floor_uv = [[(0.1 + 0.4 * x, 0.1 + 0.4 * z) for (x, _, z) in floor[0]]]
x0, x1, z0, z1, h = 0.9, 1.1, 0.2, 1.8, 0.5
box = [
    [(x0, h, z0), (x0, h, z1), (x1, h, z1), (x1, h, z0)],  # top, +y
    [(x0, 0, z0), (x1, 0, z0), (x1, 0, z1), (x0, 0, z1)],  # bottom, -y
    [(x0, 0, z0), (x0, 0, z1), (x0, h, z1), (x0, h, z0)],  # -x
    [(x1, 0, z0), (x1, h, z0), (x1, h, z1), (x1, 0, z1)],  # +x
    [(x0, 0, z0), (x0, h, z0), (x1, h, z0), (x1, 0, z0)],  # -z
    [(x0, 0, z1), (x1, 0, z1), (x1, h, z1), (x0, h, z1)],  # +z
]
box_uv = []
for i in range(6):  # six cells of a 3 x 2 grid, each face's corners at its cell's corners
    cx, cy = (i % 3) / 3.0, (i // 3) / 2.0
    box_uv.append([(cx + 0.02, cy + 0.02), (cx + 0.02, cy + 0.48), (cx + 0.313, cy + 0.48),
                   (cx + 0.313, cy + 0.02)])
lamp = [[(0.8, 1.5, 0.8), (1.2, 1.5, 0.8), (1.2, 1.5, 1.2), (0.8, 1.5, 1.2)]]  # facing -y

meshes, blob, views, accessors = [], b"", [], []
def add(data, fmt, comps, target, kind, bounds=False):
    global blob
    offset = len(blob)
    flat = [c for v in data for c in (v if isinstance(v, tuple) else (v,))]
    blob += struct.pack("<%d%s" % (len(flat), fmt), *flat)
    views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(blob) - offset, "target": target})
    a = {"bufferView": len(views) - 1, "componentType": 5126 if fmt == "f" else 5125,
         "count": len(data), "type": kind}
    if bounds:
        a["min"] = [min(v[k] for v in data) for k in range(comps)]
        a["max"] = [max(v[k] for v in data) for k in range(comps)]
    accessors.append(a)
    return len(accessors) - 1

for name, quads, uvs, material in [("floor", floor, floor_uv, 0), ("box", box, box_uv, 1),
                                   ("lamp", lamp, None, 2)]:
    pos, uv1, idx = quad_mesh(quads, uvs or [[(0, 0)] * 4] * len(quads))
    pos = [tuple(float(c) for c in p) for p in pos]
    attrs = {"POSITION": add(pos, "f", 3, 34962, "VEC3", True)}
    if uvs:
        # TEXCOORD_0 too: glTF numbers the sets from 0 (the validator checks it); the same chart.
        attrs["TEXCOORD_0"] = add([tuple(float(c) for c in u) for u in uv1], "f", 2, 34962, "VEC2")
        attrs["TEXCOORD_1"] = attrs["TEXCOORD_0"]
    ind = add(idx, "I", 1, 34963, "SCALAR")
    meshes.append({"name": name, "primitives": [{"attributes": attrs, "indices": ind, "material": material}]})

# A camera at (3.2, 1.6, 3.2) looking at (1, 0.2, 1), +y up: its node's rotation maps -Z there.
eye, at = (3.2, 1.6, 3.2), (1.0, 0.2, 1.0)
f = [a - e for a, e in zip(at, eye)]
n = math.sqrt(sum(c * c for c in f)); f = [c / n for c in f]
z = [-c for c in f]
x = [1 * z[2] - 0 * z[1], 0 * z[0] - 0 * z[2], 0 * z[1] - 1 * z[0]]  # up x z
n = math.sqrt(sum(c * c for c in x)); x = [c / n for c in x]
y = [z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]]
m = [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]]
w = math.sqrt(max(0.0, 1 + m[0][0] + m[1][1] + m[2][2])) / 2
q = [(m[2][1] - m[1][2]) / (4 * w), (m[0][2] - m[2][0]) / (4 * w), (m[1][0] - m[0][1]) / (4 * w), w]

doc = {
    "asset": {"version": "2.0", "generator": "tests/data/gltf/make_wall_on_floor.py (hrad)"},
    "extensionsUsed": ["KHR_materials_emissive_strength"],
    "scene": 0,
    "scenes": [{"name": "wall_on_floor", "nodes": [0, 1, 2, 3]}],
    "nodes": [{"name": "floor", "mesh": 0}, {"name": "box", "mesh": 1}, {"name": "lamp", "mesh": 2},
              {"name": "camera", "camera": 0, "translation": list(eye), "rotation": q}],
    "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.01, "aspectRatio": 1.5}}],
    "meshes": meshes,
    "materials": [
        {"name": "floor", "pbrMetallicRoughness": {"baseColorFactor": [0.7, 0.7, 0.7, 1], "metallicFactor": 0}},
        {"name": "box", "pbrMetallicRoughness": {"baseColorFactor": [0.6, 0.3, 0.2, 1], "metallicFactor": 0}},
        {"name": "lamp", "pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1], "metallicFactor": 0},
         "emissiveFactor": [1, 1, 1], "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 10}}},
    ],
    "buffers": [{"byteLength": len(blob),
                 "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
    "bufferViews": views,
    "accessors": accessors,
}
print(json.dumps(doc, indent=1))
