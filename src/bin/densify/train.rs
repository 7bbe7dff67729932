//! `densify train INPUT... -o model.json`: build the face-count predictor's training
//! set from meshes, compare estimators by leave-one-out, write the best as a model.

use densify::lod::descriptor;
use densify::lod::manifest::content_hash;
use densify::lod::mlp::TrainOptions;
use densify::lod::predictor::{ModelFile, MODEL_FORMAT};
use densify::lod::targets::TargetRule;
use densify::lod::train::{self, CurveOptions, FitOptions, LooSummary, Sample};
use densify::mesh::io::{self, write_atomic, Format};
use densify::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `densify train`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Mesh files or folders of meshes (every readable mesh file directly inside).
    pub inputs: Vec<PathBuf>,
    /// A text file listing mesh paths, one per line (`#` starts a comment), relative
    /// to --root.
    #[arg(long)]
    pub list: Option<PathBuf>,
    /// Folder the --list entries are relative to (default: the list's folder).
    #[arg(long)]
    pub root: Option<PathBuf>,
    /// Where to write the model.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Target rule: eta, eta:VALUE, knee, ladder, literal.
    #[arg(long, default_value = "eta")]
    pub rule: String,
    /// Seed of the network initialisation (the detector uses --detector-seed).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Seed of the neural gas detector.
    #[arg(long, default_value_t = 0)]
    pub detector_seed: u64,
    /// Snapshots per sub-range.
    #[arg(long, default_value_t = 8)]
    pub per_range: usize,
    /// Metro samples per direction per snapshot.
    #[arg(long, default_value_t = 50_000)]
    pub metro_samples: u64,
    /// Skip meshes with more faces than this.
    #[arg(long)]
    pub max_faces: Option<usize>,
    /// Networks in the ensemble.
    #[arg(long, default_value_t = 5)]
    pub ensemble: usize,
    /// Weight decay of the network.
    #[arg(long, default_value_t = 1e-2)]
    pub weight_decay: f64,
    /// Ridge penalty of the linear baseline.
    #[arg(long, default_value_t = 1.0)]
    pub ridge: f64,
    /// Cache of per-mesh training samples (JSON), reused when a mesh's content hash
    /// matches.
    #[arg(long)]
    pub cache: Option<PathBuf>,
    /// Write the full leave-one-out report (JSON) here.
    #[arg(long)]
    pub report: Option<PathBuf>,
}

#[derive(Serialize, Deserialize, Default)]
struct Cache {
    entries: Vec<CacheEntry>,
}

#[derive(Serialize, Deserialize, Clone)]
struct CacheEntry {
    hash: String,
    settings: String,
    sample: Sample,
}

