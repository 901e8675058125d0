//! What an episode did: its steps, the changes of κ and the permission requests, and the
//! plan it started from ([`EpisodeLog`]). The agent writes it, an [`crate::Observer`] sees each
//! step as it is taken, and the metrics read it.

use cas_autonomy::{Level, LevelSet};
use cas_domain::{ActionId, StateId};
use cas_feedback::{Signal, Takeover};

use crate::plan::{Compilation, Plan};

/// One executed step.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// The domain state s the step was taken in.
    pub state: StateId,
    /// The level component of the CAS state s̄ = (s, l_prev): the level of the previous step
    /// (the start level for the first step).
    pub level_before: Level,
    /// The domain action a the agent chose (when the human took over and did another one,
    /// that one is [`Step::executed`]).
    pub action: ActionId,
    /// The level the action was executed at (after exploration).
    pub level: Level,
    /// The level the plan chose (before exploration).
    pub planned_level: Level,
    /// The human's signal, at verified and supervised levels.
    pub signal: Option<Signal>,
    /// The level gated exploration asked permission for, and the answer.
    pub permission: Option<(Level, bool)>,
    /// Whether the human, having stopped the step (⊖ or ⊘), withdrew `level` from κ(s, a)
    /// ([`Human::withdraw`](cas_feedback::Human::withdraw)).
    pub withdrawn: bool,
    /// What the human did when they acted instead of the agent (at a manual level, and after
    /// an override whose effect is that the human takes over): handled it (τ) or did an
    /// action, which may differ from `action`; `None` when the agent acted or was stopped in
    /// place.
    pub takeover: Option<Takeover>,
    /// The step's cost: C̄(s̄, (a, level)) with the expected signal cost replaced by the cost
    /// of the signal received (`HumanCost::signal_cost`; C̄ itself when no signal has a cost),
    /// where a is the action executed: [`Step::executed`].
    pub cost: f64,
    /// The domain state the step led to.
    pub next_state: StateId,
}

impl Step {
    /// The domain action that was executed: the human's when they took over with an action,
    /// else the planned `action` (also when the human handled it by τ, whose successors are
    /// τ(s, action, ·)).
    pub fn executed(&self) -> ActionId {
        match self.takeover {
            Some(Takeover::Act(b)) => b,
            _ => self.action,
        }
    }
}

/// A change of κ(s, a) made during an episode (a grant by gated exploration, or the authors'
/// update after execution).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KappaChange {
    /// The domain state.
    pub state: StateId,
    /// The domain action.
    pub action: ActionId,
    /// κ(s, a) before.
    pub before: LevelSet,
    /// κ(s, a) after.
    pub after: LevelSet,
}

/// One call of [`Human::permit`](cas_feedback::Human::permit).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PermissionRequest {
    /// The domain state.
    pub state: StateId,
    /// The domain action.
    pub action: ActionId,
    /// The level asked for.
    pub level: Level,
    /// The answer.
    pub granted: bool,
}

/// What happened in one episode.
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodeLog {
    /// V̄(s̄₀) of the plan made at the episode start (under λ̂ and κ as they were then).
    pub expected_cost: f64,
    /// The sum of the executed steps' costs ([`Step::cost`]).
    pub realised_cost: f64,
    /// Every executed step, in order.
    pub steps: Vec<Step>,
    /// Whether the episode hit `max_steps` before reaching a goal.
    pub truncated: bool,
    /// The episode-start plan (policy, values, κ at the start).
    pub plan: Plan,
    /// Solves in the episode: 1 for the episode-start plan plus one per re-plan.
    pub solves: u32,
    /// Whether the episode-start plan was compiled anew or refilled.
    pub compilation: Compilation,
    /// Every change of κ in the episode, in order.
    pub kappa_changes: Vec<KappaChange>,
    /// Every permission request to the human in the episode, in order.
    pub permission_requests: Vec<PermissionRequest>,
}

impl EpisodeLog {
    /// The signals received, in order.
    pub fn signals(&self) -> impl Iterator<Item = Signal> + '_ {
        self.steps.iter().filter_map(|s| s.signal)
    }
}
