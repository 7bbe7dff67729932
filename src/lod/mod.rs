//! Level-of-detail sets with frozen regions of interest, and the learned face-count
//! predictor (Cretu & Payeur §III.D; METHOD §6).
//!
//! - [`levels`]: level ranges, snapshot grids, ring sizes;
//! - [`targets`]: error curves and the rules that turn them into training targets;
//! - [`importance`]: importance fields around interest points, for weighted simplification;
//! - [`descriptor`]: the fixed-length mesh descriptor the predictor reads;
//! - [`mlp`] (from [`crate::learn`]): the two-layer network, its training and its JSON
//!   model format;
//! - [`settings`]: the settings of a build (the `densify lod` flags, the daemon's
//!   `[lod]` table, the manifest's record) and building a set into a folder;
//! - `dense`: the small dense solves of the linear estimator.

pub mod builder;
mod dense;
pub mod descriptor;
pub mod export;
pub mod importance;
pub mod levels;
pub mod manifest;
pub use crate::learn::mlp;
pub mod predictor;
pub mod settings;
mod tangents;
pub mod targets;
pub mod train;
