//! The cotangent Laplacian and the vertex mass (area) matrices.
//!
//! References: U. Pinkall, K. Polthier, "Computing discrete minimal surfaces and their
//! conjugates", Experimental Mathematics 2(1), 1993 (the cotangent stiffness matrix);
//! M. Meyer, M. Desbrun, P. Schröder, A. Barr, "Discrete differential-geometry
//! operators for triangulated 2-manifolds", VisMath 2002 (the mixed Voronoi area and
//! the mean-curvature normal).
//!
//! Stiffness W (positive semi-definite, the sign convention of METHOD §3):
//! W_ij = −½(cot α_ij + cot β_ij) for an edge ij with opposite angles α, β (one angle on
//! a boundary edge, all of them on a non-manifold edge), W_ii = −Σ_j W_ij, so every row
//! sums to zero and W is symmetric. Faces repeating a weld id and faces of zero area
//! contribute nothing (their cotangents are undefined).
//!
//! Outline: the cotangents of every face in parallel (per-face results), then one
//! sequential pass adds them onto the topology's sorted edges, and the CSR rows are
//! laid out from the edge list: the same matrix on any thread count.

use super::Surface;
use crate::geom::{cross, dot, norm, sub};
use rayon::prelude::*;

/// A symmetric sparse matrix in compressed sparse row form, every row's columns
/// ascending, the diagonal included.
#[derive(Debug, Clone, PartialEq)]
pub struct SparseSym {
    /// Row `i` is `cols[offsets[i]..offsets[i + 1]]`.
    pub offsets: Vec<u32>,
    /// Column of every stored entry.
    pub cols: Vec<u32>,
    /// Value of every stored entry.
    pub vals: Vec<f64>,
}

impl SparseSym {
    /// Number of rows (= columns).
    pub fn size(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Row `i` as (columns, values).
    #[inline]
    pub fn row(&self, i: usize) -> (&[u32], &[f64]) {
        let (s, e) = (self.offsets[i] as usize, self.offsets[i + 1] as usize);
        (&self.cols[s..e], &self.vals[s..e])
    }

    /// The entry (i, j), 0 when not stored.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let (c, v) = self.row(i);
        c.binary_search(&(j as u32)).map_or(0.0, |k| v[k])
    }

    /// y = M x for `k`-component vectors stored row by row (`x.len() == size()·k`).
    pub fn mul_vec(&self, x: &[f64], k: usize) -> Vec<f64> {
        let mut y = vec![0.0; x.len()];
        y.par_chunks_mut(k).enumerate().for_each(|(i, yi)| {
            let (c, v) = self.row(i);
            for (&j, &w) in c.iter().zip(v) {
                for (d, yd) in yi.iter_mut().enumerate() {
                    *yd += w * x[j as usize * k + d];
                }
            }
        });
        y
    }
}

/// How vertex areas are assigned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MassKind {
    /// A third of every incident face's area (the lumped mass).
    Barycentric,
    /// Meyer et al.'s mixed Voronoi area: the Voronoi region inside non-obtuse faces,
    /// half (at the obtuse corner) or a quarter (elsewhere) of obtuse faces.
    MixedVoronoi,
}

/// The cotangents of a face's angles at its corners (0 for a degenerate face).
fn face_cotangents(p: [[f64; 3]; 3]) -> [f64; 3] {
    let mut c = [0.0; 3];
    let twice_area = norm(cross(sub(p[1], p[0]), sub(p[2], p[0])));
    if !twice_area.is_finite() || twice_area <= 0.0 {
        return c;
    }
    for (k, ck) in c.iter_mut().enumerate() {
        let (a, b) = (sub(p[(k + 1) % 3], p[k]), sub(p[(k + 2) % 3], p[k]));
        *ck = dot(a, b) / twice_area;
    }
    c
}

