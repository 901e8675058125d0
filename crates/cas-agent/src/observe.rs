//! Watching an episode from the human's side: the hooks [`Agent::run_episode_observed`] calls
//! around every step, and a way for the human to halt the episode.
//!
//! [`Human`] answers questions, but an answer alone does not say *where* in the episode it was
//! given (the step, what the agent planned, λ̂ at the episode start). A person at a terminal
//! needs that context to judge, and a feedback log needs it to record the answer. The hooks
//! give it without changing [`Human`]: a type implements both traits and is passed as one
//! [`ObservedHuman`].
//!
//! Every hook has an empty default, so a plain human opts in with `impl Observer for X {}`.
//! The hooks draw no random numbers, so observing never changes a seeded episode.
//!
//! [`Agent::run_episode_observed`]: crate::Agent::run_episode_observed

use cas_autonomy::{AutonomyProfile, Level};
use cas_domain::{ActionId, StateId};
use cas_feedback::{FeedbackProfile, Human, HumanTruth, Signal, Takeover};

use crate::episode::Step;
use crate::plan::Plan;

/// What the agent plans with at the episode start.
#[derive(Clone, Copy, Debug)]
pub struct EpisodeStart<'a> {
    /// λ̂ as fitted at the episode start (every plan and re-plan of the episode uses it).
    pub lambda: &'a FeedbackProfile,
    /// κ at the episode start.
    pub kappa: &'a AutonomyProfile,
    /// The episode-start plan.
    pub plan: &'a Plan,
}

/// A step about to be taken: the plan's choice, before exploration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StepStart {
    /// The step's index in the episode (0 for the first step).
    pub step: usize,
    /// The domain state s.
    pub state: StateId,
    /// The level of the previous step (the start level for the first step).
    pub level_before: Level,
    /// The domain action a the plan chose.
    pub action: ActionId,
    /// The level the plan chose (exploration may change it; see [`Observer::acting`]).
    pub planned_level: Level,
}

/// Hooks called by [`crate::Agent::run_episode_observed`], in this order per episode:
/// `episode_started`; per step `step_started`, any [`Human::permit`] of gated exploration,
/// `acting`, any [`Human::feedback`], any [`Human::take_over`], any [`Human::withdraw`],
/// `step_finished`; then, under the authors' κ update,
/// `kappa_update_started` and its [`Human::permit`] calls. [`Observer::halt`] is asked after
/// every hook and every answer.
pub trait Observer {
    /// The episode-start plan is made.
    fn episode_started(&mut self, start: &EpisodeStart<'_>) {
        let _ = start;
    }

    /// A step starts: the plan chose `at.action` at `at.planned_level`.
    fn step_started(&mut self, at: &StepStart) {
        let _ = at;
    }

    /// The step is executed at `level` (after exploration): at a manual level the human does
    /// it, at an unsupervised level nobody is asked.
    fn acting(&mut self, at: &StepStart, level: Level) {
        let _ = (at, level);
    }

    /// The step is done.
    fn step_finished(&mut self, step: &Step) {
        let _ = step;
    }

    /// The authors' once-per-episode κ update starts (its permissions belong to no step).
    fn kappa_update_started(&mut self) {}

    /// `Some(reason)` to halt the episode now: [`crate::Agent::run_episode_observed`] returns
    /// [`crate::AgentError::Halted`] with the reason. An answer returned together with a halt
    /// is discarded. The default never halts.
    fn halt(&mut self) -> Option<String> {
        None
    }

    /// Whether the last answer was given by a timeout (nobody pressed a key in time: the
    /// silence of supervision), so a feedback log can tell silence from a key. The default:
    /// never.
    fn answered_by_timeout(&mut self) -> bool {
        false
    }
}

/// A [`Human`] that is also an [`Observer`]: what [`crate::Agent::run_episode_observed`] takes.
pub trait ObservedHuman: Human + Observer {}

impl<T: Human + Observer + ?Sized> ObservedHuman for T {}

/// The simulated human needs no context.
impl Observer for HumanTruth {}

/// Any [`Human`] as an [`ObservedHuman`] that ignores the hooks and never halts.
pub struct Unobserved<'h>(pub &'h mut dyn Human);

impl Human for Unobserved<'_> {
    fn feedback(&mut self, s: StateId, a: ActionId, level: Level, draw: f64) -> Signal {
        self.0.feedback(s, a, level, draw)
    }

    fn permit(&mut self, s: StateId, a: ActionId, level: Level) -> bool {
        self.0.permit(s, a, level)
    }

    fn withdraw(&mut self, s: StateId, a: ActionId, level: Level, signal: Signal) -> bool {
        self.0.withdraw(s, a, level, signal)
    }

    fn take_over(
        &mut self,
        s: StateId,
        a: ActionId,
        level: Level,
        signal: Option<Signal>,
    ) -> Takeover {
        self.0.take_over(s, a, level, signal)
    }
}

impl Observer for Unobserved<'_> {}
