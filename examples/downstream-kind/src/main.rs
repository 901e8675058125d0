//! `cas-lift`: the whole `cas` command line with the example kind `lift` registered.
//!
//! ```text
//! cas-lift list
//! cas-lift experiment examples/downstream-kind/domain/experiment.ron --quick
//! cas-lift operate examples/downstream-kind/domain/experiment.ron --simulated --episodes 3
//! ```

fn main() -> std::process::ExitCode {
    cas_cli::main_with(&[cas_example_downstream::KIND])
}
