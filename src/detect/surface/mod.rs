//! Differential-geometry building blocks shared by the detectors (and by anything
//! else that needs per-vertex surface quantities).
//!
//! A [`Surface`] is a mesh seen through its weld ids (seams are not holes, see
//! [`crate::mesh`]): the [`Topology`], the positions in f64 in a *normalised frame*,
//! the candidate vertices and the edge graph. On it:
//!
//! - [`laplacian`]: the cotangent stiffness matrix W (sparse, symmetric, rows summing to
//!   zero) and the barycentric or mixed Voronoi vertex areas;
//! - [`curvature`]: area-weighted vertex normals, mean curvature (cotangent
//!   mean-curvature normal, signed by the normal) and Gaussian curvature (angle defect);
//! - [`smooth`]: Euclidean radius queries and Gaussian-weighted neighbourhood averages
//!   G(v, σ) at several scales at once;
//! - [`geodesic`]: Dijkstra on the edge graph, bounded by a radius;
//! - [`spectrum`]: the lowest Laplace–Beltrami eigenpairs (sparse Cholesky and block
//!   Lanczos in shift-invert mode);
//! - k-rings come from [`crate::mesh::RingWalker`], and [`Surface::local_maxima`] uses
//!   them.
//!
//! **Normalised frame.** Positions are translated to the area-weighted centroid and
//! divided by the *extent*: twice the largest distance of a vertex from that centroid.
//! Every scale parameter of a detector is a fraction of the extent. For a box (and for
//! the elongated shapes of the benchmark) the extent equals the bounding-box diagonal,
//! which the literature uses; unlike the diagonal of an axis-aligned box it does not
//! change when the shape is rotated (a sphere's extent is its diameter, 1/√3 of its
//! axis-aligned box's diagonal). Scaling or moving a mesh therefore changes nothing but
//! rounding, and rotating it changes nothing but rounding either.

pub mod curvature;
pub mod geodesic;
pub mod laplacian;
pub mod smooth;
pub mod spectrum;

pub use geodesic::EdgeGraph;
pub use laplacian::{MassKind, SparseSym};
pub use smooth::BallIndex;
pub use spectrum::{laplace_spectrum, Spectrum, SpectrumOptions};

use super::candidate_vertices;
use crate::geom::{cross, dist2, dvec, norm, sub};
use crate::mesh::{RingWalker, Topology};
use crate::{Error, Mesh, Result};
use rayon::prelude::*;

/// A mesh prepared for per-vertex geometry (see the module docs).
#[derive(Debug, Clone)]
pub struct Surface<'m> {
    /// The mesh.
    pub mesh: &'m Mesh,
    /// Its adjacency on weld ids.
    pub topo: Topology,
    /// The vertices a detector may report: referenced weld ids, ascending.
    pub vertices: Vec<u32>,
    /// Position of every weld id in the normalised frame (entries of seam copies are
    /// their root's position).
    pub pos: Vec<[f64; 3]>,
    /// The frame's origin in world coordinates (area-weighted centroid).
    pub centroid: [f64; 3],
    /// The frame's unit in world units (see the module docs).
    pub extent: f64,
    /// Edge graph with edge lengths in the normalised frame.
    pub graph: EdgeGraph,
}

