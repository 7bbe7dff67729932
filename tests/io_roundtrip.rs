//! Round trips through every format, cross-format chains, exact float round trips,
//! atomic writes, and a cross-check of the OBJ reader against tobj.

use densify::mesh::io::{self, Format, PlyEncoding};
use densify::mesh::{Group, Topology};
use densify::Mesh;
use std::path::{Path, PathBuf};

/// A unit square split into two triangles plus a tetrahedron apex: 5 vertices, 4 faces.
fn plain() -> Mesh {
    Mesh::from_triangles(
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.5, 0.5, 0.75],
        ],
        vec![[0, 2, 1], [0, 3, 2], [0, 1, 4], [1, 2, 4]],
    )
}

/// `plain` with per-vertex normals and UVs and two face groups (contiguous).
fn attributed() -> Mesh {
    let mut m = plain();
    m.normals = Some(vec![
        [0.0, 0.0, -1.0],
        [0.0, 0.6, -0.8],
        [0.6, 0.0, 0.8],
        [-1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0],
    ]);
    m.uvs = Some(vec![
        [0.0, 0.0],
        [1.0, 0.0],
        [1.0, 1.0],
        [0.0, 1.0],
        [0.5, 0.125],
    ]);
    m.face_groups = Some(vec![0, 0, 1, 1]);
    m.groups = vec![
        Group {
            name: "base".into(),
            material: Some("stone".into()),
        },
        Group {
            name: "roof".into(),
            material: Some("tile".into()),
        },
    ];
    m
}

/// Deterministic pseudo-random f32 values of every magnitude (fixed-seed LCG).
fn awkward_floats(n: usize) -> Vec<f32> {
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    (0..n)
        .map(|_| loop {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let x = f32::from_bits((s >> 32) as u32);
            if x.is_finite() {
                break x;
            }
        })
        .collect()
}

fn tmp_dir(tag: &str) -> PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let n = N.fetch_add(1, Ordering::Relaxed);
    let d = std::env::temp_dir().join(format!("densify-rt-{tag}-{}-{n}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn through_file(m: &Mesh, ext: &str) -> Mesh {
    let dir = tmp_dir(ext);
    let p = dir.join(format!("mesh.{ext}"));
    io::write(&p, m).unwrap();
    let back = io::read(&p).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    back
}

#[test]
fn every_writable_format_round_trips_plain_meshes_exactly() {
    for ext in ["obj", "off", "ply", "gltf", "glb"] {
        assert_eq!(through_file(&plain(), ext), plain(), "{ext}");
    }
}

#[test]
fn attributes_and_groups_round_trip_where_the_format_has_them() {
    let m = attributed();
    // OBJ and glTF keep everything.
    assert_eq!(through_file(&m, "obj"), m, "obj");
    assert_eq!(through_file(&m, "gltf"), m, "gltf");
    assert_eq!(through_file(&m, "glb"), m, "glb");
    // PLY and OFF have no groups; normals and UVs survive.
    let mut no_groups = m.clone();
    no_groups.face_groups = None;
    no_groups.groups.clear();
    assert_eq!(through_file(&m, "ply"), no_groups, "ply");
    assert_eq!(through_file(&m, "off"), no_groups, "off");
    for enc in [
        PlyEncoding::Ascii,
        PlyEncoding::BinaryLittleEndian,
        PlyEncoding::BinaryBigEndian,
    ] {
        let b = io::to_ply_bytes(&m, enc).unwrap();
        assert_eq!(
            io::parse(&b, Format::Ply, Path::new("m.ply")).unwrap(),
            no_groups,
            "{enc:?}"
        );
    }
}

#[test]
fn obj_seams_survive_a_round_trip_with_their_weld_ids() {
    let src = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 7 7 7\n\
               vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\n\
               vn 0 0 1\nvn 0 1 0\n\
               f 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/5/2 4/4/1\n";
    let m = io::parse(src.as_bytes(), Format::Obj, Path::new("s.obj")).unwrap();
    assert_eq!(m.file_vertex_count, 5);
    assert_eq!(m.vertex_count(), 6);
    assert_eq!(m.weld, vec![0, 1, 2, 3, 4, 2]);
    assert_eq!(through_file(&m, "obj"), m);
    // PLY keeps the seam in its `weld` property (rows = render vertices).
    let ply = through_file(&m, "ply");
    assert_eq!(ply.weld, m.weld);
    assert_eq!(ply.positions, m.positions);
    assert_eq!(ply.faces, m.faces);
    assert_eq!(ply.uvs, m.uvs);
    assert_eq!(ply.file_vertex_count, 6);
    // The seam is not a hole: the square has one boundary loop of 4 edges.
    let t = Topology::build(&m).unwrap();
    assert_eq!(t.boundary_edges.len(), 4);
    assert_eq!(t.boundary_loops.len(), 1);
}

#[test]
fn float_values_survive_text_formats_bit_for_bit() {
    let vals = awkward_floats(300);
    let positions: Vec<[f32; 3]> = vals.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    let faces = (0..positions.len() as u32 / 3)
        .map(|i| [3 * i, 3 * i + 1, 3 * i + 2])
        .collect();
    let m = Mesh::from_triangles(positions, faces);
    for format in [Format::Obj, Format::Off] {
        let b = io::to_bytes(&m, format).unwrap();
        let back = io::parse(&b, format, Path::new("f")).unwrap();
        let bits = |m: &Mesh| {
            m.positions
                .iter()
                .flatten()
                .map(|x| x.to_bits())
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&back), bits(&m), "{format:?}");
    }
    let b = io::to_ply_bytes(&m, PlyEncoding::Ascii).unwrap();
    assert_eq!(io::parse(&b, Format::Ply, Path::new("f.ply")).unwrap(), m);
}

