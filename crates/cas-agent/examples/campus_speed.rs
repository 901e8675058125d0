//! Episodes per second on the bundled campus single task (d → s), and what one warm plan costs.
//!
//! `cargo run --release -p cas-agent --example campus_speed [episodes] [temperature]` (defaults
//! 150 and 1.0, the gated-exploration temperature). Prints wall-clock numbers only; nothing
//! here is a test.

mod common;

use std::time::Instant;

use cas_agent::{Agent, AgentConfig, AuthorsKappaUpdate, Exploration, GatedScope, estimator_for};
use cas_compose::Cas;
use cas_solver::{Method, SolveCache, SolverConfig, SparseSsp, WarmStart, solve, solve_cached};
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;

use common::BundledCampus;

fn main() {
    let episodes: usize = std::env::args()
        .nth(1)
        .map_or(150, |a| a.parse().expect("episodes: a number"));
    let temperature: f64 = std::env::args()
        .nth(2)
        .map_or(1.0, |a| a.parse().expect("temperature: a number"));
    let campus = BundledCampus::load();
    let (dm, l, feedback) = (&campus.dm, &campus.levels.levels, &campus.feedback);
    let world = campus.world();

    for (method, precision) in [
        (Method::IntervalIteration, 1e-6),
        (Method::ValueIteration, 1e-3),
    ] {
        let solver = SolverConfig::new(method, precision);
        for exploration in [
            Exploration::Gated {
                temperature,
                scope: GatedScope::NewLevels,
            },
            Exploration::Authors(AuthorsKappaUpdate::be73f50()),
            Exploration::Off,
        ] {
            let mut agent = Agent::new(
                campus.kappa(),
                estimator_for(feedback, dm, l).unwrap(),
                AgentConfig {
                    exploration: exploration.clone(),
                    max_steps: 1000,
                    solver: solver.clone(),
                },
            );
            let mut human = campus.truth.clone();
            let mut rng = ChaCha8Rng::seed_from_u64(0);
            let start = Instant::now();
            let (mut steps, mut solves, mut refills, mut signals) = (0, 0, 0, 0);
            let mut last_cost = 0.0;
            for _ in 0..episodes {
                let log = agent.run_episode(&world, &mut human, &mut rng).unwrap();
                steps += log.steps.len();
                solves += log.solves;
                refills += usize::from(log.compilation == cas_agent::Compilation::Refilled);
                signals += log.signals().count();
                last_cost = log.expected_cost;
            }
            let secs = start.elapsed().as_secs_f64();
            println!(
                "{method} {precision:e}, {exploration:?}: {episodes} episodes in {secs:.2} s = \
                 {:.0} episodes/s ({:.2} ms/episode); {steps} steps, {solves} solves, \
                 {refills} refilled starts, {signals} signals, last V̄(s̄₀) = {last_cost:.3}",
                episodes as f64 / secs,
                1e3 * secs / episodes as f64,
            );
        }

        // One plan in isolation: compile, refill with a new λ, cold and warm solves.
        let kappa = campus.kappa();
        let (lambda_a, lambda_b) = (campus.uniform_lambda(0.5), campus.uniform_lambda(0.6));
        let cas_a = Cas::new(campus.world(), &kappa, &lambda_a).unwrap();
        let cas_b = Cas::new(campus.world(), &kappa, &lambda_b).unwrap();
        let reps = 20;
        let t = Instant::now();
        let mut model = SparseSsp::compile(&cas_a).unwrap();
        for _ in 1..reps {
            model = SparseSsp::compile(&cas_a).unwrap();
        }
        let compile_ms = 1e3 * t.elapsed().as_secs_f64() / reps as f64;
        let t = Instant::now();
        for i in 0..reps {
            model
                .refill(if i % 2 == 0 { &cas_b } else { &cas_a })
                .unwrap();
        }
        let refill_ms = 1e3 * t.elapsed().as_secs_f64() / reps as f64;
        model.refill(&cas_a).unwrap();
        // Cold: a solve without cached solver structure.
        let mut cold_secs = 0.0;
        let mut cold = solve(&model.clone(), &solver).unwrap();
        for _ in 0..reps {
            let fresh = model.clone();
            let t = Instant::now();
            cold = solve(&fresh, &solver).unwrap();
            cold_secs += t.elapsed().as_secs_f64();
        }
        let cold_ms = 1e3 * cold_secs / reps as f64;
        // Warm: as an episode start does it, a refill (not timed here) of the model solved
        // before, then a solve from the previous solution with the structure cached then.
        let mut cache = SolveCache::new();
        solve_cached(&model, &solver, &WarmStart::default(), &mut cache).unwrap();
        let warm = WarmStart {
            values: Some(&cold.values),
            policy: Some(&cold.policy),
        };
        let mut warm_secs = 0.0;
        let mut again = None;
        for _ in 0..reps {
            model.refill(&cas_b).unwrap();
            let t = Instant::now();
            again = Some(solve_cached(&model, &solver, &warm, &mut cache).unwrap());
            warm_secs += t.elapsed().as_secs_f64();
        }
        let again = again.expect("reps > 0");
        let warm_ms = 1e3 * warm_secs / reps as f64;
        println!(
            "{method} {precision:e}: CAS {} states, {} rows; compile {compile_ms:.2} ms, refill \
             {refill_ms:.2} ms, cold solve {cold_ms:.2} ms ({} iterations), warm solve after a \
             λ change {warm_ms:.2} ms ({} iterations)",
            model.n_states(),
            model.n_rows(),
            cold.iterations,
            again.iterations,
        );
    }
}
