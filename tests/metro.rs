//! Metro error: analytic cases, symmetry, determinism across thread counts, errors.

use densify::mesh::shapes::icosphere;
use densify::metro::{
    metro, sample_points, sample_points_with, FaceSampling, MetroOptions, Reference, Region,
    Sampling,
};
use densify::Mesh;

/// A regular grid of `n × n` squares over [0, s]², each split by a diagonal
/// (alternating direction when `alternate`), at height `z`.
fn grid(n: u32, s: f32, z: f32, alternate: bool) -> Mesh {
    let mut pos = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            pos.push([s * i as f32 / n as f32, s * j as f32 / n as f32, z]);
        }
    }
    let id = |i: u32, j: u32| j * (n + 1) + i;
    let mut faces = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if alternate && (i + j) % 2 == 1 {
                faces.push([a, b, d]);
                faces.push([b, c, d]);
            } else {
                faces.push([a, b, c]);
                faces.push([a, c, d]);
            }
        }
    }
    Mesh::from_triangles(pos, faces)
}

fn scaled(m: &Mesh, s: f32) -> Mesh {
    let mut out = m.clone();
    for p in &mut out.positions {
        *p = p.map(|x| x * s);
    }
    out
}

fn norm(p: [f64; 3]) -> f64 {
    (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt()
}

/// Smallest and largest distance from the origin of any point of the mesh surface:
/// the minimum over faces of the distance to the face (vertices are outside the
/// origin's face region only if the face plane is far) and the largest vertex norm.
/// For a convex polyhedron around the origin the nearest point of each face is the foot
/// of the perpendicular when it falls inside the face.
fn radial_range(m: &Mesh) -> (f64, f64) {
    let mut rmin = f64::INFINITY;
    let mut rmax: f64 = 0.0;
    for f in &m.faces {
        let [a, b, c] = f.map(|v| m.positions[v as usize].map(f64::from));
        let (q, _) = densify::metro::closest_point_on_triangle([0.0; 3], a, b, c);
        rmin = rmin.min(norm(q));
        for p in [a, b, c] {
            rmax = rmax.max(norm(p));
        }
    }
    (rmin, rmax)
}

#[test]
fn plane_against_parallel_offset_plane() {
    // Different tessellations of the same square, 0.25 apart: every sample of either
    // plane is exactly 0.25 from the other (the foot of the perpendicular is always
    // inside the other square).
    let a = grid(7, 1.0, 0.0, false);
    let b = grid(3, 1.0, 0.25, true);
    let r = metro(&a, &b, &MetroOptions::default()).unwrap();
    for d in [r.forward, r.backward] {
        for v in [d.max, d.mean, d.rms] {
            assert!((v - 0.25).abs() < 1e-12, "{d:?}");
        }
    }
    assert!((r.hausdorff - 0.25).abs() < 1e-12);
    // Relative to A's diagonal √2.
    assert!((r.bbox_diagonal - 2f64.sqrt()).abs() < 1e-12);
    assert!((r.relative.hausdorff - 0.25 / 2f64.sqrt()).abs() < 1e-12);
    // Default target: 10 × the larger face count (98 faces), minus the vertex samples
    // that Metro subtracts twice.
    assert_eq!(r.target_samples, 980);
    let c = r.sample_counts.forward;
    assert_eq!(c.vertex, 64);
    assert_eq!(r.samples.forward, c.total());
    assert!(c.edge > 0 && c.face > 0);
    // Metro subtracts the vertex samples twice: total ≤ 980 − 64, short by the final
    // carry of the face lattices only.
    assert!(c.total() <= 916 && c.total() >= 900, "{c:?}");
}

#[test]
fn sphere_against_scaled_sphere_within_the_tessellation_bound() {
    // A (radius 1) and B = 1.1·A, both convex inscribed polyhedra around the origin.
    // Every point p of A has |p| ∈ [r0, r1] and every point q of B has |q| ∈ [s0, s1]
    // (nearest and farthest surface points from the centre; s ≈ 1.1·r, and r0 ≥ the
    // distance of the centre to the plane of the largest face, 1 − O(h²)). So each
    // sample distance lies in [s0 − r1, s1 − r0] in both directions: the triangle
    // inequality bounds it below, the radial ray through the sample (which meets the
    // other surface between radius r0 and s1) bounds it above. The exact sphere answer
    // is |1 − 1.1| = 0.1.
    let a = icosphere(4, 1.0);
    let b = scaled(&a, 1.1);
    // Computed from the stored (f32) meshes, so rounding of B's coordinates is covered.
    let (r0, r1) = radial_range(&a);
    let (s0, s1) = radial_range(&b);
    assert!(r1 <= 1.0 + 1e-6 && r0 > 0.99, "{r0} {r1}");
    let (lo, hi) = (s0 - r1, s1 - r0);
    assert!(hi - lo < 0.01);
    let r = metro(&a, &b, &MetroOptions::default()).unwrap();
    for d in [r.forward, r.backward] {
        for v in [d.max, d.mean, d.rms] {
            assert!(v >= lo - 1e-9 && v <= hi + 1e-9, "{v} not in [{lo}, {hi}]");
        }
        assert!(d.mean <= d.rms && d.rms <= d.max);
    }
    assert!((r.forward.mean - 0.1).abs() < 0.01);
}

#[test]
fn a_mesh_against_itself_is_zero() {
    let a = icosphere(2, 1.0);
    let r = metro(&a, &a, &MetroOptions::default()).unwrap();
    assert!(r.hausdorff < 1e-12, "{r:?}");
    assert!(r.forward.mean < 1e-13 && r.backward.rms < 1e-13);
}

#[test]
fn swapping_the_meshes_swaps_the_directions() {
    let a = icosphere(2, 1.0);
    let b = grid(6, 1.5, 0.3, true);
    let ab = metro(&a, &b, &MetroOptions::default()).unwrap();
    let ba = metro(&b, &a, &MetroOptions::default()).unwrap();
    assert_eq!(ab.forward, ba.backward);
    assert_eq!(ab.backward, ba.forward);
    assert_eq!(ab.hausdorff, ba.hausdorff);
    assert_eq!(ab.samples.forward, ba.samples.backward);
}

#[test]
fn identical_results_with_one_and_two_threads() {
    let a = icosphere(3, 1.0);
    let mut b = icosphere(1, 1.0);
    // Perturb B so that distances vary.
    for (i, p) in b.positions.iter_mut().enumerate() {
        let s = 1.0 + 0.05 * ((i * 7 % 5) as f32 - 2.0);
        *p = p.map(|x| x * s);
    }
    let opts = MetroOptions {
        samples: Some(200_000),
        per_vertex_error: true,
        region: Some(Region {
            centers: vec![[1.0, 0.0, 0.0], [0.0, 0.0, -1.0]],
            radius: 0.5,
        }),
        ..MetroOptions::default()
    };
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| metro(&a, &b, &opts).unwrap())
    };
    let one = run(1);
    let two = run(2);
    assert_eq!(one, two);
    // Bit-identical, not just equal within rounding.
    assert_eq!(one.forward.mean.to_bits(), two.forward.mean.to_bits());
    assert_eq!(one.backward.rms.to_bits(), two.backward.rms.to_bits());
    assert!(one.samples.forward > 150_000);
}

