//! `summary.md`: the paper-style tables of a run, beside the paper's reported values.
//!
//! One module per part of the file, in its order: `header` (title, trials, how to read the
//! values, settings), `levels` (actions per level, level-optimality), `costs` (expected cost),
//! `signals` (feedback signals, truncated episodes), `maps` (policy maps); `note` the note under
//! a table on why it can differ from the paper, `paper` the paper's reported values.

use std::path::Path;

use crate::fsio;
use crate::settings::RunSettings;
use crate::{Aggregate, AggregateOptions, ReportError};

mod costs;
mod header;
mod levels;
mod maps;
mod note;
mod paper;
mod signals;

pub use note::DIFFERENCES_ANCHOR;
pub use paper::{
    Claim, PaperCurve, PaperLevelOptimality, PaperLevelRow, PaperNotes, PaperReference, Relation,
};

/// The summary's file name in the run directory.
pub const SUMMARY_FILE: &str = "summary.md";

/// Renders `summary.md` for `aggregate` beside `paper`'s values, with the run's `settings`.
/// Deterministic: numbers are printed with one decimal (`{:.1}`), costs with two.
pub fn render_summary(
    aggregate: &Aggregate,
    paper: &PaperReference,
    settings: &RunSettings,
) -> String {
    let mut s = String::new();
    header::write_header(&mut s, aggregate, paper, settings);
    levels::write_actions_per_level(&mut s, aggregate, paper, settings);
    costs::write_expected_cost(&mut s, aggregate, paper, settings);
    levels::write_level_optimality(&mut s, aggregate, paper, settings);
    signals::write_signals(&mut s, aggregate, paper, settings);
    signals::write_truncation(&mut s, aggregate, paper, settings);
    maps::write_policy_maps(&mut s, aggregate, paper, settings);
    s
}

/// Reads the run's completed trials (as [`Aggregate::load`] does; `metrics/` is not needed),
/// renders `summary.md` beside `paper` with `settings` and writes it atomically. Returns the
/// text.
pub fn summarize(
    run_dir: &Path,
    paper: &PaperReference,
    settings: &RunSettings,
) -> Result<String, ReportError> {
    let aggregate = Aggregate::load(run_dir, &AggregateOptions::default())?;
    let text = render_summary(&aggregate, paper, settings);
    fsio::write_file(&run_dir.join(SUMMARY_FILE), text.as_bytes())?;
    Ok(text)
}
