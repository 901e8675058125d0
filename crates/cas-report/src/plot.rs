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
use crate::stats::mean_stderr;
use crate::summary::RunSettings;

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

struct ExpectedCost<'a> {
    rows: &'a [EpisodeStat],
    /// V̄(s̄₀) under λᴴ (`competence_cost.csv`), drawn beside the plan's own prediction when
    /// the run recorded it.
    competence: &'a [EpisodeStat],
    trials: String,
    header: Header,
}

impl Figure for ExpectedCost<'_> {
    fn size(&self) -> (u32, u32) {
        (1000, 600 + Header::HEIGHT)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(e2s)?;
        let root = &self.header.draw(root)?;
        let last = self.rows.last().map_or(0, |r| r.episode);
        let both = || self.rows.iter().chain(self.competence);
        let lo = both()
            .map(|r| r.mean - r.stderr)
            .fold(f64::INFINITY, f64::min);
        let hi = both()
            .map(|r| r.mean + r.stderr)
            .fold(f64::NEG_INFINITY, f64::max);
        let mut chart = episode_chart(
            root,
            last,
            padded(lo, hi),
            50,
            ("episode", "expected cost"),
            false,
        )?;
        let points: Vec<(f64, f64, f64)> = self
            .rows
            .iter()
            .map(|r| (f64::from(r.episode), r.mean, r.stderr))
            .collect();
        let label = format!(
            "the plan's own prediction (learned feedback), mean ± standard error over {}",
            self.trials
        );
        draw_band_line(&mut chart, &points, BLUE, 0.25, Some(label))?;
        if !self.competence.is_empty() {
            let truth: Vec<(f64, f64, f64)> = self
                .competence
                .iter()
                .map(|r| (f64::from(r.episode), r.mean, r.stderr))
                .collect();
            let label = "under the human's true feedback (what the plan would cost were its estimate exact)";
            draw_band_line(&mut chart, &truth, ORANGE, 0.2, Some(label.to_string()))?;
        }
        if points.len() == 1 {
            chart
                .draw_series(
                    points
                        .iter()
                        .map(|&(x, m, _)| Circle::new((x, m), 4, BLUE.filled())),
                )
                .map_err(e2s)?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight)
    }
}

/// A point of a series with a band: (x, mean, stderr).
type Band = (f64, f64, f64);

/// The expected cost per start, by visit: for each start, the mean over trials of the expected
/// cost of each trial's k-th episode from that start (the AV, whose location is redrawn every
/// episode, so the per-episode mean mixes locations of different costs).
struct CostByStart {
    /// Per start: its name and (k, mean, stderr) for every k some trial reached.
    series: Vec<(String, Vec<Band>)>,
    header: Header,
}

impl CostByStart {
    fn new(trials: &[(u32, Vec<EpisodeRow>)], header: Header) -> CostByStart {
        let mut starts: Vec<&str> = trials
            .iter()
            .flat_map(|(_, eps)| eps.iter().map(|e| e.start.as_str()))
            .collect();
        starts.sort_unstable();
        starts.dedup();
        let series = starts
            .into_iter()
            .map(|start| {
                // Per trial, the expected costs of its episodes from `start`, in order.
                let visits: Vec<Vec<f64>> = trials
                    .iter()
                    .map(|(_, eps)| {
                        eps.iter()
                            .filter(|e| e.start == start)
                            .map(|e| e.expected_cost)
                            .collect()
                    })
                    .collect();
                let longest = visits.iter().map(Vec::len).max().unwrap_or(0);
                let points = (0..longest)
                    .filter_map(|k| {
                        let xs: Vec<f64> =
                            visits.iter().filter_map(|v| v.get(k).copied()).collect();
                        mean_stderr(&xs).map(|(m, se)| (k as f64, m, se))
                    })
                    .collect();
                (start.to_string(), points)
            })
            .collect();
        CostByStart { series, header }
    }
}

impl Figure for CostByStart {
    fn size(&self) -> (u32, u32) {
        (1000, 600 + Header::HEIGHT)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(e2s)?;
        let root = &self.header.draw(root)?;
        let points = || self.series.iter().flat_map(|(_, p)| p.iter());
        let last = points().map(|p| p.0).fold(0.0, f64::max) as u32;
        let lo = points().map(|p| p.1 - p.2).fold(f64::INFINITY, f64::min);
        let hi = points()
            .map(|p| p.1 + p.2)
            .fold(f64::NEG_INFINITY, f64::max);
        let mut chart = episode_chart(
            root,
            last,
            padded(lo, hi),
            50,
            (
                "episodes from this start so far (k-th episode there)",
                "expected cost",
            ),
            false,
        )?;
        const COLOURS: [RGBColor; 8] = [BLUE, ORANGE, GREEN, VERMILLION, SKY, PURPLE, YELLOW, GREY];
        for (i, (start, pts)) in self.series.iter().enumerate() {
            let colour = COLOURS[i % COLOURS.len()];
            draw_band_line(&mut chart, pts, colour, 0.2, Some(start.clone()))?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight)
    }
}

