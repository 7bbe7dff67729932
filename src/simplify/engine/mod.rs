//! The greedy collapse loop (QSlim 2.1 `MxEdgeQSlim::decimate` / `apply_contraction`)
//! over [`Connectivity`], with the freezing rules of `METHOD.md` §2.6. See the module
//! docs of [`crate::simplify`] for the outline.
//!
//! The parts, in the order a run meets them:
//! - [`setup`]: validation, locks, quadrics, the first plans;
//! - [`blocks`]: for big meshes, the spatial blocks collapsed in parallel first;
//! - this file: the engine's state and the greedy loop ([`Simplifier::run_to`]);
//! - [`plan`]: an edge's placement and cost, the queue pushes, the refusal lists;
//! - [`checks`]: link condition, seams, flips and slivers;
//! - [`collapse`]: applying a collapse, attributes included;
//! - [`snapshot`]: reading the result out.

mod blocks;
mod checks;
mod collapse;
mod plan;
mod setup;
mod snapshot;

pub use blocks::Partition;

use super::attributes::WedgeQuadrics;
use super::connectivity::Connectivity;
use super::heap::{not_after, same_key, Entry, Queue};
use super::quadric::Quadric;
use super::{Progress, SimplifyOptions};
use crate::mesh::{Mesh, Topology};
use crate::{Error, Result};

const FROZEN: u8 = 1;
const LOCKED: u8 = 2;
const BOUNDARY: u8 = 4;
const REMOVED: u8 = 8;
/// The vertex has refused collapses waiting in its list.
const REFUSED: u8 = 16;

/// End of a refusal list.
const NIL: u32 = u32::MAX;

/// [`Simplifier::single_wedge`] of a vertex no face has reached yet (during set-up).
const NO_COPY: u32 = u32::MAX - 1;
/// [`Simplifier::single_wedge`] of a vertex with several render copies (on a seam).
const SEVERAL_COPIES: u32 = u32::MAX;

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

/// Whether a face repeats a (welded) vertex: such faces are inert, kept as they are
/// and listed at no vertex.
#[inline]
fn repeats_vertex(t: &[u32; 3]) -> bool {
    t[0] == t[1] || t[1] == t[2] || t[0] == t[2]
}