/// Runs the command.
pub fn run(args: Args) -> Result<()> {
    let t0 = Instant::now();
    let rule = TargetRule::parse(&args.rule)?;
    let paths = collect_inputs(&args)?;
    if paths.is_empty() {
        return Err(Error::input("no mesh files given"));
    }
    let copts = CurveOptions {
        per_range: args.per_range,
        metro_samples: Some(args.metro_samples),
        detector: densify::detect::NgOptions {
            seed: args.detector_seed,
            ..Default::default()
        },
        ..CurveOptions::default()
    };
    let settings_key = format!(
        "levels={} per_range={} metro={} detector_seed={}",
        copts.levels, copts.per_range, args.metro_samples, args.detector_seed
    );
    let mut cache: Cache = match &args.cache {
        Some(p) if p.exists() => {
            serde_json::from_slice(&std::fs::read(p).map_err(|source| Error::Io {
                path: p.clone(),
                source,
            })?)
            .map_err(|e| Error::input(format!("{}: bad cache: {e}", p.display())))?
        }
        _ => Cache::default(),
    };
    let mut samples = Vec::new();
    let mut used = Vec::new();
    for (i, p) in paths.iter().enumerate() {
        let bytes = std::fs::read(p).map_err(|source| Error::Io {
            path: p.clone(),
            source,
        })?;
        let hash = content_hash(&bytes);
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        if let Some(e) = cache
            .entries
            .iter()
            .find(|e| e.hash == hash && e.settings == settings_key)
        {
            eprintln!("[{}/{}] {name}: cached", i + 1, paths.len());
            samples.push(e.sample.clone());
            used.push(serde_json::json!({"name": name, "faces": e.sample.faces, "sha256": hash}));
            continue;
        }
        let mesh = io::read_file_bytes(&bytes, p)?;
        crate::refuse_empty(p, &mesh)?;
        if args.max_faces.is_some_and(|m| mesh.face_count() > m) {
            eprintln!(
                "[{}/{}] {name}: {} faces, skipped (--max-faces)",
                i + 1,
                paths.len(),
                mesh.face_count()
            );
            continue;
        }
        match train::sample_mesh(&name, &mesh, &copts) {
            Ok(s) => {
                eprintln!(
                    "[{}/{}] {name}: {} faces, {} curve points, {:.1} s",
                    i + 1,
                    paths.len(),
                    s.faces,
                    s.curve.faces.len(),
                    s.seconds
                );
                used.push(serde_json::json!({"name": name, "faces": s.faces, "sha256": hash}));
                cache.entries.retain(|e| e.hash != hash);
                cache.entries.push(CacheEntry {
                    hash,
                    settings: settings_key.clone(),
                    sample: s.clone(),
                });
                samples.push(s);
                if let Some(c) = &args.cache {
                    write_atomic(c, &serde_json::to_vec(&cache).expect("cache serialises"))?;
                }
            }
            Err(e) => eprintln!("[{}/{}] {name}: skipped: {e}", i + 1, paths.len()),
        }
    }
    // A mesh whose curve leaves a sub-range without a point (the simplifier could not
    // reach those counts) has no targets under the rule: leave it out, saying so.
    let before = samples.len();
    samples.retain(
        |s| match densify::lod::targets::targets(&s.curve, &s.ranges, rule) {
            Ok(_) => true,
            Err(e) => {
                eprintln!("{}: left out: {e}", s.name);
                false
            }
        },
    );
    used.retain(|u| samples.iter().any(|s| u["name"] == s.name.as_str()));
    if samples.len() < before {
        eprintln!("{} of {before} meshes have targets", samples.len());
    }
    let sample_seconds = t0.elapsed().as_secs_f64();
    let fopts = FitOptions {
        rule,
        mlp: TrainOptions {
            seed: args.seed,
            ensemble: args.ensemble,
            weight_decay: args.weight_decay,
            ..TrainOptions::default()
        },
        ridge: args.ridge,
    };
    let t1 = Instant::now();
    let (rows, summaries) = train::leave_one_out(&samples, &fopts, &mut |i, n| {
        if i % 10 == 0 {
            eprintln!("leave-one-out {i}/{n}");
        }
    })?;
    let loo_seconds = t1.elapsed().as_secs_f64();
    print_summary(&summaries, samples.len());
    let get = |k: &str| summaries.iter().find(|s| s.kind == k).unwrap();
    let (mlp, lin, con) = (get("mlp"), get("linear"), get("constant"));
    // The criterion: mean |Δu| (face error as a fraction of the sub-range width).
    let chosen = if mlp.mean_abs_u < lin.mean_abs_u && mlp.mean_abs_u < con.mean_abs_u {
        "mlp"
    } else if lin.mean_abs_u < con.mean_abs_u {
        "linear"
    } else {
        "constant"
    };
    let note = if chosen == "mlp" {
        "the network beats both baselines in leave-one-out mean |du|".to_string()
    } else {
        format!(
            "the network does not beat both baselines in leave-one-out mean |du|; keeping {chosen}"
        )
    };
    println!("chosen: {chosen} ({note})");
    let estimator = train::fit(chosen, &samples, &fopts)?;
    let model = ModelFile {
        format: MODEL_FORMAT.into(),
        version: 1,
        levels: copts.levels,
        rule,
        descriptor: descriptor::names(),
        estimator,
        training: serde_json::json!({
            "command": std::iter::once("densify".to_string()).chain(std::env::args().skip(1)).collect::<Vec<_>>().join(" "),
            "tool_version": env!("CARGO_PKG_VERSION"),
            "meshes": used,
            "curve": {"levels": copts.levels, "per_range": copts.per_range, "metro_samples": args.metro_samples, "detector_seed": args.detector_seed},
            "fit": fopts,
            "criterion": "mean |du| over held-out meshes and levels",
            "chosen": chosen,
            "note": note,
            "leave_one_out": summaries,
            "seconds": {"samples": sample_seconds, "leave_one_out": loo_seconds},
        }),
    };
    let text = serde_json::to_vec_pretty(&model).expect("model serialises");
    write_atomic(&args.output, &text)?;
    if let Some(r) = &args.report {
        let rep = serde_json::json!({"summaries": summaries, "rows": rows, "samples": samples});
        write_atomic(
            r,
            &serde_json::to_vec_pretty(&rep).expect("report serialises"),
        )?;
    }
    eprintln!(
        "{} meshes; samples {:.0} s, leave-one-out {:.0} s; model written to {}",
        samples.len(),
        sample_seconds,
        loo_seconds,
        args.output.display()
    );
    Ok(())
}

fn print_summary(s: &[LooSummary], n: usize) {
    println!("leave-one-out over {n} meshes (per level, averaged):");
    println!(
        "{:<9} {:>11} {:>8} {:>14} {:>13} {:>11}",
        "estimator", "|df| faces", "|du|", "|ln e/e*|", "excess err", "bias faces"
    );
    for r in s {
        println!(
            "{:<9} {:>11.0} {:>8.3} {:>14.3} {:>12.1}% {:>11.0}",
            r.kind,
            r.mean_abs_faces,
            r.mean_abs_u,
            r.mean_abs_log_error,
            100.0 * r.mean_error_excess,
            r.mean_face_bias
        );
    }
}

fn collect_inputs(args: &Args) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    let readable = |p: &Path| Format::from_extension(p).is_some();
    for p in &args.inputs {
        if p.is_dir() {
            let mut v: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(|source| Error::Io {
                    path: p.clone(),
                    source,
                })?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|q| q.is_file() && readable(q))
                .collect();
            v.sort();
            out.extend(v);
        } else {
            out.push(p.clone());
        }
    }
    if let Some(l) = &args.list {
        let text = std::fs::read_to_string(l).map_err(|source| Error::Io {
            path: l.clone(),
            source,
        })?;
        let base = args
            .root
            .as_deref()
            .unwrap_or(l.parent().unwrap_or(Path::new(".")));
        for line in text.lines() {
            let line = line.split('#').next().unwrap_or("").trim();
            if !line.is_empty() {
                out.push(base.join(line));
            }
        }
    }
    Ok(out)
}