struct LevelOptimality<'a> {
    metrics: &'a Metrics,
    header: Header,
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

impl Figure for LevelOptimality<'_> {
    fn size(&self) -> (u32, u32) {
        (1000, 560 + 340 + Header::HEIGHT)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(e2s)?;
        let body = self.header.draw(root)?;
        let (top, bottom) = body.split_vertically(560);
        let m = self.metrics;
        let last = m.cumulative_signals.last().map_or(0, |r| r.episode);

        // Top panel: level-optimality per subset.
        let mut chart = episode_chart(
            &top,
            last,
            0.0..105.0,
            40,
            ("episode", "level-optimal states (%)"),
            true,
        )?;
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
        legend(&mut chart, SeriesLabelPosition::LowerRight)?;

        // Bottom panel: cumulative signals, both counts.
        let hi = m
            .cumulative_signals_all
            .iter()
            .chain(&m.cumulative_signals)
            .map(|r| r.mean + r.stderr)
            .fold(0.0, f64::max)
            .max(1.0)
            * 1.05;
        let mut chart = episode_chart(
            &bottom,
            last,
            0.0..hi,
            50,
            ("episode", "cumulative signals"),
            true,
        )?;
        for (rows, colour, name) in [
            (
                &m.cumulative_signals_all,
                GREY,
                "all four signals (∅ included)",
            ),
            (
                &m.cumulative_signals,
                BLACK,
                "⊕ ⊖ ⊘ (approve, disapprove, override)",
            ),
        ] {
            let points: Vec<(f64, f64, f64)> = rows
                .iter()
                .map(|r| (f64::from(r.episode), r.mean, r.stderr))
                .collect();
            draw_band_line(&mut chart, &points, colour, 0.2, Some(name.to_string()))?;
        }
        legend(&mut chart, SeriesLabelPosition::LowerRight)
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

/// One action and level a policy chose in a map cell, and how many of the cell's states chose
/// it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CellChoice {
    /// The action's name.
    pub action: String,
    /// The level's index (its position in the level order).
    pub level: usize,
    /// How many of the cell's states chose this action at this level.
    pub states: usize,
}

/// What a policy map shows in each cell of a `rows × cols` grid for `episode`'s policy rows:
/// every (action, level) the cell's states chose, lowest level first (then by action name),
/// each with its number of states; empty for a cell without states. A cell with several
/// states (an obstacle: a door or crosswalk with its heading, door and traffic variants) thus
/// shows the decision at the obstacle beside the moves of its other states. Rows of other
/// episodes, rows without coordinates, rows outside the grid and rows with unknown levels are
/// ignored.
pub fn cell_choices(
    policy: &[PolicyRow],
    episode: u32,
    levels: &[String],
    rows: u32,
    cols: u32,
) -> Vec<Vec<Vec<CellChoice>>> {
    let (n_rows, n_cols) = (rows as usize, cols as usize);
    let mut cells: Vec<Vec<CellChoice>> = vec![Vec::new(); n_rows * n_cols];
    for p in policy.iter().filter(|p| p.episode == episode) {
        let (Some(r), Some(c)) = (p.row, p.col) else {
            continue;
        };
        let Some(level) = levels.iter().position(|l| *l == p.level) else {
            continue;
        };
        if r >= rows || c >= cols {
            continue;
        }
        let cell = &mut cells[r as usize * n_cols + c as usize];
        match cell
            .iter_mut()
            .find(|x| x.level == level && x.action == p.action)
        {
            Some(x) => x.states += 1,
            None => cell.push(CellChoice {
                action: p.action.clone(),
                level,
                states: 1,
            }),
        }
    }
    for cell in &mut cells {
        cell.sort_by(|a, b| a.level.cmp(&b.level).then_with(|| a.action.cmp(&b.action)));
    }
    let mut cells = cells.into_iter();
    (0..n_rows)
        .map(|_| cells.by_ref().take(n_cols).collect())
        .collect()
}

/// The shortest prefixes (at least one character) that tell `names` apart, in `names`' order.
fn short_names(names: &[String]) -> Vec<String> {
    let prefix = |n: &str, k: usize| n.chars().take(k).collect::<String>();
    let longest = names.iter().map(|n| n.chars().count()).max().unwrap_or(1);
    (1..=longest.max(1))
        .map(|k| names.iter().map(|n| prefix(n, k)).collect::<Vec<_>>())
        .find(|p| {
            let mut sorted = p.clone();
            sorted.sort();
            sorted.dedup();
            sorted.len() == p.len()
        })
        .unwrap_or_else(|| names.to_vec())
}

