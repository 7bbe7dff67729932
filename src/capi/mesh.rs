//! The mesh handle: creation from caller buffers, info, validation and access to the
//! buffers.

use super::densify_status;
use super::ffi::{self, Versioned};
use super::status::{guard, guard_value, Failure, FfiResult};
use crate::mesh::material::Materials;
use crate::mesh::{first_fatal, validate, Finding, Topology};
use crate::Mesh;
use std::ffi::{c_char, CString};
use std::sync::Arc;

/// An indexed triangle mesh owned by the library. Create it with
/// `densify_mesh_new` (or a loader), free it with `densify_mesh_free`.
///
/// A handle may be read by several threads at once (every function taking a
/// `const densify_mesh *` only reads); a function taking a non-const handle needs it
/// to itself. Different handles are independent.
pub struct densify_mesh {
    pub(crate) mesh: Mesh,
    /// The materials of the file it was loaded from (none for a mesh from buffers),
    /// passed on to simplified meshes and LOD sets, and written by
    /// `densify_lod_set_save_gltf`.
    pub(crate) materials: Arc<Materials>,
}

impl densify_mesh {
    pub(crate) fn new(mesh: Mesh) -> densify_mesh {
        densify_mesh::with_materials(mesh, Arc::default())
    }

    pub(crate) fn with_materials(mesh: Mesh, materials: Arc<Materials>) -> densify_mesh {
        densify_mesh { mesh, materials }
    }
}

/// Describes caller-owned vertex and index buffers for `densify_mesh_new`. Start from
/// `densify_mesh_desc_default()` and set the fields you need; the library copies the
/// data, so the buffers may be freed after the call.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct densify_mesh_desc {
    /// `sizeof(densify_mesh_desc)`. Set by `densify_mesh_desc_default()`.
    pub size: usize,
    /// `vertex_count` positions, three floats (x, y, z) each. Required.
    pub positions: *const f32,
    /// Number of vertices, 1 to 2^32 - 1. Required.
    pub vertex_count: usize,
    /// Bytes from one position to the next; 0 (the default) means 12 (packed).
    pub position_stride: usize,
    /// `index_count` vertex indices, three per counter-clockwise triangle. Required.
    pub indices: *const u32,
    /// Number of indices: a positive multiple of 3.
    pub index_count: usize,
    /// Optional per-vertex normals (three floats each), or NULL (the default).
    pub normals: *const f32,
    /// Bytes from one normal to the next; 0 (the default) means 12.
    pub normal_stride: usize,
    /// Optional per-vertex texture coordinates (two floats each), or NULL (the default).
    pub uvs: *const f32,
    /// Bytes from one UV to the next; 0 (the default) means 8.
    pub uv_stride: usize,
    /// Treat vertices with bit-identical positions as one vertex for topology (so
    /// that attribute seams are not holes). Default: true.
    pub weld_by_position: bool,
}

// SAFETY: repr(C), `size: usize` first; the other fields are pointers, integers and a
// bool written by C (0 or 1).
unsafe impl Versioned for densify_mesh_desc {
    fn default_value() -> Self {
        densify_mesh_desc {
            size: std::mem::size_of::<densify_mesh_desc>(),
            positions: std::ptr::null(),
            vertex_count: 0,
            position_stride: 0,
            indices: std::ptr::null(),
            index_count: 0,
            normals: std::ptr::null(),
            normal_stride: 0,
            uvs: std::ptr::null(),
            uv_stride: 0,
            weld_by_position: true,
        }
    }
}

/// A `densify_mesh_desc` with every field at its default and `size` set.
#[no_mangle]
pub extern "C" fn densify_mesh_desc_default() -> densify_mesh_desc {
    densify_mesh_desc::default_value()
}

/// Checks a mesh built from caller data or read from a file: rejects what no
/// algorithm can work on (no faces first, then the other fatal findings), with the
/// finding's message.
pub(crate) fn check_usable(mesh: &Mesh) -> FfiResult {
    match first_fatal(mesh) {
        Some(f) => Err(Failure::mesh(f.to_string())),
        None => Ok(()),
    }
}

