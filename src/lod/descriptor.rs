//! A fixed-length, scale- and rotation-invariant descriptor of a whole mesh: the input
//! of the face-count predictor (METHOD §6.4, our design; the paper does not say how a
//! "full-size mesh" is fed to its network).
//!
//! [`DESCRIPTOR_LEN`] = 44 entries, in this order:
//! - size/topology (6): log10 F, log10 V (referenced welded vertices), Euler
//!   characteristic, boundary loops, components, fraction of non-manifold edges;
//! - global shape (6): area/diag², sphericity 36π·Vol²/Area³ (0 when the mesh has a
//!   boundary), PCA eigenvalue ratios λ₂/λ₁ and λ₃/λ₁ of the area-weighted face
//!   centroids, mean edge length/diag, coefficient of variation of edge length;
//! - curvature (10): 8-bin area-weighted histogram of ln(|H|·diag) over [−2, 6]
//!   (values outside go to the end bins; H is the cotangent mean curvature
//!   ‖Σ (cot α + cot β)(x_j − x_i)‖ / 4A_i with A_i the barycentric area, interior
//!   manifold vertices only), plus its area-weighted mean and standard deviation;
//! - dihedral angles (8): histogram over [0°, 180°] of the angle between the normals of
//!   the two faces of each interior edge, weighted by their summed area;
//! - D2 shape distribution (8): histogram over [0, 1] of distances/diag between
//!   [`D2_PAIRS`] seeded, area-uniform surface point pairs (Osada, Funkhouser,
//!   Chazelle, Dobkin, "Shape distributions", ACM TOG 21(4), 2002);
//! - interest points (6): |P|/N_D (interest vertices per neural-gas node), |F_n|/F for
//!   n = 1…4 (the frozen budget that limits what simplification can spend), and the
//!   mean nearest-neighbour distance between interest vertices/diag. All zero when
//!   no interest points are given.
//!
//! "diag" above is a rotation-invariant reference length L: twice the largest distance
//! of a referenced vertex from the area-weighted centroid (the diameter of the ball
//! about the centroid that holds the mesh; the axis-aligned box diagonal would change
//! under rotation). Every length is divided by L and every histogram is normalised to
//! sum 1, so the descriptor does not change under uniform scaling; nothing depends on
//! the coordinate axes, so it does not change under rotation (up to float rounding and
//! histogram bin edges). METHOD's optional probe entries
//! (plain-simplification error at two counts) are left out: they would cost two
//! extra simplifications per prediction.

use crate::geom::{cross, dot, norm, sub, sym3_eigen};
use crate::learn::rng::SplitMix64;
use crate::mesh::{frozen_faces, Topology};
use crate::{Error, Mesh, Result};

/// Number of descriptor entries.
pub const DESCRIPTOR_LEN: usize = 44;

/// Number of point pairs for the D2 histogram.
pub const D2_PAIRS: usize = 4096;

/// Seed of the D2 sampler (fixed: the descriptor is a function of the mesh only).
const D2_SEED: u64 = 0x5EED_D2D2;

/// Names of the descriptor entries, for reports.
pub fn names() -> Vec<String> {
    let mut n: Vec<String> = [
        "log10_faces",
        "log10_vertices",
        "euler",
        "boundary_loops",
        "components",
        "non_manifold_edge_fraction",
        "area_per_diag2",
        "sphericity",
        "pca_2_1",
        "pca_3_1",
        "mean_edge_per_diag",
        "edge_cv",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    n.extend((0..8).map(|i| format!("curvature_bin{i}")));
    n.push("curvature_mean".into());
    n.push("curvature_std".into());
    n.extend((0..8).map(|i| format!("dihedral_bin{i}")));
    n.extend((0..8).map(|i| format!("d2_bin{i}")));
    n.push("interest_per_node".into());
    n.extend((1..=4).map(|i| format!("frozen_fraction_ring{i}")));
    n.push("interest_nn_per_diag".into());
    n
}

/// Interest points of a mesh as the descriptor needs them.
#[derive(Debug, Clone, Copy)]
pub struct Interest<'a> {
    /// Interest vertices (mesh vertex indices).
    pub vertices: &'a [u32],
    /// Number of neural-gas nodes the detector used.
    pub nodes: usize,
}

