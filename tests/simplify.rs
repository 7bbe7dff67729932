//! Simplification: exact results on tiny meshes, invariants on generated ones.

mod common;

use common::{cube, cut_uv_seam, grid, sphere, torus, Rng};
use densify::mesh::{frozen_faces, Topology};
use densify::simplify::{check::check_result, simplify, Simplifier, SimplifyOptions};
use densify::{Error, Mesh};

fn close(a: [f32; 3], b: [f32; 3], eps: f32) -> bool {
    (0..3).all(|k| (a[k] - b[k]).abs() <= eps)
}

#[test]
fn flat_grid_collapses_to_two_triangles_on_its_corners() {
    let m = grid(4, |_, _| 0.0);
    let out = simplify(&m, &[], &SimplifyOptions::default().faces(2)).unwrap();
    check_result(&m, &[], &out).unwrap();
    assert_eq!(out.faces_out, 2);
    assert!(out.target_reached);
    assert_eq!(out.mesh.positions.len(), 4);
    for c in [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ] {
        assert!(
            out.mesh.positions.iter().any(|&p| close(p, c, 1e-6)),
            "corner {c:?}"
        );
    }
    assert!((out.mesh.area() - 1.0).abs() < 1e-6);
    // Orientation kept: both faces still face +z.
    for f in &out.mesh.faces {
        assert!(out.mesh.face_normal(f)[2] > 0.99);
    }
}

#[test]
fn cube_keeps_its_eight_corners() {
    let m = cube(3);
    assert_eq!(m.faces.len(), 108);
    let out = simplify(&m, &[], &SimplifyOptions::default().faces(12)).unwrap();
    check_result(&m, &[], &out).unwrap();
    assert_eq!(out.faces_out, 12);
    assert_eq!(out.mesh.positions.len(), 8);
    for i in 0..8 {
        let c = [(i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32];
        assert!(
            out.mesh.positions.iter().any(|&p| close(p, c, 1e-5)),
            "corner {c:?}"
        );
    }
    assert!((out.mesh.area() - 6.0).abs() < 1e-4);
    // Below 12 faces every collapse would cut a corner; it still goes on (cost > 0)
    // but must stay a closed genus-0 surface.
    let out = simplify(&m, &[], &SimplifyOptions::default().faces(4)).unwrap();
    check_result(&m, &[], &out).unwrap();
    assert_eq!(
        out.faces_out, 4,
        "a tetrahedron is the smallest closed surface"
    );
}

#[test]
fn frozen_face_survives_bit_identical_and_an_unreachable_target_is_reported() {
    let m = grid(4, |_, _| 0.0);
    // Frozen: the first triangle of quad (1, 1), all of whose vertices are interior.
    let mut frozen = vec![false; m.faces.len()];
    frozen[10] = true;
    let out = simplify(&m, &frozen, &SimplifyOptions::default().faces(0)).unwrap();
    check_result(&m, &frozen, &out).unwrap();
    assert_eq!(out.frozen_faces, 1);
    // Everything free collapses away (onto the frozen vertices, which stay put), and the
    // frozen triangle alone is left: the target 0 is unreachable and that is said.
    assert_eq!(out.faces_out, 1);
    assert_eq!(
        out.mesh.faces[0].map(|v| out.vertex_origin[v as usize]),
        m.faces[10]
    );
    assert!(!out.target_reached);
    assert!(out
        .reason
        .as_deref()
        .unwrap()
        .contains("frozen region alone has 1 faces"));
    // A reachable target with the frozen face: between target − 2 and target.
    let out = simplify(&m, &frozen, &SimplifyOptions::default().faces(8)).unwrap();
    check_result(&m, &frozen, &out).unwrap();
    assert!(out.target_reached);
    assert!((6..=8).contains(&out.faces_out));
}

#[test]
fn strict_freeze_never_removes_a_vertex_into_the_frozen_region() {
    // 2×2 grid; frozen: face 0 = corner (0,0), side midpoint (½,0), centre (½,½).
    // Border mode: the free side midpoints slide into corners, and (0,½) may also go
    // onto the frozen corner (0,0): 5 vertices, 4 on the boundary, F = 2·5 − 4 − 2 = 4
    // (or 5 when (0,½) slides to (0,1) first; the tie is decided by rounding).
    // Strict mode: (0,½) has only the free corner (0,1) to go to, which keeps the
    // boundary vertex count at 5 with 6 vertices: F = 2·6 − 5 − 2 = 5.
    // A zero error bound allows only these cost-free collapses (cutting a corner
    // costs).
    let m = grid(2, |_, _| 0.0);
    let mut frozen = vec![false; m.faces.len()];
    frozen[0] = true;
    let opts = SimplifyOptions::default().faces(0).max_error(1e-12);
    let border = simplify(&m, &frozen, &opts).unwrap();
    check_result(&m, &frozen, &border).unwrap();
    let opts = opts.strict_freeze(true);
    let strict = simplify(&m, &frozen, &opts).unwrap();
    check_result(&m, &frozen, &strict).unwrap();
    assert!((4..=5).contains(&border.faces_out));
    assert_eq!(strict.faces_out, 5);
    assert!(!strict.target_reached);
    assert!(strict.reason.as_deref().unwrap().contains("maximum error"));
    for out in [&border, &strict] {
        assert!((out.mesh.area() - 1.0).abs() < 1e-6);
    }
}

#[test]
fn open_boundary_keeps_its_outline() {
    let m = grid(16, |x, y| {
        0.3 * (3.0 * x).sin() * (3.0 * y).sin() * (1.0 - x) * (1.0 - y)
    });
    let out = simplify(&m, &[], &SimplifyOptions::default().faces(60)).unwrap();
    check_result(&m, &[], &out).unwrap();
    assert!(out.faces_out <= 60 && out.faces_out >= 58);
    let topo = Topology::build(&out.mesh).unwrap();
    assert_eq!(topo.boundary_loops.len(), 1);
    for &v in &topo.boundary_loops[0] {
        let p = out.mesh.positions[v as usize];
        let on_side = p[0].abs() < 1e-3
            || (p[0] - 1.0).abs() < 1e-3
            || p[1].abs() < 1e-3
            || (p[1] - 1.0).abs() < 1e-3;
        assert!(on_side, "boundary vertex {p:?} left the outline");
    }
    for c in [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]] {
        assert!(topo.boundary_loops[0].iter().any(|&v| {
            let p = out.mesh.positions[v as usize];
            (p[0] - c[0]).abs() < 1e-3 && (p[1] - c[1]).abs() < 1e-3
        }));
    }
}

