//! Pictures of meshes without a GPU: a software rasteriser with a z-buffer and
//! coverage anti-aliasing, a clay material under a three-point light, overlays
//! (wireframe, points, scalar fields, face tints, colour bar), captions, contact
//! sheets of LOD sets and error heat maps.
//!
//! Outline of [`render`]:
//! 1. Frame: a perspective camera on the view's orbit, fitted to the referenced
//!    vertices ([`camera`]); the up axis is given or guessed ([`camera::detect_up`]).
//! 2. Rasterise: a visibility buffer of `samples × samples` samples per pixel holding
//!    the nearest depth and face id ([`raster`], exact integer edge functions).
//! 3. Resolve: every pixel shades each face covering some of its samples once, weights
//!    it by its coverage, and blends the background in (`resolve.rs`, lighting in
//!    [`shade`]); scalar fields and face tints change the albedo; the wireframe is
//!    the distance to the face's edges.
//! 4. Draw points (depth-tested) and the colour bar ([`overlay`], [`colour`]).
//!
//! The output is deterministic: the same mesh and options give the same bytes on any
//! number of threads (rasterisation resolves depth ties by face id; each pixel is
//! computed from its own samples).
//!
//! This module uses `mesh`, `geom` and `metro` (for heat maps); no core module uses
//! it.

pub mod camera;
pub mod colour;
pub mod heat;
pub mod image;
pub mod overlay;
pub mod raster;
mod resolve;
pub mod shade;
pub mod sheet;
pub mod text;

pub use camera::{detect_up, Camera, Up, View};
pub use colour::{ColourBar, ColourMap, Stop};
pub use image::{hex, Image, Rgb};
pub use overlay::{FaceTint, Hidden, Overlays, PointSet, ScalarField};
pub use sheet::{contact_sheet, level_caption, lod_preview, Panel, SheetOptions};

use crate::{Error, Mesh, Result};

/// How normals are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Shading {
    /// Interpolated vertex normals (angle-weighted, per welded position), lit per
    /// pixel: smooth (Gouraud-interpolated) shading.
    #[default]
    Smooth,
    /// One normal per face: shows the facets.
    Flat,
}

impl Shading {
    /// Parses `smooth` (or `gouraud`) and `flat`.
    pub fn parse(s: &str) -> Result<Shading> {
        match s.to_ascii_lowercase().as_str() {
            "smooth" | "gouraud" => Ok(Shading::Smooth),
            "flat" => Ok(Shading::Flat),
            _ => Err(Error::input(format!(
                "unknown shading {s:?} (use smooth or flat)"
            ))),
        }
    }
}

/// What is behind the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Background {
    /// A vertical gradient from the first colour (top) to the second (bottom).
    Gradient(Rgb, Rgb),
    /// One colour.
    Solid(Rgb),
    /// Transparent (alpha = coverage).
    Transparent,
}

impl Default for Background {
    /// A soft neutral grey gradient.
    fn default() -> Background {
        Background::Gradient(hex(0xe4e5e7), hex(0xb9bbbf))
    }
}

/// Options of [`render`].
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// Width in pixels (1..=16384).
    pub width: u32,
    /// Height in pixels (1..=16384).
    pub height: u32,
    /// Where the camera looks from.
    pub view: View,
    /// The model's up axis; `None` guesses it ([`detect_up`]).
    pub up: Option<Up>,
    /// Smooth or flat shading.
    pub shading: Shading,
    /// Draw the edges of every visible face.
    pub wireframe: bool,
    /// Behind the model.
    pub background: Background,
    /// Samples per pixel along each axis (1..=4): `samples²` coverage samples.
    pub samples: u32,
    /// A fixed camera (e.g. the same for every level of a contact sheet); `None`
    /// frames the mesh. Its size must be the image size.
    pub camera: Option<Camera>,
    /// The material's colour (linear light).
    pub albedo: Rgb,
}

impl Default for RenderOptions {
    fn default() -> RenderOptions {
        RenderOptions {
            width: 1024,
            height: 1024,
            view: View::Front,
            up: None,
            shading: Shading::Smooth,
            wireframe: false,
            background: Background::default(),
            samples: DEFAULT_SAMPLES,
            camera: None,
            albedo: shade::clay(),
        }
    }
}

/// Most coverage samples one picture may take (width × height × samples²): 2^27,
/// a visibility buffer of 1 GiB.
pub const MAX_SAMPLES: u64 = 1 << 27;

/// Default samples per pixel along each axis: 3 × 3 = 9 coverage samples
/// (BENCHMARKS.md compares 2, 3 and 4).
pub const DEFAULT_SAMPLES: u32 = 3;

