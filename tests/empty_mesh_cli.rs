//! A mesh without faces (vertices only) is refused by every command that reads
//! meshes, the same way: exit status 1, "FILE: the mesh has no faces" on stderr, and
//! no output file (an empty file likewise: "FILE: the file is empty"). The C API and the Python bindings give the same
//! message (tests/c/misuse.c, bindings/python/tests/test_arguments.py).

use std::path::{Path, PathBuf};
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("densify-empty-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `densify ARGS` and checks the refusal naming `file` and `why`.
fn refused(args: &[&str], file: &Path, why: &str) {
    let out = Command::new(env!("CARGO_BIN_EXE_densify"))
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
    let want = format!("{}: {why}", file.display());
    assert!(stderr.contains(&want), "{args:?}: {stderr}");
    assert_eq!(stderr.lines().count(), 1, "{args:?}: one line: {stderr}");
}

#[test]
fn every_command_refuses_a_mesh_without_faces() {
    let dir = tmp("all");
    let good = dir.join("good.obj");
    densify::mesh::io::write(&good, &densify::mesh::shapes::icosphere(1, 1.0)).unwrap();
    let points = dir.join("points.obj");
    std::fs::write(&points, "v 0 0 0\nv 1 0 0\nv 0 1 0\n").unwrap();
    let nothing = dir.join("nothing.obj");
    std::fs::write(&nothing, "").unwrap();
    let points_ply = dir.join("points.ply");
    std::fs::write(
        &points_ply,
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n\
         property float z\nend_header\n0 0 0\n1 0 0\n",
    )
    .unwrap();
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let out = dir.join("out");
    for (empty, why) in [
        (&points, "the mesh has no faces"),
        (&points_ply, "the mesh has no faces"),
        (&nothing, "the file is empty"),
    ] {
        let e = s(empty);
        let refused = |args: &[&str], file: &Path| refused(args, file, why);
        refused(&["info", &e], empty);
        refused(&["detect", &e, "-o", &s(&out.join("p.json"))], empty);
        refused(
            &[
                "simplify",
                &e,
                "--faces",
                "10",
                "-o",
                &s(&out.join("s.obj")),
            ],
            empty,
        );
        refused(
            &[
                "simplify",
                &e,
                "--max-error",
                "0.01",
                "-o",
                &s(&out.join("s.obj")),
            ],
            empty,
        );
        refused(&["lod", &e, "-o", &s(&out)], empty);
        refused(&["lod", &e, "--faces", "8,4", "-o", &s(&out)], empty);
        refused(&["metro", &e, &s(&good)], empty);
        refused(&["metro", &s(&good), &e], empty);
        refused(&["train", &e, "-o", &s(&out.join("model.json"))], empty);
    }
    // ipbench reads the benchmark's models the same way.
    let bench = dir.join("bench");
    std::fs::create_dir_all(bench.join("models")).unwrap();
    std::fs::create_dir_all(bench.join("ground_truth/B")).unwrap();
    let model = bench.join("models/points.off");
    std::fs::write(&model, "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n").unwrap();
    std::fs::write(bench.join("ground_truth/B/points.txt"), "0 0 1 : 0\n").unwrap();
    refused(&["ipbench", &s(&bench)], &model, "the mesh has no faces");
    assert!(!out.exists(), "nothing is written for a refused input");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_library_refuses_it_with_the_same_message() {
    // Every algorithm's entry refuses it too, for callers of the Rust API.
    let points = densify::Mesh::from_triangles(vec![[0.0; 3], [1.0, 0.0, 0.0]], vec![]);
    let msg = |e: densify::Error| e.to_string();
    use densify::detect::Detector;
    let ng = densify::detect::NgDetector::new(Default::default());
    assert!(msg(ng.detect(&points).unwrap_err()).ends_with("the mesh has no faces"));
    let opts = densify::simplify::SimplifyOptions::default().faces(1);
    let e = msg(densify::simplify::simplify(&points, &[], &opts).unwrap_err());
    assert!(e.ends_with("the mesh has no faces"), "{e}");
    let lod = densify::lod::builder::build(
        &points,
        &Default::default(),
        &densify::lod::predictor::Predictor::embedded().unwrap(),
        &mut |_| true,
    );
    assert!(msg(lod.err().unwrap()).ends_with("the mesh has no faces"));
    let m = densify::metro::metro(&points, &points, &Default::default());
    assert!(msg(m.err().unwrap()).ends_with("the mesh has no faces"));
    let e = msg(densify::mesh::io::to_bytes(&points, densify::mesh::io::Format::Obj).unwrap_err());
    assert!(e.ends_with("the mesh has no faces"), "{e}");
    let report = densify::mesh::validate(&points);
    assert_eq!(report.first_fatal(), Some(&densify::mesh::Finding::NoFaces));
}
