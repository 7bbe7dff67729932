//! 3D-SIFT (3DS).
//!
//! Reference: A. Godil, A. I. Wagan, "Salient local 3D features for 3D shape
//! retrieval", SPIE 3D Image Processing and Applications, 2011 (the mesh is voxelised,
//! 3D Gaussians at growing scales and their differences are computed, and the
//! scale-space extrema on the surface are the interest points); D. G. Lowe, "Distinctive
//! image features from scale-invariant keypoints", IJCV 60(2), 2004 (the scale-space
//! constants). METHOD §3.3. The paper is not available: the steps below are a
//! **reconstruction** with Lowe's defaults.
//!
//! 1. A canonical frame: the principal axes of the surface (area-weighted second
//!    moments of the faces), each axis signed so that the third moment along it is
//!    positive, the third axis the cross product of the first two (a rotation). The
//!    voxel grid is axis-aligned in that frame, so the voxels turn with the mesh (for
//!    shapes whose principal moments are distinct; a cube's or a sphere's axes are
//!    arbitrary and so is their grid's orientation).
//! 2. A cubic grid of `resolution`³ voxels over the box with a 2-voxel margin: solid
//!    (1 inside, by ray parity along z through every voxel column, plus the voxels
//!    holding surface samples). On an open mesh a column through a hole meets the
//!    surface an odd number of times and its last crossing is ignored, so small holes
//!    fill approximately; the shell alone (`solid: false`) gave almost no extrema near
//!    the surface (none on the Stanford bunny).
//! 3. Scale space: σ₀ = 1.6 voxels, `scales_per_octave` = 3 (k = 2^{1/3}), s + 3
//!    Gaussian images per octave by incremental separable blurs (the input counted as
//!    blurred by 0.5), `octaves` = 3, each next octave from the image at 2σ₀,
//!    subsampled by 2.
//! 4. Differences of adjacent Gaussians; extrema against their 26 spatial and 2 × 27
//!    scale neighbours with |D| ≥ `contrast` (0.03, Lowe's value for values in [0, 1]).
//! 5. Extrema near the surface are kept: their voxel centre is mapped to the nearest
//!    vertex, which must lie within √3·max(σ, 1 voxel) (METHOD's √3 voxels, widened to
//!    the blob radius: in a solid volume the extremum of a blob of scale σ lies about
//!    σ√3 from its boundary, and within √3 voxels none was left on the test shapes);
//!    duplicates are removed.

