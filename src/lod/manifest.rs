//! The LOD set's manifest (`NAME.lod.json`) and writing a whole set to a folder.
//!
//! The manifest lists the levels finest first, each with its face count, ring size,
//! frozen faces and Metro error (forward and backward mean, RMS and max, absolute and
//! relative to the original's bounding-box diagonal) and its screen-coverage switch
//! point, plus the settings, the tool version and the SHA-256 of the input that
//! produced it, and the files written. It is written last, so a manifest present
//! means all files it names were written.

use super::builder::{LodSet, Timings};
use super::export::{self, GltfContainer};
use super::predictor::FaceSource;
use crate::mesh::io::{self, write_atomic, Format};
use crate::mesh::material::Materials;
use crate::metro::Distances;
use crate::{Error, Mesh, Result};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::Path;

/// Value of [`Manifest::format`].
pub const MANIFEST_FORMAT: &str = "densify-lod-manifest";

/// The version manifests record in [`Tool::version`]: the crate's.
pub const TOOL_VERSION: &str = env!("CARGO_PKG_VERSION");

/// Output container of an LOD set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OutputFormat {
    /// One binary glTF with every level.
    Glb,
    /// One JSON glTF (+ `.bin`) with every level.
    Gltf,
    /// One OBJ per level, `NAME_LOD0.obj` …
    Obj,
}

impl OutputFormat {
    /// Parses `glb`, `gltf`, `obj`.
    pub fn parse(s: &str) -> Result<OutputFormat> {
        match s.to_ascii_lowercase().as_str() {
            "glb" => Ok(OutputFormat::Glb),
            "gltf" => Ok(OutputFormat::Gltf),
            "obj" => Ok(OutputFormat::Obj),
            _ => Err(Error::input(format!(
                "unknown output format {s:?} (use glb, gltf or obj)"
            ))),
        }
    }
}

/// The tool that wrote a manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Tool {
    /// "densify".
    pub name: String,
    /// Crate version.
    pub version: String,
}

/// What the set was built from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Input {
    /// File name (or "sample:bunny" for the embedded mesh).
    pub name: String,
    /// Faces of the input.
    pub faces: usize,
    /// Vertices of the input.
    pub vertices: usize,
    /// "sha256:" + hex digest of the input file's bytes.
    pub content_hash: String,
}

/// Errors in one unit, both directions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ErrorPair {
    /// Original → level.
    pub forward: Distances,
    /// Level → original.
    pub backward: Distances,
    /// max(forward.max, backward.max).
    pub hausdorff: f64,
}

/// Metro error of a level.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LevelError {
    /// In model units.
    pub absolute: ErrorPair,
    /// Divided by the original's bounding-box diagonal.
    pub relative: ErrorPair,
    /// That diagonal.
    pub bbox_diagonal: f64,
    /// Samples per direction.
    pub samples: u64,
}

/// One level of the manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LevelEntry {
    /// Level index, 0 = finest.
    pub level: usize,
    /// Faces of the level.
    pub faces: usize,
    /// Face count asked for.
    pub target_faces: usize,
    /// Vertices of the level.
    pub vertices: usize,
    /// Ring size n of the frozen set.
    pub ring: usize,
    /// Ring the rules asked for before the budget check.
    pub ring_requested: usize,
    /// Frozen faces (|F_n| of the input, all present unchanged in the level).
    pub frozen_faces: usize,
    /// Metro error against the original.
    pub error: LevelError,
    /// Screen-height fraction below which the next coarser level takes over.
    pub screen_coverage: f64,
    /// File holding the level (for glTF: the file holding all levels).
    pub file: String,
    /// Seconds to simplify to this level from the previous one.
    pub simplify_seconds: f64,
    /// Seconds to measure it.
    pub metro_seconds: f64,
}

