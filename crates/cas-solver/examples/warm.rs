//! Cold against warm solves after a 1 % change of every probability, with the solver's
//! counters: `cargo run --release -p cas-solver --example warm -- [N] [REPS]`.
//!
//! The change is the one of the `warm` bench (each probability × 1.01 or × 0.99 by a fixed
//! pseudo-random sign, renormalised). "cold" solves the changed model without cached
//! structure, "warm" right after a `refill`, from the previous solution, with the structure
//! in a `SolveCache` (as an agent re-solves).
//! Prints the minimum over REPS runs of each and the warm solve's `Stats`.

use std::time::Instant;

use cas_solver::{
    Method, SolveCache, SolverConfig, SparseSsp, Unreachable, WarmStart, solve, solve_cached,
};
use cas_ssp::Ssp;
use cas_ssp::generate::{GridWorld, Perturbed, RandomMdp};

/// Every probability scaled by 1 ± 1 % and renormalised: the same pattern, new numbers.
fn one_percent<M: Ssp>(inner: &M) -> Perturbed<'_, M> {
    Perturbed {
        inner,
        eps: 0.01,
        cost: 1.0,
    }
}

fn run<M: Ssp>(name: &str, model: &M, reps: usize) {
    let old = SparseSsp::compile(model).unwrap();
    let mut new = SparseSsp::compile(model).unwrap();
    new.refill(&one_percent(model)).unwrap();
    let mut cache = SolveCache::new();
    for method in [Method::IntervalIteration, Method::PolicyIteration] {
        let cfg = SolverConfig {
            unreachable: Unreachable::Infinite,
            ..SolverConfig::new(method, 1e-6)
        };
        let prev = solve(&old, &cfg).unwrap();
        let hint = WarmStart {
            values: Some(&prev.values),
            policy: Some(&prev.policy),
        };
        let (mut cold, mut warm) = (f64::INFINITY, f64::INFINITY);
        let mut stats = None;
        for _ in 0..reps {
            let t = Instant::now();
            solve(&new, &cfg).unwrap();
            cold = cold.min(t.elapsed().as_secs_f64());
            new.refill(&one_percent(model)).unwrap();
            let t = Instant::now();
            let sol = solve_cached(&new, &cfg, &hint, &mut cache).unwrap();
            warm = warm.min(t.elapsed().as_secs_f64());
            stats = Some((sol.iterations, sol.precision_bound, sol.stats));
        }
        let (it, bound, stats) = stats.expect("at least one rep");
        println!(
            "{name} {method}: cold {:.2} ms, warm {:.2} ms ({:.1}×); warm: {it} iterations, \
             bound {bound:.1e}, {stats:?}",
            cold * 1e3,
            warm * 1e3,
            cold / warm
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args.first().and_then(|a| a.parse().ok()).unwrap_or(10_000);
    let reps: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(10);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    pool.install(|| {
        run(&format!("grid {n}"), &GridWorld::square(n), reps);
        run(
            &format!("random {n}"),
            &RandomMdp::generate(n, 4, 4, 7),
            reps,
        );
    });
}
