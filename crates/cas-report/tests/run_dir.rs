//! A synthetic run directory (3 trials × 5 episodes, written with the crate's own row types and
//! `TrialWriter`) through `aggregate`, `plot` and `summarize`, with hand-computed expectations.

use std::fs;
use std::path::{Path, PathBuf};

use cas_feedback::Signal;
use cas_report::{
    ActionsPerLevelRow, AggregateOptions, COMPARE_TABLE, CompareRun, EpisodeRow, FeedbackEvent,
    FeedbackRow, LevelOptimalityRow, MissingReason, MissingTrial, PaperReference, PolicyRow,
    ReportError, RunSettings, Subset, TrialWriter, aggregate, aggregate_with, compare, plot,
    summarize, trial_dir_name,
};

const LEVELS: [&str; 4] = ["none", "verified", "supervised", "unsupervised"];

/// Expected cost per trial and episode. Per episode the three trials give:
/// e0 [2,5,5] → 4 ± 1; e1 [1,2,3] → 2 ± 1/√3; e2 [3,3,3] → 3 ± 0; e3 [0,6,6] → 4 ± 2;
/// e4 [10,7,7] → 8 ± 1 (stderr = √(Σ(x−x̄)² / ((n−1)·n))).
const EXPECTED_COST: [[f64; 5]; 3] = [
    [2.0, 1.0, 3.0, 0.0, 10.0],
    [5.0, 2.0, 3.0, 6.0, 7.0],
    [5.0, 3.0, 3.0, 6.0, 7.0],
];

/// (approve, disapprove, override, none) per trial and episode.
const SIGNALS: [[[u64; 4]; 5]; 3] = [
    [
        [2, 1, 0, 1],
        [1, 0, 1, 0],
        [0, 0, 0, 0],
        [1, 0, 0, 2],
        [0, 0, 0, 0],
    ],
    [
        [3, 0, 0, 0],
        [0, 1, 0, 1],
        [1, 0, 0, 0],
        [0, 0, 0, 0],
        [0, 0, 1, 0],
    ],
    [
        [1, 1, 1, 0],
        [2, 0, 0, 0],
        [0, 0, 0, 0],
        [0, 0, 2, 0],
        [0, 0, 0, 0],
    ],
];

/// Action counts per level, per trial and episode. Trial 2's last episode has no action.
const ACTIONS: [[[u64; 4]; 5]; 3] = [
    [
        [1, 2, 0, 1],
        [0, 4, 0, 0],
        [1, 1, 1, 1],
        [0, 0, 0, 4],
        [1, 0, 0, 3],
    ],
    [
        [0, 2, 0, 2],
        [2, 2, 0, 0],
        [1, 1, 1, 1],
        [0, 0, 0, 4],
        [0, 0, 0, 2],
    ],
    [
        [1, 1, 1, 1],
        [1, 3, 0, 0],
        [1, 1, 1, 1],
        [0, 0, 0, 4],
        [0, 0, 0, 0],
    ],
];

/// Level-optimality fraction of `subset` in trial `t`, episode `e`; `None` = empty subset.
fn fraction(t: usize, e: usize, subset: Subset) -> Option<f64> {
    match subset {
        // all: (e + t) / 8 → e0 [0, 1/8, 2/8].
        Subset::All => Some((e + t) as f64 / 8.0),
        Subset::Visited => Some(0.5),
        Subset::Reachable => Some(if e == 4 { 1.0 } else { 0.25 * t as f64 }),
        // obstacle_all: trial 2 has no obstacle state → n = 2.
        Subset::ObstacleAll => (t != 2).then_some(0.5 + 0.25 * t as f64),
        Subset::ObstacleVisited => Some(0.0),
        // obstacle_reachable: empty everywhere in episode 0 → n = 0 there.
        Subset::ObstacleReachable => (e != 0).then_some(1.0),
    }
}

/// The trial's policy on a 3 × 4 grid; cell (0,0) holds three states (two headings at
/// `unsupervised`, one at `none` in the last episode; a tie `verified`/`supervised` in the
/// first), cell (2,3) holds none.
fn policy(t: u32, e: u32) -> Vec<PolicyRow> {
    let mut rows = Vec::new();
    let mut push = |state: String, r: u32, c: u32, level: &str| {
        rows.push(PolicyRow {
            trial: t,
            episode: e,
            state,
            row: Some(r),
            col: Some(c),
            action: "north".into(),
            level: level.into(),
        })
    };
    if e == 0 {
        push("door-n".into(), 0, 0, "supervised");
        push("door-s".into(), 0, 0, "verified");
    } else {
        push("door-n".into(), 0, 0, "unsupervised");
        push("door-s".into(), 0, 0, "none");
        push("door-e".into(), 0, 0, "unsupervised");
    }
    for r in 0..3 {
        for c in 0..4 {
            if (r, c) == (0, 0) || (r, c) == (2, 3) {
                continue;
            }
            let level = if e == 0 {
                LEVELS[(r + c) as usize % 4]
            } else {
                "unsupervised"
            };
            push(format!("s{r}{c}"), r, c, level);
        }
    }
    rows
}

