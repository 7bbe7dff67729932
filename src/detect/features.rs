//! Multi-scale shape features of every vertex, the input of the learned
//! interest-point scorer ([`super::learned`]).
//!
//! References: local covariance descriptors at several scales (M. Pauly, R. Keiser,
//! M. Gross, "Multi-scale feature extraction on point-sampled surfaces", Eurographics
//! 2003); the normal displacement from a Gaussian-smoothed surface (Castellani et
//! al. 2008, the salient-points DoG); average geodesic distance (M. Hilaga et al.,
//! "Topology matching for fully automatic similarity estimation of 3D shapes",
//! SIGGRAPH 2001), which peaks at the extremities of a shape; the discriminative
//! interest-point learning of L. Teran and P. Mordohai, "3D interest point detection
//! via discriminative learning", ECCV 2014, which trains on the same benchmark.
//!
//! Outline:
//! 1. a **proxy** of between a quarter of [`PROXY_FACES`] and [`PROXY_FACES`] faces:
//!    the mesh itself when it is in that range; coarser meshes are split 1-to-4
//!    (flat midpoint subdivision, the shape unchanged) so the smallest ball holds
//!    several vertices; finer ones are reduced by plain quadric simplification (big
//!    meshes first pre-reduced by vertex clustering, as the sparse cloud of the neural
//!    gas). So the features describe the shape rather than its tessellation, and cost
//!    the same on any mesh size. The proxy is welded and compacted;
//! 2. per proxy vertex: area-weighted normal and a third of its faces' area;
//! 3. for each scale r in [`SCALES`] (fractions of the bounding-box diagonal), over
//!    the proxy vertices within r, with area × (1 − d²/r²)² weights (smooth, so a
//!    vertex entering the ball changes nothing abruptly): the signed
//!    offset from the weighted centroid along the normal and its length (÷ r), the
//!    weighted area over a flat disc's, 1 − |mean normal|, and three ratios of the
//!    local covariance's eigenvalues (linear, planar, spherical);
//! 4. global: average geodesic distance to [`AGD_SEEDS`] seeded random vertices
//!    (edge-graph Dijkstra), normalised by its maximum; distance to
//!    the area centroid ÷ its maximum; |coordinate| along each principal axis ÷ its
//!    maximum.
//!
//! Every feature is invariant to rotation, translation and uniform scale; the
//! computation is deterministic (fixed partitions, sums in vertex order).

use super::grid::PointGrid;
use crate::geom::{cross, dot, norm, sub};
use crate::learn::rng::SplitMix64;
use crate::mesh::Topology;
use crate::simplify::{simplify, SimplifyOptions};
use crate::{Error, Mesh, Result};
use rayon::prelude::*;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Faces of the proxy the features are computed on.
pub const PROXY_FACES: usize = 16_000;

/// Ball radii, as fractions of the bounding-box diagonal.
pub const SCALES: [f64; 5] = [0.015, 0.03, 0.06, 0.12, 0.24];

/// Features per scale.
pub const PER_SCALE: usize = 7;

/// Seeds of the average geodesic distance.
pub const AGD_SEEDS: usize = 64;

/// Features per vertex.
pub const COUNT: usize = PER_SCALE * SCALES.len() + 5;

/// The names of the features, in row order.
pub fn names() -> Vec<String> {
    let mut out = Vec::with_capacity(COUNT);
    for r in SCALES {
        for f in [
            "offset_normal",
            "offset",
            "area",
            "normal_spread",
            "linear",
            "planar",
            "spherical",
        ] {
            out.push(format!("{f}@{r}"));
        }
    }
    for f in ["agd", "centroid_distance", "axis0", "axis1", "axis2"] {
        out.push(f.to_string());
    }
    out
}

/// The proxy mesh and the features of its vertices.
#[derive(Debug, Clone)]
pub struct ProxyFeatures {
    /// The welded, compact proxy (positions and faces only).
    pub proxy: Mesh,
    /// One row of [`COUNT`] features per proxy vertex.
    pub rows: Vec<[f64; COUNT]>,
}

