//! `cas experiment NAME|SPEC`: run one of the paper's experiments (or any spec file).

use std::path::PathBuf;

use anyhow::Context as _;

use crate::overrides::Overrides;
use cas_experiment::{LoadedSpec, ProgressMode, RunMode, RunOptions};

/// Arguments of `cas experiment`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A bundled experiment or a spec file (.ron).
    #[arg(help = crate::spec_help())]
    pub spec: String,
    #[command(flatten)]
    pub overrides: Overrides,
    /// Threads for the trials (default: one per core); the results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// The run directory (default: `results/<experiment>/<UTC timestamp>/`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Overwrite a non-empty run directory.
    #[arg(long, conflicts_with_all = ["only_trial", "resume"])]
    pub force: bool,
    /// Run only trial K (0-based) into --out DIR, shared with the other trials' processes (a
    /// split run: `cas plan`, GNU parallel, a Slurm array with `--only-trial
    /// $SLURM_ARRAY_TASK_ID`). Writes config.ron, inputs/ and manifest.json if absent and
    /// refuses a directory whose config.ron differs; does not aggregate (`cas plot DIR` does).
    #[arg(long, value_name = "K", requires = "out")]
    pub only_trial: Option<u32>,
    /// Continue the interrupted (or split) run in DIR: the same experiment and overrides are
    /// required (config.ron must match); trials with a valid done.json are kept, the others
    /// rerun; then aggregate, plot and summarise.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["out", "only_trial"])]
    pub resume: Option<PathBuf>,
    /// No progress output.
    #[arg(long)]
    pub quiet: bool,
    /// Print one JSON object when the run ends (its directory, summary, trials and solve
    /// times; of a sweep, each variant's directory and the table) instead of the text.
    #[arg(long)]
    pub json: bool,
}

/// The exit code of an interrupted run (128 + SIGINT, as shells report Ctrl-C).
pub const INTERRUPTED_EXIT: i32 = 130;

/// On SIGINT or SIGTERM: marks the run in progress `interrupted` in its manifest, prints the
/// command that resumes it, and exits with [`INTERRUPTED_EXIT`].
fn handle_interrupts(argv: Vec<String>) -> anyhow::Result<()> {
    ctrlc::set_handler(move || {
        let done = cas_experiment::rundir::interrupt();
        let command = match (&done.resume_dir, done.only_trial) {
            (None, _) => None,
            (Some(_), Some(_)) => Some(shell_words(&argv)),
            (Some(dir), None) => Some(shell_words(&resume_argv(&argv, dir))),
        };
        eprintln!();
        match command {
            None => eprintln!("interrupted before the run directory was prepared"),
            Some(command) => {
                let dir = done
                    .resume_dir
                    .as_deref()
                    .unwrap_or(std::path::Path::new("."));
                if done.marked {
                    eprintln!(
                        "interrupted: {} is marked `interrupted`",
                        dir.join("manifest.json").display()
                    );
                } else {
                    eprintln!("interrupted: {}", dir.display());
                }
                eprintln!("the finished trials are kept; continue with:\n  {command}");
            }
        }
        std::process::exit(INTERRUPTED_EXIT);
    })
    .context("cannot install the SIGINT/SIGTERM handler")
}

/// `argv` with `--out DIR`, `--force` and any `--resume DIR` replaced by `--resume dir`.
fn resume_argv(argv: &[String], dir: &std::path::Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut args = argv.iter();
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" | "--resume" => {
                args.next();
            }
            "--force" => {}
            _ if a.starts_with("--out=") || a.starts_with("--resume=") => {}
            _ => out.push(a.clone()),
        }
    }
    out.push("--resume".into());
    out.push(dir.display().to_string());
    out
}

