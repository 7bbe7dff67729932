//! Interest-point detectors: a common interface and the neural gas detector of the paper.
//!
//! A [`Detector`] turns a mesh into a [`Detection`]: interest points given as indices of
//! input vertices (in the input file's vertex order, deduplicated and sorted) with their
//! positions, plus whatever diagnostic map the detector produces (the trained node map for
//! the neural gas), the parameters it ran with (as JSON) and the time it took.
//! Every detector plugs into `densify detect`, `densify ipbench` and the LOD pipeline the
//! same way; [`by_name`] builds one from its command-line name.
//!
//! - [`ng`]: neural gas on a sparse cloud, density test on the tessellated node map
//!   (Cretu/Payeur), the default detector.
//! - [`random`]: a seeded uniform choice of vertices, the baseline of the benchmark.
//! - the comparison detectors of the paper's §IV, one file each: [`ms`] (mesh
//!   saliency), [`sp`] (salient points), [`harris`] (Harris 3D, `3dh`), [`sift`]
//!   (3D-SIFT, `3ds`), [`sdc`] (scale-dependent corners), [`hks`] (heat kernel
//!   signature maxima).
//! - [`sampling`]: sparse clouds (U1, U2) and dense deterministic surface samples.
//! - [`graph`]: tessellation of the node map (competitive Hebbian graph, 2D Delaunay) and the
//!   interest-node rules.
//! - [`map`]: nearest-vertex mapping of points to the mesh.
//! - [`grid`]: exact 1- and 2-nearest-neighbour search and radius queries on a uniform
//!   grid.
//! - [`surface`]: the shared differential-geometry blocks (normals, cotangent
//!   Laplacian and areas, curvatures, Gaussian neighbourhood averages, geodesics,
//!   local maxima over k-rings) in a scale- and rotation-free frame.

pub mod features;
pub mod graph;
pub mod grid;
pub mod harris;
pub mod hks;
pub mod learned;
pub mod map;
pub mod ms;
pub mod ng;
pub mod random;
pub mod sampling;
pub mod sdc;
pub mod sift;
pub mod sp;
pub mod surface;

use crate::{Error, Mesh, Result};
use serde::{Deserialize, Serialize};

pub use harris::{HarrisDetector, HarrisOptions};
pub use hks::{HksDetector, HksOptions};
pub use learned::{LearnedDetector, LearnedOptions};
pub use ms::{MsDetector, MsOptions};
pub use ng::{NgDetector, NgOptions};
pub use random::RandomDetector;
pub use sdc::{SdcDetector, SdcOptions};
pub use sift::{SiftDetector, SiftOptions};
pub use sp::{SpDetector, SpOptions};

/// The result of running a detector on a mesh.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Detection {
    /// Name of the detector (`"ng"`, `"random"`, ...).
    pub detector: String,
    /// The parameters the detector ran with, after defaults and clamping.
    pub params: serde_json::Value,
    /// Interest points: positions of [`Detection::vertices`], in the same order.
    pub points: Vec<[f32; 3]>,
    /// Interest vertices: indices into the input file's vertices (weld ids, so never a seam
    /// copy), sorted ascending and without repeats.
    pub vertices: Vec<u32>,
    /// The detector's map, for pictures and debugging: the trained neural gas nodes
    /// (empty for detectors without one).
    pub nodes: Vec<[f32; 3]>,
    /// Indices into [`Detection::nodes`] of the nodes that were marked as interesting.
    pub interest_nodes: Vec<u32>,
    /// Per-vertex importance in [0, 1], indexed like `mesh.positions` (seam copies
    /// carry their weld root's value, unreferenced vertices 0), for weighting a
    /// simplification; empty when the detector has no such field (`ng`, `random`).
    /// Mesh saliency gives its normalised saliency; other detectors their response
    /// where it is meaningful (see each detector's docs).
    pub field: Vec<f32>,
    /// Wall-clock seconds the detection took.
    pub seconds: f64,
    /// Seconds per stage, in order (for profiles; empty when the detector has no stages).
    pub stages: Vec<(String, f64)>,
}

impl Detection {
    /// A detection of the caller's vertices (indices into `mesh`'s vertices): checked
    /// against the mesh, mapped to their weld roots, sorted and deduplicated.
    pub fn from_vertices(mesh: &Mesh, vertices: &[u32]) -> Result<Detection> {
        let n = mesh.positions.len();
        if let Some(&v) = vertices.iter().find(|&&v| v as usize >= n) {
            return Err(Error::input(format!(
                "interest vertex {v} is out of range: the mesh has {n} vertices"
            )));
        }
        let mut v: Vec<u32> = vertices.iter().map(|&v| mesh.weld_id(v)).collect();
        v.sort_unstable();
        v.dedup();
        let params = serde_json::json!({ "count": v.len() });
        Ok(Detection::with_vertices("given", params, mesh, v))
    }