/// Outward orientation on a sphere: every face normal points away from the centre.
fn all_outward_sphere(m: &Mesh) -> bool {
    m.faces.iter().enumerate().all(|(i, f)| {
        let n = m.face_normal(f);
        let c = f.iter().fold([0.0f64; 3], |a, &v| {
            let p = m.positions[v as usize];
            [a[0] + p[0] as f64, a[1] + p[1] as f64, a[2] + p[2] as f64]
        });
        let d = n[0] * c[0] + n[1] * c[1] + n[2] * c[2];
        if d <= -0.1 {
            eprintln!("face {i} {:?} d {d}", f.map(|v| m.positions[v as usize]));
        }
        // Fins standing on the frozen border (d ≈ 0) can occur at unreachable targets;
        // a flipped face has d ≈ −3.
        d > -0.1
    })
}

#[test]
fn sphere_and_torus_invariants_with_random_frozen_sets() {
    for (name, m) in [("sphere", sphere(4)), ("torus", torus(48, 24, 0.35))] {
        let topo = Topology::build(&m).unwrap();
        let mut rng = Rng(7);
        let seeds: Vec<u32> = (0..6)
            .map(|_| (rng.next() % m.positions.len() as u64) as u32)
            .collect();
        for ring in [0, 1, 2] {
            let frozen = frozen_faces(&topo, &[], &seeds, ring).unwrap();
            for target in [m.faces.len() / 4, 400, 100] {
                let opts = SimplifyOptions::default().faces(target);
                let out = simplify(&m, &frozen, &opts).unwrap();
                check_result(&m, &frozen, &out)
                    .unwrap_or_else(|e| panic!("{name} r{ring} t{target}: {e}"));
                let nfrozen = frozen.iter().filter(|&&x| x).count();
                if out.target_reached {
                    assert!(out.faces_out + 2 >= target && out.faces_out <= target);
                } else {
                    assert!(
                        nfrozen * 2 > target,
                        "{name} r{ring} t{target}: {:?}",
                        out.reason
                    );
                }
                if name == "sphere" {
                    assert!(
                        all_outward_sphere(&out.mesh),
                        "{name} r{ring} t{target}: a face flipped"
                    );
                }
            }
        }
    }
}

