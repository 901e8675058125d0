//! Experiment specifications: `domains/experiments/*.ron`.
//!
//! A spec names the domain directory (relative to the spec file), the task distribution, the
//! budget (trials × episodes, the step cap), the exploration rule, the solver, the `--quick`
//! budget and the paper reference to compare with. Parsing goes through
//! [`cas_domain::SourceFile`] with `deny_unknown_fields`, so errors read `file:line:col`.
//! The three bundled specs are compiled into the crate ([`builtin`]).
//!
//! `settings` holds the spec's parts (exploration, solver, budget, paper, sweep settings),
//! `experiment` the spec itself and its validation, `load` a spec with its origin and text
//! ([`LoadedSpec`]) and its domain, `bundled` the specs compiled in; this module re-exports them.

pub use crate::domain::TaskSpec;

mod bundled;
mod experiment;
mod load;
mod settings;

pub use self::bundled::{BUILTIN, builtin, builtin_names};
pub use self::experiment::{
    ExperimentSpec, MAX_EPISODES, MAX_STEPS, MAX_TRIAL_EPISODES, MAX_TRIALS,
};
pub use self::load::{LoadedSpec, SpecError, SpecOrigin, domain_of};
pub use self::settings::{
    CompetenceSpec, ExplorationSpec, GatedScopeSpec, PaperSpec, QuickSpec, Setting, SolverSpec,
    SweepVariant,
};
