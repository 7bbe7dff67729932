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
//! 2. per proxy vertex ([`super::surface::Surface`]): area-weighted normal and a third
//!    of its faces' area;
//! 3. for each scale r in [`SCALES`] (fractions of the extent, in the rotation-free
//!    frame of [`super::surface`]), over
//!    the proxy vertices within r, with area × (1 − d²/r²)² weights (smooth, so a
//!    vertex entering the ball changes nothing abruptly): the signed
//!    offset from the weighted centroid along the normal and its length (÷ r), the
//!    weighted area over a flat disc's, 1 − |mean normal|, and three ratios of the
//!    local covariance's eigenvalues (linear, planar, spherical);
//! 4. global: average geodesic distance to [`AGD_SEEDS`] seeded random vertices
//!    (drawn in proportion to their area)
//!    (edge-graph Dijkstra), normalised by its maximum; distance to
//!    the area centroid ÷ its maximum; |coordinate| along each principal axis ÷ its
//!    maximum.
//!
//! 5. the area-weighted percentile of every local feature within the model (does the
//!    vertex stand out from the rest of its own shape), with the step of the ranking
//!    softened to a ramp so that rounding cannot reorder near-equal values.
//!
//! Every feature is invariant to rotation, translation and uniform scale; the
//! computation is deterministic (fixed partitions, sums in vertex order).

use super::grid::PointGrid;
use super::surface::{EdgeGraph, MassKind, Surface};
use crate::geom::{dot, norm, sub, sym3_eigen};
use crate::learn::rng::SplitMix64;
use crate::simplify::{simplify, SimplifyOptions};
use crate::{Error, Mesh, Result};
use rayon::prelude::*;

/// Faces of the proxy the features are computed on.
pub const PROXY_FACES: usize = 16_000;

/// Ball radii, as fractions of the extent (the unit of [`super::surface`]'s
/// normalised frame: twice the largest distance from the area centroid).
pub const SCALES: [f64; 5] = [0.015, 0.03, 0.06, 0.12, 0.24];

/// Features per scale.
pub const PER_SCALE: usize = 7;

/// Seeds of the average geodesic distance.
pub const AGD_SEEDS: usize = 96;

/// Features per vertex.
/// Local features over all scales.
pub const LOCAL: usize = PER_SCALE * SCALES.len();

