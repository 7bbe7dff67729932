//! Tessellation of a trained node map and the density test that picks interest nodes.
//!
//! References: Martinetz & Schulten, "Topology representing networks", Neural Networks
//! 7(3), 1994 (competitive Hebbian learning: joining the nearest and second-nearest unit of
//! every input yields the Delaunay edges induced by the data manifold); Cretu & Payeur
//! (Delaunay of the node map, mean edge length as threshold, short-edge nodes are
//! interest points).
//!
//! - [`chl_edges`]: for every surface sample, the edge between its nearest and
//!   second-nearest node (exact grid search, ties by node index). Only nodes whose Voronoi cells
//!   touch on the surface are joined, so a closed object is never tessellated through its
//!   interior or from front to back. The queries run in parallel; the edge set is
//!   sorted, so it does not depend on the thread count.
//! - [`delaunay2d_edges`]: 2D Delaunay of the nodes projected on their principal plane —
//!   right for height fields only.
//! - [`interest_nodes`]: τ = mean length over the unique edges; rule R1 marks every node
//!   with at least one edge of length ≤ τ, rule R2 every node all of whose edges are ≤ τ.
//!   Nodes without edges are never marked.

use super::grid::PointGrid;
use crate::mesh::topology::{find, union};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use spade::{DelaunayTriangulation, Point2, Triangulation};

/// Which graph is built on the trained nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Tessellation {
    /// Competitive Hebbian (induced Delaunay) graph from dense surface samples.
    Chl,
    /// 2D Delaunay of the nodes projected on their best-fit plane (height fields).
    Delaunay2d,
}

/// Which nodes count as interest nodes once the long edges are gone.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InterestRule {
    /// R1, the paper's: a node with at least one edge no longer than the threshold.
    R1,
    /// R2, strict: a node with edges, all of them no longer than the threshold.
    R2,
}

/// Unique undirected edges `[a, b]`, `a < b`, sorted, of the competitive Hebbian graph of
/// `nodes` over `samples`.
pub fn chl_edges(nodes: &[[f32; 3]], samples: &[[f32; 3]]) -> Vec<[u32; 2]> {
    if nodes.len() < 2 {
        return Vec::new();
    }
    let grid = PointGrid::new(nodes, 0.25);
    // Each sample's edge depends on that sample alone, and the union is sorted, so the
    // parallel queries give the same edge set on any thread count.
    let mut edges: Vec<[u32; 2]> = samples
        .par_chunks(4096)
        .flat_map_iter(|chunk| {
            let mut e: Vec<[u32; 2]> = chunk
                .iter()
                .filter_map(|s| match grid.nearest::<2>(s) {
                    [Some((_, a)), Some((_, b))] => Some(if a < b { [a, b] } else { [b, a] }),
                    _ => None,
                })
                .collect();
            e.sort_unstable();
            e.dedup();
            e
        })
        .collect();
    edges.par_sort_unstable();
    edges.dedup();
    edges
}

/// Unique undirected edges of the 2D Delaunay triangulation of `nodes` projected on the
/// plane of their two largest principal axes. Coincident projections keep the first node.
pub fn delaunay2d_edges(nodes: &[[f32; 3]]) -> Vec<[u32; 2]> {
    if nodes.len() < 2 {
        return Vec::new();
    }
    let (mean, axes) = principal_axes(nodes);
    let mut tri: DelaunayTriangulation<Point2<f64>> = DelaunayTriangulation::new();
    let mut handle_node: Vec<u32> = Vec::new();
    for (i, p) in nodes.iter().enumerate() {
        let d = [
            p[0] as f64 - mean[0],
            p[1] as f64 - mean[1],
            p[2] as f64 - mean[2],
        ];
        let x = d[0] * axes[0][0] + d[1] * axes[0][1] + d[2] * axes[0][2];
        let y = d[0] * axes[1][0] + d[1] * axes[1][1] + d[2] * axes[1][2];
        if let Ok(h) = tri.insert(Point2::new(x, y)) {
            if h.index() == handle_node.len() {
                handle_node.push(i as u32);
            }
        }
    }
    let mut edges: Vec<[u32; 2]> = tri
        .undirected_edges()
        .map(|e| {
            let [a, b] = e.vertices().map(|v| handle_node[v.fix().index()]);
            if a < b {
                [a, b]
            } else {
                [b, a]
            }
        })
        .collect();
    edges.sort_unstable();
    edges.dedup();
    edges
}

