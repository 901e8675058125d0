//! `cas operate --report SESSION_DIR`: a session summarised from its feedback log (and its
//! `session.json`, when there is one): questions per episode, response times, signals per
//! level, κ changes.
//!
//! # Design decisions
//! - The log alone is enough: it names states, actions and levels, so the report needs no
//!   domain and works on any session directory, also one whose domain files changed since.
//! - Response times are `time − asked` of each record (log version 3); a record of an older
//!   log has no `asked` and is counted as a question but not timed.
//! - One markdown text serves both outputs: its pipe tables are padded to aligned columns, so
//!   they read as a table on a terminal and render as one in `report.md`.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use cas_agent::feedback_log::{AnswerKind, FeedbackLog, LoggedSignal, LoggedTakeover};

/// How the report names a takeover handled by τ.
const HANDLE_IT: &str = "handle it (τ)";

use crate::OperatorError;

/// The answers of one episode.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EpisodeSummary {
    /// The episode, from 0.
    pub episode: u32,
    /// Signals (⊕ ⊖ ∅ ⊘), timeouts included.
    pub signals: usize,
    /// Of the signals, the ∅ given by the supervision timeout (nobody pressed a key).
    pub timeouts: usize,
    /// Permission answers.
    pub permissions: usize,
    /// Withdrawal answers.
    pub withdrawals: usize,
    /// Takeovers: what the person did instead of the agent (log version 4).
    pub takeovers: usize,
    /// Response times in seconds of the timed records (timeouts excluded), in log order.
    pub response_s: Vec<f64>,
    /// Steps, from `session.json` (`None` without it).
    pub steps: Option<usize>,
}

impl EpisodeSummary {
    /// Every question answered in the episode.
    pub fn questions(&self) -> usize {
        self.signals + self.permissions + self.withdrawals + self.takeovers
    }
}

/// A change of κ the person made: a grant or a withdrawal (refusals change nothing).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KappaEvent {
    /// The log line.
    pub line: usize,
    /// The episode.
    pub episode: u32,
    /// The step (`None`: the authors' κ update after the episode).
    pub step: Option<usize>,
    /// The state's name.
    pub state: String,
    /// The action's name.
    pub action: String,
    /// The level granted or withdrawn.
    pub level: String,
    /// `true` for a grant, `false` for a withdrawal.
    pub granted: bool,
}

/// κ(s, a) at the end of the session where it differs from κ₀ (`session.json`'s `kappa`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FinalKappa {
    /// The state's name.
    pub state: String,
    /// The action's name.
    pub action: String,
    /// κ₀(s, a), level names.
    pub kappa0: Vec<String>,
    /// κ(s, a), level names.
    pub kappa: Vec<String>,
}

/// The summary of a session directory.
#[derive(Clone, Debug, PartialEq)]
pub struct SessionReport {
    /// The session directory.
    pub dir: PathBuf,
    /// `session.json`'s `task` and `human`, when it exists.
    pub task: Option<(String, String)>,
    /// Per episode, in episode order (episodes of `session.json` without any answer included).
    pub episodes: Vec<EpisodeSummary>,
    /// Signals per level: level → signal → count (the log's spelling of both).
    pub signals: BTreeMap<String, BTreeMap<&'static str, usize>>,
    /// Refused permissions.
    pub refusals: usize,
    /// Takeovers by choice: `handle it` or the action done → (takeovers, of them the agent's
    /// planned action).
    pub takeovers: BTreeMap<String, (usize, usize)>,
    /// Every grant and withdrawal, in log order.
    pub kappa_events: Vec<KappaEvent>,
    /// The final κ where it differs from κ₀ (`None` without `session.json`).
    pub final_kappa: Option<Vec<FinalKappa>>,
}

/// The median of `v` (the mean of the middle two for an even count); `None` when empty.
pub fn median(v: &[f64]) -> Option<f64> {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(v[n / 2]),
        _ => Some((v[n / 2 - 1] + v[n / 2]) / 2.0),
    }
}

fn signal_name(s: LoggedSignal) -> &'static str {
    match s {
        LoggedSignal::None => "none",
        LoggedSignal::Approve => "approve",
        LoggedSignal::Disapprove => "disapprove",
        LoggedSignal::Override => "override",
    }
}

