//! The lowest eigenpairs of the Laplace–Beltrami operator: W φ = λ A φ with the
//! cotangent stiffness W and the lumped (barycentric) mass A, φᵀAφ = 1.
//!
//! References: B. Lévy, "Laplace–Beltrami eigenfunctions towards an algorithm that
//! 'understands' geometry", SMI 2006, and B. Vallet, B. Lévy, "Spectral geometry
//! processing with manifold harmonics", Eurographics 2008 (shift-invert on the
//! cotangent Laplacian); R. Grimes, J. Lewis, H. Simon, "A shifted block Lanczos
//! algorithm for solving sparse symmetric generalized eigenproblems", SIAM J. Matrix
//! Anal. Appl. 15(1), 1994 (block Lanczos in shift-invert mode).
//!
//! Outline of [`laplace_spectrum`]:
//! 1. With D = diag(√a) the problem is the standard symmetric one D⁻¹WD⁻¹ y = λ y,
//!    y = Dφ; its smallest eigenvalues are the largest of the shift-inverted operator
//!    Op = D (W − σA)⁻¹ D, θ = 1/(λ − σ), with a small negative shift σ so that
//!    K = W − σA is positive definite (W is only semi-definite: constants are in its
//!    kernel). K is factored once by faer's sparse Cholesky (supernodal, with a
//!    fill-reducing ordering).
//! 2. Block Lanczos on Op from a seeded random block, with full re-orthogonalisation
//!    (classical Gram–Schmidt applied twice, as matrix products) so that clustered and
//!    repeated eigenvalues (a sphere's l(l+1) has multiplicity 2l + 1) are found up to the
//!    block size; the projection coefficients form the block tridiagonal T = QᵀOpQ.
//! 3. Every other block, Rayleigh–Ritz: the dense eigen-decomposition of T (faer); a
//!    Ritz pair's residual is ‖R_last s_last‖. Stop when the `count` largest θ have
//!    residual ≤ `tolerance`·θ, or when the basis reaches its maximum size.
//! 4. λ = σ + 1/θ, φ = D⁻¹ Q s.
//!
//! Small problems (at most `dense_below` vertices) are solved densely instead.

use super::laplacian::MassKind;
use super::Surface;
use crate::{Error, Result};
use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Accum, Mat, MatMut, MatRef, Par, Side};
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

/// Settings of [`laplace_spectrum`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectrumOptions {
    /// Block size of the Lanczos iteration (default 16): eigenvalues repeated up to
    /// this many times are all found.
    pub block: usize,
    /// Relative residual at which a Ritz pair counts as converged (default 1e-8).
    pub tolerance: f64,
    /// The shift σ in the normalised frame (default −0.01; the smallest non-zero
    /// eigenvalue of a unit-extent surface is of order 1 or more).
    pub shift: f64,
    /// Largest basis as a multiple of the number of pairs asked for (default 6).
    pub max_basis: usize,
    /// Solve densely up to this many vertices (default 1200).
    pub dense_below: usize,
    /// Seed of the starting block.
    pub seed: u64,
}

impl Default for SpectrumOptions {
    fn default() -> Self {
        SpectrumOptions {
            block: 16,
            tolerance: 1e-8,
            shift: -0.01,
            max_basis: 6,
            dense_below: 1200,
            seed: 0,
        }
    }
}

/// Eigenpairs of the Laplace–Beltrami operator, eigenvalues ascending, in the
/// normalised frame (a world eigenvalue is the value divided by the extent squared).
#[derive(Debug, Clone)]
pub struct Spectrum {
    /// Eigenvalues λ, ascending.
    pub values: Vec<f64>,
    /// Eigenvectors, `vectors[j]` per weld id (0 at vertices without area),
    /// A-orthonormal.
    pub vectors: Vec<Vec<f64>>,
    /// Size of the Lanczos basis used (0 for a dense solve).
    pub basis: usize,
    /// Whether every pair met the tolerance (always true for a dense solve).
    pub converged: bool,
}

/// The active vertices (positive area), their areas, and the stiffness restricted
/// to them in lower-triangle triplets.
struct Problem {
    active: Vec<u32>,
    area: Vec<f64>,
    lower: Vec<(u32, u32, f64)>,
}

