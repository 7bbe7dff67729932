//! The daemon's loop: one thread owns all state (debouncer, queue, status, known
//! sources) and reacts to messages: file events, signals and finished jobs. Builds
//! run on a fixed pool of worker threads; the loop hands a job to the pool only when
//! a worker is free, so the pool's channel never holds more than the pool size.
//!
//! Start-up reconciles (every source is checked, stale ones rebuilt, outputs of
//! sources deleted meanwhile removed); the watch mode then follows events, the
//! `--once` mode stops when the queue is empty.

use crate::build::{self, Context, Outcome};
use crate::config::{Config, OnDelete};
use crate::debounce::{Debouncer, Stat, Touch};
use crate::error::{Fatal, JobError};
use crate::lock::{Holder, RootLock, STATE_DIR};
use crate::paths::RelPath;
use crate::queue::{Action, JobQueue};
use crate::scan;
use crate::status::{self, SourceStatus, State, StatusFile};
use crate::watch::{self, Change, Watcher};
use crate::Msg;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::sync::atomic::Ordering;
use std::sync::mpsc::{self, Receiver, Sender};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// A source: root index and path relative to the root.
pub type Key = (usize, RelPath);

/// `--shard K/N`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This worker, 0-based.
    pub k: u64,
    /// Workers.
    pub n: u64,
}

impl Shard {
    /// Parses `K/N` with `0 <= K < N`.
    pub fn parse(s: &str) -> Result<Shard, String> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| format!("--shard {s:?}: expected K/N, e.g. 0/4"))?;
        let k: u64 = k
            .trim()
            .parse()
            .map_err(|_| format!("--shard {s:?}: K is not a number"))?;
        let n: u64 = n
            .trim()
            .parse()
            .map_err(|_| format!("--shard {s:?}: N is not a number"))?;
        if n == 0 || k >= n {
            return Err(format!("--shard {s:?}: need 0 <= K < N"));
        }
        Ok(Shard { k, n })
    }

    /// Whether this shard builds `rel`.
    pub fn owns(&self, rel: &RelPath) -> bool {
        rel.stable_hash() % self.n == self.k
    }
}

/// How to run.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// Poll every this often instead of native events.
    pub poll: Option<Duration>,
    /// Reconcile and exit.
    pub once: bool,
    /// With `once`: only this share of the sources.
    pub shard: Option<Shard>,
}

/// What a `--once` run did (a watching daemon keeps no record: it would grow).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Report {
    /// Sources built.
    pub built: Vec<String>,
    /// Sources found up to date (or only renamed in their manifest).
    pub up_to_date: usize,
    /// Outputs removed for deleted sources.
    pub removed: Vec<String>,
    /// Failures.
    pub failed: Vec<JobError>,
    /// Stopped by a signal before the end.
    pub interrupted: bool,
}

struct Job {
    generation: u64,
    key: Key,
    action: Action,
    ctx: Arc<Context>,
}

/// The worker pool.
struct Pool {
    tx: Option<Sender<Job>>,
    handles: Vec<std::thread::JoinHandle<()>>,
}

impl Pool {
    fn new(workers: usize, done: Sender<Msg>) -> Pool {
        let (tx, rx) = mpsc::channel::<Job>();
        let rx = Arc::new(Mutex::new(rx));
        let handles = (0..workers)
            .map(|i| {
                let rx = Arc::clone(&rx);
                let done = done.clone();
                std::thread::Builder::new()
                    .name(format!("densifyd-worker-{i}"))
                    .spawn(move || loop {
                        let job = match rx.lock().unwrap_or_else(|p| p.into_inner()).recv() {
                            Ok(j) => j,
                            Err(_) => return,
                        };
                        let result = run_job(&job);
                        let _ = done.send(Msg::Done {
                            generation: job.generation,
                            key: job.key,
                            result,
                        });
                    })
                    .expect("worker thread starts")
            })
            .collect();
        Pool {
            tx: Some(tx),
            handles,
        }
    }

    fn send(&self, job: Job) {
        if let Some(tx) = &self.tx {
            let _ = tx.send(job);
        }
    }
}

