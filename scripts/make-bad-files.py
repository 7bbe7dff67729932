#!/usr/bin/env python3
"""Writes the hostile-input suite tests/data/bad/ (truncated, garbage, lying and
malformed mesh files). The files are committed; this script documents how each was
made and regenerates them byte for byte. tests/hostile_inputs.rs says what each must
produce."""
import base64
import json
import os
import random
import struct

OUT = os.path.join(os.path.dirname(__file__), "..", "tests", "data", "bad")
os.makedirs(OUT, exist_ok=True)


def put(name, data):
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(OUT, name), "wb") as f:
        f.write(data)


TRI_OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
rng = random.Random(1234)

# --- OBJ
put("obj_empty.obj", "")
put("obj_garbage.obj", bytes(rng.randrange(256) for _ in range(600)))
put("obj_comments_only.obj", "# nothing here\n# at all\n")
put("obj_index_out_of_range.obj", TRI_OBJ + "f 1 2 4\n")
put("obj_index_zero.obj", TRI_OBJ + "f 0 1 2\n")
put("obj_negative_index_too_far.obj", TRI_OBJ + "f -1 -2 -4\n")
put("obj_huge_index.obj", TRI_OBJ + "f 1 2 99999999999999999999\n")
put("obj_bad_number.obj", "v 0 0 0\nv 1 0 x\nv 0 1 0\nf 1 2 3\n")
put("obj_face_two_corners.obj", TRI_OBJ + "f 1 2\n")
put("obj_vt_out_of_range.obj", TRI_OBJ + "vt 0 0\nf 1/1 2/2 3/1\n")
put("obj_corner_four_parts.obj", TRI_OBJ + "f 1/1/1/1 2 3\n")
put("obj_nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n")
put("obj_inf.obj", "v 0 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n")
put("obj_truncated.obj", (TRI_OBJ + "f 1 2 3\n")[:-4])

# --- OFF
QUAD_V = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n"
put("off_empty.off", "")
put("off_absurd_counts.off", "OFF\n4 1000000000000 0\n" + QUAD_V + "4 0 1 2 3\n")
put("off_truncated.off", "OFF\n4 2 0\n" + QUAD_V + "3 0 1 2\n3 0 2\n")
put("off_index_out_of_range.off", "OFF\n4 1 0\n" + QUAD_V + "3 0 1 4\n")
put("off_negative_index.off", "OFF\n4 1 0\n" + QUAD_V + "3 0 -1 2\n")
put("off_missing_normals.off", "NOFF\n4 1 0\n" + QUAD_V + "3 0 1 2\n")
put("off_face_one_vertex.off", "OFF\n4 1 0\n" + QUAD_V + "1 0\n")
put("off_bad_counts.off", "OFF\nfour 1 0\n" + QUAD_V + "3 0 1 2\n")
put("off_4off.off", "4OFF\n3 1 0\n0 0 0 1\n1 0 0 1\n0 1 0 1\n3 0 1 2\n")
put("off_nan.off", "OFF\n3 1 0\n0 0 0\nNaN 0 0\n0 1 0\n3 0 1 2\n")

# --- PLY
def ply_header(fmt, nv, nf, vprops="property float x\nproperty float y\nproperty float z\n",
               fprop="property list uchar int vertex_indices\n"):
    return (f"ply\nformat {fmt} 1.0\nelement vertex {nv}\n{vprops}"
            f"element face {nf}\n{fprop}end_header\n").encode()

def tri_bin(fmt="<", idx=(0, 1, 2), coords=((0, 0, 0), (1, 0, 0), (0, 1, 0))):
    b = b"".join(struct.pack(fmt + "3f", *c) for c in coords)
    return b + struct.pack(fmt + "B3i", 3, *idx)

