//! Simplification with a frozen face set.

use super::detect::densify_frozen;
use super::ffi::{self, Versioned};
use super::mesh::densify_mesh;
use super::status::{guard, guard_value, Failure};
use super::{densify_progress_fn, densify_status, Progress};
use crate::mesh::material::Materials;
use crate::simplify::bounded::{metro_options, simplify_within_error_with_progress, ErrorStat};
use crate::simplify::{simplify_with_progress, FreezeMode, Simplified, SimplifyOptions, Target};
use std::ffi::{c_char, c_void, CString};
use std::sync::Arc;

/// Options of `densify_simplify`. Start from `densify_simplify_options_default()`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct densify_simplify_options {
    /// `sizeof(densify_simplify_options)`.
    pub size: usize,
    /// Face budget, frozen faces included. 0 (the default) means `target_ratio` of
    /// the input's faces. The result has between `target_faces - 2` and
    /// `target_faces` faces when that is reachable.
    pub target_faces: usize,
    /// Budget as a fraction of the input faces when `target_faces` is 0. Default: 0.1.
    pub target_ratio: f64,
    /// Stop before any collapse whose quadric cost exceeds this (model units^4);
    /// 0 (the default) means no bound.
    pub max_error: f64,
    /// Only collapse edges with both ends free (the paper's rule) instead of also
    /// collapsing free vertices onto the frozen border. Default: false.
    pub strict_freeze: bool,
    /// Weight of boundary and seam constraint planes, times the squared edge length.
    /// Default: 100 (QSlim uses 1000; see BENCHMARKS.md "Boundary weight").
    pub boundary_weight: f64,
    /// Smallest allowed cosine between a face normal before and after a collapse.
    /// Default: 0.
    pub min_normal_cos: f64,
    /// Progress callback (may cancel), or NULL (the default).
    pub progress: densify_progress_fn,
    /// Passed to `progress`. Default: NULL.
    pub progress_user_data: *mut c_void,
    /// Weight of seam constraint planes (UV, normal or material discontinuities),
    /// times the squared edge length. Default: 1000 (QSlim). This and the
    /// following fields were appended later: a caller whose `size` ends before a field
    /// gets its default.
    pub seam_weight: f64,
    /// Weight of the normal error in the attribute-aware costs: a unit change of a
    /// normal (about 57°) costs as much as a geometric deviation of this many
    /// bounding-box diagonals; 0 interpolates normals instead. Default: 0.001.
    pub normal_weight: f64,
    /// Weight of the UV error: a change of the whole UV extent costs as much as a
    /// geometric deviation of this many bounding-box diagonals; 0 interpolates UVs
    /// instead. Default: 0.01.
    pub uv_weight: f64,
    /// Error bound: when > 0, the result is the coarsest one found whose Metro error
    /// (`metro_error_stat`, relative to the bounding-box diagonal, the larger of the
    /// two directions) stays at most this, and the face budget above becomes a floor
    /// (set `target_faces` to 1 for none). The result's measured error is in
    /// `densify_simplify_stats.metro_error`. Costs two simplifications and about 20
    /// Metro comparisons. Default: 0 (off). Appended with the next two fields.
    pub max_metro_error: f64,
    /// The statistic `max_metro_error` bounds: 0 mean (default), 1 RMS, 2 the
    /// Hausdorff distance (measured with Metro's mix of vertex, edge and face samples).
    pub metro_error_stat: u32,
    /// Metro samples per direction for `max_metro_error`; 0 (the default) means 50 000.
    pub metro_samples: u64,
    /// Faces per parallel block, about: a mesh of at least twice this many faces is
    /// cut into spatial blocks whose interiors collapse in parallel (in two rounds)
    /// before one global pass to the exact budget. The result depends on the blocks,
    /// never on the thread count. 0 runs every mesh in one piece. Default: 16 384.
    /// Appended with the next field.
    pub block_faces: u64,
    /// How far the blocks go: the first round to this times the budget, the second to
    /// a tenth as far above it (at least 1; higher leaves more to the global pass,
    /// which is serial). Default: 1.5.
    pub block_share: f64,
}

