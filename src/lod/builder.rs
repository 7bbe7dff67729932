//! Building an LOD set: detection once, one fine-to-coarse simplification pass with
//! nested frozen sets, Metro error of every level against the original.
//!
//! Reference: Cretu & Payeur §III.D (levels between 1500 faces and F/2, ring size by
//! face count); METHOD §6. Outline:
//! 1. detect interest points once (the neural gas by default, or any detector of
//!    [`crate::detect`] through [`DetectorSpec`]);
//! 2. vertex rings R_0 ⊆ R_1 ⊆ … around them once; F_n (faces touching R_{n−1}) for
//!    every ring size is read off the same ring depths, so F_1 ⊆ F_2 ⊆ F_3;
//! 3. face counts: given, or predicted from the mesh descriptor by a [`Predictor`];
//!    ring sizes: given, or the paper's rule, lowered for a level whose frozen set would
//!    take more than [`MAX_FROZEN_SHARE`] of its face budget (otherwise the budget
//!    cannot be met);
//! 4. one [`Simplifier`] frozen with LOD0's F_n runs to LOD0's count; after each
//!    snapshot the faces of F_{n_i} \ F_{n_{i+1}} are released and the run continues to
//!    the next, coarser count. Each level is therefore a simplification of the finer
//!    one (a nested chain), and the frozen faces of level i are untouched since the
//!    input;
//! 5. Metro of each level against the original with one [`Reference`] (one BVH of the
//!    original, built while the interest points are detected) and one set of the
//!    original's samples ([`crate::metro::ForwardSamples`]) for all levels. Each level is measured
//!    in a rayon task as soon as it is snapshotted, while the simplifier continues to
//!    the next level on the calling thread; Metro's results do not depend on threads,
//!    so the numbers are those of a sequential run;
//! 6. screen-coverage switch points from the measured error ([`screen_coverage`]).
//!
//! Metro samples: by default area-uniform stratified face samples only
//! ([`MetroSampling::Uniform`], [`DEFAULT_METRO_SAMPLES`] per direction), which give
//! mean and RMS within about 1 % of a dense run at a fraction of Metro's own cost; the
//! maximum of any sampling is a lower bound of the true one, and this one's is lower
//! than a dense run's (BENCHMARKS.md, "Whole `densify lod`").

use super::descriptor::{self, Interest};
use super::importance::{self, WeightOptions, WeightSource};
use super::levels::{self, FaceRange, LevelSpec};
use super::predictor::{FaceSource, Predictor};
use crate::detect::{Detection, DetectorSpec, LearnedOptions, NgOptions};
use crate::mesh::{vertex_rings, Topology};
use crate::metro::{MetroOptions, MetroReport, Reference};
use crate::simplify::{Simplified, Simplifier, SimplifyOptions};
use crate::{Error, Mesh, Result};
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// A level's frozen set may take at most this share of its face budget; larger rings
/// are lowered until it fits. With more, the free part is crushed to make room (on a
/// 10k-face textured bunny whose ring-2 set is two thirds of LOD0's budget, the mean
/// error of LOD0 was ten times that of ring 1), and since the levels form one chain
/// the coarser levels inherit the damage.
pub const MAX_FROZEN_SHARE: f64 = 0.5;

/// Default Metro samples per direction and level (with [`MetroSampling::Uniform`]).
/// On the kitten (106k faces) and the bunny (69k faces), 50 000 stratified samples per
/// direction put every level's mean and RMS within 0.6 % of a 3-million-sample run, at
/// a quarter of the queries the earlier default made (100 000 with Metro's
/// vertex/edge-heavy mix: 200k–400k queries per level, its mean up to 17 % above the
/// area average). The maximum is a lower bound, 5–35 % below the dense run's there.
/// BENCHMARKS.md has the table.
pub const DEFAULT_METRO_SAMPLES: u64 = 50_000;

pub use crate::metro::MetroSampling;

/// How an LOD set keeps the surface around the interest points.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case")]
pub enum Preserve {
    /// Plain quadric simplification: the interest points play no part.
    None,
    /// The paper's method: the faces of the n-ring around each interest point are
    /// frozen and come out bit-identical (ring sizes from [`LodOptions::rings`]).
    Freeze,
    /// Importance-weighted quadrics ([`super::importance`]): the quadrics of the
    /// vertices near the interest points are scaled up, so detail there is removed
    /// later, and nothing is frozen.
    Weight(WeightOptions),
}

