//! The neural gas interest-point detector.
//!
//! References: T. Martinetz, K. Schulten, "A 'neural-gas' network learns topologies"
//! (ICANN 1991) and Martinetz, Berkovich, Schulten, "'Neural-gas' network for vector
//! quantization and its application to time-series prediction", IEEE TNN 4(4), 1993 (the
//! rank-based update and exponential schedules); the SOM Toolbox `neural_gas.m` (schedule
//! values, t_max = epochs · |O| draws with replacement); A.-M. Cretu, P. Payeur, "3D object
//! modeling with neural gas based selective densification of surface meshes" (the
//! detector: sparse cloud → gas → Delaunay → mean-edge threshold → interest points).
//!
//! Outline of [`NgDetector::detect`]:
//!
//! 1. sparse cloud O: NS input vertices ([`super::sampling`], U1 or U2);
//! 2. normalise O (centroid, RMS radius) so that the run does not depend on the mesh's
//!    placement or scale beyond rounding;
//! 3. [`train`]: N nodes start at N distinct points of O; for t = 0..t_max, draw x ∈ O,
//!    rank all nodes by squared distance (f32, ties by node index), and move node i by
//!    ε(t)·exp(−k_i/λ(t))·(x − w_i), with ε(t) = ε_i (ε_f/ε_i)^{t/t_max} and
//!    λ(t) = λ_i (λ_f/λ_i)^{t/t_max}; positions are accumulated in f64;
//! 4. tessellate the nodes ([`super::graph`]: CHL graph from dense surface samples, or a
//!    2D Delaunay), threshold at the mean edge length, pick interest nodes (R1/R2);
//! 5. map interest nodes to their nearest input vertices, in the normalised frame
//!    ([`super::map`]; the vertex index is built while the gas trains).
//!
//! Exact speed-up (rank truncation): a node of rank ≥ K receives at most a fraction
//! Σ_{k≥K} e^{−k/λ} / Σ_{k≥0} e^{−k/λ} = e^{−K/λ} of the step's update mass. With
//! `truncation` = δ > 0, only the K = ⌈λ ln(1/δ)⌉ nearest nodes are ranked (selection, then
//! a sort of those K) and updated, so each skipped node would have moved by less than
//! ε·δ·|x − w| in that step. δ = 0 ranks and updates all nodes (the literal rule).
//!
//! Exact speed-up (ranking): the f32 node copies sit in slots re-sorted along a Z-order
//! curve every 1024 steps, with a bounding box per 64 slots; a draw computes distances
//! only in the groups whose box is within the rank threshold. Keys carry the node index,
//! so the ranking, ties included, is the same as a full sort's (tested).
//!
//! The gas is single-threaded and seeded (ChaCha8); the surface samples are drawn and
//! the vertex index of the mapping is built on the other core meanwhile. The other
//! stages run their per-element passes in parallel with results that do not depend on
//! the split, so a seed gives bit-identical results on any machine and thread count.

use super::graph::{self, InterestRule, Output, Tessellation};
use super::sampling::{self, below, SparseCloud};
use super::{candidate_vertices, map, Detection, Detector};
use crate::{Error, Mesh, Result};
use rand_chacha::ChaCha8Rng;
use rand_core::SeedableRng;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Size and schedules of one neural gas run (see the module docs for the rule).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GasParams {
    /// Number of nodes N.
    pub nodes: usize,
    /// Initial step size ε_i.
    pub eps_i: f64,
    /// Final step size ε_f.
    pub eps_f: f64,
    /// Initial neighbourhood range λ_i.
    pub lambda_i: f64,
    /// Final neighbourhood range λ_f.
    pub lambda_f: f64,
    /// Number of adaptation steps t_max (inputs drawn with replacement).
    pub steps: usize,
    /// Seed of the initialisation and of the input draws.
    pub seed: u64,
    /// Rank truncation bound δ (0 = rank and update every node).
    pub truncation: f64,
}

/// Salt separating the initialisation stream from the input-draw stream.
const INIT_SALT: u64 = 0x9e37_79b9_7f4a_7c15;

