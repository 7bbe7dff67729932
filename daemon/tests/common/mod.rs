//! Shared pieces of the daemon's tests: a temporary asset tree with a config, the
//! daemon as a child process with its log in a file, and waits bounded by deadlines.
#![allow(dead_code)]

use densify::mesh::io::{to_bytes, Format};
use densify::mesh::shapes::icosphere;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// How long any wait may take before the test fails.
pub const DEADLINE: Duration = Duration::from_secs(120);

/// An OBJ icosphere of `level` (20·4^level faces); `variant` changes the radius, so
/// different variants have different bytes.
pub fn sphere(level: u32, variant: u32) -> Vec<u8> {
    let m = icosphere(level, 1.0 + f64::from(variant) * 1e-3);
    to_bytes(&m, Format::Obj).unwrap()
}

/// "sha256:…" of bytes, as manifests record it.
pub fn hash(bytes: &[u8]) -> String {
    densify::lod::manifest::content_hash(bytes)
}

/// A folder with `assets/`, `outside/` and `densify.toml`.
pub struct Tree {
    pub dir: tempfile::TempDir,
}

/// Settings that keep builds of tiny meshes quick.
pub const FAST: &str =
    "[daemon]\ndebounce_ms = 100\nsettle_ms = 600\nworkers = 1\n[lod]\nmetro_samples = 2000\n";

impl Tree {
    /// A tree whose config is `[[root]] input = "assets"` plus `extra`.
    pub fn new(extra: &str) -> Tree {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(dir.path().join("assets")).unwrap();
        std::fs::create_dir_all(dir.path().join("outside")).unwrap();
        let t = Tree { dir };
        t.config(&format!("[[root]]\ninput = \"assets\"\n{extra}"));
        t
    }

    pub fn path(&self) -> &Path {
        self.dir.path()
    }

    pub fn config(&self, text: &str) {
        std::fs::write(self.path().join("densify.toml"), text).unwrap();
    }

    pub fn config_path(&self) -> PathBuf {
        self.path().join("densify.toml")
    }

    pub fn asset(&self, rel: &str) -> PathBuf {
        self.path().join("assets").join(rel)
    }

    pub fn out(&self, rel: &str) -> PathBuf {
        self.path().join("assets.lods").join(rel)
    }

    /// Writes an asset in one go (parents created).
    pub fn write(&self, rel: &str, bytes: &[u8]) {
        let p = self.asset(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, bytes).unwrap();
    }

    /// The manifest of the set of `rel` (`props/chair.obj` → `props/chair/chair.lod.json`).
    pub fn manifest(&self, rel: &str) -> Option<serde_json::Value> {
        let p = Path::new(rel);
        let stem = p.file_stem().unwrap().to_str().unwrap();
        let dir = p.with_extension("");
        let bytes = std::fs::read(
            self.out(dir.to_str().unwrap())
                .join(format!("{stem}.lod.json")),
        )
        .ok()?;
        serde_json::from_slice(&bytes).ok()
    }

    /// Whether the set of `rel` records `bytes` as its source.
    pub fn built_from(&self, rel: &str, bytes: &[u8]) -> bool {
        self.manifest(rel)
            .is_some_and(|m| m["input"]["content_hash"] == hash(bytes).as_str())
    }

    /// `densifyd ARGS --config densify.toml`, run to the end.
    pub fn run(&self, args: &[&str]) -> Output {
        Command::new(env!("CARGO_BIN_EXE_densifyd"))
            .args(args)
            .arg("--config")
            .arg(self.config_path())
            .current_dir(self.path())
            .env("RUST_LOG", "info")
            .output()
            .unwrap()
    }

    /// `densifyd status --json`.
    pub fn status(&self) -> serde_json::Value {
        let o = self.run(&["status", "--json"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    }

    /// The state of one source in the status (`None`: not listed).
    pub fn state(&self, rel: &str) -> Option<String> {
        let want = format!("assets/{rel}");
        self.status()["sources"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| s["path"] == want.as_str())
            .map(|s| s["state"].as_str().unwrap().to_string())
    }

    /// Starts the watching daemon.
    pub fn start(&self, args: &[&str]) -> Daemon {
        let log = self.path().join(format!("daemon-{}.log", unique()));
        let child = Command::new(env!("CARGO_BIN_EXE_densifyd"))
            .args(args)
            .arg("--config")
            .arg(self.config_path())
            .current_dir(self.path())
            .env("RUST_LOG", "info")
            .stdout(Stdio::null())
            .stderr(std::fs::File::create(&log).unwrap())
            .spawn()
            .unwrap();
        let d = Daemon { child, log };
        // Ready once it has written its first status.
        let status = self.out(".densifyd/status.json");
        wait_until("the daemon's first status", || {
            d.log().contains("scanned") && status.exists()
        });
        d
    }
}

fn unique() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static N: AtomicU64 = AtomicU64::new(0);
    N.fetch_add(1, Ordering::Relaxed)
}

/// A running daemon; killed when dropped.
pub struct Daemon {
    pub child: Child,
    pub log: PathBuf,
}

impl Daemon {
    pub fn log(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
    }

    /// How often the log says `assets/REL` was built.
    pub fn builds(&self, rel: &str) -> usize {
        let needle = format!("assets/{rel}: built in");
        self.log().matches(&needle).count()
    }

    /// Sends a signal.
    pub fn signal(&self, sig: &str) {
        let ok = Command::new("kill")
            .args([&format!("-{sig}"), &self.child.id().to_string()])
            .status()
            .unwrap()
            .success();
        assert!(ok);
    }

    /// SIGTERM, then the exit code.
    pub fn stop(mut self) -> Option<i32> {
        self.signal("TERM");
        let t0 = Instant::now();
        loop {
            if let Some(s) = self.child.try_wait().unwrap() {
                return s.code();
            }
            assert!(
                t0.elapsed() < DEADLINE,
                "daemon did not stop:\n{}",
                self.log()
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Peak resident memory (VmHWM) in KiB.
    pub fn peak_rss_kib(&self) -> u64 {
        let s = std::fs::read_to_string(format!("/proc/{}/status", self.child.id())).unwrap();
        s.lines()
            .find_map(|l| l.strip_prefix("VmHWM:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
            .unwrap()
    }
}

impl Drop for Daemon {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Polls `f` every 20 ms until it holds; fails the test at [`DEADLINE`].
pub fn wait_until(what: &str, mut f: impl FnMut() -> bool) {
    let t0 = Instant::now();
    while !f() {
        assert!(t0.elapsed() < DEADLINE, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(20));
    }
}
