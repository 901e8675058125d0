#![doc = include_str!("../README.md")]
//!
//! The owner of a domain directory: its six files loaded into every part of a CAS
//! ([`bundle::DomainBundle`]), the kinds `domain.ron` may name ([`domain::kinds`]), the
//! [`TaskDomain`] trait every consumer sees a domain through, experiment specifications
//! ([`spec`]), `cas new` ([`mod@scaffold`]) and did-you-mean for misspelt names ([`suggest`]).
//!
//! # Design decisions
//! - This crate sits below the experiment runner and beside nothing that draws, plots or
//!   writes run directories (no cas-report, csv, plotters, indicatif or rayon), so a tool that
//!   only needs a domain directory or a spec (the operator) does not compile the runner.
//!   The rule for what lives here: a module that reads or writes a domain directory or an
//!   experiment spec and needs nothing of the runner or the report; `inspect` (solves on the
//!   rayon pool), `settings` (cas-report's `RunSettings`), run directories and sweeps stay in
//!   `cas-experiment`, which re-exports this crate's items at their old paths.
//! - Every file of a domain directory is parsed by its owner crate; this crate only picks the
//!   loader of the kind `domain.ron` names (`kind: "campus"`; [`domain::kinds`]: the built-in
//!   kinds and those a downstream crate adds with [`domain::register`]), and collects every
//!   problem before failing.

pub mod bundle;
pub mod domain;
pub mod scaffold;
pub mod spec;
pub mod suggest;

pub use bundle::{BundleError, DomainBundle, Problem};
pub use domain::{DomainKind, Picture, RegisterError, Task, TaskChoice, TaskDomain, TaskSpec};
pub use scaffold::{ScaffoldError, scaffold};
pub use spec::{
    CompetenceSpec, ExperimentSpec, LoadedSpec, Setting, SpecError, SpecOrigin, SweepVariant,
    domain_of,
};
