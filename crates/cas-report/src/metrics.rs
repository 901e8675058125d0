//! The aggregated files of `metrics/`: their row types, how they are computed from the trials, and
//! how they are written and read back.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::ReportError;
use crate::fsio::{self, read_csv};
use crate::read::TrialData;
use crate::rows::{FeedbackEvent, Subset};
use crate::stats::mean_stderr;

/// The name of the metrics directory inside a run directory.
pub const METRICS_DIR: &str = "metrics";

/// A per-episode statistic over trials (`expected_cost.csv`, `realised_cost.csv`,
/// `cumulative_signals.csv`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeStat {
    /// The episode index.
    pub episode: u32,
    /// The mean over the `n` trials that have this episode.
    pub mean: f64,
    /// The standard error of the mean (sample standard deviation / √n; 0 when n = 1).
    pub stderr: f64,
    /// The number of trials averaged.
    pub n: u64,
}

impl EpisodeStat {
    /// The exact header row.
    pub const HEADER: &'static [&'static str] = &["episode", "mean", "stderr", "n"];
}

/// Level-optimality over trials for one episode and subset (`level_optimality.csv`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SubsetStat {
    /// The episode index.
    pub episode: u32,
    /// The subset of states.
    pub subset: Subset,
    /// The mean fraction (0–1) over the `n` trials in which the subset is non-empty; empty when
    /// n = 0.
    pub mean: Option<f64>,
    /// Its standard error; empty when n = 0.
    pub stderr: Option<f64>,
    /// The number of trials averaged.
    pub n: u64,
}

impl SubsetStat {
    /// The exact header row.
    pub const HEADER: &'static [&'static str] = &["episode", "subset", "mean", "stderr", "n"];
}

/// A cumulative signal count over trials for one episode and signal type
/// (`cumulative_signals_by_type.csv`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SignalStat {
    /// The episode index.
    pub episode: u32,
    /// The signal type (a feedback event).
    pub signal: FeedbackEvent,
    /// The mean over trials of the number of such signals received in episodes 0..=episode.
    pub mean: f64,
    /// Its standard error.
    pub stderr: f64,
    /// The number of trials averaged.
    pub n: u64,
}

impl SignalStat {
    /// The exact header row.
    pub const HEADER: &'static [&'static str] = &["episode", "signal", "mean", "stderr", "n"];
}

/// The percent of an episode's actions taken at one level, over trials (`actions_per_level.csv`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LevelStat {
    /// The episode index.
    pub episode: u32,
    /// The level's name.
    pub level: String,
    /// The mean over the `n` trials that took at least one action in this episode of
    /// 100 · count / (actions in the episode); empty when n = 0.
    pub mean_percent: Option<f64>,
    /// Its standard error; empty when n = 0.
    pub stderr: Option<f64>,
    /// The number of trials averaged.
    pub n: u64,
}

impl LevelStat {
    /// The exact header row.
    pub const HEADER: &'static [&'static str] =
        &["episode", "level", "mean_percent", "stderr", "n"];
}

/// Everything in `metrics/`, rows in file order.
#[derive(Clone, Debug, PartialEq)]
pub struct Metrics {
    /// `expected_cost.csv`.
    pub expected_cost: Vec<EpisodeStat>,
    /// `realised_cost.csv`.
    pub realised_cost: Vec<EpisodeStat>,
    /// `level_optimality.csv`: per episode, one row per subset in [`Subset::ALL`] order.
    pub level_optimality: Vec<SubsetStat>,
    /// `cumulative_signals.csv` (approve + disapprove + override).
    pub cumulative_signals: Vec<EpisodeStat>,
    /// `cumulative_signals_all.csv`: all four signals, ∅ (no feedback) included, as the paper
    /// counts them.
    pub cumulative_signals_all: Vec<EpisodeStat>,
    /// `cumulative_signals_by_type.csv`: per episode, one row per signal in [`FeedbackEvent::ALL`]
    /// order.
    pub cumulative_signals_by_type: Vec<SignalStat>,
    /// `actions_per_level.csv`: per episode, one row per level in level order.
    pub actions_per_level: Vec<LevelStat>,
    /// `competence_cost.csv`: V̄(s̄₀) under the human's true λᴴ (χ's values;
    /// [`EpisodeRow::competence_cost`](crate::EpisodeRow::competence_cost)), for the episodes
    /// some trial recorded it in.
    pub competence_cost: Vec<EpisodeStat>,
    /// `steps_at_competence.csv`: the percent of an episode's steps taken at one of χ's
    /// optimal levels, over the trials that took a step and recorded it.
    pub steps_at_competence: Vec<EpisodeStat>,
}