/// Trains a neural gas on `data` and returns the node positions (f64).
///
/// Fails if `data` is empty, `nodes` is 0 or exceeds the number of data points, or a
/// schedule value is out of range.
pub fn train(data: &[[f32; 3]], p: &GasParams) -> Result<Vec<[f64; 3]>> {
    let n = p.nodes;
    if data.is_empty() {
        return Err(Error::input("neural gas: no training points"));
    }
    if n == 0 || n > data.len() || n > u32::MAX as usize {
        return Err(Error::input(format!(
            "neural gas: {n} nodes for {} training points (need 1 ..= points)",
            data.len()
        )));
    }
    let ok = |v: f64| v.is_finite() && v > 0.0;
    if !(ok(p.eps_i) && ok(p.eps_f) && p.eps_i <= 1.0 && p.eps_f <= 1.0) {
        return Err(Error::input(format!(
            "neural gas: step sizes must lie in (0, 1], got {} and {}",
            p.eps_i, p.eps_f
        )));
    }
    if !(ok(p.lambda_i) && ok(p.lambda_f)) {
        return Err(Error::input(format!(
            "neural gas: neighbourhood ranges must be positive, got {} and {}",
            p.lambda_i, p.lambda_f
        )));
    }
    if !(p.truncation >= 0.0 && p.truncation < 1.0) {
        return Err(Error::input(format!(
            "neural gas: truncation bound must lie in [0, 1), got {}",
            p.truncation
        )));
    }
    // Initial nodes: N distinct training points.
    let idx: Vec<u32> = (0..data.len() as u32).collect();
    let init = sampling::random_subset(&idx, n, p.seed ^ INIT_SALT);
    let mut w: Vec<[f64; 3]> = init
        .iter()
        .map(|&i| data[i as usize].map(|c| c as f64))
        .collect();
    // Ranking state: f32 copies of the nodes in *slot* order, which is re-sorted along a
    // Z-order curve every `REORDER` steps so that nearby nodes sit in nearby slots (the
    // block scan of [`Ranker::nearest_k`] then skips long runs of far blocks). Keys carry
    // the node index, not the slot, so the ranking does not depend on the slot order.
    let mut r = Ranker::new(&w);
    let mut keys = vec![0u64; n];
    let mut rng = ChaCha8Rng::seed_from_u64(p.seed);
    let ln_eps = (p.eps_f / p.eps_i).ln();
    let ln_lam = (p.lambda_f / p.lambda_i).ln();
    let ln_inv_delta = if p.truncation > 0.0 {
        (1.0 / p.truncation).ln()
    } else {
        f64::INFINITY
    };
    let steps = p.steps.max(1) as f64;
    for t in 0..p.steps {
        if t % REORDER == 0 {
            r.reorder();
        }
        let frac = t as f64 / steps;
        let eps = p.eps_i * (ln_eps * frac).exp();
        let lam = p.lambda_i * (ln_lam * frac).exp();
        let x = data[below(&mut rng, data.len())];
        let k = if ln_inv_delta.is_finite() {
            ((lam * ln_inv_delta).ceil() as usize).clamp(1, n)
        } else {
            n
        };
        let k = r.nearest_k(x, k, &mut keys);
        let q = (-1.0 / lam).exp();
        let xd = x.map(|c| c as f64);
        let mut h = eps;
        for &key in &keys[..k] {
            let i = (key & 0xffff_ffff) as usize;
            let wi = &mut w[i];
            wi[0] += h * (xd[0] - wi[0]);
            wi[1] += h * (xd[1] - wi[1]);
            wi[2] += h * (xd[2] - wi[2]);
            r.set(i, *wi);
            h *= q;
            if h == 0.0 {
                break;
            }
        }
    }
    Ok(w)
}

/// Steps between two re-sorts of the ranking slots.
const REORDER: usize = 1024;

/// Stride of the subsample that estimates the k-th distance in [`Ranker::nearest_k`].
const STRIDE: usize = 16;

/// Slots per block of the candidate scan in [`Ranker::nearest_k`].
const BLOCK: usize = 8;

/// Slots per group with a bounding box (a multiple of `BLOCK`).
const GROUP: usize = 64;

/// The nodes as f32 structure-of-arrays in slot order, for ranking.
struct Ranker {
    xs: Vec<f32>,
    ys: Vec<f32>,
    zs: Vec<f32>,
    /// Node index of each slot.
    node: Vec<u32>,
    /// Slot of each node.
    slot: Vec<u32>,
    /// Bounding box `[lo, hi]` of the slots of each group of `GROUP` slots (grown when a
    /// node moves, recomputed at each re-sort).
    boxes: Vec<[[f32; 3]; 2]>,
    sub: Vec<u32>,
}

