//! The per-episode figures: the expected cost (and per start), and level-optimality with the
//! cumulative signals below it.

use super::*;

pub(super) struct ExpectedCost<'a> {
    pub(super) rows: &'a [EpisodeStat],
    /// V̄(s̄₀) under λᴴ (`competence_cost.csv`), drawn beside the plan's own prediction when
    /// the run recorded it.
    pub(super) competence: &'a [EpisodeStat],
    pub(super) trials: String,
    pub(super) header: Header,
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
pub(super) struct CostByStart {
    /// Per start: its name and (k, mean, stderr) for every k some trial reached.
    series: Vec<(String, Vec<Band>)>,
    header: Header,
}

impl CostByStart {
    pub(super) fn new(trials: &[(u32, Vec<EpisodeRow>)], header: Header) -> CostByStart {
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

pub(super) struct LevelOptimality<'a> {
    pub(super) metrics: &'a Metrics,
    pub(super) header: Header,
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
            draw_gapped_band_line(&mut chart, &lo_percent(m, subset), colour, 0.2, name)?;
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