impl Drop for Pool {
    fn drop(&mut self) {
        self.tx = None;
        for h in self.handles.drain(..) {
            let _ = h.join();
        }
    }
}

fn run_job(job: &Job) -> Result<Outcome, JobError> {
    let root = &job.ctx.config.roots[job.key.0];
    let rel = &job.key.1;
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| match job.action {
        Action::Build => build::build(&job.ctx, root, rel),
        Action::Remove => build::remove(root, rel),
    }));
    r.unwrap_or_else(|_| {
        Err(JobError {
            path: root.display(rel),
            reason: "internal error (panic) while building; see the log".into(),
        })
    })
}

/// The daemon's state, owned by the loop thread.
struct Daemon {
    opts: Options,
    holder: Holder,
    ctx: Arc<Context>,
    generation: u64,
    locks: Vec<RootLock>,
    watcher: Option<Watcher>,
    deb: Debouncer<Key>,
    queue: JobQueue<Key>,
    /// Jobs of an earlier config still running.
    stale_running: usize,
    workers: usize,
    states: BTreeMap<Key, SourceStatus>,
    known: BTreeSet<Key>,
    dirty: bool,
    last_flush: Instant,
    stopping: bool,
    tx: Sender<Msg>,
    report: Report,
}

const FLUSH_EVERY: Duration = Duration::from_millis(200);

/// Runs the daemon (or one reconciliation with `opts.once`) on the config at
/// `config_path` until a signal stops it. Signals are installed here.
pub fn run(config_path: &Path, opts: Options) -> Result<Report, Fatal> {
    let config = Config::load(config_path)?;
    let (tx, rx) = mpsc::channel();
    crate::signals::forward(tx.clone())?;
    run_with(config_path, config, opts, tx, rx)
}

/// [`run`] with a loaded config and the channel signals arrive on.
pub fn run_with(
    config_path: &Path,
    config: Config,
    opts: Options,
    tx: Sender<Msg>,
    rx: Receiver<Msg>,
) -> Result<Report, Fatal> {
    let mode = match (opts.once, opts.shard) {
        (false, _) => "watch".to_string(),
        (true, None) => "once".to_string(),
        (true, Some(s)) => format!("shard {}/{}", s.k, s.n),
    };
    let holder = Holder::me(&mode);
    let locks = lock_roots(&config, &holder, opts.shard.is_some(), &[])?;
    let workers = config.daemon.worker_count();
    let poll = opts
        .poll
        .or(config.daemon.poll_ms.map(Duration::from_millis));
    let watcher = if opts.once {
        None
    } else {
        Some(Watcher::start(&config.roots, poll, tx.clone())?)
    };
    log::info!(
        "densifyd {} ({mode}): {} root(s), {workers} worker(s), {}",
        env!("CARGO_PKG_VERSION"),
        config.roots.len(),
        match (opts.once, poll) {
            (true, _) => "no watching".to_string(),
            (false, Some(p)) => format!("polling every {} ms", p.as_millis()),
            (false, None) => "native events".to_string(),
        }
    );
    let mut d = Daemon {
        deb: Debouncer::new(config.daemon.debounce(), config.daemon.settle()),
        ctx: Arc::new(Context::new(config)),
        opts: Options { poll, ..opts },
        holder,
        generation: 0,
        locks,
        watcher,
        queue: JobQueue::new(),
        stale_running: 0,
        workers,
        states: BTreeMap::new(),
        known: BTreeSet::new(),
        dirty: true,
        last_flush: Instant::now(),
        stopping: false,
        tx: tx.clone(),
        report: Report::default(),
    };
    let pool = Pool::new(workers, tx);
    d.reconcile();
    d.main_loop(config_path, &rx, &pool);
    drop(pool);
    d.flush();
    Ok(d.report)
}

