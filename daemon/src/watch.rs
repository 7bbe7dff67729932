//! File events: `notify`'s native watcher (inotify on Linux) on every root's input,
//! recursively, or a poller for network shares and file systems without events; both
//! forward `notify` events to the daemon's channel. Then the translation of an event
//! into what the daemon does with it.
//!
//! The poller is ours: `notify`'s `PollWatcher` compares mtimes in whole seconds and
//! ignores the size, so a second write within the same second went unseen (found by
//! the polling test); hashing every file at every poll is its only alternative. Ours
//! walks the roots with the daemon's own filters and compares size, nanosecond mtime
//! and inode.

use crate::config::Root;
use crate::error::Fatal;
use crate::{scan, Msg};
use notify::event::{AccessKind, AccessMode, CreateKind, ModifyKind, RenameMode};
use notify::{EventKind, RecursiveMode, Watcher as _};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Sender;
use std::sync::Arc;
use std::time::Duration;
use std::time::SystemTime;

/// A running watcher; dropped, it stops.
pub struct Watcher {
    _native: Option<Box<dyn notify::Watcher + Send>>,
    poller: Option<Arc<AtomicBool>>,
}

impl std::fmt::Debug for Watcher {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Watcher")
    }
}

impl Drop for Watcher {
    fn drop(&mut self) {
        if let Some(stop) = &self.poller {
            stop.store(true, Ordering::Relaxed);
        }
    }
}

impl Watcher {
    /// Watches the roots' inputs recursively: natively, or by polling every `poll`.
    pub fn start(
        roots: &[Root],
        poll: Option<Duration>,
        tx: Sender<Msg>,
    ) -> Result<Watcher, Fatal> {
        if let Some(interval) = poll {
            let stop = Arc::new(AtomicBool::new(false));
            let (roots, flag) = (roots.to_vec(), Arc::clone(&stop));
            std::thread::Builder::new()
                .name("densifyd-poll".into())
                .spawn(move || poll_loop(&roots, interval, &tx, &flag))
                .map_err(|e| Fatal::Env(format!("cannot start the polling thread: {e}")))?;
            return Ok(Watcher {
                _native: None,
                poller: Some(stop),
            });
        }
        let handler = move |ev: notify::Result<notify::Event>| {
            let _ = tx.send(Msg::Fs(ev));
        };
        let mut inner = notify::recommended_watcher(handler).map_err(|e| {
            Fatal::Env(format!(
                "cannot start the file watcher: {e} (try --poll MS)"
            ))
        })?;
        for r in roots {
            inner.watch(&r.input, RecursiveMode::Recursive).map_err(|e| {
                Fatal::Env(format!(
                    "cannot watch {}: {e} (for many folders raise fs.inotify.max_user_watches, or use --poll MS)",
                    r.input.display()
                ))
            })?;
        }
        Ok(Watcher {
            _native: Some(Box::new(inner)),
            poller: None,
        })
    }
}

/// What polling compares: size, mtime to the nanosecond, inode (a file replaced by
/// a rename with the same size and mtime still differs).
type Snapshot = HashMap<PathBuf, (u64, Option<SystemTime>, u64)>;

fn snapshot(roots: &[Root]) -> Snapshot {
    use std::os::unix::fs::MetadataExt;
    let mut s = HashMap::new();
    for r in roots {
        for rel in scan::walk(r, &r.input) {
            let p = r.input.join(rel.as_str());
            if let Ok(m) = std::fs::metadata(&p) {
                s.insert(p, (m.len(), m.modified().ok(), m.ino()));
            }
        }
    }
    s
}

/// Walks the roots every `interval` and reports what differs from the last walk as
/// events (creations and changes as writes: polling never sees a close, so the
/// debouncer waits for the settle time).
fn poll_loop(roots: &[Root], interval: Duration, tx: &Sender<Msg>, stop: &AtomicBool) {
    use notify::event::{DataChange, RemoveKind};
    let mut prev = snapshot(roots);
    loop {
        let t0 = std::time::Instant::now();
        while t0.elapsed() < interval {
            if stop.load(Ordering::Relaxed) {
                return;
            }
            std::thread::sleep(
                (interval - t0.elapsed().min(interval)).min(Duration::from_millis(50)),
            );
        }
        let now = snapshot(roots);
        let mut events = Vec::new();
        for (p, v) in &now {
            match prev.get(p) {
                None => events.push(
                    notify::Event::new(EventKind::Create(CreateKind::File)).add_path(p.clone()),
                ),
                Some(old) if old != v => events.push(
                    notify::Event::new(EventKind::Modify(ModifyKind::Data(DataChange::Any)))
                        .add_path(p.clone()),
                ),
                Some(_) => {}
            }
        }
        for p in prev.keys().filter(|p| !now.contains_key(*p)) {
            events
                .push(notify::Event::new(EventKind::Remove(RemoveKind::File)).add_path(p.clone()));
        }
        prev = now;
        for e in events {
            if tx.send(Msg::Fs(Ok(e))).is_err() {
                return;
            }
        }
    }
}

