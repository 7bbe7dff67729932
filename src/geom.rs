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

#[cfg(test)]
mod tests {
    use super::*;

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
}
