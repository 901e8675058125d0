//! The per-trial row types: what the experiment runner writes into `trials/trial-K/` and what
//! [`aggregate`](crate::aggregate) reads back. One definition for both sides.
//!
//! Every type serialises to exactly the columns of its `HEADER` constant, in that order; the
//! column meanings are documented in `docs/output-format.md` (schema version
//! [`SCHEMA_VERSION`]).

use std::fmt;

use cas_feedback::Signal;
use serde::{Deserialize, Serialize};

/// The version of the run-directory format described in `docs/output-format.md`.
///
/// Bumped whenever a file or column is added, removed, renamed or changes meaning.
pub const SCHEMA_VERSION: u32 = 2;

/// The file in a trial directory that the runner writes last; a trial counts only when it exists.
pub const DONE_FILE: &str = "done.json";

/// The file names of a trial directory, in the order the runner is expected to write them.
pub const TRIAL_FILES: [&str; 5] = [
    EpisodeRow::FILE,
    LevelOptimalityRow::FILE,
    ActionsPerLevelRow::FILE,
    FeedbackRow::FILE,
    PolicyRow::FILE,
];

/// The name of trial `index`'s directory under `trials/`: `trial-` and a zero-padded index of at
/// least three digits (`trial-007`, `trial-1234`).
pub fn trial_dir_name(index: u32) -> String {
    format!("trial-{index:03}")
}

/// One row of `episodes.csv`: one learning episode of one trial.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRow {
    /// The trial index (the `K` of `trial-K`).
    pub trial: u32,
    /// The episode index, 0-based; a trial's rows are episodes 0, 1, …, E − 1 in order.
    pub episode: u32,
    /// The start state's (or room's) name.
    pub start: String,
    /// The goal state's (or room's) name.
    pub goal: String,
    /// The expected cost of reaching the goal under the episode's plan, V̄(s̄₀), finite.
    pub expected_cost: f64,
    /// The cost actually incurred in the episode's simulation, finite.
    pub realised_cost: f64,
    /// The number of actions taken in the episode.
    pub steps: u64,
    /// `true` when the episode was stopped by the step cap before reaching the goal.
    pub truncated: bool,
    /// Approval signals (⊕) received in this episode.
    pub signals_approve: u64,
    /// Disapproval signals (⊖) received in this episode.
    pub signals_disapprove: u64,
    /// Override signals (⊘) received in this episode.
    pub signals_override: u64,
    /// "No signal" outcomes (∅) of supervised actions in this episode.
    pub signals_none: u64,
    /// V̄(s̄₀) under the human's true feedback λᴴ: the values χ is computed from (the agent's
    /// κ at the episode's start, or κᴴ, as the run's `competence` says), so the expected cost
    /// the plan would have if λ̂ were exact. `expected_cost` meets it as λ̂ converges. Empty in
    /// files written before the column existed.
    #[serde(default)]
    pub competence_cost: Option<f64>,
    /// How many of the episode's `steps` were taken at one of χ's optimal levels for their
    /// (s̄, a) (the action-weighted level-optimality of what the agent did). Empty in files
    /// written before the column existed.
    #[serde(default)]
    pub steps_at_competence: Option<u64>,
}

impl EpisodeRow {
    /// The file name in a trial directory.
    pub const FILE: &'static str = "episodes.csv";
    /// The exact header row.
    pub const HEADER: &'static [&'static str] = &[
        "trial",
        "episode",
        "start",
        "goal",
        "expected_cost",
        "realised_cost",
        "steps",
        "truncated",
        "signals_approve",
        "signals_disapprove",
        "signals_override",
        "signals_none",
        "competence_cost",
        "steps_at_competence",
    ];

    /// How many trailing columns of [`EpisodeRow::HEADER`] a file may lack (files written
    /// before `competence_cost` and `steps_at_competence` existed are still read).
    pub const OPTIONAL_TRAILING: usize = 2;

    /// Approve + disapprove + override: the signals that carry information beyond "let it run"
    /// (∅ is not counted). The authors' later code counts these.
    pub fn feedback_signals(&self) -> u64 {
        self.signals_approve + self.signals_disapprove + self.signals_override
    }

    /// All four signals, ∅ included: the paper's count ("all assistive actions produce
    /// feedback", and Fig. 1 lists "no feedback" among the signals).
    pub fn all_signals(&self) -> u64 {
        self.feedback_signals() + self.signals_none
    }

    /// The count of `signal` in this episode; `None` for the events that `episodes.csv` does not
    /// count (`grant`, `refuse`, `withdraw`: see [`FeedbackRow`]).
    pub fn signal_count(&self, event: FeedbackEvent) -> Option<u64> {
        match event {
            FeedbackEvent::Signal(Signal::Approve) => Some(self.signals_approve),
            FeedbackEvent::Signal(Signal::Disapprove) => Some(self.signals_disapprove),
            FeedbackEvent::Signal(Signal::Override) => Some(self.signals_override),
            FeedbackEvent::Signal(Signal::None) => Some(self.signals_none),
            FeedbackEvent::Grant | FeedbackEvent::Refuse | FeedbackEvent::Withdraw => None,
        }
    }
}

