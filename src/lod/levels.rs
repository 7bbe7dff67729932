//! Level ranges, face-count grids and ring sizes (Cretu & Payeur §III.D; METHOD §6.1).
//!
//! The paper builds its copies between 1500 faces and half the input's faces, splits
//! that interval into as many equal sub-ranges as there are levels, and picks the
//! ring size by face count: n = 1 below 3500 faces, 2 for 3500–5500, 3 above.
//!
//! Levels are listed **finest first** (LOD0 = finest, the engines' convention);
//! sub-ranges and error curves are kept **ascending** in face count (coarsest first),
//! the natural order for curves. Level `i` of `k` belongs to sub-range `k − 1 − i`.
//!
//! Inputs too small for the paper's range get a smaller chain instead of an error:
//! below [`SMALL_INPUT`] = 4000 faces (where [1500, F/2] would be empty or under 500
//! faces wide) the range becomes [max(⌈F/8⌉, 4), ⌊F/2⌋], and the number of levels
//! drops until every sub-range is at least 2 faces wide. Meshes with fewer than 8
//! faces are rejected.

use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Lower end of the paper's level range.
pub const MIN_FACES: usize = 1500;

/// Inputs with fewer faces than this get the small-input range (module docs).
pub const SMALL_INPUT: usize = 4000;

/// A closed interval of face counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct FaceRange {
    /// Smallest face count.
    pub lo: usize,
    /// Largest face count.
    pub hi: usize,
}

impl FaceRange {
    /// Width `hi − lo`.
    pub fn width(&self) -> usize {
        self.hi - self.lo
    }
}

/// The level range for an input of `faces` faces: [1500, F/2] or, for small inputs,
/// the smaller range described in the module docs.
pub fn level_range(faces: usize) -> Result<FaceRange> {
    if faces < 8 {
        return Err(Error::input(format!(
            "mesh has {faces} faces; building levels needs at least 8"
        )));
    }
    let hi = faces / 2;
    if faces >= SMALL_INPUT {
        Ok(FaceRange { lo: MIN_FACES, hi })
    } else {
        Ok(FaceRange {
            lo: faces.div_ceil(8).max(4),
            hi,
        })
    }
}

/// How many of `wanted` levels fit in `range` (each sub-range at least 2 faces wide).
pub fn fitting_levels(range: FaceRange, wanted: usize) -> usize {
    wanted.min(range.width() / 2).max(1)
}

/// `k` equal sub-ranges of `range`, ascending; endpoints shared by neighbours are
/// rounded to even face counts.
pub fn sub_ranges(range: FaceRange, k: usize) -> Vec<FaceRange> {
    let step = range.width() as f64 / k as f64;
    let cut = |i: usize| -> usize {
        if i == 0 {
            range.lo
        } else if i == k {
            range.hi
        } else {
            round_even(range.lo as f64 + i as f64 * step).clamp(range.lo, range.hi)
        }
    };
    (0..k)
        .map(|i| FaceRange {
            lo: cut(i),
            hi: cut(i + 1),
        })
        .collect()
}

/// The paper's ring size for a level of `faces` faces.
pub fn paper_ring(faces: usize) -> usize {
    if faces < 3500 {
        1
    } else if faces <= 5500 {
        2
    } else {
        3
    }
}

/// Nearest even number (ties up), at least 2. Closed meshes lose faces two at a time.
pub fn round_even(x: f64) -> usize {
    let x = x.max(0.0);
    ((2.0 * (x / 2.0 + 0.5).floor()) as usize).max(2)
}

/// The snapshot grid used for error curves: `m` evenly spaced even counts in each
/// sub-range's (lo, hi], plus the lowest range's `lo`; ascending and deduplicated.
pub fn grid(ranges: &[FaceRange], m: usize) -> Vec<usize> {
    let mut g = Vec::new();
    if let Some(first) = ranges.first() {
        g.push(first.lo);
    }
    for r in ranges {
        for j in 1..=m {
            let f = round_even(r.lo as f64 + j as f64 / m as f64 * r.width() as f64);
            g.push(f.clamp(r.lo, r.hi));
        }
    }
    g.sort_unstable();
    g.dedup();
    g
}

