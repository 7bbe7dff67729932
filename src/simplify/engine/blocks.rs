//! Partitioned parallel collapse for big meshes: cut the mesh into spatial blocks,
//! collapse each block's interior in parallel with its border locked, sew the blocks
//! back, and let one global greedy pass finish to the exact budget.
//!
//! References: H. Hoppe, "Smooth view-dependent level-of-detail control and its
//! application to terrain rendering", IEEE Visualization 1998 (blocks simplified with
//! their shared borders fixed, then stitched and simplified again); M. Franc,
//! V. Skala, "Parallel triangular mesh decimation", SCCG 2000 (independent regions
//! decimated by parallel workers).
//!
//! Outline:
//! 1. the live faces are split into `k` blocks (a power of two fixed by the face count
//!    and [`Partition::block_faces`], and small enough that every block keeps at least
//!    256 faces of the goal below; never by the thread count) by recursive median
//!    bisection of a sample of their centroids along the longest axis of each part's
//!    bounding box;
//! 2. a vertex whose faces all lie in one block is that block's; every other vertex is
//!    on a border and is locked while the blocks run;
//! 3. each block becomes a [`Simplifier`] of its own (local numbering, the global
//!    quadrics, flags, input normals and frozen faces), run in parallel under the
//!    strict drift rule: phase A takes it to 4 and 2 times its part of the goal, the
//!    budget plus ([`Partition::share`] − 1) × the room (the budget, or a seventh of
//!    the faces to remove when that is less: a budget above an eighth of the faces),
//!    or half and a quarter of the way there, when nearer, and notes the cost reached
//!    at each; phase B collapses, in every block,
//!    everything cheaper than one cost bound at which those cost curves (a power law
//!    per block) add up to the goal, as the global greedy order would;
//! 4. the state is rebuilt from the blocks' results, renumbered to what is left (so
//!    what follows works on arrays of that size): blocks own disjoint vertices and
//!    faces, so every value is gathered from its owner (border vertices did not
//!    change);
//! 5. a second round does 1–4 again with the cuts along the second-longest axis of
//!    each part, with a tenth of the first round's room (1.05 × the budget for the
//!    default share): the strips of full-resolution faces along the first round's
//!    cuts now lie inside blocks, and what the blocks can still take off costs the
//!    serial global pass three times as much per collapse (its arrays are beyond the
//!    caches);
//! 6. the global loop continues from there with every check.
//!
//! No block goes below its proportional part of the budget itself, whatever the cost
//! bound, so the global pass always has at least the budget to work down from. The
//! blocks stop at the goal plus their faces with a border vertex (which they cannot
//! remove), so a round is skipped when that leaves it less than a tenth of the faces
//! to take off (typically the second round of a goal near the face count).
//!
//! The result depends on the blocks, not on the threads: it is the same on any number
//! of threads. Normals and UVs go with their vertices (attribute quadrics included).
//! On a mesh with seams (several render copies of one position) a render copy goes
//! with its weld vertex: into the block that owns it, locked with it on a border. A
//! block numbers its vertices and their copies in one local range and tracks its
//! faces' corners in it, as the whole mesh would; collapses change neither the weld
//! map nor a vertex's single copy, so the sewing renumbers the state's own.

use super::setup::{Parts, CHUNK};
use super::{repeats_vertex, Simplifier, LOCKED, NIL, NO_COPY, REMOVED};
use crate::mesh::Mesh;
use crate::simplify::connectivity::Connectivity;
use crate::{Error, Result};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};

/// How a big simplification splits into parallel blocks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Partition {
    /// Faces per block, about: a mesh is cut into the power of two of blocks nearest
    /// to its face count divided by this, and runs in one piece when that is below 2.
    /// 0 turns partitioning off.
    pub block_faces: usize,
    /// How far the blocks go: the first round aims at the budget plus `share - 1`
    /// times the room, the second at a tenth of that above the budget, and the global
    /// pass does the rest. The room is the budget, or a seventh of the faces to remove
    /// when that is less (a budget above an eighth of the faces). Higher leaves more to
    /// the global greedy order (slower).
    pub share: f64,
}

impl Default for Partition {
    fn default() -> Self {
        Partition {
            block_faces: 16_384,
            share: 1.5,
        }
    }
}

impl Partition {
    /// No partitioning: every mesh runs in one piece.
    pub const OFF: Partition = Partition {
        block_faces: 0,
        share: 1.0,
    };

    /// Checks the fields.
    pub fn check(&self) -> Result<()> {
        if !(self.share >= 1.0 && self.share.is_finite()) {
            return Err(Error::input(format!(
                "partition share {} must be finite and at least 1",
                self.share
            )));
        }
        Ok(())
    }

    /// Number of blocks for `faces` live faces (0 or 1: one piece).
    pub fn blocks_for(&self, faces: usize) -> usize {
        if self.block_faces == 0 || faces < 2 * self.block_faces {
            return 1;
        }
        let r = faces as f64 / self.block_faces as f64;
        1usize << (r.log2().round() as u32).min(12)
    }
}

