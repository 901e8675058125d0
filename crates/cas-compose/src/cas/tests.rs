//! Unit, snapshot and property tests of the composed CAS (Eq. 1, C̄, Π_κ, q-values).

use cas_autonomy::{LevelSet, SwitchCost};
use cas_domain::{DomainBuilder, FeatureSchema};
use cas_ssp::{Defect, Tolerance, check};
use proptest::prelude::*;

use super::render::number;
use super::*;
use crate::{CostWeights, OverrideEffect};
use cas_autonomy::{Level, Mode};
use cas_feedback::Signal;

const NONE: Level = Level::new(0);
const VERIFIED: Level = Level::new(1);
const SUPERVISED: Level = Level::new(2);
const UNSUPERVISED: Level = Level::new(3);

/// s0 --go--> s1 (0.8) or stays (0.2); s1 --open--> s2 (0.7) or stays (0.3); s1 can wait;
/// s2 is the goal (its `wait` is made absorbing and free by the builder).
fn three_states() -> DomainModel {
    let schema = FeatureSchema::new([("kind", ["floor", "door"])]).unwrap();
    let mut b = DomainBuilder::new("three", ["go", "open", "wait"], schema);
    let s0 = b.add_state("s0", [("kind", "floor")]).unwrap();
    let s1 = b.add_state("s1", [("kind", "door")]).unwrap();
    let s2 = b.add_state("s2", [("kind", "floor")]).unwrap();
    b.add_action(s0, "go", 1.0, [(s1, 0.8), (s0, 0.2)]).unwrap();
    b.add_action(s1, "open", 3.0, [(s2, 0.7), (s1, 0.3)])
        .unwrap();
    b.add_action(s1, "wait", 1.0, [(s1, 1.0)]).unwrap();
    b.add_action(s2, "wait", 1.0, [(s0, 1.0)]).unwrap();
    b.build(s0, [s2]).unwrap()
}

/// Owned parts for a test CAS.
struct Fixture {
    dm: DomainModel,
    levels: Levels,
    kappa: AutonomyProfile,
    mu: SwitchCost,
    lambda: FeedbackProfile,
    rho: HumanCost,
    tau: HumanTransition,
    config: CasConfig,
}

impl Fixture {
    fn new(dm: DomainModel) -> Fixture {
        let levels = Levels::paper();
        Fixture {
            kappa: AutonomyProfile::uniform(&dm, &levels, levels.all()).unwrap(),
            lambda: FeedbackProfile::from_fn(
                &dm,
                &levels,
                |_, _, l| {
                    if l == VERIFIED { 0.6 } else { 0.9 }
                },
            )
            .unwrap(),
            rho: HumanCost::new(&levels, vec![10.0, 2.0, 1.0, 0.0]).unwrap(),
            mu: SwitchCost { switch_cost: 0.5 },
            tau: HumanTransition::MostLikely,
            config: CasConfig {
                weights: CostWeights {
                    domain: 1.0,
                    autonomy: 1.0,
                    human: 1.0,
                },
                override_effect: OverrideEffect::HumanTakesOver,
                start_level: UNSUPERVISED,
            },
            dm,
            levels,
        }
    }

    fn world(&self) -> World<'_> {
        World {
            domain: &self.dm,
            levels: &self.levels,
            autonomy_cost: &self.mu,
            human_cost: &self.rho,
            human_transition: &self.tau,
            cas_config: &self.config,
        }
    }

    fn cas(&self) -> Cas<'_> {
        Cas::new(self.world(), &self.kappa, &self.lambda).unwrap()
    }
}

/// The rendered row of (state, previous level) × (action, level), by name.
#[track_caller]
fn row(f: &Fixture, s: &str, previous: Level, a: &str, l: Level) -> String {
    let cas = f.cas();
    let ix = cas.index();
    let s = ix.state(f.dm.state_id(s).unwrap(), previous);
    cas.render_row(s, ix.action(f.dm.action_id(a).unwrap(), l))
}

#[test]
fn eq1_manual_follows_tau() {
    let f = Fixture::new(three_states());
    assert_eq!(
        row(&f, "s1", NONE, "open", NONE),
        "(s1,none) open@none -> (s2,none) 1 | cost 13"
    );
}

