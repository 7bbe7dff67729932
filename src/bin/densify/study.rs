//! `densify study DIR [--json] [-o REPORT_DIR]`: the detector study (the paper's
//! Fig. 7 and more) on an interest point benchmark folder.

use crate::ipbench::GroundTruthArgs;
use densify::ipbench::study::{self, report, StudyOptions, PLAIN};
use densify::Result;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Benchmark folder with models/*.off and ground_truth/{A,B}/*.txt.
    dir: PathBuf,
    #[command(flatten)]
    ground_truth: GroundTruthArgs,
    /// ROI radius around each ground-truth point, as a fraction of the diagonal.
    #[arg(long, default_value_t = 0.03)]
    radius: f64,
    /// Metro's area-uniform samples per direction and level.
    #[arg(long, default_value_t = StudyOptions::default().samples)]
    samples: u64,
    /// Only these models, comma separated.
    #[arg(long, value_delimiter = ',')]
    models: Vec<String>,
    /// Only these detectors, comma separated (default: all).
    #[arg(long, value_delimiter = ',')]
    detectors: Vec<String>,
    /// Seed of the neural gas and the random baseline.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Folder caching each model's detections (keyed by the detector's options and the
    /// mesh file's content hash).
    #[arg(long)]
    cache: Option<PathBuf>,
    /// Write study.json, study.md and the figures into this folder.
    #[arg(short = 'o', long = "output", value_name = "REPORT_DIR")]
    output: Option<PathBuf>,
    /// Print the full report as JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> Result<()> {
    let options = StudyOptions {
        dataset: args.ground_truth.dataset(),
        sigma_index: args.ground_truth.sigma_index,
        min_subjects: args.ground_truth.min_subjects,
        roi_radius: args.radius,
        samples: args.samples,
        detectors: args.detectors.clone(),
        models: args.models.clone(),
        seed: args.seed,
        cache: args.cache.clone(),
    };
    let bar = if std::io::stderr().is_terminal() {
        let n = densify::ipbench::list_models(&args.dir, options.dataset)
            .map(|m| m.len())
            .unwrap_or(0);
        let n = if args.models.is_empty() {
            n
        } else {
            args.models.len()
        };
        let b = ProgressBar::new(n as u64);
        b.set_style(
            ProgressStyle::with_template("{spinner} models [{bar:30}] {pos}/{len} {msg} {elapsed}")
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        b.enable_steady_tick(std::time::Duration::from_millis(200));
        Some(b)
    } else {
        None
    };
    let report = study::run(&args.dir, &options, &|model| {
        if let Some(b) = &bar {
            b.set_message(model.to_string());
            b.inc(1);
        } else {
            log::info!("{model} done");
        }
    })?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    if let Some(dir) = &args.output {
        report::write(&report, dir)?;
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).expect("JSON of plain values")
        );
        return Ok(());
    }
    println!(
        "{:<8} {:>6} {:>10} {:>7} | {:>8} {:>8} {:>8} {:>8} | {:>7} {:>7} | {:>6} {:>6} {:>6}",
        "detector",
        "models",
        "err %",
        "points",
        "ring 1",
        "ring 2",
        "ring 3",
        "ring 4",
        "ROI fr",
        "ROI df",
        "FNE.05",
        "FPE.05",
        "WME.05"
    );
    let f = |v: Option<f64>, scale: f64, p: usize| {
        v.filter(|v| v.is_finite())
            .map_or("-".to_string(), |v| format!("{:.p$}", scale * v))
    };
    for s in &report.summaries {
        let ring = |n: usize| {
            s.rings
                .iter()
                .find(|r| r.0 == n || (s.detector == PLAIN && r.0 == 0))
                .map(|r| r.1)
        };
        println!(
            "{:<8} {:>6} {:>10} {:>7.1} | {:>8} {:>8} {:>8} {:>8} | {:>7} {:>7} | {:>6} {:>6} {:>6}",
            s.detector,
            s.models,
            f(s.mean_error, 100.0, 5),
            s.mean_points,
            f(ring(1), 100.0, 5),
            f(ring(2), 100.0, 5),
            f(ring(3), 100.0, 5),
            f(ring(4), 100.0, 5),
            f(s.roi_freeze.as_ref().map(|r| r.roi_ratio), 1.0, 3),
            f(s.roi_default.as_ref().map(|r| r.roi_ratio), 1.0, 3),
            f(s.fne.get(1).copied(), 1.0, 3),
            f(s.fpe.get(1).copied(), 1.0, 3),
            f(s.wme.get(1).copied(), 1.0, 3),
        );
    }
    println!(
        "{} rows in {:.0} s; default preservation mode: {}{}",
        report.rows.len(),
        report.seconds,
        report.default_preserve.name(),
        args.output
            .as_ref()
            .map(|d| format!("; report in {}", d.join("study.md").display()))
            .unwrap_or_default()
    );
    Ok(())
}
