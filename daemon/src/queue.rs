//! The job queue: at most one pending job per source.
//!
//! Pure bookkeeping, no threads. A source is idle, queued (with one action), running,
//! or running with one action queued behind it. A newer submission replaces the
//! queued action (keeping its place in line); a submission while the source runs
//! queues exactly one more, which goes to the back of the line when the running job
//! finishes. The line holds each queued source once, so its size is bounded by the
//! number of sources.

use std::collections::{HashMap, VecDeque};
use std::hash::Hash;

/// What a job does to a source.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// Bring its outputs up to date (a cheap check when they are).
    Build,
    /// Remove its outputs (it was deleted).
    Remove,
}

/// Where a source stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    /// Waiting in line.
    Queued(Action),
    /// A job runs.
    Running,
    /// A job runs and another waits for it.
    RunningThen(Action),
}

/// The queue.
#[derive(Debug, Clone)]
pub struct JobQueue<K> {
    slots: HashMap<K, Slot>,
    line: VecDeque<K>,
    running: usize,
}

impl<K: Clone + Eq + Hash> Default for JobQueue<K> {
    fn default() -> Self {
        JobQueue {
            slots: HashMap::new(),
            line: VecDeque::new(),
            running: 0,
        }
    }
}

impl<K: Clone + Eq + Hash> JobQueue<K> {
    /// An empty queue.
    pub fn new() -> Self {
        Self::default()
    }

    /// Asks for `action` on `key`.
    pub fn submit(&mut self, key: K, action: Action) {
        match self.slots.get_mut(&key) {
            None => {
                self.slots.insert(key.clone(), Slot::Queued(action));
                self.line.push_back(key);
            }
            Some(Slot::Queued(a)) => *a = action,
            Some(s @ (Slot::Running | Slot::RunningThen(_))) => *s = Slot::RunningThen(action),
        }
    }

    /// The next job to run; its source is running from now on.
    pub fn take(&mut self) -> Option<(K, Action)> {
        while let Some(k) = self.line.pop_front() {
            if let Some(Slot::Queued(a)) = self.slots.get(&k).copied() {
                self.slots.insert(k.clone(), Slot::Running);
                self.running += 1;
                return Some((k, a));
            }
        }
        None
    }

    /// The job on `key` finished; a job queued behind it goes to the back of the line.
    pub fn finish(&mut self, key: &K) {
        match self.slots.get(key).copied() {
            Some(Slot::Running) => {
                self.slots.remove(key);
                self.running -= 1;
            }
            Some(Slot::RunningThen(a)) => {
                self.slots.insert(key.clone(), Slot::Queued(a));
                self.line.push_back(key.clone());
                self.running -= 1;
            }
            _ => {}
        }
    }

    /// Drops every queued job (not the running ones); returns their keys.
    pub fn clear_queued(&mut self) -> Vec<K> {
        self.line.clear();
        let mut dropped = Vec::new();
        self.slots.retain(|k, s| match s {
            Slot::Queued(_) => {
                dropped.push(k.clone());
                false
            }
            Slot::RunningThen(_) => {
                *s = Slot::Running;
                true
            }
            Slot::Running => true,
        });
        dropped
    }

    /// The slot of `key` (`None`: idle).
    pub fn slot(&self, key: &K) -> Option<Slot> {
        self.slots.get(key).copied()
    }

    /// Jobs running.
    pub fn running(&self) -> usize {
        self.running
    }

    /// Jobs waiting in line.
    pub fn queued(&self) -> usize {
        self.line.len()
    }

    /// Whether nothing runs or waits.
    pub fn is_idle(&self) -> bool {
        self.slots.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Action::*;

    /// One operation of a scenario and what it must give.
    enum Op {
        Submit(&'static str, Action),
        Take(Option<(&'static str, Action)>),
        Finish(&'static str),
        Expect(&'static str, Option<Slot>),
        Clear(&'static [&'static str]),
    }
    use Op::*;

    fn run(ops: &[Op]) {
        let mut q = JobQueue::new();
        for (i, op) in ops.iter().enumerate() {
            match op {
                Submit(k, a) => q.submit(*k, *a),
                Take(want) => assert_eq!(q.take(), *want, "op {i}"),
                Finish(k) => q.finish(k),
                Expect(k, s) => assert_eq!(q.slot(k), *s, "op {i}"),
                Clear(want) => {
                    let mut got = q.clear_queued();
                    got.sort();
                    assert_eq!(&got, want, "op {i}");
                }
            }
        }
    }

    #[test]
    fn scenarios() {
        // Repeated submissions while queued: one job, the newest action.
        run(&[
            Submit("a", Build),
            Submit("a", Build),
            Submit("a", Remove),
            Take(Some(("a", Remove))),
            Take(None),
        ]);
        // A replaced job keeps its place in line.
        run(&[
            Submit("a", Build),
            Submit("b", Build),
            Submit("a", Remove),
            Take(Some(("a", Remove))),
            Take(Some(("b", Build))),
        ]);
        // Changes during a running build queue exactly one more, after it finishes.
        run(&[
            Submit("a", Build),
            Take(Some(("a", Build))),
            Submit("a", Build),
            Submit("a", Build),
            Submit("a", Build),
            Expect("a", Some(Slot::RunningThen(Build))),
            Take(None),
            Finish("a"),
            Expect("a", Some(Slot::Queued(Build))),
            Take(Some(("a", Build))),
            Take(None),
            Finish("a"),
            Expect("a", None),
        ]);
        // The job queued behind a running one goes to the back of the line.
        run(&[
            Submit("a", Build),
            Take(Some(("a", Build))),
            Submit("b", Build),
            Submit("a", Remove),
            Finish("a"),
            Take(Some(("b", Build))),
            Take(Some(("a", Remove))),
        ]);
        // Shutdown drops what waits, keeps what runs.
        run(&[
            Submit("a", Build),
            Submit("b", Build),
            Take(Some(("a", Build))),
            Submit("a", Build),
            Submit("c", Remove),
            Clear(&["b", "c"]),
            Expect("a", Some(Slot::Running)),
            Take(None),
            Finish("a"),
            Expect("a", None),
        ]);
    }

    #[test]
    fn the_line_holds_each_source_once() {
        let mut q = JobQueue::new();
        for i in 0..10_000 {
            q.submit(i % 10, Build);
        }
        assert_eq!(q.queued(), 10);
        let _ = q.take();
        for _ in 0..1000 {
            q.submit(0, Build);
        }
        assert_eq!(q.queued(), 9);
        assert_eq!(q.running(), 1);
    }
}
