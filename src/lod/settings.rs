//! The settings of an LOD build, in one place for every front end: the `densify lod`
//! flags, the `[lod]` table of the daemon's config file and the `settings` record of
//! the manifest are all this struct.
//!
//! A new setting is one field here: its doc comment is the flag's help, its
//! `#[arg]` makes the flag, `#[serde(default)]` on the struct takes the default from
//! [`Default`] (a test checks that the flag defaults agree with it), and
//! [`LodSettings::options`] / [`LodSettings::manifest_settings`] say what it does and
//! how the manifest records it.
//!
//! [`build_folder`] builds a mesh's set and writes it into a folder: every file through
//! a temporary file in that folder and a rename, the manifest last, so a manifest
//! present means all files it names are complete.

use super::builder::{self, LodOptions, LodSet, MetroSampling, Preserve, Stage};
use super::importance::{WeightOptions, WeightSource};
use super::manifest::{self, content_hash, Input, Manifest, OutputFormat};
use super::predictor::{ModelFile, Predictor};
use crate::detect::{DetectorSpec, NgOptions};
use crate::mesh::io::write_atomic;
use crate::mesh::material::Materials;
use crate::{Error, Mesh, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Detectors the LOD builder can run: all of them.
pub use crate::detect::DETECTORS as LOD_DETECTORS;

/// Every setting of `densify lod` that changes what it writes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(deny_unknown_fields, default)]
pub struct LodSettings {
    /// Output format: glb, gltf or obj.
    #[arg(long, default_value = "glb", value_parser = parse_format)]
    pub format: OutputFormat,
    /// Number of levels when face counts are predicted.
    #[arg(long, default_value_t = 4)]
    pub levels: usize,
    /// Face counts, finest first, comma separated (default: predicted).
    #[arg(long, value_delimiter = ',')]
    pub faces: Option<Vec<usize>>,
    /// Ring size for all levels, or one per level, comma separated (default: the
    /// paper's rule by face count).
    #[arg(long, value_delimiter = ',')]
    pub ring: Option<Vec<usize>>,
    /// Face-count model file (default: the embedded model).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Interest-point detector: ng, learned, ms, sp, 3dh, 3ds, sdc, hks (random: 100
    /// vertices).
    #[arg(long, default_value = "learned")]
    pub detector: String,
    /// Detector options as a JSON object of option fields, e.g. '{"max_points":100}'
    /// (see the library's options structs; unknown fields are errors).
    #[arg(long, value_name = "JSON")]
    pub detector_options: Option<String>,
    /// Seed of the neural gas detector.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Neural gas nodes.
    #[arg(long, default_value_t = NgOptions::default().nodes)]
    pub nodes: usize,
    /// Metro samples per direction per level (0 = Metro's own 10 × the larger face
    /// count).
    #[arg(long, default_value_t = builder::DEFAULT_METRO_SAMPLES)]
    pub metro_samples: u64,
    /// Where Metro's samples go: `uniform` (area-uniform stratified face samples: mean
    /// and RMS within about 1 % of a dense run) or `metro` (Metro's own mix of every
    /// vertex, edge points and face lattices).
    #[arg(long, default_value = "uniform", value_parser = parse_sampling)]
    pub metro_sampling: MetroSampling,
    /// Also write a contact sheet of the levels, NAME_preview.png, beside them.
    #[arg(long)]
    pub preview: bool,
    /// How the surface around the interest points is kept: `freeze` (the n-ring faces
    /// come out bit-identical: the paper's method), `weight` (importance-weighted
    /// quadrics around them: the default) or `none` (plain quadric simplification).
    #[arg(long, default_value = "weight", value_name = "MODE")]
    pub preserve: String,
    /// With `--preserve weight`: radius of each point's weight bump, as a fraction of
    /// the bounding-box diagonal.
    #[arg(long, default_value_t = 0.05, value_name = "R")]
    pub weight_radius: f64,
    /// With `--preserve weight`: extra weight at a point (the weight is 1 + S there,
    /// 1 beyond the radius).
    #[arg(long, default_value_t = 8.0, value_name = "S")]
    pub weight_strength: f64,
    /// With `--weight-source field`: the power the detector's score is raised to
    /// before weighting (1: as it is; higher keeps its peaks and fades its broad
    /// plateaus).
    #[arg(long, default_value_t = 3.0, value_name = "P")]
    pub weight_sharpen: f64,
    /// With `--preserve weight`: `field` (the detector's per-vertex score; bumps
    /// around the points for detectors without one) or `points` (bumps around the
    /// interest points).
    #[arg(long, default_value = "field", value_name = "SOURCE")]
    pub weight_source: String,
}

impl Default for LodSettings {
    fn default() -> Self {
        LodSettings {
            format: OutputFormat::Glb,
            levels: 4,
            faces: None,
            ring: None,
            model: None,
            detector: "learned".into(),
            detector_options: None,
            seed: 0,
            nodes: NgOptions::default().nodes,
            metro_samples: builder::DEFAULT_METRO_SAMPLES,
            metro_sampling: MetroSampling::Uniform,
            preview: false,
            preserve: "weight".into(),
            weight_radius: 0.05,
            weight_strength: 8.0,
            weight_sharpen: 3.0,
            weight_source: "field".into(),
        }
    }
}

fn parse_format(s: &str) -> Result<OutputFormat> {
    OutputFormat::parse(s)
}

fn parse_sampling(s: &str) -> Result<MetroSampling> {
    MetroSampling::parse(s)
}

impl LodSettings {
    /// Checks the values a type cannot: a known detector, at least one level, face
    /// counts and rings that are not empty.
    pub fn validate(&self) -> Result<()> {
        if !LOD_DETECTORS.contains(&self.detector.as_str()) {
            return Err(Error::input(format!(
                "unknown LOD detector {:?} (known: {})",
                self.detector,
                LOD_DETECTORS.join(", ")
            )));
        }
        if self.levels == 0 {
            return Err(Error::input("levels: at least one level is needed"));
        }
        if self.faces.as_ref().is_some_and(Vec::is_empty) {
            return Err(Error::input(
                "faces: an empty list (leave it out to predict)",
            ));
        }
        if self.ring.as_ref().is_some_and(Vec::is_empty) {
            return Err(Error::input(
                "ring: an empty list (leave it out for the rule)",
            ));
        }
        self.preserve_mode()?;
        Ok(())
    }

    /// The detector these settings ask for: the neural gas with `seed` and `nodes`,
    /// or the named one with `detector_options` over its defaults.
    pub fn detector_spec(&self) -> Result<DetectorSpec> {
        if self.detector == "ng" && self.detector_options.is_none() {
            return Ok(NgOptions {
                seed: self.seed,
                nodes: self.nodes,
                ..NgOptions::default()
            }
            .into());
        }
        let options = self
            .detector_options
            .as_deref()
            .map(|t| {
                serde_json::from_str::<serde_json::Value>(t)
                    .map_err(|e| Error::input(format!("detector_options: not JSON: {e}")))
            })
            .transpose()?;
        DetectorSpec::from_name(&self.detector, self.seed, 100, options.as_ref())
    }

    /// The preservation mode these settings ask for.
    pub fn preserve_mode(&self) -> Result<Preserve> {
        match self.preserve.to_ascii_lowercase().as_str() {
            "none" => Ok(Preserve::None),
            "freeze" => Ok(Preserve::Freeze),
            "weight" => {
                let source = match self.weight_source.to_ascii_lowercase().as_str() {
                    "points" => WeightSource::Points,
                    "field" => WeightSource::Field,
                    other => {
                        return Err(Error::input(format!(
                            "weight_source: unknown source {other:?} (expected points or field)"
                        )))
                    }
                };
                let w = WeightOptions {
                    radius: self.weight_radius,
                    strength: self.weight_strength,
                    source,
                    sharpen: self.weight_sharpen,
                };
                w.check()?;
                Ok(Preserve::Weight(w))
            }
            other => Err(Error::input(format!(
                "preserve: unknown mode {other:?} (expected freeze, weight or none)"
            ))),
        }
    }

    /// The builder's options.
    pub fn options(&self) -> Result<LodOptions> {
        self.validate()?;
        Ok(LodOptions {
            levels: self.levels,
            faces: self.faces.clone(),
            rings: self.ring.clone(),
            detector: self.detector_spec()?,
            metro_samples: (self.metro_samples > 0).then_some(self.metro_samples),
            metro_sampling: self.metro_sampling,
            preserve: self.preserve_mode()?,
            ..LodOptions::default()
        })
    }

    /// The face-count predictor: the model file, or the embedded model.
    pub fn predictor(&self) -> Result<Predictor> {
        match &self.model {
            Some(p) => Ok(Predictor::Model(Box::new(ModelFile::read(p)?))),
            None => Predictor::embedded(),
        }
    }

    /// What the manifest records as `settings`: every setting, plus the fixed
    /// constants of the build. Two builds of the same input with equal records (and the
    /// same tool version) write the same levels.
    pub fn manifest_settings(&self) -> serde_json::Value {
        let opts = LodOptions::default();
        serde_json::json!({
            "levels": self.levels,
            "faces": self.faces,
            "ring": self.ring,
            "format": self.format,
            "model": self.model.as_ref().map(|p| p.display().to_string()).unwrap_or_else(|| "embedded".into()),
            "detector": self.detector,
            "detector_options": self.detector_options,
            "detector_seed": self.seed,
            "nodes": self.nodes,
            "metro_samples": self.metro_samples,
            "metro_sampling": self.metro_sampling,
            "preserve": self.preserve_mode().ok(),
            "preview": self.preview,
            "pixel_error": opts.pixel_error,
            "screen_height": opts.screen_height,
            "max_frozen_share": builder::MAX_FROZEN_SHARE,
            "simplify": format!("{:?}", opts.simplify),
        })
    }
}

/// A mesh to build from, with what the manifest records about it.
#[derive(Debug, Clone)]
pub struct SourceMesh {
    /// The mesh.
    pub mesh: Mesh,
    /// The input's name in the manifest (the path as given, or `sample:bunny`).
    pub name: String,
    /// "sha256:" + hex digest of the file's bytes.
    pub content_hash: String,
    /// Base name of the output files: the file stem.
    pub stem: String,
    /// For an OBJ file: its folder and its `mtllib` names, whose libraries (and
    /// textures) are copied beside the levels.
    material_libraries: Option<(PathBuf, Vec<String>)>,
    /// The materials glTF output carries (an OBJ's MTL converted, a glTF's own); empty
    /// when read for OBJ output, which copies the MTL libraries instead.
    materials: Materials,
}

impl SourceMesh {
    /// Reads and parses a mesh file, to be written as `output` (see
    /// [`SourceMesh::from_bytes`]).
    pub fn read(path: &Path, output: OutputFormat) -> Result<SourceMesh> {
        let bytes = std::fs::read(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        SourceMesh::from_bytes(&bytes, path, output)
    }

    /// Parses the bytes of the file at `path` (its format from the bytes and the
    /// extension; its name, stem, external buffers and material libraries from the
    /// path). For glTF or GLB `output`, which carries them, the materials are read
    /// too (an MTL parsed, its images loaded; a malformed MTL is an error); OBJ output
    /// copies the libraries as they are. A mesh without faces is refused, naming the
    /// file.
    pub fn from_bytes(bytes: &[u8], path: &Path, output: OutputFormat) -> Result<SourceMesh> {
        let mesh = crate::mesh::io::read_file_bytes(bytes, path)?;
        if let Some(f) = crate::mesh::no_faces(&mesh) {
            return Err(Error::input(format!("{}: {f}", path.display())));
        }
        let materials = match output {
            OutputFormat::Glb | OutputFormat::Gltf => crate::mesh::io::read_materials(path, bytes)?,
            OutputFormat::Obj => Materials::default(),
        };
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "mesh".into());
        let is_obj = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("obj"));
        let material_libraries = is_obj.then(|| {
            let text = String::from_utf8_lossy(bytes);
            let names = text
                .lines()
                .filter_map(|l| l.trim().strip_prefix("mtllib "))
                .map(|l| l.trim().to_string())
                .collect();
            (path.parent().unwrap_or(Path::new(".")).to_path_buf(), names)
        });
        Ok(SourceMesh {
            mesh,
            name: path.display().to_string(),
            content_hash: content_hash(bytes),
            stem,
            material_libraries,
            materials,
        })
    }

    /// The embedded sample mesh, the Stanford Bunny.
    pub fn sample() -> SourceMesh {
        SourceMesh {
            mesh: crate::sample::bunny(),
            name: "sample:bunny".into(),
            content_hash: content_hash(crate::sample::BUNNY_PLY),
            stem: "bunny".into(),
            material_libraries: None,
            materials: Materials::default(),
        }
    }
}

