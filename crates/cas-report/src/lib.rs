#![doc = include_str!("../README.md")]
//!
//! ## What the functions do
//!
//! - [`aggregate`] reads every completed trial under `trials/` strictly and writes `metrics/`.
//! - [`plot`] reads `metrics/` (and the first completed trial's `policy.csv`) and writes
//!   `plots/` (SVG and PNG, text drawn with an embedded DejaVu Sans, no system fonts).
//! - [`summarize`] writes `summary.md`, comparing the run with a [`PaperReference`] and listing
//!   the [`RunSettings`] the runner passes in (cas-report reads no spec or domain file).
//! - [`rebuild`] does all three.
//!
//! The runner writes trials with [`TrialWriter`] and the row types of [`rows`]. Every file and
//! column is documented in `docs/output-format.md` (schema version [`SCHEMA_VERSION`]).
//!
//! All outputs are written to a temporary file in the same directory and renamed into place, so
//! no reader sees a half-written file. The same trials give byte-identical `metrics/` and
//! `summary.md`.

mod error;
mod fsio;
pub mod metrics;
mod plot;
mod read;
pub mod rows;
mod settings;
mod stats;
mod summary;
mod writer;

use std::path::{Path, PathBuf};

pub use error::ReportError;
// The workspace's atomic write, at the path its callers have always used.
pub use cas_domain::{write_atomic, write_atomic_with};
pub use metrics::{
    EpisodeStat, LevelStat, METRICS_DIR, METRICS_FILES, Metrics, SignalStat, SubsetStat,
};
pub use plot::{
    COMPARE_FIGURE, COMPARE_TABLE, CellChoice, CompareOutput, CompareRun, MAX_MAP_CELLS,
    MAX_MAP_SIDE, PLOTS_DIR, PlotOutput, cell_choices, compare, plot,
};
pub use read::{MAX_MISSING_LISTED, MissingReason, MissingTrial};
pub use rows::{
    ActionsPerLevelRow, DONE_FILE, EpisodeRow, FeedbackEvent, FeedbackRow, LevelOptimalityRow,
    PolicyRow, SCHEMA_VERSION, Subset, TRIAL_FILES, trial_dir_name,
};
pub use settings::RunSettings;
pub use stats::mean_stderr;
pub use summary::{
    Claim, DIFFERENCES_ANCHOR, PaperCurve, PaperLevelOptimality, PaperLevelRow, PaperNotes,
    PaperReference, Relation, SUMMARY_FILE, render_summary, summarize,
};
pub use writer::{TrialWriter, write_rows};

/// Options for reading a run directory.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct AggregateOptions {
    /// How many trials the run should have (trials 0 … n − 1). Trials below it that are not
    /// complete are listed as missing. Without it, the largest trial index found under `trials/`
    /// (complete or not) sets the range.
    pub expected_trials: Option<u32>,
}

/// One completed trial, in brief.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TrialSummary {
    /// The trial index.
    pub index: u32,
    /// Its number of episodes.
    pub episodes: u32,
    /// How many of its episodes were truncated by the step cap.
    pub truncated: u64,
    /// Approve + disapprove + override signals over all its episodes.
    pub feedback_signals: u64,
}

/// One trial's action counts, per episode and level.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TrialActions {
    /// The trial index.
    pub trial: u32,
    /// `counts[episode][level]`, levels in level order.
    pub counts: Vec<Vec<u64>>,
}

impl TrialActions {
    /// The percent of `episode`'s actions taken at level index `level`; `None` when the episode
    /// does not exist or had no action.
    pub fn percent(&self, episode: u32, level: usize) -> Option<f64> {
        let counts = self.counts.get(episode as usize)?;
        metrics::percents(counts).get(level).copied().flatten()
    }
}

/// One trial's costs per episode (`episodes.csv`).
#[derive(Clone, Debug, PartialEq)]
pub struct TrialCosts {
    /// The trial index.
    pub trial: u32,
    /// The expected cost V(s̄₀) of each episode's plan, in episode order.
    pub expected: Vec<f64>,
    /// The realised cost of each episode, in episode order.
    pub realised: Vec<f64>,
    /// V̄(s̄₀) under λᴴ of each episode (`competence_cost`), in episode order; empty when some
    /// episode of the trial did not record it.
    pub competence: Vec<f64>,
    /// Each episode's start (a room, or the AV's location), in episode order.
    pub start: Vec<String>,
}

/// What the first completed trial's `policy.csv` holds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PolicyInfo {
    /// The trial (the lowest completed index; 0 unless trial 0 is missing).
    pub trial: u32,
    /// The first episode (0).
    pub first_episode: u32,
    /// The last episode.
    pub last_episode: u32,
    /// `(rows, cols)` of the grid (the largest `row` + 1 and `col` + 1, in u64 so the largest
    /// index a row can hold does not wrap), or `None` when the rows have no coordinates (a
    /// non-grid domain). A grid larger than [`MAX_MAP_SIDE`] or [`MAX_MAP_CELLS`] is not drawn.
    pub grid: Option<(u64, u64)>,
}