/// The descriptor of `mesh` (see the module docs).
pub fn describe(mesh: &Mesh, topo: &Topology, interest: Option<Interest<'_>>) -> Result<Vec<f64>> {
    if topo.faces.is_empty() {
        return Err(Error::input("cannot describe a mesh without faces"));
    }
    let pos: Vec<[f64; 3]> = mesh.positions.iter().map(|p| p.map(|c| c as f64)).collect();
    let faces = &topo.faces;
    let areas: Vec<f64> = faces.iter().map(|f| tri_area(&pos, f)).collect();
    let area: f64 = areas.iter().sum();
    let diag = reference_length(&pos, faces, &areas, area);
    if diag.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
        || !diag.is_finite()
        || area.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
    {
        return Err(Error::input("mesh has zero or non-finite extent or area"));
    }
    let mut d = Vec::with_capacity(DESCRIPTOR_LEN);

    // Size and topology.
    d.push((faces.len() as f64).log10());
    d.push((topo.referenced_vertices.max(1) as f64).log10());
    d.push(topo.euler_characteristic() as f64);
    d.push(topo.boundary_loops.len() as f64);
    d.push(topo.component_count as f64);
    d.push(topo.non_manifold_edges.len() as f64 / topo.edges.len().max(1) as f64);

    // Global shape.
    d.push(area / (diag * diag));
    let sphericity = if topo.boundary_edges.is_empty() && area > 0.0 {
        let vol: f64 = faces
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|v| pos[v as usize]);
                dot(a, cross(b, c)) / 6.0
            })
            .sum();
        (36.0 * std::f64::consts::PI * vol * vol / area.powi(3)).min(1.5)
    } else {
        0.0
    };
    d.push(sphericity);
    let (r21, r31) = pca_ratios(&pos, faces, &areas, area);
    d.push(r21);
    d.push(r31);
    let lens: Vec<f64> = topo
        .edges
        .iter()
        .map(|&[a, b]| norm(sub(pos[a as usize], pos[b as usize])))
        .collect();
    let (m, s) = mean_std(&lens, None);
    d.push(m / diag);
    d.push(if m > 0.0 { s / m } else { 0.0 });

    // Curvature.
    let (hist, hm, hs) = curvature_histogram(&pos, topo, diag);
    d.extend(hist);
    d.push(hm);
    d.push(hs);

    // Dihedral angles.
    let mut dh = [0.0; 8];
    for (e, _) in topo.edges.iter().enumerate() {
        let fs = topo.edge_faces(e as u32);
        if fs.len() != 2 {
            continue;
        }
        let (f0, f1) = (fs[0] as usize, fs[1] as usize);
        let (n0, n1) = (tri_normal(&pos, &faces[f0]), tri_normal(&pos, &faces[f1]));
        if n0 == [0.0; 3] || n1 == [0.0; 3] {
            continue;
        }
        let ang = dot(n0, n1).clamp(-1.0, 1.0).acos().to_degrees();
        dh[bin(ang, 0.0, 180.0, 8)] += areas[f0] + areas[f1];
    }
    d.extend(normalised(dh));

    // D2.
    d.extend(d2_histogram(&pos, faces, &areas, diag));

    // Interest points.
    match interest {
        Some(ip) if !ip.vertices.is_empty() => {
            d.push(ip.vertices.len() as f64 / ip.nodes.max(1) as f64);
            for n in 1..=4 {
                let fr = frozen_faces(topo, &mesh.weld, ip.vertices, n)?;
                d.push(fr.iter().filter(|&&b| b).count() as f64 / faces.len() as f64);
            }
            d.push(mean_nn_distance(&pos, ip.vertices) / diag);
        }
        _ => d.extend([0.0; 6]),
    }
    debug_assert_eq!(d.len(), DESCRIPTOR_LEN);
    Ok(d)
}

/// Twice the largest distance of a face corner from the area-weighted centroid.
fn reference_length(pos: &[[f64; 3]], faces: &[[u32; 3]], areas: &[f64], area: f64) -> f64 {
    if area.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return 0.0;
    }
    let mut c = [0.0; 3];
    for (f, &w) in faces.iter().zip(areas) {
        for &v in f {
            for k in 0..3 {
                c[k] += w * pos[v as usize][k] / (3.0 * area);
            }
        }
    }
    let r = faces
        .iter()
        .flatten()
        .map(|&v| norm(sub(pos[v as usize], c)))
        .fold(0.0, f64::max);
    2.0 * r
}