#[test]
fn reference_reuse_equals_one_shot() {
    let a = icosphere(3, 1.0);
    let reference = Reference::new(&a).unwrap();
    for level in 0..3 {
        let b = icosphere(level, 1.0);
        let opts = MetroOptions::default();
        assert_eq!(
            reference.compare(&b, &opts).unwrap(),
            metro(&a, &b, &opts).unwrap()
        );
    }
    assert!((reference.distance([0.0, 0.0, 3.0]) - 2.0).abs() < 1e-6);
    // A reference for few queries gets the Morton-order tree: the same numbers.
    let light = Reference::for_queries(&a, 1000).unwrap();
    for level in 0..3 {
        let b = icosphere(level, 1.0);
        let opts = MetroOptions {
            samples: Some(3000),
            ..MetroOptions::default()
        };
        assert_eq!(
            light.compare(&b, &opts).unwrap(),
            reference.compare(&b, &opts).unwrap()
        );
    }
}

/// Face samples only, placed by stratified Monte Carlo.
fn stratified(samples: u64, seed: u64) -> MetroOptions {
    MetroOptions {
        samples: Some(samples),
        sampling: Sampling {
            vertices: false,
            edges: false,
            faces: true,
        },
        face_sampling: FaceSampling::Stratified { seed },
        ..MetroOptions::default()
    }
}