/// The sort key of node `i` at squared distance `d`: for non-negative floats the bit
/// patterns order like the values, so sorting `(bits << 32) | index` ranks by distance
/// with ties broken by node index.
#[inline(always)]
fn key(i: u32, d: f32) -> u64 {
    ((d.to_bits() as u64) << 32) | i as u64
}

impl Ranker {
    fn new(w: &[[f64; 3]]) -> Ranker {
        let n = w.len();
        Ranker {
            xs: w.iter().map(|q| q[0] as f32).collect(),
            ys: w.iter().map(|q| q[1] as f32).collect(),
            zs: w.iter().map(|q| q[2] as f32).collect(),
            node: (0..n as u32).collect(),
            slot: (0..n as u32).collect(),
            boxes: vec![[[0.0; 3]; 2]; n / GROUP],
            sub: Vec::with_capacity(n / STRIDE + 1),
        }
    }

    /// Recomputes the group boxes.
    fn fit_boxes(&mut self) {
        for (g, b) in self.boxes.iter_mut().enumerate() {
            let r = g * GROUP..(g + 1) * GROUP;
            for (k, c) in [&self.xs[r.clone()], &self.ys[r.clone()], &self.zs[r]]
                .into_iter()
                .enumerate()
            {
                b[0][k] = c.iter().cloned().fold(f32::INFINITY, f32::min);
                b[1][k] = c.iter().cloned().fold(f32::NEG_INFINITY, f32::max);
            }
        }
    }

    /// Stores node `i`'s new position.
    #[inline]
    fn set(&mut self, i: usize, p: [f64; 3]) {
        let s = self.slot[i] as usize;
        let q = p.map(|c| c as f32);
        self.xs[s] = q[0];
        self.ys[s] = q[1];
        self.zs[s] = q[2];
        if let Some(b) = self.boxes.get_mut(s / GROUP) {
            for k in 0..3 {
                b[0][k] = b[0][k].min(q[k]);
                b[1][k] = b[1][k].max(q[k]);
            }
        }
    }

    /// Re-sorts the slots by the Z-order code of the node positions (10 bits per axis
    /// over their bounding box), ties by node index.
    fn reorder(&mut self) {
        let n = self.node.len();
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for s in 0..n {
            for (k, c) in [self.xs[s], self.ys[s], self.zs[s]].into_iter().enumerate() {
                lo[k] = lo[k].min(c);
                hi[k] = hi[k].max(c);
            }
        }
        let scale = [0, 1, 2].map(|k| {
            let e = hi[k] - lo[k];
            if e > 0.0 {
                1023.0 / e
            } else {
                0.0
            }
        });
        let mut order: Vec<(u32, u32, u32)> = (0..n)
            .map(|s| {
                let c = [self.xs[s], self.ys[s], self.zs[s]];
                let q = [0, 1, 2].map(|k| (((c[k] - lo[k]) * scale[k]) as u32).min(1023));
                (morton10(q), self.node[s], s as u32)
            })
            .collect();
        order.sort_unstable();
        let (xs, ys, zs) = (self.xs.clone(), self.ys.clone(), self.zs.clone());
        for (s, &(_, node, old)) in order.iter().enumerate() {
            let old = old as usize;
            self.xs[s] = xs[old];
            self.ys[s] = ys[old];
            self.zs[s] = zs[old];
            self.node[s] = node;
            self.slot[node as usize] = s as u32;
        }
        self.fit_boxes();
    }

