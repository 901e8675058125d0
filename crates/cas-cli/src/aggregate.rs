//! `cas aggregate DIR`: rebuild `metrics/` from `trials/`.

use std::path::PathBuf;

use cas_report::AggregateOptions;

/// Arguments of `cas aggregate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The run directory.
    pub dir: PathBuf,
}

/// The number of trials the run's manifest says it should have, if it can be read.
pub fn expected_trials(dir: &std::path::Path) -> Option<u32> {
    let text = std::fs::read_to_string(dir.join("manifest.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    v.get("trials")?
        .as_u64()
        .and_then(|n| u32::try_from(n).ok())
}

/// Runs `f` on every variant directory of the sweep in `dir` that exists, then rebuilds
/// `dir/sweep.md`.
pub fn each_variant(
    dir: &std::path::Path,
    sweep: &cas_experiment::LoadedSpec,
    mut f: impl FnMut(PathBuf) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    for name in sweep.spec.variant_names() {
        let variant = cas_experiment::sweep::variant_dir(dir, name);
        if variant.join("config.ron").exists() {
            println!("{name}:");
            f(variant)?;
        } else {
            println!(
                "{name}: not started ({} has no config.ron)",
                variant.display()
            );
        }
    }
    cas_experiment::sweep::rebuild_table(dir)?;
    println!("sweep table: {}", dir.join("sweep.md").display());
    Ok(())
}

/// Rebuilds `metrics/` and says which trials are missing; of a sweep directory, every
/// variant's, then `sweep.md`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(sweep) = cas_experiment::sweep::sweep_of(&args.dir)? {
        return each_variant(&args.dir, &sweep, |dir| run(Args { dir }));
    }
    let options = AggregateOptions {
        expected_trials: expected_trials(&args.dir),
    };
    let agg = cas_report::aggregate_with(&args.dir, &options)?;
    println!(
        "aggregated {} trial{} into {}",
        agg.trials.len(),
        if agg.trials.len() == 1 { "" } else { "s" },
        args.dir.join(cas_report::METRICS_DIR).display()
    );
    if agg.missing.is_empty() {
        println!("missing trials: none");
    } else {
        for t in &agg.missing {
            println!("missing trial {}: {}", t.index, t.reason);
        }
        let more = agg.missing_count - agg.missing.len() as u64;
        if more > 0 {
            println!("… and {more} more missing trials");
        }
    }
    Ok(())
}
