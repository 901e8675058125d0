//! Parameter sweeps: one spec whose `sweep` lists variants, each run into its own run
//! directory `OUT/<variant>/`, so a cluster can take the variants (and their trials) apart.
//!
//! The sweep directory holds `sweep.ron` (the spec verbatim), one complete run directory per
//! variant (each with its own `config.ron`, the variant's resolved spec), and `sweep.md`, a
//! table of every finished variant's last-episode metrics side by side.

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::run::{RunError, RunMode, RunOptions, RunSummary, default_out, run};
use crate::rundir::{self, write_atomic};
use cas_bundle::spec::{LoadedSpec, Setting, SpecOrigin};

/// What a sweep run reports.
#[derive(Clone, Debug)]
pub struct SweepSummary {
    /// The sweep directory.
    pub dir: PathBuf,
    /// The variants run, in spec order, with their run's summary.
    pub runs: Vec<(String, RunSummary)>,
    /// `sweep.md`'s text (empty for `--only-trial` and plan modes, which do not aggregate).
    pub table: String,
}

/// The run directory of variant `name` in the sweep directory `dir`.
pub fn variant_dir(dir: &Path, name: &str) -> PathBuf {
    dir.join(name)
}

/// Runs the sweep `loaded` as `options` say: every variant, or only `variant`, each into
/// `OUT/<variant>/` in `options.mode` (plan, one trial, resume or full), then rewrites
/// `OUT/sweep.md` from every variant that has finished.
///
/// A full run of the whole sweep prepares `OUT` as a run directory is prepared (refused if not
/// empty, unless `force`); a run of one variant leaves the other variants' directories alone.
///
/// # Errors
/// [`RunError::Variant`] for an unknown variant or a spec without a sweep; otherwise as
/// [`run`] for each variant (the first failure stops the sweep; finished variants stay).
pub fn run_sweep(
    loaded: &LoadedSpec,
    options: &RunOptions,
    variant: Option<&str>,
) -> Result<SweepSummary, RunError> {
    let spec = &loaded.spec;
    if spec.sweep.is_empty() {
        return Err(RunError::Variant(format!(
            "experiment `{}` has no sweep (no variants to run)",
            spec.name
        )));
    }
    let names: Vec<String> = match variant {
        Some(v) => {
            loaded
                .variant(v)
                .map_err(|e| RunError::Variant(e.to_string()))?;
            vec![v.to_string()]
        }
        None => spec
            .variant_names()
            .iter()
            .map(ToString::to_string)
            .collect(),
    };
    let dir = match (&options.out, options.mode) {
        (Some(out), _) => out.clone(),
        (None, RunMode::Full) => default_out(&spec.name, jiff::Timestamp::now()),
        (None, mode) => return Err(RunError::NeedsOut(mode.flag())),
    };
    // The sweep directory is held for the whole sweep (each variant's run locks its own).
    let _lock = if variant.is_none() && options.mode == RunMode::Full {
        Some(rundir::prepare(&dir, options.force)?)
    } else {
        fs::create_dir_all(&dir).map_err(rundir::io(&dir))?;
        None
    };
    if options.mode != RunMode::Plan {
        rundir::begin_sweep(&dir);
    }
    write_atomic(&dir.join("sweep.ron"), loaded.text.as_bytes())?;
    let mut runs = Vec::new();
    for name in &names {
        let one = loaded
            .variant(name)
            .map_err(|e| RunError::Variant(e.to_string()))?;
        let options = RunOptions {
            out: Some(variant_dir(&dir, name)),
            // A whole-sweep run has just emptied OUT; a single variant's --force is its own.
            force: options.force && variant.is_some(),
            ..options.clone()
        };
        // `run` of a plain spec handles every mode, plan included.
        let summary = run(&one, &options)?;
        runs.push((name.clone(), summary));
    }
    let table = match options.mode {
        RunMode::Plan | RunMode::OnlyTrial(_) => String::new(),
        RunMode::Full | RunMode::Resume => {
            let table = sweep_table(loaded, &dir)?;
            write_atomic(&dir.join("sweep.md"), table.as_bytes())?;
            table
        }
    };
    Ok(SweepSummary { dir, runs, table })
}

/// The sweep spec of the sweep directory `dir` (its `sweep.ron`), if `dir` is one.
///
/// # Errors
/// A `sweep.ron` that cannot be read or parsed, or is not a sweep.
pub fn sweep_of(dir: &Path) -> Result<Option<LoadedSpec>, RunError> {
    let path = dir.join("sweep.ron");
    let text = match fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(rundir::io(&path)(e).into()),
    };
    let src = cas_domain::SourceFile::new(path.display().to_string(), text);
    let loaded = LoadedSpec::parse(&src, SpecOrigin::File(path.clone()))?;
    if loaded.spec.sweep.is_empty() {
        return Err(RunError::Variant(format!(
            "{} is not a sweep (it has no `sweep` list)",
            path.display()
        )));
    }
    Ok(Some(loaded))
}

