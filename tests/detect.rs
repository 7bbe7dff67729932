//! Detector-level properties of the neural gas on generated shapes: features are found,
//! results are deterministic, and scale and rotation change (almost) nothing.

use densify::detect::graph::{InterestRule, Output};
use densify::detect::sampling::SparseCloud;
use densify::detect::{Detector, NgDetector, NgOptions, RandomDetector};
use densify::Mesh;

/// Spike positions in the unit square.
const SPIKES: [[f32; 2]; 4] = [[0.25, 0.25], [0.25, 0.75], [0.75, 0.25], [0.75, 0.75]];

/// A 70×70 height-field grid over the unit square with four narrow spikes. The grid is
/// warped (x = u + a/(4π)·sin 4πu, same for y) so that vertices are 5× denser along the
/// lines x, y ∈ {0.25, 0.75} and 25× denser where they cross, at the spikes — the way a
/// modeller spends vertices on detail. A random vertex subset therefore carries the
/// density cue the gas needs.
fn spiky_field() -> Mesh {
    let n = 70;
    let a = 0.8f64;
    let warp =
        |u: f64| u + a / (4.0 * std::f64::consts::PI) * (4.0 * std::f64::consts::PI * u).sin();
    let mut pos = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let x = warp(i as f64 / (n - 1) as f64);
            let y = warp(j as f64 / (n - 1) as f64);
            let z: f64 = SPIKES
                .iter()
                .map(|s| {
                    let r2 = (x - s[0] as f64).powi(2) + (y - s[1] as f64).powi(2);
                    0.3 * (-r2 / (0.03f64 * 0.03)).exp()
                })
                .sum();
            pos.push([x as f32, y as f32, z as f32]);
        }
    }
    let mut faces = Vec::new();
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let v = (j * n + i) as u32;
            let n = n as u32;
            faces.push([v, v + 1, v + n + 1]);
            faces.push([v, v + n + 1, v + n]);
        }
    }
    Mesh::from_triangles(pos, faces)
}

fn options() -> NgOptions {
    NgOptions {
        nodes: 200,
        seed: 11,
        ..NgOptions::default()
    }
}

fn near_spike(p: [f32; 3], r: f32) -> Option<usize> {
    SPIKES
        .iter()
        .position(|s| (p[0] - s[0]).hypot(p[1] - s[1]) < r)
}

#[test]
fn interest_points_pick_the_spikes() {
    let mesh = spiky_field();
    for output in [Output::Nodes, Output::Clusters] {
        let d = NgDetector::new(NgOptions {
            output,
            rule: InterestRule::R2,
            ..options()
        })
        .detect(&mesh)
        .unwrap();
        assert!(!d.vertices.is_empty());
        let mut hit = [false; 4];
        let mut on = 0;
        for &p in &d.points {
            if let Some(k) = near_spike(p, 0.08) {
                hit[k] = true;
                on += 1;
            }
        }
        // The four discs of radius 0.08 cover 8 % of the square.
        let share = on as f64 / d.points.len() as f64;
        assert!(hit.iter().all(|&h| h), "{output:?}: spikes hit {hit:?}");
        assert!(
            share > 0.3,
            "{output:?}: {on} of {} points on spikes",
            d.points.len()
        );
        // Vertices chosen uniformly at random follow the vertex density itself, so they
        // land on the discs far more often than their 8 % area share; the gas still wins.
        let r = RandomDetector {
            count: d.vertices.len(),
            seed: 1,
        }
        .detect(&mesh)
        .unwrap();
        let r_on = r
            .points
            .iter()
            .filter(|&&p| near_spike(p, 0.08).is_some())
            .count();
        assert!(on > r_on, "{output:?}: ng {on} vs random {r_on}");
    }
}

#[test]
fn output_is_sorted_unique_file_vertices_and_deterministic() {
    let mesh = spiky_field();
    let det = NgDetector::new(options());
    let a = det.detect(&mesh).unwrap();
    let b = det.detect(&mesh).unwrap();
    assert_eq!(a.vertices, b.vertices);
    assert_eq!(a.nodes, b.nodes);
    assert!(a.vertices.windows(2).all(|w| w[0] < w[1]));
    assert!(a
        .vertices
        .iter()
        .all(|&v| (v as usize) < mesh.file_vertex_count));
    for (v, p) in a.vertices.iter().zip(&a.points) {
        assert_eq!(mesh.positions[*v as usize], *p);
    }
    assert_eq!(a.nodes.len(), 200);
    assert_eq!(a.params["nodes"], 200);
}

