//! Experiment specifications: `domains/experiments/*.ron`.
//!
//! A spec names the domain directory (relative to the spec file), the task distribution, the
//! budget (trials × episodes, the step cap), the exploration rule, the solver, the `--quick`
//! budget and the paper reference to compare with. Parsing goes through
//! [`cas_domain::SourceFile`] with `deny_unknown_fields`, so errors read `file:line:col`.
//! The three bundled specs are compiled into the crate ([`builtin`]).

use std::path::{Path, PathBuf};

use cas_domain::{FileError, SourceFile};
use cas_report::PaperReference;
use cas_solver::{Method, SolverConfig};
use serde::{Deserialize, Serialize};

use crate::bundle::{BundleError, DomainBundle};
pub use crate::domain::TaskSpec;

/// The bundled specs: (name, text), in documentation order.
pub const BUILTIN: [(&str, &str); 5] = [
    (
        "campus-single",
        include_str!("../../../domains/experiments/campus-single.ron"),
    ),
    (
        "campus-random",
        include_str!("../../../domains/experiments/campus-random.ron"),
    ),
    (
        "av-passing",
        include_str!("../../../domains/experiments/av-passing.ron"),
    ),
    (
        "campus-sweep",
        include_str!("../../../domains/experiments/campus-sweep.ron"),
    ),
    (
        "av-sweep",
        include_str!("../../../domains/experiments/av-sweep.ron"),
    ),
];

/// At most this many trials: each writes a directory of five files and a line of the manifest,
/// and the runner lists them before the first one starts.
pub const MAX_TRIALS: u32 = 100_000;
/// At most this many episodes per trial: a trial keeps one level-optimality verdict per CAS
/// state and episode until it ends (see [`crate::limits::memory_estimate`]).
pub const MAX_EPISODES: u32 = 1_000_000;
/// At most this many steps per episode: an episode's log keeps every step.
pub const MAX_STEPS: u32 = 1_000_000;
/// At most this many (trial, episode) pairs: aggregation reads every row of every trial
/// into memory (about 200 bytes per pair).
pub const MAX_TRIAL_EPISODES: u64 = 10_000_000;

/// The bundled specs' names, comma-separated in documentation order: the one list every help
/// text and error names them from.
pub fn builtin_names() -> String {
    BUILTIN.map(|b| b.0).join(", ")
}

/// The bundled spec called `name`, if there is one.
pub fn builtin(name: &str) -> Option<&'static str> {
    BUILTIN.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// An experiment specification.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentSpec {
    /// The experiment's name (the run directory's parent: `results/<name>/`).
    pub name: String,
    /// The spec's own revision, recorded in the manifest; bump it when a number changes.
    pub version: u32,
    /// The domain directory, relative to the spec file.
    pub domain: String,
    /// The κ₀ rules file inside the domain directory (default `kappa.ron`). Campus ships two:
    /// `kappa.ron`, the paper's κ₀, and `kappa-authors.ron`, the authors' code's.
    #[serde(default = "default_kappa")]
    pub kappa: String,
    /// When set, replaces the simulated human's ε from `human.ron` (in [0, 1]).
    #[serde(default)]
    pub human_epsilon: Option<f64>,
    /// When set, replaces `human.ron`'s `withdraws`: whether the simulated human withdraws a
    /// level outside κᴴ after stopping the agent there.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub human_withdraws: Option<bool>,
    /// How each episode's task is chosen.
    pub task: TaskSpec,
    /// The base seed; trial K uses streams derived from it and K (see `docs/experiments.md`).
    pub seed: u64,
    /// Trials (independent learners).
    pub trials: u32,
    /// Episodes per trial.
    pub episodes: u32,
    /// The step cap of one episode (a truncated episode is flagged in `episodes.csv`).
    pub max_steps: u32,
    /// How κ is widened (required: every choice is written out in the spec).
    pub exploration: ExplorationSpec,
    /// The solver used for every plan and for the competence χ.
    pub solver: SolverSpec,
    /// Which κ the competence χ's values follow after the first step (default `AgentKappa`,
    /// Definition 4.3's competence of the CAS as it is; `HumanKappa`: under κᴴ).
    #[serde(default)]
    pub competence: CompetenceSpec,
    /// The `--quick` budget (CI, smoke tests).
    pub quick: QuickSpec,
    /// Which of the paper's reported numbers `summary.md` prints beside the run's.
    pub paper: PaperSpec,
    /// A feedback log (JSON lines, `docs/operator.md`) that every trial's agent learns from
    /// before its first episode: its signals into λ̂, its grants into κ₀. Relative to the spec
    /// file (a bundled spec: to the working directory); a run copies it into `inputs/`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub feedback_log: Option<String>,
    /// A parameter sweep: when not empty, the spec is not run as it is but once per variant,
    /// each its own run directory `OUT/<variant>/` (see [`ExperimentSpec::variant`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sweep: Vec<SweepVariant>,
}

