//! The settings a run's `summary.md` lists and its plots' titles name
//! ([`cas_report::RunSettings`]), from the resolved spec and the loaded domain.

use std::path::Path;

use cas_feedback::HumanTransition;
use cas_report::{PaperReference, RunSettings};

use cas_bundle::bundle::DomainBundle;
use cas_bundle::spec::{
    CompetenceSpec, ExperimentSpec, ExplorationSpec, GatedScopeSpec, PaperSpec, TaskSpec,
};

/// The reference values of `paper` that `summary.md` compares with, titled with `experiment`.
///
/// A function of the runner rather than a method of [`PaperSpec`]: the reference numbers are
/// cas-report's, and the spec's owner (cas-bundle) does not depend on the report.
pub fn paper_reference(paper: PaperSpec, experiment: &str) -> PaperReference {
    let mut r = match paper {
        PaperSpec::CampusSingle => PaperReference::campus_single(),
        PaperSpec::CampusRandom => PaperReference::campus_random(),
        PaperSpec::AvPassing => PaperReference::av_passing(),
        PaperSpec::None => PaperReference::none(experiment),
    };
    r.experiment = experiment.to_string();
    r
}

/// A spec value in compact RON, as `config.ron` spells it.
fn ron_text<T: serde::Serialize>(value: &T) -> String {
    ron::to_string(value).unwrap_or_default()
}

fn exploration_brief(e: &ExplorationSpec) -> String {
    match e {
        ExplorationSpec::Gated { temperature, scope } => {
            let scope = match scope {
                GatedScopeSpec::Stationary => "stationary",
                GatedScopeSpec::OneSignal => "one signal",
                GatedScopeSpec::NewLevels => "new levels",
                GatedScopeSpec::AllAdjacent => "all adjacent",
            };
            format!("gated ({scope}, T {temperature})")
        }
        ExplorationSpec::Authors { persistence, .. } => {
            format!("authors' κ update (persistence {persistence})")
        }
        ExplorationSpec::Off => "no exploration".to_string(),
    }
}

fn task_text(task: &TaskSpec) -> String {
    match task {
        TaskSpec::Fixed { start, goal } => format!("room `{start}` → room `{goal}`, every episode"),
        TaskSpec::RandomRooms => "start ≠ goal, uniform over the rooms, every episode".to_string(),
        TaskSpec::Location(l) => format!("location `{l}`, every episode"),
        TaskSpec::RandomLocation => "a location drawn uniformly, every episode".to_string(),
        TaskSpec::DomainTask => {
            "the domain's start set (one drawn uniformly) → its goal set, every episode".to_string()
        }
    }
}

fn transition_text(t: &HumanTransition) -> &'static str {
    match t {
        HumanTransition::MostLikely => {
            "`MostLikely`: the most likely outcome of T (the human always succeeds)"
        }
        HumanTransition::SameAsDomain => "`SameAsDomain`: τ = T",
        HumanTransition::Explicit(_) => "`DomainTakeover`: given per action by the domain",
    }
}

/// `docs/experiments.md` relative to `run_dir`, when an ancestor of the run directory holds it
/// (a run directory under the repository's `results/`).
fn experiments_doc(run_dir: &Path) -> Option<String> {
    let dir = run_dir.canonicalize().ok()?;
    dir.ancestors().enumerate().find_map(|(up, a)| {
        a.join("docs/experiments.md")
            .is_file()
            .then(|| format!("{}docs/experiments.md", "../".repeat(up)))
    })
}