fn write_trial(trials: &Path, t: u32, with_coords: bool) {
    let ti = t as usize % 3; // trials past 2 reuse the data of trial t mod 3
    let mut w = TrialWriter::create(trials.join(trial_dir_name(t)), t).unwrap();
    for e in 0..5usize {
        let [a, d, o, n] = SIGNALS[ti][e];
        w.episode(&EpisodeRow {
            trial: t,
            episode: e as u32,
            start: "mailroom".into(),
            goal: format!("office-{e}"),
            expected_cost: EXPECTED_COST[ti][e],
            realised_cost: EXPECTED_COST[ti][e] + 1.0,
            steps: ACTIONS[ti][e].iter().sum(),
            truncated: (t, e) == (0, 4) || (t, e) == (1, 3),
            signals_approve: a,
            signals_disapprove: d,
            signals_override: o,
            signals_none: n,
            competence_cost: Some(EXPECTED_COST[ti][e] - 0.5),
            steps_at_competence: Some(ACTIONS[ti][e].iter().sum::<u64>().saturating_sub(1)),
        })
        .unwrap();
        for subset in Subset::ALL {
            let f = fraction(ti, e, subset);
            w.level_optimality(&LevelOptimalityRow {
                trial: t,
                episode: e as u32,
                subset,
                fraction: f,
                n_states: if f.is_some() { 8 } else { 0 },
            })
            .unwrap();
        }
        for (l, level) in LEVELS.iter().enumerate() {
            w.actions_per_level(&ActionsPerLevelRow {
                trial: t,
                episode: e as u32,
                level: level.to_string(),
                count: ACTIONS[ti][e][l],
            })
            .unwrap();
        }
        let mut step = 0;
        let mut event = |signal: FeedbackEvent, level: &str, w: &mut TrialWriter| {
            w.feedback(&FeedbackRow {
                trial: t,
                episode: e as u32,
                step,
                state: format!("s{step}"),
                action: "north".into(),
                level: level.into(),
                signal,
            })
            .unwrap();
            step += 1;
        };
        for (signal, count, level) in [
            (FeedbackEvent::Signal(Signal::Approve), a, "verified"),
            (FeedbackEvent::Signal(Signal::Disapprove), d, "verified"),
            (FeedbackEvent::Signal(Signal::Override), o, "supervised"),
            (FeedbackEvent::Signal(Signal::None), n, "supervised"),
        ] {
            for _ in 0..count {
                event(signal, level, &mut w);
            }
        }
        // Gated-exploration answers: only in feedback.csv.
        if (t, e) == (0, 0) {
            event(FeedbackEvent::Grant, "supervised", &mut w);
        }
        if (t, e) == (1, 2) {
            event(FeedbackEvent::Refuse, "unsupervised", &mut w);
        }
    }
    for e in [0, 4] {
        for mut row in policy(t, e) {
            if !with_coords {
                row.row = None;
                row.col = None;
            }
            w.policy(&row).unwrap();
        }
    }
    w.finish_done("{\"trial\": 0}\n").unwrap();
}

/// A run directory with trials 0, 1, 2 under a fresh temporary directory.
fn synthetic_run(with_coords: bool) -> (tempfile::TempDir, PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    let trials = run.join("trials");
    for t in 0..3 {
        write_trial(&trials, t, with_coords);
    }
    (tmp, run)
}

