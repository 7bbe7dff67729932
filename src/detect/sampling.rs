//! Point sets drawn from a mesh: the sparse cloud the neural gas trains on, and the dense
//! deterministic surface samples that reveal the gas's topology.
//!
//! Reference: Cretu & Payeur, "3D object modeling with neural gas based selective
//! densification of surface meshes" (the sparse cloud O, "uniform decimation"); for the
//! pre-pass of big meshes, P. Lindstrom, "Out-of-core simplification of large polygonal
//! models", SIGGRAPH 2000 (vertex clustering with quadric representatives); and for the
//! surface samples the area-proportional face sampling with carry-over of Metro
//! (Cignoni, Rocchini, Scopigno 1998).
//!
//! - [`SparseCloud::RandomVertices`] (U1): a seeded uniform random subset of NS distinct
//!   vertices (partial Fisher–Yates over the candidate vertices).
//! - [`SparseCloud::Decimate`] (U2): plain quadric decimation to NS vertices; the points
//!   are the surviving input vertices (needs the simplifier). With more than k·NS
//!   vertices (`prereduce` = k, default 1.5) the mesh is first reduced to about k·NS
//!   vertices by [`cluster_vertices`] (a few parallel passes over the faces), and the
//!   decimation runs on that proxy.
//! - [`surface_samples`]: face f gets ⌊carry + area(f)·ρ⌋ points, ρ = count / total area,
//!   the fractional part carried to the next face; inside a face the points follow the
//!   R2 low-discrepancy sequence folded into the triangle. No RNG, rotation- and
//!   scale-equivariant up to rounding.

use crate::simplify::{simplify, SimplifyOptions};
use crate::{Error, Mesh, Result};
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};
use serde::{Deserialize, Serialize};

/// How the sparse cloud O is obtained from the mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SparseCloud {
    /// U1: a seeded uniform random subset of the vertices.
    RandomVertices,
    /// U2: plain quadric decimation to NS vertices, endpoint placement.
    Decimate,
}

/// Salt separating the clustering seeds from the other uses of the detection seed.
const CLUSTER_SALT: u64 = 0x5851_f42d_4c95_7f2d;

/// A uniform integer in `0..n` from a 64-bit draw (multiply-shift; portable and exact).
#[inline]
pub(crate) fn below(rng: &mut ChaCha8Rng, n: usize) -> usize {
    ((rng.next_u64() as u128 * n as u128) >> 64) as usize
}

/// A seeded uniform random subset of `count` items of `from` (partial Fisher–Yates), in
/// draw order. `count` is clamped to `from.len()`.
pub fn random_subset(from: &[u32], count: usize, seed: u64) -> Vec<u32> {
    let mut pool = from.to_vec();
    let count = count.min(pool.len());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for i in 0..count {
        let j = i + below(&mut rng, pool.len() - i);
        pool.swap(i, j);
    }
    pool.truncate(count);
    pool
}

/// The sparse cloud: indices of `ns` input vertices chosen among `candidates`.
pub fn sparse_cloud(
    mesh: &Mesh,
    candidates: &[u32],
    ns: usize,
    method: SparseCloud,
    seed: u64,
    prereduce: f64,
) -> Result<Cloud> {
    match method {
        SparseCloud::RandomVertices => Ok(Cloud {
            vertices: random_subset(candidates, ns, seed),
            face_area: None,
        }),
        SparseCloud::Decimate => decimated_cloud(mesh, candidates, ns, prereduce, seed),
    }
}

