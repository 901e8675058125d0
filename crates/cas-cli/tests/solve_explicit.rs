//! `cas solve MODEL.tra --labels … --costs …` end to end, on the checked example from Storm.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;
use common::CAS;

const TRA: &str = "mdp\n0 0 0 0.5\n0 0 1 0.5\n0 1 2 1\n1 0 0 0.1\n1 0 2 0.9\n1 1 0 1\n2 0 2 1\n";
const LAB: &str = "#DECLARATION\ninit goal\n#END\n0 init\n2 goal\n";
const TREW: &str = "0 0 0 1\n0 0 1 1\n0 1 2 5\n1 0 0 1\n1 0 2 1\n1 1 0 1\n";

struct Files {
    dir: tempfile::TempDir,
}

impl Files {
    fn new(tra: &str, lab: &str, trew: &str) -> Files {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("m.tra"), tra).unwrap();
        std::fs::write(dir.path().join("m.lab"), lab).unwrap();
        std::fs::write(dir.path().join("m.trew"), trew).unwrap();
        Files { dir }
    }
    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }
    fn arg(&self, name: &str) -> String {
        self.path(name).display().to_string()
    }
    fn solve(&self, extra: &[&str]) -> Output {
        let mut args = vec![
            "solve".to_string(),
            self.arg("m.tra"),
            "--labels".into(),
            self.arg("m.lab"),
            "--costs".into(),
            self.arg("m.trew"),
        ];
        args.extend(extra.iter().map(|s| s.to_string()));
        cas(&args)
    }
}

/// Runs `cas args…` (every path an argument names is absolute).
fn cas<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Output {
    Command::new(CAS).args(args).output().unwrap()
}

fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8(out.stdout.clone()).unwrap();
    assert_eq!(
        stdout.lines().count(),
        1,
        "exactly one line of JSON: {stdout}"
    );
    serde_json::from_str(&stdout).unwrap()
}