/// The settings of a run of `spec` (resolved: overrides and `--quick` applied) on `bundle`
/// (τ and the human's ε and withdrawals come from the domain files; without a bundle they are
/// left out), written to `run_dir`.
pub fn run_settings(
    spec: &ExperimentSpec,
    bundle: Option<&DomainBundle>,
    run_dir: &Path,
) -> RunSettings {
    let mut settings = vec![
        ("Task".to_string(), task_text(&spec.task)),
        ("κ₀ file".to_string(), format!("`{}`", spec.kappa)),
        (
            "Exploration".to_string(),
            format!("`{}`", ron_text(&spec.exploration)),
        ),
    ];
    let mut brief = vec![
        format!("κ₀ {}", spec.kappa),
        exploration_brief(&spec.exploration),
    ];
    if let Some(b) = bundle {
        settings.push((
            "τ (human transition)".to_string(),
            transition_text(&b.feedback.human_transition).to_string(),
        ));
        let eps = b.truth.epsilon();
        settings.push(("Human ε".to_string(), format!("{eps}")));
        settings.push((
            "Human withdraws levels outside κᴴ".to_string(),
            if b.truth.withdraws() { "yes" } else { "no" }.to_string(),
        ));
        brief.push(format!("ε {eps}"));
    }
    settings.push((
        "Competence χ".to_string(),
        match spec.competence {
            CompetenceSpec::AgentKappa => "under the agent's κ (`AgentKappa`)",
            CompetenceSpec::HumanKappa => "under κᴴ (`HumanKappa`)",
        }
        .to_string(),
    ));
    settings.push((
        "Seeds".to_string(),
        format!(
            "base seed {}; trial K's streams derive from it and K (`manifest.json` lists them)",
            spec.seed
        ),
    ));
    settings.push((
        "Trials × episodes".to_string(),
        format!(
            "{} × {} (episodes 0–{}), at most {} steps per episode",
            spec.trials,
            spec.episodes,
            spec.episodes.saturating_sub(1),
            spec.max_steps
        ),
    ));
    settings.push((
        "Solver".to_string(),
        format!(
            "`{}`, precision {:e}",
            ron_text(&spec.solver.method),
            spec.solver.precision
        ),
    ));
    if let Some(log) = &spec.feedback_log {
        settings.push(("Warm start".to_string(), format!("feedback log `{log}`")));
    }
    brief.push(format!("seed {}", spec.seed));
    RunSettings {
        experiment: spec.name.clone(),
        brief: brief.join(", "),
        settings,
        experiments_doc: experiments_doc(run_dir),
        cost_by_start: matches!(spec.task, TaskSpec::RandomLocation),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cas_bundle::spec::LoadedSpec;

    #[test]
    fn the_bundled_campus_single_lists_what_decides_its_results() {
        let loaded = LoadedSpec::resolve("campus-single").unwrap();
        let bundle = loaded.load_domain().unwrap();
        let dir = std::env::temp_dir();
        let s = run_settings(&loaded.spec, Some(&bundle), &dir);
        let value = |name: &str| {
            s.settings
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, v)| v.as_str())
                .unwrap_or_else(|| panic!("no {name} in {:?}", s.settings))
        };
        assert_eq!(value("κ₀ file"), "`kappa.ron`");
        assert_eq!(
            value("Exploration"),
            "`Gated(temperature:1.0,scope:Stationary)`"
        );
        assert!(value("τ (human transition)").starts_with("`MostLikely`"));
        assert_eq!(value("Human ε"), "0.05");
        assert!(value("Seeds").starts_with("base seed 2020;"));
        assert!(value("Trials × episodes").starts_with("10 × 151 (episodes 0–150)"));
        assert_eq!(
            s.brief,
            "κ₀ kappa.ron, gated (stationary, T 1), ε 0.05, seed 2020"
        );
        assert!(!s.cost_by_start);
        // Without the domain, τ and ε are left out.
        let s = run_settings(&loaded.spec, None, &dir);
        assert!(s.settings.iter().all(|(n, _)| n != "Human ε"));
    }

    #[test]
    fn the_docs_link_is_relative_to_the_run_directory() {
        let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
        assert_eq!(
            experiments_doc(crate_dir).as_deref(),
            Some("../../docs/experiments.md")
        );
        assert_eq!(experiments_doc(Path::new("/nonexistent/run")), None);
    }
}
