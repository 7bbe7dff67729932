//! Generated meshes for tests, benchmarks and examples.
//!
//! `icosphere`: the regular icosahedron, each subdivision splitting every triangle into
//! four at its edge midpoints, then every vertex projected onto the sphere (in f64,
//! rounded to f32 once). Level k has 20·4^k faces and 10·4^k + 2 vertices; vertex
//! numbering is the 12 icosahedron corners, then midpoints in order of creation.
//!
//! `star`, `cube`, `creature`: shapes with known features for the detector tests (spike
//! tips, corners, extremities).
//!
//! `subdivide`: the same 1-to-4 midpoint split of any mesh (no projection), which keeps
//! the input vertices' indices (ground truth and frozen sets stay valid on the result).
//!
//! `box_uv_atlas`: texture coordinates by box projection, one chart per dominant axis
//! of the face normals, which splits every vertex on a chart border into render copies
//! (the seams a real texture atlas has).

use super::Mesh;

/// An icosphere of `level` subdivisions with its vertices on the sphere of `radius`
/// around the origin; faces wind counter-clockwise seen from outside.
pub fn icosphere(level: u32, radius: f64) -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<[f64; 3]> = vec![
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    let mut f: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..level {
        f = split_faces(&mut v, &f, |p, q| {
            [
                (p[0] + q[0]) / 2.0,
                (p[1] + q[1]) / 2.0,
                (p[2] + q[2]) / 2.0,
            ]
        });
    }
    let pos = v
        .iter()
        .map(|p| {
            let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
            [
                (p[0] / l * radius) as f32,
                (p[1] / l * radius) as f32,
                (p[2] / l * radius) as f32,
            ]
        })
        .collect();
    Mesh::from_triangles(pos, f)
}

/// A star: an icosphere of `level` subdivisions and radius 1 whose twelve icosahedron
/// corners (vertices 0..12) are pulled out into spikes of height `height`; vertices
/// within the angle `acos(1 − width)` of a corner rise with a smooth (squared) falloff.
/// The tips are vertices 0..12, at radius 1 + `height`.
pub fn star(level: u32, height: f64, width: f64) -> Mesh {
    let mut m = icosphere(level, 1.0);
    let dirs: Vec<[f64; 3]> = m.positions[..12]
        .iter()
        .map(|p| p.map(|c| c as f64))
        .collect();
    for p in &mut m.positions {
        let u = p.map(|c| c as f64);
        let l = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
        let u = u.map(|c| c / l);
        let mut r = 1.0f64;
        for d in &dirs {
            let c = u[0] * d[0] + u[1] * d[1] + u[2] * d[2];
            let t = ((c - (1.0 - width)) / width).max(0.0);
            r = r.max(1.0 + height * t * t);
        }
        *p = u.map(|c| (c * r) as f32);
    }
    m
}

/// The surface of the cube [−1, 1]³ with `n` × `n` squares (two triangles each, the
/// diagonals radiating from each side's centre) per side, welded along the cube's
/// edges, faces counter-clockwise seen from outside.
/// The corners are the vertices 0..8, corner i at ((i & 1) ? 1 : −1, (i & 2) ? 1 : −1,
/// (i & 4) ? 1 : −1).
pub fn cube(n: u32) -> Mesh {
    use std::collections::HashMap;
    let n = n.max(1) as i64;
    let mut index: HashMap<[i64; 3], u32> = HashMap::new();
    let mut pos: Vec<[f32; 3]> = Vec::new();
    let mut id = |q: [i64; 3], pos: &mut Vec<[f32; 3]>| -> u32 {
        *index.entry(q).or_insert_with(|| {
            pos.push(q.map(|c| (2.0 * c as f64 / n as f64 - 1.0) as f32));
            (pos.len() - 1) as u32
        })
    };
    for i in 0..8i64 {
        id(
            [(i & 1) * n, ((i >> 1) & 1) * n, ((i >> 2) & 1) * n],
            &mut pos,
        );
    }
    let mut faces = Vec::new();
    // Each side: the axis it is normal to, its side (0 or n), and two in-plane axes
    // ordered so that (a × b) points outward.
    for axis in 0..3usize {
        for side in [0, n] {
            let (mut a, mut b) = ((axis + 1) % 3, (axis + 2) % 3);
            if side == 0 {
                std::mem::swap(&mut a, &mut b);
            }
            for j in 0..n {
                for i in 0..n {
                    let at = |di: i64, dj: i64| {
                        let mut q = [0i64; 3];
                        q[axis] = side;
                        q[a] = i + di;
                        q[b] = j + dj;
                        q
                    };
                    let v00 = id(at(0, 0), &mut pos);
                    let v10 = id(at(1, 0), &mut pos);
                    let v11 = id(at(1, 1), &mut pos);
                    let v01 = id(at(0, 1), &mut pos);
                    // Diagonals radiate from the side's centre (a "union jack"), so
                    // every corner of the cube has the same fan of six triangles.
                    if (2 * i < n) == (2 * j < n) {
                        faces.push([v00, v10, v11]);
                        faces.push([v00, v11, v01]);
                    } else {
                        faces.push([v00, v10, v01]);
                        faces.push([v10, v11, v01]);
                    }
                }
            }
        }
    }
    Mesh::from_triangles(pos, faces)
}

