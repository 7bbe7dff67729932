//! Reading the working state out: the simplified mesh with its vertex and face
//! origins (surviving input vertices in input order), and the consistency check the
//! tests run after every step.

use super::{repeats_vertex, Simplifier, REMOVED};
use crate::mesh::Mesh;
use crate::simplify::Simplified;

impl<'m> Simplifier<'m> {
    /// The input vertex of (render) vertex `r` of the working state.
    #[inline]
    fn input_vertex(&self, r: u32) -> u32 {
        if self.vertex_input.is_empty() {
            r
        } else {
            self.vertex_input[r as usize]
        }
    }

    /// The input face of face slot `f` of the working state.
    #[inline]
    fn input_face(&self, f: usize) -> u32 {
        if self.face_input.is_empty() {
            f as u32
        } else {
            self.face_input[f]
        }
    }

    /// The current mesh and its bookkeeping.
    pub fn snapshot(&self) -> Simplified {
        let m = self.mesh;
        // Working ids (the input's, or after the block stage the renumbered ones).
        let nv = self.weld.len();
        let nf = self.conn.faces.len();
        let mut new_id = vec![u32::MAX; nv];
        for f in 0..nf {
            if self.conn.alive[f] {
                for r in self.corner_ids(f) {
                    new_id[r as usize] = 0;
                }
            }
        }
        // Surviving vertices as working ids, in order (the input's order).
        let mut kept = Vec::new();
        for (r, id) in new_id.iter_mut().enumerate() {
            if *id == 0 {
                *id = kept.len() as u32;
                kept.push(r as u32);
            }
        }
        let vertex_origin: Vec<u32> = kept.iter().map(|&r| self.input_vertex(r)).collect();
        let positions: Vec<[f32; 3]> = kept
            .iter()
            .map(|&r| {
                let root = self.weld[r as usize] as usize;
                if self.moved[root] {
                    self.pos[root].map(|c| c as f32)
                } else {
                    m.positions[self.input_vertex(r) as usize]
                }
            })
            .collect();
        let normals = self
            .normals
            .as_ref()
            .map(|n| kept.iter().map(|&r| n[r as usize]).collect());
        let uvs = self
            .uvs
            .as_ref()
            .map(|n| kept.iter().map(|&r| n[r as usize]).collect());
        let mut faces = Vec::with_capacity(self.live);
        let mut face_origin = Vec::with_capacity(self.live);
        let mut frozen = Vec::with_capacity(self.live);
        for f in 0..nf {
            if self.conn.alive[f] {
                faces.push(self.corner_ids(f).map(|r| new_id[r as usize]));
                face_origin.push(self.input_face(f));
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
            kept.iter()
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
            faces_in: m.faces.len(),
            target: self.target,
            target_reached,
            reason,
            error: self.max_cost,
            collapses: self.collapses,
            blocks: self.blocks,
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
            let inert = repeats_vertex(&t);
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
                let input = self.corner_ids(f).map(|r| self.input_vertex(r));
                if input != self.mesh.faces[self.input_face(f) as usize] {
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