fn failure(out: &Output) -> String {
    assert!(
        !out.status.success(),
        "expected failure, got {}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(out.stdout.is_empty(), "no JSON on failure");
    let err = String::from_utf8(out.stderr.clone()).unwrap();
    assert!(!err.contains("panicked"), "{err}");
    err
}

fn read_values(p: &Path) -> Vec<f64> {
    std::fs::read_to_string(p)
        .unwrap()
        .lines()
        .map(|l| l.parse().unwrap())
        .collect()
}

#[test]
fn checked_example_gives_ten_thirds_for_every_method() {
    let f = Files::new(TRA, LAB, TREW);
    for method in [
        "interval-iteration",
        "value-iteration",
        "gauss-seidel",
        "policy-iteration",
    ] {
        let out_file = f.path(&format!("{method}.values"));
        let v = json(&f.solve(&[
            "--method",
            method,
            "--precision",
            "1e-9",
            "--threads",
            "2",
            "--values-out",
            out_file.to_str().unwrap(),
        ]));
        let initial = v["initial_value"].as_f64().unwrap();
        assert!((initial - 10.0 / 3.0).abs() < 1e-8, "{method}: {v}");
        assert_eq!(v["method"], method);
        assert_eq!(v["n_states"], 3);
        assert_eq!(v["n_choices"], 4);
        assert_eq!(v["n_transitions"], 6);
        assert_eq!(v["file_choices"], 5);
        assert_eq!(v["file_transitions"], 7);
        assert_eq!(v["threads"], 2);
        for key in [
            "iterations",
            "precision_bound",
            "build_seconds",
            "solve_seconds",
        ] {
            assert!(v[key].as_f64().is_some_and(|x| x >= 0.0), "{key}: {v}");
        }
        assert!(v["precision_bound"].as_f64().unwrap() <= 1e-8);
        let vals = read_values(&out_file);
        let want = [10.0 / 3.0, 4.0 / 3.0, 0.0];
        assert_eq!(vals.len(), 3);
        for (g, w) in vals.iter().zip(want) {
            assert!((g - w).abs() < 1e-8, "{method}: {vals:?}");
        }
    }
    // No temporary file is left beside the output.
    let leftovers: Vec<_> = std::fs::read_dir(f.dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
}

#[test]
fn default_method_is_interval_iteration_and_policy_iteration_is_within_its_bound() {
    let f = Files::new(TRA, LAB, TREW);
    let v = json(&f.solve(&[]));
    assert_eq!(v["method"], "interval-iteration");
    let out = f.path("pi.values");
    let pi = json(&f.solve(&[
        "--method",
        "policy-iteration",
        "--values-out",
        out.to_str().unwrap(),
    ]));
    // Exact to rounding with the `lu` feature (cas-solver's own tests check that), certified
    // to the precision without it: the bound holds either way.
    let bound = pi["precision_bound"].as_f64().unwrap();
    assert!(bound <= 1e-6, "{pi}");
    let vals = read_values(&out);
    assert!((vals[0] - 10.0 / 3.0).abs() <= bound && (vals[1] - 4.0 / 3.0).abs() <= bound);
    assert_eq!(vals[2], 0.0);
}

#[test]
fn dead_end_is_an_error_unless_infinite_is_asked_for() {
    // State 1 only loops: from it the goal is unreachable.
    let tra = "mdp\n0 0 1 0.5\n0 0 2 0.5\n0 1 2 1\n1 0 1 1\n2 0 2 1\n";
    let trew = "0 0 1 1\n0 0 2 1\n0 1 2 4\n1 0 1 1\n";
    let f = Files::new(tra, LAB, trew);
    let err = failure(&f.solve(&[]));
    assert!(
        err.contains("no policy reaches the goal with probability 1 from 1 state: 1"),
        "{err}"
    );
    assert!(err.contains("--unreachable infinite"), "{err}");
    let out = f.path("v");
    let v = json(&f.solve(&[
        "--unreachable",
        "infinite",
        "--values-out",
        out.to_str().unwrap(),
    ]));
    assert!((v["initial_value"].as_f64().unwrap() - 4.0).abs() < 1e-9);
    assert_eq!(
        std::fs::read_to_string(&out).unwrap().lines().nth(1),
        Some("inf")
    );
}

#[test]
fn bad_arguments_and_files_fail_with_a_message() {
    let f = Files::new(TRA, LAB, TREW);
    let err = failure(&f.solve(&["--method", "newton"]));
    assert!(err.contains("unknown method `newton`"), "{err}");
    let err = failure(&f.solve(&["--envelope", "lao"]));
    assert!(
        err.contains("unknown envelope `lao`; expected one of: all, reachable, greedy"),
        "{err}"
    );
    let err = failure(&f.solve(&["--unreachable", "maybe"]));
    assert!(err.contains("unknown unreachable policy `maybe`"), "{err}");
    let err = failure(&f.solve(&["--precision", "0"]));
    assert!(
        err.contains("--precision must be a positive number, got 0"),
        "{err}"
    );
    let err = failure(&f.solve(&["--threads", "0"]));
    assert!(err.contains("--threads must be at least 1"), "{err}");
    // A missing file is named.
    let missing = f.arg("nope.tra");
    let err = failure(&cas(&["solve", &missing, "--labels", &f.arg("m.lab")]));
    assert!(
        err.contains("cannot read the model") && err.contains("nope.tra"),
        "{err}"
    );
    // A .tra without --labels.
    let err = failure(&cas(&["solve", &f.arg("m.tra")]));
    assert!(err.contains("--labels MODEL.lab"), "{err}");
    // A malformed file: the reader's message names file and line.
    let g = Files::new("mdp\n0 0 1 0.5\n0 0 2 0.4\n1 0 1 1\n2 0 2 1\n", LAB, "");
    let err = failure(&g.solve(&[]));
    assert!(err.contains("m.tra:"), "{err}");
    // An unwritable --values-out leaves no JSON and says why.
    let err = failure(&f.solve(&["--values-out", &f.arg("no/such/dir/v.txt")]));
    assert!(err.contains("cannot write the values to"), "{err}");
    // A goal label the .lab file does not declare is named.
    let unknown_goal = failure(&f.solve(&["--goal-label", "target"]));
    assert!(unknown_goal.contains("target"), "{unknown_goal}");
}

#[test]
fn every_envelope_gives_ten_thirds_and_says_how_many_states_it_solved() {
    let f = Files::new(TRA, LAB, TREW);
    for (envelope, solved) in [("all", 3), ("reachable", 3), ("greedy", 3)] {
        let v = json(&f.solve(&["--envelope", envelope, "--precision", "1e-9"]));
        assert!(
            (v["initial_value"].as_f64().unwrap() - 10.0 / 3.0).abs() < 1e-8,
            "{v}"
        );
        assert_eq!(v["envelope"], envelope);
        assert_eq!(v["solved_states"], solved, "{v}");
        assert_eq!(v["work_states"], 2, "{v}");
        assert!(v["precision_bound"].as_f64().unwrap() <= 1e-8, "{v}");
    }
    // State 1 loops on itself and state 3 only reaches it; s0 reaches the goal directly, so
    // the greedy solve leaves both unsolved (NaN in --values-out).
    let tra = "mdp\n0 0 2 1\n1 0 1 1\n2 0 2 1\n3 0 1 1\n";
    let f = Files::new(tra, LAB, "0 0 2 2\n1 0 1 1\n3 0 1 1\n");
    let out = f.path("v");
    let v = json(&f.solve(&[
        "--envelope",
        "greedy",
        "--values-out",
        out.to_str().unwrap(),
    ]));
    assert_eq!(v["initial_value"], 2.0);
    assert_eq!(v["solved_states"], 2, "{v}");
    let lines: Vec<String> = std::fs::read_to_string(&out)
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect();
    assert_eq!(lines, ["2", "NaN", "0", "NaN"]);
    // A full solve of the same model fails on the dead ends.
    let err = failure(&f.solve(&[]));
    assert!(err.contains("no policy reaches the goal"), "{err}");
}

#[test]
fn overflowing_values_are_reported_at_once() {
    // C = 1e308 and a ½ self-loop: V = 2e308 does not fit in an f64.
    let tra = "mdp\n0 0 0 0.5\n0 0 1 0.5\n1 0 1 1\n";
    let lab = "#DECLARATION\ninit goal\n#END\n0 init\n1 goal\n";
    let f = Files::new(tra, lab, "0 0 0 1e308\n0 0 1 1e308\n");
    let err = failure(&f.solve(&[]));
    assert!(
        err.contains("values overflowed: a cost or value is not finite at state 0"),
        "{err}"
    );
}
