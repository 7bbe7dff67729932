//! Finding sources: the recursive walk of a root at start-up (and after a queue
//! overflow, a reload or a folder moved in), and the same test for one path named by
//! an event.
//!
//! A source is a regular file under the root whose relative path the root's globs
//! accept. Symlinks are followed only while they stay inside the root (the target,
//! resolved, lies under the root's canonical input) unless the root sets
//! `follow_symlinks`; symlinked folders are not descended unless it does (that also
//! keeps link loops out). The output root, when it lies inside an input, is never
//! entered.

use crate::config::Root;
use crate::paths::RelPath;
use std::path::Path;
use walkdir::WalkDir;

/// Whether `path` (an existing file, maybe a symlink) may be read as a source of
/// `root`. Logs why not.
fn link_ok(root: &Root, path: &Path) -> bool {
    let Ok(meta) = std::fs::symlink_metadata(path) else {
        return false;
    };
    if !meta.file_type().is_symlink() {
        return meta.is_file();
    }
    let Ok(target) = path.canonicalize() else {
        log::info!("{}: dangling symlink, ignored", path.display());
        return false;
    };
    if !target.is_file() {
        return false;
    }
    if !root.follow_symlinks && !target.starts_with(&root.input) {
        log::warn!(
            "{}: symlink to {} outside the watch root, ignored (set follow_symlinks to read it)",
            path.display(),
            target.display()
        );
        return false;
    }
    true
}

/// The source name of `path` in `root`, if it is one (it must exist).
pub fn classify(root: &Root, path: &Path) -> Option<RelPath> {
    let rel = RelPath::under(&root.input, path)?;
    if !root.matches(&rel) || !parents_ok(root, &rel) {
        return None;
    }
    link_ok(root, path).then_some(rel)
}

/// The source name of a path that is gone (no file to look at): the globs only.
pub fn classify_gone(root: &Root, path: &Path) -> Option<RelPath> {
    let rel = RelPath::under(&root.input, path)?;
    (root.matches(&rel) && parents_ok(root, &rel)).then_some(rel)
}

/// Whether every folder above `rel` may be descended into.
fn parents_ok(root: &Root, rel: &RelPath) -> bool {
    let parts: Vec<&str> = rel.components().collect();
    (1..parts.len()).all(|i| RelPath::new(&parts[..i].join("/")).is_some_and(|d| root.descend(&d)))
}

/// Every source under `dir` (the root's input or a folder inside it), sorted.
pub fn walk(root: &Root, dir: &Path) -> Vec<RelPath> {
    let mut out = Vec::new();
    let walker = WalkDir::new(dir)
        .follow_links(root.follow_symlinks)
        .into_iter()
        .filter_entry(|e| {
            if e.depth() == 0 || !e.file_type().is_dir() {
                return true;
            }
            RelPath::under(&root.input, e.path()).is_some_and(|r| root.descend(&r))
        });
    for entry in walker {
        let entry = match entry {
            Ok(e) => e,
            Err(e) => {
                log::warn!("scan: {e}");
                continue;
            }
        };
        if entry.file_type().is_dir() {
            continue;
        }
        if let Some(rel) = classify(root, entry.path()) {
            out.push(rel);
        }
    }
    out.sort();
    out.dedup();
    out
}