impl Default for Preserve {
    /// Importance-weighted quadrics with the default [`WeightOptions`].
    fn default() -> Self {
        Preserve::Weight(WeightOptions::default())
    }
}

impl Preserve {
    /// The mode's name (`none`, `freeze`, `weight`).
    pub fn name(&self) -> &'static str {
        match self {
            Preserve::None => "none",
            Preserve::Freeze => "freeze",
            Preserve::Weight(_) => "weight",
        }
    }
}

/// Settings of [`build`].
#[derive(Debug, Clone)]
pub struct LodOptions {
    /// Number of levels when counts are predicted (default 4).
    pub levels: usize,
    /// Explicit face counts, finest first (default: predicted).
    pub faces: Option<Vec<usize>>,
    /// Explicit ring sizes: one for all levels or one per level (default: the paper's
    /// rule).
    pub rings: Option<Vec<usize>>,
    /// The interest-point detector (default: the learned detector with
    /// [`LearnedOptions::default`]; the paper's neural gas is
    /// `NgOptions::default().into()`).
    pub detector: DetectorSpec,
    /// Interest points given by the caller (e.g. [`Detection::from_vertices`] or
    /// another detector's result), used instead of running the detector. Default:
    /// none (detect).
    pub detection: Option<Detection>,
    /// How the surface around the interest points is kept (default: importance-weighted
    /// quadrics, [`Preserve::default`]; the paper's method is [`Preserve::Freeze`]).
    pub preserve: Preserve,
    /// Simplifier settings; the target is set per level.
    pub simplify: SimplifyOptions,
    /// Metro samples per direction (default [`DEFAULT_METRO_SAMPLES`]; `None` = Metro's
    /// own 10 × the larger face count).
    pub metro_samples: Option<u64>,
    /// Where Metro's samples go (default [`MetroSampling::Uniform`]).
    pub metro_sampling: MetroSampling,
    /// Screen-coverage rule: switch to a level when its error covers at most this
    /// many pixels (default 1)…
    pub pixel_error: f64,
    /// …on a screen this many pixels high (default 1080).
    pub screen_height: f64,
}

impl Default for LodOptions {
    fn default() -> Self {
        LodOptions {
            levels: 4,
            faces: None,
            rings: None,
            detector: DetectorSpec::Learned(LearnedOptions::default()),
            detection: None,
            preserve: Preserve::default(),
            simplify: SimplifyOptions::default(),
            metro_samples: Some(DEFAULT_METRO_SAMPLES),
            metro_sampling: MetroSampling::default(),
            pixel_error: 1.0,
            screen_height: 1080.0,
        }
    }
}

/// One built level.
#[derive(Debug, Clone)]
pub struct Level {
    /// Face count asked for and ring used.
    pub spec: LevelSpec,
    /// The ring the rules asked for before the budget check lowered it.
    pub ring_requested: usize,
    /// The simplified mesh and its bookkeeping (face origins, frozen flags).
    pub result: Simplified,
    /// Number of frozen input faces (|F_n|) for this level.
    pub frozen_faces: usize,
    /// Metro error of this level against the original.
    pub error: MetroReport,
    /// Screen-height fraction below which the viewer switches to the next level.
    pub screen_coverage: f64,
    /// Seconds spent simplifying to this level (from the previous one).
    pub simplify_seconds: f64,
    /// Seconds spent measuring this level (in the background, overlapping the
    /// simplification of the next levels).
    pub metro_seconds: f64,
}

/// Seconds per stage. Metro runs alongside the simplification (and the original's
/// Metro index alongside detection), so the stages add up to more than `total`.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct Timings {
    /// Interest-point detection.
    pub detect: f64,
    /// Descriptor and prediction.
    pub predict: f64,
    /// Simplification, all levels.
    pub simplify: f64,
    /// Metro, all levels (sum of the levels' measuring times).
    pub metro: f64,
    /// Time spent waiting for Metro after the last level was simplified (the part of
    /// Metro not hidden behind the simplification).
    pub metro_wait: f64,
    /// Everything.
    pub total: f64,
}

