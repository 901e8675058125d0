//! Building the release `cas` binary and finding it in cargo's target directory.
//!
//! The xtask itself depends on no workspace crate (it compiles in seconds); everything that
//! needs the project's code runs inside `cas`, built here with `cargo build --release`.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, bail};
use serde_json::Value;

/// The cargo that runs this xtask (`CARGO`), else `cargo` from the path.
pub fn cargo() -> OsString {
    std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into())
}

/// The workspace root (the parent of this crate's directory).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives inside the workspace")
        .to_path_buf()
}

/// Cargo's target directory for the workspace at `root`, as `cargo metadata` reports it (so
/// `CARGO_TARGET_DIR`, `build.target-dir` and the default `target/` are all honoured).
pub fn target_dir(root: &Path) -> Result<PathBuf> {
    target_dir_of(Command::new(cargo()).current_dir(root))
}

/// [`target_dir`] with the command (environment, directory) given: `cargo` plus what to set.
fn target_dir_of(cmd: &mut Command) -> Result<PathBuf> {
    let output = cmd
        .args(["metadata", "--format-version", "1", "--no-deps", "--locked"])
        .output()
        .context("could not start `cargo metadata`")?;
    if !output.status.success() {
        bail!(
            "`cargo metadata` failed ({}): {}",
            output.status,
            String::from_utf8_lossy(&output.stderr).trim()
        );
    }
    let v: Value =
        serde_json::from_slice(&output.stdout).context("`cargo metadata` did not print JSON")?;
    let dir = v["target_directory"]
        .as_str()
        .context("`cargo metadata` printed no `target_directory`")?;
    Ok(PathBuf::from(dir))
}

/// Builds `cas` (`cargo build --release --locked -p cas-cli` in `root`, with cas-cli's
/// `features`, e.g. `lu` for the exact policy evaluations bench-peers measures) and returns the
/// binary's path.
pub fn build(root: &Path, features: &[&str]) -> Result<PathBuf> {
    let joined = features.join(",");
    let mut args = vec!["build", "--release", "--locked", "-p", "cas-cli"];
    if !features.is_empty() {
        args.extend(["--features", joined.as_str()]);
    }
    eprintln!("$ cargo {}", args.join(" "));
    let status = Command::new(cargo())
        .args(&args)
        .current_dir(root)
        .status()
        .context("could not start cargo")?;
    if !status.success() {
        bail!("`cargo {}` failed ({status})", args.join(" "));
    }
    let cas = target_dir(root)?
        .join("release")
        .join(format!("cas{}", std::env::consts::EXE_SUFFIX));
    if !cas.is_file() {
        bail!(
            "`cargo {}` succeeded but {} does not exist",
            args.join(" "),
            cas.display()
        );
    }
    Ok(cas)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_target_directory_follows_cargo_target_dir() {
        let root = workspace_root();
        let mut unset = Command::new(cargo());
        unset.current_dir(&root).env_remove("CARGO_TARGET_DIR");
        // The workspace sets no `build.target-dir`, so the default is `target/` of the root.
        assert_eq!(target_dir_of(&mut unset).unwrap(), root.join("target"));
        let elsewhere = std::env::temp_dir().join("xtask-target-elsewhere");
        let mut set = Command::new(cargo());
        set.current_dir(&root).env("CARGO_TARGET_DIR", &elsewhere);
        assert_eq!(target_dir_of(&mut set).unwrap(), elsewhere);
    }
}