impl SessionReport {
    /// Reads `dir/feedback.jsonl` and, if present, `dir/session.json`.
    ///
    /// # Errors
    /// A missing or unreadable log, a bad log line (file:line, [`FeedbackLog::parse`]), or a
    /// `session.json` that is not the JSON `cas operate` writes (file:line:column, or the
    /// field that is missing).
    pub fn load(dir: &Path) -> Result<SessionReport, OperatorError> {
        let log = FeedbackLog::read(dir.join("feedback.jsonl"))?;
        let session_path = dir.join("session.json");
        let session = if session_path.exists() {
            Some(read_session(&session_path)?)
        } else {
            None
        };
        let mut episodes: BTreeMap<u32, EpisodeSummary> = BTreeMap::new();
        let mut signals: BTreeMap<String, BTreeMap<&'static str, usize>> = BTreeMap::new();
        let mut refusals = 0;
        let mut takeovers: BTreeMap<String, (usize, usize)> = BTreeMap::new();
        let mut kappa_events = Vec::new();
        for logged in &log.records {
            let r = &logged.record;
            let e = episodes.entry(r.episode).or_insert_with(|| EpisodeSummary {
                episode: r.episode,
                ..EpisodeSummary::default()
            });
            match r.kind {
                AnswerKind::Signal => {
                    e.signals += 1;
                    e.timeouts += usize::from(r.timeout);
                    if let Some(s) = r.signal {
                        *signals
                            .entry(r.level.clone())
                            .or_default()
                            .entry(signal_name(s))
                            .or_default() += 1;
                    }
                }
                AnswerKind::Permission => e.permissions += 1,
                AnswerKind::Withdrawal => e.withdrawals += 1,
                AnswerKind::Takeover => {
                    e.takeovers += 1;
                    let (choice, planned) = match &r.takeover {
                        Some(LoggedTakeover::Act(b)) => (format!("`{b}`"), *b == r.action),
                        _ => (HANDLE_IT.to_string(), false),
                    };
                    let count = takeovers.entry(choice).or_default();
                    count.0 += 1;
                    count.1 += usize::from(planned);
                }
            }
            if let Some(asked) = r.asked
                && !r.timeout
            {
                e.response_s
                    .push(r.time.duration_since(asked).as_secs_f64().max(0.0));
            }
            let change = match (r.granted, r.withdrawn) {
                (Some(true), _) => Some(true),
                (Some(false), _) => {
                    refusals += 1;
                    None
                }
                (_, Some(true)) => Some(false),
                _ => None,
            };
            if let Some(granted) = change {
                kappa_events.push(KappaEvent {
                    line: logged.line,
                    episode: r.episode,
                    step: r.step,
                    state: r.state.clone(),
                    action: r.action.clone(),
                    level: r.level.clone(),
                    granted,
                });
            }
        }
        let (task, final_kappa) = match &session {
            Some(s) => {
                for (k, steps) in s.steps.iter().enumerate() {
                    let k = u32::try_from(k).unwrap_or(u32::MAX);
                    episodes
                        .entry(k)
                        .or_insert_with(|| EpisodeSummary {
                            episode: k,
                            ..EpisodeSummary::default()
                        })
                        .steps = Some(*steps);
                }
                (Some(s.task.clone()), Some(s.kappa.clone()))
            }
            None => (None, None),
        };
        Ok(SessionReport {
            dir: dir.to_path_buf(),
            task,
            episodes: episodes.into_values().collect(),
            signals,
            refusals,
            takeovers,
            kappa_events,
            final_kappa,
        })
    }

    /// Every timed response, over all episodes, in seconds.
    pub fn response_times(&self) -> Vec<f64> {
        self.episodes
            .iter()
            .flat_map(|e| e.response_s.iter().copied())
            .collect()
    }

