//! Generated test meshes (no files needed), and scratch folders for written files.
#![allow(dead_code)]

use densify::Mesh;
use std::path::{Path, PathBuf};

/// The variable naming a folder in which [`scratch`] folders are made and kept. The
/// test command sets it and then runs the Khronos glTF-Validator on every glTF file the
/// tests wrote there.
pub const KEEP_OUTPUTS: &str = "DENSIFY_TEST_OUTPUTS";

/// A fresh, empty folder for a test's files, named by `tag` (unique per test binary):
/// under `$DENSIFY_TEST_OUTPUTS` when that is set, else under the temporary folder.
pub fn scratch(tag: &str) -> PathBuf {
    let exe = std::env::current_exe().ok();
    let binary = exe
        .as_deref()
        .and_then(Path::file_stem)
        .map_or("test".into(), |s| s.to_string_lossy().into_owned());
    let d = match std::env::var_os(KEEP_OUTPUTS) {
        Some(root) => PathBuf::from(root).join(format!("{binary}-{tag}")),
        None => std::env::temp_dir().join(format!("densify-{binary}-{tag}-{}", std::process::id())),
    };
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Removes a [`scratch`] folder, unless outputs are kept for checking.
pub fn finish(dir: &Path) {
    if std::env::var_os(KEEP_OUTPUTS).is_none() {
        std::fs::remove_dir_all(dir).unwrap();
    }
}

/// An n×n quad grid on [0,1]² in the plane z = h(x, y), split into 2n² triangles.
pub fn grid(n: usize, h: impl Fn(f32, f32) -> f32) -> Mesh {
    let mut p = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (i as f32 / n as f32, j as f32 / n as f32);
            p.push([x, y, h(x, y)]);
        }
    }
    let mut f = Vec::new();
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    for j in 0..n {
        for i in 0..n {
            f.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            f.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    Mesh::from_triangles(p, f)
}

/// Axis-aligned unit cube [0,1]³, each side an n×n grid, welded, outward facing.
pub fn cube(n: usize) -> Mesh {
    let mut p: Vec<[f32; 3]> = Vec::new();
    let mut f = Vec::new();
    let mut index = std::collections::BTreeMap::new();
    let mut vid = |q: [u32; 3], p: &mut Vec<[f32; 3]>| -> u32 {
        *index.entry(q).or_insert_with(|| {
            p.push(q.map(|c| c as f32 / n as f32));
            (p.len() - 1) as u32
        })
    };
    // For each axis and side, parametrise the square by (s, t).
    for axis in 0..3 {
        for side in 0..2u32 {
            let (a1, a2) = ((axis + 1) % 3, (axis + 2) % 3);
            let at = |s: u32, t: u32| {
                let mut q = [0u32; 3];
                q[axis] = side * n as u32;
                q[a1] = s;
                q[a2] = t;
                q
            };
            for t in 0..n as u32 {
                for s in 0..n as u32 {
                    let c = [at(s, t), at(s + 1, t), at(s + 1, t + 1), at(s, t + 1)]
                        .map(|q| vid(q, &mut p));
                    // (a1, a2, axis) is right-handed, so s×t points along +axis.
                    if side == 1 {
                        f.push([c[0], c[1], c[2]]);
                        f.push([c[0], c[2], c[3]]);
                    } else {
                        f.push([c[0], c[2], c[1]]);
                        f.push([c[0], c[3], c[2]]);
                    }
                }
            }
        }
    }
    Mesh::from_triangles(p, f)
}

/// Torus with major radius 1, minor radius r, n×m quads, outward facing.
pub fn torus(n: usize, m: usize, r: f32) -> Mesh {
    let mut p = Vec::new();
    for i in 0..n {
        for j in 0..m {
            let (u, v) = (
                i as f32 / n as f32 * std::f32::consts::TAU,
                j as f32 / m as f32 * std::f32::consts::TAU,
            );
            p.push([
                (1.0 + r * v.cos()) * u.cos(),
                (1.0 + r * v.cos()) * u.sin(),
                r * v.sin(),
            ]);
        }
    }
    let id = |i: usize, j: usize| ((i % n) * m + (j % m)) as u32;
    let mut f = Vec::new();
    for i in 0..n {
        for j in 0..m {
            f.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            f.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    Mesh::from_triangles(p, f)
}

/// A small deterministic PRNG (SplitMix64) for frozen sets and perturbations.
pub struct Rng(pub u64);
impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The unit vector from the origin to every vertex: the exact normals of a sphere
/// about the origin.
pub fn radial_normals(m: &Mesh) -> Vec<[f32; 3]> {
    m.positions
        .iter()
        .map(|p| {
            let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
            p.map(|c| c / l)
        })
        .collect()
}

/// Unit icosphere with `k` subdivisions (20·4^k faces).
pub fn sphere(k: usize) -> Mesh {
    densify::mesh::shapes::icosphere(k as u32, 1.0)
}

/// Cuts a UV seam along the column x = ½ of an n×n [`grid`] (positions possibly
/// moved, but that column kept at x = ½): the faces right of it get copies of the seam
/// vertices (appended, welded to the originals), and the right half's chart is shifted
/// by 1 in u as a whole, so each side's UV field stays as `uvs` gave it. `uvs` has one
/// entry per grid vertex. Sets the mesh's UVs, weld table and file vertex count, and
/// returns for every grid vertex its seam copy (`u32::MAX` off the seam).
pub fn cut_uv_seam(m: &mut Mesh, n: usize, mut uvs: Vec<[f32; 2]>) -> Vec<u32> {
    let nv = m.positions.len();
    assert_eq!(uvs.len(), nv);
    let mut weld: Vec<u32> = (0..nv as u32).collect();
    let mut copy = vec![u32::MAX; nv];
    for j in 0..=n {
        let v = j * (n + 1) + n / 2;
        copy[v] = m.positions.len() as u32;
        m.positions.push(m.positions[v]);
        uvs.push([uvs[v][0] + 1.0, uvs[v][1]]);
        weld.push(v as u32);
    }
    for (uv, p) in uvs.iter_mut().zip(&m.positions[..nv]) {
        if p[0] > 0.5 {
            uv[0] += 1.0;
        }
    }
    for fi in 0..m.faces.len() {
        let f = m.faces[fi];
        let right = f.iter().map(|&v| m.positions[v as usize][0]).sum::<f32>() > 1.5;
        if right {
            m.faces[fi] = f.map(|v| {
                if copy[v as usize] != u32::MAX {
                    copy[v as usize]
                } else {
                    v
                }
            });
        }
    }
    m.uvs = Some(uvs);
    m.weld = weld;
    m.file_vertex_count = nv;
    copy
}
