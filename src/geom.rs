//! Small f64 vector helpers on plain `[f64; 3]` arrays, shared by every module.
//!
//! Meshes store f32 positions; every geometric predicate and error computation in
//! densify runs in f64 on these arrays. Plain arrays (not a vector type) keep the data
//! layout of the mesh buffers and the C ABI.

/// A 3-vector in f64.
pub type V3 = [f64; 3];

/// An f32 position widened to f64.
#[inline]
pub fn dvec(p: [f32; 3]) -> V3 {
    [p[0] as f64, p[1] as f64, p[2] as f64]
}

/// a − b.
#[inline]
pub fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// a + s·d.
#[inline]
pub fn add_scaled(a: V3, s: f64, d: V3) -> V3 {
    [a[0] + s * d[0], a[1] + s * d[1], a[2] + s * d[2]]
}

/// a · b.
#[inline]
pub fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// a × b.
#[inline]
pub fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// ‖a‖.
#[inline]
pub fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}

/// ‖a − b‖².
#[inline]
pub fn dist2(a: V3, b: V3) -> f64 {
    let d = sub(a, b);
    dot(d, d)
}

/// a / ‖a‖, or `None` for a zero or non-finite length.
#[inline]
pub fn unit(a: V3) -> Option<V3> {
    let l = norm(a);
    (l > 0.0 && l.is_finite()).then(|| [a[0] / l, a[1] / l, a[2] / l])
}

/// Eigen-decomposition of a symmetric 3×3 matrix by cyclic Jacobi rotations (Golub &
/// Van Loan, *Matrix Computations*, 4th ed., Algorithm 8.5.3): eigenvalues ascending
/// and the matching unit eigenvectors (`vectors[i]` belongs to `values[i]`; a
/// right-handed basis). Exact to rounding for 3×3; only the upper triangle is read.
pub fn sym3_eigen(m: [[f64; 3]; 3]) -> ([f64; 3], [V3; 3]) {
    let mut a = [
        [m[0][0], m[0][1], m[0][2]],
        [m[0][1], m[1][1], m[1][2]],
        [m[0][2], m[1][2], m[2][2]],
    ];
    // Columns of v are the eigenvectors.
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _sweep in 0..32 {
        let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
        let scale = a[0][0].abs() + a[1][1].abs() + a[2][2].abs();
        if off == 0.0 || off <= 1e-300 || off <= 1e-18 * scale {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            for row in a.iter_mut() {
                let (akp, akq) = (row[p], row[q]);
                row[p] = c * akp - s * akq;
                row[q] = s * akp + c * akq;
            }
            let (rp, rq) = (a[p], a[q]);
            for k in 0..3 {
                a[p][k] = c * rp[k] - s * rq[k];
                a[q][k] = s * rp[k] + c * rq[k];
            }
            for row in v.iter_mut() {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| a[i][i].total_cmp(&a[j][j]).then(i.cmp(&j)));
    let values = order.map(|i| a[i][i]);
    let mut vectors = order.map(|i| [v[0][i], v[1][i], v[2][i]]);
    vectors[2] = cross(vectors[0], vectors[1]);
    (values, vectors)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sym3_eigen_diagonalises() {
        let m = [[4.0, 1.0, -2.0], [1.0, 2.0, 0.5], [-2.0, 0.5, 3.0]];
        let (l, v) = sym3_eigen(m);
        assert!(l[0] <= l[1] && l[1] <= l[2]);
        for i in 0..3 {
            let mv = [0, 1, 2].map(|r| dot(m[r], v[i]));
            for r in 0..3 {
                assert!((mv[r] - l[i] * v[i][r]).abs() < 1e-12, "{i} {r}");
            }
            assert!((norm(v[i]) - 1.0).abs() < 1e-12);
        }
        assert!(dot(cross(v[0], v[1]), v[2]) > 0.999);
        assert!((l.iter().sum::<f64>() - 9.0).abs() < 1e-12);
        let (l, _) = sym3_eigen([[2.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 2.0]]);
        assert_eq!(l, [-1.0, 2.0, 2.0]);
    }

    #[test]
    fn basic_identities() {
        let (x, y) = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        assert_eq!(cross(x, y), [0.0, 0.0, 1.0]);
        assert_eq!(dot(x, y), 0.0);
        assert_eq!(norm([3.0, 4.0, 0.0]), 5.0);
        assert_eq!(dist2([1.0, 1.0, 1.0], [0.0, 1.0, 3.0]), 5.0);
        assert_eq!(unit([0.0, 0.0, 2.0]), Some([0.0, 0.0, 1.0]));
        assert_eq!(unit([0.0; 3]), None);
        assert_eq!(add_scaled(x, 2.0, y), [1.0, 2.0, 0.0]);
        assert_eq!(dvec([0.5, -1.0, 2.0]), [0.5, -1.0, 2.0]);
    }

    #[test]
    fn sym3_eigen_values_of_known_matrices() {
        // [[2,1,0],[1,2,0],[0,0,5]] has eigenvalues 1, 3, 5.
        let (ev, _) = sym3_eigen([[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 5.0]]);
        for (e, want) in ev.iter().zip([1.0, 3.0, 5.0]) {
            assert!((e - want).abs() < 1e-12, "{ev:?}");
        }
        // [[2,-1,0],[-1,2,-1],[0,-1,2]]: 2−√2, 2, 2+√2.
        let (ev, _) = sym3_eigen([[2.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 2.0]]);
        let s = 2f64.sqrt();
        for (e, want) in ev.iter().zip([2.0 - s, 2.0, 2.0 + s]) {
            assert!((e - want).abs() < 1e-12, "{ev:?}");
        }
    }
}
