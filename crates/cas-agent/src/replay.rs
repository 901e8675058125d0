//! [`ReplayHuman`]: a human that answers from a recorded feedback log.
//!
//! # Matching
//! A question is matched on **(state, action, level, kind)**: the n-th time the agent asks a
//! given question it gets the answer recorded the n-th time that question appears in the log
//! (in file order, over all episodes and trials). Two reasons for this over matching on
//! (episode, step):
//! - **Exact re-runs.** With the same seed, configuration and warm start, the agent asks the
//!   same questions in the same order, so by induction every question gets the very answer the
//!   person gave at that point: the trajectory and κ are reproduced.
//! - **Comparisons.** Under another configuration (another exploration temperature, solver or
//!   seed) the agent's path differs, so (episode, step) would pair answers with unrelated
//!   questions. Matching on the question itself gives the person's answer *to that question*,
//!   as long as the log has one, and the stated [`Fallback`] otherwise.
//!
//! The episode and step of a record are therefore not used for matching; they stay in the log
//! for analysis.
//!
//! # Takeovers
//! A takeover (what the person did instead of the agent) is matched like any question; the
//! state it led to is not replayed but sampled again with the agent's draw, which under the
//! same seed is the same state. A log older than version 4 has no takeover records because a
//! person then could only hand the step to τ, so for such a log a missing takeover is
//! "handle it", not a fallback.

use std::collections::{BTreeMap, VecDeque};

use cas_autonomy::{Level, Levels, Mode};
use cas_domain::{ActionId, DomainModel, StateId};
use cas_feedback::{Human, HumanTruth, Signal, Takeover};

use crate::feedback_log::{Answer, AnswerKind, FeedbackLog, LogError};
use crate::observe::Observer;

/// What a [`ReplayHuman`] does when the log has no (more) answers to a question.
#[derive(Clone, Debug)]
pub enum Fallback {
    /// Halt the episode ([`crate::AgentError::Halted`]) with a message naming the question.
    Stop,
    /// Ask the simulated human (its answer uses the agent's draw, so the run stays seeded).
    Simulated(Box<HumanTruth>),
    /// A fixed answer.
    Fixed {
        /// Give the proceeding signal (⊕, ∅) if true, the stopping one (⊖, ⊘) if false.
        proceed: bool,
        /// Grant every permission if true, refuse every one if false; a human that refuses
        /// also withdraws the level after every stop, one that grants never does. Either
        /// hands every takeover to τ.
        grant: bool,
    },
}

type Question = (StateId, ActionId, Level, AnswerKind);

/// A human that answers from a feedback log; see the module documentation for the matching.
pub struct ReplayHuman<'a> {
    dm: &'a DomainModel,
    levels: &'a Levels,
    path: String,
    answers: BTreeMap<Question, VecDeque<Answer>>,
    asked: BTreeMap<Question, usize>,
    fallback: Fallback,
    halt: Option<String>,
    replayed: usize,
    fallbacks: usize,
    /// Whether the log records takeovers (a record of version 4 or later).
    records_takeovers: bool,
}