fn problem(surf: &Surface) -> Problem {
    let w = surf.cotan_laplacian();
    let a = surf.vertex_areas(MassKind::Barycentric);
    let mut slot = vec![u32::MAX; a.len()];
    let mut active = Vec::new();
    for &v in &surf.vertices {
        if a[v as usize] > 0.0 {
            slot[v as usize] = active.len() as u32;
            active.push(v);
        }
    }
    let mut lower = Vec::new();
    for (i, &v) in active.iter().enumerate() {
        let (cols, vals) = w.row(v as usize);
        for (&c, &x) in cols.iter().zip(vals) {
            let j = slot[c as usize];
            if j != u32::MAX && (j as usize) <= i {
                lower.push((i as u32, j, x));
            }
        }
    }
    let area = active.iter().map(|&v| a[v as usize]).collect();
    Problem {
        active,
        area,
        lower,
    }
}

/// The `count` lowest eigenpairs (fewer when the surface has fewer vertices).
pub fn laplace_spectrum(surf: &Surface, count: usize, opts: &SpectrumOptions) -> Result<Spectrum> {
    if !(opts.shift < 0.0 && opts.shift.is_finite()) {
        return Err(Error::input(format!(
            "spectrum: the shift must be negative, got {}",
            opts.shift
        )));
    }
    let p = problem(surf);
    let n = p.active.len();
    let count = count.min(n);
    if count == 0 {
        return Err(Error::input("spectrum: no vertex with area"));
    }
    let (values, y, basis, converged) = if n <= opts.dense_below.max(2 * count) {
        let (l, y) = dense(&p, count)?;
        (l, y, 0, true)
    } else {
        lanczos(&p, count, opts)?
    };
    // φ = D⁻¹ y, scattered back to weld ids.
    let slots = surf.slot_count();
    let vectors = (0..values.len())
        .map(|j| {
            let mut phi = vec![0.0; slots];
            for (i, &v) in p.active.iter().enumerate() {
                phi[v as usize] = y[(i, j)] / p.area[i].sqrt();
            }
            phi
        })
        .collect();
    Ok(Spectrum {
        values,
        vectors,
        basis,
        converged,
    })
}

/// Dense solve of D⁻¹WD⁻¹ y = λ y: the lowest `count` pairs.
fn dense(p: &Problem, count: usize) -> Result<(Vec<f64>, Mat<f64>)> {
    let n = p.active.len();
    let d: Vec<f64> = p.area.iter().map(|a| 1.0 / a.sqrt()).collect();
    let mut s = Mat::<f64>::zeros(n, n);
    for &(i, j, x) in &p.lower {
        let (i, j) = (i as usize, j as usize);
        let v = x * d[i] * d[j];
        s[(i, j)] = v;
        s[(j, i)] = v;
    }
    let evd = s
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| Error::input(format!("spectrum: dense eigen-solve failed: {e:?}")))?;
    let vals: Vec<f64> = (0..count).map(|j| evd.S()[j]).collect();
    let vecs = Mat::from_fn(n, count, |i, j| evd.U()[(i, j)]);
    Ok((vals, vecs))
}

