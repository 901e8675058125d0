//! Unit tests of the loop: Eq. 1 per mode, re-planning, the step cap, gated exploration, the
//! authors' update, determinism.

use std::collections::BTreeSet;

use cas_autonomy::{Level, LevelSet, Levels, Mode};
use cas_compose::{Cas, OverrideEffect};
use cas_domain::{ActionId, StateId};
use cas_feedback::{FeedbackProfile, Human, HumanTruth, Judgement, Signal, Takeover};
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;

use super::*;
use crate::Compilation;
use crate::testutil::{
    Fixture, ScriptedHuman, config, corridor, corridor_with_goals, door_with_choice, door_with_tau,
    solver, two_doors,
};
use crate::{AuthorsKappaUpdate, DisallowedQ, Exploration, GatedScope};

fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// (state name, action name, level name, signal, next state name) per step.
fn trace(f: &Fixture, log: &EpisodeLog) -> Vec<String> {
    log.steps
        .iter()
        .map(|st| {
            format!(
                "{} {}@{} {} -> {}",
                f.dm.state_name(st.state),
                f.dm.action_name(st.action),
                f.levels.name(st.level),
                st.signal.map_or("-", |s| s.symbol()),
                f.dm.state_name(st.next_state)
            )
        })
        .collect()
}

/// Runs one episode at the door with κ(door, open) = `at_door`, no exploration, and a scripted
/// human.
fn door_episode(
    effect: OverrideEffect,
    at_door: &[&str],
    signals: &[Signal],
) -> (Fixture, EpisodeLog, ScriptedHuman) {
    let f = door_with_tau(effect);
    let mut agent = Agent::new(f.kappa0(at_door), f.estimator(), config(Exploration::Off));
    let mut human = ScriptedHuman::new(signals.iter().copied(), true);
    let log = agent
        .run_episode(&f.world(), &mut human, &mut rng(1))
        .unwrap();
    assert!(human.signals.is_empty(), "unused scripted signals");
    assert_eq!(agent.estimator().n_observations(), signals.len());
    (f, log, human)
}

#[test]
fn eq1_unsupervised_follows_t_and_asks_nobody() {
    let (f, log, human) = door_episode(OverrideEffect::HumanTakesOver, &["unsupervised"], &[]);
    assert_eq!(
        trace(&f, &log),
        [
            "hall go@unsupervised - -> door",
            "door open@unsupervised - -> room"
        ]
    );
    assert!(human.feedback_calls.is_empty() && human.permit_calls.is_empty());
    assert_eq!(
        (log.realised_cost, log.solves, log.truncated),
        (2.0, 1, false)
    );
    assert!((log.expected_cost - 2.0).abs() < 1e-6);
}

#[test]
fn eq1_manual_follows_tau() {
    let (f, log, human) = door_episode(OverrideEffect::HumanTakesOver, &["none"], &[]);
    assert_eq!(trace(&f, &log)[1], "door open@none - -> side");
    assert!(human.feedback_calls.is_empty());
    // C̄ = C + ρ(none) = 1 + 10.
    assert_eq!(log.steps[1].cost, 11.0);
}

/// One episode at [`door_with_choice`]'s door with κ(door, open) = `at_door`, no
/// exploration, the scripted `signals` and `takeovers`.
fn choice_episode(
    at_door: &[&str],
    signals: &[Signal],
    takeovers: &[Takeover],
) -> (
    Fixture,
    Result<EpisodeLog, AgentError>,
    ScriptedHuman,
    Agent,
) {
    let f = door_with_choice(OverrideEffect::HumanTakesOver);
    let mut agent = Agent::new(f.kappa0(at_door), f.estimator(), config(Exploration::Off));
    let mut human = ScriptedHuman::new(signals.iter().copied(), true);
    human.takeovers = takeovers.iter().copied().collect();
    let log = agent.run_episode(&f.world(), &mut human, &mut rng(1));
    (f, log, human, agent)
}

#[test]
fn a_person_taking_over_at_none_lands_where_their_action_leads_and_pays_its_cost() {
    let go = door_with_choice(OverrideEffect::HumanTakesOver).action("go");
    let (f, log, human, agent) = choice_episode(&["none"], &[], &[Takeover::Act(go)]);
    let log = log.unwrap();
    // The agent planned `open` (1 + ρ(none) = 11 < 20); the person did `go`: T(door, go) is
    // the yard, not τ's side nor T(door, open)'s room.
    assert_eq!(trace(&f, &log)[1], "door open@none - -> yard");
    let step = &log.steps[1];
    assert_eq!(step.takeover, Some(Takeover::Act(go)));
    assert_eq!(step.executed(), go);
    // C(door, go) + ρ(none) = 20 + 10: the cost of what was executed.
    assert_eq!(step.cost, 30.0);
    assert_eq!(log.realised_cost, 1.0 + 30.0);
    assert_eq!(
        human.takeover_calls,
        [(f.state("door"), f.action("open"), f.level("none"), None)]
    );
    // No signal at none: λ̂ learned nothing, as before.
    assert_eq!(agent.estimator().n_observations(), 0);
    // The steps where the agent acted record no takeover.
    assert_eq!(log.steps[0].takeover, None);
    assert_eq!(log.steps[0].executed(), f.action("go"));
}