#[test]
fn eq1_verified_mixes_approval_with_staying_put() {
    let f = Fixture::new(three_states());
    // 0.6·T + 0.4·[s′ = s]: s1 gets 0.6·0.3 + 0.4.
    assert_eq!(
        row(&f, "s1", UNSUPERVISED, "open", VERIFIED),
        "(s1,unsupervised) open@verified -> (s1,verified) 0.58, (s2,verified) 0.42 | cost 5.5"
    );
}

#[test]
fn eq1_supervised_override_is_the_human_taking_over_or_a_stop() {
    let mut f = Fixture::new(three_states());
    // 0.9·T + 0.1·τ, τ = s2.
    assert_eq!(
        row(&f, "s1", SUPERVISED, "open", SUPERVISED),
        "(s1,supervised) open@supervised -> (s1,supervised) 0.27, (s2,supervised) 0.73 | cost 4"
    );
    f.config.override_effect = OverrideEffect::StopInPlace;
    assert_eq!(
        row(&f, "s1", SUPERVISED, "open", SUPERVISED),
        "(s1,supervised) open@supervised -> (s1,supervised) 0.37, (s2,supervised) 0.63 | cost 4"
    );
}

#[test]
fn eq1_unsupervised_is_the_domain() {
    let f = Fixture::new(three_states());
    assert_eq!(
        row(&f, "s0", UNSUPERVISED, "go", UNSUPERVISED),
        "(s0,unsupervised) go@unsupervised -> (s0,unsupervised) 0.2, (s1,unsupervised) 0.8 | cost 1"
    );
}

#[test]
fn exact_zero_and_one_feedback_drop_terms() {
    let mut f = Fixture::new(three_states());
    f.lambda = FeedbackProfile::from_fn(
        &f.dm,
        &f.levels,
        |_, _, l| {
            if l == VERIFIED { 1.0 } else { 0.0 }
        },
    )
    .unwrap();
    assert_eq!(
        row(&f, "s1", VERIFIED, "open", VERIFIED),
        "(s1,verified) open@verified -> (s1,verified) 0.3, (s2,verified) 0.7 | cost 5"
    );
    assert_eq!(
        row(&f, "s1", VERIFIED, "open", SUPERVISED),
        "(s1,verified) open@supervised -> (s2,supervised) 1 | cost 4.5"
    );
    assert!(check(&f.cas(), Tolerance::default()).is_empty());
}

#[test]
fn composed_models_in_every_mode_snapshot() {
    let mut f = Fixture::new(three_states());
    insta::assert_snapshot!("three_states_human_takes_over", f.cas().render());
    f.config.override_effect = OverrideEffect::StopInPlace;
    insta::assert_snapshot!("three_states_stop_in_place", f.cas().render());
}

#[test]
fn only_allowed_pairs_are_actions_and_goals_are_absorbing_at_every_level() {
    let mut f = Fixture::new(three_states());
    let (s1, open) = (
        f.dm.state_id("s1").unwrap(),
        f.dm.action_id("open").unwrap(),
    );
    f.kappa
        .set(s1, open, LevelSet::from_iter([NONE, SUPERVISED]))
        .unwrap();
    let cas = f.cas();
    let ix = cas.index();
    let mut acts = Vec::new();
    cas.actions(ix.state(s1, VERIFIED), &mut acts);
    let names: Vec<String> = acts.iter().map(|&a| cas.describe_action(a)).collect();
    assert_eq!(
        names,
        [
            "open@none",
            "open@supervised",
            "wait@none",
            "wait@verified",
            "wait@supervised",
            "wait@unsupervised"
        ]
    );
    assert!(cas.allows(ix.state(s1, NONE), ix.action(open, SUPERVISED)));
    assert!(!cas.allows(ix.state(s1, NONE), ix.action(open, VERIFIED)));
    let s2 = f.dm.state_id("s2").unwrap();
    for l in f.levels.iter() {
        let g = ix.state(s2, l);
        assert!(cas.is_goal(g));
        acts.clear();
        cas.actions(g, &mut acts);
        assert!(acts.is_empty());
    }
    assert_eq!(cas.describe_state(cas.initial_state()), "(s0,unsupervised)");
    assert_eq!(
        cas.sizes(),
        CasSizes {
            n_domain_states: 3,
            n_domain_actions: 3,
            n_levels: 4,
            n_states: 12,
            n_rows: 4 * 4 + 4 * 6,
            n_transitions: 4 * (1 + 2 + 2 + 2) + 4 * (1 + 2 + 1 + 1 + 1 + 1),
        }
    );
    assert!(check(&cas, Tolerance::default()).is_empty());
}

