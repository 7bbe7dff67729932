//! Where the merged vertex of a collapse goes (QSlim 2.1 `compute_target_placement`,
//! policy MX_PLACE_OPTIMAL, with scale-independent tests).
//!
//! 1. The minimiser of Q̄ = Q_u + Q_w when A is regular (relative test, see
//!    [`Quadric::optimum`]) and the point is not absurdly far from the edge (more than
//!    `FAR` edge lengths from its midpoint, which only happens for nearly singular
//!    systems and would create long spikes), and every coordinate fits an `f32` (the
//!    output's precision: near its largest values the optimum can lie past it).
//! 2. Else the minimiser on the segment u–w, when dᵀAd is not negligible.
//! 3. Else the best of u, w and the midpoint.
//!
//! A *half-edge* collapse (one end frozen) has no choice: the frozen end stays.

use super::quadric::Quadric;
use crate::geom::{dot, sub};

/// Farthest the optimal point may be from the edge midpoint, in edge lengths.
const FAR: f64 = 2.0;

/// The placement of the merged vertex and its cost Q̄(v̄).
#[inline]
pub fn place(q: &Quadric, u: [f64; 3], w: [f64; 3]) -> ([f64; 3], f64) {
    let d = sub(u, w);
    let len2 = dot(d, d);
    let mid = [
        0.5 * (u[0] + w[0]),
        0.5 * (u[1] + w[1]),
        0.5 * (u[2] + w[2]),
    ];
    if let Some(v) = q.optimum() {
        let off = sub(v, mid);
        let fits = v.iter().all(|c| c.abs() <= f32::MAX as f64);
        if dot(off, off) <= FAR * FAR * len2 && fits {
            return (v, q.eval(v));
        }
    }
    let ad = q.a_mul(d);
    let dad = dot(d, ad);
    if dad > 1e-12 * q.trace() * len2 && dad > 0.0 {
        let aw = q.a_mul(w);
        let b = [q.0[6], q.0[7], q.0[8]];
        let a = (-(dot(d, aw) + dot(b, d)) / dad).clamp(0.0, 1.0);
        let v = [w[0] + a * d[0], w[1] + a * d[1], w[2] + a * d[2]];
        return (v, q.eval(v));
    }
    let (eu, ew, em) = (q.eval(u), q.eval(w), q.eval(mid));
    if em < eu && em < ew {
        (mid, em)
    } else if eu <= ew {
        (u, eu)
    } else {
        (w, ew)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_quadric_falls_back_to_the_segment_or_endpoints() {
        // Single plane z = 0: every point of the segment costs 0; A is singular and
        // dᵀAd = 0 for an in-plane edge, so the best of u, w, midpoint wins: u (tie).
        let q = Quadric::from_plane([0.0, 0.0, 1.0], 0.0, 1.0);
        let (v, c) = place(&q, [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
        assert_eq!((v, c), ([0.0, 0.0, 0.0], 0.0));
    }

    #[test]
    fn an_optimum_past_the_f32_range_falls_back_to_the_segment() {
        // Planes x = 0 and y = 0 and z = c with c beyond f32::MAX: the optimum (0, 0, c)
        // is 1 edge length from the edge's midpoint (within FAR) but cannot be stored.
        let c = 1.5 * f32::MAX as f64;
        let q = Quadric::from_plane([1.0, 0.0, 0.0], 0.0, 1.0)
            .add(&Quadric::from_plane([0.0, 1.0, 0.0], 0.0, 1.0))
            .add(&Quadric::from_plane([0.0, 0.0, 1.0], -c, 1.0));
        let top = f32::MAX as f64;
        let (v, _) = place(&q, [0.0, 0.0, 0.0], [0.0, 0.0, top]);
        assert!(q.optimum().is_some_and(|o| o[2] > top));
        assert_eq!(v, [0.0, 0.0, top]);
    }

    #[test]
    fn segment_minimiser_for_a_crease() {
        // Planes x = 0 and y = 0 (a crease along z); the edge from (1,1,0) to (-1,-1,2)
        // crosses the crease line at its midpoint (0,0,1).
        let q = Quadric::from_plane([1.0, 0.0, 0.0], 0.0, 1.0).add(&Quadric::from_plane(
            [0.0, 1.0, 0.0],
            0.0,
            1.0,
        ));
        let (v, c) = place(&q, [1.0, 1.0, 0.0], [-1.0, -1.0, 2.0]);
        assert!(c.abs() < 1e-12);
        assert!((v[0]).abs() < 1e-12 && (v[1]).abs() < 1e-12 && (v[2] - 1.0).abs() < 1e-12);
    }
}
