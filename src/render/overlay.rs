//! What can be drawn on top of the clay: per-vertex scalar fields through a colour map
//! (error heat maps, smooth importance weights), per-face tints (frozen faces), point
//! sets (interest points, neural gas nodes) and a colour bar.
//!
//! Points are depth-tested against the visibility buffer: a point is visible when the
//! surface under its centre is no nearer than the point minus a tolerance, so points
//! on the far side of the model are hidden (or drawn faint). Dots are drawn far to
//! near, as anti-aliased discs with a dark rim.

use super::camera::Camera;
use super::colour::{ColourBar, ColourMap};
use super::image::{hex, Image, Rgb};
use super::raster::{Visibility, EMPTY};
use crate::{Error, Result};

/// A scalar per vertex shown through a colour map: the value is interpolated over
/// each face, mapped to [0, 1] by `range`, and the map's colour replaces the albedo
/// by its opacity. NaN values leave the albedo.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarField {
    /// One value per (render) vertex of the mesh.
    pub values: Vec<f32>,
    /// The values at map positions 0 and 1.
    pub range: (f32, f32),
    /// The colour map.
    pub map: ColourMap,
}

impl ScalarField {
    /// A smooth weight in [0, 1] per vertex shown as a tint of `srgb` (weights near 0
    /// leave the clay, 1 gives the tint at `opacity`): the weighted region of
    /// interest of selective simplification.
    pub fn weights(weights: Vec<f32>, srgb: u32, opacity: f32) -> ScalarField {
        ScalarField {
            values: weights,
            range: (0.0, 1.0),
            map: ColourMap::tint(srgb, opacity),
        }
    }
}

/// A colour over a set of faces (e.g. the frozen n-ring faces), mixed into the albedo
/// with `opacity`.
#[derive(Debug, Clone, PartialEq)]
pub struct FaceTint {
    /// One flag per face of the mesh.
    pub faces: Vec<bool>,
    /// Linear colour.
    pub colour: Rgb,
    /// How much the colour replaces the albedo, in [0, 1].
    pub opacity: f32,
}

/// What to do with points the surface hides.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Hidden {
    /// Not drawn.
    Skip,
    /// Drawn with this opacity.
    Faint(f32),
}

/// Points drawn as dots.
#[derive(Debug, Clone, PartialEq)]
pub struct PointSet {
    /// Positions in model space.
    pub positions: Vec<[f32; 3]>,
    /// Fill colour (linear light).
    pub colour: Rgb,
    /// Dot radius in pixels; `None` picks one from the image size.
    pub radius: Option<f32>,
    /// Depth tolerance of the visibility test as a fraction of the model's bounding
    /// radius: 0.01 suits points on the surface, more for points near it (the neural
    /// gas nodes lie slightly inside).
    pub tolerance: f32,
    /// What to do with hidden points.
    pub hidden: Hidden,
}

impl PointSet {
    /// Interest points: red-orange dots on the surface.
    pub fn interest(positions: Vec<[f32; 3]>) -> PointSet {
        PointSet {
            positions,
            colour: hex(0xff4a1c),
            radius: None,
            tolerance: 0.01,
            hidden: Hidden::Skip,
        }
    }

    /// The neural gas node map: small blue dots near the surface, the hidden ones
    /// faint.
    pub fn nodes(positions: Vec<[f32; 3]>) -> PointSet {
        PointSet {
            positions,
            colour: hex(0x2a7de1),
            radius: None,
            tolerance: 0.03,
            hidden: Hidden::Faint(0.25),
        }
    }
}

/// Everything drawn on top of the shaded mesh, in this order: fields (in order), face
/// tints (in order), points (in order), the colour bar.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overlays {
    /// Per-vertex scalar fields.
    pub fields: Vec<ScalarField>,
    /// Per-face tints.
    pub face_tints: Vec<FaceTint>,
    /// Point sets.
    pub points: Vec<PointSet>,
    /// A colour bar at the right edge; the model is framed in the rest.
    pub colour_bar: Option<ColourBar>,
}

