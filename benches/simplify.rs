//! Simplification benchmark against meshoptimizer, same meshes, targets and run.
//!
//! `cargo bench --bench simplify -- [--reps N] [--meshes a,b,...] [--frozen]
//! [--share S] [--scaling [--threads 1,2] [--steps 0,1,2] [--keep 0.1,0.01]]`
//!
//! For each mesh of /work/shared/meshes (skipped when absent) and each target (10 %,
//! 1 % and 1500 faces) it runs, interleaved and repeated (median time):
//! - `densify`: [`densify::simplify::simplify`] (validation and topology included);
//! - `mo`: meshopt `simplify` (vertices stay at input positions);
//! - `mo_upd`: meshopt `simplify_with_update` (optimal placement);
//! - `densify_1p`: densify in one piece ([`Partition::OFF`]: no parallel blocks).
//!
//! Quality = forward Metro mean error (original → simplified, relative to the
//! original's bounding-box diagonal) with `densify::metro`, plus the forward max.
//! With `--frozen` the n-ring faces (ring 2) of deterministic seed vertices are frozen,
//! about 20 % of the target budget; meshopt gets their vertices locked. With
//! `--scaling`, the bunny and the kitten subdivided 1-to-4 twice with the new midpoints
//! lifted off their faces ([`densify::mesh::shapes::subdivide_lifted`], seeded), to
//! 10 % and 1 %: densify on 1 and 2 threads (and `--threads a,b,..`), in one piece,
//! and `simplify_with_update`, with the forward Metro mean error of each
//! (`--meshes bunny` and `--steps 2` pick the rows, `--keep 0.5` other targets, as
//! fractions of the faces); its ratios are medians of the ratios per repetition (each
//! densify run against the meshopt run next to it). `--share S` sets densify's
//! `Partition::share` (how far the blocks go, in multiples of the budget).

use densify::mesh::{frozen_faces, io, Topology};
use densify::metro::{MetroOptions, Reference};
use densify::simplify::{simplify, Partition, SimplifyOptions};
use densify::Mesh;
use meshopt::{SimplifyOptions as MoOpts, SimplifyVertex, VertexDataAdapter};
use std::path::Path;
use std::time::Instant;

const MESHES: &[&str] = &[
    "stanford-bunny.obj",
    "armadillo.obj",
    "horse.ply",
    "ogre.obj",
    "fertility.off",
    "kitten.obj",
];

/// Positions and welded faces only: the same input for every peer.
fn position_mesh(m: &Mesh) -> Mesh {
    let faces = m.welded_faces();
    let mut used = vec![u32::MAX; m.positions.len()];
    let mut pos = Vec::new();
    let faces = faces
        .iter()
        .map(|f| {
            f.map(|v| {
                if used[v as usize] == u32::MAX {
                    used[v as usize] = pos.len() as u32;
                    pos.push(m.positions[v as usize]);
                }
                used[v as usize]
            })
        })
        .collect();
    Mesh::from_triangles(pos, faces)
}

fn indices(m: &Mesh) -> Vec<u32> {
    m.faces.iter().flatten().copied().collect()
}

fn from_indices(pos: Vec<[f32; 3]>, idx: &[u32]) -> Mesh {
    Mesh::from_triangles(pos, idx.chunks(3).map(|c| [c[0], c[1], c[2]]).collect())
}

fn mo_simplify(m: &Mesh, target: usize, lock: Option<&[bool]>) -> Mesh {
    let idx = indices(m);
    let bytes = meshopt::typed_to_bytes(&m.positions);
    let adapter = VertexDataAdapter::new(bytes, 12, 0).unwrap();
    let out = match lock {
        None => meshopt::simplify(&idx, &adapter, target * 3, 1.0, MoOpts::empty(), None),
        Some(l) => {
            meshopt::simplify_with_locks(&idx, &adapter, l, target * 3, 1.0, MoOpts::empty(), None)
        }
    };
    from_indices(m.positions.clone(), &out)
}

