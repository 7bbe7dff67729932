//! The small learning pieces shared by the face-count predictor and the learned
//! interest-point scorer: a two-layer feed-forward network ([`mlp`]), the L-BFGS
//! minimiser it trains with ([`lbfgs`]) and a seeded SplitMix64 generator ([`rng`]).

pub mod lbfgs;
pub mod mlp;
pub mod rng;