#[test]
fn q_values_cover_disallowed_levels() {
    let mut f = Fixture::new(three_states());
    let (s1, open) = (
        f.dm.state_id("s1").unwrap(),
        f.dm.action_id("open").unwrap(),
    );
    f.kappa.set(s1, open, LevelSet::single(VERIFIED)).unwrap();
    let cas = f.cas();
    let ix = cas.index();
    // V = 1 everywhere except 0 at the goals.
    let values: Vec<f64> = (0..cas.n_states())
        .map(|i| {
            if cas.is_goal(StateId::new(i)) {
                0.0
            } else {
                1.0
            }
        })
        .collect();
    let here = ix.state(s1, VERIFIED);
    // Manual, not allowed: 3 + 0.5 + 10 + 1.0·V(s2) = 13.5.
    assert_eq!(cas.q_value(&values, here, open, NONE), Some(13.5));
    // Verified, allowed: 3 + 0 + 2 + 0.58·V(s1).
    let q = cas.q_value(&values, here, open, VERIFIED).unwrap();
    assert!((q - 5.58).abs() < 1e-12, "{q}");
    // Unsupervised, not allowed: 3 + 0.5 + 0 + 0.3.
    let q = cas.q_values(&values, here, open).unwrap();
    assert!((q[3] - 3.8).abs() < 1e-12, "{q:?}");
    assert_eq!(q.len(), 4);
    assert_eq!(
        cas.q_value(&values, here, f.dm.action_id("go").unwrap(), NONE),
        None
    );
    assert_eq!(cas.q_value(&values, here, open, Level::new(7)), None);
    let goal = ix.state(f.dm.state_id("s2").unwrap(), NONE);
    let wait = f.dm.action_id("wait").unwrap();
    assert_eq!(cas.q_value(&values, goal, wait, NONE), Some(0.0));
    assert_eq!(cas.q_value(&values, goal, open, NONE), None);
}

#[test]
fn recomposing_with_interior_feedback_keeps_the_pattern() {
    let f = Fixture::new(three_states());
    let cas = f.cas();
    let other = FeedbackProfile::from_fn(&f.dm, &f.levels, |s, a, l| {
        0.01 + 0.98 * ((s.index() * 7 + a.index() * 3 + l.index()) % 5) as f64 / 4.0
    })
    .unwrap();
    assert!(other.is_interior());
    let next = cas.with_feedback(&other).unwrap();
    let pattern = |c: &Cas<'_>| {
        let mut out = Vec::new();
        let (mut acts, mut succ) = (Vec::new(), Vec::new());
        for i in 0..c.n_states() {
            let s = StateId::new(i);
            acts.clear();
            c.actions(s, &mut acts);
            for &a in &acts {
                succ.clear();
                c.successors(s, a, &mut succ);
                out.push((s, a, succ.iter().map(|x| x.state).collect::<Vec<_>>()));
            }
        }
        out
    };
    assert_eq!(pattern(&cas), pattern(&next));
    assert_ne!(cas.render(), next.render());
    let other_levels = Levels::new(
        [("a", Mode::Manual), ("b", Mode::Unsupervised)],
        cas_autonomy::Adjacency::Ordered,
    )
    .unwrap();
    let wrong = FeedbackProfile::uniform(&f.dm, &other_levels);
    assert_eq!(
        cas.with_feedback(&wrong).unwrap_err(),
        ComposeError::FeedbackMismatch
    );
    let kappa = AutonomyProfile::uniform(&f.dm, &f.levels, LevelSet::single(NONE)).unwrap();
    assert_eq!(cas.with_kappa(&kappa).unwrap().sizes().n_rows, 4 * 3);
}

