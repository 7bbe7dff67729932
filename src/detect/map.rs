//! Mapping points to their nearest mesh vertex (Euclidean), exactly, ties to the lower
//! vertex index.
//!
//! There are few points (the interest nodes) and many vertices, so the search runs from
//! the vertices' side, in one parallel sweep over them:
//! 1. Every point gets an upper bound R_p on its nearest-vertex distance: its distance to
//!    the nearest of a regular subsample of the vertices (every 64th, through a
//!    [`PointGrid`]).
//! 2. Each point is listed in every cell of a uniform grid that its ball of radius R_p
//!    touches.
//! 3. Each vertex looks up its own cell and offers itself to the points listed there; a
//!    point keeps the least (squared distance, vertex index). Per-chunk results are merged
//!    by the same minimum, so the result does not depend on the thread count.
//!
//! The nearest vertex of a point lies inside its ball, so its cell lists the point: the
//! result equals a brute-force search, in O(V + P·cells) instead of a grid build over
//! all V vertices.

use super::grid::{closer, dist2, PointGrid};
use crate::Mesh;
use rayon::prelude::*;

/// Vertices per parallel work item.
const CHUNK: usize = 1 << 13;
/// Every `STRIDE`-th candidate bounds the search radius.
const STRIDE: usize = 64;
/// Cells per axis at most.
const MAX_DIM: f64 = 64.0;

