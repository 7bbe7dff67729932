//! The detector study of Cretu & Payeur (their Fig. 7), on the interest point
//! benchmark's models: how much each detector's interest points cost or gain when they
//! steer the simplification.
//!
//! Reference: Cretu & Payeur, "Selectively densified 3D object models" §IV, Fig. 7
//! (a) mean error over the levels 1500, 3500, 5500, 7500 and 15000 faces, (b) number of
//! interest points, (c) error against the ring size n = 1..4 at 15000 faces; extended
//! with the error where people look ([`super::roi`]) and the benchmark's FNE / FPE /
//! WME ([`super::evaluate`]).
//!
//! Outline, per model (models in parallel, detectors of a model in turn):
//! 1. every detector of [`DETECTORS`] runs once (or its detection is read from the
//!    cache, keyed by the detector's options and the mesh file's content hash); the
//!    random baseline draws as many vertices as the neural gas found;
//! 2. plain quadric simplification ("ss": [`Preserve::None`], ring 0, no points) at the
//!    paper's levels below the model's face count, and at the ring-sweep count;
//! 3. per detector, the LOD builder frozen with the paper's ring rule
//!    ([`crate::lod::levels::paper_ring`], lowered where the frozen set would take over
//!    half a level's budget) at the same levels: Metro's forward mean error relative to
//!    the diagonal per level, averaged; the same with the product's default
//!    preservation mode ([`LodSettings::default`]), and rings 1..4 at the ring-sweep
//!    count;
//! 4. the error inside the benchmark's marked regions against plain simplification at
//!    the same face counts ([`roi::compare`]), for the freeze and the default mode;
//! 5. FNE / FPE / WME at r = 0.03, 0.05, 0.08 of the geodesic diameter.
//!
//! Levels form one chain per build (each level simplifies the finer one, as in
//! `densify lod`); the paper does not say whether its levels were built separately.
//! The ring sweep uses 15000 faces on meshes with more and half the faces on the
//! others. Metro uses area-uniform stratified face samples, `samples` per direction
//! and level.

pub mod plot;
pub mod report;

use super::roi::{self, ModelRoi, RoiSummary};
use super::{evaluate, select_models, Dataset, EdgeGraph, ModelFiles, Scores};
use crate::detect::{Detection, DetectorSpec, DETECTORS};
use crate::lod::builder::{self, LodOptions, LodSet, Preserve};
use crate::lod::levels::round_even;
use crate::lod::manifest::content_hash;
use crate::lod::predictor::Predictor;
use crate::lod::settings::LodSettings;
use crate::mesh::io::write_atomic;
use crate::metro::MetroSampling;
use crate::{Error, Mesh, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The paper's levels, finest first; a model gets those below its face count.
pub const LEVELS: [usize; 5] = [15000, 7500, 5500, 3500, 1500];
/// Ring sizes of the sweep.
pub const RINGS: [usize; 4] = [1, 2, 3, 4];
/// Face count of the ring sweep on meshes with more faces.
pub const RING_FACES: usize = 15000;
/// Localisation radii of the benchmark scores.
pub const RADII: [f64; 3] = [0.03, 0.05, 0.08];
/// Name of the plain-simplification row.
pub const PLAIN: &str = "ss";

/// Settings of the study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyOptions {
    /// Ground-truth set.
    pub dataset: Dataset,
    /// σ level of the ground truth.
    pub sigma_index: u32,
    /// Least number of subjects behind a ground-truth point.
    pub min_subjects: u32,
    /// ROI radius as a fraction of the bounding-box diagonal.
    pub roi_radius: f64,
    /// Metro's area-uniform samples per direction and level (and of the ROI measure).
    pub samples: u64,
    /// Detectors (all of [`DETECTORS`] when empty).
    pub detectors: Vec<String>,
    /// Models (all when empty).
    pub models: Vec<String>,
    /// Seed of the neural gas and the random baseline.
    pub seed: u64,
    /// Folder of cached detections (none when `None`).
    pub cache: Option<PathBuf>,
}

impl Default for StudyOptions {
    fn default() -> Self {
        let r = roi::RoiOptions::default();
        StudyOptions {
            dataset: r.dataset,
            sigma_index: r.sigma_index,
            min_subjects: r.min_subjects,
            roi_radius: r.radius,
            samples: 100_000,
            detectors: Vec::new(),
            models: Vec::new(),
            seed: 0,
            cache: None,
        }
    }
}

