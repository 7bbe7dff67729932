//! Reading and writing mesh files: OBJ, glTF 2.0 / GLB, PLY, OFF (read and write) and
//! STL (read).
//!
//! # Vertex order
//!
//! Readers keep the file's vertex order (see [`crate::mesh`]): vertex `i` below
//! [`Mesh::file_vertex_count`] is the `i`-th vertex of the file — the `i`-th `v` line
//! of an OBJ, the `i`-th vertex row of a PLY or OFF, the `i`-th element of the position
//! accessors of a glTF with the primitives concatenated. STL has no shared vertices;
//! its reader merges bit-identical corner positions into vertices numbered by first
//! appearance. Writers keep the order they are given.
//!
//! # Robustness
//!
//! Every count a header claims is checked against what is left of the file before
//! anything is allocated by it, so a PLY that announces 10¹² faces fails at once.
//! Malformed input is an [`Error::Parse`] naming the file and, for text formats, the
//! 1-based line. NaN or infinite coordinates are loaded as they are: [`validate`]
//! reports them and algorithms reject them. [`write()`] writes to a temporary file in
//! the target folder and renames it into place, so a failed write never leaves a
//! partial file behind.
//!
//! [`validate`]: mod@crate::mesh::validate

mod gltf;
mod mtl;
mod obj;
mod off;
mod ply;
mod stl;
mod text;

pub use ply::PlyEncoding;

use crate::mesh::material::{ImageSet, Materials};
use crate::{Error, Mesh, Result};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A mesh file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Wavefront OBJ.
    Obj,
    /// glTF 2.0, JSON with embedded (`data:`) or external buffers.
    Gltf,
    /// glTF 2.0 binary container.
    Glb,
    /// Stanford PLY, ASCII or binary. Written as binary little endian.
    Ply,
    /// Object File Format (OFF, NOFF, COFF, STOFF ...).
    Off,
    /// STL, ASCII or binary. Read only.
    Stl,
}

impl Format {
    /// All formats, for listings.
    pub const ALL: [Format; 6] = [
        Format::Obj,
        Format::Gltf,
        Format::Glb,
        Format::Ply,
        Format::Off,
        Format::Stl,
    ];

    /// The format that a file name's extension names (case-insensitive).
    pub fn from_extension(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Some(match ext.as_str() {
            "obj" => Format::Obj,
            "gltf" => Format::Gltf,
            "glb" => Format::Glb,
            "ply" => Format::Ply,
            "off" => Format::Off,
            "stl" => Format::Stl,
            _ => return None,
        })
    }

    /// The format that a file's first bytes identify, if they do. OBJ and ASCII STL
    /// have no reliable signature and are recognised only loosely.
    pub fn sniff(bytes: &[u8]) -> Option<Format> {
        let head = &bytes[..bytes.len().min(512)];
        let trimmed = trim_start(head);
        if head.starts_with(b"glTF") {
            Some(Format::Glb)
        } else if head.starts_with(b"ply") && matches!(head.get(3), Some(b'\n' | b'\r')) {
            Some(Format::Ply)
        } else if off::is_off_keyword(first_token(trimmed)) {
            Some(Format::Off)
        } else if stl::is_binary(bytes)
            || (trimmed.starts_with(b"solid") && contains(bytes, b"facet"))
        {
            Some(Format::Stl)
        } else if trimmed.starts_with(b"{") {
            Some(Format::Gltf)
        } else if head
            .split(|&b| b == b'\n')
            .any(|l| l.starts_with(b"v ") || l.starts_with(b"f "))
        {
            Some(Format::Obj)
        } else {
            None
        }
    }

    /// Whether densify can write this format.
    pub fn can_write(self) -> bool {
        self != Format::Stl
    }

    /// The usual file extension.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Obj => "obj",
            Format::Gltf => "gltf",
            Format::Glb => "glb",
            Format::Ply => "ply",
            Format::Off => "off",
            Format::Stl => "stl",
        }
    }
}

