//! The human-marked interest point benchmark of Dutagaci, Cheung and Godil, "Evaluation of
//! 3D interest point detection techniques via human-generated ground truth", The Visual
//! Computer 28 (2012): ground truth, geodesic distances and the three error measures.
//!
//! Definitions implemented here (the paper's, as far as they are known; where it is
//! silent, the choice is stated):
//!
//! - Geodesic distance d_g: shortest path along mesh edges (Dijkstra on the welded edge
//!   graph, Euclidean edge lengths in f64).
//! - Model diameter D: double sweep — from the first vertex of each connected component
//!   the farthest vertex a, from a the farthest vertex b, D = max over components of
//!   d_g(a, b) (a lower bound of the exact graph diameter, usually equal).
//! - Ground truth G for (σ index, n): the `gt_vertex` of every line of the
//!   `ground_truth/{A,B}/<model>.txt` file with that σ index and `n_marks` ≥ n; the weight
//!   n_i of GT point i is its `n_marks` (the number of subjects in its cluster).
//! - Detections A: the detector's vertices (deduplicated).
//! - For a localisation radius r (fraction of D): candidate pairs (g, a) with
//!   d_g(g, a) ≤ r·D; one-to-one matching, greedy by increasing distance (ties: lower GT
//!   index, then lower vertex index). N_C = matched pairs, N_G = |G|, N_A = |A|.
//! - FNE(r) = 1 − N_C/N_G; FPE(r) = 1 − N_C/N_A (0 when N_A = 0);
//!   WME(r) = 1 − Σ_i n_i δ_i / Σ_i n_i, δ_i = 1 when GT point i is matched.
//! - Averages: plain means over the models whose ground truth is non-empty.
//! - Radii: r = i/200 for i = 0..=24 (0 to 0.12 in steps of 0.005).

pub mod roi;
pub mod study;

pub use crate::detect::surface::EdgeGraph;
use crate::detect::Detector;
use crate::{Error, Mesh, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The benchmark's localisation radii: 0 to 0.12 of the diameter in steps of 0.005.
pub fn default_radii() -> Vec<f64> {
    (0..=24).map(|i| i as f64 / 200.0).collect()
}

/// One ground-truth interest point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct GtPoint {
    /// Vertex index (0-based, into the model file).
    pub vertex: u32,
    /// Number of marks in its cluster (the weight in WME).
    pub weight: u32,
}

/// Parses a ground-truth file (`sigma_index gt_vertex n_marks : v1 ...`, `#` comments)
/// and returns the points of `sigma_index` with at least `min_subjects` marks.
pub fn parse_ground_truth(
    text: &str,
    sigma_index: u32,
    min_subjects: u32,
    vertex_count: usize,
) -> Result<Vec<GtPoint>> {
    let mut out = Vec::new();
    for (ln, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let bad = |what: &str| Error::input(format!("ground truth line {}: {what}", ln + 1));
        let head = line.split(':').next().unwrap_or("");
        let f: Vec<&str> = head.split_whitespace().collect();
        if f.len() != 3 {
            return Err(bad("expected `sigma_index gt_vertex n_marks : marks`"));
        }
        let num = |s: &str| {
            s.parse::<u32>()
                .map_err(|_| bad(&format!("{s:?} is not a count")))
        };
        let (s, v, n) = (num(f[0])?, num(f[1])?, num(f[2])?);
        if v as usize >= vertex_count {
            return Err(bad(&format!(
                "vertex {v} outside the model's {vertex_count} vertices"
            )));
        }
        if s == sigma_index && n >= min_subjects {
            out.push(GtPoint {
                vertex: v,
                weight: n,
            });
        }
    }
    Ok(out)
}

/// FNE, FPE and WME of one model at every radius.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Scores {
    /// Number of ground-truth points N_G.
    pub ground_truth: usize,
    /// Number of detected points N_A.
    pub detected: usize,
    /// Radii as fractions of the diameter.
    pub radii: Vec<f64>,
    /// Correct detections N_C per radius.
    pub correct: Vec<usize>,
    /// False negative error per radius.
    pub fne: Vec<f64>,
    /// False positive error per radius.
    pub fpe: Vec<f64>,
    /// Weighted miss error per radius.
    pub wme: Vec<f64>,
}

