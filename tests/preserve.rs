//! Importance-weighted simplification, the preserve modes of the LOD builder, and the
//! error-where-people-look measure.

mod common;

use densify::detect::Detection;
use densify::ipbench::roi;
use densify::lod::builder::{self, LodOptions, Preserve};
use densify::lod::importance::{self, WeightOptions, WeightSource};
use densify::lod::predictor::Predictor;
use densify::simplify::check::check_result;
use densify::simplify::{Simplifier, SimplifyOptions};
use densify::Mesh;

fn run(mesh: &Mesh, weights: &[f32], faces: usize) -> densify::simplify::Simplified {
    let opts = SimplifyOptions::default().faces(faces);
    let mut s = Simplifier::weighted(mesh, None, &[], weights, &opts).unwrap();
    s.run_to(faces, &mut |_| true).unwrap();
    s.snapshot()
}

/// Vertices of `m` within `r` of `c`.
fn count_near(m: &Mesh, c: [f32; 3], r: f32) -> usize {
    m.positions
        .iter()
        .filter(|p| (0..3).map(|k| (p[k] - c[k]).powi(2)).sum::<f32>() <= r * r)
        .count()
}

#[test]
fn a_weighted_region_keeps_more_vertices_than_the_same_region_unweighted() {
    let mesh = common::sphere(4); // 5120 faces
    let pole = [0.0f32, 0.0, 1.0];
    let field = importance::field(&mesh, &[pole], 0.15).unwrap();
    let weighted = run(&mesh, &importance::weights(&field, 30.0, 1.0), 400);
    let plain = run(&mesh, &[], 400);
    for out in [&weighted, &plain] {
        check_result(&mesh, &[], out).unwrap();
        assert!(out.target_reached && out.faces_out <= 400 && out.faces_out >= 398);
    }
    let (w, p) = (
        count_near(&weighted.mesh, pole, 0.4),
        count_near(&plain.mesh, pole, 0.4),
    );
    assert!(
        w > 2 * p,
        "weighted keeps {w} vertices near the pole, plain {p}"
    );
}

#[test]
fn uniform_weights_change_nothing() {
    // Scaling every quadric by a power of two scales every cost exactly: the same
    // collapses in the same order, the same mesh bit for bit.
    let mesh = common::torus(40, 24, 0.3);
    let plain = run(&mesh, &[], 300);
    let four = run(&mesh, &vec![4.0; mesh.positions.len()], 300);
    assert_eq!(plain.mesh.positions, four.mesh.positions);
    assert_eq!(plain.mesh.faces, four.mesh.faces);
}

#[test]
fn bad_weights_are_refused_with_the_vertex_named() {
    let mesh = common::sphere(2);
    let opts = SimplifyOptions::default().faces(50);
    let mut w = vec![1.0f32; mesh.positions.len()];
    w[7] = f32::NAN;
    let e = Simplifier::weighted(&mesh, None, &[], &w, &opts)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("vertex 7"), "{e}");
    w[7] = 0.0;
    assert!(Simplifier::weighted(&mesh, None, &[], &w, &opts).is_err());
    let e = Simplifier::weighted(&mesh, None, &[], &[1.0; 3], &opts)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("3 entries"), "{e}");
}

fn lod_options(preserve: Preserve, faces: Vec<usize>) -> LodOptions {
    LodOptions {
        faces: Some(faces),
        preserve,
        metro_samples: Some(20_000),
        ..LodOptions::default()
    }
}

#[test]
fn weight_mode_freezes_nothing_meets_the_budget_and_keeps_manifoldness() {
    let mesh = common::torus(60, 40, 0.3); // 4800 faces
    let det = Detection::from_vertices(&mesh, &[0, 800, 1600]).unwrap();
    let w = WeightOptions {
        radius: 0.1,
        strength: 20.0,
        source: WeightSource::Points,
        sharpen: 1.0,
    };
    let opts = LodOptions {
        detection: Some(det),
        ..lod_options(Preserve::Weight(w), vec![2000, 1000, 500])
    };
    let set = builder::build(&mesh, &opts, &Predictor::Midpoints, &mut |_| true).unwrap();
    for (l, want) in set.levels.iter().zip([2000, 1000, 500]) {
        assert_eq!(l.spec.ring, 0);
        assert_eq!(l.result.frozen_faces, 0);
        assert!(l.result.faces_out <= want && l.result.faces_out + 2 >= want);
        check_result(&mesh, &[], &l.result).unwrap();
    }
}

#[test]
fn freeze_mode_keeps_its_rings_bit_identical() {
    let mesh = common::torus(60, 40, 0.3);
    let det = Detection::from_vertices(&mesh, &[0, 1200]).unwrap();
    let opts = LodOptions {
        detection: Some(det),
        rings: Some(vec![2]),
        ..lod_options(Preserve::Freeze, vec![2000, 1000])
    };
    let set = builder::build(&mesh, &opts, &Predictor::Midpoints, &mut |_| true).unwrap();
    let topo = densify::mesh::Topology::build(&mesh).unwrap();
    let frozen = densify::mesh::frozen_faces(&topo, &mesh.weld_ids(), &[0, 1200], 2).unwrap();
    for l in &set.levels {
        assert!(l.result.frozen_faces > 0);
        check_result(&mesh, &frozen, &l.result).unwrap();
    }
}

