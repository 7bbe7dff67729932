//! Gives a mesh the seams of a texture atlas for the benchmarks: UVs by box projection,
//! one chart per dominant normal axis ([`densify::mesh::shapes::box_uv_atlas`]), so
//! every vertex on a chart border is split into render copies.
//!
//! `cargo run --release --example uv_atlas -- IN OUT`

use densify::mesh::{io, shapes};
use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(input), Some(output)) = (args.first(), args.get(1)) else {
        eprintln!("usage: uv_atlas IN OUT");
        return ExitCode::from(2);
    };
    let m = match io::read(Path::new(input)) {
        Ok(m) => shapes::box_uv_atlas(&m),
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::FAILURE;
        }
    };
    if let Err(e) = io::write(Path::new(output), &m) {
        eprintln!("{e}");
        return ExitCode::FAILURE;
    }
    let copies = m.positions.len() - m.file_vertex_count;
    println!(
        "{} faces, {} vertices, {copies} seam copies",
        m.faces.len(),
        m.file_vertex_count
    );
    ExitCode::SUCCESS
}