/// U2: the vertices that survive plain quadric edge collapse (no frozen faces) of the
/// whole mesh down to about `ns` vertices (face target F·ns/V). The points are the
/// surviving input vertices at their original positions, so every point is a vertex of
/// the mesh. Sorted ascending.
///
/// With `prereduce` = k > 0 and more than k·`ns` candidate vertices, the mesh is first
/// reduced by [`cluster_vertices`] to about k·`ns` vertices (one O(F) pass), and the
/// decimation runs on that proxy.
fn decimated_cloud(
    mesh: &Mesh,
    candidates: &[u32],
    ns: usize,
    prereduce: f64,
    seed: u64,
) -> Result<Cloud> {
    if mesh.faces.is_empty() {
        return Err(Error::input(
            "sparse cloud by decimation needs faces; use the random vertex subset",
        ));
    }
    if ns >= candidates.len() {
        return Ok(Cloud {
            vertices: candidates.to_vec(),
            face_area: None,
        });
    }
    let clustering = (prereduce > 0.0 && candidates.len() as f64 > prereduce * ns as f64)
        .then(|| cluster_vertices(mesh, candidates, (prereduce * ns as f64) as usize, seed));
    let (proxy, origin, face_area) = match clustering {
        Some(c) => (Some(c.proxy), Some(c.origin), Some(c.face_area)),
        None => (None, None, None),
    };
    let work = proxy.as_ref().unwrap_or(mesh);
    let verts = origin.as_ref().map_or(candidates.len(), Vec::len);
    let mut vertices: Vec<u32> = if ns >= verts || work.faces.is_empty() {
        origin.unwrap_or_else(|| candidates.to_vec())
    } else {
        let target = (work.faces.len() as f64 * ns as f64 / verts as f64).round() as usize;
        // The cloud's defaults were measured with QSlim's boundary weight (1000); it is
        // pinned so the detector does not follow the simplifier's default.
        let opts = SimplifyOptions::default()
            .faces(target.max(4))
            .boundary_weight(1000.0);
        let s = simplify(work, &[], &opts)?;
        match &origin {
            Some(o) => s.vertex_origin.iter().map(|&v| o[v as usize]).collect(),
            None => s
                .vertex_origin
                .iter()
                .map(|&v| mesh.weld_id(v))
                .filter(|v| candidates.binary_search(v).is_ok())
                .collect(),
        }
    };
    vertices.sort_unstable();
    vertices.dedup();
    Ok(Cloud {
        vertices,
        face_area,
    })
}

/// The result of [`cluster_vertices`].
#[derive(Debug, Clone)]
pub struct Clustering {
    /// The proxy: one vertex per cluster (at its representative's position), the faces
    /// whose corners fall in three clusters.
    pub proxy: Mesh,
    /// The input vertex each proxy vertex stands for.
    pub origin: Vec<u32>,
    /// The area of every input face, in face order (a by-product of the face pass, which
    /// the surface samples reuse).
    pub face_area: Vec<f64>,
}

/// The sparse cloud, and the face areas computed on the way (when the mesh was
/// pre-reduced), which [`surface_samples`] can reuse.
#[derive(Debug, Clone, Default)]
pub struct Cloud {
    /// Indices of input vertices, ascending.
    pub vertices: Vec<u32>,
    /// The area of every face of the mesh, when it was computed.
    pub face_area: Option<Vec<f64>>,
}