use super::map::VertexIndex;
use super::surface::Surface;
use super::{Detection, Detector};
use crate::geom::{cross, dot, norm, sub, sym3_eigen, unit};
use crate::{Error, Mesh, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Options of [`SiftDetector`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SiftOptions {
    /// Voxels along each side of the grid (default 128).
    pub resolution: usize,
    /// Octaves (default 3).
    pub octaves: usize,
    /// Scales per octave s (default 3, Lowe).
    pub scales_per_octave: usize,
    /// Base blur σ₀ in voxels (default 1.6, Lowe).
    pub sigma0: f64,
    /// Least |DoG| of an extremum (default 0.03, Lowe).
    pub contrast: f64,
    /// Voxelise as a solid (inside = 1, default) or as the surface shell only (whose
    /// differences of Gaussians have few extrema near the surface).
    pub solid: bool,
}

impl Default for SiftOptions {
    fn default() -> Self {
        SiftOptions {
            resolution: 128,
            octaves: 3,
            scales_per_octave: 3,
            sigma0: 1.6,
            contrast: 0.03,
            solid: true,
        }
    }
}

/// The 3D-SIFT detector.
#[derive(Debug, Clone, Default)]
pub struct SiftDetector {
    /// Its options.
    pub options: SiftOptions,
}

impl SiftDetector {
    /// A detector with the given options.
    pub fn new(options: SiftOptions) -> SiftDetector {
        SiftDetector { options }
    }
}

/// A cubic voxel volume, x fastest.
#[derive(Debug, Clone)]
struct Volume {
    n: usize,
    data: Vec<f32>,
}

impl Volume {
    fn zeros(n: usize) -> Volume {
        Volume {
            n,
            data: vec![0.0; n * n * n],
        }
    }
    #[inline]
    fn at(&self, x: usize, y: usize, z: usize) -> f32 {
        self.data[(z * self.n + y) * self.n + x]
    }
}

/// The canonical frame (module docs): the rows are the axes.
fn canonical_axes(surf: &Surface) -> [[f64; 3]; 3] {
    let mut cov = [[0.0; 3]; 3];
    let mut faces = Vec::with_capacity(surf.topo.faces.len());
    for f in 0..surf.topo.faces.len() {
        if let Some(p) = surf.corners(f) {
            let a = 0.5 * norm(cross(sub(p[1], p[0]), sub(p[2], p[0])));
            // Second moments of a triangle: (Σ p_i p_iᵀ + (Σ p_i)(Σ p_i)ᵀ) · A / 12.
            let s = [0, 1, 2].map(|k| p[0][k] + p[1][k] + p[2][k]);
            for r in 0..3 {
                for c in 0..3 {
                    let pp: f64 = p.iter().map(|q| q[r] * q[c]).sum();
                    cov[r][c] += a * (pp + s[r] * s[c]) / 12.0;
                }
            }
            faces.push((a, p));
        }
    }
    let (_, e) = sym3_eigen(cov);
    // Largest moment first.
    let mut axes = [e[2], e[1], e[0]];
    for axis in axes.iter_mut().take(2) {
        let third: f64 = faces
            .iter()
            .map(|(a, p)| {
                let c = (dot(p[0], *axis) + dot(p[1], *axis) + dot(p[2], *axis)) / 3.0;
                a * c * c * c
            })
            .sum();
        if third < 0.0 {
            *axis = axis.map(|c| -c);
        }
    }
    axes[2] = unit(cross(axes[0], axes[1])).unwrap_or(axes[2]);
    axes
}

/// Separable Gaussian blur of `v` with standard deviation `sigma` (voxels).
fn blur(v: &Volume, sigma: f64) -> Volume {
    let r = (3.0 * sigma).ceil() as isize;
    let mut k: Vec<f32> = (-r..=r)
        .map(|i| (-(i * i) as f64 / (2.0 * sigma * sigma)).exp() as f32)
        .collect();
    let s: f32 = k.iter().sum();
    k.iter_mut().for_each(|x| *x /= s);
    let n = v.n;
    let mut cur = v.data.clone();
    for axis in 0..3 {
        let stride = [1, n, n * n][axis];
        let src = cur.clone();
        cur.par_chunks_mut(n * n).enumerate().for_each(|(z, slab)| {
            for y in 0..n {
                for x in 0..n {
                    let c = [x, y, z][axis] as isize;
                    let base = (z * n + y) * n + x;
                    let mut acc = 0.0f32;
                    for (j, &w) in k.iter().enumerate() {
                        // Clamp at the border (the margin is empty anyway).
                        let q = (c + j as isize - r).clamp(0, n as isize - 1);
                        let idx = (base as isize + (q - c) * stride as isize) as usize;
                        acc += w * src[idx];
                    }
                    slab[y * n + x] = acc;
                }
            }
        });
    }
    Volume { n, data: cur }
}

impl Detector for SiftDetector {
    fn name(&self) -> &str {
        "3ds"
    }

    fn detect(&self, mesh: &Mesh) -> Result<Detection> {
        let start = Instant::now();
        let o = &self.options;
        if !(8..=512).contains(&o.resolution) {
            return Err(Error::input(format!(
                "3ds: resolution must lie in 8..=512, got {}",
                o.resolution
            )));
        }
        if o.octaves == 0 || o.scales_per_octave == 0 {
            return Err(Error::input(
                "3ds: octaves and scales per octave must be ≥ 1",
            ));
        }
        super::ms::positive("3ds", "sigma0", o.sigma0)?;
        if !(o.contrast.is_finite() && o.contrast >= 0.0) {
            return Err(Error::input(format!(
                "3ds: contrast must be ≥ 0, got {}",
                o.contrast
            )));
        }
        let surf = Surface::new(mesh)?;
        let axes = canonical_axes(&surf);
        let to_frame = |p: [f64; 3]| [dot(axes[0], p), dot(axes[1], p), dot(axes[2], p)];
        let local: Vec<[f64; 3]> = surf.pos.iter().map(|&p| to_frame(p)).collect();
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for &v in &surf.vertices {
            for k in 0..3 {
                lo[k] = lo[k].min(local[v as usize][k]);
                hi[k] = hi[k].max(local[v as usize][k]);
            }
        }
        let n = o.resolution;
        let side = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
        let h = side / (n - 4) as f64;
        let centre = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
        // Voxel (i, j, k) has centre origin + (i + 0.5)·h.
        let origin = centre.map(|c| c - 0.5 * n as f64 * h);
        let to_voxel = |p: [f64; 3]| [0, 1, 2].map(|k| (p[k] - origin[k]) / h);
        // Shell: voxels holding surface samples spaced at most h/2.
        let mut shell = vec![false; n * n * n];
        for f in 0..surf.topo.faces.len() {
            let t = surf.topo.faces[f];
            if surf.corners(f).is_none() {
                continue;
            }
            let q = t.map(|v| to_voxel(local[v as usize]));
            let longest = (0..3)
                .map(|i| norm(sub(q[(i + 1) % 3], q[i])))
                .fold(0.0, f64::max);
            let m = (2.0 * longest).ceil().max(1.0) as usize;
            for i in 0..=m {
                for j in 0..=m - i {
                    let (a, b) = (i as f64 / m as f64, j as f64 / m as f64);
                    let c = 1.0 - a - b;
                    let p = [0, 1, 2].map(|k| a * q[0][k] + b * q[1][k] + c * q[2][k]);
                    let [x, y, z] = p.map(|c| (c.floor().max(0.0) as usize).min(n - 1));
                    shell[(z * n + y) * n + x] = true;
                }
            }
        }
        let closed = o.solid;
        let mut vol = Volume::zeros(n);
        if closed {
            // Ray parity along z through every column centre.
            let mut hits: Vec<Vec<f64>> = vec![Vec::new(); n * n];
            for f in 0..surf.topo.faces.len() {
                if surf.corners(f).is_none() {
                    continue;
                }
                let q = surf.topo.faces[f].map(|v| to_voxel(local[v as usize]));
                let x0 = q.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
                let x1 = q.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max);
                let y0 = q.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
                let y1 = q.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max);
                let span = |a: f64, b: f64| {
                    let lo = (a - 0.5).ceil().max(0.0) as i64;
                    let hi = ((b - 0.5).floor() as i64).min(n as i64 - 1);
                    lo..=hi
                };
                for xi in span(x0, x1) {
                    for yi in span(y0, y1) {
                        let (xi, yi) = (xi as usize, yi as usize);
                        let (px, py) = (xi as f64 + 0.5, yi as f64 + 0.5);
                        // Barycentric coordinates of (px, py) in the projected face;
                        // half-open edge rule so a ray through an edge counts once.
                        let d = (q[1][0] - q[0][0]) * (q[2][1] - q[0][1])
                            - (q[2][0] - q[0][0]) * (q[1][1] - q[0][1]);
                        if d == 0.0 {
                            continue;
                        }
                        let w1 = ((px - q[0][0]) * (q[2][1] - q[0][1])
                            - (q[2][0] - q[0][0]) * (py - q[0][1]))
                            / d;
                        let w2 = ((q[1][0] - q[0][0]) * (py - q[0][1])
                            - (px - q[0][0]) * (q[1][1] - q[0][1]))
                            / d;
                        let w0 = 1.0 - w1 - w2;
                        if w0 >= 0.0 && w1 >= 0.0 && w2 >= 0.0 {
                            hits[yi * n + xi].push(w0 * q[0][2] + w1 * q[1][2] + w2 * q[2][2]);
                        }
                    }
                }
            }
            for (col, zs) in hits.iter_mut().enumerate() {
                zs.sort_by(f64::total_cmp);
                // A ray through a shared edge or vertex meets each face there once.
                zs.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
                for pair in zs.chunks_exact(2) {
                    let z0 = (pair[0] - 0.5).ceil().max(0.0) as usize;
                    let z1 = (pair[1] - 0.5).floor();
                    if z1 < 0.0 {
                        continue;
                    }
                    for z in z0..=(z1 as usize).min(n - 1) {
                        vol.data[z * n * n + col] = 1.0;
                    }
                }
            }
            // The shell is part of the solid (thin parts keep their voxels).
            for (d, &s) in vol.data.iter_mut().zip(&shell) {
                if s {
                    *d = 1.0;
                }
            }
        } else {
            for (d, &s) in vol.data.iter_mut().zip(&shell) {
                *d = s as u8 as f32;
            }
        }
        let t_vox = start.elapsed().as_secs_f64();
        // Scale space.
        let s = o.scales_per_octave;
        let k = 2f64.powf(1.0 / s as f64);
        let mut base = blur(&vol, (o.sigma0 * o.sigma0 - 0.25).max(0.01).sqrt());
        // (extremum in the normalised frame, its blur radius σ in the same units).
        let mut points: Vec<([f64; 3], f64)> = Vec::new();
        for oct in 0..o.octaves {
            let m = base.n;
            if m < 8 {
                break;
            }
            let mut gauss = vec![base.clone()];
            for i in 1..s + 3 {
                let prev = o.sigma0 * k.powi(i as i32 - 1);
                let next = prev * k;
                gauss.push(blur(&gauss[i - 1], (next * next - prev * prev).sqrt()));
            }
            let dogs: Vec<Volume> = (0..s + 2)
                .map(|i| Volume {
                    n: m,
                    data: gauss[i + 1]
                        .data
                        .iter()
                        .zip(&gauss[i].data)
                        .map(|(a, b)| a - b)
                        .collect(),
                })
                .collect();
            let scale = (1usize << oct) as f64;
            // Contrast relative to the octave's largest |DoG| (the volume's values are
            // in [0, 1], but a shell's differences are far below a solid's).
            let top = dogs
                .iter()
                .flat_map(|d| d.data.iter())
                .fold(0.0f32, |a, b| a.max(b.abs()));
            let floor = (o.contrast as f32 * top).max(f32::MIN_POSITIVE);
            for i in 1..=s {
                let found: Vec<[usize; 3]> = (1..m - 1)
                    .into_par_iter()
                    .flat_map_iter(|z| {
                        let dogs = &dogs;
                        let mut out = Vec::new();
                        for y in 1..m - 1 {
                            for x in 1..m - 1 {
                                let v = dogs[i].at(x, y, z);
                                if v.abs() < floor {
                                    continue;
                                }
                                let mut is_max = true;
                                let mut is_min = true;
                                'outer: for d in &dogs[i - 1..=i + 1] {
                                    for dz in 0..3 {
                                        for dy in 0..3 {
                                            for dx in 0..3 {
                                                let w = d.at(x + dx - 1, y + dy - 1, z + dz - 1);
                                                if std::ptr::eq(d, &dogs[i])
                                                    && dx == 1
                                                    && dy == 1
                                                    && dz == 1
                                                {
                                                    continue;
                                                }
                                                // Not strict: symmetric shapes voxelise
                                                // into exact ties.
                                                is_max &= v >= w;
                                                is_min &= v <= w;
                                                if !is_max && !is_min {
                                                    break 'outer;
                                                }
                                            }
                                        }
                                    }
                                }
                                if is_max || is_min {
                                    out.push([x, y, z]);
                                }
                            }
                        }
                        out
                    })
                    .collect();
                let sigma_abs = o.sigma0 * k.powi(i as i32) * scale;
                for [x, y, z] in found {
                    // Centre in octave-0 voxel coordinates.
                    let c0 = [x, y, z].map(|c| (c as f64 + 0.5) * scale);
                    let p = [0, 1, 2].map(|kk| origin[kk] + c0[kk] * h);
                    // Back to the normalised frame: the axes are orthonormal rows.
                    let q = [0, 1, 2]
                        .map(|c| axes[0][c] * p[0] + axes[1][c] * p[1] + axes[2][c] * p[2]);
                    points.push((q, sigma_abs * h));
                }
            }
            // Next octave: the image at 2σ₀ (index s), every other voxel.
            let src = &gauss[s];
            let half = m / 2;
            let mut next = Volume::zeros(half);
            for z in 0..half {
                for y in 0..half {
                    for x in 0..half {
                        next.data[(z * half + y) * half + x] = src.at(2 * x, 2 * y, 2 * z);
                    }
                }
            }
            base = next;
        }
        let index = VertexIndex::new(mesh, &surf.vertices, |p| {
            let q = [0, 1, 2].map(|k| ((p[k] as f64) - surf.centroid[k]) / surf.extent);
            q.map(|c| c as f32)
        });
        let pts: Vec<[f32; 3]> = points.iter().map(|p| p.0.map(|c| c as f32)).collect();
        // On the surface: the nearest vertex within √3·max(σ, 1 voxel) (a blob of
        // scale σ has its extremum about σ√3 inside or outside the boundary).
        let mut vertices: Vec<u32> = index
            .nearest_each(&pts)
            .into_iter()
            .zip(&points)
            .filter_map(|(v, &(p, sg))| {
                let v = v?;
                let d2 = crate::geom::dist2(surf.pos[v as usize], p);
                (d2.sqrt() <= 3f64.sqrt() * sg.max(h)).then_some(v)
            })
            .collect();
        vertices.sort_unstable();
        vertices.dedup();
        let params = serde_json::json!({
            "resolution": o.resolution,
            "octaves": o.octaves,
            "scales_per_octave": o.scales_per_octave,
            "sigma0": o.sigma0,
            "contrast": o.contrast,
            "solid": closed,
            "voxel": h * surf.extent,
            "extrema": points.len(),
        });
        let mut d = Detection::with_vertices("3ds", params, mesh, vertices);
        d.seconds = start.elapsed().as_secs_f64();
        d.stages = vec![
            ("voxels".to_string(), t_vox),
            ("scale space".to_string(), d.seconds - t_vox),
        ];
        Ok(d)
    }
}
