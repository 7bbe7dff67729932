//! Dynamic vertex → face incidence for edge collapse.
//!
//! Every vertex owns a contiguous slice `refs[start..start + count]` of face indices.
//! A collapse rewrites the survivor's slice by appending its new face list at the end
//! of `refs` (the old slice becomes garbage); the vertices opposite the collapsed edge
//! drop their dead faces in place. When garbage exceeds the live part, `refs` is
//! compacted. No per-collapse allocation: all scratch buffers are reused.

use crate::mesh::topology::vertex_faces;

/// Faces and incidence lists of the mesh being simplified. Vertex ids are weld ids.
#[derive(Debug, Clone)]
pub struct Connectivity {
    /// Faces as weld-id triples (current).
    pub faces: Vec<[u32; 3]>,
    /// Faces as render-vertex triples (current).
    pub corners: Vec<[u32; 3]>,
    /// Whether a face is still present.
    pub alive: Vec<bool>,
    /// Per vertex, `[start, count]` of its slice of `refs` (one load for both).
    span: Vec<[u32; 2]>,
    refs: Vec<u32>,
    live_refs: usize,
}

impl Connectivity {
    /// Builds incidence lists for `faces` over `n` vertex slots; faces whose flag in
    /// `skip` is set are present but listed at no vertex (inert).
    pub fn new(faces: Vec<[u32; 3]>, corners: Vec<[u32; 3]>, n: usize, skip: &[bool]) -> Self {
        let (offsets, refs) = vertex_faces(&faces, n, skip);
        Self::from_lists(faces, corners, &offsets, refs)
    }

    /// The same from incidence lists already built for `faces` (the faces of `v` are
    /// `refs[offsets[v]..offsets[v + 1]]`, as the topology's vertex → face table has them).
    pub fn from_lists(
        faces: Vec<[u32; 3]>,
        corners: Vec<[u32; 3]>,
        offsets: &[u32],
        refs: Vec<u32>,
    ) -> Self {
        let span: Vec<[u32; 2]> = offsets.windows(2).map(|w| [w[0], w[1] - w[0]]).collect();
        let acc = offsets[offsets.len() - 1];
        let alive = vec![true; faces.len()];
        Connectivity {
            faces,
            corners,
            alive,
            span,
            live_refs: acc as usize,
            refs,
        }
    }

    /// Faces listed at `v` (may include dead faces; check [`Connectivity::alive`]).
    #[inline]
    pub fn vertex_faces(&self, v: u32) -> &[u32] {
        let [s, n] = self.span[v as usize];
        &self.refs[s as usize..(s + n) as usize]
    }

    /// Replaces the list of `v` with `list`.
    pub fn set_vertex_faces(&mut self, v: u32, list: &[u32]) {
        let v = v as usize;
        let [start, count] = self.span[v];
        self.live_refs = self.live_refs + list.len() - count as usize;
        if list.len() <= count as usize {
            let s = start as usize;
            self.refs[s..s + list.len()].copy_from_slice(list);
        } else {
            self.span[v][0] = self.refs.len() as u32;
            self.refs.extend_from_slice(list);
        }
        self.span[v][1] = list.len() as u32;
        if self.refs.len() > 2 * self.live_refs + 1024 {
            self.compact();
        }
    }

    /// Clears the list of `v`.
    pub fn clear_vertex(&mut self, v: u32) {
        self.live_refs -= self.span[v as usize][1] as usize;
        self.span[v as usize][1] = 0;
    }

    /// Drops dead faces from the list of `v`, in place.
    pub fn retain_alive(&mut self, v: u32) {
        let [s, n] = self.span[v as usize].map(|x| x as usize);
        let mut k = 0;
        for i in 0..n {
            let f = self.refs[s + i];
            if self.alive[f as usize] {
                self.refs[s + k] = f;
                k += 1;
            }
        }
        self.span[v as usize][1] = k as u32;
        self.live_refs -= n - k;
    }

    fn compact(&mut self) {
        let mut refs = Vec::with_capacity(self.live_refs + self.live_refs / 2);
        for sp in &mut self.span {
            let [s, n] = sp.map(|x| x as usize);
            sp[0] = refs.len() as u32;
            refs.extend_from_slice(&self.refs[s..s + n]);
        }
        self.refs = refs;
    }
}
