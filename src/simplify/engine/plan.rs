//! Planning collapses and keeping the queue: the cost and placement of an edge's
//! collapse under the freezing rules (with attribute costs per wedge group, Hoppe
//! 1999), the queue pushes, and the refusal lists that give a refused edge another
//! chance once its neighbourhood changes.

use super::{
    Groups, Plan, Refusal, Simplifier, BOUNDARY, FROZEN, LOCKED, MAX_GROUPS, NIL, NO_COPY, REFUSED,
    REMOVED,
};
use crate::geom::{dot, sub};
use crate::simplify::attributes::{Record, WedgeQuadrics, MAX_DIMS};
use crate::simplify::heap::Entry;
use crate::simplify::placement::place;
use crate::simplify::quadric::Quadric;
use crate::simplify::FreezeMode;

impl<'m> Simplifier<'m> {
    /// The collapse of edge (a, b) the rules allow, if any.
    pub(super) fn plan(&self, a: u32, b: u32) -> Option<Plan> {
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
            self.add_wedge_groups(wq, a, b, &mut q);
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

    /// Adds to `q` the attribute quadrics of the wedge groups a collapse of (a, b)
    /// merges, with the attributes eliminated (kept out of line: meshes without
    /// attribute costs plan on a smaller stack frame).
    #[inline(never)]
    fn add_wedge_groups(&self, wq: &WedgeQuadrics, a: u32, b: u32, q: &mut Quadric) {
        let gr = self.wedge_groups(a, b);
        for &(ra, rb) in &gr.g[..gr.n] {
            wq.add_eliminated(&Self::group_record(wq, ra, rb), q);
        }
    }

    /// The wedge groups merged by collapsing edge (a, b) (see [`Groups`]).
    pub(super) fn wedge_groups(&self, a: u32, b: u32) -> Groups {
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
        if sa < NO_COPY && sb < NO_COPY {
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
    pub(super) fn group_record(wq: &WedgeQuadrics, ra: u32, rb: u32) -> Record<'_> {
        match (ra, rb) {
            (u32::MAX, r) | (r, u32::MAX) => wq.record(r),
            _ => wq.merged(ra, rb),
        }
    }

    /// Attribute cost of a half-edge collapse of w onto u at u's position `p`: u's
    /// attributes stay as they are, so each merged wedge is evaluated at them.
    #[inline(never)]
    pub(super) fn fixed_attribute_cost(
        &self,
        wq: &WedgeQuadrics,
        u: u32,
        w: u32,
        p: [f64; 3],
    ) -> f64 {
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
    /// A vertex that is neither locked nor on an open border has a closed,
    /// consistently oriented fan (non-manifold and inconsistent parts are locked, and
    /// collapses keep the link condition), so each neighbour follows `v` in exactly one
    /// of its live faces: one read per face, and no duplicates to sort out.
    pub(super) fn neighbours_into(&self, v: u32, above: Option<u32>, out: &mut Vec<u32>) {
        if self.flags[v as usize] & (LOCKED | BOUNDARY) != 0 {
            return self.gathered_neighbours_into(v, above, out);
        }
        out.clear();
        let lo = above.unwrap_or(0);
        for &f in self.conn.vertex_faces(v) {
            if self.conn.alive[f as usize] {
                let t = self.conn.faces[f as usize];
                let next = if t[0] == v {
                    t[1]
                } else if t[1] == v {
                    t[2]
                } else {
                    t[0]
                };
                if above.is_none() || next > lo {
                    out.push(next);
                }
            }
        }
        out.sort_unstable();
        debug_assert!({
            let mut all = Vec::new();
            self.gathered_neighbours_into(v, above, &mut all);
            all == *out
        });
    }

    /// [`Simplifier::neighbours_into`] for any fan: every corner of every live face,
    /// sorted and deduplicated.
    fn gathered_neighbours_into(&self, v: u32, above: Option<u32>, out: &mut Vec<u32>) {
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
    pub(super) fn collect_neighbours(&mut self, v: u32) {
        let mut nbrs = std::mem::take(&mut self.nbrs);
        self.neighbours_into(v, None, &mut nbrs);
        self.nbrs = nbrs;
    }

    /// Plans edge (a, b), `a < b`, now and queues it if a collapse is allowed.
    #[inline]
    pub(super) fn queue_edge(&mut self, a: u32, b: u32) {
        if let Some(p) = self.plan(a, b) {
            self.queue.push(Entry { cost: p.cost, a, b });
        }
    }

    /// Whether `a` and `b` share a live face.
    pub(super) fn adjacent(&self, a: u32, b: u32) -> bool {
        self.conn
            .vertex_faces(a)
            .iter()
            .any(|&f| self.conn.alive[f as usize] && self.conn.faces[f as usize].contains(&b))
    }

    /// Remembers that the collapse of (a, b) was refused.
    pub(super) fn refuse(&mut self, a: u32, b: u32) {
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
    pub(super) fn release_refused(&mut self, v: u32, requeue: bool) {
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
}
