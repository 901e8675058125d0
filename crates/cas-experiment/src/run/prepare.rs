//! A run directory made ready for a mode ([`RunMode`]): the spec resolved and checked, the
//! domain and warm-start log loaded, the memory estimate checked, the directory guarded,
//! locked, and given its `inputs/` and `config.ron`.

use std::fs;
use std::path::{Path, PathBuf};

use cas_agent::{FeedbackLog, LogError};

use super::options::{RunError, RunMode, RunOptions};
use crate::rundir::{self, RunLock, write_atomic};
use cas_bundle::bundle::DomainBundle;
use cas_bundle::spec::{ExperimentSpec, LoadedSpec, SpecOrigin};

/// `results/<name>/<UTC timestamp>/` (`-2`, `-3`, … appended while it exists).
pub(crate) fn default_out(name: &str, now: jiff::Timestamp) -> PathBuf {
    let base = Path::new("results").join(name);
    let stamp = rundir::dir_stamp(now);
    let mut dir = base.join(&stamp);
    let mut k = 2;
    while dir.exists() {
        dir = base.join(format!("{stamp}-{k}"));
        k += 1;
    }
    dir
}

/// Where a run keeps its copy of the warm-start feedback log, relative to the run directory.
pub const FEEDBACK_LOG_INPUT: &str = "inputs/feedback-log.jsonl";

/// The text of `config.ron`: the resolved spec with `domain: "inputs/domain"`.
fn config_text(spec: &ExperimentSpec) -> String {
    let mut config = spec.clone();
    config.domain = "inputs/domain".into();
    if config.feedback_log.is_some() {
        config.feedback_log = Some(FEEDBACK_LOG_INPUT.into());
    }
    format!(
        "// The resolved experiment spec of this run (defaults filled, overrides applied).\n\
         // Its domain is the verbatim copy in inputs/domain/: `cas experiment \
         config.ron` repeats the run.\n{}",
        config.to_ron()
    )
}

/// Refuses `dir` when its `config.ron` is not `wanted`, naming the first differing line.
fn check_config(dir: &Path, existing: &str, wanted: &str) -> Result<(), RunError> {
    if existing == wanted {
        return Ok(());
    }
    let (mut e, mut w) = (existing.lines(), wanted.lines());
    let mut line = 1;
    loop {
        match (e.next(), w.next()) {
            (Some(a), Some(b)) if a == b => line += 1,
            (a, b) => {
                return Err(RunError::ConfigMismatch {
                    dir: dir.to_path_buf(),
                    line,
                    existing: a.unwrap_or("<end of file>").trim().to_string(),
                    wanted: b.unwrap_or("<end of file>").trim().to_string(),
                });
            }
        }
    }
}

/// Whether a directory without `config.ron` is a run that was stopped before its setup was
/// written (only `inputs/` and the runner's hidden temporary files), so it may start afresh.
fn is_unstarted(dir: &Path) -> Result<bool, RunError> {
    if !dir.exists() {
        return Ok(true);
    }
    for entry in fs::read_dir(dir).map_err(rundir::io(dir))? {
        let entry = entry.map_err(rundir::io(dir))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let ours = name == "inputs"
            || rundir::is_lock_file(&name)
            || (name.starts_with('.') && name.contains(".tmp"));
        if !ours {
            return Ok(false);
        }
    }
    Ok(true)
}

/// A run directory with its inputs, `config.ron` and first manifest written.
pub(super) struct Prepared {
    pub(super) spec: ExperimentSpec,
    pub(super) bundle: DomainBundle,
    /// The warm-start log, checked against the domain, with its verbatim text.
    pub(super) feedback_log: Option<(FeedbackLog, String)>,
    pub(super) run_dir: PathBuf,
    pub(super) started: jiff::Timestamp,
    /// Held while the directory is written.
    _lock: RunLock,
}

