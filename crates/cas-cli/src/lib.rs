//! The `cas` command line as a library, so a downstream crate can run it with domain kinds of
//! its own registered ([`main_with`]); the `cas` binary is `main_with(&[])`.
//!
//! One module per subcommand, each with a `clap::Args` struct and a `run` function; add one by
//! adding a module and a variant of `Command`. Errors are printed (with their causes) and give
//! exit code 1; nothing panics on bad input.
//!
//! # Provenance of a downstream binary
//! `--version` and every run's `manifest.json` describe the **cas-cli build** the binary links:
//! cas-cli's version, the git revision and dirty flag of the cas checkout it was built from
//! (its `crates/`, `domains/`, `Cargo.toml`, `Cargo.lock` and `.cargo/`; a change to your own
//! crate's sources does not make it dirty), the compiler, target, profile and cas-cli's
//! features. A binary with registered kinds says so: `--version` ends with a
//! `registered kinds:` line and the manifest lists them under `registered_kinds`, so a run of a
//! downstream kind is never taken for a run of plain `cas`. The manifest's `argv` names the
//! binary that ran. Record your own crate's revision yourself if you need it.

mod aggregate;
mod compare;
mod dev;
mod experiment;
mod inspect;
mod list;
mod new;
mod operate;
mod overrides;
mod plan;
mod plot;
mod pool;
mod provenance;
mod solve;
mod solve_domain;

use std::path::PathBuf;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

/// Competence-aware systems (Basich et al., AAMAS 2020): solve, inspect and run experiments.
#[derive(Parser)]
#[command(
    name = "cas",
    version = provenance::SHORT_VERSION.as_str(),
    long_version = provenance::LONG_VERSION.as_str()
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// `cas solve PATH`: a domain directory or an experiment's domain (`solve_domain`), or an
/// explicit model's `.tra` file with `--labels` and `--costs` (`solve`).
#[derive(clap::Args, Debug)]
struct SolveArgs {
    /// A domain directory, an experiment (a bundled name or a spec file) whose domain to
    /// solve, or the `.tra` file of an explicit model.
    path: PathBuf,
    /// Explicit model: the `.lab` file (required for a `.tra` path).
    #[arg(long)]
    labels: Option<PathBuf>,
    /// Explicit model: the `.trew` transition rewards (the costs); without it every choice
    /// costs 1.
    #[arg(long)]
    costs: Option<PathBuf>,
    /// Explicit model: the label of the goal states.
    #[arg(long, default_value = "goal")]
    goal_label: String,
    /// Explicit model: write one value per state, one per line, in state order (atomically).
    #[arg(long)]
    values_out: Option<PathBuf>,
    /// Explicit model: states that cannot reach the goal with probability 1 are an error or
    /// get value inf.
    #[arg(long, default_value = "error")]
    unreachable: cas_solver::Unreachable,
    /// λ (and κ) of the composed CAS: uniform (κ₀) or truth (λᴴ, κᴴ).
    #[arg(long, value_enum, default_value_t = solve_domain::LambdaArg::Uniform)]
    lambda: solve_domain::LambdaArg,
    /// interval-iteration, value-iteration, gauss-seidel or policy-iteration (whose exact
    /// sparse-LU evaluations need a `cas` built with `--features lu`; without, it evaluates
    /// iteratively).
    #[arg(long, default_value = "interval-iteration")]
    method: cas_solver::Method,
    /// The requested absolute precision.
    #[arg(long, default_value_t = 1e-6)]
    precision: f64,
    /// Which states to solve: all, reachable (from the initial state under any policy) or
    /// greedy (LAO*: only those the greedy policy reaches; other values are NaN).
    #[arg(long, default_value = "all")]
    envelope: cas_solver::Envelope,
    /// Solver threads (default: one per core).
    #[arg(long)]
    threads: Option<usize>,
}

