//! Views, the up axis, and a perspective camera framed on a mesh.
//!
//! A view is an orbit around the model: azimuth about the up axis, counted from the
//! front towards the model's right (+X for a Y-up model, whose front faces +Z), and
//! elevation above the horizon. The named views are orbits: front (0°, 0°), side
//! (90°, 0°), top (0°, 90°), iso (45°, 35.26°: the isometric direction).
//!
//! Framing: the camera sits on the view direction at a distance where the bounding
//! sphere of the referenced vertices fits the field of view, then the projected
//! vertices' 2-D bounding box is fitted into the image with a margin by scaling and
//! shifting the image plane (an off-axis pinhole camera, so the framing is exact and
//! the model is never clipped).

use crate::geom::{cross, dot, norm, sub, V3};
use crate::{Error, Mesh, Result};

/// Where the camera looks from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum View {
    /// From the front (azimuth 0°, elevation 0°).
    Front,
    /// From the model's right (azimuth 90°, elevation 0°).
    Side,
    /// From above (azimuth 0°, elevation 90°); the model's front at the bottom.
    Top,
    /// Isometric (azimuth 45°, elevation 35.26°).
    Iso,
    /// Any orbit, in degrees: azimuth about the up axis from the front towards the
    /// right, elevation in [-90, 90] above the horizon.
    Orbit {
        /// Degrees about the up axis.
        azimuth: f64,
        /// Degrees above the horizon.
        elevation: f64,
    },
}

impl View {
    /// Parses `front`, `side`, `top` or `iso`.
    pub fn parse(s: &str) -> Result<View> {
        match s.to_ascii_lowercase().as_str() {
            "front" => Ok(View::Front),
            "side" => Ok(View::Side),
            "top" => Ok(View::Top),
            "iso" => Ok(View::Iso),
            _ => Err(Error::input(format!(
                "unknown view {s:?} (use front, side, top or iso, or give an azimuth and elevation)"
            ))),
        }
    }

    /// Azimuth and elevation in degrees; errors for non-finite angles or an elevation
    /// outside [-90, 90].
    pub fn angles(self) -> Result<(f64, f64)> {
        let (a, e) = match self {
            View::Front => (0.0, 0.0),
            View::Side => (90.0, 0.0),
            View::Top => (0.0, 90.0),
            View::Iso => (45.0, (1.0f64 / 2f64.sqrt()).atan().to_degrees()),
            View::Orbit { azimuth, elevation } => (azimuth, elevation),
        };
        if !a.is_finite() || !e.is_finite() || !(-90.0..=90.0).contains(&e) {
            return Err(Error::input(format!(
                "bad view angles: azimuth {a}°, elevation {e}° (finite, elevation within -90..90)"
            )));
        }
        Ok((a, e))
    }
}

/// The model's up direction: an axis with a sign.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Up {
    /// 0 = X, 1 = Y, 2 = Z.
    pub axis: usize,
    /// Points along +axis (true) or −axis.
    pub positive: bool,
}

impl Up {
    /// +Y, the glTF convention and the most common one.
    pub const Y: Up = Up {
        axis: 1,
        positive: true,
    };
    /// +Z (scanners, CAD, Blender).
    pub const Z: Up = Up {
        axis: 2,
        positive: true,
    };

    /// Parses `x`, `y`, `z`, optionally with a sign (`-y`, `+z`).
    pub fn parse(s: &str) -> Result<Up> {
        let t = s.trim().to_ascii_lowercase();
        let (positive, rest) = match t.strip_prefix('-') {
            Some(r) => (false, r),
            None => (true, t.strip_prefix('+').unwrap_or(&t)),
        };
        let axis = match rest {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => {
                return Err(Error::input(format!(
                    "unknown up axis {s:?} (use x, y, z, -x, -y, -z or auto)"
                )))
            }
        };
        Ok(Up { axis, positive })
    }

    /// The unit vector.
    pub fn vector(self) -> V3 {
        let mut v = [0.0; 3];
        v[self.axis] = if self.positive { 1.0 } else { -1.0 };
        v
    }

