//! Attribute-aware simplification benchmark: interpolated attributes vs attribute
//! quadrics vs meshoptimizer's attribute-aware simplifiers, same meshes, targets, run.
//!
//! `cargo run --release --example attr_bench -- [--reps N] [--meshes a,b,...]
//!  [--files x.obj,...] [--samples N] [--weights N,UV] [--peers interp,attr,...]
//!  [--no-eval]`
//!
//! For each mesh with UVs and/or normals in /work/shared/meshes (skipped when absent),
//! or each of `--files` instead, and each target (10 %, 1 %, 1500 faces), interleaved
//! and repeated (median time):
//! - `interp`: densify with attribute weights 0 (geometry-only costs, attributes
//!   interpolated along the collapsed edge);
//! - `attr`: densify with attribute quadrics (weights from `--weights`, default the
//!   library defaults);
//! - `attr_1p`: the same in one piece (no parallel blocks; the same as `attr` below
//!   twice the block size);
//! - `mo_attr`: meshopt `simplify_with_attributes_and_locks` (vertices stay put);
//! - `mo_upd`: meshopt `simplify_with_update` with the same attributes (optimal
//!   positions and attributes).
//!
//! meshopt gets the weights converted to its units (attributes against positions
//! scaled by the largest bounding-box side): `w · diagonal / extent` for normals and
//! `w · diagonal / (extent · uv extent)` for UVs, so both metrics price an attribute
//! change the same.
//!
//! Measures: forward Metro mean (original → simplified, % of the bounding-box
//! diagonal) and two attribute errors from `--samples` area-uniform points on the
//! original (fixed seed): each point's attributes (barycentric interpolation) are
//! compared with the simplified mesh's attributes at the closest point *of the same
//! chart*. A chart is a connected set of render vertices (faces join their corners),
//! so the search never crosses a UV or normal seam and lands on the other side's
//! unrelated values; the simplified faces inherit the chart of their corners' input
//! vertices. UV error = |Δuv| / UV extent (larger side of the UV box), in %; normal
//! error = angle between the (renormalised) normals, in degrees. Means over samples.

use densify::geom::{dot, sub};
use densify::mesh::io;
use densify::metro::{closest_point_on_triangle, Bvh, MetroOptions, Reference, Scratch};
use densify::simplify::{
    simplify, Partition, SimplifyOptions, DEFAULT_NORMAL_WEIGHT, DEFAULT_UV_WEIGHT,
};
use densify::Mesh;
use meshopt::{SimplifyOptions as MoOpts, VertexDataAdapter};
use std::path::Path;
use std::time::Instant;

const MESHES: &[&str] = &[
    "spot.obj",
    "maze.obj",
    "bunny10k_textured.obj",
    "punctured-torus.obj",
    "bunny_oded.obj",
    "horse.ply",
];

type V3 = [f64; 3];

/// SplitMix64.
struct Rng(u64);
impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        parent[x as usize] = parent[parent[x as usize] as usize];
        x = parent[x as usize];
    }
    x
}

/// Chart of every render vertex: components of the render-vertex graph.
fn charts(m: &Mesh) -> Vec<u32> {
    let mut parent: Vec<u32> = (0..m.positions.len() as u32).collect();
    for f in &m.faces {
        let a = find(&mut parent, f[0]);
        for &v in &f[1..] {
            let b = find(&mut parent, v);
            if a != b {
                let (lo, hi) = (a.min(b), a.max(b));
                parent[hi as usize] = lo;
            }
        }
    }
    (0..m.positions.len() as u32)
        .map(|v| find(&mut parent, v))
        .collect()
}

fn pos(m: &Mesh, v: u32) -> V3 {
    m.positions[v as usize].map(|c| c as f64)
}

/// Barycentric coordinates of `q` (on or near the triangle's plane).
fn bary(q: V3, a: V3, b: V3, c: V3) -> [f64; 3] {
    let (e1, e2, d) = (sub(b, a), sub(c, a), sub(q, a));
    let (a11, a12, a22) = (dot(e1, e1), dot(e1, e2), dot(e2, e2));
    let det = a11 * a22 - a12 * a12;
    if det.is_nan() || det <= 1e-300 {
        return [1.0 / 3.0; 3];
    }
    let (d1, d2) = (dot(d, e1), dot(d, e2));
    let s = (a22 * d1 - a12 * d2) / det;
    let t = (a11 * d2 - a12 * d1) / det;
    [1.0 - s - t, s, t]
}