fn default_kappa() -> String {
    "kappa.ron".to_string()
}

/// One run of a parameter sweep: a name and the settings it changes in the base spec.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepVariant {
    /// The variant's name: its run directory, and the suffix of its experiment name.
    pub name: String,
    /// The changes, applied in order to the base spec (an empty list runs the base spec).
    pub set: Vec<Setting>,
}

/// One change a sweep variant makes to the base spec.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Setting {
    /// Another κ₀ rules file of the domain directory (`kappa`).
    Kappa(String),
    /// The simulated human's ε (`human_epsilon`), in [0, 1].
    HumanEpsilon(f64),
    /// Whether the simulated human withdraws levels outside κᴴ (`human_withdraws`).
    HumanWithdraws(bool),
    /// Another exploration rule (`exploration`).
    Exploration(ExplorationSpec),
    /// The Boltzmann temperature of a `Gated` exploration, > 0.
    Temperature(f64),
    /// The persistence of an `Authors` exploration, in [0, 1].
    Persistence(f64),
    /// The base seed (`seed`).
    Seed(u64),
    /// Which κ the competence χ follows (`competence`).
    Competence(CompetenceSpec),
}

impl Setting {
    fn name(&self) -> &'static str {
        match self {
            Setting::Kappa(_) => "Kappa",
            Setting::HumanEpsilon(_) => "HumanEpsilon",
            Setting::HumanWithdraws(_) => "HumanWithdraws",
            Setting::Exploration(_) => "Exploration",
            Setting::Temperature(_) => "Temperature",
            Setting::Persistence(_) => "Persistence",
            Setting::Seed(_) => "Seed",
            Setting::Competence(_) => "Competence",
        }
    }
}

/// The exploration rule (mirrors `cas_agent::Exploration`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum ExplorationSpec {
    /// The paper's gated exploration (Boltzmann over the adjacent levels' Q-values, then the
    /// human's permission). Both fields are required: `Gated(temperature: 1.0, scope:
    /// Stationary)`.
    Gated {
        /// The Boltzmann temperature, > 0 (1 is the paper's plain softmax of −q).
        temperature: f64,
        /// Which adjacent levels are candidates.
        scope: GatedScopeSpec,
    },
    /// The authors' κ update (pycas-campus.md §6).
    Authors {
        /// The probability of keeping a pair's level set unchanged, in [0, 1].
        persistence: f64,
        /// λ̂(supervised) needed before asking for the top level, in [0, 1].
        enter_top_threshold: f64,
        /// λ̂(verified) below which the bottom level is asked for, in [0, 1].
        enter_bottom_threshold: f64,
        /// Whether the top and bottom levels, once entered, are never left.
        absorbing_ends: bool,
        /// Whether the descending potential accumulates over episodes.
        accumulate_potential: bool,
    },
    /// κ never changes.
    Off,
}

impl ExplorationSpec {
    /// The agent's exploration rule this spec describes (the authors' update values a
    /// disallowed level as if it were allowed, as the paper does).
    pub fn exploration(&self) -> cas_agent::Exploration {
        use cas_agent::{AuthorsKappaUpdate, DisallowedQ, Exploration, GatedScope};
        match self {
            ExplorationSpec::Gated { temperature, scope } => Exploration::Gated {
                temperature: *temperature,
                scope: match scope {
                    GatedScopeSpec::Stationary => GatedScope::Stationary,
                    GatedScopeSpec::NewLevels => GatedScope::NewLevels,
                    GatedScopeSpec::AllAdjacent => GatedScope::AllAdjacent,
                },
            },
            ExplorationSpec::Authors {
                persistence,
                enter_top_threshold,
                enter_bottom_threshold,
                absorbing_ends,
                accumulate_potential,
            } => Exploration::Authors(AuthorsKappaUpdate {
                persistence: *persistence,
                enter_top_threshold: *enter_top_threshold,
                enter_bottom_threshold: *enter_bottom_threshold,
                absorbing_ends: *absorbing_ends,
                accumulate_potential: *accumulate_potential,
                disallowed_q: DisallowedQ::AsIfAllowed,
            }),
            ExplorationSpec::Off => Exploration::Off,
        }
    }
}

