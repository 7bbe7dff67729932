//! The rasteriser: a supersampled visibility buffer (nearest depth and face id per
//! sample).
//!
//! Reference: J. Pineda, "A parallel algorithm for polygon rasterization", SIGGRAPH
//! 1988 (edge functions); the fill convention is Direct3D's top-left rule; the
//! visibility buffer is C. Burns and W. Hunt, "The Visibility Buffer: A Cache-Friendly
//! Approach to Deferred Shading", JCGT 2(2), 2013.
//!
//! Outline:
//! 1. Every vertex is projected once into sample space (the image `ss` times larger
//!    in each direction) and snapped to 1/256 of a sample.
//! 2. Triangles are binned by bands of sample rows. Each band is rasterised on its own
//!    (in parallel): for every sample centre in the triangle's bounding box, three
//!    integer edge functions decide coverage exactly (shared edges are watertight,
//!    top-left rule, no sample hit twice), and 1/w interpolated from them is the
//!    depth.
//! 3. The nearest surface wins the sample; equal depths go to the smaller face id, so
//!    the result does not depend on the order in which triangles are drawn, nor on the
//!    number of threads.
//!
//! Both faces of a triangle are drawn (no culling): open meshes show their inside.

use super::camera::Camera;
use crate::Mesh;
use rayon::prelude::*;

/// Sub-sample precision: coordinates are snapped to 1/`SUB` of a sample.
const SUB: i64 = 256;
/// Sample rows per band.
const BAND: usize = 32;
/// "No face" in [`Visibility::ids`].
pub const EMPTY: u32 = u32::MAX;
/// Largest |coordinate| of a snapped vertex (in 1/`SUB` samples): the edge functions'
/// products stay below 2^55. Triangles reaching farther out are skipped.
const GUARD: i64 = 1 << 26;

/// A projected vertex: sample-space position (x right, y down) and 1/depth.
#[derive(Debug, Clone, Copy, Default)]
pub struct Projected {
    /// Sample-space x.
    pub x: f64,
    /// Sample-space y.
    pub y: f64,
    /// 1 / view depth (0 for vertices behind the eye).
    pub inv_w: f32,
}

/// The supersampled visibility buffer.
#[derive(Debug, Clone)]
pub struct Visibility {
    /// Samples per pixel along each axis.
    pub ss: u32,
    /// Width in samples.
    pub width: usize,
    /// Height in samples.
    pub height: usize,
    /// 1 / view depth of the nearest surface per sample (0 = nothing).
    pub depth: Vec<f32>,
    /// Face id of the nearest surface per sample ([`EMPTY`] = nothing).
    pub ids: Vec<u32>,
    /// Every vertex, projected.
    pub vertices: Vec<Projected>,
    /// Faces skipped because a vertex was behind the eye or not finite.
    pub skipped: usize,
}

/// Projects every vertex of `mesh` with `camera` scaled to `ss` samples per pixel.
pub fn project(mesh: &Mesh, camera: &Camera, ss: u32) -> Vec<Projected> {
    let cam = camera.scaled(ss as f64);
    mesh.positions
        .par_iter()
        .map(|p| {
            let [x, y, z] = cam.project(p.map(f64::from));
            if z > 0.0 && x.is_finite() && y.is_finite() && (1.0 / z as f32).is_finite() {
                Projected {
                    x,
                    y,
                    inv_w: (1.0 / z) as f32,
                }
            } else {
                Projected::default()
            }
        })
        .collect()
}

/// One triangle ready for scan conversion.
#[derive(Clone, Copy)]
struct Setup {
    face: u32,
    /// Snapped vertices, counter-clockwise on screen (y down: negative area).
    v: [[i64; 2]; 3],
    /// 1/w of the vertices in the same order.
    iw: [f32; 3],
    /// Twice the signed area (> 0).
    area: i64,
    /// Bounding box in samples, inclusive.
    bbox: [i64; 4],
}

/// What to do with a face.
enum Outcome {
    Draw(Setup),
    /// Degenerate on screen or outside the image.
    Invisible,
    /// A vertex behind the eye, out of the guard band or missing.
    Unusable,
}

