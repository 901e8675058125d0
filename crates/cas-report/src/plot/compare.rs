//! `cas compare`: several run directories (a sweep's variants, or runs with different settings)
//! side by side in one figure and one table, read from their `metrics/`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{
    BLUE, Figure, GREEN, GREY, Header, ORANGE, PURPLE, SKY, VERMILLION, YELLOW, check_finite,
    draw_band_line, draw_gapped_band_line, e2s, ensure_font, episode_chart, legend, lo_percent,
    padded, render,
};
use crate::ReportError;
use crate::fsio;
use crate::metrics::{EpisodeStat, METRICS_DIR, Metrics};
use crate::rows::Subset;
use crate::stats::pm;

/// The table [`compare`] writes.
pub const COMPARE_TABLE: &str = "compare.md";
/// The stem of the figure [`compare`] writes (`compare.svg`, `compare.png`).
pub const COMPARE_FIGURE: &str = "compare";

/// One run directory to compare, and the name it goes by in the figure and the table.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CompareRun {
    /// The legend and table name (for instance the directory's last component).
    pub label: String,
    /// The run directory (with `metrics/`, as `cas aggregate` writes it).
    pub dir: PathBuf,
}

/// What [`compare`] wrote.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct CompareOutput {
    /// The files written, in order: the table, then the figure's SVG and PNG.
    pub written: Vec<PathBuf>,
}

/// Reads every run's `metrics/` and writes into `out` (created if needed) `compare.md`, one row
/// per run at its last episode (level-optimality over all, visited and reachable states,
/// cumulative signals both ways, V̄(s̄₀) and V̄(s̄₀) under λᴴ, each mean ± standard error), and
/// `compare.{svg,png}`: level-optimality over all and over reachable states, cumulative ⊕ ⊖ ⊘
/// signals and the expected cost per episode, one line (with its band) per run.
///
/// Every run is read before anything is written, so a bad run leaves `out` as it was.
///
/// # Errors
/// No run, two runs with the same label, a run whose `metrics/` is missing, malformed or holds
/// a non-finite value (the error names the file), or a file that cannot be written.
pub fn compare(runs: &[CompareRun], out: &Path) -> Result<CompareOutput, ReportError> {
    if runs.is_empty() {
        return Err(ReportError::row(out, None, "no run to compare"));
    }
    for (i, run) in runs.iter().enumerate() {
        if let Some(other) = runs[..i].iter().find(|r| r.label == run.label) {
            return Err(ReportError::row(
                &run.dir,
                None,
                format!(
                    "the label `{}` is also the label of {} (give each run its own)",
                    run.label,
                    other.dir.display()
                ),
            ));
        }
    }
    let mut metrics = Vec::with_capacity(runs.len());
    for run in runs {
        let m = Metrics::read(&run.dir.join(METRICS_DIR))?;
        check_finite(&run.dir, &m)?;
        if m.expected_cost.is_empty() {
            return Err(ReportError::row(
                &run.dir.join(METRICS_DIR).join("expected_cost.csv"),
                None,
                "no rows",
            ));
        }
        metrics.push(m);
    }
    ensure_font().map_err(|message| ReportError::Plot {
        path: out.to_path_buf(),
        message,
    })?;
    fsio::create_dir(out)?;
    let table = table(runs, &metrics);
    let table_path = out.join(COMPARE_TABLE);
    fsio::write_file(&table_path, table.as_bytes())?;
    let mut written = vec![table_path];
    let series: Vec<(&str, &Metrics)> = runs
        .iter()
        .map(|r| r.label.as_str())
        .zip(&metrics)
        .collect();
    written.extend(render(&Comparison { runs: &series }, out, COMPARE_FIGURE)?);
    Ok(CompareOutput { written })
}

/// `mean ± stderr`, in percent for fractions.
/// `mean ± stderr`: fractions in percent as `summary.md` prints them ([`pm`]), other values
/// with two decimals.
fn cell(mean: Option<f64>, stderr: Option<f64>, percent: bool) -> String {
    match (mean, stderr) {
        (Some(m), Some(s)) if percent => pm(100.0 * m, 100.0 * s),
        (Some(m), Some(s)) => format!("{m:.2} ± {s:.2}"),
        _ => "—".to_string(),
    }
}

fn last_of(rows: &[EpisodeStat]) -> String {
    rows.last().map_or("—".to_string(), |r| {
        cell(Some(r.mean), Some(r.stderr), false)
    })
}