impl<'a> ReplayHuman<'a> {
    /// A human answering from `log`, resolved against `dm` (any task model of the domain) and
    /// `levels`.
    ///
    /// # Errors
    /// As [`FeedbackLog::resolve`]: a record that does not fit the domain, with its file:line.
    pub fn new(
        log: &FeedbackLog,
        dm: &'a DomainModel,
        levels: &'a Levels,
        fallback: Fallback,
    ) -> Result<ReplayHuman<'a>, LogError> {
        let mut answers: BTreeMap<Question, VecDeque<Answer>> = BTreeMap::new();
        for r in log.resolve(dm, levels)? {
            answers
                .entry((r.state, r.action, r.level, r.answer.kind()))
                .or_default()
                .push_back(r.answer);
        }
        let records_takeovers = log.records.iter().any(|r| r.record.v >= 4);
        Ok(ReplayHuman {
            dm,
            levels,
            path: log.path.clone(),
            answers,
            asked: BTreeMap::new(),
            fallback,
            halt: None,
            replayed: 0,
            fallbacks: 0,
            records_takeovers,
        })
    }

    /// Answers taken from the log so far.
    pub fn replayed(&self) -> usize {
        self.replayed
    }

    /// Answers given by the fallback so far.
    pub fn fallbacks(&self) -> usize {
        self.fallbacks
    }

    /// Answers in the log that were never asked for.
    pub fn unused(&self) -> usize {
        self.answers.values().map(VecDeque::len).sum()
    }

    fn next(&mut self, q: Question) -> Option<Answer> {
        *self.asked.entry(q).or_default() += 1;
        let answer = self.answers.get_mut(&q).and_then(VecDeque::pop_front);
        if answer.is_some() {
            self.replayed += 1;
        } else {
            self.fallbacks += 1;
        }
        answer
    }

    fn stop(&mut self, q: Question) {
        let (s, a, level, kind) = q;
        let what = match kind {
            AnswerKind::Signal => "signal",
            AnswerKind::Permission => "permission answer",
            AnswerKind::Withdrawal => "withdrawal answer",
            AnswerKind::Takeover => "takeover",
        };
        self.halt = Some(format!(
            "the feedback log {} has no {what} for action `{}` in state `{}` at level `{}` \
             (asked {} time(s); the fallback is to stop)",
            self.path,
            self.dm.action_name(a),
            self.dm.state_name(s),
            self.levels.name(level),
            self.asked[&q],
        ));
    }

    fn mode(&self, level: Level) -> Mode {
        self.levels.mode(level)
    }
}

impl Human for ReplayHuman<'_> {
    fn feedback(&mut self, s: StateId, a: ActionId, level: Level, draw: f64) -> Signal {
        let q = (s, a, level, AnswerKind::Signal);
        if let Some(Answer::Signal(signal)) = self.next(q) {
            return signal;
        }
        let pair = Signal::of_mode(self.mode(level));
        match &mut self.fallback {
            Fallback::Stop => {
                self.stop(q);
                // Discarded by the agent, which halts.
                Signal::None
            }
            Fallback::Simulated(truth) => truth.feedback(s, a, level, draw),
            Fallback::Fixed { proceed, .. } => match pair {
                [yes, no] => {
                    if *proceed {
                        *yes
                    } else {
                        *no
                    }
                }
                _ => Signal::None,
            },
        }
    }

    fn permit(&mut self, s: StateId, a: ActionId, level: Level) -> bool {
        let q = (s, a, level, AnswerKind::Permission);
        if let Some(Answer::Permission(granted)) = self.next(q) {
            return granted;
        }
        match &mut self.fallback {
            Fallback::Stop => {
                self.stop(q);
                false
            }
            Fallback::Simulated(truth) => truth.permit(s, a, level),
            Fallback::Fixed { grant, .. } => *grant,
        }
    }

    fn withdraw(&mut self, s: StateId, a: ActionId, level: Level, signal: Signal) -> bool {
        let q = (s, a, level, AnswerKind::Withdrawal);
        if let Some(Answer::Withdrawal(withdrawn)) = self.next(q) {
            return withdrawn;
        }
        match &mut self.fallback {
            Fallback::Stop => {
                self.stop(q);
                false
            }
            Fallback::Simulated(truth) => truth.withdraw(s, a, level, signal),
            Fallback::Fixed { grant, .. } => !*grant,
        }
    }

    fn take_over(
        &mut self,
        s: StateId,
        a: ActionId,
        level: Level,
        signal: Option<Signal>,
    ) -> Takeover {
        let q = (s, a, level, AnswerKind::Takeover);
        if !self.records_takeovers {
            // Not an answer from the log and not the fallback's: the only takeover there was.
            return Takeover::HandleIt;
        }
        if let Some(Answer::Takeover(choice, _)) = self.next(q) {
            return choice;
        }
        match &mut self.fallback {
            Fallback::Stop => {
                self.stop(q);
                Takeover::HandleIt
            }
            Fallback::Simulated(truth) => truth.take_over(s, a, level, signal),
            // A fixed human hands every takeover to τ, as the simulated one does.
            Fallback::Fixed { .. } => Takeover::HandleIt,
        }
    }
}

impl Observer for ReplayHuman<'_> {
    fn halt(&mut self) -> Option<String> {
        self.halt.clone()
    }
}