/// The command-line reference (`docs/cli.md`): every command that `cas --help` lists, with its
/// full `--help` text, generated from the same definitions clap parses with.
///
/// The hidden `cas dev …` steps are left out; so is the version line, which depends on the
/// build. Regenerate the file with `cargo run -p cas-cli -- dev cli-reference > docs/cli.md`.
pub fn cli_reference() -> String {
    let mut top = Cli::command();
    top.build();
    let mut out = String::from(
        "# The `cas` command line\n\n\
         Every command of `cas` with its full `--help` text. This file is generated from the\n\
         command definitions (`cargo run -p cas-cli -- dev cli-reference > docs/cli.md`); a test\n\
         fails when it is out of date. What the commands write: `docs/output-format.md`; the\n\
         experiment specs they read: `docs/spec-format.md`; the domain files:\n\
         `docs/domain-files.md`.\n\n",
    );
    let mut help = |cmd: &mut clap::Command, title: &str| {
        // Trailing blanks trimmed: clap indents its empty lines, and editors strip them.
        let text = cmd.render_long_help().to_string();
        let lines: Vec<&str> = text.trim_end().lines().map(str::trim_end).collect();
        out.push_str(&format!(
            "## {title}\n\n```text\n{}\n```\n\n",
            lines.join("\n")
        ));
    };
    help(&mut top.clone(), "cas");
    let names: Vec<String> = top
        .get_subcommands()
        // `help` only repeats what each command's own `--help` says.
        .filter(|c| !c.is_hide_set() && c.get_name() != "help")
        .map(|c| c.get_name().to_string())
        .collect();
    for name in names {
        let sub = top
            .find_subcommand_mut(&name)
            .expect("the name was just listed");
        help(sub, &format!("cas {name}"));
    }
    out.truncate(out.trim_end().len());
    out.push('\n');
    out
}

#[derive(Subcommand)]
enum Command {
    /// Solve a domain's CAS (a directory or an experiment's) or an explicit model; prints one
    /// JSON object.
    Solve(SolveArgs),
    /// List the bundled experiments and the domain kinds, one line each.
    List(list::Args),
    /// Write a starting domain directory (from the bundled campus, AV or toy generic domain)
    /// and an experiment spec that runs from there.
    New(new::Args),
    /// Run an experiment: a bundled one or a spec file.
    #[command(about = format!(
        "Run an experiment: a bundled one ({}) or a spec file",
        cas_experiment::spec::builtin_names()
    ))]
    Experiment(experiment::Args),
    /// Prepare a run directory for a split run: config.ron, manifest.json and jobs.txt (one
    /// `cas experiment … --only-trial K --out DIR` line per trial).
    Plan(plan::Args),
    /// Rebuild a run directory's metrics/ from its trials/.
    Aggregate(aggregate::Args),
    /// Rebuild a run directory's metrics/, plots/ and summary.md from its trials/.
    Plot(plot::Args),
    /// Compare run directories (or a sweep's variants): one table and one figure, from their
    /// metrics/.
    Compare(compare::Args),
    /// Print the sizes of a domain's CAS (a directory or an experiment's) and its κ₀ histogram.
    Inspect(inspect::Args),
    /// Run episodes with a person as the human authority (terminal UI), or replay a recorded
    /// feedback log; every answer is logged (docs/operator.md).
    Operate(operate::Args),
    /// Automation steps of `cargo xtask` that need the project's code.
    #[command(hide = true)]
    Dev(dev::Args),
}

/// The help of an experiment argument, naming the bundled experiments from their one list.
fn spec_help() -> String {
    format!(
        "A bundled experiment ({}) or a spec file (.ron)",
        cas_experiment::spec::builtin_names()
    )
}

/// The lines `main` prints for an error: the error, then each cause that the line before does
/// not already include (library errors often repeat their source in their own message).
fn error_lines(e: &anyhow::Error) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if lines.last().is_some_and(|prev| prev.contains(&text)) {
            continue;
        }
        lines.push(text);
    }
    lines
}

