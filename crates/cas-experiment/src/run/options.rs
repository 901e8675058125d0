//! What a run is asked to do and what it reports: [`RunMode`], [`RunOptions`], [`RunError`],
//! [`RunSummary`].

use std::path::PathBuf;

use cas_agent::AgentError;
use cas_report::ReportError;

use cas_agent::SolveTimes;

use super::timings::SolveTimeStats;
use crate::progress::ProgressMode;
use crate::rundir::{Provenance, RunDirError};
use cas_bundle::spec::{ExperimentSpec, SpecError};

/// What a run executes in its directory.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RunMode {
    /// Every trial, into a new (or `force`d) directory, then aggregate, plot and summarise.
    #[default]
    Full,
    /// Only trial K, into `out` (required), shared with the other trials' processes: writes
    /// `inputs/`, `config.ron` and `manifest.json` when absent, refuses a `config.ron` that
    /// differs from the resolved spec, and does not aggregate.
    OnlyTrial(u32),
    /// Continue the interrupted run in `out` (required): refuses a `config.ron` that differs
    /// from the resolved spec, keeps the trials whose `done.json` is this spec's, reruns the
    /// others (removing `trial-K.tmp/`), then aggregates, plots and summarises.
    Resume,
    /// Only prepare `out` (required): `inputs/`, `config.ron`, `manifest.json` (`planned`).
    Plan,
}

impl RunMode {
    /// The command-line flag of the mode, for messages.
    pub fn flag(self) -> &'static str {
        match self {
            RunMode::Full => "a run",
            RunMode::OnlyTrial(_) => "--only-trial",
            RunMode::Resume => "--resume",
            RunMode::Plan => "plan",
        }
    }
}

/// Options of one run (the command line's).
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Use the spec's `quick` budget.
    pub quick: bool,
    /// Override the base seed.
    pub seed: Option<u64>,
    /// Override the number of trials.
    pub trials: Option<u32>,
    /// Override the number of episodes.
    pub episodes: Option<u32>,
    /// The run directory (default `results/<experiment>/<UTC timestamp>/`).
    pub out: Option<PathBuf>,
    /// Overwrite a non-empty run directory.
    pub force: bool,
    /// Progress reporting.
    pub progress: ProgressMode,
    /// The command line, for the manifest.
    pub argv: Vec<String>,
    /// Which trials to run ([`RunMode::Full`] by default).
    pub mode: RunMode,
    /// Override the κ₀ file of the domain directory (the spec's `kappa`).
    pub kappa: Option<String>,
    /// Override the simulated human's ε (the spec's `human_epsilon`).
    pub human_epsilon: Option<f64>,
    /// A feedback log every trial's agent learns from first (the spec's `feedback_log`; the
    /// path as given, relative to the working directory).
    pub feedback_log: Option<PathBuf>,
    /// The binary's provenance, recorded in `manifest.json` (the caller's; this crate does not
    /// look at the working directory's repository or the PATH's compiler).
    pub provenance: Provenance,
}

