//! Resolving the visibility buffer into pixels: deferred shading with coverage
//! anti-aliasing and the solid wireframe.
//!
//! References: Burns and Hunt 2013 (visibility buffer, see `raster.rs`); J. A.
//! Bærentzen, S. Munk-Lund, M. Gjøl, B. D. Larsen, "Two methods for antialiased
//! wireframe drawing with hidden line removal", SCCG 2008 (the wire as a function of
//! the distance to the triangle's edges, so hidden lines are removed by the depth test
//! and lines are anti-aliased analytically).
//!
//! Outline, per pixel (rows in parallel; each pixel depends on its own samples only,
//! so the output does not depend on the thread count):
//! 1. Group the pixel's `ss²` samples by face id. Each face is shaded once, at the
//!    centroid of its samples (inside the triangle, so no extrapolation), with
//!    perspective-correct barycentrics: normal (interpolated, or the face's for flat
//!    shading; both faces lit alike), albedo (clay, then the scalar fields and face
//!    tints), light (`shade.rs`), and the wire by the distance to the face's edges.
//! 2. The pixel is the coverage-weighted mean of the faces' colours and the
//!    background's, in linear light: the fraction of samples a face covers is its
//!    anti-aliasing weight.

use super::camera::Camera;
use super::image::{encode, Rgb};
use super::overlay::Overlays;
use super::raster::{Visibility, EMPTY};
use super::shade::Lighting;
use super::{Background, Shading};
use crate::geom::{cross, dot, sub, unit, V3};
use crate::Mesh;
use rayon::prelude::*;

/// Everything the resolve reads.
pub struct Scene<'a> {
    pub mesh: &'a Mesh,
    pub camera: &'a Camera,
    pub vis: &'a Visibility,
    /// Vertex normals for smooth shading.
    pub normals: Option<&'a [[f32; 3]]>,
    pub shading: Shading,
    pub albedo: Rgb,
    pub wire: Option<Wire>,
    pub background: Background,
    pub overlays: &'a Overlays,
    pub lighting: &'a Lighting,
}

/// The wireframe's look.
#[derive(Debug, Clone, Copy)]
pub struct Wire {
    /// Line width in pixels.
    pub width: f32,
    /// Linear colour.
    pub colour: Rgb,
    /// Opacity.
    pub opacity: f32,
}

/// The background colour of pixel row `y` of `h` (linear light), `None` when
/// transparent.
pub fn background_at(bg: Background, y: u32, h: u32) -> Option<Rgb> {
    match bg {
        Background::Transparent => None,
        Background::Solid(c) => Some(c),
        Background::Gradient(top, bottom) => {
            let t = (y as f32 + 0.5) / h as f32;
            Some(std::array::from_fn(|k| top[k] + (bottom[k] - top[k]) * t))
        }
    }
}

/// Resolves the scene into RGBA8 pixels of `camera.width × camera.height`.
pub fn resolve(s: &Scene<'_>) -> Vec<u8> {
    let (w, h) = (s.camera.width as usize, s.camera.height as usize);
    let mut pixels = vec![0u8; w * h * 4];
    pixels
        .par_chunks_mut(w * 4)
        .enumerate()
        .for_each(|(y, row)| resolve_row(s, y, row));
    pixels
}

#[inline(never)]
fn resolve_row(s: &Scene<'_>, y: usize, row: &mut [u8]) {
    let ss = s.vis.ss as usize;
    let n = (ss * ss) as f32;
    let bg = background_at(s.background, y as u32, s.camera.height);
    // (face id, samples, sum of sample x, sum of sample y), at most ss² entries.
    let mut groups: Vec<(u32, u32, f64, f64)> = Vec::with_capacity(ss * ss);
    for x in 0..s.camera.width as usize {
        groups.clear();
        for j in 0..ss {
            let sy = y * ss + j;
            let base = sy * s.vis.width + x * ss;
            for i in 0..ss {
                let id = s.vis.ids[base + i];
                if id == EMPTY {
                    continue;
                }
                let (px, py) = ((x * ss + i) as f64 + 0.5, sy as f64 + 0.5);
                match groups.iter_mut().find(|g| g.0 == id) {
                    Some(g) => {
                        g.1 += 1;
                        g.2 += px;
                        g.3 += py;
                    }
                    None => groups.push((id, 1, px, py)),
                }
            }
        }
        let mut colour = [0f32; 3];
        let mut covered = 0u32;
        for &(id, count, sx, sy) in &groups {
            let c = count as f64;
            let p = [sx / c / ss as f64, sy / c / ss as f64];
            let fc = shade_face(s, id, p);
            for k in 0..3 {
                colour[k] += fc[k] * count as f32;
            }
            covered += count;
        }
        let cov = covered as f32 / n;
        let (rgb, alpha) = match bg {
            Some(b) => {
                let rest = n - covered as f32;
                (
                    std::array::from_fn(|k| (colour[k] + b[k] * rest) / n),
                    255u8,
                )
            }
            None if covered > 0 => (
                colour.map(|c| c / covered as f32),
                (cov * 255.0 + 0.5) as u8,
            ),
            None => ([0.0; 3], 0u8),
        };
        let e = encode(rgb);
        row[x * 4..x * 4 + 4].copy_from_slice(&[e[0], e[1], e[2], alpha]);
    }
}

