//! Point sets drawn from a mesh: the sparse cloud the neural gas trains on, and the dense
//! deterministic surface samples that reveal the gas's topology.
//!
//! Reference: Cretu & Payeur, "3D object modeling with neural gas based selective
//! densification of surface meshes" (the sparse cloud O, "uniform decimation"); for the
//! pre-pass of big meshes, P. Lindstrom, "Out-of-core simplification of large polygonal
//! models", SIGGRAPH 2000 (vertex clustering with quadric representatives); and for the
//! surface samples the area-proportional face sampling with carry-over of Metro
//! (Cignoni, Rocchini, Scopigno 1998).
//!
//! - [`SparseCloud::RandomVertices`] (U1): a seeded uniform random subset of NS distinct
//!   vertices (partial Fisher–Yates over the candidate vertices).
//! - [`SparseCloud::Decimate`] (U2): plain quadric decimation to NS vertices; the points
//!   are the surviving input vertices (needs the simplifier). With more than k·NS
//!   vertices (`prereduce` = k, default 1.5) the mesh is first reduced to about k·NS
//!   vertices by [`cluster_vertices`] in O(F + V), and the decimation runs on that proxy.
//! - [`surface_samples`]: face f gets ⌊carry + area(f)·ρ⌋ points, ρ = count / total area,
//!   the fractional part carried to the next face; inside a face the points follow the
//!   R2 low-discrepancy sequence folded into the triangle. No RNG, rotation- and
//!   scale-equivariant up to rounding.

use crate::simplify::{simplify, SimplifyOptions};
use crate::{Error, Mesh, Result};
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};
use serde::{Deserialize, Serialize};

/// How the sparse cloud O is obtained from the mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SparseCloud {
    /// U1: a seeded uniform random subset of the vertices.
    RandomVertices,
    /// U2: plain quadric decimation to NS vertices, endpoint placement.
    Decimate,
}

/// Salt separating the clustering seeds from the other uses of the detection seed.
const CLUSTER_SALT: u64 = 0x5851_f42d_4c95_7f2d;

/// A uniform integer in `0..n` from a 64-bit draw (multiply-shift; portable and exact).
#[inline]
pub(crate) fn below(rng: &mut ChaCha8Rng, n: usize) -> usize {
    ((rng.next_u64() as u128 * n as u128) >> 64) as usize
}

/// A seeded uniform random subset of `count` items of `from` (partial Fisher–Yates), in
/// draw order. `count` is clamped to `from.len()`.
pub fn random_subset(from: &[u32], count: usize, seed: u64) -> Vec<u32> {
    let mut pool = from.to_vec();
    let count = count.min(pool.len());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for i in 0..count {
        let j = i + below(&mut rng, pool.len() - i);
        pool.swap(i, j);
    }
    pool.truncate(count);
    pool
}

/// The sparse cloud: indices of `ns` input vertices chosen among `candidates`.
pub fn sparse_cloud(
    mesh: &Mesh,
    candidates: &[u32],
    ns: usize,
    method: SparseCloud,
    seed: u64,
    prereduce: f64,
) -> Result<Vec<u32>> {
    match method {
        SparseCloud::RandomVertices => Ok(random_subset(candidates, ns, seed)),
        SparseCloud::Decimate => decimated_cloud(mesh, candidates, ns, prereduce, seed),
    }
}