#[test]
fn parts_that_do_not_fit_are_refused() {
    let f = Fixture::new(three_states());
    let other = Fixture::new(crate_doc_domain());
    let e = |w: World<'_>, kappa, lambda| Cas::new(w, kappa, lambda).unwrap_err().to_string();
    let (w, kappa, lambda) = (f.world(), &f.kappa, &f.lambda);
    assert_eq!(
        e(w, &other.kappa, lambda),
        "the autonomy profile κ was made for another domain or level set"
    );
    assert_eq!(
        e(w, kappa, &other.lambda),
        "the feedback profile λ was made for another domain or level set"
    );
    let rho = HumanCost::new(
        &Levels::new([("a", Mode::Manual)], cas_autonomy::Adjacency::Ordered).unwrap(),
        vec![1.0],
    )
    .unwrap();
    let mut p = f.world();
    p.human_cost = &rho;
    assert_eq!(
        e(p, kappa, lambda),
        "the human cost ρ gives 1 costs for 4 levels"
    );
    let tau = HumanTransition::explicit(&other.dm, |s, _| vec![(s, 1.0)]).unwrap();
    let mut p = f.world();
    p.human_transition = &tau;
    assert_eq!(
        e(p, kappa, lambda),
        "the human transition function τ was made for another domain"
    );
    let mut config = f.config;
    config.start_level = Level::new(4);
    let mut p = f.world();
    p.cas_config = &config;
    assert_eq!(
        e(p, kappa, lambda),
        "start level 4 is not one of the 4 levels"
    );
    let mut config = f.config;
    config.weights.autonomy = -1.0;
    let mut p = f.world();
    p.cas_config = &config;
    assert_eq!(
        e(p, kappa, lambda),
        "weight `autonomy` must be finite and non-negative, got -1"
    );
}

/// A different two-state domain.
fn crate_doc_domain() -> DomainModel {
    let schema = FeatureSchema::new([("kind", ["floor"])]).unwrap();
    let mut b = DomainBuilder::new("two", ["go"], schema);
    let a = b.add_state("a", [("kind", "floor")]).unwrap();
    let z = b.add_state("z", [("kind", "floor")]).unwrap();
    b.add_action(a, "go", 1.0, [(z, 1.0)]).unwrap();
    b.build(a, [z]).unwrap()
}

#[test]
fn index_round_trips() {
    let ix = CasIndex::new(4);
    let s = ix.state(StateId::new(5), SUPERVISED);
    assert_eq!(s, StateId::new(22));
    assert_eq!(ix.split_state(s), (StateId::new(5), SUPERVISED));
    let a = ix.action(ActionId::new(2), UNSUPERVISED);
    assert_eq!(a, ActionId::new(11));
    assert_eq!(ix.split_action(a), (ActionId::new(2), UNSUPERVISED));
    assert_eq!(ix.n_levels(), 4);
    assert_eq!(number(0.1 + 0.2), "0.3");
    assert_eq!(number(-0.0000001), "0");
    assert_eq!(number(13.0), "13");
}

// ---------------------------------------------------------------------------------------
// Properties over random domains, κ and λ.

/// A random proper domain: states 0..n, goal n − 1; action `a0` always moves i → i + 1 with
/// probability `p` (else stays), so the goal is reachable from everywhere; actions `a1`, `a2`
/// are optional random rows. Costs are ≥ 0.5, so every improper policy costs ∞.
fn arb_domain() -> impl Strategy<Value = DomainModel> {
    (2usize..6)
        .prop_flat_map(|n| {
            (
                Just(n),
                prop::collection::vec(0.1f64..=1.0, n),
                prop::collection::vec(0.5f64..3.0, 3 * n),
                prop::collection::vec(
                    prop::option::of(prop::collection::vec((0..n, 0.05f64..1.0), 1..4)),
                    2 * n,
                ),
            )
        })
        .prop_map(|(n, forward, costs, extra)| {
            let schema = FeatureSchema::new([("kind", ["plain"])]).unwrap();
            let mut b = DomainBuilder::new("random", ["a0", "a1", "a2"], schema);
            let ids: Vec<StateId> = (0..n)
                .map(|i| b.add_state(format!("s{i}"), [("kind", "plain")]).unwrap())
                .collect();
            for i in 0..n - 1 {
                let p = forward[i];
                let mut succ = vec![(ids[i + 1], p)];
                if p < 1.0 {
                    succ.push((ids[i], 1.0 - p));
                }
                b.add_action(ids[i], "a0", costs[3 * i], succ).unwrap();
                for k in 0..2 {
                    if let Some(row) = &extra[2 * i + k] {
                        let total: f64 = row.iter().map(|x| x.1).sum();
                        let succ: Vec<(StateId, f64)> =
                            row.iter().map(|&(j, w)| (ids[j], w / total)).collect();
                        let name = ["a1", "a2"][k];
                        b.add_action(ids[i], name, costs[3 * i + 1 + k], succ)
                            .unwrap();
                    }
                }
            }
            b.build(ids[0], [ids[n - 1]]).unwrap()
        })
}