/// A flat n×n grid on the unit square.
fn plane(n: usize, z: f32) -> Mesh {
    common::grid(n, |_, _| z)
}

#[test]
fn the_measure_on_shifted_planes_has_a_known_answer() {
    // The original is the unit square; the "levels" are copies shifted by 0.01 and
    // 0.02 along its normal, so every sample is exactly that far: ROI and global
    // errors are 0.01/√2 and 0.02/√2 of the diagonal, ratio ½. The ROI is the disc of
    // radius 0.1·√2 around the centre: π·0.02 ≈ 0.0628 of the area.
    let original = plane(40, 0.0);
    let (a, b) = (plane(10, 0.01), plane(10, 0.02));
    let (share, errs) =
        roi::measure(&original, &[[0.5, 0.5, 0.0]], 0.1, 100_000, &[&a], &[&b]).unwrap();
    let diag = 2f64.sqrt();
    let [lod, plain] = errs[0];
    for (got, want) in [
        (lod.roi, 0.01 / diag),
        (lod.global, 0.01 / diag),
        (plain.roi, 0.02 / diag),
        (plain.global, 0.02 / diag),
    ] {
        assert!((got - want).abs() < 1e-6 * want, "{got} vs {want}");
    }
    let disc = std::f64::consts::PI * 0.02;
    assert!(
        (share - disc).abs() < 0.02 * disc,
        "share {share} vs {disc}"
    );
    assert!(roi::measure(&original, &[], 0.1, 1000, &[&a], &[&b]).is_err());
    assert!(roi::measure(&original, &[[0.5, 0.5, 0.0]], 0.1, 1000, &[&a], &[]).is_err());
}

#[test]
fn the_benchmark_runner_finds_plain_equal_to_plain() {
    // A two-model benchmark folder: plain against plain gives ratios of exactly 1.
    let dir = std::env::temp_dir().join(format!("densify-roi-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("models")).unwrap();
    std::fs::create_dir_all(dir.join("ground_truth/B")).unwrap();
    for (name, mesh) in [
        ("ball", common::sphere(4)),
        ("ring", common::torus(60, 40, 0.3)),
    ] {
        densify::mesh::io::write(&dir.join(format!("models/{name}.off")), &mesh).unwrap();
        std::fs::write(
            dir.join(format!("ground_truth/B/{name}.txt")),
            "# test\n2 0 9 : 0 0\n2 100 12 : 100\n2 7 3 : 7\n",
        )
        .unwrap();
    }
    let lod = LodOptions {
        faces: Some(vec![2000, 800]),
        preserve: Preserve::None,
        metro_samples: Some(10_000),
        ..LodOptions::default()
    };
    let opts = roi::RoiOptions {
        samples: 20_000,
        ..roi::RoiOptions::default()
    };
    let report = roi::run(
        &dir,
        &opts,
        &lod,
        &Predictor::Midpoints,
        &densify::mesh::io::read,
        None,
        &mut |_, _, _| {},
    )
    .unwrap();
    assert_eq!(report.models.len(), 2);
    for m in &report.models {
        // Two of the three marks have at least 8 subjects.
        assert_eq!(m.ground_truth, 2);
        assert!(m.roi_share > 0.0 && m.roi_share < 0.2);
        for l in &m.levels {
            assert_eq!(l.roi_ratio, 1.0);
            assert_eq!(l.global_ratio, 1.0);
        }
    }
    assert_eq!(report.summary.levels, 4);
    assert_eq!(report.summary.levels_worse, 0);
    assert_eq!(report.summary.roi_ratio, 1.0);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_default_is_the_learned_field_weighting_the_quadrics() {
    // The library's and the settings' defaults agree: the learned detector, its own
    // field as the weight, nothing frozen.
    let o = LodOptions::default();
    assert_eq!(
        o.preserve,
        Preserve::Weight(WeightOptions {
            radius: 0.05,
            strength: 8.0,
            source: WeightSource::Field,
            sharpen: 3.0,
        })
    );
    let s = densify::lod::settings::LodSettings::default()
        .options()
        .unwrap();
    assert_eq!(s.preserve, o.preserve);
    assert_eq!(s.detector.name(), "learned");
    assert_eq!(o.detector.name(), "learned");
    let mesh = common::torus(60, 40, 0.3);
    let faces = vec![2000, 800];
    let set = builder::build(
        &mesh,
        &lod_options(o.preserve, faces.clone()),
        &Predictor::Midpoints,
        &mut |_| true,
    )
    .unwrap();
    assert_eq!(set.detection.detector, "learned");
    assert_eq!(set.detection.field.len(), mesh.vertex_count());
    let plain = builder::build(
        &mesh,
        &lod_options(Preserve::None, faces),
        &Predictor::Midpoints,
        &mut |_| true,
    )
    .unwrap();
    for (l, p) in set.levels.iter().zip(&plain.levels) {
        assert_eq!(l.result.frozen_faces, 0);
        check_result(&mesh, &[], &l.result).unwrap();
        assert_eq!(l.result.faces_out, p.result.faces_out);
    }
}
