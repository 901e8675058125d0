//! Wall-clock statistics of a run's solves ([`cas_agent::SolveTimes`] by kind), for
//! `manifest.json` only (timings are never part of
//! the reproducible outputs).

use serde::Serialize;

/// Wall-clock statistics of one kind of solve, in milliseconds: a run's solves are
/// `cas_agent::SolveTimes<Option<SolveTimeStats>>`, `manifest.json`'s `solve_ms` (manifest only:
/// timings are never part of the reproducible outputs).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SolveTimeStats {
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

impl SolveTimeStats {
    /// The statistics of `seconds`, `None` if there are none.
    pub fn of(seconds: &[f64]) -> Option<SolveTimeStats> {
        if seconds.is_empty() {
            return None;
        }
        let mut ms: Vec<f64> = seconds.iter().map(|s| 1e3 * s).collect();
        ms.sort_by(f64::total_cmp);
        let n = ms.len();
        let rank = |q: f64| ms[((q * n as f64).ceil() as usize).clamp(1, n) - 1];
        Some(SolveTimeStats {
            count: n,
            min: ms[0],
            median: ms[n / 2],
            mean: ms.iter().sum::<f64>() / n as f64,
            p90: rank(0.9),
            max: ms[n - 1],
        })
    }
}

#[cfg(test)]
mod tests {
    use cas_agent::SolveTimes;

    use super::*;

    #[test]
    fn solve_statistics_are_order_statistics_in_ms() {
        assert_eq!(SolveTimeStats::of(&[]), None);
        let s = SolveTimeStats::of(&[0.004, 0.001, 0.003, 0.002]).unwrap();
        assert_eq!(s.count, 4);
        assert_eq!((s.min, s.median, s.max), (1.0, 3.0, 4.0));
        assert!((s.mean - 2.5).abs() < 1e-12);
        assert_eq!(s.p90, 4.0);
        let ten: Vec<f64> = (1..=10).map(|k| f64::from(k) / 1e3).collect();
        assert_eq!(SolveTimeStats::of(&ten).unwrap().p90, 9.0);
    }

    /// `manifest.json`'s `solve_ms`: one object per kind, `null` for a kind without a solve.
    #[test]
    fn the_manifest_spells_each_kind_and_statistic() {
        let measured = SolveTimes {
            warm: vec![0.002, 0.001],
            cold: Vec::new(),
            replan: vec![0.004],
        };
        let stats = measured.map(|seconds| SolveTimeStats::of(seconds));
        assert_eq!(
            serde_json::to_string(&stats).unwrap(),
            "{\"warm\":{\"count\":2,\"min\":1.0,\"median\":2.0,\"mean\":1.5,\"p90\":2.0,\"max\":2.0},\
             \"cold\":null,\
             \"replan\":{\"count\":1,\"min\":4.0,\"median\":4.0,\"mean\":4.0,\"p90\":4.0,\"max\":4.0}}"
        );
    }
}