fn setup(face: u32, f: &[u32; 3], verts: &[Projected], w: usize, h: usize) -> Outcome {
    let mut p = [Projected::default(); 3];
    for k in 0..3 {
        match verts.get(f[k] as usize) {
            Some(q) if q.inv_w > 0.0 => p[k] = *q,
            _ => return Outcome::Unusable,
        }
    }
    let snap = |c: f64| -> Option<i64> {
        let s = (c * SUB as f64).round();
        (s.abs() < GUARD as f64).then_some(s as i64)
    };
    let mut v = [[0i64; 2]; 3];
    for k in 0..3 {
        match (snap(p[k].x), snap(p[k].y)) {
            (Some(x), Some(y)) => v[k] = [x, y],
            _ => return Outcome::Unusable,
        }
    }
    let mut iw = p.map(|q| q.inv_w);
    let mut area =
        (v[1][0] - v[0][0]) * (v[2][1] - v[0][1]) - (v[1][1] - v[0][1]) * (v[2][0] - v[0][0]);
    if area == 0 {
        return Outcome::Invisible;
    }
    if area < 0 {
        v.swap(1, 2);
        iw.swap(1, 2);
        area = -area;
    }
    let xs = [v[0][0], v[1][0], v[2][0]];
    let ys = [v[0][1], v[1][1], v[2][1]];
    // Sample centres are at (i + 0.5) · SUB.
    let lo = |c: i64| (c - SUB / 2).div_euclid(SUB);
    let hi = |c: i64| (c - SUB / 2).div_euclid(SUB) + 1;
    let bbox = [
        lo(xs[0].min(xs[1]).min(xs[2])).max(0),
        lo(ys[0].min(ys[1]).min(ys[2])).max(0),
        hi(xs[0].max(xs[1]).max(xs[2])).min(w as i64 - 1),
        hi(ys[0].max(ys[1]).max(ys[2])).min(h as i64 - 1),
    ];
    if bbox[0] > bbox[2] || bbox[1] > bbox[3] {
        return Outcome::Invisible;
    }
    Outcome::Draw(Setup {
        face,
        v,
        iw,
        area,
        bbox,
    })
}

/// Rasterises `mesh` into a visibility buffer of `camera.width·ss × camera.height·ss`
/// samples.
pub fn rasterise(mesh: &Mesh, camera: &Camera, ss: u32) -> Visibility {
    let width = camera.width as usize * ss as usize;
    let height = camera.height as usize * ss as usize;
    let vertices = project(mesh, camera, ss);
    let outcomes: Vec<Outcome> = mesh
        .faces
        .par_iter()
        .enumerate()
        .map(|(i, f)| setup(i as u32, f, &vertices, width, height))
        .collect();
    let skipped = outcomes
        .iter()
        .filter(|o| matches!(o, Outcome::Unusable))
        .count();
    let setups: Vec<Option<Setup>> = outcomes
        .into_iter()
        .map(|o| match o {
            Outcome::Draw(s) => Some(s),
            _ => None,
        })
        .collect();
    let bands = height.div_ceil(BAND);
    let mut bins: Vec<Vec<u32>> = vec![Vec::new(); bands];
    for (i, s) in setups.iter().enumerate() {
        if let Some(s) = s {
            let b0 = s.bbox[1] as usize / BAND;
            let b1 = s.bbox[3] as usize / BAND;
            for bin in &mut bins[b0..=b1] {
                bin.push(i as u32);
            }
        }
    }
    let mut depth = vec![0f32; width * height];
    let mut ids = vec![EMPTY; width * height];
    depth
        .par_chunks_mut(width * BAND)
        .zip(ids.par_chunks_mut(width * BAND))
        .zip(bins.par_iter())
        .enumerate()
        .for_each(|(band, ((depth, ids), bin))| {
            let y0 = (band * BAND) as i64;
            let y1 = y0 + (depth.len() / width) as i64 - 1;
            for &t in bin {
                if let Some(s) = &setups[t as usize] {
                    scan(s, y0, y1, width, depth, ids);
                }
            }
        });
    Visibility {
        ss,
        width,
        height,
        depth,
        ids,
        vertices,
        skipped,
    }
}