/// Creates a mesh by copying caller buffers.
///
/// Fails with `DENSIFY_ERROR_NULL_POINTER` if `desc`, `out` or a required buffer is
/// NULL, `DENSIFY_ERROR_INVALID_ARGUMENT` for a zero vertex count, an index count that
/// is not a multiple of 3 or a stride shorter than one element, and
/// `DENSIFY_ERROR_INVALID_MESH` for no faces (`index_count` 0: "the mesh has no
/// faces", as for an empty file), an index out of range or a NaN/infinite value.
/// `*out` is written only on success.
///
/// # Safety
/// `desc` must be NULL or point to a `densify_mesh_desc` of at least `desc->size`
/// bytes whose buffers are readable for the counts and strides it gives; `out` must
/// be NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn densify_mesh_new(
    desc: *const densify_mesh_desc,
    out: *mut *mut densify_mesh,
) -> densify_status {
    guard("densify_mesh_new", || {
        if desc.is_null() {
            return Err(Failure::null("desc"));
        }
        ffi::check_out(out, "out")?;
        // SAFETY: `desc` is non-NULL and readable per the contract.
        let d = unsafe { ffi::read_versioned(desc, "desc") }?;
        if d.index_count == 0 {
            // The same refusal, and message, as for a file without faces.
            return Err(Failure::mesh(Finding::NoFaces.to_string()));
        }
        if d.vertex_count == 0 {
            return Err(Failure::arg("`vertex_count` is 0"));
        }
        if d.vertex_count > u32::MAX as usize {
            return Err(Failure::arg(format!(
                "`vertex_count` {} exceeds 2^32 - 1",
                d.vertex_count
            )));
        }
        if d.index_count % 3 != 0 {
            return Err(Failure::arg(format!(
                "`index_count` is {}; it must be a multiple of 3",
                d.index_count
            )));
        }
        let n = d.vertex_count;
        // SAFETY: the contract makes each buffer readable for its count and stride.
        let positions =
            unsafe { ffi::read_strided::<3>(d.positions, n, d.position_stride, "positions") }?;
        // SAFETY: as above.
        let indices = unsafe { ffi::read_u32s(d.indices, d.index_count, "indices") }?;
        let normals = if d.normals.is_null() {
            None
        } else {
            // SAFETY: as above.
            Some(unsafe { ffi::read_strided::<3>(d.normals, n, d.normal_stride, "normals") }?)
        };
        let uvs = if d.uvs.is_null() {
            None
        } else {
            // SAFETY: as above.
            Some(unsafe { ffi::read_strided::<2>(d.uvs, n, d.uv_stride, "uvs") }?)
        };
        if let Some(i) = indices.iter().position(|&i| i as usize >= n) {
            return Err(Failure::mesh(format!(
                "indices[{i}] = {} is out of range for {n} vertices",
                indices[i]
            )));
        }
        let faces: Vec<[u32; 3]> = indices
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        let mut mesh = Mesh::from_triangles(positions, faces);
        mesh.normals = normals;
        mesh.uvs = uvs;
        if d.weld_by_position {
            mesh.weld_by_position();
        }
        check_usable(&mesh)?;
        // SAFETY: `out` was checked non-NULL and is writable per the contract.
        unsafe { ffi::write_out(out, ffi::into_handle(densify_mesh::new(mesh))) };
        Ok(())
    })
}

/// Makes an independent copy of a mesh.
///
/// # Safety
/// `mesh` must be NULL or a live mesh handle; `out` must be NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn densify_mesh_clone(
    mesh: *const densify_mesh,
    out: *mut *mut densify_mesh,
) -> densify_status {
    guard("densify_mesh_clone", || {
        // SAFETY: NULL or live per the contract.
        let m = unsafe { ffi::borrow(mesh, "mesh") }?;
        ffi::check_out(out, "out")?;
        let copy = densify_mesh::with_materials(m.mesh.clone(), m.materials.clone());
        // SAFETY: checked non-NULL, writable per the contract.
        unsafe { ffi::write_out(out, ffi::into_handle(copy)) };
        Ok(())
    })
}

/// Frees a mesh. NULL is a no-op. The handle must not be used afterwards.
///
/// # Safety
/// `mesh` must be NULL or a handle from this library not freed before; pointers
/// obtained from it (buffers) become invalid.
#[no_mangle]
pub unsafe extern "C" fn densify_mesh_free(mesh: *mut densify_mesh) {
    guard_value("densify_mesh_free", (), || {
        // SAFETY: NULL or a live handle made by `into_handle`, per the contract.
        unsafe { ffi::free_handle(mesh) }
    })
}