impl Overlays {
    /// Checks the overlays against a mesh of `vertices` and `faces`.
    pub fn check(&self, vertices: usize, faces: usize) -> Result<()> {
        for (i, f) in self.fields.iter().enumerate() {
            if f.values.len() != vertices {
                return Err(Error::input(format!(
                    "scalar field {i} has {} values for {vertices} vertices",
                    f.values.len()
                )));
            }
            let (a, b) = f.range;
            if !(a.is_finite() && b.is_finite()) {
                return Err(Error::input(format!(
                    "scalar field {i} has a non-finite range {a}..{b}"
                )));
            }
        }
        for (i, t) in self.face_tints.iter().enumerate() {
            if t.faces.len() != faces {
                return Err(Error::input(format!(
                    "face tint {i} has {} flags for {faces} faces",
                    t.faces.len()
                )));
            }
        }
        for (i, p) in self.points.iter().enumerate() {
            if let Some(q) = p
                .positions
                .iter()
                .find(|q| q.iter().any(|c| !c.is_finite()))
            {
                return Err(Error::input(format!(
                    "point set {i} has a non-finite point {q:?}"
                )));
            }
            if let Some(r) = p.radius {
                if !(r.is_finite() && r > 0.0 && r < 1000.0) {
                    return Err(Error::input(format!(
                        "point set {i} has radius {r} (0 < r < 1000 pixels)"
                    )));
                }
            }
        }
        if let Some(b) = &self.colour_bar {
            if !(b.min.is_finite() && b.max.is_finite()) {
                return Err(Error::input(format!(
                    "colour bar range {}..{} is not finite",
                    b.min, b.max
                )));
            }
        }
        Ok(())
    }
}

/// Default dot radius for an image.
pub fn default_radius(img: &Image) -> f32 {
    (img.width.min(img.height) as f32 / 110.0).max(2.5)
}

/// Draws the point sets, depth-tested against `vis` (made with `camera`).
/// `model_radius` scales the tolerances.
pub fn draw_points(
    img: &mut Image,
    sets: &[PointSet],
    camera: &Camera,
    vis: &Visibility,
    model_radius: f64,
) {
    struct Dot {
        x: f64,
        y: f64,
        depth: f64,
        set: usize,
        alpha: f32,
    }
    let mut dots = Vec::new();
    for (si, set) in sets.iter().enumerate() {
        let tol = set.tolerance as f64 * model_radius;
        for p in &set.positions {
            let [x, y, z] = camera.project(p.map(f64::from));
            if z <= 0.0 || !x.is_finite() || !y.is_finite() {
                continue;
            }
            let sx = (x * vis.ss as f64).floor();
            let sy = (y * vis.ss as f64).floor();
            let visible =
                if sx < 0.0 || sy < 0.0 || sx >= vis.width as f64 || sy >= vis.height as f64 {
                    true
                } else {
                    let i = sy as usize * vis.width + sx as usize;
                    vis.ids[i] == EMPTY || z <= 1.0 / vis.depth[i] as f64 + tol
                };
            let alpha = match (visible, set.hidden) {
                (true, _) => 1.0,
                (false, Hidden::Faint(a)) => a.clamp(0.0, 1.0),
                (false, Hidden::Skip) => continue,
            };
            dots.push(Dot {
                x,
                y,
                depth: z,
                set: si,
                alpha,
            });
        }
    }
    // Far to near; ties in a fixed order.
    dots.sort_by(|a, b| b.depth.total_cmp(&a.depth).then(a.set.cmp(&b.set)));
    let auto = default_radius(img);
    let rim = hex(0x1a1a1a);
    for d in &dots {
        let set = &sets[d.set];
        let r = set.radius.unwrap_or(auto) as f64;
        let rim_w = (r * 0.3).clamp(0.8, 3.0);
        let (x0, x1) = (
            (d.x - r - 1.0).floor() as i64,
            (d.x + r + 1.0).ceil() as i64,
        );
        let (y0, y1) = (
            (d.y - r - 1.0).floor() as i64,
            (d.y + r + 1.0).ceil() as i64,
        );
        for py in y0..=y1 {
            for px in x0..=x1 {
                let dx = px as f64 + 0.5 - d.x;
                let dy = py as f64 + 0.5 - d.y;
                let dist = (dx * dx + dy * dy).sqrt();
                let outer = (r + 0.5 - dist).clamp(0.0, 1.0) as f32;
                let inner = (r - rim_w + 0.5 - dist).clamp(0.0, 1.0) as f32;
                img.blend(px, py, rim, outer * d.alpha * 0.85);
                img.blend(px, py, set.colour, inner * d.alpha);
            }
        }
    }
}