/// Decides the format of a file from its content, then its extension.
///
/// A recognisable signature (PLY, GLB, OFF, binary STL) wins over the extension, since
/// it cannot be wrong; otherwise the extension decides, and without one the loose
/// content checks for OBJ, ASCII STL and glTF JSON.
pub fn detect(path: &Path, bytes: &[u8]) -> Result<Format> {
    let by_ext = Format::from_extension(path);
    let by_content = Format::sniff(bytes);
    match (by_content, by_ext) {
        (Some(c @ (Format::Ply | Format::Glb | Format::Off)), _) => Ok(c),
        (_, Some(e)) => Ok(e),
        (Some(c), None) => Ok(c),
        (None, None) => Err(parse_error(
            path,
            None,
            "unknown mesh format (expected .obj, .gltf, .glb, .ply, .off or .stl)",
        )),
    }
}

/// Reads a mesh file, choosing the format by content and extension (see [`detect`]).
pub fn read(path: &Path) -> Result<Mesh> {
    let bytes = fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let format = detect(path, &bytes)?;
    let base = path.parent().map(Path::to_path_buf);
    parse_with_base(&bytes, format, path, base.as_deref())
}

/// The materials of the mesh file at `path` whose content is `bytes` (see
/// [`crate::mesh::material`]): for an OBJ, those of the MTL libraries its `mtllib`
/// lines name, converted to glTF's metallic-roughness model (the rules are in the
/// `mtl` module's docs); for glTF/GLB, its own; none for the other formats. Files are
/// found relative to `path`; a library or texture that is missing, or an image that is
/// neither PNG nor JPEG, is left out with a warning. A malformed MTL is an
/// [`Error::Parse`] naming its line.
pub fn read_materials(path: &Path, bytes: &[u8]) -> Result<Materials> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    match detect(path, bytes)? {
        Format::Gltf | Format::Glb => gltf::read_materials(bytes, path, Some(dir)),
        Format::Obj => {
            let mut images = ImageSet::default();
            let mut materials = Vec::new();
            for (_, line) in text::lines(bytes) {
                let line = text::strip_comment(line);
                let mut tok = text::tokens(line);
                if tok.next() != Some(b"mtllib".as_slice()) {
                    continue;
                }
                let rest = String::from_utf8_lossy(line)
                    .trim()
                    .trim_start_matches("mtllib")
                    .trim()
                    .to_string();
                // One file name with spaces, or several separated by spaces.
                let files: Vec<String> = if dir.join(&rest).is_file() {
                    vec![rest]
                } else {
                    rest.split_whitespace().map(str::to_string).collect()
                };
                for f in files {
                    let lib = dir.join(f.replace('\\', "/"));
                    match fs::read(&lib) {
                        Ok(text) => materials.extend(mtl::parse(&text, &lib, &mut images)?),
                        Err(e) => log::warn!(
                            "{}: material library {}: {e}; its materials are left out",
                            path.display(),
                            lib.display()
                        ),
                    }
                }
            }
            Ok(Materials {
                materials,
                images: images.images,
            })
        }
        _ => Ok(Materials::default()),
    }
}

/// Parses the `bytes` read from the file at `path`: [`read()`] without reading the file
/// (for callers that also need its bytes), so a glTF's external buffers are found
/// beside it.
pub fn read_file_bytes(bytes: &[u8], path: &Path) -> Result<Mesh> {
    let format = detect(path, bytes)?;
    let base = path.parent().map(Path::to_path_buf);
    parse_with_base(bytes, format, path, base.as_deref())
}

/// Reads every mesh of a glTF or GLB file as a separate [`Mesh`], in document order
/// (an LOD file holds one mesh per level). Node transforms are applied as [`read`]
/// applies them.
pub fn read_gltf_meshes(path: &Path) -> Result<Vec<Mesh>> {
    let bytes = fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let format = detect(path, &bytes)?;
    if !matches!(format, Format::Gltf | Format::Glb) {
        return Err(parse_error(
            path,
            None,
            format!("not a glTF file (read as {format:?})"),
        ));
    }
    let base = path.parent().map(Path::to_path_buf);
    gltf::read_meshes(&bytes, path, base.as_deref())
}

