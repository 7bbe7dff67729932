//! Mapping points to their nearest mesh vertex (Euclidean), with an exact uniform-grid
//! search over the candidate vertices. Ties go to the lower vertex index.

use super::grid::PointGrid;
use crate::Mesh;
use rayon::prelude::*;

/// For each point, the nearest vertex among `candidates` (vertex indices of `mesh`);
/// the result is sorted and deduplicated. Empty when `candidates` is empty.
pub fn nearest_vertices(mesh: &Mesh, candidates: &[u32], points: &[[f32; 3]]) -> Vec<u32> {
    if candidates.is_empty() || points.is_empty() {
        return Vec::new();
    }
    let pos: Vec<[f32; 3]> = candidates
        .par_iter()
        .map(|&v| mesh.positions[v as usize])
        .collect();
    // `candidates` ascending, so the grid's tie rule (lower slot) is lower vertex index.
    let grid = PointGrid::new(&pos, 4.0);
    let mut out: Vec<u32> = points
        .par_iter()
        .filter_map(|p| grid.nearest::<1>(p)[0].map(|(_, i)| candidates[i as usize]))
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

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
    }
}
