#![doc = include_str!("../README.md")]
//!
//! # Design
//! - **Exact inputs.** [`SparseSsp::compile`] validates the model, coalesces duplicate
//!   successors itself (faer would silently sum duplicate triplets) and keeps the numbers as
//!   given. Successor ids are `u32`, probabilities and costs `f64`.
//! - **Qualitative first.** States from which no policy reaches the goal with probability 1
//!   (Storm's Prob0E/Prob1E) are found by graph algorithms, and rows that may lead to them are
//!   excluded; under [`Unreachable::Infinite`] they get +∞, otherwise the solve fails naming
//!   them. Zero-cost end components are collapsed, so the quotient model satisfies the
//!   standard SSP assumptions and the Bellman operator has a unique fixed point.
//! - **Certified.** [`Solution::precision_bound`] is a bound the method proved, allowing for
//!   floating-point rounding: for interval iteration (the default) by construction plus a
//!   rounding allowance of all its sweeps, for the others by an a-posteriori
//!   super/sub-solution check whose backups carry error terms; or +∞.
//! - **Deterministic.** Every backup is a sequential sum in storage order; the only parallel
//!   reductions are exact maxima; Gauss–Seidel blocks depend on the model, not on the pool.
//!   Results are bit-identical for any number of threads.
//! - **faer is private.** No faer type appears in a public signature (the `cas-tests` test
//!   `architecture::no_faer_type_in_a_public_signature` scans the sources); faer is only used
//!   for sparse LU in policy evaluation, behind the feature `lu` (on by default). Without it,
//!   policy iteration evaluates every policy iteratively (Gauss–Seidel, as it does above
//!   [`SolverConfig::lu_max_states`] with it): the values stay certified, but they are not
//!   bit-identical to an LU-evaluated run. No other method uses it, so a build without it
//!   (the `cas` binary by default) solves everything else to the same bytes.
//! - **Layered.** See the README's table: each module imports only from its layer or below.

mod cache;
mod config;
mod entry;
mod envelope;
mod kernel;
#[cfg(feature = "lu")]
mod lu;
mod methods;
mod model;
mod reduction;
mod solution;
mod solve;

pub use cache::SolveCache;
pub use config::{Envelope, Method, ParseNameError, SolverConfig, Unreachable, WarmStart};
pub use entry::{solve, solve_cached, solve_warm};
pub use model::{CompileError, SparseSsp};
pub use solution::{Solution, SolveError, Stats};

#[cfg(test)]
mod tests;
