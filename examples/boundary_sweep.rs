//! How the boundary constraint weight trades the overall error against the border.
//!
//!     cargo run --release --example boundary_sweep -- WEIGHTS MESH@TARGET...
//!
//! WEIGHTS is a comma list (e.g. `1000,100,10`); TARGET a ratio (`0.01`) or a face
//! count (`1500`). For every weight and mesh it prints the forward Metro mean and max
//! (original → simplified, % of the bounding-box diagonal, 300 000 samples) and the
//! border max: the largest distance from an input boundary vertex to the simplified
//! surface, which is where worn borders show.

use densify::mesh::{io, Topology};
use densify::metro::{metro, MetroOptions};
use densify::simplify::{simplify, SimplifyOptions};
use densify::Mesh;
use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((weights, specs)) = args.split_first() else {
        eprintln!("usage: boundary_sweep WEIGHTS MESH@TARGET...");
        return ExitCode::from(2);
    };
    let weights: Vec<f64> = match weights.split(',').map(str::parse).collect() {
        Ok(w) => w,
        Err(e) => {
            eprintln!("weights: {e}");
            return ExitCode::from(2);
        }
    };
    println!("| mesh | target | weight | faces | fwd mean | fwd max | border max |");
    println!("|---|---|---|---|---|---|---|");
    for spec in specs {
        let Some((path, target)) = spec.rsplit_once('@') else {
            eprintln!("{spec}: expected MESH@TARGET");
            return ExitCode::from(2);
        };
        let raw = match io::read(Path::new(path)) {
            Ok(m) => m,
            Err(e) => {
                eprintln!("{e}");
                return ExitCode::FAILURE;
            }
        };
        let m = Mesh::from_triangles(raw.positions.clone(), raw.welded_faces());
        let topo = Topology::build(&m).expect("mesh loaded");
        let mut border = vec![false; m.positions.len()];
        for &e in &topo.boundary_edges {
            for v in topo.edges[e as usize] {
                border[v as usize] = true;
            }
        }
        let faces = match target.parse::<usize>() {
            Ok(n) => n,
            Err(_) => match target.parse::<f64>() {
                Ok(r) => (r * m.faces.len() as f64).round() as usize,
                Err(e) => {
                    eprintln!("{spec}: {e}");
                    return ExitCode::from(2);
                }
            },
        };
        let name = Path::new(path)
            .file_name()
            .unwrap_or_default()
            .to_string_lossy();
        for &w in &weights {
            let opts = SimplifyOptions::default().faces(faces).boundary_weight(w);
            let out = simplify(&m, &[], &opts).expect("simplifies");
            let fwd = MetroOptions {
                samples: Some(300_000),
                ..MetroOptions::default()
            };
            let e = metro(&m, &out.mesh, &fwd).expect("metro");
            // Distances of the input's vertices to the result: compare the other way
            // round and read the per-vertex errors of the input.
            let back = MetroOptions {
                samples: Some(1000),
                per_vertex_error: true,
                ..MetroOptions::default()
            };
            let pv = metro(&out.mesh, &m, &back).expect("metro");
            let pv = pv.per_vertex_error.expect("asked for");
            let bmax = (0..pv.len())
                .filter(|&v| border[v])
                .map(|v| pv[v])
                .fold(0.0, f64::max);
            println!(
                "| {name} | {target} | {w} | {} | {:.4} | {:.3} | {:.3} |",
                out.faces_out,
                e.relative.forward.mean * 100.0,
                e.relative.forward.max * 100.0,
                100.0 * bmax / e.bbox_diagonal,
            );
        }
    }
    ExitCode::SUCCESS
}
