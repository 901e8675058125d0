//! [`LoggingHuman`]: any human, with every answer appended to a log.

use cas_autonomy::{Level, Levels};
use cas_domain::{ActionId, DomainModel, StateId};
use cas_feedback::{Human, Signal, Takeover};

use super::record::{Answer, HumanKind, RecordContext, record_of};
use super::write::FeedbackLogWriter;
use crate::observe::{EpisodeStart, Observer, StepStart};
use crate::{ObservedHuman, Step};

/// Any human whose every answer is appended to a feedback log.
///
/// Set the trial and episode with [`LoggingHuman::set_episode`] before each episode; the step
/// comes from the agent's hooks, so run episodes with
/// [`crate::Agent::run_episode_observed`]. The hooks and the halt are forwarded to the inner
/// human.
pub struct LoggingHuman<'a, H> {
    inner: H,
    dm: &'a DomainModel,
    levels: &'a Levels,
    kind: HumanKind,
    writer: FeedbackLogWriter,
    trial: u32,
    episode: u32,
    step: Option<usize>,
    failed: Option<String>,
    /// A takeover answered in this step, written when the step finishes: only then is the
    /// state it led to known.
    pending: Option<PendingTakeover>,
}

/// A takeover waiting for the state it leads to.
struct PendingTakeover {
    s: StateId,
    a: ActionId,
    level: Level,
    choice: Takeover,
    asked: jiff::Timestamp,
    answered: jiff::Timestamp,
}

impl<'a, H: ObservedHuman> LoggingHuman<'a, H> {
    /// Wraps `inner`, recording its answers as `kind` with the states of `dm` (any task model
    /// of the domain: they share states and features) into `writer`.
    pub fn new(
        inner: H,
        dm: &'a DomainModel,
        levels: &'a Levels,
        kind: HumanKind,
        writer: FeedbackLogWriter,
    ) -> LoggingHuman<'a, H> {
        LoggingHuman {
            inner,
            dm,
            levels,
            kind,
            writer,
            trial: 0,
            episode: 0,
            step: None,
            failed: None,
            pending: None,
        }
    }

    /// The trial and episode the next answers belong to.
    pub fn set_episode(&mut self, trial: u32, episode: u32) {
        self.trial = trial;
        self.episode = episode;
        self.step = None;
    }

    /// The wrapped human.
    pub fn inner(&self) -> &H {
        &self.inner
    }

    /// The wrapped human, mutably.
    pub fn inner_mut(&mut self) -> &mut H {
        &mut self.inner
    }

    /// The writer (its path and the number of records written).
    pub fn writer(&self) -> &FeedbackLogWriter {
        &self.writer
    }

    /// The wrapped human and the writer.
    pub fn into_parts(self) -> (H, FeedbackLogWriter) {
        (self.inner, self.writer)
    }

    /// Records `answer` to the question shown at `asked`, answered now.
    fn record(
        &mut self,
        s: StateId,
        a: ActionId,
        level: Level,
        answer: Answer,
        asked: jiff::Timestamp,
    ) {
        self.record_at(s, a, level, answer, asked, None);
    }

    /// Records `answer` to the question shown at `asked`, answered at `answered` (`None`:
    /// now).
    fn record_at(
        &mut self,
        s: StateId,
        a: ActionId,
        level: Level,
        answer: Answer,
        asked: jiff::Timestamp,
        answered: Option<jiff::Timestamp>,
    ) {
        if self.failed.is_some() {
            return;
        }
        let context = RecordContext {
            dm: self.dm,
            levels: self.levels,
            human: self.kind,
            at: (self.trial, self.episode, self.step),
        };
        let mut record = record_of(&context, s, a, level, answer);
        record.asked = Some(asked);
        if let Some(time) = answered {
            record.time = time;
        }
        // Only a signal can be silence; a stale flag must not make the log unreadable.
        record.timeout = matches!(answer, Answer::Signal(_)) && self.inner.answered_by_timeout();
        if let Err(e) = self.writer.write(&record) {
            self.failed = Some(format!("cannot write the feedback log: {e}"));
        }
    }
}

impl<H: ObservedHuman> Human for LoggingHuman<'_, H> {
    // The question is shown inside the inner human's call, so the time just before it is
    // when the question was shown and the time just after is when it was answered.
    fn feedback(&mut self, s: StateId, a: ActionId, level: Level, draw: f64) -> Signal {
        let asked = jiff::Timestamp::now();
        let signal = self.inner.feedback(s, a, level, draw);
        // An answer given with a halt is discarded by the agent, so it is not training data.
        if self.inner.halt().is_none() {
            self.record(s, a, level, Answer::Signal(signal), asked);
        }
        signal
    }

    fn permit(&mut self, s: StateId, a: ActionId, level: Level) -> bool {
        let asked = jiff::Timestamp::now();
        let granted = self.inner.permit(s, a, level);
        if self.inner.halt().is_none() {
            self.record(s, a, level, Answer::Permission(granted), asked);
        }
        granted
    }

    fn withdraw(&mut self, s: StateId, a: ActionId, level: Level, signal: Signal) -> bool {
        let asked = jiff::Timestamp::now();
        let withdrawn = self.inner.withdraw(s, a, level, signal);
        if self.inner.halt().is_none() {
            self.record(s, a, level, Answer::Withdrawal(withdrawn), asked);
        }
        withdrawn
    }

    fn take_over(
        &mut self,
        s: StateId,
        a: ActionId,
        level: Level,
        signal: Option<Signal>,
    ) -> Takeover {
        let asked = jiff::Timestamp::now();
        let choice = self.inner.take_over(s, a, level, signal);
        if self.inner.halt().is_none() {
            self.pending = Some(PendingTakeover {
                s,
                a,
                level,
                choice,
                asked,
                answered: jiff::Timestamp::now(),
            });
        }
        choice
    }
}

impl<H: ObservedHuman> Observer for LoggingHuman<'_, H> {
    fn episode_started(&mut self, start: &EpisodeStart<'_>) {
        self.inner.episode_started(start);
    }

    fn step_started(&mut self, at: &StepStart) {
        // A takeover whose step never finished (halted) is not training data.
        self.pending = None;
        self.step = Some(at.step);
        self.inner.step_started(at);
    }

    fn acting(&mut self, at: &StepStart, level: Level) {
        self.inner.acting(at, level);
    }

    fn step_finished(&mut self, step: &Step) {
        if let Some(p) = self.pending.take() {
            let answer = Answer::Takeover(p.choice, step.next_state);
            self.record_at(p.s, p.a, p.level, answer, p.asked, Some(p.answered));
        }
        self.inner.step_finished(step);
    }

    fn kappa_update_started(&mut self) {
        self.step = None;
        self.inner.kappa_update_started();
    }

    fn halt(&mut self) -> Option<String> {
        self.failed.clone().or_else(|| self.inner.halt())
    }

    fn answered_by_timeout(&mut self) -> bool {
        self.inner.answered_by_timeout()
    }
}
