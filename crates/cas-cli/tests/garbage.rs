//! Every `cas` subcommand fed garbage: a non-zero exit, a message on stderr, never a panic.

use std::fs;
use std::path::Path;
mod common;
use common::cas_in;

/// Runs `cas args…` in `cwd` and asserts a clean failure: non-zero exit other than 101 (a panic),
/// a non-empty stderr, no "panicked" in it. Returns stderr.
fn fails_cleanly(cwd: &Path, args: &[&str]) -> String {
    let o = cas_in(cwd, args);
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!o.status.success(), "cas {args:?} succeeded on garbage");
    assert_ne!(
        o.status.code(),
        Some(101),
        "cas {args:?} panicked: {stderr}"
    );
    assert!(
        o.status.code().is_some(),
        "cas {args:?} was killed by a signal: {stderr}"
    );
    assert!(
        !stderr.contains("panicked"),
        "cas {args:?} panicked: {stderr}"
    );
    assert!(
        !stderr.trim().is_empty(),
        "cas {args:?} failed without a message"
    );
    stderr
}

/// A scratch directory holding garbage files of every kind.
fn garbage() -> tempfile::TempDir {
    let t = tempfile::tempdir().unwrap();
    let p = t.path();
    let junk = "\u{0}\u{1}garbage ((( ]]] é\u{fffd} 1e999 -0 NaN\n\t\r\n";
    fs::write(p.join("g.tra"), junk).unwrap();
    fs::write(p.join("g.lab"), junk).unwrap();
    fs::write(p.join("g.trew"), junk).unwrap();
    fs::write(p.join("bin.tra"), [0xff_u8, 0xfe, 0x00, 0x80, 0x0a, 0xc3]).unwrap();
    fs::write(p.join("spec.ron"), junk).unwrap();
    fs::write(p.join("empty.ron"), "").unwrap();
    // A domain directory whose six files are all garbage.
    let dom = p.join("dom");
    fs::create_dir(&dom).unwrap();
    for f in [
        "domain.ron",
        "levels.ron",
        "kappa.ron",
        "feedback.ron",
        "cas.ron",
        "human.ron",
    ] {
        fs::write(dom.join(f), junk).unwrap();
    }
    fs::create_dir(p.join("emptydir")).unwrap();
    // A run directory with garbage where the manifest and trials should be.
    let run = p.join("run");
    fs::create_dir_all(run.join("trials/trial-0")).unwrap();
    fs::write(run.join("manifest.json"), junk).unwrap();
    fs::write(run.join("config.ron"), junk).unwrap();
    fs::write(run.join("trials/trial-0/episodes.csv"), junk).unwrap();
    t
}

#[test]
fn solve_on_garbage() {
    let t = garbage();
    let p = t.path();
    for args in [
        &["solve", "g.tra", "--labels", "g.lab"][..],
        &["solve", "g.tra", "--labels", "g.lab", "--costs", "g.trew"],
        &["solve", "bin.tra", "--labels", "g.lab"],
        &["solve", "g.tra"],
        &["solve", "missing.tra", "--labels", "missing.lab"],
        &["solve", "dom"],
        &["solve", "emptydir"],
        &["solve", "dom", "--lambda", "truth"],
        &["solve", "dom", "--precision", "-1"],
        &["solve", "dom", "--method", "nonsense"],
        &["solve"],
    ] {
        fails_cleanly(p, args);
    }
}

#[test]
fn inspect_on_garbage() {
    let t = garbage();
    let p = t.path();
    for args in [
        &["inspect", "dom"][..],
        &["inspect", "emptydir"],
        &["inspect", "g.tra"],
        &["inspect", "does-not-exist"],
        &["inspect"],
    ] {
        fails_cleanly(p, args);
    }
}

#[test]
fn experiment_on_garbage() {
    let t = garbage();
    let p = t.path();
    for args in [
        &["experiment", "spec.ron", "--out", "o1"][..],
        &["experiment", "empty.ron", "--out", "o2"],
        &["experiment", "./missing.ron", "--out", "o3"],
        &["experiment", "no-such-experiment", "--out", "o4"],
        &["experiment", "campus-single", "--trials", "-3"],
        &["experiment", "campus-single", "--bogus-flag"],
        &["experiment"],
    ] {
        fails_cleanly(p, args);
    }
}

