//! The config file (`densify.toml`): watch roots, the LOD settings, the daemon's own
//! knobs. Every table refuses unknown keys; [`Config::load`] resolves paths against
//! the file's folder, compiles the globs and checks that no output root lies inside a
//! watched input (unless an exclude pattern covers it), so a config that loads is one
//! the daemon can run.

use crate::error::Fatal;
use crate::paths::{self, RelPath};
use densify::lod::settings::LodSettings;
use globset::{GlobBuilder, GlobSet, GlobSetBuilder};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Extensions densify reads.
pub const MESH_EXTENSIONS: &[&str] = &["obj", "ply", "off", "stl", "gltf", "glb"];

/// Editor, download and copy temporaries, skipped in every root.
pub const TEMP_PATTERNS: &[&str] = &[
    "**/*~",
    "**/*.swp",
    "**/*.swo",
    "**/*.swx",
    "**/*.tmp",
    "**/*.temp",
    "**/*.part",
    "**/*.partial",
    "**/*.crdownload",
    "**/#*#",
    "**/~$*",
    "**/4913",
];

/// The file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    #[serde(default)]
    daemon: DaemonSettings,
    root: Vec<RootFile>,
    #[serde(default)]
    lod: LodSettings,
}

/// `[daemon]`: timing, workers and limits.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DaemonSettings {
    /// Quiet time after the last event on a file before it is built (ms).
    pub debounce_ms: u64,
    /// A file written but not yet closed (or any change seen by polling) must keep
    /// its size and mtime this long before it is built (ms).
    pub settle_ms: u64,
    /// Concurrent builds; 0 = half the cores, at least 1 (each build runs on all
    /// cores through rayon).
    pub workers: usize,
    /// Larger inputs are refused (bytes).
    pub max_input_bytes: u64,
    /// Inputs with more faces are refused.
    pub max_faces: usize,
    /// Poll every this many ms instead of native events (network shares); the
    /// `--poll` flag overrides it.
    pub poll_ms: Option<u64>,
}

impl Default for DaemonSettings {
    fn default() -> Self {
        DaemonSettings {
            debounce_ms: 300,
            settle_ms: 1000,
            workers: 0,
            max_input_bytes: 1 << 30,
            max_faces: 10_000_000,
            poll_ms: None,
        }
    }
}

impl DaemonSettings {
    /// The worker count with 0 resolved.
    pub fn worker_count(&self) -> usize {
        if self.workers > 0 {
            return self.workers;
        }
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        (cores / 2).max(1)
    }

    /// The debounce time.
    pub fn debounce(&self) -> Duration {
        Duration::from_millis(self.debounce_ms)
    }

    /// The settle time.
    pub fn settle(&self) -> Duration {
        Duration::from_millis(self.settle_ms)
    }
}

/// What happens to a deleted source's outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum OnDelete {
    /// Remove the files of its set (the default).
    #[default]
    Remove,
    /// Leave them.
    Keep,
}

/// `[[root]]` as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RootFile {
    input: PathBuf,
    output: Option<PathBuf>,
    include: Option<Vec<String>>,
    #[serde(default)]
    exclude: Vec<String>,
    #[serde(default = "yes")]
    skip_hidden: bool,
    #[serde(default)]
    follow_symlinks: bool,
    #[serde(default)]
    on_delete: OnDelete,
}

fn yes() -> bool {
    true
}

/// A watch root, resolved.
#[derive(Debug, Clone)]
pub struct Root {
    /// Position in the config.
    pub index: usize,
    /// The input as written (prefix of the source names in manifests and status).
    pub input_name: PathBuf,
    /// The input folder, absolute and canonical.
    pub input: PathBuf,
    /// The output root, absolute (created when the daemon starts).
    pub output: PathBuf,
    include: GlobSet,
    exclude: GlobSet,
    skip_hidden: bool,
    /// Follow symlinks that point out of the root.
    pub follow_symlinks: bool,
    /// What a deleted source does to its outputs.
    pub on_delete: OnDelete,
    /// The output root relative to the input, when it lies inside it (excluded).
    output_inside: Option<PathBuf>,
}

impl Root {
    /// Whether the relative path names a source by the globs alone (hidden and
    /// temporary files, the output root and excluded paths are not).
    pub fn matches(&self, rel: &RelPath) -> bool {
        let p = Path::new(rel.as_str());
        if self.skip_hidden && rel.components().any(|c| c.starts_with('.')) {
            return false;
        }
        if let Some(o) = &self.output_inside {
            if p.starts_with(o) {
                return false;
            }
        }
        self.include.is_match(p) && !self.exclude.is_match(p)
    }

    /// Whether a folder (relative) is worth descending into.
    pub fn descend(&self, rel: &RelPath) -> bool {
        let p = Path::new(rel.as_str());
        if self.skip_hidden && rel.components().any(|c| c.starts_with('.')) {
            return false;
        }
        if let Some(o) = &self.output_inside {
            if p.starts_with(o) {
                return false;
            }
        }
        !self.exclude.is_match(p)
    }