/// Number of (render) vertices; 0 for NULL.
///
/// # Safety
/// `mesh` must be NULL or a live mesh handle.
#[no_mangle]
pub unsafe extern "C" fn densify_mesh_vertex_count(mesh: *const densify_mesh) -> usize {
    guard_value("densify_mesh_vertex_count", 0, || {
        // SAFETY: NULL or live per the contract.
        unsafe { mesh.as_ref() }.map_or(0, |m| m.mesh.vertex_count())
    })
}

/// Number of triangles; 0 for NULL.
///
/// # Safety
/// `mesh` must be NULL or a live mesh handle.
#[no_mangle]
pub unsafe extern "C" fn densify_mesh_face_count(mesh: *const densify_mesh) -> usize {
    guard_value("densify_mesh_face_count", 0, || {
        // SAFETY: NULL or live per the contract.
        unsafe { mesh.as_ref() }.map_or(0, |m| m.mesh.face_count())
    })
}

/// Which vertex buffer `densify_mesh_buffer` returns.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum densify_buffer {
    /// Positions: 3 floats per vertex.
    DENSIFY_BUFFER_POSITIONS = 0,
    /// Normals: 3 floats per vertex (absent if the mesh has none).
    DENSIFY_BUFFER_NORMALS = 1,
    /// Texture coordinates: 2 floats per vertex (absent if the mesh has none).
    DENSIFY_BUFFER_UVS = 2,
}

/// Borrows a packed float buffer of the mesh: `*data` receives a pointer to
/// `*float_count` floats (3 or 2 per vertex), or NULL and 0 if the mesh has no such
/// attribute. The pointer stays valid until the mesh is freed.
///
/// `buffer` is a `densify_buffer` value; any other number gives
/// `DENSIFY_ERROR_INVALID_ARGUMENT`.
///
/// # Safety
/// `mesh` must be NULL or a live mesh handle; `data` and `float_count` NULL or
/// writable.
#[no_mangle]
pub unsafe extern "C" fn densify_mesh_buffer(
    mesh: *const densify_mesh,
    buffer: u32,
    data: *mut *const f32,
    float_count: *mut usize,
) -> densify_status {
    guard("densify_mesh_buffer", || {
        // SAFETY: NULL or live per the contract.
        let m = &unsafe { ffi::borrow(mesh, "mesh") }?.mesh;
        ffi::check_out(data, "data")?;
        ffi::check_out(float_count, "float_count")?;
        let (ptr, len) = match buffer {
            0 => (m.positions.as_ptr() as *const f32, m.positions.len() * 3),
            1 => m.normals.as_ref().map_or((std::ptr::null(), 0), |n| {
                (n.as_ptr() as *const f32, n.len() * 3)
            }),
            2 => m.uvs.as_ref().map_or((std::ptr::null(), 0), |u| {
                (u.as_ptr() as *const f32, u.len() * 2)
            }),
            other => {
                return Err(Failure::arg(format!(
                    "`buffer` {other} is not a densify_buffer"
                )))
            }
        };
        // SAFETY: both checked non-NULL and writable per the contract.
        unsafe {
            ffi::write_out(data, ptr);
            ffi::write_out(float_count, len);
        }
        Ok(())
    })
}

/// Borrows the index buffer: `*indices` receives a pointer to `*index_count` indices,
/// three per triangle, valid until the mesh is freed.
///
/// # Safety
/// `mesh` must be NULL or a live mesh handle; `indices` and `index_count` NULL or
/// writable.
#[no_mangle]
pub unsafe extern "C" fn densify_mesh_indices(
    mesh: *const densify_mesh,
    indices: *mut *const u32,
    index_count: *mut usize,
) -> densify_status {
    guard("densify_mesh_indices", || {
        // SAFETY: NULL or live per the contract.
        let m = &unsafe { ffi::borrow(mesh, "mesh") }?.mesh;
        ffi::check_out(indices, "indices")?;
        ffi::check_out(index_count, "index_count")?;
        // SAFETY: both checked non-NULL and writable per the contract.
        unsafe {
            ffi::write_out(indices, m.faces.as_ptr() as *const u32);
            ffi::write_out(index_count, m.faces.len() * 3);
        }
        Ok(())
    })
}

