//! Training targets: which face count each level should have, read off a mesh's
//! error curve (METHOD §6.2–6.3).
//!
//! The paper's rule, "the resolution with the lowest error within each sub-range",
//! is ill-posed: simplification error falls with face count, so on a monotone curve
//! it always returns the top of the sub-range (a fixed function of F that needs no
//! learning), and on a noisy curve it jumps on noise. It is kept as
//! [`TargetRule::Literal`]; the default trades error against faces.
//!
//! All rules except `Literal` work on the monotone envelope ê(f) = min_{g ≤ f} e(g),
//! "the best error reachable with at most f faces":
//! - [`TargetRule::EtaOptimal`] (default, η = 0.05): in sub-range I_k, the fewest
//!   faces whose ê is within (1 + η) of the best ê in I_k;
//! - [`TargetRule::Knee`]: Kneedle on (log f, log ê) normalised to [0, 1]² inside I_k —
//!   the point farthest below the chord joining the range's end points; ties go to
//!   the smaller f; falls back to η-optimal when the largest gap is under 0.02;
//! - [`TargetRule::LogLadder`]: global thresholds τ_k = e_hi^{1−k/K}·e_lo^{k/K} between
//!   e_hi = ê(lowest f) and e_lo = ê(highest f); f_k = fewest faces with ê ≤ τ_k.
//!
//! Every rule returns strictly increasing counts (one per sub-range, ascending).
//! Targets are encoded for the network as u_k ∈ [0, 1], the position of f_k inside
//! its sub-range (inside the whole range for `LogLadder`).

use super::levels::{make_strictly_decreasing, range_of, round_even, FaceRange};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Error at a set of face counts: one simplification run, measured at snapshots.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ErrorCurve {
    /// Face counts, strictly increasing.
    pub faces: Vec<usize>,
    /// Error (e.g. relative forward mean Metro error) at each face count.
    pub error: Vec<f64>,
}

impl ErrorCurve {
    /// A curve from points in any order.
    pub fn new(mut points: Vec<(usize, f64)>) -> Result<ErrorCurve> {
        if points.is_empty() {
            return Err(Error::input("error curve has no points"));
        }
        if points.iter().any(|p| !p.1.is_finite() || p.1 < 0.0) {
            return Err(Error::input(
                "error curve has a negative or non-finite error",
            ));
        }
        points.sort_by_key(|p| p.0);
        if points.windows(2).any(|w| w[0].0 == w[1].0) {
            return Err(Error::input("error curve has two points at one face count"));
        }
        Ok(ErrorCurve {
            faces: points.iter().map(|p| p.0).collect(),
            error: points.iter().map(|p| p.1).collect(),
        })
    }

    /// The monotone envelope ê(f) = min over g ≤ f of e(g), at each point.
    pub fn envelope(&self) -> Vec<f64> {
        let mut best = f64::INFINITY;
        self.error
            .iter()
            .map(|&e| {
                best = best.min(e);
                best
            })
            .collect()
    }

    /// ê at any face count: the envelope at the largest curve point ≤ f (the error a
    /// level of f faces is guaranteed not to exceed, as far as the curve knows);
    /// below the first point, the first point's value.
    pub fn envelope_at(&self, f: usize) -> f64 {
        let env = self.envelope();
        match self.faces.iter().rposition(|&g| g <= f) {
            Some(i) => env[i],
            None => env[0],
        }
    }
}

/// How training targets are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "rule")]
pub enum TargetRule {
    /// Fewest faces within (1 + η) of the sub-range's best error (default η = 0.05).
    EtaOptimal {
        /// Tolerance η.
        eta: f64,
    },
    /// Knee of the log-log curve per sub-range.
    Knee,
    /// Equal steps in log error over the whole range.
    LogLadder,
    /// The paper's literal rule: the lowest raw error in each sub-range.
    Literal,
}

impl Default for TargetRule {
    fn default() -> Self {
        TargetRule::EtaOptimal { eta: 0.05 }
    }
}

impl TargetRule {
    /// Parses `eta`, `eta:0.1`, `knee`, `ladder`, `literal`.
    pub fn parse(s: &str) -> Result<TargetRule> {
        match s {
            "eta" => Ok(TargetRule::default()),
            "knee" => Ok(TargetRule::Knee),
            "ladder" => Ok(TargetRule::LogLadder),
            "literal" => Ok(TargetRule::Literal),
            _ => match s.strip_prefix("eta:").map(str::parse::<f64>) {
                Some(Ok(eta)) if eta >= 0.0 => Ok(TargetRule::EtaOptimal { eta }),
                _ => Err(Error::input(format!(
                    "unknown target rule {s:?} (use eta, eta:VALUE, knee, ladder or literal)"
                ))),
            },
        }
    }