// SAFETY: repr(C), `size: usize` first; integers, doubles, a C bool, a nullable
// function pointer and a data pointer.
unsafe impl Versioned for densify_simplify_options {
    fn default_value() -> Self {
        let d = SimplifyOptions::default();
        densify_simplify_options {
            size: std::mem::size_of::<densify_simplify_options>(),
            target_faces: 0,
            target_ratio: 0.1,
            max_error: 0.0,
            strict_freeze: false,
            boundary_weight: d.boundary_weight,
            min_normal_cos: d.min_normal_cos,
            progress: None,
            progress_user_data: std::ptr::null_mut(),
            seam_weight: d.seam_weight,
            normal_weight: d.normal_weight,
            uv_weight: d.uv_weight,
            max_metro_error: 0.0,
            metro_error_stat: 0,
            metro_samples: 0,
            block_faces: d.partition.block_faces as u64,
            block_share: d.partition.share,
        }
    }
}

/// A `densify_simplify_options` with every field at its default and `size` set.
#[no_mangle]
pub extern "C" fn densify_simplify_options_default() -> densify_simplify_options {
    densify_simplify_options::default_value()
}

pub(crate) fn to_options(
    o: &densify_simplify_options,
) -> super::status::FfiResult<SimplifyOptions> {
    let target = if o.target_faces > 0 {
        Target::Faces(o.target_faces)
    } else {
        if !(o.target_ratio.is_finite() && o.target_ratio > 0.0 && o.target_ratio <= 1.0) {
            return Err(Failure::arg(format!(
                "`target_ratio` is {}; it must be in (0, 1] when `target_faces` is 0",
                o.target_ratio
            )));
        }
        Target::Ratio(o.target_ratio)
    };
    if !(o.max_error.is_finite() && o.max_error >= 0.0) {
        return Err(Failure::arg(format!(
            "`max_error` is {}; it must be >= 0",
            o.max_error
        )));
    }
    if !(o.max_metro_error.is_finite() && o.max_metro_error >= 0.0) {
        return Err(Failure::arg(format!(
            "`max_metro_error` is {}; it must be >= 0",
            o.max_metro_error
        )));
    }
    if !(o.boundary_weight.is_finite() && o.boundary_weight >= 0.0) {
        return Err(Failure::arg(format!(
            "`boundary_weight` is {}; it must be >= 0",
            o.boundary_weight
        )));
    }
    for (name, w) in [
        ("seam_weight", o.seam_weight),
        ("normal_weight", o.normal_weight),
        ("uv_weight", o.uv_weight),
    ] {
        if !(w.is_finite() && w >= 0.0) {
            return Err(Failure::arg(format!("`{name}` is {w}; it must be >= 0")));
        }
    }
    if !(o.block_share.is_finite() && o.block_share >= 1.0) {
        return Err(Failure::arg(format!(
            "`block_share` is {}; it must be >= 1",
            o.block_share
        )));
    }
    let Ok(block_faces) = usize::try_from(o.block_faces) else {
        return Err(Failure::arg(format!(
            "`block_faces` is {}; it does not fit this platform's size_t",
            o.block_faces
        )));
    };
    if !(o.min_normal_cos.is_finite() && (-1.0..=1.0).contains(&o.min_normal_cos)) {
        return Err(Failure::arg(format!(
            "`min_normal_cos` is {}; it must be in [-1, 1]",
            o.min_normal_cos
        )));
    }
    Ok(SimplifyOptions {
        target,
        max_error: (o.max_error > 0.0).then_some(o.max_error),
        freeze: if o.strict_freeze {
            FreezeMode::Strict
        } else {
            FreezeMode::Border
        },
        boundary_weight: o.boundary_weight,
        seam_weight: o.seam_weight,
        min_normal_cos: o.min_normal_cos,
        normal_weight: o.normal_weight,
        uv_weight: o.uv_weight,
        partition: crate::simplify::Partition {
            block_faces,
            share: o.block_share,
        },
    })
}

/// The result of `densify_simplify`: the simplified mesh and where it came from.
pub struct densify_simplified {
    mesh: densify_mesh,
    vertex_origin: Vec<u32>,
    face_origin: Vec<u32>,
    frozen_faces: Vec<u32>,
    stats: densify_simplify_stats,
    reason: Option<CString>,
}

