//! Time of every detector on the given meshes.
//!
//! `cargo run --release --example detect_bench -- [--detector ng,ms,...] [--runs R] MESH...`
//! prints, per mesh and detector, the median seconds over R runs (default 1), the
//! number of points and the stages of the last run.

use densify::detect::{self, Detector};

fn main() -> densify::Result<()> {
    env_logger::init();
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut take = |flag: &str| -> Option<String> {
        let i = args.iter().position(|a| a == flag)?;
        let v = args.get(i + 1).cloned();
        args.drain(i..(i + 2).min(args.len()));
        v
    };
    let names: Vec<String> = take("--detector")
        .unwrap_or_else(|| detect::DETECTORS.join(","))
        .split(',')
        .map(str::to_string)
        .collect();
    let runs: usize = take("--runs").map_or(1, |r| r.parse().expect("a number"));
    for path in &args {
        let mesh = densify::mesh::io::read(std::path::Path::new(path))?;
        println!(
            "{path}: {} vertices, {} faces",
            mesh.vertex_count(),
            mesh.face_count()
        );
        for name in &names {
            let det: Box<dyn Detector> = detect::by_name(name, 0, 100)?;
            let mut times = Vec::new();
            let mut last = None;
            for _ in 0..runs.max(1) {
                let d = det.detect(&mesh)?;
                times.push(d.seconds);
                last = Some(d);
            }
            times.sort_by(f64::total_cmp);
            let d = last.expect("one run");
            let stages: Vec<String> = d
                .stages
                .iter()
                .map(|(s, t)| format!("{s} {:.3}", t))
                .collect();
            println!(
                "  {name:<7} {:>8.3} s {:>6} points   [{}]",
                times[times.len() / 2],
                d.vertices.len(),
                stages.join(", ")
            );
        }
    }
    Ok(())
}
