//! LOD set building and per-level access.

use super::detect::densify_detector;
use super::detect::{comparison_detector, densify_detection};
use super::ffi::{self, Versioned};
use super::mesh::densify_mesh;
use super::status::{guard, guard_value, Failure};
use super::{densify_progress_fn, densify_status, Progress};
use crate::detect::{Detection, DetectorSpec, NgOptions};
use crate::lod::builder::{build, LodOptions, LodSet, Preserve, Stage};
use crate::lod::export::{write_gltf_with, GltfContainer};
use crate::lod::importance::{WeightOptions, WeightSource};
use crate::lod::predictor::Predictor;
use crate::mesh::material::Materials;
use crate::simplify::{FreezeMode, SimplifyOptions};
use std::ffi::{c_char, c_void};
use std::sync::Arc;

/// Options of `densify_lod_build`. Start from `densify_lod_options_default()`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct densify_lod_options {
    /// `sizeof(densify_lod_options)`.
    pub size: usize,
    /// Number of levels when the face counts are predicted. Default: 4.
    pub level_count: usize,
    /// Explicit face counts, finest first and strictly decreasing, or NULL (the
    /// default) to predict them from the mesh with the embedded model.
    pub face_counts: *const usize,
    /// Number of entries of `face_counts`.
    pub face_counts_len: usize,
    /// With `DENSIFY_PRESERVE_FREEZE`: ring size n of the frozen set F_n for every
    /// level; 0 (the default) uses the paper's rule per level (lowered when the frozen
    /// set would not fit the budget).
    pub rings: u32,
    /// Seed of the neural gas. Default: 0.
    pub seed: u64,
    /// Neural gas nodes. Default: 1500.
    pub nodes: usize,
    /// Only collapse edges with both ends free. Default: false.
    pub strict_freeze: bool,
    /// Metro samples per direction; 0 (the default) means 10 x the larger face count.
    pub metro_samples: u64,
    /// Screen-coverage rule: a level is used while its error covers at most this many
    /// pixels. Default: 1.
    pub pixel_error: f64,
    /// ... on a screen this many pixels high. Default: 1080.
    pub screen_height: f64,
    /// Progress callback (may cancel), or NULL (the default).
    pub progress: densify_progress_fn,
    /// Passed to `progress`. Default: NULL.
    pub progress_user_data: *mut c_void,
    /// A `densify_detector` value: the interest-point detector. Default:
    /// `DENSIFY_DETECTOR_LEARNED`; the neural gas (the paper's detector) runs with
    /// `seed` and `nodes`, the other detectors with their default options, the random
    /// baseline picks 100 vertices.
    pub detector: u32,
    /// A `densify_preserve` value: how the surface around the interest points is kept.
    /// Default: `DENSIFY_PRESERVE_WEIGHT`.
    pub preserve: u32,
    /// With `DENSIFY_PRESERVE_WEIGHT`: extra weight at an interest point (the
    /// quadrics there are scaled by 1 + this), in [0, 1e6]. Default: 8.
    pub weight_strength: f64,
    /// With `DENSIFY_PRESERVE_WEIGHT`: radius of the weight bump around each point,
    /// as a fraction of the bounding-box diagonal (used where the detector gives no
    /// field, or with `DENSIFY_WEIGHT_SOURCE_POINTS`). Default: 0.05.
    pub weight_radius: f64,
    /// A `densify_weight_source` value. Default: `DENSIFY_WEIGHT_SOURCE_FIELD`.
    pub weight_source: u32,
    /// With `DENSIFY_WEIGHT_SOURCE_FIELD`: the power the detector's field is raised to
    /// before weighting, in (0, 16] (1: as it is; higher keeps its peaks and fades its
    /// plateaus). Default: 3.
    pub weight_sharpen: f64,
}

/// How `densify_lod_build` keeps the surface around the interest points
/// (`densify_lod_options.preserve`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum densify_preserve {
    /// Importance-weighted quadrics around the points: detail there is removed last,
    /// nothing is frozen (the default).
    DENSIFY_PRESERVE_WEIGHT = 0,
    /// The paper's method: the n-ring faces around the points come out bit-identical.
    DENSIFY_PRESERVE_FREEZE = 1,
    /// Plain quadric simplification: the interest points play no part.
    DENSIFY_PRESERVE_NONE = 2,
}

/// Where the importance weight comes from (`densify_lod_options.weight_source`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum densify_weight_source {
    /// The detector's per-vertex field where it has one, else bumps around its points
    /// (the default).
    DENSIFY_WEIGHT_SOURCE_FIELD = 0,
    /// Bumps of `weight_radius` around the interest points.
    DENSIFY_WEIGHT_SOURCE_POINTS = 1,
}