/// Colour of face `id` at pixel position `p` (pixel units).
#[inline(never)]
fn shade_face(s: &Scene<'_>, id: u32, p: [f64; 2]) -> Rgb {
    let f = s.mesh.faces[id as usize];
    let ss = s.vis.ss as f64;
    let q = f.map(|v| s.vis.vertices[v as usize]);
    let a = [q[0].x / ss, q[0].y / ss];
    let b = [q[1].x / ss, q[1].y / ss];
    let c = [q[2].x / ss, q[2].y / ss];
    // Screen-space barycentrics.
    let area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    let e =
        |u: [f64; 2], v: [f64; 2]| (v[0] - u[0]) * (p[1] - u[1]) - (v[1] - u[1]) * (p[0] - u[0]);
    let mut l = [e(b, c) / area, e(c, a) / area, e(a, b) / area];
    for x in &mut l {
        *x = x.clamp(0.0, 1.0);
    }
    // Perspective correction.
    let mut wsum = 0.0;
    for k in 0..3 {
        l[k] *= q[k].inv_w as f64;
        wsum += l[k];
    }
    if wsum > 0.0 {
        for x in &mut l {
            *x /= wsum;
        }
    } else {
        l = [1.0 / 3.0; 3];
    }
    let pos3 = f.map(|v| s.mesh.positions[v as usize].map(f64::from));
    let pos: V3 =
        std::array::from_fn(|k| l[0] * pos3[0][k] + l[1] * pos3[1][k] + l[2] * pos3[2][k]);
    let cam = s.camera;
    let to_eye = sub(cam.eye, pos);
    let geo = cross(sub(pos3[1], pos3[0]), sub(pos3[2], pos3[0]));
    let flip = dot(geo, to_eye) < 0.0;
    let face_n = unit(geo).unwrap_or(cam.forward.map(|c| -c));
    let mut n = match (s.shading, s.normals) {
        (Shading::Smooth, Some(normals)) => {
            let vn = f.map(|v| normals[v as usize].map(f64::from));
            let m: V3 =
                std::array::from_fn(|k| l[0] * vn[0][k] + l[1] * vn[1][k] + l[2] * vn[2][k]);
            unit(m).unwrap_or(face_n)
        }
        _ => face_n,
    };
    if flip {
        n = n.map(|c| -c);
    }
    let to_cam = |d: V3| -> [f32; 3] {
        [
            dot(d, cam.right) as f32,
            dot(d, cam.up) as f32,
            -dot(d, cam.forward) as f32,
        ]
    };
    let n_cam = to_cam(n);
    let v_cam = to_cam(unit(to_eye).unwrap_or(cam.forward.map(|c| -c)));

    let mut albedo = s.albedo;
    for field in &s.overlays.fields {
        let v = l[0] as f32 * field.values[f[0] as usize]
            + l[1] as f32 * field.values[f[1] as usize]
            + l[2] as f32 * field.values[f[2] as usize];
        let (lo, hi) = field.range;
        let t = if hi > lo {
            (v - lo) / (hi - lo)
        } else if v > lo {
            1.0
        } else {
            0.0
        };
        let (c, o) = field.map.at(t);
        mix(&mut albedo, c, o);
    }
    for tint in &s.overlays.face_tints {
        if tint.faces[id as usize] {
            mix(&mut albedo, tint.colour, tint.opacity);
        }
    }
    let mut out = s.lighting.shade(n_cam, v_cam, albedo);
    if let Some(wire) = s.wire {
        let d = [
            dist_to_line(p, b, c),
            dist_to_line(p, c, a),
            dist_to_line(p, a, b),
        ]
        .into_iter()
        .fold(f64::INFINITY, f64::min);
        let cover = ((wire.width as f64 / 2.0 + 0.5 - d).clamp(0.0, 1.0)) as f32 * wire.opacity;
        mix(&mut out, wire.colour, cover);
    }
    out
}

#[inline]
fn mix(c: &mut Rgb, to: Rgb, t: f32) {
    for k in 0..3 {
        c[k] += (to[k] - c[k]) * t;
    }
}

fn dist_to_line(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len = (dx * dx + dy * dy).sqrt();
    if len == 0.0 {
        return f64::INFINITY;
    }
    (dx * (p[1] - a[1]) - dy * (p[0] - a[0])).abs() / len
}
