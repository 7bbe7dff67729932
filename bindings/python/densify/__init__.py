"""Python bindings of densify over its C ABI (ctypes; no compiled extension).

    import numpy as np, densify
    mesh = densify.Mesh.from_arrays(positions, faces)   # (N,3) floats, (M,3) ints
    mesh.info()["genus"], mesh.positions, mesh.faces     # numpy arrays out

The shared library is found through $DENSIFY_LIBRARY, the repository's
target/{release,debug}, or the system (see ``_lib.load``). Failing calls raise
:class:`DensifyError` with the library's status and message.
"""

import ctypes
import os

import numpy as np

from . import _lib
from ._lib import lib

__all__ = ["DensifyError", "LodLevel", "Mesh", "Simplified", "build_lods", "detect", "frozen_faces", "metro", "render", "simplify", "version"]


class DensifyError(Exception):
    """A failed densify call. ``status`` is the densify_status name."""

    def __init__(self, status, message):
        super().__init__("%s: %s" % (status, message))
        self.status = status
        self.message = message


def _check(status):
    if status != 0:
        name = lib.densify_status_name(status).decode()
        raise DensifyError(name, lib.densify_last_error_message().decode(errors="replace"))


def version():
    """The library's version string, "MAJOR.MINOR.PATCH"."""
    return lib.densify_version().decode()


def _float_array(a, width, name):
    arr = np.ascontiguousarray(a, dtype=np.float32)
    if arr.ndim != 2 or arr.shape[1] != width:
        raise ValueError("%s must have shape (n, %d), got %s" % (name, width, arr.shape))
    return arr


class Mesh:
    """An indexed triangle mesh owned by the library (a ``densify_mesh *``)."""

    def __init__(self, handle):
        if not handle:
            raise ValueError("Mesh needs a non-NULL handle; use Mesh.from_arrays")
        self._h = ctypes.c_void_p(handle)

    @classmethod
    def from_arrays(cls, positions, faces, normals=None, uvs=None, weld_by_position=True):
        """Copies numpy-convertible arrays: positions (N,3), faces (M,3) of vertex
        indices, optional normals (N,3) and uvs (N,2)."""
        pos = _float_array(positions, 3, "positions")
        f = np.asarray(faces)
        if f.ndim != 2 or f.shape[1] != 3:
            raise ValueError("faces must have shape (m, 3), got %s" % (f.shape,))
        if f.size and (f.min() < 0 or f.max() > 0xFFFFFFFF):
            raise DensifyError("DENSIFY_ERROR_INVALID_MESH", "a face index is negative or above 2^32 - 1")
        idx = np.ascontiguousarray(f, dtype=np.uint32)
        d = lib.densify_mesh_desc_default()
        d.positions = pos.ctypes.data_as(_lib.c_float_p)
        d.vertex_count = pos.shape[0]
        d.indices = idx.ctypes.data_as(_lib.c_u32_p)
        d.index_count = idx.size
        keep = [pos, idx]
        if normals is not None:
            n = _float_array(normals, 3, "normals")
            keep.append(n)
            d.normals = n.ctypes.data_as(_lib.c_float_p)
            if n.shape[0] != pos.shape[0]:
                raise ValueError("normals has %d rows for %d vertices" % (n.shape[0], pos.shape[0]))
        if uvs is not None:
            u = _float_array(uvs, 2, "uvs")
            keep.append(u)
            d.uvs = u.ctypes.data_as(_lib.c_float_p)
            if u.shape[0] != pos.shape[0]:
                raise ValueError("uvs has %d rows for %d vertices" % (u.shape[0], pos.shape[0]))
        d.weld_by_position = bool(weld_by_position)
        out = ctypes.c_void_p()
        _check(lib.densify_mesh_new(ctypes.byref(d), ctypes.byref(out)))
        return cls(out.value)

    @classmethod
    def load(cls, path):
        """Reads a mesh file (OBJ, glTF/GLB, PLY, OFF, STL)."""
        out = ctypes.c_void_p()
        _check(lib.densify_mesh_load(os.fsencode(path), ctypes.byref(out)))
        return cls(out.value)

    def save(self, path):
        """Writes the mesh in the format its extension names, atomically."""
        _check(lib.densify_mesh_save(self._handle(), os.fsencode(path)))

    def close(self):
        """Frees the mesh now (also done when the object is collected)."""
        if getattr(self, "_h", None) is not None and self._h.value:
            lib.densify_mesh_free(self._h)
        self._h = ctypes.c_void_p()

    def __del__(self):
        self.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _handle(self):
        if not self._h.value:
            raise DensifyError("DENSIFY_ERROR_NULL_POINTER", "the mesh was closed")
        return self._h

    def clone(self):
        """An independent copy."""
        out = ctypes.c_void_p()
        _check(lib.densify_mesh_clone(self._handle(), ctypes.byref(out)))
        return Mesh(out.value)

    @property
    def vertex_count(self):
        return lib.densify_mesh_vertex_count(self._handle())

    @property
    def face_count(self):
        return lib.densify_mesh_face_count(self._handle())

    def _buffer(self, which, width):
        data = _lib.c_float_p()
        n = _lib.c_size()
        _check(lib.densify_mesh_buffer(self._handle(), which, ctypes.byref(data), ctypes.byref(n)))
        if not data:
            return None
        return np.ctypeslib.as_array(data, shape=(n.value,)).reshape(-1, width).copy()

    @property
    def positions(self):
        """(N,3) float32 copy of the positions."""
        return self._buffer(_lib.BUFFER_POSITIONS, 3)

    @property
    def normals(self):
        """(N,3) float32 copy of the normals, or None."""
        return self._buffer(_lib.BUFFER_NORMALS, 3)

    @property
    def uvs(self):
        """(N,2) float32 copy of the texture coordinates, or None."""
        return self._buffer(_lib.BUFFER_UVS, 2)

    @property
    def faces(self):
        """(M,3) uint32 copy of the triangles."""
        data = _lib.c_u32_p()
        n = _lib.c_size()
        _check(lib.densify_mesh_indices(self._handle(), ctypes.byref(data), ctypes.byref(n)))
        return np.ctypeslib.as_array(data, shape=(n.value,)).reshape(-1, 3).copy()

    def info(self):
        """Counts, topology and extent as a dict (genus is None when undefined)."""
        i = _lib.MeshInfo()
        i.size = ctypes.sizeof(i)
        _check(lib.densify_mesh_get_info(self._handle(), ctypes.byref(i)))
        out = {name: getattr(i, name) for name, _ in _lib.MeshInfo._fields_ if name != "size"}
        out["bbox_min"] = list(i.bbox_min)
        out["bbox_max"] = list(i.bbox_max)
        out["genus"] = None if i.genus < 0 else i.genus
        return out

    def validate(self):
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


