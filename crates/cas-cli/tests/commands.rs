//! The experiment-layer commands of `cas`: inspect, solve DIR, experiment, aggregate, plot.
//! Each runs the real binary; failures must exit non-zero with a message, never panic.

use std::fs;

mod common;
use common::{fails, ok, root};

#[test]
fn inspect_prints_the_campus_sizes_and_kappa0() {
    insta::assert_snapshot!("inspect_campus", ok(&["inspect", "domains/campus"]));
}

#[test]
fn inspect_json_holds_the_same_numbers_as_the_text() {
    let text = ok(&["inspect", "domains/campus"]);
    let v: serde_json::Value =
        serde_json::from_str(&ok(&["inspect", "domains/campus", "--json"])).unwrap();
    assert_eq!(v["kind"], "campus");
    assert_eq!(v["levels"][0]["name"], "none");
    let rows = v["sizes"]["rows"].as_u64().unwrap();
    assert!(rows > 0 && text.contains(&rows.to_string()), "{text}\n{v}");
    // The κ₀ histogram counts every (s, a) pair once.
    let pairs: u64 = v["kappa0"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["pairs"].as_u64().unwrap())
        .sum();
    assert!(pairs > 0);
    for e in v["kappa0"].as_array().unwrap() {
        let line = format!("{}", e["pairs"]);
        assert!(text.contains(&line), "{line} in {text}");
    }
}

#[test]
fn inspect_prints_the_av_sizes_and_kappa0() {
    insta::assert_snapshot!("inspect_av_passing", ok(&["inspect", "domains/av-passing"]));
}

#[test]
fn inspect_reports_bad_ron_with_file_line_and_column() {
    let tmp = tempfile::tempdir().unwrap();
    for f in [
        "domain.ron",
        "levels.ron",
        "kappa.ron",
        "feedback.ron",
        "cas.ron",
        "human.ron",
    ] {
        let mut text = fs::read_to_string(root().join("domains/campus").join(f)).unwrap();
        if f == "kappa.ron" {
            text = text.replace("default: UpTo", "defualt: UpTo");
        }
        fs::write(tmp.path().join(f), text).unwrap();
    }
    let dir = tmp.path().to_str().unwrap();
    let e = fails(&["inspect", dir]);
    let kappa = tmp.path().join("kappa.ron").display().to_string();
    let text = fs::read_to_string(tmp.path().join("kappa.ron")).unwrap();
    let line = text.lines().position(|l| l.contains("defualt")).unwrap() + 1;
    assert!(e.starts_with(&format!("error: {kappa}:{line}:5: ")), "{e}");
    assert!(e.contains("defualt"), "{e}");
    let missing = fails(&["inspect", "/nonexistent/domain"]);
    assert!(
        missing.contains("cannot read /nonexistent/domain: no such directory"),
        "{missing}"
    );
}

#[test]
fn solve_of_a_directory_prints_the_solve_json_object() {
    let out = ok(&[
        "solve",
        "domains/av-passing",
        "--lambda",
        "truth",
        "--threads",
        "1",
    ]);
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    for key in [
        "initial_value",
        "n_states",
        "n_choices",
        "n_transitions",
        "method",
        "iterations",
        "precision_bound",
        "build_seconds",
        "solve_seconds",
    ] {
        assert!(v.get(key).is_some(), "{key} in {out}");
    }
    assert_eq!(v["n_states"], 544);
    assert_eq!(v["method"], "interval-iteration");
    assert!(v["precision_bound"].as_f64().unwrap() <= 1e-6);
    let uniform: serde_json::Value = serde_json::from_str(
        ok(&["solve", "domains/campus", "--method", "policy-iteration"]).trim(),
    )
    .unwrap();
    assert_eq!(uniform["n_states"], 3500);
    assert_eq!(uniform["method"], "policy-iteration");
    // κᴴ allows more levels than κ₀: the truth CAS has more rows.
    let truth: serde_json::Value =
        serde_json::from_str(ok(&["solve", "domains/campus", "--lambda", "truth"]).trim()).unwrap();
    assert!(truth["n_choices"].as_u64() > uniform["n_choices"].as_u64());
    let e = fails(&["solve", "domains/campus", "--precision=-1"]);
    assert!(e.contains("precision"), "{e}");
}