/// Scores detections on one model (definitions in the module docs).
pub fn evaluate(
    graph: &EdgeGraph,
    diameter: f64,
    gt: &[GtPoint],
    detected: &[u32],
    radii: &[f64],
) -> Scores {
    let mut det: Vec<u32> = detected.to_vec();
    det.sort_unstable();
    det.dedup();
    let rmax = radii.iter().cloned().fold(0.0, f64::max) * diameter;
    let mut pairs: Vec<(f64, usize, u32)> = Vec::new();
    let mut dist = vec![f64::INFINITY; graph.vertex_count()];
    for (gi, g) in gt.iter().enumerate() {
        for (v, d) in graph.bounded(g.vertex, rmax, &mut dist) {
            if det.binary_search(&v).is_ok() {
                pairs.push((d, gi, v));
            }
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let total_w: f64 = gt.iter().map(|g| g.weight as f64).sum();
    let mut s = Scores {
        ground_truth: gt.len(),
        detected: det.len(),
        radii: radii.to_vec(),
        correct: Vec::new(),
        fne: Vec::new(),
        fpe: Vec::new(),
        wme: Vec::new(),
    };
    for &r in radii {
        let lim = r * diameter;
        let mut gt_used = vec![false; gt.len()];
        let mut det_used = vec![false; det.len()];
        let (mut nc, mut wc) = (0usize, 0.0f64);
        for &(d, gi, v) in &pairs {
            if d > lim {
                break;
            }
            let ai = det.binary_search(&v).expect("detected");
            if gt_used[gi] || det_used[ai] {
                continue;
            }
            gt_used[gi] = true;
            det_used[ai] = true;
            nc += 1;
            wc += gt[gi].weight as f64;
        }
        s.correct.push(nc);
        s.fne.push(if gt.is_empty() {
            0.0
        } else {
            1.0 - nc as f64 / gt.len() as f64
        });
        s.fpe.push(if det.is_empty() {
            0.0
        } else {
            1.0 - nc as f64 / det.len() as f64
        });
        s.wme.push(if total_w > 0.0 {
            1.0 - wc / total_w
        } else {
            0.0
        });
    }
    s
}

/// Which subject group's ground truth to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Dataset {
    /// 24 models, 23 subjects.
    A,
    /// 43 models, 16 subjects.
    B,
}

impl Dataset {
    /// Folder name under `ground_truth/`.
    pub fn dir(self) -> &'static str {
        match self {
            Dataset::A => "A",
            Dataset::B => "B",
        }
    }
}

/// One benchmark model on disk.
#[derive(Debug, Clone)]
pub struct ModelFiles {
    /// Model name (file stem).
    pub name: String,
    /// `models/<name>.off`.
    pub mesh: PathBuf,
    /// `ground_truth/<dataset>/<name>.txt`.
    pub ground_truth: PathBuf,
}

impl ModelFiles {
    /// The model's ground-truth points of `sigma_index` with at least `min_subjects`
    /// marks, checked against its `vertex_count` vertices ([`parse_ground_truth`]).
    pub fn ground_truth_points(
        &self,
        sigma_index: u32,
        min_subjects: u32,
        vertex_count: usize,
    ) -> Result<Vec<GtPoint>> {
        let text = std::fs::read_to_string(&self.ground_truth).map_err(|e| Error::Io {
            path: self.ground_truth.clone(),
            source: e,
        })?;
        parse_ground_truth(&text, sigma_index, min_subjects, vertex_count)
            .map_err(|e| Error::input(format!("{}: {e}", self.ground_truth.display())))
    }
}

/// The models of `dir` that have ground truth for `dataset`, sorted by name.
pub fn list_models(dir: &Path, dataset: Dataset) -> Result<Vec<ModelFiles>> {
    let models = dir.join("models");
    let rd = std::fs::read_dir(&models).map_err(|e| Error::Io {
        path: models.clone(),
        source: e,
    })?;
    let mut out = Vec::new();
    for e in rd {
        let e = e.map_err(|e| Error::Io {
            path: models.clone(),
            source: e,
        })?;
        let p = e.path();
        if p.extension().and_then(|s| s.to_str()) != Some("off") {
            continue;
        }
        let Some(name) = p.file_stem().and_then(|s| s.to_str()).map(str::to_string) else {
            continue;
        };
        let gt = dir
            .join("ground_truth")
            .join(dataset.dir())
            .join(format!("{name}.txt"));
        if gt.is_file() {
            out.push(ModelFiles {
                name,
                mesh: p,
                ground_truth: gt,
            });
        }
    }
    out.sort_by(|a, b| a.name.cmp(&b.name));
    if out.is_empty() {
        return Err(Error::input(format!(
            "{}: no models/*.off with ground_truth/{}/*.txt",
            dir.display(),
            dataset.dir()
        )));
    }
    Ok(out)
}