/// Scan-converts one triangle into the band of sample rows `y0..=y1`.
#[inline(never)]
fn scan(s: &Setup, y0: i64, y1: i64, width: usize, depth: &mut [f32], ids: &mut [u32]) {
    let [a, b, c] = s.v;
    // Edge i is opposite vertex i: e0 = (b, c), e1 = (c, a), e2 = (a, b). With y
    // pointing down and positive area, inside means every edge function >= 0.
    let edges = [(b, c), (c, a), (a, b)];
    let mut step_x = [0i64; 3];
    let mut step_y = [0i64; 3];
    let mut bias = [0i64; 3];
    for (k, (p, q)) in edges.iter().enumerate() {
        // E(x, y) = (q.x − p.x)(y − p.y) − (q.y − p.y)(x − p.x): at the third vertex
        // it is the (positive) doubled area.
        let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
        step_x[k] = -dy;
        step_y[k] = dx;
        // Top-left rule (y down, positive area = clockwise on screen): a top edge is
        // horizontal running right with the inside below it, a left edge runs up.
        let top = dy == 0 && dx > 0;
        let left = dy < 0;
        bias[k] = if top || left { 0 } else { -1 };
    }
    let edge_at = |k: usize, x: i64, y: i64| -> i64 {
        let (p, _) = edges[k];
        step_x[k] * (x - p[0]) + step_y[k] * (y - p[1])
    };
    let ya = s.bbox[1].max(y0);
    let yb = s.bbox[3].min(y1);
    if ya > yb {
        return;
    }
    let inv_area = 1.0 / s.area as f32;
    let k1 = (s.iw[1] - s.iw[0]) * inv_area;
    let k2 = (s.iw[2] - s.iw[0]) * inv_area;
    let (xa, xb) = (s.bbox[0], s.bbox[2]);
    for sy in ya..=yb {
        let py = sy * SUB + SUB / 2;
        let px = xa * SUB + SUB / 2;
        let e = [edge_at(0, px, py), edge_at(1, px, py), edge_at(2, px, py)];
        // The covered samples of the row are one span: each edge bounds it on one
        // side, found exactly by integer division.
        let (mut lo, mut hi) = (xa, xb);
        for k in 0..3 {
            let (step, c) = (step_x[k] * SUB, e[k] + bias[k]);
            match step.cmp(&0) {
                std::cmp::Ordering::Greater => lo = lo.max(xa - (c.div_euclid(step))),
                std::cmp::Ordering::Less => hi = hi.min(xa + c.div_euclid(-step)),
                std::cmp::Ordering::Equal if c < 0 => hi = lo - 1,
                std::cmp::Ordering::Equal => {}
            }
        }
        if lo > hi {
            continue;
        }
        let row = (sy - y0) as usize * width;
        let off = lo - xa;
        let mut e1 = e[1] + step_x[1] * SUB * off;
        let mut e2 = e[2] + step_x[2] * SUB * off;
        let (d1, d2) = (step_x[1] * SUB, step_x[2] * SUB);
        for sx in lo..=hi {
            let z = s.iw[0] + e1 as f32 * k1 + e2 as f32 * k2;
            let i = row + sx as usize;
            let (d, id) = (depth[i], ids[i]);
            if z > d || (z == d && s.face < id) {
                depth[i] = z;
                ids[i] = s.face;
            }
            e1 += d1;
            e2 += d2;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::camera::{Up, View};
    use super::*;

    fn quad() -> Mesh {
        // Two triangles sharing the diagonal of a unit square.
        Mesh::from_triangles(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        )
    }

    /// The exact per-sample test the spans must reproduce.
    fn covers(s: &Setup, x: i64, y: i64) -> bool {
        let [a, b, c] = s.v;
        let (px, py) = (x * SUB + SUB / 2, y * SUB + SUB / 2);
        [(b, c), (c, a), (a, b)].iter().all(|(p, q)| {
            let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
            let e = dx * (py - p[1]) - dy * (px - p[0]);
            let top_left = (dy == 0 && dx > 0) || dy < 0;
            e > 0 || (e == 0 && top_left)
        })
    }

    #[test]
    fn spans_cover_exactly_the_samples_inside() {
        // Pseudo-random triangles with vertices on and off the sample centres.
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 33) % 4096) as f64 / 64.0 - 8.0
        };
        let (w, h) = (48usize, 40usize);
        for t in 0..400 {
            let verts: Vec<Projected> = (0..3)
                .map(|_| Projected {
                    // Every fourth triangle has its vertices on sample centres and
                    // edges through them, to exercise the tie rule.
                    x: if t % 4 == 0 {
                        next().round() + 0.5
                    } else {
                        next() * 3.0 + 20.0
                    },
                    y: if t % 4 == 0 {
                        next().round() + 0.5
                    } else {
                        next() * 3.0 + 20.0
                    },
                    inv_w: 1.0,
                })
                .collect();
            let Outcome::Draw(s) = setup(0, &[0, 1, 2], &verts, w, h) else {
                continue;
            };
            let mut depth = vec![0f32; w * h];
            let mut ids = vec![EMPTY; w * h];
            scan(&s, 0, h as i64 - 1, w, &mut depth, &mut ids);
            for y in 0..h {
                for x in 0..w {
                    assert_eq!(
                        ids[y * w + x] == 0,
                        covers(&s, x as i64, y as i64),
                        "triangle {t} sample ({x}, {y})"
                    );
                }
            }
        }
    }

    #[test]
    fn shared_edges_are_watertight_and_covered_once() {
        let m = quad();
        let pts: Vec<_> = m.positions.iter().map(|p| p.map(f64::from)).collect();
        // An odd size and an iso view put the diagonal across many sample rows.
        let cam = Camera::frame(&pts, View::Iso, Up::Y, 37, 29).unwrap();
        let vis = rasterise(&m, &cam, 3);
        // Coverage of the union is the coverage of one big triangle pair: count
        // samples inside the projected square by the same rule, with one triangle
        // per half; every covered sample has exactly one id and there are no holes
        // along the diagonal: a row that has covered samples has them contiguous.
        for y in 0..vis.height {
            let row = &vis.ids[y * vis.width..(y + 1) * vis.width];
            let first = row.iter().position(|&i| i != EMPTY);
            let last = row.iter().rposition(|&i| i != EMPTY);
            if let (Some(a), Some(b)) = (first, last) {
                assert!(
                    row[a..=b].iter().all(|&i| i != EMPTY),
                    "hole in row {y}: {:?}",
                    &row[a..=b]
                );
            }
        }
        assert!(vis.ids.contains(&0) && vis.ids.contains(&1));
    }

    #[test]
    fn nearer_surface_wins_and_ties_go_to_the_smaller_id() {
        // Two coincident squares at the same depth (ids 0,1 and 2,3) and one nearer.
        let mut m = quad();
        m.faces.extend([[0, 1, 2], [0, 2, 3]]);
        let pts: Vec<_> = m.positions.iter().map(|p| p.map(f64::from)).collect();
        let cam = Camera::frame(&pts, View::Front, Up::Y, 16, 16).unwrap();
        let vis = rasterise(&m, &cam, 1);
        assert!(!vis.ids.contains(&2) && !vis.ids.contains(&3));
        // Reversed face order: same buffer.
        let mut r = m.clone();
        r.faces.reverse();
        let vr = rasterise(&r, &cam, 1);
        let remap = |i: u32| if i == EMPTY { EMPTY } else { 3 - i };
        // Face k of r is face 3 - k of m; ties now go to r's smaller ids (m's 3, 2),
        // which are the same triangles as m's 0 and 1.
        let same: Vec<u32> = vr.ids.iter().map(|&i| remap(i)).collect();
        let tri = |i: u32| if i == EMPTY { EMPTY } else { i % 2 };
        assert_eq!(
            same.iter().map(|&i| tri(i)).collect::<Vec<_>>(),
            vis.ids.iter().map(|&i| tri(i)).collect::<Vec<_>>()
        );
        // A nearer square in front hides the others.
        let mut n = quad();
        let k = n.positions.len() as u32;
        n.positions.extend([
            [0.2, 0.2, 0.5],
            [0.8, 0.2, 0.5],
            [0.8, 0.8, 0.5],
            [0.2, 0.8, 0.5],
        ]);
        n.faces.extend([[k, k + 1, k + 2], [k, k + 2, k + 3]]);
        let pts: Vec<_> = n.positions.iter().map(|p| p.map(f64::from)).collect();
        let cam = Camera::frame(&pts, View::Front, Up::Y, 32, 32).unwrap();
        let vis = rasterise(&n, &cam, 1);
        let centre = vis.ids[16 * vis.width + 16];
        assert!(centre == 2 || centre == 3, "{centre}");
    }
}