def _u32_view(ptr, n):
    if n == 0:
        return np.zeros(0, dtype=np.uint32)
    return np.ctypeslib.as_array(ptr, shape=(n,)).copy()


def detect(mesh, detector="ng", seed=0, nodes=None, epochs=None, random_count=None, with_field=False):
    """Interest vertices (ascending uint32 array of file-vertex indices) found by the
    neural gas (``"ng"``), the random baseline (``"random"``) or a comparison detector
    with its default options: ``"ms"`` mesh saliency, ``"sp"`` salient points, ``"3dh"``
    Harris 3D, ``"3ds"`` 3D-SIFT, ``"sdc"`` scale-dependent corners, ``"hks"`` heat
    kernel signature. With ``with_field``, returns ``(vertices, field)``, the field a
    float32 array with one importance in [0, 1] per mesh vertex (empty for ng and
    random)."""
    if detector not in _lib.DETECTORS:
        raise ValueError("detector must be one of %s" % sorted(_lib.DETECTORS))
    o = lib.densify_detect_options_default()
    o.detector = _lib.DETECTORS[detector]
    o.seed = seed
    if nodes is not None:
        o.nodes = nodes
    if epochs is not None:
        o.epochs = epochs
    if random_count is not None:
        o.random_count = random_count
    d = ctypes.c_void_p()
    _check(lib.densify_detect(mesh._handle(), ctypes.byref(o), ctypes.byref(d)))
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
    def __init__(self, mesh, vertices=None, rings=1, faces=None):
        self._h = ctypes.c_void_p()
        if faces is not None:
            arr = np.ascontiguousarray(faces, dtype=np.uint32)
            _check(
                lib.densify_frozen_from_faces(
                    mesh._handle(), arr.ctypes.data_as(_lib.c_u32_p), arr.size, ctypes.byref(self._h)
                )
            )
        else:
            arr = np.ascontiguousarray(vertices if vertices is not None else [], dtype=np.uint32)
            _check(
                lib.densify_frozen_from_vertices(
                    mesh._handle(), arr.ctypes.data_as(_lib.c_u32_p), arr.size, rings, ctypes.byref(self._h)
                )
            )

    def faces(self):
        ptr = _lib.c_u32_p()
        n = _lib.c_size()
        _check(lib.densify_frozen_faces(self._h, ctypes.byref(ptr), ctypes.byref(n)))
        return _u32_view(ptr, n.value)

    def __del__(self):
        if getattr(self, "_h", None) is not None and self._h.value:
            lib.densify_frozen_free(self._h)
            self._h = ctypes.c_void_p()