#[test]
fn stratified_samples_estimate_the_area_averages() {
    // A: the unit right triangle in z = 0, cut into 16 equal triangles. B: a large
    // triangle in the plane z = x. The distance from (x, y, 0) to that plane is
    // x / √2; over the triangle E[x] = 1/3 and E[x²] = 1/6, so mean = 1 / (3√2) ≈
    // 0.2357, RMS = √(1/12) ≈ 0.2887, and the largest value 1/√2 is at (1, 0).
    let n = 4u32;
    let mut pos = Vec::new();
    let mut id = std::collections::HashMap::new();
    for j in 0..=n {
        for i in 0..=n - j {
            id.insert((i, j), pos.len() as u32);
            pos.push([i as f32 / n as f32, j as f32 / n as f32, 0.0]);
        }
    }
    let mut faces = Vec::new();
    for j in 0..n {
        for i in 0..n - j {
            faces.push([id[&(i, j)], id[&(i + 1, j)], id[&(i, j + 1)]]);
            if i + j + 1 < n {
                faces.push([id[&(i + 1, j)], id[&(i + 1, j + 1)], id[&(i, j + 1)]]);
            }
        }
    }
    assert_eq!(faces.len(), 16);
    let a = Mesh::from_triangles(pos, faces);
    let b = Mesh::from_triangles(
        vec![[-10.0, -10.0, -10.0], [10.0, -10.0, 10.0], [0.0, 10.0, 0.0]],
        vec![[0, 1, 2]],
    );
    let (mean, rms, max) = (
        1.0 / (3.0 * 2f64.sqrt()),
        (1.0f64 / 12.0).sqrt(),
        0.5f64.sqrt(),
    );
    for seed in [1, 2] {
        let r = metro(&a, &b, &stratified(20_000, seed)).unwrap();
        assert_eq!(
            r.sample_counts.forward.vertex + r.sample_counts.forward.edge,
            0
        );
        let n = r.samples.forward;
        assert!((19_990..=20_000).contains(&n), "{n}");
        // Monte Carlo standard error of the mean here is about 0.5 %.
        assert!(
            (r.forward.mean - mean).abs() < 0.02 * mean,
            "{:?}",
            r.forward
        );
        assert!((r.forward.rms - rms).abs() < 0.02 * rms, "{:?}", r.forward);
        assert!(r.forward.max <= max + 1e-6 && r.forward.max > 0.97 * max);
    }
    // Stratified: a target of one sample per (equal-area) face puts exactly one
    // sample into every face.
    let one_each = sample_points_with(
        &a,
        16,
        stratified(0, 0).sampling,
        FaceSampling::Stratified { seed: 9 },
    )
    .unwrap();
    assert_eq!(one_each.len(), 16);
    for f in &a.faces {
        let [p0, p1, p2] = f.map(|v| a.positions[v as usize].map(f64::from));
        let inside = |q: &[f64; 3]| {
            let cross = |u: [f64; 3], v: [f64; 3], w: &[f64; 3]| {
                (v[0] - u[0]) * (w[1] - u[1]) - (v[1] - u[1]) * (w[0] - u[0])
            };
            let s = cross(p0, p1, &p2).signum();
            [cross(p0, p1, q), cross(p1, p2, q), cross(p2, p0, q)]
                .iter()
                .all(|&c| c * s > 0.0)
        };
        assert_eq!(one_each.iter().filter(|q| inside(q)).count(), 1, "{f:?}");
    }
    // Different seeds give different sample sets; the same seed the same one.
    let draw = |seed| {
        sample_points_with(
            &a,
            500,
            stratified(0, 0).sampling,
            FaceSampling::Stratified { seed },
        )
        .unwrap()
    };
    let (s1, s1b, s2) = (draw(1), draw(1), draw(2));
    assert_eq!(s1, s1b);
    assert_ne!(s1, s2);
    // Every sample lies on A: in z = 0, inside the triangle.
    for p in &s1 {
        assert!(
            p[2] == 0.0 && p[0] >= 0.0 && p[1] >= 0.0 && p[0] + p[1] <= 1.0 + 1e-12,
            "{p:?}"
        );
    }
}

