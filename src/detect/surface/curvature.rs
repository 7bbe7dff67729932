//! Vertex normals and discrete curvatures.
//!
//! References: M. Meyer, M. Desbrun, P. Schröder, A. Barr, "Discrete
//! differential-geometry operators for triangulated 2-manifolds", VisMath 2002 (mean
//! curvature normal, angle-defect Gaussian curvature, mixed Voronoi areas).
//!
//! - Normal: the sum of the incident faces' area-weighted normals (the cross products
//!   of their edges), normalised; zero for a vertex with no face of positive area.
//! - Mean curvature: the mean-curvature normal is
//!   K(v) = (1/A_v) Σ_j ½(cot α_vj + cot β_vj)(x_v − x_j) = (A⁻¹ W X)_v = 2 H(v) n(v), so
//!   H(v) = ½‖(A⁻¹ W X)_v‖, signed positive where K points along the vertex normal
//!   (convex parts of an outward-oriented surface: H = 1/r on a sphere of radius r).
//!   A is the mixed Voronoi area. At boundary vertices the formula keeps its boundary
//!   term (they read as strongly curved).
//! - Gaussian curvature: the angle defect (2π − Σθ) / A_v inside, (π − Σθ) / A_v on the
//!   boundary.
//!
//! All values are in the surface's normalised frame (unit extent): a curvature in
//! world units is the value divided by [`Surface::extent`].

use super::laplacian::MassKind;
use super::Surface;
use crate::geom::{cross, dot, norm, sub, unit};
use rayon::prelude::*;

