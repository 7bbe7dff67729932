//! Interest-point detection and frozen face sets.

use super::densify_status;
use super::ffi::{self, Versioned};
use super::mesh::densify_mesh;
use super::status::{guard, guard_value, Failure};
use crate::detect::{
    graph::{InterestRule, Tessellation},
    Detection, Detector, DetectorSpec, NgDetector, NgOptions, RandomDetector,
};
use crate::mesh::{frozen_faces, Topology};
use crate::Mesh;

/// Detector choice of `densify_detect_options.detector`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum densify_detector {
    /// Neural gas (the paper's detector; the default).
    DENSIFY_DETECTOR_NEURAL_GAS = 0,
    /// A seeded uniform choice of `random_count` vertices (the benchmark baseline).
    DENSIFY_DETECTOR_RANDOM = 1,
    /// Mesh saliency (Lee et al. 2005), default options; fills the detection's field.
    DENSIFY_DETECTOR_MESH_SALIENCY = 2,
    /// Salient points (Castellani et al. 2008), default options.
    DENSIFY_DETECTOR_SALIENT_POINTS = 3,
    /// Harris 3D (Sipiran & Bustos 2011), default options.
    DENSIFY_DETECTOR_HARRIS_3D = 4,
    /// 3D-SIFT (Godil & Wagan 2011, reconstructed), default options.
    DENSIFY_DETECTOR_SIFT_3D = 5,
    /// Scale-dependent corners (Novatnack & Nishino 2007, reconstructed), default
    /// options.
    DENSIFY_DETECTOR_SCALE_DEPENDENT_CORNERS = 6,
    /// Heat kernel signature maxima (Sun et al. 2009), default options.
    DENSIFY_DETECTOR_HEAT_KERNEL_SIGNATURE = 7,
    /// The learned detector with its embedded scorer (trained on the interest-point
    /// benchmark's human marks), default options; fills the detection's field. The
    /// default detector of `densify_lod_build`.
    DENSIFY_DETECTOR_LEARNED = 8,
}

/// The comparison detector of a `densify_detector` value 2..=8 (default options).
pub(crate) fn comparison_detector(value: u32) -> Option<DetectorSpec> {
    let name = match value {
        2 => "ms",
        3 => "sp",
        4 => "3dh",
        5 => "3ds",
        6 => "sdc",
        7 => "hks",
        8 => "learned",
        _ => return None,
    };
    DetectorSpec::from_name(name, 0, 0, None).ok()
}

/// Graph built on the trained neural gas nodes (`densify_detect_options.tessellation`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum densify_tessellation {
    /// Competitive Hebbian graph from dense surface samples (default).
    DENSIFY_TESSELLATION_CHL = 0,
    /// 2D Delaunay of the nodes on their best-fit plane (height fields).
    DENSIFY_TESSELLATION_DELAUNAY_2D = 1,
}

/// Interest-node rule (`densify_detect_options.rule`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum densify_interest_rule {
    /// A node with at least one short edge (the paper's literal rule; marks most nodes).
    DENSIFY_RULE_R1 = 0,
    /// A node all of whose edges are short (the default, measured on the benchmark).
    DENSIFY_RULE_R2 = 1,
}

/// Options of `densify_detect`. Start from `densify_detect_options_default()`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct densify_detect_options {
    /// `sizeof(densify_detect_options)`.
    pub size: usize,
    /// A `densify_detector` value. Default: `DENSIFY_DETECTOR_NEURAL_GAS`.
    pub detector: u32,
    /// A `densify_tessellation` value (neural gas). Default: CHL.
    pub tessellation: u32,
    /// A `densify_interest_rule` value (neural gas). Default: R2, as the library and
    /// the command line.
    pub rule: u32,
    /// Seed of every random choice. Default: 0. Equal seeds give equal results.
    pub seed: u64,
    /// Neural gas nodes ND (lowered automatically for small meshes). Default: 1500.
    pub nodes: usize,
    /// Sparse cloud size NS; 0 (the default) means 3 * ND, capped at the vertex count.
    pub sparse_points: usize,
    /// Training length in epochs (t_max = epochs * NS). Default: 5.
    pub epochs: f64,
    /// Vertices the random detector picks. Default: 100.
    pub random_count: usize,
}

