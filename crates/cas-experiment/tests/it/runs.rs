//! Quick-budget runs into temporary directories.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use cas_experiment::{LoadedSpec, ProgressMode, RunError, RunOptions, RunSummary};

fn run(name: &str, dir: &Path, edit: impl FnOnce(&mut RunOptions)) -> RunSummary {
    let mut options = RunOptions {
        quick: true,
        out: Some(dir.to_path_buf()),
        progress: ProgressMode::Quiet,
        argv: vec!["test".into()],
        ..RunOptions::default()
    };
    edit(&mut options);
    cas_experiment::run(&LoadedSpec::resolve(name).unwrap(), &options).unwrap()
}

/// Every file under `dir`, relative, with its bytes.
fn files(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let bytes = fs::read(&path).unwrap();
                out.insert(path.strip_prefix(dir).unwrap().to_path_buf(), bytes);
            }
        }
    }
    out
}

const TRIAL_FILES: [&str; 6] = [
    "episodes.csv",
    "level_optimality.csv",
    "actions_per_level.csv",
    "feedback.csv",
    "policy.csv",
    "done.json",
];

#[test]
fn a_quick_campus_single_run_writes_every_file_of_the_run_directory() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let summary = run("campus-single", &dir, |_| {});
    assert_eq!(summary.run_dir, dir);
    let all = files(&dir);
    let mut expected: Vec<String> = vec![
        // The run directory's lock, empty once the run is over (no holder is named).
        ".lock".into(),
        "manifest.json".into(),
        "config.ron".into(),
        "summary.md".into(),
        "inputs/campus-single.ron".into(),
    ];
    for f in cas_experiment::bundle::DOMAIN_FILES {
        expected.push(format!("inputs/domain/{f}"));
    }
    for t in ["trial-000", "trial-001"] {
        for f in TRIAL_FILES {
            expected.push(format!("trials/{t}/{f}"));
        }
    }
    for f in cas_report::METRICS_FILES {
        expected.push(format!("metrics/{f}"));
    }
    for p in [
        "expected_cost",
        "level_optimality",
        "policy_first",
        "policy_last",
    ] {
        for ext in ["svg", "png"] {
            expected.push(format!("plots/{p}.{ext}"));
        }
    }
    let mut expected: Vec<PathBuf> = expected.into_iter().map(PathBuf::from).collect();
    expected.sort();
    let found: Vec<PathBuf> = all.keys().cloned().collect();
    assert_eq!(found, expected);
    assert!(all[Path::new(".lock")].is_empty());
    // No temporary file or directory is left behind.
    assert!(!found.iter().any(|p| p.to_string_lossy().contains(".tmp")));

    let manifest: serde_json::Value =
        serde_json::from_slice(&all[Path::new("manifest.json")]).unwrap();
    assert_eq!(manifest["experiment"], "campus-single");
    assert_eq!(manifest["status"], "complete");
    assert_eq!(manifest["quick"], true);
    assert_eq!(manifest["trials"], 2);
    assert_eq!(manifest["episodes"], 10);
    assert_eq!(manifest["trial_seeds"][1]["human_stream"], 4);
    assert!(manifest["wall_seconds"].as_f64().unwrap() > 0.0);
    // One episode-start solve per episode: cold in each trial's first (no hint), warm after
    // (one fixed task, so the goals never change); re-plans only after stops.
    let solves = &manifest["solve_ms"];
    assert_eq!(solves["cold"]["count"], 2);
    assert_eq!(solves["warm"]["count"], 18);
    let warm = &solves["warm"];
    let ms = |k: &str| warm[k].as_f64().unwrap();
    assert!(0.0 < ms("min") && ms("min") <= ms("median") && ms("median") <= ms("p90"));
    assert!(ms("p90") <= ms("max") && ms("min") <= ms("mean") && ms("mean") <= ms("max"));
    for key in [
        "git",
        "rustc",
        "target",
        "argv",
        "started_utc",
        "finished_utc",
        "threads",
    ] {
        assert!(manifest.get(key).is_some(), "manifest has `{key}`");
    }
    // config.ron is a spec that repeats the run, with its domain copied into inputs/.
    let config = LoadedSpec::resolve(dir.join("config.ron").to_str().unwrap()).unwrap();
    assert_eq!((config.spec.trials, config.spec.episodes), (2, 10));
    assert_eq!(config.domain_dir().unwrap(), dir.join("inputs/domain"));
    config.load_domain().unwrap();
    assert_eq!(
        all[Path::new("inputs/campus-single.ron")],
        cas_experiment::spec::builtin("campus-single")
            .unwrap()
            .as_bytes()
    );
    // The policy rows carry grid coordinates on the campus.
    let policy = String::from_utf8(all[Path::new("trials/trial-000/policy.csv")].clone()).unwrap();
    assert!(
        policy
            .lines()
            .nth(1)
            .unwrap()
            .starts_with("0,0,\"(0,0)\",0,0,"),
        "{policy}"
    );

    insta::assert_snapshot!("campus_single_quick_summary", summary.summary);
}

