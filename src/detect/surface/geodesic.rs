//! Geodesic distances along mesh edges: an undirected weighted graph in CSR form with a
//! bounded Dijkstra search and the double-sweep diameter.
//!
//! Reference: E. W. Dijkstra, "A note on two problems in connexion with graphs",
//! Numerische Mathematik 1 (1959). The heap pops the least distance, ties by vertex
//! index, so the settling order is deterministic; a search bounded by a radius only
//! touches the vertices within it, and its scratch array is restored afterwards.

use crate::geom::{dist2, dvec};
use crate::mesh::Topology;
use crate::{Error, Mesh, Result};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// An undirected weighted graph in compressed sparse row form.
#[derive(Debug, Clone)]
pub struct EdgeGraph {
    offsets: Vec<u32>,
    targets: Vec<u32>,
    weights: Vec<f64>,
}

#[derive(PartialEq)]
struct Entry(f64, u32);
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        // Min-heap on distance, then vertex.
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

impl EdgeGraph {
    /// A graph on `n` vertices from undirected weighted edges.
    pub fn from_edges(n: usize, edges: &[(u32, u32, f64)]) -> Result<EdgeGraph> {
        let mut deg = vec![0u32; n + 1];
        for &(a, b, w) in edges {
            if a as usize >= n || b as usize >= n {
                return Err(Error::input(format!(
                    "edge ({a}, {b}) outside {n} vertices"
                )));
            }
            if !(w.is_finite() && w >= 0.0) {
                return Err(Error::input(format!("edge ({a}, {b}) has weight {w}")));
            }
            deg[a as usize + 1] += 1;
            deg[b as usize + 1] += 1;
        }
        for i in 0..n {
            deg[i + 1] += deg[i];
        }
        let offsets = deg.clone();
        let mut fill = deg;
        let m = offsets[n] as usize;
        let mut targets = vec![0u32; m];
        let mut weights = vec![0f64; m];
        for &(a, b, w) in edges {
            for (s, t) in [(a, b), (b, a)] {
                let k = fill[s as usize] as usize;
                targets[k] = t;
                weights[k] = w;
                fill[s as usize] += 1;
            }
        }
        Ok(EdgeGraph {
            offsets,
            targets,
            weights,
        })
    }

    /// The edge graph of a mesh (welded vertices, Euclidean edge lengths).
    pub fn from_mesh(mesh: &Mesh) -> Result<EdgeGraph> {
        let topo = Topology::build(mesh)?;
        let pos: Vec<[f64; 3]> = mesh.positions.iter().map(|&p| dvec(p)).collect();
        EdgeGraph::from_topology(&topo, &pos)
    }

    /// The edge graph of a topology's edges with Euclidean lengths between `pos`
    /// (indexed by weld id).
    pub fn from_topology(topo: &Topology, pos: &[[f64; 3]]) -> Result<EdgeGraph> {
        let edges: Vec<(u32, u32, f64)> = topo
            .edges
            .iter()
            .map(|&[a, b]| (a, b, dist2(pos[a as usize], pos[b as usize]).sqrt()))
            .collect();
        EdgeGraph::from_edges(topo.vertex_count(), &edges)
    }

    /// The neighbours of `v` and the lengths of the edges to them (ascending
    /// neighbour order for graphs made from a topology, whose edges are sorted).
    #[inline]
    pub fn neighbours(&self, v: u32) -> (&[u32], &[f64]) {
        let (s, e) = (
            self.offsets[v as usize] as usize,
            self.offsets[v as usize + 1] as usize,
        );
        (&self.targets[s..e], &self.weights[s..e])
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Shortest-path distances from `src` to every vertex within `limit`, as
    /// `(vertex, distance)` in order of settling (increasing distance, ties by vertex).
    /// `dist` is scratch space of length `vertex_count()` filled with infinity; it is
    /// restored before returning, so one buffer serves many searches.
    pub fn bounded(&self, src: u32, limit: f64, dist: &mut [f64]) -> Vec<(u32, f64)> {
        let mut heap = BinaryHeap::new();
        let mut settled = Vec::new();
        let mut touched = vec![src];
        dist[src as usize] = 0.0;
        heap.push(Entry(0.0, src));
        while let Some(Entry(d, v)) = heap.pop() {
            if d > dist[v as usize] {
                continue;
            }
            settled.push((v, d));
            let (s, e) = (
                self.offsets[v as usize] as usize,
                self.offsets[v as usize + 1] as usize,
            );
            for k in s..e {
                let (t, nd) = (self.targets[k], d + self.weights[k]);
                if nd <= limit && nd < dist[t as usize] {
                    if dist[t as usize].is_infinite() {
                        touched.push(t);
                    }
                    dist[t as usize] = nd;
                    heap.push(Entry(nd, t));
                }
            }
        }
        for t in touched {
            dist[t as usize] = f64::INFINITY;
        }
        settled
    }

    /// Distances from `src` to all reachable vertices within `limit` (infinite limit for
    /// all), as `(vertex, distance)` in order of increasing distance.
    pub fn distances_from(&self, src: u32, limit: f64) -> Vec<(u32, f64)> {
        let mut dist = vec![f64::INFINITY; self.vertex_count()];
        self.bounded(src, limit, &mut dist)
    }

    /// Double-sweep diameter (see the module docs); 0 for a graph without edges.
    pub fn diameter(&self) -> f64 {
        let n = self.vertex_count();
        let mut seen = vec![false; n];
        let mut dist = vec![f64::INFINITY; n];
        let mut best = 0.0f64;
        for v in 0..n as u32 {
            if seen[v as usize] || self.offsets[v as usize] == self.offsets[v as usize + 1] {
                continue;
            }
            let first = self.bounded(v, f64::INFINITY, &mut dist);
            for &(u, _) in &first {
                seen[u as usize] = true;
            }
            let far = *first.last().expect("source settles");
            let second = self.bounded(far.0, f64::INFINITY, &mut dist);
            best = best.max(second.last().expect("source settles").1);
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounded_search_settles_in_distance_order_and_restores_its_scratch() {
        // A square 0-1-2-3 with unit sides and the diagonal 0-2 of length 1.5.
        let g = EdgeGraph::from_edges(
            4,
            &[
                (0, 1, 1.0),
                (1, 2, 1.0),
                (2, 3, 1.0),
                (3, 0, 1.0),
                (0, 2, 1.5),
            ],
        )
        .unwrap();
        let mut dist = vec![f64::INFINITY; 4];
        assert_eq!(
            g.bounded(0, 10.0, &mut dist),
            vec![(0, 0.0), (1, 1.0), (3, 1.0), (2, 1.5)]
        );
        assert!(dist.iter().all(|d| d.is_infinite()));
        assert_eq!(
            g.bounded(0, 1.2, &mut dist),
            vec![(0, 0.0), (1, 1.0), (3, 1.0)]
        );
        assert_eq!(g.neighbours(0), (&[1u32, 3, 2][..], &[1.0, 1.0, 1.5][..]));
        assert!(EdgeGraph::from_edges(2, &[(0, 2, 1.0)]).is_err());
        assert!(EdgeGraph::from_edges(2, &[(0, 1, f64::NAN)]).is_err());
    }
}