fn read(path: &Path) -> String {
    fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

#[test]
fn aggregate_gives_the_hand_computed_means_and_standard_errors() {
    let (_tmp, run) = synthetic_run(true);
    let agg = aggregate(&run).unwrap();
    assert_eq!(
        agg.trials.iter().map(|t| t.index).collect::<Vec<_>>(),
        [0, 1, 2]
    );
    assert!(agg.missing.is_empty());
    assert_eq!(agg.levels, LEVELS);

    // Exact values print exactly (shortest round-trip floats).
    let text = read(&run.join("metrics/expected_cost.csv"));
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "episode,mean,stderr,n");
    assert_eq!(lines[1], "0,4.0,1.0,3");
    assert_eq!(lines[3], "2,3.0,0.0,3");
    assert_eq!(lines[4], "3,4.0,2.0,3");
    assert_eq!(lines[5], "4,8.0,1.0,3");
    assert_eq!(lines.len(), 6);
    let e1 = &agg.metrics.expected_cost[1];
    assert_eq!(e1.mean, 2.0);
    assert!(close(e1.stderr, 1.0 / 3f64.sqrt()), "{}", e1.stderr);

    let realised = read(&run.join("metrics/realised_cost.csv"));
    assert!(realised.contains("\n0,5.0,1.0,3\n"), "{realised}");
    assert!(realised.contains("\n4,9.0,1.0,3\n"), "{realised}");

    // Cumulative approve+disapprove+override: trials 3,5,5,6,6 / 3,4,5,5,6 / 3,5,5,7,7.
    let c = &agg.metrics.cumulative_signals;
    let want = [
        (3.0, 0.0),
        (14.0 / 3.0, 1.0 / 3.0),
        (5.0, 0.0),
        (6.0, 1.0 / 3f64.sqrt()),
        (19.0 / 3.0, 1.0 / 3.0),
    ];
    for (row, (mean, se)) in c.iter().zip(want) {
        assert!(close(row.mean, mean) && close(row.stderr, se), "{row:?}");
        assert_eq!(row.n, 3);
    }
    // By type, at the last episode: approve 4,4,3; none 3,1,0; grant 1,0,0; refuse 0,1,0.
    let by_type = |signal: FeedbackEvent| {
        agg.metrics
            .cumulative_signals_by_type
            .iter()
            .find(|r| r.episode == 4 && r.signal == signal)
            .unwrap()
            .clone()
    };
    assert!(close(
        by_type(FeedbackEvent::Signal(Signal::Approve)).mean,
        11.0 / 3.0
    ));
    assert!(close(
        by_type(FeedbackEvent::Signal(Signal::None)).mean,
        4.0 / 3.0
    ));
    assert!(close(by_type(FeedbackEvent::Grant).mean, 1.0 / 3.0));
    assert!(close(by_type(FeedbackEvent::Refuse).mean, 1.0 / 3.0));
    assert!(close(by_type(FeedbackEvent::Refuse).stderr, 1.0 / 3.0));
    let types = read(&run.join("metrics/cumulative_signals_by_type.csv"));
    assert!(
        types.starts_with("episode,signal,mean,stderr,n\n0,approve,2.0,"),
        "{types}"
    );
    assert_eq!(types.lines().count(), 1 + 5 * FeedbackEvent::ALL.len());
    // All four signals: the ⊕⊖⊘ count plus ∅, per trial, then averaged.
    let last =
        |rows: &[cas_report::EpisodeStat]| rows.iter().find(|r| r.episode == 4).unwrap().mean;
    assert!(close(
        last(&agg.metrics.cumulative_signals_all),
        last(&agg.metrics.cumulative_signals) + by_type(FeedbackEvent::Signal(Signal::None)).mean
    ));

    // Percent of actions, episode 0: trials 25/50/0/25, 0/50/0/50, 25/25/25/25 → every
    // stderr 25/3; means 50/3, 125/3, 25/3, 100/3.
    let a0: Vec<_> = agg
        .metrics
        .actions_per_level
        .iter()
        .filter(|r| r.episode == 0)
        .collect();
    assert_eq!(
        a0.iter().map(|r| r.level.as_str()).collect::<Vec<_>>(),
        LEVELS
    );
    for (row, mean) in a0
        .iter()
        .zip([50.0 / 3.0, 125.0 / 3.0, 25.0 / 3.0, 100.0 / 3.0])
    {
        assert!(close(row.mean_percent.unwrap(), mean), "{row:?}");
        assert!(close(row.stderr.unwrap(), 25.0 / 3.0), "{row:?}");
        assert_eq!(row.n, 3);
    }
    // Episode 4: trial 2 took no action, so n = 2: unsupervised 75 and 100 → 87.5 ± 12.5.
    let apl = read(&run.join("metrics/actions_per_level.csv"));
    assert!(apl.contains("\n4,unsupervised,87.5,12.5,2\n"), "{apl}");
    assert!(apl.contains("\n4,none,12.5,12.5,2\n"), "{apl}");
    assert!(apl.contains("\n3,unsupervised,100.0,0.0,3\n"), "{apl}");

    // Level-optimality: all at e0 = [0, 1/8, 2/8] → 1/8 ± 1/8·(1/√3).
    let lo = |e: u32, s: Subset| agg.metrics.level_optimality_at(e, s).unwrap().clone();
    let all0 = lo(0, Subset::All);
    assert!(close(all0.mean.unwrap(), 0.125));
    assert!(close(all0.stderr.unwrap(), 0.125 / 3f64.sqrt()));
    assert_eq!(lo(4, Subset::Reachable).mean, Some(1.0));
    assert_eq!(lo(4, Subset::Reachable).stderr, Some(0.0));
    // obstacle_all: trials 0 and 1 only (0.5, 0.75) → 0.625 ± 0.125, n = 2.
    let oa = lo(2, Subset::ObstacleAll);
    assert_eq!((oa.mean, oa.stderr, oa.n), (Some(0.625), Some(0.125), 2));
    // obstacle_reachable is empty in every trial at e0 → empty cells, n = 0.
    let lo_text = read(&run.join("metrics/level_optimality.csv"));
    assert!(
        lo_text.contains("\n0,obstacle_reachable,,,0\n"),
        "{lo_text}"
    );
    assert!(
        lo_text.contains("\n2,obstacle_all,0.625,0.125,2\n"),
        "{lo_text}"
    );
    // Rows sorted by episode, then subset in documented order.
    let subsets: Vec<&str> = lo_text
        .lines()
        .skip(1)
        .take(6)
        .map(|l| l.split(',').nth(1).unwrap())
        .collect();
    assert_eq!(
        subsets,
        [
            "all",
            "visited",
            "reachable",
            "obstacle_all",
            "obstacle_visited",
            "obstacle_reachable"
        ]
    );

    // Truncation and per-trial summaries.
    assert_eq!(
        agg.trials.iter().map(|t| t.truncated).collect::<Vec<_>>(),
        [1, 1, 0]
    );
    assert_eq!(agg.trial_actions[0].percent(0, 1), Some(50.0));
    assert_eq!(agg.trial_actions[2].percent(4, 0), None);
    assert_eq!(agg.policy.grid, Some((3, 4)));
    assert_eq!((agg.policy.first_episode, agg.policy.last_episode), (0, 4));
}

#[test]
fn incomplete_and_absent_trials_are_listed_as_missing_and_not_counted() {
    let (_tmp, run) = synthetic_run(true);
    let trials = run.join("trials");
    // Trial 3 started but did not finish; trial 4 is still in its temporary directory.
    write_trial(&trials, 3, true);
    fs::remove_file(trials.join("trial-003/done.json")).unwrap();
    fs::create_dir(trials.join("trial-004.tmp")).unwrap();
    let agg = aggregate_with(
        &run,
        &AggregateOptions {
            expected_trials: Some(6),
        },
    )
    .unwrap();
    assert_eq!(agg.trials.len(), 3);
    assert_eq!(
        agg.missing,
        [
            MissingTrial {
                index: 3,
                reason: MissingReason::NotDone
            },
            MissingTrial {
                index: 4,
                reason: MissingReason::Partial("trial-004.tmp".into())
            },
            MissingTrial {
                index: 5,
                reason: MissingReason::NoDirectory
            },
        ]
    );
    assert!(agg.metrics.expected_cost.iter().all(|r| r.n == 3));
    // Without the expected count, the largest index seen bounds the range.
    let agg = aggregate(&run).unwrap();
    assert_eq!(
        agg.missing.iter().map(|m| m.index).collect::<Vec<_>>(),
        [3, 4]
    );
    // A gap below a completed trial is missing too.
    fs::remove_dir_all(trials.join("trial-001")).unwrap();
    let agg = aggregate(&run).unwrap();
    assert_eq!(
        agg.missing[0],
        MissingTrial {
            index: 1,
            reason: MissingReason::NoDirectory
        }
    );
    assert_eq!(
        agg.trials.iter().map(|t| t.index).collect::<Vec<_>>(),
        [0, 2]
    );
    let text = summarize(&run, &PaperReference::none("x"), &RunSettings::named("x")).unwrap();
    assert!(
        text.contains("Missing trials (not counted): 1 (no directory), 3 (no done.json), 4 (only trial-004.tmp)."),
        "{text}"
    );
}