// SAFETY: repr(C), `size: usize` first; integers, doubles, a C bool, pointers and a
// nullable function pointer.
unsafe impl Versioned for densify_lod_options {
    fn default_value() -> Self {
        let d = LodOptions::default();
        let ng = NgOptions::default();
        let w = WeightOptions::default();
        densify_lod_options {
            size: std::mem::size_of::<densify_lod_options>(),
            level_count: d.levels,
            face_counts: std::ptr::null(),
            face_counts_len: 0,
            rings: 0,
            seed: ng.seed,
            nodes: ng.nodes,
            strict_freeze: false,
            metro_samples: 0,
            pixel_error: d.pixel_error,
            screen_height: d.screen_height,
            progress: None,
            progress_user_data: std::ptr::null_mut(),
            detector: densify_detector::DENSIFY_DETECTOR_LEARNED as u32,
            preserve: densify_preserve::DENSIFY_PRESERVE_WEIGHT as u32,
            weight_strength: w.strength,
            weight_radius: w.radius,
            weight_source: densify_weight_source::DENSIFY_WEIGHT_SOURCE_FIELD as u32,
            weight_sharpen: w.sharpen,
        }
    }
}

/// The detector of `densify_lod_options.detector`.
fn lod_detector(o: &densify_lod_options) -> super::status::FfiResult<DetectorSpec> {
    match o.detector {
        0 => Ok(NgOptions {
            seed: o.seed,
            nodes: o.nodes,
            ..NgOptions::default()
        }
        .into()),
        1 => Ok(DetectorSpec::Random {
            count: 100,
            seed: o.seed,
        }),
        d => comparison_detector(d)
            .ok_or_else(|| Failure::arg(format!("`detector` {d} is not a densify_detector"))),
    }
}

/// The preservation mode of `densify_lod_options`, checked.
fn lod_preserve(o: &densify_lod_options) -> super::status::FfiResult<Preserve> {
    match o.preserve {
        0 => {
            let source = match o.weight_source {
                0 => WeightSource::Field,
                1 => WeightSource::Points,
                s => {
                    return Err(Failure::arg(format!(
                        "`weight_source` {s} is not a densify_weight_source"
                    )))
                }
            };
            let w = WeightOptions {
                radius: o.weight_radius,
                strength: o.weight_strength,
                source,
                sharpen: o.weight_sharpen,
            };
            w.check().map_err(|e| Failure::arg(e.to_string()))?;
            Ok(Preserve::Weight(w))
        }
        1 => Ok(Preserve::Freeze),
        2 => Ok(Preserve::None),
        p => Err(Failure::arg(format!(
            "`preserve` {p} is not a densify_preserve"
        ))),
    }
}

/// A `densify_lod_options` with every field at its default and `size` set.
#[no_mangle]
pub extern "C" fn densify_lod_options_default() -> densify_lod_options {
    densify_lod_options::default_value()
}

/// A built LOD set: the levels (finest first), their errors and the interest points.
pub struct densify_lod_set {
    levels: Vec<densify_mesh>,
    info: Vec<densify_lod_level>,
    detection: densify_detection,
    /// The input mesh's materials, for `densify_lod_set_save_gltf`.
    materials: Arc<Materials>,
}

/// One level of a LOD set, filled by `densify_lod_set_level`. Set `size`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct densify_lod_level {
    /// `sizeof(densify_lod_level)`, set by the caller.
    pub size: usize,
    /// Face budget of the level.
    pub target_faces: usize,
    /// Faces of the level.
    pub faces: usize,
    /// Ring size n of its frozen set F_n.
    pub ring: u32,
    /// Frozen input faces |F_n| (kept bit-identical in this level).
    pub frozen_faces: usize,
    /// Metro Hausdorff distance to the original (mesh units).
    pub hausdorff: f64,
    /// Mean distance original -> level.
    pub mean: f64,
    /// RMS distance original -> level.
    pub rms: f64,
    /// Bounding-box diagonal of the original (the unit of relative errors).
    pub bbox_diagonal: f64,
    /// Screen-height fraction below which a viewer switches to the next level.
    pub screen_coverage: f64,
}

// SAFETY: repr(C), `size: usize` first; only written.
unsafe impl Versioned for densify_lod_level {
    fn default_value() -> Self {
        densify_lod_level {
            size: std::mem::size_of::<densify_lod_level>(),
            ..Default::default()
        }
    }
}