fn interp_uv(m: &Mesh, f: [u32; 3], w: [f64; 3]) -> Option<[f64; 2]> {
    let uv = m.uvs.as_ref()?;
    Some(std::array::from_fn(|k| {
        (0..3).map(|i| w[i] * uv[f[i] as usize][k] as f64).sum()
    }))
}

fn interp_normal(m: &Mesh, f: [u32; 3], w: [f64; 3]) -> Option<V3> {
    let n = m.normals.as_ref()?;
    let v: V3 = std::array::from_fn(|k| (0..3).map(|i| w[i] * n[f[i] as usize][k] as f64).sum());
    let l = dot(v, v).sqrt();
    (l > 0.0).then(|| v.map(|c| c / l))
}

struct Sample {
    p: V3,
    chart: u32,
    uv: Option<[f64; 2]>,
    n: Option<V3>,
}

/// The original with its chart ids and attribute samples.
struct AttrRef {
    chart: Vec<u32>,
    samples: Vec<Sample>,
    uv_ext: f64,
}

impl AttrRef {
    fn new(m: &Mesh, count: usize) -> AttrRef {
        let chart = charts(m);
        let mut acc = Vec::with_capacity(m.faces.len());
        let mut total = 0.0;
        for f in &m.faces {
            total += m.face_area(f);
            acc.push(total);
        }
        let mut rng = Rng(0x000a_772b);
        let samples = (0..count)
            .map(|_| {
                let x = rng.unit() * total;
                let fi = acc.partition_point(|&a| a < x).min(m.faces.len() - 1);
                let f = m.faces[fi];
                let (r1, r2) = (rng.unit().sqrt(), rng.unit());
                let w = [1.0 - r1, r1 * (1.0 - r2), r1 * r2];
                let [a, b, c] = f.map(|v| pos(m, v));
                let p = std::array::from_fn(|k| w[0] * a[k] + w[1] * b[k] + w[2] * c[k]);
                Sample {
                    p,
                    chart: chart[f[0] as usize],
                    uv: interp_uv(m, f, w),
                    n: interp_normal(m, f, w),
                }
            })
            .collect();
        let mut uv_ext = 0.0;
        if let Some(uv) = &m.uvs {
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for f in &m.faces {
                for &v in f {
                    for k in 0..2 {
                        lo[k] = lo[k].min(uv[v as usize][k] as f64);
                        hi[k] = hi[k].max(uv[v as usize][k] as f64);
                    }
                }
            }
            uv_ext = (hi[0] - lo[0]).max(hi[1] - lo[1]);
        }
        AttrRef {
            chart,
            samples,
            uv_ext,
        }
    }

    /// (mean UV error in % of the UV extent, mean normal angle in degrees) of `out`,
    /// whose vertex `i` is input render vertex `origin[i]`.
    fn errors(&self, out: &Mesh, origin: &[u32]) -> (Option<f64>, Option<f64>) {
        let mut by_chart: std::collections::BTreeMap<u32, Vec<u32>> = Default::default();
        for (fi, f) in out.faces.iter().enumerate() {
            by_chart
                .entry(self.chart[origin[f[0] as usize] as usize])
                .or_default()
                .push(fi as u32);
        }
        let tris = |faces: &[u32]| -> Vec<[V3; 3]> {
            faces
                .iter()
                .map(|&fi| out.faces[fi as usize].map(|v| pos(out, v)))
                .collect()
        };
        let all: Vec<u32> = (0..out.faces.len() as u32).collect();
        let global = (Bvh::new(&tris(&all)), all);
        let trees: std::collections::BTreeMap<u32, (Bvh, Vec<u32>)> = by_chart
            .into_iter()
            .map(|(c, faces)| (c, (Bvh::new(&tris(&faces)), faces)))
            .collect();
        let mut scratch = Scratch::default();
        let (mut uv_sum, mut n_sum, mut nuv, mut nn) = (0.0, 0.0, 0usize, 0usize);
        for s in &self.samples {
            let (tree, faces) = trees.get(&s.chart).unwrap_or(&global);
            let Some(hit) = tree.closest(s.p, None, &mut scratch) else {
                continue;
            };
            let f = out.faces[faces[hit.face as usize] as usize];
            let [a, b, c] = f.map(|v| pos(out, v));
            let (q, _) = closest_point_on_triangle(s.p, a, b, c);
            let w = bary(q, a, b, c);
            if let (Some(u0), Some(u1)) = (s.uv, interp_uv(out, f, w)) {
                let d = [u1[0] - u0[0], u1[1] - u0[1]];
                uv_sum += (d[0] * d[0] + d[1] * d[1]).sqrt() / self.uv_ext;
                nuv += 1;
            }
            if let (Some(n0), Some(n1)) = (s.n, interp_normal(out, f, w)) {
                n_sum += dot(n0, n1).clamp(-1.0, 1.0).acos().to_degrees();
                nn += 1;
            }
        }
        (
            (nuv > 0).then(|| 100.0 * uv_sum / nuv as f64),
            (nn > 0).then(|| n_sum / nn as f64),
        )
    }
}

