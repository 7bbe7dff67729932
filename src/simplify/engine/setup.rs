//! Setting the simplifier up (QSlim 2.1 `MxQSlim::collect_quadrics`,
//! `constrain_boundaries`, `MxEdgeQSlim::collect_edges`):
//! 1. check the arguments and the mesh (fatal findings are refused, named);
//! 2. lock the vertices of repeated-vertex faces, non-manifold and inconsistently
//!    oriented parts; flag open-border vertices; flag frozen vertices;
//! 3. sum the area-weighted face-plane quadrics per vertex, then the constraint planes
//!    along open borders and seams, then scale by the importance weights;
//! 4. build the incidence lists and plan every edge (in parallel, collected in edge
//!    order so the queue is the same on any thread count).
//!
//! Steps 1–3 produce [`Parts`], the state a simplifier is made of; the partitioned
//! run ([`super::blocks`]) cuts the parts of a big mesh into blocks and sews them back.

use super::{
    repeats_vertex, Simplifier, BOUNDARY, FROZEN, LOCKED, NIL, NO_COPY, REFUSED, REMOVED,
    SEVERAL_COPIES,
};
use crate::geom::{cross, dot, dvec, sub, unit};
use crate::mesh::{first_fatal, Mesh, Topology};
use crate::simplify::attributes::{AttrSpace, WedgeQuadrics};
use crate::simplify::connectivity::Connectivity;
use crate::simplify::heap::{Entry, Queue};
use crate::simplify::quadric::Quadric;
use crate::simplify::SimplifyOptions;
use crate::{Error, Result};
use rayon::prelude::*;

/// Items per parallel task in the per-face and per-vertex passes (here and in the
/// block stage's cut and sewing).
pub(super) const CHUNK: usize = 4096;

/// The state a [`Simplifier`] starts from: per weld vertex and per face slot of the
/// mesh it reads and writes. Faces that are not `alive` are gone (collapsed away by an
/// earlier stage); inert faces (a repeated vertex) are present but never touched.
pub(super) struct Parts {
    pub weld: Vec<u32>,
    pub faces: Vec<[u32; 3]>,
    pub inert: Vec<bool>,
    pub alive: Vec<bool>,
    pub pos: Vec<[f64; 3]>,
    pub moved: Vec<bool>,
    pub quad: Vec<Quadric>,
    pub flags: Vec<u8>,
    /// Unit normal of every input face (zero when degenerate).
    pub normal0: Vec<[f64; 3]>,
    pub frozen_face: Vec<bool>,
    pub attr: Option<WedgeQuadrics>,
    pub single_wedge: Vec<u32>,
    /// The vertex → face lists of `faces` (offsets, faces), when already built and
    /// every face is listed (alive, not inert).
    pub lists: Option<(Vec<u32>, Vec<u32>)>,
}

impl<'m> Simplifier<'m> {
    pub(super) fn setup(
        mesh: &'m Mesh,
        given: Option<&Topology>,
        frozen_faces: &[bool],
        weights: &[f32],
        opts: &SimplifyOptions,
    ) -> Result<Self> {
        let t0 = std::time::Instant::now();
        let parts = Self::prepare(mesh, given, frozen_faces, weights, opts)?;
        log::trace!("prepared in {:?}", t0.elapsed());
        let s = Self::from_parts(mesh, parts, opts);
        log::trace!("set up in {:?}", t0.elapsed());
        Ok(s)
    }

