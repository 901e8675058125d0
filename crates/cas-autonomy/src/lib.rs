#![doc = include_str!("../README.md")]
//!
//! # Design decisions
//! - A level is an index into an ordered [`Levels`] set; what it *means* is its [`Mode`], an
//!   exhaustive enum, so every `match` that gives Eq. 1 meaning breaks when a mode is added.
//!   Several levels may share a mode.
//! - κ is stored per domain (s, a) row ([`RowIndex`]), as a 16-bit [`LevelSet`], so any subset
//!   is expressible (the AV experiment needs {l₀, l₂}), and never empty: constructors and
//!   updates refuse an empty set with an error instead of leaving a state without actions.
//! - Adjacency ([`Levels::adjacent`]) is undirected and excludes the level itself; gated
//!   exploration adds the current level when it wants it.
//! - Rule files compile their patterns with `Pattern::compile_for_agent`: κ₀ is the agent's
//!   knowledge and may not mention hidden features.

mod cost;
mod files;
mod level;
mod profile;
pub mod rules;
mod share;

pub use cost::{AutonomyCost, SwitchCost};
pub use files::{KappaRules, LevelsConfig};
pub use level::{Adjacency, Level, LevelSet, Levels, LevelsError, Mode, UnknownLevel};
pub use profile::{AutonomyProfile, KappaError, RowIndex};
pub use rules::{LevelList, LevelRange};
pub use share::KappaClasses;

#[cfg(test)]
mod testutil;