/// What [`build_folder`] built and wrote.
#[derive(Debug, Clone)]
pub struct Written {
    /// The manifest, as written.
    pub manifest: Manifest,
    /// The set.
    pub set: LodSet,
}

/// Builds the LOD set of `source` with `settings` and writes it into `dir` (created if
/// missing) as `densify lod` does: the levels, for OBJ the material libraries and
/// textures, and `NAME.lod.json` last. `name` defaults to the source's stem.
/// `progress` may cancel (returning false) until the files are written; nothing is
/// written then.
pub fn build_folder(
    source: &SourceMesh,
    settings: &LodSettings,
    dir: &Path,
    name: Option<&str>,
    progress: &mut dyn FnMut(Stage) -> bool,
) -> Result<Written> {
    let opts = settings.options()?;
    let predictor = settings.predictor()?;
    let set = builder::build(&source.mesh, &opts, &predictor, progress)?;
    let name = name.unwrap_or(&source.stem);
    let input = Input {
        name: source.name.clone(),
        faces: source.mesh.face_count(),
        vertices: source.mesh.vertex_count(),
        content_hash: source.content_hash.clone(),
    };
    let (preamble, mut copied) = match (&source.material_libraries, settings.format) {
        (Some((base, names)), OutputFormat::Obj) => copy_material_libraries(base, names, dir)?,
        _ => (Vec::new(), Vec::new()),
    };
    if settings.preview {
        copied.push(write_preview(&set, dir, name)?);
    }
    let manifest = manifest::write_set_with(
        &set,
        dir,
        name,
        settings.format,
        input,
        settings.manifest_settings(),
        manifest::Extras {
            obj_preamble: &preamble,
            files: &copied,
            materials: Some(&source.materials),
        },
    )?;
    Ok(Written { manifest, set })
}

