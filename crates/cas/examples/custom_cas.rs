//! A CAS of your own, end to end: a five-state domain built with `DomainBuilder`, its CAS by
//! `CasBuilder` (defaults for everything but κ₀), the policy by name, then an agent that learns
//! from a simulated human and the policy under what it learned.
//!
//! `cargo run -p cas --example custom_cas`. `tests/custom_cas.rs` runs these same functions and
//! checks the policies.

use cas::agent::KappaChange;
use cas::prelude::*;

/// A delivery robot's way from the dock to the lab: through a door (1 + 1) or around it by a
/// ramp (5, then a slippery 2).
///
/// ```text
/// dock --go--> hall --go--> door --open--> lab (goal)
///                \--around--> ramp --go (0.8)--> lab
/// ```
pub fn domain() -> Result<DomainModel, cas::Error> {
    let schema = FeatureSchema::new([("kind", ["floor", "door", "ramp"])])?;
    let mut b = DomainBuilder::new("delivery", ["go", "around", "open"], schema);
    let floor = [("kind", "floor")];
    let dock = b.add_state("dock", floor)?;
    let hall = b.add_state("hall", floor)?;
    let door = b.add_state("door", [("kind", "door")])?;
    let ramp = b.add_state("ramp", [("kind", "ramp")])?;
    let lab = b.add_state("lab", floor)?;
    b.add_action(dock, "go", 1.0, [(hall, 1.0)])?;
    b.add_action(hall, "go", 1.0, [(door, 1.0)])?;
    b.add_action(hall, "around", 5.0, [(ramp, 1.0)])?;
    b.add_action(door, "open", 1.0, [(lab, 1.0)])?;
    b.add_action(ramp, "go", 2.0, [(lab, 0.8), (ramp, 0.2)])?;
    Ok(b.build(dock, [lab])?)
}

/// The CAS: every default (ℒ the paper's, ρ = 10, 2, 1, 0, λ = ½, …) but κ₀, which lets the
/// robot open the door only by hand or after asking, and elsewhere any level up to acting alone
/// (downward closed, as the paper's "allowed to operate at level 3": a κ₀ of {unsupervised}
/// alone would have it ask permission for the dearer supervised level).
pub fn builder(dm: &DomainModel) -> CasBuilder<'_> {
    CasBuilder::new(dm).allow(|s, _| {
        if dm.feature(s, "kind") == Some("door") {
            vec!["none", "verified"]
        } else {
            vec!["none", "verified", "supervised", "unsupervised"]
        }
    })
}

/// The simulated human: approves of everything the robot does and grants every level
/// (κᴴ = ℒ), never errs (ε = 0).
pub fn human(built: &BuiltCas<'_>) -> Result<HumanTruth, cas::Error> {
    let all = built.levels().all();
    Ok(HumanTruth::from_fn(
        built.domain(),
        built.levels(),
        0.0,
        |_, _| Judgement {
            approve: true,
            allow: all,
        },
    )?)
}

/// `episodes` episodes of the paper's gated exploration against `human`, seeded with `seed`;
/// the agent (with its κ and λ̂) and every episode's log.
pub fn learn(
    built: &BuiltCas<'_>,
    human: &mut dyn Human,
    episodes: usize,
    seed: u64,
) -> Result<(Agent, Vec<EpisodeLog>), cas::Error> {
    let config = AgentConfig {
        exploration: Exploration::Gated {
            temperature: 1.0,
            scope: GatedScope::Stationary,
        },
        max_steps: 100,
        solver: SolverConfig::default(),
    };
    // λ̂ counts per (action, level, kind), as the bundled campus counts per its features.
    let mut agent = built.agent(built.counts_estimator(&["kind"])?, config);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let world = built.world();
    let mut logs = Vec::new();
    for _ in 0..episodes {
        logs.push(agent.run_episode(&world, human, &mut rng)?);
    }
    Ok((agent, logs))
}

/// `built` with the κ and λ̂ the agent learned (a count model's λ̂ is current without a refit).
pub fn learned<'d>(built: BuiltCas<'d>, agent: &Agent) -> Result<BuiltCas<'d>, cas::Error> {
    let mut built = built;
    let (dm, lambda_hat) = (built.domain(), agent.estimator());
    let profile = FeedbackProfile::from_fn(dm, built.levels(), |s, a, l| {
        lambda_hat.predict(dm, s, a, l).proceed()
    })?;
    built.set_kappa(agent.kappa().clone())?;
    built.set_feedback(profile)?;
    Ok(built)
}

fn describe(built: &BuiltCas<'_>, change: &KappaChange) -> String {
    let (dm, levels) = (built.domain(), built.levels());
    format!(
        "κ({}, {}): {} -> {}",
        dm.state_name(change.state),
        dm.action_name(change.action),
        levels.display_set(change.before),
        levels.display_set(change.after)
    )
}

fn main() -> Result<(), cas::Error> {
    let dm = domain()?;
    let built = builder(&dm).build()?;
    let solver = SolverConfig::default();
    let policy = built.solve(&solver)?;
    println!(
        "The policy under κ₀ and λ = ½ (expected cost {:.3}):",
        policy.expected_cost()
    );
    print!("{policy}");

    let mut human = human(&built)?;
    let (agent, logs) = learn(&built, &mut human, 10, 7)?;
    println!("\nTen episodes against a simulated human who approves of everything:");
    for (k, log) in logs.iter().enumerate() {
        let steps: Vec<String> = log
            .steps
            .iter()
            .map(|s| {
                let signal = s.signal.map_or(String::new(), |x| format!(" {x}"));
                format!(
                    "{}@{}{signal}",
                    dm.action_name(s.action),
                    built.levels().name(s.level)
                )
            })
            .collect();
        println!(
            "  episode {k}: cost {:.0}, {}",
            log.realised_cost,
            steps.join(", ")
        );
        for change in &log.kappa_changes {
            println!("    {}", describe(&built, change));
        }
    }

    let built = learned(built, &agent)?;
    let policy = built.solve(&solver)?;
    println!(
        "\nThe policy under the learned κ and λ̂ (expected cost {:.3}):",
        policy.expected_cost()
    );
    print!("{policy}");
    Ok(())
}
