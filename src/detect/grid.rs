//! Exact k-nearest-neighbour queries (k = 1, 2) over a static point set with a uniform
//! grid: points are bucketed by a counting sort into cubic cells; a query visits the cells
//! ring by ring (Chebyshev distance r from its cell) and stops once its k-th best squared
//! distance is below the nearest a point in ring r + 1 could be, ((r − ε)·h)². Ties go to
//! the lower point index, so results do not depend on the visiting order.
//!
//! Built in O(n) (the cell of every point is computed in parallel, the counting sort is
//! sequential, so the grid is the same on any thread count), allocation-free queries; used for the competitive Hebbian graph (2-NN
//! of every surface sample among the nodes) and for mapping nodes to mesh vertices.

use rayon::prelude::*;
use std::borrow::Cow;

/// Points per parallel work item when building a grid.
const CHUNK: usize = 1 << 14;

/// A uniform grid over a point set.
#[derive(Debug, Clone)]
pub struct PointGrid<'a> {
    pts: Cow<'a, [[f32; 3]]>,
    lo: [f64; 3],
    inv_h: f64,
    h: f64,
    dims: [usize; 3],
    start: Vec<u32>,
    items: Vec<u32>,
}

impl<'a> PointGrid<'a> {
    /// A grid with about `per_cell` points per cell of the bounding box volume, over
    /// borrowed or owned points. Points must be finite.
    pub fn new(pts: impl Into<Cow<'a, [[f32; 3]]>>, per_cell: f64) -> PointGrid<'a> {
        let pts: Cow<'a, [[f32; 3]]> = pts.into();
        // Minima and maxima do not depend on the order of evaluation, so the parallel
        // reduction gives the same box on any thread count.
        let (mut lo, mut hi) = pts
            .par_chunks(CHUNK)
            .map(|c| {
                let mut lo = [f64::INFINITY; 3];
                let mut hi = [f64::NEG_INFINITY; 3];
                for p in c {
                    for k in 0..3 {
                        lo[k] = lo[k].min(p[k] as f64);
                        hi[k] = hi[k].max(p[k] as f64);
                    }
                }
                (lo, hi)
            })
            .reduce(
                || ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
                |a, b| {
                    (
                        [0, 1, 2].map(|k| a.0[k].min(b.0[k])),
                        [0, 1, 2].map(|k| a.1[k].max(b.1[k])),
                    )
                },
            );
        if pts.is_empty() {
            lo = [0.0; 3];
            hi = [0.0; 3];
        }
        let ext: Vec<f64> = (0..3).map(|k| (hi[k] - lo[k]).max(0.0)).collect();
        let big = ext.iter().cloned().fold(0.0, f64::max).max(1e-30);
        // Cell size from the volume of the box (flat boxes get a floor of big/1000).
        let vol: f64 = ext.iter().map(|e| e.max(big / 1000.0)).product();
        let cells = (pts.len() as f64 / per_cell.max(1e-3)).max(1.0);
        let mut h = (vol / cells).cbrt();
        // Keep the grid at a sane size.
        let max_dim = 1024.0;
        h = h.max(big / max_dim);
        let dims = [0, 1, 2].map(|k| ((ext[k] / h).floor() as usize + 1).min(max_dim as usize + 1));
        let inv_h = 1.0 / h;
        let n_cells = dims[0] * dims[1] * dims[2];
        let n = pts.len();
        let mut g = PointGrid {
            pts,
            lo,
            inv_h,
            h,
            dims,
            start: vec![0u32; n_cells + 1],
            items: vec![0u32; n],
        };
        let cell_of: Vec<u32> = g
            .pts
            .par_iter()
            .with_min_len(CHUNK)
            .map(|p| g.cell_index(g.cell(p)) as u32)
            .collect();
        for &c in &cell_of {
            g.start[c as usize + 1] += 1;
        }
        for i in 0..n_cells {
            g.start[i + 1] += g.start[i];
        }
        let mut fill = g.start.clone();
        for (i, &c) in cell_of.iter().enumerate() {
            g.items[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
        g
    }

    #[inline]
    fn cell(&self, p: &[f32; 3]) -> [usize; 3] {
        [0, 1, 2].map(|k| {
            let c = ((p[k] as f64 - self.lo[k]) * self.inv_h).floor();
            (c.max(0.0) as usize).min(self.dims[k] - 1)
        })
    }

    #[inline]
    fn cell_index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    /// The `K` nearest points to `q` as `(squared distance, index)`, nearest first, ties by
    /// index; `None` entries when the set has fewer than `K` points.
    pub fn nearest<const K: usize>(&self, q: &[f32; 3]) -> [Option<(f32, u32)>; K] {
        let mut best: [Option<(f32, u32)>; K] = [None; K];
        if self.pts.is_empty() {
            return best;
        }
        let c = self.cell(q);
        let max_r = self.dims.iter().cloned().max().unwrap_or(1);
        for r in 0..=max_r {
            let r_i = r as isize;
            let lo = [0, 1, 2].map(|k| (c[k] as isize - r_i).max(0) as usize);
            let hi = [0, 1, 2].map(|k| (c[k] + r).min(self.dims[k] - 1));
            for z in lo[2]..=hi[2] {
                for y in lo[1]..=hi[1] {
                    let dz = (z as isize - c[2] as isize).unsigned_abs();
                    let dy = (y as isize - c[1] as isize).unsigned_abs();
                    let on_shell = dz == r || dy == r;
                    // Interior x cells were visited in earlier rings: only the two ends.
                    let xs: [Option<usize>; 2] = if on_shell {
                        [None, None]
                    } else {
                        [
                            (c[0] >= r).then(|| c[0] - r),
                            (c[0] + r < self.dims[0] && r > 0).then_some(c[0] + r),
                        ]
                    };
                    let mut visit = |x: usize| {
                        let ci = self.cell_index([x, y, z]);
                        for &i in &self.items[self.start[ci] as usize..self.start[ci + 1] as usize]
                        {
                            insert(&mut best, (dist2(&self.pts[i as usize], q), i));
                        }
                    };
                    if on_shell {
                        for x in lo[0]..=hi[0] {
                            visit(x);
                        }
                    } else {
                        for x in xs.into_iter().flatten() {
                            visit(x);
                        }
                    }
                }
            }
            if let Some(Some((d, _))) = best.last() {
                // Any point in ring r + 1 or beyond is at least r·h away (minus rounding).
                let bound = (r as f64 - 1e-3).max(0.0) * self.h;
                if (*d as f64) < bound * bound {
                    break;
                }
            }
        }
        best
    }
}

impl PointGrid<'_> {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.pts.len()
    }

    /// Whether the grid has no points.
    pub fn is_empty(&self) -> bool {
        self.pts.is_empty()
    }

    /// The points within distance `r` of `q` (squared f32 distance ≤ r², the same
    /// distance as [`PointGrid::nearest`]) as `(squared distance, index)`, appended to
    /// `out` (cleared first) cell by cell in a fixed order, so the result depends only
    /// on the points, `q` and `r`.
    pub fn within(&self, q: &[f32; 3], r: f32, out: &mut Vec<(f32, u32)>) {
        out.clear();
        if self.pts.is_empty() || r.is_nan() || r < 0.0 {
            return;
        }
        let r2 = r * r;
        let lo = self.cell(&[q[0] - r, q[1] - r, q[2] - r]);
        let hi = self.cell(&[q[0] + r, q[1] + r, q[2] + r]);
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                let a = self.start[self.cell_index([lo[0], y, z])] as usize;
                let b = self.start[self.cell_index([hi[0], y, z]) + 1] as usize;
                // Cells along x are consecutive: one run of items.
                for &i in &self.items[a..b] {
                    let d = dist2(&self.pts[i as usize], q);
                    if d <= r2 {
                        out.push((d, i));
                    }
                }
            }
        }
    }
}

