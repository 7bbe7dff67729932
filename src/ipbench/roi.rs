//! The error where people look: an LOD set against plain quadric simplification at
//! the same face counts, inside the regions the benchmark's subjects marked.
//!
//! Definitions (the yardstick of selective simplification):
//! - **Region of interest (ROI)**: the original surface within `radius` × the
//!   bounding-box diagonal (Euclidean) of a ground-truth point of the benchmark
//!   (dataset, σ index and least number of subjects as in [`super::run`]).
//! - **Error**: Metro's forward mean (original → simplified) over area-uniform
//!   stratified samples of the original ([`MetroSampling::Uniform`]), once over the
//!   samples inside the ROI and once over all of them (*global*), relative to the
//!   diagonal. The samples are drawn once per model and shared by every level of both
//!   sets, so the two sides of each ratio are measured at the same points.
//! - **Reference**: the same LOD builder with [`Preserve::None`] (plain quadric
//!   simplification, nothing detected, nothing frozen or weighted) at exactly the
//!   face counts the set under test chose.
//! - **ROI share**: the fraction of the samples inside the ROI, i.e. of the area.
//! - Per level the ratios ROI ÷ plain and global ÷ plain; over all levels of all
//!   models their geometric means, the worst ROI ratio, and the number of levels whose
//!   ROI error is above plain's.

use super::{select_models, Dataset};
use crate::detect::Detection;
use crate::lod::builder::{self, LodOptions, LodSet, Preserve};
use crate::lod::predictor::Predictor;
use crate::metro::{MetroOptions, MetroSampling, Reference, Region};
use crate::{Error, Mesh, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Settings of the measure.
#[derive(Debug, Clone, Serialize)]
pub struct RoiOptions {
    /// Ground-truth set.
    pub dataset: Dataset,
    /// σ level of the ground truth.
    pub sigma_index: u32,
    /// Least number of subjects behind a ground-truth point.
    pub min_subjects: u32,
    /// ROI radius as a fraction of the bounding-box diagonal (default 0.03).
    pub radius: f64,
    /// Area-uniform samples of the original per model (default 200 000).
    pub samples: u64,
    /// Use the ground-truth points themselves as the interest points (a perfect
    /// detector: the bound of what better points can give).
    pub oracle: bool,
    /// Only these models (all when empty).
    pub models: Vec<String>,
}

impl Default for RoiOptions {
    fn default() -> Self {
        RoiOptions {
            dataset: Dataset::B,
            sigma_index: 2,
            min_subjects: 8,
            radius: 0.03,
            samples: 200_000,
            oracle: false,
            models: Vec::new(),
        }
    }
}

/// Forward mean errors relative to the diagonal.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Errors {
    /// Inside the ROI.
    pub roi: f64,
    /// Over the whole surface.
    pub global: f64,
}

/// One level of one model.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct LevelRoi {
    /// Level index, 0 = finest.
    pub level: usize,
    /// Face count asked for (the same for both sets).
    pub faces: usize,
    /// Faces of the level under test and of the plain level.
    pub faces_out: [usize; 2],
    /// Frozen faces of the level under test.
    pub frozen_faces: usize,
    /// The level under test.
    pub lod: Errors,
    /// Plain quadric simplification at the same face count.
    pub plain: Errors,
    /// `lod.roi / plain.roi`.
    pub roi_ratio: f64,
    /// `lod.global / plain.global`.
    pub global_ratio: f64,
}

/// One model.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ModelRoi {
    /// Model name.
    pub model: String,
    /// Faces of the original.
    pub faces: usize,
    /// Ground-truth points.
    pub ground_truth: usize,
    /// Interest points the set under test used.
    pub interest_points: usize,
    /// Fraction of the area inside the ROI.
    pub roi_share: f64,
    /// Seconds to build the set under test.
    pub seconds: f64,
    /// Per level, finest first.
    pub levels: Vec<LevelRoi>,
}

/// Over every level of every model.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct RoiSummary {
    /// Models measured.
    pub models: usize,
    /// Levels measured.
    pub levels: usize,
    /// Geometric mean of the ROI ratios.
    pub roi_ratio: f64,
    /// Geometric mean of the global ratios.
    pub global_ratio: f64,
    /// Largest ROI ratio, with its model and level.
    pub worst_roi_ratio: f64,
    /// Where the largest ROI ratio is.
    pub worst: Option<(String, usize)>,
    /// Levels whose ROI error is above plain's.
    pub levels_worse: usize,
    /// Mean ROI share of the area.
    pub roi_share: f64,
}

