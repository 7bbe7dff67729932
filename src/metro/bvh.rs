//! Bounding-volume hierarchy over triangles with exact closest-point queries in f64.
//!
//! References:
//! - Closest point on a triangle: C. Ericson, *Real-Time Collision Detection*, Morgan
//!   Kaufmann 2005, §5.1.5 ("region" method: classify the query point against the
//!   Voronoi regions of the three vertices, three edges and the face using dot products).
//! - Build: binned surface-area heuristic, I. Wald, "On fast construction of SAH-based
//!   bounding volume hierarchies", IEEE Symposium on Interactive Ray Tracing 2007.
//!
//! Outline:
//! 1. Build: each node's triangles are binned by centroid into [`BINS`] slabs along each
//!    axis; the split with the lowest SAH cost becomes two children, until a node has at
//!    most [`LEAF_SIZE`] triangles or no split beats keeping the leaf. Triangles are
//!    stored in leaf order, with `a`, `b − a`, `c − a` and three dot products
//!    precomputed, so a point test costs two dot products plus the region logic.
//! 2. Query: depth-first, nearer child first; a node is skipped when its box is not
//!    closer than the best triangle found so far. The caller may pass a hint (the
//!    triangle that was closest to the previous, nearby sample); its exact distance is
//!    a valid upper bound that prunes most of the tree from the start.
//!
//! A cheaper build for trees that serve few queries ([`Bvh::new_morton`]): triangles
//! sorted by the Morton code of their box centres, each node split where the highest
//! differing bit of its range's codes changes (the radix tree of T. Karras, "Maximizing
//! parallelism in the construction of BVHs, octrees, and k-d trees", HPG 2012, built
//! top-down), boxes filled in bottom-up. The queries are the same and exact on either
//! tree; only their speed differs.
//!
//! Zero-area triangles are handled exactly as the union of their three edges.

/// A point or vector in f64.
pub use crate::geom::V3;
use crate::geom::{add_scaled, cross};
pub(crate) use crate::geom::{dist2, dot, sub};

/// Triangles per leaf at most, unless they cannot be separated.
const LEAF_SIZE: usize = 4;
/// Largest leaf kept when the SAH finds no useful split.
const MAX_LEAF: usize = 16;
/// Centroid bins per axis in the SAH build.
const BINS: usize = 16;

/// Which Voronoi region of a triangle the closest point lies in (vertex indices 0, 1, 2
/// stand for a, b, c).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Feature {
    /// A corner of the triangle.
    Vertex(u8),
    /// The interior of an edge, given by its two corners in ascending order.
    Edge(u8, u8),
    /// The interior of the face.
    Face,
}

/// The closest point of triangle `(a, b, c)` to `p`, and the feature it lies on.
///
/// Exact up to f64 rounding. A zero-area triangle is treated as the union of its edges.
pub fn closest_point_on_triangle(p: V3, a: V3, b: V3, c: V3) -> (V3, Feature) {
    Tri::new(a, b, c).closest(p)
}

/// A triangle prepared for point queries.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Tri {
    a: V3,
    ab: V3,
    ac: V3,
    /// |ab|², ab·ac, |ac|².
    abab: f64,
    abac: f64,
    acac: f64,
    /// Zero area (within rounding): handled as three segments.
    degenerate: bool,
}

impl Tri {
    pub(crate) fn new(a: V3, b: V3, c: V3) -> Tri {
        let ab = sub(b, a);
        let ac = sub(c, a);
        let (abab, abac, acac) = (dot(ab, ab), dot(ab, ac), dot(ac, ac));
        let n = cross(ab, ac);
        // |ab × ac|² = |ab|²|ac|² − (ab·ac)², the denominator of the face region. A
        // relative threshold keeps the barycentric division well conditioned.
        let nn = dot(n, n);
        let threshold = 1e-24 * abab * acac;
        let degenerate = nn <= threshold || nn.is_nan();
        Tri {
            a,
            ab,
            ac,
            abab,
            abac,
            acac,
            degenerate,
        }
    }