    /// Whether targets are positions inside sub-ranges (true) or inside the whole
    /// range (false, `LogLadder`).
    pub fn per_range(&self) -> bool {
        !matches!(self, TargetRule::LogLadder)
    }
}

/// Target face counts, one per sub-range, ascending (coarsest first).
pub fn targets(curve: &ErrorCurve, ranges: &[FaceRange], rule: TargetRule) -> Result<Vec<usize>> {
    let env = curve.envelope();
    // Curve points of each sub-range.
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); ranges.len()];
    for (i, &f) in curve.faces.iter().enumerate() {
        if let Some(k) = range_of(ranges, f) {
            members[k].push(i);
        }
    }
    if let Some(k) = members.iter().position(|m| m.is_empty()) {
        return Err(Error::input(format!(
            "error curve has no point in sub-range {}..{}",
            ranges[k].lo, ranges[k].hi
        )));
    }
    let out = match rule {
        TargetRule::EtaOptimal { eta } => members
            .iter()
            .map(|m| curve.faces[eta_optimal(m, &env, eta)])
            .collect(),
        TargetRule::Knee => members
            .iter()
            .map(|m| {
                curve.faces
                    [knee(m, &curve.faces, &env).unwrap_or_else(|| eta_optimal(m, &env, 0.05))]
            })
            .collect(),
        TargetRule::Literal => members
            .iter()
            .map(|m| {
                // Lowest raw error; ties to the smaller count.
                let best = m
                    .iter()
                    .copied()
                    .min_by(|&a, &b| curve.error[a].total_cmp(&curve.error[b]).then(a.cmp(&b)))
                    .unwrap();
                curve.faces[best]
            })
            .collect(),
        TargetRule::LogLadder => ladder(curve, &env, &members)?,
    };
    Ok(out)
}

fn eta_optimal(members: &[usize], env: &[f64], eta: f64) -> usize {
    let best = members
        .iter()
        .map(|&i| env[i])
        .fold(f64::INFINITY, f64::min);
    *members
        .iter()
        .find(|&&i| env[i] <= (1.0 + eta) * best)
        .expect("the minimum itself qualifies")
}

fn knee(members: &[usize], faces: &[usize], env: &[f64]) -> Option<usize> {
    if members.len() < 3 {
        return None;
    }
    let (first, last) = (members[0], *members.last().unwrap());
    let floor = env.iter().cloned().fold(f64::INFINITY, f64::min).max(0.0);
    let floor = if floor > 0.0 { floor } else { 1e-12 };
    let le = |i: usize| env[i].max(floor * 1e-3).ln();
    let (x0, x1) = ((faces[first] as f64).ln(), (faces[last] as f64).ln());
    let (y_hi, y_lo) = (le(first), le(last));
    if y_hi - y_lo <= 0.0 || x1 <= x0 {
        return None;
    }
    let mut best: Option<(usize, f64)> = None;
    for &i in members {
        let x = ((faces[i] as f64).ln() - x0) / (x1 - x0);
        let y = (le(i) - y_lo) / (y_hi - y_lo);
        let gap = (1.0 - x) - y;
        if best.is_none_or(|(_, g)| gap > g) {
            best = Some((i, gap));
        }
    }
    best.filter(|&(_, g)| g >= 0.02).map(|(i, _)| i)
}

fn ladder(curve: &ErrorCurve, env: &[f64], members: &[Vec<usize>]) -> Result<Vec<usize>> {
    let k = members.len();
    let lo_i = members[0][0];
    let hi_i = *members[k - 1].last().unwrap();
    let pts: Vec<usize> = (lo_i..=hi_i).collect();
    let (e_hi, e_lo) = (env[lo_i].max(1e-300), env[hi_i].max(1e-300));
    let mut idx: Vec<usize> = (1..=k)
        .map(|j| {
            let t = j as f64 / k as f64;
            let tau = e_hi.powf(1.0 - t) * e_lo.powf(t);
            // Relative slack so that τ_K = e_lo is met by e_lo itself despite rounding.
            *pts.iter()
                .find(|&&i| env[i] <= tau * (1.0 + 1e-12))
                .unwrap_or(&hi_i)
        })
        .collect();
    // Make the indices strictly increasing within [lo_i, hi_i], moving up first and
    // then down from the top if the top was overrun.
    for j in 1..k {
        if idx[j] <= idx[j - 1] {
            idx[j] = idx[j - 1] + 1;
        }
    }
    if idx[k - 1] > hi_i {
        if hi_i + 1 < lo_i + k {
            return Err(Error::input("error curve has fewer points than levels"));
        }
        idx[k - 1] = hi_i;
        for j in (0..k - 1).rev() {
            if idx[j] >= idx[j + 1] {
                idx[j] = idx[j + 1] - 1;
            }
        }
    }
    Ok(idx.iter().map(|&i| curve.faces[i]).collect())
}

