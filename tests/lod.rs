//! LOD sets end to end: level counts, frozen faces, outputs read back, manifest.

mod common;

use densify::detect::NgOptions;
use densify::lod::builder::{build, LodOptions, LodSet, MetroSampling, Preserve, Stage};
use densify::lod::export::{check_gltf, parse_glb};
use densify::lod::levels;
use densify::lod::manifest::{write_set, Input, Manifest, OutputFormat};
use densify::lod::predictor::{FaceSource, Predictor};
use densify::mesh::{frozen_faces, Group, Topology};
use densify::metro::{MetroOptions, Reference};
use densify::Mesh;
use std::path::PathBuf;

/// A bumpy torus of n × m quads (2nm faces) with normals, UVs (with a seam: the
/// wrap-around copies of the first row and column are separate vertices) and two
/// face groups with materials.
fn torus(n: u32, m: u32) -> Mesh {
    let mut pos = Vec::new();
    let mut nrm = Vec::new();
    let mut uv = Vec::new();
    let mut weld = Vec::new();
    let (rr, r0) = (2.0f32, 0.6f32);
    for i in 0..=n {
        let u = i as f32 / n as f32 * std::f32::consts::TAU;
        for j in 0..=m {
            let v = j as f32 / m as f32 * std::f32::consts::TAU;
            // Bumps make some regions more detailed than others.
            let r = r0 * (1.0 + 0.25 * (5.0 * u).sin().powi(8) * (2.0 * v).cos());
            pos.push([
                (rr + r * v.cos()) * u.cos(),
                (rr + r * v.cos()) * u.sin(),
                r * v.sin(),
            ]);
            nrm.push([v.cos() * u.cos(), v.cos() * u.sin(), v.sin()]);
            uv.push([i as f32 / n as f32, j as f32 / m as f32]);
            let (wi, wj) = (i % n, j % m);
            weld.push(wi * (m + 1) + wj);
        }
    }
    let id = |i: u32, j: u32| i * (m + 1) + j;
    let mut faces = Vec::new();
    let mut groups = Vec::new();
    for i in 0..n {
        for j in 0..m {
            faces.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            faces.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            let g = u32::from(i >= n / 2);
            groups.push(g);
            groups.push(g);
        }
    }
    // Seam copies share their representative's position exactly.
    for v in 0..pos.len() {
        pos[v] = pos[weld[v] as usize];
    }
    let count = pos.len();
    Mesh {
        positions: pos,
        normals: Some(nrm),
        uvs: Some(uv),
        faces,
        face_groups: Some(groups),
        groups: vec![
            Group {
                name: "left".into(),
                material: Some("clay".into()),
            },
            Group {
                name: "right".into(),
                material: Some("brass".into()),
            },
        ],
        weld,
        file_vertex_count: count,
    }
}

/// The paper's method (neural gas, frozen n-rings), whose invariants these tests check.
fn options(faces: Option<Vec<usize>>) -> LodOptions {
    LodOptions {
        faces,
        preserve: Preserve::Freeze,
        detector: NgOptions {
            nodes: 300,
            seed: 5,
            ..NgOptions::default()
        }
        .into(),
        metro_samples: Some(20_000),
        ..LodOptions::default()
    }
}

/// A scratch folder, kept for the glTF-Validator when the test command asks.
fn tmpdir(tag: &str) -> PathBuf {
    common::scratch(tag)
}

fn input_of(mesh: &Mesh) -> Input {
    Input {
        name: "torus".into(),
        faces: mesh.face_count(),
        vertices: mesh.vertex_count(),
        content_hash: "sha256:0".into(),
    }
}

/// Every frozen input face of every level is present in it, bit-identical.
fn assert_frozen_intact(mesh: &Mesh, set: &LodSet) {
    let topo = Topology::build(mesh).unwrap();
    for (li, l) in set.levels.iter().enumerate() {
        let frozen = frozen_faces(&topo, &mesh.weld, &set.detection.vertices, l.spec.ring).unwrap();
        let want: usize = frozen.iter().filter(|&&b| b).count();
        assert_eq!(want, l.frozen_faces, "level {li}");
        let r = &l.result;
        let mut found = 0;
        for (of, f) in r.mesh.faces.iter().enumerate() {
            let src = r.face_origin[of] as usize;
            if !frozen[src] {
                continue;
            }
            found += 1;
            for (&v, &w) in f.iter().zip(&mesh.faces[src]) {
                let a = r.mesh.positions[v as usize];
                let b = mesh.positions[w as usize];
                assert_eq!(
                    a.map(f32::to_bits),
                    b.map(f32::to_bits),
                    "level {li} face {src} moved"
                );
            }
        }
        assert_eq!(found, want, "level {li}: frozen faces missing");
    }
}