/// A whole run.
#[derive(Debug, Clone, Serialize)]
pub struct RoiReport {
    /// The measure's settings.
    pub options: RoiOptions,
    /// The preservation mode under test.
    pub preserve: Preserve,
    /// Per model.
    pub models: Vec<ModelRoi>,
    /// Models left out (no ground truth at these settings).
    pub skipped: Vec<String>,
    /// Over all levels.
    pub summary: RoiSummary,
}

/// Measures already built levels of `original` against plain levels of the same
/// face counts, inside the region `centers` ± `radius` (a fraction of the diagonal).
/// Returns the ROI's share of the area and, per level, the errors of `levels[i]` and
/// `plain[i]`.
pub fn measure(
    original: &Mesh,
    centers: &[[f32; 3]],
    radius: f64,
    samples: u64,
    levels: &[&Mesh],
    plain: &[&Mesh],
) -> Result<(f64, Vec<[Errors; 2]>)> {
    if levels.len() != plain.len() {
        return Err(Error::input(format!(
            "{} levels against {} plain levels",
            levels.len(),
            plain.len()
        )));
    }
    if centers.is_empty() {
        return Err(Error::input("the region of interest has no centre"));
    }
    if !(radius > 0.0 && radius.is_finite()) {
        return Err(Error::input(format!(
            "ROI radius must be a positive fraction of the diagonal, got {radius}"
        )));
    }
    let reference = Reference::new(original)?;
    let diag = reference.bbox_diagonal();
    let (sampling, face_sampling) = MetroSampling::Uniform.options();
    let opts = MetroOptions {
        samples: Some(samples),
        sampling,
        face_sampling,
        region: Some(Region {
            centers: centers.iter().map(|p| p.map(f64::from)).collect::<Vec<_>>(),
            radius: radius * diag,
        }),
        ..MetroOptions::default()
    };
    let drawn = reference.forward_samples(samples, sampling, face_sampling);
    let mut share = 0.0;
    let mut out = Vec::with_capacity(levels.len());
    for (a, b) in levels.iter().zip(plain) {
        let mut pair = [Errors {
            roi: 0.0,
            global: 0.0,
        }; 2];
        for (slot, m) in pair.iter_mut().zip([a, b]) {
            let r = reference.compare_using(m, &drawn, &opts)?;
            let region = r.region.expect("a region was asked for");
            let inside = region
                .forward
                .ok_or_else(|| Error::input("no sample of the original lies in the ROI"))?;
            share = region.samples.forward as f64 / r.samples.forward.max(1) as f64;
            *slot = Errors {
                roi: inside.mean / diag,
                global: r.relative.forward.mean,
            };
        }
        out.push(pair);
    }
    Ok((share, out))
}

fn meshes(s: &LodSet) -> Vec<&Mesh> {
    s.levels.iter().map(|l| &l.result.mesh).collect()
}

fn ratio(a: f64, b: f64) -> f64 {
    if b > 0.0 {
        a / b
    } else if a > 0.0 {
        f64::INFINITY
    } else {
        1.0
    }
}

/// A detector for the set under test, given the model's name and mesh (e.g. a
/// scorer trained without that model).
pub type DetectFn = dyn Fn(&str, &Mesh) -> Result<Detection>;

/// Runs the measure on every model of the benchmark folder `dir`: builds the LOD set
/// of each with `lod` (ground-truth vertices as its points when
/// [`RoiOptions::oracle`], or `detect`'s when given), then plain levels at its face counts, and measures both.
/// `progress(model, i, n)` is called before each model.
pub fn run(
    dir: &Path,
    options: &RoiOptions,
    lod: &LodOptions,
    predictor: &Predictor,
    read: &dyn Fn(&Path) -> Result<Mesh>,
    detect: Option<&DetectFn>,
    progress: &mut dyn FnMut(&str, usize, usize),
) -> Result<RoiReport> {
    let models = select_models(dir, options.dataset, &options.models)?;
    let mut out = Vec::new();
    let mut skipped = Vec::new();
    let n = models.len();
    for (i, m) in models.iter().enumerate() {
        progress(&m.name, i, n);
        let mesh = read(&m.mesh)?;
        let gt = m.ground_truth_points(
            options.sigma_index,
            options.min_subjects,
            mesh.positions.len(),
        )?;
        if gt.is_empty() {
            skipped.push(m.name.clone());
            continue;
        }
        let named = |e: Error| Error::input(format!("{}: {e}", m.name));
        let mut opts = lod.clone();
        if options.oracle {
            let v: Vec<u32> = gt.iter().map(|g| g.vertex).collect();
            opts.detection = Some(Detection::from_vertices(&mesh, &v).map_err(named)?);
        } else if let Some(d) = detect {
            opts.detection = Some(d(&m.name, &mesh).map_err(named)?);
        }
        let t0 = std::time::Instant::now();
        let set = builder::build(&mesh, &opts, predictor, &mut |_| true).map_err(named)?;
        let seconds = t0.elapsed().as_secs_f64();
        let faces: Vec<usize> = set.levels.iter().map(|l| l.spec.faces).collect();
        let plain_opts = plain_options(&mesh, &faces, lod).map_err(named)?;
        let plain = builder::build(&mesh, &plain_opts, predictor, &mut |_| true).map_err(named)?;
        let centers = centres(&mesh, &gt);
        let mut model = compare(
            &m.name,
            &mesh,
            &centers,
            options.radius,
            options.samples,
            &set,
            &plain,
        )
        .map_err(named)?;
        model.ground_truth = gt.len();
        model.seconds = seconds;
        log::info!("{}: measured in {:.2} s", m.name, seconds);
        out.push(model);
    }
    let summary = summarise(&out);
    Ok(RoiReport {
        options: options.clone(),
        preserve: lod.preserve,
        models: out,
        skipped,
        summary,
    })
}

