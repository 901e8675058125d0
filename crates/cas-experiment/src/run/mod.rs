//! The runner: trials in parallel, each a learning agent over the spec's episodes, written into
//! a run directory with `cas-report`'s row types, then aggregated, plotted and summarised.
//!
//! In layers, bottom to top; a module imports only from its own layer or below, never in a
//! cycle (the test `solver_layers::the_runner_modules_follow_the_declared_layers` checks it):
//! - vocabulary: `options` (what a run is asked to do and what it reports: [`RunMode`],
//!   [`RunOptions`], [`RunError`], [`RunSummary`]), `timings` (the manifest's solve
//!   statistics), `seeds` ([`TrialSeeds`], the trials' random streams);
//! - records: `manifest` (`manifest.json`, with the typed [`RunStatus`]; each trial's
//!   `done.json`);
//! - judge: `judge` (level-optimality over the six subsets, and χ's caches);
//! - rows: `rows` (an episode's log as the report's rows, and where they go: [`TrialSink`]);
//! - trial: `trial` (the trial loop, pure of the file system; tasks and their models come from
//!   the domain's [`crate::TaskDomain`]);
//! - prepare: `prepare` (the run directory made ready for the mode);
//! - this module: orchestration (the trials in the caller's rayon pool, each into its own
//!   directory, then the manifest and the report).

mod judge;
mod manifest;
mod options;
mod prepare;
mod rows;
mod seeds;
mod timings;
mod trial;

use std::fs;
use std::path::Path;
use std::time::Instant;

use cas_agent::SolveTimes;
use cas_agent::metrics::{cas_states, obstacle_states};
use cas_report::{AggregateOptions, TrialWriter, trial_dir_name};

use self::judge::CompetenceCache;
use self::manifest::{Manifest, done_text, trial_is_done};
pub use self::options::{RunError, RunMode, RunOptions, RunSummary, level_table};
pub use self::prepare::FEEDBACK_LOG_INPUT;
pub(crate) use self::prepare::default_out;
use self::prepare::prepare_run;
pub use self::rows::{TrialRows, TrialSink};
pub use self::seeds::{AGENT_STREAM, HUMAN_STREAM, STREAMS_PER_TRIAL, TASK_STREAM, TrialSeeds};
pub use self::timings::SolveTimeStats;
pub use self::trial::{SimulatedHuman, agent_config};
use self::trial::{TrialContext, TrialOutcome, run_trial};
use crate::progress::Progress;
use crate::rundir;
pub use crate::rundir::RunStatus;
use cas_bundle::spec::{ExperimentSpec, LoadedSpec};

/// Writes the run directory's `config.ron`, `inputs/` and `manifest.json` (status `planned`)
/// without running a trial, for runs split into one process per trial
/// ([`RunMode::OnlyTrial`]). `options.out` is required; `options.mode` is ignored.
///
/// # Errors
/// As [`run`].
pub fn plan(loaded: &LoadedSpec, options: &RunOptions) -> Result<ExperimentSpec, RunError> {
    let options = RunOptions {
        mode: RunMode::Plan,
        ..options.clone()
    };
    let prepared = prepare_run(loaded, &options)?;
    Manifest::new(
        loaded,
        &options,
        &prepared.spec,
        &prepared.bundle.dir,
        prepared.started,
        0,
        RunStatus::Planned,
    )
    .write(&prepared.run_dir)?;
    Ok(prepared.spec)
}

