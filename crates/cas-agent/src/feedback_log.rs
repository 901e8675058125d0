//! The feedback log: one JSON line per signal and per permission answer, from any human.
//!
//! The log is the agent's training data: [`warm_start`] feeds a log into a fresh κ and λ̂
//! estimator, and [`crate::ReplayHuman`] answers from it. [`LoggingHuman`] writes it around
//! any [`Human`] (simulated, operator or replay). The format (every field) is documented in
//! `docs/operator.md`.
//!
//! # Design decisions
//! - States, actions and levels are recorded by *name* (with the state id as a check), so a
//!   log stays readable and is refused, line by line, by a domain it does not fit.
//! - The writer writes each record with one `write` call of the whole line and flushes it, so a
//!   crash loses at most the line being written; the reader reports such a torn last line by
//!   its line number like any other bad line.
//! - A write error cannot be returned from [`Human::feedback`], so [`LoggingHuman`] halts the
//!   episode instead ([`Observer::halt`]): an unrecorded answer must not be learned from.

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use cas_autonomy::{AutonomyProfile, KappaClasses, Level, Levels, Mode};
use cas_domain::{ActionId, DomainModel, StateId};
use cas_feedback::{FeedbackEstimator, Human, Signal};
use serde::{Deserialize, Serialize};

use crate::observe::{EpisodeStart, Observer, StepStart};
use crate::{ObservedHuman, Step};

/// The version written in every record's `v` field. Version 2 added `withdrawal` records,
/// version 3 the time a question was shown (`asked`) and the silence of a timeout
/// (`timeout`); a reader accepts versions 1 to 3 (the newer fields optional) and refuses
/// others.
pub const LOG_VERSION: u32 = 3;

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

/// Whether a record is a feedback signal, a permission answer or a withdrawal answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AnswerKind {
    /// [`Human::feedback`].
    Signal,
    /// [`Human::permit`].
    Permission,
    /// [`Human::withdraw`], asked after every stop (⊖ or ⊘).
    Withdrawal,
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
}

impl Answer {
    /// `signal`, `permission` or `withdrawal`.
    pub fn kind(self) -> AnswerKind {
        match self {
            Answer::Signal(_) => AnswerKind::Signal,
            Answer::Permission(_) => AnswerKind::Permission,
            Answer::Withdrawal(_) => AnswerKind::Withdrawal,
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

/// Why a log could not be written, read or used.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// The file could not be opened, read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A line is not a valid record, or names something the domain does not have.
    #[error("{path}:{line}: {message}")]
    Invalid {
        /// The file.
        path: String,
        /// The line, 1-based.
        line: usize,
        /// What is wrong, naming the field.
        message: String,
    },
}

/// A record with the line it was read from.
#[derive(Clone, Debug, PartialEq)]
pub struct LoggedRecord {
    /// The line, 1-based.
    pub line: usize,
    /// The record.
    pub record: FeedbackRecord,
}

/// A parsed log: its name (for messages) and its records in file order.
#[derive(Clone, Debug, PartialEq)]
pub struct FeedbackLog {
    /// The file name errors are reported under.
    pub path: String,
    /// The records, in file order.
    pub records: Vec<LoggedRecord>,
}

impl FeedbackLog {
    /// Reads and parses the log at `path`.
    ///
    /// # Errors
    /// [`LogError::Io`] if it cannot be read, else as [`FeedbackLog::parse`].
    pub fn read(path: impl AsRef<Path>) -> Result<FeedbackLog, LogError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| LogError::Io {
            path: name.clone(),
            source,
        })?;
        FeedbackLog::parse(&name, &text)
    }