def frozen_faces(mesh, vertices, rings=1):
    """The paper's n-ring face set around seed vertices, as ascending face indices."""
    return _Frozen(mesh, vertices=vertices, rings=rings).faces()


class Simplified:
    """The result of :func:`simplify`: ``mesh`` (a :class:`Mesh` copy), ``stats``
    (dict), ``reason`` (str or None), ``vertex_origin``, ``face_origin`` and
    ``frozen_faces`` (uint32 arrays)."""

    def __init__(self, handle):
        try:
            out = ctypes.c_void_p()
            _check(lib.densify_mesh_clone(lib.densify_simplified_mesh(handle), ctypes.byref(out)))
            self.mesh = Mesh(out.value)
            st = _lib.SimplifyStats()
            st.size = ctypes.sizeof(st)
            _check(lib.densify_simplified_stats(handle, ctypes.byref(st)))
            self.stats = {name: getattr(st, name) for name, _ in _lib.SimplifyStats._fields_ if name != "size"}
            r = lib.densify_simplified_reason(handle)
            self.reason = r.decode() if r else None

            def table(which):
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


def simplify(mesh, target_faces=None, ratio=0.1, frozen_vertices=None, rings=1, frozen_faces=None,
             strict_freeze=False, max_error=0.0, progress=None, max_metro_error=None,
             error_stat="mean", metro_samples=0):
    """Quadric edge collapse to ``target_faces`` (or ``ratio`` of the faces), keeping
    the n-ring faces around ``frozen_vertices`` (or the given ``frozen_faces``)
    bit-identical. ``progress(fraction) -> bool`` may cancel by returning False
    (raises DensifyError with status DENSIFY_ERROR_CANCELLED).

    With ``max_metro_error`` (a fraction of the bounding-box diagonal) the result is the
    coarsest one found whose Metro ``error_stat`` ("mean", "rms" or "max") stays within
    it; a given ``target_faces`` is then a floor (none when omitted), and
    ``stats["metro_error"]`` holds the measured value."""
    o = lib.densify_simplify_options_default()
    if target_faces is not None:
        o.target_faces = target_faces
    o.target_ratio = ratio
    o.strict_freeze = strict_freeze
    o.max_error = max_error
    if max_metro_error is not None:
        if error_stat not in _ERROR_STATS:
            raise ValueError(f"error_stat must be one of {sorted(_ERROR_STATS)}, got {error_stat!r}")
        o.max_metro_error = max_metro_error
        o.metro_error_stat = _ERROR_STATS[error_stat]
        o.metro_samples = metro_samples
        if target_faces is None:
            o.target_faces = 1
    errors = []
    if progress is not None:

        def cb(_user, fraction):
            try:
                return bool(progress(fraction))
            except BaseException as e:  # never let an exception unwind through C
                errors.append(e)
                return False

        o.progress = _lib.PROGRESS_FN(cb)
    fz = None
    if frozen_vertices is not None or frozen_faces is not None:
        fz = _Frozen(mesh, vertices=frozen_vertices, rings=rings, faces=frozen_faces)
    out = ctypes.c_void_p()
    status = lib.densify_simplify(mesh._handle(), fz._h if fz else None, ctypes.byref(o), ctypes.byref(out))
    if errors:
        raise errors[0]
    _check(status)
    return Simplified(out.value)


def metro(reference, approximation, samples=0):
    """Metro error of ``approximation`` against ``reference`` as a dict (mesh units;
    ``bbox_diagonal`` is the reference's)."""
    o = lib.densify_metro_options_default()
    o.samples = samples
    r = _lib.MetroResult()
    r.size = ctypes.sizeof(r)
    _check(lib.densify_metro(reference._handle(), approximation._handle(), ctypes.byref(o), ctypes.byref(r)))
    return {name: getattr(r, name) for name, _ in _lib.MetroResult._fields_ if name not in ("size", "region_hausdorff", "region_samples")}