/// Size, topology and extent of a mesh, filled by `densify_mesh_info`. Set `size` to
/// `sizeof(densify_mesh_info)` before the call.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct densify_mesh_info {
    /// `sizeof(densify_mesh_info)`, set by the caller.
    pub size: usize,
    /// Render vertices (seam copies included).
    pub vertex_count: usize,
    /// Vertices that correspond one to one to the input's vertices.
    pub file_vertex_count: usize,
    /// Triangles.
    pub face_count: usize,
    /// Unique undirected edges (over welded vertices).
    pub edge_count: usize,
    /// Edges with one incident face.
    pub boundary_edge_count: usize,
    /// Closed loops of boundary edges.
    pub boundary_loop_count: usize,
    /// Edges with three or more incident faces.
    pub non_manifold_edge_count: usize,
    /// Vertices whose faces form more than one fan.
    pub non_manifold_vertex_count: usize,
    /// Two-face edges whose faces disagree on orientation.
    pub inconsistent_edge_count: usize,
    /// Face-connected components.
    pub component_count: usize,
    /// V - E + F over referenced welded vertices.
    pub euler_characteristic: i64,
    /// Genus of a single closed manifold surface, -1 otherwise.
    pub genus: i64,
    /// Bounding box corner with the smallest coordinates.
    pub bbox_min: [f32; 3],
    /// Bounding box corner with the largest coordinates.
    pub bbox_max: [f32; 3],
    /// Length of the bounding-box diagonal.
    pub bbox_diagonal: f64,
    /// Total surface area.
    pub area: f64,
    /// Whether the mesh has per-vertex normals.
    pub has_normals: bool,
    /// Whether the mesh has per-vertex texture coordinates.
    pub has_uvs: bool,
    /// Whether every edge has one or two faces, consistently oriented, and every
    /// vertex is a single fan.
    pub is_manifold: bool,
}

// SAFETY: repr(C), `size: usize` first; only read from the caller for `size`.
unsafe impl Versioned for densify_mesh_info {
    fn default_value() -> Self {
        densify_mesh_info {
            size: std::mem::size_of::<densify_mesh_info>(),
            ..Default::default()
        }
    }
}

/// Fills `*info` with counts, topology and extent of the mesh. Only the first
/// `info->size` bytes are written.
///
/// # Safety
/// `mesh` must be NULL or a live mesh handle; `info` NULL or pointing to
/// `info->size` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn densify_mesh_get_info(
    mesh: *const densify_mesh,
    info: *mut densify_mesh_info,
) -> densify_status {
    guard("densify_mesh_get_info", || {
        // SAFETY: NULL or live per the contract.
        let m = &unsafe { ffi::borrow(mesh, "mesh") }?.mesh;
        ffi::check_out(info, "info")?;
        let topo = Topology::build(m)?;
        let (lo, hi) = m.bbox().unwrap_or(([0.0; 3], [0.0; 3]));
        let value = densify_mesh_info {
            size: 0,
            vertex_count: m.vertex_count(),
            file_vertex_count: m.file_vertex_count,
            face_count: m.face_count(),
            edge_count: topo.edges.len(),
            boundary_edge_count: topo.boundary_edges.len(),
            boundary_loop_count: topo.boundary_loops.len(),
            non_manifold_edge_count: topo.non_manifold_edges.len(),
            non_manifold_vertex_count: topo.non_manifold_vertices.len(),
            inconsistent_edge_count: topo.inconsistent_edges.len(),
            component_count: topo.component_count,
            euler_characteristic: topo.euler_characteristic(),
            genus: topo.genus().unwrap_or(-1),
            bbox_min: lo,
            bbox_max: hi,
            bbox_diagonal: m.bbox_diagonal(),
            area: m.area(),
            has_normals: m.normals.is_some(),
            has_uvs: m.uvs.is_some(),
            is_manifold: topo.is_manifold(),
        };
        // SAFETY: `info` checked non-NULL; writable for `info->size` bytes.
        unsafe { ffi::write_versioned(info, &value, "info") }
    })
}

/// The findings of `densify_mesh_validate`, owned by the library.
pub struct densify_report {
    findings: Vec<Finding>,
    messages: Vec<CString>,
}

