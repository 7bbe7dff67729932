//! Heat kernel signature maxima (HKS).
//!
//! Reference: J. Sun, M. Ovsjanikov, L. Guibas, "A concise and provably informative
//! multi-scale signature based on heat diffusion", SGP 2009; the time grid as in Sun's
//! code (reproduced in `calc_HKS.m` of the Elastic2D3D tools). METHOD §3.6.
//!
//! Outline:
//! 1. the lowest `eigenpairs` pairs of W φ = λ A φ (cotangent stiffness, lumped mass;
//!    [`super::surface::spectrum`]: sparse Cholesky of W − σA and block Lanczos);
//! 2. the heat kernel signature k_t(v, v) = Σ_j e^{−λ_j t} φ_j(v)², leaving out the
//!    zero eigenvalues (the constants of each component, which add a constant);
//! 3. Sun's time range is t_min = 4 ln 10 / λ_max … t_max = 4 ln 10 / λ_2; the
//!    detection uses one large time t_d = `time_fraction` · t_max (default 1/10: at
//!    t_max itself the signature is almost flat; the paper's exact time is not
//!    given — reconstruction);
//! 4. feature points: the vertices whose k_{t_d}(v, v) beats every vertex of their
//!    `rings`-ring (default 2, as in the paper), ties by index.
//!
//! The detection's [`Detection::field`] is k_{t_d} rescaled to [0, 1]. Eigenvalues and
//! times live in the normalised frame, so nothing depends on the mesh's scale or
//! orientation.

use super::ms::{positive, strongest};
use super::surface::{laplace_spectrum, SpectrumOptions, Surface};
use super::{Detection, Detector};
use crate::{Error, Mesh, Result};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Options of [`HksDetector`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HksOptions {
    /// Number of eigenpairs (default 100; Sun et al. used 300, the large detection
    /// time needs only the low ones).
    pub eigenpairs: usize,
    /// Detection time as a fraction of t_max = 4 ln 10 / λ_2 (default 0.1).
    pub time_fraction: f64,
    /// Ring size of the local-maximum test (default 2, Sun et al.).
    pub rings: usize,
    /// At most this many points, the largest signatures (default none).
    pub max_points: Option<usize>,
}

impl Default for HksOptions {
    fn default() -> Self {
        HksOptions {
            eigenpairs: 100,
            time_fraction: 0.1,
            rings: 2,
            max_points: None,
        }
    }
}

/// The heat kernel signature detector.
#[derive(Debug, Clone, Default)]
pub struct HksDetector {
    /// Its options.
    pub options: HksOptions,
}

impl HksDetector {
    /// A detector with the given options.
    pub fn new(options: HksOptions) -> HksDetector {
        HksDetector { options }
    }
}

impl Detector for HksDetector {
    fn name(&self) -> &str {
        "hks"
    }

    fn detect(&self, mesh: &Mesh) -> Result<Detection> {
        let start = Instant::now();
        let o = &self.options;
        positive("hks", "time_fraction", o.time_fraction)?;
        if o.eigenpairs < 2 {
            return Err(Error::input("hks: at least 2 eigenpairs are needed"));
        }
        let surf = Surface::new(mesh)?;
        let t_prep = start.elapsed().as_secs_f64();
        let sp = laplace_spectrum(&surf, o.eigenpairs, &SpectrumOptions::default())?;
        let t_eig = start.elapsed().as_secs_f64();
        let top = sp.values.last().copied().unwrap_or(0.0).abs();
        let nonzero: Vec<usize> = (0..sp.values.len())
            .filter(|&j| sp.values[j] > 1e-8 * top.max(f64::MIN_POSITIVE))
            .collect();
        let Some(&first) = nonzero.first() else {
            return Err(Error::input(
                "hks: the surface has no non-constant eigenfunction",
            ));
        };
        let ln10 = std::f64::consts::LN_10;
        let t_max = 4.0 * ln10 / sp.values[first];
        let t = o.time_fraction * t_max;
        let mut k = vec![0.0; surf.slot_count()];
        for &j in &nonzero {
            let w = (-sp.values[j] * t).exp();
            for (kv, phi) in k.iter_mut().zip(&sp.vectors[j]) {
                *kv += w * phi * phi;
            }
        }
        let cand = surf.local_maxima(&k, o.rings, |_| true);
        let vertices = strongest(cand, &k, o.max_points);
        let params = serde_json::json!({
            "eigenpairs": sp.values.len(),
            "time_fraction": o.time_fraction,
            "rings": o.rings,
            "max_points": o.max_points,
            "lambda_2": sp.values[first],
            "lambda_max": top,
            "time": t,
            "lanczos_basis": sp.basis,
            "converged": sp.converged,
            "extent": surf.extent,
        });
        let mut d = Detection::with_vertices("hks", params, mesh, vertices);
        d.field = surf.field(&k);
        d.seconds = start.elapsed().as_secs_f64();
        d.stages = vec![
            ("surface".to_string(), t_prep),
            ("eigenpairs".to_string(), t_eig - t_prep),
            ("signature".to_string(), d.seconds - t_eig),
        ];
        Ok(d)
    }
}