// SAFETY: repr(C), `size: usize` first; the rest are integers and a double (every
// bit pattern valid).
unsafe impl Versioned for densify_detect_options {
    fn default_value() -> Self {
        let ng = NgOptions::default();
        densify_detect_options {
            size: std::mem::size_of::<densify_detect_options>(),
            detector: densify_detector::DENSIFY_DETECTOR_NEURAL_GAS as u32,
            tessellation: densify_tessellation::DENSIFY_TESSELLATION_CHL as u32,
            rule: match ng.rule {
                InterestRule::R1 => densify_interest_rule::DENSIFY_RULE_R1,
                InterestRule::R2 => densify_interest_rule::DENSIFY_RULE_R2,
            } as u32,
            seed: ng.seed,
            nodes: ng.nodes,
            sparse_points: 0,
            epochs: ng.epochs,
            random_count: 100,
        }
    }
}

/// A `densify_detect_options` with every field at its default and `size` set.
#[no_mangle]
pub extern "C" fn densify_detect_options_default() -> densify_detect_options {
    densify_detect_options::default_value()
}

/// The interest points found by `densify_detect`.
pub struct densify_detection {
    pub(crate) detection: Detection,
}

fn detector(o: &densify_detect_options) -> super::status::FfiResult<Box<dyn Detector>> {
    match o.detector {
        0 => {
            let tessellation = match o.tessellation {
                0 => Tessellation::Chl,
                1 => Tessellation::Delaunay2d,
                t => {
                    return Err(Failure::arg(format!(
                        "`tessellation` {t} is not a densify_tessellation"
                    )))
                }
            };
            let rule = match o.rule {
                0 => InterestRule::R1,
                1 => InterestRule::R2,
                r => {
                    return Err(Failure::arg(format!(
                        "`rule` {r} is not a densify_interest_rule"
                    )))
                }
            };
            if o.nodes == 0 {
                return Err(Failure::arg("`nodes` is 0"));
            }
            if !(o.epochs.is_finite() && o.epochs > 0.0) {
                return Err(Failure::arg(format!(
                    "`epochs` is {}; it must be positive",
                    o.epochs
                )));
            }
            Ok(Box::new(NgDetector::new(NgOptions {
                nodes: o.nodes,
                sparse_points: (o.sparse_points > 0).then_some(o.sparse_points),
                epochs: o.epochs,
                seed: o.seed,
                tessellation,
                rule,
                ..NgOptions::default()
            })))
        }
        1 => {
            if o.random_count == 0 {
                return Err(Failure::arg("`random_count` is 0"));
            }
            Ok(Box::new(RandomDetector {
                count: o.random_count,
                seed: o.seed,
            }))
        }
        d => match comparison_detector(d) {
            Some(spec) => Ok(spec.build()),
            None => Err(Failure::arg(format!(
                "`detector` {d} is not a densify_detector"
            ))),
        },
    }
}

/// Finds interest points on `mesh`. `options` may be NULL for the defaults. `*out`
/// receives a detection to free with `densify_detection_free`.
///
/// # Safety
/// `mesh` must be NULL or a live mesh; `options` NULL or pointing to at least
/// `options->size` readable bytes; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn densify_detect(
    mesh: *const densify_mesh,
    options: *const densify_detect_options,
    out: *mut *mut densify_detection,
) -> densify_status {
    guard("densify_detect", || {
        // SAFETY: NULL or live per the contract.
        let m = &unsafe { ffi::borrow(mesh, "mesh") }?.mesh;
        ffi::check_out(out, "out")?;
        // SAFETY: NULL or readable for `size` bytes per the contract.
        let o = unsafe { ffi::read_versioned(options, "options") }?;
        let detection = detector(&o)?.detect(m)?;
        // SAFETY: checked non-NULL, writable per the contract.
        unsafe { ffi::write_out(out, ffi::into_handle(densify_detection { detection })) };
        Ok(())
    })
}