/// Index of the sub-range that `f` belongs to, with ranges read as [lo₀, hi₀],
/// (lo₁, hi₁], …; `None` outside all of them.
pub fn range_of(ranges: &[FaceRange], f: usize) -> Option<usize> {
    ranges.iter().enumerate().find_map(|(i, r)| {
        let inside = if i == 0 {
            f >= r.lo && f <= r.hi
        } else {
            f > r.lo && f <= r.hi
        };
        inside.then_some(i)
    })
}

/// One level to build.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct LevelSpec {
    /// Target face count.
    pub faces: usize,
    /// Ring size n of the frozen set F_n (0 freezes nothing).
    pub ring: usize,
}

/// Checks explicit face counts (finest first) against an input of `input_faces`.
pub fn check_faces(faces: &[usize], input_faces: usize) -> Result<()> {
    if faces.is_empty() {
        return Err(Error::input("no level face counts given"));
    }
    for w in faces.windows(2) {
        if w[1] >= w[0] {
            return Err(Error::input(format!(
                "level face counts must be strictly decreasing, finest first (got {} then {})",
                w[0], w[1]
            )));
        }
    }
    if faces[0] >= input_faces {
        return Err(Error::input(format!(
            "finest level asks for {} faces but the input has only {input_faces}",
            faces[0]
        )));
    }
    if *faces.last().unwrap() < 2 {
        return Err(Error::input("a level needs at least 2 faces"));
    }
    Ok(())
}

/// Level specs, finest first, for explicit `faces` and optional explicit `rings`
/// (one per level, or one for all); rings default to [`paper_ring`].
pub fn specs(
    faces: &[usize],
    rings: Option<&[usize]>,
    input_faces: usize,
) -> Result<Vec<LevelSpec>> {
    check_faces(faces, input_faces)?;
    let ring_of = |i: usize, f: usize| -> Result<usize> {
        match rings {
            None => Ok(paper_ring(f)),
            Some([one]) => Ok(*one),
            Some(r) if r.len() == faces.len() => Ok(r[i]),
            Some(r) => Err(Error::input(format!(
                "{} ring sizes given for {} levels (give one, or one per level)",
                r.len(),
                faces.len()
            ))),
        }
    };
    let out: Vec<LevelSpec> = faces
        .iter()
        .enumerate()
        .map(|(i, &f)| {
            Ok(LevelSpec {
                faces: f,
                ring: ring_of(i, f)?,
            })
        })
        .collect::<Result<_>>()?;
    // One simplification pass releases rings from fine to coarse, so the frozen sets
    // must shrink (or stay) with the level.
    for w in out.windows(2) {
        if w[1].ring > w[0].ring {
            return Err(Error::input(format!(
                "ring sizes must not grow towards coarser levels (got {} then {})",
                w[0].ring, w[1].ring
            )));
        }
    }
    Ok(out)
}

