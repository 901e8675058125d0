#![doc = include_str!("../README.md")]
//!
//! # Design decisions
//! - Every mode has at most two signals, so a distribution over a level's signals is one
//!   number: the probability that the human lets the agent's own action proceed (⊕ at a
//!   verified level, ∅ at a supervised one). [`SignalDist`] and [`FeedbackProfile`] store that.
//! - λ ignores the previous level (λ(· | s, a, l′)), as the authors' code does.
//! - Estimators keep λ̂ strictly inside (0, 1) (positive priors, L2 penalties, a clamp at
//!   [`PROBABILITY_FLOOR`]) so that re-estimating never changes the composed model's sparsity
//!   pattern and solvers can refill and warm-start.
//! - The simulated human's truth may read hidden features; the agent-side estimator may not.
//!   Randomness is an argument ([`Human::feedback`] takes the uniform draw), so this crate
//!   needs no random number generator.

mod error;
mod estimate;
mod files;
mod human;
mod logistic;
mod profile;
mod signal;
mod truth;

pub use error::FeedbackError;
pub use estimate::{
    CountsEstimator, FeedbackEstimator, LogisticEstimator, PROBABILITY_FLOOR, visible_features,
};
pub use files::{DomainTakeover, EstimatorSpec, FeedbackConfig};
pub use human::{ExplicitTransition, HumanCost, HumanTransition};
pub use profile::FeedbackProfile;
pub use signal::{Signal, SignalDist};
pub use truth::{Human, HumanTruth, Judgement, Takeover};

#[cfg(test)]
mod testutil;
