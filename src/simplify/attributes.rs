//! Attribute-aware quadrics with wedges (H. Hoppe, "New quadric metric for simplifying
//! meshes with appearance attributes", IEEE Visualization 1999; generalising
//! M. Garland, P. Heckbert, "Simplifying surfaces with color and texture using quadric
//! error metrics", IEEE Visualization 1998).
//!
//! Outline:
//! 1. Attributes (normals, UVs) are rescaled so that all of them and the positions are
//!    in one unit (see [`AttrSpace`]): a relative attribute deviation of x costs as
//!    much as a geometric deviation of `weight · x` bounding-box diagonals.
//! 2. Per face, every scaled attribute component s is a linear function of the
//!    position on the face plane: s(p) = g·p + d, with the gradient g in the plane,
//!    interpolating the three corners' values (Hoppe's per-face gradients: memory
//!    linear in the number of attributes, not quadratic).
//! 3. Every render vertex (*wedge*) accumulates, from the faces that use it, the
//!    area-weighted error of its attribute vector s at position p:
//!    E(p, s) = Σ_f a_f Σ_j (g_fj·p + d_fj − s_j)² =
//!    Q(p) − 2 Σ_j s_j (G_j·p + D_j) + α Σ_j s_j²,
//!    stored as a 3D quadric Q, one (G_j, D_j) per attribute component and α = Σ a_f.
//! 4. For a fixed p the best attributes are s_j* = (G_j·p + D_j)/α; eliminating them
//!    (Schur complement) leaves a quadric in p alone,
//!    E*(p) = Q(p) − Σ_j (G_j·p + D_j)²/α,
//!    which adds to the geometric quadric, so optimal placement still solves one 3×3
//!    system. A collapse merges (adds) the quadrics of paired wedges; the surviving
//!    wedges take the attributes s* at the new position (normals renormalised).

use super::quadric::Quadric;
use crate::geom::{dot, sub};
use crate::Mesh;

/// Most attribute components handled (3 normal + 2 UV).
pub const MAX_DIMS: usize = 5;
/// Largest stride of one wedge record (see [`WedgeQuadrics`]).
const MAX_STRIDE: usize = 11 + 4 * MAX_DIMS;

/// Which attributes take part and how they are scaled.
#[derive(Debug, Clone, PartialEq)]
pub struct AttrSpace {
    /// Whether the normals take part (components 0..3).
    pub normals: bool,
    /// Whether the UVs take part (the last two components).
    pub uvs: bool,
    /// Scale of every component: position units per attribute unit.
    pub scale: Vec<f64>,
}

impl AttrSpace {
    /// The attribute space for `mesh` with the given weights, or `None` when no
    /// attribute takes part (none stored, or weight 0). Scale-independent: with `L`
    /// the bounding-box diagonal, a unit normal difference counts as
    /// `normal_weight · L`, a UV difference of the mesh's UV extent (the larger side
    /// of the UV bounding box) as `uv_weight · L`.
    pub fn new(mesh: &Mesh, normal_weight: f64, uv_weight: f64) -> Option<AttrSpace> {
        let diag = mesh.bbox_diagonal();
        if !(diag > 0.0 && diag.is_finite()) {
            return None;
        }
        let mut scale = Vec::new();
        let normals = mesh.normals.is_some() && normal_weight > 0.0;
        if normals {
            scale.extend([normal_weight * diag; 3]);
        }
        let mut uvs = false;
        if let (Some(uv), true) = (&mesh.uvs, uv_weight > 0.0) {
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for f in &mesh.faces {
                for &v in f {
                    for k in 0..2 {
                        let c = uv[v as usize][k] as f64;
                        lo[k] = lo[k].min(c);
                        hi[k] = hi[k].max(c);
                    }
                }
            }
            let ext = (hi[0] - lo[0]).max(hi[1] - lo[1]);
            if ext > 0.0 && ext.is_finite() {
                uvs = true;
                scale.extend([uv_weight * diag / ext; 2]);
            }
        }
        (normals || uvs).then_some(AttrSpace {
            normals,
            uvs,
            scale,
        })
    }

    /// Number of attribute components.
    #[inline]
    pub fn dims(&self) -> usize {
        self.scale.len()
    }

