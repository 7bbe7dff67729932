"""Python bindings of densify: level-of-detail sets that keep what matters.

The package calls the densify C library through ctypes; ``pip install`` builds the
library and places it in the package, so nothing needs to be set. Arrays go in and
come out as numpy arrays. A small height field, its interest points, and a
simplification that keeps the faces around them bit-identical:

>>> import numpy as np, densify
>>> n = 24                                         # a 24 x 24 vertex height field
>>> i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
>>> positions = np.stack([i.ravel(), j.ravel(), np.sin(i.ravel() / 3.0)], axis=1)
>>> a = (i[:-1, :-1] * n + j[:-1, :-1]).ravel()    # lower-left corner of every quad
>>> faces = np.concatenate([np.stack([a, a + n, a + n + 1], 1), np.stack([a, a + n + 1, a + 1], 1)])
>>> mesh = densify.Mesh.from_arrays(positions, faces)
>>> keep = densify.detect(mesh, nodes=40, seed=1)   # interest vertices (neural gas)
>>> out = densify.simplify(mesh, target_faces=200, frozen_vertices=keep, rings=1)
>>> (mesh.face_count, out.stats["faces_out"] <= 200, out.stats["target_reached"])
(1058, True, True)

Files work the same way (``densify.Mesh.load("in.obj")``, ``out.mesh.save("out.glb")``),
and :func:`build_lods` builds a whole LOD set. Arguments are checked before they reach
the library: a wrong type raises :class:`TypeError`, a value out of range
:class:`ValueError`, both naming the argument. Failing library calls raise
:class:`DensifyError` with the library's status and message (an empty mesh, for
instance: ``DENSIFY_ERROR_INVALID_MESH``, "the mesh has no faces").
"""

from __future__ import annotations

import ctypes
import math
import numbers
import os
from typing import Any, Callable, Dict, List, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

from . import _lib
from ._lib import lib

__all__ = [
    "DensifyError",
    "LodLevel",
    "Mesh",
    "Simplified",
    "build_lods",
    "detect",
    "frozen_faces",
    "metro",
    "render",
    "simplify",
    "version",
]

PathLike = Union[str, "os.PathLike[str]"]
Progress = Callable[[float], bool]


class DensifyError(Exception):
    """A failed densify call. ``status`` is the densify_status name (e.g.
    ``"DENSIFY_ERROR_INVALID_MESH"``), ``message`` the library's message."""

    def __init__(self, status: str, message: str) -> None:
        super().__init__("%s: %s" % (status, message))
        self.status = status
        self.message = message


def _check(status: int) -> None:
    if status != 0:
        name = str(lib.densify_status_name(status).decode())
        raise DensifyError(name, str(lib.densify_last_error_message().decode(errors="replace")))


def version() -> str:
    """The library's version string, "MAJOR.MINOR.PATCH"."""
    return str(lib.densify_version().decode())


# ---- argument checks: every value is checked here, before it becomes a C value ----


def _int(value: Any, name: str, lo: int = 0, hi: int = _lib.SIZE_MAX) -> int:
    """An integer in [lo, hi] (bool is not an integer here)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise TypeError("%s must be an integer, got %s" % (name, type(value).__name__))
    v = int(value)
    if not lo <= v <= hi:
        raise ValueError("%s must be in [%d, %d], got %d" % (name, lo, hi, v))
    return v


def _float(value: Any, name: str, lo: float, hi: float = math.inf, lo_open: bool = False) -> float:
    """A finite real in [lo, hi] (or (lo, hi] with ``lo_open``)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError("%s must be a number, got %s" % (name, type(value).__name__))
    v = float(value)
    if not math.isfinite(v) or v < lo or (lo_open and v == lo) or v > hi:
        interval = "%s%g, %g]" % ("(" if lo_open else "[", lo, hi)
        raise ValueError("%s must be a finite number in %s, got %r" % (name, interval, value))
    return v


def _bool(value: Any, name: str) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError("%s must be True or False, got %s" % (name, type(value).__name__))
    return bool(value)


def _callable(value: Any, name: str) -> None:
    if value is not None and not callable(value):
        raise TypeError("%s must be callable (fraction -> bool) or None, got %s" % (name, type(value).__name__))


def _path(value: Any, name: str) -> bytes:
    if not isinstance(value, (str, os.PathLike)):
        raise TypeError("%s must be a str or os.PathLike, got %s" % (name, type(value).__name__))
    return os.fsencode(value)