/// `cas_agent::GatedScope`, as a RON enum.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum GatedScopeSpec {
    /// The paper's rule: every adjacent level, allowed ones tried without asking while a
    /// signal there could still change the best level (λ-stationarity, Definition 4.4),
    /// disallowed ones through the human's gate until answered.
    Stationary,
    /// Only adjacent levels outside κ(s, a) that the human has not refused in the trial; the
    /// planner chooses among allowed levels. Exploration stops once every adjacent level of
    /// every planned (s, a) was granted or refused.
    NewLevels,
    /// Every adjacent level, allowed or not, at every step; refusals last one episode.
    AllAdjacent,
}

/// `cas_agent::metrics::CompetenceBasis`, as a RON enum.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum CompetenceSpec {
    /// The agent's κ at the episode start, with λ = λᴴ.
    #[default]
    AgentKappa,
    /// κᴴ, with λ = λᴴ: the same χ for every trial and episode of a task.
    HumanKappa,
}

/// The solver settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// The method.
    pub method: MethodSpec,
    /// The requested precision, > 0.
    pub precision: f64,
}

/// `cas_solver::Method`, as a RON enum.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[allow(missing_docs)]
pub enum MethodSpec {
    IntervalIteration,
    ValueIteration,
    GaussSeidel,
    PolicyIteration,
}

impl MethodSpec {
    /// The solver's method.
    pub fn method(self) -> Method {
        match self {
            MethodSpec::IntervalIteration => Method::IntervalIteration,
            MethodSpec::ValueIteration => Method::ValueIteration,
            MethodSpec::GaussSeidel => Method::GaussSeidel,
            MethodSpec::PolicyIteration => Method::PolicyIteration,
        }
    }
}

impl SolverSpec {
    /// The solver configuration (defaults for everything the spec does not set).
    pub fn config(&self) -> SolverConfig {
        SolverConfig::new(self.method.method(), self.precision)
    }
}

/// The `--quick` budget.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuickSpec {
    /// Trials.
    pub trials: u32,
    /// Episodes per trial.
    pub episodes: u32,
}

/// The paper reference `summary.md` compares with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PaperSpec {
    /// Figure 2a, Figure 3, Table 1.
    CampusSingle,
    /// Figure 2b.
    CampusRandom,
    /// Figure 2c, Figure 4.
    AvPassing,
    /// No published numbers.
    None,
}

impl PaperSpec {
    /// The reference values, titled with `experiment`.
    pub fn reference(self, experiment: &str) -> PaperReference {
        let mut r = match self {
            PaperSpec::CampusSingle => PaperReference::campus_single(),
            PaperSpec::CampusRandom => PaperReference::campus_random(),
            PaperSpec::AvPassing => PaperReference::av_passing(),
            PaperSpec::None => PaperReference::none(experiment),
        };
        r.experiment = experiment.to_string();
        r
    }
}

/// Where a spec came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SpecOrigin {
    /// A bundled spec; its domain is the bundled domain of the same directory name.
    Builtin(String),
    /// A file on disk; its domain directory is resolved relative to the file.
    File(PathBuf),
}

/// A spec with its origin and verbatim text.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedSpec {
    /// The parsed and validated spec.
    pub spec: ExperimentSpec,
    /// Where it came from.
    pub origin: SpecOrigin,
    /// The verbatim text (copied to `inputs/`).
    pub text: String,
}

/// Why a spec could not be loaded or used.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    /// Not a bundled name and not a readable file: the name, the read error, and the bundled
    /// name or sibling file it is probably a misspelling of.
    #[error(
        "`{0}` is neither a bundled experiment ({known}) nor a readable spec file: {1}{mean}",
        known = builtin_names(),
        mean = crate::suggest::did_you_mean(.2.as_deref())
    )]
    Unknown(String, String, Option<String>),
    /// Syntax, schema or semantic problems in the spec, each located.
    #[error("{}", .0.iter().map(ToString::to_string).collect::<Vec<_>>().join("\n"))]
    Invalid(Vec<FileError>),
    /// The domain directory could not be loaded.
    #[error(transparent)]
    Domain(#[from] BundleError),
    /// A sweep variant that the spec does not have (the message lists those it has).
    #[error("{0}")]
    NoVariant(String),
    /// The domain directory the spec names is not bundled (for a bundled spec).
    #[error("bundled spec `{spec}` names domain `{domain}`, which is not bundled")]
    NotBundled {
        /// The spec's name.
        spec: String,
        /// Its `domain`.
        domain: String,
    },
}

