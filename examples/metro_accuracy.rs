//! How far the Metro numbers of an LOD set's levels are from a dense reference run,
//! per sampling scheme and sample count (the table behind `lod`'s Metro default).
//!
//!     cargo run --release --example metro_accuracy -- MESH TARGETS [TRUTH] [metro-dense]
//!
//! Builds the LOD set of MESH with `lod`'s defaults, then measures every level again:
//! the reference ("truth") with TRUTH (default 3 000 000) stratified face samples
//! (seed 99), and for each sample target in the comma-separated TARGETS Metro's own
//! mix and stratified face samples with seeds 1 and 2 (optionally also Metro's own
//! dense default, 10 × the face count). Prints the signed deviation of mean, RMS and
//! max per direction in percent of the reference, and the seconds per comparison.

use densify::lod::builder::{build, LodOptions, MetroSampling};
use densify::lod::predictor::Predictor;
use densify::metro::{FaceSampling, MetroOptions, MetroReport, Reference, Sampling};
use std::time::Instant;

fn main() -> densify::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: metro_accuracy MESH TARGETS [TRUTH] [metro-dense]";
    let mesh = densify::mesh::io::read(std::path::Path::new(args.get(1).expect(usage)))?;
    let targets: Vec<u64> = args
        .get(2)
        .expect(usage)
        .split(',')
        .map(|s| s.parse().expect("TARGETS: comma-separated integers"))
        .collect();
    let truth: u64 = args
        .get(3)
        .and_then(|s| s.parse().ok())
        .unwrap_or(3_000_000);
    let with_dense = args.iter().any(|a| a == "metro-dense");
    let set = build(
        &mesh,
        &LodOptions::default(),
        &Predictor::embedded()?,
        &mut |_| true,
    )?;
    let reference = Reference::new(&mesh)?;
    let (uniform, _) = MetroSampling::Uniform.options();
    let stratified = |samples, seed| MetroOptions {
        samples: Some(samples),
        sampling: uniform,
        face_sampling: FaceSampling::Stratified { seed },
        ..MetroOptions::default()
    };
    for l in &set.levels {
        let m = &l.result.mesh;
        let t = reference.compare(m, &stratified(truth, 99))?;
        println!(
            "level {} faces: reference ({truth} stratified) forward mean {:.4e} rms {:.4e} max {:.4e}, backward mean {:.4e} rms {:.4e} max {:.4e}",
            m.face_count(), t.forward.mean, t.forward.rms, t.forward.max,
            t.backward.mean, t.backward.rms, t.backward.max
        );
        let mut runs: Vec<(String, MetroOptions)> = Vec::new();
        if with_dense {
            runs.push(("metro mix, 10 x faces".into(), MetroOptions::default()));
        }
        for &n in &targets {
            runs.push((
                format!("metro mix, {n}"),
                MetroOptions {
                    samples: Some(n),
                    sampling: Sampling::default(),
                    ..MetroOptions::default()
                },
            ));
            for seed in [1, 2] {
                runs.push((format!("stratified {n} seed {seed}"), stratified(n, seed)));
            }
        }
        for (name, o) in runs {
            let tm = Instant::now();
            let r = reference.compare(m, &o)?;
            print_row(&name, &r, &t, tm.elapsed().as_secs_f64());
        }
    }
    Ok(())
}

fn print_row(name: &str, r: &MetroReport, t: &MetroReport, seconds: f64) {
    let d = |a: f64, b: f64| 100.0 * (a - b) / b;
    println!(
        "  {name:<28} fwd n {:>8}: mean {:+6.2} % rms {:+6.2} % max {:+6.2} % | bwd n {:>8}: mean {:+6.2} % rms {:+6.2} % max {:+6.2} % | {seconds:.3} s",
        r.samples.forward,
        d(r.forward.mean, t.forward.mean),
        d(r.forward.rms, t.forward.rms),
        d(r.forward.max, t.forward.max),
        r.samples.backward,
        d(r.backward.mean, t.backward.mean),
        d(r.backward.rms, t.backward.rms),
        d(r.backward.max, t.backward.max),
    );
}
