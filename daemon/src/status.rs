//! The status file, `OUTPUT/.densifyd/status.json` (shards:
//! `status.shard-K-of-N.json`), written atomically by the daemon as sources change
//! state, and read by `densifyd status`.

use crate::lock::{Holder, STATE_DIR};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// A source's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum State {
    /// Its outputs match its content, the settings and the tool version.
    UpToDate,
    /// Changed, waiting to settle or for a worker.
    Queued,
    /// A worker builds it.
    Building,
    /// The last build failed; the previous outputs (if any) are kept.
    Failed,
}

impl State {
    /// All states, in display order.
    pub const ALL: [State; 4] = [
        State::UpToDate,
        State::Queued,
        State::Building,
        State::Failed,
    ];

    /// The JSON name.
    pub fn name(self) -> &'static str {
        match self {
            State::UpToDate => "up_to_date",
            State::Queued => "queued",
            State::Building => "building",
            State::Failed => "failed",
        }
    }

    /// The words for people.
    pub fn words(self) -> &'static str {
        match self {
            State::UpToDate => "up to date",
            State::Queued => "queued",
            State::Building => "building",
            State::Failed => "failed",
        }
    }
}

/// One source in the status.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SourceStatus {
    /// The source, as named in manifests (the root's input as written + the
    /// relative path).
    pub path: String,
    /// Its state.
    pub state: State,
    /// Why it failed (failed), or what is pending (queued: `build` or `remove`).
    pub reason: Option<String>,
}

/// The file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StatusFile {
    /// Who wrote it.
    pub daemon: Holder,
    /// When, RFC 3339 UTC.
    pub updated: String,
    /// When, seconds since the epoch (to pick the newest of several files).
    pub updated_unix: f64,
    /// Count per state.
    pub counts: BTreeMap<String, usize>,
    /// The sources, by path.
    pub sources: Vec<SourceStatus>,
}

/// Counts per state, every state present.
pub fn counts<'a>(sources: impl IntoIterator<Item = &'a SourceStatus>) -> BTreeMap<String, usize> {
    let mut c: BTreeMap<String, usize> = State::ALL
        .iter()
        .map(|s| (s.name().to_string(), 0))
        .collect();
    for s in sources {
        *c.entry(s.state.name().to_string()).or_default() += 1;
    }
    c
}

impl StatusFile {
    /// A status now.
    pub fn new(daemon: Holder, mut sources: Vec<SourceStatus>) -> StatusFile {
        sources.sort_by(|a, b| a.path.cmp(&b.path));
        let now = std::time::SystemTime::now();
        StatusFile {
            daemon,
            updated: humantime::format_rfc3339_millis(now).to_string(),
            updated_unix: now
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0.0, |d| d.as_secs_f64()),
            counts: counts(&sources),
            sources,
        }
    }

    /// Writes it atomically as `root/.densifyd/NAME`.
    pub fn write(&self, root: &Path, name: &str) -> std::io::Result<()> {
        let dir = root.join(STATE_DIR);
        std::fs::create_dir_all(&dir)?;
        let text = serde_json::to_vec_pretty(self).expect("status serialises");
        densify::mesh::io::write_atomic(&dir.join(name), &text).map_err(std::io::Error::other)
    }

    /// Every status file of `root`, newest last.
    pub fn read_all(root: &Path) -> Vec<StatusFile> {
        let mut out = Vec::new();
        let Ok(entries) = std::fs::read_dir(root.join(STATE_DIR)) else {
            return out;
        };
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if !(name.starts_with("status") && name.ends_with(".json")) {
                continue;
            }
            let parsed = std::fs::read(e.path())
                .ok()
                .and_then(|b| serde_json::from_slice::<StatusFile>(&b).ok());
            match parsed {
                Some(s) => out.push(s),
                None => log::warn!("{}: not a status file, skipped", e.path().display()),
            }
        }
        out.sort_by(|a, b| a.updated_unix.total_cmp(&b.updated_unix));
        out
    }
}

/// The status file name for a mode.
pub fn file_name(shard: Option<(u64, u64)>) -> String {
    match shard {
        None => "status.json".into(),
        Some((k, n)) => format!("status.shard-{k}-of-{n}.json"),
    }
}

/// Merges status files: per path, the entry of the newest file that lists it.
pub fn merge(files: &[StatusFile]) -> Vec<SourceStatus> {
    let mut by_path: BTreeMap<String, SourceStatus> = BTreeMap::new();
    for f in files {
        for s in &f.sources {
            by_path.insert(s.path.clone(), s.clone());
        }
    }
    by_path.into_values().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_merge() {
        let d = tempfile::tempdir().unwrap();
        let s = |p: &str, state| SourceStatus {
            path: p.into(),
            state,
            reason: None,
        };
        let a = StatusFile::new(
            Holder::me("shard 0/2"),
            vec![s("b.obj", State::Failed), s("a.obj", State::UpToDate)],
        );
        a.write(d.path(), &file_name(Some((0, 2)))).unwrap();
        let mut b = StatusFile::new(Holder::me("watch"), vec![s("b.obj", State::UpToDate)]);
        b.updated_unix = a.updated_unix + 1.0;
        b.write(d.path(), &file_name(None)).unwrap();
        let all = StatusFile::read_all(d.path());
        assert_eq!(all.len(), 2);
        assert_eq!(all[0], a);
        let merged = merge(&all);
        assert_eq!(
            merged,
            vec![s("a.obj", State::UpToDate), s("b.obj", State::UpToDate)]
        );
        assert_eq!(a.counts["failed"], 1);
        assert_eq!(a.counts["queued"], 0);
        let json = serde_json::to_value(&a).unwrap();
        assert_eq!(json["sources"][0]["state"], "up_to_date");
    }
}
