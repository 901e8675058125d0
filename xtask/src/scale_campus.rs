//! `cargo xtask scale-campus --factor N --out DIR`: build the release `cas` and run
//! `cas dev scale-campus ARGS…` (the bundled campus map tiled N times, as a domain directory,
//! for the growth figures of docs/reliability.md, "Limits"), from the current directory.

use std::process::Command;

use anyhow::{Context, Result};

use crate::cas;

/// Arguments of `cas dev scale-campus`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Passed to `cas dev scale-campus` as they are: `--factor N --out DIR [--episodes E]`
    /// (`--help` shows them).
    #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
    args: Vec<String>,
}

/// Builds and runs; returns the exit code of `cas dev scale-campus`.
pub fn run(args: Args) -> Result<i32> {
    let cas = cas::build(&cas::workspace_root(), &[])?;
    eprintln!(
        "$ {} dev scale-campus {}",
        cas.display(),
        args.args.join(" ")
    );
    let status = Command::new(&cas)
        .args(["dev", "scale-campus"])
        .args(&args.args)
        .status()
        .with_context(|| format!("could not start {}", cas.display()))?;
    Ok(status.code().unwrap_or(1))
}
