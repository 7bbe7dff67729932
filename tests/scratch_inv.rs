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
fn scratch() {
    let mesh = spiky_field();
    let scale = |p: [f32; 3]| p.map(|v| v * 1000.0);
    for pre in [0.0, 1.5] {
        let mut tot = Vec::new();
        for seed in 0..8u64 {
            let det = NgDetector::new(NgOptions {
                output: Output::Nodes,
                prereduce: pre,
                seed,
                ..options()
            });
            let base = det.detect(&mesh).unwrap();
            for t in [&scale as &dyn Fn([f32; 3]) -> [f32; 3], &rotate_and_move] {
                let mut m = mesh.clone();
                for p in &mut m.positions {
                    *p = t(*p);
                }
                let d = det.detect(&m).unwrap();
                let back: Vec<[f32; 3]> = d
                    .vertices
                    .iter()
                    .map(|&v| mesh.positions[v as usize])
                    .collect();
                let ab = covered(&base.points, &back, 0.08);
                let ba = covered(&back, &base.points, 0.08);
                tot.push(ab.min(ba));
            }
        }
        eprintln!(
            "pre {pre}: {:?}",
            tot.iter()
                .map(|v| (v * 100.0).round() as i32)
                .collect::<Vec<_>>()
        );
    }
}