/// Borrows the interest vertices: `*count` indices into the mesh's vertices (file
/// order, never a seam copy), ascending, valid until the detection is freed.
///
/// # Safety
/// `detection` must be NULL or live; `vertices` and `count` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn densify_detection_vertices(
    detection: *const densify_detection,
    vertices: *mut *const u32,
    count: *mut usize,
) -> densify_status {
    guard("densify_detection_vertices", || {
        // SAFETY: NULL or live per the contract.
        let d = &unsafe { ffi::borrow(detection, "detection") }?.detection;
        ffi::check_out(vertices, "vertices")?;
        ffi::check_out(count, "count")?;
        // SAFETY: both checked non-NULL, writable per the contract.
        unsafe {
            ffi::write_out(vertices, d.vertices.as_ptr());
            ffi::write_out(count, d.vertices.len());
        }
        Ok(())
    })
}

/// Borrows the interest points' positions: `*count` points of 3 floats, in the order
/// of `densify_detection_vertices`, valid until the detection is freed.
///
/// # Safety
/// `detection` must be NULL or live; `points` and `count` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn densify_detection_points(
    detection: *const densify_detection,
    points: *mut *const f32,
    count: *mut usize,
) -> densify_status {
    guard("densify_detection_points", || {
        // SAFETY: NULL or live per the contract.
        let d = &unsafe { ffi::borrow(detection, "detection") }?.detection;
        ffi::check_out(points, "points")?;
        ffi::check_out(count, "count")?;
        // SAFETY: both checked non-NULL, writable per the contract.
        unsafe {
            ffi::write_out(points, d.points.as_ptr() as *const f32);
            ffi::write_out(count, d.points.len());
        }
        Ok(())
    })
}

/// Borrows the detection's per-vertex importance field: `*count` floats in [0, 1],
/// one per mesh vertex (seam copies carry their weld root's value), valid until the
/// detection is freed. `*count` is 0 for detectors without a field (neural gas,
/// random); mesh saliency, salient points and the heat kernel signature have one.
///
/// # Safety
/// `detection` must be NULL or live; `field` and `count` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn densify_detection_field(
    detection: *const densify_detection,
    field: *mut *const f32,
    count: *mut usize,
) -> densify_status {
    guard("densify_detection_field", || {
        // SAFETY: NULL or live per the contract.
        let d = &unsafe { ffi::borrow(detection, "detection") }?.detection;
        ffi::check_out(field, "field")?;
        ffi::check_out(count, "count")?;
        // SAFETY: both checked non-NULL, writable per the contract.
        unsafe {
            ffi::write_out(field, d.field.as_ptr());
            ffi::write_out(count, d.field.len());
        }
        Ok(())
    })
}

/// Number of interest points; 0 for NULL.
///
/// # Safety
/// `detection` must be NULL or live.
#[no_mangle]
pub unsafe extern "C" fn densify_detection_count(detection: *const densify_detection) -> usize {
    guard_value("densify_detection_count", 0, || {
        // SAFETY: NULL or live per the contract.
        unsafe { detection.as_ref() }.map_or(0, |d| d.detection.vertices.len())
    })
}

/// Frees a detection. NULL is a no-op.
///
/// # Safety
/// `detection` must be NULL or a detection not freed before.
#[no_mangle]
pub unsafe extern "C" fn densify_detection_free(detection: *mut densify_detection) {
    guard_value("densify_detection_free", (), || {
        // SAFETY: NULL or a live handle made by `into_handle`.
        unsafe { ffi::free_handle(detection) }
    })
}

/// A set of faces of one mesh that simplification keeps bit-identical.
pub struct densify_frozen {
    /// The frozen faces, ascending.
    pub(crate) faces: Vec<u32>,
    /// Faces of the mesh the set was made for.
    pub(crate) mesh_faces: usize,
}

