"""Detection, frozen sets, simplification, Metro and files through the bindings."""

import ctypes
import json
from pathlib import Path

import numpy as np
import pytest

import densify
from densify import _lib

SPOT = Path(__file__).resolve().parents[3] / "tests" / "data" / "capi" / "spot.obj"


def grid(n, bump=0.0):
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    x, y = i.ravel() / (n - 1), j.ravel() / (n - 1)
    pos = np.stack([x, y, bump * np.sin(6 * x) * np.cos(5 * y)], axis=1)
    a = (i[:-1, :-1] * n + j[:-1, :-1]).ravel()
    b, c, d = a + n, a + n + 1, a + 1
    faces = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return densify.Mesh.from_arrays(pos, faces)


def test_struct_sizes_match_the_library():
    for default, struct in [
        (_lib.lib.densify_lod_options_default, _lib.LodOptions),
        (_lib.lib.densify_detect_options_default, _lib.DetectOptions),
        (_lib.lib.densify_simplify_options_default, _lib.SimplifyOptions),
        (_lib.lib.densify_metro_options_default, _lib.MetroOptions),
        (_lib.lib.densify_render_options_default, _lib.RenderOptions),
    ]:
        assert default().size == ctypes.sizeof(struct)


def test_load_save_round_trip(tmp_path):
    m = densify.Mesh.load(SPOT)
    assert m.info()["file_vertex_count"] == 2930 and m.face_count == 5856
    assert m.uvs is not None
    out = tmp_path / "spot.ply"
    m.save(out)
    back = densify.Mesh.load(out)
    np.testing.assert_array_equal(back.faces, m.faces)
    np.testing.assert_array_equal(back.positions, m.positions)
    with pytest.raises(densify.DensifyError) as e:
        densify.Mesh.load(tmp_path / "missing.obj")
    assert e.value.status == "DENSIFY_ERROR_IO"


def test_frozen_faces_of_a_grid_corner():
    # vertex 0 of the grid is in faces 0 (a, b, c) and the first face of the second
    # half (a, c, d): 2 (n - 1)^2 / 2 = 121 for n = 12
    m = grid(12)
    assert list(densify.frozen_faces(m, [0], rings=1)) == [0, 121]
    assert len(densify.frozen_faces(m, [0], rings=0)) == 0
    with pytest.raises(densify.DensifyError) as e:
        densify.frozen_faces(m, [144])
    assert e.value.status == "DENSIFY_ERROR_INVALID_ARGUMENT"


def test_detect_is_deterministic():
    m = grid(16, bump=0.2)
    a = densify.detect(m, nodes=20, seed=5)
    b = densify.detect(m, nodes=20, seed=5)
    np.testing.assert_array_equal(a, b)
    assert a.dtype == np.uint32 and np.all(np.diff(a.astype(np.int64)) > 0)
    r = densify.detect(m, detector="random", random_count=7)
    assert len(r) == 7


def test_comparison_detectors_and_the_saliency_field():
    m = grid(24, bump=0.3)
    for name in ["ms", "sp", "3dh", "3ds", "sdc", "hks"]:
        v = densify.detect(m, detector=name)
        # 3ds voxelises a solid: the open height field encloses none.
        assert v.dtype == np.uint32 and (len(v) > 0 or name == "3ds")
        assert np.all(np.diff(v.astype(np.int64)) > 0)
        assert np.array_equal(v, densify.detect(m, detector=name))
    v, f = densify.detect(m, detector="ms", with_field=True)
    assert f.dtype == np.float32 and f.shape == (len(m.positions),)
    assert f.min() == 0.0 and f.max() == 1.0
    _, none = densify.detect(m, nodes=20, with_field=True)
    assert none.size == 0
    with pytest.raises(ValueError):
        densify.detect(m, detector="nope")


