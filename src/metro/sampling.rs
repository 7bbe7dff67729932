//! Deterministic Metro sampling of a triangle surface.
//!
//! Reference: P. Cignoni, C. Rocchini, R. Scopigno, "Metro: measuring error on
//! simplified surfaces", Computer Graphics Forum 17(2), 1998; the sampler follows
//! `Sampling::Hausdorff` in vcglib `apps/metro/sampling.h` (Metro 4.07 defaults: vertex,
//! edge and "similar triangles" face sampling).
//!
//! Outline, for a target of `T` samples on a surface of area `A`:
//! 1. **Vertices**: every referenced (welded) vertex, in index order: `V` samples.
//! 2. **Edges**: if `T > V`, `T ← T − V` and the density is `ρ = T / A`. Every unique
//!    edge, in lexicographic order of its (smaller, larger) vertex index, gets
//!    `n = ⌊carry + len·√ρ⌋` equally spaced interior points (`carry` keeps the
//!    fractional rest from edge to edge).
//! 3. **Faces**: Metro then subtracts the *total* sample count so far (vertex samples
//!    included, so they count twice): `T ← T − (V + E)` when positive, else no face
//!    samples; `ρ = T / A`. Each face, in order, asks for `n = ⌊carry + area·ρ⌋`
//!    samples and receives the interior nodes of a lattice of
//!    `k = ⌊(√(1 + 8n) + 5) / 2⌋` points per side, spanned from its first corner:
//!    `v0 + i·(v1 − v0)/(k − 1) + j·(v2 − v0)/(k − 1)` for `i, j ≥ 1`, `i + j ≤ k − 2`,
//!    i.e. `(k − 3)(k − 2)/2` points; `carry` is reduced by the points placed.
//!
//! Metro's per-length edge density is `√ρ` only when face sampling is on (`ρ`
//! otherwise); this is kept.
//!
//! **Stratified face samples** ([`FaceSampling::Stratified`]) replace step 3's lattices
//! with vcglib's `SurfaceSampling::StratifiedMontecarlo`
//! (`vcg/complex/algorithms/point_sampling.h`): each face, in order, gets
//! `n = ⌊carry + area·ρ⌋` points (`carry` keeps the rest), each a uniformly random
//! point of the face drawn with the parallelogram-folding trick (two uniform numbers
//! u, v; if u + v > 1 both are reflected, 1 − u and 1 − v; the point is
//! `v0 + u·(v1 − v0) + v·(v2 − v0)`). The random numbers of face `f` come from a
//! SplitMix64 stream seeded by the seed and `f` alone, so the samples do not depend on
//! chunking or threads. The faces that received samples are then visited in Morton
//! (Z-curve) order of their centroids, so consecutive samples are close in space and
//! each closest-point query starts from a good hint (files often store faces in no
//! spatial order); this changes the order of the samples, not the samples. Unlike the lattice (interior nodes only, a face centroid for a
//! one-sample face) this sample set is unbiased for the area averages (mean, RMS) at
//! any density. The samples are not stored: a [`Plan`] records per element
//! how many samples it gets, and the points are generated again chunk by chunk. Chunks
//! are a fixed partition of the element sequence (about [`CHUNK_SAMPLES`] samples
//! each), independent of the number of threads.

use super::bvh::{sub, V3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Samples per work chunk (a whole element is never split).
pub(crate) const CHUNK_SAMPLES: u64 = 1024;

/// Which kinds of samples to take (Metro's `-v`, `-e`, `-f` switches turn them off).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Sampling {
    /// Every referenced vertex. Default true.
    pub vertices: bool,
    /// Equally spaced points on every edge. Default true.
    pub edges: bool,
    /// Similar-triangle lattices on every face. Default true.
    pub faces: bool,
}

impl Default for Sampling {
    fn default() -> Sampling {
        Sampling {
            vertices: true,
            edges: true,
            faces: true,
        }
    }
}

