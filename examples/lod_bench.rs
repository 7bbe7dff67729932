//! Times `densify lod` against one plain simplification of the same mesh to 1500
//! faces, interleaved in one process, and prints the median ratio.
//!
//!     cargo run --release --example lod_bench -- MESH [REPEATS] [METRO_SAMPLES] [uniform|metro]
//!
//! METRO_SAMPLES 0 means Metro's own density (10 × the larger face count); the last
//! argument picks the Metro sampling (default: `lod`'s default, uniform). Only
//! `build` is timed (no file is written). Metro runs in the background while the
//! chain is simplified, so the stages overlap; "metro wait" is the part of Metro
//! left after the last level was simplified, and "other" the rest of the total
//! (topology, Simplifier set-up, snapshots).

use densify::lod::builder::{build, LodOptions, MetroSampling};
use densify::lod::predictor::Predictor;
use densify::simplify::{simplify, SimplifyOptions};
use std::time::Instant;

/// User + system CPU seconds of this process so far (Linux `/proc/self/stat`; 0 when
/// unavailable). On a loaded machine this is steadier than wall time.
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // Fields after the parenthesised command name; utime and stime are the 12th and
    // 13th of those, in clock ticks (100 per second on Linux).
    let rest = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|s| s.parse::<f64>().ok()).unwrap_or(0.0);
    (ticks(11) + ticks(12)) / 100.0
}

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
    if let Some(m) = args.get(4) {
        opts.metro_sampling = MetroSampling::parse(m)?;
    }
    let mesh = densify::mesh::io::read(std::path::Path::new(path))?;
    let predictor = Predictor::embedded()?;
    println!(
        "{path}: {} faces, {reps} repeats, Metro samples {:?} ({:?})",
        mesh.face_count(),
        opts.metro_samples,
        opts.metro_sampling
    );
    let (mut plain, mut lod, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
    let mut cpu_ratio = Vec::new();
    for r in 0..reps {
        let (t, c) = (Instant::now(), cpu_seconds());
        let s = simplify(&mesh, &[], &SimplifyOptions::default().faces(1500))?;
        let (tp, cp) = (t.elapsed().as_secs_f64(), cpu_seconds() - c);
        let (t, c) = (Instant::now(), cpu_seconds());
        let set = build(&mesh, &opts, &predictor, &mut |_| true)?;
        let (tl, cl) = (t.elapsed().as_secs_f64(), cpu_seconds() - c);
        println!(
            "run {r}: CPU plain {cp:.2} s, lod {cl:.2} s, ratio {:.2}",
            cl / cp
        );
        cpu_ratio.push(cl / cp);
        let tm = &set.timings;
        println!(
            "run {r}: plain {tp:.2} s ({} faces) | lod {tl:.2} s = detect {:.2} + predict {:.2} + simplify {:.2} + metro wait {:.2} + other {:.2} (metro {:.2} overlapped) | levels {:?} | ratio {:.2}",
            s.faces_out,
            tm.detect,
            tm.predict,
            tm.simplify,
            tm.metro_wait,
            tm.total - tm.detect - tm.predict - tm.simplify - tm.metro_wait,
            tm.metro,
            set.levels.iter().map(|l| l.result.faces_out).collect::<Vec<_>>(),
            tl / tp
        );
        plain.push(tp);
        lod.push(tl);
        ratio.push(tl / tp);
    }
    println!(
        "median: plain {:.2} s, lod {:.2} s, ratio {:.2}; CPU-time ratio {:.2}",
        median(&mut plain),
        median(&mut lod),
        median(&mut ratio),
        median(&mut cpu_ratio)
    );
    Ok(())
}
