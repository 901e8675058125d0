//! The runner: trials in parallel, each a learning agent over the spec's episodes, written into
//! a run directory with `cas-report`'s row types, then aggregated, plotted and summarised.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Instant;

use cas_agent::metrics::{
    Competence, both, cas_states, level_optimality, mark_visited, obstacle_states, reachable_under,
};
use cas_agent::{Agent, AgentConfig, AgentError, EpisodeLog, SolveTimes};
use cas_agent::{FeedbackLog, LogError, Plan, World, warm_start};
use cas_autonomy::{AutonomyProfile, Level};
use cas_domain::{ActionId, DomainModel, StateId};
use cas_feedback::{Human, HumanTruth};
use cas_report::{
    ActionsPerLevelRow, AggregateOptions, EpisodeRow, FeedbackRow, LevelOptimalityRow, PolicyRow,
    ReportError, Subset, TrialWriter, trial_dir_name,
};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use serde::Serialize;

use crate::bundle::{Domain, DomainBundle};
use crate::progress::{Progress, ProgressMode};
use crate::rundir::{self, GitInfo, Provenance, RunDirError, RunLock, Utc, write_atomic};
use crate::spec::{CompetenceSpec, ExperimentSpec, LoadedSpec, SpecError, SpecOrigin, TaskSpec};

/// The streams of trial K: `3K + AGENT_STREAM` etc.
pub const STREAMS_PER_TRIAL: u64 = 3;
/// The agent's stream offset (execution, exploration).
pub const AGENT_STREAM: u64 = 0;
/// The simulated human's stream offset (its ε noise).
pub const HUMAN_STREAM: u64 = 1;
/// The task draws' stream offset.
pub const TASK_STREAM: u64 = 2;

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
    /// Threads of the trial pool (default: rayon's, the number of cores).
    pub threads: Option<usize>,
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
    /// The thread pool could not be built.
    #[error("cannot start {threads} threads: {message}")]
    Threads {
        /// The threads asked for.
        threads: usize,
        /// rayon's message.
        message: String,
    },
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
    /// A sweep spec given to [`run`] or [`plan`], which run one spec.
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
    pub solve_timings: SolveTimings,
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

/// The seeds and streams of one trial (recorded in the manifest and `done.json`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct TrialSeeds {
    /// The trial index.
    pub trial: u32,
    /// The base seed (`ChaCha8Rng::seed_from_u64`).
    pub seed: u64,
    /// The agent's stream.
    pub agent_stream: u64,
    /// The simulated human's stream.
    pub human_stream: u64,
    /// The task draws' stream.
    pub task_stream: u64,
}

impl TrialSeeds {
    /// The seeds of trial `trial` with base seed `seed`.
    pub fn of(seed: u64, trial: u32) -> TrialSeeds {
        let base = u64::from(trial) * STREAMS_PER_TRIAL;
        TrialSeeds {
            trial,
            seed,
            agent_stream: base + AGENT_STREAM,
            human_stream: base + HUMAN_STREAM,
            task_stream: base + TASK_STREAM,
        }
    }

    fn rng(&self, stream: u64) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        rng.set_stream(stream);
        rng
    }
}

/// The simulated human: the truth of `human.ron`, answering with its own random stream (the
/// draw the agent passes is ignored, so the human's noise does not depend on how many draws
/// the agent makes).
struct SimulatedHuman {
    truth: HumanTruth,
    rng: ChaCha8Rng,
}

impl Human for SimulatedHuman {
    fn feedback(
        &mut self,
        s: StateId,
        a: ActionId,
        level: Level,
        _agent_draw: f64,
    ) -> cas_feedback::Signal {
        let draw = self.rng.random::<f64>();
        self.truth.feedback(s, a, level, draw)
    }

    fn permit(&mut self, s: StateId, a: ActionId, level: Level) -> bool {
        self.truth.permit(s, a, level)
    }

    fn withdraw(
        &mut self,
        s: StateId,
        a: ActionId,
        level: Level,
        signal: cas_feedback::Signal,
    ) -> bool {
        self.truth.withdraw(s, a, level, signal)
    }
}