/// Marks a border vertex in the per-vertex block owner table.
const BORDER: u32 = u32::MAX - 1;
/// A vertex with no live face.
const NONE: u32 = u32::MAX;

/// One block: the global ids of its vertices and their render copies (ascending, with
/// which of them are its own) and the mesh its simplifier borrows. A block's simplifier
/// reads no more of that mesh than its normals, UVs and, with seams, its weld map and
/// its faces' corners (all in local numbering): the mesh has no positions of its own,
/// and its faces by weld id are in the block's [`Parts`].
struct Block {
    mesh: Mesh,
    verts: Vec<u32>,
    interior: Vec<bool>,
}

/// A block's state after its run, to be sewn back.
struct Done {
    parts: Parts,
    /// Its faces' corners (render copies, local ids) on a mesh with seams.
    corners: Vec<[u32; 3]>,
    normals: Option<Vec<[f32; 3]>>,
    uvs: Option<Vec<[f32; 2]>>,
    collapses: usize,
    max_cost: f64,
}

/// A block's cost curve from phase A: `(cost reached, live collapsible faces)` at two
/// points.
struct Level {
    at: [(f64, usize); 2],
}

impl Level {
    /// Collapsible faces the block would have with every collapse cheaper than `tau`
    /// done:
    /// a power law L ∝ τ^(−1/k) through the two points (k = 3, the smooth-surface
    /// value, when they do not give one), never above where the block already is.
    fn faces_at(&self, tau: f64) -> f64 {
        let [(c1, l1), (c2, l2)] = self.at;
        let l2f = l2 as f64;
        if tau <= c2 || c2 <= 0.0 {
            return l2f;
        }
        let k = if c1 > 0.0 && c2 > c1 && l1 > l2 {
            ((c2 / c1).ln() / (l1 as f64 / l2f).ln()).clamp(0.5, 8.0)
        } else {
            3.0
        };
        l2f * (c2 / tau).powf(1.0 / k)
    }
}