    /// The front direction of a model with this up axis (towards a viewer of the
    /// front view): +Z for +Y-up (glTF), −Y for +Z-up (Blender's front view looks
    /// along +Y); a negative up axis is the positive one turned upside down about
    /// X, so −Y-up faces −Z and −Z-up faces +Y (as the interest point benchmark's
    /// models do); ±X-up faces +Z.
    pub fn front(self) -> V3 {
        match (self.axis, self.positive) {
            (1, false) => [0.0, 0.0, -1.0],
            (2, true) => [0.0, -1.0, 0.0],
            (2, false) => [0.0, 1.0, 0.0],
            _ => [0.0, 0.0, 1.0],
        }
    }
}

/// A pinhole camera with an image-plane fit: a point p projects to pixel
/// `(cx + focal·x/z, cy − focal·y/z)` with (x, y, z) = p − eye in the (right, up,
/// forward) basis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Eye position.
    pub eye: V3,
    /// Unit right vector.
    pub right: V3,
    /// Unit up vector (on screen).
    pub up: V3,
    /// Unit viewing direction.
    pub forward: V3,
    /// Focal length in pixels.
    pub focal: f64,
    /// Pixel x of the image-plane origin.
    pub cx: f64,
    /// Pixel y of the image-plane origin.
    pub cy: f64,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Bounding radius of the framed points (scales depth tolerances).
    pub radius: f64,
}

/// Vertical field of view of the framing, degrees: a mild perspective.
pub const FIELD_OF_VIEW: f64 = 25.0;

/// Free border around the framed model, as a fraction of the smaller image side.
pub const MARGIN: f64 = 0.06;

impl Camera {
    /// Camera-space coordinates of p: (right, up, forward depth).
    #[inline]
    pub fn to_view(&self, p: V3) -> V3 {
        let d = sub(p, self.eye);
        [dot(d, self.right), dot(d, self.up), dot(d, self.forward)]
    }

    /// Pixel coordinates and depth of p; depth ≤ 0 means behind the eye.
    #[inline]
    pub fn project(&self, p: V3) -> [f64; 3] {
        let [x, y, z] = self.to_view(p);
        [
            self.cx + self.focal * x / z,
            self.cy - self.focal * y / z,
            z,
        ]
    }

    /// The same camera for an image `factor` times larger in each direction.
    pub fn scaled(&self, factor: f64) -> Camera {
        Camera {
            focal: self.focal * factor,
            cx: self.cx * factor,
            cy: self.cy * factor,
            width: (self.width as f64 * factor).round() as u32,
            height: (self.height as f64 * factor).round() as u32,
            ..*self
        }
    }

    /// A camera looking at `points` from `view` with `up`, framing them in a
    /// `width` × `height` image.
    pub fn frame(points: &[V3], view: View, up: Up, width: u32, height: u32) -> Result<Camera> {
        Camera::frame_viewport(points, view, up, width, height, width)
    }

    /// [`Camera::frame`] into the left `usable_width` pixels of the image only.
    pub fn frame_viewport(
        points: &[V3],
        view: View,
        up: Up,
        width: u32,
        height: u32,
        usable_width: u32,
    ) -> Result<Camera> {
        super::image::check_size(width, height)?;
        let (az, el) = view.angles()?;
        if points.is_empty() {
            return Err(Error::input("nothing to frame: the mesh has no faces"));
        }
        if let Some(p) = points.iter().find(|p| p.iter().any(|c| !c.is_finite())) {
            return Err(Error::input(format!(
                "cannot frame a non-finite position {p:?}"
            )));
        }
        let mut lo = points[0];
        let mut hi = points[0];
        for p in points {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let centre: V3 = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]));
        let radius = points
            .iter()
            .map(|p| norm(sub(*p, centre)))
            .fold(0.0, f64::max);
        // A single point or a tiny model still gets a camera.
        let radius = if radius > 0.0 {
            radius
        } else {
            centre.iter().map(|c| c.abs()).fold(1.0, f64::max) * 1e-6
        };

        let u = up.vector();
        let front = up.front();
        let side = cross(u, front);
        let (a, e) = (az.to_radians(), el.to_radians());
        let horiz: V3 = std::array::from_fn(|k| a.cos() * front[k] + a.sin() * side[k]);
        let to_eye: V3 = std::array::from_fn(|k| e.cos() * horiz[k] + e.sin() * u[k]);
        let forward = to_eye.map(|c| -c);
        let right: V3 = std::array::from_fn(|k| a.cos() * side[k] - a.sin() * front[k]);
        let screen_up = cross(right, forward);
        let half = (FIELD_OF_VIEW.to_radians() / 2.0).sin();
        let dist = radius / half;
        let eye: V3 = std::array::from_fn(|k| centre[k] + dist * to_eye[k]);

        let mut cam = Camera {
            eye,
            right,
            up: screen_up,
            forward,
            focal: 1.0,
            cx: 0.0,
            cy: 0.0,
            width,
            height,
            radius,
        };
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in points {
            let [x, y, z] = cam.to_view(*p);
            let (px, py) = (x / z, y / z);
            x0 = x0.min(px);
            x1 = x1.max(px);
            y0 = y0.min(py);
            y1 = y1.max(py);
        }
        let (w, h) = (usable_width.clamp(1, width) as f64, height as f64);
        let m = MARGIN * w.min(h);
        let span_x = (x1 - x0).max(1e-12);
        let span_y = (y1 - y0).max(1e-12);
        let focal = ((w - 2.0 * m) / span_x).min((h - 2.0 * m) / span_y);
        cam.focal = focal;
        cam.cx = w / 2.0 - focal * 0.5 * (x0 + x1);
        cam.cy = h / 2.0 + focal * 0.5 * (y0 + y1);
        Ok(cam)
    }
}