    /// The name of a source in manifests and status: the input as written, then the
    /// relative path.
    pub fn display(&self, rel: &RelPath) -> String {
        self.input_name.join(rel.as_str()).display().to_string()
    }
}

/// A loaded config.
#[derive(Debug, Clone)]
pub struct Config {
    /// The file it came from.
    pub path: PathBuf,
    /// The roots, in file order.
    pub roots: Vec<Root>,
    /// The LOD settings.
    pub lod: LodSettings,
    /// The daemon's knobs.
    pub daemon: DaemonSettings,
}

fn bad(path: &Path, msg: impl std::fmt::Display) -> Fatal {
    Fatal::Config(format!("{}: {msg}", path.display()))
}

impl Config {
    /// Reads, parses and checks the config file.
    pub fn load(path: &Path) -> Result<Config, Fatal> {
        let text = std::fs::read_to_string(path).map_err(|e| bad(path, e))?;
        Config::parse(&text, path)
    }

    /// Parses and checks config text; relative paths are relative to `path`'s folder.
    pub fn parse(text: &str, path: &Path) -> Result<Config, Fatal> {
        let file: File = toml::from_str(text).map_err(|e| bad(path, e))?;
        file.lod
            .validate()
            .map_err(|e| bad(path, format!("[lod]: {e}")))?;
        let base = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let base = std::path::absolute(&base).map_err(|e| bad(path, e))?;
        if file.root.is_empty() {
            return Err(bad(path, "no [[root]] to watch"));
        }
        let d = &file.daemon;
        if d.debounce_ms > 600_000 || d.settle_ms > 3_600_000 {
            return Err(bad(
                path,
                "[daemon]: debounce_ms or settle_ms is absurdly long",
            ));
        }
        if d.poll_ms == Some(0) {
            return Err(bad(path, "[daemon] poll_ms: must be at least 1"));
        }
        let mut lod = file.lod.clone();
        if let Some(m) = &lod.model {
            lod.model = Some(base.join(m));
        }
        let mut roots = Vec::new();
        for (index, r) in file.root.iter().enumerate() {
            roots.push(resolve_root(index, r, &base, path)?);
        }
        for a in &roots {
            for b in &roots {
                if a.index != b.index && (a.output.starts_with(&b.output)) {
                    return Err(bad(
                        path,
                        format!(
                            "roots {} and {} write to overlapping output folders ({} and {})",
                            a.index + 1,
                            b.index + 1,
                            a.output.display(),
                            b.output.display()
                        ),
                    ));
                }
                if a.index != b.index && a.output.starts_with(&b.input) {
                    let rel = a.output.strip_prefix(&b.input).unwrap_or(Path::new(""));
                    let covered = RelPath::from_path(rel).is_some_and(|r| !b.descend(&r));
                    if !covered {
                        return Err(bad(
                            path,
                            format!(
                                "the output of root {} ({}) lies inside the watched input of root {} ({}); exclude it there",
                                a.index + 1,
                                a.output.display(),
                                b.index + 1,
                                b.input.display()
                            ),
                        ));
                    }
                }
            }
        }
        Ok(Config {
            path: path.to_path_buf(),
            roots,
            lod,
            daemon: file.daemon,
        })
    }
}

fn glob_set(patterns: &[String], path: &Path, what: &str) -> Result<GlobSet, Fatal> {
    let mut b = GlobSetBuilder::new();
    for p in patterns {
        let g = GlobBuilder::new(p)
            .case_insensitive(true)
            .literal_separator(true)
            .build()
            .map_err(|e| bad(path, format!("{what} pattern {p:?}: {e}")))?;
        b.add(g);
    }
    b.build().map_err(|e| bad(path, format!("{what}: {e}")))
}

