//! Metro: surface-to-surface error between a reference mesh and an approximation.
//!
//! Reference: P. Cignoni, C. Rocchini, R. Scopigno, "Metro: measuring error on
//! simplified surfaces", Computer Graphics Forum 17(2):167–174, 1998; the tool's code is
//! `apps/metro/` in vcglib (cnr-isti-vclab). MeshLab's "Hausdorff Distance" filter is
//! the same measure with random face samples.
//!
//! Outline:
//! 1. Sample the reference A deterministically (vertices, edges, similar-triangle face
//!    lattices; `sampling.rs`), about 10 × the larger face count by default.
//! 2. For every sample, the exact distance to the closest point of B, found with a BVH
//!    over B's triangles (`bvh.rs`); this is the *forward* error A → B. The *backward*
//!    error B → A samples B and queries A.
//! 3. Max, mean and RMS per direction (`stats.rs`); Hausdorff = the larger maximum.
//!
//! Samples are processed in parallel (rayon) over a fixed partition into chunks, and
//! the per-chunk sums are merged in chunk order with compensated addition, so the
//! numbers are bit-identical at any thread count.
//!
//! Relative values are divided by the bounding-box diagonal of A (the reference).
//! Metro itself prints max relative to the diagonal of the union box of both meshes
//! grown by 2 % of its diagonal on each side; that diagonal is reported as
//! [`MetroReport::metro_bbox_diagonal`] for replicating Metro's printout.
//!
//! Metro discards samples farther than that enlarged diagonal from the other mesh;
//! since both meshes lie in the box, no sample can be that far, so nothing is
//! discarded here.
//!
//! # Reusing the reference
//! Comparing many approximations against one original (an LOD chain) should build the
//! original's index once: [`Reference::new`] then [`Reference::compare`] per level.
//! Its own samples (the forward direction) are the same for every level too:
//! [`Reference::forward_samples`] draws them once and [`Reference::compare_using`]
//! reuses them, with results bit-identical to [`Reference::compare`].
//!
//! # Stratified face samples
//! [`MetroOptions::face_sampling`] = [`FaceSampling::Stratified`] places the face
//! samples as vcglib's stratified Monte Carlo instead of Metro's lattices
//! (`sampling.rs`). With vertex and edge samples off this is an area-uniform, unbiased
//! sample of the surface, which estimates mean and RMS to about 1 % with tens of
//! thousands of samples; Metro's default mix (every vertex, then edges, then lattice
//! nodes) over-weights vertices and edges and needs about 10 × the face count to
//! approach the area averages.

mod bvh;
mod region;
mod sampling;
mod stats;

pub use bvh::{closest_point_on_triangle, Bvh, Feature, Hit, Scratch};
pub use region::Region;
pub use sampling::{FaceSampling, SampleCounts, Sampling};
pub use stats::Distances;

use crate::mesh::validate;
use crate::{Error, Mesh, Result};
use bvh::V3;
use rayon::prelude::*;
use region::RegionIndex;
use sampling::{Plan, Surface};
use serde::{Deserialize, Serialize};
use stats::Accumulator;

/// Where Metro's samples go: the choice of [`Sampling`] and [`FaceSampling`] the LOD
/// builder and the error-bounded simplification offer.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MetroSampling {
    /// Area-uniform stratified face samples only (vcglib's stratified Monte Carlo,
    /// seed 0): unbiased mean and RMS at any sample count. The default.
    #[default]
    Uniform,
    /// Metro's own mix: every vertex, equally spaced edge points, lattice face points.
    Metro,
}

impl MetroSampling {
    /// The Metro settings of this choice.
    pub fn options(self) -> (Sampling, FaceSampling) {
        match self {
            MetroSampling::Uniform => (
                Sampling {
                    vertices: false,
                    edges: false,
                    faces: true,
                },
                FaceSampling::Stratified { seed: 0 },
            ),
            MetroSampling::Metro => (Sampling::default(), FaceSampling::Lattice),
        }
    }

    /// Parses `uniform` or `metro`.
    pub fn parse(s: &str) -> Result<MetroSampling> {
        match s.to_ascii_lowercase().as_str() {
            "uniform" => Ok(MetroSampling::Uniform),
            "metro" => Ok(MetroSampling::Metro),
            _ => Err(Error::input(format!(
                "unknown Metro sampling {s:?} (use uniform or metro)"
            ))),
        }
    }
}

