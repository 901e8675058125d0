//! Theorem 1 as a test: on generated CASs that meet its premise (a stationary human, no
//! starved (s̄, a), and a path inside κᴴ from κ₀ to χ through adjacent levels) the learning
//! loop with the paper's gated exploration reaches 100 % level-optimality over *all* CAS
//! states within a bounded number of episodes, for every seed; on one that violates the
//! premise (χ reachable only through a level the human refuses) it never does.
//!
//! The instances are corridors of doors, so every episode executes every (s, a) (nothing is
//! starved); door colours, which colours the human lets the robot open alone, the corridor's
//! length and the costs are drawn from the instance seed.

use cas_agent::metrics::{Competence, level_optimality};
use cas_agent::{Agent, AgentConfig, Exploration, GatedScope, World};
use cas_autonomy::{AutonomyProfile, KappaClasses, Level, LevelSet, Levels, SwitchCost};
use cas_compose::{CasConfig, CostWeights, OverrideEffect};
use cas_domain::{DomainBuilder, DomainModel, FeatureSchema};
use cas_feedback::{CountsEstimator, HumanCost, HumanTransition, HumanTruth, Judgement};
use cas_solver::{Method, SolverConfig};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

const COLORS: [&str; 3] = ["blue", "red", "green"];

/// One generated instance: a corridor floor → door → floor → … → goal.
struct Instance {
    dm: DomainModel,
    levels: Levels,
    mu: SwitchCost,
    rho: HumanCost,
    tau: HumanTransition,
    cas: CasConfig,
    /// Which colours the human approves of the robot opening alone.
    approved: [bool; 3],
}

impl Instance {
    fn generate(seed: u64) -> Instance {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n_doors = rng.random_range(2..=5);
        let schema = FeatureSchema::new([
            ("kind", vec!["floor", "door"]),
            ("color", vec!["none", "blue", "red", "green"]),
        ])
        .unwrap();
        let mut b = DomainBuilder::new("corridor", ["go", "open"], schema);
        let floor = [("kind", "floor"), ("color", "none")];
        let mut at = b.add_state("start", floor).unwrap();
        for k in 0..n_doors {
            let color = COLORS[rng.random_range(0..3)];
            let door = b
                .add_state(format!("door{k}"), [("kind", "door"), ("color", color)])
                .unwrap();
            let next = b.add_state(format!("floor{k}"), floor).unwrap();
            b.add_action(at, "go", 1.0, [(door, 1.0)]).unwrap();
            // Opening may fail and leave the robot at the door.
            let p = rng.random_range(0.6..1.0);
            b.add_action(door, "open", 1.0, [(next, p), (door, 1.0 - p)])
                .unwrap();
            at = next;
        }
        let goal = b.add_state("goal", floor).unwrap();
        b.add_action(at, "go", 1.0, [(goal, 1.0)]).unwrap();
        let start = b.state_id("start").unwrap();
        let dm = b.build(start, [goal]).unwrap();
        let levels = Levels::paper();
        Instance {
            rho: HumanCost::new(&levels, vec![rng.random_range(5.0..12.0), 2.0, 1.0, 0.0]).unwrap(),
            dm,
            mu: SwitchCost { switch_cost: 0.0 },
            tau: HumanTransition::MostLikely,
            cas: CasConfig {
                weights: CostWeights {
                    domain: 1.0,
                    autonomy: 1.0,
                    human: 1.0,
                },
                override_effect: OverrideEffect::HumanTakesOver,
                start_level: Level::new(3),
            },
            approved: [
                rng.random_bool(0.5),
                rng.random_bool(0.5),
                rng.random_bool(0.5),
            ],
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
            cas_config: &self.cas,
        }
    }

    fn color(&self, s: cas_domain::StateId) -> Option<usize> {
        let c = self.dm.feature(s, "color")?;
        COLORS.iter().position(|&x| x == c)
    }

    /// The human: approved colours at every level, the others only by hand or after asking
    /// ({none, verified}). With `gap`, an approved colour is allowed at every level but
    /// supervised, so unsupervised can only be reached through a refused level.
    fn human(&self, epsilon: f64, gap: bool) -> HumanTruth {
        let refuse = self.levels.set_of(&["none", "verified"]).unwrap();
        let all = self.levels.all();
        let no_supervised = all.without(Level::new(2));
        HumanTruth::from_fn(&self.dm, &self.levels, epsilon, |s, _| {
            match self.color(s) {
                Some(c) if !self.approved[c] => Judgement {
                    approve: false,
                    allow: refuse,
                },
                Some(_) if gap => Judgement {
                    approve: true,
                    allow: no_supervised,
                },
                _ => Judgement {
                    approve: true,
                    allow: all,
                },
            }
        })
        .unwrap()
    }

