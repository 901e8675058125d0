//! `cas plot DIR`: rebuild `metrics/`, `plots/` and `summary.md` from `trials/`.

use std::path::{Path, PathBuf};

use cas_report::{AggregateOptions, PaperReference, RunSettings};
use serde_json::json;

use crate::aggregate::{Report, aggregate_json, each_variant, expected_trials, missing_lines};

/// Arguments of `cas plot`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The run directory.
    pub dir: PathBuf,
    /// Print one JSON object (the trials counted, the missing ones, the plots and summary
    /// written; of a sweep, one entry per variant) instead of the text lines.
    #[arg(long)]
    pub json: bool,
}

/// The paper reference and the settings of the run: its `config.ron` names the experiment, and
/// its `inputs/domain/` holds the domain files τ and the human's ε come from.
fn paper_and_settings(dir: &Path) -> (PaperReference, RunSettings) {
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

/// Rebuilds the derived files of the run directory `dir`.
fn plot_one(dir: &Path) -> anyhow::Result<Report> {
    let options = AggregateOptions {
        expected_trials: expected_trials(dir),
    };
    let (paper, settings) = paper_and_settings(dir);
    let report = cas_report::rebuild(dir, &paper, &settings, &options)?;
    let mut lines = missing_lines(&report.aggregate, false);
    for path in &report.plots.written {
        lines.push(format!("wrote {}", path.display()));
    }
    for why in &report.plots.skipped {
        lines.push(format!("skipped: {why}"));
    }
    lines.push(format!("summary: {}", report.summary.display()));
    let mut map = aggregate_json(&report.aggregate);
    map.insert("metrics".into(), json!(dir.join(cas_report::METRICS_DIR)));
    map.insert("plots".into(), json!(report.plots.written));
    map.insert(
        "skipped".into(),
        json!(
            report
                .plots
                .skipped
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
        ),
    );
    map.insert("summary".into(), json!(report.summary));
    Ok(Report {
        lines,
        json: serde_json::Value::Object(map),
    })
}

/// Rebuilds the derived files and lists what was written; of a sweep directory, every
/// variant's, then `sweep.md`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(sweep) = cas_experiment::sweep::sweep_of(&args.dir)? {
        return each_variant(&args.dir, &sweep, args.json, plot_one);
    }
    plot_one(&args.dir)?.print(args.json)
}
