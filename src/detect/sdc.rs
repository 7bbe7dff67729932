//! Scale-dependent corners (SDC).
//!
//! Reference: J. Novatnack, K. Nishino, "Scale-dependent 3D geometric features", ICCV
//! 2007. The original parameterises the surface on a plane, builds a normal map with a
//! distortion map, filters the normal map with distortion-corrected Gaussians at several
//! scales and detects corners with a Harris-type operator on the normal map's
//! derivatives, maxima over space and scale. METHOD §3.5.
//!
//! **This is a reconstruction on the mesh itself** (no parameterisation, so closed
//! meshes need not be cut open; the paper's code is not available):
//! 1. scales σ_s = s·ε, s = 1 … `scales`, ε = 0.5 % of the extent;
//! 2. the geometric scale space: n_σ(v) = normalise(Σ_u a_u e^{−‖u−v‖²/(2σ²)} n(u)) over
//!    the Euclidean ball of radius 3σ (a_u the vertex areas; the paper's geodesic
//!    Gaussian is approximated by the Euclidean one);
//! 3. per face, the gradient of each component of the interpolated n_σ; the
//!    face's tensor G = Σ_c ∇n_c ∇n_cᵀ (the normal map's structure tensor written in 3D,
//!    free of any tangent frame), averaged to vertices by area, then integrated with a
//!    Gaussian of scale 1.5σ (radius 3·1.5σ);
//! 4. in the tangent plane of n_σ(v), S = TᵀGT (2 × 2), the scale-normalised corner
//!    response R_σ(v) = σ⁴ (det S − 0.04 (tr S)²);
//! 5. corners: vertices whose R_σ is positive, beats their 1-ring at that scale (ties
//!    by index), is at least R of the same vertex at the neighbouring scales, and at least
//!    `threshold` × the largest response over all scales; the union over scales.