/// One level of a build.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LevelError {
    /// Face count asked for.
    pub faces: usize,
    /// Faces reached.
    pub faces_out: usize,
    /// Ring size the rule asked for.
    pub ring_requested: usize,
    /// Ring size used (lowered when the frozen set would take over half the budget).
    pub ring: usize,
    /// Frozen input faces.
    pub frozen_faces: usize,
    /// Metro's forward mean error relative to the bounding-box diagonal.
    pub error: f64,
}

/// One detector (or plain simplification) on one model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Model name.
    pub model: String,
    /// Faces of the model.
    pub faces: usize,
    /// Detector name, or [`PLAIN`].
    pub detector: String,
    /// Why the detector gave nothing to measure (its error), if so.
    pub failed: Option<String>,
    /// Interest points (0 for plain simplification).
    pub points: usize,
    /// Detection seconds (as measured when the detection was made, also when cached).
    pub detect_seconds: f64,
    /// Whether the detection came from the cache.
    pub cached: bool,
    /// Frozen with the paper's ring rule, at the levels below the face count, finest
    /// first.
    pub levels: Vec<LevelError>,
    /// Mean of the levels' errors (`None` without levels).
    pub mean_error: Option<f64>,
    /// Face count of the ring sweep.
    pub ring_faces: usize,
    /// Error at `ring_faces` per ring size of [`RINGS`] (one entry with ring 0 for
    /// plain simplification).
    pub rings: Vec<LevelError>,
    /// The error where people look, frozen with the paper's rule (`None` without
    /// ground truth or levels).
    pub roi_freeze: Option<ModelRoi>,
    /// The same with the product's default preservation mode.
    pub roi_default: Option<ModelRoi>,
    /// FNE / FPE / WME at [`RADII`] (`None` without ground truth).
    pub scores: Option<Scores>,
}

/// One detector over all models.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DetectorSummary {
    /// Detector name, or [`PLAIN`].
    pub detector: String,
    /// Models with a result.
    pub models: usize,
    /// Models where the detector failed.
    pub failed: usize,
    /// Mean over the models of the mean error over the levels.
    pub mean_error: Option<f64>,
    /// Mean number of interest points.
    pub mean_points: f64,
    /// Levels measured with the paper's rings, and how many of them had their ring
    /// lowered (the frozen set would have taken over half the budget).
    pub levels: (usize, usize),
    /// Mean error per ring size, `(ring, error)`.
    pub rings: Vec<(usize, f64)>,
    /// Per ring size, on how many models it was lowered, `(ring, models)`.
    pub rings_lowered: Vec<(usize, usize)>,
    /// Error where people look, freeze.
    pub roi_freeze: Option<RoiSummary>,
    /// Error where people look, the default mode.
    pub roi_default: Option<RoiSummary>,
    /// Models with benchmark scores.
    pub scored_models: usize,
    /// Mean FNE per radius of [`RADII`] (empty without scores).
    pub fne: Vec<f64>,
    /// Mean FPE per radius.
    pub fpe: Vec<f64>,
    /// Mean WME per radius.
    pub wme: Vec<f64>,
}

/// A whole study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyReport {
    /// Settings.
    pub options: StudyOptions,
    /// The product's default preservation mode, as measured in `roi_default`.
    pub default_preserve: Preserve,
    /// Detectors studied, in order (plain simplification not included).
    pub detectors: Vec<String>,
    /// One row per model and detector, plain simplification first on each model.
    pub rows: Vec<Row>,
    /// Models without ground truth at these settings (no ROI or scores).
    pub without_ground_truth: Vec<String>,
    /// Per detector, plain simplification first.
    pub summaries: Vec<DetectorSummary>,
    /// Wall-clock seconds of the run.
    pub seconds: f64,
}

/// The paper's levels below `faces`, finest first.
pub fn levels_for(faces: usize) -> Vec<usize> {
    LEVELS.iter().copied().filter(|&l| l < faces).collect()
}

/// The ring sweep's face count: [`RING_FACES`] on meshes with more faces, half the
/// faces (even) on the others.
pub fn ring_faces_for(faces: usize) -> usize {
    if faces > RING_FACES {
        RING_FACES
    } else {
        round_even(faces as f64 / 2.0).min(faces.saturating_sub(1))
    }
}

/// The detectors `names` asks for, in [`DETECTORS`] order (all when empty).
pub fn select_detectors(names: &[String]) -> Result<Vec<String>> {
    if let Some(n) = names.iter().find(|n| !DETECTORS.contains(&n.as_str())) {
        return Err(Error::input(format!(
            "unknown detector {n:?} (known: {})",
            DETECTORS.join(", ")
        )));
    }
    Ok(DETECTORS
        .iter()
        .filter(|d| names.is_empty() || names.iter().any(|n| n == *d))
        .map(|d| d.to_string())
        .collect())
}

