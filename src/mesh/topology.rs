//! Adjacency of a triangle mesh, built once in O(V + F).
//!
//! Everything here works on weld ids (see [`crate::mesh`]), so attribute seams do not
//! show up as boundaries. Outline:
//!
//! 1. vertex → faces as a compressed sparse row table (counting sort by vertex);
//! 2. undirected edges: every vertex gathers, from its faces, the half-edges whose
//!    smaller endpoint it is (in parallel over ranges of vertices); within that
//!    handful, equal larger endpoints are merged; edge → faces in CSR form;
//! 3. classification, while the edges are merged: boundary edges (one face),
//!    non-manifold edges (three or more), inconsistently oriented edges (two faces
//!    traversing it the same way); then non-manifold vertices (incident faces forming
//!    more than one fan around it). For the irregular-only tables, a vertex whose
//!    faces form one closed, consistently oriented fan (one walk of its link) is
//!    skipped: all its edges are regular;
//! 4. boundary loops by walking boundary half-edges, face-connected components by
//!    union–find over vertices, and the Euler characteristic V − E + F of the
//!    referenced vertices.

use super::Mesh;
use crate::{Error, Result};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU32, Ordering};

/// Vertices per parallel task in the per-vertex passes (results are collected in
/// vertex order, so they do not depend on the thread count).
const VERTEX_CHUNK: usize = 4096;

/// The edges of one range of vertices (as smaller endpoints): the first edge of each
/// vertex, the edges, their kinds ([`edge_kind`]), and their faces with each edge's
/// end in `ef_faces`, all local.
#[derive(Default)]
struct EdgeChunk {
    first: Vec<u32>,
    /// The chunk's vertices whose faces do not form one fan, ascending.
    split_fans: Vec<u32>,
    edges: Vec<[u32; 2]>,
    kinds: Vec<u8>,
    ef_faces: Vec<u32>,
    ef_ends: Vec<u32>,
}

/// Which tables [`Topology::from_welded`] builds.
#[derive(Clone, Copy, PartialEq)]
enum Tables {
    /// Everything.
    Full,
    /// Without boundary loops and components.
    Adjacency,
    /// As `Adjacency`, but `edges` lists only the irregular edges (boundary,
    /// inconsistent, non-manifold) and `face_edges` is empty.
    Irregular,
}

/// Adjacency tables of a mesh. Vertex indices are weld ids in `0..vertex_count`.
#[derive(Debug, Clone)]
pub struct Topology {
    /// Welded faces (every index is a weld id).
    pub faces: Vec<[u32; 3]>,
    vf_offsets: Vec<u32>,
    vf_faces: Vec<u32>,
    /// Unique undirected edges, `[a, b]` with `a < b`, sorted.
    pub edges: Vec<[u32; 2]>,
    ef_offsets: Vec<u32>,
    ef_faces: Vec<u32>,
    /// For each face, the edge index of its sides `(v0,v1)`, `(v1,v2)`, `(v2,v0)`.
    pub face_edges: Vec<[u32; 3]>,
    /// Indices of edges with exactly one incident face.
    pub boundary_edges: Vec<u32>,
    /// Indices of edges with three or more incident faces.
    pub non_manifold_edges: Vec<u32>,
    /// Indices of two-face edges whose faces traverse them in the same direction.
    pub inconsistent_edges: Vec<u32>,
    /// Weld ids of vertices whose incident faces do not form a single fan.
    pub non_manifold_vertices: Vec<u32>,
    /// Boundary loops as vertex sequences (weld ids), in walking order.
    pub boundary_loops: Vec<Vec<u32>>,
    /// Component index of every face.
    pub face_component: Vec<u32>,
    /// Number of face-connected components (faces sharing a vertex are connected).
    pub component_count: usize,
    /// Number of distinct weld ids referenced by faces.
    pub referenced_vertices: usize,
}

impl Topology {
    /// Builds the tables. Fails only on a face index outside the vertex range.
    pub fn build(mesh: &Mesh) -> Result<Topology> {
        Self::build_with(mesh, Tables::Full)
    }

    /// [`Topology::build`] without step 4's boundary loops and components
    /// (`boundary_loops` and `face_component` stay empty, `component_count` 0, so
    /// [`Topology::genus`] is `None`): what simplification needs, for less work.
    pub fn build_adjacency(mesh: &Mesh) -> Result<Topology> {
        Self::build_with(mesh, Tables::Adjacency)
    }

    /// [`Topology::build_adjacency`] keeping only the irregular edges: `edges` (with
    /// their faces) lists just the boundary, inconsistent and non-manifold edges, which
    /// `boundary_edges`, `inconsistent_edges` and `non_manifold_edges` index, and
    /// `face_edges` is empty. What simplifying a mesh without seams needs: every
    /// regular edge is found again from the vertex → face lists. Crate-internal:
    /// [`Topology::euler_characteristic`] would count only the irregular edges.
    pub(crate) fn build_irregular(mesh: &Mesh) -> Result<Topology> {
        Self::build_with(mesh, Tables::Irregular)
    }

    fn build_with(mesh: &Mesh, tables: Tables) -> Result<Topology> {
        let n = mesh.positions.len();
        if !mesh.weld.is_empty() && mesh.weld.len() != n {
            return Err(Error::input(format!(
                "weld table has {} entries for {} vertices",
                mesh.weld.len(),
                n
            )));
        }
        if let Some((fi, v)) = super::validate::index_out_of_range(&mesh.faces, n) {
            return Err(Error::input(format!(
                "face {fi} refers to vertex {v}, but the mesh has {n} vertices"
            )));
        }
        if let Some(&w) = mesh.weld.iter().find(|&&w| w as usize >= n) {
            return Err(Error::input(format!("weld id {w} out of range")));
        }
        let faces = mesh.welded_faces();
        Ok(Self::from_welded(n, faces, tables))
    }