/// χ per goal set, shared by the trials (χ does not depend on the start state: the truth CAS is
/// solved over every state).
#[derive(Default)]
struct CompetenceCache {
    #[allow(clippy::type_complexity)]
    slots: Mutex<BTreeMap<Vec<StateId>, Arc<OnceLock<Result<Arc<Competence>, String>>>>>,
}

impl CompetenceCache {
    fn get(
        &self,
        world: &World,
        truth: &HumanTruth,
        solver: &cas_solver::SolverConfig,
    ) -> Result<Arc<Competence>, String> {
        let goals = world.domain.goals();
        let slot = {
            let mut slots = self.slots.lock().expect("no trial panics holding the lock");
            Arc::clone(slots.entry(goals).or_default())
        };
        slot.get_or_init(|| {
            Competence::compute(world, truth, solver)
                .map(Arc::new)
                .map_err(|e| e.to_string())
        })
        .clone()
    }
}

/// χ of one trial's agent (`CompetenceSpec::AgentKappa`): per goal set, the last κ it was
/// computed for and the result, recomputed when the episode-start κ differs.
#[derive(Default)]
struct AgentCompetence {
    #[allow(clippy::type_complexity)]
    slots: BTreeMap<Vec<StateId>, (AutonomyProfile, Arc<Competence>)>,
}

impl AgentCompetence {
    fn get(
        &mut self,
        world: &World,
        truth: &HumanTruth,
        kappa: &AutonomyProfile,
        solver: &cas_solver::SolverConfig,
    ) -> Result<Arc<Competence>, String> {
        let goals = world.domain.goals();
        if let Some((k, chi)) = self.slots.get(&goals)
            && k == kappa
        {
            return Ok(Arc::clone(chi));
        }
        let chi = Arc::new(
            Competence::compute_under(world, truth, Some(kappa), solver)
                .map_err(|e| e.to_string())?,
        );
        self.slots.insert(goals, (kappa.clone(), Arc::clone(&chi)));
        Ok(chi)
    }
}

/// One episode's task.
struct Task {
    /// The start name for `episodes.csv` (campus: the room; AV: the start state).
    start: String,
    /// The goal name for `episodes.csv` (campus: the room; AV: the location's goal state).
    goal: String,
    /// The AV location.
    location: Option<String>,
    /// The same key, the same model.
    key: (usize, usize),
}

fn draw_task(bundle: &DomainBundle, task: &TaskSpec, rng: &mut ChaCha8Rng) -> Task {
    let at = |av: &cas_av::AvPassing, k: usize| {
        let loc = &av.locations()[k];
        let dm = av.domain_model();
        Task {
            start: dm.state_name(loc.start()).to_string(),
            goal: dm.state_name(loc.passed()).to_string(),
            location: Some(loc.name().to_string()),
            key: (k, 0),
        }
    };
    match (task, &bundle.domain) {
        (TaskSpec::Fixed { start, goal }, _) => Task {
            start: start.clone(),
            goal: goal.clone(),
            location: None,
            key: (0, 0),
        },
        (TaskSpec::RandomRooms, Domain::Campus(c)) => {
            let n = c.rooms().len();
            let s = rng.random_range(0..n);
            let mut g = rng.random_range(0..n - 1);
            if g >= s {
                g += 1;
            }
            Task {
                start: c.rooms()[s].name.clone(),
                goal: c.rooms()[g].name.clone(),
                location: None,
                key: (s, g),
            }
        }
        (TaskSpec::Location(name), Domain::Av(av)) => {
            let k = av
                .locations()
                .iter()
                .position(|l| l.name() == name)
                .expect("the spec's location was checked against the domain");
            at(av, k)
        }
        (TaskSpec::RandomLocation, Domain::Av(av)) => {
            let k = rng.random_range(0..av.locations().len());
            at(av, k)
        }
        _ => unreachable!("the spec's task was checked against the domain"),
    }
}

