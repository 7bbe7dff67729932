//! `densify lod [MESH] [-o DIR] [--format glb|gltf|obj] [--levels K] [--faces a,b,c,d]
//! [--ring n | n0,n1,…]`: build an LOD set and write it with its manifest.

use densify::detect::NgOptions;
use densify::lod::builder::{self, LodOptions, Stage};
use densify::lod::manifest::{self, content_hash, Input, OutputFormat};
use densify::lod::predictor::{ModelFile, Predictor};
use densify::{Error, Result};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// Arguments of `densify lod`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Input mesh (default: the embedded sample mesh, the Stanford Bunny).
    pub mesh: Option<PathBuf>,
    /// Output folder.
    #[arg(short, long, default_value = "lods")]
    pub output: PathBuf,
    /// Output format: glb, gltf or obj.
    #[arg(long, default_value = "glb")]
    pub format: String,
    /// Base name of the output files (default: the input's file stem).
    #[arg(long)]
    pub name: Option<String>,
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
    /// Interest-point detector: ng, ms, sp, 3dh, 3ds, sdc, hks (random: 100 vertices).
    #[arg(long, default_value = "ng")]
    pub detector: String,
    /// Detector options as a JSON object of option fields, e.g. '{"epsilon":0.004}'
    /// (see the library's options structs; unknown fields are errors).
    #[arg(long, value_name = "JSON")]
    pub detector_options: Option<String>,
    /// Seed of the detector (ng, random).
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
    #[arg(long, default_value = "uniform")]
    pub metro_sampling: String,
    /// Print the manifest as JSON instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command.