/// Options of a Metro comparison. `MetroOptions::default()` is Metro's default run.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MetroOptions {
    /// Target number of samples per direction. Default (None): 10 × the larger face
    /// count of the two meshes, as Metro. Vertex samples are always all taken (when
    /// enabled), so the count actually drawn can exceed a small target.
    pub samples: Option<u64>,
    /// Which kinds of samples to take. Default: all three.
    pub sampling: Sampling,
    /// How face samples are placed. Default: Metro's lattices.
    #[serde(default)]
    pub face_sampling: FaceSampling,
    /// Also report the errors of the samples within a region. Default: none.
    pub region: Option<Region>,
    /// Also report the distance of every vertex of B to A (for heat maps). Default:
    /// false.
    pub per_vertex_error: bool,
}

/// A pair of values, one per direction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Directions<T> {
    /// A → B: samples on A, distances to B.
    pub forward: T,
    /// B → A: samples on B, distances to A.
    pub backward: T,
}

/// Errors divided by the bounding-box diagonal of A.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Relative {
    /// Forward errors / diagonal.
    pub forward: Distances,
    /// Backward errors / diagonal.
    pub backward: Distances,
    /// Hausdorff distance / diagonal.
    pub hausdorff: f64,
}

/// Errors of the samples inside a [`Region`]. A direction without samples in the
/// region has `None` statistics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RegionReport {
    /// Forward errors of the samples of A inside the region.
    pub forward: Option<Distances>,
    /// Backward errors of the samples of B inside the region.
    pub backward: Option<Distances>,
    /// Larger of the two maxima (`None` if neither direction has samples there).
    pub hausdorff: Option<f64>,
    /// Samples inside the region, per direction.
    pub samples: Directions<u64>,
}

/// The result of a Metro comparison of A (reference) with B.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MetroReport {
    /// A → B.
    pub forward: Distances,
    /// B → A.
    pub backward: Distances,
    /// Symmetric Hausdorff distance: max(forward.max, backward.max).
    pub hausdorff: f64,
    /// Bounding-box diagonal of A, the unit of [`MetroReport::relative`].
    pub bbox_diagonal: f64,
    /// Samples taken per direction.
    pub samples: Directions<u64>,
    /// The values divided by `bbox_diagonal`.
    pub relative: Relative,
    /// Samples per kind and direction.
    pub sample_counts: Directions<SampleCounts>,
    /// The sample target that was used per direction.
    pub target_samples: u64,
    /// Diagonal of the union box of A and B grown by 2 % on every side, the unit Metro
    /// prints relative values in.
    pub metro_bbox_diagonal: f64,
    /// Errors inside the requested region.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub region: Option<RegionReport>,
    /// Distance of every vertex of B to A, indexed like B's vertices.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub per_vertex_error: Option<Vec<f64>>,
}

/// Compares `b` against the reference `a` (forward = A → B, backward = B → A).
///
/// Errors: either mesh has no faces, no area, or a fatal validation finding; the
/// options ask for no samples at all or give a bad region.
pub fn metro(a: &Mesh, b: &Mesh, options: &MetroOptions) -> Result<MetroReport> {
    Reference::new(a)?.compare(b, options)
}

/// The sample points Metro takes on `mesh` for a target of `samples` (vertex samples
/// first, then edge, then face samples).
pub fn sample_points(mesh: &Mesh, samples: u64, sampling: Sampling) -> Result<Vec<[f64; 3]>> {
    sample_points_with(mesh, samples, sampling, FaceSampling::Lattice)
}

/// [`sample_points`] with the face samples placed by `face_sampling`.
pub fn sample_points_with(
    mesh: &Mesh,
    samples: u64,
    sampling: Sampling,
    face_sampling: FaceSampling,
) -> Result<Vec<[f64; 3]>> {
    let prepared = Prepared::new(mesh, "mesh")?;
    let plan = Plan::new(&prepared.surface, samples, sampling, face_sampling);
    Ok(plan.points(&prepared.surface))
}

/// A reference mesh with its search index, for comparing many meshes against it.
#[derive(Debug, Clone)]
pub struct Reference {
    inner: Prepared,
}

