//! Normals and the lighting model: a matte clay material under a fixed three-point
//! light.
//!
//! References: G. Thürmer and C. A. Wüthrich, "Computing vertex normals from polygonal
//! facets", JGT 3(1), 1998 (angle-weighted vertex normals); J. F. Blinn, "Models of
//! light reflection for computer synthesized pictures", SIGGRAPH 1977 (the specular
//! lobe); the three-point light is the photographer's key, fill and rim.
//!
//! Outline: vertex normals are the angle-weighted sums of the face normals around each
//! welded position (UV seams do not crease). Lights are fixed to the camera, so every
//! view is lit alike: a warm key from the upper left front, a cool fill from the
//! right, a rim light from behind above that separates the silhouette from the
//! background, and a sky/ground ambient term. Diffuse is Lambert with a little wrap
//! (soft terminators, as clay), specular a broad, weak Blinn–Phong lobe. Everything is
//! computed in linear light.

use super::image::{hex, Rgb};
use crate::Mesh;

/// Angle-weighted vertex normals per welded position, copied to every render vertex
/// of the position. Vertices no face uses, or whose faces are all degenerate, get a
/// zero normal (the shader falls back to the face normal there).
pub fn vertex_normals(mesh: &Mesh) -> Vec<[f32; 3]> {
    let n = mesh.positions.len();
    let mut acc = vec![[0f64; 3]; n];
    let weld = |v: u32| mesh.weld_id(v) as usize;
    for f in &mesh.faces {
        if f.iter().any(|&v| v as usize >= n) {
            continue;
        }
        let p = f.map(|v| mesh.positions[v as usize].map(f64::from));
        let fnorm = mesh.face_normal(f);
        if fnorm == [0.0; 3] {
            continue;
        }
        for k in 0..3 {
            let a = p[k];
            let b = p[(k + 1) % 3];
            let c = p[(k + 2) % 3];
            let u = crate::geom::unit(crate::geom::sub(b, a));
            let w = crate::geom::unit(crate::geom::sub(c, a));
            if let (Some(u), Some(w)) = (u, w) {
                let angle = crate::geom::dot(u, w).clamp(-1.0, 1.0).acos();
                let s = &mut acc[weld(f[k])];
                for i in 0..3 {
                    s[i] += angle * fnorm[i];
                }
            }
        }
    }
    (0..n)
        .map(|v| {
            let s = acc[weld(v as u32)];
            crate::geom::unit(s).map_or([0.0; 3], |u| u.map(|c| c as f32))
        })
        .collect()
}

/// A directional light in camera space (x right, y up, z towards the viewer).
#[derive(Debug, Clone, Copy)]
struct Light {
    /// Unit direction towards the light.
    dir: [f32; 3],
    /// Linear colour times intensity.
    colour: Rgb,
    /// Specular strength.
    specular: f32,
}

fn unit3(v: [f32; 3]) -> [f32; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    [v[0] / l, v[1] / l, v[2] / l]
}

/// The clay material and the three lights.
#[derive(Debug, Clone)]
pub struct Lighting {
    lights: [Light; 3],
    sky: Rgb,
    ground: Rgb,
    wrap: f32,
    shininess: i32,
}

/// The clay albedo (sRGB #c8bcae, a warm light grey).
pub fn clay() -> Rgb {
    hex(0xc8bcae)
}

impl Default for Lighting {
    fn default() -> Lighting {
        Lighting {
            lights: [
                // Key: upper left, in front.
                Light {
                    dir: unit3([-0.55, 0.6, 0.58]),
                    colour: [1.08, 1.02, 0.94],
                    specular: 0.10,
                },
                // Fill: right, a little low, in front.
                Light {
                    dir: unit3([0.8, -0.05, 0.6]),
                    colour: [0.2, 0.23, 0.28],
                    specular: 0.0,
                },
                // Rim: behind, above.
                Light {
                    dir: unit3([0.25, 0.55, -0.8]),
                    colour: [0.55, 0.55, 0.55],
                    specular: 0.15,
                },
            ],
            sky: [0.13, 0.14, 0.16],
            ground: [0.05, 0.045, 0.04],
            wrap: 0.15,
            shininess: 20,
        }
    }
}

impl Lighting {
    /// Outgoing colour of a surface point with camera-space unit normal `n`, unit
    /// direction `v` towards the eye and linear `albedo`.
    #[inline]
    pub fn shade(&self, n: [f32; 3], v: [f32; 3], albedo: Rgb) -> Rgb {
        let hemi = 0.5 + 0.5 * n[1];
        let mut out = [0f32; 3];
        for k in 0..3 {
            out[k] = albedo[k] * (self.ground[k] + (self.sky[k] - self.ground[k]) * hemi);
        }
        for l in &self.lights {
            let ndl = n[0] * l.dir[0] + n[1] * l.dir[1] + n[2] * l.dir[2];
            let diffuse = ((ndl + self.wrap) / (1.0 + self.wrap)).max(0.0);
            let mut spec = 0.0;
            if l.specular > 0.0 && ndl > 0.0 {
                let h = unit3([l.dir[0] + v[0], l.dir[1] + v[1], l.dir[2] + v[2]]);
                let ndh = (n[0] * h[0] + n[1] * h[1] + n[2] * h[2]).max(0.0);
                spec = l.specular * ndh.powi(self.shininess);
            }
            for k in 0..3 {
                out[k] += l.colour[k] * (albedo[k] * diffuse + spec);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_normals_point_outwards() {
        let m = crate::mesh::shapes::icosphere(1, 1.0);
        let n = vertex_normals(&m);
        for (p, q) in m.positions.iter().zip(&n) {
            let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
            let d = (p[0] * q[0] + p[1] * q[1] + p[2] * q[2]) / l;
            assert!(d > 0.99, "normal {q:?} at {p:?}");
        }
    }

    #[test]
    fn the_key_side_is_brighter_than_the_fill_side() {
        let l = Lighting::default();
        let v = [0.0, 0.0, 1.0];
        let left = l.shade(unit3([-0.7, 0.3, 0.6]), v, clay());
        let right = l.shade(unit3([0.7, 0.3, 0.6]), v, clay());
        assert!(left[0] > right[0] && left[1] > right[1]);
        // A normal facing away from every light still gets the ambient term.
        let back = l.shade([0.0, -1.0, 0.0], v, clay());
        assert!(back.iter().all(|&c| c > 0.0 && c < 0.2));
    }
}
