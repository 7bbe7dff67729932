//! Applying a collapse (QSlim 2.1 `apply_contraction`): the faces on the edge die,
//! the removed vertex's faces move to the survivor, its quadric is added, the edges
//! the survivor gained are planned, and the attributes of the survivor's render
//! copies are refitted (attribute quadrics) or interpolated along the edge.

use super::{Simplifier, BOUNDARY, FROZEN, NO_COPY, REFUSED, REMOVED};
use crate::geom::{dot, sub};

impl<'m> Simplifier<'m> {
    /// Performs the collapse of w into u at position p.
    pub(super) fn apply(&mut self, u: u32, w: u32, p: [f64; 3]) {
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
            self.dead += 1;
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
    pub(super) fn interpolate_attributes(
        &mut self,
        u: u32,
        w: u32,
        p: [f64; 3],
        pairs: &[(u32, u32)],
    ) {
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
    pub(super) fn update_wedges(&mut self, u: u32, p: [f64; 3], pairs: &[(u32, u32)]) {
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
            Some(&r) if r < NO_COPY => Some(r),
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
}
