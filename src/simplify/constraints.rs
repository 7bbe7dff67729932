//! Collapse safety checks: topology (link condition, valence, boundaries), seams
//! (render-vertex remapping), and geometry (normal flips, slivers).
//!
//! - **Link condition** (Dey, Edelsbrunner et al. 1999; libigl
//!   `edge_collapse_is_valid`): the common neighbours of u and w must be exactly the
//!   vertices opposite the edge (two for an interior edge, one for a boundary edge).
//!   On a manifold this keeps the surface manifold and its genus unchanged. In
//!   addition an interior edge joining two boundary vertices is refused (it would pinch
//!   the surface), and the survivor must keep at least three neighbours (two on a
//!   boundary), which excludes collapsing a tetrahedron or a lone triangle.
//! - **Seams**: a face around the removed vertex w refers to one of w's render copies;
//!   after the collapse it must refer to a copy of u. The copy is read off the faces
//!   on the edge: each copy of w used there maps to the copy of u in the same face.
//!   The map must be defined for every copy of w in w's fan and must be injective
//!   (distinct copies stay distinct): otherwise the collapse would tear or erase a seam.
//! - **Geometry**: every face that survives and moves must keep its orientation
//!   (cos of the normal rotation above a threshold) and must not become a sliver
//!   (quality 4√3·area/Σℓ² below [`MIN_QUALITY`] and worse than before).

use crate::geom::{cross, dot, sub};
/// Faces of worse quality than this are created only if they were already that bad.
pub const MIN_QUALITY: f64 = 0.02;

/// Twice the area vector of a triangle and its quality 4√3·area/Σℓ² in [0, 1].
#[inline]
pub fn normal_and_quality(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> ([f64; 3], f64) {
    let (ab, bc, ca) = (sub(b, a), sub(c, b), sub(a, c));
    let n = cross(ab, sub(c, a));
    let l2 = dot(ab, ab) + dot(bc, bc) + dot(ca, ca);
    let q = if l2 > 0.0 {
        2.0 * 3f64.sqrt() * dot(n, n).sqrt() / l2
    } else {
        0.0
    };
    (n, q)
}

/// Twice the area vector of a triangle and the sum of its squared edge lengths.
#[inline]
fn normal_and_perimeter2(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> ([f64; 3], f64) {
    let (ab, bc, ca) = (sub(b, a), sub(c, b), sub(a, c));
    (
        cross(ab, sub(c, a)),
        dot(ab, ab) + dot(bc, bc) + dot(ca, ca),
    )
}

/// Whether moving one corner of a triangle (`before` → `after`, the other two
/// corners fixed) keeps it oriented and not degenerate. `min_cos` is the smallest
/// allowed cosine between the old and the new normal.
#[inline]
pub fn move_ok(before: [[f64; 3]; 3], after: [[f64; 3]; 3], min_cos: f64) -> bool {
    moved_normal(before, after, min_cos).is_some()
}

/// [`move_ok`], returning the new (unnormalised, twice the area) normal when the move
/// is fine. The old triangle's quality is only computed when the new one is poor.
#[inline]
pub fn moved_normal(before: [[f64; 3]; 3], after: [[f64; 3]; 3], min_cos: f64) -> Option<[f64; 3]> {
    // Quality compared without square roots: q = 2√3·|n|/ℓ², so q < Q ⇔ 12|n|² < Q²ℓ⁴
    // and q₁ < q₀ ⇔ |n₁|²ℓ₀⁴ < |n₀|²ℓ₁⁴ (ℓ² > 0; a zero ℓ² means q = 0).
    let (n1, l1) = normal_and_perimeter2(after[0], after[1], after[2]);
    let a1 = dot(n1, n1);
    let poor = l1 == 0.0 || 12.0 * a1 < MIN_QUALITY * MIN_QUALITY * l1 * l1;
    if poor {
        let (n0, l0) = normal_and_perimeter2(before[0], before[1], before[2]);
        let a0 = dot(n0, n0);
        let worse = if l1 == 0.0 {
            l0 > 0.0 && a0 > 0.0
        } else {
            l0 > 0.0 && a1 * l0 * l0 < a0 * l1 * l1
        };
        if worse {
            return None;
        }
    }
    let n0 = cross(sub(before[1], before[0]), sub(before[2], before[0]));
    let l0 = dot(n0, n0);
    if l0 == 0.0 {
        return (a1 > 0.0 && l1 > 0.0).then_some(n1);
    }
    let d = dot(n0, n1);
    let l1 = a1;
    if l1 == 0.0 {
        return None;
    }
    // d / sqrt(l0 l1) > min_cos, without the square root.
    let ok = if min_cos >= 0.0 {
        d > 0.0 && d * d > min_cos * min_cos * l0 * l1
    } else {
        d > 0.0 || d * d < min_cos * min_cos * l0 * l1
    };
    ok.then_some(n1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flipping_a_triangle_is_refused_moving_within_is_fine() {
        let t = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let inside = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.2, 0.8, 0.1]];
        let flipped = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.3, -1.0, 0.0]];
        let sliver = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 0.001, 0.0]];
        assert!(move_ok(t, inside, 0.0));
        assert!(!move_ok(t, flipped, 0.0));
        assert!(!move_ok(t, sliver, 0.0));
    }

    #[test]
    fn quality_is_one_for_equilateral() {
        let h = 3f64.sqrt() / 2.0;
        let (_, q) = normal_and_quality([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, h, 0.0]);
        assert!((q - 1.0).abs() < 1e-12);
    }
}