#[test]
fn completed_trials_missing_files_are_all_named() {
    let (_tmp, run) = synthetic_run(true);
    fs::remove_file(run.join("trials/trial-001/feedback.csv")).unwrap();
    fs::remove_file(run.join("trials/trial-002/policy.csv")).unwrap();
    match aggregate(&run) {
        Err(ReportError::MissingFiles { missing }) => assert_eq!(
            missing,
            [
                run.join("trials/trial-001/feedback.csv"),
                run.join("trials/trial-002/policy.csv")
            ]
        ),
        other => panic!("{other:?}"),
    }
}

#[test]
fn no_completed_trial_is_an_error() {
    let tmp = tempfile::tempdir().unwrap();
    fs::create_dir_all(tmp.path().join("trials/trial-000")).unwrap();
    let err = aggregate(tmp.path()).unwrap_err();
    assert!(matches!(err, ReportError::NoTrials { .. }), "{err}");
}

fn append(path: &Path, line: &str) {
    let mut text = read(path);
    text.push_str(line);
    fs::write(path, text).unwrap();
}

/// The error's file and line, and its message.
fn row_error(err: ReportError) -> (PathBuf, Option<u64>, String) {
    let shown = err.to_string();
    match err {
        ReportError::Row {
            path,
            line,
            message,
        } => {
            let loc = match line {
                Some(l) => format!("{}:{l}: ", path.display()),
                None => format!("{}: ", path.display()),
            };
            assert!(shown.starts_with(&loc), "{shown}");
            (path, line, message)
        }
        other => panic!("expected a row error, got {other:?}"),
    }
}

#[test]
fn a_malformed_value_names_the_file_line_and_column() {
    let (_tmp, run) = synthetic_run(true);
    let path = run.join("trials/trial-001/episodes.csv");
    // Header = line 1, episodes 0–4 = lines 2–6: the bad row is line 7.
    append(
        &path,
        "1,5,mailroom,office,lots,1.0,3,false,0,0,0,0,1.0,2\n",
    );
    let (p, line, message) = row_error(aggregate(&run).unwrap_err());
    assert_eq!((p, line), (path, Some(7)));
    assert_eq!(message, "column `expected_cost`: invalid float literal");
    assert!(!run.join("metrics").exists(), "nothing is written on error");
}

#[test]
fn more_steps_at_competence_than_steps_is_an_error_at_its_line() {
    let (_tmp, run) = synthetic_run(true);
    let path = run.join("trials/trial-001/episodes.csv");
    append(&path, "1,5,mailroom,office,2.0,1.0,3,false,0,0,0,0,1.0,4\n");
    let (p, line, message) = row_error(aggregate(&run).unwrap_err());
    assert_eq!((p, line), (path, Some(7)));
    assert_eq!(
        message,
        "column `steps_at_competence`: 4 is more than the episode's 3 steps"
    );
}

#[test]
fn episodes_without_the_competence_columns_still_aggregate() {
    // Files written before `competence_cost` and `steps_at_competence` existed: the columns
    // are cut from every trial's episodes.csv; the two metrics files are then empty.
    let (_tmp, run) = synthetic_run(true);
    for t in 0..3 {
        let path = run.join(format!("trials/trial-00{t}/episodes.csv"));
        let old: String = read(&path)
            .lines()
            .map(|l| {
                let cells: Vec<&str> = l.split(',').collect();
                cells[..cells.len() - 2].join(",") + "\n"
            })
            .collect();
        fs::write(&path, old).unwrap();
    }
    let agg = aggregate(&run).unwrap();
    assert!(agg.metrics.competence_cost.is_empty());
    assert!(agg.metrics.steps_at_competence.is_empty());
    assert_eq!(
        read(&run.join("metrics/competence_cost.csv")),
        "episode,mean,stderr,n\n"
    );
    // And with the columns, the metrics hold the trials' means.
    let (_tmp, run) = synthetic_run(true);
    let agg = aggregate(&run).unwrap();
    let first = &agg.metrics.competence_cost[0];
    assert_eq!((first.episode, first.n), (0, 3));
    assert!(!agg.metrics.steps_at_competence.is_empty());
}

#[test]
fn a_ragged_row_names_the_file_and_line() {
    let (_tmp, run) = synthetic_run(true);
    let path = run.join("trials/trial-002/level_optimality.csv");
    // 5 episodes × 6 subsets = lines 2–31.
    append(&path, "2,0,all,0.5\n");
    let (p, line, message) = row_error(aggregate(&run).unwrap_err());
    assert_eq!((p, line), (path, Some(32)));
    assert_eq!(message, "row has 4 fields, expected 5");
}

#[test]
fn a_header_mismatch_is_an_error() {
    let (_tmp, run) = synthetic_run(true);
    let path = run.join("trials/trial-000/actions_per_level.csv");
    let text = read(&path).replacen("trial,episode,level,count", "trial,episode,level,n", 1);
    fs::write(&path, text).unwrap();
    let err = aggregate(&run).unwrap_err();
    // The header is line 1 (docs/output-format.md).
    assert_eq!(
        err.to_string(),
        format!(
            "{}:1: header is `trial,episode,level,n`, expected `trial,episode,level,count`",
            path.display()
        )
    );
    match err {
        ReportError::Header {
            path: p,
            expected,
            found,
        } => {
            assert_eq!(p, path);
            assert_eq!(expected, "trial,episode,level,count");
            assert_eq!(found, "trial,episode,level,n");
        }
        other => panic!("{other:?}"),
    }
    // An empty file has no header either.
    fs::write(&path, "").unwrap();
    assert!(matches!(
        aggregate(&run).unwrap_err(),
        ReportError::Header { .. }
    ));
}