/// The proxy of `mesh` and its features (see the module docs).
pub fn compute(mesh: &Mesh) -> Result<ProxyFeatures> {
    let proxy = proxy(mesh)?;
    let rows = features(&proxy)?;
    Ok(ProxyFeatures { proxy, rows })
}

/// Step 1: the welded, compacted proxy of at most [`PROXY_FACES`] faces.
pub fn proxy(mesh: &Mesh) -> Result<Mesh> {
    if mesh.faces.is_empty() {
        return Err(Error::input("the mesh has no faces"));
    }
    let reduced;
    let work: &Mesh = if mesh.faces.len() <= PROXY_FACES {
        if 4 * mesh.faces.len() > PROXY_FACES {
            mesh
        } else {
            // Too coarse for the smallest ball: split every face into four (flat, so
            // the shape is unchanged) until the next split would exceed the budget.
            let mut m = compact(mesh);
            while 4 * m.faces.len() <= PROXY_FACES {
                m = crate::mesh::shapes::subdivide(&m);
            }
            reduced = m;
            &reduced
        }
    } else {
        let candidates = super::candidate_vertices(mesh)?;
        let pre = 3 * PROXY_FACES / 2;
        let clustered;
        let src: &Mesh = if candidates.len() > 3 * pre {
            clustered = super::sampling::cluster_vertices(mesh, &candidates, pre, 0).proxy;
            &clustered
        } else {
            mesh
        };
        let opts = SimplifyOptions::default()
            .faces(PROXY_FACES)
            .attribute_weights(0.0, 0.0);
        reduced = simplify(src, &[], &opts)?.mesh;
        &reduced
    };
    Ok(compact(work))
}

/// The mesh's welded faces over its referenced weld roots only, renumbered in order.
fn compact(mesh: &Mesh) -> Mesh {
    let faces = mesh.welded_faces();
    let mut index = vec![u32::MAX; mesh.positions.len()];
    let mut positions = Vec::new();
    let faces: Vec<[u32; 3]> = faces
        .iter()
        .map(|f| {
            f.map(|v| {
                let slot = &mut index[v as usize];
                if *slot == u32::MAX {
                    *slot = positions.len() as u32;
                    positions.push(mesh.positions[v as usize]);
                }
                *slot
            })
        })
        .collect();
    Mesh::from_triangles(positions, faces)
}