impl Surface<'_> {
    /// Unit vertex normals (area-weighted face normals), per weld id; zero for
    /// unreferenced ids and vertices whose faces all have zero area.
    pub fn vertex_normals(&self) -> Vec<[f64; 3]> {
        let topo = &self.topo;
        let fnorm: Vec<[f64; 3]> = (0..topo.faces.len())
            .into_par_iter()
            .map(|f| match self.corners(f) {
                None => [0.0; 3],
                Some(p) => cross(sub(p[1], p[0]), sub(p[2], p[0])),
            })
            .collect();
        (0..topo.vertex_count() as u32)
            .into_par_iter()
            .map(|v| {
                let mut s = [0.0; 3];
                for &f in topo.vertex_faces(v) {
                    let n = fnorm[f as usize];
                    s = [s[0] + n[0], s[1] + n[1], s[2] + n[2]];
                }
                unit(s).unwrap_or([0.0; 3])
            })
            .collect()
    }

    /// The mean-curvature normal (A⁻¹ W X)_v = 2 H n (mixed Voronoi areas), per weld
    /// id; zero where the area is zero.
    pub fn mean_curvature_normals(&self) -> Vec<[f64; 3]> {
        let w = self.cotan_laplacian();
        let a = self.vertex_areas(MassKind::MixedVoronoi);
        let x: Vec<f64> = self.pos.iter().flatten().copied().collect();
        let wx = w.mul_vec(&x, 3);
        (0..a.len())
            .map(|v| {
                if a[v] > 0.0 {
                    [0, 1, 2].map(|k| wx[3 * v + k] / a[v])
                } else {
                    [0.0; 3]
                }
            })
            .collect()
    }

    /// Signed mean curvature H per weld id (see the module docs).
    pub fn mean_curvature(&self) -> Vec<f64> {
        let k = self.mean_curvature_normals();
        let n = self.vertex_normals();
        k.iter()
            .zip(&n)
            .map(|(k, n)| {
                let h = 0.5 * norm(*k);
                if dot(*k, *n) < 0.0 {
                    -h
                } else {
                    h
                }
            })
            .collect()
    }

    /// Gaussian curvature by the angle defect over the mixed Voronoi area, per weld
    /// id; zero where the area is zero.
    pub fn gaussian_curvature(&self) -> Vec<f64> {
        let topo = &self.topo;
        let n = topo.vertex_count();
        let mut angle = vec![0.0f64; n];
        for f in 0..topo.faces.len() {
            let Some(p) = self.corners(f) else { continue };
            for k in 0..3 {
                let a = sub(p[(k + 1) % 3], p[k]);
                let b = sub(p[(k + 2) % 3], p[k]);
                angle[topo.faces[f][k] as usize] += norm(cross(a, b)).atan2(dot(a, b));
            }
        }
        let mut boundary = vec![false; n];
        for &e in &topo.boundary_edges {
            for v in topo.edges[e as usize] {
                boundary[v as usize] = true;
            }
        }
        let area = self.vertex_areas(MassKind::MixedVoronoi);
        (0..n)
            .map(|v| {
                if area[v] > 0.0 {
                    let full = if boundary[v] {
                        std::f64::consts::PI
                    } else {
                        2.0 * std::f64::consts::PI
                    };
                    (full - angle[v]) / area[v]
                } else {
                    0.0
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;
    use crate::Mesh;

    #[test]
    fn sphere_curvatures_are_one_over_r_and_one_over_r_squared() {
        for r in [0.5, 3.0] {
            let m = shapes::icosphere(4, r);
            let s = Surface::new(&m).unwrap();
            // The frame's unit is the extent (2r for a sphere), so world curvature is
            // the value divided by the extent.
            let h: Vec<f64> = s.mean_curvature().iter().map(|h| h / s.extent).collect();
            let k: Vec<f64> = s
                .gaussian_curvature()
                .iter()
                .map(|k| k / (s.extent * s.extent))
                .collect();
            for v in 0..h.len() {
                assert!((h[v] * r - 1.0).abs() < 0.01, "H {} at {v}", h[v]);
                assert!((k[v] * r * r - 1.0).abs() < 0.02, "K {} at {v}", k[v]);
            }
            // Normals point away from the centre.
            for (v, n) in s.vertex_normals().iter().enumerate() {
                let p = unit(s.pos[v]).unwrap();
                assert!(dot(*n, p) > 0.999, "{v}");
            }
        }
        // Turning the faces inside out flips the normals and the sign of H, not K.
        let mut m = shapes::icosphere(3, 1.0);
        for f in &mut m.faces {
            f.swap(1, 2);
        }
        let s = Surface::new(&m).unwrap();
        assert!(s.mean_curvature().iter().all(|&h| h < 0.0));
        assert!(s.gaussian_curvature().iter().all(|&k| k > 0.0));
    }

    #[test]
    fn flat_interior_vertices_have_zero_curvature() {
        // A fan of six triangles around vertex 0 in the plane z = 0.
        let mut pos = vec![[0.0f32, 0.0, 0.0]];
        for i in 0..6 {
            let a = i as f32 * std::f32::consts::PI / 3.0;
            pos.push([a.cos(), a.sin(), 0.0]);
        }
        let faces: Vec<[u32; 3]> = (0..6).map(|i| [0, 1 + i, 1 + (i + 1) % 6]).collect();
        let m = Mesh::from_triangles(pos, faces);
        let s = Surface::new(&m).unwrap();
        assert!(s.mean_curvature()[0].abs() < 1e-6);
        assert!(s.gaussian_curvature()[0].abs() < 1e-5);
        assert_eq!(s.vertex_normals()[0], [0.0, 0.0, 1.0]);
        // Boundary vertex 1: angles 60° + 60°, defect π − 2π/3.
        let k1 = s.gaussian_curvature()[1];
        let a1 = s.vertex_areas(MassKind::MixedVoronoi)[1];
        assert!((k1 * a1 - std::f64::consts::PI / 3.0).abs() < 1e-6);
    }

    #[test]
    fn a_cube_corner_has_the_defect_of_three_right_angles() {
        // Corner 0 of a unit cube, with three unit squares around it (six triangles).
        let m = Mesh::from_triangles(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 1.0, 1.0],
                [0.0, 0.0, 1.0],
                [1.0, 0.0, 1.0],
            ],
            vec![
                [0, 2, 1],
                [0, 3, 2],
                [0, 4, 3],
                [0, 5, 4],
                [0, 1, 6],
                [0, 6, 5],
            ],
        );
        let s = Surface::new(&m).unwrap();
        let a = s.vertex_areas(MassKind::MixedVoronoi)[0];
        let defect = s.gaussian_curvature()[0] * a;
        assert!((defect - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        // The corner's normal is the diagonal direction, pointing out of the cube
        // (faces wind counter-clockwise seen from outside).
        let n = s.vertex_normals()[0];
        let d = -1.0 / 3f64.sqrt();
        for c in n {
            assert!((c - d).abs() < 1e-12, "{n:?}");
        }
    }
}
