//! The greedy collapse loop (QSlim 2.1 `MxEdgeQSlim::decimate` / `apply_contraction`)
//! over [`Connectivity`], with the freezing rules of `METHOD.md` §2.6. See the module
//! docs of [`crate::simplify`] for the outline.

use super::attributes::{AttrSpace, Record, WedgeQuadrics, MAX_DIMS};
use super::connectivity::Connectivity;
use super::constraints::moved_normal;
use super::heap::{not_after, same_key, Entry, Queue};
use super::placement::place;
use super::quadric::Quadric;
use super::{FreezeMode, Progress, Simplified, SimplifyOptions};
use crate::geom::{cross, dot, dvec, sub, unit};
use crate::mesh::{first_fatal, Mesh, Topology};
use crate::{Error, Result};

const FROZEN: u8 = 1;
const LOCKED: u8 = 2;
const BOUNDARY: u8 = 4;
const REMOVED: u8 = 8;
/// The vertex has refused collapses waiting in its list.
const REFUSED: u8 = 16;

/// End of a refusal list.
const NIL: u32 = u32::MAX;

/// A refused collapse of edge `(a, b)`, waiting for a change around either end. It is
/// linked into the lists of both ends; whichever end changes first re-queues it.
#[derive(Debug, Clone, Copy)]
struct Refusal {
    a: u32,
    b: u32,
    next_a: u32,
    next_b: u32,
    done: bool,
}

/// Outcome of trying a planned collapse.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Outcome {
    Collapsed,
    Refused,
    /// The edge no longer exists (its last face went with a neighbouring collapse).
    Gone,
}

/// Smallest cosine between a face's normal and the normal of the input face in the
/// same slot. Stops drift: a chain of small rotations standing a face on its edge.
const ANCESTOR_MIN_COS: f64 = 0.3;

/// How often (in collapses) the progress callback is called.
const PROGRESS_EVERY: usize = 4096;

/// A planned collapse: `w` goes away, `u` survives at `p`.
#[derive(Debug, Clone, Copy)]
struct Plan {
    u: u32,
    w: u32,
    p: [f64; 3],
    cost: f64,
    half: bool,
}

/// Incremental simplifier: build once, then [`Simplifier::run_to`] decreasing targets
/// and take a [`Simplifier::snapshot`] after each. Collapse order is independent of the
/// targets, so snapshots equal separate runs to those targets.
pub struct Simplifier<'m> {
    mesh: &'m Mesh,
    opts: SimplifyOptions,
    weld: Vec<u32>,
    conn: Connectivity,
    pos: Vec<[f64; 3]>,
    moved: Vec<bool>,
    quad: Vec<Quadric>,
    flags: Vec<u8>,
    queue: Queue,
    /// Refused collapses and each vertex's list head ([`NIL`] when none).
    refusals: Vec<Refusal>,
    refused_at: Vec<u32>,
    frozen_face: Vec<bool>,
    /// Unit normal of every input face (zero when degenerate).
    normal0: Vec<[f64; 3]>,
    /// Working per-render-vertex normals and UVs (interpolated along collapses).
    normals: Option<Vec<[f32; 3]>>,
    uvs: Option<Vec<[f32; 2]>>,
    /// Attribute quadrics of the render vertices (`None`: geometry-only costs, the
    /// attributes are interpolated along collapses).
    attr: Option<WedgeQuadrics>,
    /// With attribute quadrics on a mesh with seams: for every weld id, its only
    /// render copy, or `u32::MAX` when it has several (a seam vertex). A collapse
    /// maps the removed vertex's copies onto the survivor's, so a vertex with one
    /// copy keeps one.
    single_wedge: Vec<u32>,
    live: usize,
    frozen_live: usize,
    target: usize,
    max_cost: f64,
    collapses: usize,
    stopped_by_error: bool,
    /// Set once the queue ran dry under the strict drift rule: from then on only the
    /// plain flip test applies (see [`ANCESTOR_MIN_COS`]).
    relaxed: bool,
    /// The last entry tried: an identical entry right after it is a duplicate.
    last: Option<Entry>,
    // Scratch, reused across collapses.
    /// Per-vertex marks (16 bits: half the cache footprint of 32-bit ones;
    /// they are cleared when the stamp wraps, every 32767 stamps).
    mark: Vec<u16>,
    stamp: u16,
    list: Vec<u32>,
    nbrs: Vec<u32>,
    gained: Vec<u32>,
    killed: Vec<u32>,
    wedges: Vec<u32>,
}

/// The wedge groups a collapse of (a, b) merges: pairs of render copies (a's, b's)
/// read off the faces on the edge, and the unpaired copies of either end alone
/// (`u32::MAX` for the missing side). At most [`MAX_GROUPS`]; copies beyond that are
/// ignored by the cost (vertices with that many attribute seams are rare).
struct Groups {
    n: usize,
    g: [(u32, u32); MAX_GROUPS],
}

/// Most wedge groups one collapse takes into account.
const MAX_GROUPS: usize = 24;

impl Groups {
    fn push(&mut self, x: (u32, u32)) {
        if self.n < MAX_GROUPS && !self.g[..self.n].contains(&x) {
            self.g[self.n] = x;
            self.n += 1;
        }
    }
    fn has_a(&self, r: u32) -> bool {
        self.g[..self.n].iter().any(|&(a, _)| a == r)
    }
    fn has_b(&self, r: u32) -> bool {
        self.g[..self.n].iter().any(|&(_, b)| b == r)
    }
}