    /// Steps 1–3 of the outline.
    pub(super) fn prepare(
        mesh: &Mesh,
        given: Option<&Topology>,
        frozen_faces: &[bool],
        weights: &[f32],
        opts: &SimplifyOptions,
    ) -> Result<Parts> {
        let nf = mesh.faces.len();
        if !frozen_faces.is_empty() && frozen_faces.len() != nf {
            return Err(Error::input(format!(
                "frozen face flags: {} entries for {} faces",
                frozen_faces.len(),
                nf
            )));
        }
        if !weights.is_empty() && weights.len() != mesh.positions.len() {
            return Err(Error::input(format!(
                "importance weights: {} entries for {} vertices",
                weights.len(),
                mesh.positions.len()
            )));
        }
        if let Some(v) = weights.iter().position(|&w| !(w > 0.0 && w.is_finite())) {
            return Err(Error::input(format!(
                "importance weight of vertex {v} is {}; weights must be finite and positive",
                weights[v]
            )));
        }
        if !(opts.boundary_weight >= 0.0 && opts.boundary_weight.is_finite()) {
            return Err(Error::input(
                "boundary weight must be finite and non-negative",
            ));
        }
        if !(opts.seam_weight >= 0.0 && opts.seam_weight.is_finite()) {
            return Err(Error::input("seam weight must be finite and non-negative"));
        }
        for (name, w) in [("normal", opts.normal_weight), ("uv", opts.uv_weight)] {
            if !(w >= 0.0 && w.is_finite()) {
                return Err(Error::input(format!(
                    "{name} weight must be finite and non-negative"
                )));
            }
        }
        if !(-1.0..=1.0).contains(&opts.min_normal_cos) {
            return Err(Error::input("min_normal_cos must lie in [-1, 1]"));
        }
        if let crate::simplify::Target::Ratio(r) = opts.target {
            if !(0.0..=1.0).contains(&r) {
                return Err(Error::input(format!("target ratio {r} is not in [0, 1]")));
            }
        }
        opts.partition.check()?;
        let t_topo = std::time::Instant::now();
        if let Some(f) = first_fatal(mesh) {
            return Err(Error::input(format!("cannot simplify this mesh: {f}")));
        }
        // Seams are found among all the edges; without them only the irregular
        // edges (borders, non-manifold, inconsistent) are needed.
        let seams = !mesh.weld.is_empty() || mesh.face_groups.is_some();
        let mut owned = None;
        let (topo, faces): (&Topology, Vec<[u32; 3]>) = match given {
            Some(t) => (t, t.faces.clone()),
            None => {
                let mut t = if seams {
                    Topology::build_adjacency(mesh)?
                } else {
                    Topology::build_irregular(mesh)?
                };
                // Our own topology gives its faces away (nothing below reads them).
                let faces = std::mem::take(&mut t.faces);
                (&*owned.insert(t), faces)
            }
        };
        let n = mesh.positions.len();
        let weld = mesh.weld_ids();
        log::trace!(
            "checks and topology of {nf} faces in {:?}",
            t_topo.elapsed()
        );
        let inert: Vec<bool> = faces
            .par_iter()
            .with_min_len(CHUNK)
            .map(repeats_vertex)
            .collect();
        let pos: Vec<[f64; 3]> = (0..n)
            .into_par_iter()
            .with_min_len(CHUNK)
            .map(|v| dvec(mesh.positions[weld[v] as usize]))
            .collect();
        let attr = AttrSpace::new(mesh, opts.normal_weight, opts.uv_weight)
            .map(|space| WedgeQuadrics::new(mesh, space, &pos, &faces, &inert));
        let mut single_wedge = Vec::new();
        if attr.is_some() && !mesh.weld.is_empty() {
            single_wedge = vec![NO_COPY; n];
            for (t, c) in faces.iter().zip(&mesh.faces) {
                for k in 0..3 {
                    let s = &mut single_wedge[t[k] as usize];
                    if *s == NO_COPY {
                        *s = c[k];
                    } else if *s != c[k] {
                        *s = SEVERAL_COPIES;
                    }
                }
            }
        }
        // Face planes (unit normal, then offset and half the area; zero normal:
        // degenerate or inert), then every vertex's sum over its faces in face order
        // (the order a serial pass over the faces would add them in), both in
        // parallel. The normals stay as the input face normals.
        let (fnormal, offsets): (Vec<[f64; 3]>, Vec<[f64; 2]>) = (0..nf)
            .into_par_iter()
            .with_min_len(CHUNK)
            .map(|f| {
                if inert[f] {
                    return ([0.0; 3], [0.0; 2]);
                }
                let [a, b, c] = faces[f].map(|v| pos[v as usize]);
                let nrm = cross(sub(b, a), sub(c, a));
                let area2 = dot(nrm, nrm).sqrt();
                unit(nrm).map_or(([0.0; 3], [0.0; 2]), |nu| (nu, [-dot(nu, a), 0.5 * area2]))
            })
            .unzip();
        let (mut quad, mut flags): (Vec<Quadric>, Vec<u8>) = (0..n as u32)
            .into_par_iter()
            .with_min_len(CHUNK)
            .map(|v| {
                let mut q = Quadric::default();
                let mut flag = 0u8;
                for &f in topo.vertex_faces(v) {
                    let f = f as usize;
                    if inert[f] {
                        flag |= LOCKED;
                    } else {
                        let (nu, [d, w]) = (fnormal[f], offsets[f]);
                        if nu != [0.0; 3] {
                            q.add_assign(&Quadric::from_plane(nu, d, w));
                        }
                    }
                }
                (q, flag)
            })
            .unzip();
        drop(offsets);
        // Constraint planes through an edge, perpendicular to face f.
        let constrain = |quad: &mut Vec<Quadric>, a: u32, b: u32, f: usize, weight: f64| {
            let (pa, pb) = (pos[a as usize], pos[b as usize]);
            let e = sub(pb, pa);
            if let Some(m) = unit(cross(e, fnormal[f])) {
                let w = weight * dot(e, e);
                let q = Quadric::from_plane(m, -dot(m, pa), w);
                quad[a as usize].add_assign(&q);
                quad[b as usize].add_assign(&q);
            }
        };
        for &e in &topo.boundary_edges {
            let [a, b] = topo.edges[e as usize];
            let f = topo.edge_faces(e)[0] as usize;
            if inert[f] {
                continue;
            }
            flags[a as usize] |= BOUNDARY;
            flags[b as usize] |= BOUNDARY;
            constrain(&mut quad, a, b, f, opts.boundary_weight);
        }
        if seams {
            let corner = |f: usize, v: u32| -> u32 {
                let k = faces[f].iter().position(|&x| x == v).unwrap_or(0);
                mesh.faces[f][k]
            };
            for (e, &[a, b]) in topo.edges.iter().enumerate() {
                let ef = topo.edge_faces(e as u32);
                if ef.len() != 2 || inert[ef[0] as usize] || inert[ef[1] as usize] {
                    continue;
                }
                let (f, g) = (ef[0] as usize, ef[1] as usize);
                let group_differs = mesh.face_groups.as_ref().is_some_and(|gr| gr[f] != gr[g]);
                if group_differs || corner(f, a) != corner(g, a) || corner(f, b) != corner(g, b) {
                    constrain(&mut quad, a, b, f, opts.seam_weight);
                    constrain(&mut quad, a, b, g, opts.seam_weight);
                }
            }
        }
        let mut attr = attr;
        if !weights.is_empty() {
            for (v, q) in quad.iter_mut().enumerate() {
                if weld[v] as usize == v {
                    q.scale(f64::from(weights[v]));
                }
            }
            if let Some(wq) = &mut attr {
                for (r, &root) in weld.iter().enumerate() {
                    wq.scale(r as u32, f64::from(weights[root as usize]));
                }
            }
        }
        for &v in &topo.non_manifold_vertices {
            flags[v as usize] |= LOCKED;
        }
        for &e in topo
            .non_manifold_edges
            .iter()
            .chain(&topo.inconsistent_edges)
        {
            for v in topo.edges[e as usize] {
                flags[v as usize] |= LOCKED;
            }
        }
        let frozen_face = if frozen_faces.is_empty() {
            vec![false; nf]
        } else {
            frozen_faces.to_vec()
        };
        for (f, t) in faces.iter().enumerate() {
            if frozen_face[f] {
                for &v in t {
                    flags[v as usize] |= FROZEN;
                }
            }
        }
        // The topology is not needed from here on; free it (when it is ours) before the
        // big allocations (peak memory), but keep its vertex → face lists when they are
        // what the simplifier lists (no inert face).
        let lists = owned
            .filter(|_| !inert.contains(&true))
            .map(Topology::into_vertex_faces);
        let alive = vec![true; nf];
        Ok(Parts {
            weld,
            faces,
            inert,
            alive,
            pos,
            moved: vec![false; n],
            quad,
            flags,
            normal0: fnormal,
            frozen_face,
            attr,
            single_wedge,
            lists,
        })
    }

