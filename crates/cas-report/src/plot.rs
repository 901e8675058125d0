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
use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::ReportError;
use crate::fsio;
use crate::metrics::{EpisodeStat, METRICS_DIR, Metrics};
use crate::read;
use crate::rows::{PolicyRow, Subset};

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
    let tmp = fsio::temp_path(&png_path, true);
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

struct ExpectedCost<'a> {
    rows: &'a [EpisodeStat],
    trials: String,
}

impl Figure for ExpectedCost<'_> {
    fn size(&self) -> (u32, u32) {
        (1000, 600)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(e2s)?;
        let last = self.rows.last().map_or(0, |r| r.episode);
        let lo = self
            .rows
            .iter()
            .map(|r| r.mean - r.stderr)
            .fold(f64::INFINITY, f64::min);
        let hi = self
            .rows
            .iter()
            .map(|r| r.mean + r.stderr)
            .fold(f64::NEG_INFINITY, f64::max);
        let mut chart = ChartBuilder::on(root)
            .caption("Expected cost per episode", (FONT, 26))
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(x_range(last), padded(lo, hi))
            .map_err(e2s)?;
        chart
            .configure_mesh()
            .x_desc("episode")
            .y_desc("expected cost")
            .label_style((FONT, 16))
            .axis_desc_style((FONT, 18))
            .x_labels(x_labels(last))
            .x_label_formatter(&episode_label)
            .light_line_style(RGBColor(238, 238, 238))
            .draw()
            .map_err(e2s)?;
        let points: Vec<(f64, f64, f64)> = self
            .rows
            .iter()
            .map(|r| (f64::from(r.episode), r.mean, r.stderr))
            .collect();
        chart
            .draw_series(std::iter::once(Polygon::new(
                band(&points),
                BLUE.mix(0.25).filled(),
            )))
            .map_err(e2s)?;
        let label = format!("mean ± standard error over {}", self.trials);
        chart
            .draw_series(LineSeries::new(
                points.iter().map(|&(x, m, _)| (x, m)),
                BLUE.stroke_width(2),
            ))
            .map_err(e2s)?
            .label(label)
            .legend(band_mark!(BLUE));
        if points.len() == 1 {
            chart
                .draw_series(
                    points
                        .iter()
                        .map(|&(x, m, _)| Circle::new((x, m), 4, BLUE.filled())),
                )
                .map_err(e2s)?;
        }
        chart
            .configure_series_labels()
            .label_font((FONT, 18))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(e2s)?;
        Ok(())
    }
}

struct LevelOptimality<'a> {
    metrics: &'a Metrics,
    trials: String,
}

impl Figure for LevelOptimality<'_> {
    fn size(&self) -> (u32, u32) {
        (1000, 600)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(e2s)?;
        let m = self.metrics;
        let last = m.cumulative_signals.last().map_or(0, |r| r.episode);
        let signals_hi = m
            .cumulative_signals
            .iter()
            .map(|r| r.mean + r.stderr)
            .fold(0.0, f64::max)
            .max(1.0)
            * 1.05;
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!(
                    "Level-optimality (mean ± standard error over {})",
                    self.trials
                ),
                (FONT, 24),
            )
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .right_y_label_area_size(80)
            .build_cartesian_2d(x_range(last), 0.0..105.0)
            .map_err(e2s)?
            .set_secondary_coord(x_range(last), 0.0..signals_hi);
        chart
            .configure_mesh()
            .x_desc("episode")
            .y_desc("level-optimal states (%)")
            .label_style((FONT, 16))
            .axis_desc_style((FONT, 18))
            .x_labels(x_labels(last))
            .x_label_formatter(&episode_label)
            .light_line_style(RGBColor(238, 238, 238))
            .y_label_formatter(&|y| format!("{y:.0}"))
            .draw()
            .map_err(e2s)?;
        chart
            .configure_secondary_axes()
            .y_desc("cumulative feedback signals")
            .label_style((FONT, 16))
            .axis_desc_style((FONT, 18))
            .y_label_formatter(&|y| format!("{y:.0}"))
            .draw()
            .map_err(e2s)?;

        for (subset, colour, name) in [
            (Subset::All, BLUE, "all states"),
            (Subset::Visited, ORANGE, "visited states"),
            (Subset::Reachable, GREEN, "reachable states"),
        ] {
            let points: Vec<(f64, Option<(f64, f64)>)> = m
                .level_optimality
                .iter()
                .filter(|r| r.subset == subset)
                .map(|r| {
                    (
                        f64::from(r.episode),
                        r.mean.zip(r.stderr).map(|(m, s)| (100.0 * m, 100.0 * s)),
                    )
                })
                .collect();
            let runs = runs(&points);
            for run in &runs {
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        band(run),
                        colour.mix(0.2).filled(),
                    )))
                    .map_err(e2s)?;
            }
            let mut labelled = false;
            for run in &runs {
                let anno = chart
                    .draw_series(LineSeries::new(
                        run.iter().map(|&(x, m, _)| (x, m)),
                        colour.stroke_width(2),
                    ))
                    .map_err(e2s)?;
                if !labelled {
                    anno.label(name).legend(band_mark!(colour));
                    labelled = true;
                }
            }
        }

        let signals: Vec<(f64, f64, f64)> = m
            .cumulative_signals
            .iter()
            .map(|r| (f64::from(r.episode), r.mean, r.stderr))
            .collect();
        chart
            .draw_secondary_series(std::iter::once(Polygon::new(
                band(&signals),
                GREY.mix(0.2).filled(),
            )))
            .map_err(e2s)?;
        chart
            .draw_secondary_series(LineSeries::new(
                signals.iter().map(|&(x, m, _)| (x, m)),
                BLACK.stroke_width(2),
            ))
            .map_err(e2s)?
            .label("cumulative signals (right axis)")
            .legend(band_mark!(BLACK));
        chart
            .configure_series_labels()
            .label_font((FONT, 18))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(e2s)?;
        Ok(())
    }
}