/// Locks every output root (created if missing); `held` are locks to reuse.
fn lock_roots(
    config: &Config,
    holder: &Holder,
    shared: bool,
    held: &[RootLock],
) -> Result<Vec<RootLock>, Fatal> {
    let mut locks = Vec::new();
    for r in &config.roots {
        std::fs::create_dir_all(&r.output).map_err(|e| {
            Fatal::Env(format!(
                "cannot create output root {}: {e}",
                r.output.display()
            ))
        })?;
        if held.iter().any(|l| l.root == r.output) {
            continue;
        }
        locks.push(RootLock::acquire(&r.output, holder, shared)?);
    }
    Ok(locks)
}

impl Daemon {
    fn main_loop(&mut self, config_path: &Path, rx: &Receiver<Msg>, pool: &Pool) {
        loop {
            self.dispatch(pool);
            if self.finished() {
                break;
            }
            let now = Instant::now();
            let mut wake = now + Duration::from_secs(1);
            if let Some(t) = self.deb.next_due() {
                wake = wake.min(t);
            }
            if self.dirty {
                wake = wake.min(self.last_flush + FLUSH_EVERY);
            }
            let msg = rx.recv_timeout(wake.saturating_duration_since(now));
            match msg {
                Ok(m) => {
                    self.handle(m, config_path);
                    // Take whatever else is waiting before looking at deadlines.
                    while let Ok(m) = rx.try_recv() {
                        self.handle(m, config_path);
                    }
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {}
                Err(mpsc::RecvTimeoutError::Disconnected) => self.stop("channel closed"),
            }
            self.collect_ready();
            if self.dirty && self.last_flush.elapsed() >= FLUSH_EVERY {
                self.flush();
            }
        }
    }

    fn finished(&self) -> bool {
        let idle = self.queue.running() == 0 && self.stale_running == 0;
        if self.stopping {
            return idle;
        }
        self.opts.once && idle && self.queue.is_idle() && self.deb.is_empty()
    }

    fn handle(&mut self, m: Msg, config_path: &Path) {
        match m {
            Msg::Fs(Ok(ev)) => {
                for c in watch::changes(&ev) {
                    self.change(c);
                }
            }
            Msg::Fs(Err(e)) => {
                log::warn!("watcher: {e}; rescanning");
                self.rescan();
            }
            Msg::Signal(s) if s == signal_hook::consts::SIGHUP => self.reload(config_path),
            Msg::Signal(s) => self.stop(&format!("signal {s}")),
            Msg::Done {
                generation,
                key,
                result,
            } => self.done(generation, key, result),
        }
    }

    fn stop(&mut self, why: &str) {
        if self.stopping {
            return;
        }
        log::info!("{why}: stopping (running builds are abandoned, nothing partial is written)");
        self.stopping = true;
        self.ctx.cancel.store(true, Ordering::Relaxed);
        self.queue.clear_queued();
        self.watcher = None;
        if self.opts.once {
            self.report.interrupted = true;
        }
    }

    fn set_state(&mut self, key: &Key, state: State, reason: Option<String>) {
        let path = self.ctx.config.roots[key.0].display(&key.1);
        self.states.insert(
            key.clone(),
            SourceStatus {
                path,
                state,
                reason,
            },
        );
        self.dirty = true;
    }

    /// Queues a check of every source, and removal of outputs whose source is gone.
    fn reconcile(&mut self) {
        let t0 = Instant::now();
        let roots = self.ctx.config.roots.clone();
        let mut found = 0;
        for root in &roots {
            for rel in scan::walk(root, &root.input) {
                if self.opts.shard.is_some_and(|s| !s.owns(&rel)) {
                    continue;
                }
                found += 1;
                let key = (root.index, rel);
                self.known.insert(key.clone());
                self.submit(key, Action::Build);
            }
            if self.opts.shard.is_none() && root.on_delete == OnDelete::Remove {
                for rel in self.orphans(root.index) {
                    log::info!("{}: source gone, removing its outputs", root.display(&rel));
                    self.submit((root.index, rel), Action::Remove);
                }
            }
        }
        log::info!(
            "scanned {found} source(s) in {:.3} s",
            t0.elapsed().as_secs_f64()
        );
    }

    /// Sets in an output root whose source is not known (deleted while no daemon ran).
    fn orphans(&self, index: usize) -> Vec<RelPath> {
        let root = &self.ctx.config.roots[index];
        let mut out = Vec::new();
        let walker = walkdir::WalkDir::new(&root.output)
            .into_iter()
            .filter_entry(|e| e.file_name() != STATE_DIR);
        for e in walker.flatten() {
            let name = e.file_name().to_string_lossy();
            if !e.file_type().is_file() || !name.ends_with(".lod.json") {
                continue;
            }
            let Some(m) = build::read_manifest(e.path()) else {
                continue;
            };
            let Ok(rel) = Path::new(&m.input.name).strip_prefix(&root.input_name) else {
                continue;
            };
            let Some(rel) = RelPath::from_path(rel) else {
                continue;
            };
            // Only a set this source would have written, where it would have written it.
            let expected = root.output.join(rel.output_rel().as_str());
            if e.path().parent() != Some(expected.as_path())
                || build::manifest_path(&expected, &rel) != e.path()
            {
                continue;
            }
            if !self.known.contains(&(index, rel.clone()))
                && !root.input.join(rel.as_str()).exists()
            {
                out.push(rel);
            }
        }
        out
    }

    fn rescan(&mut self) {
        let roots = self.ctx.config.roots.clone();
        for root in &roots {
            let now: BTreeSet<RelPath> = scan::walk(root, &root.input).into_iter().collect();
            let gone: Vec<Key> = self
                .known
                .iter()
                .filter(|k| k.0 == root.index && !now.contains(&k.1))
                .cloned()
                .collect();
            for k in gone {
                self.deb.event(Instant::now(), k, Touch::Changed, None);
            }
            for rel in now {
                let key = (root.index, rel);
                self.known.insert(key.clone());
                self.submit(key, Action::Build);
            }
        }
    }

    fn submit(&mut self, key: Key, action: Action) {
        self.queue.submit(key.clone(), action);
        let reason = (action == Action::Remove).then(|| "remove".to_string());
        if self.queue.slot(&key) == Some(crate::queue::Slot::Queued(action)) {
            self.set_state(&key, State::Queued, reason);
        }
    }

    fn root_of(&self, p: &Path) -> Option<usize> {
        self.ctx
            .config
            .roots
            .iter()
            .find(|r| watch::inside(p, &r.input))
            .map(|r| r.index)
    }

    fn event(&mut self, key: Key, touch: Touch, stat: Option<Stat>) {
        // Queued from the first event on (a build in progress stays shown as building).
        if !matches!(
            self.states.get(&key).map(|s| s.state),
            Some(State::Building | State::Queued)
        ) {
            self.set_state(&key, State::Queued, None);
        }
        self.deb.event(Instant::now(), key, touch, stat);
    }

    fn change(&mut self, c: Change) {
        if self.stopping {
            return;
        }
        match c {
            Change::Rescan => {
                log::warn!("event queue overflowed; rescanning");
                self.rescan();
            }
            Change::Written(p) => self.touch(&p, Touch::Written),
            Change::Closed(p) => self.touch(&p, Touch::Closed),
            Change::Appeared(p) => self.touch(&p, Touch::Changed),
            Change::Gone(p) => self.gone(&p, Touch::Changed),
            Change::MovedAway(p) => self.gone(&p, Touch::MovedAway),
            Change::Renamed(from, to) => self.renamed(&from, &to),
        }
    }

    fn touch(&mut self, p: &Path, touch: Touch) {
        let Some(i) = self.root_of(p) else { return };
        let ctx = Arc::clone(&self.ctx);
        let root = &ctx.config.roots[i];
        if p.is_dir() {
            if std::fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_symlink())
                && !root.follow_symlinks
            {
                return;
            }
            if RelPath::under(&root.input, p).is_none_or(|r| root.descend(&r)) {
                let found = scan::walk(root, p);
                for rel in found {
                    let stat = Stat::of(&root.input.join(rel.as_str()));
                    self.event((i, rel), Touch::Changed, stat);
                }
            }
            return;
        }
        if let Some(rel) = scan::classify(root, p) {
            self.event((i, rel), touch, Stat::of(p));
        } else if let Some(rel) = scan::classify_gone(root, p) {
            // No longer a source we may read (e.g. replaced by a symlink out).
            let key = (i, rel);
            if self.known.contains(&key) {
                self.event(key, Touch::Changed, None);
            }
        }
    }

