//! Generated meshes for tests, benchmarks and examples.
//!
//! `icosphere`: the regular icosahedron, each subdivision splitting every triangle into
//! four at its edge midpoints, then every vertex projected onto the sphere (in f64,
//! rounded to f32 once). Level k has 20·4^k faces and 10·4^k + 2 vertices; vertex
//! numbering is the 12 icosahedron corners, then midpoints in order of creation.
//!
//! `subdivide`: the same 1-to-4 midpoint split of any mesh (no projection), which keeps
//! the input vertices' indices (ground truth and frozen sets stay valid on the result).

use super::Mesh;

/// An icosphere of `level` subdivisions with its vertices on the sphere of `radius`
/// around the origin; faces wind counter-clockwise seen from outside.
pub fn icosphere(level: u32, radius: f64) -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<[f64; 3]> = vec![
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    let mut f: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..level {
        f = split_faces(&mut v, &f, |p, q| {
            [
                (p[0] + q[0]) / 2.0,
                (p[1] + q[1]) / 2.0,
                (p[2] + q[2]) / 2.0,
            ]
        });
    }
    let pos = v
        .iter()
        .map(|p| {
            let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
            [
                (p[0] / l * radius) as f32,
                (p[1] / l * radius) as f32,
                (p[2] / l * radius) as f32,
            ]
        })
        .collect();
    Mesh::from_triangles(pos, f)
}

/// One 1-to-4 midpoint subdivision of `mesh` (positions only, faces unwelded as
/// given): the input vertices keep their indices, each edge's midpoint (rounded in f32)
/// is appended in order of first use, and every face is replaced by its three corner
/// triangles and the middle one, with the same orientation. Used to grow real meshes
/// for the scaling benchmarks.
pub fn subdivide(mesh: &Mesh) -> Mesh {
    let mut pos = mesh.positions.clone();
    let faces = split_faces(&mut pos, &mesh.faces, |p, q| {
        [
            (p[0] + q[0]) / 2.0,
            (p[1] + q[1]) / 2.0,
            (p[2] + q[2]) / 2.0,
        ]
    });
    Mesh::from_triangles(pos, faces)
}

/// Splits every face of `faces` into four at its edge midpoints, appending each edge's
/// midpoint `mid(p, q)` to `pos` in order of first use. Face (a, b, c) with midpoints
/// m₀ = ab, m₁ = bc, m₂ = ca becomes (a, m₀, m₂), (b, m₁, m₀), (c, m₂, m₁), (m₀, m₁, m₂).
fn split_faces<P: Copy>(
    pos: &mut Vec<P>,
    faces: &[[u32; 3]],
    mid: impl Fn(&P, &P) -> P,
) -> Vec<[u32; 3]> {
    let mut at = std::collections::HashMap::new();
    let mut out = Vec::with_capacity(faces.len() * 4);
    for tri in faces {
        let mut m = [0u32; 3];
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            m[k] = *at.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let p = mid(&pos[a as usize], &pos[b as usize]);
                pos.push(p);
                (pos.len() - 1) as u32
            });
        }
        out.extend([
            [tri[0], m[0], m[2]],
            [tri[1], m[1], m[0]],
            [tri[2], m[2], m[1]],
            m,
        ]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Topology;

    #[test]
    fn icosphere_counts_and_topology() {
        for k in 0..4 {
            let m = icosphere(k, 2.0);
            assert_eq!(m.faces.len(), 20 * 4usize.pow(k));
            assert_eq!(m.positions.len(), 10 * 4usize.pow(k) + 2);
            let t = Topology::build(&m).unwrap();
            assert!(t.is_closed_manifold());
            assert_eq!(t.genus(), Some(0));
            for p in &m.positions {
                let r = (p.iter().map(|&c| (c as f64).powi(2)).sum::<f64>()).sqrt();
                assert!((r - 2.0).abs() < 1e-6, "{r}");
            }
            // Outward winding: every face normal points away from the centre.
            for f in &m.faces {
                let n = m.face_normal(f);
                let c = m.positions[f[0] as usize];
                assert!(n[0] * c[0] as f64 + n[1] * c[1] as f64 + n[2] * c[2] as f64 > 0.0);
            }
        }
    }

    #[test]
    fn subdivide_keeps_the_input_vertices_and_shares_midpoints() {
        // Two triangles on the square [0,2]²; the diagonal 0–2 is shared.
        let m = Mesh::from_triangles(
            vec![
                [0.0, 0.0, 0.0],
                [2.0, 0.0, 0.0],
                [2.0, 2.0, 0.0],
                [0.0, 2.0, 0.0],
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        );
        let s = subdivide(&m);
        // Midpoints in order of first use: 01, 12, 20 (first face), then 23, 30.
        assert_eq!(
            s.positions,
            vec![
                [0.0, 0.0, 0.0],
                [2.0, 0.0, 0.0],
                [2.0, 2.0, 0.0],
                [0.0, 2.0, 0.0],
                [1.0, 0.0, 0.0],
                [2.0, 1.0, 0.0],
                [1.0, 1.0, 0.0],
                [1.0, 2.0, 0.0],
                [0.0, 1.0, 0.0],
            ]
        );
        assert_eq!(
            s.faces,
            vec![
                [0, 4, 6],
                [1, 5, 4],
                [2, 6, 5],
                [4, 5, 6],
                [0, 6, 8],
                [2, 7, 6],
                [3, 8, 7],
                [6, 7, 8],
            ]
        );
        let t = Topology::build(&s).unwrap();
        assert_eq!(t.boundary_edges.len(), 8);
        assert!(t.non_manifold_vertices.is_empty());
    }
}
