//! `densify lod` and `densify train` as a user runs them.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

/// An OBJ torus of n × m quads (2nm faces), radii 2 and `r`, with a bump of height `b`.
fn torus_obj(path: &Path, n: u32, m: u32, r: f32, b: f32) {
    let mut s = String::new();
    for i in 0..n {
        let u = i as f32 / n as f32 * std::f32::consts::TAU;
        for j in 0..m {
            let v = j as f32 / m as f32 * std::f32::consts::TAU;
            let rr = r * (1.0 + b * (3.0 * u).sin().powi(6) * v.cos());
            let (x, y, z) = (
                (2.0 + rr * v.cos()) * u.cos(),
                (2.0 + rr * v.cos()) * u.sin(),
                rr * v.sin(),
            );
            s.push_str(&format!("v {x} {y} {z}\n"));
        }
    }
    let id = |i: u32, j: u32| (i % n) * m + (j % m) + 1;
    for i in 0..n {
        for j in 0..m {
            s.push_str(&format!(
                "f {} {} {}\n",
                id(i, j),
                id(i + 1, j),
                id(i + 1, j + 1)
            ));
            s.push_str(&format!(
                "f {} {} {}\n",
                id(i, j),
                id(i + 1, j + 1),
                id(i, j + 1)
            ));
        }
    }
    std::fs::write(path, s).unwrap();
}

/// A scratch folder, kept for the glTF-Validator when the test command asks.
fn tmpdir(tag: &str) -> PathBuf {
    common::scratch(tag)
}

fn densify(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_densify"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn lod_writes_levels_and_manifest() {
    let d = tmpdir("lod");
    let mesh = d.join("ring.obj");
    torus_obj(&mesh, 80, 40, 0.6, 0.3); // 6400 faces
                                        // With a material library and a texture, which the OBJ levels must keep.
    let body = std::fs::read_to_string(&mesh).unwrap();
    std::fs::write(&mesh, format!("mtllib m.mtl\nusemtl clay\n{body}")).unwrap();
    std::fs::write(d.join("m.mtl"), "newmtl clay\nmap_Kd tex.png\n").unwrap();
    std::fs::write(d.join("tex.png"), b"not really a png").unwrap();
    let out = d.join("out");
    let o = densify(&[
        "lod",
        mesh.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--format",
        "obj",
        "--faces",
        "3000,2400,1800,1500",
        "--nodes",
        "200",
        "--metro-samples",
        "20000",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("LOD3") && table.contains("given"), "{table}");
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("ring.lod.json")).unwrap()).unwrap();
    let levels = m["levels"].as_array().unwrap();
    assert_eq!(levels.len(), 4);
    for (i, l) in levels.iter().enumerate() {
        let f = out.join(format!("ring_LOD{i}.obj"));
        let back = densify::mesh::io::read(&f).unwrap();
        assert_eq!(back.face_count() as u64, l["faces"].as_u64().unwrap());
        assert!(l["faces"].as_u64().unwrap() <= [3000, 2400, 1800, 1500][i]);
    }
    assert!(m["input"]["content_hash"]
        .as_str()
        .unwrap()
        .starts_with("sha256:"));
    assert_eq!(
        std::fs::read(out.join("tex.png")).unwrap(),
        b"not really a png"
    );
    assert!(out.join("m.mtl").exists());
    let files: Vec<&str> = m["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap())
        .collect();
    assert_eq!(
        files,
        vec![
            "ring_LOD0.obj",
            "ring_LOD1.obj",
            "ring_LOD2.obj",
            "ring_LOD3.obj",
            "tex.png",
            "m.mtl"
        ]
    );
    for f in files {
        assert!(out.join(f).is_file(), "{f}");
    }
    let lod0 = std::fs::read_to_string(out.join("ring_LOD0.obj")).unwrap();
    assert!(lod0.starts_with("mtllib m.mtl\n"));
    let back = densify::mesh::io::read(&out.join("ring_LOD3.obj")).unwrap();
    let mats: Vec<&str> = back
        .groups
        .iter()
        .filter_map(|g| g.material.as_deref())
        .collect();
    assert_eq!(mats, vec!["clay"]);
    // Bad usage and bad requests fail cleanly, leaving no manifest behind.
    let bad = d.join("bad");
    let o = densify(&[
        "lod",
        mesh.to_str().unwrap(),
        "-o",
        bad.to_str().unwrap(),
        "--format",
        "fbx",
    ]);
    // A bad flag value is a usage error, as for every flag with a fixed set of values.
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("fbx"));
    let o = densify(&[
        "lod",
        mesh.to_str().unwrap(),
        "-o",
        bad.to_str().unwrap(),
        "--faces",
        "100,900",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("strictly decreasing"));
    assert!(!bad.join("ring.lod.json").exists());
    common::finish(&d);
}

#[test]
fn train_writes_a_model_that_lod_uses() {
    let d = tmpdir("train");
    for (i, (r, b)) in [(0.5, 0.1), (0.7, 0.4), (0.6, 0.0), (0.8, 0.2)]
        .iter()
        .enumerate()
    {
        torus_obj(&d.join(format!("t{i}.obj")), 56, 36, *r, *b); // 4032 faces each
    }
    let model = d.join("model.json");
    let args = [
        "train",
        d.to_str().unwrap(),
        "-o",
        model.to_str().unwrap(),
        "--per-range",
        "3",
        "--metro-samples",
        "5000",
        "--ensemble",
        "1",
    ];
    let o = densify(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = String::from_utf8_lossy(&o.stdout);
    assert!(
        report.contains("leave-one-out over 4 meshes") && report.contains("chosen:"),
        "{report}"
    );
    let text = std::fs::read_to_string(&model).unwrap();
    let m = densify::lod::predictor::ModelFile::from_json(&text).unwrap();
    assert_eq!(m.training["meshes"].as_array().unwrap().len(), 4);
    // Same seed, same data: the same model.
    let model2 = d.join("model2.json");
    let mut args2 = args;
    args2[3] = model2.to_str().unwrap();
    assert!(densify(&args2).status.success());
    let m2 =
        densify::lod::predictor::ModelFile::from_json(&std::fs::read_to_string(&model2).unwrap())
            .unwrap();
    assert_eq!(m.estimator, m2.estimator);
    // The model drives `lod`.
    let out = d.join("out");
    let o = densify(&[
        "lod",
        d.join("t1.obj").to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--model",
        model.to_str().unwrap(),
        "--nodes",
        "200",
        "--metro-samples",
        "5000",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let man: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(man["face_counts"]["source"], "predicted");
    assert!(out.join("t1.glb").exists());
    common::finish(&d);
}