/// The task's domain model.
fn task_model(bundle: &DomainBundle, task: &Task) -> Result<DomainModel, String> {
    match (&bundle.domain, &task.location) {
        (Domain::Campus(c), _) => c
            .domain_model(&task.start, &task.goal)
            .map_err(|e| e.to_string()),
        (Domain::Av(av), Some(loc)) => av.model_for(loc).map_err(|e| e.to_string()),
        (Domain::Av(_), None) => Err("an AV task needs a location".into()),
    }
}

fn agent_config(spec: &ExperimentSpec) -> AgentConfig {
    let exploration = spec.exploration.exploration();
    AgentConfig {
        exploration,
        max_steps: spec.max_steps,
        solver: spec.solver.config(),
    }
}

fn report_signal(s: cas_feedback::Signal) -> cas_report::Signal {
    match s {
        cas_feedback::Signal::Approve => cas_report::Signal::Approve,
        cas_feedback::Signal::Disapprove => cas_report::Signal::Disapprove,
        cas_feedback::Signal::Override => cas_report::Signal::Override,
        cas_feedback::Signal::None => cas_report::Signal::None,
    }
}

/// Per CAS state of one episode's plan: 0 = no plan action (not counted), 1 = counted, not
/// level-optimal, 2 = level-optimal. Kept so the visited subsets can be judged at the end of
/// the trial, when the set of visited states is known.
fn verdicts(plan: &Plan, chi: &Competence) -> Vec<u8> {
    (0..plan.n_states())
        .map(|i| {
            let s_bar = StateId::new(i);
            match plan.action(s_bar) {
                None => 0,
                Some((a, l)) if chi.optimal_levels(s_bar, a).contains(l) => 2,
                Some(_) => 1,
            }
        })
        .collect()
}

/// The level-optimal fraction of `subset` from `verdicts` (as `level_optimality`).
fn fraction(verdicts: &[u8], subset: &[bool]) -> (Option<f64>, usize) {
    let (mut n, mut good) = (0usize, 0usize);
    for (&v, &on) in verdicts.iter().zip(subset) {
        if on && v > 0 {
            n += 1;
            good += usize::from(v == 2);
        }
    }
    ((n > 0).then(|| good as f64 / n as f64), n)
}

/// Everything the trials share.
struct Shared<'a> {
    spec: &'a ExperimentSpec,
    bundle: &'a DomainBundle,
    trials_dir: PathBuf,
    competence: CompetenceCache,
    progress: Progress,
    /// Obstacle states, lifted to CAS states.
    obstacles: Vec<bool>,
    /// The log every trial's agent is warm-started from.
    feedback_log: Option<&'a FeedbackLog>,
}

/// What a finished trial reports to the runner.
struct TrialOutcome {
    seconds: f64,
    episode_seconds: f64,
    solve_times: SolveTimes,
}

/// Wall-clock statistics of one kind of solve, in milliseconds (manifest only: timings are
/// never part of the reproducible outputs).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SolveMs {
    /// Number of solves.
    pub count: usize,
    /// Fastest.
    pub min: f64,
    /// Median (the upper one for an even count).
    pub median: f64,
    /// Mean.
    pub mean: f64,
    /// 90th percentile (nearest rank).
    pub p90: f64,
    /// Slowest.
    pub max: f64,
}

impl SolveMs {
    /// The statistics of `seconds`, `None` if there are none.
    pub fn of(seconds: &[f64]) -> Option<SolveMs> {
        if seconds.is_empty() {
            return None;
        }
        let mut ms: Vec<f64> = seconds.iter().map(|s| 1e3 * s).collect();
        ms.sort_by(f64::total_cmp);
        let n = ms.len();
        let rank = |q: f64| ms[((q * n as f64).ceil() as usize).clamp(1, n) - 1];
        Some(SolveMs {
            count: n,
            min: ms[0],
            median: ms[n / 2],
            mean: ms.iter().sum::<f64>() / n as f64,
            p90: rank(0.9),
            max: ms[n - 1],
        })
    }
}

