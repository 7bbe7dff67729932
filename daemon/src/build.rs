//! One job on one source: bring its LOD set up to date, or remove it.
//!
//! A set is up to date when its manifest exists, names every file it lists (all
//! present), and records the source's SHA-256, the settings and the tool version that
//! the daemon would build with now. Otherwise the source is read (refused over the
//! size limit, before reading), parsed (refused over the face limit) and built with
//! [`densify::lod::settings::build_folder`], the function `densify lod` calls, so the
//! folder holds exactly what `densify lod SOURCE -o FOLDER` writes. Each file goes
//! through a temporary file and a rename, the manifest last; files of the previous
//! set that the new one does not have are removed after it. A failed build writes
//! nothing and keeps the previous set.

use crate::config::{Config, OnDelete, Root};
use crate::error::JobError;
use crate::lock::SourceLock;
use crate::paths::{self, RelPath};
use densify::lod::manifest::{Manifest, MANIFEST_FORMAT};
use densify::lod::settings::{build_folder, SourceMesh};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// The tool version manifests record.
pub const TOOL_VERSION: &str = densify::lod::manifest::TOOL_VERSION;

/// What a job did.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Built and written, in this many seconds.
    Built(f64),
    /// The outputs were up to date already.
    UpToDate,
    /// Only the manifest's source name was rewritten (the source was moved).
    Renamed,
    /// The outputs were removed (or kept, by config) for a deleted source.
    Removed,
    /// Abandoned by shutdown; nothing written.
    Cancelled,
}

/// Everything a job needs, shared by the workers.
#[derive(Debug)]
pub struct Context {
    /// The config.
    pub config: Config,
    /// Its settings as the manifest records them.
    pub settings_record: serde_json::Value,
    /// Set on shutdown: running builds stop at their next progress report.
    pub cancel: AtomicBool,
}

impl Context {
    /// A context for `config`.
    pub fn new(config: Config) -> Context {
        Context {
            settings_record: config.lod.manifest_settings(),
            config,
            cancel: AtomicBool::new(false),
        }
    }
}

/// Whether a set on disk is up to date.
#[derive(Debug, Clone, PartialEq)]
pub enum Freshness {
    /// Up to date.
    Fresh,
    /// Up to date, but the manifest names the source differently (it was moved).
    Misnamed(Box<Manifest>),
    /// Must be built, for this reason.
    Stale(String),
}

/// The manifest path of a source's set.
pub fn manifest_path(out_dir: &Path, rel: &RelPath) -> PathBuf {
    out_dir.join(format!("{}.lod.json", rel.stem()))
}

/// Reads a set's manifest, `None` if missing or not a manifest.
pub fn read_manifest(path: &Path) -> Option<Manifest> {
    let bytes = std::fs::read(path).ok()?;
    let m: Manifest = serde_json::from_slice(&bytes).ok()?;
    (m.format == MANIFEST_FORMAT).then_some(m)
}

/// Compares a set on disk with what the daemon would build.
pub fn freshness(
    out_dir: &Path,
    rel: &RelPath,
    name: &str,
    content_hash: &str,
    settings_record: &serde_json::Value,
) -> Freshness {
    let Some(m) = read_manifest(&manifest_path(out_dir, rel)) else {
        return Freshness::Stale("no manifest".into());
    };
    if m.tool.version != TOOL_VERSION {
        return Freshness::Stale(format!("built by densify {}", m.tool.version));
    }
    if m.input.content_hash != content_hash {
        return Freshness::Stale("source changed".into());
    }
    if &m.settings != settings_record {
        return Freshness::Stale("settings changed".into());
    }
    if let Some(f) = m.files.iter().find(|f| !out_dir.join(f).is_file()) {
        return Freshness::Stale(format!("{f} missing"));
    }
    if m.input.name != name {
        return Freshness::Misnamed(Box::new(m));
    }
    Freshness::Fresh
}

fn fail(root: &Root, rel: &RelPath, reason: impl Into<String>) -> JobError {
    JobError {
        path: root.display(rel),
        reason: reason.into(),
    }
}

