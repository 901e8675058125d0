//! `feedback_log` / `--feedback-log`: every trial's agent learns from a recorded log before its
//! first episode; the run keeps a copy, so its config.ron repeats it.

use std::fs;
use std::path::Path;

use cas_agent::feedback_log::{Answer, FeedbackLogWriter, HumanKind, RecordContext, record_of};
use cas_experiment::{DomainBundle, LoadedSpec, ProgressMode, RunOptions};
use cas_feedback::Signal;

fn options(dir: &Path) -> RunOptions {
    RunOptions {
        trials: Some(2),
        episodes: Some(3),
        out: Some(dir.to_path_buf()),
        progress: ProgressMode::Quiet,
        argv: vec!["test".into()],
        ..RunOptions::default()
    }
}

/// A log of a person who approved `open` at verified twenty times at every blue closed door of
/// building b1 and granted supervised there.
fn write_log(path: &Path) -> usize {
    let bundle = DomainBundle::bundled_campus().unwrap();
    let dm = bundle.base_model();
    let levels = bundle.levels();
    let open = dm.action_id("open").unwrap();
    let (verified, supervised) = (
        levels.level("verified").unwrap(),
        levels.level("supervised").unwrap(),
    );
    let mut w = FeedbackLogWriter::append(path).unwrap();
    let mut n = 0;
    let operator = RecordContext {
        dm,
        levels,
        human: HumanKind::Operator,
        at: (0, 0, None),
    };
    for i in 0..dm.n_states() {
        let s = cas_domain::StateId::new(i);
        let f = |name| dm.feature(s, name);
        if f("door") != Some("closed") || f("color") != Some("blue") || f("region") != Some("b1") {
            continue;
        }
        for k in 0..20 {
            let context = RecordContext {
                at: (0, 0, Some(k)),
                ..operator
            };
            let r = record_of(&context, s, open, verified, Answer::Signal(Signal::Approve));
            w.write(&r).unwrap();
            n += 1;
        }
        let context = RecordContext {
            at: (0, 0, Some(20)),
            ..operator
        };
        let r = record_of(&context, s, open, supervised, Answer::Permission(true));
        w.write(&r).unwrap();
        n += 1;
    }
    n
}

fn csv(dir: &Path, file: &str) -> Vec<u8> {
    fs::read(dir.join("trials/trial-000").join(file)).unwrap()
}

#[test]
fn a_feedback_log_warm_starts_every_trial_and_the_run_repeats_from_its_config() {
    let tmp = tempfile::tempdir().unwrap();
    let log = tmp.path().join("session.jsonl");
    assert!(write_log(&log) > 0);
    let loaded = LoadedSpec::resolve("campus-single").unwrap();
    let plain = cas_experiment::run(&loaded, &options(&tmp.path().join("plain"))).unwrap();
    let warm_dir = tmp.path().join("warm");
    let warm = cas_experiment::run(
        &loaded,
        &RunOptions {
            feedback_log: Some(log.clone()),
            ..options(&warm_dir)
        },
    )
    .unwrap();
    // The copy is verbatim and config.ron points at it.
    assert_eq!(
        fs::read(warm_dir.join("inputs/feedback-log.jsonl")).unwrap(),
        fs::read(&log).unwrap()
    );
    let config = fs::read_to_string(warm_dir.join("config.ron")).unwrap();
    assert!(
        config.contains("feedback_log: Some(\"inputs/feedback-log.jsonl\")"),
        "{config}"
    );
    let plain_config = fs::read_to_string(plain.run_dir.join("config.ron")).unwrap();
    assert!(!plain_config.contains("feedback_log"), "{plain_config}");
    // The warm-started agent starts from a different κ₀ and λ̂, so its first plan differs.
    assert_ne!(
        csv(&plain.run_dir, "episodes.csv"),
        csv(&warm.run_dir, "episodes.csv")
    );
    // `cas experiment RUN/config.ron` repeats the run, log included.
    let again_dir = tmp.path().join("again");
    let again = cas_experiment::run(
        &LoadedSpec::resolve(warm_dir.join("config.ron").to_str().unwrap()).unwrap(),
        &options(&again_dir),
    )
    .unwrap();
    for f in [
        "episodes.csv",
        "level_optimality.csv",
        "feedback.csv",
        "policy.csv",
    ] {
        assert_eq!(csv(&warm.run_dir, f), csv(&again.run_dir, f), "{f}");
    }
}

#[test]
fn a_bad_feedback_log_is_refused_with_its_line_before_anything_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    let log = tmp.path().join("bad.jsonl");
    write_log(&log);
    let text = fs::read_to_string(&log).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    lines[2] = lines[2].replace("\"level\":\"verified\"", "\"level\":\"autopilot\"");
    fs::write(&log, lines.join("\n") + "\n").unwrap();
    let loaded = LoadedSpec::resolve("campus-single").unwrap();
    let out = tmp.path().join("run");
    let e = cas_experiment::run(
        &loaded,
        &RunOptions {
            feedback_log: Some(log.clone()),
            ..options(&out)
        },
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with(&format!("feedback log: {}:3: ", log.display())),
        "{e}"
    );
    assert!(e.contains("autopilot"), "{e}");
    assert!(!out.exists(), "nothing is written for a refused log");
    let missing = tmp.path().join("missing.jsonl");
    let e = cas_experiment::run(
        &loaded,
        &RunOptions {
            feedback_log: Some(missing.clone()),
            ..options(&out)
        },
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with(&format!("feedback log: {}: ", missing.display())),
        "{e}"
    );
}
