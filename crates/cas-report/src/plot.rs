//! `plots/`: the expected-cost curve, level-optimality with cumulative signals, and the policy
//! maps, each as SVG and PNG.
//!
//! Text is drawn with DejaVu Sans embedded by the `dejavu` crate and registered with plotters'
//! `ab_glyph` font registry under the family `sans-serif`, so no system font or font library is
//! needed. (SVG files reference `font-family="sans-serif"`; viewers use their own sans font.)

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::ReportError;
use crate::fsio;
use crate::metrics::{EpisodeStat, METRICS_DIR, Metrics};
use crate::read;
use crate::rows::{EpisodeRow, PolicyRow, Subset};
use crate::settings::RunSettings;
use crate::stats::mean_stderr;

/// The plots directory inside a run directory.
pub const PLOTS_DIR: &str = "plots";

const FONT: &str = "sans-serif";

/// What [`plot`] wrote and what it skipped.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PlotOutput {
    /// Every file written, in order.
    pub written: Vec<PathBuf>,
    /// One line per plot not drawn, saying why.
    pub skipped: Vec<String>,
}

/// Registers the embedded font once per process. The registry is global.
fn ensure_font() -> Result<(), String> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
            .map_err(|_| "the embedded DejaVu Sans font is invalid".to_string())?;
        plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold())
            .map_err(|_| "the embedded DejaVu Sans Bold font is invalid".to_string())
    })
    .clone()
}

fn e2s<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// A figure drawable on any plotters backend.
trait Figure {
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// Draws `figure` to `dir/stem.svg` and `dir/stem.png`, each through a temporary file.
fn render<F: Figure>(figure: &F, dir: &Path, stem: &str) -> Result<Vec<PathBuf>, ReportError> {
    let size = figure.size();
    let svg_path = dir.join(format!("{stem}.svg"));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        figure
            .draw(&root)
            .and_then(|()| root.present().map_err(e2s))
            .map_err(|message| ReportError::Plot {
                path: svg_path.clone(),
                message,
            })?;
    }
    fsio::write_file(&svg_path, svg.as_bytes())?;

    let png_path = dir.join(format!("{stem}.png"));
    let tmp = cas_domain::temp_path(&png_path, true);
    let drawn = {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        figure
            .draw(&root)
            .and_then(|()| root.present().map_err(e2s))
    };
    if let Err(message) = drawn {
        let _ = fs::remove_file(&tmp);
        return Err(ReportError::Plot {
            path: png_path,
            message,
        });
    }
    fsio::rename(&tmp, &png_path)?;
    Ok(vec![svg_path, png_path])
}

/// Okabe–Ito colours (distinguishable with the common colour-vision deficiencies).
const BLUE: RGBColor = RGBColor(0, 114, 178);
const ORANGE: RGBColor = RGBColor(230, 159, 0);
const GREEN: RGBColor = RGBColor(0, 158, 115);
const VERMILLION: RGBColor = RGBColor(213, 94, 0);
const SKY: RGBColor = RGBColor(86, 180, 233);
const PURPLE: RGBColor = RGBColor(204, 121, 167);
const YELLOW: RGBColor = RGBColor(240, 228, 66);
const GREY: RGBColor = RGBColor(110, 110, 110);
const EMPTY_CELL: RGBColor = RGBColor(235, 235, 235);

/// The colour of level `i` in the policy maps: l0 vermillion, l1 orange, l2 sky blue,
/// l3 bluish green, then further colours for domains with more levels.
fn level_colour(i: usize) -> RGBColor {
    const PALETTE: [RGBColor; 8] = [VERMILLION, ORANGE, SKY, GREEN, BLUE, PURPLE, YELLOW, GREY];
    PALETTE[i % PALETTE.len()]
}

fn trials_text_of(n: usize) -> String {
    trials_text((n as u64, n as u64))
}

fn trials_text(range: (u64, u64)) -> String {
    match range {
        (a, b) if a == b => format!("{b} trial{}", if b == 1 { "" } else { "s" }),
        (a, b) => format!("{a}–{b} trials"),
    }
}

/// Labels integer ticks only (episode axes).
fn episode_label(x: &f64) -> String {
    if (x - x.round()).abs() < 1e-9 {
        format!("{x:.0}")
    } else {
        String::new()
    }
}

/// How many x labels to ask for: one per episode for short runs, at most 10.
fn x_labels(last: u32) -> usize {
    (last as usize + 1).clamp(2, 10)
}

/// The legend mark of a line with a band: a shaded box behind a line segment.
macro_rules! band_mark {
    ($colour:expr) => {{
        let colour = $colour;
        move |(x, y): (i32, i32)| {
            EmptyElement::at((x, y))
                + Rectangle::new([(0, -7), (24, 7)], colour.mix(0.25).filled())
                + PathElement::new(vec![(0, 0), (24, 0)], colour.stroke_width(3))
        }
    }};
}