/// Per-vertex [nx, ny, nz, u, v] (zeros for a missing attribute).
fn attribute_array(m: &Mesh) -> Vec<f32> {
    let mut a = vec![0f32; 5 * m.positions.len()];
    for v in 0..m.positions.len() {
        if let Some(n) = &m.normals {
            a[5 * v..5 * v + 3].copy_from_slice(&n[v]);
        }
        if let Some(uv) = &m.uvs {
            a[5 * v + 3..5 * v + 5].copy_from_slice(&uv[v]);
        }
    }
    a
}

fn with_faces(m: &Mesh, idx: &[u32]) -> Mesh {
    Mesh {
        faces: idx.chunks(3).map(|c| [c[0], c[1], c[2]]).collect(),
        face_groups: None,
        ..m.clone()
    }
}

fn mo_attr(m: &Mesh, target: usize, weights: &[f32; 5]) -> Mesh {
    let idx: Vec<u32> = m.faces.iter().flatten().copied().collect();
    let adapter = VertexDataAdapter::new(meshopt::typed_to_bytes(&m.positions), 12, 0).unwrap();
    let attrs = attribute_array(m);
    let lock = vec![false; m.positions.len()];
    let out = meshopt::simplify_with_attributes_and_locks(
        &idx,
        &adapter,
        &attrs,
        weights,
        20,
        &lock,
        target * 3,
        1.0,
        MoOpts::empty(),
        None,
    );
    with_faces(m, &out)
}