/// The solve timings of a run, by kind (see [`SolveTimes`]).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SolveTimings {
    /// Episode-start solves warm-started from the previous episode: the per-episode re-solve.
    pub warm: Option<SolveMs>,
    /// Episode-start solves without a hint (first episode, new goal).
    pub cold: Option<SolveMs>,
    /// Re-plans after a ⊖ or ⊘.
    pub replan: Option<SolveMs>,
}

impl SolveTimings {
    /// Summarises every solve in `times`.
    pub fn of(times: &SolveTimes) -> SolveTimings {
        SolveTimings {
            warm: SolveMs::of(&times.warm),
            cold: SolveMs::of(&times.cold),
            replan: SolveMs::of(&times.replan),
        }
    }
}

fn lo_row(
    trial: u32,
    episode: u32,
    subset: Subset,
    (f, n): (Option<f64>, usize),
) -> LevelOptimalityRow {
    LevelOptimalityRow {
        trial,
        episode,
        subset,
        fraction: f,
        n_states: n as u64,
    }
}

fn policy_rows(
    bundle: &DomainBundle,
    dm: &DomainModel,
    plan: &Plan,
    trial: u32,
    episode: u32,
    out: &mut Vec<PolicyRow>,
) {
    let levels = bundle.levels();
    let n_levels = levels.len();
    let start_level = bundle.cas.start_level;
    for i in 0..dm.n_states() {
        let s = StateId::new(i);
        let s_bar = StateId::new(i * n_levels + start_level.index());
        let Some((a, l)) = plan.action(s_bar) else {
            continue;
        };
        let cell = bundle.domain.cell_of(s);
        out.push(PolicyRow {
            trial,
            episode,
            state: dm.state_name(s).to_string(),
            row: cell.map(|c| c.0),
            col: cell.map(|c| c.1),
            action: dm.action_name(a).to_string(),
            level: levels.name(l).to_string(),
        });
    }
}

fn episode_rows(
    shared: &Shared<'_>,
    dm: &DomainModel,
    task: &Task,
    log: &EpisodeLog,
    trial: u32,
    episode: u32,
    writer: &mut TrialWriter,
) -> Result<u64, ReportError> {
    let levels = shared.bundle.levels();
    let mut counts = [0u64; 4];
    let mut per_level = vec![0u64; levels.len()];
    let mut perms = 0usize;
    for (k, step) in log.steps.iter().enumerate() {
        per_level[step.level.index()] += 1;
        let row = |level: Level, signal| FeedbackRow {
            trial,
            episode,
            step: k as u64,
            state: dm.state_name(step.state).to_string(),
            action: dm.action_name(step.action).to_string(),
            level: levels.name(level).to_string(),
            signal,
        };
        if let Some((level, granted)) = step.permission {
            perms += 1;
            let signal = if granted {
                cas_report::Signal::Grant
            } else {
                cas_report::Signal::Refuse
            };
            writer.feedback(&row(level, signal))?;
        }
        if let Some(sigma) = step.signal {
            let signal = report_signal(sigma);
            counts[signal.index()] += 1;
            writer.feedback(&row(step.level, signal))?;
        }
        if step.withdrawn {
            writer.feedback(&row(step.level, cas_report::Signal::Withdraw))?;
        }
    }
    // Requests made after execution (the authors' update) are logged at step = steps.
    for req in log.permission_requests.iter().skip(perms) {
        writer.feedback(&FeedbackRow {
            trial,
            episode,
            step: log.steps.len() as u64,
            state: dm.state_name(req.state).to_string(),
            action: dm.action_name(req.action).to_string(),
            level: levels.name(req.level).to_string(),
            signal: if req.granted {
                cas_report::Signal::Grant
            } else {
                cas_report::Signal::Refuse
            },
        })?;
    }
    let row = EpisodeRow {
        trial,
        episode,
        start: task.start.clone(),
        goal: task.goal.clone(),
        expected_cost: log.expected_cost,
        realised_cost: log.realised_cost,
        steps: log.steps.len() as u64,
        truncated: log.truncated,
        signals_approve: counts[cas_report::Signal::Approve.index()],
        signals_disapprove: counts[cas_report::Signal::Disapprove.index()],
        signals_override: counts[cas_report::Signal::Override.index()],
        signals_none: counts[cas_report::Signal::None.index()],
    };
    writer.episode(&row)?;
    for l in levels.iter() {
        writer.actions_per_level(&ActionsPerLevelRow {
            trial,
            episode,
            level: levels.name(l).to_string(),
            count: per_level[l.index()],
        })?;
    }
    Ok(row.feedback_signals())
}

