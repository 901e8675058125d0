#![doc = include_str!("../README.md")]
//!
//! # Design decisions
//! - Features are categorical (a name and a finite list of values). Every rule language in the
//!   project (κ₀, the simulated human, the feedback estimator's keys) matches on them, so a domain
//!   exposes exactly what an agent can see; hidden facts (a crosswalk's visibility) are simply
//!   not features.
//! - Goal states are made absorbing with zero cost by the builder, whatever actions were added to
//!   them, so retargeting a task ([`DomainModel::with_task`]) cannot leave a leaky goal behind.
//! - Validation goes through [`cas_ssp::check`] and renders each defect with state and action
//!   names, all at once.

mod atomic;
mod model;
mod pattern;
mod source;

pub use atomic::{temp_path, write_atomic, write_atomic_with};
pub use cas_ssp::{ActionId, ROW_SUM_TOLERANCE, Ssp, StateId, Successor, coalesce};
pub use model::{DomainBuilder, DomainError, DomainModel, FeatureSchema};
pub use pattern::{ActionFilter, CompiledPattern, Pattern, PatternError};
pub use source::{
    Entries, FileError, MAX_REPORTED, Problems, SourceFile, in_file_order, just_after, present,
    quoted,
};

/// The largest cost (or cost weight) an input file may give.
///
/// Every value the solver computes is a sum of step costs: value iteration adds one step cost
/// per sweep (at most 10⁶ sweeps), and a step cost C̄ = w_C·C + w_μ·μ + w_ρ·ρ is at most three
/// products of a weight and a cost. With every cost and weight at most 10¹⁰⁰, no such sum can
/// exceed 3·10²⁰⁶, far below `f64::MAX` (1.8·10³⁰⁸), so a solve never overflows to infinity;
/// a larger cost is refused when its file is loaded, naming the file and the entry.
pub const MAX_COST: f64 = 1e100;

/// The message for a cost (or cost weight) `what` whose finite `value` exceeds [`MAX_COST`],
/// `None` when it does not: every loader refuses such a cost with this text, at its entry.
pub fn cost_too_large(what: &str, value: f64) -> Option<String> {
    (value.is_finite() && value > MAX_COST).then(|| {
        format!(
            "{what} is {value:e}, more than the largest accepted cost {MAX_COST:e}: larger costs \
             can overflow the sums of costs the solver computes"
        )
    })
}
