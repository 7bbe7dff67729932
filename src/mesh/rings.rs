//! k-ring vertex neighbourhoods and the frozen-face set of the paper.
//!
//! With R_0 = a set of seed vertices and R_k = R_{k-1} plus the neighbours of
//! R_{k-1}, the n-ring face set F_n is every face with at least one vertex in
//! R_{n-1}; F_0 is empty. (Cretu & Payeur: the faces that contain the points of
//! interest and their n-nearest neighbouring faces.) Breadth-first search over the
//! welded vertex graph, O(size of the ring).

use super::Topology;
use crate::{Error, Result};

/// Ring depth of every weld vertex: `Some(k)` if the vertex is in R_k but not in
/// R_{k-1}, `None` beyond R_max. Seeds are vertex indices of the mesh (not necessarily
/// weld ids); they are mapped to weld ids through `weld` (pass an empty slice when the
/// mesh has no seams).
pub fn vertex_rings(
    topo: &Topology,
    weld: &[u32],
    seeds: &[u32],
    max: usize,
) -> Result<Vec<Option<u32>>> {
    let n = topo.vertex_count();
    let mut depth = vec![None; n];
    let mut frontier = Vec::new();
    for &s in seeds {
        if s as usize >= n {
            return Err(Error::input(format!(
                "seed vertex {s} out of range (mesh has {n} vertices)"
            )));
        }
        let w = if weld.is_empty() { s } else { weld[s as usize] };
        if depth[w as usize].is_none() {
            depth[w as usize] = Some(0);
            frontier.push(w);
        }
    }
    let mut next = Vec::new();
    let mut nb = Vec::new();
    for k in 1..=max as u32 {
        next.clear();
        for &v in &frontier {
            topo.vertex_neighbours(v, &mut nb);
            for &w in &nb {
                if depth[w as usize].is_none() {
                    depth[w as usize] = Some(k);
                    next.push(w);
                }
            }
        }
        std::mem::swap(&mut frontier, &mut next);
        if frontier.is_empty() {
            break;
        }
    }
    Ok(depth)
}

/// The paper's n-ring face set F_n: a flag per face, true for faces with at least one
/// vertex in R_{n-1}. `n = 0` freezes nothing.
pub fn frozen_faces(topo: &Topology, weld: &[u32], seeds: &[u32], n: usize) -> Result<Vec<bool>> {
    if n == 0 {
        // Still validate the seeds.
        vertex_rings(topo, weld, seeds, 0)?;
        return Ok(vec![false; topo.faces.len()]);
    }
    let depth = vertex_rings(topo, weld, seeds, n - 1)?;
    Ok(topo
        .faces
        .iter()
        .map(|f| f.iter().any(|&v| depth[v as usize].is_some()))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Mesh;

    /// A k×k-vertex grid of 2(k−1)² triangles, vertex (i, j) = kj + i.
    fn grid(k: u32) -> Mesh {
        let mut pos = Vec::new();
        for j in 0..k {
            for i in 0..k {
                pos.push([i as f32, j as f32, 0.0]);
            }
        }
        let mut faces = Vec::new();
        for j in 0..k - 1 {
            for i in 0..k - 1 {
                let v = j * k + i;
                faces.push([v, v + 1, v + k + 1]);
                faces.push([v, v + k + 1, v + k]);
            }
        }
        Mesh::from_triangles(pos, faces)
    }

    #[test]
    fn rings_grow_by_graph_distance() {
        let m = grid(4);
        let t = Topology::build(&m).unwrap();
        let d = vertex_rings(&t, &[], &[0], 3).unwrap();
        assert_eq!(d[0], Some(0));
        assert_eq!(d[1], Some(1));
        assert_eq!(d[5], Some(1)); // diagonal neighbour through the face split
        assert_eq!(d[4], Some(1));
        assert_eq!(d[2], Some(2));
        assert_eq!(d[15], Some(3));
        assert_eq!(d[3], Some(3));
    }

    #[test]
    fn frozen_face_counts_on_a_grid() {
        let m = grid(5);
        let t = Topology::build(&m).unwrap();
        // Centre vertex (2,2) = 12 has 6 incident faces.
        let count = |n| {
            frozen_faces(&t, &[], &[12], n)
                .unwrap()
                .iter()
                .filter(|&&b| b)
                .count()
        };
        assert_eq!(count(0), 0);
        assert_eq!(count(1), 6);
        // R_1 = the centre and its 6 neighbours. Faces avoiding R_1 (worked out by
        // hand, quad (i, j) split along its (i, j)-(i+1, j+1) diagonal): 8 of 32.
        assert_eq!(count(2), 24);
        // Outside R_2 only (3,0) (4,0) (4,1) (0,3) (0,4) (1,4): two faces avoid it.
        assert_eq!(count(3), 30);
        assert_eq!(count(4), 32);
    }

    #[test]
    fn seed_out_of_range_is_an_error() {
        let m = grid(3);
        let t = Topology::build(&m).unwrap();
        assert!(frozen_faces(&t, &[], &[99], 1).is_err());
    }
}
