//! Euclidean neighbourhoods of vertices and Gaussian-weighted averages over them.
//!
//! Reference: C. H. Lee, A. Varshney, D. W. Jacobs, "Mesh saliency", SIGGRAPH 2005
//! (the average G(v, σ) of METHOD §3.1):
//! G(v, σ) = Σ_{x: ‖x − v‖ < 2σ} f(x) e^{−‖x−v‖²/(2σ²)} / Σ_{same x} e^{−‖x−v‖²/(2σ²)}.
//!
//! [`BallIndex`] is a uniform grid over the surface's vertices in the normalised frame
//! (`f32`, where squared distances neither overflow nor underflow) with exact radius
//! queries. [`Surface::gaussian_averages`] answers several scales from one query at the
//! largest radius, per vertex in parallel; each vertex's sums run over its neighbours in
//! the grid's fixed order, so the result does not depend on the thread count.

use super::Surface;
use crate::detect::grid::PointGrid;
use rayon::prelude::*;

/// Points per grid cell of the ball index.
const PER_CELL: f64 = 8.0;

/// Exact radius queries over the vertices of a [`Surface`] (normalised frame).
#[derive(Debug, Clone)]
pub struct BallIndex {
    grid: PointGrid<'static>,
    /// The weld id of every grid point ([`Surface::vertices`]).
    ids: Vec<u32>,
}

impl BallIndex {
    /// The weld vertices within distance `r` (normalised frame) of point `q`, as
    /// `(squared distance, weld id)` in a fixed order, into `out` (cleared first).
    pub fn within(&self, q: [f64; 3], r: f64, out: &mut Vec<(f32, u32)>) {
        let q = q.map(|c| c as f32);
        self.grid.within(&q, r as f32, out);
        for e in out.iter_mut() {
            e.1 = self.ids[e.1 as usize];
        }
    }
}