fn pca_ratios(pos: &[[f64; 3]], faces: &[[u32; 3]], areas: &[f64], area: f64) -> (f64, f64) {
    if area <= 0.0 {
        return (0.0, 0.0);
    }
    let cen: Vec<[f64; 3]> = faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|v| pos[v as usize]);
            [
                (a[0] + b[0] + c[0]) / 3.0,
                (a[1] + b[1] + c[1]) / 3.0,
                (a[2] + b[2] + c[2]) / 3.0,
            ]
        })
        .collect();
    let mut mean = [0.0; 3];
    for (c, &w) in cen.iter().zip(areas) {
        for k in 0..3 {
            mean[k] += w * c[k] / area;
        }
    }
    let mut cov = [[0.0; 3]; 3];
    for (c, &w) in cen.iter().zip(areas) {
        let d = sub(*c, mean);
        for i in 0..3 {
            for j in 0..3 {
                cov[i][j] += w * d[i] * d[j] / area;
            }
        }
    }
    // Eigenvalues in decreasing order.
    let (ascending, _) = sym3_eigen(cov);
    let ev = [ascending[2], ascending[1], ascending[0]];
    if ev[0] <= 0.0 {
        return (0.0, 0.0);
    }
    (ev[1].max(0.0) / ev[0], ev[2].max(0.0) / ev[0])
}

fn curvature_histogram(pos: &[[f64; 3]], topo: &Topology, diag: f64) -> (Vec<f64>, f64, f64) {
    let n = topo.vertex_count();
    let mut lap = vec![[0.0f64; 3]; n];
    let mut vert_area = vec![0.0f64; n];
    for f in &topo.faces {
        let p = f.map(|v| pos[v as usize]);
        let a = norm(cross(sub(p[1], p[0]), sub(p[2], p[0]))) / 2.0;
        if a <= 0.0 {
            continue;
        }
        for i in 0..3 {
            vert_area[f[i] as usize] += a / 3.0;
            // The angle at corner i weighs the opposite edge (j, k).
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            let u = sub(p[j], p[i]);
            let w = sub(p[k], p[i]);
            let cot = dot(u, w) / norm(cross(u, w));
            let e = sub(p[k], p[j]);
            for c in 0..3 {
                lap[f[j] as usize][c] += cot * e[c];
                lap[f[k] as usize][c] -= cot * e[c];
            }
        }
    }
    // Exclude boundary and non-manifold vertices.
    let mut excluded = vec![false; n];
    for &e in topo.boundary_edges.iter().chain(&topo.non_manifold_edges) {
        let [a, b] = topo.edges[e as usize];
        excluded[a as usize] = true;
        excluded[b as usize] = true;
    }
    for &v in &topo.non_manifold_vertices {
        excluded[v as usize] = true;
    }
    let mut vals = Vec::new();
    let mut wts = Vec::new();
    for v in 0..n {
        if excluded[v] || vert_area[v] <= 0.0 {
            continue;
        }
        let h = norm(lap[v]) / (4.0 * vert_area[v]);
        vals.push((h * diag).max((-3.0f64).exp()).ln());
        wts.push(vert_area[v]);
    }
    let mut hist = [0.0; 8];
    for (&x, &w) in vals.iter().zip(&wts) {
        hist[bin(x, -2.0, 6.0, 8)] += w;
    }
    let (m, s) = mean_std(&vals, Some(&wts));
    (normalised(hist).to_vec(), m, s)
}

fn d2_histogram(pos: &[[f64; 3]], faces: &[[u32; 3]], areas: &[f64], diag: f64) -> [f64; 8] {
    let mut cdf = Vec::with_capacity(areas.len());
    let mut acc = 0.0;
    for &a in areas {
        acc += a;
        cdf.push(acc);
    }
    if acc <= 0.0 {
        return [0.0; 8];
    }
    let mut rng = SplitMix64::new(D2_SEED);
    let sample = |rng: &mut SplitMix64| -> [f64; 3] {
        let t = rng.next_f64() * acc;
        let fi = cdf.partition_point(|&c| c <= t).min(faces.len() - 1);
        let [a, b, c] = faces[fi].map(|v| pos[v as usize]);
        let (mut r1, mut r2) = (rng.next_f64(), rng.next_f64());
        if r1 + r2 > 1.0 {
            r1 = 1.0 - r1;
            r2 = 1.0 - r2;
        }
        [0, 1, 2].map(|k| a[k] + r1 * (b[k] - a[k]) + r2 * (c[k] - a[k]))
    };
    let mut h = [0.0; 8];
    for _ in 0..D2_PAIRS {
        let p = sample(&mut rng);
        let q = sample(&mut rng);
        h[bin(norm(sub(p, q)) / diag, 0.0, 1.0, 8)] += 1.0;
    }
    normalised(h)
}

