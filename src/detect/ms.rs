//! Mesh saliency (MS).
//!
//! Reference: C. H. Lee, A. Varshney, D. W. Jacobs, "Mesh saliency", ACM SIGGRAPH 2005;
//! the scale constants as in the authors' MATLAB port (`sal.m`: ε = 0.3 % of the
//! diagonal, σ_i = 2ε … 6ε). METHOD §3.1.
//!
//! Outline:
//! 1. mean curvature H(v) per vertex (the paper uses Taubin's estimator; here the
//!    cotangent mean-curvature normal, [`Surface::mean_curvature`] — a documented
//!    substitute);
//! 2. Gaussian-weighted averages G(v, σ) of H over the Euclidean ball of radius 2σ
//!    ([`Surface::gaussian_averages`]);
//! 3. per scale, S_i(v) = |G(v, σ_i) − G(v, 2σ_i)|;
//! 4. the paper's non-linear suppression: S_i is rescaled to [0, 1] and multiplied by
//!    (M_i − m̄_i)², M_i its maximum (1) and m̄_i the mean of its other local maxima
//!    (1-ring maxima, the global one left out), so maps with one strong peak count
//!    more than maps with many similar ones;
//! 5. saliency S = Σ_i S_i; this is the detection's [`Detection::field`] (rescaled to
//!    [0, 1]);
//! 6. interest points (the benchmark's rule is not published; reconstruction): the
//!    vertices whose S is a strict maximum over their `rings`-ring (ties by index) and
//!    at least `threshold` × mean(S), at most `max_points` of them, most salient first.
//!
//! All scales are fractions of the surface extent ([`super::surface`]), so the result
//! does not depend on the mesh's scale, placement or orientation.

use super::surface::Surface;
use super::{Detection, Detector};
use crate::{Error, Mesh, Result};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Options of [`MsDetector`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MsOptions {
    /// Base scale ε as a fraction of the extent (default 0.003, Lee et al.).
    pub epsilon: f64,
    /// Scale multipliers: σ_i = m·ε (default 2, 3, 4, 5, 6, Lee et al.).
    pub scales: Vec<f64>,
    /// Ring size of the local-maximum test for interest points (default 1;
    /// reconstruction).
    pub rings: usize,
    /// Interest points need S ≥ threshold · mean(S) (default 1; reconstruction).
    pub threshold: f64,
    /// At most this many interest points, the most salient (default none).
    pub max_points: Option<usize>,
}

impl Default for MsOptions {
    fn default() -> Self {
        MsOptions {
            epsilon: 0.003,
            scales: vec![2.0, 3.0, 4.0, 5.0, 6.0],
            rings: 1,
            threshold: 1.0,
            max_points: None,
        }
    }
}

/// The mesh saliency detector.
#[derive(Debug, Clone, Default)]
pub struct MsDetector {
    /// Its options.
    pub options: MsOptions,
}

/// Rescales `s` over `surf.vertices` to [0, 1] (in place); false when it is constant.
pub(crate) fn rescale(surf: &Surface, s: &mut [f64]) -> bool {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &v in &surf.vertices {
        lo = lo.min(s[v as usize]);
        hi = hi.max(s[v as usize]);
    }
    let span = hi - lo;
    if !(span > 0.0 && span.is_finite()) {
        s.iter_mut().for_each(|x| *x = 0.0);
        return false;
    }
    for &v in &surf.vertices {
        s[v as usize] = (s[v as usize] - lo) / span;
    }
    true
}

/// Sorts `cand` by decreasing `value` (ties by index), keeps at most `max`, and
/// returns them ascending.
pub(crate) fn strongest(mut cand: Vec<u32>, value: &[f64], max: Option<usize>) -> Vec<u32> {
    if let Some(m) = max {
        cand.sort_by(|&a, &b| {
            value[b as usize]
                .total_cmp(&value[a as usize])
                .then(a.cmp(&b))
        });
        cand.truncate(m);
        cand.sort_unstable();
    }
    cand
}

/// Checks a scale parameter: finite and positive.
pub(crate) fn positive(name: &str, what: &str, x: f64) -> Result<()> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(Error::input(format!(
            "{name}: {what} must be positive, got {x}"
        )))
    }
}

