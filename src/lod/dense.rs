//! Small dense linear algebra: Cholesky solve of a symmetric positive definite system
//! and the eigenvalues of a symmetric 3×3 matrix.
//!
//! The systems here are at most a few dozen unknowns (ridge regression on a mesh
//! descriptor) and 3×3 covariance matrices, so a textbook implementation is enough
//! and avoids a linear-algebra dependency. Cholesky: Golub & Van Loan, *Matrix
//! Computations* (4th ed.), Algorithm 4.2.1. Eigenvalues: cyclic Jacobi rotations
//! (ibid., Algorithm 8.5.3), which converge quadratically and are exact to rounding
//! for 3×3.

/// Solves `A x = b` for symmetric positive definite `A` (row-major `n × n`, only the
/// lower triangle is read). Returns `None` if `A` is not positive definite.
pub fn cholesky_solve(a: &[f64], n: usize, b: &[f64]) -> Option<Vec<f64>> {
    assert_eq!(a.len(), n * n);
    assert_eq!(b.len(), n);
    let mut l = vec![0.0; n * n];
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= l[j * n + k] * l[j * n + k];
        }
        if d <= 0.0 || !d.is_finite() {
            return None;
        }
        let d = d.sqrt();
        l[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= l[i * n + k] * l[j * n + k];
            }
            l[i * n + j] = s / d;
        }
    }
    // Forward then backward substitution.
    let mut y = b.to_vec();
    for i in 0..n {
        for k in 0..i {
            y[i] -= l[i * n + k] * y[k];
        }
        y[i] /= l[i * n + i];
    }
    for i in (0..n).rev() {
        for k in i + 1..n {
            y[i] -= l[k * n + i] * y[k];
        }
        y[i] /= l[i * n + i];
    }
    Some(y)
}

/// Eigenvalues of a symmetric 3×3 matrix, sorted in decreasing order.
pub fn symmetric_eigenvalues3(m: [[f64; 3]; 3]) -> [f64; 3] {
    let mut a = m;
    for _sweep in 0..50 {
        let off = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
        let scale = a[0][0].powi(2) + a[1][1].powi(2) + a[2][2].powi(2);
        if off <= 1e-30 * scale.max(1e-300) {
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
            // A ← Jᵀ A J with the rotation J in the (p, q) plane.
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
        }
    }
    let mut ev = [a[0][0], a[1][1], a[2][2]];
    ev.sort_by(|x, y| y.total_cmp(x));
    ev
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves_a_hand_made_system() {
        // A = [[4, 2], [2, 3]], b = A·(1, −2) = (0, −4).
        let x = cholesky_solve(&[4.0, 2.0, 2.0, 3.0], 2, &[0.0, -4.0]).unwrap();
        assert!(
            (x[0] - 1.0).abs() < 1e-14 && (x[1] + 2.0).abs() < 1e-14,
            "{x:?}"
        );
    }

    #[test]
    fn cholesky_rejects_an_indefinite_matrix() {
        assert!(cholesky_solve(&[1.0, 2.0, 2.0, 1.0], 2, &[1.0, 1.0]).is_none());
    }

    #[test]
    fn eigenvalues_of_a_known_matrix() {
        // [[2,1,0],[1,2,0],[0,0,5]] has eigenvalues 5, 3, 1.
        let ev = symmetric_eigenvalues3([[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 5.0]]);
        for (e, want) in ev.iter().zip([5.0, 3.0, 1.0]) {
            assert!((e - want).abs() < 1e-12, "{ev:?}");
        }
        // [[2,-1,0],[-1,2,-1],[0,-1,2]]: 2+√2, 2, 2−√2.
        let ev = symmetric_eigenvalues3([[2.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 2.0]]);
        let s = 2f64.sqrt();
        for (e, want) in ev.iter().zip([2.0 + s, 2.0, 2.0 - s]) {
            assert!((e - want).abs() < 1e-12, "{ev:?}");
        }
    }
}
