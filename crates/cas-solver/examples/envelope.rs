//! A full solve against an LAO* envelope solve (`Envelope::Greedy`) on a slippery grid whose
//! start is `dist` moves (diagonally, then along the border) from the goal corner, both cold
//! (a never-solved clone each time).
//!
//! `cargo run --release -p cas-solver --example envelope -- SIDE DIST [SLIP] [REPS]` (defaults
//! slip 0.1, 5 repetitions; `DIST` = `far` starts in the opposite corner). Prints the minimum
//! time of each, the states each iterated, and V(s₀) with its proven bound. Nothing here is a
//! test.

use std::time::Instant;

use cas_solver::{Envelope, SolverConfig, SparseSsp, solve};
use cas_ssp::StateId;
use cas_ssp::generate::{GridWorld, StartAt};

fn main() {
    let mut args = std::env::args().skip(1);
    let side: usize = args.next().map_or(100, |a| a.parse().expect("SIDE"));
    let dist = args.next().unwrap_or_else(|| "far".into());
    let slip: f64 = args.next().map_or(0.1, |a| a.parse().expect("SLIP"));
    let reps: usize = args.next().map_or(5, |a| a.parse().expect("REPS"));
    let grid = GridWorld {
        width: side,
        height: side,
        slip,
    };
    // Goal at (side − 1, side − 1); d moves back: ⌈d/2⌉ up, ⌊d/2⌋ left.
    let initial = if dist == "far" {
        0
    } else {
        let d: usize = dist.parse().expect("DIST: a number or `far`");
        let (up, left) = (d.div_ceil(2).min(side - 1), (d / 2).min(side - 1));
        (side - 1 - up) * side + (side - 1 - left)
    };
    let model = SparseSsp::compile(&StartAt {
        model: grid,
        initial: StateId::new(initial),
    })
    .unwrap();
    let s0 = model.initial_state();
    println!(
        "grid {side}×{side} (slip {slip}), start {dist} ({} states, {} rows), {reps} cold \
         solves each, interval iteration 1e-6",
        model.n_states(),
        model.n_rows()
    );
    let mut v = Vec::new();
    for envelope in [Envelope::All, Envelope::Greedy] {
        let cfg = SolverConfig {
            envelope,
            ..SolverConfig::default()
        };
        let mut best = f64::INFINITY;
        let mut last = None;
        for _ in 0..reps {
            let fresh = model.clone();
            let t = Instant::now();
            let sol = solve(&fresh, &cfg).unwrap();
            best = best.min(t.elapsed().as_secs_f64());
            last = Some(sol);
        }
        let sol = last.unwrap();
        let solved = sol
            .envelope
            .as_ref()
            .map_or(model.n_states(), |e| e.iter().filter(|&&b| b).count());
        println!(
            "{envelope:>9}: min {:.3} ms; iterated {} states / {} rows, {} envelope solves, \
             {} sweeps, {solved} states with a value; V(s0) = {:.9} ± {:.1e}",
            1e3 * best,
            sol.stats.quotient_states,
            sol.stats.quotient_rows,
            sol.stats.envelope_solves,
            sol.iterations,
            sol.value(s0),
            sol.precision_bound
        );
        v.push((sol.value(s0), sol.precision_bound));
    }
    let diff = (v[0].0 - v[1].0).abs();
    assert!(diff <= v[0].1 + v[1].1, "V(s0) differs by {diff}");
    println!("|ΔV(s0)| = {diff:.1e}");
}
