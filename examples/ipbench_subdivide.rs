//! Writes a copy of an interest-point benchmark folder (`models/*.off`,
//! `ground_truth/`) whose models are split K times by 1-to-4 midpoint subdivision
//! (`densify::mesh::shapes::subdivide`). The input vertices keep their indices, so the
//! ground truth stays valid: the copy scores detectors on 4^K-times denser meshes of the
//! same shapes.
//!
//! `cargo run --release --example ipbench_subdivide -- SRC DST K`

use densify::mesh::{io, shapes};
use std::path::Path;
use std::process::ExitCode;

fn copy_tree(src: &Path, dst: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dst)?;
    for e in std::fs::read_dir(src)? {
        let e = e?;
        let to = dst.join(e.file_name());
        if e.file_type()?.is_dir() {
            copy_tree(&e.path(), &to)?;
        } else {
            std::fs::copy(e.path(), to)?;
        }
    }
    Ok(())
}

fn run(src: &Path, dst: &Path, k: u32) -> Result<(), String> {
    copy_tree(&src.join("ground_truth"), &dst.join("ground_truth"))
        .map_err(|e| format!("copying the ground truth: {e}"))?;
    std::fs::create_dir_all(dst.join("models")).map_err(|e| e.to_string())?;
    let mut names: Vec<_> = std::fs::read_dir(src.join("models"))
        .map_err(|e| format!("{}: {e}", src.join("models").display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "off"))
        .collect();
    names.sort();
    for p in names {
        let mut m = io::read(&p).map_err(|e| e.to_string())?;
        for _ in 0..k {
            m = shapes::subdivide(&m);
        }
        let out = dst.join("models").join(p.file_name().unwrap());
        io::write(&out, &m).map_err(|e| e.to_string())?;
        println!("{}: {} faces", out.display(), m.faces.len());
    }
    Ok(())
}

fn main() -> ExitCode {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let (Some(src), Some(dst), Some(k)) =
        (a.first(), a.get(1), a.get(2).and_then(|k| k.parse().ok()))
    else {
        eprintln!("usage: ipbench_subdivide SRC DST K");
        return ExitCode::from(2);
    };
    match run(Path::new(src), Path::new(dst), k) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}
