//! Grows a real mesh for the scaling benchmarks: welds it to positions only, then
//! subdivides it 1-to-4 `STEPS` times with every new midpoint lifted off its edge
//! ([`densify::mesh::shapes::subdivide_lifted`], seeded: step `i` uses seed
//! `SEED + i`, as `cargo bench --bench simplify -- --scaling` does).
//!
//! `cargo run --release --example subdivide_lifted -- IN OUT [STEPS=2] [LIFT=0.02] [SEED=17]`

use densify::mesh::{io, shapes};
use densify::Mesh;
use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(input), Some(output)) = (args.first(), args.get(1)) else {
        eprintln!("usage: subdivide_lifted IN OUT [STEPS] [LIFT] [SEED]");
        return ExitCode::from(2);
    };
    let steps: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(2);
    let lift: f32 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(0.02);
    let seed: u64 = args.get(4).and_then(|s| s.parse().ok()).unwrap_or(17);
    let raw = match io::read(Path::new(input)) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::FAILURE;
        }
    };
    let mut m = Mesh::from_triangles(raw.positions.clone(), raw.welded_faces());
    for i in 1..=steps {
        m = shapes::subdivide_lifted(&m, lift, seed + i);
    }
    if let Err(e) = io::write(Path::new(output), &m) {
        eprintln!("{e}");
        return ExitCode::FAILURE;
    }
    println!("{} faces, {} vertices", m.faces.len(), m.positions.len());
    ExitCode::SUCCESS
}