/// The models of `dir` with ground truth for `dataset` ([`list_models`]), only those
/// named in `names` when it is not empty; a name without a model is an error.
pub fn select_models(dir: &Path, dataset: Dataset, names: &[String]) -> Result<Vec<ModelFiles>> {
    let mut models = list_models(dir, dataset)?;
    if let Some(m) = names.iter().find(|m| !models.iter().any(|f| &f.name == *m)) {
        return Err(Error::input(format!(
            "{}: no model {m:?} with ground truth",
            dir.display()
        )));
    }
    if !names.is_empty() {
        models.retain(|f| names.contains(&f.name));
    }
    Ok(models)
}

/// Benchmark settings.
#[derive(Debug, Clone, Serialize)]
pub struct BenchOptions {
    /// Ground-truth set.
    pub dataset: Dataset,
    /// σ level, 0..=9 (σ = 0.01·(index + 1) of the diameter).
    pub sigma_index: u32,
    /// Least number of subjects n.
    pub min_subjects: u32,
    /// Localisation radii (fractions of the diameter).
    pub radii: Vec<f64>,
}

/// One detector's result on one model.
#[derive(Debug, Clone, Serialize)]
pub struct ModelResult {
    /// Model name.
    pub model: String,
    /// Detector name.
    pub detector: String,
    /// Detection time in seconds.
    pub seconds: f64,
    /// The scores.
    pub scores: Scores,
}

/// Averages of one detector over the models.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Detector name.
    pub detector: String,
    /// Models averaged (those with non-empty ground truth).
    pub models: usize,
    /// Mean number of detected points.
    pub mean_detected: f64,
    /// Mean number of ground-truth points.
    pub mean_ground_truth: f64,
    /// Total detection seconds.
    pub seconds: f64,
    /// Radii.
    pub radii: Vec<f64>,
    /// Mean FNE per radius.
    pub fne: Vec<f64>,
    /// Mean FPE per radius.
    pub fpe: Vec<f64>,
    /// Mean WME per radius.
    pub wme: Vec<f64>,
}

/// Result of a benchmark run.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// Settings.
    pub options: BenchOptions,
    /// Per model and detector.
    pub results: Vec<ModelResult>,
    /// Models left out because their ground truth is empty at these settings.
    pub skipped: Vec<String>,
    /// Per detector averages, in the order the detectors were given.
    pub summaries: Vec<Summary>,
}

/// Builds a detector by name, given the detections already made on the same model.
pub type MakeDetector<'a> =
    &'a dyn Fn(&str, &[crate::detect::Detection]) -> Result<Box<dyn Detector>>;

/// Runs the benchmark. `read` loads a mesh file; `make(name, previous)` builds the named
/// detector, where `previous` holds the detections of the detectors before it on the same
/// model (the random baseline takes its count from the neural gas's).
pub fn run(
    dir: &Path,
    options: &BenchOptions,
    detectors: &[String],
    read: &dyn Fn(&Path) -> Result<Mesh>,
    make: MakeDetector,
) -> Result<Report> {
    let models = list_models(dir, options.dataset)?;
    let mut results = Vec::new();
    let mut skipped = Vec::new();
    for m in &models {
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
        let graph = EdgeGraph::from_mesh(&mesh)?;
        let diameter = graph.diameter();
        let mut done: Vec<crate::detect::Detection> = Vec::new();
        for name in detectors {
            let det = make(name, &done)?;
            let d = det
                .detect(&mesh)
                .map_err(|e| Error::input(format!("{}: {name}: {e}", m.name)))?;
            let scores = evaluate(&graph, diameter, &gt, &d.vertices, &options.radii);
            log::info!(
                "{} {name}: {} points in {:.3} s",
                m.name,
                d.vertices.len(),
                d.seconds
            );
            results.push(ModelResult {
                model: m.name.clone(),
                detector: name.clone(),
                seconds: d.seconds,
                scores,
            });
            done.push(d);
        }
    }
    let summaries = detectors
        .iter()
        .map(|name| summarise(name, &results, &options.radii))
        .collect();
    Ok(Report {
        options: options.clone(),
        results,
        skipped,
        summaries,
    })
}

