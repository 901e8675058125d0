//! The generic domain kind end to end through the real binary: the toy five-state domain runs
//! through `cas experiment` (run directory, CSVs, plots, summary) and `cas operate --replay`;
//! a directory written by `cas new --from generic` runs too; `cas list`, and `cas inspect` and
//! `cas solve` taking a bundled name.

use std::fs;
use std::path::Path;

mod common;
use common::{fails, ok};

const TOY_SPEC: &str = "domains/examples/five-state/experiment.ron";

/// Runs `spec` quickly into `out` and checks the run directory has what a run writes.
fn run_quick(spec: &str, out: &Path) -> String {
    let printed = ok(&[
        "experiment",
        spec,
        "--quick",
        "--threads",
        "1",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    for file in [
        "manifest.json",
        "config.ron",
        "summary.md",
        "inputs/domain/domain.ron",
        "trials/trial-000/episodes.csv",
        "trials/trial-001/episodes.csv",
        "metrics/expected_cost.csv",
        "metrics/level_optimality.csv",
        "plots/expected_cost.svg",
    ] {
        assert!(out.join(file).is_file(), "{} has no {file}", out.display());
    }
    printed
}

#[test]
fn the_toy_generic_domain_runs_through_cas_experiment() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let printed = run_quick(TOY_SPEC, &out);
    assert!(printed.contains("### Mean over trials"), "{printed}");
    let summary = fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(summary.starts_with("# five-state: summary"), "{summary}");
    assert!(
        summary.contains("the domain's start set (one drawn uniformly) → its goal set"),
        "{summary}"
    );
    let episodes = fs::read_to_string(out.join("trials/trial-000/episodes.csv")).unwrap();
    assert_eq!(episodes.lines().count(), 1 + 5, "{episodes}");
    assert!(
        episodes.contains("dock") && episodes.contains("office"),
        "{episodes}"
    );
}

/// `cas operate SPEC --simulated` for 3 episodes, then `--replay` of its log: the replay uses
/// every answer of the log and reaches the same episodes and κ.
fn simulated_session_replays(spec: &str, tmp: &Path) {
    let first = tmp.join("simulated");
    let printed = ok(&[
        "operate",
        spec,
        "--simulated",
        "--episodes",
        "3",
        "--out",
        first.to_str().unwrap(),
    ]);
    let log = first.join("feedback.jsonl");
    let answers = fs::read_to_string(&log).unwrap().lines().count();
    assert!(answers > 0, "the toy's κ₀ makes the agent ask: {printed}");
    let replayed = tmp.join("replay");
    let printed = ok(&[
        "operate",
        spec,
        "--episodes",
        "3",
        "--replay",
        log.to_str().unwrap(),
        "--fallback",
        "stop",
        "--out",
        replayed.to_str().unwrap(),
    ]);
    assert!(
        printed.contains(&format!(
            "replay: {answers} answer(s) from the log, 0 from the fallback, 0 unused"
        )),
        "{printed}"
    );
    let session = |dir: &Path| -> serde_json::Value {
        serde_json::from_str(&fs::read_to_string(dir.join("session.json")).unwrap()).unwrap()
    };
    let (a, b) = (session(&first), session(&replayed));
    assert_eq!(b["human"], "replay");
    assert_eq!(a["episodes"], b["episodes"]);
    assert_eq!(a["kappa"], b["kappa"]);
}

#[test]
fn a_simulated_toy_session_replays_to_the_same_trajectory_and_kappa() {
    let tmp = tempfile::tempdir().unwrap();
    simulated_session_replays(TOY_SPEC, tmp.path());
}

#[test]
fn the_toy_written_as_a_storm_triple_runs_and_replays() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = "domains/examples/five-state-storm/experiment.ron";
    let out = tmp.path().join("run");
    run_quick(spec, &out);
    // The run directory holds the model's files too, so it runs again from its config.ron
    // alone, to the same trials.
    for file in [
        "five-state.tra",
        "five-state.lab",
        "five-state.trew",
        "five-state.features",
    ] {
        assert!(out.join("inputs/domain").join(file).is_file(), "{file}");
    }
    let again = tmp.path().join("again");
    run_quick(out.join("config.ron").to_str().unwrap(), &again);
    for csv in ["episodes.csv", "level_optimality.csv", "feedback.csv"] {
        let path = |run: &Path| run.join("trials/trial-000").join(csv);
        assert_eq!(
            fs::read(path(&out)).unwrap(),
            fs::read(path(&again)).unwrap(),
            "{csv}"
        );
    }
    simulated_session_replays(spec, tmp.path());
}

#[test]
fn a_directory_from_cas_new_runs_and_is_never_overwritten() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("courier");
    let printed = ok(&["new", dir.to_str().unwrap(), "--from", "generic"]);
    assert!(
        printed.contains("wrote ") && printed.contains("experiment.ron"),
        "{printed}"
    );
    let spec = dir.join("experiment.ron");
    let out = tmp.path().join("run");
    run_quick(spec.to_str().unwrap(), &out);
    let summary = fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(summary.starts_with("# courier: summary"), "{summary}");
    let inspected = ok(&["inspect", dir.to_str().unwrap()]);
    assert!(inspected.contains("generic"), "{inspected}");
    simulated_session_replays(spec.to_str().unwrap(), tmp.path());

    let before = fs::read(dir.join("domain.ron")).unwrap();
    let e = fails(&["new", dir.to_str().unwrap(), "--from", "campus"]);
    assert!(e.contains("already exists and is not empty"), "{e}");
    assert_eq!(fs::read(dir.join("domain.ron")).unwrap(), before);
    let e = fails(&[
        "new",
        tmp.path().join("x").to_str().unwrap(),
        "--from",
        "grid",
    ]);
    assert!(e.contains("unknown domain kind `grid`"), "{e}");
}

#[test]
fn cas_list_names_every_bundled_experiment_and_kind() {
    let listed = ok(&["list"]);
    for name in cas_experiment::spec::BUILTIN.map(|b| b.0) {
        assert!(
            listed.lines().any(|l| l.trim_start().starts_with(name)),
            "{name}: {listed}"
        );
    }
    for kind in ["campus", "av-passing", "generic"] {
        assert!(
            listed
                .lines()
                .any(|l| l.trim_start().starts_with(&format!("{kind} "))),
            "{kind}: {listed}"
        );
    }
    assert!(
        listed.contains("Experiment 1 of Basich et al."),
        "the description is the spec's first comment line: {listed}"
    );
}

#[test]
fn inspect_and_solve_take_bundled_names_and_spec_files() {
    assert_eq!(
        ok(&["inspect", "campus-single"]),
        ok(&["inspect", "domains/campus"])
    );
    let by_name: serde_json::Value =
        serde_json::from_str(&ok(&["solve", "av-passing", "--threads", "1"])).unwrap();
    let by_dir: serde_json::Value =
        serde_json::from_str(&ok(&["solve", "domains/av-passing", "--threads", "1"])).unwrap();
    assert_eq!(by_name["initial_value"], by_dir["initial_value"]);
    assert_eq!(by_name["n_states"], by_dir["n_states"]);
    let toy: serde_json::Value =
        serde_json::from_str(&ok(&["solve", TOY_SPEC, "--threads", "1"])).unwrap();
    assert!(toy["n_states"].as_u64().unwrap() > 5, "{toy}");
    let e = fails(&["inspect", "campus-singel"]);
    assert!(e.contains("did you mean `campus-single`"), "{e}");
    let e = fails(&["solve", "campus-singel"]);
    assert!(
        e.contains("is not a domain directory, a bundled experiment"),
        "{e}"
    );
}
