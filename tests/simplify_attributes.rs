//! Attribute-aware simplification (normals and UVs in the quadrics): exact results on
//! linear fields, seams, frozen attributes, the weight-0 switch and determinism.

mod common;

use common::{cut_uv_seam, grid, radial_normals, sphere, Rng};
use densify::mesh::{frozen_faces, Topology};
use densify::simplify::{check::check_result, simplify, SimplifyOptions};
use densify::Mesh;

/// The UV field of the flat tests: linear in (x, y), not aligned with the axes.
fn field(p: [f32; 3]) -> [f64; 2] {
    let (x, y) = (p[0] as f64, p[1] as f64);
    [0.3 * x + 0.2 * y + 0.1, -0.5 * x + 2.0 * y]
}

/// A flat 10×10 grid with vertices jittered inside the plane z = 0, the UV field
/// [`field`], and a UV seam along the column x = ½: the right half's chart is shifted
/// by 1 in u, its faces use copies of the seam vertices carrying the shifted u.
fn flat_seamed_grid() -> (Mesh, Vec<u32>) {
    let n = 10;
    let mut m = grid(n, |_, _| 0.0);
    let mut rng = Rng(7);
    let h = 0.3 / n as f32;
    for j in 1..n {
        for i in 1..n {
            if i == n / 2 {
                continue;
            }
            let p = &mut m.positions[j * (n + 1) + i];
            p[0] += h * (rng.unit() as f32 - 0.5);
            p[1] += h * (rng.unit() as f32 - 0.5);
        }
    }
    let uvs: Vec<[f32; 2]> = m
        .positions
        .iter()
        .map(|&p| field(p).map(|c| c as f32))
        .collect();
    let copy = cut_uv_seam(&mut m, n, uvs);
    (m, copy)
}

#[test]
fn linear_uv_field_stays_exactly_linear_across_a_seam() {
    // Every face of the input carries the same linear field (up to the seam's shift),
    // so the attribute quadrics' optimum at any position is that field: every output
    // vertex's UV is the field at its (possibly moved) position, and the right chart
    // (seam copies included) keeps its shift of exactly 1 in u.
    let (m, _) = flat_seamed_grid();
    let nv = m.file_vertex_count;
    for target in [120, 40, 12] {
        let out = simplify(&m, &[], &SimplifyOptions::default().faces(target)).unwrap();
        check_result(&m, &[], &out).unwrap();
        assert!(out.faces_out <= target && out.faces_out + 2 >= target);
        let o = &out.mesh;
        let uv = o.uvs.as_ref().unwrap();
        let mut moved = 0;
        for (v, &p) in o.positions.iter().enumerate() {
            let r = out.vertex_origin[v] as usize;
            let shift = if r >= nv || m.positions[r][0] > 0.5 {
                1.0
            } else {
                0.0
            };
            let want = field(p);
            let got = uv[v].map(|c| c as f64);
            assert!(
                (got[0] - want[0] - shift).abs() < 2e-6 && (got[1] - want[1]).abs() < 2e-6,
                "target {target}: uv {got:?} at {p:?}, want {want:?} + {shift}"
            );
            moved += (p != m.positions[r]) as usize;
        }
        assert!(moved > 0, "some vertices moved (optimal placement)");
        // The seam stays one seam: copies are still welded, no hole opens.
        let topo = Topology::build(o).unwrap();
        assert_eq!(topo.boundary_loops.len(), 1);
    }
}

/// A bumpy open grid with smooth per-vertex normals (of the height field) and UVs
/// (x, y), no seams.
fn bumpy_with_attributes(n: usize) -> Mesh {
    let h = |x: f32, y: f32| 0.15 * (5.0 * x).sin() * (4.0 * y).cos();
    let mut m = grid(n, h);
    let normals = m
        .positions
        .iter()
        .map(|p| {
            let (x, y) = (p[0], p[1]);
            let hx = 0.75 * (5.0 * x).cos() * (4.0 * y).cos();
            let hy = -0.6 * (5.0 * x).sin() * (4.0 * y).sin();
            let l = (hx * hx + hy * hy + 1.0).sqrt();
            [-hx / l, -hy / l, 1.0 / l]
        })
        .collect();
    m.uvs = Some(m.positions.iter().map(|p| [p[0], p[1]]).collect());
    m.normals = Some(normals);
    m
}

