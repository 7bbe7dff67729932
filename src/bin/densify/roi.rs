//! `densify roi DIR [--preserve MODE ...] [--oracle] [--json]`: the error of LOD sets
//! where people look (the benchmark's human-marked regions) against plain quadric
//! simplification at the same face counts.

use crate::ipbench::GroundTruthArgs;
use densify::detect::learned::{LearnedDetector, LearnedOptions, Scorer};
use densify::detect::{Detection, Detector, DetectorSpec};
use densify::ipbench::roi::{self, RoiOptions};
use densify::lod::settings::LodSettings;
use densify::Result;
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
    /// Area-uniform samples of each original.
    #[arg(long, default_value_t = RoiOptions::default().samples)]
    samples: u64,
    /// Only these models, comma separated.
    #[arg(long, value_delimiter = ',')]
    models: Vec<String>,
    /// Use the ground-truth points as the interest points (a perfect detector).
    #[arg(long)]
    oracle: bool,
    /// With `--detector learned`: its scorer, a file or a folder of `<model>.json`
    /// files (one per model, e.g. trained without it: `train-detector
    /// --leave-one-out`). Default: the embedded scorer.
    #[arg(long)]
    scorer: Option<PathBuf>,
    /// The settings of the sets under test (those of `densify lod`).
    #[command(flatten)]
    settings: LodSettings,
    /// Print the full report as JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> Result<()> {
    let options = RoiOptions {
        dataset: args.ground_truth.dataset(),
        sigma_index: args.ground_truth.sigma_index,
        min_subjects: args.ground_truth.min_subjects,
        radius: args.radius,
        samples: args.samples,
        oracle: args.oracle,
        models: args.models.clone(),
    };
    // With --scorer, the learned detector runs here with that scorer (one per model
    // when it is a folder) and the builder gets its detection.
    let own_scorer = args.settings.detector == "learned" && args.scorer.is_some();
    let settings = args.settings.clone();
    let lod = settings.options()?;
    let predictor = settings.predictor()?;
    let quiet = args.json;
    let learned = match settings.detector_spec()? {
        DetectorSpec::Learned(o) => o,
        _ => LearnedOptions::default(),
    };
    let scorer = args.scorer.clone();
    let detect = move |name: &str, mesh: &densify::Mesh| -> Result<Detection> {
        let scorer = match &scorer {
            Some(p) if p.is_dir() => Scorer::read(&p.join(format!("{name}.json")))?,
            Some(p) => Scorer::read(p)?,
            None => unreachable!("only called with a scorer"),
        };
        LearnedDetector::with_scorer(learned, scorer).detect(mesh)
    };
    let detect: Option<&roi::DetectFn> = own_scorer.then_some(&detect);
    let report = roi::run(
        &args.dir,
        &options,
        &lod,
        &predictor,
        &densify::mesh::io::read,
        detect,
        &mut |name, i, n| {
            if !quiet {
                eprint!("\r[{}/{n}] {name:<24}", i + 1);
            }
        },
    )?;
    if !quiet {
        eprintln!("\r{:<40}", "");
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).expect("JSON of plain values")
        );
        return Ok(());
    }
    println!(
        "{:<14} {:>6} {:>4} {:>5} {:>6} | {:>6} {:>7} {:>9} {:>9} {:>7} {:>7}",
        "model",
        "faces",
        "GT",
        "pts",
        "ROI %",
        "level",
        "faces",
        "ROI err",
        "plain",
        "ROI ÷",
        "glob ÷"
    );
    for m in &report.models {
        for l in &m.levels {
            let head = if l.level == 0 {
                format!(
                    "{:<14} {:>6} {:>4} {:>5} {:>6.1}",
                    m.model,
                    m.faces,
                    m.ground_truth,
                    m.interest_points,
                    100.0 * m.roi_share
                )
            } else {
                format!("{:<14} {:>6} {:>4} {:>5} {:>6}", "", "", "", "", "")
            };
            println!(
                "{head} | LOD{:<3} {:>7} {:>8.4}% {:>8.4}% {:>7.3} {:>7.3}",
                l.level,
                l.faces,
                100.0 * l.lod.roi,
                100.0 * l.plain.roi,
                l.roi_ratio,
                l.global_ratio
            );
        }
    }
    let s = &report.summary;
    println!(
        "{} models, {} levels, preserve {}: ROI error ÷ plain {:.3} (geometric mean), global ÷ plain {:.3}, worst ROI ÷ plain {:.3}{}, {} levels worse than plain where people look; ROI {:.1} % of the area",
        s.models,
        s.levels,
        report.preserve.name(),
        s.roi_ratio,
        s.global_ratio,
        s.worst_roi_ratio,
        s.worst
            .as_ref()
            .map(|(m, l)| format!(" ({m} LOD{l})"))
            .unwrap_or_default(),
        s.levels_worse,
        100.0 * s.roi_share
    );
    Ok(())
}