/// Replaces the first occurrence of `from` on line `line` (1-based) of `path`.
fn edit_line(path: &Path, line: usize, from: &str, to: &str) {
    let text = read(path);
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    assert!(lines[line - 1].contains(from), "{}", lines[line - 1]);
    lines[line - 1] = lines[line - 1].replacen(from, to, 1);
    fs::write(path, lines.join("\n") + "\n").unwrap();
}

#[test]
fn inconsistent_rows_are_errors_at_their_line() {
    // Episode out of order.
    let (_tmp, run) = synthetic_run(true);
    let path = run.join("trials/trial-000/episodes.csv");
    edit_line(&path, 3, "0,1,", "0,2,");
    let (p, line, message) = row_error(aggregate(&run).unwrap_err());
    assert_eq!((p, line), (path, Some(3)));
    assert!(
        message.contains("episode 2 where episode 1 was expected"),
        "{message}"
    );

    // Wrong trial index for the directory.
    let (_tmp, run) = synthetic_run(true);
    let path = run.join("trials/trial-001/policy.csv");
    edit_line(&path, 2, "1,0,", "7,0,");
    let (p, line, message) = row_error(aggregate(&run).unwrap_err());
    assert_eq!((p, line), (path, Some(2)));
    assert!(
        message.contains("trial is 7, but the directory is trial 1"),
        "{message}"
    );

    // An unknown level.
    let (_tmp, run) = synthetic_run(true);
    let path = run.join("trials/trial-002/feedback.csv");
    edit_line(&path, 2, "verified", "trusted");
    let (p, line, message) = row_error(aggregate(&run).unwrap_err());
    assert_eq!((p, line), (path, Some(2)));
    assert!(message.contains("unknown level `trusted`"), "{message}");

    // A fraction where the subset is empty.
    let (_tmp, run) = synthetic_run(true);
    let path = run.join("trials/trial-000/level_optimality.csv");
    edit_line(&path, 7, ",,0", ",0.5,0"); // episode 0, obstacle_reachable
    let (p, line, message) = row_error(aggregate(&run).unwrap_err());
    assert_eq!((p, line), (path, Some(7)));
    assert!(
        message.contains("must be empty when n_states is 0"),
        "{message}"
    );

    // Levels out of order in one episode.
    let (_tmp, run) = synthetic_run(true);
    let path = run.join("trials/trial-001/actions_per_level.csv");
    edit_line(&path, 7, "verified", "supervised"); // episode 1's second row
    let (p, line, message) = row_error(aggregate(&run).unwrap_err());
    assert_eq!((p, line), (path, Some(7)));
    assert!(
        message.contains("episode 1 lists levels [none, supervised, supervised, unsupervised]"),
        "{message}"
    );
}

#[test]
fn feedback_events_must_match_the_episode_counts() {
    let (_tmp, run) = synthetic_run(true);
    let path = run.join("trials/trial-001/feedback.csv");
    // Trial 1, episode 0 has 3 approvals: turn one into a disapproval.
    edit_line(&path, 2, "approve", "disapprove");
    let (p, line, message) = row_error(aggregate(&run).unwrap_err());
    assert_eq!((p, line), (path, None));
    assert!(
        message.starts_with("episode 0: 2 `approve` events, but ")
            && message.ends_with("episodes.csv says signals_approve = 3"),
        "{message}"
    );
}

fn metrics_bytes(run: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out: Vec<(String, Vec<u8>)> = fs::read_dir(run.join("metrics"))
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    out.sort();
    out
}

#[test]
fn re_aggregation_is_byte_identical() {
    let (_tmp, run) = synthetic_run(true);
    let paper = PaperReference::campus_single();
    aggregate(&run).unwrap();
    let first = metrics_bytes(&run);
    let summary = summarize(&run, &paper, &RunSettings::named("campus-single")).unwrap();
    assert_eq!(
        first.len(),
        cas_report::METRICS_FILES.len(),
        "every metrics file and no temporary file left"
    );
    aggregate(&run).unwrap();
    assert_eq!(metrics_bytes(&run), first);
    assert_eq!(
        summarize(&run, &paper, &RunSettings::named("campus-single")).unwrap(),
        summary
    );
    assert_eq!(read(&run.join("summary.md")), summary);
    // An independent run directory with the same trials gives the same bytes.
    let (_tmp2, run2) = synthetic_run(true);
    aggregate(&run2).unwrap();
    assert_eq!(metrics_bytes(&run2), first);
    assert_eq!(
        summarize(&run2, &paper, &RunSettings::named("campus-single")).unwrap(),
        summary
    );
}

fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR");
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    (w, h)
}