/// Refuses a topology built for a mesh of another size.
fn check_topology(mesh: &Mesh, topo: &Topology) -> Result<()> {
    if topo.faces.len() != mesh.faces.len() || topo.vertex_count() != mesh.positions.len() {
        return Err(Error::input(format!(
            "topology of a mesh with {} vertices and {} faces given for one with {} and {}",
            topo.vertex_count(),
            topo.faces.len(),
            mesh.positions.len(),
            mesh.faces.len()
        )));
    }
    Ok(())
}

impl<'m> Simplifier<'m> {
    /// Prepares `mesh` for simplification with the faces flagged in `frozen_faces`
    /// (one flag per face, or empty for none) kept unchanged.
    pub fn new(mesh: &'m Mesh, frozen_faces: &[bool], opts: &SimplifyOptions) -> Result<Self> {
        Self::setup(mesh, None, frozen_faces, &[], opts)
    }

    /// [`Simplifier::new`] with importance weights: the quadric of vertex `v` (and the
    /// attribute quadrics of its render copies) is multiplied by `weights[v]`, so the
    /// error of moving or removing it counts that many times (Kho & Garland 2003,
    /// Lee, Varshney & Jacobs 2005). One weight per vertex of `mesh` (seam copies use
    /// their weld root's), each finite and positive; an empty slice means all 1.
    /// Quadrics add along collapses, so a survivor carries the weights of the
    /// vertices it absorbed. `topo`, when given, must be `Topology::build(mesh)`.
    pub fn weighted(
        mesh: &'m Mesh,
        topo: Option<&Topology>,
        frozen_faces: &[bool],
        weights: &[f32],
        opts: &SimplifyOptions,
    ) -> Result<Self> {
        if let Some(t) = topo {
            check_topology(mesh, t)?;
        }
        Self::setup(mesh, topo, frozen_faces, weights, opts)
    }

    /// [`Simplifier::new`] reusing the caller's `Topology::build(mesh)` instead of
    /// building it again. A topology of another mesh is refused when its vertex or face
    /// count differs; one of the same size gives meaningless (but safe) results.
    pub fn with_topology(
        mesh: &'m Mesh,
        topo: &Topology,
        frozen_faces: &[bool],
        opts: &SimplifyOptions,
    ) -> Result<Self> {
        check_topology(mesh, topo)?;
        Self::setup(mesh, Some(topo), frozen_faces, &[], opts)
    }

