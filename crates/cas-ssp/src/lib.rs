#![doc = include_str!("../README.md")]
//!
//! # Design decisions
//! - The trait is object-safe and appends into caller-owned buffers, so a model is compiled once
//!   through `&dyn Ssp` and enumeration allocates nothing per call.
//! - Goal states are absorbing with zero cost by contract; solvers fix V(g) = 0 and may ignore the
//!   actions of goal states. [`check`] verifies the contract for models that list goal actions.
//! - Duplicate successors in one `successors` call are allowed (Eq. 1 of the paper produces them);
//!   consumers that build matrices must coalesce them.

mod check;
pub mod generate;
mod graph;
mod ids;

pub use check::{Defect, ROW_SUM_TOLERANCE, Tolerance, check};
pub use graph::{can_reach_goal, reachable_from};
pub use ids::{ActionId, StateId, Successor, coalesce};

/// An explicit stochastic shortest path problem ⟨S, A, T, C, s₀, G⟩ over dense ids.
///
/// States are `0..n_states()`. Each non-goal state offers one or more actions; an action id is
/// local to the model (for a grid it may be "north", for a CAS an encoded (a, l) pair) and the
/// ids offered by one state are listed in ascending order without repeats.
///
/// Implementors provide six methods; compilation, checks and solving are derived elsewhere.
pub trait Ssp {
    /// The number of states |S|; state ids are `0..n_states()`.
    fn n_states(&self) -> usize;
    /// The initial state s₀.
    fn initial_state(&self) -> StateId;
    /// Whether `s` is a goal state (absorbing, zero cost).
    fn is_goal(&self, s: StateId) -> bool;
    /// Appends the actions applicable in `s`, ascending and without repeats, to `acc`.
    ///
    /// The caller clears `acc` first. Goal states may report no actions.
    fn actions(&self, s: StateId, acc: &mut Vec<ActionId>);
    /// Appends the outcomes of T(s, a, ·) to `acc`; probabilities are positive and sum to 1.
    ///
    /// The caller clears `acc` first. A successor may appear more than once; its
    /// probabilities then add up.
    fn successors(&self, s: StateId, a: ActionId, acc: &mut Vec<Successor>);
    /// The immediate cost C(s, a) ≥ 0.
    fn cost(&self, s: StateId, a: ActionId) -> f64;
}

impl<T: Ssp + ?Sized> Ssp for &T {
    fn n_states(&self) -> usize {
        (**self).n_states()
    }
    fn initial_state(&self) -> StateId {
        (**self).initial_state()
    }
    fn is_goal(&self, s: StateId) -> bool {
        (**self).is_goal(s)
    }
    fn actions(&self, s: StateId, acc: &mut Vec<ActionId>) {
        (**self).actions(s, acc)
    }
    fn successors(&self, s: StateId, a: ActionId, acc: &mut Vec<Successor>) {
        (**self).successors(s, a, acc)
    }
    fn cost(&self, s: StateId, a: ActionId) -> f64 {
        (**self).cost(s, a)
    }
}