/// Share of the points of `a` that have a point of `b` within `r`.
fn covered(a: &[[f32; 3]], b: &[[f32; 3]], r: f32) -> f64 {
    let hit = a
        .iter()
        .filter(|p| {
            b.iter()
                .any(|q| (0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f32>() < r * r)
        })
        .count();
    hit as f64 / a.len() as f64
}

fn rotate_and_move(p: [f32; 3]) -> [f32; 3] {
    let (c, s) = (0.6f64.cos(), 0.6f64.sin());
    let (c2, s2) = (1.1f64.cos(), 1.1f64.sin());
    let [x, y, z] = p.map(|v| v as f64);
    let (x, y) = (c * x - s * y, s * x + c * y);
    let (y, z) = (c2 * y - s2 * z, s2 * y + c2 * z);
    [(x + 5.0) as f32, (y - 2.0) as f32, z as f32]
}

#[test]
fn power_of_two_scalings_give_the_same_vertices_at_any_magnitude() {
    // Scaling by 2^k is exact in f32 and f64 as long as no coordinate becomes subnormal
    // (so the field's tiny heights are set to 0 first: every other coordinate is at
    // least 2^-40), and every stage is scale-free: the normalised cloud, the
    // decimation's relative tests, the mapping in the normalised frame. So the detected
    // vertices must be the same bit for bit, also at 2^±80 (about 1e±24), where squared
    // world distances leave the f32 range.
    let mut mesh = spiky_field();
    for p in &mut mesh.positions {
        for c in p.iter_mut() {
            if c.abs() < 2f32.powi(-40) {
                *c = 0.0;
            }
        }
    }
    for cloud in [SparseCloud::RandomVertices, SparseCloud::Decimate] {
        let det = NgDetector::new(NgOptions {
            sparse_cloud: cloud,
            ..options()
        });
        let base = det.detect(&mesh).unwrap();
        assert!(base.vertices.len() > 1);
        for k in [-80, -20, 20, 80] {
            let s = 2f32.powi(k);
            let mut m = mesh.clone();
            for p in &mut m.positions {
                *p = p.map(|v| v * s);
            }
            let d = det.detect(&m).unwrap();
            assert_eq!(d.vertices, base.vertices, "{cloud:?} scaled by 2^{k}");
        }
    }
}

#[test]
fn scale_and_rotation_change_almost_nothing() {
    // Scaling and rigid motions are undone by the normalisation only up to rounding, and
    // rounding matters: a flipped near-tie in the decimation order or in one ranking of
    // the online gas changes every later step (the gas is chaotic in such
    // perturbations), so the nodes end up in a different but equally distributed
    // arrangement. With the random vertex cloud (U1) a pure scaling is exact.
    // Stated tolerance: point counts within 25 %, and at least 85 % of the interest points
    // of either run within 0.08 (about one node spacing; the square has side 1) of an
    // interest point of the other, compared in the original frame. One point per region
    // is coarser (a region splits in two when one of its edges crosses the threshold,
    // and with a dozen regions that moves the share a lot): there, every spike must be
    // found in both runs and at least 60 % of the points must be covered on average.
    let mesh = spiky_field();
    let scale = |p: [f32; 3]| p.map(|v| v * 1000.0);
    // One point per region is judged over five seeds (mean coverage), because a single
    // run's region count is chaotic: over seeds 0–8, with the plain and with the
    // pre-reduced decimation alike, the count moved by up to a factor 4 either way.
    for (cloud, output, seeds) in [
        (SparseCloud::RandomVertices, Output::Nodes, &[11u64][..]),
        (SparseCloud::Decimate, Output::Nodes, &[11][..]),
        (
            SparseCloud::Decimate,
            Output::Clusters,
            &[11, 1, 2, 3, 4][..],
        ),
    ] {
        for (name, t) in [
            ("scale", &scale as &dyn Fn([f32; 3]) -> [f32; 3]),
            ("rotation", &rotate_and_move),
        ] {
            let mut coverage = Vec::new();
            for &seed in seeds {
                let det = NgDetector::new(NgOptions {
                    sparse_cloud: cloud,
                    output,
                    seed,
                    ..options()
                });
                let base = det.detect(&mesh).unwrap();
                let mut m = mesh.clone();
                for p in &mut m.positions {
                    *p = t(*p);
                }
                let d = det.detect(&m).unwrap();
                if cloud == SparseCloud::RandomVertices && name == "scale" {
                    assert_eq!(d.vertices, base.vertices);
                }
                let back: Vec<[f32; 3]> = d
                    .vertices
                    .iter()
                    .map(|&v| mesh.positions[v as usize])
                    .collect();
                let (na, nb) = (base.points.len() as f64, back.len() as f64);
                let what = format!("{cloud:?} {output:?} {name} seed {seed}");
                if output == Output::Nodes {
                    assert!((nb / na - 1.0).abs() <= 0.25, "{what}: {na} vs {nb} points");
                }
                let ab = covered(&base.points, &back, 0.08);
                let ba = covered(&back, &base.points, 0.08);
                eprintln!("{what}: {na} vs {nb} points, coverage {ab:.3} / {ba:.3}");
                coverage.push(ab.min(ba));
                for pts in [&base.points, &back] {
                    let mut hit = [false; 4];
                    for &p in pts.iter() {
                        if let Some(k) = near_spike(p, 0.08) {
                            hit[k] = true;
                        }
                    }
                    assert!(hit.iter().all(|&h| h), "{what}: spikes hit {hit:?}");
                }
            }
            let mean = coverage.iter().sum::<f64>() / coverage.len() as f64;
            let need = if output == Output::Clusters {
                0.6
            } else {
                0.85
            };
            assert!(
                mean >= need,
                "{cloud:?} {output:?} {name}: coverage {coverage:?}"
            );
        }
    }
}

#[test]
fn tiny_and_broken_meshes_are_errors_not_panics() {
    let det = NgDetector::new(options());
    assert!(det.detect(&Mesh::default()).is_err());
    let m = Mesh::from_triangles(vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], vec![[0, 1, 5]]);
    assert!(det.detect(&m).is_err());
    let m = Mesh::from_triangles(
        vec![[0.0, 0.0, 0.0], [1.0, f32::NAN, 0.0], [0.0, 1.0, 0.0]],
        vec![[0, 1, 2]],
    );
    assert!(det.detect(&m).is_err());
    // A small mesh lowers the node count instead of failing.
    let m = Mesh::from_triangles(
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.3],
            [2.0, 0.0, 0.0],
        ],
        vec![[0, 1, 2], [1, 3, 2], [1, 4, 3]],
    );
    let d = det.detect(&m).unwrap();
    assert_eq!(d.nodes.len(), 2);
}

