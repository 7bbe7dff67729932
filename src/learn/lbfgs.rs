//! Limited-memory BFGS minimisation with a backtracking Armijo line search.
//!
//! Reference: J. Nocedal, S. Wright, *Numerical Optimization* (2nd ed., 2006),
//! Algorithm 7.4 (two-loop recursion) and Algorithm 3.1 (backtracking). Outline:
//! keep the last `m` pairs s = x_{k+1} − x_k, y = g_{k+1} − g_k; the search direction
//! is −H g with H the implicit inverse-Hessian estimate built from those pairs and
//! scaled by sᵀy / yᵀy; step length halves until the Armijo condition holds. Pairs with
//! sᵀy ≤ 0 (possible without a Wolfe line search) are skipped, which keeps H positive
//! definite. Deterministic: no randomness, plain sequential floating point.

/// When to stop.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    /// Maximum number of iterations (accepted steps).
    pub max_iterations: usize,
    /// Stop when the largest gradient component falls below this.
    pub gradient_tolerance: f64,
    /// Stop when a step improves the objective by less than this fraction.
    pub relative_tolerance: f64,
    /// Number of correction pairs kept.
    pub memory: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            max_iterations: 500,
            gradient_tolerance: 1e-8,
            relative_tolerance: 1e-12,
            memory: 10,
        }
    }
}

/// Result of a minimisation.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Final objective value.
    pub value: f64,
    /// Iterations done.
    pub iterations: usize,
}

/// Minimises `f` from `x` (overwritten with the minimiser). `f(x, grad)` returns the
/// objective and writes its gradient.
pub fn minimize<F>(x: &mut [f64], mut f: F, opts: &Options) -> Outcome
where
    F: FnMut(&[f64], &mut [f64]) -> f64,
{
    let n = x.len();
    let mut g = vec![0.0; n];
    let mut fx = f(x, &mut g);
    let mut s_hist: Vec<Vec<f64>> = Vec::new();
    let mut y_hist: Vec<Vec<f64>> = Vec::new();
    let mut rho: Vec<f64> = Vec::new();
    let mut d = vec![0.0; n];
    let mut x_new = vec![0.0; n];
    let mut g_new = vec![0.0; n];
    let mut alpha = vec![0.0; opts.memory.max(1)];
    let mut iterations = 0;
    while iterations < opts.max_iterations {
        if max_abs(&g) < opts.gradient_tolerance {
            break;
        }
        // Two-loop recursion: d = −H g.
        d.copy_from_slice(&g);
        for i in (0..s_hist.len()).rev() {
            alpha[i] = rho[i] * dot(&s_hist[i], &d);
            axpy(-alpha[i], &y_hist[i], &mut d);
        }
        let gamma = match (s_hist.last(), y_hist.last()) {
            (Some(s), Some(y)) => dot(s, y) / dot(y, y),
            // First step: a unit-length move along the gradient.
            _ => 1.0 / norm(&g).max(1e-300),
        };
        d.iter_mut().for_each(|v| *v *= gamma);
        for i in 0..s_hist.len() {
            let beta = rho[i] * dot(&y_hist[i], &d);
            axpy(alpha[i] - beta, &s_hist[i], &mut d);
        }
        d.iter_mut().for_each(|v| *v = -*v);
        let mut slope = dot(&g, &d);
        if slope >= 0.0 {
            // Not a descent direction (numerical trouble): restart from steepest descent.
            s_hist.clear();
            y_hist.clear();
            rho.clear();
            let scale = 1.0 / norm(&g).max(1e-300);
            for (di, gi) in d.iter_mut().zip(&g) {
                *di = -gi * scale;
            }
            slope = dot(&g, &d);
        }
        // Backtracking Armijo line search.
        let mut step = 1.0;
        let mut accepted = None;
        for _ in 0..60 {
            for i in 0..n {
                x_new[i] = x[i] + step * d[i];
            }
            let f_new = f(&x_new, &mut g_new);
            if f_new.is_finite() && f_new <= fx + 1e-4 * step * slope {
                accepted = Some(f_new);
                break;
            }
            step *= 0.5;
        }
        let Some(f_new) = accepted else { break };
        iterations += 1;
        let s: Vec<f64> = (0..n).map(|i| x_new[i] - x[i]).collect();
        let y: Vec<f64> = (0..n).map(|i| g_new[i] - g[i]).collect();
        let sy = dot(&s, &y);
        if sy > 1e-12 * norm(&s) * norm(&y) && sy > 0.0 {
            if s_hist.len() == opts.memory.max(1) {
                s_hist.remove(0);
                y_hist.remove(0);
                rho.remove(0);
            }
            s_hist.push(s);
            y_hist.push(y);
            rho.push(1.0 / sy);
        }
        x.copy_from_slice(&x_new);
        g.copy_from_slice(&g_new);
        let improvement = fx - f_new;
        fx = f_new;
        if improvement <= opts.relative_tolerance * fx.abs().max(1e-300) {
            break;
        }
    }
    Outcome {
        value: fx,
        iterations,
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}
fn max_abs(a: &[f64]) -> f64 {
    a.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}
fn axpy(a: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += a * xi;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_minimum_of_the_rosenbrock_function() {
        let mut x = vec![-1.2, 1.0];
        let out = minimize(
            &mut x,
            |x, g| {
                let (a, b) = (x[0], x[1]);
                g[0] = -2.0 * (1.0 - a) - 400.0 * a * (b - a * a);
                g[1] = 200.0 * (b - a * a);
                (1.0 - a).powi(2) + 100.0 * (b - a * a).powi(2)
            },
            &Options::default(),
        );
        assert!(
            (x[0] - 1.0).abs() < 1e-5 && (x[1] - 1.0).abs() < 1e-5,
            "{x:?}"
        );
        assert!(out.value < 1e-10);
    }

    #[test]
    fn solves_a_quadratic_exactly() {
        // f = ½ xᵀ diag(1, 10, 100) x − (1, 1, 1)·x, minimum at (1, 0.1, 0.01).
        let mut x = vec![0.0; 3];
        minimize(
            &mut x,
            |x, g| {
                let d = [1.0, 10.0, 100.0];
                let mut f = 0.0;
                for i in 0..3 {
                    g[i] = d[i] * x[i] - 1.0;
                    f += 0.5 * d[i] * x[i] * x[i] - x[i];
                }
                f
            },
            &Options::default(),
        );
        for (xi, want) in x.iter().zip([1.0, 0.1, 0.01]) {
            assert!((xi - want).abs() < 1e-7, "{x:?}");
        }
    }
}