def test_simplify_keeps_frozen_faces_and_budget():
    m = grid(21, bump=0.1)  # 800 faces
    s = densify.simplify(m, target_faces=120, frozen_vertices=[220], rings=2)
    assert s.stats["target_reached"] and 118 <= s.stats["faces_out"] <= 120
    assert s.stats["frozen_faces"] == 24 == len(s.frozen_faces)
    pin, fin = m.positions, m.faces
    pout, fout = s.mesh.positions, s.mesh.faces
    for f in s.frozen_faces:
        np.testing.assert_array_equal(pout[fout[f]], pin[fin[s.face_origin[f]]])
    # surviving vertices are distinct input vertices (free ones may have moved)
    assert len(np.unique(s.vertex_origin)) == len(s.vertex_origin) == len(pout)
    assert s.vertex_origin.max() < len(pin)
    err = densify.metro(m, s.mesh)
    assert 0 < err["hausdorff"] < 0.1 * err["bbox_diagonal"]
    # against itself: zero up to rounding in the closest-point computation
    assert densify.metro(m, m)["hausdorff"] < 1e-12


def test_simplify_within_a_metro_error():
    m = grid(41, bump=0.2)  # 3200 faces
    tight = densify.simplify(m, max_metro_error=0.002, metro_samples=20000)
    loose = densify.simplify(m, max_metro_error=0.008, metro_samples=20000)
    assert 0 < tight.stats["metro_error"] <= 0.002
    assert 0 < loose.stats["metro_error"] <= 0.008
    assert loose.stats["faces_out"] < tight.stats["faces_out"] < 800
    floored = densify.simplify(m, target_faces=2000, max_metro_error=0.008, metro_samples=20000)
    assert 1998 <= floored.stats["faces_out"] <= 2000
    assert densify.simplify(m, target_faces=100).stats["metro_error"] == -1
    with pytest.raises(ValueError):
        densify.simplify(m, max_metro_error=0.01, error_stat="median")


def test_parallel_blocks_are_a_setting_and_a_statistic():
    m = grid(100, bump=0.1)  # 19602 faces: 8 blocks of about 2048
    runs = {bf: densify.simplify(m, target_faces=2000, block_faces=bf) for bf in (2048, 0)}
    assert runs[2048].stats["blocks"] == 8 and runs[0].stats["blocks"] == 1
    assert densify.simplify(m, target_faces=2000).stats["blocks"] == 1  # below 2 x 16384
    for s in runs.values():
        assert s.stats["target_reached"] and 1998 <= s.stats["faces_out"] <= 2000
    # the blocks cost little error against one piece
    e = {bf: densify.metro(m, s.mesh, samples=50000)["forward_mean"] for bf, s in runs.items()}
    assert e[2048] <= 1.1 * e[0], e
    # a share of 1 sends the blocks down to the budget itself: 2000 faces are enough
    # for 4 blocks of at least 256 (a share of 1.5, a goal of 3000: 8)
    low = densify.simplify(m, target_faces=2000, block_faces=2048, block_share=1.0)
    assert low.stats["blocks"] == 4 and 1998 <= low.stats["faces_out"] <= 2000


def test_progress_can_cancel_and_exceptions_propagate():
    m = grid(100, bump=0.1)  # 19602 faces: progress is reported every few thousand collapses
    seen = []
    with pytest.raises(densify.DensifyError) as e:
        densify.simplify(m, target_faces=100, progress=lambda f: seen.append(f) or f < 0.3)
    assert e.value.status == "DENSIFY_ERROR_CANCELLED" and seen

    def boom(_):
        raise KeyError("from the callback")

    with pytest.raises(KeyError):
        densify.simplify(m, target_faces=100, progress=boom)


def test_lod_set_with_given_counts(tmp_path):
    m = grid(60, bump=0.2)  # 6962 faces
    levels = densify.build_lods(m, face_counts=[3000, 2000, 1200], rings=1, nodes=30, seed=2,
                                gltf_path=tmp_path / "lods.glb", detector="ng", preserve="freeze")
    assert [lv.target_faces for lv in levels] == [3000, 2000, 1200]
    for lv in levels:
        assert lv.target_faces - 2 <= lv.faces <= lv.target_faces
        assert lv.mesh.face_count == lv.faces and lv.ring == 1 and lv.frozen_faces > 0
    # coarser levels are no more accurate than finer ones
    assert levels[0].hausdorff <= levels[-1].hausdorff
    assert (tmp_path / "lods.glb").stat().st_size > 0
    with pytest.raises(densify.DensifyError) as e:
        densify.build_lods(m, face_counts=[2000, 3000], nodes=30)
    assert e.value.status == "DENSIFY_ERROR_INVALID_ARGUMENT"