/// Kind of a validation finding.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum densify_finding_kind {
    /// A position has a NaN or infinite coordinate (`element` = vertex).
    DENSIFY_FINDING_NON_FINITE_POSITION = 0,
    /// A normal or UV has a NaN or infinite component (`element` = vertex).
    DENSIFY_FINDING_NON_FINITE_ATTRIBUTE = 1,
    /// An attribute array has the wrong length.
    DENSIFY_FINDING_ATTRIBUTE_LENGTH = 2,
    /// A face index is out of range (`element` = face, `other` = index).
    DENSIFY_FINDING_INDEX_OUT_OF_RANGE = 3,
    /// A face repeats a vertex (`element` = face).
    DENSIFY_FINDING_REPEATED_INDEX = 4,
    /// A face has zero area (`element` = face).
    DENSIFY_FINDING_ZERO_AREA = 5,
    /// A face duplicates an earlier one (`element` = face, `other` = earlier face).
    DENSIFY_FINDING_DUPLICATE_FACE = 6,
    /// A vertex is used by no face (`element` = vertex).
    DENSIFY_FINDING_UNREFERENCED_VERTEX = 7,
    /// A weld id is out of range (`element` = vertex).
    DENSIFY_FINDING_WELD_OUT_OF_RANGE = 8,
    /// The mesh has no faces (never in a report: such a mesh cannot be created).
    DENSIFY_FINDING_NO_FACES = 9,
}

/// One validation finding, filled by `densify_report_get`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct densify_finding {
    /// What the problem is.
    pub kind: densify_finding_kind,
    /// The vertex or face concerned (see the kind), or 0.
    pub element: u32,
    /// A second index (see the kind), or 0.
    pub other: u32,
    /// Whether algorithms refuse a mesh with this problem.
    pub fatal: bool,
}

fn finding_to_c(f: &Finding) -> densify_finding {
    use densify_finding_kind::*;
    let (kind, element, other) = match *f {
        Finding::NonFinitePosition { vertex } => (DENSIFY_FINDING_NON_FINITE_POSITION, vertex, 0),
        Finding::NonFiniteAttribute { vertex, .. } => {
            (DENSIFY_FINDING_NON_FINITE_ATTRIBUTE, vertex, 0)
        }
        Finding::AttributeLength { .. } => (DENSIFY_FINDING_ATTRIBUTE_LENGTH, 0, 0),
        Finding::IndexOutOfRange { face, index } => {
            (DENSIFY_FINDING_INDEX_OUT_OF_RANGE, face, index)
        }
        Finding::RepeatedIndex { face } => (DENSIFY_FINDING_REPEATED_INDEX, face, 0),
        Finding::ZeroArea { face } => (DENSIFY_FINDING_ZERO_AREA, face, 0),
        Finding::DuplicateFace { face, first } => (DENSIFY_FINDING_DUPLICATE_FACE, face, first),
        Finding::UnreferencedVertex { vertex } => (DENSIFY_FINDING_UNREFERENCED_VERTEX, vertex, 0),
        Finding::WeldOutOfRange { vertex } => (DENSIFY_FINDING_WELD_OUT_OF_RANGE, vertex, 0),
        Finding::NoFaces => (DENSIFY_FINDING_NO_FACES, 0, 0),
    };
    densify_finding {
        kind,
        element,
        other,
        fatal: f.is_fatal(),
    }
}

/// Checks the mesh for zero-area, duplicate and repeated-index faces and unreferenced
/// vertices (meshes with fatal problems cannot be created). `*out` receives a report
/// to free with `densify_report_free`.
///
/// # Safety
/// `mesh` must be NULL or a live mesh handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn densify_mesh_validate(
    mesh: *const densify_mesh,
    out: *mut *mut densify_report,
) -> densify_status {
    guard("densify_mesh_validate", || {
        // SAFETY: NULL or live per the contract.
        let m = &unsafe { ffi::borrow(mesh, "mesh") }?.mesh;
        ffi::check_out(out, "out")?;
        let findings = validate(m).findings;
        let messages = findings
            .iter()
            .map(|f| CString::new(f.to_string()).unwrap_or_default())
            .collect();
        // SAFETY: checked non-NULL, writable per the contract.
        unsafe { ffi::write_out(out, ffi::into_handle(densify_report { findings, messages })) };
        Ok(())
    })
}

/// Number of findings in a report; 0 for NULL.
///
/// # Safety
/// `report` must be NULL or a live report handle.
#[no_mangle]
pub unsafe extern "C" fn densify_report_count(report: *const densify_report) -> usize {
    guard_value("densify_report_count", 0, || {
        // SAFETY: NULL or live per the contract.
        unsafe { report.as_ref() }.map_or(0, |r| r.findings.len())
    })
}