    /// Ericson's region method with the dot products of b − p and c − p derived from
    /// those of a − p and the precomputed edge products.
    #[inline]
    pub(crate) fn closest(&self, p: V3) -> (V3, Feature) {
        if self.degenerate {
            return self.closest_degenerate(p);
        }
        let (a, ab, ac) = (self.a, self.ab, self.ac);
        let ap = sub(p, a);
        let d1 = dot(ab, ap);
        let d2 = dot(ac, ap);
        if d1 <= 0.0 && d2 <= 0.0 {
            return (a, Feature::Vertex(0));
        }
        // bp = ap − ab, cp = ap − ac.
        let d3 = d1 - self.abab;
        let d4 = d2 - self.abac;
        if d3 >= 0.0 && d4 <= d3 {
            return (add_scaled(a, 1.0, ab), Feature::Vertex(1));
        }
        let vc = d1 * d4 - d3 * d2;
        if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
            let v = d1 / (d1 - d3);
            return (add_scaled(a, v, ab), Feature::Edge(0, 1));
        }
        let d5 = d1 - self.abac;
        let d6 = d2 - self.acac;
        if d6 >= 0.0 && d5 <= d6 {
            return (add_scaled(a, 1.0, ac), Feature::Vertex(2));
        }
        let vb = d5 * d2 - d1 * d6;
        if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
            let w = d2 / (d2 - d6);
            return (add_scaled(a, w, ac), Feature::Edge(0, 2));
        }
        let va = d3 * d6 - d5 * d4;
        if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
            let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
            let b = add_scaled(a, 1.0, ab);
            return (add_scaled(b, w, sub(ac, ab)), Feature::Edge(1, 2));
        }
        let denom = va + vb + vc;
        let v = vb / denom;
        let w = vc / denom;
        (add_scaled(add_scaled(a, v, ab), w, ac), Feature::Face)
    }

    fn closest_degenerate(&self, p: V3) -> (V3, Feature) {
        let a = self.a;
        let b = add_scaled(a, 1.0, self.ab);
        let c = add_scaled(a, 1.0, self.ac);
        let mut best = (a, Feature::Vertex(0));
        let mut best_d = f64::INFINITY;
        for (u, v, iu, iv) in [(a, b, 0u8, 1u8), (a, c, 0, 2), (b, c, 1, 2)] {
            let (q, f) = closest_on_segment(p, u, v, iu, iv);
            let d = dist2(p, q);
            if d < best_d {
                best_d = d;
                best = (q, f);
            }
        }
        best
    }

    /// Squared distance from `p`.
    #[inline]
    pub(crate) fn dist2(&self, p: V3) -> f64 {
        dist2(p, self.closest(p).0)
    }

    fn bounds(&self) -> (V3, V3) {
        let b = add_scaled(self.a, 1.0, self.ab);
        let c = add_scaled(self.a, 1.0, self.ac);
        let mut lo = self.a;
        let mut hi = self.a;
        for q in [b, c] {
            for k in 0..3 {
                lo[k] = lo[k].min(q[k]);
                hi[k] = hi[k].max(q[k]);
            }
        }
        (lo, hi)
    }
}

fn closest_on_segment(p: V3, u: V3, v: V3, iu: u8, iv: u8) -> (V3, Feature) {
    let d = sub(v, u);
    let dd = dot(d, d);
    if dd == 0.0 {
        return (u, Feature::Vertex(iu));
    }
    let t = dot(sub(p, u), d) / dd;
    if t <= 0.0 {
        (u, Feature::Vertex(iu))
    } else if t >= 1.0 {
        (v, Feature::Vertex(iv))
    } else {
        (add_scaled(u, t, d), Feature::Edge(iu, iv))
    }
}

/// A triangle's box and centroid during the build.
#[derive(Debug, Clone, Copy)]
struct Prim {
    lo: V3,
    hi: V3,
    c: V3,
    id: u32,
}

/// Boxes are stored in f32, rounded outwards, so a node is 32 bytes; the box
/// distance stays a lower bound of the distance to every triangle inside.
#[derive(Debug, Clone, Copy)]
struct Node {
    lo: [f32; 3],
    hi: [f32; 3],
    /// Leaf: first triangle; inner: index of the left child (the right one follows it).
    start: u32,
    /// Number of triangles; 0 marks an inner node.
    count: u32,
}

impl Node {
    const EMPTY: Node = Node {
        lo: [f32::INFINITY; 3],
        hi: [f32::NEG_INFINITY; 3],
        start: 0,
        count: 0,
    };
}

/// The largest f32 ≤ each coordinate.
fn round_down(v: V3) -> [f32; 3] {
    v.map(|x| {
        let f = x as f32;
        if f as f64 > x {
            next_toward_neg_inf(f)
        } else {
            f
        }
    })
}