/// A built LOD set, finest level first.
#[derive(Debug, Clone)]
pub struct LodSet {
    /// The levels, LOD0 first.
    pub levels: Vec<Level>,
    /// The interest points used.
    pub detection: Detection,
    /// Where the face counts came from.
    pub face_source: FaceSource,
    /// The level range of the input.
    pub range: FaceRange,
    /// Time per stage.
    pub timings: Timings,
}

/// Stages reported to the progress callback.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stage {
    /// Detecting interest points.
    Detect,
    /// Simplifying towards level `level`; `done` in [0, 1] within the whole pass.
    Simplify {
        /// Level being built.
        level: usize,
        /// Fraction of the collapses of the whole pass done.
        done: f64,
    },
    /// Level `level` was snapshotted and its measurement started (it runs in the
    /// background while the next levels are simplified).
    Measure {
        /// Level being measured.
        level: usize,
    },
    /// Every level is built and measured; returning false here still cancels, so a
    /// caller that writes the set afterwards writes nothing.
    Done,
}

/// Builds the LOD set of `mesh`. `predictor` is used when no face counts are given.
/// `progress` is called at stage changes and during simplification; returning false
/// cancels with [`Error::Cancelled`].
pub fn build(
    mesh: &Mesh,
    opts: &LodOptions,
    predictor: &Predictor,
    progress: &mut dyn FnMut(Stage) -> bool,
) -> Result<LodSet> {
    let t0 = Instant::now();
    if let Some(f) = crate::mesh::no_faces(mesh) {
        return Err(Error::input(f.to_string()));
    }
    let input_faces = mesh.face_count();
    let range = levels::level_range(input_faces)?;
    if opts.levels == 0 {
        return Err(Error::input("at least one level is needed"));
    }
    if let Some(f) = &opts.faces {
        // Fail on a bad request before the expensive steps.
        levels::specs(f, opts.rings.as_deref(), input_faces)?;
    }
    // 1. Detection; meanwhile the topology, the original's Metro index and its
    // samples are built on the other core.
    if !progress(Stage::Detect) {
        return Err(Error::Cancelled);
    }
    let (metro_sampling, face_sampling) = opts.metro_sampling.options();
    let metro_opts = MetroOptions {
        samples: opts.metro_samples,
        sampling: metro_sampling,
        face_sampling,
        ..MetroOptions::default()
    };
    let ((detection, detect_seconds), (topo, reference)) = rayon::join(
        || {
            let td = Instant::now();
            let d = match &opts.detection {
                Some(d) => check_given(mesh, d).map(|()| d.clone()),
                None => opts.detector.build().detect(mesh),
            };
            (d, td.elapsed().as_secs_f64())
        },
        || {
            let topo = Topology::build(mesh);
            let reference = topo.as_ref().ok().map(|_| {
                // Every level queries the original with about `target` backward samples.
                let target = opts.metro_samples.unwrap_or(10 * input_faces as u64);
                let queries =
                    target.saturating_mul(opts.faces.as_ref().map_or(opts.levels, Vec::len) as u64);
                Reference::for_queries(mesh, queries).map(|r| {
                    let target = r.target_samples(mesh, &metro_opts);
                    let samples = r.forward_samples(target, metro_sampling, face_sampling);
                    (r, samples)
                })
            });
            (topo, reference)
        },
    );
    let topo = topo?;
    let detection = detection?;
    let (reference, forward_samples) = reference.expect("built with the topology")?;

    // 2. Ring depths once (R_0..R_{max−1}).
    let max_ring = 4usize.max(opts.rings.iter().flatten().copied().max().unwrap_or(0));
    let depth = vertex_rings(
        &topo,
        &mesh.weld,
        &detection.vertices,
        max_ring.saturating_sub(1),
    )?;
    let face_ring = min_face_ring(&topo, &depth);
    let frozen_count = |n: usize| face_ring.iter().filter(|&&r| r < n as u32).count();

    // 3. Face counts and rings.
    let tp = Instant::now();
    let (faces, face_source) = match &opts.faces {
        Some(f) => (f.clone(), FaceSource::Given),
        None => {
            let k = levels::fitting_levels(range, opts.levels);
            // The predictor was trained on neural gas detections: a detector without
            // a node map is normalised by the gas's default node count.
            let nodes = if detection.nodes.is_empty() {
                NgOptions::default().nodes
            } else {
                detection.nodes.len()
            };
            let interest = Interest {
                vertices: &detection.vertices,
                nodes,
            };
            let d = descriptor::describe(mesh, &topo, Some(interest))?;
            predictor.predict(&d, range, k)?
        }
    };
    let predict_seconds = tp.elapsed().as_secs_f64();
    let mut specs = levels::specs(&faces, opts.rings.as_deref(), input_faces)?;
    if opts.preserve != Preserve::Freeze {
        for s in &mut specs {
            s.ring = 0;
        }
    }
    let requested: Vec<usize> = specs.iter().map(|s| s.ring).collect();
    let mut cap = usize::MAX;
    for s in &mut specs {
        s.ring = s.ring.min(cap);
        while s.ring > 0 && frozen_count(s.ring) as f64 > MAX_FROZEN_SHARE * s.faces as f64 {
            s.ring -= 1;
        }
        cap = s.ring;
    }
    for (s, r) in specs.iter().zip(&requested) {
        if s.ring != *r {
            log::info!(
                "level of {} faces: ring {} lowered to {} (frozen set over {:.0} % of the budget)",
                s.faces,
                r,
                s.ring,
                100.0 * MAX_FROZEN_SHARE
            );
        }
    }

    // 4. One simplification pass, fine to coarse.
    let frozen0: Vec<bool> = face_ring
        .iter()
        .map(|&r| r < specs[0].ring as u32)
        .collect();
    let weights = match opts.preserve {
        Preserve::Weight(w) => {
            w.check()?;
            if w.source == WeightSource::Field && !detection.field.is_empty() {
                importance::weights(&detection.field, w.strength, w.sharpen)
            } else {
                let field = importance::field(mesh, &detection.points, w.radius)?;
                importance::weights(&field, w.strength, 1.0)
            }
        }
        Preserve::None | Preserve::Freeze => Vec::new(),
    };
    let mut simp = Simplifier::weighted(mesh, Some(&topo), &frozen0, &weights, &opts.simplify)?;
    let total_collapse = (input_faces - specs.last().unwrap().faces.min(input_faces)).max(1) as f64;
    // Per level: the Metro result and its seconds, filled in by the background task.
    type Measured = Mutex<Option<(Result<MetroReport>, f64)>>;
    let measured: Vec<Measured> = specs.iter().map(|_| Mutex::new(None)).collect();
    let stop = AtomicBool::new(false);
    let measure = |i: usize, level: &Simplified| {
        if stop.load(Ordering::Relaxed) {
            return;
        }
        let tm = Instant::now();
        let e = reference.compare_using(&level.mesh, &forward_samples, &metro_opts);
        *measured[i].lock().unwrap_or_else(|p| p.into_inner()) =
            Some((e, tm.elapsed().as_secs_f64()));
    };
    let chain = rayon::in_place_scope(|scope| {
        let mut chain: Vec<(Arc<Simplified>, f64)> = Vec::with_capacity(specs.len());
        let mut run = || -> Result<()> {
            for (i, spec) in specs.iter().enumerate() {
                let ts = Instant::now();
                let mut cancelled = false;
                simp.run_to(spec.faces, &mut |p| {
                    let done = (input_faces - p.faces.min(input_faces)) as f64 / total_collapse;
                    cancelled = !progress(Stage::Simplify { level: i, done });
                    !cancelled
                })?;
                let result = Arc::new(simp.snapshot());
                let simplify_seconds = ts.elapsed().as_secs_f64();
                if let Some(next) = specs.get(i + 1) {
                    let release: Vec<u32> = (0..input_faces as u32)
                        .filter(|&f| {
                            let r = face_ring[f as usize];
                            r < spec.ring as u32 && r >= next.ring as u32
                        })
                        .collect();
                    simp.unfreeze(&release)?;
                }
                if !progress(Stage::Measure { level: i }) {
                    return Err(Error::Cancelled);
                }
                let level = Arc::clone(&result);
                let measure = &measure;
                scope.spawn(move |_| measure(i, &level));
                chain.push((result, simplify_seconds));
            }
            Ok(())
        };
        let outcome = run();
        if outcome.is_err() {
            // Measurements not started yet are skipped; the scope waits for the rest.
            stop.store(true, Ordering::Relaxed);
        }
        let tw = Instant::now();
        (outcome.map(|()| chain), tw)
    });
    let (chain, metro_wait) = match chain {
        (Ok(chain), tw) => (chain, tw.elapsed().as_secs_f64()),
        (Err(e), _) => return Err(e),
    };
    let mut built: Vec<Level> = Vec::with_capacity(specs.len());
    let (mut simplify_total, mut metro_total) = (0.0, 0.0);
    for (i, ((result, simplify_seconds), slot)) in chain.into_iter().zip(measured).enumerate() {
        let (error, metro_seconds) = slot
            .into_inner()
            .unwrap_or_else(|p| p.into_inner())
            .expect("every level was measured");
        let error = error?;
        let result = Arc::try_unwrap(result).expect("measurements are done");
        simplify_total += simplify_seconds;
        metro_total += metro_seconds;
        let spec = specs[i];
        built.push(Level {
            spec,
            ring_requested: requested[i],
            frozen_faces: frozen_count(spec.ring),
            result,
            error,
            screen_coverage: 0.0,
            simplify_seconds,
            metro_seconds,
        });
    }

    // 5. Switch points.
    let errs: Vec<f64> = built.iter().map(|l| l.error.relative.hausdorff).collect();
    for (l, c) in built
        .iter_mut()
        .zip(screen_coverage(&errs, opts.pixel_error, opts.screen_height))
    {
        l.screen_coverage = c;
    }
    if !progress(Stage::Done) {
        return Err(Error::Cancelled);
    }
    Ok(LodSet {
        levels: built,
        detection,
        face_source,
        range,
        timings: Timings {
            detect: detect_seconds,
            predict: predict_seconds,
            simplify: simplify_total,
            metro: metro_total,
            metro_wait,
            total: t0.elapsed().as_secs_f64(),
        },
    })
}