/// Features per vertex: the local ones, the global ones, and the within-model
/// percentile of every local one.
pub const COUNT: usize = 2 * LOCAL + 5;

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
    for k in 0..LOCAL {
        let name = format!("{}%", out[k]);
        out.push(name);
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

/// Steps 2–5 on a compact welded mesh.
fn features(m: &Mesh) -> Result<Vec<[f64; COUNT]>> {
    let surf = Surface::new(m)?;
    let n = surf.slot_count();
    let pos = &surf.pos;
    let normal = surf.vertex_normals();
    let area = surf.vertex_areas(MassKind::Barycentric);
    let total_area: f64 = area.iter().sum();
    if total_area.is_nan() || total_area <= 0.0 {
        return Err(Error::input("the mesh has no area"));
    }
    let balls = surf.ball_index();
    let mut rows = vec![[0.0; COUNT]; n];
    for (s, &r) in SCALES.iter().enumerate() {
        let local: Vec<[f64; PER_SCALE]> = (0..n)
            .into_par_iter()
            .map_init(Vec::new, |nbr, i| {
                balls.within(pos[i], r, nbr);
                local_features(i, r, pos, &normal, &area, nbr)
            })
            .collect();
        for (row, l) in rows.iter_mut().zip(&local) {
            row[s * PER_SCALE..(s + 1) * PER_SCALE].copy_from_slice(l);
        }
    }
    let g = LOCAL;
    let agd = average_geodesic(&surf.graph, &area);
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
    let (_, axes) = sym3_eigen(cov);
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
    // Within-model percentiles of the local features: whether a vertex stands out
    // from the rest of its own shape.
    for k in 0..LOCAL {
        let values: Vec<f64> = rows.iter().map(|r| r[k]).collect();
        for (row, p) in rows
            .iter_mut()
            .zip(soft_percentiles(&values, &area, RANK_SOFTNESS))
        {
            row[g + 5 + k] = p;
        }
    }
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

/// Half-width of the ramp that replaces the step in the percentiles, in feature
/// units (the local features are ratios of order 0.1–1).
const RANK_SOFTNESS: f64 = 0.02;

/// Area-weighted soft percentiles: vertex v gets Σ_j a_j·ramp((x_v − x_j)/h) / Σ a,
/// ramp rising linearly from 0 at −1 to 1 at +1. Unlike plain ranks, a nearly constant
/// feature gives nearly constant percentiles, and values change continuously with the
/// input (a rounding difference cannot reorder them). O(n log n): sorted values and
/// prefix sums of a and a·x.
fn soft_percentiles(x: &[f64], a: &[f64], h: f64) -> Vec<f64> {
    let n = x.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&p, &q| x[p].total_cmp(&x[q]).then(p.cmp(&q)));
    let xs: Vec<f64> = order.iter().map(|&i| x[i]).collect();
    let mut ca = vec![0.0; n + 1];
    let mut cx = vec![0.0; n + 1];
    for (k, &i) in order.iter().enumerate() {
        ca[k + 1] = ca[k] + a[i];
        cx[k + 1] = cx[k] + a[i] * x[i];
    }
    let total = ca[n].max(1e-300);
    x.iter()
        .map(|&v| {
            let lo = xs.partition_point(|&t| t <= v - h);
            let hi = xs.partition_point(|&t| t < v + h);
            let (wa, wx) = (ca[hi] - ca[lo], cx[hi] - cx[lo]);
            (ca[lo] + 0.5 * wa + (v * wa - wx) / (2.0 * h)) / total
        })
        .collect()
}

/// Step 3 for vertex `i` at radius `r`.
fn local_features(
    i: usize,
    r: f64,
    pos: &[[f64; 3]],
    normal: &[[f64; 3]],
    area: &[f64],
    nbr: &[(f32, u32)],
) -> [f64; PER_SCALE] {
    let p = pos[i];
    let kernel = |d2: f64| {
        let t = 1.0 - d2 / (r * r);
        t * t
    };
    let (mut w, mut c, mut nb) = (0.0, [0.0; 3], [0.0; 3]);
    for &(_, j) in nbr {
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
    for &(_, j) in nbr {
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
    let (asc, _) = sym3_eigen(cov);
    let l = [asc[2], asc[1], asc[0]].map(|x| x.max(0.0));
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

/// Step 4: the area-weighted average geodesic distance to [`AGD_SEEDS`] seed vertices
/// over the edge graph (`INFINITY` for vertices no seed reaches).
fn average_geodesic(graph: &EdgeGraph, area: &[f64]) -> Vec<f64> {
    let n = graph.vertex_count();
    // Seeds: a seeded random choice of vertices, which depends on the vertex numbering
    // only (not on rounding, as farthest-point seeds would), so the estimate moves
    // with rotation and scaling by rounding only; then the first vertex of every
    // component no seed reached.
    let mut sum = vec![0.0; n];
    let mut wsum = vec![0.0; n];
    // Area-weighted sampling without replacement (Efraimidis & Spirakis: the
    // largest keys ln(u)/a), so the seeds spread like area, not like vertices.
    let mut rng = SplitMix64::new(0x0a6d);
    let mut keyed: Vec<(f64, u32)> = (0..n as u32)
        .map(|v| {
            let u = rng.next_f64().max(1e-300);
            let a = area[v as usize];
            (
                if a > 0.0 {
                    u.ln() / a
                } else {
                    f64::NEG_INFINITY
                },
                v,
            )
        })
        .collect();
    keyed.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
    let mut seeds: Vec<u32> = keyed
        .iter()
        .take(AGD_SEEDS)
        .filter(|k| k.0.is_finite())
        .map(|k| k.1)
        .collect();
    let mut dist = vec![f64::INFINITY; n];
    let mut k = 0;
    while k < seeds.len() {
        let s = seeds[k];
        for (v, d) in graph.bounded(s, f64::INFINITY, &mut dist) {
            sum[v as usize] += area[s as usize] * d;
            wsum[v as usize] += area[s as usize];
        }
        k += 1;
        if k == seeds.len() {
            if let Some(v) = (0..n).find(|&v| wsum[v] == 0.0 && area[v] > 0.0) {
                seeds.push(v as u32);
            }
        }
    }
    (0..n)
        .map(|v| {
            if wsum[v] > 0.0 {
                sum[v] / wsum[v]
            } else {
                f64::INFINITY
            }
        })
        .collect()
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
    fn a_sphere_is_the_same_everywhere_and_invariant_to_scale() {
        let m = icosphere(3, 1.0);
        // 1280 faces are split once to 5120.
        assert_eq!(compute(&m).unwrap().proxy.faces.len(), 5120);
        // 20480 faces are reduced to the proxy's 16000.
        let m = icosphere(5, 1.0);
        let f = compute(&m).unwrap();
        assert!(f.proxy.faces.len() <= PROXY_FACES && f.proxy.faces.len() + 2 >= PROXY_FACES);
        // Every vertex of a sphere sees the same neighbourhood, up to tessellation:
        // the local features from the third scale on (the two smallest balls hold a
        // handful of this proxy's vertices, whose uneven areas make them noisy), the
        // average geodesic distance and the distance to the centroid. (The axis
        // features are positions.)
        let g = PER_SCALE * SCALES.len();
        for k in (2 * PER_SCALE..g).chain([g, g + 1]) {
            let (lo, hi) = f
                .rows
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
                    (a.min(r[k]), b.max(r[k]))
                });
            // The average geodesic distance to random seeds varies by their sampling.
            let tolerance = if k == g { 0.25 } else { 0.2 };
            assert!(
                hi - lo < tolerance,
                "feature {} spreads {lo}..{hi}",
                names()[k]
            );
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
    fn soft_percentiles_of_spread_and_equal_values() {
        // Far apart values: plain area-weighted mid-ranks.
        let p = soft_percentiles(&[3.0, 1.0, 2.0], &[1.0, 1.0, 2.0], 0.01);
        assert_eq!(p, vec![0.875, 0.125, 0.5]);
        // Values within the ramp of each other: close to the middle, in order.
        let p = soft_percentiles(&[0.5, 0.501, 0.499], &[1.0; 3], 0.02);
        assert!(p.iter().all(|&v| (v - 0.5).abs() < 0.05), "{p:?}");
        assert!(p[2] < p[0] && p[0] < p[1]);
    }

    #[test]
    fn names_match_the_count() {
        assert_eq!(names().len(), COUNT);
    }
}
