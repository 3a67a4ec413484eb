#!/usr/bin/env python3
"""Writes the broken glTF files of tests/data/bad/, one fault each, and expected.txt.

Every file is the same one-quad scene (4 float positions, 6 unsigned-short indices, one node, one
scene) with a single thing broken, so that the error it must give is the error for that thing
and not for something that happens to come first. expected.txt lists, per file, a fragment of the
message the loader must give (tests/data/bad/CMakeLists.txt turns each line into a CTest that runs
`hrad solve FILE` and wants a non-zero exit, the file's name and the fragment). The fuzz replay
test (tests/fuzz) feeds every file to the fuzz harness too, and the fuzzer starts from them.

Only the Python standard library is used. Run it to remake the corpus (it rewrites every file it
owns and nothing else): python3 tests/data/bad/make_bad.py. With --check it writes nothing and
exits 1 if a stored file differs from what it would write (a CTest runs that, so the corpus and
this script cannot drift apart).
"""
import base64, binascii, json, os, struct, sys, zlib

HERE = os.path.dirname(os.path.abspath(__file__))
EXPECTED = []  # (file name, message fragment)
CHECK = "--check" in sys.argv[1:]
DIFFERENT = []  # --check: the files that are not what this script writes

QUAD = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (1.0, 1.0, 0.0), (0.0, 1.0, 0.0)]
QUAD_IDX = [0, 1, 2, 0, 2, 3]


def f32(values):
    return struct.pack("<%df" % len(values), *values)


class Doc:
    """A glTF document and the bytes of its one buffer."""

    def __init__(self, positions=QUAD, indices=QUAD_IDX):
        self.bin = b""
        self.j = {"asset": {"version": "2.0", "generator": "tests/data/bad/make_bad.py (hrad)"},
                  "bufferViews": [], "accessors": []}
        flat = [c for p in positions for c in p]
        pos = self.accessor(self.view(f32(flat)), 5126, len(positions), "VEC3")
        finite = all(abs(c) < float("inf") for c in flat)  # NaN fails this too
        if finite:  # POSITION's min and max, as the spec asks
            self.j["accessors"][pos]["min"] = [min(p[k] for p in positions) for k in range(3)]
            self.j["accessors"][pos]["max"] = [max(p[k] for p in positions) for k in range(3)]
        prim = {"attributes": {"POSITION": pos}}
        if indices is not None:
            prim["indices"] = self.accessor(
                self.view(struct.pack("<%dH" % len(indices), *indices)), 5123, len(indices),
                "SCALAR")
        self.j["meshes"] = [{"name": "quad", "primitives": [prim]}]
        self.j["nodes"] = [{"name": "holder", "mesh": 0}]
        self.j["scenes"] = [{"nodes": [0]}]
        self.j["scene"] = 0

    def view(self, data):
        while len(self.bin) % 4:
            self.bin += b"\0"
        self.j["bufferViews"].append({"buffer": 0, "byteOffset": len(self.bin),
                                      "byteLength": len(data)})
        self.bin += data
        return len(self.j["bufferViews"]) - 1

    def accessor(self, view, ctype, count, kind):
        a = {"componentType": ctype, "count": count, "type": kind}
        if view is not None:
            a["bufferView"] = view
        self.j["accessors"].append(a)
        return len(self.j["accessors"]) - 1

    def textured(self, image):
        """Gives the quad a material whose baseColorTexture is `image` (a glTF image object)."""
        self.j["images"] = [image]
        self.j["textures"] = [{"source": 0}]
        self.j["materials"] = [{"name": "m",
                                "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
        self.j["meshes"][0]["primitives"][0]["material"] = 0

    def gltf_bytes(self, buffer_uri=None):
        d = json.loads(json.dumps(self.j))
        if self.bin and "buffers" not in d:
            uri = buffer_uri or ("data:application/octet-stream;base64," +
                                 base64.b64encode(self.bin).decode())
            d["buffers"] = [{"byteLength": len(self.bin), "uri": uri}]
        return json.dumps(d, indent=1).encode()

    def glb_bytes(self):
        d = json.loads(json.dumps(self.j))
        if self.bin and "buffers" not in d:
            d["buffers"] = [{"byteLength": len(self.bin)}]
        text = json.dumps(d, separators=(",", ":")).encode()
        text += b" " * (-len(text) % 4)
        body = self.bin + b"\0" * (-len(self.bin) % 4)
        chunks = struct.pack("<II", len(text), 0x4E4F534A) + text
        if body:
            chunks += struct.pack("<II", len(body), 0x004E4942) + body
        return b"glTF" + struct.pack("<II", 2, 12 + len(chunks)) + chunks


def png(width, height, rgb):
    """An 8-bit RGB PNG; zlib level 0 (stored) gives the same bytes from any zlib."""
    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data +
                struct.pack(">I", binascii.crc32(kind + data) & 0xFFFFFFFF))
    raw = b"".join(b"\0" + bytes(rgb) * width for _ in range(height))
    return (b"\x89PNG\r\n\x1a\n" +
            chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw, 0)) + chunk(b"IEND", b""))


