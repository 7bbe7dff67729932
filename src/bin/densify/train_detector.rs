//! `densify train-detector DIR -o scorer.json [--leave-one-out OUT_DIR]`: trains the
//! learned detector's scorer on a benchmark folder, and optionally one scorer per
//! left-out model with its leave-one-out scores.

use densify::detect::learned::{self, Example, ScorerTraining, TRAIN_RADIUS};
use densify::ipbench::{list_models, parse_ground_truth, Dataset};
use densify::{Error, Result};
use rayon::prelude::*;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Benchmark folder with models/*.off and ground_truth/{A,B}/*.txt.
    dir: PathBuf,
    /// Where to write the scorer trained on every model.
    #[arg(short, long)]
    output: PathBuf,
    /// Also write OUT_DIR/<model>.json, each trained without that model, and print
    /// each left-out model's ranking quality (AUC of its vertices' scores).
    #[arg(long, value_name = "OUT_DIR")]
    leave_one_out: Option<PathBuf>,
    /// Ground-truth set.
    #[arg(long, default_value = "B", value_parser = ["A", "B"])]
    dataset: String,
    /// σ level 0..=9 of the ground truth.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(0..=9))]
    sigma_index: u32,
    /// Least number of subjects behind a ground-truth point.
    #[arg(long, default_value_t = 8)]
    min_subjects: u32,
    /// Hidden units of the network.
    #[arg(long, default_value_t = ScorerTraining::default().network.hidden)]
    hidden: usize,
    /// Networks in the ensemble.
    #[arg(long, default_value_t = ScorerTraining::default().network.ensemble)]
    ensemble: usize,
    /// L-BFGS iterations per network.
    #[arg(long, default_value_t = ScorerTraining::default().network.max_iterations)]
    iterations: usize,
    /// Weight decay.
    #[arg(long, default_value_t = ScorerTraining::default().network.weight_decay)]
    weight_decay: f64,
    /// Training rows per model.
    #[arg(long, default_value_t = ScorerTraining::default().rows_per_model)]
    rows: usize,
}

/// Area under the ROC curve of `scores` against `labels` (ties count half).
fn auc(scores: &[f64], labels: &[bool]) -> f64 {
    let mut idx: Vec<usize> = (0..scores.len()).collect();
    idx.sort_by(|&a, &b| scores[a].total_cmp(&scores[b]));
    let (mut rank_sum, mut i) = (0.0, 0);
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && scores[idx[j + 1]] == scores[idx[i]] {
            j += 1;
        }
        let r = 0.5 * (i + j) as f64 + 1.0;
        for &k in &idx[i..=j] {
            if labels[k] {
                rank_sum += r;
            }
        }
        i = j + 1;
    }
    let p = labels.iter().filter(|&&l| l).count() as f64;
    let n = labels.len() as f64 - p;
    if p == 0.0 || n == 0.0 {
        return f64::NAN;
    }
    (rank_sum - p * (p + 1.0) / 2.0) / (p * n)
}

pub fn run(args: Args) -> Result<()> {
    let dataset = if args.dataset == "A" {
        Dataset::A
    } else {
        Dataset::B
    };
    let mut opts = ScorerTraining::default();
    opts.network.hidden = args.hidden;
    opts.network.ensemble = args.ensemble;
    opts.network.max_iterations = args.iterations;
    opts.network.weight_decay = args.weight_decay;
    opts.rows_per_model = args.rows;
    let models = list_models(&args.dir, dataset)?;
    eprintln!("features of {} models", models.len());
    let examples: Vec<Example> = models
        .par_iter()
        .map(|m| {
            let mesh = densify::mesh::io::read(&m.mesh)?;
            let text = std::fs::read_to_string(&m.ground_truth).map_err(|e| Error::Io {
                path: m.ground_truth.clone(),
                source: e,
            })?;
            let gt = parse_ground_truth(
                &text,
                args.sigma_index,
                args.min_subjects,
                mesh.positions.len(),
            )?;
            let marks = gt
                .iter()
                .map(|g| mesh.positions[g.vertex as usize])
                .collect();
            Example::new(&m.name, &mesh, marks)
        })
        .collect::<Result<Vec<_>>>()?;
    let examples: Vec<Example> = examples
        .into_iter()
        .filter(|e| !e.marks.is_empty())
        .collect();
    if let Some(dir) = &args.leave_one_out {
        std::fs::create_dir_all(dir).map_err(|source| Error::Io {
            path: dir.clone(),
            source,
        })?;
        let results: Vec<(String, f64)> = (0..examples.len())
            .into_par_iter()
            .map(|i| {
                let rest: Vec<&Example> = examples
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| j != i)
                    .map(|(_, e)| e)
                    .collect();
                let scorer = learned::train(&rest, &opts)?;
                let e = &examples[i];
                let scores = scorer.score(&e.features.rows)?;
                let a = auc(&scores, &e.labels(TRAIN_RADIUS));
                let text = serde_json::to_string(&scorer).expect("scorer serialises");
                densify::mesh::io::write_atomic(
                    &dir.join(format!("{}.json", e.name)),
                    text.as_bytes(),
                )?;
                Ok((e.name.clone(), a))
            })
            .collect::<Result<Vec<_>>>()?;
        for (name, a) in &results {
            println!("{name:<16} leave-one-out AUC {a:.3}");
        }
        let mean = results
            .iter()
            .map(|r| r.1)
            .filter(|a| a.is_finite())
            .sum::<f64>()
            / results.len().max(1) as f64;
        println!(
            "mean leave-one-out AUC {mean:.3} over {} models",
            results.len()
        );
    }
    let all: Vec<&Example> = examples.iter().collect();
    let scorer = learned::train(&all, &opts)?;
    let text = serde_json::to_string(&scorer).expect("scorer serialises");
    densify::mesh::io::write_atomic(&args.output, text.as_bytes())?;
    println!(
        "wrote {} (trained on {} models)",
        args.output.display(),
        all.len()
    );
    Ok(())
}