/// The other existing source whose set a manifest in `rel`'s output folder holds.
fn other_owner(root: &Root, rel: &RelPath, m: &Manifest) -> Option<String> {
    let other = RelPath::from_path(
        Path::new(&m.input.name)
            .strip_prefix(&root.input_name)
            .ok()?,
    )?;
    let taken = other != *rel
        && other.output_rel() == rel.output_rel()
        && root.matches(&other)
        && root.input.join(other.as_str()).is_file();
    taken.then(|| m.input.name.clone())
}

/// Removes leftovers of interrupted writes (`.NAME.PID.N.tmp`) from a folder the
/// caller holds the lock of.
fn remove_temporaries(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let n = e.file_name().to_string_lossy().into_owned();
        if n.starts_with('.') && n.ends_with(".tmp") && e.path().is_file() {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// Brings the set of `rel` in `root` up to date.
pub fn build(ctx: &Context, root: &Root, rel: &RelPath) -> Result<Outcome, JobError> {
    let t0 = Instant::now();
    let src = root.input.join(rel.as_str());
    let name = root.display(rel);
    let limits = &ctx.config.daemon;
    let meta = std::fs::metadata(&src).map_err(|e| fail(root, rel, format!("cannot read: {e}")))?;
    if !meta.is_file() {
        return Err(fail(root, rel, "not a regular file"));
    }
    if meta.len() > limits.max_input_bytes {
        return Err(fail(
            root,
            rel,
            format!(
                "{} bytes, over the limit of {} (max_input_bytes)",
                meta.len(),
                limits.max_input_bytes
            ),
        ));
    }
    let bytes = std::fs::read(&src).map_err(|e| fail(root, rel, format!("cannot read: {e}")))?;
    let hash = densify::lod::manifest::content_hash(&bytes);
    let out_rel = rel.output_rel();
    let existing = paths::existing_dir(&root.output, &out_rel);
    let check = |dir: &Path| freshness(dir, rel, &name, &hash, &ctx.settings_record);
    if let Some(dir) = &existing {
        match check(dir) {
            Freshness::Fresh => return Ok(Outcome::UpToDate),
            Freshness::Misnamed(_) | Freshness::Stale(_) => {}
        }
    }
    let dir = paths::checked_dir(&root.output, &out_rel)
        .map_err(|e| fail(root, rel, format!("output folder: {e}")))?;
    let _lock = SourceLock::lock(&dir)
        .map_err(|e| fail(root, rel, format!("cannot lock {}: {e}", dir.display())))?;
    // Two sources with one stem in one folder (chair.obj, chair.ply) share an output
    // folder: the first one built keeps it.
    if let Some(other) =
        read_manifest(&manifest_path(&dir, rel)).and_then(|m| other_owner(root, rel, &m))
    {
        return Err(fail(
            root,
            rel,
            format!(
                "its output folder {} holds the set of {other}; rename one of the two",
                dir.display()
            ),
        ));
    }
    // Another shard may have built it while this one waited for the lock.
    let old = match check(&dir) {
        Freshness::Fresh => return Ok(Outcome::UpToDate),
        Freshness::Misnamed(mut m) => {
            m.input.name = name.clone();
            let text = serde_json::to_vec_pretty(&m).expect("manifest serialises");
            densify::mesh::io::write_atomic(&manifest_path(&dir, rel), &text)
                .map_err(|e| fail(root, rel, e.to_string()))?;
            return Ok(Outcome::Renamed);
        }
        Freshness::Stale(why) => {
            log::info!("{name}: building ({why})");
            read_manifest(&manifest_path(&dir, rel))
        }
    };
    remove_temporaries(&dir);
    let mut source = SourceMesh::from_bytes(&bytes, &src, ctx.config.lod.format)
        .map_err(|e| fail(root, rel, e.to_string()))?;
    drop(bytes);
    source.name = name.clone();
    if source.mesh.face_count() > limits.max_faces {
        return Err(fail(
            root,
            rel,
            format!(
                "{} faces, over the limit of {} (max_faces)",
                source.mesh.face_count(),
                limits.max_faces
            ),
        ));
    }
    let written = build_folder(
        &source,
        &ctx.config.lod,
        &dir,
        Some(rel.stem()),
        &mut |_| !ctx.cancel.load(Ordering::Relaxed),
    );
    let written = match written {
        Ok(w) => w,
        Err(densify::Error::Cancelled) => return Ok(Outcome::Cancelled),
        Err(e) => return Err(fail(root, rel, e.to_string())),
    };
    if let Some(old) = old {
        let keep: Vec<&String> = written.manifest.files.iter().collect();
        for f in old.files.iter().filter(|f| !keep.contains(f)) {
            if RelPath::new(f).is_some() {
                let _ = std::fs::remove_file(dir.join(f));
            }
        }
    }
    Ok(Outcome::Built(t0.elapsed().as_secs_f64()))
}

/// Removes the set of a deleted source `rel`: the files its manifest lists, the
/// manifest, leftovers of interrupted writes, then its folder and empty parents up to
/// the output root if nothing else is in them. Files the daemon did not write stay.
pub fn remove(root: &Root, rel: &RelPath) -> Result<Outcome, JobError> {
    if root.on_delete == OnDelete::Keep {
        return Ok(Outcome::Removed);
    }
    let out_rel = rel.output_rel();
    let Some(dir) = paths::existing_dir(&root.output, &out_rel) else {
        return Ok(Outcome::Removed);
    };
    let manifest = manifest_path(&dir, rel);
    let Some(m) = read_manifest(&manifest) else {
        return Ok(Outcome::Removed);
    };
    {
        let _lock = SourceLock::lock(&dir)
            .map_err(|e| fail(root, rel, format!("cannot lock {}: {e}", dir.display())))?;
        for f in &m.files {
            if RelPath::new(f).is_some() {
                let _ = std::fs::remove_file(dir.join(f));
            }
        }
        let _ = std::fs::remove_file(&manifest);
        remove_temporaries(&dir);
    }
    remove_empty_dirs(&root.output, &out_rel);
    Ok(Outcome::Removed)
}

/// Removes `root/rel` and its parents below `root` while they are empty.
pub fn remove_empty_dirs(root: &Path, rel: &RelPath) {
    let mut d = root.join(rel.as_str());
    while d != root && d.starts_with(root) {
        if std::fs::remove_dir(&d).is_err() {
            break;
        }
        match d.parent() {
            Some(p) => d = p.to_path_buf(),
            None => break,
        }
    }
}

/// Moves the set of a source renamed from `from` to `to` (same file stem), or a
/// folder of sources, by renaming its output folder. Returns false (nothing done) if
/// there is nothing to move or the destination exists; the caller then builds.
pub fn move_outputs(root: &Root, from: &RelPath, to: &RelPath, is_dir: bool) -> bool {
    let (a, b) = if is_dir {
        (from.clone(), to.clone())
    } else {
        if from.stem() != to.stem() {
            return false;
        }
        (from.output_rel(), to.output_rel())
    };
    let Some(src) = paths::existing_dir(&root.output, &a) else {
        return false;
    };
    if root.output.join(b.as_str()).exists() {
        return false;
    }
    let parent = match RelPath::new(b.as_str()).and_then(|b| {
        b.as_str()
            .rfind('/')
            .map(|i| RelPath::new(&b.as_str()[..i]))
    }) {
        Some(Some(p)) => match paths::checked_dir(&root.output, &p) {
            Ok(p) => p,
            Err(_) => return false,
        },
        _ => root.output.clone(),
    };
    let dest = parent.join(b.as_str().rsplit('/').next().unwrap_or(b.as_str()));
    match std::fs::rename(&src, &dest) {
        Ok(()) => {
            if let Some(p) = a
                .as_str()
                .rfind('/')
                .and_then(|i| RelPath::new(&a.as_str()[..i]))
            {
                remove_empty_dirs(&root.output, &p);
            }
            true
        }
        Err(e) => {
            log::warn!("moving {} to {}: {e}", src.display(), dest.display());
            false
        }
    }
}
