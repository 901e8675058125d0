//! How much of the bundled campus CAS an LAO* envelope solve (`Envelope::Greedy`) touches, and
//! what it costs against a full solve: both cold (a never-solved clone each time), repeated for
//! stable timings on a shared machine.
//!
//! `cargo run --release -p cas-agent --example campus_envelope [reps] [method] [precision]`
//! (defaults 200, interval-iteration, 1e-6). Prints the CAS size, the states the envelope
//! expanded and the rows of its last envelope model, the states the greedy policy reaches
//! (those with a value), the envelope solves, the minimum and median times in ms, and V(s̄₀) of
//! both against an exact policy-iteration solve. Nothing here is a test.

mod common;

use std::time::Instant;

use cas_compose::Cas;
use cas_solver::{Envelope, Method, Solution, SolverConfig, SparseSsp, solve};
use common::{BundledCampus, stats};

fn main() {
    let (reps, method, precision) = common::reps_method_precision();
    let campus = BundledCampus::load();
    let kappa = campus.kappa();
    let lambda = campus.uniform_lambda(0.5);
    let cas = Cas::new(campus.world(), &kappa, &lambda).unwrap();
    let model = SparseSsp::compile(&cas).unwrap();
    let s0 = model.initial_state();
    let exact = solve(
        &model.clone(),
        &SolverConfig::new(Method::PolicyIteration, 1e-12),
    )
    .unwrap();
    let run = |envelope| {
        let cfg = SolverConfig {
            envelope,
            ..SolverConfig::new(method, precision)
        };
        let mut ms = Vec::new();
        let mut last: Option<Solution> = None;
        for _ in 0..reps {
            let fresh = model.clone();
            let t = Instant::now();
            let sol = solve(&fresh, &cfg).unwrap();
            ms.push(1e3 * t.elapsed().as_secs_f64());
            last = Some(sol);
        }
        (stats(ms), last.unwrap())
    };
    println!(
        "campus CAS: {} states, {} rows; {method} {precision:e}, {reps} cold solves each; \
         exact V(s0) = {:.9}",
        model.n_states(),
        model.n_rows(),
        exact.value(s0)
    );
    for envelope in [Envelope::All, Envelope::Greedy] {
        let ((min, med), sol) = run(envelope);
        let solved = sol
            .envelope
            .as_ref()
            .map_or(model.n_states(), |e| e.iter().filter(|&&b| b).count());
        let err = (sol.value(s0) - exact.value(s0)).abs();
        assert!(
            err <= sol.precision_bound + 1e-9,
            "error {err} above the bound"
        );
        println!(
            "{envelope:>9}: min {min:.3} ms, median {med:.3} ms; iterated {} states / {} rows, \
             {} envelope solves, {solved} states with a value; V(s0) = {:.9}, |error| {err:.1e}, \
             proven bound {:.1e}",
            sol.stats.quotient_states,
            sol.stats.quotient_rows,
            sol.stats.envelope_solves,
            sol.value(s0),
            sol.precision_bound
        );
    }
}
