//! Importance fields: a smooth per-vertex weight around interest points, for
//! importance-weighted quadric simplification.
//!
//! Reference: Y. Kho, M. Garland, "User-guided simplification", I3D 2003 (quadrics of
//! user-painted regions scaled by a weight); C. H. Lee, A. Varshney, D. W. Jacobs,
//! "Mesh saliency", SIGGRAPH 2005 §5 (quadrics scaled by a saliency weight).
//!
//! Outline:
//! 1. every vertex gets its distance `d` to the nearest interest point (exact, a grid
//!    over the points, in a frame normalised by the bounding-box diagonal so that any
//!    model size gives the same field);
//! 2. the field is the compactly supported bump `f(d) = (1 − (d/r)²)²` for `d < r`,
//!    0 beyond: 1 at a point, smooth, and exactly 0 far from every point, so plain
//!    quadric simplification runs untouched there;
//! 3. the weight is `1 + strength · f`. The simplifier multiplies each vertex's
//!    quadric by it: removing detail near a point costs `strength + 1` times more, so
//!    the budget flows towards the points instead of being fenced off as a frozen
//!    region is, and the region still coarsens when the budget is small.
//!
//! A detector's own field (the learned detector's per-vertex score in [0, 1]) is used
//! as `f^sharpen` instead: a score is broad (its area-weighted mean is 0.09–0.45 on
//! the benchmark's models, whose marked regions cover about 5 % of the area), and a
//! power above 1 keeps its peaks at full weight while the broad low-score plateaus,
//! which took budget from everything else, fade.

use crate::detect::grid::PointGrid;
use crate::{Error, Mesh, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Parameters of an importance field.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WeightOptions {
    /// Support radius of each point's bump, as a fraction of the bounding-box
    /// diagonal.
    pub radius: f64,
    /// Extra weight at a point: the weight is `1 + strength` there, 1 beyond `radius`.
    pub strength: f64,
    /// Where the field comes from.
    #[serde(default)]
    pub source: WeightSource,
    /// With [`WeightSource::Field`]: the power the detector's field is raised to
    /// before weighting (1: as it is; higher keeps the peaks and fades the plateaus).
    #[serde(default = "unsharpened")]
    pub sharpen: f64,
}

/// The sharpening of settings written before it existed.
fn unsharpened() -> f64 {
    1.0
}

/// What the importance field is made of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WeightSource {
    /// Bumps of radius [`WeightOptions::radius`] around the interest points.
    #[default]
    Points,
    /// The detector's own per-vertex field (bumps around the points when it has none).
    Field,
}

impl Default for WeightOptions {
    /// The LOD builder's default: the detector's own field cubed (bumps of radius
    /// 0.05 around the points for detectors without one) at strength 8, the best
    /// trade-off measured on the interest-point benchmark (BENCHMARKS.md).
    fn default() -> Self {
        WeightOptions {
            radius: 0.05,
            strength: 8.0,
            source: WeightSource::Field,
            sharpen: 3.0,
        }
    }
}

impl WeightOptions {
    /// Checks the parameters.
    pub fn check(&self) -> Result<()> {
        if !(self.radius > 0.0 && self.radius.is_finite()) {
            return Err(Error::input(format!(
                "weight radius must be a positive fraction of the diagonal, got {}",
                self.radius
            )));
        }
        if !(self.strength >= 0.0 && self.strength.is_finite() && self.strength <= 1e6) {
            return Err(Error::input(format!(
                "weight strength must lie in [0, 1e6], got {}",
                self.strength
            )));
        }
        if !(self.sharpen > 0.0 && self.sharpen <= 16.0) {
            return Err(Error::input(format!(
                "weight sharpening must lie in (0, 16], got {}",
                self.sharpen
            )));
        }
        Ok(())
    }
}

/// The field `f ∈ [0, 1]` of every vertex of `mesh` (indexed like `mesh.positions`)
/// for bumps of radius `radius` (a fraction of the bounding-box diagonal) around
/// `points`. No points give a field of zeros.
pub fn field(mesh: &Mesh, points: &[[f32; 3]], radius: f64) -> Result<Vec<f32>> {
    if !(radius > 0.0 && radius.is_finite()) {
        return Err(Error::input(format!(
            "field radius must be positive, got {radius}"
        )));
    }
    let n = mesh.positions.len();
    if points.is_empty() || n == 0 {
        return Ok(vec![0.0; n]);
    }
    if let Some(i) = points.iter().position(|p| p.iter().any(|x| !x.is_finite())) {
        return Err(Error::input(format!(
            "interest point {i} has a NaN or infinite coordinate"
        )));
    }
    let (lo, hi) = mesh.bbox().expect("a mesh with vertices has a box");
    let diag = mesh.bbox_diagonal();
    let scale = if diag > 0.0 && diag.is_finite() {
        1.0 / diag
    } else {
        1.0
    };
    let centre: [f64; 3] = std::array::from_fn(|k| 0.5 * (f64::from(lo[k]) + f64::from(hi[k])));
    let norm = |p: &[f32; 3]| -> [f32; 3] {
        std::array::from_fn(|k| ((f64::from(p[k]) - centre[k]) * scale) as f32)
    };
    let pts: Vec<[f32; 3]> = points.iter().map(norm).collect();
    let grid = PointGrid::new(pts, 2.0);
    let r2 = radius * radius;
    Ok(mesh
        .positions
        .par_iter()
        .map(|p| {
            let q = norm(p);
            match grid.nearest::<1>(&q)[0] {
                Some((d2, _)) if f64::from(d2) < r2 => {
                    let t = 1.0 - f64::from(d2) / r2;
                    (t * t) as f32
                }
                _ => 0.0,
            }
        })
        .collect())
}

