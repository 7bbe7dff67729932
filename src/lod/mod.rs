//! Level-of-detail sets with frozen regions of interest, and the learned face-count
//! predictor (Cretu & Payeur §III.D; METHOD §6).
//!
//! - [`levels`]: level ranges, snapshot grids, ring sizes;
//! - [`targets`]: error curves and the rules that turn them into training targets;
//! - [`descriptor`]: the fixed-length mesh descriptor the predictor reads;
//! - [`mlp`]: the two-layer network, its training and its JSON model format;
//! - [`settings`]: the settings of a build (the `densify lod` flags, the daemon's
//!   `[lod]` table, the manifest's record) and building a set into a folder;
//! - `lbfgs`, `dense`, `rng`: the small numerical pieces those need.

pub mod builder;
mod dense;
pub mod descriptor;
pub mod export;
mod lbfgs;
pub mod levels;
pub mod manifest;
pub mod mlp;
pub mod predictor;
mod rng;
pub mod settings;
pub mod targets;
pub mod train;
