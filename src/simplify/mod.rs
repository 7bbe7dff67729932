//! Selectively densified simplification: Garland–Heckbert quadric edge collapse
//! (QSlim) to an exact face budget, with a frozen face set that stays bit-identical.
//!
//! Reference: M. Garland, P. Heckbert, "Surface simplification using quadric error
//! metrics", SIGGRAPH 1997, and the QSlim 2.1 sources (`MxQSlim.cxx`,
//! `MxQMetric3.cxx`); freezing after Cretu & Payeur (see `METHOD.md` §2.6).
//!
//! Outline:
//! 1. validate the mesh (fatal findings are refused with the finding named); build the
//!    welded topology; vertices of non-manifold edges/vertices, of inconsistently
//!    oriented edges and of faces that repeat a vertex are *locked* (never touched, and
//!    such faces are kept as they are);
//! 2. area-weighted plane quadrics per vertex ([`quadric`]), plus constraint planes
//!    perpendicular to boundary edges and to seam edges (UV/normal/material
//!    discontinuities), weighted by `boundary_weight · ℓ²` and `seam_weight · ℓ²`;
//! 3. every edge becomes a candidate with its optimal placement and cost
//!    ([`placement`]) in a lazily re-evaluated min-heap ([`heap`]); edges with both ends
//!    frozen never are; an edge with one frozen end is a half-edge collapse onto the
//!    frozen end (unless [`FreezeMode::Strict`]);
//! 4. greedily pop the cheapest edge, check it ([`constraints`]: link condition,
//!    valence, seams, flips, slivers), collapse it ([`connectivity`]), queue the
//!    edges the survivor gained; its other edges are re-planned when they surface.
//!    Refused edges wait until a collapse changes the neighbourhood of either end. Stop at the face budget, at the error bound, or when no
//!    candidate is left — then say why.
//!
//! The collapse order does not depend on the target, so [`Simplifier::run_to`] can be
//! called with decreasing targets and [`Simplifier::snapshot`] taken after each.
//!
//! # Frozen faces
//! A vertex is frozen when it belongs to a frozen face. Frozen vertices never move and
//! are never removed, so frozen faces keep their vertices, positions, attributes and
//! orientation exactly. The output has between `target − 2` and `target` faces
//! whenever that is reachable; frozen faces count towards the budget.
//!
//! # Degenerate and non-manifold input
//! Faces that repeat a (welded) vertex are kept unchanged and lock their vertices;
//! zero-area faces take part normally (they add no quadric and may not get worse);
//! non-manifold and inconsistently oriented parts are locked. Fatal
//! [`crate::mesh::validate()`] findings (NaN coordinates, indices out of range, bad
//! attribute lengths) are refused with [`crate::Error::Input`].
//!
//! # Attributes
//! Normals and UVs enter the costs through attribute quadrics ([`attributes`], after
//! Hoppe 1999): every render copy (*wedge*) of a vertex accumulates the attribute
//! error of the faces using it; a collapse costs the geometric quadric plus, for every
//! wedge of the merged vertex, the attribute error with the attributes at their
//! optimum for the chosen position (eliminated: still one 3×3 placement solve). The
//! surviving wedges take those optimal attributes (normals renormalised). Weights
//! ([`SimplifyOptions::normal_weight`], [`SimplifyOptions::uv_weight`]) are relative
//! to the bounding-box diagonal and the UV extent, so they mean the same on any mesh
//! size; a weight of 0 turns that attribute off, and it is then interpolated between
//! the two endpoints' matching copies at the projection of the new position onto the
//! edge (the behaviour without attribute quadrics). Meshes without attributes do no
//! attribute work at all. A survivor that stays put on a frozen vertex (half-edge
//! collapse) keeps its attributes bit for bit, and that collapse is costed with them.
//!
//! Seams are kept intact: a collapse must map every render copy of the removed vertex
//! to a distinct copy of the survivor, and seam edges (UV, normal or material
//! discontinuities) carry constraint planes. Each side of a seam keeps its own
//! attributes, fitted to its own faces. Without attribute quadrics a free vertex
//! merging into a seam vertex leaves the seam's attributes alone.
//!
//! A face budget can be replaced or complemented by an error bound: [`max_error`]
//! bounds the quadric cost of each collapse (exact, in the cost's own units), and
//! [`bounded`] finds the coarsest result whose measured Metro error, relative to the
//! bounding-box diagonal, stays within a bound.
//!
//! [`max_error`]: SimplifyOptions::max_error