/// The title and subtitle lines of a figure; `subtitle` names the run's key settings and the
/// trials averaged.
struct Header {
    title: String,
    subtitle: String,
}

impl Header {
    fn new(settings: &RunSettings, what: &str, trials: &str) -> Header {
        let title = if settings.experiment.is_empty() {
            what.to_string()
        } else {
            format!("{}: {what}", settings.experiment)
        };
        let averaged = format!("mean ± standard error over {trials}");
        let subtitle = if settings.brief.is_empty() {
            averaged
        } else {
            format!("{} · {averaged}", settings.brief)
        };
        Header { title, subtitle }
    }

    /// Height of the header in pixels.
    const HEIGHT: u32 = 64;

    /// Draws the header at the top of `root` and returns the area below it.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<DrawingArea<DB, Shift>, String> {
        let (head, body) = root.split_vertically(Self::HEIGHT);
        let title = TextStyle::from((FONT, 24).into_font()).color(&BLACK);
        let sub = TextStyle::from((FONT, 16).into_font()).color(&GREY);
        head.draw(&Text::new(self.title.clone(), (20, 10), title))
            .map_err(e2s)?;
        head.draw(&Text::new(self.subtitle.clone(), (20, 40), sub))
            .map_err(e2s)?;
        Ok(body)
    }
}

/// An x range that is never empty.
fn x_range(last: u32) -> std::ops::Range<f64> {
    0.0..f64::from(last.max(1))
}

/// A padded y range covering every value (all finite: the metrics are checked).
fn padded(lo: f64, hi: f64) -> std::ops::Range<f64> {
    if hi <= lo {
        return (lo - 1.0)..(hi + 1.0);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad)..(hi + pad)
}

/// The closed polygon of a ±stderr band.
fn band(points: &[(f64, f64, f64)]) -> Vec<(f64, f64)> {
    let upper = points.iter().map(|&(x, m, s)| (x, m + s));
    let lower = points.iter().rev().map(|&(x, m, s)| (x, m - s));
    upper.chain(lower).collect()
}

/// Splits a series with gaps (`None`) into runs of consecutive present points.
fn runs(points: &[(f64, Option<(f64, f64)>)]) -> Vec<Vec<(f64, f64, f64)>> {
    let mut out = vec![Vec::new()];
    for &(x, v) in points {
        match v {
            Some((m, s)) => out
                .last_mut()
                .expect("`out` starts with one run and only grows")
                .push((x, m, s)),
            None => {
                if !out
                    .last()
                    .expect("`out` starts with one run and only grows")
                    .is_empty()
                {
                    out.push(Vec::new());
                }
            }
        }
    }
    out.retain(|r| !r.is_empty());
    out
}

/// The legend of a chart, in the lower right.
fn legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .label_font((FONT, 18))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(position)
        .draw()
        .map_err(e2s)
}

/// The axes every episode chart shares: episodes on x (up to `last`), `y` on y, the workspace's
/// fonts and grid, with the axis descriptions `x_desc` and `y_desc`; `whole_y` labels y with
/// whole numbers. `x_area` is the height of the x label area.
fn episode_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    last: u32,
    y: std::ops::Range<f64>,
    x_area: u32,
    (x_desc, y_desc): (&str, &str),
    whole_y: bool,
) -> Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>, String> {
    let mut chart = ChartBuilder::on(area)
        .margin(15)
        .x_label_area_size(x_area)
        .y_label_area_size(80)
        .build_cartesian_2d(x_range(last), y)
        .map_err(e2s)?;
    let whole = |y: &f64| format!("{y:.0}");
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(x_desc)
        .y_desc(y_desc)
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .x_labels(x_labels(last))
        .x_label_formatter(&episode_label)
        .light_line_style(RGBColor(238, 238, 238));
    if whole_y {
        mesh.y_label_formatter(&whole);
    }
    mesh.draw().map_err(e2s)?;
    Ok(chart)
}

/// One series with its standard-error band: the band filled in `colour` at `alpha`, the mean
/// as a 2-pixel line labelled `label` in the legend (unlabelled when `None`).
fn draw_band_line<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    points: &[(f64, f64, f64)],
    colour: RGBColor,
    alpha: f64,
    label: Option<String>,
) -> Result<(), String> {
    chart
        .draw_series(std::iter::once(Polygon::new(
            band(points),
            colour.mix(alpha).filled(),
        )))
        .map_err(e2s)?;
    let line = chart
        .draw_series(LineSeries::new(
            points.iter().map(|&(x, m, _)| (x, m)),
            colour.stroke_width(2),
        ))
        .map_err(e2s)?;
    if let Some(label) = label {
        line.label(label).legend(band_mark!(colour));
    }
    Ok(())
}

