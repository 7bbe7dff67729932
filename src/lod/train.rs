//! Training the face-count predictor: error curves, targets, leave-one-out evaluation.
//!
//! METHOD §6.3–6.4. Outline, per training mesh:
//! 1. detect interest points once; ring depths once; the descriptor;
//! 2. the snapshot grid: `per_range` even counts in each of the level sub-ranges;
//! 3. for each ring size n that the paper's rule (lowered by the builder's budget check,
//!    [`super::builder::MAX_FROZEN_SHARE`]) assigns to some grid point: one
//!    simplification run with F_n frozen, from F down through that ring's grid points,
//!    with a snapshot at each (the collapse order does not depend on the target, so a
//!    snapshot equals a separate run to that count);
//! 4. relative forward mean Metro error of each snapshot against the original, one
//!    reference index per mesh → the error curve.
//!
//! Then targets by a [`TargetRule`], encoded as u_k, and three estimators compared by
//! leave-one-out: the network ensemble, ridge regression and the constant (training
//! mean) predictor. For each held-out mesh the report gives the predicted and target
//! counts, and the envelope error at both, read off the held-out mesh's own curve.

use super::builder::{min_face_ring, MAX_FROZEN_SHARE};
use super::descriptor::{self, Interest};
use super::levels::{self, FaceRange};
use super::predictor::Estimator;
use super::targets::{self, ErrorCurve, TargetRule};
use crate::detect::{Detector, NgDetector, NgOptions};
use crate::learn::mlp::{self, TrainOptions};
use crate::mesh::{vertex_rings, Topology};
use crate::metro::{MetroOptions, Reference};
use crate::simplify::{Simplifier, SimplifyOptions};
use crate::{Error, Mesh, Result};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Settings for building training samples.
#[derive(Debug, Clone)]
pub struct CurveOptions {
    /// Levels (sub-ranges), default 4.
    pub levels: usize,
    /// Snapshots per sub-range, default 8.
    pub per_range: usize,
    /// Detector settings.
    pub detector: NgOptions,
    /// Simplifier settings (target set per snapshot).
    pub simplify: SimplifyOptions,
    /// Metro samples per direction per snapshot (default 50 000: the curve needs
    /// relative differences between snapshots, not Metro's full density).
    pub metro_samples: Option<u64>,
}

impl Default for CurveOptions {
    fn default() -> Self {
        CurveOptions {
            levels: 4,
            per_range: 8,
            detector: NgOptions::default(),
            simplify: SimplifyOptions::default(),
            metro_samples: Some(50_000),
        }
    }
}

/// One training mesh, ready for target rules and estimators.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Mesh name (file name).
    pub name: String,
    /// Input faces.
    pub faces: usize,
    /// Descriptor.
    pub descriptor: Vec<f64>,
    /// Level sub-ranges, ascending.
    pub ranges: Vec<FaceRange>,
    /// Relative forward mean Metro error at the snapshots.
    pub curve: ErrorCurve,
    /// Ring used at each curve point.
    pub rings: Vec<usize>,
    /// Seconds it took to build this sample.
    pub seconds: f64,
}