#[test]
fn a_person_handling_it_at_none_follows_tau_as_before() {
    let (f, log, _, _) = choice_episode(&["none"], &[], &[]);
    let log = log.unwrap();
    assert_eq!(trace(&f, &log)[1], "door open@none - -> side");
    assert_eq!(log.steps[1].takeover, Some(Takeover::HandleIt));
    assert_eq!(log.steps[1].cost, 11.0);
}

#[test]
fn after_an_override_the_persons_action_is_executed_and_the_override_learned() {
    let go = door_with_choice(OverrideEffect::HumanTakesOver).action("go");
    let (f, log, human, agent) =
        choice_episode(&["supervised"], &[Signal::Override], &[Takeover::Act(go)]);
    let log = log.unwrap();
    assert_eq!(trace(&f, &log)[1], "door open@supervised ⊘ -> yard");
    // C(door, go) + ρ(supervised) = 20 + 1.
    assert_eq!(log.steps[1].cost, 21.0);
    let (door, open, sup) = (f.state("door"), f.action("open"), f.level("supervised"));
    assert_eq!(
        human.takeover_calls,
        [(door, open, sup, Some(Signal::Override))]
    );
    // λ̂ learned ⊘ for the agent's action, and the withdrawal is asked about it.
    assert_eq!(agent.estimator().n_observations(), 1);
    assert_eq!(human.feedback_calls[0].1, open);
    assert_eq!(human.withdraw_calls, [(door, open, sup, Signal::Override)]);
}

#[test]
fn a_takeover_with_an_action_not_applicable_is_an_error_not_a_panic() {
    let f = door_with_choice(OverrideEffect::HumanTakesOver);
    // Every row at none, so the person acts in the hall first; `open` is not applicable
    // there, and action 9 is no action at all.
    let none = f.set(&["none"]);
    let (hall, go) = (f.state("hall"), f.action("go"));
    for bad in [f.action("open"), ActionId::new(9)] {
        let kappa = cas_autonomy::AutonomyProfile::from_fn(&f.dm, &f.levels, |_, _| none).unwrap();
        let mut agent = Agent::new(kappa, f.estimator(), config(Exploration::Off));
        let mut human = ScriptedHuman::new([], true);
        human.takeovers = [Takeover::Act(bad)].into_iter().collect();
        let err = agent
            .run_episode(&f.world(), &mut human, &mut rng(1))
            .unwrap_err();
        assert_eq!(
            err.to_string(),
            format!(
                "the human took over in state {hall} (the agent had planned action {go}) and \
                 chose action {bad}, which is not applicable there"
            )
        );
        assert!(
            matches!(err, AgentError::TakeoverAction { state, planned, chosen }
                if (state, planned, chosen) == (hall, go, bad)),
            "{err:?}"
        );
    }
}

#[test]
fn eq1_verified_approval_follows_t() {
    let (f, log, human) = door_episode(
        OverrideEffect::HumanTakesOver,
        &["verified"],
        &[Signal::Approve],
    );
    assert_eq!(trace(&f, &log)[1], "door open@verified ⊕ -> room");
    let (s, a, l, draw) = human.feedback_calls[0];
    assert_eq!(
        (s, a, l),
        (f.state("door"), f.action("open"), f.level("verified"))
    );
    assert!((0.0..1.0).contains(&draw));
    assert_eq!(log.steps[1].cost, 3.0);
    assert_eq!(log.signals().collect::<Vec<_>>(), [Signal::Approve]);
}

#[test]
fn eq1_verified_disapproval_stays_and_replans_to_the_manual_level() {
    // κ(door, open) = {verified} only: once verified is stopped, only the human can do it.
    let (f, log, _) = door_episode(
        OverrideEffect::HumanTakesOver,
        &["verified"],
        &[Signal::Disapprove],
    );
    assert_eq!(
        trace(&f, &log),
        [
            "hall go@unsupervised - -> door",
            "door open@verified ⊖ -> door",
            "door open@none - -> side"
        ]
    );
    assert_eq!(log.steps[2].level_before, f.level("verified"));
    assert_eq!(log.solves, 2);
    assert_eq!(log.realised_cost, 1.0 + 3.0 + 11.0);
    // The stop only lasts for the episode: the agent's κ is unchanged.
    assert_eq!(log.plan.kappa, f.kappa0(&["verified"]));
}

#[test]
fn eq1_supervised_no_feedback_follows_t() {
    let (f, log, _) = door_episode(
        OverrideEffect::HumanTakesOver,
        &["supervised"],
        &[Signal::None],
    );
    assert_eq!(trace(&f, &log)[1], "door open@supervised ∅ -> room");
    assert_eq!(log.steps[1].cost, 2.0);
}

#[test]
fn eq1_supervised_override_follows_tau_or_stops_as_configured() {
    let (f, log, _) = door_episode(
        OverrideEffect::HumanTakesOver,
        &["supervised"],
        &[Signal::Override],
    );
    assert_eq!(trace(&f, &log)[1], "door open@supervised ⊘ -> side");
    // The override reached a goal: nothing to re-plan.
    assert_eq!((log.steps.len(), log.solves), (2, 1));

    let (f, log, _) = door_episode(
        OverrideEffect::StopInPlace,
        &["supervised"],
        &[Signal::Override],
    );
    assert_eq!(
        trace(&f, &log)[1..],
        ["door open@supervised ⊘ -> door", "door open@none - -> side"]
    );
    assert_eq!(log.solves, 2);
}