#[test]
fn a_quick_campus_random_run_draws_tasks_and_its_summary_is_stable() {
    let tmp = tempfile::tempdir().unwrap();
    let summary = run("campus-random", &tmp.path().join("run"), |_| {});
    let episodes =
        fs::read_to_string(tmp.path().join("run/trials/trial-000/episodes.csv")).unwrap();
    let tasks: std::collections::BTreeSet<(String, String)> = episodes
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_ne!(f[2], f[3], "start ≠ goal");
            (f[2].to_string(), f[3].to_string())
        })
        .collect();
    assert!(tasks.len() > 5, "random tasks: {tasks:?}");
    insta::assert_snapshot!("campus_random_quick_summary", summary.summary);
}

#[test]
fn a_quick_av_run_has_no_grid_and_its_summary_is_stable() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let summary = run("av-passing", &dir, |_| {});
    let policy = fs::read_to_string(dir.join("trials/trial-000/policy.csv")).unwrap();
    let row = policy.lines().nth(1).unwrap();
    assert!(row.contains(",,"), "no row/col for the AV: {row}");
    assert!(!dir.join("plots/policy_first.svg").exists());
    insta::assert_snapshot!("av_passing_quick_summary", summary.summary);
}

/// The files that must not depend on the thread count.
fn deterministic_files(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    files(dir)
        .into_iter()
        .filter(|(p, _)| {
            let s = p.to_string_lossy();
            s.ends_with(".csv") || s == "summary.md" || s.ends_with("done.json")
        })
        .collect()
}

#[test]
fn one_two_and_four_threads_give_byte_identical_results() {
    let tmp = tempfile::tempdir().unwrap();
    // Random tasks exercise the task stream; five trials on two or four threads finish out of
    // order (a pool may have more threads than the machine has cores).
    let budget = |o: &mut RunOptions| {
        o.trials = Some(5);
        o.episodes = Some(4);
    };
    let runs: Vec<(usize, PathBuf)> = [1, 2, 4]
        .into_iter()
        .map(|threads| {
            let dir = tmp.path().join(format!("threads-{threads}"));
            // The runner uses the caller's pool.
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let summary = pool.install(|| run("campus-random", &dir, budget));
            let manifest: serde_json::Value =
                serde_json::from_slice(&fs::read(summary.run_dir.join("manifest.json")).unwrap())
                    .unwrap();
            assert_eq!(
                manifest["threads"], threads,
                "the manifest records the pool's size"
            );
            (threads, dir)
        })
        .collect();
    let reference = deterministic_files(&runs[0].1);
    assert_eq!(reference.len(), 5 * 6 + cas_report::METRICS_FILES.len() + 1);
    for (threads, dir) in &runs[1..] {
        let other = deterministic_files(dir);
        assert_eq!(
            reference.keys().collect::<Vec<_>>(),
            other.keys().collect::<Vec<_>>()
        );
        for (path, bytes) in &reference {
            assert!(
                bytes == &other[path],
                "{} differs between 1 and {threads} threads",
                path.display()
            );
        }
    }
}

#[test]
fn a_different_seed_gives_different_trials() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let budget = |o: &mut RunOptions| {
        o.trials = Some(1);
        o.episodes = Some(5);
    };
    run("av-passing", &a, budget);
    run("av-passing", &b, |o| {
        budget(o);
        o.seed = Some(7);
    });
    let read = |d: &Path| fs::read(d.join("trials/trial-000/episodes.csv")).unwrap();
    assert_ne!(read(&a), read(&b));
}

#[test]
fn an_existing_run_directory_is_not_overwritten_without_force() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let budget = |o: &mut RunOptions| {
        o.trials = Some(1);
        o.episodes = Some(2);
    };
    run("av-passing", &dir, budget);
    let before = files(&dir);
    let options = RunOptions {
        quick: true,
        trials: Some(1),
        episodes: Some(2),
        out: Some(dir.clone()),
        progress: ProgressMode::Quiet,
        ..RunOptions::default()
    };
    let e = cas_experiment::run(&LoadedSpec::resolve("av-passing").unwrap(), &options).unwrap_err();
    assert!(matches!(e, RunError::RunDir(_)), "{e}");
    assert!(e.to_string().contains("--force"), "{e}");
    // Nothing was touched.
    let after = files(&dir);
    assert_eq!(before, after);
    // With force it is replaced.
    run("av-passing", &dir, |o| {
        budget(o);
        o.force = true;
    });
}