/// The grid size `(rows, cols)` of policy rows with coordinates (largest index + 1, in u64: a
/// row index of u32::MAX does not wrap to an empty grid); `None` when the rows have no
/// coordinates or there are none.
pub(crate) fn grid_size(rows: &[PolicyRow]) -> Option<(u64, u64)> {
    let r = rows.iter().filter_map(|p| p.row).max()?;
    let c = rows.iter().filter_map(|p| p.col).max()?;
    Some((u64::from(r) + 1, u64::from(c) + 1))
}

/// A policy map is drawn for a grid of at most this many rows and columns …
pub const MAX_MAP_SIDE: u64 = 2000;
/// … and at most this many cells: with cells of at least 4 pixels the image then stays below
/// 8000 × 8000 pixels and its bitmap below 50 MB, whatever `policy.csv` says.
pub const MAX_MAP_CELLS: u64 = 1_000_000;

/// `(rows, cols)` as u32 if a policy map of that grid is drawn ([`MAX_MAP_SIDE`],
/// [`MAX_MAP_CELLS`]).
pub(crate) fn drawable(rows: u64, cols: u64) -> Option<(u32, u32)> {
    let fits = rows <= MAX_MAP_SIDE && cols <= MAX_MAP_SIDE && rows * cols <= MAX_MAP_CELLS;
    fits.then_some((rows as u32, cols as u32))
}

/// Why the policy maps of a `rows × cols` grid are not drawn.
pub(crate) fn too_large(trial: u32, rows: u64, cols: u64) -> String {
    format!(
        "trial {trial}'s policy.csv spans a {rows} × {cols} grid, more than a policy map draws \
         (at most {MAX_MAP_SIDE} rows, {MAX_MAP_SIDE} columns and {MAX_MAP_CELLS} cells)"
    )
}

/// The level index shown in each cell of an `rows × cols` grid for `episode`'s policy rows:
/// the level chosen most often among the cell's states, ties to the lower level (the earlier one
/// in `levels`); `None` for a cell without states. Rows of other episodes, rows without
/// coordinates, rows outside the grid and rows with unknown levels are ignored.
pub fn cell_levels(
    policy: &[PolicyRow],
    episode: u32,
    levels: &[String],
    rows: u32,
    cols: u32,
) -> Vec<Vec<Option<usize>>> {
    let (n_rows, n_cols, n_levels) = (rows as usize, cols as usize, levels.len());
    // One flat table of counts, cell-major: no allocation per cell.
    let mut counts = vec![0usize; n_rows * n_cols * n_levels];
    for p in policy.iter().filter(|p| p.episode == episode) {
        let (Some(r), Some(c)) = (p.row, p.col) else {
            continue;
        };
        let Some(l) = levels.iter().position(|l| *l == p.level) else {
            continue;
        };
        if r < rows && c < cols {
            counts[(r as usize * n_cols + c as usize) * n_levels + l] += 1;
        }
    }
    let cell = |k: usize| {
        let cell = &counts[k * n_levels..(k + 1) * n_levels];
        let best = cell.iter().copied().max().unwrap_or(0);
        // `position` finds the first (lowest) level with the top count.
        (best > 0).then(|| {
            cell.iter()
                .position(|&n| n == best)
                .expect("`best` is the maximum of `cell`, so it occurs in it")
        })
    };
    (0..n_rows)
        .map(|r| (0..n_cols).map(|c| cell(r * n_cols + c)).collect())
        .collect()
}