#[test]
fn a_chain_through_all_formats_keeps_order_and_topology() {
    let mut m = plain();
    for ext in ["ply", "off", "glb", "gltf", "obj", "ply"] {
        m = through_file(&m, ext);
    }
    assert_eq!(m, plain());
}

/// Binary STL of a mesh, written here since densify does not write STL.
fn stl_of(m: &Mesh) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&(m.faces.len() as u32).to_le_bytes());
    for f in &m.faces {
        b.extend_from_slice(&[0u8; 12]);
        for &v in f {
            for x in m.positions[v as usize] {
                b.extend_from_slice(&x.to_le_bytes());
            }
        }
        b.extend_from_slice(&[0, 0]);
    }
    b
}

#[test]
fn stl_of_a_mesh_reads_back_as_the_same_indexed_mesh() {
    // plain() uses its vertices in first-appearance order 0, 2, 1, 3, 4.
    let m = io::parse(&stl_of(&plain()), Format::Stl, Path::new("p.stl")).unwrap();
    let p = plain();
    let order = [0usize, 2, 1, 3, 4];
    let expect: Vec<[f32; 3]> = order.iter().map(|&i| p.positions[i]).collect();
    assert_eq!(m.positions, expect);
    assert_eq!(m.faces, vec![[0, 1, 2], [0, 3, 1], [0, 2, 4], [2, 1, 4]]);
    // ASCII STL of the same triangles agrees.
    let mut s = String::from("solid p\n");
    for f in &p.faces {
        s.push_str("facet normal 0 0 0\nouter loop\n");
        for &v in f {
            let q = p.positions[v as usize];
            s.push_str(&format!("vertex {} {} {}\n", q[0], q[1], q[2]));
        }
        s.push_str("endloop\nendfacet\n");
    }
    s.push_str("endsolid p\n");
    assert_eq!(
        io::parse(s.as_bytes(), Format::Stl, Path::new("p.stl")).unwrap(),
        m
    );
}