impl LoadedSpec {
    /// A bundled spec by name, or a spec file by path (a name that is also an existing path is
    /// taken as the bundled spec only if it contains no `/` and no `.ron`).
    ///
    /// # Errors
    /// [`SpecError::Unknown`] for neither; [`SpecError::Invalid`] for a malformed spec.
    pub fn resolve(name_or_path: &str) -> Result<LoadedSpec, SpecError> {
        let looks_like_path = name_or_path.contains('/') || name_or_path.ends_with(".ron");
        if !looks_like_path && let Some(text) = builtin(name_or_path) {
            let src = SourceFile::new(
                format!("domains/experiments/{name_or_path}.ron (bundled)"),
                text,
            );
            return LoadedSpec::parse(&src, SpecOrigin::Builtin(name_or_path.to_string()));
        }
        let path = Path::new(name_or_path);
        let text = std::fs::read_to_string(path).map_err(|e| {
            let bundled = |name: &str| match builtin(name) {
                Some(_) => Some(name.to_string()),
                None => crate::suggest::closest(name, BUILTIN.map(|b| b.0)).map(str::to_string),
            };
            // A path: a sibling file, else the bundled spec its stem names (`campus-single.ron`
            // in a directory without it); a name: a bundled one.
            let suggestion = if looks_like_path {
                crate::suggest::closest_sibling(path, |p| p.is_file() || p.is_dir())
                    .map(|p| p.display().to_string())
                    .or_else(|| bundled(path.file_stem()?.to_str()?))
            } else {
                bundled(name_or_path)
            };
            SpecError::Unknown(name_or_path.to_string(), e.to_string(), suggestion)
        })?;
        let src = SourceFile::new(path.display().to_string(), text);
        LoadedSpec::parse(&src, SpecOrigin::File(path.to_path_buf()))
    }

    /// Parses and validates `src`.
    ///
    /// # Errors
    /// [`SpecError::Invalid`], every problem located.
    pub fn parse(src: &SourceFile, origin: SpecOrigin) -> Result<LoadedSpec, SpecError> {
        let spec: ExperimentSpec = src.parse_all().map_err(SpecError::Invalid)?;
        let problems = spec.problems(src);
        if !problems.is_empty() {
            return Err(SpecError::Invalid(problems));
        }
        Ok(LoadedSpec {
            spec,
            origin,
            text: src.text().to_string(),
        })
    }

    /// The domain directory on disk (`None` for a bundled spec).
    pub fn domain_dir(&self) -> Option<PathBuf> {
        match &self.origin {
            SpecOrigin::Builtin(_) => None,
            SpecOrigin::File(path) => {
                let base = path.parent().unwrap_or(Path::new("."));
                Some(base.join(&self.spec.domain))
            }
        }
    }

    /// Loads the spec's domain: the bundled files for a bundled spec, the directory for a file.
    ///
    /// # Errors
    /// [`SpecError::Domain`] with every problem of the directory, or a task that does not fit
    /// the domain ([`SpecError::Invalid`]).
    pub fn load_domain(&self) -> Result<DomainBundle, SpecError> {
        self.load_domain_for(&self.spec)
    }

    /// Loads the domain as `spec` (this spec resolved: a sweep variant, command-line
    /// overrides) says: its κ₀ file, its human ε, its task checked against the domain.
    ///
    /// # Errors
    /// As [`LoadedSpec::load_domain`].
    pub fn load_domain_for(&self, spec: &ExperimentSpec) -> Result<DomainBundle, SpecError> {
        let mut bundle = match self.domain_dir() {
            Some(dir) => DomainBundle::load_dir_with(dir, &spec.kappa)?,
            None => {
                let last = Path::new(&spec.domain)
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default();
                match last.as_str() {
                    name if crate::bundle::BUNDLED_DOMAINS.contains(&name) => {
                        DomainBundle::bundled(name, &spec.kappa)?
                    }
                    _ => {
                        return Err(SpecError::NotBundled {
                            spec: spec.name.clone(),
                            domain: spec.domain.clone(),
                        });
                    }
                }
            }
        };
        let src = SourceFile::new(self.source_name(), self.text.clone());
        if let Some(eps) = spec.human_epsilon {
            bundle.truth = bundle.truth.with_epsilon(eps).map_err(|e| {
                SpecError::Invalid(vec![src.error_at("human_epsilon", 0, e.to_string())])
            })?;
        }
        if let Some(withdraws) = spec.human_withdraws {
            bundle.truth = bundle.truth.with_withdrawals(withdraws);
        }
        spec.check_task(&bundle, &src)
            .map_err(|e| SpecError::Invalid(vec![e]))?;
        Ok(bundle)
    }