#[test]
fn explicit_levels_keep_frozen_faces_and_write_glb() {
    let mesh = torus(100, 50); // 10 000 faces: range [1500, 5000]
    let set = build(
        &mesh,
        &options(Some(vec![4800, 3600, 2400, 1600])),
        &Predictor::Midpoints,
        &mut |_| true,
    )
    .unwrap();
    assert_eq!(set.face_source, FaceSource::Given);
    let faces: Vec<usize> = set
        .levels
        .iter()
        .map(|l| l.result.mesh.face_count())
        .collect();
    for (l, f) in set.levels.iter().zip(&faces) {
        // The simplifier stops at the target or one below it (a boundary collapse).
        assert!(*f <= l.spec.faces && *f + 2 >= l.spec.faces, "{faces:?}");
    }
    assert!(faces.windows(2).all(|w| w[0] > w[1]), "{faces:?}");
    // Rings by the paper's rule (lowered only if the frozen set is too large).
    for l in &set.levels {
        assert!(l.spec.ring <= levels::paper_ring(l.spec.faces));
        assert_eq!(l.ring_requested, levels::paper_ring(l.spec.faces));
    }
    assert!(set.levels.iter().all(|l| l.frozen_faces > 0));
    assert_frozen_intact(&mesh, &set);
    // Measured in the background while the chain went on, with the original's samples
    // drawn once: the same reports as measuring each level on its own afterwards.
    let reference = Reference::new(&mesh).unwrap();
    let (sampling, face_sampling) = MetroSampling::Uniform.options();
    let alone = MetroOptions {
        samples: Some(20_000),
        sampling,
        face_sampling,
        ..MetroOptions::default()
    };
    for l in &set.levels {
        assert_eq!(reference.compare(&l.result.mesh, &alone).unwrap(), l.error);
        assert_eq!(l.error.sample_counts.forward.vertex, 0);
    }
    // Coarser levels are worse, and switch points fall.
    let e: Vec<f64> = set
        .levels
        .iter()
        .map(|l| l.error.relative.forward.mean)
        .collect();
    assert!(e.windows(2).all(|w| w[0] <= w[1]), "{e:?}");
    let c: Vec<f64> = set.levels.iter().map(|l| l.screen_coverage).collect();
    assert!(c.windows(2).all(|w| w[0] >= w[1]) && c[3] == 0.0, "{c:?}");

    let dir = tmpdir("glb");
    let m = write_set(
        &set,
        &dir,
        "torus",
        OutputFormat::Glb,
        input_of(&mesh),
        serde_json::json!({}),
    )
    .unwrap();
    let bytes = std::fs::read(dir.join("torus.glb")).unwrap();
    let (doc, bin) = parse_glb(&bytes).unwrap();
    assert_eq!(check_gltf(&doc, &[bin.len()]).unwrap(), 4);
    // Each level's mesh has both materials, and normals and UVs.
    for li in 0..4 {
        let prims = doc["meshes"][li]["primitives"].as_array().unwrap();
        assert_eq!(prims.len(), 2, "level {li}");
        for p in prims {
            assert!(p["attributes"]["NORMAL"].is_u64() && p["attributes"]["TEXCOORD_0"].is_u64());
        }
    }
    assert_eq!(
        doc["nodes"][0]["extras"]["MSFT_screencoverage"]
            .as_array()
            .unwrap()
            .len(),
        4
    );
    // Our reader (which reads every mesh of the file) sees all levels' faces.
    let back = densify::mesh::io::read(&dir.join("torus.glb")).unwrap();
    assert_eq!(back.face_count(), faces.iter().sum::<usize>());
    assert!(back.normals.is_some() && back.uvs.is_some());
    // The manifest on disk is the returned one and matches the files.
    let on_disk: Manifest =
        serde_json::from_slice(&std::fs::read(dir.join("torus.lod.json")).unwrap()).unwrap();
    assert_eq!(on_disk, m);
    assert_eq!(m.files, vec!["torus.glb".to_string()]);
    assert_eq!(m.levels.iter().map(|l| l.faces).collect::<Vec<_>>(), faces);
    for (li, l) in m.levels.iter().enumerate() {
        let idx = doc["meshes"][li]["primitives"][0]["indices"]
            .as_u64()
            .unwrap() as usize;
        let n0 = doc["accessors"][idx]["count"].as_u64().unwrap() as usize;
        let idx1 = doc["meshes"][li]["primitives"][1]["indices"]
            .as_u64()
            .unwrap() as usize;
        let n1 = doc["accessors"][idx1]["count"].as_u64().unwrap() as usize;
        assert_eq!((n0 + n1) / 3, l.faces);
        assert_eq!(
            doc["nodes"][0]["extras"]["MSFT_screencoverage"][li]
                .as_f64()
                .unwrap(),
            l.screen_coverage
        );
        assert!(
            l.error.relative.forward.mean > 0.0
                && l.error.absolute.forward.max >= l.error.absolute.forward.mean
        );
    }
    common::finish(&dir);
}

