//! Property test: random meshes (jittered grids, spheres and tori of random sizes),
//! random frozen sets and random targets; fixed seed, so every run tests the same
//! cases.

mod common;

use common::{grid, sphere, torus, Rng};
use densify::mesh::{frozen_faces, Topology};
use densify::simplify::{check::check_result, simplify, FreezeMode, SimplifyOptions};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

fn jitter(m: &mut densify::Mesh, seed: u64, amount: f32) {
    let mut r = Rng(seed);
    for p in &mut m.positions {
        for c in p.iter_mut() {
            *c += amount * (r.unit() as f32 - 0.5);
        }
    }
}

#[test]
fn random_meshes_and_frozen_sets_keep_the_invariants() {
    let config = Config {
        cases: 40,
        failure_persistence: None,
        ..Config::default()
    };
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[7u8; 32]);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let strategy = (
        0usize..3,     // kind
        4usize..14,    // resolution
        any::<u64>(),  // jitter and seed choice
        0usize..4,     // ring
        0usize..6,     // seeds
        0.0f64..0.8,   // target ratio
        any::<bool>(), // strict
    );
    runner
        .run(
            &strategy,
            |(kind, res, seed, ring, nseeds, ratio, strict)| {
                let mut m = match kind {
                    0 => grid(res, |x, y| 0.2 * (4.0 * x).sin() * (3.0 * y).cos()),
                    1 => sphere(res / 5 + 1),
                    _ => torus(res * 2, res, 0.3),
                };
                jitter(&mut m, seed, 0.3 / res as f32);
                let topo = Topology::build(&m).unwrap();
                let mut r = Rng(seed);
                let seeds: Vec<u32> = (0..nseeds)
                    .map(|_| (r.next() % m.positions.len() as u64) as u32)
                    .collect();
                let frozen = frozen_faces(&topo, &[], &seeds, ring).unwrap();
                let target = (ratio * m.faces.len() as f64) as usize;
                let mut opts = SimplifyOptions::default().faces(target);
                if strict {
                    opts.freeze = FreezeMode::Strict;
                }
                let out = simplify(&m, &frozen, &opts).unwrap();
                let a = check_result(&m, &frozen, &out);
                prop_assert!(a.is_ok(), "{:?}", a);
                if out.target_reached {
                    prop_assert!(out.faces_out <= target && out.faces_out + 2 >= target);
                } else {
                    prop_assert!(out.faces_out > target && out.reason.is_some());
                }
                let again = simplify(&m, &frozen, &opts).unwrap();
                prop_assert_eq!(&again.mesh, &out.mesh);
                Ok(())
            },
        )
        .unwrap();
}
