//! The run's records: `manifest.json` (what was run, by which binary, how it went, with a typed
//! [`RunStatus`]) and each trial's `done.json`.

use std::fs;
use std::path::Path;

use cas_agent::SolveTimes;
use cas_report::trial_dir_name;
use serde::Serialize;

use super::options::{RunError, RunOptions};
use super::seeds::TrialSeeds;
use super::timings::SolveTimeStats;
use crate::rundir::{self, GitInfo, RunStatus};
use cas_bundle::spec::{ExperimentSpec, LoadedSpec, SpecOrigin};

/// `manifest.json`: field order is the file's (serde writes fields in declaration order).
#[derive(Serialize)]
pub(super) struct Manifest<'a> {
    schema_version: u32,
    experiment: &'a str,
    spec_version: u32,
    spec: String,
    domain: String,
    seed: u64,
    trials: u32,
    episodes: u32,
    quick: bool,
    rng: &'static str,
    trial_seeds: Vec<TrialSeeds>,
    git: Option<&'a GitInfo>,
    cas_version: Option<&'a str>,
    rustc: Option<&'a str>,
    target: Option<&'a str>,
    build_profile: Option<&'a str>,
    features: &'a [String],
    /// A downstream binary's own kinds; absent for `cas` (whose manifests are unchanged).
    #[serde(skip_serializing_if = "<[String]>::is_empty")]
    registered_kinds: &'a [String],
    threads: usize,
    argv: &'a [String],
    pub(super) status: RunStatus,
    started_utc: String,
    pub(super) finished_utc: Option<String>,
    pub(super) wall_seconds: Option<f64>,
    pub(super) trial_wall_seconds: Vec<f64>,
    pub(super) mean_episode_seconds: Option<f64>,
    /// Per-solve wall times over all trials run, in ms (trials run in parallel, so they include
    /// contention between them).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) solve_ms: Option<SolveTimes<Option<SolveTimeStats>>>,
}

impl<'a> Manifest<'a> {
    /// The manifest of a run of `spec` (resolved from `loaded` by `options`) on the domain
    /// directory `domain_dir`, started at `started`, on `threads` threads, with `status`.
    pub(super) fn new(
        loaded: &LoadedSpec,
        options: &'a RunOptions,
        spec: &'a ExperimentSpec,
        domain_dir: &Path,
        started: jiff::Timestamp,
        threads: usize,
        status: RunStatus,
    ) -> Manifest<'a> {
        Manifest {
            schema_version: cas_report::SCHEMA_VERSION,
            experiment: &spec.name,
            spec_version: spec.version,
            spec: match &loaded.origin {
                SpecOrigin::Builtin(n) => format!("bundled:{n}"),
                SpecOrigin::File(p) => p.display().to_string(),
            },
            domain: domain_dir.display().to_string(),
            seed: spec.seed,
            trials: spec.trials,
            episodes: spec.episodes,
            quick: options.quick,
            rng: "trial K: ChaCha8Rng::seed_from_u64(seed) with set_stream(3K) for the agent, \
                  3K+1 for the simulated human, 3K+2 for the task draws",
            trial_seeds: (0..spec.trials)
                .map(|k| TrialSeeds::of(spec.seed, k))
                .collect(),
            git: options.provenance.git.as_ref(),
            cas_version: options.provenance.version.as_deref(),
            rustc: options.provenance.rustc.as_deref(),
            target: options.provenance.target.as_deref(),
            build_profile: options.provenance.profile.as_deref(),
            features: &options.provenance.features,
            registered_kinds: &options.provenance.registered_kinds,
            threads,
            argv: &options.argv,
            status,
            started_utc: rundir::rfc3339(started),
            finished_utc: None,
            wall_seconds: None,
            trial_wall_seconds: Vec::new(),
            mean_episode_seconds: None,
            solve_ms: None,
        }
    }

    /// Ends the run now with `status` after `wall_seconds`.
    pub(super) fn finish(&mut self, status: RunStatus, wall_seconds: f64) {
        self.status = status;
        self.finished_utc = Some(rundir::rfc3339(jiff::Timestamp::now()));
        self.wall_seconds = Some(wall_seconds);
    }

    /// Writes the manifest into `run_dir` atomically.
    pub(super) fn write(&self, run_dir: &Path) -> Result<(), RunError> {
        let text = serde_json::to_string_pretty(self).expect("a manifest serialises") + "\n";
        Ok(rundir::write_manifest_text(run_dir, &text)?)
    }
}

/// The `done.json` text of trial `trial` (no times: it is byte-identical for the same spec).
pub(super) fn done_text(spec: &ExperimentSpec, trial: u32) -> String {
    let done = serde_json::json!({
        "trial": trial,
        "episodes": spec.episodes,
        "seeds": TrialSeeds::of(spec.seed, trial),
    });
    format!("{done:#}\n")
}

/// Whether `trials/trial-K/done.json` exists and is the one this spec's trial K writes.
pub(super) fn trial_is_done(trials_dir: &Path, spec: &ExperimentSpec, trial: u32) -> bool {
    fs::read_to_string(trials_dir.join(trial_dir_name(trial)).join("done.json"))
        .is_ok_and(|text| text == done_text(spec, trial))
}
