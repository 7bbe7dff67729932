//! Metro error between two meshes.

use super::densify_status;
use super::ffi::{self, Versioned};
use super::mesh::densify_mesh;
use super::status::{guard, Failure};
use crate::metro::{metro, MetroOptions, MetroReport, Region, Sampling};

/// Options of `densify_metro`. Start from `densify_metro_options_default()`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct densify_metro_options {
    /// `sizeof(densify_metro_options)`.
    pub size: usize,
    /// Samples per direction; 0 (the default) means 10 x the larger face count, as
    /// Metro.
    pub samples: u64,
    /// Sample every vertex. Default: true.
    pub vertex_samples: bool,
    /// Sample along every edge. Default: true.
    pub edge_samples: bool,
    /// Sample a lattice on every face. Default: true.
    pub face_samples: bool,
    /// Optional region: `region_center_count` centres (3 floats each) and a radius in
    /// mesh units; the errors of samples within the radius of a centre are reported
    /// separately. Default: NULL, 0 (no region).
    pub region_centers: *const f32,
    /// Number of region centres.
    pub region_center_count: usize,
    /// Region radius (>= 0).
    pub region_radius: f64,
}

// SAFETY: repr(C), `size: usize` first; integers, C bools, a pointer and a double.
unsafe impl Versioned for densify_metro_options {
    fn default_value() -> Self {
        densify_metro_options {
            size: std::mem::size_of::<densify_metro_options>(),
            samples: 0,
            vertex_samples: true,
            edge_samples: true,
            face_samples: true,
            region_centers: std::ptr::null(),
            region_center_count: 0,
            region_radius: 0.0,
        }
    }
}

/// A `densify_metro_options` with every field at its default and `size` set.
#[no_mangle]
pub extern "C" fn densify_metro_options_default() -> densify_metro_options {
    densify_metro_options::default_value()
}

/// The errors of `densify_metro`, in mesh units (divide by `bbox_diagonal` for
/// values relative to the reference's size). Set `size` before the call.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct densify_metro_result {
    /// `sizeof(densify_metro_result)`, set by the caller.
    pub size: usize,
    /// Symmetric Hausdorff distance: the larger of the two maxima.
    pub hausdorff: f64,
    /// Reference -> approximation: largest distance of a reference sample.
    pub forward_max: f64,
    /// Reference -> approximation: mean distance.
    pub forward_mean: f64,
    /// Reference -> approximation: root mean square distance.
    pub forward_rms: f64,
    /// Approximation -> reference: largest distance.
    pub backward_max: f64,
    /// Approximation -> reference: mean distance.
    pub backward_mean: f64,
    /// Approximation -> reference: root mean square distance.
    pub backward_rms: f64,
    /// Bounding-box diagonal of the reference.
    pub bbox_diagonal: f64,
    /// Samples taken on the reference.
    pub forward_samples: u64,
    /// Samples taken on the approximation.
    pub backward_samples: u64,
    /// Hausdorff distance of the samples inside the region; NaN without a region or
    /// without samples inside it.
    pub region_hausdorff: f64,
    /// Samples inside the region, both directions together.
    pub region_samples: u64,
}

// SAFETY: repr(C), `size: usize` first; only written.
unsafe impl Versioned for densify_metro_result {
    fn default_value() -> Self {
        densify_metro_result {
            size: std::mem::size_of::<densify_metro_result>(),
            ..Default::default()
        }
    }
}

/// The C view of a report. `with_region` says whether a region was asked for; the
/// region part is not inspected otherwise.
pub(crate) fn to_c(r: &MetroReport, with_region: bool) -> densify_metro_result {
    let region = if with_region { r.region.as_ref() } else { None };
    let (region_hausdorff, region_samples) = match region {
        Some(g) => (
            g.hausdorff.unwrap_or(f64::NAN),
            g.samples.forward + g.samples.backward,
        ),
        None => (f64::NAN, 0),
    };
    densify_metro_result {
        size: 0,
        hausdorff: r.hausdorff,
        forward_max: r.forward.max,
        forward_mean: r.forward.mean,
        forward_rms: r.forward.rms,
        backward_max: r.backward.max,
        backward_mean: r.backward.mean,
        backward_rms: r.backward.rms,
        bbox_diagonal: r.bbox_diagonal,
        forward_samples: r.samples.forward,
        backward_samples: r.samples.backward,
        region_hausdorff,
        region_samples,
    }
}

/// Measures the Metro error of `approximation` against `reference` (samples on both,
/// exact closest-point distances to the other). `options` may be NULL for Metro's
/// defaults. Only the first `result->size` bytes of `*result` are written.
///
/// # Safety
/// `reference` and `approximation` must be NULL or live meshes; `options` NULL or
/// readable for `options->size` bytes (its region buffer for its count); `result`
/// NULL or writable for `result->size` bytes.
#[no_mangle]
pub unsafe extern "C" fn densify_metro(
    reference: *const densify_mesh,
    approximation: *const densify_mesh,
    options: *const densify_metro_options,
    result: *mut densify_metro_result,
) -> densify_status {
    guard("densify_metro", || {
        // SAFETY: NULL or live per the contract.
        let a = &unsafe { ffi::borrow(reference, "reference") }?.mesh;
        // SAFETY: NULL or live per the contract.
        let b = &unsafe { ffi::borrow(approximation, "approximation") }?.mesh;
        ffi::check_out(result, "result")?;
        // SAFETY: NULL or readable per the contract.
        let o = unsafe { ffi::read_versioned(options, "options") }?;
        let with_region = o.region_center_count > 0;
        let region = if with_region {
            if !(o.region_radius.is_finite() && o.region_radius >= 0.0) {
                return Err(Failure::arg(format!(
                    "`region_radius` is {}; it must be finite and >= 0",
                    o.region_radius
                )));
            }
            // SAFETY: the contract makes the region buffer readable for its count.
            let c = unsafe {
                ffi::read_strided::<3>(o.region_centers, o.region_center_count, 0, "region_centers")
            }?;
            Some(Region {
                centers: c.iter().map(|p| p.map(f64::from)).collect(),
                radius: o.region_radius,
            })
        } else {
            None
        };
        let opts = MetroOptions {
            samples: (o.samples > 0).then_some(o.samples),
            sampling: Sampling {
                vertices: o.vertex_samples,
                edges: o.edge_samples,
                faces: o.face_samples,
            },
            region,
            per_vertex_error: false,
            ..MetroOptions::default()
        };
        let report = metro(a, b, &opts)?;
        // SAFETY: checked non-NULL; writable for `result->size` bytes.
        unsafe { ffi::write_versioned(result, &to_c(&report, with_region), "result") }
    })
}