/// The reference's own samples for one target and sampling, drawn once by
/// [`Reference::forward_samples`] and reused by [`Reference::compare_using`].
#[derive(Debug, Clone)]
pub struct ForwardSamples {
    target: u64,
    sampling: Sampling,
    face_sampling: FaceSampling,
    counts: SampleCounts,
    points: Vec<V3>,
    /// Index into `points` where each chunk of the plan starts (plus the end), so
    /// the evaluation partitions exactly as a fresh plan does.
    chunk_starts: Vec<usize>,
}

impl ForwardSamples {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The sample target they were drawn for.
    pub fn target(&self) -> u64 {
        self.target
    }
}

/// Where the samples of one direction come from.
#[derive(Clone, Copy)]
enum Samples<'a> {
    /// Generated chunk by chunk from a plan.
    Plan(&'a Plan, &'a Surface),
    /// Drawn before.
    Drawn(&'a ForwardSamples),
}

impl Samples<'_> {
    fn chunk_count(&self) -> usize {
        match self {
            Samples::Plan(p, _) => p.chunk_count(),
            Samples::Drawn(d) => d.chunk_starts.len() - 1,
        }
    }

    fn for_each_in_chunk(&self, c: usize, mut emit: impl FnMut(V3)) {
        match self {
            Samples::Plan(p, s) => p.for_each_in_chunk(s, c, emit),
            Samples::Drawn(d) => d.points[d.chunk_starts[c]..d.chunk_starts[c + 1]]
                .iter()
                .for_each(|&p| emit(p)),
        }
    }
}

/// A validated surface with its BVH.
#[derive(Debug, Clone)]
struct Prepared {
    surface: Surface,
    bvh: Bvh,
    face_count: usize,
    bbox: ([f64; 3], [f64; 3]),
}

/// A compared mesh's tree is built by Morton order ([`Bvh::new_morton`]) when it will
/// answer fewer than this many queries per triangle; the SAH build costs more than it
/// saves then.
const MORTON_BELOW_QUERIES_PER_TRIANGLE: u64 = 4;

impl Prepared {
    fn new(mesh: &Mesh, role: &str) -> Result<Prepared> {
        Prepared::with_tree(mesh, role, false)
    }

    fn with_tree(mesh: &Mesh, role: &str, morton: bool) -> Result<Prepared> {
        // No faces is the first fatal finding: "{role}: the mesh has no faces".
        if let Some(f) = validate::first_fatal(mesh) {
            return Err(Error::input(format!("{role}: {f}")));
        }
        let surface = Surface::new(mesh);
        if surface.area <= 0.0 || !surface.area.is_finite() {
            return Err(Error::input(format!(
                "{role} has no area: all {} faces are degenerate",
                mesh.faces.len()
            )));
        }
        let tris: Vec<[V3; 3]> = (0..surface.faces.len())
            .map(|f| surface.corners(f))
            .collect();
        let bvh = if morton {
            Bvh::new_morton(&tris)
        } else {
            Bvh::new(&tris)
        };
        let (lo, hi) = mesh.bbox().expect("a mesh with faces has vertices");
        Ok(Prepared {
            surface,
            bvh,
            face_count: mesh.faces.len(),
            bbox: (lo.map(f64::from), hi.map(f64::from)),
        })
    }

    fn diagonal(&self) -> f64 {
        let (lo, hi) = self.bbox;
        (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt()
    }
}

impl Reference {
    /// Validates `a` and builds its index.
    pub fn new(a: &Mesh) -> Result<Reference> {
        let t0 = std::time::Instant::now();
        let inner = Prepared::new(a, "reference mesh")?;
        log::debug!(
            "metro: reference validated and indexed in {:.3?}",
            t0.elapsed()
        );
        Ok(Reference { inner })
    }

    /// [`Reference::new`] for about `queries` distance queries in all (e.g. levels ×
    /// samples per direction of an LOD chain): a reference that will answer fewer than
    /// 4 queries per triangle gets the cheaper Morton-order tree. Same results.
    pub fn for_queries(a: &Mesh, queries: u64) -> Result<Reference> {
        let morton = queries < MORTON_BELOW_QUERIES_PER_TRIANGLE * a.faces.len() as u64;
        let inner = Prepared::with_tree(a, "reference mesh", morton)?;
        Ok(Reference { inner })
    }

    /// Bounding-box diagonal of the reference.
    pub fn bbox_diagonal(&self) -> f64 {
        self.inner.diagonal()
    }