/// Steps 2–4 on a compact welded mesh.
fn features(m: &Mesh) -> Result<Vec<[f64; COUNT]>> {
    let n = m.positions.len();
    let diag = m.bbox_diagonal();
    if !(diag > 0.0 && diag.is_finite()) {
        return Err(Error::input("the mesh has no extent"));
    }
    // Work in a frame centred on the box and scaled to a unit diagonal, so that f32
    // grids and sums behave the same for any model size.
    let (lo, hi) = m.bbox().expect("vertices exist");
    let centre: [f64; 3] = std::array::from_fn(|k| 0.5 * (f64::from(lo[k]) + f64::from(hi[k])));
    let pos: Vec<[f64; 3]> = m
        .positions
        .iter()
        .map(|p| std::array::from_fn(|k| (f64::from(p[k]) - centre[k]) / diag))
        .collect();
    let mut normal = vec![[0.0; 3]; n];
    let mut area = vec![0.0; n];
    for f in &m.faces {
        let [a, b, c] = f.map(|v| pos[v as usize]);
        let nr = cross(sub(b, a), sub(c, a));
        let ar = 0.5 * norm(nr);
        for &v in f {
            let v = v as usize;
            for k in 0..3 {
                normal[v][k] += nr[k];
            }
            area[v] += ar / 3.0;
        }
    }
    for nv in &mut normal {
        let l = norm(*nv);
        if l > 0.0 {
            *nv = nv.map(|x| x / l);
        }
    }
    let total_area: f64 = area.iter().sum();
    if total_area.is_nan() || total_area <= 0.0 {
        return Err(Error::input("the mesh has no area"));
    }
    let pts32: Vec<[f32; 3]> = pos.iter().map(|p| p.map(|x| x as f32)).collect();
    let mut rows = vec![[0.0; COUNT]; n];
    for (s, &r) in SCALES.iter().enumerate() {
        let grid = BallGrid::new(&pts32, r);
        let local: Vec<[f64; PER_SCALE]> = (0..n)
            .into_par_iter()
            .map(|i| local_features(i, r, &pos, &normal, &area, &grid))
            .collect();
        for (row, l) in rows.iter_mut().zip(&local) {
            row[s * PER_SCALE..(s + 1) * PER_SCALE].copy_from_slice(l);
        }
    }
    let g = PER_SCALE * SCALES.len();
    let agd = average_geodesic(m, &pos, &area)?;
    let amax = agd
        .iter()
        .filter(|x| x.is_finite())
        .fold(0.0f64, |a, &x| a.max(x));
    // The area centroid and principal axes.
    let mut c = [0.0; 3];
    for (p, a) in pos.iter().zip(&area) {
        for k in 0..3 {
            c[k] += a * p[k] / total_area;
        }
    }
    let mut cov = [[0.0; 3]; 3];
    for (p, a) in pos.iter().zip(&area) {
        let d = sub(*p, c);
        for i in 0..3 {
            for j in 0..3 {
                cov[i][j] += a * d[i] * d[j];
            }
        }
    }
    let (_, axes) = symmetric_eigen(cov);
    let dist: Vec<f64> = pos.iter().map(|p| norm(sub(*p, c))).collect();
    let dmax = dist.iter().cloned().fold(0.0, f64::max).max(1e-300);
    let coord: Vec<[f64; 3]> = pos
        .iter()
        .map(|p| {
            let d = sub(*p, c);
            axes.map(|a| dot(d, a).abs())
        })
        .collect();
    let cmax: [f64; 3] =
        std::array::from_fn(|k| coord.iter().map(|x| x[k]).fold(0.0, f64::max).max(1e-300));
    for (i, row) in rows.iter_mut().enumerate() {
        let a = agd[i];
        row[g] = if a.is_finite() && amax > 0.0 {
            a / amax
        } else {
            0.0
        };
        row[g + 1] = dist[i] / dmax;
        for k in 0..3 {
            row[g + 2 + k] = coord[i][k] / cmax[k];
        }
    }
    Ok(rows)
}

/// Step 3 for vertex `i` at radius `r`.
fn local_features(
    i: usize,
    r: f64,
    pos: &[[f64; 3]],
    normal: &[[f64; 3]],
    area: &[f64],
    grid: &BallGrid,
) -> [f64; PER_SCALE] {
    let p = pos[i];
    let kernel = |d2: f64| {
        let t = 1.0 - d2 / (r * r);
        t * t
    };
    let (mut w, mut c, mut nb) = (0.0, [0.0; 3], [0.0; 3]);
    let mut nbr = Vec::new();
    grid.within(pos, p, r, &mut nbr);
    for &j in &nbr {
        let q = pos[j as usize];
        let d = sub(q, p);
        let g = area[j as usize] * kernel(dot(d, d));
        w += g;
        for k in 0..3 {
            c[k] += g * q[k];
            nb[k] += g * normal[j as usize][k];
        }
    }
    if w.is_nan() || w <= 0.0 {
        return [0.0; PER_SCALE];
    }
    let c = c.map(|x| x / w);
    let mut cov = [[0.0; 3]; 3];
    for &j in &nbr {
        let q = pos[j as usize];
        let d = sub(q, p);
        let g = area[j as usize] * kernel(dot(d, d));
        let e = sub(q, c);
        for a in 0..3 {
            for b in 0..3 {
                cov[a][b] += g * e[a] * e[b] / w;
            }
        }
    }
    let (l, _) = symmetric_eigen(cov);
    // The spread of a disc of radius r is r²/6 per axis under this kernel; a floor far
    // below it keeps the ratios of a degenerate neighbourhood (one or two vertices)
    // near 0 instead of jumping between 0 and 1.
    let l0 = l[0] + 1e-4 * r * r;
    let off = sub(p, c);
    // A flat disc of radius r carries ∫ (1 − ρ²/r²)² dA = πr²/3.
    let disc = std::f64::consts::PI * r * r / 3.0;
    [
        dot(off, normal[i]) / r,
        norm(off) / r,
        w / disc,
        1.0 - norm(nb.map(|x| x / w)).min(1.0),
        (l[0] - l[1]) / l0,
        (l[1] - l[2]) / l0,
        l[2] / l0,
    ]
}