fn mean_nn_distance(pos: &[[f64; 3]], verts: &[u32]) -> f64 {
    let mut v: Vec<u32> = verts.to_vec();
    v.sort_unstable();
    v.dedup();
    if v.len() < 2 {
        return 0.0;
    }
    let mut sum = 0.0;
    for &a in &v {
        let pa = pos[a as usize];
        let best = v
            .iter()
            .filter(|&&b| b != a)
            .map(|&b| norm(sub(pa, pos[b as usize])))
            .fold(f64::INFINITY, f64::min);
        sum += best;
    }
    sum / v.len() as f64
}

fn bin(x: f64, lo: f64, hi: f64, n: usize) -> usize {
    let t = ((x - lo) / (hi - lo) * n as f64).floor();
    if t.is_nan() || t < 0.0 {
        0
    } else {
        (t as usize).min(n - 1)
    }
}

fn normalised<const N: usize>(h: [f64; N]) -> [f64; N] {
    let s: f64 = h.iter().sum();
    if s > 0.0 {
        h.map(|v| v / s)
    } else {
        h
    }
}

fn mean_std(x: &[f64], w: Option<&[f64]>) -> (f64, f64) {
    if x.is_empty() {
        return (0.0, 0.0);
    }
    let weight = |i: usize| w.map_or(1.0, |w| w[i]);
    let total: f64 = (0..x.len()).map(weight).sum();
    if total <= 0.0 {
        return (0.0, 0.0);
    }
    let m = (0..x.len()).map(|i| weight(i) * x[i]).sum::<f64>() / total;
    let v = (0..x.len())
        .map(|i| weight(i) * (x[i] - m).powi(2))
        .sum::<f64>()
        / total;
    (m, v.sqrt())
}

fn tri_area(pos: &[[f64; 3]], f: &[u32; 3]) -> f64 {
    let [a, b, c] = f.map(|v| pos[v as usize]);
    norm(cross(sub(b, a), sub(c, a))) / 2.0
}

