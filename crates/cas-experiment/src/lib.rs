#![doc = include_str!("../README.md")]
//!
//! The experiment layer of `cas`: the runner that repeats the learning loop over seeded,
//! parallel trials and writes a run directory ([`mod@run`]), sweeps ([`sweep`]) and `cas
//! inspect`/`solve` ([`mod@inspect`]). Domain directories ([`bundle::DomainBundle`]), the kinds'
//! registry ([`domain`]) and experiment specifications ([`spec`]) are `cas-bundle`'s,
//! re-exported here at the paths they have always had.
//!
//! # Design decisions
//! - The runner and `cas inspect`/`solve` see the domain only through the [`TaskDomain`]
//!   trait; which loader reads `domain.ron` is `cas-bundle`'s business.
//! - Randomness: trial K of a run with base seed B draws from `ChaCha8Rng::seed_from_u64(B)` on
//!   streams 3K (the agent: execution and exploration), 3K + 1 (the simulated human's noise) and
//!   3K + 2 (the task draws), so results do not depend on the thread count or on the order trials
//!   finish, and changing the exploration rule does not change the sequence of tasks.
//! - Wall-clock times appear only in `manifest.json` and in log lines, never in the CSV files or
//!   `summary.md`, which are byte-identical for the same spec and seed.

// The domain directory's owner, at the paths this crate has always offered them.
// (`scaffold` names both the module and its function, as before.)
pub use cas_bundle::{bundle, domain, scaffold, spec, suggest};
pub mod inspect;
pub mod limits;
mod progress;
pub mod run;
pub mod rundir;
pub mod settings;
pub mod sweep;

pub use bundle::{BundleError, DomainBundle, Problem};
pub use domain::{DomainKind, Picture, RegisterError, Task, TaskChoice, TaskDomain, TaskSpec};
pub use inspect::{Inspection, Lambda, SolveReport, inspect, solve_domain};
pub use progress::ProgressMode;
pub use run::{
    RunError, RunMode, RunOptions, RunStatus, RunSummary, SimulatedHuman, SolveTimeStats,
    TrialRows, TrialSeeds, TrialSink, agent_config, level_table, plan, run,
};
pub use rundir::{GitInfo, Provenance};
pub use scaffold::ScaffoldError;
pub use settings::{paper_reference, run_settings};
pub use spec::{
    CompetenceSpec, ExperimentSpec, LoadedSpec, Setting, SpecError, SpecOrigin, SweepVariant,
    domain_of,
};
pub use sweep::{SweepSummary, run_sweep};