impl densify_simplified {
    fn new(
        s: Simplified,
        metro_error: Option<f64>,
        materials: Arc<Materials>,
    ) -> densify_simplified {
        let frozen_faces = (0..s.frozen.len() as u32)
            .filter(|&f| s.frozen[f as usize])
            .collect();
        let stats = densify_simplify_stats {
            size: 0,
            faces_in: s.faces_in,
            faces_out: s.faces_out,
            target_faces: s.target,
            frozen_faces: s.frozen_faces,
            collapses: s.collapses,
            max_collapse_cost: s.error,
            target_reached: s.target_reached,
            metro_error: metro_error.unwrap_or(-1.0),
            blocks: s.blocks as u64,
        };
        densify_simplified {
            reason: s
                .reason
                .map(|r| CString::new(r.replace('\0', " ")).unwrap_or_default()),
            mesh: densify_mesh::with_materials(s.mesh, materials),
            vertex_origin: s.vertex_origin,
            face_origin: s.face_origin,
            frozen_faces,
            stats,
        }
    }
}

/// Counts of a simplification, filled by `densify_simplified_stats`. Set `size`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct densify_simplify_stats {
    /// `sizeof(densify_simplify_stats)`, set by the caller.
    pub size: usize,
    /// Faces of the input.
    pub faces_in: usize,
    /// Faces of the output.
    pub faces_out: usize,
    /// The budget asked for.
    pub target_faces: usize,
    /// Frozen faces in the output (all of the input's, unchanged).
    pub frozen_faces: usize,
    /// Edge collapses performed.
    pub collapses: usize,
    /// Largest quadric cost of a collapse performed.
    pub max_collapse_cost: f64,
    /// Whether `faces_out <= target_faces`; if not, `densify_simplified_reason` says
    /// why.
    pub target_reached: bool,
    /// With `max_metro_error`: the result's measured error (relative to the diagonal);
    /// otherwise -1. Appended: a caller whose `size` ends before it does not get it.
    pub metro_error: f64,
    /// Parallel blocks the simplification was cut into (its first round); 1: one
    /// piece. Appended, like `metro_error`.
    pub blocks: u64,
}

// SAFETY: repr(C), `size: usize` first; only written.
unsafe impl Versioned for densify_simplify_stats {
    fn default_value() -> Self {
        densify_simplify_stats {
            size: std::mem::size_of::<densify_simplify_stats>(),
            ..Default::default()
        }
    }
}

/// Simplifies `mesh` to the options' face budget by quadric edge collapse, keeping
/// the faces of `frozen` (NULL: none) bit-identical: same vertices, positions,
/// attributes and orientation. `options` may be NULL for the defaults (10 %).
///
/// Not reaching the budget (everything left is frozen or locked) is not a failure:
/// check `target_reached` in `densify_simplified_stats`. Returns
/// `DENSIFY_ERROR_CANCELLED` if the progress callback returns false, and
/// `DENSIFY_ERROR_INVALID_ARGUMENT` if `frozen` was made for a mesh with another face
/// count.
///
/// # Safety
/// `mesh` must be NULL or live; `frozen` NULL or live; `options` NULL or readable for
/// `options->size` bytes, with a progress callback (if any) callable with its user
/// data during the call; `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn densify_simplify(
    mesh: *const densify_mesh,
    frozen: *const densify_frozen,
    options: *const densify_simplify_options,
    out: *mut *mut densify_simplified,
) -> densify_status {
    guard("densify_simplify", || {
        // SAFETY: NULL or live per the contract.
        let handle = unsafe { ffi::borrow(mesh, "mesh") }?;
        let m = &handle.mesh;
        ffi::check_out(out, "out")?;
        // SAFETY: NULL or readable per the contract.
        let o = unsafe { ffi::read_versioned(options, "options") }?;
        let opts = to_options(&o)?;
        // SAFETY: NULL or live per the contract.
        let flags = match unsafe { frozen.as_ref() } {
            Some(f) => f.flags_for(m.face_count())?,
            None => Vec::new(),
        };
        // SAFETY: the contract makes the callback callable with its data.
        let progress = unsafe { Progress::new(o.progress, o.progress_user_data) };
        let mut report = |p: &crate::simplify::Progress| {
            let span = p.faces_in.saturating_sub(p.target).max(1) as f64;
            progress.report(p.faces_in.saturating_sub(p.faces) as f64 / span)
        };
        let (s, metro_error) = if o.max_metro_error > 0.0 {
            let stat = match o.metro_error_stat {
                0 => ErrorStat::Mean,
                1 => ErrorStat::Rms,
                2 => ErrorStat::Max,
                v => {
                    return Err(Failure::arg(format!(
                        "`metro_error_stat` is {v}; it must be 0 (mean), 1 (RMS) or 2 (max)"
                    )))
                }
            };
            let metro = metro_options(o.metro_samples, stat);
            let b = simplify_within_error_with_progress(
                m,
                &flags,
                &opts,
                o.max_metro_error,
                stat,
                &metro,
                &mut |f| progress.report(f),
            )?;
            (b.simplified, Some(b.error))
        } else {
            (simplify_with_progress(m, &flags, &opts, &mut report)?, None)
        };
        // SAFETY: checked non-NULL, writable per the contract.
        unsafe {
            ffi::write_out(
                out,
                ffi::into_handle(densify_simplified::new(
                    s,
                    metro_error,
                    handle.materials.clone(),
                )),
            )
        };
        Ok(())
    })
}

