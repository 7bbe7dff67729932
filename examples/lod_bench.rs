//! Times `densify lod` against one plain simplification of the same mesh to 1500
//! faces, interleaved in one process, and prints the median ratio.
//!
//!     cargo run --release --example lod_bench -- MESH [REPEATS] [METRO_SAMPLES]
//!
//! METRO_SAMPLES 0 means Metro's own default (10 × the larger face count).

use densify::lod::builder::{build, LodOptions};
use densify::lod::predictor::Predictor;
use densify::simplify::{simplify, SimplifyOptions};
use std::time::Instant;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> densify::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).expect("usage: lod_bench MESH [REPEATS]");
    let reps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(3);
    let mut opts = LodOptions::default();
    if let Some(n) = args.get(3).and_then(|s| s.parse::<u64>().ok()) {
        opts.metro_samples = (n > 0).then_some(n);
    }
    let mesh = densify::mesh::io::read(std::path::Path::new(path))?;
    let predictor = Predictor::embedded()?;
    println!(
        "{path}: {} faces, {reps} repeats, Metro samples {:?}",
        mesh.face_count(),
        opts.metro_samples
    );
    let (mut plain, mut lod, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
    for r in 0..reps {
        let t = Instant::now();
        let s = simplify(&mesh, &[], &SimplifyOptions::default().faces(1500))?;
        let tp = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let set = build(&mesh, &opts, &predictor, &mut |_| true)?;
        let tl = t.elapsed().as_secs_f64();
        let tm = &set.timings;
        println!(
            "run {r}: plain {tp:.2} s ({} faces) | lod {tl:.2} s = detect {:.2} + predict {:.2} + simplify {:.2} + metro {:.2} | levels {:?} | ratio {:.2}",
            s.faces_out,
            tm.detect,
            tm.predict,
            tm.simplify,
            tm.metro,
            set.levels.iter().map(|l| l.result.faces_out).collect::<Vec<_>>(),
            tl / tp
        );
        plain.push(tp);
        lod.push(tl);
        ratio.push(tl / tp);
    }
    println!(
        "median: plain {:.2} s, lod {:.2} s, ratio {:.2}",
        median(&mut plain),
        median(&mut lod),
        median(&mut ratio)
    );
    Ok(())
}
