//! Face-count predictors and the model file format.
//!
//! A model file (JSON) holds the estimator that maps a mesh descriptor
//! ([`super::descriptor`]) to target positions u_k ∈ [0, 1] (one per level, ascending,
//! see [`super::targets`]), the rule its targets were made with, and the training
//! report. Three estimators, so that `densify train` can keep whichever wins its
//! leave-one-out comparison:
//! - `mlp`: the paper's two-layer network ([`super::mlp`]);
//! - `linear`: ridge regression on the z-scored descriptor (closed form, Cholesky);
//! - `constant`: the training-set mean of each u_k.
//!
//! The default model, trained by `densify train` on the meshes listed in
//! `assets/lod-training.txt`, is embedded in the library ([`Predictor::embedded`]).

use super::dense::cholesky_solve;
use super::descriptor::{self, DESCRIPTOR_LEN};
use super::levels::{self, FaceRange};
use super::targets::{self, TargetRule};
use crate::learn::mlp::{Model, Standardizer};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Value of [`ModelFile::format`].
pub const MODEL_FORMAT: &str = "densify-lod-model";

/// The embedded default model (JSON text).
pub const EMBEDDED_MODEL: &str = include_str!("../../assets/lod-model.json");

/// A trained estimator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Estimator {
    /// Two-layer network ensemble.
    Mlp(Model),
    /// Ridge regression: u_k = clamp(b_k + w_k · z(x), 0, 1).
    Linear {
        /// Input scaling.
        standardizer: Standardizer,
        /// Per output: intercept followed by one weight per input.
        weights: Vec<Vec<f64>>,
    },
    /// The same u_k for every mesh.
    Constant {
        /// One position per level.
        u: Vec<f64>,
    },
}

impl Estimator {
    /// Short name (`mlp`, `linear`, `constant`).
    pub fn name(&self) -> &'static str {
        match self {
            Estimator::Mlp(_) => "mlp",
            Estimator::Linear { .. } => "linear",
            Estimator::Constant { .. } => "constant",
        }
    }

    /// Number of outputs.
    pub fn outputs(&self) -> usize {
        match self {
            Estimator::Mlp(m) => m.outputs(),
            Estimator::Linear { weights, .. } => weights.len(),
            Estimator::Constant { u } => u.len(),
        }
    }

    /// Positions u_k for a descriptor.
    pub fn predict(&self, x: &[f64]) -> Result<Vec<f64>> {
        match self {
            Estimator::Mlp(m) => m.predict(x),
            Estimator::Linear {
                standardizer,
                weights,
            } => {
                if x.len() != standardizer.mean.len() {
                    return Err(Error::input("linear model: wrong descriptor length"));
                }
                let z = standardizer.apply(x);
                Ok(weights
                    .iter()
                    .map(|w| {
                        (w[0] + w[1..].iter().zip(&z).map(|(a, b)| a * b).sum::<f64>())
                            .clamp(0.0, 1.0)
                    })
                    .collect())
            }
            Estimator::Constant { u } => Ok(u.clone()),
        }
    }

    /// Fits ridge regression with penalty `lambda` (intercept not penalised).
    pub fn fit_linear(xs: &[Vec<f64>], ys: &[Vec<f64>], lambda: f64) -> Result<Estimator> {
        if xs.is_empty() || xs.len() != ys.len() {
            return Err(Error::input("linear fit needs matching, non-empty data"));
        }
        let standardizer = Standardizer::fit(xs);
        let zs: Vec<Vec<f64>> = xs.iter().map(|x| standardizer.apply(x)).collect();
        let d = zs[0].len();
        let n = zs.len() as f64;
        // Inputs are centred, so the intercept is the mean target and the weights
        // solve (ZᵀZ + λ n I) w = Zᵀ(y − ȳ).
        let mut a = vec![0.0; d * d];
        for z in &zs {
            for i in 0..d {
                for j in 0..d {
                    a[i * d + j] += z[i] * z[j];
                }
            }
        }
        for i in 0..d {
            a[i * d + i] += lambda * n;
        }
        let k = ys[0].len();
        let mut weights = Vec::with_capacity(k);
        for o in 0..k {
            let mean = ys.iter().map(|y| y[o]).sum::<f64>() / n;
            let mut b = vec![0.0; d];
            for (z, y) in zs.iter().zip(ys) {
                for i in 0..d {
                    b[i] += z[i] * (y[o] - mean);
                }
            }
            let w = cholesky_solve(&a, d, &b).ok_or_else(|| {
                Error::input("linear fit: system not positive definite (raise the ridge penalty)")
            })?;
            let mut row = vec![mean];
            row.extend(w);
            weights.push(row);
        }
        Ok(Estimator::Linear {
            standardizer,
            weights,
        })
    }

    /// The constant predictor: the mean of each target.
    pub fn fit_constant(ys: &[Vec<f64>]) -> Result<Estimator> {
        let n = ys.len();
        if n == 0 {
            return Err(Error::input("constant fit needs data"));
        }
        let k = ys[0].len();
        Ok(Estimator::Constant {
            u: (0..k)
                .map(|o| ys.iter().map(|y| y[o]).sum::<f64>() / n as f64)
                .collect(),
        })
    }
}

/// A model file: estimator plus what it was trained for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelFile {
    /// Always [`MODEL_FORMAT`].
    pub format: String,
    /// Format version (1).
    pub version: u32,
    /// Number of levels the estimator predicts.
    pub levels: usize,
    /// Target rule of the training set.
    pub rule: TargetRule,
    /// Names of the descriptor entries, for checking compatibility.
    pub descriptor: Vec<String>,
    /// The estimator.
    pub estimator: Estimator,
    /// Training report (settings, meshes, leave-one-out results).
    #[serde(default)]
    pub training: serde_json::Value,
}