/// The simplified mesh, owned by the result (valid until the result is freed; use
/// `densify_mesh_clone` to keep it longer). NULL for NULL.
///
/// # Safety
/// `result` must be NULL or live.
#[no_mangle]
pub unsafe extern "C" fn densify_simplified_mesh(
    result: *const densify_simplified,
) -> *const densify_mesh {
    guard_value("densify_simplified_mesh", std::ptr::null(), || {
        // SAFETY: NULL or live per the contract.
        unsafe { result.as_ref() }.map_or(std::ptr::null(), |r| &r.mesh as *const densify_mesh)
    })
}

/// Fills `*stats` (first `stats->size` bytes).
///
/// # Safety
/// `result` must be NULL or live; `stats` NULL or writable for `stats->size` bytes.
#[no_mangle]
pub unsafe extern "C" fn densify_simplified_stats(
    result: *const densify_simplified,
    stats: *mut densify_simplify_stats,
) -> densify_status {
    guard("densify_simplified_stats", || {
        // SAFETY: NULL or live per the contract.
        let r = unsafe { ffi::borrow(result, "result") }?;
        ffi::check_out(stats, "stats")?;
        // SAFETY: checked non-NULL; writable for `stats->size` bytes.
        unsafe { ffi::write_versioned(stats, &r.stats, "stats") }
    })
}

/// Why the budget was not reached, or NULL when it was (or `result` is NULL). Owned
/// by the result.
///
/// # Safety
/// `result` must be NULL or live.
#[no_mangle]
pub unsafe extern "C" fn densify_simplified_reason(
    result: *const densify_simplified,
) -> *const c_char {
    guard_value("densify_simplified_reason", std::ptr::null(), || {
        // SAFETY: NULL or live per the contract.
        unsafe { result.as_ref() }
            .and_then(|r| r.reason.as_ref())
            .map_or(std::ptr::null(), |s| s.as_ptr())
    })
}

/// Which `densify_simplified_origin` table to borrow.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum densify_origin {
    /// For every output vertex, the input vertex it is.
    DENSIFY_ORIGIN_VERTICES = 0,
    /// For every output face, the input face it descends from.
    DENSIFY_ORIGIN_FACES = 1,
    /// The output faces that are frozen, ascending.
    DENSIFY_ORIGIN_FROZEN_FACES = 2,
}

/// Borrows a table of the result (see `densify_origin`): `*data` receives `*count`
/// indices valid until the result is freed. Any other `which` gives
/// `DENSIFY_ERROR_INVALID_ARGUMENT`.
///
/// # Safety
/// `result` must be NULL or live; `data` and `count` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn densify_simplified_origin(
    result: *const densify_simplified,
    which: u32,
    data: *mut *const u32,
    count: *mut usize,
) -> densify_status {
    guard("densify_simplified_origin", || {
        // SAFETY: NULL or live per the contract.
        let r = unsafe { ffi::borrow(result, "result") }?;
        ffi::check_out(data, "data")?;
        ffi::check_out(count, "count")?;
        let table = match which {
            0 => &r.vertex_origin,
            1 => &r.face_origin,
            2 => &r.frozen_faces,
            w => return Err(Failure::arg(format!("`which` {w} is not a densify_origin"))),
        };
        // SAFETY: both checked non-NULL, writable per the contract.
        unsafe {
            ffi::write_out(data, table.as_ptr());
            ffi::write_out(count, table.len());
        }
        Ok(())
    })
}

/// Frees a simplification result (and the mesh it owns). NULL is a no-op.
///
/// # Safety
/// `result` must be NULL or a result not freed before.
#[no_mangle]
pub unsafe extern "C" fn densify_simplified_free(result: *mut densify_simplified) {
    guard_value("densify_simplified_free", (), || {
        // SAFETY: NULL or a live handle made by `into_handle`.
        unsafe { ffi::free_handle(result) }
    })
}