/// U2: the vertices that survive plain quadric edge collapse (no frozen faces) of the
/// whole mesh down to about `ns` vertices (face target F·ns/V). The points are the
/// surviving input vertices at their original positions, so every point is a vertex of
/// the mesh. Sorted ascending.
///
/// With `prereduce` = k > 0 and more than k·`ns` candidate vertices, the mesh is first
/// reduced by [`cluster_vertices`] to about k·`ns` vertices (one O(F) pass), and the
/// decimation runs on that proxy.
fn decimated_cloud(
    mesh: &Mesh,
    candidates: &[u32],
    ns: usize,
    prereduce: f64,
    seed: u64,
) -> Result<Vec<u32>> {
    if mesh.faces.is_empty() {
        return Err(Error::input(
            "sparse cloud by decimation needs faces; use the random vertex subset",
        ));
    }
    if ns >= candidates.len() {
        return Ok(candidates.to_vec());
    }
    let proxy;
    let (work, origin, verts): (&Mesh, Option<Vec<u32>>, usize) =
        if prereduce > 0.0 && candidates.len() as f64 > prereduce * ns as f64 {
            let (m, o) = cluster_vertices(mesh, candidates, (prereduce * ns as f64) as usize, seed);
            proxy = m;
            let v = o.len();
            (&proxy, Some(o), v)
        } else {
            (mesh, None, candidates.len())
        };
    if ns >= verts || work.faces.is_empty() {
        let mut all = origin.unwrap_or_else(|| candidates.to_vec());
        all.sort_unstable();
        return Ok(all);
    }
    let target = (work.faces.len() as f64 * ns as f64 / verts as f64).round() as usize;
    // The cloud's defaults were measured with QSlim's boundary weight (1000); it is
    // pinned so the detector does not follow the simplifier's default.
    let opts = SimplifyOptions::default()
        .faces(target.max(4))
        .boundary_weight(1000.0);
    let s = simplify(work, &[], &opts)?;
    let mut out: Vec<u32> = match &origin {
        Some(o) => s.vertex_origin.iter().map(|&v| o[v as usize]).collect(),
        None => s
            .vertex_origin
            .iter()
            .map(|&v| mesh.weld_id(v))
            .filter(|v| candidates.binary_search(v).is_ok())
            .collect(),
    };
    out.sort_unstable();
    out.dedup();
    Ok(out)
}