    fn from_welded(n: usize, faces: Vec<[u32; 3]>, tables: Tables) -> Topology {
        // 1. vertex -> faces.
        let (vf_offsets, vf_faces) = vertex_faces(&faces, n, &[]);
        let referenced_vertices = (0..n)
            .filter(|&v| vf_offsets[v + 1] > vf_offsets[v])
            .count();

        // 2. edges, per range of vertices in parallel: a vertex's half-edges whose
        // smaller endpoint it is, gathered from its faces and sorted by (larger
        // endpoint, face, side), give its edges in order; the ranges are concatenated
        // in vertex order, so the numbering is the same on any thread count.
        let vf = |v: usize| &vf_faces[vf_offsets[v] as usize..vf_offsets[v + 1] as usize];
        let chunks: Vec<EdgeChunk> = (0..n.div_ceil(VERTEX_CHUNK))
            .into_par_iter()
            .map(|c| {
                let mut out = EdgeChunk::default();
                let mut half: Vec<(u32, u32, u8)> = Vec::new();
                let mut scratch = (Vec::new(), Vec::new());
                for lo in c * VERTEX_CHUNK..n.min((c + 1) * VERTEX_CHUNK) {
                    // The fan test reads the faces the half-edges below read too: one
                    // pass over them while they are in cache.
                    let fs = vf(lo);
                    // A closed, consistently oriented fan has one fan and only regular
                    // edges: nothing to list when the regular ones are not kept.
                    if tables == Tables::Irregular && closed_fan(&faces, fs, lo as u32) {
                        out.first.push(out.edges.len() as u32);
                        continue;
                    }
                    if !fs.is_empty() && !one_fan(&faces, fs, lo as u32, &mut scratch) {
                        out.split_fans.push(lo as u32);
                    }
                    half.clear();
                    let mut prev = u32::MAX;
                    for &fi in fs {
                        // A face with a repeated vertex is listed once per corner.
                        if fi == prev {
                            continue;
                        }
                        prev = fi;
                        let f = &faces[fi as usize];
                        for k in 0..3 {
                            let (a, b) = (f[k], f[(k + 1) % 3]);
                            if a != b && a.min(b) as usize == lo {
                                half.push((a.max(b), fi, k as u8));
                            }
                        }
                    }
                    half.sort_unstable();
                    out.first.push(out.edges.len() as u32);
                    let mut i = 0;
                    while i < half.len() {
                        let hi = half[i].0;
                        let start = out.ef_faces.len();
                        while i < half.len() && half[i].0 == hi {
                            let fi = half[i].1;
                            // A face with a repeated vertex ([a, b, a]) lists one edge
                            // twice: record the face once. Entries are sorted by face.
                            if out.ef_faces[start..].last() != Some(&fi) {
                                out.ef_faces.push(fi);
                            }
                            i += 1;
                        }
                        let edge = [lo as u32, hi];
                        let kind = edge_kind(&faces, edge, &out.ef_faces[start..]);
                        if tables == Tables::Irregular && kind == REGULAR {
                            out.ef_faces.truncate(start);
                            continue;
                        }
                        out.edges.push(edge);
                        out.kinds.push(kind);
                        out.ef_ends.push(out.ef_faces.len() as u32);
                    }
                }
                out
            })
            .collect();
        let total_edges: usize = chunks.iter().map(|c| c.edges.len()).sum();
        let total_refs: usize = chunks.iter().map(|c| c.ef_faces.len()).sum();
        let mut edges = Vec::with_capacity(total_edges);
        let mut kinds = Vec::with_capacity(total_edges);
        let mut ef_offsets = Vec::with_capacity(total_edges + 1);
        ef_offsets.push(0u32);
        let mut ef_faces = Vec::with_capacity(total_refs);
        // First edge of every vertex (as the smaller endpoint).
        let mut edge_start = Vec::with_capacity(n + 1);
        let mut split_fans = Vec::new();
        for c in chunks {
            split_fans.extend_from_slice(&c.split_fans);
            let (e0, r0) = (edges.len() as u32, ef_faces.len() as u32);
            edge_start.extend(c.first.iter().map(|&x| x + e0));
            ef_offsets.extend(c.ef_ends.iter().map(|&x| x + r0));
            edges.extend_from_slice(&c.edges);
            kinds.extend_from_slice(&c.kinds);
            ef_faces.extend_from_slice(&c.ef_faces);
        }
        edge_start.push(edges.len() as u32);
        let list = |k: u8| -> Vec<u32> {
            (0..kinds.len() as u32)
                .into_par_iter()
                .with_min_len(VERTEX_CHUNK)
                .filter(|&e| kinds[e as usize] == k)
                .collect()
        };
        let (boundary_edges, inconsistent_edges, non_manifold_edges) =
            (list(BOUNDARY), list(INCONSISTENT), list(NON_MANIFOLD));
        drop(kinds);
        // Each face's sides, looked up among the edges of their smaller endpoint.
        let face_edges: Vec<[u32; 3]> = if tables == Tables::Irregular {
            Vec::new()
        } else {
            faces
                .par_iter()
                .with_min_len(VERTEX_CHUNK)
                .map(|f| {
                    std::array::from_fn(|k| {
                        let (a, b) = (f[k], f[(k + 1) % 3]);
                        if a == b {
                            return u32::MAX;
                        }
                        let (lo, hi) = (a.min(b) as usize, a.max(b));
                        let (s, e) = (edge_start[lo] as usize, edge_start[lo + 1] as usize);
                        let at = edges[s..e].partition_point(|x: &[u32; 2]| x[1] < hi);
                        (s + at) as u32
                    })
                })
                .collect()
        };

        let mut t = Topology {
            faces,
            vf_offsets,
            vf_faces,
            edges,
            ef_offsets,
            ef_faces,
            face_edges,
            boundary_edges,
            non_manifold_edges,
            inconsistent_edges,
            non_manifold_vertices: Vec::new(),
            boundary_loops: Vec::new(),
            face_component: Vec::new(),
            component_count: 0,
            referenced_vertices,
        };
        t.find_non_manifold_vertices(split_fans);
        if tables == Tables::Full {
            t.walk_boundary_loops();
            t.find_components();
        }
        t
    }