impl Surface<'_> {
    /// The positions of face `f`'s corners, `None` when it repeats a weld id.
    #[inline]
    pub(crate) fn corners(&self, f: usize) -> Option<[[f64; 3]; 3]> {
        let t = self.topo.faces[f];
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            return None;
        }
        Some(t.map(|v| self.pos[v as usize]))
    }

    /// The cotangent stiffness matrix W (see the module docs), over every weld id.
    pub fn cotan_laplacian(&self) -> SparseSym {
        let topo = &self.topo;
        let n = topo.vertex_count();
        let cots: Vec<[f64; 3]> = (0..topo.faces.len())
            .into_par_iter()
            .map(|f| self.corners(f).map_or([0.0; 3], face_cotangents))
            .collect();
        // Side k of a face runs from corner k to k + 1; its opposite angle is at k + 2.
        let mut edge_w = vec![0.0f64; topo.edges.len()];
        for (f, c) in cots.iter().enumerate() {
            for k in 0..3 {
                let e = topo.face_edges[f][k];
                if e != u32::MAX {
                    edge_w[e as usize] += 0.5 * c[(k + 2) % 3];
                }
            }
        }
        // Edges are sorted by (a, b) with a < b, so row i receives its entries j < i
        // (from edges (j, i)) before its entries j > i (from edges (i, j)), each in
        // ascending order: filling the slots in edge order keeps every row sorted, with
        // the diagonal's slot reserved after the entries below it.
        let mut below = vec![0u32; n];
        let mut count = vec![1u32; n];
        for &[a, b] in &topo.edges {
            count[a as usize] += 1;
            count[b as usize] += 1;
            below[b as usize] += 1;
        }
        let mut offsets = vec![0u32; n + 1];
        for i in 0..n {
            offsets[i + 1] = offsets[i] + count[i];
        }
        let m = offsets[n] as usize;
        let mut cols = vec![0u32; m];
        let mut vals = vec![0.0f64; m];
        let mut fill: Vec<u32> = offsets[..n].to_vec();
        for i in 0..n {
            cols[(offsets[i] + below[i]) as usize] = i as u32;
        }
        for (e, &[a, b]) in topo.edges.iter().enumerate() {
            for (r, c) in [(b as usize, a), (a as usize, b)] {
                let diag = (offsets[r] + below[r]) as usize;
                let mut k = fill[r] as usize;
                if k == diag {
                    k += 1;
                }
                cols[k] = c;
                vals[k] = -edge_w[e];
                vals[diag] += edge_w[e];
                fill[r] = k as u32 + 1;
            }
        }
        SparseSym {
            offsets,
            cols,
            vals,
        }
    }

    /// The area of every weld id's share of the surface (0 for unreferenced ids).
    pub fn vertex_areas(&self, kind: MassKind) -> Vec<f64> {
        let topo = &self.topo;
        let shares: Vec<[f64; 3]> = (0..topo.faces.len())
            .into_par_iter()
            .map(|f| match self.corners(f) {
                None => [0.0; 3],
                Some(p) => face_shares(p, kind),
            })
            .collect();
        let mut a = vec![0.0; topo.vertex_count()];
        for (f, s) in shares.iter().enumerate() {
            for k in 0..3 {
                a[topo.faces[f][k] as usize] += s[k];
            }
        }
        a
    }
}