impl densify_lod_set {
    fn new(set: LodSet, materials: Arc<Materials>) -> densify_lod_set {
        let info = set
            .levels
            .iter()
            .map(|l| densify_lod_level {
                size: 0,
                target_faces: l.spec.faces,
                faces: l.result.faces_out,
                ring: l.spec.ring as u32,
                frozen_faces: l.frozen_faces,
                hausdorff: l.error.hausdorff,
                mean: l.error.forward.mean,
                rms: l.error.forward.rms,
                bbox_diagonal: l.error.bbox_diagonal,
                screen_coverage: l.screen_coverage,
            })
            .collect();
        let detection: Detection = set.detection;
        densify_lod_set {
            levels: set
                .levels
                .into_iter()
                .map(|l| densify_mesh::with_materials(l.result.mesh, materials.clone()))
                .collect(),
            info,
            detection: densify_detection { detection },
            materials,
        }
    }
}

/// Builds the LOD set of `mesh`: interest points once (the learned detector by
/// default), importance-weighted quadrics around them (or, with
/// `DENSIFY_PRESERVE_FREEZE`, nested frozen n-ring sets), one fine-to-coarse
/// simplification pass, Metro error of every level against the original. `options` may be NULL for the defaults (4 predicted levels).
///
/// The progress fraction covers detection (first 10 %), simplification (to 90 %) and
/// measuring; returning false cancels with `DENSIFY_ERROR_CANCELLED`.
///
/// # Safety
/// `mesh` must be NULL or live; `options` NULL or readable for `options->size` bytes
/// (its `face_counts` for `face_counts_len` entries, its callback callable with its
/// data during the call); `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn densify_lod_build(
    mesh: *const densify_mesh,
    options: *const densify_lod_options,
    out: *mut *mut densify_lod_set,
) -> densify_status {
    guard("densify_lod_build", || {
        // SAFETY: NULL or live per the contract.
        let handle = unsafe { ffi::borrow(mesh, "mesh") }?;
        let m = &handle.mesh;
        ffi::check_out(out, "out")?;
        // SAFETY: NULL or readable per the contract.
        let o = unsafe { ffi::read_versioned(options, "options") }?;
        if o.level_count == 0 && o.face_counts_len == 0 {
            return Err(Failure::arg("`level_count` is 0"));
        }
        if o.nodes == 0 {
            return Err(Failure::arg("`nodes` is 0"));
        }
        let faces = if o.face_counts_len > 0 {
            if o.face_counts.is_null() {
                return Err(Failure::null("face_counts"));
            }
            // SAFETY: `face_counts_len` readable entries per the contract.
            let counts = unsafe { std::slice::from_raw_parts(o.face_counts, o.face_counts_len) };
            Some(counts.to_vec())
        } else {
            None
        };
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !(positive(o.pixel_error) && positive(o.screen_height)) {
            return Err(Failure::arg(
                "`pixel_error` and `screen_height` must be positive",
            ));
        }
        let opts = LodOptions {
            levels: faces.as_ref().map_or(o.level_count, Vec::len),
            faces,
            rings: (o.rings > 0).then(|| vec![o.rings as usize]),
            detector: lod_detector(&o)?,
            preserve: lod_preserve(&o)?,
            simplify: SimplifyOptions {
                freeze: if o.strict_freeze {
                    FreezeMode::Strict
                } else {
                    FreezeMode::Border
                },
                ..SimplifyOptions::default()
            },
            metro_samples: (o.metro_samples > 0).then_some(o.metro_samples),
            pixel_error: o.pixel_error,
            screen_height: o.screen_height,
            ..LodOptions::default()
        };
        let predictor = Predictor::embedded()?;
        // SAFETY: the contract makes the callback callable with its data.
        let progress = unsafe { Progress::new(o.progress, o.progress_user_data) };
        let levels = opts.levels.max(1) as f64;
        let mut report = |stage: Stage| {
            progress.report(match stage {
                Stage::Detect => 0.0,
                Stage::Simplify { done, .. } => 0.1 + 0.8 * done,
                Stage::Measure { level } => 0.9 + 0.1 * level as f64 / levels,
                Stage::Done => 1.0,
            })
        };
        let set = build(m, &opts, &predictor, &mut report)?;
        let set = densify_lod_set::new(set, handle.materials.clone());
        // SAFETY: checked non-NULL, writable per the contract.
        unsafe { ffi::write_out(out, ffi::into_handle(set)) };
        Ok(())
    })
}

/// Number of levels; 0 for NULL.
///
/// # Safety
/// `set` must be NULL or live.
#[no_mangle]
pub unsafe extern "C" fn densify_lod_set_level_count(set: *const densify_lod_set) -> usize {
    guard_value("densify_lod_set_level_count", 0, || {
        // SAFETY: NULL or live per the contract.
        unsafe { set.as_ref() }.map_or(0, |s| s.levels.len())
    })
}