/// Builds the training sample of one mesh.
pub fn sample_mesh(name: &str, mesh: &Mesh, opts: &CurveOptions) -> Result<Sample> {
    let t0 = Instant::now();
    let faces = mesh.face_count();
    let range = levels::level_range(faces)?;
    if levels::fitting_levels(range, opts.levels) < opts.levels {
        return Err(Error::input(format!(
            "{name}: {faces} faces are too few for {} levels",
            opts.levels
        )));
    }
    let ranges = levels::sub_ranges(range, opts.levels);
    let topo = Topology::build(mesh)?;
    let det = NgDetector::new(opts.detector.clone()).detect(mesh)?;
    let interest = Interest {
        vertices: &det.vertices,
        nodes: det.nodes.len().max(1),
    };
    let descriptor = descriptor::describe(mesh, &topo, Some(interest))?;
    let depth = vertex_rings(&topo, &mesh.weld, &det.vertices, 3)?;
    let face_ring = min_face_ring(&topo, &depth);
    let frozen_count = |n: usize| face_ring.iter().filter(|&&r| r < n as u32).count();
    let ring_for = |f: usize| {
        let mut n = levels::paper_ring(f);
        while n > 0 && frozen_count(n) as f64 > MAX_FROZEN_SHARE * f as f64 {
            n -= 1;
        }
        n
    };
    let grid = levels::grid(&ranges, opts.per_range);
    let mut rings: Vec<usize> = grid.iter().map(|&f| ring_for(f)).collect();
    rings.sort_unstable();
    rings.dedup();
    let reference = Reference::new(mesh)?;
    let metro = MetroOptions {
        samples: opts.metro_samples,
        ..MetroOptions::default()
    };
    let mut points: Vec<(usize, f64)> = Vec::new();
    let mut point_rings = Vec::new();
    for &n in rings.iter().rev() {
        let frozen: Vec<bool> = face_ring.iter().map(|&r| r < n as u32).collect();
        let mut simp = Simplifier::with_topology(mesh, &topo, &frozen, &opts.simplify)?;
        for &f in grid.iter().rev().filter(|&&f| ring_for(f) == n) {
            simp.run_to(f, &mut |_| true)?;
            let snap = simp.snapshot();
            if snap.faces_out > f || points.iter().any(|p| p.0 == snap.faces_out) {
                continue;
            }
            let rep = reference.compare(&snap.mesh, &metro)?;
            points.push((snap.faces_out, rep.relative.forward.mean));
            point_rings.push((snap.faces_out, n));
        }
    }
    let curve = ErrorCurve::new(points)?;
    point_rings.sort_unstable();
    Ok(Sample {
        name: name.to_string(),
        faces,
        descriptor,
        ranges,
        curve,
        rings: point_rings.iter().map(|p| p.1).collect(),
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// Estimator settings for [`fit`] and [`leave_one_out`].
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FitOptions {
    /// Target rule.
    pub rule: TargetRule,
    /// Network settings.
    pub mlp: TrainOptions,
    /// Ridge penalty of the linear estimator.
    pub ridge: f64,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            rule: TargetRule::default(),
            mlp: TrainOptions {
                weight_decay: 1e-2,
                ..TrainOptions::default()
            },
            ridge: 1.0,
        }
    }
}

/// Relative errors below this are treated as this in the leave-one-out error ratios.
pub const ERROR_FLOOR: f64 = 1e-6;

/// Estimator kinds compared by [`leave_one_out`].
pub const KINDS: [&str; 3] = ["mlp", "linear", "constant"];

/// Encoded targets of every sample.
pub fn encoded_targets(samples: &[Sample], rule: TargetRule) -> Result<Vec<Vec<f64>>> {
    samples
        .iter()
        .map(|s| {
            let t = targets::targets(&s.curve, &s.ranges, rule)
                .map_err(|e| Error::input(format!("{}: {e}", s.name)))?;
            Ok(targets::encode(&t, &s.ranges, rule))
        })
        .collect()
}

/// Fits the estimator `kind` on `samples`.
pub fn fit(kind: &str, samples: &[Sample], opts: &FitOptions) -> Result<Estimator> {
    let xs: Vec<Vec<f64>> = samples.iter().map(|s| s.descriptor.clone()).collect();
    let ys = encoded_targets(samples, opts.rule)?;
    match kind {
        "mlp" => Ok(Estimator::Mlp(mlp::train(&xs, &ys, &opts.mlp)?)),
        "linear" => Estimator::fit_linear(&xs, &ys, opts.ridge),
        "constant" => Estimator::fit_constant(&ys),
        _ => Err(Error::input(format!("unknown estimator {kind:?}"))),
    }
}

/// One held-out prediction.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct LooRow {
    /// Held-out mesh.
    pub name: String,
    /// Estimator kind.
    pub kind: String,
    /// Target counts, ascending.
    pub target: Vec<usize>,
    /// Predicted counts, ascending.
    pub predicted: Vec<usize>,
    /// Envelope error at the targets.
    pub target_error: Vec<f64>,
    /// Envelope error at the predictions.
    pub predicted_error: Vec<f64>,
}