/// Block Lanczos in shift-invert mode (module docs); returns the pairs of the
/// standard problem (y vectors), the basis size and whether all converged.
fn lanczos(
    p: &Problem,
    count: usize,
    opts: &SpectrumOptions,
) -> Result<(Vec<f64>, Mat<f64>, usize, bool)> {
    let n = p.active.len();
    let sigma = opts.shift;
    let triplets: Vec<Triplet<u32, u32, f64>> = p
        .lower
        .iter()
        .map(|&(i, j, x)| {
            Triplet::new(
                i,
                j,
                if i == j {
                    x - sigma * p.area[i as usize]
                } else {
                    x
                },
            )
        })
        .collect();
    let k = SparseColMat::<u32, f64>::try_new_from_triplets(n, n, &triplets)
        .map_err(|e| Error::input(format!("spectrum: sparse matrix: {e:?}")))?;
    let t0 = std::time::Instant::now();
    let llt = k
        .sp_cholesky(Side::Lower)
        .map_err(|e| Error::input(format!("spectrum: Cholesky factorisation failed: {e:?}")))?;
    let t_factor = t0.elapsed().as_secs_f64();
    let (mut t_solve, mut t_orth, mut t_ritz) = (0.0, 0.0, 0.0);
    let d: Vec<f64> = p.area.iter().map(|a| a.sqrt()).collect();
    let b = opts.block.clamp(1, n);
    let max_dim = (opts.max_basis.max(2) * count + 2 * b).min(n);
    let first_check = (2 * count + 2 * b).min(max_dim);
    // Basis Q (n × max_dim, column-major), T = QᵀOpQ (max_dim × max_dim).
    let mut q = vec![0.0f64; n * max_dim];
    let mut t = vec![0.0f64; max_dim * max_dim];
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed ^ 0x5eed_1a9c_2e05_0001);
    let mut block = vec![0.0f64; n * b];
    for x in block.iter_mut() {
        *x = (rng.next_u32() as f64 / u32::MAX as f64) * 2.0 - 1.0;
    }
    let mut r_prev = vec![0.0f64; b * b];
    let mut dim = 0;
    orthonormalise(&q, 0, n, &mut block, b, &mut r_prev, &mut rng);
    q[..n * b].copy_from_slice(&block);
    dim += b;
    let mut last_r = vec![0.0f64; b * b];
    let mut result = None;
    loop {
        let j0 = dim - b;
        // W = Op(Q_j) = D K⁻¹ D Q_j.
        let ts = std::time::Instant::now();
        for c in 0..b {
            for i in 0..n {
                block[c * n + i] = q[(j0 + c) * n + i] * d[i];
            }
        }
        // The block's columns are independent right-hand sides: two halves in parallel.
        let half = b / 2;
        let (left, right) = block.split_at_mut(n * half);
        rayon::join(
            || {
                if half > 0 {
                    llt.solve_in_place(MatMut::from_column_major_slice_mut(left, n, half));
                }
            },
            || llt.solve_in_place(MatMut::from_column_major_slice_mut(right, n, b - half)),
        );
        for c in 0..b {
            for i in 0..n {
                block[c * n + i] *= d[i];
            }
        }
        t_solve += ts.elapsed().as_secs_f64();
        let ts = std::time::Instant::now();
        // Full re-orthogonalisation against Q_0..Q_j, twice; the coefficients are
        // column block j of T.
        let mut h = vec![0.0f64; dim * b];
        for _ in 0..2 {
            let qm = MatRef::from_column_major_slice(&q[..n * dim], n, dim);
            let hp = qt_w(qm, MatRef::from_column_major_slice(&block, n, b));
            sub_qh(
                qm,
                MatMut::from_column_major_slice_mut(&mut block, n, b),
                hp.as_ref(),
            );
            for c in 0..b {
                for r in 0..dim {
                    h[c * dim + r] += hp[(r, c)];
                }
            }
        }
        // Column block j of T's upper triangle (stored column-major).
        for c in 0..b {
            for r in 0..=j0 + c {
                t[(j0 + c) * max_dim + r] = h[c * dim + r];
            }
        }
        let full = dim + b > max_dim;
        // The next block: orthonormalise W (R: its coefficients, T's subdiagonal block).
        if !full {
            orthonormalise(&q, dim, n, &mut block, b, &mut last_r, &mut rng);
        } else {
            // Only the residual coupling is needed: R of W without extending Q.
            let mut tmp = block.clone();
            orthonormalise(&q, dim, n, &mut tmp, b, &mut last_r, &mut rng);
        }
        t_orth += ts.elapsed().as_secs_f64();
        if dim >= first_check && ((dim - first_check) / b) % 2 == 0 || full {
            let ts = std::time::Instant::now();
            let (vals, s, ok) = ritz(&t, max_dim, dim, b, &last_r, count, opts.tolerance);
            t_ritz += ts.elapsed().as_secs_f64();
            if ok || full {
                result = Some((vals, s, ok));
            }
        }
        if let Some((theta, s, ok)) = result {
            // λ = σ + 1/θ, ascending; y = Q s.
            let qm = MatRef::from_column_major_slice(&q[..n * dim], n, dim);
            let mut y = Mat::<f64>::zeros(n, count);
            faer::linalg::matmul::matmul(y.as_mut(), Accum::Replace, qm, s.as_ref(), 1.0, Par::Seq);
            let vals = theta.iter().map(|&th| sigma + 1.0 / th).collect();
            if !ok {
                log::warn!("spectrum: {count} eigenpairs not all converged with a basis of {dim}");
            }
            log::debug!(
                "spectrum: n {n}, basis {dim}, factor {t_factor:.3} s, solves {t_solve:.3} s, \
                 orthogonalisation {t_orth:.3} s, Rayleigh-Ritz {t_ritz:.3} s"
            );
            return Ok((vals, y, dim, ok));
        }
        // (T's block above the diagonal, Q_jᵀ Op Q_{j+1}, comes with the next block's
        // coefficients.)
        q[dim * n..(dim + b) * n].copy_from_slice(&block);
        dim += b;
    }
}