/// Refuses a given detection that does not fit `mesh`.
fn check_given(mesh: &Mesh, d: &Detection) -> Result<()> {
    let n = mesh.positions.len();
    if let Some(&v) = d.vertices.iter().find(|&&v| v as usize >= n) {
        return Err(Error::input(format!(
            "interest vertex {v} is out of range: the mesh has {n} vertices"
        )));
    }
    if !d.field.is_empty() && d.field.len() != n {
        return Err(Error::input(format!(
            "importance field has {} values for {n} vertices",
            d.field.len()
        )));
    }
    Ok(())
}

/// For every face, the smallest ring depth among its vertices (`u32::MAX` when none
/// is within the computed rings): the face is in F_n exactly when this is below n.
pub fn min_face_ring(topo: &Topology, depth: &[Option<u32>]) -> Vec<u32> {
    topo.faces
        .iter()
        .map(|f| {
            f.iter()
                .filter_map(|&v| depth[v as usize])
                .min()
                .unwrap_or(u32::MAX)
        })
        .collect()
}

/// Screen-coverage switch points from relative errors (finest first).
///
/// An object whose bounding-box diagonal spans a fraction c of a screen H pixels high
/// shows an error of e·diag as e·c·H pixels. Level i+1 is good enough once that is at
/// most `pixel_error`, i.e. for c ≤ pixel_error / (e_{i+1}·H): that is level i's
/// switch point. The last level's value is 0 (never culled). Values are clamped to
/// [0, 1] and made non-increasing.
pub fn screen_coverage(rel_errors: &[f64], pixel_error: f64, screen_height: f64) -> Vec<f64> {
    let k = rel_errors.len();
    let mut out = vec![0.0; k];
    for i in 0..k.saturating_sub(1) {
        let e = rel_errors[i + 1];
        out[i] = if e > 0.0 {
            (pixel_error / (e * screen_height)).min(1.0)
        } else {
            1.0
        };
    }
    for i in 1..k {
        out[i] = out[i].min(out[i - 1]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coverage_from_errors() {
        // e = 1/1080 of the diagonal covers one pixel at full screen height: switch at 1.
        let c = screen_coverage(&[0.0001, 1.0 / 1080.0, 0.01, 0.02], 1.0, 1080.0);
        assert_eq!(c[0], 1.0);
        assert!((c[1] - 1.0 / 10.8).abs() < 1e-15);
        assert!((c[2] - 1.0 / 21.6).abs() < 1e-15);
        assert_eq!(c[3], 0.0);
        // Non-monotone errors still give non-increasing switch points.
        let c = screen_coverage(&[0.0, 0.02, 0.01, 0.03], 1.0, 100.0);
        assert_eq!(c, vec![0.5, 0.5, 1.0 / 3.0, 0.0]);
    }
}