    /// Distance from a point to the reference surface.
    pub fn distance(&self, p: [f64; 3]) -> f64 {
        self.inner
            .bvh
            .closest(p, None, &mut Scratch::default())
            .map_or(f64::INFINITY, |h| h.dist2.sqrt())
    }

    /// Distance of every vertex of `b` to the reference surface (in parallel, each
    /// query warm-started from the previous vertex's closest triangle): the per-vertex
    /// error of [`MetroOptions::per_vertex_error`] without a comparison.
    pub fn vertex_distances(&self, b: &Mesh) -> Vec<f64> {
        vertex_distances(b, &self.inner.bvh)
    }

    /// Draws this reference's samples for comparisons with `target` samples per
    /// direction (the forward direction of every [`Reference::compare_using`]).
    pub fn forward_samples(
        &self,
        target: u64,
        sampling: Sampling,
        face_sampling: FaceSampling,
    ) -> ForwardSamples {
        let s = &self.inner.surface;
        let plan = Plan::new(s, target, sampling, face_sampling);
        let mut points = Vec::with_capacity(plan.counts.total() as usize);
        let mut chunk_starts = Vec::with_capacity(plan.chunk_count() + 1);
        for c in 0..plan.chunk_count() {
            chunk_starts.push(points.len());
            plan.for_each_in_chunk(s, c, |p| points.push(p));
        }
        chunk_starts.push(points.len());
        ForwardSamples {
            target,
            sampling,
            face_sampling,
            counts: plan.counts,
            points,
            chunk_starts,
        }
    }

    /// The sample target a comparison of `b` with `options` uses per direction.
    pub fn target_samples(&self, b: &Mesh, options: &MetroOptions) -> u64 {
        options
            .samples
            .unwrap_or(10 * self.inner.face_count.max(b.faces.len()) as u64)
    }

    /// [`Reference::compare`] with the forward samples drawn before by
    /// [`Reference::forward_samples`] (same result, without drawing them again).
    /// Errors, besides those of `compare`: the samples were drawn for another target
    /// or sampling than `options` asks for.
    pub fn compare_using(
        &self,
        b: &Mesh,
        samples: &ForwardSamples,
        options: &MetroOptions,
    ) -> Result<MetroReport> {
        let target = self.target_samples(b, options);
        if samples.target != target
            || samples.sampling != options.sampling
            || samples.face_sampling != options.face_sampling
        {
            return Err(Error::input(format!(
                "forward samples were drawn for {} samples ({:?}, {:?}), the comparison asks for {target} ({:?}, {:?})",
                samples.target,
                samples.sampling,
                samples.face_sampling,
                options.sampling,
                options.face_sampling
            )));
        }
        self.compare_impl(b, options, Some(samples))
    }

    /// Compares `b` against this reference (forward = reference → B).
    pub fn compare(&self, b: &Mesh, options: &MetroOptions) -> Result<MetroReport> {
        self.compare_impl(b, options, None)
    }