pub fn run(args: Args) -> Result<()> {
    let format = OutputFormat::parse(&args.format)?;
    let metro_sampling = builder::MetroSampling::parse(&args.metro_sampling)?;
    let (mesh, input_name, hash, stem) = match &args.mesh {
        Some(p) => {
            let bytes = std::fs::read(p).map_err(|source| Error::Io {
                path: p.clone(),
                source,
            })?;
            let mesh = densify::mesh::io::read_bytes(&bytes, p)?;
            let stem = p
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "mesh".into());
            (mesh, p.display().to_string(), content_hash(&bytes), stem)
        }
        None => (
            densify::sample::bunny(),
            "sample:bunny".to_string(),
            content_hash(densify::sample::BUNNY_PLY),
            "bunny".to_string(),
        ),
    };
    let name = args.name.clone().unwrap_or(stem);
    let predictor = match &args.model {
        Some(p) => Predictor::Model(Box::new(ModelFile::read(p)?)),
        None => Predictor::embedded()?,
    };
    let opts = LodOptions {
        levels: args.levels,
        faces: args.faces.clone(),
        rings: args.ring.clone(),
        detector: if args.detector == "ng" && args.detector_options.is_none() {
            NgOptions {
                seed: args.seed,
                nodes: args.nodes,
                ..NgOptions::default()
            }
            .into()
        } else {
            crate::detect::spec(&args.detector, args.seed, args.detector_options.as_deref())?
        },
        metro_samples: (args.metro_samples > 0).then_some(args.metro_samples),
        metro_sampling,
        ..LodOptions::default()
    };
    let bar = if std::io::stderr().is_terminal() {
        let b = ProgressBar::new(1000);
        b.set_style(
            ProgressStyle::with_template("{spinner} {msg:<28} [{bar:30}] {elapsed}")
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        Some(b)
    } else {
        None
    };
    let set = builder::build(&mesh, &opts, &predictor, &mut |stage| {
        if let Some(b) = &bar {
            match stage {
                Stage::Detect => b.set_message("detecting interest points"),
                Stage::Simplify { level, done } => {
                    b.set_message(format!("simplifying to LOD{level}"));
                    b.set_position((done * 1000.0) as u64);
                }
                Stage::Measure { level } => b.set_message(format!("measuring LOD{level}")),
            }
        }
        true
    });
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let set = set?;
    let settings = serde_json::json!({
        "levels": set.levels.len(),
        "faces": args.faces,
        "ring": args.ring,
        "format": args.format.to_ascii_lowercase(),
        "model": args.model.as_ref().map(|p| p.display().to_string()).unwrap_or_else(|| "embedded".into()),
        "detector": args.detector,
        "detector_options": args.detector_options,
        "detector_seed": args.seed,
        "nodes": args.nodes,
        "metro_samples": args.metro_samples,
        "metro_sampling": metro_sampling,
        "pixel_error": opts.pixel_error,
        "screen_height": opts.screen_height,
        "max_frozen_share": builder::MAX_FROZEN_SHARE,
        "simplify": format!("{:?}", opts.simplify),
    });
    let input = Input {
        name: input_name,
        faces: mesh.face_count(),
        vertices: mesh.vertex_count(),
        content_hash: hash,
    };
    let (preamble, copied) = match (&args.mesh, format) {
        (Some(p), OutputFormat::Obj) => material_libraries(p, &args.output)?,
        _ => (Vec::new(), Vec::new()),
    };
    let m = manifest::write_set_with(
        &set,
        &args.output,
        &name,
        format,
        input,
        settings,
        manifest::Extras {
            obj_preamble: &preamble,
            files: &copied,
        },
    )?;
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&m).expect("manifest serialises")
        );
        return Ok(());
    }
    println!(
        "{}: {} faces, {} interest points ({:.1} s), face counts: {}",
        m.input.name,
        m.input.faces,
        m.interest_points,
        set.timings.detect,
        match &set.face_source {
            densify::lod::predictor::FaceSource::Given => "given".to_string(),
            densify::lod::predictor::FaceSource::Predicted { estimator, .. } =>
                format!("predicted ({estimator})"),
            densify::lod::predictor::FaceSource::Midpoints { reason } =>
                format!("sub-range midpoints ({reason})"),
        }
    );
    println!(
        "{:<5} {:>7} {:>4} {:>7} {:>11} {:>11} {:>8} {:>7}",
        "level", "faces", "ring", "frozen", "mean err", "hausdorff", "switch", "time s"
    );
    for l in &m.levels {
        println!(
            "LOD{:<2} {:>7} {:>4} {:>7} {:>10.5}% {:>10.4}% {:>8.3} {:>7.2}",
            l.level,
            l.faces,
            l.ring,
            l.frozen_faces,
            100.0 * l.error.relative.forward.mean,
            100.0 * l.error.relative.hausdorff,
            l.screen_coverage,
            l.simplify_seconds + l.metro_seconds
        );
    }
    println!(
        "errors relative to the bounding-box diagonal; total {:.1} s; wrote {} + {}.lod.json to {}",
        set.timings.total,
        m.files.join(", "),
        name,
        args.output.display()
    );
    Ok(())
}

/// For an OBJ input: copies its material libraries (and the texture files they name, when
/// present) into `out` and returns the `mtllib` lines for the level files, so the
/// levels keep their materials. Other inputs: none.
fn material_libraries(input: &Path, out: &Path) -> Result<(Vec<String>, Vec<String>)> {
    let is_obj = input
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("obj"));
    if !is_obj {
        return Ok((Vec::new(), Vec::new()));
    }
    let mut copied = Vec::new();
    let text = String::from_utf8_lossy(&std::fs::read(input).map_err(|source| Error::Io {
        path: input.to_path_buf(),
        source,
    })?)
    .into_owned();
    let base = input.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(out).map_err(|source| Error::Io {
        path: out.to_path_buf(),
        source,
    })?;
    let mut lines = Vec::new();
    for l in text
        .lines()
        .filter_map(|l| l.trim().strip_prefix("mtllib "))
    {
        let rel = l.trim();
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
                        densify::mesh::io::write_atomic(&to, &bytes)?;
                        copied.push(tex.to_string());
                    }
                }
            }
        }
        let dest = out.join(&file);
        if src.canonicalize().ok() != dest.canonicalize().ok() {
            densify::mesh::io::write_atomic(&dest, &mtl)?;
            copied.push(file.to_string_lossy().into_owned());
        }
        lines.push(format!("mtllib {}", file.to_string_lossy()));
    }
    Ok((lines, copied))
}
