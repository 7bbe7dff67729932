//! The face-count predictor: a two-layer feed-forward network (one hidden layer of
//! tanh units, sigmoid outputs), as in Cretu & Payeur §III.D, trained full batch.
//!
//! Outline:
//! - inputs are z-scored with the training set's mean and standard deviation
//!   ([`Standardizer`]); a constant feature gets unit scale so it contributes zero;
//! - forward pass: h = tanh(W₁x + b₁), o = σ(W₂h + b₂);
//! - loss: ½·mean over samples of ‖o − y‖², plus ½·λ·(‖W₁‖² + ‖W₂‖²) (weight decay on
//!   weights, not biases); gradient by backpropagation;
//! - minimiser: full-batch L-BFGS (`lod::lbfgs`). MATLAB's `trainlm` (Levenberg–
//!   Marquardt) would need a dense solve with one unknown per weight (≈ 2000 for a
//!   46-40-4 net) at every iteration; L-BFGS needs only gradients and reaches the same
//!   kind of minimum of this small smooth problem;
//! - Glorot-uniform initial weights from a seeded `SplitMix64`; output biases start
//!   at the logit of the mean target. A [`Model`] averages the outputs of networks
//!   trained from several seeds, which removes most of the dependence on the
//!   initialisation.
//!
//! Models serialise to JSON with serde (the embedded default model is such a file).

use super::lbfgs;
use super::rng::SplitMix64;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// One network: `hidden` tanh units, `outputs` sigmoid units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Network {
    /// Number of inputs.
    pub inputs: usize,
    /// Number of hidden units.
    pub hidden: usize,
    /// Number of outputs.
    pub outputs: usize,
    /// Hidden weights, row-major `hidden × inputs`.
    pub w1: Vec<f64>,
    /// Hidden biases.
    pub b1: Vec<f64>,
    /// Output weights, row-major `outputs × hidden`.
    pub w2: Vec<f64>,
    /// Output biases.
    pub b2: Vec<f64>,
}

impl Network {
    fn param_count(inputs: usize, hidden: usize, outputs: usize) -> usize {
        hidden * inputs + hidden + outputs * hidden + outputs
    }

    fn from_params(inputs: usize, hidden: usize, outputs: usize, p: &[f64]) -> Network {
        let (w1, rest) = p.split_at(hidden * inputs);
        let (b1, rest) = rest.split_at(hidden);
        let (w2, b2) = rest.split_at(outputs * hidden);
        Network {
            inputs,
            hidden,
            outputs,
            w1: w1.to_vec(),
            b1: b1.to_vec(),
            w2: w2.to_vec(),
            b2: b2.to_vec(),
        }
    }

    fn check(&self) -> Result<()> {
        let ok = self.w1.len() == self.hidden * self.inputs
            && self.b1.len() == self.hidden
            && self.w2.len() == self.outputs * self.hidden
            && self.b2.len() == self.outputs;
        if ok {
            Ok(())
        } else {
            Err(Error::input("network weight arrays do not match its sizes"))
        }
    }

    /// Output for an (already standardised) input.
    pub fn forward(&self, x: &[f64]) -> Vec<f64> {
        let h: Vec<f64> = (0..self.hidden)
            .map(|j| {
                let row = &self.w1[j * self.inputs..(j + 1) * self.inputs];
                (self.b1[j] + dot(row, x)).tanh()
            })
            .collect();
        (0..self.outputs)
            .map(|k| {
                let row = &self.w2[k * self.hidden..(k + 1) * self.hidden];
                sigmoid(self.b2[k] + dot(row, &h))
            })
            .collect()
    }
}

/// Per-feature affine scaling to zero mean and unit variance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Standardizer {
    /// Training-set mean of each feature.
    pub mean: Vec<f64>,
    /// Training-set standard deviation of each feature (1 where it was zero).
    pub scale: Vec<f64>,
}