    fn setup(
        mesh: &'m Mesh,
        given: Option<&Topology>,
        frozen_faces: &[bool],
        weights: &[f32],
        opts: &SimplifyOptions,
    ) -> Result<Self> {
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
        if let super::Target::Ratio(r) = opts.target {
            if !(0.0..=1.0).contains(&r) {
                return Err(Error::input(format!("target ratio {r} is not in [0, 1]")));
            }
        }
        if let Some(f) = first_fatal(mesh) {
            return Err(Error::input(format!("cannot simplify this mesh: {f}")));
        }
        let mut owned = None;
        let topo: &Topology = match given {
            Some(t) => t,
            None => owned.insert(Topology::build(mesh)?),
        };
        let n = mesh.positions.len();
        let weld = mesh.weld_ids();
        let faces = topo.faces.clone();
        let inert: Vec<bool> = faces
            .iter()
            .map(|t| t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
            .collect();
        let pos: Vec<[f64; 3]> = (0..n)
            .map(|v| dvec(mesh.positions[weld[v] as usize]))
            .collect();
        let attr = AttrSpace::new(mesh, opts.normal_weight, opts.uv_weight)
            .map(|space| WedgeQuadrics::new(mesh, space, &pos, &faces, &inert));
        let mut single_wedge = Vec::new();
        if attr.is_some() && !mesh.weld.is_empty() {
            single_wedge = vec![u32::MAX - 1; n];
            for (t, c) in faces.iter().zip(&mesh.faces) {
                for k in 0..3 {
                    let s = &mut single_wedge[t[k] as usize];
                    if *s == u32::MAX - 1 {
                        *s = c[k];
                    } else if *s != c[k] {
                        *s = u32::MAX;
                    }
                }
            }
        }
        let mut quad = vec![Quadric::default(); n];
        let mut flags = vec![0u8; n];
        let mut fnormal = vec![[0.0f64; 3]; nf];
        for (f, t) in faces.iter().enumerate() {
            if inert[f] {
                for &v in t {
                    flags[v as usize] |= LOCKED;
                }
                continue;
            }
            let [a, b, c] = t.map(|v| pos[v as usize]);
            let nrm = cross(sub(b, a), sub(c, a));
            let area2 = dot(nrm, nrm).sqrt();
            if let Some(nu) = unit(nrm) {
                fnormal[f] = nu;
                let q = Quadric::from_plane(nu, -dot(nu, a), 0.5 * area2);
                for &v in t {
                    quad[v as usize].add_assign(&q);
                }
            }
        }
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
        let seams = !mesh.weld.is_empty() || mesh.face_groups.is_some();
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
        let frozen_live = frozen_face.iter().filter(|&&x| x).count();
        // The topology is not needed from here on; free it (when it is ours) before the
        // big allocations (peak memory).
        drop(owned);
        // Corners (render vertices) are tracked only when they differ from weld ids.
        let corners = if mesh.weld.is_empty() {
            Vec::new()
        } else {
            mesh.faces.clone()
        };
        let conn = Connectivity::new(faces, corners, n, &inert);
        let mut s = Simplifier {
            mesh,
            opts: opts.clone(),
            weld,
            conn,
            pos,
            moved: vec![false; n],
            quad,
            flags,
            queue: Queue::default(),
            refusals: Vec::new(),
            refused_at: vec![NIL; n],
            frozen_face,
            normal0: fnormal,
            normals: mesh.normals.clone(),
            uvs: mesh.uvs.clone(),
            attr,
            single_wedge,
            live: nf,
            frozen_live,
            target: nf,
            max_cost: 0.0,
            collapses: 0,
            stopped_by_error: false,
            relaxed: false,
            last: None,
            mark: vec![0; n],
            stamp: 0,
            list: Vec::new(),
            nbrs: Vec::new(),
            gained: Vec::new(),
            killed: Vec::new(),
            wedges: Vec::new(),
        };
        s.requeue_all();
        Ok(s)
    }

    /// Current number of faces.
    pub fn face_count(&self) -> usize {
        self.live
    }

    /// Number of currently frozen faces.
    pub fn frozen_face_count(&self) -> usize {
        self.frozen_live
    }

    /// The collapse of edge (a, b) the rules allow, if any.
    fn plan(&self, a: u32, b: u32) -> Option<Plan> {
        let (fa, fb) = (self.flags[a as usize], self.flags[b as usize]);
        if (fa | fb) & (LOCKED | REMOVED) != 0 || fa & fb & FROZEN != 0 {
            return None;
        }
        let mut q = self.quad[a as usize].add(&self.quad[b as usize]);
        if (fa | fb) & FROZEN != 0 {
            if self.opts.freeze == FreezeMode::Strict {
                return None;
            }
            let (u, w) = if fa & FROZEN != 0 { (a, b) } else { (b, a) };
            let p = self.pos[u as usize];
            let mut cost = q.eval(p);
            if let Some(wq) = &self.attr {
                cost += self.fixed_attribute_cost(wq, u, w, p);
            }
            return Some(Plan {
                u,
                w,
                p,
                cost,
                half: true,
            });
        }
        if let Some(wq) = &self.attr {
            let gr = self.wedge_groups(a, b);
            for &(ra, rb) in &gr.g[..gr.n] {
                wq.add_eliminated(&Self::group_record(wq, ra, rb), &mut q);
            }
        }
        let (pa, pb) = (self.pos[a as usize], self.pos[b as usize]);
        let (p, cost) = place(&q, pa, pb);
        let (da, db) = (sub(p, pa), sub(p, pb));
        let (u, w) = if dot(da, da) <= dot(db, db) {
            (a, b)
        } else {
            (b, a)
        };
        Some(Plan {
            u,
            w,
            p,
            cost,
            half: false,
        })
    }

    /// The wedge groups merged by collapsing edge (a, b) (see [`Groups`]).
    fn wedge_groups(&self, a: u32, b: u32) -> Groups {
        let mut gr = Groups {
            n: 0,
            g: [(u32::MAX, u32::MAX); MAX_GROUPS],
        };
        if self.mesh.weld.is_empty() {
            // Render vertices are weld ids: one wedge per vertex.
            gr.push((a, b));
            return gr;
        }
        let (sa, sb) = (self.single_wedge[a as usize], self.single_wedge[b as usize]);
        if sa < u32::MAX - 1 && sb < u32::MAX - 1 {
            gr.push((sa, sb));
            return gr;
        }
        // Pairs first (faces on the edge), so unpaired copies are recognised.
        let mut single = [u32::MAX; MAX_GROUPS];
        let mut ns = 0;
        for &f in self.conn.vertex_faces(a) {
            let fi = f as usize;
            if !self.conn.alive[fi] {
                continue;
            }
            if self.conn.faces[fi].contains(&b) {
                let (rb, ra) = self.corners_of(fi, b, a);
                gr.push((ra, rb));
            } else if ns < MAX_GROUPS {
                let (_, r) = self.corners_of(fi, u32::MAX, a);
                if !single[..ns].contains(&r) {
                    single[ns] = r;
                    ns += 1;
                }
            }
        }
        for &r in &single[..ns] {
            if !gr.has_a(r) {
                gr.push((r, u32::MAX));
            }
        }
        for &f in self.conn.vertex_faces(b) {
            let fi = f as usize;
            if !self.conn.alive[fi] || self.conn.faces[fi].contains(&a) {
                continue;
            }
            let (_, r) = self.corners_of(fi, u32::MAX, b);
            if !gr.has_b(r) {
                gr.push((u32::MAX, r));
            }
        }
        gr
    }

    /// The merged attribute record of a wedge group.
    #[inline]
    fn group_record(wq: &WedgeQuadrics, ra: u32, rb: u32) -> Record<'_> {
        match (ra, rb) {
            (u32::MAX, r) | (r, u32::MAX) => wq.record(r),
            _ => wq.merged(ra, rb),
        }
    }

    /// Attribute cost of a half-edge collapse of w onto u at u's position `p`: u's
    /// attributes stay as they are, so each merged wedge is evaluated at them.
    fn fixed_attribute_cost(&self, wq: &WedgeQuadrics, u: u32, w: u32, p: [f64; 3]) -> f64 {
        let (a, b) = (u, w);
        let gr = self.wedge_groups(a, b);
        let normals = self.normals.as_deref();
        let uvs = self.uvs.as_deref();
        let mut cost = 0.0;
        for &(ra, rb) in &gr.g[..gr.n] {
            let rec = Self::group_record(wq, ra, rb);
            let keep = if ra != u32::MAX { ra } else { rb };
            let mut s = [0.0; MAX_DIMS];
            wq.space.values(keep as usize, normals, uvs, &mut s);
            cost += wq.eval_fixed(&rec, p, &s);
        }
        cost
    }