#[test]
fn failed_writes_leave_no_partial_or_temporary_file() {
    let dir = tmp_dir("atomic");
    let target = dir.join("out.obj");
    std::fs::write(&target, b"old content").unwrap();
    // An invalid mesh is rejected before anything is written.
    let mut bad = plain();
    bad.faces.push([0, 1, 99]);
    assert!(io::write(&target, &bad).is_err());
    assert_eq!(std::fs::read(&target).unwrap(), b"old content");
    // So is a NaN or an infinity, in every format, named with its vertex.
    let mut nan = attributed();
    nan.positions[2][1] = f32::NAN;
    let mut inf = attributed();
    inf.normals.as_mut().unwrap()[1][0] = f32::INFINITY;
    let mut nan_uv = attributed();
    nan_uv.uvs.as_mut().unwrap()[3][1] = f32::NAN;
    for (m, want) in [
        (&nan, "vertex 2 has a NaN or infinite coordinate"),
        (&inf, "vertex 1 has a NaN or infinite normal"),
        (&nan_uv, "vertex 3 has a NaN or infinite uv"),
    ] {
        for ext in ["obj", "ply", "off", "gltf", "glb"] {
            let t = dir.join(format!("out.{ext}"));
            let e = io::write(&t, m).unwrap_err().to_string();
            assert!(e.contains(want), "{ext}: {e}");
            assert!(ext == "obj" || !t.exists(), "{ext}: a file was written");
        }
    }
    assert_eq!(std::fs::read(&target).unwrap(), b"old content");
    // The rename fails when the target is a non-empty folder: the temporary goes too.
    let folder = dir.join("taken.ply");
    std::fs::create_dir_all(folder.join("inside")).unwrap();
    assert!(io::write(&folder, &plain()).is_err());
    // Unknown extension, missing folder.
    assert!(io::write(&dir.join("out.xyz"), &plain()).is_err());
    assert!(io::write(&dir.join("no/such/dir/out.obj"), &plain()).is_err());
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, vec!["out.obj", "taken.ply"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn obj_reader_agrees_with_tobj_on_triangles_and_groups() {
    // Quads, a pentagon, negative indices, two groups, UVs and normals.
    let src = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\nv 3 0.5 0\n\
               vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n\
               o left\nf 4/1/1 1/2/1 2/3/1 3/1/1\n\
               o right\nf 2/1/1 5/2/1 7/3/1 6/1/1 3/2/1\nf -5 -3 -2\n";
    let ours = io::parse(src.as_bytes(), Format::Obj, Path::new("x.obj")).unwrap();
    let opts = tobj::LoadOptions {
        single_index: false,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, _) = tobj::load_obj_buf(&mut src.as_bytes(), &opts, |_| {
        Ok((Vec::new(), Default::default()))
    })
    .unwrap();
    // tobj numbers vertices per model by first use; compare triangles as positions.
    let mut theirs: Vec<[[f32; 3]; 3]> = Vec::new();
    for md in &models {
        let p = &md.mesh.positions;
        for t in md.mesh.indices.chunks_exact(3) {
            theirs.push([t[0], t[1], t[2]].map(|i| {
                [
                    p[3 * i as usize],
                    p[3 * i as usize + 1],
                    p[3 * i as usize + 2],
                ]
            }));
        }
    }
    let mine: Vec<[[f32; 3]; 3]> = ours
        .faces
        .iter()
        .map(|f| f.map(|v| ours.positions[v as usize]))
        .collect();
    assert_eq!(mine, theirs);
    let names: Vec<&str> = models.iter().map(|m| m.name.as_str()).collect();
    let groups: Vec<&str> = ours.groups.iter().map(|g| g.name.as_str()).collect();
    assert_eq!(groups, names);
    // And we keep all 7 `v` lines in file order, where tobj's "right" model starts at v2.
    assert_eq!(ours.file_vertex_count, 7);
    assert_eq!(ours.positions[6], [3.0, 0.5, 0.0]);
}

#[test]
fn every_committed_sample_file_is_the_same_closed_pyramid() {
    // tests/data/good holds one square pyramid (apex at z = 0.8) in every format and
    // variant: 5 positions, a quad base fanned into 2 triangles + 4 sides = 6 faces,
    // closed, genus 0, 9 edges.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/good");
    let mut expect = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.5, 0.5, 0.8f32],
    ];
    expect.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let p = entry.unwrap().path();
        let m = io::read(&p).unwrap_or_else(|e| panic!("{e}"));
        let t = Topology::build(&m).unwrap();
        let name = p.display();
        assert_eq!(m.face_count(), 6, "{name}");
        assert_eq!(t.edges.len(), 9, "{name}");
        assert!(t.is_closed_manifold(), "{name}");
        assert_eq!(t.genus(), Some(0), "{name}");
        let mut reps: Vec<[f32; 3]> = (0..m.vertex_count() as u32)
            .filter(|&v| m.weld_id(v) == v)
            .map(|v| m.positions[v as usize])
            .collect();
        reps.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(reps, expect, "{name}");
        seen += 1;
    }
    assert_eq!(seen, 10);
}
