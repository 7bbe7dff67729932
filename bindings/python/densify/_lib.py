"""Loading libdensify and declaring the C signatures (mirrors include/densify.h)."""

import ctypes
import ctypes.util
import importlib.machinery
import os
from pathlib import Path
from typing import Any, Iterator, List

c_size = ctypes.c_size_t
c_float_p = ctypes.POINTER(ctypes.c_float)
c_u32_p = ctypes.POINTER(ctypes.c_uint32)

SIZE_MAX = 2 ** (8 * ctypes.sizeof(c_size)) - 1
U32_MAX = 2**32 - 1
U64_MAX = 2**64 - 1


def _candidates() -> Iterator[Path]:
    env = os.environ.get("DENSIFY_LIBRARY")
    if env:
        yield Path(env)
        return
    here = Path(__file__).resolve().parent
    # The library that `pip install` built and placed in the package.
    for suffix in importlib.machinery.EXTENSION_SUFFIXES:
        yield here / ("_libdensify" + suffix)
    # Running from a checkout (bindings/python on sys.path): the repository's build.
    repo = here.parents[2]
    if (repo / "Cargo.toml").is_file():
        targets = [Path(os.environ["CARGO_TARGET_DIR"])] if "CARGO_TARGET_DIR" in os.environ else []
        targets.append(repo / "target")
        for t in targets:
            for profile in ("release", "debug"):
                yield t / profile / "libdensify.so"
    found = ctypes.util.find_library("densify")
    if found:
        yield Path(found)


def load() -> "tuple[ctypes.CDLL, str]":
    """The loaded library and its path: $DENSIFY_LIBRARY if set, else the one
    installed in the package, else (in a checkout) the repository's build, else the
    system's libdensify."""
    tried = []
    for path in _candidates():
        tried.append(str(path))
        if path.is_file() or "/" not in str(path):
            try:
                return ctypes.CDLL(str(path)), str(path)
            except OSError:
                continue
    raise OSError(
        "libdensify not found (tried: %s); install the package with "
        "`pip install ./bindings/python`, or set DENSIFY_LIBRARY" % ", ".join(tried)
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
    "no_faces",
]

class DetectOptions(ctypes.Structure):
    """densify_detect_options."""

    _fields_ = [
        ("size", c_size),
        ("detector", ctypes.c_uint32),
        ("tessellation", ctypes.c_uint32),
        ("rule", ctypes.c_uint32),
        ("seed", ctypes.c_uint64),
        ("nodes", c_size),
        ("sparse_points", c_size),
        ("epochs", ctypes.c_double),
        ("random_count", c_size),
    ]


PROGRESS_FN = ctypes.CFUNCTYPE(ctypes.c_bool, ctypes.c_void_p, ctypes.c_double)


class SimplifyOptions(ctypes.Structure):
    """densify_simplify_options."""

    _fields_ = [
        ("size", c_size),
        ("target_faces", c_size),
        ("target_ratio", ctypes.c_double),
        ("max_error", ctypes.c_double),
        ("strict_freeze", ctypes.c_bool),
        ("boundary_weight", ctypes.c_double),
        ("min_normal_cos", ctypes.c_double),
        ("progress", PROGRESS_FN),
        ("progress_user_data", ctypes.c_void_p),
        ("seam_weight", ctypes.c_double),
        ("normal_weight", ctypes.c_double),
        ("uv_weight", ctypes.c_double),
        ("max_metro_error", ctypes.c_double),
        ("metro_error_stat", ctypes.c_uint32),
        ("metro_samples", ctypes.c_uint64),
        ("block_faces", ctypes.c_uint64),
        ("block_share", ctypes.c_double),
    ]


class SimplifyStats(ctypes.Structure):
    """densify_simplify_stats."""

    _fields_ = [
        ("size", c_size),
        ("faces_in", c_size),
        ("faces_out", c_size),
        ("target_faces", c_size),
        ("frozen_faces", c_size),
        ("collapses", c_size),
        ("max_collapse_cost", ctypes.c_double),
        ("target_reached", ctypes.c_bool),
        ("metro_error", ctypes.c_double),
        ("blocks", ctypes.c_uint64),
    ]


class MetroOptions(ctypes.Structure):
    """densify_metro_options."""

    _fields_ = [
        ("size", c_size),
        ("samples", ctypes.c_uint64),
        ("vertex_samples", ctypes.c_bool),
        ("edge_samples", ctypes.c_bool),
        ("face_samples", ctypes.c_bool),
        ("region_centers", c_float_p),
        ("region_center_count", c_size),
        ("region_radius", ctypes.c_double),
    ]


class RenderOptions(ctypes.Structure):
    """densify_render_options."""

    _fields_ = [
        ("size", c_size),
        ("width", ctypes.c_uint32),
        ("height", ctypes.c_uint32),
        ("view", ctypes.c_uint32),
        ("azimuth", ctypes.c_double),
        ("elevation", ctypes.c_double),
        ("up", ctypes.c_uint32),
        ("shading", ctypes.c_uint32),
        ("wireframe", ctypes.c_uint32),
        ("transparent", ctypes.c_uint32),
        ("samples", ctypes.c_uint32),
    ]


class MetroResult(ctypes.Structure):
    """densify_metro_result."""

    _fields_ = [
        ("size", c_size),
        ("hausdorff", ctypes.c_double),
        ("forward_max", ctypes.c_double),
        ("forward_mean", ctypes.c_double),
        ("forward_rms", ctypes.c_double),
        ("backward_max", ctypes.c_double),
        ("backward_mean", ctypes.c_double),
        ("backward_rms", ctypes.c_double),
        ("bbox_diagonal", ctypes.c_double),
        ("forward_samples", ctypes.c_uint64),
        ("backward_samples", ctypes.c_uint64),
        ("region_hausdorff", ctypes.c_double),
        ("region_samples", ctypes.c_uint64),
    ]


