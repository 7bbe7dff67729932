//! Locks: one daemon per output root, and one build per source.
//!
//! Both are `flock(2)` locks through std's `File::try_lock`/`lock` (stable since Rust
//! 1.89): the kernel drops them when the process dies, even by `kill -9`, so a crash
//! never leaves a stale lock, and no crate is needed.
//!
//! - The root lock, `OUTPUT/.densifyd/lock`: the watching daemon (and a plain
//!   `--once`) holds it exclusively and writes who it is into the file (pid, host,
//!   start time, mode), which a refused second instance prints. Shards
//!   (`--once --shard K/N`) hold it shared, so shards run side by side while a
//!   watching daemon keeps them all out (and they keep it out).
//! - The source lock: the source's output folder itself, opened and locked while a
//!   job writes or removes it. Shards that overlap (a retried or duplicated shard)
//!   wait for each other and then find the set up to date.

use crate::error::Fatal;
use serde::{Deserialize, Serialize};
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

/// Folder of the daemon's own files inside an output root.
pub const STATE_DIR: &str = ".densifyd";

/// Who holds a root lock.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Holder {
    /// Process id.
    pub pid: u32,
    /// Host name.
    pub host: String,
    /// Start time, RFC 3339 UTC.
    pub started: String,
    /// `watch`, `once` or `shard K/N`.
    pub mode: String,
}

impl Holder {
    /// This process.
    pub fn me(mode: &str) -> Holder {
        Holder {
            pid: std::process::id(),
            host: host_name(),
            started: humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string(),
            mode: mode.to_string(),
        }
    }
}

/// The machine's host name (`/proc/sys/kernel/hostname`, then `$HOSTNAME`).
pub fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "unknown".into())
}

/// A held root lock; dropped, it is released.
#[derive(Debug)]
pub struct RootLock {
    _file: File,
    /// The output root.
    pub root: PathBuf,
}

fn state_file(root: &Path, name: &str) -> Result<PathBuf, Fatal> {
    let dir = root.join(STATE_DIR);
    std::fs::create_dir_all(&dir)
        .map_err(|e| Fatal::Env(format!("cannot create {}: {e}", dir.display())))?;
    Ok(dir.join(name))
}

fn open_lock(path: &Path) -> Result<File, Fatal> {
    OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map_err(|e| Fatal::Env(format!("cannot open {}: {e}", path.display())))
}

impl RootLock {
    /// Takes `root`'s lock for `holder`: exclusively, or shared (shards).
    pub fn acquire(root: &Path, holder: &Holder, shared: bool) -> Result<RootLock, Fatal> {
        let path = state_file(root, "lock")?;
        let mut file = open_lock(&path)?;
        let got = if shared {
            file.try_lock_shared()
        } else {
            file.try_lock()
        };
        match got {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => return Err(refusal(root, &path, &mut file)),
            Err(TryLockError::Error(e)) => {
                return Err(Fatal::Env(format!("cannot lock {}: {e}", path.display())))
            }
        }
        if !shared {
            let text = serde_json::to_string(holder).expect("holder serialises");
            let written = file
                .set_len(0)
                .and_then(|_| file.rewind())
                .and_then(|_| file.write_all(text.as_bytes()))
                .and_then(|_| file.sync_all());
            if let Err(e) = written {
                return Err(Fatal::Env(format!("cannot write {}: {e}", path.display())));
            }
        }
        Ok(RootLock {
            _file: file,
            root: root.to_path_buf(),
        })
    }
}

/// The error for a lock someone else holds: who, if an exclusive holder wrote it.
fn refusal(root: &Path, path: &Path, file: &mut File) -> Fatal {
    // Only shared holders (shards) if a shared lock can be had.
    if file.try_lock_shared().is_ok() {
        let _ = file.unlock();
        return Fatal::Locked(format!(
            "output root {} is in use by densifyd --once --shard workers (shared lock on {})",
            root.display(),
            path.display()
        ));
    }
    let mut text = String::new();
    let _ = file.read_to_string(&mut text);
    match serde_json::from_str::<Holder>(&text) {
        Ok(h) => Fatal::Locked(format!(
            "output root {} is locked by densifyd pid {} on {} (started {}, {}); lock file {}",
            root.display(),
            h.pid,
            h.host,
            h.started,
            h.mode,
            path.display()
        )),
        Err(_) => Fatal::Locked(format!(
            "output root {} is locked by another densifyd (lock file {})",
            root.display(),
            path.display()
        )),
    }
}

/// A held per-source lock.
#[derive(Debug)]
pub struct SourceLock {
    _file: File,
}

impl SourceLock {
    /// Locks the existing folder `dir`, waiting for another holder.
    pub fn lock(dir: &Path) -> std::io::Result<SourceLock> {
        let file = File::open(dir)?;
        file.lock()?;
        Ok(SourceLock { _file: file })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exclusive_and_shared_exclude_each_other() {
        let d = tempfile::tempdir().unwrap();
        let a = RootLock::acquire(d.path(), &Holder::me("watch"), false).unwrap();
        let e = RootLock::acquire(d.path(), &Holder::me("watch"), false)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&format!("pid {}", std::process::id())) && e.contains("watch"),
            "{e}"
        );
        assert!(RootLock::acquire(d.path(), &Holder::me("shard 0/2"), true).is_err());
        drop(a);
        let s1 = RootLock::acquire(d.path(), &Holder::me("shard 0/2"), true).unwrap();
        let _s2 = RootLock::acquire(d.path(), &Holder::me("shard 1/2"), true).unwrap();
        let e = RootLock::acquire(d.path(), &Holder::me("watch"), false)
            .unwrap_err()
            .to_string();
        assert!(e.contains("--shard"), "{e}");
        drop(s1);
    }
}