    /// Number of vertex slots (weld ids range over `0..vertex_count`).
    pub fn vertex_count(&self) -> usize {
        self.vf_offsets.len() - 1
    }

    /// Faces incident to weld vertex `v`.
    #[inline]
    pub fn vertex_faces(&self, v: u32) -> &[u32] {
        let v = v as usize;
        &self.vf_faces[self.vf_offsets[v] as usize..self.vf_offsets[v + 1] as usize]
    }

    /// The vertex → face lists as built (`offsets`, `faces`: the faces of `v`, ascending,
    /// are `faces[offsets[v]..offsets[v + 1]]`), for a caller done with the rest.
    pub(crate) fn into_vertex_faces(self) -> (Vec<u32>, Vec<u32>) {
        (self.vf_offsets, self.vf_faces)
    }

    /// Faces incident to edge `e`.
    #[inline]
    pub fn edge_faces(&self, e: u32) -> &[u32] {
        let e = e as usize;
        &self.ef_faces[self.ef_offsets[e] as usize..self.ef_offsets[e + 1] as usize]
    }

    /// Distinct neighbours of weld vertex `v`, ascending, appended to `out` (cleared first).
    pub fn vertex_neighbours(&self, v: u32, out: &mut Vec<u32>) {
        out.clear();
        for &f in self.vertex_faces(v) {
            for &w in &self.faces[f as usize] {
                if w != v {
                    out.push(w);
                }
            }
        }
        out.sort_unstable();
        out.dedup();
    }

    /// Whether edge `e` has exactly one incident face.
    pub fn is_boundary_edge(&self, e: u32) -> bool {
        self.edge_faces(e).len() == 1
    }

    /// Euler characteristic V − E + F over referenced vertices.
    pub fn euler_characteristic(&self) -> i64 {
        self.referenced_vertices as i64 - self.edges.len() as i64 + self.faces.len() as i64
    }

    /// Whether every edge has one or two faces, consistently oriented, and every vertex
    /// is a single fan.
    pub fn is_manifold(&self) -> bool {
        self.non_manifold_edges.is_empty()
            && self.non_manifold_vertices.is_empty()
            && self.inconsistent_edges.is_empty()
    }

    /// Whether the mesh is manifold and has no boundary.
    pub fn is_closed_manifold(&self) -> bool {
        self.is_manifold() && self.boundary_edges.is_empty()
    }

    /// Genus, defined for a single connected manifold surface:
    /// g = (2 − χ − b) / 2 with b boundary loops.
    pub fn genus(&self) -> Option<i64> {
        if self.component_count != 1 || !self.is_manifold() {
            return None;
        }
        let twice = 2 - self.euler_characteristic() - self.boundary_loops.len() as i64;
        (twice >= 0 && twice % 2 == 0).then_some(twice / 2)
    }

    /// The non-manifold vertices: those on a non-manifold edge, and `split_fans`
    /// (ascending), those whose faces do not form one fan.
    fn find_non_manifold_vertices(&mut self, split_fans: Vec<u32>) {
        let mut on_nm_edge: Vec<u32> = self
            .non_manifold_edges
            .iter()
            .flat_map(|&e| self.edges[e as usize])
            .collect();
        if on_nm_edge.is_empty() {
            self.non_manifold_vertices = split_fans;
            return;
        }
        on_nm_edge.extend_from_slice(&split_fans);
        on_nm_edge.sort_unstable();
        on_nm_edge.dedup();
        self.non_manifold_vertices = on_nm_edge;
    }