/// A subset of the state space over which level-optimality is measured (the paper's Figure 2
/// plots `all`, `visited` and `reachable`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Subset {
    /// Every domain state.
    All,
    /// States entered at least once in this trial up to and including this episode.
    Visited,
    /// States reachable from the episode's start under the episode's policy.
    Reachable,
    /// `All`, restricted to states with an obstacle.
    ObstacleAll,
    /// `Visited`, restricted to states with an obstacle.
    ObstacleVisited,
    /// `Reachable`, restricted to states with an obstacle.
    ObstacleReachable,
}

impl Subset {
    /// Every subset, in the order of the metrics files.
    pub const ALL: [Subset; 6] = [
        Subset::All,
        Subset::Visited,
        Subset::Reachable,
        Subset::ObstacleAll,
        Subset::ObstacleVisited,
        Subset::ObstacleReachable,
    ];

    /// The CSV name (`all`, `obstacle_visited`, …).
    pub fn name(self) -> &'static str {
        match self {
            Subset::All => "all",
            Subset::Visited => "visited",
            Subset::Reachable => "reachable",
            Subset::ObstacleAll => "obstacle_all",
            Subset::ObstacleVisited => "obstacle_visited",
            Subset::ObstacleReachable => "obstacle_reachable",
        }
    }

    /// The position in [`Subset::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
}

impl fmt::Display for Subset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One row of `level_optimality.csv`: the fraction of a subset's states whose chosen level is the
/// level-optimal one, at the end of one episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LevelOptimalityRow {
    /// The trial index.
    pub trial: u32,
    /// The episode index.
    pub episode: u32,
    /// Which states are counted.
    pub subset: Subset,
    /// The level-optimal fraction in [0, 1]; empty (`None`) exactly when `n_states` is 0.
    pub fraction: Option<f64>,
    /// The number of states in the subset.
    pub n_states: u64,
}

impl LevelOptimalityRow {
    /// The file name in a trial directory.
    pub const FILE: &'static str = "level_optimality.csv";
    /// The exact header row.
    pub const HEADER: &'static [&'static str] =
        &["trial", "episode", "subset", "fraction", "n_states"];
}

/// One row of `actions_per_level.csv`: how many of an episode's actions were taken at one level.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ActionsPerLevelRow {
    /// The trial index.
    pub trial: u32,
    /// The episode index.
    pub episode: u32,
    /// The level's name (as in the autonomy model's `levels.ron`, e.g. `none`, `verified`).
    pub level: String,
    /// The number of actions taken at that level in the episode (zero counts are written too).
    pub count: u64,
}

impl ActionsPerLevelRow {
    /// The file name in a trial directory.
    pub const FILE: &'static str = "actions_per_level.csv";
    /// The exact header row.
    pub const HEADER: &'static [&'static str] = &["trial", "episode", "level", "count"];
}

/// A feedback event in `feedback.csv`: a signal σ ∈ Σ of the human feedback model, or an
/// answer about κ that the model has no signal for.
///
/// The signals are [`cas_feedback::Signal`] itself, so the file and the model cannot disagree
/// on what a signal is; the CSV spells each by its [`FeedbackEvent::name`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FeedbackEvent {
    /// A signal: ⊕ or ⊖ at a verified (l₁) level, ⊘ or ∅ at a supervised (l₂) one.
    Signal(Signal),
    /// The human granted a gated-exploration request for a higher level.
    Grant,
    /// The human refused a gated-exploration request for a higher level.
    Refuse,
    /// The human, having stopped the action (⊖ or ⊘), withdrew its level from κ(s, a).
    Withdraw,
}

