//! `cas aggregate DIR`: rebuild `metrics/` from `trials/`.

use std::path::{Path, PathBuf};

use cas_report::{Aggregate, AggregateOptions};
use serde_json::{Value, json};

/// Arguments of `cas aggregate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The run directory.
    pub dir: PathBuf,
    /// Print one JSON object (the trials counted, the missing ones and the files written;
    /// of a sweep, one entry per variant) instead of the text lines.
    #[arg(long)]
    pub json: bool,
}

/// The number of trials the run's manifest says it should have, if it can be read.
pub fn expected_trials(dir: &Path) -> Option<u32> {
    let text = std::fs::read_to_string(dir.join("manifest.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    v.get("trials")?
        .as_u64()
        .and_then(|n| u32::try_from(n).ok())
}

/// Runs `one` on every variant directory of the sweep in `dir` that exists, then rebuilds
/// `dir/sweep.md`. Prints each variant's text as it goes, or, with `json`, one object at the
/// end: `{"sweep": dir, "variants": [{"name", "dir", "started", "result"}], "table": path}`
/// (`result` is the variant's own JSON object, absent for a variant not started).
pub fn each_variant(
    dir: &Path,
    sweep: &cas_experiment::LoadedSpec,
    json: bool,
    mut one: impl FnMut(&Path) -> anyhow::Result<Report>,
) -> anyhow::Result<()> {
    let mut variants = Vec::new();
    for name in sweep.spec.variant_names() {
        let variant = cas_experiment::sweep::variant_dir(dir, name);
        if variant.join("config.ron").exists() {
            let report = one(&variant)?;
            if !json {
                println!("{name}:");
                report.print_text();
            }
            variants.push(json!({
                "name": name, "dir": variant, "started": true, "result": report.json,
            }));
        } else {
            if !json {
                println!(
                    "{name}: not started ({} has no config.ron)",
                    variant.display()
                );
            }
            variants.push(json!({"name": name, "dir": variant, "started": false}));
        }
    }
    cas_experiment::sweep::rebuild_table(dir)?;
    let table = dir.join("sweep.md");
    if json {
        let value = json!({"sweep": dir, "variants": variants, "table": table});
        println!("{}", serde_json::to_string_pretty(&value)?);
    } else {
        println!("sweep table: {}", table.display());
    }
    Ok(())
}

/// What one run directory's `aggregate` or `plot` did: its text lines and the same as JSON.
pub struct Report {
    /// The lines printed without `--json`.
    pub lines: Vec<String>,
    /// The object printed with `--json`.
    pub json: Value,
}

impl Report {
    /// Prints the text lines.
    pub fn print_text(&self) {
        for line in &self.lines {
            println!("{line}");
        }
    }

    /// Prints the text lines, or the JSON object with `json`.
    pub fn print(&self, json: bool) -> anyhow::Result<()> {
        if json {
            println!("{}", serde_json::to_string_pretty(&self.json)?);
        } else {
            self.print_text();
        }
        Ok(())
    }
}

/// The lines saying which trials are missing (none, or the listed ones and how many more).
pub fn missing_lines(agg: &Aggregate, say_none: bool) -> Vec<String> {
    let mut lines = Vec::new();
    if agg.missing.is_empty() {
        if say_none {
            lines.push("missing trials: none".to_string());
        }
        return lines;
    }
    for t in &agg.missing {
        lines.push(format!("missing trial {}: {}", t.index, t.reason));
    }
    let more = agg.missing_count - agg.missing.len() as u64;
    if more > 0 {
        lines.push(format!("… and {more} more missing trials"));
    }
    lines
}

/// The JSON fields every report of an aggregation has: the run directory, the trials counted
/// (index and episodes) and the missing ones (the first listed, and how many in all).
pub fn aggregate_json(agg: &Aggregate) -> serde_json::Map<String, Value> {
    let trials: Vec<Value> = agg
        .trials
        .iter()
        .map(|t| json!({"index": t.index, "episodes": t.episodes}))
        .collect();
    let missing: Vec<Value> = agg
        .missing
        .iter()
        .map(|t| json!({"index": t.index, "reason": t.reason.to_string()}))
        .collect();
    let mut map = serde_json::Map::new();
    map.insert("dir".into(), json!(agg.run_dir));
    map.insert("trials".into(), Value::Array(trials));
    map.insert("missing".into(), Value::Array(missing));
    map.insert("missing_count".into(), json!(agg.missing_count));
    map
}

/// Rebuilds `metrics/` of the run directory `dir`.
fn aggregate_one(dir: &Path) -> anyhow::Result<Report> {
    let options = AggregateOptions {
        expected_trials: expected_trials(dir),
    };
    let agg = cas_report::aggregate_with(dir, &options)?;
    let metrics = dir.join(cas_report::METRICS_DIR);
    let mut lines = vec![format!(
        "aggregated {} trial{} into {}",
        agg.trials.len(),
        if agg.trials.len() == 1 { "" } else { "s" },
        metrics.display()
    )];
    lines.extend(missing_lines(&agg, true));
    let mut map = aggregate_json(&agg);
    map.insert("metrics".into(), json!(metrics));
    Ok(Report {
        lines,
        json: Value::Object(map),
    })
}

/// Rebuilds `metrics/` and says which trials are missing; of a sweep directory, every
/// variant's, then `sweep.md`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(sweep) = cas_experiment::sweep::sweep_of(&args.dir)? {
        return each_variant(&args.dir, &sweep, args.json, aggregate_one);
    }
    aggregate_one(&args.dir)?.print(args.json)
}
