//! The composer end to end: RON files → κ₀, λ̂, ρ, τ, human → `Cas` → `cas-solver`.

use cas_autonomy::{AutonomyProfile, KappaRules, Level, LevelsConfig};
use cas_compose::{Cas, CasConfig};
use cas_domain::{DomainBuilder, DomainModel, FeatureSchema, SourceFile, StateId};
use cas_feedback::{FeedbackConfig, FeedbackProfile, Human, HumanTruth};
use cas_solver::{SolverConfig, SparseSsp, WarmStart, solve, solve_warm};
use cas_ssp::{Ssp, Tolerance, check};

const LEVELS: &str = r#"(
    levels: [
        (name: "none", mode: Manual),
        (name: "verified", mode: Verified),
        (name: "supervised", mode: Supervised),
        (name: "unsupervised", mode: Unsupervised),
    ],
    adjacency: Ordered,
    switch_cost: 0.0,
)"#;

const KAPPA: &str = r#"(
    default: ["unsupervised"],
    rules: [
        (when: {"obstacle": ["crosswalk"]}, actions: Only(["cross"]), allow: ["none", "verified"]),
        (when: {"obstacle": ["door"]}, actions: Only(["open"]), allow: ["none", "verified"]),
    ],
)"#;

const FEEDBACK: &str = r#"(
    human_cost: {"none": 10.0, "verified": 2.0, "supervised": 1.0, "unsupervised": 0.0},
    estimator: Counts(key: ["obstacle", "region", "traffic"], prior: 1.0),
    human_transition: MostLikely,
)"#;

const CAS: &str = r#"(
    weights: (domain: 1.0, autonomy: 1.0, human: 1.0),
    override_effect: HumanTakesOver,
    start_level: "unsupervised",
)"#;

const HUMAN: &str = r#"(
    epsilon: 0.05,
    rules: [
        (when: {"obstacle": ["crosswalk"], "traffic": ["none"], "visibility": ["high"]},
         actions: Only(["cross"]), approve: true, allow: ["none", "verified", "supervised", "unsupervised"]),
        (when: {"obstacle": ["crosswalk"]}, actions: Only(["cross"]), approve: false, allow: ["none", "verified"]),
    ],
    default: (approve: true, allow: ["none", "verified", "supervised", "unsupervised"]),
)"#;

/// hall → door → yard → one of two crosswalks (quiet or busy, redrawn by waiting) → goal.
/// `visibility` is hidden from the agent.
fn campus() -> DomainModel {
    let schema = FeatureSchema::new([
        ("obstacle", vec!["none", "door", "crosswalk"]),
        ("region", vec!["b1", "b2", "r1"]),
        ("traffic", vec!["none", "busy"]),
        ("visibility", vec!["high", "low"]),
    ])
    .unwrap()
    .with_hidden(["visibility"])
    .unwrap();
    let mut b = DomainBuilder::new("mini-campus", ["go", "open", "cross", "wait"], schema);
    let mut add = |name: &str, o, r, t, v| {
        b.add_state(
            name,
            [
                ("obstacle", o),
                ("region", r),
                ("traffic", t),
                ("visibility", v),
            ],
        )
        .unwrap()
    };
    let hall = add("hall", "none", "b1", "none", "high");
    let door = add("door", "door", "b1", "none", "high");
    let yard = add("yard", "none", "b2", "none", "high");
    let quiet = add("quiet", "crosswalk", "r1", "none", "high");
    let busy = add("busy", "crosswalk", "r1", "busy", "low");
    let goal = add("goal", "none", "b2", "none", "high");
    b.add_action(hall, "go", 1.0, [(door, 1.0)]).unwrap();
    b.add_action(door, "open", 1.0, [(yard, 0.8), (door, 0.2)])
        .unwrap();
    b.add_action(door, "wait", 1.0, [(door, 1.0)]).unwrap();
    b.add_action(yard, "go", 1.0, [(quiet, 0.5), (busy, 0.5)])
        .unwrap();
    b.add_action(quiet, "cross", 1.0, [(goal, 0.9), (quiet, 0.1)])
        .unwrap();
    b.add_action(busy, "cross", 1.0, [(goal, 0.6), (busy, 0.4)])
        .unwrap();
    for s in [quiet, busy] {
        b.add_action(s, "wait", 1.0, [(quiet, 0.5), (busy, 0.5)])
            .unwrap();
    }
    b.build(hall, [goal]).unwrap()
}

