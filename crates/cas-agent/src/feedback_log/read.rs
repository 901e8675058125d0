//! Reading a log back: every line checked, then every record resolved against a domain.

use std::path::Path;

use cas_autonomy::Levels;
use cas_domain::DomainModel;
use cas_feedback::{Signal, Takeover};

use super::error::LogError;
use super::record::{
    Answer, AnswerKind, FeedbackRecord, LOG_VERSION, LoggedTakeover, OLDEST_LOG_VERSION,
    ResolvedRecord,
};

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
    /// version outside [`OLDEST_LOG_VERSION`] to [`LOG_VERSION`], a field newer than the
    /// record's version, or a `signal`/`granted`/`withdrawn`/`takeover`/`led_to` field that does
    /// not match `kind`.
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
                record.takeover.is_some() || record.led_to.is_some(),
            );
            match (record.kind, fields) {
                (AnswerKind::Signal, (true, false, false, false))
                | (AnswerKind::Permission, (false, true, false, false))
                | (AnswerKind::Withdrawal, (false, false, true, false)) => {}
                (AnswerKind::Takeover, (false, false, false, true)) => {
                    if record.takeover.is_none() || record.led_to.is_none() {
                        return Err(invalid(format!(
                            "a `takeover` record needs the field `{}`",
                            if record.takeover.is_none() {
                                "takeover"
                            } else {
                                "led_to"
                            }
                        )));
                    }
                }
                (AnswerKind::Signal, _) => {
                    return Err(invalid(
                        "a `signal` record needs the field `signal` and none of `granted`, \
                         `withdrawn`, `takeover`, `led_to`"
                            .to_string(),
                    ));
                }
                (AnswerKind::Permission, _) => {
                    return Err(invalid(
                        "a `permission` record needs the field `granted` and none of `signal`, \
                         `withdrawn`, `takeover`, `led_to`"
                            .to_string(),
                    ));
                }
                (AnswerKind::Withdrawal, _) => {
                    return Err(invalid(
                        "a `withdrawal` record needs the field `withdrawn` and none of \
                         `signal`, `granted`, `takeover`, `led_to`"
                            .to_string(),
                    ));
                }
                (AnswerKind::Takeover, _) => {
                    return Err(invalid(
                        "a `takeover` record needs the fields `takeover` and `led_to` and none \
                         of `signal`, `granted`, `withdrawn`"
                            .to_string(),
                    ));
                }
            }
            if record.kind == AnswerKind::Takeover && record.v < 4 {
                return Err(invalid(
                    "a `takeover` record needs log format version 4 (field `v`)".to_string(),
                ));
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
    /// the state, a signal the level's mode cannot give, or a takeover at a level where the
    /// human does not act, of an action not applicable in the state, or leading to a state
    /// the domain does not have.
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
        (None, None, None) => resolve_takeover(r, dm, levels, level, state, &invalid)?,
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

/// The takeover of a record that `FeedbackLog::parse` found to have both `takeover` and
/// `led_to`, resolved against the domain.
fn resolve_takeover(
    r: &FeedbackRecord,
    dm: &DomainModel,
    levels: &Levels,
    level: cas_autonomy::Level,
    state: cas_domain::StateId,
    invalid: &dyn Fn(String) -> LogError,
) -> Result<Answer, LogError> {
    let (Some(takeover), Some(led_to)) = (&r.takeover, &r.led_to) else {
        unreachable!("checked by FeedbackLog::parse")
    };
    // The human acts at a manual level, and after an override at a supervised one.
    let mode = levels.mode(level);
    if !matches!(
        mode,
        cas_autonomy::Mode::Manual | cas_autonomy::Mode::Supervised
    ) {
        return Err(invalid(format!(
            "field `level`: level `{}` is {mode:?}: the human takes over only at a manual level \
             or after an override at a supervised one",
            r.level
        )));
    }
    let choice = match takeover {
        LoggedTakeover::HandleIt => Takeover::HandleIt,
        LoggedTakeover::Act(name) => {
            let b = dm.action_id(name).ok_or_else(|| {
                invalid(format!(
                    "field `takeover`: `{name}` is not an action of domain `{}` (actions: {})",
                    dm.name(),
                    dm.action_names().join(", ")
                ))
            })?;
            if dm.row_of(state, b).is_none() {
                return Err(invalid(format!(
                    "field `takeover`: `{name}` is not applicable in state `{}`",
                    r.state
                )));
            }
            Takeover::Act(b)
        }
    };
    let next = dm.state_id(led_to).ok_or_else(|| {
        invalid(format!(
            "field `led_to`: `{led_to}` is not a state of domain `{}`",
            dm.name()
        ))
    })?;
    Ok(Answer::Takeover(choice, next))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::two_doors;

    #[test]
    fn a_takeover_with_an_action_not_applicable_in_its_state_is_refused_at_its_line() {
        // In two_doors, s0 has only `go`: `open` is an action of the domain, not of s0.
        let f = two_doors();
        let record = |act: &str| {
            format!(
                "{{\"v\":4,\"time\":\"2026-12-13T17:00:00Z\",\"human\":\"operator\",\
                 \"trial\":0,\"episode\":0,\"step\":0,\"kind\":\"takeover\",\
                 \"state\":\"s0\",\"state_id\":0,\"action\":\"go\",\"level\":\"none\",\
                 \"takeover\":{{\"act\":\"{act}\"}},\"led_to\":\"blue\",\"features\":{{}}}}"
            )
        };
        let resolve = |text: &str| {
            FeedbackLog::parse("log.jsonl", text)
                .unwrap()
                .resolve(&f.dm, &f.levels)
        };
        let ok = resolve(&record("go")).unwrap();
        let blue = f.state("blue");
        assert_eq!(
            ok[0].answer,
            Answer::Takeover(Takeover::Act(f.action("go")), blue)
        );
        let err = resolve(&format!("\n{}", record("open"))).unwrap_err();
        assert_eq!(
            err.to_string(),
            "log.jsonl:2: field `takeover`: `open` is not applicable in state `s0`"
        );
    }
}