/// Parses a mesh held in memory. `name` is used in error messages and for format
/// detection by extension; a glTF's external buffers cannot be resolved from memory
/// (only `data:` URIs and the GLB binary chunk are).
pub fn read_bytes(bytes: &[u8], name: &Path) -> Result<Mesh> {
    let format = detect(name, bytes)?;
    parse(bytes, format, name)
}

/// Parses a mesh held in memory in a known format. `name` is used in error messages.
pub fn parse(bytes: &[u8], format: Format, name: &Path) -> Result<Mesh> {
    parse_with_base(bytes, format, name, None)
}

fn parse_with_base(bytes: &[u8], format: Format, name: &Path, base: Option<&Path>) -> Result<Mesh> {
    if bytes.iter().all(u8::is_ascii_whitespace) {
        return Err(parse_error(name, None, "the file is empty"));
    }
    let mesh = match format {
        Format::Obj => obj::read(bytes, name)?,
        Format::Gltf | Format::Glb => gltf::read(bytes, name, base)?,
        Format::Ply => ply::read(bytes, name)?,
        Format::Off => off::read(bytes, name)?,
        Format::Stl => stl::read(bytes, name)?,
    };
    if mesh.positions.is_empty() {
        return Err(parse_error(
            name,
            None,
            format!("no vertices found (read as {format:?})"),
        ));
    }
    log::debug!(
        "{}: {:?}, {} vertices ({} in the file), {} faces",
        name.display(),
        format,
        mesh.vertex_count(),
        mesh.file_vertex_count,
        mesh.face_count()
    );
    Ok(mesh)
}

/// Writes a mesh in the format its extension names, atomically: the data goes to a
/// temporary file in the same folder, which is renamed over `path` only when complete.
pub fn write(path: &Path, mesh: &Mesh) -> Result<()> {
    let format = Format::from_extension(path).ok_or_else(|| {
        Error::input(format!(
            "{}: cannot tell the output format from the extension (use .obj, .gltf, .glb, .ply or .off)",
            path.display()
        ))
    })?;
    write_as(path, mesh, format)
}

/// Writes a mesh in a given format, atomically (see [`write()`]).
pub fn write_as(path: &Path, mesh: &Mesh, format: Format) -> Result<()> {
    let bytes = to_bytes(mesh, format)?;
    write_atomic(path, &bytes)
}

/// Encodes a mesh in a given format. PLY is encoded as binary little endian; use
/// [`to_ply_bytes`] for the others.
pub fn to_bytes(mesh: &Mesh, format: Format) -> Result<Vec<u8>> {
    check_writable(mesh)?;
    match format {
        Format::Obj => Ok(obj::write(mesh)),
        Format::Gltf => gltf::write(mesh, false),
        Format::Glb => gltf::write(mesh, true),
        Format::Ply => Ok(ply::write(mesh, PlyEncoding::BinaryLittleEndian)),
        Format::Off => Ok(off::write(mesh)),
        Format::Stl => Err(Error::input("writing STL is not supported")),
    }
}

/// Encodes a mesh as PLY with the given encoding.
pub fn to_ply_bytes(mesh: &Mesh, encoding: PlyEncoding) -> Result<Vec<u8>> {
    check_writable(mesh)?;
    Ok(ply::write(mesh, encoding))
}

