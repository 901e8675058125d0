//! The experiment spec itself ([`ExperimentSpec`]): its fields, its validation (every problem
//! located in the spec's text), sweep variants and command-line overrides.

use cas_domain::{FileError, SourceFile};
use serde::{Deserialize, Serialize};

use super::settings::{
    CompetenceSpec, ExplorationSpec, PaperSpec, QuickSpec, Setting, SolverSpec, SweepVariant,
};
use crate::bundle::DomainBundle;
use crate::domain::TaskSpec;

/// At most this many trials: each writes a directory of five files and a line of the manifest,
/// and the runner lists them before the first one starts.
pub const MAX_TRIALS: u32 = 100_000;
/// At most this many episodes per trial: a trial keeps one level-optimality verdict per CAS
/// state and episode until it ends (see `cas_experiment::limits::memory_estimate`).
pub const MAX_EPISODES: u32 = 1_000_000;
/// At most this many steps per episode: an episode's log keeps every step.
pub const MAX_STEPS: u32 = 1_000_000;
/// At most this many (trial, episode) pairs: aggregation reads every row of every trial
/// into memory (about 200 bytes per pair).
pub const MAX_TRIAL_EPISODES: u64 = 10_000_000;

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

impl ExperimentSpec {
    /// Every semantic problem, located in `src`.
    pub(super) fn problems(&self, src: &SourceFile) -> Vec<FileError> {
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
    pub(super) fn check_task(
        &self,
        bundle: &DomainBundle,
        src: &SourceFile,
    ) -> Result<(), FileError> {
        let at = |message: String| src.error_at("task", 0, message);
        let domain = &bundle.domain;
        if !domain.tasks().contains(&self.task.name()) {
            let kinds: Vec<String> = crate::domain::kinds()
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
    use crate::spec::{BUILTIN, GatedScopeSpec, LoadedSpec, SpecError, SpecOrigin, builtin};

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

    /// The problems a spec text parsed as `x.ron` is refused for, one per line.
    fn invalid_messages(text: String) -> String {
        match LoadedSpec::parse(
            &SourceFile::new("x.ron", text),
            SpecOrigin::File("x.ron".into()),
        ) {
            Err(SpecError::Invalid(es)) => es
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join("\n"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn bad_specs_are_located() {
        let text = builtin("campus-single").unwrap();
        let err = invalid_messages;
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
        let err = invalid_messages;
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