/// Everything loaded from the RON texts above.
struct World {
    dm: DomainModel,
    levels: LevelsConfig,
    kappa0: AutonomyProfile,
    feedback: FeedbackConfig,
    config: CasConfig,
    human: HumanTruth,
}

fn world() -> World {
    let dm = campus();
    let levels = LevelsConfig::load(&SourceFile::new("levels.ron", LEVELS)).unwrap();
    let l = &levels.levels;
    let kappa0 = KappaRules::load(&SourceFile::new("kappa.ron", KAPPA), &dm, l)
        .unwrap()
        .profile(&dm, l);
    let feedback =
        FeedbackConfig::load(&SourceFile::new("feedback.ron", FEEDBACK), &dm, l).unwrap();
    let config = CasConfig::load(&SourceFile::new("cas.ron", CAS), l).unwrap();
    let human = HumanTruth::load(&SourceFile::new("human.ron", HUMAN), &dm, l).unwrap();
    World {
        dm,
        levels,
        kappa0,
        feedback,
        config,
        human,
    }
}

impl World {
    fn cas<'a>(&'a self, kappa: &'a AutonomyProfile, lambda: &'a FeedbackProfile) -> Cas<'a> {
        let world = cas_compose::World {
            domain: &self.dm,
            levels: &self.levels.levels,
            autonomy_cost: &self.levels.autonomy_cost,
            human_cost: &self.feedback.human_cost,
            human_transition: &self.feedback.human_transition,
            cas_config: &self.config,
        };
        Cas::new(world, kappa, lambda).unwrap()
    }

    fn state(&self, name: &str, level: &str) -> StateId {
        let ix = cas_compose::CasIndex::new(self.levels.levels.len());
        ix.state(
            self.dm.state_id(name).unwrap(),
            self.levels.levels.level(level).unwrap(),
        )
    }
}

/// A deterministic uniform stream in [0, 1) (xorshift64*), so the test needs no rand.
struct Draws(u64);