/// Eigenvalues (descending) and unit eigenvectors of a symmetric 3×3 matrix, by
/// cyclic Jacobi rotations.
pub fn symmetric_eigen(mut a: [[f64; 3]; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _ in 0..32 {
        let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
        if off <= 1e-300 || off <= 1e-15 * (a[0][0].abs() + a[1][1].abs() + a[2][2].abs()) {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q].abs() <= 1e-300 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum().max(0.0) * 2.0 - 1.0;
            let t = t / (theta.abs() + (theta * theta + 1.0).sqrt());
            let cs = 1.0 / (t * t + 1.0).sqrt();
            let sn = t * cs;
            for row in &mut a {
                let (akp, akq) = (row[p], row[q]);
                row[p] = cs * akp - sn * akq;
                row[q] = sn * akp + cs * akq;
            }
            let (rp, rq) = (a[p], a[q]);
            for k in 0..3 {
                a[p][k] = cs * rp[k] - sn * rq[k];
                a[q][k] = sn * rp[k] + cs * rq[k];
            }
            for row in &mut v {
                let (vp, vq) = (row[p], row[q]);
                row[p] = cs * vp - sn * vq;
                row[q] = sn * vp + cs * vq;
            }
        }
    }
    let mut idx = [0usize, 1, 2];
    idx.sort_by(|&x, &y| a[y][y].total_cmp(&a[x][x]));
    let vals = idx.map(|k| a[k][k].max(0.0));
    let vecs = idx.map(|k| [v[0][k], v[1][k], v[2][k]]);
    (vals, vecs)
}

/// Step 4: the area-weighted average geodesic distance to [`AGD_SEEDS`] seed vertices
/// over the edge graph (`INFINITY` for vertices no seed reaches).
fn average_geodesic(m: &Mesh, pos: &[[f64; 3]], area: &[f64]) -> Result<Vec<f64>> {
    let topo = Topology::build(m)?;
    let n = pos.len();
    let mut adj_start = vec![0u32; n + 1];
    for &[a, b] in &topo.edges {
        adj_start[a as usize + 1] += 1;
        adj_start[b as usize + 1] += 1;
    }
    for i in 0..n {
        adj_start[i + 1] += adj_start[i];
    }
    let mut fill = adj_start.clone();
    let mut adj = vec![(0u32, 0.0f64); 2 * topo.edges.len()];
    for &[a, b] in &topo.edges {
        let l = norm(sub(pos[a as usize], pos[b as usize]));
        adj[fill[a as usize] as usize] = (b, l);
        fill[a as usize] += 1;
        adj[fill[b as usize] as usize] = (a, l);
        fill[b as usize] += 1;
    }
    // Seeds: a seeded random choice of vertices, which depends on the vertex numbering
    // only (not on rounding, as farthest-point seeds would), so the estimate moves
    // with rotation and scaling by rounding only; then the first vertex of every
    // component no seed reached.
    let mut sum = vec![0.0; n];
    let mut wsum = vec![0.0; n];
    let mut dist = vec![f64::INFINITY; n];
    let mut order: Vec<u32> = (0..n as u32).collect();
    let mut rng = SplitMix64::new(0x0a6d);
    for i in (1..n).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        order.swap(i, j);
    }
    let mut seeds: Vec<u32> = order.into_iter().take(AGD_SEEDS).collect();
    let mut k = 0;
    while k < seeds.len() {
        let s = seeds[k] as usize;
        dijkstra(&adj_start, &adj, s as u32, &mut dist);
        for v in 0..n {
            if dist[v].is_finite() {
                sum[v] += area[s] * dist[v];
                wsum[v] += area[s];
            }
        }
        k += 1;
        if k == seeds.len() {
            if let Some(v) = (0..n).find(|&v| wsum[v] == 0.0) {
                seeds.push(v as u32);
            }
        }
    }
    Ok((0..n)
        .map(|v| {
            if wsum[v] > 0.0 {
                sum[v] / wsum[v]
            } else {
                f64::INFINITY
            }
        })
        .collect())
}