fn arb_probability() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), Just(1.0), 0.0f64..=1.0]
}

/// Gauss-Seidel value iteration from V = 0 to a tight tolerance (every test model is proper
/// with positive costs, so this converges to V*).
fn value_iteration(m: &dyn Ssp) -> Vec<f64> {
    let n = m.n_states();
    let mut v = vec![0.0; n];
    let (mut acts, mut succ) = (Vec::new(), Vec::new());
    for _ in 0..200_000 {
        let mut delta = 0.0f64;
        for i in 0..n {
            let s = StateId::new(i);
            if m.is_goal(s) {
                continue;
            }
            acts.clear();
            m.actions(s, &mut acts);
            let mut best = f64::INFINITY;
            for &a in &acts {
                succ.clear();
                m.successors(s, a, &mut succ);
                let q = m.cost(s, a)
                    + succ
                        .iter()
                        .map(|x| x.prob * v[x.state.index()])
                        .sum::<f64>();
                best = best.min(q);
            }
            delta = delta.max((best - v[i]).abs());
            v[i] = best;
        }
        if delta < 1e-12 {
            return v;
        }
    }
    panic!("value iteration did not converge");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn every_row_is_a_distribution_and_only_allowed_pairs_are_emitted(
        dm in arb_domain(),
        masks in prop::collection::vec(1u16..16, 20),
        lambdas in prop::collection::vec(arb_probability(), 80),
        stop in any::<bool>(),
        same_as_domain in any::<bool>(),
        switch_cost in 0.0f64..2.0,
    ) {
        let mut f = Fixture::new(dm);
        let index = cas_autonomy::RowIndex::of(&f.dm);
        let row_of = |s: StateId, a: ActionId| index.row_of(s, a).unwrap();
        f.kappa = AutonomyProfile::from_fn(&f.dm, &f.levels, |s, a| {
            LevelSet::from_bits(masks[row_of(s, a) % masks.len()])
        })
        .unwrap();
        f.lambda = FeedbackProfile::from_fn(&f.dm, &f.levels, |s, a, l| {
            lambdas[(row_of(s, a) * 4 + l.index()) % lambdas.len()]
        })
        .unwrap();
        f.mu = SwitchCost { switch_cost };
        if stop {
            f.config.override_effect = OverrideEffect::StopInPlace;
        }
        if same_as_domain {
            f.tau = HumanTransition::SameAsDomain;
        }
        let cas = f.cas();
        let defects: Vec<Defect> = check(&cas, Tolerance { row_sum: 1e-12 })
            .into_iter()
            .filter(|d| !matches!(d, Defect::GoalUnreachable { .. }))
            .collect();
        prop_assert!(defects.is_empty(), "{defects:?}");
        let ix = cas.index();
        let mut acts = Vec::new();
        for i in 0..cas.n_states() {
            let s = StateId::new(i);
            let (ds, _) = ix.split_state(s);
            acts.clear();
            cas.actions(s, &mut acts);
            let mut expected = Vec::new();
            if !f.dm.is_goal(ds) {
                for r in f.dm.rows(ds) {
                    let a = f.dm.row_action(r);
                    for l in f.kappa.allowed(ds, a).iter() {
                        expected.push(ix.action(a, l));
                    }
                }
            }
            prop_assert_eq!(&acts, &expected);
            for &a in &acts {
                let (da, l) = ix.split_action(a);
                prop_assert!(f.kappa.allowed(ds, da).contains(l));
                prop_assert!(cas.allows(s, a));
            }
        }
    }

    #[test]
    fn full_approval_at_autonomous_levels_gives_back_the_domain_values(
        dm in arb_domain(),
        masks in prop::collection::vec(1u16..8, 20),
    ) {
        let mut f = Fixture::new(dm);
        let index = cas_autonomy::RowIndex::of(&f.dm);
        // κ ⊆ {verified, supervised, unsupervised}, λ ≡ always approve, never override, no
        // human or switching cost: every allowed level behaves like T.
        f.kappa = AutonomyProfile::from_fn(&f.dm, &f.levels, |s, a| {
            LevelSet::from_bits(masks[index.row_of(s, a).unwrap() % masks.len()] << 1)
        })
        .unwrap();
        f.lambda = FeedbackProfile::from_fn(&f.dm, &f.levels, |_, _, _| 1.0).unwrap();
        f.rho = HumanCost::new(&f.levels, vec![10.0, 0.0, 0.0, 0.0]).unwrap();
        f.mu = SwitchCost { switch_cost: 0.0 };
        let v = value_iteration(&f.dm);
        let v_bar = value_iteration(&f.cas());
        let ix = CasIndex::new(4);
        for s in 0..f.dm.n_states() {
            for l in f.levels.iter() {
                let got = v_bar[ix.state(StateId::new(s), l).index()];
                prop_assert!((got - v[s]).abs() < 1e-7, "V̄({s},{l}) = {got}, V({s}) = {}", v[s]);
            }
        }
    }

    #[test]
    fn unsupervised_only_gives_back_the_domain_values_plus_one_switch(
        dm in arb_domain(),
        switch_cost in 0.0f64..2.0,
    ) {
        let mut f = Fixture::new(dm);
        f.kappa = AutonomyProfile::uniform(&f.dm, &f.levels, LevelSet::single(UNSUPERVISED)).unwrap();
        f.mu = SwitchCost { switch_cost };
        let v = value_iteration(&f.dm);
        let v_bar = value_iteration(&f.cas());
        let ix = CasIndex::new(4);
        for s in 0..f.dm.n_states() {
            for l in f.levels.iter() {
                let switch = if l == UNSUPERVISED || f.dm.is_goal(StateId::new(s)) { 0.0 } else { switch_cost };
                let got = v_bar[ix.state(StateId::new(s), l).index()];
                prop_assert!((got - v[s] - switch).abs() < 1e-7, "V̄({s},{l}) = {got}, V({s}) = {}", v[s]);
            }
        }
    }
}