/// Vertex clustering with quadric representatives (after Lindstrom, "Out-of-core
/// simplification of large polygonal models", SIGGRAPH 2000, with clusters grown over the
/// mesh instead of a spatial grid, and representatives restricted to input vertices): a
/// position-only proxy of `mesh` with about `clusters` vertices.
///
/// 1. `clusters` seed vertices (a seeded random subset of `candidates`) grow regions by
///    a multi-source breadth-first search over the mesh edges (`grow_regions`: every
///    vertex joins the region of a nearest seed in edge hops, ties to the seed drawn
///    first, which is what a FIFO search with the seeds queued in draw order gives); a
///    component without a seed becomes a region of its own. Only connectivity is used,
///    so the regions do not move with rotation or scaling.
/// 2. Every cluster sums the area-weighted plane quadrics of the faces around its
///    vertices; its representative is the member vertex of least quadric error (near
///    ties, within 10⁻⁹ of the cluster's area², go to the lower index), so features
///    (tips, creases) keep a vertex on them.
/// 3. Faces whose corners fall in three different clusters become proxy faces (first
///    occurrence of each vertex triple kept). The proxy's vertex i is input vertex
///    `origin[i]`; vertices of clusters without a face are left out.
///
/// O(F · mean hop distance to a seed + V). Steps 2 and 3 share one parallel pass over
/// the faces, which also records every face's area; the result does not depend on the
/// thread count.
pub fn cluster_vertices(mesh: &Mesh, candidates: &[u32], clusters: usize, seed: u64) -> Clustering {
    use crate::geom::{cross, dvec, norm, sub};
    use crate::simplify::quadric::Quadric;
    use rayon::prelude::*;
    let pos = &mesh.positions;
    let n = pos.len();
    let corners = |f: &[u32; 3]| f.map(|v| dvec(pos[mesh.weld_id(v) as usize]));
    // Seeded cluster ids must fit the 24 bits `grow_regions` gives them.
    let clusters = clusters.clamp(1, (1 << 24) - 1);
    let seeds = random_subset(candidates, clusters, seed ^ CLUSTER_SALT);
    let (cluster, n_clusters) = grow_regions(mesh, n, &seeds, candidates);
    let ids = |f: &[u32; 3]| f.map(|v| cluster[mesh.weld_id(v) as usize]);
    // One pass over the faces, in `PARTS` parts (a function of the face count only):
    // each face's area, its plane quadric added into the clusters of its corners (each
    // cluster once per face, a dense partial sum per part, the parts added in order), and
    // the key of its cluster triple when its corners lie in three clusters.
    const PARTS: usize = 16;
    let part_len = mesh.faces.len().div_ceil(PARTS).max(1);
    let mut face_area = vec![0.0f64; mesh.faces.len()];
    // Cluster ids are below the vertex count; 3 × 21 bits cover 2M clusters.
    let keyed = n_clusters <= 1 << 21;
    // Per part: the cluster quadrics and the (cluster triple key, face) pairs.
    type Part = (Vec<Quadric>, Vec<(u64, u32)>);
    let parts: Vec<Part> = mesh
        .faces
        .par_chunks(part_len)
        .zip(face_area.par_chunks_mut(part_len))
        .enumerate()
        .map(|(part, (chunk, area))| {
            let mut q = vec![Quadric::default(); n_clusters];
            let mut tri = Vec::new();
            for (i, (f, area)) in chunk.iter().zip(area).enumerate() {
                let cs = ids(f);
                if keyed
                    && !cs.contains(&u32::MAX)
                    && cs[0] != cs[1]
                    && cs[1] != cs[2]
                    && cs[0] != cs[2]
                {
                    let mut t = cs.map(|c| c as u64);
                    t.sort_unstable();
                    let fi = (part * part_len + i) as u32;
                    tri.push(((t[0] << 42) | (t[1] << 21) | t[2], fi));
                }
                let [a, b, c] = corners(f);
                let n = cross(sub(b, a), sub(c, a));
                let len = norm(n);
                *area = 0.5 * len;
                if len <= 0.0 {
                    continue;
                }
                let u = n.map(|x| x / len);
                let d = -(u[0] * a[0] + u[1] * a[1] + u[2] * a[2]);
                let fq = Quadric::from_plane(u, d, len / 2.0);
                for (j, &cj) in cs.iter().enumerate() {
                    if cj != u32::MAX && !cs[..j].contains(&cj) {
                        q[cj as usize].add_assign(&fq);
                    }
                }
            }
            (q, tri)
        })
        .collect();
    let mut q = vec![Quadric::default(); n_clusters];
    let mut tri = Vec::new();
    for (part, t) in &parts {
        for (acc, p) in q.iter_mut().zip(part) {
            acc.add_assign(p);
        }
        tri.extend_from_slice(t);
    }
    drop(parts);
    // Representative: least error within the cluster. Errors closer than a relative
    // 1e-9 of the cluster's scale (area², the error of a displacement by its own size)
    // count as ties and go to the lower vertex index (`candidates` is ascending), so
    // rounding noise on flat parts cannot pick a different vertex after a rotation or
    // scaling.
    let mut best: Vec<(f64, u32)> = vec![(f64::INFINITY, u32::MAX); n_clusters];
    for &v in candidates {
        let c = cluster[v as usize] as usize;
        if c >= n_clusters {
            continue;
        }
        let a = q[c].0[0] + q[c].0[3] + q[c].0[5];
        let e = q[c].eval(dvec(pos[v as usize]));
        if best[c].1 == u32::MAX || e < best[c].0 - 1e-9 * a * a {
            best[c] = (e, v);
        }
    }
    // Proxy faces: corners in three clusters; of faces with the same cluster triple the
    // first one (in face order) is kept.
    tri.par_sort_unstable();
    tri.dedup_by_key(|e| e.0);
    let mut kept: Vec<u32> = tri.into_iter().map(|e| e.1).collect();
    kept.sort_unstable();
    // Proxy vertices numbered in order of first use.
    let mut proxy_id = vec![u32::MAX; n_clusters];
    let mut origin = Vec::new();
    let faces: Vec<[u32; 3]> = kept
        .iter()
        .map(|&fi| {
            ids(&mesh.faces[fi as usize]).map(|c| {
                let id = &mut proxy_id[c as usize];
                if *id == u32::MAX {
                    *id = origin.len() as u32;
                    origin.push(best[c as usize].1);
                }
                *id
            })
        })
        .collect();
    let positions = origin.iter().map(|&v| pos[v as usize]).collect();
    Clustering {
        proxy: Mesh::from_triangles(positions, faces),
        origin,
        face_area,
    }
}