put("ply_empty.ply", "")
put("ply_absurd_vertex_count.ply", ply_header("binary_little_endian", 10**12, 1) + tri_bin())
put("ply_absurd_face_count_ascii.ply",
    ply_header("ascii", 3, 10**12) + b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
put("ply_truncated_binary.ply", (ply_header("binary_little_endian", 3, 1) + tri_bin())[:-7])
put("ply_no_end_header.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n")
put("ply_float_indices.ply",
    ply_header("ascii", 3, 1, fprop="property list uchar float vertex_indices\n")
    + b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
put("ply_float_list_count.ply",
    ply_header("ascii", 3, 1, fprop="property list float int vertex_indices\n")
    + b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
put("ply_index_out_of_range.ply", ply_header("binary_little_endian", 3, 1) + tri_bin(idx=(0, 1, 3)))
put("ply_negative_index.ply", ply_header("binary_big_endian", 3, 1) + tri_bin(">", idx=(0, -1, 2)))
put("ply_no_xyz.ply",
    ply_header("ascii", 3, 1, vprops="property float x\nproperty float y\n")
    + b"0 0\n1 0\n0 1\n3 0 1 2\n")
put("ply_unknown_format.ply", ply_header("binary_middle_endian", 3, 1) + tri_bin())
put("ply_bad_type.ply",
    ply_header("ascii", 3, 1, vprops="property flot x\nproperty float y\nproperty float z\n")
    + b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
put("ply_huge_list_length.ply",
    ply_header("binary_little_endian", 3, 1) + tri_bin()[:-13] + struct.pack("<B3i", 255, 0, 1, 2))
put("ply_ascii_word_in_data.ply",
    ply_header("ascii", 3, 1) + b"0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n")
put("ply_not_ply.ply", b"plyx\nformat ascii 1.0\nend_header\n")
nan = float("nan")
put("ply_nan.ply", ply_header("binary_little_endian", 3, 1)
    + tri_bin(coords=((0, 0, 0), (nan, 0, 0), (0, 1, 0))))

# --- STL
def stl_bin(tris, claim):
    b = b"binary stl".ljust(80, b"\0") + struct.pack("<I", claim)
    for t in tris:
        b += struct.pack("<3f", 0, 0, 1) + b"".join(struct.pack("<3f", *c) for c in t) + b"\0\0"
    return b

TRI = ((0, 0, 0), (1, 0, 0), (0, 1, 0))
ASCII_STL = ("solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
             "vertex 0 1 0\nendloop\nendfacet\nendsolid t\n")
put("stl_empty.stl", "")
put("stl_binary_wrong_count.stl", stl_bin([TRI, TRI], 1000))
put("stl_binary_short_header.stl", b"\x01\x02" * 25)
put("stl_ascii_truncated.stl", ASCII_STL[:70])
put("stl_ascii_four_vertices.stl", ASCII_STL.replace("vertex 0 1 0\n", "vertex 0 1 0\nvertex 1 1 0\n"))
put("stl_ascii_bad_number.stl", ASCII_STL.replace("vertex 1 0 0", "vertex 1 O 0"))
put("stl_nan.stl", stl_bin([((0, 0, 0), (nan, 0, 0), (0, 1, 0))], 1))

# --- glTF / GLB
def gltf_doc(positions=((0, 0, 0), (1, 0, 0), (0, 1, 0)), indices=(0, 1, 2), comp=5126):
    pb = b"".join(struct.pack("<3f", *p) for p in positions)
    ib = struct.pack("<%dI" % len(indices), *indices)
    binary = pb + ib
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"byteLength": len(binary)}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": len(pb)},
            {"buffer": 0, "byteOffset": len(pb), "byteLength": len(ib)},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": comp, "count": len(positions), "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5125, "count": len(indices), "type": "SCALAR"},
        ],
    }
    return doc, binary

def embed(doc, binary):
    doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(binary).decode()
    return json.dumps(doc)

def glb(doc, binary, json_len=None, bin_len=None, total=None):
    j = json.dumps(doc).encode()
    j += b" " * (-len(j) % 4)
    binary += b"\0" * (-len(binary) % 4)
    body = struct.pack("<I", len(j) if json_len is None else json_len) + b"JSON" + j
    body += struct.pack("<I", len(binary) if bin_len is None else bin_len) + b"BIN\0" + binary
    return b"glTF" + struct.pack("<II", 2, 12 + len(body) if total is None else total) + body

put("gltf_not_json.gltf", "{ this is not json")
put("gltf_empty_object.gltf", "{}")
d, b = gltf_doc(); d["accessors"][0]["count"] = 1000
put("gltf_accessor_out_of_range.gltf", embed(d, b))
d, b = gltf_doc(indices=(0, 1, 99))
put("gltf_index_out_of_range.gltf", embed(d, b))
d, b = gltf_doc(); s = embed(d, b).replace(";base64,", ";base64,!!!!")
put("gltf_bad_base64.gltf", s)
d, b = gltf_doc(); d["buffers"][0]["uri"] = "missing.bin"
put("gltf_missing_buffer_file.gltf", json.dumps(d))
d, b = gltf_doc(); d["buffers"][0]["uri"] = "../../../etc/passwd"
put("gltf_escape_path.gltf", json.dumps(d))
d, b = gltf_doc(); d["buffers"][0]["byteLength"] = 100000
put("gltf_buffer_too_short.gltf", embed(d, b))
d, b = gltf_doc(); d["accessors"][0]["bufferView"] = 7
put("gltf_bad_reference.gltf", embed(d, b))
d, b = gltf_doc(); d["accessors"][0]["componentType"] = 5123
put("gltf_wrong_component_type.gltf", embed(d, b))
d, b = gltf_doc(); d["bufferViews"][0]["byteStride"] = 4
put("gltf_stride_too_small.gltf", embed(d, b))
d, b = gltf_doc(); d["bufferViews"][0]["byteOffset"] = 2**40
put("gltf_view_offset_huge.gltf", embed(d, b))
d, b = gltf_doc(); d["nodes"] = [{"mesh": 0, "children": [1]}, {"children": [0]}]
put("gltf_cyclic_nodes.gltf", embed(d, b))
d, b = gltf_doc(positions=((0, 0, 0), (nan, 0, 0), (0, 1, 0)))
put("gltf_nan.gltf", embed(d, b).replace("NaN", "0"))
d, b = gltf_doc()
put("glb_bad_chunk_length.glb", glb(d, b, json_len=10**9))
put("glb_bad_bin_length.glb", glb(d, b, bin_len=10**9))
put("glb_truncated.glb", glb(d, b)[:40])
put("glb_bad_total_length.glb", glb(d, b, total=7))
put("glb_header_only.glb", b"glTF" + struct.pack("<II", 2, 12))

# --- no format at all
put("unknown_format.xyz", "hello, mesh\n")
print("wrote", len(os.listdir(OUT)), "files to", os.path.normpath(OUT))