    /// Parses `text` (JSON lines; blank lines are skipped), reported as `path`.
    ///
    /// # Errors
    /// [`LogError::Invalid`] for the first bad line: not JSON, a missing or unknown field, a
    /// version other than [`LOG_VERSION`], or a `signal`/`granted` field that does not match
    /// `kind`.
    pub fn parse(path: &str, text: &str) -> Result<FeedbackLog, LogError> {
        let mut records = Vec::new();
        for (k, raw) in text.lines().enumerate() {
            let line = k + 1;
            if raw.trim().is_empty() {
                continue;
            }
            let invalid = |message: String| LogError::Invalid {
                path: path.to_string(),
                line,
                message,
            };
            let record: FeedbackRecord = serde_json::from_str(raw)
                .map_err(|e| invalid(format!("not a feedback record: {e}")))?;
            if !(OLDEST_LOG_VERSION..=LOG_VERSION).contains(&record.v) {
                return Err(invalid(format!(
                    "field `v`: log format version {} is not supported (this build reads \
                     {OLDEST_LOG_VERSION} to {LOG_VERSION})",
                    record.v
                )));
            }
            let fields = (
                record.signal.is_some(),
                record.granted.is_some(),
                record.withdrawn.is_some(),
            );
            match (record.kind, fields) {
                (AnswerKind::Signal, (true, false, false))
                | (AnswerKind::Permission, (false, true, false))
                | (AnswerKind::Withdrawal, (false, false, true)) => {}
                (AnswerKind::Signal, _) => {
                    return Err(invalid(
                        "a `signal` record needs the field `signal` and neither `granted` nor \
                         `withdrawn`"
                            .to_string(),
                    ));
                }
                (AnswerKind::Permission, _) => {
                    return Err(invalid(
                        "a `permission` record needs the field `granted` and neither `signal` \
                         nor `withdrawn`"
                            .to_string(),
                    ));
                }
                (AnswerKind::Withdrawal, _) => {
                    return Err(invalid(
                        "a `withdrawal` record needs the field `withdrawn` and neither \
                         `signal` nor `granted`"
                            .to_string(),
                    ));
                }
            }
            if record.kind == AnswerKind::Withdrawal && record.v < 2 {
                return Err(invalid(
                    "a `withdrawal` record needs log format version 2 (field `v`)".to_string(),
                ));
            }
            if record.v < 3 && (record.asked.is_some() || record.timeout) {
                return Err(invalid(format!(
                    "field `{}` needs log format version 3 (field `v`)",
                    if record.asked.is_some() {
                        "asked"
                    } else {
                        "timeout"
                    }
                )));
            }
            if record.timeout && record.kind != AnswerKind::Signal {
                return Err(invalid(
                    "field `timeout`: only a `signal` record can be given by a timeout".to_string(),
                ));
            }
            records.push(LoggedRecord { line, record });
        }
        Ok(FeedbackLog {
            path: path.to_string(),
            records,
        })
    }

    /// Every record resolved against `dm` and `levels`, in file order.
    ///
    /// # Errors
    /// [`LogError::Invalid`] for the first record naming a state, action or level the domain
    /// does not have, a state id that is not the named state's, an action not applicable in
    /// the state, or a signal the level's mode cannot give.
    pub fn resolve(
        &self,
        dm: &DomainModel,
        levels: &Levels,
    ) -> Result<Vec<ResolvedRecord>, LogError> {
        self.records
            .iter()
            .map(|r| resolve_record(&self.path, r, dm, levels))
            .collect()
    }
}