struct PolicyMap<'a> {
    cells: Vec<Vec<Vec<CellChoice>>>,
    levels: &'a [String],
    header: Header,
    cell: u32,
    /// The actions chosen in obstacle cells, sorted, with their letters.
    keys: Vec<(String, String)>,
    /// Over the obstacle cells' states: (action, level, states), as in the cells.
    decisions: Vec<CellChoice>,
}

const MAP_SIDE: u32 = 20;
const LEGEND_WIDTH: u32 = 340;

impl<'a> PolicyMap<'a> {
    fn new(
        cells: Vec<Vec<Vec<CellChoice>>>,
        levels: &'a [String],
        header: Header,
        cell: u32,
    ) -> PolicyMap<'a> {
        let mut decisions: Vec<CellChoice> = Vec::new();
        for choices in cells.iter().flatten() {
            if choices.iter().map(|c| c.states).sum::<usize>() < 2 {
                continue;
            }
            for c in choices {
                match decisions
                    .iter_mut()
                    .find(|d| d.level == c.level && d.action == c.action)
                {
                    Some(d) => d.states += c.states,
                    None => decisions.push(c.clone()),
                }
            }
        }
        decisions.sort_by(|a, b| a.level.cmp(&b.level).then_with(|| a.action.cmp(&b.action)));
        let mut actions: Vec<String> = decisions.iter().map(|d| d.action.clone()).collect();
        actions.sort();
        actions.dedup();
        let keys = actions.iter().cloned().zip(short_names(&actions)).collect();
        PolicyMap {
            cells,
            levels,
            header,
            cell,
            keys,
            decisions,
        }
    }

    fn grid(&self) -> (u32, u32) {
        (
            self.cells.len() as u32,
            self.cells.first().map_or(0, |r| r.len() as u32),
        )
    }

    fn key(&self, action: &str) -> &str {
        self.keys
            .iter()
            .find(|(a, _)| a == action)
            .map_or("", |(_, k)| k.as_str())
    }

    fn legend_height(&self) -> u32 {
        40 + 30 * (self.levels.len() as u32 + 1) + 90 + 20 * (self.decisions.len() as u32 + 2)
    }
}

