//! Data is never lost: `--force` empties only run directories, a run directory is locked
//! while a process writes it (checked with two real processes), and an interrupted run says
//! how to resume it. Unix only: the tests send signals with `kill`.
#![cfg(unix)]

use std::fs;
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{CAS, cas_in as run, refused, stderr};

fn cas() -> Command {
    Command::new(CAS)
}

/// A run that takes minutes: one trial of many episodes.
const LONG: [&str; 5] = ["--quick", "--trials", "2", "--episodes", "100000"];

/// Starts `cas experiment campus-single LONG… extra…` in the background.
fn start_long(cwd: &Path, extra: &[&str]) -> Child {
    cas()
        .args(["experiment", "campus-single", "--quiet"])
        .args(LONG)
        .args(extra)
        .current_dir(cwd)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the cas binary starts")
}

/// Waits until `lock` names `pid` and `dir/manifest.json` exists (the run has started).
fn wait_until_running(lock: &Path, dir: &Path, pid: u32) {
    let t0 = Instant::now();
    loop {
        let holder = fs::read_to_string(lock).unwrap_or_default();
        if holder.trim() == pid.to_string() && dir.join("manifest.json").exists() {
            return;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "the run did not start (lock holds `{holder}`)"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn interrupt(child: Child) -> Output {
    let ok = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(ok.success());
    child.wait_with_output().expect("the run ends")
}

#[test]
fn force_never_empties_a_directory_that_is_not_a_run_directory() {
    let t = tempfile::tempdir().unwrap();
    let mine = t.path().join("mine");
    fs::create_dir(&mine).unwrap();
    fs::write(mine.join("thesis.tex"), "years of work").unwrap();
    let o = run(
        t.path(),
        &[
            "experiment",
            "campus-single",
            "--quick",
            "--quiet",
            "--out",
            "mine",
            "--force",
        ],
    );
    let e = refused(&o);
    assert!(
        e.contains(
            "mine is not a cas run directory (it has no manifest.json, config.ron or sweep.ron), \
             so --force will not empty it"
        ),
        "{e}"
    );
    assert_eq!(
        fs::read_to_string(mine.join("thesis.tex")).unwrap(),
        "years of work"
    );
    assert_eq!(fs::read_dir(&mine).unwrap().count(), 1, "nothing was added");

    // A run directory may be emptied, but not the working directory, a directory holding it,
    // or the home directory, even when they look like one.
    fs::write(mine.join("manifest.json"), "{}").unwrap();
    let args = [
        "experiment",
        "campus-single",
        "--quick",
        "--quiet",
        "--force",
        "--out",
    ];
    let here = run(&mine, &[&args[..], &["."]].concat());
    assert!(refused(&here).contains("is the working directory; --force never empties it"));
    let inner = mine.join("inner");
    fs::create_dir(&inner).unwrap();
    let above = run(&inner, &[&args[..], &[".."]].concat());
    assert!(
        refused(&above).contains("is a directory holding the working directory"),
        "{}",
        stderr(&above)
    );
    let home = cas()
        .args([&args[..], &[mine.to_str().unwrap()]].concat())
        .current_dir(t.path())
        .env("HOME", &mine)
        .output()
        .unwrap();
    assert!(
        refused(&home).contains("is the home directory"),
        "{}",
        stderr(&home)
    );
    assert!(mine.join("thesis.tex").exists());
    fs::remove_dir(&inner).unwrap();
    // The real thing: a finished run is replaced.
    let ok = run(
        t.path(),
        &[
            "experiment",
            "campus-single",
            "--quick",
            "--quiet",
            "--out",
            "mine",
            "--force",
        ],
    );
    assert!(ok.status.success(), "{}", stderr(&ok));
    assert!(!mine.join("thesis.tex").exists());
    assert!(mine.join("summary.md").exists());
}

#[test]
fn a_second_process_is_refused_while_a_run_holds_its_directory() {
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("run");
    let a = start_long(t.path(), &["--out", "run"]);
    let pid = a.id();
    wait_until_running(&dir.join(".lock"), &dir, pid);
    let in_use = format!("run directory run is in use by PID {pid}");
    // A resume, a forced new run and a split trial of the same directory are all refused,
    // and none of them touches it.
    let before = fs::read(dir.join("config.ron")).unwrap();
    let resume: Vec<&str> = [
        &["experiment", "campus-single"][..],
        &LONG,
        &["--resume", "run"],
    ]
    .concat();
    let e = refused(&run(t.path(), &resume));
    assert!(e.contains(&in_use), "{e}");
    let force = run(
        t.path(),
        &[
            "experiment",
            "campus-single",
            "--quick",
            "--out",
            "run",
            "--force",
        ],
    );
    assert!(refused(&force).contains(&in_use), "{}", stderr(&force));
    let only: Vec<&str> = [
        &["experiment", "campus-single"][..],
        &LONG,
        &["--only-trial", "1", "--out", "run"],
    ]
    .concat();
    assert!(refused(&run(t.path(), &only)).contains(&in_use));
    assert_eq!(fs::read(dir.join("config.ron")).unwrap(), before);

    // Ctrl-C: the manifest says `interrupted`, the resume command is printed, exit 130.
    let o = interrupt(a);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{e}");
    assert!(
        e.contains("continue with:\n  ")
            && e.contains(" experiment campus-single --quiet --quick --trials 2 --episodes 100000 --resume run"),
        "{e}"
    );
    let manifest: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["status"], "interrupted");
    // The lock went with the process: its file names no one, and the directory is free.
    assert_eq!(fs::read_to_string(dir.join(".lock")).unwrap(), "");
    let again = run(
        t.path(),
        &[
            "experiment",
            "campus-single",
            "--quick",
            "--quiet",
            "--out",
            "run",
            "--force",
        ],
    );
    assert!(again.status.success(), "{}", stderr(&again));
}

#[test]
fn a_split_trial_is_locked_for_itself_and_shares_the_directory() {
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("run");
    let a = start_long(t.path(), &["--only-trial", "0", "--out", "run"]);
    let pid = a.id();
    wait_until_running(&dir.join(".trial-000.lock"), &dir, pid);
    let same: Vec<&str> = [
        &["experiment", "campus-single"][..],
        &LONG,
        &["--only-trial", "0", "--out", "run"],
    ]
    .concat();
    let e = refused(&run(t.path(), &same));
    assert!(
        e.contains(&format!(
            "trial 0 of run directory run is in use by PID {pid}"
        )),
        "{e}"
    );
    let resume: Vec<&str> = [
        &["experiment", "campus-single"][..],
        &LONG,
        &["--resume", "run"],
    ]
    .concat();
    let e = refused(&run(t.path(), &resume));
    assert!(
        e.contains(&format!(
            "run directory run is in use by PID {pid} (an --only-trial process)"
        )),
        "{e}"
    );
    // Interrupted, a split trial leaves the shared manifest alone and says to run it again.
    let o = interrupt(a);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{e}");
    assert!(e.contains("--only-trial 0 --out run\n"), "{e}");
    let manifest: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["status"], "partial");
    assert!(!dir.join("trials/trial-000").exists());
    assert_eq!(fs::read_to_string(dir.join(".trial-000.lock")).unwrap(), "");
}