pub mod attributes;
pub mod bounded;
pub mod check;
pub mod connectivity;
pub mod constraints;
mod engine;
pub mod heap;
pub mod placement;
pub mod quadric;

pub use engine::{Partition, Simplifier};

use crate::{Mesh, Result};

/// How big the result should be.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// An absolute face count (frozen faces included).
    Faces(usize),
    /// A fraction of the input face count, rounded to the nearest integer.
    Ratio(f64),
}

/// What the frozen region allows next to it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FreezeMode {
    /// Default: a free vertex may collapse onto a frozen neighbour, which stays where it
    /// is (half-edge collapse). The frozen faces are untouched, and the transition band
    /// next to the frozen region can be coarsened.
    #[default]
    Border,
    /// The paper's variant: only edges with both endpoints free are collapsed.
    Strict,
}

/// Options of [`simplify`]. `Default` gives QSlim's defaults with a 10 % target.
#[derive(Debug, Clone, PartialEq)]
pub struct SimplifyOptions {
    /// Face budget. Default: `Ratio(0.1)`.
    pub target: Target,
    /// Stop before any collapse whose quadric cost (area-weighted squared distance,
    /// in model units⁴, plus the weighted attribute error in the same unit) exceeds
    /// this. Default: none.
    pub max_error: Option<f64>,
    /// Freezing rule. Default: [`FreezeMode::Border`].
    pub freeze: FreezeMode,
    /// Weight of the constraint planes along open borders, multiplied by the squared
    /// edge length. Default: 100, chosen by measurement (BENCHMARKS.md, "Boundary
    /// weight": QSlim's 1000 holds open borders no better at 10 % of the faces and costs
    /// up to 7 % mean error at 1 %).
    pub boundary_weight: f64,
    /// Weight of the constraint planes along seams (UV, normal or material
    /// discontinuities inside the surface), multiplied by the squared edge length: high,
    /// so that seam vertices stay on their seam line. Default: 1000 (QSlim).
    pub seam_weight: f64,
    /// Smallest allowed cosine between a face normal before and after a collapse.
    /// Default: 0 (any rotation below 90°).
    pub min_normal_cos: f64,
    /// Weight of the normal error in the attribute-aware quadrics: a unit change of a
    /// normal (about 57°) costs as much as a geometric deviation of `normal_weight`
    /// bounding-box diagonals. 0 turns normals off (they are then interpolated along
    /// collapses). Ignored for meshes without normals. Default: see
    /// [`DEFAULT_NORMAL_WEIGHT`].
    pub normal_weight: f64,
    /// Weight of the UV error: a change of the mesh's whole UV extent costs as much as
    /// a geometric deviation of `uv_weight` bounding-box diagonals. 0 turns UVs off.
    /// Ignored for meshes without UVs. Default: see [`DEFAULT_UV_WEIGHT`].
    pub uv_weight: f64,
    /// How big meshes split into blocks collapsed in parallel before the global pass
    /// ([`Partition`]). Default: [`Partition::default`]; [`Partition::OFF`] runs every
    /// mesh in one piece.
    pub partition: Partition,
}

/// Default [`SimplifyOptions::normal_weight`]: a normal turned by 10° (0.17) costs
/// like a geometric deviation of 0.017 % of the diagonal. Normals change with
/// curvature in every collapse on a curved surface, so a larger weight trades geometry
/// for normals quickly (horse, 10 %: weight 0.003 adds 20 % Metro error, 0.01 60 %;
/// see BENCHMARKS.md). Even a small weight gets the least-squares optimal normals.
pub const DEFAULT_NORMAL_WEIGHT: f64 = 0.001;
/// Default [`SimplifyOptions::uv_weight`]: a UV shift of 1 % of the UV extent costs
/// like a geometric deviation of 0.01 % of the diagonal (geometric Metro error within
/// a few % of geometry-only costs on the measured meshes, UV error about halved).
pub const DEFAULT_UV_WEIGHT: f64 = 0.01;