/// The cost bound at which the blocks' curves add up to `goal` faces (bisection on
/// log τ; the curves fall with τ).
fn cost_for(levels: &[Level], goal: f64) -> f64 {
    let c = levels.iter().map(|l| l.at[1].0).filter(|&c| c > 0.0);
    let lo0 = c.clone().fold(f64::INFINITY, f64::min);
    if !lo0.is_finite() {
        return 0.0;
    }
    let total = |t: f64| levels.iter().map(|l| l.faces_at(t)).sum::<f64>();
    let (mut lo, mut hi) = (lo0.ln(), (c.fold(0.0, f64::max) * 1e12).ln());
    if total(lo0) <= goal {
        return lo0;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if total(mid.exp()) > goal {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo.exp()
}

impl<'m> Simplifier<'m> {
    /// Runs the block stage towards `target` if this simplifier qualifies (see the
    /// module docs), leaving the state ready for the global pass. Returns whether it
    /// ran.
    pub(super) fn run_blocks(&mut self, target: usize) -> bool {
        let share = self.opts.partition.share;
        // What the global pass is left: (share - 1) × the budget, or that share of a
        // seventh of the faces to remove when less (a budget above an eighth of the
        // faces; a first LOD level at half the faces would otherwise leave half of its
        // collapses to the serial pass).
        let room = (target as f64).min(self.live.saturating_sub(target) as f64 / 7.0);
        let goal = |share: f64| target as f64 + (share - 1.0) * room;
        let Some(k) = self.block_round(target, goal(share), 0) else {
            return false;
        };
        self.blocks = k;
        // A second round cut along other axes: the first round's strips along its
        // cuts now lie inside blocks, so it can go nearly to the budget.
        if let Some(k2) = self.block_round(target, goal(1.0 + 0.1 * (share - 1.0)), 1) {
            log::debug!("second round: {k2} blocks, {} faces left", self.live);
        }
        true
    }

    /// One round of the block stage towards `goal` faces (at least `target`), the cuts
    /// choosing the `axis_rank`-th longest axis of each part (0: the longest). Returns
    /// the number of blocks, or `None` when the round does not apply.
    fn block_round(&mut self, target: usize, goal: f64, axis_rank: usize) -> Option<usize> {
        let part = self.opts.partition;
        // No more blocks than leave each at least MIN_GOAL faces of the goal: a block
        // brought lower works against its locked border.
        let most = 1usize << ((goal / MIN_GOAL).max(1.0).log2().floor() as u32).min(12);
        let k = part.blocks_for(self.live).min(most);
        // Nothing worth cutting for when the goal is most of what there is.
        if k < 2 || goal >= 0.9 * self.live as f64 {
            return None;
        }
        let t0 = std::time::Instant::now();
        let (blocks, block_of, rank) = self.split(k, axis_rank);
        let owner = self.owners(&block_of);
        // The blocks stop at the goal plus their faces with a border vertex (which they
        // cannot remove): a round expected to take less than a tenth of the faces off
        // is not worth its cut and sewing.
        let on_border = self
            .conn
            .faces
            .par_iter()
            .zip(&self.conn.alive)
            .with_min_len(CHUNK)
            .filter(|&(t, &a)| a && t.iter().any(|&v| owner[v as usize] == BORDER))
            .count();
        let gain = self.live as f64 - goal - on_border as f64;
        if gain < 0.1 * self.live as f64 {
            log::debug!(
                "blocks: round skipped ({on_border} faces on the borders, {gain:.0} faces to gain)"
            );
            return None;
        }
        // From here the round runs: a queue left by an earlier call goes (the state is
        // renumbered below), and with it the refusals the cut would copy.
        self.drop_queue();
        let (own, _) = block_lists(&owner, k);
        let local: Vec<AtomicU32> = (0..self.pos.len())
            .map(|_| AtomicU32::new(u32::MAX))
            .collect();
        log::debug!("blocks: split+owners at {:?}", t0.elapsed());
        let me = &*self;
        let (cut, parts): (Vec<Block>, Vec<Parts>) = blocks
            .into_par_iter()
            .zip(&own)
            .enumerate()
            .map(|(b, (faces, own))| me.cut_block(b as u32, faces, own, &owner, &local))
            .unzip();
        log::debug!("blocks: cut at {:?}", t0.elapsed());
        let mut opts = self.opts.clone();
        opts.partition = Partition::OFF;
        let mut sims: Vec<Simplifier<'_>> = cut
            .par_iter()
            .zip(parts)
            .map(|(b, parts)| {
                let mut s = Simplifier::from_parts(&b.mesh, parts, &opts);
                s.single_stage = true;
                s
            })
            .collect();
        log::debug!("blocks: simplifiers at {:?}", t0.elapsed());
        // Phase A: every block's collapsible faces (those without a locked vertex)
        // towards their proportional part of the goal in two steps, noting the cost
        // reached at each (the largest collapse cost so far).
        let fixed: Vec<usize> = sims.par_iter().map(|s| s.faces_with_locks()).collect();
        let free: f64 = sims
            .iter()
            .zip(&fixed)
            .map(|(s, &x)| (s.live - x) as f64)
            .sum();
        // Never below its proportional part of the budget itself, whatever the bound:
        // together the blocks then leave the global pass at least the budget.
        let floors: Vec<usize> = sims
            .iter()
            .zip(&fixed)
            .map(|(s, &x)| {
                x + ((s.live - x) as f64 / free.max(1.0) * target as f64).ceil() as usize
            })
            .collect();
        let levels: Vec<Level> = sims
            .par_iter_mut()
            .zip(&fixed)
            .map(|(s, &fixed)| {
                let own = (s.live - fixed) as f64;
                let share = own / free.max(1.0) * goal;
                let mut at = [(0.0, 0usize); 2];
                // 4 and 2 times the share, or half and a quarter of the way down to
                // it when that is nearer (a goal of most of the faces: a first LOD).
                for (i, (m, w)) in [(4.0f64, 0.5), (2.0, 0.25)].into_iter().enumerate() {
                    let faces = (m * share).min(share + w * (own - share).max(0.0));
                    let _ = s.run_to(fixed + faces.ceil() as usize, &mut |_| true);
                    at[i] = (s.max_cost, s.live.saturating_sub(fixed));
                }
                Level { at }
            })
            .collect();
        log::debug!("blocks: phase A at {:?}", t0.elapsed());
        // Phase B: one cost bound for all blocks, where the blocks' cost curves say the
        // goal is reached; each block collapses everything cheaper (the global greedy
        // order would too).
        let tau = cost_for(&levels, goal);
        let tau = self.opts.max_error.map_or(tau, |m| tau.min(m));
        if log::log_enabled!(log::Level::Debug) {
            let border = owner.iter().filter(|&&o| o == BORDER).count();
            let a: usize =
                levels.iter().map(|l| l.at[1].1).sum::<usize>() + fixed.iter().sum::<usize>();
            log::debug!("{k} blocks, {border} border vertices, goal {goal:.0} faces; phase A left {a}, cost bound {tau:e}");
        }
        sims.par_iter_mut().zip(&floors).for_each(|(s, &floor)| {
            s.opts.max_error = Some(tau);
            let _ = s.run_to(floor, &mut |_| true);
        });
        log::debug!("blocks: phase B at {:?}", t0.elapsed());
        let done: Vec<Done> = sims
            .into_iter()
            .map(|mut s| Done {
                collapses: s.collapses,
                max_cost: s.max_cost,
                normals: s.normals.take(),
                corners: std::mem::take(&mut s.conn.corners),
                uvs: s.uvs.take(),
                parts: s.into_parts(),
            })
            .collect();
        log::debug!("blocks: into parts at {:?}", t0.elapsed());
        let local: Vec<u32> = local.into_iter().map(AtomicU32::into_inner).collect();
        self.sew(&cut, &done, (&owner, &local), (&block_of, &rank));
        log::debug!(
            "blocks: sewn at {:?}, {} faces left",
            t0.elapsed(),
            self.live
        );
        Some(k)
    }

    /// Step 1: the live faces in `k` blocks, each ascending. The cuts are the
    /// medians of a regular sample of the face centroids (about [`SAMPLE_PER_BLOCK`]
    /// per block); every face then goes down the cut tree, in parallel.
    /// Also returns the block of every face slot (`u32::MAX`: dead) and its rank in
    /// that block's list.
    fn split(&self, k: usize, axis_rank: usize) -> (Vec<Vec<u32>>, Vec<u32>, Vec<u32>) {
        let centroid = |f: u32| -> [f64; 3] {
            let t = self.conn.faces[f as usize];
            std::array::from_fn(|d| {
                (self.pos[t[0] as usize][d]
                    + self.pos[t[1] as usize][d]
                    + self.pos[t[2] as usize][d])
                    / 3.0
            })
        };
        let nf = self.conn.faces.len();
        let step = (self.live / (k * SAMPLE_PER_BLOCK)).max(1);
        let alive: Vec<u32> = (0..nf as u32)
            .into_par_iter()
            .with_min_len(CHUNK)
            .filter(|&f| self.conn.alive[f as usize])
            .collect();
        let mut sample: Vec<(u32, [f64; 3])> = alive
            .par_iter()
            .step_by(step)
            .map(|&f| (f, centroid(f)))
            .collect();
        drop(alive);
        let mut cuts = vec![Cut::default(); k - 1];
        bisect(&mut sample, k, axis_rank, 0, &mut cuts);
        let block_of: Vec<u32> = (0..nf as u32)
            .into_par_iter()
            .with_min_len(CHUNK)
            .map(|f| {
                if !self.conn.alive[f as usize] {
                    return u32::MAX;
                }
                let c = centroid(f);
                let mut node = 0;
                while node < k - 1 {
                    let cut = &cuts[node];
                    let left = (c[cut.axis], f) < (cut.value, cut.id);
                    node = 2 * node + if left { 1 } else { 2 };
                }
                (node - (k - 1)) as u32
            })
            .collect();
        let (out, rank) = block_lists(&block_of, k);
        (out, block_of, rank)
    }

    /// Step 2: the block owning each vertex (from its listed faces and `block_of`,
    /// the block of every face), [`BORDER`] or [`NONE`]; on a mesh with seams, every
    /// render copy has the owner of its weld vertex.
    fn owners(&self, block_of: &[u32]) -> Vec<u32> {
        let seams = !self.mesh.weld.is_empty();
        (0..self.pos.len() as u32)
            .into_par_iter()
            .with_min_len(CHUNK)
            .map(|v| {
                // A render copy goes with its weld vertex (the owner of its faces).
                let v = if seams { self.weld[v as usize] } else { v };
                let mut o = NONE;
                for &f in self.conn.vertex_faces(v) {
                    let b = block_of[f as usize];
                    if b == u32::MAX {
                        continue;
                    }
                    if o == NONE {
                        o = b;
                    } else if o != b {
                        return BORDER;
                    }
                }
                o
            })
            .collect()
    }

    /// Step 3, the cut: block `b` with faces `faces` and own vertices `own` (both
    /// ascending) in local numbering, its border vertices locked. The local id of each
    /// own vertex goes into `local` (no other block writes there).
    fn cut_block(
        &self,
        b: u32,
        faces: Vec<u32>,
        own: &[u32],
        owner: &[u32],
        local: &[AtomicU32],
    ) -> (Block, Parts) {
        // Its border vertices: those of its faces it does not own, with their render
        // copies in the faces' corners when the mesh has seams.
        let seams = !self.mesh.weld.is_empty();
        let corners: &[[u32; 3]] = if seams { &self.conn.corners } else { &[] };
        let mut border: Vec<u32> = faces
            .iter()
            .flat_map(|&f| {
                let c = corners.get(f as usize).copied();
                self.conn.faces[f as usize]
                    .into_iter()
                    .chain(c.into_iter().flatten())
            })
            .filter(|&v| owner[v as usize] != b)
            .collect();
        border.sort_unstable();
        border.dedup();
        // All its vertices in ascending global ids (the input's vertex order, which
        // keeps neighbours close in memory), numbered in that order.
        let mut verts = Vec::with_capacity(own.len() + border.len());
        let mut border_local = Vec::with_capacity(border.len());
        let (mut i, mut j) = (0, 0);
        while i < own.len() || j < border.len() {
            if j == border.len() || (i < own.len() && own[i] < border[j]) {
                local[own[i] as usize].store(verts.len() as u32, Ordering::Relaxed);
                verts.push(own[i]);
                i += 1;
            } else {
                border_local.push(verts.len() as u32);
                verts.push(border[j]);
                j += 1;
            }
        }
        let lookup = |v: u32| -> u32 {
            if owner[v as usize] == b {
                local[v as usize].load(Ordering::Relaxed)
            } else {
                border_local[border.partition_point(|&x| x < v)]
            }
        };
        let lfaces: Vec<[u32; 3]> = faces
            .iter()
            .map(|&f| self.conn.faces[f as usize].map(lookup))
            .collect();
        let interior: Vec<bool> = verts.iter().map(|&v| owner[v as usize] == b).collect();
        // With seams: the block's own weld map, corners and single copies, local.
        let (weld, lcorners, single_wedge) = if seams {
            let weld: Vec<u32> = verts
                .iter()
                .map(|&v| lookup(self.weld[v as usize]))
                .collect();
            let lcorners = faces
                .iter()
                .map(|&f| corners[f as usize].map(lookup))
                .collect();
            let single_wedge = if self.single_wedge.is_empty() {
                Vec::new()
            } else {
                verts
                    .iter()
                    .map(|&v| renumber_single(self.single_wedge[v as usize], lookup))
                    .collect()
            };
            (weld, lcorners, single_wedge)
        } else {
            ((0..verts.len() as u32).collect(), Vec::new(), Vec::new())
        };
        let flags = verts
            .iter()
            .zip(&interior)
            .map(|(&v, &i)| self.flags[v as usize] | if i { 0 } else { LOCKED })
            .collect();
        let mesh_weld = if seams { weld.clone() } else { Vec::new() };
        let parts = Parts {
            weld,
            inert: lfaces.iter().map(repeats_vertex).collect(),
            alive: vec![true; faces.len()],
            pos: gather(&self.pos, &verts),
            moved: gather(&self.moved, &verts),
            quad: gather(&self.quad, &verts),
            flags,
            normal0: gather(&self.normal0, &faces),
            frozen_face: gather(&self.frozen_face, &faces),
            attr: self.attr.as_ref().map(|wq| wq.subset(&verts)),
            single_wedge,
            lists: None,
            faces: lfaces,
        };
        // The block's simplifier tracks corners (its mesh's faces) when its mesh has
        // a weld map.
        let mesh = Mesh {
            normals: self.normals.as_deref().map(|a| gather(a, &verts)),
            uvs: self.uvs.as_deref().map(|a| gather(a, &verts)),
            faces: lcorners,
            weld: mesh_weld,
            ..Mesh::default()
        };
        let block = Block {
            mesh,
            verts,
            interior,
        };
        (block, parts)
    }

    /// Live faces with a locked vertex (which the block cannot remove by itself).
    fn faces_with_locks(&self) -> usize {
        (0..self.conn.faces.len())
            .filter(|&f| {
                self.conn.alive[f]
                    && self.conn.faces[f]
                        .iter()
                        .any(|&v| self.flags[v as usize] & LOCKED != 0)
            })
            .count()
    }

    /// Step 4: the blocks' results sewn back, straight into a state renumbered to the
    /// live faces and their vertices (ascending, so input order is kept): the global
    /// pass then works on arrays the size of what is left, not of the input. Blocks own
    /// disjoint vertices and faces, so every value is gathered, in parallel, from its
    /// owner: `(owner, local)` give the block (or [`BORDER`], [`NONE`]: the state's
    /// value, unchanged) and local id of every vertex, `(block_of, rank)` those of every
    /// face slot (`u32::MAX`: in no block, gone already). The snapshot maps back through
    /// `vertex_input` and `face_input`.
    fn sew(
        &mut self,
        cut: &[Block],
        done: &[Done],
        (owner, local): (&[u32], &[u32]),
        (block_of, rank): (&[u32], &[u32]),
    ) {
        for d in done {
            self.collapses += d.collapses;
            self.max_cost = self.max_cost.max(d.max_cost);
        }
        for (b, d) in cut.iter().zip(done) {
            if let (Some(wq), Some(from)) = (&mut self.attr, &d.parts.attr) {
                wq.write_back(&b.verts, &b.interior, from);
            }
        }
        let nf = block_of.len();
        let slot = |f: u32| (block_of[f as usize] as usize, rank[f as usize] as usize);
        let face_input: Vec<u32> = (0..nf as u32)
            .into_par_iter()
            .with_min_len(CHUNK)
            .filter(|&f| {
                block_of[f as usize] != u32::MAX && {
                    let (b, l) = slot(f);
                    done[b].parts.alive[l]
                }
            })
            .collect();
        // A live face in global vertex ids, and its corners (with seams).
        let seams = !self.mesh.weld.is_empty();
        let global = |f: u32| -> [u32; 3] {
            let (b, l) = slot(f);
            done[b].parts.faces[l].map(|x| cut[b].verts[x as usize])
        };
        let global_corners = |f: u32| -> [u32; 3] {
            let (b, l) = slot(f);
            done[b].corners[l].map(|x| cut[b].verts[x as usize])
        };
        let used: Vec<AtomicBool> = (0..self.pos.len())
            .into_par_iter()
            .map(|_| AtomicBool::new(false))
            .collect();
        face_input.par_iter().with_min_len(CHUNK).for_each(|&f| {
            for v in global(f) {
                used[v as usize].store(true, Ordering::Relaxed);
            }
            if seams {
                for r in global_corners(f) {
                    used[r as usize].store(true, Ordering::Relaxed);
                }
            }
        });
        let vertex_input: Vec<u32> = (0..used.len() as u32)
            .into_par_iter()
            .with_min_len(CHUNK)
            .filter(|&v| used[v as usize].load(Ordering::Relaxed))
            .collect();
        let vertex_compact = inverse(&vertex_input, used.len());
        let face_compact = inverse(&face_input, nf);
        let faces: Vec<[u32; 3]> = face_input
            .par_iter()
            .with_min_len(CHUNK)
            .map(|&f| global(f).map(|v| vertex_compact[v as usize]))
            .collect();
        let corners: Vec<[u32; 3]> = if seams {
            face_input
                .par_iter()
                .with_min_len(CHUNK)
                .map(|&f| global_corners(f).map(|r| vertex_compact[r as usize]))
                .collect()
        } else {
            Vec::new()
        };
        let unlisted: Vec<bool> = faces.iter().map(repeats_vertex).collect();
        let n = vertex_input.len();
        self.conn = Connectivity::new(faces, corners, n, &unlisted);
        self.frozen_face = gather(&self.frozen_face, &face_input);
        self.normal0 = gather(&self.normal0, &face_input);
        // The value of every vertex left: its block's for a block's own vertex, the
        // state's (unchanged) for a border vertex.
        let from = Owners {
            ids: &vertex_input,
            owner,
            local,
            done,
        };
        self.pos = from.pick(&self.pos, |d| Some(&d.parts.pos));
        self.moved = from.pick(&self.moved, |d| Some(&d.parts.moved));
        self.quad = from.pick(&self.quad, |d| Some(&d.parts.quad));
        self.flags = from.pick(&self.flags, |d| Some(&d.parts.flags));
        if let Some(x) = &self.normals {
            self.normals = Some(from.pick(x, |d| d.normals.as_deref()));
        }
        if let Some(x) = &self.uvs {
            self.uvs = Some(from.pick(x, |d| d.uvs.as_deref()));
        }
        // Collapses change neither the weld map nor the single copies (a removed
        // vertex's copies map onto the survivor's): both are the state's, renumbered.
        self.weld = if seams {
            vertex_input
                .par_iter()
                .with_min_len(CHUNK)
                .map(|&v| vertex_compact[self.weld[v as usize] as usize])
                .collect()
        } else {
            (0..n as u32).collect()
        };
        if !self.single_wedge.is_empty() {
            self.single_wedge = vertex_input
                .par_iter()
                .with_min_len(CHUNK)
                .map(|&v| {
                    renumber_single(self.single_wedge[v as usize], |r| {
                        vertex_compact[r as usize]
                    })
                })
                .collect();
        }
        self.refused_at = vec![NIL; n];
        self.mark = vec![0; n];
        self.stamp = 0;
        if let Some(a) = &self.attr {
            self.attr = Some(a.subset(&vertex_input));
        }
        self.live = face_input.len();
        self.frozen_live = self.frozen_face.iter().filter(|&&z| z).count();
        // After an earlier renumbering, compose with it.
        if self.vertex_input.is_empty() {
            self.vertex_input = vertex_input;
            self.face_input = face_input;
            self.face_compact = face_compact;
        } else {
            self.vertex_input = gather(&self.vertex_input, &vertex_input);
            self.face_input = gather(&self.face_input, &face_input);
            self.face_compact
                .par_iter_mut()
                .with_min_len(CHUNK)
                .filter(|slot| **slot != u32::MAX)
                .for_each(|slot| *slot = face_compact[*slot as usize]);
        }
        debug_assert!(self
            .conn
            .faces
            .iter()
            .all(|t| t.iter().all(|&v| self.flags[v as usize] & REMOVED == 0)));
    }
}

/// Where the values of the vertices `ids` are after the blocks ran: see
/// [`Simplifier::sew`].
struct Owners<'a> {
    ids: &'a [u32],
    owner: &'a [u32],
    local: &'a [u32],
    done: &'a [Done],
}

impl Owners<'_> {
    /// `part(owning block)[local id]` for every vertex of `ids` that is a block's own
    /// (when `part` has the values), `state[v]` for the others.
    fn pick<T: Copy + Send + Sync>(
        &self,
        state: &[T],
        part: impl Fn(&Done) -> Option<&[T]> + Sync,
    ) -> Vec<T> {
        self.ids
            .par_iter()
            .with_min_len(CHUNK)
            .map(|&v| {
                let v = v as usize;
                let o = self.owner[v];
                if o < BORDER {
                    if let Some(values) = part(&self.done[o as usize]) {
                        return values[self.local[v] as usize];
                    }
                }
                state[v]
            })
            .collect()
    }
}