fn mo_update(m: &Mesh, target: usize, lock: Option<&[SimplifyVertex]>) -> Mesh {
    let mut idx = indices(m);
    let mut pos = m.positions.clone();
    let mut attrs = vec![0f32; pos.len()];
    let n = meshopt::simplify_with_update(
        &mut idx,
        &mut pos,
        &mut attrs,
        &[],
        4,
        lock,
        target * 3,
        1.0,
        MoOpts::empty(),
        None,
    );
    from_indices(pos, &idx[..n])
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Frozen flags: ring-2 faces around seeds drawn until they cover ~20 % of `target`.
fn frozen_for(m: &Mesh, target: usize) -> Vec<bool> {
    let topo = Topology::build(m).unwrap();
    let mut seeds = Vec::new();
    let mut state = 0x5eed_u64;
    let want = target / 5;
    loop {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        seeds.push(((state >> 33) % m.positions.len() as u64) as u32);
        let f = frozen_faces(&topo, &[], &seeds, 2).unwrap();
        if f.iter().filter(|&&x| x).count() >= want {
            return f;
        }
    }
}

fn frozen_kept(orig: &Mesh, frozen: &[bool], out: &Mesh) -> bool {
    // Every frozen face must appear with bit-identical positions.
    let key = |m: &Mesh, f: &[u32; 3]| {
        let mut k: Vec<[u32; 3]> = f
            .iter()
            .map(|&v| m.positions[v as usize].map(f32::to_bits))
            .collect();
        let r = (0..3).min_by_key(|&i| k[i]).unwrap();
        k.rotate_left(r);
        k
    };
    let have: std::collections::BTreeSet<Vec<[u32; 3]>> =
        out.faces.iter().map(|f| key(out, f)).collect();
    orig.faces
        .iter()
        .zip(frozen)
        .filter(|(_, &z)| z)
        .all(|(f, _)| have.contains(&key(orig, f)))
}

struct Row {
    name: String,
    peer: &'static str,
    faces: usize,
    ms: f64,
    mean: f64,
    max: f64,
    frozen_ok: Option<bool>,
}

/// The value after `flag`, if it parses.
fn value_arg<T: std::str::FromStr>(args: &[String], flag: &str) -> Option<T> {
    let i = args.iter().position(|a| a == flag)?;
    args.get(i + 1)?.parse().ok()
}

/// densify's options for `target` faces, with `--share` when given.
fn densify_options(target: usize, share: Option<f64>) -> SimplifyOptions {
    let mut opts = SimplifyOptions::default().faces(target);
    if let Some(x) = share {
        opts.partition.share = x;
    }
    opts
}

/// The comma-separated list after `flag` (items that do not parse are skipped).
fn list_arg<T: std::str::FromStr>(args: &[String], flag: &str) -> Option<Vec<T>> {
    let i = args.iter().position(|a| a == flag)?;
    let list = args.get(i + 1)?;
    Some(list.split(',').filter_map(|x| x.parse().ok()).collect())
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let reps: usize = value_arg(&args, "--reps").unwrap_or(3);
    let only: Option<Vec<String>> = list_arg(&args, "--meshes");
    let frozen_mode = args.iter().any(|a| a == "--frozen");
    let share: Option<f64> = value_arg(&args, "--share");
    if args.iter().any(|a| a == "--scaling") {
        let threads: Vec<usize> = list_arg(&args, "--threads").unwrap_or_else(|| vec![1, 2]);
        let steps: Vec<usize> = list_arg(&args, "--steps").unwrap_or_else(|| vec![0, 1, 2]);
        let keep: Vec<f64> = list_arg(&args, "--keep").unwrap_or_else(|| vec![0.1, 0.01]);
        scaling(reps, &threads, &steps, &keep, only.as_deref(), share);
        return;
    }
    let dir = Path::new("/work/shared/meshes");
    let metro_opts = MetroOptions {
        samples: Some(300_000),
        ..MetroOptions::default()
    };
    println!("| mesh | target | peer | faces | ms (median of {reps}) | fwd mean (% diag) | fwd max (% diag) | frozen kept |");
    println!("|---|---|---|---|---|---|---|---|");
    for file in MESHES {
        if only
            .as_ref()
            .is_some_and(|o| !o.iter().any(|x| file.starts_with(x.as_str())))
        {
            continue;
        }
        let path = dir.join(file);
        let Ok(raw) = io::read(&path) else {
            eprintln!("skip {file}: not readable");
            continue;
        };
        let m = position_mesh(&raw);
        let reference = Reference::new(&m).unwrap();
        let nf = m.faces.len();
        for (label, target) in [("10%", nf / 10), ("1%", nf / 100), ("1500", 1500usize)] {
            let frozen = if frozen_mode {
                frozen_for(&m, target)
            } else {
                Vec::new()
            };
            let mut lock_b = vec![false; m.positions.len()];
            for (f, &z) in m.faces.iter().zip(&frozen) {
                if z {
                    for &v in f {
                        lock_b[v as usize] = true;
                    }
                }
            }
            let lock_v: Vec<SimplifyVertex> = lock_b
                .iter()
                .map(|&l| {
                    if l {
                        SimplifyVertex::Lock
                    } else {
                        SimplifyVertex::None
                    }
                })
                .collect();
            let opts = densify_options(target, share);
            let one_piece = SimplifyOptions {
                partition: Partition::OFF,
                ..opts.clone()
            };
            let mut times = [Vec::new(), Vec::new(), Vec::new(), Vec::new()];
            let mut outs: [Option<Mesh>; 4] = [None, None, None, None];
            for _ in 0..reps {
                let t = Instant::now();
                let o = simplify(&m, &frozen, &opts).unwrap();
                times[0].push(t.elapsed().as_secs_f64() * 1e3);
                outs[0] = Some(o.mesh);
                let t = Instant::now();
                let o = mo_simplify(&m, target, frozen_mode.then_some(&lock_b[..]));
                times[1].push(t.elapsed().as_secs_f64() * 1e3);
                outs[1] = Some(o);
                let t = Instant::now();
                let o = mo_update(&m, target, frozen_mode.then_some(&lock_v[..]));
                times[2].push(t.elapsed().as_secs_f64() * 1e3);
                outs[2] = Some(o);
                let t = Instant::now();
                let o = simplify(&m, &frozen, &one_piece).unwrap();
                times[3].push(t.elapsed().as_secs_f64() * 1e3);
                outs[3] = Some(o.mesh);
            }
            let mut rows = Vec::new();
            let peers = ["densify", "mo", "mo_upd", "densify_1p"];
            for (k, peer) in peers.into_iter().enumerate() {
                let out = outs[k].take().unwrap();
                let r = reference.compare(&out, &metro_opts).unwrap();
                rows.push(Row {
                    name: file.to_string(),
                    peer,
                    faces: out.faces.len(),
                    ms: median(&mut times[k]),
                    mean: r.relative.forward.mean * 100.0,
                    max: r.relative.forward.max * 100.0,
                    frozen_ok: frozen_mode.then(|| frozen_kept(&m, &frozen, &out)),
                });
            }
            for r in rows {
                println!(
                    "| {} | {label} ({target}) | {} | {} | {:.1} | {:.4} | {:.3} | {} |",
                    r.name,
                    r.peer,
                    r.faces,
                    r.ms,
                    r.mean,
                    r.max,
                    r.frozen_ok.map_or("-".to_string(), |b| b.to_string())
                );
            }
        }
    }
}

/// The thread-scaling table: `steps` are the subdivision levels (0: the mesh as it
/// is, 1: ×4, 2: ×16), `keep` the targets as fractions of the faces, `only` the mesh
/// names to run (all when `None`).
fn scaling(
    reps: usize,
    threads: &[usize],
    steps: &[usize],
    keep: &[f64],
    only: Option<&[String]>,
    share: Option<f64>,
) {
    let metro_opts = MetroOptions {
        samples: Some(300_000),
        ..MetroOptions::default()
    };
    println!(
        "| mesh | faces in | target | threads | densify ms | densify 1-piece ms | mo_upd ms | ratio | \
         1-piece ratio | densify ms / (F log2 F) ×1e6 | mean (densify / 1-piece / mo_upd, % diag) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for (name, file) in [("bunny", "stanford-bunny.obj"), ("kitten", "kitten.obj")] {
        if only.is_some_and(|o| !o.iter().any(|x| x == name)) {
            continue;
        }
        let path = Path::new("/work/shared/meshes").join(file);
        let Ok(raw) = io::read(&path) else {
            eprintln!("skip {file}: not readable");
            continue;
        };
        let mut m = position_mesh(&raw);
        for step in 0..=steps.iter().copied().max().unwrap_or(0) {
            if step > 0 {
                m = densify::mesh::shapes::subdivide_lifted(&m, 0.02, 17 + step as u64);
            }
            if !steps.contains(&step) {
                continue;
            }
            let nf = m.faces.len();
            let reference = Reference::new(&m).unwrap();
            for target in keep.iter().map(|&k| (k * nf as f64) as usize) {
                let mut one = Vec::new();
                let mut mo = Vec::new();
                let mut by_threads: Vec<Vec<f64>> = vec![Vec::new(); threads.len()];
                let opts = densify_options(target, share);
                let one_piece = SimplifyOptions {
                    partition: Partition::OFF,
                    ..opts.clone()
                };
                let (mut out_d, mut out_1, mut out_mo) = (None, None, None);
                for _ in 0..reps {
                    for (k, &t) in threads.iter().enumerate() {
                        let pool = rayon::ThreadPoolBuilder::new()
                            .num_threads(t)
                            .build()
                            .unwrap();
                        let start = Instant::now();
                        let o = pool.install(|| simplify(&m, &[], &opts).unwrap());
                        by_threads[k].push(start.elapsed().as_secs_f64() * 1e3);
                        out_d = Some(o.mesh);
                    }
                    let start = Instant::now();
                    let o = simplify(&m, &[], &one_piece).unwrap();
                    one.push(start.elapsed().as_secs_f64() * 1e3);
                    out_1 = Some(o.mesh);
                    let start = Instant::now();
                    let o = mo_update(&m, target, None);
                    mo.push(start.elapsed().as_secs_f64() * 1e3);
                    out_mo = Some(o);
                }
                let err = |o: Option<Mesh>| {
                    reference
                        .compare(&o.unwrap(), &metro_opts)
                        .unwrap()
                        .relative
                        .forward
                        .mean
                        * 100.0
                };
                let (e_d, e_1, e_mo) = (err(out_d), err(out_1), err(out_mo));
                // Ratios per repetition (runs next to each other in time), then their
                // median: steadier on a shared machine than a ratio of medians.
                let paired = |t: &[f64]| {
                    let mut r: Vec<f64> = t.iter().zip(&mo).map(|(a, b)| a / b).collect();
                    median(&mut r)
                };
                let ratios: Vec<f64> = by_threads.iter().map(|t| paired(t)).collect();
                let r1 = paired(&one);
                let (t1, tmo) = (median(&mut one), median(&mut mo));
                let fl = nf as f64 * (nf as f64).log2();
                for (k, &t) in threads.iter().enumerate() {
                    let td = median(&mut by_threads[k]);
                    println!(
                        "| {name} | {nf} | {target} | {t} | {td:.0} | {t1:.0} | {tmo:.0} | {:.2} | \
                         {:.2} | {:.1} | {e_d:.5} / {e_1:.5} / {e_mo:.5} |",
                        ratios[k],
                        r1,
                        td / fl * 1e6
                    );
                }
            }
        }
    }
}
