//! Mapping points to their nearest mesh vertex (Euclidean), with a k-d tree over the
//! candidate vertices. Ties go to the lower vertex index.

use crate::Mesh;
use kiddo::immutable::float::kdtree::ImmutableKdTree;
use kiddo::SquaredEuclidean;
use std::num::NonZeroUsize;

/// For each point, the nearest vertex among `candidates` (vertex indices of `mesh`);
/// the result is sorted and deduplicated. Empty when `candidates` is empty.
pub fn nearest_vertices(mesh: &Mesh, candidates: &[u32], points: &[[f32; 3]]) -> Vec<u32> {
    if candidates.is_empty() || points.is_empty() {
        return Vec::new();
    }
    let pos: Vec<[f32; 3]> = candidates
        .iter()
        .map(|&v| mesh.positions[v as usize])
        .collect();
    let tree: ImmutableKdTree<f32, u32, 3, 32> = ImmutableKdTree::new_from_slice(&pos);
    let qty = NonZeroUsize::new(2.min(pos.len())).expect("non-zero");
    let mut out: Vec<u32> = points
        .iter()
        .map(|p| {
            let nn = tree.nearest_n::<SquaredEuclidean>(p, qty);
            let best = nn
                .iter()
                .min_by(|a, b| {
                    a.distance
                        .total_cmp(&b.distance)
                        .then(candidates[a.item as usize].cmp(&candidates[b.item as usize]))
                })
                .expect("at least one neighbour");
            candidates[best.item as usize]
        })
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
