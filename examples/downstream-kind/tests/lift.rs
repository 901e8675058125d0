//! The example kind end to end through its own binary, `cas-lift` (the `cas` command line with
//! the kind `lift` registered): an experiment's run directory (metrics, plots, summary) in which
//! the agent learns, a simulated `operate` session replayed from its log, `list` and `new`, and
//! a broken `domain.ron` reported at its line and field.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The workspace root (the binary runs from there, so the spec's path is the repository's).
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .nth(2)
        .unwrap()
        .to_path_buf()
}

const SPEC: &str = "examples/downstream-kind/domain/experiment.ron";

fn lift(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cas-lift"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap()
}

fn ok(args: &[&str]) -> String {
    let o = lift(args);
    assert!(
        o.status.success(),
        "cas-lift {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

/// The mean level-optimality over all states at each episode, from `metrics/`.
fn level_optimality(run: &Path) -> Vec<f64> {
    let csv = fs::read_to_string(run.join("metrics/level_optimality.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("episode,subset,mean,stderr,n"));
    lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|cells| cells[1] == "all")
        .map(|cells| cells[2].parse().unwrap())
        .collect()
}

#[test]
fn an_experiment_writes_a_run_directory_and_the_agent_learns() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let out_arg = out.to_str().unwrap();
    let printed = ok(&[
        "experiment",
        SPEC,
        "--quick",
        "--threads",
        "1",
        "--quiet",
        "--out",
        out_arg,
    ]);
    assert!(printed.contains("### Mean over trials"), "{printed}");
    for file in [
        "summary.md",
        "config.ron",
        "inputs/domain/domain.ron",
        "trials/trial-001/episodes.csv",
        "metrics/expected_cost.csv",
        "plots/expected_cost.svg",
        "plots/level_optimality.png",
    ] {
        assert!(out.join(file).is_file(), "no {file}");
    }
    let summary = fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(summary.starts_with("# freight-lift: summary"), "{summary}");
    let manifest: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["registered_kinds"], serde_json::json!(["lift"]));
    let episodes = fs::read_to_string(out.join("trials/trial-000/episodes.csv")).unwrap();
    assert_eq!(episodes.lines().count(), 1 + 12, "{episodes}");
    assert!(episodes.contains("second"), "{episodes}");
    let lo = level_optimality(&out);
    assert_eq!(lo.len(), 12);
    assert!(
        lo[lo.len() - 1] > lo[0],
        "level-optimality does not rise: {lo:?}"
    );
}

#[test]
fn a_simulated_session_replays_to_the_same_trajectory_and_kappa() {
    let tmp = tempfile::tempdir().unwrap();
    let first = tmp.path().join("simulated");
    let printed = ok(&[
        "operate",
        SPEC,
        "--simulated",
        "--episodes",
        "3",
        "--out",
        first.to_str().unwrap(),
    ]);
    let log = first.join("feedback.jsonl");
    let answers = fs::read_to_string(&log).unwrap().lines().count();
    assert!(
        answers > 0,
        "κ₀ makes the robot ask at the landings: {printed}"
    );
    let replayed = tmp.path().join("replay");
    let printed = ok(&[
        "operate",
        SPEC,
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
fn list_names_the_kind_and_new_writes_a_directory_of_it() {
    let listed = ok(&["list"]);
    let kinds: Vec<&str> = listed
        .lines()
        .skip_while(|l| !l.starts_with("Domain kinds"))
        .skip(1)
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    assert_eq!(
        kinds,
        ["campus", "av-passing", "generic", "lift"],
        "{listed}"
    );
    let version = ok(&["--version"]);
    assert!(
        version.contains("\nregistered kinds: lift (added by this binary;"),
        "{version}"
    );

    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("depot");
    let printed = ok(&["new", dir.to_str().unwrap(), "--from", "lift"]);
    assert!(printed.contains("experiment.ron"), "{printed}");
    let spec = fs::read_to_string(dir.join("experiment.ron")).unwrap();
    assert!(spec.contains("name: \"depot\","), "{spec}");
    let inspected = ok(&["inspect", dir.to_str().unwrap()]);
    assert!(inspected.contains("lift"), "{inspected}");
}

#[test]
fn a_broken_domain_ron_is_an_error_at_its_line_and_field() {
    let tmp = tempfile::tempdir().unwrap();
    let src = root().join("examples/downstream-kind/domain");
    for entry in fs::read_dir(&src).unwrap() {
        let path = entry.unwrap().path();
        fs::copy(&path, tmp.path().join(path.file_name().unwrap())).unwrap();
    }
    let domain = tmp.path().join("domain.ron");
    let text = fs::read_to_string(&domain).unwrap();
    let line = text
        .lines()
        .position(|l| l.contains("goal: \"second\""))
        .unwrap()
        + 1;
    fs::write(&domain, text.replace("goal: \"second\"", "goal: \"roof\"")).unwrap();
    let o = lift(&["inspect", tmp.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8(o.stderr).unwrap();
    assert!(
        e.contains(&format!(
            "{}:{line}:11: goal: `roof` is not a floor (floors: ground, first, second)",
            domain.display()
        )) && !e.contains("panicked"),
        "{e}"
    );
}