/// Rows per task of the parallel products (a fixed split of the rows, so the sums
/// do not depend on the thread count).
const ROWS: usize = 4096;

/// Qᵀ W, the rows split in halves recursively and the partial products added in a
/// fixed order.
fn qt_w(q: MatRef<'_, f64>, w: MatRef<'_, f64>) -> Mat<f64> {
    if q.nrows() <= ROWS {
        let mut h = Mat::<f64>::zeros(q.ncols(), w.ncols());
        faer::linalg::matmul::matmul(h.as_mut(), Accum::Replace, q.transpose(), w, 1.0, Par::Seq);
        return h;
    }
    let mid = q.nrows() / 2;
    let (qa, qb) = q.split_at_row(mid);
    let (wa, wb) = w.split_at_row(mid);
    let (mut a, b) = rayon::join(|| qt_w(qa, wa), || qt_w(qb, wb));
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            a[(i, j)] += b[(i, j)];
        }
    }
    a
}

/// W −= Q H, by row blocks in parallel.
fn sub_qh(q: MatRef<'_, f64>, w: MatMut<'_, f64>, h: MatRef<'_, f64>) {
    if q.nrows() <= ROWS {
        faer::linalg::matmul::matmul(w, Accum::Add, q, h, -1.0, Par::Seq);
        return;
    }
    let mid = q.nrows() / 2;
    let (qa, qb) = q.split_at_row(mid);
    let (wa, wb) = w.split_at_row_mut(mid);
    rayon::join(|| sub_qh(qa, wa, h), || sub_qh(qb, wb, h));
}

/// Orthonormalises the `b` columns of `block` against the first `dim` columns of `q`
/// and among themselves (modified Gram–Schmidt, twice); `r` (b × b, column-major)
/// receives the coefficients of the block in the new basis. A column that vanishes
/// (the Krylov space became invariant) is replaced by a random one, with a zero
/// coefficient.
fn orthonormalise(
    q: &[f64],
    dim: usize,
    n: usize,
    block: &mut [f64],
    b: usize,
    r: &mut [f64],
    rng: &mut ChaCha8Rng,
) {
    r.iter_mut().for_each(|x| *x = 0.0);
    let dot = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(a, b)| a * b).sum::<f64>();
    for c in 0..b {
        let norm0 = dot(&block[c * n..(c + 1) * n], &block[c * n..(c + 1) * n]).sqrt();
        for _pass in 0..2 {
            for p in 0..c {
                let (done, rest) = block.split_at_mut(c * n);
                let col = &mut rest[..n];
                let prev = &done[p * n..(p + 1) * n];
                let h = dot(prev, col);
                for i in 0..n {
                    col[i] -= h * prev[i];
                }
                r[c * b + p] += h;
            }
        }
        let col = &mut block[c * n..(c + 1) * n];
        let mut nrm = dot(col, col).sqrt();
        if nrm.is_nan() || nrm <= 1e-10 * norm0.max(f64::MIN_POSITIVE) {
            // Invariant subspace: continue with a random direction orthogonal to all.
            for x in col.iter_mut() {
                *x = (rng.next_u32() as f64 / u32::MAX as f64) * 2.0 - 1.0;
            }
            for _pass in 0..2 {
                for p in 0..dim {
                    let prev = &q[p * n..(p + 1) * n];
                    let h = dot(prev, col);
                    for i in 0..n {
                        col[i] -= h * prev[i];
                    }
                }
            }
            let (done, rest) = block.split_at_mut(c * n);
            let col = &mut rest[..n];
            for _pass in 0..2 {
                for p in 0..c {
                    let prev = &done[p * n..(p + 1) * n];
                    let h = dot(prev, col);
                    for i in 0..n {
                        col[i] -= h * prev[i];
                    }
                }
            }
            nrm = dot(col, col).sqrt();
            r[c * b + c] = 0.0;
            col.iter_mut().for_each(|x| *x /= nrm);
            continue;
        }
        r[c * b + c] = nrm;
        col.iter_mut().for_each(|x| *x /= nrm);
    }
}

