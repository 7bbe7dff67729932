"""Python bindings of densify over its C ABI (ctypes; no compiled extension).

    import numpy as np, densify
    mesh = densify.Mesh.from_arrays(positions, faces)   # (N,3) floats, (M,3) ints
    mesh.info()["genus"], mesh.positions, mesh.faces     # numpy arrays out

The shared library is found through $DENSIFY_LIBRARY, the repository's
target/{release,debug}, or the system (see ``_lib.load``). Failing calls raise
:class:`DensifyError` with the library's status and message.
"""

import ctypes

import numpy as np

from . import _lib
from ._lib import lib

__all__ = ["DensifyError", "Mesh", "version"]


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
