//! `cas plot DIR`: rebuild `metrics/`, `plots/` and `summary.md` from `trials/`.

use std::path::PathBuf;

use cas_report::{AggregateOptions, PaperReference, RunSettings};

use crate::aggregate::{each_variant, expected_trials};

/// Arguments of `cas plot`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The run directory.
    pub dir: PathBuf,
}

/// The paper reference and the settings of the run: its `config.ron` names the experiment, and
/// its `inputs/domain/` holds the domain files τ and the human's ε come from.
fn paper_and_settings(dir: &std::path::Path) -> (PaperReference, RunSettings) {
    let config = dir.join("config.ron");
    let loaded = config
        .to_str()
        .and_then(|path| cas_experiment::LoadedSpec::resolve(path).ok());
    match loaded {
        Some(loaded) => {
            let bundle = loaded.load_domain().ok();
            let spec = &loaded.spec;
            (
                cas_experiment::paper_reference(spec.paper, &spec.name),
                cas_experiment::run_settings(spec, bundle.as_ref(), dir),
            )
        }
        None => {
            let name = dir
                .parent()
                .and_then(|p| p.file_name())
                .map_or("experiment".to_string(), |n| {
                    n.to_string_lossy().into_owned()
                });
            (
                PaperReference::for_experiment(&name),
                RunSettings::named(name),
            )
        }
    }
}

/// Rebuilds the derived files and lists what was written; of a sweep directory, every
/// variant's, then `sweep.md`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(sweep) = cas_experiment::sweep::sweep_of(&args.dir)? {
        return each_variant(&args.dir, &sweep, |dir| run(Args { dir }));
    }
    let options = AggregateOptions {
        expected_trials: expected_trials(&args.dir),
    };
    let (paper, settings) = paper_and_settings(&args.dir);
    let report = cas_report::rebuild(&args.dir, &paper, &settings, &options)?;
    for t in &report.aggregate.missing {
        println!("missing trial {}: {}", t.index, t.reason);
    }
    let more = report.aggregate.missing_count - report.aggregate.missing.len() as u64;
    if more > 0 {
        println!("… and {more} more missing trials");
    }
    for path in &report.plots.written {
        println!("wrote {}", path.display());
    }
    for why in &report.plots.skipped {
        println!("skipped: {why}");
    }
    println!("summary: {}", report.summary.display());
    Ok(())
}