    /// Builds `points` from `vertices` (which must already be sorted and unique).
    pub(crate) fn with_vertices(
        detector: &str,
        params: serde_json::Value,
        mesh: &Mesh,
        vertices: Vec<u32>,
    ) -> Detection {
        let points = vertices
            .iter()
            .map(|&v| mesh.positions[v as usize])
            .collect();
        Detection {
            detector: detector.to_string(),
            params,
            points,
            vertices,
            nodes: Vec::new(),
            interest_nodes: Vec::new(),
            field: Vec::new(),
            seconds: 0.0,
            stages: Vec::new(),
        }
    }
}

/// An interest-point detector.
pub trait Detector {
    /// Short name used on the command line and in outputs.
    fn name(&self) -> &str;
    /// Runs the detector. Fails with [`Error::Input`] on a mesh it cannot work on.
    fn detect(&self, mesh: &Mesh) -> Result<Detection>;
}

/// Names accepted by [`by_name`] and [`DetectorSpec::from_name`].
pub const DETECTORS: &[&str] = &[
    "ng", "random", "ms", "sp", "3dh", "3ds", "sdc", "hks", "learned",
];

/// A detector and its options, as a value (for the LOD builder, the command line and
/// the C ABI). [`DetectorSpec::build`] makes the detector.
#[derive(Debug, Clone, PartialEq)]
pub enum DetectorSpec {
    /// The neural gas (the default).
    Ng(NgOptions),
    /// `count` seeded random vertices.
    Random {
        /// How many vertices.
        count: usize,
        /// Seed of the choice.
        seed: u64,
    },
    /// Mesh saliency.
    Ms(MsOptions),
    /// Salient points.
    Sp(SpOptions),
    /// Harris 3D.
    Harris(HarrisOptions),
    /// 3D-SIFT.
    Sift(SiftOptions),
    /// Scale-dependent corners.
    Sdc(SdcOptions),
    /// Heat kernel signature maxima.
    Hks(HksOptions),
    /// The learned scorer's peaks and field (with the embedded scorer).
    Learned(LearnedOptions),
}

impl Default for DetectorSpec {
    fn default() -> Self {
        DetectorSpec::Ng(NgOptions::default())
    }
}

impl From<NgOptions> for DetectorSpec {
    fn from(o: NgOptions) -> Self {
        DetectorSpec::Ng(o)
    }
}

impl DetectorSpec {
    /// The detector `name` ([`DETECTORS`]) with default options, the given seed (ng,
    /// random) and count (random), and `options`, when given, as a JSON object of
    /// option fields that override the defaults (unknown fields are errors).
    pub fn from_name(
        name: &str,
        seed: u64,
        random_count: usize,
        options: Option<&serde_json::Value>,
    ) -> Result<DetectorSpec> {
        fn parse<T: serde::de::DeserializeOwned + Default>(
            name: &str,
            v: Option<&serde_json::Value>,
        ) -> Result<T> {
            match v {
                None => Ok(T::default()),
                Some(v) => serde_json::from_value(v.clone())
                    .map_err(|e| Error::input(format!("{name} options: {e}"))),
            }
        }
        Ok(match name {
            "ng" => DetectorSpec::Ng(match options {
                None => NgOptions {
                    seed,
                    ..NgOptions::default()
                },
                Some(_) => parse(name, options)?,
            }),
            "random" => {
                if options.is_some() {
                    return Err(Error::input(
                        "random has no options (use its count and seed)",
                    ));
                }
                DetectorSpec::Random {
                    count: random_count,
                    seed,
                }
            }
            "ms" => DetectorSpec::Ms(parse(name, options)?),
            "sp" => DetectorSpec::Sp(parse(name, options)?),
            "3dh" => DetectorSpec::Harris(parse(name, options)?),
            "3ds" => DetectorSpec::Sift(parse(name, options)?),
            "sdc" => DetectorSpec::Sdc(parse(name, options)?),
            "hks" => DetectorSpec::Hks(parse(name, options)?),
            "learned" => DetectorSpec::Learned(parse(name, options)?),
            other => {
                return Err(Error::input(format!(
                    "unknown detector {other:?} (known: {})",
                    DETECTORS.join(", ")
                )))
            }
        })
    }

    /// The detector's command-line name.
    pub fn name(&self) -> &'static str {
        match self {
            DetectorSpec::Ng(_) => "ng",
            DetectorSpec::Random { .. } => "random",
            DetectorSpec::Ms(_) => "ms",
            DetectorSpec::Sp(_) => "sp",
            DetectorSpec::Harris(_) => "3dh",
            DetectorSpec::Sift(_) => "3ds",
            DetectorSpec::Sdc(_) => "sdc",
            DetectorSpec::Hks(_) => "hks",
            DetectorSpec::Learned(_) => "learned",
        }
    }

    /// The detector.
    pub fn build(&self) -> Box<dyn Detector + Send + Sync> {
        match self {
            DetectorSpec::Ng(o) => Box::new(NgDetector::new(o.clone())),
            DetectorSpec::Random { count, seed } => Box::new(RandomDetector {
                count: *count,
                seed: *seed,
            }),
            DetectorSpec::Ms(o) => Box::new(MsDetector::new(o.clone())),
            DetectorSpec::Sp(o) => Box::new(SpDetector::new(o.clone())),
            DetectorSpec::Harris(o) => Box::new(HarrisDetector::new(o.clone())),
            DetectorSpec::Sift(o) => Box::new(SiftDetector::new(o.clone())),
            DetectorSpec::Sdc(o) => Box::new(SdcDetector::new(o.clone())),
            DetectorSpec::Hks(o) => Box::new(HksDetector::new(o.clone())),
            DetectorSpec::Learned(o) => Box::new(LearnedDetector::embedded(*o)),
        }
    }
}

