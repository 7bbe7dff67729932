//! Metro throughput: `cargo bench --bench metro -- [A B] [--samples K] [--reps N]`.
//!
//! Without files, compares a subdivided icosahedron (327,680 faces) with a coarser one
//! (20,480 faces). Prints samples per second of `Reference::new` + `compare` (both
//! directions, BVH builds included) as the median of the repetitions.

use densify::metro::{MetroOptions, Reference};
use densify::Mesh;
use std::time::Instant;

fn icosphere(level: u32) -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<[f64; 3]> = vec![
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    let mut f: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..level {
        let mut mid = std::collections::HashMap::new();
        let mut nf = Vec::with_capacity(f.len() * 4);
        for tri in &f {
            let mut m = [0u32; 3];
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                m[k] = *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                    let (p, q) = (v[a as usize], v[b as usize]);
                    v.push([
                        (p[0] + q[0]) / 2.0,
                        (p[1] + q[1]) / 2.0,
                        (p[2] + q[2]) / 2.0,
                    ]);
                    (v.len() - 1) as u32
                });
            }
            nf.extend([
                [tri[0], m[0], m[2]],
                [tri[1], m[1], m[0]],
                [tri[2], m[2], m[1]],
                m,
            ]);
        }
        f = nf;
    }
    let pos = v
        .iter()
        .map(|p| {
            let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
            [(p[0] / l) as f32, (p[1] / l) as f32, (p[2] / l) as f32]
        })
        .collect();
    Mesh::from_triangles(pos, f)
}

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
        [] => (icosphere(7), icosphere(5)),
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
