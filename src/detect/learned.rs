//! A learned interest-point detector: a small network scores every vertex by how
//! likely people are to look there, and the best-scoring peaks become the points.
//!
//! Reference: L. Teran, P. Mordohai, "3D interest point detection via discriminative
//! learning", ECCV 2014 (a classifier on multi-scale geometric features, trained on
//! the Dutagaci–Cheung–Godil benchmark's human marks); the features are those of
//! [`super::features`]; the network is the two-layer one of [`crate::learn::mlp`].
//!
//! Outline:
//! 1. features of every vertex of the mesh's proxy ([`features::compute`]);
//! 2. the scorer (an ensemble of tanh networks with a sigmoid output, trained to
//!    predict "within [`TRAIN_RADIUS`] of a human-marked point") gives each proxy
//!    vertex a score in [0, 1];
//! 3. the **field**: every input vertex takes the score of its nearest proxy vertex;
//! 4. the **points**: proxy vertices in descending score (ties by index), each kept
//!    when its score is at least [`LearnedOptions::threshold`] and no kept point lies
//!    within [`LearnedOptions::spacing`] of it, at most
//!    [`LearnedOptions::max_points`]; each is reported as its nearest input vertex.
//!
//! The embedded scorer (`assets/learned-detector.json`) was trained on the 33 models
//! of the benchmark that carry ground truth; `densify train-detector` retrains it and
//! reports its leave-one-out scores. Deterministic: the features, the network and the
//! selection involve no randomness at run time.

use super::features::{self, ProxyFeatures, COUNT};
use super::grid::PointGrid;
use super::{candidate_vertices, Detection, Detector};
use crate::learn::mlp::{self, Model, TrainOptions};
use crate::learn::rng::SplitMix64;
use crate::{Error, Mesh, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::{Arc, OnceLock};
use std::time::Instant;

/// The scorer shipped with the library.
pub const EMBEDDED_SCORER: &str = include_str!("../../assets/learned-detector.json");

/// Radius (fraction of the bounding-box diagonal) around a human-marked point inside
/// which a vertex counts as a positive training example: the region of interest of
/// the selective-simplification measure.
pub const TRAIN_RADIUS: f64 = 0.03;

/// A trained scorer: the network and how it was made.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Scorer {
    /// The feature names, in input order (checked against [`features::names`]).
    pub features: Vec<String>,
    /// Radius of the positive examples (fraction of the diagonal).
    pub radius: f64,
    /// The models it was trained on.
    pub trained_on: Vec<String>,
    /// The network.
    pub model: Model,
}

impl Scorer {
    /// The embedded scorer (parsed once per process).
    pub fn embedded() -> Result<Arc<Scorer>> {
        static PARSED: OnceLock<std::result::Result<Arc<Scorer>, String>> = OnceLock::new();
        PARSED
            .get_or_init(|| {
                Scorer::from_json(EMBEDDED_SCORER)
                    .map(Arc::new)
                    .map_err(|e| e.to_string())
            })
            .clone()
            .map_err(|e| Error::input(format!("embedded scorer: {e}")))
    }

    /// Parses and checks a scorer file's text.
    pub fn from_json(text: &str) -> Result<Scorer> {
        let s: Scorer = serde_json::from_str(text)
            .map_err(|e| Error::input(format!("not a detector scorer: {e}")))?;
        if s.features != features::names() {
            return Err(Error::input(
                "the scorer was trained on other features than this version computes",
            ));
        }
        s.model.validate()?;
        if s.model.inputs() != COUNT || s.model.outputs() != 1 {
            return Err(Error::input(format!(
                "the scorer maps {} inputs to {} outputs; expected {COUNT} to 1",
                s.model.inputs(),
                s.model.outputs()
            )));
        }
        Ok(s)
    }

    /// Reads a scorer file.
    pub fn read(path: &std::path::Path) -> Result<Scorer> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Scorer::from_json(&text).map_err(|e| Error::input(format!("{}: {e}", path.display())))
    }

    /// Scores of feature rows.
    pub fn score(&self, rows: &[[f64; COUNT]]) -> Result<Vec<f64>> {
        rows.par_iter()
            .map(|r| Ok(self.model.predict(r)?[0]))
            .collect()
    }
}

