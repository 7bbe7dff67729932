//! The benchmark's baseline: a seeded uniform random choice of distinct vertices.
//!
//! Picks `count` of the candidate vertices (referenced, one per weld id) by a partial
//! Fisher–Yates shuffle driven by ChaCha8; the benchmark passes the number of points the
//! neural gas found on the same model, so both detectors are judged at equal counts.

use super::{candidate_vertices, sampling, Detection, Detector};
use crate::{Mesh, Result};
use std::time::Instant;

/// Uniformly random vertices.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RandomDetector {
    /// How many vertices to pick (clamped to the candidate count).
    pub count: usize,
    /// Seed of the choice.
    pub seed: u64,
}

impl Detector for RandomDetector {
    fn name(&self) -> &str {
        "random"
    }

    fn detect(&self, mesh: &Mesh) -> Result<Detection> {
        let start = Instant::now();
        let cand = candidate_vertices(mesh)?;
        let mut v = sampling::random_subset(&cand, self.count, self.seed);
        v.sort_unstable();
        let params = serde_json::json!({ "count": self.count, "seed": self.seed });
        let mut d = Detection::with_vertices("random", params, mesh, v);
        d.seconds = start.elapsed().as_secs_f64();
        Ok(d)
    }
}
