//! One record of the log: the answer, who gave it, where, and the state it was given in.

use std::collections::BTreeMap;

use cas_autonomy::{Level, Levels};
use cas_domain::{ActionId, DomainModel, StateId};
use cas_feedback::{Signal, Takeover};
use serde::{Deserialize, Serialize};

/// The version written in every record's `v` field. Version 2 added `withdrawal` records,
/// version 3 the time a question was shown (`asked`) and the silence of a timeout
/// (`timeout`), version 4 `takeover` records (what the human did when they acted instead of
/// the agent, and where it led); a reader accepts versions 1 to 4 (the newer fields optional)
/// and refuses others.
pub const LOG_VERSION: u32 = 4;

/// The oldest version a reader accepts (version 1 has no `withdrawal` records).
pub const OLDEST_LOG_VERSION: u32 = 1;

/// Which kind of human gave an answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HumanKind {
    /// The simulated human (`human.ron`: λᴴ, κᴴ, ε).
    Simulated,
    /// A person at the terminal (`cas operate`).
    Operator,
    /// Answers replayed from an earlier log ([`crate::ReplayHuman`]).
    Replay,
}

impl HumanKind {
    /// `simulated`, `operator` or `replay`, as in the log.
    pub fn name(self) -> &'static str {
        match self {
            HumanKind::Simulated => "simulated",
            HumanKind::Operator => "operator",
            HumanKind::Replay => "replay",
        }
    }
}

/// Whether a record is a feedback signal, a permission answer, a withdrawal answer or a
/// takeover.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AnswerKind {
    /// [`Human::feedback`](cas_feedback::Human::feedback).
    Signal,
    /// [`Human::permit`](cas_feedback::Human::permit).
    Permission,
    /// [`Human::withdraw`](cas_feedback::Human::withdraw), asked after every stop (⊖ or ⊘).
    Withdrawal,
    /// [`Human::take_over`](cas_feedback::Human::take_over), asked at a manual level and
    /// after an override the human takes over (version 4).
    Takeover,
}

/// A takeover as the log spells it: `"handle_it"` (τ) or `{"act": "<action name>"}`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum LoggedTakeover {
    /// The human handled it their own way: the world moved by τ.
    HandleIt,
    /// The human did this domain action.
    Act(String),
}

/// A signal as the log spells it: `none` (∅), `approve` (⊕), `disapprove` (⊖), `override` (⊘).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LoggedSignal {
    /// ∅: at a supervised level the human let the agent act.
    None,
    /// ⊕: at a verified level the human approved.
    Approve,
    /// ⊖: at a verified level the human disapproved.
    Disapprove,
    /// ⊘: at a supervised level the human overrode the agent.
    Override,
}

impl From<Signal> for LoggedSignal {
    fn from(s: Signal) -> LoggedSignal {
        match s {
            Signal::None => LoggedSignal::None,
            Signal::Approve => LoggedSignal::Approve,
            Signal::Disapprove => LoggedSignal::Disapprove,
            Signal::Override => LoggedSignal::Override,
        }
    }
}

impl From<LoggedSignal> for Signal {
    fn from(s: LoggedSignal) -> Signal {
        match s {
            LoggedSignal::None => Signal::None,
            LoggedSignal::Approve => Signal::Approve,
            LoggedSignal::Disapprove => Signal::Disapprove,
            LoggedSignal::Override => Signal::Override,
        }
    }
}

/// One line of the log.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeedbackRecord {
    /// The format version, [`LOG_VERSION`].
    pub v: u32,
    /// When the answer was given (UTC).
    pub time: jiff::Timestamp,
    /// When the question was shown (UTC); absent in logs before version 3. `time − asked` is
    /// the response time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub asked: Option<jiff::Timestamp>,
    /// `true` when nobody answered and the question's timeout gave the answer (the silence
    /// of supervision, ∅); absent otherwise.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub timeout: bool,
    /// Who answered.
    pub human: HumanKind,
    /// The trial (0 for a single session).
    pub trial: u32,
    /// The episode, from 0.
    pub episode: u32,
    /// The step of the episode, from 0; `null` for a permission of the authors' κ update,
    /// which runs after the episode's last step.
    pub step: Option<usize>,
    /// `signal` or `permission`.
    pub kind: AnswerKind,
    /// The domain state's name.
    pub state: String,
    /// The domain state's id (checked against `state` when the log is read back).
    pub state_id: usize,
    /// The domain action's name.
    pub action: String,
    /// The level's name: the level acted at (`signal`) or asked for (`permission`).
    pub level: String,
    /// The signal (`signal` records only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub signal: Option<LoggedSignal>,
    /// Whether the level was granted (`permission` records only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub granted: Option<bool>,
    /// Whether the level was withdrawn from κ(s, a) after a stop (`withdrawal` records only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub withdrawn: Option<bool>,
    /// What the human did instead of the agent's `action` (`takeover` records only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub takeover: Option<LoggedTakeover>,
    /// The name of the domain state the takeover led to (`takeover` records only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub led_to: Option<String>,
    /// The state's visible features, name → value.
    pub features: BTreeMap<String, String>,
    /// The state's hidden features (seen by the human, never by the agent), name → value.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub hidden_features: BTreeMap<String, String>,
}

