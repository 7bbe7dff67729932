//! `densify detect` and `densify ipbench` end to end on generated files.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_densify"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("densify-detect-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A 20×20 height field with one bump, as ASCII OFF.
fn write_field(path: &Path) {
    let n = 20;
    let mut s = format!("OFF\n{} {} 0\n", n * n, 2 * (n - 1) * (n - 1));
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (i as f64 / (n - 1) as f64, j as f64 / (n - 1) as f64);
            let z = 0.3 * (-((x - 0.3).powi(2) + (y - 0.6).powi(2)) / 0.005).exp();
            s += &format!("{x} {y} {z}\n");
        }
    }
    for j in 0..n - 1 {
        for i in 0..n - 1 {
            let v = j * n + i;
            s += &format!(
                "3 {} {} {}\n3 {} {} {}\n",
                v,
                v + 1,
                v + n + 1,
                v,
                v + n + 1,
                v + n
            );
        }
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn detect_writes_the_documented_json() {
    let d = tmp("detect");
    let mesh = d.join("field.off");
    write_field(&mesh);
    let out = d.join("points.json");
    let r = bin()
        .args([
            "detect",
            mesh.to_str().unwrap(),
            "--nodes",
            "40",
            "--seed",
            "3",
            "--json",
            "-o",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let printed: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    for key in [
        "detector", "params", "points", "vertices", "nodes", "seconds",
    ] {
        assert!(printed.get(key).is_some(), "missing {key}");
    }
    assert_eq!(printed["detector"], "ng");
    assert_eq!(printed["params"]["seed"], 3);
    assert_eq!(printed["nodes"].as_array().unwrap().len(), 40);
    assert_eq!(printed["vertices"], written["vertices"]);
    let v = printed["vertices"].as_array().unwrap();
    assert_eq!(v.len(), printed["points"].as_array().unwrap().len());
    assert!(v.iter().all(|i| i.as_u64().unwrap() < 400));

    // Errors: unknown detector, missing file; no output file is left behind.
    let bad = d.join("bad.json");
    let r = bin()
        .args(["detect", mesh.to_str().unwrap(), "--detector", "nope", "-o"])
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("unknown detector"));
    assert!(!bad.exists());
    let r = bin()
        .args(["detect", d.join("missing.off").to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(1));
}

#[test]
fn ipbench_scores_ng_and_random_at_equal_counts() {
    let d = tmp("ipbench");
    std::fs::create_dir_all(d.join("models")).unwrap();
    std::fs::create_dir_all(d.join("ground_truth/B")).unwrap();
    write_field(&d.join("models/field.off"));
    // Bump top near vertex (6, 11) = 11·20 + 6 = 226; corner 0.
    std::fs::write(
        d.join("ground_truth/B/field.txt"),
        "# test\n2 226 9 : 226 226 227\n2 0 8 : 0 1\n2 399 3 : 399\n",
    )
    .unwrap();
    let r = bin()
        .args([
            "ipbench",
            d.to_str().unwrap(),
            "--detector",
            "ng,random",
            "--nodes",
            "40",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let rep: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    let s = rep["summaries"].as_array().unwrap();
    assert_eq!(s.len(), 2);
    assert_eq!(s[0]["detector"], "ng");
    assert_eq!(s[0]["mean_detected"], s[1]["mean_detected"]);
    // n >= 8 keeps two of the three GT points.
    assert_eq!(s[0]["mean_ground_truth"], 2.0);
    assert_eq!(s[0]["radii"].as_array().unwrap().len(), 25);
    // At r = 0 only exact hits count; FNE never grows with r.
    let fne: Vec<f64> = s[0]["fne"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert!(fne.windows(2).all(|w| w[1] <= w[0]));
    // Missing folders are a clear error.
    let r = bin()
        .args(["ipbench", d.join("nothing").to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(1));
}

#[test]
fn simplify_with_detector_freezes_the_detected_ring() {
    let dir = tmp("simplify-detect");
    let input = dir.join("in.ply");
    let mesh = densify::sample::bunny();
    densify::mesh::io::write(&input, &mesh).unwrap();
    let out = dir.join("out.ply");
    let run = bin()
        .args([
            "simplify",
            input.to_str().unwrap(),
            "--faces",
            "6000",
            "--detector",
            "ng",
        ])
        .args(["--ring", "1", "-o", out.to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let frozen = v["frozen_faces"].as_u64().unwrap();
    assert!(frozen > 0, "the detector froze nothing: {v}");
    let faces = v["faces_out"].as_u64().unwrap();
    assert!((5998..=6000).contains(&faces), "{v}");
    assert_eq!(
        densify::mesh::io::read(&out).unwrap().faces.len() as u64,
        faces
    );
    // An unknown detector is refused before anything is written.
    let bad = dir.join("bad.ply");
    let run = bin()
        .args([
            "simplify",
            input.to_str().unwrap(),
            "--faces",
            "6000",
            "--detector",
            "nope",
        ])
        .args(["-o", bad.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("unknown detector"));
    assert!(!bad.exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn comparison_detectors_from_the_command_line() {
    let d = tmp("comparison");
    let mesh = d.join("field.off");
    write_field(&mesh);
    let m = mesh.to_str().unwrap();
    for name in ["ms", "sp", "3dh", "3ds", "sdc", "hks"] {
        let r = bin()
            .args(["detect", m, "--detector", name, "--json"])
            .output()
            .unwrap();
        assert!(
            r.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&r.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
        assert_eq!(v["detector"], name);
        // 3ds voxelises a solid: an open height field encloses none, so it may
        // report nothing there.
        assert!(
            name == "3ds" || !v["vertices"].as_array().unwrap().is_empty(),
            "{name}"
        );
    }
    // Mesh saliency's field: one value per vertex, in [0, 1].
    let r = bin()
        .args([
            "detect",
            m,
            "--detector",
            "ms",
            "--detector-options",
            r#"{"max_points":3}"#,
            "--json",
        ])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert!(v["vertices"].as_array().unwrap().len() <= 3);
    let field = v["field"].as_array().unwrap();
    assert_eq!(field.len(), 400);
    assert!(field
        .iter()
        .all(|x| (0.0..=1.0).contains(&x.as_f64().unwrap())));
    // Unknown option fields and unknown detectors are clear errors.
    for args in [
        vec!["--detector", "ms", "--detector-options", r#"{"bogus":1}"#],
        vec!["--detector", "ms", "--detector-options", "{not json"],
        vec!["--detector", "nope"],
    ] {
        let r = bin().arg("detect").arg(m).args(&args).output().unwrap();
        assert_eq!(r.status.code(), Some(1), "{args:?}");
        let e = String::from_utf8_lossy(&r.stderr);
        assert!(
            e.contains("bogus") || e.contains("JSON") || e.contains("unknown detector"),
            "{e}"
        );
    }
}
