//! How the cost of one plan grows with the state count (docs/reliability.md, "Limits").
//!
//! `cargo run --release -p cas-experiment --example scale -- DIR [REPS]` for a domain directory
//! (e.g. one written by `cargo xtask scale-campus`). Prints one JSON line: |S|, |S̄|, rows,
//! non-zeros, and the median wall-clock milliseconds over REPS (default 5) of each stage an
//! episode start goes through: compose (`Cas::new`), compile (`SparseSsp::compile`), refill with
//! a new λ, a cold solve (a model never solved), and a warm solve (the solved model refilled
//! with a new λ, started from the previous solution, as `Agent::run_episode` does). Wall-clock
//! numbers only; nothing here is a test.

use std::time::Instant;

use cas_compose::Cas;
use cas_experiment::DomainBundle;
use cas_feedback::FeedbackProfile;
use cas_solver::{Method, SolveCache, SolverConfig, SparseSsp, WarmStart, solve_cached};

fn median_ms(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    1e3 * xs[xs.len() / 2]
}

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let dir = args
        .next()
        .ok_or_else(|| anyhow::anyhow!("usage: scale DIR [REPS]"))?;
    let reps: usize = args.next().map_or(Ok(5), |a| a.parse())?;
    anyhow::ensure!(reps >= 1, "REPS must be at least 1");
    let bundle = DomainBundle::load_dir(&dir)?;
    let dm = bundle.base_model();
    let l = bundle.levels();
    let kappa = bundle.kappa0(dm);
    // Two λ that differ everywhere, so refill and the warm solve see a real change.
    let lambda_a = FeedbackProfile::uniform(dm, l);
    let lambda_b = FeedbackProfile::from_fn(dm, l, |_, _, _| 0.6)?;
    let world = bundle.world(dm);
    let solver = SolverConfig::new(Method::IntervalIteration, 1e-6);

    let (mut compose, mut compile, mut refill, mut cold, mut warm) =
        (vec![], vec![], vec![], vec![], vec![]);
    let (mut cold_iters, mut warm_iters) = (0, 0);
    let mut model = None;
    for _ in 0..reps {
        let t = Instant::now();
        let cas_a = Cas::new(world, &kappa, &lambda_a)?;
        compose.push(t.elapsed().as_secs_f64());
        let cas_b = Cas::new(world, &kappa, &lambda_b)?;
        let t = Instant::now();
        let mut m = SparseSsp::compile(&cas_a)?;
        compile.push(t.elapsed().as_secs_f64());
        let mut cache = SolveCache::new();
        let t = Instant::now();
        let first = solve_cached(&m, &solver, &WarmStart::default(), &mut cache)?;
        cold.push(t.elapsed().as_secs_f64());
        cold_iters = first.iterations;
        let t = Instant::now();
        m.refill(&cas_b)?;
        refill.push(t.elapsed().as_secs_f64());
        let start = WarmStart {
            values: Some(&first.values),
            policy: Some(&first.policy),
        };
        let t = Instant::now();
        let again = solve_cached(&m, &solver, &start, &mut cache)?;
        warm.push(t.elapsed().as_secs_f64());
        warm_iters = again.iterations;
        model = Some(m);
    }
    let m = model.expect("reps ≥ 1");
    println!(
        "{}",
        serde_json::json!({
            "dir": dir,
            "domain_states": dm.n_states(),
            "cas_states": m.n_states(),
            "rows": m.n_rows(),
            "nonzeros": m.n_transitions(),
            "reps": reps,
            "compose_ms": median_ms(compose),
            "compile_ms": median_ms(compile),
            "refill_ms": median_ms(refill),
            "cold_solve_ms": median_ms(cold),
            "cold_iterations": cold_iters,
            "warm_solve_ms": median_ms(warm),
            "warm_iterations": warm_iters,
        })
    );
    Ok(())
}