/// Writes the contact sheet of the levels as `NAME_preview.png` into `dir` (before
/// the manifest, which then lists it) and returns its file name.
fn write_preview(set: &LodSet, dir: &Path, name: &str) -> Result<String> {
    let levels: Vec<&Mesh> = set.levels.iter().map(|l| &l.result.mesh).collect();
    let errors: Vec<f64> = set
        .levels
        .iter()
        .map(|l| l.error.relative.forward.mean)
        .collect();
    let opts = crate::render::SheetOptions {
        render: crate::render::RenderOptions {
            width: 0,
            height: 0,
            ..Default::default()
        },
        ..Default::default()
    };
    let img = crate::render::lod_preview(&levels, &errors, &opts)?;
    std::fs::create_dir_all(dir).map_err(|source| Error::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let file = format!("{name}_preview.png");
    img.write_png(&dir.join(&file))?;
    Ok(file)
}

/// Copies the material libraries `names` (relative to `base`) and the texture files
/// they name, when present, into `out`, and returns the `mtllib` lines for the level
/// files and the files copied.
fn copy_material_libraries(
    base: &Path,
    names: &[String],
    out: &Path,
) -> Result<(Vec<String>, Vec<String>)> {
    let mut copied = Vec::new();
    std::fs::create_dir_all(out).map_err(|source| Error::Io {
        path: out.to_path_buf(),
        source,
    })?;
    let mut lines = Vec::new();
    for rel in names {
        let src = base.join(rel);
        let Ok(mtl) = std::fs::read(&src) else {
            log::warn!(
                "material library {} not found; levels name their materials only",
                src.display()
            );
            continue;
        };
        let file = Path::new(rel)
            .file_name()
            .map(|f| f.to_owned())
            .unwrap_or_default();
        // Textures are referenced relative to the library: copy the ones that exist.
        let mtl_dir = src.parent().unwrap_or(Path::new("."));
        for t in String::from_utf8_lossy(&mtl).lines() {
            let t = t.trim();
            let key = t.split_whitespace().next().unwrap_or("");
            if key.starts_with("map_") || key == "bump" || key == "disp" || key == "decal" {
                if let Some(tex) = t.split_whitespace().last() {
                    let from = mtl_dir.join(tex);
                    let to = out.join(tex);
                    if from.is_file() && from.canonicalize().ok() != to.canonicalize().ok() {
                        if let Some(parent) = to.parent() {
                            std::fs::create_dir_all(parent).map_err(|source| Error::Io {
                                path: parent.to_path_buf(),
                                source,
                            })?;
                        }
                        let bytes = std::fs::read(&from).map_err(|source| Error::Io {
                            path: from.clone(),
                            source,
                        })?;
                        write_atomic(&to, &bytes)?;
                        copied.push(tex.to_string());
                    }
                }
            }
        }
        let dest = out.join(&file);
        if src.canonicalize().ok() != dest.canonicalize().ok() {
            write_atomic(&dest, &mtl)?;
            copied.push(file.to_string_lossy().into_owned());
        }
        lines.push(format!("mtllib {}", file.to_string_lossy()));
    }
    Ok((lines, copied))
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        settings: LodSettings,
    }

    #[test]
    fn flag_defaults_are_the_default() {
        let cli = Cli::try_parse_from(["lod"]).unwrap();
        assert_eq!(cli.settings, LodSettings::default());
    }

    #[test]
    fn config_defaults_are_the_default() {
        let s: LodSettings = serde_json::from_str("{}").unwrap();
        assert_eq!(s, LodSettings::default());
    }

    #[test]
    fn unknown_keys_and_values_are_named() {
        let e = serde_json::from_str::<LodSettings>(r#"{"levls": 3}"#).unwrap_err();
        assert!(e.to_string().contains("levls"), "{e}");
        let e = serde_json::from_str::<LodSettings>(r#"{"format": "fbx"}"#).unwrap_err();
        assert!(e.to_string().contains("fbx"), "{e}");
        let s: LodSettings = serde_json::from_str(r#"{"detector": "nope"}"#).unwrap();
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("nope") && e.contains("ng"), "{e}");
    }

    #[test]
    fn flags_and_config_agree() {
        let cli = Cli::try_parse_from([
            "lod",
            "--format",
            "OBJ",
            "--faces",
            "100,50",
            "--metro-sampling",
            "metro",
            "--seed",
            "3",
        ])
        .unwrap();
        let s: LodSettings = serde_json::from_str(
            r#"{"format": "obj", "faces": [100, 50], "metro_sampling": "metro", "seed": 3}"#,
        )
        .unwrap();
        assert_eq!(cli.settings, s);
        assert_eq!(s.manifest_settings()["format"], "obj");
        assert_eq!(s.manifest_settings()["metro_sampling"], "metro");
    }
}