/// The manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Always [`MANIFEST_FORMAT`].
    pub format: String,
    /// Format version, 1.
    pub version: u32,
    /// The tool.
    pub tool: Tool,
    /// The input.
    pub input: Input,
    /// Settings that produced the set.
    pub settings: serde_json::Value,
    /// Where the face counts came from.
    pub face_counts: serde_json::Value,
    /// Interest points detected.
    pub interest_points: usize,
    /// Detector and its parameters.
    pub detector: serde_json::Value,
    /// Levels, finest first.
    pub levels: Vec<LevelEntry>,
    /// Files written (relative to the manifest's folder), manifest excluded.
    pub files: Vec<String>,
    /// Seconds per stage.
    pub timings: serde_json::Value,
}

/// "sha256:" + hex digest of `bytes`.
pub fn content_hash(bytes: &[u8]) -> String {
    let d = Sha256::digest(bytes);
    let mut s = String::from("sha256:");
    for b in d {
        s.push_str(&format!("{b:02x}"));
    }
    s
}

/// Writes the levels in `format` and the manifest into `dir` (created if missing).
/// Returns the manifest.
pub fn write_set(
    set: &LodSet,
    dir: &Path,
    name: &str,
    format: OutputFormat,
    input: Input,
    settings: serde_json::Value,
) -> Result<Manifest> {
    write_set_with(set, dir, name, format, input, settings, Extras::default())
}

/// Extras of [`write_set_with`].
#[derive(Debug, Clone, Copy, Default)]
pub struct Extras<'a> {
    /// Lines (e.g. `mtllib x.mtl`) written at the top of every OBJ level; ignored for
    /// glTF.
    pub obj_preamble: &'a [String],
    /// Names of files the caller wrote into the folder beside the levels (material
    /// libraries, textures), listed in the manifest.
    pub files: &'a [String],
    /// Materials for glTF output (see [`export::gltf_document_with`]); ignored for OBJ.
    pub materials: Option<&'a Materials>,
}

/// [`write_set`] with [`Extras`].
pub fn write_set_with(
    set: &LodSet,
    dir: &Path,
    name: &str,
    format: OutputFormat,
    input: Input,
    settings: serde_json::Value,
    extras: Extras<'_>,
) -> Result<Manifest> {
    if name.is_empty() || name.contains(['/', '\\']) {
        return Err(Error::input(format!("bad output name {name:?}")));
    }
    std::fs::create_dir_all(dir).map_err(|source| Error::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let meshes: Vec<&Mesh> = set.levels.iter().map(|l| &l.result.mesh).collect();
    let coverage: Vec<f64> = set.levels.iter().map(|l| l.screen_coverage).collect();
    let rel = |p: &Path| p.file_name().unwrap().to_string_lossy().into_owned();
    let (files, level_files): (Vec<String>, Vec<String>) = match format {
        OutputFormat::Glb | OutputFormat::Gltf => {
            let (ext, c) = if format == OutputFormat::Glb {
                ("glb", GltfContainer::Glb)
            } else {
                ("gltf", GltfContainer::Gltf)
            };
            let path = dir.join(format!("{name}.{ext}"));
            let owned: Vec<Mesh> = meshes.iter().map(|m| (*m).clone()).collect();
            let none = Materials::default();
            let materials = extras.materials.unwrap_or(&none);
            let written = export::write_gltf_with(&path, c, name, &owned, &coverage, materials)?;
            let files: Vec<String> = written.iter().map(|p| rel(p)).collect();
            (files, vec![rel(&path); meshes.len()])
        }
        OutputFormat::Obj => {
            let mut files = Vec::new();
            for (i, m) in meshes.iter().enumerate() {
                let path = dir.join(format!("{name}_LOD{i}.obj"));
                let mut bytes: Vec<u8> = Vec::new();
                for l in extras.obj_preamble {
                    bytes.extend_from_slice(l.as_bytes());
                    bytes.push(b'\n');
                }
                bytes.extend(io::to_bytes(m, Format::Obj)?);
                write_atomic(&path, &bytes)?;
                files.push(rel(&path));
            }
            (files.clone(), files)
        }
    };
    let levels = set
        .levels
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let e = &l.error;
            LevelEntry {
                level: i,
                faces: l.result.mesh.face_count(),
                target_faces: l.spec.faces,
                vertices: l.result.mesh.vertex_count(),
                ring: l.spec.ring,
                ring_requested: l.ring_requested,
                frozen_faces: l.frozen_faces,
                error: LevelError {
                    absolute: ErrorPair {
                        forward: e.forward,
                        backward: e.backward,
                        hausdorff: e.hausdorff,
                    },
                    relative: ErrorPair {
                        forward: e.relative.forward,
                        backward: e.relative.backward,
                        hausdorff: e.relative.hausdorff,
                    },
                    bbox_diagonal: e.bbox_diagonal,
                    samples: e.samples.forward,
                },
                screen_coverage: l.screen_coverage,
                file: level_files[i].clone(),
                simplify_seconds: l.simplify_seconds,
                metro_seconds: l.metro_seconds,
            }
        })
        .collect();
    let manifest = Manifest {
        format: MANIFEST_FORMAT.into(),
        version: 1,
        tool: Tool {
            name: "densify".into(),
            version: TOOL_VERSION.into(),
        },
        input,
        settings,
        face_counts: serde_json::to_value(&set.face_source).unwrap_or_default(),
        interest_points: set.detection.vertices.len(),
        detector: serde_json::json!({ "name": set.detection.detector, "params": set.detection.params }),
        levels,
        files: files
            .into_iter()
            .chain(extras.files.iter().cloned())
            .collect(),
        timings: timings_json(&set.timings),
    };
    let text = serde_json::to_vec_pretty(&manifest).expect("manifest serialises");
    write_atomic(&dir.join(format!("{name}.lod.json")), &text)?;
    Ok(manifest)
}

