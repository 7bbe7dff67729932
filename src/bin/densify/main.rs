//! `densify`: the command-line tool. Parses arguments, sets up logging, and calls the
//! library; each subcommand lives in its own file.

use clap::{Parser, Subcommand};
use densify::{Error, Mesh, Result};
use std::path::Path;
use std::process::ExitCode;

mod detect;
mod docs;
mod info;
mod ipbench;
mod lod;
mod metro;
mod render;
mod roi;
mod simplify;
mod study;
mod train;
mod train_detector;

/// Level-of-detail sets that keep what matters.
#[derive(Parser)]
#[command(name = "densify", version, about, long_about = None)]
pub(crate) struct Cli {
    /// Worker threads (default: one per core, or RAYON_NUM_THREADS).
    #[arg(long, global = true, value_name = "N")]
    threads: Option<usize>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print counts, topology, bounding box and validation findings of a mesh.
    Info(info::Args),
    /// Detect interest points and print or write them as JSON.
    Detect(detect::Args),
    /// Score detectors on the human-marked interest point benchmark.
    Ipbench(ipbench::Args),
    /// Build an LOD set (default: of the embedded sample mesh, into ./lods/).
    Lod(lod::Args),
    /// Train the LOD face-count predictor on a set of meshes.
    Train(train::Args),
    /// Train the learned detector's scorer on the interest point benchmark.
    TrainDetector(train_detector::Args),
    /// Metro error (max, mean, RMS, Hausdorff) of mesh B against the reference mesh A.
    Metro(metro::Args),
    /// Error of LOD sets where people look (the benchmark's marked regions) against
    /// plain quadric simplification at the same face counts.
    Roi(roi::Args),
    /// The detector study: error over the paper's levels, interest points, ring sizes,
    /// error where people look and benchmark scores, per detector.
    Study(study::Args),
    /// Render a mesh (or a contact sheet of an LOD set) to a PNG, without a GPU.
    Render(render::Args),
    /// Simplify a mesh to a face budget by quadric edge collapse, keeping the n-ring
    /// faces around given vertices unchanged.
    Simplify(simplify::Args),
    /// Print the man page (or write one per command into a folder).
    #[command(hide = true)]
    Man(docs::ManArgs),
    /// Print the shell completion script for bash, zsh, fish, elvish or powershell.
    #[command(hide = true)]
    Completions(docs::CompletionsArgs),
}

/// Reads a command's input mesh. A mesh without faces is refused here, naming the
/// file, by the library's check (`densify::mesh::no_faces`) that every entry point
/// makes; `info` reads with `densify::mesh::io::read` to report on it first.
pub(crate) fn read_mesh(path: &Path) -> Result<Mesh> {
    let mesh = densify::mesh::io::read(path)?;
    refuse_empty(path, &mesh)?;
    Ok(mesh)
}

/// The no-faces refusal of [`read_mesh`] for a mesh read otherwise.
pub(crate) fn refuse_empty(path: &Path, mesh: &Mesh) -> Result<()> {
    match densify::mesh::no_faces(mesh) {
        Some(f) => Err(Error::input(format!("{}: {f}", path.display()))),
        None => Ok(()),
    }
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    if let Some(n) = cli.threads {
        if n == 0 {
            eprintln!("densify: --threads must be at least 1");
            return ExitCode::from(2);
        }
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
        {
            eprintln!("densify: cannot start {n} worker threads: {e}");
            return ExitCode::FAILURE;
        }
    }
    let result = match cli.command {
        Command::Info(a) => info::run(a),
        Command::Detect(a) => detect::run(a),
        Command::Ipbench(a) => ipbench::run(a),
        Command::Train(a) => train::run(a),
        Command::Lod(a) => lod::run(a),
        Command::TrainDetector(a) => train_detector::run(a),
        Command::Metro(a) => metro::run(a),
        Command::Roi(a) => roi::run(a),
        Command::Simplify(a) => simplify::run(a),
        Command::Man(a) => docs::man(a),
        Command::Completions(a) => docs::completions(a),
        Command::Study(a) => study::run(a),
        Command::Render(a) => render::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("densify: {e}");
            ExitCode::from(1)
        }
    }
}
