#![doc = include_str!("../README.md")]
//!
//! The experiment layer of `cas`: a domain directory loaded into a whole CAS
//! ([`bundle::DomainBundle`]), experiment specifications ([`spec`]), and the runner that repeats
//! the learning loop over seeded, parallel trials and writes a run directory ([`mod@run`]).
//!
//! # Design decisions
//! - Every file of a domain directory is parsed by its owner crate; this crate only picks the
//!   loader of the kind `domain.ron` names (`kind: "campus"`; [`domain::kinds`]: the built-in
//!   kinds and those a downstream crate adds with [`domain::register`]), and collects every
//!   problem before failing. The runner, `cas inspect`/`solve`/`operate` see the domain
//!   only through the [`TaskDomain`] trait.
//! - Randomness: trial K of a run with base seed B draws from `ChaCha8Rng::seed_from_u64(B)` on
//!   streams 3K (the agent: execution and exploration), 3K + 1 (the simulated human's noise) and
//!   3K + 2 (the task draws), so results do not depend on the thread count or on the order trials
//!   finish, and changing the exploration rule does not change the sequence of tasks.
//! - Wall-clock times appear only in `manifest.json` and in log lines, never in the CSV files or
//!   `summary.md`, which are byte-identical for the same spec and seed.

pub mod bundle;
pub mod domain;
pub mod inspect;
pub mod limits;
mod progress;
pub mod run;
pub mod rundir;
pub mod scaffold;
pub mod settings;
pub mod spec;
pub mod suggest;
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
pub use scaffold::{ScaffoldError, scaffold};
pub use settings::run_settings;
pub use spec::{
    CompetenceSpec, ExperimentSpec, LoadedSpec, Setting, SpecError, SpecOrigin, SweepVariant,
    domain_of,
};
pub use sweep::{SweepSummary, run_sweep};