/// How face samples are placed (the third sampling stage).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaceSampling {
    /// Metro's similar-triangle lattices (the default, as Metro).
    #[default]
    Lattice,
    /// vcglib's stratified Monte Carlo: per-face counts by area, uniformly random
    /// points within each face from a seeded stream (module docs).
    Stratified {
        /// Seed of the per-face random streams.
        seed: u64,
    },
}

/// How many samples of each kind were taken.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SampleCounts {
    /// Vertex samples.
    pub vertex: u64,
    /// Edge samples.
    pub edge: u64,
    /// Face samples.
    pub face: u64,
}

impl SampleCounts {
    /// All samples.
    pub fn total(&self) -> u64 {
        self.vertex + self.edge + self.face
    }
}

/// A mesh surface prepared for sampling and queries: f64 positions and faces on weld
/// ids (seam copies are one vertex).
#[derive(Debug, Clone)]
pub(crate) struct Surface {
    pub(crate) positions: Vec<V3>,
    pub(crate) faces: Vec<[u32; 3]>,
    pub(crate) area: f64,
}

impl Surface {
    /// The caller has validated the mesh (indices and weld ids in range).
    pub(crate) fn new(mesh: &crate::Mesh) -> Surface {
        let positions: Vec<V3> = mesh
            .positions
            .iter()
            .map(|p| [p[0] as f64, p[1] as f64, p[2] as f64])
            .collect();
        let faces = mesh.welded_faces();
        let mut s = Surface {
            positions,
            faces,
            area: 0.0,
        };
        s.area = (0..s.faces.len()).map(|f| s.face_area(f)).sum();
        s
    }

    #[inline]
    pub(crate) fn corners(&self, f: usize) -> [V3; 3] {
        self.faces[f].map(|v| self.positions[v as usize])
    }

    pub(crate) fn face_area(&self, f: usize) -> f64 {
        let [a, b, c] = self.corners(f);
        let (u, v) = (sub(b, a), sub(c, a));
        let n = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt()
    }
}

/// One element's share of the samples.
#[derive(Debug, Clone, Copy)]
enum Item {
    /// A vertex sample.
    Vertex(u32),
    /// `n` interior points of the edge from the first to the second vertex.
    Edge(u32, u32, u32),
    /// The interior lattice nodes of face `f` with `k` points per side.
    Face(u32, u32),
    /// `n` uniformly random points of face `f` (stratified Monte Carlo).
    Random(u32, u32),
}

impl Item {
    fn count(&self) -> u64 {
        match *self {
            Item::Vertex(_) => 1,
            Item::Edge(_, _, n) => n as u64,
            Item::Face(_, k) => lattice_count(k),
            Item::Random(_, n) => n as u64,
        }
    }
}

/// Interior nodes of a similar-triangle lattice with `k` points per side.
fn lattice_count(k: u32) -> u64 {
    let k = k as u64;
    if k < 4 {
        0
    } else {
        (k - 3) * (k - 2) / 2
    }
}

/// Lattice size Metro uses for `n` requested face samples.
fn lattice_side(n: u64) -> u32 {
    (((1.0 + 8.0 * n as f64).sqrt() + 5.0) / 2.0) as u32
}

/// The sampling of one surface: what each element gets, in Metro's order.
#[derive(Debug, Clone)]
pub(crate) struct Plan {
    items: Vec<Item>,
    /// Item index where each chunk starts (plus the end).
    chunk_starts: Vec<usize>,
    pub(crate) counts: SampleCounts,
    /// Seed of the stratified face samples (unused for lattices).
    seed: u64,
}