#[test]
fn output_is_deterministic() {
    let m = torus(40, 20, 0.3);
    let topo = Topology::build(&m).unwrap();
    let frozen = frozen_faces(&topo, &[], &[5, 300, 601], 2).unwrap();
    let opts = SimplifyOptions::default().faces(300);
    let a = simplify(&m, &frozen, &opts).unwrap();
    let b = simplify(&m, &frozen, &opts).unwrap();
    assert_eq!(a.mesh, b.mesh);
    assert_eq!(a.vertex_origin, b.vertex_origin);
}

#[test]
fn stepping_matches_separate_runs() {
    let m = sphere(3);
    let opts = SimplifyOptions::default();
    let mut s = Simplifier::new(&m, &[], &opts).unwrap();
    for target in [800, 300, 60] {
        s.run_to(target, &mut |_| true).unwrap();
        let step = s.snapshot();
        let direct = simplify(&m, &[], &opts.clone().faces(target)).unwrap();
        assert_eq!(step.mesh, direct.mesh, "target {target}");
    }
}

#[test]
fn unfreezing_releases_faces_for_coarser_levels() {
    let m = sphere(3);
    let topo = Topology::build(&m).unwrap();
    let f2 = frozen_faces(&topo, &[], &[0, 100], 3).unwrap();
    let f1 = frozen_faces(&topo, &[], &[0, 100], 1).unwrap();
    let mut s = Simplifier::new(&m, &f2, &SimplifyOptions::default()).unwrap();
    s.run_to(600, &mut |_| true).unwrap();
    let a = s.snapshot();
    check_result(&m, &f2, &a).unwrap();
    let release: Vec<u32> = (0..m.faces.len() as u32)
        .filter(|&f| f2[f as usize] && !f1[f as usize])
        .collect();
    s.unfreeze(&release).unwrap();
    s.run_to(100, &mut |_| true).unwrap();
    let b = s.snapshot();
    check_result(&m, &f1, &b).unwrap();
    assert!(b.target_reached, "{:?}", b.reason);
    assert!(b.faces_out <= 100 && b.faces_out >= 98);
}

#[test]
fn cancel_and_bad_input_give_errors() {
    let m = sphere(5);
    let r = densify::simplify::simplify_with_progress(
        &m,
        &[],
        &SimplifyOptions::default().faces(100),
        &mut |_| false,
    );
    assert!(matches!(r, Err(Error::Cancelled)));
    let mut bad = grid(2, |_, _| 0.0);
    bad.positions[0][0] = f32::NAN;
    let e = simplify(&bad, &[], &SimplifyOptions::default()).unwrap_err();
    assert!(e.to_string().contains("NaN"), "{e}");
    let e = simplify(&grid(2, |_, _| 0.0), &[true], &SimplifyOptions::default()).unwrap_err();
    assert!(e.to_string().contains("frozen"), "{e}");
}

#[test]
fn degenerate_and_non_manifold_faces_do_not_break_it() {
    let mut m = grid(6, |x, y| 0.1 * x * y);
    // A fin: a third face on an interior edge, and a face repeating a vertex.
    let n = m.positions.len() as u32;
    m.positions.push([0.5, 0.5, 1.0]);
    let e = m.faces[20];
    m.faces.push([e[0], e[1], n]);
    m.faces.push([e[0], e[0], e[2]]);
    let out = simplify(&m, &[], &SimplifyOptions::default().faces(10)).unwrap();
    check_result(&m, &[], &out).unwrap();
    let last = out
        .face_origin
        .iter()
        .position(|&f| f as usize == m.faces.len() - 1);
    assert!(last.is_some(), "the degenerate face is kept as it is");
}

#[test]
fn coordinates_near_the_f32_limit_stay_finite() {
    // A sphere of radius 3e38 (f32::MAX is 3.4e38): collapsed to a tetrahedron, the
    // optimal points of the last collapses lie past the f32 range, so the placement
    // falls back to the edge and every output coordinate stays finite.
    let m = densify::mesh::shapes::icosphere(3, 3e38);
    for target in [4, 8, 100] {
        let out = simplify(&m, &[], &SimplifyOptions::default().faces(target)).unwrap();
        assert!(out.target_reached, "{target}: {:?}", out.reason);
        // The checker refuses non-finite coordinates.
        check_result(&m, &[], &out).unwrap();
    }
}