    /// The scaled attribute vector of render vertex `r` into `out[..dims]` (normals
    /// normalised first).
    #[inline]
    pub fn values(
        &self,
        r: usize,
        normals: Option<&[[f32; 3]]>,
        uvs: Option<&[[f32; 2]]>,
        out: &mut [f64; MAX_DIMS],
    ) {
        let mut k = 0;
        if self.normals {
            if let Some(n) = normals {
                // Stored normals need not be of unit length (some files keep
                // area-weighted sums); their direction is the attribute.
                let v = n[r].map(|c| c as f64);
                let l = dot(v, v).sqrt();
                let inv = if l > 0.0 && l.is_finite() {
                    1.0 / l
                } else {
                    0.0
                };
                for c in v {
                    out[k] = c * inv * self.scale[k];
                    k += 1;
                }
            }
        }
        if self.uvs {
            if let Some(uv) = uvs {
                for c in uv[r] {
                    out[k] = c as f64 * self.scale[k];
                    k += 1;
                }
            }
        }
    }
}

/// The attribute quadrics of all render vertices. Record of one wedge, `11 + 4m`
/// numbers for m components: the quadric Q (10), α, then G_j (3 each), then D_j.
#[derive(Debug, Clone)]
pub struct WedgeQuadrics {
    /// The attribute space.
    pub space: AttrSpace,
    stride: usize,
    data: Vec<f64>,
}

/// One wedge's record, or the sum of two (a merge being costed), read in place.
#[derive(Debug, Clone, Copy)]
pub struct Record<'a> {
    a: &'a [f64],
    b: Option<&'a [f64]>,
}

impl Record<'_> {
    #[inline]
    fn at(&self, k: usize) -> f64 {
        match self.b {
            Some(b) => self.a[k] + b[k],
            None => self.a[k],
        }
    }
    #[inline]
    fn quadric(&self) -> Quadric {
        // One pass over each slice (no per-entry branch on the second wedge).
        let mut q = [0.0; 10];
        q.copy_from_slice(&self.a[..10]);
        if let Some(b) = self.b {
            for (x, y) in q.iter_mut().zip(&b[..10]) {
                *x += y;
            }
        }
        Quadric(q)
    }
    #[inline]
    fn gradient(&self, j: usize) -> [f64; 3] {
        let o = 11 + 3 * j;
        [self.at(o), self.at(o + 1), self.at(o + 2)]
    }
}

impl WedgeQuadrics {
    /// Accumulates the wedge quadrics of `mesh`: render vertex `r` gets the faces
    /// whose corner it is. `pos` holds the position of every weld id, `welded` the
    /// faces as weld ids; faces flagged in `skip` add nothing.
    pub fn new(
        mesh: &Mesh,
        space: AttrSpace,
        pos: &[[f64; 3]],
        welded: &[[u32; 3]],
        skip: &[bool],
    ) -> WedgeQuadrics {
        let m = space.dims();
        let stride = 11 + 4 * m;
        let mut data = vec![0.0; stride * mesh.positions.len()];
        let normals = mesh.normals.as_deref();
        let uvs = mesh.uvs.as_deref();
        for (f, t) in welded.iter().enumerate() {
            if skip[f] {
                continue;
            }
            let [p0, p1, p2] = t.map(|v| pos[v as usize]);
            let (e1, e2) = (sub(p1, p0), sub(p2, p0));
            let (a11, a12, a22) = (dot(e1, e1), dot(e1, e2), dot(e2, e2));
            let det = a11 * a22 - a12 * a12;
            // Twice the area squared is det; degenerate faces carry no attribute field.
            if det.is_nan() || det <= 1e-14 * a11 * a22 {
                continue;
            }
            let area = 0.5 * det.sqrt();
            let corners = mesh.faces[f];
            let mut s = [[0.0; MAX_DIMS]; 3];
            for k in 0..3 {
                space.values(corners[k] as usize, normals, uvs, &mut s[k]);
            }
            let mut rec = [0.0; MAX_STRIDE];
            rec[10] = area;
            let mut q = Quadric::default();
            for j in 0..m {
                let (d1, d2) = (s[1][j] - s[0][j], s[2][j] - s[0][j]);
                let al = (a22 * d1 - a12 * d2) / det;
                let be = (a11 * d2 - a12 * d1) / det;
                let g: [f64; 3] = std::array::from_fn(|c| al * e1[c] + be * e2[c]);
                let d = s[0][j] - dot(g, p0);
                q.add_assign(&Quadric::from_plane(g, d, area));
                for c in 0..3 {
                    rec[11 + 3 * j + c] = area * g[c];
                }
                rec[11 + 3 * m + j] = area * d;
            }
            rec[..10].copy_from_slice(&q.0);
            for &r in &corners {
                let o = r as usize * stride;
                for (x, y) in data[o..o + stride].iter_mut().zip(&rec) {
                    *x += y;
                }
            }
        }
        WedgeQuadrics {
            space,
            stride,
            data,
        }
    }

