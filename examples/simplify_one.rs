//! Simplifies one mesh (position-only, welded) to a target, prints the time and an
//! FNV-1a hash of the output, so optimisations can be checked for identical results
//! and profiled: `cargo run --release --example simplify_one -- MESH FACES [REPS] [--frozen]`.
//! With `--frozen`, the ring-2 faces of every 97th vertex are frozen. With `--attrs`,
//! the mesh keeps its normals, UVs and seams as read (attribute-aware costs), and the
//! hash covers the output's normals and UVs too. With `--phases`, also prints the median
//! time of the set-up (`Simplifier::new`: validation, topology, quadrics, first plans),
//! the collapse loop and the snapshot. `--block-faces N` and `--share S` set the
//! partition ([`densify::simplify::Partition`]; `--block-faces 0` runs in one piece).

use densify::mesh::{frozen_faces, io, Topology};
use densify::simplify::{simplify, Simplifier, SimplifyOptions};
use densify::Mesh;
use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

fn fnv(h: &mut u64, x: u32) {
    for b in x.to_le_bytes() {
        *h ^= b as u64;
        *h = h.wrapping_mul(0x100_0000_01b3);
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let frozen_mode = args.iter().any(|a| a == "--frozen");
    let attrs = args.iter().any(|a| a == "--attrs");
    let phases = args.iter().any(|a| a == "--phases");
    let pos: Vec<&String> = args
        .iter()
        .enumerate()
        .filter(|&(i, a)| {
            let value = i > 0 && ["--block-faces", "--share"].contains(&args[i - 1].as_str());
            !(a.starts_with("--") || value)
        })
        .map(|(_, a)| a)
        .collect();
    let (Some(path), Some(faces)) = (pos.first(), pos.get(1).and_then(|s| s.parse().ok())) else {
        eprintln!("usage: simplify_one MESH FACES [REPS] [--frozen] [--attrs]");
        return ExitCode::from(2);
    };
    let reps: usize = pos.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let raw = match io::read(Path::new(path.as_str())) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::FAILURE;
        }
    };
    let m = if attrs {
        raw
    } else {
        Mesh::from_triangles(raw.positions.clone(), raw.welded_faces())
    };
    let frozen = if frozen_mode {
        let seeds: Vec<u32> = (0..m.positions.len() as u32).step_by(97).collect();
        let topo = Topology::build(&m).unwrap();
        frozen_faces(&topo, &m.weld_ids(), &seeds, 2).unwrap()
    } else {
        Vec::new()
    };
    let mut opts = SimplifyOptions::default().faces(faces);
    let flag = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .and_then(|s| s.parse::<f64>().ok())
    };
    if let Some(b) = flag("--block-faces") {
        opts.partition.block_faces = b as usize;
    }
    if let Some(s) = flag("--share") {
        opts.partition.share = s;
    }
    let mut times = Vec::new();
    let mut phase_ms = [Vec::new(), Vec::new(), Vec::new()];
    let mut hash = 0xcbf2_9ce4_8422_2325u64;
    for _ in 0..reps {
        let t = Instant::now();
        let out = if phases {
            let mut s = Simplifier::new(&m, &frozen, &opts).unwrap();
            let t1 = t.elapsed().as_secs_f64() * 1e3;
            s.run_to(faces, &mut |_| true).unwrap();
            let t2 = t.elapsed().as_secs_f64() * 1e3;
            let out = s.snapshot();
            let t3 = t.elapsed().as_secs_f64() * 1e3;
            phase_ms[0].push(t1);
            phase_ms[1].push(t2 - t1);
            phase_ms[2].push(t3 - t2);
            out
        } else {
            simplify(&m, &frozen, &opts).unwrap()
        };
        times.push(t.elapsed().as_secs_f64() * 1e3);
        hash = 0xcbf2_9ce4_8422_2325u64;
        for p in &out.mesh.positions {
            for c in p {
                fnv(&mut hash, c.to_bits());
            }
        }
        let m = &out.mesh;
        for c in m.normals.iter().flatten().flatten() {
            fnv(&mut hash, c.to_bits());
        }
        for c in m.uvs.iter().flatten().flatten() {
            fnv(&mut hash, c.to_bits());
        }
        for f in &m.faces {
            for &v in f {
                fnv(&mut hash, v);
            }
        }
        fnv(&mut hash, out.collapses as u32);
    }
    times.sort_by(f64::total_cmp);
    if phases {
        let med = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        println!(
            "setup_ms {:.1} loop_ms {:.1} snapshot_ms {:.1}",
            med(&mut phase_ms[0]),
            med(&mut phase_ms[1]),
            med(&mut phase_ms[2])
        );
    }
    println!(
        "faces_in {} hash {hash:016x} median_ms {:.1}",
        m.faces.len(),
        times[times.len() / 2]
    );
    ExitCode::SUCCESS
}