def _mesh(value: Any, name: str) -> "Mesh":
    if not isinstance(value, Mesh):
        raise TypeError("%s must be a densify.Mesh, got %s" % (name, type(value).__name__))
    return value


def _float_array(a: Any, width: int, name: str) -> "npt.NDArray[np.float32]":
    """An (n, width) array of real numbers as contiguous float32."""
    arr = np.asarray(a)
    if arr.dtype == object or not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)):
        raise TypeError("%s must hold real numbers, got dtype %s" % (name, arr.dtype))
    if arr.ndim != 2 or arr.shape[1] != width:
        raise ValueError("%s must have shape (n, %d), got %s" % (name, width, arr.shape))
    return np.ascontiguousarray(arr, dtype=np.float32)


def _index_array(a: Any, name: str, hi: int = _lib.U32_MAX) -> "npt.NDArray[np.uint32]":
    """A 1-D array of indices in [0, hi] as contiguous uint32 (an empty list is fine)."""
    arr = np.asarray(a)
    if arr.size == 0:
        return np.zeros(0, dtype=np.uint32)
    if isinstance(a, (str, bytes)) or not np.issubdtype(arr.dtype, np.integer):
        raise TypeError("%s must hold integers, got dtype %s" % (name, arr.dtype))
    if arr.ndim != 1:
        raise ValueError("%s must be one-dimensional, got shape %s" % (name, arr.shape))
    if arr.min() < 0 or arr.max() > hi:
        raise ValueError("%s must hold indices in [0, %d], got %d" % (name, hi, arr.min() if arr.min() < 0 else arr.max()))
    return np.ascontiguousarray(arr, dtype=np.uint32)


