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
) -> Result<Vec<u32>> {
    match method {
        SparseCloud::RandomVertices => Ok(random_subset(candidates, ns, seed)),
        SparseCloud::Decimate => decimated_cloud(mesh, candidates, ns),
    }
}

/// U2: the vertices that survive plain quadric edge collapse (no frozen faces) of the
/// whole mesh down to about `ns` vertices (face target F·ns/V). The points are the
/// surviving input vertices at their original positions, so every point is a vertex of
/// the mesh. Sorted ascending.
fn decimated_cloud(mesh: &Mesh, candidates: &[u32], ns: usize) -> Result<Vec<u32>> {
    if mesh.faces.is_empty() {
        return Err(Error::input(
            "sparse cloud by decimation needs faces; use the random vertex subset",
        ));
    }
    if ns >= candidates.len() {
        return Ok(candidates.to_vec());
    }
    let target = (mesh.faces.len() as f64 * ns as f64 / candidates.len() as f64).round() as usize;
    // The cloud's defaults were measured with QSlim's boundary weight (1000); it is
    // pinned so the detector does not follow the simplifier's default.
    let opts = SimplifyOptions::default()
        .faces(target.max(4))
        .boundary_weight(1000.0);
    let s = simplify(mesh, &[], &opts)?;
    let mut out: Vec<u32> = s
        .vertex_origin
        .iter()
        .map(|&v| mesh.weld_id(v))
        .filter(|v| candidates.binary_search(v).is_ok())
        .collect();
    out.sort_unstable();
    out.dedup();
    Ok(out)
}

/// `count` deterministic area-stratified points on the faces of `mesh` (see the module
/// docs). A mesh without faces or area yields the positions of `fallback` vertices.
pub fn surface_samples(mesh: &Mesh, count: usize, fallback: &[u32]) -> Vec<[f32; 3]> {
    let area: Vec<f64> = mesh.faces.iter().map(|f| mesh.face_area(f)).collect();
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