/// A limb of [`creature`]: a direction, a length and an angular width.
const LIMBS: [([f64; 3], f64, f64); 6] = [
    // Four legs, unequal so that the shape has no symmetry.
    ([0.55, -0.8, 0.35], 1.1, 0.05),
    ([0.5, -0.85, -0.3], 1.0, 0.05),
    ([-0.6, -0.75, 0.3], 0.95, 0.05),
    ([-0.55, -0.8, -0.35], 1.05, 0.05),
    // Head (forward and up) and tail (back).
    ([0.85, 0.5, 0.0], 0.8, 0.08),
    ([-0.95, 0.3, 0.05], 1.3, 0.03),
];

/// A generated "creature": an icosphere of `level` subdivisions displaced radially into
/// an elongated body with four legs, a head and a tail (six extremities, no symmetry).
/// Returns the mesh and, per extremity, the vertex farthest out along it.
pub fn creature(level: u32) -> (Mesh, Vec<u32>) {
    let mut m = icosphere(level, 1.0);
    let unit = |d: [f64; 3]| {
        let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        d.map(|c| c / l)
    };
    let limbs: Vec<([f64; 3], f64, f64)> = LIMBS.iter().map(|&(d, h, w)| (unit(d), h, w)).collect();
    for p in &mut m.positions {
        let u = unit(p.map(|c| c as f64));
        // Body: an ellipsoid with semi-axes 1.2, 0.6, 0.5.
        let e = (u[0] / 1.2).powi(2) + (u[1] / 0.6).powi(2) + (u[2] / 0.5).powi(2);
        let mut r = 1.0 / e.sqrt();
        for &(d, h, w) in &limbs {
            let c = u[0] * d[0] + u[1] * d[1] + u[2] * d[2];
            r += h * (-(1.0 - c) / w).exp();
        }
        *p = u.map(|c| (c * r) as f32);
    }
    let tips = limbs
        .iter()
        .map(|&(d, _, _)| {
            let mut best = (f64::NEG_INFINITY, 0u32);
            for (i, p) in m.positions.iter().enumerate() {
                let x = p[0] as f64 * d[0] + p[1] as f64 * d[1] + p[2] as f64 * d[2];
                if x > best.0 {
                    best = (x, i as u32);
                }
            }
            best.1
        })
        .collect();
    (m, tips)
}

/// One 1-to-4 midpoint subdivision of `mesh` (positions only, faces unwelded as
/// given): the input vertices keep their indices, each edge's midpoint (rounded in f32)
/// is appended in order of first use, and every face is replaced by its three corner
/// triangles and the middle one, with the same orientation. Used to grow real meshes
/// for the scaling benchmarks.
pub fn subdivide(mesh: &Mesh) -> Mesh {
    let mut pos = mesh.positions.clone();
    let faces = split_faces(&mut pos, &mesh.faces, |p, q| {
        [
            (p[0] + q[0]) / 2.0,
            (p[1] + q[1]) / 2.0,
            (p[2] + q[2]) / 2.0,
        ]
    });
    Mesh::from_triangles(pos, faces)
}