/// Turns face counts (finest first) into strictly decreasing even counts inside
/// `range`, moving as little as possible: used after decoding predictions.
pub fn make_strictly_decreasing(faces: &mut [usize], range: FaceRange) {
    let k = faces.len();
    for f in faces.iter_mut() {
        *f = (*f).clamp(range.lo, range.hi);
    }
    // From the coarsest up: each finer level at least 2 above the next coarser one.
    for i in (0..k.saturating_sub(1)).rev() {
        if faces[i] < faces[i + 1] + 2 {
            faces[i] = faces[i + 1] + 2;
        }
    }
    // Then cap from the finest down so nothing exceeds the range.
    if k > 0 && faces[0] > range.hi {
        faces[0] = range.hi;
        for i in 1..k {
            if faces[i] + 2 > faces[i - 1] {
                faces[i] = faces[i - 1].saturating_sub(2);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_range_and_sub_ranges() {
        // F = 30 000 (the paper's girl): [1500, 15000], Δ = 3375.
        let r = level_range(30_000).unwrap();
        assert_eq!(
            r,
            FaceRange {
                lo: 1500,
                hi: 15_000
            }
        );
        let s = sub_ranges(r, 4);
        let ends: Vec<(usize, usize)> = s.iter().map(|r| (r.lo, r.hi)).collect();
        // 1500 + 3375 = 4875 → 4876 (ties round up to even), 8250, 11625 → 11626.
        assert_eq!(
            ends,
            vec![(1500, 4876), (4876, 8250), (8250, 11626), (11626, 15000)]
        );
    }

    #[test]
    fn small_inputs_get_a_smaller_chain() {
        // F = 2000: [250, 1000].
        assert_eq!(level_range(2000).unwrap(), FaceRange { lo: 250, hi: 1000 });
        // F = 3002: ⌈3002/8⌉ = 376.
        assert_eq!(level_range(3002).unwrap(), FaceRange { lo: 376, hi: 1501 });
        assert_eq!(level_range(3999).unwrap(), FaceRange { lo: 500, hi: 1999 });
        // From 4000 faces on, the paper's range.
        assert_eq!(level_range(4000).unwrap(), FaceRange { lo: 1500, hi: 2000 });
        // F = 12: [4, 6], one 2-wide sub-range only.
        let r = level_range(12).unwrap();
        assert_eq!(r, FaceRange { lo: 4, hi: 6 });
        assert_eq!(fitting_levels(r, 4), 1);
        assert!(level_range(7).is_err());
    }

    #[test]
    fn rings_follow_the_paper() {
        assert_eq!(paper_ring(1500), 1);
        assert_eq!(paper_ring(3499), 1);
        assert_eq!(paper_ring(3500), 2);
        assert_eq!(paper_ring(5500), 2);
        assert_eq!(paper_ring(5501), 3);
    }

    #[test]
    fn grid_is_even_and_covers_each_range() {
        let s = sub_ranges(FaceRange { lo: 1000, hi: 2000 }, 2);
        assert_eq!(
            grid(&s, 4),
            vec![1000, 1126, 1250, 1376, 1500, 1626, 1750, 1876, 2000]
        );
        assert_eq!(range_of(&s, 1000), Some(0));
        assert_eq!(range_of(&s, 1500), Some(0));
        assert_eq!(range_of(&s, 1502), Some(1));
        assert_eq!(range_of(&s, 2002), None);
    }

    #[test]
    fn explicit_specs_are_checked() {
        let s = specs(&[9000, 5000, 3000], None, 20_000).unwrap();
        assert_eq!(s.iter().map(|l| l.ring).collect::<Vec<_>>(), vec![3, 2, 1]);
        assert!(specs(&[5000, 5000], None, 20_000).is_err());
        assert!(specs(&[20_000, 5000], None, 20_000).is_err());
        assert!(specs(&[9000, 5000], Some(&[1, 2]), 20_000).is_err());
        assert!(specs(&[9000, 5000], Some(&[1, 2, 3]), 20_000).is_err());
        let s = specs(&[9000, 5000], Some(&[2]), 20_000).unwrap();
        assert_eq!(s[1].ring, 2);
    }

    #[test]
    fn strictly_decreasing_fix_moves_little() {
        let r = FaceRange { lo: 100, hi: 200 };
        let mut f = vec![150, 150, 120, 90];
        make_strictly_decreasing(&mut f, r);
        assert_eq!(f, vec![152, 150, 120, 100]);
        let mut f = vec![200, 200, 200];
        make_strictly_decreasing(&mut f, r);
        assert_eq!(f, vec![200, 198, 196]);
    }
}