#[test]
fn plots_are_valid_png_and_svg_with_the_band_explained() {
    let (_tmp, run) = synthetic_run(true);
    aggregate(&run).unwrap();
    let settings = RunSettings {
        experiment: "campus-single".into(),
        brief: "κ₀ kappa.ron, gated (stationary, T 1), ε 0.05, seed 2020".into(),
        ..RunSettings::default()
    };
    let out = plot(&run, &settings).unwrap();
    assert!(out.skipped.is_empty(), "{:?}", out.skipped);
    let plots = run.join("plots");
    let stems = [
        "expected_cost",
        "level_optimality",
        "policy_first",
        "policy_last",
    ];
    let mut want: Vec<PathBuf> = Vec::new();
    for stem in stems {
        want.push(plots.join(format!("{stem}.svg")));
        want.push(plots.join(format!("{stem}.png")));
    }
    assert_eq!(out.written, want);
    let mut names: Vec<String> = fs::read_dir(&plots)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names.len(), 8, "no temporary file left: {names:?}");

    // A 64-pixel header (title and settings) above each chart; two panels for level-optimality.
    for (stem, size) in [
        ("expected_cost", (1000, 664)),
        ("level_optimality", (1000, 964)),
    ] {
        let (w, h) = png_size(&fs::read(plots.join(format!("{stem}.png"))).unwrap());
        assert_eq!((w, h), size, "{stem}");
    }
    // 3 × 4 grid: cell = min(1000/4, 800/3).clamp(4, 40) = 40; the legend is 340 wide.
    let (w, h) = png_size(&fs::read(plots.join("policy_first.png")).unwrap());
    assert_eq!(w, 20 + 4 * 40 + 20 + 340);
    assert!(h >= 64 + 10 + 3 * 40 + 20, "{h}");

    let subtitle = "κ₀ kappa.ron, gated (stationary, T 1), ε 0.05, seed 2020 · mean ± \
                    standard error over 3 trials";
    let svg = read(&plots.join("expected_cost.svg"));
    assert!(svg.starts_with("<svg"), "{}", &svg[..80]);
    assert!(svg.contains("campus-single: expected cost per episode"));
    assert!(svg.contains(subtitle));
    assert!(svg.trim_end().ends_with("</svg>"));
    let svg = read(&plots.join("level_optimality.svg"));
    assert!(svg.starts_with("<svg"));
    for label in [
        "campus-single: level-optimality and cumulative feedback signals",
        subtitle,
        "all states",
        "visited states",
        "reachable states",
        "level-optimal states (%)",
        "cumulative signals",
        "⊕ ⊖ ⊘ (approve, disapprove, override)",
        "all four signals (∅ included)",
    ] {
        assert!(svg.contains(label), "missing {label}");
    }
    let svg = read(&plots.join("policy_last.svg"));
    assert!(svg.contains("campus-single: policy at episode 4, trial 0"));
    assert!(svg.contains("action and level per cell"));
    for (i, l) in LEVELS.iter().enumerate() {
        assert!(svg.contains(&format!("{i}: {l}")), "legend for {l}");
    }
}

#[test]
fn policy_maps_are_skipped_without_coordinates() {
    let (_tmp, run) = synthetic_run(true);
    aggregate(&run).unwrap();
    plot(&run, &RunSettings::named("x")).unwrap();
    assert!(run.join("plots/policy_first.png").exists());
    // The same run on a non-grid domain: the stale maps go, with a note.
    let (_tmp2, run2) = synthetic_run(false);
    fs::rename(run.join("plots"), run2.join("plots")).unwrap();
    aggregate(&run2).unwrap();
    let out = plot(&run2, &RunSettings::named("x")).unwrap();
    assert_eq!(out.written.len(), 4);
    assert_eq!(out.skipped.len(), 1);
    assert!(out.skipped[0].contains("no row/col"), "{}", out.skipped[0]);
    assert!(!run2.join("plots/policy_first.png").exists());
    assert!(!run2.join("plots/policy_last.svg").exists());
    let text = summarize(
        &run2,
        &PaperReference::none("av-like"),
        &RunSettings::named("av-like"),
    )
    .unwrap();
    assert!(
        text.contains("Skipped: trial 0's `policy.csv` has no `row`/`col`"),
        "{text}"
    );
}

/// A policy row of 60000 made `cas plot` abort allocating the image, and one of 4294967295
/// wrapped `row + 1` to an empty grid ("the 0 × 0 grid", exit 0): both are now too large to
/// draw, said so in the plot notes and the summary.
#[test]
fn policy_maps_of_absurd_grids_are_skipped_not_allocated() {
    for (row, rows) in [("60000", "60001"), ("4294967295", "4294967296")] {
        let (_tmp, run) = synthetic_run(true);
        let path = run.join("trials/trial-000/policy.csv");
        let text = read(&path);
        let second = text.lines().nth(1).unwrap().to_string();
        let mut fields: Vec<&str> = second.split(',').collect();
        fields[3] = row;
        fs::write(&path, text.replacen(&second, &fields.join(","), 1)).unwrap();
        aggregate(&run).unwrap();
        let out = plot(&run, &RunSettings::named("x")).unwrap();
        let why = format!(
            "trial 0's policy.csv spans a {rows} × 4 grid, more than a policy map draws (at most \
             2000 rows, 2000 columns and 1000000 cells)"
        );
        assert_eq!(out.skipped, [format!("policy_first, policy_last: {why}")]);
        assert!(!run.join("plots/policy_first.png").exists());
        let text = summarize(&run, &PaperReference::none("x"), &RunSettings::named("x")).unwrap();
        assert!(
            text.contains(&format!("Skipped: {why}, so no policy map is drawn.")),
            "{text}"
        );
    }
}

/// A stray `trials/trial-4000000000/` listed four billion missing trials (and u32::MAX + 1
/// wrapped): the list is capped and the rest counted.
#[test]
fn a_stray_huge_trial_index_lists_a_capped_count_of_missing_trials() {
    for index in [4_000_000_000u64, u64::from(u32::MAX)] {
        let (_tmp, run) = synthetic_run(true);
        fs::create_dir(run.join(format!("trials/trial-{index}"))).unwrap();
        let agg = aggregate(&run).unwrap();
        assert_eq!(agg.missing.len(), cas_report::MAX_MISSING_LISTED);
        assert_eq!(agg.missing[0].index, 3);
        assert_eq!(agg.missing_count, index + 1 - 3);
        let text = summarize(&run, &PaperReference::none("x"), &RunSettings::named("x")).unwrap();
        let more = index + 1 - 3 - cas_report::MAX_MISSING_LISTED as u64;
        assert!(
            text.contains(&format!("102 (no directory) and {more} more.")),
            "{text}"
        );
    }
}

