//! Mapping points to their nearest mesh vertex (Euclidean), exactly, ties to the lower
//! vertex index.
//!
//! [`VertexIndex`] buckets the candidate vertices in a uniform grid ([`PointGrid`]: a
//! counting sort into cells, ring-by-ring queries with an exact stopping bound), so a
//! query costs a few cells. Positions may be put in another frame first: the detector
//! maps in its normalised frame (centroid at the origin, unit RMS radius), where the
//! grid's `f32` squared distances neither overflow nor underflow at any mesh scale.
//!
//! The index does not depend on the points to map, so the detector builds it on the
//! second core while the single-threaded gas trains, and the mapping after the gas is
//! only the queries for the few interest nodes.

use super::grid::PointGrid;
use crate::Mesh;
use rayon::prelude::*;

/// Points per grid cell (the grid is built once; queries are few).
const PER_CELL: f64 = 4.0;

/// Exact nearest-vertex queries over a set of candidate vertices of a mesh.
#[derive(Debug, Clone)]
pub struct VertexIndex {
    /// The candidates (ascending vertex indices); grid point i is vertex `vertices[i]`.
    vertices: Vec<u32>,
    grid: PointGrid<'static>,
}

impl VertexIndex {
    /// An index over `candidates` (ascending vertex indices of `mesh`, finite positions),
    /// at their positions mapped by `frame` (queries must be in the same frame).
    pub fn new(
        mesh: &Mesh,
        candidates: &[u32],
        frame: impl Fn(&[f32; 3]) -> [f32; 3] + Sync,
    ) -> VertexIndex {
        let pts: Vec<[f32; 3]> = candidates
            .par_iter()
            .map(|&v| frame(&mesh.positions[v as usize]))
            .collect();
        VertexIndex {
            vertices: candidates.to_vec(),
            grid: PointGrid::new(pts, PER_CELL),
        }
    }

    /// For each point, its nearest candidate vertex; the result is sorted and
    /// deduplicated. Empty when there are no candidates.
    pub fn nearest_vertices(&self, points: &[[f32; 3]]) -> Vec<u32> {
        let mut out: Vec<u32> = self.nearest_each(points).into_iter().flatten().collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    /// The nearest candidate vertex of every point, in point order (`None` only when
    /// there are no candidates). Grid ties go to the lower grid index, which is the lower
    /// vertex index because the candidates are ascending.
    pub(crate) fn nearest_each(&self, points: &[[f32; 3]]) -> Vec<Option<u32>> {
        points
            .iter()
            .map(|p| self.grid.nearest::<1>(p)[0].map(|(_, i)| self.vertices[i as usize]))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::detect::grid::dist2;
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
        let index = VertexIndex::new(&m, &[0, 1, 2], |p| *p);
        let got = index.nearest_vertices(&[[0.9, 0.1, 0.0], [0.1, 0.0, 0.0], [1.2, 0.0, 0.0]]);
        assert_eq!(got, vec![0, 1]);
        // Equidistant from vertices 1 and 2 (0.52 each, vertex 0 at 0.72): the lower index.
        assert_eq!(index.nearest_each(&[[0.6, 0.6, 0.0]]), [Some(1)]);
        // (1, 9, 9) is 64 from vertex 3, which is no candidate, and 146, 162 and 163
        // from vertices 2, 1 and 0.
        assert_eq!(index.nearest_each(&[[1.0, 9.0, 9.0]]), [Some(2)]);
        let none = VertexIndex::new(&m, &[], |p| *p);
        assert_eq!(none.nearest_each(&[[0.5, 0.5, 0.0]]), [None]);
        assert!(none.nearest_vertices(&[[0.5, 0.5, 0.0]]).is_empty());
    }

    /// The index against a brute-force search, on a thin sheet with a dense blob,
    /// duplicate vertices (ties) and points near, on and far from the vertices.
    #[test]
    fn index_equals_brute_force() {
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
        let got = VertexIndex::new(&m, &cand, |p| *p).nearest_each(&pts);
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