/// An LOD set read back from the files [`write_set`] wrote.
#[derive(Debug, Clone)]
pub struct ReadSet {
    /// The manifest.
    pub manifest: Manifest,
    /// Where it was read from.
    pub manifest_path: std::path::PathBuf,
    /// The level meshes, LOD0 first.
    pub levels: Vec<Mesh>,
}

/// Reads an LOD set: `path` is its manifest (`NAME.lod.json`) or the folder holding
/// exactly one manifest. Levels come from the files the manifest names: one OBJ per
/// level, or the glTF/GLB holding all of them (level 0 is the scene node's mesh, the
/// others the meshes of the nodes its `MSFT_lod` extension lists, in order).
pub fn read_set(path: &Path) -> Result<ReadSet> {
    let io_err = |p: &Path, source| Error::Io {
        path: p.to_path_buf(),
        source,
    };
    let manifest_path = if path.is_dir() {
        let mut found: Vec<std::path::PathBuf> = std::fs::read_dir(path)
            .map_err(|e| io_err(path, e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.file_name()
                    .is_some_and(|n| n.to_string_lossy().ends_with(".lod.json"))
            })
            .collect();
        found.sort();
        match found.len() {
            1 => found.remove(0),
            0 => {
                return Err(Error::input(format!(
                    "{}: no LOD manifest (NAME.lod.json) in this folder",
                    path.display()
                )))
            }
            _ => {
                return Err(Error::input(format!(
                    "{}: several LOD manifests ({}); name one",
                    path.display(),
                    found
                        .iter()
                        .map(|p| p.file_name().unwrap_or_default().to_string_lossy())
                        .collect::<Vec<_>>()
                        .join(", ")
                )))
            }
        }
    } else {
        path.to_path_buf()
    };
    let bytes = std::fs::read(&manifest_path).map_err(|e| io_err(&manifest_path, e))?;
    let parse_err = |m: String| Error::Parse {
        path: manifest_path.clone(),
        line: None,
        message: m,
    };
    let manifest: Manifest = serde_json::from_slice(&bytes)
        .map_err(|e| parse_err(format!("not an LOD manifest: {e}")))?;
    if manifest.format != MANIFEST_FORMAT {
        return Err(parse_err(format!(
            "format is {:?}, expected {MANIFEST_FORMAT:?}",
            manifest.format
        )));
    }
    if manifest.levels.is_empty() {
        return Err(parse_err("the manifest lists no levels".into()));
    }
    let dir = manifest_path.parent().unwrap_or(Path::new("."));
    let mut levels = Vec::with_capacity(manifest.levels.len());
    let mut gltf_cache: Option<(String, Vec<Mesh>, Vec<usize>)> = None;
    for (i, entry) in manifest.levels.iter().enumerate() {
        if entry.file.contains(['/', '\\']) || entry.file.is_empty() || entry.file == ".." {
            return Err(parse_err(format!(
                "level {i} names the file {:?}, not a file in the manifest's folder",
                entry.file
            )));
        }
        let file = dir.join(&entry.file);
        let lower = entry.file.to_ascii_lowercase();
        if lower.ends_with(".glb") || lower.ends_with(".gltf") {
            if gltf_cache.as_ref().is_none_or(|(f, _, _)| *f != entry.file) {
                let meshes = io::read_gltf_meshes(&file)?;
                let order = lod_mesh_order(&file)?;
                gltf_cache = Some((entry.file.clone(), meshes, order));
            }
            let Some((_, meshes, order)) = &gltf_cache else {
                unreachable!("filled above")
            };
            let m = order.get(i).and_then(|&k| meshes.get(k)).ok_or_else(|| {
                Error::input(format!(
                    "{}: the manifest lists {} levels, the file holds {}",
                    file.display(),
                    manifest.levels.len(),
                    order.len()
                ))
            })?;
            levels.push(m.clone());
        } else {
            levels.push(io::read(&file)?);
        }
    }
    Ok(ReadSet {
        manifest,
        manifest_path,
        levels,
    })
}