/// Regions grown over the mesh edges from `seeds` (cluster i grows from `seeds[i]`): a
/// breadth-first search from all seeds at once, in synchronous rounds, where a vertex
/// reached in round r takes the lowest cluster among its neighbours reached before round
/// r. A component without a seed becomes one region of its own, numbered after the seeded
/// ones in order of its lowest candidate vertex. Returns the cluster of every vertex
/// (weld ids; `u32::MAX` for a vertex in no face) and the number of clusters.
///
/// A round runs over the faces that can still spread a label, in parallel: a face with a
/// corner reached before the round offers the lowest such cluster to its other corners,
/// and each vertex keeps the lowest offer (an atomic minimum on round·2²⁴ + cluster, so
/// the result does not depend on the order or the thread count). A face leaves the work
/// list once it has offered; the work is O(F · mean hop distance to a seed). The seedless
/// rest is joined by union–find. At most 2²⁴ − 1 seeds.
fn grow_regions(mesh: &Mesh, n: usize, seeds: &[u32], candidates: &[u32]) -> (Vec<u32>, usize) {
    use rayon::prelude::*;
    use std::sync::atomic::{AtomicU32, Ordering::Relaxed};
    const NONE: u32 = u32::MAX;
    const SHIFT: u32 = 24;
    const MASK: u32 = (1 << SHIFT) - 1;
    // Rounds are numbered 1..=254 in the top byte; after that the numbering restarts.
    const LAST_ROUND: u32 = 254;
    let label: Vec<AtomicU32> = (0..n).map(|_| AtomicU32::new(NONE)).collect();
    let mut n_clusters = 0u32;
    for &s in seeds {
        if label[s as usize].load(Relaxed) == NONE {
            label[s as usize].store(n_clusters, Relaxed);
            n_clusters += 1;
        }
    }
    let face = |fi: u32| mesh.faces[fi as usize].map(|v| mesh.weld_id(v));
    // One round: offers from every face in `faces` with a corner reached before round
    // `r`; returns the faces that have to wait.
    let round = |faces: &mut dyn Iterator<Item = u32>, r: u32| -> Vec<u32> {
        let mut wait = Vec::new();
        for fi in faces {
            let f = face(fi);
            let l = f.map(|v| label[v as usize].load(Relaxed));
            let mut c = NONE;
            for &x in &l {
                if x != NONE && x >> SHIFT < r {
                    c = c.min(x & MASK);
                }
            }
            if c == NONE {
                wait.push(fi);
                continue;
            }
            let offer = (r << SHIFT) | c;
            for j in 0..3 {
                // A locked read-modify-write only where the offer is lower than what
                // this face saw.
                if l[j] > offer {
                    label[f[j] as usize].fetch_min(offer, Relaxed);
                }
            }
        }
        wait
    };
    const CHUNK: usize = 1 << 13;
    let mut active: Vec<u32> = (0..mesh.faces.len() as u32).collect();
    let mut r = 1;
    loop {
        let before = active.len();
        active = active
            .par_chunks(CHUNK)
            .flat_map_iter(|c| round(&mut c.iter().copied(), r))
            .collect();
        if active.is_empty() || active.len() == before {
            break;
        }
        r += 1;
        if r > LAST_ROUND {
            label.par_iter().for_each(|a| {
                let x = a.load(Relaxed);
                if x != NONE {
                    a.store(x & MASK, Relaxed);
                }
            });
            r = 1;
        }
    }
    let mut cluster: Vec<u32> = label
        .into_par_iter()
        .map(|a| match a.into_inner() {
            NONE => NONE,
            x => x & MASK,
        })
        .collect();
    if !active.is_empty() {
        // Components without a seed: union–find with the lowest vertex as root.
        use crate::mesh::topology::{find, union};
        let mut parent: Vec<usize> = (0..n).collect();
        for &fi in &active {
            let f = face(fi);
            for j in 1..3 {
                union(&mut parent, f[0] as usize, f[j] as usize);
            }
        }
        let mut root_cluster = std::collections::HashMap::new();
        for &v in candidates {
            if cluster[v as usize] == NONE {
                let root = find(&mut parent, v as usize);
                cluster[v as usize] = *root_cluster.entry(root).or_insert_with(|| {
                    n_clusters += 1;
                    n_clusters - 1
                });
            }
        }
    }
    (cluster, n_clusters as usize)
}

