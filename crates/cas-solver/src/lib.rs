#![doc = include_str!("../README.md")]
//!
//! # Design
//! - **Exact inputs.** [`SparseSsp::compile`] validates the model, coalesces duplicate
//!   successors itself (faer would silently sum duplicate triplets) and keeps the numbers as
//!   given. Successor ids are `u32`, probabilities and costs `f64`.
//! - **Qualitative first.** States from which no policy reaches the goal with probability 1
//!   (Storm's Prob0E/Prob1E) are found by graph algorithms, and rows that may lead to them are
//!   excluded; under [`Unreachable::Infinite`] they get +∞, otherwise the solve fails naming
//!   them. Zero-cost end components are collapsed, so the reduced model satisfies the
//!   standard SSP assumptions and the Bellman operator has a unique fixed point.
//! - **Certified.** [`Solution::precision_bound`] is a bound the method proved: by
//!   construction for interval iteration (the default), by an a-posteriori super/sub-solution
//!   check for the others, or +∞.
//! - **Deterministic.** Every backup is a sequential sum in storage order; the only parallel
//!   reductions are exact maxima; Gauss–Seidel blocks depend on the model, not on the pool.
//!   Results are bit-identical for any number of threads.
//! - **faer is private.** No faer type appears in a public signature (a unit test scans the
//!   public items of this crate); faer is only used for sparse LU in policy evaluation.

mod config;
mod envelope;
mod kernel;
mod lu;
mod methods;
mod model;
mod qual;
mod solution;
mod solve;
mod work;

pub use config::{Envelope, Method, ParseNameError, SolverConfig, Unreachable, WarmStart};
pub use model::{CompileError, ROW_SUM_TOLERANCE, SparseSsp};
pub use solution::{Solution, SolveError, Stats};
pub use solve::{solve, solve_warm};

#[cfg(test)]
mod tests;
