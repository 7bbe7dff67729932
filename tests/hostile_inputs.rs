//! The hostile-input suite: every file in tests/data/bad/ (made by
//! scripts/make-bad-files.py) must give a clear error naming the file and the problem,
//! or — for data that parses but no algorithm can use, like NaN coordinates — load and
//! get a fatal validation finding. Never a panic.

use densify::mesh::{io, validate};
use std::path::{Path, PathBuf};

enum Expect {
    /// `read` fails and the message contains this text (after the file name).
    Error(&'static str),
    /// `read` succeeds and `validate` reports a fatal finding of this kind.
    Fatal(&'static str),
    /// `read` succeeds with this many faces and no fatal finding (hostile structure
    /// that has a sensible reading, like a cyclic node hierarchy).
    Loads(usize),
}
use Expect::*;

const CASES: &[(&str, Expect)] = &[
    ("obj_empty.obj", Error("the file is empty")),
    ("obj_garbage.obj", Error("no vertices found")),
    ("obj_comments_only.obj", Error("no vertices found")),
    (
        "obj_index_out_of_range.obj",
        Error(":4: vertex index 4 out of range"),
    ),
    ("obj_index_zero.obj", Error(":4: vertex index 0")),
    (
        "obj_negative_index_too_far.obj",
        Error(":4: relative vertex index -4"),
    ),
    (
        "obj_huge_index.obj",
        Error(":4: vertex index 99999999999999999999 out of range"),
    ),
    ("obj_bad_number.obj", Error(":2: z: `x` is not a number")),
    ("obj_face_two_corners.obj", Error(":4: face with 2 corners")),
    (
        "obj_vt_out_of_range.obj",
        Error(":5: texture coordinate index 2 out of range"),
    ),
    (
        "obj_corner_four_parts.obj",
        Error(":4: face corner `1/1/1/1`"),
    ),
    ("obj_truncated.obj", Error(":4: face with 1 corners")),
    ("obj_nan.obj", Fatal("non_finite_position")),
    ("obj_inf.obj", Fatal("non_finite_position")),
    ("off_empty.off", Error("the file is empty")),
    (
        "off_absurd_counts.off",
        Error(":2: header claims 4 vertices and 1000000000000 faces"),
    ),
    ("off_truncated.off", Error(":8: missing vertex index")),
    (
        "off_index_out_of_range.off",
        Error(":7: vertex index 4 out of range"),
    ),
    ("off_negative_index.off", Error(":7: vertex index: `-1`")),
    ("off_missing_normals.off", Error(":3: missing nx")),
    ("off_face_one_vertex.off", Error(":7: face with 1 vertices")),
    ("off_bad_counts.off", Error(":2: vertex count: `four`")),
    ("off_4off.off", Error(":1: homogeneous (4OFF)")),
    ("off_nan.off", Fatal("non_finite_position")),
    ("ply_empty.ply", Error("the file is empty")),
    (
        "ply_absurd_vertex_count.ply",
        Error(":3: element `vertex` claims 1000000000000 rows"),
    ),
    (
        "ply_absurd_face_count_ascii.ply",
        Error(":7: element `face` claims 1000000000000 rows"),
    ),
    (
        "ply_truncated_binary.ply",
        Error("element `face` row 0: file ends in the middle"),
    ),
    (
        "ply_no_end_header.ply",
        Error(":5: header ends without `end_header`"),
    ),
    (
        "ply_float_indices.ply",
        Error(":7: face vertex indices must have an integer type"),
    ),
    (
        "ply_float_list_count.ply",
        Error(":8: a list count type must be an integer type"),
    ),
    (
        "ply_index_out_of_range.ply",
        Error("row 0: vertex index 3 out of range"),
    ),
    (
        "ply_negative_index.ply",
        Error("row 0: vertex index -1 out of range"),
    ),
    (
        "ply_no_xyz.ply",
        Error(":3: vertex element lacks an x, y or z"),
    ),
    (
        "ply_unknown_format.ply",
        Error(":2: unknown PLY format `binary_middle_endian`"),
    ),
    (
        "ply_bad_type.ply",
        Error(":4: unknown property type `flot`"),
    ),
    (
        "ply_huge_list_length.ply",
        Error("list of 255 items runs past the end"),
    ),
    (
        "ply_ascii_word_in_data.ply",
        Error(":11: `zero` is not a number"),
    ),
    ("ply_not_ply.ply", Error(":1: not a PLY file")),
    ("ply_nan.ply", Fatal("non_finite_position")),
    ("stl_empty.stl", Error("the file is empty")),
    (
        "stl_binary_wrong_count.stl",
        Error("claims 1000 triangles, but the file has room for 2"),
    ),
    (
        "stl_binary_short_header.stl",
        Error("needs an 84-byte header"),
    ),
    ("stl_ascii_truncated.stl", Error(":6: missing x")),
    (
        "stl_ascii_four_vertices.stl",
        Error(":7: a facet with more than three vertices"),
    ),
    (
        "stl_ascii_bad_number.stl",
        Error(":5: y: `O` is not a number"),
    ),
    ("stl_nan.stl", Fatal("non_finite_position")),
    ("gltf_not_json.gltf", Error("invalid glTF")),
    ("gltf_empty_object.gltf", Error("missing field `asset`")),
    (
        "gltf_accessor_out_of_range.gltf",
        Error("accessor 0 (1000 elements) runs past buffer view 0"),
    ),
    (
        "gltf_index_out_of_range.gltf",
        Error("index 99 out of range (3 vertices)"),
    ),
    ("gltf_bad_base64.gltf", Error("bad base64 data")),
    ("gltf_missing_buffer_file.gltf", Error("missing.bin")),
    (
        "gltf_escape_path.gltf",
        Error("is not a relative path inside the glTF's folder"),
    ),
    (
        "gltf_buffer_too_short.gltf",
        Error("buffer 0 declares 100000 bytes but holds 48"),
    ),
    (
        "gltf_bad_reference.gltf",
        Error("accessors[0].bufferView: Index out of bounds"),
    ),
    (
        "gltf_wrong_component_type.gltf",
        Error("expected float VEC3, found U16"),
    ),
    (
        "gltf_stride_too_small.gltf",
        Error("byte stride 4 is smaller than the element size 12"),
    ),
    (
        "gltf_view_offset_huge.gltf",
        Error("buffer view 0 runs past its buffer"),
    ),
    ("gltf_nan.gltf", Fatal("non_finite_position")),
    ("gltf_cyclic_nodes.gltf", Loads(1)),
    (
        "glb_bad_chunk_length.glb",
        Error("JSON chunk length exceeds"),
    ),
    (
        "glb_bad_bin_length.glb",
        Error("BIN\\0 chunk length exceeds"),
    ),
    ("glb_truncated.glb", Error("invalid glTF")),
    (
        "glb_bad_total_length.glb",
        Error("declares a length of 7 bytes"),
    ),
    ("glb_header_only.glb", Error("invalid glTF")),
    ("unknown_format.xyz", Error("unknown mesh format")),
    // Fuzzer findings, kept as regression tests.
    (
        "fuzz_gltf_missing_accessors.gltf",
        Error("an attribute refers to accessor 0, but there are 0"),
    ),
];

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad")
}

#[test]
fn every_bad_file_gives_a_clear_error_or_a_fatal_finding() {
    let mut failures = Vec::new();
    for (name, expect) in CASES {
        let path = dir().join(name);
        let got = std::panic::catch_unwind(|| io::read(&path));
        let got = match got {
            Ok(g) => g,
            Err(_) => {
                failures.push(format!("{name}: PANIC"));
                continue;
            }
        };
        match (expect, got) {
            (Error(want), Err(e)) => {
                let msg = e.to_string();
                // The message names the file (a missing external buffer names that file).
                if !msg.contains(name.split('.').next().unwrap_or(name))
                    && !msg.contains("missing.bin")
                {
                    failures.push(format!("{name}: error does not name the file: {msg}"));
                }
                if !msg.contains(want) {
                    failures.push(format!("{name}: expected `{want}`, got `{msg}`"));
                }
            }
            (Fatal(kind), Ok(m)) => {
                let r = validate(&m);
                match r.first_fatal() {
                    Some(f) if f.kind() == *kind => {}
                    other => failures.push(format!("{name}: expected fatal {kind}, got {other:?}")),
                }
            }
            (Loads(n), Ok(m)) => {
                if m.face_count() != *n || validate(&m).has_fatal() {
                    failures.push(format!(
                        "{name}: expected {n} clean faces, got {}",
                        m.face_count()
                    ));
                }
            }
            (Loads(_), Err(e)) => failures.push(format!("{name}: expected to load, got {e}")),
            (Error(want), Ok(_)) => {
                failures.push(format!("{name}: loaded, expected error `{want}`"))
            }
            (Fatal(kind), Err(e)) => {
                failures.push(format!("{name}: expected to load with {kind}, got {e}"))
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_suite_covers_every_committed_file_and_has_at_least_30() {
    let mut on_disk: Vec<String> = std::fs::read_dir(dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    on_disk.sort();
    let mut listed: Vec<String> = CASES.iter().map(|(n, _)| n.to_string()).collect();
    listed.sort();
    assert_eq!(on_disk, listed);
    assert!(listed.len() >= 30);
}

#[test]
fn truncating_valid_files_at_every_length_never_panics() {
    // Every prefix of small valid files in each format: errors, or a smaller mesh.
    let m = densify::Mesh::from_triangles(
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ],
        vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
    );
    for format in [
        io::Format::Obj,
        io::Format::Off,
        io::Format::Ply,
        io::Format::Glb,
        io::Format::Gltf,
    ] {
        let bytes = io::to_bytes(&m, format).unwrap();
        for cut in 0..bytes.len() {
            let r = std::panic::catch_unwind(|| io::parse(&bytes[..cut], format, Path::new("cut")));
            assert!(r.is_ok(), "{format:?} cut at {cut} panicked");
        }
    }
    let ascii = io::to_ply_bytes(&m, io::PlyEncoding::Ascii).unwrap();
    for cut in 0..ascii.len() {
        let r = std::panic::catch_unwind(|| {
            io::parse(&ascii[..cut], io::Format::Ply, Path::new("cut"))
        });
        assert!(r.is_ok(), "ASCII PLY cut at {cut} panicked");
    }
}

#[test]
fn extreme_magnitudes_go_through_every_stage_with_finite_results() {
    // Finite but extreme coordinates: tiny, huge, next to f32::MAX, subnormal, and a
    // mix of tiny and huge. Every stage either works with finite results (checked by
    // the simplifier's invariant checker, which refuses non-finite output) or says why.
    use densify::detect::{Detector, NgDetector, NgOptions};
    use densify::metro::{metro, MetroOptions};
    use densify::simplify::{check::check_result, simplify, SimplifyOptions};
    let sphere = densify::mesh::shapes::icosphere(3, 1.0);
    let scaled = |s: &dyn Fn(usize) -> f32| {
        let mut m = sphere.clone();
        for (i, p) in m.positions.iter_mut().enumerate() {
            *p = p.map(|c| c * s(i));
        }
        m
    };
    let cases = [
        ("1e-30", scaled(&|_| 1e-30)),
        ("1e30", scaled(&|_| 1e30)),
        ("3e38", scaled(&|_| 3e38)),
        ("subnormal", scaled(&|_| 1e-40)),
        ("mixed", scaled(&|i| if i % 2 == 0 { 1e30 } else { 1e-30 })),
    ];
    for (name, m) in &cases {
        for target in [4, m.faces.len() / 2] {
            let out = simplify(m, &[], &SimplifyOptions::default().faces(target)).unwrap();
            check_result(m, &[], &out).unwrap_or_else(|e| panic!("{name} {target}: {e}"));
            if !out.target_reached {
                assert!(out.reason.is_some(), "{name} {target}: no reason given");
            }
            if target > 4 {
                match metro(m, &out.mesh, &MetroOptions::default()) {
                    Ok(r) => assert!(r.forward.mean.is_finite(), "{name}: metro"),
                    Err(e) => assert!(e.to_string().contains("area"), "{name}: {e}"),
                }
            }
        }
        let d = NgDetector::new(NgOptions {
            nodes: 100,
            ..NgOptions::default()
        })
        .detect(m)
        .unwrap();
        assert!(!d.vertices.is_empty(), "{name}: no interest vertex");
        assert!(d.vertices.iter().all(|&v| (v as usize) < m.positions.len()));
        for format in [io::Format::Obj, io::Format::Ply, io::Format::Glb] {
            io::to_bytes(m, format).unwrap_or_else(|e| panic!("{name} {format:?}: {e}"));
        }
    }
}