#[test]
fn plot_needs_metrics() {
    let (_tmp, run) = synthetic_run(true);
    let err = plot(&run, &RunSettings::named("x")).unwrap_err();
    match err {
        ReportError::Io { path, .. } => assert_eq!(path, run.join("metrics/expected_cost.csv")),
        other => panic!("{other:?}"),
    }
}

#[test]
fn summary_snapshot_campus_single() {
    let (_tmp, run) = synthetic_run(true);
    let settings = RunSettings {
        experiment: "campus-single".into(),
        brief: "κ₀ kappa.ron, gated (stationary, T 1), ε 0.05, seed 2020".into(),
        settings: vec![
            ("κ₀ file".into(), "`kappa.ron`".into()),
            ("Human ε".into(), "0.05".into()),
        ],
        experiments_doc: Some("../../../docs/experiments.md".into()),
        cost_by_start: false,
    };
    let text = summarize(&run, &PaperReference::campus_single(), &settings).unwrap();
    insta::assert_snapshot!("summary_campus_single", text);
}

#[test]
fn summary_compares_with_the_other_papers_values() {
    let (_tmp, run) = synthetic_run(true);
    let text = summarize(
        &run,
        &PaperReference::campus_random(),
        &RunSettings::named("campus-random"),
    )
    .unwrap();
    assert!(text.contains("≈95% at episode 150 (not reached in this run); ≈100% at episode 450 (not reached in this run)"), "{text}");
    assert!(text.contains("[paper: ≈375]"), "{text}");
    // No Table 1 brackets outside campus-single.
    assert!(!text.contains("[12.5]"), "{text}");
    let text = summarize(
        &run,
        &PaperReference::av_passing(),
        &RunSettings::named("av-passing"),
    )
    .unwrap();
    assert!(
        text.contains("| all | 62.5 ± 7.2 | 3 | ≈90% (plateau) |"),
        "{text}"
    );
    assert!(text.contains("[paper: <60]"), "{text}");
}

/// A minimal one-trial run of `n` episodes: every episode takes one action per level, except
/// that level-optimality over all states rises by 0.5% per episode.
fn long_run(n: u32) -> (tempfile::TempDir, PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().to_path_buf();
    let mut w = TrialWriter::create(run.join("trials/trial-000"), 0).unwrap();
    for e in 0..n {
        w.episode(&EpisodeRow {
            trial: 0,
            episode: e,
            start: "a".into(),
            goal: "b".into(),
            expected_cost: 1.0,
            realised_cost: 1.0,
            steps: 4,
            truncated: false,
            signals_approve: 1,
            signals_disapprove: 0,
            signals_override: 0,
            signals_none: 0,
            competence_cost: None,
            steps_at_competence: None,
        })
        .unwrap();
        for subset in Subset::ALL {
            w.level_optimality(&LevelOptimalityRow {
                trial: 0,
                episode: e,
                subset,
                fraction: Some(if subset == Subset::All {
                    f64::from(e) / 200.0
                } else {
                    1.0
                }),
                n_states: 10,
            })
            .unwrap();
        }
        for level in LEVELS {
            w.actions_per_level(&ActionsPerLevelRow {
                trial: 0,
                episode: e,
                level: level.into(),
                count: 1,
            })
            .unwrap();
        }
        w.feedback(&FeedbackRow {
            trial: 0,
            episode: e,
            step: 0,
            state: "a".into(),
            action: "go".into(),
            level: "verified".into(),
            signal: FeedbackEvent::Signal(Signal::Approve),
        })
        .unwrap();
    }
    for e in [0, n - 1] {
        w.policy(&PolicyRow {
            trial: 0,
            episode: e,
            state: "a".into(),
            row: None,
            col: None,
            action: "go".into(),
            level: "none".into(),
        })
        .unwrap();
    }
    w.finish_done("{}").unwrap();
    (tmp, run)
}

#[test]
fn summary_shows_the_papers_checkpoints_that_exist() {
    let (_tmp, run) = long_run(160);
    let text = summarize(
        &run,
        &PaperReference::campus_single(),
        &RunSettings::named("campus-single"),
    )
    .unwrap();
    for row in [
        "| 0 | 1 | 25.0 ± 0.0 [12.5] | 25.0 ± 0.0 [45.8] | 25.0 ± 0.0 [0.0] | 25.0 ± 0.0 [41.7] |",
        "| 25 | 1 | 25.0 ± 0.0 [25.0] | 25.0 ± 0.0 [12.5] | 25.0 ± 0.0 [50.0] | 25.0 ± 0.0 [12.5] |",
        "| 100 | 1 | 25.0 ± 0.0 [18.2] | 25.0 ± 0.0 [0.0] | 25.0 ± 0.0 [0.0] | 25.0 ± 0.0 [81.8] |",
        "| 150 | 1 | 25.0 ± 0.0 [12.5] | 25.0 ± 0.0 [0.0] | 25.0 ± 0.0 [0.0] | 25.0 ± 0.0 [87.5] |",
        "| 159 | 1 | 25.0 ± 0.0 | 25.0 ± 0.0 | 25.0 ± 0.0 | 25.0 ± 0.0 |",
        "| 159 | 25.0 | 25.0 | 25.0 | 25.0 |",
        // 159/200 = 79.5%; at episode 150, 75%.
        "| all | 79.5 ± 0.0 | 1 | ≈90% at episode 150 (this run there: 75.0 ± 0.0) |",
        "| reachable | 100.0 ± 0.0 | 1 | ≈100% at episode 150 (this run there: 100.0 ± 0.0) |",
        "over 1 trial: **160.0 ± 0.0** counting all four",
        "[paper: ≈275]; **160.0 ± 0.0** counting ⊕ ⊖ ⊘ only.",
    ] {
        assert!(text.contains(row), "missing `{row}` in\n{text}");
    }
    assert_eq!(
        text.matches("\n| 25 |").count(),
        2,
        "both tables have episode 25"
    );

    // At exactly episode 150 the paper's value sits beside the last episode's.
    let (_tmp, run) = long_run(151);
    let text = summarize(
        &run,
        &PaperReference::campus_single(),
        &RunSettings::named("campus-single"),
    )
    .unwrap();
    assert!(
        text.contains("| all | 75.0 ± 0.0 | 1 | ≈90% at episode 150 |"),
        "{text}"
    );
    assert!(!text.contains("| 151 |"));
}

