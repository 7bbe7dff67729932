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
    grow(
        topo,
        &mut frontier,
        max,
        |w, k| {
            if depth[w as usize].is_none() {
                depth[w as usize] = Some(k);
                true
            } else {
                false
            }
        },
        |_| true,
    );
    Ok(depth)
}

/// The breadth-first search shared by [`vertex_rings`] and [`RingWalker`]: from the
/// vertices in `frontier` (depth 0, already marked), ring by ring up to `max`;
/// `mark(w, k)` is asked for every neighbour w met at depth k and returns whether it
/// is new (and is then expanded); after each ring, `more(ring)` says whether to go on.
/// Neighbours are visited in ascending order.
fn grow(
    topo: &Topology,
    frontier: &mut Vec<u32>,
    max: usize,
    mut mark: impl FnMut(u32, u32) -> bool,
    mut more: impl FnMut(&[u32]) -> bool,
) {
    let mut next = Vec::new();
    let mut nb = Vec::new();
    for k in 1..=max as u32 {
        next.clear();
        for &v in frontier.iter() {
            topo.vertex_neighbours(v, &mut nb);
            for &w in &nb {
                if mark(w, k) {
                    next.push(w);
                }
            }
        }
        std::mem::swap(frontier, &mut next);
        if frontier.is_empty() || !more(frontier) {
            break;
        }
    }
}

/// The k-ring of one vertex at a time, without touching the rest of the mesh: a
/// visit stamp per vertex (reset only when the stamp counter wraps), so a search costs
/// the size of the ring. One walker per thread.
#[derive(Debug, Clone)]
pub struct RingWalker {
    stamp: Vec<u32>,
    current: u32,
    ring: Vec<u32>,
    depth_end: Vec<usize>,
}

impl RingWalker {
    /// A walker for a topology with `vertex_count` weld ids.
    pub fn new(vertex_count: usize) -> RingWalker {
        RingWalker {
            stamp: vec![0; vertex_count],
            current: 0,
            ring: Vec::new(),
            depth_end: Vec::new(),
        }
    }

    /// The weld vertices within `k` edges of weld vertex `v`, `v` first, then ring by
    /// ring (each ring in order of discovery). [`RingWalker::ring_ends`] tells where
    /// each depth ends.
    pub fn k_ring(&mut self, topo: &Topology, v: u32, k: usize) -> &[u32] {
        self.k_ring_until(topo, v, k, |_| true)
    }

    /// [`RingWalker::k_ring`] that stops early: after each complete ring, `more(ring)`
    /// (the vertices of that ring) says whether to add the next one.
    pub fn k_ring_until(
        &mut self,
        topo: &Topology,
        v: u32,
        k: usize,
        more: impl FnMut(&[u32]) -> bool,
    ) -> &[u32] {
        self.current = self.current.wrapping_add(1);
        if self.current == 0 {
            self.stamp.fill(0);
            self.current = 1;
        }
        let cur = self.current;
        let (stamp, ring, ends) = (&mut self.stamp, &mut self.ring, &mut self.depth_end);
        ring.clear();
        ends.clear();
        stamp[v as usize] = cur;
        ring.push(v);
        ends.push(1);
        let mut frontier = vec![v];
        grow(
            topo,
            &mut frontier,
            k,
            |w, d| {
                if stamp[w as usize] == cur {
                    return false;
                }
                stamp[w as usize] = cur;
                if ends.len() <= d as usize {
                    ends.push(ring.len());
                }
                ring.push(w);
                *ends.last_mut().expect("one entry per depth") = ring.len();
                true
            },
            more,
        );
        &self.ring
    }

    /// After [`RingWalker::k_ring`]: `ring_ends()[d]` is the end of depth d in the
    /// returned slice (entry 0 is 1, the vertex itself); fewer than k + 1 entries when
    /// the component ended earlier.
    pub fn ring_ends(&self) -> &[usize] {
        &self.depth_end
    }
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
    fn ring_walker_agrees_with_vertex_rings() {
        let m = grid(6);
        let t = Topology::build(&m).unwrap();
        let mut w = RingWalker::new(t.vertex_count());
        for v in [0u32, 7, 14, 35] {
            for k in 0..4 {
                let depth = vertex_rings(&t, &[], &[v], k).unwrap();
                let mut want: Vec<u32> = (0..36).filter(|&u| depth[u as usize].is_some()).collect();
                let ring = w.k_ring(&t, v, k).to_vec();
                assert_eq!(ring[0], v);
                let ends = w.ring_ends().to_vec();
                for (d, win) in ends.windows(2).enumerate() {
                    for &u in &ring[win[0]..win[1]] {
                        assert_eq!(depth[u as usize], Some(d as u32 + 1), "v {v} k {k}");
                    }
                }
                let mut got = ring;
                got.sort_unstable();
                want.sort_unstable();
                assert_eq!(got, want, "v {v} k {k}");
            }
        }
    }

    #[test]
    fn seed_out_of_range_is_an_error() {
        let m = grid(3);
        let t = Topology::build(&m).unwrap();
        assert!(frozen_faces(&t, &[], &[99], 1).is_err());
    }
}