class Mesh:
    """An indexed triangle mesh owned by the library (a ``densify_mesh *``).

    >>> m = densify.Mesh.from_arrays([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
    ...                              [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    >>> m.face_count, m.info()["genus"], m.positions.shape, m.faces.dtype == np.uint32
    (4, 0, (4, 3), True)
    """

    def __init__(self, handle: int) -> None:
        if not handle:
            raise ValueError("Mesh needs a non-NULL handle; use Mesh.from_arrays or Mesh.load")
        self._h = ctypes.c_void_p(handle)

    @classmethod
    def from_arrays(
        cls,
        positions: npt.ArrayLike,
        faces: npt.ArrayLike,
        normals: Optional[npt.ArrayLike] = None,
        uvs: Optional[npt.ArrayLike] = None,
        weld_by_position: bool = True,
    ) -> "Mesh":
        """Copies arrays: ``positions`` (N, 3) real numbers, ``faces`` (M, 3) integer
        vertex indices, optional ``normals`` (N, 3) and ``uvs`` (N, 2). Vertices with
        bit-identical positions are welded for topology (not merged) unless
        ``weld_by_position`` is False. No faces at all is refused like an empty file
        (:class:`DensifyError`, ``DENSIFY_ERROR_INVALID_MESH``)."""
        pos = _float_array(positions, 3, "positions")
        f = np.asarray(faces)
        if f.size == 0:
            # Refused by the library, with the message every entry point gives.
            f = np.zeros((0, 3), dtype=np.int64)
        elif isinstance(faces, (str, bytes)) or not np.issubdtype(f.dtype, np.integer):
            raise TypeError("faces must hold integers, got dtype %s" % f.dtype)
        if f.ndim != 2 or f.shape[1] != 3:
            raise ValueError("faces must have shape (m, 3), got %s" % (f.shape,))
        if f.size and (f.min() < 0 or f.max() > _lib.U32_MAX):
            raise DensifyError("DENSIFY_ERROR_INVALID_MESH", "a face index is negative or above 2^32 - 1")
        weld = _bool(weld_by_position, "weld_by_position")
        idx = np.ascontiguousarray(f, dtype=np.uint32)
        d = lib.densify_mesh_desc_default()
        d.positions = pos.ctypes.data_as(_lib.c_float_p)
        d.vertex_count = pos.shape[0]
        d.indices = idx.ctypes.data_as(_lib.c_u32_p)
        d.index_count = idx.size
        keep = [pos, idx]
        if normals is not None:
            nrm = _float_array(normals, 3, "normals")
            if nrm.shape[0] != pos.shape[0]:
                raise ValueError("normals has %d rows for %d vertices" % (nrm.shape[0], pos.shape[0]))
            keep.append(nrm)
            d.normals = nrm.ctypes.data_as(_lib.c_float_p)
        if uvs is not None:
            uv = _float_array(uvs, 2, "uvs")
            if uv.shape[0] != pos.shape[0]:
                raise ValueError("uvs has %d rows for %d vertices" % (uv.shape[0], pos.shape[0]))
            keep.append(uv)
            d.uvs = uv.ctypes.data_as(_lib.c_float_p)
        d.weld_by_position = weld
        out = ctypes.c_void_p()
        _check(lib.densify_mesh_new(ctypes.byref(d), ctypes.byref(out)))
        del keep
        return cls(out.value or 0)

    @classmethod
    def load(cls, path: PathLike) -> "Mesh":
        """Reads a mesh file (OBJ, glTF/GLB, PLY, OFF, STL)."""
        p = _path(path, "path")
        out = ctypes.c_void_p()
        _check(lib.densify_mesh_load(p, ctypes.byref(out)))
        return cls(out.value or 0)

    def save(self, path: PathLike) -> None:
        """Writes the mesh in the format its extension names, atomically."""
        _check(lib.densify_mesh_save(self._handle(), _path(path, "path")))

    def close(self) -> None:
        """Frees the mesh now (also done when the object is collected)."""
        if getattr(self, "_h", None) is not None and self._h.value:
            lib.densify_mesh_free(self._h)
        self._h = ctypes.c_void_p()

    def __del__(self) -> None:
        self.close()

    def __enter__(self) -> "Mesh":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _handle(self) -> ctypes.c_void_p:
        if not self._h.value:
            raise DensifyError("DENSIFY_ERROR_NULL_POINTER", "the mesh was closed")
        return self._h

    def clone(self) -> "Mesh":
        """An independent copy."""
        out = ctypes.c_void_p()
        _check(lib.densify_mesh_clone(self._handle(), ctypes.byref(out)))
        return Mesh(out.value or 0)

    @property
    def vertex_count(self) -> int:
        """Render vertices (file vertices plus seam copies)."""
        return int(lib.densify_mesh_vertex_count(self._handle()))

    @property
    def face_count(self) -> int:
        """Triangles."""
        return int(lib.densify_mesh_face_count(self._handle()))

    def _buffer(self, which: int, width: int) -> "Optional[npt.NDArray[np.float32]]":
        data = _lib.c_float_p()
        n = _lib.c_size()
        _check(lib.densify_mesh_buffer(self._handle(), which, ctypes.byref(data), ctypes.byref(n)))
        if not data:
            return None
        return np.ctypeslib.as_array(data, shape=(n.value,)).reshape(-1, width).copy()

    @property
    def positions(self) -> "npt.NDArray[np.float32]":
        """(N, 3) float32 copy of the positions."""
        out = self._buffer(_lib.BUFFER_POSITIONS, 3)
        assert out is not None
        return out

    @property
    def normals(self) -> "Optional[npt.NDArray[np.float32]]":
        """(N, 3) float32 copy of the normals, or None."""
        return self._buffer(_lib.BUFFER_NORMALS, 3)

    @property
    def uvs(self) -> "Optional[npt.NDArray[np.float32]]":
        """(N, 2) float32 copy of the texture coordinates, or None."""
        return self._buffer(_lib.BUFFER_UVS, 2)

    @property
    def faces(self) -> "npt.NDArray[np.uint32]":
        """(M, 3) uint32 copy of the triangles."""
        data = _lib.c_u32_p()
        n = _lib.c_size()
        _check(lib.densify_mesh_indices(self._handle(), ctypes.byref(data), ctypes.byref(n)))
        return np.ctypeslib.as_array(data, shape=(n.value,)).reshape(-1, 3).copy()

    def info(self) -> Dict[str, Any]:
        """Counts, topology and extent as a dict (genus is None when undefined)."""
        i = _lib.MeshInfo()
        i.size = ctypes.sizeof(i)
        _check(lib.densify_mesh_get_info(self._handle(), ctypes.byref(i)))
        out: Dict[str, Any] = {name: getattr(i, name) for name in _lib.field_names(_lib.MeshInfo)}
        out["bbox_min"] = list(i.bbox_min)
        out["bbox_max"] = list(i.bbox_max)
        out["genus"] = None if i.genus < 0 else i.genus
        return out

    def validate(self) -> List[Dict[str, Any]]:
        """Non-fatal findings as dicts: kind, element, other, fatal, message."""
        r = ctypes.c_void_p()
        _check(lib.densify_mesh_validate(self._handle(), ctypes.byref(r)))
        try:
            out = []
            for k in range(lib.densify_report_count(r)):
                f = _lib.Finding()
                _check(lib.densify_report_get(r, k, ctypes.byref(f)))
                out.append(
                    {
                        "kind": _lib.FINDING_KINDS[f.kind] if f.kind < len(_lib.FINDING_KINDS) else f.kind,
                        "element": f.element,
                        "other": f.other,
                        "fatal": f.fatal,
                        "message": lib.densify_report_message(r, k).decode(),
                    }
                )
            return out
        finally:
            lib.densify_report_free(r)