    /// Puts the `k` smallest sort keys with respect to `x`, ascending, in `keys[..k]`
    /// and returns `k`.
    ///
    /// A threshold T is estimated from every `STRIDE`-th slot (a slightly generous rank
    /// in that subsample); the nodes with distance ≤ T are collected by a scan that
    /// computes `BLOCK` distances at a time and skips blocks without a candidate. If
    /// there are at least `k` candidates they contain the `k` smallest keys (every other
    /// node is farther than all of them), which are then selected and sorted; otherwise
    /// every node is. The result is exactly the first `k` of the fully sorted key
    /// sequence, whatever the slot order and T.
    fn nearest_k(&mut self, x: [f32; 3], k: usize, keys: &mut [u64]) -> usize {
        let n = self.node.len();
        let (xs, ys, zs, node) = (&self.xs[..n], &self.ys[..n], &self.zs[..n], &self.node[..n]);
        let dist = |s: usize| {
            let dx = xs[s] - x[0];
            let dy = ys[s] - x[1];
            let dz = zs[s] - x[2];
            dx * dx + dy * dy + dz * dz
        };
        let all = |keys: &mut [u64]| {
            for (s, out) in keys.iter_mut().enumerate() {
                *out = key(node[s], dist(s));
            }
        };
        if 2 * k >= n {
            all(keys);
            keys.select_nth_unstable(k - 1);
            keys[..k].sort_unstable();
            return k;
        }
        let sub = &mut self.sub;
        sub.clear();
        sub.extend((0..n).step_by(STRIDE).map(|s| dist(s).to_bits()));
        let r = (k * 3 / (2 * STRIDE) + 2).min(sub.len() - 1);
        let (_, &mut t, _) = sub.select_nth_unstable(r);
        // Non-negative, non-NaN floats compare like their bits.
        let t = f32::from_bits(t);
        let mut m = 0;
        // A group whose box is farther than T holds no candidate. The box distance is
        // computed with the same operations in the same order as a node's, and rounding
        // is monotone, so it never exceeds the distance of a node inside the box.
        let (boxes, n_grouped) = (&self.boxes, self.boxes.len() * GROUP);
        for (g, bx) in boxes.iter().enumerate() {
            let gap = [0, 1, 2].map(|k| {
                if x[k] < bx[0][k] {
                    bx[0][k] - x[k]
                } else if x[k] > bx[1][k] {
                    x[k] - bx[1][k]
                } else {
                    0.0
                }
            });
            if gap[0] * gap[0] + gap[1] * gap[1] + gap[2] * gap[2] > t {
                continue;
            }
            let r = g * GROUP..(g + 1) * GROUP;
            let blocks = xs[r.clone()]
                .chunks_exact(BLOCK)
                .zip(ys[r.clone()].chunks_exact(BLOCK))
                .zip(zs[r].chunks_exact(BLOCK));
            for (b, ((bx, by), bz)) in blocks.enumerate() {
                // The same expression as `dist`, spelt out for the vectoriser.
                let mut d = [0f32; BLOCK];
                for j in 0..BLOCK {
                    let dx = bx[j] - x[0];
                    let dy = by[j] - x[1];
                    let dz = bz[j] - x[2];
                    d[j] = dx * dx + dy * dy + dz * dz;
                }
                let mut hit = false;
                for &dj in &d {
                    hit |= dj <= t;
                }
                if hit {
                    let base = g * GROUP + b * BLOCK;
                    for (j, &dj) in d.iter().enumerate() {
                        keys[m] = key(node[base + j], dj);
                        m += (dj <= t) as usize;
                    }
                }
            }
        }
        for (s, &id) in node.iter().enumerate().skip(n_grouped) {
            let d = dist(s);
            keys[m] = key(id, d);
            m += (d <= t) as usize;
        }
        if m < k {
            all(keys);
            m = n;
        }
        let cand = &mut keys[..m];
        if m > k {
            cand.select_nth_unstable(k - 1);
        }
        cand[..k].sort_unstable();
        k
    }
}

/// Interleaves three 10-bit coordinates (Z-order / Morton code).
fn morton10(c: [u32; 3]) -> u32 {
    fn spread(mut x: u32) -> u32 {
        x &= 0x3ff;
        x = (x | x << 16) & 0x0300_00ff;
        x = (x | x << 8) & 0x0300_f00f;
        x = (x | x << 4) & 0x030c_30c3;
        x = (x | x << 2) & 0x0924_9249;
        x
    }
    spread(c[0]) | spread(c[1]) << 1 | spread(c[2]) << 2
}