/// Smallest queue worth purging of its dead entries (see [`Simplifier::purge_dead`]).
const PURGE_MIN: usize = 256;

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
    /// render copy, or [`SEVERAL_COPIES`] when it has several (a seam vertex). A collapse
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
    /// Whether the queue is built (on the first [`Simplifier::run_to`], after the
    /// block stage if there is one, and again after a later block stage).
    queued: bool,
    /// A block of a partitioned run: no second stage (the global pass has it).
    single_stage: bool,
    /// Number of blocks of the latest block stage's first round (1: none ran).
    blocks: usize,
    /// After the block stage the state is renumbered to what is left: the input
    /// vertex of every vertex and the input face of every face slot (empty: the
    /// identity), and every input face's slot (`u32::MAX`: gone).
    vertex_input: Vec<u32>,
    face_input: Vec<u32>,
    face_compact: Vec<u32>,
    /// The last entry tried: an identical entry right after it is a duplicate.
    last: Option<Entry>,
    /// Queue entries made dead (an endpoint removed) since the queue was last purged
    /// of them, counted low: one per edge of each removed vertex.
    dead: usize,
    /// Whether dead entries are purged (always, but for the test that shows purging
    /// changes nothing).
    purge: bool,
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

    /// Current number of faces.
    pub fn face_count(&self) -> usize {
        self.live
    }

    /// Number of currently frozen faces.
    pub fn frozen_face_count(&self) -> usize {
        self.frozen_live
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
        let faces_in = self.mesh.faces.len();
        // The block stage runs wherever it applies: before the queue is first built,
        // and on a later call (the next level of an LOD chain) with enough left to
        // collapse. The state is renumbered then, and the queue built anew.
        if self.run_blocks(target) {
            self.queued = false;
            self.report(target, faces_in, progress)?;
        }
        if !self.queued {
            self.queued = true;
            let t0 = std::time::Instant::now();
            self.requeue_all();
            log::trace!("queue of {} faces built in {:?}", self.live, t0.elapsed());
        }
        let mut since = 0usize;
        while self.live > target {
            let Some(top) = self.queue.peek() else {
                if self.relaxed || self.single_stage {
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
                    if self.purge
                        && self.dead > self.queue.len() / 2
                        && self.queue.len() > PURGE_MIN
                    {
                        self.purge_dead();
                    }
                    self.max_cost = self.max_cost.max(plan.cost);
                    since += 1;
                    if since >= PROGRESS_EVERY {
                        since = 0;
                        self.report(target, faces_in, progress)?;
                    }
                }
                Outcome::Refused => self.refuse(a, b),
                Outcome::Gone => {}
            }
        }
        Ok(())
    }

    /// Drops the queue's entries of removed vertices. The loop would pop and skip them
    /// one by one (each a walk down the heap); dropping them in one pass, once they
    /// are about half the queue, leaves the order of the others as it was, so the run
    /// is the same.
    fn purge_dead(&mut self) {
        let flags = &self.flags;
        self.queue
            .retain(|e| (flags[e.a as usize] | flags[e.b as usize]) & REMOVED == 0);
        self.dead = 0;
    }

    /// Calls the progress callback; [`Error::Cancelled`] when it says stop.
    fn report(
        &self,
        target: usize,
        faces_in: usize,
        progress: &mut dyn FnMut(&Progress) -> bool,
    ) -> Result<()> {
        let p = Progress {
            faces: self.live,
            target,
            faces_in,
        };
        if progress(&p) {
            Ok(())
        } else {
            Err(Error::Cancelled)
        }
    }

    /// Releases the given input faces from the frozen set (for LOD chains going from
    /// fine to coarse). Faces already not frozen, or gone, are ignored.
    pub fn unfreeze(&mut self, faces: &[u32]) -> Result<()> {
        let nf_in = self.mesh.faces.len();
        for &f in faces {
            if f as usize >= nf_in {
                return Err(Error::input(format!(
                    "unfreeze: face {f} out of range ({nf_in} faces)"
                )));
            }
        }
        let nf = self.conn.faces.len();
        let slots: Vec<u32> = if self.face_compact.is_empty() {
            faces.to_vec()
        } else {
            faces
                .iter()
                .map(|&f| self.face_compact[f as usize])
                .filter(|&s| s != u32::MAX)
                .collect()
        };
        for &f in &slots {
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
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A bumpy open grid of `n` × `n` squares.
    fn bumpy_grid(n: usize) -> Mesh {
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
        Mesh::from_triangles(p, f)
    }

    /// Dropping the queue's dead entries leaves every collapse as it was.
    #[test]
    fn purging_dead_entries_changes_nothing() {
        let m = bumpy_grid(40);
        let mut frozen = vec![false; m.faces.len()];
        frozen[1000..1100].iter_mut().for_each(|z| *z = true);
        let opts = SimplifyOptions::default();
        let mut with = Simplifier::new(&m, &frozen, &opts).unwrap();
        let mut without = Simplifier::new(&m, &frozen, &opts).unwrap();
        without.purge = false;
        for t in [2400, 900, 200, 40] {
            with.run_to(t, &mut |_| true).unwrap();
            without.run_to(t, &mut |_| true).unwrap();
            let (a, b) = (with.snapshot(), without.snapshot());
            assert_eq!(a.mesh.faces, b.mesh.faces, "at {t}");
            assert_eq!(a.mesh.positions, b.mesh.positions, "at {t}");
            assert_eq!(a.collapses, b.collapses);
            if t == 900 {
                // The purges did happen: a quarter or more of the entries were dead.
                assert!(4 * with.queue.len() < 3 * without.queue.len());
            }
        }
    }

    /// A bumpy open grid with a frozen patch, simplified in small steps with the
    /// internal invariants checked after every step.
    #[test]
    fn state_stays_consistent_step_by_step() {
        let m = bumpy_grid(12);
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