impl MsDetector {
    /// A detector with the given options.
    pub fn new(options: MsOptions) -> MsDetector {
        MsDetector { options }
    }

    /// The saliency S per weld id (before the final rescaling), for the surface.
    pub fn saliency(&self, surf: &Surface) -> Result<Vec<f64>> {
        let o = &self.options;
        positive("ms", "epsilon", o.epsilon)?;
        if o.scales.is_empty() {
            return Err(Error::input("ms: at least one scale is needed"));
        }
        for &m in &o.scales {
            positive("ms", "a scale", m)?;
        }
        let h = surf.mean_curvature();
        // Every σ_i and 2σ_i, distinct, in one pass.
        let mut sig: Vec<f64> = Vec::new();
        for &m in &o.scales {
            for f in [1.0, 2.0] {
                let s = f * m * o.epsilon;
                if !sig.contains(&s) {
                    sig.push(s);
                }
            }
        }
        let index = surf.ball_index();
        let g = surf.gaussian_average_scalar(&index, &h, &sig);
        let at = |s: f64| sig.iter().position(|&x| x == s).expect("listed");
        let n = surf.slot_count();
        let mut total = vec![0.0; n];
        for &m in &o.scales {
            let (a, b) = (&g[at(m * o.epsilon)], &g[at(2.0 * m * o.epsilon)]);
            let mut s: Vec<f64> = (0..n).map(|v| (a[v] - b[v]).abs()).collect();
            if !rescale(surf, &mut s) {
                continue;
            }
            // Mean of the local maxima other than the global one (value 1).
            let maxima = surf.local_maxima(&s, 1, |_| true);
            let mut top = None;
            for &v in &maxima {
                if top.is_none_or(|t: u32| s[v as usize] > s[t as usize]) {
                    top = Some(v);
                }
            }
            let others: Vec<f64> = maxima
                .iter()
                .filter(|&&v| Some(v) != top)
                .map(|&v| s[v as usize])
                .collect();
            let mbar = if others.is_empty() {
                0.0
            } else {
                others.iter().sum::<f64>() / others.len() as f64
            };
            let w = (1.0 - mbar).powi(2);
            for &v in &surf.vertices {
                total[v as usize] += w * s[v as usize];
            }
        }
        Ok(total)
    }
}

impl Detector for MsDetector {
    fn name(&self) -> &str {
        "ms"
    }

    fn detect(&self, mesh: &Mesh) -> Result<Detection> {
        let start = Instant::now();
        let o = &self.options;
        if !(o.threshold.is_finite() && o.threshold >= 0.0) {
            return Err(Error::input(format!(
                "ms: threshold must be a finite number ≥ 0, got {}",
                o.threshold
            )));
        }
        let surf = Surface::new(mesh)?;
        let t_prep = start.elapsed().as_secs_f64();
        let s = self.saliency(&surf)?;
        let t_sal = start.elapsed().as_secs_f64();
        let mean = surf.vertices.iter().map(|&v| s[v as usize]).sum::<f64>()
            / surf.vertices.len().max(1) as f64;
        let floor = o.threshold * mean;
        let cand = surf.local_maxima(&s, o.rings, |v| {
            s[v as usize] >= floor && s[v as usize] > 0.0
        });
        let vertices = strongest(cand, &s, o.max_points);
        let params = serde_json::json!({
            "epsilon": o.epsilon,
            "scales": o.scales,
            "rings": o.rings,
            "threshold": o.threshold,
            "max_points": o.max_points,
            "extent": surf.extent,
        });
        let mut d = Detection::with_vertices("ms", params, mesh, vertices);
        d.field = surf.field(&s);
        d.seconds = start.elapsed().as_secs_f64();
        d.stages = vec![
            ("surface".to_string(), t_prep),
            ("saliency".to_string(), t_sal - t_prep),
            ("maxima".to_string(), d.seconds - t_sal),
        ];
        Ok(d)
    }
}