impl Standardizer {
    /// Fits the scaling to the rows of `xs`.
    pub fn fit(xs: &[Vec<f64>]) -> Standardizer {
        let d = xs.first().map_or(0, |x| x.len());
        let n = xs.len().max(1) as f64;
        let mut mean = vec![0.0; d];
        for x in xs {
            for (m, v) in mean.iter_mut().zip(x) {
                *m += v / n;
            }
        }
        let mut var = vec![0.0; d];
        for x in xs {
            for i in 0..d {
                var[i] += (x[i] - mean[i]).powi(2) / n;
            }
        }
        let scale = var
            .iter()
            .map(|&v| {
                let s = v.sqrt();
                if s > 1e-12 * (1.0 + s) {
                    s
                } else {
                    1.0
                }
            })
            .collect();
        Standardizer { mean, scale }
    }

    /// The standardised copy of `x`.
    pub fn apply(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .zip(self.mean.iter().zip(&self.scale))
            .map(|(v, (m, s))| (v - m) / s)
            .collect()
    }
}

/// A trained predictor: input scaling plus an ensemble of networks whose outputs are
/// averaged.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Model {
    /// Input scaling.
    pub standardizer: Standardizer,
    /// Networks trained from different seeds.
    pub networks: Vec<Network>,
}

impl Model {
    /// Number of inputs the model expects.
    pub fn inputs(&self) -> usize {
        self.standardizer.mean.len()
    }

    /// Number of outputs.
    pub fn outputs(&self) -> usize {
        self.networks.first().map_or(0, |n| n.outputs)
    }

    /// Checks that all sizes agree (for models read from files).
    pub fn validate(&self) -> Result<()> {
        if self.networks.is_empty() {
            return Err(Error::input("model has no networks"));
        }
        if self.standardizer.scale.len() != self.inputs() {
            return Err(Error::input("model scaling arrays differ in length"));
        }
        for n in &self.networks {
            n.check()?;
            if n.inputs != self.inputs() || n.outputs != self.outputs() {
                return Err(Error::input("model networks disagree in size"));
            }
        }
        Ok(())
    }

    /// Averaged output for a raw (unscaled) input.
    pub fn predict(&self, x: &[f64]) -> Result<Vec<f64>> {
        if x.len() != self.inputs() {
            return Err(Error::input(format!(
                "model expects {} inputs, got {}",
                self.inputs(),
                x.len()
            )));
        }
        let z = self.standardizer.apply(x);
        let mut out = vec![0.0; self.outputs()];
        for n in &self.networks {
            for (o, v) in out.iter_mut().zip(n.forward(&z)) {
                *o += v / self.networks.len() as f64;
            }
        }
        Ok(out)
    }
}

/// Training settings.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrainOptions {
    /// Hidden units (40 as in the paper).
    pub hidden: usize,
    /// Weight-decay coefficient λ.
    pub weight_decay: f64,
    /// L-BFGS iterations per network.
    pub max_iterations: usize,
    /// Networks in the ensemble, trained from seeds `seed, seed + 1, …`.
    pub ensemble: usize,
    /// First seed.
    pub seed: u64,
}

impl Default for TrainOptions {
    fn default() -> Self {
        TrainOptions {
            hidden: 40,
            weight_decay: 1e-3,
            max_iterations: 400,
            ensemble: 5,
            seed: 1,
        }
    }
}

