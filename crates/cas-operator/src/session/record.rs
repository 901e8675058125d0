//! `session.json`: what a session did, by name, and its writer.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::OperatorError;

/// A permission asked at a step.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PermissionRecord {
    /// The level asked for.
    pub level: String,
    /// The answer.
    pub granted: bool,
    /// Whether the question waited for the episode's review (`granted` is then false: the
    /// agent acted at its planned level; the answer is in [`EpisodeRecord::review`]).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub deferred: bool,
}

/// One answer of an episode's review of deferred permission requests.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReviewRecord {
    /// The step the agent asked at.
    pub step: usize,
    /// The state.
    pub state: String,
    /// The action.
    pub action: String,
    /// The level asked for.
    pub level: String,
    /// The answer.
    pub granted: bool,
}

/// One executed step, by name.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StepRecord {
    /// The state.
    pub state: String,
    /// The action.
    pub action: String,
    /// The level the plan chose.
    pub planned_level: String,
    /// The level acted at.
    pub level: String,
    /// The signal, at verified and supervised levels.
    pub signal: Option<cas_agent::feedback_log::LoggedSignal>,
    /// The permission asked by gated exploration, if any.
    pub permission: Option<PermissionRecord>,
    /// What the person did when they acted instead of the agent (`handle_it`, or `act` with
    /// the action they did); absent when the agent acted.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub takeover: Option<cas_agent::feedback_log::LoggedTakeover>,
    /// C̄ of the step: of the executed action (the person's, when they did one).
    pub cost: f64,
    /// The state reached.
    pub next_state: String,
}

/// One episode of a session.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EpisodeRecord {
    /// The episode, from 0.
    pub episode: u32,
    /// Every executed step.
    pub steps: Vec<StepRecord>,
    /// The sum of the steps' costs.
    pub realised_cost: f64,
    /// Whether the last step reached a goal.
    pub reached_goal: bool,
    /// Whether the episode hit the step cap.
    pub truncated: bool,
    /// Why the episode was halted, if it was.
    pub halted: Option<String>,
    /// The review of the deferred permission requests at the episode's end (batched
    /// permissions only; omitted when empty).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub review: Vec<ReviewRecord>,
}

/// κ(s, a) where it differs from κ₀.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct KappaRecord {
    /// The state.
    pub state: String,
    /// The action.
    pub action: String,
    /// κ₀(s, a).
    pub kappa0: Vec<String>,
    /// κ(s, a) at the end of the session.
    pub kappa: Vec<String>,
}

/// What a session did: its episodes, why it stopped early (if it did) and its final κ.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SessionOutcome {
    /// The episodes run (the last one partial if halted).
    pub episodes: Vec<EpisodeRecord>,
    /// Why the session stopped before its last episode ended.
    pub halted: Option<String>,
    /// Every (s, a) whose κ differs from κ₀ at the end.
    pub kappa: Vec<KappaRecord>,
}

/// `session.json`: the session's settings and outcome.
#[derive(Clone, Debug, Serialize)]
pub struct SessionFile<'a> {
    /// The spec or domain directory.
    pub source: &'a str,
    /// `campus` or `av-passing`.
    pub domain: &'a str,
    /// The task.
    pub task: &'a str,
    /// The agent's seed.
    pub seed: u64,
    /// `operator`, `replay` or `simulated`.
    pub human: &'a str,
    /// Seconds of silence after which a supervised question is answered ∅, if set.
    pub supervise_timeout: Option<f64>,
    /// Whether permission requests waited for a review at each episode's end.
    pub batch_permissions: bool,
    /// The feedback log written (relative to the session directory).
    pub feedback_log: &'a str,
    /// Records written to it in this session.
    pub records: usize,
    /// The warm start, if any.
    pub warm_start: Option<WarmStartRecord>,
    /// The outcome.
    #[serde(flatten)]
    pub outcome: &'a SessionOutcome,
}

/// A warm start in `session.json`.
#[derive(Clone, Debug, Serialize)]
pub struct WarmStartRecord {
    /// The log read.
    pub log: String,
    /// Signals fed to λ̂.
    pub signals: usize,
    /// Grants that widened κ.
    pub grants: usize,
    /// Grants of levels already allowed.
    pub already_allowed: usize,
    /// Refusals read (they change nothing).
    pub refusals: usize,
    /// Withdrawals that narrowed κ.
    pub withdrawals: usize,
    /// Takeovers read where the person handled it (τ); they change nothing.
    pub handled: usize,
    /// Takeovers read where the person did an action; they change nothing.
    pub acted: usize,
}

/// Writes `session.json` into `dir` (through a temporary file, so it is whole or absent).
///
/// # Errors
/// [`OperatorError::Io`] if the file cannot be written.
pub fn write_session(dir: &Path, file: &SessionFile<'_>) -> Result<PathBuf, OperatorError> {
    let path = dir.join("session.json");
    let text = serde_json::to_string_pretty(file).expect("a session serialises") + "\n";
    cas_domain::write_atomic(&path, text.as_bytes()).map_err(|(path, source)| {
        OperatorError::Io {
            path: path.display().to_string(),
            source,
        }
    })?;
    Ok(path)
}
