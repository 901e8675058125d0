//! `cargo xtask experiment NAME [ARGS…]`: build the release `cas` binary and run
//! `cas experiment NAME ARGS…` from the workspace root (so the run directory is
//! `results/NAME/<UTC timestamp>/` of the workspace), passing its exit code through.

use std::process::Command;

use anyhow::{Context, Result};

use crate::cas;

/// Arguments of `cargo xtask experiment`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A bundled experiment or a spec file (`cas experiment --help` lists the bundled ones).
    name: String,
    /// Passed to `cas experiment` as they are (e.g. `--quick`, `--seed 3`, `--threads 2`).
    #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
    args: Vec<String>,
}

/// Builds and runs; returns the exit code of `cas experiment`.
pub fn run(args: Args) -> Result<i32> {
    let root = cas::workspace_root();
    let cas = cas::build(&root, &[])?;
    eprintln!(
        "$ {} experiment {} {}",
        cas.display(),
        args.name,
        args.args.join(" ")
    );
    let status = Command::new(&cas)
        .arg("experiment")
        .arg(&args.name)
        .args(&args.args)
        .current_dir(&root)
        .status()
        .with_context(|| format!("could not start {}", cas.display()))?;
    Ok(status.code().unwrap_or(1))
}