#[test]
fn predicted_levels_write_obj_and_gltf() {
    let mesh = torus(90, 40); // 7200 faces: range [1500, 3600]
    let range = levels::level_range(mesh.face_count()).unwrap();
    let set = build(
        &mesh,
        &options(None),
        &Predictor::embedded().unwrap(),
        &mut |_| true,
    )
    .unwrap();
    assert!(matches!(set.face_source, FaceSource::Predicted { .. }));
    let targets: Vec<usize> = set.levels.iter().map(|l| l.spec.faces).collect();
    assert_eq!(targets.len(), 4);
    assert!(targets.windows(2).all(|w| w[0] > w[1]), "{targets:?}");
    assert!(
        targets.iter().all(|&f| f >= range.lo && f <= range.hi),
        "{targets:?}"
    );
    // Each predicted count lies in its own sub-range (finest level ↔ top sub-range).
    let subs = levels::sub_ranges(range, 4);
    for (i, &f) in targets.iter().enumerate() {
        let s = subs[3 - i];
        assert!(f >= s.lo && f <= s.hi + 2, "level {i}: {f} outside {s:?}");
    }
    assert_frozen_intact(&mesh, &set);

    let dir = tmpdir("obj");
    let m = write_set(
        &set,
        &dir,
        "t",
        OutputFormat::Obj,
        input_of(&mesh),
        serde_json::json!({}),
    )
    .unwrap();
    assert_eq!(
        m.files,
        (0..4).map(|i| format!("t_LOD{i}.obj")).collect::<Vec<_>>()
    );
    for (i, l) in m.levels.iter().enumerate() {
        let back = densify::mesh::io::read(&dir.join(&m.files[i])).unwrap();
        assert_eq!(back.face_count(), l.faces);
        assert!(back.uvs.is_some() && back.normals.is_some());
        let mats: Vec<Option<String>> = back.groups.iter().map(|g| g.material.clone()).collect();
        assert!(
            mats.contains(&Some("clay".into())) && mats.contains(&Some("brass".into())),
            "{mats:?}"
        );
    }
    let m = write_set(
        &set,
        &dir,
        "t",
        OutputFormat::Gltf,
        input_of(&mesh),
        serde_json::json!({}),
    )
    .unwrap();
    assert_eq!(m.files, vec!["t.gltf".to_string(), "t.bin".to_string()]);
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("t.gltf")).unwrap()).unwrap();
    let bin = std::fs::read(dir.join("t.bin")).unwrap();
    assert_eq!(check_gltf(&doc, &[bin.len()]).unwrap(), 4);
    let back = densify::mesh::io::read(&dir.join("t.gltf")).unwrap();
    assert_eq!(
        back.face_count(),
        m.levels.iter().map(|l| l.faces).sum::<usize>()
    );
    common::finish(&dir);
}

#[test]
fn small_inputs_get_a_smaller_chain() {
    let mesh = torus(40, 20); // 1600 faces: range [200, 800]
    let set = build(
        &mesh,
        &options(None),
        &Predictor::embedded().unwrap(),
        &mut |_| true,
    )
    .unwrap();
    let f: Vec<usize> = set
        .levels
        .iter()
        .map(|l| l.result.mesh.face_count())
        .collect();
    assert_eq!(set.range, levels::FaceRange { lo: 200, hi: 800 });
    assert_eq!(f.len(), 4);
    assert!(
        f.windows(2).all(|w| w[0] > w[1]) && f[0] <= 800 && f[3] >= 190,
        "{f:?}"
    );
    assert_frozen_intact(&mesh, &set);
}

#[test]
fn any_detector_drives_the_chain() {
    // The comparison detectors plug into the builder like the neural gas: the set's
    // detection is theirs and its interest faces stay intact in every level.
    let mesh = torus(40, 20);
    for name in ["ms", "3dh"] {
        let o = LodOptions {
            detector: densify::detect::DetectorSpec::from_name(name, 0, 0, None).unwrap(),
            ..options(Some(vec![700, 400]))
        };
        let set = build(&mesh, &o, &Predictor::Midpoints, &mut |_| true).unwrap();
        assert_eq!(set.detection.detector, name);
        assert!(!set.detection.vertices.is_empty());
        assert_frozen_intact(&mesh, &set);
    }
}

#[test]
fn bad_requests_are_errors() {
    let mesh = torus(40, 20);
    let p = Predictor::Midpoints;
    assert!(build(&mesh, &options(Some(vec![500, 600])), &p, &mut |_| true).is_err());
    assert!(build(&mesh, &options(Some(vec![1600, 600])), &p, &mut |_| true).is_err());
    let mut o = options(Some(vec![700, 400]));
    o.rings = Some(vec![1, 2]);
    assert!(build(&mesh, &o, &p, &mut |_| true).is_err());
    let tiny = Mesh::from_triangles(
        vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        vec![[0, 1, 2]],
    );
    assert!(build(&tiny, &options(None), &p, &mut |_| true).is_err());
    // Cancelling from the progress callback stops the build.
    let r = build(&mesh, &options(Some(vec![700, 400])), &p, &mut |_| false);
    assert!(matches!(r, Err(densify::Error::Cancelled)));
    // Also once level 0 is being measured in the background: the build stops at
    // level 1's hand-over and waits for level 0's measurement to end.
    let r = build(&mesh, &options(Some(vec![700, 500, 400])), &p, &mut |s| {
        s != Stage::Measure { level: 1 }
    });
    assert!(matches!(r, Err(densify::Error::Cancelled)));
}
