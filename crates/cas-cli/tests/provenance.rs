//! Provenance fixed at build time: `cas --version` and `manifest.json` name the revision this
//! binary was built from, wherever it runs; the build script's git probe refuses a checkout that
//! merely contains the sources.

#[path = "../build/git.rs"]
#[allow(dead_code)]
mod git;

use std::path::Path;
use std::process::Command;

mod common;
use common::{CAS, root};

fn git_out(dir: &Path, args: &[&str]) -> Option<String> {
    let o = Command::new("git")
        .args(args)
        .current_dir(dir)
        .output()
        .ok()?;
    o.status
        .success()
        .then(|| String::from_utf8(o.stdout).unwrap().trim().to_string())
}

/// This project's revision and dirty flag as plain git sees them now, `None` when the workspace
/// is not the top of a git checkout (a tarball).
fn expected() -> Option<(String, bool)> {
    let root = root();
    let top = git_out(&root, &["rev-parse", "--show-toplevel"])?;
    if Path::new(&top).canonicalize().ok()? != root.canonicalize().unwrap() {
        return None;
    }
    let revision = git_out(&root, &["rev-parse", "HEAD"])?;
    let mut status = vec!["status", "--porcelain", "--"];
    status.extend(git::SOURCES);
    Some((revision, !git_out(&root, &status)?.is_empty()))
}

/// A fresh git repository with one commit: a directory that is some *other* project.
fn other_repository(dir: &Path) {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("README"), "another project\n").unwrap();
    for args in [
        &["init", "-q"][..],
        &["add", "README"],
        &[
            "-c",
            "user.name=t",
            "-c",
            "user.email=t@example.invalid",
            "commit",
            "-q",
            "-m",
            "other",
        ],
    ] {
        let ok = Command::new("git")
            .args(args)
            .current_dir(dir)
            .status()
            .unwrap()
            .success();
        assert!(ok, "git {args:?}");
    }
}

#[test]
fn a_manifest_written_from_another_repository_names_this_projects_revision() {
    let tmp = tempfile::tempdir().unwrap();
    let elsewhere = tmp.path().join("other");
    other_repository(&elsewhere);
    let other_head = git_out(&elsewhere, &["rev-parse", "HEAD"]).unwrap();
    let run = tmp.path().join("run");
    let o = Command::new(CAS)
        .args(["experiment", "campus-single", "--quick", "--trials", "1"])
        .args(["--episodes", "1", "--quiet", "--out"])
        .arg(&run)
        .current_dir(&elsewhere)
        // A PATH without rustc or git: the manifest must not depend on them at run time.
        .env("PATH", "/nonexistent")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(run.join("manifest.json")).unwrap()).unwrap();
    match expected() {
        Some((revision, dirty)) => {
            assert_eq!(manifest["git"]["revision"], revision.as_str());
            assert_ne!(manifest["git"]["revision"], other_head.as_str());
            assert_eq!(manifest["git"]["dirty"], dirty);
        }
        None => assert!(manifest["git"].is_null(), "{manifest}"),
    }
    let rustc = manifest["rustc"].as_str().unwrap();
    assert!(rustc.starts_with("rustc 1."), "{rustc}");
    let target = manifest["target"].as_str().unwrap();
    assert_eq!(
        target.split('-').next(),
        Some(std::env::consts::ARCH),
        "{target}"
    );
    assert_eq!(manifest["cas_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(manifest["build_profile"], "debug");
    assert_eq!(manifest["features"], serde_json::json!([]));
}

#[test]
fn version_prints_the_build_provenance() {
    let o = Command::new(CAS)
        .arg("--version")
        .current_dir(std::env::temp_dir())
        .output()
        .unwrap();
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        concat!("cas ", env!("CARGO_PKG_VERSION")),
        "{text}"
    );
    let revision = match expected() {
        Some((rev, true)) => format!("revision: {rev} (dirty: uncommitted changes to the sources)"),
        Some((rev, false)) => format!("revision: {rev}"),
        None => "revision: unknown (not built in a git checkout)".to_string(),
    };
    assert_eq!(lines[1], revision, "{text}");
    assert!(lines[2].starts_with("rustc: rustc 1."), "{text}");
    assert!(lines[3].starts_with("target: "), "{text}");
    assert_eq!(&lines[4..], ["profile: debug", "features: none"], "{text}");
    let short = Command::new(CAS).arg("-V").output().unwrap();
    let short = String::from_utf8(short.stdout).unwrap();
    assert!(
        short.starts_with(concat!("cas ", env!("CARGO_PKG_VERSION"), " (")),
        "{short}"
    );
}

#[test]
fn the_git_probe_takes_only_a_checkout_whose_top_is_the_workspace() {
    let tmp = tempfile::tempdir().unwrap();
    // No repository at all: a tarball unpacked in /tmp.
    let plain = tmp.path().join("plain");
    std::fs::create_dir_all(&plain).unwrap();
    assert_eq!(git::git_state(&plain), None);
    // Sources unpacked inside someone else's repository: not their revision.
    let home = tmp.path().join("home");
    other_repository(&home);
    let nested = home.join("cas-0.1.0");
    std::fs::create_dir_all(&nested).unwrap();
    assert_eq!(git::git_state(&nested), None);
    // The top of a checkout: its revision, clean, watching its HEAD.
    let state = git::git_state(&home).unwrap();
    assert_eq!(
        Some(state.revision.clone()),
        git_out(&home, &["rev-parse", "HEAD"])
    );
    assert!(!state.dirty);
    assert!(state.watch.iter().any(|p| p.ends_with("HEAD")), "{state:?}");
    // A new file under the sources makes it dirty; one elsewhere does not.
    std::fs::write(home.join("notes.txt"), "x").unwrap();
    assert!(!git::git_state(&home).unwrap().dirty);
    std::fs::create_dir_all(home.join("crates")).unwrap();
    std::fs::write(home.join("crates/new.rs"), "x").unwrap();
    assert!(git::git_state(&home).unwrap().dirty);
}