struct PolicyMap<'a> {
    cells: Vec<Vec<Option<usize>>>,
    levels: &'a [String],
    title: String,
    cell: u32,
}

const MAP_TOP: u32 = 60;
const MAP_SIDE: u32 = 20;
const LEGEND_WIDTH: u32 = 300;

impl PolicyMap<'_> {
    fn grid(&self) -> (u32, u32) {
        (
            self.cells.len() as u32,
            self.cells.first().map_or(0, |r| r.len() as u32),
        )
    }
}

impl Figure for PolicyMap<'_> {
    fn size(&self) -> (u32, u32) {
        let (rows, cols) = self.grid();
        let legend_height = 40 + 30 * (self.levels.len() as u32 + 1) + 60;
        (
            MAP_SIDE + cols * self.cell + MAP_SIDE + LEGEND_WIDTH,
            (MAP_TOP + rows * self.cell + MAP_SIDE).max(MAP_TOP + legend_height),
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(e2s)?;
        let title = TextStyle::from((FONT, 22).into_font()).color(&BLACK);
        root.draw(&Text::new(self.title.clone(), (MAP_SIDE as i32, 18), title))
            .map_err(e2s)?;
        let (x0, y0, cell) = (MAP_SIDE as i32, MAP_TOP as i32, self.cell as i32);
        let gap = i32::from(cell >= 8);
        for (r, row) in self.cells.iter().enumerate() {
            for (c, level) in row.iter().enumerate() {
                let colour = level.map_or(EMPTY_CELL, level_colour);
                let (x, y) = (x0 + c as i32 * cell, y0 + r as i32 * cell);
                root.draw(&Rectangle::new(
                    [(x, y), (x + cell - gap, y + cell - gap)],
                    colour.filled(),
                ))
                .map_err(e2s)?;
            }
        }
        let (rows, cols) = self.grid();
        root.draw(&Rectangle::new(
            [
                (x0 - 1, y0 - 1),
                (x0 + cols as i32 * cell, y0 + rows as i32 * cell),
            ],
            BLACK.stroke_width(1),
        ))
        .map_err(e2s)?;

        let lx = x0 + cols as i32 * cell + MAP_SIDE as i32;
        let text = TextStyle::from((FONT, 18).into_font()).color(&BLACK);
        let small = TextStyle::from((FONT, 14).into_font()).color(&BLACK);
        root.draw(&Text::new("level chosen", (lx, y0), text.clone()))
            .map_err(e2s)?;
        let entries = self
            .levels
            .iter()
            .enumerate()
            .map(|(i, l)| (level_colour(i), format!("{i}: {l}")))
            .chain(std::iter::once((EMPTY_CELL, "no state".to_string())));
        for (k, (colour, label)) in entries.enumerate() {
            let y = y0 + 34 + 30 * k as i32;
            root.draw(&Rectangle::new(
                [(lx, y), (lx + 20, y + 20)],
                colour.filled(),
            ))
            .map_err(e2s)?;
            root.draw(&Rectangle::new(
                [(lx, y), (lx + 20, y + 20)],
                BLACK.stroke_width(1),
            ))
            .map_err(e2s)?;
            root.draw(&Text::new(label, (lx + 30, y + 2), text.clone()))
                .map_err(e2s)?;
        }
        let y = y0 + 34 + 30 * (self.levels.len() as i32 + 1) + 10;
        for (k, line) in [
            "several states in a cell:",
            "the level chosen most often,",
            "ties to the lower level",
        ]
        .into_iter()
        .enumerate()
        {
            root.draw(&Text::new(line, (lx, y + 18 * k as i32), small.clone()))
                .map_err(e2s)?;
        }
        Ok(())
    }
}

