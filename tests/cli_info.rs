//! The `densify info` command as a user runs it: exit codes, stderr reasons, JSON keys.

use std::path::Path;
use std::process::{Command, Output};

fn densify(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_densify"))
        .args(args)
        .env("RUST_LOG", "off")
        .output()
        .expect("the densify binary runs")
}

fn bad(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/bad")
        .join(name)
        .display()
        .to_string()
}

#[test]
fn info_without_a_file_describes_the_embedded_bunny() {
    let out = densify(&["info", "--json"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "vertices",
        "faces",
        "boundary_edges",
        "non_manifold_edges",
        "components",
        "bbox_min",
        "bbox_max",
        "bbox_diagonal",
        "has_normals",
        "has_uvs",
    ] {
        assert!(j.get(key).is_some(), "missing key {key}");
    }
    assert_eq!(j["vertices"], 35947);
    assert_eq!(j["faces"], 69451);
    assert_eq!(j["boundary_loops"], 5);
    assert_eq!(j["components"], 1);
    assert_eq!(j["has_normals"], false);
    let text = densify(&["info"]);
    assert_eq!(text.status.code(), Some(0));
    let s = String::from_utf8_lossy(&text.stdout);
    assert!(
        s.contains("69451") && s.contains("unreferenced_vertex"),
        "{s}"
    );
}

#[test]
fn info_of_a_written_file_counts_v_lines_and_fanned_faces() {
    let dir = std::env::temp_dir().join(format!("densify-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("quad.obj");
    // 5 v lines (one unused), a quad and a triangle: 3 faces after fanning; a UV seam.
    std::fs::write(
        &p,
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 9 9 9\nvt 0 0\nvt 1 1\n\
         f 1/1 2/1 3/1 4/1\nf 2/2 5/2 3/2\n",
    )
    .unwrap();
    let out = densify(&["info", "--json", p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["vertices"], 5);
    assert_eq!(j["render_vertices"], 7);
    assert_eq!(j["faces"], 3);
    assert_eq!(j["has_uvs"], true);
    // Welded: the quad 0-1-2-3 plus triangle 1-4-2 share edge 1-2; boundary is the
    // outline 0-1-4-2-3 with 5 edges.
    assert_eq!(j["boundary_edges"], 5);
    assert_eq!(j["boundary_loops"], 1);
    assert_eq!(j["bbox_max"], serde_json::json!([9.0, 9.0, 9.0]));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn unreadable_input_exits_1_with_the_reason() {
    for (file, reason) in [
        (
            "off_truncated.off",
            "off_truncated.off:8: missing vertex index",
        ),
        ("ply_absurd_vertex_count.ply", "claims 1000000000000 rows"),
        ("no_such_file.obj", "No such file"),
    ] {
        let out = densify(&["info", &bad(file)]);
        assert_eq!(out.status.code(), Some(1), "{file}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(reason), "{file}: {err}");
        assert!(out.stdout.is_empty(), "{file}: printed a report");
    }
}

#[test]
fn invalid_mesh_prints_the_findings_then_exits_1() {
    let out = densify(&["info", &bad("obj_nan.obj")]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stdout).contains("non_finite_position"));
    assert!(String::from_utf8_lossy(&out.stderr).contains("vertex 1 has a NaN"));
}

#[test]
fn bad_usage_exits_2() {
    assert_eq!(densify(&["info", "--no-such-flag"]).status.code(), Some(2));
    assert_eq!(densify(&["info", "a.obj", "b.obj"]).status.code(), Some(2));
    assert_eq!(densify(&["no-such-command"]).status.code(), Some(2));
    assert_eq!(densify(&[]).status.code(), Some(2));
    assert_eq!(densify(&["--help"]).status.code(), Some(0));
}