impl densify_frozen {
    pub(crate) fn from_flags(flags: Vec<bool>) -> densify_frozen {
        let faces = (0..flags.len() as u32)
            .filter(|&f| flags[f as usize])
            .collect();
        densify_frozen {
            faces,
            mesh_faces: flags.len(),
        }
    }
}

fn rings_of(mesh: &Mesh, seeds: &[u32], rings: u32) -> super::status::FfiResult<densify_frozen> {
    let n = mesh.vertex_count();
    if let Some(&s) = seeds.iter().find(|&&s| s as usize >= n) {
        return Err(Failure::arg(format!(
            "vertex {s} is out of range for {n} vertices"
        )));
    }
    let topo = Topology::build(mesh)?;
    let weld = mesh.weld_ids();
    Ok(densify_frozen::from_flags(frozen_faces(
        &topo,
        &weld,
        seeds,
        rings as usize,
    )?))
}

/// The paper's n-ring face set around seed vertices: every face with a vertex within
/// `rings - 1` edges of a seed (`rings` = 1: the faces touching the seeds; 0: none).
///
/// Fails with `DENSIFY_ERROR_INVALID_ARGUMENT` for a vertex index out of range.
/// `vertices` may be NULL when `count` is 0.
///
/// # Safety
/// `mesh` must be NULL or live; `vertices` NULL or pointing to `count` readable
/// u32s; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn densify_frozen_from_vertices(
    mesh: *const densify_mesh,
    vertices: *const u32,
    count: usize,
    rings: u32,
    out: *mut *mut densify_frozen,
) -> densify_status {
    guard("densify_frozen_from_vertices", || {
        // SAFETY: NULL or live per the contract.
        let m = &unsafe { ffi::borrow(mesh, "mesh") }?.mesh;
        ffi::check_out(out, "out")?;
        // SAFETY: `count` readable u32s per the contract.
        let seeds = unsafe { ffi::read_u32s(vertices, count, "vertices") }?;
        let frozen = rings_of(m, &seeds, rings)?;
        // SAFETY: checked non-NULL, writable per the contract.
        unsafe { ffi::write_out(out, ffi::into_handle(frozen)) };
        Ok(())
    })
}

/// The n-ring face set around the interest points of a detection made on the same
/// mesh (see `densify_frozen_from_vertices`).
///
/// # Safety
/// `mesh` and `detection` must be NULL or live; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn densify_frozen_from_detection(
    mesh: *const densify_mesh,
    detection: *const densify_detection,
    rings: u32,
    out: *mut *mut densify_frozen,
) -> densify_status {
    guard("densify_frozen_from_detection", || {
        // SAFETY: NULL or live per the contract.
        let m = &unsafe { ffi::borrow(mesh, "mesh") }?.mesh;
        // SAFETY: NULL or live per the contract.
        let d = &unsafe { ffi::borrow(detection, "detection") }?.detection;
        ffi::check_out(out, "out")?;
        let frozen = rings_of(m, &d.vertices, rings)?;
        // SAFETY: checked non-NULL, writable per the contract.
        unsafe { ffi::write_out(out, ffi::into_handle(frozen)) };
        Ok(())
    })
}

/// A frozen set given face by face. Fails with `DENSIFY_ERROR_INVALID_ARGUMENT` for a
/// face index out of range. Repeats are allowed.
///
/// # Safety
/// `mesh` must be NULL or live; `faces` NULL or pointing to `count` readable u32s;
/// `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn densify_frozen_from_faces(
    mesh: *const densify_mesh,
    faces: *const u32,
    count: usize,
    out: *mut *mut densify_frozen,
) -> densify_status {
    guard("densify_frozen_from_faces", || {
        // SAFETY: NULL or live per the contract.
        let m = &unsafe { ffi::borrow(mesh, "mesh") }?.mesh;
        ffi::check_out(out, "out")?;
        // SAFETY: `count` readable u32s per the contract.
        let list = unsafe { ffi::read_u32s(faces, count, "faces") }?;
        let n = m.face_count();
        let mut flags = vec![false; n];
        for &f in &list {
            if f as usize >= n {
                return Err(Failure::arg(format!(
                    "face {f} is out of range for {n} faces"
                )));
            }
            flags[f as usize] = true;
        }
        // SAFETY: checked non-NULL, writable per the contract.
        unsafe { ffi::write_out(out, ffi::into_handle(densify_frozen::from_flags(flags))) };
        Ok(())
    })
}