fn mo_update(m: &Mesh, target: usize, weights: &[f32; 5]) -> Mesh {
    let mut idx: Vec<u32> = m.faces.iter().flatten().copied().collect();
    let mut p = m.positions.clone();
    let mut attrs = attribute_array(m);
    let n = meshopt::simplify_with_update(
        &mut idx,
        &mut p,
        &mut attrs,
        weights,
        20,
        None,
        target * 3,
        1.0,
        MoOpts::empty(),
        None,
    );
    let mut out = with_faces(m, &idx[..n]);
    out.positions = p;
    if let Some(nr) = &mut out.normals {
        for (v, x) in nr.iter_mut().enumerate() {
            *x = [attrs[5 * v], attrs[5 * v + 1], attrs[5 * v + 2]];
        }
    }
    if let Some(uv) = &mut out.uvs {
        for (v, x) in uv.iter_mut().enumerate() {
            *x = [attrs[5 * v + 3], attrs[5 * v + 4]];
        }
    }
    out
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn fmt(x: Option<f64>, digits: usize) -> String {
    x.map_or("–".into(), |x| format!("{x:.digits$}"))
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let reps: usize = value("--reps").and_then(|s| s.parse().ok()).unwrap_or(3);
    let nsamples: usize = value("--samples")
        .and_then(|s| s.parse().ok())
        .unwrap_or(200_000);
    let only: Option<Vec<String>> =
        value("--meshes").map(|s| s.split(',').map(str::to_string).collect());
    let (wn, wuv) = value("--weights")
        .and_then(|s| {
            let (a, b) = s.split_once(',')?;
            Some((a.parse().ok()?, b.parse().ok()?))
        })
        .unwrap_or((DEFAULT_NORMAL_WEIGHT, DEFAULT_UV_WEIGHT));
    let peers_wanted: Option<Vec<String>> =
        value("--peers").map(|s| s.split(',').map(str::to_string).collect());
    let eval = !args.iter().any(|a| a == "--no-eval");
    let dir = Path::new("/work/shared/meshes");
    let files: Vec<std::path::PathBuf> = match value("--files") {
        Some(list) => list.split(',').map(Into::into).collect(),
        None => MESHES.iter().map(|f| dir.join(f)).collect(),
    };
    let metro_opts = MetroOptions {
        samples: Some(300_000),
        ..MetroOptions::default()
    };
    println!("weights: normal {wn}, uv {wuv}; {nsamples} attribute samples");
    println!("| mesh | target | peer | faces | ms (median of {reps}) | fwd mean (% diag) | UV err (% UV extent) | normal err (°) |");
    println!("|---|---|---|---|---|---|---|---|");
    for path in &files {
        let file = path.file_name().unwrap_or_default().to_string_lossy();
        if only
            .as_ref()
            .is_some_and(|o| !o.iter().any(|x| file.starts_with(x.as_str())))
        {
            continue;
        }
        if !path.exists() {
            eprintln!("skipping {file}: not found");
            continue;
        }
        let m = io::read(path).unwrap();
        let reference = Reference::new(&m).unwrap();
        let aref = AttrRef::new(&m, nsamples);
        let diag = m.bbox_diagonal();
        let (lo, hi) = m.bbox().unwrap();
        let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0f32, f32::max) as f64;
        let mo_w = [
            if m.normals.is_some() {
                wn * diag / extent
            } else {
                0.0
            },
            if m.normals.is_some() {
                wn * diag / extent
            } else {
                0.0
            },
            if m.normals.is_some() {
                wn * diag / extent
            } else {
                0.0
            },
            if m.uvs.is_some() {
                wuv * diag / (extent * aref.uv_ext)
            } else {
                0.0
            },
            if m.uvs.is_some() {
                wuv * diag / (extent * aref.uv_ext)
            } else {
                0.0
            },
        ]
        .map(|w| w as f32);
        let nf = m.faces.len();
        for (label, target) in [("10 %", nf / 10), ("1 %", nf / 100), ("1500", 1500.min(nf))] {
            let peers = ["interp", "attr", "attr_1p", "mo_attr", "mo_upd"];
            let mut times = vec![Vec::new(); peers.len()];
            let mut outs: Vec<Option<(Mesh, Vec<u32>)>> = vec![None; peers.len()];
            for _ in 0..reps {
                for (k, times) in times.iter_mut().enumerate() {
                    if peers_wanted
                        .as_ref()
                        .is_some_and(|p| !p.iter().any(|x| x == peers[k]))
                    {
                        continue;
                    }
                    let t = Instant::now();
                    let o = match k {
                        0..=2 => {
                            let w = if k == 0 { (0.0, 0.0) } else { (wn, wuv) };
                            let mut opts = SimplifyOptions::default()
                                .faces(target)
                                .attribute_weights(w.0, w.1);
                            if k == 2 {
                                opts.partition = Partition::OFF;
                            }
                            let s = simplify(&m, &[], &opts).unwrap();
                            (s.mesh, s.vertex_origin)
                        }
                        3 => {
                            let o = mo_attr(&m, target, &mo_w);
                            (o, (0..m.positions.len() as u32).collect())
                        }
                        _ => {
                            let o = mo_update(&m, target, &mo_w);
                            (o, (0..m.positions.len() as u32).collect())
                        }
                    };
                    times.push(t.elapsed().as_secs_f64() * 1e3);
                    outs[k] = Some(o);
                }
            }
            for (k, peer) in peers.into_iter().enumerate() {
                let Some((out, origin)) = outs[k].take() else {
                    continue;
                };
                let (mean, (uv, n)) = if eval {
                    let r = reference.compare(&out, &metro_opts).unwrap();
                    (r.relative.forward.mean * 100.0, aref.errors(&out, &origin))
                } else {
                    (f64::NAN, (None, None))
                };
                println!(
                    "| {file} | {label} ({target}) | {peer} | {} | {:.1} | {:.4} | {} | {} |",
                    out.faces.len(),
                    median(&mut times[k]),
                    mean,
                    fmt(uv, 3),
                    fmt(n, 2)
                );
            }
        }
    }
}