/// Rejects metrics files edited to hold `NaN` or `inf`, which no axis can show.
fn check_finite(run_dir: &Path, m: &Metrics) -> Result<(), ReportError> {
    let dir = run_dir.join(METRICS_DIR);
    let [e, _, l, c, _, _, _] = crate::metrics::METRICS_FILES;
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
        (l, subsets),
        (c, stats(&m.cumulative_signals)),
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
/// and the first completed trial's `policy.csv`, into `plots/` as SVG and PNG:
///
/// - `expected_cost`: the mean expected cost per episode with a ±stderr band;
/// - `level_optimality`: all / visited / reachable level-optimality (percent, left axis) with
///   bands, and cumulative signals on a second (right) axis;
/// - `policy_first`, `policy_last`: the policy maps at the first and the last episode, for grid
///   domains (skipped, with a note in [`PlotOutput::skipped`], when `policy.csv` has no
///   coordinates; stale policy maps are then removed).
pub fn plot(run_dir: &Path) -> Result<PlotOutput, ReportError> {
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
            trials: trials.clone(),
        },
        &dir,
        "expected_cost",
    )?);
    out.written.extend(render(
        &LevelOptimality {
            metrics: &metrics,
            trials,
        },
        &dir,
        "level_optimality",
    )?);

    let levels = metrics.levels();
    let (trial, policy) = first_policy(run_dir, &levels)?;
    let stems = ["policy_first", "policy_last"];
    match grid_size(&policy).map(|(r, c)| (r, c, drawable(r, c))) {
        Some((rows, cols, None)) => {
            remove_stale_maps(&dir, stems)?;
            out.skipped.push(format!(
                "policy_first, policy_last: {}",
                too_large(trial, rows, cols)
            ));
        }
        Some((_, _, Some((rows, cols)))) => {
            let first = policy.iter().map(|p| p.episode).min().unwrap_or(0);
            let last = policy.iter().map(|p| p.episode).max().unwrap_or(0);
            let cell = (720 / cols.max(1)).min(560 / rows.max(1)).clamp(4, 40);
            for (stem, episode) in stems.into_iter().zip([first, last]) {
                let map = PolicyMap {
                    cells: cell_levels(&policy, episode, &levels, rows, cols),
                    levels: &levels,
                    title: format!("Policy at episode {episode} (trial {trial}): level per cell"),
                    cell,
                };
                out.written.extend(render(&map, &dir, stem)?);
            }
        }
        None => {
            remove_stale_maps(&dir, stems)?;
            out.skipped.push(format!(
                "policy_first, policy_last: trial {trial}'s policy.csv has no row/col (not a grid domain)"
            ));
        }
    }
    Ok(out)
}

/// Removes policy maps an earlier run drew, when they are not drawn now.
fn remove_stale_maps(dir: &Path, stems: [&str; 2]) -> Result<(), ReportError> {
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

    fn p(episode: u32, state: &str, row: u32, col: u32, level: &str) -> PolicyRow {
        PolicyRow {
            trial: 0,
            episode,
            state: state.into(),
            row: Some(row),
            col: Some(col),
            action: "go".into(),
            level: level.into(),
        }
    }

    fn levels() -> Vec<String> {
        ["none", "verified", "supervised", "unsupervised"]
            .map(String::from)
            .to_vec()
    }

    #[test]
    fn a_cell_takes_the_most_chosen_level_and_ties_go_down() {
        let rows = vec![
            // cell (0,0): unsupervised ×2, none ×1 → unsupervised
            p(0, "a-n", 0, 0, "unsupervised"),
            p(0, "a-e", 0, 0, "unsupervised"),
            p(0, "a-s", 0, 0, "none"),
            // cell (0,1): verified ×1, supervised ×1 → tie → verified (lower)
            p(0, "b-n", 0, 1, "supervised"),
            p(0, "b-e", 0, 1, "verified"),
            // cell (1,1): only in episode 5 → empty for episode 0
            p(5, "c", 1, 1, "none"),
        ];
        let cells = cell_levels(&rows, 0, &levels(), 2, 2);
        assert_eq!(cells, vec![vec![Some(3), Some(1)], vec![None, None]]);
        let cells = cell_levels(&rows, 5, &levels(), 2, 2);
        assert_eq!(cells, vec![vec![None, None], vec![None, Some(0)]]);
    }

    #[test]
    fn grid_size_is_the_largest_index_plus_one() {
        let rows = vec![p(0, "a", 3, 1, "none"), p(0, "b", 0, 6, "none")];
        assert_eq!(grid_size(&rows), Some((4, 7)));
        let mut no_coords = rows.clone();
        for r in &mut no_coords {
            r.row = None;
            r.col = None;
        }
        assert_eq!(grid_size(&no_coords), None);
    }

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