#[derive(PartialEq)]
struct Item(f64, u32);
impl Eq for Item {}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Item {
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}

/// Shortest edge-path distances from `src` into `dist` (overwritten).
fn dijkstra(start: &[u32], adj: &[(u32, f64)], src: u32, dist: &mut [f64]) {
    dist.fill(f64::INFINITY);
    dist[src as usize] = 0.0;
    let mut heap = BinaryHeap::new();
    heap.push(Item(0.0, src));
    while let Some(Item(d, v)) = heap.pop() {
        if d > dist[v as usize] {
            continue;
        }
        for &(w, l) in &adj[start[v as usize] as usize..start[v as usize + 1] as usize] {
            let nd = d + l;
            if nd < dist[w as usize] {
                dist[w as usize] = nd;
                heap.push(Item(nd, w));
            }
        }
    }
}

/// Fixed-radius neighbour lists over a point set: a uniform grid whose cells are at
/// least the radius, so a ball visits the 27 cells around its centre.
struct BallGrid {
    cell: f64,
    lo: [f64; 3],
    dims: [usize; 3],
    start: Vec<u32>,
    items: Vec<u32>,
}

impl BallGrid {
    fn new(pts: &[[f32; 3]], r: f64) -> BallGrid {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in pts {
            for k in 0..3 {
                lo[k] = lo[k].min(f64::from(p[k]));
                hi[k] = hi[k].max(f64::from(p[k]));
            }
        }
        let cell = r.max(1e-9);
        let dims: [usize; 3] =
            std::array::from_fn(|k| (((hi[k] - lo[k]) / cell).floor() as usize + 1).min(1 << 10));
        let mut g = BallGrid {
            cell,
            lo,
            dims,
            start: Vec::new(),
            items: Vec::new(),
        };
        let cells: Vec<usize> = pts
            .iter()
            .map(|p| g.index(g.coords(p.map(f64::from))))
            .collect();
        let total = dims[0] * dims[1] * dims[2];
        let mut start = vec![0u32; total + 1];
        for &c in &cells {
            start[c + 1] += 1;
        }
        for i in 0..total {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; pts.len()];
        for (i, &c) in cells.iter().enumerate() {
            items[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        g.start = start;
        g.items = items;
        g
    }

    fn coords(&self, p: [f64; 3]) -> [usize; 3] {
        std::array::from_fn(|k| {
            (((p[k] - self.lo[k]) / self.cell).floor().max(0.0) as usize).min(self.dims[k] - 1)
        })
    }

    fn index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    /// The points within `r` (≤ the cell size) of `p`, in grid order, into `out`.
    fn within(&self, pos: &[[f64; 3]], p: [f64; 3], r: f64, out: &mut Vec<u32>) {
        out.clear();
        let c = self.coords(p);
        let r2 = r * r;
        for z in c[2].saturating_sub(1)..=(c[2] + 1).min(self.dims[2] - 1) {
            for y in c[1].saturating_sub(1)..=(c[1] + 1).min(self.dims[1] - 1) {
                for x in c[0].saturating_sub(1)..=(c[0] + 1).min(self.dims[0] - 1) {
                    let k = self.index([x, y, z]);
                    for &j in &self.items[self.start[k] as usize..self.start[k + 1] as usize] {
                        let d = sub(pos[j as usize], p);
                        if dot(d, d) <= r2 {
                            out.push(j);
                        }
                    }
                }
            }
        }
    }
}

/// For every vertex of `mesh`, its nearest proxy vertex.
pub fn nearest_proxy_vertex(mesh: &Mesh, proxy: &Mesh) -> Vec<u32> {
    let diag = mesh.bbox_diagonal().max(1e-300);
    let (lo, _) = mesh.bbox().unwrap_or(([0.0; 3], [0.0; 3]));
    let norm32 = |p: &[f32; 3]| -> [f32; 3] {
        std::array::from_fn(|k| ((f64::from(p[k]) - f64::from(lo[k])) / diag) as f32)
    };
    let pts: Vec<[f32; 3]> = proxy.positions.iter().map(norm32).collect();
    let grid = PointGrid::new(pts, 2.0);
    mesh.positions
        .par_iter()
        .map(|p| grid.nearest::<1>(&norm32(p))[0].map_or(0, |(_, j)| j))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes::icosphere;

    #[test]
    fn eigen_of_a_diagonal_and_a_rotated_matrix() {
        let (l, v) = symmetric_eigen([[1.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 2.0]]);
        assert_eq!(l, [3.0, 2.0, 1.0]);
        assert!((v[0][1].abs() - 1.0).abs() < 1e-12);
        // [[2, 1], [1, 2]] ⊕ [5]: eigenvalues 5, 3, 1.
        let (l, v) = symmetric_eigen([[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 5.0]]);
        for (a, b) in l.iter().zip([5.0, 3.0, 1.0]) {
            assert!((a - b).abs() < 1e-12, "{l:?}");
        }
        let s = 0.5f64.sqrt();
        assert!((v[1][0].abs() - s).abs() < 1e-9 && (v[1][1].abs() - s).abs() < 1e-9);
    }

    #[test]
    fn a_sphere_is_the_same_everywhere_and_invariant_to_scale() {
        let m = icosphere(3, 1.0);
        let f = compute(&m).unwrap();
        // 1280 faces are split once to 5120.
        assert_eq!(f.proxy.faces.len(), 5120);
        // Every vertex of a sphere sees the same neighbourhood, up to tessellation:
        // the local features from the second scale on (the smallest ball is below this
        // proxy's vertex spacing), the average geodesic distance and the distance to
        // the centroid. (The axis features are positions.)
        let g = PER_SCALE * SCALES.len();
        for k in (PER_SCALE..g).chain([g, g + 1]) {
            let (lo, hi) = f
                .rows
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
                    (a.min(r[k]), b.max(r[k]))
                });
            assert!(hi - lo < 0.2, "feature {} spreads {lo}..{hi}", names()[k]);
        }
        // The sphere bulges out of every neighbourhood: positive normal offset.
        assert!(f.rows.iter().all(|r| r[PER_SCALE] > 0.0));
        // A power-of-two scale changes no rounding: the same features bit for bit.
        let mut big = m.clone();
        for p in &mut big.positions {
            *p = p.map(|x| x * 1024.0);
        }
        assert_eq!(compute(&big).unwrap().rows, f.rows);
    }

    #[test]
    fn rotation_translation_and_scale_move_features_by_rounding_only() {
        // An ellipsoid, so that no two directions are alike.
        let mut m = icosphere(4, 1.0);
        for p in &mut m.positions {
            *p = [p[0], 0.6 * p[1], 0.3 * p[2]];
        }
        let f = compute(&m).unwrap();
        let (c, s) = (0.6f32, 0.8f32);
        let mut moved = m.clone();
        for p in &mut moved.positions {
            let [x, y, z] = *p;
            *p = [
                37.0 * (c * x - s * z) + 100.0,
                37.0 * y - 20.0,
                37.0 * (s * x + c * z) + 3.0,
            ];
        }
        let g = compute(&moved).unwrap();
        let mut worst = 0.0f64;
        for (a, b) in f.rows.iter().zip(&g.rows) {
            for k in 0..COUNT {
                worst = worst.max((a[k] - b[k]).abs());
            }
        }
        assert!(worst < 0.02, "features moved by {worst}");
    }

    #[test]
    fn names_match_the_count() {
        assert_eq!(names().len(), COUNT);
    }
}
