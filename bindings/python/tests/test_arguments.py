"""Every entry point checks its arguments before they cross into C: wrong types raise
TypeError, out-of-range values ValueError, each naming the argument; an empty mesh is
refused like everywhere else; the examples in the docstrings run."""

import doctest
import os
from pathlib import Path

import numpy as np
import pytest

import densify
from densify import _lib

TET_POS = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=np.float32)
TET_FACES = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
SOURCE_PACKAGE = Path(__file__).resolve().parents[1] / "densify"


def grid(n):
    """The height field of the package docstring: n x n vertices, 2 (n - 1)^2 faces."""
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    pos = np.stack([i.ravel(), j.ravel(), np.sin(i.ravel() / 3.0)], axis=1)
    a = (i[:-1, :-1] * n + j[:-1, :-1]).ravel()
    faces = np.concatenate([np.stack([a, a + n, a + n + 1], 1), np.stack([a, a + n + 1, a + 1], 1)])
    return densify.Mesh.from_arrays(pos, faces)


@pytest.fixture(scope="module")
def mesh():
    return grid(12)


def test_an_installed_package_loads_its_own_library():
    package = Path(densify.__file__).resolve().parent
    if package == SOURCE_PACKAGE or "DENSIFY_LIBRARY" in os.environ:
        pytest.skip("running from the source tree or with DENSIFY_LIBRARY set")
    loaded = Path(_lib.path).resolve()
    assert loaded.parent == package and loaded.name.startswith("_libdensify"), loaded
    assert (package / "py.typed").is_file()


def test_docstring_examples_run():
    failures, attempted = doctest.testmod(
        densify, extraglobs={"mesh": grid(24), "densify": densify, "np": np}, optionflags=doctest.ELLIPSIS
    )
    assert attempted >= 15 and failures == 0