/// Squared distance in f32, summed x, y, z: every exact search here compares with it,
/// so their ties agree.
#[inline]
pub(crate) fn dist2(p: &[f32; 3], q: &[f32; 3]) -> f32 {
    (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)
}

/// Whether `(distance, index)` `a` ranks before `b`: nearer, ties to the lower index.
#[inline]
pub(crate) fn closer(a: (f32, u32), b: (f32, u32)) -> bool {
    a.0 < b.0 || (a.0 == b.0 && a.1 < b.1)
}

#[inline]
fn insert<const K: usize>(best: &mut [Option<(f32, u32)>; K], cand: (f32, u32)) {
    let better = |a: (f32, u32), b: Option<(f32, u32)>| b.is_none_or(|b| closer(a, b));
    if !better(cand, best[K - 1]) {
        return;
    }
    let mut j = K - 1;
    best[j] = Some(cand);
    while j > 0 && better(cand, best[j - 1]) {
        best.swap(j, j - 1);
        j -= 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::ChaCha8Rng;
    use rand_core::{RngCore, SeedableRng};

    fn brute<const K: usize>(pts: &[[f32; 3]], q: &[f32; 3]) -> [Option<(f32, u32)>; K] {
        let mut best = [None; K];
        for (i, p) in pts.iter().enumerate() {
            let d = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2);
            insert(&mut best, (d, i as u32));
        }
        best
    }

    #[test]
    fn matches_brute_force_on_clustered_flat_and_outside_queries() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut u = || (rng.next_u32() >> 8) as f32 / (1u32 << 24) as f32;
        // A thin sheet with a dense blob, plus exact duplicates (ties by index).
        let mut pts: Vec<[f32; 3]> = (0..600).map(|_| [u() * 4.0, u(), 0.001 * u()]).collect();
        pts.extend((0..300).map(|_| [0.5 + 0.01 * u(), 0.5 + 0.01 * u(), 0.0]));
        pts.push(pts[7]);
        pts.push(pts[7]);
        for per_cell in [0.5, 2.0, 50.0] {
            let g = PointGrid::new(&pts, per_cell);
            let mut qs: Vec<[f32; 3]> = (0..300)
                .map(|_| [u() * 5.0 - 0.5, u() * 2.0 - 0.5, u() - 0.5])
                .collect();
            qs.push(pts[7]);
            qs.push([100.0, -50.0, 3.0]);
            for q in &qs {
                assert_eq!(
                    g.nearest::<2>(q),
                    brute::<2>(&pts, q),
                    "{q:?} per_cell {per_cell}"
                );
                assert_eq!(g.nearest::<1>(q), brute::<1>(&pts, q));
            }
        }
        // Ball queries against brute force.
        let g = PointGrid::new(&pts, 2.0);
        let mut got = Vec::new();
        for (qi, q) in pts.iter().take(200).enumerate() {
            let r = [0.0, 0.01, 0.1, 0.7][qi % 4];
            g.within(q, r, &mut got);
            let mut idx: Vec<u32> = got.iter().map(|e| e.1).collect();
            idx.sort_unstable();
            let want: Vec<u32> = (0..pts.len() as u32)
                .filter(|&i| dist2(&pts[i as usize], q) <= r * r)
                .collect();
            assert_eq!(idx, want, "{q:?} r {r}");
            assert!(got.iter().all(|&(d, i)| d == dist2(&pts[i as usize], q)));
        }
        g.within(&[100.0, 0.0, 0.0], 1.0, &mut got);
        assert!(got.is_empty());
        let one = [[1.0, 2.0, 3.0]];
        let g = PointGrid::new(&one, 1.0);
        assert_eq!(g.nearest::<2>(&[0.0; 3]), [Some((14.0, 0)), None]);
        let g = PointGrid::new(&[], 1.0);
        assert_eq!(g.nearest::<1>(&[0.0; 3]), [None]);
    }
}