/// Rewrites `dir/sweep.md` from the variants' `metrics/` (after `cas aggregate` or `cas plot`
/// of the variants) and returns its text.
///
/// # Errors
/// As [`sweep_of`], with `dir` not a sweep directory; a metrics file that cannot be read.
pub fn rebuild_table(dir: &Path) -> Result<String, RunError> {
    let loaded = sweep_of(dir)?.ok_or_else(|| {
        RunError::Variant(format!(
            "{} is not a sweep directory (no sweep.ron)",
            dir.display()
        ))
    })?;
    let table = sweep_table(&loaded, dir)?;
    write_atomic(&dir.join("sweep.md"), table.as_bytes())?;
    Ok(table)
}

#[derive(Deserialize)]
struct SubsetRow {
    episode: u32,
    subset: String,
    mean: f64,
    stderr: f64,
    n: u32,
}

#[derive(Deserialize)]
struct SeriesRow {
    episode: u32,
    mean: f64,
    stderr: f64,
    n: u32,
}

/// One cell: the last episode's `mean ± stderr` of a series, as percent when `percent`.
struct Cell {
    text: String,
    episode: u32,
}

fn cell(mean: f64, stderr: f64, percent: bool) -> String {
    let k = if percent { 100.0 } else { 1.0 };
    format!("{:.1} ± {:.1}", k * mean, k * stderr)
}

fn last_series(path: &Path) -> Result<Option<Cell>, RunError> {
    let mut last: Option<SeriesRow> = None;
    for row in read_rows::<SeriesRow>(path)? {
        if row.n > 0 && last.as_ref().is_none_or(|l| row.episode >= l.episode) {
            last = Some(row);
        }
    }
    Ok(last.map(|r| Cell {
        text: cell(r.mean, r.stderr, false),
        episode: r.episode,
    }))
}

fn last_subset(path: &Path, subset: &str) -> Result<Option<Cell>, RunError> {
    let mut last: Option<SubsetRow> = None;
    for row in read_rows::<SubsetRow>(path)? {
        if row.subset == subset
            && row.n > 0
            && last.as_ref().is_none_or(|l| row.episode >= l.episode)
        {
            last = Some(row);
        }
    }
    Ok(last.map(|r| Cell {
        text: cell(r.mean, r.stderr, true),
        episode: r.episode,
    }))
}

fn read_rows<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<Vec<T>, RunError> {
    let bad = |e: csv::Error| RunError::Variant(format!("cannot read {}: {e}", path.display()));
    let mut reader = csv::Reader::from_path(path).map_err(bad)?;
    reader
        .deserialize()
        .collect::<Result<Vec<T>, _>>()
        .map_err(bad)
}

fn setting_text(s: &Setting) -> String {
    ron::to_string(s).unwrap_or_else(|_| format!("{s:?}"))
}

/// `sweep.md`: one row per variant whose run directory has its aggregated metrics.
fn sweep_table(loaded: &LoadedSpec, dir: &Path) -> Result<String, RunError> {
    let spec = &loaded.spec;
    let mut out = String::new();
    let w = &mut out;
    let _ = writeln!(w, "# {}: parameter sweep\n", spec.name);
    let _ = writeln!(
        w,
        "Each variant is the spec `{}` with the settings shown, run into its own directory \
         below this one (its `config.ron` is the resolved spec). Every `a ± b` is the mean over \
         trials ± its standard error at the variant's last episode (level-optimality in \
         percent; signals are ⊕ + ⊖ + ⊘, cumulative). A variant without results is listed as \
         not finished.\n",
        loaded.source_name()
    );
    let _ = writeln!(
        w,
        "| Variant | Settings | Episode | LO all | LO visited | LO reachable | Signals | V̄(s̄₀) |"
    );
    let _ = writeln!(w, "|---|---|--:|--:|--:|--:|--:|--:|");
    for v in &spec.sweep {
        let settings = if v.set.is_empty() {
            "(the base spec)".to_string()
        } else {
            v.set
                .iter()
                .map(setting_text)
                .collect::<Vec<_>>()
                .join(", ")
        };
        let metrics = variant_dir(dir, &v.name).join("metrics");
        if !metrics.join("level_optimality.csv").exists() {
            let _ = writeln!(
                w,
                "| {} | `{settings}` | — | not finished | | | | |",
                v.name
            );
            continue;
        }
        let lo = |subset: &str| last_subset(&metrics.join("level_optimality.csv"), subset);
        let (all, visited, reachable) = (lo("all")?, lo("visited")?, lo("reachable")?);
        let signals = last_series(&metrics.join("cumulative_signals.csv"))?;
        let cost = last_series(&metrics.join("expected_cost.csv"))?;
        let text = |c: &Option<Cell>| c.as_ref().map_or("—".to_string(), |c| c.text.clone());
        let episode = all
            .as_ref()
            .map_or("—".to_string(), |c| c.episode.to_string());
        let _ = writeln!(
            w,
            "| {} | `{settings}` | {episode} | {} | {} | {} | {} | {} |",
            v.name,
            text(&all),
            text(&visited),
            text(&reachable),
            text(&signals),
            text(&cost)
        );
    }
    Ok(out)
}