/// The smallest f32 ≥ each coordinate.
fn round_up(v: V3) -> [f32; 3] {
    v.map(|x| {
        let f = x as f32;
        if (f as f64) < x {
            -next_toward_neg_inf(-f)
        } else {
            f
        }
    })
}

/// The next f32 below a finite `f`.
fn next_toward_neg_inf(f: f32) -> f32 {
    if f == 0.0 {
        -f32::from_bits(1)
    } else if f > 0.0 {
        f32::from_bits(f.to_bits() - 1)
    } else {
        f32::from_bits(f.to_bits() + 1)
    }
}

#[inline]
fn box_dist2(p: V3, lo: [f32; 3], hi: [f32; 3]) -> f64 {
    let mut d = 0.0;
    for k in 0..3 {
        let (l, h) = (lo[k] as f64, hi[k] as f64);
        let e = if p[k] < l {
            l - p[k]
        } else if p[k] > h {
            p[k] - h
        } else {
            0.0
        };
        d += e * e;
    }
    d
}

fn half_area(lo: V3, hi: V3) -> f64 {
    let e = sub(hi, lo);
    if e[0] < 0.0 {
        return 0.0;
    }
    e[0] * e[1] + e[1] * e[2] + e[2] * e[0]
}

const EMPTY_LO: V3 = [f64::INFINITY; 3];
const EMPTY_HI: V3 = [f64::NEG_INFINITY; 3];

/// Grows the box (lo, hi) by (blo, bhi). Plain comparisons (the coordinates are
/// finite; an empty box is ±∞) compile to branch-free min/max, unlike `f64::min`.
#[inline]
fn grow(lo: &mut V3, hi: &mut V3, blo: V3, bhi: V3) {
    for k in 0..3 {
        lo[k] = if blo[k] < lo[k] { blo[k] } else { lo[k] };
        hi[k] = if bhi[k] > hi[k] { bhi[k] } else { hi[k] };
    }
}

/// The closest triangle found by a query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Squared distance to the closest point.
    pub dist2: f64,
    /// The triangle, as an index into the slice the tree was built from.
    pub face: u32,
    /// Internal (leaf-order) index, usable as the next query's hint.
    pub slot: u32,
}

/// A BVH over a fixed set of triangles.
#[derive(Debug, Clone)]
pub struct Bvh {
    nodes: Vec<Node>,
    tris: Vec<Tri>,
    ids: Vec<u32>,
}

/// Reusable traversal stack for [`Bvh::closest`].
#[derive(Debug, Default)]
pub struct Scratch {
    stack: Vec<(u32, f64)>,
}