fn resolve_record(
    path: &str,
    logged: &LoggedRecord,
    dm: &DomainModel,
    levels: &Levels,
) -> Result<ResolvedRecord, LogError> {
    let r = &logged.record;
    let invalid = |message: String| LogError::Invalid {
        path: path.to_string(),
        line: logged.line,
        message,
    };
    let state = dm.state_id(&r.state).ok_or_else(|| {
        invalid(format!(
            "field `state`: `{}` is not a state of domain `{}`",
            r.state,
            dm.name()
        ))
    })?;
    if state.index() != r.state_id {
        return Err(invalid(format!(
            "field `state_id`: {} is not the id of state `{}` (which is {}): the log was \
             written for another version of the domain",
            r.state_id,
            r.state,
            state.index()
        )));
    }
    let action = dm.action_id(&r.action).ok_or_else(|| {
        invalid(format!(
            "field `action`: `{}` is not an action of domain `{}` (actions: {})",
            r.action,
            dm.name(),
            dm.action_names().join(", ")
        ))
    })?;
    if dm.row_of(state, action).is_none() {
        return Err(invalid(format!(
            "field `action`: `{}` is not applicable in state `{}`",
            r.action, r.state
        )));
    }
    let level = levels.level(&r.level).ok_or_else(|| {
        invalid(format!(
            "field `level`: `{}` is not a level (levels: {})",
            r.level,
            levels.names().join(", ")
        ))
    })?;
    let answer = match (r.signal, r.granted, r.withdrawn) {
        (Some(s), _, _) => {
            let signal = Signal::from(s);
            let mode = levels.mode(level);
            if !signal.possible_at(mode) {
                return Err(invalid(format!(
                    "field `signal`: level `{}` ({mode:?}) cannot give the signal {signal:?}",
                    r.level
                )));
            }
            Answer::Signal(signal)
        }
        (None, Some(g), _) => Answer::Permission(g),
        (None, None, Some(w)) => {
            if levels.mode(level) == cas_autonomy::Mode::Manual {
                return Err(invalid(format!(
                    "field `withdrawn`: level `{}` is manual: the human never stops it, so it \
                     is never withdrawn",
                    r.level
                )));
            }
            Answer::Withdrawal(w)
        }
        (None, None, None) => unreachable!("checked by FeedbackLog::parse"),
    };
    Ok(ResolvedRecord {
        line: logged.line,
        trial: r.trial,
        episode: r.episode,
        step: r.step,
        state,
        action,
        level,
        answer,
    })
}

/// The record of one answer, with the state's features from `dm`'s schema.
#[allow(clippy::too_many_arguments)]
pub fn record_of(
    dm: &DomainModel,
    levels: &Levels,
    human: HumanKind,
    (trial, episode, step): (u32, u32, Option<usize>),
    s: StateId,
    a: ActionId,
    level: Level,
    answer: Answer,
) -> FeedbackRecord {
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
        features,
        hidden_features,
    }
}

/// Appends records to a log file, one flushed line each.
#[derive(Debug)]
pub struct FeedbackLogWriter {
    file: File,
    path: PathBuf,
    written: usize,
}

impl FeedbackLogWriter {
    /// Opens `path` for appending (created if missing; existing records are kept, so a session
    /// can continue a log).
    ///
    /// # Errors
    /// [`LogError::Io`] if the file cannot be opened.
    pub fn append(path: impl AsRef<Path>) -> Result<FeedbackLogWriter, LogError> {
        let path = path.as_ref().to_path_buf();
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .map_err(|source| LogError::Io {
                path: path.display().to_string(),
                source,
            })?;
        Ok(FeedbackLogWriter {
            file,
            path,
            written: 0,
        })
    }

    /// The file written to.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The records written by this writer.
    pub fn written(&self) -> usize {
        self.written
    }

    /// Writes `record` as one line and flushes it.
    ///
    /// # Errors
    /// [`LogError::Io`] if the write fails.
    pub fn write(&mut self, record: &FeedbackRecord) -> Result<(), LogError> {
        let mut line = serde_json::to_string(record).expect("a record serialises");
        line.push('\n');
        let io = |source| LogError::Io {
            path: self.path.display().to_string(),
            source,
        };
        // One write of the whole line: with O_APPEND a line is never interleaved or torn
        // except by a crash in the middle of this call.
        self.file.write_all(line.as_bytes()).map_err(io)?;
        self.file.flush().map_err(io)?;
        self.written += 1;
        Ok(())
    }
}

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

    /// Records `answer` to the question shown at `asked`.
    fn record(
        &mut self,
        s: StateId,
        a: ActionId,
        level: Level,
        answer: Answer,
        asked: jiff::Timestamp,
    ) {
        if self.failed.is_some() {
            return;
        }
        let mut record = record_of(
            self.dm,
            self.levels,
            self.kind,
            (self.trial, self.episode, self.step),
            s,
            a,
            level,
            answer,
        );
        record.asked = Some(asked);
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
}

