//! Harris 3D (3DH).
//!
//! Reference: I. Sipiran, B. Bustos, "Harris 3D: a robust extension of the Harris
//! operator for interest point detection on 3D meshes", The Visual Computer 27(11),
//! 2011; the authors' code (`Harris3D/src/HarrisDetector.cpp`, `Mesh.cpp`) for the
//! defaults. METHOD §3.4.
//!
//! Per vertex v:
//! 1. neighbourhood (the adaptive default): whole rings around v are added until a
//!    vertex of the last ring lies farther than `radius` (fraction of the extent) from
//!    v and there are at least 6 points (the fit has six unknowns; the authors' code
//!    gives vertices with fewer a negligible response instead — on coarse meshes that
//!    silenced every low-valence vertex, cube corners included); at most `max_rings`;
//! 2. the points are centred on their centroid and rotated into their principal axes
//!    (PCA), the least-variance axis as z; then moved so that v is at the xy origin;
//! 3. least-squares fit z = c20 x² + c11 xy + c02 y² + c10 x + c01 y + c0;
//! 4. with the authors' code convention (p1 = c20, p2 = c11, p3 = c02, p4 = c10,
//!    p5 = c01: the paper's p1 = 2·c20 conversion is commented out there),
//!    A = p4² + 2p1² + 2p2², B = p5² + 2p2² + 2p3², C = p4p5 + 2p1p2 + 2p2p3 (the
//!    Gaussian-integrated derivative products in closed form) and the Harris response
//!    h = AB − C² − k(A + B)², k = 0.04.
//!
//! Interest points: vertices whose response beats their 1-ring (ties by index), then
//! the `fraction` · |V| largest of them (the authors' FRACTION mode, 0.01). The fit is
//! made in the normalised frame, so the response does not depend on scale or
//! placement; the principal axes turn with the mesh, so it does not depend on the
//! orientation either (flipping an axis flips coefficients whose squares and products
//! the response uses; with the code convention the response does depend on the
//! in-plane axes, which PCA fixes).