/// Each corner's share of a face's area.
fn face_shares(p: [[f64; 3]; 3], kind: MassKind) -> [f64; 3] {
    let area = 0.5 * norm(cross(sub(p[1], p[0]), sub(p[2], p[0])));
    if !area.is_finite() || area <= 0.0 {
        return [0.0; 3];
    }
    match kind {
        MassKind::Barycentric => [area / 3.0; 3],
        MassKind::MixedVoronoi => {
            let c = face_cotangents(p);
            if let Some(obtuse) = (0..3).find(|&k| c[k] < 0.0) {
                let mut s = [area / 4.0; 3];
                s[obtuse] = area / 2.0;
                return s;
            }
            // Voronoi area of corner P = (|PR|² cot Q + |PQ|² cot R) / 8.
            let mut s = [0.0; 3];
            for (k, sk) in s.iter_mut().enumerate() {
                let (q, r) = ((k + 1) % 3, (k + 2) % 3);
                let pr = sub(p[r], p[k]);
                let pq = sub(p[q], p[k]);
                *sk = (dot(pr, pr) * c[q] + dot(pq, pq) * c[r]) / 8.0;
            }
            s
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;
    use crate::Mesh;

    #[test]
    fn right_triangle_weights_are_its_cotangents() {
        // Right angle at vertex 0, 45° at 1 and 2: cot = 0, 1, 1. Edge 12 is opposite
        // the right angle (weight 0), edges 01 and 02 are opposite a 45° angle (−½).
        let m = Mesh::from_triangles(
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            vec![[0, 1, 2]],
        );
        let s = Surface::new(&m).unwrap();
        let w = s.cotan_laplacian();
        // Positions are normalised, but cotangents do not depend on scale.
        assert_eq!(w.get(0, 1), -0.5);
        assert_eq!(w.get(0, 2), -0.5);
        assert!(w.get(1, 2).abs() < 1e-15);
        assert_eq!(w.get(0, 0), 1.0);
        // Barycentric: a third each; mixed Voronoi of a right triangle: the right
        // angle counts as non-obtuse, areas ¼ (corner 0) and ⅜, ⅜ of the face... here
        // the face is 0.5 in world units; in the normalised frame scale by 1/extent².
        let a = s.vertex_areas(MassKind::Barycentric);
        let area = 0.5 / (s.extent * s.extent);
        for &x in &a {
            assert!((x - area / 3.0).abs() < 1e-15);
        }
        let v = s.vertex_areas(MassKind::MixedVoronoi);
        assert!((v[0] - area / 2.0).abs() < 1e-15, "{v:?}");
        assert!((v[1] - area / 4.0).abs() < 1e-15);
        assert!((v.iter().sum::<f64>() - area).abs() < 1e-15);
    }

    #[test]
    fn laplacian_is_symmetric_with_zero_row_sums_and_annihilates_linear_functions() {
        let m = shapes::icosphere(3, 1.0);
        let s = Surface::new(&m).unwrap();
        let w = s.cotan_laplacian();
        for i in 0..w.size() {
            let (c, v) = w.row(i);
            assert!(c.windows(2).all(|p| p[0] < p[1]));
            assert!(v.iter().sum::<f64>().abs() < 1e-12);
            for (&j, &x) in c.iter().zip(v) {
                assert_eq!(x, w.get(j as usize, i));
            }
            assert!(w.get(i, i) > 0.0);
        }
        // x ↦ xᵀWx is the Dirichlet energy: ≥ 0, 0 for constants.
        let ones = vec![1.0; w.size()];
        assert!(w.mul_vec(&ones, 1).iter().all(|y| y.abs() < 1e-12));
        // On a flat grid the cotangent Laplacian of a linear function vanishes at
        // interior vertices (linear precision).
        let mut pos = Vec::new();
        let k = 7u32;
        for j in 0..k {
            for i in 0..k {
                pos.push([i as f32 + 0.3 * (j % 2) as f32, j as f32 * 0.9, 0.0]);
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
        let g = Mesh::from_triangles(pos, faces);
        let s = Surface::new(&g).unwrap();
        let w = s.cotan_laplacian();
        let f: Vec<f64> = s
            .pos
            .iter()
            .map(|p| 2.0 * p[0] - 3.0 * p[1] + 0.5)
            .collect();
        let y = w.mul_vec(&f, 1);
        let topo = &s.topo;
        let boundary: std::collections::HashSet<u32> = topo
            .boundary_edges
            .iter()
            .flat_map(|&e| topo.edges[e as usize])
            .collect();
        for v in 0..y.len() as u32 {
            if !boundary.contains(&v) {
                assert!(y[v as usize].abs() < 1e-12, "{v}: {}", y[v as usize]);
            }
        }
    }

    #[test]
    fn areas_add_up_to_the_surface_area() {
        let m = shapes::icosphere(2, 3.0);
        let s = Surface::new(&m).unwrap();
        let total = m.area() / (s.extent * s.extent);
        for kind in [MassKind::Barycentric, MassKind::MixedVoronoi] {
            let a = s.vertex_areas(kind);
            assert!(((a.iter().sum::<f64>() - total) / total).abs() < 1e-12);
            assert!(a.iter().all(|&x| x > 0.0));
        }
    }
}