class LodOptions(ctypes.Structure):
    """densify_lod_options."""

    _fields_ = [
        ("size", c_size),
        ("level_count", c_size),
        ("face_counts", ctypes.POINTER(c_size)),
        ("face_counts_len", c_size),
        ("rings", ctypes.c_uint32),
        ("seed", ctypes.c_uint64),
        ("nodes", c_size),
        ("strict_freeze", ctypes.c_bool),
        ("metro_samples", ctypes.c_uint64),
        ("pixel_error", ctypes.c_double),
        ("screen_height", ctypes.c_double),
        ("progress", PROGRESS_FN),
        ("progress_user_data", ctypes.c_void_p),
        ("detector", ctypes.c_uint32),
        ("preserve", ctypes.c_uint32),
        ("weight_strength", ctypes.c_double),
        ("weight_radius", ctypes.c_double),
        ("weight_source", ctypes.c_uint32),
        ("weight_sharpen", ctypes.c_double),
    ]


class LodLevel(ctypes.Structure):
    """densify_lod_level."""

    _fields_ = [
        ("size", c_size),
        ("target_faces", c_size),
        ("faces", c_size),
        ("ring", ctypes.c_uint32),
        ("frozen_faces", c_size),
        ("hausdorff", ctypes.c_double),
        ("mean", ctypes.c_double),
        ("rms", ctypes.c_double),
        ("bbox_diagonal", ctypes.c_double),
        ("screen_coverage", ctypes.c_double),
    ]


def field_names(struct: Any) -> List[str]:
    """The field names of a ctypes structure, ``size`` excluded."""
    return [f[0] for f in struct._fields_ if f[0] != "size"]


BUFFER_POSITIONS, BUFFER_NORMALS, BUFFER_UVS = 0, 1, 2
ORIGIN_VERTICES, ORIGIN_FACES, ORIGIN_FROZEN_FACES = 0, 1, 2
DETECTORS = {"ng": 0, "random": 1, "ms": 2, "sp": 3, "3dh": 4, "3ds": 5, "sdc": 6, "hks": 7, "learned": 8}
PRESERVE = {"weight": 0, "freeze": 1, "none": 2}
WEIGHT_SOURCES = {"field": 0, "points": 1}

lib, path = load()
st = ctypes.c_int
vp = ctypes.c_void_p


def _sig(name: str, restype: Any, *argtypes: Any) -> None:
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
_sig("densify_mesh_load", st, ctypes.c_char_p, ctypes.POINTER(vp))
_sig("densify_mesh_save", st, vp, ctypes.c_char_p)
_sig("densify_detect_options_default", DetectOptions)
_sig("densify_detect", st, vp, ctypes.POINTER(DetectOptions), ctypes.POINTER(vp))
_sig("densify_detection_vertices", st, vp, ctypes.POINTER(c_u32_p), ctypes.POINTER(c_size))
_sig("densify_detection_points", st, vp, ctypes.POINTER(c_float_p), ctypes.POINTER(c_size))
_sig("densify_detection_field", st, vp, ctypes.POINTER(c_float_p), ctypes.POINTER(c_size))
_sig("densify_detection_count", c_size, vp)
_sig("densify_detection_free", None, vp)
_sig("densify_frozen_from_vertices", st, vp, c_u32_p, c_size, ctypes.c_uint32, ctypes.POINTER(vp))
_sig("densify_frozen_from_detection", st, vp, vp, ctypes.c_uint32, ctypes.POINTER(vp))
_sig("densify_frozen_from_faces", st, vp, c_u32_p, c_size, ctypes.POINTER(vp))
_sig("densify_frozen_faces", st, vp, ctypes.POINTER(c_u32_p), ctypes.POINTER(c_size))
_sig("densify_frozen_count", c_size, vp)
_sig("densify_frozen_free", None, vp)
_sig("densify_simplify_options_default", SimplifyOptions)
_sig("densify_simplify", st, vp, vp, ctypes.POINTER(SimplifyOptions), ctypes.POINTER(vp))
_sig("densify_simplified_mesh", vp, vp)
_sig("densify_simplified_stats", st, vp, ctypes.POINTER(SimplifyStats))
_sig("densify_simplified_reason", ctypes.c_char_p, vp)
_sig("densify_simplified_origin", st, vp, ctypes.c_uint32, ctypes.POINTER(c_u32_p), ctypes.POINTER(c_size))
_sig("densify_simplified_free", None, vp)
_sig("densify_metro_options_default", MetroOptions)
_sig("densify_metro", st, vp, vp, ctypes.POINTER(MetroOptions), ctypes.POINTER(MetroResult))
_sig("densify_render_options_default", RenderOptions)
_sig("densify_render_buffer_size", st, ctypes.POINTER(RenderOptions), ctypes.POINTER(c_size))
_sig("densify_render_rgba", st, vp, ctypes.POINTER(RenderOptions), ctypes.c_void_p, c_size)
_sig("densify_lod_options_default", LodOptions)
_sig("densify_lod_build", st, vp, ctypes.POINTER(LodOptions), ctypes.POINTER(vp))
_sig("densify_lod_set_level_count", c_size, vp)
_sig("densify_lod_set_level_mesh", vp, vp, c_size)
_sig("densify_lod_set_level", st, vp, c_size, ctypes.POINTER(LodLevel))
_sig("densify_lod_set_detection", vp, vp)
_sig("densify_lod_set_save_gltf", st, vp, ctypes.c_char_p)
_sig("densify_lod_set_free", None, vp)
