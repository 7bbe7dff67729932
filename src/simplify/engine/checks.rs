//! The checks a collapse must pass before it is applied (QSlim's `check_local_*`
//! and the link condition of Dey et al. 1999, "Topology preserving edge contraction"):
//! 1. topology: the edge still exists, the link condition holds, no boundary is pinched
//!    and the valence stays at least 3 (2 on a boundary);
//! 2. seams: every render copy of the removed vertex maps onto a distinct copy of the
//!    survivor;
//! 3. geometry: no moved face flips, turns into a sliver, or turns against the input
//!    face it descends from.

use super::{Simplifier, ANCESTOR_MIN_COS, BOUNDARY};
use crate::geom::dot;
use crate::simplify::constraints::moved_normal;

impl<'m> Simplifier<'m> {
    /// A fresh pair of marks `s`, `s + 1` for [`Self::mark`] (no vertex carries either).
    pub(super) fn next_stamp(&mut self) -> u16 {
        self.stamp = self.stamp.wrapping_add(2);
        if self.stamp < 2 {
            self.mark.iter_mut().for_each(|m| *m = 0);
            self.stamp = 2;
        }
        self.stamp
    }

    /// Link condition, boundary pinching and minimum valence; `None` when the edge no
    /// longer exists.
    pub(super) fn topology_ok(&mut self, u: u32, w: u32) -> Option<bool> {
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
    pub(super) fn seams_ok(&self, u: u32, w: u32) -> bool {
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
    pub(super) fn corner_ids(&self, f: usize) -> [u32; 3] {
        if self.mesh.weld.is_empty() {
            self.conn.faces[f]
        } else {
            self.conn.corners[f]
        }
    }

    #[inline]
    pub(super) fn corners_of(&self, f: usize, w: u32, u: u32) -> (u32, u32) {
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
    pub(super) fn geometry_ok(&self, u: u32, w: u32, p: [f64; 3], half: bool) -> bool {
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
}