def _u32_view(ptr: Any, n: int) -> "npt.NDArray[np.uint32]":
    if n == 0:
        return np.zeros(0, dtype=np.uint32)
    return np.ctypeslib.as_array(ptr, shape=(n,)).copy()


def detect(
    mesh: Mesh,
    detector: str = "ng",
    seed: int = 0,
    nodes: Optional[int] = None,
    epochs: Optional[float] = None,
    random_count: Optional[int] = None,
    with_field: bool = False,
) -> Any:
    """Interest vertices (ascending uint32 array of file-vertex indices) found by the
    neural gas (``"ng"``: ``nodes`` >= 1, default 1500, and ``epochs`` > 0), the
    random baseline (``"random"``: ``random_count`` >= 1 vertices, default 100) or a
    comparison detector with its default options: ``"ms"`` mesh saliency, ``"sp"``
    salient points, ``"3dh"`` Harris 3D, ``"3ds"`` 3D-SIFT, ``"sdc"`` scale-dependent
    corners, ``"hks"`` heat kernel signature. With ``with_field``, returns
    ``(vertices, field)``, the field a float32 array with one importance in [0, 1] per
    mesh vertex (empty for ng and random).

    >>> keep = densify.detect(mesh, nodes=40, seed=1)
    >>> bool(len(keep) > 0 and (np.diff(keep.astype(int)) > 0).all())
    True
    """
    m = _mesh(mesh, "mesh")
    if not isinstance(detector, str) or detector not in _lib.DETECTORS:
        raise ValueError("detector must be one of %s, got %r" % (sorted(_lib.DETECTORS), detector))
    if not isinstance(with_field, (bool, np.bool_)):
        raise TypeError("with_field must be a bool, got %s" % type(with_field).__name__)
    if detector not in ("ng", "random") and (nodes is not None or epochs is not None or random_count is not None):
        raise ValueError("nodes, epochs and random_count apply to ng and random, not %r" % detector)
    o = lib.densify_detect_options_default()
    o.detector = _lib.DETECTORS[detector]
    o.seed = _int(seed, "seed", 0, _lib.U64_MAX)
    if detector == "ng" and random_count is not None:
        raise ValueError("random_count applies to the random detector, not %r" % detector)
    if detector == "random" and (nodes is not None or epochs is not None):
        raise ValueError("nodes and epochs apply to the ng detector, not %r" % detector)
    if nodes is not None:
        o.nodes = _int(nodes, "nodes", 1)
    if epochs is not None:
        o.epochs = _float(epochs, "epochs", 0.0, lo_open=True)
    if random_count is not None:
        o.random_count = _int(random_count, "random_count", 1)
    d = ctypes.c_void_p()
    _check(lib.densify_detect(m._handle(), ctypes.byref(o), ctypes.byref(d)))
    try:
        ptr = _lib.c_u32_p()
        n = _lib.c_size()
        _check(lib.densify_detection_vertices(d, ctypes.byref(ptr), ctypes.byref(n)))
        vertices = _u32_view(ptr, n.value)
        if not with_field:
            return vertices
        fptr = _lib.c_float_p()
        _check(lib.densify_detection_field(d, ctypes.byref(fptr), ctypes.byref(n)))
        if n.value == 0:
            return vertices, np.zeros(0, dtype=np.float32)
        return vertices, np.ctypeslib.as_array(fptr, shape=(n.value,)).copy()
    finally:
        lib.densify_detection_free(d)


