//! Project automation: `cargo xtask <command>` (the alias is in `.cargo/config.toml`).
//!
//! Each subcommand lives in its own module with a `clap::Args` struct and a `run` function;
//! add one by adding a module and a variant of [`Command`].

mod bench_peers;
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
    /// Write the bundled campus domain tiled to N times the cells (docs/reliability.md).
    ScaleCampus(scale_campus::Args),
    /// Run every test: doctests, then unit and integration tests (nextest where installed).
    Test {
        /// Extra arguments for the test runner (after `--`).
        #[arg(last = true)]
        extra: Vec<String>,
    },
}

fn main() -> anyhow::Result<()> {
    match Cli::parse().command {
        Command::BenchPeers(args) => bench_peers::run(args),
        Command::Experiment(args) => match experiment::run(args)? {
            0 => Ok(()),
            code => std::process::exit(code),
        },
        Command::ScaleCampus(args) => scale_campus::run(args),
        Command::Test { extra } => test::run(&extra),
    }
}