    /// Step 4: a simplifier over `mesh` in the state `parts`.
    pub(super) fn from_parts(mesh: &'m Mesh, parts: Parts, opts: &SimplifyOptions) -> Self {
        let Parts {
            weld,
            faces,
            inert,
            alive,
            pos,
            moved,
            quad,
            flags,
            normal0,
            frozen_face,
            attr,
            single_wedge,
            lists,
        } = parts;
        let n = pos.len();
        let nf = faces.len();
        // Corners (render vertices) are tracked only when they differ from weld ids.
        let corners = if mesh.weld.is_empty() {
            Vec::new()
        } else {
            mesh.faces.clone()
        };
        let live = alive.iter().filter(|&&a| a).count();
        let frozen_live = frozen_face
            .iter()
            .zip(&alive)
            .filter(|&(&z, &a)| z && a)
            .count();
        let unlisted: Vec<bool> = inert.iter().zip(&alive).map(|(&i, &a)| i || !a).collect();
        let mut conn = match lists {
            Some((offsets, refs)) if !unlisted.contains(&true) => {
                Connectivity::from_lists(faces, corners, &offsets, refs)
            }
            _ => Connectivity::new(faces, corners, n, &unlisted),
        };
        conn.alive = alive;
        let s = Simplifier {
            mesh,
            opts: opts.clone(),
            weld,
            conn,
            pos,
            moved,
            quad,
            flags,
            queue: Queue::default(),
            refusals: Vec::new(),
            refused_at: vec![NIL; n],
            frozen_face,
            normal0,
            normals: mesh.normals.clone(),
            uvs: mesh.uvs.clone(),
            attr,
            single_wedge,
            live,
            frozen_live,
            target: nf,
            max_cost: 0.0,
            collapses: 0,
            stopped_by_error: false,
            relaxed: false,
            queued: false,
            single_stage: false,
            blocks: 1,
            vertex_input: Vec::new(),
            face_input: Vec::new(),
            face_compact: Vec::new(),
            last: None,
            dead: 0,
            purge: true,
            mark: vec![0; n],
            stamp: 0,
            list: Vec::new(),
            nbrs: Vec::new(),
            gained: Vec::new(),
            killed: Vec::new(),
            wedges: Vec::new(),
        };
        // The queue is built by the first `run_to`, after the block stage if any.
        s
    }