    /// The loaded spec of sweep variant `name` (same origin and text, the variant's spec).
    ///
    /// # Errors
    /// [`SpecError::NoVariant`] for a variant the spec does not have.
    pub fn variant(&self, name: &str) -> Result<LoadedSpec, SpecError> {
        let spec = self.spec.variant(name).map_err(SpecError::NoVariant)?;
        Ok(LoadedSpec {
            spec,
            origin: self.origin.clone(),
            text: self.text.clone(),
        })
    }

    /// Where `spec`'s `feedback_log` is on disk: relative to the spec file, or to the working
    /// directory for a bundled spec; `None` without a log.
    pub fn feedback_log_path(&self, spec: &ExperimentSpec) -> Option<PathBuf> {
        let log = Path::new(spec.feedback_log.as_deref()?);
        Some(match &self.origin {
            SpecOrigin::File(path) if log.is_relative() => {
                path.parent().unwrap_or(Path::new(".")).join(log)
            }
            _ => log.to_path_buf(),
        })
    }

    /// The name errors about the spec are reported under.
    pub fn source_name(&self) -> String {
        match &self.origin {
            SpecOrigin::Builtin(n) => format!("domains/experiments/{n}.ron (bundled)"),
            SpecOrigin::File(p) => p.display().to_string(),
        }
    }
}

impl ExperimentSpec {
    /// Every semantic problem, located in `src`.
    fn problems(&self, src: &SourceFile) -> Vec<FileError> {
        let mut out = Vec::new();
        let mut check = |ok: bool, needle: &str, message: String| {
            if !ok {
                out.push(src.error_at(needle, 0, message));
            }
        };
        check(
            is_dir_name(&self.name),
            "name",
            format!(
                "name `{}` must be non-empty and use only letters, digits, `-` and `_` (it \
                 names a directory)",
                self.name
            ),
        );
        check(
            !self.domain.is_empty(),
            "domain",
            "domain must name a directory".into(),
        );
        for (field, value, max) in [
            ("trials", self.trials, MAX_TRIALS),
            ("episodes", self.episodes, MAX_EPISODES),
            ("max_steps", self.max_steps, MAX_STEPS),
        ] {
            check(value >= 1, field, format!("{field} must be at least 1"));
            check(
                value <= max,
                field,
                format!("{field} is {value}, more than the limit of {max}"),
            );
        }
        check(
            self.quick.trials >= 1 && self.quick.episodes >= 1,
            "quick",
            "quick: trials and episodes must be at least 1".into(),
        );
        check(
            self.quick.trials <= MAX_TRIALS && self.quick.episodes <= MAX_EPISODES,
            "quick",
            format!("quick: at most {MAX_TRIALS} trials and {MAX_EPISODES} episodes"),
        );
        let cells = u64::from(self.trials) * u64::from(self.episodes);
        check(
            cells <= MAX_TRIAL_EPISODES,
            "episodes",
            format!(
                "{} trials × {} episodes is {cells} trial-episodes, more than the limit of \
                 {MAX_TRIAL_EPISODES} (aggregation holds every one in memory)",
                self.trials, self.episodes
            ),
        );
        check(
            self.solver.precision.is_finite() && self.solver.precision > 0.0,
            "precision",
            format!(
                "solver precision must be finite and positive, got {}",
                self.solver.precision
            ),
        );
        match &self.exploration {
            ExplorationSpec::Gated { temperature, .. } => check(
                temperature.is_finite() && *temperature > 0.0,
                "temperature",
                format!("temperature must be finite and positive, got {temperature}"),
            ),
            ExplorationSpec::Authors {
                persistence,
                enter_top_threshold,
                enter_bottom_threshold,
                ..
            } => {
                for (name, v) in [
                    ("persistence", persistence),
                    ("enter_top_threshold", enter_top_threshold),
                    ("enter_bottom_threshold", enter_bottom_threshold),
                ] {
                    check(
                        (0.0..=1.0).contains(v),
                        name,
                        format!("{name} must be in [0, 1], got {v}"),
                    );
                }
            }
            ExplorationSpec::Off => {}
        }
        if let TaskSpec::Fixed { start, goal } = &self.task {
            check(
                start != goal,
                "task",
                format!("task: start and goal are both `{start}`"),
            );
        }
        check(
            is_plain_ron_file(&self.kappa),
            "kappa",
            format!(
                "kappa `{}` must be the name of a .ron file in the domain directory (no path)",
                self.kappa
            ),
        );
        if let Some(eps) = self.human_epsilon {
            check(
                (0.0..=1.0).contains(&eps),
                "human_epsilon",
                format!("human_epsilon must be in [0, 1], got {eps}"),
            );
        }
        out.extend(self.sweep_problems(src));
        out
    }