fn solve(args: SolveArgs) -> anyhow::Result<()> {
    let explicit_flag = [
        ("--labels", args.labels.is_some()),
        ("--costs", args.costs.is_some()),
        ("--values-out", args.values_out.is_some()),
    ]
    .into_iter()
    .find_map(|(flag, given)| given.then_some(flag));
    let tra_named = args.path.extension().is_some_and(|e| e == "tra");
    if args.path.is_dir() && (tra_named || explicit_flag.is_some()) {
        anyhow::bail!(
            "{} is a directory, not an explicit model's .tra file{}; give the .tra file, or \
             solve a domain directory without --labels, --costs and --values-out",
            args.path.display(),
            explicit_flag.map_or(String::new(), |f| format!(" (as {f} asks for)"))
        );
    }
    let spec_named = !args.path.is_dir()
        && !tra_named
        && explicit_flag.is_none()
        && (args.path.extension().is_some_and(|e| e == "ron")
            || args
                .path
                .to_str()
                .and_then(cas_experiment::spec::builtin)
                .is_some());
    if !args.path.is_dir() && !spec_named {
        let Some(labels) = args.labels else {
            anyhow::bail!(
                "{} is not a domain directory, a bundled experiment ({}) or a spec file (.ron); \
                 to solve an explicit model give its .tra file with --labels MODEL.lab (and \
                 --costs MODEL.trew)",
                args.path.display(),
                cas_experiment::spec::builtin_names()
            );
        };
        return solve::run(
            &args.path,
            &solve::ExplicitSolve {
                labels,
                costs: args.costs,
                goal_label: args.goal_label,
                method: args.method,
                precision: args.precision,
                envelope: args.envelope,
                threads: args.threads,
                values_out: args.values_out,
                unreachable: args.unreachable,
            },
        );
    }
    solve_domain::run(
        &args.path,
        &solve_domain::DomainSolve {
            lambda: args.lambda,
            method: args.method,
            precision: args.precision,
            envelope: args.envelope,
            threads: args.threads,
        },
    )
}

/// Registers `kinds` (besides the built-in ones: see [`cas_experiment::domain::register`]) and
/// runs the `cas` command line on this process's arguments: every subcommand, help text and
/// exit code as `cas` has them (0 on success, 1 on an error, which is printed with its causes;
/// 2 for a usage error, as clap gives it). Call it once, from `main`; the `cas` binary is
/// `main_with(&[])`.
///
/// A kind that cannot be registered (a name already taken, built in or malformed: see
/// [`cas_experiment::RegisterError`]) is printed as an error, and exit code 1 returned before
/// any argument is read.
///
/// # Examples
/// A binary that adds a kind (here the generic loader under a name of its own; a real one has
/// its own loader and `TaskDomain`, as `examples/downstream-kind/` of the repository does):
/// ```no_run
/// use std::process::ExitCode;
///
/// fn main() -> ExitCode {
///     let mut mine = cas_experiment::domain::kind("generic").expect("built in");
///     mine.name = "my-kind";
///     mine.description = "the generic loader under a name of its own";
///     mine.bundled = None;
///     cas_cli::main_with(&[mine])
/// }
/// ```
/// Then `my-binary list` lists `my-kind` after the built-in kinds, and a `domain.ron` with
/// `kind: "my-kind"` runs through `my-binary experiment SPEC.ron`, `operate`, `inspect`, ….
pub fn main_with(kinds: &[cas_experiment::DomainKind]) -> std::process::ExitCode {
    for kind in kinds {
        if let Err(e) = cas_experiment::domain::register(*kind) {
            return report(&anyhow::Error::new(e).context("cannot register the domain kinds"));
        }
    }
    let mut command = Cli::command();
    if let Some(line) = provenance::registered_line() {
        // clap keeps `&'static str`s; this runs once per process.
        let long = format!("{}\n{line}", provenance::LONG_VERSION.as_str()).leak();
        command = command.long_version(&*long);
    }
    let mut matches = command.clone().get_matches();
    let cli =
        Cli::from_arg_matches_mut(&mut matches).unwrap_or_else(|e| e.format(&mut command).exit());
    let result = match cli.command {
        Command::Solve(args) => solve(args),
        Command::Experiment(args) => experiment::run(args),
        Command::Plan(args) => plan::run(args),
        Command::Aggregate(args) => aggregate::run(args),
        Command::Plot(args) => plot::run(args),
        Command::Compare(args) => compare::run(args),
        Command::Inspect(args) => inspect::run(args),
        Command::List(args) => list::run(args),
        Command::New(args) => new::run(args),
        Command::Operate(args) => operate::run(args),
        Command::Dev(args) => dev::run(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => report(&e),
    }
}

/// Prints `e` as `main` reports an error (`error: …`, then each cause) and returns exit code 1.
fn report(e: &anyhow::Error) -> std::process::ExitCode {
    for (k, line) in error_lines(e).iter().enumerate() {
        if k == 0 {
            eprintln!("error: {line}");
        } else {
            eprintln!("  caused by: {line}");
        }
    }
    std::process::ExitCode::FAILURE
}
