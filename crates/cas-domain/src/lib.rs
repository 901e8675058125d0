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

mod model;
mod pattern;
mod source;

pub use cas_ssp::{ActionId, Ssp, StateId, Successor};
pub use model::{DomainBuilder, DomainError, DomainModel, FeatureSchema};
pub use pattern::{ActionFilter, CompiledPattern, Pattern, PatternError};
pub use source::{FileError, MAX_REPORTED, Problems, SourceFile, in_file_order};