impl ModelFile {
    /// Parses and checks a model file's text.
    pub fn from_json(text: &str) -> Result<ModelFile> {
        let m: ModelFile =
            serde_json::from_str(text).map_err(|e| Error::input(format!("model file: {e}")))?;
        if m.format != MODEL_FORMAT || m.version != 1 {
            return Err(Error::input(format!(
                "model file: format {:?} version {} is not {MODEL_FORMAT:?} version 1",
                m.format, m.version
            )));
        }
        if m.descriptor != descriptor::names() {
            return Err(Error::input(
                "model file: descriptor entries differ from this version's",
            ));
        }
        if m.estimator.outputs() != m.levels {
            return Err(Error::input(
                "model file: estimator outputs differ from its level count",
            ));
        }
        if let Estimator::Mlp(net) = &m.estimator {
            net.validate()?;
            if net.inputs() != DESCRIPTOR_LEN {
                return Err(Error::input("model file: network input count is wrong"));
            }
        }
        Ok(m)
    }

    /// Reads a model file.
    pub fn read(path: &Path) -> Result<ModelFile> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        ModelFile::from_json(&text)
    }
}

/// Where level face counts came from (recorded in the manifest).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "source", rename_all = "snake_case")]
pub enum FaceSource {
    /// Given explicitly.
    Given,
    /// Predicted by a model.
    Predicted {
        /// Estimator kind.
        estimator: String,
        /// Target rule the model was trained with.
        rule: TargetRule,
    },
    /// Sub-range midpoints, because no model fits the request.
    Midpoints {
        /// Why.
        reason: String,
    },
}

/// What chooses face counts when none are given.
#[derive(Debug, Clone, PartialEq)]
pub enum Predictor {
    /// A trained model.
    Model(Box<ModelFile>),
    /// Midpoints of the sub-ranges.
    Midpoints,
}

impl Predictor {
    /// The embedded default model.
    pub fn embedded() -> Result<Predictor> {
        Ok(Predictor::Model(Box::new(ModelFile::from_json(
            EMBEDDED_MODEL,
        )?)))
    }

    /// Face counts (finest first) for `k` levels in `range` from descriptor `d`.
    pub fn predict(
        &self,
        d: &[f64],
        range: FaceRange,
        k: usize,
    ) -> Result<(Vec<usize>, FaceSource)> {
        let ranges = levels::sub_ranges(range, k);
        let (u, rule, source) = match self {
            Predictor::Model(m) if m.levels == k => {
                let u = m.estimator.predict(d)?;
                let src = FaceSource::Predicted {
                    estimator: m.estimator.name().into(),
                    rule: m.rule,
                };
                (u, m.rule, src)
            }
            Predictor::Model(m) => (
                vec![0.5; k],
                TargetRule::default(),
                FaceSource::Midpoints {
                    reason: format!("the model predicts {} levels, {k} asked for", m.levels),
                },
            ),
            Predictor::Midpoints => (
                vec![0.5; k],
                TargetRule::default(),
                FaceSource::Midpoints {
                    reason: "no model".into(),
                },
            ),
        };
        let mut f = targets::decode(&u, &ranges, rule);
        f.reverse();
        Ok((f, source))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ridge_recovers_a_linear_function() {
        // y = 0.2 + 0.1·x0 − 0.05·x1 exactly; tiny penalty ⇒ near-exact fit.
        let xs: Vec<Vec<f64>> = (0..20)
            .map(|i| vec![(i % 5) as f64, (i / 5) as f64 * 0.5])
            .collect();
        let ys: Vec<Vec<f64>> = xs
            .iter()
            .map(|x| vec![0.2 + 0.1 * x[0] - 0.05 * x[1]])
            .collect();
        let e = Estimator::fit_linear(&xs, &ys, 1e-10).unwrap();
        for (x, y) in xs.iter().zip(&ys) {
            assert!((e.predict(x).unwrap()[0] - y[0]).abs() < 1e-7);
        }
        let c = Estimator::fit_constant(&ys).unwrap();
        let mean = ys.iter().map(|y| y[0]).sum::<f64>() / 20.0;
        assert_eq!(c.predict(&xs[0]).unwrap(), vec![mean]);
    }

    #[test]
    fn embedded_model_loads() {
        let p = Predictor::embedded().unwrap();
        let Predictor::Model(m) = &p else { panic!() };
        assert_eq!(m.levels, 4);
    }

    #[test]
    fn midpoints_when_the_model_does_not_fit() {
        let r = FaceRange { lo: 1500, hi: 9500 };
        let (f, src) = Predictor::Midpoints
            .predict(&[0.0; DESCRIPTOR_LEN], r, 2)
            .unwrap();
        // Sub-ranges [1500, 5500], (5500, 9500]: midpoints 3500 and 7500, finest first.
        assert_eq!(f, vec![7500, 3500]);
        assert!(matches!(src, FaceSource::Midpoints { .. }));
    }

    #[test]
    fn bad_model_files_are_rejected() {
        assert!(ModelFile::from_json("{}").is_err());
        let mut v: serde_json::Value = serde_json::from_str(EMBEDDED_MODEL).unwrap();
        v["format"] = "something".into();
        assert!(ModelFile::from_json(&v.to_string()).is_err());
        let mut v: serde_json::Value = serde_json::from_str(EMBEDDED_MODEL).unwrap();
        v["levels"] = 7.into();
        assert!(ModelFile::from_json(&v.to_string()).is_err());
    }
}