impl FeedbackEvent {
    /// Every event, in the order of the metrics files.
    pub const ALL: [FeedbackEvent; 7] = [
        FeedbackEvent::Signal(Signal::Approve),
        FeedbackEvent::Signal(Signal::Disapprove),
        FeedbackEvent::Signal(Signal::Override),
        FeedbackEvent::Signal(Signal::None),
        FeedbackEvent::Grant,
        FeedbackEvent::Refuse,
        FeedbackEvent::Withdraw,
    ];

    /// The CSV name (`approve`, …; a signal's is [`Signal::name`]).
    pub fn name(self) -> &'static str {
        match self {
            FeedbackEvent::Signal(s) => s.name(),
            FeedbackEvent::Grant => "grant",
            FeedbackEvent::Refuse => "refuse",
            FeedbackEvent::Withdraw => "withdraw",
        }
    }

    /// The position in [`FeedbackEvent::ALL`].
    pub fn index(self) -> usize {
        match self {
            FeedbackEvent::Signal(Signal::Approve) => 0,
            FeedbackEvent::Signal(Signal::Disapprove) => 1,
            FeedbackEvent::Signal(Signal::Override) => 2,
            FeedbackEvent::Signal(Signal::None) => 3,
            FeedbackEvent::Grant => 4,
            FeedbackEvent::Refuse => 5,
            FeedbackEvent::Withdraw => 6,
        }
    }

    /// The event called `name` (see [`FeedbackEvent::name`]).
    pub fn from_name(name: &str) -> Option<FeedbackEvent> {
        FeedbackEvent::ALL.into_iter().find(|e| e.name() == name)
    }
}

impl From<Signal> for FeedbackEvent {
    fn from(signal: Signal) -> FeedbackEvent {
        FeedbackEvent::Signal(signal)
    }
}

/// In [`FeedbackEvent::ALL`]'s order, the order of the metrics files.
impl Ord for FeedbackEvent {
    fn cmp(&self, other: &FeedbackEvent) -> std::cmp::Ordering {
        self.index().cmp(&other.index())
    }
}

impl PartialOrd for FeedbackEvent {
    fn partial_cmp(&self, other: &FeedbackEvent) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl fmt::Display for FeedbackEvent {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl Serialize for FeedbackEvent {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for FeedbackEvent {
    fn deserialize<D: serde::Deserializer<'de>>(
        deserializer: D,
    ) -> Result<FeedbackEvent, D::Error> {
        const NAMES: [&str; 7] = [
            "approve",
            "disapprove",
            "override",
            "none",
            "grant",
            "refuse",
            "withdraw",
        ];
        let name = <std::borrow::Cow<'de, str>>::deserialize(deserializer)?;
        FeedbackEvent::from_name(&name)
            .ok_or_else(|| serde::de::Error::unknown_variant(&name, &NAMES))
    }
}

/// One row of `feedback.csv`: one feedback event (the raw log).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FeedbackRow {
    /// The trial index.
    pub trial: u32,
    /// The episode index.
    pub episode: u32,
    /// The step within the episode (0-based) at which the event happened.
    pub step: u64,
    /// The domain state's name.
    pub state: String,
    /// The domain action's name.
    pub action: String,
    /// The level's name at which the action was taken (or requested).
    pub level: String,
    /// What happened.
    pub signal: FeedbackEvent,
}

impl FeedbackRow {
    /// The file name in a trial directory.
    pub const FILE: &'static str = "feedback.csv";
    /// The exact header row.
    pub const HEADER: &'static [&'static str] = &[
        "trial", "episode", "step", "state", "action", "level", "signal",
    ];
}

/// One row of `policy.csv`: the greedy policy's choice in one domain state, at the first
/// (episode 0) or the last episode of a trial.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PolicyRow {
    /// The trial index.
    pub trial: u32,
    /// The episode index: 0 or the trial's last episode.
    pub episode: u32,
    /// The domain state's name.
    pub state: String,
    /// The grid row of the state's cell (0 = top); empty for non-grid domains.
    pub row: Option<u32>,
    /// The grid column of the state's cell (0 = left); empty for non-grid domains.
    pub col: Option<u32>,
    /// The chosen domain action's name.
    pub action: String,
    /// The chosen level's name.
    pub level: String,
}