class _Frozen:
    def __init__(
        self,
        mesh: Mesh,
        vertices: Optional[npt.ArrayLike] = None,
        rings: int = 1,
        faces: Optional[npt.ArrayLike] = None,
    ) -> None:
        self._h = ctypes.c_void_p()
        if faces is not None:
            arr = _index_array(faces, "frozen_faces")
            _check(
                lib.densify_frozen_from_faces(
                    mesh._handle(), arr.ctypes.data_as(_lib.c_u32_p), arr.size, ctypes.byref(self._h)
                )
            )
        else:
            arr = _index_array(vertices if vertices is not None else [], "vertices")
            _check(
                lib.densify_frozen_from_vertices(
                    mesh._handle(), arr.ctypes.data_as(_lib.c_u32_p), arr.size, rings, ctypes.byref(self._h)
                )
            )

    def faces(self) -> "npt.NDArray[np.uint32]":
        ptr = _lib.c_u32_p()
        n = _lib.c_size()
        _check(lib.densify_frozen_faces(self._h, ctypes.byref(ptr), ctypes.byref(n)))
        return _u32_view(ptr, n.value)

    def __del__(self) -> None:
        if getattr(self, "_h", None) is not None and self._h.value:
            lib.densify_frozen_free(self._h)
            self._h = ctypes.c_void_p()


def frozen_faces(mesh: Mesh, vertices: npt.ArrayLike, rings: int = 1) -> "npt.NDArray[np.uint32]":
    """The paper's n-ring face set around seed vertices, as ascending face indices:
    ``rings`` = 1 gives the faces touching the seeds, 0 none.

    >>> densify.frozen_faces(mesh, [0], rings=1)
    array([  0, 529], dtype=uint32)
    """
    m = _mesh(mesh, "mesh")
    r = _int(rings, "rings", 0, _lib.U32_MAX)
    return _Frozen(m, vertices=vertices if vertices is not None else [], rings=r).faces()


class Simplified:
    """The result of :func:`simplify`: ``mesh`` (a :class:`Mesh` copy), ``stats``
    (dict: faces_in, faces_out, target_faces, frozen_faces, collapses,
    max_collapse_cost, target_reached, metro_error, blocks), ``reason`` (str or None),
    ``vertex_origin``, ``face_origin`` and ``frozen_faces`` (uint32 arrays)."""

    mesh: Mesh
    stats: Dict[str, Any]
    reason: Optional[str]
    vertex_origin: "npt.NDArray[np.uint32]"
    face_origin: "npt.NDArray[np.uint32]"
    frozen_faces: "npt.NDArray[np.uint32]"

    def __init__(self, handle: int) -> None:
        try:
            out = ctypes.c_void_p()
            _check(lib.densify_mesh_clone(lib.densify_simplified_mesh(handle), ctypes.byref(out)))
            self.mesh = Mesh(out.value or 0)
            st = _lib.SimplifyStats()
            st.size = ctypes.sizeof(st)
            _check(lib.densify_simplified_stats(handle, ctypes.byref(st)))
            self.stats = {name: getattr(st, name) for name in _lib.field_names(_lib.SimplifyStats)}
            r = lib.densify_simplified_reason(handle)
            self.reason = r.decode() if r else None

            def table(which: int) -> "npt.NDArray[np.uint32]":
                ptr = _lib.c_u32_p()
                n = _lib.c_size()
                _check(lib.densify_simplified_origin(handle, which, ctypes.byref(ptr), ctypes.byref(n)))
                return _u32_view(ptr, n.value)

            self.vertex_origin = table(_lib.ORIGIN_VERTICES)
            self.face_origin = table(_lib.ORIGIN_FACES)
            self.frozen_faces = table(_lib.ORIGIN_FROZEN_FACES)
        finally:
            lib.densify_simplified_free(handle)


_ERROR_STATS = {"mean": 0, "rms": 1, "max": 2}


def _progress_callback(progress: Progress, errors: List[BaseException]) -> Any:
    """A C progress callback that calls ``progress`` and records its exceptions
    (an exception must never unwind through C)."""

    def cb(_user: Any, fraction: float) -> bool:
        try:
            return bool(progress(fraction))
        except BaseException as e:
            errors.append(e)
            return False

    return _lib.PROGRESS_FN(cb)


