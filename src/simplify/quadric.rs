//! Plane-distance quadrics (Garland & Heckbert, "Surface simplification using quadric
//! error metrics", SIGGRAPH 1997; QSlim 2.1 `MxQMetric3`).
//!
//! A quadric Q = [[A, b], [bᵀ, c]] (A symmetric 3×3) measures the weighted sum of
//! squared distances of a point to a set of planes: Q(v) = vᵀAv + 2bᵀv + c. For a plane
//! n·v + d = 0 with unit n, A = nnᵀ, b = d·n, c = d². Quadrics add. Stored as ten f64
//! numbers; the optimal point solves A v = −b, with a scale-independent singularity
//! test (the determinant relative to the cube of the trace) instead of QSlim's absolute
//! `|det| < 1e-12`, which misfires on small models.

/// A symmetric 4×4 quadric stored as `[a00, a01, a02, a11, a12, a22, b0, b1, b2, c]`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Quadric(pub [f64; 10]);

/// Relative determinant below which A counts as singular: |det A| < EPS·tr(A)³.
/// For a positive semi-definite A, det/tr³ ≤ 1/27 and scales like λmin·λmid/λmax².
const SINGULAR_REL: f64 = 1e-9;

impl Quadric {
    /// The quadric of the plane n·v + d = 0 (`n` of unit length), times `w`.
    #[inline]
    pub fn from_plane(n: [f64; 3], d: f64, w: f64) -> Quadric {
        let [x, y, z] = n;
        Quadric([
            w * x * x,
            w * x * y,
            w * x * z,
            w * y * y,
            w * y * z,
            w * z * z,
            w * d * x,
            w * d * y,
            w * d * z,
            w * d * d,
        ])
    }

    /// Sum of two quadrics.
    #[inline]
    pub fn add(&self, o: &Quadric) -> Quadric {
        let mut r = [0.0; 10];
        for (k, r) in r.iter_mut().enumerate() {
            *r = self.0[k] + o.0[k];
        }
        Quadric(r)
    }

    /// Multiplies every coefficient by `w` (the same planes, weighted `w` times).
    #[inline]
    pub fn scale(&mut self, w: f64) {
        for x in &mut self.0 {
            *x *= w;
        }
    }

    /// Adds `o` in place.
    #[inline]
    pub fn add_assign(&mut self, o: &Quadric) {
        for k in 0..10 {
            self.0[k] += o.0[k];
        }
    }

    /// Q(v) = vᵀAv + 2bᵀv + c, clamped at 0 against rounding.
    #[inline]
    pub fn eval(&self, v: [f64; 3]) -> f64 {
        let q = &self.0;
        let [x, y, z] = v;
        let e = q[0] * x * x
            + 2.0 * q[1] * x * y
            + 2.0 * q[2] * x * z
            + q[3] * y * y
            + 2.0 * q[4] * y * z
            + q[5] * z * z
            + 2.0 * (q[6] * x + q[7] * y + q[8] * z)
            + q[9];
        e.max(0.0)
    }

    /// A·v.
    #[inline]
    pub fn a_mul(&self, v: [f64; 3]) -> [f64; 3] {
        let q = &self.0;
        [
            q[0] * v[0] + q[1] * v[1] + q[2] * v[2],
            q[1] * v[0] + q[3] * v[1] + q[4] * v[2],
            q[2] * v[0] + q[4] * v[1] + q[5] * v[2],
        ]
    }

    /// tr(A).
    #[inline]
    pub fn trace(&self) -> f64 {
        self.0[0] + self.0[3] + self.0[5]
    }

    /// The minimiser of Q, or `None` when A is singular relative to its scale.
    #[inline]
    pub fn optimum(&self) -> Option<[f64; 3]> {
        let q = &self.0;
        let (a00, a01, a02, a11, a12, a22) = (q[0], q[1], q[2], q[3], q[4], q[5]);
        let c00 = a11 * a22 - a12 * a12;
        let c01 = a02 * a12 - a01 * a22;
        let c02 = a01 * a12 - a02 * a11;
        let det = a00 * c00 + a01 * c01 + a02 * c02;
        let tr = a00 + a11 + a22;
        if tr.is_nan() || tr <= 0.0 || det.abs() <= SINGULAR_REL * tr * tr * tr {
            return None;
        }
        let c11 = a00 * a22 - a02 * a02;
        let c12 = a01 * a02 - a00 * a12;
        let c22 = a00 * a11 - a01 * a01;
        let (b0, b1, b2) = (-q[6], -q[7], -q[8]);
        let inv = 1.0 / det;
        let v = [
            (c00 * b0 + c01 * b1 + c02 * b2) * inv,
            (c01 * b0 + c11 * b1 + c12 * b2) * inv,
            (c02 * b0 + c12 * b1 + c22 * b2) * inv,
        ];
        v.iter().all(|c| c.is_finite()).then_some(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_quadric_measures_squared_distance() {
        // Plane z = 2: n = (0,0,1), d = -2.
        let q = Quadric::from_plane([0.0, 0.0, 1.0], -2.0, 3.0);
        assert_eq!(q.eval([5.0, -1.0, 2.0]), 0.0);
        assert_eq!(q.eval([0.0, 0.0, 5.0]), 27.0);
    }

    #[test]
    fn three_planes_meet_in_one_point() {
        let q = Quadric::from_plane([1.0, 0.0, 0.0], -1.0, 1.0)
            .add(&Quadric::from_plane([0.0, 1.0, 0.0], -2.0, 1.0))
            .add(&Quadric::from_plane([0.0, 0.0, 1.0], -3.0, 1.0));
        let v = q.optimum().unwrap();
        assert!((v[0] - 1.0).abs() < 1e-12 && (v[1] - 2.0).abs() < 1e-12);
        assert!((v[2] - 3.0).abs() < 1e-12);
    }

    #[test]
    fn singularity_test_is_scale_independent() {
        // Two planes only: singular at every scale; three planes: regular at every scale.
        for s in [1e-6, 1.0, 1e6] {
            let two = Quadric::from_plane([1.0, 0.0, 0.0], 0.0, s).add(&Quadric::from_plane(
                [0.0, 1.0, 0.0],
                0.0,
                s,
            ));
            assert!(two.optimum().is_none());
            let three = two.add(&Quadric::from_plane([0.0, 0.0, 1.0], -s, s));
            assert!(three.optimum().is_some(), "scale {s}");
        }
    }
}