#[test]
fn signal_costs_enter_c_bar_as_their_expectation_and_a_step_as_the_signal_received() {
    let mut f = Fixture::new(three_states());
    f.rho = f
        .rho
        .clone()
        .with_signal_costs(&[(Signal::Disapprove, 1.0), (Signal::Override, 3.0)])
        .unwrap();
    // Verified: λ(⊖) = 0.4, so 3 (C) + 0.5 (μ) + 2 (ρ) + 0.4·1.
    assert_eq!(
        row(&f, "s1", UNSUPERVISED, "open", VERIFIED),
        "(s1,unsupervised) open@verified -> (s1,verified) 0.58, (s2,verified) 0.42 | cost 5.9"
    );
    // Supervised: λ(⊘) = 0.1, so 3 + 0.5 + 1 + 0.1·3 = 4.8; manual and unsupervised unchanged.
    let cas = f.cas();
    let ix = cas.index();
    let (s1, open) = (
        f.dm.state_id("s1").unwrap(),
        f.dm.action_id("open").unwrap(),
    );
    let s_bar = ix.state(s1, UNSUPERVISED);
    let c = |l| cas.cost(s_bar, ix.action(open, l));
    assert!((c(SUPERVISED) - 4.8).abs() < 1e-12, "{}", c(SUPERVISED));
    assert_eq!((c(NONE), c(UNSUPERVISED)), (13.5, 3.0));
    // One executed step pays the signal it got.
    let step = |l, sig| cas.step_cost(s_bar, open, l, sig).unwrap();
    assert_eq!(
        step(SUPERVISED, Some(Signal::Override)),
        3.0 + 0.5 + 1.0 + 3.0
    );
    assert_eq!(step(SUPERVISED, Some(Signal::None)), 4.5);
    assert_eq!(step(VERIFIED, Some(Signal::Disapprove)), 6.5);
    assert_eq!(step(UNSUPERVISED, None), c(UNSUPERVISED));
    assert_eq!(
        cas.step_cost(s_bar, f.dm.action_id("go").unwrap(), VERIFIED, None),
        None
    );
    // Without signal costs a step costs exactly C̄, whatever the signal.
    let g = Fixture::new(three_states());
    let plain = g.cas();
    for l in [NONE, VERIFIED, SUPERVISED, UNSUPERVISED] {
        for sig in [None, Some(Signal::Approve), Some(Signal::Override)] {
            assert_eq!(
                plain.step_cost(s_bar, open, l, sig).unwrap(),
                plain.cost(s_bar, plain.index().action(open, l))
            );
        }
    }
    let bad = g.rho.clone().with_signal_costs(&[(Signal::Override, -1.0)]);
    assert_eq!(
        bad.unwrap_err().to_string(),
        "cost of signal `override` must be finite and non-negative, got -1"
    );
}