/// Options of the neural gas detector.
///
/// The defaults were chosen on the interest point benchmark (dataset B, σ index 2,
/// n ≥ 8, 33 models; BENCHMARKS.md "Interest points" has the full table), judged by the
/// margin over the same number of random vertices:
///
/// | sparse cloud, rule, output | points | FNE at r = .03 / .05 / .08 (random) |
/// |---|---|---|
/// | U1, R1, nodes (paper, literal) | 1239 | .039 .000 .000 (.011 .000 .000) |
/// | U1, R2, nodes | 309 | .224 .066 .017 (.361 .068 .010) |
/// | U2, R2, nodes | 353 | .093 .024 .008 (.305 .040 .002) |
/// | **U2, R2, clusters** | 104 | .345 .141 .068 (.654 .335 .103) |
///
/// (λ_i = 10, 5 epochs; with λ_i = N/2: .564 .336 .175 against .686 .395 .176.) R1 marks
/// ~90 % of the nodes, so it cannot beat random; one point per dense region beats random
/// at every radius and gives a count that leaves room for the frozen n-rings of an LOD.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NgOptions {
    /// Number of nodes ND (default 1500). Lowered to ⌊(NS − 1)/2⌋ when the mesh is too
    /// small for ND < NS/2.
    pub nodes: usize,
    /// Size NS of the sparse cloud (default `None` = 3·ND, capped at the vertex count).
    pub sparse_points: Option<usize>,
    /// How the sparse cloud is drawn (default U2, quadric decimation).
    pub sparse_cloud: SparseCloud,
    /// U2 on big meshes: with more than `prereduce`·NS vertices, the mesh is first
    /// reduced to about that many by vertex clustering (one O(F) pass) and the quadric
    /// decimation runs on the result (default 1.5; 0 = always decimate the input itself).
    /// On the benchmark (mean of seeds 0–2) FNE at r = .03 / .05 / .08 was .418 .163 .054
    /// with 1.5 and .418 .183 .057 with 0; at 1.4M faces the cloud costs ~0.3 s instead
    /// of tens of seconds.
    pub prereduce: f64,
    /// Initial step size ε_i (default 0.5).
    pub eps_i: f64,
    /// Final step size ε_f (default 0.005).
    pub eps_f: f64,
    /// Initial neighbourhood range λ_i (default 10, the Martinetz et al. 1993 value; the
    /// SOM Toolbox's N/2 measured worse and is ~3× slower).
    pub lambda_i: f64,
    /// Final neighbourhood range λ_f (default 0.01).
    pub lambda_f: f64,
    /// Training length in epochs, t_max = epochs · NS (default 5).
    pub epochs: f64,
    /// Training length in steps; overrides `epochs` when set.
    pub steps: Option<usize>,
    /// Seed of every random choice (default 0).
    pub seed: u64,
    /// Rank truncation bound δ (default 1e-12; 0 = exact rule without truncation).
    pub truncation: f64,
    /// Graph on the trained nodes (default CHL).
    pub tessellation: Tessellation,
    /// Surface samples per node for the CHL graph (default 50).
    pub samples_per_node: usize,
    /// Interest-node rule (default R2; R1, the paper's literal rule, marks ~90 % of the
    /// nodes).
    pub rule: InterestRule,
    /// Every interest node, or one per dense region (default: one per region).
    pub output: Output,
}

impl Default for NgOptions {
    fn default() -> Self {
        NgOptions {
            nodes: 1500,
            sparse_points: None,
            sparse_cloud: SparseCloud::Decimate,
            prereduce: 1.5,
            eps_i: 0.5,
            eps_f: 0.005,
            lambda_i: 10.0,
            lambda_f: 0.01,
            epochs: 5.0,
            steps: None,
            seed: 0,
            truncation: 1e-12,
            tessellation: Tessellation::Chl,
            samples_per_node: 50,
            rule: InterestRule::R2,
            output: Output::Clusters,
        }
    }
}

/// The neural gas detector.
#[derive(Debug, Clone, Default)]
pub struct NgDetector {
    /// Its options.
    pub options: NgOptions,
}

impl NgDetector {
    /// A detector with the given options.
    pub fn new(options: NgOptions) -> NgDetector {
        NgDetector { options }
    }
}

/// Centroid and RMS radius of `pts` (radius 1 for a single point or coincident points).
fn normaliser(pts: &[[f32; 3]]) -> ([f64; 3], f64) {
    let n = pts.len().max(1) as f64;
    let mut c = [0f64; 3];
    for p in pts {
        for k in 0..3 {
            c[k] += p[k] as f64;
        }
    }
    c = c.map(|v| v / n);
    let mut r2 = 0.0;
    for p in pts {
        for k in 0..3 {
            r2 += (p[k] as f64 - c[k]).powi(2);
        }
    }
    let r = (r2 / n).sqrt();
    (c, if r > 0.0 { r } else { 1.0 })
}

impl Detector for NgDetector {
    fn name(&self) -> &str {
        "ng"
    }