#[test]
fn same_output_on_one_and_two_threads() {
    // The default sparse cloud (clustering pre-pass + decimation), the CHL queries, the
    // candidate marking and the mapping run in parallel; none may depend on the split.
    let mesh = spiky_field();
    let det = NgDetector::new(options());
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| det.detect(&mesh).unwrap())
    };
    let (a, b) = (run(1), run(2));
    assert!(a.params["sparse_points"].as_u64().unwrap() > 0);
    assert_eq!(a.vertices, b.vertices);
    assert_eq!(a.nodes, b.nodes);
    assert_eq!(a.interest_nodes, b.interest_nodes);
    assert_eq!(a.params, b.params);
}

#[test]
fn prereduced_cloud_is_close_to_the_plain_decimation() {
    // 4900 vertices, NS = 600: the default clusters to 900 vertices first. Both clouds
    // must find every spike.
    let mesh = spiky_field();
    for prereduce in [0.0, 1.5] {
        let d = NgDetector::new(NgOptions {
            prereduce,
            ..options()
        })
        .detect(&mesh)
        .unwrap();
        let mut hit = [false; 4];
        for &p in &d.points {
            if let Some(k) = near_spike(p, 0.08) {
                hit[k] = true;
            }
        }
        assert!(hit.iter().all(|&h| h), "prereduce {prereduce}: {hit:?}");
    }
    let bad = NgDetector::new(NgOptions {
        prereduce: f64::NAN,
        ..options()
    })
    .detect(&mesh);
    assert!(bad.is_err());
}