/// Trains a model on rows `xs` (raw features) and targets `ys` (each in [0, 1]).
pub fn train(xs: &[Vec<f64>], ys: &[Vec<f64>], opts: &TrainOptions) -> Result<Model> {
    if xs.is_empty() || xs.len() != ys.len() {
        return Err(Error::input(format!(
            "training needs matching, non-empty inputs and targets ({} vs {})",
            xs.len(),
            ys.len()
        )));
    }
    let d = xs[0].len();
    let k = ys[0].len();
    if xs.iter().any(|x| x.len() != d) || ys.iter().any(|y| y.len() != k) || k == 0 {
        return Err(Error::input("training rows differ in length"));
    }
    if ys.iter().flatten().any(|v| !(0.0..=1.0).contains(v)) {
        return Err(Error::input("training targets must lie in [0, 1]"));
    }
    if opts.hidden == 0 || opts.ensemble == 0 {
        return Err(Error::input(
            "need at least one hidden unit and one network",
        ));
    }
    let standardizer = Standardizer::fit(xs);
    let zs: Vec<Vec<f64>> = xs.iter().map(|x| standardizer.apply(x)).collect();
    let networks = (0..opts.ensemble as u64)
        .map(|i| train_one(&zs, ys, opts.hidden, opts, opts.seed.wrapping_add(i)))
        .collect();
    Ok(Model {
        standardizer,
        networks,
    })
}

fn train_one(
    zs: &[Vec<f64>],
    ys: &[Vec<f64>],
    hidden: usize,
    opts: &TrainOptions,
    seed: u64,
) -> Network {
    let d = zs[0].len();
    let k = ys[0].len();
    let mut p = initial_params(d, hidden, k, ys, seed);
    let lb = lbfgs::Options {
        max_iterations: opts.max_iterations,
        ..lbfgs::Options::default()
    };
    let out = lbfgs::minimize(
        &mut p,
        |p, g| loss_and_gradient(p, zs, ys, d, hidden, k, opts.weight_decay, g),
        &lb,
    );
    log::debug!(
        "network seed {seed}: loss {:.3e} after {} iterations",
        out.value,
        out.iterations
    );
    Network::from_params(d, hidden, k, &p)
}

fn initial_params(d: usize, hidden: usize, k: usize, ys: &[Vec<f64>], seed: u64) -> Vec<f64> {
    let mut rng = SplitMix64::new(seed);
    let mut p = vec![0.0; Network::param_count(d, hidden, k)];
    let r1 = (6.0 / (d + hidden) as f64).sqrt();
    let r2 = (6.0 / (hidden + k) as f64).sqrt();
    let (w1, rest) = p.split_at_mut(hidden * d);
    let (_b1, rest) = rest.split_at_mut(hidden);
    let (w2, b2) = rest.split_at_mut(k * hidden);
    w1.iter_mut()
        .for_each(|w| *w = r1 * (2.0 * rng.next_f64() - 1.0));
    w2.iter_mut()
        .for_each(|w| *w = r2 * (2.0 * rng.next_f64() - 1.0));
    for (j, b) in b2.iter_mut().enumerate() {
        let m = ys.iter().map(|y| y[j]).sum::<f64>() / ys.len() as f64;
        let m = m.clamp(0.02, 0.98);
        *b = (m / (1.0 - m)).ln();
    }
    p
}