/// Simplifier weights `1 + strength · f^sharpen` from a field (`sharpen` 1: the
/// field as it is).
pub fn weights(field: &[f32], strength: f64, sharpen: f64) -> Vec<f32> {
    field
        .iter()
        .map(|&f| (1.0 + strength * f64::from(f).powf(sharpen)) as f32)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bump_values_on_a_line_of_vertices() {
        // Vertices at x = 0, 1, ..., 10 (diagonal 10), one point at x = 0, radius 0.3
        // of the diagonal (3 units): f = (1 − (x/3)²)² for x < 3.
        let positions: Vec<[f32; 3]> = (0..=10).map(|i| [i as f32, 0.0, 0.0]).collect();
        let mesh = Mesh::from_triangles(positions, vec![[0, 1, 2]]);
        let f = field(&mesh, &[[0.0, 0.0, 0.0]], 0.3).unwrap();
        let want = |x: f64| {
            let t = 1.0 - (x / 3.0).powi(2);
            if x < 3.0 {
                t * t
            } else {
                0.0
            }
        };
        for (i, &v) in f.iter().enumerate() {
            assert!((f64::from(v) - want(i as f64)).abs() < 1e-5, "x = {i}: {v}");
        }
        assert_eq!(f[0], 1.0);
        assert_eq!(f[3], 0.0);
        assert_eq!(weights(&f, 4.0, 1.0)[0], 5.0);
        assert_eq!(weights(&f, 4.0, 1.0)[5], 1.0);
    }

    #[test]
    fn nearest_point_wins_and_scale_does_not_matter() {
        let positions: Vec<[f32; 3]> = (0..=10).map(|i| [i as f32, 0.0, 0.0]).collect();
        let mesh = Mesh::from_triangles(positions.clone(), vec![[0, 1, 2]]);
        let f = field(&mesh, &[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]], 0.25).unwrap();
        assert_eq!(f[0], 1.0);
        assert_eq!(f[10], 1.0);
        assert!((f[1] - f[9]).abs() < 1e-6);
        let big: Vec<[f32; 3]> = positions.iter().map(|p| p.map(|x| x * 1e6)).collect();
        let mesh_big = Mesh::from_triangles(big, vec![[0, 1, 2]]);
        let fb = field(&mesh_big, &[[0.0, 0.0, 0.0], [1e7, 0.0, 0.0]], 0.25).unwrap();
        for (a, b) in f.iter().zip(&fb) {
            assert!((a - b).abs() < 1e-5);
        }
    }

    #[test]
    fn bad_parameters_are_refused() {
        let mesh = Mesh::from_triangles(
            vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            vec![[0, 1, 2]],
        );
        assert!(field(&mesh, &[[0.0; 3]], 0.0).is_err());
        assert!(field(&mesh, &[[f32::NAN, 0.0, 0.0]], 0.1).is_err());
        assert_eq!(field(&mesh, &[], 0.1).unwrap(), vec![0.0; 3]);
        let ok = WeightOptions {
            radius: 0.05,
            strength: 10.0,
            source: WeightSource::Field,
            sharpen: 2.0,
        };
        assert!(ok.check().is_ok());
        for bad in [
            WeightOptions {
                strength: -1.0,
                ..ok
            },
            WeightOptions {
                radius: f64::NAN,
                ..ok
            },
            WeightOptions { sharpen: 0.0, ..ok },
            WeightOptions {
                sharpen: f64::NAN,
                ..ok
            },
            WeightOptions {
                sharpen: 17.0,
                ..ok
            },
        ] {
            assert!(bad.check().is_err(), "{bad:?}");
        }
    }

    #[test]
    fn sharpening_keeps_the_peaks_and_fades_the_plateaus() {
        let field = [0.0f32, 0.5, 1.0];
        assert_eq!(weights(&field, 8.0, 1.0), vec![1.0, 5.0, 9.0]);
        assert_eq!(weights(&field, 8.0, 3.0), vec![1.0, 2.0, 9.0]);
    }

    #[test]
    fn settings_written_before_sharpening_read_as_unsharpened() {
        let w: WeightOptions =
            serde_json::from_str(r#"{"radius":0.05,"strength":6.0,"source":"field"}"#).unwrap();
        assert_eq!(w.sharpen, 1.0);
    }
}