impl Draws {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn policy_action(cas: &Cas<'_>, solution: &cas_solver::Solution, s: StateId) -> String {
    cas.describe_action(solution.policy[s.index()].expect("a non-goal state has an action"))
}

#[test]
fn the_files_compose_into_a_valid_cas_that_the_solver_solves_within_kappa() {
    let w = world();
    let lambda = FeedbackProfile::uniform(&w.dm, &w.levels.levels);
    let cas = w.cas(&w.kappa0, &lambda);
    assert!(check(&cas, Tolerance::default()).is_empty());
    assert_eq!(
        cas.sizes().to_string(),
        "|S| = 6, |A| = 4, |L| = 4, |S̄| = 24, rows = 44, non-zeros = 68"
    );
    let compiled = SparseSsp::compile(&cas).unwrap();
    let solution = solve(&compiled, &SolverConfig::default()).unwrap();
    for i in 0..cas.n_states() {
        let s = StateId::new(i);
        match solution.policy[i] {
            Some(a) => assert!(
                cas.allows(s, a),
                "{} at {}",
                cas.describe_action(a),
                cas.describe_state(s)
            ),
            None => assert!(cas.is_goal(s)),
        }
    }
    // Crossing at the quiet crosswalk under κ₀ = {none, verified}, λ(⊕) = ½: verified costs
    // 1 + 2 per try and succeeds with probability 0.45; manual costs 11.
    assert_eq!(
        policy_action(&cas, &solution, w.state("quiet", "unsupervised")),
        "cross@verified"
    );
    let v = solution.value(w.state("quiet", "unsupervised"));
    assert!((v - 3.0 / 0.45).abs() < 1e-5, "{v}");
}

#[test]
fn with_the_human_truth_the_policy_uses_autonomy_where_granted_and_avoids_it_elsewhere() {
    let w = world();
    let levels = &w.levels.levels;
    let lambda_h = w.human.profile(&w.dm, levels).unwrap();
    let kappa_h = w.human.kappa_profile(&w.dm, levels).unwrap();
    let cfg = SolverConfig::default();
    let narrow = solve(
        &SparseSsp::compile(&w.cas(&w.kappa0, &lambda_h)).unwrap(),
        &cfg,
    )
    .unwrap();
    let cas = w.cas(&kappa_h, &lambda_h);
    let wide = solve(&SparseSsp::compile(&cas).unwrap(), &cfg).unwrap();
    assert_eq!(
        policy_action(&cas, &wide, w.state("quiet", "unsupervised")),
        "cross@unsupervised"
    );
    assert_eq!(
        policy_action(&cas, &wide, w.state("busy", "unsupervised")),
        "wait@unsupervised"
    );
    let quiet = wide.value(w.state("quiet", "unsupervised"));
    assert!((quiet - 1.0 / 0.9).abs() < 1e-5, "{quiet}");
    // κ₀ ⊆ κᴴ here, so widening κ can only lower the expected cost.
    let start = cas.initial_state().index();
    assert!(wide.values[start] <= narrow.values[start] + 1e-6);
    assert!(wide.values[start] < narrow.values[start] - 1.0);
}

#[test]
fn learned_feedback_refills_the_compiled_model_and_warm_starts() {
    let w = world();
    let levels = &w.levels.levels;
    let mut human = w.human.clone();
    let mut estimator = w.feedback.estimator(&w.dm, levels).unwrap();
    let mut draws = Draws(0x9e37_79b9_7f4a_7c15);
    let asked: Vec<(&str, &str)> = vec![("door", "open"), ("quiet", "cross"), ("busy", "cross")];
    for _ in 0..400 {
        for &(s, a) in &asked {
            let (s, a) = (w.dm.state_id(s).unwrap(), w.dm.action_id(a).unwrap());
            for level in [Level::new(1), Level::new(2)] {
                let signal = human.feedback(s, a, level, draws.next());
                estimator.observe(&w.dm, s, a, level, signal).unwrap();
            }
        }
    }
    let learned = estimator.profile(&w.dm);
    assert!(learned.is_interior());
    for &(s, a) in &asked {
        let (s, a) = (w.dm.state_id(s).unwrap(), w.dm.action_id(a).unwrap());
        for level in [Level::new(1), Level::new(2)] {
            let (got, truth) = (
                learned.get(s, a, level).proceed(),
                human.lambda_h(s, a, level).proceed(),
            );
            assert!((got - truth).abs() < 0.05, "λ̂ = {got}, λᴴ = {truth}");
        }
    }

    let uniform = FeedbackProfile::uniform(&w.dm, levels);
    let kappa = AutonomyProfile::uniform(&w.dm, levels, levels.all()).unwrap();
    let before = w.cas(&kappa, &uniform);
    let mut compiled = SparseSsp::compile(&before).unwrap();
    let cfg = SolverConfig::default();
    let old = solve(&compiled, &cfg).unwrap();
    let after = before.with_feedback(&learned).unwrap();
    compiled.refill(&after).unwrap();
    let warm = solve_warm(
        &compiled,
        &cfg,
        &WarmStart {
            values: Some(&old.values),
            policy: Some(&old.policy),
        },
    )
    .unwrap();
    let fresh = solve(&SparseSsp::compile(&after).unwrap(), &cfg).unwrap();
    for (a, b) in warm.values.iter().zip(&fresh.values) {
        assert!((a - b).abs() < 1e-5, "{a} vs {b}");
    }
    assert!(warm.values != old.values);
}

#[test]
fn q_values_agree_with_the_solver_and_cover_disallowed_levels() {
    let w = world();
    let lambda = FeedbackProfile::uniform(&w.dm, &w.levels.levels);
    let cas = w.cas(&w.kappa0, &lambda);
    let compiled = SparseSsp::compile(&cas).unwrap();
    let solution = solve(&compiled, &SolverConfig::default()).unwrap();
    for i in 0..cas.n_states() {
        let s = StateId::new(i);
        for r in compiled.rows(s) {
            let (a, l) = cas.index().split_action(compiled.row_action(r));
            let q = cas.q_value(&solution.values, s, a, l).unwrap();
            assert!((q - solution.q[r]).abs() < 1e-9, "{q} vs {}", solution.q[r]);
        }
    }
    // Gated exploration at the door: the disallowed supervised and unsupervised levels have
    // q-values too, and with λ = ½ unsupervised looks cheapest.
    let here = w.state("door", "unsupervised");
    let open = w.dm.action_id("open").unwrap();
    let q = cas.q_values(&solution.values, here, open).unwrap();
    assert!(q.iter().all(|x| x.is_finite()));
    assert!(q[3] < q[2] && q[2] < q[1] && q[3] < q[0], "{q:?}");
}