# (call, exception, words the message must contain)
BAD = [
    # Mesh.from_arrays
    (lambda m: densify.Mesh.from_arrays(TET_POS[:, :2], TET_FACES), ValueError, "positions must have shape"),
    (lambda m: densify.Mesh.from_arrays(TET_POS.astype(str), TET_FACES), TypeError, "positions must hold real numbers"),
    (lambda m: densify.Mesh.from_arrays(TET_POS.astype(complex), TET_FACES), TypeError, "positions"),
    (lambda m: densify.Mesh.from_arrays(TET_POS, TET_FACES.astype(float)), TypeError, "faces must hold integers"),
    (lambda m: densify.Mesh.from_arrays(TET_POS, TET_FACES[:, :2]), ValueError, "faces must have shape"),
    (lambda m: densify.Mesh.from_arrays(TET_POS, TET_FACES, normals=np.zeros((4, 2))), ValueError, "normals"),
    (lambda m: densify.Mesh.from_arrays(TET_POS, TET_FACES, normals=np.zeros((3, 3))), ValueError, "normals has 3 rows"),
    (lambda m: densify.Mesh.from_arrays(TET_POS, TET_FACES, uvs=[["a", "b"]] * 4), TypeError, "uvs"),
    (lambda m: densify.Mesh.from_arrays(TET_POS, TET_FACES, weld_by_position=1), TypeError, "weld_by_position"),
    # Mesh.load / save
    (lambda m: densify.Mesh.load(42), TypeError, "path"),
    (lambda m: m.save(None), TypeError, "path"),
    # detect
    (lambda m: densify.detect("mesh"), TypeError, "mesh must be a densify.Mesh"),
    (lambda m: densify.detect(m, detector="sift"), ValueError, "detector must be one of"),
    (lambda m: densify.detect(m, seed=-1), ValueError, "seed"),
    (lambda m: densify.detect(m, seed=2**64), ValueError, "seed"),
    (lambda m: densify.detect(m, seed=1.5), TypeError, "seed"),
    (lambda m: densify.detect(m, nodes=0), ValueError, "nodes"),
    (lambda m: densify.detect(m, nodes=-5), ValueError, "nodes"),
    (lambda m: densify.detect(m, nodes=True), TypeError, "nodes"),
    (lambda m: densify.detect(m, epochs=0), ValueError, "epochs"),
    (lambda m: densify.detect(m, epochs=float("nan")), ValueError, "epochs"),
    (lambda m: densify.detect(m, epochs="3"), TypeError, "epochs"),
    (lambda m: densify.detect(m, detector="random", random_count=0), ValueError, "random_count"),
    (lambda m: densify.detect(m, random_count=5), ValueError, "random_count applies to the random detector"),
    (lambda m: densify.detect(m, detector="random", nodes=5), ValueError, "nodes and epochs apply"),
    # frozen_faces
    (lambda m: densify.frozen_faces(m, [0], rings=-1), ValueError, "rings"),
    (lambda m: densify.frozen_faces(m, [0], rings=2**32), ValueError, "rings"),
    (lambda m: densify.frozen_faces(m, [0], rings=1.0), TypeError, "rings"),
    (lambda m: densify.frozen_faces(m, [-1]), ValueError, "vertices"),
    (lambda m: densify.frozen_faces(m, [0.5]), TypeError, "vertices"),
    (lambda m: densify.frozen_faces(m, [[0, 1]]), ValueError, "vertices must be one-dimensional"),
    (lambda m: densify.frozen_faces(None, [0]), TypeError, "mesh"),
    # simplify
    (lambda m: densify.simplify(m, target_faces=-5), ValueError, "target_faces"),
    (lambda m: densify.simplify(m, target_faces=0), ValueError, "target_faces"),
    (lambda m: densify.simplify(m, target_faces=2**70), ValueError, "target_faces"),
    (lambda m: densify.simplify(m, target_faces=100.0), TypeError, "target_faces"),
    (lambda m: densify.simplify(m, target_faces="100"), TypeError, "target_faces"),
    (lambda m: densify.simplify(m, ratio=0), ValueError, "ratio"),
    (lambda m: densify.simplify(m, ratio=1.5), ValueError, "ratio"),
    (lambda m: densify.simplify(m, ratio=-0.1), ValueError, "ratio"),
    (lambda m: densify.simplify(m, ratio=float("inf")), ValueError, "ratio"),
    (lambda m: densify.simplify(m, ratio=None), TypeError, "ratio"),
    (lambda m: densify.simplify(m, frozen_vertices=[0], rings=-1), ValueError, "rings"),
    (lambda m: densify.simplify(m, frozen_vertices=[-3]), ValueError, "vertices"),
    (lambda m: densify.simplify(m, frozen_faces=[1.5]), TypeError, "frozen_faces"),
    (lambda m: densify.simplify(m, frozen_vertices=[0], frozen_faces=[0]), ValueError, "not both"),
    (lambda m: densify.simplify(m, strict_freeze="yes"), TypeError, "strict_freeze"),
    (lambda m: densify.simplify(m, max_error=-1), ValueError, "max_error"),
    (lambda m: densify.simplify(m, max_error=float("nan")), ValueError, "max_error"),
    (lambda m: densify.simplify(m, progress=5), TypeError, "progress"),
    (lambda m: densify.simplify(m, max_metro_error=0), ValueError, "max_metro_error"),
    (lambda m: densify.simplify(m, max_metro_error=-0.01), ValueError, "max_metro_error"),
    (lambda m: densify.simplify(m, max_metro_error=0.01, error_stat="median"), ValueError, "error_stat"),
    (lambda m: densify.simplify(m, max_metro_error=0.01, metro_samples=0), ValueError, "metro_samples"),
    (lambda m: densify.simplify(m, target_faces=10, metro_samples=1000), ValueError, "only with max_metro_error"),
    (lambda m: densify.simplify(m, target_faces=10, block_share=0.5), ValueError, "block_share"),
    (lambda m: densify.simplify(m, target_faces=10, block_share=float("nan")), ValueError, "block_share"),
    (lambda m: densify.simplify(m, target_faces=10, block_faces=-1), ValueError, "block_faces"),
    (lambda m: densify.simplify(m, target_faces=10, block_faces=2.5), TypeError, "block_faces"),
    (lambda m: densify.simplify([1, 2, 3], target_faces=10), TypeError, "mesh"),
    # metro
    (lambda m: densify.metro(m, "b"), TypeError, "approximation"),
    (lambda m: densify.metro(1, m), TypeError, "reference"),
    (lambda m: densify.metro(m, m, samples=0), ValueError, "samples"),
    (lambda m: densify.metro(m, m, samples=-1), ValueError, "samples"),
    # build_lods
    (lambda m: densify.build_lods(m, levels=0), ValueError, "levels"),
    (lambda m: densify.build_lods(m, rings=0), ValueError, "rings"),
    (lambda m: densify.build_lods(m, rings=-2), ValueError, "rings"),
    (lambda m: densify.build_lods(m, seed=-1), ValueError, "seed"),
    (lambda m: densify.build_lods(m, nodes=0), ValueError, "nodes"),
    (lambda m: densify.build_lods(m, face_counts=[100, -5]), ValueError, "face_counts[1]"),
    (lambda m: densify.build_lods(m, face_counts=[100, 50.5]), TypeError, "face_counts[1]"),
    (lambda m: densify.build_lods(m, face_counts=[]), ValueError, "face_counts is empty"),
    (lambda m: densify.build_lods(m, face_counts=100), TypeError, "face_counts"),
    (lambda m: densify.build_lods(m, gltf_path="out.obj"), ValueError, "gltf_path"),
    (lambda m: densify.build_lods(m, gltf_path=3), TypeError, "gltf_path"),
    (lambda m: densify.build_lods(m, progress="x"), TypeError, "progress"),
]


@pytest.mark.parametrize("call,error,words", BAD, ids=[b[2] for b in BAD])
def test_bad_arguments_are_refused_before_the_call(mesh, call, error, words):
    with pytest.raises(error) as e:
        call(mesh)
    assert words in str(e.value)
    # Nothing was written or changed: the mesh is intact and the library's last error
    # is not from this call (none was made).
    assert mesh.face_count == 2 * 11 * 11


def test_numpy_integers_and_floats_are_accepted(mesh):
    out = densify.simplify(mesh, target_faces=np.int64(100), ratio=np.float32(0.5), rings=np.uint8(1))
    assert out.stats["faces_out"] <= 100
    assert densify.simplify(mesh, ratio=np.float64(0.5)).stats["target_faces"] == 121


def test_an_empty_mesh_is_refused_the_same_way_everywhere(tmp_path):
    with pytest.raises(densify.DensifyError) as from_arrays:
        densify.Mesh.from_arrays(TET_POS, np.zeros((0, 3), dtype=np.int32))
    empty = tmp_path / "points.obj"
    empty.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n")
    with pytest.raises(densify.DensifyError) as load:
        densify.Mesh.load(empty)
    for e in (from_arrays.value, load.value):
        assert e.status == "DENSIFY_ERROR_INVALID_MESH"
        assert e.message.endswith("the mesh has no faces"), e.message