/// `words` as one shell command line (single-quoted where needed).
fn shell_words(words: &[String]) -> String {
    words
        .iter()
        .map(|w| {
            if !w.is_empty()
                && w.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c))
            {
                w.clone()
            } else {
                format!("'{}'", w.replace('\'', "'\\''"))
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// Runs the experiment and prints the run directory and the level table.
pub fn run(args: Args) -> anyhow::Result<()> {
    if args.threads == Some(0) {
        anyhow::bail!("--threads must be at least 1");
    }
    handle_interrupts(std::env::args().collect())?;
    let loaded = LoadedSpec::resolve(&args.spec)?;
    let mode = match (args.only_trial, &args.resume) {
        (Some(k), _) => RunMode::OnlyTrial(k),
        (None, Some(_)) => RunMode::Resume,
        (None, None) => RunMode::Full,
    };
    let options = RunOptions {
        quick: args.overrides.quick,
        seed: args.overrides.seed,
        trials: args.overrides.trials,
        episodes: args.overrides.episodes,
        out: args.resume.or(args.out),
        force: args.force,
        progress: if args.quiet {
            ProgressMode::Quiet
        } else {
            ProgressMode::Auto
        },
        argv: std::env::args().collect(),
        mode,
        kappa: args.overrides.kappa.clone(),
        human_epsilon: args.overrides.human_epsilon,
        feedback_log: args.overrides.feedback_log.clone(),
        provenance: crate::provenance::provenance(),
    };
    if !loaded.spec.sweep.is_empty() {
        let variant = args.overrides.variant.as_deref();
        let json = args.json;
        return crate::pool::install(args.threads, || run_sweep(&loaded, &options, variant, json))?;
    }
    if let Some(v) = &args.overrides.variant {
        anyhow::bail!(
            "--variant {v}: experiment `{}` is not a parameter sweep (its spec has no `sweep`)",
            loaded.spec.name
        );
    }
    let summary = crate::pool::install(args.threads, || cas_experiment::run(&loaded, &options))?
        .with_context(|| format!("experiment `{}` failed", loaded.spec.name))?;
    if args.json {
        let mode_name = match mode {
            RunMode::Full => "full",
            RunMode::OnlyTrial(_) => "only-trial",
            RunMode::Resume => "resume",
            RunMode::Plan => "plan",
        };
        let value = serde_json::json!({
            "experiment": loaded.spec.name,
            "run_dir": summary.run_dir,
            "mode": mode_name,
            "summary": (!matches!(mode, RunMode::OnlyTrial(_)))
                .then(|| summary.run_dir.join(cas_report::SUMMARY_FILE)),
            "trials_run": summary.trials_run,
            "trials_skipped": summary.trials_skipped,
            "wall_seconds": summary.wall_seconds,
            "solve_ms": summary.solve_times,
        });
        println!("{}", serde_json::to_string_pretty(&value)?);
        return Ok(());
    }
    println!("run directory: {}", summary.run_dir.display());
    if let RunMode::OnlyTrial(k) = mode {
        println!("trial {k} done; `cas plot DIR` aggregates the finished trials");
        return Ok(());
    }
    if mode == RunMode::Resume {
        let list = |v: &[u32]| {
            if v.is_empty() {
                "none".to_string()
            } else {
                v.iter().map(u32::to_string).collect::<Vec<_>>().join(", ")
            }
        };
        println!(
            "resumed: kept trials {}; ran trials {}",
            list(&summary.trials_skipped),
            list(&summary.trials_run)
        );
    }
    println!();
    println!("{}", summary.level_table());
    println!(
        "summary: {}",
        summary.run_dir.join(cas_report::SUMMARY_FILE).display()
    );
    Ok(())
}

/// Runs a parameter sweep (every variant, or one) and prints where each went (as one JSON
/// object with `json`).
fn run_sweep(
    loaded: &LoadedSpec,
    options: &RunOptions,
    variant: Option<&str>,
    json: bool,
) -> anyhow::Result<()> {
    let sweep = cas_experiment::run_sweep(loaded, options, variant)
        .with_context(|| format!("sweep `{}` failed", loaded.spec.name))?;
    if json {
        let variants: Vec<serde_json::Value> = sweep
            .runs
            .iter()
            .map(|(name, run)| serde_json::json!({"name": name, "run_dir": run.run_dir}))
            .collect();
        let value = serde_json::json!({
            "experiment": loaded.spec.name,
            "sweep_dir": sweep.dir,
            "variants": variants,
            "table": (!sweep.table.is_empty()).then(|| sweep.dir.join("sweep.md")),
        });
        println!("{}", serde_json::to_string_pretty(&value)?);
        return Ok(());
    }
    println!("sweep directory: {}", sweep.dir.display());
    for (name, run) in &sweep.runs {
        println!("  {name}: {}", run.run_dir.display());
    }
    if !sweep.table.is_empty() {
        println!();
        println!("{}", sweep.table);
        println!("table: {}", sweep.dir.join("sweep.md").display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_resume_command_replaces_out_and_force() {
        let argv: Vec<String> = [
            "cas",
            "experiment",
            "campus-single",
            "--quick",
            "--out",
            "r x",
            "--force",
        ]
        .map(String::from)
        .into();
        let resumed = resume_argv(&argv, std::path::Path::new("r x"));
        assert_eq!(
            shell_words(&resumed),
            "cas experiment campus-single --quick --resume 'r x'"
        );
        let again = resume_argv(&resumed, std::path::Path::new("d"));
        assert_eq!(
            shell_words(&again),
            "cas experiment campus-single --quick --resume d"
        );
        assert_eq!(shell_words(&["it's".to_string()]), "'it'\\''s'");
    }
}