impl<H: ObservedHuman> Observer for LoggingHuman<'_, H> {
    fn episode_started(&mut self, start: &EpisodeStart<'_>) {
        self.inner.episode_started(start);
    }

    fn step_started(&mut self, at: &StepStart) {
        self.step = Some(at.step);
        self.inner.step_started(at);
    }

    fn acting(&mut self, at: &StepStart, level: Level) {
        self.inner.acting(at, level);
    }

    fn step_finished(&mut self, step: &Step) {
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

/// What [`warm_start`] fed in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WarmStart {
    /// Signals observed by the estimator.
    pub signals: usize,
    /// Granted permissions that widened κ (a grant of a level already in κ is not counted).
    pub grants: usize,
    /// Granted permissions for a level already in κ.
    pub already_allowed: usize,
    /// Refused permissions (read, but they change nothing: see [`warm_start`]).
    pub refusals: usize,
    /// Withdrawals that narrowed κ.
    pub withdrawals: usize,
}

/// Feeds a log into a fresh agent's knowledge before its first episode: every signal into
/// `estimator` (λ̂ is fitted from them at the first episode start), every granted permission
/// into `kappa` and every withdrawal out of it, each on the whole class of its row in
/// `classes` (as the agent applies them). Records are applied in file order.
///
/// Refusals change nothing: the agent's memory of refusals belongs to one agent's lifetime,
/// so a warm-started agent may ask again. A withdrawal that would leave no level keeps the
/// manual levels, as during an episode.
///
/// The whole log is checked before anything is applied, so on error neither `kappa` nor
/// `estimator` has changed.
///
/// # Errors
/// [`LogError::Invalid`] naming the file and line of the first record the domain does not fit
/// ([`FeedbackLog::resolve`]) or that the estimator refuses, or `classes` made for another
/// number of rows than `kappa`.
pub fn warm_start(
    log: &FeedbackLog,
    dm: &DomainModel,
    levels: &Levels,
    kappa: &mut AutonomyProfile,
    classes: &KappaClasses,
    estimator: &mut dyn FeedbackEstimator,
) -> Result<WarmStart, LogError> {
    let resolved = log.resolve(dm, levels)?;
    if classes.n_rows() != kappa.row_index().n_rows() {
        return Err(LogError::Invalid {
            path: log.path.clone(),
            line: 0,
            message: format!(
                "the κ classes cover {} rows, κ has {}",
                classes.n_rows(),
                kappa.row_index().n_rows()
            ),
        });
    }
    let manual = levels.with_mode(Mode::Manual);
    let mut out = WarmStart::default();
    for r in &resolved {
        let invalid = |message: String| LogError::Invalid {
            path: log.path.clone(),
            line: r.line,
            message,
        };
        let row = dm
            .row_of(r.state, r.action)
            .expect("resolved records are applicable");
        let class: Vec<(StateId, ActionId)> = classes
            .rows_like(row)
            .iter()
            .map(|&x| {
                let index = kappa.row_index();
                (index.row_state(x), index.row_action(x))
            })
            .collect();
        match r.answer {
            Answer::Signal(signal) => {
                estimator
                    .observe(dm, r.state, r.action, r.level, signal)
                    .map_err(|e| invalid(format!("the estimator refuses the signal: {e}")))?;
                out.signals += 1;
            }
            Answer::Permission(true) => {
                let mut added = false;
                for &(s, a) in &class {
                    added |= kappa
                        .grant(s, a, r.level)
                        .map_err(|e| invalid(format!("cannot grant the level: {e}")))?;
                }
                if added {
                    out.grants += 1;
                } else {
                    out.already_allowed += 1;
                }
            }
            Answer::Permission(false) => out.refusals += 1,
            Answer::Withdrawal(false) => {}
            Answer::Withdrawal(true) => {
                for &(s, a) in &class {
                    let before = kappa.allowed(s, a);
                    let left = before.without(r.level);
                    let after = if !left.is_empty() {
                        left
                    } else if !manual.is_empty() {
                        manual
                    } else {
                        before
                    };
                    kappa
                        .set(s, a, after)
                        .map_err(|e| invalid(format!("cannot withdraw the level: {e}")))?;
                }
                out.withdrawals += 1;
            }
        }
    }
    Ok(out)
}