/// Level-optimality over `subset` per episode, in percent (mean, stderr); `None` where no
/// trial had a state of the subset.
fn lo_percent(m: &Metrics, subset: Subset) -> Vec<(f64, Option<(f64, f64)>)> {
    m.level_optimality
        .iter()
        .filter(|r| r.subset == subset)
        .map(|r| {
            (
                f64::from(r.episode),
                r.mean.zip(r.stderr).map(|(m, s)| (100.0 * m, 100.0 * s)),
            )
        })
        .collect()
}

/// A band and a line per contiguous stretch of `points` (gaps where a value is `None`),
/// labelled `label` once in the legend.
fn draw_gapped_band_line<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    points: &[(f64, Option<(f64, f64)>)],
    colour: RGBColor,
    alpha: f64,
    label: &str,
) -> Result<(), String> {
    let pieces = runs(points);
    for piece in &pieces {
        chart
            .draw_series(std::iter::once(Polygon::new(
                band(piece),
                colour.mix(alpha).filled(),
            )))
            .map_err(e2s)?;
    }
    for (k, piece) in pieces.iter().enumerate() {
        let line = chart
            .draw_series(LineSeries::new(
                piece.iter().map(|&(x, m, _)| (x, m)),
                colour.stroke_width(2),
            ))
            .map_err(e2s)?;
        if k == 0 {
            line.label(label.to_string()).legend(band_mark!(colour));
        }
    }
    Ok(())
}

/// Rejects metrics files edited to hold `NaN` or `inf`, which no axis can show.
fn check_finite(run_dir: &Path, m: &Metrics) -> Result<(), ReportError> {
    let dir = run_dir.join(METRICS_DIR);
    let [e, _, l, c, ca, _, _, cc, _] = crate::metrics::METRICS_FILES;
    let stats = |rows: &[EpisodeStat]| {
        rows.iter()
            .position(|r| !(r.mean.is_finite() && r.stderr.is_finite()))
    };
    let subsets = m
        .level_optimality
        .iter()
        .position(|r| !(r.mean.is_none_or(f64::is_finite) && r.stderr.is_none_or(f64::is_finite)));
    for (file, bad) in [
        (e, stats(&m.expected_cost)),
        (cc, stats(&m.competence_cost)),
        (l, subsets),
        (c, stats(&m.cumulative_signals)),
        (ca, stats(&m.cumulative_signals_all)),
    ] {
        if let Some(i) = bad {
            return Err(ReportError::row(
                &dir.join(file),
                Some(i as u64 + 2),
                "a value is not finite",
            ));
        }
    }
    Ok(())
}

/// The first completed trial's policy rows, checked against `levels`.
fn first_policy(run_dir: &Path, levels: &[String]) -> Result<(u32, Vec<PolicyRow>), ReportError> {
    let discovery = read::discover(run_dir, None)?;
    let (trial, dir) = &discovery.complete[0];
    let rows = read::load_policy(*trial, &dir.join(PolicyRow::FILE), None, levels)?;
    Ok((*trial, rows))
}

