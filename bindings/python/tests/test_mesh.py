"""Tests of the ctypes bindings: arrays in and out, errors, struct layout."""

import ctypes
import re
from pathlib import Path

import numpy as np
import pytest

import densify
from densify import _lib

TET_POS = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=np.float32)
TET_FACES = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])


def test_version_matches_cargo_toml():
    cargo = (Path(__file__).resolve().parents[3] / "Cargo.toml").read_text()
    want = re.search(r'^version = "(.*)"', cargo, re.M).group(1)
    assert densify.version() == want
    # The Python package is versioned with the library it ships.
    pyproject = (Path(__file__).resolve().parents[1] / "pyproject.toml").read_text()
    assert re.search(r'^version = "(.*)"', pyproject, re.M).group(1) == want


def test_struct_layouts_match_the_library():
    # densify_mesh_desc_default() sets size = sizeof(densify_mesh_desc) as compiled.
    assert _lib.lib.densify_mesh_desc_default().size == ctypes.sizeof(_lib.MeshDesc)
    # densify_mesh_info: the library accepts at most its own sizeof.
    m = densify.Mesh.from_arrays(TET_POS, TET_FACES)
    i = _lib.MeshInfo()
    i.size = ctypes.sizeof(i)
    assert _lib.lib.densify_mesh_get_info(m._h, ctypes.byref(i)) == 0
    big = (ctypes.c_char * (ctypes.sizeof(i) + 8))()
    ctypes.memmove(big, ctypes.byref(i), ctypes.sizeof(i))
    ctypes.c_size_t.from_buffer(big).value = ctypes.sizeof(i) + 8
    assert _lib.lib.densify_mesh_get_info(m._h, ctypes.cast(big, ctypes.POINTER(_lib.MeshInfo))) == 8


def test_tetrahedron_info_and_round_trip():
    with densify.Mesh.from_arrays(TET_POS, TET_FACES) as m:
        info = m.info()
        assert (info["vertex_count"], info["face_count"], info["edge_count"]) == (4, 4, 6)
        assert info["euler_characteristic"] == 2 and info["genus"] == 0
        assert info["is_manifold"] and info["boundary_edge_count"] == 0
        assert info["bbox_max"] == [1.0, 1.0, 1.0]
        # area: three right triangles of 1/2 and one equilateral of side sqrt 2
        assert info["area"] == pytest.approx(1.5 + np.sqrt(3) / 2)
        np.testing.assert_array_equal(m.positions, TET_POS)
        np.testing.assert_array_equal(m.faces, TET_FACES.astype(np.uint32))
        assert m.faces.dtype == np.uint32 and m.positions.dtype == np.float32
        assert m.normals is None and m.uvs is None
        assert m.validate() == []


def test_attributes_and_strided_input():
    # a non-contiguous slice of a wider array is accepted (copied contiguous)
    wide = np.zeros((4, 8), dtype=np.float64)
    wide[:, :3] = TET_POS
    uvs = np.arange(8, dtype=np.float32).reshape(4, 2)
    normals = np.tile([0, 0, 1], (4, 1))
    m = densify.Mesh.from_arrays(wide[:, :3], TET_FACES, normals=normals, uvs=uvs)
    np.testing.assert_array_equal(m.uvs, uvs)
    np.testing.assert_array_equal(m.normals, normals.astype(np.float32))
    assert m.info()["has_uvs"] and m.info()["has_normals"]


def test_findings():
    pos = np.vstack([TET_POS, [[5, 5, 5]]])
    faces = np.vstack([TET_FACES, [[0, 2, 1]]])
    kinds = sorted((f["kind"], f["element"], f["other"]) for f in densify.Mesh.from_arrays(pos, faces).validate())
    assert kinds == [("duplicate_face", 4, 0), ("unreferenced_vertex", 4, 0)]


@pytest.mark.parametrize(
    "pos,faces,status,needle",
    [
        (TET_POS, np.array([[0, 1, 4]]), "DENSIFY_ERROR_INVALID_MESH", "out of range"),
        (TET_POS, np.array([[0, 1, -1]]), "DENSIFY_ERROR_INVALID_MESH", "negative"),
        (np.zeros((0, 3)), TET_FACES, "DENSIFY_ERROR_INVALID_ARGUMENT", "vertex_count"),
        (TET_POS, np.zeros((0, 3), dtype=int), "DENSIFY_ERROR_INVALID_MESH", "the mesh has no faces"),
        (TET_POS, [], "DENSIFY_ERROR_INVALID_MESH", "the mesh has no faces"),
        (np.array([[0, 0, np.nan], [1, 0, 0], [0, 1, 0]]), [[0, 1, 2]], "DENSIFY_ERROR_INVALID_MESH", "NaN"),
    ],
)
def test_bad_input_raises_with_status(pos, faces, status, needle):
    with pytest.raises(densify.DensifyError) as e:
        densify.Mesh.from_arrays(pos, faces)
    assert e.value.status == status
    assert needle in str(e.value)


def test_bad_shapes_raise_value_error():
    with pytest.raises(ValueError):
        densify.Mesh.from_arrays(TET_POS[:, :2], TET_FACES)
    with pytest.raises(ValueError):
        densify.Mesh.from_arrays(TET_POS, TET_FACES, uvs=np.zeros((3, 2)))


def test_closed_mesh_raises_instead_of_crashing():
    m = densify.Mesh.from_arrays(TET_POS, TET_FACES)
    c = m.clone()
    m.close()
    m.close()  # idempotent
    with pytest.raises(densify.DensifyError):
        m.info()
    assert c.face_count == 4