/// Positions of the vertices some face uses, in f64, in vertex order.
pub fn referenced_points(mesh: &Mesh) -> Vec<V3> {
    let n = mesh.positions.len();
    let mut used = vec![false; n];
    for f in &mesh.faces {
        for &v in f {
            if let Some(u) = used.get_mut(v as usize) {
                *u = true;
            }
        }
    }
    (0..n)
        .filter(|&i| used[i])
        .map(|i| mesh.positions[i].map(f64::from))
        .collect()
}

/// Guesses the up axis of a mesh. +Y (the convention of glTF and of most OBJ, PLY
/// and OFF models) unless another direction clearly has a flat base: faces at the
/// very bottom along it (within 1 % of the extent) facing straight down (within
/// 10°), covering at least 3 % of the surface and at least 3 times what +Y has.
/// Scanned objects standing on a turntable and Z-up CAD parts have such a base; a
/// flat top (a car roof, a table) is not enough, and axes along which the model is
/// flat (a sheet) never count. The model's orientation can always be given instead.
pub fn detect_up(mesh: &Mesh) -> Up {
    let Some((lo, hi)) = mesh.bbox() else {
        return Up::Y;
    };
    let extent: [f64; 3] = std::array::from_fn(|k| (hi[k] - lo[k]) as f64);
    let largest = extent.iter().copied().fold(0.0, f64::max);
    let total: f64 = mesh.faces.iter().map(|f| mesh.face_area(f)).sum();
    if !(total > 0.0 && largest > 0.0) {
        return Up::Y;
    }
    let score = |up: Up| -> f64 {
        let k = up.axis;
        if extent[k] < 0.1 * largest {
            return 0.0;
        }
        let s = if up.positive { 1.0 } else { -1.0 };
        // Height above the bottom along `up`.
        let bottom = if up.positive { lo[k] } else { hi[k] } as f64;
        let band = 0.01 * extent[k];
        let mut base = 0.0;
        for f in &mesh.faces {
            let low = f
                .iter()
                .all(|&v| s * (mesh.positions[v as usize][k] as f64 - bottom) <= band);
            if low && s * mesh.face_normal(f)[k] < -0.985 {
                base += mesh.face_area(f);
            }
        }
        base / total
    };
    let y = score(Up::Y);
    let mut best = (Up::Y, y);
    for axis in 0..3 {
        for positive in [true, false] {
            let up = Up { axis, positive };
            let v = score(up);
            if v > best.1 {
                best = (up, v);
            }
        }
    }
    if best.1 >= 0.03 && best.1 >= 3.0 * y {
        best.0
    } else {
        Up::Y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn named_views_have_their_angles_and_bad_ones_are_refused() {
        assert_eq!(View::Side.angles().unwrap(), (90.0, 0.0));
        assert!((View::Iso.angles().unwrap().1 - 35.264).abs() < 1e-3);
        assert!(View::parse("diagonal").is_err());
        assert!(View::Orbit {
            azimuth: 0.0,
            elevation: 91.0
        }
        .angles()
        .is_err());
        assert!(View::Orbit {
            azimuth: f64::NAN,
            elevation: 0.0
        }
        .angles()
        .is_err());
        assert_eq!(Up::parse("-z").unwrap().vector(), [0.0, 0.0, -1.0]);
        assert!(Up::parse("w").is_err());
    }

    #[test]
    fn front_view_of_a_y_up_model_looks_down_minus_z_and_frames_exactly() {
        let pts = vec![[-1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [1.0, -1.0, 0.0]];
        let cam = Camera::frame(&pts, View::Front, Up::Y, 200, 100).unwrap();
        assert!((cam.forward[2] + 1.0).abs() < 1e-12);
        assert!((cam.right[0] - 1.0).abs() < 1e-12);
        assert!((cam.up[1] - 1.0).abs() < 1e-12);
        // The square spans the image height minus the margins, centred.
        let a = cam.project(pts[0]);
        let b = cam.project(pts[1]);
        let m = MARGIN * 100.0;
        assert!((a[1] - (100.0 - m)).abs() < 1e-9 && (b[1] - m).abs() < 1e-9);
        assert!(((a[0] + b[0]) / 2.0 - 100.0).abs() < 1e-9);
        // +X is to the right, +Y up on screen.
        assert!(b[0] > a[0] && b[1] < a[1]);
    }

    #[test]
    fn side_and_top_views_orbit_around_the_up_axis() {
        let pts = vec![[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]];
        let side = Camera::frame(&pts, View::Side, Up::Y, 64, 64).unwrap();
        assert!((side.forward[0] + 1.0).abs() < 1e-12, "{:?}", side.forward);
        let top = Camera::frame(&pts, View::Top, Up::Y, 64, 64).unwrap();
        assert!((top.forward[1] + 1.0).abs() < 1e-12);
        // From above, the model's front (+Z) is at the bottom of the picture.
        assert!(top.project([0.0, 0.0, 1.0])[1] > top.project([0.0, 0.0, -1.0])[1]);
        let z = Camera::frame(&pts, View::Front, Up::Z, 64, 64).unwrap();
        assert!((z.forward[1] - 1.0).abs() < 1e-12 && (z.up[2] - 1.0).abs() < 1e-12);
    }

    /// A pyramid standing on its flat base, `up` pointing from the base to the apex.
    fn pedestal(up: Up) -> Mesh {
        // A square pyramid: a flat base and four slanted sides meeting at the apex.
        let k = up.axis;
        let s = if up.positive { 1.0f32 } else { -1.0 };
        let place = |h: f32, a: f32, b: f32| {
            let mut p = [0f32; 3];
            p[k] = s * h;
            p[(k + 1) % 3] = a;
            p[(k + 2) % 3] = b;
            p
        };
        let pos = vec![
            place(0.0, -1.0, -1.0),
            place(0.0, 1.0, -1.0),
            place(0.0, 1.0, 1.0),
            place(0.0, -1.0, 1.0),
            place(1.5, 0.0, 0.0),
        ];
        let mut faces = vec![
            [0, 2, 1],
            [0, 3, 2],
            [0, 1, 4],
            [1, 2, 4],
            [2, 3, 4],
            [3, 0, 4],
        ];
        // Orient every face outwards (away from the centroid).
        let c: V3 = std::array::from_fn(|i| pos.iter().map(|p| p[i] as f64).sum::<f64>() / 5.0);
        let mut m = Mesh::from_triangles(pos, Vec::new());
        for f in &mut faces {
            let n = m.face_normal(f);
            let p = m.positions[f[0] as usize].map(f64::from);
            if dot(n, sub(p, c)) < 0.0 {
                f.swap(1, 2);
            }
            m.faces.push(*f);
        }
        m
    }

    #[test]
    fn a_flat_base_gives_the_up_axis_and_y_is_the_default() {
        for up in [
            Up::Z,
            Up::parse("-z").unwrap(),
            Up::parse("x").unwrap(),
            Up::Y,
        ] {
            assert_eq!(detect_up(&pedestal(up)), up, "{up:?}");
        }
        // No flat base anywhere: +Y.
        assert_eq!(detect_up(&crate::mesh::shapes::icosphere(2, 1.0)), Up::Y);
        // A flat sheet in the XY plane is not "standing" on Z.
        let sheet = Mesh::from_triangles(
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            vec![[0, 2, 1]],
        );
        assert_eq!(detect_up(&sheet), Up::Y);
    }
}