    /// Distinct live neighbours of `v` greater than `above`, ascending, into `out`.
    fn neighbours_into(&self, v: u32, above: Option<u32>, out: &mut Vec<u32>) {
        out.clear();
        let lo = above.unwrap_or(0);
        for &f in self.conn.vertex_faces(v) {
            if self.conn.alive[f as usize] {
                for &x in &self.conn.faces[f as usize] {
                    if x != v && (above.is_none() || x > lo) {
                        out.push(x);
                    }
                }
            }
        }
        out.sort_unstable();
        out.dedup();
    }

    /// Distinct live neighbours of `v`, ascending, into `self.nbrs`.
    fn collect_neighbours(&mut self, v: u32) {
        let mut nbrs = std::mem::take(&mut self.nbrs);
        self.neighbours_into(v, None, &mut nbrs);
        self.nbrs = nbrs;
    }

    /// Plans edge (a, b), `a < b`, now and queues it if a collapse is allowed.
    #[inline]
    fn queue_edge(&mut self, a: u32, b: u32) {
        if let Some(p) = self.plan(a, b) {
            self.queue.push(Entry { cost: p.cost, a, b });
        }
    }

    /// Whether `a` and `b` share a live face.
    fn adjacent(&self, a: u32, b: u32) -> bool {
        self.conn
            .vertex_faces(a)
            .iter()
            .any(|&f| self.conn.alive[f as usize] && self.conn.faces[f as usize].contains(&b))
    }

    /// Remembers that the collapse of (a, b) was refused.
    fn refuse(&mut self, a: u32, b: u32) {
        let id = self.refusals.len() as u32;
        self.refusals.push(Refusal {
            a,
            b,
            next_a: self.refused_at[a as usize],
            next_b: self.refused_at[b as usize],
            done: false,
        });
        self.refused_at[a as usize] = id;
        self.refused_at[b as usize] = id;
        self.flags[a as usize] |= REFUSED;
        self.flags[b as usize] |= REFUSED;
    }

    /// Empties the list of refused collapses at `v`, marking each done (so the other
    /// end's list skips it), and with `requeue` gives those whose edge still exists
    /// another chance (`v`'s neighbourhood changed). Without, they are dropped: the
    /// caller queues all of `v`'s edges itself.
    fn release_refused(&mut self, v: u32, requeue: bool) {
        self.flags[v as usize] &= !REFUSED;
        let mut r = std::mem::replace(&mut self.refused_at[v as usize], NIL);
        while r != NIL {
            let id = r;
            let x = self.refusals[id as usize];
            r = if x.a == v { x.next_a } else { x.next_b };
            if x.done {
                continue;
            }
            self.refusals[id as usize].done = true;
            let removed = (self.flags[x.a as usize] | self.flags[x.b as usize]) & REMOVED != 0;
            if requeue && !removed && self.adjacent(x.a, x.b) {
                self.queue_edge(x.a, x.b);
            }
        }
    }