/// The Markdown table of `compare.md`.
fn table(runs: &[CompareRun], metrics: &[Metrics]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Runs compared\n");
    let _ = writeln!(
        s,
        "Each run at its last episode, mean ± standard error over its trials (level-optimality \
         in percent; signals cumulative; V̄(s̄₀) under λᴴ is `metrics/competence_cost.csv`, — \
         where the run did not record it). The figure is `compare.{{svg,png}}`.\n"
    );
    let _ = writeln!(
        s,
        "| Run | Directory | Episode | Trials | LO all | LO visited | LO reachable | Signals ⊕⊖⊘ \
         | Signals, all four | V̄(s̄₀) | V̄(s̄₀) under λᴴ |"
    );
    let _ = writeln!(s, "|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|");
    for (run, m) in runs.iter().zip(metrics) {
        let last = m.expected_cost.last().map_or(0, |r| r.episode);
        let lo = |subset| {
            m.level_optimality_at(last, subset)
                .map_or("—".to_string(), |r| cell(r.mean, r.stderr, true))
        };
        let (_, trials) = m.trial_count_range();
        let _ = writeln!(
            s,
            "| {} | `{}` | {last} | {trials} | {} | {} | {} | {} | {} | {} | {} |",
            run.label.replace('|', "\\|"),
            run.dir.display(),
            lo(Subset::All),
            lo(Subset::Visited),
            lo(Subset::Reachable),
            last_of(&m.cumulative_signals),
            last_of(&m.cumulative_signals_all),
            last_of(&m.expected_cost),
            last_of(&m.competence_cost),
        );
    }
    s
}

/// The colour of the `i`-th run: the Okabe–Ito colours, the two most different first.
fn run_colour(i: usize) -> RGBColor {
    const PALETTE: [RGBColor; 8] = [BLUE, VERMILLION, GREEN, ORANGE, SKY, PURPLE, YELLOW, GREY];
    PALETTE[i % PALETTE.len()]
}

/// The four panels of `compare.{svg,png}`.
struct Comparison<'a> {
    runs: &'a [(&'a str, &'a Metrics)],
}

impl Comparison<'_> {
    /// The last episode over every run (the shared x axis).
    fn last(&self) -> u32 {
        self.runs
            .iter()
            .filter_map(|(_, m)| m.expected_cost.last().map(|r| r.episode))
            .max()
            .unwrap_or(0)
    }

    /// A panel of level-optimality over `subset`, one line per run (gaps where a subset is
    /// empty), with the legend.
    fn level_optimality<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        subset: Subset,
        y_desc: &str,
    ) -> Result<(), String> {
        let mut chart =
            episode_chart(area, self.last(), 0.0..105.0, 40, ("episode", y_desc), true)?;
        for (i, (label, m)) in self.runs.iter().enumerate() {
            let colour = run_colour(i);
            draw_gapped_band_line(&mut chart, &lo_percent(m, subset), colour, 0.15, label)?;
        }
        legend(&mut chart, SeriesLabelPosition::LowerRight)
    }

    /// A panel of one per-episode statistic, one line per run.
    fn stat<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        rows: impl Fn(&Metrics) -> &[EpisodeStat],
        y_desc: &str,
        from_zero: bool,
    ) -> Result<(), String> {
        let all = || self.runs.iter().flat_map(|(_, m)| rows(m).iter());
        let hi = all()
            .map(|r| r.mean + r.stderr)
            .fold(f64::NEG_INFINITY, f64::max);
        let lo = all()
            .map(|r| r.mean - r.stderr)
            .fold(f64::INFINITY, f64::min);
        let y = if from_zero {
            0.0..hi.max(1.0) * 1.05
        } else {
            padded(lo, hi)
        };
        let mut chart = episode_chart(area, self.last(), y, 50, ("episode", y_desc), from_zero)?;
        for (i, (_, m)) in self.runs.iter().enumerate() {
            let points: Vec<(f64, f64, f64)> = rows(m)
                .iter()
                .map(|r| (f64::from(r.episode), r.mean, r.stderr))
                .collect();
            draw_band_line(&mut chart, &points, run_colour(i), 0.15, None)?;
        }
        Ok(())
    }
}

impl Figure for Comparison<'_> {
    fn size(&self) -> (u32, u32) {
        (1600, 1000 + Header::HEIGHT)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(e2s)?;
        let n = self.runs.len();
        let header = Header {
            title: format!("{n} run{} compared", if n == 1 { "" } else { "s" }),
            subtitle: "each line: the mean over the run's trials, with a ±standard error band"
                .into(),
        };
        let body = header.draw(root)?;
        let panels = body.split_evenly((2, 2));
        self.level_optimality(&panels[0], Subset::All, "level-optimal, all states (%)")?;
        self.level_optimality(
            &panels[1],
            Subset::Reachable,
            "level-optimal, reachable states (%)",
        )?;
        self.stat(
            &panels[2],
            |m| &m.cumulative_signals,
            "cumulative signals ⊕ ⊖ ⊘",
            true,
        )?;
        self.stat(
            &panels[3],
            |m| &m.expected_cost,
            "expected cost V(s0)",
            false,
        )
    }
}