    fn walk_boundary_loops(&mut self) {
        // Boundary half-edges s -> t in the direction of their single face, sorted.
        let n = self.vertex_count();
        let mut half: Vec<(u32, u32, u32)> = Vec::with_capacity(self.boundary_edges.len());
        for &e in &self.boundary_edges {
            let [a, b] = self.edges[e as usize];
            let fi = self.edge_faces(e)[0];
            let f = &self.faces[fi as usize];
            let (s, t) = if directed(f, a, b) { (a, b) } else { (b, a) };
            half.push((s, t, fi));
        }
        half.sort_unstable();
        let mut out_offsets = vec![0u32; n + 1];
        for &(s, _, _) in &half {
            out_offsets[s as usize + 1] += 1;
        }
        for i in 0..n {
            out_offsets[i + 1] += out_offsets[i];
        }
        let mut used = vec![false; half.len()];
        let mut next_unused = out_offsets.clone();
        // Fallback where the wedge walk is undefined: any unused half-edge out of v.
        let mut take_any = |v: u32, used: &mut Vec<bool>| -> Option<usize> {
            let v = v as usize;
            while next_unused[v] < out_offsets[v + 1] {
                let i = next_unused[v] as usize;
                next_unused[v] += 1;
                if !used[i] {
                    used[i] = true;
                    return Some(i);
                }
            }
            None
        };
        // Chains that do not close (they end at a degenerate or non-manifold face) are
        // walked from their first half-edge, so each becomes one loop whatever the
        // numbering; closed loops, which have no such start, follow in order.
        let mut entered = vec![false; n];
        for &(_, t, _) in &half {
            entered[t as usize] = true;
        }
        let (heads, rest): (Vec<usize>, Vec<usize>) =
            (0..half.len()).partition(|&i| !entered[half[i].0 as usize]);
        for start in heads.into_iter().chain(rest) {
            if used[start] {
                continue;
            }
            used[start] = true;
            let mut lp = vec![half[start].0];
            let mut cur = start;
            loop {
                let (_, v, f) = half[cur];
                // Prefer the boundary half-edge out of v in the same wedge of faces, so
                // that a boundary touching itself at a pinched vertex is followed the way
                // the surface runs, whatever the vertex numbering. The loop closes when
                // it comes back to its first half-edge.
                let wedge = self.next_boundary_in_wedge(f, v).and_then(|(x, g)| {
                    let i = half.partition_point(|h| *h < (v, x, g));
                    (i < half.len() && half[i] == (v, x, g)).then_some(i)
                });
                match wedge {
                    Some(i) if i == start => break,
                    Some(i) if !used[i] => {
                        used[i] = true;
                        lp.push(v);
                        cur = i;
                    }
                    // No wedge (non-manifold or inconsistent edges): any unused
                    // half-edge out of v, closing at the first vertex.
                    _ => {
                        if v == half[start].0 {
                            break;
                        }
                        lp.push(v);
                        match take_any(v, &mut used) {
                            Some(i) => cur = i,
                            None => break,
                        }
                    }
                }
            }
            self.boundary_loops.push(lp);
        }
    }

    /// Starting in face `f`, which enters weld vertex `v` along a boundary side, turns
    /// around `v` through faces sharing interior edges until the side leaving `v` is a
    /// boundary: returns that side's far vertex and face. `None` where the turn is
    /// undefined (non-manifold or inconsistently oriented edge, degenerate face).
    fn next_boundary_in_wedge(&self, f: u32, v: u32) -> Option<(u32, u32)> {
        let mut cur = f;
        for _ in 0..=self.vertex_faces(v).len() {
            let face = &self.faces[cur as usize];
            let k = (0..3).find(|&k| face[k] == v)?;
            let x = face[(k + 1) % 3];
            let e = self.face_edges[cur as usize][k];
            if x == v || e == u32::MAX {
                return None;
            }
            match self.edge_faces(e) {
                [_] => return Some((x, cur)),
                &[a, b] => {
                    let g = if a == cur { b } else { a };
                    if !directed(&self.faces[g as usize], x, v) {
                        return None;
                    }
                    cur = g;
                }
                _ => return None,
            }
        }
        None
    }

    fn find_components(&mut self) {
        let n = self.vertex_count();
        let mut parent: Vec<usize> = (0..n).collect();
        for f in &self.faces {
            union(&mut parent, f[0] as usize, f[1] as usize);
            union(&mut parent, f[0] as usize, f[2] as usize);
        }
        let mut label = vec![u32::MAX; n];
        let mut count = 0u32;
        self.face_component = self
            .faces
            .iter()
            .map(|f| {
                let r = find(&mut parent, f[0] as usize);
                if label[r] == u32::MAX {
                    label[r] = count;
                    count += 1;
                }
                label[r]
            })
            .collect();
        self.component_count = count as usize;
    }
}

/// Whether the faces `fs` around `v` form one fan (edge-connected through v). The
/// walk of [`single_fan`], or with degenerate faces or a very high valence a union of
/// the faces that share a second vertex w (the edge v–w); `scratch` is reused. On a
/// vertex of a non-manifold edge the answer means nothing (such a vertex is
/// non-manifold anyway).
fn one_fan(
    faces: &[[u32; 3]],
    fs: &[u32],
    v: u32,
    (parent, others): &mut (Vec<usize>, Vec<(u32, usize)>),
) -> bool {
    if let Some(one) = single_fan(faces, fs, v) {
        return one;
    }
    parent.clear();
    parent.extend(0..fs.len());
    others.clear();
    for (i, &f) in fs.iter().enumerate() {
        for &w in &faces[f as usize] {
            if w != v {
                others.push((w, i));
            }
        }
    }
    others.sort_unstable();
    for pair in others.windows(2) {
        if pair[0].0 == pair[1].0 {
            union(parent, pair[0].1, pair[1].1);
        }
    }
    let root = find(parent, 0);
    (1..fs.len()).all(|i| find(parent, i) == root)
}

/// Most faces around a vertex that [`closed_fan`] and [`single_fan`] walk.
const FAN_MAX: usize = 32;

/// The link of `v`: for each face of `fs`, its two corners after `v`, in order. `None`
/// for more than [`FAN_MAX`] faces or a face with a repeated corner.
fn link(faces: &[[u32; 3]], fs: &[u32], v: u32) -> Option<[[u32; 2]; FAN_MAX]> {
    if fs.len() > FAN_MAX {
        return None;
    }
    let mut link = [[0u32; 2]; FAN_MAX];
    for (l, &f) in link.iter_mut().zip(fs) {
        let face = faces[f as usize];
        let k = face.iter().position(|&x| x == v)?;
        let (a, b) = (face[(k + 1) % 3], face[(k + 2) % 3]);
        if a == v || b == v || a == b {
            return None;
        }
        *l = [a, b];
    }
    Some(link)
}

