//! Where a learner is not level-optimal: runs one learner of an experiment spec (its tasks
//! drawn as the runner draws them) and lists, after the last episode, every CAS state reachable
//! under its plan whose level is not the competence χ, with κ, κᴴ, χ, λ̂, its evidence, λᴴ and
//! the Q-values under λ̂ and λᴴ; then how many of the states where χ holds the top level the
//! plan acts at it in.
//!
//! `cargo run --release -p cas-experiment --example diagnose -- SPEC [EPISODES] [SEED] [trial=K] [all]`
//! (SPEC: a bundled name or a spec file). The learner, the simulated human and the task draws
//! use trial K's streams (default 0) of a run with base seed SEED (the runner's `TrialSeeds`),
//! so the listing is that trial's. `all`: every CAS state with a plan action, not only the
//! reachable ones.

use cas_agent::Agent;
use cas_agent::metrics::{Competence, reachable_under};
use cas_compose::Cas;
use cas_domain::StateId;
use cas_experiment::{LoadedSpec, SimulatedHuman, TrialSeeds};

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let spec = args
        .next()
        .ok_or_else(|| anyhow::anyhow!("usage: diagnose SPEC [EPISODES] [SEED]"))?;
    let loaded = LoadedSpec::resolve(&spec)?;
    let episodes: u32 = args
        .next()
        .map_or(Ok(loaded.spec.episodes), |a| a.parse())?;
    let seed: u64 = args.next().map_or(Ok(loaded.spec.seed), |a| a.parse())?;
    // `all`: every CAS state with a plan action, not only the reachable ones; `trial=K`: the
    // streams of trial K of a run with this seed (that trial's learner).
    let (mut every, mut trial) = (false, 0);
    for arg in args {
        match arg.strip_prefix("trial=") {
            Some(k) => trial = k.parse::<u32>()?,
            None if arg == "all" => every = true,
            None => anyhow::bail!("unknown argument {arg:?} (expected `all` or `trial=K`)"),
        }
    }
    let bundle = loaded.load_domain()?;
    let dm = bundle.base_model();
    let levels = bundle.levels();
    let config = cas_experiment::agent_config(&loaded.spec);
    let mut agent = Agent::new(bundle.kappa0(dm), bundle.estimator(dm)?, config.clone())
        .with_classes(bundle.kappa.classes(dm))?;
    // Trial K's streams, as the runner makes them.
    let seeds = TrialSeeds::of(seed, trial);
    let mut human = SimulatedHuman::new(bundle.truth.clone(), seeds.rng(seeds.human_stream));
    let mut rng = seeds.rng(seeds.agent_stream);
    let mut task_rng = seeds.rng(seeds.task_stream);
    let mut log = None;
    let mut task_model = None;
    for _ in 0..episodes {
        // Every episode's task is drawn as the runner draws it (same stream).
        let task = bundle
            .domain
            .draw_task(&loaded.spec.task, &mut task_rng)
            .map_err(anyhow::Error::msg)?;
        let model = task_model.insert(
            bundle
                .domain
                .task_model(&task)
                .map_err(anyhow::Error::msg)?,
        );
        log = Some(agent.run_episode(&bundle.world(model), &mut human, &mut rng)?);
    }
    let log = log.ok_or_else(|| anyhow::anyhow!("no episode"))?;
    // χ and the listing are for the last episode's task.
    let dm = task_model.as_ref().unwrap_or(dm);
    let world = bundle.world(dm);
    let chi =
        Competence::compute_under(&world, &bundle.truth, Some(&log.plan.kappa), &config.solver)?;
    let mut reachable = reachable_under(&log.plan, &world);
    if every {
        reachable.iter_mut().for_each(|x| *x = true);
    }
    let lambda = cas_feedback::FeedbackProfile::from_fn(dm, levels, |s, a, l| {
        agent.estimator().predict(dm, s, a, l).proceed()
    })?;
    let lambda_h = bundle.truth.profile(dm, levels)?;
    let kappa_h = bundle.truth.kappa_profile(dm, levels)?;
    let agent_cas = Cas::new(bundle.world(dm), agent.kappa(), &lambda)?;
    let truth_cas = Cas::new(bundle.world(dm), &kappa_h, &lambda_h)?;
    let n_levels = levels.len();
    let (mut n, mut bad) = (0, 0);
    // The states whose χ holds the top level, and how many of them the plan acts at it in.
    let top = levels.iter().last().expect("a level set is never empty");
    let (mut top_chi, mut top_plan) = (0, 0);
    for (i, &on) in reachable.iter().enumerate() {
        let s_bar = StateId::new(i);
        let Some((a, l)) = log.plan.action(s_bar) else {
            continue;
        };
        if !on {
            continue;
        }
        n += 1;
        let opt = chi.optimal_levels(s_bar, a);
        if opt.contains(top) {
            top_chi += 1;
            top_plan += usize::from(l == top);
        }
        if opt.contains(l) {
            continue;
        }
        bad += 1;
        let s = StateId::new(i / n_levels);
        let prev = cas_autonomy::Level::new(i % n_levels);
        let per_level = |f: &dyn Fn(cas_autonomy::Level) -> f64| {
            levels
                .iter()
                .map(|l| format!("{:.3}", f(l)))
                .collect::<Vec<_>>()
                .join(" ")
        };
        let fmt = |q: Option<Vec<f64>>| {
            q.map_or("-".into(), |v| {
                v.iter()
                    .map(|x| format!("{x:.2}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            })
        };
        println!(
            "{} prev={} plan=({}, {}) χ={} κ={} κᴴ={} refused={}\n    q(λ̂)=[{}] q(λᴴ)=[{}] truth plan={:?}\n    λ̂(proceed)=[{}] signals=[{}] λᴴ(proceed)=[{}] q(λ̂ but proceed 0)=[{}]",
            dm.state_name(s),
            levels.name(prev),
            dm.action_name(a),
            levels.name(l),
            levels.display_set(opt),
            levels.display_set(agent.kappa().allowed(s, a)),
            levels.display_set(kappa_h.allowed(s, a)),
            levels.display_set(agent.refused(s, a)),
            fmt(agent_cas.q_values(&log.plan.values, s_bar, a)),
            fmt(truth_cas.q_values(chi.values(), s_bar, a)),
            chi.optimal_action(s_bar)
                .map(|(a, l)| (dm.action_name(a).to_string(), levels.name(l).to_string())),
            per_level(&|l| agent.estimator().predict(dm, s, a, l).proceed()),
            per_level(&|l| agent.estimator().observations(dm, s, a, l)),
            per_level(&|l| lambda_h.get(s, a, l).proceed()),
            per_level(&|l| agent_cas
                .q_value_with_proceed(&log.plan.values, s_bar, a, l, 0.0)
                .unwrap_or(f64::NAN)),
        );
    }
    // The steps the last episode executed where χ holds the top level, and how many of them
    // were taken at it (§6, AV: "actions solely taken in unsupervised autonomy").
    let (mut top_steps, mut top_taken) = (0, 0);
    for step in &log.steps {
        let s_bar = cas_compose::CasIndex::new(n_levels).state(step.state, step.level_before);
        if chi.optimal_levels(s_bar, step.action).contains(top) {
            top_steps += 1;
            top_taken += usize::from(step.level == top);
        }
    }
    println!(
        "{top_taken} of the {top_steps} steps of the last episode where χ holds {} were taken at it",
        levels.name(top)
    );
    let s0 = log.plan.initial_state;
    println!(
        "V̄(s̄₀): the plan predicts {:.3}; under λᴴ and χ (the competence) it is {:.3}",
        log.expected_cost,
        chi.values()[s0.index()]
    );
    let which = if every { "" } else { "reachable " };
    println!("{bad} of {n} {which}CAS states not level-optimal after {episodes} episodes");
    println!(
        "{top_plan} of the {top_chi} {which}CAS states where χ holds {} are planned at it",
        levels.name(top)
    );
    Ok(())
}