/// Copies finding `index` into `*out`. `DENSIFY_ERROR_INVALID_ARGUMENT` if `index`
/// is not below `densify_report_count`.
///
/// # Safety
/// `report` must be NULL or a live report handle; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn densify_report_get(
    report: *const densify_report,
    index: usize,
    out: *mut densify_finding,
) -> densify_status {
    guard("densify_report_get", || {
        // SAFETY: NULL or live per the contract.
        let r = unsafe { ffi::borrow(report, "report") }?;
        ffi::check_out(out, "out")?;
        let f = r.findings.get(index).ok_or_else(|| {
            Failure::arg(format!(
                "index {index} is past the report's {} findings",
                r.findings.len()
            ))
        })?;
        // SAFETY: checked non-NULL, writable per the contract.
        unsafe { ffi::write_out(out, finding_to_c(f)) };
        Ok(())
    })
}

/// A description of finding `index`, owned by the report, or NULL if `report` is
/// NULL or `index` is out of range.
///
/// # Safety
/// `report` must be NULL or a live report handle.
#[no_mangle]
pub unsafe extern "C" fn densify_report_message(
    report: *const densify_report,
    index: usize,
) -> *const c_char {
    guard_value("densify_report_message", std::ptr::null(), || {
        // SAFETY: NULL or live per the contract.
        unsafe { report.as_ref() }
            .and_then(|r| r.messages.get(index))
            .map_or(std::ptr::null(), |s| s.as_ptr())
    })
}

/// Frees a report. NULL is a no-op.
///
/// # Safety
/// `report` must be NULL or a report handle not freed before.
#[no_mangle]
pub unsafe extern "C" fn densify_report_free(report: *mut densify_report) {
    guard_value("densify_report_free", (), || {
        // SAFETY: NULL or a live handle made by `into_handle`.
        unsafe { ffi::free_handle(report) }
    })
}

/// Reads a mesh file: OBJ, glTF/GLB, PLY, OFF or STL, chosen by content and
/// extension. Vertex `i` below the file's vertex count is the file's `i`-th vertex;
/// seam copies follow. The file's materials (an OBJ's MTL libraries with their
/// textures, a glTF's own) are kept with the mesh and written by
/// `densify_lod_set_save_gltf`. `*out` is written only on success.
///
/// Fails with `DENSIFY_ERROR_IO` (cannot read), `DENSIFY_ERROR_PARSE` (malformed,
/// also a malformed material library; the message names the line) or
/// `DENSIFY_ERROR_INVALID_MESH` (no faces, indices out of range, NaN).
///
/// # Safety
/// `path` must be NULL or a NUL-terminated string; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn densify_mesh_load(
    path: *const c_char,
    out: *mut *mut densify_mesh,
) -> densify_status {
    guard("densify_mesh_load", || {
        // SAFETY: NULL or NUL-terminated per the contract.
        let p = unsafe { ffi::path(path, "path") }?;
        ffi::check_out(out, "out")?;
        let mesh = crate::mesh::io::read(&p)?;
        check_usable(&mesh)
            .map_err(|f| Failure::new(f.status, format!("{}: {}", p.display(), f.message)))?;
        let bytes = std::fs::read(&p).map_err(|source| crate::Error::Io {
            path: p.clone(),
            source,
        })?;
        let materials = Arc::new(crate::mesh::io::read_materials(&p, &bytes)?);
        let handle = densify_mesh::with_materials(mesh, materials);
        // SAFETY: checked non-NULL, writable per the contract.
        unsafe { ffi::write_out(out, ffi::into_handle(handle)) };
        Ok(())
    })
}

/// Writes a mesh in the format its extension names (.obj, .gltf, .glb, .ply, .off),
/// atomically: an existing file is replaced only by a complete new one.
///
/// # Safety
/// `mesh` must be NULL or live; `path` NULL or a NUL-terminated string.
#[no_mangle]
pub unsafe extern "C" fn densify_mesh_save(
    mesh: *const densify_mesh,
    path: *const c_char,
) -> densify_status {
    guard("densify_mesh_save", || {
        // SAFETY: NULL or live per the contract.
        let m = &unsafe { ffi::borrow(mesh, "mesh") }?.mesh;
        // SAFETY: NULL or NUL-terminated per the contract.
        let p = unsafe { ffi::path(path, "path") }?;
        crate::mesh::io::write(&p, m)?;
        Ok(())
    })
}
