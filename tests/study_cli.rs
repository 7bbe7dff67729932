//! `densify study` end to end on a generated one-model benchmark folder.

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_densify"))
}

/// A benchmark folder with one generated creature (5120 faces) and ground truth at
/// its six extremities.
fn bench_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("densify-study-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("models")).unwrap();
    std::fs::create_dir_all(dir.join("ground_truth/B")).unwrap();
    let (mesh, tips) = densify::mesh::shapes::creature(4);
    densify::mesh::io::write(&dir.join("models/creature.off"), &mesh).unwrap();
    let gt: String = tips.iter().map(|v| format!("2 {v} 9 : {v}\n")).collect();
    std::fs::write(dir.join("ground_truth/B/creature.txt"), gt).unwrap();
    dir
}

#[test]
fn study_writes_its_report_and_json() {
    let dir = bench_dir();
    let out = dir.join("report");
    let o = bin()
        .arg("study")
        .arg(&dir)
        .args([
            "--detectors",
            "ng,random",
            "--samples",
            "3000",
            "--json",
            "-o",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rows = v["rows"].as_array().unwrap();
    let names: Vec<&str> = rows
        .iter()
        .map(|r| r["detector"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["ss", "ng", "random"]);
    // random draws as many vertices as ng found.
    assert_eq!(rows[1]["points"], rows[2]["points"]);
    let md = std::fs::read_to_string(out.join("study.md")).unwrap();
    assert!(md.contains("| ng |") && md.contains("| random |") && md.contains("| ss |"));
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("study.json")).unwrap()).unwrap();
    assert_eq!(file["rows"], v["rows"]);

    // Bad requests: a clear message and exit status 1, nothing written.
    for args in [
        vec!["--detectors", "nope"],
        vec!["--models", "missing"],
        vec!["--samples", "0"],
    ] {
        let o = bin()
            .arg("study")
            .arg(&dir)
            .args(&args)
            .args(["-o"])
            .arg(dir.join("bad"))
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        assert!(String::from_utf8_lossy(&o.stderr).starts_with("densify: "));
        assert!(!dir.join("bad").exists());
    }
    let _ = std::fs::remove_dir_all(&dir);
}