#[test]
fn a_replan_after_disapproval_forbids_that_level_and_keeps_the_others() {
    // κ = {none, verified}; λ̂₁ = ½ at first, so the plan asks (q = 6 < 11), the human
    // refuses, and the re-plan may not ask again: the human does it.
    let (f, log, human) = door_episode(
        OverrideEffect::HumanTakesOver,
        &["none", "verified"],
        &[Signal::Disapprove],
    );
    assert!((log.expected_cost - 7.0).abs() < 1e-6);
    assert_eq!(
        trace(&f, &log)[1..],
        ["door open@verified ⊖ -> door", "door open@none - -> side"]
    );
    assert_eq!(human.feedback_calls.len(), 1);
    assert_eq!(
        log.plan.action(StateId::new(0)).unwrap().1,
        f.level("unsupervised")
    );
}

#[test]
fn the_same_level_is_asked_again_in_the_next_episode() {
    let f = door_with_tau(OverrideEffect::HumanTakesOver);
    let kappa0 = f.kappa0(&["none", "verified"]);
    let mut agent = Agent::new(kappa0.clone(), f.estimator(), config(Exploration::Off));
    let mut human = ScriptedHuman::new([Signal::Disapprove, Signal::Disapprove], true);
    let world = f.world();
    let first = agent.run_episode(&world, &mut human, &mut rng(1)).unwrap();
    // λ̂₁ = 1/3 after one ⊖: q(verified) = 3/(1/3) = 9 < 11, so the plan asks again.
    let second = agent.run_episode(&world, &mut human, &mut rng(2)).unwrap();
    assert!((second.expected_cost - (1.0 + 9.0)).abs() < 1e-6);
    assert_eq!(trace(&f, &second), trace(&f, &first));
    // λ̂₁ = 1/4: q(verified) = 12 > 11, the plan hands over at once.
    let third = agent.run_episode(&world, &mut human, &mut rng(3)).unwrap();
    assert_eq!(trace(&f, &third)[1], "door open@none - -> side");
    assert_eq!(*agent.kappa(), kappa0);
    // κ and the goals never changed: the second and third plans refilled the first model.
    assert_eq!(first.compilation, Compilation::Compiled);
    assert_eq!(
        (second.compilation, third.compilation),
        (Compilation::Refilled, Compilation::Refilled)
    );
}

#[test]
fn a_goal_seen_before_starts_warm_from_its_own_last_solution() {
    let (far, near) = (corridor(6), corridor_with_goals(6, &[4, 5]));
    let kappa0 = far.kappa0(&["unsupervised"]);
    let mut agent = Agent::new(kappa0, far.estimator(), config(Exploration::Off));
    let mut human = ScriptedHuman::default();
    let (costs, compilations): (Vec<f64>, Vec<Compilation>) = [&far, &near, &far, &near, &near]
        .iter()
        .enumerate()
        .map(|(k, f)| {
            let log = agent
                .run_episode(&f.world(), &mut human, &mut rng(k as u64))
                .unwrap();
            (log.expected_cost, log.compilation)
        })
        .unzip();
    // A change of goal re-reads only the states whose goal flag changed; the same goal again,
    // only where λ̂ moved.
    use Compilation::{Compiled, Refilled, Updated};
    assert_eq!(
        compilations,
        [Compiled, Updated, Updated, Updated, Refilled]
    );
    // Only the first episode for each goal set is cold: the next ones find that goal's hint,
    // although another goal was solved in between.
    let times = agent.solve_times();
    assert_eq!((times.cold.len(), times.warm.len()), (2, 3));
    assert!(times.replan.is_empty());
    assert!((costs[0] - costs[2]).abs() < 1e-6 && (costs[1] - costs[3]).abs() < 1e-6);
    assert!(costs[1] < costs[0] - 0.5);
}

#[test]
fn the_step_cap_truncates_and_says_so() {
    let f = corridor(10);
    let mut cfg = config(Exploration::Off);
    cfg.max_steps = 3;
    let mut agent = Agent::new(f.kappa0(&["unsupervised"]), f.estimator(), cfg);
    let log = agent
        .run_episode(&f.world(), &mut ScriptedHuman::default(), &mut rng(0))
        .unwrap();
    assert!(log.truncated);
    assert_eq!((log.steps.len(), log.realised_cost), (3, 3.0));
    assert_eq!(f.dm.state_name(log.steps[2].next_state), "c3");
    assert!((log.expected_cost - 9.0).abs() < 1e-6);
    // Long enough: not truncated.
    let mut cfg = config(Exploration::Off);
    cfg.max_steps = 9;
    let mut agent = Agent::new(f.kappa0(&["unsupervised"]), f.estimator(), cfg);
    let log = agent
        .run_episode(&f.world(), &mut ScriptedHuman::default(), &mut rng(0))
        .unwrap();
    assert!(!log.truncated && log.steps.len() == 9);
}