/// The metrics file names, in the order [`Metrics::write`] writes them.
pub const METRICS_FILES: [&str; 9] = [
    "expected_cost.csv",
    "realised_cost.csv",
    "level_optimality.csv",
    "cumulative_signals.csv",
    "cumulative_signals_all.csv",
    "cumulative_signals_by_type.csv",
    "actions_per_level.csv",
    "competence_cost.csv",
    "steps_at_competence.csv",
];

/// The metrics files [`Metrics::read`] reads as empty when absent (added to run directories
/// later than the others).
const OPTIONAL_METRICS: [&str; 2] = ["competence_cost.csv", "steps_at_competence.csv"];

fn finite(what: impl FnOnce() -> String, v: f64) -> Result<f64, ReportError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ReportError::NotFinite { what: what() })
    }
}

fn stat(episode: u32, xs: &[f64], what: &str) -> Result<EpisodeStat, ReportError> {
    let (mean, stderr) = mean_stderr(xs).expect("at least one trial has the episode");
    let name = || format!("{what} at episode {episode}");
    Ok(EpisodeStat {
        episode,
        mean: finite(name, mean)?,
        stderr: finite(name, stderr)?,
        n: xs.len() as u64,
    })
}

fn optional_stat(
    xs: &[f64],
    what: impl Fn() -> String,
) -> Result<(Option<f64>, Option<f64>), ReportError> {
    match mean_stderr(xs) {
        None => Ok((None, None)),
        Some((m, s)) => Ok((Some(finite(&what, m)?), Some(finite(&what, s)?))),
    }
}

/// Per trial, per episode, per level: 100 · count / total, `None` when the episode has no action.
pub(crate) fn percents(counts: &[u64]) -> Vec<Option<f64>> {
    let total: u64 = counts.iter().sum();
    counts
        .iter()
        .map(|&c| (total > 0).then(|| c as f64 * 100.0 / total as f64))
        .collect()
}