    fn gone(&mut self, p: &Path, touch: Touch) {
        let Some(i) = self.root_of(p) else { return };
        let ctx = Arc::clone(&self.ctx);
        let root = &ctx.config.roots[i];
        let Some(rel) = RelPath::under(&root.input, p) else {
            return;
        };
        let under: Vec<Key> = self
            .known
            .iter()
            .filter(|k| k.0 == i && k.1.starts_with(&rel))
            .cloned()
            .collect();
        let direct = scan::classify_gone(root, p).map(|r| (i, r));
        for k in under.into_iter().chain(direct) {
            self.event(k, touch, None);
        }
    }

    fn renamed(&mut self, from: &Path, to: &Path) {
        let (Some(a), Some(b)) = (self.root_of(from), self.root_of(to)) else {
            self.gone(from, Touch::Changed);
            self.touch(to, Touch::Changed);
            return;
        };
        if a == b && self.try_move(a, from, to) {
            return;
        }
        self.gone(from, Touch::Changed);
        self.touch(to, Touch::Changed);
    }

    /// Moves outputs along with a rename inside one root, when nothing is pending
    /// for the sources concerned. Returns whether it did.
    fn try_move(&mut self, i: usize, from: &Path, to: &Path) -> bool {
        let root = self.ctx.config.roots[i].clone();
        let (Some(rf), Some(rt)) = (
            RelPath::under(&root.input, from),
            RelPath::under(&root.input, to),
        ) else {
            return false;
        };
        let is_dir = to.is_dir();
        let affected: Vec<Key> = self
            .known
            .iter()
            .filter(|k| {
                k.0 == i
                    && (if is_dir {
                        k.1.starts_with(&rf)
                    } else {
                        k.1 == rf
                    })
            })
            .cloned()
            .collect();
        if affected.is_empty()
            || affected.iter().any(|k| self.queue.slot(k).is_some())
            || (!is_dir && scan::classify(&root, to).is_none())
            || (is_dir && !root.descend(&rt))
        {
            return false;
        }
        if !build::move_outputs(&root, &rf, &rt, is_dir) {
            return false;
        }
        log::info!(
            "{} moved to {}: outputs moved along",
            root.display(&rf),
            root.display(&rt)
        );
        for k in &affected {
            self.deb.cancel(k);
            self.known.remove(k);
            self.states.remove(k);
            self.dirty = true;
        }
        if is_dir {
            self.touch(to, Touch::Changed);
        } else {
            self.known.insert((i, rt.clone()));
            self.event((i, rt), Touch::Changed, Stat::of(to));
        }
        true
    }