    /// The problems of the `sweep` list: names, duplicates, settings that do not fit.
    fn sweep_problems(&self, src: &SourceFile) -> Vec<FileError> {
        let mut out = Vec::new();
        if self.sweep.is_empty() {
            // Also what ends the recursion: derived specs have no sweep.
            return out;
        }
        let mut seen = std::collections::BTreeSet::new();
        // Positions come from the base text, so derived specs are checked against an empty
        // source, and only problems the base does not have already are reported.
        let scratch = SourceFile::new(src.name(), String::new());
        let base_problems: std::collections::BTreeSet<String> = match self.apply(&[]) {
            Ok(base) => base
                .problems(&scratch)
                .into_iter()
                .map(|p| p.message)
                .collect(),
            Err(_) => Default::default(),
        };
        for (i, v) in self.sweep.iter().enumerate() {
            let needle = format!("\"{}\"", v.name);
            let at = |message: String| {
                let e = src.error_at(&needle, 0, message);
                if e.line == 0 {
                    src.error_at("sweep", 0, e.message)
                } else {
                    e
                }
            };
            if !is_dir_name(&v.name) {
                out.push(at(format!(
                    "sweep variant {}: name `{}` must be non-empty and use only letters, \
                     digits, `-` and `_` (it names a directory)",
                    i + 1,
                    v.name
                )));
            }
            if !seen.insert(v.name.as_str()) {
                out.push(src.error_at(
                    &needle,
                    1,
                    format!("sweep variant `{}` is named twice", v.name),
                ));
            }
            match self.apply(&v.set) {
                Err(message) => out.push(at(format!("sweep variant `{}`: {message}", v.name))),
                Ok(derived) => {
                    for p in derived.problems(&scratch) {
                        if !base_problems.contains(&p.message) {
                            out.push(at(format!("sweep variant `{}`: {}", v.name, p.message)));
                        }
                    }
                }
            }
        }
        out
    }

    /// The base spec with `settings` applied (the sweep itself is dropped).
    fn apply(&self, settings: &[Setting]) -> Result<ExperimentSpec, String> {
        let mut s = self.clone();
        s.sweep.clear();
        for setting in settings {
            match (setting, &mut s.exploration) {
                (Setting::Kappa(k), _) => s.kappa = k.clone(),
                (Setting::HumanEpsilon(e), _) => s.human_epsilon = Some(*e),
                (Setting::HumanWithdraws(w), _) => s.human_withdraws = Some(*w),
                (Setting::Exploration(e), _) => s.exploration = e.clone(),
                (Setting::Seed(seed), _) => s.seed = *seed,
                (Setting::Competence(c), _) => s.competence = *c,
                (Setting::Temperature(t), ExplorationSpec::Gated { temperature, .. }) => {
                    *temperature = *t;
                }
                (Setting::Persistence(p), ExplorationSpec::Authors { persistence, .. }) => {
                    *persistence = *p;
                }
                (other, exploration) => {
                    return Err(format!(
                        "{} does not apply to the exploration {} (Temperature needs Gated, \
                         Persistence needs Authors; set Exploration first)",
                        other.name(),
                        exploration_name(exploration)
                    ));
                }
            }
        }
        Ok(s)
    }

    /// The names of the sweep's variants, in spec order (empty for a plain spec).
    pub fn variant_names(&self) -> Vec<&str> {
        self.sweep.iter().map(|v| v.name.as_str()).collect()
    }

