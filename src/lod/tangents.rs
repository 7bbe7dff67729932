//! Per-vertex tangents for normal-mapped glTF output.
//!
//! Reference: M. Mikkelsen, "Simulation of Wrinkled Surfaces Revisited" (MSc thesis,
//! 2008) — MikkTSpace, the tangent space glTF 2.0 prescribes for normal textures
//! (specification §3.7.2.1) and the one normal maps are baked in; computed by the
//! `bevy_mikktspace` crate, a port of the reference implementation. Without a TANGENT
//! attribute every viewer would generate its own (the glTF-Validator warns that this
//! is not portable).
//!
//! The tangents are computed from the texture coordinates as glTF stores them (v
//! flipped from the mesh's OBJ convention, as the writer flips them), which is what a
//! viewer does when the attribute is missing (specification §3.7.2.1).
//!
//! Outline: MikkTSpace gives one tangent (xyz, handedness w = ±1) per face corner;
//! corners of a vertex whose tangents differ (UV seams, mirrored UVs) are split into
//! separate vertices, identical ones share a vertex. A mesh without normals first gets
//! area-weighted smooth normals over its welded vertices, since tangents are defined
//! against normals. Non-finite or zero tangents (degenerate UVs) are replaced by a unit
//! vector perpendicular to the normal, so the attribute is always unit length.

use crate::geom::{cross, dot, norm};
use crate::Mesh;
use std::collections::HashMap;

/// `mesh` with normals (computed when missing) and vertices split where corner
/// tangents differ, and the tangent of each vertex. `mesh` must have UVs.
pub(crate) fn with_tangents(mesh: &Mesh) -> (Mesh, Vec<[f32; 4]>) {
    let normals = mesh.normals.clone().unwrap_or_else(|| smooth_normals(mesh));
    let uvs = mesh
        .uvs
        .clone()
        .unwrap_or_else(|| vec![[0.0; 2]; mesh.vertex_count()]);
    let mut g = Corners {
        mesh,
        normals: &normals,
        uvs: &uvs,
        tangents: vec![[0.0; 4]; 3 * mesh.faces.len()],
    };
    if !bevy_mikktspace::generate_tangents(&mut g) {
        log::warn!("tangent generation failed; using tangents perpendicular to the normals");
    }
    let mut out = Mesh {
        faces: Vec::with_capacity(mesh.faces.len()),
        face_groups: mesh.face_groups.clone(),
        groups: mesh.groups.clone(),
        ..Mesh::default()
    };
    let (mut pos, mut nrm, mut uv, mut tan) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut index: HashMap<(u32, [u32; 4]), u32> = HashMap::new();
    for (fi, f) in mesh.faces.iter().enumerate() {
        let mut nf = [0u32; 3];
        for (k, &v) in f.iter().enumerate() {
            let t = unit_tangent(g.tangents[3 * fi + k], normals[v as usize]);
            let key = (v, t.map(f32::to_bits));
            nf[k] = *index.entry(key).or_insert_with(|| {
                pos.push(mesh.positions[v as usize]);
                nrm.push(normals[v as usize]);
                uv.push(uvs[v as usize]);
                tan.push(t);
                (pos.len() - 1) as u32
            });
        }
        out.faces.push(nf);
    }
    out.file_vertex_count = pos.len();
    out.positions = pos;
    out.normals = Some(nrm);
    out.uvs = Some(uv);
    (out, tan)
}

/// The face corners as MikkTSpace sees them.
struct Corners<'a> {
    mesh: &'a Mesh,
    normals: &'a [[f32; 3]],
    uvs: &'a [[f32; 2]],
    tangents: Vec<[f32; 4]>,
}

impl Corners<'_> {
    fn vertex(&self, face: usize, vert: usize) -> usize {
        self.mesh.faces[face][vert] as usize
    }
}

impl bevy_mikktspace::Geometry for Corners<'_> {
    fn num_faces(&self) -> usize {
        self.mesh.faces.len()
    }

    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }

    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.positions[self.vertex(face, vert)]
    }

    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.normals[self.vertex(face, vert)]
    }

    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        // glTF's v runs down the image: the writer stores 1 - v.
        let [u, v] = self.uvs[self.vertex(face, vert)];
        [u, 1.0 - v]
    }

    fn set_tangent_encoded(&mut self, tangent: [f32; 4], face: usize, vert: usize) {
        self.tangents[3 * face + vert] = tangent;
    }
}

