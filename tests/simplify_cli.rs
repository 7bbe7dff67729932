//! `densify simplify` end to end: the error-bounded mode.

use densify::metro::metro;
use densify::simplify::bounded::{metro_options, ErrorStat};
use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_densify"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "densify-simplify-cli-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn max_error_bounds_the_measured_error() {
    let dir = tmp("max-error");
    let input = dir.join("in.ply");
    let mesh = densify::sample::bunny();
    densify::mesh::io::write(&input, &mesh).unwrap();
    let out = dir.join("out.ply");
    // `densify simplify` on the bunny into `out`, with `extra` arguments.
    let simplify = |extra: &[&str]| {
        bin()
            .args([
                "simplify",
                input.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
            ])
            .args(extra)
            .output()
            .unwrap()
    };
    let run = |extra: &[&str]| {
        let r = simplify(&[&["--json", "--metro-samples", "20000"], extra].concat());
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        serde_json::from_slice::<serde_json::Value>(&r.stdout).unwrap()
    };
    let v = run(&["--max-error", "0.001"]);
    let (fin, fout) = (
        v["faces_in"].as_u64().unwrap(),
        v["faces_out"].as_u64().unwrap(),
    );
    assert!(fout < fin / 10, "{v}");
    let error = v["error"].as_f64().unwrap();
    assert!(error <= 0.001 && error > 0.0, "{v}");
    // The written file measures what was reported (same seeded samples).
    let written = densify::mesh::io::read(&out).unwrap();
    assert_eq!(written.faces.len() as u64, fout);
    let opts = metro_options(20_000, ErrorStat::Mean);
    let r = metro(&mesh, &written, &opts).unwrap();
    let measured = ErrorStat::Mean.of(&r);
    assert!(
        (measured - error).abs() <= 1e-6 * error,
        "{measured} vs {error}"
    );
    // A face budget is a floor.
    let v = run(&["--max-error", "0.001", "--faces", "20000"]);
    let f = v["faces_out"].as_u64().unwrap();
    assert!((19_998..=20_000).contains(&f), "{v}");
    // A bad statistic is refused before anything is written.
    std::fs::remove_file(&out).unwrap();
    let r = simplify(&["--max-error", "0.001", "--error-stat", "median"]);
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("unknown error statistic"));
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).ok();
}
