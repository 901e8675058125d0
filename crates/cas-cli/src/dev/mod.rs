//! `cas dev …` (hidden from `cas --help`): the project's automation steps that need its code,
//! run by `cargo xtask` in the release binary (the xtask itself depends on no workspace crate).

mod scale_campus;
mod write_instance;

use clap::Subcommand;

/// Arguments of `cas dev`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    command: DevCommand,
}

#[derive(Subcommand, Debug)]
enum DevCommand {
    /// Write the bundled campus domain tiled to N times the cells, as a domain directory with
    /// a one-trial `experiment.ron` (`cargo xtask scale-campus`, docs/reliability.md).
    ScaleCampus(scale_campus::Args),
    /// Write a generated benchmark instance as Storm explicit files; prints one JSON object
    /// (`cargo xtask bench-peers`, docs/performance.md).
    WriteInstance(write_instance::Args),
    /// Print the command-line reference, `docs/cli.md`, from the definitions of the commands
    /// (a test keeps the file equal to it).
    CliReference,
}

/// Runs the dev command.
pub fn run(args: Args) -> anyhow::Result<()> {
    match args.command {
        DevCommand::ScaleCampus(args) => scale_campus::run(args),
        DevCommand::WriteInstance(args) => write_instance::run(args),
        DevCommand::CliReference => {
            print!("{}", crate::cli_reference());
            Ok(())
        }
    }
}