impl Bvh {
    /// Builds the tree over `triangles` (corner positions). An empty input gives an
    /// empty tree whose queries find nothing.
    pub fn new(triangles: &[[V3; 3]]) -> Bvh {
        let n = triangles.len();
        let tris: Vec<Tri> = triangles
            .iter()
            .map(|t| Tri::new(t[0], t[1], t[2]))
            .collect();
        // Build on a compact array that is partitioned in place, so every pass over a
        // node's triangles reads memory sequentially.
        let mut prims: Vec<Prim> = tris
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let (lo, hi) = t.bounds();
                Prim {
                    lo,
                    hi,
                    c: [
                        0.5 * (lo[0] + hi[0]),
                        0.5 * (lo[1] + hi[1]),
                        0.5 * (lo[2] + hi[2]),
                    ],
                    id: i as u32,
                }
            })
            .collect();
        let mut nodes = Vec::with_capacity(2 * n.div_ceil(LEAF_SIZE).max(1));
        nodes.push(Node::EMPTY);
        if n > 0 {
            let mut work = vec![(0usize, 0usize, n)];
            while let Some((ni, s, e)) = work.pop() {
                let (lo, hi, clo, chi) = range_bounds(&prims[s..e]);
                nodes[ni].lo = round_down(lo);
                nodes[ni].hi = round_up(hi);
                let count = e - s;
                let split = if count <= LEAF_SIZE {
                    None
                } else {
                    sah_split(&mut prims[s..e], clo, chi, lo, hi)
                };
                match split {
                    Some(m) => {
                        let left = nodes.len();
                        nodes[ni].start = left as u32;
                        nodes[ni].count = 0;
                        nodes.extend([Node::EMPTY; 2]);
                        work.push((left + 1, s + m, e));
                        work.push((left, s, s + m));
                    }
                    None => {
                        nodes[ni].start = s as u32;
                        nodes[ni].count = count as u32;
                    }
                }
            }
        }
        let ids: Vec<u32> = prims.iter().map(|p| p.id).collect();
        let ordered: Vec<Tri> = ids.iter().map(|&i| tris[i as usize]).collect();
        Bvh {
            nodes,
            tris: ordered,
            ids,
        }
    }

    /// Builds the tree by Morton order instead of the SAH (module docs): several times
    /// faster to build, somewhat slower to query; for a tree that answers about as many
    /// queries as it has triangles (a compared mesh in an LOD chain).
    pub fn new_morton(triangles: &[[V3; 3]]) -> Bvh {
        let n = triangles.len();
        let tris: Vec<Tri> = triangles
            .iter()
            .map(|t| Tri::new(t[0], t[1], t[2]))
            .collect();
        let bounds: Vec<(V3, V3)> = tris.iter().map(Tri::bounds).collect();
        let (mut lo, mut hi) = (EMPTY_LO, EMPTY_HI);
        for &(a, b) in &bounds {
            let c: V3 = std::array::from_fn(|k| 0.5 * (a[k] + b[k]));
            grow(&mut lo, &mut hi, c, c);
        }
        let scale: V3 = std::array::from_fn(|k| {
            if hi[k] > lo[k] {
                1_048_575.0 / (hi[k] - lo[k])
            } else {
                0.0
            }
        });
        let mut keyed: Vec<(u64, u32)> = bounds
            .iter()
            .enumerate()
            .map(|(i, &(a, b))| {
                let q: [u64; 3] = std::array::from_fn(|k| {
                    ((0.5 * (a[k] + b[k]) - lo[k]) * scale[k]).clamp(0.0, 1_048_575.0) as u64
                });
                (morton3(q), i as u32)
            })
            .collect();
        keyed.sort_unstable();
        let mut nodes = Vec::with_capacity(2 * n.div_ceil(LEAF_SIZE).max(1));
        nodes.push(Node::EMPTY);
        if n > 0 {
            let mut work = vec![(0usize, 0usize, n)];
            while let Some((ni, s, e)) = work.pop() {
                if e - s <= LEAF_SIZE {
                    nodes[ni].start = s as u32;
                    nodes[ni].count = (e - s) as u32;
                    continue;
                }
                let (first, last) = (keyed[s].0, keyed[e - 1].0);
                let m = if first == last {
                    (s + e) / 2
                } else {
                    // First index whose code has the highest differing bit set.
                    let bit = 63 - (first ^ last).leading_zeros();
                    let prefix = first >> bit;
                    s + keyed[s..e].partition_point(|&(c, _)| c >> bit == prefix)
                };
                let left = nodes.len();
                nodes[ni].start = left as u32;
                nodes[ni].count = 0;
                nodes.extend([Node::EMPTY; 2]);
                work.push((left + 1, m, e));
                work.push((left, s, m));
            }
            // Children come after their parent: fill the boxes from the back.
            for ni in (0..nodes.len()).rev() {
                let node = nodes[ni];
                let (mut blo, mut bhi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
                let mut add = |l: [f32; 3], h: [f32; 3]| {
                    for k in 0..3 {
                        blo[k] = if l[k] < blo[k] { l[k] } else { blo[k] };
                        bhi[k] = if h[k] > bhi[k] { h[k] } else { bhi[k] };
                    }
                };
                if node.count > 0 {
                    let s = node.start as usize;
                    for &(_, id) in &keyed[s..s + node.count as usize] {
                        let (l, h) = bounds[id as usize];
                        add(round_down(l), round_up(h));
                    }
                } else {
                    let l = node.start as usize;
                    add(nodes[l].lo, nodes[l].hi);
                    add(nodes[l + 1].lo, nodes[l + 1].hi);
                }
                nodes[ni].lo = blo;
                nodes[ni].hi = bhi;
            }
        }
        let ids: Vec<u32> = keyed.iter().map(|&(_, id)| id).collect();
        let ordered: Vec<Tri> = ids.iter().map(|&i| tris[i as usize]).collect();
        Bvh {
            nodes,
            tris: ordered,
            ids,
        }
    }

    /// Whether the tree holds no triangle.
    #[cfg(test)]
    pub fn is_empty(&self) -> bool {
        self.tris.is_empty()
    }

    /// The closest triangle to `p`. `hint` is a leaf-order slot from an earlier
    /// [`Hit`] (e.g. of the previous sample) used as the first guess; the result does
    /// not depend on it except for the choice among exactly tied triangles.
    pub fn closest(&self, p: V3, hint: Option<u32>, scratch: &mut Scratch) -> Option<Hit> {
        if self.tris.is_empty() {
            return None;
        }
        let mut best = Hit {
            dist2: f64::INFINITY,
            face: u32::MAX,
            slot: u32::MAX,
        };
        if let Some(h) = hint.filter(|&h| (h as usize) < self.tris.len()) {
            best.dist2 = self.tris[h as usize].dist2(p);
            best.slot = h;
        }
        let stack = &mut scratch.stack;
        stack.clear();
        let root = &self.nodes[0];
        let d = box_dist2(p, root.lo, root.hi);
        if d < best.dist2 {
            stack.push((0, d));
        }
        while let Some((ni, d)) = stack.pop() {
            if d >= best.dist2 {
                continue;
            }
            let node = self.nodes[ni as usize];
            if node.count > 0 {
                let s = node.start as usize;
                for (k, t) in self.tris[s..s + node.count as usize].iter().enumerate() {
                    let d2 = t.dist2(p);
                    if d2 < best.dist2 {
                        best.dist2 = d2;
                        best.slot = (s + k) as u32;
                    }
                }
            } else {
                let l = node.start;
                let (ln, rn) = (&self.nodes[l as usize], &self.nodes[l as usize + 1]);
                let dl = box_dist2(p, ln.lo, ln.hi);
                let dr = box_dist2(p, rn.lo, rn.hi);
                let (near, dn, far, df) = if dl <= dr {
                    (l, dl, l + 1, dr)
                } else {
                    (l + 1, dr, l, dl)
                };
                if df < best.dist2 {
                    stack.push((far, df));
                }
                if dn < best.dist2 {
                    stack.push((near, dn));
                }
            }
        }
        best.face = self.ids[best.slot as usize];
        Some(best)
    }
}