/// The reference of the measure for a set whose levels have `faces`: the same builder
/// settings with [`Preserve::None`], ring 0 and no interest points.
pub fn plain_options(mesh: &Mesh, faces: &[usize], lod: &LodOptions) -> Result<LodOptions> {
    Ok(LodOptions {
        faces: Some(faces.to_vec()),
        rings: Some(vec![0]),
        detection: Some(Detection::from_vertices(mesh, &[])?),
        preserve: Preserve::None,
        ..lod.clone()
    })
}

/// The positions of the ground-truth points: the centres of the ROI.
pub fn centres(mesh: &Mesh, gt: &[super::GtPoint]) -> Vec<[f32; 3]> {
    gt.iter()
        .map(|g| mesh.positions[g.vertex as usize])
        .collect()
}

/// Measures the built `set` of `original` against `plain` (built with
/// [`plain_options`] at the set's face counts) inside the ROI around `centers`
/// ([`measure`]), level by level. `ground_truth` and `seconds` of the result are left
/// at 0 for the caller.
pub fn compare(
    model: &str,
    original: &Mesh,
    centers: &[[f32; 3]],
    radius: f64,
    samples: u64,
    set: &LodSet,
    plain: &LodSet,
) -> Result<ModelRoi> {
    let (share, errs) = measure(
        original,
        centers,
        radius,
        samples,
        &meshes(set),
        &meshes(plain),
    )?;
    let levels = errs
        .iter()
        .zip(set.levels.iter().zip(&plain.levels))
        .enumerate()
        .map(|(k, ([a, b], (l, p)))| LevelRoi {
            level: k,
            faces: l.spec.faces,
            faces_out: [l.result.faces_out, p.result.faces_out],
            frozen_faces: l.result.frozen_faces,
            lod: *a,
            plain: *b,
            roi_ratio: ratio(a.roi, b.roi),
            global_ratio: ratio(a.global, b.global),
        })
        .collect();
    Ok(ModelRoi {
        model: model.to_string(),
        faces: original.face_count(),
        ground_truth: 0,
        interest_points: set.detection.vertices.len(),
        roi_share: share,
        seconds: 0.0,
        levels,
    })
}

/// Geometric means and extremes over every level of `models`.
pub fn summarise(models: &[ModelRoi]) -> RoiSummary {
    let levels: Vec<(&str, &LevelRoi)> = models
        .iter()
        .flat_map(|m| m.levels.iter().map(move |l| (m.model.as_str(), l)))
        .collect();
    let k = levels.len().max(1) as f64;
    let geo = |f: &dyn Fn(&LevelRoi) -> f64| {
        (levels.iter().map(|(_, l)| f(l).ln()).sum::<f64>() / k).exp()
    };
    let worst = levels
        .iter()
        .max_by(|a, b| a.1.roi_ratio.total_cmp(&b.1.roi_ratio));
    RoiSummary {
        models: models.len(),
        levels: levels.len(),
        roi_ratio: geo(&|l| l.roi_ratio),
        global_ratio: geo(&|l| l.global_ratio),
        worst_roi_ratio: worst.map_or(f64::NAN, |w| w.1.roi_ratio),
        worst: worst.map(|w| (w.0.to_string(), w.1.level)),
        levels_worse: levels.iter().filter(|(_, l)| l.roi_ratio > 1.0).count(),
        roi_share: models.iter().map(|m| m.roi_share).sum::<f64>() / models.len().max(1) as f64,
    }
}