impl Figure for PolicyMap<'_> {
    fn size(&self) -> (u32, u32) {
        let (rows, cols) = self.grid();
        (
            MAP_SIDE + cols * self.cell + MAP_SIDE + LEGEND_WIDTH,
            Header::HEIGHT + 10 + (rows * self.cell + MAP_SIDE).max(self.legend_height()),
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(e2s)?;
        let area = self.header.draw(root)?;
        let (x0, y0, cell) = (MAP_SIDE as i32, 10, self.cell as i32);
        let gap = i32::from(cell >= 8);
        let letter_size = (cell * 3 / 5).clamp(8, 16);
        let letters = TextStyle::from((FONT, letter_size).into_font())
            .color(&BLACK)
            .pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Center,
            ));
        for (r, row) in self.cells.iter().enumerate() {
            for (c, choices) in row.iter().enumerate() {
                let (x, y) = (x0 + c as i32 * cell, y0 + r as i32 * cell);
                let (x1, y1) = (x + cell - gap, y + cell - gap);
                let states: usize = choices.iter().map(|c| c.states).sum();
                if states < 2 {
                    let colour = choices
                        .first()
                        .map_or(EMPTY_CELL, |c| level_colour(c.level));
                    area.draw(&Rectangle::new([(x, y), (x1, y1)], colour.filled()))
                        .map_err(e2s)?;
                    continue;
                }
                // An obstacle cell: one stripe per (action, level), lettered by the action.
                let n = choices.len() as i32;
                let width = x1 - x;
                for (k, choice) in choices.iter().enumerate() {
                    let k = k as i32;
                    let (sx, ex) = (x + width * k / n, x + width * (k + 1) / n);
                    area.draw(&Rectangle::new(
                        [(sx, y), (ex, y1)],
                        level_colour(choice.level).filled(),
                    ))
                    .map_err(e2s)?;
                    if ex - sx >= letter_size / 2 + 2 && y1 - y >= letter_size {
                        area.draw(&Text::new(
                            self.key(&choice.action).to_string(),
                            ((sx + ex) / 2, (y + y1) / 2),
                            letters.clone(),
                        ))
                        .map_err(e2s)?;
                    }
                }
                area.draw(&Rectangle::new([(x, y), (x1, y1)], BLACK.stroke_width(1)))
                    .map_err(e2s)?;
            }
        }
        let (rows, cols) = self.grid();
        area.draw(&Rectangle::new(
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
        area.draw(&Text::new("level chosen", (lx, y0), text.clone()))
            .map_err(e2s)?;
        let entries = self
            .levels
            .iter()
            .enumerate()
            .map(|(i, l)| (level_colour(i), format!("{i}: {l}")))
            .chain(std::iter::once((EMPTY_CELL, "no state".to_string())));
        let mut y = y0 + 34;
        for (colour, label) in entries {
            area.draw(&Rectangle::new(
                [(lx, y), (lx + 20, y + 20)],
                colour.filled(),
            ))
            .map_err(e2s)?;
            area.draw(&Rectangle::new(
                [(lx, y), (lx + 20, y + 20)],
                BLACK.stroke_width(1),
            ))
            .map_err(e2s)?;
            area.draw(&Text::new(label, (lx + 30, y + 2), text.clone()))
                .map_err(e2s)?;
            y += 30;
        }
        y += 10;
        for line in [
            "outlined: a cell of several states (an",
            "obstacle), one stripe per action and",
            "level chosen there, lettered by action",
        ] {
            area.draw(&Text::new(line, (lx, y), small.clone()))
                .map_err(e2s)?;
            y += 18;
        }
        y += 16;
        if !self.decisions.is_empty() {
            area.draw(&Text::new(
                "at obstacle states (states):",
                (lx, y),
                small.clone(),
            ))
            .map_err(e2s)?;
            y += 20;
            for d in &self.decisions {
                let line = format!(
                    "{} = {} at {}: {}",
                    self.key(&d.action),
                    d.action,
                    self.levels[d.level],
                    d.states
                );
                area.draw(&Rectangle::new(
                    [(lx, y + 2), (lx + 12, y + 14)],
                    level_colour(d.level).filled(),
                ))
                .map_err(e2s)?;
                area.draw(&Text::new(line, (lx + 18, y), small.clone()))
                    .map_err(e2s)?;
                y += 20;
            }
        }
        Ok(())
    }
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

    fn choice(action: &str, level: usize, states: usize) -> CellChoice {
        CellChoice {
            action: action.into(),
            level,
            states,
        }
    }

    #[test]
    fn a_cell_lists_every_action_and_level_its_states_chose_lowest_level_first() {
        let mut door = vec![
            // cell (0,0), a door: open at verified where closed, go on at unsupervised
            p(0, "a-n closed", 0, 0, "unsupervised"),
            p(0, "a-e open", 0, 0, "unsupervised"),
            p(0, "a-s open", 0, 0, "unsupervised"),
            // cell (0,1): one state
            p(0, "b", 0, 1, "supervised"),
            // cell (1,1): only in episode 5 → empty for episode 0
            p(5, "c", 1, 1, "none"),
        ];
        door[0].action = "open".into();
        door[0].level = "verified".into();
        let cells = cell_choices(&door, 0, &levels(), 2, 2);
        assert_eq!(
            cells,
            vec![
                vec![
                    vec![choice("open", 1, 1), choice("go", 3, 2)],
                    vec![choice("go", 2, 1)]
                ],
                vec![vec![], vec![]]
            ]
        );
        let cells = cell_choices(&door, 5, &levels(), 2, 2);
        assert_eq!(cells[1][1], vec![choice("go", 0, 1)]);
        assert!(cells[0][0].is_empty());
        // The map's key and its totals over obstacle cells (those of several states).
        let map = PolicyMap::new(
            cell_choices(&door, 0, &levels(), 2, 2),
            &[],
            Header::new(&RunSettings::default(), "t", "1 trial"),
            10,
        );
        assert_eq!(
            map.decisions,
            vec![choice("open", 1, 1), choice("go", 3, 2)]
        );
        assert_eq!(map.key("open"), "o");
    }

    #[test]
    fn short_names_are_the_shortest_distinct_prefixes() {
        let names = |xs: &[&str]| xs.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        assert_eq!(
            short_names(&names(&["east", "north", "open"])),
            names(&["e", "n", "o"])
        );
        assert_eq!(
            short_names(&names(&["south", "stop", "wait"])),
            names(&["so", "st", "wa"])
        );
        assert_eq!(short_names(&names(&["a", "ab"])), names(&["a", "ab"]));
        assert!(short_names(&[]).is_empty());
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

// After `band_mark!`, which `compare` uses (a `macro_rules!` macro is in scope only below its
// definition).
mod compare;
pub use compare::{COMPARE_FIGURE, COMPARE_TABLE, CompareOutput, CompareRun, compare};