impl Plan {
    pub(crate) fn new(
        s: &Surface,
        target: u64,
        sampling: Sampling,
        face_sampling: FaceSampling,
    ) -> Plan {
        let mut items = Vec::new();
        let mut counts = SampleCounts::default();
        if sampling.vertices {
            let mut used = vec![false; s.positions.len()];
            for f in &s.faces {
                for &v in f {
                    used[v as usize] = true;
                }
            }
            for (v, _) in used.iter().enumerate().filter(|(_, &u)| u) {
                items.push(Item::Vertex(v as u32));
            }
            counts.vertex = items.len() as u64;
        }
        let mut target = target;
        if target > counts.vertex {
            target -= counts.vertex;
            if sampling.edges {
                let per_area = target as f64 / s.area;
                let per_length = if sampling.faces {
                    per_area.sqrt()
                } else {
                    per_area
                };
                let mut edges: Vec<(u32, u32)> = Vec::with_capacity(3 * s.faces.len());
                for f in &s.faces {
                    for k in 0..3 {
                        let (a, b) = (f[k], f[(k + 1) % 3]);
                        edges.push((a.min(b), a.max(b)));
                    }
                }
                edges.par_sort_unstable();
                edges.dedup();
                let mut carry = 0.0f64;
                for (a, b) in edges {
                    let d = sub(s.positions[b as usize], s.positions[a as usize]);
                    let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                    carry += len * per_length;
                    let n = carry as u64;
                    carry -= n as f64;
                    if n > 0 {
                        items.push(Item::Edge(a, b, n.min(u32::MAX as u64) as u32));
                        counts.edge += n;
                    }
                }
                let so_far = counts.vertex + counts.edge;
                target = target.saturating_sub(so_far);
            }
            if sampling.faces && target > 0 {
                let per_area = target as f64 / s.area;
                let mut carry = 0.0f64;
                let stratified = matches!(face_sampling, FaceSampling::Stratified { .. });
                for f in 0..s.faces.len() {
                    carry += s.face_area(f) * per_area;
                    let n = carry as u64;
                    if stratified {
                        carry -= n as f64;
                        if n > 0 {
                            let n = n.min(u32::MAX as u64);
                            items.push(Item::Random(f as u32, n as u32));
                            counts.face += n;
                        }
                    } else if n > 0 {
                        let k = lattice_side(n);
                        let m = lattice_count(k);
                        carry -= m as f64;
                        if m > 0 {
                            items.push(Item::Face(f as u32, k));
                            counts.face += m;
                        }
                    }
                }
            }
        }
        if matches!(face_sampling, FaceSampling::Stratified { .. }) {
            let first = items
                .iter()
                .position(|it| matches!(it, Item::Random(..)))
                .unwrap_or(items.len());
            morton_order(s, &mut items[first..]);
        }
        let mut chunk_starts = vec![0];
        let mut in_chunk = 0u64;
        for (i, it) in items.iter().enumerate() {
            in_chunk += it.count();
            if in_chunk >= CHUNK_SAMPLES {
                chunk_starts.push(i + 1);
                in_chunk = 0;
            }
        }
        if *chunk_starts.last().expect("starts with 0") != items.len() {
            chunk_starts.push(items.len());
        }
        let seed = match face_sampling {
            FaceSampling::Stratified { seed } => seed,
            FaceSampling::Lattice => 0,
        };
        Plan {
            items,
            chunk_starts,
            counts,
            seed,
        }
    }

    /// Number of work chunks.
    pub(crate) fn chunk_count(&self) -> usize {
        self.chunk_starts.len() - 1
    }

    /// Calls `emit` with every sample of chunk `c`, in order.
    pub(crate) fn for_each_in_chunk(&self, s: &Surface, c: usize, mut emit: impl FnMut(V3)) {
        let items = &self.items[self.chunk_starts[c]..self.chunk_starts[c + 1]];
        for it in items {
            match *it {
                Item::Vertex(v) => emit(s.positions[v as usize]),
                Item::Edge(a, b, n) => {
                    let (v0, v1) = (s.positions[a as usize], s.positions[b as usize]);
                    let steps = n as f64 + 1.0;
                    let e = sub(v1, v0).map(|x| x / steps);
                    for i in 1..=n {
                        let t = i as f64;
                        emit([v0[0] + e[0] * t, v0[1] + e[1] * t, v0[2] + e[2] * t]);
                    }
                }
                Item::Face(f, k) => {
                    let [v0, v1, v2] = s.corners(f as usize);
                    let steps = k as f64 - 1.0;
                    let e1 = sub(v1, v0).map(|x| x / steps);
                    let e2 = sub(v2, v0).map(|x| x / steps);
                    for i in 1..k.saturating_sub(1) {
                        let fi = i as f64;
                        for j in 1..(k - 1 - i) {
                            let fj = j as f64;
                            emit([
                                v0[0] + (e1[0] * fi + e2[0] * fj),
                                v0[1] + (e1[1] * fi + e2[1] * fj),
                                v0[2] + (e1[2] * fi + e2[2] * fj),
                            ]);
                        }
                    }
                }
                Item::Random(f, n) => {
                    let [v0, v1, v2] = s.corners(f as usize);
                    let (e1, e2) = (sub(v1, v0), sub(v2, v0));
                    let mut rng = FaceStream::new(self.seed, f);
                    for _ in 0..n {
                        let (mut u, mut v) = (rng.next_f64(), rng.next_f64());
                        if u + v > 1.0 {
                            u = 1.0 - u;
                            v = 1.0 - v;
                        }
                        emit([
                            v0[0] + (e1[0] * u + e2[0] * v),
                            v0[1] + (e1[1] * u + e2[1] * v),
                            v0[2] + (e1[2] * u + e2[2] * v),
                        ]);
                    }
                }
            }
        }
    }