    /// The report as markdown (aligned pipe tables, readable as plain text too).
    pub fn to_markdown(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "# Session report: {}\n", self.dir.display());
        if let Some((task, human)) = &self.task {
            let _ = writeln!(out, "Task {task}, answered by: {human}.\n");
        }
        let secs = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |x| format!("{x:.2}"));
        let max = |v: &[f64]| v.iter().copied().reduce(f64::max);
        out.push_str("## Questions per episode\n\n");
        let mut rows = vec![
            [
                "episode",
                "steps",
                "questions",
                "signals",
                "timeouts",
                "permissions",
                "withdrawals",
                "takeovers",
                "median s",
                "max s",
            ]
            .map(String::from)
            .to_vec(),
        ];
        for e in &self.episodes {
            rows.push(vec![
                (e.episode + 1).to_string(),
                e.steps.map_or_else(|| "-".to_string(), |s| s.to_string()),
                e.questions().to_string(),
                e.signals.to_string(),
                e.timeouts.to_string(),
                e.permissions.to_string(),
                e.withdrawals.to_string(),
                e.takeovers.to_string(),
                secs(median(&e.response_s)),
                secs(max(&e.response_s)),
            ]);
        }
        let all = self.response_times();
        let total = |f: fn(&EpisodeSummary) -> usize| -> String {
            self.episodes.iter().map(f).sum::<usize>().to_string()
        };
        rows.push(vec![
            "all".to_string(),
            self.episodes
                .iter()
                .map(|e| e.steps)
                .sum::<Option<usize>>()
                .map_or_else(|| "-".to_string(), |s| s.to_string()),
            total(EpisodeSummary::questions),
            total(|e| e.signals),
            total(|e| e.timeouts),
            total(|e| e.permissions),
            total(|e| e.withdrawals),
            total(|e| e.takeovers),
            secs(median(&all)),
            secs(max(&all)),
        ]);
        table(&mut out, &rows);
        out.push_str(
            "\nResponse times: from the question shown to the key pressed (timeouts and \
             records without a question time, from logs before version 3, are not timed).\n",
        );

        out.push_str("\n## Signals per level\n\n");
        let names = ["approve", "disapprove", "none", "override"];
        let mut rows = vec![
            ["level", "⊕ approve", "⊖ disapprove", "∅ none", "⊘ override"]
                .map(String::from)
                .to_vec(),
        ];
        for (level, counts) in &self.signals {
            let mut row = vec![level.clone()];
            row.extend(
                names
                    .iter()
                    .map(|n| counts.get(n).copied().unwrap_or(0).to_string()),
            );
            rows.push(row);
        }
        if self.signals.is_empty() {
            out.push_str("No signals.\n");
        } else {
            table(&mut out, &rows);
        }

        out.push_str("\n## Takeovers by choice\n\n");
        if self.takeovers.is_empty() {
            out.push_str("No takeovers.\n");
        } else {
            let mut rows = vec![
                ["choice", "takeovers", "the agent's plan"]
                    .map(String::from)
                    .to_vec(),
            ];
            for (choice, (n, planned)) in &self.takeovers {
                rows.push(vec![choice.clone(), n.to_string(), planned.to_string()]);
            }
            table(&mut out, &rows);
            out.push_str(
                "\nA takeover is what the person did when they acted instead of the agent (at a \
                 manual level, or after an override): an action (counted also under \"the \
                 agent's plan\" when it was the action the agent had planned), or handling it \
                 their own way (τ).\n",
            );
        }

        out.push_str("\n## κ changes\n\n");
        let grants = self.kappa_events.iter().filter(|e| e.granted).count();
        let _ = writeln!(
            out,
            "{grants} grant(s), {} withdrawal(s), {} refusal(s) (a refusal changes nothing).\n",
            self.kappa_events.len() - grants,
            self.refusals
        );
        if !self.kappa_events.is_empty() {
            let mut rows = vec![
                ["line", "episode", "step", "state", "action", "change"]
                    .map(String::from)
                    .to_vec(),
            ];
            for e in &self.kappa_events {
                rows.push(vec![
                    e.line.to_string(),
                    (e.episode + 1).to_string(),
                    e.step
                        .map_or_else(|| "after".to_string(), |s| (s + 1).to_string()),
                    e.state.clone(),
                    e.action.clone(),
                    format!("{}{}", if e.granted { "+" } else { "−" }, e.level),
                ]);
            }
            table(&mut out, &rows);
        }
        if let Some(fk) = &self.final_kappa {
            if !self.kappa_events.is_empty() {
                out.push('\n');
            }
            let _ = writeln!(
                out,
                "At the end κ differs from κ₀ at {} (s, a) (`session.json`; a grant or \
                 withdrawal applies to a whole class of rows, kappa.ron's `generalize`).",
                fk.len()
            );
            if !fk.is_empty() {
                out.push('\n');
                let mut rows = vec![["state", "action", "κ₀", "κ"].map(String::from).to_vec()];
                for k in fk {
                    rows.push(vec![
                        k.state.clone(),
                        k.action.clone(),
                        format!("{{{}}}", k.kappa0.join(", ")),
                        format!("{{{}}}", k.kappa.join(", ")),
                    ]);
                }
                table(&mut out, &rows);
            }
        }
        out
    }
}