#[test]
fn a_bad_configuration_is_an_error() {
    let f = corridor(3);
    for exploration in [
        Exploration::Gated {
            temperature: 0.0,
            scope: GatedScope::NewLevels,
        },
        Exploration::Gated {
            temperature: f64::NAN,
            scope: GatedScope::AllAdjacent,
        },
        Exploration::Authors(AuthorsKappaUpdate {
            persistence: 1.5,
            ..AuthorsKappaUpdate::be73f50()
        }),
    ] {
        let mut agent = Agent::new(
            f.kappa0(&["unsupervised"]),
            f.estimator(),
            config(exploration),
        );
        let err = agent
            .run_episode(&f.world(), &mut ScriptedHuman::default(), &mut rng(0))
            .unwrap_err();
        assert!(matches!(err, AgentError::InvalidConfig { .. }), "{err}");
    }
    let mut cfg = config(Exploration::Off);
    cfg.max_steps = 0;
    let mut agent = Agent::new(f.kappa0(&["unsupervised"]), f.estimator(), cfg);
    let err = agent
        .run_episode(&f.world(), &mut ScriptedHuman::default(), &mut rng(0))
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        "invalid agent configuration: max_steps must be at least 1"
    );
}

#[test]
fn an_impossible_signal_is_an_error_naming_it() {
    // ⊕ at a supervised level.
    let f = door_with_tau(OverrideEffect::HumanTakesOver);
    let mut agent = Agent::new(
        f.kappa0(&["supervised"]),
        f.estimator(),
        config(Exploration::Off),
    );
    let mut human = ScriptedHuman::new([Signal::Approve], true);
    let err = agent
        .run_episode(&f.world(), &mut human, &mut rng(0))
        .unwrap_err();
    assert!(
        err.to_string()
            .starts_with("cannot record signal ⊕ for action 1 in state 1 at level 2"),
        "{err}"
    );
}

/// The exploration distribution at the door, by hand: κ = {none, verified}, λ̂ = ½, planned
/// level verified. V(door) = 6 (ask: 3 + ½·0 + ½·6); q(none) = 11 (τ → side, a goal);
/// q(supervised) = 1 + 1 + ½·V(room) + ½·V(side) = 2. Candidates {none, verified, supervised}.
#[test]
fn gated_exploration_draws_from_the_softmax_of_negative_q() {
    let f = door_with_tau(OverrideEffect::HumanTakesOver);
    let world = f.world();
    let kappa = f.kappa0(&["none", "verified"]);
    let lambda = f.estimator().profile(&f.dm);
    let cas = compose(&world, &kappa, &lambda, "test").unwrap();
    let model = cas_solver::SparseSsp::compile(&cas).unwrap();
    let sol = cas_solver::solve(&model, &solver()).unwrap();
    let exec = Execution {
        values: sol.values,
        policy: sol.policy,
        forbidden: BTreeSet::new(),
        refused: BTreeSet::new(),
    };
    let (door, open) = (f.state("door"), f.action("open"));
    let s_bar = cas.index().state(door, f.level("unsupervised"));
    let verified = f.level("verified");
    let none = LevelSet::EMPTY;
    let (cands, p) = gated_distribution(&cas, &exec, s_bar, open, verified, 1.0, none);
    assert_eq!(cands, [Level::new(0), Level::new(1), Level::new(2)]);
    let w = [(-11.0f64).exp(), (-6.0f64).exp(), (-2.0f64).exp()];
    let z: f64 = w.iter().sum();
    for (got, want) in p.iter().zip(w.map(|x| x / z)) {
        assert!((got - want).abs() < 1e-9, "{p:?}");
    }
    // At temperature 4 the weights are e^{−11/4}, e^{−6/4}, e^{−2/4}.
    let (_, p4) = gated_distribution(&cas, &exec, s_bar, open, verified, 4.0, none);
    let w4 = [(-2.75f64).exp(), (-1.5f64).exp(), (-0.5f64).exp()];
    let z4: f64 = w4.iter().sum();
    assert!((p4[0] - w4[0] / z4).abs() < 1e-9);
    // An excluded level (refused, stopped, or under NewLevels allowed) is no candidate.
    let (cands, p) = gated_distribution(
        &cas,
        &exec,
        s_bar,
        open,
        verified,
        1.0,
        f.set(&["supervised"]),
    );
    assert_eq!(cands, [Level::new(0), Level::new(1)]);
    assert!((p[1] - 1.0 / (1.0 + (-5.0f64).exp())).abs() < 1e-9);
    let (cands, _) = gated_distribution(
        &cas,
        &exec,
        s_bar,
        open,
        verified,
        1.0,
        f.set(&["verified", "supervised"]),
    );
    assert_eq!(
        cands,
        [Level::new(0), Level::new(1)],
        "the planned level always stays"
    );
    // NewLevels at the door: κ's levels are excluded, so the draw is between the plan's
    // verified (q = 6) and the new supervised (q = 2).
    let (cands, p) = gated_distribution(
        &cas,
        &exec,
        s_bar,
        open,
        verified,
        1.0,
        kappa.allowed(door, open),
    );
    assert_eq!(cands, [Level::new(1), Level::new(2)]);
    assert!((p[1] - 1.0 / (1.0 + (-4.0f64).exp())).abs() < 1e-9, "{p:?}");
}

/// A human who lets every action proceed and answers permission requests with `permits`.
struct Agreeable {
    levels: Levels,
    permits: bool,
    permit_calls: Vec<(StateId, ActionId, Level)>,
}

