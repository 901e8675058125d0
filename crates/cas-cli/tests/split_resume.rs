//! Split runs (`--only-trial`, `cas plan`) and interrupted runs (`--resume`) give the same
//! files, byte for byte, as one uninterrupted run. Each test runs the real binary.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

mod common;
use common::{cas, cas_command, fails, ok, s};

/// The files that must be byte-identical: trials/*/*.csv and done.json, metrics/*.csv,
/// summary.md.
fn results(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut add = |p: PathBuf| {
        let rel = p.strip_prefix(dir).unwrap().to_string_lossy().into_owned();
        out.insert(rel, fs::read(&p).unwrap());
    };
    for t in fs::read_dir(dir.join("trials")).unwrap() {
        let t = t.unwrap().path();
        for f in fs::read_dir(&t).unwrap() {
            add(f.unwrap().path());
        }
    }
    for f in fs::read_dir(dir.join("metrics")).unwrap() {
        let f = f.unwrap().path();
        if f.extension().is_some_and(|e| e == "csv") {
            add(f);
        }
    }
    add(dir.join("summary.md"));
    out
}

fn assert_same(a: &Path, b: &Path) {
    let (x, y) = (results(a), results(b));
    assert_eq!(
        x.keys().collect::<Vec<_>>(),
        y.keys().collect::<Vec<_>>(),
        "{} and {} have different files",
        a.display(),
        b.display()
    );
    for (k, v) in &x {
        assert!(
            v == &y[k],
            "{k} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
    assert!(x.keys().any(|k| k.ends_with("done.json")));
}

const BUDGET: [&str; 5] = ["--trials", "3", "--episodes", "4", "--quiet"];

fn experiment(extra: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = ["experiment", "campus-single"].map(String::from).to_vec();
    v.extend(BUDGET.iter().map(|s| s.to_string()));
    v.extend(extra.iter().map(|s| s.to_string()));
    v
}

fn ok_v(v: &[String]) -> String {
    ok(&v.iter().map(String::as_str).collect::<Vec<_>>())
}

fn fails_v(v: &[String]) -> String {
    fails(&v.iter().map(String::as_str).collect::<Vec<_>>())
}

#[test]
fn split_trials_then_aggregate_and_plot_equal_one_run() {
    let tmp = tempfile::tempdir().unwrap();
    let (full, split) = (tmp.path().join("full"), tmp.path().join("split"));
    ok_v(&experiment(&["--out", s(&full)]));
    // Two processes at once into one directory (neither was planned: both may write the
    // manifest and config.ron), then the third trial.
    let spawn = |k: &str| {
        let v = experiment(&["--only-trial", k, "--out", s(&split)]);
        cas_command(&v.iter().map(String::as_str).collect::<Vec<_>>())
            .stdout(Stdio::null())
            .spawn()
            .unwrap()
    };
    let (mut a, mut b) = (spawn("2"), spawn("0"));
    assert!(a.wait().unwrap().success() && b.wait().unwrap().success());
    let partial = ok(&["aggregate", s(&split)]);
    assert!(partial.contains("missing trial 1"), "{partial}");
    ok_v(&experiment(&["--only-trial", "1", "--out", s(&split)]));
    let all = ok(&["aggregate", s(&split)]);
    assert!(all.contains("missing trials: none"), "{all}");
    ok(&["plot", s(&split)]);
    assert_same(&full, &split);
}

#[test]
fn plan_writes_one_job_per_trial_and_the_jobs_reproduce_the_run() {
    let tmp = tempfile::tempdir().unwrap();
    let (full, planned) = (tmp.path().join("full"), tmp.path().join("planned"));
    ok_v(&experiment(&["--out", s(&full)]));
    ok(&[
        "plan",
        "campus-single",
        "--trials",
        "3",
        "--episodes",
        "4",
        "--out",
        s(&planned),
    ]);
    let manifest = fs::read_to_string(planned.join("manifest.json")).unwrap();
    assert!(manifest.contains("\"status\": \"planned\""), "{manifest}");
    assert!(planned.join("config.ron").exists());
    let jobs = fs::read_to_string(planned.join("jobs.txt")).unwrap();
    let lines: Vec<&str> = jobs.lines().collect();
    assert_eq!(lines.len(), 3, "{jobs}");
    for (k, line) in lines.iter().enumerate() {
        let words: Vec<&str> = line.split(' ').collect();
        assert_eq!(words[..2], ["cas", "experiment"], "{line}");
        assert!(line.contains(&format!("--only-trial {k} ")), "{line}");
        // The temporary directory's path has no character that needs quoting.
        ok(&words[1..]);
    }
    ok(&["plot", s(&planned)]);
    assert_same(&full, &planned);
}

#[test]
fn a_planned_sweep_runs_one_job_per_variant_and_trial_then_resume_tabulates_it() {
    let tmp = tempfile::tempdir().unwrap();
    let (full, planned) = (tmp.path().join("full"), tmp.path().join("planned"));
    let budget = ["--trials", "2", "--episodes", "2"];
    let with = |head: &[&str], tail: &[&str]| -> Vec<String> {
        head.iter()
            .chain(&budget)
            .chain(tail)
            .map(|w| w.to_string())
            .collect()
    };
    ok_v(&with(
        &["experiment", "campus-sweep"],
        &["--quiet", "--out", s(&full)],
    ));
    ok_v(&with(&["plan", "campus-sweep"], &["--out", s(&planned)]));
    let jobs = fs::read_to_string(planned.join("jobs.txt")).unwrap();
    let variants = [
        "stationary",
        "one-signal",
        "new-levels",
        "all-adjacent",
        "authors-update",
        "no-withdrawal",
        "human-kappa-chi",
        "authors-kappa",
        "noiseless-human",
        "noisy-human",
    ];
    assert_eq!(jobs.lines().count(), 2 * variants.len(), "{jobs}");
    for (i, line) in jobs.lines().enumerate() {
        let (v, k) = (variants[i / 2], i % 2);
        assert!(line.contains(&format!("--variant {v}")), "{line}");
        assert!(line.contains(&format!("--only-trial {k} ")), "{line}");
        let words: Vec<&str> = line.split(' ').collect();
        ok(&words[1..]);
    }
    assert!(!planned.join("sweep.md").exists());
    ok_v(&with(
        &["experiment", "campus-sweep"],
        &["--quiet", "--resume", s(&planned)],
    ));
    for v in variants {
        assert_same(&full.join(v), &planned.join(v));
    }
    assert_eq!(
        fs::read_to_string(full.join("sweep.md")).unwrap(),
        fs::read_to_string(planned.join("sweep.md")).unwrap()
    );
    // `aggregate --json` of a sweep: one entry per variant, each with its own report.
    let agg: serde_json::Value =
        serde_json::from_str(&ok(&["aggregate", s(&planned), "--json"])).unwrap();
    let listed = agg["variants"].as_array().unwrap();
    assert_eq!(listed.len(), variants.len(), "{agg}");
    for (entry, v) in listed.iter().zip(variants) {
        assert_eq!(entry["name"], v, "{agg}");
        assert_eq!(entry["started"], true, "{agg}");
        assert_eq!(entry["result"]["missing_count"], 0, "{agg}");
        assert_eq!(entry["result"]["trials"].as_array().unwrap().len(), 2);
    }
    assert_eq!(agg["table"], planned.join("sweep.md").to_str().unwrap());
    // A variant of a plain spec, and a missing variant, are refused.
    let e = fails_v(&experiment(&[
        "--variant",
        "stationary",
        "--out",
        s(&tmp.path().join("x")),
    ]));
    assert!(e.contains("is not a parameter sweep"), "{e}");
    let e = fails_v(&with(
        &["experiment", "campus-sweep"],
        &["--variant", "paper", "--out", s(&tmp.path().join("y"))],
    ));
    assert!(
        e.contains("has no sweep variant `paper` (it has: stationary,"),
        "{e}"
    );
}

/// Starts the run in `dir`, kills it (SIGKILL) when `when` says, then resumes it.
fn kill_and_resume(dir: &Path, when: impl Fn(&Path) -> bool) {
    let v = experiment(&["--threads", "1", "--out", s(dir)]);
    let mut child = cas_command(&v.iter().map(String::as_str).collect::<Vec<_>>())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while !when(dir) && t0.elapsed() < Duration::from_secs(60) {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let _ = child.kill();
    child.wait().unwrap();
    let out = ok_v(&experiment(&["--resume", s(dir)]));
    assert!(out.contains("resumed: kept trials"), "{out}");
    // The kill came before the last trial finished: the resume had work to do.
    assert!(!out.contains("ran trials none"), "{out}");
}

fn done(dir: &Path, k: u32) -> bool {
    dir.join(format!("trials/trial-{k:03}/done.json")).exists()
}

#[test]
fn a_killed_run_resumes_to_the_same_files() {
    let tmp = tempfile::tempdir().unwrap();
    let full = tmp.path().join("full");
    ok_v(&experiment(&["--out", s(&full)]));
    let immediately = tmp.path().join("immediately");
    kill_and_resume(&immediately, |_| true);
    assert_same(&full, &immediately);
    let in_trial_0 = tmp.path().join("in-trial-0");
    kill_and_resume(&in_trial_0, |d| d.join("trials/trial-000.tmp").exists());
    assert_same(&full, &in_trial_0);
    let after_first = tmp.path().join("after-first");
    kill_and_resume(&after_first, |d| done(d, 0));
    assert_same(&full, &after_first);
    // A resume of a finished run keeps every trial.
    let out = ok_v(&experiment(&["--resume", s(&full)]));
    assert!(
        out.contains("kept trials 0, 1, 2; ran trials none"),
        "{out}"
    );
}

#[test]
fn resume_removes_a_stale_temporary_trial_and_reruns_an_unfinished_one() {
    let tmp = tempfile::tempdir().unwrap();
    let (full, dir) = (tmp.path().join("full"), tmp.path().join("dir"));
    ok_v(&experiment(&["--out", s(&full)]));
    ok_v(&experiment(&["--out", s(&dir)]));
    // Trial 1 interrupted before its rename; trial 2 with a foreign done.json.
    fs::rename(
        dir.join("trials/trial-001"),
        dir.join("trials/trial-001.tmp"),
    )
    .unwrap();
    fs::write(dir.join("trials/trial-002/done.json"), "{}\n").unwrap();
    fs::remove_dir_all(dir.join("metrics")).unwrap();
    let out = ok_v(&experiment(&["--resume", s(&dir)]));
    assert!(out.contains("kept trials 0; ran trials 1, 2"), "{out}");
    assert!(!dir.join("trials/trial-001.tmp").exists());
    assert_same(&full, &dir);
}

#[test]
fn resume_and_only_trial_refuse_a_directory_of_another_config() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    ok(&[
        "plan",
        "campus-single",
        "--trials",
        "3",
        "--episodes",
        "5",
        "--out",
        s(&dir),
    ]);
    let before = fs::read(dir.join("config.ron")).unwrap();
    let e = fails_v(&experiment(&["--resume", s(&dir)]));
    assert!(
        e.contains("config.ron differs") && e.contains("episodes: 5") && e.contains("episodes: 4"),
        "{e}"
    );
    let e = fails_v(&experiment(&["--only-trial", "0", "--out", s(&dir)]));
    assert!(e.contains("config.ron differs"), "{e}");
    let e = fails_v(&experiment(&[
        "--seed",
        "9",
        "--only-trial",
        "0",
        "--out",
        s(&dir),
    ]));
    assert!(e.contains("config.ron differs"), "{e}");
    assert_eq!(fs::read(dir.join("config.ron")).unwrap(), before);
    assert!(!dir.join("trials").exists());
    // A directory that is not a run directory.
    let other = tmp.path().join("other");
    fs::create_dir_all(&other).unwrap();
    fs::write(other.join("notes.txt"), "mine").unwrap();
    let e = fails_v(&experiment(&["--resume", s(&other)]));
    assert!(e.contains("not a run directory"), "{e}");
    assert_eq!(fs::read_dir(&other).unwrap().count(), 1);
}

#[test]
fn only_trial_out_of_range_or_without_out_is_an_error() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let e = fails_v(&experiment(&["--only-trial", "3", "--out", s(&dir)]));
    assert!(
        e.contains("trial 3 does not exist: the run has 3 trials"),
        "{e}"
    );
    assert!(!dir.exists());
    let o = cas(&["experiment", "campus-single", "--only-trial", "0"]);
    assert_eq!(o.status.code(), Some(2), "clap's usage error");
    assert!(String::from_utf8_lossy(&o.stderr).contains("--out"));
}