/// Rayleigh–Ritz on the leading `dim` × `dim` part of T (upper triangle and diagonal
/// blocks filled, mirrored here): the `count` largest θ (returned ascending in λ, i.e.
/// descending in θ), their vectors in the basis, and whether all have residual
/// ‖R s_last‖ ≤ tol·θ.
fn ritz(
    t: &[f64],
    stride: usize,
    dim: usize,
    b: usize,
    r: &[f64],
    count: usize,
    tol: f64,
) -> (Vec<f64>, Mat<f64>, bool) {
    let tm = Mat::from_fn(dim, dim, |i, j| {
        let (lo, hi) = if i <= j { (i, j) } else { (j, i) };
        t[hi * stride + lo]
    });
    let Ok(evd) = tm.self_adjoint_eigen(Side::Lower) else {
        return (Vec::new(), Mat::zeros(dim, 0), false);
    };
    let count = count.min(dim);
    let mut theta = Vec::with_capacity(count);
    let mut s = Mat::<f64>::zeros(dim, count);
    let mut ok = true;
    for j in 0..count {
        let col = dim - 1 - j;
        let th = evd.S()[col];
        theta.push(th);
        for i in 0..dim {
            s[(i, j)] = evd.U()[(i, col)];
        }
        // Residual: ‖R s_last‖ with s_last the last block's entries.
        let mut res = 0.0f64;
        for row in 0..b {
            let mut x = 0.0;
            for c in row..b {
                // R is upper triangular: entry (row, c) is r[c * b + row].
                x += r[c * b + row] * s[(dim - b + c, j)];
            }
            res += x * x;
        }
        if res.sqrt() > tol * th.abs() {
            ok = false;
        }
    }
    (theta, s, ok)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::shapes;

    #[test]
    fn lanczos_agrees_with_a_dense_solve() {
        let (m, _) = shapes::creature(3);
        let s = Surface::new(&m).unwrap();
        let dense = laplace_spectrum(&s, 40, &SpectrumOptions::default()).unwrap();
        assert_eq!(dense.basis, 0);
        let opts = SpectrumOptions {
            dense_below: 0,
            block: 8,
            ..SpectrumOptions::default()
        };
        let lz = laplace_spectrum(&s, 40, &opts).unwrap();
        assert!(lz.basis > 0 && lz.converged);
        let a = s.vertex_areas(MassKind::Barycentric);
        for j in 0..40 {
            let (x, y) = (dense.values[j], lz.values[j]);
            assert!((x - y).abs() <= 1e-9 * x.abs().max(1.0), "{j}: {x} vs {y}");
            // Same eigenvector up to sign (the creature's spectrum is simple), and
            // A-normalised.
            let dot: f64 = (0..a.len())
                .map(|v| a[v] * dense.vectors[j][v] * lz.vectors[j][v])
                .sum();
            assert!((dot.abs() - 1.0).abs() < 1e-6, "{j}: {dot}");
        }
        assert!(dense.values[0].abs() < 1e-9);
        assert!(dense.values.windows(2).all(|w| w[0] <= w[1]));
    }

    #[test]
    fn sphere_spectrum_is_l_times_l_plus_one_with_multiplicity() {
        // Unit sphere: eigenvalues l(l+1), each 2l+1 times (within 2 %: the level-4
        // discretisation puts l = 6 about 1.5 % low). The frame's unit is the
        // extent (the diameter 2), so world values are the frame values / 4.
        let m = shapes::icosphere(4, 1.0);
        let s = Surface::new(&m).unwrap();
        let opts = SpectrumOptions {
            dense_below: 0,
            ..SpectrumOptions::default()
        };
        let sp = laplace_spectrum(&s, 49, &opts).unwrap();
        assert!(sp.converged);
        let mut j = 0;
        for l in 0..7u32 {
            let want = (l * (l + 1)) as f64;
            for _ in 0..2 * l + 1 {
                let got = sp.values[j] / (s.extent * s.extent);
                assert!(
                    (got - want).abs() <= 0.02 * want + 1e-9,
                    "eigenvalue {j}: {got}, want {want}"
                );
                j += 1;
            }
        }
    }
}
