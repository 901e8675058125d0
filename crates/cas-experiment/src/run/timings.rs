//! Wall-clock statistics of a run's solves, for `manifest.json` only (timings are never part of
//! the reproducible outputs).

use cas_agent::SolveTimes;
use serde::Serialize;

/// Wall-clock statistics of one kind of solve, in milliseconds (manifest only: timings are
/// never part of the reproducible outputs).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SolveMs {
    /// Number of solves.
    pub count: usize,
    /// Fastest.
    pub min: f64,
    /// Median (the upper one for an even count).
    pub median: f64,
    /// Mean.
    pub mean: f64,
    /// 90th percentile (nearest rank).
    pub p90: f64,
    /// Slowest.
    pub max: f64,
}

impl SolveMs {
    /// The statistics of `seconds`, `None` if there are none.
    pub fn of(seconds: &[f64]) -> Option<SolveMs> {
        if seconds.is_empty() {
            return None;
        }
        let mut ms: Vec<f64> = seconds.iter().map(|s| 1e3 * s).collect();
        ms.sort_by(f64::total_cmp);
        let n = ms.len();
        let rank = |q: f64| ms[((q * n as f64).ceil() as usize).clamp(1, n) - 1];
        Some(SolveMs {
            count: n,
            min: ms[0],
            median: ms[n / 2],
            mean: ms.iter().sum::<f64>() / n as f64,
            p90: rank(0.9),
            max: ms[n - 1],
        })
    }
}

/// The solve timings of a run, by kind (see [`SolveTimes`]).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SolveTimings {
    /// Episode-start solves warm-started from the previous episode: the per-episode re-solve.
    pub warm: Option<SolveMs>,
    /// Episode-start solves without a hint (first episode, new goal).
    pub cold: Option<SolveMs>,
    /// Re-plans after a ⊖ or ⊘.
    pub replan: Option<SolveMs>,
}

impl SolveTimings {
    /// Summarises every solve in `times`.
    pub fn of(times: &SolveTimes) -> SolveTimings {
        SolveTimings {
            warm: SolveMs::of(&times.warm),
            cold: SolveMs::of(&times.cold),
            replan: SolveMs::of(&times.replan),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solve_statistics_are_order_statistics_in_ms() {
        assert_eq!(SolveMs::of(&[]), None);
        let s = SolveMs::of(&[0.004, 0.001, 0.003, 0.002]).unwrap();
        assert_eq!(s.count, 4);
        assert_eq!((s.min, s.median, s.max), (1.0, 3.0, 4.0));
        assert!((s.mean - 2.5).abs() < 1e-12);
        assert_eq!(s.p90, 4.0);
        let ten: Vec<f64> = (1..=10).map(|k| f64::from(k) / 1e3).collect();
        assert_eq!(SolveMs::of(&ten).unwrap().p90, 9.0);
    }
}
