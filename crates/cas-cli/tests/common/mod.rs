//! What the tests of the `cas` binary share: the workspace root, running `cas` there or in
//! another directory, and the checks of a command that succeeds or fails cleanly.
//!
//! Each test file is its own crate and uses some of these, so the rest would be dead code there.
#![allow(dead_code)]

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `cas` binary cargo built for these tests.
pub const CAS: &str = env!("CARGO_BIN_EXE_cas");

/// The workspace root (bundled names and `domains/…` paths resolve from there).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .nth(2)
        .unwrap()
        .to_path_buf()
}

/// `cas args…`, to run in the workspace root.
pub fn cas_command<S: AsRef<OsStr>>(args: &[S]) -> Command {
    let mut c = Command::new(CAS);
    c.args(args).current_dir(root());
    c
}

/// Runs `cas args…` in the workspace root.
pub fn cas<S: AsRef<OsStr>>(args: &[S]) -> Output {
    cas_command(args).output().unwrap()
}

/// Runs `cas args…` in `dir`.
pub fn cas_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(CAS)
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the cas binary runs")
}

/// The output's stdout.
pub fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}

/// The output's stderr.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs `cas args…` in the workspace root, asserts success and returns stdout.
pub fn ok(args: &[&str]) -> String {
    let o = cas(args);
    assert!(o.status.success(), "cas {args:?} failed: {}", stderr(&o));
    stdout(&o)
}

/// Asserts exit code 1 and an `error:` message (a panic would exit with 101); returns stderr.
#[track_caller]
pub fn refused(o: &Output) -> String {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.starts_with("error: ") && !e.contains("panicked"), "{e}");
    e
}

/// Runs `cas args…` in the workspace root and asserts it is [`refused`]; returns stderr.
#[track_caller]
pub fn fails(args: &[&str]) -> String {
    let o = cas(args);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "cas {args:?}: {e}");
    refused(&o)
}

/// A path as an argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}
