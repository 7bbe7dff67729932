//! # densify
//!
//! Level-of-detail sets that keep what matters. densify finds regions of interest on a
//! mesh with a neural gas, freezes the faces around them, and simplifies everything
//! else by quadric edge collapse to an exact face budget.
//!
//! Module map (dependencies point downwards only):
//!
//! - [`geom`]: f64 vector helpers on plain arrays, used by every module.
//! - [`mesh`]: the indexed triangle mesh, topology, rings, validation and file formats.
//!   Knows no algorithm.
//! - [`capi`]: the C ABI (`include/densify.h`); the only module with `unsafe` code.
//! - [`metro`]: Metro surface error (sampling, BVH closest points, statistics) between
//!   a reference mesh and an approximation.
//! - [`detect`]: interest-point detectors (neural gas, random baseline) behind one trait.
//! - [`ipbench`]: the human-marked interest point benchmark (FNE, FPE, WME) and the
//!   error of LOD sets where people look.
//! - [`learn`]: the small network, L-BFGS and seeded generator that the face-count
//!   predictor and the learned interest-point scorer share.
//! - [`render`]: pictures without a GPU (software rasteriser, overlays, contact
//!   sheets, heat maps); uses `mesh` and `metro`, and no core module uses it.
//! - [`sample`]: the embedded sample mesh (the Stanford Bunny).
//! - [`simplify`]: quadric edge collapse to a face budget with a frozen face set.
#![deny(unsafe_code)]
#![warn(missing_docs)]

#[allow(unsafe_code)]
pub mod capi;
pub mod detect;
pub mod error;
pub mod geom;
pub mod ipbench;
pub mod learn;
pub mod lod;
pub mod mesh;
pub mod metro;
pub mod render;
pub mod sample;
pub mod simplify;

pub use error::{Error, Result};
pub use mesh::Mesh;