#[test]
fn drawn_forward_samples_give_the_same_result() {
    let a = icosphere(3, 1.0);
    let reference = Reference::new(&a).unwrap();
    for opts in [
        stratified(5_000, 7),
        MetroOptions {
            samples: Some(5_000),
            ..MetroOptions::default()
        },
    ] {
        let target = 5_000;
        let drawn = reference.forward_samples(target, opts.sampling, opts.face_sampling);
        assert!(!drawn.is_empty());
        for level in 0..3 {
            let b = icosphere(level, 1.0);
            let fresh = reference.compare(&b, &opts).unwrap();
            let reused = reference.compare_using(&b, &drawn, &opts).unwrap();
            assert_eq!(fresh, reused);
            assert_eq!(fresh.forward.mean.to_bits(), reused.forward.mean.to_bits());
            assert_eq!(drawn.len() as u64, fresh.samples.forward);
        }
        // Samples drawn for another target are refused.
        let other = MetroOptions {
            samples: Some(4_000),
            ..opts.clone()
        };
        let e = reference
            .compare_using(&icosphere(1, 1.0), &drawn, &other)
            .unwrap_err();
        assert!(
            e.to_string()
                .contains("forward samples were drawn for 5000"),
            "{e}"
        );
    }
}

#[test]
fn stratified_results_do_not_depend_on_threads() {
    let a = icosphere(3, 1.0);
    let b = icosphere(1, 1.0);
    let opts = stratified(30_000, 3);
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| metro(&a, &b, &opts).unwrap())
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one, two);
    assert_eq!(one.backward.rms.to_bits(), two.backward.rms.to_bits());
}

#[test]
fn coarser_approximations_have_larger_errors() {
    let a = icosphere(4, 1.0);
    let reference = Reference::new(&a).unwrap();
    let errs: Vec<f64> = (0..4)
        .map(|l| {
            reference
                .compare(&icosphere(l, 1.0), &MetroOptions::default())
                .unwrap()
                .forward
                .mean
        })
        .collect();
    assert!(errs.windows(2).all(|w| w[0] > w[1]), "{errs:?}");
}

#[test]
fn region_errors_count_only_samples_near_the_centers() {
    // A: flat square at z = 0. B: same square, but the half x > 0.5 lifted to 0.1
    // (a separate piece, so B is multi-component and open).
    let a = grid(8, 1.0, 0.0, false);
    let left = grid(4, 1.0, 0.0, false);
    let mut b = left.clone();
    for p in &mut b.positions {
        p[0] *= 0.5;
    }
    let mut right = b.clone();
    for p in &mut right.positions {
        p[0] += 0.5;
        p[2] = 0.1;
    }
    let off = b.positions.len() as u32;
    b.positions.extend(right.positions);
    b.faces
        .extend(right.faces.iter().map(|f| f.map(|v| v + off)));
    b.file_vertex_count = b.positions.len();
    // A region around the left half's centre: forward distances there are 0.
    let opts = MetroOptions {
        region: Some(Region {
            centers: vec![[0.2, 0.5, 0.0]],
            radius: 0.15,
        }),
        per_vertex_error: true,
        ..MetroOptions::default()
    };
    let r = metro(&a, &b, &opts).unwrap();
    let reg = r.region.as_ref().unwrap();
    assert!(reg.samples.forward > 0 && reg.samples.forward < r.samples.forward);
    assert!(reg.forward.unwrap().max < 1e-12);
    // Overall, the right half of A is 0.1 below B.
    assert!((r.forward.max - 0.1).abs() < 1e-6);
    // Per-vertex errors of B: 0 on the left piece, 0.1 on the right one.
    let pv = r.per_vertex_error.as_ref().unwrap();
    assert_eq!(pv.len(), b.positions.len());
    assert!(pv[..off as usize].iter().all(|&d| d < 1e-12));
    assert!(pv[off as usize..].iter().all(|&d| (d - 0.1).abs() < 1e-6));
    // A region away from both meshes has no samples.
    let far = MetroOptions {
        region: Some(Region {
            centers: vec![[5.0, 5.0, 5.0]],
            radius: 0.1,
        }),
        ..MetroOptions::default()
    };
    let r = metro(&a, &b, &far).unwrap();
    let reg = r.region.unwrap();
    assert_eq!(reg.samples.forward, 0);
    assert!(reg.forward.is_none() && reg.hausdorff.is_none());
}