impl<'m> Surface<'m> {
    /// Prepares `mesh`. Fails on non-finite positions, bad indices, a mesh without
    /// faces, or one whose vertices all coincide.
    pub fn new(mesh: &'m Mesh) -> Result<Surface<'m>> {
        let vertices = candidate_vertices(mesh)?;
        if mesh.faces.is_empty() {
            return Err(Error::input("the mesh has no faces"));
        }
        let topo = Topology::build(mesh)?;
        let world: Vec<[f64; 3]> = (0..mesh.positions.len() as u32)
            .map(|v| dvec(mesh.positions[mesh.weld_id(v) as usize]))
            .collect();
        // Area-weighted centroid of the faces (vertex mean when the area is zero).
        let (mut c, mut area) = ([0.0; 3], 0.0);
        for f in &topo.faces {
            let p = f.map(|v| world[v as usize]);
            let a = 0.5 * norm(cross(sub(p[1], p[0]), sub(p[2], p[0])));
            for k in 0..3 {
                c[k] += a * (p[0][k] + p[1][k] + p[2][k]) / 3.0;
            }
            area += a;
        }
        if area > 0.0 && area.is_finite() {
            c = c.map(|x| x / area);
        } else {
            c = [0.0; 3];
            for &v in &vertices {
                for k in 0..3 {
                    c[k] += world[v as usize][k];
                }
            }
            c = c.map(|x| x / vertices.len().max(1) as f64);
        }
        let r2 = vertices
            .iter()
            .map(|&v| dist2(world[v as usize], c))
            .fold(0.0, f64::max);
        let extent = 2.0 * r2.sqrt();
        if !(extent > 0.0 && extent.is_finite()) {
            return Err(Error::input(
                "the mesh has no extent (its vertices coincide)",
            ));
        }
        let pos: Vec<[f64; 3]> = world
            .iter()
            .map(|p| [0, 1, 2].map(|k| (p[k] - c[k]) / extent))
            .collect();
        let graph = EdgeGraph::from_topology(&topo, &pos)?;
        Ok(Surface {
            mesh,
            topo,
            vertices,
            pos,
            centroid: c,
            extent,
            graph,
        })
    }

    /// Number of weld-id slots (= the mesh's vertex count).
    pub fn slot_count(&self) -> usize {
        self.pos.len()
    }

    /// The vertices among [`Surface::vertices`] whose value beats every other vertex
    /// within `rings` edges (ties go to the lower index, so a plateau keeps one
    /// vertex), ascending. Vertices for which `keep` is false are not reported but
    /// still compete as neighbours.
    pub fn local_maxima(
        &self,
        values: &[f64],
        rings: usize,
        keep: impl Fn(u32) -> bool + Sync,
    ) -> Vec<u32> {
        let n = self.slot_count();
        self.vertices
            .par_iter()
            .map_init(
                || RingWalker::new(n),
                |walker, &v| {
                    if !keep(v) {
                        return None;
                    }
                    let x = values[v as usize];
                    let ring = walker.k_ring(&self.topo, v, rings);
                    let beats = |u: u32| {
                        let y = values[u as usize];
                        x > y || (x == y && v < u)
                    };
                    ring[1..].iter().all(|&u| beats(u)).then_some(v)
                },
            )
            .flatten()
            .collect()
    }

    /// A per-input-vertex importance field from a per-weld-id quantity: linearly
    /// rescaled so that its minimum over [`Surface::vertices`] is 0 and its maximum 1
    /// (all 0 when it is constant), indexed like `mesh.positions` (seam copies get
    /// their root's value, unreferenced vertices 0). What detectors report as their field.
    pub fn field(&self, values: &[f64]) -> Vec<f32> {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for &v in &self.vertices {
            lo = lo.min(values[v as usize]);
            hi = hi.max(values[v as usize]);
        }
        let span = hi - lo;
        let mut used = vec![false; self.slot_count()];
        for &v in &self.vertices {
            used[v as usize] = true;
        }
        (0..self.slot_count() as u32)
            .map(|i| {
                let w = self.mesh.weld_id(i) as usize;
                if used[w] && span > 0.0 && span.is_finite() {
                    ((values[w] - lo) / span) as f32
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

    #[test]
    fn frame_is_the_centroid_and_extent_and_ignores_scale_and_placement() {
        // A sphere's extent is its diameter.
        let m = shapes::icosphere(2, 2.0);
        let s = Surface::new(&m).unwrap();
        assert!((s.extent - 4.0).abs() < 1e-6);
        assert!(s.centroid.iter().all(|c| c.abs() < 1e-6));
        let mut moved = m.clone();
        for p in &mut moved.positions {
            *p = [p[0] * 1024.0 + 3.0, p[1] * 1024.0, p[2] * 1024.0 - 5.0];
        }
        let t = Surface::new(&moved).unwrap();
        for v in 0..s.pos.len() {
            for k in 0..3 {
                assert!((s.pos[v][k] - t.pos[v][k]).abs() < 1e-6);
            }
        }
        assert!(Surface::new(&Mesh::from_triangles(vec![[1.0; 3]; 3], vec![[0, 1, 2]])).is_err());
        assert!(Surface::new(&Mesh::from_triangles(vec![[1.0; 3]; 3], vec![])).is_err());
    }

    #[test]
    fn local_maxima_break_plateaus_by_index_and_respect_keep() {
        // A 4×4 grid, vertex (i, j) = 4j + i.
        let mut pos = Vec::new();
        for j in 0..4 {
            for i in 0..4 {
                pos.push([i as f32, j as f32, 0.0]);
            }
        }
        let mut faces = Vec::new();
        for j in 0..3u32 {
            for i in 0..3u32 {
                let v = j * 4 + i;
                faces.push([v, v + 1, v + 5]);
                faces.push([v, v + 5, v + 4]);
            }
        }
        let m = Mesh::from_triangles(pos, faces);
        let s = Surface::new(&m).unwrap();
        let mut f = vec![0.0; 16];
        f[5] = 2.0;
        f[15] = 2.0;
        f[0] = 1.0;
        // 1-ring: 5 and 15 beat their neighbours; 0 is next to 5, and every zero
        // vertex has a zero neighbour of lower index or a higher neighbour.
        assert_eq!(s.local_maxima(&f, 1, |_| true), vec![5, 15]);
        assert_eq!(s.local_maxima(&f, 1, |v| v != 15), vec![5]);
        // 2-ring: 15 is within two edges of 5 (15-10-5), the tie goes to 5.
        assert_eq!(s.local_maxima(&f, 2, |_| true), vec![5]);
        // A plateau keeps its lowest vertex.
        assert_eq!(s.local_maxima(&[0.0; 16], 1, |_| true), vec![0]);
        let field = s.field(&f);
        assert_eq!(field[5], 1.0);
        assert_eq!(field[0], 0.5);
        assert_eq!(field[1], 0.0);
    }
}