/// Mean and the two leading eigenvectors of the covariance of `pts` (Jacobi rotations).
fn principal_axes(pts: &[[f32; 3]]) -> ([f64; 3], [[f64; 3]; 2]) {
    let n = pts.len() as f64;
    let mut mean = [0f64; 3];
    for p in pts {
        for k in 0..3 {
            mean[k] += p[k] as f64 / n;
        }
    }
    let mut c = [[0f64; 3]; 3];
    for p in pts {
        let d = [
            p[0] as f64 - mean[0],
            p[1] as f64 - mean[1],
            p[2] as f64 - mean[2],
        ];
        for i in 0..3 {
            for j in 0..3 {
                c[i][j] += d[i] * d[j];
            }
        }
    }
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _ in 0..50 {
        let off = c[0][1].abs() + c[0][2].abs() + c[1][2].abs();
        if off <= 1e-300 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if c[p][q].abs() <= 1e-300 {
                continue;
            }
            let theta = (c[q][q] - c[p][p]) / (2.0 * c[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let cs = 1.0 / (t * t + 1.0).sqrt();
            let sn = t * cs;
            for row in c.iter_mut() {
                let (a, b) = (row[p], row[q]);
                row[p] = cs * a - sn * b;
                row[q] = sn * a + cs * b;
            }
            let (rp, rq) = (c[p], c[q]);
            for k in 0..3 {
                c[p][k] = cs * rp[k] - sn * rq[k];
                c[q][k] = sn * rp[k] + cs * rq[k];
            }
            for row in v.iter_mut() {
                let (a, b) = (row[p], row[q]);
                row[p] = cs * a - sn * b;
                row[q] = sn * a + cs * b;
            }
        }
    }
    // Columns of v are eigenvectors; order by eigenvalue, descending.
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| c[b][b].total_cmp(&c[a][a]));
    let col = |j: usize| [v[0][j], v[1][j], v[2][j]];
    (mean, [col(order[0]), col(order[1])])
}

