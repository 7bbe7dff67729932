//! `densify ipbench DIR [--detector NAME[,NAME...]] [--dataset A|B] [--sigma-index I]
//! [--min-subjects N] [--json]`.

use crate::detect::DetectorArgs;
use densify::ipbench::{self, BenchOptions, Dataset};
use densify::Result;
use std::path::PathBuf;

/// Which ground truth of the benchmark to use (shared by `ipbench`, `roi` and `study`).
#[derive(clap::Args, Clone)]
pub struct GroundTruthArgs {
    /// Ground-truth set.
    #[arg(long, default_value = "B", value_parser = ["A", "B"])]
    pub dataset: String,
    /// σ level 0..=9 (σ = 0.01·(index + 1) of the diameter).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(0..=9))]
    pub sigma_index: u32,
    /// Least number of subjects n whose marks make a ground-truth point.
    #[arg(long, default_value_t = 8)]
    pub min_subjects: u32,
}

impl GroundTruthArgs {
    /// The ground-truth set.
    pub fn dataset(&self) -> Dataset {
        if self.dataset == "A" {
            Dataset::A
        } else {
            Dataset::B
        }
    }
}

#[derive(clap::Args)]
pub struct Args {
    /// Benchmark folder with models/*.off and ground_truth/{A,B}/*.txt.
    dir: PathBuf,
    /// Detectors, comma-separated (ng, random, ms, sp, 3dh, 3ds, sdc, hks); all run on
    /// each model in turn.
    #[arg(long, default_value = "ng", value_delimiter = ',')]
    detector: Vec<String>,
    #[command(flatten)]
    ground_truth: GroundTruthArgs,
    #[command(flatten)]
    opts: DetectorArgs,
    /// Print the full report as JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> Result<()> {
    let gt = &args.ground_truth;
    let options = BenchOptions {
        dataset: gt.dataset(),
        sigma_index: gt.sigma_index,
        min_subjects: gt.min_subjects,
        radii: ipbench::default_radii(),
    };
    let opts = args.opts.clone();
    let report = ipbench::run(
        &args.dir,
        &options,
        &args.detector,
        &crate::read_mesh,
        &|name, prev| opts.build(name, prev, None),
    )?;
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).expect("JSON of plain values")
        );
        return Ok(());
    }
    let pick = [6usize, 10, 16]; // r = 0.03, 0.05, 0.08
    println!(
        "dataset {} sigma_index {} n >= {}: {} models ({} skipped: empty ground truth)",
        gt.dataset,
        gt.sigma_index,
        gt.min_subjects,
        report.summaries.first().map(|s| s.models).unwrap_or(0),
        report.skipped.len()
    );
    println!(
        "{:<10} {:>8} {:>6} {:>8} | FNE@.03 .05 .08 | FPE@.03 .05 .08 | WME@.03 .05 .08",
        "detector", "points", "GT", "seconds"
    );
    for s in &report.summaries {
        let f = |v: &Vec<f64>| {
            pick.iter()
                .map(|&i| format!("{:.3}", v[i]))
                .collect::<Vec<_>>()
                .join(" ")
        };
        println!(
            "{:<10} {:>8.1} {:>6.1} {:>8.2} | {} | {} | {}",
            s.detector,
            s.mean_detected,
            s.mean_ground_truth,
            s.seconds,
            f(&s.fne),
            f(&s.fpe),
            f(&s.wme)
        );
    }
    Ok(())
}