/// Interleaves the low 20 bits of three coordinates (x in bit 0, y in 1, z in 2, …).
fn morton3(q: [u64; 3]) -> u64 {
    let spread = |x: u64| {
        let mut x = x & 0xF_FFFF;
        x = (x | x << 32) & 0x001F_0000_0000_FFFF;
        x = (x | x << 16) & 0x001F_0000_FF00_00FF;
        x = (x | x << 8) & 0x100F_00F0_0F00_F00F;
        x = (x | x << 4) & 0x10C3_0C30_C30C_30C3;
        (x | x << 2) & 0x1249_2492_4924_9249
    };
    spread(q[0]) | spread(q[1]) << 1 | spread(q[2]) << 2
}

fn range_bounds(prims: &[Prim]) -> (V3, V3, V3, V3) {
    let (mut lo, mut hi, mut clo, mut chi) = (EMPTY_LO, EMPTY_HI, EMPTY_LO, EMPTY_HI);
    for p in prims {
        grow(&mut lo, &mut hi, p.lo, p.hi);
        grow(&mut clo, &mut chi, p.c, p.c);
    }
    (lo, hi, clo, chi)
}

/// Binned SAH split of `idx` in place; returns the size of the left part, or `None`
/// to keep a leaf.
fn sah_split(idx: &mut [Prim], clo: V3, chi: V3, lo: V3, hi: V3) -> Option<usize> {
    let n = idx.len();
    let mut best: Option<(f64, usize, usize)> = None; // (cost, axis, bins left of split)
                                                      // Bin along all three axes in one pass over the primitives.
    let usable: [bool; 3] = std::array::from_fn(|k| {
        let e = chi[k] - clo[k];
        e > 0.0 && !e.is_nan()
    });
    let scales: [f64; 3] = std::array::from_fn(|k| {
        if usable[k] {
            BINS as f64 / (chi[k] - clo[k])
        } else {
            0.0
        }
    });
    let mut cnts = [[0usize; BINS]; 3];
    let mut blos = [[EMPTY_LO; BINS]; 3];
    let mut bhis = [[EMPTY_HI; BINS]; 3];
    for p in idx.iter() {
        for axis in 0..3 {
            let b = bin_of(p.c[axis], clo[axis], scales[axis]);
            cnts[axis][b] += 1;
            grow(&mut blos[axis][b], &mut bhis[axis][b], p.lo, p.hi);
        }
    }
    for axis in 0..3 {
        if !usable[axis] {
            continue;
        }
        let (cnt, blo, bhi) = (&cnts[axis], &blos[axis], &bhis[axis]);
        // Sweep from the right to get the right-side areas, then from the left.
        let mut right_area = [0.0; BINS];
        let mut right_cnt = [0usize; BINS];
        let (mut rlo, mut rhi, mut rc) = (EMPTY_LO, EMPTY_HI, 0usize);
        for b in (1..BINS).rev() {
            grow(&mut rlo, &mut rhi, blo[b], bhi[b]);
            rc += cnt[b];
            right_area[b] = half_area(rlo, rhi);
            right_cnt[b] = rc;
        }
        let (mut llo, mut lhi, mut lc) = (EMPTY_LO, EMPTY_HI, 0usize);
        for b in 0..BINS - 1 {
            grow(&mut llo, &mut lhi, blo[b], bhi[b]);
            lc += cnt[b];
            let rcnt = right_cnt[b + 1];
            if lc == 0 || rcnt == 0 {
                continue;
            }
            let cost = half_area(llo, lhi) * lc as f64 + right_area[b + 1] * rcnt as f64;
            let better = match best {
                None => true,
                Some((c, _, _)) => cost < c,
            };
            if better {
                best = Some((cost, axis, b + 1));
            }
        }
    }
    let parent = half_area(lo, hi);
    let Some((cost, axis, split_bin)) = best else {
        // All centroids coincide: split by index if the leaf would be too large.
        return (n > MAX_LEAF).then_some(n / 2);
    };
    // SAH with unit traversal and intersection costs: keep a leaf when splitting
    // does not pay.
    let split_cost = 1.0 + cost / parent.max(f64::MIN_POSITIVE);
    if n <= MAX_LEAF && split_cost >= n as f64 {
        return None;
    }
    let scale = BINS as f64 / (chi[axis] - clo[axis]);
    let mut m = 0;
    for k in 0..n {
        if bin_of(idx[k].c[axis], clo[axis], scale) < split_bin {
            idx.swap(k, m);
            m += 1;
        }
    }
    if m == 0 || m == n {
        return Some(n / 2);
    }
    Some(m)
}

