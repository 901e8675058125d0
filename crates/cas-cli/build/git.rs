//! The git state of the checkout `cas` is built in, for the build script (and its tests).
//!
//! Shared by `build.rs` and `tests/provenance.rs` through `#[path]`, so it uses std only.

use std::path::{Path, PathBuf};
use std::process::Command;

/// What the sources were built from.
#[derive(Debug, PartialEq, Eq)]
pub struct GitState {
    /// `git rev-parse HEAD`.
    pub revision: String,
    /// Uncommitted changes (tracked or untracked, not ignored) under [`SOURCES`].
    pub dirty: bool,
    /// The files whose change means another revision or index: HEAD, the branch ref, the index.
    pub watch: Vec<PathBuf>,
}

/// The paths of the workspace the binary is built from (relative to the workspace root); only
/// changes to these make a build dirty.
pub const SOURCES: [&str; 6] = [
    "crates",
    "domains",
    "examples",
    "Cargo.toml",
    "Cargo.lock",
    ".cargo",
];

/// Runs git in `dir` without taking optional locks (so `git status` does not refresh the index,
/// whose change would make cargo rerun the build script on every build).
fn git(dir: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .arg("--no-optional-locks")
        .args(args)
        .current_dir(dir)
        .env_remove("GIT_DIR")
        .env_remove("GIT_WORK_TREE")
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim_end().to_string())
}

/// The git state of `workspace` if it is the top level of a git work tree, `None` otherwise:
/// no git, no repository (a tarball, `cargo install` from a registry), or a repository that
/// merely contains it (a tarball unpacked inside someone's home directory repository).
pub fn git_state(workspace: &Path) -> Option<GitState> {
    let top = git(workspace, &["rev-parse", "--show-toplevel"])?;
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if !same(Path::new(&top), workspace) {
        return None;
    }
    let revision = git(workspace, &["rev-parse", "HEAD"])?;
    let mut status = vec!["status", "--porcelain", "--"];
    status.extend(SOURCES);
    let dirty = !git(workspace, &status)?.is_empty();
    let mut watch = Vec::new();
    let mut git_path = |name: &str| {
        if let Some(p) = git(workspace, &["rev-parse", "--git-path", name]) {
            let p = workspace.join(p);
            if p.exists() {
                watch.push(p);
            }
        }
    };
    git_path("HEAD");
    git_path("index");
    git_path("packed-refs");
    if let Some(branch) = git(workspace, &["symbolic-ref", "-q", "HEAD"]) {
        git_path(&branch);
    }
    Some(GitState {
        revision,
        dirty,
        watch,
    })
}
