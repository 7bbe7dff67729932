//! Benchmarks of densifyd, each against a peer measured in the same run:
//!
//! - `latency`: event-to-LOD latency for a 50 000-face file moved into a watched
//!   folder, with the default 300 ms debounce and with none; peer: the build alone
//!   (`build_folder`, what `densify lod` runs);
//! - `throughput`: `densifyd --once` over 200 meshes with 1 and 2 workers;
//! - `idle`: CPU and memory of the watching daemon over 10 000 up-to-date files,
//!   and its start-up scan (`--once` on the same tree); peer: reading and hashing
//!   every file in one thread.
//!
//! Run with `cargo run --release -p densifyd --example daemon_bench -- all` (builds
//! the `densifyd` binary first: `cargo build --release -p densifyd`).

use densify::lod::settings::{build_folder, LodSettings, SourceMesh};
use densify::mesh::io::{to_bytes, Format};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn densifyd() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let bin = exe.parent().unwrap().parent().unwrap().join("densifyd");
    assert!(
        bin.is_file(),
        "build it first: cargo build --release -p densifyd"
    );
    bin
}

/// An OBJ torus of n × m quads (2nm faces) with bumps, `variant` shifting them.
fn torus(n: u32, m: u32, variant: u32) -> Vec<u8> {
    let mut s = String::new();
    let b = 0.3 + variant as f32 * 1e-4;
    for i in 0..n {
        let u = i as f32 / n as f32 * std::f32::consts::TAU;
        for j in 0..m {
            let v = j as f32 / m as f32 * std::f32::consts::TAU;
            let rr = 0.6 * (1.0 + b * (3.0 * u).sin().powi(6) * v.cos());
            let (x, y, z) = (
                (2.0 + rr * v.cos()) * u.cos(),
                (2.0 + rr * v.cos()) * u.sin(),
                rr * v.sin(),
            );
            s.push_str(&format!("v {x} {y} {z}\n"));
        }
    }
    let id = |i: u32, j: u32| (i % n) * m + (j % m) + 1;
    for i in 0..n {
        for j in 0..m {
            s.push_str(&format!(
                "f {} {} {}\n",
                id(i, j),
                id(i + 1, j),
                id(i + 1, j + 1)
            ));
            s.push_str(&format!(
                "f {} {} {}\n",
                id(i, j),
                id(i + 1, j + 1),
                id(i, j + 1)
            ));
        }
    }
    s.into_bytes()
}

fn sphere(level: u32, variant: u32) -> Vec<u8> {
    let m = densify::mesh::shapes::icosphere(level, 1.0 + f64::from(variant) * 1e-4);
    to_bytes(&m, Format::Obj).unwrap()
}

struct Tree {
    dir: PathBuf,
}