#[test]
fn experiment_runs_refuses_to_overwrite_and_aggregate_names_missing_trials() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let out_s = out.to_str().unwrap();
    let args = [
        "experiment",
        "av-passing",
        "--quick",
        "--trials",
        "2",
        "--episodes",
        "3",
        "--threads",
        "2",
        "--quiet",
        "--out",
        out_s,
    ];
    let printed = ok(&args);
    assert!(
        printed.starts_with(&format!("run directory: {out_s}\n")),
        "{printed}"
    );
    assert!(printed.contains("### Mean over trials"), "{printed}");
    assert!(
        printed.contains("| Episode | n | Level 0 (none) |"),
        "{printed}"
    );
    let summary = fs::read(out.join("summary.md")).unwrap();

    // A second run into the same directory is refused and changes nothing.
    let e = fails(&args);
    assert!(
        e.contains("already exists and is not empty") && e.contains("--force"),
        "{e}"
    );
    assert_eq!(fs::read(out.join("summary.md")).unwrap(), summary);

    // Without trial 1, aggregate says so; plot rebuilds summary.md from trial 0 alone.
    fs::remove_dir_all(out.join("trials/trial-001")).unwrap();
    let agg = ok(&["aggregate", out_s]);
    assert!(agg.contains("aggregated 1 trial into"), "{agg}");
    assert!(agg.contains("missing trial 1: no directory"), "{agg}");
    let plot = ok(&["plot", out_s]);
    assert!(plot.contains("expected_cost.svg"), "{plot}");
    assert!(
        plot.contains("skipped:"),
        "the AV has no policy map: {plot}"
    );
    let rebuilt = fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(
        rebuilt.contains("Missing trials (not counted): 1 (no directory)."),
        "{rebuilt}"
    );
    assert!(rebuilt.starts_with("# av-passing: summary"), "{rebuilt}");

    // --json says the same as one object.
    let agg: serde_json::Value =
        serde_json::from_str(&ok(&["aggregate", out_s, "--json"])).unwrap();
    assert_eq!(agg["trials"][0]["index"], 0, "{agg}");
    assert_eq!(agg["trials"][0]["episodes"], 3, "{agg}");
    assert_eq!(agg["trials"].as_array().map(Vec::len), Some(1), "{agg}");
    assert_eq!(agg["missing"][0]["index"], 1, "{agg}");
    assert_eq!(agg["missing"][0]["reason"], "no directory", "{agg}");
    assert_eq!(agg["missing_count"], 1, "{agg}");
    assert_eq!(
        agg["metrics"],
        out.join("metrics").to_str().unwrap(),
        "{agg}"
    );
    let plot: serde_json::Value = serde_json::from_str(&ok(&["plot", out_s, "--json"])).unwrap();
    assert_eq!(plot["missing_count"], 1, "{plot}");
    let plots = plot["plots"].as_array().unwrap();
    assert!(
        plots
            .iter()
            .any(|p| p.as_str().unwrap().ends_with("expected_cost.svg")),
        "{plot}"
    );
    assert!(
        !plot["skipped"].as_array().unwrap().is_empty(),
        "the AV has no policy map: {plot}"
    );
    assert_eq!(
        plot["summary"],
        out.join("summary.md").to_str().unwrap(),
        "{plot}"
    );

    // --force replaces the directory.
    let mut forced = args.to_vec();
    forced.push("--force");
    ok(&forced);
    assert!(out.join("trials/trial-001/done.json").exists());

    // --json: where the run went and what it ran, as one object, in place of the text.
    let mut as_json = forced.clone();
    as_json.push("--json");
    let v: serde_json::Value = serde_json::from_str(&ok(&as_json)).unwrap();
    assert_eq!(v["experiment"], "av-passing", "{v}");
    assert_eq!(v["run_dir"], out_s, "{v}");
    assert_eq!(v["mode"], "full", "{v}");
    assert_eq!(
        v["summary"],
        out.join("summary.md").to_str().unwrap(),
        "{v}"
    );
    assert_eq!(v["trials_run"], serde_json::json!([0, 1]), "{v}");
    for kind in ["warm", "cold", "replan"] {
        assert!(v["solve_ms"].get(kind).is_some(), "{v}");
    }

    // compare: the run beside itself, named; as JSON; refused with a label per run missing.
    let cmp = tmp.path().join("cmp");
    let cmp_s = cmp.to_str().unwrap();
    let args = [
        "compare", out_s, out_s, "--label", "one", "--label", "two", "--out", cmp_s,
    ];
    let printed = ok(&args);
    assert!(
        printed.contains("compare.md") && printed.contains("compare.png"),
        "{printed}"
    );
    let table = fs::read_to_string(cmp.join("compare.md")).unwrap();
    assert!(
        table.contains("| one | ") && table.contains("| two | "),
        "{table}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&ok(&[&args[..], &["--json"]].concat())).unwrap();
    assert_eq!(json["written"].as_array().unwrap().len(), 3, "{json}");
    let e = fails(&["compare", out_s, out_s, "--label", "one", "--out", cmp_s]);
    assert!(e.contains("1 --label given for 2 runs"), "{e}");
    let e = fails(&["compare", out_s, out_s, "--out", cmp_s]);
    assert!(e.contains("the label `run` is also the label of"), "{e}");
}

#[test]
fn experiment_errors_are_messages() {
    let e = fails(&["experiment", "campus-everything"]);
    assert!(e.contains("neither a bundled experiment"), "{e}");
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("bad.ron");
    let text = fs::read_to_string(root().join("domains/experiments/campus-single.ron"))
        .unwrap()
        .replace("episodes: 151", "episodes: -1");
    fs::write(&spec, text.clone()).unwrap();
    let e = fails(&["experiment", spec.to_str().unwrap(), "--quiet"]);
    let line = text
        .lines()
        .position(|l| l.contains("episodes: -1"))
        .unwrap()
        + 1;
    assert!(e.contains(&format!("{}:{line}:", spec.display())), "{e}");
    let e = fails(&["experiment", "av-passing", "--threads", "0"]);
    assert!(e.contains("--threads"), "{e}");
    // A spec file whose domain directory does not exist.
    fs::write(
        &spec,
        fs::read_to_string(root().join("domains/experiments/campus-single.ron")).unwrap(),
    )
    .unwrap();
    let e = fails(&["experiment", spec.to_str().unwrap(), "--quiet"]);
    assert!(
        e.contains("cannot read") && e.contains("campus: no such directory"),
        "{e}"
    );
    let e = fails(&["aggregate", tmp.path().to_str().unwrap()]);
    assert!(e.contains("trials"), "{e}");
}