    /// The state back out of a simplifier (the inverse of [`Self::from_parts`]).
    pub(super) fn into_parts(self) -> Parts {
        let inert = self.conn.faces.iter().map(repeats_vertex).collect();
        Parts {
            weld: self.weld,
            faces: self.conn.faces,
            inert,
            alive: self.conn.alive,
            pos: self.pos,
            moved: self.moved,
            quad: self.quad,
            flags: self.flags,
            normal0: self.normal0,
            frozen_face: self.frozen_face,
            attr: self.attr,
            single_wedge: self.single_wedge,
            lists: None,
        }
    }

    /// Forgets the queue and the refusals (every edge to be planned again).
    pub(super) fn drop_queue(&mut self) {
        self.queue = Queue::default();
        self.last = None;
        self.dead = 0;
        self.refusals.clear();
        self.refused_at.iter_mut().for_each(|h| *h = NIL);
        self.flags.iter_mut().for_each(|f| *f &= !REFUSED);
    }

    /// Plans every edge from scratch (all entries current, no refusals kept): the
    /// initial queue and the second stage. The plans are independent pure functions
    /// of the state, computed in parallel and collected in edge order, so the queue is
    /// the same on any thread count.
    pub(super) fn requeue_all(&mut self) {
        self.drop_queue();
        /// Vertices planned per task (one output vector each).
        const CHUNK: u32 = 2048;
        let chunks: Vec<Vec<Entry>> = {
            use rayon::prelude::*;
            let s = &*self;
            let n = s.flags.len() as u32;
            (0..n.div_ceil(CHUNK))
                .into_par_iter()
                .map(|c| {
                    let mut out = Vec::new();
                    let mut nbrs = Vec::new();
                    for v in c * CHUNK..n.min((c + 1) * CHUNK) {
                        if s.flags[v as usize] & REMOVED != 0 {
                            continue;
                        }
                        s.neighbours_into(v, Some(v), &mut nbrs);
                        for &x in &nbrs {
                            if let Some(p) = s.plan(v, x) {
                                out.push(Entry {
                                    cost: p.cost,
                                    a: v,
                                    b: x,
                                });
                            }
                        }
                    }
                    out
                })
                .collect()
        };
        let entries = chunks.into_iter().flatten();
        self.queue = Queue::build(entries);
    }
}