_VIEWS = {"front": 0, "side": 1, "top": 2, "iso": 3}
_UPS = {"auto": 0, "x": 1, "y": 2, "z": 3, "-x": 4, "-y": 5, "-z": 6}


def render(mesh, width=256, height=256, view="front", azimuth=None, elevation=None, up="auto",
           flat=False, wireframe=False, transparent=False, samples=3):
    """A picture of ``mesh`` from the software rasteriser: a uint8 array of shape
    (height, width, 4), RGBA (sRGB, straight alpha), rows from the top. ``view`` is
    front, side, top or iso, or give ``azimuth``/``elevation`` in degrees; ``up`` is
    auto, x, y, z, -x, -y or -z."""
    o = lib.densify_render_options_default()
    o.width = width
    o.height = height
    if azimuth is not None or elevation is not None:
        o.view = 4
        o.azimuth = azimuth or 0.0
        o.elevation = elevation or 0.0
    else:
        if view not in _VIEWS:
            raise ValueError(f"view must be one of {sorted(_VIEWS)}, got {view!r}")
        o.view = _VIEWS[view]
    if up not in _UPS:
        raise ValueError(f"up must be one of {sorted(_UPS)}, got {up!r}")
    o.up = _UPS[up]
    o.shading = 1 if flat else 0
    o.wireframe = 1 if wireframe else 0
    o.transparent = 1 if transparent else 0
    o.samples = samples
    size = _lib.c_size()
    _check(lib.densify_render_buffer_size(ctypes.byref(o), ctypes.byref(size)))
    out = np.empty((height, width, 4), dtype=np.uint8)
    _check(lib.densify_render_rgba(mesh._handle(), ctypes.byref(o), out.ctypes.data, out.nbytes))
    return out


class LodLevel:
    """One level of :func:`build_lods`: ``mesh`` (a :class:`Mesh` copy) and the
    level's counts and errors as attributes (``faces``, ``target_faces``, ``ring``,
    ``frozen_faces``, ``hausdorff``, ``mean``, ``rms``, ``bbox_diagonal``,
    ``screen_coverage``)."""

    def __init__(self, mesh, info):
        self.mesh = mesh
        for name, _ in _lib.LodLevel._fields_:
            if name != "size":
                setattr(self, name, getattr(info, name))


def build_lods(
    mesh, face_counts=None, levels=4, rings=0, seed=0, nodes=1500, gltf_path=None, progress=None, detector="ng"
):
    """Builds the LOD set (finest first): neural gas interest points, nested frozen
    rings, one simplification pass, Metro per level. ``face_counts`` (decreasing)
    or ``levels`` predicted counts; ``rings`` 0 = the paper's rule. Optionally writes
    all levels to ``gltf_path`` (.glb/.gltf, MSFT_lod). ``detector`` names the
    interest-point detector (see ``detect``). Returns a list of LodLevel."""
    if detector not in _lib.DETECTORS:
        raise ValueError("detector must be one of %s" % sorted(_lib.DETECTORS))
    o = lib.densify_lod_options_default()
    o.detector = _lib.DETECTORS[detector]
    o.level_count = levels
    o.rings = rings
    o.seed = seed
    o.nodes = nodes
    counts = None
    if face_counts is not None:
        counts = (_lib.c_size * len(face_counts))(*face_counts)
        o.face_counts = ctypes.cast(counts, ctypes.POINTER(_lib.c_size))
        o.face_counts_len = len(face_counts)
    errors = []
    if progress is not None:

        def cb(_user, fraction):
            try:
                return bool(progress(fraction))
            except BaseException as e:  # never let an exception unwind through C
                errors.append(e)
                return False

        o.progress = _lib.PROGRESS_FN(cb)
    s = ctypes.c_void_p()
    status = lib.densify_lod_build(mesh._handle(), ctypes.byref(o), ctypes.byref(s))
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
            out.append(LodLevel(Mesh(copy.value), info))
        if gltf_path is not None:
            _check(lib.densify_lod_set_save_gltf(s, os.fsencode(gltf_path)))
        return out
    finally:
        lib.densify_lod_set_free(s)