    /// All sample points, in order.
    pub(crate) fn points(&self, s: &Surface) -> Vec<V3> {
        let mut out = Vec::with_capacity(self.counts.total() as usize);
        for c in 0..self.chunk_count() {
            self.for_each_in_chunk(s, c, |p| out.push(p));
        }
        out
    }
}

/// Sorts face items by the Morton code of their face's centroid (ties by face
/// index), within the bounding box of the centroids.
fn morton_order(s: &Surface, items: &mut [Item]) {
    let face = |it: &Item| match *it {
        Item::Face(f, _) | Item::Random(f, _) => f,
        Item::Vertex(_) | Item::Edge(..) => unreachable!("only face items are ordered"),
    };
    let centroid = |f: u32| {
        let [a, b, c] = s.corners(f as usize);
        [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0)
    };
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for it in items.iter() {
        let c = centroid(face(it));
        for k in 0..3 {
            lo[k] = lo[k].min(c[k]);
            hi[k] = hi[k].max(c[k]);
        }
    }
    let scale: [f64; 3] = std::array::from_fn(|k| {
        if hi[k] > lo[k] {
            1048575.0 / (hi[k] - lo[k])
        } else {
            0.0
        }
    });
    let mut keyed: Vec<(u64, Item)> = items
        .iter()
        .map(|it| {
            let c = centroid(face(it));
            let q = [0, 1, 2].map(|k| ((c[k] - lo[k]) * scale[k]).clamp(0.0, 1048575.0) as u64);
            (spread(q[0]) | spread(q[1]) << 1 | spread(q[2]) << 2, *it)
        })
        .collect();
    keyed.sort_unstable_by_key(|&(m, it)| (m, face(&it)));
    for (dst, (_, it)) in items.iter_mut().zip(keyed) {
        *dst = it;
    }
}

/// The low 20 bits of `x` spread to every third bit.
fn spread(x: u64) -> u64 {
    let mut x = x & 0xF_FFFF;
    x = (x | x << 32) & 0x001F_0000_0000_FFFF;
    x = (x | x << 16) & 0x001F_0000_FF00_00FF;
    x = (x | x << 8) & 0x100F_00F0_0F00_F00F;
    x = (x | x << 4) & 0x10C3_0C30_C30C_30C3;
    x = (x | x << 2) & 0x1249_2492_4924_9249;
    x
}

/// SplitMix64 (Steele, Lea, Flood, OOPSLA 2014) started from a mix of the seed and a
/// face index: one independent, platform-independent stream per face.
struct FaceStream(u64);