/// The density test: returns the interest nodes (ascending) and the threshold τ (mean
/// length of the unique edges; 0 without edges).
pub fn interest_nodes(
    nodes: &[[f32; 3]],
    edges: &[[u32; 2]],
    rule: InterestRule,
) -> (Vec<u32>, f64) {
    if edges.is_empty() {
        return (Vec::new(), 0.0);
    }
    let len = |e: &[u32; 2]| {
        let (a, b) = (nodes[e[0] as usize], nodes[e[1] as usize]);
        (0..3)
            .map(|k| (a[k] as f64 - b[k] as f64).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let lengths: Vec<f64> = edges.iter().map(len).collect();
    let tau = lengths.iter().sum::<f64>() / lengths.len() as f64;
    // Per node: has an edge, has a short edge, has a long edge.
    let mut any = vec![false; nodes.len()];
    let mut short = vec![false; nodes.len()];
    let mut long = vec![false; nodes.len()];
    for (e, &l) in edges.iter().zip(&lengths) {
        for &v in e {
            any[v as usize] = true;
            if l <= tau {
                short[v as usize] = true;
            } else {
                long[v as usize] = true;
            }
        }
    }
    let picked = (0..nodes.len())
        .filter(|&i| match rule {
            InterestRule::R1 => short[i],
            InterestRule::R2 => any[i] && !long[i],
        })
        .map(|i| i as u32)
        .collect();
    (picked, tau)
}

/// How interest nodes become output points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Output {
    /// Every interest node (the paper's).
    Nodes,
    /// One node per dense region: the connected components of the interest nodes joined by
    /// their short edges, each represented by its node of smallest mean edge length.
    Clusters,
}

/// One representative per connected component of the subgraph of `interest` nodes and the
/// edges of length ≤ `tau` between them: the member nearest to the component's centroid
/// (ties by index), which is stable when the membership is. Returned ascending.
pub fn cluster_representatives(
    nodes: &[[f32; 3]],
    edges: &[[u32; 2]],
    interest: &[u32],
    tau: f64,
) -> Vec<u32> {
    let n = nodes.len();
    let p64 = |i: u32| nodes[i as usize].map(|c| c as f64);
    let dist2 = |a: [f64; 3], b: [f64; 3]| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>();
    let mut is_int = vec![false; n];
    for &i in interest {
        is_int[i as usize] = true;
    }
    let mut parent: Vec<usize> = (0..n).collect();
    for e in edges {
        if is_int[e[0] as usize]
            && is_int[e[1] as usize]
            && dist2(p64(e[0]), p64(e[1])).sqrt() <= tau
        {
            union(&mut parent, e[0] as usize, e[1] as usize);
        }
    }
    let mut sum = vec![[0f64; 4]; n];
    for &i in interest {
        let r = find(&mut parent, i as usize);
        let p = p64(i);
        for k in 0..3 {
            sum[r][k] += p[k];
        }
        sum[r][3] += 1.0;
    }
    let mut best: Vec<Option<(f64, u32)>> = vec![None; n];
    for &i in interest {
        let r = find(&mut parent, i as usize);
        let c = [0, 1, 2].map(|k| sum[r][k] / sum[r][3]);
        let d = dist2(p64(i), c);
        match best[r] {
            Some((bd, _)) if bd <= d => {}
            _ => best[r] = Some((d, i)),
        }
    }
    let mut out: Vec<u32> = best.iter().flatten().map(|&(_, i)| i).collect();
    out.sort_unstable();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chl_on_a_line_joins_neighbours_only() {
        // Nodes at x = 0, 1, 2, 3; samples densely on the segment [0, 3].
        let nodes = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [3.0, 0.0, 0.0],
        ];
        let samples: Vec<[f32; 3]> = (0..=300).map(|i| [i as f32 / 100.0, 0.0, 0.0]).collect();
        assert_eq!(chl_edges(&nodes, &samples), vec![[0, 1], [1, 2], [2, 3]]);
    }

    #[test]
    fn rules_on_a_hand_made_graph() {
        // Path 0-1-2-3 with lengths 1, 1, 4: tau = 2.
        let nodes = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [6.0, 0.0, 0.0],
        ];
        let edges = [[0, 1], [1, 2], [2, 3]];
        let (r1, tau) = interest_nodes(&nodes, &edges, InterestRule::R1);
        assert_eq!(tau, 2.0);
        assert_eq!(r1, vec![0, 1, 2]);
        let (r2, _) = interest_nodes(&nodes, &edges, InterestRule::R2);
        assert_eq!(r2, vec![0, 1]);
    }

    #[test]
    fn clusters_keep_the_central_node_of_each_region() {
        // Two tight triples far apart, joined by one long edge: tau = (1+1+7+1+1) / 5.
        let nodes = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [9.0, 0.0, 0.0],
            [10.0, 0.0, 0.0],
            [11.0, 0.0, 0.0],
        ];
        let edges = [[0, 1], [1, 2], [2, 3], [3, 4], [4, 5]];
        let (int, tau) = interest_nodes(&nodes, &edges, InterestRule::R1);
        assert_eq!(tau, 11.0 / 5.0);
        assert_eq!(int, vec![0, 1, 2, 3, 4, 5]);
        // Components {0,1,2} and {3,4,5}: centroids at 1 and 10.
        assert_eq!(
            cluster_representatives(&nodes, &edges, &int, tau),
            vec![1, 4]
        );
    }

    #[test]
    fn principal_plane_of_a_tilted_grid() {
        // Points on the plane z = x + y: the normal (1, 1, -1)/√3 is orthogonal to both
        // leading axes.
        let pts: Vec<[f32; 3]> = (0..100)
            .map(|i| {
                let (x, y) = ((i % 10) as f32, (i / 10) as f32 * 0.5);
                [x, y, x + y]
            })
            .collect();
        let (_, axes) = principal_axes(&pts);
        let nrm = [1.0, 1.0, -1.0].map(|v: f64| v / 3f64.sqrt());
        for a in axes {
            let dot: f64 = (0..3).map(|k| a[k] * nrm[k]).sum();
            let len: f64 = (0..3).map(|k| a[k] * a[k]).sum();
            assert!(dot.abs() < 1e-9, "{a:?}");
            assert!((len - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn delaunay_of_a_square_has_five_edges() {
        let nodes = [
            [0.0, 0.0, 5.0],
            [1.0, 0.0, 5.0],
            [0.0, 2.0, 5.0],
            [1.1, 2.0, 5.0],
        ];
        let e = delaunay2d_edges(&nodes);
        assert_eq!(e.len(), 5);
        for side in [[0, 1], [0, 2], [1, 3], [2, 3]] {
            assert!(e.contains(&side), "{side:?} in {e:?}");
        }
    }
}