def data_uri(mime, data):
    return "data:%s;base64,%s" % (mime, base64.b64encode(data).decode())


def store(name, data):
    path = os.path.join(HERE, name)
    if CHECK:
        try:
            with open(path, "rb") as f:
                same = f.read() == data
        except OSError:
            same = False
        if not same:
            DIFFERENT.append(name)
    else:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "wb") as f:
            f.write(data)


def write(name, data, fragment):
    store(name, data)
    EXPECTED.append((name, fragment))


def main():
    good = Doc()
    glb = good.glb_bytes()

    # --- the container -------------------------------------------------------------------------
    write("empty.glb", b"", "the file is empty")
    write("truncated.glb", glb[: len(glb) // 2], "truncated: the GLB header declares")
    write("shorter_than_header.glb", b"glTF\x02\0", "shorter than the 12-byte GLB header")
    write("wrong_magic.glb", b"glTX" + glb[4:], "wrong magic")
    write("wrong_version.glb", glb[:4] + struct.pack("<I", 1) + glb[8:],
          "GLB container version 1; only version 2")
    write("json_chunk_past_end.glb", glb[:12] + struct.pack("<I", 0xFFFF) + glb[16:],
          "JSON chunk declares 65535 bytes but only")
    write("first_chunk_not_json.glb", glb[:16] + b"XSON" + glb[20:],
          "the first GLB chunk is not JSON")
    write("not_json.gltf", b'{"asset":', "its JSON is malformed")
    # 10,000 levels: tinygltf's recursive parser overflows its stack on this.
    write("deep_json.gltf", b'{"asset":{"version":"2.0"},"extras":' + b"[" * 10000 +
          b"]" * 10000 + b"}", "nested more than 64 levels deep")
    d = Doc(); d.j["asset"]["version"] = "1.0"
    write("gltf_1_0.gltf", d.gltf_bytes(), "asset.version is '1.0'")
    d = Doc()
    d.j["extensionsUsed"] = ["EXT_made_up"]
    d.j["extensionsRequired"] = ["EXT_made_up"]
    write("unknown_required_extension.gltf", d.gltf_bytes(),
          "requires extension 'EXT_made_up', which hrad does not support")

    # --- buffers and bufferViews --------------------------------------------------------------
    # The .bin it names is not there (make_bad.py never writes one).
    write("missing_bin.gltf", good.gltf_bytes(buffer_uri="missing_bin.bin"), "missing_bin.bin")
    # A uri naming a directory or a device: tinygltf 2.7 would size its buffer by the
    # directory's "length" (2^63 bytes: std::bad_alloc, or ASan's allocation-size-too-big), and
    # fopen() a pipe or a terminal and wait for it forever.
    # (tinygltf looks a uri up under the file's directory, so /dev/zero is reached by going up.)
    write("buffer_uri_directory.gltf", good.gltf_bytes(buffer_uri="."),
          ". : is a directory, not a file")
    write("buffer_uri_dev_zero.gltf", good.gltf_bytes(buffer_uri="../" * 24 + "dev/zero"),
          "dev/zero : is not a regular file (a device, pipe or socket)")
    # A uri that %-decodes to a NUL byte names no file (the OS would see the directory before it).
    write("buffer_uri_percent_00.gltf", good.gltf_bytes(buffer_uri="%00"),
          "File not found : \\x00")
    d = Doc(); d.j["buffers"] = []
    write("no_buffers.gltf", d.gltf_bytes(), "refers to buffer 0, but the file has 0 buffers")
    d = Doc(); d.j["bufferViews"][0]["byteLength"] = len(d.bin) + 64
    write("buffer_shorter_than_view.gltf", d.gltf_bytes(),
          "bufferView 0 (byteOffset 0, byteLength 124) reaches past the end of buffer 0 (60 bytes)")
    d = Doc(); d.j["buffers"] = [{"byteLength": len(d.bin) + 4,
                                  "uri": data_uri("application/octet-stream", d.bin)}]
    write("data_uri_shorter_than_buffer.gltf", d.gltf_bytes(), "Failed to decode 'uri'")
    d = Doc(); d.j["accessors"][0]["bufferView"] = 7
    write("bufferview_missing.gltf", d.gltf_bytes(),
          "accessor 0 (POSITION) refers to bufferView 7, but the file has 2 bufferViews")
    d = Doc(); d.j["bufferViews"][0]["byteStride"] = 8
    write("stride_smaller_than_element.gltf", d.gltf_bytes(),
          "byteStride 8 of bufferView 0 is smaller than the element size 12")
    d = Doc(); d.j["bufferViews"][0]["byteOffset"] = -4
    write("negative_byte_offset.gltf", d.gltf_bytes(),
          "bufferViews[0].byteOffset is -4: it must be a whole number from 0 to 4294967295")

    # --- accessors ----------------------------------------------------------------------------
    d = Doc(); d.j["accessors"][0]["count"] = 5
    write("accessor_past_view.gltf", d.gltf_bytes(),
          "accessor 0 (POSITION) reads past the end of bufferView 0: count 5")
    d = Doc(); d.j["accessors"][0]["byteOffset"] = 40
    write("accessor_offset_past_view.glb", d.glb_bytes(),
          "accessor 0 (POSITION) reads past the end of bufferView 0")
    d = Doc(); d.j["accessors"][0]["count"] = 10**9
    write("billion_vertices.gltf", d.gltf_bytes(), "count 1000000000 × stride 12")
    d = Doc(); del d.j["accessors"][0]["bufferView"]; d.j["accessors"][0]["count"] = 10**9
    write("billion_vertices_no_view.gltf", d.gltf_bytes(),
          "has no bufferView (all zeros) and count 1000000000")
    d = Doc(); d.j["accessors"][1]["count"] = 10**9
    write("billion_indices.glb", d.glb_bytes(), "accessor 1 (indices) reads past the end")
    d = Doc(); d.j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 42
    write("accessor_missing.gltf", d.gltf_bytes(),
          "accessor 42 (POSITION) does not exist: the file has 2 accessors")
    d = Doc(); d.j["accessors"][0]["type"] = "VEC2"
    write("position_vec2.gltf", d.gltf_bytes(), "POSITION must be VEC3 of float")
    d = Doc(); d.j["accessors"][1]["componentType"] = 5122
    write("signed_indices.gltf", d.gltf_bytes(),
          "indices must be SCALAR of unsigned byte, short or int")
    d = Doc()
    iv = d.view(struct.pack("<B", 9))
    vv = d.view(f32([5.0, 5.0, 5.0]))
    d.j["accessors"][0]["sparse"] = {"count": 1,
                                     "indices": {"bufferView": iv, "componentType": 5121},
                                     "values": {"bufferView": vv}}
    write("sparse_index_past_count.gltf", d.gltf_bytes(),
          "sparse index 0 is 9, past the accessor's count 4")
    d = Doc(indices=[0, 1, 2, 0, 2, 7])
    write("index_past_vertex_count.gltf", d.gltf_bytes(),
          "index 5 (accessor 1) is 7, past the vertex count 4")
    d = Doc(indices=[0, 1, 2, 0])
    write("indices_not_triangles.gltf", d.gltf_bytes(),
          "4 indices is not a whole number of triangles")
    nan = float("nan")
    d = Doc(positions=[QUAD[0], QUAD[1], (1.0, nan, 0.0), QUAD[3]])
    write("nan_position.gltf", d.gltf_bytes(), "accessor 0 (POSITION): element 2 is not finite")
    d = Doc(positions=[QUAD[0], (float("inf"), 0.0, 0.0), QUAD[2], QUAD[3]])
    write("inf_position.glb", d.glb_bytes(), "accessor 0 (POSITION): element 1 is not finite")
    # (Finite in the double the loader transforms in, but out of every range hrad takes.)
    d = Doc(); d.j["nodes"][0]["scale"] = [1e39, 1e39, 1e39]
    write("position_overflows_after_transform.gltf", d.gltf_bytes(),
          "vertex 1 has a coordinate beyond ±1e18")

    # --- nodes and meshes ---------------------------------------------------------------------
    d = Doc()
    d.j["nodes"] = [{"name": "a", "mesh": 0, "children": [1]}, {"children": [2]}, {"children": [0]}]
    write("node_cycle.gltf", d.gltf_bytes(),
          "node 0 ('a') is its own ancestor: a cycle in the node hierarchy")
    d = Doc(); del d.j["scenes"]; del d.j["scene"]
    d.j["nodes"] = [{"mesh": 0, "children": [1]}, {"children": [0]}]
    write("node_cycle_no_scene.gltf", d.gltf_bytes(), "a cycle in the node hierarchy")
    d = Doc(); d.j["nodes"][0]["children"] = [0]
    write("node_own_child.gltf", d.gltf_bytes(), "node 0 ('holder') is its own child")
    d = Doc()
    d.j["nodes"] = [{"name": "shared", "mesh": 0}, {"children": [0]}, {"children": [0]}]
    d.j["scenes"] = [{"nodes": [1, 2]}]
    write("node_shared_child.gltf", d.gltf_bytes(),
          "node 0 ('shared') is a child of both node 1 and node 2")
    d = Doc(); d.j["nodes"][0]["children"] = [3]
    write("node_child_missing.gltf", d.gltf_bytes(),
          "child 3 does not exist (the file has 1 nodes)")
    d = Doc(); d.j["nodes"][0]["mesh"] = 4
    write("node_mesh_missing.gltf", d.gltf_bytes(), "node 0 ('holder'): mesh 4 does not exist")
    d = Doc(); d.j["nodes"][0]["mesh"] = 4; d.j["nodes"][0]["name"] = "a\u0000b\nc"
    write("name_with_nul_and_newline.gltf", d.gltf_bytes(),
          "node 0 ('a\\x00b\\x0ac'): mesh 4 does not exist")
    d = Doc(); d.j["nodes"][0]["mesh"] = 2**40
    write("mesh_index_2_pow_40.gltf", d.gltf_bytes(), "nodes[0].mesh is 1099511627776")
    d = Doc(); d.j["nodes"][0]["rotation"] = [0, 0, 0, 0]
    write("zero_quaternion.gltf", d.gltf_bytes(), "rotation is the zero quaternion")
    d = Doc(); d.j["scenes"][0]["nodes"] = [0, 0]
    write("scene_lists_node_twice.gltf", d.gltf_bytes(), "scene 0 lists node 0 ('holder') twice")
    d = Doc(); d.j["scene"] = 3
    write("default_scene_missing.gltf", d.gltf_bytes(), "the default scene is 3")
    d = Doc(); d.j["meshes"][0]["primitives"][0]["mode"] = 1
    write("mode_lines.gltf", d.gltf_bytes(), "mode 1 (LINES); only TRIANGLES (4)")
    d = Doc(); d.j["nodes"] = [{"name": "empty"}]
    write("no_faces.gltf", d.gltf_bytes(), "no faces")

    # --- materials and images -----------------------------------------------------------------
    d = Doc(); d.j["meshes"][0]["primitives"][0]["material"] = 2
    write("material_missing.gltf", d.gltf_bytes(), "primitive 0: material 2 does not exist")
    d = Doc()
    d.j["materials"] = [{"name": "too bright", "pbrMetallicRoughness": {
        "baseColorFactor": [1.5, 0.5, 0.5, 1], "metallicFactor": 0}}]
    d.j["meshes"][0]["primitives"][0]["material"] = 0
    write("reflectance_above_one.gltf", d.gltf_bytes(),
          "material 0 ('too bright'): reflectance channel 0 is 1.5")
    d = Doc(); d.textured({"name": "junk", "uri": data_uri("image/png", b"this is not a PNG")})
    write("image_not_png.gltf", d.gltf_bytes(), "image 0 ('junk') did not decode")
    d = Doc(); pixels = bytearray(png(1, 1, (10, 20, 30)))
    pixels[16:24] = struct.pack(">II", 16000, 16000)  # IHDR width and height; stb skips the CRC
    d.textured({"name": "huge", "uri": data_uri("image/png", bytes(pixels))})
    write("image_claims_16000x16000.gltf", d.gltf_bytes(),
          "image 0 ('huge') is 16000×16000 texels, more than the 67108864")
    d = Doc(); pixels = png(4, 4, (200, 100, 50))
    d.textured({"name": "cut", "uri": data_uri("image/png", pixels[: len(pixels) - 20])})
    write("image_truncated_png.gltf", d.gltf_bytes(), "image 0 ('cut') did not decode")
    d = Doc(); d.textured({"name": "far", "uri": "missing_image.png"})
    write("image_file_missing.gltf", d.gltf_bytes(), "image 0 ('far') (uri 'missing_image.png')")
    d = Doc(); d.textured({"name": "dir", "uri": "."})
    write("image_uri_directory.gltf", d.gltf_bytes(), "image 0 ('dir') (uri '.') was not loaded")
    d = Doc(); view = d.view(png(2, 2, (128, 128, 128)))
    d.textured({"name": "in view", "bufferView": view, "mimeType": "image/png"})
    d.j["bufferViews"][view]["byteLength"] = 4 * len(d.bin)
    write("image_view_past_buffer.glb", d.glb_bytes(),
          "image 0 ('in view') cannot be read: its bufferView 2")

    # --- for the command line's checks (examples/CMakeLists.txt), not a broken file -----------
    # A valid scene whose camera's aspect ratio makes the default image 512 × 512,000,000 pixels:
    # `hrad solve FILE --render x.png` must refuse it before the solve.
    d = Doc()
    d.j["materials"] = [{"name": "lamp", "emissiveFactor": [1, 1, 1]}]
    d.j["meshes"][0]["primitives"][0]["material"] = 0
    d.j["cameras"] = [{"name": "slit", "type": "perspective",
                       "perspective": {"yfov": 0.8, "aspectRatio": 1e-6, "znear": 0.01}}]
    d.j["nodes"].append({"name": "eye", "camera": 0, "translation": [0.5, 0.5, 3]})
    d.j["scenes"][0]["nodes"] = [0, 1]
    store(os.path.join("options", "camera_aspect_1e-6.gltf"), d.gltf_bytes())

    manifest = "# Written by make_bad.py: FILE | a fragment the error message must contain.\n"
    manifest += "".join("%s | %s\n" % (name, fragment) for name, fragment in EXPECTED)
    store("expected.txt", manifest.encode("utf-8"))
    total = sum(os.path.getsize(os.path.join(HERE, n)) for n, _ in EXPECTED
                if os.path.exists(os.path.join(HERE, n)))
    if CHECK:
        print("make_bad.py --check: %d files, %d bytes; %d differ from what make_bad.py writes%s"
              % (len(EXPECTED), total, len(DIFFERENT),
                 (": " + ", ".join(DIFFERENT)) if DIFFERENT else ""))
        sys.exit(1 if DIFFERENT else 0)
    print("make_bad.py: %d files, %d bytes" % (len(EXPECTED), total))


if __name__ == "__main__":
    main()
