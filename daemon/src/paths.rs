//! Paths: a source's name relative to its root, the output folder derived from it,
//! the check that a folder about to be written lies inside its output root, and the
//! stable hash that assigns sources to shards.
//!
//! A [`RelPath`] is made only of normal components (no `..`, no root, no `.`), joined
//! by `/`, and valid UTF-8, so joining it to an output root cannot leave that root
//! lexically; [`checked_dir`] then resolves the folder on disk, so a symlink planted
//! inside the output tree cannot redirect a write either.

use std::fmt;
use std::path::{Component, Path, PathBuf};

/// A normalised path relative to a root: normal components joined by `/`.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct RelPath(String);

impl RelPath {
    /// From a `/`-separated string; `None` if it is empty or has a component that is
    /// not a plain name.
    pub fn new(s: &str) -> Option<RelPath> {
        RelPath::from_path(Path::new(s))
    }

    /// From a relative path; `None` if it is empty, not UTF-8, or has a component
    /// that is not a plain name.
    pub fn from_path(p: &Path) -> Option<RelPath> {
        let mut parts = Vec::new();
        for c in p.components() {
            match c {
                Component::Normal(n) => parts.push(n.to_str()?),
                Component::CurDir => {}
                _ => return None,
            }
        }
        (!parts.is_empty()).then(|| RelPath(parts.join("/")))
    }

    /// `path` relative to `root`, if it lies inside it.
    pub fn under(root: &Path, path: &Path) -> Option<RelPath> {
        RelPath::from_path(path.strip_prefix(root).ok()?)
    }

    /// The `/`-separated text.
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// Its components.
    pub fn components(&self) -> impl Iterator<Item = &str> {
        self.0.split('/')
    }

    /// Whether `self` is `other` or lies inside it.
    pub fn starts_with(&self, other: &RelPath) -> bool {
        self.0 == other.0
            || (self.0.starts_with(&other.0) && self.0.as_bytes().get(other.0.len()) == Some(&b'/'))
    }

    /// `self` with the leading `from` replaced by `to` (`self` must start with `from`).
    pub fn rebase(&self, from: &RelPath, to: &RelPath) -> Option<RelPath> {
        if !self.starts_with(from) {
            return None;
        }
        RelPath::new(&format!("{}{}", to.0, &self.0[from.0.len()..]))
    }

    /// The file stem of the last component (the LOD set's base name).
    pub fn stem(&self) -> &str {
        let name = self.0.rsplit('/').next().unwrap_or(&self.0);
        match name.rfind('.') {
            Some(0) | None => name,
            Some(i) => &name[..i],
        }
    }

    /// The output folder of this source: the parent folders, then the stem
    /// (`props/chair.obj` → `props/chair`).
    pub fn output_rel(&self) -> RelPath {
        match self.0.rfind('/') {
            Some(i) => RelPath(format!("{}/{}", &self.0[..i], self.stem())),
            None => RelPath(self.stem().to_string()),
        }
    }

    /// FNV-1a (64 bit) of the text: a hash that is the same on every machine and
    /// every run, for sharding.
    pub fn stable_hash(&self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in self.0.as_bytes() {
            h ^= u64::from(*b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        h
    }
}

impl fmt::Display for RelPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// Removes `.` and resolves `..` lexically in an absolute path.
pub fn normalise(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other),
        }
    }
    out
}

/// The path with its longest existing prefix canonicalised (symlinks resolved), the
/// rest appended: how the file system will see a folder that may not exist yet.
pub fn resolve_existing_prefix(p: &Path) -> PathBuf {
    let mut head = p.to_path_buf();
    let mut tail = Vec::new();
    loop {
        if let Ok(c) = head.canonicalize() {
            let mut out = c;
            for t in tail.iter().rev() {
                out.push(t);
            }
            return out;
        }
        match (head.file_name().map(|f| f.to_owned()), head.parent()) {
            (Some(f), Some(parent)) => {
                tail.push(f);
                head = parent.to_path_buf();
            }
            _ => return p.to_path_buf(),
        }
    }
}

/// `root/rel` created if missing, after checking that it resolves (symlinks followed)
/// to a folder inside `root`. `root` must be canonical.
pub fn checked_dir(root: &Path, rel: &RelPath) -> std::io::Result<PathBuf> {
    let dir = root.join(rel.as_str());
    let outside = |real: &Path| !real.starts_with(root) || real == root;
    let before = resolve_existing_prefix(&dir);
    if outside(&before) {
        return Err(std::io::Error::other(format!(
            "{} resolves to {}, outside the output root {}",
            dir.display(),
            before.display(),
            root.display()
        )));
    }
    std::fs::create_dir_all(&dir)?;
    let real = dir.canonicalize()?;
    if outside(&real) {
        return Err(std::io::Error::other(format!(
            "{} resolves to {}, outside the output root {}",
            dir.display(),
            real.display(),
            root.display()
        )));
    }
    Ok(dir)
}

/// The folder `root/rel` if it exists and resolves inside `root`, without creating it.
pub fn existing_dir(root: &Path, rel: &RelPath) -> Option<PathBuf> {
    let dir = root.join(rel.as_str());
    let real = dir.canonicalize().ok()?;
    (real.starts_with(root) && real != root && real.is_dir()).then_some(dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rel_paths_are_plain_names() {
        assert_eq!(RelPath::new("a/./b.obj").unwrap().as_str(), "a/b.obj");
        for bad in ["", "../a.obj", "/etc/passwd", "a/../../b", "."] {
            assert!(RelPath::new(bad).is_none(), "{bad:?}");
        }
        let r = RelPath::new("props/chair.obj").unwrap();
        assert_eq!(r.stem(), "chair");
        assert_eq!(r.output_rel().as_str(), "props/chair");
        assert_eq!(
            RelPath::new("a.b.ply").unwrap().output_rel().as_str(),
            "a.b"
        );
        let d = RelPath::new("props").unwrap();
        assert!(r.starts_with(&d) && !RelPath::new("propsx/a.obj").unwrap().starts_with(&d));
        let to = RelPath::new("furniture/old").unwrap();
        assert_eq!(
            r.rebase(&d, &to).unwrap().as_str(),
            "furniture/old/chair.obj"
        );
    }

    #[test]
    fn fnv1a_matches_the_reference_vectors() {
        // From the FNV reference test suite (64-bit FNV-1a).
        assert_eq!(RelPath("a".into()).stable_hash(), 0xaf63dc4c8601ec8c);
        assert_eq!(RelPath("foobar".into()).stable_hash(), 0x85944171f73967e8);
    }

    #[test]
    fn a_symlink_in_the_output_tree_is_refused() {
        let d = tempfile::tempdir().unwrap();
        let root = d.path().join("out");
        let elsewhere = d.path().join("elsewhere");
        std::fs::create_dir_all(&root).unwrap();
        std::fs::create_dir_all(&elsewhere).unwrap();
        std::os::unix::fs::symlink(&elsewhere, root.join("props")).unwrap();
        let root = root.canonicalize().unwrap();
        let e = checked_dir(&root, &RelPath::new("props/chair").unwrap()).unwrap_err();
        assert!(e.to_string().contains("outside the output root"), "{e}");
        assert!(
            !elsewhere.join("chair").exists(),
            "nothing created through the link"
        );
        assert!(checked_dir(&root, &RelPath::new("other/chair").unwrap()).is_ok());
    }
}
