//! Point sets drawn from a mesh: the sparse cloud the neural gas trains on, and the dense
//! deterministic surface samples that reveal the gas's topology.
//!
//! Reference: Cretu & Payeur, "3D object modeling with neural gas based selective
//! densification of surface meshes" (the sparse cloud O, "uniform decimation"), and for
//! the surface samples the area-proportional face sampling with carry-over of Metro
//! (Cignoni, Rocchini, Scopigno 1998).
//!
//! - [`SparseCloud::RandomVertices`] (U1): a seeded uniform random subset of NS distinct
//!   vertices (partial Fisher–Yates over the candidate vertices).
//! - [`SparseCloud::Decimate`] (U2): plain quadric decimation to NS vertices with endpoint
//!   placement, so every point is an input vertex (needs the simplifier).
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
        SparseCloud::Decimate => decimated_cloud(mesh, candidates, ns, prereduce),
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
fn decimated_cloud(mesh: &Mesh, candidates: &[u32], ns: usize, prereduce: f64) -> Result<Vec<u32>> {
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
            let t0 = std::time::Instant::now();
            let (m, o) = cluster_vertices(mesh, candidates, (prereduce * ns as f64) as usize);
            if std::env::var("DENSIFY_T").is_ok() {
                eprintln!("  cluster {:.1} ms", t0.elapsed().as_secs_f64() * 1e3);
            }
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
    let opts = SimplifyOptions::default().faces(target.max(4));
    let t0 = std::time::Instant::now();
    let s = simplify(work, &[], &opts)?;
    if std::env::var("DENSIFY_T").is_ok() {
        eprintln!(
            "  simplify {} -> {} faces {:.1} ms",
            work.faces.len(),
            target,
            t0.elapsed().as_secs_f64() * 1e3
        );
    }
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
/// simplification of large polygonal models", SIGGRAPH 2000, restricted to input
/// vertices): a position-only proxy of `mesh` with about `clusters` vertices.
///
/// 1. Cubic cells of side h = √(A/`clusters`) (A the surface area), corrected once by
///    the occupied-cell count; vertices are grouped by cell (a sort by cell key).
/// 2. Every cluster sums the area-weighted plane quadrics of the faces around its
///    vertices; its representative is the member vertex of least quadric error (ties:
///    lower index), so features (tips, creases) keep a vertex on them.
/// 3. Faces whose corners fall in three different clusters become proxy faces (first
///    occurrence of each vertex triple kept). The proxy's vertex i is input vertex
///    `origin[i]`; vertices of clusters without a face are left out.
///
/// O(F + V log V), the per-element passes in parallel; the result does not depend on
/// the thread count.
pub fn cluster_vertices(mesh: &Mesh, candidates: &[u32], clusters: usize) -> (Mesh, Vec<u32>) {
    use crate::geom::{cross, dvec, norm, sub};
    use crate::simplify::quadric::Quadric;
    use rayon::prelude::*;
    // Work items of a fixed size, reduced in order: sums do not depend on the threads.
    const CHUNK: usize = 1 << 15;
    let pos = &mesh.positions;
    let corners = |f: &[u32; 3]| f.map(|v| dvec(pos[mesh.weld_id(v) as usize]));
    // The area only sets the trial cell size (corrected below): every 8th face is enough.
    let area2: f64 = 8.0
        * mesh
            .faces
            .par_chunks(CHUNK)
            .map(|c| {
                c.iter()
                    .step_by(8)
                    .map(|f| {
                        let [a, b, c] = corners(f);
                        norm(cross(sub(b, a), sub(c, a)))
                    })
                    .sum::<f64>()
            })
            .collect::<Vec<f64>>()
            .iter()
            .sum::<f64>();
    let (lo, hi) = candidates
        .par_chunks(CHUNK)
        .map(|c| {
            let mut lo = [f64::INFINITY; 3];
            let mut hi = [f64::NEG_INFINITY; 3];
            for &v in c {
                for k in 0..3 {
                    lo[k] = lo[k].min(pos[v as usize][k] as f64);
                    hi[k] = hi[k].max(pos[v as usize][k] as f64);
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
    let clusters = clusters.max(1) as f64;
    let ext = [0, 1, 2].map(|k| (hi[k] - lo[k]).max(0.0));
    let dims = |h: f64| ext.map(|e| (e / h).floor() as usize + 1);
    let n_cells = |h: f64| dims(h).iter().map(|&d| d as f64).product::<f64>();
    // A dense cell table: at most `MAX_CELLS` cells (the cells grow when the box is
    // much larger than the surface would need).
    const MAX_CELLS: f64 = (1 << 23) as f64;
    let fit = |mut h: f64| {
        h = h
            .max(ext.iter().cloned().fold(0.0, f64::max) / 1e6)
            .max(f64::MIN_POSITIVE);
        while n_cells(h) > MAX_CELLS {
            h *= 1.25;
        }
        h
    };
    let cells_of = |h: f64| -> Vec<u32> {
        let d = dims(h);
        candidates
            .par_iter()
            .with_min_len(CHUNK)
            .map(|&v| {
                let p = pos[v as usize];
                let c = [0, 1, 2].map(|k| (((p[k] as f64 - lo[k]) / h) as usize).min(d[k] - 1));
                ((c[2] * d[1] + c[1]) * d[0] + c[0]) as u32
            })
            .collect()
    };
    // Occupied cells at a trial size; a surface's cell count goes like 1/h².
    let h0 = fit((area2 / 2.0 / clusters).sqrt());
    let mut bits = vec![0u64; (n_cells(h0) as usize).div_ceil(64)];
    for c in cells_of(h0) {
        bits[c as usize / 64] |= 1 << (c % 64);
    }
    let occupied: u64 = bits.iter().map(|w| w.count_ones() as u64).sum();
    drop(bits);
    let h = fit(h0 * (occupied as f64 / clusters).sqrt());
    // Cluster ids in order of first appearance in `candidates`.
    let mut table = vec![u32::MAX; n_cells(h) as usize];
    let mut cluster = vec![u32::MAX; pos.len()];
    let mut n_clusters = 0u32;
    for (&v, c) in candidates.iter().zip(cells_of(h)) {
        let id = &mut table[c as usize];
        if *id == u32::MAX {
            *id = n_clusters;
            n_clusters += 1;
        }
        cluster[v as usize] = *id;
    }
    drop(table);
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
    // Representative: least error within the cluster, ties to the lower vertex index.
    let mut best: Vec<(f64, u32)> = vec![(f64::INFINITY, u32::MAX); n_clusters];
    for &v in candidates {
        let c = cluster[v as usize] as usize;
        let e = q[c].eval(dvec(pos[v as usize]));
        if e < best[c].0 || (e == best[c].0 && v < best[c].1) {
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