/// Encodes ascending targets as positions u_k ∈ [0, 1] for the network.
pub fn encode(targets: &[usize], ranges: &[FaceRange], rule: TargetRule) -> Vec<f64> {
    let whole = whole(ranges);
    targets
        .iter()
        .enumerate()
        .map(|(k, &f)| {
            let r = if rule.per_range() { ranges[k] } else { whole };
            if r.width() == 0 {
                0.0
            } else {
                ((f as f64 - r.lo as f64) / r.width() as f64).clamp(0.0, 1.0)
            }
        })
        .collect()
}

/// Decodes network outputs into face counts, ascending, strictly increasing, even
/// where the range allows.
pub fn decode(u: &[f64], ranges: &[FaceRange], rule: TargetRule) -> Vec<usize> {
    let whole = whole(ranges);
    let mut f: Vec<usize> = u
        .iter()
        .enumerate()
        .map(|(k, &u)| {
            let r = if rule.per_range() { ranges[k] } else { whole };
            round_even(r.lo as f64 + u.clamp(0.0, 1.0) * r.width() as f64).clamp(r.lo, r.hi)
        })
        .collect();
    f.reverse();
    make_strictly_decreasing(&mut f, whole);
    f.reverse();
    f
}

fn whole(ranges: &[FaceRange]) -> FaceRange {
    FaceRange {
        lo: ranges.first().map_or(0, |r| r.lo),
        hi: ranges.last().map_or(0, |r| r.hi),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve(p: &[(usize, f64)]) -> ErrorCurve {
        ErrorCurve::new(p.to_vec()).unwrap()
    }

    const ONE: [FaceRange; 1] = [FaceRange { lo: 1500, hi: 3500 }];

    #[test]
    fn envelope_is_the_running_minimum() {
        let c = curve(&[
            (3000, 0.9),
            (1500, 10.0),
            (2000, 5.0),
            (3500, 1.0),
            (2500, 1.04),
        ]);
        assert_eq!(c.faces, vec![1500, 2000, 2500, 3000, 3500]);
        assert_eq!(c.envelope(), vec![10.0, 5.0, 1.04, 0.9, 0.9]);
        assert_eq!(c.envelope_at(3400), 0.9);
        assert_eq!(c.envelope_at(2400), 5.0);
        assert_eq!(c.envelope_at(100), 10.0);
    }

    #[test]
    fn eta_optimal_takes_the_cheapest_near_best_point() {
        // Best 1.0; 1.05·1.0 admits 1.04 at 2500 but not 5.0 at 2000.
        let c = curve(&[
            (1500, 10.0),
            (2000, 5.0),
            (2500, 1.04),
            (3000, 1.02),
            (3500, 1.0),
        ]);
        assert_eq!(
            targets(&c, &ONE, TargetRule::default()).unwrap(),
            vec![2500]
        );
        // η = 0.01 only admits 1.0 itself... and 1.02 is 2 % off: 3500.
        let r = TargetRule::EtaOptimal { eta: 0.01 };
        assert_eq!(targets(&c, &ONE, r).unwrap(), vec![3500]);
        // A noisy dip: envelope min 0.9 at 3000, 0.945 threshold excludes 1.04.
        let c = curve(&[
            (1500, 10.0),
            (2000, 5.0),
            (2500, 1.04),
            (3000, 0.9),
            (3500, 1.0),
        ]);
        assert_eq!(
            targets(&c, &ONE, TargetRule::default()).unwrap(),
            vec![3000]
        );
    }

    #[test]
    fn literal_rule_degenerates_to_the_top_of_each_range() {
        let ranges = [
            FaceRange { lo: 1000, hi: 2000 },
            FaceRange { lo: 2000, hi: 4000 },
        ];
        let c = curve(&[
            (1000, 9.0),
            (1500, 3.0),
            (2000, 2.0),
            (3000, 1.1),
            (4000, 1.0),
        ]);
        assert_eq!(
            targets(&c, &ranges, TargetRule::Literal).unwrap(),
            vec![2000, 4000]
        );
        // η-optimal on the same curve: range 0 best 2.0 → 2000 (3.0 is 50 % off);
        // range 1 best 1.0, 1.1 is 10 % off → 4000 as well; with η = 0.1 → 3000.
        let eta = TargetRule::EtaOptimal { eta: 0.1 };
        assert_eq!(targets(&c, &ranges, eta).unwrap(), vec![2000, 3000]);
    }

    #[test]
    fn knee_finds_the_bend_of_the_log_log_curve() {
        // Log-spaced counts: x = 0, 1/3, 2/3, 1. ln ê = 10·y with y = 1, 0.2, 0.1, 0:
        // gaps (1 − x) − y = 0, 0.467, 0.233, 0 → knee at 2000.
        let r = [FaceRange { lo: 1000, hi: 8000 }];
        let e = |y: f64| (10.0 * y).exp();
        let c = curve(&[
            (1000, e(1.0)),
            (2000, e(0.2)),
            (4000, e(0.1)),
            (8000, e(0.0)),
        ]);
        assert_eq!(targets(&c, &r, TargetRule::Knee).unwrap(), vec![2000]);
        // A straight log-log line has no knee: falls back to η-optimal (8000 here,
        // since nothing else is within 5 % of the best).
        let c = curve(&[
            (1000, e(1.0)),
            (2000, e(2.0 / 3.0)),
            (4000, e(1.0 / 3.0)),
            (8000, e(0.0)),
        ]);
        assert_eq!(targets(&c, &r, TargetRule::Knee).unwrap(), vec![8000]);
    }

    #[test]
    fn log_ladder_spaces_levels_in_log_error() {
        // e_hi = 100, e_lo = 1, K = 2: τ = 10, 1.
        let ranges = [
            FaceRange { lo: 1000, hi: 2000 },
            FaceRange { lo: 2000, hi: 4000 },
        ];
        let c = curve(&[
            (1000, 100.0),
            (1500, 20.0),
            (2000, 9.0),
            (3000, 2.0),
            (4000, 1.0),
        ]);
        assert_eq!(
            targets(&c, &ranges, TargetRule::LogLadder).unwrap(),
            vec![2000, 4000]
        );
        // A flat curve puts every threshold at the first point; strictness spreads them.
        let c = curve(&[
            (1000, 1.0),
            (1500, 1.0),
            (2000, 1.0),
            (3000, 1.0),
            (4000, 1.0),
        ]);
        assert_eq!(
            targets(&c, &ranges, TargetRule::LogLadder).unwrap(),
            vec![1000, 1500]
        );
    }

    #[test]
    fn empty_sub_range_is_an_error() {
        let ranges = [
            FaceRange { lo: 1000, hi: 2000 },
            FaceRange { lo: 2000, hi: 4000 },
        ];
        let c = curve(&[(1000, 2.0), (1500, 1.0)]);
        assert!(targets(&c, &ranges, TargetRule::default()).is_err());
    }

    #[test]
    fn encode_and_decode_are_inverse_on_even_counts() {
        let ranges = [
            FaceRange { lo: 1000, hi: 2000 },
            FaceRange { lo: 2000, hi: 4000 },
        ];
        for rule in [TargetRule::default(), TargetRule::LogLadder] {
            let t = vec![1250, 3500];
            let u = encode(&t, &ranges, rule);
            assert_eq!(decode(&u, &ranges, rule), t);
        }
        assert_eq!(
            encode(&[1250, 3500], &ranges, TargetRule::Knee),
            vec![0.25, 0.75]
        );
        // Outputs at the shared end point are pushed apart.
        let f = decode(&[1.0, 0.0], &ranges, TargetRule::default());
        assert_eq!(f, vec![2000, 2002]);
    }

    #[test]
    fn rules_parse() {
        assert_eq!(
            TargetRule::parse("eta:0.1").unwrap(),
            TargetRule::EtaOptimal { eta: 0.1 }
        );
        assert_eq!(TargetRule::parse("knee").unwrap(), TargetRule::Knee);
        assert!(TargetRule::parse("best").is_err());
    }
}