    fn collect_ready(&mut self) {
        if self.deb.is_empty() {
            return;
        }
        let roots = self.ctx.config.roots.clone();
        let ready = self.deb.ready(Instant::now(), |k| {
            Stat::of(&roots[k.0].input.join(k.1.as_str()))
        });
        for key in ready {
            let root = &roots[key.0];
            let path = root.input.join(key.1.as_str());
            if scan::classify(root, &path).is_some() {
                self.known.insert(key.clone());
                self.submit(key, Action::Build);
            } else {
                let was_known = self.known.remove(&key);
                if was_known && root.on_delete == OnDelete::Remove {
                    self.submit(key, Action::Remove);
                } else {
                    self.states.remove(&key);
                    self.dirty = true;
                }
            }
        }
    }

    fn dispatch(&mut self, pool: &Pool) {
        if self.stopping {
            return;
        }
        while self.queue.running() + self.stale_running < self.workers {
            let Some((key, action)) = self.queue.take() else {
                break;
            };
            if action == Action::Build {
                self.set_state(&key, State::Building, None);
            }
            pool.send(Job {
                generation: self.generation,
                key,
                action,
                ctx: Arc::clone(&self.ctx),
            });
        }
    }

    fn done(&mut self, generation: u64, key: Key, result: Result<Outcome, JobError>) {
        if generation != self.generation {
            self.stale_running -= 1;
            return;
        }
        self.queue.finish(&key);
        let requeued = self.queue.slot(&key).is_some();
        let path = self.ctx.config.roots[key.0].display(&key.1);
        match result {
            Ok(Outcome::Built(s)) => {
                log::info!("{path}: built in {s:.2} s");
                if self.opts.once {
                    println!("built {path} ({s:.2} s)");
                    self.report.built.push(path);
                }
                if !requeued {
                    self.set_state(&key, State::UpToDate, None);
                }
            }
            Ok(Outcome::UpToDate | Outcome::Renamed) => {
                self.report.up_to_date += 1;
                if !requeued {
                    self.set_state(&key, State::UpToDate, None);
                }
            }
            Ok(Outcome::Removed) => {
                log::info!("{path}: outputs removed");
                if self.opts.once {
                    println!("removed {path}");
                    self.report.removed.push(path);
                }
                if !requeued {
                    self.states.remove(&key);
                    self.dirty = true;
                }
            }
            Ok(Outcome::Cancelled) => {
                self.set_state(&key, State::Queued, Some("abandoned at shutdown".into()));
            }
            Err(e) => {
                log::error!("{e}");
                if !requeued {
                    self.set_state(&key, State::Failed, Some(e.reason.clone()));
                }
                if self.opts.once {
                    println!("failed {e}");
                    self.report.failed.push(e);
                }
            }
        }
        if requeued {
            self.set_state(&key, State::Queued, None);
        }
    }