impl RunOptions {
    /// `spec` with this command line's budget, seed, κ₀ file and ε overrides applied.
    pub fn resolve(&self, spec: &ExperimentSpec) -> ExperimentSpec {
        let mut s = spec.resolved(self.quick, self.seed, self.trials, self.episodes);
        if let Some(k) = &self.kappa {
            s.kappa = k.clone();
        }
        if let Some(e) = self.human_epsilon {
            s.human_epsilon = Some(e);
        }
        if let Some(log) = &self.feedback_log {
            // Relative to the working directory, whatever the spec's origin: made absolute so
            // a spec file elsewhere does not re-anchor it.
            let abs = std::path::absolute(log).unwrap_or_else(|_| log.clone());
            s.feedback_log = Some(abs.display().to_string());
        }
        s
    }
}

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The spec or its domain could not be loaded.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// The run directory could not be prepared or written.
    #[error(transparent)]
    RunDir(#[from] RunDirError),
    /// A trial's agent failed.
    #[error("trial {trial}, episode {episode}: {source}")]
    Agent {
        /// The trial.
        trial: u32,
        /// The episode.
        episode: u32,
        /// The agent's error.
        source: AgentError,
    },
    /// A task could not be set up.
    #[error("trial {trial}, episode {episode}: {message}")]
    Task {
        /// The trial.
        trial: u32,
        /// The episode.
        episode: u32,
        /// What went wrong.
        message: String,
    },
    /// Writing or aggregating the CSV files failed.
    #[error(transparent)]
    Report(#[from] ReportError),
    /// `--only-trial K` with K not below the number of trials.
    #[error("trial {trial} does not exist: the run has {trials} trials (0 to {})", .trials - 1)]
    TrialOutOfRange {
        /// The trial asked for.
        trial: u32,
        /// The run's number of trials.
        trials: u32,
    },
    /// The mode needs a run directory.
    #[error("{0} needs --out DIR, the run directory")]
    NeedsOut(&'static str),
    /// The run directory's `config.ron` is not the resolved spec of this command.
    #[error(
        "{} holds a different run: its config.ron differs from this command's resolved spec \
         at line {line} (it has `{existing}`, this command gives `{wanted}`); use the same \
         experiment, --quick, --seed, --trials and --episodes, or another --out",
        dir.display()
    )]
    ConfigMismatch {
        /// The run directory.
        dir: PathBuf,
        /// The first differing line (1-based).
        line: usize,
        /// That line of the directory's `config.ron`.
        existing: String,
        /// That line of this command's.
        wanted: String,
    },
    /// `--resume` of a directory that is not a run directory.
    #[error(
        "{} is not a run directory to resume: it has no config.ron (and is not an empty or \
         just-started run)",
        .0.display()
    )]
    NotARunDir(PathBuf),
    /// A sweep spec given to [`run`](super::run) or [`plan`](super::plan), which run one spec.
    #[error(
        "experiment `{0}` is a parameter sweep: run one variant with --variant NAME, or all \
         of them (cas experiment runs each into OUT/<variant>/)"
    )]
    Sweep(String),
    /// The warm-start feedback log could not be read or does not fit the domain.
    #[error("feedback log: {0}")]
    FeedbackLog(#[from] cas_agent::LogError),
    /// `--variant` of a spec without that variant.
    #[error("{0}")]
    Variant(String),
    /// The run would need more memory than the system has ([`crate::limits`]).
    #[error("{0}")]
    Memory(String),
    /// The command-line overrides (`--trials`, `--kappa`, `--human-epsilon`, …) make the spec
    /// invalid; the problems are the command line's, so no spec file location is given.
    #[error("after the command-line overrides: {}", .0.join("; "))]
    Overrides(Vec<String>),
    /// Several trials failed; every failure, in trial order.
    #[error("{}", .0.iter().map(ToString::to_string).collect::<Vec<_>>().join("\n"))]
    Trials(Vec<RunError>),
}

/// What a finished run reports.
#[derive(Clone, Debug)]
pub struct RunSummary {
    /// The run directory.
    pub run_dir: PathBuf,
    /// The resolved spec that was run.
    pub spec: ExperimentSpec,
    /// `summary.md`'s text.
    pub summary: String,
    /// Wall-clock seconds of the whole run (trials, aggregation, plots).
    pub wall_seconds: f64,
    /// Wall-clock seconds of each trial.
    pub trial_seconds: Vec<f64>,
    /// Mean wall-clock seconds per episode (planning, acting, metrics), over the trials run.
    pub mean_episode_seconds: f64,
    /// Wall-clock statistics of the solves of the trials run (as in `manifest.json`).
    pub solve_times: SolveTimes<Option<SolveTimeStats>>,
    /// The trials this process ran.
    pub trials_run: Vec<u32>,
    /// The trials a resumed run found done and kept.
    pub trials_skipped: Vec<u32>,
}

impl RunSummary {
    /// The "Mean over trials" table of percent of actions per level from `summary.md`.
    pub fn level_table(&self) -> String {
        level_table(&self.summary)
    }
}

/// The "Mean over trials" actions-per-level table of a `summary.md` text (its heading and rows).
pub fn level_table(summary: &str) -> String {
    let mut out = Vec::new();
    let mut inside = false;
    for line in summary.lines() {
        if line.starts_with("### Mean over trials") {
            inside = true;
            out.push(line);
            continue;
        }
        if inside {
            if line.starts_with('#') {
                break;
            }
            out.push(line);
        }
    }
    while out.last().is_some_and(|l| l.trim().is_empty()) {
        out.pop();
    }
    let mut s = out.join("\n");
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_level_table_is_cut_from_the_summary() {
        let text = "# x\n\n### Mean over trials\n\n| a |\n|--|\n| 1 |\n\n### Trial 0\n\n| b |\n";
        assert_eq!(
            level_table(text),
            "### Mean over trials\n\n| a |\n|--|\n| 1 |\n"
        );
    }
}
