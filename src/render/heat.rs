//! Error heat maps: the distance of every vertex of a level to the original surface
//! (Metro's per-vertex error, `metro::Reference::vertex_distances`), in percent of
//! the original's bounding-box diagonal, through the heat colour map, with a colour
//! bar giving the scale.

use super::colour::{ColourBar, ColourMap};
use super::overlay::ScalarField;
use crate::metro::Reference;
use crate::{Error, Mesh, Result};

/// Unit of heat-map values, written on the colour bar.
pub const UNIT: &str = "error, % of diagonal";

/// Per-vertex error of `level` against `original`, in percent of the original's
/// bounding-box diagonal.
pub fn vertex_error(level: &Mesh, original: &Reference) -> Vec<f32> {
    let diag = original.bbox_diagonal();
    original
        .vertex_distances(level)
        .into_iter()
        .map(|d| (100.0 * d / diag) as f32)
        .collect()
}

/// The scale of a heat map over several error fields: `max` if given, else the
/// largest finite value (0 becomes a tiny positive scale, so the map stays defined).
pub fn scale(fields: &[&[f32]], max: Option<f32>) -> Result<f32> {
    if let Some(m) = max {
        if !(m.is_finite() && m > 0.0) {
            return Err(Error::input(format!(
                "heat-map maximum {m} must be finite and positive"
            )));
        }
        return Ok(m);
    }
    let top = fields
        .iter()
        .flat_map(|f| f.iter())
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0f32, f32::max);
    Ok(if top > 0.0 { top } else { 1e-6 })
}

/// A heat field of `errors` (percent of the diagonal) on the scale `[0, max]`.
pub fn field(errors: Vec<f32>, max: f32) -> ScalarField {
    ScalarField {
        values: errors,
        range: (0.0, max),
        map: ColourMap::heat(),
    }
}

/// The colour bar of a heat map on the scale `[0, max]`.
pub fn bar(max: f32) -> ColourBar {
    ColourBar {
        map: ColourMap::heat(),
        min: 0.0,
        max: max as f64,
        label: UNIT.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_shrunk_sphere_is_off_by_the_shrinkage_everywhere() {
        let original = crate::mesh::shapes::icosphere(3, 1.0);
        let mut level = crate::mesh::shapes::icosphere(1, 1.0);
        for p in &mut level.positions {
            *p = p.map(|c| c * 0.9);
        }
        let r = Reference::new(&original).unwrap();
        let e = vertex_error(&level, &r);
        // Each vertex is 0.1 inside the unit sphere; the icosphere's faces are a
        // little inside it, so the distance is at most 0.1 and close to it.
        let diag = original.bbox_diagonal() as f32;
        for v in &e {
            let d = v * diag / 100.0;
            assert!(d > 0.09 && d <= 0.1 + 1e-5, "{d}");
        }
        assert_eq!(
            scale(&[&e], None).unwrap(),
            e.iter().copied().fold(0.0, f32::max)
        );
        assert_eq!(scale(&[&e], Some(2.0)).unwrap(), 2.0);
        assert!(scale(&[&e], Some(-1.0)).is_err());
        assert!(scale(&[&[0.0]], None).unwrap() > 0.0);
    }
}
