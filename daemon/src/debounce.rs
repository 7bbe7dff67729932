//! Turns a stream of file events into "this file is ready": once per burst, and only
//! when the file has stopped changing.
//!
//! Pure logic on a caller-supplied clock (every call takes `now`), so it is tested
//! with made-up instants. Per key it keeps the time of the last event, the last seen
//! size and mtime ([`Stat`]) and whether a writer may still have the file open:
//!
//! - an event re-arms the key: it becomes due `quiet` after the event; a burst of
//!   events therefore comes out once, `quiet` after the last;
//! - when a key is due, its file is stat'ed again: if size or mtime moved since the
//!   last look, it is re-armed (still changing);
//! - a file written (`Written`) but not closed since (`Closed`, inotify's
//!   `IN_CLOSE_WRITE`) must also have kept its stat for `settle` since the last
//!   change; polling never sees a close, so every change it reports counts as
//!   written and needs `settle` of stability;
//! - a file renamed away waits at least `settle` (the rename's other half, which
//!   moves its outputs instead, may be reported late);
//! - otherwise the key is ready, and the caller decides from the file's existence
//!   whether to build or to remove outputs.

use std::collections::HashMap;
use std::hash::Hash;
use std::time::{Duration, Instant, SystemTime};

/// What is compared to see whether a file still changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Stat {
    /// Size in bytes.
    pub len: u64,
    /// Modification time.
    pub mtime: Option<SystemTime>,
}

impl Stat {
    /// The stat of a path (following symlinks), `None` when it does not exist.
    pub fn of(path: &std::path::Path) -> Option<Stat> {
        let m = std::fs::metadata(path).ok()?;
        Some(Stat {
            len: m.len(),
            mtime: m.modified().ok(),
        })
    }
}

/// The kind of an event, as the debouncer needs it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Touch {
    /// Content written; the writer may still hold the file open.
    Written,
    /// The writer closed the file.
    Closed,
    /// Appeared, renamed, metadata changed, or disappeared: no writer known.
    Changed,
    /// Renamed away: waits at least the settle time, because the other half of the
    /// rename (where it went, if inside the tree) may be reported late.
    MovedAway,
}

#[derive(Debug, Clone)]
struct Entry {
    due: Instant,
    last_change: Instant,
    stat: Option<Stat>,
    open: bool,
}

/// The debouncer.
#[derive(Debug, Clone)]
pub struct Debouncer<K> {
    quiet: Duration,
    settle: Duration,
    entries: HashMap<K, Entry>,
}

impl<K: Clone + Eq + Hash + Ord> Debouncer<K> {
    /// `quiet`: time after the last event; `settle`: stability required of a file
    /// still open for writing.
    pub fn new(quiet: Duration, settle: Duration) -> Self {
        Debouncer {
            quiet,
            settle,
            entries: HashMap::new(),
        }
    }

    /// Records an event on `key` at `now`; `stat` is the file's stat right now.
    pub fn event(&mut self, now: Instant, key: K, touch: Touch, stat: Option<Stat>) {
        let e = self.entries.entry(key).or_insert(Entry {
            due: now,
            last_change: now,
            stat,
            open: false,
        });
        e.due = now + self.quiet;
        e.last_change = now;
        e.stat = stat;
        match touch {
            Touch::Written => e.open = true,
            Touch::Closed => e.open = false,
            Touch::Changed => {
                if stat.is_none() {
                    e.open = false;
                }
            }
            Touch::MovedAway => {
                e.open = false;
                e.due = now + self.quiet.max(self.settle);
            }
        }
    }

    /// Forgets `key` (its events were accounted for otherwise, e.g. a rename).
    pub fn cancel(&mut self, key: &K) {
        self.entries.remove(key);
    }

    /// Whether `key` waits.
    pub fn contains(&self, key: &K) -> bool {
        self.entries.contains_key(key)
    }

    /// Keys waiting.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether none waits.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The earliest time a key may become ready.
    pub fn next_due(&self) -> Option<Instant> {
        self.entries.values().map(|e| e.due).min()
    }

