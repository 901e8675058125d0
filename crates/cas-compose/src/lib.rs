#![doc = include_str!("../README.md")]
//!
//! # Design decisions
//! - A [`Cas`] borrows its parts and stores nothing else, so composing (and re-composing after
//!   λ changes, [`Cas::with_feedback`]) is free; rows are computed on demand by the
//!   [`Ssp`](cas_domain::Ssp) methods, and a solver compiles them once.
//! - T̄ follows Eq. 1 exactly per mode; the authors' "override stops the agent" is the option
//!   [`OverrideEffect::StopInPlace`].
//! - Only κ-allowed (a, l) pairs are actions, so no solver can return a policy outside Π_κ;
//!   [`Cas::q_value`] evaluates disallowed levels for gated exploration.
//! - Successors are coalesced and sorted; zero-probability terms are dropped (the SSP contract
//!   forbids them). The pattern is therefore stable for every λ strictly inside (0, 1), which
//!   the estimators of `cas-feedback` guarantee.

mod cas;
mod config;

pub use cas::{Cas, CasIndex, CasSizes, ComposeError, World};
pub use config::{CasConfig, CostWeights, OverrideEffect};