impl Human for Agreeable {
    fn feedback(&mut self, _: StateId, _: ActionId, level: Level, _: f64) -> Signal {
        match self.levels.mode(level) {
            Mode::Verified => Signal::Approve,
            Mode::Supervised => Signal::None,
            Mode::Manual | Mode::Unsupervised => panic!("asked at a level without signals"),
        }
    }
    fn permit(&mut self, s: StateId, a: ActionId, level: Level) -> bool {
        self.permit_calls.push((s, a, level));
        self.permits
    }
    fn withdraw(&mut self, _: StateId, _: ActionId, _: Level, _: Signal) -> bool {
        panic!("an agreeable human never stops the agent")
    }
}

fn run_gated(
    f: &Fixture,
    human: &mut dyn Human,
    episodes: usize,
    seed: u64,
) -> (Agent, Vec<EpisodeLog>) {
    run_scoped(f, human, GatedScope::NewLevels, episodes, seed)
}

fn run_scoped(
    f: &Fixture,
    human: &mut dyn Human,
    scope: GatedScope,
    episodes: usize,
    seed: u64,
) -> (Agent, Vec<EpisodeLog>) {
    let mut agent = Agent::new(
        f.kappa0(&["none", "verified"]),
        f.estimator(),
        config(Exploration::Gated {
            temperature: 1.0,
            scope,
        }),
    );
    let mut r = rng(seed);
    let logs = (0..episodes)
        .map(|_| agent.run_episode(&f.world(), human, &mut r).unwrap())
        .collect();
    (agent, logs)
}

#[test]
fn without_permission_kappa_never_grows() {
    let f = two_doors();
    let mut human = Agreeable {
        levels: f.levels.clone(),
        permits: false,
        permit_calls: Vec::new(),
    };
    let (agent, logs) = run_gated(&f, &mut human, 20, 3);
    assert_eq!(*agent.kappa(), f.kappa0(&["none", "verified"]));
    assert!(!human.permit_calls.is_empty(), "exploration never asked");
    for log in &logs {
        assert!(log.kappa_changes.is_empty());
        // Every refusal is remembered for the episode: no (s, a, l) is asked twice.
        let asked: BTreeSet<_> = log
            .permission_requests
            .iter()
            .map(|p| (p.state, p.action, p.level))
            .collect();
        assert_eq!(asked.len(), log.permission_requests.len());
        for step in &log.steps {
            if let Some((l, granted)) = step.permission {
                assert!(!granted && step.level == step.planned_level && l != step.level);
            }
        }
    }
}

#[test]
fn every_grant_comes_from_a_permission() {
    let f = two_doors();
    let mut human = Agreeable {
        levels: f.levels.clone(),
        permits: true,
        permit_calls: Vec::new(),
    };
    let kappa0 = f.kappa0(&["none", "verified"]);
    let (agent, logs) = run_gated(&f, &mut human, 20, 4);
    let mut expected = kappa0.clone();
    let mut n_grants = 0;
    for log in &logs {
        assert_eq!(log.kappa_changes.len(), log.permission_requests.len());
        for (change, ask) in log.kappa_changes.iter().zip(&log.permission_requests) {
            assert!(ask.granted);
            assert_eq!((change.state, change.action), (ask.state, ask.action));
            assert_eq!(change.after, change.before.with(ask.level));
            assert!(!change.before.contains(ask.level));
            expected.grant(ask.state, ask.action, ask.level).unwrap();
            n_grants += 1;
        }
        let stepped: Vec<_> = log.steps.iter().filter_map(|s| s.permission).collect();
        assert_eq!(stepped.len(), log.permission_requests.len());
        assert!(stepped.iter().all(|&(_, granted)| granted));
    }
    assert!(n_grants > 0);
    assert_eq!(*agent.kappa(), expected);
    assert_eq!(human.permit_calls.len(), n_grants);
    // After an episode with grants the next plan compiles only the rows of the granted
    // states anew; after one without, it re-reads only where λ̂ moved. (Debug builds check
    // each such model against a fresh compile.)
    assert_eq!(logs[0].compilation, Compilation::Compiled);
    for pair in logs.windows(2) {
        let expected = if pair[0].kappa_changes.is_empty() {
            Compilation::Refilled
        } else {
            Compilation::Updated
        };
        assert_eq!(pair[1].compilation, expected);
    }
    assert!(logs.iter().any(|l| l.compilation == Compilation::Updated));
}

#[test]
fn new_levels_never_acts_at_an_allowed_level_against_the_plan() {
    let f = two_doors();
    for seed in 0..6 {
        let mut human = truth(&f, 0.2);
        let (_, logs) = run_gated(&f, &mut human, 30, seed);
        for log in &logs {
            for step in &log.steps {
                if step.level != step.planned_level {
                    // Only a level granted just now, never one already in κ.
                    assert_eq!(step.permission, Some((step.level, true)), "seed {seed}");
                    assert!(
                        !log.plan
                            .kappa
                            .allowed(step.state, step.action)
                            .contains(step.level)
                    );
                }
            }
        }
    }
    // AllAdjacent, by contrast, keeps trying allowed-but-worse levels.
    let mut human = truth(&f, 0.2);
    let (_, logs) = run_scoped(&f, &mut human, GatedScope::AllAdjacent, 30, 0);
    let against_plan = logs
        .iter()
        .flat_map(|l| &l.steps)
        .filter(|s| s.level != s.planned_level && s.permission.is_none())
        .count();
    assert!(against_plan > 0);
}