/// An answer, resolved against a domain.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Answer {
    /// A feedback signal.
    Signal(Signal),
    /// A permission answer: granted or not.
    Permission(bool),
    /// A withdrawal answer after a stop: withdrawn or not.
    Withdrawal(bool),
    /// A takeover: what the human did, and the domain state it led to.
    Takeover(Takeover, StateId),
}

impl Answer {
    /// `signal`, `permission` or `withdrawal`.
    pub fn kind(self) -> AnswerKind {
        match self {
            Answer::Signal(_) => AnswerKind::Signal,
            Answer::Permission(_) => AnswerKind::Permission,
            Answer::Withdrawal(_) => AnswerKind::Withdrawal,
            Answer::Takeover(..) => AnswerKind::Takeover,
        }
    }
}

/// A record resolved against a domain: ids instead of names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ResolvedRecord {
    /// The line of the log (1-based).
    pub line: usize,
    /// The trial.
    pub trial: u32,
    /// The episode.
    pub episode: u32,
    /// The step (`None`: the authors' κ update).
    pub step: Option<usize>,
    /// The domain state.
    pub state: StateId,
    /// The domain action.
    pub action: ActionId,
    /// The level.
    pub level: Level,
    /// The answer.
    pub answer: Answer,
}

/// What the records of one human's answers share besides the question and the answer: the
/// domain and levels they are named by, who answered, and where in the run.
#[derive(Clone, Copy, Debug)]
pub struct RecordContext<'a> {
    /// The domain whose state, action and features are recorded.
    pub dm: &'a DomainModel,
    /// The levels whose names are recorded.
    pub levels: &'a Levels,
    /// Who answered.
    pub human: HumanKind,
    /// The trial, the episode and the step (`None`: a permission of the authors' κ update).
    pub at: (u32, u32, Option<usize>),
}

/// The record of one answer, with the state's features from `dm`'s schema.
pub fn record_of(
    context: &RecordContext<'_>,
    s: StateId,
    a: ActionId,
    level: Level,
    answer: Answer,
) -> FeedbackRecord {
    let RecordContext {
        dm,
        levels,
        human,
        at: (trial, episode, step),
    } = *context;
    let schema = dm.schema();
    let mut features = BTreeMap::new();
    let mut hidden_features = BTreeMap::new();
    for (f, &code) in dm.feature_codes(s).iter().enumerate() {
        let name = schema.names()[f].clone();
        let value = schema.values(f)[usize::from(code)].clone();
        if schema.is_hidden(f) {
            hidden_features.insert(name, value);
        } else {
            features.insert(name, value);
        }
    }
    let (signal, granted, withdrawn) = match answer {
        Answer::Signal(s) => (Some(s.into()), None, None),
        Answer::Permission(g) => (None, Some(g), None),
        Answer::Withdrawal(w) => (None, None, Some(w)),
        Answer::Takeover(..) => (None, None, None),
    };
    let (takeover, led_to) = match answer {
        Answer::Takeover(choice, next) => (
            Some(match choice {
                Takeover::HandleIt => LoggedTakeover::HandleIt,
                Takeover::Act(b) => LoggedTakeover::Act(dm.action_name(b).to_string()),
            }),
            Some(dm.state_name(next).to_string()),
        ),
        _ => (None, None),
    };
    FeedbackRecord {
        v: LOG_VERSION,
        time: jiff::Timestamp::now(),
        asked: None,
        timeout: false,
        human,
        trial,
        episode,
        step,
        kind: answer.kind(),
        state: dm.state_name(s).to_string(),
        state_id: s.index(),
        action: dm.action_name(a).to_string(),
        level: levels.name(level).to_string(),
        signal,
        granted,
        withdrawn,
        takeover,
        led_to,
        features,
        hidden_features,
    }
}