/// Resolves the spec, checks the mode against it, and prepares the run directory as the mode
/// says (see [`RunMode`]).
pub(super) fn prepare_run(loaded: &LoadedSpec, options: &RunOptions) -> Result<Prepared, RunError> {
    let started = jiff::Timestamp::now();
    if !loaded.spec.sweep.is_empty() {
        return Err(RunError::Sweep(loaded.spec.name.clone()));
    }
    let spec = options.resolve(&loaded.spec);
    let problems = spec.override_problems();
    if !problems.is_empty() {
        return Err(RunError::Overrides(problems));
    }
    if let RunMode::OnlyTrial(k) = options.mode
        && k >= spec.trials
    {
        return Err(RunError::TrialOutOfRange {
            trial: k,
            trials: spec.trials,
        });
    }
    let out = match (options.mode, &options.out) {
        (RunMode::Full, out) => out.clone(),
        (_, Some(out)) => Some(out.clone()),
        (mode, None) => return Err(RunError::NeedsOut(mode.flag())),
    };
    let bundle = loaded.load_domain_for(&spec)?;
    // The log is checked before anything is written, so a bad one leaves no directory.
    let feedback_log = match loaded.feedback_log_path(&spec) {
        Some(path) => {
            let name = path.display().to_string();
            let text = fs::read_to_string(&path).map_err(|source| LogError::Io {
                path: name.clone(),
                source,
            })?;
            let log = FeedbackLog::parse(&name, &text)?;
            log.resolve(bundle.base_model(), bundle.levels())?;
            Some((log, text))
        }
        None => None,
    };
    // Refused before anything is written when the run cannot fit in memory.
    let in_flight = match options.mode {
        RunMode::OnlyTrial(_) => 1,
        _ => rayon::current_num_threads(),
    }
    .clamp(1, spec.trials.max(1) as usize);
    let cas_states = (bundle.base_model().n_states() * bundle.levels().len()) as u64;
    let estimate = crate::limits::memory_estimate(&spec, cas_states, in_flight as u64);
    crate::limits::check_memory(&estimate, crate::limits::available_memory())
        .map_err(RunError::Memory)?;
    let run_dir = out.unwrap_or_else(|| default_out(&spec.name, started));
    let wanted = config_text(&spec);
    let config_path = run_dir.join("config.ron");
    let existing = match fs::read_to_string(&config_path) {
        Ok(text) => Some(text),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
        Err(e) => return Err(rundir::io(&config_path)(e).into()),
    };
    // Every check that can refuse the directory runs before its lock is taken, so a refused
    // directory gains no lock file; the config is checked again under the lock.
    let (fresh, lock) = match (options.mode, &existing) {
        (RunMode::Full | RunMode::Plan, _) => (true, rundir::prepare(&run_dir, options.force)?),
        (RunMode::OnlyTrial(_) | RunMode::Resume, Some(text)) => {
            check_config(&run_dir, text, &wanted)?;
            let lock = match options.mode {
                RunMode::OnlyTrial(k) => RunLock::trial(&run_dir, k)?,
                _ => RunLock::exclusive(&run_dir)?,
            };
            let again = fs::read_to_string(&config_path).map_err(rundir::io(&config_path))?;
            check_config(&run_dir, &again, &wanted)?;
            (false, lock)
        }
        (RunMode::OnlyTrial(k), None) => {
            fs::create_dir_all(&run_dir).map_err(rundir::io(&run_dir))?;
            (true, RunLock::trial(&run_dir, k)?)
        }
        (RunMode::Resume, None) => {
            if !is_unstarted(&run_dir)? {
                return Err(RunError::NotARunDir(run_dir));
            }
            fs::create_dir_all(&run_dir).map_err(rundir::io(&run_dir))?;
            (true, RunLock::exclusive(&run_dir)?)
        }
    };
    if fresh {
        // inputs/ and config.ron (written last: its presence marks a prepared directory).
        let inputs = run_dir.join("inputs");
        let spec_name = match &loaded.origin {
            SpecOrigin::Builtin(n) => format!("{n}.ron"),
            SpecOrigin::File(p) => p.file_name().map_or("experiment.ron".into(), |n| {
                n.to_string_lossy().into_owned()
            }),
        };
        rundir::copy_input(&inputs, &spec_name, &loaded.text)?;
        for (name, text) in &bundle.sources {
            rundir::copy_input(&inputs.join("domain"), name, text)?;
        }
        // A generic domain's model files, at their paths relative to `domain.ron` (which
        // stay inside the directory: the loader refuses any other).
        for (relative, bytes) in bundle.domain.input_files() {
            let path = inputs.join("domain").join(&relative);
            if let Some(parent) = path.parent() {
                fs::create_dir_all(parent).map_err(rundir::io(parent))?;
            }
            write_atomic(&path, &bytes)?;
        }
        if let Some((_, text)) = &feedback_log {
            write_atomic(&run_dir.join(FEEDBACK_LOG_INPUT), text.as_bytes())?;
        }
        write_atomic(&config_path, wanted.as_bytes())?;
    }
    Ok(Prepared {
        spec,
        bundle,
        feedback_log,
        run_dir,
        started,
        _lock: lock,
    })
}