    /// Plans every edge from scratch (all entries current, no refusals kept): the
    /// initial queue and the second stage. The plans are independent pure functions
    /// of the state, computed in parallel and collected in edge order, so the queue is
    /// the same on any thread count.
    fn requeue_all(&mut self) {
        self.last = None;
        self.refusals.clear();
        self.refused_at.iter_mut().for_each(|h| *h = NIL);
        self.flags.iter_mut().for_each(|f| *f &= !REFUSED);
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

    /// Collapses until at most `target` faces remain, the error bound is hit, or no
    /// valid collapse is left. May be called again with a smaller target.
    pub fn run_to(
        &mut self,
        target: usize,
        progress: &mut dyn FnMut(&Progress) -> bool,
    ) -> Result<()> {
        self.target = target;
        self.stopped_by_error = false;
        let faces_in = self.conn.faces.len();
        let mut since = 0usize;
        while self.live > target {
            let Some(top) = self.queue.peek() else {
                if self.relaxed {
                    break;
                }
                // Second stage: re-queue every edge under the relaxed drift rule. This
                // happens at the same point of the collapse sequence whatever the
                // target, so snapshots still equal separate runs.
                self.relaxed = true;
                self.requeue_all();
                continue;
            };
            // A stale key is a lower bound of the true cost: stopping here is exact.
            if self.opts.max_error.is_some_and(|m| top.cost > m) {
                self.stopped_by_error = true;
                break;
            }
            let (a, b) = (top.a, top.b);
            if (self.flags[a as usize] | self.flags[b as usize]) & REMOVED != 0
                || self.last.is_some_and(|l| same_key(&l, &top))
            {
                self.queue.pop();
                continue;
            }
            let Some(plan) = self.plan(a, b) else {
                self.queue.pop();
                continue;
            };
            // The entry is stale if its edge's cost changed since it was queued; then it
            // is the next collapse only if it is still no dearer than the next entry.
            // If not, the current plan takes the top's place (a pop and a push).
            let current = Entry {
                cost: plan.cost,
                a,
                b,
            };
            if !same_key(&current, &top)
                && self
                    .queue
                    .peek_second()
                    .is_some_and(|n| !not_after(&current, &n))
            {
                self.queue.replace_top(current);
                continue;
            }
            self.queue.pop();
            self.last = Some(current);
            match self.try_collapse(plan) {
                Outcome::Collapsed => {
                    self.collapses += 1;
                    self.max_cost = self.max_cost.max(plan.cost);
                    since += 1;
                    if since >= PROGRESS_EVERY {
                        since = 0;
                        let p = Progress {
                            faces: self.live,
                            target,
                            faces_in,
                        };
                        if !progress(&p) {
                            return Err(Error::Cancelled);
                        }
                    }
                }
                Outcome::Refused => self.refuse(a, b),
                Outcome::Gone => {}
            }
        }
        Ok(())
    }

    /// Releases the given input faces from the frozen set (for LOD chains going from
    /// fine to coarse). Faces already not frozen are ignored.
    pub fn unfreeze(&mut self, faces: &[u32]) -> Result<()> {
        let nf = self.conn.faces.len();
        for &f in faces {
            if f as usize >= nf {
                return Err(Error::input(format!(
                    "unfreeze: face {f} out of range ({nf} faces)"
                )));
            }
        }
        for &f in faces {
            if std::mem::replace(&mut self.frozen_face[f as usize], false) {
                self.frozen_live -= 1;
            }
        }
        let was: Vec<bool> = self.flags.iter().map(|&x| x & FROZEN != 0).collect();
        for x in &mut self.flags {
            *x &= !FROZEN;
        }
        for f in 0..nf {
            if self.frozen_face[f] && self.conn.alive[f] {
                for v in self.conn.faces[f] {
                    self.flags[v as usize] |= FROZEN;
                }
            }
        }
        // Released vertices: their entries are stale (and their costs may now be lower:
        // a free collapse can beat the half-edge one), so every edge of theirs gets a
        // fresh entry; the stale ones become duplicates, skipped when they surface.
        let freed: Vec<bool> = was
            .iter()
            .zip(&self.flags)
            .map(|(&w, &f)| w && f & (FROZEN | REMOVED) == 0)
            .collect();
        for v in 0..freed.len() as u32 {
            if !freed[v as usize] {
                continue;
            }
            self.release_refused(v, false);
            self.collect_neighbours(v);
            for i in 0..self.nbrs.len() {
                let x = self.nbrs[i];
                if !freed[x as usize] || x > v {
                    let (a, b) = if v < x { (v, x) } else { (x, v) };
                    self.queue_edge(a, b);
                }
            }
        }
        Ok(())
    }

    /// Checks a planned collapse and performs it if it is valid.
    fn try_collapse(&mut self, plan: Plan) -> Outcome {
        let Plan {
            mut u,
            mut w,
            p,
            half,
            ..
        } = plan;
        match self.topology_ok(u, w) {
            None => return Outcome::Gone,
            Some(false) => return Outcome::Refused,
            Some(true) => {}
        }
        if !self.seams_ok(u, w) {
            if half || !self.seams_ok(w, u) {
                return Outcome::Refused;
            }
            std::mem::swap(&mut u, &mut w);
        }
        if !self.geometry_ok(u, w, p, half) {
            return Outcome::Refused;
        }
        self.apply(u, w, p);
        Outcome::Collapsed
    }

    /// A fresh pair of marks `s`, `s + 1` for [`Self::mark`] (no vertex carries either).
    fn next_stamp(&mut self) -> u16 {
        self.stamp = self.stamp.wrapping_add(2);
        if self.stamp < 2 {
            self.mark.iter_mut().for_each(|m| *m = 0);
            self.stamp = 2;
        }
        self.stamp
    }

    /// Link condition, boundary pinching and minimum valence; `None` when the edge no
    /// longer exists.
    fn topology_ok(&mut self, u: u32, w: u32) -> Option<bool> {
        let s = self.next_stamp();
        let mut nu = 0usize;
        let mut edge_faces = 0usize;
        for &f in self.conn.vertex_faces(u) {
            if !self.conn.alive[f as usize] {
                continue;
            }
            let t = self.conn.faces[f as usize];
            if t.contains(&w) {
                edge_faces += 1;
            }
            for x in t {
                if x != u && self.mark[x as usize] != s {
                    self.mark[x as usize] = s;
                    nu += 1;
                }
            }
        }
        if edge_faces == 0 {
            return None;
        }
        if edge_faces > 2 {
            return Some(false);
        }
        let (mut common, mut extra) = (0usize, 0usize);
        for &f in self.conn.vertex_faces(w) {
            if !self.conn.alive[f as usize] {
                continue;
            }
            for x in self.conn.faces[f as usize] {
                if x == w || x == u {
                    continue;
                }
                let m = self.mark[x as usize];
                if m == s {
                    common += 1;
                    self.mark[x as usize] = s + 1;
                } else if m != s + 1 {
                    extra += 1;
                    self.mark[x as usize] = s + 1;
                }
            }
        }
        if common != edge_faces {
            return Some(false);
        }
        let bu = self.flags[u as usize] & BOUNDARY != 0;
        let bw = self.flags[w as usize] & BOUNDARY != 0;
        if edge_faces == 2 && bu && bw {
            return Some(false);
        }
        if edge_faces == 1 && !(bu && bw) {
            return Some(false);
        }
        let valence = nu - 1 + extra;
        Some(valence >= if bu || bw { 2 } else { 3 })
    }

    /// Whether w's render copies map injectively onto u's (see [`super::constraints`]).
    fn seams_ok(&self, u: u32, w: u32) -> bool {
        if self.mesh.weld.is_empty() {
            return true;
        }
        let mut pairs = [(u32::MAX, u32::MAX); 2];
        let mut np = 0;
        for &f in self.conn.vertex_faces(w) {
            let fi = f as usize;
            if !self.conn.alive[fi] || !self.conn.faces[fi].contains(&u) {
                continue;
            }
            let (rw, ru) = self.corners_of(fi, w, u);
            if np == 2 {
                return false;
            }
            pairs[np] = (rw, ru);
            np += 1;
        }
        if np == 2 {
            let ((w0, u0), (w1, u1)) = (pairs[0], pairs[1]);
            if (w0 == w1) != (u0 == u1) {
                return false;
            }
        }
        for &f in self.conn.vertex_faces(w) {
            let fi = f as usize;
            if !self.conn.alive[fi] {
                continue;
            }
            let k = self.conn.faces[fi]
                .iter()
                .position(|&x| x == w)
                .unwrap_or(0);
            let rw = self.conn.corners[fi][k];
            if !pairs[..np].iter().any(|&(a, _)| a == rw) {
                return false;
            }
        }
        true
    }

    /// Render-vertex triple of face `f`: the tracked corners, or the weld ids when the
    /// mesh has no seams (then every vertex is its own only render copy).
    #[inline]
    fn corner_ids(&self, f: usize) -> [u32; 3] {
        if self.mesh.weld.is_empty() {
            self.conn.faces[f]
        } else {
            self.conn.corners[f]
        }
    }

    #[inline]
    fn corners_of(&self, f: usize, w: u32, u: u32) -> (u32, u32) {
        let t = self.conn.faces[f];
        let c = self.corner_ids(f);
        let mut rw = u32::MAX;
        let mut ru = u32::MAX;
        for k in 0..3 {
            if t[k] == w {
                rw = c[k];
            } else if t[k] == u {
                ru = c[k];
            }
        }
        (rw, ru)
    }

    /// No face that moves may flip or turn into a sliver.
    fn geometry_ok(&self, u: u32, w: u32, p: [f64; 3], half: bool) -> bool {
        let min_cos = self.opts.min_normal_cos;
        let check = |v: u32, other: u32| -> bool {
            for &f in self.conn.vertex_faces(v) {
                let fi = f as usize;
                if !self.conn.alive[fi] {
                    continue;
                }
                let t = self.conn.faces[fi];
                if t.contains(&other) {
                    continue;
                }
                let before = t.map(|x| self.pos[x as usize]);
                let mut after = before;
                for k in 0..3 {
                    if t[k] == v {
                        after[k] = p;
                    }
                }
                let Some(n1) = moved_normal(before, after, min_cos) else {
                    return false;
                };
                // No face may end up facing against the input face it descends from.
                let d = dot(n1, self.normal0[fi]);
                let c = if self.relaxed { 0.0 } else { ANCESTOR_MIN_COS };
                if d < 0.0 || d * d < c * c * dot(n1, n1) {
                    return false;
                }
            }
            true
        };
        check(w, u) && (half || check(u, w))
    }

    /// Performs the collapse of w into u at position p.
    fn apply(&mut self, u: u32, w: u32, p: [f64; 3]) {
        let seams = !self.mesh.weld.is_empty();
        // The edges u gains: (u, x) for the neighbours x of w that are not u's (the
        // link condition held, so u and w share only the apexes of the collapsed
        // faces). Found with marks: u's neighbours carry `s`.
        let mut gained = std::mem::take(&mut self.gained);
        gained.clear();
        let s = self.next_stamp();
        // Render-copy map of w → u from the faces on the edge.
        let mut pairs = [(u32::MAX, u32::MAX); 2];
        let mut np = 0;
        self.killed.clear();
        self.list.clear();
        for &f in self.conn.vertex_faces(u) {
            let fi = f as usize;
            if !self.conn.alive[fi] {
                continue;
            }
            let t = self.conn.faces[fi];
            for x in t {
                self.mark[x as usize] = s;
            }
            if !t.contains(&w) {
                self.list.push(f);
            }
        }
        let wf_start = self.list.len();
        let nwf = self.conn.vertex_faces(w).len();
        for i in 0..nwf {
            let f = self.conn.vertex_faces(w)[i];
            let fi = f as usize;
            if !self.conn.alive[fi] {
                continue;
            }
            if self.conn.faces[fi].contains(&u) {
                if np < 2 {
                    pairs[np] = self.corners_of(fi, w, u);
                    np += 1;
                }
                self.conn.alive[fi] = false;
                self.live -= 1;
                self.killed.push(f);
            } else {
                for x in self.conn.faces[fi] {
                    if self.mark[x as usize] != s {
                        self.mark[x as usize] = s;
                        gained.push(x);
                    }
                }
                self.list.push(f);
            }
        }
        for i in wf_start..self.list.len() {
            let fi = self.list[i] as usize;
            for k in 0..3 {
                if self.conn.faces[fi][k] == w {
                    self.conn.faces[fi][k] = u;
                    // Without seams the corners are the weld ids themselves (see
                    // `corner_ids`): nothing to track.
                    if seams {
                        let rw = self.conn.corners[fi][k];
                        if let Some(&(_, ru)) = pairs[..np].iter().find(|&&(a, _)| a == rw) {
                            self.conn.corners[fi][k] = ru;
                        }
                    }
                }
            }
        }
        let list = std::mem::take(&mut self.list);
        self.conn.set_vertex_faces(u, &list);
        self.list = list;
        self.conn.clear_vertex(w);
        for i in 0..self.killed.len() {
            let t = self.conn.faces[self.killed[i] as usize];
            for x in t {
                if x != u && x != w {
                    self.conn.retain_alive(x);
                }
            }
        }
        let (ui, wi) = (u as usize, w as usize);
        self.update_wedges(u, p, &pairs[..np]);
        self.interpolate_attributes(u, w, p, &pairs[..np]);
        if self.pos[ui] != p {
            self.pos[ui] = p;
            self.moved[ui] = true;
        }
        let qw = self.quad[wi];
        self.quad[ui].add_assign(&qw);
        if self.flags[wi] & BOUNDARY != 0 {
            self.flags[ui] |= BOUNDARY;
        }
        self.flags[wi] |= REMOVED;
        // u changed: its queued entries are stale from now on and get re-planned
        // when they surface. w's entries die with w. The edges u gained from w are
        // new and get planned now (in any order: pushes do not change the pop order).
        for &x in &gained {
            let (a, b) = if u < x { (u, x) } else { (x, u) };
            self.queue_edge(a, b);
        }
        self.gained = gained;
        // Refused collapses around u get another chance: its neighbourhood changed.
        // (Any order will do: pushes do not change the pop order.)
        for i in 0..self.conn.vertex_faces(u).len() {
            let f = self.conn.vertex_faces(u)[i] as usize;
            for x in self.conn.faces[f] {
                if self.flags[x as usize] & REFUSED != 0 {
                    self.release_refused(x, true);
                }
            }
        }
    }

    /// Gives every surviving render copy of `u` the attributes interpolated between it
    /// and the matching copy of `w` at the projection of `p` onto the edge. A vertex
    /// that stays where it is (half-edge collapse, frozen) keeps its attributes bit for
    /// bit.
    /// Attributes handled by the attribute quadrics are left to [`Self::update_wedges`].
    fn interpolate_attributes(&mut self, u: u32, w: u32, p: [f64; 3], pairs: &[(u32, u32)]) {
        let (do_n, do_uv) = match &self.attr {
            Some(a) => (!a.space.normals, !a.space.uvs),
            None => (true, true),
        };
        let do_n = do_n && self.normals.is_some();
        let do_uv = do_uv && self.uvs.is_some();
        if !do_n && !do_uv {
            return;
        }
        let (pu, pw) = (self.pos[u as usize], self.pos[w as usize]);
        let d = sub(pw, pu);
        let l2 = dot(d, d);
        if l2 == 0.0 {
            return;
        }
        let t = (dot(sub(p, pu), d) / l2).clamp(0.0, 1.0);
        if t == 0.0 {
            return;
        }
        // Every render copy of u must have a partner in w; otherwise (a free vertex
        // merging into a seam vertex) interpolating one side only would tear the seam's
        // attribute match, so u keeps its attributes.
        if !self.mesh.weld.is_empty() {
            for &f in self.conn.vertex_faces(u) {
                let fi = f as usize;
                if !self.conn.alive[fi] {
                    continue;
                }
                let (_, ru) = self.corners_of(fi, u32::MAX, u);
                if !pairs.iter().any(|&(_, x)| x == ru) {
                    return;
                }
            }
        }
        let mut done = [u32::MAX; 2];
        for (k, &(rw, ru)) in pairs.iter().enumerate() {
            if done.contains(&ru) {
                continue;
            }
            done[k] = ru;
            let (rw, ru) = (rw as usize, ru as usize);
            if let Some(n) = self.normals.as_mut().filter(|_| do_n) {
                let m: [f64; 3] =
                    std::array::from_fn(|c| (1.0 - t) * n[ru][c] as f64 + t * n[rw][c] as f64);
                let l = dot(m, m).sqrt();
                if l > 0.0 {
                    n[ru] = m.map(|c| (c / l) as f32);
                }
            }
            if let Some(uv) = self.uvs.as_mut().filter(|_| do_uv) {
                uv[ru] = std::array::from_fn(|c| {
                    ((1.0 - t) * uv[ru][c] as f64 + t * uv[rw][c] as f64) as f32
                });
            }
        }
    }

    /// With attribute quadrics: merges the quadric of every copy of w into its partner
    /// copy of u, then gives every copy of u the optimal attributes at `p`. A frozen
    /// survivor (half-edge collapse) keeps its attributes bit for bit.
    fn update_wedges(&mut self, u: u32, p: [f64; 3], pairs: &[(u32, u32)]) {
        let Some(wq) = &mut self.attr else {
            return;
        };
        for (k, &(rw, ru)) in pairs.iter().enumerate() {
            if !pairs[..k].contains(&(rw, ru)) {
                wq.merge_into(ru, rw);
            }
        }
        if self.flags[u as usize] & FROZEN != 0 {
            return;
        }
        let mut wedges = std::mem::take(&mut self.wedges);
        wedges.clear();
        let single = match self.single_wedge.get(u as usize) {
            None => Some(u),
            Some(&r) if r < u32::MAX - 1 => Some(r),
            _ => None,
        };
        wedges.extend(single);
        for &f in self.conn.vertex_faces(u) {
            let fi = f as usize;
            if single.is_none() && self.conn.alive[fi] {
                let (_, r) = self.corners_of(fi, u32::MAX, u);
                if !wedges.contains(&r) {
                    wedges.push(r);
                }
            }
        }
        let wq = self.attr.as_ref().expect("checked above");
        for &r in &wedges {
            if let Some(s) = wq.optimum(&wq.record(r), p) {
                wq.write(r as usize, &s, self.normals.as_mut(), self.uvs.as_mut());
            }
        }
        self.wedges = wedges;
    }

    /// The current mesh and its bookkeeping.
    pub fn snapshot(&self) -> Simplified {
        let m = self.mesh;
        let nv = m.positions.len();
        let nf = self.conn.faces.len();
        let mut new_id = vec![u32::MAX; nv];
        for f in 0..nf {
            if self.conn.alive[f] {
                for r in self.corner_ids(f) {
                    new_id[r as usize] = 0;
                }
            }
        }
        let mut vertex_origin = Vec::new();
        for (r, id) in new_id.iter_mut().enumerate() {
            if *id == 0 {
                *id = vertex_origin.len() as u32;
                vertex_origin.push(r as u32);
            }
        }
        let positions: Vec<[f32; 3]> = vertex_origin
            .iter()
            .map(|&r| {
                let root = self.weld[r as usize] as usize;
                if self.moved[root] {
                    self.pos[root].map(|c| c as f32)
                } else {
                    m.positions[r as usize]
                }
            })
            .collect();
        let normals = self
            .normals
            .as_ref()
            .map(|n| vertex_origin.iter().map(|&r| n[r as usize]).collect());
        let uvs = self
            .uvs
            .as_ref()
            .map(|n| vertex_origin.iter().map(|&r| n[r as usize]).collect());
        let mut faces = Vec::with_capacity(self.live);
        let mut face_origin = Vec::with_capacity(self.live);
        let mut frozen = Vec::with_capacity(self.live);
        for f in 0..nf {
            if self.conn.alive[f] {
                faces.push(self.corner_ids(f).map(|r| new_id[r as usize]));
                face_origin.push(f as u32);
                frozen.push(self.frozen_face[f]);
            }
        }
        let face_groups = m
            .face_groups
            .as_ref()
            .map(|g| face_origin.iter().map(|&f| g[f as usize]).collect());
        let weld = if m.weld.is_empty() {
            Vec::new()
        } else {
            // Representative of each weld class: its first surviving copy.
            let mut rep = vec![u32::MAX; nv];
            vertex_origin
                .iter()
                .enumerate()
                .map(|(i, &r)| {
                    let root = self.weld[r as usize] as usize;
                    if rep[root] == u32::MAX {
                        rep[root] = i as u32;
                    }
                    rep[root]
                })
                .collect()
        };
        let file_vertex_count = vertex_origin
            .iter()
            .take_while(|&&r| (r as usize) < m.file_vertex_count)
            .count();
        let frozen_faces = frozen.iter().filter(|&&x| x).count();
        let mesh = Mesh {
            positions,
            normals,
            uvs,
            faces,
            face_groups,
            groups: m.groups.clone(),
            weld,
            file_vertex_count,
        };
        let target_reached = self.live <= self.target;
        let reason = if target_reached {
            None
        } else if self.stopped_by_error {
            Some(format!(
                "stopped at {} faces: the next collapse would exceed the maximum error",
                self.live
            ))
        } else if self.frozen_live >= self.target {
            Some(format!(
                "stopped at {} faces: the frozen region alone has {} faces, the target is {}",
                self.live, self.frozen_live, self.target
            ))
        } else {
            Some(format!(
                "stopped at {} faces ({} frozen): every remaining collapse would flip or \
                 degenerate a face, break manifoldness or genus, tear a seam, or move a \
                 frozen or locked vertex",
                self.live, self.frozen_live
            ))
        };
        Simplified {
            faces_out: mesh.faces.len(),
            mesh,
            vertex_origin,
            face_origin,
            frozen,
            frozen_faces,
            faces_in: nf,
            target: self.target,
            target_reached,
            reason,
            error: self.max_cost,
            collapses: self.collapses,
        }
    }

    /// Internal consistency of the working state (for tests): every live face is listed
    /// at each of its vertices, no live face repeats a vertex or uses a removed vertex,
    /// and no frozen vertex has moved.
    pub fn check_state(&self) -> std::result::Result<(), String> {
        let nf = self.conn.faces.len();
        let mut live = 0;
        for f in 0..nf {
            if !self.conn.alive[f] {
                continue;
            }
            live += 1;
            let t = self.conn.faces[f];
            let inert = t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
            for &v in &t {
                if self.flags[v as usize] & REMOVED != 0 {
                    return Err(format!("face {f} uses removed vertex {v}"));
                }
                if !inert && !self.conn.vertex_faces(v).contains(&(f as u32)) {
                    return Err(format!("face {f} not listed at vertex {v}"));
                }
                if self.weld[self.corner_ids(f)[t.iter().position(|&x| x == v).unwrap()] as usize]
                    != v
                {
                    return Err(format!("face {f}: corner of {v} is not one of its copies"));
                }
            }
            if self.frozen_face[f] {
                for &v in &t {
                    if self.moved[v as usize] {
                        return Err(format!("frozen face {f}: vertex {v} moved"));
                    }
                }
                if self.corner_ids(f) != self.mesh.faces[f] {
                    return Err(format!("frozen face {f} changed its corners"));
                }
            }
        }
        if live != self.live {
            return Err(format!("live count {} but {} live faces", self.live, live));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A bumpy open grid with a frozen patch, simplified in small steps with the
    /// internal invariants checked after every step.
    #[test]
    fn state_stays_consistent_step_by_step() {
        let n = 12;
        let mut p = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let (x, y) = (i as f32 / n as f32, j as f32 / n as f32);
                p.push([x, y, 0.1 * (7.0 * x).sin() * (5.0 * y).cos()]);
            }
        }
        let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
        let mut f = Vec::new();
        for j in 0..n {
            for i in 0..n {
                f.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                f.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        let m = Mesh::from_triangles(p, f);
        let mut frozen = vec![false; m.faces.len()];
        for k in [40, 41, 42, 65, 66, 130] {
            frozen[k] = true;
        }
        for strict in [false, true] {
            let opts = SimplifyOptions::default().strict_freeze(strict);
            let mut s = Simplifier::new(&m, &frozen, &opts).unwrap();
            s.check_state().unwrap();
            let mut t = m.faces.len();
            while t > 4 {
                t -= 7;
                s.run_to(t, &mut |_| true).unwrap();
                s.check_state().unwrap_or_else(|e| panic!("at {t}: {e}"));
            }
        }
    }
}