/// Settings of the learned detector.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LearnedOptions {
    /// Least score of a point.
    pub threshold: f64,
    /// Least distance between two points, as a fraction of the diagonal.
    pub spacing: f64,
    /// Most points reported.
    pub max_points: usize,
}

impl Default for LearnedOptions {
    fn default() -> Self {
        LearnedOptions {
            threshold: 0.3,
            spacing: 0.05,
            max_points: 64,
        }
    }
}

/// The learned detector.
#[derive(Debug, Clone)]
pub struct LearnedDetector {
    /// Selection settings.
    pub options: LearnedOptions,
    /// The scorer (`None`: the embedded one).
    pub scorer: Option<Arc<Scorer>>,
}

impl LearnedDetector {
    /// The detector with the embedded scorer.
    pub fn embedded(options: LearnedOptions) -> LearnedDetector {
        LearnedDetector {
            options,
            scorer: None,
        }
    }

    /// The detector with another scorer.
    pub fn with_scorer(options: LearnedOptions, scorer: Scorer) -> LearnedDetector {
        LearnedDetector {
            options,
            scorer: Some(Arc::new(scorer)),
        }
    }
}

impl Detector for LearnedDetector {
    fn name(&self) -> &str {
        "learned"
    }

    fn detect(&self, mesh: &Mesh) -> Result<Detection> {
        let t0 = Instant::now();
        let o = &self.options;
        if !(o.threshold.is_finite() && o.spacing >= 0.0 && o.spacing.is_finite()) {
            return Err(Error::input(
                "learned detector: threshold and spacing must be finite, spacing ≥ 0",
            ));
        }
        let cand = candidate_vertices(mesh)?;
        if cand.is_empty() {
            return Err(Error::input("the mesh has no vertices to detect on"));
        }
        let f = features::compute(mesh)?;
        let t_features = t0.elapsed().as_secs_f64();
        let scorer = match &self.scorer {
            Some(s) => Arc::clone(s),
            None => Scorer::embedded()?,
        };
        let scores = scorer.score(&f.rows)?;
        let t_score = t0.elapsed().as_secs_f64();
        let near = features::nearest_proxy_vertex(mesh, &f.proxy);
        let field: Vec<f32> = (0..mesh.positions.len())
            .map(|v| scores[near[mesh.weld_id(v as u32) as usize] as usize] as f32)
            .collect();
        let picked = peaks(&f, &scores, o);
        let vertices = nearest_candidates(mesh, &cand, &picked);
        let params = serde_json::json!({
            "threshold": o.threshold,
            "spacing": o.spacing,
            "max_points": o.max_points,
            "proxy_faces": f.proxy.faces.len(),
            "trained_on": scorer.trained_on.len(),
        });
        let mut d = Detection::with_vertices("learned", params, mesh, vertices);
        d.field = field;
        d.seconds = t0.elapsed().as_secs_f64();
        d.stages = vec![
            ("features".into(), t_features),
            ("score".into(), t_score - t_features),
            ("select".into(), d.seconds - t_score),
        ];
        Ok(d)
    }
}

/// Step 4: positions of the selected proxy vertices.
fn peaks(f: &ProxyFeatures, scores: &[f64], o: &LearnedOptions) -> Vec<[f32; 3]> {
    let mut order: Vec<u32> = (0..scores.len() as u32).collect();
    order.sort_by(|&a, &b| {
        scores[b as usize]
            .total_cmp(&scores[a as usize])
            .then(a.cmp(&b))
    });
    let diag = f.proxy.bbox_diagonal();
    let min2 = (o.spacing * diag).powi(2);
    let mut kept: Vec<[f32; 3]> = Vec::new();
    for v in order {
        if scores[v as usize] < o.threshold || kept.len() >= o.max_points {
            break;
        }
        let p = f.proxy.positions[v as usize];
        let far = kept.iter().all(|q| {
            (0..3)
                .map(|k| (f64::from(p[k]) - f64::from(q[k])).powi(2))
                .sum::<f64>()
                >= min2
        });
        if far {
            kept.push(p);
        }
    }
    kept
}