    fn reload(&mut self, config_path: &Path) {
        let new = match Config::load(config_path) {
            Ok(c) => c,
            Err(e) => {
                log::error!("reload: {e}; keeping the old config");
                return;
            }
        };
        let new_locks = match lock_roots(&new, &self.holder, self.opts.shard.is_some(), &self.locks)
        {
            Ok(l) => l,
            Err(e) => {
                log::error!("reload: {e}; keeping the old config");
                return;
            }
        };
        let poll = self
            .opts
            .poll
            .or(new.daemon.poll_ms.map(Duration::from_millis));
        let watcher = match Watcher::start(&new.roots, poll, self.tx.clone()) {
            Ok(w) => w,
            Err(e) => {
                log::error!("reload: {e}; keeping the old config");
                return;
            }
        };
        // Keep the locks of roots still configured, take the new ones.
        let mut locks: Vec<RootLock> = std::mem::take(&mut self.locks)
            .into_iter()
            .filter(|l| new.roots.iter().any(|r| r.output == l.root))
            .collect();
        locks.extend(new_locks);
        self.locks = locks;
        self.watcher = Some(watcher);
        // Builds under the old settings are abandoned; everything is checked again.
        self.ctx.cancel.store(true, Ordering::Relaxed);
        self.stale_running += self.queue.running();
        self.generation += 1;
        self.workers = new.daemon.worker_count();
        self.deb = Debouncer::new(new.daemon.debounce(), new.daemon.settle());
        self.queue = JobQueue::new();
        self.ctx = Arc::new(Context::new(new));
        self.states.clear();
        self.known.clear();
        log::info!("reloaded {}", config_path.display());
        self.reconcile();
    }

    fn flush(&mut self) {
        self.dirty = false;
        self.last_flush = Instant::now();
        let name = status::file_name(self.opts.shard.map(|s| (s.k, s.n)));
        for root in &self.ctx.config.roots {
            let sources: Vec<SourceStatus> = self
                .states
                .iter()
                .filter(|(k, _)| k.0 == root.index)
                .map(|(_, s)| s.clone())
                .collect();
            let file = StatusFile::new(self.holder.clone(), sources);
            if let Err(e) = file.write(&root.output, &name) {
                log::warn!("cannot write the status in {}: {e}", root.output.display());
            }
        }
    }
}
