//! The `cas` command: the command line of [`cas_cli`] with the built-in domain kinds only.

fn main() -> std::process::ExitCode {
    cas_cli::main_with(&[])
}
