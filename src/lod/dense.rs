//! Small dense linear algebra: Cholesky solve of a symmetric positive definite system
//! (the eigenvalues of 3×3 covariances are `geom::sym3_eigen`'s).
//!
//! The systems here are at most a few dozen unknowns (ridge regression on a mesh
//! descriptor), so a textbook implementation is enough and avoids a linear-algebra
//! dependency. Cholesky: Golub & Van Loan, *Matrix Computations* (4th ed.),
//! Algorithm 4.2.1.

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
}