#[test]
fn weight_zero_gives_the_geometry_only_collapse_sequence() {
    // With both weights 0 the attributes do not enter the costs: positions and faces
    // equal those of the same mesh stripped of its attributes.
    let m = bumpy_with_attributes(16);
    let mut bare = m.clone();
    bare.normals = None;
    bare.uvs = None;
    let off = SimplifyOptions::default()
        .faces(60)
        .attribute_weights(0.0, 0.0);
    let a = simplify(&m, &[], &off).unwrap();
    let b = simplify(&bare, &[], &off).unwrap();
    let c = simplify(&bare, &[], &SimplifyOptions::default().faces(60)).unwrap();
    assert_eq!(a.mesh.positions, b.mesh.positions);
    assert_eq!(a.mesh.faces, b.mesh.faces);
    assert_eq!(b.mesh, c.mesh, "no attributes: the weights change nothing");
    // With attribute weights the order or placement changes.
    let on = simplify(&m, &[], &SimplifyOptions::default().faces(60)).unwrap();
    assert_ne!(on.mesh.positions, a.mesh.positions);
    // Every normal is of unit length.
    for n in on.mesh.normals.as_ref().unwrap() {
        let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        assert!((l - 1.0).abs() < 1e-5, "{n:?}");
    }
}

#[test]
fn frozen_attributes_stay_bit_identical_and_output_is_deterministic() {
    let m = bumpy_with_attributes(20);
    let topo = Topology::build(&m).unwrap();
    let frozen = frozen_faces(&topo, &[], &[45, 200, 310], 2).unwrap();
    for strict in [false, true] {
        let opts = SimplifyOptions::default().faces(150).strict_freeze(strict);
        let a = simplify(&m, &frozen, &opts).unwrap();
        check_result(&m, &frozen, &a).unwrap();
        let b = simplify(&m, &frozen, &opts).unwrap();
        assert_eq!(a.mesh, b.mesh);
    }
}

#[test]
fn sphere_with_normals_keeps_them_close_to_the_true_normals() {
    // On a sphere the stored normals are the radial directions. After simplification
    // each output normal must still be close to the radial direction at its vertex,
    // with attribute quadrics as well as with interpolation (the sphere's faces are
    // nearly tangent, so both are accurate). Frozen faces are checked on the way.
    let mut m = sphere(3);
    m.normals = Some(radial_normals(&m));
    let topo = Topology::build(&m).unwrap();
    let frozen = frozen_faces(&topo, &[], &[3], 1).unwrap();
    let target = m.faces.len() / 4;
    for w in [0.0, 0.1, 1.0] {
        let opts = SimplifyOptions::default()
            .faces(target)
            .attribute_weights(w, 0.0);
        let out = simplify(&m, &frozen, &opts).unwrap();
        check_result(&m, &frozen, &out).unwrap();
        let o = &out.mesh;
        for (v, n) in o.normals.as_ref().unwrap().iter().enumerate() {
            let p = o.positions[v];
            let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
            let c = (0..3).map(|k| n[k] * p[k] / l).sum::<f32>();
            assert!(c > 0.98, "weight {w}: normal {n:?} at {p:?} (cos {c})");
        }
    }
}

#[test]
fn bad_weights_are_refused_with_their_name() {
    let m = bumpy_with_attributes(4);
    for (n, uv, name) in [(-1.0, 0.0, "normal"), (0.0, f64::NAN, "uv")] {
        let opts = SimplifyOptions::default().attribute_weights(n, uv);
        let e = simplify(&m, &[], &opts).unwrap_err().to_string();
        assert!(e.contains(&format!("{name} weight")), "{e}");
    }
}