/// A run directory's completed trials, read, checked and aggregated.
#[derive(Clone, Debug, PartialEq)]
pub struct Aggregate {
    /// The run directory.
    pub run_dir: PathBuf,
    /// The completed trials, ascending.
    pub trials: Vec<TrialSummary>,
    /// Trial indices that are not counted, ascending: the first
    /// [`MAX_MISSING_LISTED`].
    pub missing: Vec<MissingTrial>,
    /// How many trial indices are not counted in all (`missing` lists the first ones).
    pub missing_count: u64,
    /// The level names, in level order.
    pub levels: Vec<String>,
    /// The aggregated metrics.
    pub metrics: Metrics,
    /// Each completed trial's action counts (for per-trial tables).
    pub trial_actions: Vec<TrialActions>,
    /// Each completed trial's costs per episode (for means over episode windows).
    pub trial_costs: Vec<TrialCosts>,
    /// The first completed trial's policy snapshots.
    pub policy: PolicyInfo,
}

impl Aggregate {
    /// Reads and checks every completed trial of `run_dir` and aggregates them; writes nothing.
    ///
    /// A trial is complete when `trials/trial-K/done.json` exists; the others are listed in
    /// [`Aggregate::missing`]. A completed trial that lacks a CSV file is an error
    /// ([`ReportError::MissingFiles`], naming every missing file), and so is any malformed or
    /// inconsistent row ([`ReportError::Row`], naming the file and line).
    pub fn load(run_dir: &Path, options: &AggregateOptions) -> Result<Aggregate, ReportError> {
        let discovery = read::discover(run_dir, options.expected_trials)?;
        let missing_files = read::missing_files(&discovery.complete);
        if !missing_files.is_empty() {
            return Err(ReportError::MissingFiles {
                missing: missing_files,
            });
        }
        let mut levels = None;
        let mut trials = Vec::with_capacity(discovery.complete.len());
        for (i, (index, dir)) in discovery.complete.iter().enumerate() {
            trials.push(read::load_trial(*index, dir, &mut levels, i == 0)?);
        }
        let levels = levels.unwrap_or_default();
        let metrics = Metrics::compute(&trials, &levels)?;
        let first = &trials[0];
        let policy_rows = first.policy.as_deref().unwrap_or_default();
        let policy = PolicyInfo {
            trial: first.index,
            first_episode: 0,
            last_episode: first.episodes.len() as u32 - 1,
            grid: plot::grid_size(policy_rows),
        };
        Ok(Aggregate {
            run_dir: run_dir.to_path_buf(),
            trials: trials
                .iter()
                .map(|t| TrialSummary {
                    index: t.index,
                    episodes: t.episodes.len() as u32,
                    truncated: t.episodes.iter().filter(|e| e.truncated).count() as u64,
                    feedback_signals: t.episodes.iter().map(EpisodeRow::feedback_signals).sum(),
                })
                .collect(),
            missing: discovery.missing,
            missing_count: discovery.missing_count,
            trial_actions: trials
                .iter()
                .map(|t| TrialActions {
                    trial: t.index,
                    counts: t.actions.clone(),
                })
                .collect(),
            trial_costs: trials
                .iter()
                .map(|t| TrialCosts {
                    trial: t.index,
                    expected: t.episodes.iter().map(|e| e.expected_cost).collect(),
                    realised: t.episodes.iter().map(|e| e.realised_cost).collect(),
                    competence: t
                        .episodes
                        .iter()
                        .map(|e| e.competence_cost)
                        .collect::<Option<Vec<f64>>>()
                        .unwrap_or_default(),
                    start: t.episodes.iter().map(|e| e.start.clone()).collect(),
                })
                .collect(),
            levels,
            metrics,
            policy,
        })
    }

    /// Writes `metrics/` (every file rebuilt, each atomically). Returns the directory.
    pub fn write_metrics(&self) -> Result<PathBuf, ReportError> {
        let dir = self.run_dir.join(METRICS_DIR);
        self.metrics.write(&dir)?;
        Ok(dir)
    }

    /// The last episode over all trials.
    pub fn last_episode(&self) -> u32 {
        self.metrics.expected_cost.last().map_or(0, |r| r.episode)
    }
}

/// Reads the completed trials of `run_dir` (see [`Aggregate::load`]) and writes `metrics/`.
pub fn aggregate(run_dir: &Path) -> Result<Aggregate, ReportError> {
    aggregate_with(run_dir, &AggregateOptions::default())
}

/// [`aggregate`] with options.
pub fn aggregate_with(
    run_dir: &Path,
    options: &AggregateOptions,
) -> Result<Aggregate, ReportError> {
    let aggregate = Aggregate::load(run_dir, options)?;
    aggregate.write_metrics()?;
    Ok(aggregate)
}

/// What [`rebuild`] produced.
#[derive(Clone, Debug)]
pub struct Report {
    /// The aggregate (also written to `metrics/`).
    pub aggregate: Aggregate,
    /// The plots written and skipped.
    pub plots: PlotOutput,
    /// The path of `summary.md`.
    pub summary: PathBuf,
}

/// Rebuilds every derived file of `run_dir`: `metrics/`, `plots/` and `summary.md` (beside
/// `paper`, listing `settings`).
pub fn rebuild(
    run_dir: &Path,
    paper: &PaperReference,
    settings: &RunSettings,
    options: &AggregateOptions,
) -> Result<Report, ReportError> {
    let aggregate = aggregate_with(run_dir, options)?;
    let plots = plot(run_dir, settings)?;
    let text = render_summary(&aggregate, paper, settings);
    let summary = run_dir.join(SUMMARY_FILE);
    fsio::write_file(&summary, text.as_bytes())?;
    Ok(Report {
        aggregate,
        plots,
        summary,
    })
}