fn tri_normal(pos: &[[f64; 3]], f: &[u32; 3]) -> [f64; 3] {
    let [a, b, c] = f.map(|v| pos[v as usize]);
    let n = cross(sub(b, a), sub(c, a));
    let l = norm(n);
    if l > 0.0 {
        n.map(|x| x / l)
    } else {
        [0.0; 3]
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A torus with `n × m` quads split into triangles: closed, genus 1,
    /// V = n·m, F = 2·n·m. Radii R = 2, r = 0.7, with a bump so it is not symmetric.
    pub(crate) fn torus(n: u32, m: u32) -> Mesh {
        let mut pos = Vec::new();
        for i in 0..n {
            let u = i as f32 / n as f32 * std::f32::consts::TAU;
            for j in 0..m {
                let v = j as f32 / m as f32 * std::f32::consts::TAU;
                let r = 0.7 + 0.15 * (3.0 * u).sin() * v.cos();
                pos.push([
                    (2.0 + r * v.cos()) * u.cos(),
                    (2.0 + r * v.cos()) * u.sin(),
                    1.3 * r * v.sin(),
                ]);
            }
        }
        let id = |i: u32, j: u32| (i % n) * m + (j % m);
        let mut faces = Vec::new();
        for i in 0..n {
            for j in 0..m {
                faces.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                faces.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        Mesh::from_triangles(pos, faces)
    }

    fn transformed(mesh: &Mesh, s: f32, t: [f32; 3]) -> Mesh {
        // Rotation: unit quaternion (0.5, 0.5, 0.5, 0.5) = 120° about (1,1,1), which
        // maps (x, y, z) to (z, x, y) exactly, composed with an arbitrary 0.7 rad turn
        // about z.
        let (c, sn) = (0.7f32.cos(), 0.7f32.sin());
        let mut m = mesh.clone();
        for p in &mut m.positions {
            let [x, y, z] = *p;
            let (x, y, z) = (z, x, y);
            let (x, y) = (c * x - sn * y, sn * x + c * y);
            *p = [s * x + t[0], s * y + t[1], s * z + t[2]];
        }
        m
    }

    #[test]
    fn invariant_under_scale_rotation_and_translation() {
        let mesh = torus(48, 24);
        let topo = Topology::build(&mesh).unwrap();
        let ip: Vec<u32> = (0..mesh.vertex_count() as u32).step_by(37).collect();
        let interest = Interest {
            vertices: &ip,
            nodes: 100,
        };
        let a = describe(&mesh, &topo, Some(interest)).unwrap();
        assert_eq!(a.len(), DESCRIPTOR_LEN);
        assert_eq!(names().len(), DESCRIPTOR_LEN);
        for (s, t) in [(3.7f32, [10.0f32, -4.0, 2.5]), (0.013, [0.0, 0.0, 0.0])] {
            let m2 = transformed(&mesh, s, t);
            let b = describe(&m2, &Topology::build(&m2).unwrap(), Some(interest)).unwrap();
            for (i, (x, y)) in a.iter().zip(&b).enumerate() {
                // f32 coordinates are rounded after the transform: allow a small
                // relative error, plus a histogram sample or two moving across a bin edge.
                let tol = 1e-4 * x.abs().max(1.0) + 2.0 / D2_PAIRS as f64;
                assert!((x - y).abs() <= tol, "{} differs: {x} vs {y}", names()[i]);
            }
        }
    }

    #[test]
    fn hand_checked_entries_of_a_torus() {
        let mesh = torus(48, 24);
        let topo = Topology::build(&mesh).unwrap();
        let d = describe(&mesh, &topo, None).unwrap();
        let n = names();
        let at = |name: &str| d[n.iter().position(|x| x == name).unwrap()];
        assert!((at("log10_faces") - (2304f64).log10()).abs() < 1e-12);
        assert!((at("log10_vertices") - (1152f64).log10()).abs() < 1e-12);
        assert_eq!(at("euler"), 0.0); // genus 1
        assert_eq!(at("boundary_loops"), 0.0);
        assert_eq!(at("components"), 1.0);
        assert_eq!(at("non_manifold_edge_fraction"), 0.0);
        // A flattish ring: λ₂ ≈ λ₁ (rotational symmetry in the xy plane), λ₃ small.
        assert!(at("pca_2_1") > 0.9 && at("pca_3_1") < 0.2, "{d:?}");
        // Closed, so sphericity is defined, and a torus is far from a ball.
        assert!(at("sphericity") > 0.05 && at("sphericity") < 0.8);
        for (prefix, len) in [("curvature_bin", 8), ("dihedral_bin", 8), ("d2_bin", 8)] {
            let s: f64 = (0..len).map(|i| at(&format!("{prefix}{i}"))).sum();
            assert!((s - 1.0).abs() < 1e-12, "{prefix} sums to {s}");
        }
        // No interest points: the last six entries are zero.
        assert!(d[DESCRIPTOR_LEN - 6..].iter().all(|&x| x == 0.0));
    }

    #[test]
    fn interest_entries_are_fractions() {
        let mesh = torus(20, 10);
        let topo = Topology::build(&mesh).unwrap();
        let ip = [0u32, 55, 120];
        let d = describe(
            &mesh,
            &topo,
            Some(Interest {
                vertices: &ip,
                nodes: 30,
            }),
        )
        .unwrap();
        let tail = &d[DESCRIPTOR_LEN - 6..];
        assert!((tail[0] - 0.1).abs() < 1e-15);
        // Each vertex of this regular triangulation has 6 faces; three far-apart
        // interest vertices freeze 18 of 400 faces at n = 1.
        assert!((tail[1] - 18.0 / 400.0).abs() < 1e-15, "{tail:?}");
        assert!(tail[1] < tail[2] && tail[2] < tail[3] && tail[3] < tail[4]);
        assert!(tail[5] > 0.0);
    }

    #[test]
    fn degenerate_input_is_an_error() {
        let m = Mesh::from_triangles(vec![[0.0; 3]; 3], vec![[0, 1, 2]]);
        assert!(describe(&m, &Topology::build(&m).unwrap(), None).is_err());
    }
}