impl Default for SimplifyOptions {
    fn default() -> Self {
        SimplifyOptions {
            target: Target::Ratio(0.1),
            max_error: None,
            freeze: FreezeMode::Border,
            boundary_weight: 100.0,
            seam_weight: 1000.0,
            min_normal_cos: 0.0,
            normal_weight: DEFAULT_NORMAL_WEIGHT,
            uv_weight: DEFAULT_UV_WEIGHT,
            partition: Partition::default(),
        }
    }
}

impl SimplifyOptions {
    /// Target an absolute face count.
    pub fn faces(mut self, n: usize) -> Self {
        self.target = Target::Faces(n);
        self
    }
    /// Target a fraction of the input faces.
    pub fn ratio(mut self, r: f64) -> Self {
        self.target = Target::Ratio(r);
        self
    }
    /// Bound the quadric cost of any collapse.
    pub fn max_error(mut self, e: f64) -> Self {
        self.max_error = Some(e);
        self
    }
    /// Use the strict freezing rule (only free–free edges collapse).
    pub fn strict_freeze(mut self, strict: bool) -> Self {
        self.freeze = if strict {
            FreezeMode::Strict
        } else {
            FreezeMode::Border
        };
        self
    }
    /// Set the open-border constraint weight.
    pub fn boundary_weight(mut self, w: f64) -> Self {
        self.boundary_weight = w;
        self
    }
    /// Set the seam constraint weight.
    pub fn seam_weight(mut self, w: f64) -> Self {
        self.seam_weight = w;
        self
    }

    /// Set the attribute weights (normals, UVs); `(0, 0)` gives geometry-only costs
    /// with attributes interpolated along collapses.
    pub fn attribute_weights(mut self, normal: f64, uv: f64) -> Self {
        self.normal_weight = normal;
        self.uv_weight = uv;
        self
    }

    /// The face count this target means for an input of `faces` faces.
    pub fn target_faces(&self, faces: usize) -> usize {
        match self.target {
            Target::Faces(n) => n,
            Target::Ratio(r) => (r * faces as f64).round().max(0.0) as usize,
        }
    }
}

/// Progress report handed to the callback of [`Simplifier::run_to`].
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    /// Faces now.
    pub faces: usize,
    /// Faces wanted.
    pub target: usize,
    /// Faces at the start.
    pub faces_in: usize,
}

/// The result of a simplification.
#[derive(Debug, Clone)]
pub struct Simplified {
    /// The simplified mesh. Vertices are the surviving input vertices in input order.
    pub mesh: Mesh,
    /// For every output vertex, the input vertex it is.
    pub vertex_origin: Vec<u32>,
    /// For every output face, the input face it descends from (same index slot).
    pub face_origin: Vec<u32>,
    /// Whether each output face is frozen.
    pub frozen: Vec<bool>,
    /// Number of frozen faces in the output.
    pub frozen_faces: usize,
    /// Faces of the input.
    pub faces_in: usize,
    /// Faces of the output.
    pub faces_out: usize,
    /// The face budget asked for.
    pub target: usize,
    /// Whether `faces_out <= target`.
    pub target_reached: bool,
    /// Why the target was not reached (`None` when it was).
    pub reason: Option<String>,
    /// Largest quadric cost of any collapse performed.
    pub error: f64,
    /// Number of collapses performed.
    pub collapses: usize,
    /// Number of parallel blocks the run started with (1: one piece; see
    /// [`Partition`]). In an incremental run (an LOD chain), those of the latest
    /// block stage: each call cuts blocks again when its target leaves enough to
    /// collapse.
    pub blocks: usize,
}

/// Simplifies `mesh` to `opts.target` faces keeping the faces flagged in
/// `frozen_faces` (one flag per face, or an empty slice for none) bit-identical.
pub fn simplify(mesh: &Mesh, frozen_faces: &[bool], opts: &SimplifyOptions) -> Result<Simplified> {
    simplify_with_progress(mesh, frozen_faces, opts, &mut |_| true)
}

/// [`simplify`] with a progress callback; returning `false` cancels with
/// [`crate::Error::Cancelled`].
pub fn simplify_with_progress(
    mesh: &Mesh,
    frozen_faces: &[bool],
    opts: &SimplifyOptions,
    progress: &mut dyn FnMut(&Progress) -> bool,
) -> Result<Simplified> {
    let mut s = Simplifier::new(mesh, frozen_faces, opts)?;
    s.run_to(opts.target_faces(mesh.faces.len()), progress)?;
    Ok(s.snapshot())
}
