//! `densify lod [MESH] [-o DIR] [--format glb|gltf|obj] [--levels K] [--faces a,b,c,d]
//! [--ring n | n0,n1,…] [--preview]`: build an LOD set and write it with its manifest
//! (and, with `--preview`, a contact sheet of the levels).

use densify::lod::builder::Stage;
use densify::lod::settings::{build_folder, LodSettings, SourceMesh};
use densify::Result;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;

/// Arguments of `densify lod`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Input mesh (default: the embedded sample mesh, the Stanford Bunny).
    pub mesh: Option<PathBuf>,
    /// Output folder.
    #[arg(short, long, default_value = "lods")]
    pub output: PathBuf,
    /// Base name of the output files (default: the input's file stem).
    #[arg(long)]
    pub name: Option<String>,
    /// The build's settings (shared with the daemon's `[lod]` table).
    #[command(flatten)]
    pub settings: LodSettings,
    /// Print the manifest as JSON instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command.
pub fn run(args: Args) -> Result<()> {
    args.settings.validate()?;
    let source = match &args.mesh {
        Some(p) => SourceMesh::read(p, args.settings.format)?,
        None => SourceMesh::sample(),
    };
    let bar = if std::io::stderr().is_terminal() {
        let b = ProgressBar::new(1000);
        b.set_style(
            ProgressStyle::with_template("{spinner} {msg:<28} [{bar:30}] {elapsed}")
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        Some(b)
    } else {
        None
    };
    let written = build_folder(
        &source,
        &args.settings,
        &args.output,
        args.name.as_deref(),
        &mut |stage| {
            if let Some(b) = &bar {
                match stage {
                    Stage::Detect => b.set_message("detecting interest points"),
                    Stage::Simplify { level, done } => {
                        b.set_message(format!("simplifying to LOD{level}"));
                        b.set_position((done * 1000.0) as u64);
                    }
                    Stage::Measure { level } => b.set_message(format!("measuring LOD{level}")),
                    Stage::Done => b.set_message("writing"),
                }
            }
            true
        },
    );
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let written = written?;
    let (m, set) = (&written.manifest, &written.set);
    let name = args.name.clone().unwrap_or_else(|| source.stem.clone());
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(m).expect("manifest serialises")
        );
        return Ok(());
    }
    println!(
        "{}: {} faces, {} interest points ({:.1} s), face counts: {}",
        m.input.name,
        m.input.faces,
        m.interest_points,
        set.timings.detect,
        match &set.face_source {
            densify::lod::predictor::FaceSource::Given => "given".to_string(),
            densify::lod::predictor::FaceSource::Predicted { estimator, .. } =>
                format!("predicted ({estimator})"),
            densify::lod::predictor::FaceSource::Midpoints { reason } =>
                format!("sub-range midpoints ({reason})"),
        }
    );
    println!(
        "{:<5} {:>7} {:>4} {:>7} {:>11} {:>11} {:>8} {:>7}",
        "level", "faces", "ring", "frozen", "mean err", "hausdorff", "switch", "time s"
    );
    for l in &m.levels {
        println!(
            "LOD{:<2} {:>7} {:>4} {:>7} {:>10.5}% {:>10.4}% {:>8.3} {:>7.2}",
            l.level,
            l.faces,
            l.ring,
            l.frozen_faces,
            100.0 * l.error.relative.forward.mean,
            100.0 * l.error.relative.hausdorff,
            l.screen_coverage,
            l.simplify_seconds + l.metro_seconds
        );
    }
    println!(
        "errors relative to the bounding-box diagonal; total {:.1} s; wrote {} + {}.lod.json to {}",
        set.timings.total,
        m.files.join(", "),
        name,
        args.output.display()
    );
    Ok(())
}