#[inline]
fn bin_of(c: f64, lo: f64, scale: f64) -> usize {
    (((c - lo) * scale) as usize).min(BINS - 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: V3 = [0.0, 0.0, 0.0];
    const B: V3 = [1.0, 0.0, 0.0];
    const C: V3 = [0.0, 1.0, 0.0];

    fn check(p: V3, want: V3, feature: Feature) {
        let (q, f) = closest_point_on_triangle(p, A, B, C);
        assert_eq!(f, feature, "feature for {p:?}");
        assert!(
            dist2(q, want) < 1e-30,
            "closest point for {p:?}: {q:?} vs {want:?}"
        );
    }

    #[test]
    fn closest_point_in_each_voronoi_region() {
        // Vertex regions.
        check([-1.0, -1.0, 1.0], A, Feature::Vertex(0));
        check([2.0, -0.5, 0.0], B, Feature::Vertex(1));
        check([-0.5, 2.0, -3.0], C, Feature::Vertex(2));
        // Edge regions: the foot of the perpendicular on the edge.
        check([0.5, -1.0, 2.0], [0.5, 0.0, 0.0], Feature::Edge(0, 1));
        check([-1.0, 0.25, 0.0], [0.0, 0.25, 0.0], Feature::Edge(0, 2));
        // Above the hypotenuse x + y = 1: (1, 1) projects to (0.5, 0.5).
        check([1.0, 1.0, 3.0], [0.5, 0.5, 0.0], Feature::Edge(1, 2));
        // Face region: drop the z coordinate.
        check([0.25, 0.25, -2.0], [0.25, 0.25, 0.0], Feature::Face);
        check([0.1, 0.7, 0.5], [0.1, 0.7, 0.0], Feature::Face);
    }

    #[test]
    fn region_boundaries_are_continuous() {
        // On the boundary between the AB edge region and the B vertex region.
        let (q, _) = closest_point_on_triangle([1.0, -1.0, 0.0], A, B, C);
        assert!(dist2(q, B) < 1e-30);
        // A point on the triangle is its own closest point.
        let p = [0.3, 0.3, 0.0];
        let (q, _) = closest_point_on_triangle(p, A, B, C);
        assert!(dist2(p, q) < 1e-30);
    }

    #[test]
    fn degenerate_triangles_are_segments() {
        // Collinear corners: the triangle is the segment from (0,0,0) to (2,0,0).
        let (q, f) = closest_point_on_triangle([1.5, 1.0, 0.0], A, [2.0, 0.0, 0.0], B);
        assert_eq!(q, [1.5, 0.0, 0.0]);
        assert!(matches!(f, Feature::Edge(..)));
        // All three corners coincide.
        let (q, f) = closest_point_on_triangle([3.0, 4.0, 0.0], B, B, B);
        assert_eq!(q, B);
        assert!(matches!(f, Feature::Vertex(_)));
    }

    /// Brute force over all triangles.
    fn brute(tris: &[[V3; 3]], p: V3) -> f64 {
        tris.iter()
            .map(|t| Tri::new(t[0], t[1], t[2]).dist2(p))
            .fold(f64::INFINITY, f64::min)
    }

    fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn bvh_matches_brute_force_on_random_triangles() {
        let mut s = 12345u64;
        let mut tris = Vec::new();
        for _ in 0..500 {
            let o = [lcg(&mut s) * 10.0, lcg(&mut s) * 10.0, lcg(&mut s) * 10.0];
            let t = [0, 1, 2].map(|_| {
                [
                    o[0] + lcg(&mut s) - 0.5,
                    o[1] + lcg(&mut s) - 0.5,
                    o[2] + lcg(&mut s) - 0.5,
                ]
            });
            tris.push(t);
        }
        // A few identical triangles (coinciding centroids) and a degenerate one.
        for _ in 0..20 {
            tris.push([[5.0, 5.0, 5.0], [6.0, 5.0, 5.0], [5.0, 6.0, 5.0]]);
        }
        tris.push([[1.0, 1.0, 1.0], [2.0, 2.0, 2.0], [3.0, 3.0, 3.0]]);
        for bvh in [Bvh::new(&tris), Bvh::new_morton(&tris)] {
            let mut scratch = Scratch::default();
            let mut hint = None;
            let mut q = s;
            for _ in 0..2000 {
                let p = [
                    lcg(&mut q) * 14.0 - 2.0,
                    lcg(&mut q) * 14.0 - 2.0,
                    lcg(&mut q) * 14.0 - 2.0,
                ];
                let hit = bvh.closest(p, hint, &mut scratch).unwrap();
                assert_eq!(hit.dist2, brute(&tris, p));
                let t = tris[hit.face as usize];
                assert_eq!(Tri::new(t[0], t[1], t[2]).dist2(p), hit.dist2);
                hint = Some(hit.slot);
            }
        }
    }

    #[test]
    fn morton_codes_interleave_bits() {
        assert_eq!(morton3([1, 0, 0]), 0b001);
        assert_eq!(morton3([0, 1, 0]), 0b010);
        assert_eq!(morton3([0, 0, 1]), 0b100);
        assert_eq!(morton3([0b11, 0, 0b1]), 0b1_101);
        assert_eq!(morton3([0xF_FFFF; 3]).count_ones(), 60);
    }

    #[test]
    fn f32_boxes_round_outwards() {
        let v = [0.1, -0.1, 1.0 / 3.0];
        let (lo, hi) = (round_down(v), round_up(v));
        for k in 0..3 {
            assert!((lo[k] as f64) <= v[k] && (hi[k] as f64) >= v[k]);
            assert!(hi[k] as f64 - lo[k] as f64 <= 2.0 * f32::EPSILON as f64 * v[k].abs());
        }
        // Values exact in f32 stay put; zero rounds to the neighbouring subnormals.
        assert_eq!(round_down([0.5, 2.0, -4.0]), [0.5, 2.0, -4.0]);
        assert_eq!(round_up([0.5, 2.0, -4.0]), [0.5, 2.0, -4.0]);
        assert_eq!(next_toward_neg_inf(0.0), -f32::from_bits(1));
    }

    #[test]
    fn empty_tree_finds_nothing() {
        let bvh = Bvh::new(&[]);
        assert!(bvh.is_empty());
        assert!(bvh
            .closest([0.0; 3], None, &mut Scratch::default())
            .is_none());
    }
}