/// Loss (½·mean squared error + ½·λ·‖W‖²) and its gradient for parameters `p`.
#[allow(clippy::too_many_arguments)]
fn loss_and_gradient(
    p: &[f64],
    zs: &[Vec<f64>],
    ys: &[Vec<f64>],
    d: usize,
    hidden: usize,
    k: usize,
    lambda: f64,
    g: &mut [f64],
) -> f64 {
    g.iter_mut().for_each(|v| *v = 0.0);
    let (w1, rest) = p.split_at(hidden * d);
    let (b1, rest) = rest.split_at(hidden);
    let (w2, b2) = rest.split_at(k * hidden);
    let (gw1, rest) = g.split_at_mut(hidden * d);
    let (gb1, rest) = rest.split_at_mut(hidden);
    let (gw2, gb2) = rest.split_at_mut(k * hidden);
    let n = zs.len() as f64;
    let mut loss = 0.0;
    let mut h = vec![0.0; hidden];
    let mut dh = vec![0.0; hidden];
    let mut dz = vec![0.0; k];
    for (x, y) in zs.iter().zip(ys) {
        for j in 0..hidden {
            h[j] = (b1[j] + dot(&w1[j * d..(j + 1) * d], x)).tanh();
        }
        for o in 0..k {
            let out = sigmoid(b2[o] + dot(&w2[o * hidden..(o + 1) * hidden], &h));
            let e = out - y[o];
            loss += 0.5 * e * e / n;
            dz[o] = e / n * out * (1.0 - out);
        }
        dh.iter_mut().for_each(|v| *v = 0.0);
        for o in 0..k {
            gb2[o] += dz[o];
            for j in 0..hidden {
                gw2[o * hidden + j] += dz[o] * h[j];
                dh[j] += dz[o] * w2[o * hidden + j];
            }
        }
        for j in 0..hidden {
            let da = dh[j] * (1.0 - h[j] * h[j]);
            gb1[j] += da;
            for (gw, xi) in gw1[j * d..(j + 1) * d].iter_mut().zip(x) {
                *gw += da * xi;
            }
        }
    }
    for (gw, w) in gw1.iter_mut().zip(w1).chain(gw2.iter_mut().zip(w2)) {
        loss += 0.5 * lambda * w * w;
        *gw += lambda * w;
    }
    loss
}