#[test]
fn new_levels_never_asks_a_refused_level_again_in_the_trial() {
    let f = two_doors();
    let mut human = Agreeable {
        levels: f.levels.clone(),
        permits: false,
        permit_calls: Vec::new(),
    };
    let (agent, logs) = run_gated(&f, &mut human, 30, 3);
    let asked: Vec<_> = logs
        .iter()
        .flat_map(|l| &l.permission_requests)
        .map(|p| (p.state, p.action, p.level))
        .collect();
    assert!(!asked.is_empty(), "exploration never asked");
    let unique: BTreeSet<_> = asked.iter().copied().collect();
    assert_eq!(unique.len(), asked.len(), "a refused level was asked again");
    for &(s, a, l) in &unique {
        assert!(agent.refused(s, a).contains(l));
    }
    // The planned verified level's only new neighbour, supervised, was refused once for every
    // (s, a); nothing is left to ask.
    assert_eq!(asked.len(), 4);
    assert!(logs[20..].iter().all(|l| l.permission_requests.is_empty()));
    // AllAdjacent forgets refusals between episodes and asks again.
    let mut human = Agreeable {
        levels: f.levels.clone(),
        permits: false,
        permit_calls: Vec::new(),
    };
    let (agent, logs) = run_scoped(&f, &mut human, GatedScope::AllAdjacent, 30, 3);
    let n: usize = logs.iter().map(|l| l.permission_requests.len()).sum();
    let unique: BTreeSet<_> = human.permit_calls.iter().copied().collect();
    assert!(n > unique.len());
    assert!(agent.refused(f.state("blue"), f.action("open")).is_empty());
}

#[test]
fn new_levels_exploration_terminates() {
    let f = two_doors();
    for seed in 0..6 {
        let mut human = truth(&f, 0.0);
        let (agent, logs) = run_gated(&f, &mut human, 60, seed);
        assert!(logs[0].permission_requests.len() + logs[1].permission_requests.len() > 0);
        let last = logs
            .iter()
            .rposition(|l| !l.permission_requests.is_empty())
            .unwrap();
        assert!(last < 40, "seed {seed}: still asking in episode {last}");
        for log in &logs[40..] {
            assert!(log.kappa_changes.is_empty());
            assert!(log.steps.iter().all(|s| s.level == s.planned_level));
        }
        // Blue rose to unsupervised; red's supervised level was refused, never granted.
        let (blue, red, open) = (f.state("blue"), f.state("red"), f.action("open"));
        assert!(
            agent
                .kappa()
                .allowed(blue, open)
                .contains(f.level("unsupervised"))
        );
        assert!(
            !agent
                .kappa()
                .allowed(red, open)
                .contains(f.level("supervised"))
        );
    }
}

fn truth(f: &Fixture, epsilon: f64) -> HumanTruth {
    let (open, red) = (f.action("open"), f.state("red"));
    let refuse = f.set(&["none", "verified"]);
    HumanTruth::from_fn(&f.dm, &f.levels, epsilon, |s, a| {
        if s == red && a == open {
            Judgement {
                approve: false,
                allow: refuse,
            }
        } else {
            Judgement {
                approve: true,
                allow: f.levels.all(),
            }
        }
    })
    .unwrap()
}

#[test]
fn the_same_seed_gives_the_same_logs() {
    let f = two_doors();
    let run = |seed: u64, exploration: Exploration| {
        let mut human = truth(&f, 0.2);
        let mut agent = Agent::new(
            f.kappa0(&["none", "verified"]),
            f.estimator(),
            config(exploration),
        );
        let mut r = rng(seed);
        (0..15)
            .map(|_| agent.run_episode(&f.world(), &mut human, &mut r).unwrap())
            .collect::<Vec<_>>()
    };
    for exploration in [
        Exploration::Gated {
            temperature: 1.0,
            scope: GatedScope::NewLevels,
        },
        Exploration::Gated {
            temperature: 1.0,
            scope: GatedScope::AllAdjacent,
        },
        Exploration::Authors(AuthorsKappaUpdate::be73f50()),
    ] {
        let a = run(11, exploration.clone());
        assert_eq!(a, run(11, exploration.clone()));
        assert_ne!(a, run(12, exploration), "the seed must matter");
    }
}

#[test]
fn the_authors_update_reaches_the_ends_through_its_gates() {
    let f = two_doors();
    let (blue, red, open) = (f.state("blue"), f.state("red"), f.action("open"));
    for disallowed_q in [DisallowedQ::AsIfAllowed, DisallowedQ::SelfLoop] {
        let update = AuthorsKappaUpdate {
            disallowed_q,
            ..AuthorsKappaUpdate::be73f50()
        };
        let mut agent = Agent::new(
            f.kappa0(&["none", "verified"]),
            f.estimator(),
            config(Exploration::Authors(update)),
        );
        let mut human = truth(&f, 0.0);
        let mut r = rng(5);
        let mut asked_top = Vec::new();
        for _ in 0..600 {
            let log = agent.run_episode(&f.world(), &mut human, &mut r).unwrap();
            // No exploration while acting.
            assert!(
                log.steps
                    .iter()
                    .all(|s| s.level == s.planned_level && s.permission.is_none())
            );
            for p in &log.permission_requests {
                if p.level == f.level("unsupervised") {
                    asked_top.push(p.granted);
                }
            }
        }
        let red_kappa = agent.kappa().allowed(red, open);
        match disallowed_q {
            // The red door went down to {none}: two ⊖ give λ̂₁ = 1/4 ≤ 0.35.
            DisallowedQ::SelfLoop => assert_eq!(red_kappa, f.set(&["none"])),
            // As if allowed, supervised looks cheap at the red door (an override costs
            // C + ρ(supervised) = 2 and τ completes the action, against 11 by hand), so it wins
            // the potential almost surely, the human refuses it, and a refused gate ends the
            // (s, a)'s update for the episode: κ never reaches {none}.
            DisallowedQ::AsIfAllowed => assert_eq!(red_kappa, f.set(&["none", "verified"])),
        }
        // The blue door rose through supervised to unsupervised (λ̂₂ ≥ 0.9 needs 8 ∅'s).
        assert!(
            agent
                .kappa()
                .allowed(blue, open)
                .contains(f.level("unsupervised")),
            "{disallowed_q:?}: {}",
            f.levels.display_set(agent.kappa().allowed(blue, open))
        );
        assert!(asked_top.iter().all(|&g| g) && !asked_top.is_empty());
    }
}