    /// The spec of sweep variant `name`: the base with the variant's settings applied, no
    /// sweep, and the name `<base>-<variant>`.
    ///
    /// # Errors
    /// A variant that does not exist (the message lists those that do), or settings that do not
    /// fit (already refused when the spec was loaded).
    pub fn variant(&self, name: &str) -> Result<ExperimentSpec, String> {
        let v = self.sweep.iter().find(|v| v.name == name).ok_or_else(|| {
            if self.sweep.is_empty() {
                format!(
                    "experiment `{}` has no sweep, so no variant `{name}`",
                    self.name
                )
            } else {
                format!(
                    "experiment `{}` has no sweep variant `{name}` (it has: {})",
                    self.name,
                    self.variant_names().join(", ")
                )
            }
        })?;
        let mut s = self.apply(&v.set)?;
        s.name = format!("{}-{}", self.name, v.name);
        Ok(s)
    }

    /// Whether the task fits the domain (kind, room and location names).
    fn check_task(&self, bundle: &DomainBundle, src: &SourceFile) -> Result<(), FileError> {
        let at = |message: String| src.error_at("task", 0, message);
        let domain = &bundle.domain;
        if !domain.tasks().contains(&self.task.name()) {
            let kinds: Vec<String> = crate::domain::KINDS
                .iter()
                .map(|k| format!("{}: {}", k.name, k.tasks.join(", ")))
                .collect();
            return Err(at(format!(
                "task {} does not fit the {} domain ({})",
                self.task.name(),
                domain.kind(),
                kinds.join("; ")
            )));
        }
        domain
            .check_task(&self.task)
            .map_err(|e| at(format!("task: {e}")))
    }

    /// The spec with the `--quick` budget and explicit overrides applied.
    pub fn resolved(
        &self,
        quick: bool,
        seed: Option<u64>,
        trials: Option<u32>,
        episodes: Option<u32>,
    ) -> ExperimentSpec {
        let mut s = self.clone();
        if quick {
            s.trials = s.quick.trials;
            s.episodes = s.quick.episodes;
        }
        if let Some(seed) = seed {
            s.seed = seed;
        }
        if let Some(t) = trials {
            s.trials = t;
        }
        if let Some(e) = episodes {
            s.episodes = e;
        }
        s
    }

    /// The problems of a spec after command-line overrides, as plain messages (the overrides
    /// have no place in the spec's text).
    pub fn override_problems(&self) -> Vec<String> {
        self.problems(&SourceFile::new("command line", String::new()))
            .into_iter()
            .map(|e| e.message)
            .collect()
    }

    /// The spec as pretty RON (every field written out).
    pub fn to_ron(&self) -> String {
        let cfg = ron::ser::PrettyConfig::new()
            .depth_limit(4)
            .struct_names(false);
        let mut s = ron::ser::to_string_pretty(self, cfg).expect("a spec always serialises");
        s.push('\n');
        s
    }
}