    fn detect(&self, mesh: &Mesh) -> Result<Detection> {
        let start = Instant::now();
        let o = &self.options;
        if o.nodes == 0 {
            return Err(Error::input("neural gas: nodes must be at least 1"));
        }
        if !(o.epochs.is_finite() && o.epochs > 0.0) && o.steps.is_none() {
            return Err(Error::input(format!(
                "neural gas: epochs must be positive, got {}",
                o.epochs
            )));
        }
        if !(o.prereduce.is_finite() && o.prereduce >= 0.0) {
            return Err(Error::input(format!(
                "neural gas: prereduce must be a finite number ≥ 0, got {}",
                o.prereduce
            )));
        }
        let cand = candidate_vertices(mesh)?;
        if cand.len() < 3 {
            return Err(Error::input(format!(
                "neural gas needs at least 3 distinct vertices, the mesh has {}",
                cand.len()
            )));
        }
        let ns = o.sparse_points.unwrap_or(3 * o.nodes).min(cand.len());
        if ns < 3 {
            return Err(Error::input(format!(
                "neural gas: sparse cloud of {ns} points is too small"
            )));
        }
        let nodes = o.nodes.min((ns - 1) / 2).max(1);
        if nodes < o.nodes {
            log::info!(
                "neural gas: {} nodes lowered to {nodes} for a sparse cloud of {ns} points",
                o.nodes
            );
        }
        let sampling::Cloud {
            vertices: cloud,
            face_area,
        } = sampling::sparse_cloud(mesh, &cand, ns, o.sparse_cloud, o.seed, o.prereduce)?;
        // Decimation may leave a few vertices more or fewer than asked.
        let ns = cloud.len();
        if ns < 3 {
            return Err(Error::input(format!(
                "neural gas: sparse cloud of {ns} points is too small"
            )));
        }
        let nodes = nodes.min((ns - 1) / 2).max(1);
        let cloud_pos: Vec<[f32; 3]> = cloud.iter().map(|&v| mesh.positions[v as usize]).collect();
        let (c, r) = normaliser(&cloud_pos);
        let to_unit = |p: &[f32; 3]| -> [f32; 3] {
            [
                ((p[0] as f64 - c[0]) / r) as f32,
                ((p[1] as f64 - c[1]) / r) as f32,
                ((p[2] as f64 - c[2]) / r) as f32,
            ]
        };
        let data: Vec<[f32; 3]> = cloud_pos.iter().map(to_unit).collect();
        let steps = o
            .steps
            .unwrap_or_else(|| (o.epochs * ns as f64).round() as usize);
        let params = GasParams {
            nodes,
            eps_i: o.eps_i,
            eps_f: o.eps_f,
            lambda_i: o.lambda_i,
            lambda_f: o.lambda_f,
            steps,
            seed: o.seed,
            truncation: o.truncation,
        };
        let t_cloud = start.elapsed().as_secs_f64();
        // The surface samples and the vertex index of the mapping do not depend on the
        // gas: they are built on the other core while the (single-threaded) gas trains.
        let (w, (samples, vertex_index)) = rayon::join(
            || train(&data, &params),
            || {
                let samples: Vec<[f32; 3]> = match o.tessellation {
                    Tessellation::Chl => sampling::surface_samples(
                        mesh,
                        o.samples_per_node * nodes,
                        &cand,
                        face_area.as_deref(),
                    )
                    .iter()
                    .map(to_unit)
                    .collect(),
                    Tessellation::Delaunay2d => Vec::new(),
                };
                (samples, map::VertexIndex::new(mesh, &cand, to_unit))
            },
        );
        let w = w?;
        let t_train = start.elapsed().as_secs_f64();
        let unit_nodes: Vec<[f32; 3]> = w.iter().map(|q| q.map(|v| v as f32)).collect();
        let edges = match o.tessellation {
            Tessellation::Chl => graph::chl_edges(&unit_nodes, &samples),
            Tessellation::Delaunay2d => graph::delaunay2d_edges(&unit_nodes),
        };
        let (mut interest, tau) = graph::interest_nodes(&unit_nodes, &edges, o.rule);
        if o.output == Output::Clusters {
            interest = graph::cluster_representatives(&unit_nodes, &edges, &interest, tau);
        }
        let world_nodes: Vec<[f32; 3]> = w
            .iter()
            .map(|q| {
                [
                    (q[0] * r + c[0]) as f32,
                    (q[1] * r + c[1]) as f32,
                    (q[2] * r + c[2]) as f32,
                ]
            })
            .collect();
        let picked: Vec<[f32; 3]> = interest.iter().map(|&i| unit_nodes[i as usize]).collect();
        let t_graph = start.elapsed().as_secs_f64();
        let vertices = vertex_index.nearest_vertices(&picked);
        let t_end = start.elapsed().as_secs_f64();
        log::debug!(
            "ng: cloud {:.1} ms, gas {:.1} ms, graph {:.1} ms, mapping {:.1} ms",
            1e3 * t_cloud,
            1e3 * (t_train - t_cloud),
            1e3 * (t_graph - t_train),
            1e3 * (t_end - t_graph)
        );
        let json = serde_json::json!({
            "nodes": nodes,
            "sparse_points": ns,
            "sparse_cloud": o.sparse_cloud,
            "prereduce": o.prereduce,
            "eps_i": params.eps_i,
            "eps_f": params.eps_f,
            "lambda_i": params.lambda_i,
            "lambda_f": params.lambda_f,
            "steps": steps,
            "seed": o.seed,
            "truncation": o.truncation,
            "tessellation": o.tessellation,
            "samples_per_node": o.samples_per_node,
            "rule": o.rule,
            "output": o.output,
            "edges": edges.len(),
            "threshold": tau * r,
            "interest_nodes": interest.len(),
        });
        let mut d = Detection::with_vertices("ng", json, mesh, vertices);
        d.nodes = world_nodes;
        d.interest_nodes = interest;
        d.seconds = start.elapsed().as_secs_f64();
        d.stages = vec![
            ("sparse cloud".to_string(), t_cloud),
            ("gas".to_string(), t_train - t_cloud),
            ("tessellation".to_string(), t_graph - t_train),
            ("mapping".to_string(), t_end - t_graph),
        ];
        Ok(d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` points from a seeded generator, uniform in `[0, sx] × [0, sy] × {0}`.
    fn uniform(n: usize, sx: f32, sy: f32, seed: u64) -> Vec<[f32; 3]> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut u = || (rand_core::RngCore::next_u32(&mut rng) >> 8) as f32 / (1u32 << 24) as f32;
        (0..n).map(|_| [u() * sx, u() * sy, 0.0]).collect()
    }

    fn params(nodes: usize, steps: usize) -> GasParams {
        GasParams {
            nodes,
            eps_i: 0.5,
            eps_f: 0.005,
            lambda_i: nodes as f64 / 2.0,
            lambda_f: 0.01,
            steps,
            seed: 3,
            truncation: 1e-12,
        }
    }

    #[test]
    fn one_node_ends_at_the_data_mean() {
        // Uniform on [0,1]² (σ ≈ 0.29 per axis): with ε ending at 0.005 the single node is
        // an exponential moving average of the last few hundred inputs, whose spread is
        // σ·√(ε/2) ≈ 0.015; 0.05 is more than three of those.
        let data = uniform(2000, 1.0, 1.0, 1);
        let w = train(&data, &params(1, 20_000)).unwrap();
        let n = data.len() as f64;
        let mean: Vec<f64> = (0..3)
            .map(|k| data.iter().map(|p| p[k] as f64).sum::<f64>() / n)
            .collect();
        for k in 0..3 {
            assert!((w[0][k] - mean[k]).abs() < 0.05, "{:?} vs {mean:?}", w[0]);
        }
    }

    #[test]
    fn node_density_follows_the_square_root_of_data_density() {
        // Left half of [0,2]×[0,1] holds 4× the points of the right half. Neural gas
        // magnification on 2D data is d/(d+2) = 1/2, so the node ratio should be near
        // √4 = 2 (not 1, not 4). Boundary effects and a finite run: accept 1.6..2.5.
        let mut data = uniform(4000, 1.0, 1.0, 5);
        data.extend(
            uniform(1000, 1.0, 1.0, 6)
                .into_iter()
                .map(|p| [p[0] + 1.0, p[1], 0.0]),
        );
        let w = train(&data, &params(90, 60_000)).unwrap();
        let left = w.iter().filter(|q| q[0] < 1.0).count() as f64;
        let right = w.len() as f64 - left;
        let ratio = left / right;
        eprintln!("node ratio {ratio} ({left} / {right})");
        assert!(
            (1.6..=2.5).contains(&ratio),
            "ratio {ratio} ({left} / {right})"
        );
    }

    #[test]
    fn same_seed_is_bit_identical_and_truncation_stays_within_its_bound() {
        let data = uniform(3000, 1.0, 1.0, 9);
        let p = params(120, 8000);
        let a = train(&data, &p).unwrap();
        let b = train(&data, &p).unwrap();
        assert!(a
            .iter()
            .zip(&b)
            .all(|(x, y)| x.map(f64::to_bits) == y.map(f64::to_bits)));
        let c = train(&data, &GasParams { seed: 4, ..p }).unwrap();
        assert_ne!(a, c);
        // Exact rule: every node ranked and updated. Truncated units would have moved by
        // less than ε·δ·diam per step; over 8000 steps that is < 1e-8 here, far below the
        // f32 ranking resolution, so the runs agree to that bound.
        let exact = train(
            &data,
            &GasParams {
                truncation: 0.0,
                ..p
            },
        )
        .unwrap();
        let diff = a
            .iter()
            .zip(&exact)
            .flat_map(|(x, y)| (0..3).map(move |k| (x[k] - y[k]).abs()))
            .fold(0.0, f64::max);
        assert!(diff < 1e-8, "max difference {diff}");
    }

    /// The training loop with the ranking done the slow, obvious way: every node's key,
    /// a full sort, the first K.
    fn train_by_full_sort(data: &[[f32; 3]], p: &GasParams) -> Vec<[f64; 3]> {
        let n = p.nodes;
        let idx: Vec<u32> = (0..data.len() as u32).collect();
        let init = sampling::random_subset(&idx, n, p.seed ^ INIT_SALT);
        let mut w: Vec<[f64; 3]> = init
            .iter()
            .map(|&i| data[i as usize].map(|c| c as f64))
            .collect();
        let mut rng = ChaCha8Rng::seed_from_u64(p.seed);
        let ln_inv_delta = (1.0 / p.truncation).ln();
        for t in 0..p.steps {
            let frac = t as f64 / p.steps as f64;
            let eps = p.eps_i * ((p.eps_f / p.eps_i).ln() * frac).exp();
            let lam = p.lambda_i * ((p.lambda_f / p.lambda_i).ln() * frac).exp();
            let x = data[below(&mut rng, data.len())];
            let k = ((lam * ln_inv_delta).ceil() as usize).clamp(1, n);
            let mut keys: Vec<u64> = w
                .iter()
                .enumerate()
                .map(|(i, q)| {
                    let d = [0, 1, 2].map(|c| q[c] as f32 - x[c]);
                    key(i as u32, d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
                })
                .collect();
            keys.sort_unstable();
            let mut h = eps;
            let q = (-1.0 / lam).exp();
            for &kk in &keys[..k] {
                let wi = &mut w[(kk & 0xffff_ffff) as usize];
                for c in 0..3 {
                    wi[c] += h * (x[c] as f64 - wi[c]);
                }
                h *= q;
                if h == 0.0 {
                    break;
                }
            }
        }
        w
    }

    #[test]
    fn fast_ranking_equals_a_full_sort_bit_for_bit() {
        // Clustered data (many near-ties) and a node count that is not a multiple of the
        // block or the stride, with λ_i = 10 (the default) and λ_i = N/2 (wide ranks).
        let mut data = uniform(2000, 1.0, 1.0, 11);
        data.extend(uniform(500, 0.01, 0.01, 12));
        for lambda_i in [10.0, 101.0 / 2.0] {
            let p = GasParams {
                lambda_i,
                ..params(101, 6000)
            };
            let fast = train(&data, &p).unwrap();
            let slow = train_by_full_sort(&data, &p);
            assert!(fast
                .iter()
                .zip(&slow)
                .all(|(a, b)| a.map(f64::to_bits) == b.map(f64::to_bits)));
        }
    }

    #[test]
    fn bad_parameters_are_errors() {
        let data = uniform(10, 1.0, 1.0, 1);
        assert!(train(&data, &params(11, 10)).is_err());
        assert!(train(&data, &params(0, 10)).is_err());
        assert!(train(&[], &params(1, 10)).is_err());
        assert!(train(
            &data,
            &GasParams {
                eps_i: 1.5,
                ..params(2, 10)
            }
        )
        .is_err());
        assert!(train(
            &data,
            &GasParams {
                lambda_f: 0.0,
                ..params(2, 10)
            }
        )
        .is_err());
        assert!(train(
            &data,
            &GasParams {
                truncation: 1.0,
                ..params(2, 10)
            }
        )
        .is_err());
    }
}