/// Area-weighted vertex normals, shared by the copies of a welded vertex; a vertex
/// with no area around it gets +z.
fn smooth_normals(mesh: &Mesh) -> Vec<[f32; 3]> {
    let n = mesh.vertex_count();
    let mut acc = vec![[0.0f64; 3]; n];
    for f in &mesh.faces {
        let [a, b, c] = f.map(|v| crate::geom::dvec(mesh.positions[v as usize]));
        // Twice the area times the unit normal.
        let fnrm = cross(crate::geom::sub(b, a), crate::geom::sub(c, a));
        for &v in f {
            let w = mesh.weld_id(v) as usize;
            for k in 0..3 {
                acc[w][k] += fnrm[k];
            }
        }
    }
    (0..n)
        .map(|v| {
            let s = acc[mesh.weld_id(v as u32) as usize];
            let l = norm(s);
            if l > 0.0 && l.is_finite() {
                [(s[0] / l) as f32, (s[1] / l) as f32, (s[2] / l) as f32]
            } else {
                [0.0, 0.0, 1.0]
            }
        })
        .collect()
}

/// `t` normalised, with w = ±1; a unit vector perpendicular to `n` when `t` is zero
/// or not finite.
fn unit_tangent(t: [f32; 4], n: [f32; 3]) -> [f32; 4] {
    let v = [t[0] as f64, t[1] as f64, t[2] as f64];
    let l = norm(v);
    let w = if t[3] < 0.0 { -1.0 } else { 1.0 };
    if l > 1e-12 && l.is_finite() {
        return [(v[0] / l) as f32, (v[1] / l) as f32, (v[2] / l) as f32, w];
    }
    let n = [n[0] as f64, n[1] as f64, n[2] as f64];
    // The axis least aligned with the normal, made perpendicular to it.
    let axis = if n[0].abs() <= n[1].abs() && n[0].abs() <= n[2].abs() {
        [1.0, 0.0, 0.0]
    } else if n[1].abs() <= n[2].abs() {
        [0.0, 1.0, 0.0]
    } else {
        [0.0, 0.0, 1.0]
    };
    let d = dot(axis, n);
    let p = [axis[0] - d * n[0], axis[1] - d * n[1], axis[2] - d * n[2]];
    let l = norm(p);
    [(p[0] / l) as f32, (p[1] / l) as f32, (p[2] / l) as f32, w]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit square in z = 0 with UVs = (x, y): tangent +x; glTF's v = 1 - y grows
    /// along -y, so the bitangent n × t · w = +y · w needs w = -1.
    #[test]
    fn a_planar_square_gets_the_u_direction() {
        let mut m = Mesh::from_triangles(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        );
        m.uvs = Some(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        let (out, t) = with_tangents(&m);
        assert_eq!(out.vertex_count(), 4, "no split: one tangent per vertex");
        assert_eq!(out.normals.as_ref().unwrap()[0], [0.0, 0.0, 1.0]);
        for x in &t {
            assert!(
                (x[0] - 1.0).abs() < 1e-6 && x[1].abs() < 1e-6 && x[2].abs() < 1e-6,
                "{x:?}"
            );
            assert_eq!(x[3], -1.0);
        }
        // Mirrored UVs on the second triangle: its corners get w = -1, and the two
        // shared vertices are split.
        m.uvs = Some(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [2.0, 1.0]]);
        m.faces = vec![[0, 1, 2], [0, 2, 3]];
        let (out, t) = with_tangents(&m);
        assert_eq!((out.face_count(), out.vertex_count()), (2, 6));
        assert_eq!(t.iter().filter(|x| x[3] == 1.0).count(), 3);
        assert!(t
            .iter()
            .all(|x| (norm([x[0] as f64, x[1] as f64, x[2] as f64]) - 1.0).abs() < 1e-6));
        assert!(t.iter().all(|x| x[3].abs() == 1.0));
    }

    #[test]
    fn degenerate_tangents_become_perpendicular_unit_vectors() {
        let t = unit_tangent([0.0, 0.0, 0.0, -1.0], [0.0, 0.0, 1.0]);
        assert_eq!(t, [1.0, 0.0, 0.0, -1.0]);
        let t = unit_tangent([f32::NAN, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0]);
        assert_eq!(t, [0.0, 1.0, 0.0, 1.0]);
    }
}