/// Mesh indices of the levels of an LOD glTF: the first scene node's mesh, then
/// those of the nodes in its `MSFT_lod.ids` (one entry for a file without LODs).
pub fn lod_mesh_order(path: &Path) -> Result<Vec<usize>> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let doc: serde_json::Value = if bytes.starts_with(b"glTF") {
        export::parse_glb(&bytes)?.0
    } else {
        serde_json::from_slice(&bytes).map_err(|e| Error::Parse {
            path: path.to_path_buf(),
            line: None,
            message: format!("invalid glTF JSON: {e}"),
        })?
    };
    let bad = |m: &str| Error::Parse {
        path: path.to_path_buf(),
        line: None,
        message: m.to_string(),
    };
    let scene = doc["scene"].as_u64().unwrap_or(0) as usize;
    let root = doc["scenes"][scene]["nodes"][0]
        .as_u64()
        .ok_or_else(|| bad("the scene has no node"))? as usize;
    let mesh_of = |node: usize| -> Result<usize> {
        doc["nodes"][node]["mesh"]
            .as_u64()
            .map(|m| m as usize)
            .ok_or_else(|| bad(&format!("node {node} has no mesh")))
    };
    let mut order = vec![mesh_of(root)?];
    if let Some(ids) = doc["nodes"][root]["extensions"]["MSFT_lod"]["ids"].as_array() {
        for id in ids {
            let id = id
                .as_u64()
                .ok_or_else(|| bad("MSFT_lod.ids holds a non-index"))?;
            order.push(mesh_of(id as usize)?);
        }
    }
    Ok(order)
}

fn timings_json(t: &Timings) -> serde_json::Value {
    serde_json::to_value(t).unwrap_or_default()
}

/// Face source as JSON (for settings records).
pub fn face_source_json(f: &FaceSource) -> serde_json::Value {
    serde_json::to_value(f).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sha256_of_known_strings() {
        // FIPS 180-2 test vector.
        assert_eq!(
            content_hash(b"abc"),
            "sha256:ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }

    #[test]
    fn formats_parse() {
        assert_eq!(OutputFormat::parse("GLB").unwrap(), OutputFormat::Glb);
        assert!(OutputFormat::parse("fbx").is_err());
    }
}
