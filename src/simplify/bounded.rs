//! Error-bounded simplification: the coarsest result whose measured error stays within a
//! bound.
//!
//! References: the error is Metro's (Cignoni, Rocchini, Scopigno, "Metro: measuring error
//! on simplified surfaces", 1998), sampled in both directions and relative to the
//! input's bounding-box diagonal; the search relies on the collapse order of
//! [`Simplifier`] not depending on the target, so one chain passes through every face
//! count.
//!
//! 1. The input's Metro index and forward samples are built once.
//! 2. Coarse pass: one chain, measured at F·(3/4)^k faces down to the floor (the face
//!    budget of the options); it stops at the first count whose error exceeds the bound.
//!    Each snapshot is measured on another thread while the chain goes on to the next
//!    count (one probe ahead; only measured probes decide).
//! 3. Fine pass: a second chain, run unmeasured to the last count within the bound, then
//!    measured at [`FINE_STEPS`] geometrically spaced counts towards the first count
//!    beyond it; the last count within the bound is the result.
//!
//! The error is not strictly monotone in the face count, so the result is the coarsest
//! *measured* count within the bound, found to within (3/4)^(1/8) ≈ 3.5 % of its faces;
//! the error of the result itself is measured, never assumed. Cost: two simplifications
//! plus about log(F / result)/log(4/3) + 8 Metro comparisons.

use super::{Simplified, Simplifier, SimplifyOptions};
use crate::metro::{MetroOptions, MetroReport, MetroSampling, Reference};
use crate::{Error, Mesh, Result};
use serde::Serialize;

/// Ratio between two face counts of the coarse pass.
const COARSE_STEP: f64 = 0.75;
/// Measured counts of the fine pass between the last good and the first bad count.
pub const FINE_STEPS: usize = 8;

/// Which statistic of the Metro error is bounded.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ErrorStat {
    /// Mean distance, the larger of the two directions (the default: stable under
    /// sampling).
    #[default]
    Mean,
    /// Root mean square distance, the larger of the two directions.
    Rms,
    /// Hausdorff distance (the larger maximum), measured with Metro's sample mix
    /// (see [`metro_options`]), which includes every vertex and points along every
    /// edge: there the farthest points of a simplification lie. On the bunny, bounds
    /// of 0.2 % and 0.5 % read the same under a Metro run with 14× the samples.
    Max,
}

impl ErrorStat {
    /// Parses `mean`, `rms` or `max`.
    pub fn parse(s: &str) -> Result<ErrorStat> {
        match s.to_ascii_lowercase().as_str() {
            "mean" => Ok(ErrorStat::Mean),
            "rms" => Ok(ErrorStat::Rms),
            "max" => Ok(ErrorStat::Max),
            _ => Err(Error::input(format!(
                "unknown error statistic {s:?} (use mean, rms or max)"
            ))),
        }
    }

    /// This statistic of a report, relative to the input's bounding-box diagonal.
    pub fn of(self, r: &MetroReport) -> f64 {
        let (f, b) = (&r.relative.forward, &r.relative.backward);
        match self {
            ErrorStat::Mean => f.mean.max(b.mean),
            ErrorStat::Rms => f.rms.max(b.rms),
            ErrorStat::Max => r.relative.hausdorff,
        }
    }
}

/// Samples per direction of [`metro_options`] when none are given.
pub const DEFAULT_METRO_SAMPLES: u64 = 50_000;

/// The Metro settings the bound is measured with by default: `samples` (0:
/// [`DEFAULT_METRO_SAMPLES`]) face samples per direction, area-uniform and stratified
/// for the mean and RMS (the LOD builder's default: unbiased at any count), and Metro's
/// own mix for the maximum (every vertex and points along every edge besides lattice
/// face points: the farthest points of a simplification sit on its vertices and edges,
/// which face samples alone miss).
pub fn metro_options(samples: u64, stat: ErrorStat) -> MetroOptions {
    let (sampling, face_sampling) = match stat {
        ErrorStat::Mean | ErrorStat::Rms => MetroSampling::Uniform,
        ErrorStat::Max => MetroSampling::Metro,
    }
    .options();
    MetroOptions {
        samples: Some(if samples == 0 {
            DEFAULT_METRO_SAMPLES
        } else {
            samples
        }),
        sampling,
        face_sampling,
        ..MetroOptions::default()
    }
}