/// Vertex clustering with quadric representatives (after Lindstrom, "Out-of-core
/// simplification of large polygonal models", SIGGRAPH 2000, with clusters grown over the
/// mesh instead of a spatial grid, and representatives restricted to input vertices): a
/// position-only proxy of `mesh` with about `clusters` vertices.
///
/// 1. `clusters` seed vertices (a seeded random subset of `candidates`) grow regions by
///    a multi-source breadth-first search over the mesh edges (FIFO, seeds in draw
///    order); a vertex left unreached (a component without a seed) seeds a new region.
///    Only connectivity is used, so the regions do not move with rotation or scaling.
/// 2. Every cluster sums the area-weighted plane quadrics of the faces around its
///    vertices; its representative is the member vertex of least quadric error (near
///    ties, within 10⁻⁹ of the cluster's area², go to the lower index), so features
///    (tips, creases) keep a vertex on them.
/// 3. Faces whose corners fall in three different clusters become proxy faces (first
///    occurrence of each vertex triple kept). The proxy's vertex i is input vertex
///    `origin[i]`; vertices of clusters without a face are left out.
///
/// O(F + V); the face passes run in parallel, the search is sequential, and the result
/// does not depend on the thread count.
pub fn cluster_vertices(
    mesh: &Mesh,
    candidates: &[u32],
    clusters: usize,
    seed: u64,
) -> (Mesh, Vec<u32>) {
    use crate::geom::{cross, dvec, norm, sub};
    use crate::simplify::quadric::Quadric;
    use rayon::prelude::*;
    let pos = &mesh.positions;
    let n = pos.len();
    let corners = |f: &[u32; 3]| f.map(|v| dvec(pos[mesh.weld_id(v) as usize]));
    // Vertex adjacency (weld ids) in compressed rows; repeated neighbours are harmless.
    let mut start = vec![0u32; n + 1];
    for f in &mesh.faces {
        for &v in f {
            start[mesh.weld_id(v) as usize + 1] += 2;
        }
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut adj = vec![0u32; start[n] as usize];
    for f in &mesh.faces {
        let w = f.map(|v| mesh.weld_id(v));
        for j in 0..3 {
            let (a, b, c) = (w[j], w[(j + 1) % 3], w[(j + 2) % 3]);
            let at = &mut fill[a as usize];
            adj[*at as usize] = b;
            adj[*at as usize + 1] = c;
            *at += 2;
        }
    }
    drop(fill);
    // Multi-source breadth-first regions.
    let mut cluster = vec![u32::MAX; n];
    let mut queue: std::collections::VecDeque<u32> = std::collections::VecDeque::new();
    let mut n_clusters = 0u32;
    let seeds = random_subset(candidates, clusters.max(1), seed ^ CLUSTER_SALT);
    let mut grow =
        |seeds: &mut dyn Iterator<Item = u32>, cluster: &mut Vec<u32>, n_clusters: &mut u32| {
            for s in seeds {
                if cluster[s as usize] == u32::MAX {
                    cluster[s as usize] = *n_clusters;
                    *n_clusters += 1;
                    queue.push_back(s);
                }
            }
            while let Some(v) = queue.pop_front() {
                let c = cluster[v as usize];
                for &u in &adj[start[v as usize] as usize..start[v as usize + 1] as usize] {
                    if cluster[u as usize] == u32::MAX {
                        cluster[u as usize] = c;
                        queue.push_back(u);
                    }
                }
            }
        };
    grow(&mut seeds.into_iter(), &mut cluster, &mut n_clusters);
    for &v in candidates {
        if cluster[v as usize] == u32::MAX {
            grow(&mut std::iter::once(v), &mut cluster, &mut n_clusters);
        }
    }
    drop(adj);
    let n_clusters = n_clusters as usize;
    let ids = |f: &[u32; 3]| f.map(|v| cluster[mesh.weld_id(v) as usize]);
    // Face quadrics into the clusters of their corners (each cluster once per face):
    // a dense partial sum per part (`PARTS` parts, a function of the face count only),
    // the parts added in order.
    const PARTS: usize = 16;
    let part_len = mesh.faces.len().div_ceil(PARTS).max(1);
    let partial: Vec<Vec<Quadric>> = mesh
        .faces
        .par_chunks(part_len)
        .map(|chunk| {
            let mut q = vec![Quadric::default(); n_clusters];
            for f in chunk {
                let [a, b, c] = corners(f);
                let n = cross(sub(b, a), sub(c, a));
                let len = norm(n);
                if len <= 0.0 {
                    continue;
                }
                let u = n.map(|x| x / len);
                let d = -(u[0] * a[0] + u[1] * a[1] + u[2] * a[2]);
                let fq = Quadric::from_plane(u, d, len / 2.0);
                let cs = ids(f);
                for (j, &cj) in cs.iter().enumerate() {
                    if cj != u32::MAX && !cs[..j].contains(&cj) {
                        q[cj as usize].add_assign(&fq);
                    }
                }
            }
            q
        })
        .collect();
    let mut q = vec![Quadric::default(); n_clusters];
    for part in &partial {
        for (acc, p) in q.iter_mut().zip(part) {
            acc.add_assign(p);
        }
    }
    drop(partial);
    // Representative: least error within the cluster. Errors closer than a relative
    // 1e-9 of the cluster's scale (area², the error of a displacement by its own size)
    // count as ties and go to the lower vertex index (`candidates` is ascending), so
    // rounding noise on flat parts cannot pick a different vertex after a rotation or
    // scaling.
    let mut best: Vec<(f64, u32)> = vec![(f64::INFINITY, u32::MAX); n_clusters];
    for &v in candidates {
        let c = cluster[v as usize] as usize;
        if c >= n_clusters {
            continue;
        }
        let a = q[c].0[0] + q[c].0[3] + q[c].0[5];
        let e = q[c].eval(dvec(pos[v as usize]));
        if best[c].1 == u32::MAX || e < best[c].0 - 1e-9 * a * a {
            best[c] = (e, v);
        }
    }
    // Proxy faces: corners in three clusters; of faces with the same cluster triple the
    // first one (in face order) is kept.
    let mut tri: Vec<(u64, u32)> = mesh
        .faces
        .par_iter()
        .enumerate()
        .filter_map(|(fi, f)| {
            let cs = ids(f);
            if cs.contains(&u32::MAX) || cs[0] == cs[1] || cs[1] == cs[2] || cs[0] == cs[2] {
                return None;
            }
            let mut t = cs.map(|c| c as u64);
            t.sort_unstable();
            // Cluster ids are below the vertex count, and 3 × 21 bits cover 2M clusters.
            (n_clusters <= 1 << 21).then_some(((t[0] << 42) | (t[1] << 21) | t[2], fi as u32))
        })
        .collect();
    tri.par_sort_unstable();
    tri.dedup_by_key(|e| e.0);
    let mut kept: Vec<u32> = tri.into_iter().map(|e| e.1).collect();
    kept.sort_unstable();
    // Proxy vertices numbered in order of first use.
    let mut proxy_id = vec![u32::MAX; n_clusters];
    let mut origin = Vec::new();
    let faces: Vec<[u32; 3]> = kept
        .iter()
        .map(|&fi| {
            ids(&mesh.faces[fi as usize]).map(|c| {
                let id = &mut proxy_id[c as usize];
                if *id == u32::MAX {
                    *id = origin.len() as u32;
                    origin.push(best[c as usize].1);
                }
                *id
            })
        })
        .collect();
    let positions = origin.iter().map(|&v| pos[v as usize]).collect();
    (Mesh::from_triangles(positions, faces), origin)
}

/// `count` deterministic area-stratified points on the faces of `mesh` (see the module
/// docs). A mesh without faces or area yields the positions of `fallback` vertices.
pub fn surface_samples(mesh: &Mesh, count: usize, fallback: &[u32]) -> Vec<[f32; 3]> {
    use rayon::prelude::*;
    // Areas in parallel (each face on its own), summed in face order: the same total on
    // any thread count.
    let area: Vec<f64> = mesh.faces.par_iter().map(|f| mesh.face_area(f)).collect();
    let total: f64 = area.iter().sum();
    if total.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) || count == 0 {
        return fallback
            .iter()
            .map(|&v| mesh.positions[v as usize])
            .collect();
    }
    // R2 sequence (Roberts): alpha = (1/g, 1/g²), g the plastic number.
    const G: f64 = 1.324_717_957_244_746;
    const A1: f64 = 1.0 / G;
    const A2: f64 = 1.0 / (G * G);
    let rho = count as f64 / total;
    let mut out = Vec::with_capacity(count + 1);
    let mut carry = 0.0f64;
    for (f, &a) in mesh.faces.iter().zip(&area) {
        let want = carry + a * rho;
        let n = want.floor();
        carry = want - n;
        let n = n as usize;
        if n == 0 {
            continue;
        }
        let [p0, p1, p2] = f.map(|v| {
            let p = mesh.positions[v as usize];
            [p[0] as f64, p[1] as f64, p[2] as f64]
        });
        for j in 0..n {
            let k = (j + 1) as f64;
            let mut u = (0.5 + k * A1).fract();
            let mut v = (0.5 + k * A2).fract();
            if u + v > 1.0 {
                u = 1.0 - u;
                v = 1.0 - v;
            }
            let mut q = [0f32; 3];
            for c in 0..3 {
                q[c] = (p0[c] + u * (p1[c] - p0[c]) + v * (p2[c] - p0[c])) as f32;
            }
            out.push(q);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn random_subset_is_distinct_seeded_and_clamped() {
        let from: Vec<u32> = (0..100).collect();
        let a = random_subset(&from, 30, 7);
        let b = random_subset(&from, 30, 7);
        assert_eq!(a, b);
        let mut s = a.clone();
        s.sort_unstable();
        s.dedup();
        assert_eq!(s.len(), 30);
        assert_ne!(a, random_subset(&from, 30, 8));
        assert_eq!(random_subset(&from, 500, 1).len(), 100);
    }

    /// A closed, finely tessellated unit sphere (latitude–longitude grid).
    fn sphere(rings: usize) -> Mesh {
        let mut pos = vec![[0.0, 0.0, 1.0]];
        for i in 1..rings {
            let th = std::f32::consts::PI * i as f32 / rings as f32;
            for j in 0..2 * rings {
                let ph = std::f32::consts::PI * j as f32 / rings as f32;
                pos.push([th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()]);
            }
        }
        pos.push([0.0, 0.0, -1.0]);
        let m = 2 * rings as u32;
        let at = |i: u32, j: u32| 1 + (i - 1) * m + j % m;
        let south = pos.len() as u32 - 1;
        let mut faces = Vec::new();
        for j in 0..m {
            faces.push([0, at(1, j), at(1, j + 1)]);
            faces.push([south, at(rings as u32 - 1, j + 1), at(rings as u32 - 1, j)]);
            for i in 1..rings as u32 - 1 {
                faces.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                faces.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
        Mesh::from_triangles(pos, faces)
    }

    #[test]
    fn clustering_gives_a_clean_proxy_of_input_vertices() {
        let m = sphere(60);
        let cand: Vec<u32> = (0..m.positions.len() as u32).collect();
        let (proxy, origin) = cluster_vertices(&m, &cand, 500, 0);
        // About the asked number of clusters (one correction of the cell size).
        assert!((250..=1000).contains(&origin.len()), "{}", origin.len());
        let mut o = origin.clone();
        o.sort_unstable();
        o.dedup();
        assert_eq!(o.len(), origin.len(), "a vertex represents two clusters");
        for (p, &v) in proxy.positions.iter().zip(&origin) {
            assert_eq!(*p, m.positions[v as usize]);
        }
        let mut seen = std::collections::HashSet::new();
        for f in &proxy.faces {
            assert!(f.iter().all(|&v| (v as usize) < origin.len()));
            assert!(f[0] != f[1] && f[1] != f[2] && f[0] != f[2]);
            let mut t = *f;
            t.sort_unstable();
            assert!(seen.insert(t), "duplicate face {f:?}");
        }
        // The proxy still wraps the sphere: its area is close to 4π.
        let area: f64 = proxy.faces.iter().map(|f| proxy.face_area(f)).sum();
        let want = 4.0 * std::f64::consts::PI;
        assert!((area / want - 1.0).abs() < 0.15, "area {area}");
        // The decimated cloud of the proxy: `ns` input vertices, about.
        let cloud = decimated_cloud(&m, &cand, 300, 1.5, 0).unwrap();
        assert!((280..=320).contains(&cloud.len()), "{}", cloud.len());
        assert!(cloud.windows(2).all(|w| w[0] < w[1]));
        assert!(cloud.iter().all(|v| origin.contains(v) || cand.contains(v)));
    }

    #[test]
    fn surface_samples_follow_area() {
        // Two triangles, areas 0.5 and 1.5: 100 samples split 25 / 75.
        let m = Mesh::from_triangles(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [10.0, 0.0, 0.0],
                [13.0, 0.0, 0.0],
                [10.0, 1.0, 0.0],
            ],
            vec![[0, 1, 2], [3, 4, 5]],
        );
        let s = surface_samples(&m, 100, &[]);
        assert_eq!(s.len(), 100);
        let first = s.iter().filter(|p| p[0] < 5.0).count();
        assert_eq!(first, 25);
        for p in &s[..25] {
            assert!(p[0] >= 0.0 && p[1] >= 0.0 && p[0] + p[1] <= 1.0 + 1e-6);
        }
    }
}