use super::ms::{positive, strongest};
use super::surface::Surface;
use super::{Detection, Detector};
use crate::geom::{dist2, sub, sym3_eigen};
use crate::mesh::RingWalker;
use crate::{Error, Mesh, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Options of [`HarrisDetector`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HarrisOptions {
    /// Neighbourhood radius as a fraction of the extent (default 0.01, the authors'
    /// adaptive mode).
    pub radius: f64,
    /// Most rings a neighbourhood may grow to (default 20; a bound for coarse meshes).
    pub max_rings: usize,
    /// Harris constant k (default 0.04).
    pub k: f64,
    /// The share of the vertices reported (default 0.01, the authors' FRACTION).
    pub fraction: f64,
    /// Use the paper's parameterisation (p1 = 2·c20, p3 = 2·c02) instead of the
    /// authors' code's (default false).
    pub paper_convention: bool,
}

impl Default for HarrisOptions {
    fn default() -> Self {
        HarrisOptions {
            radius: 0.01,
            max_rings: 20,
            k: 0.04,
            fraction: 0.01,
            paper_convention: false,
        }
    }
}

/// The Harris 3D detector.
#[derive(Debug, Clone, Default)]
pub struct HarrisDetector {
    /// Its options.
    pub options: HarrisOptions,
}

impl HarrisDetector {
    /// A detector with the given options.
    pub fn new(options: HarrisOptions) -> HarrisDetector {
        HarrisDetector { options }
    }

    /// The Harris response of every weld id (−∞ where the neighbourhood is too
    /// small or the fit is singular).
    pub fn response(&self, surf: &Surface) -> Vec<f64> {
        let o = &self.options;
        let n = surf.slot_count();
        let r2 = o.radius * o.radius;
        let per: Vec<f64> = surf
            .vertices
            .par_iter()
            .map_init(
                || (RingWalker::new(n), Vec::new()),
                |(walker, pts), &v| {
                    let pv = surf.pos[v as usize];
                    let mut size = 1;
                    let ring = walker.k_ring_until(&surf.topo, v, o.max_rings, |last| {
                        size += last.len();
                        size < 6 || !last.iter().any(|&u| dist2(surf.pos[u as usize], pv) > r2)
                    });
                    pts.clear();
                    pts.extend(ring.iter().map(|&u| surf.pos[u as usize]));
                    response_at(pts, pv, o.k, o.paper_convention)
                },
            )
            .collect();
        let mut out = vec![f64::NEG_INFINITY; n];
        for (i, &v) in surf.vertices.iter().enumerate() {
            out[v as usize] = per[i];
        }
        out
    }
}

/// The response at `v` from its neighbourhood points (`v` among them).
fn response_at(pts: &[[f64; 3]], v: [f64; 3], k: f64, paper: bool) -> f64 {
    if pts.len() < 6 {
        return f64::NEG_INFINITY;
    }
    let m = pts.len() as f64;
    let mut c = [0.0; 3];
    for p in pts {
        for j in 0..3 {
            c[j] += p[j] / m;
        }
    }
    let mut cov = [[0.0; 3]; 3];
    for p in pts {
        let d = sub(*p, c);
        for a in 0..3 {
            for b in 0..3 {
                cov[a][b] += d[a] * d[b];
            }
        }
    }
    // Columns of the frame: x, y (largest variances), z (least).
    let (_, e) = sym3_eigen(cov);
    let (ex, ey, ez) = (e[2], e[1], e[0]);
    let local = |p: [f64; 3]| {
        let d = sub(p, c);
        [
            d[0] * ex[0] + d[1] * ex[1] + d[2] * ex[2],
            d[0] * ey[0] + d[1] * ey[1] + d[2] * ey[2],
            d[0] * ez[0] + d[1] * ez[1] + d[2] * ez[2],
        ]
    };
    let o = local(v);
    // Normal equations of the quadric fit, in coordinates scaled by the
    // neighbourhood's size (for conditioning; undone on the coefficients).
    let mut scale = 0.0f64;
    for p in pts {
        let q = local(*p);
        scale = scale.max((q[0] - o[0]).abs()).max((q[1] - o[1]).abs());
    }
    if scale.is_nan() || scale <= 0.0 {
        return f64::NEG_INFINITY;
    }
    let mut ata = [[0.0f64; 6]; 6];
    let mut atb = [0.0f64; 6];
    for p in pts {
        let q = local(*p);
        let (x, y, z) = ((q[0] - o[0]) / scale, (q[1] - o[1]) / scale, q[2] / scale);
        let row = [x * x, x * y, y * y, x, y, 1.0];
        for a in 0..6 {
            for b in 0..6 {
                ata[a][b] += row[a] * row[b];
            }
            atb[a] += row[a] * z;
        }
    }
    let Some(cf) = solve6(ata, atb) else {
        return f64::NEG_INFINITY;
    };
    // z/s = c̃(x/s, y/s): quadratic terms scale by 1/s, linear ones not.
    let (c20, c11, c02, c10, c01) = (cf[0] / scale, cf[1] / scale, cf[2] / scale, cf[3], cf[4]);
    let (p1, p2, p3) = if paper {
        (2.0 * c20, c11, 2.0 * c02)
    } else {
        (c20, c11, c02)
    };
    let (p4, p5) = (c10, c01);
    let a = p4 * p4 + 2.0 * p1 * p1 + 2.0 * p2 * p2;
    let b = p5 * p5 + 2.0 * p2 * p2 + 2.0 * p3 * p3;
    let cc = p4 * p5 + 2.0 * p1 * p2 + 2.0 * p2 * p3;
    a * b - cc * cc - k * (a + b) * (a + b)
}

/// Solves the 6×6 system by Gaussian elimination with partial pivoting; `None` when
/// it is singular to rounding.
fn solve6(mut a: [[f64; 6]; 6], mut b: [f64; 6]) -> Option<[f64; 6]> {
    let big = a.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    for col in 0..6 {
        let piv = (col..6).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[piv][col].is_nan() || a[piv][col].abs() <= 1e-13 * big {
            return None;
        }
        a.swap(col, piv);
        b.swap(col, piv);
        let pivot_row = a[col];
        for r in col + 1..6 {
            let f = a[r][col] / pivot_row[col];
            for (x, p) in a[r][col..].iter_mut().zip(&pivot_row[col..]) {
                *x -= f * p;
            }
            b[r] -= f * b[col];
        }
    }
    let mut x = [0.0; 6];
    for r in (0..6).rev() {
        let mut s = b[r];
        for c in r + 1..6 {
            s -= a[r][c] * x[c];
        }
        x[r] = s / a[r][r];
    }
    Some(x)
}

impl Detector for HarrisDetector {
    fn name(&self) -> &str {
        "3dh"
    }

    fn detect(&self, mesh: &Mesh) -> Result<Detection> {
        let start = Instant::now();
        let o = &self.options;
        positive("3dh", "radius", o.radius)?;
        positive("3dh", "fraction", o.fraction)?;
        if !(o.k.is_finite() && o.k >= 0.0) {
            return Err(Error::input(format!("3dh: k must be ≥ 0, got {}", o.k)));
        }
        let surf = Surface::new(mesh)?;
        let h = self.response(&surf);
        let cand = surf.local_maxima(&h, 1, |v| h[v as usize].is_finite());
        let count = ((o.fraction * surf.vertices.len() as f64).round() as usize).max(1);
        let vertices = strongest(cand, &h, Some(count));
        let params = serde_json::json!({
            "radius": o.radius,
            "max_rings": o.max_rings,
            "k": o.k,
            "fraction": o.fraction,
            "paper_convention": o.paper_convention,
            "extent": surf.extent,
        });
        let mut d = Detection::with_vertices("3dh", params, mesh, vertices);
        d.seconds = start.elapsed().as_secs_f64();
        Ok(d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_recovers_a_paraboloid_and_the_response_formula() {
        // z = 0.5 x² + 0.2 xy + 0.1 y² sampled on an 11 × 7 grid around the origin:
        // the principal axes are x (widest), y and z, up to sign.
        let mut pts = Vec::new();
        for i in -5i32..=5 {
            for j in -3i32..=3 {
                let (x, y) = (i as f64 * 0.01, j as f64 * 0.01);
                pts.push([x, y, 0.5 * x * x + 0.2 * x * y + 0.1 * y * y]);
            }
        }
        let h = response_at(&pts, [0.0; 3], 0.04, false);
        // Flipping an axis flips c11 and the linear terms: squares and products stay.
        // A = 2·0.25 + 2·0.04, B = 2·0.04 + 2·0.01, C = 2·0.5·0.2 + 2·0.2·0.1, up to
        // the small tilt of the principal frame.
        let (a, b, c) = (2.0 * 0.25 + 2.0 * 0.04, 2.0 * 0.04 + 2.0 * 0.01, 0.2 + 0.04);
        let want = a * b - c * c - 0.04 * (a + b) * (a + b);
        assert!((h - want).abs() < 1e-2 * want.abs(), "{h} vs {want}");
        assert_eq!(
            response_at(&pts[..5], [0.0; 3], 0.04, false),
            f64::NEG_INFINITY
        );
    }
}
