//! One plan of the bundled campus CAS in isolation, repeated for stable timings on a shared
//! machine: cold solves (a never-solved clone) and warm solves right after a refill with the
//! other λ (0.5 ↔ 0.6), from the previous solution, as an episode start does.
//!
//! `cargo run --release -p cas-agent --example campus_plan [reps] [method] [precision]`
//! (defaults 200, interval-iteration, 1e-6). Prints the minimum and median of each, in ms, and
//! the largest difference between warm and cold values against the proven bounds. Nothing here
//! is a test.

mod common;

use std::time::Instant;

use cas_compose::Cas;
use cas_solver::{
    Method, Solution, SolveCache, SolverConfig, SparseSsp, WarmStart, solve, solve_cached,
};
use common::{BundledCampus, stats};

fn main() {
    let (reps, method, precision) = common::reps_method_precision();
    let campus = BundledCampus::load();
    let kappa = campus.kappa();
    let (lambda_a, lambda_b) = (campus.uniform_lambda(0.5), campus.uniform_lambda(0.6));
    let cas = [
        Cas::new(campus.world(), &kappa, &lambda_a).unwrap(),
        Cas::new(campus.world(), &kappa, &lambda_b).unwrap(),
    ];
    let solver = SolverConfig::new(method, precision);
    let mut model = SparseSsp::compile(&cas[0]).unwrap();
    // The exact solutions of both models, for the error check.
    let exact: Vec<Solution> = cas
        .iter()
        .map(|c| {
            let m = SparseSsp::compile(c).unwrap();
            solve(&m, &SolverConfig::new(Method::PolicyIteration, 1e-12)).unwrap()
        })
        .collect();
    let mut cold_ms = Vec::new();
    let mut cold = [None, None];
    for i in 0..reps {
        model.refill(&cas[i % 2]).unwrap();
        let fresh = model.clone();
        let t = Instant::now();
        let sol = solve(&fresh, &solver).unwrap();
        cold_ms.push(1e3 * t.elapsed().as_secs_f64());
        cold[i % 2] = Some(sol);
    }
    let cold: Vec<Solution> = cold.into_iter().map(Option::unwrap).collect();
    let mut warm_ms = Vec::new();
    let (mut iters, mut worst, mut worst_bound) = (0, 0.0f64, 0.0f64);
    let mut prev = cold[0].clone();
    model.refill(&cas[0]).unwrap();
    let mut cache = SolveCache::new();
    solve_cached(&model, &solver, &WarmStart::default(), &mut cache).unwrap();
    for i in 1..=reps {
        let k = i % 2;
        model.refill(&cas[k]).unwrap();
        let warm = WarmStart {
            values: Some(&prev.values),
            policy: Some(&prev.policy),
        };
        let t = Instant::now();
        let sol = solve_cached(&model, &solver, &warm, &mut cache).unwrap();
        warm_ms.push(1e3 * t.elapsed().as_secs_f64());
        iters = sol.iterations;
        let err = (sol.values.iter().zip(&exact[k].values))
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        worst = worst.max(err);
        worst_bound = worst_bound.max(sol.precision_bound);
        assert!(
            err <= sol.precision_bound + 1e-9,
            "warm error {err} above its bound {}",
            sol.precision_bound
        );
        prev = sol;
    }
    let (cmin, cmed) = stats(cold_ms);
    let (wmin, wmed) = stats(warm_ms);
    println!(
        "{method} {precision:e}: CAS {} states, {} rows, {reps} reps; cold min {cmin:.3} ms, \
         median {cmed:.3} ms ({} iterations); warm min {wmin:.3} ms, median {wmed:.3} ms \
         ({iters} iterations); warm error ≤ {worst:.2e}, proven bounds ≤ {worst_bound:.2e}",
        model.n_states(),
        model.n_rows(),
        cold[0].iterations,
    );
}