/// For each point, the nearest vertex among `candidates` (ascending vertex indices of
/// `mesh`); the result is sorted and deduplicated. Empty when `candidates` is empty.
pub fn nearest_vertices(mesh: &Mesh, candidates: &[u32], points: &[[f32; 3]]) -> Vec<u32> {
    let mut out: Vec<u32> = nearest_each(mesh, candidates, points)
        .into_iter()
        .flatten()
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// The nearest candidate vertex of every point, in point order (`None` only when there
/// are no candidates).
fn nearest_each(mesh: &Mesh, candidates: &[u32], points: &[[f32; 3]]) -> Vec<Option<u32>> {
    if candidates.is_empty() || points.is_empty() {
        return vec![None; points.len()];
    }
    let pos = |v: u32| mesh.positions[v as usize];
    // 1. Radius bounds from a subsample of the vertices.
    let sub: Vec<[f32; 3]> = candidates.iter().step_by(STRIDE).map(|&v| pos(v)).collect();
    let sub_grid = PointGrid::new(&sub, 4.0);
    let bound: Vec<f64> = points
        .par_iter()
        .map(|p| match sub_grid.nearest::<1>(p)[0] {
            // The distance to that vertex in f64, padded against rounding.
            Some((_, i)) => {
                let q = sub[i as usize];
                let r = (0..3)
                    .map(|k| (p[k] as f64 - q[k] as f64).powi(2))
                    .sum::<f64>()
                    .sqrt();
                r * (1.0 + 1e-5) + 1e-30
            }
            None => f64::INFINITY,
        })
        .collect();
    if bound.iter().any(|b| !b.is_finite()) {
        // Not reached (the subsample is never empty), but a brute force is always right.
        return points
            .par_iter()
            .map(|p| {
                candidates
                    .iter()
                    .map(|&v| (dist2(&pos(v), p), v))
                    .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
                    .map(|e| e.1)
            })
            .collect();
    }
    // 2. A grid over the balls: cell size about twice the median radius.
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for (p, &r) in points.iter().zip(&bound) {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k] as f64 - r);
            hi[k] = hi[k].max(p[k] as f64 + r);
        }
    }
    let mut sorted = bound.clone();
    sorted.sort_unstable_by(f64::total_cmp);
    let ext = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    let h = (2.0 * sorted[sorted.len() / 2])
        .max(ext / MAX_DIM)
        .max(1e-30);
    let dims = [0, 1, 2].map(|k| ((hi[k] - lo[k]) / h).floor() as usize + 1);
    let cell = |x: f64, k: usize| ((x - lo[k]) / h).floor();
    let index = |c: [usize; 3]| (c[2] * dims[1] + c[1]) * dims[0] + c[0];
    let n_cells = dims[0] * dims[1] * dims[2];
    let mut start = vec![0u32; n_cells + 1];
    let ball_cells = |p: &[f32; 3], r: f64| {
        let a = [0, 1, 2].map(|k| (cell(p[k] as f64 - r, k).max(0.0) as usize).min(dims[k] - 1));
        let b = [0, 1, 2].map(|k| (cell(p[k] as f64 + r, k).max(0.0) as usize).min(dims[k] - 1));
        (a[2]..=b[2]).flat_map(move |z| {
            (a[1]..=b[1]).flat_map(move |y| (a[0]..=b[0]).map(move |x| [x, y, z]))
        })
    };
    for (p, &r) in points.iter().zip(&bound) {
        for c in ball_cells(p, r) {
            start[index(c) + 1] += 1;
        }
    }
    for i in 0..n_cells {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut items = vec![0u32; start[n_cells] as usize];
    for (i, (p, &r)) in points.iter().zip(&bound).enumerate() {
        for c in ball_cells(p, r) {
            let at = &mut fill[index(c)];
            items[*at as usize] = i as u32;
            *at += 1;
        }
    }
    drop(fill);
    // 3. The sweep over the vertices.
    let none = (f32::INFINITY, u32::MAX);
    let best = candidates
        .par_chunks(CHUNK)
        .map(|chunk| {
            let mut best = vec![none; points.len()];
            for &v in chunk {
                let q = pos(v);
                let mut c = [0usize; 3];
                let mut inside = true;
                for k in 0..3 {
                    let x = cell(q[k] as f64, k);
                    inside &= x >= 0.0 && x < dims[k] as f64;
                    c[k] = x.max(0.0) as usize;
                }
                if !inside {
                    continue;
                }
                let ci = index(c);
                for &i in &items[start[ci] as usize..start[ci + 1] as usize] {
                    let cand = (dist2(&q, &points[i as usize]), v);
                    if closer(cand, best[i as usize]) {
                        best[i as usize] = cand;
                    }
                }
            }
            best
        })
        .reduce(
            || vec![none; points.len()],
            |mut a, b| {
                for (x, y) in a.iter_mut().zip(b) {
                    if closer(y, *x) {
                        *x = y;
                    }
                }
                a
            },
        );
    best.into_iter()
        .map(|(_, v)| (v != u32::MAX).then_some(v))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::ChaCha8Rng;
    use rand_core::{RngCore, SeedableRng};

    #[test]
    fn maps_to_nearest_and_dedups() {
        let m = Mesh::from_triangles(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [9.0, 9.0, 9.0],
            ],
            vec![[0, 1, 2]],
        );
        let got = nearest_vertices(
            &m,
            &[0, 1, 2],
            &[[0.9, 0.1, 0.0], [0.1, 0.0, 0.0], [1.2, 0.0, 0.0]],
        );
        assert_eq!(got, vec![0, 1]);
        // Equidistant from vertices 1 and 2 (0.52 each, vertex 0 at 0.72): the lower index.
        assert_eq!(nearest_each(&m, &[0, 1, 2], &[[0.6, 0.6, 0.0]]), [Some(1)]);
        assert_eq!(nearest_each(&m, &[], &[[0.5, 0.5, 0.0]]), [None]);
    }

    /// The sweep against a brute-force search, on a thin sheet with a dense blob,
    /// duplicate vertices (ties) and points near, on and far from the vertices.
    #[test]
    fn sweep_equals_brute_force() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut u = || (rng.next_u32() >> 8) as f32 / (1u32 << 24) as f32;
        let mut pos: Vec<[f32; 3]> = (0..20_000).map(|_| [u() * 4.0, u(), 0.001 * u()]).collect();
        pos.extend((0..5_000).map(|_| [0.5 + 0.01 * u(), 0.5 + 0.01 * u(), 0.0]));
        pos.push(pos[7]);
        pos.push(pos[7]);
        let m = Mesh {
            positions: pos.clone(),
            ..Mesh::default()
        };
        // Every third vertex is a candidate, plus the duplicates.
        let mut cand: Vec<u32> = (0..pos.len() as u32).step_by(3).collect();
        cand.extend([7, pos.len() as u32 - 2, pos.len() as u32 - 1]);
        cand.sort_unstable();
        cand.dedup();
        let mut pts: Vec<[f32; 3]> = (0..400)
            .map(|_| [u() * 5.0 - 0.5, u() * 2.0 - 0.5, u() * 0.2 - 0.1])
            .collect();
        pts.extend((0..50).map(|_| [0.5 + 0.01 * u(), 0.5 + 0.01 * u(), 0.0]));
        pts.push(pos[7]);
        pts.push([100.0, -50.0, 3.0]);
        let got = nearest_each(&m, &cand, &pts);
        for (p, g) in pts.iter().zip(&got) {
            let want = cand
                .iter()
                .map(|&v| (dist2(&pos[v as usize], p), v))
                .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
                .map(|e| e.1);
            assert_eq!(*g, want, "point {p:?}");
        }
    }
}