fn summarise(name: &str, results: &[ModelResult], radii: &[f64]) -> Summary {
    let mine: Vec<&ModelResult> = results.iter().filter(|r| r.detector == name).collect();
    let k = mine.len().max(1) as f64;
    let mean = |f: &dyn Fn(&Scores) -> &Vec<f64>, i: usize| {
        mine.iter().map(|r| f(&r.scores)[i]).sum::<f64>() / k
    };
    Summary {
        detector: name.to_string(),
        models: mine.len(),
        mean_detected: mine.iter().map(|r| r.scores.detected as f64).sum::<f64>() / k,
        mean_ground_truth: mine
            .iter()
            .map(|r| r.scores.ground_truth as f64)
            .sum::<f64>()
            / k,
        seconds: mine.iter().map(|r| r.seconds).sum(),
        radii: radii.to_vec(),
        fne: (0..radii.len()).map(|i| mean(&|s| &s.fne, i)).collect(),
        fpe: (0..radii.len()).map(|i| mean(&|s| &s.fpe, i)).collect(),
        wme: (0..radii.len()).map(|i| mean(&|s| &s.wme, i)).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Path 0 - 1 - ... - 10 with unit edges: diameter 10, d_g(i, j) = |i − j|.
    fn path() -> EdgeGraph {
        let e: Vec<(u32, u32, f64)> = (0..10).map(|i| (i, i + 1, 1.0)).collect();
        EdgeGraph::from_edges(11, &e).unwrap()
    }

    #[test]
    fn double_sweep_diameter_of_path_and_two_components() {
        assert_eq!(path().diameter(), 10.0);
        // Components 0-1-2 (lengths 1, 2) and 3-4 (length 5): diameter 5.
        let g = EdgeGraph::from_edges(5, &[(0, 1, 1.0), (1, 2, 2.0), (3, 4, 5.0)]).unwrap();
        assert_eq!(g.diameter(), 5.0);
    }

    #[test]
    fn hand_made_scores() {
        // GT at 2 (weight 5) and 8 (weight 3); detections at 3, 5 and 9.
        let gt = [
            GtPoint {
                vertex: 2,
                weight: 5,
            },
            GtPoint {
                vertex: 8,
                weight: 3,
            },
        ];
        let radii = [0.05, 0.1, 0.3];
        let s = evaluate(&path(), 10.0, &gt, &[9, 3, 5, 3], &radii);
        assert_eq!(s.detected, 3);
        // r = 0.05 (0.5 edges): nothing matches.
        assert_eq!(s.correct[0], 0);
        assert_eq!((s.fne[0], s.fpe[0], s.wme[0]), (1.0, 1.0, 1.0));
        // r = 0.1 (1 edge): 2-3 and 8-9 match.
        assert_eq!(s.correct[1], 2);
        assert_eq!((s.fne[1], s.wme[1]), (0.0, 0.0));
        assert!((s.fpe[1] - 1.0 / 3.0).abs() < 1e-15);
        // r = 0.3: still two matches, one-to-one.
        assert_eq!(s.correct[2], 2);
    }

    #[test]
    fn greedy_matching_is_one_to_one_and_weighted() {
        // GT at 4 (weight 5) and 6 (weight 3), one detection at 5, equidistant: the tie
        // goes to the first GT point, so N_C = 1, FNE = 1/2, FPE = 0, WME = 1 − 5/8.
        let gt = [
            GtPoint {
                vertex: 4,
                weight: 5,
            },
            GtPoint {
                vertex: 6,
                weight: 3,
            },
        ];
        let s = evaluate(&path(), 10.0, &gt, &[5], &[0.1]);
        assert_eq!(s.correct, vec![1]);
        assert_eq!(s.fne, vec![0.5]);
        assert_eq!(s.fpe, vec![0.0]);
        assert_eq!(s.wme, vec![0.375]);
        // Detections at 6 and 3: pairs (6,6) at 0, (4,3) at 1, (4,6) at 2, (6,3) at 3.
        // Greedy takes (6,6) first, then (4,3): two matches from r = 0.1 on, none at 0.05
        // except the exact hit (6,6).
        let s = evaluate(&path(), 10.0, &gt, &[6, 3], &[0.0, 0.05, 0.1, 0.2]);
        assert_eq!(s.correct, vec![1, 1, 2, 2]);
        let s = evaluate(&path(), 10.0, &gt, &[5, 7], &[0.1]);
        // Pairs at distance 1: (4,5), (6,5), (6,7). Greedy: (4,5) then (6,7).
        assert_eq!(s.correct, vec![2]);
    }

    #[test]
    fn ground_truth_parsing_filters_sigma_and_subjects() {
        let text = "# comment\n0 5 3 : 5 5 6\n1 7 4 : 7 8 9 9\n1 2 2 : 2 3\n";
        let g = parse_ground_truth(text, 1, 3, 10).unwrap();
        assert_eq!(
            g,
            vec![GtPoint {
                vertex: 7,
                weight: 4
            }]
        );
        assert!(parse_ground_truth("0 12 3 : 1", 0, 2, 10).is_err());
        assert!(parse_ground_truth("0 x 3 : 1", 0, 2, 10).is_err());
    }
}