/// Rejects meshes whose arrays disagree, so writers can index without checks, and
/// meshes with a fatal `validate` finding (a NaN or an infinity makes a file useless
/// downstream, so none is written).
fn check_writable(mesh: &Mesh) -> Result<()> {
    let n = mesh.positions.len();
    if n > u32::MAX as usize {
        return Err(Error::input("too many vertices to write"));
    }
    if let Some(ns) = &mesh.normals {
        if ns.len() != n {
            return Err(Error::input(format!(
                "cannot write: {} normals for {n} vertices",
                ns.len()
            )));
        }
    }
    if let Some(ts) = &mesh.uvs {
        if ts.len() != n {
            return Err(Error::input(format!(
                "cannot write: {} uvs for {n} vertices",
                ts.len()
            )));
        }
    }
    if let Some(g) = &mesh.face_groups {
        if g.len() != mesh.faces.len() {
            return Err(Error::input(format!(
                "cannot write: {} face groups for {} faces",
                g.len(),
                mesh.faces.len()
            )));
        }
        if let Some(&bad) = g.iter().find(|&&g| g as usize >= mesh.groups.len()) {
            return Err(Error::input(format!(
                "cannot write: face group {bad} does not exist ({} groups)",
                mesh.groups.len()
            )));
        }
    }
    if let Some((fi, v)) = crate::mesh::validate::index_out_of_range(&mesh.faces, n) {
        return Err(Error::input(format!(
            "cannot write: face {fi} refers to vertex {v}, but the mesh has {n} vertices"
        )));
    }
    match crate::mesh::first_fatal(mesh) {
        Some(f) => Err(Error::input(format!("cannot write: {f}"))),
        None => Ok(()),
    }
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename,
/// so `path` either keeps its old content or gets all of the new one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let io_err = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let file_name = path
        .file_name()
        .ok_or_else(|| Error::input(format!("{}: not a file name", path.display())))?;
    let tmp = unique_temp_name(&dir, file_name);
    let result = (|| -> std::io::Result<()> {
        let mut f = fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        drop(f);
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result.map_err(io_err)
}

fn unique_temp_name(dir: &Path, file_name: &std::ffi::OsStr) -> PathBuf {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut name = std::ffi::OsString::from(".");
    name.push(file_name);
    name.push(format!(".{}.{n}.tmp", std::process::id()));
    dir.join(name)
}

/// An [`Error::Parse`] for `path`.
pub(crate) fn parse_error(path: &Path, line: Option<usize>, message: impl Into<String>) -> Error {
    Error::Parse {
        path: path.to_path_buf(),
        line,
        message: message.into(),
    }
}

fn trim_start(b: &[u8]) -> &[u8] {
    let i = b
        .iter()
        .position(|c| !c.is_ascii_whitespace())
        .unwrap_or(b.len());
    &b[i..]
}

fn first_token(b: &[u8]) -> &[u8] {
    let end = b
        .iter()
        .position(|c| c.is_ascii_whitespace())
        .unwrap_or(b.len());
    &b[..end]
}

fn contains(hay: &[u8], needle: &[u8]) -> bool {
    hay.windows(needle.len()).any(|w| w == needle)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signature_beats_extension_and_extension_beats_loose_guesses() {
        let p = Path::new("x.obj");
        assert_eq!(detect(p, b"ply\nformat ascii 1.0\n").unwrap(), Format::Ply);
        assert_eq!(detect(p, b"OFF\n0 0 0\n").unwrap(), Format::Off);
        assert_eq!(detect(p, b"glTF\x02\0\0\0").unwrap(), Format::Glb);
        assert_eq!(detect(p, b"v 0 0 0\n").unwrap(), Format::Obj);
        assert_eq!(
            detect(Path::new("noext"), b"# c\nv 0 0 0\n").unwrap(),
            Format::Obj
        );
        assert_eq!(
            detect(Path::new("noext"), b"{\"asset\":{}}").unwrap(),
            Format::Gltf
        );
        assert!(detect(Path::new("noext"), b"hello").is_err());
    }

    #[test]
    fn a_face_index_out_of_range_is_not_written() {
        let m = Mesh::from_triangles(vec![[0.0; 3]; 3], vec![[0, 1, 2], [2, 1, 7]]);
        let e = check_writable(&m).unwrap_err().to_string();
        assert!(
            e.contains("cannot write: face 1 refers to vertex 7, but the mesh has 3 vertices"),
            "{e}"
        );
    }

    #[test]
    fn atomic_write_replaces_whole_file_and_leaves_no_temp() {
        let dir = std::env::temp_dir().join(format!("densify-atomic-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let p = dir.join("out.txt");
        write_atomic(&p, b"first").unwrap();
        write_atomic(&p, b"second").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"second");
        let names: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("out.txt")]);
        // Into a folder that does not exist: an error, nothing created.
        assert!(write_atomic(&dir.join("missing/out.txt"), b"x").is_err());
        fs::remove_dir_all(&dir).unwrap();
    }
}