/// Borrows the frozen faces: `*count` face indices, ascending, valid until the set is
/// freed.
///
/// # Safety
/// `frozen` must be NULL or live; `faces` and `count` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn densify_frozen_faces(
    frozen: *const densify_frozen,
    faces: *mut *const u32,
    count: *mut usize,
) -> densify_status {
    guard("densify_frozen_faces", || {
        // SAFETY: NULL or live per the contract.
        let f = unsafe { ffi::borrow(frozen, "frozen") }?;
        ffi::check_out(faces, "faces")?;
        ffi::check_out(count, "count")?;
        // SAFETY: both checked non-NULL, writable per the contract.
        unsafe {
            ffi::write_out(faces, f.faces.as_ptr());
            ffi::write_out(count, f.faces.len());
        }
        Ok(())
    })
}

/// Number of frozen faces; 0 for NULL.
///
/// # Safety
/// `frozen` must be NULL or live.
#[no_mangle]
pub unsafe extern "C" fn densify_frozen_count(frozen: *const densify_frozen) -> usize {
    guard_value("densify_frozen_count", 0, || {
        // SAFETY: NULL or live per the contract.
        unsafe { frozen.as_ref() }.map_or(0, |f| f.faces.len())
    })
}

/// Frees a frozen set. NULL is a no-op.
///
/// # Safety
/// `frozen` must be NULL or a set not freed before.
#[no_mangle]
pub unsafe extern "C" fn densify_frozen_free(frozen: *mut densify_frozen) {
    guard_value("densify_frozen_free", (), || {
        // SAFETY: NULL or a live handle made by `into_handle`.
        unsafe { ffi::free_handle(frozen) }
    })
}

impl densify_frozen {
    /// One flag per face of a mesh with `faces` faces; fails if the set was made for a
    /// mesh with another face count.
    pub(crate) fn flags_for(&self, faces: usize) -> super::status::FfiResult<Vec<bool>> {
        if self.mesh_faces != faces {
            return Err(Failure::arg(format!(
                "the frozen set was made for a mesh with {} faces, this one has {faces}",
                self.mesh_faces
            )));
        }
        let mut flags = vec![false; faces];
        for &f in &self.faces {
            flags[f as usize] = true;
        }
        Ok(flags)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_options_give_the_library_default_detector() {
        let o = densify_detect_options_default();
        let d = detector(&o).unwrap();
        let mesh = crate::mesh::shapes::icosphere(3, 1.0);
        let ours = d.detect(&mesh).unwrap();
        let lib = NgDetector::new(NgOptions::default()).detect(&mesh).unwrap();
        assert_eq!(ours.params, lib.params);
        assert_eq!(ours.vertices, lib.vertices);
    }

    #[test]
    fn every_comparison_detector_is_selectable_and_out_of_range_is_refused() {
        let mesh = crate::mesh::shapes::star(3, 0.5, 0.1);
        for (value, name) in [
            (2, "ms"),
            (3, "sp"),
            (4, "3dh"),
            (5, "3ds"),
            (6, "sdc"),
            (7, "hks"),
            (8, "learned"),
        ] {
            let o = densify_detect_options {
                detector: value,
                ..densify_detect_options_default()
            };
            let d = detector(&o).unwrap().detect(&mesh).unwrap();
            assert_eq!(d.detector, name);
            let lib = crate::detect::by_name(name, 0, 0)
                .unwrap()
                .detect(&mesh)
                .unwrap();
            assert_eq!(d.vertices, lib.vertices);
        }
        let o = densify_detect_options {
            detector: 9,
            ..densify_detect_options_default()
        };
        assert!(detector(&o).is_err());
    }
}