    /// The keys ready at `now`, sorted; `stat` looks at a key's file now.
    pub fn ready(&mut self, now: Instant, mut stat: impl FnMut(&K) -> Option<Stat>) -> Vec<K> {
        let mut due: Vec<K> = self
            .entries
            .iter()
            .filter(|(_, e)| e.due <= now)
            .map(|(k, _)| k.clone())
            .collect();
        due.sort();
        let mut out = Vec::new();
        for k in due {
            let s = stat(&k);
            let e = self.entries.get_mut(&k).expect("due keys are present");
            if s != e.stat {
                e.stat = s;
                e.last_change = now;
                e.due = now + self.quiet;
                continue;
            }
            if e.open && s.is_some() && now < e.last_change + self.settle {
                e.due = e.last_change + self.settle;
                continue;
            }
            self.entries.remove(&k);
            out.push(k);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A step of a scenario: at `t` ms, either an event on a file (with the file's
    /// size then) or a look at what is ready (with each file's size then).
    enum Step {
        Ev(u64, &'static str, Touch, Option<u64>),
        Ready(
            u64,
            &'static [(&'static str, Option<u64>)],
            &'static [&'static str],
        ),
    }
    use Step::*;
    use Touch::*;

    fn run(steps: &[Step]) {
        let t0 = Instant::now();
        let at = |ms: u64| t0 + Duration::from_millis(ms);
        let st = |len: Option<u64>| {
            len.map(|len| Stat {
                len,
                mtime: Some(SystemTime::UNIX_EPOCH + Duration::from_secs(len)),
            })
        };
        let mut d = Debouncer::new(Duration::from_millis(300), Duration::from_millis(1000));
        for (i, s) in steps.iter().enumerate() {
            match s {
                Ev(t, k, touch, len) => d.event(at(*t), *k, *touch, st(*len)),
                Ready(t, files, want) => {
                    let got = d.ready(at(*t), |k| {
                        st(files.iter().find(|(f, _)| f == k).and_then(|(_, l)| *l))
                    });
                    assert_eq!(&got, want, "step {i} at {t} ms");
                }
            }
        }
    }

    #[test]
    fn scenarios() {
        // One save: ready after the quiet time, not before.
        run(&[
            Ev(0, "a", Closed, Some(10)),
            Ready(299, &[("a", Some(10))], &[]),
            Ready(300, &[("a", Some(10))], &["a"]),
            Ready(900, &[("a", Some(10))], &[]),
        ]);
        // A burst of 200 writes: one ready, 300 ms after the last.
        let mut steps: Vec<Step> = (0..200)
            .map(|i| Ev(i * 5, "a", Closed, Some(100 + i)))
            .collect();
        steps.push(Ready(1200, &[("a", Some(299))], &[]));
        steps.push(Ready(1295, &[("a", Some(299))], &["a"]));
        run(&steps);
        // Still open for writing: waits for the settle time even when quiet…
        run(&[
            Ev(0, "a", Written, Some(10)),
            Ready(300, &[("a", Some(10))], &[]),
            Ready(999, &[("a", Some(10))], &[]),
            Ready(1000, &[("a", Some(10))], &["a"]),
        ]);
        // …and the close ends the wait.
        run(&[
            Ev(0, "a", Written, Some(10)),
            Ev(100, "a", Closed, Some(20)),
            Ready(400, &[("a", Some(20))], &["a"]),
        ]);
        // Grows without events (a copy over a share): the stat check re-arms it.
        run(&[
            Ev(0, "a", Changed, Some(10)),
            Ready(300, &[("a", Some(50))], &[]),
            Ready(600, &[("a", Some(90))], &[]),
            Ready(900, &[("a", Some(90))], &["a"]),
        ]);
        // Deleted: ready (the caller removes outputs), no settle wait.
        run(&[
            Ev(0, "a", Written, Some(10)),
            Ev(50, "a", Changed, None),
            Ready(350, &[("a", None)], &["a"]),
        ]);
        // Renamed away: held for the settle time, in case its destination comes late.
        run(&[
            Ev(0, "a", MovedAway, None),
            Ready(300, &[("a", None)], &[]),
            Ready(1000, &[("a", None)], &["a"]),
        ]);
        // Editor save: temp written, renamed over: the target is ready once.
        run(&[
            Ev(0, "a", Changed, None),
            Ev(1, "a", Changed, Some(30)),
            Ready(301, &[("a", Some(30))], &["a"]),
            Ready(2000, &[("a", Some(30))], &[]),
        ]);
        // Two files are independent; ready keys come sorted.
        run(&[
            Ev(0, "b", Closed, Some(1)),
            Ev(10, "a", Closed, Some(1)),
            Ev(200, "c", Closed, Some(1)),
            Ready(
                310,
                &[("a", Some(1)), ("b", Some(1)), ("c", Some(1))],
                &["a", "b"],
            ),
            Ready(
                500,
                &[("a", Some(1)), ("b", Some(1)), ("c", Some(1))],
                &["c"],
            ),
        ]);
    }

    #[test]
    fn next_due_and_cancel() {
        let t0 = Instant::now();
        let mut d = Debouncer::new(Duration::from_millis(300), Duration::from_millis(1000));
        assert_eq!(d.next_due(), None);
        d.event(t0, 1, Touch::Closed, None);
        d.event(t0 + Duration::from_millis(100), 2, Touch::Closed, None);
        assert_eq!(d.next_due(), Some(t0 + Duration::from_millis(300)));
        d.cancel(&1);
        assert_eq!(d.next_due(), Some(t0 + Duration::from_millis(400)));
        assert!(!d.contains(&1) && d.contains(&2) && d.len() == 1);
    }
}