/// The mesh of level `level` (0 = finest), owned by the set and valid until it is
/// freed; NULL if `set` is NULL or `level` is out of range. Read its buffers with
/// `densify_mesh_buffer` / `densify_mesh_indices`.
///
/// # Safety
/// `set` must be NULL or live.
#[no_mangle]
pub unsafe extern "C" fn densify_lod_set_level_mesh(
    set: *const densify_lod_set,
    level: usize,
) -> *const densify_mesh {
    guard_value("densify_lod_set_level_mesh", std::ptr::null(), || {
        // SAFETY: NULL or live per the contract.
        unsafe { set.as_ref() }
            .and_then(|s| s.levels.get(level))
            .map_or(std::ptr::null(), |m| m as *const densify_mesh)
    })
}

/// Fills `*out` (first `out->size` bytes) with level `level`'s counts and errors.
/// `DENSIFY_ERROR_INVALID_ARGUMENT` if `level` is out of range.
///
/// # Safety
/// `set` must be NULL or live; `out` NULL or writable for `out->size` bytes.
#[no_mangle]
pub unsafe extern "C" fn densify_lod_set_level(
    set: *const densify_lod_set,
    level: usize,
    out: *mut densify_lod_level,
) -> densify_status {
    guard("densify_lod_set_level", || {
        // SAFETY: NULL or live per the contract.
        let s = unsafe { ffi::borrow(set, "set") }?;
        ffi::check_out(out, "out")?;
        let info = s.info.get(level).ok_or_else(|| {
            Failure::arg(format!(
                "level {level} is past the set's {} levels",
                s.info.len()
            ))
        })?;
        // SAFETY: checked non-NULL; writable for `out->size` bytes.
        unsafe { ffi::write_versioned(out, info, "out") }
    })
}

/// The interest points the set was built around, owned by the set (read them with
/// `densify_detection_vertices` / `_points`; do not free). NULL for NULL.
///
/// # Safety
/// `set` must be NULL or live.
#[no_mangle]
pub unsafe extern "C" fn densify_lod_set_detection(
    set: *const densify_lod_set,
) -> *const densify_detection {
    guard_value("densify_lod_set_detection", std::ptr::null(), || {
        // SAFETY: NULL or live per the contract.
        unsafe { set.as_ref() }.map_or(std::ptr::null(), |s| {
            &s.detection as *const densify_detection
        })
    })
}

/// Writes all levels into one glTF file (`.glb`, or `.gltf` with a `.bin` and the
/// texture images beside it) as an `MSFT_lod` chain with screen-coverage switch
/// points, atomically. The materials of the file the input mesh was loaded from (an
/// OBJ's MTL with its textures, a glTF's own) go with it. Write single levels with
/// `densify_mesh_save(densify_lod_set_level_mesh(set, i), path)`.
///
/// # Safety
/// `set` must be NULL or live; `path` NULL or a NUL-terminated string.
#[no_mangle]
pub unsafe extern "C" fn densify_lod_set_save_gltf(
    set: *const densify_lod_set,
    path: *const c_char,
) -> densify_status {
    guard("densify_lod_set_save_gltf", || {
        // SAFETY: NULL or live per the contract.
        let s = unsafe { ffi::borrow(set, "set") }?;
        // SAFETY: NULL or NUL-terminated per the contract.
        let p = unsafe { ffi::path(path, "path") }?;
        let container = match p
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
        {
            Some(e) if e == "glb" => GltfContainer::Glb,
            Some(e) if e == "gltf" => GltfContainer::Gltf,
            _ => {
                return Err(Failure::arg(format!(
                    "{}: the LOD chain is written as .glb or .gltf",
                    p.display()
                )))
            }
        };
        let meshes: Vec<crate::Mesh> = s.levels.iter().map(|l| l.mesh.clone()).collect();
        let coverage: Vec<f64> = s.info.iter().map(|i| i.screen_coverage).collect();
        let name = p
            .file_stem()
            .map_or("mesh".into(), |n| n.to_string_lossy().into_owned());
        write_gltf_with(&p, container, &name, &meshes, &coverage, &s.materials)?;
        Ok(())
    })
}

/// Frees a LOD set and everything it owns. NULL is a no-op.
///
/// # Safety
/// `set` must be NULL or a set not freed before.
#[no_mangle]
pub unsafe extern "C" fn densify_lod_set_free(set: *mut densify_lod_set) {
    guard_value("densify_lod_set_free", (), || {
        // SAFETY: NULL or a live handle made by `into_handle`.
        unsafe { ffi::free_handle(set) }
    })
}