impl FaceStream {
    fn new(seed: u64, face: u32) -> FaceStream {
        let mut s = FaceStream(seed ^ (face as u64).wrapping_mul(0xD1B5_4A32_D192_ED03));
        s.0 = s.next_u64();
        s
    }

    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1) with 53 random bits.
    fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Mesh;

    fn right_triangle() -> Surface {
        Surface::new(&Mesh::from_triangles(
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            vec![[0, 1, 2]],
        ))
    }

    #[test]
    fn morton_bits_interleave() {
        assert_eq!(spread(0b1), 0b1);
        assert_eq!(spread(0b101), 0b1_000_001);
        assert_eq!(spread(0xF_FFFF).count_ones(), 20);
        // x, y, z bits land in positions 3i, 3i + 1, 3i + 2.
        assert_eq!(spread(1) | spread(1) << 1 | spread(1) << 2, 0b111);
    }

    #[test]
    fn stratified_counts_follow_the_area() {
        // One triangle of area 1/2: all samples go to it, each inside it.
        let s = right_triangle();
        let only_faces = Sampling {
            vertices: false,
            edges: false,
            faces: true,
        };
        let plan = Plan::new(&s, 100, only_faces, FaceSampling::Stratified { seed: 4 });
        assert_eq!(
            plan.counts,
            SampleCounts {
                vertex: 0,
                edge: 0,
                face: 100
            }
        );
        for p in plan.points(&s) {
            assert!(p[0] >= 0.0 && p[1] >= 0.0 && p[0] + p[1] <= 1.0 && p[2] == 0.0);
        }
    }

    #[test]
    fn lattice_sizes_follow_metro() {
        // k = ⌊(√(1+8n)+5)/2⌋ and (k−3)(k−2)/2 interior nodes.
        assert_eq!(lattice_side(1), 4);
        assert_eq!(lattice_count(4), 1);
        assert_eq!(lattice_side(2), 4); // √17 ≈ 4.12 → 4.56
        assert_eq!(lattice_side(3), 5);
        assert_eq!(lattice_count(5), 3);
        assert_eq!(lattice_side(13), 7); // √105 ≈ 10.25 → 7.62
        assert_eq!(lattice_count(7), 10);
    }

    #[test]
    fn counts_on_one_triangle_worked_by_hand() {
        // Area 1/2, target 53. Vertices: 3, leaving 50, ρ = 100, √ρ = 10.
        // Edges in order (0,1) len 1 → 10, (0,2) len 1 → 10, (1,2) len √2 → 14 (carry
        // 0.142). Total so far 37; Metro's face target = 50 − 37 = 13, ρ = 26, the face
        // asks for 13 and gets a k = 7 lattice: 10 points.
        let s = right_triangle();
        let plan = Plan::new(&s, 53, Sampling::default(), FaceSampling::Lattice);
        assert_eq!(
            plan.counts,
            SampleCounts {
                vertex: 3,
                edge: 34,
                face: 10
            }
        );
        let pts = plan.points(&s);
        assert_eq!(pts.len(), 47);
        // Vertex samples first, then the edge (0,1) at x = 1/11 … 10/11.
        assert_eq!(
            &pts[..3],
            &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
        );
        assert!((pts[3][0] - 1.0 / 11.0).abs() < 1e-15 && pts[3][1] == 0.0);
        // Face lattice step 1/6: first node (1/6, 1/6), all strictly inside.
        let face = &pts[37..];
        assert!((face[0][0] - 1.0 / 6.0).abs() < 1e-15 && (face[0][1] - 1.0 / 6.0).abs() < 1e-15);
        for p in face {
            assert!(p[0] > 0.0 && p[1] > 0.0 && p[0] + p[1] < 1.0 - 1e-9);
        }
    }

    #[test]
    fn a_target_below_the_vertex_count_gives_vertex_samples_only() {
        let s = right_triangle();
        let plan = Plan::new(&s, 2, Sampling::default(), FaceSampling::Lattice);
        assert_eq!(plan.counts.total(), 3);
        assert_eq!(plan.counts.vertex, 3);
    }

    #[test]
    fn chunks_cover_all_samples_once() {
        let s = right_triangle();
        let plan = Plan::new(&s, 100_000, Sampling::default(), FaceSampling::Lattice);
        assert!(plan.chunk_count() >= 1);
        assert_eq!(plan.points(&s).len() as u64, plan.counts.total());
        // About the target: Metro loses roughly V samples to the double subtraction.
        let t = plan.counts.total();
        assert!(t > 99_000 && t <= 100_000, "{t}");
    }
}