/// The result of [`simplify_within_error`].
#[derive(Debug, Clone)]
pub struct Bounded {
    /// The coarsest measured result within the bound (the input itself, unchanged,
    /// when even the first measured count exceeds it).
    pub simplified: Simplified,
    /// Its Metro report (`None` for the unchanged input, whose error is zero).
    pub report: Option<MetroReport>,
    /// The bounded statistic of `simplified`, relative to the diagonal.
    pub error: f64,
    /// Every measured (faces, error) pair, in the order measured.
    pub probes: Vec<(usize, f64)>,
}

/// Simplifies `mesh` to the fewest faces (measured, see the module docs) whose error
/// `stat` stays at most `max_error` (relative to the bounding-box diagonal), and never
/// below the face budget of `opts` (0 for no floor). `metro` sets the sampling.
pub fn simplify_within_error(
    mesh: &Mesh,
    frozen_faces: &[bool],
    opts: &SimplifyOptions,
    max_error: f64,
    stat: ErrorStat,
    metro: &MetroOptions,
) -> Result<Bounded> {
    simplify_within_error_with_progress(
        mesh,
        frozen_faces,
        opts,
        max_error,
        stat,
        metro,
        &mut |_| true,
    )
}

/// [`simplify_within_error`] with a progress callback: it gets the fraction done, from 0
/// to 1 and never decreasing (the coarse pass counts as the first 80 %), and returning
/// `false` cancels with [`Error::Cancelled`].
pub fn simplify_within_error_with_progress(
    mesh: &Mesh,
    frozen_faces: &[bool],
    opts: &SimplifyOptions,
    max_error: f64,
    stat: ErrorStat,
    metro: &MetroOptions,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Bounded> {
    if !(max_error.is_finite() && max_error >= 0.0) {
        return Err(Error::input(format!(
            "maximum error {max_error} must be a finite number ≥ 0"
        )));
    }
    let input = mesh.faces.len();
    let floor = opts.target_faces(input);
    let mut simp = Simplifier::new(mesh, frozen_faces, opts)?;
    let reference = Reference::for_queries(mesh, 32 * metro.samples.unwrap_or(input as u64))?;
    let samples = reference.forward_samples(
        reference.target_samples(mesh, metro),
        metro.sampling,
        metro.face_sampling,
    );
    let mut probes = Vec::new();
    let span = input.saturating_sub(floor).max(1) as f64;
    let mut done = 0.0f64;
    // Runs `simp` down to `faces` and takes a snapshot; `None` when it cannot get
    // below the faces it already has. `share(faces)` maps a face count to the fraction
    // done.
    let mut advance = |simp: &mut Simplifier,
                       faces: usize,
                       share: &dyn Fn(usize) -> f64|
     -> Result<Option<Simplified>> {
        let before = simp.face_count();
        simp.run_to(faces, &mut |p| {
            done = done.max(share(p.faces));
            progress(done)
        })?;
        done = done.max(share(simp.face_count()));
        if !progress(done) {
            return Err(Error::Cancelled);
        }
        Ok((simp.face_count() < before).then(|| simp.snapshot()))
    };
    let measure = |s: &Simplified| -> Result<(MetroReport, f64)> {
        let r = reference.compare_using(&s.mesh, &samples, metro)?;
        let e = stat.of(&r);
        Ok((r, e))
    };
    let coarse = |f: usize| 0.8 * input.saturating_sub(f) as f64 / span;
    let step = |faces: usize| ((faces as f64 * COARSE_STEP) as usize).max(floor);
    // 2. Coarse pass, one probe ahead: while a snapshot is measured on another thread,
    // the chain goes on to the next count. Only measured probes decide, so the result
    // does not depend on the timing.
    let mut good: Option<Measured> = None;
    let mut bad: Option<usize> = None;
    let mut current = if input > floor {
        advance(&mut simp, step(input), &coarse)?
    } else {
        None
    };
    while let Some(s) = current.take() {
        let slot = std::sync::Mutex::new(None);
        let following = rayon::in_place_scope(|scope| {
            let (s, slot, measure) = (&s, &slot, &measure);
            scope.spawn(move |_| {
                let m = measure(s);
                *slot.lock().unwrap_or_else(|p| p.into_inner()) = Some(m);
            });
            if s.faces_out > floor {
                advance(&mut simp, step(s.faces_out), &coarse)
            } else {
                Ok(None)
            }
        })?;
        let measured = slot.into_inner().unwrap_or_else(|p| p.into_inner());
        let (r, e) = measured.ok_or_else(|| Error::input("a Metro probe did not run"))??;
        probes.push((s.faces_out, e));
        if e > max_error {
            bad = Some(s.faces_out);
            break;
        }
        good = Some((s, r, e));
        current = following;
    }
    // 3. Fine pass between the last good count (or the input) and the first bad one.
    if let Some(bad) = bad {
        let from = good.as_ref().map_or(input, |g| g.0.faces_out);
        let mut simp = Simplifier::new(mesh, frozen_faces, opts)?;
        advance(&mut simp, from, &|_| 0.8)?;
        let ratio = bad as f64 / from as f64;
        for j in 1..FINE_STEPS {
            let fine = move |_: usize| 0.8 + 0.2 * j as f64 / FINE_STEPS as f64;
            let faces = ((from as f64 * ratio.powf(j as f64 / FINE_STEPS as f64)) as usize)
                .clamp(bad + 1, from.saturating_sub(1).max(bad + 1));
            if faces >= simp.face_count() {
                continue;
            }
            let Some(s) = advance(&mut simp, faces, &fine)? else {
                break;
            };
            let (r, e) = measure(&s)?;
            probes.push((s.faces_out, e));
            if e > max_error {
                break;
            }
            good = Some((s, r, e));
        }
    }
    Ok(match good {
        Some((simplified, report, error)) => Bounded {
            simplified,
            report: Some(report),
            error,
            probes,
        },
        None => {
            // Nothing measured within the bound: the input, unchanged.
            let mut simplified = Simplifier::new(mesh, frozen_faces, opts)?.snapshot();
            // Its budget is what it has: the bound asked for no fewer faces.
            simplified.target = simplified.faces_out;
            simplified.target_reached = true;
            simplified.reason = None;
            Bounded {
                simplified,
                report: None,
                error: 0.0,
                probes,
            }
        }
    })
}

/// A measured snapshot: the result, its report and the bounded statistic.
type Measured = (Simplified, MetroReport, f64);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;

    fn options() -> MetroOptions {
        metro_options(20_000, ErrorStat::Mean)
    }

    #[test]
    fn the_result_is_within_the_bound_and_coarser_for_a_looser_bound() {
        let mesh = shapes::icosphere(4, 1.0);
        let opts = SimplifyOptions::default().faces(0);
        let mut last_faces = usize::MAX;
        let mut last_error = -1.0;
        for bound in [0.0005, 0.002, 0.008] {
            let b = simplify_within_error(&mesh, &[], &opts, bound, ErrorStat::Mean, &options())
                .unwrap();
            assert!(b.error <= bound, "{} > {bound}", b.error);
            // The reported error is the measured one of the result.
            let r = b.report.as_ref().unwrap();
            assert_eq!(ErrorStat::Mean.of(r), b.error);
            assert_eq!(b.simplified.faces_out, b.simplified.mesh.faces.len());
            assert!(b.probes.contains(&(b.simplified.faces_out, b.error)));
            // Some measured count just beyond the result exceeds the bound.
            assert!(b
                .probes
                .iter()
                .any(|&(f, e)| f < b.simplified.faces_out && e > bound));
            assert!(b.simplified.faces_out < last_faces, "{bound}");
            assert!(b.error >= last_error);
            last_faces = b.simplified.faces_out;
            last_error = b.error;
        }
        assert!(last_faces < mesh.faces.len() / 4);
    }

    #[test]
    fn the_budget_is_a_floor_and_a_zero_bound_keeps_the_input() {
        let mesh = shapes::icosphere(3, 1.0);
        let n = mesh.faces.len();
        let opts = SimplifyOptions::default().faces(n / 2);
        let b = simplify_within_error(&mesh, &[], &opts, 1.0, ErrorStat::Max, &options()).unwrap();
        assert!(b.simplified.faces_out >= n / 2 - 2 && b.simplified.faces_out <= n / 2);
        // A sphere has no flat part: any collapse moves the surface, so 0 keeps all.
        let b = simplify_within_error(
            &mesh,
            &[],
            &SimplifyOptions::default().faces(0),
            0.0,
            ErrorStat::Mean,
            &options(),
        )
        .unwrap();
        assert_eq!(b.simplified.faces_out, n);
        assert!(b.report.is_none() && b.error == 0.0);
        assert!(b.simplified.target_reached && b.simplified.target == n);
        assert!(
            simplify_within_error(&mesh, &[], &opts, f64::NAN, ErrorStat::Mean, &options())
                .is_err()
        );
    }

    #[test]
    fn a_max_bound_holds_under_denser_sampling() {
        // Face samples alone read the bunny's maximum up to a quarter low; the mix with
        // vertices and edges finds it.
        let mesh = crate::sample::bunny();
        let opts = SimplifyOptions::default().faces(0);
        let m = metro_options(20_000, ErrorStat::Max);
        let b = simplify_within_error(&mesh, &[], &opts, 0.004, ErrorStat::Max, &m).unwrap();
        assert!(b.error <= 0.004 && b.simplified.faces_out < mesh.faces.len() / 10);
        let dense = MetroOptions {
            samples: Some(400_000),
            ..MetroOptions::default()
        };
        let r = crate::metro::metro(&mesh, &b.simplified.mesh, &dense).unwrap();
        assert!(
            r.relative.hausdorff <= 0.004 * 1.01,
            "{}",
            r.relative.hausdorff
        );
    }

    #[test]
    fn runs_repeat_exactly_on_any_thread_count() {
        let mesh = shapes::icosphere(4, 1.0);
        let opts = SimplifyOptions::default().faces(0);
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| {
                    simplify_within_error(&mesh, &[], &opts, 0.002, ErrorStat::Mean, &options())
                        .unwrap()
                })
        };
        let (a, b, c) = (run(1), run(2), run(2));
        for x in [&b, &c] {
            assert_eq!(x.probes, a.probes);
            assert_eq!(x.simplified.mesh.positions, a.simplified.mesh.positions);
            assert_eq!(x.simplified.mesh.faces, a.simplified.mesh.faces);
        }
    }

    #[test]
    fn progress_never_decreases_and_cancels() {
        let mesh = shapes::icosphere(4, 1.0);
        let opts = SimplifyOptions::default().faces(0);
        let mut seen = Vec::new();
        let b = simplify_within_error_with_progress(
            &mesh,
            &[],
            &opts,
            0.002,
            ErrorStat::Mean,
            &options(),
            &mut |f| {
                seen.push(f);
                true
            },
        )
        .unwrap();
        assert!(b.error <= 0.002);
        assert!(seen.windows(2).all(|w| w[0] <= w[1]), "{seen:?}");
        assert!(seen.iter().all(|f| (0.0..=1.0).contains(f)));
        assert!(seen.len() > 3);
        let mut calls = 0;
        let r = simplify_within_error_with_progress(
            &mesh,
            &[],
            &opts,
            0.002,
            ErrorStat::Mean,
            &options(),
            &mut |_| {
                calls += 1;
                calls < 3
            },
        );
        assert!(matches!(r, Err(Error::Cancelled)), "{r:?}");
    }
}