impl PolicyRow {
    /// The file name in a trial directory.
    pub const FILE: &'static str = "policy.csv";
    /// The exact header row.
    pub const HEADER: &'static [&'static str] =
        &["trial", "episode", "state", "row", "col", "action", "level"];
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The header a type's serde derive writes, to compare with its `HEADER` constant.
    fn serde_header<T: Serialize>(row: &T) -> Vec<String> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.serialize(row).unwrap();
        let bytes = w.into_inner().unwrap();
        let text = String::from_utf8(bytes).unwrap();
        text.lines()
            .next()
            .unwrap()
            .split(',')
            .map(str::to_string)
            .collect()
    }

    #[test]
    fn header_constants_match_the_serde_field_order() {
        let e = EpisodeRow {
            trial: 0,
            episode: 0,
            start: "a".into(),
            goal: "b".into(),
            expected_cost: 1.0,
            realised_cost: 1.0,
            steps: 1,
            truncated: false,
            signals_approve: 0,
            signals_disapprove: 0,
            signals_override: 0,
            signals_none: 0,
            competence_cost: Some(1.0),
            steps_at_competence: Some(1),
        };
        assert_eq!(serde_header(&e), EpisodeRow::HEADER);
        let l = LevelOptimalityRow {
            trial: 0,
            episode: 0,
            subset: Subset::All,
            fraction: None,
            n_states: 0,
        };
        assert_eq!(serde_header(&l), LevelOptimalityRow::HEADER);
        let a = ActionsPerLevelRow {
            trial: 0,
            episode: 0,
            level: "none".into(),
            count: 0,
        };
        assert_eq!(serde_header(&a), ActionsPerLevelRow::HEADER);
        let f = FeedbackRow {
            trial: 0,
            episode: 0,
            step: 0,
            state: "s".into(),
            action: "a".into(),
            level: "none".into(),
            signal: FeedbackEvent::Signal(Signal::None),
        };
        assert_eq!(serde_header(&f), FeedbackRow::HEADER);
        let p = PolicyRow {
            trial: 0,
            episode: 0,
            state: "s".into(),
            row: None,
            col: Some(1),
            action: "a".into(),
            level: "none".into(),
        };
        assert_eq!(serde_header(&p), PolicyRow::HEADER);
    }

    #[test]
    fn enum_names_match_serde() {
        for s in Subset::ALL {
            let mut w = csv::WriterBuilder::new()
                .has_headers(false)
                .from_writer(Vec::new());
            w.serialize([s]).unwrap();
            let text = String::from_utf8(w.into_inner().unwrap()).unwrap();
            assert_eq!(text.trim_end(), s.name());
            assert_eq!(Subset::ALL[s.index()], s);
        }
        for s in FeedbackEvent::ALL {
            let mut w = csv::WriterBuilder::new()
                .has_headers(false)
                .from_writer(Vec::new());
            w.serialize([s]).unwrap();
            let text = String::from_utf8(w.into_inner().unwrap()).unwrap();
            assert_eq!(text.trim_end(), s.name());
            assert_eq!(FeedbackEvent::ALL[s.index()], s);
            let mut r = csv::ReaderBuilder::new()
                .has_headers(false)
                .from_reader(text.as_bytes());
            let back: [FeedbackEvent; 1] = r.deserialize().next().unwrap().unwrap();
            assert_eq!(back, [s]);
        }
        // Every signal of the model has its event, spelt as the model spells it.
        for s in Signal::ALL {
            assert_eq!(FeedbackEvent::from(s).name(), s.name());
        }
        let sorted = {
            let mut all = FeedbackEvent::ALL;
            all.sort();
            all
        };
        assert_eq!(sorted, FeedbackEvent::ALL);
    }

    #[test]
    fn an_unknown_event_is_refused_naming_the_known_ones() {
        let mut r = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader("approve,okay\n".as_bytes());
        let err = r
            .deserialize::<(FeedbackEvent, FeedbackEvent)>()
            .next()
            .unwrap()
            .unwrap_err();
        assert!(
            err.to_string().contains(
                "unknown variant `okay`, expected one of `approve`, `disapprove`, `override`, \
                 `none`, `grant`, `refuse`, `withdraw`"
            ),
            "{err}"
        );
    }

    #[test]
    fn trial_dir_names_are_zero_padded() {
        assert_eq!(trial_dir_name(0), "trial-000");
        assert_eq!(trial_dir_name(42), "trial-042");
        assert_eq!(trial_dir_name(1234), "trial-1234");
    }
}