    /// Number of attribute components.
    #[inline]
    pub fn dims(&self) -> usize {
        self.space.dims()
    }

    /// The records of render vertices `ids`, renumbered `0..ids.len()` in that order.
    pub fn subset(&self, ids: &[u32]) -> WedgeQuadrics {
        let mut data = Vec::with_capacity(ids.len() * self.stride);
        for &r in ids {
            data.extend_from_slice(self.rec(r));
        }
        WedgeQuadrics {
            space: self.space.clone(),
            stride: self.stride,
            data,
        }
    }

    /// Writes record `i` of `from` (a [`WedgeQuadrics::subset`] for `ids`) back to
    /// render vertex `ids[i]`, for every `i` with `keep[i]`.
    pub fn write_back(&mut self, ids: &[u32], keep: &[bool], from: &WedgeQuadrics) {
        let st = self.stride;
        for (i, &r) in ids.iter().enumerate() {
            if keep[i] {
                let o = r as usize * st;
                self.data[o..o + st].copy_from_slice(&from.data[i * st..(i + 1) * st]);
            }
        }
    }

    #[inline]
    fn rec(&self, r: u32) -> &[f64] {
        let o = r as usize * self.stride;
        &self.data[o..o + self.stride]
    }

    /// The record of wedge `r`.
    #[inline]
    pub fn record(&self, r: u32) -> Record<'_> {
        Record {
            a: self.rec(r),
            b: None,
        }
    }

    /// The sum of the records of wedges `r` and `t`.
    #[inline]
    pub fn merged(&self, r: u32, t: u32) -> Record<'_> {
        Record {
            a: self.rec(r),
            b: Some(self.rec(t)),
        }
    }

    /// Multiplies the record of wedge `r` by `w`. Every entry is a sum of per-face
    /// terms proportional to the face's area, so this weights the wedge's faces `w`
    /// times, as [`Quadric::scale`] does the geometric quadric.
    pub fn scale(&mut self, r: u32, w: f64) {
        let o = r as usize * self.stride;
        for x in &mut self.data[o..o + self.stride] {
            *x *= w;
        }
    }

    /// Adds the record of wedge `from` to wedge `to` (their collapse).
    pub fn merge_into(&mut self, to: u32, from: u32) {
        let (t, f) = (to as usize * self.stride, from as usize * self.stride);
        for k in 0..self.stride {
            self.data[t + k] += self.data[f + k];
        }
    }

    /// Adds to `q` the quadric of `rec` with the attributes eliminated at their
    /// optimum: Q − Σ_j [G_j, D_j][G_j, D_j]ᵀ/α.
    #[inline]
    pub fn add_eliminated(&self, rec: &Record, q: &mut Quadric) {
        let m = self.dims();
        let mut e = rec.quadric();
        let alpha = rec.at(10);
        if alpha > 0.0 {
            let inv = -1.0 / alpha;
            for j in 0..m {
                e.add_assign(&Quadric::from_plane(
                    rec.gradient(j),
                    rec.at(11 + 3 * m + j),
                    inv,
                ));
            }
        }
        q.add_assign(&e);
    }

    /// E(p, s) of `rec` for the fixed scaled attributes `s`, clamped at 0.
    #[inline]
    pub fn eval_fixed(&self, rec: &Record, p: [f64; 3], s: &[f64; MAX_DIMS]) -> f64 {
        let m = self.dims();
        let mut e = rec.quadric().eval(p) + rec.at(10) * s[..m].iter().map(|x| x * x).sum::<f64>();
        for (j, &sj) in s.iter().enumerate().take(m) {
            e -= 2.0 * sj * (dot(rec.gradient(j), p) + rec.at(11 + 3 * m + j));
        }
        e.max(0.0)
    }

    /// The optimal scaled attributes of `rec` at `p`, or `None` for a wedge with no
    /// face area.
    #[inline]
    pub fn optimum(&self, rec: &Record, p: [f64; 3]) -> Option<[f64; MAX_DIMS]> {
        let m = self.dims();
        let alpha = rec.at(10);
        if alpha.is_nan() || alpha <= 0.0 {
            return None;
        }
        let mut s = [0.0; MAX_DIMS];
        for (j, s) in s.iter_mut().enumerate().take(m) {
            *s = (dot(rec.gradient(j), p) + rec.at(11 + 3 * m + j)) / alpha;
        }
        s.iter().all(|x| x.is_finite()).then_some(s)
    }

    /// Writes the scaled attributes `s` back to render vertex `r`: normals divided by
    /// their scale and renormalised (kept when the result has no length), UVs divided
    /// by theirs.
    pub fn write(
        &self,
        r: usize,
        s: &[f64; MAX_DIMS],
        normals: Option<&mut Vec<[f32; 3]>>,
        uvs: Option<&mut Vec<[f32; 2]>>,
    ) {
        let sp = &self.space;
        let mut k = 0;
        if sp.normals {
            if let Some(n) = normals {
                let v = [s[0] / sp.scale[0], s[1] / sp.scale[1], s[2] / sp.scale[2]];
                let l = dot(v, v).sqrt();
                if l > 0.0 && l.is_finite() {
                    n[r] = v.map(|c| (c / l) as f32);
                }
            }
            k = 3;
        }
        if sp.uvs {
            if let Some(uv) = uvs {
                uv[r] = [
                    (s[k] / sp.scale[k]) as f32,
                    (s[k + 1] / sp.scale[k + 1]) as f32,
                ];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Unit right triangle in z = 0 with UV (u, v) = (2x + 1, 3y): the field is exact.
    fn triangle() -> (Mesh, Vec<[f64; 3]>) {
        let mut m = Mesh::from_triangles(
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            vec![[0, 1, 2]],
        );
        m.uvs = Some(vec![[1.0, 0.0], [3.0, 0.0], [1.0, 3.0]]);
        let pos = m.positions.iter().map(|p| p.map(|c| c as f64)).collect();
        (m, pos)
    }

    #[test]
    fn linear_field_is_reproduced_and_costs_nothing() {
        let (m, pos) = triangle();
        // Diagonal √2, UV extent 3: scale = √2 / 3 with weight 1.
        let space = AttrSpace::new(&m, 1.0, 1.0).unwrap();
        assert!(!space.normals && space.uvs);
        let sc = 2f64.sqrt() / 3.0;
        assert!((space.scale[0] - sc).abs() < 1e-15);
        let wq = WedgeQuadrics::new(&m, space, &pos, &m.faces, &[false]);
        let rec = wq.record(0);
        // At (0.25, 0.5, 0.7) — off the plane, which the field ignores — the best UV is
        // (2·0.25 + 1, 3·0.5) = (1.5, 1.5), at zero eliminated cost.
        let p = [0.25, 0.5, 0.7];
        let s = wq.optimum(&rec, p).unwrap();
        assert!((s[0] / sc - 1.5).abs() < 1e-12 && (s[1] / sc - 1.5).abs() < 1e-12);
        let mut q = Quadric::default();
        wq.add_eliminated(&rec, &mut q);
        assert!(q.eval(p) < 1e-12);
        // A UV off by (0.3, 0) costs α·(0.3·sc)² with α = area = 0.5.
        let e = wq.eval_fixed(&rec, p, &[s[0] + 0.3 * sc, s[1], 0.0, 0.0, 0.0]);
        assert!((e - 0.5 * (0.3 * sc).powi(2)).abs() < 1e-12, "{e}");
    }

    #[test]
    fn two_wedges_disagreeing_cost_their_squared_gap() {
        // The same face twice, once with UVs shifted by (1, 0): merged, the best UV is
        // the mean and the eliminated cost is 2 · area · (½ · scale)².
        let (mut m, pos) = triangle();
        m.positions.extend_from_within(..);
        let uv = m.uvs.as_mut().unwrap();
        uv.extend_from_within(..);
        for t in &mut uv[3..] {
            t[0] += 1.0;
        }
        m.faces.push([3, 4, 5]);
        let space = AttrSpace::new(&m, 1.0, 1.0).unwrap();
        let sc = space.scale[0];
        let welded = [[0, 1, 2], [0, 1, 2]];
        let wq = WedgeQuadrics::new(&m, space, &pos, &welded, &[false, false]);
        let rec = wq.merged(0, 3);
        let mut q = Quadric::default();
        wq.add_eliminated(&rec, &mut q);
        let want = 2.0 * 0.5 * (0.5 * sc).powi(2);
        assert!((q.eval([0.0, 0.0, 0.0]) - want).abs() < 1e-12);
        assert!((q.eval([0.3, 0.3, -2.0]) - want).abs() < 1e-12);
        let s = wq.optimum(&rec, [0.0, 0.0, 0.0]).unwrap();
        assert!((s[0] / sc - 1.5).abs() < 1e-12);
    }
}
