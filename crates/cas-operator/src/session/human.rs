//! The humans a session runs, and the tracker between them and the agent that keeps an
//! episode's steps and defers its permission requests to the review.

use cas_agent::{EpisodeStart, ObservedHuman, Observer, Step, StepStart};
use cas_autonomy::Level;
use cas_domain::{ActionId, StateId};
use cas_feedback::{Human, Signal, Takeover};

/// A permission request of gated exploration deferred to the episode's review.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Deferred {
    /// The step it was asked at.
    pub step: usize,
    /// The level of the step before (the level part of the CAS state it was asked in).
    pub level_before: Level,
    /// The domain state.
    pub state: StateId,
    /// The domain action.
    pub action: ActionId,
    /// The level asked for.
    pub level: Level,
    /// The level the agent acted at instead (the plan's).
    pub planned: Level,
}

/// A human that can be shown the review of deferred permission requests before it is asked
/// them one by one ([`Human::permit`]). The defaults show nothing.
pub trait ReviewHuman: ObservedHuman {
    /// The review of `items` starts; `permit` follows for each, in order.
    fn review_started(&mut self, items: &[Deferred]) {
        let _ = items;
    }

    /// The review is over.
    fn review_finished(&mut self) {}
}

impl ReviewHuman for cas_agent::ReplayHuman<'_> {}

impl ReviewHuman for cas_feedback::HumanTruth {}

/// A human a session can run: an [`ObservedHuman`] told where each episode starts
/// ([`cas_agent::LoggingHuman::set_episode`]) and when a review of deferred permissions
/// starts and ends.
pub trait SessionHuman: ObservedHuman {
    /// Episode `episode` of trial `trial` starts.
    fn begin_episode(&mut self, trial: u32, episode: u32);

    /// As [`ReviewHuman::review_started`].
    fn review_started(&mut self, items: &[Deferred]);

    /// As [`ReviewHuman::review_finished`].
    fn review_finished(&mut self);
}

impl<H: ReviewHuman> SessionHuman for cas_agent::LoggingHuman<'_, H> {
    fn begin_episode(&mut self, trial: u32, episode: u32) {
        self.set_episode(trial, episode);
    }

    fn review_started(&mut self, items: &[Deferred]) {
        self.inner_mut().review_started(items);
    }

    fn review_finished(&mut self) {
        self.inner_mut().review_finished();
    }
}

/// Keeps the steps of an episode, so a halted episode's steps are not lost, and, when
/// `defer`, answers gated exploration's permission requests with "not now" (false) and keeps
/// them for the review.
pub(super) struct Tracker<'h> {
    pub(super) inner: &'h mut dyn SessionHuman,
    pub(super) steps: Vec<Step>,
    pub(super) defer: bool,
    /// The step being taken (`None` outside steps, e.g. in the authors' κ update, whose
    /// permissions are never deferred).
    pub(super) at: Option<StepStart>,
    pub(super) pending: Vec<Deferred>,
}

impl Human for Tracker<'_> {
    fn feedback(&mut self, s: StateId, a: ActionId, level: Level, draw: f64) -> Signal {
        self.inner.feedback(s, a, level, draw)
    }

    fn permit(&mut self, s: StateId, a: ActionId, level: Level) -> bool {
        if self.defer
            && let Some(at) = self.at
        {
            let d = Deferred {
                step: at.step,
                level_before: at.level_before,
                state: s,
                action: a,
                level,
                planned: at.planned_level,
            };
            if !self
                .pending
                .iter()
                .any(|p| (p.state, p.action, p.level) == (s, a, level))
            {
                self.pending.push(d);
            }
            return false;
        }
        self.inner.permit(s, a, level)
    }

    fn withdraw(&mut self, s: StateId, a: ActionId, level: Level, signal: Signal) -> bool {
        self.inner.withdraw(s, a, level, signal)
    }

    fn take_over(
        &mut self,
        s: StateId,
        a: ActionId,
        level: Level,
        signal: Option<Signal>,
    ) -> Takeover {
        self.inner.take_over(s, a, level, signal)
    }
}

impl Observer for Tracker<'_> {
    fn episode_started(&mut self, start: &EpisodeStart<'_>) {
        self.inner.episode_started(start);
    }

    fn step_started(&mut self, at: &StepStart) {
        self.at = Some(*at);
        self.inner.step_started(at);
    }

    fn acting(&mut self, at: &StepStart, level: Level) {
        self.inner.acting(at, level);
    }

    fn step_finished(&mut self, step: &Step) {
        self.steps.push(step.clone());
        self.inner.step_finished(step);
    }

    fn kappa_update_started(&mut self) {
        self.at = None;
        self.inner.kappa_update_started();
    }

    fn halt(&mut self) -> Option<String> {
        self.inner.halt()
    }

    fn answered_by_timeout(&mut self) -> bool {
        self.inner.answered_by_timeout()
    }
}