/// pycas-campus.md §6.1 inside the agent: at the door planned at verified with λ̂₁ = ½ and the
/// self-loop q, the potentials after one episode are 0.75·softmax(−(11, 6, 8)), except the one
/// accepted, which is reset to 0.
#[test]
fn the_authors_potentials_match_the_worked_example() {
    let f = door_with_tau(OverrideEffect::HumanTakesOver);
    let (door, open) = (f.state("door"), f.action("open"));
    let z = (-5.0f64).exp() + 1.0 + (-2.0f64).exp();
    let expected = [(-5.0f64).exp() / z, 1.0 / z, (-2.0f64).exp() / z].map(|p| 0.75 * p);
    let mut outcomes = BTreeSet::new();
    for seed in 0..40 {
        let mut agent = Agent::new(
            f.kappa0(&["none", "verified"]),
            f.estimator(),
            config(Exploration::Authors(AuthorsKappaUpdate::be73f50())),
        );
        let mut human = ScriptedHuman::new([Signal::Approve], true);
        let log = agent
            .run_episode(&f.world(), &mut human, &mut rng(seed))
            .unwrap();
        assert!((log.expected_cost - 7.0).abs() < 1e-6);
        let pot: Vec<f64> = (0..3)
            .map(|l| agent.potential(door, open, Level::new(l)).unwrap())
            .collect();
        let zeroed: Vec<usize> = (0..3).filter(|&l| pot[l] == 0.0).collect();
        for l in 0..3 {
            if !zeroed.contains(&l) {
                assert!((pot[l] - expected[l]).abs() < 1e-9, "{pot:?}");
            }
        }
        let kappa = f.levels.display_set(agent.kappa().allowed(door, open));
        match zeroed.as_slice() {
            [] => assert_eq!(kappa, "{none, verified}"),
            [1] => assert_eq!(kappa, "{none, verified}"),
            // Rising to supervised asks the human; falling to none needs λ̂₁ ≤ 0.35, not ½.
            [2] => {
                assert_eq!(kappa, "{none, verified, supervised}");
                assert_eq!(human.permit_calls, [(door, open, Level::new(2))]);
            }
            other => panic!("unexpected {other:?}"),
        }
        outcomes.insert(zeroed);
    }
    // With P(no-op) ≈ 0.657 and P(rise) ≈ 0.03 per episode, 40 seeds see both.
    assert!(
        outcomes.contains(&vec![1]) && outcomes.contains(&vec![]),
        "{outcomes:?}"
    );
}

#[test]
fn agents_logs_and_metrics_can_cross_threads() {
    // A compile-time guard: trials run in parallel in the experiment runner.
    fn send<T: Send>() {}
    fn share<T: Send + Sync>() {}
    send::<Agent>();
    share::<EpisodeLog>();
    share::<Plan>();
    share::<crate::metrics::Competence>();
    share::<AgentError>();
}

/// The door after `disapprovals` ⊖ at verified (and nothing else): the agent, κ = {none,
/// verified} at the door, λ̂ and the values of the CAS composed with them.
struct DoorBelief {
    f: Fixture,
    agent: Agent,
    kappa: AutonomyProfile,
    lambda: FeedbackProfile,
    exec: Execution,
}

impl DoorBelief {
    fn after_disapprovals(disapprovals: usize) -> DoorBelief {
        let f = door_with_tau(OverrideEffect::HumanTakesOver);
        let mut estimator = f.estimator();
        let (door, open, verified) = (f.state("door"), f.action("open"), f.level("verified"));
        for _ in 0..disapprovals {
            estimator
                .observe(&f.dm, door, open, verified, Signal::Disapprove)
                .unwrap();
        }
        estimator.fit();
        let kappa = f.kappa0(&["none", "verified"]);
        let lambda = estimator.profile(&f.dm);
        let agent = Agent::new(kappa.clone(), estimator, config(Exploration::Off));
        let cas = compose(&f.world(), &kappa, &lambda, "test").unwrap();
        let model = cas_solver::SparseSsp::compile(&cas).unwrap();
        let sol = cas_solver::solve(&model, &solver()).unwrap();
        let exec = Execution {
            values: sol.values,
            policy: sol.policy,
            forbidden: BTreeSet::new(),
            refused: BTreeSet::new(),
        };
        DoorBelief {
            f,
            agent,
            kappa,
            lambda,
            exec,
        }
    }