fn run_trial(shared: &Shared<'_>, trial: u32) -> Result<TrialOutcome, RunError> {
    let t0 = Instant::now();
    let spec = shared.spec;
    let bundle = shared.bundle;
    let seeds = TrialSeeds::of(spec.seed, trial);
    let final_dir = shared.trials_dir.join(trial_dir_name(trial));
    let tmp_dir = shared
        .trials_dir
        .join(format!("{}.tmp", trial_dir_name(trial)));
    for dir in [&tmp_dir, &final_dir] {
        if dir.exists() {
            fs::remove_dir_all(dir).map_err(rundir::io(dir))?;
        }
    }
    let mut writer = TrialWriter::create(&tmp_dir, trial)?;
    let base = bundle.base_model();
    let levels = bundle.levels();
    let n_levels = levels.len();
    let task_err = |episode: u32, message: String| RunError::Task {
        trial,
        episode,
        message,
    };
    let mut estimator = bundle
        .estimator(base)
        .map_err(|e| task_err(0, e.to_string()))?;
    let mut kappa0 = bundle.kappa0(base);
    let classes = bundle.kappa.classes(base);
    if let Some(log) = shared.feedback_log {
        warm_start(log, base, levels, &mut kappa0, &classes, &mut *estimator)?;
    }
    let mut agent = Agent::new(kappa0, estimator, agent_config(spec))
        .with_classes(classes)
        .map_err(|e| task_err(0, e.to_string()))?;
    let mut agent_rng = seeds.rng(seeds.agent_stream);
    let mut task_rng = seeds.rng(seeds.task_stream);
    let mut human = SimulatedHuman {
        truth: bundle.truth.clone(),
        rng: seeds.rng(seeds.human_stream),
    };
    let n_cas = base.n_states() * n_levels;
    let all = vec![true; n_cas];
    let mut visited = vec![false; n_cas];
    let mut lo_rows: Vec<[LevelOptimalityRow; 4]> = Vec::new();
    let mut episode_verdicts: Vec<Vec<u8>> = Vec::new();
    let mut policy: Vec<PolicyRow> = Vec::new();
    let mut model: Option<((usize, usize), DomainModel)> = None;
    let mut signals = 0u64;
    let mut episode_seconds = 0.0;
    let mut own_chi = AgentCompetence::default();
    for episode in 0..spec.episodes {
        let task = draw_task(bundle, &spec.task, &mut task_rng);
        if model.as_ref().is_none_or(|(k, _)| *k != task.key) {
            let dm = task_model(bundle, &task).map_err(|m| task_err(episode, m))?;
            model = Some((task.key, dm));
        }
        let dm = &model.as_ref().expect("set above").1;
        let world = World {
            domain: dm,
            levels,
            autonomy_cost: &bundle.levels.autonomy_cost,
            human_cost: &bundle.feedback.human_cost,
            human_transition: &bundle.feedback.human_transition,
            cas_config: &bundle.cas,
        };
        let te = Instant::now();
        let log = agent
            .run_episode(&world, &mut human, &mut agent_rng)
            .map_err(|source| RunError::Agent {
                trial,
                episode,
                source,
            })?;
        let chi = match spec.competence {
            CompetenceSpec::HumanKappa => {
                shared
                    .competence
                    .get(&world, &bundle.truth, &agent.config().solver)
            }
            CompetenceSpec::AgentKappa => own_chi.get(
                &world,
                &bundle.truth,
                &log.plan.kappa,
                &agent.config().solver,
            ),
        }
        .map_err(|m| task_err(episode, format!("competence: {m}")))?;
        mark_visited(&log, n_levels, &mut visited);
        let reachable = reachable_under(&log.plan, &world);
        let obstacle_reachable = both(&reachable, &shared.obstacles);
        lo_rows.push([
            lo_row(
                trial,
                episode,
                Subset::All,
                level_optimality(&log.plan, &chi, &all),
            ),
            lo_row(
                trial,
                episode,
                Subset::Reachable,
                level_optimality(&log.plan, &chi, &reachable),
            ),
            lo_row(
                trial,
                episode,
                Subset::ObstacleAll,
                level_optimality(&log.plan, &chi, &shared.obstacles),
            ),
            lo_row(
                trial,
                episode,
                Subset::ObstacleReachable,
                level_optimality(&log.plan, &chi, &obstacle_reachable),
            ),
        ]);
        episode_verdicts.push(verdicts(&log.plan, &chi));
        if episode == 0 || episode + 1 == spec.episodes {
            policy_rows(bundle, dm, &log.plan, trial, episode, &mut policy);
        }
        signals += episode_rows(shared, dm, &task, &log, trial, episode, &mut writer)?;
        episode_seconds += te.elapsed().as_secs_f64();
        shared
            .progress
            .episode(trial, episode, log.expected_cost, signals);
    }
    // Visited: every state entered at least once in the whole trial (the paper's "during the
    // entire experiment"), judged for every episode's plan.
    let obstacle_visited = both(&visited, &shared.obstacles);
    for (episode, (rows, v)) in lo_rows.iter().zip(&episode_verdicts).enumerate() {
        let episode = episode as u32;
        let [all_row, reach_row, obs_all_row, obs_reach_row] = rows;
        writer.level_optimality(all_row)?;
        writer.level_optimality(&lo_row(
            trial,
            episode,
            Subset::Visited,
            fraction(v, &visited),
        ))?;
        writer.level_optimality(reach_row)?;
        writer.level_optimality(obs_all_row)?;
        writer.level_optimality(&lo_row(
            trial,
            episode,
            Subset::ObstacleVisited,
            fraction(v, &obstacle_visited),
        ))?;
        writer.level_optimality(obs_reach_row)?;
    }
    for row in &policy {
        writer.policy(row)?;
    }
    writer.finish_done(&done_text(spec, trial))?;
    fs::rename(&tmp_dir, &final_dir).map_err(rundir::io(&final_dir))?;
    let seconds = t0.elapsed().as_secs_f64();
    shared.progress.trial(trial, seconds, signals);
    Ok(TrialOutcome {
        seconds,
        episode_seconds,
        solve_times: agent.solve_times().clone(),
    })
}