#[test]
fn works_on_non_manifold_meshes() {
    // Three triangles sharing one edge (non-manifold), against a flat square.
    let a = Mesh::from_triangles(
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.5, 1.0, 0.0],
            [0.5, -1.0, 0.0],
            [0.5, 0.0, 1.0],
        ],
        vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]],
    );
    let b = grid(2, 1.0, 0.0, false);
    let r = metro(&a, &b, &MetroOptions::default()).unwrap();
    // The fin [0,1,4] reaches height 1 above the square: max forward error is 1 at
    // its apex (0.5, 0, 1), whose closest point on the square is (0.5, 0, 0).
    assert!((r.forward.max - 1.0).abs() < 1e-12);
}

#[test]
fn seam_copies_are_sampled_once() {
    let a = grid(2, 1.0, 0.0, false);
    // Same surface with vertex 4 (the centre) split into a seam copy used by half the
    // faces.
    let mut b = a.clone();
    b.positions.push(b.positions[4]);
    for f in b.faces.iter_mut().take(4) {
        for v in f.iter_mut() {
            if *v == 4 {
                *v = 9;
            }
        }
    }
    b.weld = (0..9).chain([4]).collect();
    let ra = metro(&a, &a, &MetroOptions::default()).unwrap();
    let rb = metro(&b, &b, &MetroOptions::default()).unwrap();
    assert_eq!(ra.sample_counts, rb.sample_counts);
    assert_eq!(
        sample_points(&a, 100, Sampling::default()).unwrap(),
        sample_points(&b, 100, Sampling::default()).unwrap()
    );
}

#[test]
fn clear_errors_for_unusable_input() {
    let good = grid(2, 1.0, 0.0, false);
    let empty = Mesh::default();
    let msg = |r: densify::Result<_>| {
        format!(
            "{}",
            r.map(|_: densify::metro::MetroReport| ()).unwrap_err()
        )
    };
    assert!(msg(metro(&empty, &good, &MetroOptions::default()))
        .contains("reference mesh: the mesh has no faces"));
    assert!(msg(metro(&good, &empty, &MetroOptions::default()))
        .contains("compared mesh: the mesh has no faces"));
    let flat = Mesh::from_triangles(
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
        vec![[0, 1, 2]],
    );
    assert!(msg(metro(&flat, &good, &MetroOptions::default())).contains("no area"));
    let mut nan = good.clone();
    nan.positions[0][1] = f32::NAN;
    assert!(msg(metro(&good, &nan, &MetroOptions::default())).contains("NaN"));
    let mut bad_index = good.clone();
    bad_index.faces[0][2] = 99;
    assert!(msg(metro(&bad_index, &good, &MetroOptions::default())).contains("vertex 99"));
    let none = MetroOptions {
        sampling: Sampling {
            vertices: false,
            edges: false,
            faces: false,
        },
        ..MetroOptions::default()
    };
    assert!(msg(metro(&good, &good, &none)).contains("no samples"));
    let bad_region = MetroOptions {
        region: Some(Region {
            centers: vec![],
            radius: f64::NAN,
        }),
        ..MetroOptions::default()
    };
    assert!(msg(metro(&good, &good, &bad_region)).contains("radius"));
}

#[test]
fn json_has_the_documented_shape() {
    let a = grid(3, 1.0, 0.0, false);
    let b = grid(2, 1.0, 0.5, false);
    let r = metro(&a, &b, &MetroOptions::default()).unwrap();
    let v = serde_json::to_value(&r).unwrap();
    for dir in ["forward", "backward"] {
        for k in ["max", "mean", "rms"] {
            assert!(v[dir][k].is_f64(), "{dir}.{k}");
            assert!(v["relative"][dir][k].is_f64());
        }
        assert!(v["samples"][dir].is_u64());
    }
    assert!(v["hausdorff"].is_f64() && v["bbox_diagonal"].is_f64());
    assert!(v["relative"]["hausdorff"].is_f64());
    assert!(v.get("region").is_none() && v.get("per_vertex_error").is_none());
}
