//! `densify metro` on files: JSON shape, values, and errors.

use densify::Mesh;
use std::path::{Path, PathBuf};
use std::process::Command;

fn square(z: f32) -> Mesh {
    Mesh::from_triangles(
        vec![[0.0, 0.0, z], [2.0, 0.0, z], [2.0, 2.0, z], [0.0, 2.0, z]],
        vec![[0, 1, 2], [0, 2, 3]],
    )
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("densify-metro-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn densify(args: &[&Path]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_densify"))
        .arg("metro")
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn json_output_of_two_parallel_squares() {
    let d = dir("json");
    let (a, b) = (d.join("a.off"), d.join("b.obj"));
    densify::mesh::io::write(&a, &square(0.0)).unwrap();
    densify::mesh::io::write(&b, &square(0.5)).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_densify"))
        .args([
            "metro".as_ref(),
            a.as_os_str(),
            b.as_os_str(),
            "--json".as_ref(),
        ])
        .args(["--samples", "500"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Every sample is 0.5 from the other square; A's diagonal is 2√2.
    for dir in ["forward", "backward"] {
        for k in ["max", "mean", "rms"] {
            let x = v[dir][k].as_f64().unwrap();
            assert!((x - 0.5).abs() < 1e-12, "{dir}.{k} = {x}");
            let r = v["relative"][dir][k].as_f64().unwrap();
            assert!((r - 0.5 / 8f64.sqrt()).abs() < 1e-12);
        }
        assert!(v["samples"][dir].as_u64().unwrap() > 0);
    }
    assert!((v["hausdorff"].as_f64().unwrap() - 0.5).abs() < 1e-12);
    assert!((v["bbox_diagonal"].as_f64().unwrap() - 8f64.sqrt()).abs() < 1e-12);
    assert_eq!(v["target_samples"].as_u64(), Some(500));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn text_output_and_sample_files() {
    let d = dir("text");
    let (a, b) = (d.join("a.off"), d.join("b.off"));
    densify::mesh::io::write(&a, &square(0.0)).unwrap();
    densify::mesh::io::write(&b, &square(0.25)).unwrap();
    let prefix = d.join("s");
    let out = Command::new(env!("CARGO_BIN_EXE_densify"))
        .args(["metro".as_ref(), a.as_os_str(), b.as_os_str()])
        .args(["--write-samples".as_ref(), prefix.as_os_str()])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("hausdorff 2.500000e-1"), "{text}");
    let pts = std::fs::read_to_string(d.join("s.forward.xyz")).unwrap();
    // Default target 10 × 2 faces = 20: 4 vertices, then edges and faces.
    let first: Vec<f64> = pts
        .lines()
        .next()
        .unwrap()
        .split(' ')
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(first, vec![0.0, 0.0, 0.0]);
    assert!(pts.lines().count() >= 4);
    assert!(d.join("s.backward.xyz").exists());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn unusable_input_fails_with_a_message() {
    let d = dir("err");
    let (a, flat) = (d.join("a.off"), d.join("flat.off"));
    densify::mesh::io::write(&a, &square(0.0)).unwrap();
    let degenerate = Mesh::from_triangles(
        vec![[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]],
        vec![[0, 1, 2]],
    );
    densify::mesh::io::write(&flat, &degenerate).unwrap();
    let out = densify(&[&a, &flat]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("flat.off") && err.contains("no area"), "{err}");
    let out = densify(&[&a, &d.join("missing.off")]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.off"));
    let out = densify(&[&a]);
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(&d).unwrap();
}