def test_lod_default_mode_weights_instead_of_freezing():
    m = grid(60, bump=0.2)
    weighted = densify.build_lods(m, face_counts=[2000, 1000])
    plain = densify.build_lods(m, face_counts=[2000, 1000], preserve="none")
    for w, p in zip(weighted, plain):
        assert w.frozen_faces == 0
        assert w.target_faces - 2 <= w.faces <= w.target_faces
    # The weights change which edges collapse: the meshes differ from plain QEM's.
    assert any(not np.array_equal(w.mesh.faces, p.mesh.faces) for w, p in zip(weighted, plain))
    with pytest.raises(ValueError, match="preserve"):
        densify.build_lods(m, face_counts=[2000], preserve="melt")
    with pytest.raises(ValueError, match="weight_strength"):
        densify.build_lods(m, face_counts=[2000], weight_strength=-1.0)
    with pytest.raises(ValueError, match="weight_source"):
        densify.build_lods(m, face_counts=[2000], weight_source="saliency")
    with pytest.raises(ValueError, match="weight_sharpen"):
        densify.build_lods(m, face_counts=[2000], weight_sharpen=0.0)


def test_lod_glb_carries_the_obj_materials(tmp_path):
    # A textured height field: OBJ + MTL + PNG, as exported by modelling tools.
    data = Path(__file__).resolve().parents[3] / "tests" / "data" / "materials"
    n = 40
    lines = ["mtllib paint.mtl", "usemtl paint"]
    for j in range(n + 1):
        for i in range(n + 1):
            x, y = i / n, j / n
            lines += ["v %r %r %r" % (x, y, float(0.1 * np.sin(6 * x) * np.cos(5 * y))), "vt %r %r" % (x, y)]
    for j in range(n):
        for i in range(n):
            a, b, c, d = (j * (n + 1) + i + 1, j * (n + 1) + i + 2, (j + 1) * (n + 1) + i + 2, (j + 1) * (n + 1) + i + 1)
            lines += ["f %d/%d %d/%d %d/%d" % (a, a, b, b, c, c), "f %d/%d %d/%d %d/%d" % (a, a, c, c, d, d)]
    (tmp_path / "field.obj").write_text("\n".join(lines) + "\n")
    (tmp_path / "paint.mtl").write_text("newmtl paint\nKd 0.5 0.25 1\nmap_Kd checker.png\n")
    (tmp_path / "checker.png").write_bytes((data / "checker.png").read_bytes())
    m = densify.Mesh.load(tmp_path / "field.obj")
    densify.build_lods(m, face_counts=[1600, 800], nodes=30, gltf_path=tmp_path / "lods.glb")
    glb = (tmp_path / "lods.glb").read_bytes()
    json_len = int.from_bytes(glb[12:16], "little")
    doc = json.loads(glb[20 : 20 + json_len])
    bin_start = 20 + json_len + 8
    pbr = doc["materials"][0]["pbrMetallicRoughness"]
    assert doc["materials"][0]["name"] == "paint"
    assert pbr["baseColorFactor"] == [0.5, 0.25, 1.0, 1.0]
    image = doc["images"][doc["textures"][pbr["baseColorTexture"]["index"]]["source"]]
    view = doc["bufferViews"][image["bufferView"]]
    start = bin_start + view.get("byteOffset", 0)
    assert glb[start : start + view["byteLength"]] == (data / "checker.png").read_bytes()


def test_render_gives_an_rgba_array_and_refuses_bad_options():
    m = densify.Mesh.load(SPOT)
    img = densify.render(m, 64, 48, view="iso", wireframe=True)
    assert img.shape == (48, 64, 4) and img.dtype == np.uint8
    assert (img[..., 3] == 255).all()
    assert not (img[24, 32, :3] == img[0, 0, :3]).all()  # the cow, not background
    np.testing.assert_array_equal(img, densify.render(m, 64, 48, view="iso", wireframe=True))
    clear = densify.render(m, 64, 48, azimuth=30, elevation=10, transparent=True, flat=True)
    assert clear[0, 0, 3] == 0 and clear[24, 32, 3] == 255
    with pytest.raises(densify.DensifyError) as e:
        densify.render(m, 0, 10)
    assert e.value.status == "DENSIFY_ERROR_INVALID_ARGUMENT" and "0x10" in e.value.message
    with pytest.raises(densify.DensifyError):
        densify.render(m, 10, 10, elevation=100)
    with pytest.raises(ValueError):
        densify.render(m, view="diagonal")