impl Metrics {
    /// Computes every metric from the trials (in trial order), with `levels` the level names.
    pub(crate) fn compute(trials: &[TrialData], levels: &[String]) -> Result<Metrics, ReportError> {
        let n_episodes = trials.iter().map(|t| t.episodes.len()).max().unwrap_or(0);
        let mut m = Metrics {
            expected_cost: Vec::new(),
            realised_cost: Vec::new(),
            level_optimality: Vec::new(),
            cumulative_signals: Vec::new(),
            cumulative_signals_all: Vec::new(),
            cumulative_signals_by_type: Vec::new(),
            actions_per_level: Vec::new(),
            competence_cost: Vec::new(),
            steps_at_competence: Vec::new(),
        };
        // Cumulative sums per trial, carried across episodes.
        let mut cum_feedback = vec![0u64; trials.len()];
        let mut cum_all = vec![0u64; trials.len()];
        let mut cum_by_type = vec![[0u64; FeedbackEvent::ALL.len()]; trials.len()];
        for e in 0..n_episodes {
            let episode = e as u32;
            let present: Vec<usize> = (0..trials.len())
                .filter(|&t| e < trials[t].episodes.len())
                .collect();
            let values =
                |f: &dyn Fn(usize) -> f64| present.iter().map(|&t| f(t)).collect::<Vec<_>>();

            m.expected_cost.push(stat(
                episode,
                &values(&|t| trials[t].episodes[e].expected_cost),
                "mean expected cost",
            )?);
            m.realised_cost.push(stat(
                episode,
                &values(&|t| trials[t].episodes[e].realised_cost),
                "mean realised cost",
            )?);
            let costs: Vec<f64> = present
                .iter()
                .filter_map(|&t| trials[t].episodes[e].competence_cost)
                .collect();
            if !costs.is_empty() {
                m.competence_cost
                    .push(stat(episode, &costs, "mean competence cost")?);
            }
            let at_chi: Vec<f64> = present
                .iter()
                .filter_map(|&t| {
                    let row = &trials[t].episodes[e];
                    let k = row.steps_at_competence?;
                    (row.steps > 0).then(|| k as f64 * 100.0 / row.steps as f64)
                })
                .collect();
            if !at_chi.is_empty() {
                m.steps_at_competence.push(stat(
                    episode,
                    &at_chi,
                    "mean percent of steps at competence",
                )?);
            }

            for subset in Subset::ALL {
                let xs: Vec<f64> = present
                    .iter()
                    .filter_map(|&t| trials[t].level_optimality[e][subset.index()])
                    .collect();
                let (mean, stderr) = optional_stat(&xs, || {
                    format!("level-optimality ({subset}) at episode {episode}")
                })?;
                m.level_optimality.push(SubsetStat {
                    episode,
                    subset,
                    mean,
                    stderr,
                    n: xs.len() as u64,
                });
            }

            for &t in &present {
                let row = &trials[t].episodes[e];
                cum_feedback[t] += row.feedback_signals();
                cum_all[t] += row.all_signals();
                for signal in FeedbackEvent::ALL {
                    cum_by_type[t][signal.index()] += row
                        .signal_count(signal)
                        .unwrap_or(trials[t].events[e][signal.index()]);
                }
            }
            m.cumulative_signals.push(stat(
                episode,
                &values(&|t| cum_feedback[t] as f64),
                "mean cumulative signals",
            )?);
            m.cumulative_signals_all.push(stat(
                episode,
                &values(&|t| cum_all[t] as f64),
                "mean cumulative signals (all four)",
            )?);
            for signal in FeedbackEvent::ALL {
                let s = stat(
                    episode,
                    &values(&|t| cum_by_type[t][signal.index()] as f64),
                    &format!("mean cumulative `{signal}` signals"),
                )?;
                m.cumulative_signals_by_type.push(SignalStat {
                    episode,
                    signal,
                    mean: s.mean,
                    stderr: s.stderr,
                    n: s.n,
                });
            }

            let per_trial: Vec<Vec<Option<f64>>> = present
                .iter()
                .map(|&t| percents(&trials[t].actions[e]))
                .collect();
            for (l, level) in levels.iter().enumerate() {
                let xs: Vec<f64> = per_trial.iter().filter_map(|p| p[l]).collect();
                let (mean, stderr) = optional_stat(&xs, || {
                    format!("percent of actions at level `{level}` at episode {episode}")
                })?;
                m.actions_per_level.push(LevelStat {
                    episode,
                    level: level.clone(),
                    mean_percent: mean,
                    stderr,
                    n: xs.len() as u64,
                });
            }
        }
        Ok(m)
    }

