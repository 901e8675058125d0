#![doc = include_str!("../README.md")]
//!
//! # Layers
//! Each layer of the workspace is a module here, the crate itself re-exported:
//! [`ssp`] (the SSP vocabulary and generated instances), [`solver`], [`domain`] (the domain
//! model and [`DomainBuilder`](domain::DomainBuilder)), [`autonomy`] (ℒ, κ, μ), [`feedback`]
//! (λ, ρ, τ, the simulated human), [`compose`] (the CAS, Eq. 1) and [`agent`] (the learning
//! loop). [`prelude`] imports what building, composing, solving and running take;
//! [`CasBuilder`] composes a CAS with documented defaults and [`BuiltCas::solve`] returns its
//! policy by name ([`NamedPolicy`]). [`rand`] is the generator crate the agent draws from.
//!
//! # Design decisions
//! - The façade adds no model of its own: a [`BuiltCas`] owns exactly the parts a
//!   [`compose::Cas`] borrows (its [`compose::World`], κ and λ) and hands them out as the
//!   layers' own types, so everything below stays usable directly.
//! - Setters of [`CasBuilder`] only record; names are resolved and parts checked by
//!   [`CasBuilder::build`], so setters come in any order and none can fail.
//! - It depends on the agent and the layers below only, not on the experiment runner or the
//!   command line, so it compiles without their dependencies.

mod builder;
mod built;
mod error;
mod policy;
pub mod prelude;

pub use builder::{
    CasBuilder, DEFAULT_HUMAN_COST, DEFAULT_PROCEED, DEFAULT_SWITCH_COST, DEFAULT_WEIGHTS,
};
pub use built::BuiltCas;
pub use error::Error;
pub use policy::{Decision, NamedPolicy, PolicyEntry};

/// The learning loop ([`cas_agent`]): the agent, its configuration and metrics.
pub use cas_agent as agent;
/// The autonomy model ([`cas_autonomy`]): levels ℒ, κ, μ.
pub use cas_autonomy as autonomy;
/// The composer ([`cas_compose`]): the CAS as an SSP over S × ℒ (Eq. 1).
pub use cas_compose as compose;
/// The domain model ([`cas_domain`]): named states, features, [`DomainBuilder`](cas_domain::DomainBuilder).
pub use cas_domain as domain;
/// The human feedback model ([`cas_feedback`]): λ, ρ, τ, estimators, the simulated human.
pub use cas_feedback as feedback;
/// The solver ([`cas_solver`]): compile any SSP, solve it.
pub use cas_solver as solver;
/// The SSP vocabulary ([`cas_ssp`]): ids, the [`Ssp`](cas_ssp::Ssp) trait, generated instances.
pub use cas_ssp as ssp;
/// The random generators the agent draws from ([`rand`]), re-exported so that a program uses
/// the same version as [`agent`].
pub use rand;

/// Compiles and solves any SSP ([`solver::SparseSsp::compile`], then [`solver::solve`]).
///
/// # Errors
/// The model is not a valid SSP ([`Error::Compile`]), or the solver failed ([`Error::Solve`]).
///
/// ```
/// use cas::prelude::*;
/// use cas::ssp::generate::GridWorld;
///
/// let grid = GridWorld { width: 3, height: 3, slip: 0.0 };
/// let solution = cas::solve_ssp(&grid, &SolverConfig::default()).unwrap();
/// // Four moves from corner to corner.
/// assert!((solution.value(grid.initial_state()) - 4.0).abs() < 1e-5);
/// ```
pub fn solve_ssp(
    ssp: &dyn ssp::Ssp,
    config: &solver::SolverConfig,
) -> Result<solver::Solution, Error> {
    let model = solver::SparseSsp::compile(ssp)?;
    Ok(solver::solve(&model, config)?)
}