fn is_dir_name(name: &str) -> bool {
    !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

fn is_plain_ron_file(name: &str) -> bool {
    name.len() > ".ron".len()
        && name.ends_with(".ron")
        && !name.starts_with('.')
        && !name.contains(['/', '\\'])
}

fn exploration_name(e: &ExplorationSpec) -> &'static str {
    match e {
        ExplorationSpec::Gated { .. } => "Gated",
        ExplorationSpec::Authors { .. } => "Authors",
        ExplorationSpec::Off => "Off",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_spec_parses_validates_and_round_trips() {
        for (name, text) in BUILTIN {
            let loaded = LoadedSpec::resolve(name).unwrap();
            assert_eq!(loaded.spec.name, name);
            assert_eq!(loaded.text, text);
            let again: ExperimentSpec = ron::from_str(&loaded.spec.to_ron()).unwrap();
            assert_eq!(again, loaded.spec);
            loaded.load_domain().unwrap();
        }
    }

    #[test]
    fn overrides_apply_after_quick() {
        let s = LoadedSpec::resolve("campus-single").unwrap().spec;
        let q = s.resolved(true, Some(7), None, Some(3));
        assert_eq!(
            (q.trials, q.episodes, q.seed),
            (s.quick.trials, 3, 7),
            "quick trials, explicit episodes and seed"
        );
        assert_eq!(s.resolved(false, None, None, None), s);
    }

    #[test]
    fn bad_specs_are_located() {
        let text = builtin("campus-single").unwrap();
        let err = |t: String| match LoadedSpec::parse(
            &SourceFile::new("x.ron", t),
            SpecOrigin::File("x.ron".into()),
        ) {
            Err(SpecError::Invalid(es)) => es
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join("\n"),
            other => panic!("{other:?}"),
        };
        let typo = err(text.replace("episodes:", "epsiodes:"));
        assert!(typo.starts_with("x.ron:"), "{typo}");
        assert!(typo.contains("epsiodes"), "{typo}");
        let zero = err(text.replace("trials: 10", "trials: 0"));
        assert!(zero.contains("trials must be at least 1"), "{zero}");
        assert!(zero.starts_with("x.ron:"), "{zero}");
    }

    /// `trials: 10^9` allocated gigabytes before the first trial (issue 16): every count that
    /// sizes the run is bounded, and refused at its field.
    #[test]
    fn budgets_beyond_the_limits_are_refused() {
        let text = builtin("campus-single").unwrap();
        let err = |t: String| match LoadedSpec::parse(
            &SourceFile::new("x.ron", t),
            SpecOrigin::File("x.ron".into()),
        ) {
            Err(SpecError::Invalid(es)) => es
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join("\n"),
            other => panic!("{other:?}"),
        };
        assert_eq!(
            err(text.replace("trials: 10,", "trials: 1000000000,")),
            "x.ron:16:5: trials is 1000000000, more than the limit of 100000
x.ron:19:5: 1000000000 trials × 151 episodes is 151000000000 trial-episodes, more than the \
             limit of 10000000 (aggregation holds every one in memory)"
        );
        assert_eq!(
            err(text.replace("episodes: 151,", "episodes: 4000000000,")),
            "x.ron:19:5: episodes is 4000000000, more than the limit of 1000000
x.ron:19:5: 10 trials × 4000000000 episodes is 40000000000 trial-episodes, more than the \
             limit of 10000000 (aggregation holds every one in memory)"
        );
        assert_eq!(
            err(text.replace("max_steps: 2000,", "max_steps: 2000000,")),
            "x.ron:21:5: max_steps is 2000000, more than the limit of 1000000"
        );
        assert_eq!(
            err(text.replace("quick: (trials: 2,", "quick: (trials: 200000,")),
            "x.ron:33:5: quick: at most 100000 trials and 1000000 episodes"
        );
    }

    #[test]
    fn the_gated_scope_is_required_and_every_scope_parses() {
        let text = builtin("campus-single").unwrap();
        let parse = |t: String| {
            LoadedSpec::parse(
                &SourceFile::new("x.ron", t),
                SpecOrigin::File("x.ron".into()),
            )
        };
        let new = "Gated(temperature: 1.0, scope: Stationary)";
        assert!(text.contains(new));
        assert_eq!(
            parse(text.to_string()).unwrap().spec.exploration,
            ExplorationSpec::Gated {
                temperature: 1.0,
                scope: GatedScopeSpec::Stationary
            }
        );
        let newlevels = parse(text.replace(new, "Gated(temperature: 1.0, scope: NewLevels)"));
        assert_eq!(
            newlevels.unwrap().spec.exploration,
            ExplorationSpec::Gated {
                temperature: 1.0,
                scope: GatedScopeSpec::NewLevels
            }
        );
        let all = parse(text.replace(new, "Gated(temperature: 0.5, scope: AllAdjacent)"));
        assert_eq!(
            all.unwrap().spec.exploration,
            ExplorationSpec::Gated {
                temperature: 0.5,
                scope: GatedScopeSpec::AllAdjacent
            }
        );
        let Err(SpecError::Invalid(es)) = parse(text.replace(new, "Gated(temperature: 1.0)"))
        else {
            panic!("a Gated without scope was accepted");
        };
        let msg = es[0].to_string();
        assert!(msg.contains("scope"), "{msg}");
    }

    #[test]
    fn a_task_for_the_wrong_domain_is_refused() {
        let text = builtin("campus-single")
            .unwrap()
            .replace("Fixed(start: \"d\", goal: \"s\")", "RandomLocation");
        assert!(text.contains("RandomLocation"));
        let loaded = LoadedSpec::parse(
            &SourceFile::new("x.ron", text),
            SpecOrigin::Builtin("campus-single".into()),
        )
        .unwrap();
        let e = loaded.load_domain().unwrap_err().to_string();
        assert!(e.contains("does not fit the campus domain"), "{e}");
    }
}
