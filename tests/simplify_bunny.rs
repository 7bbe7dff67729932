//! Simplification of the embedded Stanford Bunny (open, with holes): invariants with a
//! frozen region, and a quality cross-check against meshoptimizer's
//! `simplify_with_update` (optimal placement) with the Metro forward mean error.

use densify::mesh::{frozen_faces, Topology};
use densify::metro::{MetroOptions, Reference};
use densify::simplify::{check::check_result, simplify, SimplifyOptions};
use densify::Mesh;

fn meshopt_update(m: &Mesh, target: usize) -> Mesh {
    let mut idx: Vec<u32> = m.faces.iter().flatten().copied().collect();
    let mut pos = m.positions.clone();
    let mut attrs = vec![0f32; pos.len()];
    let n = meshopt::simplify_with_update(
        &mut idx,
        &mut pos,
        &mut attrs,
        &[],
        4,
        None,
        target * 3,
        1.0,
        meshopt::SimplifyOptions::empty(),
        None,
    );
    Mesh::from_triangles(
        pos,
        idx[..n].chunks(3).map(|c| [c[0], c[1], c[2]]).collect(),
    )
}

#[test]
fn bunny_with_a_frozen_region_keeps_every_invariant() {
    let m = densify::sample::bunny();
    let topo = Topology::build(&m).unwrap();
    let seeds: Vec<u32> = (0..12).map(|i| 1000 + i * 2900).collect();
    let frozen = frozen_faces(&topo, &m.weld, &seeds, 2).unwrap();
    let nfrozen = frozen.iter().filter(|&&x| x).count();
    assert!(nfrozen > 100);
    for target in [6945, 1500] {
        let out = simplify(&m, &frozen, &SimplifyOptions::default().faces(target)).unwrap();
        check_result(&m, &frozen, &out).unwrap();
        assert!(out.target_reached, "{:?}", out.reason);
        assert!(out.faces_out <= target && out.faces_out + 2 >= target);
        assert_eq!(out.frozen_faces, nfrozen);
    }
}

#[test]
fn bunny_error_is_no_higher_than_meshopt_with_update() {
    let m = densify::sample::bunny();
    let reference = Reference::new(&m).unwrap();
    let opts = MetroOptions {
        samples: Some(100_000),
        ..MetroOptions::default()
    };
    for target in [6945, 694, 1500] {
        let ours = simplify(&m, &[], &SimplifyOptions::default().faces(target)).unwrap();
        let peer = meshopt_update(&m, target);
        assert!(peer.faces.len() <= target + 2);
        let e_ours = reference
            .compare(&ours.mesh, &opts)
            .unwrap()
            .relative
            .forward
            .mean;
        let e_peer = reference
            .compare(&peer, &opts)
            .unwrap()
            .relative
            .forward
            .mean;
        assert!(
            e_ours <= e_peer * 1.02,
            "target {target}: {e_ours} vs meshopt {e_peer}"
        );
    }
}