/// A detector from its command-line name with default options and the given seed.
/// `random` picks `random_count` vertices (the benchmark passes the neural gas count).
pub fn by_name(name: &str, seed: u64, random_count: usize) -> Result<Box<dyn Detector>> {
    let d = DetectorSpec::from_name(name, seed, random_count, None)?.build();
    Ok(d)
}

/// The vertices a detector may report: referenced by a face, one per weld id, as weld
/// ids, ascending. Fails on a mesh without faces and on non-finite positions.
pub fn candidate_vertices(mesh: &Mesh) -> Result<Vec<u32>> {
    use rayon::prelude::*;
    if let Some(f) = crate::mesh::no_faces(mesh) {
        return Err(Error::input(f.to_string()));
    }
    let n = mesh.positions.len();
    if let Some(i) = mesh
        .positions
        .iter()
        .position(|p| !p.iter().all(|c| c.is_finite()))
    {
        return Err(Error::input(format!(
            "vertex {i} has a non-finite coordinate"
        )));
    }
    if !mesh.weld.is_empty() && mesh.weld.len() != n {
        return Err(Error::input(format!(
            "weld table has {} entries for {n} vertices",
            mesh.weld.len()
        )));
    }
    // The error of the first bad corner, in face order (the slow path, for the message).
    let first_error = || -> Error {
        for (fi, f) in mesh.faces.iter().enumerate() {
            for &v in f {
                if v as usize >= n {
                    return Error::input(format!(
                        "face {fi} refers to vertex {v}, but the mesh has {n} vertices"
                    ));
                }
                let w = mesh.weld_id(v) as usize;
                if w >= n {
                    return Error::input(format!("weld id {w} out of range"));
                }
            }
        }
        Error::input("bad vertex index")
    };
    // Used weld ids as bit sets, one per part of the faces (a fixed number of parts, so
    // the memory is bounded), or'ed together.
    const PARTS: usize = 8;
    let words = n.div_ceil(64);
    let part_len = mesh.faces.len().div_ceil(PARTS);
    let used = mesh
        .faces
        .par_chunks(part_len)
        .map(|chunk| {
            let mut bits = vec![0u64; words];
            for f in chunk {
                for &v in f {
                    if v as usize >= n {
                        return None;
                    }
                    let w = mesh.weld_id(v) as usize;
                    if w >= n {
                        return None;
                    }
                    bits[w >> 6] |= 1 << (w & 63);
                }
            }
            Some(bits)
        })
        .try_reduce(
            || vec![0u64; words],
            |mut a, b| {
                for (x, y) in a.iter_mut().zip(&b) {
                    *x |= y;
                }
                Some(a)
            },
        )
        .ok_or_else(first_error)?;
    let mut out = Vec::with_capacity(n);
    for (i, &word) in used.iter().enumerate() {
        let mut w = word;
        while w != 0 {
            out.push((i * 64) as u32 + w.trailing_zeros());
            w &= w - 1;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn candidates_are_the_used_weld_ids() {
        // Vertex 3 is unused, vertex 5 is a seam copy of vertex 1, and vertex 70 (beyond
        // one 64-bit word) is used.
        let mut pos: Vec<[f32; 3]> = (0..72).map(|i| [i as f32, 0.0, 0.0]).collect();
        pos[5] = pos[1];
        pos[2] = [0.0, 1.0, 0.0];
        let mut m = Mesh::from_triangles(pos, vec![[0, 1, 2], [5, 4, 70], [6, 0, 4]]);
        assert_eq!(candidate_vertices(&m).unwrap(), vec![0, 1, 2, 4, 5, 6, 70]);
        m.weld_by_position();
        assert_eq!(candidate_vertices(&m).unwrap(), vec![0, 1, 2, 4, 6, 70]);
        // The first bad corner in face order is named.
        m.faces.push([0, 99, 1]);
        m.faces.push([0, 98, 1]);
        let e = candidate_vertices(&m).unwrap_err().to_string();
        assert!(e.contains("face 3 refers to vertex 99"), "{e}");
        m.faces.truncate(3);
        m.positions[4][1] = f32::NAN;
        let e = candidate_vertices(&m).unwrap_err().to_string();
        assert!(e.contains("vertex 4 has a non-finite"), "{e}");
        m.faces.clear();
        let e = candidate_vertices(&m).unwrap_err().to_string();
        assert_eq!(e, "invalid input: the mesh has no faces");
    }
}