fn resolve_root(index: usize, r: &RootFile, base: &Path, path: &Path) -> Result<Root, Fatal> {
    let n = index + 1;
    let input_abs = base.join(&r.input);
    let input = input_abs.canonicalize().map_err(|e| {
        bad(
            path,
            format!("root {n}: input {}: {e}", input_abs.display()),
        )
    })?;
    if !input.is_dir() {
        return Err(bad(
            path,
            format!("root {n}: input {} is not a folder", input.display()),
        ));
    }
    let output = match &r.output {
        Some(o) => paths::normalise(&base.join(o)),
        None => {
            let name = input_abs
                .file_name()
                .or_else(|| input.file_name())
                .ok_or_else(|| bad(path, format!("root {n}: input has no folder name")))?;
            let mut name = name.to_os_string();
            name.push(".lods");
            paths::normalise(&input_abs.parent().unwrap_or(base).join(name))
        }
    };
    // The output root as the file system will see it (its existing part resolved).
    let output = paths::resolve_existing_prefix(&output);
    if output == input || input.starts_with(&output) {
        return Err(bad(
            path,
            format!(
                "root {n}: the output {} contains the input {}",
                output.display(),
                input.display()
            ),
        ));
    }
    let include: Vec<String> = match &r.include {
        Some(v) if v.is_empty() => {
            return Err(bad(path, format!("root {n}: include is empty")));
        }
        Some(v) => v.clone(),
        None => MESH_EXTENSIONS
            .iter()
            .map(|e| format!("**/*.{e}"))
            .collect(),
    };
    let mut exclude: Vec<String> = TEMP_PATTERNS.iter().map(|s| s.to_string()).collect();
    exclude.extend(r.exclude.iter().cloned());
    let mut root = Root {
        index,
        input_name: r.input.clone(),
        input: input.clone(),
        output: output.clone(),
        include: glob_set(&include, path, &format!("root {n}: include"))?,
        exclude: glob_set(&exclude, path, &format!("root {n}: exclude"))?,
        skip_hidden: r.skip_hidden,
        follow_symlinks: r.follow_symlinks,
        on_delete: r.on_delete,
        output_inside: None,
    };
    if let Ok(rel) = output.strip_prefix(&input) {
        let covered = RelPath::from_path(rel).is_some_and(|r| !root.descend(&r));
        if !covered {
            return Err(bad(
                path,
                format!(
                    "root {n}: the output {} lies inside the watched input {}; exclude it (e.g. exclude = [\"{}/**\"]) or put it beside the input",
                    output.display(),
                    input.display(),
                    rel.display()
                ),
            ));
        }
        root.output_inside = Some(rel.to_path_buf());
    }
    Ok(root)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir() -> tempfile::TempDir {
        let d = tempfile::tempdir().unwrap();
        std::fs::create_dir(d.path().join("assets")).unwrap();
        d
    }

    fn parse(d: &Path, text: &str) -> Result<Config, String> {
        Config::parse(text, &d.join("densify.toml")).map_err(|e| e.to_string())
    }

    #[test]
    fn minimal_config_takes_the_defaults() {
        let d = dir();
        let c = parse(
            d.path(),
            "[[root]]\ninput = \"assets\"\n[lod]\nformat = \"glb\"\nlevels = 4\n",
        )
        .unwrap();
        let r = &c.roots[0];
        assert_eq!(
            r.output,
            d.path().canonicalize().unwrap().join("assets.lods")
        );
        assert_eq!(c.lod, LodSettings::default());
        assert_eq!(c.daemon, DaemonSettings::default());
        let m = |s: &str| r.matches(&RelPath::new(s).unwrap());
        assert!(m("props/chair.obj") && m("a.GLB") && m("x/y/z.ply"));
        assert!(!m("props/.chair.obj") && !m(".git/x.obj") && !m("chair.obj~"));
        assert!(!m("chair.obj.swp") && !m("notes.txt") && !m("chair.obj.tmp"));
    }

    #[test]
    fn unknown_keys_are_named() {
        let d = dir();
        for (text, needle) in [
            ("[[root]]\ninput = \"assets\"\noutptu = \"x\"\n", "outptu"),
            ("[[root]]\ninput = \"assets\"\n[lod]\nlevls = 3\n", "levls"),
            (
                "[[root]]\ninput = \"assets\"\n[daemon]\ndebounce = 3\n",
                "debounce",
            ),
            (
                "[[root]]\ninput = \"assets\"\n[lod]\nformat = \"fbx\"\n",
                "fbx",
            ),
            (
                "[[root]]\ninput = \"assets\"\n[lod]\ndetector = \"sift\"\n",
                "sift",
            ),
            ("[[root]]\ninput = \"nowhere\"\n", "nowhere"),
            (
                "[[root]]\ninput = \"assets\"\non_delete = \"shred\"\n",
                "shred",
            ),
            (
                "[[root]]\ninput = \"assets\"\ninclude = [\"[\"]\n",
                "include",
            ),
        ] {
            let e = parse(d.path(), text).unwrap_err();
            assert!(e.contains(needle), "{text:?}: {e}");
        }
    }

    #[test]
    fn output_inside_the_input_must_be_excluded() {
        let d = dir();
        let e = parse(
            d.path(),
            "[[root]]\ninput = \"assets\"\noutput = \"assets/lods\"\n",
        )
        .unwrap_err();
        assert!(e.contains("inside the watched input"), "{e}");
        let c = parse(
            d.path(),
            "[[root]]\ninput = \"assets\"\noutput = \"assets/lods\"\nexclude = [\"lods\"]\n",
        )
        .unwrap();
        assert!(!c.roots[0].matches(&RelPath::new("lods/a/b.obj").unwrap()));
        let e = parse(d.path(), "[[root]]\ninput = \"assets\"\noutput = \".\"\n").unwrap_err();
        assert!(e.contains("contains the input"), "{e}");
        std::fs::create_dir(d.path().join("more")).unwrap();
        let e = parse(
            d.path(),
            "[[root]]\ninput = \"assets\"\noutput = \"more/out\"\n[[root]]\ninput = \"more\"\n",
        )
        .unwrap_err();
        assert!(e.contains("inside the watched input of root 2"), "{e}");
    }
}
