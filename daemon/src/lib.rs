//! `densifyd`: watches asset folders and keeps their LOD sets current.
//!
//! Built on densify's Rust API: every set is written by
//! [`densify::lod::settings::build_folder`], the function `densify lod` calls.
//!
//! - [`config`]: the config file (`densify.toml`);
//! - [`paths`]: source names, output folders, the write-inside-the-root check, the
//!   shard hash;
//! - [`scan`]: the walk of a root and the source test for one path;
//! - [`watch`]: native or polling file events and what they mean;
//! - [`debounce`]: from events to "ready" (quiet time, stable size and mtime, the
//!   writer's close), pure and clock-free;
//! - [`queue`]: at most one pending job per source, pure;
//! - [`build`]: one job (up-to-date check, build, removal, move);
//! - [`status`]: the status file;
//! - [`lock`]: the per-root and per-source locks;
//! - [`signals`]: forwarding SIGINT, SIGTERM and SIGHUP;
//! - [`mod@run`]: the loop that ties them together, the worker pool, `--once` and
//!   `--shard`.
#![warn(missing_docs)]

pub mod build;
pub mod config;
pub mod debounce;
pub mod error;
pub mod lock;
pub mod paths;
pub mod queue;
pub mod run;
pub mod scan;
pub mod signals;
pub mod status;
pub mod watch;

pub use error::{Fatal, JobError};
pub use run::{run, Options, Report, Shard};

/// A message to the daemon's loop.
#[derive(Debug)]
pub enum Msg {
    /// A file event (or a watcher error).
    Fs(notify::Result<notify::Event>),
    /// A signal number.
    Signal(i32),
    /// A job finished.
    Done {
        /// The config generation it ran under.
        generation: u64,
        /// The source.
        key: run::Key,
        /// What happened.
        result: Result<build::Outcome, JobError>,
    },
}

/// `densifyd status`: the merged status of every root, as text or JSON.
pub fn status_report(config: &config::Config, json: bool) -> String {
    let mut sources = Vec::new();
    let mut daemons = Vec::new();
    for r in &config.roots {
        let files = status::StatusFile::read_all(&r.output);
        daemons.extend(files.iter().map(
            |f| serde_json::json!({"root": r.output, "daemon": f.daemon, "updated": f.updated}),
        ));
        sources.extend(status::merge(&files));
    }
    let counts = status::counts(&sources);
    if json {
        let v = serde_json::json!({"sources": sources, "counts": counts, "writers": daemons});
        return serde_json::to_string_pretty(&v).expect("status serialises");
    }
    let mut out = String::new();
    for s in &sources {
        match &s.reason {
            Some(r) => out.push_str(&format!("{:<11} {} ({r})\n", s.state.words(), s.path)),
            None => out.push_str(&format!("{:<11} {}\n", s.state.words(), s.path)),
        }
    }
    let summary: Vec<String> = status::State::ALL
        .iter()
        .map(|st| format!("{} {}", counts[st.name()], st.words()))
        .collect();
    out.push_str(&format!(
        "{} source(s): {}\n",
        sources.len(),
        summary.join(", ")
    ));
    out
}
