//! Timing of the neural gas detector per stage, on the given meshes and on 1→4 midpoint
//! subdivisions of them (to reach ~1M faces).
//!
//! `cargo run --release --example ng_bench -- [--subdivide K] [--runs R] [--u2-max-faces F] MESH...`
//! prints, per mesh and sparse-cloud mode (U1 random vertices, U2 decimation), the
//! median over R runs of the total and of each stage, in milliseconds.

use densify::detect::sampling::SparseCloud;
use densify::detect::{Detector, NgDetector, NgOptions};
use densify::Mesh;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> densify::Result<()> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut take = |flag: &str, default: usize| -> usize {
        match args.iter().position(|a| a == flag) {
            Some(i) => {
                let v = args[i + 1].parse().expect("a number");
                args.drain(i..=i + 1);
                v
            }
            None => default,
        }
    };
    let levels = take("--subdivide", 0);
    let runs = take("--runs", 3);
    // Decimation (U2) is skipped above this many faces (it costs seconds there).
    let u2_max = take("--u2-max-faces", usize::MAX);
    // `--prereduce-x10 K`: NgOptions::prereduce = K / 10 (default: the library's).
    let prereduce = take("--prereduce-x10", usize::MAX);
    // `--save DIR` writes every (subdivided) mesh there as PLY, for other tools.
    let save = args
        .iter()
        .position(|a| a == "--save")
        .map(|i| args.drain(i..=i + 1).nth(1).expect("a directory"));
    for path in &args {
        let mut mesh = densify::mesh::io::read(std::path::Path::new(path))?;
        mesh.weld_by_position();
        for level in 0..=levels {
            if level > 0 {
                mesh = densify::mesh::shapes::subdivide(&Mesh::from_triangles(
                    mesh.positions.clone(),
                    mesh.welded_faces(),
                ));
            }
            if let Some(dir) = &save {
                let name = std::path::Path::new(path)
                    .file_stem()
                    .unwrap()
                    .to_string_lossy();
                let out = std::path::Path::new(dir).join(format!("{name}_x{level}.ply"));
                densify::mesh::io::write(&out, &mesh)?;
            }
            for cloud in [SparseCloud::RandomVertices, SparseCloud::Decimate] {
                if cloud == SparseCloud::Decimate && mesh.face_count() > u2_max {
                    continue;
                }
                let mut opts = NgOptions {
                    sparse_cloud: cloud,
                    ..NgOptions::default()
                };
                if prereduce != usize::MAX {
                    opts.prereduce = prereduce as f64 / 10.0;
                }
                let det = NgDetector::new(opts);
                let mut total = Vec::new();
                let mut stages: Vec<Vec<f64>> = Vec::new();
                let mut names = Vec::new();
                let mut points = 0;
                for _ in 0..runs {
                    let d = det.detect(&mesh)?;
                    total.push(d.seconds);
                    names = d.stages.iter().map(|s| s.0.clone()).collect();
                    stages.resize(d.stages.len(), Vec::new());
                    for (k, s) in d.stages.iter().enumerate() {
                        stages[k].push(s.1);
                    }
                    points = d.vertices.len();
                }
                let parts: Vec<String> = names
                    .iter()
                    .zip(stages)
                    .map(|(n, v)| format!("{n} {:.1}", 1e3 * median(v)))
                    .collect();
                println!(
                    "{path} x{level}: {} faces, {cloud:?}: total {:.1} ms ({}), {points} points",
                    mesh.face_count(),
                    1e3 * median(total),
                    parts.join(", ")
                );
            }
        }
    }
    Ok(())
}