/// The candidate vertex nearest to each point, sorted and unique.
fn nearest_candidates(mesh: &Mesh, cand: &[u32], pts: &[[f32; 3]]) -> Vec<u32> {
    if pts.is_empty() {
        return Vec::new();
    }
    let diag = mesh.bbox_diagonal().max(1e-300);
    let (lo, _) = mesh.bbox().unwrap_or(([0.0; 3], [0.0; 3]));
    let norm32 = |p: &[f32; 3]| -> [f32; 3] {
        std::array::from_fn(|k| ((f64::from(p[k]) - f64::from(lo[k])) / diag) as f32)
    };
    let cpts: Vec<[f32; 3]> = cand
        .iter()
        .map(|&v| norm32(&mesh.positions[v as usize]))
        .collect();
    let grid = PointGrid::new(cpts, 2.0);
    let mut out: Vec<u32> = pts
        .iter()
        .filter_map(|p| grid.nearest::<1>(&norm32(p))[0].map(|(_, j)| cand[j as usize]))
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// A training mesh: its proxy features and the human-marked points.
#[derive(Debug, Clone)]
pub struct Example {
    /// Model name.
    pub name: String,
    /// Features of its proxy.
    pub features: ProxyFeatures,
    /// Positions of its marked points.
    pub marks: Vec<[f32; 3]>,
}

impl Example {
    /// The features of `mesh` with the marks at `marks` (positions).
    pub fn new(name: &str, mesh: &Mesh, marks: Vec<[f32; 3]>) -> Result<Example> {
        Ok(Example {
            name: name.to_string(),
            features: features::compute(mesh)?,
            marks,
        })
    }

    /// Per proxy vertex: within `radius` (fraction of the diagonal) of a mark.
    pub fn labels(&self, radius: f64) -> Vec<bool> {
        let p = &self.features.proxy;
        let r2 = (radius * p.bbox_diagonal()).powi(2);
        p.positions
            .iter()
            .map(|v| {
                self.marks.iter().any(|m| {
                    (0..3)
                        .map(|k| (f64::from(v[k]) - f64::from(m[k])).powi(2))
                        .sum::<f64>()
                        <= r2
                })
            })
            .collect()
    }
}

/// Training settings of the scorer.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ScorerTraining {
    /// Network settings.
    pub network: TrainOptions,
    /// Rows drawn per model (all positives, then negatives up to this many).
    pub rows_per_model: usize,
    /// Seed of the row draw.
    pub seed: u64,
}

impl Default for ScorerTraining {
    fn default() -> Self {
        ScorerTraining {
            network: TrainOptions {
                hidden: 16,
                weight_decay: 1e-3,
                max_iterations: 300,
                ensemble: 3,
                seed: 1,
            },
            rows_per_model: 1500,
            seed: 7,
        }
    }
}

/// Trains a scorer on `examples`.
pub fn train(examples: &[&Example], opts: &ScorerTraining) -> Result<Scorer> {
    if examples.is_empty() {
        return Err(Error::input("training the scorer needs at least one model"));
    }
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    for (i, e) in examples.iter().enumerate() {
        let labels = e.labels(TRAIN_RADIUS);
        let mut pos: Vec<usize> = (0..labels.len()).filter(|&v| labels[v]).collect();
        let mut neg: Vec<usize> = (0..labels.len()).filter(|&v| !labels[v]).collect();
        let mut rng = SplitMix64::new(opts.seed ^ (i as u64).wrapping_mul(0x9e37_79b9));
        shuffle(&mut pos, &mut rng);
        shuffle(&mut neg, &mut rng);
        let cap = opts.rows_per_model;
        pos.truncate(cap / 2);
        neg.truncate(cap - pos.len());
        for (v, y) in pos
            .iter()
            .map(|&v| (v, 1.0))
            .chain(neg.iter().map(|&v| (v, 0.0)))
        {
            xs.push(e.features.rows[v].to_vec());
            ys.push(vec![y]);
        }
    }
    let model = mlp::train(&xs, &ys, &opts.network)?;
    Ok(Scorer {
        features: features::names(),
        radius: TRAIN_RADIUS,
        trained_on: examples.iter().map(|e| e.name.clone()).collect(),
        model,
    })
}

fn shuffle(v: &mut [usize], rng: &mut SplitMix64) {
    for i in (1..v.len()).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        v.swap(i, j);
    }
}