    fn cas(&self) -> Cas<'_> {
        compose(&self.f.world(), &self.kappa, &self.lambda, "test").unwrap()
    }

    /// At the door, having come in unsupervised.
    fn s_bar(&self) -> StateId {
        let f = &self.f;
        self.cas()
            .index()
            .state(f.state("door"), f.level("unsupervised"))
    }

    /// Q(s̄, (open, level)) at λ(proceed) = `p` (`None`: at λ̂).
    fn q(&self, level: &str, p: Option<f64>) -> f64 {
        let (cas, f) = (self.cas(), &self.f);
        let (s_bar, open, l) = (self.s_bar(), f.action("open"), f.level(level));
        match p {
            Some(p) => cas.q_value_with_proceed(&self.exec.values, s_bar, open, l, p),
            None => cas.q_value(&self.exec.values, s_bar, open, l),
        }
        .unwrap()
    }

    /// The share of `draws` steps (seed `seed`) at which verified is a candidate under `scope`.
    fn verified_share(&self, scope: GatedScope, draws: usize, seed: u64) -> f64 {
        let (cas, f) = (self.cas(), &self.f);
        let (door, open) = (f.state("door"), f.action("open"));
        let allowed = self.kappa.allowed(door, open);
        let mut r = rng(seed);
        let kept = (0..draws)
            .filter(|_| {
                self.agent.informative(
                    &cas,
                    &self.exec,
                    &mut r,
                    scope,
                    LevelAt {
                        s_bar: self.s_bar(),
                        a: open,
                        l: f.level("verified"),
                        allowed,
                    },
                )
            })
            .count();
        kept as f64 / draws as f64
    }
}

#[test]
fn a_tried_level_stays_a_candidate_with_its_belief_probability_of_being_best() {
    // k ⊖ at the verified door: λ̂(proceed) = 1/(k + 2) under the Beta(1, 1) prior, a belief
    // Beta(1, k + 1). Take the fewest k for which verified looks worse than none and one more
    // ⊕ (p̂ → 2/(k + 3)) cannot make it the best: the one-signal test has stopped, while the
    // belief still gives "verified is best" the probability P(p > p*) = (1 − p*)^(k + 1), and
    // the Stationary rule keeps it a candidate that often.
    let stops = |k: usize| {
        let d = DoorBelief::after_disapprovals(k);
        d.q("verified", None) > d.q("none", None)
            && d.verified_share(GatedScope::OneSignal, 1, 0) == 0.0
    };
    let k = (1..40)
        .find(|&k| stops(k))
        .expect("the one-signal test stops");
    let d = DoorBelief::after_disapprovals(k);
    let f = &d.f;
    let (door, open, verified) = (f.state("door"), f.action("open"), f.level("verified"));
    let q_none = d.q("none", None);
    let p_hat = d
        .agent
        .estimator()
        .predict(&f.dm, door, open, verified)
        .proceed();
    assert!((p_hat - 1.0 / (k as f64 + 2.0)).abs() < 1e-12, "{p_hat}");
    assert!(
        d.q("verified", Some(p_hat)) > q_none,
        "verified looks worse now"
    );
    assert!(
        d.q("verified", Some(1.0)) < q_none,
        "a λ exists under which it is the best"
    );
    // p*: Q is affine in p.
    let (q0, q1) = (d.q("verified", Some(0.0)), d.q("verified", Some(1.0)));
    let p_star = (q0 - q_none) / (q0 - q1);
    let got = d.verified_share(GatedScope::Stationary, 20_000, 7);
    let want = (1.0 - p_star).powi(k as i32 + 1);
    // The binomial standard error at 20 000 draws is below 0.004.
    assert!(want > 0.05, "k = {k}, p* = {p_star}");
    assert!(
        (got - want).abs() < 0.02,
        "kept {got}, belief gives {want} (k = {k})"
    );
}

#[test]
fn the_belief_probability_of_a_level_falls_as_its_evidence_grows() {
    // More ⊖ at verified: the belief narrows on a λ under which verified is not the best, and
    // the share of steps where it stays a candidate falls towards 0 (exploration terminates
    // because λ̂ converged).
    let share = |disapprovals: usize| {
        DoorBelief::after_disapprovals(disapprovals).verified_share(
            GatedScope::Stationary,
            4000,
            11,
        )
    };
    let shares: Vec<f64> = [3, 8, 20, 60].into_iter().map(share).collect();
    assert!(shares.windows(2).all(|w| w[1] <= w[0]), "{shares:?}");
    assert!(shares[0] > 0.01, "{shares:?}");
    assert_eq!(shares[3], 0.0, "{shares:?}");
}

#[test]
fn a_degenerate_belief_draws_its_mean() {
    let mut r = rng(3);
    assert_eq!(draw_belief(0.0, 10.0, &mut r), 0.0);
    assert_eq!(draw_belief(1.0, 10.0, &mut r), 1.0);
    assert_eq!(draw_belief(0.3, 0.0, &mut r), 0.3);
    let mean = (0..20_000)
        .map(|_| draw_belief(0.3, 10.0, &mut r))
        .sum::<f64>()
        / 20_000.0;
    assert!((mean - 0.3).abs() < 0.01, "{mean}");
}
