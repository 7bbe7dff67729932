"""Loading libdensify and declaring the C signatures (mirrors include/densify.h)."""

import ctypes
import ctypes.util
import os
from pathlib import Path

c_size = ctypes.c_size_t
c_float_p = ctypes.POINTER(ctypes.c_float)
c_u32_p = ctypes.POINTER(ctypes.c_uint32)


def _candidates():
    env = os.environ.get("DENSIFY_LIBRARY")
    if env:
        yield Path(env)
        return
    here = Path(__file__).resolve()
    repo = here.parents[3]  # bindings/python/densify/_lib.py -> repository root
    targets = [Path(os.environ["CARGO_TARGET_DIR"])] if "CARGO_TARGET_DIR" in os.environ else []
    targets.append(repo / "target")
    for t in targets:
        for profile in ("release", "debug"):
            yield t / profile / "libdensify.so"
    found = ctypes.util.find_library("densify")
    if found:
        yield Path(found)


def load():
    """The loaded library: $DENSIFY_LIBRARY, else the repository's build, else the
    system's libdensify."""
    tried = []
    for path in _candidates():
        tried.append(str(path))
        if path.is_file() or "/" not in str(path):
            try:
                return ctypes.CDLL(str(path))
            except OSError:
                continue
    raise OSError(
        "libdensify not found (tried: %s); build it with `cargo build --release` "
        "or set DENSIFY_LIBRARY" % ", ".join(tried)
    )


class MeshDesc(ctypes.Structure):
    """densify_mesh_desc."""

    _fields_ = [
        ("size", c_size),
        ("positions", c_float_p),
        ("vertex_count", c_size),
        ("position_stride", c_size),
        ("indices", c_u32_p),
        ("index_count", c_size),
        ("normals", c_float_p),
        ("normal_stride", c_size),
        ("uvs", c_float_p),
        ("uv_stride", c_size),
        ("weld_by_position", ctypes.c_bool),
    ]


class MeshInfo(ctypes.Structure):
    """densify_mesh_info."""

    _fields_ = [
        ("size", c_size),
        ("vertex_count", c_size),
        ("file_vertex_count", c_size),
        ("face_count", c_size),
        ("edge_count", c_size),
        ("boundary_edge_count", c_size),
        ("boundary_loop_count", c_size),
        ("non_manifold_edge_count", c_size),
        ("non_manifold_vertex_count", c_size),
        ("inconsistent_edge_count", c_size),
        ("component_count", c_size),
        ("euler_characteristic", ctypes.c_int64),
        ("genus", ctypes.c_int64),
        ("bbox_min", ctypes.c_float * 3),
        ("bbox_max", ctypes.c_float * 3),
        ("bbox_diagonal", ctypes.c_double),
        ("area", ctypes.c_double),
        ("has_normals", ctypes.c_bool),
        ("has_uvs", ctypes.c_bool),
        ("is_manifold", ctypes.c_bool),
    ]


class Finding(ctypes.Structure):
    """densify_finding."""

    _fields_ = [
        ("kind", ctypes.c_int),
        ("element", ctypes.c_uint32),
        ("other", ctypes.c_uint32),
        ("fatal", ctypes.c_bool),
    ]


FINDING_KINDS = [
    "non_finite_position",
    "non_finite_attribute",
    "attribute_length",
    "index_out_of_range",
    "repeated_index",
    "zero_area",
    "duplicate_face",
    "unreferenced_vertex",
    "weld_out_of_range",
]

BUFFER_POSITIONS, BUFFER_NORMALS, BUFFER_UVS = 0, 1, 2

lib = load()
st = ctypes.c_int
vp = ctypes.c_void_p


def _sig(name, restype, *argtypes):
    f = getattr(lib, name)
    f.restype = restype
    f.argtypes = list(argtypes)


_sig("densify_version", ctypes.c_char_p)
_sig("densify_last_error_message", ctypes.c_char_p)
_sig("densify_status_name", ctypes.c_char_p, ctypes.c_int32)
_sig("densify_mesh_desc_default", MeshDesc)
_sig("densify_mesh_new", st, ctypes.POINTER(MeshDesc), ctypes.POINTER(vp))
_sig("densify_mesh_clone", st, vp, ctypes.POINTER(vp))
_sig("densify_mesh_free", None, vp)
_sig("densify_mesh_vertex_count", c_size, vp)
_sig("densify_mesh_face_count", c_size, vp)
_sig("densify_mesh_buffer", st, vp, ctypes.c_uint32, ctypes.POINTER(c_float_p), ctypes.POINTER(c_size))
_sig("densify_mesh_indices", st, vp, ctypes.POINTER(c_u32_p), ctypes.POINTER(c_size))
_sig("densify_mesh_get_info", st, vp, ctypes.POINTER(MeshInfo))
_sig("densify_mesh_validate", st, vp, ctypes.POINTER(vp))
_sig("densify_report_count", c_size, vp)
_sig("densify_report_get", st, vp, c_size, ctypes.POINTER(Finding))
_sig("densify_report_message", ctypes.c_char_p, vp, c_size)
_sig("densify_report_free", None, vp)