/// The position of every id below `n` in the ascending list `ids` (`u32::MAX`: not
/// in it), in parallel: each span of [`CHUNK`] ids finds where it starts in the list.
fn inverse(ids: &[u32], n: usize) -> Vec<u32> {
    let mut inv = vec![u32::MAX; n];
    inv.par_chunks_mut(CHUNK).enumerate().for_each(|(c, out)| {
        let lo = c * CHUNK;
        let start = ids.partition_point(|&i| (i as usize) < lo);
        for (l, &i) in ids[start..].iter().enumerate() {
            match out.get_mut(i as usize - lo) {
                Some(x) => *x = (start + l) as u32,
                None => break,
            }
        }
    });
    inv
}

/// The list of the items (face slots or vertices) of each of `k` blocks, ascending,
/// from the block of every item (`k` or more: in none), and the rank of every item in
/// its block's list, in parallel: spans of [`CHUNK`] items count theirs per block, the
/// counts give each span its offset in every list, and each span writes its own parts
/// of the lists.
fn block_lists(block_of: &[u32], k: usize) -> (Vec<Vec<u32>>, Vec<u32>) {
    let counts: Vec<Vec<u32>> = block_of
        .par_chunks(CHUNK)
        .map(|span| {
            let mut n = vec![0u32; k];
            for &b in span.iter().filter(|&&b| (b as usize) < k) {
                n[b as usize] += 1;
            }
            n
        })
        .collect();
    // Where each span starts in every block's list.
    let mut len = vec![0u32; k];
    let starts: Vec<Vec<u32>> = counts
        .iter()
        .map(|n| {
            let at = len.clone();
            len.iter_mut().zip(n).for_each(|(l, &c)| *l += c);
            at
        })
        .collect();
    let mut lists: Vec<Vec<u32>> = len.iter().map(|&l| vec![0; l as usize]).collect();
    // Each list cut into the spans' parts, gathered per span.
    let mut parts: Vec<Vec<&mut [u32]>> = counts.iter().map(|_| Vec::with_capacity(k)).collect();
    for (b, list) in lists.iter_mut().enumerate() {
        let mut rest = list.as_mut_slice();
        for (part, n) in parts.iter_mut().zip(&counts) {
            let (head, tail) = std::mem::take(&mut rest).split_at_mut(n[b] as usize);
            part.push(head);
            rest = tail;
        }
    }
    let mut rank = vec![u32::MAX; block_of.len()];
    rank.par_chunks_mut(CHUNK)
        .zip(block_of.par_chunks(CHUNK))
        .zip(parts.into_par_iter().zip(&starts))
        .enumerate()
        .for_each(|(i, ((rank, span), (mut part, start)))| {
            let mut next = vec![0usize; k];
            for (j, (r, &b)) in rank.iter_mut().zip(span).enumerate() {
                if (b as usize) < k {
                    let b = b as usize;
                    *r = start[b] + next[b] as u32;
                    part[b][next[b]] = (i * CHUNK + j) as u32;
                    next[b] += 1;
                }
            }
        });
    (lists, rank)
}