/// Averages over the held-out meshes for one estimator.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct LooSummary {
    /// Estimator kind.
    pub kind: String,
    /// Mean |predicted − target| in faces.
    pub mean_abs_faces: f64,
    /// Mean |Δu|: the face error as a fraction of the sub-range width.
    pub mean_abs_u: f64,
    /// Mean |ln(error at prediction / error at target)| (errors floored at
    /// [`ERROR_FLOOR`]).
    pub mean_abs_log_error: f64,
    /// Mean of (error at prediction − error at target) / error at target (positive:
    /// the predictions were coarser than the targets on average).
    pub mean_error_excess: f64,
    /// Mean (predicted − target) faces (positive: more faces than needed).
    pub mean_face_bias: f64,
}

/// Leave-one-out comparison of every estimator kind.
pub fn leave_one_out(
    samples: &[Sample],
    opts: &FitOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<(Vec<LooRow>, Vec<LooSummary>)> {
    if samples.len() < 3 {
        return Err(Error::input(
            "leave-one-out needs at least 3 training meshes",
        ));
    }
    let mut rows = Vec::new();
    for i in 0..samples.len() {
        progress(i, samples.len());
        let rest: Vec<Sample> = samples
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(_, s)| s.clone())
            .collect();
        let held = &samples[i];
        let target = targets::targets(&held.curve, &held.ranges, opts.rule)?;
        for kind in KINDS {
            let est = fit(kind, &rest, opts)?;
            let u = est.predict(&held.descriptor)?;
            let predicted = targets::decode(&u, &held.ranges, opts.rule);
            rows.push(LooRow {
                name: held.name.clone(),
                kind: kind.to_string(),
                target_error: target.iter().map(|&f| held.curve.envelope_at(f)).collect(),
                predicted_error: predicted
                    .iter()
                    .map(|&f| held.curve.envelope_at(f))
                    .collect(),
                target: target.clone(),
                predicted,
            });
        }
    }
    let summaries = KINDS
        .iter()
        .map(|&kind| summarise(kind, &rows, samples, opts.rule))
        .collect();
    Ok((rows, summaries))
}

fn summarise(kind: &str, rows: &[LooRow], samples: &[Sample], rule: TargetRule) -> LooSummary {
    let mut n = 0.0;
    let (mut af, mut au, mut le, mut ex, mut bias) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for r in rows.iter().filter(|r| r.kind == kind) {
        let s = samples.iter().find(|s| s.name == r.name).unwrap();
        let ut = targets::encode(&r.target, &s.ranges, rule);
        let up = targets::encode(&r.predicted, &s.ranges, rule);
        for k in 0..r.target.len() {
            let d = r.predicted[k] as f64 - r.target[k] as f64;
            af += d.abs();
            bias += d;
            au += (up[k] - ut[k]).abs();
            // Errors under a millionth of the diagonal (f32 rounding of the
            // coordinates is ~1e-7) count as that: planar parts simplify exactly, and a
            // zero would make the ratios meaningless.
            let (et, ep) = (
                r.target_error[k].max(ERROR_FLOOR),
                r.predicted_error[k].max(ERROR_FLOOR),
            );
            le += (ep / et).ln().abs();
            ex += (ep - et) / et;
            n += 1.0;
        }
    }
    let n = if n > 0.0 { n } else { 1.0 };
    LooSummary {
        kind: kind.to_string(),
        mean_abs_faces: af / n,
        mean_abs_u: au / n,
        mean_abs_log_error: le / n,
        mean_error_excess: ex / n,
        mean_face_bias: bias / n,
    }
}
