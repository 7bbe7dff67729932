//! `densifyd`: argument parsing, logging, and the call into the library.
//!
//! ```text
//! densifyd [--config FILE] [--once [--shard K/N]] [--poll MS]
//! densifyd status [--config FILE] [--json]
//! ```
//!
//! Exit status: 0 on success (and after SIGINT/SIGTERM in watch mode); 1 when a
//! `--once` run had a failed build (or was interrupted); 2 on a bad command line, a
//! bad config, or a locked output root.

use clap::{Parser, Subcommand};
use densifyd::config::Config;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// Watches asset folders and keeps their LOD sets current.
#[derive(Parser)]
#[command(name = "densifyd", version, about, long_about = None)]
struct Cli {
    /// Config file.
    #[arg(long, global = true, default_value = "densify.toml")]
    config: PathBuf,
    /// Reconcile (build what is missing or stale) and exit.
    #[arg(long)]
    once: bool,
    /// With --once: build only share K of N (0-based), by a stable hash of each
    /// source's path relative to its root.
    #[arg(long, requires = "once", value_parser = densifyd::Shard::parse)]
    shard: Option<densifyd::Shard>,
    /// Poll for changes every MS milliseconds instead of using native events.
    #[arg(long, value_name = "MS", value_parser = clap::value_parser!(u64).range(1..))]
    poll: Option<u64>,
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Print each source's state from the status files.
    Status {
        /// One JSON object instead of the table.
        #[arg(long)]
        json: bool,
    },
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    if let Some(Command::Status { json }) = cli.command {
        env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
        return match Config::load(&cli.config) {
            Ok(c) => {
                print!("{}", densifyd::status_report(&c, json));
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("densifyd: {e}");
                ExitCode::from(2)
            }
        };
    }
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("info")).init();
    let opts = densifyd::Options {
        poll: cli.poll.map(Duration::from_millis),
        once: cli.once,
        shard: cli.shard,
    };
    match densifyd::run(&cli.config, opts) {
        Ok(report) => {
            if !cli.once {
                return ExitCode::SUCCESS;
            }
            println!(
                "densifyd: {} built, {} up to date, {} removed, {} failed{}",
                report.built.len(),
                report.up_to_date,
                report.removed.len(),
                report.failed.len(),
                if report.interrupted {
                    ", interrupted"
                } else {
                    ""
                }
            );
            if report.failed.is_empty() && !report.interrupted {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            }
        }
        Err(e) => {
            eprintln!("densifyd: {e}");
            ExitCode::from(2)
        }
    }
}
