//! Project automation: `cargo xtask <command>` (the alias is in `.cargo/config.toml`).
//!
//! Each subcommand lives in its own module with a `clap::Args` struct and a `run` function;
//! add one by adding a module and a variant of [`Command`]. The xtask depends on no workspace
//! crate, so it compiles in seconds: work that needs the project's code runs in the release
//! `cas` binary ([`cas::build`]), its hidden `cas dev …` commands included.

mod bench_peers;
mod cas;
mod experiment;
mod scale_campus;
mod test;

use clap::{Parser, Subcommand};

/// Project automation for the cas workspace.
#[derive(Parser)]
#[command(name = "cargo xtask", bin_name = "cargo xtask")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Benchmark `cas solve` against Storm (stormpy) on generated instances.
    BenchPeers(bench_peers::Args),
    /// Build the release `cas` and run `cas experiment NAME ARGS…` from the workspace root.
    Experiment(experiment::Args),
    /// Build the release `cas` and run `cas dev scale-campus ARGS…`: the bundled campus domain
    /// tiled to N times the cells (docs/reliability.md).
    ScaleCampus(scale_campus::Args),
    /// Run every test: doctests, then unit and integration tests (nextest where installed).
    Test {
        /// Extra arguments for the test runner (after `--`).
        #[arg(last = true)]
        extra: Vec<String>,
    },
}

/// Exits with `code` (a child's exit code passed through) unless it is 0.
fn exit_with(code: i32) -> anyhow::Result<()> {
    match code {
        0 => Ok(()),
        code => std::process::exit(code),
    }
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::BenchPeers(args) => bench_peers::run(args),
        Command::Experiment(args) => exit_with(experiment::run(args)?),
        Command::ScaleCampus(args) => exit_with(scale_campus::run(args)?),
        Command::Test { extra } => test::run(&extra),
    }
}
