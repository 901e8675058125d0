//! Cold against warm solves after a 1 % change of every probability, with the solver's
//! counters: `cargo run --release -p cas-solver --example warm -- [N] [REPS]`.
//!
//! The change is the one of the `warm` bench (each probability × 1.01 or × 0.99 by a fixed
//! pseudo-random sign, renormalised). "cold" solves a clone of the changed model (no cached
//! structure), "warm" the changed model right after a `refill`, from the previous solution.
//! Prints the minimum over REPS runs of each and the warm solve's `Stats`.

use std::time::Instant;

use cas_solver::{Method, SolverConfig, SparseSsp, Unreachable, WarmStart, solve, solve_warm};
use cas_ssp::generate::{GridWorld, RandomMdp};
use cas_ssp::{ActionId, Ssp, StateId, Successor};

/// Every probability of the inner model scaled by 1 ± 1 % and renormalised.
struct Perturbed<'a, M: Ssp>(&'a M);

impl<M: Ssp> Ssp for Perturbed<'_, M> {
    fn n_states(&self) -> usize {
        self.0.n_states()
    }
    fn initial_state(&self) -> StateId {
        self.0.initial_state()
    }
    fn is_goal(&self, s: StateId) -> bool {
        self.0.is_goal(s)
    }
    fn actions(&self, s: StateId, acc: &mut Vec<ActionId>) {
        self.0.actions(s, acc)
    }
    fn successors(&self, s: StateId, a: ActionId, acc: &mut Vec<Successor>) {
        let start = acc.len();
        self.0.successors(s, a, acc);
        let mut total = 0.0;
        for (k, t) in acc[start..].iter_mut().enumerate() {
            let h = (s.index() * 31 + a.index() * 7 + k * 13 + t.state.index()) % 2;
            t.prob *= if h == 0 { 1.01 } else { 0.99 };
            total += t.prob;
        }
        for t in &mut acc[start..] {
            t.prob /= total;
        }
    }
    fn cost(&self, s: StateId, a: ActionId) -> f64 {
        self.0.cost(s, a)
    }
}

fn run<M: Ssp>(name: &str, model: &M, reps: usize) {
    let old = SparseSsp::compile(model).unwrap();
    let mut new = SparseSsp::compile(model).unwrap();
    new.refill(&Perturbed(model)).unwrap();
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
            let m = new.clone();
            let t = Instant::now();
            solve(&m, &cfg).unwrap();
            cold = cold.min(t.elapsed().as_secs_f64());
            new.refill(&Perturbed(model)).unwrap();
            let t = Instant::now();
            let sol = solve_warm(&new, &cfg, &hint).unwrap();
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