/// Runs `loaded` as `options` say: writes the run directory and returns its summary.
///
/// `options.mode` chooses what is run ([`RunMode`]): every trial into a new directory, one
/// trial into a shared directory (no aggregation; [`RunSummary::summary`] is empty), or the
/// unfinished trials of an interrupted run followed by the aggregation.
///
/// # Errors
/// [`RunError`]: a spec or domain problem, an existing non-empty run directory without
/// `force`, a directory whose `config.ron` differs from the resolved spec (only-trial, resume),
/// a trial index out of range, an agent failure (every failed trial is reported), or a file
/// that cannot be written.
pub fn run(loaded: &LoadedSpec, options: &RunOptions) -> Result<RunSummary, RunError> {
    let t0 = Instant::now();
    if options.mode == RunMode::Plan {
        let spec = plan(loaded, options)?;
        return Ok(RunSummary {
            run_dir: options.out.clone().unwrap_or_default(),
            spec,
            summary: String::new(),
            wall_seconds: t0.elapsed().as_secs_f64(),
            trial_seconds: Vec::new(),
            mean_episode_seconds: 0.0,
            solve_times: SolveTimes::default(),
            trials_run: Vec::new(),
            trials_skipped: Vec::new(),
        });
    }
    let prepared = prepare_run(loaded, options)?;
    let spec = &prepared.spec;
    let bundle = &prepared.bundle;
    let run_dir = &prepared.run_dir;

    // The caller's pool: a binary sizes it (`cas experiment --threads`), a library caller
    // installs its own or uses rayon's global one.
    let threads = rayon::current_num_threads();
    let trials_dir = run_dir.join("trials");
    fs::create_dir_all(&trials_dir).map_err(rundir::io(&trials_dir))?;
    let (todo, skipped): (Vec<u32>, Vec<u32>) = match options.mode {
        RunMode::OnlyTrial(k) => (vec![k], Vec::new()),
        RunMode::Resume => (0..spec.trials).partition(|&k| !trial_is_done(&trials_dir, spec, k)),
        RunMode::Full | RunMode::Plan => ((0..spec.trials).collect(), Vec::new()),
    };
    for &k in &skipped {
        let stale = trials_dir.join(format!("{}.tmp", trial_dir_name(k)));
        if stale.exists() {
            fs::remove_dir_all(&stale).map_err(rundir::io(&stale))?;
        }
    }
    let only = matches!(options.mode, RunMode::OnlyTrial(_));
    let only_trial = match options.mode {
        RunMode::OnlyTrial(k) => Some(k),
        _ => None,
    };
    rundir::begin_run(run_dir, only_trial);
    let mut manifest = Manifest::new(
        loaded,
        options,
        spec,
        &bundle.dir,
        prepared.started,
        threads,
        RunStatus::Running,
    );
    let manifest_path = run_dir.join("manifest.json");
    if only {
        // Processes of a split run share the directory: the first one (or `cas plan`) writes
        // the manifest, the others leave it alone.
        manifest.status = RunStatus::Partial;
        if !manifest_path.exists() {
            manifest.write(run_dir)?;
        }
    } else {
        manifest.write(run_dir)?;
    }

    let dm = bundle.base_model();
    let n_levels = bundle.levels().len();
    let shared = TrialContext {
        spec,
        bundle,
        competence: CompetenceCache::default(),
        progress: Progress::new(options.progress, todo.len() as u32, spec.episodes),
        obstacles: cas_states(&obstacle_states(dm, &bundle.kappa), n_levels),
        feedback_log: prepared.feedback_log.as_ref().map(|(log, _)| log),
    };
    let what = match options.mode {
        RunMode::OnlyTrial(k) => format!("trial {k} of {}", spec.trials),
        RunMode::Resume => format!(
            "resuming: {} of {} trials to run ({} done)",
            todo.len(),
            spec.trials,
            skipped.len()
        ),
        RunMode::Full | RunMode::Plan => format!("{} trials", spec.trials),
    };
    shared.progress.line(&format!(
        "{}: {what} × {} episodes on {threads} threads into {}",
        spec.name,
        spec.episodes,
        run_dir.display()
    ));
    let outcomes: Vec<Result<TrialOutcome, RunError>> = {
        use rayon::prelude::*;
        todo.par_iter()
            .map(|&k| trial_into_dir(&shared, &trials_dir, k))
            .collect()
    };
    shared.progress.finish();
    let mut failures = Vec::new();
    let mut trial_seconds = Vec::new();
    let mut episode_seconds = 0.0;
    let mut measured: SolveTimes = SolveTimes::default();
    for o in outcomes {
        match o {
            Ok(t) => {
                trial_seconds.push(t.seconds);
                episode_seconds += t.episode_seconds;
                measured.extend(&t.solve_times);
            }
            Err(e) => failures.push(e),
        }
    }
    let solve_times = measured.map(|seconds| SolveTimeStats::of(seconds));
    let mean_episode_seconds = episode_seconds
        / (todo.len().saturating_sub(failures.len()).max(1) as f64)
        / f64::from(spec.episodes);
    if !failures.is_empty() {
        if !only {
            manifest.finish(RunStatus::Failed, t0.elapsed().as_secs_f64());
            manifest.write(run_dir)?;
        }
        return Err(if failures.len() == 1 {
            failures.remove(0)
        } else {
            RunError::Trials(failures)
        });
    }
    let summary = if only {
        String::new()
    } else {
        let paper = crate::settings::paper_reference(spec.paper, &spec.name);
        let report = cas_report::rebuild(
            run_dir,
            &paper,
            &crate::settings::run_settings(spec, Some(bundle), run_dir),
            &AggregateOptions {
                expected_trials: Some(spec.trials),
            },
        )?;
        fs::read_to_string(&report.summary).map_err(rundir::io(&report.summary))?
    };
    let wall_seconds = t0.elapsed().as_secs_f64();
    if !only {
        manifest.finish(RunStatus::Complete, wall_seconds);
        manifest.trial_wall_seconds = trial_seconds.clone();
        manifest.mean_episode_seconds = Some(mean_episode_seconds);
        manifest.solve_ms = Some(solve_times.clone());
        manifest.write(run_dir)?;
    }
    let warm_line = solve_times.warm.as_ref().map_or_else(String::new, |w| {
        format!(
            "; warm re-solve median {:.2} ms over {} solves",
            w.median, w.count
        )
    });
    shared.progress.line(&format!(
        "{}: done in {wall_seconds:.1}s ({:.1} ms per episode{warm_line})",
        spec.name,
        1000.0 * mean_episode_seconds
    ));
    drop(shared);
    let run_dir = prepared.run_dir.clone();
    Ok(RunSummary {
        run_dir,
        spec: prepared.spec,
        summary,
        wall_seconds,
        trial_seconds,
        mean_episode_seconds,
        solve_times,
        trials_run: todo,
        trials_skipped: skipped,
    })
}