#[derive(Serialize)]
struct Manifest<'a> {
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
    threads: usize,
    argv: &'a [String],
    status: &'static str,
    started_utc: String,
    finished_utc: Option<String>,
    wall_seconds: Option<f64>,
    trial_wall_seconds: Vec<f64>,
    mean_episode_seconds: Option<f64>,
    /// Per-solve wall times over all trials run, in ms (trials run in parallel, so they include
    /// contention between them).
    #[serde(skip_serializing_if = "Option::is_none")]
    solve_ms: Option<SolveTimings>,
}

/// The `done.json` text of trial `trial` (no times: it is byte-identical for the same spec).
fn done_text(spec: &ExperimentSpec, trial: u32) -> String {
    let done = serde_json::json!({
        "trial": trial,
        "episodes": spec.episodes,
        "seeds": TrialSeeds::of(spec.seed, trial),
    });
    format!("{done:#}\n")
}

/// Whether `trials/trial-K/done.json` exists and is the one this spec's trial K writes.
fn trial_is_done(trials_dir: &Path, spec: &ExperimentSpec, trial: u32) -> bool {
    fs::read_to_string(trials_dir.join(trial_dir_name(trial)).join("done.json"))
        .is_ok_and(|text| text == done_text(spec, trial))
}

pub(crate) fn default_out(name: &str, now: Utc) -> PathBuf {
    let base = Path::new("results").join(name);
    let stamp = now.dir_name();
    let mut dir = base.join(&stamp);
    let mut k = 2;
    while dir.exists() {
        dir = base.join(format!("{stamp}-{k}"));
        k += 1;
    }
    dir
}