use super::ms::positive;
use super::surface::{MassKind, Surface};
use super::{Detection, Detector};
use crate::geom::{cross, dot, norm, sub, unit};
use crate::{Error, Mesh, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Options of [`SdcDetector`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SdcOptions {
    /// Base scale ε as a fraction of the extent (default 0.005; reconstruction).
    pub epsilon: f64,
    /// Number of scales σ_s = s·ε (default 5; reconstruction).
    pub scales: usize,
    /// Harris constant (default 0.04).
    pub k: f64,
    /// Corners need R ≥ threshold · max R (default 0.01; reconstruction).
    pub threshold: f64,
}

impl Default for SdcOptions {
    fn default() -> Self {
        SdcOptions {
            epsilon: 0.005,
            scales: 5,
            k: 0.04,
            threshold: 0.01,
        }
    }
}

/// The scale-dependent corner detector.
#[derive(Debug, Clone, Default)]
pub struct SdcDetector {
    /// Its options.
    pub options: SdcOptions,
}

impl SdcDetector {
    /// A detector with the given options.
    pub fn new(options: SdcOptions) -> SdcDetector {
        SdcDetector { options }
    }

    /// The corner response R_σ per scale and weld id.
    #[allow(clippy::needless_range_loop)] // index arithmetic over 3 components
    pub fn responses(&self, surf: &Surface) -> Vec<Vec<f64>> {
        let o = &self.options;
        let sigmas: Vec<f64> = (1..=o.scales).map(|s| s as f64 * o.epsilon).collect();
        let index = surf.ball_index();
        let area = surf.vertex_areas(MassKind::Barycentric);
        let normals = surf.vertex_normals();
        let smoothed = surf.gaussian_averages_within(&index, &normals, Some(&area), &sigmas, 3.0);
        let topo = &surf.topo;
        let n = surf.slot_count();
        let mut tensors: Vec<Vec<[f64; 6]>> = Vec::with_capacity(sigmas.len());
        for ns in &smoothed {
            let ns: Vec<[f64; 3]> = ns.iter().map(|v| unit(*v).unwrap_or([0.0; 3])).collect();
            // Per face: G = Σ_c ∇n_c ∇n_cᵀ (upper triangle xx xy xz yy yz zz) · area.
            let per_face: Vec<[f64; 6]> = (0..topo.faces.len())
                .into_par_iter()
                .map(|f| {
                    let Some(p) = surf.corners(f) else {
                        return [0.0; 6];
                    };
                    let t = topo.faces[f];
                    let nf = cross(sub(p[1], p[0]), sub(p[2], p[0]));
                    let twice = norm(nf);
                    if twice.is_nan() || twice <= 0.0 {
                        return [0.0; 6];
                    }
                    let nu = nf.map(|c| c / twice);
                    // ∇φ_i = (n × e_i) / (2A), e_i the edge opposite corner i.
                    let grad: [[f64; 3]; 3] = [0, 1, 2].map(|i| {
                        let e = sub(p[(i + 2) % 3], p[(i + 1) % 3]);
                        cross(nu, e).map(|c| c / twice)
                    });
                    let mut g = [0.0; 6];
                    for c in 0..3 {
                        let mut d = [0.0; 3];
                        for (i, &vi) in t.iter().enumerate() {
                            let val = ns[vi as usize][c];
                            for k in 0..3 {
                                d[k] += val * grad[i][k];
                            }
                        }
                        let outer = [
                            d[0] * d[0],
                            d[0] * d[1],
                            d[0] * d[2],
                            d[1] * d[1],
                            d[1] * d[2],
                            d[2] * d[2],
                        ];
                        for k in 0..6 {
                            g[k] += outer[k];
                        }
                    }
                    g.map(|x| x * 0.5 * twice)
                })
                .collect();
            let mut gv = vec![[0.0; 6]; n];
            for (f, g) in per_face.iter().enumerate() {
                for &v in &topo.faces[f] {
                    for k in 0..6 {
                        gv[v as usize][k] += g[k] / 3.0;
                    }
                }
            }
            for v in 0..n {
                if area[v] > 0.0 {
                    gv[v] = gv[v].map(|x| x / area[v]);
                }
            }
            tensors.push(gv);
        }
        // Integration at 1.5σ, per scale (each scale has its own tensor field).
        let mut out = Vec::with_capacity(sigmas.len());
        for (si, &sg) in sigmas.iter().enumerate() {
            let g =
                &surf.gaussian_averages_within(&index, &tensors[si], Some(&area), &[1.5 * sg], 2.0)
                    [0];
            let ns = &smoothed[si];
            let r: Vec<f64> = (0..n)
                .map(|v| {
                    let Some(nv) = unit(ns[v]) else {
                        return f64::NEG_INFINITY;
                    };
                    let (t1, t2) = tangent_frame(nv);
                    let m = g[v];
                    let full = [[m[0], m[1], m[2]], [m[1], m[3], m[4]], [m[2], m[4], m[5]]];
                    let q = |a: [f64; 3], b: [f64; 3]| {
                        let mb = [dot(full[0], b), dot(full[1], b), dot(full[2], b)];
                        dot(a, mb)
                    };
                    let (s11, s12, s22) = (q(t1, t1), q(t1, t2), q(t2, t2));
                    let det = s11 * s22 - s12 * s12;
                    let tr = s11 + s22;
                    sg.powi(4) * (det - self.options.k * tr * tr)
                })
                .collect();
            out.push(r);
        }
        out
    }
}

/// Two unit vectors completing `n` to an orthonormal frame.
fn tangent_frame(n: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let a = if n[0].abs() < 0.6 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let t1 = unit(cross(n, a)).unwrap_or([0.0, 0.0, 1.0]);
    (t1, cross(n, t1))
}

impl Detector for SdcDetector {
    fn name(&self) -> &str {
        "sdc"
    }

    fn detect(&self, mesh: &Mesh) -> Result<Detection> {
        let start = Instant::now();
        let o = &self.options;
        positive("sdc", "epsilon", o.epsilon)?;
        if o.scales == 0 {
            return Err(Error::input("sdc: at least one scale is needed"));
        }
        if !(o.threshold.is_finite() && o.threshold >= 0.0) {
            return Err(Error::input(format!(
                "sdc: threshold must be ≥ 0, got {}",
                o.threshold
            )));
        }
        let surf = Surface::new(mesh)?;
        let r = self.responses(&surf);
        let top = r
            .iter()
            .flat_map(|s| surf.vertices.iter().map(move |&v| s[v as usize]))
            .fold(0.0f64, f64::max);
        let floor = (o.threshold * top).max(f64::MIN_POSITIVE);
        let mut vertices: Vec<u32> = Vec::new();
        for s in 0..r.len() {
            let keep = |v: u32| {
                let x = r[s][v as usize];
                x >= floor
                    && (s == 0 || x >= r[s - 1][v as usize])
                    && (s + 1 == r.len() || x >= r[s + 1][v as usize])
            };
            vertices.extend(surf.local_maxima(&r[s], 1, keep));
        }
        vertices.sort_unstable();
        vertices.dedup();
        let params = serde_json::json!({
            "epsilon": o.epsilon,
            "scales": o.scales,
            "k": o.k,
            "threshold": o.threshold,
            "extent": surf.extent,
        });
        let mut d = Detection::with_vertices("sdc", params, mesh, vertices);
        d.seconds = start.elapsed().as_secs_f64();
        Ok(d)
    }
}
