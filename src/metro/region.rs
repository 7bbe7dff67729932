//! Membership test "within `radius` of any of these points", for region-restricted
//! errors.
//!
//! A uniform hash grid with cell size ≥ `radius`: a query looks at the 27 cells around
//! its own and compares squared distances exactly.

use super::bvh::{dist2, V3};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// A region of interest: every point within `radius` of one of `centers`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Region {
    /// Centre points (e.g. interest points).
    pub centers: Vec<[f64; 3]>,
    /// Radius, in mesh units, ≥ 0.
    pub radius: f64,
}

/// The prepared membership test.
#[derive(Debug, Clone)]
pub(crate) struct RegionIndex {
    cell: f64,
    r2: f64,
    lo: V3,
    hi: V3,
    grid: HashMap<[i64; 3], Vec<u32>>,
    centers: Vec<V3>,
}

impl RegionIndex {
    pub(crate) fn new(region: &Region) -> Result<RegionIndex> {
        if !(region.radius.is_finite() && region.radius >= 0.0) {
            return Err(Error::input(format!(
                "region radius must be a finite number ≥ 0, got {}",
                region.radius
            )));
        }
        if let Some(i) = region
            .centers
            .iter()
            .position(|c| c.iter().any(|x| !x.is_finite()))
        {
            return Err(Error::input(format!(
                "region center {i} has a NaN or infinite coordinate"
            )));
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for c in &region.centers {
            for k in 0..3 {
                lo[k] = lo[k].min(c[k] - region.radius);
                hi[k] = hi[k].max(c[k] + region.radius);
            }
        }
        let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
        // Cells no smaller than the radius (so 27 cells suffice) and not so small that
        // a zero radius makes cell coordinates overflow.
        let cell = region.radius.max(extent * 1e-6).max(f64::MIN_POSITIVE);
        let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
        for (i, c) in region.centers.iter().enumerate() {
            grid.entry(key(*c, cell)).or_default().push(i as u32);
        }
        Ok(RegionIndex {
            cell,
            r2: region.radius * region.radius,
            lo,
            hi,
            grid,
            centers: region.centers.clone(),
        })
    }

    #[inline]
    pub(crate) fn contains(&self, p: V3) -> bool {
        if (0..3).any(|k| p[k] < self.lo[k] || p[k] > self.hi[k]) {
            return false;
        }
        let [x, y, z] = key(p, self.cell);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = self.grid.get(&[x + dx, y + dy, z + dz]) {
                        if list
                            .iter()
                            .any(|&i| dist2(p, self.centers[i as usize]) <= self.r2)
                        {
                            return true;
                        }
                    }
                }
            }
        }
        false
    }
}

#[inline]
fn key(p: V3, cell: f64) -> [i64; 3] {
    p.map(|x| (x / cell).floor() as i64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn membership_is_a_closed_ball_union() {
        let r = RegionIndex::new(&Region {
            centers: vec![[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]],
            radius: 1.0,
        })
        .unwrap();
        assert!(r.contains([1.0, 0.0, 0.0])); // on the sphere
        assert!(r.contains([0.6, 0.6, 0.0]));
        assert!(!r.contains([0.8, 0.8, 0.0])); // |p| ≈ 1.13
        assert!(r.contains([9.5, 0.3, -0.2]));
        assert!(!r.contains([5.0, 0.0, 0.0]));
    }

    #[test]
    fn bad_regions_are_rejected() {
        assert!(RegionIndex::new(&Region {
            centers: vec![],
            radius: -1.0
        })
        .is_err());
        assert!(RegionIndex::new(&Region {
            centers: vec![[f64::NAN, 0.0, 0.0]],
            radius: 1.0
        })
        .is_err());
        let empty = RegionIndex::new(&Region {
            centers: vec![],
            radius: 1.0,
        })
        .unwrap();
        assert!(!empty.contains([0.0; 3]));
    }
}