/// Runs the study on the benchmark folder `dir`. `progress(model)` is called as each
/// model is done (from the worker threads).
pub fn run(
    dir: &Path,
    options: &StudyOptions,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<StudyReport> {
    let t0 = Instant::now();
    if options.samples == 0 {
        return Err(Error::input("samples: at least one Metro sample is needed"));
    }
    if !(options.roi_radius > 0.0 && options.roi_radius.is_finite()) {
        return Err(Error::input(format!(
            "ROI radius must be a positive fraction of the diagonal, got {}",
            options.roi_radius
        )));
    }
    let detectors = select_detectors(&options.detectors)?;
    let models = select_models(dir, options.dataset, &options.models)?;
    if let Some(c) = &options.cache {
        std::fs::create_dir_all(c).map_err(|e| Error::Io {
            path: c.clone(),
            source: e,
        })?;
    }
    let default_preserve = LodSettings::default().options()?.preserve;
    let per_model: Vec<Result<(Vec<Row>, bool)>> = models
        .par_iter()
        .map(|m| {
            let r = study_model(m, options, &detectors, default_preserve);
            progress(&m.name);
            r
        })
        .collect();
    let mut rows = Vec::new();
    let mut without_ground_truth = Vec::new();
    for (m, r) in models.iter().zip(per_model) {
        let (r, has_gt) = r?;
        if !has_gt {
            without_ground_truth.push(m.name.clone());
        }
        rows.extend(r);
    }
    let summaries = std::iter::once(PLAIN.to_string())
        .chain(detectors.iter().cloned())
        .map(|d| summarise(&d, &rows))
        .collect();
    Ok(StudyReport {
        options: options.clone(),
        default_preserve,
        detectors,
        rows,
        without_ground_truth,
        summaries,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// The shared builder settings: Metro's samples, area-uniform.
fn base_options(options: &StudyOptions) -> LodOptions {
    LodOptions {
        metro_samples: Some(options.samples),
        metro_sampling: MetroSampling::Uniform,
        ..LodOptions::default()
    }
}

fn build(mesh: &Mesh, opts: &LodOptions) -> Result<LodSet> {
    builder::build(mesh, opts, &Predictor::Midpoints, &mut |_| true)
}

fn level_errors(set: &LodSet) -> Vec<LevelError> {
    set.levels
        .iter()
        .map(|l| LevelError {
            faces: l.spec.faces,
            faces_out: l.result.faces_out,
            ring_requested: l.ring_requested,
            ring: l.spec.ring,
            frozen_faces: l.frozen_faces,
            error: l.error.relative.forward.mean,
        })
        .collect()
}

fn mean(v: impl Iterator<Item = f64>) -> Option<f64> {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    (n > 0).then(|| s / n as f64)
}

/// What one model's rows share: the mesh, its ground truth and the plain builds.
struct ModelContext<'a> {
    files: &'a ModelFiles,
    mesh: Mesh,
    hash: String,
    levels: Vec<usize>,
    ring_faces: usize,
    centres: Vec<[f32; 3]>,
    gt: Vec<super::GtPoint>,
    graph: Option<(EdgeGraph, f64)>,
    plain: Option<LodSet>,
    options: &'a StudyOptions,
}

impl ModelContext<'_> {
    fn named(&self) -> impl Fn(Error) -> Error + '_ {
        move |e| Error::input(format!("{}: {e}", self.files.name))
    }

    /// ROI comparison of `set` against the plain levels (`None` without ground truth).
    fn roi(&self, set: &LodSet) -> Result<Option<ModelRoi>> {
        let (Some(plain), false) = (&self.plain, self.centres.is_empty()) else {
            return Ok(None);
        };
        let mut m = roi::compare(
            &self.files.name,
            &self.mesh,
            &self.centres,
            self.options.roi_radius,
            self.options.samples,
            set,
            plain,
        )
        .map_err(self.named())?;
        m.ground_truth = self.gt.len();
        m.seconds = set.timings.total;
        Ok(Some(m))
    }

    fn row(&self, detector: &str) -> Row {
        Row {
            model: self.files.name.clone(),
            faces: self.mesh.face_count(),
            detector: detector.to_string(),
            failed: None,
            points: 0,
            detect_seconds: 0.0,
            cached: false,
            levels: Vec::new(),
            mean_error: None,
            ring_faces: self.ring_faces,
            rings: Vec::new(),
            roi_freeze: None,
            roi_default: None,
            scores: None,
        }
    }
}

/// The rows of one model, and whether it has ground truth.
fn study_model(
    files: &ModelFiles,
    options: &StudyOptions,
    detectors: &[String],
    default_preserve: Preserve,
) -> Result<(Vec<Row>, bool)> {
    let bytes = std::fs::read(&files.mesh).map_err(|e| Error::Io {
        path: files.mesh.clone(),
        source: e,
    })?;
    let mesh = crate::mesh::io::read_bytes(&bytes, &files.mesh)?;
    let gt = files.ground_truth_points(
        options.sigma_index,
        options.min_subjects,
        mesh.positions.len(),
    )?;
    let faces = mesh.face_count();
    let mut cx = ModelContext {
        files,
        hash: content_hash(&bytes),
        levels: levels_for(faces),
        ring_faces: ring_faces_for(faces),
        centres: roi::centres(&mesh, &gt),
        graph: None,
        plain: None,
        gt,
        mesh,
        options,
    };
    if !cx.gt.is_empty() {
        let g = EdgeGraph::from_mesh(&cx.mesh).map_err(cx.named())?;
        let d = g.diameter();
        cx.graph = Some((g, d));
    }
    let base = base_options(options);
    // Plain simplification at the levels and at the ring sweep's count.
    let mut ss = cx.row(PLAIN);
    if !cx.levels.is_empty() {
        let o = roi::plain_options(&cx.mesh, &cx.levels, &base).map_err(cx.named())?;
        let plain = build(&cx.mesh, &o).map_err(cx.named())?;
        ss.levels = level_errors(&plain);
        ss.mean_error = mean(ss.levels.iter().map(|l| l.error));
        cx.plain = Some(plain);
        if let Some(plain) = &cx.plain {
            ss.roi_freeze = cx.roi(plain)?;
            ss.roi_default = ss.roi_freeze.clone();
        }
    }
    let o = roi::plain_options(&cx.mesh, &[cx.ring_faces], &base).map_err(cx.named())?;
    ss.rings = level_errors(&build(&cx.mesh, &o).map_err(cx.named())?);
    let mut rows = vec![ss];
    // The neural gas first: the random baseline takes its count.
    let mut ng_count = None;
    let needs_ng = detectors.iter().any(|d| d == "random");
    for name in DETECTORS
        .iter()
        .filter(|d| detectors.iter().any(|n| n == *d) || (**d == "ng" && needs_ng))
    {
        let count = ng_count.unwrap_or(0);
        let spec = DetectorSpec::from_name(name, options.seed, count, None)?;
        let (detection, cached) = detect_cached(&cx, &spec);
        if *name == "ng" {
            ng_count = detection.as_ref().ok().map(|d| d.vertices.len());
            if !detectors.iter().any(|n| n == "ng") {
                continue;
            }
        }
        let mut row = cx.row(name);
        row.cached = cached;
        match detection {
            Ok(d) => {
                detector_row(&cx, &base, default_preserve, d, &mut row)?;
            }
            Err(e) => row.failed = Some(e.to_string()),
        }
        rows.push(row);
    }
    let has_gt = !cx.gt.is_empty();
    Ok((rows, has_gt))
}

/// Fills `row` with the builds and measures of one detection.
fn detector_row(
    cx: &ModelContext,
    base: &LodOptions,
    default_preserve: Preserve,
    d: Detection,
    row: &mut Row,
) -> Result<()> {
    row.points = d.vertices.len();
    row.detect_seconds = d.seconds;
    if let Some((graph, diameter)) = &cx.graph {
        let v = d.vertices.clone();
        row.scores = Some(evaluate(graph, *diameter, &cx.gt, &v, &RADII));
    }
    let with = |faces: Vec<usize>, rings: Option<Vec<usize>>, preserve: Preserve| LodOptions {
        faces: Some(faces),
        rings,
        detection: Some(d.clone()),
        preserve,
        ..base.clone()
    };
    if !cx.levels.is_empty() {
        let o = with(cx.levels.clone(), None, Preserve::Freeze);
        let set = build(&cx.mesh, &o).map_err(cx.named())?;
        row.levels = level_errors(&set);
        row.mean_error = mean(row.levels.iter().map(|l| l.error));
        row.roi_freeze = cx.roi(&set)?;
        row.roi_default = if default_preserve == Preserve::Freeze {
            row.roi_freeze.clone()
        } else {
            let o = with(cx.levels.clone(), None, default_preserve);
            cx.roi(&build(&cx.mesh, &o).map_err(cx.named())?)?
        };
    }
    for &n in &RINGS {
        let o = with(vec![cx.ring_faces], Some(vec![n]), Preserve::Freeze);
        let set = build(&cx.mesh, &o).map_err(cx.named())?;
        row.rings.extend(level_errors(&set));
    }
    Ok(())
}

/// A cached detection: the key it was made under, and the detection.
#[derive(Serialize, Deserialize)]
struct CacheEntry {
    key: String,
    detection: Detection,
}

/// Runs `spec` on the model, or reads its detection from the cache. The key covers
/// the library version, the mesh file's bytes and the detector's options.
fn detect_cached(cx: &ModelContext, spec: &DetectorSpec) -> (Result<Detection>, bool) {
    let key =
        content_hash(format!("{} {} {spec:?}", env!("CARGO_PKG_VERSION"), cx.hash).as_bytes());
    let path = cx.options.cache.as_ref().map(|c| {
        c.join(format!(
            "{}.{}.{}.json",
            cx.files.name,
            spec.name(),
            &key["sha256:".len()..][..16]
        ))
    });
    if let Some(p) = &path {
        if let Ok(text) = std::fs::read_to_string(p) {
            match serde_json::from_str::<CacheEntry>(&text) {
                // The builder checks the vertices against the mesh again.
                Ok(e) if e.key == key => return (Ok(e.detection), true),
                Ok(_) => log::warn!("{}: stale cache entry, detecting again", p.display()),
                Err(e) => log::warn!(
                    "{}: unreadable cache entry ({e}), detecting again",
                    p.display()
                ),
            }
        }
    }
    let d = spec
        .build()
        .detect(&cx.mesh)
        .map_err(|e| Error::input(format!("{}: {}: {e}", cx.files.name, spec.name())));
    if let (Ok(det), Some(p)) = (&d, &path) {
        let entry = CacheEntry {
            key,
            detection: det.clone(),
        };
        let json = serde_json::to_vec(&entry).expect("JSON of plain values");
        if let Err(e) = write_atomic(p, &json) {
            log::warn!("{}: cannot cache the detection: {e}", p.display());
        }
    }
    (d, false)
}

fn summarise(detector: &str, rows: &[Row]) -> DetectorSummary {
    let mine: Vec<&Row> = rows.iter().filter(|r| r.detector == detector).collect();
    let ok: Vec<&Row> = mine
        .iter()
        .copied()
        .filter(|r| r.failed.is_none())
        .collect();
    let rings: Vec<usize> = {
        let mut v: Vec<usize> = ok
            .iter()
            .flat_map(|r| r.rings.iter().map(|l| l.ring_requested))
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    let roi_of = |f: &dyn Fn(&Row) -> &Option<ModelRoi>| {
        let m: Vec<ModelRoi> = ok.iter().filter_map(|r| f(r).clone()).collect();
        let levels: usize = m.iter().map(|m| m.levels.len()).sum();
        (levels > 0).then(|| roi::summarise(&m))
    };
    let scored: Vec<&Scores> = ok.iter().filter_map(|r| r.scores.as_ref()).collect();
    let per_radius = |f: &dyn Fn(&Scores) -> &Vec<f64>| -> Vec<f64> {
        if scored.is_empty() {
            return Vec::new();
        }
        (0..RADII.len())
            .map(|i| scored.iter().map(|s| f(s)[i]).sum::<f64>() / scored.len() as f64)
            .collect()
    };
    DetectorSummary {
        detector: detector.to_string(),
        models: ok.len(),
        failed: mine.len() - ok.len(),
        mean_error: mean(ok.iter().filter_map(|r| r.mean_error)),
        mean_points: mean(ok.iter().map(|r| r.points as f64)).unwrap_or(0.0),
        rings: rings
            .iter()
            .filter_map(|&n| {
                mean(ok.iter().flat_map(|r| {
                    r.rings
                        .iter()
                        .filter(move |l| l.ring_requested == n)
                        .map(|l| l.error)
                }))
                .map(|e| (n, e))
            })
            .collect(),
        levels: (
            ok.iter().map(|r| r.levels.len()).sum(),
            ok.iter()
                .flat_map(|r| &r.levels)
                .filter(|l| l.ring < l.ring_requested)
                .count(),
        ),
        rings_lowered: rings
            .iter()
            .map(|&n| {
                let k = ok
                    .iter()
                    .filter(|r| r.rings.iter().any(|l| l.ring_requested == n && l.ring < n))
                    .count();
                (n, k)
            })
            .collect(),
        roi_freeze: roi_of(&|r| &r.roi_freeze),
        roi_default: roi_of(&|r| &r.roi_default),
        scored_models: scored.len(),
        fne: per_radius(&|s| &s.fne),
        fpe: per_radius(&|s| &s.fpe),
        wme: per_radius(&|s| &s.wme),
    }
}

#[cfg(test)]
mod tests;