fn sigmoid(z: f64) -> f64 {
    1.0 / (1.0 + (-z).exp())
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forward_pass_of_a_hand_set_network() {
        // One input, one hidden unit, one output. With x = ln 2: tanh(ln 2) = 3/5;
        // output weight (ln 3)/0.6 makes z = ln 3, and σ(ln 3) = 3/4.
        let net = Network {
            inputs: 1,
            hidden: 1,
            outputs: 1,
            w1: vec![1.0],
            b1: vec![0.0],
            w2: vec![3f64.ln() / 0.6],
            b2: vec![0.0],
        };
        let model = Model {
            // Raw input 1 + 2·ln 2 standardises to ln 2.
            standardizer: Standardizer {
                mean: vec![1.0],
                scale: vec![2.0],
            },
            networks: vec![net.clone(), net],
        };
        let out = model.predict(&[1.0 + 2.0 * 2f64.ln()]).unwrap();
        assert!((out[0] - 0.75).abs() < 1e-12, "{out:?}");
        assert!(model.predict(&[1.0, 2.0]).is_err());
    }

    #[test]
    fn two_hidden_units_combine_linearly_before_the_sigmoid() {
        // h = (tanh 0, tanh(ln 2)) = (0, 0.6); z = 5·0 + (−ln 3/0.6)·0.6 + 0 = −ln 3;
        // σ(−ln 3) = 1/4. Second output: bias only, σ(0) = 1/2.
        let net = Network {
            inputs: 2,
            hidden: 2,
            outputs: 2,
            w1: vec![1.0, -1.0, 0.0, 1.0],
            b1: vec![0.0, 0.0],
            w2: vec![5.0, -(3f64.ln()) / 0.6, 0.0, 0.0],
            b2: vec![0.0, 0.0],
        };
        let l2 = 2f64.ln();
        let out = net.forward(&[l2, l2]);
        assert!(
            (out[0] - 0.25).abs() < 1e-12 && (out[1] - 0.5).abs() < 1e-15,
            "{out:?}"
        );
    }

    #[test]
    fn gradient_matches_finite_differences() {
        let zs = vec![vec![0.3, -1.2], vec![1.5, 0.2], vec![-0.7, 0.9]];
        let ys = vec![vec![0.2, 0.9], vec![0.6, 0.1], vec![0.4, 0.5]];
        let (d, h, k) = (2, 3, 2);
        let p = initial_params(d, h, k, &ys, 11);
        let mut g = vec![0.0; p.len()];
        let mut scratch = vec![0.0; p.len()];
        loss_and_gradient(&p, &zs, &ys, d, h, k, 0.01, &mut g);
        for i in 0..p.len() {
            let eps = 1e-6;
            let mut pp = p.clone();
            pp[i] += eps;
            let fp = loss_and_gradient(&pp, &zs, &ys, d, h, k, 0.01, &mut scratch);
            pp[i] -= 2.0 * eps;
            let fm = loss_and_gradient(&pp, &zs, &ys, d, h, k, 0.01, &mut scratch);
            let num = (fp - fm) / (2.0 * eps);
            assert!((num - g[i]).abs() < 1e-8, "param {i}: {num} vs {}", g[i]);
        }
    }

    fn smooth_data() -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for i in 0..11 {
            for j in 0..11 {
                let (a, b) = (i as f64 / 10.0 * 3.0 - 1.5, j as f64 / 10.0 * 3.0 - 1.5);
                // Raw features on different scales; the standardiser must cope.
                xs.push(vec![100.0 * a + 7.0, 0.01 * b]);
                ys.push(vec![
                    0.5 + 0.4 * a.sin() * b.cos(),
                    0.2 + 0.1 * (a + b).tanh(),
                ]);
            }
        }
        (xs, ys)
    }

    #[test]
    fn fits_a_known_smooth_function() {
        let (xs, ys) = smooth_data();
        let opts = TrainOptions {
            hidden: 10,
            weight_decay: 1e-6,
            max_iterations: 1500,
            ensemble: 1,
            seed: 3,
        };
        let model = train(&xs, &ys, &opts).unwrap();
        let mse: f64 = xs
            .iter()
            .zip(&ys)
            .map(|(x, y)| {
                let o = model.predict(x).unwrap();
                (o[0] - y[0]).powi(2) + (o[1] - y[1]).powi(2)
            })
            .sum::<f64>()
            / xs.len() as f64;
        // The targets vary with variance ≈ 0.02; a working fit is far below it.
        assert!(mse < 2e-4, "mse {mse}");
        // Off-grid point: interpolates too.
        let (a, b) = (0.45, -0.75);
        let o = model.predict(&[100.0 * a + 7.0, 0.01 * b]).unwrap();
        assert!(
            (o[0] - (0.5 + 0.4 * f64::sin(a) * f64::cos(b))).abs() < 0.03,
            "{o:?}"
        );
    }

    #[test]
    fn training_is_deterministic_from_the_seed() {
        let (xs, ys) = smooth_data();
        let opts = TrainOptions {
            hidden: 6,
            max_iterations: 50,
            ensemble: 2,
            ..TrainOptions::default()
        };
        let a = train(&xs, &ys, &opts).unwrap();
        let b = train(&xs, &ys, &opts).unwrap();
        assert_eq!(a, b);
        let c = train(&xs, &ys, &TrainOptions { seed: 99, ..opts }).unwrap();
        assert_ne!(a.networks[0].w1, c.networks[0].w1);
    }

    #[test]
    fn model_round_trips_through_json() {
        let (xs, ys) = smooth_data();
        let opts = TrainOptions {
            hidden: 3,
            max_iterations: 5,
            ensemble: 1,
            ..TrainOptions::default()
        };
        let a = train(&xs, &ys, &opts).unwrap();
        let json = serde_json::to_string(&a).unwrap();
        let b: Model = serde_json::from_str(&json).unwrap();
        b.validate().unwrap();
        // serde_json writes f64 with shortest round-trip digits, so the copy is exact.
        assert_eq!(a, b);
    }

    #[test]
    fn rejects_bad_training_data() {
        assert!(train(&[], &[], &TrainOptions::default()).is_err());
        assert!(train(&[vec![1.0]], &[vec![1.5]], &TrainOptions::default()).is_err());
        assert!(train(
            &[vec![1.0], vec![1.0, 2.0]],
            &[vec![0.5], vec![0.5]],
            &TrainOptions::default()
        )
        .is_err());
    }
}