def simplify(
    mesh: Mesh,
    target_faces: Optional[int] = None,
    ratio: float = 0.1,
    frozen_vertices: Optional[npt.ArrayLike] = None,
    rings: int = 1,
    frozen_faces: Optional[npt.ArrayLike] = None,
    strict_freeze: bool = False,
    max_error: float = 0.0,
    progress: Optional[Progress] = None,
    max_metro_error: Optional[float] = None,
    error_stat: str = "mean",
    metro_samples: Optional[int] = None,
    block_faces: Optional[int] = None,
    block_share: Optional[float] = None,
) -> Simplified:
    """Quadric edge collapse to ``target_faces`` (>= 1; when None, ``ratio`` in (0, 1]
    of the faces), keeping the ``rings``-ring faces around ``frozen_vertices`` (or the
    given ``frozen_faces``, not both) bit-identical. ``max_error`` (>= 0, 0 = none)
    bounds the quadric cost of a collapse. ``progress(fraction) -> bool`` may cancel by
    returning False (raises DensifyError with status DENSIFY_ERROR_CANCELLED).

    With ``max_metro_error`` (> 0, a fraction of the bounding-box diagonal) the result
    is the coarsest one found whose Metro ``error_stat`` ("mean", "rms" or "max") stays
    within it, measured with ``metro_samples`` samples per direction (default 50 000);
    a given ``target_faces`` is then a floor (none when omitted), and
    ``stats["metro_error"]`` holds the measured value.

    A mesh of at least twice ``block_faces`` faces (default 16 384; 0: always one
    piece) is cut into spatial blocks collapsed in parallel, the first round to
    ``block_share`` (>= 1, default 1.5) times the budget, before one global pass;
    ``stats["blocks"]`` says how many (1: one piece). The result never depends on the
    thread count.

    >>> out = densify.simplify(mesh, target_faces=300)
    >>> out.stats["faces_out"] <= 300, out.mesh.face_count == out.stats["faces_out"]
    (True, True)
    """
    m = _mesh(mesh, "mesh")
    o = lib.densify_simplify_options_default()
    if target_faces is not None:
        o.target_faces = _int(target_faces, "target_faces", 1)
    else:
        o.target_ratio = _float(ratio, "ratio", 0.0, 1.0, lo_open=True)
    o.strict_freeze = _bool(strict_freeze, "strict_freeze")
    o.max_error = _float(max_error, "max_error", 0.0)
    if max_metro_error is not None:
        if not isinstance(error_stat, str) or error_stat not in _ERROR_STATS:
            raise ValueError("error_stat must be one of %s, got %r" % (sorted(_ERROR_STATS), error_stat))
        o.max_metro_error = _float(max_metro_error, "max_metro_error", 0.0, lo_open=True)
        o.metro_error_stat = _ERROR_STATS[error_stat]
        if metro_samples is not None:
            o.metro_samples = _int(metro_samples, "metro_samples", 1, _lib.U64_MAX)
        if target_faces is None:
            o.target_faces = 1
    elif metro_samples is not None or error_stat != "mean":
        raise ValueError("error_stat and metro_samples apply only with max_metro_error")
    if block_faces is not None:
        o.block_faces = _int(block_faces, "block_faces", 0, _lib.U64_MAX)
    if block_share is not None:
        o.block_share = _float(block_share, "block_share", 1.0)
    if frozen_vertices is not None and frozen_faces is not None:
        raise ValueError("give frozen_vertices or frozen_faces, not both")
    r = _int(rings, "rings", 0, _lib.U32_MAX)
    _callable(progress, "progress")
    errors: List[BaseException] = []
    if progress is not None:
        o.progress = _progress_callback(progress, errors)
    fz = None
    if frozen_vertices is not None or frozen_faces is not None:
        fz = _Frozen(m, vertices=frozen_vertices, rings=r, faces=frozen_faces)
    out = ctypes.c_void_p()
    status = lib.densify_simplify(m._handle(), fz._h if fz else None, ctypes.byref(o), ctypes.byref(out))
    if errors:
        raise errors[0]
    _check(status)
    return Simplified(out.value or 0)


def metro(reference: Mesh, approximation: Mesh, samples: Optional[int] = None) -> Dict[str, Any]:
    """Metro error of ``approximation`` against ``reference`` as a dict (mesh units;
    ``bbox_diagonal`` is the reference's): hausdorff, forward/backward max, mean and
    rms, sample counts. ``samples`` (>= 1) is the face-sample target per direction;
    default: 10 x the larger face count, as Metro does.

    >>> densify.metro(mesh, mesh)["hausdorff"] < 1e-12
    True
    """
    a = _mesh(reference, "reference")
    b = _mesh(approximation, "approximation")
    o = lib.densify_metro_options_default()
    if samples is not None:
        o.samples = _int(samples, "samples", 1, _lib.U64_MAX)
    r = _lib.MetroResult()
    r.size = ctypes.sizeof(r)
    _check(lib.densify_metro(a._handle(), b._handle(), ctypes.byref(o), ctypes.byref(r)))
    return {
        name: getattr(r, name)
        for name in _lib.field_names(_lib.MetroResult)
        if name not in ("region_hausdorff", "region_samples")
    }