/// Appends `rows` (the first the header) as a pipe table with padded columns.
fn table(out: &mut String, rows: &[Vec<String>]) {
    let n = rows.iter().map(Vec::len).max().unwrap_or(0);
    let width = |c: usize| {
        rows.iter()
            .filter_map(|r| r.get(c))
            .map(|s| s.chars().count())
            .max()
            .unwrap_or(0)
            .max(3)
    };
    let widths: Vec<usize> = (0..n).map(width).collect();
    let line = |out: &mut String, cells: &[String]| {
        out.push('|');
        for (c, w) in widths.iter().enumerate() {
            let cell = cells.get(c).map_or("", String::as_str);
            let pad = w - cell.chars().count();
            let _ = write!(out, " {cell}{} |", " ".repeat(pad));
        }
        out.push('\n');
    };
    if let Some((header, body)) = rows.split_first() {
        line(out, header);
        out.push('|');
        for w in &widths {
            let _ = write!(out, "{}|", "-".repeat(w + 2));
        }
        out.push('\n');
        for r in body {
            line(out, r);
        }
    }
}

/// What the report takes from `session.json`.
struct SessionSummary {
    task: (String, String),
    steps: Vec<usize>,
    kappa: Vec<FinalKappa>,
}

fn read_session(path: &Path) -> Result<SessionSummary, OperatorError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| OperatorError::Io {
        path: name.clone(),
        source,
    })?;
    let bad = |message: String| OperatorError::Invalid(format!("{name}: {message}"));
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
        OperatorError::Invalid(format!("{name}:{}:{}: not JSON: {e}", e.line(), e.column()))
    })?;
    let string = |v: &serde_json::Value, field: &str| -> Result<String, OperatorError> {
        v.get(field)
            .and_then(serde_json::Value::as_str)
            .map(str::to_string)
            .ok_or_else(|| bad(format!("field `{field}`: missing or not a string")))
    };
    let array =
        |v: &'_ serde_json::Value, field: &str| -> Result<Vec<serde_json::Value>, OperatorError> {
            v.get(field)
                .and_then(serde_json::Value::as_array)
                .cloned()
                .ok_or_else(|| bad(format!("field `{field}`: missing or not a list")))
        };
    let names = |v: &serde_json::Value, field: &str| -> Result<Vec<String>, OperatorError> {
        array(v, field)?
            .iter()
            .map(|x| {
                x.as_str()
                    .map(str::to_string)
                    .ok_or_else(|| bad(format!("field `kappa[].{field}`: not a level name")))
            })
            .collect()
    };
    let steps = array(&v, "episodes")?
        .iter()
        .map(|e| {
            array(e, "steps")
                .map(|s| s.len())
                .map_err(|_| bad("field `episodes[].steps`: missing or not a list".to_string()))
        })
        .collect::<Result<_, _>>()?;
    let kappa = array(&v, "kappa")?
        .iter()
        .map(|k| {
            Ok(FinalKappa {
                state: string(k, "state")?,
                action: string(k, "action")?,
                kappa0: names(k, "kappa0")?,
                kappa: names(k, "kappa")?,
            })
        })
        .collect::<Result<_, OperatorError>>()?;
    Ok(SessionSummary {
        task: (string(&v, "task")?, string(&v, "human")?),
        steps,
        kappa,
    })
}

#[cfg(test)]
mod tests;
