//! Indexed triangle meshes: storage, topology, rings, validation and file formats.
//!
//! This module knows no algorithm. Everything else in the crate builds on [`Mesh`]
//! and [`Topology`].
//!
//! # Vertices, seams and welding
//!
//! A [`Mesh`] stores *render vertices* the way engines do: one position, and optionally
//! one normal and one UV, per vertex. Where an attribute is discontinuous (a UV seam,
//! a hard normal edge) the position is split into several vertices. Topology must not
//! see those splits as holes, so every vertex also carries a *weld id*
//! ([`Mesh::weld`]): the index of the vertex that represents its position. Vertices
//! with the same weld id are one vertex for adjacency, rings, boundaries and
//! manifoldness.
//!
//! Readers keep the file's vertex order: vertex `i < file_vertex_count` is the
//! `i`-th vertex of the file (OBJ `v` line, OFF/PLY row, glTF accessor element with
//! primitives concatenated). Split copies that a reader has to add for seams are
//! appended after them, and their weld id points back at the file vertex.

use crate::geom::{cross, dvec, norm, sub};
pub mod io;
pub mod material;
pub mod rings;
pub mod shapes;
pub mod topology;
pub mod validate;

pub use rings::{frozen_faces, vertex_rings, RingWalker};
pub use topology::Topology;
pub use validate::{first_fatal, no_faces, repair, validate, Finding, Repair, RepairLog, Report};

/// An indexed triangle mesh with optional per-vertex normals and UVs and optional
/// per-face group (material) ids.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<[f32; 3]>,
    /// Per-vertex normals, same length as `positions` when present.
    pub normals: Option<Vec<[f32; 3]>>,
    /// Per-vertex texture coordinates, same length as `positions` when present.
    pub uvs: Option<Vec<[f32; 2]>>,
    /// Triangles as counter-clockwise vertex index triples.
    pub faces: Vec<[u32; 3]>,
    /// Per-face group id (an index into `groups`), same length as `faces` when present.
    pub face_groups: Option<Vec<u32>>,
    /// Group or material names referenced by `face_groups`.
    pub groups: Vec<Group>,
    /// Weld id of every vertex: the index of the vertex standing for its position.
    /// Empty means "every vertex is its own weld id" (no seams).
    pub weld: Vec<u32>,
    /// How many leading vertices correspond one to one to the file's vertices.
    /// Vertices past this index are seam copies added by a reader.
    pub file_vertex_count: usize,
}

/// A named face group: an OBJ group/material, a glTF primitive's material, a PLY/OFF
/// has none.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Group {
    /// Group or object name, possibly empty.
    pub name: String,
    /// Material name, if the format has one.
    pub material: Option<String>,
}

impl Mesh {
    /// A mesh from positions and faces only, with no attributes and no seams.
    pub fn from_triangles(positions: Vec<[f32; 3]>, faces: Vec<[u32; 3]>) -> Mesh {
        let n = positions.len();
        Mesh {
            positions,
            faces,
            file_vertex_count: n,
            ..Mesh::default()
        }
    }

    /// Number of (render) vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    pub fn face_count(&self) -> usize {
        self.faces.len()
    }

    /// The weld id of vertex `v` (see the module docs).
    #[inline]
    pub fn weld_id(&self, v: u32) -> u32 {
        if self.weld.is_empty() {
            v
        } else {
            self.weld[v as usize]
        }
    }

    /// Weld ids of all vertices, materialised.
    pub fn weld_ids(&self) -> Vec<u32> {
        if self.weld.is_empty() {
            (0..self.positions.len() as u32).collect()
        } else {
            self.weld.clone()
        }
    }

    /// Faces with their vertices replaced by weld ids.
    pub fn welded_faces(&self) -> Vec<[u32; 3]> {
        if self.weld.is_empty() {
            return self.faces.clone();
        }
        self.faces
            .iter()
            .map(|f| f.map(|v| self.weld[v as usize]))
            .collect()
    }

    /// Sets weld ids by bit-exact position equality: each vertex is welded to the first
    /// vertex with the same position. Used by readers of formats that store seams by
    /// duplication only (STL, glTF).
    pub fn weld_by_position(&mut self) {
        use std::collections::HashMap;
        let mut first: HashMap<[u32; 3], u32> = HashMap::with_capacity(self.positions.len());
        let mut weld = Vec::with_capacity(self.positions.len());
        let mut any = false;
        for (i, p) in self.positions.iter().enumerate() {
            // -0.0 and 0.0 are one position.
            let key = p.map(|c| if c == 0.0 { 0u32 } else { c.to_bits() });
            let id = *first.entry(key).or_insert(i as u32);
            any |= id != i as u32;
            weld.push(id);
        }
        self.weld = if any { weld } else { Vec::new() };
    }

    /// Axis-aligned bounding box of the referenced and unreferenced vertices alike,
    /// `None` for a mesh without vertices.
    pub fn bbox(&self) -> Option<([f32; 3], [f32; 3])> {
        let mut it = self.positions.iter();
        let first = *it.next()?;
        let (mut lo, mut hi) = (first, first);
        for p in it {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        Some((lo, hi))
    }

    /// Length of the bounding-box diagonal (0 for an empty mesh).
    pub fn bbox_diagonal(&self) -> f64 {
        match self.bbox() {
            None => 0.0,
            Some((lo, hi)) => (0..3)
                .map(|k| (hi[k] as f64 - lo[k] as f64).powi(2))
                .sum::<f64>()
                .sqrt(),
        }
    }

    /// Total surface area, in f64.
    pub fn area(&self) -> f64 {
        self.faces.iter().map(|f| self.face_area(f)).sum()
    }

    /// Area of one triangle, in f64.
    pub fn face_area(&self, f: &[u32; 3]) -> f64 {
        let [a, b, c] = f.map(|v| dvec(self.positions[v as usize]));
        0.5 * norm(cross(sub(b, a), sub(c, a)))
    }

    /// Unit normal of a triangle (zero for a degenerate one), in f64.
    pub fn face_normal(&self, f: &[u32; 3]) -> [f64; 3] {
        let [a, b, c] = f.map(|v| dvec(self.positions[v as usize]));
        let n = cross(sub(b, a), sub(c, a));
        let l = norm(n);
        if l > 0.0 {
            [n[0] / l, n[1] / l, n[2] / l]
        } else {
            [0.0; 3]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weld_by_position_joins_only_identical_positions() {
        let mut m = Mesh::from_triangles(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [-0.0, 0.0, 0.0],
                [1.0, 0.0, 1e-7],
            ],
            vec![],
        );
        m.weld_by_position();
        assert_eq!(m.weld, vec![0, 1, 0, 3]);
    }

    #[test]
    fn area_and_diagonal_of_unit_right_triangle() {
        let m = Mesh::from_triangles(
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            vec![[0, 1, 2]],
        );
        assert_eq!(m.area(), 0.5);
        assert_eq!(m.bbox_diagonal(), 2f64.sqrt());
        assert_eq!(m.face_normal(&[0, 1, 2]), [0.0, 0.0, 1.0]);
    }
}