_VIEWS = {"front": 0, "side": 1, "top": 2, "iso": 3}
_UPS = {"auto": 0, "x": 1, "y": 2, "z": 3, "-x": 4, "-y": 5, "-z": 6}


def render(
    mesh: Mesh,
    width: int = 256,
    height: int = 256,
    view: str = "front",
    azimuth: Optional[float] = None,
    elevation: Optional[float] = None,
    up: str = "auto",
    flat: bool = False,
    wireframe: bool = False,
    transparent: bool = False,
    samples: int = 3,
) -> "npt.NDArray[np.uint8]":
    """A picture of ``mesh`` from the software rasteriser: a uint8 array of shape
    (height, width, 4), RGBA (sRGB, straight alpha), rows from the top. ``view`` is
    front, side, top or iso, or give ``azimuth``/``elevation`` in degrees; ``up`` is
    auto, x, y, z, -x, -y or -z.

    >>> img = densify.render(mesh, 64, 48, view="iso")
    >>> img.shape, img.dtype.name
    ((48, 64, 4), 'uint8')
    """
    m = _mesh(mesh, "mesh")
    o = lib.densify_render_options_default()
    o.width = _int(width, "width", 0, _lib.U32_MAX)
    o.height = _int(height, "height", 0, _lib.U32_MAX)
    if azimuth is not None or elevation is not None:
        o.view = 4
        o.azimuth = 0.0 if azimuth is None else _float(azimuth, "azimuth", -math.inf)
        o.elevation = 0.0 if elevation is None else _float(elevation, "elevation", -math.inf)
    else:
        if not isinstance(view, str) or view not in _VIEWS:
            raise ValueError("view must be one of %s, got %r" % (sorted(_VIEWS), view))
        o.view = _VIEWS[view]
    if not isinstance(up, str) or up not in _UPS:
        raise ValueError("up must be one of %s, got %r" % (sorted(_UPS), up))
    o.up = _UPS[up]
    o.shading = 1 if flat else 0
    o.wireframe = 1 if wireframe else 0
    o.transparent = 1 if transparent else 0
    o.samples = _int(samples, "samples", 1, 4)
    size = _lib.c_size()
    _check(lib.densify_render_buffer_size(ctypes.byref(o), ctypes.byref(size)))
    out = np.empty((o.height, o.width, 4), dtype=np.uint8)
    _check(lib.densify_render_rgba(m._handle(), ctypes.byref(o), out.ctypes.data, out.nbytes))
    return out


class LodLevel:
    """One level of :func:`build_lods`: ``mesh`` (a :class:`Mesh` copy) and the
    level's counts and errors as attributes (``faces``, ``target_faces``, ``ring``,
    ``frozen_faces``, ``hausdorff``, ``mean``, ``rms``, ``bbox_diagonal``,
    ``screen_coverage``)."""

    mesh: Mesh
    target_faces: int
    faces: int
    ring: int
    frozen_faces: int
    hausdorff: float
    mean: float
    rms: float
    bbox_diagonal: float
    screen_coverage: float

    def __init__(self, mesh: Mesh, info: Any) -> None:
        self.mesh = mesh
        for name in _lib.field_names(_lib.LodLevel):
            setattr(self, name, getattr(info, name))