/// Parses a size `WxH` (e.g. `1024x768`).
pub fn parse_size(s: &str) -> Result<(u32, u32)> {
    let bad = || {
        Error::input(format!(
            "bad size {s:?}: expected WIDTHxHEIGHT, e.g. 1024x768, each 1..={}",
            image::MAX_SIDE
        ))
    };
    let (w, h) = s.trim().split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    image::check_size(w, h).map_err(|_| bad())?;
    Ok((w, h))
}

impl RenderOptions {
    /// Checks the options: the size, the sample count and the total number of
    /// samples, the view's angles, a given camera's size.
    pub fn check(&self) -> Result<()> {
        image::check_size(self.width, self.height)?;
        if !(1..=4).contains(&self.samples) {
            return Err(Error::input(format!(
                "samples per pixel axis is {}; use 1 to 4",
                self.samples
            )));
        }
        let total = self.width as u64 * self.height as u64 * (self.samples as u64).pow(2);
        if total > MAX_SAMPLES {
            return Err(Error::input(format!(
                "{}x{} at {s}x{s} samples per pixel takes {} million samples, more than the {} million allowed; lower the size or the samples",
                self.width,
                self.height,
                total / 1_000_000,
                MAX_SAMPLES / 1_000_000,
                s = self.samples
            )));
        }
        if let Some(c) = &self.camera {
            if c.width != self.width || c.height != self.height {
                return Err(Error::input(format!(
                    "the camera is for {}x{} pixels, the image is {}x{}",
                    c.width, c.height, self.width, self.height
                )));
            }
        }
        self.view.angles()?;
        Ok(())
    }

    /// The up axis these options use for `mesh`.
    pub fn up_for(&self, mesh: &Mesh) -> Up {
        self.up.unwrap_or_else(|| detect_up(mesh))
    }
}

/// Checks that `mesh` can be drawn: it has faces, every index is in range.
pub fn check_mesh(mesh: &Mesh) -> Result<()> {
    if mesh.faces.is_empty() {
        return Err(Error::input("nothing to render: the mesh has no faces"));
    }
    let n = mesh.positions.len();
    if let Some((i, f)) = mesh
        .faces
        .iter()
        .enumerate()
        .find(|(_, f)| f.iter().any(|&v| v as usize >= n))
    {
        return Err(Error::input(format!(
            "face {i} {f:?} refers to a vertex past the {n} vertices"
        )));
    }
    if !mesh.weld.is_empty() && mesh.weld.len() != n {
        return Err(Error::input(format!(
            "weld table has {} entries for {n} vertices",
            mesh.weld.len()
        )));
    }
    if let Some(w) = mesh.weld.iter().find(|&&w| w as usize >= n) {
        return Err(Error::input(format!(
            "weld id {w} is past the {n} vertices"
        )));
    }
    Ok(())
}

/// The camera [`render`] uses for `meshes` (framed on all of them together) in an
/// image of `opts.width` × `opts.height` with `reserve_right` pixels kept free at the
/// right edge (for a colour bar).
pub fn frame(meshes: &[&Mesh], opts: &RenderOptions, reserve_right: u32) -> Result<Camera> {
    opts.check()?;
    let first = meshes
        .first()
        .ok_or_else(|| Error::input("nothing to frame: no meshes"))?;
    for m in meshes {
        check_mesh(m)?;
    }
    let up = opts.up_for(first);
    let mut pts = Vec::new();
    for m in meshes {
        pts.extend(camera::referenced_points(m));
    }
    let usable = opts.width.saturating_sub(reserve_right).max(1);
    Camera::frame_viewport(&pts, opts.view, up, opts.width, opts.height, usable)
}