    /// The files' bytes, in [`METRICS_FILES`] order.
    pub fn to_csv(&self) -> Result<[Vec<u8>; 9], ReportError> {
        let [e, r, l, c, ca, ct, a, cc, sc] = METRICS_FILES;
        let err = |name: &'static str| move |m: String| ReportError::row(Path::new(name), None, m);
        Ok([
            fsio::csv_bytes(EpisodeStat::HEADER, &self.expected_cost).map_err(err(e))?,
            fsio::csv_bytes(EpisodeStat::HEADER, &self.realised_cost).map_err(err(r))?,
            fsio::csv_bytes(SubsetStat::HEADER, &self.level_optimality).map_err(err(l))?,
            fsio::csv_bytes(EpisodeStat::HEADER, &self.cumulative_signals).map_err(err(c))?,
            fsio::csv_bytes(EpisodeStat::HEADER, &self.cumulative_signals_all).map_err(err(ca))?,
            fsio::csv_bytes(SignalStat::HEADER, &self.cumulative_signals_by_type)
                .map_err(err(ct))?,
            fsio::csv_bytes(LevelStat::HEADER, &self.actions_per_level).map_err(err(a))?,
            fsio::csv_bytes(EpisodeStat::HEADER, &self.competence_cost).map_err(err(cc))?,
            fsio::csv_bytes(EpisodeStat::HEADER, &self.steps_at_competence).map_err(err(sc))?,
        ])
    }

    /// Writes the files into `metrics_dir` (created if needed), each atomically.
    pub fn write(&self, metrics_dir: &Path) -> Result<(), ReportError> {
        fsio::create_dir(metrics_dir)?;
        for (name, bytes) in METRICS_FILES.iter().zip(self.to_csv()?) {
            fsio::write_file(&metrics_dir.join(name), &bytes)?;
        }
        Ok(())
    }

    /// Reads the files back from `metrics_dir`, strictly (exact headers, no ragged rows);
    /// `competence_cost.csv` and `steps_at_competence.csv` read as empty when absent.
    pub fn read(metrics_dir: &Path) -> Result<Metrics, ReportError> {
        fn rows<T: serde::de::DeserializeOwned>(
            dir: &Path,
            name: &str,
            header: &[&str],
        ) -> Result<Vec<T>, ReportError> {
            let path = dir.join(name);
            if OPTIONAL_METRICS.contains(&name) && !path.exists() {
                return Ok(Vec::new());
            }
            Ok(read_csv::<T>(&path, header)?
                .into_iter()
                .map(|(_, r)| r)
                .collect())
        }
        let [e, r, l, c, ca, ct, a, cc, sc] = METRICS_FILES;
        Ok(Metrics {
            expected_cost: rows(metrics_dir, e, EpisodeStat::HEADER)?,
            realised_cost: rows(metrics_dir, r, EpisodeStat::HEADER)?,
            level_optimality: rows(metrics_dir, l, SubsetStat::HEADER)?,
            cumulative_signals: rows(metrics_dir, c, EpisodeStat::HEADER)?,
            cumulative_signals_all: rows(metrics_dir, ca, EpisodeStat::HEADER)?,
            cumulative_signals_by_type: rows(metrics_dir, ct, SignalStat::HEADER)?,
            actions_per_level: rows(metrics_dir, a, LevelStat::HEADER)?,
            competence_cost: rows(metrics_dir, cc, EpisodeStat::HEADER)?,
            steps_at_competence: rows(metrics_dir, sc, EpisodeStat::HEADER)?,
        })
    }

    /// The level names in level order (the order of the first episode's rows of
    /// `actions_per_level`).
    pub fn levels(&self) -> Vec<String> {
        let first = self.actions_per_level.first().map(|r| r.episode);
        self.actions_per_level
            .iter()
            .take_while(|r| Some(r.episode) == first)
            .map(|r| r.level.clone())
            .collect()
    }

    /// The smallest and the largest number of trials over the episodes of `expected_cost`
    /// (equal when every trial has every episode).
    pub fn trial_count_range(&self) -> (u64, u64) {
        let min = self.expected_cost.iter().map(|r| r.n).min().unwrap_or(0);
        let max = self.expected_cost.iter().map(|r| r.n).max().unwrap_or(0);
        (min, max)
    }

    /// The row of `level_optimality` for `episode` and `subset`.
    pub fn level_optimality_at(&self, episode: u32, subset: Subset) -> Option<&SubsetStat> {
        self.level_optimality
            .iter()
            .find(|r| r.episode == episode && r.subset == subset)
    }
}