def build_lods(
    mesh: Mesh,
    face_counts: Optional[Sequence[int]] = None,
    levels: int = 4,
    rings: Optional[int] = None,
    seed: int = 0,
    nodes: int = 1500,
    gltf_path: Optional[PathLike] = None,
    progress: Optional[Progress] = None,
    detector: str = "learned",
    preserve: str = "weight",
    weight_strength: float = 8.0,
    weight_radius: float = 0.05,
    weight_source: str = "field",
    weight_sharpen: float = 3.0,
) -> List[LodLevel]:
    """Builds the LOD set (finest first): interest points once (``detector``, see
    :func:`detect`; default the learned detector, ``"ng"`` the paper's neural gas with
    ``nodes`` >= 1 and ``seed``), then one simplification pass, Metro per level.
    ``preserve`` says how the surface around the points is kept: ``"weight"``
    (importance-weighted quadrics, ``weight_strength`` in [0, 1e6] extra weight,
    ``weight_source`` ``"field"`` or ``"points"``, ``weight_radius`` > 0 the bump
    radius as a fraction of the diagonal, ``weight_sharpen`` in (0, 16] the power
    the detector's field is raised to), ``"freeze"`` (the paper's method: nested
    frozen n-rings, ``rings`` >= 1 for every level or None for the paper's rule by
    face count) or ``"none"`` (plain quadric simplification).
    ``face_counts`` (decreasing, each >= 2) or ``levels`` (>= 1) predicted counts.
    Optionally writes all levels to ``gltf_path`` (.glb or .gltf, with ``MSFT_lod``).
    Returns a list of LodLevel.

    >>> lods = densify.build_lods(mesh, face_counts=[500, 250])
    >>> [lv.faces <= lv.target_faces for lv in lods], lods[0].mesh.face_count == lods[0].faces
    ([True, True], True)
    """
    m = _mesh(mesh, "mesh")
    if not isinstance(detector, str) or detector not in _lib.DETECTORS:
        raise ValueError("detector must be one of %s, got %r" % (sorted(_lib.DETECTORS), detector))
    if not isinstance(preserve, str) or preserve not in _lib.PRESERVE:
        raise ValueError("preserve must be one of %s, got %r" % (sorted(_lib.PRESERVE), preserve))
    if not isinstance(weight_source, str) or weight_source not in _lib.WEIGHT_SOURCES:
        raise ValueError(
            "weight_source must be one of %s, got %r" % (sorted(_lib.WEIGHT_SOURCES), weight_source)
        )
    o = lib.densify_lod_options_default()
    o.detector = _lib.DETECTORS[detector]
    o.preserve = _lib.PRESERVE[preserve]
    o.weight_strength = _float(weight_strength, "weight_strength", 0.0, 1e6)
    o.weight_radius = _float(weight_radius, "weight_radius", 0.0, lo_open=True)
    o.weight_source = _lib.WEIGHT_SOURCES[weight_source]
    o.weight_sharpen = _float(weight_sharpen, "weight_sharpen", 0.0, 16.0, lo_open=True)
    o.level_count = _int(levels, "levels", 1)
    if rings is not None:
        o.rings = _int(rings, "rings", 1, _lib.U32_MAX)
    o.seed = _int(seed, "seed", 0, _lib.U64_MAX)
    o.nodes = _int(nodes, "nodes", 1)
    path = None
    if gltf_path is not None:
        path = _path(gltf_path, "gltf_path")
        if not path.lower().endswith((b".glb", b".gltf")):
            raise ValueError("gltf_path must end in .glb or .gltf, got %r" % (os.fsdecode(path),))
    counts = None
    if face_counts is not None:
        if isinstance(face_counts, (str, bytes)) or not isinstance(face_counts, (Sequence, np.ndarray)):
            raise TypeError("face_counts must be a sequence of integers, got %s" % type(face_counts).__name__)
        values = [_int(c, "face_counts[%d]" % k, 2) for k, c in enumerate(face_counts)]
        if not values:
            raise ValueError("face_counts is empty; give at least one count, or None")
        counts = (_lib.c_size * len(values))(*values)
        o.face_counts = ctypes.cast(counts, ctypes.POINTER(_lib.c_size))
        o.face_counts_len = len(values)
    _callable(progress, "progress")
    errors: List[BaseException] = []
    if progress is not None:
        o.progress = _progress_callback(progress, errors)
    s = ctypes.c_void_p()
    status = lib.densify_lod_build(m._handle(), ctypes.byref(o), ctypes.byref(s))
    if errors:
        raise errors[0]
    _check(status)
    try:
        out = []
        for i in range(lib.densify_lod_set_level_count(s)):
            info = _lib.LodLevel()
            info.size = ctypes.sizeof(info)
            _check(lib.densify_lod_set_level(s, i, ctypes.byref(info)))
            copy = ctypes.c_void_p()
            _check(lib.densify_mesh_clone(lib.densify_lod_set_level_mesh(s, i), ctypes.byref(copy)))
            out.append(LodLevel(Mesh(copy.value or 0), info))
        if path is not None:
            _check(lib.densify_lod_set_save_gltf(s, path))
        return out
    finally:
        lib.densify_lod_set_free(s)
