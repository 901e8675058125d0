//! `cas plan NAME|SPEC --out DIR`: prepare a run directory for a split run and write
//! `DIR/jobs.txt`, one `cas experiment … --only-trial K --out DIR` command line per trial.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context as _;

use crate::overrides::Overrides;
use cas_experiment::{LoadedSpec, ProgressMode, RunMode, RunOptions};

/// Arguments of `cas plan`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A bundled experiment or a spec file (.ron).
    #[arg(help = crate::spec_help())]
    pub spec: String,
    #[command(flatten)]
    pub overrides: Overrides,
    /// `--threads N` for every job (default: none, rayon's default).
    #[arg(long)]
    pub threads: Option<usize>,
    /// The run directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Overwrite a non-empty run directory.
    #[arg(long)]
    pub force: bool,
    /// The command the jobs run (`cas` on the PATH by default).
    #[arg(long, default_value = "cas", value_name = "PATH")]
    pub cas: String,
}

/// A word for a POSIX shell: as is when it is made of safe characters, else single-quoted.
pub fn shell_quote(word: &str) -> String {
    let safe = |c: char| c.is_ascii_alphanumeric() || "_./:=@%+,-".contains(c);
    if !word.is_empty() && word.chars().all(safe) {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', r"'\''"))
    }
}

/// The command line of trial `k` (of sweep variant `variant`, whose directory is inside OUT).
fn job(args: &Args, variant: Option<&str>, k: u32) -> String {
    let mut words = vec![
        args.cas.clone(),
        "experiment".into(),
        args.spec.clone(),
        "--only-trial".into(),
        k.to_string(),
        "--out".into(),
        args.out.display().to_string(),
    ];
    let mut overrides = args.overrides.clone();
    if let Some(v) = variant {
        overrides.variant = Some(v.to_string());
    }
    words.extend(overrides.words());
    if let Some(n) = args.threads {
        words.extend(["--threads".to_string(), n.to_string()]);
    }
    words
        .iter()
        .map(|w| shell_quote(w))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Writes the run directory's config.ron, inputs/, manifest.json and jobs.txt.
pub fn run(args: Args) -> anyhow::Result<()> {
    if args.threads == Some(0) {
        anyhow::bail!("--threads must be at least 1");
    }
    let loaded = LoadedSpec::resolve(&args.spec)?;
    let options = RunOptions {
        quick: args.overrides.quick,
        seed: args.overrides.seed,
        trials: args.overrides.trials,
        episodes: args.overrides.episodes,
        out: Some(args.out.clone()),
        force: args.force,
        progress: ProgressMode::Quiet,
        argv: std::env::args().collect(),
        mode: RunMode::Plan,
        kappa: args.overrides.kappa.clone(),
        human_epsilon: args.overrides.human_epsilon,
        feedback_log: args.overrides.feedback_log.clone(),
        provenance: crate::provenance::provenance(),
    };
    let mut jobs = String::new();
    let mut planned = Vec::new();
    if loaded.spec.sweep.is_empty() {
        if let Some(v) = &args.overrides.variant {
            anyhow::bail!(
                "--variant {v}: experiment `{}` is not a parameter sweep (its spec has no \
                 `sweep`)",
                loaded.spec.name
            );
        }
        // The memory check counts the trials in flight: the jobs' `--threads`.
        let spec = crate::pool::install(args.threads, || cas_experiment::plan(&loaded, &options))?
            .with_context(|| format!("cannot plan experiment `{}`", loaded.spec.name))?;
        for k in 0..spec.trials {
            writeln!(jobs, "{}", job(&args, None, k)).expect("writing to a String");
        }
        planned.push(format!("{} trials of {}", spec.trials, spec.name));
    } else {
        let variant = args.overrides.variant.as_deref();
        let sweep = crate::pool::install(args.threads, || {
            cas_experiment::run_sweep(&loaded, &options, variant)
        })?
        .with_context(|| format!("cannot plan sweep `{}`", loaded.spec.name))?;
        for (name, run) in &sweep.runs {
            for k in 0..run.spec.trials {
                writeln!(jobs, "{}", job(&args, Some(name), k)).expect("writing to a String");
            }
            planned.push(format!("{} trials of {}", run.spec.trials, run.spec.name));
        }
    }
    let path = args.out.join("jobs.txt");
    cas_experiment::rundir::write_atomic(&path, jobs.as_bytes())?;
    println!("planned {} into {}", planned.join(", "), args.out.display());
    println!("jobs: {}", path.display());
    println!(
        "run them with: parallel --joblog {} --resume < {}",
        shell_quote(&args.out.join("joblog").display().to_string()),
        shell_quote(&path.display().to_string())
    );
    // `cas plot` of a sweep directory rebuilds every variant, then sweep.md.
    println!(
        "then: {} plot {}",
        shell_quote(&args.cas),
        shell_quote(&args.out.display().to_string())
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::shell_quote;

    #[test]
    fn words_are_quoted_only_when_needed() {
        assert_eq!(shell_quote("results/run-1"), "results/run-1");
        assert_eq!(shell_quote("a b"), "'a b'");
        assert_eq!(shell_quote("it's"), r"'it'\''s'");
        assert_eq!(shell_quote(""), "''");
    }
}