/// Renders `mesh` with `opts` and `overlays` into an RGBA8 image.
///
/// Errors: a bad size, sample count, view or camera; a mesh without faces, with
/// indices out of range or non-finite positions; overlays that do not fit the mesh.
pub fn render(mesh: &Mesh, opts: &RenderOptions, overlays: &Overlays) -> Result<Image> {
    let t0 = std::time::Instant::now();
    opts.check()?;
    check_mesh(mesh)?;
    overlays.check(mesh.vertex_count(), mesh.face_count())?;
    let bar_width = overlays
        .colour_bar
        .as_ref()
        .map_or(0, |b| b.width_needed(opts.height));
    let camera = match &opts.camera {
        Some(c) => *c,
        None => frame(&[mesh], opts, bar_width)?,
    };
    if let Some((i, p)) = mesh
        .faces
        .iter()
        .flatten()
        .map(|&v| (v, mesh.positions[v as usize]))
        .find(|(_, p)| p.iter().any(|c| !c.is_finite()))
    {
        return Err(Error::input(format!(
            "vertex {i} has a non-finite position {p:?}"
        )));
    }
    let t1 = std::time::Instant::now();
    let vis = raster::rasterise(mesh, &camera, opts.samples);
    let t2 = std::time::Instant::now();
    if vis.skipped > 0 {
        log::warn!(
            "render: {} faces behind the camera or far outside the picture were not drawn",
            vis.skipped
        );
    }
    let normals = match opts.shading {
        Shading::Smooth => Some(shade::vertex_normals(mesh)),
        Shading::Flat => None,
    };
    let lighting = shade::Lighting::default();
    let t3 = std::time::Instant::now();
    let short = opts.width.min(opts.height) as f32;
    let scene = resolve::Scene {
        mesh,
        camera: &camera,
        vis: &vis,
        normals: normals.as_deref(),
        shading: opts.shading,
        albedo: opts.albedo,
        wire: opts.wireframe.then_some(resolve::Wire {
            width: (short / 1100.0).max(0.7),
            colour: hex(0x2b2d31),
            opacity: 0.85,
        }),
        background: opts.background,
        overlays,
        lighting: &lighting,
    };
    let pixels = resolve::resolve(&scene);
    let t4 = std::time::Instant::now();
    let mut img = Image {
        width: opts.width,
        height: opts.height,
        pixels,
    };
    overlay::draw_points(&mut img, &overlays.points, &camera, &vis, camera.radius);
    if let Some(bar) = &overlays.colour_bar {
        let x0 = opts.width.saturating_sub(bar_width) as f32;
        bar.draw(&mut img, x0, bar_width as f32, ink_for(opts.background));
    }
    log::debug!(
        "render: {}x{} x{}² of {} faces: framing {:.3?}, rasterising {:.3?}, normals {:.3?}, resolving {:.3?}, overlays {:.3?}",
        opts.width,
        opts.height,
        opts.samples,
        mesh.face_count(),
        t1 - t0,
        t2 - t1,
        t3 - t2,
        t4 - t3,
        t4.elapsed()
    );
    Ok(img)
}

/// Text colour that reads on the background.
pub fn ink_for(bg: Background) -> Rgb {
    let lum = |c: Rgb| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    let l = match bg {
        Background::Gradient(a, b) => 0.5 * (lum(a) + lum(b)),
        Background::Solid(c) => lum(c),
        Background::Transparent => 1.0,
    };
    if l > 0.18 {
        hex(0x222326)
    } else {
        hex(0xeeeeee)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_bad_ones_say_why() {
        assert_eq!(parse_size("640x480").unwrap(), (640, 480));
        assert_eq!(parse_size("64X64").unwrap(), (64, 64));
        for bad in ["640", "0x10", "10x", "-5x5", "99999x10", "axb"] {
            let e = parse_size(bad).unwrap_err().to_string();
            assert!(e.contains("WIDTHxHEIGHT"), "{bad}: {e}");
        }
    }

    #[test]
    fn bad_inputs_are_errors_not_panics() {
        let m = crate::mesh::shapes::icosphere(1, 1.0);
        let o = RenderOptions {
            width: 32,
            height: 32,
            ..RenderOptions::default()
        };
        let none = Overlays::default();
        assert!(render(&m, &o, &none).is_ok());
        let empty = Mesh::default();
        assert!(render(&empty, &o, &none)
            .unwrap_err()
            .to_string()
            .contains("no faces"));
        let mut bad = m.clone();
        bad.faces.push([0, 1, 9999]);
        assert!(render(&bad, &o, &none)
            .unwrap_err()
            .to_string()
            .contains("past the"));
        let mut nan = m.clone();
        nan.positions[3][1] = f32::NAN;
        assert!(render(&nan, &o, &none).is_err());
        for opts in [
            RenderOptions {
                width: 0,
                ..o.clone()
            },
            RenderOptions {
                samples: 9,
                ..o.clone()
            },
            RenderOptions {
                view: View::Orbit {
                    azimuth: 0.0,
                    elevation: 120.0,
                },
                ..o.clone()
            },
        ] {
            assert!(render(&m, &opts, &none).is_err(), "{opts:?}");
        }
        let field = Overlays {
            fields: vec![ScalarField::weights(vec![0.5; 3], 0xff0000, 1.0)],
            ..Overlays::default()
        };
        assert!(render(&m, &o, &field)
            .unwrap_err()
            .to_string()
            .contains("values for"));
    }
}
