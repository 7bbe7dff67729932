//! Metro throughput: `cargo bench --bench metro -- [A B] [--samples K] [--reps N]`.
//!
//! Without files, compares a subdivided icosahedron (327,680 faces) with a coarser one
//! (20,480 faces). Prints samples per second of `Reference::new` + `compare` (both
//! directions, BVH builds included) as the median of the repetitions.

use densify::mesh::shapes::icosphere;
use densify::metro::{MetroOptions, Reference};
use densify::Mesh;
use std::time::Instant;

fn main() {
    let mut args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    let mut take = |flag: &str| -> Option<String> {
        let i = args.iter().position(|a| a == flag)?;
        args.remove(i);
        (i < args.len()).then(|| args.remove(i))
    };
    let samples: Option<u64> = take("--samples").map(|s| s.parse().expect("--samples K"));
    let reps: usize = take("--reps").map_or(5, |s| s.parse().expect("--reps N"));
    let (a, b) = match args.as_slice() {
        [] => (icosphere(7, 1.0), icosphere(5, 1.0)),
        [a, b] => (read(a), read(b)),
        _ => panic!("usage: metro [A B] [--samples K] [--reps N]"),
    };
    let opts = MetroOptions {
        samples,
        ..MetroOptions::default()
    };
    let mut times = Vec::new();
    let mut n = 0;
    for _ in 0..reps {
        let t = Instant::now();
        let r = Reference::new(&a).unwrap().compare(&b, &opts).unwrap();
        times.push(t.elapsed().as_secs_f64());
        n = r.samples.forward + r.samples.backward;
    }
    times.sort_by(f64::total_cmp);
    let med = times[times.len() / 2];
    println!(
        "A {} faces, B {} faces, {} samples (both directions), threads {}: median {:.3} s = {:.3e} samples/s",
        a.face_count(),
        b.face_count(),
        n,
        rayon::current_num_threads(),
        med,
        n as f64 / med
    );
}

fn read(path: &str) -> Mesh {
    densify::mesh::io::read(std::path::Path::new(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}
