//! How much of the bundled campus CAS an LAO* envelope solve (`Envelope::Greedy`) touches, and
//! what it costs against a full solve: both cold (a never-solved clone each time), repeated for
//! stable timings on a shared machine.
//!
//! `cargo run --release -p cas-agent --example campus_envelope [reps] [method] [precision]`
//! (defaults 200, interval-iteration, 1e-6). Prints the CAS size, the states the envelope
//! expanded and the rows of its last envelope model, the states the greedy policy reaches
//! (those with a value), the envelope solves, the minimum and median times in ms, and V(s̄₀) of
//! both against an exact policy-iteration solve. Nothing here is a test.

use std::time::Instant;

use cas_autonomy::{KappaRules, LevelsConfig};
use cas_campus::{Campus, bundled};
use cas_compose::{Cas, CasConfig, CasParts};
use cas_domain::SourceFile;
use cas_feedback::{FeedbackConfig, FeedbackProfile};
use cas_solver::{Envelope, Method, Solution, SolverConfig, SparseSsp, solve};

fn stats(mut ms: Vec<f64>) -> (f64, f64) {
    ms.sort_by(f64::total_cmp);
    (ms[0], ms[ms.len() / 2])
}

fn main() {
    let mut args = std::env::args().skip(1);
    let reps: usize = args
        .next()
        .map_or(200, |a| a.parse().expect("reps: a number"));
    let method: Method = args
        .next()
        .map_or(Method::IntervalIteration, |a| a.parse().expect("method"));
    let precision: f64 = args
        .next()
        .map_or(1e-6, |a| a.parse().expect("precision: a number"));
    let campus = Campus::bundled().unwrap();
    let dm = campus.model().clone();
    let levels = LevelsConfig::load(&SourceFile::new("levels.ron", bundled::LEVELS)).unwrap();
    let l = &levels.levels;
    let rules = KappaRules::load(&SourceFile::new("kappa.ron", bundled::KAPPA), &dm, l).unwrap();
    let feedback =
        FeedbackConfig::load(&SourceFile::new("feedback.ron", bundled::FEEDBACK), &dm, l).unwrap();
    let cas_config = CasConfig::load(&SourceFile::new("cas.ron", bundled::CAS), l).unwrap();
    let kappa = rules.profile(&dm, l);
    let lambda = FeedbackProfile::from_fn(&dm, l, |_, _, _| 0.5).unwrap();
    let cas = Cas::new(CasParts {
        domain: &dm,
        levels: l,
        kappa: &kappa,
        autonomy_cost: &levels.autonomy_cost,
        feedback: &lambda,
        human_cost: &feedback.human_cost,
        human_transition: &feedback.human_transition,
        config: &cas_config,
    })
    .unwrap();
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
        model.n_choices(),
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
            sol.stats.work_states,
            sol.stats.work_rows,
            sol.stats.envelope_solves,
            sol.value(s0),
            sol.precision_bound
        );
    }
}
