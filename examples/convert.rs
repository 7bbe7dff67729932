//! Converts a mesh between formats: `cargo run --release --example convert -- IN OUT`.
//! The output format follows OUT's extension (`.ply` is binary little endian; add
//! `--ascii` for ASCII PLY).

use densify::mesh::io;
use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let ascii = args.iter().any(|a| a == "--ascii");
    let paths: Vec<PathBuf> = args
        .iter()
        .filter(|a| !a.starts_with("--"))
        .map(PathBuf::from)
        .collect();
    let [input, output] = paths.as_slice() else {
        eprintln!("usage: convert IN OUT [--ascii]");
        return ExitCode::from(2);
    };
    let result = io::read(input).and_then(|m| {
        if ascii {
            let bytes = io::to_ply_bytes(&m, io::PlyEncoding::Ascii)?;
            io::write_atomic(output, &bytes)
        } else {
            io::write(output, &m)
        }
    });
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("convert: {e}");
            ExitCode::from(1)
        }
    }
}
