//! Salient points (SP).
//!
//! Reference: U. Castellani, M. Cristani, S. Fantoni, V. Murino, "Sparse points
//! matching by combining 3D mesh saliency with statistical descriptors", Computer
//! Graphics Forum 27(2) (Eurographics 2008). METHOD §3.2.
//!
//! Outline:
//! 1. (the paper first decimates the mesh; here the detector runs on the input mesh
//!    itself — reconstruction, see below);
//! 2. the positions are Gaussian-filtered at scales σ_i (the weighted mean position
//!    g(v, σ) over the ball of radius 2σ, [`Surface::gaussian_averages`]) and the
//!    difference of Gaussians F_i(v) = g(v, σ_i) − g(v, 2σ_i) is taken;
//! 3. the scalar saliency of scale i is its displacement along the normal,
//!    |n(v) · F_i(v)|;
//! 4. adaptive inhibition: in each map a vertex keeps its value only if it exceeds 85 %
//!    of the (Gaussian-weighted, σ_i) mean of its neighbourhood, otherwise 0; the maps
//!    are summed;
//! 5. salient points: vertices whose summed value beats their 1-ring (ties by index)
//!    and is above 30 % of the global maximum.
//!
//! Reconstruction: the scales could not be checked against the paper (METHOD: σ_i =
//! 1…6 ε with ε ≈ 0.1 % of the diagonal, uncertain); at 0.1 % the finest scales fall
//! below the edge length of the benchmark's meshes, so ε defaults to 0.3 % of the
//! extent (Lee et al.'s value), and the decimation step is left out (it would only
//! coarsen the mesh further). The summed map is [`Detection::field`].

use super::ms::{positive, rescale};
use super::surface::Surface;
use super::{Detection, Detector};
use crate::geom::{dot, sub};
use crate::{Error, Mesh, Result};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Options of [`SpDetector`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SpOptions {
    /// Base scale ε as a fraction of the extent (default 0.003; reconstruction).
    pub epsilon: f64,
    /// Scale multipliers σ_i = m·ε (default 1 … 6).
    pub scales: Vec<f64>,
    /// Inhibition: a vertex keeps its value when above this share of its
    /// neighbourhood's mean (default 0.85, Castellani et al.).
    pub inhibition: f64,
    /// Salient points are above this share of the maximum (default 0.3, Castellani et
    /// al.).
    pub threshold: f64,
}

impl Default for SpOptions {
    fn default() -> Self {
        SpOptions {
            epsilon: 0.003,
            scales: vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
            inhibition: 0.85,
            threshold: 0.3,
        }
    }
}

/// The salient points detector.
#[derive(Debug, Clone, Default)]
pub struct SpDetector {
    /// Its options.
    pub options: SpOptions,
}

impl SpDetector {
    /// A detector with the given options.
    pub fn new(options: SpOptions) -> SpDetector {
        SpDetector { options }
    }

    /// The summed, inhibited saliency map per weld id.
    pub fn saliency(&self, surf: &Surface) -> Result<Vec<f64>> {
        let o = &self.options;
        positive("sp", "epsilon", o.epsilon)?;
        if o.scales.is_empty() {
            return Err(Error::input("sp: at least one scale is needed"));
        }
        for &m in &o.scales {
            positive("sp", "a scale", m)?;
        }
        let mut sig: Vec<f64> = Vec::new();
        for &m in &o.scales {
            for f in [1.0, 2.0] {
                let s = f * m * o.epsilon;
                if !sig.contains(&s) {
                    sig.push(s);
                }
            }
        }
        let at = |s: f64| sig.iter().position(|&x| x == s).expect("listed");
        let index = surf.ball_index();
        let g = surf.gaussian_averages(&index, &surf.pos, None, &sig);
        let normals = surf.vertex_normals();
        let n = surf.slot_count();
        let mut total = vec![0.0; n];
        for &m in &o.scales {
            let s = m * o.epsilon;
            let (a, b) = (&g[at(s)], &g[at(2.0 * s)]);
            let mut map: Vec<f64> = (0..n)
                .map(|v| dot(normals[v], sub(a[v], b[v])).abs())
                .collect();
            rescale(surf, &mut map);
            let local = &surf.gaussian_average_scalar(&index, &map, &[s])[0];
            for &v in &surf.vertices {
                let x = map[v as usize];
                if x > o.inhibition * local[v as usize] {
                    total[v as usize] += x;
                }
            }
        }
        Ok(total)
    }
}

impl Detector for SpDetector {
    fn name(&self) -> &str {
        "sp"
    }

    fn detect(&self, mesh: &Mesh) -> Result<Detection> {
        let start = Instant::now();
        let o = &self.options;
        for (what, x) in [("inhibition", o.inhibition), ("threshold", o.threshold)] {
            if !(x.is_finite() && x >= 0.0) {
                return Err(Error::input(format!("sp: {what} must be ≥ 0, got {x}")));
            }
        }
        let surf = Surface::new(mesh)?;
        let s = self.saliency(&surf)?;
        let top = surf
            .vertices
            .iter()
            .map(|&v| s[v as usize])
            .fold(0.0f64, f64::max);
        let floor = o.threshold * top;
        let vertices = surf.local_maxima(&s, 1, |v| s[v as usize] > floor && s[v as usize] > 0.0);
        let params = serde_json::json!({
            "epsilon": o.epsilon,
            "scales": o.scales,
            "inhibition": o.inhibition,
            "threshold": o.threshold,
            "extent": surf.extent,
        });
        let mut d = Detection::with_vertices("sp", params, mesh, vertices);
        d.field = surf.field(&s);
        d.seconds = start.elapsed().as_secs_f64();
        Ok(d)
    }
}