impl Tree {
    fn new(name: &str, daemon: &str) -> Tree {
        let dir =
            std::env::temp_dir().join(format!("densifyd-bench-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("assets")).unwrap();
        std::fs::create_dir_all(dir.join("staging")).unwrap();
        std::fs::write(
            dir.join("densify.toml"),
            format!("[[root]]\ninput = \"assets\"\n[daemon]\n{daemon}\n"),
        )
        .unwrap();
        Tree { dir }
    }

    fn cmd(&self, args: &[&str]) -> Command {
        let mut c = Command::new(densifyd());
        c.args(args)
            .arg("--config")
            .arg(self.dir.join("densify.toml"))
            .env("RUST_LOG", "warn")
            .stdout(Stdio::null())
            .stderr(Stdio::null());
        c
    }

    /// The manifest's content hash and its build time (`timings.total`).
    fn manifest_hash(&self, rel_dir: &str, stem: &str) -> Option<(String, f64)> {
        let p = self
            .dir
            .join("assets.lods")
            .join(rel_dir)
            .join(format!("{stem}.lod.json"));
        let v: serde_json::Value = serde_json::from_slice(&std::fs::read(p).ok()?).ok()?;
        let total = v["timings"]["total"].as_f64()?;
        v["input"]["content_hash"]
            .as_str()
            .map(|h| (h.to_string(), total))
    }
}

impl Drop for Tree {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn wait(what: &str, limit: Duration, mut f: impl FnMut() -> bool) {
    let t0 = Instant::now();
    while !f() {
        assert!(t0.elapsed() < limit, "timed out: {what}");
        std::thread::sleep(Duration::from_millis(1));
    }
}

fn start(tree: &Tree) -> Child {
    let c = tree.cmd(&[]).spawn().unwrap();
    let status = tree.dir.join("assets.lods/.densifyd/status.json");
    wait("daemon start", Duration::from_secs(60), || status.exists());
    c
}

fn stop(mut c: Child) {
    let _ = Command::new("kill")
        .args(["-TERM", &c.id().to_string()])
        .status();
    let _ = c.wait();
}

fn latency() {
    let file = torus(250, 100, 0); // 50 000 faces
    let reps = 7;
    // Peer: the build alone, in this process.
    let dir = std::env::temp_dir().join(format!("densifyd-bench-peer-{}", std::process::id()));
    let mut direct = Vec::new();
    for _ in 0..reps {
        let t0 = Instant::now();
        let src = SourceMesh::from_bytes(&file, Path::new("t.obj"), LodSettings::default().format)
            .unwrap();
        build_folder(&src, &LodSettings::default(), &dir, None, &mut |_| true).unwrap();
        direct.push(t0.elapsed().as_secs_f64());
    }
    let _ = std::fs::remove_dir_all(&dir);
    for (label, debounce) in [("debounce 300 ms (default)", 300), ("debounce 0", 0)] {
        let tree = Tree::new("latency", &format!("debounce_ms = {debounce}\nworkers = 1"));
        let d = start(&tree);
        let (mut times, mut overheads) = (Vec::new(), Vec::new());
        for r in 0..reps {
            let bytes = torus(250, 100, (r + 10 * debounce) as u32 + 1);
            let hash = densify::lod::manifest::content_hash(&bytes);
            let staged = tree.dir.join("staging/t.obj");
            std::fs::write(&staged, &bytes).unwrap();
            let t0 = Instant::now();
            std::fs::rename(&staged, tree.dir.join("assets/t.obj")).unwrap();
            let mut build = 0.0;
            wait("latency build", Duration::from_secs(120), || {
                match tree.manifest_hash("t", "t") {
                    Some((h, total)) if h == hash => {
                        build = total;
                        true
                    }
                    _ => false,
                }
            });
            let l = t0.elapsed().as_secs_f64();
            times.push(l);
            overheads.push(l - build);
        }
        stop(d);
        println!(
            "latency, 50 000 faces, {label}: median {:.3} s over {reps}; minus the daemon's own build time (manifest timings.total): median {:.3} s (the build alone in this process: median {:.3} s)",
            median(&mut times),
            median(&mut overheads),
            median(&mut direct.clone())
        );
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn throughput() {
    let mut results = Vec::new();
    for workers in [1, 2] {
        let tree = Tree::new("throughput", &format!("workers = {workers}"));
        for i in 0..200 {
            let p = tree.dir.join(format!("assets/m{:03}.obj", i));
            std::fs::write(p, sphere(4, i)).unwrap(); // 5120 faces
        }
        let t0 = Instant::now();
        let ok = tree.cmd(&["--once"]).status().unwrap().success();
        assert!(ok);
        let s = t0.elapsed().as_secs_f64();
        results.push(s);
        println!(
            "throughput, 200 meshes of 5120 faces, {workers} worker(s): {s:.1} s ({:.1} meshes/s)",
            200.0 / s
        );
    }
    println!("2 workers / 1 worker time: {:.2}", results[1] / results[0]);
}

fn cpu_ticks(pid: u32) -> u64 {
    let s = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap();
    let after = &s[s.rfind(')').unwrap() + 2..];
    let f: Vec<&str> = after.split_whitespace().collect();
    f[11].parse::<u64>().unwrap() + f[12].parse::<u64>().unwrap()
}

fn rss_kib(pid: u32, key: &str) -> u64 {
    let s = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    s.lines()
        .find_map(|l| l.strip_prefix(key))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap()
}

fn idle() {
    let n = 10_000;
    // Cheap builds (few Metro samples): the first build only prepares the tree.
    let tree = Tree::new("idle", "workers = 2\n[lod]\nmetro_samples = 1000");
    for i in 0..n {
        let d = tree.dir.join(format!("assets/d{:02}", i % 100));
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join(format!("m{i:05}.obj")), sphere(1, i)).unwrap();
    }
    let t0 = Instant::now();
    assert!(tree.cmd(&["--once"]).status().unwrap().success());
    println!(
        "first build of {n} files of 80 faces: {:.1} s",
        t0.elapsed().as_secs_f64()
    );
    // Start-up scan of the up-to-date tree (three runs, median).
    let mut scans = Vec::new();
    for _ in 0..3 {
        let t0 = Instant::now();
        assert!(tree.cmd(&["--once"]).status().unwrap().success());
        scans.push(t0.elapsed().as_secs_f64());
    }
    // Peer: read and hash every source in one thread.
    let t0 = Instant::now();
    let mut bytes = 0;
    for e in walkdir::WalkDir::new(tree.dir.join("assets"))
        .into_iter()
        .flatten()
    {
        if e.file_type().is_file() {
            let b = std::fs::read(e.path()).unwrap();
            bytes += b.len();
            std::hint::black_box(densify::lod::manifest::content_hash(&b));
        }
    }
    let peer = t0.elapsed().as_secs_f64();
    println!(
        "start-up scan, {n} up-to-date files ({:.1} MB): median {:.2} s; reading and hashing them alone: {peer:.2} s",
        bytes as f64 / 1e6,
        median(&mut scans)
    );
    // The watching daemon, idle.
    let d = start(&tree);
    let pid = d.id();
    wait("reconciled", Duration::from_secs(300), || {
        std::fs::read(tree.dir.join("assets.lods/.densifyd/status.json"))
            .ok()
            .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
            .is_some_and(|v| v["counts"]["up_to_date"] == n)
    });
    std::thread::sleep(Duration::from_secs(2));
    let (c0, t0) = (cpu_ticks(pid), Instant::now());
    std::thread::sleep(Duration::from_secs(20));
    let ticks = cpu_ticks(pid) - c0;
    let secs = t0.elapsed().as_secs_f64();
    let hz = 100.0; // USER_HZ on Linux
    println!(
        "idle watching {n} files: CPU {:.3} % of one core over {secs:.0} s ({ticks} ticks), RSS {} KiB, peak {} KiB",
        100.0 * ticks as f64 / hz / secs,
        rss_kib(pid, "VmRSS:"),
        rss_kib(pid, "VmHWM:")
    );
    stop(d);
}

fn main() {
    let what = std::env::args().nth(1).unwrap_or_else(|| "all".into());
    if what == "latency" || what == "all" {
        latency();
    }
    if what == "throughput" || what == "all" {
        throughput();
    }
    if what == "idle" || what == "all" {
        idle();
    }
}