/// A vertex's single render copy (see `Simplifier::single_wedge`) renumbered by `map`;
/// the markers ([`NO_COPY`], [`super::SEVERAL_COPIES`], above every id) stay as they are.
fn renumber_single(r: u32, map: impl Fn(u32) -> u32) -> u32 {
    if r >= NO_COPY {
        r
    } else {
        map(r)
    }
}

/// `values[i]` for every `i` of `ids`, in that order.
fn gather<T: Copy + Send + Sync>(values: &[T], ids: &[u32]) -> Vec<T> {
    ids.par_iter()
        .with_min_len(CHUNK)
        .map(|&i| values[i as usize])
        .collect()
}

/// Fewest faces of the goal per block (see [`Simplifier::run_blocks`]).
const MIN_GOAL: f64 = 256.0;

/// Sampled centroids per block for the cuts.
const SAMPLE_PER_BLOCK: usize = 512;

/// A cut of the block tree: items ordering before `(value, id)` along `axis` go left.
#[derive(Debug, Clone, Copy, Default)]
struct Cut {
    axis: usize,
    value: f64,
    id: u32,
}

/// Recursive median bisection of `items` (face id and centroid) along the
/// `axis_rank`-th longest axis of each part's centroid box (0: the longest), into `k`
/// (a power of two) parts; the cut of tree node `node` (root 0, children `2i + 1` and
/// `2i + 2`) goes into `cuts`. Ties order by face id, so the cut is a function of the
/// input alone.
fn bisect(
    items: &mut [(u32, [f64; 3])],
    k: usize,
    axis_rank: usize,
    node: usize,
    cuts: &mut [Cut],
) {
    if k < 2 {
        return;
    }
    if items.is_empty() {
        // No sample left here: every later cut sends everything left.
        cuts[node] = Cut {
            axis: 0,
            value: f64::INFINITY,
            id: u32::MAX,
        };
    } else {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for (_, c) in items.iter() {
            for d in 0..3 {
                lo[d] = lo[d].min(c[d]);
                hi[d] = hi[d].max(c[d]);
            }
        }
        let mut axes = [0usize, 1, 2];
        axes.sort_by(|&a, &b| (hi[b] - lo[b]).total_cmp(&(hi[a] - lo[a])).then(a.cmp(&b)));
        let axis = axes[axis_rank.min(2)];
        let mid = items.len() / 2;
        items.select_nth_unstable_by(mid, |x, y| {
            x.1[axis].total_cmp(&y.1[axis]).then(x.0.cmp(&y.0))
        });
        cuts[node] = Cut {
            axis,
            value: items[mid].1[axis],
            id: items[mid].0,
        };
    }
    let mid = items.len() / 2;
    let (a, b) = items.split_at_mut(mid);
    bisect(a, k / 2, axis_rank, 2 * node + 1, cuts);
    bisect(b, k / 2, axis_rank, 2 * node + 2, cuts);
}
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_counts_are_powers_of_two_from_the_face_count() {
        let p = Partition {
            block_faces: 1000,
            share: 1.5,
        };
        assert_eq!(p.blocks_for(1999), 1);
        assert_eq!(p.blocks_for(2000), 2);
        assert_eq!(p.blocks_for(3000), 4); // log2(3) = 1.58 rounds to 2
        assert_eq!(p.blocks_for(5000), 4);
        assert_eq!(p.blocks_for(6000), 8);
        assert_eq!(Partition::OFF.blocks_for(1 << 30), 1);
    }

    #[test]
    fn bisection_cuts_at_medians_along_the_longest_axis() {
        // 16 points on a line along y (the longest axis), shuffled, cut into 4: each
        // part holds 4 consecutive points.
        let mut items: Vec<(u32, [f64; 3])> = (0..16u32)
            .map(|i| {
                let j = (i * 7) % 16;
                (j, [0.01 * f64::from(j % 3), f64::from(j), 0.0])
            })
            .collect();
        let all = items.clone();
        let mut cuts = vec![Cut::default(); 3];
        bisect(&mut items, 4, 0, 0, &mut cuts);
        assert!(cuts.iter().all(|c| c.axis == 1));
        for (id, c) in all {
            let mut node = 0;
            while node < 3 {
                let cut = &cuts[node];
                node = 2 * node
                    + if (c[cut.axis], id) < (cut.value, cut.id) {
                        1
                    } else {
                        2
                    };
            }
            assert_eq!(node - 3, id as usize / 4, "point {id}");
        }
    }

    #[test]
    fn block_lists_and_inverses_equal_the_serial_ones() {
        // Three spans and a bit, some items in no block (u32::MAX and k or more).
        let n = 3 * CHUNK + 123;
        let k = 5;
        let block_of: Vec<u32> = (0..n as u64)
            .map(|i| {
                let h = i.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 59;
                match h {
                    30 => u32::MAX,
                    31 => BORDER,
                    h => (h % k as u64) as u32,
                }
            })
            .collect();
        let mut want = vec![Vec::new(); k];
        let mut want_rank = vec![u32::MAX; n];
        for (i, &b) in block_of.iter().enumerate() {
            if (b as usize) < k {
                want_rank[i] = want[b as usize].len() as u32;
                want[b as usize].push(i as u32);
            }
        }
        let (lists, rank) = block_lists(&block_of, k);
        assert_eq!(lists, want);
        assert_eq!(rank, want_rank);
        assert!(lists.iter().all(|l| !l.is_empty()));
        for list in &lists {
            let inv = inverse(list, n + 7);
            assert_eq!(inv.len(), n + 7);
            for (l, &i) in list.iter().enumerate() {
                assert_eq!(inv[i as usize] as usize, l);
            }
            assert_eq!(inv.iter().filter(|&&x| x != u32::MAX).count(), list.len());
        }
        assert_eq!(inverse(&[], 3), vec![u32::MAX; 3]);
    }

    #[test]
    fn the_cost_bound_meets_the_goal_on_power_law_curves() {
        // Two blocks whose faces fall as τ^(-1/3) (costs ×8 per halving of the faces).
        let levels = [
            Level {
                at: [(1.0, 400), (8.0, 200)],
            },
            Level {
                at: [(2.0, 400), (16.0, 200)],
            },
        ];
        // 200 faces in all: each block at 100 is τ = 64 and 128; together the sum
        // 200·(8/τ)^(1/3) + 200·(16/τ)^(1/3) = 200 at τ ≈ 8·(1 + 2^(1/3))³.
        let tau = cost_for(&levels, 200.0);
        let want = 8.0 * (1.0 + 2f64.powf(1.0 / 3.0)).powi(3);
        assert!((tau / want - 1.0).abs() < 1e-6, "{tau} vs {want}");
        // A goal the blocks are already below: the smallest cost reached.
        assert_eq!(cost_for(&levels, 1000.0), 8.0);
    }
}
