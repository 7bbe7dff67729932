//! The `--preserve` flags shared by the commands that build LOD sets.

use densify::lod::builder::Preserve;
use densify::lod::importance::{WeightOptions, WeightSource};
use densify::{Error, Result};

/// How the surface around the interest points is kept.
#[derive(clap::Args, Debug, Clone)]
pub struct PreserveArgs {
    /// `freeze`: the n-ring faces around the interest points come out bit-identical
    /// (the paper's method); `weight`: importance-weighted quadrics around them;
    /// `none`: plain quadric simplification.
    #[arg(long, default_value = "freeze", value_name = "MODE")]
    pub preserve: String,
    /// With `--preserve weight`: radius of each point's weight bump, as a fraction of
    /// the bounding-box diagonal.
    #[arg(long, default_value_t = 0.05, value_name = "R")]
    pub weight_radius: f64,
    /// With `--preserve weight`: extra weight at a point (the weight is 1 + S there,
    /// 1 beyond the radius).
    #[arg(long, default_value_t = 10.0, value_name = "S")]
    pub weight_strength: f64,
    /// With `--preserve weight`: `points` (bumps around the interest points) or
    /// `field` (the detector's per-vertex score, where it has one).
    #[arg(long, default_value = "points", value_name = "SOURCE")]
    pub weight_source: String,
}

impl PreserveArgs {
    /// The mode these flags ask for.
    pub fn mode(&self) -> Result<Preserve> {
        match self.preserve.to_ascii_lowercase().as_str() {
            "none" => Ok(Preserve::None),
            "freeze" => Ok(Preserve::Freeze),
            "weight" => {
                let source = match self.weight_source.to_ascii_lowercase().as_str() {
                    "points" => WeightSource::Points,
                    "field" => WeightSource::Field,
                    other => {
                        return Err(Error::input(format!(
                            "unknown weight source {other:?} (expected points or field)"
                        )))
                    }
                };
                let w = WeightOptions {
                    radius: self.weight_radius,
                    strength: self.weight_strength,
                    source,
                };
                w.check()?;
                Ok(Preserve::Weight(w))
            }
            other => Err(Error::input(format!(
                "unknown preserve mode {other:?} (expected freeze, weight or none)"
            ))),
        }
    }
}