/// Trial `trial` into `trials_dir/trial-K/`: written into `trial-K.tmp/` (any earlier one
/// removed), its `done.json` last, then renamed into place.
fn trial_into_dir(
    ctx: &TrialContext<'_>,
    trials_dir: &Path,
    trial: u32,
) -> Result<TrialOutcome, RunError> {
    let t0 = Instant::now();
    let final_dir = trials_dir.join(trial_dir_name(trial));
    let tmp_dir = trials_dir.join(format!("{}.tmp", trial_dir_name(trial)));
    for dir in [&tmp_dir, &final_dir] {
        if dir.exists() {
            fs::remove_dir_all(dir).map_err(rundir::io(dir))?;
        }
    }
    let mut writer = TrialWriter::create(&tmp_dir, trial)?;
    let mut outcome = run_trial(ctx, trial, &mut writer)?;
    writer.finish_done(&done_text(ctx.spec, trial))?;
    fs::rename(&tmp_dir, &final_dir).map_err(rundir::io(&final_dir))?;
    outcome.seconds = t0.elapsed().as_secs_f64();
    ctx.progress.trial(trial, outcome.seconds, outcome.signals);
    Ok(outcome)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::ProgressMode;

    /// The trial loop gives the same rows whichever sink takes them: written into a trial's
    /// files directly, or collected in memory and written afterwards.
    #[test]
    fn a_trial_gives_the_same_rows_in_memory_as_in_its_files() {
        let loaded = LoadedSpec::resolve("campus-single").unwrap();
        let spec = loaded.spec.resolved(true, Some(5), Some(1), Some(3));
        let bundle = loaded.load_domain_for(&spec).unwrap();
        let dm = bundle.base_model();
        let ctx = TrialContext {
            spec: &spec,
            bundle: &bundle,
            competence: Default::default(),
            progress: Progress::new(ProgressMode::Quiet, 1, spec.episodes),
            obstacles: cas_states(&obstacle_states(dm, &bundle.kappa), bundle.levels().len()),
            feedback_log: None,
        };
        let tmp = tempfile::tempdir().unwrap();
        let mut direct = TrialWriter::create(tmp.path().join("direct"), 0).unwrap();
        run_trial(&ctx, 0, &mut direct).unwrap();
        let direct = direct.finish().unwrap();
        let mut rows = TrialRows::default();
        run_trial(&ctx, 0, &mut rows).unwrap();
        assert_eq!(rows.episodes.len(), 3);
        assert_eq!(
            rows.level_optimality.len(),
            6 * 3,
            "six subsets per episode"
        );
        assert!(rows.policy.iter().all(|r| r.episode == 0 || r.episode == 2));
        let mut later = TrialWriter::create(tmp.path().join("later"), 0).unwrap();
        for r in &rows.episodes {
            later.episode(r).unwrap();
        }
        for r in &rows.level_optimality {
            later.level_optimality(r).unwrap();
        }
        for r in &rows.actions_per_level {
            later.actions_per_level(r).unwrap();
        }
        for r in &rows.feedback {
            later.feedback(r).unwrap();
        }
        for r in &rows.policy {
            later.policy(r).unwrap();
        }
        let later = later.finish().unwrap();
        let mut names: Vec<_> = fs::read_dir(&direct)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        names.sort();
        assert!(names.len() >= 5, "{names:?}");
        for name in names {
            assert_eq!(
                fs::read(direct.join(&name)).unwrap(),
                fs::read(later.join(&name)).unwrap(),
                "{name:?}"
            );
        }
    }
}