/// Draws every plot of `run_dir` from `metrics/` (written by [`aggregate`](crate::aggregate))
/// and the first completed trial's `policy.csv`, into `plots/` as SVG and PNG, each titled with
/// `settings`' experiment and key settings:
///
/// - `expected_cost`: the mean expected cost per episode with a ±stderr band, and beside it
///   V̄(s̄₀) under λᴴ when `competence_cost.csv` has rows;
/// - `expected_cost_by_start`, when [`RunSettings::cost_by_start`]: per start, the mean over
///   trials of the expected cost of each trial's k-th episode from it (reads every completed
///   trial's `episodes.csv`; a stale one is removed otherwise);
/// - `level_optimality`: all / visited / reachable level-optimality (percent) with bands, and
///   below it, on its own panel, the cumulative signals (⊕ ⊖ ⊘, and all four);
/// - `policy_first`, `policy_last`: the policy maps at the first and the last episode, for grid
///   domains (the action and level of every state of a cell, [`cell_choices`]; skipped, with a
///   note in [`PlotOutput::skipped`], when `policy.csv` has no coordinates; stale policy maps
///   are then removed).
pub fn plot(run_dir: &Path, settings: &RunSettings) -> Result<PlotOutput, ReportError> {
    ensure_font().map_err(|message| ReportError::Plot {
        path: run_dir.join(PLOTS_DIR),
        message,
    })?;
    let metrics = Metrics::read(&run_dir.join(METRICS_DIR))?;
    check_finite(run_dir, &metrics)?;
    if metrics.expected_cost.is_empty() {
        return Err(ReportError::row(
            &run_dir.join(METRICS_DIR).join("expected_cost.csv"),
            None,
            "no rows",
        ));
    }
    let dir = run_dir.join(PLOTS_DIR);
    fsio::create_dir(&dir)?;
    let trials = trials_text(metrics.trial_count_range());
    let mut out = PlotOutput::default();
    out.written.extend(render(
        &ExpectedCost {
            rows: &metrics.expected_cost,
            competence: &metrics.competence_cost,
            trials: trials.clone(),
            header: Header::new(settings, "expected cost per episode", &trials),
        },
        &dir,
        "expected_cost",
    )?);
    out.written.extend(render(
        &LevelOptimality {
            metrics: &metrics,
            header: Header::new(
                settings,
                "level-optimality and cumulative feedback signals",
                &trials,
            ),
        },
        &dir,
        "level_optimality",
    )?);

    let by_start = "expected_cost_by_start";
    if settings.cost_by_start {
        let discovery = read::discover(run_dir, None)?;
        let trials = discovery
            .complete
            .iter()
            .map(|(i, d)| Ok((*i, read::load_episodes(*i, &d.join(EpisodeRow::FILE))?)))
            .collect::<Result<Vec<_>, ReportError>>()?;
        let header = Header::new(
            settings,
            "expected cost per start, by visit",
            &trials_text_of(trials.len()),
        );
        out.written
            .extend(render(&CostByStart::new(&trials, header), &dir, by_start)?);
    } else {
        remove_stale(&dir, &[by_start])?;
    }

    let levels = metrics.levels();
    let (trial, policy) = first_policy(run_dir, &levels)?;
    let stems = ["policy_first", "policy_last"];
    match grid_size(&policy).map(|(r, c)| (r, c, drawable(r, c))) {
        Some((rows, cols, None)) => {
            remove_stale(&dir, &stems)?;
            out.skipped.push(format!(
                "policy_first, policy_last: {}",
                too_large(trial, rows, cols)
            ));
        }
        Some((_, _, Some((rows, cols)))) => {
            let first = policy.iter().map(|p| p.episode).min().unwrap_or(0);
            let last = policy.iter().map(|p| p.episode).max().unwrap_or(0);
            let cell = (1000 / cols.max(1)).min(800 / rows.max(1)).clamp(4, 40);
            for (stem, episode) in stems.into_iter().zip([first, last]) {
                let what = format!("policy at episode {episode}, trial {trial}");
                let mut header = Header::new(settings, &what, "");
                header.subtitle = if settings.brief.is_empty() {
                    "action and level per cell".to_string()
                } else {
                    format!("{} · action and level per cell", settings.brief)
                };
                let map = PolicyMap::new(
                    cell_choices(&policy, episode, &levels, rows, cols),
                    &levels,
                    header,
                    cell,
                );
                out.written.extend(render(&map, &dir, stem)?);
            }
        }
        None => {
            remove_stale(&dir, &stems)?;
            out.skipped.push(format!(
                "policy_first, policy_last: trial {trial}'s policy.csv has no row/col (not a grid domain)"
            ));
        }
    }
    Ok(out)
}

/// Removes plots an earlier rebuild drew, when they are not drawn now.
fn remove_stale(dir: &Path, stems: &[&str]) -> Result<(), ReportError> {
    for stem in stems {
        for ext in ["svg", "png"] {
            let stale = dir.join(format!("{stem}.{ext}"));
            if stale.exists() {
                fs::remove_file(&stale).map_err(|e| ReportError::io(&stale, e))?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_split_at_gaps() {
        let pts = [
            (0.0, Some((1.0, 0.1))),
            (1.0, None),
            (2.0, Some((2.0, 0.2))),
            (3.0, Some((3.0, 0.3))),
        ];
        let r = runs(&pts);
        assert_eq!(
            r,
            vec![
                vec![(0.0, 1.0, 0.1)],
                vec![(2.0, 2.0, 0.2), (3.0, 3.0, 0.3)]
            ]
        );
        assert_eq!(
            band(&r[1]),
            vec![(2.0, 2.2), (3.0, 3.3), (3.0, 2.7), (2.0, 1.8)]
        );
    }

    #[test]
    fn trial_counts_are_worded() {
        assert_eq!(trials_text((10, 10)), "10 trials");
        assert_eq!(trials_text((1, 1)), "1 trial");
        assert_eq!(trials_text((8, 10)), "8–10 trials");
    }
}

// After `band_mark!`, which they use (a `macro_rules!` macro is in scope only below its
// definition).
mod compare;
mod curves;
mod policy_map;

pub use compare::{COMPARE_FIGURE, COMPARE_TABLE, CompareOutput, CompareRun, compare};
use curves::{CostByStart, ExpectedCost, LevelOptimality};
use policy_map::PolicyMap;
pub use policy_map::{CellChoice, MAX_MAP_CELLS, MAX_MAP_SIDE, cell_choices};
pub(crate) use policy_map::{drawable, grid_size, too_large};
