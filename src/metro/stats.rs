//! Error statistics over distance samples, as Metro reports them.
//!
//! Reference: P. Cignoni, C. Rocchini, R. Scopigno, "Metro: measuring error on
//! simplified surfaces", Computer Graphics Forum 17(2), 1998, and `apps/metro/sampling.h`
//! of vcglib: max = largest sample distance (L∞), mean = plain average of the sample
//! distances (L1), RMS = square root of the average squared distance (L2); the
//! Hausdorff distance is the larger of the two one-sided maxima.
//!
//! Sums are compensated (Neumaier) and merged in a fixed order, so the result does not
//! depend on how the samples were spread over threads.

use serde::{Deserialize, Serialize};

/// Max, mean and RMS of one set of distances.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Distances {
    /// Largest distance.
    pub max: f64,
    /// Mean distance.
    pub mean: f64,
    /// Root mean square distance.
    pub rms: f64,
}

impl Distances {
    /// All three values divided by `d` (e.g. a bounding-box diagonal).
    pub fn scaled(&self, d: f64) -> Distances {
        Distances {
            max: self.max / d,
            mean: self.mean / d,
            rms: self.rms / d,
        }
    }
}

/// Neumaier's compensated sum.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Sum {
    sum: f64,
    comp: f64,
}

impl Sum {
    #[inline]
    pub(crate) fn add(&mut self, x: f64) {
        let t = self.sum + x;
        if self.sum.abs() >= x.abs() {
            self.comp += (self.sum - t) + x;
        } else {
            self.comp += (x - t) + self.sum;
        }
        self.sum = t;
    }

    pub(crate) fn merge(&mut self, other: &Sum) {
        self.add(other.sum);
        self.add(other.comp);
    }

    pub(crate) fn value(&self) -> f64 {
        self.sum + self.comp
    }
}

/// Running max, sum and sum of squares of distances.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Accumulator {
    pub(crate) count: u64,
    max: f64,
    sum: Sum,
    sum_sq: Sum,
}

impl Accumulator {
    #[inline]
    pub(crate) fn add(&mut self, d: f64) {
        self.count += 1;
        if d > self.max {
            self.max = d;
        }
        self.sum.add(d);
        self.sum_sq.add(d * d);
    }

    /// Adds `other` after everything added so far.
    pub(crate) fn merge(&mut self, other: &Accumulator) {
        self.count += other.count;
        if other.max > self.max {
            self.max = other.max;
        }
        self.sum.merge(&other.sum);
        self.sum_sq.merge(&other.sum_sq);
    }

    /// The statistics, `None` without samples.
    pub(crate) fn finish(&self) -> Option<Distances> {
        if self.count == 0 {
            return None;
        }
        let n = self.count as f64;
        Some(Distances {
            max: self.max,
            mean: self.sum.value() / n,
            rms: (self.sum_sq.value().max(0.0) / n).sqrt(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn max_mean_rms_of_three_values() {
        let mut a = Accumulator::default();
        for d in [1.0, 2.0, 2.0] {
            a.add(d);
        }
        let s = a.finish().unwrap();
        assert_eq!(s.max, 2.0);
        assert_eq!(s.mean, 5.0 / 3.0);
        assert_eq!(s.rms, 3.0f64.sqrt()); // sqrt((1 + 4 + 4) / 3)
        assert!(Accumulator::default().finish().is_none());
    }

    #[test]
    fn merge_equals_sequential_adding() {
        let xs: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.37).sin().abs()).collect();
        let mut whole = Accumulator::default();
        xs.iter().for_each(|&x| whole.add(x));
        let mut merged = Accumulator::default();
        for chunk in xs.chunks(77) {
            let mut c = Accumulator::default();
            chunk.iter().for_each(|&x| c.add(x));
            merged.merge(&c);
        }
        let (w, m) = (whole.finish().unwrap(), merged.finish().unwrap());
        assert_eq!(w.max, m.max);
        assert!((w.mean - m.mean).abs() <= 1e-15 * w.mean);
        assert!((w.rms - m.rms).abs() <= 1e-15 * w.rms);
    }

    #[test]
    fn compensated_sum_keeps_small_terms() {
        let mut s = Sum::default();
        s.add(1e16);
        for _ in 0..1000 {
            s.add(1.0);
        }
        s.add(-1e16);
        assert_eq!(s.value(), 1000.0);
    }
}