/// [`subdivide`] with every new midpoint moved off its edge by a pseudo-random
/// vector of at most `lift` times the edge's length per coordinate, drawn from `seed`
/// and the two endpoints (so the result is a function of the input). A plain midpoint
/// subdivision is piecewise planar, which quadric simplification undoes exactly; the
/// lift gives the new vertices something to measure.
pub fn subdivide_lifted(mesh: &Mesh, lift: f32, seed: u64) -> Mesh {
    let mut pos = mesh.positions.clone();
    let faces = split_faces(&mut pos, &mesh.faces, |p, q| {
        let len = (0..3).map(|d| (p[d] - q[d]).powi(2)).sum::<f32>().sqrt();
        let (lo, hi) = if p.map(f32::to_bits) <= q.map(f32::to_bits) {
            (p, q)
        } else {
            (q, p)
        };
        let mut h = seed;
        for c in lo.iter().chain(hi) {
            h = splitmix(h ^ u64::from(c.to_bits()));
        }
        std::array::from_fn(|d| {
            h = splitmix(h);
            let u = (h >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0;
            (p[d] + q[d]) / 2.0 + lift * len * u
        })
    });
    Mesh::from_triangles(pos, faces)
}

/// `mesh` (faces taken by weld id) with UVs from a box projection: every face goes to
/// the chart of its normal's dominant axis and sign (six charts, side by side in a 3 × 2
/// atlas), its corners projected onto the chart's other two axes and scaled into the
/// chart's cell by the bounding box. A vertex gets one render copy per chart among its
/// faces, welded to its first copy; copies after the first are appended in order of
/// first use. The result has seams wherever two charts meet.
pub fn box_uv_atlas(mesh: &Mesh) -> Mesh {
    let faces = mesh.welded_faces();
    let (lo, hi) = mesh.bbox().unwrap_or(([0.0; 3], [0.0; 3]));
    let ext: [f32; 3] = std::array::from_fn(|d| (hi[d] - lo[d]).max(f32::MIN_POSITIVE));
    let n = mesh.positions.len();
    // (vertex, chart) → render copy; the first copy of a vertex is the vertex itself.
    let mut first = vec![u8::MAX; n];
    let mut copies = std::collections::HashMap::new();
    let mut positions = mesh.positions.clone();
    let mut weld: Vec<u32> = (0..n as u32).collect();
    let mut uvs = vec![[0.0f32; 2]; n];
    let mut out = Vec::with_capacity(faces.len());
    for t in &faces {
        let [a, b, c] = t.map(|v| mesh.positions[v as usize]);
        let e1: [f32; 3] = std::array::from_fn(|d| b[d] - a[d]);
        let e2: [f32; 3] = std::array::from_fn(|d| c[d] - a[d]);
        // The f32 cross product, not `Mesh::face_normal` (f64): the two pick different
        // charts for faces near a tie between two axes, and the benchmark files
        // (`examples/uv_atlas`) are made with this one.
        let nrm = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        let axis = (0..3)
            .max_by(|&i, &j| nrm[i].abs().total_cmp(&nrm[j].abs()))
            .unwrap_or(0);
        let chart = (2 * axis + usize::from(nrm[axis] < 0.0)) as u8;
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let cell = [f32::from(chart % 3), f32::from(chart / 3)];
        let uv_of = |p: [f32; 3]| {
            [
                (cell[0] + (p[u] - lo[u]) / ext[u]) / 3.0,
                (cell[1] + (p[v] - lo[v]) / ext[v]) / 2.0,
            ]
        };
        out.push(t.map(|x| {
            let xi = x as usize;
            if first[xi] == u8::MAX {
                first[xi] = chart;
                uvs[xi] = uv_of(positions[xi]);
            }
            if first[xi] == chart {
                return x;
            }
            *copies.entry((x, chart)).or_insert_with(|| {
                positions.push(positions[xi]);
                uvs.push(uv_of(positions[xi]));
                weld.push(x);
                (positions.len() - 1) as u32
            })
        }));
    }
    Mesh {
        positions,
        uvs: Some(uvs),
        faces: out,
        weld,
        file_vertex_count: n,
        ..Mesh::default()
    }
}

/// SplitMix64 step (Steele, Lea & Flood 2014).
fn splitmix(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Splits every face of `faces` into four at its edge midpoints, appending each edge's
/// midpoint `mid(p, q)` to `pos` in order of first use. Face (a, b, c) with midpoints
/// m₀ = ab, m₁ = bc, m₂ = ca becomes (a, m₀, m₂), (b, m₁, m₀), (c, m₂, m₁), (m₀, m₁, m₂).
fn split_faces<P: Copy>(
    pos: &mut Vec<P>,
    faces: &[[u32; 3]],
    mid: impl Fn(&P, &P) -> P,
) -> Vec<[u32; 3]> {
    let mut at = std::collections::HashMap::new();
    let mut out = Vec::with_capacity(faces.len() * 4);
    for tri in faces {
        let mut m = [0u32; 3];
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            m[k] = *at.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let p = mid(&pos[a as usize], &pos[b as usize]);
                pos.push(p);
                (pos.len() - 1) as u32
            });
        }
        out.extend([
            [tri[0], m[0], m[2]],
            [tri[1], m[1], m[0]],
            [tri[2], m[2], m[1]],
            m,
        ]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Topology;

    #[test]
    fn icosphere_counts_and_topology() {
        for k in 0..4 {
            let m = icosphere(k, 2.0);
            assert_eq!(m.faces.len(), 20 * 4usize.pow(k));
            assert_eq!(m.positions.len(), 10 * 4usize.pow(k) + 2);
            let t = Topology::build(&m).unwrap();
            assert!(t.is_closed_manifold());
            assert_eq!(t.genus(), Some(0));
            for p in &m.positions {
                let r = (p.iter().map(|&c| (c as f64).powi(2)).sum::<f64>()).sqrt();
                assert!((r - 2.0).abs() < 1e-6, "{r}");
            }
            // Outward winding: every face normal points away from the centre.
            for f in &m.faces {
                let n = m.face_normal(f);
                let c = m.positions[f[0] as usize];
                assert!(n[0] * c[0] as f64 + n[1] * c[1] as f64 + n[2] * c[2] as f64 > 0.0);
            }
        }
    }

    #[test]
    fn the_box_atlas_splits_vertices_only_along_chart_borders() {
        let m0 = icosphere(3, 1.0);
        let m = box_uv_atlas(&m0);
        let n = m0.positions.len();
        assert_eq!(
            m.welded_faces(),
            m0.faces,
            "welded, the faces are the input's"
        );
        assert!(m.positions.len() > n, "six charts meet: there are seams");
        assert_eq!(m.weld.len(), m.positions.len());
        let uv = m.uvs.as_ref().unwrap();
        for (r, &root) in m.weld.iter().enumerate() {
            assert!((root as usize) < n && m.weld[root as usize] == root);
            assert_eq!(m.positions[r], m.positions[root as usize]);
            assert!(uv[r].iter().all(|c| (0.0..=1.0).contains(c)), "{:?}", uv[r]);
        }
        // One chart per face: its three corners in one cell of the 3 × 2 atlas.
        let in_cell = |r: u32, i: u32, j: u32| {
            let [u, v] = uv[r as usize];
            (i as f32 / 3.0..=(i + 1) as f32 / 3.0).contains(&u)
                && (j as f32 / 2.0..=(j + 1) as f32 / 2.0).contains(&v)
        };
        let mut copies = std::collections::HashMap::<u32, Vec<u32>>::new();
        for f in &m.faces {
            assert!((0..6).any(|c| f.iter().all(|&r| in_cell(r, c % 3, c / 3))));
            for &r in f {
                copies.entry(m.weld[r as usize]).or_default().push(r);
            }
        }
        // Copies of one vertex are used and hold distinct coordinates (distinct charts).
        assert_eq!(
            copies.values().map(|c| c.len()).sum::<usize>(),
            3 * m.faces.len()
        );
        let mut used = 0;
        for list in copies.values_mut() {
            list.sort_unstable();
            list.dedup();
            used += list.len();
            for (i, &x) in list.iter().enumerate() {
                for &y in &list[i + 1..] {
                    assert_ne!(uv[x as usize], uv[y as usize]);
                }
            }
        }
        assert_eq!(used, m.positions.len(), "every copy is used");
        assert!(Topology::build(&m).unwrap().is_closed_manifold());
    }

    #[test]
    fn feature_shapes_are_closed_and_outward() {
        let (c, tips) = creature(3);
        for m in [star(3, 0.6, 0.1), cube(4), c] {
            let t = Topology::build(&m).unwrap();
            assert!(t.is_closed_manifold());
            assert_eq!(t.genus(), Some(0));
            // Positive volume: the faces wind outward.
            let vol: f64 = m
                .faces
                .iter()
                .map(|f| {
                    let [a, b, c] = f.map(|v| m.positions[v as usize].map(|x| x as f64));
                    (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                        + a[2] * (b[0] * c[1] - b[1] * c[0]))
                        / 6.0
                })
                .sum();
            assert!(vol > 0.0);
        }
        let s = star(3, 0.6, 0.1);
        for p in &s.positions[..12] {
            let r = p.iter().map(|&c| (c as f64).powi(2)).sum::<f64>().sqrt();
            assert!((r - 1.6).abs() < 1e-6);
        }
        let c = cube(3);
        assert_eq!(c.positions.len(), 6 * 9 + 2);
        assert_eq!(c.positions[7], [1.0, 1.0, 1.0]);
        assert_eq!(c.positions[2], [-1.0, 1.0, -1.0]);
        assert_eq!(tips.len(), 6);
        let mut distinct = tips.clone();
        distinct.sort_unstable();
        distinct.dedup();
        assert_eq!(distinct.len(), 6);
    }

    #[test]
    fn lifted_subdivision_moves_midpoints_within_the_bound_and_repeats() {
        let m = icosphere(1, 1.0);
        let plain = subdivide(&m);
        let a = subdivide_lifted(&m, 0.05, 7);
        assert_eq!(a.faces, plain.faces);
        assert_eq!(a.positions, subdivide_lifted(&m, 0.05, 7).positions);
        assert_ne!(a.positions, subdivide_lifted(&m, 0.05, 8).positions);
        let n0 = m.positions.len();
        assert_eq!(a.positions[..n0], plain.positions[..n0]);
        let mut moved = 0;
        for (p, q) in a.positions[n0..].iter().zip(&plain.positions[n0..]) {
            // Edges of icosphere(1, 1.0) are shorter than 0.7: offsets below 0.035.
            assert!((0..3).all(|d| (p[d] - q[d]).abs() <= 0.035), "{p:?} {q:?}");
            moved += usize::from(p != q);
        }
        assert_eq!(moved, a.positions.len() - n0);
    }

    #[test]
    fn subdivide_keeps_the_input_vertices_and_shares_midpoints() {
        // Two triangles on the square [0,2]²; the diagonal 0–2 is shared.
        let m = Mesh::from_triangles(
            vec![
                [0.0, 0.0, 0.0],
                [2.0, 0.0, 0.0],
                [2.0, 2.0, 0.0],
                [0.0, 2.0, 0.0],
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        );
        let s = subdivide(&m);
        // Midpoints in order of first use: 01, 12, 20 (first face), then 23, 30.
        assert_eq!(
            s.positions,
            vec![
                [0.0, 0.0, 0.0],
                [2.0, 0.0, 0.0],
                [2.0, 2.0, 0.0],
                [0.0, 2.0, 0.0],
                [1.0, 0.0, 0.0],
                [2.0, 1.0, 0.0],
                [1.0, 1.0, 0.0],
                [1.0, 2.0, 0.0],
                [0.0, 1.0, 0.0],
            ]
        );
        assert_eq!(
            s.faces,
            vec![
                [0, 4, 6],
                [1, 5, 4],
                [2, 6, 5],
                [4, 5, 6],
                [0, 6, 8],
                [2, 7, 6],
                [3, 8, 7],
                [6, 7, 8],
            ]
        );
        let t = Topology::build(&s).unwrap();
        assert_eq!(t.boundary_edges.len(), 8);
        assert!(t.non_manifold_vertices.is_empty());
    }
}