/// Whether the faces `fs` around `v` form one closed, consistently oriented fan: with
/// `[a_i, b_i]` the [`link`] edge of face `i`, going from each face to the first face
/// whose `a` is its `b` visits every face in one cycle back to the first. (A repeated
/// `a` would never be reached at its later face.) Then the `a_i` are distinct and so
/// are the `b_i`, every edge `v–x` lies in exactly two faces that run it in opposite
/// directions (regular), and the faces are one fan. `false` when that does not hold,
/// or without a link (no faces, more than [`FAN_MAX`], a repeated corner): the general
/// tests decide.
fn closed_fan(faces: &[[u32; 3]], fs: &[u32], v: u32) -> bool {
    let k = fs.len();
    let Some(link) = link(faces, fs, v).filter(|_| k > 0) else {
        return false;
    };
    let link = &link[..k];
    let mut i = 0;
    for step in 1..=k {
        match link.iter().position(|l| l[0] == link[i][1]) {
            Some(j) if (j == 0) == (step == k) => i = j,
            _ => return false,
        }
    }
    true
}

/// Whether the faces `fs` around `v` form one fan (connected through edges at `v`),
/// for a vertex on no non-manifold edge: each face contributes the edge of its link
/// (its two other corners), every link vertex is in at most two link edges, and one
/// walk in both directions from the first face must reach them all. `None` when the
/// walk does not apply (no [`link`]: a face with a repeated corner, more than
/// [`FAN_MAX`] faces).
fn single_fan(faces: &[[u32; 3]], fs: &[u32], v: u32) -> Option<bool> {
    let link = link(faces, fs, v)?;
    let link = &link[..fs.len()];
    let mut seen = 1u64;
    for first in link[0] {
        let mut x = first;
        // The next unvisited face whose link edge holds `x`.
        while let Some(j) = (0..link.len()).find(|&j| seen >> j & 1 == 0 && link[j].contains(&x)) {
            seen |= 1 << j;
            x = if link[j][0] == x {
                link[j][1]
            } else {
                link[j][0]
            };
        }
    }
    Some(seen == (1u64 << link.len()) - 1)
}

/// Fewest faces per chunk of the parallel counting sort in [`vertex_faces`].
const FACE_CHUNK: usize = 1 << 16;

/// The vertex → face table of `faces` over `n` vertices as compressed rows: `offsets`
/// (`n + 1` entries) and the faces, ascending in every row; faces with `skip` set
/// (when `skip` is not empty) are left out. A counting sort over one chunk of faces
/// per thread: every chunk counts its corners per vertex, each vertex's row gives
/// the chunks their slots in chunk order, and every chunk writes its own slots. The
/// table does not depend on the chunks, so not on the threads either.
pub(crate) fn vertex_faces(faces: &[[u32; 3]], n: usize, skip: &[bool]) -> (Vec<u32>, Vec<u32>) {
    let listed = |f: usize| skip.is_empty() || !skip[f];
    let size = faces
        .len()
        .div_ceil(rayon::current_num_threads())
        .max(FACE_CHUNK);
    let chunks: Vec<(usize, &[[u32; 3]])> = faces
        .chunks(size)
        .enumerate()
        .map(|(c, fs)| (c * size, fs))
        .collect();
    // Every chunk's count per vertex, turned below into its first slot per vertex.
    let mut slot: Vec<Vec<u32>> = chunks
        .par_iter()
        .map(|&(f0, fs)| {
            let mut count = vec![0u32; n];
            for (i, t) in fs.iter().enumerate() {
                if listed(f0 + i) {
                    for &v in t {
                        count[v as usize] += 1;
                    }
                }
            }
            count
        })
        .collect();
    let mut offsets = vec![0u32; n + 1];
    let mut at = 0u32;
    for v in 0..n {
        offsets[v] = at;
        for c in &mut slot {
            let k = c[v];
            c[v] = at;
            at += k;
        }
    }
    offsets[n] = at;
    let refs: Vec<AtomicU32> = (0..at).into_par_iter().map(|_| AtomicU32::new(0)).collect();
    chunks
        .par_iter()
        .zip(&mut slot)
        .for_each(|(&(f0, fs), next)| {
            for (i, t) in fs.iter().enumerate() {
                if listed(f0 + i) {
                    for &v in t {
                        // Every slot is written by exactly one chunk.
                        refs[next[v as usize] as usize].store((f0 + i) as u32, Ordering::Relaxed);
                        next[v as usize] += 1;
                    }
                }
            }
        });
    let refs = refs.into_iter().map(AtomicU32::into_inner).collect();
    (offsets, refs)
}

/// Edge kinds ([`edge_kind`]).
const REGULAR: u8 = 0;
const BOUNDARY: u8 = 1;
const INCONSISTENT: u8 = 2;
const NON_MANIFOLD: u8 = 3;