    /// κ₀ = {none, verified} at doors, every level elsewhere; κ updates shared by colour.
    fn agent(&self) -> Agent {
        let doors = self.levels.set_of(&["none", "verified"]).unwrap();
        let kappa0 = AutonomyProfile::from_fn(&self.dm, &self.levels, |s, _| {
            if self.color(s).is_some() {
                doors
            } else {
                self.levels.all()
            }
        })
        .unwrap();
        let estimator =
            CountsEstimator::new(&self.dm, &self.levels, &["kind", "color"], 1.0, false).unwrap();
        Agent::new(
            kappa0,
            Box::new(estimator),
            AgentConfig {
                exploration: Exploration::Gated {
                    temperature: 1.0,
                    scope: GatedScope::Stationary,
                },
                max_steps: 500,
                solver: SolverConfig::new(Method::IntervalIteration, 1e-9),
            },
        )
        .with_classes(KappaClasses::by_features(&self.dm, &[]))
        .unwrap()
    }
}

/// Level-optimality over every CAS state after each of `episodes` episodes, with χ under κᴴ
/// (the strict reading: in a corridor nothing is starved, so it is reachable).
fn run(inst: &Instance, human: &HumanTruth, episodes: usize, seed: u64) -> Vec<f64> {
    let world = inst.world();
    let solver = SolverConfig::new(Method::IntervalIteration, 1e-9);
    let chi = Competence::compute(&world, human, &solver).unwrap();
    let mut human = human.clone();
    let mut agent = inst.agent();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let all = vec![true; inst.dm.n_states() * inst.levels.len()];
    (0..episodes)
        .map(|_| {
            let log = agent.run_episode(&world, &mut human, &mut rng).unwrap();
            assert!(!log.truncated);
            level_optimality(&log.plan, &chi, &all).0.unwrap()
        })
        .collect()
}

#[test]
fn under_the_premise_the_loop_becomes_level_optimal_everywhere() {
    for instance in 0..12 {
        let inst = Instance::generate(instance);
        for (epsilon, seed) in [(0.0, 1), (0.0, 2), (0.05, 3)] {
            let human = inst.human(epsilon, false);
            let lo = run(&inst, &human, 80, seed);
            let first = lo.iter().position(|&x| x == 1.0).unwrap_or_else(|| {
                panic!("instance {instance}, ε {epsilon}, seed {seed} never converged: {lo:?}")
            });
            assert!(
                first <= 40,
                "instance {instance}, ε {epsilon}, seed {seed} took {first} episodes: {lo:?}"
            );
            // Once there it stays (exploration has terminated where λ̂ settled); with a noisy
            // human a rare wrong answer may still move λ̂ for an episode early on, so the last
            // half must be all level-optimal.
            let settled = if epsilon == 0.0 { first } else { lo.len() / 2 };
            assert!(
                lo[settled..].iter().all(|&x| x == 1.0),
                "instance {instance}, ε {epsilon}, seed {seed}: {lo:?}"
            );
        }
    }
}

#[test]
fn a_competence_behind_a_refused_level_is_never_reached() {
    let mut violated = 0;
    for instance in 0..12 {
        let inst = Instance::generate(instance);
        let Some(door) = (0..inst.dm.n_states())
            .map(cas_domain::StateId::new)
            .find(|&s| inst.color(s).is_some_and(|c| inst.approved[c]))
        else {
            continue;
        };
        // χ = unsupervised at approved doors, but κ₀ = {none, verified} reaches it only
        // through supervised, which the human refuses.
        let human = inst.human(0.0, true);
        let chi = Competence::compute(
            &inst.world(),
            &human,
            &SolverConfig::new(Method::IntervalIteration, 1e-9),
        )
        .unwrap();
        let index = cas_compose::CasIndex::new(4);
        let open = inst.dm.action_id("open").unwrap();
        assert_eq!(
            chi.optimal_levels(index.state(door, Level::new(3)), open),
            LevelSet::single(Level::new(3))
        );
        let lo = run(&inst, &human, 80, 1);
        assert!(lo.iter().all(|&x| x < 1.0), "instance {instance}: {lo:?}");
        violated += 1;
    }
    assert!(
        violated >= 6,
        "only {violated} instances had a door of an approved colour"
    );
}