#[test]
fn uv_seam_stays_intact() {
    // 8×8 bumpy grid; the column x = ½ is a UV seam: faces left of it use the file
    // vertices, faces right of it use appended copies; the right half has u shifted by 1.
    let n = 8;
    let mut m = grid(n, |x, y| 0.15 * (5.0 * x).sin() * (4.0 * y).cos());
    let nv = m.positions.len();
    let uvs: Vec<[f32; 2]> = m.positions.iter().map(|p| [p[0], p[1]]).collect();
    let copy = cut_uv_seam(&mut m, n, uvs);
    let right =
        |m: &Mesh, f: &[u32; 3]| f.iter().map(|&v| m.positions[v as usize][0]).sum::<f32>() > 1.5;
    // Interpolated attributes (weights 0) keep the seam's u exactly; attribute
    // quadrics fit each copy's u to its side's planar UV fields, which on this bumpy
    // surface are off by (distance to a face plane) × (its slope), here up to 0.6 %.
    for (w, tol) in [(0.0, 1e-3), (0.1, 1e-2)] {
        let opts = SimplifyOptions::default().faces(30).attribute_weights(w, w);
        let out = simplify(&m, &[], &opts).unwrap();
        check_result(&m, &[], &out).unwrap();
        assert!(out.faces_out <= 30);
        let o = &out.mesh;
        let uv = o.uvs.as_ref().unwrap();
        let mut seam_vertices = 0;
        for f in &o.faces {
            let is_right = right(o, f);
            for &v in f {
                let origin = out.vertex_origin[v as usize] as usize;
                let is_copy = origin >= nv;
                let on_seam = is_copy || copy[origin] != u32::MAX;
                let (p, t) = (o.positions[v as usize], uv[v as usize]);
                if on_seam {
                    // A seam vertex stays on the seam line, faces keep their side's copy,
                    // and each side keeps its own u.
                    assert!((p[0] - 0.5).abs() < 1e-3);
                    assert_eq!(is_copy, is_right, "a face uses the other side's copy");
                    let u = if is_copy { 1.5 } else { 0.5 };
                    assert!((t[0] - u).abs() < tol, "weight {w}: seam uv {t:?}");
                } else {
                    // UVs were (x, y) (u + 1 on the right): still close.
                    let shift = if m.positions[origin][0] > 0.5 {
                        1.0
                    } else {
                        0.0
                    };
                    assert!(
                        (t[0] - shift - p[0]).abs() < 0.1 && (t[1] - p[1]).abs() < 0.1,
                        "{t:?} at {p:?}"
                    );
                }
                seam_vertices += on_seam as usize;
            }
        }
        assert!(seam_vertices > 0);
        // The output's weld ids join the two copies of each surviving seam vertex.
        let topo = Topology::build(o).unwrap();
        assert_eq!(
            topo.boundary_loops.len(),
            1,
            "the seam must not open into a hole"
        );
    }
}

/// Topology and simplification results do not depend on the thread count (the
/// per-vertex passes and the initial plans run in parallel, collected in order).
#[test]
fn same_result_on_one_and_two_threads() {
    let mut m = sphere(5);
    let mut rng = Rng(7);
    for p in &mut m.positions {
        let s = 1.0 + 0.05 * (rng.unit() as f32 - 0.5);
        *p = p.map(|c| c * s);
    }
    assert!(m.positions.len() > 10_000, "needs several parallel chunks");
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let t = Topology::build(&m).unwrap();
                let s = simplify(&m, &[], &SimplifyOptions::default().faces(900)).unwrap();
                (
                    t.edges.len(),
                    t.boundary_edges.clone(),
                    s.mesh.positions,
                    s.mesh.faces,
                )
            })
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one.0, 30_720);
    assert!(one.1.is_empty());
    assert_eq!(one, two);
}

/// A caller's topology gives the same simplification; one of another mesh is refused.
#[test]
fn simplifier_with_a_given_topology() {
    let m = torus(24, 12, 0.3);
    let topo = Topology::build(&m).unwrap();
    let opts = SimplifyOptions::default().faces(100);
    let mut a = Simplifier::new(&m, &[], &opts).unwrap();
    let mut b = Simplifier::with_topology(&m, &topo, &[], &opts).unwrap();
    a.run_to(100, &mut |_| true).unwrap();
    b.run_to(100, &mut |_| true).unwrap();
    let (a, b) = (a.snapshot(), b.snapshot());
    assert_eq!(a.mesh.positions, b.mesh.positions);
    assert_eq!(a.mesh.faces, b.mesh.faces);
    let other = Topology::build(&sphere(2)).unwrap();
    let err = Simplifier::with_topology(&m, &other, &[], &opts)
        .err()
        .expect("refused");
    assert!(err.to_string().contains("topology of a mesh with"), "{err}");
}