/// The text of `config.ron`: the resolved spec with `domain: "inputs/domain"`.
/// Where a run keeps its copy of the warm-start feedback log, relative to the run directory.
pub const FEEDBACK_LOG_INPUT: &str = "inputs/feedback-log.jsonl";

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
struct Prepared {
    spec: ExperimentSpec,
    bundle: DomainBundle,
    /// The warm-start log, checked against the domain, with its verbatim text.
    feedback_log: Option<(FeedbackLog, String)>,
    run_dir: PathBuf,
    started: Utc,
    /// Held while the directory is written.
    _lock: RunLock,
}

/// Resolves the spec, checks the mode against it, and prepares the run directory as the mode
/// says (see [`RunMode`]).
fn prepare_run(loaded: &LoadedSpec, options: &RunOptions) -> Result<Prepared, RunError> {
    let started = Utc::now();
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
        _ => options.threads.unwrap_or_else(rayon::current_num_threads),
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
    let manifest = manifest(loaded, &options, &prepared, 0, "planned");
    write_manifest(&prepared.run_dir, &manifest)?;
    Ok(prepared.spec)
}

fn manifest<'a>(
    loaded: &LoadedSpec,
    options: &'a RunOptions,
    prepared: &'a Prepared,
    threads: usize,
    status: &'static str,
) -> Manifest<'a> {
    let spec = &prepared.spec;
    Manifest {
        schema_version: cas_report::SCHEMA_VERSION,
        experiment: &spec.name,
        spec_version: spec.version,
        spec: match &loaded.origin {
            SpecOrigin::Builtin(n) => format!("bundled:{n}"),
            SpecOrigin::File(p) => p.display().to_string(),
        },
        domain: prepared.bundle.dir.display().to_string(),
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
        threads,
        argv: &options.argv,
        status,
        started_utc: prepared.started.rfc3339(),
        finished_utc: None,
        wall_seconds: None,
        trial_wall_seconds: Vec::new(),
        mean_episode_seconds: None,
        solve_ms: None,
    }
}