/// `count` deterministic area-stratified points on the faces of `mesh` (see the module
/// docs). A mesh without faces or area yields the positions of `fallback` vertices.
/// `face_area`, when given, holds the area of every face (as [`Mesh::face_area`] computes
/// it), so the faces need not be visited twice.
pub fn surface_samples(
    mesh: &Mesh,
    count: usize,
    fallback: &[u32],
    face_area: Option<&[f64]>,
) -> Vec<[f32; 3]> {
    use rayon::prelude::*;
    // Areas in parallel (each face on its own), summed in face order: the same total on
    // any thread count.
    let computed: Vec<f64>;
    let area = match face_area {
        Some(a) if a.len() == mesh.faces.len() => a,
        _ => {
            computed = mesh.faces.par_iter().map(|f| mesh.face_area(f)).collect();
            &computed
        }
    };
    let total: f64 = area.iter().sum();
    if total.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) || count == 0 {
        return fallback
            .iter()
            .map(|&v| mesh.positions[v as usize])
            .collect();
    }
    // R2 sequence (Roberts): alpha = (1/g, 1/g²), g the plastic number.
    const G: f64 = 1.324_717_957_244_746;
    const A1: f64 = 1.0 / G;
    const A2: f64 = 1.0 / (G * G);
    let rho = count as f64 / total;
    let mut out = Vec::with_capacity(count + 1);
    let mut carry = 0.0f64;
    for (f, &a) in mesh.faces.iter().zip(area) {
        let want = carry + a * rho;
        let n = want.floor();
        carry = want - n;
        let n = n as usize;
        if n == 0 {
            continue;
        }
        let [p0, p1, p2] = f.map(|v| {
            let p = mesh.positions[v as usize];
            [p[0] as f64, p[1] as f64, p[2] as f64]
        });
        for j in 0..n {
            let k = (j + 1) as f64;
            let mut u = (0.5 + k * A1).fract();
            let mut v = (0.5 + k * A2).fract();
            if u + v > 1.0 {
                u = 1.0 - u;
                v = 1.0 - v;
            }
            let mut q = [0f32; 3];
            for c in 0..3 {
                q[c] = (p0[c] + u * (p1[c] - p0[c]) + v * (p2[c] - p0[c])) as f32;
            }
            out.push(q);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn random_subset_is_distinct_seeded_and_clamped() {
        let from: Vec<u32> = (0..100).collect();
        let a = random_subset(&from, 30, 7);
        let b = random_subset(&from, 30, 7);
        assert_eq!(a, b);
        let mut s = a.clone();
        s.sort_unstable();
        s.dedup();
        assert_eq!(s.len(), 30);
        assert_ne!(a, random_subset(&from, 30, 8));
        assert_eq!(random_subset(&from, 500, 1).len(), 100);
    }

    /// The regions of a sequential FIFO breadth-first search (seeds queued in draw order,
    /// then every unreached candidate, in order, floods its component): what
    /// `grow_regions` must reproduce.
    fn fifo_regions(mesh: &Mesh, seeds: &[u32], candidates: &[u32]) -> Vec<u32> {
        let n = mesh.positions.len();
        let mut adj = vec![Vec::new(); n];
        for f in &mesh.faces {
            for j in 0..3 {
                adj[f[j] as usize].push(f[(j + 1) % 3]);
                adj[f[j] as usize].push(f[(j + 2) % 3]);
            }
        }
        let mut cluster = vec![u32::MAX; n];
        let mut next = 0;
        let mut queue = std::collections::VecDeque::new();
        let flood = |queue: &mut std::collections::VecDeque<u32>, cluster: &mut Vec<u32>| {
            while let Some(v) = queue.pop_front() {
                for &u in &adj[v as usize] {
                    if cluster[u as usize] == u32::MAX {
                        cluster[u as usize] = cluster[v as usize];
                        queue.push_back(u);
                    }
                }
            }
        };
        for &s in seeds {
            if cluster[s as usize] == u32::MAX {
                cluster[s as usize] = next;
                next += 1;
                queue.push_back(s);
            }
        }
        flood(&mut queue, &mut cluster);
        for &v in candidates {
            if cluster[v as usize] == u32::MAX {
                cluster[v as usize] = next;
                next += 1;
                queue.push_back(v);
                flood(&mut queue, &mut cluster);
            }
        }
        cluster
    }

    #[test]
    fn regions_equal_a_fifo_search() {
        // A sphere, a second small sphere without seeds in some draws, and an
        // isolated vertex; vertices renumbered at random so ties are everywhere.
        let (a, b) = (sphere(30), sphere(8));
        let mut pos = a.positions.clone();
        pos.extend(b.positions.iter().map(|p| [p[0] + 5.0, p[1], p[2]]));
        pos.push([9.0, 9.0, 9.0]);
        let off = a.positions.len() as u32;
        let mut faces = a.faces.clone();
        faces.extend(b.faces.iter().map(|f| f.map(|v| v + off)));
        let n = pos.len() as u32;
        let mut perm: Vec<u32> = (0..n).collect();
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        for i in (1..perm.len()).rev() {
            perm.swap(i, below(&mut rng, i + 1));
        }
        let mut shuffled = vec![[0.0f32; 3]; pos.len()];
        for (v, p) in pos.iter().enumerate() {
            shuffled[perm[v] as usize] = *p;
        }
        let faces: Vec<[u32; 3]> = faces.iter().map(|f| f.map(|v| perm[v as usize])).collect();
        let m = Mesh::from_triangles(shuffled, faces);
        let mut cand: Vec<u32> = m.faces.iter().flatten().copied().collect();
        cand.sort_unstable();
        cand.dedup();
        for (k, seed) in [(1, 0), (7, 1), (40, 2), (300, 3), (cand.len(), 4)] {
            let seeds = random_subset(&cand, k, seed);
            let (got, count) = grow_regions(&m, m.positions.len(), &seeds, &cand);
            let want = fifo_regions(&m, &seeds, &cand);
            assert_eq!(got, want, "{k} seeds");
            let distinct: std::collections::HashSet<u32> =
                got.iter().copied().filter(|&c| c != u32::MAX).collect();
            assert_eq!(distinct.len(), count);
            assert_eq!(
                got[perm[n as usize - 1] as usize],
                u32::MAX,
                "isolated vertex"
            );
        }
        // A strip of 1 200 vertices grown from one end and from two points: over 254
        // rounds, so the round numbering wraps.
        let pos: Vec<[f32; 3]> = (0..1200)
            .map(|i| [(i / 2) as f32, (i % 2) as f32, 0.0])
            .collect();
        let faces: Vec<[u32; 3]> = (0..1198u32)
            .map(|i| {
                if i % 2 == 0 {
                    [i, i + 1, i + 2]
                } else {
                    [i + 1, i, i + 2]
                }
            })
            .collect();
        let m = Mesh::from_triangles(pos, faces);
        let cand: Vec<u32> = (0..1200).collect();
        for seeds in [vec![0u32], vec![1100, 3]] {
            let (got, count) = grow_regions(&m, 1200, &seeds, &cand);
            assert_eq!(got, fifo_regions(&m, &seeds, &cand), "strip from {seeds:?}");
            assert_eq!(count, seeds.len());
        }
    }

    /// A closed, finely tessellated unit sphere (latitude–longitude grid).
    fn sphere(rings: usize) -> Mesh {
        let mut pos = vec![[0.0, 0.0, 1.0]];
        for i in 1..rings {
            let th = std::f32::consts::PI * i as f32 / rings as f32;
            for j in 0..2 * rings {
                let ph = std::f32::consts::PI * j as f32 / rings as f32;
                pos.push([th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()]);
            }
        }
        pos.push([0.0, 0.0, -1.0]);
        let m = 2 * rings as u32;
        let at = |i: u32, j: u32| 1 + (i - 1) * m + j % m;
        let south = pos.len() as u32 - 1;
        let mut faces = Vec::new();
        for j in 0..m {
            faces.push([0, at(1, j), at(1, j + 1)]);
            faces.push([south, at(rings as u32 - 1, j + 1), at(rings as u32 - 1, j)]);
            for i in 1..rings as u32 - 1 {
                faces.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                faces.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
        Mesh::from_triangles(pos, faces)
    }

    #[test]
    fn clustering_gives_a_clean_proxy_of_input_vertices() {
        let m = sphere(60);
        let cand: Vec<u32> = (0..m.positions.len() as u32).collect();
        let Clustering {
            proxy,
            origin,
            face_area,
        } = cluster_vertices(&m, &cand, 500, 0);
        for (f, &a) in m.faces.iter().zip(&face_area) {
            assert_eq!(a, m.face_area(f));
        }
        // About the asked number of clusters (one correction of the cell size).
        assert!((250..=1000).contains(&origin.len()), "{}", origin.len());
        let mut o = origin.clone();
        o.sort_unstable();
        o.dedup();
        assert_eq!(o.len(), origin.len(), "a vertex represents two clusters");
        for (p, &v) in proxy.positions.iter().zip(&origin) {
            assert_eq!(*p, m.positions[v as usize]);
        }
        let mut seen = std::collections::HashSet::new();
        for f in &proxy.faces {
            assert!(f.iter().all(|&v| (v as usize) < origin.len()));
            assert!(f[0] != f[1] && f[1] != f[2] && f[0] != f[2]);
            let mut t = *f;
            t.sort_unstable();
            assert!(seen.insert(t), "duplicate face {f:?}");
        }
        // The proxy still wraps the sphere: its area is close to 4π.
        let area: f64 = proxy.faces.iter().map(|f| proxy.face_area(f)).sum();
        let want = 4.0 * std::f64::consts::PI;
        assert!((area / want - 1.0).abs() < 0.15, "area {area}");
        // The decimated cloud of the proxy: `ns` input vertices, about.
        let cloud = decimated_cloud(&m, &cand, 300, 1.5, 0).unwrap().vertices;
        assert!((280..=320).contains(&cloud.len()), "{}", cloud.len());
        assert!(cloud.windows(2).all(|w| w[0] < w[1]));
        assert!(cloud.iter().all(|v| origin.contains(v) || cand.contains(v)));
    }

    #[test]
    fn surface_samples_follow_area() {
        // Two triangles, areas 0.5 and 1.5: 100 samples split 25 / 75.
        let m = Mesh::from_triangles(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [10.0, 0.0, 0.0],
                [13.0, 0.0, 0.0],
                [10.0, 1.0, 0.0],
            ],
            vec![[0, 1, 2], [3, 4, 5]],
        );
        let s = surface_samples(&m, 100, &[], None);
        assert_eq!(s.len(), 100);
        let first = s.iter().filter(|p| p[0] < 5.0).count();
        assert_eq!(first, 25);
        for p in &s[..25] {
            assert!(p[0] >= 0.0 && p[1] >= 0.0 && p[0] + p[1] <= 1.0 + 1e-6);
        }
    }
}
