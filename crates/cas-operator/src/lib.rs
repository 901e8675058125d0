#![doc = include_str!("../README.md")]
//!
//! # Design decisions
//! - The person is a [`cas_feedback::Human`]: the agent calls [`OperatorHuman`] from inside
//!   `run_episode`, and it draws the screen and blocks on a key there. The context it shows
//!   (the plan's action and level, λ̂ at the episode start, the step) comes from the agent's
//!   [`cas_agent::Observer`] hooks, so the agent's API is unchanged.
//! - `q` is a halt ([`cas_agent::Observer::halt`]): the agent discards the answer being asked
//!   for and returns, the session saves what it has, and the terminal guard restores the
//!   terminal (also on panic).
//! - The screen is a pure function of the context ([`view::render`]), so it is tested with
//!   ratatui's test backend as well as through a real pseudo-terminal.
//! - Sessions take the task, exploration, solver and seed from an experiment spec (or defaults
//!   for a bare domain directory), so a person's session and a simulated experiment can be
//!   compared setting for setting.

mod operator;
pub mod report;
mod session;
pub mod view;
pub mod words;

pub use operator::{OperatorHuman, TerminalGuard};
pub use report::SessionReport;
pub use session::{
    Deferred, EpisodeRecord, KappaRecord, PermissionRecord, ReviewHuman, ReviewRecord, Session,
    SessionFile, SessionHuman, SessionOptions, SessionOutcome, StepRecord, WarmStartRecord,
    write_session,
};

/// Why a session could not run.
#[derive(Debug, thiserror::Error)]
pub enum OperatorError {
    /// The experiment spec (or its domain) could not be loaded.
    #[error("{0}")]
    Spec(cas_bundle::SpecError),
    /// The domain directory could not be loaded.
    #[error("{0}")]
    Bundle(cas_bundle::BundleError),
    /// The task does not fit the domain.
    #[error("{0}")]
    Task(String),
    /// The feedback log could not be read or does not fit the domain.
    #[error("{0}")]
    Log(cas_agent::LogError),
    /// The agent failed.
    #[error("{0}")]
    Agent(Box<cas_agent::AgentError>),
    /// A file of a session directory is not what `cas operate` writes (file, line and field).
    #[error("{0}")]
    Invalid(String),
    /// A file could not be written, or the terminal could not be used.
    #[error("{path}: {source}")]
    Io {
        /// The file or device.
        path: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
}