fn write_manifest(run_dir: &Path, m: &Manifest<'_>) -> Result<(), RunError> {
    let text = serde_json::to_string_pretty(m).expect("a manifest serialises") + "\n";
    Ok(rundir::write_manifest_text(run_dir, &text)?)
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
            solve_timings: SolveTimings::default(),
            trials_run: Vec::new(),
            trials_skipped: Vec::new(),
        });
    }
    let prepared = prepare_run(loaded, options)?;
    let spec = &prepared.spec;
    let bundle = &prepared.bundle;
    let run_dir = &prepared.run_dir;

    let pool = {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(n) = options.threads {
            b = b.num_threads(n);
        }
        b.build().map_err(|e| RunError::Threads {
            threads: options.threads.unwrap_or(0),
            message: e.to_string(),
        })?
    };
    let threads = pool.current_num_threads();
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
    let mut manifest = manifest(loaded, options, &prepared, threads, "running");
    let manifest_path = run_dir.join("manifest.json");
    if only {
        // Processes of a split run share the directory: the first one (or `cas plan`) writes
        // the manifest, the others leave it alone.
        manifest.status = "partial";
        if !manifest_path.exists() {
            write_manifest(run_dir, &manifest)?;
        }
    } else {
        write_manifest(run_dir, &manifest)?;
    }

    let dm = bundle.base_model();
    let n_levels = bundle.levels().len();
    let shared = Shared {
        spec,
        bundle,
        trials_dir,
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
    let outcomes: Vec<Result<TrialOutcome, RunError>> = pool.install(|| {
        use rayon::prelude::*;
        todo.par_iter().map(|&k| run_trial(&shared, k)).collect()
    });
    shared.progress.finish();
    let mut failures = Vec::new();
    let mut trial_seconds = Vec::new();
    let mut episode_seconds = 0.0;
    let mut solve_times = SolveTimes::default();
    for o in outcomes {
        match o {
            Ok(t) => {
                trial_seconds.push(t.seconds);
                episode_seconds += t.episode_seconds;
                solve_times.extend(&t.solve_times);
            }
            Err(e) => failures.push(e),
        }
    }
    let solve_timings = SolveTimings::of(&solve_times);
    let mean_episode_seconds = episode_seconds
        / (todo.len().saturating_sub(failures.len()).max(1) as f64)
        / f64::from(spec.episodes);
    if !failures.is_empty() {
        if !only {
            manifest.status = "failed";
            manifest.finished_utc = Some(Utc::now().rfc3339());
            manifest.wall_seconds = Some(t0.elapsed().as_secs_f64());
            write_manifest(run_dir, &manifest)?;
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
        let paper = spec.paper.reference(&spec.name);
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
        manifest.status = "complete";
        manifest.finished_utc = Some(Utc::now().rfc3339());
        manifest.wall_seconds = Some(wall_seconds);
        manifest.trial_wall_seconds = trial_seconds.clone();
        manifest.mean_episode_seconds = Some(mean_episode_seconds);
        manifest.solve_ms = Some(solve_timings.clone());
        write_manifest(run_dir, &manifest)?;
    }
    let warm_line = solve_timings.warm.as_ref().map_or_else(String::new, |w| {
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
        solve_timings,
        trials_run: todo,
        trials_skipped: skipped,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solve_statistics_are_order_statistics_in_ms() {
        assert_eq!(SolveMs::of(&[]), None);
        let s = SolveMs::of(&[0.004, 0.001, 0.003, 0.002]).unwrap();
        assert_eq!(s.count, 4);
        assert_eq!((s.min, s.median, s.max), (1.0, 3.0, 4.0));
        assert!((s.mean - 2.5).abs() < 1e-12);
        assert_eq!(s.p90, 4.0);
        let ten: Vec<f64> = (1..=10).map(|k| f64::from(k) / 1e3).collect();
        assert_eq!(SolveMs::of(&ten).unwrap().p90, 9.0);
    }

    #[test]
    fn trial_streams_are_disjoint() {
        let mut seen = std::collections::BTreeSet::new();
        for k in 0..10 {
            let s = TrialSeeds::of(1, k);
            for x in [s.agent_stream, s.human_stream, s.task_stream] {
                assert!(seen.insert(x), "stream {x} used twice");
            }
        }
    }

    #[test]
    fn the_level_table_is_cut_from_the_summary() {
        let text = "# x\n\n### Mean over trials\n\n| a |\n|--|\n| 1 |\n\n### Trial 0\n\n| b |\n";
        assert_eq!(
            level_table(text),
            "### Mean over trials\n\n| a |\n|--|\n| 1 |\n"
        );
    }

    #[test]
    fn verdict_fractions_equal_level_optimality() {
        let bundle = DomainBundle::bundled_campus().unwrap();
        let dm = bundle.base_model();
        let world = World {
            domain: dm,
            levels: bundle.levels(),
            autonomy_cost: &bundle.levels.autonomy_cost,
            human_cost: &bundle.feedback.human_cost,
            human_transition: &bundle.feedback.human_transition,
            cas_config: &bundle.cas,
        };
        let spec = LoadedSpec::resolve("campus-single").unwrap().spec;
        let cfg = agent_config(&spec);
        let chi = Competence::compute(&world, &bundle.truth, &cfg.solver).unwrap();
        let mut agent = Agent::new(bundle.kappa0(dm), bundle.estimator(dm).unwrap(), cfg);
        let mut human = SimulatedHuman {
            truth: bundle.truth.clone(),
            rng: TrialSeeds::of(3, 0).rng(1),
        };
        let log = agent
            .run_episode(&world, &mut human, &mut TrialSeeds::of(3, 0).rng(0))
            .unwrap();
        let v = verdicts(&log.plan, &chi);
        let reach = reachable_under(&log.plan, &world);
        for subset in [vec![true; v.len()], reach] {
            assert_eq!(
                fraction(&v, &subset),
                level_optimality(&log.plan, &chi, &subset)
            );
        }
    }
}