#[test]
fn plot_rejects_non_finite_metrics() {
    let (_tmp, run) = synthetic_run(true);
    aggregate(&run).unwrap();
    let path = run.join("metrics/expected_cost.csv");
    edit_line(&path, 3, "1,2.0,", "1,NaN,");
    let (p, line, message) = row_error(plot(&run, &RunSettings::named("x")).unwrap_err());
    assert_eq!((p, line), (path, Some(3)));
    assert_eq!(message, "a value is not finite");
}

#[test]
fn a_start_redrawn_every_episode_gets_its_own_cost_curve_and_table() {
    let (_tmp, run) = synthetic_run(true);
    aggregate(&run).unwrap();
    let settings = RunSettings {
        cost_by_start: true,
        ..RunSettings::named("av-like")
    };
    let out = plot(&run, &settings).unwrap();
    let png = run.join("plots/expected_cost_by_start.png");
    assert!(out.written.contains(&png), "{:?}", out.written);
    assert_eq!(png_size(&fs::read(&png).unwrap()), (1000, 664));
    let svg = read(&run.join("plots/expected_cost_by_start.svg"));
    assert!(svg.contains("av-like: expected cost per start, by visit"));
    assert!(svg.contains("mailroom"));
    // Every episode starts at the mailroom: first visit episode 0, last episode 4.
    let text = summarize(&run, &PaperReference::none("av-like"), &settings).unwrap();
    assert!(
        text.contains("| mailroom | 3 | 4.00 ± 1.00 | 8.00 ± 1.00 |"),
        "{text}"
    );
    // Rebuilt without it, the stale figure goes.
    plot(&run, &RunSettings::named("av-like")).unwrap();
    assert!(!png.exists());
    assert!(!run.join("plots/expected_cost_by_start.svg").exists());
}

#[test]
fn compare_writes_one_table_row_and_one_line_per_run() {
    let (_a, first) = synthetic_run(true);
    let (_b, second) = long_run(12);
    aggregate(&first).unwrap();
    aggregate(&second).unwrap();
    let out_tmp = tempfile::tempdir().unwrap();
    let out = out_tmp.path().join("cmp");
    let runs = [
        CompareRun {
            label: "synthetic".into(),
            dir: first.clone(),
        },
        CompareRun {
            label: "long".into(),
            dir: second.clone(),
        },
    ];
    let written = compare(&runs, &out).unwrap().written;
    assert_eq!(
        written,
        [
            out.join(COMPARE_TABLE),
            out.join("compare.svg"),
            out.join("compare.png")
        ]
    );
    assert_eq!(
        png_size(&fs::read(out.join("compare.png")).unwrap()),
        (1600, 1064)
    );
    let table = read(&out.join(COMPARE_TABLE));
    let rows: Vec<&str> = table.lines().filter(|l| l.starts_with("| ")).collect();
    // The header, then one row per run in the order given, each at its own last episode.
    assert_eq!(rows.len(), 3, "{table}");
    assert!(rows[1].starts_with("| synthetic | "), "{table}");
    assert!(
        rows[1].contains(" | 4 | 3 | "),
        "last episode 4, 3 trials: {table}"
    );
    assert!(rows[2].starts_with("| long | "), "{table}");
    assert!(
        rows[2].contains(" | 11 | 1 | "),
        "last episode 11, 1 trial: {table}"
    );
    // The long run records no cost under λᴴ: its last cell is a dash.
    assert!(rows[2].ends_with("| — |"), "{table}");
    let svg = read(&out.join("compare.svg"));
    assert!(
        svg.contains("\nsynthetic\n") && svg.contains("\nlong\n"),
        "legend names both runs"
    );
}

#[test]
fn compare_refuses_twin_labels_and_runs_without_metrics_before_writing() {
    let (_a, run) = synthetic_run(true);
    aggregate(&run).unwrap();
    let out_tmp = tempfile::tempdir().unwrap();
    let out = out_tmp.path().join("cmp");
    let twin = |label: &str| CompareRun {
        label: label.into(),
        dir: run.clone(),
    };
    let err = compare(&[twin("a"), twin("a")], &out)
        .unwrap_err()
        .to_string();
    assert!(err.contains("the label `a` is also the label of"), "{err}");

    let (_b, bare) = synthetic_run(true); // trials only, never aggregated
    let err = compare(
        &[
            twin("a"),
            CompareRun {
                label: "b".into(),
                dir: bare.clone(),
            },
        ],
        &out,
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.starts_with(&bare.join("metrics/expected_cost.csv").display().to_string()),
        "{err}"
    );
    let err = compare(&[], &out).unwrap_err().to_string();
    assert!(err.contains("no run to compare"), "{err}");
    assert!(!out.exists(), "nothing is written on error");
}