impl Surface<'_> {
    /// A radius-query index over [`Surface::vertices`].
    pub fn ball_index(&self) -> BallIndex {
        let pts: Vec<[f32; 3]> = self
            .vertices
            .iter()
            .map(|&v| self.pos[v as usize].map(|c| c as f32))
            .collect();
        BallIndex {
            grid: PointGrid::new(pts, PER_CELL),
            ids: self.vertices.clone(),
        }
    }

    /// Gaussian-weighted averages G(v, σ) (module docs) of a per-weld-id quantity with
    /// `D` components, at every scale of `sigmas` (normalised frame, positive), for
    /// every vertex of [`Surface::vertices`]: `result[s][v]` (entries of other weld
    /// ids are zero). `weights`, when given, multiplies each neighbour's Gaussian
    /// (e.g. vertex areas).
    pub fn gaussian_averages<const D: usize>(
        &self,
        index: &BallIndex,
        values: &[[f64; D]],
        weights: Option<&[f64]>,
        sigmas: &[f64],
    ) -> Vec<Vec<[f64; D]>> {
        self.gaussian_averages_within(index, values, weights, sigmas, 2.0)
    }

    /// [`Surface::gaussian_averages`] over the ball of radius `cutoff`·σ instead of 2σ.
    pub fn gaussian_averages_within<const D: usize>(
        &self,
        index: &BallIndex,
        values: &[[f64; D]],
        weights: Option<&[f64]>,
        sigmas: &[f64],
        cutoff: f64,
    ) -> Vec<Vec<[f64; D]>> {
        let n = self.pos.len();
        let rmax = cutoff * sigmas.iter().cloned().fold(0.0, f64::max);
        let inv: Vec<f64> = sigmas.iter().map(|s| -0.5 / (s * s)).collect();
        let lim: Vec<f64> = sigmas.iter().map(|s| (cutoff * s).powi(2)).collect();
        let per_vertex: Vec<Vec<[f64; D]>> = self
            .vertices
            .par_iter()
            .map_init(Vec::new, |near, &v| {
                // The f32 grid only preselects; its radius is padded for rounding.
                index.within(self.pos[v as usize], rmax * (1.0 + 1e-5), near);
                let mut num = vec![[0.0; D]; sigmas.len()];
                let mut den = vec![0.0; sigmas.len()];
                for &(_, x) in near.iter() {
                    let d2 = crate::geom::dist2(self.pos[v as usize], self.pos[x as usize]);
                    let wx = weights.map_or(1.0, |w| w[x as usize]);
                    for s in 0..sigmas.len() {
                        if d2 < lim[s] {
                            let g = wx * (d2 * inv[s]).exp();
                            den[s] += g;
                            for k in 0..D {
                                num[s][k] += g * values[x as usize][k];
                            }
                        }
                    }
                }
                (0..sigmas.len())
                    .map(|s| {
                        if den[s] > 0.0 {
                            num[s].map(|c| c / den[s])
                        } else {
                            values[v as usize]
                        }
                    })
                    .collect()
            })
            .collect();
        let mut out = vec![vec![[0.0; D]; n]; sigmas.len()];
        for (i, &v) in self.vertices.iter().enumerate() {
            for s in 0..sigmas.len() {
                out[s][v as usize] = per_vertex[i][s];
            }
        }
        out
    }

    /// [`Surface::gaussian_averages`] of a scalar quantity.
    pub fn gaussian_average_scalar(
        &self,
        index: &BallIndex,
        values: &[f64],
        sigmas: &[f64],
    ) -> Vec<Vec<f64>> {
        let v: Vec<[f64; 1]> = values.iter().map(|&x| [x]).collect();
        self.gaussian_averages(index, &v, None, sigmas)
            .into_iter()
            .map(|s| s.into_iter().map(|x| x[0]).collect())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::dist2;
    use crate::mesh::shapes;

    #[test]
    fn averages_match_a_brute_force_sum() {
        let m = shapes::icosphere(3, 1.0);
        let s = Surface::new(&m).unwrap();
        let idx = s.ball_index();
        let f: Vec<f64> = s.pos.iter().map(|p| p[0] * p[0] + 2.0 * p[1]).collect();
        let sig = [0.02, 0.05, 0.15];
        let got = s.gaussian_average_scalar(&idx, &f, &sig);
        for (si, &sg) in sig.iter().enumerate() {
            for &v in &s.vertices {
                let (mut num, mut den) = (0.0, 0.0);
                for &x in &s.vertices {
                    let d2 = dist2(s.pos[v as usize], s.pos[x as usize]);
                    if d2 < 4.0 * sg * sg {
                        let g = (-d2 / (2.0 * sg * sg)).exp();
                        num += g * f[x as usize];
                        den += g;
                    }
                }
                let want = num / den;
                assert!((got[si][v as usize] - want).abs() < 1e-12, "v {v} σ {sg}");
            }
        }
        // A constant stays constant; tiny scales give the value itself.
        let c = vec![2.5; f.len()];
        for g in s.gaussian_average_scalar(&idx, &c, &[0.1]) {
            assert!(g.iter().all(|&x| (x - 2.5).abs() < 1e-12));
        }
        let tiny = s.gaussian_average_scalar(&idx, &f, &[1e-6]);
        assert!(tiny[0].iter().zip(&f).all(|(a, b)| a == b));
        // Same numbers on one thread.
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let one = pool.install(|| s.gaussian_average_scalar(&idx, &f, &sig));
        assert_eq!(one, got);
    }

    #[test]
    fn ball_index_finds_exactly_the_vertices_in_the_ball() {
        let m = shapes::icosphere(2, 1.0);
        let s = Surface::new(&m).unwrap();
        let idx = s.ball_index();
        let mut near = Vec::new();
        for &v in s.vertices.iter().step_by(7) {
            idx.within(s.pos[v as usize], 0.2, &mut near);
            let mut got: Vec<u32> = near.iter().map(|e| e.1).collect();
            got.sort_unstable();
            let f32p = |x: u32| s.pos[x as usize].map(|c| c as f32);
            let want: Vec<u32> = s
                .vertices
                .iter()
                .copied()
                .filter(|&x| crate::detect::grid::dist2(&f32p(x), &f32p(v)) <= 0.2f32 * 0.2)
                .collect();
            assert_eq!(got, want);
        }
    }
}