#[test]
fn aggregate_and_plot_on_garbage() {
    let t = garbage();
    let p = t.path();
    for cmd in ["aggregate", "plot"] {
        for dir in ["emptydir", "run", "dom", "g.tra", "does-not-exist"] {
            fails_cleanly(p, &[cmd, dir]);
        }
        fails_cleanly(p, &[cmd]);
    }
}

#[test]
fn unknown_subcommands_and_flags() {
    let t = garbage();
    let p = t.path();
    for args in [
        &["frobnicate"][..],
        &["--no-such-flag"],
        &["solve", "dom", "--no-such-flag"],
        &["inspect", "dom", "--no-such-flag"],
        &["aggregate", "run", "--no-such-flag"],
        &["plot", "run", "--no-such-flag"],
        &["experiment", "campus-single", "--threads", "many"],
    ] {
        fails_cleanly(p, args);
    }
}

#[test]
fn operate_on_garbage() {
    let t = garbage();
    let p = t.path();
    let sim = ["--simulated", "--out"];
    for args in [
        &["operate", "dom", sim[0], sim[1], "o1"][..],
        &["operate", "emptydir", sim[0], sim[1], "o2"],
        &["operate", "spec.ron", sim[0], sim[1], "o3"],
        &["operate", "no-such-experiment", sim[0], sim[1], "o4"],
        &[
            "operate",
            "campus-single",
            "--start",
            "zz",
            sim[0],
            sim[1],
            "o5",
        ],
        &[
            "operate",
            "campus-single",
            "--location",
            "x",
            sim[0],
            sim[1],
            "o6",
        ],
        &[
            "operate",
            "campus-single",
            "--max-steps",
            "0",
            sim[0],
            sim[1],
            "o7",
        ],
        &[
            "operate",
            "campus-single",
            "--feedback-log",
            "g.tra",
            sim[0],
            sim[1],
            "o8",
        ],
        &[
            "operate",
            "campus-single",
            "--feedback-log",
            "missing.jsonl",
            sim[0],
            sim[1],
            "o9",
        ],
        &[
            "operate",
            "campus-single",
            "--replay",
            "bin.tra",
            "--out",
            "o10",
        ],
        &[
            "operate",
            "campus-single",
            "--replay",
            "g.tra",
            "--simulated",
        ],
        &["operate", "campus-single", "--fallback", "stop"],
        &["operate", "campus-single", "--out", "o11"],
        &["operate"],
    ] {
        fails_cleanly(p, args);
    }
    // A garbage log is reported by file and line.
    let stderr = fails_cleanly(
        p,
        &[
            "operate",
            "campus-single",
            "--feedback-log",
            "g.tra",
            sim[0],
            sim[1],
            "o12",
        ],
    );
    assert!(
        stderr.starts_with("error: g.tra:1: not a feedback record: "),
        "{stderr}"
    );
}

/// A `.tra` path that is a directory was called a domain directory (issue 16).
#[test]
fn a_tra_path_that_is_a_directory_is_called_a_directory() {
    let t = garbage();
    fs::create_dir(t.path().join("m.tra")).unwrap();
    let e = fails_cleanly(t.path(), &["solve", "m.tra", "--labels", "g.lab"]);
    assert!(
        e.contains(
            "m.tra is a directory, not an explicit model's .tra file (as --labels asks for); \
             give the .tra file, or solve a domain directory without --labels, --costs and \
             --values-out"
        ),
        "{e}"
    );
    let e = fails_cleanly(t.path(), &["solve", "m.tra"]);
    assert!(
        e.contains("m.tra is a directory, not an explicit model's .tra file; give the .tra file"),
        "{e}"
    );
}

/// `--trials 1000000000` allocated gigabytes before the first trial and aborted (issue 16):
/// now it is refused at once, and nothing is written.
#[test]
fn absurd_budgets_are_refused_before_anything_is_allocated_or_written() {
    let t = garbage();
    let e = fails_cleanly(
        t.path(),
        &[
            "experiment",
            "campus-single",
            "--trials",
            "1000000000",
            "--out",
            "r",
        ],
    );
    assert!(
        e.contains(
            "after the command-line overrides: trials is 1000000000, more than the limit of 100000"
        ),
        "{e}"
    );
    assert!(!t.path().join("r").exists());
}