/// What an event means for the daemon.
#[derive(Debug, Clone, PartialEq)]
pub enum Change {
    /// The queue overflowed (or the backend lost track): scan everything.
    Rescan,
    /// Content written to a path (a writer may still have it open).
    Written(PathBuf),
    /// A writer closed the path.
    Closed(PathBuf),
    /// Appeared, moved in, or metadata changed: look at it (a folder: scan it).
    Appeared(PathBuf),
    /// Disappeared (a folder: everything under it).
    Gone(PathBuf),
    /// Renamed away: moved out, or the first half of a move inside the tree.
    MovedAway(PathBuf),
    /// Moved inside the watched tree.
    Renamed(PathBuf, PathBuf),
}

/// The changes an event stands for.
pub fn changes(ev: &notify::Event) -> Vec<Change> {
    if ev.need_rescan() {
        return vec![Change::Rescan];
    }
    let each = |f: fn(PathBuf) -> Change| ev.paths.iter().cloned().map(f).collect();
    let exists_or_gone = || {
        ev.paths
            .iter()
            .map(|p| {
                if p.exists() {
                    Change::Appeared(p.clone())
                } else {
                    Change::Gone(p.clone())
                }
            })
            .collect()
    };
    match ev.kind {
        EventKind::Access(AccessKind::Close(AccessMode::Write)) => each(Change::Closed),
        EventKind::Access(_) => Vec::new(),
        EventKind::Create(CreateKind::Folder) => each(Change::Appeared),
        EventKind::Create(_) => each(Change::Written),
        EventKind::Modify(ModifyKind::Data(_)) | EventKind::Modify(ModifyKind::Any) => {
            each(Change::Written)
        }
        EventKind::Modify(ModifyKind::Metadata(_)) => each(Change::Appeared),
        EventKind::Modify(ModifyKind::Name(RenameMode::Both)) if ev.paths.len() == 2 => {
            vec![Change::Renamed(ev.paths[0].clone(), ev.paths[1].clone())]
        }
        EventKind::Modify(ModifyKind::Name(RenameMode::From)) => each(Change::MovedAway),
        EventKind::Modify(ModifyKind::Name(RenameMode::To)) => each(Change::Appeared),
        EventKind::Remove(_) => each(Change::Gone),
        _ => exists_or_gone(),
    }
}

/// Whether `p` is `dir` or lies inside it.
pub fn inside(p: &Path, dir: &Path) -> bool {
    p.starts_with(dir)
}

#[cfg(test)]
mod tests {
    use super::*;
    use notify::event::{Flag, RemoveKind};
    use notify::Event;

    #[test]
    fn events_map_to_changes() {
        let p = PathBuf::from("/r/a.obj");
        let q = PathBuf::from("/r/b.obj");
        let ev = |k| Event::new(k).add_path(p.clone());
        let cases = [
            (
                Event::new(EventKind::Other).set_flag(Flag::Rescan),
                vec![Change::Rescan],
            ),
            (
                ev(EventKind::Create(CreateKind::File)),
                vec![Change::Written(p.clone())],
            ),
            (
                ev(EventKind::Create(CreateKind::Folder)),
                vec![Change::Appeared(p.clone())],
            ),
            (
                ev(EventKind::Access(AccessKind::Close(AccessMode::Write))),
                vec![Change::Closed(p.clone())],
            ),
            (ev(EventKind::Access(AccessKind::Read)), vec![]),
            (
                ev(EventKind::Modify(ModifyKind::Name(RenameMode::From))),
                vec![Change::MovedAway(p.clone())],
            ),
            (
                ev(EventKind::Modify(ModifyKind::Name(RenameMode::To))),
                vec![Change::Appeared(p.clone())],
            ),
            (
                ev(EventKind::Modify(ModifyKind::Name(RenameMode::Both))).add_path(q.clone()),
                vec![Change::Renamed(p.clone(), q.clone())],
            ),
            (
                ev(EventKind::Remove(RemoveKind::File)),
                vec![Change::Gone(p.clone())],
            ),
            // Unknown kinds look at the file: this one does not exist.
            (ev(EventKind::Any), vec![Change::Gone(p.clone())]),
        ];
        for (e, want) in cases {
            assert_eq!(changes(&e), want, "{e:?}");
        }
    }
}
