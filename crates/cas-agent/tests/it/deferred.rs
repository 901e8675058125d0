//! Answers outside the episode that asked: a permission granted in a later review, and the
//! cost of each level a permission question shows.

use cas_agent::explain::level_costs;
use cas_agent::{Exploration, Fallback, GatedScope, ReplayHuman};
use cas_domain::Ssp;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;

use crate::campus::Setup;

const STATIONARY: Exploration = Exploration::Gated {
    temperature: 1.0,
    scope: GatedScope::Stationary,
};

#[test]
fn a_deferred_grant_widens_kappa_on_the_class_and_forgets_the_refusal() {
    let setup = Setup::new();
    let mut agent = setup.agent(STATIONARY);
    // A human who lets everything run but refuses every new level: what the agent sees while
    // its requests wait for a review.
    let empty = cas_agent::FeedbackLog::parse("empty", "").unwrap();
    let fallback = Fallback::Fixed {
        proceed: true,
        grant: false,
    };
    let mut human = ReplayHuman::new(&empty, &setup.dm, &setup.levels.levels, fallback).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let log = agent
        .run_episode_observed(&setup.world(), &mut human, &mut rng)
        .unwrap();
    let asked = log.permission_requests.clone();
    assert!(asked.len() >= 2, "{asked:?}");
    assert!(log.kappa_changes.is_empty());

    // Refused in the review: nothing changes, the refusal stays.
    let r = asked[1];
    let before = agent.kappa().clone();
    let changes = agent
        .answer_deferred_permission(r.state, r.action, r.level, false)
        .unwrap();
    assert!(changes.is_empty());
    assert_eq!(agent.kappa(), &before);
    assert!(agent.refused(r.state, r.action).contains(r.level));

    // Granted: κ(s, a) and its class gain the level, (s, a) first; the refusal is forgotten.
    let g = asked[0];
    assert!(agent.refused(g.state, g.action).contains(g.level));
    let changes = agent
        .answer_deferred_permission(g.state, g.action, g.level, true)
        .unwrap();
    assert_eq!((changes[0].state, changes[0].action), (g.state, g.action));
    for c in &changes {
        assert!(!c.before.contains(g.level) && c.after == c.before.with(g.level));
        assert!(agent.kappa().allowed(c.state, c.action).contains(g.level));
    }
    assert!(!agent.refused(g.state, g.action).contains(g.level));
    // Granting it again changes nothing.
    assert!(
        agent
            .answer_deferred_permission(g.state, g.action, g.level, true)
            .unwrap()
            .is_empty()
    );
}

#[test]
fn the_level_costs_at_the_plans_choice_are_its_value() {
    let setup = Setup::new();
    let mut agent = setup.agent(STATIONARY);
    // λ̂ of the episode-start plan: the untrained estimator's.
    let lambda = cas_agent::estimator_for(&setup.feedback, &setup.dm, &setup.levels.levels)
        .unwrap()
        .profile(&setup.dm);
    let empty = cas_agent::FeedbackLog::parse("empty", "").unwrap();
    let fallback = Fallback::Fixed {
        proceed: true,
        grant: true,
    };
    let mut human = ReplayHuman::new(&empty, &setup.dm, &setup.levels.levels, fallback).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let world = setup.world();
    let log = agent
        .run_episode_observed(&world, &mut human, &mut rng)
        .unwrap();
    let plan = &log.plan;
    let s0 = setup.dm.initial_state();
    let (a, l) = plan.policy[plan.initial_state.index()].unwrap();
    let q = level_costs(
        &world,
        &plan.kappa,
        &lambda,
        &plan.values,
        (s0, world.cas_config.start_level),
        a,
    )
    .unwrap();
    assert_eq!(q.len(), setup.levels.levels.len());
    // Bellman: Q̄ of the plan's (a, l) at s̄₀ is V̄(s̄₀), to the solver's precision.
    let v = plan.values[plan.initial_state.index()];
    let at = q[l.index()].unwrap();
    assert!((at - v).abs() <= 1e-4 * (1.0 + v.abs()), "{at} vs {v}");
    // Values of another model are refused, not read out of bounds.
    assert!(level_costs(&world, &plan.kappa, &lambda, &plan.values[1..], (s0, l), a).is_none());
}