/// The kind of edge `[a, b]` with faces `fs`: [`BOUNDARY`] (one face),
/// [`NON_MANIFOLD`] (three or more), [`INCONSISTENT`] (two faces running it the same
/// way) or [`REGULAR`].
fn edge_kind(faces: &[[u32; 3]], [a, b]: [u32; 2], fs: &[u32]) -> u8 {
    match fs.len() {
        1 => BOUNDARY,
        2 => {
            // A face that repeats a vertex ([a, b, a]) runs the edge both ways and fits
            // either orientation of its neighbour.
            let ways = |f: u32| {
                let f = &faces[f as usize];
                (directed(f, a, b), directed(f, b, a))
            };
            let w = ways(fs[0]);
            if w.0 != w.1 && ways(fs[1]) == w {
                INCONSISTENT
            } else {
                REGULAR
            }
        }
        _ => NON_MANIFOLD,
    }
}

/// Whether face `f` traverses `a -> b` (as opposed to `b -> a`).
#[inline]
fn directed(f: &[u32; 3], a: u32, b: u32) -> bool {
    (0..3).any(|k| f[k] == a && f[(k + 1) % 3] == b)
}

/// The root of `x` in a union–find forest (with path halving).
pub(crate) fn find(parent: &mut [usize], mut x: usize) -> usize {
    while parent[x] != x {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    x
}

/// Joins the sets of `a` and `b`; the smaller root becomes the root of both, so roots
/// do not depend on the order of the unions.
pub(crate) fn union(parent: &mut [usize], a: usize, b: usize) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        // Smaller root wins: deterministic labels.
        let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
        parent[hi] = lo;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two triangles forming a square:
    /// ```text
    /// 3---2
    /// | / |
    /// 0---1
    /// ```
    fn square() -> Mesh {
        Mesh::from_triangles(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        )
    }

    fn tetrahedron() -> Mesh {
        Mesh::from_triangles(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
            ],
            vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
        )
    }

    #[test]
    fn square_has_one_loop_of_four() {
        let t = Topology::build(&square()).unwrap();
        assert_eq!(t.edges.len(), 5);
        assert_eq!(t.boundary_edges.len(), 4);
        assert_eq!(t.boundary_loops, vec![vec![0, 1, 2, 3]]);
        assert_eq!(t.euler_characteristic(), 1);
        assert_eq!(t.genus(), Some(0));
        assert!(t.is_manifold());
        assert_eq!(t.edge_faces(t.face_edges[0][2]), &[0, 1]);
    }

    #[test]
    fn tetrahedron_is_closed_genus_zero() {
        let t = Topology::build(&tetrahedron()).unwrap();
        assert_eq!(t.edges.len(), 6);
        assert!(t.is_closed_manifold());
        assert_eq!(t.euler_characteristic(), 2);
        assert_eq!(t.genus(), Some(0));
        assert_eq!(t.component_count, 1);
    }

    #[test]
    fn three_faces_on_an_edge_are_non_manifold() {
        let mut m = square();
        m.positions.push([0.5, 0.5, 1.0]);
        m.faces.push([0, 2, 4]);
        let t = Topology::build(&m).unwrap();
        assert_eq!(t.non_manifold_edges.len(), 1);
        assert_eq!(t.non_manifold_vertices, vec![0, 2]);
        assert_eq!(t.genus(), None);
    }

    #[test]
    fn bowtie_vertex_is_non_manifold() {
        let m = Mesh::from_triangles(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [-1.0, 0.0, 0.0],
                [-1.0, -1.0, 0.0],
            ],
            vec![[0, 1, 2], [0, 3, 4]],
        );
        let t = Topology::build(&m).unwrap();
        assert!(t.non_manifold_edges.is_empty());
        assert_eq!(t.non_manifold_vertices, vec![0]);
        assert_eq!(t.component_count, 1);
        assert_eq!(t.boundary_loops.len(), 2);
    }

    #[test]
    fn two_closed_fans_at_a_vertex_are_non_manifold() {
        // Two cones sharing their apex 0 (two link cycles), and a cone with a fan
        // hanging off its apex 7 (a cycle and a path): the counts of faces and edges
        // cannot tell these from a manifold vertex, the fan walk must.
        let pos = (0..13)
            .map(|i| [i as f32, (i * i % 7) as f32, (i % 3) as f32])
            .collect();
        let faces = vec![
            [0, 1, 2],
            [0, 2, 3],
            [0, 3, 1],
            [0, 4, 5],
            [0, 5, 6],
            [0, 6, 4],
            [7, 8, 9],
            [7, 9, 10],
            [7, 10, 8],
            [7, 11, 12],
        ];
        let t = Topology::build(&Mesh::from_triangles(pos, faces)).unwrap();
        assert!(t.non_manifold_edges.is_empty());
        assert_eq!(t.non_manifold_vertices, vec![0, 7]);
    }

    #[test]
    fn fan_walk_agrees_with_union_find() {
        // Random triangle soups on 7 vertices: for every vertex on no non-manifold
        // edge, one fan by the walk iff one component of faces joined by shared
        // second vertices.
        let mut state = 12345u64;
        let mut next = |m: u32| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 33) % m as u64) as u32
        };
        for _ in 0..2000 {
            let nf = 2 + next(9) as usize;
            let faces: Vec<[u32; 3]> = (0..nf)
                .map(|_| loop {
                    let f = [next(7), next(7), next(7)];
                    if f[0] != f[1] && f[1] != f[2] && f[0] != f[2] {
                        break f;
                    }
                })
                .collect();
            for v in 0..7u32 {
                let fs: Vec<u32> = (0..nf as u32)
                    .filter(|&f| faces[f as usize].contains(&v))
                    .collect();
                if fs.is_empty() {
                    continue;
                }
                let mut count = std::collections::HashMap::new();
                for &f in &fs {
                    for &w in &faces[f as usize] {
                        if w != v {
                            *count.entry(w).or_insert(0) += 1;
                        }
                    }
                }
                if count.values().any(|&c| c > 2) {
                    continue; // a non-manifold edge v–w: decided before the walk
                }
                let mut parent: Vec<usize> = (0..fs.len()).collect();
                for i in 0..fs.len() {
                    for j in 0..i {
                        let (a, b) = (&faces[fs[i] as usize], &faces[fs[j] as usize]);
                        if a.iter().any(|&w| w != v && b.contains(&w)) {
                            union(&mut parent, i, j);
                        }
                    }
                }
                let root = find(&mut parent, 0);
                let one = (0..fs.len()).all(|i| find(&mut parent, i) == root);
                assert_eq!(single_fan(&faces, &fs, v), Some(one), "{faces:?} at {v}");
            }
        }
    }

    #[test]
    fn boundary_pinched_at_a_vertex_is_walked_wedge_by_wedge() {
        // Two triangles touching only at vertex 0: each is its own wedge and loop.
        let bowtie = Mesh::from_triangles(
            vec![
                [0.0, 0.0, 0.0],
                [4.0, 0.0, 0.0],
                [4.0, 4.0, 0.0],
                [-1.0, 0.0, 0.0],
                [-1.0, -1.0, 0.0],
            ],
            vec![[1, 2, 0], [0, 3, 4]],
        );
        let t = Topology::build(&bowtie).unwrap();
        assert_eq!(t.boundary_loops, vec![vec![0, 1, 2], vec![0, 3, 4]]);

        // A strip of 7 triangles bent round so that its first and last faces touch
        // only at vertex 0: a disk whose one boundary circle passes through 0 twice
        // (outer side 0-1-2-3-4, inner side 0-7-6-5).
        let pos = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [2.0, 1.0, 0.0],
            [1.0, 2.0, 0.0],
            [0.5, 3.0, 0.0],
            [1.0, 0.5, 0.0],
            [1.5, 1.5, 0.0],
            [0.5, 1.5, 0.0],
        ];
        let faces = vec![
            [0, 1, 5],
            [1, 2, 5],
            [5, 2, 6],
            [2, 3, 6],
            [6, 3, 7],
            [3, 4, 7],
            [7, 4, 0],
        ];
        let t = Topology::build(&Mesh::from_triangles(pos.clone(), faces.clone())).unwrap();
        assert_eq!(t.non_manifold_vertices, vec![0]);
        assert_eq!(t.boundary_loops, vec![vec![0, 1, 2, 3, 4, 0, 7, 6, 5]]);

        // The same strip renumbered (old -> new: 0->3, 1->7, 2->0, 3->2, 7->1) so that
        // the walk reaches the pinch mid-loop and the smallest half-edge out of it
        // leads to the other side: still one loop, the same circle.
        let map = [3u32, 7, 0, 2, 4, 5, 6, 1];
        let mut pos2 = vec![[0.0; 3]; 8];
        for (old, &new) in map.iter().enumerate() {
            pos2[new as usize] = pos[old];
        }
        let faces2 = faces.iter().map(|f| f.map(|v| map[v as usize])).collect();
        let t = Topology::build(&Mesh::from_triangles(pos2, faces2)).unwrap();
        assert_eq!(t.non_manifold_vertices, vec![3]);
        assert_eq!(t.boundary_loops, vec![vec![0, 2, 4, 3, 1, 6, 5, 3, 7]]);
    }

    #[test]
    fn a_face_repeating_a_vertex_fits_either_orientation() {
        // [0, 1, 0] runs the edge 0-1 both ways: next to [0, 1, 2] (0 -> 1) and next to
        // [1, 0, 2] (1 -> 0) the edge is consistent, so either mesh is manifold.
        for tri in [[0, 1, 2], [1, 0, 2]] {
            let m = Mesh::from_triangles(
                vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
                vec![[0, 1, 0], tri],
            );
            let t = Topology::build(&m).unwrap();
            assert!(t.inconsistent_edges.is_empty(), "{tri:?}");
            assert!(t.is_manifold(), "{tri:?}");
        }
    }

    #[test]
    fn an_open_boundary_chain_is_one_loop_whatever_the_numbering() {
        // A square pyramid (base 0-3, apex 4) whose roof face over the base edge 0-1 is
        // replaced by a face repeating a vertex, [4, 1, 4]: the boundary runs 1 -> 0 -> 4
        // and stops at that face. It is one chain, however the vertices are numbered.
        let faces = [
            [0, 3, 2],
            [0, 2, 1],
            [4, 1, 4],
            [1, 2, 4],
            [2, 3, 4],
            [3, 0, 4],
        ];
        let corners = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.5, 0.5, 0.8],
        ];
        for perm in [[0u32, 1, 2, 3, 4], [4, 3, 2, 1, 0], [2, 0, 4, 1, 3]] {
            let mut pos = vec![[0.0f32; 3]; 5];
            for (v, p) in corners.into_iter().enumerate() {
                pos[perm[v] as usize] = p;
            }
            let f = faces
                .iter()
                .map(|t: &[u32; 3]| t.map(|v| perm[v as usize]))
                .collect();
            let t = Topology::build(&Mesh::from_triangles(pos, f)).unwrap();
            assert_eq!(t.boundary_edges.len(), 2);
            assert_eq!(
                t.boundary_loops.len(),
                1,
                "{perm:?}: {:?}",
                t.boundary_loops
            );
        }
    }

    #[test]
    fn flipped_neighbour_is_inconsistent() {
        let mut m = square();
        m.faces[1] = [0, 3, 2];
        let t = Topology::build(&m).unwrap();
        assert_eq!(t.inconsistent_edges.len(), 1);
    }

    #[test]
    fn irregular_tables_list_the_same_edges() {
        // The square with a fin on its diagonal (non-manifold), a flipped face
        // across 0–3 (inconsistent), a regular neighbour across 1–2, and borders.
        let mut m = square();
        m.positions
            .extend([[0.5, 0.5, 1.0], [-1.0, 0.5, 0.0], [2.0, 0.5, 0.0]]);
        m.faces.extend([[0, 2, 4], [3, 0, 5], [1, 6, 2]]);
        let full = Topology::build_adjacency(&m).unwrap();
        let lean = Topology::build_irregular(&m).unwrap();
        let named = |t: &Topology, list: &[u32]| -> Vec<([u32; 2], Vec<u32>)> {
            list.iter()
                .map(|&e| (t.edges[e as usize], t.edge_faces(e).to_vec()))
                .collect()
        };
        for (a, b) in [
            (&full.boundary_edges, &lean.boundary_edges),
            (&full.inconsistent_edges, &lean.inconsistent_edges),
            (&full.non_manifold_edges, &lean.non_manifold_edges),
        ] {
            assert!(!a.is_empty());
            assert_eq!(named(&full, a), named(&lean, b));
        }
        assert_eq!(lean.non_manifold_vertices, full.non_manifold_vertices);
        let listed = lean.boundary_edges.len()
            + lean.inconsistent_edges.len()
            + lean.non_manifold_edges.len();
        assert_eq!(lean.edges.len(), listed);
        assert!(full.edges.len() > listed && lean.face_edges.is_empty());
    }

    #[test]
    fn irregular_tables_agree_around_closed_fans() {
        // Closed fans everywhere (an icosphere), then next to each irregularity: a
        // flipped face, two spheres pinched at one vertex, a hole, a face repeated in
        // the other orientation, and a face with a repeated vertex.
        let sphere = crate::mesh::shapes::icosphere(2, 1.0);
        let nv = sphere.positions.len() as u32;
        let mut flipped = sphere.clone();
        flipped.faces[7].swap(1, 2);
        let mut pinched = sphere.clone();
        let v0 = sphere.faces[0][0];
        pinched
            .positions
            .extend(sphere.positions.iter().map(|p| [p[0] + 2.0, p[1], p[2]]));
        // The copy's vertex v0 is the sphere's own: its link is two cycles.
        pinched.faces.extend(
            sphere
                .faces
                .iter()
                .map(|t| t.map(|v| if v == v0 { v0 } else { v + nv })),
        );
        let mut holed = sphere.clone();
        holed.faces.remove(3);
        let mut doubled = sphere.clone();
        let t = sphere.faces[5];
        doubled.faces.push([t[0], t[2], t[1]]);
        // A fin on edge p–q, listed first: from it, p's fan walks once round its ring
        // and back into the ring (q is two faces' second corner), not to the fin.
        let mut finned = sphere.clone();
        let [p, q, _] = sphere.faces[0];
        finned.positions.push([0.0, 0.0, 3.0]);
        finned.faces.insert(0, [p, nv, q]);
        let mut repeated = sphere.clone();
        let t = sphere.faces[9];
        repeated.faces.push([t[0], t[1], t[0]]);
        let named = |t: &Topology, list: &[u32]| -> Vec<([u32; 2], Vec<u32>)> {
            list.iter()
                .map(|&e| (t.edges[e as usize], t.edge_faces(e).to_vec()))
                .collect()
        };
        for (name, m, irregular) in [
            ("sphere", &sphere, false),
            ("flipped", &flipped, true),
            ("pinched", &pinched, true),
            ("holed", &holed, true),
            ("doubled", &doubled, true),
            ("finned", &finned, true),
            ("repeated", &repeated, true),
        ] {
            let full = Topology::build_adjacency(m).unwrap();
            let lean = Topology::build_irregular(m).unwrap();
            let lists = |t: &Topology| {
                [
                    named(t, &t.boundary_edges),
                    named(t, &t.inconsistent_edges),
                    named(t, &t.non_manifold_edges),
                ]
            };
            assert_eq!(lists(&full), lists(&lean), "{name}");
            assert_eq!(
                full.non_manifold_vertices, lean.non_manifold_vertices,
                "{name}"
            );
            let found = lean.edges.len() + lean.non_manifold_vertices.len();
            assert_eq!(found > 0, irregular, "{name}");
        }
        assert_eq!(
            Topology::build_irregular(&pinched)
                .unwrap()
                .non_manifold_vertices,
            vec![v0]
        );
    }

    #[test]
    fn seams_are_welded_away() {
        // The square with vertex 2 split into 2 and 4 (same position, other UV).
        let mut m = square();
        m.positions.push([1.0, 1.0, 0.0]);
        m.faces[1] = [0, 4, 3];
        m.weld = vec![0, 1, 2, 3, 2];
        let t = Topology::build(&m).unwrap();
        assert_eq!(t.boundary_edges.len(), 4);
        assert_eq!(t.referenced_vertices, 4);
    }

    #[test]
    fn out_of_range_index_is_an_error() {
        let mut m = square();
        m.faces[0][1] = 9;
        let e = Topology::build(&m).unwrap_err().to_string();
        assert!(e.contains("face 0 refers to vertex 9"), "{e}");
    }
}