    fn compare_impl(
        &self,
        b: &Mesh,
        options: &MetroOptions,
        drawn: Option<&ForwardSamples>,
    ) -> Result<MetroReport> {
        let a = &self.inner;
        let b_mesh = b;
        let t0 = std::time::Instant::now();
        let queries = self.target_samples(b, options);
        let morton = queries < MORTON_BELOW_QUERIES_PER_TRIANGLE * b.faces.len() as u64;
        let b = Prepared::with_tree(b, "compared mesh", morton)?;
        log::debug!(
            "metro: compared mesh validated and indexed in {:.3?}",
            t0.elapsed()
        );
        let region = options.region.as_ref().map(RegionIndex::new).transpose()?;
        let target = options
            .samples
            .unwrap_or(10 * a.face_count.max(b.face_count) as u64);

        let fplan = match drawn {
            Some(_) => None,
            None => Some(Plan::new(
                &a.surface,
                target,
                options.sampling,
                options.face_sampling,
            )),
        };
        let (fsamples, fcounts) = match (&fplan, drawn) {
            (Some(p), _) => (Samples::Plan(p, &a.surface), p.counts),
            (None, Some(d)) => (Samples::Drawn(d), d.counts),
            (None, None) => unreachable!("a plan is made when no samples are given"),
        };
        let bplan = Plan::new(&b.surface, target, options.sampling, options.face_sampling);
        log::debug!("metro: sampling planned in {:.3?}", t0.elapsed());
        if fcounts.total() == 0 || bplan.counts.total() == 0 {
            return Err(Error::input(
                "no samples: enable vertex sampling or raise the sample target",
            ));
        }
        let (fwd, fwd_region) = evaluate(fsamples, &b.bvh, region.as_ref());
        log::debug!("metro: forward done in {:.3?}", t0.elapsed());
        let (bwd, bwd_region) =
            evaluate(Samples::Plan(&bplan, &b.surface), &a.bvh, region.as_ref());
        log::debug!("metro: backward done in {:.3?}", t0.elapsed());
        let forward = fwd.finish().expect("samples were drawn");
        let backward = bwd.finish().expect("samples were drawn");
        let hausdorff = forward.max.max(backward.max);
        let diag = a.diagonal();

        let region = region.map(|_| {
            let (f, b) = (fwd_region.finish(), bwd_region.finish());
            let hausdorff = match (f, b) {
                (Some(f), Some(b)) => Some(f.max.max(b.max)),
                (Some(x), None) | (None, Some(x)) => Some(x.max),
                (None, None) => None,
            };
            RegionReport {
                forward: f,
                backward: b,
                hausdorff,
                samples: Directions {
                    forward: fwd_region.count,
                    backward: bwd_region.count,
                },
            }
        });
        let per_vertex_error = options
            .per_vertex_error
            .then(|| vertex_distances(b_mesh, &a.bvh));

        Ok(MetroReport {
            forward,
            backward,
            hausdorff,
            bbox_diagonal: diag,
            samples: Directions {
                forward: fwd.count,
                backward: bwd.count,
            },
            relative: Relative {
                forward: forward.scaled(diag),
                backward: backward.scaled(diag),
                hausdorff: hausdorff / diag,
            },
            sample_counts: Directions {
                forward: fcounts,
                backward: bplan.counts,
            },
            target_samples: target,
            metro_bbox_diagonal: metro_diagonal(a.bbox, b.bbox),
            region,
            per_vertex_error,
        })
    }
}

/// Diagonal of the union box grown by 2 % of its diagonal on every side (Metro's).
fn metro_diagonal(a: (V3, V3), b: (V3, V3)) -> f64 {
    let lo: V3 = std::array::from_fn(|k| a.0[k].min(b.0[k]));
    let hi: V3 = std::array::from_fn(|k| a.1[k].max(b.1[k]));
    let d = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt();
    let grow = 2.0 * 0.02 * d;
    (0..3)
        .map(|k| (hi[k] - lo[k] + grow).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Distances of all samples of `plan` to `target`: overall and inside `region`.
fn evaluate(
    samples: Samples<'_>,
    target: &Bvh,
    region: Option<&RegionIndex>,
) -> (Accumulator, Accumulator) {
    let parts: Vec<(Accumulator, Accumulator)> = (0..samples.chunk_count())
        .into_par_iter()
        .map(|c| {
            let mut scratch = Scratch::default();
            let mut hint = None;
            let mut all = Accumulator::default();
            let mut inside = Accumulator::default();
            samples.for_each_in_chunk(c, |p| {
                let d = match target.closest(p, hint, &mut scratch) {
                    Some(hit) => {
                        hint = Some(hit.slot);
                        hit.dist2.sqrt()
                    }
                    None => f64::INFINITY,
                };
                all.add(d);
                if region.is_some_and(|r| r.contains(p)) {
                    inside.add(d);
                }
            });
            (all, inside)
        })
        .collect();
    let mut all = Accumulator::default();
    let mut inside = Accumulator::default();
    for (a, i) in &parts {
        all.merge(a);
        inside.merge(i);
    }
    (all, inside)
}

/// Distance of every vertex of `mesh` to `target`.
fn vertex_distances(mesh: &Mesh, target: &Bvh) -> Vec<f64> {
    const CHUNK: usize = 1024;
    let parts: Vec<Vec<f64>> = mesh
        .positions
        .par_chunks(CHUNK)
        .map(|chunk| {
            let mut scratch = Scratch::default();
            let mut hint = None;
            chunk
                .iter()
                .map(|p| {
                    let p = p.map(f64::from);
                    match target.closest(p, hint, &mut scratch) {
                        Some(hit) => {
                            hint = Some(hit.slot);
                            hit.dist2.sqrt()
                        }
                        None => f64::INFINITY,
                    }
                })
                .collect()
        })
        .collect();
    parts.concat()
}
